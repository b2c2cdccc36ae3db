"""The core analysis (paper Section III) on hand-built and random mechanisms."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import manipulability as mp
from manipulability import SingularityKind as K

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def planar_2r(q1, q2, l1=1.0, l2=0.7):
    """Translational Jacobian of a planar 2R arm (closed form)."""
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    j = np.empty((*np.shape(q1), 2, 2))
    j[..., 0, 0] = -l1 * s1 - l2 * s12
    j[..., 0, 1] = -l2 * s12
    j[..., 1, 0] = l1 * c1 + l2 * c12
    j[..., 1, 1] = l2 * c12
    return j


def shape_matrix(e: mp.Ellipsoid) -> np.ndarray:
    """A diag(l²) Aᵀ of the bounded part (independent of the axis sign/order)."""
    lengths = np.where(np.isfinite(e.lengths), e.lengths, 0.0)
    return (e.axes * lengths[..., None, :] ** 2) @ np.swapaxes(e.axes, -1, -2)


# ----------------------------------------------------------------- serial case
def test_planar_2r_measure_matches_closed_form_over_many_angles():
    # reference: Yoshikawa's measure of a planar 2R arm is l1 l2 |sin q2|
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, size=(200, 2))
    j = planar_2r(q[:, 0], q[:, 1])
    res = mp.analyze(np.zeros((200, 0, 2)), j, [0, 1])
    np.testing.assert_allclose(res.velocity_ellipsoid.measure, 1.0 * 0.7 * np.abs(np.sin(q[:, 1])),
                               rtol=1e-12, atol=1e-14)
    assert not np.any(res.is_singular)


@pytest.mark.parametrize("q2", [0.0, np.pi, -np.pi])
def test_planar_2r_singular_poses_are_unmanipulable_only(q2):
    q1 = 0.3
    res = mp.analyze(np.zeros((0, 2)), planar_2r(q1, q2), [0, 1])
    assert res.kinds == {K.UNMANIPULABLE}
    (finding,) = res.singularities
    # the arm cannot move along itself: the witness is the radial direction
    radial = np.array([np.cos(q1), np.sin(q1)])
    assert finding.basis.shape == (2, 1)
    assert abs(abs(finding.basis[:, 0] @ radial) - 1.0) < 1e-12
    assert res.velocity_ellipsoid.lengths[1] == 0.0
    assert res.force_ellipsoid.lengths[0] == np.inf
    assert finding.decision.margin > 1e6   # an exact singularity: far from the threshold


def test_unconstrained_equals_yoshikawa_with_weights():
    rng = np.random.default_rng(1)
    j = rng.normal(size=(4, 6))
    wa = np.diag(rng.uniform(0.5, 2.0, 6))
    wt = np.diag(rng.uniform(0.5, 2.0, 4))
    res = mp.analyze(np.zeros((0, 6)), j, np.arange(6), active_weight=wa, task_weight=wt)
    # reference: singular values of W_T^{1/2} J W_a^{-1/2}
    ref = np.linalg.svd(np.sqrt(wt) @ j @ np.linalg.inv(np.sqrt(wa)), compute_uv=False)
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths, ref, rtol=1e-12)
    np.testing.assert_allclose(res.force_ellipsoid.lengths, 1.0 / ref[::-1], rtol=1e-12)
    # axes are W_T-orthonormal
    a = res.velocity_ellipsoid.axes
    np.testing.assert_allclose(a.T @ wt @ a, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(res.jbar, j, atol=1e-14)


# ----------------------------------------------- constraints restricting actives
def test_constraints_restricting_active_rates_degenerate_ellipsoid_not_jta():
    # two actives, no passive joints, constraint θ̇1 = θ̇2, task v = θ̇
    jc = np.array([[1.0, -1.0]])
    jt = np.eye(2)
    res = mp.analyze(jc, jt, [0, 1])
    np.testing.assert_allclose(res.jbar, np.eye(2))            # eq. (24) alone: J_Ta, full rank
    assert not res.closed_form_valid
    e = res.velocity_ellipsoid
    # definition (20): unit feasible rate (1,1)/√2 gives v = (1,1)/√2: length 1, then 0
    np.testing.assert_allclose(e.lengths, [1.0, 0.0], atol=1e-15)
    assert abs(abs(e.axes[:, 0] @ np.array([1, 1]) / np.sqrt(2)) - 1) < 1e-12
    assert res.kinds == {K.OVER_ACTUATED, K.HYPERSTATIC, K.UNMANIPULABLE}


def two_finger_rigid_bar(q=(1.1, 0.9, 2.0, -0.9), l=1.0):
    """Two planar 2R fingers welded to a bar; task = translation of the bar midpoint.

    Full planar twists [ω, vx, vy] of each tip body. With no passive joints, the
    weld at finger 2 requires finger 2's tip twist to equal the bar's twist
    (carried by finger 1) at contact 2: 3 constraints on 4 actives.
    """
    def fk(qa, qb, base):
        p1 = base + l * np.array([np.cos(qa), np.sin(qa)])
        p2 = p1 + l * np.array([np.cos(qa + qb), np.sin(qa + qb)])
        return p1, p2

    def twist_jac(qa, qb, base, point):
        # planar geometric Jacobian at `point`: column j = [1, -(point - joint_j)_y, (point - joint_j)_x]
        p1, _ = fk(qa, qb, base)
        cols = []
        for joint in (base, p1):
            r = point - joint
            cols.append([1.0, -r[1], r[0]])
        return np.array(cols).T

    b1, b2 = np.array([0.0, 0.0]), np.array([2.5, 0.0])
    _, tip1 = fk(q[0], q[1], b1)
    _, tip2 = fk(q[2], q[3], b2)
    mid = 0.5 * (tip1 + tip2)
    j1_at_2 = twist_jac(q[0], q[1], b1, tip2)
    j2_at_2 = twist_jac(q[2], q[3], b2, tip2)
    jc = np.hstack([j1_at_2, -j2_at_2])
    jt = np.hstack([twist_jac(q[0], q[1], b1, mid)[1:], np.zeros((2, 2))])
    return jc, jt


def test_two_fingers_rigidly_holding_a_bar_is_degenerate_by_definition_20():
    jc, jt = two_finger_rigid_bar()
    res = mp.analyze(jc, jt, [0, 1, 2, 3])
    # eq. (24) alone: J_Ta of finger 1, which has full rank 2
    assert np.linalg.matrix_rank(res.jbar) == 2
    # independent computation: N(J_C) is one-dimensional; the unit active ball maps
    # to the segment ±J_T n / ‖n‖
    n = sla.null_space(jc)
    assert n.shape == (4, 1)
    v = jt @ n[:, 0] / np.linalg.norm(n[:, 0])
    e = res.velocity_ellipsoid
    np.testing.assert_allclose(e.lengths, [np.linalg.norm(v), 0.0], atol=1e-12)
    assert abs(abs(e.axes[:, 0] @ v) / np.linalg.norm(v) - 1.0) < 1e-12
    assert K.UNMANIPULABLE in res.kinds and K.OVER_ACTUATED in res.kinds


# ------------------------------------------------------------ classification
def test_unstable_with_square_jcp_reports_witness_and_selfstress():
    # joint 0 active, joints 1, 2 passive. Constraint rows: θ̇1 - θ̇0 = 0, 0·θ̇ (J_Cp
    # square 2x2 of rank 1). Task: v = [θ̇0, θ̇2]: θ̇2 free with the actuator locked.
    jc = np.array([[-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    jt = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    res = mp.analyze(jc, jt, [0])
    assert res.kinds == {K.UNSTABLE, K.HYPERSTATIC}
    (unstable,) = [f for f in res.singularities if f.kind is K.UNSTABLE]
    np.testing.assert_allclose(np.abs(unstable.basis[:, 0]), [0.0, 1.0], atol=1e-14)
    motion = unstable.details["joint_motions"][:, 0]
    np.testing.assert_allclose(jc @ motion, 0.0, atol=1e-14)      # allowed by the constraints
    assert motion[0] == 0.0                                      # actuator locked
    np.testing.assert_allclose(np.abs(jt @ motion), [0.0, 1.0], atol=1e-14)
    assert np.isinf(res.velocity_ellipsoid.lengths[0])
    assert res.force_ellipsoid.lengths[-1] == 0.0
    # statics: a task force along the unstable direction cannot be resisted
    st_ = res.statics([2.0, 3.0])
    np.testing.assert_allclose(st_.unresisted, [0.0, 3.0], atol=1e-14)
    np.testing.assert_allclose(st_.tau, [2.0], atol=1e-14)


def test_unstable_under_constrained():
    jt = np.array([[1.0, 0.0], [0.0, 1.0]])
    res = mp.analyze(np.zeros((0, 2)), jt, [0])
    assert res.kinds == {K.UNSTABLE, K.UNDER_CONSTRAINED}


def test_passive_internal_motion_only_with_under_constrained():
    # a leg that may spin (passive joint 1) without moving the task
    jc = np.zeros((0, 2))
    jt = np.array([[1.0, 0.0]])
    res = mp.analyze(jc, jt, [0])
    assert res.kinds == {K.PASSIVE_INTERNAL_MOTION, K.UNDER_CONSTRAINED}
    (pim,) = [f for f in res.singularities if f.kind is K.PASSIVE_INTERNAL_MOTION]
    np.testing.assert_allclose(np.abs(pim.basis[:, 0]), [0.0, 1.0])
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths, [1.0])


def test_hyperstatic_redundant_constraint_only():
    # a passive slider held by the same constraint twice: θ̇1 = θ̇0 (twice)
    jc = np.array([[-1.0, 1.0], [-1.0, 1.0]])
    jt = np.array([[0.0, 1.0]])
    res = mp.analyze(jc, jt, [0])
    assert res.kinds == {K.HYPERSTATIC}
    (h,) = res.singularities
    ind = h.details["indeterminate"]
    assert ind.shape == (2, 1) and h.details["actuated"].shape == (2, 0)
    np.testing.assert_allclose(np.abs(ind[:, 0]), [1 / np.sqrt(2)] * 2)
    np.testing.assert_allclose(jc.T @ ind, 0.0, atol=1e-15)       # N(J_Cᵀ)
    assert int(res.n_redundant_constraints) == 1
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths, [1.0])


def test_over_actuated_pairs_with_actuated_internal_force():
    # two actives pushing one passive slider: θ̇2 = θ̇0 and θ̇2 = θ̇1
    jc = np.array([[-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]])
    jt = np.array([[0.0, 0.0, 1.0]])
    res = mp.analyze(jc, jt, [0, 1])
    assert res.kinds == {K.OVER_ACTUATED, K.HYPERSTATIC}
    over = next(f for f in res.singularities if f.kind is K.OVER_ACTUATED)
    np.testing.assert_allclose(np.abs(over.basis[:, 0]), [1 / np.sqrt(2)] * 2)
    hyp = next(f for f in res.singularities if f.kind is K.HYPERSTATIC)
    assert hyp.details["actuated"].shape == (2, 1)
    # ellipsoid over feasible rates (1,1)/√2 only: v = θ̇2 = 1/√2
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths, [1 / np.sqrt(2)])


def test_findings_carry_tolerance_and_margin_text():
    res = mp.analyze(np.zeros((0, 2)), planar_2r(0.3, 1e-7), [0, 1])
    # near-singular but above the default threshold: not singular, and the call is close
    assert res.kinds == frozenset()
    dec = res.decisions["manipulability"]
    assert dec.rank == 2 and dec.margin < 1e3
    text = dec.describe()
    assert "tol" in text and "margin" in text
    res2 = mp.analyze(np.zeros((0, 2)), planar_2r(0.3, 1e-7), [0, 1], rtol=1e-6)
    assert res2.kinds == {K.UNMANIPULABLE}
    assert res2.singularities[0].decision.rtol == 1e-6


# ------------------------------------------------------------------- statics
def test_statics_pure_serial_is_jacobian_transpose():
    j = planar_2r(0.4, 1.3)
    res = mp.analyze(np.zeros((0, 2)), j, [0, 1])
    f = np.array([0.3, -1.2])
    np.testing.assert_allclose(res.statics(f).tau, j.T @ f, atol=1e-14)
    sol = res.forces_from_torques(j.T @ f)
    np.testing.assert_allclose(sol.f_T, f, atol=1e-12)
    assert sol.residual < 1e-12


def test_virtual_velocity_and_internal_force_ellipsoids_exchange_t_and_c():
    jc, jt = two_finger_rigid_bar()
    res = mp.analyze(jc, jt, [0, 1, 2, 3])
    swapped = mp.analyze(jt, jc, [0, 1, 2, 3])
    np.testing.assert_allclose(res.virtual_velocity_ellipsoid.lengths,
                               swapped.velocity_ellipsoid.lengths)
    e = res.internal_force_ellipsoid()
    np.testing.assert_allclose(e.lengths, swapped.force_ellipsoid.lengths)
    assert e.kind == "internal force" and e.dim == 3
    # unloaded: f_T = 0, so f_C ∈ N(J_Cpᵀ) = everything (no passive joints) and
    # τ = J_Caᵀ f_C; independent check: the gauge of f_C is ‖J_Caᵀ f_C‖
    un = res.internal_force_ellipsoid(task="unloaded")
    rng = np.random.default_rng(3)
    for _ in range(5):
        fc = rng.normal(size=3)
        np.testing.assert_allclose(un.gauge(fc), np.linalg.norm(jc.T @ fc), rtol=1e-10)
    with pytest.raises(mp.InputError, match="unknown task 'free'; expected one of: held, unloaded"):
        res.internal_force_ellipsoid(task="free")


# ------------------------------------------------------------ random mechanisms
@st.composite
def mechanisms(draw, *, near_singular=False):
    """Random (J_C, J_T, active) with square J_Cp (the typical case)."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n_p = draw(st.integers(0, 4))
    n_a = draw(st.integers(1, 4))
    m = draw(st.integers(1, n_a))
    k = n_p
    n = n_a + n_p
    jc = rng.normal(size=(k, n))
    if near_singular and n_p:
        u, s, vh = np.linalg.svd(jc[:, n_a:])
        s[-1] = 1e-6
        jc[:, n_a:] = u @ np.diag(s) @ vh
    jt = rng.normal(size=(m, n))
    order = rng.permutation(n)
    return jc[:, order], jt[:, order], np.argsort(order)[:n_a], rng


def _check_invariants(jc, jt, active, rng):
    res = mp.analyze(jc, jt, active)
    e = res.velocity_ellipsoid
    # annihilator choice: J_C → S J_C with S invertible
    s_mat = rng.normal(size=(jc.shape[0],) * 2) + 3 * np.eye(jc.shape[0])
    res_s = mp.analyze(s_mat @ jc, jt, active)
    np.testing.assert_allclose(res_s.jbar, res.jbar, rtol=1e-6, atol=1e-8 * (1 + np.abs(res.jbar).max()))
    np.testing.assert_allclose(shape_matrix(res_s.velocity_ellipsoid), shape_matrix(e),
                               rtol=1e-6, atol=1e-8 * (1 + np.abs(shape_matrix(e)).max()))
    # reordering the joints (and the active list with them)
    perm = rng.permutation(jc.shape[1])
    inv = np.argsort(perm)
    res_p = mp.analyze(jc[:, perm], jt[:, perm], inv[active])
    np.testing.assert_allclose(res_p.jbar, res.jbar, rtol=1e-6, atol=1e-8 * (1 + np.abs(res.jbar).max()))
    # closed form (24) agrees with the null-space route where it applies
    if res.closed_form_valid:
        sv = np.linalg.svd(res.jbar, compute_uv=False)
        sv = np.concatenate([sv, np.zeros(e.dim - sv.size)])
        np.testing.assert_allclose(e.lengths, sv, rtol=1e-7, atol=1e-9 * sv.max())
    # rotating the task frame rotates the ellipsoid
    q, _ = np.linalg.qr(rng.normal(size=(e.dim, e.dim)))
    res_r = mp.analyze(jc, q @ jt, active)
    np.testing.assert_allclose(shape_matrix(res_r.velocity_ellipsoid), q @ shape_matrix(e) @ q.T,
                               rtol=1e-6, atol=1e-8 * (1 + np.abs(shape_matrix(e)).max()))
    # virtual work: τ·θ̇_a = f_T·v_T for a feasible motion and a resisted force
    nul = sla.null_space(jc) if jc.shape[0] else np.eye(jc.shape[1])
    if nul.shape[1]:
        qd = nul @ rng.normal(size=nul.shape[1])
        f = rng.normal(size=e.dim)
        stat = res.statics(f)
        resisted = f - stat.unresisted
        assert stat.residual < 1e-8 * (1 + np.abs(res.jbar).max()) * (1 + np.abs(f).max())
        lhs = stat.tau @ qd[active]
        rhs = resisted @ (jt @ qd)
        assert abs(lhs - rhs) <= 1e-7 * (1 + abs(lhs) + abs(rhs)) * (1 + np.abs(res.jbar).max())
    # force lengths are the reciprocals along the same axes: the wrench a_i / l_i
    # needs least-norm torque of norm exactly 1 (computed by the statics path)
    fe = res.force_ellipsoid
    for i in range(e.dim):
        li = e.lengths[i]
        if 0 < li < np.inf:
            f = e.axes[:, i] / li
            assert abs(np.linalg.norm(res.statics(f).tau) - 1.0) < 1e-6
            assert abs(fe.gauge(f) - 1.0) < 1e-6
    # (Section III-B's equivalence: test_section_iii_b_equivalence_with_the_library)


@SETTINGS
@given(mechanisms())
def test_invariants_on_random_mechanisms(mech):
    _check_invariants(*mech)


@SETTINGS
@given(mechanisms(near_singular=True))
def test_invariants_on_near_singular_mechanisms(mech):
    jc, jt, active, rng = mech
    res = mp.analyze(jc, jt, active)
    assert not res.is_unstable        # 1e-6 is near, not at, the threshold 1e-9
    _check_invariants(jc, jt, active, rng)


@pytest.mark.parametrize("batch", [(), (1,), (3, 2)])
def test_batch_shapes_match_per_configuration(batch):
    rng = np.random.default_rng(7)
    n_a, n_p, m = 3, 2, 2
    jc = rng.normal(size=(*batch, n_p, n_a + n_p))
    jt = rng.normal(size=(*batch, m, n_a + n_p))
    if batch:
        jt.reshape(-1, m, n_a + n_p)[0, :, n_a:] = 5.0   # vary the samples
        jc.reshape(-1, n_p, n_a + n_p)[-1, :, n_a + 1] = 0.0  # an unstable sample
    res = mp.analyze(jc, jt, [0, 1, 2])
    assert res.velocity_ellipsoid.lengths.shape == (*batch, m)
    assert res.jbar.shape == (*batch, m, n_a)
    assert np.shape(res.is_unstable) == batch
    f = np.array([1.0, -2.0])
    stat = res.statics(f)
    assert stat.tau.shape == (*batch, n_a)
    for idx in np.ndindex(*batch):
        one = mp.analyze(jc[idx], jt[idx], [0, 1, 2])
        sub = res[idx] if batch else res
        np.testing.assert_allclose(sub.velocity_ellipsoid.lengths, one.velocity_ellipsoid.lengths)
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths[idx],
                                   one.velocity_ellipsoid.lengths)
        assert bool(res.is_unstable[idx]) == bool(one.is_unstable)
        np.testing.assert_allclose(stat.tau[idx], one.statics(f).tau, atol=1e-12)
    if batch:
        assert bool(res.is_unstable.reshape(-1)[-1])


def test_batched_result_refuses_per_configuration_reports():
    res = mp.analyze(np.zeros((2, 0, 2)), np.stack([np.eye(2)] * 2), [0, 1])
    with pytest.raises(mp.InputError, match="index the batch first"):
        _ = res.singularities
    assert res[1].kinds == frozenset()


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 2)), "active": [0]},
         "J_C and J_T must have the same number of columns (one per joint); got J_C with 3 and J_T with 2"),
        ({"J_C": np.zeros(3), "J_T": np.zeros((2, 3)), "active": [0]},
         "J_C must have shape (*batch, rows, cols) with at least 2 dimensions; got shape (3,)"),
        ({"J_C": [[np.nan, 0, 0]], "J_T": np.zeros((2, 3)), "active": [0]},
         "J_C must contain only finite numbers; found nan at index [0, 0]"),
        ({"J_C": np.zeros((1, 3)), "J_T": [[0, np.inf, 0]], "active": [0]},
         "J_T must contain only finite numbers; found inf at index [0, 1]"),
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 3)), "active": [0, 3]},
         "active index 3 is out of range; expected indices in 0..2 for 3 joints"),
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 3)), "active": [1, 1]},
         "active index 1 is repeated; each joint at most once"),
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 3)), "active": [True, False]},
         "active as a boolean mask must have shape (3,), one entry per joint; got shape (2,)"),
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 3)), "active": [0], "rtol": -1e-3},
         "rtol must be a finite number in [0, 1); got -0.001"),
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 3)), "active": [0, 1],
          "active_weight": [[1.0, 2.0], [2.0, 1.0]]},
         "active_weight must be positive definite; its smallest eigenvalue is -1"),
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 3)), "active": [0, 1],
          "active_weight": [[1.0, 0.5], [0.0, 1.0]]},
         "active_weight must be symmetric; it differs from its transpose by 0.5"),
        ({"J_C": np.zeros((1, 3)), "J_T": np.zeros((2, 3)), "active": [0],
          "task_weight": np.eye(3)},
         "task_weight must be a symmetric positive-definite matrix of shape (2, 2); got shape (3, 3)"),
        ({"J_C": np.zeros((2, 1, 3)), "J_T": np.zeros((3, 2, 3)), "active": [0]},
         "J_C and J_T batch shapes (2,) and (3,) do not broadcast"),
    ],
)
def test_bad_input_messages(kwargs, message):
    with pytest.raises(mp.InputError) as info:
        mp.analyze(**kwargs)
    assert str(info.value) == message
    assert isinstance(info.value, ValueError)


def test_bad_statics_input():
    res = mp.analyze(np.zeros((0, 2)), np.eye(2), [0, 1])
    with pytest.raises(mp.InputError, match=r"f_T must have shape \(\*batch, 2\); got shape \(3,\)"):
        res.statics([1.0, 2.0, 3.0])
    with pytest.raises(mp.InputError, match=r"tau must contain only finite numbers"):
        res.forces_from_torques([np.nan, 0.0])


@st.composite
def general_mechanisms(draw):
    """Random mechanisms with J_Cp square, tall or fat, and any task size."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_a, n_p = draw(st.integers(1, 4)), draw(st.integers(0, 4))
    k, m = draw(st.integers(0, 6)), draw(st.integers(1, 4))
    return rng.normal(size=(k, n_a + n_p)), rng.normal(size=(m, n_a + n_p)), np.arange(n_a)


@SETTINGS
@given(general_mechanisms())
def test_ellipsoid_matches_an_independent_reference_on_general_mechanisms(mech):
    jc, jt, active = mech
    res = mp.analyze(jc, jt, active)
    e = res.velocity_ellipsoid
    # reference, from definition (20) with scipy: θ̇ = N ξ; locked motions ξ ∈ N(N_a)
    n = sla.null_space(jc) if jc.shape[0] else np.eye(jc.shape[1])
    na = n[active]
    locked = sla.null_space(na, rcond=1e-9) if n.shape[1] else np.zeros((0, 0))
    u = sla.orth(jt @ n @ locked, rcond=1e-9) if locked.size else np.zeros((jt.shape[0], 0))
    g = jt @ n @ np.linalg.pinv(na, rcond=1e-9) if n.shape[1] else np.zeros((jt.shape[0], len(active)))
    g = g - u @ (u.T @ g)
    ref = np.linalg.svd(g, compute_uv=False) if g.size else np.zeros(0)
    ref = np.concatenate([ref, np.zeros(max(0, e.dim - u.shape[1] - ref.size))])[: e.dim - u.shape[1]]
    ref = np.where(ref <= 1e-9 * (ref.max() if ref.size else 0.0), 0.0, ref)
    assert int(e.n_infinite) == u.shape[1]
    np.testing.assert_allclose(e.lengths[u.shape[1]:], ref, rtol=1e-7, atol=1e-9)
    # the finding set is consistent with the shapes
    assert bool(res.is_under_constrained) == (jc.shape[0] < jc.shape[1] - len(active))


def test_results_are_immutable():
    res = mp.analyze(np.zeros((0, 2)), np.eye(2), [0, 1])
    with pytest.raises(AttributeError, match="immutable"):
        res.rtol = 0.5  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        res.jbar[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        res.velocity_ellipsoid.lengths[0] = 1.0


@SETTINGS
@given(st.integers(0, 2**32 - 1), st.integers(0, 3), st.integers(1, 3), st.booleans())
def test_batched_fast_path_equals_the_general_engine(seed, n_p, n_a, weighted):
    """Regular configurations of a batch take a fast path (LU, eq. 24); every batched
    output must equal the general engine run on each configuration alone."""
    rng = np.random.default_rng(seed)
    batch, m, n = 6, min(n_a, 2), n_a + n_p
    jc = rng.normal(size=(batch, n_p, n))
    jt = rng.normal(size=(batch, m, n))
    if n_p:
        jc[1, :, n_a] = 0.0                        # J_Cp singular: unstable or internal motion
        jc[2, :, n_a:] = jc[2, :, n_a:] * 1e-7     # near-singular but regular
    perm = rng.permutation(n)                      # scatter the actives among the joints
    jc, jt = jc[:, :, perm], jt[:, :, perm]
    active = np.argsort(perm)[:n_a]
    kw = {"active_weight": rng.uniform(0.5, 2.0, n_a), "task_weight": rng.uniform(0.5, 2, m)} \
        if weighted else {}
    res = mp.analyze(jc, jt, active, **kw)
    f = rng.normal(size=m)
    stat = res.statics(f)
    for i in range(batch):
        one = mp.analyze(jc[i], jt[i], active, **kw)
        e1, eb = one.velocity_ellipsoid, res.velocity_ellipsoid[i]
        np.testing.assert_array_equal(np.isinf(eb.lengths), np.isinf(e1.lengths))
        # singular values are accurate to ~eps·σ_max (near-singular samples reach 1e9)
        big = np.max(np.where(np.isfinite(e1.lengths), e1.lengths, 0.0), initial=1.0)
        np.testing.assert_allclose(eb.lengths, e1.lengths, rtol=1e-8, atol=1e-13 * big)
        np.testing.assert_allclose(shape_matrix(eb), shape_matrix(e1), rtol=1e-7,
                                   atol=1e-9 * (1 + np.abs(shape_matrix(e1)).max()))
        scale = 1 + np.abs(one.jbar).max()
        np.testing.assert_allclose(res.jbar[i], one.jbar, rtol=1e-7, atol=1e-9 * scale)
        np.testing.assert_allclose(res.manipulability_jacobian[i], one.manipulability_jacobian,
                                   rtol=1e-7, atol=1e-9 * scale)
        for name in ("n_unstable", "n_degenerate", "n_passive_internal", "n_infeasible_active",
                     "n_hyperstatic", "n_redundant_constraints", "closed_form_valid"):
            assert getattr(res, name)[i] == getattr(one, name), name
        check_decisions(res, one, i)
        st1 = one.statics(f)
        np.testing.assert_allclose(stat.unresisted[i], st1.unresisted, atol=1e-9)
        np.testing.assert_allclose(stat.tau[i], st1.tau, rtol=1e-6, atol=1e-8 * scale * (1 + abs(f).max()))


def check_decisions(res, one, i):
    """Every decision of configuration ``i`` of a batched analysis against the dense
    engine's: the same rank; the same singular values, except where a fast path proved a
    full rank by bounds (``J_C``, ``J_Cp``): there the one value it reports is a lower
    bound of the smallest singular value, its scale an upper bound of ``σ_max(J_C)``, and
    its margin at least the fast-path margin and at most the dense engine's; likewise
    where the passive-internal-motion path (``J_Cp`` wide) proved ``J_Tp N(J_Cp)`` zero:
    the one value it reports bounds the largest singular value from above."""
    fast = bool(res._engine.regular.reshape(-1)[i]) if res.batch_shape else False
    for key, dec in res.decisions.items():
        ref = one.decisions[key]
        assert dec.rank.reshape(-1)[i] == ref.rank, key
        size = ref.singular_values.shape[-1]
        sv = dec.singular_values.reshape(int(np.prod(res.batch_shape)), size)[i]
        if fast and key in ("J_C", "J_Cp") and sv.size:
            assert np.all(np.isnan(sv[:-1])), key
            assert sv[-1] <= ref.singular_values[-1] * (1 + 1e-9), key
            assert dec.scale.reshape(-1)[i] >= ref.scale * (1 - 1e-12), key
            margin = dec.margin.reshape(-1)[i]
            assert _an.FAST_PATH_MARGIN <= margin <= ref.margin * (1 + 1e-9), key
        elif fast and key == "unstable" and sv.size and res.shape["k"] < res.shape["n_p"]:
            # the passive-internal-motion path proved rank 0 by a bound: the first value
            # bounds the largest singular value (above the dense engine's round-off)
            assert ref.rank == 0 and np.all(np.isnan(sv[1:])), key
            assert sv[0] >= ref.singular_values[0], key
            assert dec.scale.reshape(-1)[i] == pytest.approx(float(ref.scale), rel=1e-12), key
            margin = dec.margin.reshape(-1)[i]
            assert _an.FAST_PATH_MARGIN <= margin <= ref.margin, key
        else:
            np.testing.assert_allclose(sv, ref.singular_values, rtol=1e-7,
                                       atol=1e-12 * (1 + dec.scale.reshape(-1)[i]), err_msg=key)


# ------------------------------------------------------- regressions from review
def test_near_unstable_keeps_ordinary_axes():
    """Two decoupled subsystems, one near an unstable singularity (σ(J_Cp) = 1.5e-9
    relative): the other subsystem's axis (0.5, closed form) must not be zeroed by a
    threshold relative to the amplified direction."""
    eps = 1.5e-9
    jc = np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, eps]])
    jt = np.array([[0.0, 0.0, 0.5, 0.0], [0.0, 0.0, 0.0, 1.0]])
    for res in (mp.analyze(jc, jt, [0, 1]), mp.analyze(np.stack([jc, jc]), np.stack([jt, jt]),
                                                         [0, 1])[1]):
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths, [1.0 / eps, 0.5], rtol=1e-6)
        assert res.kinds == frozenset()
        # the force gauge of x equals the least torque norm that resists it (statics)
        assert res.force_ellipsoid.gauge([1.0, 0.0]) == pytest.approx(
            np.linalg.norm(res.statics([1.0, 0.0]).tau), rel=1e-9)


def test_empty_batch():
    res = mp.analyze(np.zeros((0, 1, 3)), np.zeros((0, 2, 3)), [0, 1])
    assert res.velocity_ellipsoid.lengths.shape == (0, 2)
    assert res.is_unstable.shape == (0,) and res.jbar.shape == (0, 2, 2)


def test_statics_batch_mismatch_is_an_input_error():
    res = mp.analyze(np.zeros((3, 0, 2)), np.tile(np.eye(2), (3, 1, 1)), [0, 1])
    with pytest.raises(mp.InputError, match=r"f_T batch shape \(4,\) does not broadcast with the "
                                            r"analysis batch shape \(3,\)"):
        res.statics(np.ones((4, 2)))
    with pytest.raises(mp.InputError, match=r"tau batch shape \(4,\) does not broadcast"):
        res.forces_from_torques(np.ones((4, 2)))
    assert res.statics(np.ones(2)).tau.shape == (3, 2)


@pytest.mark.parametrize("weight", [None, [1.0, 9.0], [[2.0, 0.5], [0.5, 1.0]]])
def test_over_actuated_witness_does_not_depend_on_weights(weight):
    # two actives pushing one passive slider (θ̇2 = θ̇0 = θ̇1)
    jc = np.array([[-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]])
    jt = np.array([[0.0, 0.0, 1.0]])
    res = mp.analyze(jc, jt, [0, 1], active_weight=weight)
    (over,) = [f for f in res.singularities if f.kind is K.OVER_ACTUATED]
    # reference: R(J_Caᵀ N(J_Cpᵀ)) with scipy
    ref = sla.orth(jc[:, :2].T @ sla.null_space(jc[:, 2:].T))
    assert abs(abs(float(ref[:, 0] @ over.basis[:, 0])) - 1.0) < 1e-12
    # torques in the basis do no work on any feasible motion
    for qd in sla.null_space(jc).T:
        assert abs(over.basis[:, 0] @ qd[:2]) < 1e-12
    assert int(res.n_infeasible_active) == res.internal_forces.actuated.shape[1]


def test_over_actuation_and_actuated_internal_forces_are_one_decision():
    from manipulability.mechanisms.planar_platform import fig8_configurations

    for delta in (3e-9, 1e-8, 1e-6):
        res = fig8_configurations([delta])[0].jacobians().analyze()
        assert int(res.n_infeasible_active) == res.internal_forces.actuated.shape[1]
        assert (K.OVER_ACTUATED in res.kinds) == (res.internal_forces.actuated.shape[1] > 0)


@st.composite
def singular_or_general_mechanisms(draw):
    """General mechanisms, half of them with a rank-deficient J_Cp."""
    jc, jt, active = draw(general_mechanisms())
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_a = len(active)
    if draw(st.booleans()) and jc.shape[1] - n_a >= 2 and jc.shape[0]:
        jc[:, n_a + 1] = jc[:, n_a] * rng.normal()        # two dependent passive columns
    return jc, jt, active


@SETTINGS
@given(singular_or_general_mechanisms())
def test_section_iii_b_equivalence_with_the_library(mech):
    """N(J̃_Ca) = {0} ⇔ N(J_Cp) = {0}: the library's count of locked-actuator motions
    (unstable + passive internal) equals dim N(J̃_Ca) of an independent scipy J̃_C."""
    jc, jt, active = mech
    res = mp.analyze(jc, jt, active)
    n = sla.null_space(jc, rcond=1e-9) if jc.shape[0] else np.eye(jc.shape[1])
    nta = n[active]
    dim_null_tca = n.shape[1] - (np.linalg.matrix_rank(nta, tol=1e-9) if nta.size else 0)
    locked = int(res.n_unstable) + int(res.n_passive_internal)
    assert locked == dim_null_tca
    assert (locked == 0) == (dim_null_tca == 0)


@SETTINGS
@given(singular_or_general_mechanisms(), st.sampled_from([(), (1,), (3, 2)]))
def test_invariants_on_general_and_batched_mechanisms(mech, batch):
    """Annihilator choice, joint order, task-frame rotation, virtual work and the
    force/velocity reciprocity on square, tall, fat and singular mechanisms, batched."""
    jc, jt, active = mech
    rng = np.random.default_rng(11)
    tile = lambda a: np.broadcast_to(a, (*batch, *a.shape)).copy()  # noqa: E731
    res = mp.analyze(tile(jc), tile(jt), active)
    k = jc.shape[0]
    s_mat = rng.normal(size=(k, k)) + 3 * np.eye(k)
    perm = rng.permutation(jc.shape[1])
    q, _ = np.linalg.qr(rng.normal(size=(jt.shape[0],) * 2))
    variants = {
        "annihilator": (mp.analyze(tile(s_mat @ jc), tile(jt), active), np.eye(jt.shape[0])),
        "order": (mp.analyze(tile(jc[:, perm]), tile(jt[:, perm]), np.argsort(perm)[active]),
                  np.eye(jt.shape[0])),
        "rotation": (mp.analyze(tile(jc), tile(q @ jt), active), q),
    }
    for idx in np.ndindex(*batch) if batch else [()]:
        e = res.velocity_ellipsoid[idx] if batch else res.velocity_ellipsoid
        base = shape_matrix(e)
        tol = 1e-7 * (1 + np.abs(base).max())
        for name, (other, rot) in variants.items():
            eo = other.velocity_ellipsoid[idx] if batch else other.velocity_ellipsoid
            assert int(eo.n_infinite) == int(e.n_infinite), name
            assert int(eo.n_degenerate) == int(e.n_degenerate), name
            # the bounded part lies off the unstable directions, so it is unique too
            np.testing.assert_allclose(shape_matrix(eo), rot @ base @ rot.T, atol=tol,
                                       err_msg=name)
    # virtual work and reciprocity, on one configuration
    one = res[(0,) * len(batch)] if batch else res
    nul = sla.null_space(jc) if k else np.eye(jc.shape[1])
    f = rng.normal(size=jt.shape[0])
    stat = one.statics(f)
    resisted = f - stat.unresisted
    big = 1 + np.abs(one.jbar).max()
    for qd in nul.T:
        assert abs(stat.tau @ qd[active] - resisted @ (jt @ qd)) <= 1e-7 * big * (1 + abs(f).max())
    e = one.velocity_ellipsoid
    for i in range(e.dim):
        if 0 < e.lengths[i] < np.inf:
            assert abs(np.linalg.norm(one.statics(e.axes[:, i] / e.lengths[i]).tau) - 1) < 1e-6


def test_integers_beyond_the_float_range_are_input_errors():
    with pytest.raises(mp.InputError, match="J_T must contain only finite numbers; an integer is "
                                            "too large for a float"):
        mp.analyze(np.zeros((0, 1)), [[10**400]], [0])


# ------------------------------------------------------- the engine's records
# The engine keeps its state in frozen records whose fields declare a role (batched,
# single, shared, part). These tests walk the fields, so a new field is checked the
# moment it is declared.
from manipulability import analysis as _an  # noqa: E402

RECORDS = (_an._Scaling, _an._JcpFactors, _an._MotionSide, _an._ForceSide, _an._Bases,
           _an._Engine)


def _leaves(record, prefix=""):
    """(path, role, value) of every field, nested records flattened."""
    for f in dataclasses.fields(record):
        value, role = getattr(record, f.name), f.metadata[_an._ROLE]
        if role == "part":
            yield from _leaves(value, f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", role, value


def _arrays(value):
    """The arrays of a field value: itself, or a RankDecision's."""
    if isinstance(value, mp.RankDecision):
        return {"singular_values": value.singular_values, "scale": value.scale,
                "tol": value.tol, "rank": value.rank}
    return {"": value}


def _records(res):
    return {"scaling": res._scaling, "engine": res._engine}


def test_every_record_field_declares_its_role():
    defined = {c for c in vars(_an).values()
               if isinstance(c, type) and issubclass(c, _an._Record) and c is not _an._Record}
    assert defined == set(RECORDS)
    for cls in RECORDS:
        for f in dataclasses.fields(cls):
            assert f.metadata.get(_an._ROLE) in _an._ROLES, f"{cls.__name__}.{f.name}"


def test_a_record_field_without_a_role_is_refused():
    @dataclasses.dataclass(frozen=True, eq=False, kw_only=True)
    class Unmarked(_an._Record):
        x: np.ndarray

    with pytest.raises(TypeError, match=r"Unmarked\.x has no engine role"):
        Unmarked(x=np.zeros(2))


def mixed_batch(rng, n_a, n_p, k, m, batch):
    """(J_C, J_T) over ``batch`` mixing regular, near-singular and singular J_Cp."""
    count, n = int(np.prod(batch)), n_a + n_p
    jc = rng.normal(size=(count, k, n))
    jt = rng.normal(size=(count, m, n))
    if n_p and k and count > 3:
        jc[1, :, n_a] = 0.0                            # J_Cp singular
        jc[2, :, n_a:] *= 1e-7                         # near-singular but regular
        if n_p >= 2:
            jc[3, :, n_a + 1] = 0.5 * jc[3, :, n_a]    # two dependent passive columns
    return jc.reshape(*batch, k, n), jt.reshape(*batch, m, n)


def check_records_per_configuration(jc, jt, active, **kw):
    """Every field of every record of a batched analysis against the analyses of each
    configuration: batched fields lead with the batch shape and hold, at each index,
    exactly what the same engine gives that configuration alone (and, off the regular
    fast path, exactly the unbatched oracle's value; on the passive-internal-motion
    path, the same ranks); single-configuration fields are
    absent; shared fields equal the oracle's."""
    res = mp.analyze(jc, jt, active, **kw)
    batch, nb = res.batch_shape, len(res.batch_shape)
    assert batch
    for idx in np.ndindex(*batch):
        alone = mp.analyze(jc[idx][None], jt[idx][None], active, **kw)   # same engine path
        oracle = mp.analyze(jc[idx], jt[idx], active, **kw)              # the general engine
        regular = bool(res._engine.regular[idx])
        # the passive-internal-motion path (J_Cp wide) chooses its internal columns on
        # the batch's first configuration: its values are the same engine's up to that
        # choice (compared with the dense engine by test_internal_path), its ranks exact
        internal = regular and res.shape["k"] < res.shape["n_p"]
        for key, record in _records(res).items():
            rows = zip(_leaves(record), _leaves(_records(alone)[key]),
                       _leaves(_records(oracle)[key]), strict=True)
            for (path, role, value), (_, _, v_alone), (_, _, v_oracle) in rows:
                if role == "single":
                    assert value is None and v_oracle is not None, path
                    continue
                if role == "shared":
                    for name, arr in _arrays(value).items():
                        np.testing.assert_array_equal(arr, _arrays(v_oracle)[name], err_msg=path)
                    continue
                assert role == "batched", path
                for name, arr in _arrays(value).items():
                    where = f"{key}.{path}.{name}"
                    ref = _arrays(v_oracle)[name]
                    assert arr.shape[:nb] == batch, where
                    assert arr.shape[nb:] == np.shape(ref), where
                    decision = any(part.startswith("d_") for part in path.split("."))
                    if internal and decision and name != "rank":
                        # proved by bounds that depend on the batch's choice of internal
                        # columns (check_decisions holds them against the dense engine)
                        assert np.shape(arr[idx]) == np.shape(_arrays(v_alone)[name][0])
                    elif internal and name != "rank":
                        # the batch's choice of internal columns moves the last bits
                        np.testing.assert_allclose(arr[idx], _arrays(v_alone)[name][0],
                                                   rtol=1e-9, atol=1e-12, err_msg=where)
                    else:
                        np.testing.assert_array_equal(arr[idx], _arrays(v_alone)[name][0],
                                                      err_msg=where)
                    # off the fast path: the oracle's values; on it: the oracle's decisions
                    if not regular or name == "rank":
                        np.testing.assert_array_equal(arr[idx], ref, err_msg=where)
        # and the lazily computed constraint forces per task wrench (statics)
        np.testing.assert_array_equal(res._f_c_per_task[idx], alone._f_c_per_task[0])
        if not regular:
            np.testing.assert_array_equal(res._f_c_per_task[idx], oracle._f_c_per_task)
    return res


@pytest.mark.parametrize("batch", [(6,), (3, 2), (2, 1, 3)])
@pytest.mark.parametrize(("n_a", "n_p", "k", "m"),
                         [(2, 3, 3, 2), (3, 2, 2, 3), (1, 0, 0, 1), (2, 2, 3, 2), (2, 3, 2, 2)])
@pytest.mark.parametrize("weighted", [False, True])
def test_record_fields_match_per_configuration_on_a_mixed_batch(batch, n_a, n_p, k, m, weighted):
    rng = np.random.default_rng(5)
    jc, jt = mixed_batch(rng, n_a, n_p, k, m, batch)
    perm = rng.permutation(n_a + n_p)
    active = np.argsort(perm)[:n_a]
    kw = {"active_weight": rng.uniform(0.5, 2.0, n_a), "task_weight": rng.uniform(0.5, 2, m)} \
        if weighted else {}
    res = check_records_per_configuration(jc[..., perm], jt[..., perm], active, **kw)
    if k == n_p and n_p:   # the batch really mixes both engines
        assert res._engine.regular.any() and not res._engine.regular.all()


@SETTINGS
@given(singular_or_general_mechanisms(), st.sampled_from([(4,), (2, 2)]))
def test_record_fields_match_per_configuration_on_random_mechanisms(mech, batch):
    jc, jt, active = mech
    rng = np.random.default_rng(int(abs(jc).sum() * 1e6) % 2**32)
    count = int(np.prod(batch))
    jcb = jc + 0.1 * rng.normal(size=(count, *jc.shape))
    jtb = jt + 0.1 * rng.normal(size=(count, *jt.shape))
    n_a = len(active)
    if jc.shape[1] > n_a and jc.shape[0]:
        jcb[0, :, n_a] = 0.0                 # a singular J_Cp among the others
    check_records_per_configuration(jcb.reshape(*batch, *jc.shape),
                                    jtb.reshape(*batch, *jt.shape), active)


@pytest.mark.parametrize("batch", [(), (4,)])
def test_every_record_array_is_read_only(batch):
    rng = np.random.default_rng(2)
    jc, jt = mixed_batch(rng, 2, 3, 3, 2, batch or (1,))
    if not batch:
        jc, jt = jc[0], jt[0]
    res = mp.analyze(jc, jt, [0, 1], active_weight=[1.0, 2.0])
    res.statics([1.0, 0.5])
    seen = 0
    records = dict(_records(res))
    if res._engine.bases is not None:
        records["bases"] = res._engine.bases
    for record in records.values():
        for path, _, value in _leaves(record):
            if value is None or isinstance(value, _an._Record):
                continue
            for name, arr in _arrays(value).items():
                if isinstance(arr, np.generic):   # a numpy scalar is immutable
                    continue
                assert isinstance(arr, np.ndarray), path
                assert not arr.flags.writeable, f"{path}.{name}"
                seen += 1
    assert seen > 20
    assert not res._f_c_per_task.flags.writeable
    with pytest.raises(dataclasses.FrozenInstanceError):
        res._engine.motion.lengths = np.zeros(2)  # type: ignore[misc]


def test_internal_forces_is_a_frozen_record_of_read_only_bases():
    # hyperstatic and over-actuated: two actives pushing one passive slider
    jc = np.array([[-1.0, 0.0, 1.0], [0.0, -1.0, 1.0], [-2.0, 0.0, 2.0]])
    res = mp.analyze(jc, np.array([[0.0, 0.0, 1.0]]), [0, 1])
    forces = res.internal_forces
    assert isinstance(forces, mp.analysis.InternalForces)
    k = jc.shape[0]
    assert forces.all.shape == (k, int(res.n_hyperstatic)) == (k, 2)
    assert forces.actuated.shape == (k, int(res.n_infeasible_active)) == (k, 1)
    assert forces.indeterminate.shape == (k, int(res.n_redundant_constraints)) == (k, 1)
    # actuated and indeterminate split N(J_Cpᵀ) orthogonally
    both = np.hstack([forces.actuated, forces.indeterminate])
    np.testing.assert_allclose(both.T @ both, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(forces.all @ forces.all.T, both @ both.T, atol=1e-12)
    np.testing.assert_allclose(jc[:, 2:].T @ forces.all, 0.0, atol=1e-12)
    np.testing.assert_allclose(jc.T @ forces.indeterminate, 0.0, atol=1e-12)
    for arr in (forces.all, forces.actuated, forces.indeterminate):
        assert not arr.flags.writeable
    with pytest.raises(dataclasses.FrozenInstanceError):
        forces.all = np.zeros((3, 0))  # type: ignore[misc]


def test_statics_factors_are_computed_only_when_statics_are_asked_for():
    rng = np.random.default_rng(4)
    jc, jt = mixed_batch(rng, 2, 3, 3, 2, (5,))
    res = mp.analyze(jc, jt, [0, 1])
    _ = res.velocity_ellipsoid, res.decisions, res.jbar
    assert "_f_c_per_task" not in vars(res)
    res.statics([1.0, 0.0])
    assert "_f_c_per_task" in vars(res)


@SETTINGS
@given(singular_or_general_mechanisms(), st.integers(0, 2**32 - 1))
def test_batched_analysis_equals_per_configuration_analyses(mech, seed):
    """A batch mixing the drawn mechanism with perturbed, singular and near-singular
    copies: every public result equals that of the analysis of each configuration."""
    jc, jt, active = mech
    rng = np.random.default_rng(seed)
    n_a, (k, n), m = len(active), jc.shape, jt.shape[0]
    count = 5
    jcb = jc + 0.2 * rng.normal(size=(count, k, n))
    jtb = jt + 0.2 * rng.normal(size=(count, m, n))
    jcb[0], jtb[0] = jc, jt
    if n > n_a and k:
        jcb[1, :, n_a] = 0.0
        jcb[2, :, n_a:] *= 1e-7
    res = mp.analyze(jcb, jtb, active)
    f = rng.normal(size=m)
    tau = rng.normal(size=n_a)
    stat, sol = res.statics(f), res.forces_from_torques(tau)
    for i in range(count):
        one = mp.analyze(jcb[i], jtb[i], active)
        for name in ("n_unstable", "n_degenerate", "n_passive_internal", "n_infeasible_active",
                     "n_hyperstatic", "n_redundant_constraints", "closed_form_valid",
                     "is_under_constrained", "is_singular"):
            assert getattr(res, name)[i] == getattr(one, name), name
        assert res[i].kinds == one.kinds
        for key, dec in res.decisions.items():
            assert dec.rank[i] == one.decisions[key].rank, key
        e1, eb = one.velocity_ellipsoid, res.velocity_ellipsoid[i]
        big = np.max(np.where(np.isfinite(e1.lengths), e1.lengths, 0.0), initial=1.0)
        np.testing.assert_array_equal(np.isinf(eb.lengths), np.isinf(e1.lengths))
        np.testing.assert_allclose(eb.lengths, e1.lengths, rtol=1e-8, atol=1e-12 * big)
        np.testing.assert_allclose(shape_matrix(eb), shape_matrix(e1), rtol=1e-7,
                                   atol=1e-9 * (1 + np.abs(shape_matrix(e1)).max()))
        scale = 1 + np.abs(one.jbar).max()
        np.testing.assert_allclose(res.jbar[i], one.jbar, rtol=1e-7, atol=1e-9 * scale)
        st1 = one.statics(f)
        np.testing.assert_allclose(stat.unresisted[i], st1.unresisted, atol=1e-9 * (1 + abs(f).max()))
        np.testing.assert_allclose(stat.tau[i], st1.tau, rtol=1e-6,
                                   atol=1e-8 * scale * (1 + abs(f).max()))
        sol1 = one.forces_from_torques(tau)
        np.testing.assert_array_equal(sol.n_indeterminate[i], sol1.n_indeterminate)
        # indexing re-analyses the configuration alone: exactly the per-configuration result
        sub = res[i]
        np.testing.assert_array_equal(sub.velocity_ellipsoid.lengths, e1.lengths)
        np.testing.assert_array_equal(sub.jbar, one.jbar)
        np.testing.assert_array_equal(sub.statics(f).tau, st1.tau)
