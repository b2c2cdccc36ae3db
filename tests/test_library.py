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
from manipulability.modelfile import load_model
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
    jcp = jac.J_C[:, ~jac.active]
    s = np.linalg.svd(jcp, compute_uv=False)
    # 9 constraint rows (3 feet × 3), 3 passive rates: N(J_Cpᵀ) has dimension 6
    assert jcp.shape == (9, 3) and int(np.sum(s > 1e-9)) == 3
    assert res.statics(np.zeros(6)).n_indeterminate == 6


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


@pytest.mark.parametrize("name", ["five-bar", "3-rrr", "3-rpr", "gough-stewart-6-6",
                                  "gough-stewart-3-3", "quadruped", "octahedral-truss",
                                  "octahedral-truss-singular"])
def test_registered_library_models_analyse(name):
    prob = models.get(name)
    res = prob.analyze()
    assert res.jbar.shape == (prob.J_T.shape[0], len(prob.active))
    assert bool(res.is_unstable) == (name == "octahedral-truss-singular")


def test_model_files_match_python_constructors():
    from pathlib import Path

    import manipulability

    folder = Path(manipulability.__file__).parent / "data" / "models"
    built = {"five-bar": lib.five_bar(), "quadruped": lib.quadruped(),
             "octahedral-truss": lib.octahedral_truss(), "delta": lib.delta_robot(),
             "3-rrr": lib.planar_3rrr()}
    rng = np.random.default_rng(2)
    for name, mech in built.items():
        loaded = load_model(folder / f"{name}.toml")
        q = rng.uniform(-1, 1, mech.n)
        a, b = mech.jacobians(q), loaded.jacobians(q)
        np.testing.assert_allclose(a.J_C, b.J_C, atol=1e-12)
        np.testing.assert_allclose(a.J_T, b.J_T, atol=1e-12)
        assert a.joint_labels == b.joint_labels
