"""Design studies: parametric families and the optimisation of workspace objectives.

A :class:`Family` is a small frozen record — a constructor taking the design
parameters as keyword arguments, the parameters with their bounds and defaults,
what a workspace point is, and optionally a closed-form configuration of the
points — so any mechanism constructor becomes a design space. The built-in
families (:data:`FAMILIES`) wrap the library's constructors: the five-bar's link
lengths, the symmetric 6-6 Gough–Stewart platform's radii and angles. A model file
that declares ``[parameters]`` with bounds plugs in the same way
(:meth:`Family.from_model_file`: its constructor is ``load_model(path,
parameters=p)``, its points are assembled from the file's configuration).

:func:`evaluate_design` scores one design over a workspace (one batched evaluation
of all its points), :func:`scan` scores a grid of designs (the brute-force check),
:func:`optimize` maximises an objective with SciPy's seeded differential evolution
under the constraints "no unstable singularity in the workspace" and "the whole
workspace reachable" (an infeasible design scores ``-inf``).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_choice, check_finite_array
from ..errors import InputError, ManipulabilityError
from . import indicators as ind
from .source import as_builder, solve

FloatArray = NDArray[np.float64]

__all__ = [
    "FAMILIES",
    "OBJECTIVES",
    "DesignStudy",
    "Family",
    "Parameter",
    "box",
    "disc",
    "evaluate_design",
    "family",
    "optimize",
    "scan",
]

#: Workspace objectives (larger is better).
OBJECTIVES = {
    "worst-isotropy": "the smallest isotropy (1 / condition number) over the workspace",
    "mean-isotropy": "the mean isotropy over the whole workspace (unreachable points count 0)",
    "gci": "the global conditioning index: the mean isotropy over the reachable workspace",
    "unstable-margin": "the smallest distance to an unstable singularity over the workspace, "
                       "as the normalised smallest singular value σ_r/σ₁ of the unstable "
                       "indicator",
    "force-capability": "the smallest extent of the force ellipsoid along the given task "
                        "directions (default the task's coordinate axes) over the workspace: "
                        "the task wrench resisted in each direction with unit-norm actuator "
                        "torques",
}


@dataclass(frozen=True)
class Parameter:
    """A design parameter: name, bounds (low before high), default, description."""

    name: str
    low: float
    high: float
    default: float
    description: str = ""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.low) and np.isfinite(self.high) and self.low < self.high):
            raise InputError(f"parameter {self.name!r}: bounds must be finite with low < high; "
                             f"got ({self.low}, {self.high})")


@dataclass(frozen=True)
class Family:
    """A parametric mechanism.

    Attributes
    ----------
    name : str
    parameters : tuple of Parameter
    build : callable ``(**values) -> Mechanism``
        The constructor; takes every parameter by name.
    over : {"task", "active"}
        What a workspace point is.
    configure : callable ``(mechanism, points, values) -> (q, reachable)``, optional
        Closed-form configurations of the points ``(N, d)``: ``q (N, n)`` and which
        points the design reaches. Without it, points are assembled
        (:func:`~manipulability.sweep.mechanism_builder`) from ``guess``.
    guess : callable ``(mechanism, values) -> q0``, optional
        Initial guess of the assembly (it selects the assembly mode).
    description : str
    """

    name: str
    parameters: tuple[Parameter, ...]
    build: Callable[..., Any]
    over: str = "task"
    configure: Callable[[Any, FloatArray, dict[str, float]], tuple[FloatArray, Any]] | None = \
        field(default=None, repr=False)
    guess: Callable[[Any, dict[str, float]], FloatArray] | None = field(default=None,
                                                                          repr=False)
    description: str = ""

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def values(self, x: Mapping[str, float] | None = None) -> dict[str, float]:
        """Every parameter's value: the defaults, overridden by ``x``."""
        out = {p.name: float(p.default) for p in self.parameters}
        for k, v in (x or {}).items():
            if k not in out:
                raise InputError(f"family {self.name!r} has no parameter {k!r}; its parameters "
                                 f"are: {', '.join(self.names)}")
            out[k] = float(v)
        return out

    def mechanism(self, x: Mapping[str, float] | None = None) -> Any:
        return self.build(**self.values(x))

    @classmethod
    def from_model_file(cls, path: str | os.PathLike[str], free: Sequence[str] | None = None,
                        *, over: str = "task", name: str | None = None) -> Family:
        """The family of a model file's ``[parameters]`` (docs/models.md, "Parameters").

        Parameters
        ----------
        path : path
            A model file; each parameter of the family needs both bounds declared
            (``name = { value = ..., lower = ..., upper = ... }``); its value is the
            default.
        free : sequence of str, optional
            The parameters of the family (default: every parameter with both bounds);
            the others keep the file's values.
        over : {"task", "active"}
            What a workspace point is.
        name : str, optional
            Default: the file's path.

        Returns
        -------
        Family
            ``build(**p)`` is ``load_model(path, parameters=p)``; workspace points are
            assembled from the file's ``[configuration]`` at those parameters (or the
            default configuration when it has none).

        Raises
        ------
        ModelError
            The file cannot be read.
        InputError
            An unknown name in ``free``, a parameter without both bounds, or none at
            all.
        """
        from ..modelfile import read_model

        check_choice(over, ("task", "active"), "over")
        mf = read_model(path)
        declared = dict(mf.bounds)
        if free is None:
            names = tuple(k for k, (lo, hi) in declared.items()
                          if lo is not None and hi is not None)
            if not names:
                raise InputError(f"{path}: no parameter with both bounds (lower, upper) to "
                                 "design; declare name = { value = ..., lower = ..., upper = "
                                 "... } under [parameters]")
        else:
            names = tuple(free)
            for n in names:
                if n not in declared:
                    raise InputError(f"{path}: unknown parameter {n!r}; the file declares: "
                                     f"{', '.join(declared) or 'none'}")
                lo, hi = declared[n]
                if lo is None or hi is None:
                    raise InputError(f"{path}: parameter {n!r} needs both bounds (lower, "
                                     "upper) to be designed")
        params = tuple(Parameter(n, float(declared[n][0] or 0.0), float(declared[n][1] or 0.0),
                                 float(mf.parameters[n])) for n in names)
        return cls(name or str(path), params, _FileBuild(str(path)), over,
                   guess=_FileGuess(str(path)),
                   description=f"model file {path} ({mf.mechanism.name})")


class _FileBuild:
    """Picklable constructor of a model-file family: ``load_model(path, parameters=p)``."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __call__(self, **values: float) -> Any:
        from ..modelfile import load_model

        return load_model(self.path, parameters=values)


class _FileGuess:
    """Picklable assembly guess of a model-file family: the file's configuration at the
    design's parameters."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __call__(self, mech: Any, values: dict[str, float]) -> FloatArray:
        from ..modelfile import read_model

        mf = read_model(self.path, parameters=values)
        return mf.configuration if mf.configuration is not None else \
            mf.default_configuration()


def _five_bar_build(*, base: float, proximal: float, distal: float) -> Any:
    from ..multibody import library

    return library.five_bar(base=base, proximal=proximal, distal=distal)


def _five_bar_configure(mech: Any, points: FloatArray, values: dict[str, float]
                        ) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Closed-form inverse kinematics of the five-bar (elbows (+1, −1), the mode of the
    built-in model), vectorised; a point out of either leg's reach is unreachable."""
    base, l1, l2 = values["base"], values["proximal"], values["distal"]
    p = np.asarray(points, dtype=float)
    q = np.zeros((len(p), 4))
    ok = np.ones(len(p), dtype=bool)
    for leg, (ax, sgn) in enumerate(((-base / 2, 1.0), (base / 2, -1.0))):
        r = p - np.array([ax, 0.0])
        dd = np.linalg.norm(r, axis=1)
        c2 = (dd**2 - l1**2 - l2**2) / (2 * l1 * l2)
        ok &= np.abs(c2) <= 1.0
        t2 = sgn * np.arccos(np.clip(c2, -1.0, 1.0))
        t1 = np.arctan2(r[:, 1], r[:, 0]) - np.arctan2(l2 * np.sin(t2), l1 + l2 * np.cos(t2))
        q[:, 2 * leg], q[:, 2 * leg + 1] = t1, t2
    return q, ok


def _stewart_anchors(values: dict[str, float]) -> tuple[FloatArray, FloatArray]:
    from ..mechanisms.stewart import GoughStewart

    g = GoughStewart.symmetric_6_6(base_radius=values["base_radius"],
                                   platform_radius=values["platform_radius"],
                                   base_half_angle=values["base_half_angle"],
                                   platform_half_angle=values["platform_half_angle"])
    return np.asarray(g.base_anchors), np.asarray(g.platform_anchors)


def _stewart_build(**values: float) -> Any:
    from ..multibody import library

    b, p = _stewart_anchors(values)
    return library.gough_stewart(b, p, name="gough-stewart-6-6")


def _stewart_configure(mech: Any, points: FloatArray, values: dict[str, float]
                       ) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Closed-form coordinates of the platform at positions ``points`` with the home
    orientation (identity), vectorised (every pose is reachable: legs have no limits)."""
    from ..spatial import log_rotation, rotation_about

    b, p = _stewart_anchors(values)
    pos = np.asarray(points, dtype=float)
    tips = pos[:, None, :] + p[None]                       # (N, 6, 3)
    d = tips - b[None]
    length = np.linalg.norm(d, axis=-1)
    u = d / length[..., None]
    beta = np.arcsin(np.clip(u[..., 0], -1.0, 1.0))
    alpha = np.arctan2(-u[..., 1], u[..., 2])
    q = np.zeros((len(pos), 21))
    cols = [0, 1, 2] + [6 + 3 * k + j for k in range(5) for j in range(3)]
    legs = np.stack([alpha, beta, length], axis=-1).reshape(len(pos), 18)
    q[:, cols] = legs
    r_leg = np.stack([rotation_about((1.0, 0.0, 0.0), a) @ rotation_about((0.0, 1.0, 0.0), bb)
                      for a, bb in zip(alpha[:, 0], beta[:, 0], strict=True)])
    q[:, 3:6] = log_rotation(np.swapaxes(r_leg, -1, -2))
    return q, np.all(length > 1e-9, axis=1)


#: The built-in families, by name.
FAMILIES: dict[str, Family] = {
    "five-bar": Family(
        "five-bar",
        (Parameter("base", 0.2, 2.0, 1.0, "distance between the base joints"),
         Parameter("proximal", 0.3, 2.0, 1.0, "length of the proximal links"),
         Parameter("distal", 0.3, 2.0, 1.2, "length of the distal links")),
        _five_bar_build, "task", _five_bar_configure,
        description="planar five-bar (multibody.library.five_bar), elbows (+1, -1); "
                    "points: end-point positions (vx, vy)"),
    "gough-stewart-6-6": Family(
        "gough-stewart-6-6",
        (Parameter("base_radius", 0.5, 2.0, 1.0, "radius of the base anchor circle"),
         Parameter("platform_radius", 0.2, 1.5, 0.6, "radius of the platform anchor circle"),
         Parameter("base_half_angle", 0.0, np.deg2rad(50.0), np.deg2rad(10.0),
                   "half angle between paired base anchors (rad)"),
         Parameter("platform_half_angle", 0.0, np.deg2rad(50.0), np.deg2rad(15.0),
                   "half angle between paired platform anchors (rad)")),
        _stewart_build, "task", _stewart_configure,
        description="symmetric 6-6 Gough–Stewart platform (Fichter's geometry), UPS legs; "
                    "points: platform positions (vx, vy, vz) at the home orientation"),
}


def family(name: str) -> Family:
    """A built-in family by name (:data:`FAMILIES`)."""
    if name not in FAMILIES:
        raise InputError(f"unknown design family {name!r}; expected one of: "
                         f"{', '.join(FAMILIES)}")
    return FAMILIES[name]


def disc(centre: ArrayLike, radius: float, *, rings: int = 4, per_ring: int = 12) -> FloatArray:
    """Points of a disc: the centre and ``rings`` rings of ``per_ring`` points each (the
    last on the rim), ``(1 + rings·per_ring, 2)``."""
    c = np.asarray(centre, dtype=float).reshape(2)
    ang = np.linspace(0.0, 2 * np.pi, int(per_ring), endpoint=False)
    pts = [c[None]]
    for k in range(1, int(rings) + 1):
        r = radius * k / rings
        pts.append(c + r * np.stack([np.cos(ang), np.sin(ang)], axis=1))
    return np.vstack(pts)


def box(low: ArrayLike, high: ArrayLike, n: int = 5) -> FloatArray:
    """A regular grid of ``n`` points per axis over the box ``[low, high]``."""
    lo, hi = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    axes = [np.linspace(a, b, int(n)) for a, b in zip(lo, hi, strict=True)]
    return np.stack([m.reshape(-1) for m in np.meshgrid(*axes, indexing="ij")], axis=-1)


@dataclass(frozen=True)
class _Score:
    """The workspace of one design: per-point values and the constraints."""

    isotropy: FloatArray
    reachable: NDArray[np.bool_]
    unstable: NDArray[np.bool_]
    margin: FloatArray
    force: FloatArray | None = None


def _force_capability(res: Any, directions: ArrayLike | None, ok: NDArray[np.bool_]
                      ) -> FloatArray:
    """Per point: the smallest extent of the force ellipsoid along ``directions``
    (rows, task-wrench components; default the coordinate axes)."""
    fe = res.force_ellipsoid
    m = int(np.asarray(fe.lengths).shape[-1])
    dirs = np.eye(m) if directions is None else check_finite_array(directions, "directions")
    dirs = np.atleast_2d(dirs)
    if dirs.shape[-1] != m or np.any(np.linalg.norm(dirs, axis=-1) == 0.0):
        raise InputError(f"directions must be non-zero rows of {m} task-wrench components; got "
                         f"shape {dirs.shape}")
    batch = ok.shape
    radii = np.stack([np.asarray(fe.radius(np.broadcast_to(u, (*batch, m))), dtype=float)
                      for u in dirs], axis=-1)
    return np.where(ok, np.nan_to_num(radii.min(axis=-1), nan=0.0, posinf=np.inf), 0.0)


def _workspace(fam: Family, values: dict[str, float], points: FloatArray,
               analyze_kwargs: dict[str, Any], directions: ArrayLike | None = None,
               force: bool = False) -> _Score:
    mech = fam.build(**values)
    if fam.configure is not None:
        q, ok = fam.configure(mech, points, values)
        system = mech.jacobians(q)
        ok = np.asarray(ok, dtype=bool)
    else:
        q0 = fam.guess(mech, values) if fam.guess is not None else None
        system, ok = solve(as_builder(mech, over=fam.over, q0=q0), points)
    res = system.analyze(**analyze_kwargs)
    iso = np.where(ok, np.asarray(res.velocity_ellipsoid.isotropy, dtype=float), 0.0)
    unstable = ok & np.asarray(res.is_unstable, dtype=bool)
    mats = ind.indicator_matrices(system.J_C, system.J_T, system.active)
    if "unstable" in mats and ok.any():
        m = mats["unstable"]
        s = np.linalg.svd(m, compute_uv=False)
        r = ind.generic_rank(m[ok])
        margin = np.where(ok, s[:, r - 1] / np.maximum(s[:, 0], 1e-300), 0.0)
    else:
        margin = np.where(ok, 1.0, 0.0)
    cap = _force_capability(res, directions, ok) if force else None
    return _Score(np.nan_to_num(iso, nan=0.0), ok, unstable, margin, cap)


def evaluate_design(fam: Family, x: Mapping[str, float] | None, workspace: ArrayLike, *,
                    objective: str = "worst-isotropy", forbid_unstable: bool = True,
                    require_reachable: bool = True,
                    analyze_kwargs: dict[str, Any] | None = None,
                    directions: ArrayLike | None = None) -> float:
    """The objective of one design over the workspace (``-inf`` when infeasible: an
    unstable point with ``forbid_unstable``, an unreachable one with
    ``require_reachable``, a design the constructor refuses, or no reachable point).
    ``directions`` (rows of task-wrench components) are those of the
    ``"force-capability"`` objective."""
    check_choice(objective, tuple(OBJECTIVES), "objective")
    pts = check_finite_array(workspace, "workspace")
    try:
        sc = _workspace(fam, fam.values(x), pts, dict(analyze_kwargs or {}), directions,
                        force=objective == "force-capability")
    except InputError as exc:
        if isinstance(exc, ManipulabilityError) and ("no parameter" in str(exc)
                                                     or "directions" in str(exc)):
            raise
        return -np.inf
    except (ManipulabilityError, np.linalg.LinAlgError):
        return -np.inf
    if not sc.reachable.any() or (require_reachable and not sc.reachable.all()) or (
            forbid_unstable and sc.unstable.any()):
        return -np.inf
    if objective == "worst-isotropy":
        return float(sc.isotropy.min())
    if objective == "mean-isotropy":
        return float(sc.isotropy.mean())
    if objective == "gci":
        return float(sc.isotropy[sc.reachable].mean())
    if objective == "force-capability":
        assert sc.force is not None
        return float(sc.force[sc.reachable].min())
    return float(sc.margin[sc.reachable].min())


@dataclass(frozen=True, eq=False)
class DesignStudy:
    """Result of :func:`optimize` or :func:`scan`.

    Attributes
    ----------
    family : str
    objective : str
    names : tuple of str
        The free parameters (in the order of ``x``).
    x : ndarray
        The best free parameters found.
    value : float
        The objective there.
    parameters : dict of str to float
        Every parameter of the best design (fixed ones included).
    history : ndarray
        Every objective value in the order evaluated (``-inf``: infeasible).
    evaluations : int
    scan_axes : tuple of ndarray or None
        The scan grid (for :func:`scan`, or an optimisation run with ``scan=``).
    scan_values : ndarray or None
        The objective on the scan grid.
    """

    family: str
    objective: str
    names: tuple[str, ...]
    x: FloatArray
    value: float
    parameters: dict[str, float]
    history: FloatArray
    evaluations: int
    scan_axes: tuple[FloatArray, ...] | None = None
    scan_values: FloatArray | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"family": self.family, "objective": self.objective,
                "optimum": dict(zip(self.names, self.x.tolist(), strict=True)),
                "value": self.value, "parameters": self.parameters,
                "evaluations": self.evaluations}


class _Objective:
    """Picklable objective of the optimiser (minimises ``-objective``)."""

    def __init__(self, fam: Family, free: tuple[str, ...], fixed: dict[str, float],
                 workspace: FloatArray, kwargs: dict[str, Any]) -> None:
        self.fam, self.free, self.fixed, self.workspace, self.kwargs = (
            fam, free, fixed, workspace, kwargs)

    def score(self, x: ArrayLike) -> float:
        vals = {**self.fixed, **dict(zip(self.free, np.asarray(x, dtype=float).tolist(),
                                         strict=True))}
        return evaluate_design(self.fam, vals, self.workspace, **self.kwargs)

    def __call__(self, x: ArrayLike) -> float:
        v = self.score(x)
        return -v if np.isfinite(v) else _INFEASIBLE


#: Value the optimiser sees for an infeasible design (finite, so it stays numeric).
_INFEASIBLE = 1e6


def _free(fam: Family, free: Sequence[str] | None, fixed: Mapping[str, float] | None,
          bounds: Mapping[str, tuple[float, float]] | None
          ) -> tuple[tuple[str, ...], dict[str, float], list[tuple[float, float]]]:
    names = tuple(free) if free is not None else tuple(
        n for n in fam.names if n not in (fixed or {}))
    allv = fam.values(fixed)
    for n in names:
        fam.values({n: 0.0})       # unknown names raise
    params = {p.name: p for p in fam.parameters}
    b = []
    for n in names:
        lo, hi = (bounds or {}).get(n, (params[n].low, params[n].high))
        Parameter(n, float(lo), float(hi), float(lo))   # checks the bounds
        b.append((float(lo), float(hi)))
    if not names:
        raise InputError("no free design parameter: name at least one")
    return names, {k: v for k, v in allv.items() if k not in names}, b


def scan(fam: Family, workspace: ArrayLike, *, grid: Mapping[str, ArrayLike],
         fixed: Mapping[str, float] | None = None, objective: str = "worst-isotropy",
         forbid_unstable: bool = True, require_reachable: bool = True,
         analyze_kwargs: dict[str, Any] | None = None,
         directions: ArrayLike | None = None) -> DesignStudy:
    """Brute force: the objective at every design of a grid over some parameters (the
    others at ``fixed`` or their defaults)."""
    names = tuple(grid)
    _, rest, _ = _free(fam, names, fixed, None)
    axes = tuple(np.asarray(grid[n], dtype=float).reshape(-1) for n in names)
    obj = _Objective(fam, names, rest, check_finite_array(workspace, "workspace"),
                     {"objective": objective, "forbid_unstable": forbid_unstable,
                      "require_reachable": require_reachable, "analyze_kwargs": analyze_kwargs,
                      "directions": directions})
    mesh = np.stack([m.reshape(-1) for m in np.meshgrid(*axes, indexing="ij")], axis=-1)
    vals = np.array([obj.score(x) for x in mesh])
    if not np.any(np.isfinite(vals)):
        raise InputError("every design of the scan is infeasible")
    i = int(np.argmax(vals))
    best = dict(zip(names, mesh[i].tolist(), strict=True))
    return DesignStudy(fam.name, objective, names, mesh[i], float(vals[i]), {**rest, **best},
                       vals, len(vals), axes, vals.reshape(tuple(len(a) for a in axes)))


def optimize(fam: Family, workspace: ArrayLike, *, objective: str = "worst-isotropy",
             free: Sequence[str] | None = None, fixed: Mapping[str, float] | None = None,
             bounds: Mapping[str, tuple[float, float]] | None = None,
             forbid_unstable: bool = True, require_reachable: bool = True,
             maxiter: int = 60, popsize: int = 15, seed: int = 0, workers: Any = 1,
             scan_points: int | None = None,
             analyze_kwargs: dict[str, Any] | None = None,
             directions: ArrayLike | None = None) -> DesignStudy:
    """Maximise a workspace objective over a family's parameters.

    SciPy's seeded ``differential_evolution`` (reproducible), polished by a local
    search; each evaluation scores one design on every workspace point in one batched
    call. ``workers`` is passed to SciPy (an int for processes, or a map-like such as
    a Dask client's ``map`` wrapper) to spread the evaluations.

    Parameters
    ----------
    fam : Family
    workspace : array_like, shape (N, d)
        Points every design must serve (task positions for the built-in families).
    objective : str
        One of :data:`OBJECTIVES`.
    free : sequence of str, optional
        Parameters to optimise (default: all but ``fixed``).
    fixed : mapping, optional
        Values of the other parameters (default: their defaults).
    bounds : mapping of name to (low, high), optional
        Overrides the family's bounds.
    forbid_unstable, require_reachable : bool
        The constraints (an infeasible design scores ``-inf``).
    scan_points : int, optional
        Also scan the objective on a grid of this many values per free parameter (one
        or two free parameters): the figure, and the brute-force check.

    Returns
    -------
    DesignStudy
    """
    from scipy.optimize import differential_evolution

    check_choice(objective, tuple(OBJECTIVES), "objective")
    names, rest, b = _free(fam, free, fixed, bounds)
    ws = check_finite_array(workspace, "workspace")
    if ws.ndim != 2 or not len(ws):
        raise InputError(f"workspace must have shape (N, d) with N >= 1; got {ws.shape}")
    obj = _Objective(fam, names, rest, ws,
                     {"objective": objective, "forbid_unstable": forbid_unstable,
                      "require_reachable": require_reachable, "analyze_kwargs": analyze_kwargs,
                      "directions": directions})
    history: list[float] = []

    def recorded(x: FloatArray) -> float:
        v = obj(x)
        history.append(-v if v != _INFEASIBLE else -np.inf)
        return v

    fun = obj if workers != 1 else recorded
    out = differential_evolution(fun, b, maxiter=int(maxiter), popsize=int(popsize),
                                 seed=seed, polish=True, tol=1e-10, workers=workers,
                                 updating="deferred" if workers != 1 else "immediate")
    x = np.asarray(out.x, dtype=float)
    value = obj.score(x)
    axes = vals = None
    if scan_points is not None:
        if len(names) > 2:
            raise InputError("scan_points draws the objective over one or two parameters; "
                             f"this study has {len(names)} free ones")
        grid = {n: np.linspace(lo, hi, int(scan_points)) for n, (lo, hi) in zip(names, b,
                                                                                strict=True)}
        sc = scan(fam, ws, grid=grid, fixed=rest, objective=objective,
                  forbid_unstable=forbid_unstable, require_reachable=require_reachable,
                  analyze_kwargs=analyze_kwargs, directions=directions)
        axes, vals = sc.scan_axes, sc.scan_values
    best = dict(zip(names, x.tolist(), strict=True))
    hist = np.asarray(history if history else [value], dtype=float)
    return DesignStudy(fam.name, objective, names, x, float(value), {**rest, **best}, hist,
                       int(out.nfev), axes, vals)
