"""Plain-text, HTML and JSON reports of an :class:`~manipulability.Analysis`.

``print(result)`` prints :func:`format_analysis`; the notebook view is
:func:`analysis_html`; ``manip analyze --format json`` prints
:func:`analysis_document`, whose JSON Schema ships with the package
(:func:`schema_path`, ``manipulability/data/schema/analysis.schema.json``).

Findings are reported in two groups: **structure** (what the actuation and the
constraints give by construction — a rigid two-arm grasp is over-actuated and
hyperstatic at every configuration) and **singularities** (what this configuration
loses: unstable and unmanipulable directions, and hyperstatic forces beyond what the
sizes of the matrices force, which come from a constraint singularity).

Every non-finite number of the JSON document is the string ``"inf"``, ``"-inf"`` or
``"nan"`` (``"nan"`` marks an undefined value: the measure of an empty ellipsoid, the
condition number of one whose axes are all zero); no other value is a string where a
number is expected. :func:`decode_number` turns them back into floats.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .analysis import Analysis, Finding, SingularityKind, Statics, _ellipsoid_dict
from .ellipsoid import Ellipsoid
from .limits import mixed_units_note
from .linalg import RankDecision

if TYPE_CHECKING:  # pragma: no cover
    from .system import System

#: Version of the JSON document ``manip analyze --format json`` prints (2: findings
#: split into ``structure`` and ``singularities``, force components labelled as
#: wrenches, every non-finite number a string, hyperstatic forces per contact).
SCHEMA_VERSION = 2

#: The strings that stand for non-finite numbers in every JSON document.
NONFINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}

__all__ = [
    "NONFINITE",
    "SCHEMA_VERSION",
    "analysis_document",
    "analysis_html",
    "contact_wrenches",
    "decode_number",
    "ellipsoid_html",
    "encode_nonfinite",
    "finding_html",
    "format_analysis",
    "format_decision",
    "format_ellipsoid",
    "format_finding",
    "format_sweep",
    "format_system",
    "schema_path",
    "split_findings",
    "sweep_html",
    "system_html",
    "wrench_labels",
]

_STRUCTURAL = (SingularityKind.OVER_ACTUATED, SingularityKind.HYPERSTATIC,
               SingularityKind.UNDER_CONSTRAINED, SingularityKind.PASSIVE_INTERNAL_MOTION)


# ------------------------------------------------------------------ numbers
def _fmt(x: float) -> str:
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    if np.isnan(x):
        return "undefined"
    return f"{x:.6g}"


def _vec(v: np.ndarray) -> str:
    return "[" + " ".join(f"{float(x):+.4f}" for x in v) + "]"


def encode_nonfinite(obj: Any) -> Any:
    """``obj`` with every non-finite float (also inside lists, tuples and dicts)
    replaced by ``"inf"``, ``"-inf"`` or ``"nan"`` — the one encoding of every JSON
    document of this library."""
    if isinstance(obj, dict):
        return {k: encode_nonfinite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [encode_nonfinite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return encode_nonfinite(obj.tolist())
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return x
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def decode_number(value: float | int | str) -> float:
    """A number of a JSON document as a float (``"inf"``, ``"-inf"``, ``"nan"``
    included)."""
    if isinstance(value, str):
        if value not in NONFINITE:
            raise ValueError(f"not a number of the report: {value!r}; expected a number "
                             f"or one of: {', '.join(NONFINITE)}")
        return NONFINITE[value]
    return float(value)


def schema_path() -> Path:
    """The JSON Schema of :func:`analysis_document` (draft 2020-12), shipped in the
    package."""
    return Path(__file__).parent / "data" / "schema" / "analysis.schema.json"


# ------------------------------------------------------------------ labels
_WRENCH = {"wx": "τx", "wy": "τy", "wz": "τz", "vx": "fx", "vy": "fy", "vz": "fz"}


def wrench_labels(labels: Sequence[str] | None) -> tuple[str, ...] | None:
    """The components of the wrench dual to a twist labelled ``labels``: ``vx → fx``
    (force), ``wx → τx`` (torque); other labels become ``f(label)``."""
    if labels is None:
        return None
    return tuple(_WRENCH.get(lab, f"f({lab})") for lab in labels)


def _labels(e: Ellipsoid) -> tuple[str, ...]:
    labels = e.labels
    if labels and e.kind in ("force", "internal force"):
        labels = wrench_labels(labels)
    return tuple(labels) if labels else tuple(f"x{i + 1}" for i in range(e.dim))


def _space(e: Ellipsoid) -> str:
    if e.kind in ("force", "internal force"):
        return "wrench"
    return "twist" if e.kind == "velocity" else e.kind


# ------------------------------------------------------------------ text
def format_ellipsoid(e: Ellipsoid, title: str = "") -> str:
    """The lines of one (unbatched) ellipsoid: lengths with their directions, measure,
    condition number and isotropy."""
    if e.batch_shape:
        return (f"{title or 'Ellipsoid'} ({e.kind}, batched over {e.batch_shape}; index it "
                "for details)")
    labels = _labels(e)
    head = title or f"{e.kind.capitalize()} ellipsoid"
    if not e.dim:
        return (f"{head} ({e.kind} ellipsoid: empty, no components; measure, condition "
                "number and isotropy undefined)")
    lines = [f"{head} ({e.kind} ellipsoid; {_space(e)} components {', '.join(labels)})"]
    for i in range(e.dim):
        lines.append(f"  axis {i + 1}: length {_fmt(float(e.lengths[i])):>10}  "
                     f"direction {_vec(np.asarray(e.axes)[:, i])}")
    lines.append(f"  measure (product of lengths) {_fmt(float(e.measure))}, "
                 f"condition number {_fmt(float(e.condition_number))}, "
                 f"isotropy {_fmt(float(e.isotropy))}")
    return "\n".join(lines)


def format_decision(d: RankDecision) -> str:
    """One line of a rank decision; an empty matrix says so instead of printing
    undefined singular values."""
    if not d.batch_shape and d.singular_values.shape[-1] == 0:
        return f"{d.name}: empty (no rows or no columns), nothing to decide"
    return d.describe()


def _with_unit_note(res: Analysis, notes: tuple[str, ...]) -> tuple[str, ...]:
    """``notes`` and, for a task mixing angular and linear components without a task
    weight, the note that its condition number depends on the unit of length."""
    extra = mixed_units_note(res.task_labels, res.task_weight)
    return tuple(notes) + ((extra,) if extra else ())


def _structural_count(res: Analysis) -> int:
    """Hyperstatic internal forces the sizes force: ``max(k − n_p, 0)``."""
    sh = res.shape
    return max(sh["k"] - sh["n_p"], 0)


def split_findings(res: Analysis) -> tuple[tuple[Finding, ...], tuple[Finding, ...]]:
    """``(structure, singularities)`` of one configuration.

    Structure: over-actuation, hyperstatic internal forces, under-constraint and
    passive internal motions as far as the sizes of the matrices force them
    (``max(k − n_p, 0)`` hyperstatic forces) or as they leave the task untouched.
    Singularities: unstable and unmanipulable directions, and hyperstatic or
    over-actuated findings beyond ``max(k − n_p, 0)`` (``J_Cp`` lost rank here: a
    constraint singularity)."""
    structure: list[Finding] = []
    singular: list[Finding] = []
    forced = _structural_count(res)
    for f in res.singularities:
        if f.kind in (SingularityKind.HYPERSTATIC, SingularityKind.OVER_ACTUATED):
            (structure if f.basis.shape[1] <= forced else singular).append(f)
        elif f.kind in _STRUCTURAL:
            structure.append(f)
        else:
            singular.append(f)
    return tuple(structure), tuple(singular)


def format_finding(f: Finding, *, system: System | None = None) -> str:
    """A finding in words with its directions (hyperstatic forces per contact in world
    axes when ``system`` has contact blocks and a mechanism)."""
    out = [f"- {f.message}"]
    wrenches = contact_wrenches(system, f.basis) if (
        system is not None and f.kind is SingularityKind.HYPERSTATIC) else None
    if wrenches:
        for j, per_contact in enumerate(wrenches):
            out.append(f"    internal force {j + 1}:")
            for name, w in per_contact.items():
                comps = " ".join(f"{lab} {v:+.4f}" for lab, v in zip(w["labels"], w["values"],
                                                                         strict=True))
                where = ("world axes, at " + _vec(np.asarray(w["point"]))
                         if w["frame"] == "world" else "constraint-row axes")
                out.append(f"      {name} ({where}): {comps}")
    else:
        space = f.space
        for j in range(f.basis.shape[1]):
            out.append(f"    {space} {_vec(f.basis[:, j])}")
    out.append(f"    decided on {format_decision(f.decision)}")
    return "\n".join(out)


def format_analysis(res: Analysis, *, title: str = "", notes: tuple[str, ...] = (),
                    statics: Statics | None = None, system: System | None = None) -> str:
    """A readable report of one configuration (what ``print(result)`` shows).

    Parameters
    ----------
    res : Analysis
        Unbatched (a batched analysis prints its shape; index it).
    title : str, optional
    notes : tuple of str, optional
        Modelling notes printed under the title.
    statics : Statics, optional
        Adds the force balance of a task wrench.
    system : System, optional
        The system ``res`` analyses: its contact blocks let the hyperstatic internal
        forces be shown as contact wrenches in world axes.
    """
    sh = res.shape
    if res.batch_shape:
        return (f"Analysis of {int(np.prod(res.batch_shape))} configurations (batch "
                f"{res.batch_shape}; k={sh['k']}, m={sh['m']}, n={sh['n']}, n_a={sh['n_a']}, "
                f"n_p={sh['n_p']}): index it, result[i], for the report of one")
    out: list[str] = []
    if title:
        out += [title, "=" * len(title)]
    out.append(f"{sh['n']} joint rates ({sh['n_a']} active, {sh['n_p']} passive), "
               f"{sh['k']} constraints, {sh['m']} task components; rank tolerance "
               f"rtol = {res.rtol:.1e}")
    out += [f"note: {n}" for n in _with_unit_note(res, notes)]
    out.append("")
    out.append(format_ellipsoid(res.velocity_ellipsoid, "Velocity manipulability"))
    out.append("")
    out.append(format_ellipsoid(res.force_ellipsoid, "Force manipulability"))
    out.append("")
    out.append("eq. (24) closed form " + ("valid: J̄_T is the ellipsoid's generator"
                                          if res.closed_form_valid else
                                          "NOT valid here (J_Cp rank-deficient or tall, or "
                                          "active rates restricted): the ellipsoid comes from "
                                          "definition (20)"))
    out.append("")
    structure, singular = split_findings(res)
    if structure:
        out.append("Structure (by construction of the actuation and constraints; not a "
                   "singularity):")
        out += [format_finding(f, system=system) for f in structure]
        out.append("")
    if not singular:
        out.append("Singularities: none (every rank decision below is full or as the "
                   "structure forces)")
    else:
        out.append("Singularities (of this configuration):")
        out += [format_finding(f, system=system) for f in singular]
    out.append("")
    out.append("Rank decisions:")
    for d in res.decisions.values():
        out.append(f"  {format_decision(d)}")
    if statics is not None:
        out.append("")
        out.append(f"Statics for task wrench f_T = {_vec(statics.f_T)}:")
        out.append(f"  actuator torques tau = {_vec(statics.tau)}")
        out.append(f"  constraint forces f_C = {_vec(statics.f_C)}")
        if np.any(statics.unresisted != 0.0):
            out.append(f"  cannot be resisted (unstable directions): {_vec(statics.unresisted)}")
        if int(statics.n_indeterminate):
            out.append(f"  {int(statics.n_indeterminate)} internal force(s) left free (hyperstatic)")
    return "\n".join(out)


def format_system(s: System) -> str:
    """A system's summary and, for one configuration, the report of its analysis."""
    head = s.name or "System"
    lines = [f"{head}: {s.description}" if s.description else head]
    lines.append(f"  {s.n} joint rates ({len(s.active_indices)} active, "
                 f"{len(s.passive_indices)} passive), {s.k} constraints, {s.m} task "
                 f"components ({', '.join(s.task_labels)})"
                 + (f"; batch {s.batch_shape}" if s.batch_shape else ""))
    contacts = list(s.rows_of("contact"))
    loops = list(s.rows_of("loop"))
    if contacts:
        lines.append(f"  contacts: {', '.join(contacts)}")
    if loops:
        lines.append(f"  loops: {', '.join(loops)}")
    if s.batch_shape:
        return "\n".join(lines)
    return format_analysis(s.analyze(), title=lines[0], notes=tuple(s.notes), system=s)


# --------------------------------------------------------- contact wrenches
def _contact_frames(system: System) -> dict[str, tuple[np.ndarray, np.ndarray]] | None:
    """World rotation and origin of each contact's row frame, where the system comes
    from a general-builder mechanism at one configuration."""
    mech = system.mechanism
    if mech is None or system.q is None or system.batch_shape or not hasattr(mech, "contacts"):
        return None
    try:
        poses = mech.forward(np.asarray(system.q))
    except Exception:  # a mechanism of another kind: no frames
        return None
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for c in mech.contacts:
        t = np.asarray(poses[c.child]) @ np.asarray(c.child_origin)
        out[c.name] = (t[:3, :3], t[:3, 3])
    return out


def contact_wrenches(system: System | None, forces: np.ndarray) -> list[dict[str, dict[str, Any]]] | None:
    """Constraint forces (columns of ``forces``, shape (k, r)) as the wrench each
    contact transmits: a list over the columns of ``{contact: {"frame", "point",
    "labels", "values"}}``.

    Rows of a contact block are the relative twist ``[ω; v]`` of the contact's child
    with respect to its parent, at the contact frame in its axes; the wrench dual to
    them is ``[τ; f]`` (torque about the contact point, then force). For mechanisms of
    the general builder the wrench is rotated into world axes (``frame = "world"``,
    labels ``fx, fy, fz, τx, τy, τz``, torque about ``point``, the contact point in
    world coordinates; planar: ``fx, fy, τz``); other systems keep their rows' axes
    (``frame = "constraint rows"``, ``point = None``). The sign of a basis column is
    arbitrary. ``None`` when the system has no contact blocks."""
    if system is None:
        return None
    blocks = system.rows_of("contact")
    if not blocks:
        return None
    frames = _contact_frames(system)
    f = np.asarray(forces, dtype=float)
    out: list[dict[str, dict[str, Any]]] = []
    for j in range(f.shape[1]):
        per: dict[str, dict[str, Any]] = {}
        for name, sl in blocks.items():
            w = f[sl, j]
            if frames is not None and name in frames and w.size in (3, 6):
                rot, origin = frames[name]
                if w.size == 6:
                    per[name] = {"frame": "world", "point": origin.tolist(),
                                 "labels": ["fx", "fy", "fz", "τx", "τy", "τz"],
                                 "values": [*(rot @ w[3:]).tolist(), *(rot @ w[:3]).tolist()]}
                else:  # planar rows [ωz, vx, vy] in the contact frame
                    per[name] = {"frame": "world", "point": origin[:2].tolist(),
                                 "labels": ["fx", "fy", "τz"],
                                 "values": [*(rot[:2, :2] @ w[1:]).tolist(), float(w[0])]}
            else:
                labels = {6: ["τx", "τy", "τz", "fx", "fy", "fz"], 3: ["τz", "fx", "fy"]}.get(
                    w.size, [f"r{i + 1}" for i in range(w.size)])
                per[name] = {"frame": "constraint rows", "point": None, "labels": labels,
                             "values": w.tolist()}
        out.append(per)
    return out


# ------------------------------------------------------------------ JSON
def _finding_dict(f: Finding, category: str, system: System | None) -> dict[str, Any]:
    d = f.to_dict()
    d["category"] = category
    if f.kind is SingularityKind.HYPERSTATIC:
        wr = contact_wrenches(system, f.basis)
        if wr:
            d["contact_wrenches"] = wr
    return d


def _ellipsoid_doc(e: Ellipsoid) -> dict[str, Any]:
    d = _ellipsoid_dict(e)
    d["labels"] = list(_labels(e)) if e.labels or e.dim else []
    d["space"] = _space(e)
    return d


def analysis_document(res: Analysis, *, model: str = "", description: str = "",
                      notes: tuple[str, ...] = (), statics: Statics | None = None,
                      reference: dict[str, Any] | None = None,
                      system: System | None = None) -> dict[str, Any]:
    """The JSON document of ``manip analyze --format json`` (schema version
    :data:`SCHEMA_VERSION`, validated by the schema at :func:`schema_path`).

    Every non-finite number is ``"inf"``, ``"-inf"`` or ``"nan"``
    (:func:`encode_nonfinite`), so ``json.dumps(doc, allow_nan=False)`` succeeds."""
    doc: dict[str, Any] = {"schema": "manipulability.analysis", "schema_version": SCHEMA_VERSION,
                           "model": model, "description": description,
                           "notes": list(_with_unit_note(res, notes))}
    doc.update(res.to_dict())
    doc["velocity_ellipsoid"] = _ellipsoid_doc(res.velocity_ellipsoid)
    doc["force_ellipsoid"] = _ellipsoid_doc(res.force_ellipsoid)
    structure, singular = split_findings(res)
    doc["structure"] = [_finding_dict(f, "structure", system) for f in structure]
    doc["singularities"] = [_finding_dict(f, "singularity", system) for f in singular]
    doc["internal_force_ellipsoid"] = _ellipsoid_doc(res.internal_force_ellipsoid())
    if statics is not None:
        doc["statics"] = {
            "f_T": statics.f_T.tolist(), "tau": statics.tau.tolist(), "f_C": statics.f_C.tolist(),
            "unresisted": statics.unresisted.tolist(), "residual": float(statics.residual),
            "n_indeterminate": int(statics.n_indeterminate),
        }
    if reference:
        doc["reference"] = reference
    return dict(encode_nonfinite(doc))


# ------------------------------------------------------------------ HTML
_CSS = ("font-family:system-ui,sans-serif;font-size:13px;border-collapse:collapse;"
        "margin:2px 0")
_TD = "padding:1px 8px;border-bottom:1px solid #ddd;text-align:left"


def _esc(x: object) -> str:
    return html.escape(str(x))


def _table(rows: Sequence[Sequence[object]], head: Sequence[str] = ()) -> str:
    out = [f'<table style="{_CSS}">']
    if head:
        out.append("<tr>" + "".join(f'<th style="{_TD}">{_esc(h)}</th>' for h in head) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f'<td style="{_TD}">{_esc(c)}</td>' for c in r) + "</tr>")
    out.append("</table>")
    return "".join(out)


def _svg_ellipse(e: Ellipsoid, *, size: int = 120, color: str = "#1f77b4") -> str:
    """A 2-D ellipse as inline SVG: zero axes a segment, infinite ones lines to the
    border; axes in the ellipsoid's component coordinates, first label to the right."""
    half = size / 2
    lengths = np.asarray(e.lengths, dtype=float)
    axes = np.asarray(e.axes, dtype=float)
    finite = lengths[np.isfinite(lengths) & (lengths > 0)]
    scale = 0.8 * half / float(finite.max()) if finite.size else 1.0
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
             f'viewBox="0 0 {size} {size}" role="img">',
             f'<line x1="0" y1="{half}" x2="{size}" y2="{half}" stroke="#ccc"/>',
             f'<line x1="{half}" y1="0" x2="{half}" y2="{size}" stroke="#ccc"/>']
    labels = _labels(e)
    parts.append(f'<text x="{size - 2}" y="{half - 3}" font-size="10" text-anchor="end">'
                 f'{_esc(labels[0])}</text>')
    parts.append(f'<text x="{half + 3}" y="10" font-size="10">{_esc(labels[1])}</text>')
    t = np.linspace(0.0, 2.0 * np.pi, 73)
    if np.all(np.isfinite(lengths)):
        pts = (np.cos(t)[:, None] * (axes[:, 0] * lengths[0])
               + np.sin(t)[:, None] * (axes[:, 1] * lengths[1])) * scale
        path = " ".join(f"{half + x:.1f},{half - y:.1f}" for x, y in pts)
        parts.append(f'<polyline points="{path}" fill="{color}" fill-opacity="0.15" '
                     f'stroke="{color}" stroke-width="1.5"/>')
    else:
        for i in range(2):
            a = axes[:, i]
            r = half if np.isinf(lengths[i]) else lengths[i] * scale
            dash = ' stroke-dasharray="4 2"' if np.isinf(lengths[i]) else ""
            parts.append(f'<line x1="{half - a[0] * r:.1f}" y1="{half + a[1] * r:.1f}" '
                         f'x2="{half + a[0] * r:.1f}" y2="{half - a[1] * r:.1f}" '
                         f'stroke="{color}" stroke-width="2"{dash}/>')
        parts.append(f'<text x="4" y="{size - 4}" font-size="10" fill="{color}">∞ axis '
                     "dashed</text>")
    parts.append("</svg>")
    return "".join(parts)


def _svg_bars(e: Ellipsoid, *, width: int = 160, color: str = "#1f77b4") -> str:
    """Semi-axis lengths as horizontal bars (relative to the largest finite one;
    ``∞`` and ``0`` marked)."""
    lengths = np.asarray(e.lengths, dtype=float)
    finite = lengths[np.isfinite(lengths)]
    top = float(finite.max()) if finite.size and finite.max() > 0 else 1.0
    h = 12 * e.dim + 4
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{h}" role="img">']
    for i, length in enumerate(lengths):
        y = 2 + 12 * i
        w = (width - 40) * (1.0 if np.isinf(length) else length / top)
        parts.append(f'<rect x="0" y="{y}" width="{w:.1f}" height="9" fill="{color}" '
                     f'fill-opacity="{0.35 if np.isinf(length) else 0.8}"/>')
        tag = "∞" if np.isinf(length) else ("0" if length == 0 else f"{length:.3g}")
        parts.append(f'<text x="{w + 3:.1f}" y="{y + 8}" font-size="9">{tag}</text>')
    parts.append("</svg>")
    return "".join(parts)


def _picture(e: Ellipsoid, color: str) -> str:
    if e.batch_shape or not e.dim:
        return ""
    return _svg_ellipse(e, color=color) if e.dim == 2 else _svg_bars(e, color=color)


def ellipsoid_html(e: Ellipsoid, *, color: str = "#1f77b4") -> str:
    """The notebook view of an ellipsoid: its lengths and axes and a small picture."""
    if e.batch_shape:
        return f"<p>{_esc(format_ellipsoid(e))}</p>"
    if not e.dim:
        return f"<p><b>{_esc(e.kind)} ellipsoid</b>: empty (no components)</p>"
    labels = _labels(e)
    rows = [[i + 1, _fmt(float(e.lengths[i])), _vec(np.asarray(e.axes)[:, i])]
            for i in range(e.dim)]
    summary = (f"measure {_fmt(float(e.measure))}, condition number "
               f"{_fmt(float(e.condition_number))}, isotropy {_fmt(float(e.isotropy))}")
    return ('<div style="display:flex;gap:12px;align-items:flex-start">'
            f"<div><b>{_esc(e.kind)} ellipsoid</b> ({_esc(_space(e))}: "
            f"{_esc(', '.join(labels))})"
            + _table(rows, ("axis", "length", "direction"))
            + f"<small>{_esc(summary)}</small></div>"
            + f"<div>{_picture(e, color)}</div></div>")


def finding_html(f: Finding, category: str = "") -> str:
    """The notebook view of a finding: its sentence, the subspace and the decision."""
    tag = f" <small>({_esc(category)})</small>" if category else ""
    return (f"<div><b>{_esc(f.kind.value)}</b>{tag}: {_esc(f.message)}<br>"
            f"<small>{f.basis.shape[1]} direction(s) of {_esc(f.space)}; decided on "
            f"{_esc(format_decision(f.decision))}</small></div>")


def analysis_html(res: Analysis, *, title: str = "", system: System | None = None) -> str:
    """The notebook view of an analysis: shape, both ellipsoids with pictures, the
    findings (structure, then singularities)."""
    sh = res.shape
    if res.batch_shape:
        return f"<p>{_esc(format_analysis(res))}</p>"
    out = ["<div>"]
    if title:
        out.append(f"<h4 style='margin:2px 0'>{_esc(title)}</h4>")
    out.append(f"<p style='margin:2px 0'>{sh['n']} joint rates ({sh['n_a']} active, "
               f"{sh['n_p']} passive), {sh['k']} constraints, {sh['m']} task components</p>")
    out.append(ellipsoid_html(res.velocity_ellipsoid, color="#1f77b4"))
    out.append(ellipsoid_html(res.force_ellipsoid, color="#d62728"))
    structure, singular = split_findings(res)
    out.append("<p style='margin:4px 0 0 0'><b>Structure</b>: "
               + ("none" if not structure else "") + "</p>")
    out += [finding_html(f, "by construction") for f in structure]
    out.append("<p style='margin:4px 0 0 0'><b>Singularities</b>: "
               + ("none" if not singular else "") + "</p>")
    out += [finding_html(f, "this configuration") for f in singular]
    out.append("</div>")
    return "".join(out)


def system_html(s: System) -> str:
    """The notebook view of a system: its summary and (one configuration) its
    analysis."""
    title = f"{s.name}: {s.description}" if s.description else (s.name or "System")
    if s.batch_shape:
        return (f"<p><b>{_esc(title)}</b>: {s.n} joint rates, {s.k} constraints, {s.m} task "
                f"components, batch {_esc(s.batch_shape)}</p>")
    return analysis_html(s.analyze(), title=title, system=s)


# ------------------------------------------------------------------ sweeps
def _index_rows(r: Any) -> list[list[object]]:
    rows: list[list[object]] = []
    for name, v in r.values.items():
        vals = np.where(np.asarray(r.failed), np.nan, np.asarray(v, dtype=float))
        ok = vals[np.isfinite(vals)]
        if ok.size:
            i = int(np.nanargmax(np.where(np.isfinite(vals), vals, np.nan)))
            rows.append([name, _fmt(float(ok.min())), _fmt(float(ok.mean())),
                         _fmt(float(ok.max())), i])
        else:
            rows.append([name, "-", "-", "-", "-"])
    return rows


def format_sweep(r: Any) -> str:
    """A sweep result in a few lines: points, failures and each index's range."""
    pts = np.asarray(r.points)
    n_failed = int(np.sum(r.failed))
    lines = [f"Sweep of {pts.shape[0]} point(s) in {pts.shape[1] if pts.ndim > 1 else 1} "
             f"coordinate(s): {pts.shape[0] - n_failed} analysed, {n_failed} failed "
             f"({r.computed_chunks} chunk(s) computed, {r.loaded_chunks} loaded)"]
    width = max((len(n) for n in r.values), default=5)
    lines.append(f"  {'index':{width}s}  {'min':>10s} {'mean':>10s} {'max':>10s}  at point")
    for name, lo, mean, hi, at in _index_rows(r):
        lines.append(f"  {name:{width}s}  {lo:>10s} {mean:>10s} {hi:>10s}  {at}")
    for i, msg in list(r.errors.items())[:3]:
        lines.append(f"  failed at point {i}: {msg}")
    if len(r.errors) > 3:
        lines.append(f"  … and {len(r.errors) - 3} more failure(s) (see .errors)")
    return "\n".join(lines)


def _svg_line(x: np.ndarray, y: np.ndarray, *, width: int = 220, height: int = 80) -> str:
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 2:
        return ""
    xs, ys = x[ok], y[ok]
    x0, x1 = float(xs.min()), float(xs.max())
    y0, y1 = float(ys.min()), float(ys.max())
    sx = (width - 8) / (x1 - x0 or 1.0)
    sy = (height - 8) / (y1 - y0 or 1.0)
    pts = " ".join(f"{4 + (a - x0) * sx:.1f},{height - 4 - (b - y0) * sy:.1f}"
                   for a, b in zip(xs, ys, strict=True))
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
            f'role="img"><rect width="{width}" height="{height}" fill="none" stroke="#ddd"/>'
            f'<polyline points="{pts}" fill="none" stroke="#1f77b4" stroke-width="1.5"/>'
            "</svg>")


def sweep_html(r: Any) -> str:
    """The notebook view of a sweep: the index table and, for a one-coordinate sweep,
    the first index against the coordinate."""
    pts = np.asarray(r.points)
    head = format_sweep(r).splitlines()[0]
    pic = ""
    if pts.ndim == 2 and pts.shape[1] == 1 and r.values:
        name = next(iter(r.values))
        y = np.where(np.asarray(r.failed), np.nan, np.asarray(r.values[name], dtype=float))
        line = _svg_line(pts[:, 0], y)
        pic = f"<div><small>{_esc(name)} against the coordinate</small><br>{line}</div>" if line else ""
    return ('<div style="display:flex;gap:12px;align-items:flex-start"><div>'
            f"<b>{_esc(head)}</b>"
            + _table(_index_rows(r), ("index", "min", "mean", "max", "best at"))
            + f"</div>{pic}</div>")
