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

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import (
    MAX_ABS_ENTRY,
    PARALLEL_ATOL,
    PLANAR_NORMAL_ATOL,
    ROTATION_ATOL,
    ZERO_AXIS_ATOL,
    check_finite_array,
    check_positive,
    check_vector,
    readonly,
    readonly_float,
)
from ..analysis import Analysis
from ..contacts import ContactModel, ContactType, contact_frame, contact_model
from ..errors import AssemblyError, InputError, KeyPath, ModelError, format_key_path
from ..solvers import LeastSquaresResult, damped_gauss_newton
from ..spatial import check_rotation, check_transform, exp_rotation, log_rotation
from ..system import System
from . import fast_jacobians
from .compiled import CompiledMechanism, Kinematics, compile_mechanism, joint_motion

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
def _check_type(kind: str, where: str) -> str:
    if not isinstance(kind, str) or kind not in JOINT_DOF:
        raise ModelError(f"{where}.type: unknown joint type {kind!r}; expected one of: "
                         f"{', '.join(JOINT_TYPES)}", key_path=("type",))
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


def _first_repeat(items: Sequence[Any]) -> tuple[int, int] | None:
    """``(k, first)``: the first index ``k`` whose item already occurred, at ``first``."""
    seen: dict[Any, int] = {}
    for k, item in enumerate(items):
        if item in seen:
            return k, seen[item]
        seen[item] = k
    return None


def _model_vector(x: ArrayLike, where: str, key: str, size: int = 3, *,
                  direction: bool = False) -> FloatArray:
    """``x`` as ``size`` finite numbers, for the field ``key`` of the object described
    as ``where`` (``joint 'j'``); a :class:`ModelError` with ``key_path=(key,)``. A
    ``direction`` is only normalised, so any finite magnitude is accepted."""
    try:
        v = check_finite_array(x, key, max_abs=np.inf if direction else MAX_ABS_ENTRY)
    except InputError as exc:
        raise ModelError(f"{where}.{key}: {exc}", key_path=(key,)) from None
    if v.shape != (size,):
        raise ModelError(f"{where}.{key}: expected a vector of length {size}; got shape "
                         f"{v.shape}", key_path=(key,))
    return v


def _check_axis(axis: ArrayLike, where: str, key: str) -> FloatArray:
    """A unit axis from a non-zero finite 3-vector (field ``key`` of ``where``)."""
    a = _model_vector(axis, where, key, direction=True)
    unit, nrm = _unit(a)
    if nrm < ZERO_AXIS_ATOL:
        raise ModelError(f"{where}.{key}: an axis must have non-zero length; got {a.tolist()}",
                         key_path=(key,))
    return readonly_float(unit)


#: The identity pose, shared (read-only) by every frame that is not displaced.
_IDENTITY = readonly_float(np.eye(4))


def _solver_settings(tol: Any, max_iter: Any) -> tuple[float, int]:
    """The assembly solver's ``tol`` (a positive number) and ``max_iter`` (a positive
    integer), refused with a message naming them otherwise."""
    return check_positive(tol, "tol"), int(check_positive(max_iter, "max_iter", integer=True))


def _check_pose(pose: ArrayLike | None, where: str, key: str) -> FloatArray:
    if pose is None:
        return _IDENTITY
    if (type(pose) is np.ndarray and pose.shape == (4, 4) and pose.dtype.kind == "f"
            and np.array_equal(pose, _IDENTITY)):
        return _IDENTITY          # the common case, without the full transform check
    try:
        t = check_transform(pose, key)
    except InputError as exc:
        raise ModelError(f"{where}.{key}: {exc}", key_path=(key,)) from None
    if t.shape != (4, 4):
        raise ModelError(f"{where}.{key}: expected one 4×4 transform; got shape {t.shape}",
                         key_path=(key,))
    return readonly_float(t)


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
    raw = check_vector(normal, "plane_basis: normal", size=3, max_abs=np.inf)
    if raw.shape != (3,):
        raise InputError(f"plane_basis: normal must have shape (3,); got shape {raw.shape}")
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
            raise ModelError(f"body name must be a non-empty string; got {self.name!r}",
                             key_path=("name",))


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
    origin: ArrayField = field(default_factory=lambda: readonly_float(np.eye(4)))
    axis: ArrayField = None
    axis2: ArrayField = None
    active: bool = False
    child_origin: ArrayField = field(default_factory=lambda: readonly_float(np.eye(4)))

    def __post_init__(self) -> None:
        where = f"joint {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ModelError(f"joint name must be a non-empty string; got {self.name!r}",
                             key_path=("name",))
        _check_type(self.type, where)
        object.__setattr__(self, "origin", _check_pose(self.origin, where, "origin"))
        object.__setattr__(self, "child_origin",
                           _check_pose(self.child_origin, where, "child_origin"))
        needs_axis = self.type not in ("spherical", "fixed", "floating")
        if needs_axis:
            if self.axis is None:
                raise ModelError(f"{where}.axis: a {self.type} joint needs an axis "
                                 "(3 numbers); none given", key_path=("axis",))
            object.__setattr__(self, "axis", _check_axis(self.axis, where, "axis"))
        else:
            object.__setattr__(self, "axis", None)
        if self.type == "universal":
            if self.axis2 is None:
                raise ModelError(f"{where}.axis2: a universal joint needs a second axis; "
                                 "none given", key_path=("axis2",))
            a2 = _check_axis(self.axis2, where, "axis2")
            assert self.axis is not None
            if np.linalg.norm(np.cross(self.axis, a2)) < PARALLEL_ATOL:
                raise ModelError(f"{where}.axis2: must not be parallel to axis "
                                 f"{self.axis.tolist()}; got {a2.tolist()}",
                                 key_path=("axis2",))
            object.__setattr__(self, "axis2", a2)
        else:
            object.__setattr__(self, "axis2", None)
        if not isinstance(self.active, (bool, np.bool_)):
            raise ModelError(f"{where}.active: expected true or false; got {self.active!r}",
                             key_path=("active",))
        object.__setattr__(self, "active", bool(self.active))

    @property
    def dof(self) -> int:
        """Number of joint rates."""
        return JOINT_DOF[self.type]

    def motion(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Joint transform ``M(q)`` and motion subspace ``S(q)`` in the joint frame.

        Parameters
        ----------
        q : ndarray, shape (*batch, dof)

        Returns
        -------
        M : ndarray, shape (*batch, 4, 4)
        S : ndarray, shape (*batch, 6, dof)
            Columns: twist of the child relative to the parent per unit rate,
            in joint-frame axes, linear part at the joint frame's origin.
        """
        return joint_motion(self.type, self.axis, self.axis2, np.asarray(q, dtype=float))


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
    origin: ArrayField = field(default_factory=lambda: readonly_float(np.eye(4)))
    child_origin: ArrayField = field(default_factory=lambda: readonly_float(np.eye(4)))
    axis: ArrayField = None
    axis2: ArrayField = None

    def __post_init__(self) -> None:
        where = f"loop {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ModelError(f"loop name must be a non-empty string; got {self.name!r}",
                             key_path=("name",))
        _check_type(self.type, where)
        if self.type == "floating":
            raise ModelError(f"{where}.type: a floating cut joint constrains nothing; "
                             "remove the loop, or use a floating tree joint",
                             key_path=("type",))
        object.__setattr__(self, "origin", _check_pose(self.origin, where, "origin"))
        object.__setattr__(self, "child_origin",
                           _check_pose(self.child_origin, where, "child_origin"))
        if self.type in ("spherical", "fixed"):
            object.__setattr__(self, "axis", None)
        else:
            if self.axis is None:
                raise ModelError(f"{where}.axis: a {self.type} cut joint needs an axis; "
                                 "none given", key_path=("axis",))
            object.__setattr__(self, "axis", _check_axis(self.axis, where, "axis"))
        if self.type == "universal":
            if self.axis2 is None:
                raise ModelError(f"{where}.axis2: a universal cut joint needs a second "
                                 "axis; none given", key_path=("axis2",))
            object.__setattr__(self, "axis2", _check_axis(self.axis2, where, "axis2"))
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
    respect to ``parent`` at the contact point, in contact-frame axes, minus the
    allowed motion (Notes). At zero contact coordinates these rows are exactly the
    paper's ``v⁻ − v⁺ − Hᵀ Ẇ``.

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
    Coordinates ``W`` of a contact, with ``Hᵀ = [Ω; V]`` (rotational and
    translational rows, contact-frame axes): the relative pose of the child-side
    contact frame in the parent-side one is ``G(W) = Trans(V W) · Rot(exp(Ω W))``, a
    slide in the tangent plane followed by a rotation about the contact point. Rates
    are ``Ẇ``; the allowed relative twist, in the parent-side contact axes at the
    contact point, is ``[J_l(Ω W) Ω; V] Ẇ`` (``J_l`` the left Jacobian of SO(3)),
    equal to ``Hᵀ Ẇ`` at ``W = 0``. The contact point's velocity ``V Ẇ`` stays in the
    span of ``V`` for every ``W``, and the angular part spans the allowed rotations
    when there are none, one axis or all three: the allowed motions are exactly
    those of ``Hᵀ`` for every ``W`` for point contacts with and without friction,
    rigid contacts, the planar types, and custom bases of that kind (with the
    sliding independent of the rotations when all three are allowed). Two rotation
    axes (the soft finger) are non-holonomic: the model is exact at ``W = 0`` and
    along either axis alone.
    """

    name: str
    type: Any
    parent: str
    child: str
    point: ArrayField = field(default_factory=lambda: readonly_float(np.zeros(3)))
    normal: ArrayField = None
    child_origin: ArrayField = field(default_factory=lambda: readonly_float(np.eye(4)))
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
            raise ModelError(f"contact name must be a non-empty string; got {self.name!r}",
                             key_path=("name",))
        mdl = _contact_model(self, where)
        if isinstance(self.type, ContactModel) and (self.mu is not None
                                                    or self.torsional_mu is not None):
            raise ModelError(f"{where}.{'mu' if self.mu is not None else 'torsional_mu'}: "
                             "give mu / torsional_mu to the ContactModel, not to the Contact",
                             key_path=("mu" if self.mu is not None else "torsional_mu",))
        p = _model_vector(self.point, where, "point")
        if self.normal is None:
            if mdl.kind not in (ContactType.RIGID, ContactType.PLANAR_RIGID):
                raise ModelError(f"{where}.normal: a {mdl.kind.value} contact needs a normal "
                                 "(3 numbers, parent's frame); none given",
                                 key_path=("normal",))
            n = np.array([0.0, 0.0, 1.0]) if not mdl.planar else np.array([0.0, 1.0, 0.0])
        else:
            n = np.array(_check_axis(self.normal, where, "normal"))
        if mdl.planar:
            if abs(n[2]) > PLANAR_NORMAL_ATOL:
                raise ModelError(f"{where}.normal: a planar contact ({mdl.kind.value}) needs "
                                 f"a normal in the xy plane; got {n.tolist()}",
                                 key_path=("normal",))
            if self.tangent is not None:
                raise ModelError(f"{where}.tangent: a planar contact frame takes no tangent; "
                                 "it is fixed by the normal", key_path=("tangent",))
            f2 = contact_frame(n[:2])
            rot = np.eye(3)
            rot[:2, :2] = f2
            emb = np.zeros((6, 3))
            emb[2, 0] = emb[3, 1] = emb[4, 2] = 1.0  # [ω, v_t, v_n] -> [ωz; v_x, v_y]
            basis = emb @ mdl.motion_basis
        else:
            tan = None if self.tangent is None else _check_axis(self.tangent, where, "tangent")
            try:
                rot = contact_frame(n, tan)
            except InputError as exc:
                raise ModelError(f"{where}.tangent: {exc}", key_path=("tangent",)) from None
            basis = np.array(mdl.motion_basis)
        object.__setattr__(self, "point", readonly_float(p))
        object.__setattr__(self, "normal", readonly_float(n))
        object.__setattr__(self, "tangent", None if self.tangent is None
                           else readonly_float(np.asarray(self.tangent, dtype=float)))
        object.__setattr__(self, "child_origin",
                           _check_pose(self.child_origin, where, "child_origin"))
        object.__setattr__(self, "model", mdl)
        pose = np.eye(4)
        pose[:3, :3] = rot
        pose[:3, 3] = p
        object.__setattr__(self, "origin", readonly_float(pose))
        object.__setattr__(self, "basis", readonly_float(basis))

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
    point: ArrayField = field(default_factory=lambda: readonly_float(np.zeros(3)))
    components: Sequence[str] = TASK_COMPONENTS

    def __post_init__(self) -> None:
        p = _model_vector(self.point, "task", "point")
        object.__setattr__(self, "point", readonly_float(p))
        comps = tuple(self.components)
        if not comps:
            raise ModelError("task.components: expected at least one of "
                             f"{', '.join(TASK_COMPONENTS)}; got none",
                             key_path=("components",))
        for k, c in enumerate(comps):
            if c not in TASK_COMPONENTS:
                raise ModelError(f"task.components: unknown component {c!r}; expected one "
                                 f"of: {', '.join(TASK_COMPONENTS)}", key_path=("components", k))
        rep = _first_repeat(comps)
        if rep is not None:
            raise ModelError(f"task.components: repeated component {comps[rep[0]]!r} in "
                             f"{list(comps)}", key_path=("components", rep[0]))
        object.__setattr__(self, "components", comps)


@dataclass(frozen=True, eq=False)
class Assembly:
    """Result of :meth:`Mechanism.assemble` and :meth:`Mechanism.assemble_task`.

    For one configuration the fields are scalars (``float``, ``int``, ``bool``); for
    a batch they are read-only arrays of the batch shape.

    Attributes
    ----------
    q : ndarray, shape (*batch, n)
        Assembled configurations (active coordinates as requested); where a
        configuration did not converge, the best point found.
    residual : float or ndarray, shape (*batch,)
        Euclidean norm of the closure residual at ``q``.
    loop_residuals : dict of str to float or ndarray, shape (*batch,)
        The same, per loop and per contact.
    iterations : int or ndarray of int, shape (*batch,)
    converged : bool or ndarray of bool, shape (*batch,)
        Whether the solved residual (closures, plus the task for
        :meth:`Mechanism.assemble_task`) is within ``tol``.
    cost : float or ndarray, shape (*batch,)
        Norm of the solved residual (equal to ``residual`` for :meth:`Mechanism.assemble`).
    """

    q: FloatArray
    residual: Any
    loop_residuals: Mapping[str, Any]
    iterations: Any
    converged: Any = True
    cost: Any = None

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Leading (batch) dimensions of ``q``."""
        return tuple(np.shape(self.q)[:-1])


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
    # the compiled model, built on first use by compile()
    _parent_joint: Mapping[str, int] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        bodies = tuple(self._body(i, b) for i, b in enumerate(self.bodies))
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "loops", tuple(self.loops))
        object.__setattr__(self, "contacts", tuple(self.contacts))
        names = [b.name for b in bodies]
        if self.ground in names:
            i = names.index(self.ground)
            raise ModelError(f"bodies[{i}]: {self.ground!r} is the ground body and must not "
                             "be listed among the bodies", key_path=("bodies", i))
        if "ground" in names:
            i = names.index("ground")
            raise ModelError(f"bodies[{i}]: 'ground' is reserved for the fixed body (here "
                             f"named {self.ground!r}); give this body another name",
                             key_path=("bodies", i))
        rep = _first_repeat(names)
        if rep is not None:
            raise ModelError(f"bodies[{rep[0]}]: duplicate body name {names[rep[0]]!r} "
                             f"(also bodies[{rep[1]}])", key_path=("bodies", rep[0]))
        known = set(names) | {self.ground}
        valid = ", ".join([self.ground, *names])
        keyed: list[tuple[KeyPath, str]] = (
            [(("joints", i), getattr(j, "name", "")) for i, j in enumerate(self.joints)]
            + [(("loops", i), getattr(lp, "name", "")) for i, lp in enumerate(self.loops)]
            + [(("contacts", i), getattr(c, "name", "")) for i, c in enumerate(self.contacts)])
        rep = _first_repeat([n for _, n in keyed])
        if rep is not None:
            here, there = keyed[rep[0]][0], keyed[rep[1]][0]
            raise ModelError(f"{format_key_path((*here, 'name'))}: duplicate name "
                             f"{keyed[rep[0]][1]!r} (also {format_key_path((*there, 'name'))}); "
                             "joints, loops and contacts need distinct names",
                             key_path=(*here, "name"))
        parent_joint: dict[str, int] = {}
        for i, j in enumerate(self.joints):
            if not isinstance(j, Joint):
                raise ModelError(f"joints[{i}]: expected a Joint; got {type(j).__name__}",
                                 key_path=("joints", i))
            for role in ("parent", "child"):
                b = getattr(j, role)
                if b not in known:
                    raise ModelError(f"joint {j.name!r}.{role}: unknown body {b!r}; "
                                     f"expected one of: {valid}", key_path=("joints", i, role))
            if j.child == self.ground:
                raise ModelError(f"joint {j.name!r}.child: the ground cannot be a child",
                                 key_path=("joints", i, "child"))
            if j.child == j.parent:
                raise ModelError(f"joint {j.name!r}.child: parent and child are the same "
                                 f"body {j.child!r}", key_path=("joints", i, "child"))
            if j.child in parent_joint:
                other = self.joints[parent_joint[j.child]].name
                raise ModelError(
                    f"joint {j.name!r}.child: body {j.child!r} is already the child of "
                    f"joint {other!r}; a body has one parent joint in the spanning tree, "
                    "close further connections with a loop (cut joint)",
                    key_path=("joints", i, "child"))
            parent_joint[j.child] = i
        missing = [n for n in names if n not in parent_joint]
        if missing:
            i = names.index(missing[0])
            raise ModelError(f"bodies[{i}]: body {missing[0]!r} is not the child of any joint; "
                             "every body needs a parent joint (bodies without one: "
                             f"{', '.join(missing)})", key_path=("bodies", i))
        # generation by generation from the ground (each in joint order): linear time
        children: dict[str, list[int]] = {}
        for i, j in enumerate(self.joints):
            children.setdefault(j.parent, []).append(i)
        order: list[int] = []
        generation = list(children.get(self.ground, ()))
        while generation:
            order.extend(generation)
            generation = sorted(k for i in generation
                                for k in children.get(self.joints[i].child, ()))
        if len(order) < len(self.joints):
            done = set(order)
            remaining = [i for i in range(len(self.joints)) if i not in done]
            cyc = sorted(self.joints[i].name for i in remaining)
            first = self.joints[remaining[0]]
            raise ModelError(f"joint {first.name!r}.parent: body {first.parent!r} is not "
                             f"connected to {self.ground!r}: joints {cyc} form a cycle "
                             "of parent links", key_path=("joints", remaining[0], "parent"))
        for i, lp in enumerate(self.loops):
            if not isinstance(lp, LoopClosure):
                raise ModelError(f"loops[{i}]: expected a LoopClosure; got "
                                 f"{type(lp).__name__}", key_path=("loops", i))
            for role in ("parent", "child"):
                b = getattr(lp, role)
                if b not in known:
                    raise ModelError(f"loop {lp.name!r}.{role}: unknown body {b!r}; "
                                     f"expected one of: {valid}", key_path=("loops", i, role))
            if lp.parent == lp.child:
                raise ModelError(f"loop {lp.name!r}.child: parent and child are the same "
                                 f"body {lp.child!r}; a loop connects two different bodies",
                                 key_path=("loops", i, "child"))
        for i, c in enumerate(self.contacts):
            if not isinstance(c, Contact):
                raise ModelError(f"contacts[{i}]: expected a Contact; got {type(c).__name__}",
                                 key_path=("contacts", i))
            for role in ("parent", "child"):
                b = getattr(c, role)
                if b not in known:
                    raise ModelError(f"contact {c.name!r}.{role}: unknown body {b!r}; "
                                     f"expected one of: {valid}",
                                     key_path=("contacts", i, role))
            if c.parent == c.child:
                raise ModelError(f"contact {c.name!r}.child: parent and child are the same "
                                 f"body {c.child!r}", key_path=("contacts", i, "child"))
            if c.planar != self.planar:
                raise ModelError(
                    f"contact {c.name!r}.type: a {'planar' if self.planar else 'spatial'} "
                    f"mechanism needs {'planar' if self.planar else 'spatial'} contact models;"
                    f" got {c.kind}", key_path=("contacts", i, "type"))
        if not isinstance(self.task, Task):
            raise ModelError(f"task: expected a Task; got {type(self.task).__name__}",
                             key_path=("task",))
        if self.task.body not in known:
            raise ModelError(f"task.body: unknown body {self.task.body!r}; expected one of: "
                             f"{valid}", key_path=("task", "body"))
        if self.planar:
            bad = [k for k, c in enumerate(self.task.components) if c not in _PLANAR_COMPONENTS]
            if bad:
                raise ModelError(f"task.components: a planar mechanism has only "
                                 f"{', '.join(_PLANAR_COMPONENTS)}; got "
                                 f"{[self.task.components[k] for k in bad]}",
                                 key_path=("task", "components"))
        object.__setattr__(self, "_order", tuple(order))
        object.__setattr__(self, "_parent_joint", parent_joint)

    @staticmethod
    def _body(i: int, b: Any) -> Body:
        """Entry ``i`` of ``bodies`` as a :class:`Body` (errors keyed ``("bodies", i)``)."""
        if isinstance(b, Body):
            return b
        try:
            return Body(b)
        except ModelError as exc:
            raise ModelError(f"bodies[{i}]: {exc}", key_path=("bodies", i)) from None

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
        """``q`` as a float array of shape ``(*batch, n)`` (``(n,)`` for one configuration).

        Raises
        ------
        InputError
            ``q`` has the wrong shape, or an entry is not a finite real number (the
            message names its index, coordinate label and value).
        """
        return self._check_rows(q, name, self.n, self.joint_labels)

    def zero(self) -> FloatArray:
        """The zero configuration, shape (n,)."""
        return np.zeros(self.n)

    # ------------------------------------------------------------ kinematics
    def compile(self) -> CompiledMechanism:
        """The mechanism compiled into index arrays (built once, then cached).

        Returns
        -------
        CompiledMechanism
            See :mod:`manipulability.multibody.compiled`.
        """
        cached = self.__dict__.get("_compiled")
        if cached is None:
            cached = compile_mechanism(self)
            object.__setattr__(self, "_compiled", cached)
        return cached

    def _kinematics(self, q: ArrayLike, name: str = "q"
                    ) -> tuple[tuple[int, ...], Kinematics]:
        """Batch shape of ``q`` and the compiled kinematics at ``q`` flattened."""
        qq = self.check_q(q, name)
        batch = qq.shape[:-1]
        return batch, self.compile().kinematics(qq.reshape(int(np.prod(batch, dtype=int)), self.n))

    def forward(self, q: ArrayLike) -> dict[str, FloatArray]:
        """World pose of every body (ground included).

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        dict of str to ndarray, shape (*batch, 4, 4)
        """
        batch, kin = self._kinematics(q)
        cm = self.compile()
        out: dict[str, FloatArray] = {}
        for i, b in enumerate(cm.body_names):
            t = np.zeros((kin.q.shape[0], 4, 4))
            t[:, :3, :3] = kin.rotation[i]
            t[:, :3, 3] = kin.position[i]
            t[:, 3, 3] = 1.0
            out[b] = readonly_float(t.reshape(*batch, 4, 4))
        return out

    def body_jacobian(self, q: ArrayLike, body: str, *,
                      point: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
        """Twist ``[ω; v]`` of ``body`` (world axes, linear part at ``point``, given in
        the body's frame) per unit joint rate, ignoring the loop closures.

        Parameters
        ----------
        q : array_like, shape (*batch, n)
        body : str
        point : array_like, shape (3,), optional

        Returns
        -------
        ndarray, shape (*batch, 6, n)
        """
        cm = self.compile()
        if body not in cm.body_names:
            raise InputError(f"unknown body {body!r}; expected one of: "
                             f"{', '.join(cm.body_names)}")
        pt = check_vector(point, "point", size=3)
        if pt.shape != (3,):
            raise InputError(f"point must have shape (3,); got shape {pt.shape}")
        batch, kin = self._kinematics(q)
        i = cm.body_names.index(body)
        world = kin.position[i] + kin.rotation[i] @ pt
        return readonly_float(cm.body_jacobian(kin, i, world).reshape(*batch, 6, self.n))

    def residual(self, q: ArrayLike) -> dict[str, Any]:
        """Norm of each loop's and each contact's closure residual at ``q`` (position
        in length units, orientation in radians).

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        dict of str to float (one configuration) or ndarray, shape (*batch,)
        """
        batch, kin = self._kinematics(q)
        r = self.compile().closure(kin)[0]
        return self._split_residual(r, batch)

    def _split_residual(self, r: FloatArray, batch: tuple[int, ...]) -> dict[str, Any]:
        cm = self.compile()
        out: dict[str, Any] = {}
        for i, name in enumerate(cm.loop_names):
            out[name] = np.linalg.norm(r[:, cm.loop_rows[i]:cm.loop_rows[i + 1]], axis=-1)
        c0 = int(cm.loop_rows[-1])
        for i, name in enumerate(cm.contact_names):
            out[name] = np.linalg.norm(r[:, c0 + 6 * i:c0 + 6 * i + 6], axis=-1)
        if not batch:
            return {k: float(v[0]) for k, v in out.items()}
        return {k: readonly_float(v.reshape(batch)) for k, v in out.items()}

    def jacobians(self, q: ArrayLike) -> System:
        """``J_C``, ``J_T`` and the structure of the mechanism at ``q``.

        Parameters
        ----------
        q : array_like, shape (*batch, n)
            Should be assembled (see :meth:`assemble`); the residual is reported.

        Returns
        -------
        System
            ``J_C`` of shape ``(*batch, k, n)`` (loop after loop, then contact after
            contact), ``J_T`` of shape ``(*batch, m, n)``, ``residual`` (the norm of the
            closure residual) of shape ``batch``; row blocks of kind ``"loop"`` and
            ``"contact"``, column blocks of kind ``"joint"`` and ``"contact"``.

        Raises
        ------
        InputError
            ``q`` has the wrong shape or non-finite entries.
        ModelError
            A planar mechanism whose bodies move out of the plane.

        Notes
        -----
        A batch of at least ``fast_jacobians.MIN_BATCH`` configurations of a spatial
        (not planar) mechanism is evaluated batch last, chunk by chunk
        (:mod:`manipulability.multibody.fast_jacobians`); the rest by the batch-first
        compiled path. Both give the same values to rounding.
        """
        cm = self.compile()
        qq = self.check_q(q)
        batch = qq.shape[:-1]
        flat_q = qq.reshape(int(np.prod(batch, dtype=int)), self.n)
        blocks = None
        jc: FloatArray | None
        if fast_jacobians.supports(cm) and flat_q.shape[0] >= fast_jacobians.MIN_BATCH:
            # batch last, chunk by chunk (multibody.fast_jacobians): the same values;
            # where J_Cp has a chain structure, straight into its block form (the
            # dense J_C is scattered from it only if something asks for it)
            out = fast_jacobians.block_jacobians(cm, flat_q, self.active_mask)
            if out is None:
                jc, jt, residual = fast_jacobians.jacobians(cm, flat_q)
            else:
                flat_blocks, jt_l, residual = out
                blocks = dataclasses.replace(flat_blocks, batch_shape=batch)
                jc, jt = None, jt_l.transpose(2, 0, 1)
        else:
            kin = cm.kinematics(flat_q)
            if self.planar:
                cm.check_planar(kin)
            r, _, jc_ = cm.closure(kin, jc=True)
            assert jc_ is not None
            jc, jt, residual = jc_, cm.task_jacobian(kin), np.linalg.norm(r, axis=-1)
        rows: dict[str, slice] = {}
        kinds: dict[str, str] = {}
        for i, name in enumerate(cm.loop_names):
            rows[name] = slice(int(cm.loop_jc_rows[i]), int(cm.loop_jc_rows[i + 1]))
            kinds[name] = "loop"
        per = 3 if self.planar else 6
        c0 = int(cm.loop_jc_rows[-1])
        for i, name in enumerate(cm.contact_names):
            rows[name] = slice(c0 + per * i, c0 + per * (i + 1))
            kinds[name] = "contact"
        columns = {**self.joint_columns, **self.contact_columns}
        kinds.update({name: "joint" for name in self.joint_columns})
        kinds.update({name: "contact" for name in self.contact_columns})
        # the builder's own fresh arrays: no re-validation, no copies (checked q above)
        return System._from_builder(
            None if jc is None else np.ascontiguousarray(jc.reshape(*batch, *jc.shape[1:])),
            jt.reshape(*batch, *jt.shape[1:]) if blocks is not None
            else np.ascontiguousarray(jt.reshape(*batch, *jt.shape[1:])),
            np.array(self.active_mask, dtype=bool), self.joint_labels,
            tuple(self.task.components), row_blocks=rows, column_blocks=columns,
            block_kinds=kinds, residual=residual.reshape(batch),
            q=np.array(flat_q.reshape(*batch, self.n)), name=self.name,
            description=self.description, mechanism=self, blocks=blocks,
        )

    def analyze(self, q: ArrayLike, **kwargs: Any) -> Analysis:
        """:func:`manipulability.analyze` at ``q`` (which should be assembled)."""
        return self.jacobians(q).analyze(**kwargs)

    # -------------------------------------------------------------- assembly
    def _retract(self, free: NDArray[np.bool_]) -> Any:
        """``x ← x ⊕ step`` on the free coordinates: additive, except the rotations of
        spherical and floating joints, ``R ← exp(δ) R``."""
        rot_slices = [slice(sl.start, sl.start + 3) for j in self.joints
                      if j.type in ("spherical", "floating")
                      for sl in (self.joint_columns[j.name],)]
        n = self.n

        def retract(x: FloatArray, step: FloatArray, idx: Any) -> FloatArray:
            full = np.zeros((x.shape[0], n))
            full[:, free] = step
            out = x + full
            for sl in rot_slices:
                r1 = exp_rotation(full[:, sl], check=False) @ exp_rotation(x[:, sl], check=False)
                out[:, sl] = log_rotation(r1, check=False)
            return out

        return retract

    def _batch_guess(self, q: ArrayLike, batch: tuple[int, ...]) -> FloatArray:
        """The initial guess ``q`` broadcast to ``(*batch, n)``."""
        qq = self.check_q(q)
        try:
            return np.array(np.broadcast_to(qq, (*np.broadcast_shapes(batch, qq.shape[:-1]),
                                                 self.n)))
        except ValueError:
            raise InputError(f"q of shape {qq.shape} does not broadcast with the batch "
                             f"shape {batch} of the targets") from None

    def assemble(self, q: ArrayLike, *, active_values: ArrayLike | None = None,
                 tol: float = 1e-10, max_iter: int = 100, strict: bool | None = None,
                 continuation: bool = False) -> Assembly:
        """Solve the loop closures for the passive coordinates, for one configuration
        or a whole batch.

        Damped Gauss–Newton (Levenberg–Marquardt, :func:`manipulability.solvers.
        damped_gauss_newton`) on the closure residual, with the passive columns of its
        Jacobian; the active coordinates stay fixed. Spherical and floating joints are
        updated on the rotation group (``R ← exp(δ) R``). Contact coordinates are
        passive and solved with the rest. Every configuration of a batch has its own
        damping, accept/reject decisions and iteration count.

        Parameters
        ----------
        q : array_like, shape (*batch, n) or broadcastable
            Initial guess (passive coordinates) and active coordinates.
        active_values : array_like, shape (*batch, n_a), optional
            Values of the active coordinates, replacing those of ``q`` (in the order
            of the coordinates). The batch shape is that of ``q`` and
            ``active_values`` broadcast together.
        tol : float
            Convergence threshold on the residual norm.
        max_iter : int
        strict : bool, optional
            Raise :class:`AssemblyError` when a configuration does not converge.
            Default: raise for a single configuration (``q`` and ``active_values``
            one-dimensional), report per configuration (``converged``) for a batch.
        continuation : bool
            Walk the first batch axis in order, each slice starting from the
            solution of the previous one where it converged (from ``q`` elsewhere):
            a path, or the rows of a grid (vectorised over the other axes).

        Returns
        -------
        Assembly

        Raises
        ------
        InputError
            Malformed ``q`` or ``active_values``, or batch shapes that do not
            broadcast.
        AssemblyError
            With ``strict``: when the residual cannot be brought below ``tol`` (the
            active values are outside the workspace, or the initial guess is too
            far); the message gives the remaining residual of each loop.
        """
        tol, max_iter = _solver_settings(tol, max_iter)
        act = self.active_mask
        guess = self.check_q(q)
        batch: tuple[int, ...] = guess.shape[:-1]
        av = None
        if active_values is not None:
            labels = [lab for lab, a in zip(self.joint_labels, act, strict=False) if a]
            av = self._check_rows(active_values, "active_values", int(act.sum()), labels)
            batch = np.broadcast_shapes(batch, av.shape[:-1]) if _broadcasts(
                batch, av.shape[:-1]) else _no_broadcast(guess.shape, av.shape)
        x0 = self._batch_guess(guess, batch)
        if av is not None:
            x0[..., act] = av
        if strict is None:
            strict = not batch
        cm = self.compile()
        pas = ~act
        n_flat = int(np.prod(batch, dtype=int))

        def fun(x: FloatArray, idx: Any) -> tuple[FloatArray, FloatArray]:
            r, d, _ = cm.closure(cm.kinematics(x))
            return r, d[:, :, pas]

        flat0 = x0.reshape(n_flat, self.n)
        res = self._solve(fun, pas, flat0, batch, tol, max_iter, continuation)
        x = res.x
        with np.errstate(all="ignore"):
            r = cm.closure(cm.kinematics(x))[0]
        out = self._assembly(x, np.sqrt(res.cost), r, res, batch)
        if strict:
            self._raise_unless_converged(out, res, tol, task=False)
        return out

    @staticmethod
    def _check_rows(x: ArrayLike, name: str, size: int, labels: Sequence[str]) -> FloatArray:
        """``x`` as finite floats of shape ``(*batch, size)``; errors name the bad entry
        (index, coordinate label, value)."""
        return check_vector(x, name, size=size, labels=labels)

    def _solve(self, fun: Any, free: NDArray[np.bool_], flat0: FloatArray,
               batch: tuple[int, ...], tol: float, max_iter: int, continuation: bool
               ) -> LeastSquaresResult:
        """The batched solver over ``flat0`` (``prod(batch)`` rows) for the ``free``
        coordinates, optionally walking the first batch axis with warm starts (the
        free coordinates of each slice from the previous slice's solution)."""
        retract = self._retract(free)
        if not continuation or not batch:
            return damped_gauss_newton(fun, retract, flat0, tol=tol, max_iter=max_iter)
        rows = int(np.prod(batch[1:], dtype=int))
        parts: list[LeastSquaresResult] = []
        prev: LeastSquaresResult | None = None
        for i in range(batch[0]):
            sl = np.arange(i * rows, (i + 1) * rows)
            start = flat0[sl].copy()
            if prev is not None:
                ok = prev.converged
                start[np.ix_(ok, free)] = prev.x[np.ix_(ok, free)]

            def fun_i(x: FloatArray, idx: Any, sl: Any = sl) -> tuple[FloatArray, FloatArray]:
                return fun(x, sl[idx])

            def retract_i(x: FloatArray, step: FloatArray, idx: Any, sl: Any = sl
                          ) -> FloatArray:
                return retract(x, step, sl[idx])

            prev = damped_gauss_newton(fun_i, retract_i, start, tol=tol, max_iter=max_iter)
            parts.append(prev)
        return LeastSquaresResult(*(np.concatenate([getattr(p, f) for p in parts])
                                    for f in ("x", "cost", "iterations", "converged",
                                              "finite")))

    def _assembly(self, x: FloatArray, total: FloatArray, r: FloatArray,
                  res: LeastSquaresResult, batch: tuple[int, ...]) -> Assembly:
        loops = self._split_residual(r, batch)
        closure = np.linalg.norm(r, axis=-1)
        if not batch:
            return Assembly(readonly_float(x[0]), float(closure[0]), loops,
                            int(res.iterations[0]), bool(res.converged[0]),
                            float(total[0]))
        return Assembly(readonly_float(x.reshape(*batch, self.n)), readonly_float(closure.reshape(batch)),
                        loops, readonly(res.iterations.reshape(batch)),
                        readonly(res.converged.reshape(batch)), readonly_float(total.reshape(batch)))

    def _raise_unless_converged(self, out: Assembly, res: LeastSquaresResult, tol: float,
                                *, task: bool) -> None:
        if bool(np.all(res.converged)):
            return
        bad = int(np.flatnonzero(~res.converged)[0])
        where = "" if not out.batch_shape else (
            f" (configuration {tuple(int(i) for i in np.unravel_index(bad, out.batch_shape))} "
            "of the batch, "
            f"{int(np.sum(~res.converged))} of {res.converged.size} failed)")
        if not res.finite[bad]:
            raise AssemblyError(
                f"mechanism {self.name!r} cannot be assembled from these coordinates: the "
                f"closure residual is not finite there (coordinates far too large?){where}")
        total = float(np.sqrt(res.cost[bad]))
        it = int(res.iterations[bad])
        if task:
            raise AssemblyError(
                f"mechanism {self.name!r} cannot be assembled with its task at the target: "
                f"residual {total:.3g} > tol {tol:.3g} after {it} iterations (closures and "
                f"task together){where}; the target may be outside the workspace, or the "
                "initial guess too far")
        per = ", ".join(f"{k}: {float(np.ravel(v)[bad]):.3g}"
                        for k, v in out.loop_residuals.items())
        raise AssemblyError(
            f"mechanism {self.name!r} cannot be assembled at these active values: "
            f"closure residual {total:.3g} > tol {tol:.3g} after {it} iterations "
            f"(per loop: {per}){where}; the active values may be outside the workspace, "
            "or the initial guess is too far from an assembly")

    def task_pose(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """World position of the task point and world rotation of the task body at ``q``.

        Parameters
        ----------
        q : array_like, shape (*batch, n)

        Returns
        -------
        position : ndarray, shape (*batch, 3)
        rotation : ndarray, shape (*batch, 3, 3)
        """
        batch, kin = self._kinematics(q)
        point, rot = self.compile().task_pose(kin)
        return readonly_float(point.reshape(*batch, 3)), readonly_float(rot.reshape(*batch, 3, 3))

    def assemble_task(self, q: ArrayLike, *, position: ArrayLike | None = None,
                      rotation: ArrayLike | None = None, tol: float = 1e-10,
                      max_iter: int = 100, strict: bool | None = None,
                      continuation: bool = False) -> Assembly:
        """Assemble the mechanism with its task at given poses (inverse kinematics of
        the closed mechanism): solve the loop closures *and* the task components for
        every coordinate, active and passive; one pose or a batch.

        Only the task components of :attr:`task` are imposed: ``vx``/``vy``/``vz`` take
        the matching coordinates of ``position`` (world), ``wx``/``wy``/``wz`` the
        matching components of the rotation error ``log(R(q) Rᵀ_target)`` (world axes).
        Damped Gauss–Newton on the stacked residual (the solver of :meth:`assemble`);
        the minimum-norm step keeps the redundant coordinates near the initial guess.

        Parameters
        ----------
        q : array_like, shape (*batch, n) or broadcastable
            Initial guess of every coordinate.
        position : array_like, shape (*batch, 3), optional
            Target world position of the task point; required when the task has a
            translational component.
        rotation : array_like, shape (*batch, 3, 3), optional
            Target world rotation of the task body; required when the task has an
            angular component.
        tol, max_iter, strict, continuation
            As for :meth:`assemble` (``strict`` defaults to raising for one pose).

        Returns
        -------
        Assembly
            ``residual`` is the closure residual; ``converged`` and ``cost`` refer to
            closures and task together.

        Raises
        ------
        InputError
            A target the task needs is missing or malformed.
        AssemblyError
            With ``strict``: the closures and the target cannot be met together
            (outside the workspace, or the initial guess too far).
        """
        tol, max_iter = _solver_settings(tol, max_iter)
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
        guess = self.check_q(q)
        shapes = [guess.shape[:-1]]
        if p_t is not None:
            shapes.append(p_t.shape[:-1])
        if r_t is not None:
            shapes.append(r_t.shape[:-2])
        try:
            batch = np.broadcast_shapes(*shapes)
        except ValueError:
            raise InputError(f"assemble_task: the batch shapes of q, position and rotation "
                             f"{[tuple(s) for s in shapes]} do not broadcast") from None
        n_flat = int(np.prod(batch, dtype=int))
        pt = None if p_t is None else np.broadcast_to(p_t, (*batch, 3)).reshape(n_flat, 3)
        rtt = None if r_t is None else np.swapaxes(
            np.broadcast_to(r_t, (*batch, 3, 3)).reshape(n_flat, 3, 3), -1, -2)
        row_lin = [i for i, c in enumerate(comps) if c.startswith("v")]
        row_ang = [i for i, c in enumerate(comps) if c.startswith("w")]
        cm = self.compile()

        def fun(x: FloatArray, idx: Any) -> tuple[FloatArray, FloatArray]:
            kin = cm.kinematics(x)
            r, d, _ = cm.closure(kin)
            jt = cm.task_jacobian(kin)
            point, rot = cm.task_pose(kin)
            parts, rows = [r], [d]
            if lin:
                assert pt is not None
                parts.append(point[:, lin] - pt[idx][:, lin])
                rows.append(jt[:, row_lin])
            if ang:
                assert rtt is not None
                err = log_rotation(rot @ rtt[idx], check=False)
                parts.append(err[:, ang])
                rows.append(jt[:, row_ang])
            return np.concatenate(parts, axis=1), np.concatenate(rows, axis=1)

        if strict is None:
            strict = not batch
        x0 = self._batch_guess(guess, batch).reshape(n_flat, self.n)
        everything = np.ones(self.n, dtype=bool)
        res = self._solve(fun, everything, x0, batch, tol, max_iter, continuation)
        with np.errstate(all="ignore"):
            r = cm.closure(cm.kinematics(res.x))[0]
        out = self._assembly(res.x, np.sqrt(res.cost), r, res, batch)
        if strict:
            self._raise_unless_converged(out, res, tol, task=True)
        return out

    def rates_between(self, q0: ArrayLike, q1: ArrayLike) -> FloatArray:
        """Joint rates that carry ``q0`` to ``q1`` in unit time, to first order.

        ``q1 − q0`` except for the rotation of spherical and floating joints, whose
        rates are the rotation vector of ``R1 R0ᵀ`` (angular velocity about the fixed
        joint-frame axes).

        Parameters
        ----------
        q0, q1 : array_like, shape (*batch, n)
            Batch shapes broadcast.

        Returns
        -------
        ndarray, shape (*batch, n)
        """
        a = self.check_q(q0, "q0")
        b = self.check_q(q1, "q1")
        a, b = np.broadcast_arrays(a, b)
        out = b - a
        for j in self.joints:
            if j.type in ("spherical", "floating"):
                c = self.joint_columns[j.name].start
                sl = slice(c, c + 3)
                rel = exp_rotation(b[..., sl]) @ np.swapaxes(exp_rotation(a[..., sl]), -1, -2)
                out[..., sl] = log_rotation(rel, check=False)
        return out


def _broadcasts(*shapes: tuple[int, ...]) -> bool:
    try:
        np.broadcast_shapes(*shapes)
    except ValueError:
        return False
    return True


def _no_broadcast(a: tuple[int, ...], b: tuple[int, ...]) -> tuple[int, ...]:
    raise InputError(f"q of shape {a} and active_values of shape {b} have batch shapes "
                     "that do not broadcast")


def _contact_model(contact: Contact, where: str) -> ContactModel:
    """The contact model of ``contact``; a :class:`ModelError` keyed by the field at
    fault.

    The fields are checked in turn (the type, then ``motion_basis``, ``mu`` and
    ``torsional_mu`` added one at a time), so the failing step names the field.
    """
    kind = contact.type
    if isinstance(kind, ContactModel):
        return kind
    steps: list[tuple[str, dict[str, Any]]] = [
        ("type", {}),
        ("motion_basis", {"motion_basis": contact.motion_basis}),
        ("mu", {"mu": contact.mu}),
        ("torsional_mu", {"torsional_mu": contact.torsional_mu}),
    ]
    given: dict[str, Any] = {}
    mdl: ContactModel | None = None
    for key, extra in steps:
        given.update(extra)
        try:
            if key == "type":
                ContactType(kind)  # only the type: the custom type needs its basis
            else:
                mdl = contact_model(kind, **given)
        except (TypeError, ValueError) as exc:
            if not isinstance(exc, InputError):
                try:
                    contact_model(kind)
                except InputError as named:
                    exc = named
            raise ModelError(f"{where}.{key}: {exc}", key_path=(key,)) from None
    assert mdl is not None
    return mdl


def __getattr__(name: str) -> Any:
    if name == "MechanismJacobians":
        import warnings

        warnings.warn("MechanismJacobians is deprecated: Mechanism.jacobians returns a "
                      "manipulability.system.System (loop_rows → rows_of('loop'), "
                      "contact_rows → rows_of('contact'), joint_columns → "
                      "columns_of('joint'), contact_columns → columns_of('contact'))",
                      DeprecationWarning, stacklevel=2)
        return System
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
