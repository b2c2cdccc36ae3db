"""Kinematic manipulability of general constrained rigid multibody systems.

The core (:func:`analyze`) works on matrices: a constraint Jacobian ``J_C``, a
task Jacobian ``J_T`` and which joints are active (Wen & Wilfinger, Section III).
Twists are ``[ω; v]`` and wrenches ``[τ; f]`` (angular first), as in the paper;
see :mod:`manipulability.conventions`.
"""

from __future__ import annotations

from .analysis import (
    Analysis,
    Finding,
    ForceSolution,
    SingularityKind,
    Statics,
    analyze,
    force_ellipsoid,
    internal_force_ellipsoid,
    manipulability_jacobian,
    velocity_ellipsoid,
    virtual_velocity_ellipsoid,
)
from .ellipsoid import Ellipsoid
from .errors import (
    AssemblyError,
    ConvergenceError,
    InputError,
    ManipulabilityError,
    ModelError,
    SingularConfigurationError,
    StoreError,
    UsageError,
)
from .linalg import DEFAULT_RTOL, RankDecision

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_RTOL",
    "Analysis",
    "AssemblyError",
    "ConvergenceError",
    "Ellipsoid",
    "Finding",
    "ForceSolution",
    "InputError",
    "ManipulabilityError",
    "ModelError",
    "RankDecision",
    "SingularConfigurationError",
    "SingularityKind",
    "Statics",
    "StoreError",
    "UsageError",
    "__version__",
    "analyze",
    "force_ellipsoid",
    "internal_force_ellipsoid",
    "manipulability_jacobian",
    "velocity_ellipsoid",
    "virtual_velocity_ellipsoid",
]
