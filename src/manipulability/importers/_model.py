"""What every importer returns: a :class:`~manipulability.multibody.Mechanism` plus
what the source file says that the mechanism does not hold (joint limits, joint
couplings, the source's own coordinates)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import readonly
from ..errors import InputError, ModelError
from ..multibody import Contact, Joint, LoopClosure, Mechanism, Task
from ..system import System

FloatArray = NDArray[np.float64]
ArrayField = Any

__all__ = ["ImportedModel", "JointCoupling", "combine", "contact_at"]


@dataclass(frozen=True)
class JointCoupling:
    """A holonomic coupling of two one-coordinate joints (URDF ``<mimic>``, MJCF
    ``<equality><joint>``): ``q_joint − ref_joint = Σ_k c_k (q_master − ref_master)^k``.

    Parameters
    ----------
    name : str
    joint : str
        The driven joint.
    master : str or None
        The driving joint; ``None`` locks ``joint`` at ``ref_joint + c_0``.
    coefficients : tuple of float
        ``c_0, c_1, …`` (URDF mimic: ``(offset, multiplier)``; MJCF: ``polycoef``).
    reference : tuple of float
        ``(ref_joint, ref_master)`` (MJCF: the joints' ``qpos0``; URDF: zeros).
    """

    name: str
    joint: str
    master: str | None
    coefficients: tuple[float, ...]
    reference: tuple[float, float] = (0.0, 0.0)

    def residual(self, q_joint: float, q_master: float) -> float:
        x = q_master - self.reference[1] if self.master is not None else 0.0
        return float(q_joint - self.reference[0]
                     - sum(c * x**k for k, c in enumerate(self.coefficients)))

    def slope(self, q_master: float) -> float:
        """``d/dx Σ c_k x^k`` at ``x = q_master − ref_master``."""
        if self.master is None:
            return 0.0
        x = q_master - self.reference[1]
        return float(sum(k * c * x**(k - 1) for k, c in enumerate(self.coefficients) if k))


def _labels_values(old_labels: Sequence[str], old: FloatArray, new_labels: Sequence[str],
                   default: float) -> FloatArray:
    index = {lab: i for i, lab in enumerate(old_labels)}
    return readonly(np.array([old[index[lab]] if lab in index else default
                              for lab in new_labels], dtype=float))


@dataclass(frozen=True, eq=False)
class ImportedModel:
    """A mechanism read from a URDF, MJCF or Pinocchio model, with the data of the
    source that the :class:`~manipulability.multibody.Mechanism` does not hold.

    Per-coordinate arrays follow the mechanism's coordinates (``joint_labels``);
    ``inf`` (``-inf`` for lower bounds) where the source gives no limit.

    Attributes
    ----------
    mechanism : Mechanism
    source : str
        The file read (or ``"<string>"``, or the Pinocchio model's name).
    format : str
        ``"urdf"``, ``"mjcf"`` or ``"pinocchio"``.
    position_lower, position_upper : ndarray, shape (n,)
        Joint position limits (URDF ``<limit lower upper>``, MJCF ``range``).
    rate_limits : ndarray, shape (n,)
        Maximal joint rates (URDF ``<limit velocity>``).
    torque_limits : ndarray, shape (n,)
        Maximal joint torques / forces (URDF ``<limit effort>``, MJCF actuator
        ``forcerange`` times ``gear``): symmetric bounds (:mod:`manipulability.limits`).
    couplings : tuple of JointCoupling
        Joint couplings, added as constraint rows by :meth:`system`.
    q0 : ndarray, shape (n,)
        The source's reference configuration (zeros for URDF, ``qpos0`` for MJCF).
    metadata : mapping
        Importer-specific data (the source's coordinate maps).
    """

    mechanism: Mechanism
    source: str
    format: str
    position_lower: ArrayField = None
    position_upper: ArrayField = None
    rate_limits: ArrayField = None
    torque_limits: ArrayField = None
    couplings: tuple[JointCoupling, ...] = ()
    q0: ArrayField = None
    metadata: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        n = self.mechanism.n
        for key, default in (("position_lower", -np.inf), ("position_upper", np.inf),
                             ("rate_limits", np.inf), ("torque_limits", np.inf),
                             ("q0", 0.0)):
            v = getattr(self, key)
            arr = np.full(n, default) if v is None else np.array(v, dtype=float)
            if arr.shape != (n,):
                raise InputError(f"ImportedModel.{key}: expected shape ({n},); got {arr.shape}")
            object.__setattr__(self, key, readonly(arr))
        labels = self.mechanism.joint_labels
        for c in self.couplings:
            for role in ("joint", "master"):
                name = getattr(c, role)
                if name is not None and name not in labels:
                    raise ModelError(f"coupling {c.name!r}.{role}: {name!r} is not a "
                                     "one-coordinate joint of the mechanism")
        object.__setattr__(self, "couplings", tuple(self.couplings))
        object.__setattr__(self, "metadata", MappingProxyType(dict(self.metadata)))

    # ---------------------------------------------------------------- layout
    @property
    def n(self) -> int:
        """Number of coordinates (= rates) of the mechanism."""
        return self.mechanism.n

    @property
    def joint_labels(self) -> tuple[str, ...]:
        return self.mechanism.joint_labels

    @property
    def active_mask(self) -> NDArray[np.bool_]:
        return self.mechanism.active_mask

    @property
    def active_labels(self) -> tuple[str, ...]:
        """Labels of the active coordinates, in the order of the analysis' active rates."""
        return tuple(lab for lab, a in zip(self.joint_labels, self.active_mask, strict=True)
                     if a)

    @property
    def active_rate_limits(self) -> FloatArray:
        """:attr:`rate_limits` of the active coordinates (pass as ``rate_limits=``)."""
        return readonly(self.rate_limits[self.active_mask])

    @property
    def active_torque_limits(self) -> FloatArray:
        """:attr:`torque_limits` of the active coordinates (pass as ``torque_limits=``)."""
        return readonly(self.torque_limits[self.active_mask])

    def check_q(self, q: ArrayLike) -> FloatArray:
        """``q`` as a float array of shape ``(*batch, n)``."""
        arr = np.asarray(q, dtype=float)
        if arr.ndim == 0 or arr.shape[-1] != self.n or not np.all(np.isfinite(arr)):
            raise InputError(f"q must have shape (*batch, {self.n}) with finite entries (one "
                             f"per coordinate: {', '.join(self.joint_labels)}); got shape "
                             f"{arr.shape}")
        return arr

    # ------------------------------------------------------------ Jacobians
    def _coupling_rows(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        labels = self.joint_labels
        rows = np.zeros((len(self.couplings), self.n))
        res = np.zeros(len(self.couplings))
        for i, c in enumerate(self.couplings):
            j = labels.index(c.joint)
            qm = 0.0
            if c.master is not None:
                m = labels.index(c.master)
                qm = float(q[m])
                rows[i, m] -= c.slope(qm)
            rows[i, j] += 1.0
            res[i] = c.residual(float(q[j]), qm)
        return rows, res

    def system(self, q: ArrayLike) -> System:
        """The mechanism's :class:`~manipulability.system.System` at ``q`` (any batch
        shape), with one constraint row per joint coupling after the mechanism's rows
        (row blocks of kind ``"coupling"``).

        Parameters
        ----------
        q : array_like, shape (*batch, n)
            Should be assembled (:meth:`assemble`).
        """
        qq = self.check_q(q)
        batch = qq.shape[:-1]
        flat = qq.reshape(-1, self.n)
        first = self.mechanism.jacobians(flat)                 # one batched evaluation
        jc, jt = np.asarray(first.J_C), np.asarray(first.J_T)
        res = np.asarray(first.residual, dtype=float).reshape(-1)
        rows = dict(first.row_blocks)
        kinds = dict(first.block_kinds)
        if self.couplings:
            extra = [self._coupling_rows(x) for x in flat]
            jc = np.concatenate([jc, np.stack([e[0] for e in extra])], axis=1)
            res = np.hypot(res, [np.linalg.norm(e[1]) for e in extra])
            k0 = first.k
            for i, c in enumerate(self.couplings):
                rows[c.name] = slice(k0 + i, k0 + i + 1)
                kinds[c.name] = "coupling"
        return replace(first, J_C=jc.reshape(*batch, *jc.shape[1:]),
                       J_T=jt.reshape(*batch, *jt.shape[1:]), residual=res.reshape(batch),
                       q=qq, row_blocks=rows, block_kinds=kinds,
                       description=first.description or f"imported from {self.source}")

    def analyze(self, q: ArrayLike, **kwargs: Any) -> Any:
        """``self.system(q).analyze(**kwargs)`` (see
        :meth:`manipulability.system.System.analyze` for ``rate_limits=`` and the
        other limits)."""
        return self.system(q).analyze(**kwargs)

    # -------------------------------------------------------------- assembly
    def assemble(self, q: ArrayLike, *, active_values: ArrayLike | None = None,
                 tol: float = 1e-10, max_iter: int = 100) -> Any:
        """Assemble the mechanism: :meth:`Mechanism.assemble
        <manipulability.multibody.Mechanism.assemble>`, the driven joint of each
        coupling set from its master first (couplings are solved explicitly; a model
        with both couplings and loop closures or contacts is not assembled here).

        Returns
        -------
        Assembly
        """
        x = np.array(self.mechanism.check_q(q), dtype=float)
        if active_values is not None:
            x[self.active_mask] = np.asarray(active_values, dtype=float)
        if not self.couplings:
            return self.mechanism.assemble(x, tol=tol, max_iter=max_iter)
        if self.mechanism.loops or self.mechanism.contacts:
            raise ModelError("assembling a model with joint couplings and loop closures or "
                             "contacts together is not supported; assemble the loops with "
                             "the couplings' driven joints set by hand")
        labels = self.joint_labels
        for c in self.couplings:
            j = labels.index(c.joint)
            if self.active_mask[j]:
                raise ModelError(f"coupling {c.name!r}: the driven joint {c.joint!r} is "
                                 "active; only passive driven joints are assembled")
            qm = 0.0 if c.master is None else float(x[labels.index(c.master)])
            x[j] -= c.residual(float(x[j]), qm)
        return self.mechanism.assemble(x, tol=tol, max_iter=max_iter)

    # ------------------------------------------------------------ composing
    def extend(self, *, bodies: Sequence[Any] = (), joints: Sequence[Joint] = (),
               loops: Sequence[LoopClosure] = (), contacts: Sequence[Contact] = (),
               task: Task | None = None, name: str | None = None,
               description: str | None = None) -> ImportedModel:
        """The model with more bodies, joints, loops and contacts (a grasped object,
        the contacts of a hand) and possibly another task; the new coordinates have no
        limits."""
        m = self.mechanism
        mech = Mechanism((*m.bodies, *bodies), (*m.joints, *joints), (*m.loops, *loops),
                         task or m.task, name=name or m.name,
                         description=m.description if description is None else description,
                         ground=m.ground, planar=m.planar, contacts=(*m.contacts, *contacts))
        return self._relabel(mech)

    def with_active(self, active: Sequence[str]) -> ImportedModel:
        """The model with exactly the joints named in ``active`` actuated."""
        m = self.mechanism
        names = {j.name for j in m.joints}
        unknown = [a for a in active if a not in names]
        if unknown:
            raise ModelError(f"active: unknown joint {unknown[0]!r}; expected one of: "
                             f"{', '.join(j.name for j in m.joints)}")
        joints = tuple(replace(j, active=j.name in set(active)) for j in m.joints)
        mech = Mechanism(m.bodies, joints, m.loops, m.task, name=m.name,
                         description=m.description, ground=m.ground, planar=m.planar,
                         contacts=m.contacts)
        return self._relabel(mech)

    def with_task(self, task: Task) -> ImportedModel:
        """The model with another task."""
        return self.extend(task=task)

    def _relabel(self, mech: Mechanism) -> ImportedModel:
        old = self.joint_labels
        new = mech.joint_labels
        return ImportedModel(
            mech, self.source, self.format,
            _labels_values(old, self.position_lower, new, -np.inf),
            _labels_values(old, self.position_upper, new, np.inf),
            _labels_values(old, self.rate_limits, new, np.inf),
            _labels_values(old, self.torque_limits, new, np.inf),
            self.couplings, _labels_values(old, self.q0, new, 0.0), self.metadata)


def combine(*models: ImportedModel, task: Task | None = None, name: str | None = None,
            description: str = "") -> ImportedModel:
    """One model holding several imported trees on a common ground (two arms, a hand
    and an arm); bodies, joints, loops, contacts and couplings are concatenated (names
    must be distinct: import with ``prefix=``). The task is ``task`` or the first
    model's.

    Raises
    ------
    ModelError
        No model, different ground names, or repeated names.
    """
    if not models:
        raise ModelError("combine: give at least one imported model")
    grounds = {m.mechanism.ground for m in models}
    if len(grounds) != 1:
        raise ModelError(f"combine: the models have different ground bodies {sorted(grounds)}"
                         "; import them with the same ground=")
    ms = [m.mechanism for m in models]
    mech = Mechanism(tuple(b for m in ms for b in m.bodies), tuple(j for m in ms for j in m.joints),
                     tuple(lp for m in ms for lp in m.loops), task or ms[0].task,
                     name=name or "+".join(m.name for m in ms), description=description,
                     ground=ms[0].ground, planar=all(m.planar for m in ms),
                     contacts=tuple(c for m in ms for c in m.contacts))

    labels = [lab for m in models for lab in m.joint_labels]

    def cat(key: str, default: float) -> FloatArray:
        values = np.concatenate([np.asarray(getattr(m, key)) for m in models])
        return _labels_values(labels, values, mech.joint_labels, default)

    return ImportedModel(mech, ", ".join(dict.fromkeys(m.source for m in models)),
                         "+".join(dict.fromkeys(m.format for m in models)),
                         cat("position_lower", -np.inf), cat("position_upper", np.inf),
                         cat("rate_limits", np.inf), cat("torque_limits", np.inf),
                         tuple(c for m in models for c in m.couplings), cat("q0", 0.0), {})


def contact_at(mechanism: Mechanism, q: ArrayLike, name: str, type: Any, parent: str,
               child: str, point: ArrayLike, normal: ArrayLike | None = None,
               **kwargs: Any) -> Contact:
    """A :class:`~manipulability.multibody.Contact` between ``parent`` and ``child`` at
    the **world** ``point`` with the **world** ``normal``, whose two contact frames
    coincide at the configuration ``q`` (zero contact coordinates: ``q`` extended by
    zeros is assembled).

    ``mechanism`` must contain both bodies (add the object first, with
    :meth:`ImportedModel.extend` or a :class:`Mechanism` of your own); ``kwargs``
    (``mu``, ``torsional_mu``, ``tangent`` in world axes) go to the contact.
    """
    poses = mechanism.forward(q)
    for b in (parent, child):
        if b not in poses:
            raise ModelError(f"contact {name!r}: unknown body {b!r}; expected one of: "
                             f"{', '.join(poses)}")
    ta, tb = poses[parent], poses[child]
    p_local = np.linalg.solve(ta, np.append(np.asarray(point, dtype=float), 1.0))[:3]
    n_local = None if normal is None else ta[:3, :3].T @ np.asarray(normal, dtype=float)
    if kwargs.get("tangent") is not None:
        kwargs["tangent"] = ta[:3, :3].T @ np.asarray(kwargs["tangent"], dtype=float)
    probe = Contact(name, type, parent, child, p_local, n_local, **kwargs)
    return Contact(name, type, parent, child, p_local, n_local,
                   np.linalg.solve(tb, ta @ probe.origin), **kwargs)
