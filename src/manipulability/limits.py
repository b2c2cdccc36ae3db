"""Actuator and task limits as users state them, turned into the analysis weights.

The analysis (:func:`manipulability.analyze`) measures active joint rates by
``θ̇_aᵀ W_a θ̇_a`` and task twists by ``vᵀ W_T v`` (the duals ``W_a⁻¹``, ``W_T⁻¹``
measure torques and wrenches). Users state limits instead: a maximal rate or
torque per actuator, a scale per task component, a characteristic length. This
module is the one place that converts them, with exact meanings:

``rate_limits`` ``q̇_max`` (per active joint rate, rad/s or m/s)
    ``W_a = diag(1 / q̇_max²)``: the velocity ellipsoid is the image of the
    active rates with ``Σ (θ̇_i / q̇_max,i)² ≤ 1`` — pycapacity's
    ``velocity_ellipsoid(J, dq_max)`` on a serial arm (radii = singular values of
    ``J diag(q̇_max)``).
``torque_limits`` ``τ_max`` (per active joint, N·m or N)
    ``W_a = diag(τ_max²)``, so that torques are measured by ``Σ (τ_i / τ_max,i)²``:
    the force ellipsoid is the set of task wrenches the actuators balance with
    ``Σ (τ_i / τ_max,i)² ≤ 1`` — pycapacity's ``force_ellipsoid(J, t_max)`` on a
    serial arm (radii = 1 / singular values of ``J diag(1 / τ_max)``). The velocity
    ellipsoid of the same analysis is then its polar (rates measured in the dual
    norm), not a rate-limited ellipsoid: analyse twice to get both.
``task_scale`` ``s`` (per task component, in that component's unit)
    ``W_T = diag(1 / s²)``: a task twist is measured as ``Σ (v_i / s_i)²``, so
    ``s_i`` is what counts as "one" along component ``i``.
``characteristic_length`` ``L`` (metres)
    The angular components (``wx``, ``wy``, ``wz``) are multiplied by ``L`` so
    that they become linear velocities of a point at distance ``L``:
    ``W_T = diag(L²)`` on the angular components and ``1`` on the linear ones
    (``task_scale`` of ``1/L`` and ``1``). The condition number of a task that
    mixes angular and linear components depends on this choice (without it, on
    the unit of length); see :func:`mixed_units_note`.

Limits are symmetric bounds: a joint whose rates lie in ``[lower, upper]`` with
``lower < 0 < upper`` is described by ``min(−lower, upper)`` (the largest ball
that fits; pycapacity's ``dq_max`` / ``t_max`` convention).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError

FloatArray = NDArray[np.float64]

__all__ = [
    "analysis_weights",
    "mixed_units_note",
    "rate_weight",
    "task_weight",
    "torque_weight",
]

_ANGULAR = ("wx", "wy", "wz")
_LINEAR = ("vx", "vy", "vz")


def _limit_vector(limits: Any, size: int, name: str,
                  labels: Sequence[str] | None = None) -> FloatArray:
    """``limits`` (a number, a sequence of ``size`` numbers, or a mapping from labels
    to numbers covering every label) as positive finite floats, shape ``(size,)``."""
    if isinstance(limits, Mapping):
        if labels is None:
            raise InputError(f"{name}: a mapping needs labels to match against; pass a "
                             f"sequence of {size} numbers instead")
        unknown = [k for k in limits if k not in labels]
        if unknown:
            raise InputError(f"{name}: unknown label {unknown[0]!r}; expected one of: "
                             f"{', '.join(labels)}")
        missing = [lab for lab in labels if lab not in limits]
        if missing:
            raise InputError(f"{name}: no value for {', '.join(map(repr, missing))}; give "
                             f"one per label ({', '.join(labels)})")
        limits = [limits[lab] for lab in labels]
    try:
        arr = np.asarray(limits, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected {size} positive numbers; got {limits!r}") from exc
    if arr.ndim == 0:
        arr = np.full(size, float(arr))
    if arr.shape != (size,):
        what = f" (one per {', '.join(labels)})" if labels else ""
        raise InputError(f"{name}: expected {size} positive numbers{what}; got shape "
                         f"{arr.shape}")
    bad = np.flatnonzero(~(np.isfinite(arr) & (arr > 0)))
    if bad.size:
        i = int(bad[0])
        lab = f" ({labels[i]})" if labels else ""
        raise InputError(f"{name}: every limit must be a positive finite number; entry {i}"
                         f"{lab} is {arr[i]}")
    return arr


def rate_weight(rate_limits: ArrayLike | Mapping[str, float], n_a: int, *,
                labels: Sequence[str] | None = None) -> FloatArray:
    """``W_a = diag(1 / q̇_max²)`` from the maximal rate of each active joint.

    Parameters
    ----------
    rate_limits : float, array_like of shape (n_a,), or mapping of label to float
        Positive, finite (a scalar applies to every active joint).
    n_a : int
        Number of active joint rates.
    labels : sequence of str, optional
        Labels of the active rates (for a mapping, and for messages).

    Returns
    -------
    ndarray, shape (n_a, n_a)

    Raises
    ------
    InputError
        Wrong length, a limit that is not positive and finite, unknown labels.
    """
    q = _limit_vector(rate_limits, n_a, "rate_limits", labels)
    return np.diag(1.0 / q**2)


def torque_weight(torque_limits: ArrayLike | Mapping[str, float], n_a: int, *,
                  labels: Sequence[str] | None = None) -> FloatArray:
    """``W_a = diag(τ_max²)`` (torques measured by ``Σ (τ_i / τ_max,i)²``); as
    :func:`rate_weight`."""
    t = _limit_vector(torque_limits, n_a, "torque_limits", labels)
    return np.diag(t**2)


def task_weight(task_labels: Sequence[str], *, task_scale: Any = None,
                characteristic_length: float | None = None) -> FloatArray:
    """``W_T`` from a scale per task component or a characteristic length.

    Parameters
    ----------
    task_labels : sequence of str
        The task components (``wx … vz`` for mechanisms; other labels are allowed
        with ``task_scale``).
    task_scale : float, array_like of shape (m,), or mapping of label to float
        ``W_T = diag(1 / s²)``.
    characteristic_length : float
        ``L > 0``: weight ``L²`` on the angular components, ``1`` on the others.

    Raises
    ------
    InputError
        Neither or both given, a bad value, or a characteristic length for labels
        that are not twist components.
    """
    return _task_metric(task_labels, task_scale, characteristic_length)


def _task_metric(task_labels: Sequence[str], task_scale: Any,
                 characteristic_length: float | None) -> FloatArray:
    labels = tuple(task_labels)
    m = len(labels)
    if (task_scale is None) == (characteristic_length is None):
        raise InputError("task_weight: give task_scale or characteristic_length (one of "
                         "them)")
    if task_scale is not None:
        s = _limit_vector(task_scale, m, "task_scale", labels)
        return np.diag(1.0 / s**2)
    length = _limit_vector(characteristic_length, 1, "characteristic_length")[0]
    unknown = [lab for lab in labels if lab not in _ANGULAR + _LINEAR]
    if unknown:
        raise InputError(f"characteristic_length: task component {unknown[0]!r} is neither "
                         f"angular ({', '.join(_ANGULAR)}) nor linear ({', '.join(_LINEAR)});"
                         " use task_scale")
    return np.diag([length**2 if lab in _ANGULAR else 1.0 for lab in labels])


def analysis_weights(task_labels: Sequence[str], active_labels: Sequence[str], *,
                     rate_limits: Any = None, torque_limits: Any = None,
                     task_scale: Any = None, characteristic_length: float | None = None,
                     active_weight: ArrayLike | None = None,
                     task_weight: ArrayLike | None = None) -> dict[str, Any]:
    """The ``active_weight`` / ``task_weight`` keyword arguments of
    :func:`manipulability.analyze` from limits as users state them.

    At most one of ``rate_limits``, ``torque_limits``, ``active_weight`` and at most
    one of ``task_scale``, ``characteristic_length``, ``task_weight`` may be given
    (one analysis has one metric on each side).

    Returns
    -------
    dict
        ``{"active_weight": …, "task_weight": …}`` (``None`` where nothing was given).

    Raises
    ------
    InputError
        Conflicting options, or the errors of :func:`rate_weight`,
        :func:`torque_weight`, :func:`task_weight`.
    """
    given = [k for k, v in (("rate_limits", rate_limits), ("torque_limits", torque_limits),
                            ("active_weight", active_weight)) if v is not None]
    if len(given) > 1:
        raise InputError(f"give one of {', '.join(given)}: one analysis has one metric on the "
                         "active rates (the force ellipsoid is the polar of the velocity "
                         "ellipsoid); analyse twice for a rate-limited velocity ellipsoid and "
                         "a torque-limited force ellipsoid")
    tgiven = [k for k, v in (("task_scale", task_scale),
                             ("characteristic_length", characteristic_length),
                             ("task_weight", task_weight)) if v is not None]
    if len(tgiven) > 1:
        raise InputError(f"give one of {', '.join(tgiven)}: they all set the task metric")
    act = tuple(active_labels)
    wa: Any = active_weight
    if rate_limits is not None:
        wa = rate_weight(rate_limits, len(act), labels=act)
    elif torque_limits is not None:
        wa = torque_weight(torque_limits, len(act), labels=act)
    wt: Any = task_weight
    if task_scale is not None or characteristic_length is not None:
        wt = _task_metric(task_labels, task_scale, characteristic_length)
    return {"active_weight": wa, "task_weight": wt}


def mixed_units_note(task_labels: Sequence[str] | None, task_weight: Any) -> str | None:
    """A warning for reports: the task mixes angular and linear components and no task
    weight is set, so the condition number (and isotropy) depend on the unit of length.
    ``None`` when that is not the case."""
    labels = tuple(task_labels or ())
    if task_weight is not None:
        return None
    if any(lab in _ANGULAR for lab in labels) and any(lab in _LINEAR for lab in labels):
        return ("the task mixes angular (rad/s) and linear (m/s) components without a task "
                "weight: its condition number and isotropy depend on the unit of length "
                "(metres here); set a characteristic length (characteristic_length= in "
                "Python, --characteristic-length on the command line) or task_scale=")
    return None
