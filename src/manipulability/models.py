"""Built-in mechanisms: one registry, one entry per model.

Each entry names a function that returns the :class:`~manipulability.system.System`
of one mechanism at one configuration. ``manip models`` lists the entries,
``manip analyze NAME`` analyses one, the documentation's model table and the
tests iterate them.

Adding a built-in model is one call in one place (this module):

* a model of the paper's dedicated formulations: :func:`register` with a builder
  returning a System;
* a mechanism of the general builder: :func:`register_mechanism` with its
  constructor and the configuration it is shown at. Its model file under
  ``manipulability/data/models`` is *generated* from the constructor
  (``python -m manipulability.models regenerate``), and the tests check that every
  shipped file equals its constructor's output.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError
from .system import System

FloatArray = NDArray[np.float64]

__all__ = [
    "DEFAULT",
    "MODEL_DIR",
    "Entry",
    "entries",
    "generated_files",
    "get",
    "model_file",
    "names",
    "register",
    "register_mechanism",
    "stale_files",
    "unregister",
]

#: Where the shipped model files live.
MODEL_DIR = Path(__file__).parent / "data" / "models"


@dataclass(frozen=True)
class Entry:
    """One built-in model.

    Attributes
    ----------
    name, summary : str
        The name ``manip`` knows it by and a one-line summary.
    build : callable () -> System
        The system at the entry's configuration.
    mechanism : callable () -> Mechanism, optional
        For general-builder entries: the constructor of the mechanism.
    configuration : callable () -> array, optional
        For general-builder entries: the coordinates the entry is shown at (an
        assembled configuration of ``mechanism()``, or a guess that assembles to one).
    file : str, optional
        Stem of the shipped model file generated from ``mechanism()`` (entries that
        show one mechanism at several configurations share a file).
    """

    name: str
    summary: str
    build: Callable[[], System]
    mechanism: Callable[[], Any] | None = None
    configuration: Callable[[], ArrayLike] | None = None
    file: str | None = None


_REGISTRY: dict[str, Entry] = {}


def _check_name(name: Any) -> str:
    if not isinstance(name, str) or not name or not all(
            c.isalnum() or c in "-_." for c in name) or name.startswith("."):
        raise InputError(f"a model name must be a non-empty string of letters, digits, '-', "
                         f"'_' and '.' (not starting with '.'); got {name!r}")
    return name


def register(name: str, summary: str, build: Callable[[], System], *,
             mechanism: Callable[[], Any] | None = None,
             configuration: Callable[[], ArrayLike] | None = None,
             file: str | None = None, replace_existing: bool = False) -> Entry:
    """Add a built-in model.

    Parameters
    ----------
    name : str
        Letters, digits, ``-``, ``_`` and ``.``.
    summary : str
        One line for ``manip models``.
    build : callable () -> System
    mechanism, configuration, file
        See :class:`Entry` (use :func:`register_mechanism` for general-builder models).
    replace_existing : bool
        Allow replacing an entry of the same name (otherwise an error).

    Returns
    -------
    Entry
    """
    _check_name(name)
    if name in _REGISTRY and not replace_existing:
        raise InputError(f"a model named {name!r} is already registered")
    entry = Entry(name, summary, build, mechanism, configuration, file)
    _REGISTRY[name] = entry
    return entry


def unregister(name: str) -> None:
    """Remove a built-in model (for tests and plug-ins)."""
    if name not in _REGISTRY:
        raise InputError(f"unknown model {name!r}")
    del _REGISTRY[name]


def _mechanism_system(name: str, mechanism: Callable[[], Any],
                      configuration: Callable[[], ArrayLike], file: str | None,
                      notes: Sequence[str]) -> System:
    mech = mechanism()
    q = np.asarray(mech.assemble(configuration()).q)
    system = mech.jacobians(q)
    source = f" from data/models/{file}.toml" if file else ""
    return replace(
        system, name=name, description=mech.description,
        notes=(f"general multibody builder (manipulability.multibody){source}; "
               f"configuration q = {np.round(q, 4).tolist()}", *notes),
    )


def register_mechanism(name: str, summary: str, mechanism: Callable[[], Any],
                       configuration: Callable[[], ArrayLike], *, file: str | None = None,
                       notes: Sequence[str] = ()) -> Entry:
    """Add a general-builder model: a mechanism constructor and its configuration.

    The system is the mechanism's Jacobians at ``configuration()`` assembled
    (:meth:`~manipulability.multibody.Mechanism.assemble`). The shipped model file
    ``data/models/{file}.toml`` (default ``name``) is generated from ``mechanism()``.
    """
    stem = name if file is None else file
    build = functools.partial(_mechanism_system, name, mechanism, configuration, stem,
                              tuple(notes))
    return register(name, summary, build, mechanism=mechanism, configuration=configuration,
                    file=stem)


def entries() -> Mapping[str, Entry]:
    """Every registered entry, by name (sorted)."""
    return {k: _REGISTRY[k] for k in sorted(_REGISTRY)}


def names() -> dict[str, str]:
    """Built-in model names with a one-line summary each (sorted by name)."""
    return {k: e.summary for k, e in entries().items()}


def get(name: str) -> System:
    """The system of the built-in model ``name``.

    Raises
    ------
    InputError
        No model of that name (the message lists the valid ones).
    """
    if not isinstance(name, str) or name not in _REGISTRY:
        raise InputError(f"unknown model {name!r}; expected one of: "
                         f"{', '.join(sorted(_REGISTRY))}")
    system = _REGISTRY[name].build()
    return system if system.name == name else replace(system, name=name)


def model_file(name: str) -> Path | None:
    """The shipped model file of entry ``name`` (None for dedicated-builder entries)."""
    if name not in _REGISTRY:
        raise InputError(f"unknown model {name!r}; expected one of: "
                         f"{', '.join(sorted(_REGISTRY))}")
    stem = _REGISTRY[name].file
    return None if stem is None else MODEL_DIR / f"{stem}.toml"


def generated_files() -> dict[Path, str]:
    """The text of every shipped model file, generated from its constructor and its
    entry's configuration (``[configuration]``, assembled)."""
    from .modelfile import dumps_model

    out: dict[Path, str] = {}
    # entries sharing a file: the one named after the file gives its configuration
    ordered = sorted(entries().values(), key=lambda e: e.name != e.file)
    for entry in ordered:
        if entry.mechanism is not None and entry.file is not None:
            path = MODEL_DIR / f"{entry.file}.toml"
            if path in out:
                continue
            conf = None if entry.configuration is None else entry.configuration()
            out[path] = dumps_model(entry.mechanism(), configuration=conf)
    return out


def stale_files() -> list[Path]:
    """Shipped model files that differ from their constructor's output (or are missing)."""
    return [path for path, text in generated_files().items()
            if not path.is_file() or path.read_text(encoding="utf-8") != text]


# ------------------------------------------------------------------ the entries
def _planar_twist_jacobian(joints: FloatArray, point: FloatArray) -> FloatArray:
    """Planar geometric Jacobian [ω, v_x, v_y] of revolute joints at ``joints`` (rows),
    taken at ``point``."""
    r = point - joints
    return np.stack([np.ones(len(joints)), -r[:, 1], r[:, 0]])


def _two_r(q: tuple[float, float], base: FloatArray, l1: float, l2: float) -> FloatArray:
    p1 = base + l1 * np.array([np.cos(q[0]), np.sin(q[0])])
    tip = p1 + l2 * np.array([np.cos(q[0] + q[1]), np.sin(q[0] + q[1])])
    return np.stack([base, p1, tip])


def _planar_2r() -> System:
    pts = _two_r((0.3, 0.9), np.zeros(2), 1.0, 0.7)
    jt = _planar_twist_jacobian(pts[:2], pts[2])[1:]
    return System(
        np.zeros((0, 2)), jt, [0, 1], ("q1", "q2"), ("vx", "vy"),
        name="planar-2r",
        description="Planar 2R arm, tip translation; no constraints (Yoshikawa's case).",
        reference={"measure": {"value": 1.0 * 0.7 * abs(np.sin(0.9)),
                               "source": "closed form l1 l2 |sin q2|"}},
    )


def _two_finger_weld() -> System:
    q1, q2 = (1.1, 0.9), (2.0, -0.9)
    f1 = _two_r(q1, np.array([0.0, 0.0]), 1.0, 1.0)
    f2 = _two_r(q2, np.array([2.5, 0.0]), 1.0, 1.0)
    mid = 0.5 * (f1[2] + f2[2])
    jc = np.hstack([_planar_twist_jacobian(f1[:2], f2[2]),
                    -_planar_twist_jacobian(f2[:2], f2[2])])
    jt = np.hstack([_planar_twist_jacobian(f1[:2], mid)[1:], np.zeros((2, 2))])
    return System(
        jc, jt, [0, 1, 2, 3], ("q11", "q12", "q21", "q22"), ("vx", "vy"),
        row_blocks={"weld2": slice(0, 3)}, block_kinds={"weld2": "contact"},
        name="two-finger-weld",
        description="Two planar 2R fingers rigidly holding a bar (welded contacts); task: "
                    "translation of the bar's midpoint. The constraints leave one feasible "
                    "combination of the four finger rates.",
        notes=("J_C: finger 2's tip twist equals the bar's twist (carried by finger 1) at "
               "contact 2",),
    )


def _stewart_case(index: int) -> System:
    from .mechanisms.stewart import paper_stewart_cases, translational_axis_lower_bound

    case = paper_stewart_cases()[index]
    return replace(
        case, name=f"gough-stewart-paper-case{index + 1}",
        description=f"6-DOF Gough–Stewart platform of the paper's Section IV-C, "
                    f"{case.description}; 42 joint rates, task: translation of the task point",
        notes=(
            "the paper omits the platform height, placement and leg pairing: medial-triangle "
            "octahedron, task point at height 1 (docs/platforms.md); nothing is fitted",
            f"every axis of a 6-leg platform's translational ellipsoid is >= 1/sqrt(6) = "
            f"{translational_axis_lower_bound():.3f} with unit-norm leg rates",
        ),
    )


def _planar_platform(which: str) -> System:
    from .mechanisms import planar_platform as pp

    conf = {"fig6": lambda: pp.fig6_configurations()[0], "fig7": pp.fig7_configuration,
            "fig8": lambda: pp.fig8_configurations([0.05])[0]}[which]()
    return replace(
        conf.jacobians(), name=f"3rpr-{which}",
        description=f"planar 3-RPR platform, {conf.name}; physical model (platform free to "
                    "rotate, lever arms included); task: linear velocity of the platform centre",
        notes=("geometry chosen by us: the paper prints no dimensions (docs/platforms.md)",),
    )


register("planar-2r", "planar 2R arm (l1 = 1, l2 = 0.7) at q = (0.3, 0.9): the serial baseline",
         _planar_2r)
register("two-finger-weld", "two planar 2R fingers welded to a bar: no passive joints, "
                            "degenerate by definition (20)", _two_finger_weld)
for _i, _what in enumerate(("platform horizontal", "task frame rotated 45° about [0.71 0.71 0]",
                            "task frame rotated 22.5° about [0 0 1]")):
    register(f"gough-stewart-paper-case{_i + 1}",
             f"paper IV-C Gough–Stewart, {_what} (42 joint rates)",
             functools.partial(_stewart_case, _i))
for _fig, _what in (("fig6", "in a stable configuration (paper Fig. 6)"),
                    ("fig7", "at the unstable configuration of paper Fig. 7"),
                    ("fig8", "near the unstable configuration (paper Fig. 8, offset 0.05)")):
    register(f"3rpr-{_fig}", f"planar 3-RPR {_what}", functools.partial(_planar_platform, _fig))


def _lib() -> Any:
    from .multibody import library

    return library


def _paper_3rpr_geometry() -> tuple[FloatArray, FloatArray]:
    from .mechanisms.planar_platform import Planar3RPR

    pl = Planar3RPR.fig7()
    return np.asarray(pl.base_points), np.asarray(pl.platform_points)


def _stewart_6_6_anchors() -> tuple[FloatArray, FloatArray]:
    from .mechanisms.stewart import GoughStewart

    g = GoughStewart.symmetric_6_6(base_radius=1.0, platform_radius=0.6,
                                   base_half_angle=np.deg2rad(10.0),
                                   platform_half_angle=np.deg2rad(15.0))
    return np.asarray(g.base_anchors), np.asarray(g.platform_anchors)


def _stewart_3_3_anchors() -> tuple[FloatArray, FloatArray]:
    b, p = _lib().octahedral_legs()
    return np.asarray(b), np.asarray(p)


def _stewart_pose() -> dict[str, Any]:
    from .spatial import rotation_about

    return {"position": (0.02, -0.03, 1.0), "rotation": rotation_about((0.0, 0.0, 1.0), 0.1)}


def _octahedral_pose(psi: float) -> dict[str, Any]:
    from .spatial import rotation_about

    return {"position": (0.0, 0.0, 0.8), "rotation": rotation_about((0.0, 0.0, 1.0), psi)}


register_mechanism(
    "five-bar", "planar five-bar linkage (general builder), end point at (0.2, 1.3)",
    lambda: _lib().five_bar(),
    lambda: _lib().five_bar_configuration(_lib().five_bar(), (0.2, 1.3)))
register_mechanism(
    "3-rrr", "planar 3-RRR parallel robot (general builder), platform near the centre",
    lambda: _lib().planar_3rrr(), lambda: _lib().planar_3rrr_configuration((0.05, 0.02), 0.1))
register_mechanism(
    "3-rpr", "planar 3-RPR (general builder, Fig. 7 geometry) away from singularity",
    lambda: _lib().planar_3rpr(*_paper_3rpr_geometry()),
    lambda: _lib().planar_3rpr_configuration(
        *_paper_3rpr_geometry(), _paper_3rpr_geometry()[0].mean(axis=0) + np.array([0.05, 0.1]),
        0.2))
register_mechanism(
    "gough-stewart-6-6", "6-6 Gough–Stewart, UPS legs (general builder, 21 rates)",
    lambda: _lib().gough_stewart(*_stewart_6_6_anchors(), name="gough-stewart-6-6"),
    lambda: _lib().gough_stewart_configuration(*_stewart_6_6_anchors(), **_stewart_pose()))
register_mechanism(
    "gough-stewart-3-3", "3-3 (octahedral) Gough–Stewart, UPS legs (general builder)",
    lambda: _lib().gough_stewart(*_stewart_3_3_anchors(), name="gough-stewart-3-3"),
    lambda: _lib().gough_stewart_configuration(*_stewart_3_3_anchors(), **_stewart_pose()))
register_mechanism(
    "quadruped", "quadruped: floating trunk on 4 frictional point feet (hyperstatic)",
    lambda: _lib().quadruped(), lambda: _lib().quadruped_configuration(),
    notes=("4 feet x 3 contact force components against 6 trunk wrench components: 6 "
           "indeterminate internal forces",))
register_mechanism(
    "delta", "Delta robot (parallelogram forearms as S-S rods), platform at (0.02, -0.03, -0.7)",
    lambda: _lib().delta_robot(), lambda: _lib().delta_configuration((0.02, -0.03, -0.7)),
    notes=("each S-S rod spins about its own axis: 6 passive internal motions that move "
           "nothing else",))
register_mechanism(
    "two-finger-grasp", "planar two-finger grasp of Figs. 4-5, pivoting contacts "
                        "(general builder)",
    lambda: _lib().planar_two_finger_grasp(pivoting=True),
    lambda: _lib().planar_two_finger_configuration(pivoting=True))
register_mechanism(
    "two-finger-grasp-welded", "planar two-finger grasp of Figs. 4-5, welded contacts: only x "
                               "translation (general builder)",
    lambda: _lib().planar_two_finger_grasp(pivoting=False),
    lambda: _lib().planar_two_finger_configuration(pivoting=False))
register_mechanism(
    "three-finger-grasp", "three RRR fingers, frictional point contacts, floating object",
    lambda: _lib().three_finger_grasp(), lambda: _lib().three_finger_configuration())
register_mechanism(
    "two-arm-box", "two 6R arms rigidly holding a box (paper Fig. 1)",
    lambda: _lib().two_arm_box(), lambda: _lib().two_arm_box_configuration())
register_mechanism(
    "octahedral-truss", "octahedral variable-geometry truss (S-P-S struts), regular pose",
    lambda: _lib().octahedral_truss(), lambda: _lib().octahedral_configuration(
        **_octahedral_pose(0.0)))
register_mechanism(
    "octahedral-truss-singular", "octahedral truss with the top turned 90°: unstable singularity",
    lambda: _lib().octahedral_truss(), lambda: _lib().octahedral_configuration(
        **_octahedral_pose(np.pi / 2)), file="octahedral-truss")


#: The model ``manip analyze`` uses when none is named: the paper's 6-DOF
#: Gough–Stewart platform (Section IV-C, case 1).
DEFAULT = "gough-stewart-paper-case1"


def _regenerate(argv: Sequence[str] | None = None) -> int:
    """``python -m manipulability.models regenerate [--check]``: write (or check) the
    shipped model files from their constructors."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] != "regenerate" or any(a not in ("--check",) for a in args[1:]):
        print("usage: python -m manipulability.models regenerate [--check]",  # noqa: T201
              file=sys.stderr)
        return 2
    stale = [path.name for path in stale_files()]
    if "--check" not in args:
        for path, text in generated_files().items():
            if path.name in stale:
                path.write_text(text, encoding="utf-8")
    verb = "stale" if "--check" in args else "written"
    print(f"{len(stale)} model file(s) {verb}: {', '.join(stale) or 'none'}")  # noqa: T201
    return 1 if stale and "--check" in args else 0


if __name__ == "__main__":
    raise SystemExit(_regenerate())
