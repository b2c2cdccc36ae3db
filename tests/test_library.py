"""The library of mechanisms: each model against an independently known property.

Sources: closed-form inverse Jacobians (five-bar, Gough–Stewart line coordinates),
the dedicated builders of manipulability.mechanisms (stewart, planar_platform), the
known singular poses of the five-bar and the octahedral truss, and constraint
counting for the quadruped.
"""

from __future__ import annotations

import numpy as np
import pytest

from manipulability import analyze, models
from manipulability.mechanisms import planar_platform as pp
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.multibody import library as lib
from manipulability.spatial import rotation_about

Z = (0.0, 0.0, 1.0)


def _five_bar_closed_form(q, base=1.0, l1=1.0, l2=1.2):
    """J̄ = J_x⁻¹ J_θ from (P − B_i)·(Ṗ − Ḃ_i) = 0, Ḃ_i = q̇_i z × (B_i − A_i)."""
    a = np.array([[-base / 2, 0.0], [base / 2, 0.0]])
    th = [q[0], q[2]]
    bpts = a + l1 * np.array([[np.cos(t), np.sin(t)] for t in th])
    p = bpts[0] + l2 * np.array([np.cos(q[0] + q[1]), np.sin(q[0] + q[1])])
    jx = p - bpts
    jth = np.diag([jx[i] @ np.array([-(bpts[i] - a[i])[1], (bpts[i] - a[i])[0]])
                   for i in range(2)])
    return np.linalg.solve(jx, jth)


def test_five_bar_matches_closed_form_jacobian():
    mech = lib.five_bar()
    for point in [(0.2, 1.3), (-0.3, 1.0), (0.4, 1.6)]:
        q = lib.five_bar_configuration(mech, point)
        np.testing.assert_allclose(mech.analyze(q).jbar, _five_bar_closed_form(q), atol=1e-12)


def test_five_bar_parallel_singularity_distal_links_aligned():
    # B1 = (-1.2, y), B2 = (1.2, y), P = (0, y): |B_i - A_i| = 1 gives y = sqrt(1 - 0.49)
    mech = lib.five_bar()
    y = np.sqrt(1 - 0.7**2)
    q1 = np.arctan2(y, -0.7)
    q3 = np.arctan2(y, 0.7)
    q = np.array([q1, -q1, q3, np.pi - q3])
    assert max(mech.residual(q).values()) < 1e-12
    res = mech.analyze(q)
    assert res.is_unstable
    # the end point moves perpendicular to the aligned distal links with actuators locked
    u = res.unstable_directions[:, 0]
    np.testing.assert_allclose(abs(u[1]), 1.0, atol=1e-9)


def test_five_bar_serial_singularity_leg_stretched():
    mech = lib.five_bar()
    t = np.deg2rad(75.0)  # (60° would put both elbows on one point: also unstable)
    p = np.array([-0.5, 0.0]) + 2.2 * np.array([np.cos(t), np.sin(t)])
    q = lib.five_bar_configuration(mech, p)
    res = mech.analyze(q)
    assert res.is_unmanipulable and not res.is_unstable
    lost = next(f for f in res.singularities if f.kind.name == "UNMANIPULABLE").basis[:, 0]
    np.testing.assert_allclose(abs(lost @ [np.cos(t), np.sin(t)]), 1.0, atol=1e-6)


def test_3rrr_matches_closed_form_jacobian():
    mech = lib.planar_3rrr()
    q = lib.planar_3rrr_configuration((0.05, 0.02), 0.1)
    poses = mech.forward(q)
    ang = np.deg2rad([90.0, 210.0, 330.0])
    jx, jq = np.zeros((3, 3)), np.zeros(3)
    centre = poses["platform"][:2, 3]
    for i in range(3):
        a = np.array([np.cos(ang[i]), np.sin(ang[i])])
        b = poses[f"dist{i + 1}"][:2, 3]
        c = poses[f"dist{i + 1}"][:3, :3] @ [0.6, 0, 0] + poses[f"dist{i + 1}"][:3, 3]
        n = c[:2] - b
        r = c[:2] - centre
        jx[i] = [n @ [-r[1], r[0]], n[0], n[1]]
        jq[i] = n @ np.array([-(b - a)[1], (b - a)[0]])
    np.testing.assert_allclose(mech.analyze(q).jbar, np.linalg.solve(jx, np.diag(jq)),
                               atol=1e-12)


def test_3rpr_reproduces_dedicated_builder_on_random_poses():
    rng = np.random.default_rng(0)
    pl = pp.Planar3RPR.fig7()
    b, p = np.asarray(pl.base_points), np.asarray(pl.platform_points)
    for task, comps in (("translation", 2), ("twist", 3)):
        mech = lib.planar_3rpr(b, p, task=task)
        for _ in range(5):
            pos = b.mean(axis=0) + 0.2 * rng.standard_normal(2)
            ang = 0.3 * rng.standard_normal()
            q = lib.planar_3rpr_configuration(b, p, pos, ang)
            ours = mech.analyze(q)
            d = pl.constrained_jacobians(pos, ang, task=task)
            ref = analyze(d.J_C, d.J_T, d.active)
            assert ours.jbar.shape == (comps, 3)
            np.testing.assert_allclose(ours.jbar, ref.jbar, atol=1e-9)
            np.testing.assert_allclose(ours.velocity_ellipsoid.lengths,
                                       ref.velocity_ellipsoid.lengths, atol=1e-9)


@pytest.mark.parametrize("geometry", ["paper", "6-6", "3-3"])
def test_gough_stewart_reproduces_dedicated_builder_on_random_poses(geometry):
    rng = np.random.default_rng(1)
    if geometry == "paper":
        gs = GoughStewart.paper_iv_c()
    elif geometry == "6-6":
        gs = GoughStewart.symmetric_6_6(base_radius=1.0, platform_radius=0.6,
                                        base_half_angle=np.deg2rad(10.0),
                                        platform_half_angle=np.deg2rad(15.0))
    else:
        gs = None  # 3-3: checked against the closed form only
    if gs is None:
        b, p = lib.octahedral_legs()
    else:
        b, p = np.asarray(gs.base_anchors), np.asarray(gs.platform_anchors)
    for _ in range(4):
        pos = np.array([0.0, 0.0, 1.0]) + 0.1 * rng.standard_normal(3)
        rot = rotation_about(rng.standard_normal(3), 0.3 * rng.standard_normal())
        tp = 0.2 * rng.standard_normal(3)
        mech = lib.gough_stewart(b, p, task_point=tp,
                                 components=("wx", "wy", "wz", "vx", "vy", "vz"))
        q = lib.gough_stewart_configuration(b, p, pos, rot)
        ours = mech.analyze(q)
        # closed form: rows [(r_i × e_i)ᵀ, e_iᵀ] of the inverse Jacobian, J̄ = its inverse
        tips = pos + p @ rot.T
        e = (tips - b) / np.linalg.norm(tips - b, axis=1)[:, None]
        r = tips - (pos + rot @ tp)
        jinv = np.hstack([np.cross(r, e), e])
        np.testing.assert_allclose(ours.jbar, np.linalg.inv(jinv), atol=1e-9)
        if gs is not None:
            d = gs.constrained_jacobians(pos, rot, task_point=tp, task="twist")
            ref = analyze(d.J_C, d.J_T, d.active)
            np.testing.assert_allclose(ours.jbar, ref.jbar, atol=1e-9)
            np.testing.assert_allclose(ours.velocity_ellipsoid.lengths,
                                       ref.velocity_ellipsoid.lengths, rtol=1e-9)


def test_quadruped_is_hyperstatic_with_six_indeterminate_forces():
    mech = lib.quadruped()
    q = lib.quadruped_configuration()
    assert max(mech.residual(q).values()) < 1e-12
    jac = mech.jacobians(q)
    res = jac.analyze()
    assert res.is_hyperstatic and res.is_over_actuated and not res.is_unstable
    # 12 leg joints active; passive: trunk (6) and the feet's rotations (4 × 3)
    assert jac.J_C.shape == (24, 30) and int(jac.active.sum()) == 12
    # independent count: the 4 × 3 foot forces f_k at p_k produce the trunk wrench
    # G f = Σ [(p_k − c) × f_k; f_k]; internal forces are N(G), of dim 12 − rank G
    poses = mech.forward(q)
    c = poses["trunk"][:3, 3]
    feet = [poses[f"shank{k}"] @ [0, 0, -0.35, 1.0] for k in range(1, 5)]
    g = np.hstack([np.vstack([np.cross(np.eye(3), (f[:3] - c)).T * -1, np.eye(3)])
                   for f in feet])
    for f, k in zip(feet, range(4), strict=True):  # the skew block is (p_k − c) ×
        np.testing.assert_allclose(g[:3, 3 * k:3 * k + 3] @ [1.0, 2.0, 3.0],
                                   np.cross(f[:3] - c, [1.0, 2.0, 3.0]), atol=1e-12)
    expected = 12 - np.linalg.matrix_rank(g)
    assert expected == 6
    assert int(res.n_hyperstatic) == expected
    assert res.statics(np.zeros(6)).n_indeterminate == expected
    # mobility: 30 rates − rank J_C = 6, so 12 − 6 = 6 actuator combinations infeasible
    assert int(res.n_infeasible_active) == 12 - (30 - np.linalg.matrix_rank(jac.J_C))


def test_octahedral_truss_singular_when_top_turned_90_degrees():
    mech = lib.octahedral_truss()
    b, p = lib.octahedral_legs()
    for psi, singular in ((0.0, False), (0.4, False), (np.pi / 2, True), (-np.pi / 2, True)):
        rot = rotation_about(Z, psi)
        q = lib.octahedral_configuration((0.0, 0.0, 0.8), rot)
        res = mech.analyze(q)
        tips = np.array([0.0, 0.0, 0.8]) + p @ rot.T
        e = (tips - b) / np.linalg.norm(tips - b, axis=1)[:, None]
        line = np.hstack([np.cross(tips - [0, 0, 0.8], e), e])   # Plücker lines of struts
        s = np.linalg.svd(line, compute_uv=False)
        assert (s[-1] / s[0] < 1e-9) == singular
        assert bool(res.is_unstable) == singular
        assert res.has_passive_internal_motion  # each S-P-S strut spins about its axis
        if not singular:
            np.testing.assert_allclose(res.jbar, np.linalg.inv(line), atol=1e-9)


@pytest.mark.parametrize("name", [n for n, e in models.entries().items() if e.mechanism])
def test_registered_library_models_analyse(name):
    system = models.get(name)
    res = system.analyze()
    assert res.jbar.shape == (system.m, int(system.active.sum()))
    assert bool(res.is_unstable) == (name == "octahedral-truss-singular")


# ------------------------------------------------------------------ grasps and arms
def _same_analysis(ours, ref, *, atol=1e-9):
    """The general builder and a dedicated builder agree on everything that does not
    depend on how the passive motions are parametrised."""
    la, lb = ours.velocity_ellipsoid.lengths, ref.velocity_ellipsoid.lengths
    np.testing.assert_allclose(la, lb, atol=atol, rtol=1e-9)
    fin = np.isfinite(la) & (la > 0)
    for e in (ours.velocity_ellipsoid, ref.velocity_ellipsoid):
        assert e.lengths.shape == la.shape

    def shape_matrix(e):
        u = e.axes[:, fin]
        return u @ np.diag(e.lengths[fin] ** 2) @ u.T

    np.testing.assert_allclose(shape_matrix(ours.velocity_ellipsoid),
                               shape_matrix(ref.velocity_ellipsoid), atol=atol)
    np.testing.assert_allclose(ours.manipulability_jacobian, ref.manipulability_jacobian,
                               atol=atol)
    if ours.closed_form_valid and ref.closed_form_valid:
        np.testing.assert_allclose(ours.jbar, ref.jbar, atol=atol)
    assert ours.kinds == ref.kinds
    for attr in ("n_hyperstatic", "n_unstable", "n_passive_internal", "n_infeasible_active"):
        assert int(getattr(ours, attr)) == int(getattr(ref, attr)), attr


def _dedicated_two_finger(q1, q2, pivoting):
    from manipulability.chains import PlanarChain
    from manipulability.mechanisms.grasp import Contact, Finger, Grasp

    c1 = PlanarChain([1.0, 1.0], base=(-1.0, 0.0))
    c2 = PlanarChain([1.0, 1.0], base=(1.0, 0.0))
    p1, p2 = c1.forward(q1)[:2], c2.forward(q2)[:2]
    kind = "planar_pivot" if pivoting else "planar_rigid"
    return Grasp([Finger.from_chain(c1, q1), Finger.from_chain(c2, q2)],
                 [Contact(0, p1, (0.0, 1.0), kind), Contact(1, p2, (0.0, 1.0), kind)],
                 task_point=0.5 * (p1 + p2), task_components="translation")


@pytest.mark.parametrize("pivoting", [True, False])
def test_two_finger_grasp_reproduces_the_dedicated_grasp_builder(pivoting):
    from manipulability.mechanisms.grasp import paper_two_finger_grasp

    # the paper's configuration (Figs. 4-5), against paper_two_finger_grasp itself
    mech = lib.planar_two_finger_grasp(pivoting=pivoting)
    q = lib.planar_two_finger_configuration(pivoting=pivoting)
    ours = mech.analyze(q)
    _same_analysis(ours, paper_two_finger_grasp(pivoting=pivoting).analyze())
    # Fig. 5: pivoting gives a full ellipse; welded contacts only x translation
    if pivoting:
        assert np.all(ours.velocity_ellipsoid.lengths > 0.1)
    else:
        assert ours.velocity_ellipsoid.lengths[1] == 0.0
        np.testing.assert_allclose(abs(ours.velocity_ellipsoid.axes[0, 0]), 1.0, atol=1e-9)
    # random configurations
    rng = np.random.default_rng(3)
    for _ in range(5):
        q1 = np.array(lib.PAPER_TWO_FINGER_ANGLES[0]) + 0.3 * rng.standard_normal(2)
        q2 = np.array(lib.PAPER_TWO_FINGER_ANGLES[1]) + 0.3 * rng.standard_normal(2)
        mech = lib.planar_two_finger_grasp(q1, q2, pivoting=pivoting)
        q = lib.planar_two_finger_configuration(q1, q2, pivoting=pivoting)
        assert max(mech.residual(q).values()) < 1e-12
        _same_analysis(mech.analyze(q), _dedicated_two_finger(q1, q2, pivoting).analyze())


def _spatial_chain(base, rot, axes, offsets, tool):
    """SerialChain (product of exponentials) of a revolute chain whose joint j sits at
    the accumulated offsets, axis ``axes[j]`` in the base frame, at zero angles."""
    from manipulability.chains import SerialChain
    from manipulability.spatial import make_transform

    screws, p = [], np.array(base[:3, 3], dtype=float)
    for ax, off in zip(axes, offsets, strict=True):
        p = p + rot @ np.asarray(off, dtype=float)
        w = rot @ np.asarray(ax, dtype=float)
        screws.append(np.concatenate([w, -np.cross(w, p)]))
    home = make_transform(rot, p + rot @ np.asarray(tool, dtype=float))
    return SerialChain.from_screws(np.array(screws), home)


def _dedicated_three_finger(angles, rotation, mu=0.5):
    from manipulability.mechanisms.grasp import Contact, Finger, Grasp
    from manipulability.spatial import make_transform

    ang = np.asarray(angles).reshape(3, 3)
    fingers, tips = [], []
    for k, (b, rot) in enumerate(lib.three_finger_geometry()):
        ch = _spatial_chain(make_transform(rot, b), rot, [Z, (0, 1, 0), (0, 1, 0)],
                            [(0, 0, 0), (0, 0, 0), (0.1, 0, 0)], (0.08, 0, 0))
        fingers.append(Finger.from_chain(ch, ang[k]))
        tips.append(ch.forward(ang[k])[:3, 3])
    c = np.mean(tips, axis=0)
    return Grasp(fingers, [Contact(k, tips[k], c - tips[k], "point_with_friction", mu=mu)
                           for k in range(3)], task_point=c)


def test_three_finger_grasp_reproduces_the_dedicated_grasp_builder():
    rng = np.random.default_rng(4)
    for trial in range(5):
        angles = np.array(lib.THREE_FINGER_ANGLES) + (0.2 * rng.standard_normal((3, 3))
                                                      if trial else 0.0)
        rot = rotation_about(rng.standard_normal(3), rng.uniform(0, 2))
        mech = lib.three_finger_grasp(angles, object_rotation=rot)
        q = lib.three_finger_configuration(angles, object_rotation=rot)
        assert max(mech.residual(q).values()) < 1e-12
        ours = mech.analyze(q)
        # the object frame is rotated: the task twist is in world axes either way
        _same_analysis(ours, _dedicated_three_finger(angles, rot).analyze())
        # 3 frictional point contacts: 9 force components against 6 → 3 internal forces
        assert int(ours.n_hyperstatic) == 3 and not ours.is_unstable


def _arm_chains():
    out = []
    for base in lib.two_arm_bases():
        out.append(_spatial_chain(base, base[:3, :3], lib.TWO_ARM_AXES, lib.TWO_ARM_OFFSETS,
                                  lib.TWO_ARM_TOOL))
    return out


def test_two_arm_box_matches_closed_form_and_the_dedicated_builder():
    from manipulability.mechanisms.grasp import Contact, Finger, Grasp

    rng = np.random.default_rng(5)
    chains = _arm_chains()
    for trial in range(4):
        angles = np.array(lib.TWO_ARM_ANGLES) + (0.2 * rng.standard_normal((2, 6))
                                                 if trial else 0.0)
        mech = lib.two_arm_box(angles)
        q = lib.two_arm_box_configuration(angles)
        assert max(mech.residual(q).values()) < 1e-12
        ours = mech.analyze(q)
        tools = [ch.forward(a)[:3, 3] for ch, a in zip(chains, angles, strict=True)]
        centre = 0.5 * (tools[0] + tools[1])
        # closed form of definition (20) for two rigidly coupled non-singular 6R arms:
        # J1 θ̇1 = J2 θ̇2 = v, |θ̇|² = vᵀ M v with M = (J1 J1ᵀ)⁻¹ + (J2 J2ᵀ)⁻¹
        js = [ch.jacobian(a, point=centre) for ch, a in zip(chains, angles, strict=True)]
        m = sum(np.linalg.inv(j @ j.T) for j in js)
        expected = np.sort(1.0 / np.sqrt(np.linalg.eigvalsh(m)))[::-1]
        np.testing.assert_allclose(ours.velocity_ellipsoid.lengths, expected, rtol=1e-9)
        # 12 actuators, 6 DOF; two welded grips: 12 wrench components, 6 internal
        assert int(ours.n_infeasible_active) == 6 and int(ours.n_hyperstatic) == 6
        grasp = Grasp([Finger.from_chain(ch, a) for ch, a in zip(chains, angles, strict=True)],
                      [Contact(k, tools[k], None, "rigid") for k in range(2)],
                      task_point=centre)
        _same_analysis(ours, grasp.analyze())


# ------------------------------------------------------------------------ the Delta robot
def _delta_closed_form(position, theta, *, rb=0.2, rp=0.05, upper=0.3):
    """Classical Delta Jacobian (Clavel; e.g. Codourey 1998): with s_i the vector from
    elbow i to wrist i and e_i = ∂elbow_i/∂θ_i, the rod length constraint
    s_i·(ṗ − e_i θ̇_i) = 0 gives ṗ = J_x⁻¹ J_θ θ̇, J_x rows s_iᵀ, J_θ = diag(s_i·e_i)."""
    jx, jt = np.zeros((3, 3)), np.zeros(3)
    for i, a in enumerate(np.deg2rad([0.0, 120.0, 240.0])):
        r = np.array([np.cos(a), np.sin(a), 0.0])
        z = np.array([0.0, 0.0, 1.0])
        elbow = rb * r + upper * (np.cos(theta[i]) * r - np.sin(theta[i]) * z)
        e = upper * (-np.sin(theta[i]) * r - np.cos(theta[i]) * z)
        s = np.asarray(position) + rp * r - elbow
        jx[i], jt[i] = s, s @ e
    return np.linalg.solve(jx, np.diag(jt))


def test_delta_matches_the_classical_jacobian_and_only_translates():
    rng = np.random.default_rng(6)
    twist = lib.delta_robot(components=("wx", "wy", "wz", "vx", "vy", "vz"))
    mech = lib.delta_robot()
    for _ in range(5):
        pos = np.array([0.0, 0.0, -0.7]) + np.array([0.1, 0.1, 0.08]) * rng.uniform(-1, 1, 3)
        q = lib.delta_configuration(pos)
        assert max(mech.residual(q).values()) < 1e-12
        np.testing.assert_allclose(mech.forward(q)["platform"][:3, 3], pos, atol=1e-12)
        theta = lib.delta_arm_angles(pos)
        res = mech.analyze(q)
        expected = _delta_closed_form(pos, theta)
        np.testing.assert_allclose(res.manipulability_jacobian, expected, atol=1e-9)
        np.testing.assert_allclose(res.jbar, expected, atol=1e-9)
        # six rod spins are the only passive internal motions; no unstable direction
        assert int(res.n_passive_internal) == 6 and not res.is_unstable
        # the platform only translates: on N(J_C) the angular task rows vanish
        jac = twist.jacobians(q)
        _, sv, vh = np.linalg.svd(jac.J_C)
        null = vh[int(np.sum(sv > 1e-10 * sv[0])):].T
        assert null.shape[1] == 9  # 3 platform translations + 6 rod spins
        np.testing.assert_allclose(jac.J_T[:3] @ null, 0.0, atol=1e-10)
        assert np.linalg.matrix_rank(jac.J_T[3:] @ null, tol=1e-9) == 3


def test_every_shipped_model_reads_the_same_from_yaml():
    """The YAML reader (contacts included) gives the same mechanism as the TOML file."""
    from pathlib import Path

    import yaml

    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    import manipulability
    from manipulability.modelfile import loads_model

    rng = np.random.default_rng(5)
    for path in sorted((Path(manipulability.__file__).parent / "data" / "models").glob("*.toml")):
        text = path.read_text()
        from_toml = loads_model(text, format="toml")
        from_yaml = loads_model(yaml.safe_dump(tomllib.loads(text), sort_keys=False), format="yaml")
        q = rng.uniform(-1, 1, from_toml.n)
        a, b = from_toml.jacobians(q), from_yaml.jacobians(q)
        np.testing.assert_array_equal(a.J_C, b.J_C)
        np.testing.assert_array_equal(a.J_T, b.J_T)
        assert a.joint_labels == b.joint_labels and a.rows_of("contact") == b.rows_of("contact")
