"""Drawing capacity polytopes (2-D and 3-D), over a mechanism or beside an ellipsoid.

Thin functions in the style of :mod:`manipulability.plot`: they take a
:class:`~manipulability.polytope.Polytope` (computed before) and an Axes, draw, and
return the Axes; matplotlib is imported lazily. A polytope is drawn at ``center``
(the task point) with ``scale`` (drawing units per task unit), so it can share the
scale of the ellipses drawn by :func:`manipulability.plot.plot_planar_mechanism`.

Unbounded directions are drawn as a band ``inf_length`` long with arrowheads; a flat
polytope as the segment or polygon it is.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError
from .plot import _axes
from .polytope import Polytope

__all__ = ["draw_polygon", "draw_polytope_3d"]


def _check(polytope: Polytope, m: int) -> None:
    if not isinstance(polytope, Polytope):
        raise InputError(f"expected a Polytope; got {type(polytope).__name__}")
    if polytope.m != m:
        raise InputError(f"this drawing needs a {m}-component polytope; got {polytope.m} "
                         f"({', '.join(polytope.labels)}): restrict the task first "
                         "(System.with_task)")


def _extent(polytope: Polytope) -> float:
    return float(max(np.max(np.abs(polytope.vertices), initial=0.0), 1e-12))


def draw_polygon(polytope: Polytope, *, center: ArrayLike = (0.0, 0.0), scale: float = 1.0,
                 ax: Any = None, color: str | None = None, linestyle: str = "-",
                 label: str | None = None, inf_length: float | None = None,
                 fill: bool = True, alpha: float = 0.15) -> Any:
    """Draw a 2-D polytope: a polygon, a segment, a point, or a band when unbounded.

    Parameters
    ----------
    polytope : Polytope
        Two components.
    center : array_like, shape (2,)
    scale : float
        A task-space length ``L`` is drawn ``scale · L`` long.
    ax : matplotlib Axes, optional
    color, linestyle, label : matplotlib styling.
    inf_length : float, optional
        Drawn half-length of an unbounded direction (default twice the drawn size of
        the bounded part, or 1).
    fill : bool
    alpha : float
        Fill opacity.
    """
    _check(polytope, 2)
    ax = _axes(ax)
    c = np.asarray(center, dtype=float)
    v = np.asarray(polytope.vertices) * scale
    half = inf_length if inf_length is not None else (2 * _extent(polytope) * scale or 1.0)
    line_kw = {"color": color, "linestyle": linestyle, "lw": 1.6}
    lin = np.asarray(polytope.lineality)
    rays = np.asarray(polytope.rays)
    if rays.shape[1] and not lin.shape[1]:
        # one-sided unbounded: the set cut at ``half`` along its rays, arrows on the rays
        cut = polytope.truncated(half / scale)
        ax = draw_polygon(cut, center=c, scale=scale, ax=ax, color=color,
                          linestyle=linestyle, label=label, fill=fill, alpha=alpha)
        col = ax.lines[-1].get_color() if ax.lines else color
        for e in v:
            for r in rays.T:
                ax.annotate("", xy=c + e + r * half * 1.12, xytext=c + e + r * half * 0.9,
                            arrowprops={"arrowstyle": "-|>", "color": col, "lw": 1.4})
        return ax
    if lin.shape[1] >= 2:
        ax.annotate("unbounded in every direction", c, color=color)
        return ax
    if lin.shape[1] == 1:
        d = lin[:, 0] * half
        ends = v if len(v) == 2 else np.vstack([v[0], v[0]])
        band = np.array([ends[0] - d, ends[1] - d, ends[1] + d, ends[0] + d]) + c
        # the two edges along the unbounded direction, open at both ends (arrowheads)
        (h,) = ax.plot(*np.array([band[0], band[3]]).T, label=label, **line_kw)
        ax.plot(*np.array([band[1], band[2]]).T, **{**line_kw, "color": h.get_color()})
        if fill:
            ax.fill(*band.T, color=h.get_color(), alpha=alpha, lw=0)
        for e in ends:
            for s in (1.0, -1.0):
                ax.annotate("", xy=c + e + s * d * 1.12, xytext=c + e + s * d * 0.9,
                            arrowprops={"arrowstyle": "-|>", "color": h.get_color(),
                                        "lw": 1.4})
        return ax
    if polytope.dim == 0:
        ax.plot(*(v[0] + c), marker="o", ls="none", color=color, label=label)
        return ax
    if polytope.dim == 1:
        ax.plot(*(v + c).T, label=label, marker="|", **line_kw)
        return ax
    order = list(polytope.faces[0])
    poly = v[order] + c
    (h,) = ax.plot(*np.vstack([poly, poly[:1]]).T, label=label, **line_kw)
    if fill:
        ax.fill(*poly.T, color=h.get_color(), alpha=alpha, lw=0)
    return ax


def draw_polytope_3d(polytope: Polytope, *, center: ArrayLike = (0.0, 0.0, 0.0),
                     scale: float = 1.0, ax: Any = None, color: str = "tab:orange",
                     alpha: float = 0.25, edges: bool = True, label: str | None = None) -> Any:
    """Draw a 3-D polytope as shaded facets (a flat one as its polygon or segment).

    Parameters
    ----------
    polytope : Polytope
        Three components, bounded (an unbounded one raises: draw a section).
    center : array_like, shape (3,)
    scale : float
    ax : 3-D matplotlib Axes, optional
    color : str
    alpha : float
    edges : bool
        Draw the facet edges.
    label : str, optional
    """
    _check(polytope, 3)
    if not polytope.bounded:
        raise InputError("draw_polytope_3d draws bounded polytopes; this one is unbounded "
                         f"along {polytope.lineality.shape[1]} direction(s)")
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax = _axes(ax, projection="3d")
    c = np.asarray(center, dtype=float)
    v = np.asarray(polytope.vertices) * scale + c
    if polytope.dim <= 1:
        ax.plot(*v.T, color=color, lw=2, label=label)
        return ax
    polys = [v[list(f)] for f in polytope.faces]
    coll = Poly3DCollection(polys, facecolor=color, alpha=alpha,
                            edgecolor=color if edges else "none", linewidth=0.6)
    ax.add_collection3d(coll)
    if label:
        ax.plot([], [], color=color, lw=6, alpha=0.5, label=label)
    ax.auto_scale_xyz(*[(float(v[:, i].min()), float(v[:, i].max())) for i in range(3)])
    return ax
