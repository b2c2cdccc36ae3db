"""Built-in mechanisms, ready to analyse.

Each entry is a function returning a :class:`Problem`: the Jacobians of one
mechanism at one configuration, with a description. ``manip models`` lists them
and ``manip analyze NAME`` analyses one.
"""

from __future__ import annotations

import functools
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
    mechanism : manipulability.multibody.Mechanism, optional
        The description the Jacobians came from (lets ``manip plot`` draw it).
    configuration : ndarray, shape (n,), optional
        Its joint coordinates.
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
    mechanism: Any = None
    configuration: FloatArray | None = None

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
    return {k: v[0] for k, v in sorted(_REGISTRY.items())}


def get(name: str) -> Problem:
    """The built-in model ``name``."""
    if name not in _REGISTRY:
        raise InputError(f"unknown model {name!r}; expected one of: {', '.join(sorted(_REGISTRY))}")
    return _REGISTRY[name][1]()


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


def _stewart_case(index: int) -> Problem:
    from .mechanisms.stewart import paper_stewart_cases, translational_axis_lower_bound

    case = paper_stewart_cases()[index]
    jac = case.jacobians
    return Problem(
        f"gough-stewart-paper-case{index + 1}",
        f"6-DOF Gough–Stewart platform of the paper's Section IV-C, {case.description}; "
        "42 joint rates, task: translation of the task point",
        np.asarray(jac.J_C), np.asarray(jac.J_T), tuple(int(i) for i in jac.active),
        tuple(jac.task_labels), tuple(jac.joint_labels),
        notes=(
            "the paper omits the platform height, placement and leg pairing: medial-triangle "
            "octahedron, task point at height 1 (docs/platforms.md); nothing is fitted",
            f"every axis of a 6-leg platform's translational ellipsoid is >= 1/sqrt(6) = "
            f"{translational_axis_lower_bound():.3f} with unit-norm leg rates",
        ),
        reference={"paper_lengths": {"value": list(case.paper_lengths),
                                     "source": "Wen & Wilfinger, Section IV-C"}},
    )


for _i, _what in enumerate(("platform horizontal", "task frame rotated 45° about [0.71 0.71 0]",
                            "task frame rotated 22.5° about [0 0 1]")):
    register(f"gough-stewart-paper-case{_i + 1}",
             f"paper IV-C Gough–Stewart, {_what} (42 joint rates)")(
        functools.partial(_stewart_case, _i))


def _planar_platform(which: str) -> Problem:
    from .mechanisms import planar_platform as pp

    conf = {"fig6": lambda: pp.fig6_configurations()[0], "fig7": pp.fig7_configuration,
            "fig8": lambda: pp.fig8_configurations([0.05])[0]}[which]()
    jac = conf.jacobians()
    return Problem(
        f"3rpr-{which}", f"planar 3-RPR platform, {conf.name}; physical model (platform free "
        "to rotate, lever arms included); task: linear velocity of the platform centre",
        np.asarray(jac.J_C), np.asarray(jac.J_T), tuple(int(i) for i in jac.active),
        tuple(jac.task_labels), tuple(getattr(jac, "joint_labels", ())),
        notes=("geometry chosen by us: the paper prints no dimensions (docs/platforms.md)",),
    )


register("3rpr-fig6", "planar 3-RPR in a stable configuration (paper Fig. 6)")(
    lambda: _planar_platform("fig6"))
register("3rpr-fig7", "planar 3-RPR at the unstable configuration of paper Fig. 7")(
    lambda: _planar_platform("fig7"))
register("3rpr-fig8", "planar 3-RPR near the unstable configuration (paper Fig. 8, offset 0.05)")(
    lambda: _planar_platform("fig8"))

def _library_problem(file: str, configuration: Callable[[], FloatArray],
                     notes: tuple[str, ...] = ()) -> Problem:
    """A model file of ``manipulability/data/models`` at an assembled configuration."""
    from pathlib import Path

    from .modelfile import load_model

    mech = load_model(Path(__file__).parent / "data" / "models" / f"{file}.toml")
    q = mech.assemble(configuration()).q
    jac = mech.jacobians(q)
    return Problem(
        mech.name, mech.description, np.asarray(jac.J_C), np.asarray(jac.J_T),
        tuple(int(i) for i in np.flatnonzero(jac.active)), jac.task_labels, jac.joint_labels,
        notes=(f"general multibody builder (manipulability.multibody) from data/models/"
               f"{file}.toml; configuration q = {np.round(q, 4).tolist()}", *notes),
        mechanism=mech, configuration=np.asarray(q),
    )


def _lib() -> Any:
    from .multibody import library

    return library


def _stewart_anchors(which: str) -> tuple[FloatArray, FloatArray]:
    if which == "3-3":
        b, p = _lib().octahedral_legs()
        return np.asarray(b), np.asarray(p)
    from .mechanisms.stewart import GoughStewart

    g = GoughStewart.symmetric_6_6(base_radius=1.0, platform_radius=0.6,
                                   base_half_angle=np.deg2rad(10.0),
                                   platform_half_angle=np.deg2rad(15.0))
    return np.asarray(g.base_anchors), np.asarray(g.platform_anchors)


register("five-bar", "planar five-bar linkage (general builder), end point at (0.2, 1.3)")(
    lambda: _library_problem("five-bar", lambda: _lib().five_bar_configuration(
        _lib().five_bar(), (0.2, 1.3))))
register("3-rrr", "planar 3-RRR parallel robot (general builder), platform near the centre")(
    lambda: _library_problem("3-rrr", lambda: _lib().planar_3rrr_configuration(
        (0.05, 0.02), 0.1)))


def _rpr_conf() -> FloatArray:
    from .mechanisms.planar_platform import Planar3RPR

    pl = Planar3RPR.fig7()
    b = np.asarray(pl.base_points)
    return np.asarray(_lib().planar_3rpr_configuration(b, pl.platform_points,
                                                       b.mean(axis=0) + np.array([0.05, 0.1]), 0.2))


register("3-rpr", "planar 3-RPR (general builder, Fig. 7 geometry) away from singularity")(
    lambda: _library_problem("3-rpr", _rpr_conf))


def _stewart_conf(which: str) -> FloatArray:
    from .spatial import rotation_about

    b, p = _stewart_anchors(which)
    return np.asarray(_lib().gough_stewart_configuration(
        b, p, (0.02, -0.03, 1.0), rotation_about((0.0, 0.0, 1.0), 0.1)))


register("gough-stewart-6-6", "6-6 Gough–Stewart, UPS legs (general builder, 21 rates)")(
    lambda: _library_problem("gough-stewart-6-6", lambda: _stewart_conf("6-6")))
register("gough-stewart-3-3", "3-3 (octahedral) Gough–Stewart, UPS legs (general builder)")(
    lambda: _library_problem("gough-stewart-3-3", lambda: _stewart_conf("3-3")))
register("quadruped", "quadruped: floating trunk on 4 frictional point feet (hyperstatic)")(
    lambda: _library_problem("quadruped", lambda: _lib().quadruped_configuration(),
                             notes=("4 feet x 3 contact force components against 6 trunk "
                                    "wrench components: 6 indeterminate internal forces",)))
register("delta", "Delta robot (parallelogram forearms as S-S rods), platform at "
                  "(0.02, -0.03, -0.7)")(
    lambda: _library_problem("delta", lambda: _lib().delta_configuration((0.02, -0.03, -0.7)),
                             notes=("each S-S rod spins about its own axis: 6 passive "
                                    "internal motions that move nothing else",)))
register("two-finger-grasp", "planar two-finger grasp of Figs. 4-5, pivoting contacts "
                             "(general builder)")(
    lambda: _library_problem("two-finger-grasp",
                             lambda: _lib().planar_two_finger_configuration(pivoting=True)))
register("two-finger-grasp-welded", "planar two-finger grasp of Figs. 4-5, welded contacts: "
                                    "only x translation (general builder)")(
    lambda: _library_problem("two-finger-grasp-welded",
                             lambda: _lib().planar_two_finger_configuration(pivoting=False)))
register("three-finger-grasp", "three RRR fingers, frictional point contacts, floating object")(
    lambda: _library_problem("three-finger-grasp", lambda: _lib().three_finger_configuration()))
register("two-arm-box", "two 6R arms rigidly holding a box (paper Fig. 1)")(
    lambda: _library_problem("two-arm-box", lambda: _lib().two_arm_box_configuration()))


def _octa_conf(psi: float) -> FloatArray:
    from .spatial import rotation_about

    return np.asarray(_lib().octahedral_configuration((0.0, 0.0, 0.8),
                                                      rotation_about((0.0, 0.0, 1.0), psi)))


register("octahedral-truss", "octahedral variable-geometry truss (S-P-S struts), regular pose")(
    lambda: _library_problem("octahedral-truss", lambda: _octa_conf(0.0)))
register("octahedral-truss-singular",
         "octahedral truss with the top turned 90°: unstable singularity")(
    lambda: _library_problem("octahedral-truss", lambda: _octa_conf(np.pi / 2)))


#: The model ``manip analyze`` uses when none is named: the paper's 6-DOF
#: Gough–Stewart platform (Section IV-C, case 1).
DEFAULT = "gough-stewart-paper-case1"
