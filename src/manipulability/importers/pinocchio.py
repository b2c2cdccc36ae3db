"""Pinocchio models with constraint models → :class:`~manipulability.multibody.Mechanism`.

Needs Pinocchio (``pip install "manipulability[pinocchio]"``). Each Pinocchio joint
``i`` becomes a joint named ``model.names[i]`` whose child body has the same name
(Pinocchio's body of a joint); the universe is the ground ``"universe"``. Joint
placements are the joint origins. Supported joint models:

=====================================  ===========================================
Pinocchio                              mechanism joint, coordinates and rates
=====================================  ===========================================
``RX/RY/RZ``, ``RevoluteUnaligned``    ``revolute``; ``q`` and ``v`` as Pinocchio
``RUBX/RUBY/RUBZ`` (continuous)        ``revolute``; the angle ``atan2(sin, cos)``
``PX/PY/PZ``, ``PrismaticUnaligned``   ``prismatic``
``Spherical``                          ``spherical``; the rotation vector; rates about
                                       the parent-side axes (Pinocchio: child axes,
                                       ``v = Rᵀ θ̇``)
``FreeFlyer``                          ``floating``; ``(rotation vector, position)``;
                                       rates ``(ω, ṗ)`` in world axes (Pinocchio:
                                       ``(Rᵀ ṗ, Rᵀ ω)``, local)
=====================================  ===========================================

Constraint models (``RigidConstraintModel`` of type ``CONTACT_3D`` / ``CONTACT_6D``,
and Pinocchio 4's ``PointAnchorConstraintModel`` / ``FrameAnchorConstraintModel``)
become ``spherical`` / ``fixed`` loop closures between the two joints' bodies, with
the cut frames at ``joint1_placement`` and ``joint2_placement``. At an assembled
configuration, with columns through :func:`velocity_map`, Pinocchio's constraint
Jacobian (``getConstraintJacobian`` after the constraint's ``calc``) is ``+J_C`` for a
point anchor and the linear-first reordering of ``+J_C`` for a frame anchor; a
``RigidConstraintModel`` (reference frame ``LOCAL``) gives the same with the
opposite sign (``tests/test_importers_pinocchio.py`` checks all four to 1e-10).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import readonly
from ..errors import InputError, ModelError
from ..multibody import TASK_COMPONENTS, Joint, LoopClosure, Mechanism, Task
from ..spatial import (
    exp_rotation,
    log_rotation,
    quaternion_from_rotation,
    rotation_from_quaternion,
)
from ._model import ImportedModel

FloatArray = NDArray[np.float64]

__all__ = ["GROUND", "from_pinocchio", "pinocchio_q", "q_from_pinocchio", "velocity_map"]

#: Ground body of an imported Pinocchio model (Pinocchio's universe).
GROUND = "universe"
_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _joint_kind(jm: Any, name: str) -> tuple[str, str, Any]:
    """``(mechanism type, tag, axis)`` of a Pinocchio joint model."""
    short = jm.shortname()
    for tag, kind in (("JointModelR", "revolute"), ("JointModelP", "prismatic")):
        if short in (tag + a for a in "XYZ"):
            return kind, "r" if kind == "revolute" else "p", _AXES[short[-1]]
    if short in ("JointModelRUBX", "JointModelRUBY", "JointModelRUBZ"):
        return "revolute", "rub", _AXES[short[-1]]
    if short == "JointModelRevoluteUnaligned":
        return "revolute", "r", np.asarray(jm.extract().axis, dtype=float)
    if short == "JointModelRevoluteUnboundedUnaligned":
        return "revolute", "rub", np.asarray(jm.extract().axis, dtype=float)
    if short == "JointModelPrismaticUnaligned":
        return "prismatic", "p", np.asarray(jm.extract().axis, dtype=float)
    if short == "JointModelSpherical":
        return "spherical", "sph", None
    if short == "JointModelFreeFlyer":
        return "floating", "ff", None
    raise ModelError(f"joint {name!r}: Pinocchio joint model {short} is not supported; "
                     "expected revolute, prismatic, continuous (RUB), spherical or free-flyer")


def _constraint_kind(c: Any) -> str:
    short = c.shortname() if hasattr(c, "shortname") else type(c).__name__
    if short == "PointAnchorConstraintModel":
        return "spherical"
    if short == "FrameAnchorConstraintModel":
        return "fixed"
    if hasattr(c, "type"):
        t = str(c.type)
        if t.endswith("CONTACT_3D"):
            return "spherical"
        if t.endswith("CONTACT_6D"):
            return "fixed"
    raise ModelError(f"constraint {getattr(c, 'name', '') or short!r}: {short} is not "
                     "supported; expected a point or frame anchor (3-D or 6-D rigid) "
                     "constraint")


def from_pinocchio(model: Any, constraint_models: Sequence[Any] = (), *,
                   active: Sequence[str] | None = None, task_frame: str | None = None,
                   task_joint: str | None = None, task_point: ArrayLike = (0.0, 0.0, 0.0),
                   components: Sequence[str] = TASK_COMPONENTS, planar: bool = False,
                   name: str | None = None) -> ImportedModel:
    """A Pinocchio ``Model`` and constraint models as an
    :class:`~manipulability.importers.ImportedModel`.

    Parameters
    ----------
    model : pinocchio.Model
    constraint_models : sequence
        ``RigidConstraintModel`` (3-D or 6-D) or Pinocchio 4's point / frame anchor
        constraint models.
    active : sequence of str, optional
        Active joints by name (default: every one-coordinate joint).
    task_frame : str, optional
        The task: this frame's origin (on its parent joint's body). ``J_T`` is then
        Pinocchio's ``getFrameJacobian(..., LOCAL_WORLD_ALIGNED)`` reordered ``[ω; v]``.
    task_joint : str, optional
        Or a joint's body, with ``task_point`` in its frame. Default: the last joint.
    components : sequence of str
    planar : bool
        Declare the mechanism planar: point constraints become revolute pins about
        the world z axis (see :func:`manipulability.importers.mjcf.load_mjcf`).
    name : str, optional

    Returns
    -------
    ImportedModel
        Position limits from ``lowerPositionLimit`` / ``upperPositionLimit``, rate
        limits from ``velocityLimit``, torque limits from ``effortLimit`` (of
        one-coordinate joints; ``inf`` where Pinocchio stores its default).
    """
    names = [str(model.names[i]) for i in range(model.njoints)]
    joints: list[Joint] = []
    bodies: list[str] = []
    table: list[tuple[str, str, int, int, int]] = []
    lower: list[float] = []
    upper: list[float] = []
    rate: list[float] = []
    effort: list[float] = []
    column = 0
    one_dof = [names[i] for i in range(1, model.njoints) if model.joints[i].nv == 1]
    act = set(one_dof if active is None else active)
    unknown = [a for a in act if a not in names[1:]]
    if unknown:
        raise ModelError(f"active: unknown joint {unknown[0]!r}; expected one of: "
                         f"{', '.join(names[1:])}")

    def body(i: int) -> str:
        return GROUND if i == 0 else names[i]

    for i in range(1, model.njoints):
        jm = model.joints[i]
        kind, tag, axis = _joint_kind(jm, names[i])
        origin = np.asarray(model.jointPlacements[i].homogeneous, dtype=float)
        if kind in ("spherical", "floating") and names[i] in act:
            raise ModelError(f"joint {names[i]!r}: a {kind} joint cannot be active here")
        bodies.append(names[i])
        joints.append(Joint(names[i], kind, body(int(model.parents[i])), names[i], origin, axis,
                            active=names[i] in act))
        table.append((names[i], tag, int(jm.idx_q), int(jm.idx_v), column))
        dof = joints[-1].dof
        column += dof
        if dof == 1 and tag != "rub":
            lo, hi = float(model.lowerPositionLimit[jm.idx_q]), float(model.upperPositionLimit[jm.idx_q])
        else:
            lo, hi = -np.inf, np.inf
        big = np.finfo(float).max / 2
        lower += [lo if lo > -big else -np.inf] * dof
        upper += [hi if hi < big else np.inf] * dof
        vel = float(model.velocityLimit[jm.idx_v]) if dof == 1 else np.inf
        eff = float(model.effortLimit[jm.idx_v]) if dof == 1 else np.inf
        rate += [vel if 0 < vel < big else np.inf] * dof
        effort += [eff if 0 < eff < big else np.inf] * dof
    loops: list[LoopClosure] = []
    tree = Mechanism(tuple(bodies), tuple(joints), (), Task(bodies[-1]), ground=GROUND)
    for k, c in enumerate(constraint_models):
        kind = _constraint_kind(c)
        cname = str(getattr(c, "name", "") or f"constraint{k}")
        b1, b2 = body(int(c.joint1_id)), body(int(c.joint2_id))
        f1 = np.asarray(c.joint1_placement.homogeneous, dtype=float)
        f2 = np.asarray(c.joint2_placement.homogeneous, dtype=float)
        if planar and kind == "spherical":
            axis = tree.forward(tree.zero())[b1][:3, :3].T @ f1[:3, :3].T @ np.array([0, 0, 1.0])
            loops.append(LoopClosure(cname, "revolute", b1, b2, f1, f2, axis))
        else:
            loops.append(LoopClosure(cname, kind, b1, b2, f1, f2))
    if task_frame is not None:
        if not model.existFrame(task_frame):
            raise ModelError(f"task_frame: unknown frame {task_frame!r}; expected one of: "
                             f"{', '.join(str(f.name) for f in model.frames)}")
        fr = model.frames[model.getFrameId(task_frame)]
        task = Task(body(int(fr.parentJoint)), np.asarray(fr.placement.translation, dtype=float),
                    tuple(components))
    else:
        jname = task_joint or bodies[-1]
        if jname not in names[1:]:
            raise ModelError(f"task_joint: unknown joint {jname!r}; expected one of: "
                             f"{', '.join(names[1:])}")
        task = Task(jname, task_point, tuple(components))
    mech = Mechanism(tuple(bodies), tuple(joints), tuple(loops), task,
                     name=name or str(model.name) or "pinocchio-model",
                     description="Pinocchio model", ground=GROUND, planar=planar)
    return ImportedModel(mech, str(model.name) or "<pinocchio.Model>", "pinocchio", lower, upper,
                         rate, effort, (), None, {"joints": tuple(table), "nq": int(model.nq),
                                                  "nv": int(model.nv)})


def _table(model: ImportedModel) -> tuple[tuple[str, str, int, int, int], ...]:
    if model.format != "pinocchio" or "joints" not in model.metadata:
        raise InputError("expected a model imported by from_pinocchio")
    return tuple(model.metadata["joints"])


def pinocchio_q(model: ImportedModel, q: ArrayLike) -> FloatArray:
    """Pinocchio's configuration vector (shape ``(nq,)``) of our coordinates ``q``."""
    qq = np.asarray(q, dtype=float)
    out = np.zeros(int(model.metadata["nq"]))
    for _, tag, iq, _, c in _table(model):
        if tag in ("r", "p"):
            out[iq] = qq[c]
        elif tag == "rub":
            out[iq:iq + 2] = np.cos(qq[c]), np.sin(qq[c])
        elif tag == "sph":
            out[iq:iq + 4] = quaternion_from_rotation(exp_rotation(qq[c:c + 3]), scalar_first=False)
        else:
            out[iq:iq + 3] = qq[c + 3:c + 6]
            out[iq + 3:iq + 7] = quaternion_from_rotation(exp_rotation(qq[c:c + 3]), scalar_first=False)
    return out


def q_from_pinocchio(model: ImportedModel, q_pin: ArrayLike) -> FloatArray:
    """Our coordinates of a Pinocchio configuration vector."""
    qp = np.asarray(q_pin, dtype=float)
    out = np.zeros(model.n)
    for _, tag, iq, _, c in _table(model):
        if tag in ("r", "p"):
            out[c] = qp[iq]
        elif tag == "rub":
            out[c] = np.arctan2(qp[iq + 1], qp[iq])
        elif tag == "sph":
            out[c:c + 3] = log_rotation(rotation_from_quaternion(qp[iq:iq + 4], scalar_first=False))
        else:
            out[c:c + 3] = log_rotation(rotation_from_quaternion(qp[iq + 3:iq + 7], scalar_first=False))
            out[c + 3:c + 6] = qp[iq:iq + 3]
    return out


def velocity_map(model: ImportedModel, q: ArrayLike) -> FloatArray:
    """``Φ`` with ``v_pinocchio = Φ θ̇`` (shape ``(nv, n)``); ``J_ours = J_pin Φ``."""
    qq = np.asarray(q, dtype=float)
    out = np.zeros((int(model.metadata["nv"]), model.n))
    for _, tag, _, iv, c in _table(model):
        if tag in ("r", "p", "rub"):
            out[iv, c] = 1.0
        elif tag == "sph":
            out[iv:iv + 3, c:c + 3] = exp_rotation(qq[c:c + 3]).T
        else:
            rt = exp_rotation(qq[c:c + 3]).T
            out[iv:iv + 3, c + 3:c + 6] = rt
            out[iv + 3:iv + 6, c:c + 3] = rt
    return readonly(out)
