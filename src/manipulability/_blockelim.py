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
   square Schur complement ``S x_s = −M θ̇_a`` on the shared columns;
3. the task side by the adjoint, so that the chains' joint rates are never
   formed: the task rows ``J_Tg`` ride along below the chain's rows as rows that
   are eliminated (in the private columns) but never pivot; their multipliers are
   ``V_g = J_Tg U_g⁻¹``, and their remainders ``−V_g [Y_B | Y_A]`` one product
   (``einsum``) after the elimination. Summed over the chains they give the task rows
   ``[T_s | T_a] = [J_Ts − Σ V_g Y_B | J_Ta − Σ V_g Y_A]`` of the bordered system
   ``[[S, M], [T_s, T_a]]``, whose Schur complement is ``J̄_T = T_a − T_s S⁻¹ M``:
   the LU of ``S`` (the same pivoting rule) with the task rows riding along again
   leaves ``J̄_T`` in them, and ``S⁻¹`` follows from ``[S | I]`` by back
   substitution. Where a class's task rows are zero in its private columns over
   the whole chunk (a task on the shared joints only: the Delta robot's platform)
   ``V_g = 0`` and they do not ride along at all.

Each step of an elimination is one rectangular update ``rows −= multipliers ·
pivot row`` over the chunk: with one static order per class it covers only the
structural nonzeros of the class's blocks over the whole batch (fill-in
included, :func:`_plan`); the rows and columns it takes in beyond them hold exact
zeros in the multipliers or the pivot row and are left as they are.

The bound: ``J_Cp = Πᵀ L T`` with ``L = diag(L_g, I)`` and ``T = [[U, Y_B], [0, S]]``
(block upper triangular), hence ``‖J_Cp⁻¹‖₂ ≤ ‖L⁻¹‖₂ ‖T⁻¹‖₂ ≤ max_g ‖L_g⁻¹‖_F ·
(ρ_U + ρ_S + ρ_U ‖Y_B‖_F ρ_S)`` with ``ρ_U = max_g ‖U_g⁻¹‖_F`` and
``ρ_S = ‖S⁻¹‖_F`` (``T⁻¹ = [[U⁻¹, −U⁻¹ Y_B S⁻¹], [0, S⁻¹]]``). ``L_g⁻¹`` and
``U_g⁻¹`` are computed explicitly (``L_g⁻¹`` by the elimination's row operations
on the identity: its rows above the first row with a multiplier, and its columns
right of ``P``, are the identity's, one each to ``‖L_g⁻¹‖_F²``), ``S⁻¹`` as above.
The bound is looser than ``‖J_Cp⁻¹‖`` by a modest factor; it decides only which
configurations the fast path may answer (the rest go to the dense engine), never
a result.

The arrays are laid out with the batch as the last, contiguous axis, chunk by
chunk, so that every step of the small factorisations is one vector operation
over thousands of configurations — no LAPACK call per tiny matrix.
"""

from __future__ import annotations

import functools
import weakref
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .blocks import BlockClass, ChainBlocks
from .structure import as_index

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


class _Step(NamedTuple):
    """Pivot ``j`` of an elimination plan: the chain's rows ``lo … hi − 1`` (and every
    task row) take a multiplier of the pivot row, the columns ``cols`` cover the pivot
    row's nonzeros right of ``j`` (``None``: it has none there) and ``pcols`` those
    among the private columns, and the rows ``ulo … uhi − 1`` of ``U`` are those with
    a nonzero in column ``j``."""

    j: int
    lo: int
    hi: int
    cols: slice | None
    pcols: slice | None
    ulo: int
    uhi: int


def _cover(cols: NDArray[np.intp]) -> slice | None:
    """One slice covering sorted column indices: the indices themselves where they are
    equally spaced, else their span (the columns between are structural zeros of the
    pivot row: updating them changes nothing)."""
    if not len(cols):
        return None
    c0, c1 = int(cols[0]), int(cols[-1]) + 1
    if len(cols) > 1:
        step = np.diff(cols)
        if np.all(step == step[0]):
            return slice(c0, c1, int(step[0]))
    return slice(c0, c1)


def _plan(pattern: NDArray[np.bool_], p: int) -> tuple[_Step, ...]:
    """The symbolic LU of a pattern (rows in elimination order, fill-in included), as
    one rectangular update per pivot: the rows from the first with a structurally
    nonzero multiplier, the columns :func:`_cover` of the pivot row. A row or column
    the rectangle takes in beyond the schedule holds a structural zero — an exact
    zero — in the multiplier or the pivot row, so the update leaves it as it is."""
    pat = np.array(pattern)
    r = pat.shape[0]
    steps: list[tuple[int, int, int, slice | None, slice | None]] = []
    for j in range(p):
        rows = np.flatnonzero(pat[j + 1:, j]) + j + 1
        cols = np.flatnonzero(pat[j, j + 1:]) + j + 1
        pat[np.ix_(rows, cols)] = True
        steps.append((j, int(rows[0]) if len(rows) else r, int(rows[-1]) + 1 if len(rows) else r,
                      _cover(cols), _cover(cols[cols < p])))
    out = []
    for j, lo, hi, cover, pcover in steps:
        above = np.flatnonzero(pat[:j, j])
        out.append(_Step(j, lo, hi, cover, pcover, int(above[0]) if len(above) else 0,
                         int(above[-1]) + 1 if len(above) else 0))
    return tuple(out)


@functools.lru_cache(maxsize=64)
def _dense_plan(r: int, width: int, p: int) -> tuple[_Step, ...]:
    """The plan of a full pattern: every row below the pivot, every column right of it."""
    return tuple(_Step(j, j + 1, r, slice(j + 1, width) if j + 1 < width else None,
                       slice(j + 1, p) if j + 1 < p else None, 0, j) for j in range(p))


def _buffer(work: dict[Any, FloatArray], name: Any, shape: tuple[int, ...],
            zeroed: bool = False) -> FloatArray:
    """A scratch array of ``shape`` kept in ``work`` from chunk to chunk: each chunk
    writes what it reads, except, where ``zeroed``, the entries no chunk ever writes
    (zero from the start)."""
    buf = work.get(name)
    if buf is None or buf.shape != shape:
        buf = work[name] = np.zeros(shape) if zeroed else np.empty(shape)
    return buf


def _update(dst: FloatArray, a: FloatArray, b: FloatArray, scratch: FloatArray) -> None:
    """``dst −= a · b`` (broadcast), the product in ``scratch`` (flat, large enough)."""
    tmp = scratch[:dst.size].reshape(dst.shape)
    np.multiply(a, b, out=tmp)
    np.subtract(dst, tmp, out=dst)


def regular_solve(blocks: ChainBlocks, jt: FloatArray,
                  chunk: int = CHUNK) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(jbar, inv_bound, sq_p, sq_a)`` for the flat batch of ``blocks``.

    ``jt`` (count, m, n): the task Jacobian as given (no weights); read batch last
    without a copy where it is stored so (``jt.transpose(1, 2, 0)`` contiguous in its
    last axis, as the Gough–Stewart builder writes it). ``jbar`` (count, m, n_a):
    eq. (24), unweighted, a transposed view of an array stored batch last;
    ``inv_bound`` (count,): the bound of ``‖J̃_Cp⁻¹‖₂`` above (``inf`` where an
    elimination met a zero pivot or overflowed); ``sq_p``, ``sq_a``: ``‖J̃_Cp‖_F²``
    and ``‖J̃_Ca‖_F²`` of the equilibrated rows."""
    count, m, _ = jt.shape
    n_a = len(blocks.active)
    jtl = jt.transpose(1, 2, 0)
    batch_last = jtl.strides[-1] == jtl.itemsize
    jbar = np.empty((m, n_a, count))
    inv_bound = np.empty(count)
    sq_p = np.empty(count)
    sq_a = np.empty(count)
    orders: dict[Any, Any] = {}     # the static row orders and plans, kept across chunks
    work: dict[Any, FloatArray] = {}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for s0 in range(0, count, chunk):
            sl = slice(s0, min(count, s0 + chunk))
            jtc = jtl[..., sl] if batch_last else np.ascontiguousarray(jtl[..., sl])
            out = _chunk(blocks, jtc, sl, False, orders, work)
            redo = np.flatnonzero(out[4])
            if 8 * redo.size > out[4].size:
                orders.clear()      # the order no longer suits: the next chunk chooses again
            if redo.size:           # the static order failed: partial pivoting of their own
                again = _chunk(blocks.take(np.arange(count)[sl][redo]), jtc[..., redo],
                               slice(None), True, {})
                out[0][..., redo] = again[0]
                for o, a in zip(out[1:4], again[1:4], strict=True):
                    o[redo] = a
            jbar[..., sl], inv_bound[sl], sq_p[sl], sq_a[sl] = out[:4]
    return jbar.transpose(2, 0, 1), inv_bound, sq_p, sq_a


def _chunk(blocks: ChainBlocks, jt: FloatArray, sl: slice, pivot: bool,
           orders: dict[Any, Any], work: dict[Any, FloatArray] | None = None
           ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """One chunk: ``jt`` (m, n, cn) its task Jacobian, batch last; ``pivot`` partial
    pivoting, else the static row orders in ``orders`` (class index → (r,) or (r, G),
    ``-1`` → the Schur complement's (s,), ``-2`` → its inverse; and the elimination
    plans), chosen from the chunk's first configuration where missing; ``work``:
    scratch arrays kept from chunk to chunk. Returns ``J̄_T`` (m, n_a, cn), batch last
    (a view of a scratch array), the bound, the squared norms and which configurations
    broke the static order."""
    work = {} if work is None else work
    m, _, cn = jt.shape
    active, passive = blocks.active, blocks.passive
    n_a = len(active)
    sh = blocks.shared
    s = len(sh)
    e = s + n_a
    # the Schur system [S | M | I] (s rows) over the task rows [T_s | T_a | ·] (m rows):
    # the LU of S leaves J̄_T = T_a − T_s S⁻¹ M in the task rows, back substitution
    # S⁻¹ in the last block
    aug = _buffer(work, "aug", (s + m, e + s, cn))
    aug.fill(0.0)
    aug[s:, :s] = jt[:, as_index(sh)]
    aug[s:, s:e] = jt[:, as_index(active)]
    sq_p = np.zeros(cn)
    sq_a = np.zeros(cn)
    linv_max = np.ones(cn)
    uinv_max = np.zeros(cn)
    yb2 = np.zeros(cn)
    redo = np.zeros(cn, dtype=bool)
    # the Schur complement's row q goes to row spos[q] (its static pivoting order)
    spos = orders[-2] if not pivot and -2 in orders else np.arange(s)
    q = 0
    for ci, c in enumerate(blocks.classes):
        r, width, g_n, _ = c.values.shape
        p = c.p
        mb = g_n * cn
        vals = c.values[..., sl]
        order = None
        plan = _dense_plan(r, width, p)
        if not pivot and p:     # a pivoting order, from a first configuration
            if ci not in orders:
                orders[ci] = _class_order(vals[..., 0], p)
            order = orders[ci]
            if order.ndim == 1:             # one order for every chain of the class
                key = ("plan", ci, tuple(int(o) for o in order))
                if key not in orders:
                    orders[key] = _plan(_pattern(c)[order], p)
                plan = orders[key]
        # 1. the rows in the pivoting order, divided by their norms; below them the task
        # rows [J_Tg | 0 | 0], which the elimination turns into [0 | −V_g Y_B | −V_g Y_A]
        # task rows whose private columns are all zero in the chunk (a task on the
        # shared joints only, as the Delta's platform) have V_g = 0: they stay out
        jtp = jt[:, passive[c.cols].T]
        mt = m if jtp.any() else 0
        buf = _buffer(work, ("rows", ci, mt), (r + mt, width, g_n, cn))
        if order is not None and order.ndim == 1:
            for i, o in enumerate(order):   # row by row: no gather
                buf[i] = vals[o]
        elif order is None:
            buf[:r] = vals
        else:
            for g in range(g_n):
                for i in range(r):
                    buf[i, :, g] = vals[order[i, g], :, g]
        # the squared row norms from the copy (contiguous, in the cache), then the rows
        # divided in place
        mat = buf.reshape(r + mt, width, mb)
        rows = mat[:r]
        d2 = np.einsum("rwM,rwM->rM", rows, rows)
        da2 = np.einsum("rwM,rwM->rM", rows[:, p + s:], rows[:, p + s:])
        rd = 1.0 / np.sqrt(d2)
        rd[d2 == 0] = 1.0
        rows *= rd[:, None]
        if mt:
            buf[r:, :p] = jtp
        rd *= rd
        sq_a += np.einsum("rM,rM->M", da2, rd).reshape(g_n, cn).sum(axis=0)
        sq_p += np.einsum("rM,rM->M", d2 - da2, rd).reshape(g_n, cn).sum(axis=0)
        scratch = _buffer(work, ("scratch", ci), ((r + m) * width * mb,))
        # 2. LU on the private columns (multipliers stored below the diagonal), one
        # rectangle per pivot (module docstring); the task rows go along
        rpiv = _buffer(work, ("rpiv", ci), (p, mb))
        lmax = np.zeros(mb)
        for j, lo, hi, cols, pcols, _, _ in plan:
            if pivot:
                _swap_rows(mat[:r], j, j + np.argmax(np.abs(mat[j:r, j]), axis=0))
            np.divide(1.0, mat[j, j], out=rpiv[j])
            mult = mat[lo:, j]              # (rows hi … r − 1: exact zeros)
            np.multiply(mult, rpiv[j], out=mult)
            if lo < hi:
                if not pivot:
                    np.maximum(lmax, np.max(np.abs(mat[lo:hi, j]), axis=0), out=lmax)
                if cols is not None:
                    _update(mat[lo:hi, cols], mat[lo:hi, j, None], mat[j, None, cols], scratch)
            if pcols is not None and mt:   # the task rows: their private columns now, the rest below
                _update(mat[r:, pcols], mat[r:, j, None], mat[j, None, pcols], scratch)
        if not pivot:
            redo |= ~(lmax <= MAX_MULTIPLIER).reshape(g_n, cn).all(axis=0)
        # ‖L⁻¹‖_F: the rows of L⁻¹ from the first row t0 with a multiplier (those above
        # are the identity's) in its first p columns (the others are the identity's),
        # by the same row operations on [I; 0]
        t0 = min((st.lo for st in plan), default=r)
        linv = _buffer(work, ("linv", ci), (r - t0, p, mb))
        linv.fill(0.0)
        for i in range(t0, p):
            linv[i - t0, i] = 1.0
        for j, lo, hi, _, _, _, _ in plan:
            if lo >= hi:
                continue
            if j < t0:              # row j of L⁻¹ is e_j
                np.subtract(linv[lo - t0:hi - t0, j], mat[lo:hi, j], out=linv[lo - t0:hi - t0, j])
            else:
                _update(linv[lo - t0:hi - t0, :j + 1], mat[lo:hi, j, None],
                        linv[j - t0, None, :j + 1], scratch)
        l2 = (np.einsum("ijM,ijM->M", linv, linv) + (t0 + r - max(p, t0))).reshape(g_n, cn)
        np.maximum(linv_max, np.sqrt(l2.max(axis=0)), out=linv_max)
        # ‖U⁻¹‖_F: U⁻¹ by back substitution, column by column from the last
        if p:
            uinv = _buffer(work, ("uinv", ci), (p, p, mb), zeroed=True)
            for i in range(p):              # (its strictly lower part stays zero)
                uinv[i, i + 1:] = 0.0
                uinv[i, i] = 1.0
            for j, _, _, _, _, ulo, uhi in reversed(plan):
                np.multiply(uinv[j, j:], rpiv[j], out=uinv[j, j:])
                if ulo < uhi:
                    _update(uinv[ulo:uhi, j:], mat[ulo:uhi, j, None], uinv[j, None, j:],
                            scratch)
            u2 = np.einsum("ijM,ijM->M", uinv, uinv).reshape(g_n, cn)
            np.maximum(uinv_max, np.sqrt(u2.max(axis=0)), out=uinv_max)
            y_b = mat[:p, p:p + s]
            yb2 += np.einsum("ijM,ijM->M", y_b, y_b).reshape(g_n, cn).sum(axis=0)
        # 3. the task rows' remainders −V_g [Y_B | Y_A] (their multipliers are V_g), and
        # the chain's reduced rows, enter the system
        if mt:
            vy = np.einsum("ikM,kjM->ijM", mat[r:, :p], mat[:p, p:]).reshape(
                m, width - p, g_n, cn)
            aug[s:, :s] -= vy[:, :s].sum(axis=2)
        for g in range(g_n):
            if mt:
                for k, col in enumerate(c.act[g]):  # column by column: no fancy indexing
                    aug[s:, s + col] -= vy[:, s + k, g]
            for t in range(p, r):
                dest = spos[q]
                aug[dest, :s] = buf[t, p:p + s, g]
                for k, col in enumerate(c.act[g]):
                    aug[dest, s + col] = buf[t, p + s + k, g]
                q += 1
    n_free = len(blocks.structure.free_rows)
    if n_free:
        fr = blocks.free[..., sl]
        d = np.sqrt(np.einsum("fwc,fwc->fc", fr, fr))
        d[d == 0] = 1.0
        fr = fr / d[:, None, :]
        sq_p += np.einsum("fwc,fwc->c", fr[:, :s], fr[:, :s])
        sq_a += np.einsum("fwc,fwc->c", fr[:, s:], fr[:, s:])
        for f in range(n_free):
            aug[spos[q], :e] = fr[f]
            q += 1
    if q != s:
        raise AssertionError(f"Schur complement has {q} rows for {s} shared columns")
    # 4. LU of S, the task rows and M going along: the first configuration's pivoting
    # order with the same threshold on the multipliers, or partial pivoting. Before
    # pivot j, row j is nonzero in the columns j … e + j only (S's columns right of
    # the eliminated ones, M, and the first j + 1 of the identity's). The task rows'
    # M part ends as J̄_T = T_a − T_s S⁻¹ M; S⁻¹ follows by back substitution.
    if not pivot and s and -1 not in orders:   # the order, from the first configuration
        orders[-1] = perm = _pivot_order(aug[:s, :e, 0], s)
        orders[-2] = np.argsort(perm)           # where the next chunks write row q
        aug[:s, :e] = aug[perm, :e]
    for i in range(s):
        aug[i, e + i] = 1.0
    lmax_s = np.zeros(cn)
    rps = _buffer(work, "rps", (s, cn))
    gj = _buffer(work, "gj", ((s + m) * e * cn,))
    for j in range(s):
        if pivot:
            _swap_rows(aug[:s], j, j + np.argmax(np.abs(aug[j:s, j]), axis=0))
        np.divide(1.0, aug[j, j], out=rps[j])
        mult = aug[j + 1:, j]
        np.multiply(mult, rps[j], out=mult)
        if not pivot and j + 1 < s:
            np.maximum(lmax_s, np.max(np.abs(mult[:s - j - 1]), axis=0), out=lmax_s)
        span = slice(j + 1, e + j + 1)
        _update(aug[j + 1:, span], mult[:, None], aug[j, None, span], gj)
    if not pivot and s:
        redo |= ~(lmax_s <= MAX_MULTIPLIER)
    inv = aug[:s, e:]               # L_S⁻¹ Π → S⁻¹ = U_S⁻¹ L_S⁻¹ Π, row by row from the last
    for j in range(s - 1, -1, -1):
        np.multiply(inv[j], rps[j], out=inv[j])
        if j:
            _update(inv[:j], aug[:j, j, None], inv[j, None], gj)
    s_inv = aug[:s, e:]
    rho_s = np.sqrt(np.einsum("ijc,ijc->c", s_inv, s_inv))
    bound = linv_max * (uinv_max + rho_s + uinv_max * np.sqrt(yb2) * rho_s)
    bound = np.where(np.isfinite(bound), bound, np.inf)
    return aug[s:, s:e], bound, sq_p, sq_a, redo
