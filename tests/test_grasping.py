"""The Section III-D analyses as functions of a system (manipulability.grasping).

The general multibody builder's grasps (fingers or legs with contacts, a floating
object or trunk) are checked against the dedicated grasp builder where the same
grasp exists — the paper's two-finger grasp of Figs. 4-5, the three-finger grasp,
the two-arm box — to 1e-9: verdicts, witnesses (as subspaces), contact forces,
squeeze-ellipsoid lengths, friction margins. The quadruped on the ground has
closed forms (weight shared by the feet, Coulomb margin ``μ m g / 4``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import replace

import numpy as np
import pytest

from manipulability import grasping as gr
from manipulability.analysis import Analysis
from manipulability.chains import PlanarChain, SerialChain
from manipulability.errors import InputError
from manipulability.mechanisms.grasp import Contact, Finger, Grasp, paper_two_finger_grasp
from manipulability.multibody import Mechanism
from manipulability.multibody import library as lib
from manipulability.spatial import make_transform, rotation_about
from manipulability.system import System

Z = (0.0, 0.0, 1.0)


def proj(basis: np.ndarray) -> np.ndarray:
    """Orthogonal projector onto the span of the columns of ``basis``."""
    if basis.shape[1] == 0:
        return np.zeros((basis.shape[0], basis.shape[0]))
    q, _ = np.linalg.qr(basis)
    return q @ q.T


def same_subspace(a: np.ndarray, b: np.ndarray, atol: float = 1e-9) -> None:
    assert a.shape == b.shape
    np.testing.assert_allclose(proj(a), proj(b), atol=atol)


def with_contact_type(mech: Mechanism, kind: str, **kw: float | None) -> Mechanism:
    """The same mechanism with every contact of another type (same frames)."""
    contacts = [replace(c, type=kind, **kw) for c in mech.contacts]
    return Mechanism(mech.bodies, mech.joints, mech.loops, mech.task, name=mech.name,
                     ground=mech.ground, planar=mech.planar, contacts=tuple(contacts))


def padded(old: Mechanism, new: Mechanism, q: np.ndarray) -> np.ndarray:
    """``q`` of ``old`` for ``new`` whose contacts allow more motions: each contact's
    coordinates padded with zeros (the added motions come last)."""
    oc, nc = old.contact_columns, new.contact_columns
    head = q[:min(sl.start for sl in oc.values())]
    parts = [head]
    for name, sl in oc.items():
        extra = (nc[name].stop - nc[name].start) - (sl.stop - sl.start)
        parts += [q[sl], np.zeros(extra)]
    return np.concatenate(parts)


def as_system(mech: Mechanism, q: np.ndarray) -> System:
    """The general builder's system (row blocks per loop/contact, column blocks per
    joint/contact, q and the mechanism)."""
    return mech.jacobians(q)


# ------------------------------------------------------------ dedicated twins


def dedicated_two_finger(kind: str, mu: float | None = None) -> Grasp:
    c1 = PlanarChain([1.0, 1.0], base=(-1.0, 0.0))
    c2 = PlanarChain([1.0, 1.0], base=(1.0, 0.0))
    q1, q2 = (np.array(a) for a in lib.PAPER_TWO_FINGER_ANGLES)
    p1, p2 = c1.forward(q1)[:2], c2.forward(q2)[:2]
    return Grasp([Finger.from_chain(c1, q1), Finger.from_chain(c2, q2)],
                 [Contact(0, p1, (0.0, 1.0), kind, mu=mu),
                  Contact(1, p2, (0.0, 1.0), kind, mu=mu)],
                 task_point=0.5 * (p1 + p2), task_components="translation")


def _spatial_chain(base, rot, axes, offsets, tool) -> SerialChain:
    screws, p = [], np.array(base[:3, 3], dtype=float)
    for ax, off in zip(axes, offsets, strict=True):
        p = p + rot @ np.asarray(off, dtype=float)
        w = rot @ np.asarray(ax, dtype=float)
        screws.append(np.concatenate([w, -np.cross(w, p)]))
    home = make_transform(rot, p + rot @ np.asarray(tool, dtype=float))
    return SerialChain.from_screws(np.array(screws), home)


def dedicated_three_finger(mech: Mechanism, q: np.ndarray, angles: np.ndarray, *,
                           mu: float = 0.5, task_point: np.ndarray | None = None) -> Grasp:
    """The dedicated builder's twin of ``lib.three_finger_grasp``, with the same
    contact frames (tangent axes) so that linearised cones coincide."""
    ang = np.asarray(angles).reshape(3, 3)
    poses = mech.forward(q)
    fingers, contacts = [], []
    tips = []
    for k, (b, rot) in enumerate(lib.three_finger_geometry()):
        ch = _spatial_chain(make_transform(rot, b), rot, [Z, (0, 1, 0), (0, 1, 0)],
                            [(0, 0, 0), (0, 0, 0), (0.1, 0, 0)], (0.08, 0, 0))
        fingers.append(Finger.from_chain(ch, ang[k]))
        tips.append(ch.forward(ang[k])[:3, 3])
    c = np.mean(tips, axis=0)
    for k, ct in enumerate(mech.contacts):
        frame = poses[ct.parent] @ ct.origin
        contacts.append(Contact(k, tips[k], c - tips[k], "point_with_friction", mu=mu,
                                tangent=frame[:3, 0]))
    return Grasp(fingers, contacts, task_point=c if task_point is None else task_point)


# ------------------------------------------------------ the paper's Figs. 4-5


@pytest.mark.parametrize("pivoting", [True, False])
def test_paper_two_finger_grasp_both_builders_agree(pivoting):
    mech = lib.planar_two_finger_grasp(pivoting=pivoting)
    q = lib.planar_two_finger_configuration(pivoting=pivoting)
    jac = mech.jacobians(q)
    g = paper_two_finger_grasp(pivoting=pivoting)
    # the bar's frame is at the task point (the midpoint): the same object twist
    for ours, ref in ((gr.grasp_stability(jac, object="bar"), g.stability()),
                      (gr.grasp_manipulability(jac, object="bar"), g.manipulability())):
        assert ours.ok == ref.ok
        same_subspace(ours.directions, ref.directions)
        assert ours.labels == ("wz", "vx", "vy")
    stab = gr.grasp_stability(jac, object="bar")
    assert stab.ok and int(stab.decisions[-1].rank) == 0
    assert stab.decision.name == "rank of J_Cp"  # the closer call: N(J_Cp) = {0}
    man = gr.grasp_manipulability(jac, object="bar")
    # Fig. 5: with pivots every bar twist is reachable; welded, only x translation
    # (the rotation and y are the witnesses)
    if pivoting:
        assert man.ok and int(man.decisions[-1].rank) == 3
    else:
        assert not man.ok
        same_subspace(man.directions, np.array([[1.0, 0, 0], [0, 0, 1.0]]).T)
        assert man.decisions[-1].margin > 1e6  # an exact degeneracy, far from the threshold
    f_t = np.array([0.1, 0.3, -1.0])
    ours_st = gr.grasp_statics(jac, f_t, object="bar", contacts=mech.contacts)
    ref_st = g.statics(f_t)
    np.testing.assert_allclose(ours_st.components, ref_st.components, atol=1e-9)
    np.testing.assert_allclose(ours_st.tau, ref_st.tau, atol=1e-9)
    same_subspace(ours_st.internal_basis, ref_st.internal_basis)
    np.testing.assert_allclose(
        gr.squeeze_ellipsoid(jac, object="bar", contacts=mech.contacts).lengths,
        g.squeeze_ellipsoid().lengths, atol=1e-9)


@pytest.mark.parametrize(("kind", "mu", "stable"), [
    ("planar_point_with_friction", 0.4, True),
    ("planar_frictionless_point", None, False),
])
def test_two_finger_grasp_other_contacts_both_builders_agree(kind, mu, stable):
    base = lib.planar_two_finger_grasp()
    mech = with_contact_type(base, kind, mu=mu)
    q = padded(base, mech, lib.planar_two_finger_configuration())
    sysm = as_system(mech, q)  # contacts come from sysm.mechanism
    g = dedicated_two_finger(kind, mu)
    ours, ref = gr.grasp_stability(sysm, object="bar"), g.stability()
    assert ours.ok == ref.ok == stable
    same_subspace(ours.directions, ref.directions)
    if not stable:  # both normals vertical: the bar slides along x with the fingers locked
        same_subspace(ours.directions, np.array([[0.0, 1.0, 0.0]]).T)
        # a sideways push cannot be resisted
        st = gr.grasp_statics(sysm, [0.0, 1.0, 0.5], object="bar")
        np.testing.assert_allclose(st.unresisted, [0.0, 1.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(st.unresisted, g.statics([0.0, 1.0, 0.5]).unresisted,
                                   atol=1e-12)
    same_subspace(gr.grasp_manipulability(sysm, object="bar").directions,
                  g.manipulability().directions)
    for load in (None, np.array([0.0, 0.0, 0.3])):
        for method in ("lp", "socp"):
            a = gr.friction_feasibility(sysm, load, object="bar", method=method,
                                        max_normal_force=2.0)
            b = g.friction_feasibility(load, method=method, max_normal_force=2.0)
            assert a.feasible == b.feasible
            assert a.margin == pytest.approx(b.margin, abs=1e-9)
            np.testing.assert_allclose(a.contact_margins, b.contact_margins, atol=1e-9)


# ------------------------------------------------------------ three fingers


def test_three_finger_grasp_both_builders_agree():
    rng = np.random.default_rng(11)
    for trial in range(3):
        angles = np.array(lib.THREE_FINGER_ANGLES) + (0.15 * rng.standard_normal((3, 3))
                                                      if trial else 0.0)
        rot = rotation_about(rng.standard_normal(3), rng.uniform(0, 2))
        mech = lib.three_finger_grasp(angles, object_rotation=rot)
        q = lib.three_finger_configuration(angles, object_rotation=rot)
        jac = mech.jacobians(q)
        g = dedicated_three_finger(mech, q, angles)
        kw = {"object": "object", "contacts": mech.contacts}
        for ours, ref in ((gr.grasp_stability(jac, **kw), g.stability()),
                          (gr.grasp_manipulability(jac, **kw), g.manipulability())):
            assert ours.ok and ref.ok
            same_subspace(ours.directions, ref.directions)
        f_t = rng.normal(size=6)
        a, b = gr.grasp_statics(jac, f_t, **kw), g.statics(f_t)
        np.testing.assert_allclose(a.components, b.components, atol=1e-9)
        np.testing.assert_allclose(a.tau, b.tau, atol=1e-9)
        assert a.internal_basis.shape == (9, 3)
        same_subspace(a.internal_basis, b.internal_basis)
        np.testing.assert_allclose(gr.squeeze_ellipsoid(jac, **kw).lengths,
                                   g.squeeze_ellipsoid().lengths, rtol=1e-9)
        weight = np.array([0, 0, 0, 0, 0, 0.5])
        for load in (None, weight):
            for method in ("lp", "socp"):
                r1 = gr.friction_feasibility(jac, load, method=method, tol=1e-8, **kw)
                r2 = g.friction_feasibility(load, method=method, tol=1e-8)
                assert r1.feasible == r2.feasible
                if method == "lp":  # the same two LPs: the same optimum
                    assert r1.margin == pytest.approx(r2.margin, abs=1e-9)
                    assert r1.upper_bound == pytest.approx(r2.upper_bound, abs=1e-9)
                else:  # the same optimum, each certified to within tol
                    assert r1.margin <= r2.upper_bound + 1e-9
                    assert r2.margin <= r1.upper_bound + 1e-9
                    assert r1.margin == pytest.approx(r2.margin, abs=2e-8)


def test_object_twist_at_another_point():
    # the dedicated grasp's task point off the centroid = the general builder's object
    # twist at that point (object_jacobian); witnesses and forces follow the point
    angles = np.array(lib.THREE_FINGER_ANGLES)
    mech = lib.three_finger_grasp(angles)
    q = lib.three_finger_configuration(angles)
    offset = np.array([0.01, -0.02, 0.03])  # in the object's frame (axes = world here)
    centre = mech.forward(q)["object"][:3, 3]
    g = dedicated_three_finger(mech, q, angles, task_point=centre + offset)
    t_o = gr.object_jacobian(mech, q, "object", point=offset)
    jac = mech.jacobians(q)
    f_t = np.array([0.1, -0.2, 0.05, 0.3, 0.2, 0.6])
    a = gr.grasp_statics(jac, f_t, object=t_o, contacts=mech.contacts)
    np.testing.assert_allclose(a.components, g.statics(f_t).components, atol=1e-9)


# ------------------------------------------------------------------ two arms


def test_two_arm_box_both_builders_agree():
    angles = np.array(lib.TWO_ARM_ANGLES)
    mech = lib.two_arm_box(angles)
    q = lib.two_arm_box_configuration(angles)
    jac = mech.jacobians(q)
    chains = [_spatial_chain(b, b[:3, :3], lib.TWO_ARM_AXES, lib.TWO_ARM_OFFSETS,
                             lib.TWO_ARM_TOOL) for b in lib.two_arm_bases()]
    tools = [ch.forward(a)[:3, 3] for ch, a in zip(chains, angles, strict=True)]
    g = Grasp([Finger.from_chain(ch, a) for ch, a in zip(chains, angles, strict=True)],
              [Contact(k, tools[k], None, "rigid") for k in range(2)],
              task_point=0.5 * (tools[0] + tools[1]))
    kw = {"object": "box", "contacts": mech.contacts}
    assert gr.grasp_stability(jac, **kw).ok and gr.grasp_manipulability(jac, **kw).ok
    # two welded grips: 12 wrench components against 6, six internal wrenches, all
    # produced by the arms' torques
    sq = gr.squeeze_ellipsoid(jac, **kw)
    np.testing.assert_allclose(sq.lengths, g.squeeze_ellipsoid().lengths, rtol=1e-9)
    assert int(np.sum((sq.lengths > 0) & np.isfinite(sq.lengths))) == 6
    f_t = np.array([0.0, 0.2, 0.0, 0.0, 0.0, 9.81])
    a, b = gr.grasp_statics(jac, f_t, **kw), g.statics(f_t)
    # the grips' frames differ (world vs each arm's tool frame): compare the wrenches
    # they put on the box, referred to its centre
    assert a.internal_basis.shape == (12, 6) and b.internal_basis.shape == (12, 6)
    np.testing.assert_allclose(np.linalg.norm(a.components), np.linalg.norm(b.components),
                               rtol=1e-9)
    np.testing.assert_allclose(a.tau, b.tau, atol=1e-9)
    r = gr.friction_feasibility(jac, f_t, **kw)
    assert r.feasible and r.margin == np.inf  # rigid grips are bilateral


# ------------------------------------------------------------------ quadruped


def test_quadruped_standing_on_the_ground():
    mech = lib.quadruped()
    q = lib.quadruped_configuration()
    sysm = as_system(mech, q)
    stab = gr.grasp_stability(sysm, object="trunk")
    assert stab.ok and gr.grasp_manipulability(sysm, object="trunk").ok
    # gravity on the trunk: the legs exert m g upwards on it
    mg = 120.0
    st = gr.grasp_statics(sysm, [0, 0, 0, 0, 0, mg], object="trunk")
    lam = st.components.reshape(4, 3)  # (f_t1, f_t2, f_n) per foot, ground on foot
    np.testing.assert_allclose(lam[:, 2], mg / 4, rtol=1e-12)
    np.testing.assert_allclose(lam[:, :2], 0.0, atol=1e-9)
    # 4 × 3 force components against 6 trunk wrench components: 6 internal forces,
    # the core's hyperstatic count
    assert st.internal_basis.shape == (12, 6)
    assert int(sysm.analyze().n_hyperstatic) == 6
    # Coulomb: the best squeeze keeps every foot at μ m g / 4 from its cone's edge
    mu = mech.contacts[0].model.mu
    fr = gr.friction_feasibility(sysm, [0, 0, 0, 0, 0, mg], object="trunk", method="socp",
                                 max_normal_force=mg, tol=1e-9)
    assert fr.feasible
    assert fr.margin == pytest.approx(mu * mg / 4, rel=1e-7)
    # standing on a slope: a horizontal load beyond μ m g cannot be held
    steep = gr.friction_feasibility(sysm, [0, 0, 0, 1.2 * mu * mg, 0, mg], object="trunk",
                                    normalization="total_normal", max_normal_force=mg)
    assert not steep.feasible and steep.margin < 0


def test_quadruped_on_ice_is_unstable():
    # frictionless feet, their frames re-attached so that the standing pose has zero
    # contact coordinates (the non-zero ones: test_quadruped_on_ice_away_from_w_zero)
    base = lib.quadruped()
    q0 = lib.quadruped_configuration()
    poses = base.forward(q0)
    feet = [replace(c, type="frictionless_point", mu=None,
                    child_origin=np.linalg.solve(poses[c.child], poses[c.parent] @ c.origin))
            for c in base.contacts]
    mech = Mechanism(base.bodies, base.joints, base.loops, base.task, planar=False,
                     contacts=tuple(feet))
    q = np.concatenate([q0[:18], np.zeros(20)])
    assert max(mech.residual(q).values()) < 1e-12
    stab = gr.grasp_stability(as_system(mech, q), object="trunk")
    # with the legs locked the trunk slides and turns in the ground plane
    assert not stab.ok
    e = np.eye(6)
    same_subspace(stab.directions, e[:, [2, 3, 4]])
    assert stab.labels[2:5] == ("wz", "vx", "vy")


def test_the_feet_forces_need_the_contact_frames_at_the_configuration():
    # the feet's contact coordinates are not zero at the standing pose: the contact
    # rows are in the foot-side frames, which are turned back into the ground's (normal
    # up) — also when the contacts are named by their bare models
    mech = lib.quadruped()
    q = lib.quadruped_configuration()
    jac = mech.jacobians(q)
    bare = {c.name: c.model for c in mech.contacts}
    load = [0, 0, 0, 0, 0, 1.0]
    by_model = gr.grasp_statics(jac, load, object="trunk", contacts=bare)
    by_object = gr.grasp_statics(jac, load, object="trunk", contacts=mech.contacts)
    np.testing.assert_allclose(by_model.components, by_object.components, atol=1e-12)
    # the vertical load is carried by normal forces only: no tangential components
    assert np.max(np.abs(by_object.components.reshape(4, 3)[:, :2])) < 1e-9


# ------------------------------------------------------ the grasp's System


def test_grasp_system_blocks_and_extras():
    g = paper_two_finger_grasp(pivoting=True)
    s = g.system
    assert isinstance(s, System) and s.mechanism is g
    assert s.task_labels == ("vx", "vy")
    assert s.columns_of("finger") == {"finger0": slice(0, 2), "finger1": slice(2, 4)}
    assert s.columns_of("contact") == {"contact0": slice(4, 5), "contact1": slice(5, 6)}
    for key in ("J", "HT", "B", "A", "A_tilde", "selection", "object_jacobian"):
        assert key in s.extras
    np.testing.assert_array_equal(s.extras["contact_rows"], [[0, 3], [3, 6]])
    np.testing.assert_allclose(s.extras["object_jacobian"][1:], s.J_T, atol=0)
    res = g.analyze()
    assert isinstance(res, Analysis)
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths,
                               s.analyze().velocity_ellipsoid.lengths, atol=0)
    # the functions read the grasp's object and contacts from its extras
    assert gr.grasp_stability(s).ok


def test_errors_name_the_choices():
    mech = lib.planar_two_finger_grasp()
    jac = mech.jacobians(lib.planar_two_finger_configuration())
    with pytest.raises(InputError, match="expected one of: f1j1"):
        gr.grasp_stability(jac, object="box")
    with pytest.raises(InputError, match="object="):
        gr.grasp_stability(jac)
    with pytest.raises(InputError, match="active"):
        gr.grasp_stability(jac, object="f1j1")
    with pytest.raises(InputError, match="contacts="):  # no mechanism to read them from
        gr.grasp_statics(dataclasses.replace(jac, mechanism=None), object="bar")
    with pytest.raises(InputError, match="row blocks are: c1, c2"):
        gr.grasp_statics(jac, object="bar", contacts={"c9": mech.contacts[0].model})
    with pytest.raises(InputError, match="batch shape"):
        s = as_system(mech, lib.planar_two_finger_configuration())
        batched = System(np.stack([s.J_C] * 2), np.stack([s.J_T] * 2), s.active)
        gr.grasp_stability(batched, object=np.zeros((3, s.n)))


@pytest.mark.parametrize("name", ["grasp_any_system.py", "three_finger_grasp.py",
                                  "planar_two_finger.py", "two_arms_box.py"])
def test_grasp_examples_run(name, capsys):
    import runpy
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / name
    runpy.run_path(str(path), run_name="__main__")
    assert "feasible" in capsys.readouterr().out or name != "grasp_any_system.py"


def test_planar_grasp_components_are_spelled_wz():
    g = dedicated_two_finger("planar_pivot")
    g2 = Grasp(g.fingers, g.contacts, task_point=g.task_point, task_components=["wz", "vx"])
    assert g2.system.task_labels == ("wz", "vx")
    assert g.stability().labels == ("wz", "vx", "vy")
    with pytest.raises(InputError, match="expected one of: wz, vx, vy"):
        Grasp(g.fingers, g.contacts, task_point=g.task_point, task_components=["w"])


def test_quadruped_on_ice_away_from_w_zero():
    """The feet keep their frames (contact rotations ``φ + κ`` at the standing pose):
    sliding stays in the ground plane for every contact coordinate."""
    base = lib.quadruped()
    q0 = lib.quadruped_configuration()
    feet = [replace(c, type="frictionless_point", mu=None) for c in base.contacts]
    mech = Mechanism(base.bodies, base.joints, base.loops, base.task, contacts=tuple(feet))
    q = np.concatenate([q0[:18]] + [np.concatenate([q0[18 + 3 * k:21 + 3 * k], [0.0, 0.0]])
                                    for k in range(4)])
    assert max(mech.residual(q).values()) < 1e-12 and np.abs(q[18:]).max() > 0.5
    stab = gr.grasp_stability(as_system(mech, q), object="trunk")
    assert not stab.ok
    same_subspace(stab.directions, np.eye(6)[:, [2, 3, 4]], atol=1e-12)


def _sliding_bar():
    base = lib.planar_two_finger_grasp()
    mech = with_contact_type(base, "planar_frictionless_point")
    return as_system(mech, padded(base, mech, lib.planar_two_finger_configuration()))


def test_the_load_decision_is_a_rank_decision_with_its_tolerance_and_margin():
    from manipulability.linalg import DEFAULT_RTOL

    sysm = _sliding_bar()  # the bar slides along x with the fingers locked
    push = gr.friction_feasibility(sysm, [0.0, 1.0, 0.5], object="bar")
    assert not push.feasible and "the load cannot be resisted" in push.method
    dec = push.load_decision
    assert dec is push.decisions[-1] and int(dec.rank) == 1 and dec.rtol == DEFAULT_RTOL
    assert float(dec.margin) > 1e6  # |unresisted| / |f_T| = 0.89: far from the threshold
    # the same decision, with a tolerance that accepts a 1e-3 relative unresisted part
    slight = [0.0, 1e-3, 0.5]
    assert int(gr.friction_feasibility(sysm, slight, object="bar").load_decision.rank) == 1
    loose = gr.friction_feasibility(sysm, slight, object="bar", rtol=1e-2)
    assert int(loose.load_decision.rank) == 0 and loose.load_decision.rtol == 1e-2
    assert "cannot be resisted" not in loose.method
    # a resisted load: rank 0, every decision of the statics reported with its margin
    held = gr.friction_feasibility(sysm, [0.0, 0.0, 0.3], object="bar")
    assert int(held.load_decision.rank) == 0
    st = gr.grasp_statics(sysm, [0.0, 0.0, 0.3], object="bar")
    names = [d.name for d in st.decisions]
    assert names == ["rank of J_Cp", "rank of the object motion with every actuator locked",
                     "rank of the internal contact forces"]
    assert held.decisions[:-1] == st.decisions or [d.name for d in held.decisions[:-1]] == names
    assert all(float(d.margin) >= 1.0 for d in st.decisions)
    assert st.decision is min(st.decisions, key=lambda d: float(d.margin))


def test_a_failing_lp_is_a_convergence_error(monkeypatch):
    from types import SimpleNamespace

    from manipulability.errors import ConvergenceError

    def broken(*args, **kwargs):
        return SimpleNamespace(status=4, message="numerical difficulties encountered")

    base = lib.planar_two_finger_grasp()
    mech = with_contact_type(base, "planar_point_with_friction", mu=0.5)
    sysm = as_system(mech, padded(base, mech, lib.planar_two_finger_configuration()))
    assert gr.friction_feasibility(sysm, object="bar").method.startswith("lp: inscribed")
    monkeypatch.setattr(gr, "linprog", broken)
    for method in ("lp", "socp"):
        with pytest.raises(ConvergenceError, match=r"friction LP failed \(HiGHS status 4\): "
                                                   r"numerical difficulties"):
            gr.friction_feasibility(sysm, object="bar", method=method)


def test_one_vector_inputs_reject_batches():
    chain = PlanarChain([1.0, 1.0])
    with pytest.raises(InputError, match=r"q must be one vector of shape \(2,\), not a batch; "
                                         r"got shape \(3, 2\)"):
        Finger.from_chain(chain, np.zeros((3, 2)))
    with pytest.raises(InputError, match=r"f_T must be one vector of shape \(3,\)"):
        gr.grasp_statics(_sliding_bar(), np.zeros((2, 3)), object="bar")


def test_grasp_description_errors_carry_the_key_path():
    from manipulability.errors import ModelError

    ch = PlanarChain([1.0, 1.0])
    f = Finger.from_chain(ch, [0.3, 0.4])
    cases = [
        (lambda: Grasp([f], [Contact(1, [1.0, 1.0], [0.0, 1.0], "planar_pivot")],
                       task_point=[1.0, 1.0]),
         ("contacts", 0, "finger")),
        (lambda: Grasp([f], [Contact(0, [1.0, 1.0], [0.0, 1.0], "planar_pivot"),
                             Contact(0, [1.0, 1.0, 0.0], Z, "point_with_friction", mu=0.5)],
                       task_point=[1.0, 1.0]),
         ("contacts", 1, "model")),
        (lambda: Grasp([f], [Contact(0, [1.0, 1.0], [0.0, 1.0], "planar_pivot", link=7)],
                       task_point=[1.0, 1.0]),
         ("contacts", 0, "link")),
    ]
    for build, key_path in cases:
        with pytest.raises(ModelError) as info:
            build()
        assert info.value.key_path == key_path
