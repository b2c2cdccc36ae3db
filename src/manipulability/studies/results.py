"""Sweeps of built-in models and model files, their stores and their tables.

:func:`run_sweep` runs :func:`manipulability.sweep.evaluate` on the points of a
:class:`SweepSpec` (a grid, or a random / Sobol sample of ranges of task
components or active values) and returns a :class:`StudyResult`: the indices with
the grid's axes, readable as an xarray ``Dataset`` (grid axes as coordinates), a
pandas ``DataFrame``, or written as CSV, Parquet or a Zarr group. With a store
folder the sweep is resumable (the chunks and manifest of ``sweep.evaluate``), and
the spec is kept beside them (``study.json``, ``points.npy``) so that
:func:`open_study` reads a finished store back without the command that made it.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validation import check_choice
from ..errors import InputError
from ..sweep import evaluate, mechanism_builder
from .source import point_labels, reference_point

FloatArray = NDArray[np.float64]

__all__ = ["StudyResult", "SweepSpec", "open_study", "run_sweep"]


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep covers.

    Attributes
    ----------
    model : str
        A built-in model name or a model file.
    over : {"task", "active"}
    axes : dict of str to tuple
        Per point component: ``(low, high, n)`` for a grid axis, ``(low, high)`` for a
        sampled range, ``(value,)`` for a fixed value; components not named stay at
        the reference pose.
    sampling : {"grid", "random", "sobol"}
    n : int
        Number of sampled points (random, Sobol).
    seed : int
    q0 : tuple of float, optional
    """

    model: str
    over: str = "task"
    axes: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    sampling: str = "grid"
    n: int = 0
    seed: int = 0
    q0: tuple[float, ...] | None = None

    def builder(self) -> Any:
        return mechanism_builder(self.model, over=self.over,
                                 q0=None if self.q0 is None else np.asarray(self.q0))

    @property
    def tag(self) -> str:
        return f"manip-sweep|{Path(self.model).name}|{self.over}"

    def to_dict(self) -> dict[str, Any]:
        return {"model": self.model, "over": self.over, "sampling": self.sampling,
                "axes": {k: list(v) for k, v in self.axes.items()}, "n": self.n,
                "seed": self.seed, "q0": None if self.q0 is None else list(self.q0)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SweepSpec:
        return cls(d["model"], d["over"], {k: tuple(v) for k, v in d["axes"].items()},
                   d["sampling"], int(d["n"]), int(d["seed"]),
                   None if d.get("q0") is None else tuple(d["q0"]))

    def points(self, builder: Any) -> tuple[FloatArray, tuple[FloatArray, ...] | None]:
        """The points ``(N, d)`` and, for a grid, one coordinate array per component."""
        check_choice(self.sampling, ("grid", "random", "sobol"), "sampling")
        labels = point_labels(builder)
        unknown = sorted(set(self.axes) - set(labels))
        if unknown:
            raise InputError(f"unknown axis {unknown[0]!r}; the points of {self.model} "
                             f"(over={self.over}) have components: {', '.join(labels)}")
        ref = reference_point(builder)
        if self.sampling == "grid":
            axes = []
            for j, lab in enumerate(labels):
                a = self.axes.get(lab, (float(ref[j]),))
                if len(a) == 3:
                    if int(a[2]) < 1 or a[2] != int(a[2]):
                        raise InputError(f"axis {lab}: the number of grid points must be a "
                                         f"positive integer; got {a[2]}")
                    axes.append(np.linspace(float(a[0]), float(a[1]), int(a[2])))
                elif len(a) == 1:
                    axes.append(np.array([float(a[0])]))
                else:
                    raise InputError(f"axis {lab}: a grid axis is LOW:HIGH:N or a value; got "
                                     f"{':'.join(str(x) for x in a)}")
            mesh = np.meshgrid(*axes, indexing="ij")
            return np.stack([m.reshape(-1) for m in mesh], axis=-1), tuple(axes)
        if self.n < 1:
            raise InputError(f"a {self.sampling} sample needs a number of points n >= 1")
        lo, hi = np.array(ref, dtype=float), np.array(ref, dtype=float)
        for j, lab in enumerate(labels):
            rng = self.axes.get(lab)
            if rng is None:
                continue
            a = rng
            if len(a) == 2:
                lo[j], hi[j] = a
            elif len(a) == 1:
                lo[j] = hi[j] = a[0]
            else:
                raise InputError(f"axis {lab}: a sampled range is LOW:HIGH or a value")
        if self.sampling == "random":
            u = np.random.default_rng(self.seed).random((self.n, len(labels)))
        else:
            from scipy.stats import qmc

            u = qmc.Sobol(len(labels), scramble=True, seed=self.seed).random(self.n)
        return lo + u * (hi - lo), None


@dataclass(frozen=True, eq=False)
class StudyResult:
    """The indices of a sweep, with its points and (for a grid) its axes.

    Attributes
    ----------
    labels : tuple of str
    points : ndarray, shape (N, d)
    values : dict of str to ndarray, shape (N,)
    failed : ndarray of bool, shape (N,)
        Unreachable points (and points whose Jacobians could not be built).
    errors : dict of int to str
    axes : tuple of ndarray or None
        Grid coordinates per component (C order of the points), or None for a sample.
    spec : SweepSpec or None
    computed_chunks, loaded_chunks : int
    """

    labels: tuple[str, ...]
    points: FloatArray
    values: dict[str, FloatArray]
    failed: NDArray[np.bool_]
    errors: dict[int, str]
    axes: tuple[FloatArray, ...] | None
    spec: SweepSpec | None = None
    computed_chunks: int = 0
    loaded_chunks: int = 0

    @property
    def shape(self) -> tuple[int, ...]:
        return (len(self.points),) if self.axes is None else tuple(len(a) for a in self.axes)

    def grid(self, index: str) -> FloatArray:
        """An index on the grid, shape :attr:`shape`."""
        return self.values[index].reshape(self.shape)

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset``: one variable per index and ``reachable``; a grid's
        components are its dimensions (with their coordinates), a sample's are
        coordinates along the dimension ``point``."""
        try:
            import xarray as xr
        except ImportError as exc:
            raise InputError("xarray is needed: pip install 'manipulability[studies]'") from exc
        attrs = {"spec": json.dumps(self.spec.to_dict()) if self.spec else "",
                 "unreachable_message_example": next(iter(self.errors.values()), "")}
        if self.axes is not None:
            dims = self.labels
            data: dict[str, Any] = {k: (dims, v.reshape(self.shape))
                                    for k, v in self.values.items()}
            data["reachable"] = (dims, ~self.failed.reshape(self.shape))
            return xr.Dataset(data, coords={lab: a for lab, a in zip(dims, self.axes,
                                                                     strict=True)}, attrs=attrs)
        data = {k: (("point",), v) for k, v in self.values.items()}
        data["reachable"] = (("point",), ~self.failed)
        coords = {lab: (("point",), self.points[:, j]) for j, lab in enumerate(self.labels)}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def columns(self) -> dict[str, NDArray[Any]]:
        """The table: one column per component, per index, ``reachable`` and ``error``."""
        cols: dict[str, NDArray[Any]] = {lab: self.points[:, j]
                                         for j, lab in enumerate(self.labels)}
        cols.update(self.values)
        cols["reachable"] = ~self.failed
        err = np.full(len(self.points), "", dtype=object)
        for i, msg in self.errors.items():
            err[i] = msg
        cols["error"] = err
        return cols

    def to_dataframe(self) -> Any:
        """A ``pandas.DataFrame`` of :meth:`columns`."""
        try:
            import pandas as pd
        except ImportError as exc:
            raise InputError("pandas is needed: pip install 'manipulability[studies]'") from exc
        return pd.DataFrame(self.columns())

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the result: ``.csv`` (no extra dependency), ``.parquet`` (pandas and
        pyarrow), ``.zarr`` (a Zarr group through xarray) or ``.nc`` (netCDF through
        xarray)."""
        out = Path(path)
        suffix = out.suffix.lower()
        if suffix == ".csv":
            cols = self.columns()
            tmp = out.with_name(out.name + ".tmp")
            with tmp.open("w", newline="", encoding="utf-8") as fh:
                w = csv.writer(fh)
                w.writerow(list(cols))
                for row in zip(*cols.values(), strict=True):
                    w.writerow([repr(float(x)) if isinstance(x, (float, np.floating)) else
                                (str(bool(x)).lower() if isinstance(x, (bool, np.bool_)) else x)
                                for x in row])
            os.replace(tmp, out)
        elif suffix == ".parquet":
            self.to_dataframe().to_parquet(out, index=False)
        elif suffix == ".zarr":
            self.to_xarray().to_zarr(out, mode="w", consolidated=False)
        elif suffix == ".nc":
            self.to_xarray().to_netcdf(out)
        else:
            raise InputError(f"cannot tell the format of {str(out)!r}; name it .csv, .parquet, "
                             ".zarr or .nc")
        return out


def run_sweep(spec: SweepSpec, *, indices: Sequence[str] = ("isotropy", "condition_number",
                                                            "is_singular"),
              chunk: int = 4096, store: str | os.PathLike[str] | None = None,
              scheduler: str = "sync", client: Any = None,
              progress: Callable[[int, int], None] | None = None) -> StudyResult:
    """Run a sweep of a built-in model or a model file (see :class:`SweepSpec`)."""
    builder = spec.builder()
    pts, axes = spec.points(builder)
    folder = None if store is None else Path(store)
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        meta = folder / "study.json"
        doc = {"spec": spec.to_dict(), "indices": list(indices), "chunk": int(chunk),
               "format": 1}
        if not meta.exists():
            np.save(folder / "points.npy", pts)
            tmp = meta.with_name("study.json.tmp")
            tmp.write_text(json.dumps(doc, indent=2))
            os.replace(tmp, meta)
    res = evaluate(builder, pts, indices=tuple(indices), chunk=chunk, store=folder,
                   scheduler=scheduler, client=client, tag=spec.tag, progress=progress)
    return StudyResult(point_labels(builder), pts, res.values, res.failed, res.errors, axes,
                       spec, res.computed_chunks, res.loaded_chunks)


class _Incomplete(RuntimeError):
    pass


def _refuse(points: FloatArray) -> Any:
    raise _Incomplete


def open_study(store: str | os.PathLike[str]) -> StudyResult:
    """Read a sweep store written by :func:`run_sweep` (or ``manip sweep --store``).

    Raises
    ------
    InputError
        Not a sweep store, or an unfinished one (run the sweep again to finish it).
    """
    folder = Path(store)
    meta = folder / "study.json"
    if not meta.is_file():
        raise InputError(f"{str(folder)!r} is not a sweep store (no study.json)")
    doc = json.loads(meta.read_text())
    spec = SweepSpec.from_dict(doc["spec"])
    builder = spec.builder()
    pts = np.load(folder / "points.npy")
    _, axes = spec.points(builder)
    try:
        res = evaluate(_refuse, pts, indices=tuple(doc["indices"]), chunk=int(doc["chunk"]),
                       store=folder, tag=spec.tag)
    except _Incomplete:
        raise InputError(f"sweep store {str(folder)!r} is unfinished; run the same sweep "
                         "again to complete it") from None
    return StudyResult(point_labels(builder), pts, res.values, res.failed, res.errors, axes,
                       spec, res.computed_chunks, res.loaded_chunks)
