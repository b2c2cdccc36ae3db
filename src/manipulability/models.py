"""Built-in mechanisms, ready to analyse.

Each entry is a function returning a :class:`Problem`: the Jacobians of one
mechanism at one configuration, with a description. ``manip models`` lists them
and ``manip analyze NAME`` analyses one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .analysis import Analysis, analyze
from .errors import InputError

FloatArray = NDArray[np.float64]

__all__ = ["DEFAULT", "Problem", "get", "names", "register"]


@dataclass(frozen=True, eq=False)
class Problem:
    """Jacobians of one mechanism at one configuration.

    Attributes
    ----------
    name, description : str
    J_C : ndarray, shape (k, n)
    J_T : ndarray, shape (m, n)
    active : tuple of int
    task_labels : tuple of str
    joint_labels : tuple of str
    notes : tuple of str
        Modelling choices a reader should know about.
    reference : dict
        Values printed in a source (e.g. the paper) to show beside ours.
    """

    name: str
    description: str
    J_C: FloatArray
    J_T: FloatArray
    active: tuple[int, ...]
    task_labels: tuple[str, ...]
    joint_labels: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    reference: dict[str, Any] = field(default_factory=dict)

    def analyze(self, **kwargs: Any) -> Analysis:
        """:func:`manipulability.analyze` on this problem."""
        kwargs.setdefault("task_labels", self.task_labels)
        return analyze(self.J_C, self.J_T, self.active, **kwargs)


_REGISTRY: dict[str, tuple[str, Callable[[], Problem]]] = {}


def register(name: str, summary: str) -> Callable[[Callable[[], Problem]], Callable[[], Problem]]:
    """Decorator adding a builder to the registry under ``name``."""

    def deco(fn: Callable[[], Problem]) -> Callable[[], Problem]:
        _REGISTRY[name] = (summary, fn)
        return fn

    return deco


def names() -> dict[str, str]:
    """Built-in model names with a one-line summary each."""
    _load_plugins()
    return {k: v[0] for k, v in sorted(_REGISTRY.items())}


def get(name: str) -> Problem:
    """The built-in model ``name``."""
    _load_plugins()
    if name not in _REGISTRY:
        raise InputError(f"unknown model {name!r}; expected one of: {', '.join(sorted(_REGISTRY))}")
    return _REGISTRY[name][1]()


def _load_plugins() -> None:
    """Import the mechanism modules that register models of their own."""
    import importlib

    for mod in ("manipulability.mechanisms.stewart", "manipulability.mechanisms.planar_platform",
                "manipulability.mechanisms.grasp"):
        try:
            importlib.import_module(mod)
        except ImportError:  # pragma: no cover - module not shipped
            continue


def _planar_twist_jacobian(joints: FloatArray, point: FloatArray) -> FloatArray:
    """Planar geometric Jacobian [ω, v_x, v_y] of revolute joints at ``joints`` (rows),
    taken at ``point``."""
    r = point - joints
    return np.stack([np.ones(len(joints)), -r[:, 1], r[:, 0]])


def _two_r(q: tuple[float, float], base: FloatArray, l1: float, l2: float) -> FloatArray:
    p1 = base + l1 * np.array([np.cos(q[0]), np.sin(q[0])])
    tip = p1 + l2 * np.array([np.cos(q[0] + q[1]), np.sin(q[0] + q[1])])
    return np.stack([base, p1, tip])


@register("planar-2r", "planar 2R arm (l1 = 1, l2 = 0.7) at q = (0.3, 0.9): the serial baseline")
def planar_2r() -> Problem:
    pts = _two_r((0.3, 0.9), np.zeros(2), 1.0, 0.7)
    jt = _planar_twist_jacobian(pts[:2], pts[2])[1:]
    return Problem(
        "planar-2r", "Planar 2R arm, tip translation; no constraints (Yoshikawa's case).",
        np.zeros((0, 2)), jt, (0, 1), ("vx", "vy"), ("q1", "q2"),
        reference={"measure": {"value": 1.0 * 0.7 * abs(np.sin(0.9)),
                               "source": "closed form l1 l2 |sin q2|"}},
    )


@register("two-finger-weld",
          "two planar 2R fingers welded to a bar: no passive joints, degenerate by definition (20)")
def two_finger_weld() -> Problem:
    q1, q2 = (1.1, 0.9), (2.0, -0.9)
    f1 = _two_r(q1, np.array([0.0, 0.0]), 1.0, 1.0)
    f2 = _two_r(q2, np.array([2.5, 0.0]), 1.0, 1.0)
    mid = 0.5 * (f1[2] + f2[2])
    jc = np.hstack([_planar_twist_jacobian(f1[:2], f2[2]), -_planar_twist_jacobian(f2[:2], f2[2])])
    jt = np.hstack([_planar_twist_jacobian(f1[:2], mid)[1:], np.zeros((2, 2))])
    return Problem(
        "two-finger-weld",
        "Two planar 2R fingers rigidly holding a bar (welded contacts); task: translation of the "
        "bar's midpoint. The constraints leave one feasible combination of the four finger rates.",
        jc, jt, (0, 1, 2, 3), ("vx", "vy"), ("q11", "q12", "q21", "q22"),
        notes=("J_C: finger 2's tip twist equals the bar's twist (carried by finger 1) at contact 2",),
    )


#: The model ``manip analyze`` uses when none is named.
DEFAULT = "two-finger-weld"
