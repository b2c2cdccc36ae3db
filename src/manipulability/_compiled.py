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

import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

try:  # pragma: no cover - depends on the environment
    import numba

    AVAILABLE = True
except ImportError:  # pragma: no cover
    numba = None  # type: ignore[assignment]
    AVAILABLE = False

FloatArray = NDArray[np.float64]


def enabled() -> bool:
    """Whether the compiled kernels are used (numba importable, ``MANIPULABILITY_NUMBA=1``)."""
    return AVAILABLE and os.environ.get("MANIPULABILITY_NUMBA", "0") == "1"


def _kernel(jc: Any, jca: Any, rows: Any, cols: Any, chain_p: Any, shared: Any, free: Any,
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
                    a[i, j] = jc[c, ri, cols[g, j]]
                for j in range(n_s):
                    a[i, p + j] = jc[c, ri, shared[j]]
                for j in range(n_a):
                    a[i, p + n_s + j] = jca[c, ri, j]
                for j in range(p + n_s):
                    fro2 += a[i, j] ** 2
            # Householder QR of the first p columns, applied to all
            for j in range(p):
                nrm = 0.0
                for i in range(j, r):
                    nrm += a[i, j] ** 2
                nrm = np.sqrt(nrm)
                if nrm == 0.0:
                    continue
                alpha = -nrm if a[j, j] >= 0 else nrm
                v0 = a[j, j] - alpha
                vnorm2 = v0 * v0
                for i in range(j + 1, r):
                    vnorm2 += a[i, j] ** 2
                if vnorm2 == 0.0:
                    continue
                for col in range(j + 1, p + w):
                    dot = v0 * a[j, col]
                    for i in range(j + 1, r):
                        dot += a[i, j] * a[i, col]
                    f = 2.0 * dot / vnorm2
                    a[j, col] -= f * v0
                    for i in range(j + 1, r):
                        a[i, col] -= f * a[i, j]
                a[j, j] = alpha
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
                red[nred, j] = jc[c, ri, shared[j]]
                fro2 += red[nred, j] ** 2
            for j in range(n_a):
                red[nred, n_s + j] = jca[c, ri, j]
            nred += 1
        # S⁻¹ by LU with partial pivoting (S: the first n_s columns of red)
        lu = red[:, :n_s].copy()
        piv = np.arange(n_s)
        ok = True
        for j in range(n_s):
            best = j
            for i in range(j + 1, n_s):
                if abs(lu[i, j]) > abs(lu[best, j]):
                    best = i
            if lu[best, j] == 0.0:
                ok = False
                break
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
        if not ok:
            inv_fro[c] = np.inf
            jc_fro[c] = np.sqrt(fro2)
            continue
        s_inv = np.zeros((n_s, n_s))
        for e in range(n_s):
            y = np.zeros(n_s)
            for i in range(n_s):
                acc = 1.0 if piv[i] == e else 0.0
                for j in range(i):
                    acc -= lu[i, j] * y[j]
                y[i] = acc
            for i in range(n_s - 1, -1, -1):
                acc = y[i]
                for j in range(i + 1, n_s):
                    acc -= lu[i, j] * s_inv[j, e]
                s_inv[i, e] = acc / lu[i, i]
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


def structured_solve(jc: FloatArray, jca: FloatArray, passive: NDArray[np.intp],
                     chains: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The compiled twin of :func:`manipulability.analysis._structured_solve`."""
    global _jitted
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
    _jitted(np.ascontiguousarray(jc), np.ascontiguousarray(jca), rows, cols, chain_p, shared,
            chains.free_rows.astype(np.int64), x_rows, x, inv_fro, jc_fro)
    return x, inv_fro, jc_fro
