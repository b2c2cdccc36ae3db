"""The ``manip`` command line (also ``python -m manipulability``).

A thin layer over the library: ``main(argv) -> int``. A user's mistake prints
one line to stderr and returns 2; nothing here shows a traceback for it.

Commands: ``analyze`` (report, text or JSON), ``plot`` (a figure of a built-in
model), ``paper`` (every example of the paper's Section IV: figures and a table),
``models`` (list the built-in models). See docs/cli.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import NoReturn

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
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    a = sub.add_parser(
        "analyze", help="analyse a mechanism (default: the built-in default model)",
        description="Velocity and force ellipsoids, singularity findings and statics.",
        epilog="examples:\n  manip analyze\n  manip analyze planar-2r --format json\n"
               "  manip analyze two-finger-weld --load 0,1\n"
               "  manip analyze my_five_bar.toml --config 0.14,1.68,2.84,-1.85",
    )
    a.add_argument("model", nargs="?", default=None,
                   help=f"built-in model name (see 'manip models'; default {models.DEFAULT}) "
                        "or a model file (.toml, .yaml, .yml)")
    a.add_argument("--config", type=_floats, default=None, metavar="Q",
                   help="model files only: joint coordinates, comma separated; the active ones "
                        "are kept and the passive ones are the initial guess of the assembly "
                        "(default: all zero)")
    a.add_argument("--format", choices=("text", "json"), default="text")
    a.add_argument("--load", type=_floats, default=None, metavar="F",
                   help="task wrench f_T, comma separated, for the statics section")
    a.add_argument("--rtol", type=float, default=None, help="relative rank tolerance (default 1e-9)")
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
    sub.add_parser("models", help="list the built-in models", description="List the built-in models.",
                   epilog="example: manip models")
    return p


_FIGURE_FORMATS = ("png", "svg", "pdf")


def _plot(args: argparse.Namespace) -> int:
    from .plot import mechanism_drawing, model_figure

    drawing = None
    if _is_model_file(args.model):
        problem = _system_from_file(args.model, args.config)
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


def _system_from_file(path: str, config: list[float] | None) -> System:
    """A model file as a System at its assembled configuration (``.mechanism`` and
    ``.q`` carry the mechanism and the assembled coordinates)."""
    from .modelfile import load_model

    mech = load_model(path)
    q0 = np.zeros(int(mech.n)) if config is None else np.asarray(config, dtype=float)
    if q0.shape != (int(mech.n),):
        raise UsageError(f"manip analyze: --config needs {int(mech.n)} joint coordinates for "
                         f"{path}; got {q0.size} (see --help)")
    assembly = mech.assemble(q0)
    system = mech.jacobians(assembly.q)
    own = getattr(mech, "name", "")
    text = getattr(mech, "description", "")
    # the model is named as the user typed it; the file's own name goes in the description
    return replace(system, name=path,
                   description=(f"{own}: {text}" if own and text else own or text or path),
                   notes=(f"assembled at q = {np.round(assembly.q, 6).tolist()} "
                          f"(closure residual {assembly.residual:.2e})",))


def _analyze(args: argparse.Namespace) -> int:
    typed = args.model or models.DEFAULT
    if _is_model_file(args.model):
        problem = _system_from_file(args.model, args.config)
    elif args.config is not None:
        raise UsageError("manip analyze: --config applies to model files; a built-in model "
                         "fixes its own configuration (see --help)")
    else:
        problem = models.get(typed)
    res = problem.analyze(rtol=args.rtol)
    statics = res.statics(np.asarray(args.load)) if args.load is not None else None
    if args.format == "json":
        doc = analysis_document(res, model=typed, description=problem.description,
                                notes=problem.notes, statics=statics,
                                reference=dict(problem.reference))
        # json escapes every control character but DEL; within a string \u007f is DEL
        _print(json.dumps(doc, indent=2).replace("\x7f", "\\u007f"))
    else:
        _print(format_analysis(res, title=f"{typed}: {problem.description}",
                               notes=problem.notes, statics=statics))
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
        if args.command is None:
            parser.print_help()
            return 2
        if args.command == "models":
            for name, summary in models.names().items():
                _print(f"{name:24s} {summary}")
            return 0
        # floating-point warnings (overflow in a user's absurd input, say) would break the
        # one-line error contract; every such case ends in a checked, reported error
        with np.errstate(all="ignore"):
            if args.command == "plot":
                return _plot(args)
            if args.command == "paper":
                return _paper(args)
            if args.command == "validate":
                return _validate(args)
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
