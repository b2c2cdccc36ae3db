"""Chain structure of a constraint Jacobian: which passive joints belong to which chain.

The passive joints of a parallel mechanism, a grasp or a legged robot belong to
chains (legs, fingers, feet). In the constraint Jacobian each group of
constraint rows touches the passive columns of its own chain and a few *shared*
passive columns (the platform or object twist, or the reference leg of an
annihilated loop formulation) — a bordered block-diagonal ("arrowhead")
pattern of ``J_Cp``::

    J_Cp = [ P_1  0   …  S_1 ]     rows of chain 1
           [ 0   P_2  …  S_2 ]     rows of chain 2
           [ …            …  ]
           [ 0    0   …  S_0 ]     rows touching only shared columns

:func:`detect_chains` finds this pattern from the structural zeros of ``J_Cp``
(entries that are zero in every configuration of a batch), so it works for the
library's builders and for a user's dense matrices alike. The structured fast
engine (:mod:`manipulability._blockelim`, on the block form
:class:`manipulability.blocks.ChainBlocks`) eliminates each chain's passive joints
with a small LU of ``P_g`` and solves one system of the size of the shared columns
(a Schur complement): for a Gough–Stewart platform a 7×6 elimination per loop and
one 6×6 system instead of a dense 36×36 one.
The active columns play no part in the pattern: they are right-hand sides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

IntArray = NDArray[np.intp]

__all__ = ["ChainStructure", "as_index", "detect_chains", "index_run", "pattern_of"]

#: Below this many constraint rows the dense path is cheap enough; no detection.
MIN_ROWS = 8


@dataclass(frozen=True, eq=False)
class ChainStructure:
    """A bordered block-diagonal pattern of ``J_Cp`` (``k × n_p``).

    Indices are into the rows of ``J_C`` and into the *passive* columns (the
    columns of ``J_Cp``, passive joints in ascending order).

    Attributes
    ----------
    rows : tuple of ndarray of int
        The constraint rows of each chain.
    columns : tuple of ndarray of int
        The passive columns private to each chain (touched by its rows only); as
        many or fewer than its rows.
    shared : ndarray of int
        The passive columns several chains touch.
    free_rows : ndarray of int
        The rows that touch shared columns only.
    """

    rows: tuple[IntArray, ...]
    columns: tuple[IntArray, ...]
    shared: IntArray
    free_rows: IntArray

    def __post_init__(self) -> None:
        for a in (*self.rows, *self.columns, self.shared, self.free_rows):
            a.setflags(write=False)

    @property
    def n_chains(self) -> int:
        return len(self.rows)

    def classes(self) -> list[tuple[IntArray, IntArray]]:
        """Chains of equal size stacked: ``(rows (G, r), columns (G, p))`` per size, so
        that one batched factorisation serves every chain of a class."""
        by_size: dict[tuple[int, int], list[int]] = {}
        for g, (r, c) in enumerate(zip(self.rows, self.columns, strict=True)):
            by_size.setdefault((len(r), len(c)), []).append(g)
        return [(np.stack([self.rows[g] for g in gs]), np.stack([self.columns[g] for g in gs]))
                for gs in by_size.values()]

    def cost(self) -> float:
        """Flop estimate of the structured elimination (to compare with ``k³``)."""
        s = len(self.shared)
        return float(sum(len(r) * len(c) ** 2 + len(r) ** 2 * s
                         for r, c in zip(self.rows, self.columns, strict=True)) + s**3)


def index_run(idx: IntArray) -> slice | None:
    """``idx`` as a slice where it is a non-empty run of consecutive indices (so that
    indexing with it is a view, not a gather); ``None`` otherwise."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return None


def as_index(idx: IntArray) -> slice | IntArray:
    """``idx`` for indexing: the slice of :func:`index_run` where it is a run (a view),
    else ``idx`` itself (a gather)."""
    run = index_run(idx)
    return idx if run is None else run


def pattern_of(j_cp: NDArray[np.float64], chunk: int = 4096) -> NDArray[np.bool_]:
    """Structural nonzeros ``(k, n_p)`` of a stack ``(*batch, k, n_p)``: entries nonzero
    (``-0.0`` counts as zero) in at least one configuration. One pass over the batch,
    chunk by chunk: the bits of every configuration or-ed together."""
    k, n_p = j_cp.shape[-2:]
    flat = np.ascontiguousarray(j_cp).reshape(int(np.prod(j_cp.shape[:-2])), k, n_p)
    bits = np.zeros((k, n_p), dtype=np.uint64)
    for s in range(0, flat.shape[0], chunk):
        bits |= np.bitwise_or.reduce(flat[s:s + chunk].view(np.uint64), axis=0)
    return (bits << np.uint64(1)) != 0


def _components(pattern: NDArray[np.bool_], cols: IntArray) -> list[IntArray]:
    """Row groups connected through the given columns (rows touching none excluded)."""
    k = pattern.shape[0]
    parent = np.arange(k)

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = int(parent[i])
        return i

    for c in cols:
        rows = np.flatnonzero(pattern[:, c])
        if rows.size:
            r0 = find(int(rows[0]))
            for r in rows[1:]:
                ri = find(int(r))
                if ri != r0:
                    parent[ri] = r0
    touched = np.flatnonzero(pattern[:, cols].any(axis=1)) if cols.size else np.zeros(0, np.intp)
    groups: dict[int, list[int]] = {}
    for r in touched:
        groups.setdefault(find(int(r)), []).append(int(r))
    return [np.asarray(g, dtype=np.intp) for g in groups.values()]


def detect_chains(pattern: NDArray[np.bool_], *, min_rows: int = MIN_ROWS) -> ChainStructure | None:
    """The cheapest bordered block-diagonal split of a ``J_Cp`` pattern, or ``None``.

    Shared columns are taken greedily by decreasing row count; for each candidate
    set the rows split into the groups connected through the other columns. A
    split is kept when it has at least two chains, every chain has no more private
    columns than rows, every passive column is touched by some row, and its
    elimination is cheaper than half a dense factorisation (:meth:`ChainStructure.cost`
    against ``k³``).

    Parameters
    ----------
    pattern : ndarray of bool, shape (k, n_p)
        Structural nonzeros of ``J_Cp`` (see :func:`pattern_of`).
    min_rows : int
        Smaller patterns are left to the dense path (``None``).
    """
    pattern = np.asarray(pattern, dtype=bool)
    k, n_p = pattern.shape
    if k < min_rows or n_p == 0 or not pattern.any(axis=0).all():
        return None
    degree = pattern.sum(axis=0)
    order = np.argsort(-degree, kind="stable")
    best: ChainStructure | None = None
    best_cost = 0.5 * float(k) ** 3
    for t in range(0, n_p):
        shared = np.sort(order[:t])
        private = np.setdiff1d(np.arange(n_p), shared)
        groups = _components(pattern, private)
        if len(groups) < 2:
            continue
        rows_t, cols_t = [], []
        ok = True
        for rows in sorted(groups, key=lambda g: int(g[0])):
            cols = private[pattern[np.ix_(rows, private)].any(axis=0)]
            if len(cols) > len(rows):
                ok = False
                break
            rows_t.append(rows)
            cols_t.append(cols)
        if not ok:
            continue
        in_groups = np.concatenate(rows_t)
        free = np.setdiff1d(np.arange(k), in_groups)
        cand = ChainStructure(tuple(rows_t), tuple(cols_t), shared.astype(np.intp),
                              free.astype(np.intp))
        c = cand.cost()
        if c < best_cost:
            best, best_cost = cand, c
    return best
