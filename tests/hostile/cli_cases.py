"""Malformed command lines: each must exit 2 with one line on stderr naming the fault,
no traceback, no hang, and no file written outside the current folder.

``CLI_CASES``: ``(id, argv, words)``. ``{model}`` in an argument is replaced by the path
of a valid planar model file, ``{fifo}``, ``{dir}``, ``{zero}`` by special files, and
``{hostile}`` by a model file whose name is ``../../escaped``.
"""

from __future__ import annotations

CLI_CASES: list[tuple[str, list[str], tuple[str, ...]]] = [
    ("no such command", ["frobnicate"], ("invalid choice",)),
    ("unknown option", ["analyze", "--frob"], ("unrecognized arguments",)),
    ("unknown model", ["analyze", "nope"], ("unknown model 'nope'",)),
    ("unknown model escape", ["analyze", "\x1b[2Jx"], ("unknown model",)),
    ("model name huge", ["analyze", "x" * 100_000], ("unknown model",)),
    ("format choice", ["analyze", "--format", "yaml"], ("invalid choice",)),
    ("rtol text", ["analyze", "--rtol", "tight"], ("invalid float value",)),
    ("rtol nan", ["analyze", "--rtol", "nan"], ("rtol",)),
    ("rtol inf", ["analyze", "--rtol", "inf"], ("rtol",)),
    ("rtol one", ["analyze", "--rtol", "1"], ("rtol",)),
    ("rtol negative", ["analyze", "--rtol=-1e-9"], ("rtol",)),
    ("load text", ["analyze", "--load", "a,b"], ("expected numbers",)),
    ("load nan", ["analyze", "planar-2r", "--load", "nan,0"], ("f_T", "nan")),
    ("load inf", ["analyze", "planar-2r", "--load", "1e999,0"], ("f_T", "inf")),
    ("load huge", ["analyze", "planar-2r", "--load", "1e308,0"], ("f_T", "too large")),
    ("load wrong size", ["analyze", "planar-2r", "--load", "1,2,3"], ("--load needs 2",)),
    ("config for builtin", ["analyze", "planar-2r", "--config", "0,0"], ("--config applies",)),
    ("config wrong count", ["analyze", "{model}", "--config", "1,2,3"], ("--config needs 2",)),
    ("config nan", ["analyze", "{model}", "--config", "nan,0"], ("finite",)),
    ("config text", ["analyze", "{model}", "--config", "x,y"], ("expected numbers",)),
    ("model file missing", ["analyze", "missing.toml"], ("cannot read",)),
    ("model file bad suffix", ["analyze", "model.json"], ("unknown model", "model.json")),
    ("model path bad suffix", ["analyze", "./model.json"], ("unknown model-file suffix",)),
    ("validate fifo", ["validate", "{fifo}"], ("FIFO",)),
    ("validate dev zero", ["validate", "{zero}"], ("character device",)),
    ("validate directory", ["validate", "{dir}"], ("is a directory",)),
    ("analyze fifo", ["analyze", "{fifo}"], ("FIFO",)),
    ("plot fifo", ["plot", "{fifo}"], ("FIFO",)),
    ("validate missing", ["validate", "nope.yaml"], ("cannot read",)),
    ("validate no argument", ["validate"], ("required",)),
    ("plot no argument", ["plot"], ("required",)),
    ("plot unknown", ["plot", "nope"], ("unknown model",)),
    ("plot bad format", ["plot", "planar-2r", "--format", "gif"], ("invalid choice",)),
    ("plot output suffix", ["plot", "planar-2r", "-o", "x.jpg"], ("cannot tell the format",)),
    ("plot output missing folder", ["plot", "planar-2r", "-o", "no/such/dir/x.png"],
     ("does not exist",)),
    ("plot dpi zero", ["plot", "planar-2r", "--dpi", "0"], ("--dpi",)),
    ("plot dpi huge", ["plot", "planar-2r", "--dpi", "100000"], ("--dpi",)),
    ("plot dpi text", ["plot", "planar-2r", "--dpi", "high"], ("invalid int value",)),
    ("plot config builtin", ["plot", "planar-2r", "--config", "0"], ("--config applies",)),
    ("plot hostile name wrong config", ["plot", "{hostile}", "--config", "1,2,3"], ("--config",)),
    ("paper bad format", ["paper", "--format", "gif"], ("invalid choice",)),
    ("paper dpi text", ["paper", "--dpi", "x"], ("invalid int value",)),
    ("paper outdir is a file", ["paper", "{model}"], ("cannot create output folder",)),
    ("paper outdir under a file", ["paper", "{model}/sub"], ("cannot create output folder",)),
]
