"""Grasp stability, manipulability and contact forces of any system (Section III-D).

The paper states the grasp conditions with the grasp matrices of Section II-A-1:
stability ``N(H̃ᵀ A) = {0}`` and manipulability ``R(H̃ᵀ J) ⊇ R(H̃ᵀ A)``. Here they
are functions of a :class:`~manipulability.system.System` — the dedicated grasp
builder's (:class:`manipulability.mechanisms.grasp.Grasp`), the general multibody
builder's (fingers, arms or legs with :class:`~manipulability.multibody.Contact`
objects), or any other — plus two pieces of information:

* **the held object's twist** ``v_o = T_o θ̇`` (keyword ``object``): the name of a
  column block (the object's ``floating`` or ``planar`` joint from the ground, whose
  rates are the object's angular velocity and the velocity of its origin, world
  axes), a matrix ``T_o`` of shape ``(d, n)`` (e.g. :func:`object_jacobian` at
  another point), or, when omitted, the system's ``extras["object_jacobian"]``;
* **which constraint rows are contacts, with which contact models** (keyword
  ``contacts``): the mechanism's contact objects (anything with ``.name`` and
  ``.model``), a mapping of row-block names to contact models, or, when omitted,
  the system's mechanism's contacts or its ``extras``.

General form of the conditions. Partition the rates into active ``a`` and passive
``p`` (the object's rates, the contact motions and any passive finger joint are
passive):

* **stable**: no object motion with every active joint locked,
  ``T_op N(J_Cp) = {0}``. The witnesses are the object twists in ``T_op N(J_Cp)``
  (the *full* object twist, not only the task components). For the grasp builder
  (``J_Cp = Ã Hᵀ``, ``T_o = A⁺ [J Hᵀ]``) this set is ``N(Bᵀ A)``, the paper's
  condition with ``H̃ᵀ = Bᵀ``.
* **manipulable**: every object twist is produced by some feasible motion,
  ``T_o N(J_C) = ℝ^d``; the witnesses span the object twists no feasible motion
  produces (for the grasp builder: ``Bᵀ A v ∉ R(Bᵀ J)``).

Each decision is one :func:`~manipulability.linalg.decide_rank`; the
:class:`GraspCheck` carries its :class:`~manipulability.linalg.RankDecision`.

Statics (eqs. 12–18). With the object's wrench ``f_T`` as the load on the object
twist, ``[τ; 0] = T_oᵀ f_T + J_Cᵀ f_C``. The multipliers ``f_C`` of a contact's rows
are, up to sign, its contact wrench: the general builder's contact rows are the
relative twist of the child with respect to the parent in contact-frame axes, and
by virtual work the multiplier is the wrench the *child* exerts on the *parent*;
the contact wrench reported here is its opposite, the wrench the parent (finger,
ground) exerts on the child (object, foot), in contact-frame components ``λ``
(normal force compressive positive, as in
:class:`~manipulability.contacts.ContactModel`). ``f_T`` is the wrench the fingers
exert on the object (to hold it against an external wrench ``w``: ``f_T = -w``).

Everything here works on one configuration; index a batched system first.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog

from ._validation import check_positive, check_vector
from ._validation import readonly_float as _ro
from .contacts import ContactModel, ContactType, cone_margin, linearized_cone
from .ellipsoid import Ellipsoid
from .errors import ConvergenceError, InputError
from .linalg import DEFAULT_RTOL, RankDecision, decide_rank, masked_pinv, svd
from .spatial import exp_twist
from .system import System

FloatArray = NDArray[np.float64]

__all__ = [
    "PLANAR_COMPONENTS",
    "SPATIAL_COMPONENTS",
    "ContactForces",
    "FrictionFeasibility",
    "GraspCheck",
    "GraspStatics",
    "contact_forces",
    "contact_wrench_map",
    "friction_feasibility",
    "grasp_manipulability",
    "grasp_stability",
    "grasp_statics",
    "internal_forces",
    "object_jacobian",
    "squeeze_ellipsoid",
]

#: Components of a spatial object twist ``[ω; v]``.
SPATIAL_COMPONENTS = ("wx", "wy", "wz", "vx", "vy", "vz")
#: Components of a planar object twist.
PLANAR_COMPONENTS = ("wz", "vx", "vy")


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class GraspCheck:
    """Outcome of a grasp stability or manipulability test (Section III-D).

    Attributes
    ----------
    ok : bool
        The condition holds.
    directions : ndarray, shape (d, u)
        Orthonormal object twists (all components, at the object's reference point)
        that witness the failure; ``u = 0`` when ``ok``.
    singular_values : ndarray
        Singular values behind the rank decision (``decision.singular_values``).
    message : str
    decision : RankDecision
        The closest of :attr:`decisions` (smallest margin): how near the verdict is
        to flipping.
    labels : tuple of str
        Names of the object-twist components (rows of ``directions``).
    decisions : tuple of RankDecision
        Every rank decision behind the verdict: the null space (``J_Cp`` for
        stability, ``J_C`` for manipulability), then the object twists on it.
    """

    ok: bool
    directions: FloatArray
    singular_values: FloatArray
    message: str
    decision: RankDecision
    labels: tuple[str, ...] = ()
    decisions: tuple[RankDecision, ...] = ()

    def __bool__(self) -> bool:
        return self.ok


@dataclass(frozen=True, eq=False)
class GraspStatics:
    """Contact forces for a load on the object (eqs. 12–18).

    Attributes
    ----------
    f_T : ndarray, shape (d,)
        The wrench the fingers exert on the object (at the object's reference point).
    components : ndarray, shape (n_w,)
        Contact-force components ``λ`` (contact frames, contact after contact)
        balancing the resisted part of ``f_T``, from the minimum-norm constraint
        forces (for a grasp without loops or passive finger joints: the
        minimum-norm ``λ``).
    wrenches : ndarray, shape (D,)
        Contact wrenches ``B λ`` in contact-frame axes at each contact point (the
        dedicated grasp builder: world axes), contact after contact.
    tau : ndarray, shape (n_a,)
        Active-joint torques producing these forces.
    internal_basis : ndarray, shape (n_w, h)
        Orthonormal basis of the contact forces that balance no load (internal or
        squeeze forces); any ``components + internal_basis @ η`` balances the same
        load.
    unresisted : ndarray, shape (d,)
        Part of ``f_T`` that no contact forces can produce (non-zero only for an
        unstable grasp): its projection on the unstable object twists.
    constraint_forces : ndarray, shape (k,)
        The multipliers ``f_C`` of every constraint row.
    decisions : tuple of RankDecision
        Every rank decision behind these forces, each with its tolerance and
        margin: the rank of ``J_Cp`` (its pseudo-inverse and null spaces), the rank of
        the object motion with every actuator locked (which part of ``f_T`` is
        ``unresisted``), and the rank of the internal forces (``internal_basis``).
    """

    f_T: FloatArray
    components: FloatArray
    wrenches: FloatArray
    tau: FloatArray
    internal_basis: FloatArray
    unresisted: FloatArray
    constraint_forces: FloatArray
    decisions: tuple[RankDecision, ...] = ()

    @property
    def decision(self) -> RankDecision | None:
        """The closest of :attr:`decisions` (smallest margin), ``None`` if there are none."""
        return min(self.decisions, key=lambda d: float(d.margin)) if self.decisions else None


#: The statics of contacts of any system.
ContactForces = GraspStatics


@dataclass(frozen=True, eq=False)
class FrictionFeasibility:
    """Can internal forces keep every contact strictly inside its friction cone?

    The problem solved is ``max s`` over internal forces ``η`` such that, with
    ``λ = λ_load + N η``, every unilateral contact has ``cone_margin >= s`` and
    ``f_n <= max_normal_force``. ``margin`` is the attained exact margin.

    Attributes
    ----------
    feasible : bool
        ``margin > 0`` (and the load is resisted).
    margin : float
        Exact cone margin (newtons; :func:`manipulability.contacts.cone_margin`) of the
        returned forces: a certified lower bound of the optimum.
    upper_bound : float
        Upper bound of the optimum (from the circumscribed linearisation or the
        cutting planes); the optimum lies in ``[margin, upper_bound]``.
    components : ndarray, shape (n_w,)
        The contact-force components achieving ``margin``.
    contact_margins : ndarray, shape (n_contacts,)
        Exact margin per contact (``inf`` for bilateral ones).
    internal : ndarray, shape (h,)
        The internal-force coordinates ``η`` (in ``GraspStatics.internal_basis``).
    method : str
        ``"lp"`` or ``"socp"``, with the solver details.
    decisions : tuple of RankDecision
        The rank decisions behind the verdict, with their tolerances and margins: those
        of the statics (:attr:`GraspStatics.decisions`), then :attr:`load_decision`.
    """

    feasible: bool
    margin: float
    upper_bound: float
    components: FloatArray
    contact_margins: FloatArray
    internal: FloatArray
    method: str
    decisions: tuple[RankDecision, ...] = ()

    @property
    def load_decision(self) -> RankDecision | None:
        """Whether the load can be resisted: the rank (0 or 1) of the part of ``f_T`` that
        no contact forces produce, relative to ``|f_T|``; rank 1 means it cannot."""
        return self.decisions[-1] if self.decisions else None


# --------------------------------------------------------------- system → grasp form


@dataclass(frozen=True, eq=False)
class _Form:
    """What the III-D analyses need from a system, in one place.

    ``λ = wrench_map @ f_C + load_map @ f_T`` gives the contact-force components from
    the constraint multipliers and the object load."""

    J_C: FloatArray
    active: NDArray[np.bool_]
    T_o: FloatArray
    wrench_map: FloatArray
    load_map: FloatArray
    wrench_axes: FloatArray  # (D, n_w): components → contact wrenches
    models: tuple[ContactModel, ...]
    names: tuple[str, ...]
    wrench_columns: tuple[slice, ...]

    @property
    def d(self) -> int:
        return int(self.T_o.shape[0])

    @property
    def labels(self) -> tuple[str, ...]:
        return PLANAR_COMPONENTS if self.d == 3 else (
            SPATIAL_COMPONENTS if self.d == 6 else tuple(f"o{i + 1}" for i in range(self.d)))

    def component_labels(self) -> tuple[str, ...]:
        return tuple(f"{n}.{lab}" for n, m in zip(self.names, self.models, strict=True)
                     for lab in m.wrench_labels)


def _parts(system: Any) -> dict[str, Any]:
    """The blocks of a :class:`System` of one configuration."""
    if isinstance(system, System):
        if system.batch_shape:
            raise InputError(f"the grasp analyses work on one configuration; this system has "
                             f"batch shape {system.batch_shape}: index it first")
        return {"J_C": np.asarray(system.J_C), "active": np.asarray(system.active),
                "row_blocks": dict(system.row_blocks),
                "contact_rows": system.rows_of("contact"),
                "column_blocks": dict(system.column_blocks),
                "q": system.q, "mechanism": system.mechanism, "extras": dict(system.extras),
                "labels": system.joint_labels}
    raise InputError(f"expected a System; got {type(system).__name__}")


def _object_map(p: Mapping[str, Any], obj: Any) -> FloatArray:
    jc = p["J_C"]
    n = jc.shape[1]
    if obj is None:
        if "object_jacobian" in p["extras"]:
            return np.asarray(p["extras"]["object_jacobian"], dtype=float)
        raise InputError("say which column block is the held object's twist (object='name' of "
                         "its floating or planar joint) or give its twist Jacobian (object="
                         "array of shape (d, n)); this system carries no "
                         "extras['object_jacobian']")
    if isinstance(obj, str):
        cols = p["column_blocks"]
        if obj not in cols:
            raise InputError(f"unknown column block {obj!r}; expected one of: "
                             f"{', '.join(cols)}")
        sl = cols[obj]
        d = sl.stop - sl.start
        if np.any(p["active"][sl]):
            raise InputError(f"column block {obj!r} has active rates; the held object's "
                             "joint must be passive")
        if d not in (3, 6):
            raise InputError(f"column block {obj!r} has {d} rates; the object's twist needs 6 "
                             "(a floating joint) or 3 (a planar joint)")
        t = np.zeros((d, n))
        t[:, sl] = np.eye(d)
        return t
    t = np.asarray(obj, dtype=float)
    if t.ndim != 2 or t.shape[1] != n or not np.all(np.isfinite(t)):
        raise InputError(f"object as a twist Jacobian must be a finite array of shape (d, {n}); "
                         f"got shape {t.shape}")
    return t


def _contact_list(p: Mapping[str, Any], contacts: Any) -> list[tuple[str, ContactModel, Any]]:
    if contacts is None:
        mech = p["mechanism"]
        if mech is not None and getattr(mech, "contacts", None):
            contacts = mech.contacts
        else:
            raise InputError("say which row blocks are contacts: contacts= the mechanism's "
                             "contacts (objects with .name and .model) or a mapping of row-block "
                             "names to contact models")
    out: list[tuple[str, ContactModel, Any]] = []
    items = contacts.items() if isinstance(contacts, Mapping) else (
        (getattr(c, "name", None), c) for c in contacts)
    for name, c in items:
        model = c if isinstance(c, ContactModel) else getattr(c, "model", None)
        if not isinstance(name, str) or not isinstance(model, ContactModel):
            raise InputError(f"contacts: expected contact objects with .name and .model or a "
                             f"mapping of names to ContactModel; got {c!r}")
        out.append((name, model, None if isinstance(c, ContactModel) else c))
    if not out:
        raise InputError("contacts: at least one contact is needed")
    return out


def _frame_change(contact: Any, q: Any, cols: slice | None, planar: bool) -> FloatArray:
    """Rotation (twist/wrench coordinates) from the child-side contact frame, in which
    the general builder's contact rows are written, to the parent-side contact frame of
    the contact model; identity at zero contact coordinates."""
    d = 3 if planar else 6
    basis = getattr(contact, "basis", None)
    if basis is None or q is None or cols is None or cols.stop == cols.start:
        return np.eye(d)
    w = np.asarray(q, dtype=float)[cols]
    rot = np.asarray(exp_twist(np.asarray(basis, dtype=float) @ w))[:3, :3]
    out = np.eye(d)
    if planar:
        out[1:, 1:] = rot[:2, :2]
    else:
        out[:3, :3] = rot
        out[3:, 3:] = rot
    return out


def _form(system: Any, obj: Any = None, contacts: Any = None) -> _Form:
    if isinstance(system, _Form):
        return system
    p = _parts(system)
    jc = p["J_C"]
    t_o = _object_map(p, obj)
    ex = p["extras"]
    if contacts is None and "contact_wrench_map" in ex:
        # a builder that knows its contact wrenches (the dedicated grasp builder)
        models = tuple(ex["contact_models"])
        names = tuple(ex.get("contact_names", tuple(f"c{j}" for j in range(len(models)))))
        wc = _offsets([m.n_wrenches for m in models])
        return _Form(jc, p["active"], t_o, np.asarray(ex["contact_wrench_map"], dtype=float),
                     np.asarray(ex["contact_load_map"], dtype=float),
                     np.asarray(ex["B"], dtype=float), models, names, wc)
    models, names, lc, wc = _wrench_map(p, contacts)
    d = 3 if models[0].planar else 6
    axes = np.zeros((d * len(models), lc.shape[0]))
    for j, model in enumerate(models):
        axes[j * d:(j + 1) * d, wc[j]] = model.wrench_basis
    return _Form(jc, p["active"], t_o, lc, np.zeros((lc.shape[0], t_o.shape[0])), axes,
                 models, names, wc)


def _wrench_map(p: Mapping[str, Any], contacts: Any
                ) -> tuple[tuple[ContactModel, ...], tuple[str, ...], FloatArray,
                           tuple[slice, ...]]:
    clist = _contact_list(p, contacts)
    rows = p["row_blocks"]
    planar = {m.planar for _, m, _ in clist}
    if len(planar) != 1:
        raise InputError("contacts: all contact models must be planar or all spatial")
    is_planar = planar.pop()
    d = 3 if is_planar else 6
    nw = [m.n_wrenches for _, m, _ in clist]
    wc = _offsets(nw)
    lc = np.zeros((sum(nw), p["J_C"].shape[0]))
    own = {getattr(c, "name", None): c for c in getattr(p["mechanism"], "contacts", ()) or ()}
    for j, (name, model, c) in enumerate(clist):
        if c is None and name in own and own[name].model == model:
            c = own[name]       # a bare model of the mechanism's own contact: its frames
        if name not in rows:
            raise InputError(f"contact {name!r} has no row block; the system's row blocks "
                             f"are: {', '.join(rows) or '(none)'}")
        sl = rows[name]
        if sl.stop - sl.start != d:
            raise InputError(f"row block {name!r} has {sl.stop - sl.start} rows; a "
                             f"{model.kind.value} contact needs {d}")
        rot = _frame_change(c, p["q"], p["column_blocks"].get(name), is_planar)
        # λ = -Bᵀ R f_C[rows]: the parent's wrench on the child, parent-side axes
        lc[wc[j], sl] = -(model.wrench_basis.T @ rot)
    return tuple(m for _, m, _ in clist), tuple(n for n, _, _ in clist), lc, wc


def contact_wrench_map(system: System, contacts: Any = None
                       ) -> tuple[tuple[str, ...], tuple[ContactModel, ...], FloatArray,
                                  tuple[slice, ...]]:
    """The map from a system's constraint forces to its contact wrenches.

    ``λ = L f_C``: the wrench components of each contact (the wrench its parent exerts
    on its child, in the parent-side contact frame, normal compressive positive), from
    the constraint forces ``f_C`` of the system's rows (eqs. 13–16). Where the contact
    coordinates are not zero the general builder's rows are in the child-side frame;
    ``L`` rotates them back.

    Parameters
    ----------
    system : System
        One configuration.
    contacts : optional
        The contacts (objects with ``.name`` and ``.model``, or a mapping of row-block
        names to :class:`~manipulability.contacts.ContactModel`); default the system's
        mechanism's contacts.

    Returns
    -------
    names : tuple of str
    models : tuple of ContactModel
    L : ndarray, shape (n_w, k)
    columns : tuple of slice
        The components of each contact in ``λ``.
    """
    models, names, lc, wc = _wrench_map(_parts(system), contacts)
    return names, models, _ro(lc), wc


def _offsets(sizes: Sequence[int]) -> tuple[slice, ...]:
    off = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return tuple(slice(int(off[i]), int(off[i + 1])) for i in range(len(sizes)))


def _spectral(a: FloatArray) -> float:
    return float(np.linalg.norm(a, 2)) if a.size else 0.0


def _passive_null(f: _Form, rtol: float) -> tuple[FloatArray, FloatArray, RankDecision]:
    """``N(J_Cp)`` (columns, passive coordinates) and ``N(J_Cpᵀ)`` (columns)."""
    jcp = f.J_C[:, ~f.active]
    k, n_p = jcp.shape
    scale = _spectral(f.J_C)
    if n_p == 0 or k == 0:
        dec = decide_rank("rank of J_Cp", np.zeros(0), rtol, np.asarray(scale))
        return np.eye(n_p), np.eye(k), dec
    u, s, vh = svd(jcp)
    dec = decide_rank("rank of J_Cp", s, rtol, np.asarray(scale))
    r = int(dec.rank)
    return np.ascontiguousarray(vh[r:].T), np.ascontiguousarray(u[:, r:]), dec


# ------------------------------------------------------------------- III-D checks


def grasp_stability(system: Any, *, object: Any = None, contacts: Any = None,
                    rtol: float = DEFAULT_RTOL) -> GraspCheck:
    """Grasp stability: no object motion with every active joint locked (III-D).

    Parameters
    ----------
    system : System
        One configuration.
    object : str or array_like, shape (d, n), optional, keyword-only
        The held object's twist: a passive column block (its floating or planar
        joint) or its twist Jacobian; default ``system.extras["object_jacobian"]``.
    contacts : optional, keyword-only
        Not needed for this check (accepted for a uniform call).
    rtol : float, keyword-only

    Returns
    -------
    GraspCheck
        ``directions``: orthonormal basis of ``T_op N(J_Cp)``, the object twists
        possible with the actuators locked (the paper's ``N(H̃ᵀ A)``).
    """
    del contacts
    f = _form_motion(system, object)
    ntp, _, dec_p = _passive_null(f, rtol)
    top = f.T_o[:, ~f.active]
    g = top @ ntp
    u, s, _ = svd(g) if g.size else (np.eye(f.d), np.zeros(0), None)
    dec = decide_rank("rank of the object motion with every actuator locked", s, rtol,
                      np.asarray(_spectral(top)))
    r = int(dec.rank)
    dirs = np.ascontiguousarray(u[:, :r])
    ok = r == 0
    msg = ("stable: no object motion with every active joint locked" if ok else
           f"unstable: {r} object twist direction(s) possible with every active joint locked "
           "(columns of directions)")
    return _check(ok, dirs, msg, (dec_p, dec), f.labels)


def _check(ok: bool, dirs: FloatArray, msg: str, decisions: tuple[RankDecision, ...],
           labels: tuple[str, ...]) -> GraspCheck:
    closest = min(decisions, key=lambda d: float(d.margin))
    return GraspCheck(ok, _ro(dirs), _ro(decisions[-1].singular_values), msg, closest, labels,
                      decisions)


def grasp_manipulability(system: Any, *, object: Any = None, contacts: Any = None,
                         rtol: float = DEFAULT_RTOL) -> GraspCheck:
    """Grasp manipulability: every object twist is produced by a feasible motion (III-D).

    The projection of ``N(J_C)`` on the object twist, ``T_o N(J_C)``, must be onto
    (for the grasp builder this is ``R(H̃ᵀ J) ⊇ R(H̃ᵀ A)``). Parameters as
    :func:`grasp_stability`.

    Returns
    -------
    GraspCheck
        ``directions``: orthonormal basis of the object twists that no feasible
        motion produces (the orthogonal complement of ``T_o N(J_C)``).
    """
    del contacts
    f = _form_motion(system, object)
    jc = f.J_C
    n = jc.shape[1]
    if jc.shape[0]:
        _, sc, vhc = svd(jc)
        dec_c = decide_rank("rank of J_C", sc, rtol)
        nc = vhc[int(dec_c.rank):].T
    else:
        dec_c = decide_rank("rank of J_C", np.zeros(0), rtol, np.asarray(0.0))
        nc = np.eye(n)
    g = f.T_o @ nc
    u, s, _ = svd(g) if g.size else (np.eye(f.d), np.zeros(0), None)
    dec = decide_rank("rank of the object twists of feasible motions", s, rtol,
                      np.asarray(_spectral(f.T_o)))
    r = int(dec.rank)
    dirs = np.ascontiguousarray(u[:, r:])
    ok = r == f.d
    msg = ("manipulable: every object twist is produced by some feasible motion" if ok else
           f"unmanipulable: {f.d - r} object twist direction(s) cannot be produced by any "
           "feasible motion (columns of directions)")
    return _check(ok, dirs, msg, (dec_c, dec), f.labels)


def _form_motion(system: Any, obj: Any) -> _Form:
    """A form without contacts (the motion checks need none)."""
    if isinstance(system, _Form):
        return system
    p = _parts(system)
    t_o = _object_map(p, obj)
    z = np.zeros((0, p["J_C"].shape[0]))
    return _Form(p["J_C"], p["active"], t_o, z, np.zeros((0, t_o.shape[0])), np.zeros((0, 0)),
                 (), (), ())


# ---------------------------------------------------------------------- statics


def grasp_statics(system: Any, f_T: ArrayLike | None = None, *, object: Any = None,
                  contacts: Any = None, rtol: float = DEFAULT_RTOL) -> GraspStatics:
    """Contact forces balancing a load on the object (eqs. 12–18).

    Solves ``J_Cpᵀ f_C = -T_opᵀ f_T`` (passive joints in equilibrium) for the
    minimum-norm multipliers, drops the part of ``f_T`` that no constraint force
    resists, and reads the contact forces off the contact rows.

    Parameters
    ----------
    system : System
        One configuration.
    f_T : array_like, shape (d,), optional
        Wrench ``[τ; f]`` (planar ``[τ, f_x, f_y]``) the fingers exert on the object
        at its reference point, in the axes of its twist (default zero: internal
        forces only).
    object, contacts : keyword-only
        See the module docstring.
    rtol : float, keyword-only

    Returns
    -------
    GraspStatics
    """
    f = _form(system, object, contacts)
    d = f.d
    ft = np.zeros(d) if f_T is None else check_vector(f_T, "f_T", size=d, single=True)
    stab = grasp_stability(f, rtol=rtol)
    un = stab.directions
    unres = un @ (un.T @ ft)
    ft_res = ft - unres
    jcp = f.J_C[:, ~f.active]
    jca = f.J_C[:, f.active]
    top, toa = f.T_o[:, ~f.active], f.T_o[:, f.active]
    _, nfp, dec_p = _passive_null(f, rtol)
    if jcp.size:
        u, s, vh = svd(jcp.T)
        f_c = masked_pinv(u, s, vh, dec_p.rank) @ (-(top.T @ ft_res))
    else:
        f_c = np.zeros(f.J_C.shape[0])
    lam = f.wrench_map @ f_c + f.load_map @ ft_res
    tau = jca.T @ f_c + toa.T @ ft_res
    basis, dec_i = _orth(f.wrench_map @ nfp, rtol, "rank of the internal contact forces")
    return GraspStatics(_ro(ft), _ro(lam), _ro(f.wrench_axes @ lam), _ro(tau), _ro(basis),
                        _ro(unres), _ro(f_c), (*stab.decisions, dec_i))


#: Another name of :func:`grasp_statics`: the contact forces of any system.
contact_forces = grasp_statics


def _orth(a: FloatArray, rtol: float, name: str) -> tuple[FloatArray, RankDecision]:
    """Orthonormal basis of the range of ``a`` and the rank decision behind it."""
    if a.size == 0:
        return np.zeros((a.shape[0], 0)), decide_rank(name, np.zeros(0), rtol, np.asarray(0.0))
    u, s, _ = svd(a)
    dec = decide_rank(name, s, rtol)
    return np.ascontiguousarray(u[:, :int(dec.rank)]), dec


def internal_forces(system: Any, *, object: Any = None, contacts: Any = None,
                    rtol: float = DEFAULT_RTOL) -> FloatArray:
    """Orthonormal basis ``(n_w, h)`` of the internal (squeeze) contact forces, in
    contact-component coordinates (``GraspStatics.internal_basis``)."""
    return grasp_statics(system, object=object, contacts=contacts, rtol=rtol).internal_basis


def squeeze_ellipsoid(system: Any, *, object: Any = None, contacts: Any = None,
                      rtol: float = DEFAULT_RTOL) -> Ellipsoid:
    """Internal contact forces produced by unit active torques with no load on the object.

    ``{λ = L f_C : f_C ∈ N(J_Cpᵀ), ‖J_Caᵀ f_C‖ ≤ 1}`` in contact-component
    coordinates (``L`` reads the contact forces off the multipliers). Internal forces
    that need no torque at all (squeezing along a locked direction) are infinite
    axes; directions outside the internal forces have length 0.

    Notes
    -----
    This fixes the object load at zero, and equals the core's
    ``internal_force_ellipsoid(J_C, J_T, active, task="unloaded")`` mapped from
    constraint forces to contact components where that map is an isometry (a grasp
    whose only constraints are its contacts). The paper's eq. (30) read with ``T``
    and ``C`` exchanged (``task="held"``, the core's default) instead holds the
    object still and lets it react, so part of the torque goes into the reaction and
    the lengths are larger.
    """
    f = _form(system, object, contacts)
    _, nfp, _ = _passive_null(f, rtol)
    labels = f.component_labels()
    nw = f.wrench_map.shape[0]
    gen = f.wrench_map @ nfp  # λ per internal-force coordinate
    if nfp.shape[1] == 0:
        return Ellipsoid.from_generators(np.zeros((nw, 1)), kind="internal_force",
                                         labels=labels, rtol=rtol)
    tmat = f.J_C[:, f.active].T @ nfp  # τ per internal-force coordinate
    if tmat.shape[0] == 0:
        return Ellipsoid.from_generators(np.zeros((nw, 1)), gen, kind="internal_force",
                                         labels=labels, rtol=rtol)
    _, s, vh = svd(tmat)
    scale = np.asarray(_spectral(f.J_C[:, f.active]))
    r = int(decide_rank("rank of J_Caᵀ on N(J_Cpᵀ)", s, rtol, scale).rank)
    finite = gen @ (vh[:r].T @ np.diag(1.0 / s[:r]))
    infinite = gen @ vh[r:].T
    return Ellipsoid.from_generators(
        finite if r else np.zeros((nw, 1)), infinite if infinite.shape[1] else None,
        kind="internal_force", labels=labels, rtol=rtol)


# --------------------------------------------------------------------- friction


def friction_feasibility(system: Any, f_T: ArrayLike | None = None, *, object: Any = None,
                         contacts: Any = None, max_normal_force: float = 1.0,
                         normalization: str = "max_normal", method: str = "lp",
                         facets: int = 8, tol: float = 1e-6, max_iter: int = 100,
                         rtol: float = DEFAULT_RTOL) -> FrictionFeasibility:
    """Whether internal forces can keep every contact strictly inside its cone.

    Maximises the smallest cone margin ``s`` (newtons;
    :func:`manipulability.contacts.cone_margin`) over the internal forces, with
    the load ``f_T`` balanced and the normal forces normalised (the margin
    scales with the normalisation; with ``f_T = 0`` its sign does not).

    Parameters
    ----------
    system : System
        One configuration.
    f_T : array_like, shape (d,), optional
        Wrench the fingers exert on the object (default zero); see
        :func:`grasp_statics`.
    object, contacts : keyword-only
        See the module docstring.
    max_normal_force : float, keyword-only
        ``F`` of the normalisation.
    normalization : {"max_normal", "total_normal"}, keyword-only
        ``"max_normal"`` (default): every unilateral normal force ``f_n <= F`` (a
        grip-force limit). Without load the optimum is then never below 0 (zero
        force has margin 0), so an infeasible grasp reports ``margin = 0``.
        ``"total_normal"``: the unilateral normal forces sum to exactly ``F``; the
        margin is then negative when no squeeze works, showing by how much.
    method : {"lp", "socp"}, keyword-only
        ``"lp"``: one linear programme (scipy ``linprog``, HiGHS) over the
        *inscribed* friction pyramid with ``facets`` faces (conservative: its
        solution is inside the exact cones) plus one over the circumscribed pyramid
        for the upper bound. ``"socp"``: the exact second-order cones, solved by
        Kelley cutting planes on LPs until the certified gap
        ``upper_bound - margin`` is below ``tol * max_normal_force`` (or
        ``max_iter`` LPs). Planar and frictionless cones are polyhedral and exact
        in both.
    facets : int, keyword-only
        Faces of the pyramids (``"lp"``) or of the first outer approximation
        (``"socp"``).
    tol : float, keyword-only
        Relative gap for ``"socp"``. The LP solver's own tolerances (about 1e-7)
        limit what is reachable: gaps much below 1e-7 stall.
    max_iter : int, keyword-only
    rtol : float, keyword-only
        Rank tolerance of the statics and of the decision whether the load can be
        resisted at all (its unresisted part against ``|f_T|``; reported as
        :attr:`FrictionFeasibility.load_decision`).

    Raises
    ------
    InputError
        A frictional contact without ``mu``, non-positive ``max_normal_force``,
        unknown method.
    ConvergenceError
        The LP solver failed for a reason other than infeasibility (the message
        gives its status).
    """
    if method not in ("lp", "socp"):
        raise InputError(f"unknown method {method!r}; expected one of: lp, socp")
    if normalization not in ("max_normal", "total_normal"):
        raise InputError(f"unknown normalization {normalization!r}; expected one of: "
                         "max_normal, total_normal")
    fmax = check_positive(max_normal_force, "max_normal_force")
    tol = check_positive(tol, "tol")
    max_iter = int(check_positive(max_iter, "max_iter", integer=True))
    facets = int(check_positive(facets, "facets", integer=True))
    form = _form(system, object, contacts)
    st = grasp_statics(form, f_T, rtol=rtol)
    models = form.models
    wcols = form.wrench_columns
    nc = len(models)
    lam0 = np.asarray(st.components)
    nb = np.asarray(st.internal_basis)
    h = nb.shape[1]
    # the part of the load that no contact forces produce, against the load itself
    dec_load = decide_rank("rank of the unresisted load", np.array([np.linalg.norm(st.unresisted)]),
                           rtol, np.asarray(np.linalg.norm(st.f_T)))
    decisions = (*st.decisions, dec_load)

    def result(feasible: bool, margin: float, upper: float, lam: FloatArray,
               per: FloatArray, eta: FloatArray, method_text: str) -> FrictionFeasibility:
        return FrictionFeasibility(feasible, margin, upper, _ro(lam), _ro(per), _ro(eta),
                                   method_text, decisions)

    if int(dec_load.rank):
        return result(False, -np.inf, -np.inf, lam0, np.full(nc, -np.inf), np.zeros(h),
                      f"{method}: the load cannot be resisted ({dec_load.describe()})")
    uni = [j for j, m in enumerate(models) if m.unilateral]
    for j in uni:
        linearized_cone(models[j], facets=3)  # raises without mu
    if not uni:
        return result(True, np.inf, np.inf, lam0, np.full(nc, np.inf), np.zeros(h),
                      f"{method}: every contact is bilateral")

    def rows_for(inscribed: bool) -> list[tuple[int, FloatArray, float]]:
        out: list[tuple[int, FloatArray, float]] = []
        for j in uni:
            g, c = linearized_cone(models[j], facets=facets, inscribed=inscribed)
            out.extend((j, gi, float(ci)) for gi, ci in zip(g, c, strict=True))
        return out

    def solve(rows: list[tuple[int, FloatArray, float]]) -> tuple[float, FloatArray]:
        # variables x = [η (h), s]; maximise s
        a_ub, b_ub = [], []
        for j, g, c in rows:
            sl = wcols[j]
            # g·(λ0 + N η) >= c s   ->   -g N η + c s <= g λ0
            a_ub.append(np.concatenate([-(g @ nb[sl]), [c]]))
            b_ub.append(float(g @ lam0[sl]))
        a_eq = np.zeros((1, h + 1))
        b_eq = fmax
        for j in uni:
            sl = wcols[j]
            idx = models[j].normal_index
            if idx is None:  # pragma: no cover - unilateral models have a normal force
                raise InputError(f"contact {form.names[j]!r}: a unilateral model needs f_n")
            if normalization == "max_normal":
                a_ub.append(np.concatenate([nb[sl][idx], [0.0]]))
                b_ub.append(fmax - float(lam0[sl][idx]))
            else:
                a_eq[0, :h] += nb[sl][idx]
                b_eq -= float(lam0[sl][idx])
        cost = np.zeros(h + 1)
        cost[-1] = -1.0
        eq = {} if normalization == "max_normal" else {"A_eq": a_eq, "b_eq": [b_eq]}
        res = linprog(cost, A_ub=np.array(a_ub), b_ub=np.array(b_ub),
                      bounds=[(None, None)] * (h + 1), method="highs", **eq)
        if res.status == 2:  # infeasible: some normal force must exceed the bound
            return -np.inf, np.zeros(h)
        if res.status != 0:
            raise ConvergenceError(f"friction LP failed (HiGHS status {res.status}): "
                                   f"{res.message}")
        return float(-res.fun), np.asarray(res.x[:h])

    def exact(eta: FloatArray) -> tuple[float, FloatArray, FloatArray]:
        lam = lam0 + nb @ eta
        per = np.array([float(cone_margin(m, lam[wcols[j]])) for j, m in enumerate(models)])
        return float(np.min(per)), per, lam

    if method == "lp":
        inner, eta = solve(rows_for(True))
        upper, _ = solve(rows_for(False))
        if not np.isfinite(inner):  # no internal forces keep every f_n within F
            return result(False, -np.inf, upper, lam0, np.full(nc, -np.inf), np.zeros(h),
                          "lp: no forces within the normal-force bound")
        marg, per, lam = exact(eta)
        desc = f"lp: inscribed/circumscribed {facets}-facet pyramids, scipy linprog (HiGHS)"
        return result(bool(marg > 0.0), marg, upper, lam, per, eta, desc)
    rows = rows_for(False)
    best: tuple[float, FloatArray, FloatArray, FloatArray] | None = None
    upper = np.inf
    n_lp = 0
    for _ in range(max_iter):
        upper, eta = solve(rows)
        n_lp += 1
        if not np.isfinite(upper):
            break
        marg, per, lam = exact(eta)
        if best is None or marg > best[0]:
            best = (marg, per, lam, eta)
        if upper - best[0] <= tol * fmax:
            break
        s_target = upper
        for j in uni:
            mdl = models[j]
            if mdl.kind not in (ContactType.POINT_WITH_FRICTION, ContactType.SOFT_FINGER):
                continue
            lj = lam[wcols[j]]
            lab = mdl.wrench_labels
            ft = np.array([lj[lab.index("f_t1")], lj[lab.index("f_t2")]])
            nrm = float(np.linalg.norm(ft))
            mu = float(mdl.mu or 0.0)
            if mu * lj[lab.index("f_n")] - nrm < s_target - 1e-15 and nrm > 0.0:
                g = np.zeros(len(lab))
                g[lab.index("f_n")] = mu
                g[lab.index("f_t1")], g[lab.index("f_t2")] = -ft / nrm
                rows.append((j, g, 1.0))
    if best is None:
        return result(False, -np.inf, upper, lam0, np.full(nc, -np.inf), np.zeros(h),
                      "socp: no forces within the bounds")
    marg, per, lam, eta = best
    desc = f"socp: Kelley cutting planes on scipy linprog (HiGHS), {n_lp} LPs"
    return result(bool(marg > 0.0), marg, upper, lam, per, eta, desc)


# ------------------------------------------------------------------------ helpers


def object_jacobian(mechanism: Any, q: ArrayLike, body: str, *,
                    point: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
    """Twist Jacobian of a multibody mechanism's body, for ``object=``.

    Parameters
    ----------
    mechanism : Mechanism
        Needs ``.body_jacobian(q, body, point=...)`` and ``.planar``.
    q : array_like, shape (n,)
    body : str
        The held object (or a walking robot's trunk).
    point : array_like, shape (3,), keyword-only
        Reference point of the twist, in the body's frame (default its origin).

    Returns
    -------
    ndarray, shape (6, n) or (3, n)
        ``[ω; v]`` in world axes with ``v`` at ``point`` (planar ``[wz, vx, vy]``).
    """
    jac = np.asarray(mechanism.body_jacobian(q, body, point=point), dtype=float)
    return jac[[2, 3, 4]] if getattr(mechanism, "planar", False) else jac
