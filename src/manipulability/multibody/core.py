"""Any mechanism: bodies, joints, loop closures and a task, as immutable objects.

A :class:`Mechanism` is a spanning tree of :class:`Joint` objects rooted at the
ground body, plus :class:`LoopClosure` objects (cut joints) that close the kinematic
loops, plus :class:`Contact` objects (contacts with a model of
:mod:`manipulability.contacts`, between fingers and an object or feet and the
ground), plus a :class:`Task` (body, point, components). From joint values it
computes the forward kinematics over the tree, the constraint Jacobian ``J_C`` of
the loop closures and contacts and the task Jacobian ``J_T``, and hands them with the active mask to
:func:`manipulability.analyze`. :meth:`Mechanism.assemble` solves the loop closures
for the passive joints.

Conventions
-----------
* Twists are ``[ω; v]`` in world axes. Body Jacobians are computed with the linear
  part at the world origin and shifted where needed; ``J_T`` has its linear part at
  the task point, in world axes.
* A joint's frame sits at ``origin`` (pose in the parent body's frame). At zero joint
  values the child body's frame coincides with the joint frame; in general
  ``T_parent_child = origin @ M(q)``. ``axis`` (and ``axis2``) are given in the joint
  frame and normalised.
* Joint coordinates and joint rates, per joint type (``nq == nv`` for every type):

  ==============  ====  ===========================================================
  type            nv    coordinates ``q`` and rates
  ==============  ====  ===========================================================
  revolute        1     angle about ``axis``; rate ``q̇``
  prismatic       1     displacement along ``axis``; rate ``q̇``
  cylindrical     2     (angle, displacement) about / along ``axis``; rates ``q̇``
  universal       2     ``M = exp(axis q1) exp(axis2 q2)``: ``axis`` fixed in the
                        parent, ``axis2`` carried by the first rotation; rates ``q̇``
  planar          3     (angle about the normal ``axis``, x, y) with
                        ``M = Trans(x u + y w) Rot(axis, angle)``, ``u, w`` an
                        orthonormal basis of the plane (:func:`plane_basis`); rates ``q̇``
  spherical       3     exponential coordinates ``q`` (rotation vector, in the joint
                        frame) of the child's rotation; the **rates are the relative
                        angular velocity about the fixed joint-frame axes** x, y, z
                        (not ``q̇``: ``Ṙ Rᵀ = skew(rates)``), so a spherical joint
                        never adds an artificial singularity
  fixed           0     none
  floating        6     ``(φ, p)``: rotation vector ``φ`` of the child's rotation and
                        position ``p`` of its origin, both in the joint frame,
                        ``M = [exp(φ) p; 0 1]``; the **rates are (ω, ṗ)**: the angular
                        velocity about the fixed joint-frame axes (``Ṙ Rᵀ =
                        skew(ω)``) and the velocity of the child's origin in
                        joint-frame axes. A free body (an object held by fingers, a
                        walking robot's trunk): from the ground, the rates are the
                        body's world angular velocity and the world velocity of its
                        origin. Not allowed as a cut joint (it constrains nothing)
  ==============  ====  ===========================================================

* Loop closures (cut joints) connect a frame ``origin`` on body ``parent`` with a
  frame ``child_origin`` on body ``child``; closed means the two frames are related
  by a motion the cut joint allows at zero cut-joint value: coincident frames, up
  to rotation about the axis for a revolute, etc. Each loop contributes
  ``6 − dof(cut joint)`` rows to ``J_C`` (``3 − dof`` for planar mechanisms): the
  derivative of its closure residual, which at an assembled configuration is an
  annihilator of the cut joint's motion subspace applied to the relative twist of
  the two bodies (``W S = 0``, rows orthonormal).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from .._validation import check_vector
from ..analysis import Analysis, analyze
from ..contacts import ContactModel, ContactType, contact_frame, contact_model
from ..errors import AssemblyError, InputError, ModelError
from ..spatial import check_rotation, check_transform, exp_twist, log_transform, make_transform

FloatArray = NDArray[np.float64]
#: Annotation of array fields: array_like when constructed, a read-only float
#: ndarray once the object exists.
ArrayField = Any

__all__ = [
    "JOINT_DOF",
    "JOINT_TYPES",
    "TASK_COMPONENTS",
    "Assembly",
    "Body",
    "Contact",
    "Joint",
    "LoopClosure",
    "Mechanism",
    "MechanismJacobians",
    "Task",
    "plane_basis",
]

#: Degrees of freedom (number of joint rates) of each joint type.
JOINT_DOF: dict[str, int] = {
    "revolute": 1, "prismatic": 1, "cylindrical": 2, "universal": 2,
    "planar": 3, "spherical": 3, "fixed": 0, "floating": 6,
}
JOINT_TYPES: tuple[str, ...] = tuple(JOINT_DOF)
#: Task components, in the order of a twist ``[ω; v]``.
TASK_COMPONENTS: tuple[str, ...] = ("wx", "wy", "wz", "vx", "vy", "vz")
_PLANAR_COMPONENTS = ("wz", "vx", "vy")
_PLANAR_IDX = np.array([2, 3, 4])
_AXIS_ATOL = 1e-12


def _readonly(a: ArrayLike) -> FloatArray:
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


def _check_type(kind: str, where: str) -> str:
    if not isinstance(kind, str) or kind not in JOINT_DOF:
        raise ModelError(f"{where}: unknown joint type {kind!r}; expected one of: "
                         f"{', '.join(JOINT_TYPES)}")
    return kind


def _unit(a: FloatArray) -> tuple[FloatArray, float]:
    """``a / |a|`` and ``|a|`` without overflow or underflow: ``a`` is first divided by
    its largest absolute component, so components up to the float maximum (whose
    plain norm overflows to inf) normalise correctly. ``a`` must be finite; the unit
    vector is all zeros when ``a`` is zero."""
    big = float(np.max(np.abs(a), initial=0.0))
    if big == 0.0:
        return np.zeros_like(a), 0.0
    scaled = a / big
    nrm = float(np.linalg.norm(scaled))  # in [1, sqrt(len(a))]
    return scaled / nrm, big * nrm  # the length may be inf; the direction never is


def _finite_vector(x: ArrayLike, name: str, size: int,
                   labels: Sequence[str] | None = None) -> FloatArray:
    """``x`` as a float vector of shape ``(size,)`` with finite entries; the error names
    the first bad entry (index, label when given, value)."""
    def what() -> str:
        if labels is None:
            return f"{name} must be {size} finite numbers"
        return (f"{name} must be {size} finite numbers (one per coordinate: "
                f"{', '.join(labels)})")
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError, OverflowError):
        arr = None
    if arr is None:
        seq = list(x) if isinstance(x, (list, tuple)) and len(x) == size else None
        for i, v in enumerate(seq or ()):
            try:
                float(v)
            except (TypeError, ValueError, OverflowError):
                lab = f" ({labels[i]})" if labels is not None else ""
                raise InputError(f"{what()}; {name}[{i}]{lab} is {_short(v)}, not a "
                                 "finite real number") from None
        raise InputError(f"{what()}; got {_short(x)}")
    if arr.shape != (size,):
        raise InputError(f"{what()}; got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        lab = f" ({labels[i]})" if labels is not None else ""
        raise InputError(f"{what()}; {name}[{i}]{lab} is {arr[i]}")
    return arr


def _first_repeat(items: Sequence[Any]) -> tuple[int, int] | None:
    """``(k, first)``: the first index ``k`` whose item already occurred, at ``first``."""
    seen: dict[Any, int] = {}
    for k, item in enumerate(items):
        if item in seen:
            return k, seen[item]
        seen[item] = k
    return None


def _short(v: Any, limit: int = 60) -> str:
    """``repr(v)``, shortened in the middle (a 400-digit integer, a long list)."""
    text = repr(v)
    if isinstance(v, int) and not isinstance(v, bool) and len(text) > limit:
        return f"an integer of {len(text.lstrip('-'))} digits ({text[:8]}…)"
    return text if len(text) <= limit else text[:limit - 21] + "…" + text[-20:]


def _check_axis(axis: ArrayLike, where: str) -> FloatArray:
    try:
        a = np.asarray(axis, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ModelError(f"{where}: expected 3 finite real numbers; got {axis!r}") from exc
    if a.shape != (3,):
        raise ModelError(f"{where}: expected a vector of length 3; got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ModelError(f"{where}: expected finite numbers; got {a.tolist()}")
    unit, nrm = _unit(a)
    if nrm < _AXIS_ATOL:
        raise ModelError(f"{where}: an axis must have non-zero length; got {a.tolist()}")
    return _readonly(unit)


def _check_pose(pose: ArrayLike | None, where: str) -> FloatArray:
    if pose is None:
        return _readonly(np.eye(4))
    try:
        t = check_transform(pose, where)
    except InputError as exc:
        raise ModelError(f"{where}: {exc}") from exc
    if t.shape != (4, 4):
        raise ModelError(f"{where}: expected one 4×4 transform; got shape {t.shape}")
    return _readonly(t)


def plane_basis(normal: ArrayLike) -> FloatArray:
    """An orthonormal basis ``(u, w)`` of the plane normal to ``normal``, with
    ``u × w = n``.

    ``u`` is the unit projection of the coordinate axis least aligned with ``n``
    (x first on ties), so the basis is deterministic.

    Parameters
    ----------
    normal : array_like, shape (3,)

    Returns
    -------
    ndarray, shape (2, 3)
        Rows ``u`` and ``w``.

    Raises
    ------
    InputError
        ``normal`` is not 3 finite numbers, or is zero.
    """
    raw = _finite_vector(normal, "plane_basis: normal", 3)
    n, nrm = _unit(raw)
    if nrm == 0.0:
        raise InputError(f"plane_basis: normal must not be zero; got {raw.tolist()}")
    e = np.eye(3)[int(np.argmin(np.abs(n)))]
    u = e - (e @ n) * n
    u /= np.linalg.norm(u)
    return np.stack([u, np.cross(n, u)])


@dataclass(frozen=True)
class Body:
    """A rigid body, known by its name.

    Attributes
    ----------
    name : str
    """

    name: str

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ModelError(f"body name must be a non-empty string; got {self.name!r}")


@dataclass(frozen=True, eq=False)
class Joint:
    """A joint of the spanning tree: ``T_parent_child = origin @ M(q) @ inv(child_origin)``.

    Parameters
    ----------
    name : str
    type : str
        One of :data:`JOINT_TYPES`.
    parent, child : str
        Body names.
    origin : array_like, shape (4, 4), optional
        Pose of the joint frame in the parent's frame (default identity).
    axis : array_like, shape (3,), optional
        Joint axis in the joint frame (normal of the plane for ``planar``); required
        for revolute, prismatic, cylindrical, universal and planar; ignored for
        spherical, fixed and floating. Normalised; zero length is an error.
    axis2 : array_like, shape (3,), optional
        Second axis of a universal joint (in the joint frame at zero values); must
        not be parallel to ``axis``.
    active : bool
        Whether the joint's rates are actuated (all of them, for a multi-DOF joint).
    child_origin : array_like, shape (4, 4), optional
        Pose of the joint frame in the child's frame (default identity):
        ``T_parent_child = origin @ M(q) @ inv(child_origin)``.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: ArrayField = field(default_factory=lambda: _readonly(np.eye(4)))
    axis: ArrayField = None
    axis2: ArrayField = None
    active: bool = False
    child_origin: ArrayField = field(default_factory=lambda: _readonly(np.eye(4)))

    def __post_init__(self) -> None:
        where = f"joint {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ModelError(f"joint name must be a non-empty string; got {self.name!r}")
        _check_type(self.type, f"{where}.type")
        object.__setattr__(self, "origin", _check_pose(self.origin, f"{where}.origin"))
        object.__setattr__(self, "child_origin",
                           _check_pose(self.child_origin, f"{where}.child_origin"))
        needs_axis = self.type not in ("spherical", "fixed", "floating")
        if needs_axis:
            if self.axis is None:
                raise ModelError(f"{where}.axis: a {self.type} joint needs an axis "
                                 "(3 numbers); none given")
            object.__setattr__(self, "axis", _check_axis(self.axis, f"{where}.axis"))
        else:
            object.__setattr__(self, "axis", None)
        if self.type == "universal":
            if self.axis2 is None:
                raise ModelError(f"{where}.axis2: a universal joint needs a second axis; "
                                 "none given")
            a2 = _check_axis(self.axis2, f"{where}.axis2")
            assert self.axis is not None
            if np.linalg.norm(np.cross(self.axis, a2)) < 1e-9:
                raise ModelError(f"{where}.axis2: must not be parallel to axis "
                                 f"{self.axis.tolist()}; got {a2.tolist()}")
            object.__setattr__(self, "axis2", a2)
        else:
            object.__setattr__(self, "axis2", None)
        if not isinstance(self.active, (bool, np.bool_)):
            raise ModelError(f"{where}.active: expected true or false; got {self.active!r}")
        object.__setattr__(self, "active", bool(self.active))

    @property
    def dof(self) -> int:
        """Number of joint rates."""
        return JOINT_DOF[self.type]

    def motion(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Joint transform ``M(q)`` and motion subspace ``S(q)`` in the joint frame.

        Parameters
        ----------
        q : ndarray, shape (dof,)

        Returns
        -------
        M : ndarray, shape (4, 4)
        S : ndarray, shape (6, dof)
            Columns: twist of the child relative to the parent per unit rate,
            in joint-frame axes, linear part at the joint frame's origin.
        """
        return _joint_motion(self.type, self.axis, self.axis2, q)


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


@dataclass(frozen=True, eq=False)
class LoopClosure:
    """A cut joint closing a kinematic loop between bodies ``parent`` and ``child``.

    Parameters
    ----------
    name : str
    type : str
        One of :data:`JOINT_TYPES` (the cut joint's type).
    parent, child : str
        The two bodies it connects.
    origin : array_like, shape (4, 4), optional
        Cut-joint frame on ``parent`` (pose in the parent's frame).
    child_origin : array_like, shape (4, 4), optional
        Cut-joint frame on ``child`` (pose in the child's frame). Closed means the
        two frames are related by a motion of the cut joint.
    axis, axis2 : array_like, shape (3,), optional
        As for :class:`Joint`, in the cut-joint frame (``axis2`` of a universal cut
        joint is fixed in the child's cut-joint frame).
    """

    name: str
    type: str
    parent: str
    child: str
    origin: ArrayField = field(default_factory=lambda: _readonly(np.eye(4)))
    child_origin: ArrayField = field(default_factory=lambda: _readonly(np.eye(4)))
    axis: ArrayField = None
    axis2: ArrayField = None

    def __post_init__(self) -> None:
        where = f"loop {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ModelError(f"loop name must be a non-empty string; got {self.name!r}")
        _check_type(self.type, f"{where}.type")
        if self.type == "floating":
            raise ModelError(f"{where}.type: a floating cut joint constrains nothing; "
                             "remove the loop, or use a floating tree joint")
        object.__setattr__(self, "origin", _check_pose(self.origin, f"{where}.origin"))
        object.__setattr__(self, "child_origin",
                           _check_pose(self.child_origin, f"{where}.child_origin"))
        if self.type in ("spherical", "fixed"):
            object.__setattr__(self, "axis", None)
        else:
            if self.axis is None:
                raise ModelError(f"{where}.axis: a {self.type} cut joint needs an axis; "
                                 "none given")
            object.__setattr__(self, "axis", _check_axis(self.axis, f"{where}.axis"))
        if self.type == "universal":
            if self.axis2 is None:
                raise ModelError(f"{where}.axis2: a universal cut joint needs a second "
                                 "axis; none given")
            object.__setattr__(self, "axis2", _check_axis(self.axis2, f"{where}.axis2"))
        else:
            object.__setattr__(self, "axis2", None)

    @property
    def n_constraints(self) -> int:
        """Rows of a spatial loop: ``6 − dof``."""
        return 6 - JOINT_DOF[self.type]


@dataclass(frozen=True, eq=False)
class Contact:
    """A contact between two bodies, with a contact model of
    :mod:`manipulability.contacts` (paper, Section II-A-1 and Fig. 2).

    Like a cut joint whose allowed motion is the contact model's motion basis ``Hᵀ``:
    the contact adds ``r = model.n_motions`` **passive** coordinates ``W`` (the
    relative motions the contact allows, paper eq. 5: ``v⁺ + Hᵀ W = v⁻``) and ``d``
    closure rows (6 spatial, 3 planar): the relative twist of ``child`` with
    respect to ``parent`` at the contact point, in contact-frame axes, minus
    ``Hᵀ W``. At zero contact coordinates these rows are exactly the paper's
    ``v⁻ − v⁺ − Hᵀ W``.

    Parameters
    ----------
    name : str
    type : str or ContactModel
        A contact type of :class:`manipulability.contacts.ContactType` by name
        (``"point_with_friction"``, ``"soft_finger"``, ``"rigid"``,
        ``"frictionless_point"``, the ``planar_*`` types, ``"custom"``), or a ready
        :class:`~manipulability.contacts.ContactModel`.
    parent : str
        The body that pushes (the finger, a foot's ground): the normal points from it
        into ``child``; the transmitted wrench is the one ``parent`` exerts on
        ``child`` (normal force compressive positive).
    child : str
        The other body (the held object, a foot). Either may be ``ground``.
    point : array_like, shape (3,)
        Contact point in the parent's frame.
    normal : array_like, shape (3,), optional
        Contact normal in the parent's frame (from parent into child); need not be
        unit length, must not be zero. Required except for rigid contacts (default
        the parent's z axis). Planar contacts need a normal in the xy plane.
    child_origin : array_like, shape (4, 4), optional
        Pose, in the child's frame, of the child-side contact frame: where the
        parent-side contact frame (origin ``point``, axes ``[t1, t2, n]``) is when the
        contact coordinates are zero (default identity). For a rigid contact it must
        coincide with the parent-side frame at assembly.
    tangent : array_like, shape (3,), optional, keyword-only
        First tangent axis ``t1`` (parent's frame); default as
        :func:`manipulability.contacts.contact_frame`.
    mu, torsional_mu : float, optional, keyword-only
        Friction parameters of frictional types (``>= 0``).
    motion_basis : array_like, shape (6, r) or (3, r), optional, keyword-only
        ``Hᵀ`` (contact-frame axes) of a ``"custom"`` contact.

    Notes
    -----
    Coordinates ``W`` of a contact: the relative pose of the child-side contact frame
    in the parent-side one is ``exp(Hᵀ W)`` (twist exponential, contact-frame
    axes). Rates are ``Ẇ``; the allowed relative twist is ``J_r(Hᵀ W) Hᵀ Ẇ``
    (``J_r`` the right Jacobian of the exponential), equal to ``Hᵀ Ẇ`` at ``W = 0``
    and for point contacts with friction (pure rotations) spanning the same
    space for every ``W``. For soft-finger and custom models, whose constraints are
    non-holonomic in general, this is a holonomic model that is exact at ``W = 0``.
    """

    name: str
    type: Any
    parent: str
    child: str
    point: ArrayField = field(default_factory=lambda: _readonly(np.zeros(3)))
    normal: ArrayField = None
    child_origin: ArrayField = field(default_factory=lambda: _readonly(np.eye(4)))
    tangent: ArrayField = None
    mu: float | None = None
    torsional_mu: float | None = None
    motion_basis: ArrayField = None
    model: ContactModel = field(init=False, repr=False)
    origin: FloatArray = field(init=False, repr=False)
    basis: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        where = f"contact {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ModelError(f"contact name must be a non-empty string; got {self.name!r}")
        try:
            mdl = contact_model(self.type, mu=self.mu, torsional_mu=self.torsional_mu,
                                motion_basis=self.motion_basis)
        except ModelError:
            raise
        except InputError as exc:
            raise ModelError(f"{where}.{_contact_key(str(exc))}: {exc}") from None
        if isinstance(self.type, ContactModel) and (self.mu is not None
                                                    or self.torsional_mu is not None):
            raise ModelError(f"{where}: give mu / torsional_mu to the ContactModel, not to "
                             "the Contact")
        try:
            p = np.asarray(self.point, dtype=float)
        except (TypeError, ValueError, OverflowError) as exc:
            raise ModelError(f"{where}.point: expected 3 real numbers; got "
                             f"{self.point!r}") from exc
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ModelError(f"{where}.point: expected 3 finite numbers; got shape {p.shape}")
        if self.normal is None:
            if mdl.kind not in (ContactType.RIGID, ContactType.PLANAR_RIGID):
                raise ModelError(f"{where}.normal: a {mdl.kind.value} contact needs a normal "
                                 "(3 numbers, parent's frame); none given")
            n = np.array([0.0, 0.0, 1.0]) if not mdl.planar else np.array([0.0, 1.0, 0.0])
        else:
            n = np.array(_check_axis(self.normal, f"{where}.normal"))
        if mdl.planar:
            if abs(n[2]) > 1e-12:
                raise ModelError(f"{where}.normal: a planar contact ({mdl.kind.value}) needs "
                                 f"a normal in the xy plane; got {n.tolist()}")
            if self.tangent is not None:
                raise ModelError(f"{where}.tangent: a planar contact frame takes no tangent; "
                                 "it is fixed by the normal")
            f2 = contact_frame(n[:2])
            rot = np.eye(3)
            rot[:2, :2] = f2
            emb = np.zeros((6, 3))
            emb[2, 0] = emb[3, 1] = emb[4, 2] = 1.0  # [ω, v_t, v_n] -> [ωz; v_x, v_y]
            basis = emb @ mdl.motion_basis
        else:
            tan = None if self.tangent is None else _check_axis(self.tangent,
                                                                 f"{where}.tangent")
            try:
                rot = contact_frame(n, tan)
            except InputError as exc:
                raise ModelError(f"{where}.tangent: {exc}") from None
            basis = np.array(mdl.motion_basis)
        object.__setattr__(self, "point", _readonly(p))
        object.__setattr__(self, "normal", _readonly(n))
        object.__setattr__(self, "tangent", None if self.tangent is None
                           else _readonly(np.asarray(self.tangent, dtype=float)))
        object.__setattr__(self, "child_origin",
                           _check_pose(self.child_origin, f"{where}.child_origin"))
        object.__setattr__(self, "model", mdl)
        pose = np.eye(4)
        pose[:3, :3] = rot
        pose[:3, 3] = p
        object.__setattr__(self, "origin", _readonly(pose))
        object.__setattr__(self, "basis", _readonly(basis))

    @property
    def dof(self) -> int:
        """Number of contact coordinates (allowed relative motions)."""
        return self.model.n_motions

    @property
    def planar(self) -> bool:
        """Whether the contact model is planar."""
        return self.model.planar

    @property
    def kind(self) -> str:
        """The contact type's name."""
        return self.model.kind.value


@dataclass(frozen=True, eq=False)
class Task:
    """The task: which body, which point on it, which twist components.

    Parameters
    ----------
    body : str
    point : array_like, shape (3,), optional
        Task point in the body's frame (default its origin).
    components : sequence of str, optional
        Subset of :data:`TASK_COMPONENTS` in any order (default all six; for a planar
        mechanism ``("wz", "vx", "vy")``). The rows of ``J_T`` follow this order;
        linear components are the velocity of the task point, in world axes.
    """

    body: str
    point: ArrayField = field(default_factory=lambda: _readonly(np.zeros(3)))
    components: Sequence[str] = TASK_COMPONENTS

    def __post_init__(self) -> None:
        try:
            p = np.asarray(self.point, dtype=float)
        except (TypeError, ValueError, OverflowError) as exc:
            raise ModelError(f"task.point: expected 3 real numbers; got {self.point!r}") from exc
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ModelError(f"task.point: expected 3 finite numbers; got {p.tolist()}")
        object.__setattr__(self, "point", _readonly(p))
        comps = tuple(self.components)
        if not comps:
            raise ModelError("task.components: expected at least one of "
                             f"{', '.join(TASK_COMPONENTS)}; got none")
        for c in comps:
            if c not in TASK_COMPONENTS:
                raise ModelError(f"task.components: unknown component {c!r}; expected one "
                                 f"of: {', '.join(TASK_COMPONENTS)}")
        if len(set(comps)) != len(comps):
            raise ModelError(f"task.components: repeated component in {list(comps)}")
        object.__setattr__(self, "components", comps)


@dataclass(frozen=True, eq=False)
class MechanismJacobians:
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
class Assembly:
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


@dataclass(frozen=True, eq=False)
class Mechanism:
    """A constrained rigid multibody system (immutable description).

    Parameters
    ----------
    bodies : sequence of Body or str
        Every body except ``ground``.
    joints : sequence of Joint
        The spanning tree: every body is the child of exactly one joint and is
        reached from ``ground``.
    loops : sequence of LoopClosure
    task : Task
    name, description : str
    ground : str
        Name of the fixed body (default ``"ground"``).
    planar : bool
        All motion in the world xy plane: loops contribute planar rows
        (``3 − dof``), contacts 3 rows (they must use planar contact models), task
        components must be among ``wz, vx, vy``, and every joint twist is checked to
        stay in the plane.
    contacts : sequence of Contact
        Contacts between bodies (fingers and an object, feet and the ground).

    Notes
    -----
    Coordinates: joint after joint in the order given, each expanded to its rates
    (module docstring), then the contacts' relative-motion coordinates, contact after
    contact (passive). ``joint_columns`` and ``contact_columns`` map names to column
    slices.
    """

    bodies: Sequence[Any]
    joints: Sequence[Joint]
    loops: Sequence[LoopClosure]
    task: Task
    name: str = "mechanism"
    description: str = ""
    ground: str = "ground"
    planar: bool = False
    contacts: Sequence[Contact] = ()
    _order: tuple[int, ...] = field(init=False, repr=False)
    _parent_joint: Mapping[str, int] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        bodies = tuple(b if isinstance(b, Body) else Body(b) for b in self.bodies)
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "loops", tuple(self.loops))
        object.__setattr__(self, "contacts", tuple(self.contacts))
        names = [b.name for b in bodies]
        if self.ground in names:
            raise ModelError(f"bodies[{names.index(self.ground)}]: {self.ground!r} is the "
                             "ground body and must not be listed among the bodies")
        if "ground" in names:
            raise ModelError(f"bodies[{names.index('ground')}]: 'ground' is reserved for the "
                             f"fixed body (here named {self.ground!r}); give this body "
                             "another name")
        rep = _first_repeat(names)
        if rep is not None:
            raise ModelError(f"bodies[{rep[0]}]: duplicate body name {names[rep[0]]!r} "
                             f"(also bodies[{rep[1]}])")
        known = set(names) | {self.ground}
        valid = ", ".join([self.ground, *names])
        keyed = ([(f"joints[{i}]", getattr(j, "name", "")) for i, j in enumerate(self.joints)]
                 + [(f"loops[{i}]", getattr(lp, "name", "")) for i, lp in enumerate(self.loops)]
                 + [(f"contacts[{i}]", getattr(c, "name", ""))
                    for i, c in enumerate(self.contacts)])
        rep = _first_repeat([n for _, n in keyed])
        if rep is not None:
            raise ModelError(f"{keyed[rep[0]][0]}.name: duplicate name {keyed[rep[0]][1]!r} "
                             f"(also {keyed[rep[1]][0]}.name); joints, loops and contacts "
                             "need distinct names")
        parent_joint: dict[str, int] = {}
        for i, j in enumerate(self.joints):
            if not isinstance(j, Joint):
                raise ModelError(f"joints[{i}]: expected a Joint; got {type(j).__name__}")
            for role in ("parent", "child"):
                b = getattr(j, role)
                if b not in known:
                    raise ModelError(f"joint {j.name!r}.{role}: unknown body {b!r}; "
                                     f"expected one of: {valid}")
            if j.child == self.ground:
                raise ModelError(f"joint {j.name!r}.child: the ground cannot be a child")
            if j.child == j.parent:
                raise ModelError(f"joint {j.name!r}.child: parent and child are the same "
                                 f"body {j.child!r}")
            if j.child in parent_joint:
                other = self.joints[parent_joint[j.child]].name
                raise ModelError(
                    f"joint {j.name!r}.child: body {j.child!r} is already the child of "
                    f"joint {other!r}; a body has one parent joint in the spanning tree, "
                    "close further connections with a loop (cut joint)")
            parent_joint[j.child] = i
        missing = [n for n in names if n not in parent_joint]
        if missing:
            raise ModelError(f"bodies[{names.index(missing[0])}]: body {missing[0]!r} is not "
                             "the child of any joint; every body needs a parent joint (bodies "
                             f"without one: {', '.join(missing)})")
        order: list[int] = []
        placed = {self.ground}
        remaining = list(range(len(self.joints)))
        while remaining:
            nxt = [i for i in remaining if self.joints[i].parent in placed]
            if not nxt:
                cyc = sorted(self.joints[i].name for i in remaining)
                first = self.joints[remaining[0]]
                raise ModelError(f"joint {first.name!r}.parent: body {first.parent!r} is not "
                                 f"connected to {self.ground!r}: joints {cyc} form a cycle "
                                 "of parent links")
            for i in nxt:
                order.append(i)
                placed.add(self.joints[i].child)
            remaining = [i for i in remaining if i not in nxt]
        for lp in self.loops:
            if not isinstance(lp, LoopClosure):
                raise ModelError(f"loops: expected LoopClosure objects; got "
                                 f"{type(lp).__name__}")
            for role in ("parent", "child"):
                b = getattr(lp, role)
                if b not in known:
                    raise ModelError(f"loop {lp.name!r}.{role}: unknown body {b!r}; "
                                     f"expected one of: {valid}")
            if lp.parent == lp.child:
                raise ModelError(f"loop {lp.name!r}.child: parent and child are the same "
                                 f"body {lp.child!r}; a loop connects two different bodies")
        for i, c in enumerate(self.contacts):
            if not isinstance(c, Contact):
                raise ModelError(f"contacts[{i}]: expected a Contact; got {type(c).__name__}")
            for role in ("parent", "child"):
                b = getattr(c, role)
                if b not in known:
                    raise ModelError(f"contact {c.name!r}.{role}: unknown body {b!r}; "
                                     f"expected one of: {valid}")
            if c.parent == c.child:
                raise ModelError(f"contact {c.name!r}.child: parent and child are the same "
                                 f"body {c.child!r}")
            if c.planar != self.planar:
                raise ModelError(
                    f"contact {c.name!r}.type: a {'planar' if self.planar else 'spatial'} "
                    f"mechanism needs {'planar' if self.planar else 'spatial'} contact models;"
                    f" got {c.kind}")
        if not isinstance(self.task, Task):
            raise ModelError(f"task: expected a Task; got {type(self.task).__name__}")
        if self.task.body not in known:
            raise ModelError(f"task.body: unknown body {self.task.body!r}; expected one of: "
                             f"{valid}")
        if self.planar:
            bad = [c for c in self.task.components if c not in _PLANAR_COMPONENTS]
            if bad:
                raise ModelError(f"task.components: a planar mechanism has only "
                                 f"{', '.join(_PLANAR_COMPONENTS)}; got {bad}")
        object.__setattr__(self, "_order", tuple(order))
        object.__setattr__(self, "_parent_joint", parent_joint)

    # ------------------------------------------------------------------ layout
    @property
    def joint_columns(self) -> dict[str, slice]:
        """Column slice (joint rates / coordinates) of each joint."""
        out: dict[str, slice] = {}
        c = 0
        for j in self.joints:
            out[j.name] = slice(c, c + j.dof)
            c += j.dof
        return out

    @property
    def contact_columns(self) -> dict[str, slice]:
        """Column slice (relative-motion rates / coordinates) of each contact."""
        out: dict[str, slice] = {}
        c = sum(j.dof for j in self.joints)
        for ct in self.contacts:
            out[ct.name] = slice(c, c + ct.dof)
            c += ct.dof
        return out

    @property
    def n(self) -> int:
        """Number of coordinates (= rates): joints, then contacts."""
        return sum(j.dof for j in self.joints) + sum(c.dof for c in self.contacts)

    @property
    def joint_labels(self) -> tuple[str, ...]:
        """One label per coordinate: the joint name, suffixed for multi-DOF joints."""
        suffix = {"cylindrical": ("rot", "trans"), "universal": ("1", "2"),
                  "planar": ("rot", "x", "y"), "spherical": ("x", "y", "z"),
                  "floating": ("wx", "wy", "wz", "x", "y", "z")}
        out: list[str] = []
        for j in self.joints:
            if j.dof == 1:
                out.append(j.name)
            elif j.dof > 1:
                out.extend(f"{j.name}.{s}" for s in suffix[j.type])
        for c in self.contacts:
            out.extend(f"{c.name}.{s}" for s in c.model.motion_labels)
        return tuple(out)

    @property
    def active_mask(self) -> NDArray[np.bool_]:
        """Boolean mask over the coordinates: which rates are actuated (contact rates
        never are)."""
        return np.concatenate([np.full(j.dof, j.active, dtype=bool) for j in self.joints]
                              + [np.zeros(sum(c.dof for c in self.contacts), dtype=bool)])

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

    def check_q(self, q: ArrayLike, name: str = "q") -> FloatArray:
        """``q`` as a float vector of shape ``(n,)``.

        Raises
        ------
        InputError
            ``q`` has the wrong shape, or an entry is not a finite real number (the
            message names its index, coordinate label and value).
        """
        return _finite_vector(q, name, self.n, self.joint_labels)

    def zero(self) -> FloatArray:
        """The zero configuration, shape (n,)."""
        return np.zeros(self.n)

    # ------------------------------------------------------------ kinematics
    def _tree(self, q: FloatArray) -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
        """World poses and world Jacobians (linear part at the world origin) of bodies."""
        cols = self.joint_columns
        poses: dict[str, FloatArray] = {self.ground: np.eye(4)}
        jacs: dict[str, FloatArray] = {self.ground: np.zeros((6, self.n))}
        for i in self._order:
            j = self.joints[i]
            t_joint = poses[j.parent] @ j.origin
            m, s = j.motion(q[cols[j.name]])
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
        """World pose of every body (ground included).

        Parameters
        ----------
        q : array_like, shape (n,)

        Returns
        -------
        dict of str to ndarray, shape (4, 4)
        """
        poses, _ = self._tree(self.check_q(q))
        return {k: _readonly(v) for k, v in poses.items()}

    def body_jacobian(self, q: ArrayLike, body: str, *,
                      point: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
        """Twist ``[ω; v]`` of ``body`` (world axes, linear part at ``point``, given in
        the body's frame) per unit joint rate, ignoring the loop closures.

        Returns
        -------
        ndarray, shape (6, n)
        """
        qq = self.check_q(q)
        if body not in self._parent_joint and body != self.ground:
            raise InputError(f"unknown body {body!r}")
        poses, jacs = self._tree(qq)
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

    def jacobians(self, q: ArrayLike) -> MechanismJacobians:
        """``J_C``, ``J_T`` and the active mask at ``q``.

        Parameters
        ----------
        q : array_like, shape (n,)
            Should be assembled (see :meth:`assemble`); the residual is reported.

        Returns
        -------
        MechanismJacobians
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
        return MechanismJacobians(
            _readonly(jc), _readonly(jt), _readonly(self.active_mask).astype(bool),
            _readonly(qq), dict(rows), self.joint_columns, self.joint_labels,
            tuple(t.components), float(np.linalg.norm(r)), crows, self.contact_columns,
        )

    def _check_planar(self, jacs: Mapping[str, FloatArray]) -> None:
        for b, jac in jacs.items():
            out = jac[[0, 1, 5]]
            if np.max(np.abs(out), initial=0.0) > 1e-9 * max(1.0, np.max(np.abs(jac),
                                                                          initial=0.0)):
                raise ModelError(f"mechanism {self.name!r} is declared planar but body {b!r} "
                                 "moves out of the xy plane (its twist has wx, wy or vz "
                                 "components); joint axes must be along z (revolute) or "
                                 "in the xy plane (prismatic)")

    def analyze(self, q: ArrayLike, **kwargs: Any) -> Analysis:
        """:func:`manipulability.analyze` at ``q`` (which should be assembled)."""
        return self.jacobians(q).analyze(**kwargs)

    # -------------------------------------------------------------- assembly
    def assemble(self, q: ArrayLike, *, active_values: ArrayLike | None = None,
                 tol: float = 1e-10, max_iter: int = 100) -> Assembly:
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
            av = _finite_vector(active_values, "active_values", int(act.sum()), labels)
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
        return Assembly(_readonly(x), total, res, it)

    def task_pose(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """World position of the task point and world rotation of the task body at ``q``."""
        poses, _ = self._tree(self.check_q(q))
        tb = poses[self.task.body]
        point = tb[:3, :3] @ np.asarray(self.task.point, dtype=float) + tb[:3, 3]
        return _readonly(point), _readonly(tb[:3, :3])

    def assemble_task(self, q: ArrayLike, *, position: ArrayLike | None = None,
                      rotation: ArrayLike | None = None, tol: float = 1e-10,
                      max_iter: int = 100) -> Assembly:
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
        r_t = None if rotation is None else check_rotation(rotation, "rotation", atol=1e-9)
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
        return Assembly(_readonly(x), float(np.linalg.norm(self._closure(x)[0])),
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


def _contact_key(message: str) -> str:
    """The Contact field a :func:`~manipulability.contacts.contact_model` error is about."""
    if message.startswith("unknown contact type"):
        return "type"
    for key in ("torsional_mu", "motion_basis", "mu"):
        if key in message:
            return key
    return "type"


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
    """Closure residual ``log(exp(Hᵀ W)⁻¹ F_a⁻¹ F_b)`` of a contact (6 rows, ``F_b``'s
    axes) and its derivative with respect to the contact coordinates ``W``
    (``−J_r(Hᵀ W) Hᵀ``, exact at closure)."""
    xi = basis @ w
    e = exp_twist(xi)
    r = log_transform(_inv(e) @ _inv(fa) @ fb)
    return np.asarray(r, dtype=float), -_right_jacobian(xi) @ basis


def _planar_rows(w_world: FloatArray, rel_world: FloatArray, k: int) -> FloatArray:
    """Planar constraint rows of one loop: an orthonormal basis (over the planar twist
    ``[wz, vx, vy]``) of the row space of its spatial rows restricted to the plane,
    applied to the planar relative twist."""
    if k == 0 or w_world.shape[0] == 0:
        return np.zeros((0, rel_world.shape[1]))
    m = w_world[:, _PLANAR_IDX]
    _, _, vt = np.linalg.svd(m, full_matrices=False)
    return vt[:k] @ rel_world[_PLANAR_IDX]
