"""The block form of a chain-structured constraint Jacobian: its nonzero blocks only.

A parallel mechanism, grasp or legged robot has a constraint Jacobian whose
passive columns form a bordered block-diagonal pattern (see
:mod:`manipulability.structure`): each chain's rows touch its own passive joints,
a few *shared* passive columns and a few active columns. :class:`ChainBlocks`
holds exactly those blocks. Per class of chains of equal size, one array ::

    values (r, p + s + a, G, count) = [ P | B | A ]  per chain

with ``P`` the chain's private passive columns, ``B`` the shared passive columns
and ``A`` the active columns it touches (``act``); and for the rows that touch
shared and active columns only, ``free (f, s + n_a, count)``. The batch is the
last, contiguous axis (flattened; ``batch_shape`` keeps its shape): the
structured engine (:mod:`manipulability._blockelim`) runs every step of its small
factorisations as one vector operation over many configurations.

For the paper's 42-rate Gough–Stewart platform that is 5 × 7 × 14 + 1 × 12
numbers per pose instead of the 36 × 42 of ``J_C``. Builders that know their
chains hand the blocks over (:attr:`manipulability.system.System.blocks`), and the
analysis of a regular configuration then never reads — or builds — the dense
matrix; :meth:`ChainBlocks.from_dense` gathers them from a user's ``J_C``.
:meth:`ChainBlocks.dense` scatters them back: the two describe the same matrix,
bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .structure import ChainStructure

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

__all__ = ["BlockClass", "ChainBlocks", "touched_active"]


def touched_active(pat_a: NDArray[np.bool_], rows: IntArray) -> IntArray:
    """The active columns each chain of a class touches, ``(G, a)`` indices into the
    active joints, ascending: ``pat_a`` (k, n_a) the structural nonzeros of ``J_Ca``,
    ``rows`` (G, r) the chains' rows; a chain touching fewer than the most is padded
    with columns it does not touch (zeros in its block)."""
    touched = [np.flatnonzero(pat_a[rr].any(axis=0)) for rr in rows]
    a = max((len(t) for t in touched), default=0)
    act = np.zeros((rows.shape[0], a), dtype=np.intp)
    for i, t in enumerate(touched):
        rest = np.setdiff1d(np.arange(pat_a.shape[1]), t)[:a - len(t)]
        act[i] = np.sort(np.concatenate([t, rest]))
    return act


@dataclass(frozen=True, eq=False)
class BlockClass:
    """Chains of one size, stacked.

    ``rows`` (G, r): their rows of ``J_C``; ``cols`` (G, p): their private passive
    columns (indices into the passive joints); ``act`` (G, a): the active columns
    their rows touch (indices into the active joints, in the analysis' order);
    ``values`` (r, p + s + a, G, count): ``[P | B | A]`` of each chain; ``pattern``
    (r, p + s + a), optional: a builder's promise of where ``values`` may be nonzero
    (in every chain and configuration), so that the elimination skips the structural
    zeros without scanning the values for them (found from the values when absent)."""

    rows: IntArray
    cols: IntArray
    act: IntArray
    values: FloatArray
    pattern: NDArray[np.bool_] | None = None

    @property
    def p(self) -> int:
        return int(self.cols.shape[1])


@dataclass(frozen=True, eq=False)
class ChainBlocks:
    """The nonzero blocks of ``J_C`` (*batch, k, n) of a chain-structured mechanism.

    ``structure``: the pattern; ``shape``: ``(k, n)``; ``active``/``passive``: joint
    indices (active in the analysis' order, passive ascending); ``classes``: one
    :class:`BlockClass` per chain size; ``free`` (f, s + n_a, count): ``[shared |
    active]`` of the rows that touch no private column (``structure.free_rows``);
    ``batch_shape``: the batch, flattened into ``count`` in C order."""

    structure: ChainStructure
    shape: tuple[int, int]
    active: IntArray
    passive: IntArray
    classes: tuple[BlockClass, ...]
    free: FloatArray
    batch_shape: tuple[int, ...]

    @property
    def count(self) -> int:
        return int(self.free.shape[-1])

    @property
    def shared(self) -> IntArray:
        """The shared passive joints (joint indices)."""
        return self.passive[self.structure.shared]

    @classmethod
    def from_dense(cls, j_c: FloatArray, active: IntArray, passive: IntArray,
                   structure: ChainStructure) -> ChainBlocks:
        """Gather the blocks of a dense ``J_C`` (*batch, k, n): one pass over it. The
        active columns each chain touches are read off the structural nonzeros of the
        batch; entries outside the pattern must be zero (they are, for a structure
        found by :func:`manipulability.structure.detect_chains` on the same batch)."""
        from .structure import pattern_of

        k, n = j_c.shape[-2:]
        batch = tuple(j_c.shape[:-2])
        count = int(np.prod(batch))
        flat = j_c.reshape(count, k * n)
        sh = passive[structure.shared]
        pat_a = pattern_of(j_c[..., active]) if len(active) else np.zeros((k, 0), bool)
        classes = []
        for rows, cols in structure.classes():
            g = rows.shape[0]
            act = touched_active(pat_a, rows)
            colidx = np.concatenate([passive[cols], np.broadcast_to(sh, (g, len(sh))),
                                     active[act]], axis=1)                      # (G, w)
            idx = rows[:, :, None] * n + colidx[:, None, :]                     # (G, r, w)
            vals = np.take(flat, idx.transpose(1, 2, 0), axis=1)               # (count, r, w, G)
            classes.append(BlockClass(rows=rows, cols=cols, act=act,
                                      values=np.ascontiguousarray(vals.transpose(1, 2, 3, 0))))
        free = structure.free_rows
        fidx = free[:, None] * n + np.concatenate([sh, active])[None, :]
        fv = np.ascontiguousarray(np.take(flat, fidx, axis=1).transpose(1, 2, 0))
        return cls(structure=structure, shape=(k, n), active=np.asarray(active, np.intp),
                   passive=np.asarray(passive, np.intp), classes=tuple(classes), free=fv,
                   batch_shape=batch)

    def dense(self) -> FloatArray:
        """``J_C`` (*batch, k, n), scattered from the blocks."""
        k, n = self.shape
        out = np.zeros((self.count, k, n))
        sh = self.shared
        for c in self.classes:
            for g in range(c.rows.shape[0]):
                cols = np.concatenate([self.passive[c.cols[g]], sh, self.active[c.act[g]]])
                out[:, c.rows[g][:, None], cols[None, :]] = c.values[:, :, g, :].transpose(2, 0, 1)
        free = self.structure.free_rows
        cols = np.concatenate([sh, self.active])
        out[:, free[:, None], cols[None, :]] = self.free.transpose(2, 0, 1)
        return out.reshape(*self.batch_shape, k, n)

    def take(self, idx: IntArray) -> ChainBlocks:
        """The blocks of some configurations of the flat batch (``idx`` into it); the
        result's batch is flat, ``(len(idx),)``."""
        return ChainBlocks(
            structure=self.structure, shape=self.shape, active=self.active,
            passive=self.passive,
            classes=tuple(BlockClass(rows=c.rows, cols=c.cols, act=c.act,
                                     values=c.values[..., idx], pattern=c.pattern)
                          for c in self.classes),
            free=self.free[..., idx], batch_shape=(len(idx),))
