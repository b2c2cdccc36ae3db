"""Figures of studies: maps, paths, designs. Each function takes computed data and
an Axes (``ax=None`` makes one), draws, and returns the Axes; matplotlib is imported
on first use (the ``plot`` extra)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..plot import _axes, _matplotlib, mechanism_drawing

FloatArray = NDArray[np.float64]

__all__ = ["draw_mechanism", "map_figure", "plot_design", "plot_map", "plot_map_3d",
           "plot_path"]

#: Colours of the loci (unstable red, unmanipulable orange, boundary black).
LOCUS_STYLE: dict[str, dict[str, Any]] = {
    "unstable": {"color": "#d62728", "lw": 2.2, "label": "unstable singularity"},
    "unmanipulable": {"color": "#ff7f0e", "lw": 2.2, "ls": "--",
                                 "label": "unmanipulable singularity"},
               "boundary": {"color": "k", "lw": 1.6, "label": "reachable boundary"}}


def draw_mechanism(mechanism: Any, q: Any, *, ax: Any = None, axes: tuple[int, int] = (0, 1),
                   label: str | None = "reference pose") -> Any:
    """Draw a mechanism's bodies and joints at ``q`` as lines in the world plane of
    ``axes`` (grey; the task point as ``+``)."""
    ax = _axes(ax)
    d = mechanism_drawing(mechanism, np.asarray(q))
    i, j = axes
    first = True
    for pts in [*d["links"], *d["bodies"]]:
        p = np.asarray(pts)
        if len(p) > 2:
            p = np.vstack([p, p[:1]])
        ax.plot(p[:, i], p[:, j], color="0.25", lw=2.0, alpha=0.8, zorder=6,
                label=label if first else None, solid_capstyle="round")
        first = False
    jt = np.asarray(d["joints"])
    if len(jt):
        ax.plot(jt[:, i], jt[:, j], ls="none", marker="o", ms=4.5, mfc="white", mec="0.25",
                zorder=7)
    g = np.asarray(d["ground"])
    if len(g):
        ax.plot(g[:, i], g[:, j], ls="none", marker="^", ms=9, mfc="0.6", mec="0.2", zorder=7)
    t = d["task_point"]
    ax.plot([t[i]], [t[j]], ls="none", marker="+", ms=11, mew=2, color="k", zorder=8)
    return ax


def _world_axes(wmap: Any) -> tuple[int, int] | None:
    """World-coordinate axes of a task map's two varying components, when both are
    positions (then the mechanism can be drawn on the map itself)."""
    if wmap.over != "task" or len(wmap.varying) != 2:
        return None
    labs = [wmap.labels[k] for k in wmap.varying]
    if all(lab in ("vx", "vy", "vz") for lab in labs):
        return ("xyz".index(labs[0][1]), "xyz".index(labs[1][1]))
    return None


def plot_map(wmap: Any, index: str = "isotropy", *, ax: Any = None, loci: Sequence[str] = (
        "unstable", "unmanipulable", "boundary"), mechanism: bool = True, cmap: str = "viridis",
             title: str | None = None, values: FloatArray | None = None) -> Any:
    """Heat map of ``index`` over a 2-D map, with the located loci as curves and the
    mechanism at its reference pose (when the map's axes are world positions).

    ``values`` (shape ``wmap.shape``) replaces the map's own values of ``index``
    (e.g. a sweep's, on the same grid)."""
    ax = _axes(ax)
    var = wmap.varying
    if len(var) != 2:
        raise InputError(f"plot_map needs a map with two varying axes; this one has {len(var)}")
    i, j = var
    v = np.asarray(wmap.values[index] if values is None else values, dtype=float)
    v2 = np.squeeze(v.reshape(wmap.shape))
    x, y = wmap.axes[i], wmap.axes[j]
    finite = v2[np.isfinite(v2)]
    vmax = float(np.percentile(finite, 99)) if index == "condition_number" and len(finite) \
        else None
    mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(v2).T, shading="nearest", cmap=cmap,
                         vmax=vmax)
    ax.figure.colorbar(mesh, ax=ax, label=index + (" (99th percentile cap)" if vmax else ""),
                       shrink=0.85)
    for kind in loci:
        loc = wmap.loci.get(kind)
        if loc is None or not len(loc):
            continue
        style: dict[str, Any] = dict(LOCUS_STYLE[kind])
        label = f"{style.pop('label')} ({len(loc)} points)"
        from matplotlib.collections import LineCollection

        if len(loc.segments):
            ax.add_collection(LineCollection(loc.segments, label=label, zorder=4, **style))
        else:
            ax.plot(loc.points[:, i], loc.points[:, j], ls="none", marker=".", ms=4,
                    color=style["color"], label=label, zorder=4)
    world = _world_axes(wmap)
    xlim, ylim = [x.min(), x.max()], [y.min(), y.max()]
    if mechanism and world is not None:
        draw_mechanism(wmap.mechanism, wmap.reference, ax=ax, axes=world)
        d = mechanism_drawing(wmap.mechanism, wmap.reference)
        pts = np.vstack([*d["links"], *d["bodies"], d["ground"], d["task_point"][None]])
        pad = 0.03 * max(np.ptp(x), np.ptp(y))
        xlim = [min(xlim[0], pts[:, world[0]].min() - pad), max(xlim[1], pts[:, world[0]].max() + pad)]
        ylim = [min(ylim[0], pts[:, world[1]].min() - pad), max(ylim[1], pts[:, world[1]].max() + pad)]
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    if world is not None:
        ax.set_aspect("equal")
    ax.set_xlabel(wmap.labels[i])
    ax.set_ylabel(wmap.labels[j])
    fixed = ", ".join(f"{wmap.labels[k]} = {float(wmap.axes[k][0]):.3g}"
                      for k in range(len(wmap.axes)) if k not in var)
    name = getattr(wmap.mechanism, "name", "") or "mechanism"
    ax.set_title(title or f"{name}: {index}" + (f"\n({fixed})" if fixed else ""), fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8,
              frameon=False)
    return ax


def plot_map_3d(wmap: Any, index: str = "isotropy", *, ax: Any = None,
                loci: Sequence[str] = ("unstable", "unmanipulable"), cmap: str = "viridis",
                title: str | None = None, max_points: int = 20000) -> Any:
    """3-D scatter of ``index`` over the reachable nodes of a 3-D map, with the located
    loci as points."""
    if ax is None:
        ax = _axes(None, projection="3d")
    var = wmap.varying
    if len(var) != 3:
        raise InputError(f"plot_map_3d needs three varying axes; this map has {len(var)}")
    pts = wmap.points[:, list(var)]
    v = wmap.values[index].reshape(-1)
    keep = np.flatnonzero(wmap.reachable.reshape(-1))
    if len(keep) > max_points:
        keep = keep[:: int(np.ceil(len(keep) / max_points))]
    sc = ax.scatter(pts[keep, 0], pts[keep, 1], pts[keep, 2], c=v[keep], cmap=cmap, s=6,
                    alpha=0.35, depthshade=False)
    ax.figure.colorbar(sc, ax=ax, label=index, shrink=0.7, pad=0.1)
    for kind in loci:
        loc = wmap.loci.get(kind)
        if loc is None or not len(loc):
            continue
        p = loc.points[:, list(var)]
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], color=LOCUS_STYLE[kind]["color"], s=10,
                   label=f"{LOCUS_STYLE[kind]['label']} ({len(loc)} points)")
    ax.set_xlabel(wmap.labels[var[0]])
    ax.set_ylabel(wmap.labels[var[1]])
    ax.set_zlabel(wmap.labels[var[2]])
    name = getattr(wmap.mechanism, "name", "") or "mechanism"
    ax.set_title(title or f"{name}: {index}", fontsize=10)
    if any(len(wmap.loci.get(k, ())) for k in loci):
        ax.legend(loc="upper left", fontsize=8)
    return ax


def map_figure(wmap: Any, index: str = "isotropy", *, values: FloatArray | None = None) -> Any:
    """The figure ``manip sweep --plot`` writes: a 2-D heat map (with the mechanism
    drawn beside it when the axes are not world positions), or a 3-D scatter."""
    _matplotlib()
    from matplotlib.figure import Figure

    var = wmap.varying
    if len(var) == 3:
        fig = Figure(figsize=(7.5, 6.5), layout="constrained")
        plot_map_3d(wmap, index, ax=fig.add_subplot(1, 1, 1, projection="3d"))
        return fig
    if len(var) != 2:
        raise InputError(f"a map figure needs two or three varying axes; this grid has "
                         f"{len(var)}")
    planar = getattr(wmap.mechanism, "planar", False)
    beside = _world_axes(wmap) is None and planar
    fig = Figure(figsize=(12.0, 6.0) if beside else (7.0, 6.6), layout="constrained")
    ax = fig.add_subplot(1, 2 if beside else 1, 1)
    plot_map(wmap, index, ax=ax, values=values)
    if beside:
        ax2 = fig.add_subplot(1, 2, 2)
        draw_mechanism(wmap.mechanism, wmap.reference, ax=ax2)
        ax2.set_aspect("equal")
        ax2.set_title("the mechanism at the reference pose", fontsize=10)
        ax2.set_xlabel("x")
        ax2.set_ylabel("y")
    return fig


def plot_path(result: Any, *, indices: Sequence[str] | None = None, fig: Any = None) -> Any:
    """Indices and the signed indicators along a path, every event marked (crossings
    as red lines, class changes as dotted lines, unreachable stretches shaded).
    Returns the Figure."""
    _matplotlib()
    from matplotlib.figure import Figure

    names = list(indices or result.values)
    fig = fig or Figure(figsize=(8.0, 2.3 * (len(names) + 1)), layout="constrained")
    axs = fig.subplots(len(names) + 1, 1, sharex=True)
    s = result.s
    for ax, name in zip(axs, names, strict=False):
        ax.plot(s, result.values[name], color="C0", lw=1.6)
        ax.set_ylabel(name)
        if name == "condition_number":
            ax.set_yscale("log")
    ax = axs[-1]
    for k, (kind, f) in enumerate(result.indicators.items()):
        ax.plot(s, f, color=f"C{k + 1}", lw=1.4, label=f"{kind} indicator (signed σ_r/σ₁)")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_ylabel("indicators")
    ax.legend(fontsize=7, loc="best")
    ax.set_xlabel("s (path length)")
    unreachable = ~result.reachable
    for a in axs:
        if np.any(unreachable):
            a.fill_between(s, 0, 1, where=unreachable, color="0.85", transform=a.get_xaxis_transform(),
                           step="mid", label=None)
        for e in result.events:
            style = {"crossing": dict(color="#d62728", lw=1.4),
                     "enter": dict(color="#9467bd", ls=":", lw=1.4),
                     "leave": dict(color="#9467bd", ls=":", lw=1.4)}.get(
                e.kind, dict(color="k", ls="--", lw=1.0))
            a.axvline(e.s, **style)
    top = axs[0]
    for e in result.events:
        what = ", ".join(e.classes) or e.kind
        top.annotate(f"{e.kind}: {what}\ns = {e.s:.6g}", (e.s, 1.0), xycoords=("data", "axes fraction"),
                     xytext=(3, -3), textcoords="offset points", va="top", fontsize=7,
                     color="#d62728" if e.kind == "crossing" else "k")
    fig.suptitle("along the path: indices and singularity indicators", fontsize=10)
    return fig


def plot_design(study: Any, *, ax: Any = None, history_ax: Any = None) -> Any:
    """The objective over one or two design parameters (a line or a heat map), the
    optimum marked; with ``history_ax``, the optimiser's best objective against the
    number of evaluations. Returns ``ax``."""
    ax = _axes(ax)
    names = study.names
    vals = study.scan_values
    if study.scan_axes is not None and len(study.scan_axes) == 1:
        x = study.scan_axes[0]
        ax.plot(x, np.where(np.isfinite(vals), vals, np.nan), color="C0", lw=1.8,
                label="scan (infeasible: gap)")
        ax.axvline(study.x[0], color="#d62728", lw=1.2,
                   label=f"optimum {names[0]} = {study.x[0]:.4g}, {study.objective} = "
                         f"{study.value:.4g}")
        ax.set_xlabel(names[0])
        ax.set_ylabel(study.objective)
    elif study.scan_axes is not None and len(study.scan_axes) == 2:
        x, y = study.scan_axes
        m = ax.pcolormesh(x, y, np.ma.masked_invalid(np.where(np.isfinite(vals), vals, np.nan)).T,
                          shading="nearest", cmap="viridis")
        ax.figure.colorbar(m, ax=ax, label=study.objective + " (blank: infeasible)")
        ax.plot([study.x[0]], [study.x[1]], marker="*", ms=16, mfc="#d62728", mec="w",
                ls="none", label=f"optimum ({study.x[0]:.4g}, {study.x[1]:.4g}): "
                                 f"{study.value:.4g}")
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
    else:
        raise InputError("plot_design draws a scan over one or two parameters; run the "
                         "study with a scan over them")
    ax.set_title(f"{study.family}: {study.objective} over the workspace", fontsize=10)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)
    if history_ax is not None and len(study.history):
        h = np.asarray(study.history, dtype=float)
        best = np.maximum.accumulate(np.where(np.isfinite(h), h, -np.inf))
        history_ax.plot(np.arange(1, len(h) + 1), np.where(np.isfinite(h), h, np.nan), ".",
                        ms=2, color="0.6", label="evaluations")
        history_ax.plot(np.arange(1, len(h) + 1), np.where(np.isfinite(best), best, np.nan),
                        color="C3", lw=1.6, label="best so far")
        history_ax.set_xlabel("evaluation")
        history_ax.set_ylabel(study.objective)
        history_ax.set_title("optimiser history", fontsize=10)
        history_ax.legend(fontsize=8)
    return ax
