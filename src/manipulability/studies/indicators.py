"""Continuous singularity indicators, classes, and batched bracketing.

The classification of a configuration (:func:`manipulability.analyze`) is
discrete; to *locate* where it changes — along a path, or between two grid
points of a map — we need a continuous quantity that changes sign there.

Two matrices, read on the feasible motions ``N(J_C)`` (see
:func:`indicator_matrices`), lose rank at the two singularities of the paper's title:

* the active rows of the projector onto ``N(J_C)``: with every actuator locked the
  mechanism gains a motion (``N(J_Cp)`` grows) — an **unstable** singularity (or a
  new passive internal motion). For a five-bar this is the classical type II
  ("parallel") singularity, for a Gough–Stewart platform the Plücker-line
  determinant.
* ``J_T`` on ``N(J_C)``: with the task frame held still the constraints allow a new
  motion — the task loses a direction, an **unmanipulable** singularity (type I,
  "serial": a leg stretched).

Either matrix may have a null space everywhere (a strut spinning about its own
axis, a redundant constraint). Its *generic rank* ``r`` is the largest numerical
rank over the points studied; the indicator between a reference point ``A`` and a
point ``X`` is the signed, normalised determinant of the rank-``r`` block,

    f_A(X) = sign · |det(U_Aᵀ M(X) V_A)|^(1/r) / σ₁(M(A)),

with ``U_A``, ``V_A`` the leading ``r`` singular vectors of ``M(A)``. It is
continuous in ``X``, positive at ``A`` and vanishes where ``M`` loses rank near
``A``; a sign change between ``A`` and ``B`` brackets a crossing, which
:func:`bracket_roots` then locates to a tolerance (batched over many brackets:
one batched assembly per iteration).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = [
    "CLASS_BITS",
    "INDICATORS",
    "Reference",
    "bisect_change",
    "bracket_roots",
    "class_codes",
    "class_names",
    "generic_rank",
    "indicator_matrices",
    "reference",
    "signed_indicator",
]

#: The indicators, each with the matrix whose rank it watches.
INDICATORS = ("unstable", "unmanipulable")

#: Bits of a class code: what a configuration *is* (several may hold at once).
CLASS_BITS = {"unstable": 1, "unmanipulable": 2, "passive internal motion": 4}

#: Relative tolerance that decides the generic rank of an indicator matrix.
_RANK_RTOL = 1e-8


def indicator_matrices(J_C: FloatArray, J_T: FloatArray, active: NDArray[np.bool_]
                       ) -> dict[str, FloatArray]:
    """The matrices of :data:`INDICATORS` for a batch.

    Both are read on the feasible motions ``N(J_C)``, through its orthogonal
    projector ``P = I − J_C⁺ J_C`` — which does not depend on how the builder chose
    the constraint rows (a planar loop's row basis may flip sign from one
    configuration to the next; a determinant of ``J_Cp`` would flip with it):

    * ``"unstable"``: ``S_a P`` (the active rows of ``P``, ``(*batch, n_a, n)``), whose
      rank ``dim N(J_C) − dim N(J_Cp)`` drops exactly when the locked mechanism gains
      a motion;
    * ``"unmanipulable"``: ``J_T P`` (``(*batch, m, n)``), whose rank — the dimension of
      the task twists the constraints allow — drops when the task loses a direction.
    """
    jc = np.asarray(J_C, dtype=float)
    jt = np.asarray(J_T, dtype=float)
    act = np.asarray(active, dtype=bool)
    n = jc.shape[-1]
    eye = np.eye(n)
    if jc.shape[-2]:
        _, s, vh = np.linalg.svd(jc, full_matrices=False)
        keep = s > _RANK_RTOL * np.maximum(s[..., :1], 1e-300)
        rows = vh * keep[..., None]
        proj = eye - np.swapaxes(rows, -1, -2) @ rows
    else:
        proj = np.broadcast_to(eye, (*jc.shape[:-2], n, n))
    out: dict[str, FloatArray] = {}
    if np.any(~act):
        out["unstable"] = np.ascontiguousarray(proj[..., act, :])
    out["unmanipulable"] = jt @ proj
    return out


def generic_rank(mat: FloatArray) -> int:
    """The largest numerical rank over a batch ``(E, a, b)`` (relative tolerance 1e-8)."""
    if mat.size == 0:
        return 0
    s = np.linalg.svd(mat, compute_uv=False)
    scale = s[..., :1]
    with np.errstate(invalid="ignore", divide="ignore"):
        ranks = np.sum(s > _RANK_RTOL * np.maximum(scale, 1e-300), axis=-1)
    return int(np.max(ranks))


@dataclass(frozen=True)
class Reference:
    """Leading singular vectors of an indicator matrix at reference points.

    Attributes
    ----------
    U : ndarray, shape (E, a, r)
    V : ndarray, shape (E, b, r)
    scale : ndarray, shape (E,)
        ``σ₁`` at the reference point (normalises the indicator).
    margin : ndarray, shape (E,)
        ``σ_r / σ₁`` at the reference point: 0 where the reference itself is singular
        (no sign can be read from it), near 1 far from any singularity.
    """

    U: FloatArray
    V: FloatArray
    scale: FloatArray
    margin: FloatArray


def reference(mat: FloatArray, rank: int) -> Reference:
    """:class:`Reference` of a batch ``(E, a, b)`` for the generic rank ``rank``."""
    u, s, vh = np.linalg.svd(mat, full_matrices=False)
    scale = np.maximum(s[:, 0], 1e-300)
    margin = s[:, rank - 1] / scale if rank else np.ones(len(mat))
    return Reference(u[:, :, :rank], np.swapaxes(vh[:, :rank], -1, -2), scale, margin)


def signed_indicator(mat: FloatArray, ref: Reference) -> FloatArray:
    """``f_A(X)`` of the module docstring for a batch of points ``X`` (``mat``,
    ``(E, a, b)``) against their references ``A`` (``ref``); ``(E,)``."""
    r = ref.U.shape[-1]
    if r == 0:
        return np.ones(len(mat))
    block = np.swapaxes(ref.U, -1, -2) @ mat @ ref.V
    sign, logdet = np.linalg.slogdet(block)
    with np.errstate(over="ignore", under="ignore"):
        return sign * np.exp(logdet / r) / ref.scale


def class_codes(analysis: Any) -> NDArray[np.int64]:
    """Class code of every configuration of a batched analysis (bits of
    :data:`CLASS_BITS`; 0 = regular)."""
    return (CLASS_BITS["unstable"] * np.asarray(analysis.is_unstable, dtype=np.int64)
            + CLASS_BITS["unmanipulable"] * np.asarray(analysis.is_unmanipulable, dtype=np.int64)
            + CLASS_BITS["passive internal motion"]
            * np.asarray(analysis.has_passive_internal_motion, dtype=np.int64))


def class_names(code: int) -> tuple[str, ...]:
    """The class names of a code (empty: regular)."""
    return tuple(name for name, bit in CLASS_BITS.items() if int(code) & bit)


def bracket_roots(fun: Callable[[FloatArray, NDArray[np.intp]], FloatArray],
                  f_lo: FloatArray, f_hi: FloatArray, xtol: FloatArray, *,
                  max_iter: int = 100
                  ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """Roots of many scalar functions on ``[0, 1]``, each bracketed by a sign change.

    The Illinois variant of regula falsi, with a bisection step every third
    iteration so that every bracket shrinks at least geometrically; all brackets
    advance together, and ``fun`` is called once per iteration with the ones still
    open.

    Parameters
    ----------
    fun : callable ``(t (e,), index (e,)) -> f (e,)``
        The functions: ``index`` says which of the ``E`` brackets each ``t`` belongs
        to. ``nan`` (the point could not be evaluated) is answered by bisection.
    f_lo, f_hi : ndarray, shape (E,)
        Values at ``t = 0`` and ``t = 1``, of opposite signs.
    xtol : ndarray, shape (E,)
        Width of the final bracket in ``t``.

    Returns
    -------
    t : ndarray, shape (E,)
        The root estimates (the end of the final bracket with the smaller ``|f|``).
    lo, hi : ndarray, shape (E,)
        The final brackets (``hi - lo <= xtol`` where converged).
    converged : ndarray of bool, shape (E,)
    """
    a = np.zeros(len(f_lo))
    b = np.ones(len(f_lo))
    fa = np.array(f_lo, dtype=float)
    fb = np.array(f_hi, dtype=float)
    last = np.zeros(len(f_lo), dtype=np.int8)   # which end moved last: +1 a, -1 b
    xtol = np.broadcast_to(np.asarray(xtol, dtype=float), a.shape)
    done = (b - a <= xtol) | (fa == 0) | (fb == 0)
    for it in range(max_iter):
        open_ = np.flatnonzero(~done)
        if not len(open_):
            break
        aa, bb, ffa, ffb = a[open_], b[open_], fa[open_], fb[open_]
        with np.errstate(all="ignore"):
            t = bb - ffb * (bb - aa) / (ffb - ffa)
        bad = ~np.isfinite(t) | (t <= aa) | (t >= bb) | (it % 3 == 2)
        t = np.where(bad, 0.5 * (aa + bb), t)
        ft = np.asarray(fun(t, open_), dtype=float)
        nan = ~np.isfinite(ft)
        if np.any(nan):   # cannot evaluate there: halve towards the lower end
            ft = np.where(nan, fa[open_], ft)
        left = np.sign(ft) == np.sign(ffa)       # the root is in [t, b]
        zero = ft == 0
        a_new = np.where(left & ~zero, t, aa)
        b_new = np.where(~left | zero, t, bb)
        fa_new = np.where(left & ~zero, ft, ffa)
        fb_new = np.where(~left | zero, ft, ffb)
        # Illinois: the end that stayed twice in a row has its value halved
        stay_b = left & (last[open_] == 1)
        stay_a = ~left & (last[open_] == -1)
        fb_new = np.where(stay_b & ~zero, 0.5 * fb_new, fb_new)
        fa_new = np.where(stay_a & ~zero, 0.5 * fa_new, fa_new)
        last[open_] = np.where(left, 1, -1)
        a[open_], b[open_], fa[open_], fb[open_] = a_new, b_new, fa_new, fb_new
        done[open_] = (b_new - a_new <= xtol[open_]) | zero
    t = np.where(np.abs(fa) <= np.abs(fb), a, b)
    return t, a, b, done


def bisect_change(same: Callable[[FloatArray, NDArray[np.intp]], NDArray[np.bool_]],
                  count: int, xtol: FloatArray, *, max_iter: int = 60
                  ) -> tuple[FloatArray, FloatArray]:
    """Where a discrete property changes on ``[0, 1]``, by bisection, batched.

    ``same(t, index)`` says whether the property at ``t`` still equals its value at
    ``t = 0`` (it differs at ``t = 1``). Returns ``(lo, hi)``: the last ``t`` known to
    share the value at 0 and the first known to differ, ``hi - lo <= xtol``.
    """
    lo = np.zeros(count)
    hi = np.ones(count)
    xtol = np.broadcast_to(np.asarray(xtol, dtype=float), lo.shape)
    for _ in range(max_iter):
        open_ = np.flatnonzero(hi - lo > xtol)
        if not len(open_):
            break
        mid = 0.5 * (lo[open_] + hi[open_])
        keep = np.asarray(same(mid, open_), dtype=bool)
        lo[open_] = np.where(keep, mid, lo[open_])
        hi[open_] = np.where(keep, hi[open_], mid)
    return lo, hi
