"""Spatial-vector algebra in the paper's convention.

Twists are ``[ω; v]`` (angular first) and wrenches ``[τ; f]`` (torque first), so
that power is ``wrench @ twist``. Planar twists are ``[ω, v_x, v_y]`` and planar
wrenches ``[τ, f_x, f_y]``. Points are rows; every function broadcasts over
leading batch dimensions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import ROTATION_ATOL, check_finite_array, check_matrix_stack, check_vector
from .errors import InputError

FloatArray = NDArray[np.float64]

__all__ = [
    "ROTATION_ATOL",
    "adjoint",
    "check_rotation",
    "check_transform",
    "compose",
    "exp_rotation",
    "exp_rotation_batch_last",
    "exp_twist",
    "invert_transform",
    "log_rotation",
    "log_transform",
    "make_transform",
    "nearest_rotation",
    "planar_twist_transform",
    "planar_wrench_transform",
    "quaternion_from_rotation",
    "right_jacobian",
    "rotate_jacobian",
    "rotate_spatial",
    "rotation_about",
    "rotation_from_quaternion",
    "shift_jacobian",
    "shift_twist",
    "shift_wrench",
    "skew",
    "transform_points",
    "twist_transform",
    "unskew",
    "wrench_adjoint",
    "wrench_transform",
]


def skew(v: ArrayLike, *, check: bool = True) -> FloatArray:
    """Cross-product matrix: ``skew(a) @ b == np.cross(a, b)``.

    Parameters
    ----------
    v : array_like, shape (*batch, 3)
    check : bool, optional
        Validate ``v`` (finite, last dimension 3; default). Inner loops on arrays
        already known to be well formed pass ``False``; non-finite entries then
        propagate.

    Returns
    -------
    ndarray, shape (*batch, 3, 3)
    """
    a = check_vector(v, "v", size=3) if check else np.asarray(v, dtype=float)
    out = np.zeros((*a.shape[:-1], 3, 3))
    x, y, z = a[..., 0], a[..., 1], a[..., 2]
    out[..., 0, 1], out[..., 0, 2] = -z, y
    out[..., 1, 0], out[..., 1, 2] = z, -x
    out[..., 2, 0], out[..., 2, 1] = -y, x
    return out


def unskew(m: ArrayLike) -> FloatArray:
    """Inverse of :func:`skew` (the antisymmetric part's axial vector)."""
    a = np.asarray(m, dtype=float)
    if a.shape[-2:] != (3, 3):
        raise InputError(f"m must have shape (*batch, 3, 3); got shape {a.shape}")
    return 0.5 * np.stack(
        [a[..., 2, 1] - a[..., 1, 2], a[..., 0, 2] - a[..., 2, 0], a[..., 1, 0] - a[..., 0, 1]],
        axis=-1,
    )


def twist_transform(lever: ArrayLike) -> FloatArray:
    """The matrix ``A`` of eq. (4): the twist at a point ``p`` from the twist at ``t``.

    ``A = [[I, 0], [skew(L), I]]`` with ``L = t - p`` the vector *from* ``p`` *to*
    the reference point ``t`` (the paper's ``L_it``, "from the i-th tip to the task
    frame"). Both twists are expressed in the same (world) frame:
    ``v_p = v_t + ω × (p - t) = v_t + L × ω``.

    Parameters
    ----------
    lever : array_like, shape (*batch, 3)
        ``L = t - p``.

    Returns
    -------
    ndarray, shape (*batch, 6, 6)
    """
    lv = check_vector(lever, "lever", size=3)
    out = np.zeros((*lv.shape[:-1], 6, 6))
    out[..., :3, :3] = np.eye(3)
    out[..., 3:, 3:] = np.eye(3)
    out[..., 3:, :3] = skew(lv)
    return out


def wrench_transform(lever: ArrayLike) -> FloatArray:
    """The dual of :func:`twist_transform`: ``A.T`` maps a wrench applied at ``p`` to
    the equivalent wrench at ``t`` (eq. 17, ``f_T = A^T f``), with ``L = t - p``."""
    return np.swapaxes(twist_transform(lever), -1, -2)


def planar_twist_transform(lever: ArrayLike) -> FloatArray:
    """Planar counterpart of :func:`twist_transform` for twists ``[ω, v_x, v_y]``.

    ``v_p = v_t + ω ẑ × (p - t)`` with ``L = t - p``, i.e.
    ``A = [[1, 0, 0], [L_y, 1, 0], [-L_x, 0, 1]]``.

    Parameters
    ----------
    lever : array_like, shape (*batch, 2)
    """
    lv = check_vector(lever, "lever", size=2)
    out = np.zeros((*lv.shape[:-1], 3, 3))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = 1.0
    out[..., 1, 0] = lv[..., 1]
    out[..., 2, 0] = -lv[..., 0]
    return out


def planar_wrench_transform(lever: ArrayLike) -> FloatArray:
    """Dual of :func:`planar_twist_transform` (wrench at ``p`` → wrench at ``t``)."""
    return np.swapaxes(planar_twist_transform(lever), -1, -2)


def rotation_about(axis: ArrayLike, angle: ArrayLike) -> FloatArray:
    """Rotation matrix of ``angle`` radians about ``axis`` (Rodrigues' formula).

    Parameters
    ----------
    axis : array_like, shape (*batch, 3)
        Need not be unit length; must not be zero.
    angle : array_like, shape (*batch,)

    Returns
    -------
    ndarray, shape (*batch, 3, 3)
    """
    ax = check_vector(axis, "axis", size=3)
    norm = np.linalg.norm(ax, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise InputError("axis must not have zero length; got the zero vector")
    k = skew(ax / norm)
    th = check_finite_array(angle, "angle")[..., None, None]
    return np.eye(3) + np.sin(th) * k + (1.0 - np.cos(th)) * (k @ k)


def nearest_rotation(matrix: ArrayLike) -> FloatArray:
    """The proper rotation nearest to ``matrix`` in the Frobenius norm (``U Vᵀ`` of its
    SVD, with the sign that makes ``det = +1``): re-orthonormalises a rotation that
    has drifted through many products.

    Parameters
    ----------
    matrix : array_like, shape (*batch, 3, 3)

    Returns
    -------
    ndarray, shape (*batch, 3, 3)
    """
    m = check_matrix_stack(matrix, "matrix", rows=3, cols=3)
    u, _, vt = np.linalg.svd(m)
    sign = np.sign(np.linalg.det(u @ vt))
    u[..., :, -1] *= np.where(sign == 0.0, 1.0, sign)[..., None]
    out: FloatArray = u @ vt
    return out


# ---------------------------------------------------------------------------
# Rigid transforms
# ---------------------------------------------------------------------------

def _batch_index(bad: np.ndarray) -> str:
    """`` at batch index (i, j)`` of the first true entry of ``bad`` (empty unbatched)."""
    if bad.ndim == 0:
        return ""
    return f" at batch index {tuple(int(i) for i in np.argwhere(bad)[0])}"


def check_rotation(rotation: ArrayLike, name: str = "rotation", *,
                   atol: float = ROTATION_ATOL) -> FloatArray:
    """Validate a stack of rotation matrices.

    Parameters
    ----------
    rotation : array_like, shape (*batch, 3, 3)
    name : str
        Argument name used in error messages.
    atol : float, optional
        Largest accepted entry of ``|R^T R - I|`` (default
        :data:`ROTATION_ATOL` ``= 1e-9``, the library's one rotation tolerance).
        Within it ``|det R| = 1`` to about ``3 atol``, so only the sign of the
        determinant is checked further.

    Returns
    -------
    ndarray, shape (*batch, 3, 3)
        The rotations as a float array (not re-orthonormalised).

    Raises
    ------
    InputError
        If the shape is not ``(*batch, 3, 3)``, an entry is not finite, a matrix is not
        orthonormal, or a matrix is a reflection (``det R = -1``). The message gives
        the deviation found and, for a batch, the index of the first bad matrix.
    """
    r = check_finite_array(rotation, name)
    if r.ndim < 2 or r.shape[-2:] != (3, 3):
        raise InputError(f"{name} must have shape (*batch, 3, 3); got shape {r.shape}")
    if r.ndim >= 3 and r.size and _clearly_rotations(r, atol):
        return r
    dev = np.abs(np.swapaxes(r, -1, -2) @ r - np.eye(3)).max(axis=(-2, -1), initial=0.0)
    if np.any(dev > atol):
        bad = dev > atol
        worst = float(np.max(dev))
        raise InputError(
            f"{name} must be a proper rotation matrix, orthonormal (R^T R = I)"
            f"{_batch_index(bad)}; the largest entry of |R^T R - I| is {worst:.3g}, above "
            f"the tolerance {atol:.3g}"
        )
    # An orthonormal matrix has det = ±1; a negative determinant is a reflection.
    det = np.linalg.det(r) if r.size else np.ones(r.shape[:-2])
    if np.any(det < 0.0):
        bad = det < 0.0
        raise InputError(
            f"{name} must be a proper rotation matrix with det R = +1; got det R = "
            f"{float(np.min(det)):.6g}{_batch_index(bad)} (a reflection)"
        )
    return r


def _clearly_rotations(r: FloatArray, atol: float) -> bool:
    """Whether a batch (*batch, 3, 3) is clearly proper rotations, batch last (no
    per-matrix products): every entry of ``|RᵀR − I|`` below ``atol`` by a margin far
    above rounding and ``det R`` near +1. ``False`` sends the batch to the exact checks,
    which decide and name the first bad matrix."""
    f = np.ascontiguousarray(r.reshape(-1, 9).T)
    col = (f[0::3], f[1::3], f[2::3])                     # the columns of R, (3, n) each
    dev = 0.0
    for a in range(3):
        for b in range(a, 3):
            d = np.einsum("in,in->n", col[a], col[b])
            if a == b:
                d -= 1.0
            dev = max(dev, float(np.abs(d).max()))
    det_min = float(np.einsum("in,in->n", col[0], np.cross(col[1], col[2], axis=0)).min())
    return dev <= 0.999 * atol and det_min > 0.5


def check_transform(transform: ArrayLike, name: str = "transform", *,
                    atol: float = ROTATION_ATOL) -> FloatArray:
    """Validate a stack of homogeneous rigid transforms.

    Parameters
    ----------
    transform : array_like, shape (*batch, 4, 4)
        ``[[R, p], [0, 0, 0, 1]]`` with ``R`` a rotation.
    name : str
        Argument name used in error messages.
    atol : float, optional
        Tolerance on the rotation block (see :func:`check_rotation`) and on the last row.

    Returns
    -------
    ndarray, shape (*batch, 4, 4)

    Raises
    ------
    InputError
        Wrong shape, non-finite entries, a last row other than ``[0, 0, 0, 1]`` or a
        rotation block that is not a proper rotation.
    """
    t = check_finite_array(transform, name)
    if t.ndim < 2 or t.shape[-2:] != (4, 4):
        raise InputError(f"{name} must have shape (*batch, 4, 4); got shape {t.shape}")
    row_dev = np.abs(t[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0]))
    if row_dev.size and float(np.max(row_dev)) > atol:
        raise InputError(
            f"{name} must have last row [0, 0, 0, 1]; it deviates by {float(np.max(row_dev)):.3g}"
        )
    check_rotation(t[..., :3, :3], f"the rotation block of {name}", atol=atol)
    return t


def make_transform(rotation: ArrayLike | None = None,
                   translation: ArrayLike | None = None) -> FloatArray:
    """Homogeneous transform ``[[R, p], [0, 1]]``.

    Parameters
    ----------
    rotation : array_like, shape (*batch, 3, 3), optional
        Defaults to the identity. Checked with :func:`check_rotation`.
    translation : array_like, shape (*batch, 3), optional
        Defaults to zero.

    Returns
    -------
    ndarray, shape (*batch, 4, 4)
        ``rotation`` and ``translation`` batch dimensions broadcast.
    """
    r = np.eye(3) if rotation is None else check_rotation(rotation)
    p = np.zeros(3) if translation is None else check_vector(translation, "translation", size=3)
    batch = np.broadcast_shapes(r.shape[:-2], p.shape[:-1])
    out = np.zeros((*batch, 4, 4))
    out[..., :3, :3] = r
    out[..., :3, 3] = p
    out[..., 3, 3] = 1.0
    return out


def invert_transform(transform: ArrayLike) -> FloatArray:
    """Inverse of rigid transforms: ``[[R^T, -R^T p], [0, 1]]``.

    Parameters
    ----------
    transform : array_like, shape (*batch, 4, 4)

    Returns
    -------
    ndarray, shape (*batch, 4, 4)
    """
    t = check_transform(transform)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out = np.zeros(t.shape)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -(rt @ t[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def compose(*transforms: ArrayLike) -> FloatArray:
    """Product ``T_1 @ T_2 @ ... @ T_k`` of rigid transforms (batch dims broadcast).

    ``compose(T_a_b, T_b_c)`` is ``T_a_c``. With no arguments, the identity.

    Returns
    -------
    ndarray, shape (*batch, 4, 4)
    """
    out: FloatArray = np.eye(4)
    for i, t in enumerate(transforms):
        out = out @ check_transform(t, f"transforms[{i}]")
    return out


def transform_points(transform: ArrayLike, points: ArrayLike) -> FloatArray:
    """Apply rigid transforms to points (rows): ``R p + t``.

    Parameters
    ----------
    transform : array_like, shape (*batch, 4, 4)
    points : array_like, shape (*batch, 3)

    Returns
    -------
    ndarray, shape (*batch, 3)
    """
    t = check_transform(transform)
    p = check_vector(points, "points", size=3)
    return (t[..., :3, :3] @ p[..., None])[..., 0] + t[..., :3, 3]


# ---------------------------------------------------------------------------
# Adjoints, changes of reference point and of frame
# ---------------------------------------------------------------------------


def adjoint(transform: ArrayLike) -> FloatArray:
    """Adjoint of a rigid transform acting on twists ``[ω; v]``.

    For ``T = T_a_b`` (pose of frame ``b`` in frame ``a``, rotation ``R``, origin ``p``),
    ``Ad(T) = [[R, 0], [skew(p) R, R]]`` maps a twist expressed in ``b`` axes with its
    linear part at ``b``'s origin to the same twist expressed in ``a`` axes with its
    linear part at ``a``'s origin.

    Parameters
    ----------
    transform : array_like, shape (*batch, 4, 4)

    Returns
    -------
    ndarray, shape (*batch, 6, 6)
    """
    t = check_transform(transform)
    r = t[..., :3, :3]
    out = np.zeros((*t.shape[:-2], 6, 6))
    out[..., :3, :3] = r
    out[..., 3:, 3:] = r
    out[..., 3:, :3] = skew(t[..., :3, 3]) @ r
    return out


def wrench_adjoint(transform: ArrayLike) -> FloatArray:
    """Dual of :func:`adjoint` acting on wrenches ``[τ; f]``: ``Ad(T)^{-T}``.

    For ``T = T_a_b``, ``[[R, skew(p) R], [0, R]]`` maps a wrench expressed in ``b``
    axes with its torque about ``b``'s origin to the same wrench in ``a`` axes with its
    torque about ``a``'s origin. Power is preserved:
    ``(wrench_adjoint(T) @ w) @ (adjoint(T) @ v) == w @ v``.

    Parameters
    ----------
    transform : array_like, shape (*batch, 4, 4)

    Returns
    -------
    ndarray, shape (*batch, 6, 6)
    """
    t = check_transform(transform)
    r = t[..., :3, :3]
    out = np.zeros((*t.shape[:-2], 6, 6))
    out[..., :3, :3] = r
    out[..., 3:, 3:] = r
    out[..., :3, 3:] = skew(t[..., :3, 3]) @ r
    return out


def _spatial_axis_first(x: ArrayLike, name: str, axis: int) -> FloatArray:
    arr = check_finite_array(x, name)
    if arr.ndim < 1 or arr.shape[axis] != 6:
        raise InputError(
            f"{name} must have 6 components [angular; linear] along axis {axis}; "
            f"got shape {arr.shape}"
        )
    return np.moveaxis(arr, axis, -1)


def shift_twist(twist: ArrayLike, *, from_point: ArrayLike, to_point: ArrayLike) -> FloatArray:
    """Move the reference point of twists ``[ω; v]`` (same axes before and after).

    ``v_to = v_from + ω × (to_point - from_point)``; ``ω`` is unchanged. Equivalent to
    ``twist_transform(from_point - to_point) @ twist``.

    Parameters
    ----------
    twist : array_like, shape (*batch, 6)
    from_point, to_point : array_like, shape (*batch, 3)
        Coordinates in the axes the twist is expressed in.

    Returns
    -------
    ndarray, shape (*batch, 6)
    """
    tw = _spatial_axis_first(twist, "twist", -1)
    a = check_vector(from_point, "from_point", size=3)
    b = check_vector(to_point, "to_point", size=3)
    w = tw[..., :3]
    v = tw[..., 3:] + np.cross(w, b - a)
    return np.concatenate(np.broadcast_arrays(w, v), axis=-1)


def shift_wrench(wrench: ArrayLike, *, from_point: ArrayLike, to_point: ArrayLike) -> FloatArray:
    """Move the reference point of wrenches ``[τ; f]`` (same axes before and after).

    ``τ_to = τ_from + (from_point - to_point) × f``; ``f`` is unchanged, so that
    ``shift_wrench(w) @ shift_twist(v) == w @ v``.

    Parameters
    ----------
    wrench : array_like, shape (*batch, 6)
    from_point, to_point : array_like, shape (*batch, 3)

    Returns
    -------
    ndarray, shape (*batch, 6)
    """
    wr = _spatial_axis_first(wrench, "wrench", -1)
    a = check_vector(from_point, "from_point", size=3)
    b = check_vector(to_point, "to_point", size=3)
    f = wr[..., 3:]
    tau = wr[..., :3] + np.cross(a - b, f)
    return np.concatenate(np.broadcast_arrays(tau, f), axis=-1)


def shift_jacobian(jacobian: ArrayLike, *, from_point: ArrayLike,
                   to_point: ArrayLike) -> FloatArray:
    """Move the reference point of a twist Jacobian ``(*batch, 6, n)`` (rows ``[ω; v]``).

    Every column is a twist; see :func:`shift_twist`.

    Parameters
    ----------
    jacobian : array_like, shape (*batch, 6, n)
    from_point, to_point : array_like, shape (*batch, 3)

    Returns
    -------
    ndarray, shape (*batch, 6, n)
    """
    jac = check_matrix_stack(jacobian, "jacobian", rows=6)
    a = check_vector(from_point, "from_point", size=3)
    b = check_vector(to_point, "to_point", size=3)
    # v_to = v_from + ω × d = v_from - d × ω  (columnwise)
    d = b - a
    lin = jac[..., 3:, :] - skew(d) @ jac[..., :3, :]
    ang, lin = np.broadcast_arrays(jac[..., :3, :], lin)
    return np.concatenate([ang, lin], axis=-2)


def rotate_spatial(x: ArrayLike, rotation: ArrayLike, *, axis: int = -1) -> FloatArray:
    """Re-express twists or wrenches in other axes: ``[R ω; R v]`` (or ``[R τ; R f]``).

    Only the axes change; the reference point stays the same physical point. With
    ``R = R_a_b`` a vector expressed in ``b`` axes becomes expressed in ``a`` axes;
    use ``R.T`` (``np.swapaxes(R, -1, -2)``) for the opposite direction.

    Parameters
    ----------
    x : array_like, shape (..., 6, ...)
        Spatial vectors along ``axis``; use ``axis=-2`` for the rows of a Jacobian
        ``(*batch, 6, n)``.
    rotation : array_like, shape (*batch, 3, 3)
    axis : int, optional
        The axis of ``x`` holding the 6 components.

    Returns
    -------
    ndarray
        Same layout as ``x`` (batch dimensions broadcast).
    """
    r = check_rotation(rotation)
    arr = check_finite_array(x, "x")
    if arr.ndim < 1 or not -arr.ndim <= axis < arr.ndim or arr.shape[axis] != 6:
        raise InputError(
            f"x must have 6 components [angular; linear] along axis {axis}; got shape {arr.shape}"
        )
    if axis in (-2, arr.ndim - 2) and arr.ndim >= 2:
        top = r @ arr[..., :3, :]
        bot = r @ arr[..., 3:, :]
        return np.concatenate([top, bot], axis=-2)
    v = np.moveaxis(arr, axis, -1)
    top = (r @ v[..., :3, None])[..., 0]
    bot = (r @ v[..., 3:, None])[..., 0]
    out = np.concatenate([top, bot], axis=-1)
    return np.moveaxis(out, -1, axis)


def rotate_jacobian(jacobian: ArrayLike, rotation: ArrayLike) -> FloatArray:
    """Re-express the rows ``[ω; v]`` of a Jacobian ``(*batch, 6, n)`` in other axes.

    ``rotate_spatial(jacobian, rotation, axis=-2)``; see :func:`rotate_spatial`.
    """
    check_matrix_stack(jacobian, "jacobian", rows=6)
    return rotate_spatial(jacobian, rotation, axis=-2)


# ---------------------------------------------------------------------------
# Exponential map (product of exponentials)
# ---------------------------------------------------------------------------


def exp_twist(screw: ArrayLike, theta: ArrayLike | None = None, *,
              check: bool = True) -> FloatArray:
    """Matrix exponential ``exp([S] θ)`` of twists ``S = [ω; v]`` on SE(3).

    For a unit screw axis (``|ω| = 1``, or ``ω = 0`` and ``|v| = 1``) and joint value
    ``θ`` this is the rigid motion of the product-of-exponentials formula (Lynch & Park,
    eq. 3.88). ``ω`` need not be unit: the exponential of the twist ``S θ`` is computed
    for any ``S`` (Rodrigues' formula with the angle ``|ω| θ``).

    Parameters
    ----------
    screw : array_like, shape (*batch, 6)
    theta : array_like, shape (*batch,), optional
        Defaults to 1 (the exponential of ``screw`` itself).
    check : bool, optional
        Validate the input (default); see :func:`skew`.

    Returns
    -------
    ndarray, shape (*batch, 4, 4)
    """
    s = (_spatial_axis_first(screw, "screw", -1) if check
         else np.asarray(screw, dtype=float))
    if theta is not None:
        th = check_finite_array(theta, "theta") if check else np.asarray(theta, dtype=float)
        s = s * th[..., None]
    w = s[..., :3]
    v = s[..., 3:]
    ang = np.linalg.norm(w, axis=-1)
    # Coefficients of skew(w) and skew(w)^2 (unnormalised w), in forms free of
    # cancellation, with Taylor series where the closed form would cancel.
    tiny = ang < 1e-8
    small = ang < 0.05
    safe = np.where(tiny, 1.0, ang)
    a2 = ang * ang
    c1 = np.where(tiny, 1.0 - a2 / 6.0, np.sin(safe) / safe)                      # sin/θ
    half = np.sin(0.5 * safe) / safe
    c2 = np.where(tiny, 0.5 - a2 / 24.0, 2.0 * half * half)                       # (1-cos)/θ²
    c3 = np.where(small,
                  1.0 / 6.0 - a2 / 120.0 + a2 * a2 / 5040.0 - a2 * a2 * a2 / 362880.0,
                  (safe - np.sin(safe)) / (safe * safe * safe))                     # (θ-sin)/θ³
    k = skew(w, check=False)
    k2 = k @ k
    eye = np.eye(3)
    rot = eye + c1[..., None, None] * k + c2[..., None, None] * k2
    g = eye + c2[..., None, None] * k + c3[..., None, None] * k2
    out = np.zeros((*s.shape[:-1], 4, 4))
    out[..., :3, :3] = rot
    out[..., :3, 3] = (g @ v[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def log_transform(transform: ArrayLike, *, check: bool = True) -> FloatArray:
    """Matrix logarithm of rigid transforms: the twist ``S`` with ``exp_twist(S) == T``.

    Returns the twist with rotation angle ``|ω|`` in ``[0, π]``. Near ``π`` the axis
    is recovered from the symmetric part of ``R``; the result is accurate but the
    logarithm is not unique at exactly ``π``.

    Parameters
    ----------
    transform : array_like, shape (*batch, 4, 4)
    check : bool, optional
        Validate ``transform`` with :func:`check_transform` (default). Inner loops on
        transforms already known to be rigid pass ``False``.

    Returns
    -------
    ndarray, shape (*batch, 6)
        ``[ω; v]``.
    """
    t = check_transform(transform) if check else np.asarray(transform, dtype=float)
    r = t[..., :3, :3]
    p = t[..., :3, 3]
    w, ang = _log_so3(r)
    a2 = ang * ang
    small = ang < 0.05
    safe = np.where(small, 1.0, ang)
    # G^{-1} = I - K/2 + coef K², K = skew(w) (unnormalised),
    # coef = (1 - (θ/2) cot(θ/2)) / θ²
    coef = np.where(small, 1.0 / 12.0 + a2 / 720.0 + a2 * a2 / 30240.0,
                    (1.0 - 0.5 * safe / np.tan(0.5 * safe)) / (safe * safe))
    k = skew(w, check=False)
    ginv = np.eye(3) - 0.5 * k + coef[..., None, None] * (k @ k)
    v = (ginv @ p[..., None])[..., 0]
    return np.concatenate([w, v], axis=-1)


def _log_so3(r: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Rotation vectors (angle in ``[0, π]``) and angles of rotations ``r``."""
    cos = np.clip((np.trace(r, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    axial = unskew(r)  # sin(θ) * unit axis, accurate to machine precision absolutely
    sin = np.linalg.norm(axial, axis=-1)
    ang = np.arctan2(sin, cos)
    tiny = ang < 1e-8
    near_pi = ang > np.pi - 1e-2
    safe_sin = np.where(sin < 1e-300, 1.0, sin)
    w = np.where(tiny[..., None], axial, axial * (ang / safe_sin)[..., None])
    if np.any(near_pi):
        # R + R^T - 2 cos θ I = 2 (1 - cos θ) u u^T: the axis from the symmetric part,
        # its sign from the antisymmetric part.
        sym = 0.5 * (r + np.swapaxes(r, -1, -2)) - cos[..., None, None] * np.eye(3)
        sym = sym / np.maximum(1.0 - cos, 1e-300)[..., None, None]
        col = np.argmax(np.diagonal(sym, axis1=-2, axis2=-1), axis=-1)
        u = np.take_along_axis(sym, col[..., None, None].repeat(3, axis=-2), axis=-1)[..., 0]
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
        sgn = np.where(np.sum(u * axial, axis=-1) < 0, -1.0, 1.0)
        w = np.where(near_pi[..., None], u * (sgn * ang)[..., None], w)
    return w, ang


def log_rotation(rotation: ArrayLike, *, check: bool = True) -> FloatArray:
    """Rotation vectors (exponential coordinates) of rotation matrices, angle in ``[0, π]``.

    The rotation part of :func:`log_transform`: ``exp_rotation(log_rotation(R)) == R``.

    Parameters
    ----------
    rotation : array_like, shape (*batch, 3, 3)
    check : bool, optional
        Validate ``rotation`` with :func:`check_rotation` (default); inner loops on
        rotations already known to be proper pass ``False``.

    Returns
    -------
    ndarray, shape (*batch, 3)
    """
    r = check_rotation(rotation) if check else np.asarray(rotation, dtype=float)
    return _log_so3(r)[0]


def exp_rotation(rotvec: ArrayLike, *, check: bool = True) -> FloatArray:
    """Rotation matrices ``exp(skew(φ))`` of rotation vectors ``φ`` (Rodrigues' formula).

    The rotation block of :func:`exp_twist` of ``[φ; 0]`` (the same coefficients),
    without forming the 4×4 transform.

    Parameters
    ----------
    rotvec : array_like, shape (*batch, 3)
    check : bool, optional
        Validate ``rotvec`` (default); see :func:`skew`.

    Returns
    -------
    ndarray, shape (*batch, 3, 3)
    """
    w = check_vector(rotvec, "rotvec", size=3) if check else np.asarray(rotvec, dtype=float)
    ang = np.linalg.norm(w, axis=-1)
    c1, c2 = _rodrigues(ang, ang * ang)
    k = skew(w, check=False)
    return np.eye(3) + c1[..., None, None] * k + c2[..., None, None] * (k @ k)


def _rodrigues(ang: FloatArray, a2: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The coefficients ``sin θ / θ`` and ``(1 − cos θ) / θ²`` of ``skew(φ)`` and
    ``skew(φ)²`` in ``exp(skew(φ))`` (``ang = θ = ‖φ‖``, ``a2 = θ²``), free of
    cancellation, by their Taylor series below 1e-8."""
    tiny = ang < 1e-8
    if not np.any(tiny):            # the same values without the series branch
        half = np.sin(0.5 * ang) / ang
        return np.sin(ang) / ang, 2.0 * half * half
    safe = np.where(tiny, 1.0, ang)
    half = np.sin(0.5 * safe) / safe
    return (np.where(tiny, 1.0 - a2 / 6.0, np.sin(safe) / safe),
            np.where(tiny, 0.5 - a2 / 24.0, 2.0 * half * half))


def exp_rotation_batch_last(rotvec: FloatArray) -> FloatArray:
    """:func:`exp_rotation` of rotation vectors stored batch last, ``(3, C)`` →
    ``(3, 3, C)`` (no validation): the same coefficients, ``skew(φ)²`` written out
    entry by entry, each one vector operation over the batch."""
    x, y, z = rotvec
    xx, yy, zz = x * x, y * y, z * z
    a2 = xx + yy + zz
    c1, c2 = _rodrigues(np.sqrt(a2), a2)
    out = np.empty((3, 3, rotvec.shape[1]))
    out[0, 0] = 1.0 - c2 * (yy + zz)
    out[1, 1] = 1.0 - c2 * (xx + zz)
    out[2, 2] = 1.0 - c2 * (xx + yy)
    cx, cy, cz = c1 * x, c1 * y, c1 * z
    sxy, sxz, syz = c2 * (x * y), c2 * (x * z), c2 * (y * z)
    out[0, 1] = sxy - cz
    out[1, 0] = sxy + cz
    out[0, 2] = sxz + cy
    out[2, 0] = sxz - cy
    out[1, 2] = syz - cx
    out[2, 1] = syz + cx
    return out


def right_jacobian(twist: ArrayLike, *, check: bool = True) -> FloatArray:
    """Right Jacobian of the SE(3) exponential, closed form: ``exp(ξ)⁻¹ d exp(ξ) = J_r(ξ) dξ``.

    ``J_r(ξ) = Σ_k (−ad_ξ)^k / (k+1)!`` for twists ``ξ = [ω; v]``, with
    ``ad_ξ = [[skew(ω), 0], [skew(v), skew(ω)]]``. In closed form
    ``J_r(ξ) = J_l(−ξ)``, ``J_l = [[J, 0], [Q, J]]`` with ``J`` the left Jacobian of
    SO(3) and ``Q`` Barfoot's coupling block (*State Estimation for Robotics*,
    eq. 7.86), evaluated by Taylor series at small angles.

    Parameters
    ----------
    twist : array_like, shape (*batch, 6)
    check : bool, optional
        Validate ``twist`` (default); see :func:`skew`.

    Returns
    -------
    ndarray, shape (*batch, 6, 6)
    """
    s = -(_spatial_axis_first(twist, "twist", -1) if check else np.asarray(twist, dtype=float))
    w, v = s[..., :3], s[..., 3:]
    th = np.linalg.norm(w, axis=-1)
    t2 = th * th
    small = th < 0.2
    sf = np.where(small, 1.0, th)
    sin, cos = np.sin(sf), np.cos(sf)
    # Series to θ⁸: the first omitted term is below 1e-17 of the leading one at θ < 0.2.
    c_a = np.where(small, 0.5 - t2 / 24.0 + t2 * t2 / 720.0 - t2 ** 3 / 40320.0
                   + t2 ** 4 / 3628800.0, (1.0 - cos) / sf ** 2)              # (1-cos)/θ²
    c_b = np.where(small, 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 - t2 ** 3 / 362880.0
                   + t2 ** 4 / 39916800.0, (sf - sin) / sf ** 3)              # (θ-sin)/θ³
    c_c = np.where(small, 1.0 / 24.0 - t2 / 720.0 + t2 * t2 / 40320.0 - t2 ** 3 / 3628800.0
                   + t2 ** 4 / 479001600.0,
                   (sf * sf + 2.0 * cos - 2.0) / (2.0 * sf ** 4))
    c_d = np.where(small, 1.0 / 120.0 - t2 / 2520.0 + t2 * t2 / 120960.0
                   - t2 ** 3 / 9979200.0 + t2 ** 4 / 1245404160.0,
                   (2.0 * sf - 3.0 * sin + sf * cos) / (2.0 * sf ** 5))
    kw = skew(w, check=False)
    kv = skew(v, check=False)
    kw2 = kw @ kw
    wv = kw @ kv
    vw = kv @ kw
    wvw = wv @ kw
    jl = np.eye(3) + c_a[..., None, None] * kw + c_b[..., None, None] * kw2
    q = (0.5 * kv + c_b[..., None, None] * (wv + vw + wvw)
         + c_c[..., None, None] * (kw @ wv + vw @ kw - 3.0 * wvw)
         + c_d[..., None, None] * (wvw @ kw + kw @ wvw))
    out = np.zeros((*s.shape[:-1], 6, 6))
    out[..., :3, :3] = jl
    out[..., 3:, 3:] = jl
    out[..., 3:, :3] = q
    return out


def quaternion_from_rotation(rotation: ArrayLike, *, scalar_first: bool = True) -> FloatArray:
    """Unit quaternions of rotation matrices (SciPy's ``Rotation``), with ``w >= 0``.

    Parameters
    ----------
    rotation : array_like, shape (*batch, 3, 3)
    scalar_first : bool
        ``(w, x, y, z)`` (MuJoCo's order, default) or ``(x, y, z, w)`` (Pinocchio's,
        SciPy's).

    Returns
    -------
    ndarray, shape (*batch, 4)
    """
    from scipy.spatial.transform import Rotation

    r = check_rotation(rotation)
    q = Rotation.from_matrix(r.reshape(-1, 3, 3)).as_quat().reshape(*r.shape[:-2], 4)
    q = np.where(q[..., 3:] < 0.0, -q, q)            # one of ±q: the one with w >= 0
    return np.asarray(q[..., [3, 0, 1, 2]] if scalar_first else q, dtype=np.float64)


def rotation_from_quaternion(quaternion: ArrayLike, *, scalar_first: bool = True) -> FloatArray:
    """Rotation matrices of quaternions (normalised first; SciPy's ``Rotation``).

    Parameters
    ----------
    quaternion : array_like, shape (*batch, 4)
        ``(w, x, y, z)`` when ``scalar_first`` (default), else ``(x, y, z, w)``.

    Returns
    -------
    ndarray, shape (*batch, 3, 3)

    Raises
    ------
    InputError
        A zero quaternion.
    """
    from scipy.spatial.transform import Rotation

    q = check_vector(quaternion, "quaternion", size=4)
    if np.any(np.linalg.norm(q, axis=-1) == 0.0):
        raise InputError("quaternion must not be zero")
    xyzw = q[..., [1, 2, 3, 0]] if scalar_first else q
    out = Rotation.from_quat(xyzw.reshape(-1, 4)).as_matrix()
    return np.asarray(out.reshape(*q.shape[:-1], 3, 3), dtype=np.float64)
