"""The per-configuration multibody kinematics, kept as an independent oracle.

This is the implementation of :class:`manipulability.multibody.Mechanism` as it was
before the compiled, batched model (``manipulability.multibody.compiled``): the
tree walked in Python for one configuration at a time, poses as 4×4 matrices, the
SE(3) right Jacobian from a 12×12 matrix exponential. Tests compare the compiled
path with it; the benchmark runner times it as the per-configuration baseline.
It is a test helper and is not shipped.

Use ``ReferenceMechanism(mech)``: it reads the description (joints, loops,
contacts, task, coordinate layout) from ``mech`` and computes everything itself.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from manipulability._validation import PLANAR_MOTION_RTOL, ROTATION_ATOL, check_vector, readonly
from manipulability.analysis import Analysis, analyze
from manipulability.errors import AssemblyError, InputError, ModelError
from manipulability.multibody.core import (
    JOINT_DOF,
    TASK_COMPONENTS,
    LoopClosure,
    Mechanism,
    plane_basis,
)
from manipulability.spatial import check_rotation, exp_twist, log_transform, make_transform

FloatArray = NDArray[np.float64]
_PLANAR_IDX = np.array([2, 3, 4])

__all__ = ["ReferenceMechanism"]


@dataclass(frozen=True, eq=False)
class ReferenceJacobians:
    """``J_C``, ``J_T`` and the active mask of a mechanism at one configuration.

    Attributes
    ----------
    J_C : ndarray, shape (k, n)
        Loop-closure constraints, loop after loop (``loop_rows``), then the contact
        constraints, contact after contact (``contact_rows``).
    J_T : ndarray, shape (m, n)
    active : ndarray of bool, shape (n,)
    q : ndarray, shape (n,)
        The configuration.
    loop_rows : dict of str to slice
        Rows of ``J_C`` belonging to each loop.
    joint_columns : dict of str to slice
        Columns (joint rates) of each joint.
    contact_rows : dict of str to slice
        Rows of ``J_C`` belonging to each contact (after the loops; 6 per contact, 3 in
        a planar mechanism): its relative twist in contact-frame axes ``[ω; v]``
        (planar ``[ω, v_t, v_n]``) minus the allowed motions.
    contact_columns : dict of str to slice
        Columns of each contact's (passive) relative-motion rates, after the joints.
    joint_labels : tuple of str, length n
    task_labels : tuple of str, length m
    residual : float
        Norm of the closure residual at ``q`` (the Jacobians describe an assembled
        mechanism only when it is small).
    """

    J_C: FloatArray
    J_T: FloatArray
    active: NDArray[np.bool_]
    q: FloatArray
    loop_rows: Mapping[str, slice]
    joint_columns: Mapping[str, slice]
    joint_labels: tuple[str, ...]
    task_labels: tuple[str, ...]
    residual: float
    contact_rows: Mapping[str, slice] = field(default_factory=dict)
    contact_columns: Mapping[str, slice] = field(default_factory=dict)

    def analyze(self, **kwargs: Any) -> Analysis:
        """:func:`manipulability.analyze` on these matrices (task labels filled in)."""
        kwargs.setdefault("task_labels", self.task_labels)
        return analyze(self.J_C, self.J_T, self.active, **kwargs)



@dataclass(frozen=True, eq=False)
class ReferenceAssembly:
    """Result of :meth:`Mechanism.assemble`.

    Attributes
    ----------
    q : ndarray, shape (n,)
        Assembled configuration (active coordinates as requested).
    residual : float
        Euclidean norm of the closure residual at ``q``.
    loop_residuals : dict of str to float
    iterations : int
    """

    q: FloatArray
    residual: float
    loop_residuals: Mapping[str, float]
    iterations: int



class ReferenceMechanism:
    """Per-configuration kinematics of ``mech`` (the pre-compiled implementation)."""

    def __init__(self, mech: Mechanism) -> None:
        self.mech = mech

    def __getattr__(self, name: str) -> Any:
        # the description and its layout (joints, loops, columns, labels, check_q)
        return getattr(self.mech, name)

    def _contact_rows(self, start: int) -> dict[str, slice]:
        out: dict[str, slice] = {}
        r = start
        for c in self.contacts:
            k = 3 if self.planar else 6
            out[c.name] = slice(r, r + k)
            r += k
        return out

    def _loop_rows(self) -> dict[str, slice]:
        out: dict[str, slice] = {}
        r = 0
        for lp in self.loops:
            k = 3 - JOINT_DOF[lp.type] if self.planar else lp.n_constraints
            k = max(k, 0)
            out[lp.name] = slice(r, r + k)
            r += k
        return out


    def _tree(self, q: FloatArray) -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
        """World poses and world Jacobians (linear part at the world origin) of bodies."""
        cols = self.joint_columns
        poses: dict[str, FloatArray] = {self.ground: np.eye(4)}
        jacs: dict[str, FloatArray] = {self.ground: np.zeros((6, self.n))}
        for i in self._order:
            j = self.joints[i]
            t_joint = poses[j.parent] @ j.origin
            m, s = _joint_motion(j.type, j.axis, j.axis2, q[cols[j.name]])
            poses[j.child] = t_joint @ m @ _inv(j.child_origin)
            jac = jacs[j.parent].copy()
            if j.dof:
                r = t_joint[:3, :3]
                p = t_joint[:3, 3]
                w = r @ s[:3]
                v = r @ s[3:] + np.cross(p, w, axis=0)
                jac[:3, cols[j.name]] += w
                jac[3:, cols[j.name]] += v
            jacs[j.child] = jac
        return poses, jacs


    def forward(self, q: ArrayLike) -> dict[str, FloatArray]:
        """World pose of every body (ground included)."""
        return self._tree(self.check_q(q))[0]

    def body_jacobian(self, q: ArrayLike, body: str, *,
                      point: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
        """World twist Jacobian of ``body``, linear part at ``point`` (body frame)."""
        poses, jacs = self._tree(self.check_q(q))
        p = poses[body][:3, :3] @ np.asarray(point, dtype=float) + poses[body][:3, 3]
        return _shift(jacs[body], p)

    def _closure(self, q: FloatArray) -> tuple[FloatArray, FloatArray, dict[str, FloatArray],
                                                dict[str, FloatArray], list[tuple[FloatArray,
                                                                                   FloatArray]]]:
        """Residual ``r`` (spatial rows), its Jacobian ``D``, world poses and body
        Jacobians, and per loop ``(W in world axes, relative twist in world axes)``."""
        poses, jacs = self._tree(q)
        rs: list[FloatArray] = []
        ds: list[FloatArray] = []
        parts: list[tuple[FloatArray, FloatArray]] = []
        for lp in self.loops:
            fa = poses[lp.parent] @ lp.origin
            fb = poses[lp.child] @ lp.child_origin
            r, w = _cut_residual(lp, fa, fb)
            # relative twist of child w.r.t. parent, at fb's origin, world axes
            rel = _shift(jacs[lp.child] - jacs[lp.parent], fb[:3, 3])
            ra = fa[:3, :3]
            w_world = np.hstack([w[:, :3] @ ra.T, w[:, 3:] @ ra.T])
            rs.append(r)
            ds.append(w_world @ rel)
            parts.append((w_world, rel))
        ccols = self.contact_columns
        for c in self.contacts:
            fa = poses[c.parent] @ c.origin
            fb = poses[c.child] @ c.child_origin
            sl = ccols[c.name]
            r, dw = _contact_residual(c.basis, fa, fb, q[sl])
            # relative twist of child w.r.t. parent at fb's origin, in fb's axes
            rel = _shift(jacs[c.child] - jacs[c.parent], fb[:3, 3])
            rb = fb[:3, :3]
            dc = np.vstack([rb.T @ rel[:3], rb.T @ rel[3:]])
            dc[:, sl] += dw
            rs.append(r)
            ds.append(dc)
        r = np.concatenate(rs) if rs else np.zeros(0)
        d = np.vstack(ds) if ds else np.zeros((0, self.n))
        return r, d, poses, jacs, parts


    def residual(self, q: ArrayLike) -> dict[str, float]:
        """Norm of each loop's and each contact's closure residual at ``q`` (position
        in length units, orientation in radians)."""
        qq = self.check_q(q)
        r = self._closure(qq)[0]
        out: dict[str, float] = {}
        i = 0
        for lp in self.loops:
            k = lp.n_constraints
            out[lp.name] = float(np.linalg.norm(r[i:i + k]))
            i += k
        for c in self.contacts:
            out[c.name] = float(np.linalg.norm(r[i:i + 6]))
            i += 6
        return out


    def jacobians(self, q: ArrayLike) -> ReferenceJacobians:
        """``J_C``, ``J_T`` and the active mask at ``q``.

        Parameters
        ----------
        q : array_like, shape (n,)
            Should be assembled (see :meth:`assemble`); the residual is reported.

        Returns
        -------
        ReferenceJacobians
        """
        qq = self.check_q(q)
        r, d, poses, jacs, parts = self._closure(qq)
        rows = self._loop_rows()
        n_loop_rows = sum(lp.n_constraints for lp in self.loops)
        if self.planar:
            self._check_planar(jacs)
            blocks = [_planar_rows(w, rel, rows[lp.name].stop - rows[lp.name].start)
                      for lp, (w, rel) in zip(self.loops, parts, strict=True)]
            for i in range(len(self.contacts)):
                blocks.append(d[n_loop_rows + 6 * i + _CONTACT_PLANAR_ROWS])
            jc = np.vstack(blocks) if blocks else np.zeros((0, self.n))
        else:
            jc = d
        start = max((sl.stop for sl in rows.values()), default=0)
        crows = self._contact_rows(start)
        t = self.task
        tb = poses[t.body]
        point = tb[:3, :3] @ t.point + tb[:3, 3]
        full = _shift(jacs[t.body], point)
        jt = full[[TASK_COMPONENTS.index(c) for c in t.components]]
        return ReferenceJacobians(
            readonly(jc), readonly(jt), readonly(self.active_mask, dtype=bool),
            readonly(qq), dict(rows), self.joint_columns, self.joint_labels,
            tuple(t.components), float(np.linalg.norm(r)), crows, self.contact_columns,
        )

    def _check_planar(self, jacs: Mapping[str, FloatArray]) -> None:
        for b, jac in jacs.items():
            out = jac[[0, 1, 5]]
            if np.max(np.abs(out), initial=0.0) > PLANAR_MOTION_RTOL * max(1.0, np.max(np.abs(jac),
                                                                          initial=0.0)):
                raise ModelError(f"mechanism {self.name!r} is declared planar but body {b!r} "
                                 "moves out of the xy plane (its twist has wx, wy or vz "
                                 "components); joint axes must be along z (revolute) or "
                                 "in the xy plane (prismatic)")


    def assemble(self, q: ArrayLike, *, active_values: ArrayLike | None = None,
                 tol: float = 1e-10, max_iter: int = 100) -> ReferenceAssembly:
        """Solve the loop closures for the passive coordinates.

        Damped Gauss–Newton (Levenberg–Marquardt) on the closure residual, with the
        passive columns of its Jacobian; the active coordinates stay fixed. Spherical
        and floating joints are updated on the rotation group (``R ← exp(δ) R``).
        Contact coordinates are passive and solved with the rest.

        Parameters
        ----------
        q : array_like, shape (n,)
            Initial guess (passive coordinates) and active coordinates.
        active_values : array_like, shape (n_a,), optional
            Values of the active coordinates, replacing those of ``q`` (in the order
            of the coordinates).
        tol : float
            Convergence threshold on the residual norm.
        max_iter : int

        Returns
        -------
        Assembly

        Raises
        ------
        AssemblyError
            When the residual cannot be brought below ``tol`` (the active values are
            outside the workspace, or the initial guess is too far); the message
            gives the remaining residual of each loop.
        """
        x = self.check_q(q).copy()
        act = self.active_mask
        if active_values is not None:
            labels = [lab for lab, a in zip(self.joint_labels, act, strict=False) if a]
            av = check_vector(active_values, "active_values", size=int(act.sum()),
                              labels=labels)
            x[act] = av
        pas = ~act
        with np.errstate(all="ignore"):
            r, d = self._closure(x)[:2]
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(d))):
            raise AssemblyError(
                f"mechanism {self.name!r} cannot be assembled from these coordinates: the "
                "closure residual is not finite there (coordinates far too large?)")
        cost = float(r @ r)
        lam = 1e-6
        it = 0
        while it < max_iter and np.sqrt(cost) > tol:
            it += 1
            a = d[:, pas]
            g = a.T @ r
            h = a.T @ a
            scale = max(float(np.max(np.diag(h), initial=0.0)), 1.0)
            improved = False
            for _ in range(30):
                step = -np.linalg.solve(h + lam * scale * np.eye(h.shape[0]), g)
                trial = self._step(x, pas, step)
                rt, dt = self._closure(trial)[:2]
                ct = float(rt @ rt)
                if ct < cost:
                    x, r, d, cost = trial, rt, dt, ct
                    lam = max(lam / 10.0, 1e-12)
                    improved = True
                    break
                lam *= 10.0
            if not improved:
                break
        res = self.residual(x)
        total = float(np.sqrt(cost))
        if not total <= tol:
            worst = ", ".join(f"{k}: {v:.3g}" for k, v in res.items())
            raise AssemblyError(
                f"mechanism {self.name!r} cannot be assembled at these active values: "
                f"closure residual {total:.3g} > tol {tol:.3g} after {it} iterations "
                f"(per loop: {worst}); the active values may be outside the workspace, "
                "or the initial guess is too far from an assembly")
        return ReferenceAssembly(readonly(x), total, res, it)


    def task_pose(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """World position of the task point and world rotation of the task body at ``q``."""
        poses, _ = self._tree(self.check_q(q))
        tb = poses[self.task.body]
        point = tb[:3, :3] @ np.asarray(self.task.point, dtype=float) + tb[:3, 3]
        return readonly(point), readonly(tb[:3, :3])


    def assemble_task(self, q: ArrayLike, *, position: ArrayLike | None = None,
                      rotation: ArrayLike | None = None, tol: float = 1e-10,
                      max_iter: int = 100) -> ReferenceAssembly:
        """Assemble the mechanism with its task at a given pose (inverse kinematics of
        the closed mechanism): solve the loop closures *and* the task components for
        every coordinate, active and passive.

        Only the task components of :attr:`task` are imposed: ``vx``/``vy``/``vz`` take
        the matching coordinates of ``position`` (world), ``wx``/``wy``/``wz`` the
        matching components of the rotation error ``log(R(q) Rᵀ_target)`` (world axes).
        Damped Gauss–Newton on the stacked residual; the minimum-norm step keeps the
        redundant coordinates near the initial guess.

        Parameters
        ----------
        q : array_like, shape (n,)
            Initial guess of every coordinate.
        position : array_like, shape (3,), optional
            Target world position of the task point; required when the task has a
            translational component.
        rotation : array_like, shape (3, 3), optional
            Target world rotation of the task body; required when the task has an
            angular component.

        Raises
        ------
        InputError
            A target the task needs is missing or malformed.
        AssemblyError
            The closures and the target cannot be met together (outside the
            workspace, or the initial guess too far).
        """
        comps = tuple(self.task.components)
        lin = [("vx", "vy", "vz").index(c) for c in comps if c.startswith("v")]
        ang = [("wx", "wy", "wz").index(c) for c in comps if c.startswith("w")]
        if lin and position is None:
            raise InputError(f"assemble_task: the task has translational components "
                             f"{[c for c in comps if c.startswith('v')]}; pass position=")
        if ang and rotation is None:
            raise InputError(f"assemble_task: the task has angular components "
                             f"{[c for c in comps if c.startswith('w')]}; pass rotation=")
        p_t = None if position is None else check_vector(position, "position", size=3)
        r_t = None if rotation is None else check_rotation(rotation, "rotation", atol=ROTATION_ATOL)
        row_lin = [i for i, c in enumerate(comps) if c.startswith("v")]
        row_ang = [i for i, c in enumerate(comps) if c.startswith("w")]

        def residual(x: FloatArray) -> tuple[FloatArray, FloatArray]:
            r, d = self._closure(x)[:2]
            jt = self.jacobians(x).J_T
            point, rot = self.task_pose(x)
            parts, rows = [r], [d]
            if lin:
                parts.append(point[lin] - np.asarray(p_t)[lin])
                rows.append(jt[row_lin])
            if ang:
                err = log_transform(make_transform(rot @ np.asarray(r_t).T, np.zeros(3)))[:3]
                parts.append(err[ang])
                rows.append(jt[row_ang])
            return np.concatenate(parts), np.vstack(rows)

        x = self.check_q(q).copy()
        everything = np.ones(self.n, dtype=bool)
        r, d = residual(x)
        cost = float(r @ r)
        lam = 1e-6
        it = 0
        while it < max_iter and np.sqrt(cost) > tol:
            it += 1
            g = d.T @ r
            h = d.T @ d
            scale = max(float(np.max(np.diag(h), initial=0.0)), 1.0)
            improved = False
            for _ in range(30):
                step = -np.linalg.solve(h + lam * scale * np.eye(self.n), g)
                trial = self._step(x, everything, step)
                rt, dt = residual(trial)
                ct = float(rt @ rt)
                if ct < cost:
                    x, r, d, cost = trial, rt, dt, ct
                    lam = max(lam / 10.0, 1e-12)
                    improved = True
                    break
                lam *= 10.0
            if not improved:
                break
        total = float(np.sqrt(cost))
        if not total <= tol:
            raise AssemblyError(
                f"mechanism {self.name!r} cannot be assembled with its task at the target: "
                f"residual {total:.3g} > tol {tol:.3g} after {it} iterations (closures and "
                "task together); the target may be outside the workspace, or the initial "
                "guess too far")
        return ReferenceAssembly(readonly(x), float(np.linalg.norm(self._closure(x)[0])),
                        self.residual(x), it)


    def _step(self, x: FloatArray, pas: NDArray[np.bool_], step: FloatArray) -> FloatArray:
        full = np.zeros(self.n)
        full[pas] = step
        out = x + full
        cols = self.joint_columns
        for j in self.joints:
            if j.type in ("spherical", "floating"):
                sl = slice(cols[j.name].start, cols[j.name].start + 3)
                r0 = exp_twist(np.concatenate([x[sl], np.zeros(3)]))
                r1 = exp_twist(np.concatenate([full[sl], np.zeros(3)])) @ r0
                out[sl] = log_transform(r1)[:3]
        return out


    def rates_between(self, q0: ArrayLike, q1: ArrayLike) -> FloatArray:
        """Joint rates that carry ``q0`` to ``q1`` in unit time, to first order.

        ``q1 − q0`` except for the rotation of spherical and floating joints, whose
        rates are the rotation vector of ``R1 R0ᵀ`` (angular velocity about the fixed
        joint-frame axes).

        Returns
        -------
        ndarray, shape (n,)
        """
        a = self.check_q(q0, "q0")
        b = self.check_q(q1, "q1")
        out = b - a
        cols = self.joint_columns
        for j in self.joints:
            if j.type in ("spherical", "floating"):
                sl = slice(cols[j.name].start, cols[j.name].start + 3)
                r0 = exp_twist(np.concatenate([a[sl], np.zeros(3)]))[:3, :3]
                r1 = exp_twist(np.concatenate([b[sl], np.zeros(3)]))[:3, :3]
                t = np.eye(4)
                t[:3, :3] = r1 @ r0.T
                out[sl] = log_transform(t)[:3]
        return out




def _joint_motion(kind: str, axis: FloatArray | None, axis2: FloatArray | None,
                  q: FloatArray) -> tuple[FloatArray, FloatArray]:
    z3 = np.zeros(3)
    if kind == "fixed":
        return np.eye(4), np.zeros((6, 0))
    if kind == "spherical":
        m = np.eye(4)
        m[:3, :3] = exp_twist(np.concatenate([q, z3]))[:3, :3]
        return m, np.vstack([np.eye(3), np.zeros((3, 3))])
    if kind == "floating":
        m = np.eye(4)
        m[:3, :3] = exp_twist(np.concatenate([q[:3], z3]))[:3, :3]
        m[:3, 3] = q[3:]
        # rates (ω, ṗ): the twist at the joint-frame origin is (ω, ṗ + p × ω)
        return m, np.block([[np.eye(3), np.zeros((3, 3))], [_skew(q[3:]), np.eye(3)]])
    assert axis is not None
    rot = np.concatenate([axis, z3])
    tra = np.concatenate([z3, axis])
    if kind == "revolute":
        return exp_twist(rot * q[0]), rot[:, None]
    if kind == "prismatic":
        return exp_twist(tra * q[0]), tra[:, None]
    if kind == "cylindrical":
        return exp_twist(rot * q[0]) @ exp_twist(tra * q[1]), np.stack([rot, tra], axis=1)
    if kind == "universal":
        assert axis2 is not None
        m1 = exp_twist(rot * q[0])
        a2 = m1[:3, :3] @ axis2
        m = m1 @ exp_twist(np.concatenate([axis2, z3]) * q[1])
        return m, np.stack([rot, np.concatenate([a2, z3])], axis=1)
    if kind == "planar":
        u, w = plane_basis(axis)
        p = q[1] * u + q[2] * w
        m = exp_twist(rot * q[0])
        m[:3, 3] = p
        s = np.stack([np.concatenate([axis, np.cross(p, axis)]),
                      np.concatenate([z3, u]), np.concatenate([z3, w])], axis=1)
        return m, s
    raise ModelError(f"unknown joint type {kind!r}")  # pragma: no cover



def _skew(v: FloatArray) -> FloatArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _inv(t: FloatArray) -> FloatArray:
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


def _shift(jac: FloatArray, point: FloatArray) -> FloatArray:
    """Move the linear part of twist columns from the world origin to ``point``."""
    out = jac.copy()
    out[3:] = jac[3:] + np.cross(jac[:3], point, axis=0)
    return out


def _perp(axis: FloatArray) -> FloatArray:
    return plane_basis(axis)


def _cut_residual(lp: LoopClosure, fa: FloatArray, fb: FloatArray
                  ) -> tuple[FloatArray, FloatArray]:
    """Closure residual of a cut joint and the matrix ``W`` (rows, 6 columns) with
    ``ṙ ≈ W V_rel``, ``V_rel`` the child's twist relative to the parent at ``fb``'s
    origin, in ``fa``'s axes (exact except for the orientation rows of fixed and
    prismatic joints, where it is exact at closure)."""
    rel = _inv(fa) @ fb
    d = rel[:3, 3]
    rrel = rel[:3, :3]
    eye = np.eye(3)
    z = np.zeros(3)
    rows_r: list[float] = []
    rows_w: list[FloatArray] = []

    def lin(u: FloatArray) -> None:
        rows_r.append(float(u @ d))
        rows_w.append(np.concatenate([z, u]))

    def rot_all() -> None:
        t = np.eye(4)
        t[:3, :3] = rrel
        phi = log_transform(t)[:3]
        for i in range(3):
            rows_r.append(float(phi[i]))
            rows_w.append(np.concatenate([eye[i], z]))

    def align(a: FloatArray) -> None:
        ab = rrel @ a
        for u in _perp(a):
            rows_r.append(float(u @ ab))
            rows_w.append(np.concatenate([np.cross(ab, u), z]))

    kind = lp.type
    if kind in ("fixed", "prismatic"):
        rot_all()
    if kind in ("revolute", "cylindrical", "planar"):
        assert lp.axis is not None
        align(lp.axis)
    if kind == "universal":
        assert lp.axis is not None and lp.axis2 is not None
        c = rrel @ lp.axis2
        rows_r.append(float(lp.axis @ c))
        rows_w.append(np.concatenate([np.cross(c, lp.axis), z]))
    if kind in ("fixed", "revolute", "spherical", "universal"):
        for u in eye:
            lin(u)
    if kind in ("prismatic", "cylindrical"):
        assert lp.axis is not None
        for u in _perp(lp.axis):
            lin(u)
    if kind == "planar":
        assert lp.axis is not None
        lin(lp.axis)
    if not rows_w:
        return np.zeros(0), np.zeros((0, 6))
    return np.array(rows_r), np.array(rows_w)


#: Rows of a contact's spatial constraint (contact-frame ``[ω; v]``) that stay in the
#: plane: ``ω_z, v_x, v_y`` = the planar ``[ω, v_t, v_n]``.
_CONTACT_PLANAR_ROWS = np.array([2, 3, 4])


def _right_jacobian(xi: FloatArray) -> FloatArray:
    """Right Jacobian ``J_r(ξ) = Σ_k (−ad_ξ)^k / (k+1)!`` of the SE(3) exponential
    (twists ``[ω; v]``): ``exp(ξ)⁻¹ d exp(ξ) = J_r(ξ) dξ``."""
    ad = np.zeros((6, 6))
    ad[:3, :3] = ad[3:, 3:] = _skew(xi[:3])
    ad[3:, :3] = _skew(xi[3:])
    if not np.any(ad):
        return np.eye(6)
    big = np.zeros((12, 12))
    big[:6, :6] = -ad
    big[:6, 6:] = np.eye(6)
    return np.asarray(expm(big)[:6, 6:])


def _contact_residual(basis: FloatArray, fa: FloatArray, fb: FloatArray, w: FloatArray
                      ) -> tuple[FloatArray, FloatArray]:
    """Closure residual ``log(G(W)⁻¹ F_a⁻¹ F_b)`` of a contact (6 rows, ``F_b``'s axes),
    ``G(W) = Trans(V W) Rot(exp(Ω W))`` for ``Hᵀ = [Ω; V]``, and its derivative with
    respect to the contact coordinates ``W``: minus the body twist of ``G`` per unit
    rate, ``−[J_r(Ω W) Ω; Rot(Ω W)ᵀ V]`` (exact at closure)."""
    phi = basis[:3] @ w
    g = np.eye(4)
    g[:3, :3] = exp_twist(np.concatenate([phi, np.zeros(3)]))[:3, :3]
    g[:3, 3] = basis[3:] @ w
    r = log_transform(_inv(g) @ _inv(fa) @ fb)
    jr = _right_jacobian(np.concatenate([phi, np.zeros(3)]))[:3, :3]
    dw = -np.vstack([jr @ basis[:3], g[:3, :3].T @ basis[3:]])
    return np.asarray(r, dtype=float), dw


def _planar_rows(w_world: FloatArray, rel_world: FloatArray, k: int) -> FloatArray:
    """Planar constraint rows of one loop: an orthonormal basis (over the planar twist
    ``[wz, vx, vy]``) of the row space of its spatial rows restricted to the plane,
    applied to the planar relative twist."""
    if k == 0 or w_world.shape[0] == 0:
        return np.zeros((0, rel_world.shape[1]))
    m = w_world[:, _PLANAR_IDX]
    _, _, vt = np.linalg.svd(m, full_matrices=False)
    return vt[:k] @ rel_world[_PLANAR_IDX]
