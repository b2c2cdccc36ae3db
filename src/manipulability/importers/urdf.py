"""URDF models → :class:`~manipulability.multibody.Mechanism` (through
:class:`~manipulability.importers.ImportedModel`).

Only the kinematic tree is read, with :mod:`xml.etree.ElementTree` from the
standard library: links, joints (``origin``, ``axis``, ``limit``, ``mimic``).
Meshes, inertias, visuals, collisions and transmissions are never read, so no mesh
library is imported (the import and parse of a 7-DOF arm takes milliseconds).

Joint mapping (``T_parent_child = origin · M(q)``, as in the URDF specification):

=============  ==============================================================
URDF type      mechanism joint
=============  ==============================================================
revolute       ``revolute`` about ``axis`` (default ``1 0 0``), coordinate the angle
continuous     ``revolute`` (the angle, not Pinocchio's ``(cos q, sin q)``)
prismatic      ``prismatic`` along ``axis``
fixed          ``fixed`` (0 coordinates; the child link stays a body)
floating       ``floating`` (passive unless named in ``active``)
planar         ``planar``, ``axis`` the plane normal (passive unless named)
=============  ==============================================================

A ``<mimic joint="m" multiplier="k" offset="c"/>`` joint becomes a passive joint
with a :class:`~manipulability.importers.JointCoupling` ``q = k q_m + c`` (a
constraint row of :meth:`ImportedModel.system`). Limits: ``<limit lower upper>``
are the position limits, ``velocity`` the rate limit and ``effort`` the torque
limit of the joint (symmetric bounds, :mod:`manipulability.limits`).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ModelError
from ..multibody import Joint, Mechanism, Task
from ..spatial import check_transform, make_transform, rotation_about
from ._model import ImportedModel, JointCoupling

FloatArray = NDArray[np.float64]

__all__ = ["UrdfJoint", "UrdfRobot", "load_urdf", "parse_urdf"]

#: Largest URDF file read (bytes): a kinematic description is far smaller.
MAX_URDF_BYTES = 32 * 1024 * 1024
_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


@dataclass(frozen=True, eq=False)
class UrdfMimic:
    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True, eq=False)
class UrdfJoint:
    """One ``<joint>`` of a URDF: what the kinematic tree needs.

    ``origin`` is the 4×4 pose of the joint frame in the parent link's frame
    (``xyz``, ``rpy`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)``); ``axis`` is
    normalised; limits are ``±inf`` / ``inf`` where absent.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: FloatArray
    axis: FloatArray
    lower: float = -np.inf
    upper: float = np.inf
    effort: float = np.inf
    velocity: float = np.inf
    mimic: UrdfMimic | None = None
    xyz: tuple[float, ...] = (0.0, 0.0, 0.0)
    rpy: tuple[float, ...] = (0.0, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class UrdfRobot:
    """The kinematic tree of a URDF: link names, joints in file order, the root."""

    name: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    source: str

    @property
    def parent_joint(self) -> dict[str, UrdfJoint]:
        return {j.child: j for j in self.joints}

    @property
    def roots(self) -> list[str]:
        children = {j.child for j in self.joints}
        return [lk for lk in self.links if lk not in children]

    def children(self, link: str) -> list[UrdfJoint]:
        return [j for j in self.joints if j.parent == link]


def _floats(text: str | None, size: int, default: Sequence[float], where: str) -> FloatArray:
    if text is None:
        return np.array(default, dtype=float)
    try:
        vals = np.array([float(x) for x in text.split()])
    except ValueError:
        raise ModelError(f"{where}: expected {size} numbers; got {text!r}") from None
    if vals.shape != (size,) or not np.all(np.isfinite(vals)):
        raise ModelError(f"{where}: expected {size} finite numbers; got {text!r}")
    return vals


def _attr_float(el: ET.Element, key: str, default: float, where: str) -> float:
    text = el.get(key)
    if text is None:
        return default
    try:
        v = float(text)
    except ValueError:
        raise ModelError(f"{where}.{key}: expected a number; got {text!r}") from None
    if np.isnan(v):
        raise ModelError(f"{where}.{key}: expected a number; got {text!r}")
    return v


def rpy_rotation(rpy: ArrayLike) -> FloatArray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` (URDF's fixed-axis roll, pitch, yaw)."""
    r, p, y = np.asarray(rpy, dtype=float)
    return np.asarray(rotation_about((0.0, 0.0, 1.0), y) @ rotation_about((0.0, 1.0, 0.0), p)
                      @ rotation_about((1.0, 0.0, 0.0), r))


def _read(source: str | os.PathLike[str]) -> tuple[str, str, str]:
    """The URDF text, a label for messages and the source's name (path or
    ``"<string>"``)."""
    if isinstance(source, str) and "<robot" in source:
        return source, "the URDF string", "<string>"
    path = Path(os.fspath(source))
    if not path.is_file():
        raise ModelError(f"URDF file {str(path)!r} does not exist or is not a regular file "
                         "(pass a file path or the URDF XML itself, a string containing "
                         "'<robot')")
    size = path.stat().st_size
    if size > MAX_URDF_BYTES:
        raise ModelError(f"URDF file {str(path)!r} is {size} bytes, more than the "
                         f"{MAX_URDF_BYTES} a kinematic description needs")
    try:
        return path.read_text(encoding="utf-8"), f"URDF file {str(path)!r}", str(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(f"cannot read URDF file {str(path)!r}: {exc}") from None


def parse_urdf(source: str | os.PathLike[str]) -> UrdfRobot:
    """Parse the kinematic tree of a URDF (a file path, or the XML itself).

    Raises
    ------
    ModelError
        Not well-formed XML, no ``<robot>`` root, repeated link or joint names, a
        joint naming an unknown link, a link with two parent joints, an unknown joint
        type, a zero axis, malformed numbers, a mimic joint naming an unknown joint.
    """
    text, label, origin = _read(source)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ModelError(f"{label} is not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise ModelError(f"{label}: the root element is <{root.tag}>; expected <robot>")
    rname = root.get("name", "robot")
    links: list[str] = []
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise ModelError(f"{label}: a <link> without a name")
        if name in links:
            raise ModelError(f"{label}: link {name!r} is defined twice")
        links.append(name)
    joints: list[UrdfJoint] = []
    seen_children: dict[str, str] = {}
    for el in root.findall("joint"):
        name = el.get("name")
        if not name:
            raise ModelError(f"{label}: a <joint> without a name")
        where = f"{label}: joint {name!r}"
        if any(j.name == name for j in joints):
            raise ModelError(f"{where} is defined twice")
        kind = el.get("type", "")
        if kind not in _TYPES:
            raise ModelError(f"{where}: unknown type {kind!r}; expected one of: "
                             f"{', '.join(_TYPES)}")
        ends = {}
        for role in ("parent", "child"):
            sub = el.find(role)
            lk = None if sub is None else sub.get("link")
            if lk is None:
                raise ModelError(f"{where}: missing <{role} link=...>")
            if lk not in links:
                raise ModelError(f"{where}: {role} link {lk!r} is not a link of robot "
                                 f"{rname!r}")
            ends[role] = lk
        if ends["child"] in seen_children:
            raise ModelError(f"{where}: link {ends['child']!r} is already the child of joint "
                             f"{seen_children[ends['child']]!r}; a URDF is a tree")
        seen_children[ends["child"]] = name
        org = el.find("origin")
        xyz = _floats(None if org is None else org.get("xyz"), 3, (0, 0, 0), f"{where}.origin.xyz")
        rpy = _floats(None if org is None else org.get("rpy"), 3, (0, 0, 0), f"{where}.origin.rpy")
        ax_el = el.find("axis")
        axis = _floats(None if ax_el is None else ax_el.get("xyz"), 3, (1, 0, 0),
                       f"{where}.axis.xyz")
        nrm = float(np.linalg.norm(axis))
        if kind != "fixed" and kind != "floating" and nrm == 0.0:
            raise ModelError(f"{where}: axis {axis.tolist()} has zero length")
        lim = el.find("limit")
        bounds = {"lower": -np.inf, "upper": np.inf, "effort": np.inf, "velocity": np.inf}
        if lim is not None and kind in ("revolute", "prismatic", "continuous"):
            for key in bounds:
                bounds[key] = _attr_float(lim, key, bounds[key], f"{where}.limit")
            if kind == "continuous":
                bounds["lower"], bounds["upper"] = -np.inf, np.inf
        mim = el.find("mimic")
        mimic = None
        if mim is not None and kind != "fixed":
            target = mim.get("joint")
            if not target:
                raise ModelError(f"{where}.mimic: missing joint=")
            mimic = UrdfMimic(target, _attr_float(mim, "multiplier", 1.0, f"{where}.mimic"),
                              _attr_float(mim, "offset", 0.0, f"{where}.mimic"))
        joints.append(UrdfJoint(name, kind, ends["parent"], ends["child"],
                                make_transform(rpy_rotation(rpy), xyz),
                                axis / nrm if nrm else axis, bounds["lower"], bounds["upper"],
                                bounds["effort"], bounds["velocity"], mimic,
                                tuple(float(v) for v in xyz), tuple(float(v) for v in rpy)))
    names = {j.name for j in joints}
    for j in joints:
        if j.mimic is not None and j.mimic.joint not in names:
            raise ModelError(f"{label}: joint {j.name!r} mimics {j.mimic.joint!r}, which is not "
                             "a joint of the robot")
    if not links:
        raise ModelError(f"{label}: robot {rname!r} has no links")
    robot = UrdfRobot(rname, tuple(links), tuple(joints), origin)
    # a cycle of parent links leaves no root for its links
    reached = set(robot.roots)
    frontier = list(reached)
    while frontier:
        lk = frontier.pop()
        for j in robot.children(lk):
            reached.add(j.child)
            frontier.append(j.child)
    if len(reached) != len(links):
        bad = sorted(set(links) - reached)
        raise ModelError(f"{label}: links {bad} form a cycle of parent joints")
    return robot


def _subtree(robot: UrdfRobot, base: str, tips: Sequence[str] | None) -> list[UrdfJoint]:
    """Joints below ``base`` (depth first, children in file order); with ``tips``,
    only those on a path from ``base`` to a tip."""
    out: list[UrdfJoint] = []

    def walk(lk: str) -> None:
        for j in robot.children(lk):
            out.append(j)
            walk(j.child)

    walk(base)
    if tips is None:
        return out
    parent = robot.parent_joint
    keep: set[str] = set()
    for tip in tips:
        if tip not in robot.links:
            shown = ", ".join(robot.links[:20]) + (", ..." if len(robot.links) > 20 else "")
            raise ModelError(f"tip {tip!r} is not a link of robot {robot.name!r}; its links "
                             f"are: {shown}")
        cur = tip
        while cur != base:
            if cur not in parent:
                raise ModelError(f"tip {tip!r} is not below base {base!r} in the kinematic "
                                 f"tree of robot {robot.name!r} (walking up from the tip "
                                 f"reached {cur!r})")
            keep.add(parent[cur].name)
            cur = parent[cur].parent
    return [j for j in out if j.name in keep]


def load_urdf(source: str | os.PathLike[str], *, tips: str | Sequence[str] | None = None,
              base: str | None = None, base_pose: ArrayLike | None = None,
              task: Task | str | None = None, active: Sequence[str] | None = None,
              prefix: str = "", ground: str = "ground", name: str | None = None,
              ) -> ImportedModel:
    """A URDF model (a tree: one arm, a hand with every finger, two arms) as an
    :class:`~manipulability.importers.ImportedModel`.

    Parameters
    ----------
    source : str or path-like
        A URDF file, or the URDF XML itself (a string containing ``<robot``).
    tips : str or sequence of str, optional
        Links to keep: only the joints on the paths from ``base`` to these links are
        imported (default: the whole tree below ``base``).
    base : str, optional
        The link fixed to the ground (default the URDF's root link).
    base_pose : array_like, shape (4, 4), optional
        Pose of ``base`` in the ground (world) frame (default identity): a fixed
        joint ``{prefix}{base}_placement`` from the ground to ``base``.
    task : Task or str, optional
        The task: a :class:`~manipulability.multibody.Task`, or a link name (the twist
        of its frame origin, six components ``[ω; v]``, world axes). Default: the
        first of ``tips``, else the last link of the tree. Body names in a ``Task``
        carry the ``prefix``.
    active : sequence of str, optional
        Names (without prefix) of the actuated joints. Default: every revolute,
        continuous and prismatic joint that is not a mimic joint.
    prefix : str
        Prepended to every link and joint name (two copies of one robot).
    ground : str
        Name of the ground body (default ``"ground"``; combine models with the same).
    name : str, optional
        Mechanism name (default the robot's).

    Returns
    -------
    ImportedModel
        Coordinates: the movable joints in depth-first order from ``base`` (children in
        file order), one per revolute / prismatic joint.

    Raises
    ------
    ModelError
        The errors of :func:`parse_urdf`; an unknown ``base``, ``tips``, task link or
        active joint; a robot with several roots and no ``base``.
    """
    robot = parse_urdf(source)
    if base is None:
        roots = robot.roots
        if len(roots) != 1:
            raise ModelError(f"robot {robot.name!r} has {len(roots)} root links ({roots}); "
                             "pass base= to choose one")
        base = roots[0]
    elif base not in robot.links:
        raise ModelError(f"base {base!r} is not a link of robot {robot.name!r}")
    tip_list = [tips] if isinstance(tips, str) else (None if tips is None else list(tips))
    path = _subtree(robot, base, tip_list)
    movable = ("revolute", "continuous", "prismatic")
    default_active = {j.name for j in path if j.type in movable and j.mimic is None}
    if active is not None:
        names = {j.name for j in path}
        unknown = [a for a in active if a not in names]
        if unknown:
            raise ModelError(f"active: {unknown[0]!r} is not a joint between base {base!r} "
                             f"and the tips; expected one of: {', '.join(sorted(names))}")
        default_active = set(active)
    pose = np.eye(4) if base_pose is None else check_transform(base_pose, "base_pose")
    if pose.shape != (4, 4):
        raise ModelError(f"base_pose: expected one 4×4 transform; got shape {pose.shape}")
    pre = prefix
    placement = f"{pre}{base}_placement"
    while any(f"{pre}{j.name}" == placement for j in path):
        placement += "_"
    bodies = [f"{pre}{base}"]
    joints = [Joint(placement, "fixed", ground, f"{pre}{base}", pose)]
    lower: list[float] = []
    upper: list[float] = []
    rate: list[float] = []
    effort: list[float] = []
    couplings: list[JointCoupling] = []
    for j in path:
        kind = {"continuous": "revolute"}.get(j.type, j.type)
        bodies.append(f"{pre}{j.child}")
        axis = None if kind in ("fixed", "floating") else j.axis
        joints.append(Joint(f"{pre}{j.name}", kind, f"{pre}{j.parent}", f"{pre}{j.child}",
                            j.origin, axis, active=j.name in default_active))
        dof = joints[-1].dof
        lower += [j.lower] * dof
        upper += [j.upper] * dof
        rate += [j.velocity] * dof
        effort += [j.effort] * dof
        if j.mimic is not None:
            if kind not in ("revolute", "prismatic"):
                raise ModelError(f"joint {j.name!r}: only revolute and prismatic joints may "
                                 "mimic another")
            if j.mimic.joint not in {p.name for p in path}:
                raise ModelError(f"joint {j.name!r} mimics {j.mimic.joint!r}, which is not "
                                 "imported (add a tip below it)")
            couplings.append(JointCoupling(f"{pre}{j.name}_mimic", f"{pre}{j.name}",
                                           f"{pre}{j.mimic.joint}",
                                           (j.mimic.offset, j.mimic.multiplier)))
    if task is None:
        body = f"{pre}{tip_list[0]}" if tip_list else bodies[-1]
        task_obj = Task(body)
    elif isinstance(task, str):
        if task not in robot.links:
            raise ModelError(f"task: {task!r} is not a link of robot {robot.name!r}")
        task_obj = Task(f"{pre}{task}")
    else:
        task_obj = task
    mech = Mechanism(tuple(bodies), tuple(joints), (), task_obj, name=name or robot.name,
                     description=f"{robot.name} from URDF (base {base}"
                                 + (f", tips {', '.join(tip_list)})" if tip_list else ")"),
                     ground=ground)
    source_label = robot.source
    meta: dict[str, Any] = {"robot": robot.name, "base": base, "tips": tuple(tip_list or ())}
    return ImportedModel(mech, source_label, "urdf", lower, upper, rate, effort,
                         tuple(couplings), None, meta)


#: Largest URDF file a model file may include (bytes).
MAX_INCLUDE_BYTES = 8 * 1024 * 1024


def resolve_include(path: str, folder: str | os.PathLike[str]) -> Path:
    """The URDF file a model file names: ``path`` relative to the model file's
    ``folder`` (``..`` allowed: ``../robots/panda.urdf``), which must be a regular file
    of at most :data:`MAX_INCLUDE_BYTES`.

    Raises
    ------
    ModelError
        Not a string, no such regular file (a folder, a device, a FIFO), too large.
    """
    if not isinstance(path, str) or not path:
        raise ModelError(f"expected the path of a URDF file (a string); got {path!r}")
    p = Path(path)
    full = (p if p.is_absolute() else Path(folder) / p).resolve()
    if not full.exists():
        raise ModelError(f"URDF file {path!r} does not exist (looked for {str(full)!r}, "
                         "relative to the model file's folder)")
    import stat

    mode = full.stat().st_mode
    if not stat.S_ISREG(mode):
        raise ModelError(f"URDF file {path!r} ({str(full)!r}) is not a regular file")
    size = full.stat().st_size
    if size > MAX_INCLUDE_BYTES:
        raise ModelError(f"URDF file {path!r} is {size} bytes; a model file includes URDF files "
                         f"of at most {MAX_INCLUDE_BYTES} bytes")
    return full


def include_tables(full_path: Path, *, prefix: str = "", tips: Sequence[str] | None = None,
                   base: str | None = None, active: Sequence[str] | None = None,
                   placement: dict[str, Any] | None = None, ground: str = "ground"
                   ) -> tuple[list[str], list[dict[str, Any]]]:
    """The ``bodies`` and ``[[joints]]`` tables of a model file that describe a URDF
    tree (see :func:`load_urdf` for the arguments); ``placement`` is the model file's
    pose table (``xyz``, ``rpy``) of the base link in the ground frame. Joint origins
    keep the URDF's own ``xyz`` / ``rpy``."""
    robot = parse_urdf(full_path)
    model = load_urdf(full_path, tips=tips, base=base, active=active, prefix=prefix,
                      ground=ground)
    by_name = {f"{prefix}{j.name}": j for j in robot.joints}
    bodies = [b.name for b in model.mechanism.bodies]
    tables: list[dict[str, Any]] = []
    for j in model.mechanism.joints:
        t: dict[str, Any] = {"name": j.name, "type": j.type, "parent": j.parent,
                             "child": j.child}
        src = by_name.get(j.name)
        if src is None:  # the base placement
            if placement:
                t["origin"] = placement
        else:
            t["origin"] = {"xyz": list(src.xyz), "rpy": list(src.rpy)}
            if j.axis is not None:
                t["axis"] = [float(v) for v in j.axis]
        if j.active:
            t["active"] = True
        tables.append(t)
    if model.couplings:
        raise ModelError(f"{str(full_path)!r}: mimic joints "
                         f"({', '.join(c.joint for c in model.couplings)}) cannot be described "
                         "in a model file; choose tips that avoid them, or use "
                         "manipulability.importers.load_urdf")
    return bodies, tables
