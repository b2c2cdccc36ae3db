"""Does this motion cross a singularity? Paths through a mechanism's workspace.

:func:`check_path` assembles a mechanism along a path — waypoints in task space or
in active-joint space, linear or spline, or a sampled trajectory — with warm
starts (each sample from the previous solution), classifies every sample, and
reports every change of class: a **crossing** (the path passes through an unstable
or unmanipulable singularity: located by bracketing the sign change of the
continuous indicators of :mod:`manipulability.studies.indicators`), an **enter** /
**leave** (the class changes and stays changed over an interval — passive internal
motion appearing, the path running along a singularity), and the path leaving or
re-entering the **reachable** workspace. Each event is located to ``tol`` in the
path parameter ``s`` (arc length of the waypoint polyline), with the assembled
configuration, the classes and the witness directions there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_choice, check_finite_array, check_positive
from ..errors import InputError
from ..sweep import INDICES, MechanismBuilder
from . import indicators as ind
from .source import as_builder, point_labels, solve

FloatArray = NDArray[np.float64]

__all__ = ["Event", "Path", "PathResult", "check_path", "read_trajectory"]

#: Relative tolerance of the classification at a located crossing (the indicator's
#: zero is found to near machine precision; the Jacobians there carry the assembly
#: tolerance).
CROSSING_RTOL = 1e-6


@dataclass(frozen=True)
class Path:
    """A path through point space: ``point(s)`` for ``s`` in ``[0, length]``.

    Parameters
    ----------
    waypoints : array_like, shape (W, d)
    interpolation : {"linear", "spline"}
        Piecewise linear, or a cubic spline (not-a-knot; natural for three points)
        through the waypoints; ``s`` is the chord length along the waypoints.
    samples : int or None
        Samples along the path (equally spaced in ``s``); ``None``: the waypoints
        themselves (a sampled trajectory).
    """

    waypoints: FloatArray
    interpolation: str = "linear"
    samples: int | None = 201
    knots: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        w = check_finite_array(self.waypoints, "waypoints")
        if w.ndim != 2 or len(w) < 2:
            raise InputError(f"waypoints must have shape (W, d) with W >= 2; got {w.shape}")
        check_choice(self.interpolation, ("linear", "spline"), "interpolation")
        if self.samples is not None and int(self.samples) < 2:
            raise InputError(f"samples must be at least 2; got {self.samples}")
        seg = np.linalg.norm(np.diff(w, axis=0), axis=1)
        if np.any(seg <= 0):
            raise InputError("consecutive waypoints must differ")
        object.__setattr__(self, "waypoints", w)
        object.__setattr__(self, "knots", np.concatenate([[0.0], np.cumsum(seg)]))

    @property
    def length(self) -> float:
        return float(self.knots[-1])

    def sample(self) -> FloatArray:
        """The sample parameters ``s``."""
        if self.samples is None:
            return self.knots.copy()
        return np.linspace(0.0, self.length, int(self.samples))

    def point(self, s: ArrayLike) -> FloatArray:
        """Points at parameters ``s`` (``(e,)`` → ``(e, d)``)."""
        ss = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        if self.interpolation == "linear" or len(self.waypoints) == 2:
            return np.stack([np.interp(ss, self.knots, self.waypoints[:, j])
                             for j in range(self.waypoints.shape[1])], axis=-1)
        from scipy.interpolate import CubicSpline

        bc = "natural" if len(self.waypoints) == 3 else "not-a-knot"
        return np.asarray(CubicSpline(self.knots, self.waypoints, bc_type=bc)(ss))


@dataclass(frozen=True)
class Event:
    """A change of class along a path.

    Attributes
    ----------
    kind : {"crossing", "enter", "leave", "unreachable", "reachable"}
        ``crossing``: the path passes through a singularity (regular on both sides);
        ``enter`` / ``leave``: a class starts / stops holding; ``unreachable`` /
        ``reachable``: the mechanism can no longer / can again be assembled.
    classes : tuple of str
        What appears or disappears (``"unstable"``, ``"unmanipulable"``, ``"passive
        internal motion"``); for ``crossing``, the classes at the crossing that do not
        hold before it (a strut's permanent spin is not reported again).
    s : float
        Path parameter of the event (the middle of its final bracket).
    bracket : (float, float)
        The final bracket in ``s``; its width is at most the tolerance asked.
    point : ndarray, shape (d,)
    q : ndarray, shape (n,)
        Assembled configuration at ``s`` (for ``unreachable``: at the last reachable
        end of the bracket).
    witness : dict of str to ndarray
        The findings' bases at ``s`` by class (unstable: task twists; unmanipulable:
        lost task directions; passive internal motion: joint rates).
    indicator : str or None
        The indicator whose sign change located a ``crossing``.
    """

    kind: str
    classes: tuple[str, ...]
    s: float
    bracket: tuple[float, float]
    point: FloatArray
    q: FloatArray
    witness: dict[str, FloatArray]
    indicator: str | None = None

    def describe(self, labels: tuple[str, ...] = ()) -> str:
        what = ", ".join(self.classes) or "regular"
        pt = ", ".join(f"{lab}={v:.6g}" for lab, v in zip(labels or (), self.point, strict=False))
        verb = {"crossing": f"crosses {what}", "enter": f"enters {what}",
                "leave": f"leaves {what}", "unreachable": "leaves the reachable workspace",
                "reachable": "re-enters the reachable workspace"}[self.kind]
        width = self.bracket[1] - self.bracket[0]
        return f"s = {self.s:.9g} (±{width / 2:.1e}): {verb}" + (f" at {pt}" if pt else "")

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "classes": list(self.classes), "s": self.s,
                "bracket": list(self.bracket), "point": self.point.tolist(),
                "q": self.q.tolist(), "indicator": self.indicator,
                "witness": {k: np.asarray(v).T.tolist() for k, v in self.witness.items()}}


@dataclass(frozen=True, eq=False)
class PathResult:
    """A mechanism along a path.

    Attributes
    ----------
    labels : tuple of str
        Names of the point components.
    s : ndarray, shape (N,)
    points : ndarray, shape (N, d)
    q : ndarray, shape (N, n)
    reachable : ndarray of bool, shape (N,)
    values : dict of str to ndarray, shape (N,)
        Indices at the samples (``nan`` where unreachable).
    classes : ndarray of int, shape (N,)
        Class codes (:data:`~manipulability.studies.indicators.CLASS_BITS`; ``-1``
        unreachable).
    indicators : dict of str to ndarray, shape (N,)
        Continuous, signed indicators along the path (``σ_r/σ₁`` of the indicator
        matrix with the sign carried from sample to sample): they pass through zero
        at each crossing.
    events : tuple of Event
        In order of ``s``.
    tol : float
    """

    labels: tuple[str, ...]
    s: FloatArray
    points: FloatArray
    q: FloatArray
    reachable: NDArray[np.bool_]
    values: dict[str, FloatArray]
    classes: NDArray[np.int64]
    indicators: dict[str, FloatArray]
    events: tuple[Event, ...]
    tol: float

    def crossings(self, kind: str | None = None) -> tuple[Event, ...]:
        """The events of ``kind`` (default all ``crossing`` events)."""
        k = kind or "crossing"
        return tuple(e for e in self.events if e.kind == k)

    def summary(self) -> str:
        lines = [f"{len(self.s)} samples, s in [0, {self.s[-1]:.6g}]; "
                 f"{int(self.reachable.sum())} reachable; {len(self.events)} event(s)"]
        lines += ["  " + e.describe(self.labels) for e in self.events]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        return {"labels": list(self.labels), "tol": self.tol, "n_samples": len(self.s),
                "length": float(self.s[-1]), "events": [e.to_dict() for e in self.events]}


def read_trajectory(path: str | FilePath, labels: tuple[str, ...]) -> FloatArray:
    """A sampled trajectory from a CSV or whitespace-separated text file: one sample
    a row; an optional header line names the columns (in any order, a subset of
    ``labels`` is not allowed: every component is needed)."""
    p = FilePath(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read trajectory {str(p)!r}: {exc.strerror}") from None
    rows = [ln.replace(",", " ").split() for ln in text.splitlines()
            if ln.strip() and not ln.lstrip().startswith("#")]
    if not rows:
        raise InputError(f"trajectory {str(p)!r} is empty")
    order = None
    try:
        [float(x) for x in rows[0]]
    except ValueError:
        header = rows.pop(0)
        missing = [lab for lab in labels if lab not in header]
        if missing:
            raise InputError(f"trajectory {str(p)!r}: header {header} lacks column(s) "
                             f"{missing}; expected {list(labels)}") from None
        order = [header.index(lab) for lab in labels]
    try:
        data = np.array([[float(x) for x in r] for r in rows])
    except ValueError:
        raise InputError(f"trajectory {str(p)!r}: every row must be numbers") from None
    if data.ndim != 2 or (order is None and data.shape[1] != len(labels)):
        raise InputError(f"trajectory {str(p)!r}: rows must have {len(labels)} values "
                         f"({', '.join(labels)}); got shape {data.shape}")
    return data[:, order] if order is not None else data


def _witness(analysis: Any) -> dict[str, FloatArray]:
    names = {"unstable": "unstable", "unmanipulable": "unmanipulable",
             "passive_internal_motion": "passive internal motion"}
    return {names[f.kind.value]: np.asarray(f.basis) for f in analysis.singularities
            if f.kind.value in names}


def check_path(
    source: Any,
    waypoints: ArrayLike | Path,
    *,
    over: str | None = None,
    interpolation: str = "linear",
    samples: int | None = 201,
    tol: float = 1e-6,
    q0: ArrayLike | None = None,
    indices: tuple[str, ...] = ("isotropy", "condition_number", "min_length"),
    rtol: float | None = None,
) -> PathResult:
    """Assemble a mechanism along a path and report every change of class.

    Parameters
    ----------
    source : str, path, Mechanism or MechanismBuilder
        A built-in model name, a model file, a mechanism (see
        :func:`manipulability.sweep.mechanism_builder`).
    waypoints : array_like, shape (W, d), or Path
        Points of ``over``: task components (``over="task"``, default) or active
        coordinates (``over="active"``).
    interpolation : {"linear", "spline"}
    samples : int or None
        Samples along the path (``None``: the waypoints are the samples — a sampled
        trajectory).
    tol : float
        Every event is located to a bracket of width ``<= tol`` in ``s`` (the
        path's chord length, in the units of the points).
    q0 : array_like, shape (n,), optional
        Initial guess at the path's start (it selects the assembly mode).
    indices : tuple of str
        Indices of :data:`manipulability.sweep.INDICES` to report along the path.
    rtol : float, optional
        Rank tolerance of the classification of the samples.

    Returns
    -------
    PathResult
    """
    builder = as_builder(source, over=over, q0=q0)
    labels = point_labels(builder)
    path = waypoints if isinstance(waypoints, Path) else Path(
        np.asarray(waypoints, dtype=float), interpolation, samples)
    if path.waypoints.shape[1] != builder.dim:
        raise InputError(f"waypoints must have {builder.dim} components ({', '.join(labels)}) "
                         f"for over={builder.over!r}; got {path.waypoints.shape[1]}")
    tol = check_positive(tol, "tol")
    for name in indices:
        check_choice(name, tuple(INDICES), "index")
    akw = {} if rtol is None else {"rtol": rtol}

    s = path.sample()
    pts = path.point(s)
    system, conv = solve(builder, pts, builder.q0, continuation=True)
    q = np.array(system.q)
    res = system.analyze(**akw)
    values = {name: np.where(conv, np.asarray(INDICES[name](res), dtype=float), np.nan)
              for name in indices}
    codes = np.where(conv, ind.class_codes(res), -1)
    mats = ind.indicator_matrices(system.J_C, system.J_T, system.active)
    ranks = {k: ind.generic_rank(m[conv]) if conv.any() else 0 for k, m in mats.items()}
    refs = {k: ind.reference(m, ranks[k]) for k, m in mats.items()}
    nxt = {k: ind.signed_indicator(m[1:], _take(refs[k], slice(0, -1))) for k, m in mats.items()}
    both = conv[:-1] & conv[1:]

    ctx = _Ctx(builder, path, s, q, akw, codes)
    n = len(s)
    # a sample sitting on a singularity between two regular samples of one class: the
    # crossing is bracketed by its neighbours
    on = np.zeros(n, dtype=bool)
    on[1:-1] = (conv[:-2] & conv[1:-1] & conv[2:] & (codes[:-2] == codes[2:])
                & (codes[1:-1] != codes[:-2]))
    events: list[Event] = []
    spanned = np.zeros(n - 1, dtype=bool)
    for kind, m in mats.items():
        ref = refs[kind]
        i0 = np.flatnonzero(both & (ref.margin[:-1] > 1e-6) & (nxt[kind] < 0) & ~on[1:] & ~on[:-1])
        i1 = i0 + 1
        mid = np.flatnonzero(on)
        if len(mid):
            far = ind.signed_indicator(m[mid + 1], _take(ref, mid - 1))
            hit = (far < 0) & (ref.margin[mid - 1] > 1e-6)
            spanned[mid[hit] - 1] = spanned[mid[hit]] = True
            i0, i1 = np.r_[i0, mid[hit] - 1], np.r_[i1, mid[hit] + 1]
        if len(i0):
            f_hi = ind.signed_indicator(m[i1], _take(ref, i0))
            events += ctx.crossings(kind, i0, i1, m, ref, f_hi, tol)
    # class changes that persist over an interval, and reachability
    seg = np.flatnonzero(both & (codes[:-1] != codes[1:]) & ~spanned)
    if len(seg):
        events += ctx.class_changes(seg, codes, tol)
    seg = np.flatnonzero(conv[:-1] != conv[1:])
    if len(seg):
        events += ctx.reach_changes(seg, conv, tol)
    events = _merge(sorted(events, key=lambda e: e.s), tol)
    signed = {k: _chain_sign(refs[k].margin, nxt[k], conv) for k in mats}
    return PathResult(labels, s, pts, q, conv, values, codes, signed, tuple(events), tol)


def _take(ref: ind.Reference, idx: Any) -> ind.Reference:
    return ind.Reference(ref.U[idx], ref.V[idx], ref.scale[idx], ref.margin[idx])


def _chain_sign(margin: FloatArray, nxt: FloatArray, conv: NDArray[np.bool_]) -> FloatArray:
    """``σ_r/σ₁`` along the path with a sign that flips where the indicator changes sign."""
    sign = np.ones(len(margin))
    for i in range(1, len(margin)):
        flip = conv[i] and conv[i - 1] and nxt[i - 1] < 0 and margin[i - 1] > 1e-6
        sign[i] = -sign[i - 1] if flip else sign[i - 1]
    return np.where(conv, sign * margin, np.nan)


@dataclass
class _Ctx:
    builder: MechanismBuilder
    path: Path
    s: FloatArray
    q: FloatArray
    akw: dict[str, Any]
    codes: NDArray[np.int64]

    def _at(self, i0: NDArray[np.intp], t: FloatArray, i1: NDArray[np.intp] | None = None
            ) -> tuple[Any, NDArray[np.bool_], FloatArray]:
        j = i0 + 1 if i1 is None else i1
        ss = self.s[i0] + t * (self.s[j] - self.s[i0])
        system, conv = solve(self.builder, self.path.point(ss), self.q[i0])
        return system, conv, ss

    def _event(self, kind: str, classes: tuple[str, ...], lo: float, hi: float,
               system: Any, i: int, indicator: str | None = None,
               s: float | None = None) -> Event:
        one = system[i]
        wit = _witness(one.analyze(rtol=CROSSING_RTOL)) if kind != "unreachable" else {}
        s = 0.5 * (lo + hi) if s is None else s
        return Event(kind, classes, s, (lo, hi), self.path.point(np.array([s]))[0],
                     np.array(one.q), wit, indicator)

    def crossings(self, kind: str, i0: NDArray[np.intp], i1: NDArray[np.intp], mat: FloatArray,
                  ref: ind.Reference, f_hi: FloatArray, tol: float) -> list[Event]:
        sub = _take(ref, i0)
        ds = self.s[i1] - self.s[i0]

        def fun(t: FloatArray, idx: NDArray[np.intp]) -> FloatArray:
            system, conv, _ = self._at(i0[idx], t, i1[idx])
            m = ind.indicator_matrices(system.J_C, system.J_T, system.active)[kind]
            f = ind.signed_indicator(m, _take(sub, idx))
            return np.where(conv, f, np.nan)

        f_lo = ind.signed_indicator(mat[i0], sub)
        t, a, b, _ = ind.bracket_roots(fun, f_lo, f_hi, np.minimum(tol / ds, 1e-11))
        system, _, ss = self._at(i0, t, i1)
        codes = ind.class_codes(system.analyze(rtol=CROSSING_RTOL)) & ~self.codes[i0]
        return [self._event("crossing", ind.class_names(int(codes[i])),
                            float(self.s[i0[i]] + a[i] * ds[i]),
                            float(self.s[i0[i]] + b[i] * ds[i]), system, i, kind, s=float(ss[i]))
                for i in range(len(i0))]

    def class_changes(self, seg: NDArray[np.intp], codes: NDArray[np.int64],
                      tol: float) -> list[Event]:
        start = codes[seg]

        def same(t: FloatArray, idx: NDArray[np.intp]) -> NDArray[np.bool_]:
            system, conv, _ = self._at(seg[idx], t)
            c = ind.class_codes(system.analyze(**self.akw))
            return conv & (c == start[idx])

        lo, hi = ind.bisect_change(same, len(seg),
                                   np.minimum(tol / (self.s[seg + 1] - self.s[seg]), 1.0))
        system, _, ss = self._at(seg, hi)
        new = codes[seg + 1]
        out = []
        ds = self.s[seg + 1] - self.s[seg]
        for i in range(len(seg)):
            a, b = int(start[i]), int(new[i])
            s_lo, s_hi = float(self.s[seg[i]] + lo[i] * ds[i]), float(ss[i])
            if b & ~a:
                out.append(self._event("enter", ind.class_names(b & ~a), s_lo, s_hi, system, i))
            if a & ~b:
                out.append(self._event("leave", ind.class_names(a & ~b), s_lo, s_hi, system, i))
        return out

    def reach_changes(self, seg: NDArray[np.intp], conv: NDArray[np.bool_],
                      tol: float) -> list[Event]:
        # bisect from the reachable end, warm-started there
        forward = conv[seg]
        base = np.where(forward, seg, seg + 1)
        ds = self.s[seg + 1] - self.s[seg]

        def same(t: FloatArray, idx: NDArray[np.intp]) -> NDArray[np.bool_]:
            i = seg[idx]
            tt = np.where(forward[idx], t, 1 - t)
            ss = self.s[i] + tt * ds[idx]
            _, ok = solve(self.builder, self.path.point(ss), self.q[base[idx]])
            return ok

        lo, hi = ind.bisect_change(same, len(seg), np.minimum(tol / ds, 1.0))
        tt = np.where(forward, lo, 1 - lo)
        ss = self.s[seg] + tt * ds
        system, _ = solve(self.builder, self.path.point(ss), self.q[base])
        out = []
        for i in range(len(seg)):
            a = float(self.s[seg[i]] + (lo[i] if forward[i] else 1 - hi[i]) * ds[i])
            b = float(self.s[seg[i]] + (hi[i] if forward[i] else 1 - lo[i]) * ds[i])
            out.append(self._event("unreachable" if forward[i] else "reachable", (),
                                   min(a, b), max(a, b), system, i))
        return out


def _merge(events: list[Event], tol: float) -> list[Event]:
    """An ``enter`` and a ``leave`` of the same classes within ``tol`` of each other are
    one ``crossing`` (a sample sat exactly on the singularity)."""
    out: list[Event] = []
    for e in events:
        prev = out[-1] if out else None
        if (prev is not None and prev.kind == "enter" and e.kind == "leave"
                and prev.classes == e.classes and abs(e.s - prev.s) <= 2 * tol):
            lo, hi = min(prev.bracket[0], e.bracket[0]), max(prev.bracket[1], e.bracket[1])
            out[-1] = Event("crossing", prev.classes, 0.5 * (prev.s + e.s), (lo, hi), prev.point,
                            prev.q, prev.witness, None)
            continue
        if (prev is not None and prev.kind == "crossing" and e.kind == "crossing"
                and abs(e.s - prev.s) <= 2 * tol and prev.classes == e.classes):
            continue   # one crossing found by both indicators
        out.append(e)
    return out
