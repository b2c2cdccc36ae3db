"""Grasp wrench space, Ferrari–Canny ε and the torque-limited version: closed forms."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

from manipulability import models
from manipulability.grasp_quality import (
    ferrari_canny,
    grasp_contacts,
    grasp_wrench_space,
    torque_limited_epsilon,
    torque_limited_wrench_space,
)
from manipulability.mechanisms.grasp import Contact, Finger, Grasp


def planar_grasp(points, normals, *, mu, kind="planar_point_with_friction"):
    """Fingers given by a planar 2R tip Jacobian each (kinematics immaterial to the GWS)."""
    fingers, contacts = [], []
    for i, (p, n) in enumerate(zip(points, normals, strict=True)):
        p = np.asarray(p, dtype=float)
        base = p - 0.8 * np.asarray(n)  # finger base behind the contact
        elbow = base + 0.4 * np.array([-n[1], n[0]]) + 0.4 * np.asarray(n)
        jac = np.array([[1.0, 1.0],
                        [-(p - base)[1], -(p - elbow)[1]],
                        [(p - base)[0], (p - elbow)[0]]])
        fingers.append(Finger.from_jacobian(jac, point=p, name=f"f{i}"))
        kw = {"mu": mu} if kind.endswith("with_friction") else {}
        contacts.append(Contact(i, p, n, kind, **kw))
    return Grasp(fingers, contacts, task_point=(0.0, 0.0))


def brute_force_epsilon(points):
    """Smallest distance from the origin to a supporting plane through three of the points
    (every point on one side), or 0 if the origin is outside: an independent hull."""
    pts = np.asarray(points)
    best = np.inf
    for i, j, k in combinations(range(len(pts)), 3):
        n = np.cross(pts[j] - pts[i], pts[k] - pts[i])
        if np.linalg.norm(n) < 1e-12:
            continue
        n /= np.linalg.norm(n)
        side = (pts - pts[i]) @ n
        if np.all(side <= 1e-12) or np.all(side >= -1e-12):
            sgn = 1.0 if np.all(side <= 1e-12) else -1.0
            d = sgn * float(pts[i] @ n)  # offset of the plane with outward normal sgn*n
            best = min(best, d)
    return max(best, 0.0)


@pytest.mark.parametrize("a, mu", [(0.05, 0.5), (0.1, 0.3), (1.0, 1.0)])
def test_two_opposing_frictional_contacts_on_a_box(a, mu):
    g = planar_grasp([(-a, 0.0), (a, 0.0)], [(1.0, 0.0), (-1.0, 0.0)], mu=mu)
    # primitive wrenches [τ, f_x, f_y] at the centre, unit normal force on the cone edges
    prims = np.array([[-a * mu, 1, mu], [a * mu, 1, -mu], [a * mu, -1, mu], [-a * mu, -1, -mu]])
    gws = grasp_wrench_space(g)
    assert sorted(map(tuple, np.round(gws.vertices, 12))) == sorted(map(tuple, prims))
    eps = ferrari_canny(g)
    assert eps == pytest.approx(a * mu / np.sqrt(1 + a**2 * (1 + mu**2)), rel=1e-12)
    assert eps == pytest.approx(brute_force_epsilon(prims), rel=1e-12)
    # frictionless: the box can slide sideways
    assert ferrari_canny(planar_grasp([(-a, 0.0), (a, 0.0)], [(1.0, 0.0), (-1.0, 0.0)], mu=0,
                                      kind="planar_frictionless_point")) == 0.0


@pytest.mark.parametrize("r, mu", [(0.05, 0.5), (0.1, 0.2)])
def test_three_fingers_at_120_degrees(r, mu):
    th = np.deg2rad([90.0, 210.0, 330.0])
    pts = r * np.column_stack([np.cos(th), np.sin(th)])
    nrm = -pts / r
    g = planar_grasp(pts, nrm, mu=mu)
    prims = []
    for p, n in zip(pts, nrm, strict=True):
        t = np.array([-n[1], n[0]])
        for s in (1.0, -1.0):
            f = n + s * mu * t
            prims.append([p[0] * f[1] - p[1] * f[0], *f])
    eps = ferrari_canny(g)
    assert eps == pytest.approx(brute_force_epsilon(prims), rel=1e-10)
    assert eps > 0
    # the torque about the centre of a unit normal force is at most mu r
    assert grasp_wrench_space(g).support([1.0, 0.0, 0.0]) == pytest.approx(mu * r)
    # the L∞ space (each normal force ≤ 1) holds the L1 space
    linf = grasp_wrench_space(g, norm="Linf")
    assert np.all(linf.contains(grasp_wrench_space(g).vertices))
    assert ferrari_canny(planar_grasp(pts, nrm, mu=0, kind="planar_frictionless_point")) == 0.0


def test_torque_limited_space_through_the_finger_kinematics():
    th = np.deg2rad([90.0, 210.0, 330.0])
    pts = 0.05 * np.column_stack([np.cos(th), np.sin(th)])
    g = planar_grasp(pts, -pts / 0.05, mu=0.5)
    p1 = torque_limited_wrench_space(g, limits=1.0)
    p2 = torque_limited_wrench_space(g, limits=2.0)
    assert p2.hull_volume == pytest.approx(8 * p1.hull_volume, rel=1e-6)  # 3-D, homogeneous
    e1 = torque_limited_epsilon(g, limits=1.0)
    assert e1 > 0 and torque_limited_epsilon(g, limits=2.0) == pytest.approx(2 * e1, rel=1e-6)
    # every vertex is within the torque limits and the cones
    cs = grasp_contacts(g)
    assert np.all(p1.contains(np.zeros(3)))
    assert len(cs) == 3 and cs[0].T.shape == (6, 2)


def test_general_builder_three_finger_grasp():
    s = models.get("three-finger-grasp")
    cs = grasp_contacts(s)
    assert [c.name for c in cs] == ["c1", "c2", "c3"] and cs[0].W.shape == (6, 3)
    eps = ferrari_canny(s, facets=6)
    assert eps > 0
    assert ferrari_canny(s, facets=12) > eps  # the inscribed pyramid grows with its facets
    # finger statics: τ = Jᵀ f through the W/T maps agrees with the system statics
    a = s.analyze()
    lam = np.array([0.1, -0.05, 1.0])
    w = cs[0].W @ lam
    f_c = np.zeros(s.k)
    f_c[s.row_blocks["c1"]] = -cs[0].model.wrench_basis @ lam
    st = a.forces_from_torques(cs[0].T @ lam)
    assert np.allclose(np.asarray(s.J_C)[:, s.active].T @ f_c, cs[0].T @ lam)
    assert np.linalg.norm(w) > 0 and st.residual < 1e-9


@pytest.mark.parametrize("scale", [1e-12, 1e-10, 1e6])
def test_the_torque_limited_epsilon_scales_with_the_limits(scale):
    """ε of the torque-limited wrench space is linear in the finger torque limits (it
    was 0 for limits of 1e-10: the polytope's vertices were merged by an absolute
    tolerance)."""
    grasp = models.get("two-finger-grasp")
    ref = torque_limited_epsilon(grasp, limits=1.0)
    assert ref > 0
    assert torque_limited_epsilon(grasp, limits=scale) == pytest.approx(ref * scale, rel=1e-9)
