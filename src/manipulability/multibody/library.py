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

from ..errors import InputError
from ..spatial import log_rotation, make_transform, rotation_about
from .core import Contact, Joint, LoopClosure, Mechanism, Task

FloatArray = NDArray[np.float64]

__all__ = [
    "PAPER_TWO_FINGER_ANGLES",
    "THREE_FINGER_ANGLES",
    "TWO_ARM_ANGLES",
    "TWO_ARM_AXES",
    "TWO_ARM_OFFSETS",
    "TWO_ARM_TOOL",
    "delta_arm_angles",
    "delta_configuration",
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
    "planar_two_finger_configuration",
    "planar_two_finger_grasp",
    "quadruped",
    "quadruped_configuration",
    "three_finger_configuration",
    "three_finger_geometry",
    "three_finger_grasp",
    "translate",
    "two_arm_bases",
    "two_arm_box",
    "two_arm_box_configuration",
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


def five_bar_configuration(mech: Mechanism, point: ArrayLike, *,
                           elbows: tuple[int, int] = (1, -1)) -> FloatArray:
    """Closed-form inverse kinematics of a :func:`five_bar` mechanism: coordinates putting
    ``P`` at ``point`` (elbow signs ``±1`` per leg).

    The link lengths and base positions are read from ``mech`` itself, so the
    configuration always belongs to the mechanism it is given.
    """
    joints = {j.name: j for j in mech.joints}
    if set(joints) != {"q1", "q2", "q3", "q4"} or [lp.name for lp in mech.loops] != ["P"]:
        raise InputError(f"five_bar_configuration: {mech.name!r} is not a five-bar of "
                         "five_bar() (joints q1..q4, loop P)")
    bases = (float(joints["q1"].origin[0, 3]), float(joints["q3"].origin[0, 3]))
    proximal = float(joints["q2"].origin[0, 3])
    distal = float(mech.loops[0].origin[0, 3])
    p = np.asarray(point, dtype=float)
    q = np.zeros(4)
    for leg, (ax, sgn) in enumerate(zip(bases, elbows, strict=True)):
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
            q[c:c + 3] = log_rotation(r_leg.T @ rot)
            c += 3
    return q


#: Half-width of the Delta robot's parallelogram forearms (the two rods' offset).
_DELTA_HALF_WIDTH = 0.03


def delta_robot(*, base_radius: float = 0.2, platform_radius: float = 0.05,
                upper: float = 0.3, lower: float = 0.8,
                components: Sequence[str] = ("vx", "vy", "vz"),
                name: str = "delta") -> Mechanism:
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
    h = _DELTA_HALF_WIDTH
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
                     Task("platform", (0.0, 0.0, 0.0), tuple(components)), name=name,
                     description="Delta robot (parallelogram forearms as two S-S rods), "
                                 "base revolutes actuated; task: platform translation")


def quadruped(*, half_length: float = 0.4, half_width: float = 0.2, thigh: float = 0.35,
              shank: float = 0.35, mu: float = 0.6, name: str = "quadruped") -> Mechanism:
    """A quadruped standing on four point feet: floating trunk, frictional point
    contacts with the ground.

    The trunk is a free body (``floating`` joint ``trunk`` from the ground, passive).
    Each leg ``k``: hip abduction ``abd{k}`` (revolute about the trunk's x), hip
    flexion ``flex{k}`` (about y), knee ``knee{k}`` (about y, the shank hanging
    ``thigh`` below the hip), all actuated. Foot ``k`` is a ``point_with_friction``
    contact ``foot{k}`` between the ground (parent; normal +z, so the ground pushes
    the foot up) and the shank's end. Task: the trunk's twist at its centre.

    Standing, 4 × 3 contact force components balance the 6 trunk wrench components:
    the stance is hyperstatic with ``12 − 6 = 6`` indeterminate internal forces.
    """
    y = (0.0, 1.0, 0.0)
    x = (1.0, 0.0, 0.0)
    hips = _quadruped_hips(half_length, half_width)
    joints: list[Joint] = [Joint("trunk", "floating", "ground", "trunk")]
    contacts: list[Contact] = []
    bodies: list[str] = ["trunk"]
    for k in range(1, 5):
        hx, hy = hips[k - 1]
        bodies += [f"hip{k}", f"thigh{k}", f"shank{k}"]
        joints.append(Joint(f"abd{k}", "revolute", "trunk", f"hip{k}", translate(hx, hy, 0.0),
                            x, active=True))
        joints.append(Joint(f"flex{k}", "revolute", f"hip{k}", f"thigh{k}", np.eye(4), y,
                            active=True))
        joints.append(Joint(f"knee{k}", "revolute", f"thigh{k}", f"shank{k}",
                            translate(0, 0, -thigh), y, active=True))
        contacts.append(Contact(f"foot{k}", "point_with_friction", "ground", f"shank{k}",
                                (hx, hy, 0.0), Z, translate(0, 0, -shank), mu=mu))
    return Mechanism(tuple(bodies), tuple(joints), (), Task("trunk", (0.0, 0.0, 0.0)),
                     name=name, contacts=tuple(contacts),
                     description="quadruped: floating trunk on four frictional point feet, "
                                 "12 actuated joints; task: trunk twist")


def _quadruped_hips(half_length: float, half_width: float) -> list[tuple[float, float]]:
    return [(half_length, half_width), (half_length, -half_width),
            (-half_length, half_width), (-half_length, -half_width)]


def quadruped_configuration(*, height: float = 0.6, leg: float = 0.35) -> FloatArray:
    """Standing configuration of :func:`quadruped` (``thigh = shank = leg``): trunk level
    at ``height`` above its feet, feet under the hips, flexion ``φ = arccos(h / 2 leg)``
    and knee ``κ = −2 φ`` (closed form).

    Coordinates: trunk ``(0, 0, 0, 0, 0, height)``, legs ``(0, φ, κ)``, then each
    foot contact's relative rotation (rotation vector of the shank's world rotation
    ``Ry(φ + κ)``): ``(0, −φ, 0)``.
    """
    phi = float(np.arccos(height / (2.0 * leg)))
    kappa = -2.0 * phi
    return np.concatenate([[0.0, 0.0, 0.0, 0.0, 0.0, height], np.tile([0.0, phi, kappa], 4),
                           np.tile([0.0, phi + kappa, 0.0], 4)])


# ----------------------------------------------------------------- the Delta robot
def _delta_legs(base_radius: float, platform_radius: float
                ) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    """Per leg: (radial, tangent, base-joint frame rotation)."""
    out = []
    for a in np.deg2rad([0.0, 120.0, 240.0]):
        radial = np.array([np.cos(a), np.sin(a), 0.0])
        tangent = np.array([-np.sin(a), np.cos(a), 0.0])
        out.append((radial, tangent, np.column_stack([radial, tangent, Z])))
    return out


def delta_arm_angles(position: ArrayLike, *, base_radius: float = 0.2,
                     platform_radius: float = 0.05, upper: float = 0.3,
                     lower: float = 0.8, branch: int = 1) -> FloatArray:
    """Closed-form inverse kinematics of :func:`delta_robot`: the three arm angles
    putting the platform centre at ``position``.

    Arm ``i`` turns by ``θ_i`` about its tangent axis; its elbow is at
    ``b r_i + upper (cos θ_i r_i − sin θ_i z)`` (``r_i`` radial). With ``u`` the
    vector from the arm joint to the wrist ``position + p r_i``, ``|elbow − wrist| =
    lower`` reads ``a cos θ − c sin θ = K`` (``a = u·r_i``, ``c = u·z``, ``K =
    (upper² + |u|² − lower²) / 2 upper``), solved as ``θ = −atan2(c, a) ± arccos(K /
    √(a² + c²))``; ``branch = 1`` takes ``+`` (elbows out).

    Raises
    ------
    InputError
        If the position is out of reach.
    """
    p = np.asarray(position, dtype=float)
    out = np.zeros(3)
    for i, (radial, _, _) in enumerate(_delta_legs(base_radius, platform_radius)):
        u = p + (platform_radius - base_radius) * radial
        a, c = float(u @ radial), float(u[2])
        k = (upper**2 + float(u @ u) - lower**2) / (2.0 * upper)
        rho = float(np.hypot(a, c))
        if rho == 0.0 or abs(k) > rho:
            raise InputError(f"platform position {p.tolist()} is out of reach of arm {i + 1}")
        out[i] = -np.arctan2(c, a) + branch * np.arccos(k / rho)
    return out


def delta_configuration(position: ArrayLike, *, base_radius: float = 0.2,
                        platform_radius: float = 0.05, upper: float = 0.3,
                        lower: float = 0.8, branch: int = 1) -> FloatArray:
    """Assembled coordinates of :func:`delta_robot` with the platform centre at
    ``position`` (platform parallel to the base): arm angles from
    :func:`delta_arm_angles`, each rod turned by the minimal rotation onto its
    elbow-to-wrist direction (rods not spun about their axes)."""
    mech_h = _DELTA_HALF_WIDTH
    p = np.asarray(position, dtype=float)
    th = delta_arm_angles(p, base_radius=base_radius, platform_radius=platform_radius,
                          upper=upper, lower=lower, branch=branch)
    q: list[float] = []
    for i, (radial, tangent, rot) in enumerate(_delta_legs(base_radius, platform_radius)):
        q.append(float(th[i]))
        r_arm = rot @ rotation_about((0.0, 1.0, 0.0), th[i])
        for sgn in (-1.0, 1.0):
            elbow = base_radius * radial + r_arm @ np.array([upper, sgn * mech_h, 0.0])
            wrist = p + platform_radius * radial + sgn * mech_h * tangent
            r_rod = _frame_z_to(elbow - wrist, np.zeros(3))[:3, :3]  # rod along its −z
            q += list(log_rotation(r_arm.T @ r_rod))
            if i == 0 and sgn < 0:
                q += list(log_rotation(r_rod.T @ rot))
    return np.array(q)


# ------------------------------------------------------------- grasps and arms
def _attach(tree: Mechanism, q_tree: FloatArray, name: str, kind: str, parent: str,
            child: str, point: ArrayLike, normal: ArrayLike | None, **kw: Any) -> Contact:
    """A contact between ``parent`` and ``child`` at the world ``point`` with the world
    ``normal``, its two frames coinciding at ``q_tree`` (zero contact coordinates)."""
    poses = tree.forward(q_tree)
    ta, tb = poses[parent], poses[child]
    p_local = np.linalg.solve(ta, np.append(np.asarray(point, dtype=float), 1.0))[:3]
    n_local = None if normal is None else ta[:3, :3].T @ np.asarray(normal, dtype=float)
    probe = Contact(name, kind, parent, child, p_local, n_local, **kw)
    return Contact(name, kind, parent, child, p_local, n_local,
                   np.linalg.solve(tb, ta @ probe.origin), **kw)


def _with_contacts(tree: Mechanism, contacts: Sequence[Contact], task: Task, *, name: str,
                   description: str) -> Mechanism:
    return Mechanism(tree.bodies, tree.joints, tree.loops, task, name=name,
                     description=description, ground=tree.ground, planar=tree.planar,
                     contacts=tuple(contacts))


#: Joint angles of the paper's Figs. 4–5 grasp (our geometry, as in
#: :func:`manipulability.mechanisms.grasp.paper_two_finger_grasp`): first links
#: vertical, second links at ∓45° towards the centre.
PAPER_TWO_FINGER_ANGLES = ((np.pi / 2, -np.pi / 4), (np.pi / 2, np.pi / 4))


def _two_finger_tree(q1: ArrayLike, q2: ArrayLike, lengths: ArrayLike, bases: ArrayLike
                     ) -> tuple[Mechanism, FloatArray, FloatArray, FloatArray]:
    ln = np.asarray(lengths, dtype=float)
    b = np.asarray(bases, dtype=float)
    joints: list[Joint] = []
    bodies: list[str] = []
    for i in range(2):
        k = i + 1
        bodies += [f"f{k}l1", f"f{k}l2"]
        joints.append(Joint(f"f{k}j1", "revolute", "ground", f"f{k}l1",
                            translate(b[i, 0], b[i, 1]), Z, active=True))
        joints.append(Joint(f"f{k}j2", "revolute", f"f{k}l1", f"f{k}l2",
                            translate(ln[0], 0.0), Z, active=True))
    bodies.append("bar")
    joints.append(Joint("bar", "planar", "ground", "bar", axis=Z))
    tree = Mechanism(tuple(bodies), tuple(joints), (), Task("bar", components=("vx", "vy")),
                     planar=True)
    qa = np.concatenate([np.asarray(q1, dtype=float), np.asarray(q2, dtype=float)])
    poses = tree.forward(np.concatenate([qa, np.zeros(3)]))
    tips = [poses[f"f{k}l2"] @ np.array([ln[1], 0.0, 0.0, 1.0]) for k in (1, 2)]
    mid = 0.5 * (tips[0][:3] + tips[1][:3])
    q_tree = np.concatenate([qa, [0.0, mid[0], mid[1]]])
    return tree, q_tree, np.stack([t[:3] for t in tips]), mid


def planar_two_finger_grasp(q1: ArrayLike = PAPER_TWO_FINGER_ANGLES[0],
                            q2: ArrayLike = PAPER_TWO_FINGER_ANGLES[1], *,
                            pivoting: bool = True, lengths: ArrayLike = (1.0, 1.0),
                            bases: ArrayLike = ((-1.0, 0.0), (1.0, 0.0)),
                            normal: ArrayLike = (0.0, 1.0),
                            name: str | None = None) -> Mechanism:
    """The planar two-finger grasp of the paper's Figs. 4–5, built at finger angles
    ``q1``, ``q2``.

    Two planar 2R fingers (joints ``f{k}j1`` at ``bases[k-1]``, ``f{k}j2``, active,
    links ``lengths``) hold a bar between their tips; the bar is a free planar body
    (``planar`` joint ``bar``, passive) whose frame is at the midpoint of the tips,
    axes along the world's at this configuration. Contacts ``c1``, ``c2`` at the
    tips: ``planar_pivot`` (``pivoting=True``, Fig. 4: the fingers may pivot) or
    ``planar_rigid`` (welded, Fig. 5's degenerate case); ``normal`` (world, the same
    for both) only orients the contact frames. Task: the bar midpoint's ``(vx,
    vy)``. Coordinates: :func:`planar_two_finger_configuration`.
    """
    tree, q_tree, tips, _ = _two_finger_tree(q1, q2, lengths, bases)
    kind = "planar_pivot" if pivoting else "planar_rigid"
    nrm = np.append(np.asarray(normal, dtype=float), 0.0)
    contacts = [_attach(tree, q_tree, f"c{k}", kind, f"f{k}l2", "bar", tips[k - 1], nrm)
                for k in (1, 2)]
    label = "pivoting" if pivoting else "welded"
    return _with_contacts(tree, contacts, Task("bar", (0.0, 0.0, 0.0), ("vx", "vy")),
                          name=name or f"two-finger-grasp-{label}",
                          description=f"planar two-finger grasp of the paper's Figs. 4-5, "
                                      f"{label} contacts; task: translation of the bar's "
                                      "midpoint")


def planar_two_finger_configuration(q1: ArrayLike = PAPER_TWO_FINGER_ANGLES[0],
                                    q2: ArrayLike = PAPER_TWO_FINGER_ANGLES[1], *,
                                    pivoting: bool = True, lengths: ArrayLike = (1.0, 1.0),
                                    bases: ArrayLike = ((-1.0, 0.0), (1.0, 0.0))
                                    ) -> FloatArray:
    """Assembled coordinates of :func:`planar_two_finger_grasp` (same arguments):
    finger angles, bar ``(0, x_mid, y_mid)``, zero pivot angles."""
    _, q_tree, _, _ = _two_finger_tree(q1, q2, lengths, bases)
    return np.concatenate([q_tree, np.zeros(2 if pivoting else 0)])


#: Default joint angles of :func:`three_finger_grasp` (each finger: base turn,
#: raise, bend).
THREE_FINGER_ANGLES = ((0.0, -0.9, 1.2), (0.1, -0.8, 1.1), (-0.1, -1.0, 1.3))


def three_finger_geometry(*, base_radius: float = 0.12, lengths: ArrayLike = (0.1, 0.08)
                          ) -> list[tuple[FloatArray, FloatArray]]:
    """Base position and base-frame rotation of each finger of
    :func:`three_finger_grasp`: bases on a circle at 90°, 210°, 330°, each frame's x
    axis pointing to the centre, z up."""
    out = []
    for a in np.deg2rad([90.0, 210.0, 330.0]):
        out.append((base_radius * np.array([np.cos(a), np.sin(a), 0.0]),
                    rotation_about(Z, a + np.pi)))
    return out


def _three_finger_tree(angles: ArrayLike, base_radius: float, lengths: ArrayLike,
                       rotation: ArrayLike | None
                       ) -> tuple[Mechanism, FloatArray, FloatArray, FloatArray]:
    ln = np.asarray(lengths, dtype=float)
    ang = np.asarray(angles, dtype=float).reshape(3, 3)
    y = (0.0, 1.0, 0.0)
    joints: list[Joint] = []
    bodies: list[str] = []
    for k, (b, rot) in enumerate(three_finger_geometry(base_radius=base_radius,
                                                       lengths=ln), start=1):
        bodies += [f"f{k}a", f"f{k}b", f"f{k}c"]
        joints.append(Joint(f"f{k}j1", "revolute", "ground", f"f{k}a", make_transform(rot, b),
                            Z, active=True))
        joints.append(Joint(f"f{k}j2", "revolute", f"f{k}a", f"f{k}b", np.eye(4), y,
                            active=True))
        joints.append(Joint(f"f{k}j3", "revolute", f"f{k}b", f"f{k}c", translate(ln[0], 0.0),
                            y, active=True))
    bodies.append("object")
    joints.append(Joint("object", "floating", "ground", "object"))
    tree = Mechanism(tuple(bodies), tuple(joints), (), Task("object"))
    poses = tree.forward(np.concatenate([ang.ravel(), np.zeros(6)]))
    tips = np.stack([(poses[f"f{k}c"] @ np.array([ln[1], 0.0, 0.0, 1.0]))[:3]
                     for k in (1, 2, 3)])
    centre = tips.mean(axis=0)
    rot_obj = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    q_tree = np.concatenate([ang.ravel(), log_rotation(rot_obj), centre])
    return tree, q_tree, tips, centre


def three_finger_grasp(angles: ArrayLike = THREE_FINGER_ANGLES, *,
                       base_radius: float = 0.12, lengths: ArrayLike = (0.1, 0.08),
                       mu: float = 0.5, object_rotation: ArrayLike | None = None,
                       name: str = "three-finger-grasp") -> Mechanism:
    """Three spatial RRR fingers holding an object with frictional point contacts,
    built at the finger joint angles ``angles`` (3 × 3).

    Finger ``k``: ``f{k}j1`` about z at its base (:func:`three_finger_geometry`),
    ``f{k}j2`` and ``f{k}j3`` about the finger's y axis, links ``lengths`` along its x
    axis; all active. The object is a free body (``floating`` joint ``object``,
    passive) whose frame sits at the centroid of the fingertips with rotation
    ``object_rotation`` (default identity). Contacts ``c{k}``:
    ``point_with_friction`` (``mu``) at fingertip ``k``, normal from the tip towards
    the centroid. Task: the object's twist at its frame origin.
    Coordinates: :func:`three_finger_configuration`.
    """
    tree, q_tree, tips, centre = _three_finger_tree(angles, base_radius, lengths,
                                                    object_rotation)
    contacts = [_attach(tree, q_tree, f"c{k}", "point_with_friction", f"f{k}c", "object",
                        tips[k - 1], centre - tips[k - 1], mu=mu) for k in (1, 2, 3)]
    return _with_contacts(tree, contacts, Task("object"), name=name,
                          description="three RRR fingers, frictional point contacts; task: "
                                      "object twist")


def three_finger_configuration(angles: ArrayLike = THREE_FINGER_ANGLES, *,
                               base_radius: float = 0.12, lengths: ArrayLike = (0.1, 0.08),
                               object_rotation: ArrayLike | None = None) -> FloatArray:
    """Assembled coordinates of :func:`three_finger_grasp` (same arguments): finger
    angles, object pose (rotation vector, centroid of the tips), zero contact
    rotations."""
    _, q_tree, _, _ = _three_finger_tree(angles, base_radius, lengths, object_rotation)
    return np.concatenate([q_tree, np.zeros(9)])


#: Joint axes (in each arm's base frame at zero angles) and link offsets of the 6R
#: arms of :func:`two_arm_box`: yaw, shoulder, elbow, forearm roll, wrist pitch,
#: wrist roll.
TWO_ARM_AXES = ((0, 0, 1), (0, 1, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (1, 0, 0))
TWO_ARM_OFFSETS = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.3), (0.45, 0.0, 0.0), (0.2, 0.0, 0.0),
                   (0.2, 0.0, 0.0), (0.08, 0.0, 0.0))
#: Default joint angles of the two arms of :func:`two_arm_box`.
TWO_ARM_ANGLES = ((0.1, -0.5, 1.1, 0.3, -0.7, 0.2), (-0.15, -0.45, 1.0, -0.25, -0.6, -0.1))
#: Tool point of each arm in its last link's frame.
TWO_ARM_TOOL = (0.1, 0.0, 0.0)


def two_arm_bases(*, separation: float = 1.2) -> list[FloatArray]:
    """Base poses of the two arms of :func:`two_arm_box`: at ``(∓separation/2, 0, 0)``,
    facing each other."""
    return [make_transform(np.eye(3), (-separation / 2, 0.0, 0.0)),
            make_transform(rotation_about(Z, np.pi), (separation / 2, 0.0, 0.0))]


def _two_arm_tree(angles: ArrayLike, separation: float
                  ) -> tuple[Mechanism, FloatArray, FloatArray, FloatArray]:
    ang = np.asarray(angles, dtype=float).reshape(2, 6)
    joints: list[Joint] = []
    bodies: list[str] = []
    for a, base in enumerate(two_arm_bases(separation=separation), start=1):
        parent = "ground"
        for j, (axis, off) in enumerate(zip(TWO_ARM_AXES, TWO_ARM_OFFSETS, strict=True),
                                        start=1):
            child = f"arm{a}l{j}"
            bodies.append(child)
            origin = (base if j == 1 else np.eye(4)) @ translate(*off)
            joints.append(Joint(f"arm{a}j{j}", "revolute", parent, child, origin, axis,
                                active=True))
            parent = child
    bodies.append("box")
    joints.append(Joint("box", "floating", "ground", "box"))
    tree = Mechanism(tuple(bodies), tuple(joints), (), Task("box"))
    poses = tree.forward(np.concatenate([ang.ravel(), np.zeros(6)]))
    tools = np.stack([(poses[f"arm{a}l6"] @ np.append(TWO_ARM_TOOL, 1.0))[:3] for a in (1, 2)])
    centre = tools.mean(axis=0)
    return tree, np.concatenate([ang.ravel(), np.zeros(3), centre]), tools, centre


def two_arm_box(angles: ArrayLike = TWO_ARM_ANGLES, *, separation: float = 1.2,
                name: str = "two-arm-box") -> Mechanism:
    """Two 6R arms rigidly holding a box (the paper's Fig. 1), built at the arm
    angles ``angles`` (2 × 6).

    Arm ``a`` (bases :func:`two_arm_bases`): joints ``arm{a}j1 … arm{a}j6`` about
    :data:`TWO_ARM_AXES` with offsets :data:`TWO_ARM_OFFSETS`, all active; its tool
    point :data:`TWO_ARM_TOOL` on the last link grips the box with a ``rigid``
    contact ``grip{a}``. The box is a free body (``floating`` joint ``box``,
    passive) with its frame at the midpoint of the two tool points, axes along the
    world's at this configuration. Task: the box's twist at its frame origin.
    Coordinates: :func:`two_arm_box_configuration`.
    """
    tree, q_tree, tools, _ = _two_arm_tree(angles, separation)
    contacts = [_attach(tree, q_tree, f"grip{a}", "rigid", f"arm{a}l6", "box", tools[a - 1],
                        None) for a in (1, 2)]
    return _with_contacts(tree, contacts, Task("box"), name=name,
                          description="two 6R arms rigidly holding a box; task: box twist")


def two_arm_box_configuration(angles: ArrayLike = TWO_ARM_ANGLES, *,
                              separation: float = 1.2) -> FloatArray:
    """Assembled coordinates of :func:`two_arm_box`: arm angles, then the box pose
    (zero rotation vector, midpoint of the tool points)."""
    return _two_arm_tree(angles, separation)[1]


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
        q[c:c + 3] = log_rotation(r_leg)
        q[c + 3] = float(np.linalg.norm(dv))
        c += 4
        if i == 0:
            q[c:c + 3] = log_rotation(r_leg.T @ rot)
            c += 3
    return q
