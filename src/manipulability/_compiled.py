"""Compiled kernels (numba, the optional extra ``fast``), each checked against the
pure numpy path it replaces (``tests/test_fast_paths.py``, ``tests/test_blocks.py``).

:func:`block_regular` is the regular path of a chain-structured batch on its block
form (:mod:`manipulability._blockelim`) fused into one pass over the configurations,
with the weights, ``σ_max(J_T)`` and the eigen-decomposition of the Gram matrix of
``J̄_T``. :func:`_lanes_kernel` runs :data:`LANES`
configurations side by side, every innermost loop over them, so that it compiles to
SIMD instructions; it keeps the first configuration's pivoting order under a
threshold on the multipliers, and the configurations where that fails are done again
one lane at a time, each in its own partial-pivoting order. For serial chains,
:func:`chain_jacobian` is the kinematics walk of
:class:`manipulability.chains.SerialChain`, and :func:`gram_eigh` the eigen-decomposition
of Gram matrices that replaces the batched LAPACK call of the serial and regular
paths (``tests/test_serial_path.py``). Every eigen-decomposition here is
:func:`_jacobi_block`: cyclic Jacobi over blocks of configurations, each rotation one
vector operation over them, on the upper triangle only. Opt-in: used only when numba is importable and
the environment variable ``MANIPULABILITY_NUMBA`` is ``1`` (the first call compiles
for about half a minute; the compiled code is cached).
"""

from __future__ import annotations

import importlib.util
import math
import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _blockelim
from .linalg import sigma_usable

#: numba, imported on first use of a kernel (importing it costs about 0.3 s, which
#: every ``import manipulability`` would otherwise pay)
numba: Any = None

FloatArray = NDArray[np.float64]

#: an index into the batch axis as an unsigned integer: numba then skips the wraparound
#: of negative indices, which would turn every load over the lanes into a gather
_u = np.uint64


def available() -> bool:
    """Whether numba is installed (found without importing it)."""
    return numba is not None or importlib.util.find_spec("numba") is not None


def enabled() -> bool:
    """Whether the compiled kernels are used (numba installed, ``MANIPULABILITY_NUMBA=1``)."""
    return os.environ.get("MANIPULABILITY_NUMBA", "0") == "1" and available()


def _load() -> None:
    """Import numba and compile the helpers the kernels call (once)."""
    global numba, _scale_lanes_c, _pivot_order_c, _permute_rows_c, _jacobi_block_c, _tail_lanes_c
    global _rotate6_c, _sweep6_c, _prefetch_c, _rotation_c
    if numba is not None:
        return
    import numba as nb

    _prefetch_c = _prefetch_intrinsic()

    _pivot_order_c = nb.njit(cache=True)(_pivot_order)
    _permute_rows_c = nb.njit(cache=True)(_permute_rows)
    _rotation_c = nb.njit(inline="always", error_model="numpy")(_rotation)
    _jacobi_block_c = nb.njit(cache=True, error_model="numpy")(_jacobi_block)
    _rotate6_c = nb.njit(inline="always", error_model="numpy", fastmath={"contract"})(_rotate6)
    _sweep6_c = nb.njit(cache=True, error_model="numpy", fastmath={"contract"})(_sweep6)
    _scale_lanes_c = nb.njit(cache=True)(_scale_lanes)
    _tail_lanes_c = nb.njit(cache=True, error_model="numpy",
                            fastmath={"contract"})(_tail_lanes)
    numba = nb


def _prefetch(a: Any, offset: int) -> None:  # pragma: no cover - replaced when compiled
    """Ask for the cache line of element ``offset`` of ``a`` (flat, C order) into the
    caches: no effect on any value (an intrinsic when compiled, see
    :func:`_prefetch_intrinsic`)."""


def _prefetch_intrinsic() -> Any:
    """``_prefetch(a, offset)`` as an LLVM ``llvm.prefetch`` (read, into L2 and
    outward, data): a hint only, it never faults, and it changes no value. The lanes
    kernel reads each block's values from about 350 places 800 kB apart (one per
    structural nonzero and entry of ``J_T``), more streams than the hardware
    prefetchers follow, so it asks for the next block's while it works on this one."""
    from llvmlite import ir
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    @intrinsic
    def prefetch(typingctx: Any, arr: Any, offset: Any) -> Any:
        if not isinstance(arr, types.Array) or not isinstance(offset, types.Integer):
            return None

        def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
            ary = context.make_array(signature.args[0])(context, builder, args[0])
            ptr = cgutils.gep(builder, ary.data, args[1])
            i8p = ir.IntType(8).as_pointer()
            i32 = ir.IntType(32)
            # the intrinsic's name carries its pointer type: "p0" where llvmlite's
            # pointers are opaque ("ptr"), "p0i8" where they are typed ("i8*")
            name = "llvm.prefetch.p0" if str(i8p) == "ptr" else "llvm.prefetch.p0i8"
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]), name)
            builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(2), i32(1)])
            return context.get_dummy_value()

        return types.void(arr, offset), codegen

    return prefetch


def _lanes_kernel(vals: Any, free: Any, act: Any, colj: Any, shj: Any, actj: Any,
                  lit: Any, up: Any, weighted_a: bool, weighted_t: bool, pat: Any, jtl: Any,
                  tau: float, nl: int, n_e: int, jbar: Any, bound: Any, sq_p: Any, sq_a: Any,
                  jt_scale: Any, w_out: Any, v_out: Any,
                  redo: Any) -> None:  # pragma: no cover - compiled
    """:func:`manipulability._blockelim.regular_solve` fused with the rest of the regular
    path (the weights, ``σ_max(J_T)`` and the eigen-decomposition of ``J̄_T J̄_Tᵀ``), for
    one class of chains, ``nl`` consecutive configurations at a time: every innermost
    loop runs over these lanes (the batch is the contiguous axis of the blocks and of
    ``jtl``, ``J_T`` batch last (m, n, count)), so it compiles to SIMD instructions. The
    row order of each chain and of the Schur complement is the partial-pivoting order of
    the block's first configuration on its equilibrated rows, kept while every multiplier
    stays within ``tau`` (threshold pivoting, as :mod:`manipulability._blockelim`); a
    configuration where one does not is flagged in ``redo``. With ``nl = 1`` that order
    is the configuration's own: partial pivoting. Only whole blocks of ``nl``. The
    eigen-decomposition is of ``J̄_T``'s first ``n_e`` columns."""
    r, wd, n_g, count = vals.shape
    p = colj.shape[1]
    s = shj.shape[0]
    a = act.shape[1]
    n_free = free.shape[0]
    m = jtl.shape[0]
    n_a = actj.shape[0]
    n_blocks = count // nl
    n_jt = jtl.shape[1]
    for b in numba.prange(n_blocks):
        c0 = b * nl
        nxt = nl >= 8 and b + 1 < n_blocks
        mat = np.empty((r, wd, nl))
        order = np.empty(r, dtype=np.int64)
        sord = np.empty(max(s, 1), dtype=np.int64)
        work = np.empty((r, wd))
        sym = np.empty((r, wd), dtype=np.bool_)
        cols = np.empty(wd, dtype=np.int64)
        linv = np.empty((r, r, nl))
        uinv = np.empty((max(p, 1), max(p, 1), nl))
        vmat = np.empty((m, max(p, 1), nl))
        acc_s = np.zeros((m, max(s, 1), nl))
        acc_a = np.zeros((m, n_a, nl))
        aug = np.empty((max(s, 1), 2 * max(s, 1), nl))
        rhs = np.zeros((max(s, 1), n_a, nl))
        xs = np.empty((max(s, 1), n_a, nl))
        jbl = np.empty((m, n_a, nl))
        dl = np.empty(nl)
        lmax = np.zeros(nl)
        sp = np.zeros(nl)
        sa = np.zeros(nl)
        linv_max = np.ones(nl)
        uinv_max = np.zeros(nl)
        yb2 = np.zeros(nl)
        l2 = np.empty(nl)
        q = 0
        for g in range(n_g):
            # the first configuration's pivoting order for this chain, equilibrated rows
            for i in range(r):
                acc = 0.0
                for j in range(wd):
                    work[i, j] = vals[i, j, g, c0]
                    acc += work[i, j] * work[i, j]
                acc = np.sqrt(acc) if acc > 0.0 else 1.0
                for j in range(wd):
                    work[i, j] /= acc
            _pivot_order_c(work, p, order)
            for i in range(r):                 # load in that order and equilibrate
                src = order[i]
                if nxt:                        # the next block's row i, while this loads
                    for j in range(wd):
                        if pat[i, j]:
                            base = ((i * wd + j) * n_g + g) * count + c0 + nl
                            for k in range(0, nl, 8):
                                _prefetch_c(vals, base + k)
                    if i < m:                  # and a share of its J_T
                        for col in range(g * n_jt // n_g, (g + 1) * n_jt // n_g):
                            base = (i * n_jt + col) * count + c0 + nl
                            for k in range(0, nl, 8):
                                _prefetch_c(jtl, base + k)
                for j in range(wd):            # the structure, in that order
                    sym[i, j] = pat[src, j]
                for lane in range(nl):
                    dl[lane] = 0.0
                for j in range(wd):
                    if sym[i, j]:
                        for lane in range(nl):
                            x = vals[src, j, g, _u(c0 + lane)]
                            mat[i, j, lane] = x
                            dl[lane] += x * x
                    else:
                        for lane in range(nl):
                            mat[i, j, lane] = 0.0
                for lane in range(nl):
                    x = np.sqrt(dl[lane])
                    dl[lane] = 1.0 / x if x > 0.0 else 1.0
                for j in range(wd):
                    if sym[i, j]:
                        for lane in range(nl):
                            x = mat[i, j, lane] * dl[lane]
                            mat[i, j, lane] = x
                            if j < p + s:
                                sp[lane] += x * x
                            else:
                                sa[lane] += x * x
            # the symbolic LU (fill-in) of the structure: only its products are done
            for j in range(p):
                for i in range(j + 1, r):
                    if sym[i, j]:
                        for t in range(j + 1, wd):
                            if sym[j, t]:
                                sym[i, t] = True
            for j in range(p):                 # LU in the static order
                ncj = 0
                for t in range(j + 1, wd):
                    if sym[j, t]:
                        cols[ncj] = t
                        ncj += 1
                for lane in range(nl):
                    dl[lane] = 1.0 / mat[j, j, lane]
                for i in range(j + 1, r):
                    if not sym[i, j]:
                        continue
                    for lane in range(nl):
                        lij = mat[i, j, lane] * dl[lane]
                        mat[i, j, lane] = lij
                        lmax[lane] = max(lmax[lane], abs(lij))
                    for k in range(ncj):
                        t = cols[k]
                        for lane in range(nl):
                            mat[i, t, lane] -= mat[i, j, lane] * mat[j, t, lane]
            for lane in range(nl):             # ‖L⁻¹‖_F
                l2[lane] = 0.0
            for i in range(r):
                for t in range(i):
                    for lane in range(nl):
                        linv[i, t, lane] = 0.0
                for j in range(min(i, p)):
                    if sym[i, j]:
                        for t in range(j + 1):
                            for lane in range(nl):
                                linv[i, t, lane] -= mat[i, j, lane] * linv[j, t, lane]
                for t in range(i):
                    for lane in range(nl):
                        l2[lane] += linv[i, t, lane] * linv[i, t, lane]
                for lane in range(nl):
                    linv[i, i, lane] = 1.0
                    l2[lane] += 1.0
            for lane in range(nl):
                linv_max[lane] = max(linv_max[lane], np.sqrt(l2[lane]))
            if p:
                for lane in range(nl):         # U⁻¹ (upper triangular) and ‖U⁻¹‖_F
                    l2[lane] = 0.0
                for i in range(p - 1, -1, -1):
                    for lane in range(nl):
                        dl[lane] = 1.0 / mat[i, i, lane]
                    for t in range(i):
                        for lane in range(nl):
                            uinv[i, t, lane] = 0.0
                    for t in range(i, p):
                        for lane in range(nl):
                            uinv[i, t, lane] = 1.0 if i == t else 0.0
                        for j in range(i + 1, t + 1):
                            if sym[i, j]:
                                for lane in range(nl):
                                    uinv[i, t, lane] -= mat[i, j, lane] * uinv[j, t, lane]
                        for lane in range(nl):
                            x = uinv[i, t, lane] * dl[lane]
                            uinv[i, t, lane] = x
                            l2[lane] += x * x
                for lane in range(nl):
                    uinv_max[lane] = max(uinv_max[lane], np.sqrt(l2[lane]))
                for qq in range(m):            # V = J_Tg U⁻¹
                    for t in range(p):
                        for lane in range(nl):
                            vmat[qq, t, lane] = 0.0
                        for j in range(t + 1):
                            col = colj[g, j]
                            for lane in range(nl):
                                vmat[qq, t, lane] += jtl[qq, col, _u(c0 + lane)] * uinv[j, t, lane]
                for i in range(p):
                    for t in range(s):
                        if sym[i, p + t]:
                            for lane in range(nl):
                                yb2[lane] += mat[i, p + t, lane] * mat[i, p + t, lane]
                for qq in range(m):
                    for t in range(s):
                        for j in range(p):
                            if sym[j, p + t]:
                                for lane in range(nl):
                                    acc_s[qq, t, lane] += vmat[qq, j, lane] * mat[j, p + t,
                                                                                  lane]
                    for t in range(a):
                        col = act[g, t]
                        for j in range(p):
                            if sym[j, p + s + t]:
                                for lane in range(nl):
                                    acc_a[qq, col, lane] += (vmat[qq, j, lane]
                                                             * mat[j, p + s + t, lane])
            for t in range(r - p):             # the chain's rows of the Schur complement
                for j in range(s):
                    for lane in range(nl):
                        aug[q, j, lane] = mat[p + t, p + j, lane]
                for j in range(a):
                    col = act[g, j]
                    for lane in range(nl):
                        rhs[q, col, lane] = mat[p + t, p + s + j, lane]
                q += 1
        for i in range(n_free):
            if nxt:
                for j in range(s + n_a):
                    base = (i * (s + n_a) + j) * count + c0 + nl
                    for k in range(0, nl, 8):
                        _prefetch_c(free, base + k)
            for lane in range(nl):
                dl[lane] = 0.0
            for j in range(s + n_a):
                for lane in range(nl):
                    dl[lane] += free[i, j, _u(c0 + lane)] * free[i, j, _u(c0 + lane)]
            for lane in range(nl):
                dl[lane] = np.sqrt(dl[lane])
                if dl[lane] == 0.0:
                    dl[lane] = 1.0
            for j in range(s):
                for lane in range(nl):
                    x = free[i, j, _u(c0 + lane)] / dl[lane]
                    aug[q, j, lane] = x
                    sp[lane] += x * x
            for j in range(n_a):
                for lane in range(nl):
                    x = free[i, s + j, _u(c0 + lane)] / dl[lane]
                    rhs[q, j, lane] = x
                    sa[lane] += x * x
            q += 1
        # the Schur complement: the first configuration's pivoting order, then Gauss–Jordan
        swork = np.empty((max(s, 1), max(s, 1)))
        for i in range(s):
            for j in range(s):
                swork[i, j] = aug[i, j, 0]
        _pivot_order_c(swork, s, sord)
        for i in range(s):
            for j in range(s):
                for lane in range(nl):
                    aug[i, s + j, lane] = 1.0 if i == j else 0.0
        _permute_rows_c(aug, rhs, s, sord)
        for j in range(s):
            # row j's nonzeros: columns j … s − 1 and, of the identity's columns, s … s + j
            for lane in range(nl):
                dl[lane] = 1.0 / aug[j, j, lane]
            for i in range(j + 1, s):
                for lane in range(nl):
                    lmax[lane] = max(lmax[lane], abs(aug[i, j, lane] * dl[lane]))
            for t in range(j, s + j + 1):
                for lane in range(nl):
                    aug[j, t, lane] *= dl[lane]
            for i in range(s):
                if i != j:
                    for lane in range(nl):
                        dl[lane] = aug[i, j, lane]
                    for t in range(j, s + j + 1):
                        for lane in range(nl):
                            aug[i, t, lane] -= dl[lane] * aug[j, t, lane]
        for lane in range(nl):
            l2[lane] = 0.0
        for i in range(s):
            for j in range(s):
                for lane in range(nl):
                    l2[lane] += aug[i, s + j, lane] * aug[i, s + j, lane]
        for i in range(s):
            for j in range(n_a):
                for lane in range(nl):
                    xs[i, j, lane] = 0.0
                for t in range(s):
                    for lane in range(nl):
                        xs[i, j, lane] -= aug[i, s + t, lane] * rhs[t, j, lane]
        for qq in range(m):                    # J̄ = J_Ta + (J_Ts − Σ V Y_B) x_s − Σ V Y_A
            for j in range(n_a):
                for lane in range(nl):
                    jbl[qq, j, lane] = jtl[qq, actj[j], _u(c0 + lane)] - acc_a[qq, j, lane]
                for t in range(s):
                    col = shj[t]
                    for lane in range(nl):
                        jbl[qq, j, lane] += ((jtl[qq, col, _u(c0 + lane)] - acc_s[qq, t, lane])
                                             * xs[t, j, lane])
        for lane in range(nl):
            c = c0 + lane
            rho_s = np.sqrt(l2[lane])
            bd = linv_max[lane] * (uinv_max[lane] + rho_s
                                   + uinv_max[lane] * np.sqrt(yb2[lane]) * rho_s)
            bound[c] = bd if np.isfinite(bd) else np.inf
            redo[c] = not (lmax[lane] <= tau)
            sq_p[c] = sp[lane]
            sq_a[c] = sa[lane]
        _tail_lanes_c(jbl, jtl, c0, c0, actj, lit, up, weighted_a, weighted_t, n_e, jbar,
                      jt_scale, w_out, v_out)
        for lane in range(nl):                 # J̄_T not finite (overflow): not proved
            c = c0 + lane
            x = 0.0
            for qq in range(m):
                for j in range(n_a):
                    x += jbar[c, qq, j] * 0.0
            if x != 0.0:                       # NaN: some entry was not finite
                bound[c] = np.inf


def _scale_lanes(a: Any, expo: Any) -> None:  # pragma: no cover - compiled
    """Scale each lane of ``a`` (m, m, lanes) by a power of two (exact) so that its
    largest entry lies in [0.5, 1), as :func:`_jacobi_block` needs; ``expo`` gets the
    exponents (``a_original = 2**expo · a``)."""
    m = a.shape[0]
    for lane in range(a.shape[2]):
        big = 0.0
        for i in range(m):
            for j in range(m):
                x = abs(a[i, j, lane])
                big = x if x > big else big
        e = math.frexp(big)[1] if big > 0.0 else 0
        expo[lane] = e
        sc = math.ldexp(1.0, -e)
        for i in range(m):
            for j in range(m):
                a[i, j, lane] *= sc


def _tail_lanes(jbl: Any, jtl: Any, j0: int, c0: int, actj: Any, lit: Any, up: Any,
                weighted_a: bool, weighted_t: bool, n_e: int, jbar: Any, jt_scale: Any,
                w_out: Any, v_out: Any) -> None:  # pragma: no cover - compiled
    """The weights, ``σ_max(J_T)`` and the eigen-decomposition of the regular path for
    the lanes ``c0 … c0 + lanes − 1`` at once: ``jbl`` (m, n_a,
    lanes) is ``J̄_T``, ``jtl`` (m, n, count) ``J_T`` batch last; the eigen-decomposition
    is of the Gram matrix of the weighted ``J̄_T``'s first ``n_e`` columns."""
    m, n_a, nl = jbl.shape
    n = jtl.shape[1]
    tmp = np.empty((m, n_a, nl))
    jbs = np.empty((m, n_a, nl))
    gram = np.zeros((m, m, nl))
    g2 = np.empty((m, m, nl))
    vv = np.empty((m, m, nl))
    for qq in range(m):                     # J̄_s = R J̄ L⁻ᵀ
        for j in range(n_a):
            for lane in range(nl):
                tmp[qq, j, lane] = jbl[qq, j, lane] if not weighted_a else 0.0
            if weighted_a:
                for t in range(n_a):
                    for lane in range(nl):
                        tmp[qq, j, lane] += jbl[qq, t, lane] * lit[t, j]
    for qq in range(m):
        for j in range(n_a):
            for lane in range(nl):
                jbs[qq, j, lane] = tmp[qq, j, lane] if not weighted_t else 0.0
            if weighted_t:
                for t in range(m):
                    for lane in range(nl):
                        jbs[qq, j, lane] += up[qq, t] * tmp[t, j, lane]
    # the Gram matrix of the weighted J_T
    for col in range(n):
        skip = False
        if weighted_a:
            for t in range(n_a):
                if actj[t] == col:
                    skip = True
        if skip:
            continue
        for i in range(m):
            for j in range(i, m):
                for lane in range(nl):
                    gram[i, j, lane] += jtl[i, col, _u(j0 + lane)] * jtl[j, col, _u(j0 + lane)]
    if weighted_a:
        for j in range(n_a):
            for i in range(m):
                for lane in range(nl):
                    tmp[i, 0, lane] = 0.0
                for t in range(n_a):
                    for lane in range(nl):
                        tmp[i, 0, lane] += jtl[i, actj[t], _u(j0 + lane)] * lit[t, j]
            for i in range(m):
                for t in range(i, m):
                    for lane in range(nl):
                        gram[i, t, lane] += tmp[i, 0, lane] * tmp[t, 0, lane]
    for i in range(m):
        for j in range(i):
            for lane in range(nl):
                gram[i, j, lane] = gram[j, i, lane]
    if weighted_t:
        for i in range(m):                  # R G Rᵀ
            for j in range(m):
                for lane in range(nl):
                    g2[i, j, lane] = 0.0
                for t in range(m):
                    for lane in range(nl):
                        g2[i, j, lane] += up[i, t] * gram[t, j, lane]
        for i in range(m):
            for j in range(m):
                for lane in range(nl):
                    gram[i, j, lane] = 0.0
                for t in range(m):
                    for lane in range(nl):
                        gram[i, j, lane] += g2[i, t, lane] * up[j, t]
    cs = np.empty(nl)
    sn = np.empty(nl)
    expo = np.empty(nl, dtype=np.int64)
    _scale_lanes_c(gram, expo)
    ok = _jacobi_block_c(gram, vv, cs, sn)
    for lane in range(nl):
        big = gram[0, 0, lane]
        for i in range(m):
            big = max(big, gram[i, i, lane])
        # not converged (never seen): NaN, and the caller leaves the configuration to
        # the dense engine (an estimate would move the decisions' thresholds)
        jt_scale[c0 + lane] = (np.sqrt(math.ldexp(max(big, 0.0), expo[lane])) if ok
                               else np.nan)
    for i in range(m):                      # the Gram matrix of J̄_s, eigen-decomposed
        for j in range(i, m):
            for lane in range(nl):
                g2[i, j, lane] = 0.0
            for t in range(n_e):
                for lane in range(nl):
                    g2[i, j, lane] += jbs[i, t, lane] * jbs[j, t, lane]
            for lane in range(nl):
                g2[j, i, lane] = g2[i, j, lane]
    _scale_lanes_c(g2, expo)
    for i in range(m):
        for j in range(m):
            for lane in range(nl):
                vv[i, j, lane] = 1.0 if i == j else 0.0
    ok = _jacobi_block_c(g2, vv, cs, sn)
    for lane in range(nl):
        for i in range(m):
            g2[i, i, lane] = math.ldexp(g2[i, i, lane], expo[lane])
    order = np.empty(m, dtype=np.int64)
    for lane in range(nl):
        c = c0 + lane
        for i in range(m):
            order[i] = i
            for j in range(n_a):
                jbar[c, i, j] = jbs[i, j, lane]
        for i in range(m):                  # descending (selection sort; m ≤ 6)
            best = i
            for j in range(i + 1, m):
                if g2[order[j], order[j], lane] > g2[order[best], order[best], lane]:
                    best = j
            o = order[i]
            order[i] = order[best]
            order[best] = o
        for i in range(m):
            w_out[c, i] = g2[order[i], order[i], lane]
            for r in range(m):
                v_out[c, r, i] = vv[r, order[i], lane]
        if not ok:              # never seen: the SVD fallback decides
            w_out[c, 0] = np.nan


def _pivot_order(work: Any, ncols: int, order: Any) -> None:  # pragma: no cover
    """The row order partial pivoting chooses for the first ``ncols`` columns of the 2-D
    ``work`` (overwritten)."""
    rows, wd = work.shape
    for i in range(rows):
        order[i] = i
    for j in range(ncols):
        best = j
        for i in range(j + 1, rows):
            if abs(work[i, j]) > abs(work[best, j]):
                best = i
        if best != j:
            for t in range(wd):
                x = work[j, t]
                work[j, t] = work[best, t]
                work[best, t] = x
            o = order[j]
            order[j] = order[best]
            order[best] = o
        if work[j, j] != 0.0:
            for i in range(j + 1, rows):
                f = work[i, j] / work[j, j]
                for t in range(j, wd):
                    work[i, t] -= f * work[j, t]


def _permute_rows(aug: Any, rhs: Any, s: int, order: Any) -> None:  # pragma: no cover
    """Rows of ``aug[:, :s]`` and ``rhs`` put in ``order`` (all lanes)."""
    nl = aug.shape[2]
    a2 = np.empty((s, s, nl))
    r2 = np.empty((s, rhs.shape[1], nl))
    for i in range(s):
        for j in range(s):
            for lane in range(nl):
                a2[i, j, lane] = aug[order[i], j, lane]
        for j in range(rhs.shape[1]):
            for lane in range(nl):
                r2[i, j, lane] = rhs[order[i], j, lane]
    for i in range(s):
        for j in range(s):
            for lane in range(nl):
                aug[i, j, lane] = a2[i, j, lane]
        for j in range(rhs.shape[1]):
            for lane in range(nl):
                rhs[i, j, lane] = r2[i, j, lane]


#: configurations per SIMD block of :func:`_lanes_kernel` (128: about 10 % faster than
#: 64 at N = 10⁵ on a 2-core Sapphire Rapids, 32 and 256 slower)
LANES = 128
#: the threshold of the static pivoting order (as :data:`manipulability._blockelim.MAX_MULTIPLIER`)
MAX_MULTIPLIER = 8.0
_pivot_order_c: Any = _pivot_order
_prefetch_c: Any = _prefetch
_permute_rows_c: Any = _permute_rows
_jacobi_block_c: Any = None
_rotate6_c: Any = None
_rotation_c: Any = None
_sweep6_c: Any = None
_scale_lanes_c: Any = None
_tail_lanes_c: Any = None
_jitted_lanes: Any = None


def block_regular(blocks: Any, jt: FloatArray, lower_inv_t: FloatArray, upper: FloatArray,
                  *, weighted_a: bool, weighted_t: bool,
                  eig_cols: int | None = None) -> tuple[FloatArray, ...]:
    """The regular path on the block form (one class of chains), compiled.

    Returns ``(jbar, inv_bound, sq_p, sq_a, jt_scale, w, v)``: ``J̄_T`` (count, m, n_a)
    weighted, the bound of ``‖J̃_Cp⁻¹‖₂`` and the squared norms of
    :func:`manipulability._blockelim.regular_solve`, ``σ_max`` of the weighted ``J_T``
    and the eigenvalues (descending) and eigenvectors of ``J̄_T J̄_Tᵀ`` — of its first
    ``eig_cols`` columns where given (the passive-internal-motion path's ``J̄_X``)."""
    global _jitted_lanes
    _load()
    if _jitted_lanes is None:
        # "contract": multiply-adds may be fused (FMA), the one liberty taken; it lets
        # the lane loops compile to vector FMA instructions
        _jitted_lanes = numba.njit(parallel=True, cache=True, error_model="numpy",
                                   fastmath={"contract"})(_lanes_kernel)
    (cls,) = blocks.classes
    count, m, _ = jt.shape
    n_a = len(blocks.active)
    n_e = n_a if eig_cols is None else int(eig_cols)
    out = (np.empty((count, m, n_a)), np.empty(count), np.empty(count), np.empty(count),
           np.empty(count), np.empty((count, m)), np.empty((count, m, m)))
    # J_T batch last: a view where the builder wrote it so (the Gough–Stewart one does)
    jtl = np.ascontiguousarray(jt.transpose(1, 2, 0))
    args = (np.ascontiguousarray(cls.values), np.ascontiguousarray(blocks.free),
            cls.act.astype(np.int64),
            blocks.passive[cls.cols].astype(np.int64), blocks.shared.astype(np.int64),
            blocks.active.astype(np.int64), np.ascontiguousarray(lower_inv_t),
            np.ascontiguousarray(upper), weighted_a, weighted_t, _blockelim._pattern(cls))
    redo = np.zeros(count, dtype=np.bool_)
    full = count // LANES * LANES
    if full:
        _jitted_lanes(*args, jtl, MAX_MULTIPLIER, LANES, n_e, *out, redo)
    redo[full:] = True                  # the last, partial block
    idx = np.flatnonzero(redo)
    if idx.size:                        # one lane each: partial pivoting of their own
        sub = blocks.take(idx)
        (scls,) = sub.classes
        again = tuple(np.empty((idx.size, *o.shape[1:])) for o in out)
        still = np.zeros(idx.size, dtype=np.bool_)
        _jitted_lanes(np.ascontiguousarray(scls.values), np.ascontiguousarray(sub.free),
                      *args[2:], np.ascontiguousarray(jtl[..., idx]), MAX_MULTIPLIER,
                      1, n_e, *again, still)
        for o, a in zip(out, again, strict=True):
            o[idx] = a
        # a multiplier of partial pivoting above the threshold cannot occur (|l| ≤ 1 but
        # for rounding); should it, the dense engine decides that configuration
        out[1][idx[still]] = np.inf
    # σ_max(J_T) not found (its Jacobi sweeps did not converge), or its Gram matrix
    # beyond its range (a task in extreme units): not proved here
    out[1][~sigma_usable(out[4])] = np.inf
    return out


# ------------------------------------------------------------------- serial chains
#: Jacobi sweeps of :func:`gram_eigh` before it gives up on a block (NaN eigenvalues:
#: the caller's SVD fallback takes those configurations); cyclic Jacobi converges
#: quadratically, six sweeps for a 6×6 Gram matrix
_MAX_SWEEPS = 30
#: a block has converged when no off-diagonal entry of its (power-of-two scaled,
#: largest entry in [0.5, 1)) matrices exceeds this: the eigenvalues are then exact
#: to well below one unit in the last place of the largest
_OFF_TOL = 1e-18


def _rotation(app: float, aqq: float, apq: float) -> tuple[float, float]:  # pragma: no cover
    """The Jacobi rotation zeroing ``apq`` of the symmetric 2 × 2 block
    ``[[app, apq], [apq, aqq]]``: its tangent ``t`` (the smaller root, so that
    ``|t| ≤ 1``) and cosine ``c`` (entries of order one: ``h² + (2 apq)²`` neither
    overflows nor, where it matters, underflows). One formula for every Jacobi solver
    here (:func:`_jacobi_block`, :func:`_rotate6`)."""
    h = aqq - app
    two = 2.0 * apq
    den = abs(h) + np.sqrt(h * h + two * two)
    den = den if den > 1e-300 else 1e-300
    t = two / den if h >= 0.0 else -two / den
    return t, 1.0 / np.sqrt(1.0 + t * t)


def _jacobi_block(a: Any, v: Any, c: Any, s: Any) -> bool:  # pragma: no cover - compiled
    """Cyclic Jacobi sweeps on a stack of symmetric matrices ``a`` (m, m, lanes), their
    upper triangles stored (overwritten: the eigenvalues end on the diagonal), every
    rotation one vector operation over the lanes; the rotations accumulate into ``v``
    (the caller sets it, the identity for the eigenvectors). The matrices must be
    scaled so that their largest entries are of order one: the sweeps stop when no
    off-diagonal entry exceeds :data:`_OFF_TOL`. ``c``, ``s`` (lanes,): scratch.
    Returns whether every lane converged within :data:`_MAX_SWEEPS` sweeps."""
    m = a.shape[0]
    lanes = a.shape[2]
    for _sweep in range(_MAX_SWEEPS):
        off = 0.0
        for p in range(m - 1):
            for q in range(p + 1, m):
                for lane in range(lanes):
                    x = abs(a[p, q, lane])
                    off = x if x > off else off
        if off <= _OFF_TOL:
            return True
        for p in range(m - 1):
            for q in range(p + 1, m):
                for lane in range(lanes):       # the rotation zeroing (p, q)
                    app = a[p, p, lane]
                    aqq = a[q, q, lane]
                    apq = a[p, q, lane]
                    t, cc = _rotation_c(app, aqq, apq)
                    c[lane] = cc
                    s[lane] = t * cc
                    a[p, p, lane] = app - t * apq
                    a[q, q, lane] = aqq + t * apq
                    a[p, q, lane] = 0.0
                # the upper triangle only, each entry (r, p), (r, q) where it is stored
                for r in range(p):
                    for lane in range(lanes):
                        x = a[r, p, lane]
                        y = a[r, q, lane]
                        a[r, p, lane] = c[lane] * x - s[lane] * y
                        a[r, q, lane] = s[lane] * x + c[lane] * y
                for r in range(p + 1, q):
                    for lane in range(lanes):
                        x = a[p, r, lane]
                        y = a[r, q, lane]
                        a[p, r, lane] = c[lane] * x - s[lane] * y
                        a[r, q, lane] = s[lane] * x + c[lane] * y
                for r in range(q + 1, m):
                    for lane in range(lanes):
                        x = a[p, r, lane]
                        y = a[q, r, lane]
                        a[p, r, lane] = c[lane] * x - s[lane] * y
                        a[q, r, lane] = s[lane] * x + c[lane] * y
                for r in range(m):
                    for lane in range(lanes):
                        x = v[r, p, lane]
                        y = v[r, q, lane]
                        v[r, p, lane] = c[lane] * x - s[lane] * y
                        v[r, q, lane] = s[lane] * x + c[lane] * y
    return False


#: configurations per block of :func:`gram_eigh` for Gram matrices of size ≤ 6 (padded
#: to :data:`_M6`): one sweep of Jacobi rotations is one loop over them
_L6 = 8
#: the size those Gram matrices are padded to (zero rows: exact zero eigenvalues that
#: no rotation touches, dropped afterwards)
_M6 = 6
#: offset of the eigenvectors in the flat work buffer of :func:`_sweep6`
_V6 = _M6 * _M6 * _L6


def _rotate6(w: Any, lane: int, p: int, q: int) -> None:  # pragma: no cover - compiled
    """The Jacobi rotation zeroing entry ``(p, q)`` of matrix ``lane`` of the flat work
    buffer ``w`` of :func:`_sweep6` — the rotation of :func:`_jacobi_block`, the same
    arithmetic, on the upper triangle; inlined with constant ``p < q``, every index is a
    constant offset (unsigned: no negative-index wraparound to hide it) and the loop
    over the lanes compiles to vector instructions."""
    kpp = np.uint64((p * _M6 + p) * _L6 + lane)
    kqq = np.uint64((q * _M6 + q) * _L6 + lane)
    kpq = np.uint64((p * _M6 + q) * _L6 + lane)
    app = w[kpp]
    aqq = w[kqq]
    apq = w[kpq]
    t, c = _rotation_c(app, aqq, apq)
    s = t * c
    w[kpp] = app - t * apq
    w[kqq] = aqq + t * apq
    w[kpq] = 0.0
    for r in range(_M6):          # entries (r, p), (r, q) where they are stored
        if r != p and r != q:
            ip = np.uint64(((r * _M6 + p) if r < p else (p * _M6 + r)) * _L6 + lane)
            iq = np.uint64(((r * _M6 + q) if r < q else (q * _M6 + r)) * _L6 + lane)
            x = w[ip]
            y = w[iq]
            w[ip] = c * x - s * y
            w[iq] = s * x + c * y
    for r in range(_M6):          # the eigenvectors
        ip = np.uint64(_V6 + (r * _M6 + p) * _L6 + lane)
        iq = np.uint64(_V6 + (r * _M6 + q) * _L6 + lane)
        x = w[ip]
        y = w[iq]
        w[ip] = c * x - s * y
        w[iq] = s * x + c * y


def _sweep6(w: Any) -> float:  # pragma: no cover - compiled
    """One cyclic Jacobi sweep (row by row, as :func:`_jacobi_block`) over the
    :data:`_L6` matrices of the flat buffer ``w``: upper triangles of the
    :data:`_M6` × :data:`_M6` matrices, entry ``(i, j)`` of lane ``l`` at
    ``(i·M + j)·L + l``, then their eigenvectors from :data:`_V6` on. One loop over the
    lanes, the fifteen rotations in it with constant indices (in registers, as vector
    instructions), the lanes' largest off-diagonal entries after the sweep stored from
    ``2·``:data:`_V6` on; returns the largest of them."""
    for lane in range(_L6):
        _rotate6_c(w, lane, 0, 1)
        _rotate6_c(w, lane, 2, 5)
        _rotate6_c(w, lane, 3, 4)
        _rotate6_c(w, lane, 0, 2)
        _rotate6_c(w, lane, 1, 3)
        _rotate6_c(w, lane, 4, 5)
        _rotate6_c(w, lane, 0, 3)
        _rotate6_c(w, lane, 2, 4)
        _rotate6_c(w, lane, 1, 5)
        _rotate6_c(w, lane, 0, 4)
        _rotate6_c(w, lane, 3, 5)
        _rotate6_c(w, lane, 1, 2)
        _rotate6_c(w, lane, 0, 5)
        _rotate6_c(w, lane, 1, 4)
        _rotate6_c(w, lane, 2, 3)
        big = 0.0                 # the largest off-diagonal entry of this lane
        for p in range(_M6 - 1):
            for q in range(p + 1, _M6):
                x = abs(w[np.uint64((p * _M6 + q) * _L6 + lane)])
                big = x if x > big else big
        w[np.uint64(2 * _V6 + lane)] = big
    off = 0.0
    for lane in range(_L6):
        x = w[2 * _V6 + lane]
        off = x if x > off else off
    return off


def _gram_eigh6_kernel(g: Any, w_out: Any, v_out: Any) -> None:  # pragma: no cover
    """Eigen-decomposition of ``g gᵀ`` for each matrix of ``g`` (count, m, n), ``m ≤``
    :data:`_M6`, into ``w_out`` (descending) and the columns of ``v_out``: blocks of
    :data:`_L6` configurations, each Gram matrix padded to :data:`_M6` with zero rows,
    swept by
    :func:`_sweep6` until no off-diagonal entry exceeds :data:`_OFF_TOL` (the
    convergence test of :func:`_jacobi_block`)."""
    count, m, n = g.shape
    lanes = _L6
    nb = (count + lanes - 1) // lanes
    per = 16                                         # blocks per task: scratch once
    for task in numba.prange((nb + per - 1) // per):
        w = np.empty(2 * _V6 + _L6)                  # + the lanes' largest entries
        gl = np.empty((_M6, n, lanes))
        for i in range(_M6):                         # the padding rows stay zero
            for k in range(n):
                for lane in range(lanes):
                    gl[i, k, lane] = 0.0
        expo = np.empty(lanes, dtype=np.int64)
        pw = np.empty(lanes)
        order = np.empty(m, dtype=np.int64)
        ws = np.empty(m)
        for b in range(task * per, min((task + 1) * per, nb)):
            lo = b * lanes
            nl = min(lanes, count - lo)
            if nl < lanes:                               # the last block: zero lanes
                for i in range(_M6):
                    for k in range(n):
                        for lane in range(nl, lanes):
                            gl[i, k, lane] = 0.0
            for lane in range(nl):                       # scaled copy, batch last
                big = 0.0
                for i in range(m):
                    for k in range(n):
                        x = abs(g[lo + lane, i, k])
                        big = x if x > big else big
                e = math.frexp(big)[1] if big > 0.0 else 0
                expo[lane] = e
                pw[lane] = math.ldexp(1.0, e)
                sc = math.ldexp(1.0, -e)                 # exact: a power of two
                for i in range(m):
                    for k in range(n):
                        gl[i, k, lane] = sc * g[lo + lane, i, k]
            off = 0.0
            for i in range(_M6):                         # the Gram matrix, upper triangle
                for j in range(i, _M6):
                    base = (i * _M6 + j) * lanes
                    for lane in range(lanes):
                        w[base + lane] = 0.0
                    for k in range(n):
                        for lane in range(lanes):
                            w[base + lane] += gl[i, k, lane] * gl[j, k, lane]
                    if j > i:
                        for lane in range(lanes):
                            x = abs(w[base + lane])
                            off = x if x > off else off
                for j in range(_M6):
                    base = _V6 + (i * _M6 + j) * lanes
                    for lane in range(lanes):
                        w[base + lane] = 1.0 if i == j else 0.0
            converged = off <= _OFF_TOL
            for _sweep in range(_MAX_SWEEPS):
                if converged:
                    break
                converged = _sweep6_c(w) <= _OFF_TOL
            for lane in range(nl):
                row = lo + lane
                e = expo[lane]
                f = pw[lane]
                tame = abs(e) < 1000
                for i in range(m):
                    x = w[(i * _M6 + i) * lanes + lane]
                    # × 2^(2e): twice 2^e, exact but for over/underflow, as one ldexp
                    ws[i] = x * f * f if tame else math.ldexp(x, 2 * e)
                    order[i] = i
                for i in range(m):                       # descending (m ≤ 6: selection)
                    best = i
                    for j in range(i + 1, m):
                        if ws[order[j]] > ws[order[best]]:
                            best = j
                    tmp = order[i]
                    order[i] = order[best]
                    order[best] = tmp
                for i in range(m):
                    w_out[row, i] = ws[order[i]]
                    for r in range(m):
                        v_out[row, r, i] = w[_V6 + (r * _M6 + order[i]) * lanes + lane]
                if not converged:
                    w_out[row, 0] = np.nan


_jitted_gram_eigh6: Any = None


def gram_eigh(g: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Eigenvalues (descending, (count, m)) and eigenvectors (columns, (count, m, m)) of
    the Gram matrices ``g gᵀ`` of a stack ``g`` (count, m, n): the compiled twin of the
    batched LAPACK call of :func:`manipulability.analysis._gram_eigh`, backward stable
    like it (eigenvalue errors of order ``ε ‖g‖²``, eigenvectors orthonormal to a few
    ``ε``). A block that does not converge (never seen) gets NaN eigenvalues, which
    send its configurations to the SVD fallback."""
    global _jitted_gram_eigh6
    _load()
    count, m = g.shape[0], g.shape[1]
    if m > _M6:
        raise ValueError(f"gram_eigh takes m ≤ {_M6} rows (GRAM_MAX_M); got {m}")
    w = np.empty((count, m))
    v = np.empty((count, m, m))
    if not count:
        return w, v
    if _jitted_gram_eigh6 is None:
        _jitted_gram_eigh6 = numba.njit(parallel=True, cache=True, error_model="numpy")(
            _gram_eigh6_kernel)
    _jitted_gram_eigh6(np.ascontiguousarray(g, dtype=float), w, v)
    return w, v


def _chain_jacobian_kernel(q: Any, rows: Any, scale: Any, pitch: Any, prismatic: Any, idx: int,
                           end: Any, point: Any, has_point: bool, link_axes: bool,
                           out: Any) -> None:  # pragma: no cover - compiled
    """The geometric Jacobian of body ``idx`` of a serial chain for each configuration
    of ``q`` (count, n): the walk of :meth:`manipulability.chains.SerialChain._blocks`
    (the same constants, :attr:`~manipulability.chains.SerialChain._walk`) and the
    columns of :meth:`~manipulability.chains.SerialChain._jacobian`, one configuration
    at a time, ``prange`` over blocks of them."""
    count, n = q.shape
    block = 64
    for b in numba.prange((count + block - 1) // block):
        rot = np.empty((3, 3))                     # scratch, once per block
        pos = np.empty(3)
        pr = np.empty((3, 4))
        axis = np.zeros((n, 3))
        ref = np.zeros((n, 3))
        pt = np.empty(3)
        col = np.empty(6)
        for c in range(b * block, min((b + 1) * block, count)):
            for a in range(3):
                pos[a] = 0.0
                for k in range(3):
                    rot[a, k] = 1.0 if a == k else 0.0
            for i in range(idx):
                for a in range(3):                 # Q_{i-1} X_i
                    for k in range(4):
                        pr[a, k] = (rot[a, 0] * rows[i, k, 0] + rot[a, 1] * rows[i, k, 1]
                                    + rot[a, 2] * rows[i, k, 2])
                    pr[a, 3] += pos[a]
                    axis[i, a] = pr[a, 2]
                    ref[i, a] = pr[a, 3]
                th = scale[i] * q[c, i]
                if prismatic[i]:
                    for a in range(3):
                        rot[a, 0], rot[a, 1], rot[a, 2] = pr[a, 0], pr[a, 1], pr[a, 2]
                        pos[a] = pr[a, 3] + th * pr[a, 2]
                    continue
                cs = np.cos(th)
                sn = np.sin(th)
                for a in range(3):                 # turn columns x, y by θ
                    rot[a, 0] = cs * pr[a, 0] + sn * pr[a, 1]
                    rot[a, 1] = cs * pr[a, 1] - sn * pr[a, 0]
                    rot[a, 2] = pr[a, 2]
                    pos[a] = pr[a, 3] + pr[a, 2] * (pitch[i] * th)
            for a in range(3):
                if has_point:
                    pt[a] = point[c, a]
                else:
                    pt[a] = (rot[a, 0] * end[0, 3] + rot[a, 1] * end[1, 3]
                             + rot[a, 2] * end[2, 3] + pos[a])
            for i in range(n):
                for a in range(6):
                    col[a] = 0.0
                if i < idx:
                    w0, w1, w2 = axis[i, 0], axis[i, 1], axis[i, 2]
                    if prismatic[i]:
                        col[3], col[4], col[5] = w0, w1, w2
                    else:
                        d0, d1, d2 = pt[0] - ref[i, 0], pt[1] - ref[i, 1], pt[2] - ref[i, 2]
                        col[0], col[1], col[2] = w0, w1, w2
                        col[3] = w1 * d2 - w2 * d1
                        col[4] = w2 * d0 - w0 * d2
                        col[5] = w0 * d1 - w1 * d0
                        if pitch[i] != 0.0:
                            for a in range(3):
                                col[3 + a] += pitch[i] * col[a]
                    if scale[i] != 1.0:
                        for a in range(6):
                            col[a] *= scale[i]
                if link_axes:                      # components in the link's axes
                    for k in range(3):
                        acc_w = 0.0
                        acc_v = 0.0
                        for a in range(3):
                            r_ak = (rot[a, 0] * end[0, k] + rot[a, 1] * end[1, k]
                                    + rot[a, 2] * end[2, k])
                            acc_w += r_ak * col[a]
                            acc_v += r_ak * col[3 + a]
                        out[c, k, i] = acc_w
                        out[c, 3 + k, i] = acc_v
                else:
                    for a in range(6):
                        out[c, a, i] = col[a]


_jitted_chain: Any = None


def chain_jacobian(q: FloatArray, rows: FloatArray, scale: FloatArray, pitch: FloatArray,
                   prismatic: NDArray[np.bool_], idx: int, end: FloatArray,
                   point: FloatArray | None, link_axes: bool) -> FloatArray:
    """The compiled twin of :meth:`manipulability.chains.SerialChain._jacobian`:
    ``q`` (count, n), ``point`` (count, 3) or ``None``; returns (count, 6, n)."""
    global _jitted_chain
    _load()
    if _jitted_chain is None:
        _jitted_chain = numba.njit(parallel=True, cache=True, error_model="numpy")(
            _chain_jacobian_kernel)
    count, n = q.shape
    out = np.empty((count, 6, n))
    if count:
        pts = np.zeros((1, 3)) if point is None else np.ascontiguousarray(point, dtype=float)
        _jitted_chain(np.ascontiguousarray(q, dtype=float), rows, scale, pitch,
                      np.ascontiguousarray(prismatic, dtype=np.bool_), int(idx),
                      np.ascontiguousarray(end, dtype=float), pts, point is not None,
                      bool(link_axes), out)
    return out


def _left_svd_kernel(g: Any, s_out: Any, u_out: Any) -> None:  # pragma: no cover - compiled
    """Singular values (descending) and left singular vectors of each ``g`` (count, m, n),
    ``m ≤ n``, by one-sided Jacobi (Hestenes) on its rows: plane rotations from the
    left make the rows mutually orthogonal, their norms are the singular values and
    the accumulated rotations the left singular vectors. Never forms ``g gᵀ``: small
    singular values keep a relative accuracy of a few ``ε`` times the condition number
    of ``g`` with its rows scaled to unit norm; rows at the rounding level of the
    matrix (``n ε ‖g‖_F``) are not rotated, so singular values that small are
    accurate to that level only, as LAPACK's. Each matrix is scaled by a power of two
    first. A matrix not converged in :data:`_MAX_SWEEPS` sweeps gets NaN."""
    count, m, n = g.shape
    tol = n * 2.220446049250313e-16
    for c in numba.prange(count):
        r = np.empty((m, n))
        u = np.zeros((m, m))
        nrm = np.empty(m)
        order = np.empty(m, dtype=np.int64)
        big = 0.0
        for i in range(m):
            for k in range(n):
                x = abs(g[c, i, k])
                big = x if x > big else big
        e = math.frexp(big)[1] if big > 0.0 else 0
        sc = math.ldexp(1.0, -e)
        fro2 = 0.0
        for i in range(m):
            u[i, i] = 1.0
            for k in range(n):
                r[i, k] = sc * g[c, i, k]
                fro2 += r[i, k] * r[i, k]
        floor = tol * tol * fro2
        converged = False
        for _sweep in range(_MAX_SWEEPS):
            rotated = False
            for p in range(m - 1):
                for q in range(p + 1, m):
                    alpha = 0.0
                    beta = 0.0
                    gamma = 0.0
                    for k in range(n):
                        alpha += r[p, k] * r[p, k]
                        beta += r[q, k] * r[q, k]
                        gamma += r[p, k] * r[q, k]
                    # rows orthogonal to the rounding of their inner product (n ε),
                    # or one of them at the rounding level of the matrix (its direction
                    # is noise: no rotation would converge on it)
                    if (abs(gamma) <= tol * np.sqrt(alpha * beta) or gamma == 0.0
                            or min(alpha, beta) <= floor):
                        continue
                    rotated = True
                    zeta = (beta - alpha) / (2.0 * gamma)
                    t = 1.0 / (abs(zeta) + np.sqrt(1.0 + zeta * zeta))
                    t = t if zeta >= 0.0 else -t
                    cs = 1.0 / np.sqrt(1.0 + t * t)
                    sn = cs * t
                    for k in range(n):
                        x = r[p, k]
                        y = r[q, k]
                        r[p, k] = cs * x - sn * y
                        r[q, k] = sn * x + cs * y
                    for k in range(m):
                        x = u[k, p]
                        y = u[k, q]
                        u[k, p] = cs * x - sn * y
                        u[k, q] = sn * x + cs * y
            if not rotated:
                converged = True
                break
        for i in range(m):
            acc = 0.0
            for k in range(n):
                acc += r[i, k] * r[i, k]
            nrm[i] = math.ldexp(np.sqrt(acc), e)
            order[i] = i
        for i in range(m):                           # descending (m ≤ 6: selection)
            best = i
            for j in range(i + 1, m):
                if nrm[order[j]] > nrm[order[best]]:
                    best = j
            tmp = order[i]
            order[i] = order[best]
            order[best] = tmp
        for i in range(m):
            s_out[c, i] = nrm[order[i]] if converged else np.nan
            for k in range(m):
                u_out[c, k, i] = u[k, order[i]]


_jitted_left_svd: Any = None


def left_svd(g: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Singular values (descending, (count, m)) and left singular vectors (columns,
    (count, m, m)) of a stack ``g`` (count, m, n) with ``m ≤ n``: the compiled twin of
    ``np.linalg.svd(g, full_matrices=False)[:2]`` for the SVD fallback of the regular
    path (:func:`manipulability.analysis._regular_motion`), by one-sided Jacobi."""
    global _jitted_left_svd
    _load()
    if _jitted_left_svd is None:
        _jitted_left_svd = numba.njit(parallel=True, cache=True, error_model="numpy")(
            _left_svd_kernel)
    count, m = g.shape[0], g.shape[1]
    s = np.empty((count, m))
    u = np.empty((count, m, m))
    if count:
        _jitted_left_svd(np.ascontiguousarray(g, dtype=float), s, u)
    return s, u


# --------------------------------------------------- the motion side of regular records
def _nan_max(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.maximum(a, b)`` of two floats, numpy's own test (NaN if either is NaN)."""
    return a if (a >= b or a != a) else b


def _motion_start_kernel(w: Any, jt_scale: Any, rtol: float, floor: float, cond: float,
                         margin: float, s: Any, ok: Any) -> None:  # pragma: no cover
    """From the Gram eigenvalues ``w`` (descending): the singular values
    ``s = √max(w, 0)`` and where the Gram matrix's are accurate and clear of the
    threshold, the test of :func:`manipulability.analysis._regular_motion`, one pass."""
    count, m = w.shape
    for c in range(count):
        for i in range(m):
            x = w[c, i]
            s[c, i] = np.sqrt(_nan_max_c(x, 0.0))
        scale = _nan_max_c(jt_scale[c], s[c, 0] * floor / rtol) if rtol > 0 else jt_scale[c]
        lo = s[c, m - 1]
        ok[c] = (lo * cond > s[c, 0]) and (lo > margin * rtol * scale) and np.isfinite(s[c, 0])


def _motion_finish_kernel(s: Any, jt_scale: Any, rtol: float, floor: float, scale: Any,
                          tol: Any, rank: Any, lengths: Any) -> None:  # pragma: no cover
    """The decision on the singular values ``s`` of ``J̄`` and the ellipsoid's lengths
    (the rank's trailing ones zero), as :func:`manipulability.analysis._regular_motion`
    computes them with numpy, one pass."""
    count, m = s.shape
    for c in range(count):
        sc = _nan_max_c(jt_scale[c], s[c, 0] * floor / rtol) if rtol > 0 else jt_scale[c]
        scale[c] = sc
        t = rtol * sc
        tol[c] = t
        r = 0
        for i in range(m):
            if s[c, i] > t:
                r += 1
        rank[c] = r
        for i in range(m):
            lengths[c, i] = 0.0 if i >= r else s[c, i]


_nan_max_c: Any = None
_jitted_motion: Any = None


def _motion_kernels() -> tuple[Any, Any]:
    global _nan_max_c, _jitted_motion
    _load()
    if _jitted_motion is None:
        _nan_max_c = numba.njit(inline="always")(_nan_max)
        _jitted_motion = (numba.njit(cache=True, error_model="numpy")(_motion_start_kernel),
                          numba.njit(cache=True, error_model="numpy")(_motion_finish_kernel))
    return _jitted_motion


def motion_start(w: FloatArray, jt_scale: FloatArray, rtol: float, floor: float, cond: float,
                 margin: float) -> tuple[FloatArray, NDArray[np.bool_]]:
    """The compiled twin of the first steps of
    :func:`manipulability.analysis._regular_motion` (the same operations, the same
    results): singular values from the Gram eigenvalues ``w`` (count, m) and where the
    Gram matrix's are used."""
    start, _ = _motion_kernels()
    count, m = w.shape
    s = np.empty((count, m))
    ok = np.empty(count, dtype=np.bool_)
    if count:
        start(np.ascontiguousarray(w, dtype=float), np.ascontiguousarray(jt_scale, dtype=float),
              float(rtol), float(floor), float(cond), float(margin), s, ok)
    return s, ok


def motion_finish(s: FloatArray, jt_scale: FloatArray, rtol: float, floor: float
                  ) -> tuple[FloatArray, FloatArray, NDArray[np.intp], FloatArray]:
    """The compiled twin of the last steps of
    :func:`manipulability.analysis._regular_motion`: ``scale``, ``tol``, ``rank`` and the
    lengths from the singular values ``s`` (count, m)."""
    _, finish = _motion_kernels()
    count, m = s.shape
    scale = np.empty(count)
    tol = np.empty(count)
    rank = np.empty(count, dtype=np.intp)
    lengths = np.empty((count, m))
    if count:
        finish(np.ascontiguousarray(s, dtype=float), np.ascontiguousarray(jt_scale, dtype=float),
               float(rtol), float(floor), scale, tol, rank, lengths)
    return scale, tol, rank, lengths
