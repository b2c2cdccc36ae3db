"""The fast path for passive internal motions: ``J_Cp`` of full row rank, wide.

A Delta robot's S-S rods spin about their own axes, the legs of a 6-UPS platform
with spherical joints at both ends likewise: ``J_Cp`` (``k × n_p``) has more
columns than rows, ``N(J_Cp)`` has dimension ``d = n_p − k``, and the task does not
see those motions (``J_Tp N(J_Cp) = 0``: passive internal motion, not an unstable
singularity). The regular fast path needs a square ``J_Cp``; this module reduces
such a configuration to one.

**The reduction.** Pick ``d`` passive columns ``C`` (the *internal columns*) such
that the other ``k`` columns ``B`` of the row-equilibrated ``J̃_Cp`` are
nonsingular. Then, with the columns ordered ``(B, C)``,

* ``X = [B⁻¹; 0]`` is a right inverse of ``J̃_Cp``, so
  ``σ_k(J̃_Cp) ≥ σ_min(B) ≥ 1/‖B⁻¹‖₂`` (for unit ``y``,
  ``1 = ‖Xᵀ J̃_Cpᵀ y‖ ≤ ‖X‖₂ ‖J̃_Cpᵀ y‖``) and ``σ_k(J̃_C) ≥ σ_k(J̃_Cp)``: the
  full-rank decisions on ``J_C`` and ``J_Cp`` are proved exactly as on the regular
  path;
* ``N = [−B⁻¹ C; I]`` is a basis of ``N(J̃_Cp)`` with ``NᵀN ⪰ I``, so for the
  orthonormal basis ``Ñ = N (NᵀN)^{-1/2}`` of the dense engine,
  ``σ_max(J_Tp Ñ) ≤ ‖J_Tp N‖₂ ≤ ‖M‖_F`` with ``M = J_Tp N = J_TC − J_TB B⁻¹ C``;
* treating the columns ``C`` as *active* gives a problem with the square passive
  block ``B``, and its manipulability Jacobian is ``[J̄_X | M]`` with
  ``J̄_X = J_Ta − J_TB B⁻¹ J̃_Ca`` (eq. 24 with the right inverse ``X``). The
  regular machinery (dense or chain by chain, :mod:`manipulability._blockelim`)
  computes both at once, and the bound of ``‖B⁻¹‖``.

**Why ``X`` may replace ``J_Cp⁺``.** ``J_Cp⁺ = P_R X`` (``P_R`` the projector onto
the row space), so ``J̄_X − J̄_{J_Cp⁺} = −(J_Tp Ñ)(Ñᵀ X J̃_Ca)``, of norm at most
``η = u ‖B⁻¹‖ ‖J̃_Ca‖`` where ``u`` bounds ``σ_max(J_Tp Ñ)``. Where the internal
motions are invisible (``u`` below the unstable threshold with the margin), every
right inverse gives eq. (24) to within ``η``, and definition (20) is eq. (24): the
ellipsoid is that of ``J̄_X``.

**The proof** (:func:`invisible_bound`). ``u = ‖M̂‖_F + δ`` with ``δ`` the
first-order bound of the round-off in the computed ``M̂`` (the exact ``M`` is zero
for a rod's spin; the computed one is round-off); a configuration stays on the fast
path only where ``B`` is proved nonsingular with
:data:`~manipulability.analysis.FAST_PATH_MARGIN` (as on the regular path), ``u`` is
below ``rtol · σ_max(J_T) / FAST_PATH_MARGIN`` (the unstable decision, rank 0,
proved with that margin) and so is the ambiguity ``‖M̂‖_F ‖B̃⁻¹‖ ‖J̃_Ca‖`` of eq. (24)
(the computed ``J̄_X`` is then eq. (24) up to the round-off of any solve).
Everything else — an internal motion the task sees (unstable), a singular or
nearly singular ``B``, a bad choice of ``C`` — goes to the dense engine.

**The choice of ``C``** (:func:`internal_columns`) is made on one configuration (the
first of the batch, then the first one that failed): an orthonormal basis of
``N(J̃_Cp)`` from its SVD, and QR with column pivoting of its transpose — the rows
of the null basis that are the best conditioned ``d × d`` block, so that
``‖B⁻¹ C‖`` stays small. It only decides which configurations the path can
answer, never a result.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from .linalg import frobenius

if TYPE_CHECKING:
    from .blocks import ChainBlocks

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

__all__ = ["internal_columns", "invisible_bound", "square_blocks"]


def internal_columns(jcp: FloatArray, k: int) -> IntArray | None:
    """The ``d = n_p − k`` internal columns chosen on one configuration.

    Parameters
    ----------
    jcp : ndarray, shape (k, n_p)
        ``J_Cp`` of one configuration (rows equilibrated or not).
    k : int
        Its number of rows (``k < n_p``).

    Returns
    -------
    ndarray of int, shape (d,), or None
        Indices into the passive columns, ascending; ``None`` when ``jcp`` is not
        finite.
    """
    if not np.all(np.isfinite(jcp)):
        return None
    norms = np.linalg.norm(jcp, axis=1)
    rows = jcp / np.where(norms > 0, norms, 1.0)[:, None]
    _, _, vh = np.linalg.svd(rows, full_matrices=True)
    null = vh[k:]                                    # (d, n_p), orthonormal rows
    _, piv = scipy.linalg.qr(null, mode="r", pivoting=True)
    return np.sort(np.asarray(piv[: null.shape[0]], dtype=np.intp))


def square_blocks(blocks: ChainBlocks, cols: IntArray) -> ChainBlocks | None:
    """The block form of the square problem: the internal columns ``cols`` (indices
    into the passive columns, ascending) moved to the active ones, after them, in
    that order; ``None`` where no chain would be left.

    Each chain keeps its rows; its private and shared blocks lose the internal
    columns, which join its active block in front of the columns it touched (an
    internal column private to another chain is not among them). A chain that loses
    every private column becomes free rows. The structure stays valid: no chain
    gains columns, every column left is still touched. Chains are grouped by their
    old class and the number of columns they lose; where nothing moves within a
    class's blocks (every internal column a last shared one) its values are the same
    array, no copy."""
    from .blocks import BlockClass
    from .blocks import ChainBlocks as _Blocks
    from .structure import ChainStructure

    st = blocks.structure
    sh = st.shared
    s, n_a, n_p = len(sh), len(blocks.active), len(blocks.passive)
    cols = np.asarray(cols, dtype=np.intp)
    internal = np.zeros(n_p, dtype=bool)
    internal[cols] = True
    slot = np.full(n_p, -1, dtype=np.intp)          # column → its index in the new active
    slot[cols] = n_a + np.arange(len(cols))
    remaining = np.flatnonzero(~internal)
    remap = np.full(n_p, -1, dtype=np.intp)
    remap[remaining] = np.arange(len(remaining))
    keep = np.flatnonzero(~internal[sh])
    cpos = np.flatnonzero(internal[sh])                  # shared internal columns
    rows_of: dict[int, IntArray] = {}
    cols_of: dict[int, IntArray] = {}
    chain_of_row = {int(rr[0]): g for g, rr in enumerate(st.rows)}
    classes = []
    d = len(cols)
    s2 = len(keep)
    count = blocks.free.shape[-1]
    freed_rows: list[IntArray] = []
    freed: list[FloatArray] = []
    for c in blocks.classes:
        p, a = c.p, c.act.shape[1]
        n_g = c.rows.shape[0]
        lost = internal[c.cols]                               # (G, p)
        for d_g in np.unique(lost.sum(axis=1)):
            members = np.flatnonzero(lost.sum(axis=1) == d_g)
            if d_g == p:
                # no private column left: the rows are free, [shared' | active']
                for g in members:
                    v = c.values[:, :, g]                     # (r, w, count)
                    fr = np.zeros((v.shape[0], s2 + n_a + d, count))
                    fr[:, :s2] = v[:, p + keep]
                    fr[:, s2 + c.act[g]] = v[:, p + s:]
                    fr[:, s2 + slot[sh[cpos]]] = v[:, p + cpos]
                    fr[:, s2 + slot[c.cols[g]]] = v[:, :p]
                    freed_rows.append(c.rows[g])
                    freed.append(fr)
                continue
            orders, acts = [], []
            for g in members:
                pk = np.flatnonzero(~lost[g])
                pc = np.flatnonzero(lost[g])
                moved = np.concatenate([sh[cpos], c.cols[g][pc]])
                mpos = np.concatenate([p + cpos, pc])
                srt = np.argsort(slot[moved], kind="stable")
                orders.append(np.concatenate([pk, p + keep, mpos[srt], p + s + np.arange(a)]))
                acts.append(np.concatenate([slot[moved][srt], c.act[g]]))
            order = np.stack(orders)                          # (G', w')
            whole = len(members) == n_g
            if whole and (order == np.arange(order.shape[1])).all():
                vals = c.values
            elif (order == order[0]).all():
                vals = np.take(c.values[:, :, members] if not whole else c.values, order[0],
                               axis=1)
            else:
                vals = np.stack([np.take(c.values[:, :, g], o, axis=1)
                                 for g, o in zip(members, order, strict=True)], axis=2)
            pattern = None
            if c.pattern is not None and (order == order[0]).all():
                pattern = c.pattern[:, order[0]]
            ccols = np.stack([remap[c.cols[g][~lost[g]]] for g in members])
            for g, cc in zip(members, ccols, strict=True):
                key = chain_of_row[int(c.rows[g][0])]
                rows_of[key], cols_of[key] = c.rows[g], cc
            classes.append(BlockClass(rows=c.rows[members], cols=ccols,
                                      act=np.stack(acts), values=vals, pattern=pattern))
    if not rows_of:
        return None
    order_ch = sorted(rows_of)
    free = blocks.free
    f = free.shape[0]
    if f and d:
        moved = np.zeros((f, d, count))
        moved[:, slot[sh[cpos]] - n_a] = free[:, cpos]
        free = np.concatenate([free[:, keep], free[:, s:], moved], axis=1)
    elif not f:
        free = np.zeros((0, s2 + n_a + d, count))
    if freed:
        free = np.concatenate([free, *freed], axis=0)
    structure = ChainStructure(tuple(rows_of[g] for g in order_ch),
                               tuple(cols_of[g] for g in order_ch), remap[sh[keep]],
                               np.concatenate([st.free_rows, *freed_rows]).astype(np.intp))
    return _Blocks(structure=structure, shape=blocks.shape,
                   active=np.concatenate([blocks.active, blocks.passive[cols]]),
                   passive=blocks.passive[remaining], classes=tuple(classes), free=free,
                   batch_shape=blocks.batch_shape)


def invisible_bound(m_hat: FloatArray, jt_scale: FloatArray, inv_bound: FloatArray, k: int
                    ) -> FloatArray:
    """A bound ``u`` of ``σ_max(J_Tp Ñ)`` from the computed ``M̂`` (count, m, d).

    ``u = ‖M̂‖_F + δ`` with ``δ = k ε √m σ_max(J_T) (1 + √k ‖B̃⁻¹‖)``, the first-order
    effect of round-off: the elimination is backward stable (threshold or partial
    pivoting, modest growth), so ``M̂`` is — up to the rounding of its last product,
    ``k ε ‖J_T‖ (1 + ‖B̃⁻¹‖ ‖C̃‖)`` — the exact ``M`` of ``[B̃ + ΔB | C̃]`` with
    ``‖ΔB‖ ≤ k ε ‖B̃‖_F ≤ k ε √k``; that perturbation turns the null space by at most
    ``‖ΔB‖ ‖B̃⁻¹‖``, which moves ``σ_max(J_Tp Ñ)`` by at most ``‖J_Tp‖`` times it.
    ``‖J_T‖_F ≤ √m σ_max(J_T)``. ``inv_bound`` bounds ``‖B̃⁻¹‖₂``; ``inf``/NaN give
    ``inf``/NaN (never proved).
    """
    m = m_hat.shape[-2]
    eps = np.finfo(float).eps
    with np.errstate(over="ignore", invalid="ignore"):
        delta = k * eps * np.sqrt(m) * jt_scale * (1.0 + np.sqrt(k) * inv_bound)
        # (no underflow: a task in units of 1e-160 must not prove its motions invisible)
        return frobenius(m_hat) + delta
