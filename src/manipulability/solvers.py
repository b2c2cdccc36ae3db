"""Batched nonlinear least squares: one damped Gauss–Newton (Levenberg–Marquardt)
iteration for a whole batch of independent problems.

Every problem of the batch keeps its own damping, its own accept/reject decision
and its own iteration count; a problem that cannot be solved is reported (its
cost and ``converged = False``), it does not stop the others. The iteration of
each problem is exactly the sequential one: the same steps, the same damping
updates, as if it were solved alone.

Used by :meth:`manipulability.multibody.Mechanism.assemble` and
:meth:`~manipulability.multibody.Mechanism.assemble_task`, and by the
Gough–Stewart forward kinematics.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: ``fun(x, idx) -> (r, A)``: residuals ``(M, k)`` and their Jacobians ``(M, k, p)``
#: with respect to the step coordinates, at the points ``x`` ``(M, n)`` that are the
#: problems ``idx`` ``(M,)`` of the batch.
ResidualFunction = Callable[[FloatArray, IntArray], tuple[FloatArray, FloatArray]]
#: ``retract(x, step, idx) -> x_new``: apply steps ``(M, p)`` to points ``(M, n)``.
Retraction = Callable[[FloatArray, FloatArray, IntArray], FloatArray]

__all__ = ["LeastSquaresResult", "damped_gauss_newton"]


@dataclass(frozen=True, eq=False)
class LeastSquaresResult:
    """Outcome of :func:`damped_gauss_newton` for a flat batch of ``N`` problems.

    Attributes
    ----------
    x : ndarray, shape (N, n)
        Best point found for each problem.
    cost : ndarray, shape (N,)
        ``|r(x)|²`` there (``inf`` where the starting residual was not finite).
    iterations : ndarray of int, shape (N,)
        Gauss–Newton iterations (accepted or failed steps) per problem.
    converged : ndarray of bool, shape (N,)
        ``|r(x)| <= tol``.
    finite : ndarray of bool, shape (N,)
        Whether the residual and its Jacobian were finite at the starting point.
    """

    x: FloatArray
    cost: FloatArray
    iterations: IntArray
    converged: BoolArray
    finite: BoolArray


def _solve(h: FloatArray, g: FloatArray) -> FloatArray:
    """``h⁻¹ g`` per problem; NaN for a problem whose matrix is singular."""
    try:
        return np.asarray(np.linalg.solve(h, g[..., None])[..., 0])
    except np.linalg.LinAlgError:
        out = np.full(g.shape, np.nan)
        for i in range(h.shape[0]):
            with contextlib.suppress(np.linalg.LinAlgError):
                out[i] = np.linalg.solve(h[i], g[i])
        return out


def damped_gauss_newton(fun: ResidualFunction, retract: Retraction, x0: FloatArray, *,
                        tol: float, max_iter: int, damping: float = 1e-6,
                        min_damping: float = 1e-12, max_tries: int = 30
                        ) -> LeastSquaresResult:
    """Minimise ``|r(x)|²`` for a batch of independent problems.

    Each iteration of a problem solves ``(AᵀA + λ s I) δ = −Aᵀ r`` with
    ``s = max(1, max diag AᵀA)``, tries ``x ← retract(x, δ)``, and accepts the step
    when the cost decreases (then ``λ ← max(λ/10, min_damping)``); otherwise
    ``λ ← 10 λ`` and it tries again, up to ``max_tries`` times, after which the
    problem stops where it is. A problem stops when ``|r| <= tol`` or after
    ``max_iter`` iterations. Only the problems still running are evaluated.

    Parameters
    ----------
    fun : callable
        ``fun(x, idx) -> (r, A)`` (see :data:`ResidualFunction`).
    retract : callable
        ``retract(x, step, idx) -> x_new`` (see :data:`Retraction`).
    x0 : ndarray, shape (N, n)
        Starting points.
    tol : float
        Threshold on ``|r|``.
    max_iter : int
    damping : float, optional
        Initial ``λ``.
    min_damping : float, optional
    max_tries : int, optional
        Damping increases per iteration before a problem gives up.

    Returns
    -------
    LeastSquaresResult
    """
    x = np.array(x0, dtype=float)
    n_prob = x.shape[0]
    everything = np.arange(n_prob)
    with np.errstate(all="ignore"):
        r, a = fun(x, everything)
    finite = (np.all(np.isfinite(r), axis=1) & np.all(np.isfinite(a), axis=(1, 2)))
    cost = np.where(finite, np.einsum("ij,ij->i", r, r), np.inf)
    lam = np.full(n_prob, float(damping))
    its = np.zeros(n_prob, dtype=np.intp)
    done = ~finite | (np.sqrt(cost) <= tol)
    while True:
        act = np.flatnonzero(~done & (its < max_iter))
        if not act.size:
            break
        its[act] += 1
        aa = a[act]
        g = np.einsum("mki,mk->mi", aa, r[act])
        h = np.swapaxes(aa, -1, -2) @ aa
        scale = np.maximum(np.max(np.diagonal(h, axis1=-2, axis2=-1), axis=-1, initial=0.0),
                           1.0)
        eye = np.eye(h.shape[-1])
        pending = np.arange(act.size)  # positions in act still looking for a step
        tries = 0
        while pending.size:
            idx = act[pending]
            with np.errstate(all="ignore"):
                step = -_solve(h[pending] + (lam[idx] * scale[pending])[:, None, None] * eye,
                               g[pending])
                finite_step = np.all(np.isfinite(step), axis=1)
                step[~finite_step] = 0.0  # a singular system: rejected below
                trial = retract(x[idx], step, idx)
                rt, at = fun(trial, idx)
                ct = np.einsum("ij,ij->i", rt, rt)
            ok = (ct < cost[idx]) & finite_step  # NaN never passes
            good = idx[ok]
            x[good], r[good], a[good], cost[good] = trial[ok], rt[ok], at[ok], ct[ok]
            lam[good] = np.maximum(lam[good] / 10.0, min_damping)
            bad = idx[~ok]
            lam[bad] *= 10.0
            tries += 1
            if tries >= max_tries:
                done[bad] = True  # no step decreases the cost: stop there
                break
            pending = pending[~ok]
        done |= np.sqrt(cost) <= tol
    return LeastSquaresResult(x, cost, its, np.sqrt(cost) <= tol, finite)
