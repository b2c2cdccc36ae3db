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
    "Task",
    "plane_basis",
]


def __getattr__(name: str) -> object:
    if name == "MechanismJacobians":  # deprecated alias of manipulability.system.System
        from . import core

        return core.__getattr__(name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
