"""Compiled kernels (numba, the optional extra ``fast``), each checked against the
pure numpy path it replaces (``tests/test_fast_paths.py``).

:func:`structured_solve` is :func:`manipulability.analysis._structured_solve` fused
into one loop over the configurations: per chain a Householder QR of its rows, the
Schur complement on the shared columns by LU with partial pivoting, back
substitution — the same mathematics, without the temporaries of the batched numpy
version. Opt-in: used only when numba is importable and the environment variable
``MANIPULABILITY_NUMBA`` is ``1`` (the first call compiles for a few seconds; the
compiled code is cached).
"""

from __future__ import annotations

import importlib.util
import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: numba, imported on first use of a kernel (importing it costs about 0.3 s, which
#: every ``import manipulability`` would otherwise pay)
numba: Any = None

FloatArray = NDArray[np.float64]


def available() -> bool:
    """Whether numba is installed (found without importing it)."""
    return numba is not None or importlib.util.find_spec("numba") is not None


def enabled() -> bool:
    """Whether the compiled kernels are used (numba installed, ``MANIPULABILITY_NUMBA=1``)."""
    return os.environ.get("MANIPULABILITY_NUMBA", "0") == "1" and available()


def _load() -> None:
    """Import numba and compile the helpers the kernels call (once)."""
    global numba, _hh, _inverse, _lu, _eigh
    if numba is not None:
        return
    import numba as nb

    _hh = nb.njit(cache=True)(_householder)
    _inverse = nb.njit(cache=True)(_lu_inverse)
    _lu = nb.njit(cache=True)(_lu_factor)
    _eigh = nb.njit(cache=True)(_jacobi_eigh)
    numba = nb


def _kernel(jc: Any, inv_d: Any, jca: Any, rows: Any, cols: Any, chain_p: Any, shared: Any, free: Any,
            x_rows: Any, x: Any, inv_fro: Any, jc_fro: Any) -> None:  # pragma: no cover
    count = jc.shape[0]
    n_a = jca.shape[2]
    n_chains, r_max = rows.shape
    n_s = shared.shape[0]
    w = n_s + n_a
    for c in numba.prange(count):
        red = np.zeros((n_s, w))
        tops = np.zeros((n_chains, r_max, r_max + w))
        fro2 = 0.0
        for i in range(jca.shape[1]):
            for j in range(n_a):
                fro2 += jca[c, i, j] ** 2
        nred = 0
        for g in range(n_chains):
            p = chain_p[g]
            r = 0
            while r < r_max and rows[g, r] >= 0:
                r += 1
            a = np.empty((r, p + w))
            for i in range(r):
                ri = rows[g, i]
                for j in range(p):
                    a[i, j] = jc[c, ri, cols[g, j]] * inv_d[c, ri]
                for j in range(n_s):
                    a[i, p + j] = jc[c, ri, shared[j]] * inv_d[c, ri]
                for j in range(n_a):
                    a[i, p + n_s + j] = jca[c, ri, j]
                for j in range(p + n_s):
                    fro2 += a[i, j] ** 2
            # Householder QR of the first p columns, applied to all
            _hh(a, r, p, p + w)
            for i in range(r):
                for j in range(p + w):
                    tops[g, i, j] = a[i, j]
            for i in range(p, r):
                for j in range(w):
                    red[nred, j] = a[i, p + j]
                nred += 1
        for fi in range(free.shape[0]):
            ri = free[fi]
            for j in range(n_s):
                red[nred, j] = jc[c, ri, shared[j]] * inv_d[c, ri]
                fro2 += red[nred, j] ** 2
            for j in range(n_a):
                red[nred, n_s + j] = jca[c, ri, j]
            nred += 1
        # S⁻¹ by LU with partial pivoting (S: the first n_s columns of red)
        lu = red[:, :n_s].copy()
        piv = np.arange(n_s)
        ok = _lu(lu, piv, n_s)
        if not ok:
            inv_fro[c] = np.inf
            jc_fro[c] = np.sqrt(fro2)
            continue
        s_inv = np.zeros((n_s, n_s))
        _inverse(lu, piv, n_s, s_inv, np.zeros(n_s))
        inv2 = 0.0
        for i in range(n_s):
            for j in range(n_s):
                inv2 += s_inv[i, j] ** 2
        xs = np.zeros((n_s, n_a))
        for i in range(n_s):
            for j in range(n_a):
                acc = 0.0
                for t in range(n_s):
                    acc -= s_inv[i, t] * red[t, n_s + j]
                xs[i, j] = acc
                x[c, x_rows[n_chains, i], j] = acc
        for g in range(n_chains):
            p = chain_p[g]
            # rhs = [-(Y xs + Ya) | Y S⁻¹ | I]
            wid = n_a + n_s + p
            rhs = np.zeros((p, wid))
            for i in range(p):
                for j in range(n_a):
                    acc = tops[g, i, p + n_s + j]
                    for t in range(n_s):
                        acc += tops[g, i, p + t] * xs[t, j]
                    rhs[i, j] = -acc
                for j in range(n_s):
                    acc = 0.0
                    for t in range(n_s):
                        acc += tops[g, i, p + t] * s_inv[t, j]
                    rhs[i, n_a + j] = acc
                rhs[i, n_a + n_s + i] = 1.0
            for i in range(p - 1, -1, -1):
                d = tops[g, i, i]
                for j in range(wid):
                    acc = rhs[i, j]
                    for t in range(i + 1, p):
                        acc -= tops[g, i, t] * rhs[t, j]
                    rhs[i, j] = acc / d
            for i in range(p):
                for j in range(n_a):
                    x[c, x_rows[g, i], j] = rhs[i, j]
                for j in range(n_a, wid):
                    inv2 += rhs[i, j] ** 2
        inv_fro[c] = np.sqrt(inv2)
        jc_fro[c] = np.sqrt(fro2)


_jitted: Any = None


def structured_solve(jc: FloatArray, inv_d: FloatArray, jca: FloatArray, passive: NDArray[np.intp],
                     chains: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The compiled twin of :func:`manipulability.analysis._structured_solve`."""
    global _jitted
    _load()
    if _jitted is None:
        _jitted = numba.njit(parallel=True, cache=True, error_model="numpy")(_kernel)
    count, n_a = jc.shape[0], jca.shape[-1]
    n_chains = chains.n_chains
    r_max = max(len(r) for r in chains.rows)
    p_max = max(len(c) for c in chains.columns)
    rows = np.full((n_chains, r_max), -1, dtype=np.int64)
    cols = np.zeros((n_chains, max(p_max, 1)), dtype=np.int64)
    x_rows = np.zeros((n_chains + 1, max(p_max, len(chains.shared), 1)), dtype=np.int64)
    chain_p = np.zeros(n_chains, dtype=np.int64)
    for g, (r, cc) in enumerate(zip(chains.rows, chains.columns, strict=True)):
        rows[g, :len(r)] = r
        cols[g, :len(cc)] = passive[cc]
        x_rows[g, :len(cc)] = cc
        chain_p[g] = len(cc)
    x_rows[n_chains, :len(chains.shared)] = chains.shared
    shared = passive[chains.shared].astype(np.int64)
    x = np.zeros((count, len(passive), n_a))
    inv_fro = np.empty(count)
    jc_fro = np.empty(count)
    _jitted(np.ascontiguousarray(jc), np.ascontiguousarray(inv_d), np.ascontiguousarray(jca),
            rows, cols, chain_p, shared,
            chains.free_rows.astype(np.int64), x_rows, x, inv_fro, jc_fro)
    return x, inv_fro, jc_fro


# ------------------------------------------------------------- the fused regular path
def _jacobi_eigh(a: Any, w: Any, v: Any) -> None:  # pragma: no cover - compiled
    """Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations:
    ``a`` (m, m) is overwritten; eigenvalues into ``w`` (descending) and eigenvectors
    into the columns of ``v``. Backward stable like LAPACK's ``syevd`` (absolute
    eigenvalue errors of order ``ε ‖a‖``)."""
    m = a.shape[0]
    for i in range(m):
        for j in range(m):
            v[i, j] = 1.0 if i == j else 0.0
    for _sweep in range(30):
        off = 0.0
        diag = 0.0
        for i in range(m):
            diag += a[i, i] * a[i, i]
            for j in range(i + 1, m):
                off += a[i, j] * a[i, j]
        if off <= 1e-36 * diag or off == 0.0:
            break
        for p in range(m - 1):
            for q in range(p + 1, m):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + np.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                for r in range(m):
                    arp = a[r, p]
                    arq = a[r, q]
                    a[r, p] = c * arp - s * arq
                    a[r, q] = s * arp + c * arq
                for r in range(m):
                    apr = a[p, r]
                    aqr = a[q, r]
                    a[p, r] = c * apr - s * aqr
                    a[q, r] = s * apr + c * aqr
                for r in range(m):
                    vrp = v[r, p]
                    vrq = v[r, q]
                    v[r, p] = c * vrp - s * vrq
                    v[r, q] = s * vrp + c * vrq
    for i in range(m):
        w[i] = a[i, i]
    # sort descending (selection sort; m ≤ 6)
    for i in range(m):
        best = i
        for j in range(i + 1, m):
            if w[j] > w[best]:
                best = j
        if best != i:
            tmp = w[i]
            w[i] = w[best]
            w[best] = tmp
            for r in range(m):
                tv = v[r, i]
                v[r, i] = v[r, best]
                v[r, best] = tv


def _regular_kernel(jc: Any, jt: Any, act: Any, pas: Any, rows: Any, chain_r: Any, cols: Any,
                    chain_p: Any, shared: Any, free: Any, lit: Any, up: Any, weighted_a: bool,
                    weighted_t: bool, block: int, jbar: Any, inv_fro: Any, jc_fro: Any,
                    jt_scale: Any, w_out: Any, v_out: Any) -> None:  # pragma: no cover
    """One pass per configuration: rows equilibrated, passive joints eliminated chain
    by chain (Householder QR per chain, LU of the Schur complement), the bounds of the
    proof, ``J̄_T``, ``σ_max(J_T)`` and the eigen-decomposition of ``J̄_T J̄_Tᵀ``."""
    count, k, n = jc.shape
    m = jt.shape[1]
    n_a = act.shape[0]
    n_chains = rows.shape[0]
    r_max = rows.shape[1]
    p_max = cols.shape[1]
    n_s = shared.shape[0]
    wdt = n_s + n_a
    n_blocks = (count + block - 1) // block
    for b in numba.prange(n_blocks):
        inv_d = np.empty(k)
        jca = np.empty((k, n_a))
        a = np.empty((r_max, p_max + wdt))
        tops = np.empty((n_chains, r_max, p_max + wdt))
        red = np.empty((max(n_s, 1), wdt))
        lu = np.empty((max(n_s, 1), max(n_s, 1)))
        piv = np.empty(max(n_s, 1), dtype=np.int64)
        s_inv = np.empty((max(n_s, 1), max(n_s, 1)))
        yv = np.empty(max(n_s, 1))
        xs = np.empty((max(n_s, 1), n_a))
        rhs = np.empty((p_max, n_a + n_s + p_max))
        jts = np.empty((m, n))
        g_mat = np.empty((m, m))
        wv = np.empty(m)
        vv = np.empty((m, m))
        jb = np.empty((m, n_a))
        for c in range(b * block, min(count, (b + 1) * block)):
            # rows equilibrated: J̃_C = D⁻¹ J_C
            for i in range(k):
                acc = 0.0
                for j in range(n):
                    acc += jc[c, i, j] * jc[c, i, j]
                inv_d[i] = 1.0 / np.sqrt(acc) if acc > 0.0 else 1.0
            fro2 = 0.0
            for i in range(k):
                for j in range(n_a):
                    if weighted_a:
                        acc = 0.0
                        for t in range(n_a):
                            acc += jc[c, i, act[t]] * lit[t, j]
                        jca[i, j] = acc * inv_d[i]
                    else:
                        jca[i, j] = jc[c, i, act[j]] * inv_d[i]
                    fro2 += jca[i, j] * jca[i, j]
            # task rows, weighted: R J_T, active columns times L⁻ᵀ
            for i in range(m):
                for j in range(n):
                    if weighted_t:
                        acc = 0.0
                        for t in range(m):
                            acc += up[i, t] * jt[c, t, j]
                        jts[i, j] = acc
                    else:
                        jts[i, j] = jt[c, i, j]
            for i in range(m):
                for j in range(n_a):
                    if weighted_a:
                        acc = 0.0
                        for t in range(n_a):
                            acc += jts[i, act[t]] * lit[t, j]
                        jb[i, j] = acc
                    else:
                        jb[i, j] = jts[i, act[j]]
            # σ_max(J_T) of the scaled task rows: [J_Ta L⁻ᵀ | J_Tp] through its Gram matrix
            for i in range(m):
                for j in range(i, m):
                    acc = 0.0
                    for t in range(n_a):
                        acc += jb[i, t] * jb[j, t]
                    for t in range(pas.shape[0]):
                        acc += jts[i, pas[t]] * jts[j, pas[t]]
                    g_mat[i, j] = acc
                    g_mat[j, i] = acc
            _eigh(g_mat, wv, vv)
            jt_scale[c] = np.sqrt(max(wv[0], 0.0))
            nred = 0
            for g in range(n_chains):
                p = chain_p[g]
                r = chain_r[g]
                for i in range(r):
                    ri = rows[g, i]
                    sc = inv_d[ri]
                    for j in range(p):
                        a[i, j] = jc[c, ri, cols[g, j]] * sc
                    for j in range(n_s):
                        a[i, p + j] = jc[c, ri, shared[j]] * sc
                    for j in range(n_a):
                        a[i, p + n_s + j] = jca[ri, j]
                    for j in range(p + n_s):
                        fro2 += a[i, j] * a[i, j]
                _hh(a, r, p, p + wdt)      # Householder QR of the private columns
                for i in range(p):
                    for j in range(p + wdt):
                        tops[g, i, j] = a[i, j]
                for i in range(p, r):
                    for j in range(wdt):
                        red[nred, j] = a[i, p + j]
                    nred += 1
            for fi in range(free.shape[0]):
                ri = free[fi]
                for j in range(n_s):
                    red[nred, j] = jc[c, ri, shared[j]] * inv_d[ri]
                    fro2 += red[nred, j] * red[nred, j]
                for j in range(n_a):
                    red[nred, n_s + j] = jca[ri, j]
                nred += 1
            jc_fro[c] = np.sqrt(fro2)
            # S⁻¹ by LU with partial pivoting
            for i in range(n_s):
                piv[i] = i
                for j in range(n_s):
                    lu[i, j] = red[i, j]
            ok = _lu(lu, piv, n_s)
            if not ok:
                inv_fro[c] = np.inf
                continue
            _inverse(lu, piv, n_s, s_inv, yv)
            inv2 = 0.0
            for i in range(n_s):
                for j in range(n_s):
                    inv2 += s_inv[i, j] * s_inv[i, j]
            for i in range(n_s):
                for j in range(n_a):
                    acc = 0.0
                    for t in range(n_s):
                        acc -= s_inv[i, t] * red[t, n_s + j]
                    xs[i, j] = acc
            for i in range(m):          # J̄ = J_Ta + J_Tp X, shared columns
                for t in range(n_s):
                    jv = jts[i, shared[t]]
                    if jv != 0.0:
                        for j in range(n_a):
                            jb[i, j] += jv * xs[t, j]
            for g in range(n_chains):
                p = chain_p[g]
                wid = n_a + n_s + p
                for i in range(p):      # [-(Y xs + Ya) | Y S⁻¹ | I]
                    for j in range(n_a):
                        acc = tops[g, i, p + n_s + j]
                        for t in range(n_s):
                            acc += tops[g, i, p + t] * xs[t, j]
                        rhs[i, j] = -acc
                    for j in range(n_s):
                        acc = 0.0
                        for t in range(n_s):
                            acc += tops[g, i, p + t] * s_inv[t, j]
                        rhs[i, n_a + j] = acc
                    for j in range(p):
                        rhs[i, n_a + n_s + j] = 1.0 if i == j else 0.0
                for i in range(p - 1, -1, -1):
                    dg = tops[g, i, i]
                    for j in range(wid):
                        acc = rhs[i, j]
                        for t in range(i + 1, p):
                            acc -= tops[g, i, t] * rhs[t, j]
                        rhs[i, j] = acc / dg
                for i in range(p):
                    for j in range(n_a, wid):
                        inv2 += rhs[i, j] * rhs[i, j]
                    col = cols[g, i]
                    for q in range(m):
                        jv = jts[q, col]
                        if jv != 0.0:
                            for j in range(n_a):
                                jb[q, j] += jv * rhs[i, j]
            inv_fro[c] = np.sqrt(inv2)
            for i in range(m):
                for j in range(n_a):
                    jbar[c, i, j] = jb[i, j]
            for i in range(m):          # the Gram matrix of J̄ and its eigenvectors
                for j in range(i, m):
                    acc = 0.0
                    for t in range(n_a):
                        acc += jb[i, t] * jb[j, t]
                    g_mat[i, j] = acc
                    g_mat[j, i] = acc
            _eigh(g_mat, wv, vv)
            for i in range(m):
                w_out[c, i] = wv[i]
                for j in range(m):
                    v_out[c, i, j] = vv[i, j]


def _householder(a: Any, r: int, p: int, ncols: int) -> None:  # pragma: no cover - compiled
    """Householder QR of the first ``p`` columns of ``a[:r]``, applied in place to its
    first ``ncols`` columns (R in the upper triangle; the reflectors are not kept)."""
    for j in range(p):
        nrm = 0.0
        for i in range(j, r):
            nrm += a[i, j] * a[i, j]
        nrm = np.sqrt(nrm)
        if nrm == 0.0:
            continue
        alpha = -nrm if a[j, j] >= 0 else nrm
        v0 = a[j, j] - alpha
        vnorm2 = v0 * v0
        for i in range(j + 1, r):
            vnorm2 += a[i, j] * a[i, j]
        if vnorm2 == 0.0:
            continue
        for col in range(j + 1, ncols):
            dot = v0 * a[j, col]
            for i in range(j + 1, r):
                dot += a[i, j] * a[i, col]
            f = 2.0 * dot / vnorm2
            a[j, col] -= f * v0
            for i in range(j + 1, r):
                a[i, col] -= f * a[i, j]
        a[j, j] = alpha


def _lu_factor(lu: Any, piv: Any, n_s: int) -> bool:  # pragma: no cover - compiled
    """LU with partial pivoting of ``lu[:n_s, :n_s]`` in place (row swaps recorded in
    ``piv``); False when a pivot is exactly zero (the matrix is singular)."""
    for j in range(n_s):
        best = j
        for i in range(j + 1, n_s):
            if abs(lu[i, j]) > abs(lu[best, j]):
                best = i
        if lu[best, j] == 0.0:
            return False
        if best != j:
            for col in range(n_s):
                tmp = lu[j, col]
                lu[j, col] = lu[best, col]
                lu[best, col] = tmp
            tp = piv[j]
            piv[j] = piv[best]
            piv[best] = tp
        for i in range(j + 1, n_s):
            lu[i, j] /= lu[j, j]
            for col in range(j + 1, n_s):
                lu[i, col] -= lu[i, j] * lu[j, col]
    return True


#: the Householder QR both kernels call (compiled by :func:`_load`)
_hh: Any = _householder
def _lu_inverse(lu: Any, piv: Any, n_s: int, out: Any, y: Any) -> None:  # pragma: no cover
    """``out[:n_s, :n_s]`` = the inverse of the matrix whose LU factors and row
    permutation :func:`_lu_factor` left in ``lu`` and ``piv`` (``y``: scratch of length
    ``n_s``)."""
    for e in range(n_s):
        for i in range(n_s):
            acc = 1.0 if piv[i] == e else 0.0
            for j in range(i):
                acc -= lu[i, j] * y[j]
            y[i] = acc
        for i in range(n_s - 1, -1, -1):
            acc = y[i]
            for j in range(i + 1, n_s):
                acc -= lu[i, j] * out[j, e]
            out[i, e] = acc / lu[i, i]


#: the inverse from LU factors both kernels call (compiled by :func:`_load`)
_inverse: Any = _lu_inverse
#: the LU both kernels call (compiled by :func:`_load`)
_lu: Any = _lu_factor
#: the eigen-decomposition the kernel calls (compiled by :func:`_load`)
_eigh: Any = _jacobi_eigh
_jitted_regular: Any = None


def regular_structured(jc: FloatArray, jt: FloatArray, active: NDArray[np.intp],
                       passive: NDArray[np.intp], chains: Any, lower_inv_t: FloatArray,
                       upper: FloatArray, *, weighted_a: bool,
                       weighted_t: bool) -> tuple[FloatArray, ...]:
    """The fused regular path of a chain-structured batch, compiled.

    Returns ``(jbar, inv_fro, jc_fro, jt_scale, w, v)``: ``J̄_T`` (count, m, n_a) of
    the equilibrated, weighted matrices, ``‖J_Cp⁻¹‖_F`` (``inf`` where the Schur
    complement is exactly singular), ``‖J̃_C‖_F``, ``σ_max(J_T)`` and the eigenvalues
    (descending) and eigenvectors of ``J̄_T J̄_Tᵀ``: everything the regular records
    need (:func:`manipulability.analysis._batched_engine`), in one pass over the
    configurations, ``prange`` over blocks of them."""
    global _jitted_regular
    _load()
    if _jitted_regular is None:
        _jitted_regular = numba.njit(parallel=True, cache=True, error_model="numpy")(
            _regular_kernel)
    count = jc.shape[0]
    m = jt.shape[1]
    n_a = len(active)
    n_chains = chains.n_chains
    r_max = max(len(r) for r in chains.rows)
    p_max = max(max(len(c) for c in chains.columns), 1)
    rows = np.zeros((n_chains, r_max), dtype=np.int64)
    cols = np.zeros((n_chains, p_max), dtype=np.int64)
    chain_p = np.zeros(n_chains, dtype=np.int64)
    chain_r = np.zeros(n_chains, dtype=np.int64)
    for g, (r, cc) in enumerate(zip(chains.rows, chains.columns, strict=True)):
        rows[g, :len(r)] = r
        cols[g, :len(cc)] = passive[cc]
        chain_p[g] = len(cc)
        chain_r[g] = len(r)
    shared = passive[chains.shared].astype(np.int64)
    jbar = np.empty((count, m, n_a))
    inv_fro = np.empty(count)
    jc_fro = np.empty(count)
    jt_scale = np.empty(count)
    w = np.empty((count, m))
    v = np.empty((count, m, m))
    block = max(1, min(256, count // (4 * max(numba.get_num_threads(), 1)) or 1))
    _jitted_regular(np.ascontiguousarray(jc), np.ascontiguousarray(jt),
                    np.asarray(active, dtype=np.int64), np.asarray(passive, dtype=np.int64),
                    rows, chain_r, cols, chain_p, shared,
                    chains.free_rows.astype(np.int64), np.ascontiguousarray(lower_inv_t),
                    np.ascontiguousarray(upper), weighted_a, weighted_t, block, jbar, inv_fro,
                    jc_fro, jt_scale, w, v)
    return jbar, inv_fro, jc_fro, jt_scale, w, v

