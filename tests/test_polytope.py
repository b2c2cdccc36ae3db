"""Capacity polytopes: closed forms, pycapacity, independent linear programs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from manipulability import models
from manipulability.chains import SerialChain
from manipulability.multibody import Contact, Joint, Mechanism, Task
from manipulability.multibody.library import translate
from manipulability.polytope import (
    Polytope,
    UnboundedPolytopeError,
    contact_models,
    force_polytope,
    velocity_polytope,
)
from manipulability.system import System

# Franka Emika Panda, modified DH (Craig) as published by Franka: (α_{i-1}, a_{i-1}, θ, d)
PANDA_DH = np.array([(0, 0, 0, 0.333), (-np.pi / 2, 0, 0, 0), (np.pi / 2, 0, 0, 0.316),
                     (np.pi / 2, 0.0825, 0, 0), (-np.pi / 2, -0.0825, 0, 0.384),
                     (np.pi / 2, 0, 0, 0), (np.pi / 2, 0.088, 0, 0)])
PANDA_RATE = np.array([2.175] * 4 + [2.61] * 3)  # rad/s
PANDA_TORQUE = np.array([87.0] * 4 + [12.0] * 3)  # N m


def panda() -> SerialChain:
    flange = np.eye(4)
    flange[2, 3] = 0.107
    return SerialChain.from_dh(PANDA_DH, convention="modified", tool=flange)


def same_points(a, b) -> float:
    """Hausdorff distance between two finite point sets."""
    d = np.linalg.norm(np.asarray(a)[:, None] - np.asarray(b)[None], axis=2)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def corners(lo, hi):
    from itertools import product
    return np.array(list(product(*zip(lo, hi, strict=True))), dtype=float)


# --------------------------------------------------------------------- the record
def test_flat_point_sets_reduce_to_their_affine_hull():
    rng = np.random.default_rng(0)
    plane = rng.normal(size=(40, 2)) @ np.array([[1.0, 0.0, 1.0], [0.0, 1.0, -1.0]])
    p = Polytope.from_vertices(plane + np.array([0.0, 0.0, 0.5]))
    assert p.dim == 2 and p.is_flat and p.volume == 0.0 and p.inscribed_radius == 0.0
    assert p.hull_volume > 0 and np.all(p.contains(plane + np.array([0.0, 0.0, 0.5])))
    assert not p.contains([0.0, 0.0, 0.0])  # off the plane
    seg = Polytope.from_vertices([[0, 0, 0], [1, 1, 1], [2, 2, 2.0]])
    assert seg.dim == 1 and seg.hull_volume == pytest.approx(2 * np.sqrt(3))
    point = Polytope.from_vertices([[1.0, 2.0]] * 3)
    assert point.dim == 0 and point.vertices.shape == (1, 2)


def test_square_support_capability_radius():
    sq = Polytope.from_vertices(corners([-1, -2], [1, 2]))
    assert sq.volume == pytest.approx(8.0) and sq.inscribed_radius == pytest.approx(1.0)
    assert sq.support([1.0, 1.0]) == pytest.approx(3.0)
    assert sq.capability([0.0, 1.0]) == pytest.approx(2.0)
    assert sq.capability([1.0, 1.0]) == pytest.approx(np.sqrt(2))
    assert len(sq.faces) == 1 and sorted(sq.faces[0]) == [0, 1, 2, 3]
    cube = Polytope.from_vertices(corners([-1] * 3, [1] * 3))
    assert cube.A.shape == (6, 3) and len(cube.faces) == 6
    assert all(len(f) == 4 for f in cube.faces)


# --------------------------------------------------- serial arm: pycapacity agrees
@pytest.mark.parametrize("components", [("vx", "vy", "vz"), ("wx", "wy", "wz", "vx", "vy", "vz")])
def test_panda_matches_pycapacity(components):
    pyc = pytest.importorskip("pycapacity.robot")
    from scipy.spatial import ConvexHull

    system = panda().system(np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7]),
                            components=components)
    jac = np.asarray(system.J_T)
    v = velocity_polytope(system, limits=PANDA_RATE)
    ref_v = pyc.velocity_polytope(jac, PANDA_RATE, -PANDA_RATE).vertices.T
    ref_v = ref_v[ConvexHull(ref_v).vertices]
    assert len(v.vertices) == len(ref_v)
    assert same_points(v.vertices, ref_v) < 1e-9 * np.max(np.abs(ref_v))
    f = force_polytope(system, limits=PANDA_TORQUE)
    ref_f = pyc.force_polytope(jac, PANDA_TORQUE, -PANDA_TORQUE).vertices.T
    ref_f = ref_f[ConvexHull(ref_f).vertices]
    assert len(f.vertices) == len(ref_f)
    assert same_points(f.vertices, ref_f) < 1e-9 * np.max(np.abs(ref_f))
    # ours sit exactly on the torque limits (m of them active at each vertex)
    t = f.vertices @ jac / PANDA_TORQUE
    assert np.max(np.abs(t)) <= 1 + 1e-12
    assert np.max(np.sort(np.abs(np.abs(t) - 1), axis=1)[:, len(components) - 1]) < 1e-12


# ---------------------------------------------------------- closed forms, five-bar
def test_five_bar_is_the_image_of_the_box():
    s = models.get("five-bar")
    jbar = np.asarray(s.analyze().jbar)
    lim = np.array([2.0, 0.5])
    v = velocity_polytope(s, limits=lim)
    expected = corners(-lim, lim) @ jbar.T
    assert same_points(v.vertices, expected) < 1e-12
    assert v.volume == pytest.approx(4 * lim.prod() * abs(np.linalg.det(jbar)), rel=1e-12)
    f = force_polytope(s, limits=lim)
    assert f.volume == pytest.approx(4 * lim.prod() / abs(np.linalg.det(jbar)), rel=1e-12)
    assert same_points(f.vertices, corners(-lim, lim) @ np.linalg.inv(jbar)) < 1e-12
    # asymmetric limits: lower before upper
    va = velocity_polytope(s, lower=[-1.0, 0.0], upper=[2.0, 0.5])
    assert same_points(va.vertices, corners([-1.0, 0.0], [2.0, 0.5]) @ jbar.T) < 1e-12
    assert va.capability(-jbar[:, 0]) == pytest.approx(np.linalg.norm(jbar[:, 0]))


# ------------------------------------------- singular and flat configurations
def test_unstable_three_rpr_velocity_is_unbounded_force_is_flat():
    s = models.get("3rpr-fig7")
    a = s.analyze()
    v = velocity_polytope(s)
    u = np.asarray(a.unstable_directions)[:, 0]
    assert not v.bounded and v.lineality.shape == (2, 1)
    assert abs(v.lineality[:, 0] @ u) == pytest.approx(1.0)
    assert v.support(u) == np.inf and v.capability(u) == np.inf and v.volume == np.inf
    assert np.isfinite(v.capability([-u[1], u[0]]))
    f = force_polytope(s)
    assert f.dim == 1 and f.volume == 0.0 and f.inscribed_radius == 0.0
    assert np.max(np.abs(f.vertices @ u)) < 1e-12  # no wrench along the unstable direction
    assert f.capability(u) == 0.0


def test_octahedral_truss_turned_90_degrees_is_flat_without_qhull_errors():
    s = models.get("octahedral-truss-singular")
    v = velocity_polytope(s)
    f = force_polytope(s)
    assert v.lineality.shape[1] == int(s.analyze().n_unstable) == 1
    assert f.dim == 5 and f.is_flat and f.hull_volume > 0


# ----------------------------------------------- independent LP cross-checks
def _lp_velocity_support(s: System, u, lim):
    """max u·J_T θ̇ s.t. J_C θ̇ = 0, |θ̇_a| ≤ lim, by one LP over the joint rates."""
    jc, jt = np.asarray(s.J_C), np.asarray(s.J_T)
    bounds = [(-lim, lim) if a else (None, None) for a in s.active]
    res = linprog(-(u @ jt), A_eq=jc, b_eq=np.zeros(s.k), bounds=bounds, method="highs")
    return -res.fun


def _lp_force_support(s: System, u, lim, cone_rows=None):
    """max u·f_T over (f_T, f_C) with [τ; 0] = J_Tᵀ f_T + J_Cᵀ f_C, |τ| ≤ lim."""
    jc, jt = np.asarray(s.J_C), np.asarray(s.J_T)
    m, k = s.m, s.k
    q = np.hstack([jt.T, jc.T])
    a_eq = q[~s.active]
    a_ub = np.vstack([q[s.active], -q[s.active]])
    b_ub = np.full(a_ub.shape[0], lim)
    if cone_rows is not None:
        a_ub = np.vstack([a_ub, np.hstack([np.zeros((len(cone_rows), m)), -cone_rows])])
        b_ub = np.concatenate([b_ub, np.zeros(len(cone_rows))])
    res = linprog(-np.r_[u, np.zeros(k)], A_ub=a_ub, b_ub=b_ub, A_eq=a_eq,
                  b_eq=np.zeros(a_eq.shape[0]), bounds=[(None, None)] * (m + k), method="highs")
    assert res.status == 0
    return -res.fun


@pytest.mark.parametrize("name", ["two-finger-grasp", "quadruped", "three-finger-grasp",
                                  "gough-stewart-6-6", "five-bar"])
def test_support_functions_match_direct_linear_programs(name):
    s = models.get(name)
    rng = np.random.default_rng(1)
    v = velocity_polytope(s, limits=1.0)
    f = force_polytope(s, limits=1.0)
    for u in rng.normal(size=(6, s.m)):
        ref = _lp_velocity_support(s, u, 1.0)
        assert v.support(u) == pytest.approx(ref, rel=1e-7, abs=1e-9)
        assert f.support(u) == pytest.approx(_lp_force_support(s, u, 1.0), rel=1e-7, abs=1e-9)


def test_friction_cones_on_the_quadruped_match_a_direct_linear_program():
    from manipulability.contacts import linearized_cone

    full = models.get("quadruped")
    s = full.with_task(np.asarray(full.J_T)[3:], ("vx", "vy", "vz"))  # trunk force only
    cm = contact_models(s)
    f = force_polytope(s, limits=20.0, contacts=cm, facets=4)
    # independent cone rows: the contact rows are in the child-side (foot) contact frame;
    # the parent-side (ground) frame is where the cone lives, R = R_aᵀ R_b between them
    mech = full.mechanism
    poses = mech.forward(full.q)
    rows = []
    for c in mech.contacts:
        g, _ = linearized_cone(c.model, facets=4)
        r_ab = (poses[c.parent] @ c.origin)[:3, :3].T @ (poses[c.child] @ c.child_origin)[:3, :3]
        rot = np.kron(np.eye(2), r_ab)
        block = np.zeros((g.shape[0], s.k))
        block[:, s.row_blocks[c.name]] = -g @ c.model.wrench_basis.T @ rot
        rows.append(block)
    rows = np.vstack(rows)
    rng = np.random.default_rng(2)
    for u in rng.normal(size=(8, 3)):
        assert f.support(u) == pytest.approx(_lp_force_support(s, u, 20.0, rows), rel=1e-6,
                                             abs=1e-9)
    # the feet push the trunk up but cannot pull it down; the origin is a vertex
    assert f.support([0.0, 0.0, -1.0]) == pytest.approx(0.0, abs=1e-9)
    assert f.support([0.0, 0.0, 1.0]) > 100.0 and f.inscribed_radius == 0.0
    bilateral = force_polytope(s, limits=20.0)
    assert np.all(bilateral.contains(f.vertices))
    assert bilateral.inscribed_radius > 0


# -------------------------------------------- internal forces widen the polytope
@pytest.mark.parametrize("name, ratio", [("two-finger-grasp", 1.2), ("quadruped", 3.0)])
def test_internal_forces_enlarge_the_force_polytope(name, ratio):
    s = models.get(name)
    with_internal = force_polytope(s, limits=1.0)
    without = force_polytope(s, limits=1.0, internal_forces=False)
    assert np.all(with_internal.contains(without.vertices))
    assert with_internal.volume > ratio * without.volume
    assert with_internal.inscribed_radius > without.inscribed_radius


def squeeze_bar() -> System:
    """A bar on a horizontal slide squeezed by two actuated plungers (planar, frictionless
    point contacts): one hyperstatic internal force, the squeeze."""
    x = (1.0, 0.0, 0.0)
    joints = (Joint("bar", "prismatic", "ground", "bar", np.eye(4), x),
              Joint("f1", "prismatic", "ground", "p1", translate(-1.0, 0.0), x, active=True),
              Joint("f2", "prismatic", "ground", "p2", translate(1.0, 0.0), x, active=True))
    contacts = (Contact("c1", "planar_frictionless_point", "p1", "bar", normal=x,
                        child_origin=translate(-1.0, 0.0)),
                Contact("c2", "planar_frictionless_point", "p2", "bar", normal=(-1.0, 0, 0),
                        child_origin=translate(1.0, 0.0)))
    mech = Mechanism(("bar", "p1", "p2"), joints, (), Task("bar", (0, 0, 0), ("vx",)),
                     planar=True, contacts=contacts, name="squeeze")
    return mech.jacobians(mech.assemble(mech.zero()).q)


def test_squeezed_bar_closed_forms():
    s = squeeze_bar()
    f1, f2 = 3.0, 1.0
    both = force_polytope(s, limits=[f1, f2])
    assert sorted(both.vertices.ravel()) == pytest.approx([-(f1 + f2), f1 + f2])
    least = force_polytope(s, limits=[f1, f2], internal_forces=False)
    assert sorted(least.vertices.ravel()) == pytest.approx([-2 * f2, 2 * f2])
    push = force_polytope(s, limits=[f1, f2], contacts=contact_models(s))
    assert sorted(push.vertices.ravel()) == pytest.approx([-f2, f1])


def test_batches_give_an_array_of_polytopes():
    ch = panda()
    qs = np.zeros((3, 2, 7)) + np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7])
    qs[..., 0] += np.arange(3)[:, None] * 0.2
    s = ch.system(qs, components=("vx", "vy", "vz"))
    out = velocity_polytope(s, limits=PANDA_RATE)
    assert out.shape == (3, 2) and all(isinstance(p, Polytope) for p in out.ravel())
    assert out[1, 0].volume == pytest.approx(velocity_polytope(s[1, 0], limits=PANDA_RATE).volume)


def test_bad_limits_are_input_errors():
    from manipulability.errors import InputError

    s = models.get("five-bar")
    with pytest.raises(InputError, match="positive"):
        velocity_polytope(s, limits=[-1.0, 1.0])
    with pytest.raises(InputError, match="2 numbers"):
        velocity_polytope(s, limits=[1.0, 1.0, 1.0])
    with pytest.raises(InputError, match="lower"):
        force_polytope(s, lower=[1.0, 1.0], upper=[0.0, 2.0])
    assert issubclass(UnboundedPolytopeError, Exception)


# ------------------------------------- one-sided unbounded: rays of the recession cone
def test_wedge_and_half_strip_closed_forms():
    from manipulability.polytope import polyhedron_image

    # f = λ1 (1, 1) + λ2 (−1, 1) + τ (1, 0), λ ≥ 0 (two contacts that only push),
    # |τ| ≤ 1: the segment [−1, 1] × {0} plus the wedge between (±1, 1)
    wedge = polyhedron_image([[1.0, -1.0, 1.0], [1.0, 1.0, 0.0]], [[0.0, 0.0, 1.0]],
                             lower=[-1.0], upper=[1.0], C=[[1.0, 0, 0], [0, 1.0, 0]])
    assert not wedge.bounded and wedge.lineality.shape[1] == 0
    assert same_points(wedge.vertices, [[-1.0, 0.0], [1.0, 0.0]]) < 1e-9
    assert same_points(wedge.rays.T, np.array([[1.0, 1.0], [-1.0, 1.0]]) / np.sqrt(2)) < 1e-9
    rows = {tuple(np.round(np.r_[a, b] * np.sqrt(2), 9))
            for a, b in zip(wedge.A, wedge.b, strict=True)}
    assert rows == {(0.0, -np.round(np.sqrt(2), 9), 0.0), (1.0, -1.0, 1.0), (-1.0, -1.0, 1.0)}
    assert wedge.volume == np.inf and wedge.dim == 2
    assert wedge.support([0.0, 1.0]) == np.inf and wedge.support([0.0, -1.0]) == 0.0
    assert wedge.support([1.0, -2.0]) == pytest.approx(1.0)  # bounded below the wedge
    assert wedge.capability([0.0, 1.0]) == np.inf
    assert wedge.capability([1.0, 0.0]) == pytest.approx(1.0)
    assert wedge.inscribed_radius == 0.0  # the origin is on the facet y = 0
    assert np.all(wedge.contains([[0.0, 5.0], [3.0, 2.5], [-1.0, 0.0]]))
    assert not np.any(wedge.contains([[0.0, -0.1], [3.0, 1.5]]))
    # one push only, the other direction torque-limited: the half-strip |x| ≤ 1, y ≥ 0,
    # shifted down by 2: inscribed radius about the origin min(1, 2) = 1
    strip = polyhedron_image(np.eye(2), [[1.0, 0.0]], lower=[-1.0], upper=[1.0],
                             C=[[0.0, 1.0]])
    shifted = Polytope.from_vertices(strip.vertices - [0.0, 2.0], rays=strip.rays)
    assert same_points(strip.vertices, [[-1.0, 0.0], [1.0, 0.0]]) < 1e-9
    assert strip.rays[:, 0] == pytest.approx([0.0, 1.0])
    assert shifted.inscribed_radius == pytest.approx(1.0) and shifted.capability([0, 1]) == np.inf
    assert shifted.capability([1.0, 0.0]) == pytest.approx(1.0)
    assert shifted.truncated(3.0).volume == pytest.approx(6.0)


def pushed_bar() -> System:
    """A bar on a slide, pushed from the left by a fixed stop and from the right by an
    actuated plunger (frictionless point contacts): the bar's force needs no torque
    towards +x (the stop carries it), an unmanipulable direction with bilateral
    constraints and a half-line with unilateral ones."""
    x = (1.0, 0.0, 0.0)
    joints = (Joint("bar", "prismatic", "ground", "bar", np.eye(4), x),
              Joint("f2", "prismatic", "ground", "p2", translate(1.0, 0.0), x, active=True))
    contacts = (Contact("c1", "planar_frictionless_point", "ground", "bar", normal=x,
                        point=(-1.0, 0.0, 0.0), child_origin=translate(-1.0, 0.0)),
                Contact("c2", "planar_frictionless_point", "p2", "bar", normal=(-1.0, 0, 0),
                        child_origin=translate(1.0, 0.0)))
    mech = Mechanism(("bar", "p2"), joints, (), Task("bar", (0, 0, 0), ("vx",)),
                     planar=True, contacts=contacts, name="pushed")
    return mech.jacobians(mech.assemble(mech.zero()).q)


def test_unilateral_contacts_at_an_unmanipulable_pose_give_a_half_line():
    s = pushed_bar()
    bilateral = force_polytope(s, limits=2.0)
    assert bilateral.lineality.shape[1] == 1 and bilateral.rays.shape[1] == 0
    push = force_polytope(s, limits=2.0, contacts=contact_models(s))
    assert push.lineality.shape[1] == 0 and push.rays[:, 0] == pytest.approx([1.0])
    assert push.vertices.ravel() == pytest.approx([-2.0])  # the plunger pushes back with 2
    assert push.support([1.0]) == np.inf and push.support([-1.0]) == pytest.approx(2.0)
    assert push.inscribed_radius == pytest.approx(2.0) and push.volume == np.inf
    assert push.capability([-1.0]) == pytest.approx(2.0)


@pytest.mark.parametrize("scale", [1e-10, 1e10])
def test_limits_in_any_units_scale_the_polytopes(scale):
    """Vertices are merged relative to the polytope's own size: with an absolute floor
    the planar arm's polytopes collapsed to a point for limits of 1e-10."""
    s = models.get("planar-2r")
    for build in (velocity_polytope, force_polytope):
        ref, out = build(s, limits=1.0), build(s, limits=scale)
        assert out.dim == ref.dim == 2
        assert out.vertices.shape == ref.vertices.shape
        assert out.volume == pytest.approx(ref.volume * scale ** 2, rel=1e-9)


def test_the_hull_of_many_points_takes_memory_of_the_points_not_of_their_square():
    """The affine hull of a point cloud from the right singular vectors alone: the full
    SVD formed a U of points × points (6.7 GiB for the 30000 points here; 3.4 GiB for
    the three-finger grasp's torque-limited wrench space). Run under a 3 GiB address
    space limit."""
    import subprocess
    import sys

    code = ("import resource; resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
            "import numpy as np\n"
            "from manipulability.polytope import Polytope\n"
            "p = Polytope.from_vertices(np.random.default_rng(0).normal(size=(30000, 3)))\n"
            "print(p.dim)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr[-500:]
    assert out.stdout.strip() == "3"


@pytest.mark.parametrize("factor", [1e-12, 1e12])
def test_a_constraint_row_in_other_units_leaves_the_velocity_polytope(factor):
    """``N(J_C)`` is decided on the equilibrated rows, as every rank decision of the
    analysis (the 3-RPR's area came out 4.11 or 1.15 for 4.62 with one closure row
    ×1e±12)."""
    s = models.get("3rpr-fig6")
    jc = np.array(s.J_C)
    jc[0] *= factor
    scaled = System(J_C=jc, J_T=np.asarray(s.J_T), active=np.asarray(s.active))
    ref = velocity_polytope(s)
    assert velocity_polytope(scaled).volume == pytest.approx(ref.volume, rel=1e-9)


@pytest.mark.parametrize("factor", [1e-100, 1e100])
def test_a_task_in_extreme_units_scales_the_velocity_polytope(factor):
    """The convex hull is taken in units of the points' own size: with the Gough–Stewart
    task in units of 1e100 Qhull reported a flat initial simplex."""
    s = models.get("gough-stewart-3-3")
    scaled = System(J_C=np.asarray(s.J_C), J_T=np.asarray(s.J_T) * factor,
                    active=np.asarray(s.active))
    ref, out = velocity_polytope(s), velocity_polytope(scaled)
    assert out.dim == ref.dim == 3
    assert out.vertices.shape == ref.vertices.shape
    assert out.volume == pytest.approx(ref.volume * factor ** 3, rel=1e-9)
    np.testing.assert_allclose(np.sort(out.b) / factor, np.sort(ref.b), rtol=1e-9)
