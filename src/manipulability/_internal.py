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

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

__all__ = ["internal_columns", "invisible_bound"]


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
        return np.sqrt(np.sum(m_hat * m_hat, axis=(-2, -1))) + delta
