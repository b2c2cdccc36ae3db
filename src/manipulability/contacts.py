"""Contact models of the paper's Fig. 2: allowed relative motions and transmitted wrenches.

A contact between a finger (or arm) and the held object is described, in a *contact
frame* attached at the contact point, by

* the matrix ``H_iᵀ`` (:attr:`ContactModel.motion_basis`) whose columns are the
  relative twists of the object with respect to the finger that the contact
  *allows* (paper, Section II-A-1: ``v_i⁺ + H_iᵀ W_i = v_i⁻``), and
* its complement (:attr:`ContactModel.wrench_basis`) whose columns are the wrenches
  the contact *transmits*: ``H_i f_i = 0`` (eq. 17). Both bases are orthonormal and
  ``wrench_basisᵀ @ motion_basis = 0``; together they span the whole twist space.

Conventions (the same for every model)
--------------------------------------
* Spatial twists are ``[ω; v]``, wrenches ``[τ; f]`` (angular first). Planar twists
  are ``[ω, v_t, v_n]`` and planar wrenches ``[τ, f_t, f_n]``.
* The contact frame's columns are ``[t1, t2, n]`` (spatial) or ``[t, n]`` (planar),
  see :func:`contact_frame`. **The normal ``n`` is the inward normal of the object's
  surface: it points from the finger into the object**, i.e. the direction in which
  the finger pushes.
* The transmitted wrench is the wrench the *finger exerts on the object* at the
  contact point (the ``f`` of eq. 17: ``τ = Jᵀ f``, ``f_T = Aᵀ f``). Its normal
  component ``f_n = n · f`` is **positive when compressive** (finger pushing on the
  object); a unilateral contact needs ``f_n >= 0``.
* Kinematically every model is a *bilateral* constraint, as in the paper: the
  relative velocity along the normal is zero. Unilaterality and friction enter only
  through the force conditions (:func:`cone_margin`, :func:`linearized_cone`).

The models
----------
============================== ============================ ==============================
type                           allows (columns of ``H_iᵀ``) transmits (wrench components)
============================== ============================ ==============================
``frictionless_point``         ω_t1, ω_t2, ω_n, v_t1, v_t2  f_n >= 0
``point_with_friction``        ω_t1, ω_t2, ω_n              f_t1, f_t2, f_n in the cone
``soft_finger``                ω_t1, ω_t2                   τ_n, f_t1, f_t2, f_n (cones)
``rigid``                      nothing                      whole wrench, bilateral
``planar_frictionless_point``  ω, v_t                       f_n >= 0
``planar_point_with_friction`` ω                            f_t, f_n in the cone
``planar_pivot``               ω                            f_t, f_n, bilateral
``planar_rigid``               nothing                      τ, f_t, f_n, bilateral
``custom``                     the given ``H_iᵀ`` columns   orthogonal complement, bilateral
============================== ============================ ==============================

``planar_pivot`` and ``planar_point_with_friction`` have the same ``H_iᵀ`` (a pivot
*is* a bilateral point contact that cannot slide); they differ only in the force
conditions. The same holds for ``rigid`` against a spatial contact welded in place.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import (
    COINCIDENT_RTOL,
    check_finite_array,
    check_matrix_stack,
    check_nonnegative,
    check_rtol,
    check_vector,
    readonly_float,
)
from .errors import InputError
from .linalg import DEFAULT_RTOL, decide_rank, svd

FloatArray = NDArray[np.float64]

__all__ = [
    "ContactModel",
    "ContactType",
    "cone_margin",
    "contact_frame",
    "contact_model",
    "custom",
    "frictionless_point",
    "linearized_cone",
    "planar_frictionless_point",
    "planar_pivot",
    "planar_point_with_friction",
    "planar_rigid",
    "point_with_friction",
    "rigid",
    "soft_finger",
    "world_bases",
]


class ContactType(str, Enum):
    """The contact types of Fig. 2 (and their planar counterparts)."""

    FRICTIONLESS_POINT = "frictionless_point"
    POINT_WITH_FRICTION = "point_with_friction"
    SOFT_FINGER = "soft_finger"
    RIGID = "rigid"
    PLANAR_FRICTIONLESS_POINT = "planar_frictionless_point"
    PLANAR_POINT_WITH_FRICTION = "planar_point_with_friction"
    PLANAR_PIVOT = "planar_pivot"
    PLANAR_RIGID = "planar_rigid"
    CUSTOM = "custom"


_VALID = ", ".join(t.value for t in ContactType)

_PLANAR = {
    ContactType.PLANAR_FRICTIONLESS_POINT,
    ContactType.PLANAR_POINT_WITH_FRICTION,
    ContactType.PLANAR_PIVOT,
    ContactType.PLANAR_RIGID,
}
_FRICTIONAL = {
    ContactType.POINT_WITH_FRICTION,
    ContactType.SOFT_FINGER,
    ContactType.PLANAR_POINT_WITH_FRICTION,
}
_UNILATERAL = _FRICTIONAL | {
    ContactType.FRICTIONLESS_POINT,
    ContactType.PLANAR_FRICTIONLESS_POINT,
}

_SPATIAL_LABELS = ("t1", "t2", "n")




@dataclass(frozen=True, eq=False)
class ContactModel:
    """One contact type with its parameters, expressed in its contact frame.

    Build instances with the factory functions (:func:`point_with_friction`, ...) or
    :func:`contact_model`; the constructor does not validate.

    Attributes
    ----------
    kind : ContactType
    motion_basis : ndarray, shape (d, r)
        ``H_iᵀ`` in the contact frame: orthonormal columns, the allowed relative
        twists of the object with respect to the finger (``d = 6`` spatial, ``3``
        planar).
    wrench_basis : ndarray, shape (d, d - r)
        Orthonormal columns, the wrenches the contact transmits (finger on object),
        ``wrench_basisᵀ @ motion_basis = 0``. A contact force is ``wrench_basis @ λ``
        with ``λ`` its components (:attr:`wrench_labels`).
    motion_labels, wrench_labels : tuple of str
        Names of the columns of the two bases (e.g. ``"w_n"``, ``"f_t1"``).
    mu : float or None
        Coulomb friction coefficient (frictional types only).
    torsional_mu : float or None
        Soft finger only: the largest torque about the normal per unit normal force
        (metres), ``|τ_n| <= torsional_mu * f_n``.
    """

    kind: ContactType
    motion_basis: FloatArray
    wrench_basis: FloatArray
    motion_labels: tuple[str, ...]
    wrench_labels: tuple[str, ...]
    mu: float | None = None
    torsional_mu: float | None = None

    @property
    def planar(self) -> bool:
        """Whether this is a planar contact (twists ``[ω, v_t, v_n]``)."""
        return self.dim == 3

    @property
    def dim(self) -> int:
        """Dimension of the twist space: 6 (spatial) or 3 (planar)."""
        return int(self.motion_basis.shape[0])

    @property
    def n_motions(self) -> int:
        """Number of allowed relative motions (passive joints the contact adds)."""
        return int(self.motion_basis.shape[1])

    @property
    def n_wrenches(self) -> int:
        """Number of transmitted wrench components."""
        return int(self.wrench_basis.shape[1])

    @property
    def unilateral(self) -> bool:
        """Whether the normal force must be compressive (``f_n >= 0``)."""
        return self.kind in _UNILATERAL

    @property
    def normal_index(self) -> int | None:
        """Index of ``f_n`` among the wrench components, ``None`` for bilateral
        contacts that have no distinguished normal force (rigid, custom)."""
        return self.wrench_labels.index("f_n") if "f_n" in self.wrench_labels else None

    def __repr__(self) -> str:
        extra = ""
        if self.mu is not None:
            extra += f", mu={self.mu:g}"
        if self.torsional_mu is not None:
            extra += f", torsional_mu={self.torsional_mu:g}"
        return f"ContactModel({self.kind.value}{extra})"


def _unit_columns(d: int, idx: list[int]) -> FloatArray:
    out = np.zeros((d, len(idx)))
    for col, row in enumerate(idx):
        out[row, col] = 1.0
    return out


def _mu(mu: float | None, name: str) -> float | None:
    """An optional friction coefficient (``None``, or a finite number ``>= 0``)."""
    return None if mu is None else check_nonnegative(mu, name)


_SPATIAL_TWIST = ("w_t1", "w_t2", "w_n", "v_t1", "v_t2", "v_n")
_SPATIAL_WRENCH = ("tau_t1", "tau_t2", "tau_n", "f_t1", "f_t2", "f_n")
_PLANAR_TWIST = ("wz", "v_t", "v_n")
_PLANAR_WRENCH = ("tau", "f_t", "f_n")


def _build(kind: ContactType, allowed: list[int], *, mu: float | None = None,
           torsional_mu: float | None = None) -> ContactModel:
    planar = kind in _PLANAR
    d = 3 if planar else 6
    tw = _PLANAR_TWIST if planar else _SPATIAL_TWIST
    wr = _PLANAR_WRENCH if planar else _SPATIAL_WRENCH
    transmitted = [i for i in range(d) if i not in allowed]
    return ContactModel(
        kind=kind,
        motion_basis=readonly_float(_unit_columns(d, allowed)),
        wrench_basis=readonly_float(_unit_columns(d, transmitted)),
        motion_labels=tuple(tw[i] for i in allowed),
        wrench_labels=tuple(wr[i] for i in transmitted),
        mu=mu,
        torsional_mu=torsional_mu,
    )


def frictionless_point() -> ContactModel:
    """Frictionless point contact.

    Allows all three relative rotations and sliding in the tangent plane (5 passive
    motions); transmits only the normal force ``f_n`` (compressive positive, along the
    inward normal ``n``), which must be ``>= 0``.
    """
    return _build(ContactType.FRICTIONLESS_POINT, [0, 1, 2, 3, 4])


def point_with_friction(mu: float | None = None) -> ContactModel:
    """Point contact with (Coulomb) friction — "hard finger".

    Allows the three relative rotations about the contact point; transmits a pure
    force ``[f_t1, f_t2, f_n]`` with ``‖f_t‖ <= mu f_n`` (``f_n`` compressive positive).

    Parameters
    ----------
    mu : float, optional
        Friction coefficient ``>= 0``. Needed only for friction-cone questions.

    Raises
    ------
    InputError
        If ``mu`` is negative or not finite.
    """
    return _build(ContactType.POINT_WITH_FRICTION, [0, 1, 2], mu=_mu(mu, "mu"))


def soft_finger(mu: float | None = None, *, torsional_mu: float | None = None) -> ContactModel:
    """Soft-finger contact: a frictional point contact that also resists spinning.

    Allows the two relative rotations about the tangent axes (rolling); transmits
    ``[τ_n, f_t1, f_t2, f_n]`` with ``‖f_t‖ <= mu f_n`` and
    ``|τ_n| <= torsional_mu f_n``.

    Parameters
    ----------
    mu : float, optional
        Friction coefficient ``>= 0``.
    torsional_mu : float, optional
        Torsional friction, in metres (torque per unit normal force), ``>= 0``.
    """
    return _build(ContactType.SOFT_FINGER, [0, 1], mu=_mu(mu, "mu"),
                  torsional_mu=_mu(torsional_mu, "torsional_mu"))


def rigid() -> ContactModel:
    """Rigid (welded) contact, e.g. an arm's gripper holding a payload firmly.

    Allows no relative motion; transmits the whole wrench, bilaterally.
    """
    return _build(ContactType.RIGID, [])


def planar_frictionless_point() -> ContactModel:
    """Planar frictionless point: allows rotation and sliding along ``t``; transmits
    ``f_n >= 0`` only."""
    return _build(ContactType.PLANAR_FRICTIONLESS_POINT, [0, 1])


def planar_point_with_friction(mu: float | None = None) -> ContactModel:
    """Planar point contact with friction: allows the relative rotation; transmits
    ``[f_t, f_n]`` with ``|f_t| <= mu f_n`` (``f_n`` compressive positive)."""
    return _build(ContactType.PLANAR_POINT_WITH_FRICTION, [0], mu=_mu(mu, "mu"))


def planar_pivot() -> ContactModel:
    """Planar pivot (revolute) at the contact, as in the paper's Figs. 4–5: allows the
    relative rotation; transmits ``[f_t, f_n]`` bilaterally (no cone)."""
    return _build(ContactType.PLANAR_PIVOT, [0])


def planar_rigid() -> ContactModel:
    """Planar rigid (welded) contact: allows nothing; transmits ``[τ, f_t, f_n]``."""
    return _build(ContactType.PLANAR_RIGID, [])


def custom(motion_basis: ArrayLike, *, rtol: float = DEFAULT_RTOL) -> ContactModel:
    """A contact with a user-given ``H_iᵀ`` (columns = allowed relative twists in the
    contact frame, ``[ω; v]`` or planar ``[ω, v_t, v_n]``).

    The columns are orthonormalised (their span is what matters); the transmitted
    wrenches are the orthogonal complement, taken as bilateral (no cone).

    Parameters
    ----------
    motion_basis : array_like, shape (6, r) or (3, r)

    Raises
    ------
    InputError
        If the matrix does not have 6 or 3 rows, or its columns are dependent.
    """
    h = check_matrix_stack(motion_basis, "motion_basis")
    if h.ndim != 2 or h.shape[0] not in (3, 6):
        raise InputError(
            "motion_basis must have shape (6, r) for a spatial or (3, r) for a planar contact; "
            f"got shape {h.shape}"
        )
    d = h.shape[0]
    if h.shape[1] > d:
        raise InputError(f"motion_basis has {h.shape[1]} columns; at most {d} are independent")
    rtol = check_rtol(rtol, DEFAULT_RTOL)
    u, s, _ = svd(h)
    dec = decide_rank("rank of motion_basis", s, rtol)
    r = int(dec.rank)
    if r != h.shape[1]:
        raise InputError(
            f"motion_basis columns must be linearly independent; {h.shape[1]} columns have "
            f"rank {r} ({dec.describe()})"
        )
    # an orthonormal basis of the span and of its orthogonal complement, from one SVD
    q = np.ascontiguousarray(u[:, :r])
    comp = np.ascontiguousarray(u[:, r:])
    return ContactModel(
        kind=ContactType.CUSTOM,
        motion_basis=readonly_float(q),
        wrench_basis=readonly_float(comp),
        motion_labels=tuple(f"m{i}" for i in range(r)),
        wrench_labels=tuple(f"w{i}" for i in range(d - r)),
    )


def contact_model(kind: str | ContactType | ContactModel, *, mu: float | None = None,
                  torsional_mu: float | None = None,
                  motion_basis: ArrayLike | None = None) -> ContactModel:
    """A contact model by name.

    Parameters
    ----------
    kind : str, ContactType or ContactModel
        One of the :class:`ContactType` values; a ``ContactModel`` is returned as is.
    mu, torsional_mu : float, optional
        Friction parameters (frictional types only).
    motion_basis : array_like, optional
        ``H_iᵀ`` for ``kind="custom"``.

    Raises
    ------
    InputError
        Unknown type (the message lists the valid ones), a negative friction
        coefficient, or parameters that the type does not take.
    """
    if isinstance(kind, ContactModel):
        return kind
    try:
        t = ContactType(kind)
    except ValueError:
        raise InputError(f"unknown contact type {kind!r}; expected one of: {_VALID}") from None
    if mu is not None and t not in _FRICTIONAL:
        raise InputError(f"contact type {t.value!r} takes no friction coefficient; got mu={mu}")
    if torsional_mu is not None and t is not ContactType.SOFT_FINGER:
        raise InputError(f"only soft_finger takes torsional_mu; got it for {t.value!r}")
    if (motion_basis is not None) != (t is ContactType.CUSTOM):
        raise InputError("motion_basis is given exactly when kind='custom'")
    if t is ContactType.FRICTIONLESS_POINT:
        return frictionless_point()
    if t is ContactType.POINT_WITH_FRICTION:
        return point_with_friction(mu)
    if t is ContactType.SOFT_FINGER:
        return soft_finger(mu, torsional_mu=torsional_mu)
    if t is ContactType.RIGID:
        return rigid()
    if t is ContactType.PLANAR_FRICTIONLESS_POINT:
        return planar_frictionless_point()
    if t is ContactType.PLANAR_POINT_WITH_FRICTION:
        return planar_point_with_friction(mu)
    if t is ContactType.PLANAR_PIVOT:
        return planar_pivot()
    if t is ContactType.PLANAR_RIGID:
        return planar_rigid()
    assert motion_basis is not None  # guaranteed by the check above
    return custom(motion_basis)


def contact_frame(normal: ArrayLike, tangent: ArrayLike | None = None) -> FloatArray:
    """Rotation whose columns are the contact-frame axes in world coordinates.

    Parameters
    ----------
    normal : array_like, shape (3,) or (2,)
        Inward normal of the object at the contact (from the finger into the object);
        need not be unit length, must not be zero.
    tangent : array_like, shape (3,), optional
        Spatial only: a direction for ``t1`` (its component along ``n`` is removed).
        Default: the world axis least aligned with ``n``, projected. Only soft-finger
        and custom models depend on the tangent choice through their labels; the
        spans of the bases of the symmetric models do not.

    Returns
    -------
    ndarray, shape (3, 3) or (2, 2)
        Spatial: columns ``[t1, t2, n]`` with ``t2 = n × t1`` (right-handed).
        Planar: columns ``[t, n]`` with ``t = (n_y, -n_x)`` (``t × n = +z``).

    Raises
    ------
    InputError
        Zero-length normal, wrong size, or a tangent parallel to the normal.
    """
    n = check_vector(normal, "normal")
    if n.ndim != 1 or n.shape[0] not in (2, 3):
        raise InputError(f"normal must have shape (3,) or (2,); got shape {n.shape}")
    norm = float(np.linalg.norm(n))
    if norm == 0.0:
        raise InputError(f"normal must not have zero length; got {n.tolist()}")
    n = n / norm
    if n.shape[0] == 2:
        if tangent is not None:
            raise InputError("a planar contact frame takes no tangent; it is fixed by the normal")
        return np.array([[n[1], n[0]], [-n[0], n[1]]]) + 0.0
    if tangent is None:
        t = np.zeros(3)
        t[int(np.argmin(np.abs(n)))] = 1.0
    else:
        t = check_vector(tangent, "tangent", size=3)
        if t.ndim != 1:
            raise InputError(f"tangent must have shape (3,); got shape {t.shape}")
    t = t - n * float(n @ t)
    tn = float(np.linalg.norm(t))
    if tn <= COINCIDENT_RTOL * max(1.0, float(np.linalg.norm(t + n))):
        raise InputError("tangent must not be parallel to the normal")
    t = t / tn
    return np.column_stack([t, np.cross(n, t), n])


def world_bases(model: ContactModel, frame: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``H_iᵀ`` and the wrench basis rotated from the contact frame to world axes.

    Parameters
    ----------
    model : ContactModel
    frame : array_like, shape (3, 3) or (2, 2)
        Contact-frame axes as columns (from :func:`contact_frame`).

    Returns
    -------
    motion_basis : ndarray, shape (d, r)
    wrench_basis : ndarray, shape (d, d - r)
        Both referred to the contact point, world axes.
    """
    r = check_finite_array(frame, "frame")
    size = 2 if model.planar else 3
    if r.shape != (size, size):
        raise InputError(
            f"frame for a {'planar' if model.planar else 'spatial'} contact must have shape "
            f"({size}, {size}); got shape {r.shape}"
        )
    if model.planar:
        big = np.eye(3)
        big[1:, 1:] = r
    else:
        big = np.zeros((6, 6))
        big[:3, :3] = r
        big[3:, 3:] = r
    return big @ model.motion_basis, big @ model.wrench_basis


def _component(model: ContactModel, lam: FloatArray, label: str) -> FloatArray:
    return lam[..., model.wrench_labels.index(label)]


def cone_margin(model: ContactModel, components: ArrayLike) -> FloatArray:
    """Exact distance-like margin of contact-force components from the cone boundary.

    * point with friction: ``mu f_n - ‖(f_t1, f_t2)‖`` (second-order cone);
    * soft finger: ``min(mu f_n - ‖f_t‖, torsional_mu f_n - |τ_n|)``;
    * planar point with friction: ``mu f_n - |f_t|``;
    * frictionless (spatial or planar): ``f_n``;
    * bilateral contacts (rigid, planar pivot, planar rigid, custom): ``+inf``.

    Positive means strictly inside the cone; units of force (newtons).

    Parameters
    ----------
    model : ContactModel
    components : array_like, shape (*batch, model.n_wrenches)
        ``λ`` with the contact force ``wrench_basis @ λ`` (contact frame).

    Returns
    -------
    ndarray, shape (*batch,)

    Raises
    ------
    InputError
        Wrong size, or a frictional model without ``mu`` (or soft finger without
        ``torsional_mu``).
    """
    lam = check_vector(components, "components", size=model.n_wrenches)
    k = model.kind
    if not model.unilateral:
        return np.full(lam.shape[:-1], np.inf)
    fn = _component(model, lam, "f_n")
    if k in (ContactType.FRICTIONLESS_POINT, ContactType.PLANAR_FRICTIONLESS_POINT):
        return fn
    if model.mu is None:
        raise InputError(f"{k.value} contact needs a friction coefficient mu for cone questions")
    if k is ContactType.PLANAR_POINT_WITH_FRICTION:
        return model.mu * fn - np.abs(_component(model, lam, "f_t"))
    ft = np.hypot(_component(model, lam, "f_t1"), _component(model, lam, "f_t2"))
    margin = model.mu * fn - ft
    if k is ContactType.SOFT_FINGER:
        if model.torsional_mu is None:
            raise InputError("soft_finger contact needs torsional_mu for cone questions")
        spin = model.torsional_mu * fn - np.abs(_component(model, lam, "tau_n"))
        margin = np.minimum(margin, spin)
    return margin


def linearized_cone(model: ContactModel, *, facets: int = 8,
                    inscribed: bool = True) -> tuple[FloatArray, FloatArray]:
    """Linear inequalities ``G @ λ >= c * s`` approximating ``cone_margin(model, λ) >= s``.

    With ``inscribed=True`` (default) the circular friction cone is replaced by the
    inscribed pyramid with ``k = facets`` faces:
    ``cos(π/k) mu f_n - d_j · f_t >= cos(π/k) s`` for ``k`` unit directions ``d_j``;
    since ``‖f_t‖ <= max_j d_j · f_t / cos(π/k)``, these *imply*
    ``mu f_n - ‖f_t‖ >= s`` (conservative). With ``inscribed=False`` the rows are
    ``mu f_n - d_j · f_t >= s`` (circumscribed pyramid), *implied by* the exact cone —
    an outer approximation, for upper bounds. Planar and frictionless cones are
    polyhedral and represented exactly either way. Bilateral contacts give no rows.

    Parameters
    ----------
    model : ContactModel
    facets : int, keyword-only
        Number of pyramid faces for the spatial cones (``>= 3``).
    inscribed : bool, keyword-only

    Returns
    -------
    G : ndarray, shape (p, model.n_wrenches)
    c : ndarray, shape (p,)
    """
    if int(facets) != facets or facets < 3:
        raise InputError(f"facets must be an integer >= 3; got {facets}")
    w = model.n_wrenches
    k = model.kind
    if not model.unilateral:
        return np.zeros((0, w)), np.zeros(0)
    lab = model.wrench_labels
    i_n = lab.index("f_n")
    rows: list[FloatArray] = []
    cs: list[float] = []
    if k in (ContactType.FRICTIONLESS_POINT, ContactType.PLANAR_FRICTIONLESS_POINT):
        g = np.zeros(w)
        g[i_n] = 1.0
        return g[None, :], np.ones(1)
    if model.mu is None:
        raise InputError(f"{k.value} contact needs a friction coefficient mu for cone questions")
    mu = model.mu
    if k is ContactType.PLANAR_POINT_WITH_FRICTION:
        i_t = lab.index("f_t")
        for sign in (1.0, -1.0):
            g = np.zeros(w)
            g[i_n], g[i_t] = mu, -sign
            rows.append(g)
            cs.append(1.0)
        return np.array(rows), np.array(cs)
    i1, i2 = lab.index("f_t1"), lab.index("f_t2")
    cosk = float(np.cos(np.pi / facets)) if inscribed else 1.0
    for j in range(int(facets)):
        ang = 2.0 * np.pi * j / facets
        g = np.zeros(w)
        g[i_n] = cosk * mu
        g[i1], g[i2] = -np.cos(ang), -np.sin(ang)
        rows.append(g)
        cs.append(cosk)
    if k is ContactType.SOFT_FINGER:
        if model.torsional_mu is None:
            raise InputError("soft_finger contact needs torsional_mu for cone questions")
        i_tau = lab.index("tau_n")
        for sign in (1.0, -1.0):
            g = np.zeros(w)
            g[i_n], g[i_tau] = model.torsional_mu, -sign
            rows.append(g)
            cs.append(1.0)
    return np.array(rows), np.array(cs)
