"""Grasps and cooperating arms (paper II-A-1, II-B, III-D, IV-A)."""

from __future__ import annotations

import numpy as np
import pytest

import manipulability as mp
from manipulability.chains import PlanarChain, SerialChain
from manipulability.errors import InputError, ModelError
from manipulability.mechanisms.grasp import (
    Contact,
    Finger,
    Grasp,
    planar_grasp_as_printed,
)
from manipulability.spatial import rotation_about

# --------------------------------------------------------------------- helpers


def jac(g: Grasp) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(J_C, J_T, active)`` of a grasp for the core's matrix functions."""
    s = g.system
    return s.J_C, s.J_T, s.active


def proj(basis: np.ndarray) -> np.ndarray:
    """Orthogonal projector onto the span of the columns."""
    q, _ = np.linalg.qr(basis)
    return q @ q.T


def finger_3r(angle: float) -> SerialChain:
    """A 3R finger around the z axis: yaw at its base, then two flexion joints.

    In its own frame (rotated by ``angle`` about z) the base is at (0.15, 0, 0), the
    distal joint at (0.09, 0, 0.04) and the tip at (0.05, 0, 0.01) at q = 0.
    """
    r = rotation_about([0.0, 0.0, 1.0], angle)
    base = r @ [0.15, 0.0, 0.0]
    j3 = r @ [0.09, 0.0, 0.04]
    tip = r @ [0.05, 0.0, 0.01]
    axes = [np.array([0.0, 0.0, 1.0]), r @ [0.0, 1.0, 0.0], r @ [0.0, 1.0, 0.0]]
    points = [base, base, j3]
    screws = np.array([np.concatenate([w, -np.cross(w, p)]) for w, p in zip(axes, points, strict=True)])
    home = np.eye(4)
    home[:3, :3] = r
    home[:3, 3] = tip
    return SerialChain.from_screws(screws, home)


def fingertip_grasp(angles, qs, *, mu=0.5, task_point=None, components="all"):
    fingers, contacts = [], []
    for i, (a, q) in enumerate(zip(angles, qs, strict=True)):
        ch = finger_3r(a)
        fingers.append(Finger.from_chain(ch, q, name=f"f{i}"))
        p = ch.forward(q)[:3, 3]
        normal = -np.array([p[0], p[1], 0.0])  # into the object, towards the z axis
        contacts.append(Contact(i, p, normal, "point_with_friction", mu=mu))
    pts = np.array([c.point for c in contacts])
    tp = pts.mean(axis=0) if task_point is None else task_point
    return Grasp(fingers, contacts, task_point=tp, task_components=components)


def planar_2r(base):
    return PlanarChain([1.0, 1.0], base=base)


# Fig. 4/5 geometry (our choice, symmetric, fingers below a horizontal bar): finger
# bases at (-1, 0) and (1, 0), unit links, first links vertical, second links at
# ±45° towards the centre; the tips touch the bar's underside at (∓(1 - √2/2), 1 + √2/2),
# the task point is the bar's midpoint between the contacts.
Q1 = np.array([np.pi / 2, -np.pi / 4])
Q2 = np.array([np.pi / 2, np.pi / 4])
C1, C2 = planar_2r((-1.0, 0.0)), planar_2r((1.0, 0.0))
P1, P2 = C1.forward(Q1)[:2], C2.forward(Q2)[:2]
T_BAR = 0.5 * (P1 + P2)


def bar_grasp(kind: str) -> Grasp:
    return Grasp(
        [Finger.from_chain(C1, Q1), Finger.from_chain(C2, Q2)],
        [Contact(0, P1, (0.0, 1.0), kind), Contact(1, P2, (0.0, 1.0), kind)],
        task_point=T_BAR, task_components="translation")


def bar_ellipse_independent(*, pivoting: bool, printed: bool) -> np.ndarray:
    """Semi-axes of definition (20) computed from the fingers' inverse Jacobians.

    The bar twist (v, ω) fixes each finger's tip velocity, hence θ̇ = M (v, ω); with
    ω free (physical, pivoting) the ellipse of v is {v: min_ω ‖M(v, ω)‖ ≤ 1}, whose
    quadratic form is the Schur complement of MᵀM.
    """
    j1, j2 = C1.jacobian(Q1)[1:], C2.jacobian(Q2)[1:]
    r1, r2 = T_BAR - P1, T_BAR - P2
    if printed:
        # eq. (31)-(32): v_T = J_i θ̇_i + H_iᵀ W_i, W_i = -(θ̇_i1 + θ̇_i2)
        ks = [j - np.outer([-r[1], r[0]], [1.0, 1.0]) for j, r in ((j1, r1), (j2, r2))]
        m = np.vstack([np.linalg.inv(k) for k in ks])  # θ̇ = m v
        return np.sort(1.0 / np.linalg.svd(m, compute_uv=False))[::-1]
    # physical: tip velocity = v + ω ẑ × (p_i - t)
    blocks = []
    for j, p in ((j1, P1), (j2, P2)):
        lever = p - T_BAR
        blocks.append(np.linalg.inv(j) @ np.column_stack([np.eye(2), [-lever[1], lever[0]]]))
    m = np.vstack(blocks)  # θ̇ = m (v, ω), 4 x 3
    q = m.T @ m
    if pivoting:
        schur = q[:2, :2] - np.outer(q[:2, 2], q[2, :2]) / q[2, 2]
        return np.sort(1.0 / np.sqrt(np.linalg.eigvalsh(schur)))[::-1]
    raise AssertionError("welded case is checked in closed form")


# ------------------------------------------------------- matrices and identities


def test_matrices_annihilate_and_keep_structure():
    g = fingertip_grasp([0.0, 2.1, 4.0], [[0.1, -0.2, 0.3], [0.0, 0.1, -0.1], [0.2, 0.0, 0.1]])
    m = g
    assert m.system.J_C.shape == (12, 18) and m.system.J_T.shape == (6, 18)
    np.testing.assert_allclose(m.A_tilde @ m.A, 0.0, atol=1e-14)
    np.testing.assert_allclose(m.A_tilde @ m.A_tilde.T, np.eye(12), atol=1e-13)
    np.testing.assert_allclose(m.B.T @ m.HT, 0.0, atol=1e-14)
    assert m.finger_columns == (slice(0, 3), slice(3, 6), slice(6, 9))
    assert m.contact_columns == (slice(9, 12), slice(12, 15), slice(15, 18))
    np.testing.assert_array_equal(m.system.active_indices, np.arange(9))
    # a finger's joints only enter its own contact's rows
    assert np.all(m.J[m.contact_rows[0], 3:] == 0.0)
    # J_T on the constraint manifold is the object twist: pick an object twist v,
    # solve each finger's joints for the contact velocity, and read it back
    rng = np.random.default_rng(1)
    v = rng.normal(size=6)
    target = m.A @ v
    x = np.linalg.lstsq(np.hstack([m.J, m.HT]), target, rcond=None)[0]
    np.testing.assert_allclose(m.system.J_C @ x, 0.0, atol=1e-12)
    np.testing.assert_allclose(m.system.J_T @ x, v, atol=1e-12)


def test_finger_from_jacobian_matches_chain():
    ch = finger_3r(0.7)
    q = np.array([0.1, 0.2, -0.3])
    p = ch.forward(q)[:3, 3]
    ref = np.array([0.0, 0.1, 0.2])
    f_chain = Finger.from_chain(ch, q)
    f_jac = Finger.from_jacobian(ch.jacobian(q, point=ref), point=ref)
    np.testing.assert_allclose(f_jac.jacobian_at(p), f_chain.jacobian_at(p), atol=1e-14)


def test_task_components_select_rows_only():
    kw = {"angles": [0.0, 2.1, 4.0], "qs": [[0.1, -0.2, 0.3], [0.0, 0.1, -0.1], [0.2, 0.0, 0.1]]}
    full = fingertip_grasp(**kw)
    tr = fingertip_grasp(**kw, components="translation")
    np.testing.assert_array_equal(tr.system.J_C, full.system.J_C)  # constraints keep everything
    np.testing.assert_allclose(tr.system.J_T, full.system.J_T[3:], atol=0)
    assert tr.system.task_labels == ("vx", "vy", "vz")


# --------------------------------------------------------------- paper IV-A


def test_iva_pivoting_gives_a_two_dimensional_ellipse():
    res = bar_grasp("planar_pivot").analyze()
    e = res.velocity_ellipsoid
    assert not res.is_unstable and not res.is_unmanipulable
    np.testing.assert_allclose(e.lengths, bar_ellipse_independent(pivoting=True, printed=False),
                               rtol=1e-12)
    assert np.all(e.lengths > 0.2)
    # by symmetry the axes are x and y
    np.testing.assert_allclose(np.abs(e.axes), np.eye(2), atol=1e-12)


def test_iva_no_pivoting_degenerates_to_a_horizontal_segment():
    g = bar_grasp("planar_rigid")
    m = g
    assert m.n_passive == 0  # no passive joints at all
    res = g.analyze()
    e = res.velocity_ellipsoid
    # closed form: the coupler translates along x with the elbows; θ̇ = v (-1, 1, -1, 1)
    # for unit first links, so ‖θ̇‖ = 1 gives |v| = 1/2
    np.testing.assert_allclose(e.lengths, [0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.abs(e.axes[:, 0]), [1.0, 0.0], atol=1e-12)
    assert res.is_unmanipulable
    # eq. (24) alone does not see it: with no passive joints J̄_T = J_Ta, full rank
    np.testing.assert_array_equal(res.jbar, m.system.J_T)
    assert np.linalg.matrix_rank(res.jbar) == 2
    assert res.is_over_actuated  # the constraints restrict the finger rates (def. 20)


def test_iva_as_printed_same_qualitative_result():
    j1, j2 = C1.jacobian(Q1)[1:], C2.jacobian(Q2)[1:]
    levers = [T_BAR - P1, T_BAR - P2]
    jc, jt, act = planar_grasp_as_printed([j1, j2], levers, pivoting=True)
    assert jc.shape == (4, 6) and jt.shape == (2, 6)
    e = mp.analyze(jc, jt, act).velocity_ellipsoid
    np.testing.assert_allclose(e.lengths, bar_ellipse_independent(pivoting=True, printed=True),
                               rtol=1e-12)
    assert np.all(e.lengths > 0.1)
    np.testing.assert_allclose(np.abs(e.axes), np.eye(2), atol=1e-12)
    jc0, jt0, act0 = planar_grasp_as_printed([j1, j2], levers, pivoting=False)
    res0 = mp.analyze(jc0, jt0, act0)
    np.testing.assert_allclose(res0.velocity_ellipsoid.lengths, [0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.abs(res0.velocity_ellipsoid.axes[:, 0]), [1, 0], atol=1e-12)
    assert np.linalg.matrix_rank(res0.jbar) == 2
    # the printed and physical ellipses differ in size (bar rotation frozen vs free)
    phys = bar_grasp("planar_pivot").analyze().velocity_ellipsoid.lengths
    assert not np.allclose(phys, e.lengths, rtol=1e-3)


# ------------------------------------------------------------ III-D checks


def test_two_finger_point_contacts_unstable_about_the_contact_line():
    g = fingertip_grasp([0.0, np.pi], [[0.0, 0.0, 0.0]] * 2)
    p0, p1 = (c.point for c in g.contacts)
    np.testing.assert_allclose(p0, [0.05, 0.0, 0.01], atol=1e-15)
    np.testing.assert_allclose(p1, [-0.05, 0.0, 0.01], atol=1e-15)
    st = g.stability()
    assert not st.ok and st.directions.shape == (6, 1)
    # rotation about the x axis through the task point (the contact midpoint)
    np.testing.assert_allclose(np.abs(st.directions[:, 0]), [1, 0, 0, 0, 0, 0], atol=1e-12)
    res = g.analyze()
    assert res.is_unstable
    np.testing.assert_allclose(proj(res.unstable_directions), proj(st.directions), atol=1e-10)


def test_unstable_witness_refers_to_the_task_point():
    t = np.array([0.0, 0.0, 0.03])  # 0.02 above the contact line
    g = fingertip_grasp([0.0, np.pi], [[0.0, 0.0, 0.0]] * 2, task_point=t)
    d = g.stability().directions[:, 0]
    # ω = x̂ about the line through (0, 0, 0.01): v_t = x̂ × (t - (0, 0, 0.01))
    expected = np.array([1.0, 0, 0, 0, -0.02, 0]) / np.hypot(1.0, 0.02)
    np.testing.assert_allclose(d * np.sign(d[0]), expected, atol=1e-12)
    assert g.analyze().is_unstable


def test_three_finger_grasp_is_stable_and_manipulable():
    g = fingertip_grasp([0.0, 2.1, 4.0], [[0.1, -0.2, 0.3], [0.0, 0.1, -0.1], [0.2, 0.0, 0.1]])
    assert g.stability().ok and g.manipulability().ok
    res = g.analyze()
    assert not res.is_unstable and not res.is_unmanipulable
    # three squeeze directions = N(J_Cpᵀ), and the finger torques control all three
    st = g.statics()
    assert st.internal_basis.shape == (9, 3)
    m = g
    n_cp = m.system.J_C[:, m.n_active:]
    assert n_cp.shape[0] - np.linalg.matrix_rank(n_cp.T) == 3
    assert res.internal_forces.all.shape[1] == 3 and res.internal_forces.actuated.shape[1] == 3
    assert np.linalg.matrix_rank(m.J.T @ m.B @ st.internal_basis) == 3
    # the internal forces balance: zero net wrench, and they map onto the core's N(J_Cpᵀ)
    np.testing.assert_allclose(m.A.T @ m.B @ st.internal_basis, 0.0, atol=1e-13)
    f_c = m.A_tilde @ m.B @ st.internal_basis
    np.testing.assert_allclose(proj(f_c), proj(res.internal_forces.all), atol=1e-10)


def test_two_finger_grasp_has_one_squeeze_along_the_contact_line():
    g = fingertip_grasp([0.0, np.pi], [[0.0, 0.0, 0.0]] * 2)
    nb = g.statics().internal_basis
    assert nb.shape == (6, 1)
    # components (f_t1, f_t2, f_n) per contact: equal normal forces, no tangential part
    np.testing.assert_allclose(np.abs(nb[:, 0]), [0, 0, 1 / np.sqrt(2), 0, 0, 1 / np.sqrt(2)],
                               atol=1e-12)
    f = (g.B @ nb)[:, 0].reshape(2, 6)
    line = g.contacts[1].point - g.contacts[0].point
    assert abs(abs(f[0, 3:] @ line) / np.linalg.norm(line) - np.linalg.norm(f[0, 3:])) < 1e-12
    assert g.analyze().internal_forces.all.shape[1] == 1


def test_unmanipulable_finger_at_a_singularity_agrees_with_core():
    # a planar 2R finger stretched out (q2 = 0) with a welded contact cannot move the
    # object along its own line, whatever the other finger does
    ca, cb = planar_2r((0.0, 0.0)), planar_2r((3.0, 0.0))
    qa, qb = np.array([0.0, 0.0]), np.array([np.pi - 0.5, 0.9])
    pa, pb = ca.forward(qa)[:2], cb.forward(qb)[:2]
    g = Grasp([Finger.from_chain(ca, qa), Finger.from_chain(cb, qb)],
              [Contact(0, pa, (1.0, 0.0), "planar_point_with_friction"),
               Contact(1, pb, (-1.0, 0.0), "planar_point_with_friction")],
              task_point=0.5 * (pa + pb))
    man = g.manipulability()
    res = g.analyze()
    assert not man.ok and res.is_unmanipulable
    assert g.stability().ok and not res.is_unstable
    # the witness: no object twist with a velocity along x at finger A's tip
    a_tip = g.A[0:3]
    assert np.linalg.norm((a_tip @ man.directions)[1]) > 0.5


# ----------------------------------------------------------------- statics


def test_two_fingers_pressing_against_each_other_end_of_iib():
    # both contacts at the same point (the object is that point): A = [I; I]
    ca, cb = finger_3r(0.0), finger_3r(np.pi)
    qa, qb = np.array([0.0, -0.3, 0.5]), np.array([0.1, 0.2, -0.4])
    p = ca.forward(qa)[:3, 3]
    g = Grasp([Finger.from_chain(ca, qa), Finger.from_chain(cb, qb)],
              [Contact(0, p, (-1.0, 0.0, 0.0), "point_with_friction"),
               Contact(1, p, (1.0, 0.0, 0.0), "point_with_friction")], task_point=p)
    m = g
    st = g.statics()
    assert st.internal_basis.shape == (6, 3)
    f = (m.B @ st.internal_basis).T.reshape(3, 2, 6)
    np.testing.assert_allclose(f[:, :, :3], 0.0, atol=1e-14)  # f_C is a pure force
    np.testing.assert_allclose(f[:, 0] + f[:, 1], 0.0, atol=1e-14)  # the fingers balance
    # the paper's form: [τ1; τ2; 0; 0] = [J1ᵀ; -J2ᵀ; [I, 0]; [-I, 0]] f_C
    res = g.analyze()
    y = res.internal_forces.all
    f_from_core = m.A_tilde.T @ y
    np.testing.assert_allclose(f_from_core[:3], 0.0, atol=1e-13)
    np.testing.assert_allclose(f_from_core[:6] + f_from_core[6:], 0.0, atol=1e-13)
    j1, j2 = ca.jacobian(qa, point=p), cb.jacobian(qb, point=p)
    fc = f_from_core[:6]
    tau = m.J.T @ f_from_core
    np.testing.assert_allclose(tau, np.concatenate([j1.T @ fc, -j2.T @ fc]), atol=1e-13)


def test_statics_balance_a_load_and_agree_with_core():
    g = fingertip_grasp([0.0, 2.1, 4.0], [[0.1, -0.2, 0.3], [0.0, 0.1, -0.1], [0.2, 0.0, 0.1]])
    m = g
    rng = np.random.default_rng(7)
    f_t = rng.normal(size=6)
    st = g.statics(f_t)
    np.testing.assert_allclose(m.A.T @ st.wrenches, f_t, atol=1e-12)  # eq. 17
    np.testing.assert_allclose(m.HT.T @ st.wrenches, 0.0, atol=1e-13)  # H f = 0
    np.testing.assert_allclose(st.unresisted, 0.0, atol=1e-12)
    # the core's constraint forces give contact wrenches f = (Aᵀ)⁺ f_T + Ãᵀ f_C that
    # differ from ours by an internal force only
    cs = g.analyze().statics(f_t)
    f_core = np.linalg.pinv(m.A.T) @ f_t + m.A_tilde.T @ cs.f_C
    diff = m.B.T @ (f_core - st.wrenches)
    np.testing.assert_allclose(proj(st.internal_basis) @ diff, diff, atol=1e-10)
    # and the torques differ by the internal forces' torques
    np.testing.assert_allclose(m.J.T @ f_core, cs.tau, atol=1e-10)
    # virtual work with the constraints satisfied: τ·θ̇_a = f_T·v_T
    x = np.linalg.lstsq(np.hstack([m.J, m.HT]), m.A @ rng.normal(size=6), rcond=None)[0]
    assert st.tau @ x[:9] == pytest.approx(f_t @ (m.system.J_T @ x), rel=1e-10)


def test_unresisted_load_on_the_unstable_grasp():
    g = fingertip_grasp([0.0, np.pi], [[0.0, 0.0, 0.0]] * 2)
    st = g.statics([1.0, 0.0, 0.0, 0.0, 0.0, 2.0])  # torque about the contact line
    np.testing.assert_allclose(st.unresisted, [1.0, 0, 0, 0, 0, 0], atol=1e-12)


# ---------------------------------------------------------------- friction


def tilted_two_finger(alpha: float, mu: float) -> Grasp:
    """Contacts at (±0.05, 0, 0.01) whose normals tilt by alpha from the contact line."""
    g0 = fingertip_grasp([0.0, np.pi], [[0.0, 0.0, 0.0]] * 2)
    c0, c1 = g0.contacts
    n0 = np.array([-np.cos(alpha), 0.0, np.sin(alpha)])
    n1 = np.array([np.cos(alpha), 0.0, np.sin(alpha)])
    return Grasp(g0.fingers, [Contact(0, c0.point, n0, "point_with_friction", mu=mu),
                              Contact(1, c1.point, n1, "point_with_friction", mu=mu)],
                 task_point=0.5 * (c0.point + c1.point))


@pytest.mark.parametrize("method", ["lp", "socp"])
def test_friction_margin_antipodal_closed_form(method):
    # squeezing along the line: per unit normal force the margin is mu - tan(alpha)
    mu, alpha = 0.5, 0.3
    r = tilted_two_finger(alpha, mu).friction_feasibility(method=method, max_normal_force=2.0)
    assert r.feasible
    assert r.margin == pytest.approx(2.0 * (mu - np.tan(alpha)), rel=1e-9)
    assert r.upper_bound >= r.margin - 1e-12
    r2 = tilted_two_finger(0.6, mu).friction_feasibility(method=method,
                                                         normalization="total_normal")
    assert not r2.feasible
    assert r2.margin == pytest.approx(0.5 * (mu - np.tan(0.6)), rel=1e-9)
    assert method in r.method


def test_friction_margin_three_fingers_and_socp_bracket():
    # symmetric three-finger grasp at q = 0: equal normal squeeze is internal, margin mu
    g = fingertip_grasp([0.0, 2 * np.pi / 3, 4 * np.pi / 3], [[0.0, 0.0, 0.0]] * 3, mu=0.4)
    r = g.friction_feasibility(method="socp")
    assert r.feasible and r.margin == pytest.approx(0.4, rel=1e-9)
    np.testing.assert_allclose(r.contact_margins, 0.4, rtol=1e-9)
    # with a load (gravity along -z on the object: fingers exert +z) the LP margin is a
    # certified lower bound of the SOCP optimum, and the SOCP bracket is tight
    f_t = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.3])
    lp = g.friction_feasibility(f_t, method="lp", facets=8)
    so = g.friction_feasibility(f_t, method="socp", tol=1e-7)
    assert lp.margin <= so.upper_bound + 1e-12
    assert so.upper_bound - so.margin <= 1e-7
    assert lp.margin >= so.margin * np.cos(np.pi / 8) - 1e-9
    # the returned forces balance the load
    lam = so.components
    np.testing.assert_allclose(g.A.T @ g.B @ lam, f_t, atol=1e-10)


def test_friction_needs_mu():
    g = fingertip_grasp([0.0, np.pi], [[0.0, 0.0, 0.0]] * 2, mu=None)
    with pytest.raises(InputError, match="needs a friction coefficient mu"):
        g.friction_feasibility()


# --------------------------------------------------- two arms holding a box


def arm_6r(base_y: float) -> SerialChain:
    """An anthropomorphic 6R arm (PUMA-like, standard DH) with its base at (0, base_y, 0)."""
    dh = np.array([  # d, theta_offset, a, alpha
        [0.4, 0.0, 0.0, np.pi / 2],
        [0.0, 0.0, 0.4, 0.0],
        [0.0, np.pi / 2, 0.0, np.pi / 2],
        [0.4, 0.0, 0.0, -np.pi / 2],
        [0.0, 0.0, 0.0, np.pi / 2],
        [0.1, 0.0, 0.0, 0.0],
    ])
    base = np.eye(4)
    base[1, 3] = base_y
    return SerialChain.from_dh(dh, base=base)


def two_arm_box():
    a, b = arm_6r(-0.5), arm_6r(0.5)
    qa = np.array([0.3, 0.4, -0.5, 0.2, 0.6, -0.1])
    qb = np.array([-0.3, 0.5, -0.4, -0.2, 0.7, 0.2])
    pa, pb = a.forward(qa)[:3, 3], b.forward(qb)[:3, 3]
    g = Grasp([Finger.from_chain(a, qa), Finger.from_chain(b, qb)],
              [Contact(0, pa, None, "rigid"), Contact(1, pb, None, "rigid")],
              task_point=0.5 * (pa + pb))
    return g, (a, qa, pa), (b, qb, pb)


def test_two_arms_box_velocity_ellipsoid():
    g, (a, qa, _), (b, qb, _) = two_arm_box()
    res = g.analyze()
    assert g.n_passive == 0
    assert not res.is_unstable and not res.is_unmanipulable
    # independent: θ̇_i = J_i(t)⁻¹ v for the box twist v at the task point, so the
    # ellipsoid is {v : vᵀ (Σ J_i⁻ᵀ J_i⁻¹) v <= 1}
    t = g.task_point
    q = sum(np.linalg.inv(ch.jacobian(qq, point=t)).T @ np.linalg.inv(ch.jacobian(qq, point=t))
            for ch, qq in ((a, qa), (b, qb)))
    expected = np.sort(1.0 / np.sqrt(np.linalg.eigvalsh(q)))[::-1]
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths, expected, rtol=1e-10)


def test_two_arms_box_internal_force_ellipsoid():
    g, _, _ = two_arm_box()
    sq = g.squeeze_ellipsoid()
    assert sq.dim == 12 and int(sq.n_infinite) == 0
    finite = sq.lengths[sq.lengths > 0]
    assert finite.size == 6  # six internal wrenches: the arms can squeeze/twist the box
    # every principal axis, scaled to its length, needs unit torque and no net wrench
    m = g
    for k in range(6):
        lam = sq.axes[:, k] * sq.lengths[k]
        f = m.B @ lam
        np.testing.assert_allclose(m.A.T @ f, 0.0, atol=1e-10)
        assert np.linalg.norm(m.J.T @ f) == pytest.approx(1.0, rel=1e-10)
    # agrees with the core's "unloaded" form (f_C = Ã f is an isometry onto the
    # constraint space)
    unloaded = mp.internal_force_ellipsoid(*jac(g), task="unloaded")
    np.testing.assert_allclose(unloaded.lengths, finite, rtol=1e-10)
    # eq. (30) with T and C exchanged ("held") lets the box react: the torque needed
    # for f_C drops to ‖P_N(J_T) J_Cᵀ f_C‖, so every sorted length is at least ours
    held = mp.internal_force_ellipsoid(*jac(g))
    assert np.all(held.lengths >= finite * (1 - 1e-12))
    j_c, j_t, _ = jac(g)
    n_t = np.linalg.svd(j_t)[2][6:].T  # N(J_T): joint rates that keep the box still
    sv = np.linalg.svd(j_c @ n_t, compute_uv=False)
    np.testing.assert_allclose(held.lengths, np.sort(1.0 / sv)[::-1], rtol=1e-10)


def test_squeeze_ellipsoid_matches_core_unloaded_for_point_contacts():
    g = fingertip_grasp([0.0, 2.1, 4.0], [[0.1, -0.2, 0.3], [0.0, 0.1, -0.1], [0.2, 0.0, 0.1]])
    sq = g.squeeze_ellipsoid()
    core = mp.internal_force_ellipsoid(*jac(g), task="unloaded")
    a = sq.lengths[(sq.lengths > 0) & np.isfinite(sq.lengths)]
    b = core.lengths[(core.lengths > 0) & np.isfinite(core.lengths)]
    np.testing.assert_allclose(a, b, rtol=1e-9)
    assert a.size == 3


# ------------------------------------------------------------------- errors


def test_bad_input_messages():
    ch = finger_3r(0.0)
    f = Finger.from_chain(ch, np.zeros(3), name="index")
    p = ch.forward(np.zeros(3))[:3, 3]
    with pytest.raises(ModelError, match=r"contact 0 is attached to link 7, which is not on the "
                                         r"chain of finger 'index': expected a link index in "
                                         r"0\.\.3 \(0 = base, 3 = tip\)"):
        Grasp([f], [Contact(0, p, (1, 0, 0), link=7)], task_point=p)
    with pytest.raises(ModelError, match=r"attached to body 'palm', which is not on the chain of "
                                         r"finger 'index'; expected one of: base, link1, link2, "
                                         r"tip"):
        Grasp([f], [Contact(0, p, (1, 0, 0), link="palm")], task_point=p)
    fj = Finger.from_jacobian(ch.jacobian(np.zeros(3)), point=p, name="j")
    with pytest.raises(ModelError, match=r"given by its tip Jacobian only"):
        Grasp([fj], [Contact(0, p, (1, 0, 0), link=1)], task_point=p)
    with pytest.raises(ModelError, match=r"contact 0 refers to finger 2; the grasp has fingers "
                                         r"0\.\.0"):
        Grasp([f], [Contact(2, p, (1, 0, 0))], task_point=p)
    with pytest.raises(InputError, match=r"unknown contact type 'pointy'; expected one of: "
                                         r"frictionless_point, point_with_friction"):
        Contact(0, p, (1, 0, 0), "pointy")
    with pytest.raises(InputError, match=r"mu must be non-negative; got -0.5"):
        Contact(0, p, (1, 0, 0), "point_with_friction", mu=-0.5)
    with pytest.raises(InputError, match=r"normal must not have zero length"):
        Contact(0, p, (0, 0, 0))
    with pytest.raises(InputError, match=r"needs a normal"):
        Contact(0, p)
    with pytest.raises(ModelError, match=r"planar contact model .* but the fingers are spatial"):
        Grasp([f], [Contact(0, (0.0, 0.0), (0, 1), "planar_pivot")], task_point=p)
    with pytest.raises(InputError, match=r"unknown task component 'speed'"):
        Grasp([f], [Contact(0, p, (1, 0, 0))], task_point=p, task_components=["speed"])


def test_contact_on_an_intermediate_link():
    # a contact on link 2 of a 3R finger: its Jacobian has the last column zero
    ch = finger_3r(0.0)
    q = np.array([0.1, 0.2, 0.3])
    f = Finger.from_chain(ch, q)
    p = np.array([0.1, 0.0, 0.02])
    j2 = f.jacobian_at(p, 2)
    np.testing.assert_allclose(j2[:, 2], 0.0)
    np.testing.assert_allclose(j2[:, :2], ch.jacobian(q, point=p)[:, :2], atol=1e-15)
    # planar chains (no link_jacobian) take the same path
    pf = Finger.from_chain(planar_2r((0.0, 0.0)), np.array([0.3, 0.4]))
    jp = pf.jacobian_at(np.array([0.5, 0.2]), 1)
    np.testing.assert_allclose(jp[:, 1], 0.0)
    np.testing.assert_allclose(jp[:, 0], [1.0, -0.2, 0.5])


def test_lp_friction_check_honours_the_normal_force_bound():
    """One frictional contact pushing 3 N along its normal with a 1 N grip limit: no
    internal force can help (there are none), so the load is infeasible within the
    bound — both methods must say so (independent: the only contact force is the load)."""
    g = Grasp([Finger.from_jacobian(np.eye(6), point=[0, 0, 0])],
              [Contact(0, [0, 0, 0], [0, 0, 1], "point_with_friction", mu=0.5)],
              task_point=[0, 0, 0])
    for method in ("lp", "socp"):
        r = g.friction_feasibility([0, 0, 0, 0, 0, 3.0], method=method, max_normal_force=1.0)
        assert not r.feasible and r.margin == -np.inf, method
    ok = g.friction_feasibility([0, 0, 0, 0, 0, 0.5], method="lp", max_normal_force=1.0)
    assert ok.feasible and ok.margin == pytest.approx(0.25)      # μ f_n = 0.5 · 0.5


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"max_normal_force": "a"}, "max_normal_force must be a positive number; got 'a'"),
        ({"max_normal_force": None}, "max_normal_force must be a positive number; got None"),
        ({"max_iter": 2.5}, "max_iter must be a positive integer; got 2.5"),
        ({"tol": "x"}, "tol must be a positive number; got 'x'"),
    ],
)
def test_friction_check_argument_errors(kwargs, message):
    g = Grasp([Finger.from_jacobian(np.eye(6), point=[0, 0, 0])],
              [Contact(0, [0, 0, 0], [0, 0, 1], "point_with_friction", mu=0.5)],
              task_point=[0, 0, 0])
    with pytest.raises(InputError) as info:
        g.friction_feasibility(**kwargs)
    assert str(info.value) == message
