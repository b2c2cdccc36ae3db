"""Plain-text and JSON reports of an :class:`~manipulability.Analysis`."""

from __future__ import annotations

from typing import Any

import numpy as np

from .analysis import Analysis, Statics, _ellipsoid_dict
from .ellipsoid import Ellipsoid
from .limits import mixed_units_note

#: Version of the JSON document ``manip analyze --format json`` prints.
SCHEMA_VERSION = 1

__all__ = ["SCHEMA_VERSION", "analysis_document", "format_analysis"]


def _fmt(x: float) -> str:
    if np.isinf(x):
        return "inf"
    if np.isnan(x):
        return "nan"
    return f"{x:.6g}"


def _vec(v: np.ndarray) -> str:
    return "[" + " ".join(f"{float(x):+.4f}" for x in v) + "]"


def _ellipsoid_lines(title: str, e: Ellipsoid) -> list[str]:
    labels = e.labels or tuple(f"x{i}" for i in range(e.dim))
    lines = [f"{title} ({e.kind} ellipsoid; components {', '.join(labels)})"]
    for i in range(e.dim):
        lines.append(f"  axis {i + 1}: length {_fmt(float(e.lengths[i])):>10}  "
                     f"direction {_vec(np.asarray(e.axes)[:, i])}")
    lines.append(f"  measure (product of lengths) {_fmt(float(e.measure))}, "
                 f"condition number {_fmt(float(e.condition_number))}, "
                 f"isotropy {_fmt(float(e.isotropy))}")
    return lines


def _with_unit_note(res: Analysis, notes: tuple[str, ...]) -> tuple[str, ...]:
    """``notes`` and, for a task mixing angular and linear components without a task
    weight, the note that its condition number depends on the unit of length."""
    extra = mixed_units_note(res.task_labels, res.task_weight)
    return tuple(notes) + ((extra,) if extra else ())


def format_analysis(res: Analysis, *, title: str = "", notes: tuple[str, ...] = (),
                    statics: Statics | None = None) -> str:
    """A readable report of one configuration."""
    sh = res.shape
    out: list[str] = []
    if title:
        out += [title, "=" * len(title)]
    out.append(f"{sh['n']} joint rates ({sh['n_a']} active, {sh['n_p']} passive), "
               f"{sh['k']} constraints, {sh['m']} task components; rank tolerance "
               f"rtol = {res.rtol:.1e}")
    out += [f"note: {n}" for n in _with_unit_note(res, notes)]
    out.append("")
    out += _ellipsoid_lines("Velocity manipulability", res.velocity_ellipsoid)
    out.append("")
    out += _ellipsoid_lines("Force manipulability", res.force_ellipsoid)
    out.append("")
    out.append("eq. (24) closed form " + ("valid: J̄_T is the ellipsoid's generator"
                                          if res.closed_form_valid else
                                          "NOT valid here (J_Cp rank-deficient or tall, or "
                                          "active rates restricted): the ellipsoid comes from "
                                          "definition (20)"))
    out.append("")
    findings = res.singularities
    if not findings:
        out.append("Singularities: none (every rank decision below is full or as expected)")
    else:
        out.append("Singularities:")
        for f in findings:
            out.append(f"- {f.message}")
            for j in range(f.basis.shape[1]):
                out.append(f"    {f.space} {_vec(f.basis[:, j])}")
            out.append(f"    decided on {f.decision.describe()}")
    out.append("")
    out.append("Rank decisions:")
    for d in res.decisions.values():
        out.append(f"  {d.describe()}")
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


def analysis_document(res: Analysis, *, model: str = "", description: str = "",
                      notes: tuple[str, ...] = (), statics: Statics | None = None,
                      reference: dict[str, Any] | None = None) -> dict[str, Any]:
    """The JSON document of ``manip analyze --format json`` (schema version
    :data:`SCHEMA_VERSION`)."""
    doc: dict[str, Any] = {"schema": "manipulability.analysis", "schema_version": SCHEMA_VERSION,
                           "model": model, "description": description,
                           "notes": list(_with_unit_note(res, notes))}
    doc.update(res.to_dict())
    doc["internal_force_ellipsoid"] = _ellipsoid_dict(res.internal_force_ellipsoid())
    if statics is not None:
        doc["statics"] = {
            "f_T": statics.f_T.tolist(), "tau": statics.tau.tolist(), "f_C": statics.f_C.tolist(),
            "unresisted": statics.unresisted.tolist(), "residual": float(statics.residual),
            "n_indeterminate": int(statics.n_indeterminate),
        }
    if reference:
        doc["reference"] = reference
    return doc
