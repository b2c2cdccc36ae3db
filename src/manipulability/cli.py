"""The ``manip`` command line (also ``python -m manipulability``).

A thin layer over the library: ``main(argv) -> int``. A user's mistake prints
one line to stderr and returns 2; nothing here shows a traceback for it.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import NoReturn

import numpy as np

from . import models
from .errors import ManipulabilityError
from .report import analysis_document, format_analysis

__all__ = ["main"]


class UsageError(Exception):
    """A command-line mistake (exit code 2)."""


class _Parser(argparse.ArgumentParser):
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
                epilog="example: manip analyze --format json")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    a = sub.add_parser(
        "analyze", help="analyse a mechanism (default: the built-in default model)",
        description="Velocity and force ellipsoids, singularity findings and statics.",
        epilog="examples: manip analyze; manip analyze planar-2r --format json; "
               "manip analyze two-finger-weld --load 0,1",
    )
    a.add_argument("model", nargs="?", default=None,
                   help=f"built-in model name (see 'manip models'; default {models.DEFAULT})")
    a.add_argument("--format", choices=("text", "json"), default="text")
    a.add_argument("--load", type=_floats, default=None, metavar="F",
                   help="task wrench f_T, comma separated, for the statics section")
    a.add_argument("--rtol", type=float, default=None, help="relative rank tolerance (default 1e-9)")
    sub.add_parser("models", help="list the built-in models", description="List the built-in models.",
                   epilog="example: manip models")
    return p


def _analyze(args: argparse.Namespace) -> int:
    problem = models.get(args.model or models.DEFAULT)
    res = problem.analyze(rtol=args.rtol)
    statics = res.statics(np.asarray(args.load)) if args.load is not None else None
    if args.format == "json":
        doc = analysis_document(res, model=problem.name, description=problem.description,
                                notes=problem.notes, statics=statics, reference=problem.reference)
        print(json.dumps(doc, indent=2))
    else:
        print(format_analysis(res, title=f"{problem.name}: {problem.description}",
                              notes=problem.notes, statics=statics))
    return 0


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
                print(f"{name:24s} {summary}")
            return 0
        return _analyze(args)
    except UsageError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except ManipulabilityError as exc:
        print(f"manip: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # pragma: no cover - e.g. `manip analyze | head`
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
