"""The system type: the Jacobians of one mechanism at a batch of configurations.

Every builder of the library — the general multibody builder, the serial chains,
the grasp, Gough–Stewart and planar-platform builders, the built-in registry and
the model files — returns a :class:`System`. The analysis layer
(:func:`manipulability.analyze`) needs only its matrices; the fast engines, the
grasp checks, the plots and the studies read its blocks (which loop or contact
each constraint row belongs to, which joint each column is).

A :class:`System` is immutable: its arrays are read-only and its mappings are
read-only views. Index it like an array over its batch dimensions
(``system[3]``, ``system[:, 0]``) to get the system of some configurations.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import KW_ONLY, dataclass, field, replace
from functools import cached_property
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import check_active, check_labels, check_matrix_stack, readonly
from .errors import InputError

if TYPE_CHECKING:
    from .analysis import Analysis
    from .blocks import ChainBlocks
    from .structure import ChainStructure

FloatArray = NDArray[np.float64]
#: Annotation of array fields: array_like when constructed, a read-only ndarray once
#: the object exists.
ArrayField = Any

__all__ = ["System"]


def _frozen_map(m: Mapping[str, Any] | None) -> Mapping[str, Any]:
    return MappingProxyType(dict(m or {}))


def _check_blocks_match(blocks: ChainBlocks, jc: FloatArray) -> None:
    """The block form given with a System describes its ``J_C``."""
    if tuple(blocks.shape) != tuple(jc.shape[-2:]) or blocks.batch_shape != jc.shape[:-2]:
        raise InputError(f"blocks describe J_C of shape (*{blocks.batch_shape}, "
                         f"{blocks.shape[0]}, {blocks.shape[1]}); J_C has shape {jc.shape}")
    if not np.array_equal(blocks.dense(), jc):
        raise InputError("blocks do not scatter to the J_C given with them")


def _check_blocks(blocks: Mapping[str, slice], size: int, what: str) -> Mapping[str, slice]:
    out: dict[str, slice] = {}
    for name, sl in dict(blocks or {}).items():
        if not isinstance(name, str) or not isinstance(sl, slice):
            raise InputError(f"{what}: expected a mapping of names to slices; got "
                             f"{name!r}: {sl!r}")
        start, stop, step = sl.indices(size)
        if step != 1 or (sl.stop is not None and sl.stop > size) or start > stop:
            raise InputError(f"{what}[{name!r}]: slice {sl} does not lie within 0..{size}")
        out[name] = slice(start, stop)
    return MappingProxyType(out)


@dataclass(frozen=True, eq=False)
class System:
    """``J_C``, ``J_T`` and the structure of a mechanism at a batch of configurations.

    Parameters
    ----------
    J_C : array_like, shape (*batch, k, n)
        Constraint Jacobian, ``J_C θ̇ = 0`` (eq. 1).
    J_T : array_like, shape (*batch, m, n)
        Task Jacobian, ``v_T = J_T θ̇`` (eq. 2).
    active : array_like
        Which of the ``n`` joint rates are actuated: a boolean mask of shape ``(n,)``
        or a sequence of indices. Stored as a boolean mask.
    joint_labels : sequence of str, length n, optional
        One label per joint rate (default ``q1 … qn``).
    task_labels : sequence of str, length m, optional
        One label per task component (default ``t1 … tm``).
    row_blocks : mapping of str to slice, optional
        Which constraint rows belong to each loop, contact, leg or group (keyword).
    column_blocks : mapping of str to slice, optional
        Which joint-rate columns belong to each joint, contact or finger (keyword).
    block_kinds : mapping of str to str, optional
        What each named block is (``"loop"``, ``"contact"``, ``"joint"``, …).
    residual : array_like, shape (*batch,), optional
        Norm of the assembly (closure) residual of each configuration; the Jacobians
        describe an assembled mechanism only where it is small (default zeros: the
        builder is exact).
    q : array_like, shape (*batch, n_q), optional
        The configurations, where the builder has coordinates.
    name, description : str, optional
    notes : sequence of str, optional
        Modelling choices a reader should know about.
    reference : mapping, optional
        Values printed in a source (the paper, a closed form) to show beside ours,
        each ``{"value": …, "source": …}``.
    mechanism : object, optional
        The description the Jacobians came from (a
        :class:`~manipulability.multibody.Mechanism`, a platform, a grasp).
    extras : mapping of str to array_like, optional
        Builder-specific arrays (the task point of a platform, the grasp matrices
        ``A``, ``B``, ``J``, ``HT`` of a grasp), read-only.

    Raises
    ------
    InputError
        Shapes that do not match, non-finite entries, labels of the wrong length,
        blocks outside the matrices.
    """

    J_C: ArrayField
    J_T: ArrayField
    active: ArrayField
    joint_labels: tuple[str, ...] = ()
    task_labels: tuple[str, ...] = ()
    _: KW_ONLY
    row_blocks: Mapping[str, slice] = field(default_factory=dict)
    column_blocks: Mapping[str, slice] = field(default_factory=dict)
    block_kinds: Mapping[str, str] = field(default_factory=dict)
    residual: ArrayField = None
    q: ArrayField = None
    name: str = ""
    description: str = ""
    notes: tuple[str, ...] = ()
    reference: Mapping[str, Any] = field(default_factory=dict)
    mechanism: Any = field(default=None, repr=False)
    extras: Mapping[str, Any] = field(default_factory=dict, repr=False)
    blocks: ChainBlocks | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.J_C is None and self.blocks is not None:
            object.__setattr__(self, "J_C", self.blocks.dense())
        jc = check_matrix_stack(self.J_C, "J_C")
        jt = check_matrix_stack(self.J_T, "J_T")
        n = jc.shape[-1]
        if jt.shape[-1] != n:
            raise InputError(f"J_C and J_T must have the same number of columns (joint "
                             f"rates); got {n} and {jt.shape[-1]}")
        try:
            batch = np.broadcast_shapes(jc.shape[:-2], jt.shape[:-2])
        except ValueError:
            raise InputError(f"J_C and J_T batch shapes {jc.shape[:-2]} and {jt.shape[:-2]} "
                             "do not broadcast") from None
        jc = np.broadcast_to(jc, (*batch, *jc.shape[-2:]))
        jt = np.broadcast_to(jt, (*batch, *jt.shape[-2:]))
        act = np.asarray(self.active)
        if act.dtype == bool:
            if act.shape != (n,):
                raise InputError(f"active as a mask must have shape ({n},); got {act.shape}")
            mask = act.copy()
        else:
            mask = np.zeros(n, dtype=bool)
            mask[check_active(self.active, n)] = True
        k, m = jc.shape[-2], jt.shape[-2]
        jl = check_labels(self.joint_labels or None, n, "joint_labels") or tuple(
            f"q{i + 1}" for i in range(n))
        tl = check_labels(self.task_labels or None, m, "task_labels") or tuple(
            f"t{i + 1}" for i in range(m))
        res = np.zeros(batch) if self.residual is None else np.asarray(self.residual,
                                                                        dtype=float)
        if res.shape != batch:
            try:
                res = np.broadcast_to(res, batch)
            except ValueError:
                raise InputError(f"residual must have the batch shape {batch}; got "
                                 f"{res.shape}") from None
        q = None if self.q is None else np.asarray(self.q, dtype=float)
        if q is not None and q.shape[:-1] != batch:
            raise InputError(f"q must have shape (*{batch}, n_q); got {q.shape}")
        set_ = object.__setattr__
        set_(self, "J_C", readonly(jc, dtype=float))
        set_(self, "J_T", readonly(jt, dtype=float))
        set_(self, "active", readonly(mask))
        set_(self, "joint_labels", jl)
        set_(self, "task_labels", tl)
        set_(self, "row_blocks", _check_blocks(self.row_blocks, k, "row_blocks"))
        set_(self, "column_blocks", _check_blocks(self.column_blocks, n, "column_blocks"))
        set_(self, "block_kinds", _frozen_map(self.block_kinds))
        set_(self, "residual", readonly(res))
        set_(self, "q", None if q is None else readonly(q))
        set_(self, "notes", tuple(self.notes))
        set_(self, "reference", _frozen_map(self.reference))
        set_(self, "extras", _frozen_map({key: readonly(v) if isinstance(v, np.ndarray) else v
                                          for key, v in dict(self.extras or {}).items()}))
        if self.blocks is not None:
            _check_blocks_match(self.blocks, jc)

    def __getattr__(self, name: str) -> Any:
        # J_C of a system built from its blocks is scattered on first use (the analysis
        # of regular configurations never needs it)
        if name == "J_C":
            blocks = self.__dict__.get("blocks")
            if blocks is not None:
                jc = readonly(blocks.dense(), dtype=float)
                object.__setattr__(self, "J_C", jc)
                return jc
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def _dense_built(self) -> bool:
        """Whether the dense ``J_C`` exists (it is scattered from the blocks lazily)."""
        return "J_C" in self.__dict__

    @classmethod
    def _from_builder(cls, J_C: FloatArray | None, J_T: FloatArray, active: NDArray[np.bool_],
                      joint_labels: tuple[str, ...], task_labels: tuple[str, ...],
                      **fields: Any) -> System:
        """A System from a library builder's own, freshly computed arrays: no checks and
        no copies (validation happens at the public boundary, not in the hot loop). The
        arrays are made read-only in place; the builder must not keep writing them.
        ``J_C`` may be ``None`` when ``blocks`` is given: it is scattered on first use.

        ``J_C``/``J_T`` float arrays of one batch shape, ``active`` a boolean mask,
        labels complete, blocks within the matrices: the builder's contract.
        """
        obj = object.__new__(cls)
        values: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            if f.name in fields:
                values[f.name] = fields.pop(f.name)
            elif f.default is not dataclasses.MISSING:
                values[f.name] = f.default
            elif f.default_factory is not dataclasses.MISSING:
                values[f.name] = f.default_factory()
        if fields:
            raise TypeError(f"unknown System fields: {', '.join(fields)}")
        batch = J_T.shape[:-2]
        for arr in (J_C, J_T, active):
            if arr is not None:
                arr.setflags(write=False)
        res = values["residual"]
        res = np.zeros(batch) if res is None else res
        res.setflags(write=False)
        if values["q"] is not None:
            values["q"].setflags(write=False)
        extras = {}
        for key, v in dict(values["extras"] or {}).items():
            if isinstance(v, np.ndarray):
                v.setflags(write=False)
            extras[key] = v
        values.update(J_C=J_C, J_T=J_T, active=active, joint_labels=joint_labels,
                      task_labels=task_labels, residual=res, notes=tuple(values["notes"]),
                      row_blocks=MappingProxyType(dict(values["row_blocks"])),
                      column_blocks=MappingProxyType(dict(values["column_blocks"])),
                      block_kinds=_frozen_map(values["block_kinds"]),
                      reference=_frozen_map(values["reference"]), extras=_frozen_map(extras))
        for key, v in values.items():
            if key == "J_C" and v is None:
                continue                 # scattered from values["blocks"] on first use
            object.__setattr__(obj, key, v)
        return obj

    # ----------------------------------------------------------------- shape
    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Leading (batch) dimensions."""
        return tuple(self.J_T.shape[:-2])

    @property
    def n(self) -> int:
        """Number of joint rates (columns)."""
        return int(self.J_T.shape[-1])

    @property
    def k(self) -> int:
        """Number of constraint rows."""
        if not self._dense_built and self.blocks is not None:
            return int(self.blocks.shape[0])
        return int(self.J_C.shape[-2])

    @property
    def m(self) -> int:
        """Number of task components."""
        return int(self.J_T.shape[-2])

    @property
    def active_indices(self) -> NDArray[np.intp]:
        """Indices of the active joint rates, ascending."""
        return readonly(np.flatnonzero(self.active))

    @property
    def passive_indices(self) -> NDArray[np.intp]:
        """Indices of the passive joint rates, ascending."""
        return readonly(np.flatnonzero(~self.active))

    def rows_of(self, kind: str) -> dict[str, slice]:
        """The row blocks of one kind (``"loop"``, ``"contact"``, …), in order."""
        return {k: v for k, v in self.row_blocks.items() if self.block_kinds.get(k) == kind}

    def columns_of(self, kind: str) -> dict[str, slice]:
        """The column blocks of one kind (``"joint"``, ``"contact"``, …), in order."""
        return {k: v for k, v in self.column_blocks.items()
                if self.block_kinds.get(k) == kind}

    def __len__(self) -> int:
        if not self.batch_shape:
            raise TypeError("len() of a single-configuration System")
        return self.batch_shape[0]

    def __getitem__(self, index: Any) -> System:
        """The system of some configurations: ``index`` applies to the batch dims."""
        if not self.batch_shape:
            raise InputError("this System holds one configuration; it cannot be indexed")
        idx = index if isinstance(index, tuple) else (index,)
        if any(i is Ellipsis for i in idx):
            raise InputError("index a System over its batch dimensions without '...'")
        np.empty(self.batch_shape, dtype=bool)[idx]  # IndexError for a bad index
        nb = len(self.batch_shape)

        def take(a: Any) -> Any:
            if isinstance(a, np.ndarray) and a.shape[:nb] == self.batch_shape:
                return a[idx + (Ellipsis,)]  # noqa: RUF005 (py3.10 syntax)
            return a

        extras = {key: take(v) for key, v in self.extras.items()}
        if self.blocks is not None:
            flat = np.arange(int(np.prod(self.batch_shape))).reshape(self.batch_shape)[idx]
            blocks = dataclasses.replace(self.blocks.take(flat.reshape(-1)),
                                         batch_shape=tuple(flat.shape))
            fields_ = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                       if f.name not in ("J_C", "J_T", "active", "joint_labels",
                                         "task_labels")}
            fields_.update(residual=take(self.residual), q=take(self.q), extras=extras,
                           blocks=blocks)
            jt = np.array(take(self.J_T))
            return System._from_builder(None, jt, self.active.copy(), self.joint_labels,
                                        self.task_labels, **fields_)
        return replace(self, J_C=take(self.J_C), J_T=take(self.J_T),
                       residual=take(self.residual), q=take(self.q), extras=extras)

    # -------------------------------------------------------------- analysis
    @cached_property
    def chains(self) -> ChainStructure | None:
        """The chain structure of ``J_Cp`` over this batch (which passive joints belong
        to which leg, finger or foot, and which are shared), from the structural zeros
        of every configuration; ``None`` where the dense path is as good
        (:func:`manipulability.structure.detect_chains`). Computed once."""
        from .structure import detect_chains, pattern_of

        if self.blocks is not None:
            return self.blocks.structure
        if not self.batch_shape:
            return None
        return detect_chains(pattern_of(self.J_C)[:, ~self.active])

    def analyze(self, *, rate_limits: Any = None, torque_limits: Any = None,
                task_scale: Any = None, characteristic_length: float | None = None,
                **kwargs: Any) -> Analysis:
        """:func:`manipulability.analyze` of this system (task labels filled in).

        Keyword arguments (``active_weight``, ``task_weight``, ``rtol``, ``structure``) are
        passed on. The structured fast path of a batch uses :attr:`chains` (found once
        per system); the matrices, checked when the system was built, are not checked or
        copied again.
        Limits as users state them set the weights instead (exact meanings in
        :mod:`manipulability.limits`): ``rate_limits`` (per active joint rate, in the
        order of :attr:`active_indices`, or a mapping from joint labels) gives
        ``active_weight = diag(1/q̇_max²)``; ``torque_limits`` gives ``diag(τ_max²)``;
        ``task_scale`` (per task component) gives ``task_weight = diag(1/s²)``;
        ``characteristic_length`` ``L`` weighs the angular components by ``L²``.
        """
        from .analysis import _analyze_checked

        if any(v is not None for v in (rate_limits, torque_limits, task_scale,
                                        characteristic_length)):
            from .limits import analysis_weights

            kwargs.update(analysis_weights(
                self.task_labels, [self.joint_labels[i] for i in self.active_indices],
                rate_limits=rate_limits, torque_limits=torque_limits, task_scale=task_scale,
                characteristic_length=characteristic_length,
                active_weight=kwargs.get("active_weight"),
                task_weight=kwargs.get("task_weight")))
        kwargs.setdefault("task_labels", self.task_labels)
        if "structure" not in kwargs:
            kwargs["structure"] = self.chains
        if self.blocks is not None and not self._dense_built and self.batch_shape:
            return _analyze_checked(None, self.J_T, self.active, system=self,
                                    blocks=self.blocks, **kwargs)
        return _analyze_checked(self.J_C, self.J_T, self.active, system=self,
                                blocks=self.blocks if self.batch_shape else None, **kwargs)

    def with_task(self, J_T: ArrayLike, task_labels: Sequence[str] | None = None) -> System:
        """The same constraints and actuation with another task Jacobian."""
        labels = check_labels(task_labels, check_matrix_stack(J_T, "J_T").shape[-2],
                              "task_labels")
        return replace(self, J_T=check_matrix_stack(J_T, "J_T"), task_labels=labels or ())

    def __repr__(self) -> str:
        name = f"{self.name!r}, " if self.name else ""
        return (f"System({name}batch={self.batch_shape}, k={self.k}, m={self.m}, n={self.n}, "
                f"n_a={int(self.active.sum())})")

    def report(self, **analyze_kwargs: Any) -> str:
        """The system's summary and the report of its analysis (one configuration):
        what ``print(system)`` shows. Hyperstatic internal forces appear as the wrench
        each contact transmits, in world axes (general-builder mechanisms)."""
        from .report import format_analysis, format_system

        if analyze_kwargs and not self.batch_shape:
            title = f"{self.name}: {self.description}" if self.description else self.name
            return format_analysis(self.analyze(**analyze_kwargs), title=title,
                                   notes=tuple(self.notes), system=self)
        return format_system(self)

    def __str__(self) -> str:
        return self.report()

    def _repr_html_(self) -> str:
        from .report import system_html

        return system_html(self)
