"""Multi-finger grasps and cooperating arms (paper Sections II-A-1, II-B, III-D, IV-A).

A user describes a grasp — fingers (serial chains at a configuration, or finger
Jacobians), contacts on them (point, normal, contact model from
:mod:`manipulability.contacts`), the object's task point and the task components that
matter — and :class:`Grasp` produces the paper's matrices:

* ``v⁺ = J θ̇_a`` (finger-body twists at the contact points, stacked),
  ``v⁻ = A v_T`` (object twists at the contact points, eq. 4), and
  ``v⁺ + Hᵀ W = v⁻`` (eq. 5), with ``W = θ̇_p`` the contact relative motions;
* ``J_C = Ã [J Hᵀ]`` (eq. 6) with ``Ã`` an orthonormal-row annihilator of ``A``
  (``Ã A = 0``), which always keeps the full twist information, and
* ``J_T = S A⁺ [J Hᵀ]`` (eq. 7), ``S`` selecting the task components. Because ``A``
  has full column rank, ``A⁺ A = I`` and on the constraint manifold this is exactly
  the selected components of the object twist at the task point. (Eq. 31 of the
  paper instead drops rows of ``A``, ``J`` and ``Hᵀ`` before the pseudo-inverse; that
  gives the centroid of the contact points' velocities, which differs from the task
  point's velocity whenever the object rotates — see :func:`planar_grasp_as_printed`.)

Joints are ordered ``[finger 0 joints, finger 1 joints, ..., contact 0 motions,
contact 1 motions, ...]``; the finger joints are active, the contact motions passive.

Sign conventions: the contact wrench ``f_i`` is the wrench the finger exerts on the
object at contact ``i`` (``τ = Jᵀ f``), its normal component is compressive
positive along the contact's inward normal (from the finger into the object), and
``f_T = Aᵀ f`` is the total wrench the fingers exert on the object at the task point
(eq. 17). To hold the object against an external wrench ``w`` (e.g. gravity), the
fingers must exert ``f_T = -w``.

Cooperating arms holding a payload rigidly (Fig. 1) are a grasp with ``rigid``
contacts (one per arm).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import block_diag
from scipy.optimize import linprog

from .._validation import check_matrix_stack, check_positive, check_vector
from .._validation import readonly_float as _ro
from ..contacts import (
    ContactModel,
    ContactType,
    cone_margin,
    contact_frame,
    contact_model,
    linearized_cone,
    world_bases,
)
from ..ellipsoid import Ellipsoid
from ..errors import InputError, ModelError
from ..linalg import DEFAULT_RTOL, decide_rank, null_space, svd
from ..spatial import planar_twist_transform, twist_transform

FloatArray = NDArray[np.float64]

__all__ = [
    "Contact",
    "Finger",
    "FrictionFeasibility",
    "Grasp",
    "GraspCheck",
    "GraspMatrices",
    "GraspStatics",
    "paper_two_finger_as_printed",
    "paper_two_finger_grasp",
    "planar_grasp_as_printed",
]

SPATIAL_COMPONENTS = ("wx", "wy", "wz", "vx", "vy", "vz")
PLANAR_COMPONENTS = ("w", "vx", "vy")




# --------------------------------------------------------------------------- fingers


@dataclass(frozen=True, eq=False)
class Finger:
    """One finger or arm at one configuration.

    Build with :meth:`from_chain` (any object with ``.n`` and
    ``.jacobian(q, point=...)``, e.g. :class:`manipulability.chains.SerialChain` or
    :class:`~manipulability.chains.PlanarChain`) or :meth:`from_jacobian`.

    Attributes
    ----------
    name : str
    n : int
        Number of joints.
    dim : int
        Twist dimension: 6 (spatial) or 3 (planar).
    chain : object or None
    q : ndarray, shape (n,), or None
    tip_jacobian : ndarray, shape (dim, n), or None
        For fingers given by a Jacobian: the tip body's twist Jacobian at
        :attr:`tip_point`, world axes.
    tip_point : ndarray, shape (3,) or (2,), or None
    """

    name: str
    n: int
    dim: int
    chain: Any = None
    q: FloatArray | None = None
    tip_jacobian: FloatArray | None = None
    tip_point: FloatArray | None = None

    @classmethod
    def from_chain(cls, chain: Any, q: ArrayLike, *, name: str | None = None) -> Finger:
        """A finger from a serial chain at configuration ``q``.

        Parameters
        ----------
        chain : SerialChain, PlanarChain or compatible
            Needs ``.n`` and ``.jacobian(q, point=...)`` returning the tip body's twist
            Jacobian ``(6, n)`` or ``(3, n)`` at a world point; ``.link_jacobian(q,
            link, point=...)`` is used for contacts on intermediate links when present.
        q : array_like, shape (n,)
        name : str, optional
        """
        if not hasattr(chain, "jacobian") or not hasattr(chain, "n"):
            raise InputError(
                "chain must have .n and .jacobian(q, point=...) (a SerialChain or PlanarChain); "
                f"got {type(chain).__name__}"
            )
        n = int(chain.n)
        qq = check_vector(q, "q", size=n)
        if qq.ndim != 1:
            raise InputError(f"q must have shape ({n},) (one configuration); got shape {qq.shape}")
        probe = np.asarray(chain.jacobian(qq))
        if probe.shape not in ((6, n), (3, n)):
            raise InputError(
                f"chain.jacobian must return shape (6, {n}) or (3, {n}); got {probe.shape}"
            )
        return cls(name=name or type(chain).__name__, n=n, dim=int(probe.shape[0]),
                   chain=chain, q=_ro(qq))

    @classmethod
    def from_jacobian(cls, jacobian: ArrayLike, *, point: ArrayLike,
                      name: str | None = None) -> Finger:
        """A finger given by the twist Jacobian of its tip body.

        Parameters
        ----------
        jacobian : array_like, shape (6, n) or (3, n)
            ``[ω; v]`` (or planar ``[ω, v_x, v_y]``) of the tip body per joint rate,
            with ``v`` the velocity of the body point at ``point``, world axes.
        point : array_like, shape (3,) or (2,)
            World reference point of ``jacobian``.
        name : str, optional

        Notes
        -----
        Contacts on such a finger must be on its tip body.
        """
        jac = check_matrix_stack(jacobian, "jacobian")
        if jac.ndim != 2 or jac.shape[0] not in (6, 3):
            raise InputError(
                f"jacobian must have shape (6, n) or (3, n) (planar); got shape {jac.shape}"
            )
        d = jac.shape[0]
        pt = check_vector(point, "point", size=3 if d == 6 else 2)
        if pt.ndim != 1:
            raise InputError(f"point must be one point; got shape {pt.shape}")
        return cls(name=name or "finger", n=int(jac.shape[1]), dim=d, tip_jacobian=_ro(jac),
                   tip_point=_ro(pt))

    def _link_count(self) -> int:
        return self.n

    def check_link(self, link: int | str | None, where: str) -> None:
        """Raise :class:`ModelError` unless ``link`` is a body on this finger's chain."""
        if link is None:
            return
        if self.chain is None:
            raise ModelError(
                f"{where} is attached to link {link!r} of finger {self.name!r}, but that finger is "
                "given by its tip Jacobian only: a contact on it must be on the tip (link=None)"
            )
        names = tuple(getattr(self.chain, "link_names", ()) or ())
        if isinstance(link, str):
            if link not in names:
                listed = f"one of: {', '.join(names)}" if names else "an integer link index"
                raise ModelError(
                    f"{where} is attached to body {link!r}, which is not on the chain of finger "
                    f"{self.name!r}; expected {listed} or an index in 0..{self.n}"
                )
            return
        if isinstance(link, (bool, np.bool_)) or not isinstance(link, (int, np.integer)):
            raise ModelError(f"{where}: link must be an integer index or a link name; got {link!r}")
        if not 0 <= int(link) <= self.n:
            raise ModelError(
                f"{where} is attached to link {int(link)}, which is not on the chain of finger "
                f"{self.name!r}: expected a link index in 0..{self.n} (0 = base, {self.n} = tip)"
            )

    def jacobian_at(self, point: FloatArray, link: int | str | None = None) -> FloatArray:
        """Twist Jacobian ``(dim, n)`` of body ``link`` (default the tip) at a world point."""
        if self.chain is None:
            assert self.tip_jacobian is not None and self.tip_point is not None
            lever = self.tip_point - point
            a = planar_twist_transform(lever) if self.dim == 3 else twist_transform(lever)
            return np.asarray(a @ self.tip_jacobian)
        if link is None or (isinstance(link, (int, np.integer)) and int(link) == self.n):
            return np.asarray(self.chain.jacobian(self.q, point=point), dtype=float)
        if hasattr(self.chain, "link_jacobian"):
            return np.asarray(self.chain.link_jacobian(self.q, link, point=point), dtype=float)
        if isinstance(link, str):
            raise ModelError(f"finger {self.name!r}: this chain has no named links; use an index")
        # column j is joint j's unit twist at `point`, whatever distal body it moves
        jac = np.array(self.chain.jacobian(self.q, point=point), dtype=float)
        jac[:, int(link):] = 0.0
        return jac


# --------------------------------------------------------------------------- contacts


@dataclass(frozen=True, eq=False)
class Contact:
    """A contact between a finger body and the object.

    Parameters
    ----------
    finger : int
        Index of the finger in the grasp.
    point : array_like, shape (3,) or (2,)
        Contact point, world coordinates.
    normal : array_like, shape (3,) or (2,), optional
        Inward normal of the object at the contact (pointing from the finger into the
        object; compressive normal force positive along it). Needed for every model
        except ``rigid`` / ``planar_rigid`` (where it only orients the frame).
    model : str, ContactType or ContactModel
        Default ``"point_with_friction"`` (spatial) — pass a planar type for planar
        grasps.
    link : int or str, optional, keyword-only
        The finger body carrying the contact (index ``0..n`` or a link name); default
        the tip body.
    mu, torsional_mu : float, optional, keyword-only
        Friction parameters, when ``model`` is given by name.
    tangent : array_like, shape (3,), optional, keyword-only
        Direction of the frame's first tangent axis (spatial).
    name : str, optional, keyword-only
    """

    finger: int
    point: FloatArray
    normal: FloatArray | None
    model: ContactModel
    link: int | str | None
    frame: FloatArray
    name: str

    def __init__(self, finger: int, point: ArrayLike, normal: ArrayLike | None = None,
                 model: str | ContactType | ContactModel = "point_with_friction", *,
                 link: int | str | None = None, mu: float | None = None,
                 torsional_mu: float | None = None, tangent: ArrayLike | None = None,
                 name: str | None = None) -> None:
        if isinstance(finger, (bool, np.bool_)) or not isinstance(finger, (int, np.integer)):
            raise InputError(f"finger must be an integer finger index; got {finger!r}")
        mdl = (model if isinstance(model, ContactModel)
               else contact_model(model, mu=mu, torsional_mu=torsional_mu))
        if isinstance(model, ContactModel) and (mu is not None or torsional_mu is not None):
            raise InputError("give mu / torsional_mu to the ContactModel, not to Contact")
        size = 2 if mdl.planar else 3
        pt = check_vector(point, "point", size=size)
        if pt.ndim != 1:
            raise InputError(f"point must have shape ({size},); got shape {pt.shape}")
        if normal is None:
            if mdl.kind not in (ContactType.RIGID, ContactType.PLANAR_RIGID):
                raise InputError(f"a {mdl.kind.value} contact needs a normal; got None")
            frame = np.eye(size)
            nrm = None
        else:
            nrm = check_vector(normal, "normal", size=size)
            frame = contact_frame(nrm, tangent)
            nrm = nrm / np.linalg.norm(nrm)
        object.__setattr__(self, "finger", int(finger))
        object.__setattr__(self, "point", _ro(pt))
        object.__setattr__(self, "normal", None if nrm is None else _ro(nrm))
        object.__setattr__(self, "model", mdl)
        object.__setattr__(self, "link", link)
        object.__setattr__(self, "frame", _ro(frame))
        object.__setattr__(self, "name", name or "")


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class GraspMatrices:
    """The matrices of a grasp and where each finger and contact lives in them.

    Attributes
    ----------
    J_C : ndarray, shape (D - d, n_a + n_p)
        ``Ã [J Hᵀ]`` (eq. 6); ``D = dim * n_contacts``, ``d`` the twist dimension.
    J_T : ndarray, shape (m, n_a + n_p)
        ``S A⁺ [J Hᵀ]`` (eq. 7) for the selected task components.
    active : ndarray of int, shape (n_a,)
        ``0 .. n_a - 1``: the finger joints.
    J : ndarray, shape (D, n_a)
        Stacked finger-body Jacobians at the contact points (rows per contact).
    HT : ndarray, shape (D, n_p)
        Block-diagonal ``Hᵀ`` in world axes.
    B : ndarray, shape (D, n_w)
        Block-diagonal transmitted-wrench bases (world axes), ``B.T @ HT = 0``.
    A : ndarray, shape (D, d)
        Stacked ``A_i`` of eq. (4) (object twist at the task point → at contact ``i``).
    A_tilde : ndarray, shape (D - d, D)
        Orthonormal rows with ``A_tilde @ A = 0``.
    selection : ndarray of int, shape (m,)
        Task components kept, indices into the object twist.
    task_labels : tuple of str
    finger_columns : tuple of slice
        Columns of finger ``i``'s joints.
    contact_columns : tuple of slice
        Columns of contact ``j``'s passive motions.
    contact_rows : tuple of slice
        Rows of contact ``j`` in ``J``, ``HT``, ``B``, ``A``.
    contact_wrench_columns : tuple of slice
        Columns of contact ``j`` in ``B`` (its wrench components ``λ_j``).
    """

    J_C: FloatArray
    J_T: FloatArray
    active: NDArray[np.intp]
    J: FloatArray
    HT: FloatArray
    B: FloatArray
    A: FloatArray
    A_tilde: FloatArray
    selection: NDArray[np.intp]
    task_labels: tuple[str, ...]
    finger_columns: tuple[slice, ...]
    contact_columns: tuple[slice, ...]
    contact_rows: tuple[slice, ...]
    contact_wrench_columns: tuple[slice, ...]

    @property
    def n_active(self) -> int:
        return int(self.J.shape[1])

    @property
    def n_passive(self) -> int:
        return int(self.HT.shape[1])


@dataclass(frozen=True, eq=False)
class GraspCheck:
    """Outcome of a grasp stability or manipulability test (Section III-D).

    Attributes
    ----------
    ok : bool
        The condition holds.
    directions : ndarray, shape (d, u)
        Orthonormal object twists (at the task point, all components) that witness
        the failure; ``u = 0`` when ``ok``.
    singular_values : ndarray
        Singular values behind the rank decision.
    message : str
    """

    ok: bool
    directions: FloatArray
    singular_values: FloatArray
    message: str

    def __bool__(self) -> bool:
        return self.ok


@dataclass(frozen=True, eq=False)
class GraspStatics:
    """Contact forces for a task load (eqs. 17–18).

    Attributes
    ----------
    f_T : ndarray, shape (d,)
        The wrench the fingers exert on the object at the task point.
    components : ndarray, shape (n_w,)
        Minimum-norm contact-force components ``λ`` (contact frames) with
        ``Aᵀ B λ = f_T`` (the resisted part of ``f_T``).
    wrenches : ndarray, shape (D,)
        ``f = B λ``: the contact wrenches, world axes, each at its contact point.
    tau : ndarray, shape (n_a,)
        ``Jᵀ f``: finger joint torques producing these contact forces.
    internal_basis : ndarray, shape (n_w, h)
        Orthonormal basis of the internal (squeeze) forces ``N(Aᵀ B)`` in component
        coordinates; any ``λ + internal_basis @ η`` balances the same load. It is the
        image of the core's ``N(J_Cpᵀ)`` under ``f = Ãᵀ f_C`` (an isometry).
    unresisted : ndarray, shape (d,)
        Part of ``f_T`` that no contact forces can produce (non-zero only for an
        unstable grasp).
    """

    f_T: FloatArray
    components: FloatArray
    wrenches: FloatArray
    tau: FloatArray
    internal_basis: FloatArray
    unresisted: FloatArray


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
        The internal-force coordinates ``η``.
    method : str
        ``"lp"`` or ``"socp"``, with the solver details.
    """

    feasible: bool
    margin: float
    upper_bound: float
    components: FloatArray
    contact_margins: FloatArray
    internal: FloatArray
    method: str


# --------------------------------------------------------------------------- the grasp


def _task_selection(components: str | Sequence[str | int], planar: bool) -> NDArray[np.intp]:
    names = PLANAR_COMPONENTS if planar else SPATIAL_COMPONENTS
    presets = {
        "all": list(range(len(names))),
        "translation": [1, 2] if planar else [3, 4, 5],
        "rotation": [0] if planar else [0, 1, 2],
    }
    if isinstance(components, str):
        if components in presets:
            return np.array(presets[components], dtype=np.intp)
        components = [components]
    out: list[int] = []
    for c in components:
        if isinstance(c, str):
            if c not in names:
                raise InputError(
                    f"unknown task component {c!r}; expected one of: {', '.join(names)} "
                    "(or 'all', 'translation', 'rotation')"
                )
            out.append(names.index(c))
        elif isinstance(c, (int, np.integer)) and not isinstance(c, (bool, np.bool_)):
            if not 0 <= int(c) < len(names):
                raise InputError(f"task component index {int(c)} out of range 0..{len(names) - 1}")
            out.append(int(c))
        else:
            raise InputError(f"task components must be names or indices; got {c!r}")
    if len(set(out)) != len(out) or not out:
        raise InputError(f"task components must be non-empty and distinct; got {list(components)}")
    return np.array(out, dtype=np.intp)


@dataclass(frozen=True, eq=False)
class Grasp:
    """A grasp at one configuration (immutable); see the module docstring.

    Parameters
    ----------
    fingers : sequence of Finger
    contacts : sequence of Contact
        One or more per finger (a finger may also have none, e.g. a palm-less arm
        not touching the object; its joints are then free and unconstrained).
    task_point : array_like, shape (3,) or (2,), keyword-only
        World point of the object's task frame (axes: world).
    task_components : str or sequence, keyword-only
        Components of the object twist that matter: ``"all"`` (default),
        ``"translation"``, ``"rotation"`` or names from ``("wx", "wy", "wz", "vx",
        "vy", "vz")`` (planar ``("w", "vx", "vy")``) or indices. The constraints keep
        the full twist regardless (paper, after eq. 7).

    Raises
    ------
    InputError, ModelError
        Mixed planar/spatial parts, a contact on a finger or body that does not
        exist, bad task components.
    """

    fingers: tuple[Finger, ...]
    contacts: tuple[Contact, ...]
    task_point: FloatArray
    selection: NDArray[np.intp]

    def __init__(self, fingers: Sequence[Finger], contacts: Sequence[Contact], *,
                 task_point: ArrayLike,
                 task_components: str | Sequence[str | int] = "all") -> None:
        fs = tuple(fingers)
        cs = tuple(contacts)
        if not fs:
            raise InputError("a grasp needs at least one finger")
        if not cs:
            raise InputError("a grasp needs at least one contact")
        for i, f in enumerate(fs):
            if not isinstance(f, Finger):
                raise InputError(
                    f"fingers[{i}] must be a Finger (Finger.from_chain / Finger.from_jacobian); "
                    f"got {type(f).__name__}"
                )
        dims = {f.dim for f in fs}
        if len(dims) != 1:
            raise ModelError("all fingers must be spatial (6-row) or all planar (3-row Jacobians)")
        d = dims.pop()
        planar = d == 3
        for j, c in enumerate(cs):
            if not isinstance(c, Contact):
                raise InputError(f"contacts[{j}] must be a Contact; got {type(c).__name__}")
            where = f"contact {j}" + (f" ({c.name!r})" if c.name else "")
            if not 0 <= c.finger < len(fs):
                raise ModelError(
                    f"{where} refers to finger {c.finger}; the grasp has fingers 0..{len(fs) - 1}"
                )
            if c.model.planar != planar:
                kind = "planar" if planar else "spatial"
                raise ModelError(
                    f"{where} has a {'planar' if c.model.planar else 'spatial'} contact model "
                    f"({c.model.kind.value}) but the fingers are {kind}"
                )
            fs[c.finger].check_link(c.link, where)
        tp = check_vector(task_point, "task_point", size=2 if planar else 3)
        if tp.ndim != 1:
            raise InputError(f"task_point must be one point; got shape {tp.shape}")
        object.__setattr__(self, "fingers", fs)
        object.__setattr__(self, "contacts", cs)
        object.__setattr__(self, "task_point", _ro(tp))
        sel = _task_selection(task_components, planar)
        sel.setflags(write=False)
        object.__setattr__(self, "selection", sel)

    @property
    def planar(self) -> bool:
        return self.fingers[0].dim == 3

    @property
    def dim(self) -> int:
        """Twist dimension ``d``: 6 spatial, 3 planar."""
        return self.fingers[0].dim

    # ------------------------------------------------------------------ matrices

    @cached_property
    def matrices(self) -> GraspMatrices:
        """The grasp's :class:`GraspMatrices` (computed once)."""
        d = self.dim
        nf = [f.n for f in self.fingers]
        offs = np.concatenate([[0], np.cumsum(nf)]).astype(int)
        n_a = int(offs[-1])
        blocks_j, blocks_h, blocks_b, blocks_a = [], [], [], []
        for c in self.contacts:
            jf = self.fingers[c.finger].jacobian_at(np.asarray(c.point), c.link)
            row = np.zeros((d, n_a))
            row[:, offs[c.finger]:offs[c.finger + 1]] = jf
            blocks_j.append(row)
            ht, b = world_bases(c.model, c.frame)
            blocks_h.append(ht)
            blocks_b.append(b)
            lever = self.task_point - c.point
            blocks_a.append(planar_twist_transform(lever) if d == 3 else twist_transform(lever))
        jj = np.vstack(blocks_j)
        ht = block_diag(*blocks_h) if blocks_h else np.zeros((0, 0))
        ht = ht.reshape(len(self.contacts) * d, -1)
        bb = block_diag(*blocks_b).reshape(len(self.contacts) * d, -1)
        aa = np.vstack(blocks_a)
        a_tilde = null_space(aa.T).T  # orthonormal rows spanning N(Aᵀ)
        full = np.hstack([jj, ht])
        j_c = a_tilde @ full
        j_t = (np.linalg.pinv(aa) @ full)[self.selection]
        np_ = [c.model.n_motions for c in self.contacts]
        pof = n_a + np.concatenate([[0], np.cumsum(np_)]).astype(int)
        nw = [c.model.n_wrenches for c in self.contacts]
        wof = np.concatenate([[0], np.cumsum(nw)]).astype(int)
        names = PLANAR_COMPONENTS if d == 3 else SPATIAL_COMPONENTS
        active = np.arange(n_a, dtype=np.intp)
        active.setflags(write=False)
        sel = np.array(self.selection)
        sel.setflags(write=False)
        return GraspMatrices(
            J_C=_ro(j_c), J_T=_ro(j_t), active=active, J=_ro(jj), HT=_ro(ht), B=_ro(bb),
            A=_ro(aa), A_tilde=_ro(a_tilde), selection=sel,
            task_labels=tuple(names[i] for i in self.selection),
            finger_columns=tuple(slice(int(offs[i]), int(offs[i + 1])) for i in range(len(nf))),
            contact_columns=tuple(slice(int(pof[i]), int(pof[i + 1])) for i in range(len(np_))),
            contact_rows=tuple(slice(i * d, (i + 1) * d) for i in range(len(self.contacts))),
            contact_wrench_columns=tuple(slice(int(wof[i]), int(wof[i + 1]))
                                         for i in range(len(nw))),
        )

    def system(self) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
        """``(J_C, J_T, active)`` for :func:`manipulability.analyze`."""
        m = self.matrices
        return m.J_C, m.J_T, m.active

    def analyze(self, **kwargs: Any) -> Any:
        """:func:`manipulability.analyze` of this grasp (keyword arguments passed on;
        task labels filled in)."""
        from ..analysis import analyze

        m = self.matrices
        kwargs.setdefault("task_labels", m.task_labels)
        return analyze(m.J_C, m.J_T, m.active, **kwargs)

    # ------------------------------------------------------------ III-D checks

    def stability(self, *, rtol: float = DEFAULT_RTOL) -> GraspCheck:
        """Grasp stability ``N(H̃ᵀ A) = {0}`` (Section III-D).

        ``H̃ᵀ`` is taken as ``Bᵀ`` (the transmitted wrench directions, ``Bᵀ Hᵀ = 0``):
        an object twist ``v`` with ``Bᵀ A v = 0`` is possible with every finger joint
        locked. The witness directions are over the *full* object twist at the task
        point; the core's unstable directions are their task components.
        """
        m = self.matrices
        g = m.B.T @ m.A
        _, s, vh = svd(g)
        scale = np.linalg.norm(m.A, 2) * max(np.linalg.norm(m.B, 2), 1e-300)
        dec = decide_rank("rank of Bᵀ A", s, rtol, np.asarray(scale))
        r = int(dec.rank)
        dirs = np.ascontiguousarray(vh[r:].T)
        ok = dirs.shape[1] == 0
        msg = ("stable: every object twist moves some constrained contact direction" if ok else
               f"unstable: {dirs.shape[1]} object twist direction(s) possible with the finger "
               "joints locked (columns of directions)")
        return GraspCheck(ok, _ro(dirs), _ro(s), msg)

    def manipulability(self, *, rtol: float = DEFAULT_RTOL) -> GraspCheck:
        """Grasp manipulability ``R(H̃ᵀ J) ⊇ R(H̃ᵀ A)`` (Section III-D).

        The witness directions span the orthogonal complement of the object twists
        ``v`` that some finger motion produces (``Bᵀ A v ∈ R(Bᵀ J)``).
        """
        m = self.matrices
        bj = m.B.T @ m.J
        ba = m.B.T @ m.A
        if bj.shape[1]:
            u, s, _ = svd(bj)
            scale = max(float(np.linalg.norm(m.J, 2)), float(np.linalg.norm(m.A, 2)))
            r = int(decide_rank("rank of Bᵀ J", s, rtol, np.asarray(scale)).rank)
            proj = np.eye(bj.shape[0]) - u[:, :r] @ u[:, :r].T
        else:
            proj = np.eye(bj.shape[0])
        resid = proj @ ba
        _, s2, vh = svd(resid)
        scale2 = float(np.linalg.norm(ba, 2))
        r2 = int(decide_rank("rank of the unreachable part", s2, rtol, np.asarray(scale2)).rank)
        dirs = np.ascontiguousarray(vh[:r2].T)
        ok = r2 == 0
        msg = ("manipulable: every object twist is produced by some finger motion" if ok else
               f"unmanipulable: {r2} object twist direction(s) cannot be produced by the "
               "fingers (columns of directions)")
        return GraspCheck(ok, _ro(dirs), _ro(s2), msg)

    # ---------------------------------------------------------------- statics

    def statics(self, f_T: ArrayLike | None = None, *, rtol: float = DEFAULT_RTOL) -> GraspStatics:
        """Contact forces balancing a task load (eq. 17: ``τ = Jᵀ f, H f = 0, f_T = Aᵀ f``).

        Parameters
        ----------
        f_T : array_like, shape (d,), optional
            Full wrench ``[τ; f]`` (planar ``[τ, f_x, f_y]``) the fingers exert on the
            object at the task point, world axes. Default zero (internal forces only).
        """
        m = self.matrices
        d = self.dim
        ft = np.zeros(d) if f_T is None else check_vector(f_T, "f_T", size=d)
        if ft.ndim != 1:
            raise InputError(f"f_T must have shape ({d},); got shape {ft.shape}")
        g = m.A.T @ m.B  # (d, n_w)
        u, s, vh = svd(g)
        scale = np.asarray(float(np.linalg.norm(m.A, 2)))
        r = int(decide_rank("rank of Aᵀ B", s, rtol, scale).rank)
        inv = vh[:r].T @ np.diag(1.0 / s[:r]) @ u[:, :r].T
        lam = inv @ ft
        unres = ft - u[:, :r] @ (u[:, :r].T @ ft)
        basis = vh[r:].T
        f = m.B @ lam
        return GraspStatics(_ro(ft), _ro(lam), _ro(f), _ro(m.J.T @ f), _ro(basis), _ro(unres))

    def internal_forces(self, *, rtol: float = DEFAULT_RTOL) -> FloatArray:
        """Orthonormal basis ``(n_w, h)`` of the internal (squeeze) contact forces in
        contact-component coordinates (see :class:`GraspStatics`)."""
        return self.statics(rtol=rtol).internal_basis

    def component_labels(self) -> tuple[str, ...]:
        """Names ``"c{j}.{label}"`` of the stacked contact-force components ``λ``."""
        return tuple(f"c{j}.{lab}" for j, c in enumerate(self.contacts)
                     for lab in c.model.wrench_labels)

    def squeeze_ellipsoid(self, *, rtol: float = DEFAULT_RTOL) -> Ellipsoid:
        """Internal forces produced by unit finger torques with no net load on the object.

        ``{λ = N η : ‖Jᵀ B N η‖ ≤ 1}`` in contact-component coordinates (``N`` the
        internal basis). Internal forces that need no torque at all (e.g. squeezing
        along a locked direction) are infinite axes; directions outside the internal
        space have length 0.

        Notes
        -----
        This fixes the task load at zero, and equals the core's
        ``internal_force_ellipsoid(J_C, J_T, active, task="unloaded")`` mapped from
        constraint forces ``f_C`` to contact components ``λ = Bᵀ Ãᵀ f_C`` (an
        isometry on the internal forces). The paper's eq. (30) read with ``T`` and
        ``C`` exchanged (``task="held"``, the core's default) instead holds the object
        still and lets it react, so part of the torque goes into the reaction and
        the lengths are larger.
        """
        m = self.matrices
        nb = self.statics(rtol=rtol).internal_basis
        tmat = m.J.T @ m.B @ nb  # τ = tmat η
        nw = nb.shape[0]
        if nb.shape[1] == 0:
            return Ellipsoid.from_generators(np.zeros((nw, 1)), kind="internal_force",
                                             labels=self.component_labels(), rtol=rtol)
        if tmat.shape[0] == 0:
            return Ellipsoid.from_generators(np.zeros((nw, 1)), nb, kind="internal_force",
                                             labels=self.component_labels(), rtol=rtol)
        _, s, vh = svd(tmat)
        scale = np.asarray(float(np.linalg.norm(m.J, 2)))
        r = int(decide_rank("rank of Jᵀ B N", s, rtol, scale).rank)
        finite = nb @ (vh[:r].T @ np.diag(1.0 / s[:r]))  # N V Σ⁻¹ (unit τ along U)
        infinite = nb @ vh[r:].T
        return Ellipsoid.from_generators(
            finite if r else np.zeros((nw, 1)), infinite if infinite.shape[1] else None,
            kind="internal_force", labels=self.component_labels(), rtol=rtol)

    # ------------------------------------------------------------- friction

    def friction_feasibility(self, f_T: ArrayLike | None = None, *,
                             max_normal_force: float = 1.0,
                             normalization: str = "max_normal", method: str = "lp",
                             facets: int = 8, tol: float = 1e-6,
                             max_iter: int = 100) -> FrictionFeasibility:
        """Whether internal forces can keep every contact strictly inside its cone.

        Maximises the smallest cone margin ``s`` (newtons;
        :func:`manipulability.contacts.cone_margin`) over the internal forces, with
        the task load ``f_T`` balanced and the normal forces normalised (the margin
        scales with the normalisation; with ``f_T = 0`` its sign does not).

        Parameters
        ----------
        f_T : array_like, shape (d,), optional
            Wrench the fingers exert on the object (default zero).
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

        Raises
        ------
        InputError
            A frictional contact without ``mu``, non-positive ``max_normal_force``,
            unknown method.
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
        st = self.statics(f_T)
        m = self.matrices
        lam0 = np.asarray(st.components)
        nb = np.asarray(st.internal_basis)
        h = nb.shape[1]
        if np.linalg.norm(st.unresisted) > 1e-9 * max(1.0, float(np.linalg.norm(st.f_T))):
            return FrictionFeasibility(False, -np.inf, -np.inf, _ro(lam0),
                                       _ro(np.full(len(self.contacts), -np.inf)),
                                       _ro(np.zeros(h)), f"{method}: the load cannot be resisted")
        uni = [j for j, c in enumerate(self.contacts) if c.model.unilateral]
        for j in uni:
            linearized_cone(self.contacts[j].model, facets=3)  # raises without mu
        if not uni:
            return FrictionFeasibility(True, np.inf, np.inf, _ro(lam0),
                                       _ro(np.full(len(self.contacts), np.inf)),
                                       _ro(np.zeros(h)), f"{method}: every contact is bilateral")

        def rows_for(inscribed: bool) -> list[tuple[int, FloatArray, float]]:
            out: list[tuple[int, FloatArray, float]] = []
            for j in uni:
                g, c = linearized_cone(self.contacts[j].model, facets=facets,
                                       inscribed=inscribed)
                out.extend((j, gi, float(ci)) for gi, ci in zip(g, c, strict=True))
            return out

        def solve(rows: list[tuple[int, FloatArray, float]]) -> tuple[float, FloatArray]:
            # variables x = [η (h), s]; maximise s
            a_ub, b_ub = [], []
            for j, g, c in rows:
                sl = m.contact_wrench_columns[j]
                # g·(λ0 + N η) >= c s   ->   -g N η + c s <= g λ0
                a_ub.append(np.concatenate([-(g @ nb[sl]), [c]]))
                b_ub.append(float(g @ lam0[sl]))
            a_eq = np.zeros((1, h + 1))
            b_eq = fmax
            for j in uni:
                sl = m.contact_wrench_columns[j]
                idx = self.contacts[j].model.normal_index
                assert idx is not None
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
                raise InputError(f"friction LP failed: {res.message}")
            return float(-res.fun), np.asarray(res.x[:h])

        def exact(eta: FloatArray) -> tuple[float, FloatArray, FloatArray]:
            lam = lam0 + nb @ eta
            per = np.array([float(cone_margin(c.model, lam[m.contact_wrench_columns[j]]))
                            for j, c in enumerate(self.contacts)])
            return float(np.min(per)), per, lam

        if method == "lp":
            inner, eta = solve(rows_for(True))
            upper, _ = solve(rows_for(False))
            if not np.isfinite(inner):  # no internal forces keep every f_n within F
                return FrictionFeasibility(False, -np.inf, upper, _ro(lam0),
                                           _ro(np.full(len(self.contacts), -np.inf)),
                                           _ro(np.zeros(h)),
                                           "lp: no forces within the normal-force bound")
            marg, per, lam = exact(eta)
            desc = (f"lp: inscribed/circumscribed {facets}-facet pyramids, scipy linprog (HiGHS)")
            return FrictionFeasibility(bool(marg > 0.0), marg, upper, _ro(lam), _ro(per),
                                       _ro(eta), desc)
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
                mdl = self.contacts[j].model
                if mdl.kind not in (ContactType.POINT_WITH_FRICTION, ContactType.SOFT_FINGER):
                    continue
                sl = m.contact_wrench_columns[j]
                lj = lam[sl]
                lab = mdl.wrench_labels
                ft = np.array([lj[lab.index("f_t1")], lj[lab.index("f_t2")]])
                nrm = float(np.linalg.norm(ft))
                assert mdl.mu is not None
                if mdl.mu * lj[lab.index("f_n")] - nrm < s_target - 1e-15 and nrm > 0.0:
                    g = np.zeros(len(lab))
                    g[lab.index("f_n")] = mdl.mu
                    g[lab.index("f_t1")], g[lab.index("f_t2")] = -ft / nrm
                    rows.append((j, g, 1.0))
        if best is None:
            return FrictionFeasibility(False, -np.inf, upper, _ro(lam0),
                                       _ro(np.full(len(self.contacts), -np.inf)),
                                       _ro(np.zeros(h)), "socp: no forces within the bounds")
        marg, per, lam, eta = best
        desc = f"socp: Kelley cutting planes on scipy linprog (HiGHS), {n_lp} LPs"
        return FrictionFeasibility(bool(marg > 0.0), marg, upper, _ro(lam), _ro(per), _ro(eta),
                                   desc)


# ------------------------------------------------------------- paper as printed


def planar_grasp_as_printed(finger_jacobians: Sequence[ArrayLike], levers: Sequence[ArrayLike],
                            *, pivoting: bool = True
                            ) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """The planar grasp of Section IV-A exactly as printed (eqs. 31–32).

    Parameters
    ----------
    finger_jacobians : sequence of array_like, shape (2, n_i)
        Each finger's translational tip Jacobian ``J_i`` (all joints revolute, so the
        tip's angular rate is the sum of the joint rates).
    levers : sequence of array_like, shape (2,)
        ``L_i (cos θ_i, sin θ_i)``: the vector from contact ``i`` to the task point.
    pivoting : bool, keyword-only
        Keep the pivot rates ``W`` (``H^T W`` in eqs. 31–32); ``False`` removes them
        (Fig. 5's degenerate case), leaving no passive joints.

    Returns
    -------
    J_C : ndarray, shape (3 c - 2, n)
        ``Ã^(c) [J^(c) H^(c)T]``.
    J_T : ndarray, shape (2, n)
        ``A⁺ [J Hᵀ]`` with ``A = [I; I; ...]``.
    active : ndarray of int
        The finger joints (first ``Σ n_i`` columns).

    Notes
    -----
    As printed, ``A^(c)`` has zero orientation rows: the object cannot rotate, and the
    constraint then forces each pivot rate to cancel its finger tip's rotation. The
    lever ``H_iᵀ = L_i [-s_i, c_i]ᵀ`` (a pivot twist referred to the task point) is
    mixed with finger twists referred to the contact point. This is the paper's
    model, kept for reproduction; :class:`Grasp` builds the physical one.
    """
    js = [check_matrix_stack(j, f"finger_jacobians[{i}]", rows=2)
          for i, j in enumerate(finger_jacobians)]
    ls = [check_vector(v, f"levers[{i}]", size=2) for i, v in enumerate(levers)]
    if len(js) != len(ls) or not js:
        raise InputError(
            f"need one lever per finger (at least one finger); got {len(js)} Jacobians and "
            f"{len(ls)} levers"
        )
    c = len(js)
    jc_blocks = [np.vstack([np.ones((1, j.shape[1])), j]) for j in js]
    jt_blocks = list(js)
    hc_blocks = [np.array([[1.0], [-lv[1]], [lv[0]]]) for lv in ls]
    ht_blocks = [np.array([[-lv[1]], [lv[0]]]) for lv in ls]
    a_c = np.vstack([np.vstack([np.zeros((1, 2)), np.eye(2)]) for _ in range(c)])
    a_t = np.vstack([np.eye(2) for _ in range(c)])
    a_c_tilde = null_space(a_c.T).T
    jc = block_diag(*jc_blocks)
    jt = block_diag(*jt_blocks)
    if pivoting:
        jc = np.hstack([jc, block_diag(*hc_blocks)])
        jt = np.hstack([jt, block_diag(*ht_blocks)])
    n_a = sum(j.shape[1] for j in js)
    active = np.arange(n_a, dtype=np.intp)
    return a_c_tilde @ jc, np.linalg.pinv(a_t) @ jt, active



# ------------------------------------------------------------- the paper's Fig. 4–5
def _paper_two_finger_geometry() -> tuple[Any, Any, FloatArray, FloatArray]:
    """Chains and joint angles of the Fig. 4–5 grasp (our geometry; the paper gives
    no numbers): finger bases at (∓1, 0), unit links, first links vertical, second
    links at ±45° towards the centre, tips under a horizontal bar."""
    from ..chains import PlanarChain

    c1 = PlanarChain([1.0, 1.0], base=(-1.0, 0.0))
    c2 = PlanarChain([1.0, 1.0], base=(1.0, 0.0))
    return c1, c2, np.array([np.pi / 2, -np.pi / 4]), np.array([np.pi / 2, np.pi / 4])


def paper_two_finger_grasp(*, pivoting: bool = True) -> Grasp:
    """The physical model of the paper's Figs. 4–5: the bar free to rotate, lever arms
    included; planar pivots at the contacts (``pivoting=True``) or welded contacts.
    Task: translation of the bar's midpoint between the contacts."""
    c1, c2, q1, q2 = _paper_two_finger_geometry()
    p1, p2 = c1.forward(q1)[:2], c2.forward(q2)[:2]
    kind = "planar_pivot" if pivoting else "planar_rigid"
    return Grasp([Finger.from_chain(c1, q1, name="finger 1"),
                  Finger.from_chain(c2, q2, name="finger 2")],
                 [Contact(0, p1, (0.0, 1.0), kind), Contact(1, p2, (0.0, 1.0), kind)],
                 task_point=0.5 * (p1 + p2), task_components="translation")


def paper_two_finger_as_printed(*, pivoting: bool = True
                                ) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """The same grasp through eqs. (31–32) exactly as printed
    (:func:`planar_grasp_as_printed`): the bar cannot rotate."""
    c1, c2, q1, q2 = _paper_two_finger_geometry()
    p1, p2 = c1.forward(q1)[:2], c2.forward(q2)[:2]
    t = 0.5 * (p1 + p2)
    return planar_grasp_as_printed([c1.jacobian(q1)[1:], c2.jacobian(q2)[1:]],
                                   [t - p1, t - p2], pivoting=pivoting)
