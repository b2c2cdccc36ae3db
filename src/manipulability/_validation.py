"""Input checks and read-only copies shared by the whole library.

* ``check_*`` helpers convert with :func:`numpy.asarray` and raise
  :class:`~manipulability.errors.InputError` with a message that names the
  argument, what was expected and what arrived. Geometric checks of spatial
  quantities (rotations, transforms) live beside their algebra in
  :mod:`manipulability.spatial` (:func:`~manipulability.spatial.check_rotation`).
* :func:`readonly` is the one way to store an array in an immutable result: a
  C-contiguous copy with ``write=False`` (:func:`readonly_float` converts to float
  on the way).
* The tolerances of geometric input checks are named here, once. They are input
  validation ("is this a rotation matrix?", "do these two points coincide?"), not
  rank decisions: every rank decision goes through
  :func:`manipulability.linalg.decide_rank` and its ``rtol``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from .errors import InputError

FloatArray = NDArray[np.float64]

# ----------------------------------------------------------------------------
# Tolerances of geometric input checks (not rank decisions)
# ----------------------------------------------------------------------------

#: Largest accepted entry of ``|RᵀR - I|`` of a rotation matrix (and of the
#: deviation of a transform's last row from ``[0, 0, 0, 1]``). ``1e-9`` accepts
#: rotations computed in floating point or written with 10 significant digits.
ROTATION_ATOL = 1e-9
#: Tolerance on unit vectors and unit screw axes: ``| |ω| - 1 |`` or ``| |v| - 1 |``.
UNIT_ATOL = 1e-9
#: Largest pitch ``|ω · v|`` (relative to ``max(1, |v|)``) of a zero-pitch
#: (revolute) screw.
PITCH_ATOL = 1e-9
#: Two points (or a vector and zero) closer than this, relative to the size of the
#: geometry, coincide: anchors of two legs, a tangent parallel to a normal,
#: collinear platform joints (relative to the squared size for areas).
COINCIDENT_RTOL = 1e-12
#: A leg shorter than this, relative to the size of the geometry, has length zero
#: (its two joints coincide): such a pose is rejected.
ZERO_LENGTH_RTOL = 1e-9
#: An axis or normal of a mechanism description shorter than this (absolute, in the
#: units it is written in) has length zero and is rejected; any longer one is
#: normalised (exactly, even near the float limits).
ZERO_AXIS_ATOL = 1e-12
#: Two unit axes whose cross product is shorter than this are parallel (the two axes
#: of a universal joint must not be).
PARALLEL_ATOL = 1e-9
#: Largest out-of-plane (``z``) component of the unit normal of a planar contact.
PLANAR_NORMAL_ATOL = 1e-12
#: A body of a mechanism declared planar moves out of the plane when a joint twist on
#: its path has a ``wx``, ``wy`` or ``vz`` component above this, relative to
#: ``max(1, largest twist component)``.
PLANAR_MOTION_RTOL = 1e-9


def readonly(a: ArrayLike, dtype: DTypeLike | None = None) -> NDArray[Any]:
    """A C-contiguous read-only copy of ``a`` (dtype kept unless ``dtype`` is given).

    The copy never shares memory with ``a``, so neither the caller's array nor the
    stored one can change the other.
    """
    out = np.array(a, dtype=dtype, order="C", copy=True)
    out.setflags(write=False)
    return out


def readonly_float(a: ArrayLike) -> FloatArray:
    """:func:`readonly` converting to float: ``readonly(a, dtype=float)``."""
    return readonly(a, dtype=np.float64)


def _describe_shape(shape: tuple[int, ...]) -> str:
    return "(" + ", ".join(str(s) for s in shape) + (",)" if len(shape) == 1 else ")")


def _short(v: Any, limit: int = 60) -> str:
    """``repr(v)``, shortened in the middle (a 400-digit integer, a long list)."""
    text = repr(v)
    if isinstance(v, int) and not isinstance(v, bool) and len(text) > limit:
        return f"an integer of {len(text.lstrip('-'))} digits ({text[:8]}…)"
    return text if len(text) <= limit else text[:limit - 21] + "…" + text[-20:]


def _first_unconvertible(x: Any) -> tuple[tuple[int, ...], Any] | None:
    """Index and value of the first entry of a nested list/tuple that is not a real
    number a float can hold (``None`` when there is none or ``x`` is not a sequence)."""
    if isinstance(x, (list, tuple)):
        for i, v in enumerate(x):
            found = _first_unconvertible(v)
            if found is not None:
                return (i, *found[0]), found[1]
        return None
    if isinstance(x, (str, bytes)) or x is None:
        return (), x
    try:
        float(x)
    except (TypeError, ValueError, OverflowError):
        return (), x
    return None


def _where(index: Sequence[int], labels: Sequence[str] | None) -> str:
    """``[0, 2]``, with the label of the last index when ``labels`` are given:
    ``[2] (q3)``."""
    text = "[" + ", ".join(str(int(i)) for i in index) + "]"
    if labels is not None and len(index) and 0 <= int(index[-1]) < len(labels):
        text += f" ({labels[int(index[-1])]})"
    return text


def check_finite_array(x: ArrayLike, name: str, *,
                       labels: Sequence[str] | None = None) -> FloatArray:
    """Convert ``x`` to a float array and reject NaN or infinite entries.

    The error names the first bad entry: its index, the label of its last index
    when ``labels`` (one per entry of the last axis) are given, and its value.
    """
    try:
        arr = np.asarray(x, dtype=float)
    except (OverflowError, TypeError, ValueError) as exc:
        found = _first_unconvertible(x)
        if found is not None and found[0]:
            index, value = found
            if isinstance(exc, OverflowError):
                raise InputError(f"{name} must contain only finite numbers; an integer is too "
                                 f"large for a float: {_short(value)} at index "
                                 f"{_where(index, labels)}") from None
            raise InputError(f"{name} must be an array of real numbers; found {_short(value)} "
                             f"at index {_where(index, labels)}") from None
        if isinstance(exc, OverflowError):
            raise InputError(f"{name} must contain only finite numbers; an integer is too "
                             "large for a float") from None
        raise InputError(f"{name} must be an array of real numbers; got "
                         f"{type(x).__name__}") from None
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(
            f"{name} must contain only finite numbers; found {arr[tuple(bad)]} at index "
            f"{_where(bad, labels)}"
        )
    return arr


def check_matrix_stack(x: ArrayLike, name: str, *, rows: int | None = None,
                       cols: int | None = None) -> FloatArray:
    """A finite float array of shape ``(*batch, rows, cols)``."""
    arr = check_finite_array(x, name)
    if arr.ndim < 2:
        raise InputError(
            f"{name} must have shape (*batch, rows, cols) with at least 2 dimensions; "
            f"got shape {_describe_shape(arr.shape)}"
        )
    if rows is not None and arr.shape[-2] != rows:
        raise InputError(
            f"{name} must have {rows} rows (shape (*batch, {rows}, n)); "
            f"got shape {_describe_shape(arr.shape)}"
        )
    if cols is not None and arr.shape[-1] != cols:
        raise InputError(
            f"{name} must have {cols} columns (shape (*batch, m, {cols})); "
            f"got shape {_describe_shape(arr.shape)}"
        )
    return arr


def check_vector(x: ArrayLike, name: str, *, size: int | None = None,
                 labels: Sequence[str] | None = None, single: bool = False) -> FloatArray:
    """A finite float array of shape ``(*batch, size)`` (``(size,)`` when ``single``).

    ``labels`` (one per component, e.g. coordinate names) are named in the errors:
    the expected components, and the label of a bad entry beside its index.
    """
    arr = check_finite_array(x, name, labels=labels)
    per = "" if labels is None else f" (one per coordinate: {', '.join(labels)})"
    if single and arr.ndim != 1:
        want = "n" if size is None else str(size)
        raise InputError(f"{name} must be one vector of shape ({want},){per}, not a batch; "
                         f"got shape {_describe_shape(arr.shape)}")
    if arr.ndim < 1:
        if size is not None:
            raise InputError(f"{name} must have shape (*batch, {size}){per}; got shape () "
                             "(a scalar)")
        raise InputError(f"{name} must be a vector of shape (*batch, n){per}; got a scalar")
    if size is not None and arr.shape[-1] != size:
        raise InputError(
            f"{name} must have shape (*batch, {size}){per}; got shape "
            f"{_describe_shape(arr.shape)}"
        )
    return arr


def check_active(active: Any, n: int, name: str = "active") -> NDArray[np.intp]:
    """Normalise ``active`` (indices in any order, or a boolean mask) to sorted indices.

    Returns the active indices in the order the user gave them (which fixes the
    order of the active rates and torques in every result).
    """
    try:
        arr = np.asarray(active)
    except Exception as exc:  # pragma: no cover - numpy accepts nearly anything
        raise InputError(f"{name} must be a sequence of joint indices or a boolean mask") from exc
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise InputError(
                f"{name} as a boolean mask must have shape ({n},), one entry per joint; "
                f"got shape {_describe_shape(arr.shape)}"
            )
        return np.flatnonzero(arr).astype(np.intp)
    if arr.ndim != 1:
        raise InputError(
            f"{name} must be a 1-D sequence of joint indices or a boolean mask of shape ({n},); "
            f"got shape {_describe_shape(arr.shape)}"
        )
    if arr.size == 0:
        return np.zeros(0, dtype=np.intp)
    if not np.issubdtype(arr.dtype, np.integer):
        if np.issubdtype(arr.dtype, np.floating) and np.all(arr == np.round(arr)):
            arr = arr.astype(np.intp)
        else:
            raise InputError(f"{name} must hold integer joint indices; got dtype {arr.dtype}")
    idx = arr.astype(np.intp)
    out_of_range = idx[(idx < 0) | (idx >= n)]
    if out_of_range.size:
        raise InputError(
            f"{name} index {int(out_of_range[0])} is out of range; expected indices in 0..{n - 1} "
            f"for {n} joints"
        )
    uniq, counts = np.unique(idx, return_counts=True)
    if np.any(counts > 1):
        raise InputError(f"{name} index {int(uniq[counts > 1][0])} is repeated; each joint at most once")
    return idx


def check_spd(w: ArrayLike | None, size: int, name: str) -> FloatArray | None:
    """A symmetric positive-definite ``(size, size)`` weight, a positive vector taken as its
    diagonal, or ``None``. Returns the matrix (or ``None``)."""
    if w is None:
        return None
    arr = check_finite_array(w, name)
    if arr.ndim == 1:
        if arr.shape != (size,):
            raise InputError(
                f"{name} as a diagonal must have shape ({size},); got shape {_describe_shape(arr.shape)}"
            )
        arr = np.diag(arr)
    if arr.shape != (size, size):
        raise InputError(
            f"{name} must be a symmetric positive-definite matrix of shape ({size}, {size}); "
            f"got shape {_describe_shape(arr.shape)}"
        )
    scale = max(float(np.max(np.abs(arr))), np.finfo(float).tiny)
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * scale):
        raise InputError(f"{name} must be symmetric; it differs from its transpose by "
                         f"{float(np.max(np.abs(arr - arr.T))):.3g}")
    eig_min = float(np.linalg.eigvalsh(arr).min()) if size else 1.0
    if eig_min <= 0.0:
        raise InputError(f"{name} must be positive definite; its smallest eigenvalue is {eig_min:.3g}")
    return 0.5 * (arr + arr.T)


def check_positive(value: Any, name: str, *, integer: bool = False) -> float:
    """A finite positive number (a whole number when ``integer``)."""
    kind = "a positive integer" if integer else "a positive number"
    if isinstance(value, (str, bytes)) or value is None:
        raise InputError(f"{name} must be {kind}; got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be {kind}; got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0 or (integer and v != int(v)):
        raise InputError(f"{name} must be {kind}; got {value!r}")
    return v


def check_rtol(rtol: float | None, default: float, name: str = "rtol") -> float:
    """A relative tolerance in [0, 1)."""
    if rtol is None:
        return default
    try:
        val = float(rtol)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a number; got {type(rtol).__name__}") from exc
    if not np.isfinite(val) or val < 0.0 or val >= 1.0:
        raise InputError(f"{name} must be a finite number in [0, 1); got {val}")
    return val


def check_labels(labels: Sequence[str] | None, size: int, name: str) -> tuple[str, ...] | None:
    """Optional component labels, one string per component."""
    if labels is None:
        return None
    out = tuple(str(s) for s in labels)
    if len(out) != size:
        raise InputError(f"{name} must name each of the {size} components; got {len(out)} labels")
    return out


def check_nonnegative(value: Any, name: str) -> float:
    """A finite number ``>= 0`` (a friction coefficient, a bound)."""
    if isinstance(value, (str, bytes)) or value is None:
        raise InputError(f"{name} must be a number; got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be a number; got {type(value).__name__}") from None
    if not np.isfinite(v):
        raise InputError(f"{name} must be finite; got {v}")
    if v < 0.0:
        raise InputError(f"{name} must be non-negative; got {v}")
    return v


def check_choice(value: Any, choices: Sequence[str], what: str) -> str:
    """``value`` if it is one of ``choices``; else ``unknown <what> 'x'; expected one
    of: a, b, c``."""
    if not isinstance(value, str) or value not in choices:
        raise InputError(f"unknown {what} {value!r}; expected one of: {', '.join(choices)}")
    return value


def check_names(names: Sequence[str] | None, size: int, name: str,
                default: str) -> tuple[str, ...]:
    """``size`` distinct names (strings); ``None`` gives ``default0, default1, …``."""
    if names is None:
        return tuple(f"{default}{i}" for i in range(size))
    if isinstance(names, str):
        raise InputError(f"{name} must be a sequence of {size} strings; got the single "
                         f"string {names!r}")
    out = tuple(str(s) for s in names)
    if len(out) != size:
        raise InputError(f"{name} must give {size} names; got {len(out)}")
    if len(set(out)) != len(out):
        dup = next(s for s in out if out.count(s) > 1)
        raise InputError(f"{name} must be unique; {dup!r} appears more than once")
    return out
