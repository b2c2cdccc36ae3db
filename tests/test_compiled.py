"""The compiled, batched multibody path against the per-configuration reference.

Source of the expected values: ``tests/reference_multibody.py``, the
per-configuration implementation the compiled model replaced (an independent
oracle: 4×4 poses walked in Python, the SE(3) right Jacobian by a matrix
exponential). Every built-in model of the registry that has a mechanism is
checked on random batches of shapes ``()``, ``(7,)`` and ``(3, 4)``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from manipulability import models
from manipulability.errors import AssemblyError, InputError
from manipulability.multibody import library as lib
from manipulability.spatial import exp_rotation, log_rotation, right_jacobian
from manipulability.system import System
from reference_multibody import ReferenceMechanism, _right_jacobian
from test_multibody import CONTACT_CASES, CONTACT_IDS, _contact_pair

SHAPES = [(), (7,), (3, 4)]


def _models():
    out = []
    for name in models.names():
        p = models.get(name)
        mech = getattr(p, "mechanism", None)
        if mech is None or not hasattr(mech, "compile"):
            continue
        q = getattr(p, "q", None)
        if q is None:
            q = p.configuration
        out.append((name, mech, np.asarray(q, dtype=float)))
    return out


MODELS = _models()
IDS = [m[0] for m in MODELS]


def _batch(q0, shape, rng, scale=0.05):
    return q0 + scale * rng.standard_normal((*shape, q0.size))


def test_the_registry_has_mechanisms_to_check():
    assert len(MODELS) >= 10
    assert {"gough-stewart-6-6", "delta", "five-bar", "quadruped"} <= set(IDS)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
@pytest.mark.parametrize(("name", "mech", "q0"), MODELS, ids=IDS)
def test_jacobians_and_residuals_equal_the_reference(name, mech, q0, shape):
    rng = np.random.default_rng(IDS.index(name) * 10 + len(shape))
    q = _batch(q0, shape, rng)
    ref = ReferenceMechanism(mech)
    sys_ = mech.jacobians(q)
    assert isinstance(sys_, System)
    assert sys_.batch_shape == shape and sys_.mechanism is mech
    assert sys_.J_C.shape == (*shape, sys_.k, mech.n)
    res = mech.residual(q)
    poses = mech.forward(q)
    flat = q.reshape(-1, mech.n)
    for i, qi in enumerate(flat):
        at = np.unravel_index(i, shape) if shape else ()
        r = ref.jacobians(qi)
        np.testing.assert_allclose(sys_.J_C[at], r.J_C, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sys_.J_T[at], r.J_T, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sys_.residual[at], r.residual, rtol=0, atol=1e-12)
        for key, value in ref.residual(qi).items():
            np.testing.assert_allclose(np.asarray(res[key])[at], value, rtol=0, atol=1e-12)
        for body, t in ref.forward(qi).items():
            np.testing.assert_allclose(poses[body][at], t, rtol=0, atol=1e-12)
    # the structure the reference reported, now as blocks of the System
    r = ref.jacobians(flat[0])
    assert sys_.rows_of("loop") == dict(r.loop_rows)
    assert sys_.rows_of("contact") == dict(r.contact_rows)
    assert sys_.columns_of("joint") == dict(r.joint_columns)
    assert sys_.columns_of("contact") == dict(r.contact_columns)
    assert sys_.joint_labels == r.joint_labels and sys_.task_labels == r.task_labels
    np.testing.assert_array_equal(sys_.active, r.active)
    assert not sys_.J_C.flags.writeable and not poses[mech.ground].flags.writeable


@pytest.mark.parametrize(("name", "mech", "q0"), MODELS[:6], ids=IDS[:6])
def test_body_jacobian_task_pose_and_rates_between_batched(name, mech, q0):
    rng = np.random.default_rng(3)
    q = _batch(q0, (2, 3), rng)
    ref = ReferenceMechanism(mech)
    body = mech.task.body
    jb = mech.body_jacobian(q, body, point=(0.1, -0.2, 0.3))
    point, rot = mech.task_pose(q)
    q1 = _batch(q0, (2, 3), rng)
    rates = mech.rates_between(q, q1)
    for at in np.ndindex(2, 3):
        np.testing.assert_allclose(jb[at], ref.body_jacobian(q[at], body,
                                                             point=(0.1, -0.2, 0.3)),
                                   rtol=0, atol=1e-12)
        p, rr = ref.task_pose(q[at])
        np.testing.assert_allclose(point[at], p, rtol=0, atol=1e-12)
        np.testing.assert_allclose(rot[at], rr, rtol=0, atol=1e-12)
        np.testing.assert_allclose(rates[at], ref.rates_between(q[at], q1[at]), rtol=0,
                                   atol=1e-12)


def _ref_assemble(ref, q, av):
    try:
        return ref.assemble(q, active_values=av)
    except AssemblyError:
        return None


@pytest.mark.parametrize(("kind", "extra"), CONTACT_CASES, ids=CONTACT_IDS)
def test_every_contact_type_equals_the_reference_away_from_w_zero(kind, extra):
    """Contacts at random configurations with large contact coordinates (closed and
    not): the compiled rows and residuals are the reference's."""
    rng = np.random.default_rng(21)
    mech, q0, _ = _contact_pair(kind, extra, rng)
    q = q0 + 0.3 * rng.standard_normal((5, mech.n))
    q[0] = q0
    ref = ReferenceMechanism(mech)
    sys_ = mech.jacobians(q)
    res = mech.residual(q)
    for i, qi in enumerate(q):
        r = ref.jacobians(qi)
        np.testing.assert_allclose(sys_.J_C[i], r.J_C, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sys_.residual[i], r.residual, rtol=0, atol=1e-12)
        np.testing.assert_allclose(res["c"][i], ref.residual(qi)["c"], rtol=0, atol=1e-12)
    assert sys_.residual[0] < 1e-12 < sys_.residual[1]


@pytest.mark.parametrize(("name", "mech", "q0"),
                         [m for m in MODELS if m[1].active_mask.any() and (m[1].loops
                          or m[1].contacts)], ids=lambda v: v if isinstance(v, str) else "")
def test_batched_assembly_converges_where_the_single_one_does_and_to_the_same_q(name, mech,
                                                                                  q0):
    rng = np.random.default_rng(5)
    act = mech.active_mask
    av = q0[act] + 0.03 * rng.standard_normal((6, int(act.sum())))
    guess = q0 + 0.01 * rng.standard_normal(q0.size)
    out = mech.assemble(guess, active_values=av)
    assert out.batch_shape == (6,) and out.converged.shape == (6,)
    assert out.converged.dtype == bool and out.iterations.dtype.kind == "i"
    assert not out.q.flags.writeable
    ref = ReferenceMechanism(mech)
    for i in range(6):
        single = _ref_assemble(ref, guess, av[i])
        assert bool(out.converged[i]) == (single is not None)
        if single is not None:
            np.testing.assert_allclose(out.q[i], single.q, rtol=0, atol=1e-8)
            assert out.residual[i] <= 1e-10
            # the same iterations as alone
            assert out.iterations[i] == single.iterations


def test_an_unreachable_configuration_is_flagged_and_the_others_are_unaffected():
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.2, 1.3))
    act = mech.active_mask
    av = np.stack([q0[act], q0[act] + 0.05, np.array([np.pi, 0.0]), q0[act] - 0.05])
    out = mech.assemble(q0, active_values=av)
    np.testing.assert_array_equal(out.converged, [True, True, False, True])
    assert out.residual[2] > 1e-3 and out.loop_residuals["P"][2] > 1e-3
    ref = ReferenceMechanism(mech)
    for i in (0, 1, 3):
        np.testing.assert_allclose(out.q[i], ref.assemble(q0, active_values=av[i]).q,
                                   rtol=0, atol=1e-9)
    with pytest.raises(AssemblyError, match=r"cannot be assembled.*P: .*\(configuration "
                                            r"\(2,\) of the batch, 1 of 4 failed\)"):
        mech.assemble(q0, active_values=av, strict=True)
    # one configuration: today's error
    with pytest.raises(AssemblyError, match=r"cannot be assembled.*P: "):
        mech.assemble(q0, active_values=av[2])
    single = mech.assemble(q0, active_values=av[2], strict=False)
    assert single.converged is False and single.residual > 1e-3


def test_batched_assemble_task_matches_the_single_one():
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.2, 1.3))
    targets = np.array([[0.2, 1.3, 0.0], [0.25, 1.25, 0.0], [5.0, 5.0, 0.0], [0.1, 1.35, 0.0]])
    out = mech.assemble_task(q0 + 0.05, position=targets)
    np.testing.assert_array_equal(out.converged, [True, True, False, True])
    ref = ReferenceMechanism(mech)
    for i in (0, 1, 3):
        single = ref.assemble_task(q0 + 0.05, position=targets[i])
        np.testing.assert_allclose(out.q[i], single.q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(mech.task_pose(out.q[[0, 1, 3]])[0][:, :2],
                               targets[[0, 1, 3], :2], atol=1e-10)


def test_batched_assemble_task_with_rotations_gough_stewart():
    from manipulability.mechanisms.stewart import GoughStewart

    gs = GoughStewart.paper_iv_c()
    b, p = np.asarray(gs.base_anchors), np.asarray(gs.platform_anchors)
    mech = lib.gough_stewart(b, p, task_point=(0.0, 0.0, 0.0),
                             components=("wx", "wy", "wz", "vx", "vy", "vz"))
    home = GoughStewart.paper_iv_c_home_position(1.0)
    q0 = lib.gough_stewart_configuration(b, p, home, np.eye(3))
    rng = np.random.default_rng(6)
    pos = home + rng.uniform(-0.05, 0.05, (2, 2, 3))
    rot = exp_rotation(rng.uniform(-0.1, 0.1, (2, 2, 3)))
    out = mech.assemble_task(q0, position=pos, rotation=rot)
    assert out.converged.all()
    point, r = mech.task_pose(out.q)
    np.testing.assert_allclose(point, pos, atol=1e-10)
    np.testing.assert_allclose(r, rot, atol=1e-10)
    legs = out.q[..., [mech.joint_columns[f"d{k}"].start for k in range(1, 7)]]
    for at in np.ndindex(2, 2):
        np.testing.assert_allclose(legs[at], gs.leg_lengths(pos[at], rot[at]), atol=1e-9)


def test_continuation_along_a_path_and_the_rows_of_a_grid():
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.2, 1.3))
    act = mech.active_mask
    # a path of active values moving away from the guess: each point starts from the
    # previous solution
    steps = np.linspace(0.0, 0.6, 13)[:, None] * np.array([1.0, -1.0])
    path = q0[act] + steps
    out = mech.assemble(q0, active_values=path, continuation=True)
    assert out.converged.all()
    ref = ReferenceMechanism(mech)
    prev = q0
    for i in range(len(path)):
        single = ref.assemble(prev, active_values=path[i])
        np.testing.assert_allclose(out.q[i], single.q, rtol=0, atol=1e-9)
        prev = single.q
    # a grid: rows walked in order, vectorised along the second axis
    grid = q0[act] + np.stack(np.meshgrid(np.linspace(0, 0.4, 5), np.linspace(-0.2, 0.2, 3),
                                          indexing="ij"), axis=-1)
    out = mech.assemble(q0, active_values=grid, continuation=True)
    assert out.batch_shape == (5, 3) and out.converged.all()
    np.testing.assert_allclose(max(np.max(v) for v in mech.residual(out.q).values()), 0.0,
                               atol=1e-10)


def test_batch_input_errors_are_clear():
    mech = lib.five_bar()
    with pytest.raises(InputError, match=r"q must have shape \(\*batch, 4\)"):
        mech.jacobians(np.zeros((3, 5)))
    with pytest.raises(InputError, match=r"q must contain only finite numbers; found nan at index "
                                         r"\[1, 2\] \(q3\)"):
        mech.jacobians(np.where(np.arange(8).reshape(2, 4) == 6, np.nan, 0.0))
    with pytest.raises(InputError, match="do not broadcast"):
        mech.assemble(np.zeros((3, 4)), active_values=np.zeros((2, 2)))
    with pytest.raises(InputError, match=r"active_values must have shape \(\*batch, 2\)"):
        mech.assemble(mech.zero(), active_values=np.zeros((2, 3)))


def test_mechanism_jacobians_is_a_deprecated_alias_of_system():
    import manipulability.multibody as mb

    with pytest.warns(DeprecationWarning, match="rows_of"):
        alias = mb.MechanismJacobians
    assert alias is System
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert mb.Mechanism.compile is not None


def test_compile_is_cached_and_immutable():
    mech = lib.delta_robot()
    cm = mech.compile()
    assert mech.compile() is cm
    with pytest.raises(ValueError, match="read-only"):
        cm.loop_sign[0, 0] = 2.0
    # the relative Jacobian's signed column mask: +1 on the child path, -1 on the parent's
    assert set(np.unique(cm.loop_sign)) <= {-1.0, 0.0, 1.0}


# --------------------------------------------------------------- spatial additions
@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-4, 0.05, 0.1999, 0.2001, 0.7, 2.0, 3.1])
def test_right_jacobian_closed_form_equals_the_exponential_series(angle):
    rng = np.random.default_rng(7)
    xi = rng.standard_normal((5, 6))
    xi[:, :3] *= angle / np.linalg.norm(xi[:, :3], axis=1, keepdims=True)
    got = right_jacobian(xi)
    for i in range(5):
        np.testing.assert_allclose(got[i], _right_jacobian(xi[i]), rtol=0, atol=1e-14)


def test_right_jacobian_is_the_derivative_of_the_exponential():
    from manipulability.spatial import exp_twist, invert_transform, log_transform

    rng = np.random.default_rng(8)
    xi, d = rng.standard_normal(6), rng.standard_normal(6)
    h = 1e-6
    fd = log_transform(invert_transform(exp_twist(xi)) @ exp_twist(xi + h * d)) / h
    np.testing.assert_allclose(right_jacobian(xi) @ d, fd, atol=1e-5)


def test_exp_and_log_rotation_are_inverse_and_batched():
    rng = np.random.default_rng(9)
    phi = rng.standard_normal((3, 4, 3))
    phi *= rng.uniform(0, 3.0, (3, 4, 1)) / np.linalg.norm(phi, axis=-1, keepdims=True)
    r = exp_rotation(phi)
    assert r.shape == (3, 4, 3, 3)
    np.testing.assert_allclose(log_rotation(r), phi, atol=1e-12)
    with pytest.raises(InputError):
        log_rotation(np.ones((3, 3)))
