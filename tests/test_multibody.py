"""Tests of manipulability.multibody: kinematics, cut-joint constraints, assembly.

Sources of the expected values: finite differences of the forward kinematics and of
the closure residual; the definition of an annihilator (W S = 0, rank 6 − dof).
"""

from __future__ import annotations

import numpy as np
import pytest

from manipulability.errors import AssemblyError, InputError, ModelError
from manipulability.multibody import (
    JOINT_DOF,
    Contact,
    Joint,
    LoopClosure,
    Mechanism,
    Task,
    plane_basis,
)
from manipulability.multibody import library as lib
from manipulability.spatial import exp_twist, log_transform, make_transform, rotation_about

X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)


def _random_pose(rng):
    return make_transform(rotation_about(rng.standard_normal(3), rng.uniform(-2, 2)),
                         rng.standard_normal(3))


def _all_types_chain(rng):
    """A serial chain with one joint of every type, random origins and axes."""
    bodies, joints, parent = [], [], "ground"
    for i, kind in enumerate(JOINT_DOF):
        child = f"b{i}"
        bodies.append(child)
        joints.append(Joint(f"j{i}", kind, parent, child, _random_pose(rng),
                            rng.standard_normal(3), rng.standard_normal(3),
                            active=i % 2 == 0, child_origin=_random_pose(rng)))
        parent = child
    return Mechanism(bodies, joints, (), Task(parent, rng.standard_normal(3)))


def _perturb(mech, q, i, h):
    """q moved by rate h along coordinate i (the rotation of spherical and floating
    joints: R <- exp(h e) R)."""
    out = q.copy()
    types = {jj.name: jj.type for jj in mech.joints}
    for j, sl in mech.joint_columns.items():
        if types[j] in ("spherical", "floating") and sl.start <= i < sl.start + 3:
            rot = slice(sl.start, sl.start + 3)
            r0 = exp_twist(np.concatenate([q[rot], np.zeros(3)]))
            e = np.zeros(6)
            e[i - sl.start] = h
            out[rot] = log_transform(exp_twist(e) @ r0)[:3]
            return out
    out[i] += h
    return out


def _closure_residual(mech, q):
    """The spatial closure residual vector (loops, then contacts) at one q."""
    cm = mech.compile()
    return cm.closure(cm.kinematics(np.asarray(q, dtype=float)[None]))[0][0]


def _fd_twist(t0, t1, h):
    """World twist [ω; v at world origin] taking pose t0 to t1 in time h."""
    w = log_transform(t1 @ np.linalg.inv(t0))
    return w / h


def test_body_jacobian_matches_finite_differences_for_every_joint_type():
    rng = np.random.default_rng(0)
    mech = _all_types_chain(rng)
    q = rng.uniform(-1, 1, mech.n)
    body = mech.task.body
    jac = mech.body_jacobian(q, body)
    h = 1e-6
    for i in range(mech.n):
        tp = mech.forward(_perturb(mech, q, i, h))[body]
        tm = mech.forward(_perturb(mech, q, i, -h))[body]
        fd = _fd_twist(tm, tp, 2 * h)
        origin = mech.forward(q)[body][:3, 3]
        fd[3:] += np.cross(fd[:3], origin)
        np.testing.assert_allclose(jac[:, i], fd, atol=1e-6)


def test_task_jacobian_is_velocity_of_task_point():
    rng = np.random.default_rng(1)
    mech = _all_types_chain(rng)
    q = rng.uniform(-1, 1, mech.n)
    jt = mech.jacobians(q).J_T
    h = 1e-6
    body, point = mech.task.body, mech.task.point
    for i in range(mech.n):
        tp = mech.forward(_perturb(mech, q, i, h))[body]
        tm = mech.forward(_perturb(mech, q, i, -h))[body]
        vp = (tp[:3, :3] @ point + tp[:3, 3] - tm[:3, :3] @ point - tm[:3, 3]) / (2 * h)
        np.testing.assert_allclose(jt[3:, i], vp, atol=1e-6)


def _closed_loop(kind, rng):
    """Body b on a 6-DOF chain (3 prismatic + spherical); a cut joint of ``kind``
    between the ground and b, closed at the random configuration q."""
    joints = (
        Joint("px", "prismatic", "ground", "l1", axis=X),
        Joint("py", "prismatic", "l1", "l2", axis=Y),
        Joint("pz", "prismatic", "l2", "l3", axis=Z),
        Joint("s", "spherical", "l3", "b"),
    )
    free = Mechanism(("l1", "l2", "l3", "b"), joints, (), Task("b"))
    q = rng.uniform(-1, 1, 6)
    fb_local = _random_pose(rng)
    fa = free.forward(q)["b"] @ fb_local
    axis, axis2 = rng.standard_normal(3), rng.standard_normal(3)
    if kind == "universal":
        axis2 = np.cross(axis, rng.standard_normal(3))  # closed: axis ⟂ axis2
    loop = LoopClosure("cut", kind, "ground", "b", fa, fb_local, axis, axis2)
    return Mechanism(("l1", "l2", "l3", "b"), joints, (loop,), Task("b")), q, loop


@pytest.mark.parametrize("kind", [k for k in JOINT_DOF if k != "floating"])
def test_cut_joint_rows_annihilate_its_motion_and_are_the_residual_derivative(kind):
    rng = np.random.default_rng(2)
    mech, q, loop = _closed_loop(kind, rng)
    assert max(mech.residual(q).values()) < 1e-12
    jc = mech.jacobians(q).J_C
    assert jc.shape == (6 - JOINT_DOF[kind], 6)
    # derivative of the residual (finite differences) equals J_C
    h = 1e-6
    for i in range(6):
        fd = (_closure_residual(mech, _perturb(mech, q, i, h))
              - _closure_residual(mech, _perturb(mech, q, i, -h))) / (2 * h)
        np.testing.assert_allclose(jc[:, i], fd, atol=1e-6)
    # W S = 0: chain rates producing an allowed relative twist satisfy J_C x = 0
    poses = mech.forward(q)
    fa = poses["ground"] @ loop.origin
    loop_joint = Joint("cut", kind, "ground", "b", axis=loop.axis, axis2=loop.axis2)
    _, s = loop_joint.motion(np.zeros(JOINT_DOF[kind]))
    jb_at = mech.body_jacobian(q, "b", point=loop.child_origin[:3, 3])
    ra = fa[:3, :3]
    s_world = np.vstack([ra @ s[:3], ra @ s[3:]])
    if s.shape[1]:
        x = np.linalg.solve(jb_at, s_world)
        np.testing.assert_allclose(jc @ x, 0.0, atol=1e-10)
    # rows orthonormal in the relative-twist space: W = J_C (J_b at fb)^-1
    w = jc @ np.linalg.inv(jb_at)
    np.testing.assert_allclose(w @ w.T, np.eye(w.shape[0]), atol=1e-10)


def _fd_assembly_check(mech, q, rng, *, h=1e-5):
    act = mech.active_mask
    da = rng.standard_normal(int(act.sum()))
    qp = mech.assemble(q, active_values=q[act] + h * da, tol=1e-14).q
    qm = mech.assemble(q, active_values=q[act] - h * da, tol=1e-14).q
    v = mech.rates_between(qm, qp) / (2 * h)
    jac = mech.jacobians(q)
    np.testing.assert_allclose(v[act], da, atol=1e-8)
    scale = max(1.0, float(np.abs(v).max()))
    np.testing.assert_allclose(jac.J_C @ v, 0.0, atol=1e-6 * scale)
    # the task velocity of the assembled motion is J̄_T times the active rates
    res = jac.analyze()
    np.testing.assert_allclose(jac.J_T @ v, res.jbar @ da, atol=1e-6 * scale)


def test_assembled_jc_annihilates_assembled_motions_five_bar():
    mech = lib.five_bar()
    q = lib.five_bar_configuration(mech, (0.2, 1.3))
    _fd_assembly_check(mech, q, np.random.default_rng(3))


def test_assembled_jc_annihilates_assembled_motions_stewart():
    from manipulability.mechanisms.stewart import GoughStewart

    gs = GoughStewart.paper_iv_c()
    b, p = np.asarray(gs.base_anchors), np.asarray(gs.platform_anchors)
    mech = lib.gough_stewart(b, p)
    q = lib.gough_stewart_configuration(b, p, (0.05, -0.02, 1.0), rotation_about(Z, 0.1))
    _fd_assembly_check(mech, q, np.random.default_rng(4))


def test_assembled_jc_annihilates_assembled_motions_octahedral_truss():
    mech = lib.octahedral_truss()
    q = lib.octahedral_configuration((0.02, 0.0, 0.8), rotation_about(X, 0.1))
    _fd_assembly_check(mech, q, np.random.default_rng(5))


def test_assembly_recovers_the_closed_form_configuration():
    mech = lib.five_bar()
    q = lib.five_bar_configuration(mech, (0.2, 1.3))
    guess = q + np.array([0.0, 0.2, 0.0, -0.15])
    out = mech.assemble(guess)
    assert out.residual < 1e-10
    np.testing.assert_allclose(out.q, q, atol=1e-9)


def test_assembly_error_names_the_loop_and_residual():
    mech = lib.five_bar()
    q = np.array([np.pi, 0.0, 0.0, 0.0])  # legs pointing apart: ends 4.4 apart > 0
    with pytest.raises(AssemblyError, match=r"cannot be assembled.*P: "):
        mech.assemble(q)


def test_python_api_errors_are_clear():
    with pytest.raises(ModelError, match="unknown joint type 'hinge'; expected one of: "
                                         "revolute, prismatic"):
        Joint("j", "hinge", "ground", "a", axis=Z)
    with pytest.raises(ModelError, match="non-zero length"):
        Joint("j", "revolute", "ground", "a", axis=(0, 0, 0))
    with pytest.raises(ModelError, match="length 3"):
        Joint("j", "revolute", "ground", "a", axis=(0, 1))
    j = Joint("j", "revolute", "ground", "a", axis=Z)
    with pytest.raises(ModelError, match=r"joint 'k'\.parent: unknown body 'b'"):
        Mechanism(("a",), (j, Joint("k", "revolute", "b", "a", axis=Z)), (), Task("a"))
    with pytest.raises(ModelError, match=r"loop 'c'\.child: unknown body 'x'"):
        Mechanism(("a",), (j,), (LoopClosure("c", "spherical", "a", "x"),), Task("a"))
    with pytest.raises(ModelError, match=r"task\.body: unknown body"):
        Mechanism(("a",), (j,), (), Task("nope"))
    with pytest.raises(ModelError, match="not the child of any joint"):
        Mechanism(("a", "b"), (j,), (), Task("a"))


def test_planar_mechanism_rejects_out_of_plane_motion():
    j = Joint("j", "revolute", "ground", "a", axis=X)
    mech = Mechanism(("a",), (j,), (), Task("a", components=("vx", "vy")), planar=True)
    with pytest.raises(ModelError, match="out of the xy plane"):
        mech.jacobians([0.3])


def test_descriptions_are_immutable():
    mech = lib.five_bar()
    with pytest.raises(AttributeError):
        mech.name = "x"  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        mech.joints[0].origin[0, 0] = 2.0


# ------------------------------------------------------------------------- contacts
CONTACT_CASES = [("point_with_friction", {"mu": 0.5}), ("frictionless_point", {}),
                 ("soft_finger", {"mu": 0.5, "torsional_mu": 0.01}), ("rigid", {}),
                 ("custom", {"motion_basis": "random"}),
                 ("custom", {"motion_basis": "screw"}),
                 ("custom", {"motion_basis": "spin-and-slide"}),
                 ("custom", {"motion_basis": "free-point"}),
                 ("planar_frictionless_point", {}), ("planar_point_with_friction", {"mu": 0.3}),
                 ("planar_pivot", {}), ("planar_rigid", {})]
CONTACT_IDS = [k + ("-" + e["motion_basis"] if "motion_basis" in e else "")
               for k, e in CONTACT_CASES]
#: Contact models whose allowed motions are not closed under composition (two
#: rotation axes): their holonomic model is exact at W = 0 only.
NON_HOLONOMIC = {"soft_finger", "custom-random"}


def contact_pose(basis, w):
    """``G(W) = Trans(V W) Rot(exp(Ω W))`` for ``Hᵀ = [Ω; V]``: the relative pose of a
    contact's child-side frame in its parent-side frame (the documented model)."""
    basis = np.asarray(basis)
    g = np.eye(4)
    g[:3, :3] = exp_twist(np.concatenate([basis[:3] @ w, np.zeros(3)]))[:3, :3]
    g[:3, 3] = basis[3:] @ w
    return g


def _custom_basis(which, rng):
    if which == "random":
        return rng.standard_normal((6, 2))
    if which == "screw":  # one screw with pitch: rotation and translation mixed
        return rng.standard_normal((6, 1))
    if which == "free-point":  # the frictionless point's motions, columns mixed
        return np.eye(6)[:, :5] @ rng.standard_normal((5, 5))
    # spin about the normal and sliding in the tangent plane, columns mixed
    return np.array([[0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0]]).T \
        @ rng.standard_normal((3, 3))


def _contact_pair(kind, extra, rng):
    """Body a on a revolute, body b free (floating; planar joint for planar contacts);
    a contact a→b closed at random q and random non-zero contact coordinates W."""
    from manipulability.multibody import Contact

    if "motion_basis" in extra:
        extra = {"motion_basis": _custom_basis(extra["motion_basis"], rng)}
    planar = kind.startswith("planar")
    if planar:
        def pose():
            return make_transform(rotation_about(Z, rng.uniform(-2, 2)),
                                  [*rng.standard_normal(2), 0.0])
        joints = (Joint("f", "planar", "ground", "b", pose(), Z),
                  Joint("r", "revolute", "ground", "a", pose(), Z, active=True))
        point, normal = [*rng.standard_normal(2), 0.0], [*rng.standard_normal(2), 0.0]
        task = Task("b", components=("wz", "vx", "vy"))
    else:
        joints = (Joint("f", "floating", "ground", "b", _random_pose(rng)),
                  Joint("r", "revolute", "ground", "a", _random_pose(rng),
                        rng.standard_normal(3), active=True))
        point, normal = rng.standard_normal(3), rng.standard_normal(3)
        task = Task("b")
    probe = Contact("c", kind, "a", "b", point, normal, **extra)
    free = Mechanism(("a", "b"), joints, (), task, planar=planar)
    nj = free.n
    q = rng.uniform(-1, 1, nj)
    w = rng.choice([-1.0, 1.0], probe.dof) * rng.uniform(0.3, 0.8, probe.dof)  # W ≠ 0
    poses = free.forward(q)
    fb = poses["a"] @ probe.origin @ contact_pose(probe.basis, w)
    c = Contact("c", kind, "a", "b", probe.point, probe.normal,
                np.linalg.solve(poses["b"], fb), **extra)
    mech = Mechanism(("a", "b"), joints, (), task, contacts=(c,), planar=planar)
    return mech, np.concatenate([q, w]), c


@pytest.mark.parametrize(("kind", "extra"), CONTACT_CASES, ids=CONTACT_IDS)
def test_contact_rows_are_the_residual_derivative_and_the_papers_rows(kind, extra):
    rng = np.random.default_rng(7)
    mech, q, c = _contact_pair(kind, extra, rng)
    nj = mech.n - c.dof
    assert np.all(np.abs(q[nj:]) >= 0.3)  # well away from W = 0
    assert mech.residual(q)["c"] < 1e-12
    jac = mech.jacobians(q)
    d = 3 if c.planar else 6
    assert jac.J_C.shape == (d, nj + c.dof)
    assert jac.rows_of("contact") == {"c": slice(0, d)}
    assert jac.columns_of("contact") == {"c": slice(nj, nj + c.dof)}
    assert not jac.active[nj:].any()
    rows = [2, 3, 4] if c.planar else slice(None)
    h = 1e-6
    for i in range(mech.n):
        fd = (_closure_residual(mech, _perturb(mech, q, i, h))
              - _closure_residual(mech, _perturb(mech, q, i, -h))) / (2 * h)
        np.testing.assert_allclose(jac.J_C[:, i], fd[rows], atol=1e-6)
        if c.planar:  # the dropped rows stay closed
            np.testing.assert_allclose(fd[[0, 1, 5]], 0.0, atol=1e-6)
    # at zero contact coordinates the rows are the paper's eq. (5): the relative twist
    # of b w.r.t. a at the contact point in contact-frame axes, minus Hᵀ W
    q0 = q.copy()
    q0[nj:] = 0.0
    poses = mech.forward(q0)
    fa = poses["a"] @ c.origin
    fb = poses["b"] @ c.child_origin
    rel = (mech.body_jacobian(q0, "b", point=c.child_origin[:3, 3])
           - mech.body_jacobian(q0, "a", point=c.point))
    rot = np.kron(np.eye(2), fb[:3, :3].T)
    expected = np.hstack([(rot @ rel)[:, :nj], -np.asarray(c.basis)])[rows]
    jc0 = mech.jacobians(q0).J_C
    # q0 is not closed (W changed); the tree part is evaluated at the same poses
    np.testing.assert_allclose(jc0[:, nj:], expected[:, nj:], atol=1e-12)
    np.testing.assert_allclose(fa[:3, 3], poses["a"][:3, :3] @ c.point + poses["a"][:3, 3])


@pytest.mark.parametrize(("kind", "extra"), CONTACT_CASES, ids=CONTACT_IDS)
def test_the_allowed_relative_motions_are_the_models_at_every_w(kind, extra):
    """At an assembled configuration with W far from zero, the relative twists the
    contact allows — its columns of J_C, in the parent-side contact frame's axes at the
    contact point — span exactly the model's ``Hᵀ``: a frictionless point slides in
    the tangent plane and turns freely, without any normal velocity."""
    rng = np.random.default_rng(11)
    mech, q, c = _contact_pair(kind, extra, rng)
    nj = mech.n - c.dof
    g = contact_pose(c.basis, q[nj:])
    rows = [2, 3, 4] if c.planar else slice(None)
    spatial = np.zeros((6, c.dof))
    spatial[rows] = -mech.jacobians(q).J_C[:, nj:]       # body twists of G, child axes
    allowed = np.kron(np.eye(2), g[:3, :3]) @ spatial     # parent-side contact axes
    basis = np.asarray(c.basis)
    assert np.linalg.matrix_rank(allowed, tol=1e-9) == c.dof
    # the component of the allowed twists outside span(Hᵀ)
    q_h = np.linalg.qr(basis)[0] if c.dof else np.zeros((6, 0))
    leak = np.linalg.norm(allowed - q_h @ (q_h.T @ allowed))
    label = kind + ("-" + extra["motion_basis"] if "motion_basis" in extra else "")
    if label in NON_HOLONOMIC:
        assert leak > 1e-3  # documented: exact only at W = 0
    else:
        assert leak < 1e-12


def test_frictionless_quadruped_slides_and_spins_exactly():
    """Frictionless feet at the standing configuration (non-zero contact rotations):
    the trunk can spin about z and slide in x and y with every actuator locked, and
    nothing else (no wx, wy or vz component)."""
    from manipulability.multibody import Contact

    base = lib.quadruped()
    contacts = tuple(Contact(c.name, "frictionless_point", c.parent, c.child, c.point,
                             c.normal, c.child_origin) for c in base.contacts)
    mech = Mechanism(base.bodies, base.joints, base.loops, base.task, contacts=contacts)
    q_std = lib.quadruped_configuration()
    nj = q_std.size - 12
    q = np.concatenate([q_std[:nj]] + [np.concatenate([q_std[nj + 3 * k:nj + 3 * k + 3],
                                                       [0.0, 0.0]]) for k in range(4)])
    assert np.abs(q[nj:]).max() > 0.5
    assert max(mech.residual(q).values()) < 1e-12
    res = mech.analyze(q)
    assert res.is_unstable and res.n_unstable == 3
    dirs = res.unstable_directions                        # task rows wx wy wz vx vy vz
    basis = np.eye(6)[:, [2, 3, 4]]                       # wz, vx, vy
    np.testing.assert_allclose(dirs @ np.linalg.pinv(dirs) @ basis, basis, atol=1e-12)
    np.testing.assert_allclose(dirs[[0, 1, 5]], 0.0, atol=1e-12)


def _reactuated(mech, active):
    import dataclasses

    joints = tuple(dataclasses.replace(j, active=j.name in active) for j in mech.joints)
    return dataclasses.replace(mech, joints=joints)


def test_assembled_jc_annihilates_assembled_motions_quadruped():
    # the stance is over-actuated: keep six actuators that determine the motion (the
    # analysis finds no singularity with them) so that the actives can move freely
    mech = _reactuated(lib.quadruped(), {"abd1", "flex1", "knee1", "knee2", "abd3", "flex4"})
    assert not mech.analyze(lib.quadruped_configuration()).kinds
    q = mech.assemble(lib.quadruped_configuration() + 0.01).q
    _fd_assembly_check(mech, q, np.random.default_rng(8))


def test_assembled_jc_annihilates_assembled_motions_three_finger_grasp():
    mech = _reactuated(lib.three_finger_grasp(), {"f1j1", "f1j2", "f1j3", "f2j1", "f2j2",
                                                  "f3j1"})
    assert not mech.analyze(lib.three_finger_configuration()).kinds
    # (a poorly conditioned choice of actuators: passive rates ~40 per unit active rate,
    # so the central difference uses a smaller step)
    _fd_assembly_check(mech, lib.three_finger_configuration(), np.random.default_rng(9),
                       h=1e-6)


def test_assembled_jc_annihilates_assembled_motions_planar_grasp():
    mech = _reactuated(lib.planar_two_finger_grasp(), {"f1j1", "f1j2", "f2j1"})
    _fd_assembly_check(mech, lib.planar_two_finger_configuration(), np.random.default_rng(10))


def test_floating_joint_rates_are_world_angular_velocity_and_origin_velocity():
    rng = np.random.default_rng(11)
    mech = Mechanism(("b",), (Joint("f", "floating", "ground", "b"),), (), Task("b"))
    q = rng.uniform(-1, 1, 6)
    jac = mech.body_jacobian(q, "b")  # linear part at the body origin
    np.testing.assert_allclose(jac, np.eye(6), atol=1e-12)
    assert mech.joint_labels == ("f.wx", "f.wy", "f.wz", "f.x", "f.y", "f.z")
    with pytest.raises(ModelError, match="floating cut joint constrains nothing"):
        LoopClosure("c", "floating", "ground", "b")


def test_contact_errors_are_clear():
    from manipulability.multibody import Contact

    with pytest.raises(ModelError, match=r"contact 'c'\.type: unknown contact type 'pointy'; "
                                         r"expected one of: frictionless_point"):
        Contact("c", "pointy", "a", "b", (0, 0, 0), Z)
    with pytest.raises(ModelError, match=r"contact 'c'\.mu: mu must be non-negative"):
        Contact("c", "point_with_friction", "a", "b", (0, 0, 0), Z, mu=-0.1)
    with pytest.raises(ModelError, match=r"contact 'c'\.normal: an axis must have non-zero"):
        Contact("c", "point_with_friction", "a", "b", (0, 0, 0), (0, 0, 0))
    with pytest.raises(ModelError, match=r"contact 'c'\.normal: a point_with_friction "
                                         r"contact needs a normal"):
        Contact("c", "point_with_friction", "a", "b", (0, 0, 0))
    c = Contact("c", "point_with_friction", "a", "ghost", (0, 0, 0), Z)
    j = Joint("j", "revolute", "ground", "a", axis=Z)
    with pytest.raises(ModelError, match=r"contact 'c'\.child: unknown body 'ghost'"):
        Mechanism(("a",), (j,), (), Task("a"), contacts=(c,))
    c = Contact("c", "point_with_friction", "a", "ground", (0, 0, 0), Z)
    with pytest.raises(ModelError, match="planar mechanism needs planar contact models"):
        Mechanism(("a",), (j,), (), Task("a", components=("vx",)), planar=True, contacts=(c,))


# ------------------------------------------------------------- assembly at a task pose
def test_assemble_task_five_bar_reaches_the_point_and_matches_the_closed_form():
    mech = lib.five_bar()
    q_ref = lib.five_bar_configuration(mech, (0.2, 1.3))      # closed-form inverse kinematics
    got = mech.assemble_task(q_ref + 0.1, position=[0.2, 1.3, 0.0])
    np.testing.assert_allclose(mech.task_pose(got.q)[0][:2], [0.2, 1.3], atol=1e-10)
    np.testing.assert_allclose(got.q, q_ref, atol=1e-8)        # same assembly mode
    assert got.residual < 1e-10


def test_assemble_task_gough_stewart_gives_the_inverse_kinematics_leg_lengths():
    from manipulability.mechanisms.stewart import GoughStewart

    gs = GoughStewart.paper_iv_c()
    b, p = np.asarray(gs.base_anchors), np.asarray(gs.platform_anchors)
    mech = lib.gough_stewart(b, p, task_point=(0.0, 0.0, 0.0),
                             components=("wx", "wy", "wz", "vx", "vy", "vz"))
    home = GoughStewart.paper_iv_c_home_position(1.0)
    q0 = lib.gough_stewart_configuration(b, p, home, np.eye(3))
    pos = home + np.array([0.05, -0.03, 0.08])
    rot = rotation_about([0.3, -0.2, 1.0], 0.15)
    got = mech.assemble_task(q0, position=pos, rotation=rot)
    point, r = mech.task_pose(got.q)
    np.testing.assert_allclose(point, pos, atol=1e-10)
    np.testing.assert_allclose(r, rot, atol=1e-10)
    legs = got.q[[mech.joint_columns[f"d{k}"].start for k in range(1, 7)]]
    # reference: the dedicated builder's inverse kinematics at the same pose
    np.testing.assert_allclose(legs, gs.leg_lengths(pos, rot), atol=1e-9)


def test_assemble_task_errors():
    mech = lib.five_bar()
    q = lib.five_bar_configuration(mech, (0.2, 1.3))
    with pytest.raises(InputError, match="translational components"):
        mech.assemble_task(q)
    with pytest.raises(AssemblyError, match="cannot be assembled with its task at the target"):
        mech.assemble_task(q, position=[5.0, 5.0, 0.0])


# ---------------------------------------------------------------- review defects
@pytest.mark.parametrize(("axis", "unit"), [
    # |axis| overflows to inf in a plain norm; the unit vectors are the closed forms
    ((1e308, 1e308, 1e308), np.ones(3) / np.sqrt(3)),
    ((1.5e308, 0.0, -1.5e308), np.array([1.0, 0.0, -1.0]) / np.sqrt(2)),
    ((np.finfo(float).max, 0.0, 0.0), np.array([1.0, 0.0, 0.0])),
    ((3e-300, 4e-300, 0.0), None),  # |axis| = 5e-300: zero length (below 1e-12)
])
def test_axes_near_the_float_limits_normalise_robustly(axis, unit):
    if unit is None:
        with pytest.raises(ModelError, match="an axis must have non-zero length"):
            Joint("j", "revolute", "ground", "a", axis=axis)
        return
    for obj in (Joint("j", "universal", "ground", "a", axis=axis, axis2=(0, 1, 0)),
                LoopClosure("c", "revolute", "a", "b", axis=axis)):
        np.testing.assert_allclose(obj.axis, unit, rtol=1e-15, atol=0)
    c = Contact("c", "point_with_friction", "a", "b", (0, 0, 0), axis, mu=0.5)
    np.testing.assert_allclose(c.normal, unit, rtol=1e-15, atol=0)
    u, w = plane_basis(axis)
    np.testing.assert_allclose(np.cross(u, w), unit, atol=1e-15)


def test_non_finite_or_oversized_axes_are_rejected():
    with pytest.raises(ModelError, match=r"joint 'j'\.axis: axis must contain only finite "
                                         r"numbers; found inf at index \[1\]") as info:
        Joint("j", "revolute", "ground", "a", axis=(1, np.inf, 0))
    assert info.value.key_path == ("axis",)
    with pytest.raises(ModelError, match=r"joint 'j'\.axis: axis must contain only finite "
                                         r"numbers; an integer is too large for a float: an "
                                         r"integer of 401 digits \(10000000…\) at index \[1\]"):
        Joint("j", "revolute", "ground", "a", axis=(1, 10**400, 0))
    with pytest.raises(InputError, match="plane_basis: normal must not be zero"):
        plane_basis((0.0, 0.0, 0.0))


def test_check_q_names_the_bad_entry():
    """The error names the index, the coordinate's label and the value."""
    mech = lib.five_bar()
    head = r"q must contain only finite numbers; "
    with pytest.raises(InputError, match=head + r"found nan at index \[0\] \(q1\)$"):
        mech.check_q([np.nan, 0, 0, 0])
    with pytest.raises(InputError, match=head + r"found -inf at index \[3\] \(q4\)$"):
        mech.check_q([0, 0, 0, -np.inf])
    with pytest.raises(InputError, match=head + r"an integer is too large for a float: an "
                                              r"integer of 401 digits \(10000000…\) at "
                                              r"index \[2\] \(q3\)$"):
        mech.check_q([0, 0, 10**400, 0])
    with pytest.raises(InputError, match=r"q must be an array of real numbers; found 'x' "
                                         r"\(str, dtype <U1\) at index \[1\] \(q2\)$"):
        mech.check_q([0, "x", 0, 0])
    with pytest.raises(InputError, match=r"q must have shape \(\*batch, 4\) \(one per "
                                         r"coordinate: q1, q2, q3, q4\); got shape \(3,\)$"):
        mech.check_q([0, 0, 0])
    with pytest.raises(InputError, match=r"active_values must contain only finite numbers; "
                                         r"found nan at index \[1\] \(q3\)"):
        mech.assemble(mech.zero(), active_values=[0.0, np.nan])


def test_cli_config_with_nan_names_the_entry(capsys):
    from importlib.resources import files

    from manipulability.cli import main

    path = str(files("manipulability") / "data" / "models" / "five-bar.toml")
    assert main(["analyze", path, "--config", "nan,0,0,0"]) == 2
    assert "found nan at index [0] (q1)" in capsys.readouterr().err


def test_mechanism_structure_errors_carry_the_key_path():
    j = Joint("j", "revolute", "ground", "a", axis=Z)
    with pytest.raises(ModelError, match=r"^joints\[1\]\.name: duplicate name 'j' \(also "
                                         r"joints\[0\]\.name\)"):
        Mechanism(("a", "b"), (j, Joint("j", "revolute", "a", "b", axis=Z)), (), Task("a"))
    with pytest.raises(ModelError, match=r"^loops\[0\]\.name: duplicate name 'j'"):
        Mechanism(("a",), (j,), (LoopClosure("j", "spherical", "a", "ground"),), Task("a"))
    with pytest.raises(ModelError, match=r"^bodies\[1\]: duplicate body name 'a' \(also "
                                         r"bodies\[0\]\)"):
        Mechanism(("a", "a"), (j,), (), Task("a"))
    with pytest.raises(ModelError, match=r"^bodies\[1\]: body 'b' is not the child of any "
                                         r"joint"):
        Mechanism(("a", "b"), (j,), (), Task("a"))
    with pytest.raises(ModelError, match=r"^loop 'c'\.child: parent and child are the same "
                                         r"body 'a'"):
        Mechanism(("a",), (j,), (LoopClosure("c", "spherical", "a", "a"),), Task("a"))
    with pytest.raises(ModelError, match=r"^bodies\[0\]: 'ground' is reserved for the fixed "
                                         r"body \(here named 'base'\)"):
        Mechanism(("ground",), (Joint("j", "revolute", "base", "ground", axis=Z),), (),
                  Task("ground"), ground="base")
    k = Joint("k", "revolute", "b", "a", axis=Z)
    with pytest.raises(ModelError, match=r"^joint 'k'\.parent: body 'b' is not connected to "
                                         r"'ground': joints \['k', 'l'\] form a cycle"):
        Mechanism(("a", "b"), (k, Joint("l", "revolute", "a", "b", axis=Z)), (), Task("a"))


# --------------------------------------------------- key paths of builder errors
_J = Joint("j", "revolute", "ground", "a", axis=Z)
_PIVOT = dict(point=(0, 0, 0), normal=(0, 1, 0))


@pytest.mark.parametrize(("build", "key_path"), [
    (lambda: Joint("", "revolute", "ground", "a", axis=Z), ("name",)),
    (lambda: Joint("j", "hinge", "ground", "a", axis=Z), ("type",)),
    (lambda: Joint("j", "revolute", "ground", "a", origin=np.ones((4, 4)), axis=Z), ("origin",)),
    (lambda: Joint("j", "revolute", "ground", "a", axis=Z, child_origin=np.eye(3)),
     ("child_origin",)),
    (lambda: Joint("j", "revolute", "ground", "a"), ("axis",)),
    (lambda: Joint("j", "revolute", "ground", "a", axis=(0, 0, 0)), ("axis",)),
    (lambda: Joint("j", "revolute", "ground", "a", axis=(0, np.nan, 1)), ("axis",)),
    (lambda: Joint("j", "universal", "ground", "a", axis=Z), ("axis2",)),
    (lambda: Joint("j", "universal", "ground", "a", axis=Z, axis2=(0, 0, -3)), ("axis2",)),
    (lambda: Joint("j", "revolute", "ground", "a", axis=Z, active="yes"), ("active",)),
    (lambda: LoopClosure("c", "floating", "a", "b"), ("type",)),
    (lambda: LoopClosure("c", "prismatic", "a", "b"), ("axis",)),
    (lambda: LoopClosure("c", "universal", "a", "b", axis=Z), ("axis2",)),
    (lambda: Contact("c", "pointy", "a", "b", (0, 0, 0), Z), ("type",)),
    (lambda: Contact("c", "rigid", "a", "b", (0, 0, 0), Z, mu=0.3), ("mu",)),
    (lambda: Contact("c", "soft_finger", "a", "b", (0, 0, 0), Z, torsional_mu=-1.0),
     ("torsional_mu",)),
    (lambda: Contact("c", "custom", "a", "b", (0, 0, 0), Z), ("motion_basis",)),
    (lambda: Contact("c", "point_with_friction", "a", "b", (0, np.inf, 0), Z), ("point",)),
    (lambda: Contact("c", "point_with_friction", "a", "b", (0, 0, 0)), ("normal",)),
    (lambda: Contact("c", "planar_pivot", "a", "b", (0, 0, 0), (0, 1, 1)), ("normal",)),
    (lambda: Contact("c", "planar_pivot", "a", "b", **_PIVOT, tangent=X), ("tangent",)),
    (lambda: Contact("c", "point_with_friction", "a", "b", (0, 0, 0), Z, tangent=(0, 0, 2)),
     ("tangent",)),
    (lambda: Contact("c", "rigid", "a", "b", child_origin=np.zeros((4, 4))), ("child_origin",)),
    (lambda: Task("a", point=(0, 0)), ("point",)),
    (lambda: Task("a", components=()), ("components",)),
    (lambda: Task("a", components=("vx", "vw")), ("components", 1)),
    (lambda: Task("a", components=("vx", "wz", "vx")), ("components", 2)),
], ids=lambda v: None if callable(v) else "-".join(map(str, v)))
def test_part_errors_carry_their_key_path(build, key_path):
    """Paths count from the object being built (a joint's axis is ``("axis",)``)."""
    with pytest.raises(ModelError) as info:
        build()
    assert info.value.key_path == key_path


def _mech(**kw):
    args = dict(bodies=("a",), joints=(_J,), loops=(), task=Task("a"))
    args.update(kw)
    return Mechanism(**args)


@pytest.mark.parametrize(("kwargs", "key_path"), [
    (dict(bodies=("a", "")), ("bodies", 1)),
    (dict(bodies=("a", "a")), ("bodies", 1)),
    (dict(bodies=("a", "b")), ("bodies", 1)),
    (dict(bodies=("ground", "a")), ("bodies", 0)),
    (dict(joints=(_J, "j2")), ("joints", 1)),
    (dict(joints=(_J, Joint("j", "revolute", "a", "b", axis=Z)), bodies=("a", "b")),
     ("joints", 1, "name")),
    (dict(joints=(_J, Joint("k", "revolute", "ghost", "a", axis=Z))), ("joints", 1, "parent")),
    (dict(joints=(_J, Joint("k", "revolute", "a", "ghost", axis=Z))), ("joints", 1, "child")),
    (dict(joints=(_J, Joint("k", "revolute", "a", "ground", axis=Z))), ("joints", 1, "child")),
    (dict(joints=(_J, Joint("k", "revolute", "a", "a", axis=Z))), ("joints", 1, "child")),
    (dict(joints=(_J, Joint("k", "revolute", "ground", "a", axis=Z))), ("joints", 1, "child")),
    (dict(bodies=("a", "b"), joints=(Joint("k", "revolute", "b", "a", axis=Z),
                                     Joint("l", "revolute", "a", "b", axis=Z))),
     ("joints", 0, "parent")),
    (dict(loops=("c",)), ("loops", 0)),
    (dict(loops=(LoopClosure("c", "spherical", "a", "ghost"),)), ("loops", 0, "child")),
    (dict(loops=(LoopClosure("c", "spherical", "a", "a"),)), ("loops", 0, "child")),
    (dict(loops=(LoopClosure("j", "spherical", "a", "ground"),)), ("loops", 0, "name")),
    (dict(contacts=(None,)), ("contacts", 0)),
    (dict(contacts=(Contact("c", "rigid", "ghost", "a"),)), ("contacts", 0, "parent")),
    (dict(contacts=(Contact("c", "rigid", "a", "a"),)), ("contacts", 0, "child")),
    (dict(contacts=(Contact("c", "planar_rigid", "a", "ground"),)), ("contacts", 0, "type")),
    (dict(task="a"), ("task",)),
    (dict(task=Task("ghost")), ("task", "body")),
    (dict(task=Task("a", components=("wz", "vz")), planar=True), ("task", "components")),
], ids=lambda v: "-".join(map(str, v)) if isinstance(v, tuple) else None)
def test_mechanism_errors_carry_the_document_key_path(kwargs, key_path):
    with pytest.raises(ModelError) as info:
        _mech(**kwargs)
    assert info.value.key_path == key_path


def test_a_planar_mechanism_leaving_the_plane_names_the_joint():
    mech = Mechanism(("a", "b"), (_J, Joint("k", "revolute", "a", "b", axis=X)), (),
                     Task("b", components=("wz", "vx", "vy")), planar=True)
    with pytest.raises(ModelError, match="from joint 'k'") as info:
        mech.jacobians(mech.zero())
    assert info.value.key_path == ("joints", 1)


def test_a_long_chain_validates_in_linear_time():
    """A 20,000-joint chain: the tree order is found generation by generation (the
    quadratic search it replaces took tens of seconds); identity poses skip the full
    transform check. No timing asserted: the order and the structure are."""
    n = 20_000
    joints = [Joint(f"j{i}", "revolute", "ground" if i == 0 else f"b{i - 1}", f"b{i}",
                    np.eye(4), (0, 0, 1), active=True) for i in range(n)]
    mech = Mechanism([f"b{i}" for i in range(n)], joints[::-1], (), Task(f"b{n - 1}"))
    assert mech._order == tuple(range(n - 1, -1, -1))      # the given list is reversed
    assert mech.joints[0].origin is mech.joints[1].origin   # one shared identity


def test_solver_settings_are_checked():
    mech = lib.five_bar()
    for kwargs, message in (({"tol": "1e-9"}, "tol must be a positive number"),
                            ({"max_iter": 0}, "max_iter must be a positive integer"),
                            ({"tol": -1.0}, "tol must be a positive number")):
        with pytest.raises(InputError, match=message):
            mech.assemble(mech.zero(), **kwargs)
        with pytest.raises(InputError, match=message):
            mech.assemble_task(mech.zero(), position=(0.2, 1.3, 0.0), **kwargs)
