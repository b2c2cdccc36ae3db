"""Load a serial chain (root link to tip link) from a URDF model.

The kinematic tree is read by :func:`manipulability.importers.urdf.parse_urdf`
(standard-library XML; no mesh library is imported). For trees with several tips,
base placements, limits and mimic joints, use
:func:`manipulability.importers.load_urdf`, which builds a general
:class:`~manipulability.multibody.Mechanism`.

Supported joints: ``revolute``, ``continuous`` (both as revolute joints, one
coordinate, the angle), ``prismatic`` and ``fixed`` (merged into the neighbouring
bodies). ``floating`` and ``planar`` joints and ``<mimic>`` joints are rejected with
a :class:`~manipulability.errors.ModelError`. Joint limits are not used.

The world frame of the resulting chain is the frame of ``root_link``, the tip frame
is ``tip_link``'s. Entry ``i`` (1 ≤ i ≤ n) of
:meth:`~manipulability.chains.SerialChain.link_transforms` is the frame of the child
link of the ``i``-th movable joint along the path, entry ``n`` the ``tip_link``
frame.

Note: Pinocchio models a URDF ``continuous`` joint with two coordinates
``(cos q, sin q)``; this library uses the angle ``q``.
"""

from __future__ import annotations

import os

import numpy as np

from .chains import SerialChain
from .errors import ModelError
from .importers.urdf import UrdfRobot, parse_urdf

__all__ = ["load_chain"]

_SUPPORTED = ("revolute", "continuous", "prismatic", "fixed")


def _parse(path_or_string: str | os.PathLike[str]) -> UrdfRobot:
    return parse_urdf(path_or_string)


def load_chain(path_or_string: str | os.PathLike[str], *, root_link: str,
               tip_link: str) -> SerialChain:
    """The serial chain of joints from ``root_link`` down to ``tip_link``.

    Parameters
    ----------
    path_or_string : str or path-like
        A URDF file path, or the URDF XML (a string containing ``<robot``).
    root_link : str
        Link whose frame is the world frame of the chain.
    tip_link : str
        Link whose frame is the tip frame; must be a descendant of ``root_link``.

    Returns
    -------
    SerialChain
        Joint names are the URDF joint names of the movable joints from root to tip;
        link names are ``root_link`` followed by the child link of each movable joint
        (the last replaced by ``tip_link``).

    Raises
    ------
    ModelError
        Unparsable file, unknown link names, ``tip_link`` not below ``root_link``, an
        unsupported joint type or a mimic joint on the path, a zero joint axis, or no
        movable joint between the two links.
    """
    robot = _parse(path_or_string)
    links = list(robot.links)
    for role, name in (("root_link", root_link), ("tip_link", tip_link)):
        if name not in links:
            shown = ", ".join(links[:20]) + (", ..." if len(links) > 20 else "")
            raise ModelError(f"{role} {name!r} is not a link of robot {robot.name!r}; "
                             f"its links are: {shown}")
    parent_joint = {j.child: j for j in robot.joints}
    path = []
    cur = tip_link
    while cur != root_link:
        if cur not in parent_joint:
            raise ModelError(
                f"tip_link {tip_link!r} is not below root_link {root_link!r} in the kinematic "
                f"tree of robot {robot.name!r} (walking up from the tip reached {cur!r})"
            )
        j = parent_joint[cur]
        path.append(j)
        cur = j.parent
        if len(path) > len(robot.joints):
            raise ModelError(f"the kinematic tree of robot {robot.name!r} has a cycle")
    path.reverse()

    pose = np.eye(4)
    screws: list[np.ndarray] = []
    types: list[str] = []
    joint_names: list[str] = []
    link_names = [root_link]
    homes = [np.eye(4)]
    for j in path:
        if j.type not in _SUPPORTED:
            raise ModelError(
                f"joint {j.name!r} has type {j.type!r}, which a serial chain does not support; "
                f"expected one of: {', '.join(_SUPPORTED)}"
            )
        if j.type != "fixed" and j.mimic is not None:
            raise ModelError(
                f"joint {j.name!r} mimics joint {j.mimic.joint!r}; mimic joints are not supported"
            )
        origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
        pose = pose @ origin
        if j.type == "fixed":
            continue
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
        norm = float(np.linalg.norm(axis))
        if not np.isfinite(norm) or norm == 0.0:
            raise ModelError(f"joint {j.name!r} has axis {axis.tolist()}; expected a nonzero axis")
        z = pose[:3, :3] @ (axis / norm)
        z = z / np.linalg.norm(z)
        s = np.zeros(6)
        if j.type == "prismatic":
            s[3:] = z
            types.append("prismatic")
        else:
            s[:3] = z
            s[3:] = np.cross(pose[:3, 3], z)
            types.append("revolute")
        screws.append(s)
        joint_names.append(j.name)
        link_names.append(j.child)
        homes.append(pose.copy())
    if not screws:
        raise ModelError(
            f"there is no movable joint between {root_link!r} and {tip_link!r}; "
            "a serial chain needs at least one"
        )
    homes[-1] = pose
    link_names[-1] = tip_link
    # The last movable joint's child and the tip can differ (fixed joints after it);
    # the tip body is that child, its frame the tip_link frame.
    return SerialChain(
        screws=np.array(screws),
        link_homes=np.array(homes),
        joint_types=tuple(types),
        joint_names=tuple(joint_names),
        link_names=tuple(link_names),
    )
