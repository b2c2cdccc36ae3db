"""Models from where users already have them: URDF, MJCF (MuJoCo) and Pinocchio.

Every importer returns an :class:`ImportedModel`: the library's general
:class:`~manipulability.multibody.Mechanism` (so everything built on it works for
imported models) plus what the source says that the mechanism does not hold —
joint position, rate and torque limits, joint couplings (URDF mimic joints, MJCF
joint equalities) and the source's own coordinates. See ``docs/importers.md``.

* :func:`load_urdf` — standard library only (no mesh library is imported).
* :func:`load_mjcf` — needs ``mujoco`` (``pip install "manipulability[mjcf]"``).
* :func:`from_pinocchio` — needs Pinocchio (``pip install "manipulability[pinocchio]"``).
"""

from __future__ import annotations

from typing import Any

from ._model import ImportedModel, JointCoupling, combine, contact_at
from .urdf import load_urdf, parse_urdf

__all__ = ["ImportedModel", "JointCoupling", "combine", "contact_at", "from_pinocchio",
           "load_mjcf", "load_urdf", "parse_urdf"]


def load_mjcf(*args: Any, **kwargs: Any) -> ImportedModel:
    """See :func:`manipulability.importers.mjcf.load_mjcf`."""
    from .mjcf import load_mjcf as load

    return load(*args, **kwargs)


def from_pinocchio(*args: Any, **kwargs: Any) -> ImportedModel:
    """See :func:`manipulability.importers.pinocchio.from_pinocchio`."""
    from .pinocchio import from_pinocchio as build

    return build(*args, **kwargs)
