"""Orderings of spatial vectors and converters between them.

``manipulability`` follows the paper: twists are ``[ω; v]`` (angular first) and
wrenches ``[τ; f]`` (torque first), so that power is ``wrench @ twist``. The same
holds for the planar case: ``[ω, v_x, v_y]`` and ``[τ, f_x, f_y]``.

Several libraries put the linear part first (``[v; ω]``): Pinocchio (``Motion``,
``getFrameJacobian``), MuJoCo (``mj_jac`` returns ``jacp`` and ``jacr``; stacked
linear-over-angular by most users) and the Robotics Toolbox for Python
(``jacob0``). Lynch & Park, Featherstone and Drake put angular first, as we do.
The converters below reorder the components of vectors, Jacobians (rows) and
weight matrices; they never change reference points or frames.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError

FloatArray = NDArray[np.float64]

Ordering = Literal["angular_first", "linear_first"]

#: The ordering used throughout this library (the paper's).
ORDERING: Ordering = "angular_first"

#: Ordering used by well-known libraries, as documented in ``docs/conventions.md``.
LIBRARY_ORDERINGS: dict[str, Ordering] = {
    "manipulability": "angular_first",
    "pinocchio": "linear_first",
    "mujoco": "linear_first",
    "roboticstoolbox": "linear_first",
    "drake": "angular_first",
    "modern_robotics": "angular_first",
    "featherstone": "angular_first",
}

__all__ = [
    "LIBRARY_ORDERINGS",
    "ORDERING",
    "from_linear_first",
    "jacobian_from_linear_first",
    "jacobian_to_linear_first",
    "permutation",
    "to_linear_first",
]


def permutation(size: int, *, source: Ordering, target: Ordering) -> NDArray[np.intp]:
    """Index array ``p`` with ``x_target = x_source[p]`` for spatial (6) or planar (3)
    vectors."""
    if size not in (3, 6):
        raise InputError(f"spatial vectors have 6 components (planar: 3); got {size}")
    for name, val in (("source", source), ("target", target)):
        if val not in ("angular_first", "linear_first"):
            raise InputError(
                f"unknown ordering {val!r} for {name}; expected one of: angular_first, linear_first"
            )
    if source == target:
        return np.arange(size)
    if size == 6:
        return np.array([3, 4, 5, 0, 1, 2])
    # planar: angular-first [w, vx, vy] <-> linear-first [vx, vy, w]
    return np.array([2, 0, 1]) if source == "linear_first" else np.array([1, 2, 0])


def _reorder(x: ArrayLike, axis: int, source: Ordering, target: Ordering) -> FloatArray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        raise InputError("expected an array with a spatial-vector axis; got a scalar")
    p = permutation(arr.shape[axis], source=source, target=target)
    return np.take(arr, p, axis=axis)


def from_linear_first(x: ArrayLike, axis: int = -1) -> FloatArray:
    """Reorder ``[v; ω]`` (or ``[f; τ]``) to this library's ``[ω; v]`` along ``axis``."""
    return _reorder(x, axis, "linear_first", "angular_first")


def to_linear_first(x: ArrayLike, axis: int = -1) -> FloatArray:
    """Reorder this library's ``[ω; v]`` (or ``[τ; f]``) to ``[v; ω]`` along ``axis``."""
    return _reorder(x, axis, "angular_first", "linear_first")


def jacobian_from_linear_first(jac: ArrayLike) -> FloatArray:
    """Reorder the rows of a Jacobian ``(*batch, 6, n)`` from linear-first (Pinocchio,
    MuJoCo, Robotics Toolbox) to angular-first. Columns are joints and stay put."""
    return from_linear_first(jac, axis=-2)


def jacobian_to_linear_first(jac: ArrayLike) -> FloatArray:
    """Reorder the rows of an angular-first Jacobian ``(*batch, 6, n)`` to linear-first."""
    return to_linear_first(jac, axis=-2)
