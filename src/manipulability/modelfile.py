"""Mechanism model files (TOML or YAML) → :class:`~manipulability.multibody.Mechanism`.

The format is documented in ``docs/models.md``. Every error is a
:class:`~manipulability.errors.ModelError` naming the key path (``joints[2].axis``),
the line where the format lets us find it, and what was expected.

TOML is read with :mod:`tomllib` (Python ≥ 3.11; on 3.10 the ``tomli`` package);
YAML needs ``pyyaml`` (the ``yaml`` extra).
"""

from __future__ import annotations

import difflib
import json
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .contacts import ContactType
from .errors import ModelError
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

__all__ = ["FORMAT_VERSION", "dumps_model", "load_model", "loads_model"]

#: The model-file format version this library reads and writes.
FORMAT_VERSION = 1

_TOP = ("format_version", "name", "description", "ground", "planar", "bodies", "joints",
        "loops", "contacts", "task", "active")
_JOINT = ("name", "type", "parent", "child", "origin", "child_origin", "axis", "axis2",
          "active")
_LOOP = ("name", "type", "parent", "child", "origin", "child_origin", "axis", "axis2")
_CONTACT = ("name", "type", "parent", "child", "point", "normal", "tangent", "child_origin",
            "mu", "torsional_mu", "motion_basis")
_TASK = ("body", "point", "components")
_POSE = ("xyz", "rpy")

LineFinder = Callable[[str], int | None]


class _Ctx:
    def __init__(self, source: str, lines: LineFinder) -> None:
        self.source = source
        self.lines = lines

    def error(self, path: str, what: str) -> ModelError:
        line = self.lines(path)
        where = f"{self.source}:{line}" if line else self.source
        return ModelError(f"{where}: {path}: {what}")


def _suggest(word: str, choices: Any) -> str:
    close = difflib.get_close_matches(str(word), list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _check_keys(ctx: _Ctx, table: Any, path: str, allowed: tuple[str, ...]) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise ctx.error(path, f"expected a table (mapping); got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            raise ctx.error(f"{path}.{key}" if path else str(key),
                            f"unknown key {key!r}{_suggest(key, allowed)}; expected one of: "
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
                        f"expected a non-empty string; got {v!r}")
    return v


def _vec(ctx: _Ctx, v: Any, path: str, size: int = 3) -> np.ndarray:
    if not isinstance(v, (list, tuple)) or len(v) != size or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        got = f"{len(v)} entries" if isinstance(v, (list, tuple)) else repr(v)
        raise ctx.error(path, f"expected a list of {size} numbers; got {got}")
    arr = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ctx.error(path, f"expected finite numbers; got {v!r}")
    return arr


def _axis(ctx: _Ctx, v: Any, path: str) -> np.ndarray:
    a = _vec(ctx, v, path)
    if np.linalg.norm(a) < 1e-12:
        raise ctx.error(path, f"an axis must have non-zero length; got {v!r}")
    return a


def _pose(ctx: _Ctx, v: Any, path: str) -> np.ndarray:
    t = _check_keys(ctx, v, path, _POSE)
    xyz = _vec(ctx, t["xyz"], f"{path}.xyz") if "xyz" in t else np.zeros(3)
    rpy = _vec(ctx, t["rpy"], f"{path}.rpy") if "rpy" in t else np.zeros(3)
    rot = (rotation_about((0.0, 0.0, 1.0), rpy[2]) @ rotation_about((0.0, 1.0, 0.0), rpy[1])
           @ rotation_about((1.0, 0.0, 0.0), rpy[0]))
    return make_transform(rot, xyz)


def _body_ref(ctx: _Ctx, table: dict[str, Any], key: str, path: str,
              known: list[str]) -> str:
    name = _str(ctx, table, key, path)
    if name not in known:
        raise ctx.error(f"{path}.{key}", f"unknown body {name!r}{_suggest(name, known)}; "
                                         f"expected one of: {', '.join(known)}")
    return name


def _type(ctx: _Ctx, table: dict[str, Any], path: str) -> str:
    kind = _str(ctx, table, "type", path)
    if kind not in JOINT_TYPES:
        raise ctx.error(f"{path}.type", f"unknown joint type {kind!r}{_suggest(kind, JOINT_TYPES)}"
                                        f"; expected one of: {', '.join(JOINT_TYPES)}")
    return kind


def _list_of_tables(ctx: _Ctx, data: dict[str, Any], key: str) -> list[Any]:
    v = data.get(key, [])
    if not isinstance(v, list):
        raise ctx.error(key, f"expected a list of tables ([[{key}]] in TOML); got "
                             f"{type(v).__name__}")
    return v


def _build(data: Any, ctx: _Ctx) -> Mechanism:
    data = _check_keys(ctx, data, "", _TOP)
    if "format_version" not in data:
        raise ctx.error("format_version", f"missing; expected format_version = "
                                          f"{FORMAT_VERSION} at the top of the file")
    fv = data["format_version"]
    if fv != FORMAT_VERSION or isinstance(fv, bool):
        raise ctx.error("format_version", f"unsupported version {fv!r}; this library "
                                          f"reads format_version = {FORMAT_VERSION}")
    ground = _str(ctx, data, "ground", "", default="ground")
    bodies = data.get("bodies", [])
    if not isinstance(bodies, list) or not all(isinstance(b, str) and b for b in bodies):
        raise ctx.error("bodies", f"expected a list of body names (strings); got {bodies!r}")
    known = [ground, *bodies]
    planar = data.get("planar", False)
    if not isinstance(planar, bool):
        raise ctx.error("planar", f"expected true or false; got {planar!r}")
    joints_raw = _list_of_tables(ctx, data, "joints")
    names = []
    for i, jt in enumerate(joints_raw):
        _check_keys(ctx, jt, f"joints[{i}]", _JOINT)
        names.append(_str(ctx, jt, "name", f"joints[{i}]"))
    active_names: set[str] = set()
    if "active" in data:
        act = data["active"]
        if not isinstance(act, list) or not all(isinstance(a, str) for a in act):
            raise ctx.error("active", f"expected a list of joint names; got {act!r}")
        for k, a in enumerate(act):
            if a not in names:
                raise ctx.error(f"active[{k}]", f"unknown joint {a!r}{_suggest(a, names)}; "
                                                f"expected one of: {', '.join(names)}")
        active_names = set(act)
    joints = []
    for i, jt in enumerate(joints_raw):
        path = f"joints[{i}]"
        kind = _type(ctx, jt, path)
        axis = _axis(ctx, jt["axis"], f"{path}.axis") if "axis" in jt else None
        axis2 = _axis(ctx, jt["axis2"], f"{path}.axis2") if "axis2" in jt else None
        active = jt.get("active", False)
        if not isinstance(active, bool):
            raise ctx.error(f"{path}.active", f"expected true or false; got {active!r}")
        kwargs: dict[str, Any] = {}
        if "origin" in jt:
            kwargs["origin"] = _pose(ctx, jt["origin"], f"{path}.origin")
        if "child_origin" in jt:
            kwargs["child_origin"] = _pose(ctx, jt["child_origin"], f"{path}.child_origin")
        try:
            joints.append(Joint(names[i], kind, _body_ref(ctx, jt, "parent", path, known),
                                _body_ref(ctx, jt, "child", path, known), axis=axis,
                                axis2=axis2, active=active or names[i] in active_names,
                                **kwargs))
        except ModelError as exc:
            if str(exc).startswith(ctx.source):
                raise
            raise ctx.error(path, str(exc)) from None
    loops = []
    for i, lt in enumerate(_list_of_tables(ctx, data, "loops")):
        path = f"loops[{i}]"
        _check_keys(ctx, lt, path, _LOOP)
        kwargs = {}
        for key in ("origin", "child_origin"):
            if key in lt:
                kwargs[key] = _pose(ctx, lt[key], f"{path}.{key}")
        try:
            loops.append(LoopClosure(
                _str(ctx, lt, "name", path), _type(ctx, lt, path),
                _body_ref(ctx, lt, "parent", path, known),
                _body_ref(ctx, lt, "child", path, known),
                axis=_axis(ctx, lt["axis"], f"{path}.axis") if "axis" in lt else None,
                axis2=_axis(ctx, lt["axis2"], f"{path}.axis2") if "axis2" in lt else None,
                **kwargs))
        except ModelError as exc:
            if str(exc).startswith(ctx.source):
                raise
            raise ctx.error(path, str(exc)) from None
    contacts = [_contact(ctx, ct, f"contacts[{i}]", known)
                for i, ct in enumerate(_list_of_tables(ctx, data, "contacts"))]
    if "task" not in data:
        raise ctx.error("task", "missing; expected a [task] table with body, point, "
                                "components")
    tt = _check_keys(ctx, data["task"], "task", _TASK)
    comps = tt.get("components", list(TASK_COMPONENTS))
    if not isinstance(comps, list) or not all(isinstance(c, str) for c in comps):
        raise ctx.error("task.components", f"expected a list of component names; got {comps!r}")
    for k, c in enumerate(comps):
        if c not in TASK_COMPONENTS:
            raise ctx.error(f"task.components[{k}]",
                            f"unknown component {c!r}{_suggest(c, TASK_COMPONENTS)}; "
                            f"expected one of: {', '.join(TASK_COMPONENTS)}")
    point = _vec(ctx, tt["point"], "task.point") if "point" in tt else np.zeros(3)
    try:
        task = Task(_body_ref(ctx, tt, "body", "task", known), point, tuple(comps))
        return Mechanism(tuple(bodies), tuple(joints), tuple(loops), task,
                         name=_str(ctx, data, "name", "", default="mechanism"),
                         description=str(data.get("description", "")), ground=ground,
                         planar=planar, contacts=tuple(contacts))
    except ModelError as exc:
        if str(exc).startswith(ctx.source):
            raise
        raise ctx.error("mechanism", str(exc)) from None


_CONTACT_TYPES = tuple(t.value for t in ContactType)


def _number(ctx: _Ctx, v: Any, path: str) -> float:
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not np.isfinite(v):
        raise ctx.error(path, f"expected a finite number; got {v!r}")
    return float(v)


def _contact(ctx: _Ctx, ct: Any, path: str, known: list[str]) -> Contact:
    ct = _check_keys(ctx, ct, path, _CONTACT)
    name = _str(ctx, ct, "name", path)
    kind = _str(ctx, ct, "type", path)
    if kind not in _CONTACT_TYPES:
        raise ctx.error(f"{path}.type", f"unknown contact type {kind!r}"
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
                                                    f"(each 6 or 3 numbers); got {cols!r}")
        size = len(cols[0]) if isinstance(cols[0], list) else 0
        if size not in (3, 6):
            raise ctx.error(f"{path}.motion_basis[0]",
                            f"expected a column of 6 (spatial) or 3 (planar) numbers; got "
                            f"{cols[0]!r}")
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
        msg = str(exc)
        prefix = f"contact {name!r}."
        if msg.startswith(prefix):
            key, _, what = msg[len(prefix):].partition(": ")
            raise ctx.error(f"{path}.{key}", what) from None
        raise ctx.error(path, msg) from None


# --------------------------------------------------------------------- lines
_PATH_RE = re.compile(r"([A-Za-z_]+)(?:\[(\d+)\])?")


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


def loads_model(text: str, *, format: str = "toml", source: str = "<string>") -> Mechanism:
    """Parse a model description.

    Parameters
    ----------
    text : str
    format : {"toml", "yaml"}
    source : str
        Name used in error messages.

    Returns
    -------
    Mechanism

    Raises
    ------
    ModelError
        Syntax errors (with the parser's line), unknown keys, wrong types or lengths,
        unknown bodies, joints or joint types, zero-length axes, missing
        ``format_version``; the message names the key path and line.
    """
    if format == "toml":
        try:
            import tomllib
        except ModuleNotFoundError:  # pragma: no cover - Python 3.10
            try:
                import tomli as tomllib  # type: ignore[no-redef, unused-ignore]
            except ModuleNotFoundError:
                raise ModelError("reading TOML model files on Python 3.10 needs tomli: "
                                 "pip install 'manipulability[toml]'") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ModelError(f"{source}: invalid TOML: {exc}") from None
        return _build(data, _Ctx(source, _toml_lines(text)))
    if format == "yaml":
        try:
            import yaml
        except ModuleNotFoundError as exc:  # pragma: no cover - extra not installed
            raise ModelError("reading YAML model files needs pyyaml: pip install "
                             "'manipulability[yaml]'") from exc
        try:
            data = yaml.safe_load(text)
            node = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as exc:
            raise ModelError(f"{source}: invalid YAML: {exc}") from None
        return _build(data, _Ctx(source, _yaml_lines(node)))
    raise ModelError(f"unknown model-file format {format!r}; expected one of: toml, yaml")


def load_model(path: str | os.PathLike[str]) -> Mechanism:
    """Read a model file; the format follows the suffix (``.toml``, ``.yaml``/``.yml``).

    Raises
    ------
    ModelError
        See :func:`loads_model`; also for an unknown suffix or a missing file.
    """
    p = Path(path)
    fmt = {".toml": "toml", ".yaml": "yaml", ".yml": "yaml"}.get(p.suffix.lower())
    if fmt is None:
        raise ModelError(f"{p}: unknown model-file suffix {p.suffix!r}; expected .toml, "
                         ".yaml or .yml")
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelError(f"{p}: cannot read the model file: {exc}") from None
    return loads_model(text, format=fmt, source=str(p))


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


def dumps_model(mech: Mechanism) -> str:
    """The TOML model file of ``mech`` (poses written as ``xyz`` + ``rpy``; exact up to
    the round trip of the roll–pitch–yaw angles, away from pitch ±90°)."""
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
    return "\n".join(out) + "\n"
