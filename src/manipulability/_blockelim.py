"""The structured regular path on the block form, vectorised over the batch.

For a chain-structured ``J_C`` (:class:`~manipulability.blocks.ChainBlocks`) and a
batch of configurations this computes ``J̄_T = J_Ta − J_Tp J_Cp⁻¹ J_Ca`` (eq. 24)
and a proved upper bound of ``‖J_Cp⁻¹‖₂`` of the row-equilibrated ``J_Cp``, chain
by chain, without forming — or reading — the dense matrices:

1. each row of a chain ``[P | B | A]`` (private passive, shared passive, active
   columns) is divided by its Euclidean norm (the equilibration every rank
   decision of the library is taken on);
2. LU of the chain's ``P`` (``Π P = L [U; 0]``), applied to ``[B | A]``. The row
   order ``Π`` of a chunk is the partial-pivoting order of its first
   configuration, kept for the others as long as every multiplier stays below
   :data:`MAX_MULTIPLIER` (threshold pivoting, backward stable); a configuration
   where one does not is factorised again with partial pivoting of its own.
   Then the top rows ``U x_g + Y_B x_s + Y_A θ̇_a = 0`` give the chain's
   joints, the bottom rows ``Z_B x_s + Z_A θ̇_a = 0`` (and the free rows) form the
   square Schur complement ``S x_s = −M θ̇_a`` on the shared columns, inverted by
   Gauss–Jordan with partial pivoting;
3. the task side by the adjoint: ``V_g = J_Tg U_g⁻¹`` and
   ``J̄_T = J_Ta + (J_Ts − Σ V_g Y_B) x_s − Σ V_g Y_A``, so the chains' joint
   rates are never formed.

The bound: ``J_Cp = Πᵀ L T`` with ``L = diag(L_g, I)`` and ``T = [[U, Y_B], [0, S]]``
(block upper triangular), hence ``‖J_Cp⁻¹‖₂ ≤ ‖L⁻¹‖₂ ‖T⁻¹‖₂ ≤ max_g ‖L_g⁻¹‖_F ·
(ρ_U + ρ_S + ρ_U ‖Y_B‖_F ρ_S)`` with ``ρ_U = max_g ‖U_g⁻¹‖_F`` and
``ρ_S = ‖S⁻¹‖_F`` (``T⁻¹ = [[U⁻¹, −U⁻¹ Y_B S⁻¹], [0, S⁻¹]]``). It is looser than
``‖J_Cp⁻¹‖`` by a modest factor; it decides only which configurations the fast
path may answer (the rest go to the dense engine), never a result.

The arrays are laid out with the batch as the last, contiguous axis, chunk by
chunk, so that every step of the small factorisations is one vector operation
over thousands of configurations — no LAPACK call per tiny matrix.
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .blocks import BlockClass, ChainBlocks

FloatArray = NDArray[np.float64]

#: configurations per chunk: the working set of a chunk stays in the cache
CHUNK = 1024
#: the static row order of a chunk is kept while every multiplier is at most this
#: (growth of the factors at most ``(1 + τ)^p``); otherwise partial pivoting
MAX_MULTIPLIER = 8.0


def _swap_rows(m: FloatArray, j: int, piv: NDArray[np.intp]) -> None:
    """Exchange row ``j`` with row ``piv`` (≥ j) of every matrix of a (r, w, M) stack."""
    if not np.any(piv != j):
        return
    idx = piv[None, None, :]
    other = np.take_along_axis(m, idx, axis=0)
    mine = m[j].copy()
    m[j] = other[0]
    np.put_along_axis(m, idx, mine[None], axis=0)


def _pivot_order(a: FloatArray, p: int) -> NDArray[np.intp]:
    """The row order partial pivoting chooses for the first ``p`` columns of one
    (r, w) matrix."""
    a = np.array(a[:, :p])
    order = np.arange(a.shape[0])
    for j in range(p):
        i = j + int(np.argmax(np.abs(a[j:, j])))
        a[[j, i]] = a[[i, j]]
        order[[j, i]] = order[[i, j]]
        if a[j, j] != 0:
            a[j + 1:, j:] -= np.outer(a[j + 1:, j] / a[j, j], a[j, j:])
    return order


def _class_order(first: FloatArray, p: int) -> NDArray[np.intp]:
    """The static row order of a class from its first configuration ``first`` (r, w, G):
    one order for every chain — of the chains' partial-pivoting orders, the one whose
    largest multiplier over all the chains is smallest — where that one stays within
    :data:`MAX_MULTIPLIER` (then one elimination schedule serves the class), else
    each chain's own order, shape (r, G)."""
    own = [_pivot_order(first[:, :, g], p) for g in range(first.shape[2])]
    best, best_mult = own[0], np.inf
    for cand in {tuple(o) for o in own}:
        a = np.array(first[list(cand), :p])
        a /= np.maximum(np.linalg.norm(first[list(cand)], axis=1), 1e-300)[:, None, :]
        worst = 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            for j in range(p):
                lj = a[j + 1:, j] / a[j, j]
                worst = max(worst, float(np.max(np.abs(lj), initial=0.0)))
                a[j + 1:, j + 1:] -= lj[:, None, :] * a[j, None, j + 1:]
        if worst < best_mult:
            best, best_mult = np.array(cand), worst
    if best_mult <= MAX_MULTIPLIER:
        return np.asarray(best, dtype=np.intp)
    return np.stack(own, axis=1)


#: structural nonzeros (r, w) of each class's values over its whole batch, found once
_PATTERNS: weakref.WeakKeyDictionary[BlockClass, NDArray[np.bool_]] = weakref.WeakKeyDictionary()


def _pattern(c: BlockClass) -> NDArray[np.bool_]:
    """The entries of ``[P | B | A]`` nonzero in some chain and configuration: the
    builder's :attr:`BlockClass.pattern` where it gave one, else found once from the
    values."""
    if c.pattern is not None:
        return c.pattern
    pat = _PATTERNS.get(c)
    if pat is None:
        r, w = c.values.shape[:2]
        flat = c.values.reshape(r, w, -1)
        pat = np.zeros((r, w), dtype=bool)
        for s0 in range(0, flat.shape[-1], 8192):
            pat |= np.any(flat[..., s0:s0 + 8192] != 0, axis=-1)
        _PATTERNS[c] = pat
    return pat


def _schedule(pattern: NDArray[np.bool_],
              p: int) -> list[tuple[int, list[int], list[tuple[int, int]]]]:
    """The symbolic LU of a pattern (rows in elimination order): per pivot column ``j``
    the rows with a structurally nonzero multiplier and the column runs of the pivot
    row's structural nonzeros right of ``j`` (fill-in included)."""
    pat = np.array(pattern)
    r = pat.shape[0]
    out = []
    for j in range(p):
        rows = [i for i in range(j + 1, r) if pat[i, j]]
        cols = np.flatnonzero(pat[j, j + 1:]) + j + 1
        runs: list[tuple[int, int]] = []
        for t in cols:
            if runs and runs[-1][1] == t:
                runs[-1] = (runs[-1][0], int(t) + 1)
            else:
                runs.append((int(t), int(t) + 1))
        for i in rows:
            pat[i, cols] = True
        out.append((j, rows, runs))
    return out


def _lower_pattern(schedule: list[tuple[int, list[int], list[tuple[int, int]]]],
                   r: int) -> NDArray[np.bool_]:
    low = np.zeros((r, r), dtype=bool)
    for j, rows, _ in schedule:
        low[rows, j] = True
    return low


def regular_solve(blocks: ChainBlocks, jt: FloatArray,
                  chunk: int = CHUNK) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(jbar, inv_bound, sq_p, sq_a)`` for the flat batch of ``blocks``.

    ``jt`` (count, m, n): the task Jacobian as given (no weights). ``jbar`` (count, m,
    n_a): eq. (24), unweighted; ``inv_bound`` (count,): the bound of ``‖J̃_Cp⁻¹‖₂``
    above (``inf`` where an elimination met a zero pivot or overflowed); ``sq_p``,
    ``sq_a``: ``‖J̃_Cp‖_F²`` and ``‖J̃_Ca‖_F²`` of the equilibrated rows."""
    count, m, _ = jt.shape
    n_a = len(blocks.active)
    jbar = np.empty((count, m, n_a))
    inv_bound = np.empty(count)
    sq_p = np.empty(count)
    sq_a = np.empty(count)
    orders: dict[Any, Any] = {}     # the static row orders and schedules, kept across chunks
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for s0 in range(0, count, chunk):
            sl = slice(s0, min(count, s0 + chunk))
            out = _chunk(blocks, jt[sl], sl, pivot=False, orders=orders)
            redo = np.flatnonzero(out[4])
            if 8 * redo.size > out[4].size:
                orders.clear()      # the order no longer suits: the next chunk chooses again
            if redo.size:           # the static order failed: partial pivoting of their own
                again = _chunk(blocks.take(np.arange(count)[sl][redo]), jt[sl][redo],
                               slice(None), pivot=True, orders={})
                for o, a in zip(out[:4], again[:4], strict=True):
                    o[redo] = a
            jbar[sl], inv_bound[sl], sq_p[sl], sq_a[sl] = out[:4]
    return jbar, inv_bound, sq_p, sq_a


def _chunk(blocks: ChainBlocks, jt: FloatArray, sl: slice, pivot: bool,
           orders: dict[Any, Any]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray,
                                             NDArray[np.bool_]]:
    """One chunk: ``pivot`` partial pivoting, else the static row orders in ``orders``
    (class index → (r,) or (r, G), ``-1`` → the Schur complement's (s,); and the
    elimination schedules), chosen from the chunk's first configuration where
    missing."""
    cn, m, _ = jt.shape
    active, passive = blocks.active, blocks.passive
    n_a = len(active)
    sh = blocks.shared
    s = len(sh)
    jta = np.ascontiguousarray(jt[:, :, active].transpose(1, 2, 0))       # (m, n_a, cn)
    jts = np.ascontiguousarray(jt[:, :, sh].transpose(1, 2, 0))           # (m, s, cn)
    acc_s = np.zeros((m, s, cn))                # Σ_g V_g Y_B
    acc_a = np.zeros((m, n_a, cn))              # Σ_g V_g Y_A, in active columns
    schur = np.zeros((s, s, cn))
    rhs = np.zeros((s, n_a, cn))
    sq_p = np.zeros(cn)
    sq_a = np.zeros(cn)
    linv_max = np.ones(cn)
    uinv_max = np.zeros(cn)
    yb2 = np.zeros(cn)
    redo = np.zeros(cn, dtype=bool)
    q = 0
    for ci, c in enumerate(blocks.classes):
        r, width, g_n, _ = c.values.shape
        p = c.p
        a = c.act.shape[1]
        mb = g_n * cn
        vals = c.values[..., sl]
        schedule = None
        if not pivot and p:     # a pivoting order, from a first configuration
            if ci not in orders:
                orders[ci] = _class_order(vals[..., 0], p)
            order = orders[ci]
            if order.ndim == 1:             # one order for every chain of the class
                loaded = np.empty((r, width, g_n, cn))
                for i in range(r):          # row by row: plain copies, no gather
                    loaded[i] = vals[order[i]]
                key = ("schedule", ci, tuple(int(o) for o in order))
                if key not in orders:
                    orders[key] = _schedule(_pattern(c)[order], p)
                schedule = orders[key]
            else:
                loaded = np.empty((r, width, g_n, cn))
                for g in range(g_n):        # row by row: plain copies, no gather
                    for i in range(r):
                        loaded[i, :, g] = vals[order[i, g], :, g]
        else:
            loaded = np.array(vals)
        mat = loaded.reshape(r, width, mb)
        scratch = np.empty(max(r - 1, 1) * max(width - 1, 1) * mb)
        # 1. equilibrate the rows
        d = np.sqrt(np.einsum("rwM,rwM->rM", mat, mat))
        d[d == 0] = 1.0
        mat /= d[:, None, :]
        sa = np.einsum("rwM,rwM->M", mat[:, p + s:], mat[:, p + s:])
        sq_a += sa.reshape(g_n, cn).sum(axis=0)
        sq_p += (np.einsum("rwM,rwM->M", mat[:, :p + s], mat[:, :p + s])
                 .reshape(g_n, cn).sum(axis=0))
        # 2. LU on the private columns (multipliers stored below the diagonal)
        lmax = np.zeros(mb)
        if schedule is not None:    # only the products the structural zeros leave
            for j, rows_j, runs in schedule:
                piv = mat[j, j]
                for i in rows_j:
                    lij = mat[i, j] / piv
                    mat[i, j] = lij
                    np.maximum(lmax, np.abs(lij), out=lmax)
                    for t0, t1 in runs:
                        mat[i, t0:t1] -= lij * mat[j, t0:t1]
        for j in range(p if schedule is None else 0):
            if pivot:
                _swap_rows(mat, j, j + np.argmax(np.abs(mat[j:, j]), axis=0))
            lj = mat[j + 1:, j] / mat[j, j]
            mat[j + 1:, j] = lj
            if not pivot and j + 1 < r:
                np.maximum(lmax, np.max(np.abs(lj), axis=0), out=lmax)
            if j + 1 < width:           # the update, through one preallocated buffer
                tmp = scratch[:(r - j - 1) * (width - j - 1) * mb].reshape(
                    r - j - 1, width - j - 1, mb)
                np.multiply(lj[:, None, :], mat[j, None, j + 1:, :], out=tmp)
                mat[j + 1:, j + 1:] -= tmp
        if not pivot:
            redo |= ~(lmax <= MAX_MULTIPLIER).reshape(g_n, cn).all(axis=0)
        # ‖L⁻¹‖_F: forward substitution on the identity (L unit lower, p columns)
        linv = np.zeros((r, r, mb))
        lower = None if schedule is None else _lower_pattern(schedule, r)
        for i in range(r):
            linv[i, i] = 1.0
            for j in range(min(i, p)):
                if lower is None or lower[i, j]:
                    linv[i, :j + 1] -= mat[i, j] * linv[j, :j + 1]
        l2 = np.einsum("ijM,ijM->M", linv, linv).reshape(g_n, cn)
        linv_max = np.maximum(linv_max, np.sqrt(l2.max(axis=0)))
        # U⁻¹ by back substitution, ‖U⁻¹‖_F, and V = J_Tg U⁻¹ (the adjoint)
        if p:
            uinv = np.zeros((p, p, mb))
            for i in range(p - 1, -1, -1):
                row = (-np.einsum("jM,jkM->kM", mat[i, i + 1:p], uinv[i + 1:]) if i + 1 < p
                       else np.zeros((p, mb)))
                row[i] += 1.0
                uinv[i] = row / mat[i, i]
            u2 = np.einsum("ijM,ijM->M", uinv, uinv).reshape(g_n, cn)
            uinv_max = np.maximum(uinv_max, np.sqrt(u2.max(axis=0)))
            jtg = np.ascontiguousarray(jt[:, :, passive[c.cols]].transpose(1, 3, 2, 0))
            v = np.einsum("ikM,kjM->ijM", jtg.reshape(m, p, mb), uinv)          # (m, p, mb)
            y_b = mat[:p, p:p + s]
            y_a = mat[:p, p + s:]
            yb2 += np.einsum("ijM,ijM->M", y_b, y_b).reshape(g_n, cn).sum(axis=0)
            acc_s += np.einsum("ikM,kjM->ijM", v, y_b).reshape(m, s, g_n, cn).sum(axis=2)
            vy_a = np.einsum("ikM,kjM->ijM", v, y_a).reshape(m, a, g_n, cn)
            for g in range(g_n):
                acc_a[:, c.act[g]] += vy_a[:, :, g]
        # the chain's reduced rows enter the Schur complement
        z_b = mat[p:, p:p + s].reshape(r - p, s, g_n, cn)
        z_a = mat[p:, p + s:].reshape(r - p, a, g_n, cn)
        for g in range(g_n):
            for t in range(r - p):
                schur[q] = z_b[t, :, g]
                rhs[q, c.act[g]] = z_a[t, :, g]
                q += 1
    n_free = len(blocks.structure.free_rows)
    if n_free:
        fr = blocks.free[..., sl]
        d = np.sqrt(np.einsum("fwc,fwc->fc", fr, fr))
        d[d == 0] = 1.0
        fr = fr / d[:, None, :]
        sq_p += np.einsum("fwc,fwc->c", fr[:, :s], fr[:, :s])
        sq_a += np.einsum("fwc,fwc->c", fr[:, s:], fr[:, s:])
        schur[q:q + n_free] = fr[:, :s]
        rhs[q:q + n_free] = fr[:, s:]
        q += n_free
    if q != s:
        raise AssertionError(f"Schur complement has {q} rows for {s} shared columns")
    # 3. S⁻¹ by Gauss–Jordan: the first configuration's pivoting order with the same
    # threshold on the multipliers below the diagonal, or partial pivoting
    aug = np.concatenate([schur, np.broadcast_to(np.eye(s)[:, :, None], (s, s, cn))], axis=1)
    if not pivot and s:
        if -1 not in orders:
            orders[-1] = _pivot_order(aug[:, :, 0], s)
        aug = np.take(aug, orders[-1], axis=0)
        lmax = np.zeros(cn)
    for j in range(s):
        if pivot:
            _swap_rows(aug, j, j + np.argmax(np.abs(aug[j:, j]), axis=0))
        if not pivot and j + 1 < s:
            np.maximum(lmax, np.max(np.abs(aug[j + 1:, j] / aug[j, j]), axis=0), out=lmax)
        aug[j] /= aug[j, j]
        f = aug[:, j].copy()
        f[j] = 0.0
        aug -= f[:, None, :] * aug[j][None]
    if not pivot and s:
        redo |= ~(lmax <= MAX_MULTIPLIER)
    s_inv = aug[:, s:]
    rho_s = np.sqrt(np.einsum("ijc,ijc->c", s_inv, s_inv))
    x_s = -np.einsum("ikc,kjc->ijc", s_inv, rhs)                               # (s, n_a, cn)
    jbar = jta + np.einsum("ikc,kjc->ijc", jts - acc_s, x_s) - acc_a
    bound = linv_max * (uinv_max + rho_s + uinv_max * np.sqrt(yb2) * rho_s)
    bound = np.where(np.isfinite(bound), bound, np.inf)
    return np.ascontiguousarray(jbar.transpose(2, 0, 1)), bound, sq_p, sq_a, redo
