"""What a study is about: a mechanism and what its points are.

Every study (map, path, design) works on a
:class:`~manipulability.sweep.MechanismBuilder` — a built-in model, a model file
or a :class:`~manipulability.multibody.Mechanism`, with ``over`` saying what a
point is (task components, active coordinates, or all coordinates). This module
turns a source into one, names the point components, and assembles the mechanism
at points from per-point initial guesses (warm starts).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..sweep import MechanismBuilder, mechanism_builder
from ..system import System

FloatArray = NDArray[np.float64]

__all__ = ["as_builder", "point_labels", "reference_point", "solve"]


def as_builder(source: Any, *, over: str | None = None, q0: ArrayLike | None = None,
               tol: float = 1e-10, max_iter: int = 100) -> MechanismBuilder:
    """A :class:`~manipulability.sweep.MechanismBuilder` for ``source`` (a built-in
    model name, a model file, a Mechanism, or a builder already, returned as is when
    ``over`` and ``q0`` agree)."""
    if isinstance(source, MechanismBuilder):
        if (over is not None and over != source.over) or q0 is not None:
            return mechanism_builder(source.mechanism, over=over or source.over,
                                     q0=source.q0 if q0 is None else q0, tol=source.tol,
                                     max_iter=source.max_iter)
        return source
    return mechanism_builder(source, over=over or "task", q0=q0, tol=tol, max_iter=max_iter)


def point_labels(builder: MechanismBuilder) -> tuple[str, ...]:
    """Names of a point's components: task components (``over="task"``), active joint
    labels (``"active"``) or every joint label (``"q"``)."""
    mech = builder.mechanism
    if builder.over == "task":
        return tuple(mech.task.components)
    labels = tuple(mech.joint_labels)
    if builder.over == "active":
        return tuple(lab for lab, a in zip(labels, mech.active_mask, strict=True) if a)
    return labels


def reference_point(builder: MechanismBuilder, q: ArrayLike | None = None) -> FloatArray:
    """The point of configuration ``q`` (default the builder's ``q0``)."""
    from ..spatial import log_rotation

    mech = builder.mechanism
    qq = np.asarray(builder.q0 if q is None else q, dtype=float)
    if builder.over == "q":
        return qq.copy()
    if builder.over == "active":
        return qq[..., np.asarray(mech.active_mask)].copy()
    pos, rot = mech.task_pose(qq)
    phi = log_rotation(np.asarray(rot))
    out = []
    for c in mech.task.components:
        src = pos if c.startswith("v") else phi
        out.append(np.asarray(src)[..., "xyz".index(c[1])])
    return np.stack(out, axis=-1)


def solve(builder: MechanismBuilder, points: ArrayLike, guess: ArrayLike | None = None, *,
          continuation: bool = False) -> tuple[System, NDArray[np.bool_]]:
    """Assemble the mechanism at ``points`` (``(E, d)``) from ``guess`` (``(E, n)`` or
    ``(n,)``; default the builder's ``q0``): the :class:`System` there (``.q`` the
    assembled coordinates) and which points converged.

    ``continuation=True`` walks the points in order, each from the previous solution
    (a path)."""
    pts = np.asarray(points, dtype=float)
    mech = builder.mechanism
    if pts.ndim != 2 or pts.shape[1] != builder.dim:
        raise InputError(f"points must have shape (E, {builder.dim}); got {pts.shape}")
    q0 = np.asarray(builder.q0 if guess is None else guess, dtype=float)
    q0 = np.broadcast_to(q0, (len(pts), int(mech.n))).copy()
    with np.errstate(all="ignore"):
        if builder.over == "q":
            system = mech.jacobians(pts)
            conv = np.asarray(system.residual) <= builder.tol
            return system, conv
        if builder.over == "active":
            asm = mech.assemble(q0, active_values=pts, tol=builder.tol,
                                max_iter=builder.max_iter, strict=False,
                                continuation=continuation)
        else:
            targets = MechanismBuilder._targets(builder, pts)
            asm = mech.assemble_task(q0, **targets, tol=builder.tol, max_iter=builder.max_iter,
                                     strict=False, continuation=continuation)
        q = np.asarray(asm.q)
        conv = np.asarray(asm.converged, dtype=bool).reshape(len(pts)) & np.all(
            np.isfinite(q), axis=-1)
        q = np.where(np.isfinite(q), q, q0)
        return mech.jacobians(q), conv
