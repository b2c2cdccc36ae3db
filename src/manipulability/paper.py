"""Reproduce every example of the paper's Section IV in one go (``manip paper``).

:func:`reproduce` writes, into one folder,

* the figures: Fig. 5 (planar two-finger grasp, with and without pivoting),
  Figs. 6, 7, 8 (planar 3-RPR: stable, unstable, near-unstable) and Figs. 9–11
  (the three Gough–Stewart cases of IV-C);
* a table of our numbers beside the paper's, as Markdown (``table.md``, with
  the notes), CSV (``table.csv``) and JSON (``table.json``).

The table is written first, then each figure as soon as it is drawn (through a
temporary file renamed into place), so an interrupted run keeps every finished
file and never leaves a half-written one.

Honesty notes (also written into ``table.md``): the paper prints no dimensions
for Figs. 4–8, so those geometries are ours and the comparison is qualitative;
for IV-C it omits the platform's height, placement and leg pairing, our choices
are in ``docs/platforms.md`` and nothing is fitted. No printed IV-C triple is
reproduced, and the printed 0.29 of case 2 cannot be: with unit-norm leg rates
every axis of a six-leg platform's translational ellipsoid is at least
``1/√6 ≈ 0.408``.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._files import atomic_write
from .errors import InputError

__all__ = ["FIGURES", "PAPER_CASE3_AXIS", "PAPER_CASE3_CONDITION", "PaperRow", "PaperRun",
           "comparison_rows", "reproduce"]

#: Longest axis of case 3 printed in Section IV-C (world axes, sign arbitrary).
PAPER_CASE3_AXIS = (-0.54, 0.12, -0.83)
#: Condition number of case 3 printed in Section IV-C.
PAPER_CASE3_CONDITION = 3.78

#: File stems of the figures :func:`reproduce` writes, in order.
FIGURES = ("fig5_two_finger_grasp", "fig6_3rpr_stable", "fig7_3rpr_unstable",
           "fig8_3rpr_near_unstable", "fig9_stewart_case1", "fig10_stewart_case2",
           "fig11_stewart_case3")

FORMATS = ("png", "svg", "pdf")

NOTES = (
    "Figs. 4–8: the paper prints no dimensions; the geometries are ours "
    "(examples/planar_two_finger.py, docs/platforms.md), so these rows compare the "
    "qualitative result the paper states.",
    "Section IV-C: the paper omits the platform's height, its placement over the base and "
    "the leg pairing. Our choices (docs/platforms.md): the top plate is the medial triangle "
    "of the base (sides √5/2 ≈ 1.12, 1.12, 1 — the printed ones) forming the octahedron of "
    "Fig. 3, the task point at height 1, cases 2 and 3 rotated about the task point. "
    "Nothing is fitted to the printed numbers, and none of the printed triples is reproduced.",
    "Lower bound: with unit-norm leg rates every principal axis of a six-leg platform's "
    "translational velocity ellipsoid is at least 1/√6 ≈ 0.408 long (a pure translation u "
    "needs leg rates e_i·u, of norm ≤ √6), so the paper's 0.29 for case 2 cannot come from "
    "the stated definitions.",
    "Task point: eq. (37) as printed drops the L_it × ω terms and gives the velocity of the "
    "centroid of the leg tips; 'ours' is the named task point through eq. (4). The "
    "as-printed lengths are listed too.",
)


@dataclass(frozen=True)
class PaperRow:
    """One line of the comparison table.

    Attributes
    ----------
    example : str
        Paper section / figure (e.g. ``"IV-C case 2"``).
    quantity : str
    ours : str
        Our value, formatted.
    paper : str
        The paper's printed value or statement.
    agrees : str
        ``"yes"``, ``"no"`` or ``"qualitative"`` with a short reason.
    """

    example: str
    quantity: str
    ours: str
    paper: str
    agrees: str


@dataclass(frozen=True)
class PaperRun:
    """What :func:`reproduce` wrote.

    Attributes
    ----------
    outdir : Path
    figures : tuple of Path
        In the order of :data:`FIGURES`.
    tables : tuple of Path
        ``table.md``, ``table.csv``, ``table.json``.
    rows : tuple of PaperRow
    """

    outdir: Path
    figures: tuple[Path, ...]
    tables: tuple[Path, ...]
    rows: tuple[PaperRow, ...]


def _paper_lengths(case: Any) -> list[float]:
    """The principal-axis lengths the paper prints for a Section IV-C case."""
    return list(case.reference["paper_lengths"]["value"])


def _triple(v: Any, digits: int = 3) -> str:
    return "{" + ", ".join("∞" if np.isinf(x) else f"{float(x):.{digits}f}" for x in v) + "}"


#: A computed unit direction ``u`` is "along x" when ``|u_x| >= 1 - _ALIGN_ATOL``: a
#: reading of an axis the analysis returned, not a rank decision (those are made,
#: with their margins, by :func:`manipulability.analyze`).
_ALIGN_ATOL = 1e-6


def _along_x(u: Any) -> bool:
    return bool(abs(float(np.asarray(u)[0])) >= 1.0 - _ALIGN_ATOL)


def _vec(v: Any, digits: int = 2) -> str:
    return "[" + " ".join(f"{float(x):+.{digits}f}" for x in v) + "]"


# ------------------------------------------------------------------------- models
def _two_finger_grasps() -> tuple[Any, Any, dict[bool, Any]]:
    """The Fig. 4–5 grasp: (pivoting, welded, eqs. 31–32 as printed by pivoting)."""
    from .mechanisms.grasp import paper_two_finger_as_printed, paper_two_finger_grasp

    printed = {piv: paper_two_finger_as_printed(pivoting=piv) for piv in (True, False)}
    return (paper_two_finger_grasp(pivoting=True), paper_two_finger_grasp(pivoting=False),
            printed)


def _grasp_rows() -> list[PaperRow]:
    from .analysis import analyze

    piv, weld, printed = _two_finger_grasps()
    rows = []
    for name, g, lit, paper in (
        ("with pivoting", piv, printed[True], "2-D ellipse: v_T in both x and y"),
        ("no pivoting", weld, printed[False], "degenerate: a horizontal segment (x only)"),
    ):
        res = g.analyze()
        e = res.velocity_ellipsoid
        el = analyze(*lit).velocity_ellipsoid
        ax = np.asarray(e.axes)[:, 0]
        # degenerate or not is the analysis' rank decision; its margin says how clear
        degenerate = int(res.n_degenerate) > 0
        margin = float(res.decisions["manipulability"].margin)
        shape = ("segment along " + ("x" if _along_x(ax) else _vec(ax))
                 if degenerate else "2-D ellipse")
        ok = not degenerate if name == "with pivoting" else degenerate and _along_x(ax)
        rows.append(PaperRow("IV-A Fig. 5", f"velocity ellipse, {name}",
                             f"{shape} (rank decision margin x{margin:.2g}), semi-axes "
                             f"{_triple(e.lengths)} (eqs. 31–32 as printed: "
                             f"{_triple(el.lengths)})", paper,
                             "yes (qualitative)" if ok else "no"))
    return rows


def _planar_rows() -> list[PaperRow]:
    from .mechanisms import planar_platform as pp
    from .mechanisms.planar_platform import FIG7_PASSIVE_MOTION

    rows = []
    confs = pp.fig6_configurations()
    stable = [not c.jacobians().analyze().kinds for c in confs]
    rows.append(PaperRow("IV-B Fig. 6", "configurations stable and non-singular",
                         f"{sum(stable)} of {len(confs)}", "all stable, non-singular",
                         "yes (qualitative)" if all(stable) else "no"))
    conf = pp.fig7_configuration()
    jac = conf.jacobians()
    res = jac.analyze()
    u = np.asarray(res.unstable_directions)[:, 0]
    v = np.asarray(jac.J_T) @ FIG7_PASSIVE_MOTION
    unres = np.asarray(res.statics([1.0, 0.0]).unresisted)
    margin = float(res.decisions["unstable"].margin)
    rows.append(PaperRow("IV-B Fig. 7", "unstable; passive-only motion θ̇1 = θ̇2 = −θ̇3 = 1",
                         f"unstable: {bool(res.is_unstable)} (rank decision margin "
                         f"x{margin:.2g}), infinite axis {_vec(u)}, task "
                         f"velocity of the witness {_vec(v)}, x force unresisted "
                         f"{_vec(unres)}",
                         "pure horizontal motion with passive joints only; cannot resist x force",
                         "yes" if bool(res.is_unstable) and _along_x(u) else "no"))
    offsets = (0.2, 0.1, 0.05, 0.01)
    lens = [c.jacobians().analyze().velocity_ellipsoid.lengths for c in pp.fig8_configurations(offsets)]
    ratio = ", ".join(f"δ={d:g}: {float(l[0] / l[1]):.3g}" for d, l in zip(offsets, lens, strict=True))
    grows = all(float(a[0]) < float(b[0]) for a, b in itertools.pairwise(lens))
    rows.append(PaperRow("IV-B Fig. 8", "near unstable: longest/shortest axis vs offset δ",
                         ratio, "x motion much larger than y; infinite at Fig. 7",
                         "yes (qualitative)" if grows else "no"))
    return rows


def _stewart_rows() -> list[PaperRow]:
    from .mechanisms.stewart import paper_stewart_cases, translational_axis_lower_bound

    cases = paper_stewart_cases()
    printed = paper_stewart_cases(task="as_printed")
    bound = translational_axis_lower_bound()
    rows = []
    for case, lit in zip(cases, printed, strict=True):
        e = case.analyze().velocity_ellipsoid
        el = lit.analyze().velocity_ellipsoid
        close = bool(np.allclose(e.lengths, _paper_lengths(case), rtol=0.05))
        note = "yes" if close else "no"
        if min(_paper_lengths(case)) < bound:
            note = f"no — {min(_paper_lengths(case))} < 1/√6 = {bound:.3f}, unreachable"
        rows.append(PaperRow(f"IV-C {case.name}", f"axis lengths ({case.description})",
                             f"{_triple(e.lengths)} (eq. 37 as printed: {_triple(el.lengths)})",
                             _triple(_paper_lengths(case), 2), note))
    e3 = cases[2].analyze().velocity_ellipsoid
    cond = float(e3.condition_number)
    rows.append(PaperRow("IV-C case 3", "condition number", f"{cond:.3f}",
                         f"{PAPER_CASE3_CONDITION}",
                         "yes" if abs(cond - PAPER_CASE3_CONDITION) < 0.05 else "no"))
    ax = np.asarray(e3.axes)[:, 0]
    pa = np.asarray(PAPER_CASE3_AXIS) / np.linalg.norm(PAPER_CASE3_AXIS)
    ax = ax * np.sign(float(ax @ pa) or 1.0)
    angle = float(np.degrees(np.arccos(np.clip(abs(float(ax @ pa)), 0.0, 1.0))))
    rows.append(PaperRow("IV-C case 3", "longest axis (world, sign arbitrary)",
                         f"{_vec(ax)} ({angle:.0f}° from the paper's)", _vec(PAPER_CASE3_AXIS),
                         "yes" if angle < 5 else "no"))
    rows.append(PaperRow("IV-C", "lower bound on every axis, any 6-leg platform",
                         f"1/√6 = {bound:.3f}", "(not stated)", "—"))
    return rows


def comparison_rows() -> tuple[PaperRow, ...]:
    """Every row of the comparison table (our numbers beside the paper's)."""
    return tuple(_grasp_rows() + _planar_rows() + _stewart_rows())


# ------------------------------------------------------------------------ figures
def _suptitle(fig: Any, title: str) -> None:
    from .plot import _suptitle as wrap

    wrap(fig, title)


def _figure(figsize: tuple[float, float]) -> Any:
    from .plot import _matplotlib

    _matplotlib()
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _fig5() -> Any:
    from .plot import _findings_title, plot_planar_grasp

    piv, weld, _ = _two_finger_grasps()
    fig = _figure((11.0, 5.6))
    for k, (g, name) in enumerate(((piv, "with pivoting at the contacts"),
                                   (weld, "without pivoting (welded contacts)"))):
        ax = fig.add_subplot(1, 2, k + 1)
        plot_planar_grasp(g, ax=ax, velocity_scale=1.0, force_scale=0.1,
                          title=f"{name}\n{_findings_title(g.analyze())}")
    _suptitle(fig, "Fig. 5 — two 2R fingers holding a bar: velocity (solid) and force (dashed) "
                 "ellipses of the bar's midpoint")
    return fig


def _fig6() -> Any:
    from .mechanisms.planar_platform import fig6_configurations
    from .plot import plot_3rpr

    fig = _figure((11.0, 11.0))
    for k, conf in enumerate(fig6_configurations()):
        plot_3rpr(conf, ax=fig.add_subplot(2, 2, k + 1), velocity_scale=0.5, force_scale=0.2)
    _suptitle(fig, "Fig. 6 — planar 3-RPR, stable configurations (our geometries): velocity and "
                 "force ellipses of the platform centre")
    return fig


def _fig7() -> Any:
    from .mechanisms.planar_platform import fig7_configuration
    from .plot import plot_3rpr

    fig = _figure((7.0, 7.4))
    plot_3rpr(fig7_configuration(), ax=fig.add_subplot(1, 1, 1))
    _suptitle(fig, "Fig. 7 — unstable: the platform moves in x with every leg locked\n"
                 "(velocity ellipse infinite in x, force ellipse degenerate in x)")
    return fig


def _fig8() -> Any:
    from .mechanisms.planar_platform import fig8_configurations
    from .plot import plot_3rpr

    fig = _figure((12.0, 6.0))
    plot_3rpr(fig8_configurations([0.1])[0], ax=fig.add_subplot(1, 2, 1), force=False,
              velocity_scale=0.2)
    deltas = np.geomspace(1e-3, 0.5, 40)
    lens = np.array([c.jacobians().analyze().velocity_ellipsoid.lengths
                     for c in fig8_configurations(deltas)])
    ax = fig.add_subplot(1, 2, 2)
    ax.loglog(deltas, lens[:, 0], color="tab:blue", lw=2, label="longest semi-axis (→ x)")
    ax.loglog(deltas, lens[:, 1], color="tab:green", lw=2, label="shortest semi-axis")
    ax.loglog(deltas, lens[-1, 0] * deltas[-1] / deltas, color="0.5", ls=":", label="∝ 1/δ")
    ax.set_xlabel("sideways offset δ from the unstable pose of Fig. 7")
    ax.set_ylabel("velocity semi-axis length")
    ax.grid(True, which="both", lw=0.4, alpha=0.5)
    ax.legend(fontsize=8)
    ax.set_title("approaching Fig. 7 the ellipse grows without bound in x", fontsize=10)
    _suptitle(fig, "Fig. 8 — nearly unstable 3-RPR (δ = 0.1): the x motion is much larger than y")
    return fig


def _stewart_fig(index: int) -> Callable[[], Any]:
    def make() -> Any:
        from .mechanisms.stewart import paper_stewart_cases
        from .plot import plot_ellipsoid_3d, plot_principal_ellipses, plot_stewart

        case = paper_stewart_cases()[index]
        e = case.analyze().velocity_ellipsoid
        fig = _figure((13.0, 11.0))
        grid = fig.add_gridspec(2, 2, height_ratios=(1.7, 1.0))
        plot_ellipsoid_3d(e, ax=fig.add_subplot(grid[0, 0], projection="3d"),
                          title=f"velocity ellipsoid: ours {_triple(e.lengths)}, "
                                f"paper {_triple(_paper_lengths(case), 2)}")
        plot_stewart(case.mechanism, case.extras["position"], case.extras["rotation"], ellipsoid=e,
                     ax=fig.add_subplot(grid[0, 1], projection="3d"),
                     title="the platform (our geometry, height 1)")
        plot_principal_ellipses(e, ax=fig.add_subplot(grid[1, :]),
                                reference_lengths=_paper_lengths(case),
                                reference_label="paper's printed lengths",
                                title="principal-plane ellipses, true shape")
        _suptitle(fig, f"Fig. {9 + index} — Gough–Stewart IV-C {case.name}: {case.description}; "
                       "translation of the task point per unit leg-rate norm")
        return fig

    return make


_MAKERS: dict[str, Callable[[], Any]] = {
    "fig5_two_finger_grasp": _fig5, "fig6_3rpr_stable": _fig6, "fig7_3rpr_unstable": _fig7,
    "fig8_3rpr_near_unstable": _fig8, "fig9_stewart_case1": _stewart_fig(0),
    "fig10_stewart_case2": _stewart_fig(1), "fig11_stewart_case3": _stewart_fig(2),
}


# ------------------------------------------------------------------------- output
def _write(path: Path, write: Callable[[Path], None]) -> None:
    """:func:`~manipulability._files.atomic_write`, every failure an :class:`InputError`
    (one line: which file and why)."""
    try:
        atomic_write(path, write)
    except OSError as exc:
        raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None


def _text_writer(text: str) -> Callable[[Path], None]:
    def write(p: Path) -> None:
        p.write_text(text, encoding="utf-8")

    return write


def _figure_writer(fig: Any, *, dpi: int, fmt: str) -> Callable[[Path], None]:
    def write(p: Path) -> None:
        fig.savefig(p, dpi=dpi, format=fmt)

    return write


def _markdown(rows: tuple[PaperRow, ...]) -> str:
    out = ["# Section IV of Wen & Wilfinger, reproduced", "",
           "| example | quantity | ours | paper | agrees |", "|---|---|---|---|---|"]
    for r in rows:
        cells = [c.replace("|", "\\|") for c in (r.example, r.quantity, r.ours, r.paper, r.agrees)]
        out.append("| " + " | ".join(cells) + " |")
    out += ["", "## Notes", ""] + [f"- {n}" for n in NOTES]
    return "\n".join(out) + "\n"


def _csv(rows: tuple[PaperRow, ...]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["example", "quantity", "ours", "paper", "agrees"])
    for r in rows:
        w.writerow([r.example, r.quantity, r.ours, r.paper, r.agrees])
    return buf.getvalue()


def _json(rows: tuple[PaperRow, ...]) -> str:
    from .mechanisms.stewart import paper_stewart_cases

    cases = paper_stewart_cases()
    numbers = []
    for case in cases:
        e = case.analyze().velocity_ellipsoid
        numbers.append({"case": case.name, "description": case.description,
                        "lengths": [float(x) for x in e.lengths],
                        "paper_lengths": list(_paper_lengths(case)),
                        "condition_number": float(e.condition_number),
                        "longest_axis": [float(x) for x in np.asarray(e.axes)[:, 0]]})
    doc = {"schema": "manipulability.paper", "schema_version": 1,
           "rows": [r.__dict__ for r in rows], "stewart_iv_c": numbers,
           "paper_case3": {"condition_number": PAPER_CASE3_CONDITION,
                           "longest_axis": list(PAPER_CASE3_AXIS)},
           "notes": list(NOTES)}
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def _iter_figures(names: tuple[str, ...]) -> Iterator[tuple[str, Any]]:
    for name in names:
        yield name, _MAKERS[name]()


def reproduce(outdir: str | os.PathLike[str], *, fmt: str = "png", dpi: int = 110,
              figures: tuple[str, ...] = FIGURES,
              progress: Callable[[Path], None] | None = None) -> PaperRun:
    """Write the Section IV figures and comparison tables into ``outdir``.

    Parameters
    ----------
    outdir : path
        Created if missing; existing files of the same names are replaced.
    fmt : {"png", "svg", "pdf"}
    dpi : int
        Resolution of PNG files.
    figures : tuple of str
        A subset of :data:`FIGURES` (default all).
    progress : callable, optional
        Called with each file's path right after it is written.

    Returns
    -------
    PaperRun

    Raises
    ------
    InputError
        Unknown format or figure name, or ``outdir`` is not a writable folder.
    """
    if fmt not in FORMATS:
        raise InputError(f"unknown figure format {fmt!r}; expected one of: {', '.join(FORMATS)}")
    unknown = [f for f in figures if f not in _MAKERS]
    if unknown:
        raise InputError(f"unknown figure {unknown[0]!r}; expected some of: {', '.join(FIGURES)}")
    if not (isinstance(dpi, int) and 10 <= dpi <= 1200):
        raise InputError(f"dpi must be an integer in 10..1200; got {dpi!r}")
    out = Path(outdir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output folder {str(out)!r}: "
                         f"{exc.strerror or exc}") from None
    if not out.is_dir():  # pragma: no cover - mkdir(exist_ok) raises first
        raise InputError(f"{str(out)!r} is not a folder")
    rows = comparison_rows()
    tables = []
    for name, text in (("table.md", _markdown(rows)), ("table.csv", _csv(rows)),
                       ("table.json", _json(rows))):
        path = out / name
        _write(path, _text_writer(text))
        tables.append(path)
        if progress:
            progress(path)
    written = []
    for name, fig in _iter_figures(tuple(figures)):
        path = out / f"{name}.{fmt}"
        _write(path, _figure_writer(fig, dpi=dpi, fmt=fmt))
        written.append(path)
        if progress:
            progress(path)
    return PaperRun(outdir=out, figures=tuple(written), tables=tuple(tables), rows=rows)
