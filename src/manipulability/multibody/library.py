"""Classic mechanisms as :class:`~manipulability.multibody.Mechanism` objects.

Each constructor returns the immutable description; ``*_configuration`` helpers
give an assembled configuration. The same mechanisms ship as model files under
``manipulability/data/models`` (see ``docs/models.md``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..spatial import make_transform, rotation_about
from .core import Joint, LoopClosure, Mechanism, Task

FloatArray = NDArray[np.float64]

__all__ = [
    "delta_robot",
    "five_bar",
    "five_bar_configuration",
    "gough_stewart",
    "gough_stewart_configuration",
    "octahedral_configuration",
    "octahedral_legs",
    "octahedral_nodes",
    "octahedral_truss",
    "planar_3rpr",
    "planar_3rpr_configuration",
    "planar_3rrr",
    "planar_3rrr_configuration",
    "quadruped",
    "quadruped_configuration",
    "translate",
]

Z = (0.0, 0.0, 1.0)


def translate(x: float, y: float, z: float = 0.0) -> FloatArray:
    """Pure translation as a 4×4 transform."""
    return make_transform(translation=(x, y, z))


def _frame_z_to(direction: ArrayLike, origin: ArrayLike) -> FloatArray:
    """A pose whose z axis is ``direction`` (unit), at ``origin``."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    z = np.array(Z)
    c = float(z @ d)
    ax = np.cross(z, d)
    s = float(np.linalg.norm(ax))
    if s < 1e-12:
        rot = np.eye(3) if c > 0 else rotation_about((1.0, 0.0, 0.0), np.pi)
    else:
        rot = rotation_about(ax / s, np.arctan2(s, c))
    return make_transform(rot, origin)


def five_bar(*, base: float = 1.0, proximal: float = 1.0, distal: float = 1.2,
             name: str = "five-bar") -> Mechanism:
    """Planar five-bar linkage (RRRRR), both base joints actuated.

    Base joints at ``(∓base/2, 0)``; proximal links of length ``proximal`` (along
    their x axis), distal links of length ``distal`` meeting at the end point ``P``.
    Coordinates ``(q1, q2, q3, q4)``: ``q1`` base joint of the left leg, ``q2`` its
    elbow, ``q3`` base joint of the right leg, ``q4`` its elbow. The cut joint is the
    revolute at ``P``. Task: velocity ``(vx, vy)`` of ``P``.
    """
    joints = (
        Joint("q1", "revolute", "ground", "prox1", translate(-base / 2, 0.0), Z, active=True),
        Joint("q2", "revolute", "prox1", "dist1", translate(proximal, 0.0), Z),
        Joint("q3", "revolute", "ground", "prox2", translate(base / 2, 0.0), Z, active=True),
        Joint("q4", "revolute", "prox2", "dist2", translate(proximal, 0.0), Z),
    )
    loops = (LoopClosure("P", "revolute", "dist1", "dist2", translate(distal, 0.0),
                         translate(distal, 0.0), Z),)
    return Mechanism(("prox1", "dist1", "prox2", "dist2"), joints, loops,
                     Task("dist1", (distal, 0.0, 0.0), ("vx", "vy")), name=name,
                     description="planar five-bar linkage, base joints actuated; task: "
                                 "velocity of the end point", planar=True)


def five_bar_configuration(mech: Mechanism, point: ArrayLike, *, base: float = 1.0,
                           proximal: float = 1.0, distal: float = 1.2,
                           elbows: tuple[int, int] = (1, -1)) -> FloatArray:
    """Closed-form inverse kinematics of :func:`five_bar`: coordinates putting ``P``
    at ``point`` (elbow signs ``±1`` per leg)."""
    p = np.asarray(point, dtype=float)
    q = np.zeros(4)
    for leg, (ax, sgn) in enumerate(zip((-base / 2, base / 2), elbows, strict=True)):
        r = p - np.array([ax, 0.0])
        dd = float(np.linalg.norm(r))
        c2 = (dd * dd - proximal**2 - distal**2) / (2 * proximal * distal)
        t2 = sgn * np.arccos(np.clip(c2, -1.0, 1.0))
        t1 = np.arctan2(r[1], r[0]) - np.arctan2(distal * np.sin(t2),
                                                 proximal + distal * np.cos(t2))
        q[2 * leg], q[2 * leg + 1] = t1, t2
    return q


def planar_3rrr(*, base_radius: float = 1.0, platform_radius: float = 0.3,
                proximal: float = 0.6, distal: float = 0.6,
                name: str = "3-rrr") -> Mechanism:
    """Symmetric planar 3-RRR parallel robot, base joints actuated.

    Base joints on a circle of ``base_radius`` at angles 90°, 210°, 330°; platform
    joints on a circle of ``platform_radius`` at the same angles (platform frame).
    Leg ``i``: ``a{i}`` (active, at the base) → ``b{i}`` (elbow) → ``c{i}`` (platform
    joint). Tree: leg 1 carries the platform; legs 2 and 3 close at the platform with
    revolute cut joints. Task: planar twist ``(wz, vx, vy)`` of the platform centre.
    """
    ang = np.deg2rad([90.0, 210.0, 330.0])
    joints: list[Joint] = []
    loops: list[LoopClosure] = []
    bodies: list[str] = []
    for i, a in enumerate(ang, start=1):
        bodies += [f"prox{i}", f"dist{i}"]
        joints.append(Joint(f"a{i}", "revolute", "ground", f"prox{i}",
                            translate(base_radius * np.cos(a), base_radius * np.sin(a)), Z,
                            active=True))
        joints.append(Joint(f"b{i}", "revolute", f"prox{i}", f"dist{i}",
                            translate(proximal, 0.0), Z))
        pj = translate(platform_radius * np.cos(a), platform_radius * np.sin(a))
        if i == 1:
            bodies.append("platform")
            joints.append(Joint("c1", "revolute", "dist1", "platform",
                                translate(distal, 0.0), Z, child_origin=pj))
        else:
            loops.append(LoopClosure(f"c{i}", "revolute", "platform", f"dist{i}", pj,
                                     translate(distal, 0.0), Z))
    return Mechanism(tuple(bodies), tuple(joints), tuple(loops),
                     Task("platform", (0.0, 0.0, 0.0), ("wz", "vx", "vy")), name=name,
                     description="planar 3-RRR parallel robot, base joints actuated; task: "
                                 "planar twist of the platform centre", planar=True)


def planar_3rrr_configuration(position: ArrayLike, angle: float, *,
                               base_radius: float = 1.0, platform_radius: float = 0.3,
                               proximal: float = 0.6, distal: float = 0.6,
                               elbows: Sequence[int] = (1, 1, 1)) -> FloatArray:
    """Closed-form coordinates of :func:`planar_3rrr` with the platform centre at
    ``position`` and orientation ``angle`` (elbow signs ``±1`` per leg)."""
    ang = np.deg2rad([90.0, 210.0, 330.0])
    c, s = np.cos(angle), np.sin(angle)
    pos = np.asarray(position, dtype=float)
    q: list[float] = []
    for i, a in enumerate(ang):
        base = base_radius * np.array([np.cos(a), np.sin(a)])
        tip = pos + platform_radius * np.array([c * np.cos(a) - s * np.sin(a),
                                                s * np.cos(a) + c * np.sin(a)])
        r = tip - base
        dd = float(np.linalg.norm(r))
        c2 = (dd * dd - proximal**2 - distal**2) / (2 * proximal * distal)
        t2 = elbows[i] * float(np.arccos(np.clip(c2, -1.0, 1.0)))
        t1 = float(np.arctan2(r[1], r[0]) - np.arctan2(distal * np.sin(t2),
                                                       proximal + distal * np.cos(t2)))
        q += [t1, t2]
        if i == 0:
            q.append(angle - t1 - t2)
    return np.array(q)


def planar_3rpr(base: ArrayLike, platform: ArrayLike, *, name: str = "3-rpr",
                task: str = "translation") -> Mechanism:
    """Planar 3-RPR platform: revolute at the base, prismatic (active) leg, revolute
    at the platform.

    Parameters
    ----------
    base : array_like, shape (3, 2)
        Base joint positions (world).
    platform : array_like, shape (3, 2)
        Platform joint positions in the platform frame.
    task : {"translation", "twist"}
        ``(vx, vy)`` or ``(wz, vx, vy)`` of the platform frame origin.

    Notes
    -----
    Leg ``i``: ``theta{i}`` (revolute at ``base[i]``), ``d{i}`` (prismatic along the
    leg body's x axis, active), ``phi{i}`` (revolute at the platform, a cut joint for
    legs 2 and 3). Leg 1's distal body carries the platform. At zero coordinates leg
    ``i`` points along world x with length 0.
    """
    b = np.asarray(base, dtype=float)
    p = np.asarray(platform, dtype=float)
    joints: list[Joint] = []
    loops: list[LoopClosure] = []
    bodies: list[str] = []
    x = (1.0, 0.0, 0.0)
    for i in range(3):
        k = i + 1
        bodies += [f"leg{k}", f"rod{k}"]
        joints.append(Joint(f"theta{k}", "revolute", "ground", f"leg{k}",
                            translate(b[i, 0], b[i, 1]), Z))
        joints.append(Joint(f"d{k}", "prismatic", f"leg{k}", f"rod{k}", np.eye(4), x,
                            active=True))
        pj = translate(p[i, 0], p[i, 1])
        if i == 0:
            bodies.append("platform")
            joints.append(Joint("phi1", "revolute", "rod1", "platform", np.eye(4), Z,
                                child_origin=pj))
        else:
            loops.append(LoopClosure(f"phi{k}", "revolute", "platform", f"rod{k}", pj,
                                     np.eye(4), Z))
    comps = ("vx", "vy") if task == "translation" else ("wz", "vx", "vy")
    return Mechanism(tuple(bodies), tuple(joints), tuple(loops),
                     Task("platform", (0.0, 0.0, 0.0), comps), name=name,
                     description="planar 3-RPR platform, prismatic legs actuated", planar=True)


def planar_3rpr_configuration(base: ArrayLike, platform: ArrayLike, position: ArrayLike,
                              angle: float) -> FloatArray:
    """Closed-form coordinates of :func:`planar_3rpr` with the platform at a pose."""
    b = np.asarray(base, dtype=float)
    p = np.asarray(platform, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    tips = np.asarray(position, dtype=float) + p @ rot.T
    q: list[float] = []
    for i in range(3):
        dv = tips[i] - b[i]
        th = float(np.arctan2(dv[1], dv[0]))
        q += [th, float(np.linalg.norm(dv))]
        if i == 0:
            q.append(angle - th)
    return np.array(q)


def gough_stewart(base: ArrayLike, platform: ArrayLike, *, task_point: ArrayLike = (0, 0, 0),
                  components: Sequence[str] = ("vx", "vy", "vz"),
                  name: str = "gough-stewart") -> Mechanism:
    """Gough–Stewart platform, UPS legs: universal at the base, active prismatic,
    spherical at the platform.

    Parameters
    ----------
    base : array_like, shape (6, 3)
        Base anchor of each leg (world). Legs may share anchors (3-3, 6-3).
    platform : array_like, shape (6, 3)
        Platform anchor of each leg (platform frame).
    task_point : array_like, shape (3,)
        In the platform frame.
    components : sequence of str

    Notes
    -----
    Leg ``i`` (1…6): ``u{i}`` universal at the base (axes x then y of a base frame
    whose z axis is world z), ``d{i}`` prismatic along the leg body's z axis (active),
    ``s{i}`` spherical at the platform (a tree joint for leg 1, a cut joint for legs
    2…6). Coordinates of a pose: :func:`gough_stewart_configuration`. 21 rates,
    15 constraints.
    """
    b = np.asarray(base, dtype=float)
    bodies, joints, loops = _six_legs(
        lambda k, anchor: Joint(f"u{k}", "universal", "ground", f"cyl{k}", translate(*anchor),
                                (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
        b, np.asarray(platform, dtype=float), top="platform", tip="s")
    return Mechanism(bodies, joints, loops,
                     Task("platform", task_point, tuple(components)), name=name,
                     description="Gough–Stewart platform, UPS legs, prismatic legs actuated")


def _six_legs(
    base_joint: Any, base: FloatArray, top_anchors: FloatArray, *, top: str, tip: str,
) -> tuple[tuple[str, ...], tuple[Joint, ...], tuple[LoopClosure, ...]]:
    """Six prismatic legs between ground and the body ``top``: leg ``k`` is
    ``base_joint(k, base[k-1])`` (ground → ``cyl{k}``), ``d{k}`` prismatic along z
    (active), and a spherical ``{tip}{k}`` at ``top_anchors[k-1]`` (a tree joint for
    leg 1, cut joints for legs 2…6)."""
    joints: list[Joint] = []
    loops: list[LoopClosure] = []
    bodies: list[str] = []
    for i in range(6):
        k = i + 1
        bodies += [f"cyl{k}", f"rod{k}"]
        joints.append(base_joint(k, base[i]))
        joints.append(Joint(f"d{k}", "prismatic", f"cyl{k}", f"rod{k}", np.eye(4), Z,
                            active=True))
        if i == 0:
            bodies.append(top)
            joints.append(Joint(f"{tip}1", "spherical", "rod1", top,
                                child_origin=translate(*top_anchors[0])))
        else:
            loops.append(LoopClosure(f"{tip}{k}", "spherical", top, f"rod{k}",
                                     translate(*top_anchors[i])))
    return tuple(bodies), tuple(joints), tuple(loops)


def _universal_angles(direction: FloatArray) -> tuple[float, float]:
    """Angles ``(a, b)`` with ``Rx(a) Ry(b) z = direction``."""
    d = direction / np.linalg.norm(direction)
    b = float(np.arcsin(np.clip(d[0], -1.0, 1.0)))
    a = float(np.arctan2(-d[1], d[2]))
    return a, b


def _rotvec(rot: FloatArray) -> FloatArray:
    from ..spatial import log_transform

    return log_transform(make_transform(rot))[:3]


def gough_stewart_configuration(base: ArrayLike, platform: ArrayLike, position: ArrayLike,
                                rotation: ArrayLike) -> FloatArray:
    """Closed-form coordinates of :func:`gough_stewart` with the platform at a pose
    (``rotation`` 3×3, ``position`` of the platform frame origin, world)."""
    b = np.asarray(base, dtype=float)
    p = np.asarray(platform, dtype=float)
    rot = np.asarray(rotation, dtype=float)
    tips = np.asarray(position, dtype=float) + p @ rot.T
    q = np.zeros(6 * 3 + 3)
    c = 0
    for i in range(6):
        dv = tips[i] - b[i]
        a, bb = _universal_angles(dv)
        q[c:c + 3] = (a, bb, float(np.linalg.norm(dv)))
        c += 3
        if i == 0:
            r_leg = rotation_about((1.0, 0.0, 0.0), a) @ rotation_about((0.0, 1.0, 0.0), bb)
            q[c:c + 3] = _rotvec(r_leg.T @ rot)
            c += 3
    return q


def delta_robot(*, base_radius: float = 0.2, platform_radius: float = 0.05,
                upper: float = 0.3, lower: float = 0.8, name: str = "delta") -> Mechanism:
    """Clavel's Delta robot with spherical-jointed parallelograms modelled as rods.

    Each leg: an actuated revolute at the base (axis tangent to the base circle),
    an upper arm of length ``upper``, and the parallelogram forearm of length
    ``lower`` modelled as **two** parallel rods with spherical joints at both ends
    (the physical parallelogram), which keeps the platform parallel to the base.
    Spherical rods spin about their own axes: passive internal motions that do not
    move the platform. Task: ``(vx, vy, vz)`` of the platform centre.

    The tree: ground → arm{i} (revolute ``a{i}``, active) → rod{i}l (spherical at the
    arm's elbow, left) and leg 1's left rod carries the platform with a spherical
    joint; every other rod end is a spherical cut joint.
    """
    h = 0.03  # half-width of the parallelogram
    ang = np.deg2rad([0.0, 120.0, 240.0])
    joints: list[Joint] = []
    loops: list[LoopClosure] = []
    bodies: list[str] = []
    for i, a in enumerate(ang, start=1):
        radial = np.array([np.cos(a), np.sin(a), 0.0])
        tangent = np.array([-np.sin(a), np.cos(a), 0.0])
        # frame of the base joint: x radial, y tangent (axis), z up
        rot = np.column_stack([radial, tangent, Z])
        bodies.append(f"arm{i}")
        joints.append(Joint(f"a{i}", "revolute", "ground", f"arm{i}",
                            make_transform(rot, base_radius * radial), (0.0, 1.0, 0.0),
                            active=True))
        for side, sgn in (("l", -1.0), ("r", 1.0)):
            rod = f"rod{i}{side}"
            bodies.append(rod)
            # rod frame: origin at the elbow end, rod along its -z axis
            joints.append(Joint(f"e{i}{side}", "spherical", f"arm{i}", rod,
                                translate(upper, sgn * h, 0.0)))
            pf = make_transform(rot, platform_radius * radial + sgn * h * tangent)
            if i == 1 and side == "l":
                bodies.append("platform")
                joints.append(Joint("w1l", "spherical", rod, "platform",
                                    translate(0.0, 0.0, -lower), child_origin=pf))
            else:
                loops.append(LoopClosure(f"w{i}{side}", "spherical", "platform", rod, pf,
                                         translate(0.0, 0.0, -lower)))
    return Mechanism(tuple(bodies), tuple(joints), tuple(loops),
                     Task("platform", (0.0, 0.0, 0.0), ("vx", "vy", "vz")), name=name,
                     description="Delta robot (parallelogram forearms as two S-S rods), "
                                 "base revolutes actuated; task: platform translation")


def quadruped(*, half_length: float = 0.4, half_width: float = 0.2, thigh: float = 0.35,
              shank: float = 0.35, name: str = "quadruped") -> Mechanism:
    """A quadruped standing on four point feet (spherical contacts with the ground).

    Each leg: hip abduction (revolute about x), hip flexion (revolute about y), knee
    (revolute about y), all actuated; foot contacts are spherical (a point contact
    with friction that does not slip). Tree: foot 1 → leg 1 (reversed) → trunk →
    legs 2…4; feet 2…4 close with spherical cut joints to the ground. Task: the
    trunk's twist at its centre.

    The standing configuration is hyperstatic: 12 contact force components against
    6 trunk degrees of freedom, so 6 internal force directions are indeterminate.
    """
    y = (0.0, 1.0, 0.0)
    x = (1.0, 0.0, 0.0)
    hips = [(half_length, half_width), (half_length, -half_width),
            (-half_length, half_width), (-half_length, -half_width)]
    joints: list[Joint] = []
    loops: list[LoopClosure] = []
    bodies: list[str] = []
    # Leg 1 reversed: foot (ground, spherical) → shank → thigh → hipbody → trunk.
    bodies += ["shank1", "thigh1", "hip1", "trunk"]
    joints.append(Joint("foot1", "spherical", "ground", "shank1",
                        translate(hips[0][0], hips[0][1], 0.0)))
    joints.append(Joint("knee1", "revolute", "shank1", "thigh1", translate(0, 0, shank), y,
                        active=True))
    joints.append(Joint("flex1", "revolute", "thigh1", "hip1", translate(0, 0, thigh), y,
                        active=True))
    joints.append(Joint("abd1", "revolute", "hip1", "trunk",
                        translate(-hips[0][0], -hips[0][1], 0.0), x, active=True))
    for k in range(2, 5):
        hx, hy = hips[k - 1]
        bodies += [f"hip{k}", f"thigh{k}", f"shank{k}"]
        joints.append(Joint(f"abd{k}", "revolute", "trunk", f"hip{k}", translate(hx, hy, 0.0),
                            x, active=True))
        joints.append(Joint(f"flex{k}", "revolute", f"hip{k}", f"thigh{k}", np.eye(4), y,
                            active=True))
        joints.append(Joint(f"knee{k}", "revolute", f"thigh{k}", f"shank{k}",
                            translate(0, 0, -thigh), y, active=True))
        loops.append(LoopClosure(f"foot{k}", "spherical", f"shank{k}", "ground",
                                 translate(0, 0, -shank), translate(hx, hy, 0.0)))
    return Mechanism(tuple(bodies), tuple(joints), tuple(loops),
                     Task("trunk", (0.0, 0.0, 0.0)), name=name,
                     description="quadruped on four point feet (no slip), 12 actuated joints; "
                                 "task: trunk twist")


def quadruped_configuration(*, height: float = 0.6, leg: float = 0.35) -> FloatArray:
    """Standing configuration of :func:`quadruped` (``thigh = shank = leg``): feet
    under the hips, trunk level at ``height``, flexion ``φ = arccos(h / 2 leg)`` and
    knee ``κ = −2 φ`` (closed form)."""
    phi = float(np.arccos(height / (2.0 * leg)))
    kappa = -2.0 * phi
    q = np.zeros(3 + 12)
    q[0:6] = (0.0, phi + kappa, 0.0, -kappa, -phi, 0.0)  # leg 1, foot up to the trunk
    for k in range(3):
        q[6 + 3 * k:9 + 3 * k] = (0.0, phi, kappa)
    return q


def octahedral_nodes(*, side: float = 1.0) -> tuple[FloatArray, FloatArray]:
    """Bottom (world) and top (platform frame) nodes of :func:`octahedral_truss`:
    equilateral triangles of side ``side``, the top one turned by 60° (antiprism)."""
    r = side / np.sqrt(3.0)
    angb = np.deg2rad([90.0, 210.0, 330.0])
    angt = angb - np.deg2rad(60.0)
    bottom = np.stack([r * np.cos(angb), r * np.sin(angb), np.zeros(3)], axis=1)
    top = np.stack([r * np.cos(angt), r * np.sin(angt), np.zeros(3)], axis=1)
    return bottom, top


def octahedral_legs(*, side: float = 1.0) -> tuple[FloatArray, FloatArray]:
    """Per-strut anchors ``(base (6, 3), platform (6, 3))`` of the octahedron: bottom
    node ``k`` connects to top nodes ``k`` and ``k + 1 (mod 3)``."""
    bottom, top = octahedral_nodes(side=side)
    pairs = [(k, j) for k in range(3) for j in (k, (k + 1) % 3)]
    return (np.stack([bottom[k] for k, _ in pairs]), np.stack([top[j] for _, j in pairs]))


def octahedral_truss(*, side: float = 1.0, name: str = "octahedral-truss") -> Mechanism:
    """Octahedral variable-geometry truss: bottom triangle (ground) and top triangle
    (a rigid body) joined by six variable-length struts, spherical joints at both ends.

    Strut ``i``: ``b{i}`` spherical at the bottom node, ``d{i}`` prismatic (active),
    ``t{i}`` spherical at the top node (tree joint for strut 1, cut joints for
    2…6). Each S–P–S strut can spin about its own axis: six passive internal motions
    that move no node. Anchors: :func:`octahedral_legs`. Task: twist of the top
    triangle at its centroid.
    """
    b, p = octahedral_legs(side=side)
    bodies, joints, loops = _six_legs(
        lambda k, anchor: Joint(f"b{k}", "spherical", "ground", f"cyl{k}", translate(*anchor)),
        np.asarray(b), np.asarray(p), top="top", tip="t")
    return Mechanism(bodies, joints, loops,
                     Task("top", (0.0, 0.0, 0.0)), name=name,
                     description="octahedral variable-geometry truss (S-P-S struts), struts "
                                 "actuated; task: twist of the top triangle")


def octahedral_configuration(position: ArrayLike, rotation: ArrayLike, *,
                             side: float = 1.0) -> FloatArray:
    """Closed-form coordinates of :func:`octahedral_truss` with the top triangle at a
    pose (struts not spun: each cylinder is the minimal rotation of z onto the strut)."""
    b, p = octahedral_legs(side=side)
    rot = np.asarray(rotation, dtype=float)
    tips = np.asarray(position, dtype=float) + p @ rot.T
    q = np.zeros(6 * 4 + 3)
    c = 0
    for i in range(6):
        dv = tips[i] - b[i]
        r_leg = _frame_z_to(dv, np.zeros(3))[:3, :3]
        q[c:c + 3] = _rotvec(r_leg)
        q[c + 3] = float(np.linalg.norm(dv))
        c += 4
        if i == 0:
            q[c:c + 3] = _rotvec(r_leg.T @ rot)
            c += 3
    return q
