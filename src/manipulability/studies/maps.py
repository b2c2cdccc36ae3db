"""Workspace maps: indices over a grid, singularity loci, the reachable boundary.

:func:`workspace_map` assembles a mechanism at every node of a grid of task poses
or active values (one batched assembly per chunk), computes indices and classes
there, and then locates, on every grid edge,

* the **singularity loci** — where a continuous indicator of
  :mod:`~manipulability.studies.indicators` changes sign, by a batched root find
  along the edge (warm-started from the edge's first node), so a locus is a set of
  points *between* grid nodes, to a tolerance, not a set of shaded cells;
* the **reachable boundary** — where the assembly stops converging, by bisection.

In a 2-D map the points of each grid cell are joined into segments (the curves of
the figure). :func:`global_indices` summarises a map: the global conditioning
index, the worst condition number, the fraction near an unstable singularity.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_choice, check_positive
from ..errors import InputError
from ..sweep import INDICES
from . import indicators as ind
from .source import as_builder, point_labels, reference_point, solve

FloatArray = NDArray[np.float64]

__all__ = ["Locus", "WorkspaceMap", "global_indices", "grid_axes", "workspace_map"]

#: Iteration cap of warm-started assemblies (continuation over the grid, along edges).
_WARM_ITER = 20

#: Indices every map computes (the global indices need them).
_BASE_INDICES = ("isotropy", "condition_number")


@dataclass(frozen=True, eq=False)
class Locus:
    """Points located on grid edges where something changes.

    Attributes
    ----------
    kind : {"unstable", "unmanipulable", "boundary"}
    points : ndarray, shape (P, d)
        Located points (every component of a point, fixed ones included).
    q : ndarray, shape (P, n)
        Assembled configurations there (for the boundary: the reachable side).
    edges : ndarray of int, shape (P, 2)
        The two grid nodes (flat indices) of each point's edge.
    width : ndarray, shape (P,)
        Width of the final bracket along the edge (in the units of the points).
    segments : ndarray, shape (S, 2, 2)
        For 2-D maps: the points of each grid cell joined pairwise, in the map's two
        varying axes (empty otherwise).
    """

    kind: str
    points: FloatArray
    q: FloatArray
    edges: NDArray[np.intp]
    width: FloatArray
    segments: FloatArray

    def __len__(self) -> int:
        return len(self.points)


@dataclass(frozen=True, eq=False)
class WorkspaceMap:
    """Indices, classes and loci over a grid (see :func:`workspace_map`).

    Attributes
    ----------
    labels : tuple of str
        Every component of a point (the grid's axes, in order).
    axes : tuple of ndarray
        Coordinates along each component (length 1 for a fixed one).
    values : dict of str to ndarray, shape ``shape``
        Indices at the nodes (``nan`` where unreachable).
    reachable : ndarray of bool, shape ``shape``
    classes : ndarray of int, shape ``shape``
        Class codes (:data:`~manipulability.studies.indicators.CLASS_BITS`; ``-1``
        unreachable).
    q : ndarray, shape (*shape, n)
    loci : dict of str to Locus
    reference : ndarray, shape (n,)
        The configuration the grid was assembled from (drawn on the figures).
    mechanism : Mechanism
    over : str
    """

    labels: tuple[str, ...]
    axes: tuple[FloatArray, ...]
    values: dict[str, FloatArray]
    reachable: NDArray[np.bool_]
    classes: NDArray[np.int64]
    q: FloatArray
    loci: dict[str, Locus]
    reference: FloatArray
    mechanism: Any
    over: str

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def varying(self) -> tuple[int, ...]:
        """Positions of the axes with more than one node."""
        return tuple(i for i, a in enumerate(self.axes) if len(a) > 1)

    @property
    def points(self) -> FloatArray:
        """Every node, ``(N, d)`` in C order."""
        return _product(self.axes)


def _product(axes: Sequence[FloatArray]) -> FloatArray:
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.reshape(-1) for m in mesh], axis=-1)


def grid_axes(builder: Any, axes: Mapping[str, ArrayLike | float]) -> tuple[FloatArray, ...]:
    """One coordinate array per point component: those named in ``axes`` (an array,
    or a number for a fixed value), the others fixed at the reference point."""
    labels = point_labels(builder)
    unknown = sorted(set(axes) - set(labels))
    if unknown:
        raise InputError(f"unknown axis {unknown[0]!r}; the points of this study have "
                         f"components: {', '.join(labels)}")
    ref = reference_point(builder)
    out = []
    for j, lab in enumerate(labels):
        a = np.atleast_1d(np.asarray(axes.get(lab, ref[j]), dtype=float))
        if a.ndim != 1 or not len(a) or not np.all(np.isfinite(a)):
            raise InputError(f"axis {lab!r} must be a finite number or a 1-D array of them")
        out.append(a)
    return tuple(out)


def workspace_map(
    source: Any,
    axes: Mapping[str, ArrayLike | float],
    *,
    over: str | None = None,
    q0: ArrayLike | None = None,
    indices: Sequence[str] = ("isotropy", "condition_number", "min_length"),
    locate: Sequence[str] = ("unstable", "unmanipulable", "boundary"),
    tol: float = 1e-7,
    chunk: int = 4096,
    rtol: float | None = None,
    boundary_rtol: float = 1e-3,
) -> WorkspaceMap:
    """Indices, classes, singularity loci and the reachable boundary over a grid.

    Parameters
    ----------
    source : str, path, Mechanism or MechanismBuilder
        A built-in model, a model file or a mechanism.
    axes : mapping of str to array_like or float
        Grid coordinates per point component (task components for ``over="task"``,
        active joint labels for ``over="active"``); a number fixes a component;
        components not named stay at the reference pose.
    over : {"task", "active", "q"}, optional
        Default ``"task"``.
    q0 : array_like, shape (n,), optional
        Initial guess of every node (selects the assembly mode) and the pose drawn.
    indices : sequence of str
        Indices of :data:`manipulability.sweep.INDICES` (isotropy and condition
        number are always computed).
    locate : sequence of str
        Which loci to locate: ``"unstable"``, ``"unmanipulable"``, ``"boundary"``.
    tol : float
        Width of the final bracket of every located point, in the units of the points.
    boundary_rtol : float
        The reachable boundary is located by bisection on whether the assembly
        converges (each step costs a failing assembly): to ``tol`` or to this fraction
        of the grid edge, whichever is wider.
    chunk : int
        Nodes per batched assembly.
    rtol : float, optional
        Rank tolerance of the classification at the nodes.

    Returns
    -------
    WorkspaceMap
    """
    builder = as_builder(source, over=over, q0=q0)
    labels = point_labels(builder)
    ax = grid_axes(builder, axes)
    # warm starts converge in a few iterations; a point that does not is unreachable
    warm = replace(builder, max_iter=min(builder.max_iter, _WARM_ITER))
    for name in indices:
        check_choice(name, tuple(INDICES), "index")
    for name in locate:
        check_choice(name, ("unstable", "unmanipulable", "boundary"), "locate")
    tol = check_positive(tol, "tol")
    names = tuple(dict.fromkeys((*_BASE_INDICES, *indices)))
    akw = {} if rtol is None else {"rtol": rtol}
    shape = tuple(len(a) for a in ax)
    pts = _product(ax)
    n_nodes, n = len(pts), int(builder.mechanism.n)

    q, conv = _flood(warm, builder, pts, shape, chunk)
    values = {k: np.full(n_nodes, np.nan) for k in names}
    codes = np.full(n_nodes, -1, dtype=np.int64)
    mats: dict[str, FloatArray] = {}
    for start in range(0, n_nodes, int(chunk)):
        sl = slice(start, min(start + int(chunk), n_nodes))
        system = builder.mechanism.jacobians(q[sl])
        ok = conv[sl]
        res = system.analyze(**akw)
        for k in names:
            values[k][sl] = np.where(ok, np.asarray(INDICES[k](res), dtype=float), np.nan)
        codes[sl] = np.where(ok, ind.class_codes(res), -1)
        for k, m in ind.indicator_matrices(system.J_C, system.J_T, system.active).items():
            mats.setdefault(k, np.zeros((n_nodes, *m.shape[1:])))[sl] = m

    edges = _edges(shape)
    loci: dict[str, Locus] = {}
    varying = tuple(i for i, a in enumerate(ax) if len(a) > 1)
    for kind in locate:
        if kind == "boundary":
            loci[kind] = _boundary(warm, pts, q, conv, edges, tol, shape, varying,
                                   boundary_rtol)
        elif kind in mats:
            loci[kind] = _locus(warm, kind, pts, q, conv, mats[kind], edges, tol, shape,
                                varying)
    return WorkspaceMap(labels, ax, {k: v.reshape(shape) for k, v in values.items()},
                        conv.reshape(shape), codes.reshape(shape), q.reshape(*shape, n), loci,
                        np.array(builder.q0), builder.mechanism, builder.over)


def _flood(builder: Any, cold: Any, pts: FloatArray, shape: tuple[int, ...], chunk: int
           ) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Assemble every node by continuation over the grid: outwards from the node
    nearest the reference pose, layer by layer (grid distance), each node warm-started
    from an assembled neighbour — so the map follows the reference pose's assembly
    mode. Nodes no assembled neighbour leads to are tried once from ``q0``."""
    n_nodes, n = len(pts), int(builder.mechanism.n)
    grid = np.array(np.unravel_index(np.arange(n_nodes), shape)).T
    ref = reference_point(builder)
    span = np.array([np.ptp(a) if np.ptp(a) > 0 else 1.0 for a in
                     (pts[:, j] for j in range(pts.shape[1]))])
    start = int(np.argmin(np.sum(((pts - ref) / span) ** 2, axis=1)))
    layer = np.sum(np.abs(grid - grid[start]), axis=1)
    q = np.broadcast_to(np.asarray(builder.q0, dtype=float), (n_nodes, n)).copy()
    conv = np.zeros(n_nodes, dtype=bool)
    tried = np.zeros(n_nodes, dtype=bool)
    idx = np.arange(n_nodes).reshape(shape)
    steps = [np.eye(len(shape), dtype=int)[a] * sgn for a in range(len(shape)) for sgn in (1, -1)]
    for k in range(int(layer.max()) + 1):
        nodes = np.flatnonzero(layer == k)
        guess = np.broadcast_to(np.asarray(builder.q0, dtype=float), (len(nodes), n)).copy()
        have = np.zeros(len(nodes), dtype=bool) if k else np.ones(len(nodes), dtype=bool)
        for step in steps:
            nb = grid[nodes] - step
            inside = np.all((nb >= 0) & (nb < np.array(shape)), axis=1)
            j = np.full(len(nodes), -1)
            j[inside] = idx[tuple(nb[inside].T)]
            use = inside & ~have
            use[inside] &= conv[j[inside]]
            guess[use] = q[j[use]]
            have |= use
        go = nodes[have]
        for s0 in range(0, len(go), int(chunk)):
            part = go[s0:s0 + int(chunk)]
            system, ok = solve(builder, pts[part], guess[have][s0:s0 + int(chunk)])
            q[part], conv[part] = system.q, ok
        tried[go] = True
    rest = np.flatnonzero(~tried)
    for s0 in range(0, len(rest), int(chunk)):
        part = rest[s0:s0 + int(chunk)]
        system, ok = solve(cold, pts[part])
        q[part], conv[part] = system.q, ok
    return q, conv


def _edges(shape: tuple[int, ...]) -> NDArray[np.intp]:
    """Pairs of neighbouring nodes (flat C-order indices), axis by axis."""
    idx = np.arange(int(np.prod(shape))).reshape(shape)
    out = []
    for axis in range(len(shape)):
        if shape[axis] < 2:
            continue
        a = np.take(idx, np.arange(shape[axis] - 1), axis=axis).reshape(-1)
        b = np.take(idx, np.arange(1, shape[axis]), axis=axis).reshape(-1)
        out.append(np.stack([a, b], axis=-1))
    return np.concatenate(out) if out else np.zeros((0, 2), dtype=np.intp)


def _on_edges(builder: Any, pts: FloatArray, q: FloatArray, e: NDArray[np.intp],
              t: FloatArray) -> tuple[Any, NDArray[np.bool_], FloatArray]:
    x = pts[e[:, 0]] + t[:, None] * (pts[e[:, 1]] - pts[e[:, 0]])
    system, ok = solve(builder, x, q[e[:, 0]])
    return system, ok, x


def _locus(builder: Any, kind: str, pts: FloatArray, q: FloatArray, conv: NDArray[np.bool_],
           mat: FloatArray, edges: NDArray[np.intp], tol: float, shape: tuple[int, ...],
           varying: tuple[int, ...]) -> Locus:
    n = q.shape[-1]
    rank = ind.generic_rank(mat[conv]) if conv.any() else 0
    ok = conv[edges[:, 0]] & conv[edges[:, 1]]
    e = edges[ok]
    if not len(e) or rank == 0:
        return _empty(kind, pts.shape[1], n)
    ref = ind.reference(mat[e[:, 0]], rank)
    f_hi = ind.signed_indicator(mat[e[:, 1]], ref)
    # where the two nodes are far apart in q (another assembly mode), follow the first
    # node's mode to the second
    jump = np.linalg.norm(q[e[:, 1]] - q[e[:, 0]], axis=1) > 4 * np.median(
        np.linalg.norm(q[e[:, 1]] - q[e[:, 0]], axis=1)) + 1e-12
    if np.any(jump):
        system, good, _ = _on_edges(builder, pts, q, e[jump], np.ones(int(jump.sum())))
        m = ind.indicator_matrices(system.J_C, system.J_T, system.active)[kind]
        sub = ind.Reference(ref.U[jump], ref.V[jump], ref.scale[jump], ref.margin[jump])
        f_hi[jump] = np.where(good, ind.signed_indicator(m, sub), np.nan)
    hit = (f_hi < 0) & (ref.margin > 1e-6)
    e = e[hit]
    ref = ind.Reference(ref.U[hit], ref.V[hit], ref.scale[hit], ref.margin[hit])
    if not len(e):
        return _empty(kind, pts.shape[1], n)
    length = np.linalg.norm(pts[e[:, 1]] - pts[e[:, 0]], axis=1)

    def fun(t: FloatArray, idx: NDArray[np.intp]) -> FloatArray:
        system, good, _ = _on_edges(builder, pts, q, e[idx], t)
        m = ind.indicator_matrices(system.J_C, system.J_T, system.active)[kind]
        sub = ind.Reference(ref.U[idx], ref.V[idx], ref.scale[idx], ref.margin[idx])
        return np.where(good, ind.signed_indicator(m, sub), np.nan)

    f_lo = ind.signed_indicator(mat[e[:, 0]], ref)
    t, lo, hi, _ = ind.bracket_roots(fun, f_lo, f_hi[hit], np.minimum(tol / length, 1e-3))
    system, _, x = _on_edges(builder, pts, q, e, t)
    return Locus(kind, x, np.array(system.q), e, (hi - lo) * length,
                 _segments(x, e, shape, varying))


def _boundary(builder: Any, pts: FloatArray, q: FloatArray, conv: NDArray[np.bool_],
              edges: NDArray[np.intp], tol: float, shape: tuple[int, ...],
              varying: tuple[int, ...], boundary_rtol: float) -> Locus:
    n = q.shape[-1]
    e = edges[conv[edges[:, 0]] != conv[edges[:, 1]]]
    if not len(e):
        return _empty("boundary", pts.shape[1], n)
    e = np.where(conv[e[:, :1]], e, e[:, ::-1])          # from the reachable node
    length = np.linalg.norm(pts[e[:, 1]] - pts[e[:, 0]], axis=1)

    def same(t: FloatArray, idx: NDArray[np.intp]) -> NDArray[np.bool_]:
        return _on_edges(builder, pts, q, e[idx], t)[1]

    lo, hi = ind.bisect_change(same, len(e), np.clip(tol / length, boundary_rtol, 1.0))
    system, _, x = _on_edges(builder, pts, q, e, lo)
    flat = np.sort(e, axis=1)
    return Locus("boundary", x, np.array(system.q), flat, (hi - lo) * length,
                 _segments(x, flat, shape, varying))


def _empty(kind: str, d: int, n: int) -> Locus:
    return Locus(kind, np.zeros((0, d)), np.zeros((0, n)), np.zeros((0, 2), dtype=np.intp),
                 np.zeros(0), np.zeros((0, 2, 2)))


def _segments(x: FloatArray, e: NDArray[np.intp], shape: tuple[int, ...],
              varying: tuple[int, ...]) -> FloatArray:
    """Join the located points of each grid cell of a 2-D map into segments."""
    if len(varying) != 2:
        return np.zeros((0, 2, 2))
    i, j = varying
    sub = np.array(np.unravel_index(np.sort(e, axis=1).reshape(-1), shape)).T.reshape(-1, 2,
                                                                                    len(shape))
    lo = sub.min(axis=1)
    cells: dict[tuple[int, int], list[int]] = {}
    for p, cell in enumerate(lo[:, [i, j]]):
        ci, cj = int(cell[0]), int(cell[1])
        along_i = sub[p, 0, i] != sub[p, 1, i]
        for c in ((ci, cj), (ci, cj - 1)) if along_i else ((ci, cj), (ci - 1, cj)):
            if 0 <= c[0] < shape[i] - 1 and 0 <= c[1] < shape[j] - 1:
                cells.setdefault(c, []).append(p)
    segs = []
    for members in cells.values():
        if len(members) < 2:
            continue
        pairs = ([(members[0], members[1])] if len(members) == 2 else
                 list(zip(members[::2], members[1::2], strict=False)))
        segs += [np.stack([x[a, [i, j]], x[b, [i, j]]]) for a, b in pairs]
    return np.array(segs).reshape(-1, 2, 2)


def global_indices(wmap: WorkspaceMap, *, near: float | None = None) -> dict[str, float]:
    """Global indices of a map over its reachable nodes.

    * ``gci`` — the global conditioning index: the mean isotropy (1/condition number)
      over the reachable nodes (Gosselin & Angeles' index on a uniform grid);
    * ``worst_condition_number`` — the largest condition number there (``inf`` when
      a node is singular); ``worst_isotropy`` its reciprocal;
    * ``reachable_fraction`` — reachable nodes over all nodes;
    * ``near_unstable_fraction`` (with ``near``) — the fraction of reachable nodes
      within distance ``near`` (Euclidean, in the units of the varying axes) of a
      located point of the unstable locus, or unstable themselves.
    """
    reach = wmap.reachable.reshape(-1)
    iso = np.nan_to_num(wmap.values["isotropy"].reshape(-1)[reach], nan=0.0)
    cond = wmap.values["condition_number"].reshape(-1)[reach]
    out = {"reachable_fraction": float(reach.mean()),
           "gci": float(iso.mean()) if len(iso) else float("nan"),
           "worst_isotropy": float(iso.min()) if len(iso) else float("nan"),
           "worst_condition_number": float(np.max(np.nan_to_num(cond, nan=np.inf)))
           if len(cond) else float("nan")}
    if near is not None:
        d = check_positive(near, "near")
        var = list(wmap.varying)
        nodes = wmap.points[reach][:, var]
        close = (wmap.classes.reshape(-1)[reach] & ind.CLASS_BITS["unstable"]) > 0
        loc = wmap.loci.get("unstable")
        if loc is not None and len(loc):
            pts = loc.points[:, var]
            for start in range(0, len(nodes), 2048):
                blk = nodes[start:start + 2048]
                dist = np.min(np.linalg.norm(blk[:, None, :] - pts[None, :, :], axis=-1), axis=1)
                close[start:start + 2048] |= dist <= d
        out["near_unstable_fraction"] = float(close.mean()) if len(close) else float("nan")
    return out

