"""The planar 3-RPR platform (eqs. 33–36, Figs. 6–8)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space

import manipulability as mp
from manipulability.errors import InputError, ModelError
from manipulability.mechanisms.planar_platform import (
    FIG7_PASSIVE_MOTION,
    Planar3RPR,
    fig6_configurations,
    fig7_configuration,
    fig8_configurations,
)

K = mp.SingularityKind


@pytest.mark.parametrize("config", fig6_configurations(), ids=lambda c: c.name)
def test_physical_model_rates_from_twist_satisfy_constraints(config) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(0)
    mech, pos, ang = config.mechanism, config.position, config.angle
    jac = config.jacobians(task="twist")
    assert jac.J_C.shape == (6, 9) and jac.J_T.shape == (3, 9)
    for _ in range(5):
        tw = rng.normal(size=3)
        q = mech.joint_rates_from_twist(pos, ang, tw)
        np.testing.assert_allclose(jac.J_C @ q, 0.0, atol=1e-13)
        np.testing.assert_allclose(jac.J_T @ q, tw, atol=1e-13)


@pytest.mark.parametrize("config", fig6_configurations(), ids=lambda c: c.name)
def test_fig6_configurations_are_stable_and_match_closed_form(config) -> None:  # type: ignore[no-untyped-def]
    mech, pos, ang = config.mechanism, config.position, config.angle
    closed = np.linalg.inv(mech.inverse_jacobian(pos, ang))      # [ω, vx, vy] per unit ḋ
    twist = config.jacobians(task="twist").analyze()
    trans = config.jacobians().analyze()
    assert twist.kinds == frozenset() and trans.kinds == frozenset()
    np.testing.assert_allclose(twist.jbar, closed, atol=1e-10)
    np.testing.assert_allclose(trans.jbar, closed[1:], atol=1e-10)
    np.testing.assert_allclose(trans.velocity_ellipsoid.lengths,
                               np.linalg.svd(closed[1:], compute_uv=False), rtol=1e-10)
    assert np.all(np.isfinite(trans.velocity_ellipsoid.lengths))
    assert np.all(trans.velocity_ellipsoid.lengths > 0)


def test_inverse_jacobian_matches_finite_differences() -> None:
    rng = np.random.default_rng(1)
    config = fig6_configurations()[1]
    mech, pos, ang = config.mechanism, config.position, config.angle
    tw = rng.normal(size=3)
    h = 1e-6
    fd = (mech.inverse_kinematics(pos + h * tw[1:], ang + h * tw[0]).lengths
          - mech.inverse_kinematics(pos - h * tw[1:], ang - h * tw[0]).lengths) / (2 * h)
    np.testing.assert_allclose(mech.inverse_jacobian(pos, ang) @ tw, fd, atol=1e-8)
    np.testing.assert_allclose(mech.joint_rates_from_twist(pos, ang, tw)[:3], fd, atol=1e-8)
    # leg angle rates too
    fd_th = (mech.inverse_kinematics(pos + h * tw[1:], ang + h * tw[0]).angles
             - mech.inverse_kinematics(pos - h * tw[1:], ang - h * tw[0]).angles) / (2 * h)
    np.testing.assert_allclose(mech.joint_rates_from_twist(pos, ang, tw)[[3, 5, 7]], fd_th,
                               atol=1e-8)


def test_as_printed_model_freezes_platform_rotation() -> None:
    """Eq. (34) as printed: zero orientation rows of A_i^(c) force θ̇_i + φ̇_i = 0."""
    config = fig6_configurations()[1]
    mech, pos, ang = config.mechanism, config.position, config.angle
    printed = config.jacobians(model="as_printed")
    assert printed.J_C.shape == (7, 9)
    rotating = mech.joint_rates_from_twist(pos, ang, [1.0, 0.0, 0.0])
    translating = mech.joint_rates_from_twist(pos, ang, [0.0, 0.3, -0.2])
    assert np.linalg.norm(printed.J_C @ rotating) > 0.1       # rotation forbidden
    np.testing.assert_allclose(printed.J_C @ translating, 0.0, atol=1e-13)
    np.testing.assert_allclose(printed.J_T @ translating, [0.3, -0.2], atol=1e-13)
    res = printed.analyze()
    # 3 actuators for 2 translational freedoms: only compatible leg rates are feasible
    assert res.is_over_actuated and not res.is_unstable
    # its ellipse differs from the physical model's
    phys = config.jacobians().analyze()
    assert not np.allclose(res.velocity_ellipsoid.lengths, phys.velocity_ellipsoid.lengths,
                           rtol=1e-3)
    with pytest.raises(InputError, match="no platform rotation"):
        config.jacobians(model="as_printed", task="twist")


def test_fig7_is_unstable_with_the_papers_passive_motion_as_witness() -> None:
    config = fig7_configuration()
    jac = config.jacobians()
    res = jac.analyze()
    assert res.is_unstable and not res.is_unmanipulable
    assert K.UNSTABLE in res.kinds
    assert res.velocity_ellipsoid.lengths[0] == np.inf
    np.testing.assert_allclose(np.abs(res.unstable_directions[:, 0]), [1.0, 0.0], atol=1e-12)
    # the paper's witness θ̇1 = θ̇2 = −θ̇3 = 1 (φ̇ = −θ̇, ḋ = 0): allowed by the constraints,
    # uses only passive joints, and moves the task point purely horizontally
    np.testing.assert_allclose(jac.J_C @ FIG7_PASSIVE_MOTION, 0.0, atol=1e-14)
    np.testing.assert_allclose(jac.J_T @ FIG7_PASSIVE_MOTION, [-1.0, 0.0], atol=1e-14)
    # it is the only passive motion: N(J_Cp) is spanned by it
    n = null_space(jac.J_C[:, 3:])
    assert n.shape == (6, 1)
    w = FIG7_PASSIVE_MOTION[3:] / np.linalg.norm(FIG7_PASSIVE_MOTION[3:])
    assert abs(float(n[:, 0] @ w)) == pytest.approx(1.0, abs=1e-12)
    # force view: an x force at the task point cannot be resisted
    st = res.statics([1.0, 0.0])
    np.testing.assert_allclose(st.unresisted, [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(res.statics([0.0, 1.0]).unresisted, [0.0, 0.0], atol=1e-12)


def test_fig7_geometry_is_as_documented() -> None:
    legs = Planar3RPR.fig7().inverse_kinematics(fig7_configuration().position, 0.0)
    np.testing.assert_allclose(legs.lengths, [1.0, 1.0, 1.0], atol=1e-14)
    np.testing.assert_allclose(legs.angles, [np.pi / 2, np.pi / 2, -np.pi / 2], atol=1e-14)


def test_fig8_ellipse_grows_without_bound_in_x() -> None:
    offsets = [0.4, 0.2, 0.1, 0.05, 0.02, 0.01, 0.001]
    maxima, dirs = [], []
    for config in fig8_configurations(offsets):
        res = config.jacobians().analyze()
        assert not res.is_unstable and not res.is_unmanipulable
        e = res.velocity_ellipsoid
        maxima.append(float(e.max_length))
        dirs.append(abs(float(np.asarray(e.axes)[0, 0])))
    assert np.all(np.diff(maxima) > 0)           # monotone growth
    assert np.all(np.diff(dirs) > 0)
    assert dirs[-1] > 1 - 1e-6                  # the long axis turns into x
    # it grows like 1/δ: δ · σ_max settles to a constant
    scaled = np.array(offsets) * np.array(maxima)
    assert abs(scaled[-1] - scaled[-2]) < 1e-3 * scaled[-1]
    assert maxima[-1] > 500


def test_symmetric_centred_pose_rotation_is_unstable_only_for_the_twist_task() -> None:
    """Radial legs meet at the centre: the platform can spin about it with legs locked.
    The translation of the centre is unaffected, so for the paper's task (the centre's
    linear velocity) the spin is a passive internal motion, not an unstable direction."""
    mech = Planar3RPR.symmetric(base_radius=2.0, platform_radius=0.6)
    twist = mech.constrained_jacobians([0.0, 0.0], 0.0, task="twist").analyze()
    assert twist.is_unstable
    np.testing.assert_allclose(np.abs(twist.unstable_directions[:, 0]), [1, 0, 0], atol=1e-12)
    trans = mech.constrained_jacobians([0.0, 0.0], 0.0).analyze()
    assert not trans.is_unstable and trans.has_passive_internal_motion


def test_batched_jacobians() -> None:
    mech = Planar3RPR.fig7()
    pos = np.stack([np.linspace(0.05, 0.3, 6), np.full(6, 3.5 / 3)], -1).reshape(3, 2, 2)
    jac = mech.constrained_jacobians(pos, np.zeros((3, 2)))
    assert jac.J_C.shape == (3, 2, 6, 9) and jac.J_T.shape == (3, 2, 2, 9)
    one = mech.constrained_jacobians(pos[1, 0], 0.0)
    np.testing.assert_allclose(jac.J_C[1, 0], one.J_C, atol=1e-15)
    np.testing.assert_allclose(jac.J_T[1, 0], one.J_T, atol=1e-15)


def test_bad_input() -> None:
    with pytest.raises(InputError, match=r"shape \(3, 2\)"):
        Planar3RPR(np.zeros((3, 3)), np.eye(3)[:, :2])
    with pytest.raises(ModelError, match="collinear"):
        Planar3RPR(np.eye(3)[:, :2], np.array([[0.0, 0], [1, 0], [2, 0]]))
    mech = Planar3RPR.fig7()
    with pytest.raises(InputError, match="leg 0 length"):
        mech.inverse_kinematics(mech.base_points[0] - mech.platform_points[0], 0.0)
    with pytest.raises(InputError, match="unknown model"):
        mech.constrained_jacobians([0, 1], 0.0, model="paper")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="unknown task"):
        mech.constrained_jacobians([0, 1], 0.0, task="pose")  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", ["a", None, -1.0])
def test_symmetric_3rpr_radius_errors(bad):
    with pytest.raises(ModelError, match="base_radius must be a positive number"):
        Planar3RPR.symmetric(base_radius=bad, platform_radius=0.5)


def test_planar_twist_labels_are_wz_vx_vy() -> None:
    conf = fig6_configurations()[0]
    assert conf.jacobians(task="twist").task_labels == ("wz", "vx", "vy")
    assert conf.jacobians().task_labels == ("vx", "vy")
    e = conf.jacobians(task="twist").analyze().velocity_ellipsoid
    assert e.labels == ("wz", "vx", "vy")
