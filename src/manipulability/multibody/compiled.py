"""A :class:`~manipulability.multibody.Mechanism` compiled into index arrays and
evaluated over whole batches of configurations.

The split follows Pinocchio's ``Model`` / ``Data``: :class:`CompiledMechanism` is
the immutable topology and geometry as arrays (joints in topological order,
parent and child body indices, joint type codes, axes, origins and inverse child
origins stacked, column offsets, per-loop and per-contact tables with the signed
column masks of their relative Jacobians, the task rows); :class:`Kinematics` is
the workspace of one evaluation at ``q`` of shape ``(*batch, n)`` (the world
pose of every body and the world motion subspace of every joint column).
Python loops run over joints, loops and contacts only, never over
configurations.

Two facts make the batch cheap:

* The world Jacobian of a body (linear part at the world origin) is the world
  motion subspace ``S`` of all joint columns (one ``(*batch, 6, n)`` array, each
  joint filling its own columns) masked to the joints on the body's path from the
  ground. The relative Jacobian of a loop's or contact's two bodies is therefore
  ``S * sign`` with ``sign = mask(child) − mask(parent)`` in ``{−1, 0, 1}``: the
  joints on the child's path count positively, those on the parent's path
  negatively, the shared ones cancel.
* The rows of a loop are ``W`` (its annihilator in the cut-joint frame) applied
  to that relative twist shifted to the child frame; shift and rotation fold into
  one ``(*batch, k, 6)`` matrix applied to the non-zero columns of ``S * sign``.

The methods here take arrays that :class:`~manipulability.multibody.Mechanism`
has already validated; they do not check their input again.

:meth:`Mechanism.jacobians` of a batch of a spatial mechanism runs the same
formulas batch last instead (:mod:`.fast_jacobians`), tested against this path.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._validation import PLANAR_MOTION_RTOL, readonly
from ..errors import ModelError
from ..spatial import (
    exp_rotation,
    invert_transform,
    log_rotation,
    log_transform,
    right_jacobian,
    skew,
)

if TYPE_CHECKING:
    from .core import Mechanism

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

__all__ = ["JOINT_CODES", "CompiledMechanism", "Kinematics", "compile_mechanism", "joint_motion"]

#: Integer code of each joint type in :attr:`CompiledMechanism.joint_type`.
JOINT_CODES: dict[str, int] = {
    "revolute": 0, "prismatic": 1, "cylindrical": 2, "universal": 3,
    "planar": 4, "spherical": 5, "fixed": 6, "floating": 7,
}
_PLANAR_IDX = np.array([2, 3, 4])
_TASK_COMPONENTS = ("wx", "wy", "wz", "vx", "vy", "vz")


def _plane_basis(axis: FloatArray) -> FloatArray:
    from .core import plane_basis

    return plane_basis(axis)


def _motion(code: int, axis: FloatArray, axis2: FloatArray, qj: FloatArray
            ) -> tuple[FloatArray | None, FloatArray | None, FloatArray]:
    """Joint transform ``M(q)`` of joint type ``code`` as a rotation (None: identity)
    and a translation (None: zero), and its motion subspace ``S`` (shape (6, dof) or
    (B, 6, dof)) in the joint frame, at ``qj`` of shape (B, dof)."""
    z3 = np.zeros(3)
    if code == 6:  # fixed
        return None, None, np.zeros((6, 0))
    if code == 5:  # spherical
        return exp_rotation(qj, check=False), None, np.vstack([np.eye(3), np.zeros((3, 3))])
    if code == 7:  # floating: rates (ω, ṗ), twist at the joint origin (ω, ṗ + p × ω)
        s = np.zeros((qj.shape[0], 6, 6))
        s[:, :3, :3] = s[:, 3:, 3:] = np.eye(3)
        s[:, 3:, :3] = skew(qj[:, 3:], check=False)
        return exp_rotation(qj[:, :3], check=False), qj[:, 3:], s
    rot_col = np.concatenate([axis, z3])
    tra_col = np.concatenate([z3, axis])
    if code == 1:  # prismatic
        return None, qj[:, :1] * axis, tra_col[:, None]
    r1 = exp_rotation(qj[:, :1] * axis, check=False)
    if code == 0:  # revolute
        return r1, None, rot_col[:, None]
    if code == 2:  # cylindrical
        return r1, qj[:, 1:2] * axis, np.stack([rot_col, tra_col], axis=1)
    if code == 3:  # universal
        r2 = exp_rotation(qj[:, 1:2] * axis2, check=False)
        s = np.zeros((qj.shape[0], 6, 2))
        s[:, :3, 0] = axis
        s[:, :3, 1] = r1 @ axis2
        return r1 @ r2, None, s
    # planar: M = Trans(x u + y w) Rot(axis, angle)
    u, w = _plane_basis(axis)
    p = qj[:, 1:2] * u + qj[:, 2:3] * w
    s = np.zeros((qj.shape[0], 6, 3))
    s[:, :3, 0] = axis
    s[:, 3:, 0] = np.cross(p, axis)
    s[:, 3:, 1] = u
    s[:, 3:, 2] = w
    return r1, p, s


def joint_motion(kind: str, axis: FloatArray | None, axis2: FloatArray | None,
                 q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Joint transform ``M(q)`` and motion subspace ``S(q)`` of one joint type, batched.

    Parameters
    ----------
    kind : str
        A joint type.
    axis, axis2 : ndarray, shape (3,), or None
    q : ndarray, shape (*batch, dof)

    Returns
    -------
    M : ndarray, shape (*batch, 4, 4)
    S : ndarray, shape (*batch, 6, dof)
    """
    z = np.zeros(3)
    qq = np.asarray(q, dtype=float)
    batch = qq.shape[:-1]
    flat = qq.reshape(int(np.prod(batch, dtype=int)), qq.shape[-1])
    rm, pm, s = _motion(JOINT_CODES[kind], z if axis is None else axis,
                        z if axis2 is None else axis2, flat)
    m = np.zeros((flat.shape[0], 4, 4))
    m[:, :3, :3] = np.eye(3) if rm is None else rm
    if pm is not None:
        m[:, :3, 3] = pm
    m[:, 3, 3] = 1.0
    s = np.broadcast_to(s, (flat.shape[0], *s.shape[-2:]))
    return m.reshape(*batch, 4, 4), s.reshape(*batch, *s.shape[-2:])


@dataclass(frozen=True, eq=False)
class Kinematics:
    """Workspace of one evaluation: world poses of the bodies and the world motion
    subspace of the joint columns at a flat batch of ``B`` configurations.

    Attributes
    ----------
    q : ndarray, shape (B, n)
    rotation : list of ndarray, shape (B, 3, 3)
        World rotation of each body, by body index (0 is the ground).
    position : list of ndarray, shape (B, 3)
        World position of each body's origin.
    S : ndarray, shape (B, 6, n)
        World twist ``[ω; v]`` (linear part at the world origin) of each joint's child
        relative to its parent per unit rate, in the joint's columns; zero in the
        contact columns.
    """

    q: FloatArray
    rotation: list[FloatArray]
    position: list[FloatArray]
    S: FloatArray


@dataclass(frozen=True, eq=False)
class CompiledMechanism:
    """The topology and geometry of a mechanism as index arrays (see the module).

    Built by :func:`compile_mechanism` (or :meth:`Mechanism.compile`, which caches
    it). Body index 0 is the ground, then the bodies in the mechanism's order.

    Attributes
    ----------
    n : int
        Number of coordinates (joint rates, then contact coordinates).
    body_names : tuple of str
    planar : bool
    joint_names : tuple of str
        Tree joints in topological order (a parent's joint before its children's).
    joint_index : ndarray of int, shape (n_joints,)
        Position of each of them in the mechanism's ``joints``.
    joint_parent, joint_child : ndarray of int, shape (n_joints,)
    joint_type : ndarray of int, shape (n_joints,)
        Codes of :data:`JOINT_CODES`.
    joint_axis, joint_axis2 : ndarray, shape (n_joints, 3)
        Zero where the type has no such axis.
    joint_origin, joint_child_origin_inv : ndarray, shape (n_joints, 4, 4)
    joint_col, joint_dof : ndarray of int, shape (n_joints,)
        First column and number of columns of each joint.
    body_mask : ndarray, shape (n_bodies, n)
        1 in the columns of the joints on each body's path from the ground.
    loop_names : tuple of str
    loop_parent, loop_child, loop_type : ndarray of int, shape (n_loops,)
    loop_axis, loop_axis2 : ndarray, shape (n_loops, 3)
    loop_origin, loop_child_origin : ndarray, shape (n_loops, 4, 4)
    loop_sign : ndarray, shape (n_loops, n)
        ``body_mask[child] − body_mask[parent]``: the relative Jacobian is ``S * sign``.
    loop_rows : ndarray of int, shape (n_loops + 1,)
        Offsets of each loop's rows in the spatial residual (``6 − dof`` each).
    loop_jc_rows : ndarray of int, shape (n_loops + 1,)
        Offsets of each loop's rows in ``J_C`` (``3 − dof`` for a planar mechanism).
    contact_names : tuple of str
    contact_parent, contact_child : ndarray of int, shape (n_contacts,)
    contact_origin, contact_child_origin : ndarray, shape (n_contacts, 4, 4)
    contact_basis : tuple of ndarray, shape (6, r_i)
        ``Hᵀ`` of each contact (contact-frame axes).
    contact_col : ndarray of int, shape (n_contacts + 1,)
        Offsets of the contacts' coordinates.
    contact_sign : ndarray, shape (n_contacts, n)
    task_body : int
    task_point : ndarray, shape (3,)
    task_rows : ndarray of int, shape (m,)
        Rows of the task point's twist ``[ω; v]`` that make ``J_T``.
    """

    n: int
    body_names: tuple[str, ...]
    planar: bool
    joint_names: tuple[str, ...]
    joint_index: IntArray
    joint_parent: IntArray
    joint_child: IntArray
    joint_type: IntArray
    joint_axis: FloatArray
    joint_axis2: FloatArray
    joint_origin: FloatArray
    joint_child_origin_inv: FloatArray
    joint_col: IntArray
    joint_dof: IntArray
    body_mask: FloatArray
    loop_names: tuple[str, ...]
    loop_parent: IntArray
    loop_child: IntArray
    loop_type: IntArray
    loop_axis: FloatArray
    loop_axis2: FloatArray
    loop_origin: FloatArray
    loop_child_origin: FloatArray
    loop_sign: FloatArray
    loop_rows: IntArray
    loop_jc_rows: IntArray
    contact_names: tuple[str, ...]
    contact_parent: IntArray
    contact_child: IntArray
    contact_origin: FloatArray
    contact_child_origin: FloatArray
    contact_basis: tuple[FloatArray, ...]
    contact_col: IntArray
    contact_sign: FloatArray
    task_body: int
    task_point: FloatArray
    task_rows: IntArray
    mechanism_name: str = "mechanism"

    # ------------------------------------------------------------------ sizes
    @functools.cached_property
    def _plain(self) -> list[tuple[bool, bool]]:
        """Per joint: whether its origin and its child origin are the identity (the
        product with them is skipped)."""
        eye = np.eye(4)
        return [(bool(np.array_equal(o, eye)), bool(np.array_equal(c, eye)))
                for o, c in zip(self.joint_origin, self.joint_child_origin_inv, strict=True)]

    @functools.cached_property
    def _pure_rotation(self) -> list[bool]:
        """Per joint: whether its motion subspace is the constant ``[I; 0]`` (spherical),
        so that its world columns are the joint frame's axes without a product."""
        return [int(t) == JOINT_CODES["spherical"] for t in self.joint_type]

    @property
    def n_residual(self) -> int:
        """Rows of the spatial closure residual: loops' ``6 − dof``, then 6 per contact."""
        return int(self.loop_rows[-1]) + 6 * len(self.contact_names)

    @property
    def k(self) -> int:
        """Rows of ``J_C``."""
        per_contact = 3 if self.planar else 6
        return int(self.loop_jc_rows[-1]) + per_contact * len(self.contact_names)

    # ------------------------------------------------------------- kinematics
    def kinematics(self, q: FloatArray) -> Kinematics:
        """Forward kinematics and joint motion subspaces at a flat batch.

        Parameters
        ----------
        q : ndarray, shape (B, n)

        Returns
        -------
        Kinematics
        """
        nb = q.shape[0]
        rot: list[FloatArray] = [np.empty(0)] * len(self.body_names)
        pos: list[FloatArray] = [np.empty(0)] * len(self.body_names)
        rot[0] = np.broadcast_to(np.eye(3), (nb, 3, 3))
        pos[0] = np.zeros((nb, 3))
        s_world = np.zeros((nb, 6, self.n))
        for k in range(len(self.joint_names)):
            par, child = int(self.joint_parent[k]), int(self.joint_child[k])
            org, ci = self.joint_origin[k], self.joint_child_origin_inv[k]
            plain_o, plain_c = self._plain[k]
            r_j, p_j = rot[par], pos[par]
            if not plain_o:  # the joint frame on the parent
                p_j = p_j + r_j @ org[:3, 3]
                r_j = r_j @ org[:3, :3]
            c0, dof = int(self.joint_col[k]), int(self.joint_dof[k])
            rm, pm, s_loc = self._motion(k, q[:, c0:c0 + dof])
            if dof:
                pure = self._pure_rotation[k]
                if pure:   # S = [I; 0] (spherical): no products with constants
                    w = r_j
                    v = skew(p_j, check=False) @ w
                else:
                    w = r_j @ s_loc[..., :3, :]
                    v = r_j @ s_loc[..., 3:, :] + skew(p_j, check=False) @ w
                s_world[:, :3, c0:c0 + dof] = w
                s_world[:, 3:, c0:c0 + dof] = v
            # T_child = T_joint M(q) inv(child_origin)
            r_c = r_j if rm is None else r_j @ rm
            local_p = pm
            if not plain_c:
                off = ci[:3, 3] if rm is None else rm @ ci[:3, 3]
                local_p = off if local_p is None else local_p + off
                r_c = r_c @ ci[:3, :3]
            rot[child] = r_c
            pos[child] = p_j if local_p is None else p_j + (r_j @ local_p[..., None])[..., 0]
        return Kinematics(q, rot, pos, s_world)

    def _motion(self, k: int, qj: FloatArray
                ) -> tuple[FloatArray | None, FloatArray | None, FloatArray]:
        return _motion(int(self.joint_type[k]), self.joint_axis[k], self.joint_axis2[k], qj)

    def _frame(self, kin: Kinematics, body: int, pose: FloatArray
               ) -> tuple[FloatArray, FloatArray]:
        """World rotation and origin of a frame fixed on ``body`` at ``pose``."""
        r = kin.rotation[body]
        return r @ pose[:3, :3], kin.position[body] + r @ pose[:3, 3]

    # ---------------------------------------------------------------- closure
    def closure(self, kin: Kinematics, *, jc: bool = False
                ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """Spatial closure residual ``r``, its derivative ``D`` and, when ``jc``, ``J_C``.

        Parameters
        ----------
        kin : Kinematics
            From :meth:`kinematics` (batch ``B``).
        jc : bool
            Also build ``J_C`` (equal to ``D`` for a spatial mechanism; the planar
            rows of each loop and contact for a planar one).

        Returns
        -------
        r : ndarray, shape (B, n_residual)
        D : ndarray, shape (B, n_residual, n)
        J_C : ndarray, shape (B, k, n), or None
        """
        nb, n = kin.q.shape
        r_all = np.zeros((nb, self.n_residual))
        d_all = np.zeros((nb, self.n_residual, n))
        planar_blocks: list[FloatArray] = []
        for i in range(len(self.loop_names)):
            ra, pa = self._frame(kin, int(self.loop_parent[i]), self.loop_origin[i])
            rb, pb = self._frame(kin, int(self.loop_child[i]), self.loop_child_origin[i])
            sl = slice(int(self.loop_rows[i]), int(self.loop_rows[i + 1]))
            rat = np.swapaxes(ra, -1, -2)
            if int(self.loop_type[i]) == JOINT_CODES["spherical"] and not (jc and self.planar):
                # a spherical cut joint: the residual is the offset of the two points in
                # fa's axes and W = [0 | I], so the rows are Raᵀ [−skew(pb) | I]
                r_all[:, sl] = (rat @ (pb - pa)[..., None])[..., 0]
                wp = np.concatenate([-(rat @ skew(pb, check=False)), rat], axis=-1)
                self._apply(wp, kin.S, self.loop_sign[i], out=d_all[:, sl])
                continue
            r, w = self._cut_rows(i, ra, pa, rb, pb)
            if r.shape[1] == 0:
                continue
            r_all[:, sl] = r
            # W in world axes, and the shift of the relative twist to fb's origin:
            # rows [W_ω Raᵀ − W_v Raᵀ skew(pb), W_v Raᵀ] applied to S * sign
            w_ang = w[:, :, :3] @ rat
            w_lin = w[:, :, 3:] @ rat
            wp = np.concatenate([w_ang - w_lin @ skew(pb, check=False), w_lin], axis=-1)
            self._apply(wp, kin.S, self.loop_sign[i], out=d_all[:, sl])
            if jc and self.planar:
                kk = int(self.loop_jc_rows[i + 1] - self.loop_jc_rows[i])
                planar_blocks.append(self._planar_rows(
                    np.concatenate([w_ang, w_lin], axis=-1), kin, pb, i, kk))
        c_rows = int(self.loop_rows[-1])
        for i in range(len(self.contact_names)):
            ra, pa = self._frame(kin, int(self.contact_parent[i]), self.contact_origin[i])
            rb, pb = self._frame(kin, int(self.contact_child[i]), self.contact_child_origin[i])
            basis = self.contact_basis[i]  # Hᵀ = [Ω; V]
            cs = slice(int(self.contact_col[i]), int(self.contact_col[i + 1]))
            w = kin.q[:, cs]
            # G(W) = Trans(V W) Rot(exp(Ω W)): slide in the tangent plane, then turn
            # about the contact point
            phi = w @ basis[:3].T
            rgt = np.swapaxes(exp_rotation(phi, check=False), -1, -2)
            rat = np.swapaxes(ra, -1, -2)
            # log(G(W)⁻¹ F_a⁻¹ F_b)
            t = np.zeros((nb, 4, 4))
            t[:, :3, :3] = rgt @ (rat @ rb)
            t[:, :3, 3] = (rgt @ ((rat @ (pb - pa)[..., None])[..., 0] - w @ basis[3:].T
                                  )[..., None])[..., 0]
            t[:, 3, 3] = 1.0
            sl = slice(c_rows + 6 * i, c_rows + 6 * i + 6)
            r_all[:, sl] = log_transform(t, check=False)
            # relative twist at fb's origin in fb's axes, minus the body twist of G:
            # [J_r(Ω W) Ω; Rot(Ω W)ᵀ V] Ẇ
            rbt = np.swapaxes(rb, -1, -2)
            wp = np.zeros((nb, 6, 6))
            wp[:, :3, :3] = rbt
            wp[:, 3:, 3:] = rbt
            wp[:, 3:, :3] = -rbt @ skew(pb, check=False)
            d = self._apply(wp, kin.S, self.contact_sign[i], out=d_all[:, sl])
            jr = right_jacobian(np.concatenate([phi, np.zeros_like(phi)], axis=-1),
                                check=False)[:, :3, :3]
            d[:, :3, cs] -= jr @ basis[:3]
            d[:, 3:, cs] -= rgt @ basis[3:]
            if jc and self.planar:
                planar_blocks.append(d[:, _PLANAR_IDX])
        j_c: FloatArray | None = None
        if jc:
            if not self.planar:
                j_c = d_all
            elif planar_blocks:
                j_c = np.concatenate(planar_blocks, axis=1)
            else:
                j_c = np.zeros((nb, 0, n))
        return r_all, d_all, j_c

    @staticmethod
    def _apply(wp: FloatArray, s_world: FloatArray, sign: FloatArray,
               out: FloatArray | None = None) -> FloatArray:
        """``wp @ (S * sign)``, computed as ``(wp @ S) * sign`` (the column mask after
        the small product: cheaper than gathering the non-zero columns), into ``out``
        when given."""
        if out is None:
            return np.multiply(wp @ s_world, sign)
        np.matmul(wp, s_world, out=out)
        out *= sign
        return out

    def _planar_rows(self, w_world: FloatArray, kin: Kinematics, pb: FloatArray, i: int,
                     k: int) -> FloatArray:
        """Planar rows of loop ``i``: an orthonormal basis (from an SVD) of its spatial
        rows restricted to the plane ``[wz, vx, vy]``, applied to the planar relative
        twist at ``pb``."""
        nb, n = kin.q.shape
        if k == 0 or w_world.shape[1] == 0:
            return np.zeros((nb, 0, n))
        m = w_world[:, :, _PLANAR_IDX]
        _, _, vt = np.linalg.svd(m, full_matrices=False)
        # the planar relative twist [ω_z, v_x, v_y] at pb: v = v_0 − pb × ω (ω ∥ z)
        wp = np.zeros((nb, 3, 6))
        wp[:, 0, 2] = 1.0
        wp[:, 1, 3] = wp[:, 2, 4] = 1.0
        wp[:, 1:, :3] = -skew(pb, check=False)[:, :2, :]
        rel = self._apply(wp, kin.S, self.loop_sign[i])
        return vt[:, :k] @ rel

    def _cut_rows(self, i: int, ra: FloatArray, pa: FloatArray, rb: FloatArray,
                  pb: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Closure residual rows of cut joint ``i`` and ``W`` (rows, 6 columns) in the
        parent cut-joint frame's axes (see ``core`` for the definition)."""
        nb = ra.shape[0]
        code = int(self.loop_type[i])
        rat = np.swapaxes(ra, -1, -2)
        rrel = rat @ rb
        d = (rat @ (pb - pa)[..., None])[..., 0]
        axis, axis2 = self.loop_axis[i], self.loop_axis2[i]
        rows_r: list[FloatArray] = []
        rows_w: list[FloatArray] = []
        z = np.zeros((nb, 3))

        def lin(u: FloatArray) -> None:
            rows_r.append(d @ u)
            rows_w.append(np.concatenate([z, np.broadcast_to(u, (nb, 3))], axis=-1))

        def align(a: FloatArray) -> None:
            ab = rrel @ a
            for u in _plane_basis(a):
                rows_r.append(ab @ u)
                rows_w.append(np.concatenate([np.cross(ab, u), z], axis=-1))

        eye = np.eye(3)
        if code in (6, 1):  # fixed, prismatic: every rotation
            phi = log_rotation(rrel, check=False)
            for j in range(3):
                rows_r.append(phi[:, j])
                rows_w.append(np.broadcast_to(np.concatenate([eye[j], np.zeros(3)]), (nb, 6)))
        if code in (0, 2, 4):  # revolute, cylindrical, planar
            align(axis)
        if code == 3:  # universal
            c = rrel @ axis2
            rows_r.append(c @ axis)
            rows_w.append(np.concatenate([np.cross(c, axis), z], axis=-1))
        if code in (6, 0, 5, 3):
            for u in eye:
                lin(u)
        if code in (1, 2):
            for u in _plane_basis(axis):
                lin(u)
        if code == 4:
            lin(axis)
        if not rows_w:
            return np.zeros((nb, 0)), np.zeros((nb, 0, 6))
        return np.stack(rows_r, axis=1), np.stack(rows_w, axis=1)

    # ------------------------------------------------------------------ task
    def task_pose(self, kin: Kinematics) -> tuple[FloatArray, FloatArray]:
        """World position of the task point (B, 3) and rotation of the task body (B, 3, 3)."""
        r = kin.rotation[self.task_body]
        return kin.position[self.task_body] + r @ self.task_point, r

    def body_jacobian(self, kin: Kinematics, body: int, point: FloatArray) -> FloatArray:
        """World twist Jacobian ``(B, 6, n)`` of ``body``, linear part at the world
        ``point`` (B, 3)."""
        nb = kin.q.shape[0]
        wp = np.zeros((nb, 6, 6))
        wp[:, :3, :3] = wp[:, 3:, 3:] = np.eye(3)
        wp[:, 3:, :3] = -skew(point, check=False)
        return self._apply(wp, kin.S, self.body_mask[body])

    def task_jacobian(self, kin: Kinematics) -> FloatArray:
        """``J_T`` (B, m, n): the task components of the task point's world twist."""
        point, _ = self.task_pose(kin)
        nb = kin.q.shape[0]
        sel = np.zeros((nb, 6, 6))
        sel[:, :3, :3] = sel[:, 3:, 3:] = np.eye(3)
        sel[:, 3:, :3] = -skew(point, check=False)
        return self._apply(sel[:, self.task_rows], kin.S, self.body_mask[self.task_body])

    def check_planar(self, kin: Kinematics) -> None:
        """Raise :class:`ModelError` when a body of a planar mechanism moves out of the
        xy plane (a twist with ``wx``, ``wy`` or ``vz`` components); its ``key_path`` is
        the first joint on the body's path whose twist leaves the plane,
        ``("joints", i)``."""
        a = np.abs(kin.S)
        out_col = a[:, [0, 1, 5]].max(axis=1)  # (B, n)
        all_col = a.max(axis=1)
        out_b = (out_col[:, None, :] * self.body_mask).max(axis=-1, initial=0.0)  # (B, nb)
        all_b = (all_col[:, None, :] * self.body_mask).max(axis=-1, initial=0.0)
        bad = out_b > PLANAR_MOTION_RTOL * np.maximum(1.0, all_b)
        if np.any(bad):
            b = int(np.flatnonzero(bad.any(axis=0))[0])
            conf = int(np.flatnonzero(bad[:, b])[0])
            cols = (out_col[conf] * self.body_mask[b]
                    > PLANAR_MOTION_RTOL * max(1.0, float(all_b[conf, b])))
            col = int(np.flatnonzero(cols)[0]) if cols.any() else int(np.argmax(
                out_col[conf] * self.body_mask[b]))
            k = int(np.flatnonzero((self.joint_col <= col)
                                   & (col < self.joint_col + self.joint_dof))[0])
            raise ModelError(f"mechanism {self.mechanism_name!r} is declared planar but body "
                             f"{self.body_names[b]!r} moves out of the xy plane (its twist "
                             "has wx, wy or vz components, from joint "
                             f"{self.joint_names[k]!r}); joint axes must be along z "
                             "(revolute) or in the xy plane (prismatic)",
                             key_path=("joints", int(self.joint_index[k])))


def compile_mechanism(mech: Mechanism) -> CompiledMechanism:
    """Compile a mechanism's description into index arrays.

    Parameters
    ----------
    mech : Mechanism

    Returns
    -------
    CompiledMechanism
    """
    from .core import JOINT_DOF

    body_names = (mech.ground, *(b.name for b in mech.bodies))
    index = {b: i for i, b in enumerate(body_names)}
    n = mech.n
    cols = mech.joint_columns
    order = [mech.joints[i] for i in mech._order]
    z = np.zeros(3)
    mask = np.zeros((len(body_names), n))
    for j in order:  # parents before children
        c = index[j.child]
        mask[c] = mask[index[j.parent]]
        mask[c, cols[j.name]] = 1.0

    def stack(items: list[FloatArray], shape: tuple[int, ...]) -> FloatArray:
        return np.array(items, dtype=float).reshape((len(items), *shape))

    loops = list(mech.loops)
    lrows = [0]
    jrows = [0]
    for lp in loops:
        lrows.append(lrows[-1] + lp.n_constraints)
        k = 3 - JOINT_DOF[lp.type] if mech.planar else lp.n_constraints
        jrows.append(jrows[-1] + max(k, 0))
    contacts = list(mech.contacts)
    ccols = [sum(j.dof for j in mech.joints)]
    for ct in contacts:
        ccols.append(ccols[-1] + ct.dof)

    def sign(parent: str, child: str) -> FloatArray:
        return mask[index[child]] - mask[index[parent]]

    ints = np.intp
    return CompiledMechanism(
        n=n,
        body_names=body_names,
        planar=bool(mech.planar),
        joint_names=tuple(j.name for j in order),
        joint_index=readonly(np.array(mech._order, dtype=ints)),
        joint_parent=readonly(np.array([index[j.parent] for j in order], dtype=ints)),
        joint_child=readonly(np.array([index[j.child] for j in order], dtype=ints)),
        joint_type=readonly(np.array([JOINT_CODES[j.type] for j in order], dtype=ints)),
        joint_axis=readonly(stack([z if j.axis is None else j.axis for j in order], (3,))),
        joint_axis2=readonly(stack([z if j.axis2 is None else j.axis2 for j in order], (3,))),
        joint_origin=readonly(stack([j.origin for j in order], (4, 4))),
        joint_child_origin_inv=readonly(stack([invert_transform(j.child_origin) for j in order], (4, 4))),
        joint_col=readonly(np.array([cols[j.name].start for j in order], dtype=ints)),
        joint_dof=readonly(np.array([j.dof for j in order], dtype=ints)),
        body_mask=readonly(mask),
        loop_names=tuple(lp.name for lp in loops),
        loop_parent=readonly(np.array([index[lp.parent] for lp in loops], dtype=ints)),
        loop_child=readonly(np.array([index[lp.child] for lp in loops], dtype=ints)),
        loop_type=readonly(np.array([JOINT_CODES[lp.type] for lp in loops], dtype=ints)),
        loop_axis=readonly(stack([z if lp.axis is None else lp.axis for lp in loops], (3,))),
        loop_axis2=readonly(stack([z if lp.axis2 is None else lp.axis2 for lp in loops], (3,))),
        loop_origin=readonly(stack([lp.origin for lp in loops], (4, 4))),
        loop_child_origin=readonly(stack([lp.child_origin for lp in loops], (4, 4))),
        loop_sign=readonly(stack([sign(lp.parent, lp.child) for lp in loops], (n,))),
        loop_rows=readonly(np.array(lrows, dtype=ints)),
        loop_jc_rows=readonly(np.array(jrows, dtype=ints)),
        contact_names=tuple(c.name for c in contacts),
        contact_parent=readonly(np.array([index[c.parent] for c in contacts], dtype=ints)),
        contact_child=readonly(np.array([index[c.child] for c in contacts], dtype=ints)),
        contact_origin=readonly(stack([c.origin for c in contacts], (4, 4))),
        contact_child_origin=readonly(stack([c.child_origin for c in contacts], (4, 4))),
        contact_basis=tuple(readonly(np.asarray(c.basis, dtype=float)) for c in contacts),
        contact_col=readonly(np.array(ccols, dtype=ints)),
        contact_sign=readonly(stack([sign(c.parent, c.child) for c in contacts], (n,))),
        task_body=index[mech.task.body],
        task_point=readonly(np.asarray(mech.task.point, dtype=float)),
        task_rows=readonly(np.array([_TASK_COMPONENTS.index(c) for c in mech.task.components],
                               dtype=ints)),
        mechanism_name=mech.name,
    )
