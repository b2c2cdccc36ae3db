"""Batched linear algebra with one rank-decision policy.

Every rank decision in the library goes through :func:`decide_rank`:

* the singular values ``σ_1 ≥ σ_2 ≥ …`` of the matrix in question are compared
  with an absolute threshold ``tol = rtol * scale``;
* ``scale`` is the largest singular value of a *reference* matrix named in the
  decision (usually the matrix itself; for "is this product zero?" questions it
  is the matrix the product came from, so that a product that is small compared
  with its factors counts as zero);
* ``σ_i <= tol`` counts as zero, so a zero matrix has rank 0 even when its scale
  is zero;
* the default ``rtol`` is :data:`DEFAULT_RTOL` (``1e-9``): loose enough that a
  singular pose computed from trigonometric functions or a Newton solve
  (relative errors of 1e-12 to 1e-14) is recognised as singular, tight enough
  that a pose 1e-6 away from a singularity is reported as near-singular rather
  than singular.

Each decision is returned as a :class:`RankDecision` that records the threshold
and *how close the call was*: ``margin`` is the factor by which the singular
value nearest the threshold would have to change to flip the decision.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import readonly
from .errors import InputError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Default relative tolerance of every rank decision (see the module docstring).
DEFAULT_RTOL = 1e-9

__all__ = [
    "DEFAULT_RTOL",
    "RankDecision",
    "decide_rank",
    "masked_pinv",
    "null_space",
    "orth",
    "svd",
]


@dataclass(frozen=True, eq=False)
class RankDecision:
    """The outcome of one rank decision, batched over leading dimensions.

    Attributes
    ----------
    name : str
        What was decided, e.g. ``"rank of J_Cp"``.
    singular_values : ndarray, shape (*batch, s)
        All singular values of the matrix, descending. Where a batched fast path
        proved a full rank without an SVD (``docs/theory.md``, "Batched evaluation")
        the values it did not compute are NaN and the last is a proved lower bound
        of the smallest, with ``scale`` an upper bound, so that :attr:`margin` is a
        lower bound of the dense engine's margin.
    scale : ndarray, shape (*batch,)
        Reference magnitude the tolerance is relative to.
    rtol : float
        Relative tolerance.
    tol : ndarray, shape (*batch,)
        Absolute threshold ``rtol * scale``; ``σ <= tol`` counts as zero.
    rank : ndarray of int, shape (*batch,)
        Number of singular values above the threshold.
    """

    name: str
    singular_values: FloatArray
    scale: FloatArray
    rtol: float
    tol: FloatArray
    rank: IntArray

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return tuple(self.rank.shape)

    @property
    def nearest(self) -> FloatArray:
        """The singular value nearest the threshold (in ratio), ``nan`` if there are none."""
        s = self.singular_values
        if s.shape[-1] == 0:
            return np.full(self.batch_shape, np.nan)
        ratio = self._log_ratio()
        idx = np.argmin(ratio, axis=-1)
        return np.take_along_axis(s, idx[..., None], axis=-1)[..., 0]

    def _log_ratio(self) -> FloatArray:
        s = self.singular_values
        tol = self.tol[..., None]
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.abs(np.log(np.where(s > 0, s, 0.0) / tol))
        # exact zeros against a zero threshold are unambiguous; against a positive
        # threshold they are infinitely far
        r = np.where((s == 0) & (tol == 0), np.inf, r)
        return np.where(np.isnan(r), np.inf, r)

    @property
    def margin(self) -> FloatArray:
        """Factor (``>= 1``) by which the singular value nearest the threshold would
        have to change to flip the decision; ``inf`` when no value is near (or none
        exists)."""
        s = self.singular_values
        if s.shape[-1] == 0:
            return np.full(self.batch_shape, np.inf)
        return np.exp(np.min(self._log_ratio(), axis=-1))

    def __getitem__(self, index: object) -> RankDecision:
        if not self.batch_shape:
            raise IndexError("this RankDecision is not batched")
        idx = index if isinstance(index, tuple) else (index,)
        return RankDecision(
            self.name,
            readonly(self.singular_values[idx]),
            readonly(self.scale[idx]),
            self.rtol,
            readonly(self.tol[idx]),
            readonly(self.rank[idx]),
        )

    def describe(self) -> str:
        """One line: the decision, the threshold and how close the call was."""
        if self.batch_shape:
            return f"{self.name}: batched over {self.batch_shape}; index it for details"
        s = self.singular_values
        size = s.shape[-1]
        margin = float(self.margin)
        near = float(self.nearest) if size else float("nan")
        rel = near / float(self.scale) if size and float(self.scale) > 0 else float("nan")
        return (
            f"{self.name} = {int(self.rank)} of {size} "
            f"(tol {float(self.tol):.3g} = {self.rtol:.1e} x scale {float(self.scale):.3g}; "
            f"nearest singular value {near:.3g} (relative {rel:.3g}), margin x{margin:.3g})"
        )

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary (unbatched decisions only)."""
        if self.batch_shape:
            raise ValueError("to_dict needs an unbatched decision; index it first")
        return {
            "name": self.name,
            "rank": int(self.rank),
            "size": int(self.singular_values.shape[-1]),
            "rtol": self.rtol,
            "tol": float(self.tol),
            "scale": float(self.scale),
            "singular_values": [float(x) for x in self.singular_values],
            "margin": float(self.margin),
        }


def svd(a: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Full SVD ``a = U diag(s) Vh`` batched over leading dimensions (empty-safe)."""
    return np.linalg.svd(a, full_matrices=True)


def decide_rank(
    name: str,
    s: ArrayLike,
    rtol: float,
    scale: ArrayLike | None = None,
) -> RankDecision:
    """Decide a rank from singular values — the one rank decision of the library.

    Parameters
    ----------
    name : str
        What is decided, for reports (``"rank of J_Cp"``).
    s : array_like, shape (*batch, p)
        Singular values, descending (``inf`` allowed for directions known to be
        unbounded; they always count).
    rtol : float
        Relative tolerance; callers expose it as a keyword defaulting to
        :data:`DEFAULT_RTOL`.
    scale : array_like, shape (*batch,), optional
        Reference magnitude; defaults to the largest singular value itself.

    Returns
    -------
    RankDecision
        ``σ_i > rtol · scale`` counts; the decision records the threshold and
        its :attr:`~RankDecision.margin`.
    """
    if isinstance(rtol, (bool, np.bool_)) or not isinstance(rtol, (int, float, np.integer,
                                                                   np.floating)):
        raise InputError(f"rtol must be a number; got {type(rtol).__name__}")
    s = np.asarray(s, dtype=float)
    if scale is None:
        scale = s[..., 0] if s.shape[-1] else np.zeros(s.shape[:-1])
    scale = np.asarray(scale, dtype=float)
    tol = rtol * scale
    rank = np.sum(s > tol[..., None], axis=-1).astype(np.intp)
    return RankDecision(name, readonly(s), readonly(scale), float(rtol), readonly(tol),
                        readonly(rank))


def spectral_norm(a: FloatArray) -> FloatArray:
    """Largest singular value of each matrix in a stack (0 for empty matrices)."""
    if a.shape[-1] == 0 or a.shape[-2] == 0:
        return np.zeros(a.shape[:-2])
    return np.linalg.norm(a, ord=2, axis=(-2, -1))


def column_mask(rank: IntArray, size: int, *, null: bool) -> FloatArray:
    """``(*batch, size)`` float mask selecting the first ``rank`` columns (``null=False``)
    or the remaining ones (``null=True``)."""
    idx = np.arange(size)
    keep = idx >= rank[..., None] if null else idx < rank[..., None]
    return keep.astype(float)


def masked_pinv(u: FloatArray, s: FloatArray, vh: FloatArray, rank: IntArray) -> FloatArray:
    """Pseudo-inverse ``V diag(1/s_i for i < rank) Uᵀ`` from a full SVD of an
    ``(*batch, k, n)`` matrix; returns ``(*batch, n, k)``."""
    k, n = u.shape[-1], vh.shape[-1]
    p = s.shape[-1]
    mask = column_mask(rank, p, null=False)
    with np.errstate(divide="ignore"):
        inv = np.where(mask > 0, 1.0 / np.where(s > 0, s, 1.0), 0.0)
    return np.swapaxes(vh[..., :p, :], -1, -2) @ (inv[..., :, None] * np.swapaxes(u[..., :, :p], -1, -2)) \
        if p else np.zeros((*s.shape[:-1], n, k))


def null_space(a: FloatArray, *, rtol: float = DEFAULT_RTOL) -> FloatArray:
    """Orthonormal basis (columns) of the null space of one matrix ``(k, n)``."""
    a = np.asarray(a, dtype=float)
    if a.ndim != 2:
        raise ValueError("null_space works on one matrix; index a batch first")
    _, s, vh = svd(a)
    dec = decide_rank("rank", s, rtol)
    return np.ascontiguousarray(vh[int(dec.rank):].T)


def orth(a: FloatArray, *, rtol: float = DEFAULT_RTOL, scale: float | None = None) -> FloatArray:
    """Orthonormal basis (columns) of the range of one matrix ``(k, n)``."""
    a = np.asarray(a, dtype=float)
    if a.ndim != 2:
        raise ValueError("orth works on one matrix; index a batch first")
    u, s, _ = svd(a)
    dec = decide_rank("rank", s, rtol, None if scale is None else np.asarray(scale))
    return np.ascontiguousarray(u[:, : int(dec.rank)])


#: where a Gram matrix ``g gᵀ`` may stand in for ``g``: its largest eigenvalue
#: (``σ_max(g)²``) in this range keeps every entry of the Gram matrix, and every
#: eigenvalue a fast path uses (``σ_min ≥ σ_max /`` ``GRAM_MAX_COND``), a normal number —
#: no overflow, no digits lost to subnormals. A task in extreme units (entries beyond
#: about ``1e135`` or below ``1e-135``) takes the SVD of ``g`` itself, which LAPACK scales.
GRAM_RANGE = (2.0 ** -900, 2.0 ** 900)


def gram_usable(w_max: FloatArray) -> NDArray[np.bool_]:
    """Which largest Gram eigenvalues ``w_max`` (``σ_max²``) lie in :data:`GRAM_RANGE`
    (NaN: not)."""
    with np.errstate(invalid="ignore"):
        return (w_max >= GRAM_RANGE[0]) & (w_max <= GRAM_RANGE[1])


def sigma_usable(s_max: FloatArray) -> NDArray[np.bool_]:
    """:func:`gram_usable` of ``s_max²``, for singular values (no overflow in the test)."""
    with np.errstate(invalid="ignore"):
        return (s_max >= np.sqrt(GRAM_RANGE[0])) & (s_max <= np.sqrt(GRAM_RANGE[1]))


def finite_grams(gram: FloatArray) -> NDArray[np.bool_]:
    """Which Gram matrices of a stack (…, m, m) are finite: their diagonals are, since
    every entry is bounded by its row's and column's diagonal entries."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(np.einsum("...ii->...", gram))


def eigh_finite(gram: FloatArray, *, vectors: bool = True
                ) -> tuple[FloatArray, FloatArray | None]:
    """LAPACK's ``eigh`` (``eigvalsh`` without ``vectors``) of a stack of Gram matrices
    (…, m, m), ascending; NaN for the matrices that are not finite
    (:func:`finite_grams`: entries beyond about ``1e154``), where LAPACK would raise."""
    fin = finite_grams(gram)
    if not vectors:
        if fin.all():
            return np.asarray(np.linalg.eigvalsh(gram), dtype=float), None
        w = np.full(gram.shape[:-1], np.nan)
        w[fin] = np.linalg.eigvalsh(gram[fin])
        return w, None
    if fin.all():
        wa, va = np.linalg.eigh(gram)
        return np.asarray(wa, dtype=float), np.asarray(va, dtype=float)
    w = np.full(gram.shape[:-1], np.nan)
    v = np.full(gram.shape, np.nan)
    w[fin], v[fin] = np.linalg.eigh(gram[fin])
    return w, v


def frobenius(a: FloatArray) -> FloatArray:
    """``‖a‖_F`` of each matrix of a stack (…, r, c) without overflow or underflow: the
    plain sum of squares where it lies in :data:`GRAM_RANGE`, the matrix divided by its
    largest entry first elsewhere (a zero matrix: 0; NaN stays NaN)."""
    with np.errstate(over="ignore", under="ignore"):
        sq = np.asarray(np.einsum("...ij,...ij->...", a, a))
    out = np.sqrt(sq).reshape(-1)
    bad = np.flatnonzero(~gram_usable(sq).reshape(-1))
    if bad.size:
        flat = a.reshape(-1, *a.shape[-2:])[bad]
        amax = np.max(np.abs(flat), axis=(-2, -1), initial=0.0)
        safe = np.where(amax > 0, amax, 1.0)
        unit = flat / safe[:, None, None]
        out[bad] = amax * np.sqrt(np.einsum("kij,kij->k", unit, unit))
    return out.reshape(sq.shape)


#: configurations per block of :func:`gram_eigh_batch_last`: the block's matrices stay
#: in the cache through all the sweeps
_EIG_BLOCK = 4096
#: Jacobi sweeps of :func:`gram_eigh_batch_last` before a block's unconverged
#: matrices go to LAPACK (a 3 × 3 matrix takes three to five)
_EIG_SWEEPS = 12
#: the sweeps before the first convergence test (a 3 × 3 matrix needs three or more)
_EIG_FIRST_CHECK = 3
#: a matrix, scaled by a power of two so that its largest entry lies in [0.5, 1), has
#: converged when no off-diagonal entry exceeds this: its eigenvalues are then exact
#: to well below one unit in the last place of the largest (Weyl)
_EIG_OFF_TOL = 1e-18


def gram_eigh_batch_last(g: FloatArray, *, vectors: bool = True
                         ) -> tuple[FloatArray, FloatArray | None]:
    """Eigenvalues (descending) and eigenvectors of the Gram matrices ``g gᵀ`` of a
    stack stored batch last, for small ``m`` (the numpy path uses it for ``m ≤ 3``).

    Parameters
    ----------
    g : ndarray, shape (m, n, count)
        The matrices, the batch as the last axis (contiguous there for speed).
    vectors : bool
        Whether to compute the eigenvectors.

    Returns
    -------
    w : ndarray, shape (m, count)
        Eigenvalues, descending.
    v : ndarray, shape (m, m, count), or None
        Orthonormal eigenvectors, as columns (``v[:, i, c]`` belongs to ``w[i, c]``).

    Notes
    -----
    Cyclic Jacobi rotations, every rotation one vector operation over a block of
    :data:`_EIG_BLOCK` configurations (a LAPACK call per 3 × 3 matrix costs more
    than the whole decomposition). Each Gram matrix is first scaled by a power of
    two (exact) so that its largest entry lies in [0.5, 1); the sweeps stop when no
    off-diagonal entry exceeds :data:`_EIG_OFF_TOL`. Jacobi's rotations are
    orthogonal, so this is backward stable like LAPACK's ``syevd`` (eigenvalue
    errors of a few units in the last place of the largest; eigenvectors orthonormal
    to a few ε). The rotations are those of the compiled kernel
    (:func:`manipulability._compiled.gram_eigh`). Any matrix that has not converged
    after :data:`_EIG_SWEEPS` sweeps is decomposed by LAPACK; a Gram matrix that is not
    finite (entries of ``g`` beyond about ``1e154``) gets NaN, which callers test with
    :func:`gram_usable`.
    """
    m, _, count = g.shape
    w = np.empty((m, count))
    v = np.empty((m, m, count)) if vectors else None
    pairs = [(p, q) for p in range(m - 1) for q in range(p + 1, m)]
    for s0 in range(0, count, _EIG_BLOCK):
        sl = slice(s0, min(count, s0 + _EIG_BLOCK))
        gb = g[..., sl]
        a = np.zeros((m, m, gb.shape[-1]))
        for p, q in [(i, i) for i in range(m)] + pairs:    # the upper triangle
            np.einsum("kc,kc->c", gb[p], gb[q], out=a[p, q])
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            # a Gram matrix's largest entry is on its diagonal (to rounding)
            _, ex = np.frexp(np.max(np.einsum("iic->ic", a), axis=0))
            a *= np.ldexp(1.0, -ex)
            vb = None
            if vectors:
                vb = np.zeros((m, m, a.shape[-1]))
                for i in range(m):
                    vb[i, i] = 1.0
            ok = _jacobi_sweeps(a, vb, pairs)
            wb = np.ldexp(np.einsum("iic->ic", a), ex)
        _sort_descending(wb, vb)
        w[:, sl] = wb
        if v is not None and vb is not None:
            v[:, :, sl] = vb
        bad = np.flatnonzero(~ok)
        if bad.size:                # LAPACK for the matrices Jacobi did not finish
            with np.errstate(over="ignore", invalid="ignore"):
                gram = np.einsum("ikc,jkc->cij", gb[..., bad], gb[..., bad])
            wl, vl = eigh_finite(gram, vectors=v is not None)
            if v is not None and vl is not None:
                v[:, :, s0 + bad] = vl[..., ::-1].transpose(1, 2, 0)
            w[:, s0 + bad] = wl[..., ::-1].T
    return w, v


def _sort_descending(w: FloatArray, v: FloatArray | None) -> None:
    """Sort the eigenvalues ``w`` (m, c) of each column descending, in place, and the
    eigenvectors ``v`` (m, m, c) with them: exchanges of neighbours (odd–even
    transposition sort, ``m`` rounds), each one vector operation over the batch."""
    m = w.shape[0]
    for rnd in range(m):
        for i in range(rnd % 2, m - 1, 2):
            swap = w[i] < w[i + 1]
            if not np.any(swap):
                continue
            hi = np.where(swap, w[i + 1], w[i])
            w[i + 1] = np.where(swap, w[i], w[i + 1])
            w[i] = hi
            if v is not None:
                hv = np.where(swap, v[:, i + 1], v[:, i])
                v[:, i + 1] = np.where(swap, v[:, i], v[:, i + 1])
                v[:, i] = hv


def _jacobi_sweeps(a: FloatArray, v: FloatArray | None,
                   pairs: list[tuple[int, int]]) -> NDArray[np.bool_]:
    """Cyclic Jacobi sweeps on symmetric matrices ``a`` (m, m, c), batch last, scaled
    to entries of order one; their upper triangles are read and overwritten (the
    eigenvalues end on the diagonal) and the rotations accumulate into ``v`` (set by
    the caller, the identity for the eigenvectors). Returns which matrices converged
    (every off-diagonal entry at most :data:`_EIG_OFF_TOL`)."""
    m = a.shape[0]
    for sweep in range(_EIG_SWEEPS):
        if sweep >= _EIG_FIRST_CHECK and not np.any(_off_diagonal(a, pairs) > _EIG_OFF_TOL):
            break
        for p, q in pairs:
            app, aqq, apq = a[p, p], a[q, q], a[p, q]
            h = aqq - app
            two = 2.0 * apq
            # (entries of order one: h² + two² neither overflows nor, where it matters,
            # underflows)
            den = h + np.copysign(np.sqrt(h * h + two * two), h)
            den[den == 0] = 1.0                 # h = apq = 0: no rotation (t = 0)
            t = two / den
            c = 1.0 / np.sqrt(1.0 + t * t)
            s = t * c
            tp = t * apq
            app -= tp
            aqq += tp
            apq[...] = 0.0
            for r in range(m):                  # the upper triangle only
                if r in (p, q):
                    continue
                x = a[min(r, p), max(r, p)]
                y = a[min(r, q), max(r, q)]
                x_new = c * x - s * y
                y *= c
                y += s * x
                x[...] = x_new
            if v is not None:
                x = v[:, p]
                y = v[:, q]
                x_new = c * x - s * y
                y *= c
                y += s * x
                x[...] = x_new
    return ((_off_diagonal(a, pairs) <= _EIG_OFF_TOL)
            & np.all(np.isfinite(np.einsum("iic->ic", a)), axis=0))


def _off_diagonal(a: FloatArray, pairs: list[tuple[int, int]]) -> FloatArray:
    """The largest off-diagonal magnitude of each matrix of ``a`` (m, m, c)."""
    if not pairs:
        return np.zeros(a.shape[-1])
    return np.max(np.abs(np.stack([a[p, q] for p, q in pairs])), axis=0)
