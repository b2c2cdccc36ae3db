"""Any mechanism: bodies, joints, loop closures, contacts and a task (see :mod:`.core`),
and a library of classic mechanisms built from them (:mod:`.library`)."""

from .core import (
    JOINT_DOF,
    JOINT_TYPES,
    TASK_COMPONENTS,
    Assembly,
    Body,
    Contact,
    Joint,
    LoopClosure,
    Mechanism,
    MechanismJacobians,
    Task,
    plane_basis,
)

__all__ = [
    "JOINT_DOF",
    "JOINT_TYPES",
    "TASK_COMPONENTS",
    "Assembly",
    "Body",
    "Contact",
    "Joint",
    "LoopClosure",
    "Mechanism",
    "MechanismJacobians",
    "Task",
    "plane_basis",
]
