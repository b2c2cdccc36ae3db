"""Mechanism model files (TOML or YAML) → :class:`~manipulability.multibody.Mechanism`.

The format is documented in ``docs/models.md``. Every error is a
:class:`~manipulability.errors.ModelError` naming the key path (``joints[2].axis``),
the line where the format lets us find it, and what was expected; the key path is
also carried as data, ``exc.key_path == ("joints", 2, "axis")``.

TOML is read with :mod:`tomllib` (Python ≥ 3.11; on 3.10 the ``tomli`` package);
YAML needs ``pyyaml`` (the ``yaml`` extra).
"""

from __future__ import annotations

import difflib
import json
import keyword
import math
import numbers
import os
import re
import reprlib
import stat
from collections.abc import Callable, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from .contacts import ContactType
from .errors import KeyPath, ModelError, format_key_path
from .expressions import RESERVED, ExpressionError, evaluate
from .multibody import (
    JOINT_TYPES,
    TASK_COMPONENTS,
    Contact,
    Joint,
    LoopClosure,
    Mechanism,
    Task,
)
from .spatial import make_transform, rotation_about

__all__ = ["FORMAT_VERSION", "MAX_ANGLE", "MAX_DEPTH", "MAX_FILE_BYTES", "MAX_LENGTH",
           "MAX_MESSAGE", "MAX_YAML_NODES", "ModelFile", "dumps_model", "load_model",
           "loads_model", "loads_model_file", "read_model"]

#: The model-file format version this library reads and writes.
FORMAT_VERSION = 1

# Limits on hostile (rather than wrong) model files; docs/models.md, "Limits".
#: Largest model file read, in bytes (32 MiB; a 20,000-joint chain is about 3 MB).
#: Override per call (``load_model(path, max_bytes=...)``) or, for the ``manip``
#: command, with the environment variable ``MANIPULABILITY_MAX_MODEL_BYTES``.
MAX_FILE_BYTES = 32 * 2**20
#: Deepest nesting of lists and tables (a model file needs about 5 levels).
MAX_DEPTH = 32
#: Most nodes a YAML document may have once its aliases are expanded (an alias bomb
#: stays small as text and explodes when expanded).
MAX_YAML_NODES = 1_000_000
#: Largest magnitude of a length, point coordinate, friction coefficient or basis
#: entry (1e12: beyond it no mechanism is meant, and downstream products overflow).
MAX_LENGTH = 1e12
#: Largest magnitude of an angle in radians (``rpy``): beyond it the angle's own
#: rounding (its ulp) is a visible rotation.
MAX_ANGLE = 1e3
#: Longest error message, in characters (the rest is cut and marked).
MAX_MESSAGE = 2000

_ENV_MAX_BYTES = "MANIPULABILITY_MAX_MODEL_BYTES"

_TOP = ("format_version", "name", "description", "ground", "planar", "parameters", "bodies",
        "joints", "loops", "contacts", "task", "active", "configuration")
_PARAMETER = ("value", "lower", "upper")
_JOINT = ("name", "type", "parent", "child", "origin", "child_origin", "axis", "axis2",
          "active")
_LOOP = ("name", "type", "parent", "child", "origin", "child_origin", "axis", "axis2")
_CONTACT = ("name", "type", "parent", "child", "point", "normal", "tangent", "child_origin",
            "mu", "torsional_mu", "motion_basis")
_TASK = ("body", "point", "components")
_POSE = ("xyz", "rpy")

LineFinder = Callable[[str], int | None]


class _Ctx:
    def __init__(self, source: str, lines: LineFinder, format: str = "toml") -> None:
        self.source = source
        self.lines = lines
        self.format = format
        #: The parameter values numeric expressions are evaluated over.
        self.params: dict[str, float] = {}

    def error(self, path: str | KeyPath, what: str, *, at: str | None = None) -> ModelError:
        """``source:line: path: what``; the line is that of ``at`` (default ``path``).

        ``path`` is a key path, spelled (``"joints[2].axis"``) or as a tuple
        (``("joints", 2, "axis")``); the error carries it as ``key_path``.
        """
        key_path = _parse_key_path(path) if isinstance(path, str) else tuple(path)
        text = format_key_path(key_path)
        line = self.lines(at or text) if (at or text) and len(at or text) < 1000 else None
        text = format_key_path([_short(p)[1:-1] if isinstance(p, str) and len(p) > 60 else p
                                for p in key_path])
        where = f"{self.source}:{line}" if line else self.source
        return ModelError(_cap(f"{where}: {text}: {what}" if text else f"{where}: {what}"),
                          key_path=key_path)


def _cap(message: str) -> str:
    """``message`` cut to :data:`MAX_MESSAGE` characters (marked where it was cut)."""
    if len(message) <= MAX_MESSAGE:
        return message
    return message[:MAX_MESSAGE] + f"… (message cut; {len(message) - MAX_MESSAGE} more characters)"


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 3, 8, 8, 6
_REPR.maxstring, _REPR.maxother, _REPR.maxlong = 60, 60, 40


def _short(v: Any) -> str:
    """A bounded ``repr`` of a parsed value for messages (never an expanded alias bomb
    or a megabyte string)."""
    return _REPR.repr(v)


def _choices(items: Any, limit: int = 20) -> str:
    """``a, b, c`` for messages; at most ``limit`` names, then how many more."""
    names = _unique(items)
    shown = ", ".join(_short(n)[1:-1] if len(n) > 60 else n for n in names[:limit])
    return shown + (f", … ({len(names) - limit} more)" if len(names) > limit else "")


_KEY_RE = re.compile(r"([A-Za-z_]\w*)((?:\[\d+\])*)")


def _parse_key_path(path: str) -> KeyPath:
    """``"joints[2].axis"`` → ``("joints", 2, "axis")``; ``""`` → ``()``."""
    out: list[str | int] = []
    for part in path.split(".") if path else ():
        m = _KEY_RE.fullmatch(part)
        if m is None:  # pragma: no cover - every path here is built from keys
            out.append(part)
            continue
        out.append(m.group(1))
        out.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return tuple(out)


def _unique(items: Any) -> list[str]:
    """The items as strings, each once, in their first order (for messages)."""
    return list(dict.fromkeys(str(x) for x in items))


def _suggest(word: str, choices: Any) -> str:
    """`` (did you mean 'x'?)`` for the closest choice; every choice that is exactly as
    close is named (``'prox'`` is as close to ``prox1`` as to ``prox2``)."""
    options = _unique(choices)
    if len(str(word)) > 100 or len(options) > 2000:
        return ""       # difflib is quadratic: no suggestion for huge words or lists
    close = difflib.get_close_matches(str(word), options, n=len(options) or 1)
    if not close:
        return ""

    def ratio(c: str) -> float:
        return difflib.SequenceMatcher(None, str(word), c).ratio()

    best = ratio(close[0])
    tied = [c for c in options if c in close and ratio(c) == best]
    return f" (did you mean {' or '.join(repr(c) for c in tied)}?)"


def _describe(v: Any) -> str:
    """What a parsed value is, for messages: ``the string '1e0'``, ``a table``, …"""
    if isinstance(v, bool):
        return f"the boolean {str(v).lower()}"
    if isinstance(v, int):
        text = str(v)
        if len(text) > 20:
            return f"an integer of {len(text.lstrip('-'))} digits ({text[:8]}…)"
        return f"the integer {text}"
    if isinstance(v, float):
        return f"the number {v!r}"
    if isinstance(v, str):
        return f"the string {_short(v[:40] + '…' if len(v) > 40 else v)}"
    if v is None:
        return "null (an empty value)"
    if isinstance(v, dict):
        return "a table (mapping)"
    if isinstance(v, list):
        return f"a list of {len(v)} entries"
    return f"a {type(v).__name__}"


_NUMBER_RE = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+))(?:[eE]([+-]?\d+))?")


def _string_hint(ctx: _Ctx, v: Any) -> str:
    """Why a number may have been read as a string, and how to write it."""
    if not isinstance(v, str):
        return ""
    m = _NUMBER_RE.fullmatch(v.strip())
    if not m:
        return ""
    if ctx.format == "yaml" and m.group(2) is not None:
        mant = m.group(1) if "." in m.group(1) else m.group(1) + ".0"
        exp = m.group(2) if m.group(2)[0] in "+-" else "+" + m.group(2)
        return (f" (YAML 1.1 reads a number with an exponent as a string unless it has a "
                f"decimal point and a signed exponent); write {mant}e{exp}")
    return "; write the number without quotes"


def _float(ctx: _Ctx, x: Any, path: str, what: str, got: str = "got",
           *, at: str | None = None, limit: float | None = None,
           unit: str = "a length") -> float:
    """``x`` as a finite float; else the error ``path: what; got <what x is>, <why>``
    (``got`` may name the entry: ``"entry 2 is"``). With ``limit``, a magnitude above
    it is refused here, at its key, before it overflows downstream. A string that is
    not a plain number is an expression over the file's parameters (docs/models.md,
    "Parameters")."""
    if isinstance(x, str) and _NUMBER_RE.fullmatch(x.strip()) is None:
        subject = ("the expression" if got == "got"
                   else f"{got.removesuffix(' is')}, the expression") + f" {_short(x)}"
        try:
            x = evaluate(x, ctx.params)
        except ExpressionError as exc:
            raise ctx.error(path, f"{subject}: {exc}", at=at) from None
        got = f"{subject} gives"
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ctx.error(path, f"{what}; {got} {_describe(x)}{_string_hint(ctx, x)}", at=at)
    try:
        f = float(x)
    except OverflowError:
        raise ctx.error(path, f"{what}; {got} {_describe(x)}, too large for a float (at "
                              "most about 1.8e308)", at=at) from None
    if not math.isfinite(f):
        raise ctx.error(path, f"{what}; {got} {_describe(x)}", at=at)
    if limit is not None and abs(f) > limit:
        raise ctx.error(path, f"{got} {_describe(x)}, too large for {unit} (at most "
                              f"{limit:.0e} in magnitude; docs/models.md, \"Limits\")", at=at)
    return f


def _check_keys(ctx: _Ctx, table: Any, path: str, allowed: tuple[str, ...]) -> dict[str, Any]:
    if not isinstance(table, dict):
        if not path:
            got = "an empty document" if table is None else _describe(table)
            raise ctx.error("", f"the top level must be a table (mapping) of keys "
                                f"({', '.join(allowed)}); got {got}")
        raise ctx.error(path, f"expected a table (mapping); got {_describe(table)}")
    for key in table:
        if key not in allowed:
            raise ctx.error(f"{path}.{key}" if path else str(key),
                            f"unknown key {_short(key)}{_suggest(key, allowed)}; expected one of: "
                            f"{', '.join(allowed)}")
    return table


def _str(ctx: _Ctx, table: dict[str, Any], key: str, path: str, *,
         default: str | None = None) -> str:
    if key not in table:
        if default is not None:
            return default
        raise ctx.error(f"{path}.{key}" if path else key, "missing; expected a string")
    v = table[key]
    if not isinstance(v, str) or not v:
        raise ctx.error(f"{path}.{key}" if path else key,
                        f"expected a non-empty string; got {_describe(v)}")
    return v


def _vec(ctx: _Ctx, v: Any, path: str, size: int = 3, *, limit: float | None = MAX_LENGTH,
         unit: str = "a length") -> np.ndarray:
    """A list of ``size`` finite numbers of magnitude at most ``limit``; the error names
    the first bad entry (counted from 0, like the ``[i]`` of key paths) and what it is."""
    if not isinstance(v, (list, tuple)):
        raise ctx.error(path, f"expected a list of {size} numbers; got {_describe(v)}")
    if len(v) != size:
        raise ctx.error(path, f"expected a list of {size} numbers; got {len(v)} entries")
    out = []
    for k, x in enumerate(v):
        what = (f"expected a list of {size} numbers"
                if isinstance(x, bool) or not isinstance(x, (int, float))
                else "expected finite numbers")
        out.append(_float(ctx, x, path, what, f"entry {k} is", at=f"{path}[{k}]",
                          limit=limit, unit=unit))
    return np.array(out)


def _axis(ctx: _Ctx, v: Any, path: str) -> np.ndarray:
    a = _vec(ctx, v, path, limit=None)   # a direction: normalised, any finite size
    big = float(np.max(np.abs(a)))
    # the length computed without overflow: components may reach the float maximum
    if big == 0.0 or big * float(np.linalg.norm(a / big)) < 1e-12:
        raise ctx.error(path, f"an axis must have non-zero length; got {_short(v)}")
    return a


def _pose(ctx: _Ctx, v: Any, path: str) -> np.ndarray:
    t = _check_keys(ctx, v, path, _POSE)
    xyz = _vec(ctx, t["xyz"], f"{path}.xyz") if "xyz" in t else np.zeros(3)
    rpy = (_vec(ctx, t["rpy"], f"{path}.rpy", limit=MAX_ANGLE, unit="an angle in radians")
           if "rpy" in t else np.zeros(3))
    if not rpy.any():               # the common case; exactly what the product gives
        out = np.eye(4)
        out[:3, 3] = xyz
        return out
    rot = np.eye(3)
    for k, axis in ((2, (0.0, 0.0, 1.0)), (1, (0.0, 1.0, 0.0)), (0, (1.0, 0.0, 0.0))):
        if rpy[k]:                  # a zero angle is the identity, exactly
            rot = rot @ rotation_about(axis, rpy[k])
    return make_transform(rot, xyz)


def _body_ref(ctx: _Ctx, table: dict[str, Any], key: str, path: str,
              known: dict[str, int]) -> str:
    """A body name among ``known`` (a dict, for constant-time look-ups)."""
    name = _str(ctx, table, key, path)
    if name not in known:
        raise ctx.error(f"{path}.{key}", f"unknown body {_short(name)}{_suggest(name, known)}; "
                                         f"expected one of: {_choices(known)}")
    return name


#: A location prefix at the start of a builder's message: ``joint 'q2'.child: ``,
#: ``task.components: ``, ``loops[1].name: `` (the rest is what went wrong).
_PREFIX_RE = re.compile(
    r"(?:(?:body|joint|loop|contact|mechanism) (?:'[^']*'|\"[^\"]*\")|[A-Za-z_]\w*(?:\[\d+\])*)"
    r"(?:\.[A-Za-z_]\w*(?:\[\d+\])*)*: ")


def _locate(exc: ModelError, base: KeyPath = ()) -> tuple[KeyPath, str]:
    """Key path (in the document) and text of an error raised by the
    :mod:`~manipulability.multibody` constructors.

    The place is ``exc.key_path``, relative to the object the constructor builds;
    ``base`` is that object's own path in the document (the joint's ``("joints", 1)``,
    the task's ``("task",)``, ``()`` for the mechanism). The text is the message
    without its location prefix (``joint 'q2'.child: ``), which the file error
    replaces by the document's key path and line.
    """
    msg = str(exc)
    m = _PREFIX_RE.match(msg)
    return (*base, *exc.key_path), msg[m.end():] if m else msg


def _type(ctx: _Ctx, table: dict[str, Any], path: str) -> str:
    kind = _str(ctx, table, "type", path)
    if kind not in JOINT_TYPES:
        raise ctx.error(f"{path}.type", f"unknown joint type {_short(kind)}{_suggest(kind, JOINT_TYPES)}"
                                        f"; expected one of: {', '.join(JOINT_TYPES)}")
    return kind


def _list_of_tables(ctx: _Ctx, data: dict[str, Any], key: str) -> list[Any]:
    v = data.get(key, [])
    if not isinstance(v, list):
        raise ctx.error(key, f"expected a list of tables ([[{key}]] in TOML); got "
                             f"{_describe(v)}")
    return v


_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

#: A declared parameter: its value and optional bounds (lower before upper).
Bounds = tuple[float | None, float | None]


def _read_parameters(data: Any, ctx: _Ctx, overrides: Mapping[str, float] | None
                     ) -> tuple[dict[str, float], dict[str, Bounds]]:
    """The ``[parameters]`` of a document (values, bounds), with ``overrides`` applied;
    sets ``ctx.params`` for the expressions of the rest of the file."""
    table = data.get("parameters", {}) if isinstance(data, dict) else {}
    if not isinstance(table, dict):
        raise ctx.error("parameters", f"expected a table of name = number (or name = "
                                      f"{{ value, lower, upper }}); got {_describe(table)}")
    values: dict[str, float] = {}
    bounds: dict[str, Bounds] = {}
    for name, spec in table.items():
        path = ("parameters", name)
        if not isinstance(name, str) or not _NAME_RE.fullmatch(name) or keyword.iskeyword(name):
            raise ctx.error(path, f"a parameter name is a word of letters, digits and _ "
                                  f"(not starting with a digit, not a Python keyword); got "
                                  f"{_short(name)}")
        if name in RESERVED:
            raise ctx.error(path, f"{name!r} is a function or constant of expressions; name "
                                  "the parameter otherwise")
        key = f"parameters.{name}"
        if isinstance(spec, dict):
            _check_keys(ctx, spec, key, _PARAMETER)
            if "value" not in spec:
                raise ctx.error(key, "missing value; expected { value = ..., lower = ..., "
                                     "upper = ... }")
            lim = {b: (_float(ctx, spec[b], f"{key}.{b}", "expected a finite number",
                              limit=MAX_LENGTH, unit="a parameter") if b in spec else None)
                   for b in ("lower", "upper")}
            lo, hi = lim["lower"], lim["upper"]
            if lo is not None and hi is not None and not lo < hi:
                raise ctx.error(key, f"lower ({lo!r}) must be less than upper ({hi!r})")
            spec = spec["value"]
            where = f"{key}.value"
        else:
            lo = hi = None
            where = key
        if isinstance(spec, str):
            raise ctx.error(where, f"a parameter's value is a number; got {_describe(spec)}")
        v = _float(ctx, spec, where, "expected a finite number (or a table { value, lower, "
                                     "upper })", limit=MAX_LENGTH, unit="a parameter")
        _check_bounds(ctx, path, v, lo, hi, "declared value of")
        values[name], bounds[name] = v, (lo, hi)
    if overrides is not None:
        if not isinstance(overrides, Mapping):
            raise ModelError(f"{ctx.source}: parameters= must be a mapping of name to number; "
                             f"got {type(overrides).__name__}")
        for name, v in overrides.items():
            if name not in values:
                raise ctx.error(("parameters", str(name)),
                                f"unknown parameter {_short(name)}{_suggest(name, values)}; "
                                + (f"the file declares: {_choices(values)}" if values
                                   else "the file declares no [parameters]"))
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise ctx.error(("parameters", name), f"the value given for {name!r} must be "
                                                      f"a finite number; got {_short(v)}")
            if abs(float(v)) > MAX_LENGTH:
                raise ctx.error(("parameters", name), f"the value given for {name!r}, "
                                                      f"{float(v)!r}, is too large (at most "
                                                      f"{MAX_LENGTH:.0e} in magnitude)")
            _check_bounds(ctx, ("parameters", name), float(v), *bounds[name], "value given for")
            values[name] = float(v)
    ctx.params = values
    return values, bounds


def _check_bounds(ctx: _Ctx, path: KeyPath, v: float, lo: float | None, hi: float | None,
                  what: str) -> None:
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        low = "-inf" if lo is None else repr(lo)
        high = "inf" if hi is None else repr(hi)
        raise ctx.error(path, f"the {what} {path[-1]!r}, {v!r}, is outside its bounds "
                              f"[{low}, {high}]")


def _build(data: Any, ctx: _Ctx) -> Mechanism:
    data = _expand_urdf_includes(data, ctx)
    data = _check_keys(ctx, data, "", _TOP)
    if "format_version" not in data:
        raise ctx.error("format_version", f"missing; expected format_version = "
                                          f"{FORMAT_VERSION} at the top of the file")
    fv = data["format_version"]
    if isinstance(fv, bool) or not isinstance(fv, int):
        raise ctx.error("format_version", f"expected the integer {FORMAT_VERSION} "
                                          f"(format_version = {FORMAT_VERSION}); got "
                                          f"{_describe(fv)}")
    if fv != FORMAT_VERSION:
        raise ctx.error("format_version", f"unsupported version {_describe(fv)[12:]}; this "
                                          f"library reads format_version = {FORMAT_VERSION}")
    name = _str(ctx, data, "name", "", default="mechanism")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ctx.error("description", f"expected a string; got {_describe(description)}")
    ground = _str(ctx, data, "ground", "", default="ground")
    bodies = data.get("bodies", [])
    if not isinstance(bodies, list):
        raise ctx.error("bodies", f"expected a list of body names (strings); got "
                                  f"{_describe(bodies)}")
    seen: dict[str, int] = {}
    for k, b in enumerate(bodies):
        if not isinstance(b, str) or not b:
            raise ctx.error("bodies", f"expected a list of body names (non-empty strings); "
                                      f"entry {k} is {_describe(b)}", at=f"bodies[{k}]")
        if b in seen:
            raise ctx.error(f"bodies[{k}]", f"duplicate body name {_short(b)} (also "
                                            f"bodies[{seen[b]}]); each body is listed once")
        if b == ground:
            raise ctx.error(f"bodies[{k}]", f"{_short(b)} is the ground body (ground = "
                                            f"{_short(ground)}"
                                            f"{', the default' if 'ground' not in data else ''}"
                                            ") and must not be listed among the bodies")
        if b == "ground":
            raise ctx.error(f"bodies[{k}]", f"'ground' is reserved for the fixed body (here "
                                            f"ground = {_short(ground)}); give this body "
                                            "another "
                                            "name")
        seen[b] = k
    known = dict.fromkeys([ground, *bodies], 0)
    planar = data.get("planar", False)
    if not isinstance(planar, bool):
        raise ctx.error("planar", f"expected true or false; got {_describe(planar)}")
    joints_raw = _list_of_tables(ctx, data, "joints")
    names: list[str] = []
    index: dict[str, int] = {}
    for i, jt in enumerate(joints_raw):
        _check_keys(ctx, jt, f"joints[{i}]", _JOINT)
        jname = _str(ctx, jt, "name", f"joints[{i}]")
        if jname in index:
            raise ctx.error(f"joints[{i}].name", f"duplicate name {_short(jname)} (also "
                                                 f"joints[{index[jname]}].name); "
                                                 "joints, loops and contacts need distinct "
                                                 "names")
        index[jname] = i
        names.append(jname)
    active_names: set[str] = set()
    if "active" in data:
        act = data["active"]
        if not isinstance(act, list):
            raise ctx.error("active", f"expected a list of joint names; got {_describe(act)}")
        listed: dict[str, int] = {}
        for k, a in enumerate(act):
            if not isinstance(a, str):
                raise ctx.error(f"active[{k}]", f"expected a joint name (a string); got "
                                                f"{_describe(a)}")
            if a not in index:
                raise ctx.error(f"active[{k}]", f"unknown joint {_short(a)}"
                                                f"{_suggest(a, names)}; expected one of: "
                                                f"{_choices(names)}")
            if a in listed:
                raise ctx.error(f"active[{k}]", f"joint {_short(a)} is listed twice (also "
                                                f"active[{listed[a]}]); list each active "
                                                "joint once")
            listed[a] = k
        active_names = set(act)
    joints = []
    for i, jt in enumerate(joints_raw):
        path = f"joints[{i}]"
        kind = _type(ctx, jt, path)
        parent = _body_ref(ctx, jt, "parent", path, known)
        child = _body_ref(ctx, jt, "child", path, known)
        axis = _axis(ctx, jt["axis"], f"{path}.axis") if "axis" in jt else None
        axis2 = _axis(ctx, jt["axis2"], f"{path}.axis2") if "axis2" in jt else None
        active = jt.get("active", False)
        if not isinstance(active, bool):
            raise ctx.error(f"{path}.active", f"expected true or false; got "
                                              f"{_describe(active)}")
        kwargs: dict[str, Any] = {}
        for key in ("origin", "child_origin"):
            if key in jt:
                kwargs[key] = _pose(ctx, jt[key], f"{path}.{key}")
        try:
            joints.append(Joint(names[i], kind, parent, child, axis=axis, axis2=axis2,
                                active=active or names[i] in active_names, **kwargs))
        except ModelError as exc:
            raise ctx.error(*_locate(exc, ("joints", i))) from None
    loops = []
    for i, lt in enumerate(_list_of_tables(ctx, data, "loops")):
        path = f"loops[{i}]"
        _check_keys(ctx, lt, path, _LOOP)
        lname = _str(ctx, lt, "name", path)
        kind = _type(ctx, lt, path)
        parent = _body_ref(ctx, lt, "parent", path, known)
        child = _body_ref(ctx, lt, "child", path, known)
        kwargs = {}
        for key in ("origin", "child_origin"):
            if key in lt:
                kwargs[key] = _pose(ctx, lt[key], f"{path}.{key}")
        for key in ("axis", "axis2"):
            if key in lt:
                kwargs[key] = _axis(ctx, lt[key], f"{path}.{key}")
        try:
            loops.append(LoopClosure(lname, kind, parent, child, **kwargs))
        except ModelError as exc:
            raise ctx.error(*_locate(exc, ("loops", i))) from None
    contacts = [_contact(ctx, ct, i, known)
                for i, ct in enumerate(_list_of_tables(ctx, data, "contacts"))]
    if "task" not in data:
        raise ctx.error("task", "missing; expected a [task] table with body, point, "
                                "components")
    tt = _check_keys(ctx, data["task"], "task", _TASK)
    comps = tt.get("components", list(TASK_COMPONENTS))
    if not isinstance(comps, list) or not all(isinstance(c, str) for c in comps):
        raise ctx.error("task.components", f"expected a list of component names; got "
                                           f"{_short(comps)}")
    for k, c in enumerate(comps):
        if c not in TASK_COMPONENTS:
            raise ctx.error(f"task.components[{k}]",
                            f"unknown component {_short(c)}{_suggest(c, TASK_COMPONENTS)}; "
                            f"expected one of: {', '.join(TASK_COMPONENTS)}")
    point = _vec(ctx, tt["point"], "task.point") if "point" in tt else np.zeros(3)
    body = _body_ref(ctx, tt, "body", "task", known)
    try:
        task = Task(body, point, tuple(comps))
    except ModelError as exc:
        raise ctx.error(*_locate(exc, ("task",))) from None
    try:
        return Mechanism(tuple(bodies), tuple(joints), tuple(loops), task, name=name,
                         description=description, ground=ground, planar=planar,
                         contacts=tuple(contacts))
    except ModelError as exc:
        raise ctx.error(*_locate(exc)) from None


_URDF = ("path", "prefix", "tips", "base", "pose", "active")


def _expand_urdf_includes(data: Any, ctx: _Ctx) -> Any:
    """Replace each ``[[urdf]]`` table (a URDF tree included by path, relative to the
    model file's folder, and placed by ``pose``) with the bodies and joints it
    describes, listed before the file's own (docs/models.md)."""
    if not isinstance(data, dict) or "urdf" not in data:
        return data
    from .importers.urdf import include_tables, resolve_include

    data = dict(data)
    entries = _list_of_tables(ctx, data, "urdf")
    del data["urdf"]
    bodies: list[Any] = []
    joints: list[Any] = []
    folder = Path(ctx.source).parent
    ground = data.get("ground", "ground") if isinstance(data.get("ground"), str) else "ground"
    for i, entry in enumerate(entries):
        path = f"urdf[{i}]"
        entry = _check_keys(ctx, entry, path, _URDF)
        if "path" not in entry:
            raise ctx.error(f"{path}.path", "missing; expected the path of a URDF file, "
                                            "relative to this model file")
        lists: dict[str, Any] = {}
        for key in ("tips", "active"):
            v = entry.get(key)
            if v is not None and (not isinstance(v, list)
                                  or not all(isinstance(x, str) for x in v)):
                raise ctx.error(f"{path}.{key}", f"expected a list of names; got {_describe(v)}")
            lists[key] = v
        for key in ("prefix", "base"):
            if key in entry and not isinstance(entry[key], str):
                raise ctx.error(f"{path}.{key}", f"expected a string; got "
                                                 f"{_describe(entry[key])}")
        placement = None
        if "pose" in entry:
            _pose(ctx, entry["pose"], f"{path}.pose")  # checked here, with its key path
            placement = entry["pose"]
        try:
            full = resolve_include(entry["path"], folder)
            b, j = include_tables(full, prefix=entry.get("prefix", ""), tips=lists["tips"],
                                  base=entry.get("base"), active=lists["active"],
                                  placement=placement, ground=ground)
        except ModelError as exc:
            raise ctx.error(f"{path}.path" if "URDF file" in str(exc) else path,
                            str(exc)) from None
        bodies += b
        joints += j
    for key, extra in (("bodies", bodies), ("joints", joints)):
        own = data.get(key, [])
        if isinstance(own, list):  # otherwise _build reports the file's own mistake
            data[key] = extra + own
    return data


_CONTACT_TYPES = tuple(t.value for t in ContactType)


def _number(ctx: _Ctx, v: Any, path: str) -> float:
    return _float(ctx, v, path, "expected a finite number", limit=MAX_LENGTH,
                  unit="a friction coefficient")


def _contact(ctx: _Ctx, ct: Any, index: int, known: dict[str, int]) -> Contact:
    path = f"contacts[{index}]"
    ct = _check_keys(ctx, ct, path, _CONTACT)
    name = _str(ctx, ct, "name", path)
    kind = _str(ctx, ct, "type", path)
    if kind not in _CONTACT_TYPES:
        raise ctx.error(f"{path}.type", f"unknown contact type {_short(kind)}"
                                        f"{_suggest(kind, _CONTACT_TYPES)}; expected one of: "
                                        f"{', '.join(_CONTACT_TYPES)}")
    parent = _body_ref(ctx, ct, "parent", path, known)
    child = _body_ref(ctx, ct, "child", path, known)
    kw: dict[str, Any] = {}
    for key in ("mu", "torsional_mu"):
        if key in ct:
            val = _number(ctx, ct[key], f"{path}.{key}")
            if val < 0:
                raise ctx.error(f"{path}.{key}", f"a friction coefficient must be "
                                                 f"non-negative; got {val}")
            kw[key] = val
    if "motion_basis" in ct:
        cols = ct["motion_basis"]
        if not isinstance(cols, list) or not cols:
            raise ctx.error(f"{path}.motion_basis", "expected a non-empty list of columns "
                                                    f"(each 6 or 3 numbers); got {_short(cols)}")
        size = len(cols[0]) if isinstance(cols[0], list) else 0
        if size not in (3, 6):
            raise ctx.error(f"{path}.motion_basis[0]",
                            f"expected a column of 6 (spatial) or 3 (planar) numbers; got "
                            f"{_short(cols[0])}")
        kw["motion_basis"] = np.stack([_vec(ctx, c, f"{path}.motion_basis[{k}]", size)
                                       for k, c in enumerate(cols)], axis=1)
    if "point" not in ct:
        raise ctx.error(f"{path}.point", "missing; expected the contact point (3 numbers, "
                                         "in the parent's frame)")
    point = _vec(ctx, ct["point"], f"{path}.point")
    normal = _axis(ctx, ct["normal"], f"{path}.normal") if "normal" in ct else None
    if "tangent" in ct:
        kw["tangent"] = _axis(ctx, ct["tangent"], f"{path}.tangent")
    if "child_origin" in ct:
        kw["child_origin"] = _pose(ctx, ct["child_origin"], f"{path}.child_origin")
    try:
        return Contact(name, kind, parent, child, point, normal, **kw)
    except ModelError as exc:
        raise ctx.error(*_locate(exc, ("contacts", index))) from None


# --------------------------------------------------------------------- lines
_PATH_RE = re.compile(r"([A-Za-z_]\w*)(?:\[(\d+)\])?")


def _toml_lines(text: str) -> LineFinder:
    """Best-effort line of a key path in TOML text (tomllib keeps no positions)."""
    lines = text.splitlines()

    def find(path: str) -> int | None:
        parts = [m.groups() for m in _PATH_RE.finditer(path)]
        if not parts:
            return None
        start = 0
        head, idx = parts[0]
        rest = parts[1:]
        if idx is not None and not any(re.match(rf"\s*\[\[\s*{head}\s*\]\]", s)
                                       for s in lines):
            idx = None  # an inline list (``active = [...]``): the key's own line
            rest = parts
        if idx is not None:
            count = -1
            for ln, s in enumerate(lines):
                if re.match(rf"\s*\[\[\s*{head}\s*\]\]", s):
                    count += 1
                    if count == int(idx):
                        start = ln
                        break
            else:
                return None
            if not rest:
                return start + 1
        elif rest is parts:
            pass
        elif rest and re.search(rf"^\s*\[\s*{head}\s*\]", text, re.M):
            start = next(ln for ln, s in enumerate(lines) if re.match(rf"\s*\[\s*{head}\s*\]", s))
        else:
            rest = parts
        key = rest[0][0] if rest else head
        top_level = rest is parts
        for ln in range(start, len(lines)):
            if re.match(r"\s*\[", lines[ln]) and (top_level or (ln > start and idx is not None)):
                break
            if re.match(rf"\s*{key}\s*=", lines[ln]):
                return ln + 1
        return start + 1 if idx is not None else None

    return find


def _yaml_lines(node: Any) -> LineFinder:
    def find(path: str) -> int | None:
        cur = node
        line = None
        for name, idx in (m.groups() for m in _PATH_RE.finditer(path)):
            if cur is None or not hasattr(cur, "value") or not isinstance(cur.value, list):
                return line
            nxt = None
            for item in cur.value:
                if isinstance(item, tuple) and getattr(item[0], "value", None) == name:
                    nxt = item[1]
                    line = item[0].start_mark.line + 1
                    break
            if nxt is None:
                return line
            cur = nxt
            if idx is not None:
                if isinstance(cur.value, list) and int(idx) < len(cur.value):
                    cur = cur.value[int(idx)]
                    line = cur.start_mark.line + 1
                else:
                    return line
        return line

    return find


class _DuplicateKey(Exception):
    def __init__(self, key: Any, line: int, first: int) -> None:
        super().__init__(key)
        self.key, self.line, self.first = key, line, first


class _TooDeep(Exception):
    def __init__(self, line: int) -> None:
        super().__init__(line)
        self.line = line


def _unique_key_loader(yaml: Any) -> Any:
    """A :class:`yaml.SafeLoader` that rejects a key given twice in one mapping (the
    plain loader silently keeps the last value) and nesting deeper than
    :data:`MAX_DEPTH` (the composer recurses once per level). Keys merged in with
    ``<<`` may be overridden, as YAML intends."""

    class UniqueKeyLoader(yaml.SafeLoader):  # type: ignore[misc, unused-ignore]
        _depth = 0

        def compose_node(self, parent: Any, index: Any) -> Any:
            self._depth += 1
            try:
                if self._depth > MAX_DEPTH:
                    raise _TooDeep(self.peek_event().start_mark.line + 1)
                return super().compose_node(parent, index)
            finally:
                self._depth -= 1

        def construct_mapping(self, node: Any, deep: bool = False) -> Any:
            first: dict[Any, int] = {}
            for key_node, _ in getattr(node, "value", ()):
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    continue  # the base loader reports unhashable keys
                line = key_node.start_mark.line + 1
                if key in first:
                    raise _DuplicateKey(_short(key), line, first[key])
                first[key] = line
            return super().construct_mapping(node, deep=deep)

    return UniqueKeyLoader


def _yaml_expanded_size(root: Any, source: str) -> None:
    """Refuse a YAML document whose aliases expand to more than :data:`MAX_YAML_NODES`
    nodes, or that refers to itself. Counted on the node graph (each anchored node
    once, memoised), so an alias bomb is measured without being expanded."""
    size: dict[int, int] = {}
    active: set[int] = set()
    stack: list[tuple[Any, bool]] = [(root, False)]

    def children(node: Any) -> list[Any]:
        value = getattr(node, "value", None)
        if not isinstance(value, list):
            return []
        out: list[Any] = []
        for item in value:
            out.extend(item if isinstance(item, tuple) else (item,))
        return out

    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            active.discard(key)
            total = 1 + sum(size[id(c)] for c in children(node))
            if total > MAX_YAML_NODES:
                raise ModelError(_cap(
                    f"{source}:{node.start_mark.line + 1}: the YAML document expands (through "
                    f"its aliases) to more than {MAX_YAML_NODES:,} values; refused (an alias "
                    "bomb?); docs/models.md, \"Limits\""))
            size[key] = total
            continue
        if key in size:
            continue
        if key in active:
            raise ModelError(f"{source}:{node.start_mark.line + 1}: a YAML alias refers to a "
                             "node that contains it (a recursive structure); a model file is "
                             "a tree")
        active.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in children(node) if id(c) not in size)


_TOML_SKIP = re.compile(r'"""[\s\S]*?"""(?!")|\'\'\'[\s\S]*?\'\'\'(?!\')|"(?:[^"\\\n]|\\.)*"'
                        r"|'[^'\n]*'|#[^\n]*")


def _toml_depth_check(text: str, source: str) -> None:
    """Refuse brackets nested deeper than :data:`MAX_DEPTH` (outside strings and
    comments) before :mod:`tomllib`, which recurses once per level, sees them."""
    code = _TOML_SKIP.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    raw = np.frombuffer(code.encode("utf-8", "replace"), dtype=np.uint8)
    if not raw.size:
        return
    step = (np.isin(raw, (ord("["), ord("{"))).astype(np.int32)
            - np.isin(raw, (ord("]"), ord("}"))).astype(np.int32))
    depth = np.cumsum(step)
    deep = np.flatnonzero(depth > MAX_DEPTH)
    if deep.size:
        line = int(np.count_nonzero(raw[:deep[0]] == ord("\n"))) + 1
        raise ModelError(f"{source}:{line}: lists and tables nested deeper than {MAX_DEPTH} "
                         "levels; a model file needs about 5 (docs/models.md, \"Limits\")")


def _byte_cap(max_bytes: int | None) -> int:
    """The size cap: ``max_bytes``, else ``$MANIPULABILITY_MAX_MODEL_BYTES``, else
    :data:`MAX_FILE_BYTES`."""
    if max_bytes is None:
        env = os.environ.get(_ENV_MAX_BYTES, "").strip()
        if not env:
            return MAX_FILE_BYTES
        try:
            max_bytes = int(env)
        except ValueError:
            raise ModelError(f"{_ENV_MAX_BYTES} must be a positive whole number of bytes; got "
                             f"{_short(env)}") from None
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 1:
        raise ModelError(f"max_bytes must be a positive whole number of bytes; got "
                         f"{_short(max_bytes)}")
    return max_bytes


def _too_large(source: str, size: int, cap: int) -> ModelError:
    return ModelError(f"{source}: the model file is {size:,} bytes, more than the limit of "
                      f"{cap:,} bytes; raise it with {_ENV_MAX_BYTES} or max_bytes= "
                      "(docs/models.md, \"Limits\")")


def loads_model(text: str, *, format: str = "toml", source: str = "<string>",
                max_bytes: int | None = None,
                parameters: Mapping[str, float] | None = None) -> Mechanism:
    """Parse a model description.

    Parameters
    ----------
    text : str
        A leading UTF-8 byte-order mark is ignored.
    format : {"toml", "yaml"}
    source : str
        Name used in error messages.
    max_bytes : int, optional
        Largest accepted text, in UTF-8 bytes (default
        ``$MANIPULABILITY_MAX_MODEL_BYTES``, else :data:`MAX_FILE_BYTES`).
    parameters : mapping of str to float, optional
        Values overriding the file's ``[parameters]`` (each name declared there; a
        value within the declared bounds).

    Returns
    -------
    Mechanism

    Raises
    ------
    ModelError
        Syntax errors (with the parser's line), unknown or (YAML) repeated keys, wrong
        types or lengths, numbers that are not finite floats or exceed their limit
        (:data:`MAX_LENGTH`, :data:`MAX_ANGLE`), unknown bodies, joints or joint
        types, zero-length axes, missing or non-integer ``format_version``, the
        structural errors of :class:`~manipulability.multibody.Mechanism` (duplicate
        names, bodies without a parent joint, loops between one body), and hostile
        input: text above the size cap, nesting deeper than :data:`MAX_DEPTH`, YAML
        aliases expanding beyond :data:`MAX_YAML_NODES`; malformed parameters, an
        override of an undeclared parameter or outside its bounds, an expression
        that is refused or cannot be evaluated (:mod:`manipulability.expressions`);
        the message names the key path and line and is at most :data:`MAX_MESSAGE`
        characters.
    """
    return _load(text, format, source, max_bytes, parameters, configuration=False).mechanism


def _parse(text: str, format: str, source: str, max_bytes: int | None) -> tuple[Any, _Ctx]:
    """The document of a model text, with the context its errors are reported in."""
    if not isinstance(text, str):
        raise ModelError(f"{source}: a model description is text (str); got "
                         f"{type(text).__name__}")
    cap = _byte_cap(max_bytes)
    if len(text) > cap or (4 * len(text) > cap and len(text.encode("utf-8", "replace")) > cap):
        raise _too_large(source, len(text.encode("utf-8", "replace")), cap)
    if text.startswith("\ufeff"):
        text = text[1:]      # a UTF-8 byte-order mark, as some editors write
    if format == "toml":
        try:
            import tomllib
        except ModuleNotFoundError:  # pragma: no cover - Python 3.10
            try:
                import tomli as tomllib  # type: ignore[no-redef, unused-ignore]
            except ModuleNotFoundError:
                raise ModelError("reading TOML model files on Python 3.10 needs tomli: "
                                 "pip install 'manipulability[toml]'") from None
        _toml_depth_check(text, source)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ModelError(_cap(f"{source}: invalid TOML: {exc}")) from None
        except RecursionError:  # pragma: no cover - the depth check refuses it first
            raise ModelError(f"{source}: lists and tables nested too deeply") from None
        return data, _Ctx(source, _toml_lines(text))
    if format == "yaml":
        try:
            import yaml
        except ModuleNotFoundError as exc:  # pragma: no cover - extra not installed
            raise ModelError("reading YAML model files needs pyyaml: pip install "
                             "'manipulability[yaml]'") from exc
        loader = _unique_key_loader(yaml)(text)
        try:
            node = loader.get_single_node()
            if node is not None:
                _yaml_expanded_size(node, source)
            data = None if node is None else loader.construct_document(node)
        except _DuplicateKey as exc:
            raise ModelError(_cap(f"{source}:{exc.line}: duplicate key {exc.key} (first given "
                                  f"at line {exc.first}); a mapping takes each key once")) \
                from None
        except _TooDeep as exc:
            raise ModelError(f"{source}:{exc.line}: lists and mappings nested deeper than "
                             f"{MAX_DEPTH} levels; a model file needs about 5 "
                             "(docs/models.md, \"Limits\")") from None
        except RecursionError:  # pragma: no cover - the depth cap refuses it first
            raise ModelError(f"{source}: lists and mappings nested too deeply") from None
        except yaml.YAMLError as exc:
            raise ModelError(_cap(f"{source}: invalid YAML: {exc}")) from None
        finally:
            loader.dispose()
        return data, _Ctx(source, _yaml_lines(node), "yaml")
    raise ModelError(f"unknown model-file format {_short(format)}; expected one of: toml, yaml")


def _load(text: str, format: str, source: str, max_bytes: int | None,
          parameters: Mapping[str, float] | None, *, configuration: bool) -> ModelFile:
    """Parse, read the parameters, build; with ``configuration``, read it too."""
    data, ctx = _parse(text, format, source, max_bytes)
    values, bounds = _read_parameters(data, ctx, parameters)
    mech = _build(data, ctx)
    q, assembled = _read_configuration(data, mech, ctx) if configuration else (None, False)
    return ModelFile(mech, q, assembled, source, parameters=values, bounds=bounds)


_FILE_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
               (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
               (stat.S_ISSOCK, "a socket"))


def _not_regular(source: str, mode: int) -> ModelError:
    kind = next((what for test, what in _FILE_KINDS if test(mode)), "not a regular file")
    return ModelError(f"{source}: is {kind}, not a regular file; a model file is a regular "
                      "file (.toml, .yaml or .yml)")


def _read_bounded(p: Path, cap: int) -> bytes:
    """The bytes of a regular file, at most ``cap`` (refused above): never blocks on a
    FIFO, never reads an endless device."""
    source = str(p)
    try:
        st = os.stat(p)
    except OSError as exc:
        raise ModelError(f"{source}: cannot read the model file: {exc.strerror or exc}") \
            from None
    if not stat.S_ISREG(st.st_mode):
        raise _not_regular(source, st.st_mode)
    if st.st_size > cap:
        raise _too_large(source, st.st_size, cap)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError as exc:
        raise ModelError(f"{source}: cannot read the model file: {exc.strerror or exc}") \
            from None
    try:
        st = os.fstat(fd)          # the file opened may not be the one stat()ed
        if not stat.S_ISREG(st.st_mode):
            raise _not_regular(source, st.st_mode)
        chunks: list[bytes] = []
        total = 0
        while True:
            block = os.read(fd, min(1 << 20, cap + 1 - total))
            if not block:
                break
            chunks.append(block)
            total += len(block)
            if total > cap:
                raise _too_large(source, total, cap)
        return b"".join(chunks)
    except OSError as exc:
        raise ModelError(f"{source}: cannot read the model file: {exc.strerror or exc}") \
            from None
    finally:
        os.close(fd)


def load_model(path: str | os.PathLike[str], *, max_bytes: int | None = None,
               parameters: Mapping[str, float] | None = None) -> Mechanism:
    """Read a model file; the format follows the suffix (``.toml``, ``.yaml``/``.yml``).

    Parameters
    ----------
    path : path
        A regular file (not a directory, FIFO or device), UTF-8 text (a byte-order
        mark is accepted).
    max_bytes : int, optional
        Size cap (default ``$MANIPULABILITY_MAX_MODEL_BYTES``, else
        :data:`MAX_FILE_BYTES`).
    parameters : mapping of str to float, optional
        Values overriding the file's ``[parameters]`` (see :func:`loads_model`).

    Raises
    ------
    ModelError
        See :func:`loads_model`; also for an unknown suffix, a file that cannot be read,
        is not a regular file, is larger than the cap, or is not UTF-8 text.
    """
    text, fmt, cap = _read_text(Path(path), max_bytes)
    return loads_model(text, format=fmt, source=str(path), max_bytes=cap,
                       parameters=parameters)


def _read_text(p: Path, max_bytes: int | None) -> tuple[str, str, int]:
    """The text of a model file, its format (from the suffix) and the size cap."""
    fmt = {".toml": "toml", ".yaml": "yaml", ".yml": "yaml"}.get(p.suffix.lower())
    if fmt is None:
        raise ModelError(f"{p}: unknown model-file suffix {_short(p.suffix)}; expected .toml, "
                         ".yaml or .yml")
    cap = _byte_cap(max_bytes)
    raw = _read_bounded(p, cap)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        start = exc.start + (3 if raw.startswith(b"\xef\xbb\xbf") else 0)
        line = raw[:start].count(b"\n") + 1
        raise ModelError(f"{p}:{line}: the model file is not UTF-8 text (byte "
                         f"0x{raw[start]:02x} at offset {start} cannot be decoded); "
                         "save it as UTF-8") from None
    return text, fmt, cap


def _toml_str(text: str) -> str:
    """A TOML basic string (JSON's escaping is valid TOML)."""
    return json.dumps(text, ensure_ascii=False)


def _fmt(x: float) -> str:
    return repr(float(np.round(x, 15)))


def _pose_toml(t: np.ndarray) -> str | None:
    if np.allclose(t, np.eye(4), atol=0):
        return None
    r = t[:3, :3]
    pitch = float(np.arcsin(np.clip(-r[2, 0], -1.0, 1.0)))
    roll = float(np.arctan2(r[2, 1], r[2, 2]))
    yaw = float(np.arctan2(r[1, 0], r[0, 0]))
    parts = ["xyz = [" + ", ".join(_fmt(v) for v in t[:3, 3]) + "]"]
    if abs(roll) + abs(pitch) + abs(yaw) > 0:
        parts.append("rpy = [" + ", ".join(_fmt(v) for v in (roll, pitch, yaw)) + "]")
    return "{ " + ", ".join(parts) + " }"


def dumps_model(mech: Mechanism, *, configuration: Any = None,
                assembled: bool | None = None) -> str:
    """The TOML model file of ``mech`` (poses written as ``xyz`` + ``rpy``; exact up to
    the round trip of the roll–pitch–yaw angles, away from pitch ±90°).

    Parameters
    ----------
    mech : Mechanism
    configuration : array_like, shape (n,), optional
        Written as the file's ``[configuration]``: the coordinates it is analysed at.
    assembled : bool, optional
        Whether ``configuration`` closes every loop (default: decided from its
        closure residual, below ``1e-9``).
    """
    out = [f"format_version = {FORMAT_VERSION}", f"name = {_toml_str(mech.name)}"]
    if mech.description:
        out.append(f"description = {_toml_str(mech.description)}")
    if mech.ground != "ground":
        out.append(f'ground = "{mech.ground}"')
    if mech.planar:
        out.append("planar = true")
    out.append("bodies = [" + ", ".join(f'"{b.name}"' for b in mech.bodies) + "]")
    for tag, items in (("joints", mech.joints), ("loops", mech.loops)):
        for j in items:
            out += ["", f"[[{tag}]]", f'name = "{j.name}"', f'type = "{j.type}"',
                    f'parent = "{j.parent}"', f'child = "{j.child}"']
            for key in ("origin", "child_origin"):
                s = _pose_toml(getattr(j, key))
                if s:
                    out.append(f"{key} = {s}")
            for key in ("axis", "axis2"):
                v = getattr(j, key)
                if v is not None:
                    out.append(f"{key} = [" + ", ".join(_fmt(x) for x in v) + "]")
            if isinstance(j, Joint) and j.active:
                out.append("active = true")
    for c in mech.contacts:
        out += ["", "[[contacts]]", f'name = "{c.name}"', f'type = "{c.kind}"',
                f'parent = "{c.parent}"', f'child = "{c.child}"',
                "point = [" + ", ".join(_fmt(x) for x in c.point) + "]",
                "normal = [" + ", ".join(_fmt(x) for x in c.normal) + "]"]
        if c.tangent is not None:
            out.append("tangent = [" + ", ".join(_fmt(x) for x in c.tangent) + "]")
        s = _pose_toml(c.child_origin)
        if s:
            out.append(f"child_origin = {s}")
        for key in ("mu", "torsional_mu"):
            v = getattr(c.model, key)
            if v is not None:
                out.append(f"{key} = {_fmt(v)}")
        if c.model.kind is ContactType.CUSTOM:
            cols = ["[" + ", ".join(_fmt(x) for x in col) + "]"
                    for col in np.asarray(c.model.motion_basis).T]
            out.append("motion_basis = [" + ", ".join(cols) + "]")
    t = mech.task
    out += ["", "[task]", f'body = "{t.body}"',
            "point = [" + ", ".join(_fmt(x) for x in t.point) + "]",
            "components = [" + ", ".join(f'"{c}"' for c in t.components) + "]"]
    if configuration is not None:
        out += _configuration_toml(mech, configuration, assembled)
    return "\n".join(out) + "\n"


# ------------------------------------------------------------ configurations
def _configuration_toml(mech: Mechanism, configuration: Any, assembled: bool | None
                        ) -> list[str]:
    q = mech.check_q(configuration, "configuration")
    if q.ndim != 1:
        raise ModelError(f"configuration must be one configuration of shape ({mech.n},); "
                         f"got shape {q.shape}")
    if assembled is None:
        assembled = max(mech.residual(q).values(), default=0.0) < 1e-9
    return ["", "[configuration]",
            "# one coordinate per joint rate, in the order: " + ", ".join(mech.joint_labels),
            "q = [" + ", ".join(_fmt(x) for x in q) + "]",
            f"assembled = {'true' if assembled else 'false'}"]


class ModelFile:
    """A model file read whole: the mechanism and the configuration it carries.

    Attributes
    ----------
    mechanism : Mechanism
    configuration : ndarray, shape (n,), or None
        The file's ``[configuration] q`` (None when the file has none).
    assembled : bool
        Whether the file says the configuration closes every loop (else it is an
        initial guess of the assembly).
    source : str
    parameters : mapping of str to float
        The parameter values the mechanism was built with (the file's
        ``[parameters]`` with the overrides applied); read-only, empty when the file
        declares none.
    bounds : mapping of str to (float or None, float or None)
        Each parameter's declared ``(lower, upper)`` (None where not declared).
    """

    __slots__ = ("assembled", "bounds", "configuration", "mechanism", "parameters", "source")

    def __init__(self, mechanism: Mechanism, configuration: np.ndarray | None,
                 assembled: bool, source: str, *,
                 parameters: Mapping[str, float] | None = None,
                 bounds: Mapping[str, Bounds] | None = None) -> None:
        self.mechanism = mechanism
        self.configuration = configuration
        self.assembled = assembled
        self.source = source
        self.parameters: Mapping[str, float] = MappingProxyType(dict(parameters or {}))
        self.bounds: Mapping[str, Bounds] = MappingProxyType(
            {k: (bounds or {}).get(k, (None, None)) for k in self.parameters})

    def default_configuration(self) -> np.ndarray:
        """The configuration to analyse at when none is given: the file's when it
        assembles, else a deterministic search
        (:func:`manipulability.configurations.default_configuration`)."""
        from .configurations import default_configuration

        return default_configuration(self.mechanism, self.configuration,
                                     assembled=self.assembled)

    def __repr__(self) -> str:
        conf = "none" if self.configuration is None else (
            "assembled" if self.assembled else "guess")
        return f"ModelFile({self.mechanism.name!r}, configuration={conf}, source={self.source!r})"


def _read_configuration(data: Any, mech: Mechanism, ctx: _Ctx
                        ) -> tuple[np.ndarray | None, bool]:
    if not isinstance(data, dict) or "configuration" not in data:
        return None, False
    table = _check_keys(ctx, data["configuration"], "configuration", ("q", "assembled"))
    if "q" not in table:
        raise ctx.error("configuration", "missing q: one coordinate per joint rate")
    raw = table["q"]
    if not isinstance(raw, list):
        raise ctx.error("configuration.q", f"expected a list of {mech.n} numbers; got "
                                           f"{_describe(raw)}")
    if len(raw) != mech.n:
        raise ctx.error("configuration.q", f"expected {mech.n} numbers (one per joint rate: "
                                           f"{', '.join(mech.joint_labels)}); got {len(raw)}")
    q = np.array([_number(ctx, v, f"configuration.q[{i}]") for i, v in enumerate(raw)])
    assembled = table.get("assembled", False)
    if not isinstance(assembled, bool):
        raise ctx.error("configuration.assembled", f"expected true or false; got "
                                                   f"{_describe(assembled)}")
    return q, assembled


def loads_model_file(text: str, *, format: str = "toml", source: str = "<string>",
                     max_bytes: int | None = None,
                     parameters: Mapping[str, float] | None = None) -> ModelFile:
    """Parse a model description with its ``[configuration]`` and the parameter values
    it was built with (errors as :func:`loads_model`, and a malformed configuration
    names its key path)."""
    return _load(text, format, source, max_bytes, parameters, configuration=True)


def read_model(path: str | os.PathLike[str], *, max_bytes: int | None = None,
               parameters: Mapping[str, float] | None = None) -> ModelFile:
    """Read a model file with its configuration and parameters (:class:`ModelFile`);
    errors as :func:`load_model`."""
    text, fmt, cap = _read_text(Path(path), max_bytes)
    return loads_model_file(text, format=fmt, source=str(path), max_bytes=cap,
                            parameters=parameters)
