"""The ``manip`` command line (also ``python -m manipulability``).

A thin layer over the library: ``main(argv) -> int``. A user's mistake prints
one line to stderr and returns 2; nothing here shows a traceback for it.

Commands: ``analyze`` (report, text or JSON), ``plot`` (a figure of a built-in
model), ``paper`` (every example of the paper's Section IV: figures and a table),
``models`` (list the built-in models), ``advise`` (which joints to actuate or release
to remove a singularity); ``sweep``, ``path`` and ``design`` (workspace, path and design
studies, in :mod:`manipulability.studies.cli`). See docs/cli.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import models
from ._files import atomic_write, printable, safe_file_stem
from .errors import ManipulabilityError, UsageError
from .report import analysis_document, format_analysis
from .system import System

__all__ = ["main"]


class _Formatter(argparse.HelpFormatter):
    """Keeps the line breaks of descriptions and epilogs; never splits at hyphens."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return "\n".join(textwrap.fill(line, width, initial_indent=indent,
                                        subsequent_indent=indent,
                                        break_on_hyphens=False, break_long_words=False)
                         for line in text.splitlines())


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message} (see --help)")


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.replace(",", " ").split()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas, e.g. 0,0,1; got {text!r}") from exc


def _build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="manip", description="Kinematic manipulability of constrained mechanisms.",
                epilog="examples:\n  manip analyze\n  manip analyze --format json\n  manip plot 3rpr-fig7\n"
                       "  manip paper out/\n  manip models")
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    a = sub.add_parser(
        "analyze", help="analyse a mechanism (default: the built-in default model)",
        description="Velocity and force ellipsoids, singularity findings and statics.",
        epilog="examples:\n  manip analyze\n  manip analyze planar-2r --format json\n"
               "  manip analyze two-finger-weld --load 0,1\n"
               "  manip analyze my_five_bar.toml --config 0.14,1.68,2.84,-1.85\n"
               "  manip analyze panda.urdf --tip panda_hand_tcp --q 0,-0.3,0,-2,0,1.6,0.8 "
               "--rate-limits file\n"
               "  manip analyze five_bar.xml --site P1 --components vx,vy --planar --q 0.3,1.2,2,-1",
    )
    a.add_argument("model", nargs="?", default=None,
                   help=f"built-in model name (see 'manip models'; default {models.DEFAULT}) "
                        "or a model file (.toml, .yaml, .yml)")
    a.add_argument("--config", type=_floats, default=None, metavar="Q",
                   help="model files only: joint coordinates, comma separated — one per joint "
                        "rate (the active ones are kept, the passive ones are the initial "
                        "guess of the assembly) or one per active joint (the passive ones are "
                        "solved); default: the file's [configuration], else the first of "
                        "fixed seeds that assembles to a regular pose")
    a.add_argument("--format", choices=("text", "json"), default="text")
    a.add_argument("--load", type=_floats, default=None, metavar="F",
                   help="task wrench f_T, comma separated, for the statics section")
    a.add_argument("--rtol", type=float, default=None, help="relative rank tolerance (default 1e-9)")
    a.add_argument("--fail-on", default=None, metavar="KINDS",
                   help="exit with status 1 when a finding of one of these kinds is present "
                        f"(comma separated: {', '.join(_FAIL_ON)}; 'singularity' is any "
                        "finding of the configuration, 'any' any finding at all); the "
                        "report is printed either way")
    _add_robot_arguments(a)
    pl = sub.add_parser(
        "plot", help="draw a built-in model with its ellipses (PNG, SVG or PDF)",
        description="Planar models: the mechanism with its velocity (solid) and force (dashed) "
                    "ellipses at the task point; zero axes as segments, infinite axes as arrows. "
                    "Spatial models: the 3-D ellipsoid with its principal-plane ellipses.",
        epilog="examples:\n  manip plot 3rpr-fig7 --output fig7.png\n"
               "  manip plot gough-stewart-paper-case3 --format pdf",
    )
    pl.add_argument("model", help="built-in model name (see 'manip models') or a model file "
                                  "(.toml, .yaml, .yml)")
    pl.add_argument("--config", type=_floats, default=None, metavar="Q",
                    help="model files only: joint coordinates (see 'manip analyze --help')")
    pl.add_argument("--output", "-o", default=None, metavar="FILE",
                    help="file to write (default MODEL.FORMAT in the current folder)")
    pl.add_argument("--format", choices=_FIGURE_FORMATS, default=None,
                    help="file format (default: from the --output suffix, else png)")
    pl.add_argument("--dpi", type=int, default=120, help="resolution of PNG output (default 120)")
    pp = sub.add_parser(
        "paper", help="reproduce every example of the paper's Section IV (figures and a table)",
        description="Writes Figs. 5-11 and table.md / table.csv / table.json (our numbers "
                    "beside the paper's) into OUTDIR, each file as soon as it is finished.",
        epilog="example: manip paper paper-figures --format svg",
    )
    pp.add_argument("outdir", nargs="?", default="manip-paper",
                    help="output folder (created if missing; default ./manip-paper)")
    pp.add_argument("--format", choices=_FIGURE_FORMATS, default="png")
    pp.add_argument("--dpi", type=int, default=110, help="resolution of PNG output (default 110)")
    v = sub.add_parser(
        "validate", help="check a model file (TOML/YAML) or a built-in model",
        description="Reads a model file (docs/models.md) and reports what is wrong, with the "
                    "key path and line; a built-in model name is analysed once.",
        epilog="examples:\n  manip validate my_robot.toml\n  manip validate 3rpr-fig7",
    )
    v.add_argument("model", help="model file (.toml, .yaml, .yml) or built-in model name")
    ad = sub.add_parser(
        "advise", help="which joints to actuate or release to remove a singularity",
        description="Tries every change of the active joints up to --max-changes (actuate passive "
                    "joints, release active ones, swap), keeps those after which the mechanism is "
                    "neither unstable nor unmanipulable, and ranks them: fewest changes first, then "
                    "the worst-case isotropy over the configuration and its neighbourhood.",
        epilog="examples:\n  manip advise 3rpr-fig7\n  manip advise five-bar --neighbourhood 0.05\n"
               "  manip advise octahedral-truss-singular --max-changes 1 --format json",
    )
    ad.add_argument("model", help="built-in model name (see 'manip models') or a model file "
                                  "(.toml, .yaml, .yml)")
    ad.add_argument("--config", type=_floats, default=None, metavar="Q",
                    help="model files only: joint coordinates (see 'manip analyze --help')")
    ad.add_argument("--max-changes", type=int, default=2, metavar="N",
                    help="largest number of joints whose actuation changes (default 2)")
    ad.add_argument("--neighbourhood", type=float, default=None, metavar="R",
                    help="also require the fix at configurations sampled within R of the model's "
                         "(general-builder models only)")
    ad.add_argument("--samples", type=int, default=16, help="neighbourhood samples (default 16)")
    ad.add_argument("--moves", default="actuate,release,swap",
                    help="comma-separated subset of actuate, release, swap (default all)")
    ad.add_argument("--index", choices=("isotropy", "min_length"), default="isotropy")
    ad.add_argument("--limit", type=int, default=10, help="candidates to print (default 10)")
    ad.add_argument("--format", choices=("text", "json"), default="text")
    sub.add_parser("models", help="list the built-in models", description="List the built-in models.",
                   epilog="example: manip models")
    from .studies import cli as studies_cli

    studies_cli.add_parsers(sub)
    c = sub.add_parser(
        "completion", help="print a shell completion script (bash, zsh or tcsh)",
        description="Prints the completion script of manip for a shell (needs the shtab "
                    "package: pip install 'manipulability[completion]').",
        epilog="examples:\n  manip completion bash > ~/.local/share/bash-completion/completions/manip\n"
               "  manip completion zsh > ~/.zfunc/_manip")
    c.add_argument("shell", choices=("bash", "zsh", "tcsh"))
    return p


def _fail_on_kinds() -> tuple[str, ...]:
    from .analysis import SingularityKind

    return (*(k.value for k in SingularityKind), "singularity", "any")


_FAIL_ON = _fail_on_kinds()


def _parse_fail_on(text: str | None) -> frozenset[str]:
    if text is None:
        return frozenset()
    kinds = {k.strip().replace("-", "_") for k in text.split(",") if k.strip()}
    unknown = sorted(kinds - set(_FAIL_ON))
    if unknown or not kinds:
        raise UsageError(f"manip analyze: --fail-on: unknown kind {', '.join(unknown) or '(none)'}; "
                         f"expected a comma-separated list of: {', '.join(_FAIL_ON)}")
    return frozenset(kinds)


def _failed_kinds(res: Any, kinds: frozenset[str]) -> list[str]:
    """The listed kinds present in the analysis (``--fail-on``)."""
    from .report import split_findings

    structure, singular = split_findings(res)
    present = {f.kind.value for f in (*structure, *singular)}
    hits = sorted(present & kinds)
    if "singularity" in kinds and singular:
        hits.append("singularity")
    if "any" in kinds and present:
        hits.append("any")
    return hits


def _completion(args: argparse.Namespace) -> int:
    try:
        import shtab
    except ModuleNotFoundError:
        raise UsageError("manip completion: needs the shtab package: pip install "
                         "'manipulability[completion]'") from None
    print(shtab.complete(_build_parser(), shell=args.shell))
    return 0


_FIGURE_FORMATS = ("png", "svg", "pdf")


def _plot(args: argparse.Namespace) -> int:
    from .plot import mechanism_drawing, model_figure

    drawing = None
    if _is_model_file(args.model):
        problem = _system_from_file(args.model, args.config, "plot")
        drawing = mechanism_drawing(problem.mechanism, np.asarray(problem.q))
    elif args.config is not None:
        raise UsageError("manip plot: --config applies to model files; a built-in model "
                         "fixes its own configuration (see --help)")
    else:
        problem = models.get(args.model)
    fmt = args.format
    if args.output is None:
        fmt = fmt or "png"
        # named after what the user typed (a built-in name, or the model file's stem),
        # made one path component: never a name from inside the file
        typed = Path(args.model).stem if _is_model_file(args.model) else args.model
        out = Path(f"{safe_file_stem(typed)}.{fmt}")
    else:
        out = Path(args.output)
        suffix = out.suffix.lower().lstrip(".")
        if fmt is None:
            if suffix not in _FIGURE_FORMATS:
                raise UsageError(f"manip plot: cannot tell the format of {str(out)!r}; "
                                 f"name it .png, .svg or .pdf or pass --format")
            fmt = suffix
    if not out.parent.is_dir():
        raise UsageError(f"manip plot: error: folder {str(out.parent)!r} does not exist")
    if not 10 <= args.dpi <= 1200:
        raise UsageError(f"manip plot: error: --dpi must be in 10..1200; got {args.dpi}")
    fig = model_figure(problem, drawing=drawing)

    def write(tmp: Path) -> None:
        fig.savefig(tmp, format=fmt, dpi=args.dpi)

    try:
        atomic_write(out, write)      # a failed write leaves no partial file behind
    except OSError as exc:
        raise UsageError(f"manip plot: error: cannot write {str(out)!r}: "
                         f"{exc.strerror or exc}") from None
    _print(str(out))
    return 0


def _validate(args: argparse.Namespace) -> int:
    if args.model in models.names():
        models.get(args.model).analyze()
        _print(f"{args.model}: ok (built-in model)")
        return 0
    from .modelfile import load_model

    mech = load_model(args.model)
    name = getattr(mech, "name", "") or args.model
    _print(f"{args.model}: ok ({name}: {int(mech.n)} joint rates)")
    return 0


def _paper(args: argparse.Namespace) -> int:
    from .paper import reproduce

    reproduce(args.outdir, fmt=args.format, dpi=args.dpi, progress=lambda p: _print(str(p)))
    return 0


def _is_model_file(name: str | None) -> bool:
    return name is not None and (name.endswith((".toml", ".yaml", ".yml")) or "/" in name)


def _system_from_file(path: str, config: list[float] | None, command: str = "analyze"
                      ) -> System:
    """A model file as a System at its assembled configuration (``.mechanism`` and
    ``.q`` carry the mechanism and the assembled coordinates).

    ``config``: one coordinate per joint rate, or one per active joint (the passive
    ones solved); none: the file's configuration, else the default search of
    :mod:`manipulability.configurations`."""
    from .configurations import configuration_from_active
    from .modelfile import read_model

    mf = read_model(path)
    mech = mf.mechanism
    n, act = int(mech.n), np.asarray(mech.active_mask)
    if config is None:
        q0 = mf.default_configuration()
        how = "the file's configuration" if mf.configuration is not None and mf.assembled \
            else "the default configuration (docs/models.md)"
    elif len(config) == n:
        q0, how = np.asarray(config, dtype=float), "--config"
    elif len(config) == int(act.sum()):
        q0 = configuration_from_active(mech, config, mf.configuration, assembled=mf.assembled)
        how = "--config (active joints; passive ones solved)"
    else:
        labels = mech.joint_labels
        active = [lab for lab, a in zip(labels, act, strict=True) if a]
        raise UsageError(f"manip {command}: --config needs {n} joint coordinates "
                         f"({', '.join(labels)}) or {len(active)} active ones "
                         f"({', '.join(active)}) for {path}; got {len(config)} (see --help)")
    assembly = mech.assemble(q0)
    system = mech.jacobians(assembly.q)
    own = getattr(mech, "name", "")
    text = getattr(mech, "description", "")
    # the model is named as the user typed it; the file's own name goes in the description
    return replace(system, name=path,
                   description=(f"{own}: {text}" if own and text else own or text or path),
                   notes=(f"assembled at q = {np.round(assembly.q, 6).tolist()} from {how} "
                          f"(closure residual {assembly.residual:.2e})",))


def _analyze(args: argparse.Namespace) -> int:
    typed = args.model or models.DEFAULT
    if _is_robot_file(args.model):
        problem, imported = _system_from_robot(args)
    elif _robot_only_options(args):
        raise UsageError(f"manip analyze: {_robot_only_options(args)} applies to URDF and MJCF "
                         "files (see --help)")
    elif _is_model_file(args.model):
        problem = _system_from_file(args.model, args.config)
    elif args.config is not None:
        raise UsageError("manip analyze: --config applies to model files; a built-in model "
                         "fixes its own configuration (see --help)")
    else:
        problem = models.get(typed)
    if not _is_robot_file(args.model):
        imported = None
    fail_on = _parse_fail_on(args.fail_on)
    res = problem.analyze(rtol=args.rtol, **_limit_options(args, imported, problem))
    statics = res.statics(_load(args.load, problem)) if args.load is not None else None
    if args.format == "json":
        doc = analysis_document(res, model=typed, description=problem.description,
                                notes=problem.notes, statics=statics,
                                reference=dict(problem.reference), system=problem)
        # json escapes every control character but DEL; within a string \u007f is DEL
        _print(json.dumps(doc, indent=2, allow_nan=False).replace("\x7f", "\\u007f"))
    else:
        _print(format_analysis(res, title=f"{typed}: {problem.description}",
                               notes=problem.notes, statics=statics, system=problem))
    hits = _failed_kinds(res, fail_on)
    if hits:
        print(f"manip analyze: --fail-on: found {', '.join(hits)}", file=sys.stderr)
        return 1
    return 0


def _load(values: list[float], problem: System) -> np.ndarray:
    """``--load`` checked against the task: one wrench component per task component."""
    from .report import wrench_labels

    m = problem.m
    if len(values) != m:
        labels = wrench_labels(problem.task_labels) or ()
        raise UsageError(f"manip analyze: --load needs {m} task wrench component(s) "
                         f"({', '.join(labels)}) for {problem.name or 'this model'}; got "
                         f"{len(values)} (see --help)")
    return np.asarray(values, dtype=float)


# ------------------------------------------------------- URDF / MJCF robot files
_ROBOT_SUFFIXES = (".urdf", ".xml", ".mjcf")


def _add_robot_arguments(a: argparse.ArgumentParser) -> None:
    g = a.add_argument_group("robot files (URDF: .urdf; MJCF: .xml, needs mujoco)")
    g.add_argument("--tip", action="append", default=None, metavar="LINK",
                   help="URDF: link whose frame is the task (repeat for a tree with several "
                        "tips; the first is the task)")
    g.add_argument("--base", default=None, metavar="LINK",
                   help="URDF: link fixed to the ground (default the root link)")
    g.add_argument("--site", default=None, help="MJCF: site whose twist is the task")
    g.add_argument("--planar", action="store_true",
                   help="MJCF: the mechanism moves in the xy plane (connects become pins)")
    g.add_argument("--components", default=None, metavar="C",
                   help="task components, comma separated (default wx,wy,wz,vx,vy,vz)")
    g.add_argument("--q", type=_floats, default=None, metavar="Q",
                   help="joint coordinates (default the file's reference configuration); "
                        "closed loops are assembled from them")
    a.add_argument("--rate-limits", default=None, metavar="R",
                   help="maximal rate of each active joint, comma separated, or 'file' for "
                        "the limits the robot file states (active_weight = diag(1/R^2))")
    a.add_argument("--torque-limits", default=None, metavar="T",
                   help="maximal torque of each active joint, comma separated, or 'file' "
                        "(torques measured by sum (tau_i/T_i)^2)")
    a.add_argument("--characteristic-length", type=float, default=None, metavar="L",
                   help="metres: weigh angular task components by L so that a mixed 6-D "
                        "task's condition number does not depend on the unit of length")


def _is_robot_file(name: str | None) -> bool:
    return name is not None and name.lower().endswith(_ROBOT_SUFFIXES)


def _robot_only_options(args: argparse.Namespace) -> str:
    for flag, value in (("--tip", args.tip), ("--base", args.base), ("--site", args.site),
                        ("--q", args.q), ("--components", args.components)):
        if value is not None:
            return flag
    return "--planar" if args.planar else ""


def _system_from_robot(args: argparse.Namespace) -> tuple[System, object]:
    """A URDF or MJCF file as a System at ``--q`` (assembled where it has loops)."""
    from .importers import load_mjcf, load_urdf
    from .multibody import TASK_COMPONENTS

    comps = (tuple(c.strip() for c in args.components.split(",") if c.strip())
             if args.components else TASK_COMPONENTS)
    path = args.model
    if path.lower().endswith(".urdf"):
        if args.site is not None or args.planar:
            raise UsageError("manip analyze: --site and --planar apply to MJCF files")
        from .multibody import Task

        tips = args.tip
        imported = load_urdf(path, tips=tips, base=args.base,
                             task=Task(tips[0], components=comps) if tips else None)
        if not tips:
            imported = imported.with_task(Task(imported.mechanism.task.body, components=comps))
    else:
        if args.tip is not None or args.base is not None:
            raise UsageError("manip analyze: --tip and --base apply to URDF files; use --site "
                             "for MJCF")
        try:
            imported = load_mjcf(path, task_site=args.site, components=comps,
                                 planar=args.planar)
        except ImportError as exc:
            raise UsageError(f"manip analyze: {exc}") from None
    q = np.asarray(imported.q0) if args.q is None else np.asarray(args.q, dtype=float)
    if q.shape != (imported.n,):
        raise UsageError(f"manip analyze: --q needs {imported.n} joint coordinates for {path} "
                         f"({', '.join(imported.joint_labels)}); got {q.size}")
    if imported.mechanism.loops or imported.mechanism.contacts or imported.couplings:
        q = np.asarray(imported.assemble(q).q)
    system = imported.system(q)
    return replace(system, name=imported.mechanism.name, description=imported.mechanism.description,
                   notes=(f"imported from {path} ({imported.format}); q = "
                          f"{np.round(q, 6).tolist()}",)), imported


def _limit_options(args: argparse.Namespace, imported: object, problem: System
                   ) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, attr in (("rate_limits", "active_rate_limits"),
                      ("torque_limits", "active_torque_limits")):
        text = getattr(args, key)
        if text is None:
            continue
        if text.strip().lower() == "file":
            if imported is None:
                raise UsageError(f"manip analyze: --{key.replace('_', '-')} file needs a URDF "
                                 "or MJCF model")
            values = np.asarray(getattr(imported, attr))
            if not np.all(np.isfinite(values)):
                missing = [problem.joint_labels[i] for i, v in
                           zip(problem.active_indices, values, strict=True) if not np.isfinite(v)]
                raise UsageError(f"manip analyze: {args.model} states no "
                                 f"{key.replace('_', ' ')[:-1]} for active joints "
                                 f"{', '.join(missing)}; give --{key.replace('_', '-')} as "
                                 "numbers")
            out[key] = values
        else:
            try:
                vals = _floats(text)
                out[key] = vals[0] if len(vals) == 1 else vals  # one number: every joint
            except argparse.ArgumentTypeError as exc:
                raise UsageError(f"manip analyze: --{key.replace('_', '-')}: {exc}") from None
    if args.characteristic_length is not None:
        out["characteristic_length"] = args.characteristic_length
    return out


def _advise(args: argparse.Namespace) -> int:
    from .advisor import advise

    if _is_model_file(args.model):
        problem = _system_from_file(args.model, args.config, "advise")
    elif args.config is not None:
        raise UsageError("manip advise: --config applies to model files; a built-in model "
                         "fixes its own configuration (see --help)")
    else:
        problem = models.get(args.model)
    if args.max_changes < 1 or args.samples < 1 or args.limit < 0:
        raise UsageError("manip advise: --max-changes and --samples must be at least 1, "
                         "--limit at least 0")
    moves = tuple(m.strip() for m in args.moves.split(",") if m.strip())
    advice = advise(problem, neighbourhood_radius=args.neighbourhood, samples=args.samples,
                    rng=np.random.default_rng(0), max_changes=args.max_changes, moves=moves,
                    index=args.index)
    if args.format == "json":
        doc = advice.to_dict()
        doc["candidates"] = doc["candidates"][: args.limit]
        print(json.dumps(doc, indent=2))
    else:
        print(advice.format(limit=args.limit))
    return 0


#: Longest error line ``manip`` prints (the rest is cut and marked).
_MAX_ERROR = 2000


def _one_line(text: str) -> str:
    """One printable line of at most :data:`_MAX_ERROR` characters."""
    line = printable(" ".join(text.split()))
    return line if len(line) <= _MAX_ERROR else line[:_MAX_ERROR] + "… (message cut)"


def _print(text: str) -> None:
    """Print to stdout with control characters escaped (names come from model files)."""
    print(printable(text), flush=True)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``manip`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    parser = _build_parser()
    try:
        args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
        if args.version:
            from . import __version__

            print(f"manip {__version__}")
            return 0
        if args.command is None:
            parser.print_help()
            return 2
        if args.command == "models":
            listing = models.names()
            width = max(map(len, listing), default=0)
            for name, summary in listing.items():
                _print(f"{name:{width}s}  {summary}")
            return 0
        if args.command == "completion":
            return _completion(args)
        # floating-point warnings (overflow in a user's absurd input, say) would break the
        # one-line error contract; every such case ends in a checked, reported error
        with np.errstate(all="ignore"):
            if args.command == "plot":
                return _plot(args)
            if args.command == "paper":
                return _paper(args)
            if args.command == "validate":
                return _validate(args)
            if args.command == "advise":
                return _advise(args)
            if args.command in ("sweep", "path", "design"):
                from .studies import cli as studies_cli

                return studies_cli.run(args)
            return _analyze(args)
    except UsageError as exc:
        print(_one_line(str(exc)), file=sys.stderr)
        return 2
    except ManipulabilityError as exc:
        print(f"manip: error: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # pragma: no cover - interactive
        print("manip: interrupted (files already written are complete)", file=sys.stderr)
        return 130
    except BrokenPipeError:  # pragma: no cover - e.g. `manip analyze | head`
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
