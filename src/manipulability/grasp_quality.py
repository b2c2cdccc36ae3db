"""Grasp quality: the grasp wrench space, the Ferrari–Canny ε and its torque-limited
version through the fingers' kinematics.

A grasp is described here by its contacts only, each as a :class:`GraspContact`: the
contact model (friction cone) and two matrices giving, per unit contact-force
component ``λ`` (in the contact frame, normal force compressive positive),

* ``W`` — the wrench the contact exerts on the object, and
* ``T`` — the actuator torques that produce it (``τ = Jᵀ f``, through the finger's
  kinematics).

:func:`grasp_contacts` builds them from a dedicated
:class:`~manipulability.mechanisms.grasp.Grasp` (``W = Aᵀ B``, ``T = Jᵀ B``; wrenches at
the task point) or from a general-builder :class:`~manipulability.system.System`
(contact row blocks of kind ``"contact"`` with the mechanism's contact models;
wrenches in the coordinates of the object's joint rates — for a floating or planar
object joint, ``[torque about the object frame's origin; force]`` in world axes).

* :func:`grasp_wrench_space` — the classical GWS: the convex hull of the primitive
  wrenches of every contact with unit normal force on the edges of its linearised
  friction cone (the "L1" space: total normal force at most 1), or their Minkowski
  sum (the "L∞" space: each normal force at most 1).
* :func:`ferrari_canny` — ε, the radius of the largest origin-centred ball in the
  L1 GWS: the smallest wrench, over all directions, that the grasp resists with unit
  total normal force (0 when the grasp cannot resist some direction).
* :func:`torque_limited_wrench_space` and :func:`torque_limited_epsilon` — the
  wrenches the contacts can exert with every finger actuator within its torque
  limit (and every contact force in its cone): the force polytope of the grasp
  through its finger kinematics.

Bilateral contact components (rigid, pivot, custom) have no normal force to bound;
in the GWS each such component is taken within ``[-1, 1]``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import readonly
from .contacts import ContactModel, ContactType, linearized_cone
from .errors import InputError
from .linalg import null_space
from .polytope import Polytope, _limits, contact_models, polyhedron_image

FloatArray = NDArray[np.float64]

__all__ = [
    "GraspContact",
    "ferrari_canny",
    "grasp_contacts",
    "grasp_wrench_space",
    "primitive_forces",
    "torque_limited_epsilon",
    "torque_limited_wrench_space",
]


@dataclass(frozen=True, eq=False)
class GraspContact:
    """One contact of a grasp, as the grasp-quality functions see it.

    Attributes
    ----------
    name : str
    model : ContactModel
    W : ndarray, shape (d, w)
        Wrench on the object per unit contact-force component (``w = model.n_wrenches``).
    T : ndarray, shape (n_a, w)
        Actuator torques per unit contact-force component.
    E : ndarray, shape (e, w)
        Generalized forces on passive finger joints per unit component (must balance
        to zero; empty for fully actuated fingers).
    """

    name: str
    model: ContactModel
    W: FloatArray
    T: FloatArray
    E: FloatArray


def _object_columns(system: Any, object_columns: str | slice | None) -> slice:
    if isinstance(object_columns, slice):
        return object_columns
    if isinstance(object_columns, str):
        if object_columns not in system.column_blocks:
            raise InputError(f"unknown column block {object_columns!r}; expected one of: "
                             f"{', '.join(system.column_blocks)}")
        return system.column_blocks[object_columns]
    mech = system.mechanism
    task = getattr(mech, "task", None)
    for j in getattr(mech, "joints", ()) or ():
        if task is not None and j.child == task.body and j.name in system.column_blocks:
            return system.column_blocks[j.name]
    raise InputError("cannot tell the object's columns: pass object_columns= (a column block "
                     "name or a slice)")


def grasp_contacts(grasp: Any, contacts: Mapping[str, ContactModel] | None = None, *,
                   object_columns: str | slice | None = None) -> tuple[GraspContact, ...]:
    """The contacts of a grasp with their wrench and torque maps.

    Parameters
    ----------
    grasp : Grasp or System
        A dedicated :class:`~manipulability.mechanisms.grasp.Grasp`, or a
        general-builder System with contact row blocks.
    contacts : mapping of str to ContactModel, optional
        System only: the contact row blocks and their models (default
        :func:`manipulability.polytope.contact_models`).
    object_columns : str or slice, optional
        System only: the object's columns (default the joint whose child is the task
        body).

    Raises
    ------
    InputError
        A System without contact blocks, an unknown block, a batch.
    """
    from .system import System

    if isinstance(grasp, System):
        if grasp.batch_shape:
            raise InputError("grasp quality is defined per configuration; index the batch "
                             "first")
        cm = contact_models(grasp) if contacts is None else dict(contacts)
        if not cm:
            raise InputError(f"system {grasp.name!r} has no contact row blocks with contact "
                             "models")
        obj = _object_columns(grasp, object_columns)
        jc = np.asarray(grasp.J_C)
        cols = np.arange(grasp.n)
        is_obj = (cols >= obj.start) & (cols < obj.stop)
        contact_cols = np.zeros(grasp.n, dtype=bool)
        for sl in grasp.columns_of("contact").values():
            contact_cols[sl] = True
        passive_finger = ~grasp.active & ~is_obj & ~contact_cols
        out = []
        for name, model in cm.items():
            sl = grasp.row_blocks[name]
            wb = np.asarray(model.wrench_basis)
            if sl.stop - sl.start != model.dim:
                raise InputError(f"contact {name!r}: the row block has {sl.stop - sl.start} "
                                 f"rows but the model is {model.dim}-dimensional")
            block = jc[sl]
            # f_C (contact block) = -wb λ; generalized force on the object -J_Cᵀ f_C
            out.append(GraspContact(name, model, readonly(block[:, obj].T @ wb),
                                    readonly(-block[:, grasp.active].T @ wb),
                                    readonly(-block[:, passive_finger].T @ wb)))
        return tuple(out)
    from .mechanisms.grasp import Grasp

    if not isinstance(grasp, Grasp):
        raise InputError(f"expected a Grasp or a System; got {type(grasp).__name__}")
    mats = grasp
    if contacts is not None or object_columns is not None:
        raise InputError("contacts= and object_columns= apply to a System, not to a Grasp")
    out = []
    for j, c in enumerate(grasp.contacts):
        rows, wc = mats.contact_rows[j], mats.contact_wrench_columns[j]
        b = np.asarray(mats.B)[:, wc]
        out.append(GraspContact(c.name or f"c{j + 1}", c.model,
                                readonly(np.asarray(mats.A).T @ b),
                                readonly(np.asarray(mats.J).T @ b),
                                readonly(np.zeros((0, b.shape[1])))))
        del rows
    return tuple(out)


def primitive_forces(model: ContactModel, *, facets: int = 8) -> FloatArray:
    """Contact-force components ``λ`` with unit normal force on the edges of the
    linearised cone (inscribed pyramid, as :func:`~manipulability.contacts.linearized_cone`),
    shape (p, model.n_wrenches). Bilateral components: ``±1`` each."""
    w = model.n_wrenches
    lab = model.wrench_labels
    if not model.unilateral:
        return np.vstack([np.eye(w), -np.eye(w)]) if w else np.zeros((0, 0))
    linearized_cone(model, facets=facets)  # checks mu and facets
    base = np.zeros(w)
    base[lab.index("f_n")] = 1.0
    k = model.kind
    if k in (ContactType.FRICTIONLESS_POINT, ContactType.PLANAR_FRICTIONLESS_POINT):
        return base[None, :]
    mu = float(model.mu or 0.0)
    if k is ContactType.PLANAR_POINT_WITH_FRICTION:
        rows = []
        for s in (1.0, -1.0):
            r = base.copy()
            r[lab.index("f_t")] = s * mu
            rows.append(r)
        return np.array(rows)
    i1, i2 = lab.index("f_t1"), lab.index("f_t2")
    rows = []
    for j in range(int(facets)):
        ang = (2 * j + 1) * np.pi / facets
        r = base.copy()
        r[i1], r[i2] = mu * np.cos(ang), mu * np.sin(ang)
        rows.append(r)
    if k is ContactType.SOFT_FINGER:
        spin = float(model.torsional_mu or 0.0)
        out = []
        for r, s in product(rows, (1.0, -1.0)):
            r2 = r.copy()
            r2[lab.index("tau_n")] = s * spin
            out.append(r2)
        rows = out
    return np.array(rows)


def _contacts(grasp: Any, contacts: Any, object_columns: Any) -> tuple[GraspContact, ...]:
    if isinstance(contacts, Sequence) and contacts and isinstance(contacts[0], GraspContact):
        return tuple(contacts)
    return grasp_contacts(grasp, contacts, object_columns=object_columns)


def grasp_wrench_space(grasp: Any, contacts: Mapping[str, ContactModel] | None = None, *,
                       object_columns: str | slice | None = None, facets: int = 8,
                       norm: str = "L1") -> Polytope:
    """The grasp wrench space (contact kinematics only, no finger limits).

    Parameters
    ----------
    grasp : Grasp or System
    contacts, object_columns
        As for :func:`grasp_contacts`.
    facets : int, keyword-only
        Faces of each linearised spatial friction cone (default 8).
    norm : {"L1", "Linf"}, keyword-only
        ``"L1"`` (default): convex hull of the primitive wrenches (total normal force
        at most 1, Ferrari–Canny). ``"Linf"``: Minkowski sum of the per-contact hulls
        with the origin (each normal force at most 1).

    Returns
    -------
    Polytope
        In object-wrench coordinates (``kind="wrench"``).
    """
    cs = _contacts(grasp, contacts, object_columns)
    per = [primitive_forces(c.model, facets=facets) @ np.asarray(c.W).T for c in cs]
    if norm == "L1":
        pts = np.vstack(per)
    elif norm == "Linf":
        pts = np.zeros((1, per[0].shape[1]))
        for p in per:
            cand = np.vstack([np.zeros((1, p.shape[1])), p])
            pts = (pts[:, None, :] + cand[None, :, :]).reshape(-1, p.shape[1])
            pts = Polytope.from_vertices(pts).vertices
    else:
        raise InputError(f"unknown norm {norm!r}; expected one of: L1, Linf")
    return Polytope.from_vertices(pts, kind="wrench",
                                  notes=(f"grasp wrench space ({norm}), {len(cs)} contacts, "
                                         f"{facets}-sided cones",))


def ferrari_canny(grasp: Any, contacts: Mapping[str, ContactModel] | None = None, *,
                  object_columns: str | slice | None = None, facets: int = 8) -> float:
    """Ferrari–Canny ε: radius of the largest origin-centred ball in the L1 grasp wrench
    space (0 when some wrench direction cannot be resisted)."""
    return grasp_wrench_space(grasp, contacts, object_columns=object_columns,
                              facets=facets).inscribed_radius


def torque_limited_wrench_space(grasp: Any, contacts: Mapping[str, ContactModel] | None = None,
                                *, limits: ArrayLike | None = None,
                                lower: ArrayLike | None = None, upper: ArrayLike | None = None,
                                object_columns: str | slice | None = None, facets: int = 8,
                                rtol: float | None = None) -> Polytope:
    """Object wrenches the contacts exert with every contact force in its (linearised)
    cone and every finger actuator within its torque limit.

    ``{Σ W_c λ_c : G_c λ_c ≥ 0, lower ≤ Σ T_c λ_c ≤ upper, Σ E_c λ_c = 0}``, by the
    linear-programming projection of :func:`manipulability.polytope.polyhedron_image`.

    Parameters
    ----------
    limits : float or array_like, shape (n_a,), keyword-only
        Symmetric torque limits of the finger actuators (default 1).
    lower, upper : array_like, shape (n_a,), keyword-only
        Asymmetric limits instead.
    """
    cs = _contacts(grasp, contacts, object_columns)
    w_all = np.hstack([c.W for c in cs])
    t_all = np.hstack([c.T for c in cs])
    e_all = np.hstack([c.E for c in cs])
    lo, hi = _limits(limits, lower, upper, t_all.shape[0], "torque")
    g_blocks = []
    for c in cs:
        g, _ = linearized_cone(c.model, facets=facets)
        g_blocks.append(g)
    widths = [c.W.shape[1] for c in cs]
    g_all = np.zeros((sum(g.shape[0] for g in g_blocks), sum(widths)))
    r0 = c0 = 0
    for g, w in zip(g_blocks, widths, strict=True):
        g_all[r0:r0 + g.shape[0], c0:c0 + w] = g
        r0 += g.shape[0]
        c0 += w
    z = null_space(e_all) if e_all.shape[0] else np.eye(w_all.shape[1])
    return polyhedron_image(w_all @ z, t_all @ z, lower=lo, upper=hi, C=g_all @ z, rtol=rtol,
                            kind="wrench",
                            notes=(f"torque-limited grasp wrench space, {len(cs)} contacts, "
                                   f"{facets}-sided cones",))


def torque_limited_epsilon(grasp: Any, contacts: Mapping[str, ContactModel] | None = None, *,
                           limits: ArrayLike | None = None, lower: ArrayLike | None = None,
                           upper: ArrayLike | None = None,
                           object_columns: str | slice | None = None, facets: int = 8,
                           rtol: float | None = None) -> float:
    """The torque-limited ε: radius of the largest origin-centred ball of object
    wrenches the grasp exerts within the finger torque limits and the cones."""
    return torque_limited_wrench_space(grasp, contacts, limits=limits, lower=lower,
                                       upper=upper, object_columns=object_columns,
                                       facets=facets, rtol=rtol).inscribed_radius
