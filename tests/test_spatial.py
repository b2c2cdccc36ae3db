"""Tests of manipulability.spatial: rigid transforms, adjoints, point/frame changes, exp/log.

Reference values come from independent computations: the 4x4 hat-matrix form of
twists (``T [ξ] T^{-1}``), scipy's matrix exponential, the velocity field of a rigid
body obtained by differentiating its motion, and the paper's eq. (4).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from manipulability import spatial as sp
from manipulability.errors import InputError

BATCHES = [(), (1,), (3, 2)]


def random_rotation(rng: np.random.Generator, batch: tuple[int, ...] = ()) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(*batch, 3, 3)))
    q = q * np.sign(np.diagonal(r, axis1=-2, axis2=-1))[..., None, :]
    det = np.linalg.det(q)
    q[..., :, 0] *= np.sign(det)[..., None]
    return q


def random_transform(rng: np.random.Generator, batch: tuple[int, ...] = ()) -> np.ndarray:
    return sp.make_transform(random_rotation(rng, batch), rng.normal(size=(*batch, 3)))


def hat(xi: np.ndarray) -> np.ndarray:
    """4x4 matrix of a twist [ω; v] (written out here, independent of the library)."""
    w, v = xi[..., :3], xi[..., 3:]
    out = np.zeros((*xi.shape[:-1], 4, 4))
    out[..., 0, 1], out[..., 0, 2] = -w[..., 2], w[..., 1]
    out[..., 1, 0], out[..., 1, 2] = w[..., 2], -w[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -w[..., 1], w[..., 0]
    out[..., :3, 3] = v
    return out


def vee(m: np.ndarray) -> np.ndarray:
    return np.concatenate(
        [np.stack([m[..., 2, 1], m[..., 0, 2], m[..., 1, 0]], axis=-1), m[..., :3, 3]], axis=-1
    )


# --------------------------------------------------------------------- rotations


def test_check_rotation_accepts_rotations_and_returns_them() -> None:
    rng = np.random.default_rng(0)
    r = random_rotation(rng, (4, 2))
    out = sp.check_rotation(r)
    assert out.shape == (4, 2, 3, 3)
    np.testing.assert_array_equal(out, r)


def test_check_rotation_rejects_non_orthonormal_with_deviation() -> None:
    r = 1.01 * np.eye(3)
    # |R^T R - I| = 1.01^2 - 1 = 0.0201
    with pytest.raises(InputError, match=r"orthonormal.*0\.0201"):
        sp.check_rotation(r)


def test_check_rotation_rejects_reflection() -> None:
    with pytest.raises(InputError, match=r"det R = \+1; got det R = -1.*reflection"):
        sp.check_rotation(np.diag([1.0, 1.0, -1.0]))


@pytest.mark.parametrize("bad", [np.eye(4), np.eye(3)[:2], np.ones(3)])
def test_check_rotation_rejects_bad_shapes(bad: np.ndarray) -> None:
    with pytest.raises(InputError, match=r"shape \(\*batch, 3, 3\)"):
        sp.check_rotation(bad)


def test_check_rotation_rejects_nan() -> None:
    r = np.eye(3)
    r[1, 1] = np.nan
    with pytest.raises(InputError, match="finite"):
        sp.check_rotation(r)


def test_check_transform_rejects_bad_last_row_and_bad_rotation() -> None:
    t = np.eye(4)
    t[3, 0] = 0.5
    with pytest.raises(InputError, match=r"last row \[0, 0, 0, 1\]"):
        sp.check_transform(t)
    t = np.eye(4)
    t[:3, :3] *= 2.0
    with pytest.raises(InputError, match="orthonormal"):
        sp.check_transform(t)


# --------------------------------------------------------------------- transforms


@pytest.mark.parametrize("batch", BATCHES)
def test_invert_compose_and_points(batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(1)
    a = random_transform(rng, batch)
    b = random_transform(rng, batch)
    inv = sp.invert_transform(a)
    np.testing.assert_allclose(sp.compose(a, inv), np.broadcast_to(np.eye(4), a.shape),
                               atol=1e-14)
    np.testing.assert_allclose(inv, np.linalg.inv(a), atol=1e-13)
    np.testing.assert_allclose(sp.compose(a, b), a @ b, atol=1e-14)
    np.testing.assert_allclose(sp.compose(), np.eye(4))
    p = rng.normal(size=(*batch, 3))
    ph = np.concatenate([p, np.ones((*batch, 1))], axis=-1)
    np.testing.assert_allclose(sp.transform_points(a, p), (a @ ph[..., None])[..., :3, 0],
                               atol=1e-14)


def test_make_transform_defaults_and_broadcasting() -> None:
    np.testing.assert_array_equal(sp.make_transform(), np.eye(4))
    rng = np.random.default_rng(2)
    r = random_rotation(rng)
    t = sp.make_transform(r, rng.normal(size=(5, 3)))
    assert t.shape == (5, 4, 4)
    np.testing.assert_allclose(t[:, :3, :3], np.broadcast_to(r, (5, 3, 3)))
    with pytest.raises(InputError, match="translation"):
        sp.make_transform(r, np.zeros(2))


# --------------------------------------------------------------------- adjoints


@pytest.mark.parametrize("batch", BATCHES)
def test_adjoint_matches_hat_conjugation(batch: tuple[int, ...]) -> None:
    """Ad(T) ξ == vee(T hat(ξ) T^-1), the definition of the adjoint."""
    rng = np.random.default_rng(3)
    t = random_transform(rng, batch)
    xi = rng.normal(size=(*batch, 6))
    expected = vee(t @ hat(xi) @ np.linalg.inv(t))
    got = (sp.adjoint(t) @ xi[..., None])[..., 0]
    np.testing.assert_allclose(got, expected, atol=1e-13)


def test_adjoint_is_a_homomorphism_and_wrench_adjoint_is_its_dual() -> None:
    rng = np.random.default_rng(4)
    a, b = random_transform(rng, (6,)), random_transform(rng, (6,))
    np.testing.assert_allclose(sp.adjoint(a @ b), sp.adjoint(a) @ sp.adjoint(b), atol=1e-13)
    np.testing.assert_allclose(sp.adjoint(sp.invert_transform(a)), np.linalg.inv(sp.adjoint(a)),
                               atol=1e-12)
    np.testing.assert_allclose(sp.wrench_adjoint(a),
                               np.swapaxes(np.linalg.inv(sp.adjoint(a)), -1, -2), atol=1e-12)
    # power is invariant
    v = rng.normal(size=(6, 6))
    w = rng.normal(size=(6, 6))
    p_before = np.sum(w * v, axis=-1)
    p_after = np.sum((sp.wrench_adjoint(a) @ w[..., None])[..., 0]
                     * (sp.adjoint(a) @ v[..., None])[..., 0], axis=-1)
    np.testing.assert_allclose(p_after, p_before, atol=1e-12)


# --------------------------------------------------------------------- point / frame changes


def test_shift_twist_matches_rigid_body_velocity_field() -> None:
    """A body moving as T(t) = exp(t hat(ξ)) T0: velocities of two of its points."""
    rng = np.random.default_rng(5)
    xi_origin = rng.normal(size=6)  # world twist, linear part at the world origin
    t0 = random_transform(rng)
    a_body, b_body = rng.normal(size=3), rng.normal(size=3)

    def world_point(t: float, p_body: np.ndarray) -> np.ndarray:
        tt = expm(t * hat(xi_origin)) @ t0
        return tt[:3, :3] @ p_body + tt[:3, 3]

    h = 1e-6
    va = (world_point(h, a_body) - world_point(-h, a_body)) / (2 * h)
    vb = (world_point(h, b_body) - world_point(-h, b_body)) / (2 * h)
    a, b = world_point(0.0, a_body), world_point(0.0, b_body)
    twist_a = np.concatenate([xi_origin[:3], va])
    got = sp.shift_twist(twist_a, from_point=a, to_point=b)
    np.testing.assert_allclose(got, np.concatenate([xi_origin[:3], vb]), atol=1e-8)
    # the same change of point through eq. (4): A with L = t - p, t = a (reference), p = b
    np.testing.assert_allclose(got, sp.twist_transform(a - b) @ twist_a, atol=1e-14)


@pytest.mark.parametrize("batch", BATCHES)
def test_shift_wrench_is_dual_and_matches_wrench_transform(batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(6)
    tw, wr = rng.normal(size=(*batch, 6)), rng.normal(size=(*batch, 6))
    a, b = rng.normal(size=(*batch, 3)), rng.normal(size=(*batch, 3))
    tw_b = sp.shift_twist(tw, from_point=a, to_point=b)
    wr_b = sp.shift_wrench(wr, from_point=a, to_point=b)
    np.testing.assert_allclose(np.sum(tw_b * wr_b, axis=-1), np.sum(tw * wr, axis=-1),
                               atol=1e-12)
    # wrench_transform(L) maps the wrench at p to the wrench at t with L = t - p
    np.testing.assert_allclose(wr_b, (sp.wrench_transform(b - a) @ wr[..., None])[..., 0],
                               atol=1e-13)
    # torque about b of a pure force f applied at a is (a - b) × f
    f = rng.normal(size=(*batch, 3))
    pure = np.concatenate([np.zeros((*batch, 3)), f], axis=-1)
    np.testing.assert_allclose(sp.shift_wrench(pure, from_point=a, to_point=b)[..., :3],
                               np.cross(a - b, f), atol=1e-13)


def test_shift_jacobian_is_columnwise_shift_twist() -> None:
    rng = np.random.default_rng(7)
    jac = rng.normal(size=(3, 6, 5))
    a, b = rng.normal(size=(3, 3)), rng.normal(size=3)
    got = sp.shift_jacobian(jac, from_point=a, to_point=b)
    for j in range(5):
        np.testing.assert_allclose(got[..., j],
                                   sp.shift_twist(jac[..., j], from_point=a, to_point=b),
                                   atol=1e-13)
    with pytest.raises(InputError, match="6 rows"):
        sp.shift_jacobian(np.zeros((3, 5)), from_point=a[0], to_point=b)


def test_rotate_spatial_equals_adjoint_of_pure_rotation() -> None:
    rng = np.random.default_rng(8)
    r = random_rotation(rng, (4,))
    x = rng.normal(size=(4, 6))
    ad = sp.adjoint(sp.make_transform(r))
    np.testing.assert_allclose(sp.rotate_spatial(x, r), (ad @ x[..., None])[..., 0], atol=1e-14)
    jac = rng.normal(size=(4, 6, 3))
    np.testing.assert_allclose(sp.rotate_jacobian(jac, r), ad @ jac, atol=1e-14)
    np.testing.assert_allclose(sp.rotate_spatial(jac, r, axis=-2), ad @ jac, atol=1e-14)
    # along a leading axis
    xt = np.moveaxis(x, -1, 0)  # (6, 4)
    np.testing.assert_allclose(
        sp.rotate_spatial(xt[:, 0], r[0], axis=0), (ad[0] @ xt[:, 0]), atol=1e-14
    )
    with pytest.raises(InputError, match="6 components"):
        sp.rotate_spatial(np.zeros(5), r[0])
    with pytest.raises(InputError, match="orthonormal"):
        sp.rotate_spatial(x[0], 2.0 * np.eye(3))


# --------------------------------------------------------------------- exp / log


@pytest.mark.parametrize("batch", BATCHES)
def test_exp_twist_matches_scipy_expm(batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(9)
    s = rng.normal(size=(*batch, 6))
    th = rng.normal(size=batch) * 2.0
    got = sp.exp_twist(s, th)
    assert got.shape == (*batch, 4, 4)
    flat_s, flat_t, flat_g = s.reshape(-1, 6), th.reshape(-1), got.reshape(-1, 4, 4)
    for k in range(flat_s.shape[0]):
        np.testing.assert_allclose(flat_g[k], expm(hat(flat_s[k]) * flat_t[k]), atol=1e-13)


@pytest.mark.parametrize("scale", [0.0, 1e-12, 1e-9, 1e-7, 1e-5])
def test_exp_twist_small_angles(scale: float) -> None:
    rng = np.random.default_rng(10)
    s = rng.normal(size=6)
    s[:3] *= scale
    np.testing.assert_allclose(sp.exp_twist(s), expm(hat(s)), atol=1e-15, rtol=0)


def test_exp_twist_pure_translation_and_unit_revolute() -> None:
    t = sp.exp_twist(np.array([0, 0, 0, 0.0, 0.6, 0.8]), 2.0)
    np.testing.assert_allclose(t, sp.make_transform(None, [0.0, 1.2, 1.6]), atol=1e-15)
    # revolute about z through (1, 0, 0): v = -ω × r = (0, -1, 0); a half turn maps 0 to (2,0,0)
    t = sp.exp_twist(np.array([0, 0, 1.0, 0, -1.0, 0]), np.pi)
    np.testing.assert_allclose(t[:3, 3], [2.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(t[:3, :3], sp.rotation_about([0, 0, 1.0], np.pi), atol=1e-15)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.3, 2.0, np.pi - 1e-3, np.pi - 1e-7, np.pi])
def test_log_inverts_exp(angle: float) -> None:
    rng = np.random.default_rng(11)
    w = rng.normal(size=3)
    w = w / np.linalg.norm(w) * angle
    s = np.concatenate([w, rng.normal(size=3)])
    t = sp.exp_twist(s)
    back = sp.log_transform(t)
    np.testing.assert_allclose(sp.exp_twist(back), t, atol=1e-12)
    if angle < np.pi - 1e-6:  # unique logarithm
        np.testing.assert_allclose(back, s, atol=1e-8)


def test_exp_twist_rejects_bad_input() -> None:
    with pytest.raises(InputError, match="6 components"):
        sp.exp_twist(np.zeros(5))
    with pytest.raises(InputError, match="finite"):
        sp.exp_twist(np.zeros(6), np.nan)


def test_check_rotation_names_the_first_bad_matrix_of_a_batch() -> None:
    r = np.tile(np.eye(3), (2, 3, 1, 1))
    r[1, 2] *= 1.01
    with pytest.raises(InputError, match=r"proper rotation.*at batch index \(1, 2\).*0\.0201"):
        sp.check_rotation(r)
    r = np.tile(np.eye(3), (3, 1, 1))
    r[2] = np.diag([1.0, -1.0, 1.0])
    with pytest.raises(InputError, match=r"det R = \+1; got det R = -1 at batch index \(2,\)"):
        sp.check_rotation(r)


def test_rotation_tolerance_is_the_one_documented_value() -> None:
    assert sp.ROTATION_ATOL == 1e-9
    r = sp.rotation_about([0.0, 0.0, 1.0], 0.3)
    sp.check_rotation(r + 1e-10)                 # within the tolerance
    with pytest.raises(InputError, match=r"above the tolerance 1e-09"):
        sp.check_rotation(r + 1e-8)


def test_exp_rotation_is_the_rotation_block_of_exp_twist() -> None:
    rng = np.random.default_rng(3)
    phi = rng.normal(size=(4, 3))
    phi[0] = 0.0
    phi[1] *= 1e-9
    rot = sp.exp_rotation(phi)
    for p, r in zip(phi, rot, strict=True):
        np.testing.assert_allclose(r, expm(sp.skew(p)), atol=1e-13)
    sp.check_rotation(rot)
    ang = np.linalg.norm(phi[2])
    np.testing.assert_allclose(rot[2], sp.rotation_about(phi[2], ang), atol=1e-13)


def test_nearest_rotation_projects_onto_so3() -> None:
    rng = np.random.default_rng(4)
    r = sp.exp_rotation(rng.normal(size=(5, 3)))
    drifted = r + 1e-6 * rng.normal(size=r.shape)
    out = sp.nearest_rotation(drifted)
    sp.check_rotation(out, atol=1e-14)
    np.testing.assert_allclose(out, r, atol=1e-5)
    # a reflection is mapped to a proper rotation, not to itself
    assert np.linalg.det(sp.nearest_rotation(np.diag([1.0, 1.0, -1.0]))) > 0


def test_quaternion_conversions_closed_form_and_round_trip() -> None:
    # rotation by θ about z: q = (cos θ/2, 0, 0, sin θ/2) (w first), w >= 0 chosen
    theta = 2.5
    q = sp.quaternion_from_rotation(sp.rotation_about((0, 0, 1), theta))
    np.testing.assert_allclose(q, [np.cos(theta / 2), 0, 0, np.sin(theta / 2)], atol=1e-15)
    q_last = sp.quaternion_from_rotation(sp.rotation_about((0, 0, 1), -theta), scalar_first=False)
    np.testing.assert_allclose(q_last, [0, 0, -np.sin(theta / 2), np.cos(theta / 2)], atol=1e-15)
    rng = np.random.default_rng(7)
    rots = sp.exp_rotation(rng.normal(size=(4, 2, 3)))
    for first in (True, False):
        back = sp.rotation_from_quaternion(sp.quaternion_from_rotation(rots, scalar_first=first),
                                           scalar_first=first)
        np.testing.assert_allclose(back, rots, atol=1e-14)
    np.testing.assert_allclose(sp.rotation_from_quaternion([2.0, 0, 0, 0]), np.eye(3))
    with pytest.raises(InputError, match="must not be zero"):
        sp.rotation_from_quaternion([0.0, 0, 0, 0])


def test_exp_rotation_batch_last_is_exp_rotation():
    """The batch-last Rodrigues (the general builder's kinematics) against the batch-first
    one: general, tiny (Taylor branch) and zero rotation vectors, mixed in one batch."""
    from manipulability.spatial import exp_rotation, exp_rotation_batch_last

    rng = np.random.default_rng(4)
    w = np.concatenate([rng.normal(size=(200, 3)) * 2.0, rng.normal(size=(20, 3)) * 1e-10,
                        np.zeros((1, 3))])
    got = exp_rotation_batch_last(np.ascontiguousarray(w.T)).transpose(2, 0, 1)
    np.testing.assert_allclose(got, exp_rotation(w), rtol=0, atol=4 * np.finfo(float).eps)
    big = exp_rotation_batch_last(np.ascontiguousarray(w[:200].T))      # no tiny angle
    np.testing.assert_array_equal(big, exp_rotation_batch_last(np.ascontiguousarray(w.T))[..., :200])
