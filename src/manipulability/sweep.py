"""Workspace and design-space sweeps: batched, chunked, resumable, optionally on Dask.

A sweep evaluates manipulability indices at many points — poses of a workspace,
or parameters of a family of designs. The caller supplies a *builder* that turns
a chunk of points ``(c, d)`` into batched Jacobians ``(J_C, J_T, active)``; each
chunk is analysed in one batched call of :func:`manipulability.analyze` (never
a per-point Python loop over the analysis).

* **Resumable.** With ``store=DIR`` every finished chunk is written to
  ``DIR/chunk-NNNNNN.npz`` (atomically: written under a temporary name unique to
  the process, then renamed) next to ``DIR/manifest.json``, which fingerprints the
  points and the settings. Running the same sweep again loads the finished chunks
  and computes only the missing ones, so an interrupted sweep loses no finished
  work; a store made by a *different* sweep is refused rather than mixed in.
* **Not fooled.** Each chunk carries its own fingerprint (the sweep's, its index,
  its point range) and a checksum of its content; a damaged, foreign, copied or
  mis-sized chunk is reported in ``SweepResult.repairs`` and recomputed, a damaged
  manifest is rebuilt, and a failed write (a full disk) is one
  :class:`~manipulability.errors.StoreError` (docs/sweeps.md, "Store integrity").
* **Failures are results.** If a builder raises for a chunk (a pose that makes a
  leg length zero, a configuration that cannot be assembled), the chunk is
  retried point by point; the failing points get ``nan`` indices, ``failed =
  True`` and their error message.
* **Parallel.** ``scheduler="sync"`` (default) runs in-process;
  ``scheduler="dask"`` maps the chunks on the current Dask scheduler, or on
  ``client`` (a ``distributed.Client``) when given, in tasks of several chunks sized
  from the measured time per chunk, a few tasks in flight at a time, the builder
  scattered once; the values are the sync scheduler's, bit for bit.
  :func:`local_cluster` starts worker processes suited to it. Dask is an optional
  dependency (``pip install 'manipulability[dask]'``).

:func:`synthesize` builds on it for the paper's future work, kinematic synthesis
from the ellipsoids: it optimises design parameters for the worst value of an
index over a workspace.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import logging
import os
import time
import zipfile
import zlib
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.lib import format as npformat
from numpy.typing import ArrayLike, NDArray

from ._files import atomic_write
from ._validation import check_choice, check_finite_array, check_positive, readonly_float
from .analysis import Analysis, analyze
from .errors import InputError, ManipulabilityError, StoreError
from .system import System

FloatArray = NDArray[np.float64]

__all__ = ["INDICES", "MechanismBuilder", "SweepResult", "evaluate", "local_cluster",
           "mechanism_builder", "synthesize"]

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
    repairs : tuple of str
        What the store needed (also logged as warnings of the
        ``manipulability.sweep`` logger): chunk files that were damaged, truncated,
        another sweep's, copies of another chunk or of the wrong size, each
        recomputed; a manifest that was missing or damaged and was rebuilt. Empty
        for a sound store.
    """

    points: FloatArray
    values: dict[str, FloatArray]
    failed: NDArray[np.bool_]
    errors: dict[int, str]
    computed_chunks: int
    loaded_chunks: int
    repairs: tuple[str, ...] = ()

    def __getitem__(self, index: str) -> FloatArray:
        return self.values[self._name(index)]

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
    if isinstance(indices, str) or not isinstance(indices, Iterable):
        raise InputError(f"indices must be a sequence of index names (e.g. ('measure',)); got "
                         f"{indices!r:.60}")
    out = tuple(indices)
    if not out:
        raise InputError("indices must name at least one index; got none")
    for name in out:
        check_choice(name, tuple(INDICES), "index")
    return out


def _check_chunk(chunk: Any) -> int:
    """Points per chunk: a positive whole number (not a bool, a string or a float)."""
    if isinstance(chunk, (bool, np.bool_)) or not isinstance(chunk, (int, np.integer)) \
            or int(chunk) < 1:
        raise InputError(f"chunk must be a positive integer; got {chunk!r:.60}")
    return int(chunk)


def _check_analyze_kwargs(analyze_kwargs: Any) -> dict[str, Any]:
    """``analyze_kwargs`` as a dict of :func:`manipulability.analyze`'s keyword arguments."""
    if analyze_kwargs is None:
        return {}
    if not isinstance(analyze_kwargs, Mapping):
        raise InputError(f"analyze_kwargs must be a dict of keyword arguments of analyze(); "
                         f"got {type(analyze_kwargs).__name__}")
    allowed = [k for k, p in inspect.signature(analyze).parameters.items()
               if p.kind is inspect.Parameter.KEYWORD_ONLY]
    for key in analyze_kwargs:
        check_choice(key, allowed, "analyze() keyword")
    return dict(analyze_kwargs)


def _check_store(store: Any, tag: Any) -> None:
    if not isinstance(store, (str, os.PathLike)):
        raise InputError(f"store must be a folder path; got {type(store).__name__}")
    if not isinstance(tag, str):
        raise InputError(f"tag must be a string; got {type(tag).__name__}")


def _unpack_built(built: Any) -> tuple[FloatArray, FloatArray, Any]:
    """``(J_C, J_T, active)`` from what a builder returned, as real float arrays."""
    if hasattr(built, "J_C"):
        jc, jt, active = built.J_C, built.J_T, built.active
    elif isinstance(built, (tuple, list)) and len(built) == 3:
        jc, jt, active = built
    else:
        raise _BuilderContractError(f"the builder must return (J_C, J_T, active) or a System; "
                                    f"got {type(built).__name__}")
    out = []
    for name, x in (("J_C", jc), ("J_T", jt)):
        try:
            out.append(check_finite_array(x, name))
        except InputError as exc:
            if "finite" in str(exc):
                out.append(np.asarray(x, dtype=float))    # non-finite: a failed point
            else:
                raise _BuilderContractError(f"the builder returned {exc}") from None
    return out[0], out[1], active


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
        if isinstance(built, System) and built.blocks is not None:
            # the block form: analysed as it is, J_C never formed (System.analyze)
            if built.batch_shape != (len(p),):
                raise _BuilderContractError(
                    f"the builder must return a System of batch ({len(p)},) for a chunk of "
                    f"{len(p)} points; got batch {built.batch_shape}")
            if not (all(np.all(np.isfinite(c.values)) for c in built.blocks.classes)
                    and np.all(np.isfinite(built.blocks.free)) and np.all(np.isfinite(built.J_T))):
                raise _PointFailure("the builder returned non-finite Jacobians")
            bad, msgs = _unassembled(built, len(p))
            res = built.analyze(**analyze_kwargs)
        else:
            jc, jt, active = _unpack_built(built)
            if jc.ndim != 3 or jc.shape[0] != len(p) or jt.ndim != 3 or jt.shape[0] != len(p):
                raise _BuilderContractError(
                    f"the builder must return J_C (c, k, n) and J_T (c, m, n) for a chunk of "
                    f"c = {len(p)} points; got J_C {jc.shape} and J_T {jt.shape}")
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
               kwargs: dict[str, Any], save: dict[str, Any] | None) -> dict[str, Any]:
    """Analyse one chunk (and store it, ``save`` holding the path and the chunk's
    fingerprint fields); a module-level function of the chunk's own points, so that a
    Dask task holds nothing but its chunk."""
    part = _analyse_chunk(builder, pts, names, kwargs)
    if save is not None:
        save = dict(save)
        _save(save.pop("path"), part, **save)
    return part


# ---------------------------------------------------------------------- on Dask
#: Seconds of work a Dask task aims at: long against the scheduler's overhead per task
#: (about a millisecond on ``distributed``), short enough for the workers to finish
#: together.
TASK_SECONDS = 0.5
#: Most points in one Dask task: its points go to the worker and its results come back
#: (a worker holds those, plus the analysis of one chunk at a time).
TASK_POINTS = 2**18
#: Tasks in flight per worker thread: one running and one queued behind it, so that a
#: worker never waits for the scheduler between two tasks.
_IN_FLIGHT = 2


def _group_job(builder: Builder, chunks: tuple[FloatArray, ...], names: tuple[str, ...],
               kwargs: dict[str, Any], saves: list[dict[str, Any] | None],
               ) -> tuple[list[dict[str, Any]], float]:
    """Consecutive chunks in one Dask task, analysed (and stored) one after the other
    exactly as the sync scheduler does them; their parts and the seconds they took."""
    t0 = time.perf_counter()
    out = [_chunk_job(builder, pts, names, kwargs, save)
           for pts, save in zip(chunks, saves, strict=True)]
    return out, time.perf_counter() - t0


class _DaskRun:
    """The chunks still to compute, mapped on Dask in tasks of consecutive chunks.

    * **Task size.** The first tasks hold one chunk each and measure the seconds per
      chunk; every later task holds as many chunks as take about :data:`TASK_SECONDS`,
      at most :data:`TASK_POINTS` points, and at most ``1 / (2 × workers)`` of the chunks
      not yet submitted, so that the last tasks are short and the workers finish
      together. A chunk stays the unit of analysis and of storage: the values are
      those of the sync scheduler, bit for bit, whatever the grouping.
    * **Bounded waves.** At most two tasks per worker thread are submitted at a time,
      the next ones as tasks finish: never the whole sweep's graph at once.
    * **The builder travels once.** On ``distributed`` it is scattered to every worker
      before the first task; a task carries its own chunks' points only.
    """

    def __init__(self, builder: Builder, pts: FloatArray, todo: list[int], chunk: int,
                 names: tuple[str, ...], kwargs: dict[str, Any],
                 path_of: Callable[[int], dict[str, Any] | None], client: Any) -> None:
        try:
            import dask
        except ImportError as exc:
            raise InputError("scheduler='dask' needs dask: pip install 'manipulability[dask]'") \
                from exc
        if client is None:      # the current scheduler may be a distributed Client
            owner = getattr(dask.base.get_scheduler(), "__self__", None)
            if owner is not None and hasattr(owner, "scatter") and hasattr(owner, "submit"):
                client = owner
        self.builder, self.pts, self.chunk = builder, pts, chunk
        self.names, self.kwargs, self.path_of, self.client = names, kwargs, path_of, client
        self.queue = deque(todo)
        self.workers = 1
        self.seconds = 0.0      # computed by the finished tasks, over ...
        self.chunks_done = 0    # ... this many chunks

    def size(self) -> int:
        """Chunks in the next task."""
        if not self.chunks_done:
            return 1
        by_tail = -(-len(self.queue) // (_IN_FLIGHT * self.workers))
        by_points = TASK_POINTS // self.chunk
        per_chunk = self.seconds / self.chunks_done
        by_time = int(TASK_SECONDS / per_chunk) if per_chunk > 0 else by_points
        return max(1, min(by_time, by_tail, by_points))

    def _take(self) -> tuple[list[int], tuple[FloatArray, ...], list[dict[str, Any] | None]]:
        starts = [self.queue.popleft() for _ in range(min(self.size(), len(self.queue)))]
        # each task carries copies of its own chunks, never a view of the whole array
        chunks = tuple(np.array(self.pts[s:s + self.chunk]) for s in starts)
        return starts, chunks, [self.path_of(s) for s in starts]

    def _record(self, count: int, seconds: float) -> None:
        self.chunks_done += count
        self.seconds += max(float(seconds), 0.0)

    def run(self) -> Iterator[tuple[int, dict[str, Any]]]:
        """``(start, part)`` of every chunk, as the tasks finish."""
        if self.client is not None:
            yield from self._distributed()
        else:
            yield from self._local()

    def _distributed(self) -> Iterator[tuple[int, dict[str, Any]]]:
        from distributed import as_completed

        client = self.client
        self.workers = max(1, sum(client.nthreads().values()))
        [shared] = client.scatter([self.builder], broadcast=True, hash=False)
        pending = as_completed()
        owners: dict[Any, tuple[Any, list[int]]] = {}

        def fill() -> None:
            while self.queue and pending.count() < _IN_FLIGHT * self.workers:
                starts, chunks, saves = self._take()
                fut = client.submit(_group_job, shared, chunks, self.names, self.kwargs,
                                    saves, pure=False)
                owners[fut.key] = (fut, starts)
                pending.add(fut)

        try:
            fill()
            for fut in pending:
                parts, seconds = fut.result()
                _, starts = owners.pop(fut.key)
                self._record(len(starts), seconds)
                yield from zip(starts, parts, strict=True)
                fill()
        finally:
            if owners:                       # an error: the rest is not wanted
                client.cancel([f for f, _ in owners.values()])

    def _local(self) -> Iterator[tuple[int, dict[str, Any]]]:
        import dask

        self.workers = max(1, int(dask.config.get("num_workers", None) or os.cpu_count() or 1))
        shared = dask.delayed(self.builder, pure=True)
        while self.queue:
            wave = [self._take() for _ in range(min(_IN_FLIGHT * self.workers, len(self.queue)))
                    if self.queue]
            tasks = [dask.delayed(_group_job, pure=False)(shared, chunks, self.names,
                                                          self.kwargs, saves)
                     for _, chunks, saves in wave]
            for (starts, _, _), (parts, seconds) in zip(wave, dask.compute(*tasks),
                                                        strict=True):
                self._record(len(starts), seconds)
                yield from zip(starts, parts, strict=True)


def local_cluster(n_workers: int, **cluster_kwargs: Any) -> Any:
    """A local Dask cluster for sweeps: ``n_workers`` worker processes of one thread each.

    Use it as ``with local_cluster(2) as cluster, distributed.Client(cluster) as
    client: evaluate(..., scheduler="dask", client=client)`` (``manip sweep
    --local-cluster N`` does).

    * **Processes**, one thread each: numpy releases the GIL only in parts of the
      analysis, so threads of one process do not add up; the workers' BLAS and
      OpenMP pools are one thread each (Dask's default), so they do not oversubscribe
      the cores.
    * **Without** Dask's ``MALLOC_TRIM_THRESHOLD_=65536`` in the workers' environment:
      setting it fixes glibc's mmap threshold at 128 KiB, so every temporary array of a
      chunk's analysis (megabytes) is mapped, zero-filled and unmapped again; that made
      each worker 1.3 to 1.7 times slower per point than one plain process. A worker's
      memory stays bounded by the chunk either way.

    Parameters
    ----------
    n_workers : int
        Worker processes (at most the cores the sweep may use).
    **cluster_kwargs
        Passed to ``distributed.LocalCluster`` (``memory_limit``, ``dashboard_address``:
        none by default, so that two clusters never compete for port 8787).

    Returns
    -------
    distributed.LocalCluster

    Raises
    ------
    InputError
        If ``n_workers`` is not a positive integer, or distributed is not installed.
    """
    if isinstance(n_workers, (bool, np.bool_)) or not isinstance(n_workers, (int, np.integer)) \
            or int(n_workers) < 1:
        raise InputError(f"n_workers must be a positive integer; got {n_workers!r:.60}")
    try:
        import dask
        from distributed import LocalCluster
    except ImportError as exc:
        raise InputError("local_cluster needs dask distributed: pip install "
                         "'manipulability[dask]'") from exc
    options: dict[str, Any] = {"threads_per_worker": 1, "processes": True,
                               "dashboard_address": None, **cluster_kwargs}
    if options["dashboard_address"] is None:    # no dashboard; the scheduler's HTTP
        options["scheduler_kwargs"] = {             # endpoints on a free port, not 8787
            "dashboard_address": ":0", **(options.get("scheduler_kwargs") or {})}
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        return LocalCluster(n_workers=int(n_workers), **options)


# ---------------------------------------------------------------------- the store
#: Version of the chunk files and manifest written by :func:`evaluate` (1: chunks
#: without their own fingerprint, which are recomputed when found).
STORE_FORMAT = 2
#: Members of a chunk file besides the ``value_<index>`` arrays.
_CHUNK_MEMBERS = ("meta", "failed", "errors")
#: Largest chunk file read (bytes) beyond what its points need: the errors' text.
_CHUNK_SLACK = 64 * 2**20

_log = logging.getLogger("manipulability.sweep")


class _DamagedChunk(Exception):
    """A chunk file that cannot be used (the reason is the message)."""


def _chunk_name(index: int) -> str:
    return f"chunk-{index:06d}.npz"


def _content_checksum(failed: NDArray[np.bool_], errors: str,
                      values: dict[str, FloatArray]) -> str:
    """SHA-256 of a chunk's content: every array's name, dtype, shape and bytes."""
    h = hashlib.sha256()
    items: list[tuple[str, NDArray[Any]]] = [("failed", np.asarray(failed, dtype=bool)),
                                             ("errors", np.frombuffer(errors.encode(), np.uint8))]
    items += [(f"value_{k}", np.asarray(values[k], dtype=np.float64)) for k in sorted(values)]
    for name, arr in items:
        h.update(repr((name, arr.dtype.str, arr.shape)).encode())
        h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def _save(path: Path, part: dict[str, Any], *, sweep: str, index: int, start: int,
          stop: int) -> None:
    """Write one chunk atomically, with its own fingerprint: the sweep's fingerprint,
    its chunk index, its point range and a checksum of its content.

    The temporary file's name is unique to the process and call, so concurrent
    writers never collide; a failed write (a full disk) leaves no temporary file and
    raises :class:`StoreError`."""
    errors = json.dumps({str(k): v for k, v in part["errors"].items()})
    values = {k: np.asarray(v, dtype=np.float64) for k, v in part["values"].items()}
    failed = np.asarray(part["failed"], dtype=bool)
    meta = {"format": STORE_FORMAT, "sweep": sweep, "chunk": index, "start": start,
            "stop": stop, "indices": sorted(values),
            "checksum": _content_checksum(failed, errors, values)}

    arrays: dict[str, Any] = {"meta": json.dumps(meta), "failed": failed, "errors": errors,
                              **{f"value_{k}": v for k, v in values.items()}}

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)

    try:
        atomic_write(path, write)
    except OSError as exc:
        raise StoreError(f"cannot write {path.name} in store {str(path.parent)!r}: "
                         f"{exc.strerror or exc}; the finished chunks are kept, run the "
                         "sweep again to resume") from None


def _read_member(zf: zipfile.ZipFile, name: str, shape: tuple[int, ...],
                 kinds: str) -> NDArray[Any]:
    """One ``.npy`` member, its header checked before anything is allocated."""
    try:
        info = zf.getinfo(f"{name}.npy")
    except KeyError:
        raise _DamagedChunk(f"has no {name!r} entry") from None
    with zf.open(info) as f:
        version = npformat.read_magic(f)
        if version == (1, 0):
            got_shape, _, dtype = npformat.read_array_header_1_0(f)
        elif version == (2, 0):
            got_shape, _, dtype = npformat.read_array_header_2_0(f)
        else:
            raise _DamagedChunk(f"entry {name!r} has .npy format {version}")
    if dtype.kind not in kinds or dtype.hasobject:
        raise _DamagedChunk(f"entry {name!r} has dtype {dtype}")
    if got_shape != shape:
        raise _DamagedChunk(f"entry {name!r} has shape {got_shape}, expected {shape}")
    with zf.open(info) as f:
        return np.asarray(npformat.read_array(f, allow_pickle=False))


def _load(path: Path, indices: tuple[str, ...], *, sweep: str, index: int, start: int,
          stop: int) -> dict[str, Any]:
    """A chunk of this sweep, or :class:`_DamagedChunk` saying why it cannot be used:
    unreadable (truncated, bytes changed), another sweep's, another chunk's (a copy),
    the wrong number of points, or a content checksum that does not match."""
    count = stop - start
    try:
        size = path.stat().st_size
        if size > _CHUNK_SLACK + 64 * count * (len(indices) + 2):
            raise _DamagedChunk(f"is {size:,} bytes, far more than a chunk of {count} points")
        with zipfile.ZipFile(path) as zf:
            meta = json.loads(str(_read_member(zf, "meta", (), "U")[()]))
            if not isinstance(meta, dict):
                raise _DamagedChunk("has no fingerprint")
            if meta.get("sweep") != sweep:
                raise _DamagedChunk("belongs to another sweep (its fingerprint differs)")
            if meta.get("chunk") != index:
                raise _DamagedChunk(f"is the file of chunk {meta.get('chunk')!r} (a copy?)")
            if (meta.get("start"), meta.get("stop")) != (start, stop):
                raise _DamagedChunk(f"holds points {meta.get('start')!r}..{meta.get('stop')!r}, "
                                    f"expected {start}..{stop}")
            if not set(indices) <= set(meta.get("indices", ())):
                raise _DamagedChunk("lacks some of the indices")
            failed = _read_member(zf, "failed", (count,), "b")
            errors = str(_read_member(zf, "errors", (), "U")[()])
            values = {k: _read_member(zf, f"value_{k}", (count,), "f") for k in indices}
            stored = {k: _read_member(zf, f"value_{k}", (count,), "f")
                      for k in meta.get("indices", ()) if k not in values}
    except _DamagedChunk:
        raise
    except (OSError, EOFError, ValueError, KeyError, TypeError, zipfile.BadZipFile,
            zlib.error, UnicodeDecodeError, MemoryError) as exc:
        raise _DamagedChunk(f"is damaged or truncated ({type(exc).__name__}: "
                            f"{' '.join(str(exc).split())[:120]})") from None
    if meta.get("checksum") != _content_checksum(failed, errors, {**values, **stored}):
        raise _DamagedChunk("does not match its checksum (its bytes changed)")
    try:
        errs = {int(k): str(v) for k, v in json.loads(errors).items()}
    except (ValueError, AttributeError, TypeError):  # pragma: no cover - checksummed
        raise _DamagedChunk("has unreadable error messages") from None
    return {"values": {k: np.array(v, dtype=np.float64) for k, v in values.items()},
            "failed": np.array(failed, dtype=bool), "errors": errs}


def _chunk_fingerprints(folder: Path) -> set[str]:
    """The sweep fingerprints the chunk files in ``folder`` say they belong to."""
    out: set[str] = set()
    for path in sorted(folder.glob("chunk-*.npz")):
        try:
            with zipfile.ZipFile(path) as zf:
                meta = json.loads(str(_read_member(zf, "meta", (), "U")[()]))
            if isinstance(meta, dict) and isinstance(meta.get("sweep"), str):
                out.add(meta["sweep"])
        except Exception:  # a damaged chunk says nothing; it is recomputed later
            continue
    return out


def _open_store(store: str | os.PathLike[str], meta: dict[str, Any]) -> tuple[Path, list[str]]:
    """The store folder, its manifest checked (or written, or rebuilt); the notes say
    what had to be repaired."""
    folder = Path(store)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"store {str(folder)!r} is a file, not a folder; give a folder "
                         "(created if missing)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise StoreError(f"cannot create store {str(folder)!r}: {exc.strerror or exc}") \
            from None
    manifest = folder / "manifest.json"
    notes: list[str] = []
    fp = meta["fingerprint"]
    old: Any = None
    problem = ""
    try:
        text = manifest.read_text(encoding="utf-8") if manifest.exists() else None
    except (OSError, UnicodeDecodeError) as exc:
        text, problem = "", f"cannot be read ({getattr(exc, 'strerror', None) or exc})"
    if text is not None and not problem:
        try:
            old = json.loads(text)
        except ValueError:
            problem = "is empty" if not text.strip() else "is not valid JSON (truncated?)"
        if not problem and not (isinstance(old, dict) and isinstance(old.get("fingerprint"),
                                                                     str)):
            problem = "is not a sweep manifest (no fingerprint)"
    if isinstance(old, dict) and not problem:
        if old["fingerprint"] != fp:
            raise InputError(
                f"store {str(folder)!r} holds a different sweep (other points, indices, "
                "chunk size, settings or tag); use another folder or delete it")
        if old == meta:
            return folder, notes
    elif text is not None:
        others = _chunk_fingerprints(folder) - {fp}
        if others:
            raise InputError(f"store {str(folder)!r}: manifest.json {problem}, and the store's "
                             "chunks belong to a different sweep; use another folder or "
                             "delete it")
        notes.append(f"manifest.json {problem}: rebuilt (every chunk is checked against its "
                     "own fingerprint)")
    elif any(folder.glob("chunk-*.npz")):
        notes.append("manifest.json was missing: written anew (every chunk is checked "
                     "against its own fingerprint)")

    def write(tmp: Path) -> None:
        tmp.write_text(json.dumps(meta, indent=2), encoding="utf-8")

    try:
        atomic_write(manifest, write)
    except OSError as exc:
        raise StoreError(f"cannot write manifest.json in store {str(folder)!r}: "
                         f"{exc.strerror or exc}") from None
    return folder, notes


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
        Points per batched analysis (and per stored file). With
        ``scheduler="dask"`` a task holds several chunks (about
        :data:`TASK_SECONDS` of work each); give at least ``4 × workers`` chunks so
        that the workers share the work evenly.
    store : path, optional
        Folder for the chunk files and the manifest (created if missing); makes
        the sweep resumable.
    scheduler : {"sync", "dask"}
    client : distributed.Client, optional
        With ``scheduler="dask"``, run on this cluster (default: the current Dask
        scheduler, a ``distributed.Client`` if one is the default).
    tag : str
        Part of the store's fingerprint: name the builder, so that a store of a
        different mechanism is not taken for this one.
    analyze_kwargs : dict, optional
        Passed to :func:`manipulability.analyze` (weights, ``rtol``).
    progress : callable, optional
        ``progress(done_chunks, total_chunks)`` after each chunk (with
        ``scheduler="dask"``, for the chunks of each task as it finishes).

    Returns
    -------
    SweepResult
    """
    pts = check_finite_array(points, "points")
    if pts.ndim != 2:
        raise InputError(f"points must have shape (N, d); got shape {pts.shape}")
    names = _check_indices(indices)
    chunk = _check_chunk(chunk)
    check_choice(scheduler, ("sync", "dask"), "scheduler")
    kwargs = _check_analyze_kwargs(analyze_kwargs)
    n = len(pts)
    starts = list(range(0, n, chunk))
    folder: Path | None = None
    fp = ""
    repairs: list[str] = []
    if store is not None:
        _check_store(store, tag)
        fp = _fingerprint(pts, names, chunk, kwargs, tag)
        meta = {"fingerprint": fp, "n_points": n, "chunk": chunk, "indices": list(names),
                "tag": tag, "format": STORE_FORMAT}
        folder, repairs = _open_store(store, meta)

    parts: dict[int, dict[str, Any]] = {}
    todo: list[int] = []
    for s in starts:
        path = None if folder is None else folder / _chunk_name(s // chunk)
        if path is not None and path.exists():
            try:
                parts[s] = _load(path, names, sweep=fp, index=s // chunk, start=s,
                                 stop=min(s + chunk, n))
            except _DamagedChunk as exc:
                repairs.append(f"{path.name} {exc}: recomputed")
                todo.append(s)
        else:
            todo.append(s)
    loaded = len(parts)
    for note in repairs:
        _log.warning("sweep store %s: %s", folder, note)

    def path_of(s: int) -> dict[str, Any] | None:
        if folder is None:
            return None
        return {"path": folder / _chunk_name(s // chunk), "sweep": fp, "index": s // chunk,
                "start": s, "stop": min(s + chunk, n)}

    if scheduler == "sync":
        for i, s in enumerate(todo):
            parts[s] = _chunk_job(builder, pts[s:s + chunk], names, kwargs, path_of(s))
            if progress is not None:
                progress(loaded + i + 1, len(starts))
    elif todo:
        groups = _DaskRun(builder, pts, todo, chunk, names, kwargs, path_of, client)
        for s, part in groups.run():
            parts[s] = part
            if progress is not None:
                progress(len(parts), len(starts))

    values = {name: np.concatenate([parts[s]["values"][name] for s in starts]) if starts
              else np.zeros(0) for name in names}
    failed = np.concatenate([parts[s]["failed"] for s in starts]) if starts \
        else np.zeros(0, dtype=bool)
    errors = {s + i: msg for s in starts for i, msg in parts[s]["errors"].items()}
    return SweepResult(pts, values, failed, errors, len(todo), loaded, tuple(repairs))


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
    maxiter = int(check_positive(maxiter, "maxiter", integer=True))
    popsize = int(check_positive(popsize, "popsize", integer=True))
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise InputError(f"seed must be an integer; got {seed!r:.60}")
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
