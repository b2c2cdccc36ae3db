"""The planar 3-RPR platform of the paper's Section IV-B (eqs. 33–36, Figs. 6–8).

Three legs, each a passive revolute joint on the ground (leg angle ``θ_i`` measured
from the world x axis), an active prismatic joint (length ``d_i``) and a passive
revolute joint on the platform (relative angle ``φ_i``, so the platform's angular
velocity is ``ω = θ̇_i + φ̇_i``). Joint rates are ordered as in the paper:
``[ḋ_1, ḋ_2, ḋ_3, θ̇_1, φ̇_1, θ̇_2, φ̇_2, θ̇_3, φ̇_3]`` (``W_i = [θ̇_i, φ̇_i]``).
Planar twists are ``[ω, v_x, v_y]``.

Physical model versus eq. (34) as printed
-----------------------------------------
Per leg, the tip twist is ``J_i^(c) ḋ_i + H_i^(c)T W_i`` with
``J_i^(c) = [0, c_i, s_i]ᵀ`` and ``H_i^(c)T = [[1, 1], [-d_i s_i, 0], [d_i c_i, 0]]``.

* ``model="physical"`` (default): the platform twist at the task point is
  ``v^(c) = [ω, v_x, v_y]`` and ``A_i^(c)`` is the planar eq.-(4) transform with
  lever arm ``L_i = t − tip_i``; ``J_C = Ã^(c)[J^(c) H^(c)T]`` has 6 rows, ``J_Cp``
  is 6×6, and the platform may rotate.
* ``model="as_printed"``: eq. (34) literally, ``A_i^(c) = [[0, 0]; I]`` with a
  2-component ``v_T``. The zero orientation rows force ``θ̇_i + φ̇_i = 0`` (the
  platform cannot rotate) and, the rotation being frozen, the omitted lever arms
  make every tip move with the centre. The result is a translating platform with
  three actuators and two degrees of freedom: ``J_C`` has 7 rows, ``J_Cp`` is 7×6,
  and the core reports it over-actuated (only leg rates compatible with a pure
  translation are feasible). Its ellipses differ from the physical ones.

Eq. (36) ``J_T = A⁺[J H^T]`` with ``A = [I; I; I]`` is the mean tip velocity, i.e.
the velocity of the centroid of the three tips; the physical model instead gives
the velocity of the task point the caller names (they coincide for the centroid).

The unstable configuration of Fig. 7
------------------------------------
:func:`fig7_configuration` is our design (the paper gives no dimensions): equal
legs of length 1, legs 1 and 2 pointing straight up from ground joints at
``(∓1, 0)``, leg 3 pointing straight down from a ceiling joint at ``(0, 2.5)``.
All three leg lines are vertical, so they meet at infinity and the platform can
translate horizontally with the legs locked. Leg ``i`` rotating at ``θ̇_i`` moves
its tip at ``d_i θ̇_i (−s_i, c_i)``: ``(−1, 0)`` for ``θ_i = 90°, θ̇_i = 1`` and
also ``(−1, 0)`` for ``θ_3 = −90°, θ̇_3 = −1``. So ``θ̇_1 = θ̇_2 = −θ̇_3 = 1``,
``φ̇_i = −θ̇_i`` (no platform rotation) and ``ḋ = 0`` is the paper's passive-only
motion, giving the pure horizontal task velocity ``(−1, 0)``. The paper's sign
pattern forces this design: with ``|θ̇_i|`` all equal and a common tip velocity the
legs have equal lengths, and leg 3 must point opposite to legs 1 and 2. (Had all
three legs pointed up, ``θ̇_1 = θ̇_2 = θ̇_3`` would be the witness and the
mechanism — two congruent triangles joined by three equal parallel legs — would
have a *finite* parallelogram self-motion; with leg 3 reversed the circles its
tips can follow are only tangent, so the mobility is instantaneous.)

Translating the platform sideways by ``δ`` (:func:`fig8_configurations`) keeps
legs 1 and 2 parallel but tilts leg 3 the other way, so the three leg lines are
no longer concurrent and the pose is stable; the ellipse's x axis grows like
``1/δ`` as ``δ → 0`` (Fig. 8).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import (
    COINCIDENT_RTOL,
    ZERO_LENGTH_RTOL,
    check_choice,
    check_finite_array,
    check_positive,
    check_vector,
    readonly,
    readonly_float,
)
from ..errors import InputError, ModelError
from ..spatial import planar_twist_transform
from ..system import System

FloatArray = NDArray[np.float64]

__all__ = [
    "FIG7_PASSIVE_MOTION",
    "Planar3RPR",
    "PlanarConfiguration",
    "PlanarLegState",
    "fig6_configurations",
    "fig7_configuration",
    "fig8_configurations",
]

PlanarModel = Literal["physical", "as_printed"]
PlanarTask = Literal["translation", "twist"]
_MODELS = ("physical", "as_printed")
_TASKS = ("translation", "twist")

#: The paper's passive-only motion at Fig. 7, in the joint order of this module:
#: ``ḋ = 0``, ``θ̇_1 = θ̇_2 = −θ̇_3 = 1``, ``φ̇_i = −θ̇_i``.
FIG7_PASSIVE_MOTION: FloatArray = readonly_float([0, 0, 0, 1, -1, 1, -1, -1, 1])

_JOINT_LABELS = ("d1", "d2", "d3", "theta1", "phi1", "theta2", "phi2", "theta3", "phi3")




def _rot2(angle: FloatArray) -> FloatArray:
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


@dataclass(frozen=True)
class PlanarLegState:
    """Inverse kinematics of a planar 3-RPR pose.

    Attributes
    ----------
    tips : ndarray, shape (*batch, 3, 2)
        World coordinates of the platform joints.
    vectors : ndarray, shape (*batch, 3, 2)
        ``tip_i − base_i``.
    lengths : ndarray, shape (*batch, 3)
    angles : ndarray, shape (*batch, 3)
        Leg angles ``θ_i`` from the world x axis, in ``(−π, π]``.
    """

    tips: FloatArray
    vectors: FloatArray
    lengths: FloatArray
    angles: FloatArray


def __getattr__(name: str) -> Any:
    if name == "PlanarJacobians":  # the carrier became manipulability.system.System
        import warnings

        warnings.warn("PlanarJacobians is deprecated: builders return "
                      "manipulability.system.System", DeprecationWarning, stacklevel=2)
        return System
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class Planar3RPR:
    """Immutable description of a planar 3-RPR platform.

    Parameters
    ----------
    base_points : array_like, shape (3, 2)
        World coordinates of the ground revolute joints.
    platform_points : array_like, shape (3, 2)
        Platform-frame coordinates of the platform revolute joints.
    name : str, optional

    Raises
    ------
    ModelError
        Wrong shapes, non-finite entries, or collinear / coincident platform joints
        (such a platform is singular in every pose).
    """

    base_points: FloatArray
    platform_points: FloatArray
    name: str = ""

    def __post_init__(self) -> None:
        arrs = []
        for nm in ("base_points", "platform_points"):
            a = check_finite_array(getattr(self, nm), nm)
            if a.shape != (3, 2):
                raise ModelError(f"{nm} must have shape (3, 2), one 2-D point per leg; "
                                 f"got shape {a.shape}")
            arrs.append(a)
        p = arrs[1]
        u, w = p[1] - p[0], p[2] - p[0]
        area2 = u[0] * w[1] - u[1] * w[0]
        scale = max(float(np.abs(p).max()), 1e-300)
        if abs(area2) <= COINCIDENT_RTOL * scale**2:
            raise ModelError("platform_points are collinear; the platform joints must form a "
                             "triangle")
        object.__setattr__(self, "base_points", readonly_float(arrs[0]))
        object.__setattr__(self, "platform_points", readonly_float(arrs[1]))

    @classmethod
    def symmetric(cls, *, base_radius: float, platform_radius: float) -> Planar3RPR:
        """Equilateral base and platform triangles, joints at 90°, 210°, 330°.

        The platform frame's origin is the platform's centre. With the platform
        centred and unrotated (angle 0 or π) the three legs are radial and meet at
        the centre: an unstable singularity (the platform can spin).
        """
        for name, value in (("base_radius", base_radius), ("platform_radius", platform_radius)):
            try:
                check_positive(value, name)
            except InputError as exc:
                raise ModelError(str(exc)) from None
        base_radius, platform_radius = float(base_radius), float(platform_radius)
        ang = np.deg2rad([90.0, 210.0, 330.0])
        unit = np.stack([np.cos(ang), np.sin(ang)], -1)
        return cls(base_radius * unit, platform_radius * unit, name="symmetric 3-RPR")

    @classmethod
    def fig7(cls) -> Planar3RPR:
        """Our design for the paper's Fig. 7 mechanism (see the module docstring).

        Ground joints at ``(−1, 0)``, ``(1, 0)`` and ``(0, 2.5)`` (the last on a
        ceiling); platform joints, in platform coordinates with origin at their
        centroid, at ``(−1, −1/6)``, ``(1, −1/6)``, ``(0, 1/3)``.
        """
        base = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 2.5]])
        tips = np.array([[-1.0, 1.0], [1.0, 1.0], [0.0, 1.5]])
        return cls(base, tips - tips.mean(axis=0), name="Fig. 7 3-RPR")

    # ------------------------------------------------------------------ kinematics
    def _pose(self, position: ArrayLike, angle: ArrayLike) -> tuple[FloatArray, FloatArray]:
        pos = check_vector(position, "position", size=2)
        ang = check_finite_array(angle, "angle")
        try:
            batch = np.broadcast_shapes(pos.shape[:-1], ang.shape)
        except ValueError as exc:
            raise InputError(f"position (*batch, 2) and angle (*batch,) must have compatible "
                             f"batch shapes; got {pos.shape} and {ang.shape}") from exc
        return np.broadcast_to(pos, (*batch, 2)), np.broadcast_to(ang, batch)

    def inverse_kinematics(self, position: ArrayLike, angle: ArrayLike) -> PlanarLegState:
        """Leg vectors, lengths and angles of a pose.

        Parameters
        ----------
        position : array_like, shape (*batch, 2)
            World position of the platform frame's origin.
        angle : array_like, shape (*batch,)
            Platform rotation (radians).

        Raises
        ------
        InputError
            Bad shapes or a pose that makes a leg length zero.
        """
        pos, ang = self._pose(position, angle)
        tips = pos[..., None, :] + np.einsum("...ij,kj->...ki", _rot2(ang), self.platform_points)
        vec = tips - self.base_points
        lengths = np.linalg.norm(vec, axis=-1)
        scale = max(float(np.abs(self.base_points).max()),
                    float(np.abs(self.platform_points).max()), 1.0)
        if np.any(lengths <= ZERO_LENGTH_RTOL * scale):
            where = np.argwhere(lengths <= ZERO_LENGTH_RTOL * scale)[0]
            raise InputError(f"the pose makes leg {int(where[-1])} length "
                             f"{float(lengths[tuple(where)]):.3g}; leg lengths must be positive")
        return PlanarLegState(tips=readonly_float(tips), vectors=readonly_float(vec),
                              lengths=readonly_float(lengths),
                              angles=readonly_float(np.arctan2(vec[..., 1], vec[..., 0])))

    def _stacked(self, legs: PlanarLegState) -> FloatArray:
        """``[J^(c) H^(c)T]`` of eq. (34): (*batch, 9, 9), tip twists ``[ω, v_x, v_y]``."""
        batch = legs.lengths.shape[:-1]
        m = np.zeros((*batch, 9, 9))
        c, s, d = np.cos(legs.angles), np.sin(legs.angles), legs.lengths
        for i in range(3):
            r, th, ph = 3 * i, 3 + 2 * i, 4 + 2 * i
            m[..., r + 1, i] = c[..., i]
            m[..., r + 2, i] = s[..., i]
            m[..., r, th] = 1.0
            m[..., r, ph] = 1.0
            m[..., r + 1, th] = -d[..., i] * s[..., i]
            m[..., r + 2, th] = d[..., i] * c[..., i]
        return m

    def constrained_jacobians(
        self,
        position: ArrayLike,
        angle: ArrayLike,
        *,
        model: PlanarModel = "physical",
        task: PlanarTask = "translation",
        task_point: ArrayLike | None = None,
    ) -> System:
        """``(J_C, J_T, active)`` of eqs. (35)–(36) at a pose.

        Parameters
        ----------
        position, angle : pose, see :meth:`inverse_kinematics`
        model : {"physical", "as_printed"}
            See the module docstring.
        task : {"translation", "twist"}
            ``"translation"``: velocity of the task point (the paper's task);
            ``"twist"``: ``[ω, v_x, v_y]`` at the task point (physical model only).
        task_point : array_like, shape (2,), optional
            Task point in platform coordinates (default: the platform frame's
            origin). Ignored by the as-printed model, whose ``J_T`` is the mean tip
            velocity.
        """
        check_choice(model, _MODELS, "model")
        check_choice(task, _TASKS, "task")
        if model == "as_printed" and task == "twist":
            raise InputError("the as-printed model has no platform rotation; "
                             "use task='translation'")
        pos, ang = self._pose(position, angle)
        legs = self.inverse_kinematics(pos, ang)
        m = self._stacked(legs)
        batch = m.shape[:-2]
        if task_point is None:
            t = np.array(pos)
        else:
            tp = check_vector(task_point, "task_point", size=2)
            t = pos + np.einsum("...ij,...j->...i", _rot2(ang), tp)
        t = np.broadcast_to(t, (*batch, 2))
        active = readonly(np.arange(3, dtype=np.intp))
        if model == "physical":
            lever = t[..., None, :] - legs.tips
            a_blk = planar_twist_transform(lever)                  # (*batch, 3, 3, 3)
            a_inv = planar_twist_transform(-lever)
            ann = np.zeros((*batch, 6, 9))
            for k in range(2):
                ann[..., 3 * k:3 * k + 3, 3 * (k + 1):3 * (k + 2)] = a_inv[..., k + 1, :, :]
                ann[..., 3 * k:3 * k + 3, 0:3] = -a_inv[..., 0, :, :]
            j_c = ann @ m
            j_t = np.linalg.pinv(a_blk.reshape(*batch, 9, 3)) @ m
            labels: tuple[str, ...] = ("wz", "vx", "vy")
            if task == "translation":
                j_t = j_t[..., 1:, :]
                labels = ("vx", "vy")
            t_rep = np.array(t)
        else:
            # A^(c) rows [0 0; I] per leg: its annihilator keeps the three orientation
            # rows and the differences of the translation rows.
            ann = np.zeros((*batch, 7, 9))
            for i in range(3):
                ann[..., i, 3 * i] = 1.0
            for k in range(2):
                ann[..., 3 + 2 * k:5 + 2 * k, 3 * (k + 1) + 1:3 * (k + 1) + 3] = np.eye(2)
                ann[..., 3 + 2 * k:5 + 2 * k, 1:3] = -np.eye(2)
            j_c = ann @ m
            trans = m.reshape(*batch, 3, 3, 9)[..., 1:, :]
            j_t = trans.mean(axis=-3)                              # A⁺ with A = [I; I; I]
            labels = ("vx", "vy")
            t_rep = legs.tips.mean(axis=-2)
        n_rows = j_c.shape[-2]
        rows = ({"leg2-leg1": slice(0, 3), "leg3-leg1": slice(3, 6)} if model == "physical"
                else {"orientation": slice(0, 3), "leg2-leg1": slice(3, 5),
                      "leg3-leg1": slice(5, n_rows)})
        cols = {lab: slice(c, c + 1) for c, lab in enumerate(_JOINT_LABELS)}
        return System(j_c, j_t, active, _JOINT_LABELS, labels, row_blocks=rows,
                      column_blocks=cols,
                      block_kinds={**dict.fromkeys(rows, "loop"), **dict.fromkeys(cols, "joint")},
                      name=self.name, mechanism=self,
                      description=f"planar 3-RPR platform ({model} model of eqs. 35–36), "
                                  f"task {task!r}",
                      extras={"task_point": t_rep, "model": model, "task": task})

    def joint_rates_from_twist(self, position: ArrayLike, angle: ArrayLike, twist: ArrayLike, *,
                               task_point: ArrayLike | None = None) -> FloatArray:
        """The 9 joint rates that move the platform with planar twist ``[ω, v_x, v_y]``.

        ``v_i = v_t + ω ẑ × (tip_i − t)``; ``ḋ_i = e_i · v_i``,
        ``θ̇_i = (e_i × v_i)_z / d_i``, ``φ̇_i = ω − θ̇_i``.

        Returns
        -------
        ndarray, shape (*batch, 9)
        """
        pos, ang = self._pose(position, angle)
        tw = check_vector(twist, "twist", size=3)
        legs = self.inverse_kinematics(pos, ang)
        if task_point is None:
            t = np.array(pos)
        else:
            tp = check_vector(task_point, "task_point", size=2)
            t = pos + np.einsum("...ij,...j->...i", _rot2(ang), tp)
        w = tw[..., 0]
        r = legs.tips - t[..., None, :]
        v = tw[..., None, 1:] + w[..., None, None] * np.stack([-r[..., 1], r[..., 0]], -1)
        e = legs.vectors / legs.lengths[..., None]
        ddot = np.einsum("...ij,...ij->...i", e, v)
        thdot = (e[..., 0] * v[..., 1] - e[..., 1] * v[..., 0]) / legs.lengths
        phdot = w[..., None] - thdot
        batch = ddot.shape[:-1]
        pairs = np.stack([thdot, phdot], -1).reshape(*batch, 6)
        return np.concatenate([ddot, pairs], axis=-1)

    def inverse_jacobian(self, position: ArrayLike, angle: ArrayLike, *,
                         task_point: ArrayLike | None = None) -> FloatArray:
        """Classical closed form ``ḋ = J_inv [ω, v_x, v_y]`` (rows ``[(r_i × e_i)_z, e_iᵀ]``).

        Returns
        -------
        ndarray, shape (*batch, 3, 3)
        """
        pos, ang = self._pose(position, angle)
        legs = self.inverse_kinematics(pos, ang)
        if task_point is None:
            t = np.array(pos)
        else:
            tp = check_vector(task_point, "task_point", size=2)
            t = pos + np.einsum("...ij,...j->...i", _rot2(ang), tp)
        r = legs.tips - t[..., None, :]
        e = legs.vectors / legs.lengths[..., None]
        mom = r[..., 0] * e[..., 1] - r[..., 1] * e[..., 0]
        return np.concatenate([mom[..., None], e], axis=-1)


@dataclass(frozen=True)
class PlanarConfiguration:
    """A named 3-RPR mechanism at a pose."""

    name: str
    mechanism: Planar3RPR
    position: FloatArray
    angle: float

    def jacobians(self, **kwargs: Any) -> System:
        """:meth:`Planar3RPR.constrained_jacobians` at this pose."""
        return self.mechanism.constrained_jacobians(self.position, self.angle, **kwargs)


def fig6_configurations() -> tuple[PlanarConfiguration, ...]:
    """Stable, non-singular configurations in the spirit of Fig. 6 (our geometries).

    The paper prints no dimensions for Fig. 6; these are a symmetric platform in
    three poses and an asymmetric platform, each checked stable in the tests.
    """
    sym = Planar3RPR.symmetric(base_radius=2.0, platform_radius=0.6)
    asym = Planar3RPR(np.array([[-2.0, 0.0], [2.0, 0.0], [0.5, 2.5]]),
                      np.array([[-0.5, -0.3], [0.6, -0.2], [0.0, 0.5]]), name="asymmetric 3-RPR")
    return (
        PlanarConfiguration("symmetric, rotated 60°", sym, readonly_float([0.0, 0.0]), np.pi / 3),
        PlanarConfiguration("symmetric, offset, rotated 30°", sym, readonly_float([0.4, -0.3]),
                            np.pi / 6),
        PlanarConfiguration("symmetric, rotated -45°", sym, readonly_float([-0.2, 0.3]), -np.pi / 4),
        PlanarConfiguration("asymmetric", asym, readonly_float([0.1, 1.0]), 0.2),
    )


def fig7_configuration() -> PlanarConfiguration:
    """The unstable configuration of Fig. 7 (our design; see the module docstring)."""
    return PlanarConfiguration("Fig. 7 (unstable)", Planar3RPR.fig7(),
                               readonly_float([0.0, 3.5 / 3.0]), 0.0)


def fig8_configurations(offsets: ArrayLike) -> tuple[PlanarConfiguration, ...]:
    """Fig. 7's mechanism with the platform translated sideways by each ``offset`` (Fig. 8).

    Parameters
    ----------
    offsets : array_like, shape (k,)
        Horizontal displacements ``δ`` of the platform from the Fig. 7 pose; the
        pose is stable for ``δ ≠ 0`` and approaches the unstable one as ``δ → 0``.
    """
    off = check_vector(offsets, "offsets")
    if off.ndim != 1:
        raise InputError(f"offsets must have shape (k,); got shape {off.shape}")
    mech = Planar3RPR.fig7()
    return tuple(PlanarConfiguration(f"Fig. 8, δ = {float(d):g}", mech,
                                     readonly_float([float(d), 3.5 / 3.0]), 0.0) for d in off)
