"""Gough–Stewart platforms: kinematics, the 42-rate formulation (eqs. 8–11, 37),
closed-form agreement, singular poses and the Section IV-C cases."""

from __future__ import annotations

import numpy as np
import pytest

import manipulability as mp
from manipulability.errors import AssemblyError, InputError, ModelError, SingularConfigurationError
from manipulability.mechanisms.stewart import (
    PAPER_IV_C_LENGTHS,
    GoughStewart,
    paper_stewart_cases,
    translational_axis_lower_bound,
)
from manipulability.spatial import rotation_about


def _random_rotation(rng: np.random.Generator, max_angle: float = 0.4) -> np.ndarray:
    return rotation_about(rng.normal(size=3), rng.uniform(-max_angle, max_angle))


def _random_platform(rng: np.random.Generator) -> GoughStewart:
    """Random 6-6 platform: base anchors in a ring of radius ~2 on z = 0, platform
    anchors in a ring of radius ~1 on the platform plane (perturbed out of plane)."""
    ab = np.sort(rng.uniform(0, 2 * np.pi, 6))
    ap = ab + rng.uniform(0.3, 1.2) * rng.choice([-1, 1])
    base = np.stack([2 * np.cos(ab), 2 * np.sin(ab), rng.normal(0, 0.1, 6)], -1)
    plat = np.stack([np.cos(ap), np.sin(ap), rng.normal(0, 0.1, 6)], -1)
    base[:, :2] += rng.normal(0, 0.2, (6, 2))
    plat[:, :2] += rng.normal(0, 0.1, (6, 2))
    return GoughStewart(base, plat)


def _fichter() -> GoughStewart:
    return GoughStewart.symmetric_6_6(base_radius=2.0, platform_radius=1.0,
                                      base_half_angle=0.2, platform_half_angle=0.3)


# ---------------------------------------------------------------- description / inverse kinematics
def test_description_is_immutable_and_readonly() -> None:
    g = _fichter()
    assert not g.base_anchors.flags.writeable
    assert not g.platform_anchors.flags.writeable
    with pytest.raises(AttributeError):
        g.name = "x"  # type: ignore[misc]


@pytest.mark.parametrize("batch", [(), (1,), (3, 2)])
def test_inverse_kinematics_matches_direct_formula(batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(1)
    g = _random_platform(rng)
    pos = np.array([0.1, -0.1, 1.5]) + rng.normal(0, 0.1, (*batch, 3))
    rot = np.stack([_random_rotation(rng) for _ in range(int(np.prod(batch)))]).reshape(
        (*batch, 3, 3))
    legs = g.inverse_kinematics(pos, rot)
    assert legs.lengths.shape == (*batch, 6)
    assert legs.unit_vectors.shape == (*batch, 6, 3)
    flat_pos, flat_rot = pos.reshape(-1, 3), rot.reshape(-1, 3, 3)
    for k in range(flat_pos.shape[0]):
        for i in range(6):
            tip = flat_pos[k] + flat_rot[k] @ g.platform_anchors[i]
            expected = np.linalg.norm(tip - g.base_anchors[i])
            assert legs.lengths.reshape(-1, 6)[k, i] == pytest.approx(expected, rel=1e-14)
    np.testing.assert_allclose(np.linalg.norm(legs.unit_vectors, axis=-1), 1.0, rtol=1e-14)


def test_from_nodes_builds_octahedral_pairing() -> None:
    g = GoughStewart.paper_iv_c()
    # each base node is used by two legs, each platform node by two legs (3-3)
    _, cb = np.unique(g.base_anchors, axis=0, return_counts=True)
    _, cp = np.unique(g.platform_anchors, axis=0, return_counts=True)
    assert sorted(cb) == [2, 2, 2] and sorted(cp) == [2, 2, 2]
    # sides of the top triangle: 1.12 (= sqrt(5)/2), 1.12, 1 as printed
    nodes = np.unique(g.platform_anchors, axis=0)
    sides = sorted(np.linalg.norm(nodes[i] - nodes[j]) for i, j in ((0, 1), (1, 2), (0, 2)))
    np.testing.assert_allclose(sides, [1.0, np.sqrt(5) / 2, np.sqrt(5) / 2], rtol=1e-14)


def test_forward_kinematics_round_trip_batched() -> None:
    rng = np.random.default_rng(2)
    g = _random_platform(rng)
    pos = np.array([0.0, 0.0, 1.5]) + rng.normal(0, 0.1, (5, 3))
    rot = np.stack([_random_rotation(rng, 0.3) for _ in range(5)])
    d = g.leg_lengths(pos, rot)
    # from a guess near the pose, Newton returns that pose
    guess_rot = np.stack([_random_rotation(rng, 0.05) @ r for r in rot])
    p2, r2 = g.forward_kinematics(d, initial_position=pos + rng.normal(0, 0.03, (5, 3)),
                                  initial_rotation=guess_rot)
    np.testing.assert_allclose(p2, pos, atol=1e-10)
    np.testing.assert_allclose(r2, rot, atol=1e-10)
    # from one common far guess it may reach another assembly mode, but whatever it
    # returns reproduces the lengths (never a silent wrong pose)
    fk = g.forward_kinematics(d, initial_position=[0.0, 0.0, 1.5])
    assert fk.converged.shape == (5,) and fk.converged.all()
    p3, r3 = fk
    np.testing.assert_allclose(g.leg_lengths(p3, r3), d, rtol=1e-11)
    assert np.all(fk.residual <= 1e-12)
    np.testing.assert_allclose(np.swapaxes(r3, -1, -2) @ r3, np.broadcast_to(np.eye(3), r3.shape),
                               atol=1e-12)


def test_forward_kinematics_raises_when_not_reachable() -> None:
    g = _fichter()
    # legs far too short to span base radius 2 and platform radius 1 anywhere
    with pytest.raises(AssemblyError, match="did not converge"):
        g.forward_kinematics(np.full(6, 0.1), initial_position=[0, 0, 1.0])
    # a single iteration from a far guess does not reach the lengths: error, not a pose
    d = g.leg_lengths([0.0, 0.0, 1.3], rotation_about([0, 0, 1], 0.2))
    with pytest.raises(AssemblyError):
        g.forward_kinematics(d, initial_position=[0.5, 0.5, 3.0], max_iter=1)


def test_forward_kinematics_flags_a_batch_and_raises_for_one_pose_like_assemble() -> None:
    """``strict`` as in ``Mechanism.assemble``: a batch reports each pose, one pose
    raises; a failing pose does not disturb the others."""
    g = _fichter()
    good = g.leg_lengths(np.array([[0.0, 0.0, 1.3], [0.1, 0.0, 1.2]]),
                         np.stack([rotation_about([0, 0, 1], 0.2), np.eye(3)]))
    lengths = np.stack([good[0], np.full(6, 0.1), good[1]])
    guess = [[0.0, 0.0, 1.25], [0.0, 0.0, 1.0], [0.1, 0.0, 1.25]]
    fk = g.forward_kinematics(lengths, initial_position=guess)
    assert fk.converged.tolist() == [True, False, True]
    assert fk.residual[1] > 1e-3 and fk.iterations.shape == (3,)
    for i in (0, 2):
        alone = g.forward_kinematics(lengths[i], initial_position=guess[i])
        assert alone.converged is True and isinstance(alone.residual, float)
        np.testing.assert_array_equal(fk.position[i], alone.position)
        np.testing.assert_array_equal(fk.rotation[i], alone.rotation)
        np.testing.assert_allclose(g.leg_lengths(fk.position[i], fk.rotation[i]), lengths[i],
                                   rtol=1e-11)
    with pytest.raises(AssemblyError, match=r"did not converge in \d+ iterations: the largest "
                                            r"relative leg-length error is .* \(pose \(1,\) "
                                            r"of the batch, 1 of 3 failed\)"):
        g.forward_kinematics(lengths, initial_position=guess, strict=True)
    flagged = g.forward_kinematics(lengths[1], initial_position=guess[1], strict=False)
    assert flagged.converged is False
    with pytest.raises(AssemblyError, match="did not converge"):
        g.forward_kinematics(lengths[1], initial_position=guess[1])


# ---------------------------------------------------------------- the 42-rate formulation
@pytest.mark.parametrize("spin", [True, False])
@pytest.mark.parametrize("frame", ["world", "platform"])
def test_rates_from_a_platform_twist_satisfy_the_constraints(spin: bool, frame: str) -> None:
    rng = np.random.default_rng(3)
    g = _random_platform(rng)
    pos, rot = np.array([0.1, 0.0, 1.4]), _random_rotation(rng)
    tp = np.array([0.2, -0.1, 0.3])
    jac = g.constrained_jacobians(pos, rot, task="twist", task_point=tp, frame=frame,  # type: ignore[arg-type]
                                  spin_constraints=spin)
    assert jac.J_C.shape == ((36 if spin else 30), 42)
    for _ in range(5):
        tw = rng.normal(size=6)
        q = g.joint_rates_from_twist(pos, rot, tw, task_point=tp)
        np.testing.assert_allclose(jac.J_C @ q, 0.0, atol=1e-13)
        expected = tw if frame == "world" else np.concatenate([rot.T @ tw[:3], rot.T @ tw[3:]])
        np.testing.assert_allclose(jac.J_T @ q, expected, atol=1e-13)


def test_joint_rates_from_twist_match_finite_differences_of_leg_lengths() -> None:
    rng = np.random.default_rng(4)
    g = _random_platform(rng)
    pos, rot = np.array([0.0, 0.1, 1.5]), _random_rotation(rng)
    tw = rng.normal(size=6)  # twist at the platform origin
    h = 1e-6
    plus = g.leg_lengths(pos + h * tw[3:], rotation_about(tw[:3], h * np.linalg.norm(tw[:3])) @ rot)
    minus = g.leg_lengths(pos - h * tw[3:],
                          rotation_about(tw[:3], -h * np.linalg.norm(tw[:3])) @ rot)
    fd = (plus - minus) / (2 * h)
    np.testing.assert_allclose(g.joint_rates_from_twist(pos, rot, tw)[:6], fd, atol=1e-8)
    np.testing.assert_allclose(g.inverse_jacobian(pos, rot) @ tw, fd, atol=1e-8)


@pytest.mark.parametrize("seed", range(6))
def test_general_formulation_agrees_with_closed_form(seed: int) -> None:
    """eq. (24) through the core == J_inv⁻¹ (full twist and task-point translation)."""
    rng = np.random.default_rng(seed)
    g = _random_platform(rng)
    pos = np.array([0.0, 0.0, 1.3]) + rng.normal(0, 0.1, 3)
    rot = _random_rotation(rng)
    tp = rng.normal(0, 0.3, 3)
    for task in ("twist", "translation"):
        jac = g.constrained_jacobians(pos, rot, task=task, task_point=tp)  # type: ignore[arg-type]
        res = mp.analyze(jac.J_C, jac.J_T, jac.active)
        closed = g.closed_form_jacobian(pos, rot, task=task, task_point=tp)  # type: ignore[arg-type]
        np.testing.assert_allclose(res.jbar, closed, atol=1e-9)
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths,
                                   np.linalg.svd(closed, compute_uv=False), rtol=1e-9)
        assert not res.is_unstable and not res.is_unmanipulable


def test_batched_formulation_matches_per_pose() -> None:
    rng = np.random.default_rng(5)
    g = _random_platform(rng)
    pos = np.array([0.0, 0.0, 1.4]) + rng.normal(0, 0.05, (3, 2, 3))
    rot = np.stack([_random_rotation(rng) for _ in range(6)]).reshape(3, 2, 3, 3)
    jac = g.constrained_jacobians(pos, rot)
    assert jac.J_C.shape == (3, 2, 36, 42) and jac.J_T.shape == (3, 2, 3, 42)
    res = mp.analyze(jac.J_C, jac.J_T, jac.active)
    single = g.constrained_jacobians(pos[2, 1], rot[2, 1])
    np.testing.assert_allclose(jac.J_C[2, 1], single.J_C, atol=1e-15)
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths[2, 1],
                               np.linalg.svd(g.closed_form_jacobian(pos[2, 1], rot[2, 1]),
                                             compute_uv=False), rtol=1e-9)


def test_as_printed_eq37_is_the_velocity_of_the_tip_centroid() -> None:
    rng = np.random.default_rng(6)
    g = _random_platform(rng)
    pos, rot = np.array([0.0, 0.0, 1.5]), _random_rotation(rng)
    tp = np.array([0.3, 0.2, 0.1])
    printed = g.constrained_jacobians(pos, rot, task="as_printed", task_point=tp)
    named = g.constrained_jacobians(pos, rot, task="translation", task_point=tp)
    tips = g.inverse_kinematics(pos, rot).platform_points
    centroid = tips.mean(axis=0)
    np.testing.assert_allclose(printed.extras["task_point"], centroid, atol=1e-15)
    tw = rng.normal(size=6)
    q = g.joint_rates_from_twist(pos, rot, tw, task_point=tp)
    t_world = pos + rot @ tp
    np.testing.assert_allclose(printed.J_T @ q, tw[3:] + np.cross(tw[:3], centroid - t_world),
                               atol=1e-13)
    np.testing.assert_allclose(named.J_T @ q, tw[3:], atol=1e-13)
    # the difference is the dropped L_it × ω term: nonzero when the platform rotates
    assert np.linalg.norm(printed.J_T @ q - named.J_T @ q) > 1e-3
    # ... and the two agree when the named point is the centroid
    at_centroid = g.constrained_jacobians(pos, rot, task="translation",
                                          task_point=rot.T @ (centroid - pos))
    np.testing.assert_allclose(at_centroid.J_T @ q, printed.J_T @ q, atol=1e-13)


def test_without_spin_constraints_leg_spin_is_passive_internal_motion() -> None:
    rng = np.random.default_rng(7)
    g = _random_platform(rng)
    pos, rot = np.array([0.0, 0.0, 1.4]), _random_rotation(rng)
    with_spin = mp.analyze(*_args(g.constrained_jacobians(pos, rot)))
    no_spin = g.constrained_jacobians(pos, rot, spin_constraints=False).analyze()
    assert not with_spin.has_passive_internal_motion
    assert no_spin.has_passive_internal_motion and not no_spin.is_unstable
    np.testing.assert_allclose(no_spin.velocity_ellipsoid.lengths,
                               with_spin.velocity_ellipsoid.lengths, rtol=1e-10)
    motions = no_spin.passive_internal_motions
    assert motions.shape == (42, 6)
    # the independent spin basis: ω_i = e_i, W_i = -e_i for one leg at a time
    e = g.inverse_kinematics(pos, rot).unit_vectors
    spins = np.zeros((42, 6))
    for i in range(6):
        spins[6 + 6 * i:9 + 6 * i, i] = e[i]
        spins[9 + 6 * i:12 + 6 * i, i] = -e[i]
    spins /= np.linalg.norm(spins, axis=0)
    # same subspace: projector equality
    np.testing.assert_allclose(motions @ motions.T, spins @ spins.T, atol=1e-9)


def _args(j):  # type: ignore[no-untyped-def]
    return j.J_C, j.J_T, j.active


# ---------------------------------------------------------------- singular poses
@pytest.mark.parametrize("psi", [np.pi / 2, -np.pi / 2])
@pytest.mark.parametrize("height", [0.5, 1.0, 2.0])
def test_fichter_singularity_is_unstable(psi: float, height: float) -> None:
    g = _fichter()
    pos, rot = np.array([0.0, 0.0, height]), rotation_about([0, 0, 1], psi)
    res = g.constrained_jacobians(pos, rot, task="twist").analyze()
    assert res.is_unstable and not res.is_unmanipulable
    assert mp.SingularityKind.UNSTABLE in res.kinds
    assert mp.SingularityKind.UNMANIPULABLE not in res.kinds
    assert np.isinf(res.velocity_ellipsoid.lengths[0])
    direction = res.unstable_directions
    assert direction.shape == (6, 1)
    # independent check: the twist moves the platform with the legs locked
    # (J_inv u = 0), and by the three-fold symmetry it is a screw about the z axis
    np.testing.assert_allclose(g.inverse_jacobian(pos, rot) @ direction, 0.0, atol=1e-10)
    np.testing.assert_allclose(direction[[0, 1, 3, 4], 0], 0.0, atol=1e-10)
    with pytest.raises(SingularConfigurationError, match="singular") as info:
        g.closed_form_jacobian(pos, rot)
    assert info.value.decision is not None and int(info.value.decision.rank) < 6


def test_fichter_home_pose_is_regular_and_near_singular_is_badly_conditioned() -> None:
    g = _fichter()
    pos = np.array([0.0, 0.0, 1.0])
    home = g.constrained_jacobians(pos, np.eye(3)).analyze()
    assert not home.is_unstable and not home.is_unmanipulable
    lengths = [g.constrained_jacobians(pos, rotation_about([0, 0, 1], np.pi / 2 - eps))
               .analyze().velocity_ellipsoid.max_length for eps in (1e-1, 1e-2, 1e-3)]
    assert lengths[0] < lengths[1] < lengths[2]


def test_flat_pose_is_unstable_out_of_plane() -> None:
    """Derived: with base and platform coplanar (height 0) every leg lies in the plane,
    so each row [(tip − t) × e, e] of J_inv has only (ω_z, v_x, v_y) components; ω_x,
    ω_y and v_z move the platform with the legs locked."""
    g = _fichter()
    pos, rot = np.zeros(3), np.eye(3)
    res = g.constrained_jacobians(pos, rot, task="twist").analyze()
    assert res.is_unstable and not res.is_unmanipulable
    basis = res.unstable_directions
    expected = np.zeros((6, 3))
    expected[0, 0] = expected[1, 1] = expected[5, 2] = 1.0
    np.testing.assert_allclose(basis @ basis.T, expected @ expected.T, atol=1e-10)
    trans = g.constrained_jacobians(pos, rot, task="translation").analyze()
    assert trans.is_unstable
    np.testing.assert_allclose(np.abs(trans.unstable_directions[:, 0]), [0, 0, 1], atol=1e-10)
    # the rotations about the in-plane axes through the task point do not move it:
    # for the translation task they are passive internal motions
    assert trans.has_passive_internal_motion


# ---------------------------------------------------------------- the 1/sqrt(6) bound
@pytest.mark.parametrize("seed", range(10))
def test_translational_axes_are_at_least_one_over_sqrt6(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    g = _random_platform(rng)
    pos = np.array([0.0, 0.0, rng.uniform(0.3, 3.0)]) + rng.normal(0, 0.2, 3)
    rot = _random_rotation(rng, 0.8)
    tp = rng.normal(0, 0.5, 3)
    lengths = g.constrained_jacobians(pos, rot, task_point=tp).analyze().velocity_ellipsoid.lengths
    assert translational_axis_lower_bound() == pytest.approx(1 / np.sqrt(6), rel=1e-15)
    assert np.min(lengths) >= 1 / np.sqrt(6) - 1e-12
    # the proof's witness: the pure translation u needs leg rates E u with |E u| <= sqrt(6)
    e = g.inverse_kinematics(pos, rot).unit_vectors
    assert np.linalg.eigvalsh(e.T @ e).max() <= 6.0 + 1e-12


def test_paper_case2_smallest_axis_violates_the_bound() -> None:
    assert PAPER_IV_C_LENGTHS[1][2] == 0.29
    assert PAPER_IV_C_LENGTHS[1][2] < translational_axis_lower_bound()


# ---------------------------------------------------------------- Section IV-C
#: Our values (height 1, medial-triangle octahedron, rotations about the task point).
#: Case 1 in closed form: 3√5/8, 3/4, 5/8.
OUR_IV_C = (
    (3 * np.sqrt(5) / 8, 0.75, 0.625),
    (1.109878674644, 0.797870501677, 0.652993024997),
    (0.848890746400, 0.768155531083, 0.617715600464),
)


def test_paper_cases_pinned_values_and_closed_form() -> None:
    cases = paper_stewart_cases()
    assert [c.name for c in cases] == ["case 1", "case 2", "case 3"]
    for case, ours, paper in zip(cases, OUR_IV_C, PAPER_IV_C_LENGTHS, strict=True):
        res = mp.analyze(case.J_C, case.J_T, case.active)
        assert case.J_C.shape == (36, 42) and case.J_T.shape == (3, 42)
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths, ours, rtol=1e-9)
        closed = case.mechanism.closed_form_jacobian(case.extras["position"],
                                                     case.extras["rotation"], task="translation")
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths,
                                   np.linalg.svd(closed, compute_uv=False), rtol=1e-9)
        assert tuple(case.reference["paper_lengths"]["value"]) == paper
        assert not res.is_unstable and not res.is_unmanipulable
    # cases 2 and 3 rotate the platform about the task point, which stays put
    for case in cases:
        np.testing.assert_allclose(case.extras["position"], [0.0, -0.5, 1.0])
        np.testing.assert_allclose(case.extras["task_point"], [0.0, -0.5, 1.0])


def test_paper_cases_as_printed_equal_the_tip_centroid_closed_form() -> None:
    """Eq. (37) literally == translation of the centroid of the leg tips (closed form)."""
    for case in paper_stewart_cases(task="as_printed"):
        res = case.analyze()
        centroid = case.extras["rotation"].T @ (case.extras["task_point"] - case.extras["position"])
        closed = case.mechanism.closed_form_jacobian(case.extras["position"], case.extras["rotation"],
                                                    task_point=centroid)
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths,
                                   np.linalg.svd(closed, compute_uv=False), rtol=1e-9)
    lengths = paper_stewart_cases(task="as_printed")[0].analyze().velocity_ellipsoid
    np.testing.assert_allclose(lengths.lengths, [0.833, 0.750, 0.601], atol=5e-4)


def test_paper_iv_c_case1_axes_are_the_world_axes() -> None:
    """Case 1 is mirror-symmetric about the y–z plane, so x is a principal axis."""
    res = paper_stewart_cases()[0].analyze()
    axes = np.asarray(res.velocity_ellipsoid.axes)
    assert np.max(np.abs(axes[:, 0] @ np.array([1.0, 0, 0]))) == pytest.approx(1.0, abs=1e-12)


# ---------------------------------------------------------------- bad input
def test_bad_anchor_shapes_raise_input_error() -> None:
    with pytest.raises(InputError, match=r"shape \(6, 3\)"):
        GoughStewart(np.zeros((5, 3)), np.zeros((6, 3)))
    with pytest.raises(InputError, match="platform_anchors"):
        GoughStewart(np.ones((6, 3)) * np.arange(6)[:, None], np.zeros((6, 2)))
    with pytest.raises(InputError, match="finite"):
        GoughStewart(np.full((6, 3), np.nan), np.zeros((6, 3)))
    with pytest.raises(ModelError, match="same base and platform"):
        GoughStewart(np.zeros((6, 3)), np.zeros((6, 3)))
    with pytest.raises(ModelError, match=r"6 .* pairs"):
        GoughStewart.from_nodes(np.zeros((3, 3)), np.zeros((3, 3)), [(0, 0)] * 5)
    with pytest.raises(ModelError, match="out of range"):
        GoughStewart.from_nodes(np.eye(3), np.eye(3), [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2),
                                                       (3, 0)])


def test_pose_with_zero_leg_length_raises() -> None:
    g = _fichter()
    # put platform anchor 0 exactly on base anchor 0
    pos = g.base_anchors[0] - g.platform_anchors[0]
    with pytest.raises(InputError, match="leg 0 length"):
        g.inverse_kinematics(pos, np.eye(3))
    with pytest.raises(InputError, match="leg 0 length"):
        g.constrained_jacobians(pos, np.eye(3))


def test_non_orthonormal_rotation_raises() -> None:
    g = _fichter()
    with pytest.raises(InputError, match="proper rotation"):
        g.inverse_kinematics([0, 0, 1], 1.01 * np.eye(3))
    with pytest.raises(InputError, match="det R = -1"):
        g.constrained_jacobians([0, 0, 1], np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InputError, match=r"\(\*batch, 3, 3\)"):
        g.inverse_kinematics([0, 0, 1], np.eye(2))
    with pytest.raises(InputError, match="unknown task"):
        g.constrained_jacobians([0, 0, 1], np.eye(3), task="pose")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="unknown frame"):
        g.constrained_jacobians([0, 0, 1], np.eye(3), frame="body")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="positive"):
        g.forward_kinematics(np.zeros(6), initial_position=[0, 0, 1])
    with pytest.raises(InputError, match="height"):
        paper_stewart_cases(height=-1.0)


@pytest.mark.parametrize("bad", ["6", 2.5, 0, None])
def test_lower_bound_needs_a_positive_integer(bad):
    with pytest.raises(InputError, match="n_legs must be a positive integer"):
        translational_axis_lower_bound(bad)


@pytest.mark.parametrize(("kwargs", "message"), [({"max_iter": "a"}, "max_iter must be a positive"),
                                                 ({"tol": "a"}, "tol must be a positive number")])
def test_forward_kinematics_argument_errors(kwargs, message):
    gs = GoughStewart.paper_iv_c()
    home = GoughStewart.paper_iv_c_home_position(1.0)
    with pytest.raises(InputError, match=message):
        gs.forward_kinematics(gs.leg_lengths(home, np.eye(3)), initial_position=home, **kwargs)
