"""Workspace and design-space sweeps: batched, chunked, resumable, optionally on Dask.

A sweep evaluates manipulability indices at many points — poses of a workspace,
or parameters of a family of designs. The caller supplies a *builder* that turns
a chunk of points ``(c, d)`` into batched Jacobians ``(J_C, J_T, active)``; each
chunk is analysed in one batched call of :func:`manipulability.analyze` (never
a per-point Python loop over the analysis).

* **Resumable.** With ``store=DIR`` every finished chunk is written to
  ``DIR/chunk-NNNNNN.npz`` (atomically: written under a temporary name, then
  renamed) next to ``DIR/manifest.json``, which fingerprints the points and the
  settings. Running the same sweep again loads the finished chunks and computes
  only the missing ones, so an interrupted sweep loses no finished work; a store
  made by a *different* sweep is refused rather than mixed in.
* **Failures are results.** If a builder raises for a chunk (a pose that makes a
  leg length zero, a configuration that cannot be assembled), the chunk is
  retried point by point; the failing points get ``nan`` indices, ``failed =
  True`` and their error message.
* **Parallel.** ``scheduler="sync"`` (default) runs in-process;
  ``scheduler="dask"`` maps the chunks with ``dask.delayed`` on the current Dask
  scheduler, or on ``client`` (a ``distributed.Client``) when given. Dask is an
  optional dependency (``pip install 'manipulability[dask]'``).

:func:`synthesize` builds on it for the paper's future work, kinematic synthesis
from the ellipsoids: it optimises design parameters for the worst value of an
index over a workspace.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import check_choice, check_finite_array, check_positive, readonly_float
from .analysis import Analysis, analyze
from .errors import InputError, ManipulabilityError
from .system import System

FloatArray = NDArray[np.float64]

__all__ = ["INDICES", "MechanismBuilder", "SweepResult", "evaluate", "mechanism_builder",
           "synthesize"]

#: Index name → function of a batched :class:`Analysis` giving ``(c,)`` values.
INDICES: dict[str, Callable[[Analysis], NDArray[Any]]] = {
    "measure": lambda r: r.velocity_ellipsoid.measure,
    "condition_number": lambda r: r.velocity_ellipsoid.condition_number,
    "isotropy": lambda r: r.velocity_ellipsoid.isotropy,
    "min_length": lambda r: r.velocity_ellipsoid.min_length,
    "max_length": lambda r: r.velocity_ellipsoid.max_length,
    "n_unstable": lambda r: r.n_unstable,
    "n_degenerate": lambda r: r.n_degenerate,
    "is_singular": lambda r: r.is_singular,
    # how close the closest rank decision at the point was (see docs/theory.md)
    "rank_margin": lambda r: np.min(np.stack([np.asarray(d.margin, dtype=float)
                                              for d in r.decisions.values()]), axis=0),
}

Builder = Callable[[FloatArray], Any]


class _BuilderContractError(InputError):
    """The builder returned something of the wrong shape (a programming error: never
    retried point by point, never recorded as a failed point)."""


class _PointFailure(ManipulabilityError):
    """The builder could not give finite Jacobians at (some of) these points."""


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Indices at every point of a sweep.

    Attributes
    ----------
    points : ndarray, shape (N, d)
    values : dict of str to ndarray, shape (N,)
        One array per index (``nan`` at failed points).
    failed : ndarray of bool, shape (N,)
    errors : dict of int to str
        Error message of each failed point (by point index).
    computed_chunks, loaded_chunks : int
        How many chunks this call computed and how many it loaded from the store.
    """

    points: FloatArray
    values: dict[str, FloatArray]
    failed: NDArray[np.bool_]
    errors: dict[int, str]
    computed_chunks: int
    loaded_chunks: int

    def __getitem__(self, index: str) -> FloatArray:
        return self.values[index]

    def best(self, index: str, *, mode: str = "max") -> tuple[int, float]:
        """Point index and value of the best non-failed point for ``index``."""
        check_choice(mode, ("max", "min"), "mode")
        v = np.where(self.failed, np.nan, self.values[self._name(index)])
        if np.all(np.isnan(v)):
            raise InputError(f"every point failed or is nan for {index!r}")
        i = int(np.nanargmax(v) if mode == "max" else np.nanargmin(v))
        return i, float(v[i])

    def report(self) -> str:
        """Points, failures and each index's range (what ``print(result)`` shows)."""
        from .report import format_sweep

        return format_sweep(self)

    def __str__(self) -> str:
        return self.report()

    def _repr_html_(self) -> str:
        from .report import sweep_html

        return sweep_html(self)

    def _name(self, index: str) -> str:
        if index not in self.values:
            raise InputError(f"unknown index {index!r}; this sweep has: {', '.join(self.values)}")
        return index


def _check_indices(indices: Sequence[str]) -> tuple[str, ...]:
    out = tuple(indices)
    if not out:
        raise InputError("indices must name at least one index; got none")
    for name in out:
        check_choice(name, tuple(INDICES), "index")
    return out


def _fingerprint(points: FloatArray, indices: tuple[str, ...], chunk: int,
                 analyze_kwargs: dict[str, Any], tag: str) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(points).tobytes())
    h.update(repr((points.shape, indices, chunk, tag)).encode())
    for key in sorted(analyze_kwargs):          # values exactly, not their printed form
        value = analyze_kwargs[key]
        h.update(key.encode())
        if value is None or isinstance(value, (str, int, float)):
            h.update(repr(value).encode())
        else:
            arr = np.asarray(value)
            h.update(repr((arr.shape, str(arr.dtype))).encode())
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def _analyse_chunk(builder: Builder, pts: FloatArray, indices: tuple[str, ...],
                   analyze_kwargs: dict[str, Any]) -> dict[str, Any]:
    """Indices of one chunk; a failing builder is retried point by point.

    Only the *builder* may fail at a point (an exception, or non-finite Jacobians);
    an error of the analysis itself (bad ``analyze_kwargs``, bad ``active``) is the
    caller's mistake and is raised."""
    def run(p: FloatArray) -> tuple[dict[str, FloatArray], NDArray[np.bool_], dict[int, str]]:
        try:
            built = builder(p)
        except _BuilderContractError:
            raise
        except (ManipulabilityError, ValueError, np.linalg.LinAlgError) as exc:
            raise _PointFailure(f"{type(exc).__name__}: {exc}") from exc
        jc, jt, active = (built.J_C, built.J_T, built.active) if hasattr(built, "J_C") \
            else built
        jc, jt = np.asarray(jc, dtype=float), np.asarray(jt, dtype=float)
        if jc.ndim != 3 or jc.shape[0] != len(p) or jt.ndim != 3 or jt.shape[0] != len(p):
            raise _BuilderContractError(
                f"the builder must return J_C (c, k, n) and J_T (c, m, n) for a chunk of c = "
                f"{len(p)} points; got J_C {jc.shape} and J_T {jt.shape}")
        if not (np.all(np.isfinite(jc)) and np.all(np.isfinite(jt))):
            raise _PointFailure("the builder returned non-finite Jacobians")
        bad, msgs = _unassembled(built, len(p))
        res = analyze(jc, jt, active, **analyze_kwargs)
        vals = {name: np.array(INDICES[name](res), dtype=float) for name in indices}
        for v in vals.values():
            v[bad] = np.nan
        return vals, bad, msgs

    n = len(pts)
    try:
        vals, failed, errors = run(pts)
        return {"values": vals, "failed": failed, "errors": errors}
    except _PointFailure:
        pass
    vals = {name: np.full(n, np.nan) for name in indices}
    failed = np.zeros(n, dtype=bool)
    errors = {}
    for i in range(n):
        try:
            one, bad, msgs = run(pts[i:i + 1])
        except _PointFailure as exc:
            failed[i], errors[i] = True, str(exc)
            continue
        if bad[0]:
            failed[i], errors[i] = True, msgs[0]
            continue
        for name in indices:
            vals[name][i] = one[name][0]
    return {"values": vals, "failed": failed, "errors": errors}


def _unassembled(built: Any, count: int) -> tuple[NDArray[np.bool_], dict[int, str]]:
    """Points of a chunk where the builder's mechanism could not be assembled (a
    :class:`System` whose ``extras["converged"]`` is false there): results, recorded
    as failed points with their closure residual."""
    conv = getattr(built, "extras", {}).get("converged") if isinstance(built, System) else None
    if conv is None:
        return np.zeros(count, dtype=bool), {}
    bad = ~np.asarray(conv, dtype=bool).reshape(count)
    res = np.asarray(built.residual, dtype=float).reshape(count)
    tol = built.extras.get("tol", float("nan"))
    return bad, {int(i): f"unreachable: the mechanism cannot be assembled here (closure "
                         f"residual {res[i]:.3g} > tol {tol:.3g})" for i in np.flatnonzero(bad)}


def _chunk_job(builder: Builder, pts: FloatArray, names: tuple[str, ...],
               kwargs: dict[str, Any], path: Path | None) -> dict[str, Any]:
    """Analyse one chunk (and store it); a module-level function of the chunk's own
    points, so that a Dask task holds nothing but its chunk."""
    part = _analyse_chunk(builder, pts, names, kwargs)
    if path is not None:
        _save(path, part)
    return part


def _save(path: Path, part: dict[str, Any]) -> None:
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, failed=part["failed"], errors=json.dumps({str(k): v for k, v in
                                                             part["errors"].items()}),
             **{f"value_{k}": v for k, v in part["values"].items()})
    os.replace(tmp, path)


def _load(path: Path, indices: tuple[str, ...]) -> dict[str, Any]:
    with np.load(path) as data:
        return {"values": {k: np.array(data[f"value_{k}"]) for k in indices},
                "failed": np.array(data["failed"]),
                "errors": {int(k): v for k, v in json.loads(str(data["errors"])).items()}}


def evaluate(
    builder: Builder,
    points: ArrayLike,
    *,
    indices: Sequence[str] = ("measure", "condition_number", "min_length", "is_singular"),
    chunk: int = 1024,
    store: str | os.PathLike[str] | None = None,
    scheduler: str = "sync",
    client: Any = None,
    tag: str = "",
    analyze_kwargs: dict[str, Any] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SweepResult:
    """Evaluate manipulability indices at every point.

    Parameters
    ----------
    builder : callable
        ``builder(points_chunk)`` with ``points_chunk`` of shape ``(c, d)`` returns
        ``(J_C, J_T, active)`` batched over the chunk (``J_C`` ``(c, k, n)``,
        ``J_T`` ``(c, m, n)``), or an object with those attributes.
    points : array_like, shape (N, d)
        Configurations or design parameters.
    indices : sequence of str
        Names from :data:`INDICES`.
    chunk : int
        Points per batched analysis (and per stored file).
    store : path, optional
        Folder for the chunk files and the manifest (created if missing); makes
        the sweep resumable.
    scheduler : {"sync", "dask"}
    client : distributed.Client, optional
        With ``scheduler="dask"``, run on this cluster.
    tag : str
        Part of the store's fingerprint: name the builder, so that a store of a
        different mechanism is not taken for this one.
    analyze_kwargs : dict, optional
        Passed to :func:`manipulability.analyze` (weights, ``rtol``).
    progress : callable, optional
        ``progress(done_chunks, total_chunks)`` after each chunk (sync scheduler).

    Returns
    -------
    SweepResult
    """
    pts = check_finite_array(points, "points")
    if pts.ndim != 2:
        raise InputError(f"points must have shape (N, d); got shape {pts.shape}")
    names = _check_indices(indices)
    if int(chunk) < 1:
        raise InputError(f"chunk must be a positive integer; got {chunk}")
    chunk = int(chunk)
    check_choice(scheduler, ("sync", "dask"), "scheduler")
    kwargs = dict(analyze_kwargs or {})
    n = len(pts)
    starts = list(range(0, n, chunk))
    folder: Path | None = None
    if store is not None:
        folder = Path(store)
        folder.mkdir(parents=True, exist_ok=True)
        fp = _fingerprint(pts, names, chunk, kwargs, tag)
        manifest = folder / "manifest.json"
        meta = {"fingerprint": fp, "n_points": n, "chunk": chunk, "indices": list(names),
                "tag": tag, "format": 1}
        if manifest.exists():
            old = json.loads(manifest.read_text())
            if old.get("fingerprint") != fp:
                raise InputError(
                    f"store {str(folder)!r} holds a different sweep (other points, indices, "
                    "chunk size, settings or tag); use another folder or delete it")
        else:
            tmp = manifest.with_name("manifest.json.tmp")
            tmp.write_text(json.dumps(meta, indent=2))
            os.replace(tmp, manifest)

    parts: dict[int, dict[str, Any]] = {}
    todo: list[int] = []
    for s in starts:
        path = None if folder is None else folder / f"chunk-{s // chunk:06d}.npz"
        if path is not None and path.exists():
            parts[s] = _load(path, names)
        else:
            todo.append(s)
    loaded = len(parts)

    def path_of(s: int) -> Path | None:
        return None if folder is None else folder / f"chunk-{s // chunk:06d}.npz"

    if scheduler == "sync":
        for i, s in enumerate(todo):
            parts[s] = _chunk_job(builder, pts[s:s + chunk], names, kwargs, path_of(s))
            if progress is not None:
                progress(loaded + i + 1, len(starts))
    else:
        try:
            import dask
        except ImportError as exc:
            raise InputError("scheduler='dask' needs dask: pip install 'manipulability[dask]'") \
                from exc
        # each task carries its own chunk of points (a copy, not a view of the whole
        # array) and a reference to the one shared builder, never the whole points array
        shared = dask.delayed(builder, pure=True)
        tasks = [dask.delayed(_chunk_job, pure=True)(shared, np.array(pts[s:s + chunk]), names,
                                                     kwargs, path_of(s)) for s in todo]
        results = client.compute(tasks, sync=True) if client is not None else \
            dask.compute(*tasks)
        parts.update(dict(zip(todo, results, strict=True)))

    values = {name: np.concatenate([parts[s]["values"][name] for s in starts]) if starts
              else np.zeros(0) for name in names}
    failed = np.concatenate([parts[s]["failed"] for s in starts]) if starts \
        else np.zeros(0, dtype=bool)
    errors = {s + i: msg for s in starts for i, msg in parts[s]["errors"].items()}
    return SweepResult(pts, values, failed, errors, len(todo), loaded)


@dataclass(frozen=True, eq=False)
class MechanismBuilder:
    """A sweep builder for a general-builder mechanism: a chunk of points → the
    mechanism's :class:`System` at its assembled configurations, in one batched call.

    Build one with :func:`mechanism_builder`. Points where the mechanism cannot be
    assembled are marked (``extras["converged"]``) and become failed points of the
    sweep ("unreachable"), never errors that lose the chunk. Picklable, so it can
    be shipped to Dask workers.

    Attributes
    ----------
    mechanism : Mechanism
    over : {"active", "task", "q"}
        What a point is: the active coordinates (``n_a`` values, forward problem),
        the task components (one value per component of ``mechanism.task``, linear
        ones as world coordinates of the task point, angular ones as the world
        rotation vector of the task body; inverse problem), or every coordinate
        (already assembled configurations).
    q0 : ndarray, shape (n,)
        Initial guess (and, with ``over="task"``, the reference pose for the
        components the task does not impose).
    tol : float
        Closure tolerance of the assembly.
    max_iter : int
    """

    mechanism: Any
    over: str
    q0: FloatArray
    tol: float = 1e-10
    max_iter: int = 100

    @property
    def dim(self) -> int:
        """Number of values per point."""
        mech = self.mechanism
        return {"active": int(np.sum(mech.active_mask)), "task": len(mech.task.components),
                "q": int(mech.n)}[self.over]

    def __call__(self, points: FloatArray) -> System:
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != self.dim:
            what = {"active": "active coordinates", "task": "task components",
                    "q": "coordinates"}[self.over]
            raise _BuilderContractError(
                f"points of this sweep are {self.dim} {what} each (over={self.over!r}); got "
                f"shape {pts.shape}")
        mech = self.mechanism
        if self.over == "q":
            system = mech.jacobians(pts)
            conv = np.asarray(system.residual) <= self.tol
        else:
            if self.over == "active":
                asm = mech.assemble(self.q0, active_values=pts, tol=self.tol,
                                    max_iter=self.max_iter, strict=False)
            else:
                asm = mech.assemble_task(self.q0, **self._targets(pts), tol=self.tol,
                                         max_iter=self.max_iter, strict=False)
            system = mech.jacobians(asm.q)
            conv = np.asarray(asm.converged, dtype=bool).reshape(len(pts))
        return replace(system, extras={**system.extras, "converged": conv, "tol": self.tol})

    def _targets(self, pts: FloatArray) -> dict[str, FloatArray]:
        from .spatial import exp_rotation, log_rotation

        comps = tuple(self.mechanism.task.components)
        pos0, rot0 = self.mechanism.task_pose(self.q0)
        out: dict[str, FloatArray] = {}
        if any(c.startswith("v") for c in comps):
            pos = np.repeat(np.asarray(pos0)[None], len(pts), axis=0)
            for j, c in enumerate(comps):
                if c.startswith("v"):
                    pos[:, "xyz".index(c[1])] = pts[:, j]
            out["position"] = pos
        if any(c.startswith("w") for c in comps):
            phi = np.repeat(log_rotation(np.asarray(rot0))[None], len(pts), axis=0)
            for j, c in enumerate(comps):
                if c.startswith("w"):
                    phi[:, "xyz".index(c[1])] = pts[:, j]
            out["rotation"] = exp_rotation(phi)
        return out


def mechanism_builder(source: Any, *, over: str = "active", q0: ArrayLike | None = None,
                      tol: float = 1e-10, max_iter: int = 100) -> MechanismBuilder:
    """A sweep builder for a built-in model, a model file or a mechanism.

    Parameters
    ----------
    source : str, path or Mechanism
        A built-in model with a general-builder mechanism (``manip models``), a model
        file (``.toml``, ``.yaml``, ``.yml``), or a
        :class:`~manipulability.multibody.Mechanism`.
    over : {"active", "task", "q"}
        What the sweep's points are (see :class:`MechanismBuilder`).
    q0 : array_like, shape (n,), optional
        Initial guess; default the built-in model's configuration, else zeros.
    tol, max_iter
        Assembly tolerance and iteration cap.

    Returns
    -------
    MechanismBuilder

    Raises
    ------
    InputError
        An unknown model, a built-in model without a mechanism (a dedicated
        formulation: sweep it with its own builder), or bad settings.
    """
    from . import models
    from .multibody import Mechanism

    check_choice(over, ("active", "task", "q"), "over")
    guess: Any = None
    if isinstance(source, Mechanism):
        mech = source
    elif isinstance(source, (str, os.PathLike)) and str(source) in models.names():
        entry = models.entries()[str(source)]
        if entry.mechanism is None or entry.configuration is None:
            raise InputError(f"model {str(source)!r} is a dedicated formulation without a "
                             "general-builder mechanism; sweep it with its own builder "
                             "(docs/sweeps.md)")
        mech = entry.mechanism()
        guess = mech.assemble(entry.configuration()).q
    elif isinstance(source, (str, os.PathLike)):
        from .modelfile import load_model

        mech = load_model(source)
    else:
        raise InputError(f"source must be a built-in model name, a model file or a "
                         f"Mechanism; got {type(source).__name__}")
    if q0 is not None:
        guess = mech.check_q(q0, "q0")
    elif guess is None:
        guess = np.zeros(int(mech.n))
    return MechanismBuilder(mech, over, readonly_float(guess), check_positive(tol, "tol"),
                            int(check_positive(max_iter, "max_iter", integer=True)))


def synthesize(
    design_builder: Callable[[FloatArray], Builder],
    bounds: Sequence[tuple[float, float]],
    workspace: ArrayLike,
    *,
    index: str = "isotropy",
    worst: str = "min",
    maxiter: int = 30,
    popsize: int = 12,
    seed: int = 0,
    analyze_kwargs: dict[str, Any] | None = None,
) -> tuple[FloatArray, float, Any]:
    """Kinematic synthesis from the ellipsoids (the paper's future work): the design
    parameters that maximise the *worst* value of ``index`` over ``workspace``.

    ``design_builder(params)`` returns a builder for :func:`evaluate` (poses →
    Jacobians) of the design ``params``. A design with a failing or singular point
    in the workspace scores ``-inf``. The optimiser is SciPy's
    ``differential_evolution`` (seeded, reproducible), polished by L-BFGS-B.

    Parameters
    ----------
    bounds : sequence of (low, high)
        One pair per design parameter, low before high.
    workspace : array_like, shape (N, d)
        Poses every design must serve.
    index : str
        An index of :data:`INDICES` where larger is better (``isotropy``,
        ``min_length``, ``measure``).
    worst : {"min"}
        The aggregate over the workspace (the worst case).

    Returns
    -------
    (params, score, scipy OptimizeResult)
    """
    from scipy.optimize import differential_evolution

    if index in ("condition_number", "n_unstable", "n_degenerate", "is_singular", "rank_margin"):
        raise InputError(f"index {index!r} is smaller-is-better or discrete; synthesize "
                         "maximises the worst value of isotropy, min_length, max_length or measure")
    _check_indices([index])
    check_choice(worst, ("min",), "worst")
    b: list[tuple[float, float]] = []
    for i, pair in enumerate(bounds):
        try:
            lo, hi = (float(x) for x in pair)
        except (TypeError, ValueError):
            raise InputError(f"bounds[{i}] must be a pair (low, high) of numbers; got {pair!r}") \
                from None
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise InputError(f"bounds[{i}] must be (low, high) with low < high; got {(lo, hi)}")
        b.append((lo, hi))
    if not b:
        raise InputError("bounds must give at least one design parameter; got none")
    ws = check_finite_array(workspace, "workspace")
    if ws.ndim != 2 or not len(ws):
        raise InputError(f"workspace must have shape (N, d) with N >= 1; got shape {ws.shape}")

    def score(params: FloatArray) -> float:
        try:
            build = design_builder(np.asarray(params))
        except ManipulabilityError:   # the design itself cannot be built
            return -np.inf
        r = evaluate(build, ws, indices=(index, "is_singular"), chunk=len(ws),
                     analyze_kwargs=analyze_kwargs)
        if np.any(r.failed) or np.any(r["is_singular"] > 0):
            return -np.inf
        return float(np.min(r[index]))

    def objective(p: FloatArray) -> float:
        v = score(p)
        return -v if np.isfinite(v) else _INFEASIBLE

    out = differential_evolution(objective, b, maxiter=maxiter, popsize=popsize, seed=seed,
                                 polish=True, tol=1e-8)
    best = score(np.asarray(out.x))
    return np.asarray(out.x), best, out


#: Objective value of an infeasible design (finite, so the optimiser stays numeric).
_INFEASIBLE = 1e12
