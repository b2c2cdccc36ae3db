"""The actuation advisor: which joints to actuate or release to remove a singularity.

At an unstable or unmanipulable configuration (or anywhere over a workspace) the
advisor tries every change of the active set up to a given size —

* **actuate** passive joints (a motor where there was none),
* **release** active joints (a motor made passive), and
* **swap** (actuate some, release as many: the same number of motors) —

keeps the changes after which the mechanism is neither unstable nor unmanipulable at
every configuration considered, and ranks them: fewest changed joints first (the
minimal sets), then by the worst case of an index over the configurations (by
default the isotropy ``σ_min/σ_max`` of the velocity ellipsoid; 0 wherever the
mechanism is singular), then by its mean.

The configurations are the system's own (one, or its batch), a ``workspace``
(a batched :class:`~manipulability.system.System` of the same joints), or a
``neighbourhood``: configurations sampled around the system's ``q`` and assembled by
its general-builder :class:`~manipulability.multibody.Mechanism`. Changing which
joints are active is ``dataclasses.replace(system, active=mask)``; the Jacobians are
computed once per configuration and reused for every candidate.

Joint units are the column blocks of kind ``"joint"`` (a spherical or universal joint
is actuated as a whole); free-body joints (``floating``, ``planar``: an object or a
trunk) and contact coordinates are never candidates.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._validation import check_rtol, readonly
from .errors import InputError
from .linalg import DEFAULT_RTOL
from .system import System

__all__ = ["Advice", "Candidate", "advise", "neighbourhood"]

_MOVES = ("actuate", "release", "swap")
_INDICES = ("isotropy", "min_length")


@dataclass(frozen=True, eq=False)
class Candidate:
    """One change of the active set and how the mechanism fares after it.

    Attributes
    ----------
    actuate, release : tuple of str
        Joint blocks made active / made passive.
    active : ndarray of bool, shape (n,)
        The new active mask.
    fixes : bool
        Neither unstable nor unmanipulable at any configuration considered.
    kinds : tuple of str
        Singularity kinds after the change at the first configuration.
    worst, mean : float
        Worst case and mean of the index over the configurations (0 where singular).
    n_singular : int
        Configurations at which the mechanism is still unstable or unmanipulable.
    """

    actuate: tuple[str, ...]
    release: tuple[str, ...]
    active: NDArray[np.bool_]
    fixes: bool
    kinds: tuple[str, ...]
    worst: float
    mean: float
    n_singular: int

    @property
    def n_changes(self) -> int:
        """Number of joints whose actuation changes."""
        return len(self.actuate) + len(self.release)

    @property
    def n_active(self) -> int:
        return int(self.active.sum())

    def describe(self) -> str:
        parts = []
        if self.actuate:
            parts.append("actuate " + ", ".join(self.actuate))
        if self.release:
            parts.append("release " + ", ".join(self.release))
        return " and ".join(parts) or "no change"

    def to_dict(self) -> dict[str, Any]:
        return {"actuate": list(self.actuate), "release": list(self.release),
                "n_changes": self.n_changes, "n_active": self.n_active, "fixes": self.fixes,
                "kinds": list(self.kinds), "worst": self.worst, "mean": self.mean,
                "n_singular": self.n_singular}


@dataclass(frozen=True, eq=False)
class Advice:
    """The advisor's answer.

    Attributes
    ----------
    name : str
        The system's name.
    kinds : tuple of str
        Singularity kinds of the unchanged system at its (first) configuration.
    baseline : Candidate
        The unchanged system, scored like the candidates.
    candidates : tuple of Candidate
        Changes that remove the singularity everywhere, best first (fewest changes,
        then worst-case index, then mean); see :attr:`tried` for all.
    tried : int
        Number of active sets evaluated.
    index : str
    n_configurations : int
    notes : tuple of str
    """

    name: str
    kinds: tuple[str, ...]
    baseline: Candidate
    candidates: tuple[Candidate, ...]
    tried: int
    index: str
    n_configurations: int
    notes: tuple[str, ...] = ()

    @property
    def best(self) -> Candidate | None:
        return self.candidates[0] if self.candidates else None

    @property
    def minimal(self) -> tuple[Candidate, ...]:
        """The candidates with the fewest changes."""
        if not self.candidates:
            return ()
        k = self.candidates[0].n_changes
        return tuple(c for c in self.candidates if c.n_changes == k)

    def to_dict(self) -> dict[str, Any]:
        return {"model": self.name, "kinds": list(self.kinds), "index": self.index,
                "n_configurations": self.n_configurations, "tried": self.tried,
                "baseline": self.baseline.to_dict(),
                "candidates": [c.to_dict() for c in self.candidates],
                "notes": list(self.notes)}

    def format(self, limit: int = 10) -> str:
        """Plain-text report."""
        lines = [f"{self.name}: {', '.join(self.kinds) or 'not singular'} "
                 f"({self.n_configurations} configuration(s), index {self.index})",
                 f"  as built: worst {self.index} {self.baseline.worst:.4g}, "
                 f"singular at {self.baseline.n_singular}"]
        if not self.candidates:
            lines.append(f"  no change of up to the given size removes the singularity "
                         f"({self.tried} tried)")
        else:
            lines.append(f"  {len(self.candidates)} change(s) remove it ({self.tried} tried); "
                         "best first:")
            for c in self.candidates[:limit]:
                extra = f"; then {', '.join(c.kinds)}" if c.kinds else ""
                lines.append(f"  - {c.describe()}: worst {self.index} {c.worst:.4g}, "
                             f"mean {c.mean:.4g}, {c.n_active} motors{extra}")
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)


def _units(system: System) -> dict[str, NDArray[np.intp]]:
    """Joint blocks that may change actuation, with their columns."""
    free_types = {"floating", "planar"}
    types = {j.name: j.type for j in getattr(system.mechanism, "joints", ()) or ()
             if hasattr(j, "type")}
    blocks = system.columns_of("joint")
    if not blocks:
        return {lab: np.array([i]) for i, lab in enumerate(system.joint_labels)}
    out = {}
    for name, sl in blocks.items():
        if types.get(name) in free_types:
            continue
        cols = np.arange(sl.start, sl.stop)
        if cols.size and (system.active[cols].all() or not system.active[cols].any()):
            out[name] = cols
    return out


def _stack(systems: Sequence[System]) -> System:
    first = systems[0]
    return replace(first, J_C=np.stack([np.asarray(s.J_C) for s in systems]),
                   J_T=np.stack([np.asarray(s.J_T) for s in systems]),
                   residual=np.array([float(np.asarray(s.residual)) for s in systems]),
                   q=None if first.q is None else np.stack([np.asarray(s.q) for s in systems]),
                   extras={})


def neighbourhood(system: System, radius: float, *, samples: int = 16,
                  rng: np.random.Generator | None = None, tol: float = 1e-9) -> System:
    """Configurations around ``system.q``, assembled by its mechanism, as a batch.

    Every coordinate is perturbed uniformly within ``±radius`` and the loop closures
    solved for the passive coordinates (:meth:`Mechanism.assemble`); samples that do
    not assemble to ``tol`` are dropped. The unperturbed configuration comes first.

    Raises
    ------
    InputError
        The system has no general-builder mechanism or no ``q``.
    """
    mech = system.mechanism
    if system.q is None or not (hasattr(mech, "assemble") and hasattr(mech, "jacobians")):
        raise InputError(f"system {system.name!r} has no general-builder mechanism and "
                         "configuration to sample a neighbourhood from; pass workspace=")
    if system.batch_shape:
        raise InputError("neighbourhood: give one configuration (index the batch first)")
    gen = np.random.default_rng(0) if rng is None else rng
    q0 = np.asarray(system.q, dtype=float)
    trial = q0 + gen.uniform(-radius, radius, size=(int(samples), *q0.shape))
    asm = mech.assemble(trial, strict=False)           # one batched assembly
    keep = np.asarray(asm.converged, dtype=bool) & (np.asarray(asm.residual) <= tol)
    out = [system]
    if keep.any():   # samples that fail to assemble are dropped
        near = mech.jacobians(np.asarray(asm.q)[keep])
        out += [replace(near[i], name=system.name) for i in range(int(keep.sum()))]
    return _stack([replace(s, extras={}) for s in out])


def _score(system: System, mask: NDArray[np.bool_], index: str, rtol: float
           ) -> tuple[NDArray[np.bool_], NDArray[np.float64], tuple[str, ...]]:
    changed = replace(system, active=mask)
    res = changed.analyze(rtol=rtol)
    bad = np.asarray(res.is_unstable) | np.asarray(res.is_unmanipulable)
    e = res.velocity_ellipsoid
    with np.errstate(invalid="ignore", divide="ignore"):
        val = np.asarray(e.isotropy if index == "isotropy" else e.min_length, dtype=float)
    val = np.where(bad | ~np.isfinite(val), 0.0, val)
    first = res[(0,) * len(res.batch_shape)] if res.batch_shape else res
    kinds = tuple(sorted(k.value for k in first.kinds))
    return np.atleast_1d(bad), np.atleast_1d(val), kinds


def advise(system: System, *, workspace: System | None = None,
           neighbourhood_radius: float | None = None, samples: int = 16,
           rng: np.random.Generator | None = None, max_changes: int = 2,
           moves: Sequence[str] = _MOVES, index: str = "isotropy",
           rtol: float | None = None) -> Advice:
    """Which joints to actuate or release to remove an unstable or unmanipulable
    singularity, minimal sets first.

    Parameters
    ----------
    system : System
        One configuration or a batch (every configuration is considered).
    workspace : System, optional, keyword-only
        Other configurations of the same joints (a batch) to require and rank over,
        in addition to ``system``'s own.
    neighbourhood_radius : float, optional, keyword-only
        Also sample ``samples`` configurations within this distance in every
        coordinate (general-builder systems, :func:`neighbourhood`).
    samples : int, keyword-only
    rng : numpy.random.Generator, optional, keyword-only
    max_changes : int, keyword-only
        Largest number of joints whose actuation changes (default 2).
    moves : sequence of {"actuate", "release", "swap"}, keyword-only
    index : {"isotropy", "min_length"}, keyword-only
        Ranked by its worst case over the configurations (velocity ellipsoid with unit
        rate weights; ``min_length`` is its smallest semi-axis).
    rtol : float, optional

    Returns
    -------
    Advice
    """
    tol = check_rtol(rtol, DEFAULT_RTOL)
    for mv in moves:
        if mv not in _MOVES:
            raise InputError(f"unknown move {mv!r}; expected one of: {', '.join(_MOVES)}")
    if index not in _INDICES:
        raise InputError(f"unknown index {index!r}; expected one of: {', '.join(_INDICES)}")
    if int(max_changes) != max_changes or max_changes < 1:
        raise InputError(f"max_changes must be a positive integer; got {max_changes}")
    parts = [system] if not system.batch_shape else [system[i] for i in
                                                     np.ndindex(*system.batch_shape)]
    notes = []
    if neighbourhood_radius is not None:
        hood = neighbourhood(parts[0], float(neighbourhood_radius), samples=samples, rng=rng)
        parts += [hood[i] for i in range(1, len(hood))]
        notes.append(f"neighbourhood of radius {neighbourhood_radius:g}: "
                     f"{len(hood) - 1} of {samples} samples assembled")
    if workspace is not None:
        if workspace.n != system.n:
            raise InputError(f"workspace has {workspace.n} joint rates; the system has "
                             f"{system.n}")
        ws = [workspace] if not workspace.batch_shape else [workspace[i] for i in
                                                           np.ndindex(*workspace.batch_shape)]
        parts += [replace(w, active=system.active) for w in ws]
    stack = _stack([replace(p, extras={}) for p in parts])
    units = _units(parts[0])
    passive_units = [u for u, c in units.items() if not system.active[c].any()]
    active_units = [u for u, c in units.items() if system.active[c].all()]
    base_mask = np.asarray(system.active, dtype=bool)

    def evaluate(act: tuple[str, ...], rel: tuple[str, ...]) -> Candidate:
        mask = base_mask.copy()
        for u in act:
            mask[units[u]] = True
        for u in rel:
            mask[units[u]] = False
        bad, val, kinds = _score(stack, mask, index, tol)
        return Candidate(act, rel, readonly(mask), not bool(bad.any()), kinds,
                         float(val.min()), float(val.mean()), int(bad.sum()))

    baseline = evaluate((), ())
    found: list[Candidate] = []
    tried = 0
    for size in range(1, int(max_changes) + 1):
        combos: list[tuple[tuple[str, ...], tuple[str, ...]]] = []
        if "actuate" in moves:
            combos += [(a, ()) for a in combinations(passive_units, size)]
        if "release" in moves:
            combos += [((), r) for r in combinations(active_units, size)]
        if "swap" in moves and size % 2 == 0:
            half = size // 2
            combos += [(a, r) for a in combinations(passive_units, half)
                       for r in combinations(active_units, half)]
        for act, rel in combos:
            tried += 1
            c = evaluate(act, rel)
            if c.fixes and c.n_active > 0:
                found.append(c)
    found.sort(key=lambda c: (c.n_changes, -c.worst, -c.mean, c.describe()))
    if baseline.fixes:
        notes.append("the mechanism as built is neither unstable nor unmanipulable at the "
                     "configurations considered; the candidates are ranked alternatives")
    return Advice(system.name, baseline.kinds, baseline, tuple(found), tried, index,
                  int(np.prod(stack.batch_shape)), tuple(notes))
