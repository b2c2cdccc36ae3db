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

from .. import grasping
from .._validation import check_matrix_stack, check_vector, readonly
from .._validation import readonly_float as _ro
from ..analysis import Analysis
from ..contacts import ContactModel, ContactType, contact_frame, contact_model, world_bases
from ..ellipsoid import Ellipsoid
from ..errors import InputError, ModelError
from ..grasping import (
    PLANAR_COMPONENTS,
    SPATIAL_COMPONENTS,
    FrictionFeasibility,
    GraspCheck,
    GraspStatics,
)
from ..linalg import DEFAULT_RTOL, null_space
from ..spatial import planar_twist_transform, twist_transform
from ..system import System

FloatArray = NDArray[np.float64]

__all__ = [
    "Contact",
    "Finger",
    "FrictionFeasibility",
    "Grasp",
    "GraspCheck",
    "GraspStatics",
    "paper_two_finger_as_printed",
    "paper_two_finger_grasp",
    "planar_grasp_as_printed",
]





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
        qq = check_vector(q, "q", size=n, single=True)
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
        pt = check_vector(point, "point", size=3 if d == 6 else 2, single=True)
        return cls(name=name or "finger", n=int(jac.shape[1]), dim=d, tip_jacobian=_ro(jac),
                   tip_point=_ro(pt))

    def _link_count(self) -> int:
        return self.n

    def check_link(self, link: int | str | None, where: str,
                   key_path: tuple[str | int, ...] = ("link",)) -> None:
        """Raise :class:`ModelError` (with ``key_path``) unless ``link`` is a body on this
        finger's chain."""
        if link is None:
            return
        if self.chain is None:
            raise ModelError(
                f"{where} is attached to link {link!r} of finger {self.name!r}, but that finger is "
                "given by its tip Jacobian only: a contact on it must be on the tip (link=None)",
                key_path=key_path)
        names = tuple(getattr(self.chain, "link_names", ()) or ())
        if isinstance(link, str):
            if link not in names:
                listed = f"one of: {', '.join(names)}" if names else "an integer link index"
                raise ModelError(
                    f"{where} is attached to body {link!r}, which is not on the chain of finger "
                    f"{self.name!r}; expected {listed} or an index in 0..{self.n}",
                    key_path=key_path)
            return
        if isinstance(link, (bool, np.bool_)) or not isinstance(link, (int, np.integer)):
            raise ModelError(f"{where}: link must be an integer index or a link name; got "
                             f"{link!r}", key_path=key_path)
        if not 0 <= int(link) <= self.n:
            raise ModelError(
                f"{where} is attached to link {int(link)}, which is not on the chain of finger "
                f"{self.name!r}: expected a link index in 0..{self.n} (0 = base, {self.n} = tip)",
                key_path=key_path)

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
            raise ModelError(f"finger {self.name!r}: this chain has no named links; use an index",
                             key_path=("link",))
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
        pt = check_vector(point, "point", size=size, single=True)
        if normal is None:
            if mdl.kind not in (ContactType.RIGID, ContactType.PLANAR_RIGID):
                raise InputError(f"a {mdl.kind.value} contact needs a normal; got None")
            frame = np.eye(size)
            nrm = None
        else:
            nrm = check_vector(normal, "normal", size=size, single=True)
            frame = contact_frame(nrm, tangent)
            nrm = nrm / np.linalg.norm(nrm)
        object.__setattr__(self, "finger", int(finger))
        object.__setattr__(self, "point", _ro(pt))
        object.__setattr__(self, "normal", None if nrm is None else _ro(nrm))
        object.__setattr__(self, "model", mdl)
        object.__setattr__(self, "link", link)
        object.__setattr__(self, "frame", _ro(frame))
        object.__setattr__(self, "name", name or "")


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
        "vy", "vz")`` (planar ``("wz", "vx", "vy")``) or indices. The constraints keep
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
            raise ModelError("all fingers must be spatial (6-row) or all planar (3-row Jacobians)",
                             key_path=("fingers",))
        d = dims.pop()
        planar = d == 3
        for j, c in enumerate(cs):
            if not isinstance(c, Contact):
                raise InputError(f"contacts[{j}] must be a Contact; got {type(c).__name__}")
            where = f"contact {j}" + (f" ({c.name!r})" if c.name else "")
            if not 0 <= c.finger < len(fs):
                raise ModelError(
                    f"{where} refers to finger {c.finger}; the grasp has fingers 0..{len(fs) - 1}",
                    key_path=("contacts", j, "finger"))
            if c.model.planar != planar:
                kind = "planar" if planar else "spatial"
                raise ModelError(
                    f"{where} has a {'planar' if c.model.planar else 'spatial'} contact model "
                    f"({c.model.kind.value}) but the fingers are {kind}",
                    key_path=("contacts", j, "model"))
            fs[c.finger].check_link(c.link, where, ("contacts", j, "link"))
        tp = check_vector(task_point, "task_point", size=2 if planar else 3, single=True)
        object.__setattr__(self, "fingers", fs)
        object.__setattr__(self, "contacts", cs)
        object.__setattr__(self, "task_point", _ro(tp))
        object.__setattr__(self, "selection", readonly(_task_selection(task_components, planar)))

    @property
    def planar(self) -> bool:
        return self.fingers[0].dim == 3

    @property
    def dim(self) -> int:
        """Twist dimension ``d``: 6 spatial, 3 planar."""
        return self.fingers[0].dim

    # ------------------------------------------------------------------- system

    @cached_property
    def system(self) -> System:
        """The grasp as a :class:`~manipulability.system.System` (computed once).

        ``J_C = Ã [J Hᵀ]`` (eq. 6) and ``J_T = S A⁺ [J Hᵀ]`` (eq. 7); the finger joints
        are active. Column blocks ``finger{i}`` (kind ``"finger"``) and ``contact{j}``
        (kind ``"contact"``, the contact's passive motions). ``J_C``'s rows mix the
        contacts (``Ã`` annihilates the stacked ``A``), so they form one row block
        ``"grasp"`` (kind ``"grasp"``); the per-contact rows of the grasp matrices are
        in ``extras``:

        ``J`` (D, n_a), ``HT`` (D, n_p), ``B`` (D, n_w), ``A`` (D, d), ``A_tilde``
        (D - d, D), ``selection`` (m,)
            The grasp matrices (:attr:`J`, :attr:`HT`, … are shortcuts).
        ``contact_rows`` (n_c, 2), ``contact_wrench_columns`` (n_c, 2)
            ``[start, stop)`` of each contact's rows in ``J``, ``HT``, ``B``, ``A`` and
            of its wrench components in the columns of ``B``.
        ``object_jacobian`` (d, n)
            ``A⁺ [J Hᵀ]``: the full object twist at the task point.
        ``contact_wrench_map`` (n_w, k), ``contact_load_map`` (n_w, d),
        ``contact_models``, ``contact_names``
            What :mod:`manipulability.grasping` needs to read the contact forces
            ``λ = Bᵀ (Ãᵀ f_C + A⁺ᵀ f_T)`` off the statics (eq. 18).
        """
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
        nc = len(self.contacts)
        jj = np.vstack(blocks_j)
        ht = block_diag(*blocks_h).reshape(nc * d, -1)
        bb = block_diag(*blocks_b).reshape(nc * d, -1)
        aa = np.vstack(blocks_a)
        a_tilde = null_space(aa.T).T  # orthonormal rows spanning N(Aᵀ)
        a_pinv = np.linalg.pinv(aa)
        full = np.hstack([jj, ht])
        j_c = a_tilde @ full
        t_o = a_pinv @ full
        np_ = [c.model.n_motions for c in self.contacts]
        pof = n_a + np.concatenate([[0], np.cumsum(np_)]).astype(int)
        nw = [c.model.n_wrenches for c in self.contacts]
        wof = np.concatenate([[0], np.cumsum(nw)]).astype(int)
        names = PLANAR_COMPONENTS if d == 3 else SPATIAL_COMPONENTS
        columns: dict[str, slice] = {}
        kinds: dict[str, str] = {}
        labels: list[str] = []
        for i, f in enumerate(self.fingers):
            columns[f"finger{i}"] = slice(int(offs[i]), int(offs[i + 1]))
            kinds[f"finger{i}"] = "finger"
            labels.extend(f"finger{i}.q{j + 1}" for j in range(f.n))
        for j, c in enumerate(self.contacts):
            columns[f"contact{j}"] = slice(int(pof[j]), int(pof[j + 1]))
            kinds[f"contact{j}"] = "contact"
            labels.extend(f"contact{j}.{lab}" for lab in c.model.motion_labels)
        kinds["grasp"] = "grasp"
        active = np.zeros(j_c.shape[1], dtype=bool)
        active[:n_a] = True
        extras = {
            "J": jj, "HT": ht, "B": bb, "A": aa, "A_tilde": a_tilde,
            "selection": np.array(self.selection),
            "contact_rows": np.array([[j * d, (j + 1) * d] for j in range(nc)], dtype=np.intp),
            "contact_wrench_columns": np.stack([wof[:-1], wof[1:]], axis=1).astype(np.intp),
            "object_jacobian": t_o,
            "contact_wrench_map": bb.T @ a_tilde.T,
            "contact_load_map": bb.T @ a_pinv.T,
            "contact_models": tuple(c.model for c in self.contacts),
            "contact_names": tuple(f"c{j}" for j in range(nc)),
        }
        return System(j_c, t_o[self.selection], active, tuple(labels),
                      tuple(names[i] for i in self.selection),
                      row_blocks={"grasp": slice(0, j_c.shape[0])}, column_blocks=columns,
                      block_kinds=kinds, name="grasp",
                      description=f"{'planar' if d == 3 else 'spatial'} grasp: "
                                  f"{len(self.fingers)} finger(s), {nc} contact(s)",
                      mechanism=self, extras=extras)

    def _extra(self, key: str) -> FloatArray:
        return np.asarray(self.system.extras[key])

    @property
    def J(self) -> FloatArray:
        """Stacked finger-body Jacobians at the contact points ``(D, n_a)``, world axes."""
        return self._extra("J")

    @property
    def HT(self) -> FloatArray:
        """Block-diagonal ``Hᵀ`` ``(D, n_p)``, world axes."""
        return self._extra("HT")

    @property
    def B(self) -> FloatArray:
        """Block-diagonal transmitted-wrench bases ``(D, n_w)``, world axes
        (``Bᵀ Hᵀ = 0``)."""
        return self._extra("B")

    @property
    def A(self) -> FloatArray:
        """Stacked ``A_i`` of eq. (4) ``(D, d)``: object twist at the task point → at
        contact ``i``."""
        return self._extra("A")

    @property
    def A_tilde(self) -> FloatArray:
        """Orthonormal rows ``(D - d, D)`` with ``A_tilde @ A = 0``."""
        return self._extra("A_tilde")

    @property
    def n_active(self) -> int:
        """Number of finger joints (active rates)."""
        return int(sum(f.n for f in self.fingers))

    @property
    def n_passive(self) -> int:
        """Number of contact motions (passive rates)."""
        return int(sum(c.model.n_motions for c in self.contacts))

    @property
    def finger_columns(self) -> tuple[slice, ...]:
        """Columns of finger ``i``'s joints."""
        return tuple(self.system.columns_of("finger").values())

    @property
    def contact_columns(self) -> tuple[slice, ...]:
        """Columns of contact ``j``'s passive motions."""
        return tuple(self.system.columns_of("contact").values())

    @property
    def contact_rows(self) -> tuple[slice, ...]:
        """Rows of contact ``j`` in ``J``, ``HT``, ``B``, ``A``."""
        return tuple(slice(int(a), int(b)) for a, b in self._extra("contact_rows"))

    @property
    def contact_wrench_columns(self) -> tuple[slice, ...]:
        """Columns of contact ``j`` in ``B`` (its wrench components ``λ_j``)."""
        return tuple(slice(int(a), int(b)) for a, b in self._extra("contact_wrench_columns"))

    def analyze(self, **kwargs: Any) -> Analysis:
        """:func:`manipulability.analyze` of this grasp (``self.system.analyze``)."""
        return self.system.analyze(**kwargs)

    # ------------------------------------------------------------ III-D checks
    # One implementation: the functions of manipulability.grasping, on self.system.

    def stability(self, *, rtol: float = DEFAULT_RTOL) -> GraspCheck:
        """Grasp stability ``N(H̃ᵀ A) = {0}`` (Section III-D).

        ``H̃ᵀ`` is taken as ``Bᵀ`` (the transmitted wrench directions, ``Bᵀ Hᵀ = 0``):
        an object twist ``v`` with ``Bᵀ A v = 0`` is possible with every finger joint
        locked. The witness directions are over the *full* object twist at the task
        point; the core's unstable directions are their task components. See
        :func:`manipulability.grasping.grasp_stability`.
        """
        return grasping.grasp_stability(self.system, rtol=rtol)

    def manipulability(self, *, rtol: float = DEFAULT_RTOL) -> GraspCheck:
        """Grasp manipulability ``R(H̃ᵀ J) ⊇ R(H̃ᵀ A)`` (Section III-D).

        The witness directions span the orthogonal complement of the object twists
        ``v`` that some finger motion produces (``Bᵀ A v ∈ R(Bᵀ J)``). See
        :func:`manipulability.grasping.grasp_manipulability`.
        """
        return grasping.grasp_manipulability(self.system, rtol=rtol)

    def statics(self, f_T: ArrayLike | None = None, *, rtol: float = DEFAULT_RTOL) -> GraspStatics:
        """Contact forces balancing a task load (eq. 17: ``τ = Jᵀ f, H f = 0, f_T = Aᵀ f``).

        Parameters
        ----------
        f_T : array_like, shape (d,), optional
            Full wrench ``[τ; f]`` (planar ``[τ, f_x, f_y]``) the fingers exert on the
            object at the task point, world axes. Default zero (internal forces only).

        Notes
        -----
        See :func:`manipulability.grasping.grasp_statics`; ``wrenches`` are in world
        axes (``B λ``).
        """
        return grasping.grasp_statics(self.system, f_T, rtol=rtol)

    def internal_forces(self, *, rtol: float = DEFAULT_RTOL) -> FloatArray:
        """Orthonormal basis ``(n_w, h)`` of the internal (squeeze) contact forces in
        contact-component coordinates (see :class:`GraspStatics`)."""
        return grasping.internal_forces(self.system, rtol=rtol)

    def component_labels(self) -> tuple[str, ...]:
        """Names ``"c{j}.{label}"`` of the stacked contact-force components ``λ``."""
        return tuple(f"c{j}.{lab}" for j, c in enumerate(self.contacts)
                     for lab in c.model.wrench_labels)

    def squeeze_ellipsoid(self, *, rtol: float = DEFAULT_RTOL) -> Ellipsoid:
        """Internal forces produced by unit finger torques with no net load on the object
        (:func:`manipulability.grasping.squeeze_ellipsoid`), in contact components."""
        return grasping.squeeze_ellipsoid(self.system, rtol=rtol)

    def friction_feasibility(self, f_T: ArrayLike | None = None, **kwargs: Any
                             ) -> FrictionFeasibility:
        """Whether internal forces can keep every contact strictly inside its cone
        (:func:`manipulability.grasping.friction_feasibility`; keyword arguments
        ``max_normal_force``, ``normalization``, ``method``, ``facets``, ``tol``,
        ``max_iter`` passed on)."""
        return grasping.friction_feasibility(self.system, f_T, **kwargs)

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
