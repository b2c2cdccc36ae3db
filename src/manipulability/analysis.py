"""The core analysis of a constrained mechanism (paper Section III), on matrices.

Input: a constraint Jacobian ``J_C`` (``J_C θ̇ = 0``, eq. 1), a task Jacobian
``J_T`` (``v_T = J_T θ̇``, eq. 2) and which joints are active. Output: an
immutable :class:`Analysis` holding the velocity and force manipulability
ellipsoids, the manipulability Jacobian ``J̄_T`` (eq. 24), the singularity
classification with the directions that prove each finding, statics
(eqs. 12–18, 26) and the internal-force and virtual-velocity ellipsoids
(eqs. 29–30).

How it is computed (see ``docs/theory.md``):

* **Motion side, through the null space of ``J_C``.** Definition (20) is taken
  literally: the feasible motions are ``θ̇ = P_N x`` with ``P_N`` the orthogonal
  projector onto ``N(J_C)``; with ``B = (P_N)_{active rows}`` the ellipsoid is
  ``{J_T P_N x : ‖B x‖ ≤ 1}``. The null space of ``B`` contains the motions with
  every actuator locked; ``J_T`` maps them to the *unstable* directions (infinite
  axes). The range of ``B`` is the set of *feasible* active rates (the unit ball
  is taken over it); the bounded part of the ellipsoid is the image of that ball
  under ``G = J_T P_N B⁺`` projected off the unstable directions. This is right in
  every case, including ``J_Cp`` tall or empty.
* **Force side, through ``J_Cp`` (eqs. 12–18, 24–27).** The closed form
  ``J̄_T = J_Ta − J_Tp J_Cp⁺ J_Ca`` (eq. 24) and the hyperstatic internal forces
  ``N(J_Cpᵀ)``. ``J̄_T`` is reported as a closed form of the ellipsoid only where
  it is one: ``J_Cp`` of full column rank and every active rate feasible
  (:attr:`Analysis.closed_form_valid`).

Weights: ``active_weight`` ``W_a`` measures active rates by ``θ̇_aᵀ W_a θ̇_a``
and, dually, actuator torques by ``τᵀ W_a⁻¹ τ``; ``task_weight`` ``W_T`` measures
task twists by ``vᵀ W_T v`` and task wrenches by ``fᵀ W_T⁻¹ f``. With these
duals the force ellipsoid is exactly the polar of the velocity ellipsoid.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _blockelim, _compiled, _internal
from ._validation import (
    check_active,
    check_array_size,
    check_labels,
    check_matrix_stack,
    check_rtol,
    check_spd,
    check_vector,
    readonly,
)
from .blocks import ChainBlocks
from .ellipsoid import Ellipsoid, _stacked_axes
from .errors import InputError
from .linalg import (
    _EIG_BLOCK,
    DEFAULT_RTOL,
    RankDecision,
    column_mask,
    decide_rank,
    eigh_finite,
    frobenius,
    gram_eigh_batch_last,
    gram_usable,
    masked_pinv,
    orth,
    sigma_usable,
    svd,
)
from .structure import MIN_ROWS as MIN_CHAIN_ROWS
from .structure import ChainStructure, as_index, detect_chains, pattern_of

FloatArray = NDArray[np.float64]

__all__ = [
    "Analysis",
    "Finding",
    "ForceSolution",
    "InternalForces",
    "SingularityKind",
    "Statics",
    "analyze",
    "force_ellipsoid",
    "internal_force_ellipsoid",
    "manipulability_jacobian",
    "velocity_ellipsoid",
    "virtual_velocity_ellipsoid",
]


_ro = readonly


def _kept(a: FloatArray) -> FloatArray:
    """``a`` itself where it is already read-only — the library's own matrices (a
    System's, an Analysis's, the fresh copies :func:`analyze` makes) — else a read-only
    copy: the inputs are copied once, not at every layer."""
    return a if not a.flags.writeable else readonly(a)


def _frozen(a: FloatArray) -> FloatArray:
    """A fresh array made read-only in place."""
    a.setflags(write=False)
    return a


def _t(a: FloatArray) -> FloatArray:
    return np.swapaxes(a, -1, -2)


class SingularityKind(str, enum.Enum):
    """The classes of Section III (plus the structural ones it names)."""

    #: ``J̄_T`` loses rank: the task cannot move in some directions (degenerate
    #: velocity ellipsoid, infinite force ellipsoid).
    UNMANIPULABLE = "unmanipulable"
    #: ``J_Tp N(J_Cp) ≠ 0``: the task moves with every actuator locked (infinite
    #: velocity ellipsoid, degenerate force ellipsoid).
    UNSTABLE = "unstable"
    #: ``N(J_Cp) ≠ 0`` without task motion (a leg spinning about its own axis).
    PASSIVE_INTERNAL_MOTION = "passive_internal_motion"
    #: ``N(J_Cpᵀ) ≠ 0``: internal forces the task load does not determine.
    HYPERSTATIC = "hyperstatic"
    #: The constraints restrict the active rates; the ellipsoid is taken over the
    #: feasible ones (always paired with actuated hyperstatic internal forces).
    OVER_ACTUATED = "over_actuated"
    #: ``J_Cp`` is fat: passive motion with the actuators locked always exists.
    UNDER_CONSTRAINED = "under_constrained"


@dataclass(frozen=True, eq=False)
class Finding:
    """One singularity finding of one configuration.

    Attributes
    ----------
    kind : SingularityKind
    message : str
        One plain-language sentence.
    basis : ndarray, shape (d, r)
        Orthonormal columns spanning the subspace that proves the finding.
    space : str
        What ``basis`` lives in: ``"task twist"``, ``"joint rate"``,
        ``"active joint rate"`` or ``"constraint force"``.
    decision : RankDecision
        The rank decision behind the finding (tolerance and margin).
    details : dict
        Extra bases: for UNSTABLE ``"joint_motions"`` (joint rates, actuators
        locked, producing each basis direction); for HYPERSTATIC ``"actuated"``
        and ``"indeterminate"`` constraint-force bases.
    """

    kind: SingularityKind
    message: str
    basis: FloatArray
    space: str
    decision: RankDecision
    details: dict[str, FloatArray] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind.value,
            "message": self.message,
            "space": self.space,
            "dimension": int(self.basis.shape[1]),
            "basis": self.basis.T.tolist(),
            "details": {k: v.T.tolist() for k, v in self.details.items()},
            "decision": self.decision.to_dict(),
        }

    def report(self) -> str:
        """The finding in words with its directions and decision."""
        from .report import format_finding

        return format_finding(self)

    def __str__(self) -> str:
        return self.report()

    def _repr_html_(self) -> str:
        from .report import finding_html

        return finding_html(self)


@dataclass(frozen=True, eq=False)
class Statics:
    """Force balance for a task wrench (eqs. 12–18, 26), batched.

    ``[τ; 0] = J_Tᵀ f_T + J_Cᵀ f_C`` (eq. 16) with ``f_T`` the wrench the
    mechanism exerts at the task frame.

    Attributes
    ----------
    f_T : ndarray, shape (*batch, m)
        The task wrench asked for.
    tau : ndarray, shape (*batch, n_a)
        Actuator torques of least (weighted) norm balancing the resisted part of
        ``f_T``; in the order of ``active``.
    f_C : ndarray, shape (*batch, k)
        Constraint (internal) forces that go with ``tau``.
    unresisted : ndarray, shape (*batch, m)
        Part of ``f_T`` along the unstable directions, which no torque can
        balance (eq. 26); zero away from unstable singularities.
    residual : ndarray, shape (*batch,)
        Norm of the violation of eq. (16) by ``(tau, f_C)`` and the resisted part.
    n_indeterminate : ndarray of int, shape (*batch,)
        Dimension of the internal forces left free (``N(J_Cpᵀ)``); add any
        combination ``f_C + Y c`` with ``tau + J_Caᵀ Y c`` (see
        :attr:`Analysis.internal_forces`).
    """

    f_T: FloatArray
    tau: FloatArray
    f_C: FloatArray
    unresisted: FloatArray
    residual: FloatArray
    n_indeterminate: NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class ForceSolution:
    """Task and constraint forces produced by given actuator torques, batched.

    Attributes
    ----------
    tau : ndarray, shape (*batch, n_a)
    f_T : ndarray, shape (*batch, m)
        Least-norm task wrench balancing ``tau``.
    f_C : ndarray, shape (*batch, k)
    residual : ndarray, shape (*batch,)
        Norm of the part of ``[τ; 0]`` that no ``(f_T, f_C)`` balances (the
        mechanism would accelerate).
    n_indeterminate : ndarray of int, shape (*batch,)
        Dimension of the ``(f_T, f_C)`` combinations that need no torque (task
        forces along unmanipulable directions, redundant-constraint forces).
    decision : RankDecision
    """

    tau: FloatArray
    f_T: FloatArray
    f_C: FloatArray
    residual: FloatArray
    n_indeterminate: NDArray[np.intp]
    decision: RankDecision


@dataclass(frozen=True, eq=False)
class InternalForces:
    """Bases of the hyperstatic internal forces of one configuration, in
    constraint-force space (``k``-dimensional, the rows of ``J_C``).

    Attributes
    ----------
    all : ndarray, shape (k, h)
        Orthonormal basis of ``N(J_Cpᵀ)``: the constraint forces the task load does
        not determine; ``h`` is :attr:`Analysis.n_hyperstatic`.
    actuated : ndarray, shape (k, a)
        Orthonormal basis of those the actuator torques produce and control
        (``J_Caᵀ f_C ≠ 0``); ``a`` is :attr:`Analysis.n_infeasible_active`.
    indeterminate : ndarray, shape (k, h - a)
        Orthonormal basis of ``N(J_Cᵀ)``: not fixed even by the torques (redundant
        constraints); ``h - a`` equals :attr:`Analysis.n_redundant_constraints`
        (a separate rank decision) except within the tolerance of a decision.
        ``actuated`` and ``indeterminate`` are orthogonal and together span ``all``.
    """

    all: FloatArray
    actuated: FloatArray
    indeterminate: FloatArray

    def __post_init__(self) -> None:
        for a in (self.all, self.actuated, self.indeterminate):
            a.setflags(write=False)


def _rowwise_orth(a: FloatArray) -> FloatArray:
    """Orthonormal basis of the range of a full-column-rank ``a`` (k, h) by Householder
    QR of its rows sorted by decreasing size, which is row-wise backward stable (Cox &
    Higham): each row keeps its own relative accuracy however different the rows'
    magnitudes (constraint rows in very different units)."""
    order = np.argsort(-np.max(np.abs(a), axis=1, initial=0.0), kind="stable")
    q, _ = np.linalg.qr(a[order])
    out = np.empty_like(q)
    out[order] = q
    return out


def _broadcast_inputs(j_c: FloatArray, j_t: FloatArray) -> tuple[FloatArray, FloatArray]:
    if j_c.shape[-1] != j_t.shape[-1]:
        raise InputError(
            f"J_C and J_T must have the same number of columns (one per joint); "
            f"got J_C with {j_c.shape[-1]} and J_T with {j_t.shape[-1]}"
        )
    try:
        batch = np.broadcast_shapes(j_c.shape[:-2], j_t.shape[:-2])
    except ValueError as exc:
        raise InputError(
            f"J_C and J_T batch shapes {j_c.shape[:-2]} and {j_t.shape[:-2]} do not broadcast"
        ) from exc
    check_array_size((*batch, *j_c.shape[-2:]), "J_C broadcast with J_T")
    check_array_size((*batch, *j_t.shape[-2:]), "J_T broadcast with J_C")
    return (np.broadcast_to(j_c, (*batch, *j_c.shape[-2:])),
            np.broadcast_to(j_t, (*batch, *j_t.shape[-2:])))


class Analysis:
    """Everything Section III says about one mechanism at one configuration (or a
    batch of them). Create with :func:`analyze`. Immutable; computed lazily."""

    def __init__(
        self,
        J_C: FloatArray | None,
        J_T: FloatArray,
        active: NDArray[np.intp],
        *,
        active_weight: FloatArray | None,
        task_weight: FloatArray | None,
        rtol: float,
        task_labels: tuple[str, ...] | None,
        kind: tuple[str, str] = ("velocity", "force"),
        structure: ChainStructure | str | None = "auto",
        system: Any = None,
        blocks: ChainBlocks | None = None,
    ) -> None:
        self._system = system
        # J_C may be None when the block form is given: it is scattered from the blocks
        # the first time something needs the dense matrix (never on the regular path)
        self._jc = None if J_C is None else _kept(J_C)
        self._blocks = blocks
        self._J_T = _kept(J_T)
        if J_C is None:
            if blocks is None:
                raise TypeError("Analysis needs J_C or its blocks")
            k_, n = blocks.shape
        else:
            k_, n = J_C.shape[-2:]
        self._k: int = int(k_)
        self._active = _ro(active)
        self._passive = _ro(np.setdiff1d(np.arange(n), active).astype(np.intp))
        self._wa = None if active_weight is None else _ro(active_weight)
        self._wt = None if task_weight is None else _ro(task_weight)
        self._rtol = rtol
        self._labels = task_labels
        self._kind = kind
        self._structure_arg = structure
        self._frozen = True

    def __setattr__(self, name: str, value: object) -> None:
        if getattr(self, "_frozen", False):
            raise AttributeError(f"Analysis is immutable; cannot set {name!r}")
        object.__setattr__(self, name, value)

    # ------------------------------------------------------------ inputs
    @property
    def _J_C(self) -> FloatArray:
        if self._jc is None:
            assert self._blocks is not None
            object.__setattr__(self, "_jc", _ro(self._blocks.dense()))
        assert self._jc is not None
        return self._jc

    @property
    def J_C(self) -> FloatArray:
        """Constraint Jacobian ``(*batch, k, n)``."""
        return self._J_C

    @property
    def J_T(self) -> FloatArray:
        """Task Jacobian ``(*batch, m, n)``."""
        return self._J_T

    @property
    def active(self) -> NDArray[np.intp]:
        """Active joint indices, in the order the rates and torques use."""
        return self._active

    @property
    def passive(self) -> NDArray[np.intp]:
        """Passive joint indices, ascending."""
        return self._passive

    @property
    def rtol(self) -> float:
        """Relative tolerance of every rank decision of this analysis."""
        return self._rtol

    @property
    def active_weight(self) -> FloatArray | None:
        return self._wa

    @property
    def task_weight(self) -> FloatArray | None:
        return self._wt

    @property
    def task_labels(self) -> tuple[str, ...] | None:
        return self._labels

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return tuple(self._J_T.shape[:-2])

    @property
    def shape(self) -> dict[str, int]:
        """Sizes: constraints ``k``, task components ``m``, joints ``n``, active
        ``n_a``, passive ``n_p``."""
        k, n = self._k, self._J_T.shape[-1]
        return {"k": k, "m": self._J_T.shape[-2], "n": n,
                "n_a": len(self._active), "n_p": len(self._passive)}

    def __getitem__(self, index: object) -> Analysis:
        if not self.batch_shape:
            raise IndexError("this Analysis is not batched")
        idx = index if isinstance(index, tuple) else (index,)
        return Analysis(
            np.array(self._J_C[idx]), np.array(self._J_T[idx]),
            self._active, active_weight=self._wa, task_weight=self._wt, rtol=self._rtol,
            task_labels=self._labels, kind=self._kind, structure=self._structure_arg,
            system=None if self._system is None else self._system[index],
        )

    @property
    def system(self) -> Any:
        """The :class:`~manipulability.system.System` analysed (``None`` for bare
        matrices): its contact blocks let the report show hyperstatic forces as contact
        wrenches, its name titles the report."""
        return self._system

    @cached_property
    def _structure(self) -> ChainStructure | None:
        """The chain structure of ``J_Cp`` the structured fast path eliminates by, or
        ``None`` (detected from the batch's structural zeros unless given)."""
        arg = self._structure_arg
        if not isinstance(arg, str):
            return arg
        if self._blocks is not None and isinstance(arg, str):
            return self._blocks.structure
        k, n_p = self._k, len(self._passive)
        if not self.batch_shape or k != n_p or k < MIN_CHAIN_ROWS:
            return None
        return detect_chains(pattern_of(self._J_C)[:, self._passive])

    # ----------------------------------------------------- scaled matrices
    @cached_property
    def _weights(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(L, L⁻ᵀ, R)`` with ``W_a = L Lᵀ`` and ``W_T = Rᵀ R`` (identities without weights)."""
        n_a = len(self._active)
        m = self._J_T.shape[-2]
        # W_a = L Lᵀ; scaled active rates β = Lᵀ θ̇_a. W_T = Rᵀ R; scaled task y = R v.
        lower = np.eye(n_a) if self._wa is None else np.linalg.cholesky(self._wa)
        upper = np.eye(m) if self._wt is None else np.linalg.cholesky(self._wt).T
        return lower, np.linalg.inv(lower).T, upper

    @cached_property
    def _scaling(self) -> _Scaling:
        lower, lower_inv_t, upper = self._weights
        perm = np.concatenate([self._active, self._passive])
        d = row_norms(self._J_C)
        jc, jt = _scaled_permuted(self._J_C, self._J_T, perm, len(self._active), lower_inv_t,
                                  upper, d)
        return _Scaling(L=lower, L_inv_t=lower_inv_t, R=upper, perm=perm, row_scale=d, jc=jc,
                        jt=jt)

    def _forces_to_original(self, f: FloatArray) -> FloatArray:
        """Constraint forces of the equilibrated rows (*batch, k) → the rows as given:
        ``J̃_C = D⁻¹ J_C`` carries ``f̃ = D f``, so ``f = D⁻¹ f̃``."""
        return f / self._scaling.row_scale

    def _joint_rates_to_original(self, x: FloatArray) -> FloatArray:
        """Scaled, permuted joint-rate columns (n, r) → original joint rates (n, r)."""
        s = self._scaling
        n_a = len(self._active)
        out = np.zeros_like(x)
        out[self._active] = s.L_inv_t @ x[:n_a]
        out[self._passive] = x[n_a:]
        return out

    # ------------------------------------------------------------ the engine
    @cached_property
    def _engine(self) -> _Engine:
        if not self.batch_shape:
            s = self._scaling
            return _general_engine(s.jc, s.jt, len(self._active), self._rtol)
        _, lower_inv_t, upper = self._weights
        blocks = self._blocks if self._structure is not None and (
            self._blocks is not None and self._structure is self._blocks.structure) else None
        return _batched_engine(self._jc if blocks is not None else self._J_C, self._J_T,
                               self._active, self._passive, lower_inv_t, upper, self._rtol,
                               self._structure, blocks, detect=self._structure_arg is not None)

    @property
    def _jcp(self) -> _JcpFactors:
        return self._engine.jcp

    @property
    def _motion(self) -> _MotionSide:
        return self._engine.motion

    @property
    def _force(self) -> _ForceSide:
        return self._engine.force

    @property
    def _bases(self) -> _Bases:
        """The factors behind the witnesses (one configuration only)."""
        bases = self._engine.bases
        if bases is None:
            raise RuntimeError("the witnesses' bases exist only for one configuration")
        return bases

    @cached_property
    def _f_c_per_task(self) -> FloatArray:
        s = self._scaling
        return _ro(_constraint_forces_per_task(s.jc, s.jt, len(self._active), self._engine))

    # ------------------------------------------------------------- results
    @cached_property
    def velocity_ellipsoid(self) -> Ellipsoid:
        """The velocity manipulability ellipsoid of definition (20) (eq. 25 where it
        holds), with the task weight as metric."""
        mo = self._motion
        axes = mo.axes_s if self._wt is None else np.linalg.solve(self._weights[2], mo.axes_s)
        return Ellipsoid._of(axes, mo.lengths, self._wt, self._kind[0], self._labels)

    @cached_property
    def force_ellipsoid(self) -> Ellipsoid:
        """The force manipulability ellipsoid (eq. 28): the wrenches ``f_T`` the
        actuators can balance with ``τᵀ W_a⁻¹ τ ≤ 1``; the polar of the velocity
        ellipsoid (same axes, reciprocal lengths)."""
        return self.velocity_ellipsoid.dual().with_kind(self._kind[1])

    @cached_property
    def jbar(self) -> FloatArray:
        """The manipulability Jacobian of eq. (24), ``J_Ta − J_Tp J_Cp⁺ J_Ca``,
        shape (*batch, m, n_a), in original units. Equals the ellipsoid's generator
        only where :attr:`closed_form_valid`."""
        lower, _, upper = self._weights
        jb = self._jcp.jbar_s @ lower.T
        if self._wt is not None:
            jb = np.linalg.solve(upper, jb)
        return _ro(jb)

    @cached_property
    def manipulability_jacobian(self) -> FloatArray:
        """The map from *feasible* active rates to task twists that the ellipsoid is
        the image of (``J_T P_N B⁺``, off the unstable directions), shape
        (*batch, m, n_a). Equal to :attr:`jbar` where the closed form is valid."""
        lower, _, upper = self._weights
        jb = self._motion.gp @ lower.T
        if self._wt is not None:
            jb = np.linalg.solve(upper, jb)
        return _ro(jb)

    @cached_property
    def closed_form_valid(self) -> NDArray[np.bool_]:
        """Whether eq. (24) is the ellipsoid's closed form: ``J_Cp`` of full column
        rank and every active rate feasible."""
        return _ro(np.asarray((self._jcp.d_p.rank == len(self._passive))
                              & (self._force.d_z.rank == 0)))

    @property
    def decisions(self) -> dict[str, RankDecision]:
        """Every rank decision of this analysis, by short name."""
        mo, c = self._motion, self._jcp
        return {"J_C": c.d_c, "J_Cp": c.d_p, "unstable": mo.d_u,
                "manipulability": mo.d_m, "actuated_internal": self._force.d_z}

    # --------------------------------------------------------- classification
    @cached_property
    def n_unstable(self) -> NDArray[np.intp]:
        """Number of unstable task directions, (*batch,)."""
        return _ro(np.asarray(self._motion.d_u.rank))

    @cached_property
    def n_degenerate(self) -> NDArray[np.intp]:
        """Number of degenerate (zero-length) velocity axes, (*batch,)."""
        return _ro(np.asarray(self.velocity_ellipsoid.n_degenerate))

    @cached_property
    def n_passive_internal(self) -> NDArray[np.intp]:
        """Dimension of passive motions with actuators locked and no task motion."""
        mo = self._motion
        return _ro(np.asarray(mo.dim_k - mo.d_u.rank))

    @cached_property
    def n_infeasible_active(self) -> NDArray[np.intp]:
        """Dimension of the active-rate combinations the constraints forbid."""
        return _ro(np.asarray(self._force.d_z.rank))

    @cached_property
    def n_hyperstatic(self) -> NDArray[np.intp]:
        """``dim N(J_Cpᵀ)``: internal forces not determined by the task load."""
        return _ro(np.asarray(self._k - self._jcp.d_p.rank))

    @cached_property
    def n_redundant_constraints(self) -> NDArray[np.intp]:
        """``dim N(J_Cᵀ)``: internal forces not determined even given the torques."""
        return _ro(np.asarray(self._k - self._jcp.d_c.rank))

    @property
    def is_unstable(self) -> NDArray[np.bool_]:
        return self.n_unstable > 0

    @property
    def is_unmanipulable(self) -> NDArray[np.bool_]:
        return self.n_degenerate > 0

    @property
    def has_passive_internal_motion(self) -> NDArray[np.bool_]:
        return self.n_passive_internal > 0

    @property
    def is_over_actuated(self) -> NDArray[np.bool_]:
        return self.n_infeasible_active > 0

    @property
    def is_hyperstatic(self) -> NDArray[np.bool_]:
        return self.n_hyperstatic > 0

    @property
    def has_redundant_constraints(self) -> NDArray[np.bool_]:
        return self.n_redundant_constraints > 0

    @property
    def is_under_constrained(self) -> NDArray[np.bool_]:
        k, n_p = self._k, len(self._passive)
        return np.full(self.batch_shape, k < n_p)

    @property
    def is_singular(self) -> NDArray[np.bool_]:
        """Unstable or unmanipulable (the two singularities of the paper's title)."""
        return self.is_unstable | self.is_unmanipulable

    # --------------------------------------------------------------- bases
    def _require_single(self, what: str) -> None:
        if self.batch_shape:
            raise InputError(f"{what} is defined per configuration; index the batch first "
                             f"(result[i]); batch shape is {self.batch_shape}")

    @cached_property
    def unstable_directions(self) -> FloatArray:
        """Orthonormal basis (m, u) of the task twists reachable with every actuator
        locked (original task coordinates)."""
        self._require_single("unstable_directions")
        u = int(self.n_unstable)
        basis: NDArray[Any] = self._bases.uu[:, :u]
        if self._wt is not None:
            basis = np.linalg.solve(self._scaling.R, basis)
        return _ro(orth(basis, rtol=0.0) if u else np.zeros((basis.shape[0], 0)))

    @cached_property
    def unstable_joint_motions(self) -> FloatArray:
        """Joint rates (n, u), every actuator locked, whose task twists span
        :attr:`unstable_directions` (column ``j`` produces direction ``j`` in the
        scaled coordinates)."""
        self._require_single("unstable_joint_motions")
        b = self._bases
        u = int(self.n_unstable)
        n_a = len(self._active)
        xp = b.ntp @ _t(b.vhu)[:, :u] / b.su[:u]
        x = np.concatenate([np.zeros((n_a, u)), xp], axis=0)
        return _ro(self._joint_rates_to_original(x))

    @cached_property
    def locked_motions(self) -> FloatArray:
        """Orthonormal basis (n, d) of joint rates with every actuator locked that
        the constraints allow (``[0; N(J_Cp)]``)."""
        self._require_single("locked_motions")
        rho = int(self._jcp.d_p.rank)
        n_a = len(self._active)
        xp = _t(self._bases.vhp)[:, rho:]
        x = np.concatenate([np.zeros((n_a, xp.shape[1])), xp], axis=0)
        return _ro(self._joint_rates_to_original(x))

    @cached_property
    def passive_internal_motions(self) -> FloatArray:
        """Orthonormal basis (n, d) of locked-actuator motions with no task motion."""
        self._require_single("passive_internal_motions")
        locked = self.locked_motions
        if locked.shape[1] == 0:
            return locked
        jt = self._J_T if self._wt is None else self._scaling.R @ self._J_T
        tm = jt @ locked
        _, s, vh = svd(tm)
        scale = float(self._motion.d_u.scale)
        r = int(np.sum(s > self._rtol * scale))
        return _ro(orth(locked @ vh[r:].T, rtol=0.0) if r < locked.shape[1]
                   else np.zeros((locked.shape[0], 0)))

    @cached_property
    def infeasible_active_rates(self) -> FloatArray:
        """Orthonormal basis (n_a, d) of ``R(J_Caᵀ N(J_Cpᵀ))``, in the order of
        ``active``: the Euclidean complement of the feasible active rates (every
        feasible rate is orthogonal to it) and, read as torques, the actuator torques
        that only load the constraints (they do no work on any feasible motion).
        Independent of the weights."""
        self._require_single("infeasible_active_rates")
        zeta = int(self._force.d_z.rank)
        y = self._bases.up[:, int(self._jcp.d_p.rank):]
        jca = np.asarray(self._J_C[:, self._active]) / self._scaling.row_scale[:, None]
        u, _, _ = svd(jca.T @ y)
        return _ro(np.ascontiguousarray(u[:, :zeta]))

    @cached_property
    def internal_forces(self) -> InternalForces:
        """Bases of the hyperstatic internal forces (constraint-force space, k-dim):
        ``all`` (``N(J_Cpᵀ)``), ``actuated`` (those the actuator torques produce and
        control: ``J_Caᵀ f_C ≠ 0``) and ``indeterminate`` (``N(J_Cᵀ)``: not fixed even
        by the torques); see :class:`InternalForces`."""
        self._require_single("internal_forces")
        rho = int(self._jcp.d_p.rank)
        y = self._bases.up[:, rho:]                 # N(J̃_Cpᵀ), equilibrated rows
        zeta = int(self._force.d_z.rank)
        uz, _, _ = svd(y.T @ self._scaling.jc[:, : len(self._active)])
        h = y.shape[1]
        if h == 0 or not np.any(self._scaling.row_scale != 1.0):
            act, ind = y @ uz[:, :zeta], y @ uz[:, zeta:]
            return InternalForces(all=_ro(y), actuated=_ro(act), indeterminate=_ro(ind))
        # back to the rows as given (f = D⁻¹ f̃): N(J_Cpᵀ) and N(J_Cᵀ) map by D⁻¹; the
        # actuated forces are the orthogonal complement of the indeterminate ones in it
        d = self._scaling.row_scale[:, None]
        q_all = _rowwise_orth(y / d)
        q_ind = _rowwise_orth((y @ uz[:, zeta:]) / d)
        uc, _, _ = svd(q_all.T @ q_ind)
        ind = q_all @ uc[:, : h - zeta]
        act = q_all @ uc[:, h - zeta:]
        return InternalForces(all=_ro(np.ascontiguousarray(q_all)), actuated=_ro(act),
                              indeterminate=_ro(ind))

    @cached_property
    def singularities(self) -> tuple[Finding, ...]:
        """Every finding of Section III for this configuration, with its witnesses."""
        self._require_single("singularities")
        mo = self._motion
        out: list[Finding] = []
        k, n_p = self._k, len(self._passive)
        m = self._J_T.shape[-2]
        u = int(self.n_unstable)
        if u:
            out.append(Finding(
                SingularityKind.UNSTABLE,
                f"unstable: the task frame can move in {u} direction(s) with every actuator "
                "locked, and task forces along them cannot be resisted (eq. 26)",
                self.unstable_directions, "task twist", mo.d_u,
                {"joint_motions": self.unstable_joint_motions}))
        d = int(self.n_degenerate)
        if d:
            e = self.velocity_ellipsoid
            basis = orth(np.asarray(e.axes)[:, m - d:], rtol=0.0)
            n_feasible = len(self._active) - int(self.n_infeasible_active)
            structural = n_feasible < m - u
            extra = (f"; structurally so: only {n_feasible} feasible active rate(s) for "
                     f"{m - u} bounded task component(s), so restrict the task components"
                     if structural else "")
            out.append(Finding(
                SingularityKind.UNMANIPULABLE,
                f"unmanipulable: the task frame cannot move in {d} direction(s) (degenerate "
                f"velocity ellipsoid; task forces along them need no actuator torque){extra}",
                basis, "task twist", mo.d_m))
        pim = int(self.n_passive_internal)
        if pim:
            out.append(Finding(
                SingularityKind.PASSIVE_INTERNAL_MOTION,
                f"passive internal motion: {pim} motion(s) of the passive joints with every "
                "actuator locked and no task motion (like a leg spinning about its own axis)",
                self.passive_internal_motions, "joint rate", self._jcp.d_p))
        inf = int(self.n_infeasible_active)
        if inf:
            out.append(Finding(
                SingularityKind.OVER_ACTUATED,
                f"over-actuated: the constraints forbid {inf} combination(s) of active rates "
                "(every feasible rate is orthogonal to the basis), so the ellipsoid is taken "
                "over the feasible active rates only; actuator torques in the span of the "
                "basis only load the constraints",
                self.infeasible_active_rates, "active joint rate / torque", self._force.d_z))
        h = int(self.n_hyperstatic)
        if h:
            forces = self.internal_forces
            na_ = forces.actuated.shape[1]
            ni_ = forces.indeterminate.shape[1]
            out.append(Finding(
                SingularityKind.HYPERSTATIC,
                f"hyperstatic: {h} internal force(s) are not determined by the task load "
                f"(N(J_Cpᵀ) ≠ 0); the actuators control {na_} of them and {ni_} stay "
                "indeterminate even given the actuator torques (redundant constraints)",
                forces.all, "constraint force", self._jcp.d_p,
                {"actuated": forces.actuated, "indeterminate": forces.indeterminate}))
        if k < n_p:
            out.append(Finding(
                SingularityKind.UNDER_CONSTRAINED,
                f"under-constrained: J_Cp is fat ({k} constraint(s) for {n_p} passive joint(s)), "
                "so the passive joints can move with every actuator locked",
                self.locked_motions, "joint rate", self._jcp.d_p))
        return tuple(out)

    @property
    def kinds(self) -> frozenset[SingularityKind]:
        """The set of finding kinds (unbatched)."""
        return frozenset(f.kind for f in self.singularities)

    # --------------------------------------------------------------- statics
    def _common_batch(self, name: str, x: FloatArray) -> tuple[int, ...]:
        try:
            return tuple(np.broadcast_shapes(x.shape[:-1], self.batch_shape))
        except ValueError:
            raise InputError(f"{name} batch shape {x.shape[:-1]} does not broadcast with the "
                             f"analysis batch shape {self.batch_shape}") from None

    def statics(self, f_T: ArrayLike) -> Statics:
        """Actuator torques and constraint forces balancing a task wrench (eqs. 12–18).

        Parameters
        ----------
        f_T : array_like, shape (*batch, m)
            Wrench the mechanism exerts at the task frame (eq. 16 sign convention).
        """
        m = self._J_T.shape[-2]
        f = check_vector(f_T, "f_T", size=m)
        out_batch = self._common_batch("f_T", f)
        s, mo, fo, c = self._scaling, self._motion, self._force, self._jcp
        n_a = len(self._active)
        f_s = np.linalg.solve(_t(s.R), f[..., None])[..., 0]
        f_s = np.broadcast_to(f_s, (*out_batch, m))
        unres_s = (mo.u_inf @ (_t(mo.u_inf) @ f_s[..., None]))[..., 0]
        res_s = f_s - unres_s
        jca, jcp = s.jc[..., :n_a], s.jc[..., n_a:]
        jtp = s.jt[..., n_a:]
        f_c0 = -(self._f_c_per_task @ res_s[..., None])[..., 0]
        tau0 = (_t(c.jbar_s) @ res_s[..., None])[..., 0]
        # least-norm torque: remove the components that only load the constraints
        zeta = fo.d_z.rank
        rows = column_mask(zeta, n_a, null=False)[..., :, None] * fo.vhz
        excess = (_t(rows) @ (rows @ tau0[..., None]))[..., 0]
        z_pinv = masked_pinv(fo.uz, fo.sz, fo.vhz, zeta)
        w = -(_t(z_pinv) @ excess[..., None])[..., 0]
        f_c = f_c0 + (c.y_m @ w[..., None])[..., 0]
        tau_s = tau0 - excess
        lhs_a = (_t(s.jt[..., :n_a]) @ res_s[..., None])[..., 0] + (_t(jca) @ f_c[..., None])[..., 0]
        lhs_p = (_t(jtp) @ res_s[..., None])[..., 0] + (_t(jcp) @ f_c[..., None])[..., 0]
        residual = frobenius(np.concatenate([lhs_a - tau_s, lhs_p], axis=-1)[..., None, :])
        tau = (s.L @ tau_s[..., None])[..., 0]
        unres = (_t(s.R) @ unres_s[..., None])[..., 0]
        return Statics(_ro(f), _ro(tau), _ro(self._forces_to_original(f_c)), _ro(unres),
                       _ro(residual), _ro(np.asarray(self.n_hyperstatic)))

    def forces_from_torques(self, tau: ArrayLike) -> ForceSolution:
        """Task wrench and constraint forces produced by actuator torques ``tau``.

        Solves ``[τ; 0] = J_Tᵀ f_T + J_Cᵀ f_C`` in the least-norm sense.

        Parameters
        ----------
        tau : array_like, shape (*batch, n_a)
            In the order of ``active``.
        """
        n_a = len(self._active)
        t_in = check_vector(tau, "tau", size=n_a)
        self._common_batch("tau", t_in)
        s = self._scaling
        m, n = self._J_T.shape[-2], self._J_T.shape[-1]
        t_s = np.linalg.solve(s.L, t_in[..., None])[..., 0]
        rhs = np.zeros((*np.broadcast_shapes(t_s.shape[:-1], self.batch_shape), n))
        rhs[..., :n_a] = t_s
        q = np.concatenate([_t(s.jt), _t(s.jc)], axis=-1)
        u, sv, vh = svd(q)
        dec = decide_rank("rank of [J_Tᵀ J_Cᵀ]", sv, self._rtol)
        x = (masked_pinv(u, sv, vh, dec.rank) @ rhs[..., None])[..., 0]
        residual = frobenius(((q @ x[..., None])[..., 0] - rhs)[..., None, :])
        f_s, f_c = x[..., :m], x[..., m:]
        f_t = (_t(s.R) @ f_s[..., None])[..., 0]
        return ForceSolution(_ro(t_in), _ro(f_t), _ro(self._forces_to_original(f_c)),
                             _ro(residual),
                             _ro(np.asarray(q.shape[-1] - dec.rank)), dec)

    # -------------------------------------------------- internal / virtual
    @cached_property
    def virtual_velocity_ellipsoid(self) -> Ellipsoid:
        """Eq. (29): ``{J_C θ̇ : J_T θ̇ = 0, ‖θ̇_a‖ ≤ 1}`` (constraint-space, k-dim)."""
        return self._swapped.velocity_ellipsoid

    def internal_force_ellipsoid(self, *, task: str = "held") -> Ellipsoid:
        """Internal-force ellipsoid (constraint-force space, k-dim).

        Parameters
        ----------
        task : {"held", "unloaded"}
            ``"held"`` (default): eq. (30), the dual of eq. (29) — the task frame is
            held fixed and may react; the polar of :attr:`virtual_velocity_ellipsoid`.
            ``"unloaded"``: the task wrench is zero (``f_T = 0``), so only the
            hyperstatic forces ``N(J_Cpᵀ)`` are possible; lengths are infinite along
            ``N(J_Cᵀ)`` (forces needing no torque) and zero outside ``N(J_Cpᵀ)``.
        """
        if task == "held":
            return self._swapped.force_ellipsoid
        if task == "unloaded":
            return self._unloaded.force_ellipsoid
        raise InputError(f"unknown task {task!r}; expected one of: held, unloaded")

    @cached_property
    def _swapped(self) -> Analysis:
        return Analysis(np.asarray(self._J_T), np.asarray(self._J_C), self._active,
                        active_weight=self._wa, task_weight=None, rtol=self._rtol,
                        task_labels=None, kind=("virtual velocity", "internal force"))

    @cached_property
    def _unloaded(self) -> Analysis:
        n = self._J_T.shape[-1]
        empty = np.zeros((*self.batch_shape, 0, n))
        return Analysis(empty, np.asarray(self._J_C), self._active, active_weight=self._wa,
                        task_weight=None, rtol=self._rtol, task_labels=None,
                        kind=("constraint velocity", "internal force"))

    # ------------------------------------------------------------ reporting
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary of one configuration."""
        self._require_single("to_dict")
        return {
            "shape": self.shape,
            "active": [int(i) for i in self._active],
            "rtol": self._rtol,
            "velocity_ellipsoid": _ellipsoid_dict(self.velocity_ellipsoid),
            "force_ellipsoid": _ellipsoid_dict(self.force_ellipsoid),
            "closed_form_valid": bool(self.closed_form_valid),
            "jbar": np.asarray(self.jbar).tolist(),
            "singularities": [f.to_dict() for f in self.singularities],
            "decisions": {k: d.to_dict() for k, d in self.decisions.items()},
        }

    def __repr__(self) -> str:
        sh = self.shape
        b = f", batch={self.batch_shape}" if self.batch_shape else ""
        return (f"Analysis(k={sh['k']}, m={sh['m']}, n={sh['n']}, n_a={sh['n_a']}, "
                f"n_p={sh['n_p']}{b})")

    def report(self, *, title: str = "", notes: tuple[str, ...] = (),
               load: ArrayLike | None = None) -> str:
        """The readable report (what ``print(result)`` shows): both ellipsoids, the
        structure and the singularities with their directions, the rank decisions and,
        with ``load`` (a task wrench ``f_T``), the statics.

        See :func:`manipulability.report.format_analysis`.
        """
        from .report import format_analysis

        statics = None if load is None else self.statics(load)
        sys_ = self._system
        name = str(getattr(sys_, "name", None) or "")
        if not title and name:
            desc = str(getattr(sys_, "description", None) or "")
            title = f"{name}: {desc}" if desc else name
        return format_analysis(self, title=title, notes=notes, statics=statics, system=sys_)

    def __str__(self) -> str:
        return self.report()

    def _repr_html_(self) -> str:
        from .report import analysis_html

        return analysis_html(self)



# ---------------------------------------------------------------------------- records
# The engines' state is held in frozen records whose fields say, in their metadata,
# what they are per configuration. Merging the engines' parts back into batch order
# (:func:`_merge`) and the tests read the roles, so a new field is batched, merged and
# checked the moment it is declared; a field declared without a role is refused.
_ROLE = "engine_role"
#: a per-configuration array (or RankDecision), batch dimensions leading; engines on
#: parts of a batch are scattered back into batch order field by field
_BATCHED = {_ROLE: "batched"}
#: kept only where the engine ran on one configuration (``None`` in a batched record)
_SINGLE = {_ROLE: "single"}
#: the same for every configuration of the batch
_SHARED = {_ROLE: "shared"}
#: a nested record, merged field by field
_PART = {_ROLE: "part"}
_ROLES = ("batched", "single", "shared", "part")


def _role(f: dataclasses.Field[Any]) -> str:
    return str(f.metadata[_ROLE])


@dataclass(frozen=True, eq=False, kw_only=True)
class _Record:
    """Base of the engines' records: every field has a role; arrays are read-only."""

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.metadata.get(_ROLE) not in _ROLES:
                raise TypeError(f"{type(self).__name__}.{f.name} has no engine role; declare "
                                "it with field(metadata=_BATCHED, _SINGLE, _SHARED or _PART)")
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                value.setflags(write=False)


@dataclass(frozen=True, eq=False, kw_only=True)
class _Scaling(_Record):
    """The weights as factors, and the Jacobians scaled by them, actives first.

    ``L`` (n_a, n_a) and ``R`` (m, m): ``W_a = L Lᵀ`` (scaled active rates
    ``β = Lᵀ θ̇_a``), ``W_T = Rᵀ R`` (scaled task ``y = R v``); ``L_inv_t = L⁻ᵀ``;
    ``perm`` (n,): the actives, then the passives. ``row_scale`` (*batch, k): the
    Euclidean norms ``D`` of the rows of ``J_C`` (1 for zero rows). ``jc`` (*batch, k, n)
    and ``jt`` (*batch, m, n): ``(D⁻¹ J_C)[..., perm]`` (rows equilibrated) and
    ``R J_T[..., perm]``, their active columns multiplied by ``L⁻ᵀ``."""

    L: FloatArray = field(metadata=_SHARED)
    L_inv_t: FloatArray = field(metadata=_SHARED)
    R: FloatArray = field(metadata=_SHARED)
    perm: NDArray[np.intp] = field(metadata=_SHARED)
    row_scale: FloatArray = field(metadata=_BATCHED)
    jc: FloatArray = field(metadata=_BATCHED)
    jt: FloatArray = field(metadata=_BATCHED)


@dataclass(frozen=True, eq=False, kw_only=True)
class _JcpFactors(_Record):
    """The ``J_Cp`` route (eq. 24, ``N(J_Cp)``, ``N(J_Cpᵀ)``), scaled coordinates.

    ``d_c``, ``d_p``: the rank decisions on ``J_C`` and ``J_Cp``; ``jbar_s``
    (*batch, m, n_a): eq. (24); ``y_m`` (*batch, k, k): the left singular vectors of
    ``J_Cp`` with its range columns zeroed (``N(J_Cpᵀ)`` in the others)."""

    d_c: RankDecision = field(metadata=_BATCHED)
    d_p: RankDecision = field(metadata=_BATCHED)
    jbar_s: FloatArray = field(metadata=_BATCHED)
    y_m: FloatArray = field(metadata=_BATCHED)


@dataclass(frozen=True, eq=False, kw_only=True)
class _MotionSide(_Record):
    """Definition (20) through ``N(J_C)``, scaled coordinates.

    ``d_u``: the rank of ``J_Tp`` on ``N(J_Cp)`` (unstable directions); ``d_m``: of
    the manipulability Jacobian off them; ``u_inf`` (*batch, m, m): an orthonormal
    basis of the unstable directions, then zero columns; ``gp`` (*batch, m, n_a):
    ``J_T P_N B⁺`` off the unstable directions; ``axes_s`` (*batch, m, m) and
    ``lengths`` (*batch, m): the velocity ellipsoid; ``dim_k`` (*batch,):
    ``dim N(J_Cp)``."""

    d_u: RankDecision = field(metadata=_BATCHED)
    d_m: RankDecision = field(metadata=_BATCHED)
    u_inf: FloatArray = field(metadata=_BATCHED)
    gp: FloatArray = field(metadata=_BATCHED)
    axes_s: FloatArray = field(metadata=_BATCHED)
    lengths: FloatArray = field(metadata=_BATCHED)
    dim_k: NDArray[np.intp] = field(metadata=_BATCHED)


@dataclass(frozen=True, eq=False, kw_only=True)
class _ForceSide(_Record):
    """``Z = N(J_Cpᵀ)ᵀ J_Ca`` (rows from ``y_m``): actuated internal forces and,
    dually, infeasible active rates.

    ``uz`` (*batch, k, k), ``sz`` (*batch, min(k, n_a)), ``vhz`` (*batch, n_a, n_a):
    its SVD; ``d_z``: its rank decision."""

    uz: FloatArray = field(metadata=_BATCHED)
    sz: FloatArray = field(metadata=_BATCHED)
    vhz: FloatArray = field(metadata=_BATCHED)
    d_z: RankDecision = field(metadata=_BATCHED)


@dataclass(frozen=True, eq=False, kw_only=True)
class _Bases(_Record):
    """Factors of one configuration behind the witnesses of its findings, scaled.

    ``up`` (k, k), ``vhp`` (n_p, n_p): singular vectors of ``J_Cp``; ``ntp``
    (n_p, n_p): ``vhpᵀ`` with its row-space columns zeroed (``N(J_Cp)``);
    ``jcp_pinv`` (n_p, k): ``J_Cp⁺``; ``uu`` (m, m), ``su``, ``vhu`` (n_p, n_p): the
    SVD of ``J_Tp N(J_Cp)``."""

    up: FloatArray = field(metadata=_SINGLE)
    vhp: FloatArray = field(metadata=_SINGLE)
    ntp: FloatArray = field(metadata=_SINGLE)
    jcp_pinv: FloatArray = field(metadata=_SINGLE)
    uu: FloatArray = field(metadata=_SINGLE)
    su: FloatArray = field(metadata=_SINGLE)
    vhu: FloatArray = field(metadata=_SINGLE)


@dataclass(frozen=True, eq=False, kw_only=True)
class _Engine(_Record):
    """Everything the engines computed for an analysis: the three sides, which
    configurations took the regular fast path (``regular``, (*batch,)), and for one
    configuration the :class:`_Bases` (``None`` when batched)."""

    jcp: _JcpFactors = field(metadata=_PART)
    motion: _MotionSide = field(metadata=_PART)
    force: _ForceSide = field(metadata=_PART)
    regular: NDArray[np.bool_] = field(metadata=_BATCHED)
    bases: _Bases | None = field(default=None, metadata=_SINGLE)


_D_NAMES = {
    "d_c": "rank of J_C",
    "d_p": "rank of J_Cp",
    "d_u": "rank of J_Tp on N(J_Cp) (task motion with every actuator locked)",
    "d_m": "rank of the manipulability Jacobian off the unstable directions",
    "d_z": "rank of J_Ca on the hyperstatic forces N(J_Cpᵀ)",
}


# ---------------------------------------------------------------------------- engines
def _spectral(a: FloatArray) -> FloatArray:
    return (np.linalg.norm(a, ord=2, axis=(-2, -1)) if a.shape[-1] and a.shape[-2]
            else np.zeros(a.shape[:-2]))


def _general_engine(jc: FloatArray, jt: FloatArray, n_a: int, rtol: float) -> _Engine:
    """Every quantity of the analysis, for any mechanism (the reference path).

    ``jc``, ``jt`` are scaled and permuted (actives first); for one configuration
    (no batch dimensions) the record keeps the :class:`_Bases` of the witnesses."""
    k, n = jc.shape[-2:]
    m = jt.shape[-2]
    n_p = n - n_a
    # J_Cp route: eq. (24), N(J_Cp) and the hyperstatic forces N(J_Cpᵀ)
    _, sc, vhc = svd(jc)
    d_c = decide_rank(_D_NAMES["d_c"], sc, rtol)
    jca, jcp = jc[..., :n_a], jc[..., n_a:]
    up, sp, vhp = svd(jcp)
    d_p = decide_rank(_D_NAMES["d_p"], sp, rtol, scale=d_c.scale)
    jcp_pinv = masked_pinv(up, sp, vhp, d_p.rank)
    jbar_s = jt[..., :n_a] - jt[..., n_a:] @ (jcp_pinv @ jca)
    ntp = _t(vhp) * column_mask(d_p.rank, n_p, null=True)[..., None, :]
    y_m = up * column_mask(d_p.rank, k, null=True)[..., None, :]
    c = _JcpFactors(d_c=d_c, d_p=d_p, jbar_s=jbar_s, y_m=y_m)
    # force side: the active-joint part of J_C on N(J_Cpᵀ). Its rank is the number of
    # actuated internal forces and, dually, of forbidden active-rate combinations: the
    # feasible active rates are N(N(J_Cpᵀ)ᵀ J_Ca) (one decision for both)
    uz, sz, vhz = svd(_t(y_m) @ jca)
    d_z = decide_rank(_D_NAMES["d_z"], sz, rtol, scale=d_c.scale)
    fo = _ForceSide(uz=uz, sz=sz, vhz=vhz, d_z=d_z)
    # motion side. 1. unstable directions: J_Tp on N(J_Cp), every actuator locked
    uu, su, vhu = svd(jt[..., n_a:] @ ntp)
    jt_scale = _spectral(jt)
    d_u = decide_rank(_D_NAMES["d_u"], su, rtol, scale=jt_scale)
    u_inf = uu * column_mask(d_u.rank, m, null=False)[..., None, :]
    # 2. definition (20) through the null space N of J_C: θ̇ = N ξ, θ̇_a = N_a ξ; the
    # range of N_a is the set of feasible active rates, of dimension n_a − rank(d_z)
    null = _t(vhc) * column_mask(d_c.rank, n, null=True)[..., None, :]
    ub, sb, vhb = svd(null[..., :n_a, :])
    g = jt @ (null @ masked_pinv(ub, sb, vhb, n_a - d_z.rank))
    mo = _bounded_part(g, u_inf, d_u, rtol, jt_scale, np.asarray(n_p - d_p.rank))
    bases = None if jc.ndim > 2 else _Bases(up=up, vhp=vhp, ntp=ntp, jcp_pinv=jcp_pinv,
                                            uu=uu, su=su, vhu=vhu)
    return _Engine(jcp=c, motion=mo, force=fo, regular=np.zeros(jc.shape[:-2], dtype=bool),
                   bases=bases)


def _bounded_part(g: FloatArray, u_inf: FloatArray, d_u: RankDecision, rtol: float,
                  jt_scale: FloatArray, dim_k: NDArray[np.intp]) -> _MotionSide:
    """Axes and lengths of ``g(ball) + range(u_inf)``, with the unmanipulable decision.

    The decision's scale is ``σ_max(J_T)``, the matrix the ellipsoid comes from —
    not ``σ_max(G)``, which near an unstable singularity is amplified by
    ``1/σ_min(J_Cp)`` and would hide ordinary axes under its threshold — raised to
    the round-off floor of ``G`` (``100 p ε σ_max(G) / rtol``, ``p`` its larger
    dimension), below which no singular value of ``G`` is meaningful."""
    m = g.shape[-2]
    gp = g - u_inf @ (_t(u_inf) @ g)
    s_gp = (np.linalg.svd(gp, compute_uv=False) if gp.size
            else np.zeros((*gp.shape[:-2], 0)))
    g_max = s_gp[..., 0] if s_gp.shape[-1] else np.zeros(s_gp.shape[:-1])
    floor = 100.0 * max(gp.shape[-2:], default=1) * np.finfo(float).eps
    scale = np.maximum(jt_scale, g_max * floor / rtol) if rtol > 0 else jt_scale
    d_m = decide_rank(_D_NAMES["d_m"], s_gp, rtol, scale=scale)
    axes_s, lengths = _stacked_axes(g, u_inf, d_u.rank, 0.0)
    n_fin = np.minimum(d_m.rank, m - d_u.rank)
    lengths = np.where(np.arange(m) >= (d_u.rank + n_fin)[..., None], 0.0, lengths)
    return _MotionSide(d_u=d_u, d_m=d_m, u_inf=u_inf, gp=gp, axes_s=axes_s, lengths=lengths,
                       dim_k=dim_k)


#: A fast path's rank decision stands only where it is clear of the threshold by at
#: least this factor (after the slack of its bounds); otherwise the configuration goes
#: to the general engine.
FAST_PATH_MARGIN = 100.0
#: The velocity ellipsoid of a regular configuration comes from the eigen-decomposition
#: of the Gram matrix ``J̄ J̄ᵀ`` (m ≤ :data:`GRAM_MAX_M`) only where ``J̄`` has a
#: condition number below this: forming ``J̄ J̄ᵀ`` squares it, and the lengths keep a
#: relative accuracy of about ``m ε κ²`` (≤ 1e-10 here); elsewhere ``J̄``'s SVD.
GRAM_MAX_COND = 300.0
GRAM_MAX_M = 6
#: The dense regular path works on this many configurations at a time
#: (:func:`_dense_regular`): a chunk of the paper's 36 × 42 ``J_C`` is 3 MB, so the
#: chunk's copies and its inverses stay in the cache
DENSE_CHUNK = 256
#: Gram matrices up to this size are decomposed by the batch-last Jacobi solver
#: (:func:`manipulability.linalg.gram_eigh_batch_last`) on the numpy path, larger ones
#: by one batched LAPACK call (``docs/theory.md``, "The serial path")
JACOBI_MAX_M = 3


def row_norms(j_c: FloatArray) -> FloatArray:
    """The Euclidean norms ``D`` of the rows of a stack ``(*batch, k, n)`` → ``(*batch, k)``,
    1 for zero rows, without overflow or underflow (rows of huge or tiny entries are
    rescaled by their largest entry first). The engines decide on ``D⁻¹ J_C``: every rank
    decision is then invariant to scaling individual constraint rows
    (``docs/theory.md``, "Rank decisions that do not depend on units")."""
    # one contiguous reduction per row: the same bits whatever the batch and layout
    n = j_c.shape[-1]
    rows = j_c.reshape(-1, n)
    acc = np.empty(rows.shape[0])
    step = 1 << 15
    with np.errstate(over="ignore", under="ignore"):
        for s in range(0, rows.shape[0], step):
            part = np.ascontiguousarray(rows[s:s + step])
            np.sum(part * part, axis=-1, out=acc[s:s + step])
        d = np.sqrt(acc).reshape(j_c.shape[:-1])
    tiny = np.sqrt(np.finfo(float).tiny) * 1e10
    bad = ~(d > tiny) | ~np.isfinite(d)
    if bad.any():
        rows = j_c[bad]
        amax = np.max(np.abs(rows), axis=-1) if rows.shape[-1] else np.zeros(rows.shape[0])
        safe = np.where(amax > 0, amax, 1.0)
        d[bad] = np.where(amax > 0, amax * np.linalg.norm(rows / safe[:, None], axis=-1), 1.0)
    return d


def _scaled_permuted(j_c: FloatArray, j_t: FloatArray, perm: NDArray[np.intp], n_a: int,
                     lower_inv_t: FloatArray, upper: FloatArray,
                     d: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(D⁻¹ J_C)[..., perm]`` and ``R J_T[..., perm]``, active columns times ``L⁻ᵀ``
    (``d``: the row norms :func:`row_norms`)."""
    jc = j_c[..., perm] / d[..., None]
    jt = np.array(j_t[..., perm])
    jc[..., :n_a] = jc[..., :n_a] @ lower_inv_t
    jt[..., :n_a] = jt[..., :n_a] @ lower_inv_t
    return jc, upper @ jt


def _batched_engine(j_c: FloatArray | None, j_t: FloatArray, active: NDArray[np.intp],
                    passive: NDArray[np.intp], lower_inv_t: FloatArray, upper: FloatArray,
                    rtol: float, structure: ChainStructure | None,
                    blocks: ChainBlocks | None = None, *, detect: bool = True) -> _Engine:
    """The batched records: fast paths for *regular* configurations, the general engine
    for the others (per-configuration dispatch).

    A configuration is regular when ``J_Cp`` is square and of full rank (so
    ``N(J_Cpᵀ) = {0}`` and every active rate is feasible): then
    ``N(J_C) = range [I; −J_Cp⁻¹ J_Ca]`` and definition (20) is exactly eq. (24). A
    fast path proves regularity from its own factorisation — a lower bound of
    ``σ_min(J_Cp)`` against an upper bound of ``σ_max(J_C)``, clear of the threshold
    by :data:`FAST_PATH_MARGIN` — and everything else follows from ``J̄_T``:

    * no constraints and no passive joints (serial): ``J̄_T = J_Ta``;
    * a chain structure (:mod:`manipulability.structure`): on the block form
      (:class:`~manipulability.blocks.ChainBlocks`, the System's or gathered from
      ``J_C``), each chain's passive joints eliminated by an LU of its block, then one
      system of the size of the shared columns (a Schur complement),
      :mod:`manipulability._blockelim` or its compiled twin;
    * otherwise one LAPACK inverse of ``J_Cp`` per configuration, the batch in
      chunks (:func:`_dense_regular`);
    * ``J_Cp`` wide (``k < n_p``, passive internal motions): the same machinery on the
      square problem left when ``n_p − k`` internal columns are treated as active
      (:mod:`manipulability._internal`, :func:`_internal_parts`), where it proves
      ``J_Cp`` of full row rank and the internal motions invisible to the task
      (``detect``: whether that square problem's chain structure may be detected).

    Configurations a fast path cannot prove regular go to the general engine, on the
    original matrices: their records are the oracle's, bit for bit.
    """
    batch = j_t.shape[:-2]
    m, n = j_t.shape[-2:]
    if j_c is None:
        assert blocks is not None, "the engine needs J_C or its blocks"
        k = blocks.shape[0]
    else:
        k = j_c.shape[-2]
    n_a, n_p = len(active), len(passive)
    count = int(np.prod(batch))
    jc2 = None if j_c is None else j_c.reshape(count, k, n)
    jt2 = j_t.reshape(count, m, n)
    if k == 0 and n_p == 0 and count:
        return _merge([(np.arange(count), _serial_engine(jt2, active, lower_inv_t, upper, rtol))],
                      count, batch)
    parts: list[tuple[NDArray[np.intp], _Engine]] = []
    fast = np.zeros(count, dtype=bool)
    if k == n_p and count:
        jbar, inv_bound, jc_fro, jt_scale, eig = _regular_solve(
            jc2, jt2, active, passive, lower_inv_t, upper, structure, blocks)
        fast, d_c, d_p = _proved_regular(inv_bound, jc_fro, k, rtol)
        idx = np.flatnonzero(fast)
        if idx.size:
            sub = _take_decision
            parts.append((idx, _regular_records(_take(jbar, idx), sub(d_c, idx),
                                                sub(d_p, idx), _take(jt_scale, idx), rtol, k,
                                                n_p, _take_eig(eig, idx))))
    elif 0 < k < n_p and count:
        # J_Cp wide: passive internal motions (module _internal)
        for idx, part in _internal_parts(jc2, jt2, active, passive, lower_inv_t, upper, rtol,
                                         k=k, detect=detect, blocks=blocks):
            fast[idx] = True
            parts.append((idx, part))
    irr = np.flatnonzero(~fast)
    if irr.size or count == 0:
        perm = np.concatenate([active, passive])
        if jc2 is None:
            assert blocks is not None
            jci = blocks.take(irr).dense().reshape(len(irr), k, n)
        else:
            jci = jc2[irr]
        jc_s, jt_s = _scaled_permuted(jci, jt2[irr], perm, n_a, lower_inv_t, upper,
                                      row_norms(jci))
        parts.append((irr, _general_engine(jc_s, jt_s, n_a, rtol)))
    return _merge(parts, count, batch)


def _regular_solve(jc2: FloatArray | None, jt2: FloatArray, active: NDArray[np.intp],
                   passive: NDArray[np.intp], lower_inv_t: FloatArray, upper: FloatArray,
                   structure: ChainStructure | None, blocks: ChainBlocks | None, *,
                   eig_cols: int | None = None
                   ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray,
                              tuple[FloatArray, FloatArray] | None]:
    """``(J̄_T, bound of ‖J̃_Cp⁻¹‖₂, ‖J̃_C‖_F, σ_max(J_T), eig)`` of a flat batch with a
    square ``J_Cp``, scaled (``R J̄_T L⁻ᵀ``; the bound ``inf`` or NaN where the
    elimination broke down or ``J̄_T`` is not finite): chain by chain on the block
    form where a structure is given (:mod:`manipulability._blockelim`, or its compiled twin
    :func:`manipulability._compiled.block_regular` for one class of chains and
    ``m ≤`` :data:`GRAM_MAX_M`), else :func:`_dense_regular`. ``eig``: where the
    compiled twin ran, the eigenvalues (descending) and eigenvectors of the Gram
    matrix of ``J̄_T``'s first ``eig_cols`` columns (all by default), fresh arrays;
    else None."""
    n_a = len(active)
    m = jt2.shape[-2]
    if structure is None:
        assert jc2 is not None
        jbar, inv_bound, jc_fro, jt_scale = _dense_regular(jc2, jt2, active, passive,
                                                           lower_inv_t, upper)
        return jbar, _unproved_where_infinite(jbar, inv_bound), jc_fro, jt_scale, None
    weighted_a = not np.array_equal(lower_inv_t, np.eye(n_a))
    weighted_t = not np.array_equal(upper, np.eye(m))
    # ‖D⁻¹ J_Ca L⁻ᵀ‖_F ≤ ‖D⁻¹ J_Ca‖_F ‖L⁻ᵀ‖₂ (equality without weights)
    la = float(np.linalg.norm(lower_inv_t, 2)) if weighted_a else 1.0
    if (_compiled.enabled() and 0 < m <= GRAM_MAX_M and len(passive) and jt2.shape[0]
            and (len(blocks.classes) if blocks is not None else len(structure.classes())) == 1):
        if blocks is None:
            assert jc2 is not None
            blocks = ChainBlocks.from_dense(jc2, active, passive, structure)
        jbar, inv_bound, sq_p, sq_a, jt_scale, w, v = _compiled.block_regular(
            blocks, jt2, lower_inv_t, upper, weighted_a=weighted_a, weighted_t=weighted_t,
            eig_cols=eig_cols)
        return jbar, inv_bound, np.sqrt(sq_p + sq_a * la * la), jt_scale, (w, v)
    unweighted = not (weighted_a or weighted_t)
    if len(passive) and unweighted:
        jt_scale = _spectral_pair(jt2, jt2[..., :0])       # σ_max(J_T), no gathers
    else:
        jt_scale = _task_scale(jt2, active, passive, lower_inv_t, upper)
    # the block form: chain by chain, never the dense J_Cp (module _blockelim)
    if blocks is None:
        assert jc2 is not None
        blocks = ChainBlocks.from_dense(jc2, active, passive, structure)
    jbar, inv_bound, sq_p, sq_a = _blockelim.regular_solve(blocks, jt2)
    if not unweighted:      # (configurations it could not eliminate: not finite)
        with np.errstate(invalid="ignore", over="ignore"):
            jbar = upper @ jbar @ lower_inv_t
    return (jbar, _unproved_where_infinite(jbar, inv_bound), np.sqrt(sq_p + sq_a * la * la),
            jt_scale, None)


def _unproved_where_infinite(jbar: FloatArray, bound: FloatArray) -> FloatArray:
    """``bound``, ``inf`` where ``J̄_T`` (count, m, n_a) has an entry that is not finite
    (an overflow): such a configuration is not proved (the compiled twin marks them
    in its kernel)."""
    return np.where(np.all(np.isfinite(jbar), axis=(-2, -1)), bound, np.inf)


def _task_scale(jt2: FloatArray, active: NDArray[np.intp], passive: NDArray[np.intp],
                lower_inv_t: FloatArray, upper: FloatArray) -> FloatArray:
    """``σ_max(R [J_Ta L⁻ᵀ | J_Tp])`` of a flat batch, in blocks of the batch-last
    Jacobi solver's size (:data:`manipulability.linalg._EIG_BLOCK`): the same bits as
    the whole batch at once, without its gathered copies."""
    count = jt2.shape[0]
    out = np.empty(count)
    for s in range(0, count, _EIG_BLOCK):
        t = jt2[s:s + _EIG_BLOCK]
        out[s:s + _EIG_BLOCK] = _spectral_pair(upper @ (t[..., active] @ lower_inv_t),
                                               upper @ t[..., passive])
    return out


def _dense_regular(jc2: FloatArray, jt2: FloatArray, active: NDArray[np.intp],
                   passive: NDArray[np.intp], lower_inv_t: FloatArray, upper: FloatArray, *,
                   chunk: int | None = None
                   ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(J̄_T, ‖J̃_Cp⁻¹‖_F, ‖J̃_C‖_F, σ_max(J_T))`` of a flat batch with a square dense
    ``J_Cp``
    (scaled: ``R J̄_T L⁻ᵀ``), :data:`DENSE_CHUNK` configurations at a time: the row
    norms, the gathers, the scaled copies and the inverse of one chunk stay in the
    cache, and the memory taken is the chunk's, not the batch's. Every configuration
    is computed on its own (row norms row by row, one LAPACK inverse per matrix), so
    the results are those of the whole batch at once, bit for bit, whatever
    ``chunk``."""
    count = jc2.shape[0]
    m, n_a = jt2.shape[-2], len(active)
    step = DENSE_CHUNK if chunk is None else max(1, int(chunk))
    cols_a, cols_p = as_index(active), as_index(passive)
    weighted_a = not np.array_equal(lower_inv_t, np.eye(n_a))
    weighted_t = not np.array_equal(upper, np.eye(m))
    jbar = np.empty((count, m, n_a))
    inv_fro = np.empty(count)
    jc_fro = np.empty(count)
    for s in range(0, count, step):
        e = min(count, s + step)
        c, t = jc2[s:e], jt2[s:e]
        inv_d = (1.0 / row_norms(c))[..., None]
        jcp = np.multiply(c[..., cols_p], inv_d)
        jca = np.multiply(c[..., cols_a], inv_d, order="C")
        if weighted_a:
            jca = jca @ lower_inv_t
        x, inv_fro[s:e], jc_fro[s:e] = _dense_solve(jcp, jca)
        jta = t[..., cols_a] @ lower_inv_t if weighted_a else t[..., cols_a]
        jtp = t[..., cols_p]
        if weighted_t:
            jta, jtp = upper @ jta, upper @ jtp
        np.add(jta, jtp @ x, out=jbar[s:e])
    return jbar, inv_fro, jc_fro, _task_scale(jt2, active, passive, lower_inv_t, upper)


def _internal_parts(jc2: FloatArray | None, jt2: FloatArray, active: NDArray[np.intp],
                    passive: NDArray[np.intp], lower_inv_t: FloatArray, upper: FloatArray,
                    rtol: float, *, k: int, detect: bool, rounds: int = 3,
                    blocks: ChainBlocks | None = None
                    ) -> list[tuple[NDArray[np.intp], _Engine]]:
    """The records of the configurations of a flat batch with a wide ``J_Cp``
    (``k < n_p``) proved of full row rank with invisible internal motions
    (:mod:`manipulability._internal`), with the flat indices they cover.

    The internal columns ``C`` are chosen on the first configuration of the batch; with
    ``C`` treated as active the passive block is square, :func:`_regular_solve` (chain
    by chain where the square problem has a chain structure, then the dense inverse
    for what that could not prove, then a new choice of ``C`` on the first
    configuration left; ``rounds`` solves at most) gives ``[J̄_X | M]``
    (``M = R J_Tp N``) and the bound of ``‖B̃⁻¹‖``, and a configuration is kept where :func:`_proved_regular`
    proves ``B`` nonsingular and ``M`` (:func:`manipulability._internal.invisible_bound`)
    and the ambiguity of eq. (24) are both below ``rtol · σ_max(J_T) /``
    :data:`FAST_PATH_MARGIN`. Its records are the regular path's with the unstable
    decision proved by ``u`` (its first singular value, the others NaN, so its margin
    is a lower bound) and ``dim N(J_Cp) = n_p − k``."""
    count, m, _ = jt2.shape
    n_a, n_p = len(active), len(passive)
    d = n_p - k

    def dense(idx: NDArray[np.intp]) -> FloatArray:
        if jc2 is not None:
            return _take(jc2, idx)
        assert blocks is not None
        return blocks.take(idx).dense()

    lit = np.zeros((n_a + d, n_a + d))
    lit[:n_a, :n_a] = lower_inv_t
    lit[n_a:, n_a:] = np.eye(d)
    out: list[tuple[NDArray[np.intp], _Engine]] = []
    todo = np.arange(count)
    choice: NDArray[np.intp] | None = None
    structure: ChainStructure | None
    structured = False
    for r in range(rounds):
        if not todo.size:
            break
        sq_blocks = None
        if r == 0 or not structured:
            # a (new) choice of the internal columns, on the first configuration left;
            # with the block form, the square problem keeps the chains' blocks
            # (_internal.square_blocks: no detection, no gathering)
            new = _internal.internal_columns(dense(todo[:1])[0][:, passive], k)
            if new is None or (choice is not None and np.array_equal(new, choice)):
                break
            if r == 0 and blocks is not None:
                sq_blocks = _internal.square_blocks(blocks, new)
            choice = new
            cols = passive[choice]
            act2 = np.concatenate([active, cols])
            pas2 = np.setdiff1d(passive, cols)
        jt_t = _take(jt2, todo)
        # the chain structure of the square problem first; then the dense inverse (a
        # tighter bound of ‖B̃⁻¹‖) for what it could not prove, with the same choice
        if sq_blocks is not None:
            structure = sq_blocks.structure
            jc_t = None
            if todo.shape[0] != count:
                sq_blocks = sq_blocks.take(todo)
        else:
            jc_t = dense(todo)
            structure = (detect_chains(pattern_of(jc_t[..., pas2]))
                         if detect and r == 0 and k >= MIN_CHAIN_ROWS else None)
        structured = structure is not None
        jbar2, inv_bound, jc_fro, jt_scale, eig = _regular_solve(
            jc_t, jt_t, act2, pas2, lit, upper, structure, sq_blocks, eig_cols=n_a)
        ok, d_c, d_p = _proved_regular(inv_bound, jc_fro, k, rtol)
        m_hat = jbar2[..., n_a:]
        u = _internal.invisible_bound(m_hat, jt_scale, inv_bound, k)
        with np.errstate(invalid="ignore", over="ignore"):
            limit = rtol * jt_scale / FAST_PATH_MARGIN
            ambiguity = frobenius(m_hat) * inv_bound * jc_fro
            ok &= (u <= limit) & (ambiguity <= limit)
        idx = np.flatnonzero(ok)
        if idx.size:
            sv = np.full((idx.size, min(m, n_p)), np.nan)
            sv[:, 0] = u[idx]
            scale = np.array(jt_scale[idx])
            d_u = RankDecision(_D_NAMES["d_u"], sv, scale, float(rtol), rtol * scale,
                               np.zeros(idx.size, dtype=np.intp))
            for a in (d_u.singular_values, d_u.scale, d_u.tol, d_u.rank):
                a.setflags(write=False)
            sub = _take_decision
            jbar_x = np.ascontiguousarray(_take(jbar2, idx)[:, :, :n_a])
            rec = _regular_records(jbar_x, sub(d_c, idx), sub(d_p, idx), scale, rtol, k, n_p,
                                   _take_eig(eig, idx), d_u=d_u, dim_k=d)
            out.append((todo[idx], rec))
        todo = todo[~ok]
    return out


def _serial_engine(jt: FloatArray, active: NDArray[np.intp], lower_inv_t: FloatArray,
                   upper: FloatArray, rtol: float) -> _Engine:
    """The records of a serial batch (no constraints, every joint active): regular by
    definition, ``J̄_T = J_Ta``, and for ``m ≤`` :data:`GRAM_MAX_M` one eigen-decomposition
    of the Gram matrix gives both ``σ_max(J_T)`` (the scale of the decisions) and the
    ellipsoid (:func:`_regular_motion`). No copy of ``J_T`` without weights."""
    count, m, n = jt.shape
    n_a = len(active)
    jta = jt if np.array_equal(active, np.arange(n)) else jt[..., active]
    if not np.array_equal(lower_inv_t, np.eye(n_a)):
        jta = jta @ lower_inv_t
    if not np.array_equal(upper, np.eye(m)):
        jta = upper @ jta
    eig = None
    if 0 < m <= GRAM_MAX_M:
        eig = _gram_eigh(jta)
        jt_scale = _sigma_from_gram(eig[0][:, 0], jta)
    else:
        jt_scale = _spectral(jta)
    d_c = decide_rank(_D_NAMES["d_c"], np.zeros((count, 0)), rtol)
    d_p = decide_rank(_D_NAMES["d_p"], np.zeros((count, 0)), rtol, scale=d_c.scale)
    return _regular_records(jta, d_c, d_p, jt_scale, rtol, 0, 0, eig if m <= n_a else None)


def _gram_eigh(g: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Eigenvalues (descending, (count, m)) and eigenvectors (columns, (count, m, m)) of
    the Gram matrices ``g gᵀ`` of a stack ``g`` (count, m, n), ``m ≤`` :data:`GRAM_MAX_M`:
    one batched LAPACK ``syevd`` (numpy), or the compiled Jacobi kernel
    (:func:`manipulability._compiled.gram_eigh`) where the compiled path is enabled.
    Both are backward stable: eigenvalue errors of order ``ε ‖g‖²``. Where the Gram
    matrix is not finite the eigenvalues are NaN; callers take the SVD of ``g`` wherever
    :func:`~manipulability.linalg.gram_usable` fails."""
    if _compiled.enabled():
        return _compiled.gram_eigh(g)
    if g.shape[-2] <= JACOBI_MAX_M:
        w, v = gram_eigh_batch_last(g.transpose(1, 2, 0))
        assert v is not None
        return w.T, v.transpose(2, 0, 1)
    with np.errstate(over="ignore", invalid="ignore"):
        gram = g @ _t(g)
    w, v = eigh_finite(gram)                # (NaN where not finite: callers test gram_usable)
    assert v is not None
    return np.ascontiguousarray(w[..., ::-1]), np.ascontiguousarray(v[..., ::-1])


def _left_svd(g: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Singular values (descending, (count, m)) and left singular vectors (columns) of a
    stack ``g`` (count, m, n), ``m ≤ n``: LAPACK's SVD (numpy), or the compiled one-sided
    Jacobi SVD (:func:`manipulability._compiled.left_svd`) where the compiled path is
    enabled (LAPACK again for any matrix it did not converge on)."""
    if _compiled.enabled():
        s, u = _compiled.left_svd(g)
        # (its row products are Gram entries: outside their range, LAPACK's scaled SVD)
        redo = np.flatnonzero(~sigma_usable(s[:, 0]))
        if redo.size:
            u2, s2, _ = np.linalg.svd(g[redo], full_matrices=False)
            s[redo], u[redo] = s2, u2
        return s, u
    u, s, _ = np.linalg.svd(g, full_matrices=False)
    return s, u


def _proved_regular(inv_fro: FloatArray, jc_fro: FloatArray, k: int, rtol: float
                    ) -> tuple[NDArray[np.bool_], RankDecision, RankDecision]:
    """Which configurations a fast path proved regular, and the proved decisions:
    ``σ_min(J_Cp) ≥ 1/‖J_Cp⁻¹‖_F`` against ``σ_max(J_C) ≤ ‖J_C‖_F``, clear of the
    threshold by :data:`FAST_PATH_MARGIN` (``inv_fro``: the bound of :func:`_regular_solve`,
    ``inf`` where ``J̄_T`` is not finite)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lower = 1.0 / inv_fro
        fast = (np.isfinite(inv_fro) & (lower > FAST_PATH_MARGIN * rtol * jc_fro)
                & (lower > 0))
    d_c = _certified_full_rank(_D_NAMES["d_c"], k, lower, jc_fro, rtol)
    # the same proved values (read-only arrays, shared)
    return fast, d_c, dataclasses.replace(d_c, name=_D_NAMES["d_p"])


def _take(a: Any, idx: NDArray[np.intp]) -> Any:
    """``a[idx]``, without a copy where ``idx`` is every configuration in order."""
    return a if idx.shape[0] == a.shape[0] else a[idx]


def _take_eig(eig: tuple[FloatArray, FloatArray] | None, idx: NDArray[np.intp]
              ) -> tuple[FloatArray, FloatArray] | None:
    """:func:`_take` of an eigen-decomposition ``(w, v)`` handed over by a fast path."""
    return None if eig is None else (_take(eig[0], idx), _take(eig[1], idx))


def _take_decision(d: RankDecision, idx: NDArray[np.intp]) -> RankDecision:
    if idx.shape[0] == d.rank.shape[0]:      # all of them, in order: no copies
        return d
    return RankDecision(d.name, d.singular_values[idx], d.scale[idx], d.rtol, d.tol[idx],
                        d.rank[idx])


def _certified_full_rank(name: str, size: int, lower: FloatArray, scale: FloatArray,
                         rtol: float) -> RankDecision:
    """A full-rank decision proved by bounds: the smallest singular value is at least
    ``lower`` and the scale (``σ_max(J_C)``) at most ``scale``. The singular values not
    computed are NaN; the last one is the bound, so :attr:`RankDecision.margin` is a
    lower bound of the dense engine's margin."""
    count = lower.shape[0]
    s = np.full((count, size), np.nan)
    s[:, -1] = lower
    tol = rtol * scale
    dec = RankDecision(name, s, np.array(scale, dtype=float), float(rtol), np.asarray(tol),
                       np.full(count, size, dtype=np.intp))
    for a in (dec.singular_values, dec.scale, dec.tol, dec.rank):
        a.setflags(write=False)
    return dec


def _spectral_pair(a: FloatArray, b: FloatArray) -> FloatArray:
    """``σ_max([a | b])`` for a stack (the Gram matrix's largest eigenvalue for
    ``m ≤ 6``: relative accuracy ``m ε``; the SVD where that eigenvalue is outside
    :data:`~manipulability.linalg.GRAM_RANGE`)."""
    m = a.shape[-2]
    if m == 0:
        return np.zeros(a.shape[:-2])
    if m > GRAM_MAX_M:
        return _spectral(np.concatenate([a, b], axis=-1))
    if m <= JACOBI_MAX_M and not _compiled.enabled():
        ab = a if b.shape[-1] == 0 else np.concatenate([a, b], axis=-1)
        lam = gram_eigh_batch_last(ab.transpose(1, 2, 0), vectors=False)[0][0]
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            gram = a @ _t(a) + b @ _t(b)
        lam = eigh_finite(gram, vectors=False)[0][..., -1]
    return _sigma_from_gram(lam, a, b)


def _sigma_from_gram(lam: FloatArray, a: FloatArray, b: FloatArray | None = None
                     ) -> FloatArray:
    """``σ_max([a | b])`` from ``lam``, the largest eigenvalue of its Gram matrix, and
    from the SVD where ``lam`` is outside :data:`~manipulability.linalg.GRAM_RANGE`
    (units beyond the Gram matrix's range; a matrix that is not finite stays NaN)."""
    out = np.sqrt(np.maximum(lam, 0.0))
    far = np.flatnonzero(~gram_usable(lam))
    if far.size:
        ab = a[far] if b is None or not b.shape[-1] else np.concatenate([a[far], b[far]],
                                                                        axis=-1)
        fin = np.all(np.isfinite(ab), axis=(-2, -1))
        out[far[fin]] = _spectral(ab[fin])
    return out


def _safe_inv(a: FloatArray) -> FloatArray:
    """Batched inverse; exactly singular matrices give NaN (never an exception)."""
    try:
        return np.asarray(np.linalg.inv(a), dtype=float)
    except np.linalg.LinAlgError:
        sign, _ = np.linalg.slogdet(a)
        bad = sign == 0
        a2 = np.array(a)
        a2[bad] = np.eye(a.shape[-1])
        out = np.asarray(np.linalg.inv(a2), dtype=float)
        out[bad] = np.nan
        return out


def _dense_solve(jcp: FloatArray, jca: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``X = −J_Cp⁻¹ J_Ca``, ``‖J_Cp⁻¹‖_F`` and ``‖J_C‖_F`` (one batched inverse)."""
    inv = _safe_inv(jcp)
    x = -(inv @ jca)
    inv_fro = np.sqrt(np.einsum("...ij,...ij->...", inv, inv))
    jc_fro = np.sqrt(np.einsum("...ij,...ij->...", jcp, jcp)
                     + np.einsum("...ij,...ij->...", jca, jca))
    return x, inv_fro, jc_fro


def _regular_records(jbar_s: FloatArray, d_c: RankDecision, d_p: RankDecision,
                     jt_scale: FloatArray, rtol: float, k: int, n_p: int,
                     eig: tuple[FloatArray, FloatArray] | None = None, *,
                     d_u: RankDecision | None = None, dim_k: int = 0) -> _Engine:
    """The records of regular configurations, given ``J̄_T`` and the proved decisions
    (``d_u``, ``dim_k``: the proved unstable decision and ``dim N(J_Cp)`` of the
    passive-internal-motion path; none and 0 where ``J_Cp`` is square)."""
    count, m, n_a = jbar_s.shape
    c = _JcpFactors(d_c=d_c, d_p=d_p, jbar_s=jbar_s,
                    y_m=np.broadcast_to(np.zeros((k, k)), (count, k, k)))
    if d_u is None:
        d_u = _zero_decision(_D_NAMES["d_u"], count, min(m, n_p), rtol, jt_scale)
    mo = _regular_motion(jbar_s, d_u, rtol, jt_scale, eig, dim_k=dim_k)
    p_z = min(k, n_a)
    d_z = _zero_decision(_D_NAMES["d_z"], count, p_z, rtol, d_c.scale)
    fo = _ForceSide(uz=np.broadcast_to(np.eye(k), (count, k, k)),
                    sz=np.broadcast_to(np.zeros(p_z), (count, p_z)),
                    vhz=np.broadcast_to(np.eye(n_a), (count, n_a, n_a)), d_z=d_z)
    return _Engine(jcp=c, motion=mo, force=fo, regular=np.ones(count, dtype=bool))


def _zero_decision(name: str, count: int, size: int, rtol: float,
                   scale: FloatArray) -> RankDecision:
    """``decide_rank(name, np.zeros((count, size)), rtol, scale=scale)`` without its
    passes over the zeros: the same arrays (fresh, C-contiguous, read-only), the rank
    ``size`` where ``0 > tol`` and 0 elsewhere, as the comparison gives."""
    s = np.zeros((count, size))
    scale = np.array(scale, dtype=float)
    tol = rtol * scale
    rank = np.where(tol < 0, size, 0).astype(np.intp)
    for a in (s, scale, tol, rank):
        a.setflags(write=False)
    return RankDecision(name, s, scale, float(rtol), tol, rank)


def _regular_motion(g: FloatArray, d_u: RankDecision, rtol: float, jt_scale: FloatArray,
                    eig: tuple[FloatArray, FloatArray] | None = None, *,
                    dim_k: int = 0) -> _MotionSide:
    """The motion side of regular configurations (no unstable directions): the
    ellipsoid of ``J̄_T``, from the Gram matrix where that is accurate (see
    :data:`GRAM_MAX_COND`) and clear of the unmanipulable threshold by
    :data:`FAST_PATH_MARGIN` (:func:`_gram_eigh`), from the SVD of ``J̄_T`` elsewhere —
    the documented fallback near singularities, where forming the Gram matrix would
    square a large condition number — with the decisions :func:`_bounded_part` makes.
    ``eig``: the Gram matrix's eigenvalues (descending) and eigenvectors if already
    computed (fresh arrays: the eigenvectors are overwritten where the fallback is
    taken)."""
    count, m, n_a = g.shape
    zeros_mm = np.broadcast_to(np.zeros((m, m)), (count, m, m))
    dims = np.broadcast_to(np.full((), dim_k, dtype=np.intp), (count,))
    if not (0 < m <= min(n_a, GRAM_MAX_M)) or count == 0:
        return _bounded_part(g, zeros_mm, d_u, rtol, jt_scale, dims)
    w, v = _gram_eigh(g) if eig is None else eig
    floor = 100.0 * max(m, n_a) * np.finfo(float).eps
    compiled = _compiled.enabled()       # the same operations in one pass, compiled

    def scale_of(sv: FloatArray) -> FloatArray:
        # σ_max(J_T), raised to the round-off floor of J̄ (as in :func:`_bounded_part`)
        return (np.maximum(jt_scale, sv[..., 0] * floor / rtol) if rtol > 0
                else np.array(jt_scale, dtype=float))

    if compiled:
        s, ok = _compiled.motion_start(w, jt_scale, rtol, floor, GRAM_MAX_COND,
                                       FAST_PATH_MARGIN)
    else:
        s = np.sqrt(np.maximum(w, 0.0))
        scale = scale_of(s)
        ok = ((s[..., -1] * GRAM_MAX_COND > s[..., 0])
              & (s[..., -1] > FAST_PATH_MARGIN * rtol * scale))
    # (and finite) units within the Gram matrix's range; elsewhere the SVD
    ok &= gram_usable(w[..., 0])
    axes = np.ascontiguousarray(v)
    bad = np.flatnonzero(~ok)
    if bad.size:
        # the others from J̄'s SVD: with no unstable directions one SVD gives what
        # :func:`_bounded_part` would (its decision, axes and lengths)
        s_b, u_b = _left_svd(g[bad])
        if not axes.flags.writeable:
            axes = np.array(axes)
        s[bad], axes[bad] = s_b, u_b
        if not compiled:
            scale = scale_of(s)
    if compiled:
        scale, tol, rank, lengths = _compiled.motion_finish(s, jt_scale, rtol, floor)
    else:
        tol = rtol * scale
        rank = np.sum(s > tol[..., None], axis=-1).astype(np.intp)
        lengths = np.where(np.arange(m) >= rank[..., None], 0.0, s)
    d_m = RankDecision(_D_NAMES["d_m"], s, scale, float(rtol), tol, rank)
    for a in (d_m.singular_values, d_m.scale, d_m.tol, d_m.rank):
        a.setflags(write=False)
    return _MotionSide(d_u=d_u, d_m=d_m, u_inf=zeros_mm, gp=g, axes_s=axes, lengths=lengths,
                       dim_k=dims)


def _constraint_forces_per_task(jc: FloatArray, jt: FloatArray, n_a: int,
                                engine: _Engine) -> FloatArray:
    """``(J_Cpᵀ)⁺ J_Tpᵀ``, shape (*batch, k, m): the constraint forces per task wrench
    (statics, eq. 16), computed only when statics are asked for, each configuration
    as the engine that analysed it would have: from ``J_Cp⁺`` (general engine) or by
    an LU solve (regular fast path, square ``J_Cp``)."""
    if engine.bases is not None:
        return _t(engine.bases.jcp_pinv) @ _t(jt[..., n_a:])
    batch = jc.shape[:-2]
    k, n = jc.shape[-2:]
    m = jt.shape[-2]
    count = int(np.prod(batch))
    jc2 = jc.reshape(count, k, n)
    jt2 = jt.reshape(count, m, n)
    out = np.zeros((count, k, m))
    # J_Cp square: an LU solve on the regular path; wide (passive internal motions) or
    # irregular: J_Cp⁺ as the general engine, with the rank its path decided
    solved = engine.regular.reshape(count) & (k == n - n_a)
    reg = np.flatnonzero(solved)
    if reg.size and n > n_a:
        jcr, jtr = jc2[reg], jt2[reg]
        out[reg] = np.linalg.solve(_t(jcr[..., n_a:]), _t(jtr[..., n_a:]))
    irr = np.flatnonzero(~solved)
    if irr.size:
        jci, jti = jc2[irr], jt2[irr]
        up, sp, vhp = svd(jci[..., n_a:])
        jcp_pinv = masked_pinv(up, sp, vhp, engine.jcp.d_p.rank.reshape(count)[irr])
        out[irr] = _t(jcp_pinv) @ _t(jti[..., n_a:])
    return out.reshape(*batch, k, m)


# --------------------------------------------------------------------- merging parts
_R = TypeVar("_R", bound=_Record)


def _merge(parts: Sequence[tuple[NDArray[np.intp], _R]], count: int,
           batch: tuple[int, ...]) -> _R:
    """One record in batch order from records of parts of a flat batch of ``count``
    (``parts`` pairs each record with the flat indices it covers), field by field as
    the fields' roles say."""
    first = parts[0][1]
    values: dict[str, Any] = {}
    for f in fields(first):
        role = _role(f)
        vals = [(idx, getattr(rec, f.name)) for idx, rec in parts]
        if role == "single":
            values[f.name] = None
        elif role == "shared":
            values[f.name] = vals[0][1]
        elif role == "part":
            values[f.name] = _merge(vals, count, batch)
        else:
            values[f.name] = _scatter(vals, count, batch)
    return type(first)(**values)


def _scatter(vals: list[tuple[NDArray[np.intp], Any]], count: int,
             batch: tuple[int, ...]) -> Any:
    """A batched field (array or RankDecision) in batch order, shape (*batch, ...)."""
    first = vals[0][1]
    if isinstance(first, RankDecision):
        arrays = {name: _scatter([(idx, getattr(d, name)) for idx, d in vals], count, batch)
                  for name in ("singular_values", "scale", "tol", "rank")}
        return RankDecision(first.name, arrays["singular_values"], arrays["scale"],
                            first.rtol, arrays["tol"], arrays["rank"])
    if len(vals) == 1:   # one engine covered the whole batch, in order
        arr = np.asarray(first)
        return arr.reshape(*batch, *arr.shape[1:])
    arrs = [np.asarray(v) for _, v in vals]
    tail = arrs[0].shape[1:]
    filled = [a for a in arrs if a.shape[0]]
    if filled and all(a.strides[0] == 0 and a.shape[1:] == tail and a.dtype == arrs[0].dtype
                      and np.array_equal(a[0], filled[0][0], equal_nan=True) for a in filled):
        # one value broadcast over every part (the zeros of a known-zero block): stays one
        return np.broadcast_to(filled[0][0], (*batch, *tail))
    arr = np.empty((count, *tail), dtype=arrs[0].dtype)
    for (idx, _), v in zip(vals, arrs, strict=True):
        _put_rows(arr, idx, v)
    arr.setflags(write=False)
    return arr.reshape(*batch, *arr.shape[1:])


def _put_rows(arr: NDArray[Any], idx: NDArray[np.intp], v: Any) -> None:
    """``arr[idx] = v`` for non-negative indices (flat batch indices): one slice copy
    per run of consecutive indices where the runs are long (a fast path that answered
    all but a few configurations: indexing row by row costs more than the copy
    itself), else by indexing."""
    n = idx.shape[0]
    if n >= 256:
        brk = np.flatnonzero(idx[1:] != idx[:-1] + 1) + 1
        if 16 * (brk.size + 1) <= n:
            v = np.asarray(v)
            lo = 0
            for hi in (*brk.tolist(), n):
                start = int(idx[lo])
                arr[start:start + hi - lo] = v[lo:hi]
                lo = hi
            return
    arr[idx] = v


def _num(value: Any) -> float | str:
    x = float(value)
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    if np.isnan(x):
        return "nan"
    return x


def _ellipsoid_dict(e: Ellipsoid) -> dict[str, Any]:
    return {
        "kind": e.kind,
        "labels": list(e.labels) if e.labels else None,
        "lengths": [_num(v) for v in e.lengths],
        "axes": np.asarray(e.axes).T.tolist(),
        "measure": _num(e.measure),
        "volume": _num(e.volume),
        "condition_number": _num(e.condition_number),
        "isotropy": _num(e.isotropy),
    }


def analyze(
    J_C: ArrayLike,
    J_T: ArrayLike,
    active: Sequence[int] | ArrayLike,
    *,
    active_weight: ArrayLike | None = None,
    task_weight: ArrayLike | None = None,
    rtol: float | None = None,
    task_labels: Sequence[str] | None = None,
    structure: ChainStructure | str | None = "auto",
) -> Analysis:
    """Analyse a constrained mechanism given its Jacobians (paper Section III).

    Parameters
    ----------
    J_C : array_like, shape (*batch, k, n)
        Constraint Jacobian, ``J_C θ̇ = 0`` (eq. 1). ``k`` may be 0.
    J_T : array_like, shape (*batch, m, n)
        Task Jacobian, ``v_T = J_T θ̇`` (eq. 2), at the task point and in the frame
        the caller chose (twists ``[ω; v]``).
    active : sequence of int or boolean mask of shape (n,)
        Active (actuated) joints, in any order; that order is the order of the
        active rates and torques in every result. The others are passive.
    active_weight : array_like, shape (n_a, n_a) or (n_a,), optional
        SPD weight ``W_a`` of the active rates (a vector is a diagonal); torques
        are measured by ``W_a⁻¹``.
    task_weight : array_like, shape (m, m) or (m,), optional
        SPD weight ``W_T`` of the task twists; wrenches are measured by ``W_T⁻¹``.
    rtol : float, optional
        Relative tolerance of every rank decision (default
        :data:`manipulability.linalg.DEFAULT_RTOL`, ``1e-9``).
    task_labels : sequence of str, optional
        Names of the ``m`` task components.
    structure : ChainStructure, "auto" or None, optional
        The chain structure of ``J_Cp`` for the structured fast path of a batch
        (:mod:`manipulability.structure`): ``"auto"`` (default) detects it from the
        structural zeros of the batch, ``None`` uses the dense paths only. It changes
        how regular configurations are computed, never the results beyond round-off.

    Returns
    -------
    Analysis

    Raises
    ------
    InputError
        On mismatched shapes, non-finite entries, bad active indices, weights that
        are not SPD, or a tolerance outside ``[0, 1)``.
    """
    # the analysis's own copies, made while the entries are checked
    own_c = check_matrix_stack(J_C, "J_C", copy=True)
    own_t = check_matrix_stack(J_T, "J_T", copy=True)
    j_c, j_t = _broadcast_inputs(own_c, own_t)
    n = j_c.shape[-1]
    idx = check_active(active, n)
    wa = check_spd(active_weight, len(idx), "active_weight")
    wt = check_spd(task_weight, j_t.shape[-2], "task_weight")
    tol = check_rtol(rtol, DEFAULT_RTOL)
    labels = check_labels(task_labels, j_t.shape[-2], "task_labels")
    if not (structure is None or structure == "auto" or isinstance(structure, ChainStructure)):
        raise InputError(f"structure must be a ChainStructure, 'auto' or None; got {structure!r}")
    j_c = own_c if j_c.shape == own_c.shape else np.array(j_c)
    j_t = own_t if j_t.shape == own_t.shape else np.array(j_t)
    return Analysis(_frozen(j_c), _frozen(j_t), idx, active_weight=wa,
                    task_weight=wt, rtol=tol, task_labels=labels, structure=structure)


def _analyze_checked(j_c: FloatArray | None, j_t: FloatArray, active: NDArray[np.bool_], *,
                     active_weight: ArrayLike | None = None,
                     task_weight: ArrayLike | None = None, rtol: float | None = None,
                     task_labels: Sequence[str] | None = None,
                     structure: ChainStructure | str | None = "auto",
                     system: Any = None, blocks: ChainBlocks | None = None) -> Analysis:
    """:func:`analyze` of matrices already checked, broadcast and read-only (a
    :class:`~manipulability.system.System`'s): validated once, not copied again.
    ``j_c`` may be ``None`` where ``blocks``, its block form, is given."""
    idx = check_active(active, j_t.shape[-1])
    if blocks is not None and not (np.array_equal(blocks.active, idx)
                                   and blocks.batch_shape == j_t.shape[:-2]):
        blocks = None
        if j_c is None:
            j_c = system.J_C
    wa = check_spd(active_weight, len(idx), "active_weight")
    wt = check_spd(task_weight, j_t.shape[-2], "task_weight")
    tol = check_rtol(rtol, DEFAULT_RTOL)
    labels = check_labels(task_labels, j_t.shape[-2], "task_labels")
    return Analysis(j_c, j_t, idx, active_weight=wa, task_weight=wt, rtol=tol,
                    task_labels=labels, structure=structure, system=system, blocks=blocks)


def manipulability_jacobian(J_C: ArrayLike, J_T: ArrayLike, active: Sequence[int] | ArrayLike,
                            **kwargs: Any) -> FloatArray:
    """Eq. (24), ``J̄_T = J_Ta − J_Tp J_Cp⁺ J_Ca``; see :func:`analyze`."""
    return analyze(J_C, J_T, active, **kwargs).jbar


def velocity_ellipsoid(J_C: ArrayLike, J_T: ArrayLike, active: Sequence[int] | ArrayLike,
                       **kwargs: Any) -> Ellipsoid:
    """The velocity ellipsoid of definition (20); see :func:`analyze`."""
    return analyze(J_C, J_T, active, **kwargs).velocity_ellipsoid


def force_ellipsoid(J_C: ArrayLike, J_T: ArrayLike, active: Sequence[int] | ArrayLike,
                    **kwargs: Any) -> Ellipsoid:
    """The force ellipsoid of eq. (28); see :func:`analyze`."""
    return analyze(J_C, J_T, active, **kwargs).force_ellipsoid


def virtual_velocity_ellipsoid(J_C: ArrayLike, J_T: ArrayLike,
                               active: Sequence[int] | ArrayLike, **kwargs: Any) -> Ellipsoid:
    """The virtual-velocity ellipsoid of eq. (29); see :func:`analyze`."""
    return analyze(J_C, J_T, active, **kwargs).virtual_velocity_ellipsoid


def internal_force_ellipsoid(J_C: ArrayLike, J_T: ArrayLike,
                             active: Sequence[int] | ArrayLike, *, task: str = "held",
                             **kwargs: Any) -> Ellipsoid:
    """The internal-force ellipsoid (eq. 30); see :meth:`Analysis.internal_force_ellipsoid`."""
    return analyze(J_C, J_T, active, **kwargs).internal_force_ellipsoid(task=task)
