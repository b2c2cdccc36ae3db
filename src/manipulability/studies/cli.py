"""``manip sweep``, ``manip path`` and ``manip design`` (see docs/cli.md).

:func:`add_parsers` adds the three subcommands to ``manip``'s parser; :func:`run`
dispatches them. Mistakes raise :class:`~manipulability.errors.UsageError`, which
``manip`` prints on one line (exit code 2).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UsageError

__all__ = ["COMMANDS", "add_parsers", "run"]

COMMANDS = ("sweep", "path", "design")


def _axis(text: str) -> tuple[str, tuple[float, ...]]:
    name, sep, rng = text.partition("=")
    try:
        if not sep or not name:
            raise ValueError
        vals = tuple(float(x) for x in rng.split(":"))
        if not 1 <= len(vals) <= 3:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected NAME=LOW:HIGH:N (grid), NAME=LOW:HIGH (sampled range) or NAME=VALUE, "
            f"e.g. vx=-0.5:0.5:101; got {text!r}") from None
    return name.strip(), vals


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas; got {text!r}") from None


def _names(text: str) -> list[str]:
    return [x.strip() for x in text.split(",") if x.strip()]


def add_parsers(sub: Any) -> None:
    """Add ``sweep``, ``path`` and ``design`` to the subparsers ``sub``."""
    s = sub.add_parser(
        "sweep", help="indices over a grid or a sample of task poses or active values",
        description="Assemble MODEL (a built-in model with a mechanism, or a model file) at "
                    "every point of a grid (--axis NAME=LOW:HIGH:N) or of a random / Sobol "
                    "sample (--sample random|sobol -n N, --axis NAME=LOW:HIGH) and compute "
                    "indices there. Points where it cannot be assembled are results "
                    "(reachable = false). With --store DIR the sweep is resumable: run the "
                    "same command again after an interruption.",
        epilog="examples:\n"
               "  manip sweep five-bar --axis vx=-0.6:0.6:121 --axis vy=0.6:2.4:181 "
               "--plot map.png\n"
               "  manip sweep five-bar --over active --axis q1=0:3.14:201 --axis q3=0:3.14:201 "
               "--output map.zarr\n"
               "  manip sweep gough-stewart-6-6 --sample sobol -n 4096 --axis vx=-0.2:0.2 "
               "--axis vy=-0.2:0.2 --axis vz=0.8:1.2 --output cloud.parquet\n"
               "  manip sweep five-bar --axis vx=-0.5:0.5:1000 --axis vy=0.9:1.9:1000 "
               "--store big/ --local-cluster 2")
    s.add_argument("model", help="built-in model (see 'manip models') or model file")
    s.add_argument("--over", choices=("task", "active"), default="task",
                   help="what the axes are: task components (default) or active joints")
    s.add_argument("--axis", type=_axis, action="append", default=[], metavar="NAME=RANGE",
                   help="a component's range: LOW:HIGH:N for a grid, LOW:HIGH for a sample, "
                        "VALUE to fix it (repeat; components not named stay at the model's pose)")
    s.add_argument("--sample", choices=("grid", "random", "sobol"), default="grid")
    s.add_argument("-n", type=int, default=0, help="number of sampled points (random, sobol)")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--indices", type=_names, default=["isotropy", "condition_number",
                                                      "is_singular"],
                   help="comma-separated indices (default isotropy,condition_number,is_singular)")
    s.add_argument("--chunk", type=int, default=4096, help="points per batched evaluation")
    s.add_argument("--store", default=None, metavar="DIR", help="resumable store folder")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on an existing Dask cluster (e.g. tcp://host:8786)")
    s.add_argument("--local-cluster", type=int, default=None, metavar="N",
                   help="start a local Dask cluster of N worker processes")
    s.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar (default: when stderr is a terminal)")
    s.add_argument("--output", "-o", default=None, metavar="FILE",
                   help="write the results: .csv, .parquet, .zarr or .nc")
    s.add_argument("--plot", default=None, metavar="FILE",
                   help="a map (2 or 3 varying grid axes): heat map, loci, boundary, mechanism")
    s.add_argument("--plot-index", default="isotropy", metavar="INDEX")
    s.add_argument("--q0", type=_floats, default=None, metavar="Q",
                   help="initial guess / reference configuration (every coordinate)")
    s.add_argument("--format", choices=("text", "json"), default="text")

    p = sub.add_parser(
        "path", help="does a motion cross a singularity? every change of class, located",
        description="Assemble MODEL along a path (waypoints in task or active-joint space, "
                    "linear or spline, or a sampled trajectory file) with warm starts and "
                    "report every change of class, each located to --tol by bracketing.",
        epilog="examples:\n"
               "  manip path five-bar --waypoints '0,0.5; 0,1.0' --q0=2.3138,-2.5121,0.8278,2.5121\n"
               "  manip path octahedral-truss --waypoints '0,0,0,0,0,0.8; 0,0,2.1,0,0,0.8'\n"
               "  manip path five-bar --over active --trajectory moves.csv --plot path.png")
    p.add_argument("model")
    p.add_argument("--over", choices=("task", "active"), default="task")
    p.add_argument("--waypoints", default=None, metavar="W",
                   help="points separated by ';', components by ','")
    p.add_argument("--trajectory", default=None, metavar="FILE",
                   help="sampled trajectory (CSV or whitespace; optional header of names)")
    p.add_argument("--spline", action="store_true", help="cubic spline through the waypoints")
    p.add_argument("--samples", type=int, default=201)
    p.add_argument("--tol", type=float, default=1e-6, help="location tolerance in s")
    p.add_argument("--q0", type=_floats, default=None, metavar="Q")
    p.add_argument("--plot", default=None, metavar="FILE")
    p.add_argument("--format", choices=("text", "json"), default="text")

    d = sub.add_parser(
        "design", help="optimise a family's design parameters for a workspace objective",
        description="Families: five-bar (base, proximal, distal) and gough-stewart-6-6 "
                    "(base_radius, platform_radius, base_half_angle, platform_half_angle). "
                    "The workspace is a disc (--disc X,Y,R) or a box (--box LOW;HIGH[;N]).",
        epilog="examples:\n"
               "  manip design five-bar --free proximal,distal --disc 0,1.3,0.3 "
               "--plot design.png\n"
               "  manip design my-five-bar.toml --free distal --disc 0,1.3,0.3\n"
               "  manip design gough-stewart-6-6 --objective gci --free "
               "platform_radius,platform_half_angle --box '-0.2,-0.2,0.8;0.2,0.2,1.2;3'")
    d.add_argument("model", help="design family (five-bar, gough-stewart-6-6), or a model "
                                 "file whose [parameters] have bounds")
    d.add_argument("--free", type=_names, default=None,
                   help="parameters to optimise (default: all)")
    d.add_argument("--fix", type=_axis, action="append", default=[], metavar="NAME=VALUE")
    d.add_argument("--bounds", type=_axis, action="append", default=[], metavar="NAME=LOW:HIGH")
    d.add_argument("--disc", type=_floats, default=None, metavar="X,Y,R")
    d.add_argument("--box", default=None, metavar="LOW;HIGH[;N]")
    d.add_argument("--objective", default="worst-isotropy",
                   choices=("worst-isotropy", "mean-isotropy", "gci", "unstable-margin",
                            "force-capability"))
    d.add_argument("--directions", default=None, metavar="U1;U2;…",
                   help="force-capability: task-wrench directions, components comma "
                        "separated, directions separated by ';' (default the task's axes)")
    d.add_argument("--allow-unstable", action="store_true",
                   help="do not reject designs with an unstable point in the workspace")
    d.add_argument("--allow-unreachable", action="store_true",
                   help="do not reject designs that miss part of the workspace")
    d.add_argument("--maxiter", type=int, default=40)
    d.add_argument("--popsize", type=int, default=10)
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--scan", type=int, default=None, metavar="N",
                   help="also scan N values per free parameter (one or two): the figure")
    d.add_argument("--plot", default=None, metavar="FILE")
    d.add_argument("--format", choices=("text", "json"), default="text")


def run(args: argparse.Namespace) -> int:
    """Run ``manip sweep``, ``manip path`` or ``manip design``."""
    return {"sweep": _sweep, "path": _path, "design": _design}[args.command](args)


def _check_model(name: str, command: str) -> None:
    from .. import models

    is_file = name.endswith((".toml", ".yaml", ".yml")) or "/" in name
    if is_file:
        if not Path(name).is_file():
            raise UsageError(f"manip {command}: error: model file {name!r} does not exist")
        return
    if name not in models.names():
        raise UsageError(f"manip {command}: error: unknown model {name!r} (see 'manip models')")
    if models.entries()[name].mechanism is None:
        raise UsageError(f"manip {command}: error: model {name!r} is a dedicated formulation "
                         "without a general-builder mechanism; choose one of: "
                         + ", ".join(n for n, e in models.entries().items() if e.mechanism))


def _out_path(path: str, command: str, suffixes: tuple[str, ...]) -> Path:
    out = Path(path)
    if out.suffix.lower() not in suffixes:
        raise UsageError(f"manip {command}: error: cannot tell the format of {path!r}; name it "
                         + ", ".join(suffixes))
    if not out.parent.is_dir():
        raise UsageError(f"manip {command}: error: folder {str(out.parent)!r} does not exist")
    return out


def _progress_bar(enabled: bool | None, stack: ExitStack) -> Any:
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    bar = stack.enter_context(tqdm(total=0, unit="chunk", file=sys.stderr, desc="sweep"))

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    return update


def _client(args: argparse.Namespace, stack: ExitStack) -> Any:
    if args.scheduler is None and args.local_cluster is None:
        return None
    try:
        from distributed import Client
    except ImportError:
        raise UsageError("manip sweep: error: --scheduler and --local-cluster need dask "
                         "distributed: pip install 'manipulability[dask]'") from None
    if args.local_cluster is not None:
        if args.scheduler is not None:
            raise UsageError("manip sweep: error: give --scheduler or --local-cluster, not both")
        if args.local_cluster < 1:
            raise UsageError("manip sweep: error: --local-cluster needs N >= 1 workers")
        from ..sweep import local_cluster  # processes of 1 thread, glibc's own malloc

        cluster = stack.enter_context(local_cluster(args.local_cluster))
        return stack.enter_context(Client(cluster))
    try:
        return stack.enter_context(Client(args.scheduler, timeout=10))
    except OSError as exc:
        raise UsageError(f"manip sweep: error: cannot reach the Dask scheduler "
                         f"{args.scheduler!r}: {exc}") from None


def _sweep(args: argparse.Namespace) -> int:
    from ..sweep import INDICES
    from .maps import global_indices, workspace_map
    from .results import SweepSpec, run_sweep

    _check_model(args.model, "sweep")
    for name in args.indices:
        if name not in INDICES:
            raise UsageError(f"manip sweep: error: unknown index {name!r}; expected one of: "
                             + ", ".join(INDICES))
    if args.chunk < 1:
        raise UsageError("manip sweep: error: --chunk must be a positive integer")
    out = None if args.output is None else _out_path(args.output, "sweep",
                                                    (".csv", ".parquet", ".zarr", ".nc"))
    plot = None if args.plot is None else _out_path(args.plot, "sweep", (".png", ".svg", ".pdf"))
    axes = dict(args.axis)
    if len(axes) != len(args.axis):
        raise UsageError("manip sweep: error: an axis is given twice")
    spec = SweepSpec(args.model, args.over, axes, args.sample, args.n, args.seed,
                     None if args.q0 is None else tuple(args.q0))
    t0 = time.perf_counter()
    with ExitStack() as stack:
        client = _client(args, stack)
        progress = _progress_bar(args.progress, stack) if client is None else None
        res = run_sweep(spec, indices=args.indices, chunk=args.chunk, store=args.store,
                        scheduler="sync" if client is None else "dask", client=client,
                        progress=progress)
    elapsed = time.perf_counter() - t0
    if out is not None:
        res.save(out)
    summary: dict[str, Any] = {
        "model": args.model, "over": args.over, "points": len(res.points),
        "shape": list(res.shape), "reachable": int((~res.failed).sum()),
        "computed_chunks": res.computed_chunks, "loaded_chunks": res.loaded_chunks,
        "seconds": round(elapsed, 3)}
    reach = ~res.failed
    if "isotropy" in res.values and reach.any():
        iso = np.nan_to_num(res.values["isotropy"][reach], nan=0.0)
        summary["gci"] = float(iso.mean())
        summary["worst_isotropy"] = float(iso.min())
    if "condition_number" in res.values and reach.any():
        summary["worst_condition_number"] = float(np.nanmax(res.values["condition_number"][reach]))
    if "is_singular" in res.values:
        summary["singular_points"] = int(np.nansum(res.values["is_singular"]))
    if plot is not None:
        if res.axes is None or sum(len(a) > 1 for a in res.axes) not in (2, 3):
            raise UsageError("manip sweep: error: --plot needs a grid with two or three "
                             "varying axes")
        from .plots import map_figure

        builder = spec.builder()
        step = [max(1, int(np.ceil(len(a) / 101))) for a in res.axes]
        sub_axes = {lab: a[::k] for lab, a, k in zip(res.labels, res.axes, step, strict=True)}
        index = args.plot_index
        if index not in INDICES:
            raise UsageError(f"manip sweep: error: unknown --plot-index {index!r}")
        wmap = workspace_map(builder, sub_axes, indices=(index,))
        summary.update({f"map_{k}": v for k, v in global_indices(wmap, near=0.05).items()})
        fig = map_figure(wmap, index)
        fig.savefig(plot, dpi=110)
        summary["plot"] = str(plot)
    if out is not None:
        summary["output"] = str(out)
    if args.format == "json":
        print(json.dumps(summary, indent=2))
    else:
        for k, v in summary.items():
            print(f"{k:24s} {v:.6g}" if isinstance(v, float) else f"{k:24s} {v}")
    return 0


def _parse_points(text: str, command: str) -> np.ndarray:
    try:
        rows = [[float(x) for x in part.replace(",", " ").split()] for part in text.split(";")
                if part.strip()]
        arr = np.array(rows, dtype=float)
    except ValueError:
        raise UsageError(f"manip {command}: error: expected points separated by ';' and "
                         f"components by ',', e.g. '0,0.5; 0,1'; got {text!r}") from None
    if arr.ndim != 2:
        raise UsageError(f"manip {command}: error: every point needs the same number of "
                         f"components; got {text!r}")
    return arr


def _path(args: argparse.Namespace) -> int:
    from .paths import Path as StudyPath
    from .paths import check_path, read_trajectory
    from .source import as_builder, point_labels

    _check_model(args.model, "path")
    if (args.waypoints is None) == (args.trajectory is None):
        raise UsageError("manip path: error: give --waypoints or --trajectory (one of them)")
    plot = None if args.plot is None else _out_path(args.plot, "path", (".png", ".svg", ".pdf"))
    builder = as_builder(args.model, over=args.over,
                         q0=None if args.q0 is None else np.asarray(args.q0))
    labels = point_labels(builder)
    if args.trajectory is not None:
        path = StudyPath(read_trajectory(args.trajectory, labels), "linear", None)
    else:
        pts = _parse_points(args.waypoints, "path")
        if pts.shape[1] != len(labels):
            raise UsageError(f"manip path: error: waypoints need {len(labels)} components "
                             f"({', '.join(labels)}) for --over {args.over}; got {pts.shape[1]}")
        path = StudyPath(pts, "spline" if args.spline else "linear", args.samples)
    res = check_path(builder, path, tol=args.tol)
    if plot is not None:
        from .plots import plot_path

        plot_path(res).savefig(plot, dpi=110)
    if args.format == "json":
        print(json.dumps(res.to_dict(), indent=2))
    else:
        print(res.summary())
    return 0


def _design(args: argparse.Namespace) -> int:
    from . import design as D

    if args.model in D.FAMILIES:
        fam = D.family(args.model)
    elif Path(args.model).suffix.lower() in (".toml", ".yaml", ".yml"):
        fam = D.Family.from_model_file(args.model)   # its [parameters] with bounds
    else:
        raise UsageError(f"manip design: error: unknown design family {args.model!r}; expected "
                         f"one of: {', '.join(D.FAMILIES)}, or a model file (.toml, .yaml) "
                         "that declares [parameters] with bounds")
    if (args.disc is None) == (args.box is None):
        raise UsageError("manip design: error: give the workspace as --disc X,Y,R or --box "
                         "'LOW;HIGH[;N]' (one of them)")
    if args.disc is not None:
        if len(args.disc) != 3 or args.disc[2] <= 0:
            raise UsageError("manip design: error: --disc needs X,Y,R with R > 0")
        ws = D.disc(args.disc[:2], args.disc[2])
    else:
        parts = [p for p in args.box.split(";") if p.strip()]
        if len(parts) not in (2, 3):
            raise UsageError("manip design: error: --box needs 'LOW;HIGH[;N]'")
        lo, hi = _floats(parts[0]), _floats(parts[1])
        if len(lo) != len(hi):
            raise UsageError("manip design: error: --box corners need the same length")
        ws = D.box(lo, hi, int(float(parts[2])) if len(parts) == 3 else 3)
    plot = None if args.plot is None else _out_path(args.plot, "design", (".png", ".svg", ".pdf"))
    fixed = {k: v[0] for k, v in args.fix}
    bounds = {k: (v[0], v[1]) for k, v in args.bounds if len(v) == 2}
    if len(bounds) != len(args.bounds):
        raise UsageError("manip design: error: --bounds needs NAME=LOW:HIGH")
    scan = args.scan if args.scan is not None else (21 if plot is not None else None)
    directions = None
    if args.directions is not None:
        try:
            directions = [_floats(part) for part in args.directions.split(";") if part.strip()]
        except (ValueError, argparse.ArgumentTypeError) as exc:
            raise UsageError(f"manip design: error: --directions: {exc}") from None
    study = D.optimize(fam, ws, objective=args.objective, free=args.free, fixed=fixed,
                       bounds=bounds, forbid_unstable=not args.allow_unstable,
                       require_reachable=not args.allow_unreachable, maxiter=args.maxiter,
                       popsize=args.popsize, seed=args.seed, scan_points=scan,
                       directions=directions)
    if plot is not None:
        from matplotlib.figure import Figure

        from .plots import plot_design

        fig = Figure(figsize=(12.0, 5.2), layout="constrained")
        plot_design(study, ax=fig.add_subplot(1, 2, 1), history_ax=fig.add_subplot(1, 2, 2))
        fig.savefig(plot, dpi=110)
    doc = study.to_dict()
    if args.format == "json":
        print(json.dumps(doc, indent=2))
    else:
        print(f"family     {study.family}\nobjective  {study.objective} = {study.value:.6g}")
        for k, v in study.parameters.items():
            mark = "" if k in study.names else "  (fixed)"
            print(f"  {k:20s} {v:.6g}{mark}")
        print(f"evaluations {study.evaluations}")
        if scan is not None and study.scan_values is not None:
            print(f"scan best  {np.nanmax(study.scan_values):.6g}")
    return 0
