"""Serial kinematic chains: forward kinematics and geometric Jacobians.

A :class:`SerialChain` is an immutable description of a spatial serial chain of
one-degree-of-freedom joints, stored as a space-frame product of exponentials
(Lynch & Park, *Modern Robotics*, ch. 4)::

    T_world_tip(q) = exp([S_1] q_1) exp([S_2] q_2) ... exp([S_n] q_n) M

with screw axes ``S_i = [ω_i; v_i]`` (angular first, as everywhere in this library)
expressed in the world frame at ``q = 0`` and ``M`` the tip pose at ``q = 0``.
It can be built from screws, from Denavit–Hartenberg parameters (standard or
modified) or from a URDF file (root link to tip link; standard-library XML).
Configurations are separate: every method takes ``q`` of shape ``(*batch, n)``.

A :class:`PlanarChain` is the planar counterpart (revolute and prismatic joints in
the plane), with planar twists ``[ω, v_x, v_y]``.

Frames and points
-----------------
``world`` is the frame the chain is described in (for DH chains the frame in which
``base`` is given; for URDF chains the frame of ``root_link``). Jacobians give the
twist of one body of the chain (by default the tip body) *at a stated point*, the
point given in world coordinates; nothing defaults to the world origin.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _compiled
from ._validation import (
    PITCH_ATOL,
    UNIT_ATOL,
    check_finite_array,
    check_names,
    check_vector,
    readonly_float,
)
from .errors import InputError, ModelError
from .spatial import check_transform, make_transform, rotation_about
from .system import System

FloatArray = NDArray[np.float64]

__all__ = [
    "JOINT_TYPES",
    "PlanarChain",
    "SerialChain",
    "dh_transform",
]

#: Joint types a :class:`SerialChain` or :class:`PlanarChain` may contain.
JOINT_TYPES = ("revolute", "prismatic")

_X = np.array([1.0, 0.0, 0.0])
_Z = np.array([0.0, 0.0, 1.0])

Frame = Literal["world", "tip"]
Convention = Literal["standard", "modified"]

#: configurations per block of the kinematics walk (a block's arrays stay in cache)
_BLOCK = 1024


class _Walked(NamedTuple):
    """A block of configurations walked along a serial chain, batch last: ``rot``
    (j+1, 3, 3, C) and ``pos`` (j+1, 3, C) the joint frames ``Q_i = P_i F_i`` of
    :attr:`SerialChain._walk` (``Q_0 = I``); ``axis`` (j, 3, C) the unit world
    direction of each joint's axis (revolute) or sliding (prismatic); ``ref``
    (j, 3, C) a world point of that axis."""

    rot: FloatArray
    pos: FloatArray
    axis: FloatArray
    ref: FloatArray


class _WalkConstants(NamedTuple):
    """What :meth:`SerialChain._blocks` needs of a chain (see :attr:`SerialChain._walk`):
    ``rows`` (n, 4, 3) the steps ``X_i`` as ``[X_Rᵀ; X_pᵀ]``, ``scale`` (n,) and ``pitch``
    (n,) of the screws, ``ends`` (n+1, 4, 4) the link frames ``F_i⁻¹ H_i`` (the link
    poses are ``Q_i F_i⁻¹ H_i``), ``prismatic`` (n,) which joints slide."""

    rows: FloatArray
    scale: FloatArray
    pitch: FloatArray
    ends: FloatArray
    prismatic: NDArray[np.bool_]




#: Twist components of a spatial task, in the order of ``[ω; v]``.
TWIST_COMPONENTS: tuple[str, ...] = ("wx", "wy", "wz", "vx", "vy", "vz")
#: Components of a planar twist ``[ω; v_x; v_y]``.
PLANAR_COMPONENTS: tuple[str, ...] = ("wz", "vx", "vy")


def _component_rows(components: Sequence[str], valid: tuple[str, ...]) -> list[int]:
    comps = list(components) if not isinstance(components, str) else [components]
    bad = [c for c in comps if c not in valid]
    if not comps or bad or len(set(comps)) != len(comps):
        raise InputError(f"components must be distinct names among {', '.join(valid)}; "
                         f"got {comps}")
    return [valid.index(c) for c in comps]


def _check_joint_types(joint_types: Sequence[str] | None, n: int) -> tuple[str, ...]:
    if joint_types is None:
        return ("revolute",) * n
    if isinstance(joint_types, str):
        raise InputError(
            "joint_types must be a sequence of joint type names, one per joint "
            f"(e.g. ['revolute', 'prismatic']); got the single string {joint_types!r}"
        )
    out = tuple(joint_types)
    if len(out) != n:
        raise InputError(f"joint_types must give one type per joint ({n}); got {len(out)}")
    for i, t in enumerate(out):
        if t not in JOINT_TYPES:
            raise InputError(
                f"unknown joint type {t!r} for joint {i}; expected one of: {', '.join(JOINT_TYPES)}"
            )
    return out


def dh_transform(d: ArrayLike, theta: ArrayLike, a: ArrayLike, alpha: ArrayLike, *,
                 convention: Convention = "standard") -> FloatArray:
    """The transform between consecutive Denavit–Hartenberg frames.

    * ``"standard"`` (Denavit–Hartenberg, Spong):
      ``T_{i-1,i} = Rot_z(θ_i) Trans_z(d_i) Trans_x(a_i) Rot_x(α_i)``.
    * ``"modified"`` (Craig): ``T_{i-1,i} = Rot_x(α_{i-1}) Trans_x(a_{i-1})
      Rot_z(θ_i) Trans_z(d_i)``; here ``a`` and ``alpha`` are ``a_{i-1}`` and
      ``α_{i-1}``.

    Parameters
    ----------
    d, theta, a, alpha : array_like, shape (*batch,)
        Broadcast against each other. Angles in radians.
    convention : {"standard", "modified"}

    Returns
    -------
    ndarray, shape (*batch, 4, 4)
    """
    dd, th, aa, al = np.broadcast_arrays(
        *(check_finite_array(x, nm) for x, nm in ((d, "d"), (theta, "theta"), (a, "a"),
                                                    (alpha, "alpha")))
    )
    # Rot_z(θ) Trans_z(d) and Trans_x(a) Rot_x(α) = Rot_x(α) Trans_x(a): screw motions
    # about z and x (a rotation and a translation along the same axis commute)
    about_z = make_transform(rotation_about(_Z, th), dd[..., None] * _Z)
    about_x = make_transform(rotation_about(_X, al), aa[..., None] * _X)
    if convention == "standard":
        return about_z @ about_x
    if convention == "modified":
        return about_x @ about_z
    raise InputError(f"unknown DH convention {convention!r}; expected one of: standard, modified")


@dataclass(frozen=True, eq=False)
class SerialChain:
    """A spatial serial chain of revolute and prismatic joints (immutable).

    Build one with :meth:`from_screws`, :meth:`from_dh` or :meth:`from_urdf`.

    Attributes
    ----------
    screws : ndarray, shape (n, 6), read-only
        Screw axes ``S_i = [ω_i; v_i]`` of the joints in world coordinates at
        ``q = 0`` (linear part at the world origin). Revolute: ``|ω| = 1`` and
        ``ω·v = 0``, ``v = -ω × r`` for a point ``r`` of the axis. Prismatic:
        ``ω = 0``, ``|v| = 1`` (the sliding direction).
    link_homes : ndarray, shape (n + 1, 4, 4), read-only
        World poses at ``q = 0`` of the frames reported by :meth:`link_transforms`:
        entry 0 the base (fixed) body, entry ``i`` (1 ≤ i ≤ n) the body moved by joint
        ``i`` (1-based), entry ``n`` the tip frame (``home``).
    joint_types : tuple of str, length n
        ``"revolute"`` or ``"prismatic"`` per joint.
    joint_names : tuple of str, length n
    link_names : tuple of str, length n + 1
        Names of the bodies: the base, then the body moved by each joint (the last is
        the tip body).

    Notes
    -----
    Forward kinematics: ``T_world_tip(q) = exp([S_1] q_1) ... exp([S_n] q_n) M``.
    Units: ``q`` in radians (revolute) or in the length unit of the model
    (prismatic).
    """

    screws: FloatArray
    link_homes: FloatArray
    joint_types: tuple[str, ...]
    joint_names: tuple[str, ...]
    link_names: tuple[str, ...]

    def __post_init__(self) -> None:
        s = check_finite_array(self.screws, "screws")
        if s.ndim != 2 or s.shape[1] != 6:
            raise ModelError(
                f"screws must have shape (n, 6), one [ω; v] row per joint; got shape {s.shape}"
            )
        n = s.shape[0]
        homes = check_transform(self.link_homes, "link_homes")
        if homes.shape != (n + 1, 4, 4):
            raise ModelError(
                f"link_homes must have shape ({n + 1}, 4, 4) for {n} joints; "
                f"got shape {homes.shape}"
            )
        types = _check_joint_types(self.joint_types, n)
        w = s[:, :3]
        v = s[:, 3:]
        wn = np.linalg.norm(w, axis=1)
        vn = np.linalg.norm(v, axis=1)
        for i, t in enumerate(types):
            if t == "revolute":
                if abs(wn[i] - 1.0) > UNIT_ATOL:
                    raise ModelError(
                        f"revolute joint {i} needs a unit angular part |ω| = 1; "
                        f"got |ω| = {wn[i]:.12g}"
                    )
                pitch = float(w[i] @ v[i])
                if abs(pitch) > PITCH_ATOL * max(1.0, vn[i]):
                    raise ModelError(
                        f"revolute joint {i} needs a screw of zero pitch (ω·v = 0); got ω·v = "
                        f"{pitch:.3g} (a helical joint, not supported)"
                    )
            else:
                if wn[i] > UNIT_ATOL or abs(vn[i] - 1.0) > UNIT_ATOL:
                    raise ModelError(
                        f"prismatic joint {i} needs ω = 0 and a unit direction |v| = 1; got "
                        f"|ω| = {wn[i]:.3g}, |v| = {vn[i]:.12g}"
                    )
        jn = check_names(self.joint_names, n, "joint_names", "joint")
        ln = check_names(self.link_names, n + 1, "link_names", "link")
        object.__setattr__(self, "screws", readonly_float(s))
        object.__setattr__(self, "link_homes", readonly_float(homes))
        object.__setattr__(self, "joint_types", types)
        object.__setattr__(self, "joint_names", jn)
        object.__setattr__(self, "link_names", ln)

    # ------------------------------------------------------------------ builders

    @classmethod
    def from_screws(cls, screws: ArrayLike, home: ArrayLike, *,
                    names: Sequence[str] | None = None,
                    link_homes: ArrayLike | None = None) -> SerialChain:
        """A chain from its space-frame product of exponentials.

        Parameters
        ----------
        screws : array_like, shape (n, 6)
            Joint screw axes ``[ω; v]`` in world coordinates at ``q = 0``. A row with
            ``|ω| = 1`` (and zero pitch) is a revolute joint, a row with ``ω = 0`` and
            ``|v| = 1`` a prismatic joint. Anything else raises :class:`ModelError`.
        home : array_like, shape (4, 4)
            ``M``, the world pose of the tip frame at ``q = 0``.
        names : sequence of str, optional
            Joint names (default ``joint0``, ``joint1``, ...).
        link_homes : array_like, shape (n - 1, 4, 4), optional
            World poses at ``q = 0`` of frames fixed to the intermediate bodies 1..n-1
            (reported by :meth:`link_transforms`). By default each is ``home``: the
            frame fixed to that body that coincides with the tip frame at ``q = 0``.

        Returns
        -------
        SerialChain

        Raises
        ------
        ModelError
            Screws that are neither unit revolute nor unit prismatic axes, a
            non-rigid ``home``, wrong shapes.
        """
        s = check_finite_array(screws, "screws")
        if s.ndim != 2 or s.shape[1] != 6:
            raise ModelError(
                f"screws must have shape (n, 6), one [ω; v] row per joint; got shape {s.shape}"
            )
        n = s.shape[0]
        if n == 0:
            raise ModelError("a serial chain needs at least one joint; got screws of shape (0, 6)")
        m = check_transform(home, "home")
        if m.shape != (4, 4):
            raise ModelError(f"home must have shape (4, 4); got shape {m.shape}")
        if link_homes is None:
            mid = np.broadcast_to(m, (max(n - 1, 0), 4, 4))
        else:
            mid = check_transform(link_homes, "link_homes")
            if mid.shape != (max(n - 1, 0), 4, 4):
                raise ModelError(
                    f"link_homes must have shape ({max(n - 1, 0)}, 4, 4): one pose per "
                    f"intermediate body; got shape {mid.shape}"
                )
        homes = np.concatenate([np.eye(4)[None], mid, m[None]], axis=0)
        wn = np.linalg.norm(s[:, :3], axis=1)
        types = tuple("prismatic" if wn[i] <= UNIT_ATOL else "revolute" for i in range(n))
        return cls(
            screws=s,
            link_homes=homes,
            joint_types=types,
            joint_names=check_names(names, n, "names", "joint"),
            link_names=("base", *(f"link{i}" for i in range(1, n)), "tip"),
        )

    @classmethod
    def from_dh(cls, params: ArrayLike, *, convention: Convention = "standard",
                joint_types: Sequence[str] | None = None, base: ArrayLike | None = None,
                tool: ArrayLike | None = None,
                names: Sequence[str] | None = None) -> SerialChain:
        """A chain from Denavit–Hartenberg parameters.

        Parameters
        ----------
        params : array_like, shape (n, 4)
            One row per joint ``i = 1..n``.

            * ``convention="standard"``: columns ``(d_i, θ_offset_i, a_i, α_i)``;
              ``T_{i-1,i} = Rot_z(θ_i) Trans_z(d_i) Trans_x(a_i) Rot_x(α_i)``. Joint
              ``i`` moves along / about the ``z`` axis of frame ``i-1``.
            * ``convention="modified"`` (Craig): columns
              ``(α_{i-1}, a_{i-1}, θ_offset_i, d_i)``;
              ``T_{i-1,i} = Rot_x(α_{i-1}) Trans_x(a_{i-1}) Rot_z(θ_i) Trans_z(d_i)``.
              Joint ``i`` moves along / about the ``z`` axis of frame ``i``.

            A revolute joint adds ``q_i`` to ``θ_i = θ_offset_i + q_i``; a prismatic
            joint to ``d_i + q_i``. Angles in radians.
        convention : {"standard", "modified"}
        joint_types : sequence of {"revolute", "prismatic"}, optional
            Default: all revolute.
        base : array_like, shape (4, 4), optional
            World pose of DH frame 0. Default identity.
        tool : array_like, shape (4, 4), optional
            Pose of the tip frame in DH frame ``n``. Default identity.
        names : sequence of str, optional
            Joint names.

        Returns
        -------
        SerialChain
            Its :meth:`link_transforms` are ``base`` (entry 0), the world poses of DH
            frames ``1..n-1`` and the tip (DH frame ``n`` times ``tool``).

        Raises
        ------
        InputError
            Unknown convention or joint type, wrong shapes, non-finite values.
        """
        if convention not in ("standard", "modified"):
            raise InputError(
                f"unknown DH convention {convention!r}; expected one of: standard, modified"
            )
        p = check_finite_array(params, "params")
        if p.ndim != 2 or p.shape[1] != 4 or p.shape[0] == 0:
            cols = ("(d, theta_offset, a, alpha)" if convention == "standard"
                    else "(alpha_prev, a_prev, theta_offset, d)")
            raise InputError(
                f"params must have shape (n, 4) with n >= 1 and columns {cols} for the "
                f"{convention} convention; got shape {p.shape}"
            )
        n = p.shape[0]
        types = _check_joint_types(joint_types, n)
        t0 = np.eye(4) if base is None else check_transform(base, "base")
        tt = np.eye(4) if tool is None else check_transform(tool, "tool")
        for nm, t in (("base", t0), ("tool", tt)):
            if t.shape != (4, 4):
                raise InputError(f"{nm} must have shape (4, 4); got shape {t.shape}")
        if convention == "standard":
            d, th, a, al = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
        else:
            al, a, th, d = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
        steps = dh_transform(d, th, a, al, convention=convention)
        frames = [t0]
        for i in range(n):
            frames.append(frames[-1] @ steps[i])
        screws = np.zeros((n, 6))
        for i in range(n):
            # standard: joint i+1 acts about z of frame i; modified: about z of frame i+1
            f = frames[i] if convention == "standard" else frames[i + 1]
            z, o = f[:3, 2], f[:3, 3]
            if types[i] == "revolute":
                screws[i, :3] = z
                screws[i, 3:] = np.cross(o, z)  # v = -ω × r
            else:
                screws[i, 3:] = z
        homes = np.stack([*frames[:n], frames[n] @ tt])
        return cls(
            screws=screws,
            link_homes=homes,
            joint_types=types,
            joint_names=check_names(names, n, "names", "joint"),
            link_names=("base", *(f"link{i}" for i in range(1, n)), "tip"),
        )

    @classmethod
    def from_urdf(cls, path_or_string: str | os.PathLike[str], *, root_link: str,
                  tip_link: str) -> SerialChain:
        """The chain of joints from ``root_link`` to ``tip_link`` of a URDF model.

        See :func:`manipulability.urdf.load_chain` (no optional dependency; only the
        kinematic tree is read).

        Parameters
        ----------
        path_or_string : str or path-like
            A URDF file, or the URDF XML itself (a string containing ``<robot``).
        root_link, tip_link : str
            World is the frame of ``root_link``; the tip frame is ``tip_link``'s.

        Returns
        -------
        SerialChain

        Raises
        ------
        ModelError
            Unknown links, ``tip_link`` not below ``root_link``, unsupported joints.
        """
        from .urdf import load_chain

        return load_chain(path_or_string, root_link=root_link, tip_link=tip_link)

    # ------------------------------------------------------------------ queries

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        return int(self.screws.shape[0])

    @property
    def home(self) -> FloatArray:
        """``M``: world pose of the tip frame at ``q = 0``, shape (4, 4)."""
        return self.link_homes[-1]

    @cached_property
    def _walk(self) -> _WalkConstants:
        """The chain as constant joint frames (:class:`_WalkConstants`), computed once.

        Joint ``i``'s frame ``F_i`` (world pose at ``q = 0``) has its ``z`` axis along
        the joint axis (revolute: ``ω̂ = ω / |ω|`` through ``r = ω̂ × v / |ω|``, the
        point of the axis nearest the world origin; prismatic: the sliding direction
        ``v / |v|``). Then ``exp([S_i] q) = F_i Z_i(q) F_i⁻¹`` with ``Z_i(q)`` the
        turn ``Rot_z(a q)`` and slide ``Trans_z(h a q)`` (revolute, ``a = |ω|``, pitch
        ``h = ω̂·v / a``, zero within the model's tolerance) or the slide
        ``Trans_z(|v| q)`` (prismatic), so that ``Q_i = P_i F_i`` obeys
        ``Q_i = Q_{i-1} X_i Z_i(q_i)`` with constant ``X_i = F_{i-1}⁻¹ F_i``
        (``F_0 = I``): per joint one product with a constant and a turn of two
        columns, the world axis and its point read off ``Q_{i-1} X_i``."""
        n = self.n
        frames = np.empty((n + 1, 4, 4))
        frames[0] = np.eye(4)
        scale = np.ones(n)
        pitch = np.zeros(n)
        for i, t in enumerate(self.joint_types):
            w, v = self.screws[i, :3], self.screws[i, 3:]
            if t == "prismatic":
                scale[i] = float(np.linalg.norm(v))
                z, origin = v / scale[i], np.zeros(3)
            else:
                scale[i] = float(np.linalg.norm(w))
                z, vh = w / scale[i], v / scale[i]
                pitch[i] = float(z @ vh)
                origin = np.cross(z, vh)
            helper = np.eye(3)[int(np.argmin(np.abs(z)))]
            x = np.cross(z, helper)
            x /= np.linalg.norm(x)
            frames[i + 1] = make_transform(np.stack([x, np.cross(z, x), z], axis=1), origin)
        inv = np.linalg.inv(frames)
        steps = inv[:-1] @ frames[1:]                       # X_i = F_{i-1}⁻¹ F_i
        # rows for one matrix product with R: [X_Rᵀ; X_pᵀ] (4, 3) per joint
        rows = np.concatenate([np.swapaxes(steps[:, :3, :3], 1, 2), steps[:, None, :3, 3]], axis=1)
        ends = inv @ self.link_homes                        # F_i⁻¹ H_i: link frames from Q_i
        out = _WalkConstants(rows, scale, pitch, ends,
                             np.array([t == "prismatic" for t in self.joint_types], dtype=bool))
        for arr in out:
            arr.setflags(write=False)
        return out

    def _blocks(self, q2: FloatArray, upto: int) -> Iterator[tuple[slice, _Walked]]:
        """The chain walked over the configurations ``q2`` (count, n) block by block,
        the batch the last (contiguous) axis of every array: each joint is a handful of
        vector operations over the whole block, no matrix product per configuration.
        Yields the slice of ``q2`` and :class:`_Walked` for the first ``upto`` joints."""
        wc = self._walk
        count = q2.shape[0]
        for start in range(0, max(count, 1), _BLOCK):
            qt = q2[start:start + _BLOCK].T                    # (n, C)
            c = qt.shape[1]
            rot = np.empty((upto + 1, 3, 3, c))
            pos = np.empty((upto + 1, 3, c))
            axis = np.empty((upto, 3, c))
            ref = np.empty((upto, 3, c))
            rot[0] = np.eye(3)[:, :, None]
            pos[0] = 0.0
            for i in range(upto):
                pr = np.matmul(wc.rows[i], rot[i])             # (3, 4, C): Q_{i-1} X_i
                np.add(pr[:, 3], pos[i], out=ref[i])           # the axis' point, world
                axis[i] = pr[:, 2]                             # its direction
                th = wc.scale[i] * qt[i]
                nxt, nxt_p = rot[i + 1], pos[i + 1]
                nxt[:, 2] = pr[:, 2]
                if wc.prismatic[i]:
                    nxt[:, :2] = pr[:, :2]
                    np.multiply(pr[:, 2], th, out=nxt_p)
                    nxt_p += ref[i]
                    continue
                cs, sn = np.cos(th), np.sin(th)                # turn columns x, y by θ
                np.multiply(pr[:, 0], cs, out=nxt[:, 0])
                nxt[:, 0] += pr[:, 1] * sn
                np.multiply(pr[:, 1], cs, out=nxt[:, 1])
                nxt[:, 1] -= pr[:, 0] * sn
                nxt_p[:] = ref[i]
                if wc.pitch[i] != 0.0:
                    nxt_p += pr[:, 2] * (wc.pitch[i] * th)
            yield slice(start, start + c), _Walked(rot, pos, axis, ref)

    def _link_poses(self, q: FloatArray, links: Sequence[int]) -> FloatArray:
        """World poses ``P_i H_i = Q_i F_i⁻¹ H_i`` of the given links: (*batch, len, 4, 4)."""
        n = self.n
        q2 = q.reshape(-1, n)
        ends = self._walk.ends
        out = np.zeros((q2.shape[0], len(links), 4, 4))
        out[..., 3, 3] = 1.0
        for sl, wk in self._blocks(q2, max(links)):
            for j, i in enumerate(links):
                out[sl, j, :3, :3] = np.matmul(ends[i, :3, :3].T, wk.rot[i]).transpose(2, 0, 1)
                out[sl, j, :3, 3] = (np.matmul(ends[i, :3, 3], wk.rot[i]) + wk.pos[i]).T
        return out.reshape(*q.shape[:-1], len(links), 4, 4)

    def forward(self, q: ArrayLike) -> FloatArray:
        """World pose of the tip frame, ``T_world_tip``.

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        ndarray, shape (*batch, 4, 4)
        """
        qq = check_vector(q, "q", size=self.n)
        return self._link_poses(qq, [self.n])[..., 0, :, :]

    def link_transforms(self, q: ArrayLike) -> FloatArray:
        """World poses of the frames fixed to each body of the chain.

        Entry 0 is the base body (does not depend on ``q``), entry ``i`` (1 ≤ i ≤ n)
        the body moved by joint ``i`` (1-based; ``q[..., i-1]``), whose frame is the
        one whose home pose is ``link_homes[i]``: for DH chains DH frame ``i``, for
        URDF chains the frame of the child link of the ``i``-th movable joint, for
        :meth:`from_screws` chains the given ``link_homes`` (default: the frame that
        coincides with the tip at ``q = 0``). Entry ``n`` is always the tip frame,
        equal to :meth:`forward`.

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        ndarray, shape (*batch, n + 1, 4, 4)
        """
        qq = check_vector(q, "q", size=self.n)
        return self._link_poses(qq, range(self.n + 1))

    def _link_index(self, link: int | str) -> int:
        if isinstance(link, str):
            if link not in self.link_names:
                raise InputError(
                    f"unknown link {link!r}; expected one of: {', '.join(self.link_names)}"
                )
            return self.link_names.index(link)
        if isinstance(link, (bool, np.bool_)) or not isinstance(link, (int, np.integer)):
            raise InputError(f"link must be an index in 0..{self.n} or a link name; got {link!r}")
        idx = int(link)
        if not 0 <= idx <= self.n:
            raise InputError(f"link index must be in 0..{self.n}; got {idx}")
        return idx

    def space_jacobian(self, q: ArrayLike) -> FloatArray:
        """The space Jacobian: joint screws at configuration ``q`` in world coordinates.

        Column ``i`` is ``Ad(P_{i-1}) S_i`` with ``P_{i-1}`` the product of the first
        ``i - 1`` exponentials: the twist ``[ω; v]`` of body ``i`` relative to body
        ``i - 1`` per unit joint rate, linear part at the **world origin**.

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        ndarray, shape (*batch, 6, n)
        """
        qq = check_vector(q, "q", size=self.n)
        return self._jacobian(qq, self.n, np.zeros(3), "world")

    def jacobian(self, q: ArrayLike, *, point: ArrayLike | None = None,
                 frame: Frame = "world") -> FloatArray:
        """Geometric Jacobian of the tip body's twist ``[ω; v]`` at ``point``.

        ``J(q) @ qdot`` is the angular velocity of the tip body and the velocity of
        the tip-body point that is currently at ``point``.

        Parameters
        ----------
        q : array_like, shape (*batch, n)
        point : array_like, shape (*batch, 3), optional
            World coordinates of the reference point (for both values of ``frame``).
            Default: the tip frame's origin at ``q``.
        frame : {"world", "tip"}
            Axes the twist is expressed in: world axes, or the tip frame's axes at
            ``q`` (``[R^T ω; R^T v]``, ``R`` the tip rotation).

        Returns
        -------
        ndarray, shape (*batch, 6, n)
        """
        return self.link_jacobian(q, self.n, point=point, frame=frame)

    def link_jacobian(self, q: ArrayLike, link: int | str, *, point: ArrayLike | None = None,
                      frame: Literal["world", "link"] | Frame = "world") -> FloatArray:
        """Geometric Jacobian of the twist of any body of the chain at ``point``.

        Columns of joints beyond ``link`` are zero; ``link = n`` (or the tip's name)
        gives :meth:`jacobian`.

        Parameters
        ----------
        q : array_like, shape (*batch, n)
        link : int or str
            Body index in ``0..n`` (as in :meth:`link_transforms`) or its name in
            :attr:`link_names`.
        point : array_like, shape (*batch, 3), optional
            World coordinates of the reference point. Default: the origin of that
            body's frame (``link_transforms(q)[..., link, :3, 3]``).
        frame : {"world", "link"}
            Axes: world axes, or that body's frame axes (``"tip"`` is accepted as a
            synonym of ``"link"``).

        Returns
        -------
        ndarray, shape (*batch, 6, n)
        """
        if frame not in ("world", "link", "tip"):
            raise InputError(f"unknown frame {frame!r}; expected one of: world, tip (or link)")
        idx = self._link_index(link)
        qq = check_vector(q, "q", size=self.n)
        pt = None if point is None else check_vector(point, "point", size=3)
        return self._jacobian(qq, idx, pt, frame)

    def _jacobian(self, q: FloatArray, idx: int, point: FloatArray | None,
                  frame: str) -> FloatArray:
        """:meth:`link_jacobian` of checked inputs (``q`` (*batch, n), ``point``
        (*batch, 3) or ``None``), block by block over the batch."""
        n = self.n
        batch = q.shape[:-1] if point is None else np.broadcast_shapes(q.shape[:-1],
                                                                       point.shape[:-1])
        q2 = np.broadcast_to(q, (*batch, n)).reshape(-1, n)
        pt2 = None if point is None else np.broadcast_to(point, (*batch, 3)).reshape(-1, 3)
        wc = self._walk
        end = wc.ends[idx]                                   # link frame = Q_idx end
        if _compiled.enabled():
            out = _compiled.chain_jacobian(q2, wc.rows, wc.scale, wc.pitch, wc.prismatic, idx,
                                           end, pt2, frame != "world")
            return out.reshape(*batch, 6, n)
        prismatic = wc.prismatic[:idx]
        out = np.empty((q2.shape[0], 6, n))
        for sl, wk in self._blocks(q2, idx):
            r_end = wk.rot[idx]
            pt = (np.matmul(end[:3, 3], r_end) + wk.pos[idx] if pt2 is None
                  else pt2[sl].T)                                 # (3, C), world
            d = pt - wk.ref                                       # (idx, 3, C)
            w = wk.axis
            blk = out[sl].transpose(1, 2, 0)                      # (6, n, C) view
            blk[:3, :idx] = w.transpose(1, 0, 2)
            # revolute: the velocity of the point, ω × (p − a); prismatic: the direction
            blk[3, :idx] = w[:, 1] * d[:, 2] - w[:, 2] * d[:, 1]
            blk[4, :idx] = w[:, 2] * d[:, 0] - w[:, 0] * d[:, 2]
            blk[5, :idx] = w[:, 0] * d[:, 1] - w[:, 1] * d[:, 0]
            if prismatic.any():
                blk[3:, :idx][:, prismatic] = w[prismatic].transpose(1, 0, 2)
                blk[:3, :idx][:, prismatic] = 0.0
            blk[:, idx:] = 0.0
            if frame != "world":                                  # components in link axes
                r_link = np.matmul(end[:3, :3].T, r_end)          # (3, 3, C)
                ang = np.einsum("akc,ajc->kjc", r_link, blk[:3])
                lin = np.einsum("akc,ajc->kjc", r_link, blk[3:])
                blk[:3], blk[3:] = ang, lin
        for i in range(idx):          # screws not exactly unit, or of a tiny pitch
            if not wc.prismatic[i] and wc.pitch[i] != 0.0:
                out[:, 3:, i] += wc.pitch[i] * out[:, :3, i]
            if wc.scale[i] != 1.0:
                out[:, :, i] *= wc.scale[i]
        return out.reshape(*batch, 6, n)

    def system(self, q: ArrayLike, *, point: ArrayLike | None = None, frame: Frame = "world",
               components: Sequence[str] = TWIST_COMPONENTS) -> System:
        """The chain as a :class:`~manipulability.system.System`: no constraints, every
        joint active, the tip twist (components chosen by name) as the task.

        Parameters
        ----------
        q : array_like, shape (*batch, n)
        point, frame
            As for :meth:`jacobian`.
        components : sequence of str
            Task components among ``wx wy wz vx vy vz`` (default all six).

        Returns
        -------
        System
            ``J_C`` of shape ``(*batch, 0, n)``; with unit joint rates the velocity
            ellipsoid is Yoshikawa's.
        """
        rows = _component_rows(components, TWIST_COMPONENTS)
        if frame not in ("world", "link", "tip"):
            raise InputError(f"unknown frame {frame!r}; expected one of: world, tip (or link)")
        labels = tuple(TWIST_COMPONENTS[r] for r in rows)
        qq = check_vector(q, "q", size=self.n)
        pt = None if point is None else check_vector(point, "point", size=3)
        jt = self._jacobian(qq, self.n, pt, frame)          # checked once, fresh
        if rows != list(range(6)):
            jt = np.ascontiguousarray(jt[..., rows, :])
        batch = jt.shape[:-2]
        qs = np.array(np.broadcast_to(qq, (*batch, self.n)))   # never the caller's array
        return System._from_builder(
            np.zeros((*batch, 0, self.n)), jt, np.ones(self.n, dtype=bool), self.joint_names,
            labels, q=qs,
            column_blocks={nm: slice(i, i + 1) for i, nm in enumerate(self.joint_names)},
            block_kinds=dict.fromkeys(self.joint_names, "joint"),
            description=f"serial chain of {self.n} joints; task: tip twist "
                        f"({', '.join(labels)}) in {frame} axes",
            mechanism=self)


@dataclass(frozen=True, eq=False)
class PlanarChain:
    """A planar serial chain of revolute and prismatic joints (immutable).

    Link ``i`` (1-based) starts at joint ``i`` and ends at joint ``i + 1`` (the last
    ends at the tip). A revolute joint ``i`` turns link ``i`` by ``q_i`` relative to
    link ``i - 1``; a prismatic joint ``i`` lengthens link ``i`` to ``lengths[i-1] +
    q_i`` along its direction. The absolute angle of link ``i`` is
    ``φ_i = base_angle + Σ_{j ≤ i, revolute} q_j``.

    Parameters
    ----------
    lengths : array_like, shape (n,)
        Link lengths (for a prismatic joint, its link length at ``q = 0``).
    base : array_like, shape (2,)
        Position of joint 1 in the world plane.
    base_angle : float
        Direction of link 1 at ``q = 0`` (radians, from the world ``x`` axis).
    joint_types : sequence of {"revolute", "prismatic"}, optional
        Default: all revolute.
    """

    lengths: FloatArray
    base: FloatArray = field(default_factory=lambda: np.zeros(2))
    base_angle: float = 0.0
    joint_types: tuple[str, ...] = ()

    def __init__(self, lengths: ArrayLike, *, base: ArrayLike = (0.0, 0.0),
                 base_angle: float = 0.0, joint_types: Sequence[str] | None = None) -> None:
        ln = check_finite_array(lengths, "lengths")
        if ln.ndim != 1 or ln.size == 0:
            raise InputError(
                "lengths must be a 1-D array with one length per link (n >= 1); "
                f"got shape {ln.shape}"
            )
        b = check_vector(base, "base", size=2)
        if b.shape != (2,):
            raise InputError(f"base must have shape (2,); got shape {b.shape}")
        ang = check_finite_array(base_angle, "base_angle")
        if ang.shape != ():
            raise InputError(f"base_angle must be a scalar (radians); got shape {ang.shape}")
        object.__setattr__(self, "lengths", readonly_float(ln))
        object.__setattr__(self, "base", readonly_float(b))
        object.__setattr__(self, "base_angle", float(ang))
        object.__setattr__(self, "joint_types", _check_joint_types(joint_types, ln.size))

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        return int(self.lengths.size)

    def _geometry(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        qq = check_vector(q, "q", size=self.n)
        rev = np.array([t == "revolute" for t in self.joint_types])
        phi = self.base_angle + np.cumsum(np.where(rev, qq, 0.0), axis=-1)  # (*b, n)
        length = self.lengths + np.where(rev, 0.0, qq)
        steps = length[..., None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        pos = np.concatenate(
            [np.broadcast_to(self.base, (*qq.shape[:-1], 1, 2)),
             self.base + np.cumsum(steps, axis=-2)], axis=-2)
        return pos, phi

    def joint_positions(self, q: ArrayLike) -> FloatArray:
        """Positions of joints ``1..n`` and of the tip.

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        ndarray, shape (*batch, n + 1, 2)
            Entry 0 is joint 1 (= ``base``), entry ``i`` joint ``i + 1``, entry ``n``
            the tip.
        """
        return self._geometry(q)[0]

    def forward(self, q: ArrayLike) -> FloatArray:
        """Tip pose ``(x, y, φ)``, ``φ`` the absolute angle of the last link.

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        ndarray, shape (*batch, 3)
        """
        pos, phi = self._geometry(q)
        return np.concatenate([pos[..., -1, :], phi[..., -1:]], axis=-1)

    def jacobian(self, q: ArrayLike, *, point: ArrayLike | None = None) -> FloatArray:
        """Jacobian of the tip body's planar twist ``[ω, v_x, v_y]`` at ``point``.

        Parameters
        ----------
        q : array_like, shape (*batch, n)
        point : array_like, shape (*batch, 2), optional
            World coordinates of the reference point. Default: the tip.

        Returns
        -------
        ndarray, shape (*batch, 3, n)
            Revolute column ``i``: ``[1, -(p_y - r_y), p_x - r_x]`` with ``r`` the
            joint position; prismatic column: ``[0, cos φ_i, sin φ_i]``.
        """
        return self.link_jacobian(q, self.n, point=point)

    def link_jacobian(self, q: ArrayLike, link: int, *,
                      point: ArrayLike | None = None) -> FloatArray:
        """Jacobian of the planar twist ``[ω, v_x, v_y]`` of body ``link`` at ``point``.

        Body 0 is the (fixed) base, body ``i`` (1 ≤ i ≤ n) is link ``i``, moved by
        joints ``1..i``; columns of joints beyond ``link`` are zero.
        ``link_jacobian(q, n)`` is :meth:`jacobian`.

        Parameters
        ----------
        q : array_like, shape (*batch, n)
        link : int
            Body index in ``0..n``.
        point : array_like, shape (*batch, 2), optional
            World coordinates of the reference point. Default: the end of that link,
            ``joint_positions(q)[..., link, :]`` (the tip for ``link = n``, the base
            for ``link = 0``).

        Returns
        -------
        ndarray, shape (*batch, 3, n)
        """
        if isinstance(link, (bool, np.bool_)) or not isinstance(link, (int, np.integer)):
            raise InputError(f"link must be an index in 0..{self.n}; got {link!r}")
        idx = int(link)
        if not 0 <= idx <= self.n:
            raise InputError(f"link index must be in 0..{self.n}; got {idx}")
        pos, phi = self._geometry(q)
        pt = pos[..., idx, :] if point is None else check_vector(point, "point", size=2)
        rev = np.array([t == "revolute" for t in self.joint_types])
        d = pt[..., None, :] - pos[..., :-1, :]  # (*b, n, 2)
        d, c, s = np.broadcast_arrays(d, np.cos(phi)[..., None], np.sin(phi)[..., None])
        w = np.broadcast_to(rev.astype(float), d.shape[:-1])
        vx = np.where(rev, -d[..., 1], c[..., 0])
        vy = np.where(rev, d[..., 0], s[..., 0])
        out = np.stack([w, vx, vy], axis=-2)
        out[..., :, idx:] = 0.0
        return out

    def system(self, q: ArrayLike, *, point: ArrayLike | None = None,
               components: Sequence[str] = PLANAR_COMPONENTS) -> System:
        """The chain as a :class:`~manipulability.system.System`: no constraints, every
        joint active, the tip's planar twist (components among ``wz vx vy``) as the task.

        Returns
        -------
        System
            ``J_C`` of shape ``(*batch, 0, n)``.
        """
        rows = _component_rows(components, PLANAR_COMPONENTS)
        qq = check_vector(q, "q", size=self.n)
        jt = self.jacobian(qq, point=point)[..., rows, :]
        names = tuple(f"q{i + 1}" for i in range(self.n))
        return System(np.zeros((*jt.shape[:-2], 0, self.n)), jt, np.ones(self.n, dtype=bool),
                      names, tuple(components), q=qq,
                      column_blocks={nm: slice(i, i + 1) for i, nm in enumerate(names)},
                      block_kinds=dict.fromkeys(names, "joint"),
                      description=f"planar serial chain of {self.n} joints; task: tip twist "
                                  f"({', '.join(components)})", mechanism=self)
