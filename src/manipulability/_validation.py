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
    """:func:`readonly` converting to float: ``readonly(a, dtype=float)`` (a complex
    array is refused, never stripped of its imaginary part)."""
    if np.iscomplexobj(a):
        raise InputError(f"expected real numbers; got a complex array (dtype "
                         f"{np.asarray(a).dtype})")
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


#: Largest accepted magnitude of an entry of a numeric input. The analysis forms
#: sums and products of entries; within ``1e300`` it has headroom below the float
#: maximum (about ``1.8e308``), where ``2 * x`` already overflows. Inputs beyond it are
#: refused (rescale the units) rather than answered with overflowed numbers.
MAX_ABS_ENTRY = 1e300
#: Largest number of entries of one numeric input (``2**31``, 16 GiB as float64): a
#: larger array (``np.broadcast_to`` of 10¹² configurations) cannot be checked, let
#: alone analysed, and is refused with its size rather than with a ``MemoryError``.
MAX_ARRAY_ENTRIES = 2**31
#: Smallest accepted largest entry of a non-zero matrix (``1e-300``): a matrix all of
#: whose entries are smaller (subnormal numbers, which carry fewer digits) is refused
#: rather than analysed in the range where quotients overflow.
MIN_MATRIX_SCALE = 1e-300

_REAL_KINDS = "biuf"
_FLOAT_MAX = float(np.finfo(np.float64).max)


def _describe_value(v: Any) -> str:
    """A short description of a value for messages (never its whole repr)."""
    if v is None:
        return "None"
    if isinstance(v, (str, bytes)):
        text = repr(v)
        return f"the string {text[:40] + '…' if len(text) > 40 else text}"
    if isinstance(v, (bool, np.bool_, int, float, np.integer, np.floating)):
        return repr(v.item() if isinstance(v, np.generic) else v)
    return f"an object of type {type(v).__name__}"


def _entries(shape: tuple[int, ...]) -> int:
    out = 1
    for s in shape:
        out *= int(s)
    return out


def _check_size(shape: tuple[int, ...], name: str) -> None:
    size = _entries(shape)
    if size > MAX_ARRAY_ENTRIES:
        raise InputError(
            f"{name} is too large: shape {_describe_shape(shape)} has {size:.3g} entries "
            f"({8 * size / 2**30:.3g} GiB as float64), more than the {MAX_ARRAY_ENTRIES:.3g} "
            "this library checks and analyses at once; split the batch into chunks "
            "(manipulability.sweep.evaluate does)")


def check_array_size(shape: tuple[int, ...], name: str) -> None:
    """Refuse an array of ``shape`` with more than :data:`MAX_ARRAY_ENTRIES` entries
    (e.g. the broadcast of two batches that are each small enough), saying how large
    it is, before anything of that size is allocated."""
    _check_size(tuple(int(s) for s in shape), name)


def _object_to_float(arr: NDArray[Any], x: Any, name: str) -> FloatArray:
    """An object array from nested lists: convert when every entry is a real number."""
    if isinstance(x, np.ndarray):
        raise InputError(f"{name} must be an array of real numbers; got an array of dtype "
                         "object (convert it to float first)")
    flat = arr.reshape(-1)
    for k, v in enumerate(flat):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer,
                                                                  np.floating)):
            where = "[" + ", ".join(str(int(i)) for i in np.unravel_index(k, arr.shape)) + "]"
            raise InputError(f"{name} must be an array of real numbers; got dtype object with "
                             f"{_describe_value(v)} at index {where}")
    try:
        return np.asarray(arr, dtype=float)
    except OverflowError as exc:
        raise InputError(f"{name} must contain only finite numbers; an integer is too large "
                         "for a float") from exc


def check_finite_array(x: ArrayLike, name: str, *,
                       labels: Sequence[str] | None = None,
                       max_abs: float = MAX_ABS_ENTRY) -> FloatArray:
    """Convert ``x`` to a float array; reject anything that is not honestly real numbers.

    The error names the first bad entry: its index, the label of its last index when
    ``labels`` (one per entry of the last axis) are given, and its value. ``max_abs``
    raises the bound for inputs that are only ever normalised (directions: any finite
    magnitude is honest there).

    Refused, with a message that names ``name`` and what arrived: ``None``, strings,
    complex, masked, object (other than nested lists of real numbers), datetime and
    structured arrays; NaN or infinite entries; entries beyond :data:`MAX_ABS_ENTRY`;
    arrays of more than :data:`MAX_ARRAY_ENTRIES` entries.
    """
    if type(x) is np.ndarray and x.dtype.kind in _REAL_KINDS and x.dtype.itemsize <= 8:
        _check_size(x.shape, name)      # the common case, kept cheap for inner loops
        arr = np.asarray(x, dtype=float)
    else:
        arr = _to_float(x, name, labels)
    # one pass for NaN, infinities and entries too large (NaN fails every comparison)
    try:
        ok = bool((np.abs(arr) <= min(max_abs, _FLOAT_MAX)).all())   # inf never passes
    except MemoryError:
        raise InputError(f"{name} is too large to check (shape {_describe_shape(arr.shape)})") \
            from None
    if not ok:
        finite = np.isfinite(arr)
        if not finite.all():
            bad = np.argwhere(~finite)[0]
            raise InputError(f"{name} must contain only finite numbers; found "
                             f"{arr[tuple(bad)]} at index {_where(bad, labels)}")
        bad = np.argwhere(np.abs(arr) > max_abs)[0]
        where = _where(bad, labels)
        raise InputError(
            f"{name} has an entry too large to compute with: {arr[tuple(bad)]:.3g} at index "
            f"{where}; entries must be at most {max_abs:.0e} in magnitude (express the "
            "input in other units)")
    return arr


def _kind_of(v: Any) -> str:
    """What a non-real entry is, for messages: ``complex``, ``str (dtype <U1)``, ``dict``."""
    if isinstance(v, (str, bytes)):
        return f"{type(v).__name__}, dtype {np.asarray(v).dtype}"
    return "complex" if isinstance(v, complex) else type(v).__name__


def _to_float(x: Any, name: str, labels: Sequence[str] | None = None) -> FloatArray:
    """Anything but a plain real ndarray, converted to float or refused."""
    if isinstance(x, (list, tuple)):
        found = _first_unconvertible(x)
        if found is not None and found[0]:
            index, value = found
            try:
                float(value)
            except OverflowError:
                raise InputError(f"{name} must contain only finite numbers; an integer is too "
                                 f"large for a float: {_short(value)} at index "
                                 f"{_where(index, labels)}") from None
            except (TypeError, ValueError):
                pass
            kind = "" if value is None else f" ({_kind_of(value)})"
            raise InputError(f"{name} must be an array of real numbers; found {_short(value)}"
                             f"{kind} at index {_where(index, labels)}") from None
    if x is None:
        raise InputError(f"{name} must be an array of real numbers; got None")
    if isinstance(x, np.ma.MaskedArray):
        raise InputError(f"{name} must be a plain array of real numbers; got a masked array "
                         f"(dtype {x.dtype}); fill or drop the masked entries first "
                         "(numpy.ma.filled)")
    if isinstance(x, (str, bytes)):
        raise InputError(f"{name} must be an array of real numbers; got {_describe_value(x)}")
    shape = getattr(x, "shape", None)
    if isinstance(shape, tuple) and all(isinstance(s, (int, np.integer)) for s in shape):
        _check_size(tuple(int(s) for s in shape), name)   # before anything is allocated
    try:
        arr = np.asarray(x)
    except MemoryError:
        raise InputError(f"{name} is too large to convert to an array") from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of real numbers; got {type(x).__name__} "
                         f"({_one_line(str(exc))[:80]})") from None
    _check_size(arr.shape, name)
    kind = arr.dtype.kind
    if kind == "O":
        if arr.ndim == 0:
            raise InputError(f"{name} must be an array of real numbers; got "
                             f"{_describe_value(arr.item())}")
        return _object_to_float(arr, x, name)
    if kind == "c":
        raise InputError(f"{name} must be real; got a complex array (dtype {arr.dtype}); pass "
                         "the real part explicitly if that is what is meant")
    if kind not in _REAL_KINDS:
        raise InputError(f"{name} must be an array of real numbers; got dtype {arr.dtype}")
    try:
        with np.errstate(over="raise"):
            return np.asarray(arr, dtype=float)
    except FloatingPointError:
        raise InputError(f"{name} must contain only finite numbers; an entry is too large "
                         f"for a float (dtype {arr.dtype})") from None
    except MemoryError:
        raise InputError(f"{name} is too large to convert to float "
                         f"(shape {_describe_shape(arr.shape)})") from None


def _one_line(text: str) -> str:
    return " ".join(text.split())


#: Matrices per pass of :func:`check_matrix_stack` on a stack (a few MB at most)
CHECK_CHUNK = 256


def _stack_tops(x: Any, name: str, copy: FloatArray | None = None) -> FloatArray | None:
    """The largest magnitude of each matrix of a float64 stack ``(*batch, r, c)``
    (``batch`` not empty, C-contiguous), chunk by chunk, where every one is at most
    :data:`MAX_ABS_ENTRY`; ``None`` for anything else (the general checks then run).
    ``copy``: an array of ``x``'s shape to copy ``x`` into on the way (each chunk is
    then checked in the cache, where it was just written)."""
    if not _plain_stack(x):
        return None
    _check_size(x.shape, name)
    r, c = x.shape[-2:]
    flat = x.reshape(-1, r, c)
    dest = None if copy is None else copy.reshape(-1, r, c)
    count = flat.shape[0]
    tops = np.empty(count)
    buf = np.empty((min(count, CHECK_CHUNK), r, c))
    for s in range(0, count, CHECK_CHUNK):
        e = min(count, s + CHECK_CHUNK)
        part = buf[:e - s]
        src = flat[s:e]
        if dest is not None:
            dest[s:e] = src
            src = dest[s:e]
        np.abs(src, out=part)
        np.max(part, axis=(-2, -1), out=tops[s:e])     # NaN where an entry is NaN
    if not bool((tops <= min(MAX_ABS_ENTRY, _FLOAT_MAX)).all()):
        return None
    return tops.reshape(x.shape[:-2])


def _plain_stack(x: Any) -> bool:
    return bool(type(x) is np.ndarray and x.dtype == np.float64 and x.ndim >= 3 and x.size
                and x.flags.c_contiguous)


def check_matrix_stack(x: ArrayLike, name: str, *, rows: int | None = None,
                       cols: int | None = None, copy: bool = False) -> FloatArray:
    """A finite float array of shape ``(*batch, rows, cols)`` (``copy``: always a fresh
    array, never ``x`` itself).

    A stack of float64 matrices is checked in one pass, :data:`CHECK_CHUNK` matrices at
    a time (each matrix's largest magnitude, which is NaN or infinite exactly where an
    entry is): no temporary of the batch's size, and the copy, where one is asked for,
    made in the same pass. Anything else, and any stack that fails, takes
    :func:`check_finite_array`, whose message names the bad entry."""
    fresh = None
    if copy and _plain_stack(x):
        _check_size(np.shape(x), name)          # before anything is allocated
        fresh = np.empty(np.shape(x))
    tops = _stack_tops(x, name, fresh)
    if tops is None:
        arr = check_finite_array(x, name)
        # (an ndarray subclass, a memory map say, comes back as a view of its memory)
        if copy and (arr is x or (isinstance(x, np.ndarray) and np.may_share_memory(arr, x))):
            arr = np.array(arr)
    else:
        arr = np.asarray(x) if fresh is None else fresh
    if arr.ndim < 2:
        raise InputError(
            f"{name} must have shape (*batch, rows, cols) with at least 2 dimensions; "
            f"got shape {_describe_shape(arr.shape)}"
        )
    if arr.size:
        top = tops if tops is not None else np.max(np.abs(arr), axis=(-2, -1))
        tiny = (top > 0.0) & (top < MIN_MATRIX_SCALE)
        if np.any(tiny):
            where = tuple(int(i) for i in np.argwhere(np.atleast_1d(tiny))[0]) \
                if arr.ndim > 2 else ()
            at = f" (batch index {list(where)})" if where else ""
            raise InputError(
                f"{name} is too small to compute with{at}: its largest entry is "
                f"{float(np.atleast_1d(top)[np.atleast_1d(tiny)][0]):.3g}, below "
                f"{MIN_MATRIX_SCALE:.0e} (express it in other units)")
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
                 labels: Sequence[str] | None = None, single: bool = False,
                 max_abs: float = MAX_ABS_ENTRY) -> FloatArray:
    """A finite float array of shape ``(*batch, size)`` (``(size,)`` when ``single``).

    ``labels`` (one per component, e.g. coordinate names) are named in the errors:
    the expected components, and the label of a bad entry beside its index.
    """
    arr = check_finite_array(x, name, labels=labels, max_abs=max_abs)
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
    """Normalise ``active`` (indices in any order, or a boolean mask) to indices.

    Returns the active indices in the order the user gave them (which fixes the
    order of the active rates and torques in every result). Refused, naming the
    value: a mask mixed with indices (``[True, 2]``), indices that are not whole
    numbers (``1.5``, ``inf``, ``nan``), strings, ``None``, complex or object arrays.
    """
    expected = f"a sequence of joint indices or a boolean mask of shape ({n},)"
    if active is None or isinstance(active, (str, bytes)):
        raise InputError(f"{name} must be {expected}; got {_describe_value(active)}")
    if isinstance(active, np.ma.MaskedArray):
        raise InputError(f"{name} must be {expected}; got a masked array")
    if isinstance(active, (list, tuple)):
        kinds = {isinstance(v, (bool, np.bool_)) for v in active}
        if len(kinds) > 1:
            first = next(v for v in active if isinstance(v, (bool, np.bool_)))
            raise InputError(f"{name} mixes booleans and indices (e.g. {_describe_value(first)} "
                             f"beside integers); give {expected}, not both")
    try:
        arr = np.asarray(active)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be {expected}; got {type(active).__name__}") from exc
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise InputError(
                f"{name} as a boolean mask must have shape ({n},), one entry per joint; "
                f"got shape {_describe_shape(arr.shape)}"
            )
        return np.flatnonzero(arr).astype(np.intp)
    if arr.ndim == 0:
        raise InputError(f"{name} must be {expected}; got the scalar "
                         f"{_describe_value(arr.item())} (write [{arr.item()!r}] for one joint)")
    if arr.ndim != 1:
        raise InputError(
            f"{name} must be a 1-D sequence of joint indices or a boolean mask of shape ({n},); "
            f"got shape {_describe_shape(arr.shape)}"
        )
    if arr.size == 0:
        return np.zeros(0, dtype=np.intp)
    if arr.dtype.kind == "O":
        for v in arr:
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer, float,
                                                                      np.floating)):
                raise InputError(f"{name} must hold integer joint indices; got "
                                 f"{_describe_value(v)}")
            if isinstance(v, (int, np.integer)) and not 0 <= int(v) < n:
                raise InputError(f"{name} index {int(v)} is out of range; expected indices in "
                                 f"0..{n - 1} for {n} joints")
        arr = np.array([float(v) for v in arr])
    if arr.dtype.kind not in "iuf":
        raise InputError(f"{name} must hold integer joint indices; got dtype {arr.dtype}")
    if arr.dtype.kind == "f":
        whole = np.isfinite(arr) & (arr == np.round(arr))
        if not whole.all():
            bad = arr[~whole][0]
            raise InputError(f"{name} must hold integer joint indices; got {float(bad)!r}")
        out_of_range = arr[(arr < 0) | (arr >= n)]
        if out_of_range.size:
            raise InputError(
                f"{name} index {float(out_of_range[0]):g} is out of range; expected indices in "
                f"0..{n - 1} for {n} joints")
    elif arr.dtype.kind == "u":
        big = arr[arr >= n]
        if big.size:
            raise InputError(f"{name} index {int(big[0])} is out of range; expected indices in "
                             f"0..{n - 1} for {n} joints")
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
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
        raise InputError(f"{name} must be {kind}; got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be {kind}; got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0 or (integer and v != int(v)):
        raise InputError(f"{name} must be {kind}; got {value!r}")
    return v


def check_rtol(rtol: float | None, default: float, name: str = "rtol") -> float:
    """A relative tolerance in [0, 1): a real number (not a string, a boolean or an array)."""
    if rtol is None:
        return default
    if isinstance(rtol, np.ndarray) and rtol.ndim == 0:
        rtol = rtol.item()
    if isinstance(rtol, (bool, np.bool_)) or not isinstance(rtol, (int, float, np.integer,
                                                                   np.floating)):
        raise InputError(f"{name} must be a number in [0, 1); got {_describe_value(rtol)}")
    try:
        val = float(rtol)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InputError(f"{name} must be a number; got {type(rtol).__name__}") from exc
    if not np.isfinite(val) or val < 0.0 or val >= 1.0:
        raise InputError(f"{name} must be a finite number in [0, 1); got {val}")
    return val


def check_labels(labels: Sequence[str] | None, size: int, name: str) -> tuple[str, ...] | None:
    """Optional component labels: a sequence of ``size`` strings (not one string)."""
    if labels is None:
        return None
    if isinstance(labels, (str, bytes)):
        raise InputError(f"{name} must be a sequence of {size} strings, one per component; "
                         f"got the single string {_describe_value(labels)[11:]}")
    try:
        items = list(labels)
    except TypeError:
        raise InputError(f"{name} must be a sequence of {size} strings; got "
                         f"{_describe_value(labels)}") from None
    for k, s in enumerate(items):
        if not isinstance(s, str):
            raise InputError(f"{name} must be strings; entry {k} is {_describe_value(s)}")
    out = tuple(str(s) for s in items)
    if len(out) != size:
        raise InputError(f"{name} must name each of the {size} components; got {len(out)} labels")
    return out


def check_nonnegative(value: Any, name: str) -> float:
    """A finite number ``>= 0`` (a friction coefficient, a bound)."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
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
