"""Gough–Stewart platforms of any geometry (paper Section II-A-2, eqs. 8–11 and 37).

A :class:`GoughStewart` is an immutable description of a six-leg platform: six
base anchors (world coordinates) and six platform anchors (platform coordinates),
leg ``i`` joining ``base_anchors[i]`` to ``platform_anchors[i]``. Any pairing is
allowed; repeated anchors describe 6-3 and 3-3 platforms (the octahedral platform
of the paper's Fig. 3 and Section IV-C is a 3-3 platform built with
:meth:`GoughStewart.from_nodes`).

A *pose* is a platform position ``r`` (world coordinates of the platform frame's
origin) and a rotation ``R`` (platform axes in world coordinates): a platform
anchor ``p`` sits at ``r + R p`` in the world.

Two ways to get the manipulability of a pose are provided, and they agree:

* :meth:`GoughStewart.constrained_jacobians` — the paper's general formulation
  with 42 joint rates (eq. 8), ``J θ̇ = A v_T`` (eqs. 9–10) and the leg-spin
  constraints (eq. 11); returns ``(J_C, J_T, active)`` for
  :func:`manipulability.analyze`.
* :meth:`GoughStewart.inverse_jacobian` — the classical 6×6 closed form
  ``ḋ = J_inv v_T``, whose inverse is the manipulability Jacobian.

Twists are ``[ω; v]`` in world axes unless ``frame="platform"`` is asked for;
the linear part is the velocity of the named task point.

The task Jacobian of eq. (37) as printed
----------------------------------------
Eq. (37) writes the task rows as ``[e_i, -d_i e_i×, 0] θ̇ = I v_T`` for every leg,
i.e. ``J_T = A_p^+ J_trans`` with ``A_p = [I; …; I]``: it drops the ``L_it × ω``
terms of eq. (4). On the constraint manifold this is the *mean of the six leg-tip
velocities*, which is the velocity of the centroid of the leg tips (each node
counted once per leg attached to it), not of the task point the paper names
("the half way point of the line perpendicular to the base of the isosceles
platform"). ``task="translation"`` (the default) builds the velocity of the task
point the caller names through the ``A_i`` of eq. (4); ``task="as_printed"``
reproduces eq. (37) literally. The two coincide when the task point is the
centroid of the leg tips or when the platform does not rotate.

The unit-ball bound
-------------------
With unit-norm leg rates, the pure translation ``v = u`` (``|u| = 1``, ``ω = 0``)
needs ``ḋ_i = e_i · u`` with ``|ḋ|² = uᵀ(Σ e_i e_iᵀ)u ≤ tr(Σ e_i e_iᵀ) = 6``; so
``u/|ḋ|`` lies in the translational velocity ellipsoid and every principal axis
of that ellipsoid is at least ``1/√6 ≈ 0.408`` long, for any geometry, pose and
task point (see :func:`translational_axis_lower_bound`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import (
    COINCIDENT_RTOL,
    ZERO_LENGTH_RTOL,
    check_choice,
    check_finite_array,
    check_positive,
    check_rtol,
    check_vector,
    readonly,
    readonly_float,
)
from ..blocks import BlockClass, ChainBlocks
from ..errors import AssemblyError, InputError, ModelError, SingularConfigurationError
from ..linalg import DEFAULT_RTOL, decide_rank
from ..solvers import damped_gauss_newton
from ..spatial import (
    check_rotation,
    exp_rotation,
    nearest_rotation,
    rotate_jacobian,
    rotation_about,
)
from ..structure import ChainStructure
from ..system import System

FloatArray = NDArray[np.float64]

__all__ = [
    "PAPER_IV_C_LENGTHS",
    "GoughStewart",
    "LegState",
    "PlatformPose",
    "paper_stewart_cases",
    "translational_axis_lower_bound",
]

StewartTask = Literal["translation", "twist", "as_printed"]
TaskFrame = Literal["world", "platform"]
_TASKS = ("translation", "twist", "as_printed")
_FRAMES = ("world", "platform")

#: Principal-axis lengths printed in Section IV-C for the three cases.
PAPER_IV_C_LENGTHS: tuple[tuple[float, float, float], ...] = (
    (1.78, 1.43, 0.81),
    (2.31, 1.62, 0.29),
    (5.62, 1.69, 1.49),
)

def translational_axis_lower_bound(n_legs: int = 6) -> float:
    """Smallest possible principal-axis length of a translational velocity ellipsoid.

    For a platform driven by ``n_legs`` prismatic legs with unit-norm leg rates,
    every axis of the ellipsoid of task-point translations is at least
    ``1/sqrt(n_legs)`` long (proof in the module docstring): ``1/√6 ≈ 0.408``
    for a Gough–Stewart platform.
    """
    n = check_positive(n_legs, "n_legs", integer=True)
    return 1.0 / float(np.sqrt(n))


def _check_anchors(x: ArrayLike, name: str) -> FloatArray:
    arr = check_finite_array(x, name)
    if arr.shape != (6, 3):
        raise ModelError(
            f"{name} must have shape (6, 3), one 3-D point per leg (repeat a node for "
            f"6-3 or 3-3 platforms); got shape {arr.shape}"
        )
    return arr


@dataclass(frozen=True)
class LegState:
    """Inverse kinematics of one pose (or a batch of poses).

    Attributes
    ----------
    platform_points : ndarray, shape (*batch, 6, 3)
        World coordinates of the leg tips ``r + R p_i``.
    vectors : ndarray, shape (*batch, 6, 3)
        Leg vectors ``l_i = tip_i - base_i`` (world).
    lengths : ndarray, shape (*batch, 6)
        Leg lengths ``d_i = |l_i|``.
    unit_vectors : ndarray, shape (*batch, 6, 3)
        ``e_i = l_i / d_i``.
    """

    platform_points: FloatArray
    vectors: FloatArray
    lengths: FloatArray
    unit_vectors: FloatArray


@dataclass(frozen=True, eq=False)
class PlatformPose:
    """Result of :meth:`GoughStewart.forward_kinematics`.

    Unpacks as ``position, rotation = g.forward_kinematics(...)``. For one pose the
    scalar fields are ``float``, ``int`` and ``bool``; for a batch they are read-only
    arrays of the batch shape.

    Attributes
    ----------
    position : ndarray, shape (*batch, 3)
    rotation : ndarray, shape (*batch, 3, 3)
        The pose found (where a pose did not converge, the best one reached).
    residual : float or ndarray, shape (*batch,)
        Largest relative leg-length error ``max |d(pose) − lengths| / max(lengths)``.
    iterations : int or ndarray of int, shape (*batch,)
    converged : bool or ndarray of bool, shape (*batch,)
        Whether the leg lengths are reproduced to ``tol``.
    """

    position: FloatArray
    rotation: FloatArray
    residual: Any
    iterations: Any
    converged: Any

    def __iter__(self) -> Any:
        return iter((self.position, self.rotation))


def __getattr__(name: str) -> Any:
    if name in ("StewartJacobians", "PaperStewartCase"):  # both became System
        import warnings

        warnings.warn(f"{name} is deprecated: builders return manipulability.system.System",
                      DeprecationWarning, stacklevel=2)
        return System
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _joint_labels() -> tuple[str, ...]:
    labels = [f"d{i + 1}" for i in range(6)]
    for i in range(6):
        labels += [f"omega{i + 1}_{c}" for c in "xyz"]
        labels += [f"W{i + 1}_{c}" for c in "xyz"]
    return tuple(labels)


_JOINT_LABELS = _joint_labels()


@dataclass(frozen=True)
class GoughStewart:
    """Immutable description of a six-leg Gough–Stewart platform.

    Parameters
    ----------
    base_anchors : array_like, shape (6, 3)
        World coordinates of the base joint of each leg.
    platform_anchors : array_like, shape (6, 3)
        Platform-frame coordinates of the platform joint of each leg.
    name : str, optional

    Raises
    ------
    ModelError
        (an :class:`~manipulability.errors.InputError`) for arrays of the wrong
        shape, non-finite entries, or two legs joining the same pair of points.
    """

    base_anchors: FloatArray
    platform_anchors: FloatArray
    name: str = ""

    def __post_init__(self) -> None:
        b = _check_anchors(self.base_anchors, "base_anchors")
        p = _check_anchors(self.platform_anchors, "platform_anchors")
        scale = max(float(np.abs(b).max()), float(np.abs(p).max()), 1.0)
        for i in range(6):
            for j in range(i + 1, 6):
                same_b = np.linalg.norm(b[i] - b[j]) <= COINCIDENT_RTOL * scale
                same_p = np.linalg.norm(p[i] - p[j]) <= COINCIDENT_RTOL * scale
                if same_b and same_p:
                    raise ModelError(
                        f"legs {i} and {j} join the same base and platform points; "
                        "every leg must join a distinct pair of anchors"
                    )
        object.__setattr__(self, "base_anchors", readonly_float(b))
        object.__setattr__(self, "platform_anchors", readonly_float(p))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_nodes(
        cls,
        base_nodes: ArrayLike,
        platform_nodes: ArrayLike,
        legs: Sequence[tuple[int, int]],
        *,
        name: str = "",
    ) -> GoughStewart:
        """Build a platform from node lists and a leg pairing (6-6, 6-3, 3-3, …).

        Parameters
        ----------
        base_nodes : array_like, shape (n_b, 3)
            World coordinates of the base nodes.
        platform_nodes : array_like, shape (n_p, 3)
            Platform-frame coordinates of the platform nodes.
        legs : sequence of 6 pairs ``(base_node, platform_node)``
            Node indices joined by each leg.
        """
        bn = check_finite_array(base_nodes, "base_nodes")
        pn = check_finite_array(platform_nodes, "platform_nodes")
        for arr, nm in ((bn, "base_nodes"), (pn, "platform_nodes")):
            if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
                raise ModelError(f"{nm} must have shape (n, 3); got shape {arr.shape}")
        pairs = list(legs)
        if len(pairs) != 6:
            raise ModelError(f"legs must list 6 (base_node, platform_node) pairs; got {len(pairs)}")
        bi, pi = [], []
        for k, pair in enumerate(pairs):
            try:
                b_idx, p_idx = (int(v) for v in pair)
            except (TypeError, ValueError) as exc:
                raise ModelError(f"legs[{k}] must be a pair of node indices; got {pair!r}") from exc
            if not (0 <= b_idx < bn.shape[0]) or not (0 <= p_idx < pn.shape[0]):
                raise ModelError(
                    f"legs[{k}] = ({b_idx}, {p_idx}) is out of range; base nodes "
                    f"0..{bn.shape[0] - 1}, platform nodes 0..{pn.shape[0] - 1}"
                )
            bi.append(b_idx)
            pi.append(p_idx)
        return cls(bn[bi], pn[pi], name=name)

    @classmethod
    def paper_iv_c(cls) -> GoughStewart:
        """The 3-3 octahedral platform of the paper's Section IV-C.

        Base nodes ``x1 = (-1, -1, 0)``, ``x2 = (1, -1, 0)``, ``x3 = (0, 1, 0)`` (as
        printed). The paper gives the top plate only as an isosceles triangle with
        sides 1.12, 1.12 and 1; the medial triangle of the base has exactly these
        sides (``√5/2 = 1.118``, ``1.118``, ``1``), and placing each top node over the
        midpoint of a base edge and joining it to both ends of that edge gives the
        octahedron of the paper's Fig. 3 — our choice, stated because the paper
        omits the pairing. The platform frame has its origin at the task point (the
        midpoint of the isosceles triangle's altitude, on the altitude from the apex
        over edge x1–x2) and axes parallel to the world's in the home pose.

        Platform nodes (platform frame): apex ``(0, -0.5, 0)`` over edge x1–x2,
        ``(0.5, 0.5, 0)`` over x2–x3 and ``(-0.5, 0.5, 0)`` over x3–x1.
        """
        base = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
        plat = np.array([[0.0, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]])
        legs = [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2), (0, 2)]
        return cls.from_nodes(base, plat, legs, name="paper IV-C octahedral 3-3")

    @staticmethod
    def paper_iv_c_home_position(height: float = 1.0) -> FloatArray:
        """World position of the IV-C platform frame (the task point) in the home pose.

        The task point sits over the midpoint ``(0, -0.5)`` of the base's medial
        triangle's altitude, ``height`` above the base plane.
        """
        return np.array([0.0, -0.5, float(height)])

    @classmethod
    def symmetric_6_6(
        cls,
        *,
        base_radius: float,
        platform_radius: float,
        base_half_angle: float,
        platform_half_angle: float,
    ) -> GoughStewart:
        """A 6-6 platform with three-fold and mirror symmetry (Fichter's geometry).

        Angles in radians. For ``k = 0, 1, 2`` the platform has a pair of anchors at
        ``120°k + 60° ∓ platform_half_angle`` on a circle of ``platform_radius``;
        they are joined to the base anchors at ``120°k + base_half_angle`` and
        ``120°(k+1) − base_half_angle`` on a circle of ``base_radius`` (so the base
        anchors come in pairs around 0°, 120°, 240°). Legs are ordered
        ``k = 0, 1, 2``, two per pair. With the identity rotation the pose is
        mirror-symmetric about the x–z plane (the *home* orientation); rotating
        the platform by ±90° about its normal from there is Fichter's singularity,
        at any height.
        """
        vals = {}
        for nm, v in (("base_radius", base_radius), ("platform_radius", platform_radius),
                      ("base_half_angle", base_half_angle),
                      ("platform_half_angle", platform_half_angle)):
            try:
                fv = float(v)
            except (TypeError, ValueError) as exc:
                raise ModelError(f"{nm} must be a number; got {type(v).__name__}") from exc
            if not np.isfinite(fv):
                raise ModelError(f"{nm} must be finite; got {fv}")
            vals[nm] = fv
        if vals["base_radius"] <= 0 or vals["platform_radius"] <= 0:
            raise ModelError(
                f"radii must be positive; got base_radius={vals['base_radius']}, "
                f"platform_radius={vals['platform_radius']}"
            )
        b, p = [], []
        ab, ap = vals["base_half_angle"], vals["platform_half_angle"]
        for k in range(3):
            centre = np.deg2rad(120.0 * k + 60.0)
            for sign, bang in ((-1.0, np.deg2rad(120.0 * k) + ab),
                               (1.0, np.deg2rad(120.0 * (k + 1)) - ab)):
                rb = vals["base_radius"]
                b.append([rb * np.cos(bang), rb * np.sin(bang), 0.0])
                pang = centre + sign * ap
                p.append([vals["platform_radius"] * np.cos(pang),
                          vals["platform_radius"] * np.sin(pang), 0.0])
        return cls(np.array(b), np.array(p), name="symmetric 6-6")

    # ------------------------------------------------------------------ kinematics
    def _pose(self, position: ArrayLike, rotation: ArrayLike) -> tuple[FloatArray, FloatArray]:
        pos = check_vector(position, "position", size=3)
        rot = check_rotation(rotation)
        try:
            batch = np.broadcast_shapes(pos.shape[:-1], rot.shape[:-2])
        except ValueError as exc:
            raise InputError(
                f"position (*batch, 3) and rotation (*batch, 3, 3) must have compatible batch "
                f"shapes; got {pos.shape} and {rot.shape}"
            ) from exc
        return (np.broadcast_to(pos, (*batch, 3)), np.broadcast_to(rot, (*batch, 3, 3)))

    def _legs(self, pos: FloatArray, rot: FloatArray) -> _Legs:
        """Inverse kinematics of a checked pose ``(*batch, 3)``, ``(*batch, 3, 3)`` (from
        :meth:`_pose`), batch last; refuses a pose that makes a leg length zero."""
        batch = tuple(pos.shape[:-1])
        n = int(np.prod(batch, dtype=int))
        p_l = np.ascontiguousarray(pos.reshape(n, 3).T)                     # (3, n)
        r_l = np.ascontiguousarray(rot.reshape(n, 9).T).reshape(3, 3, n)    # R[a, b] -> [a, b]
        # tip_i = r + R p_i, (3, 6, n); elementwise, so that a pose's numbers never
        # depend on the rest of its batch
        pa = self.platform_anchors.T[:, :, None]                            # (3, 6, 1)
        tips = p_l[:, None, :] + ((r_l[:, 0, None, :] * pa[0] + r_l[:, 1, None, :] * pa[1])
                                  + r_l[:, 2, None, :] * pa[2])
        vec = tips - self.base_anchors.T[:, :, None]
        lengths = np.sqrt(vec[0] * vec[0] + vec[1] * vec[1] + vec[2] * vec[2])    # (6, n)
        scale = max(float(np.abs(self.base_anchors).max()),
                    float(np.abs(self.platform_anchors).max()), 1.0)
        tiny = lengths <= ZERO_LENGTH_RTOL * scale
        if tiny.any():
            tiny_b, lengths_b = tiny.T.reshape(*batch, 6), lengths.T.reshape(*batch, 6)
            where = np.argwhere(tiny_b)[0]
            at = f" at batch index {tuple(int(i) for i in where[:-1])}" if where.size > 1 else ""
            raise InputError(
                f"the pose makes leg {int(where[-1])} length {float(lengths_b[tuple(where)]):.3g}"
                f"{at} (its two joints coincide); leg lengths must be positive"
            )
        return _Legs(batch=batch, position=p_l, rotation=r_l, tips=tips, vectors=vec,
                     lengths=lengths, unit_vectors=vec / lengths)

    def inverse_kinematics(self, position: ArrayLike, rotation: ArrayLike) -> LegState:
        """Leg vectors, lengths and unit vectors of a pose.

        Parameters
        ----------
        position : array_like, shape (*batch, 3)
            World position of the platform frame's origin.
        rotation : array_like, shape (*batch, 3, 3)
            Platform axes in world coordinates (a proper rotation).

        Returns
        -------
        LegState

        Raises
        ------
        InputError
            Wrong shapes, a rotation that is not orthonormal with determinant +1, or
            a pose that makes a leg length (numerically) zero.
        """
        return self._leg_state(*self._pose(position, rotation))

    def _leg_state(self, pos: FloatArray, rot: FloatArray) -> LegState:
        """:meth:`inverse_kinematics` of a pose already checked by :meth:`_pose`."""
        lg = self._legs(pos, rot)

        def first(a: FloatArray) -> FloatArray:        # (3, 6, n) -> (*batch, 6, 3)
            return readonly(a.transpose(2, 1, 0).reshape(*lg.batch, 6, 3))

        return LegState(
            platform_points=first(lg.tips),
            vectors=first(lg.vectors),
            lengths=readonly(lg.lengths.T.reshape(*lg.batch, 6)),
            unit_vectors=first(lg.unit_vectors),
        )

    def leg_lengths(self, position: ArrayLike, rotation: ArrayLike) -> FloatArray:
        """Leg lengths ``(*batch, 6)`` of a pose (see :meth:`inverse_kinematics`)."""
        return self.inverse_kinematics(position, rotation).lengths

    def _task_point_world(self, pos: FloatArray, rot: FloatArray,
                          task_point: ArrayLike | None) -> FloatArray:
        if task_point is None:
            return np.array(pos, dtype=float)
        tp = check_vector(task_point, "task_point", size=3)
        return pos + np.einsum("...ij,...j->...i", rot, tp)

    def inverse_jacobian(self, position: ArrayLike, rotation: ArrayLike, *,
                         task_point: ArrayLike | None = None) -> FloatArray:
        """Classical closed form ``ḋ = J_inv v_T`` (rows ``[((tip_i - t) × e_i)ᵀ, e_iᵀ]``).

        Parameters
        ----------
        position, rotation : pose, see :meth:`inverse_kinematics`
        task_point : array_like, shape (3,) or (*batch, 3), optional
            Task point in *platform* coordinates (default: the platform frame's
            origin). ``v_T = [ω; v_t]`` in world axes, ``v_t`` the velocity of the
            task point.

        Returns
        -------
        ndarray, shape (*batch, 6, 6)
        """
        pos, rot = self._pose(position, rotation)
        legs = self._leg_state(pos, rot)
        t = self._task_point_world(pos, rot, task_point)
        e = legs.unit_vectors
        moment = np.cross(legs.platform_points - t[..., None, :], e)
        return np.concatenate([moment, e], axis=-1)

    def closed_form_jacobian(self, position: ArrayLike, rotation: ArrayLike, *,
                             task_point: ArrayLike | None = None,
                             task: Literal["translation", "twist"] = "translation",
                             frame: TaskFrame = "world",
                             rtol: float = DEFAULT_RTOL) -> FloatArray:
        """Manipulability Jacobian from the closed form: rows of ``J_inv⁻¹``.

        Parameters
        ----------
        position, rotation : pose, see :meth:`inverse_kinematics`
        task_point : array_like, shape (3,) or (*batch, 3), optional
            Task point in platform coordinates (see :meth:`inverse_jacobian`).
        task : {"translation", "twist"}
        frame : {"world", "platform"}
        rtol : float, optional
            Relative tolerance of the rank decision on ``J_inv`` (the library's
            policy, :func:`manipulability.linalg.decide_rank`).

        Returns
        -------
        ndarray, shape (*batch, 6, 6) for ``task="twist"``, (*batch, 3, 6) for
        ``"translation"``.

        Raises
        ------
        SingularConfigurationError
            At a singular pose (``J_inv`` of rank < 6 under the tolerance policy),
            where no finite Jacobian exists; the error's ``decision`` holds the
            rank decision and its margin. Use :meth:`constrained_jacobians` with
            :func:`manipulability.analyze` to classify the singularity.
        """
        check_choice(task, ("translation", "twist"), "task")
        check_choice(frame, _FRAMES, "frame")
        tol = check_rtol(rtol, DEFAULT_RTOL)
        jinv = self.inverse_jacobian(position, rotation, task_point=task_point)
        dec = decide_rank("rank of the 6x6 inverse Jacobian J_inv",
                          np.linalg.svd(jinv, compute_uv=False), tol)
        if np.any(dec.rank < 6):
            bad = dec.rank < 6
            where = ""
            one = dec
            if dec.batch_shape:
                idx = tuple(int(i) for i in np.argwhere(bad)[0])
                where = f" at batch index {idx}"
                one = dec[idx]
            raise SingularConfigurationError(
                f"the pose{where} is singular ({one.describe()}); no finite closed-form "
                "Jacobian exists there. Use constrained_jacobians(...).analyze() to "
                "classify the singularity",
                decision=dec,
            )
        jf: FloatArray = np.asarray(np.linalg.inv(jinv), dtype=float)
        if frame == "platform":
            _, rot = self._pose(position, rotation)
            jf = rotate_jacobian(jf, np.swapaxes(rot, -1, -2))
        out: FloatArray = jf if task == "twist" else jf[..., 3:, :]
        return out

    def forward_kinematics(
        self,
        lengths: ArrayLike,
        *,
        initial_position: ArrayLike,
        initial_rotation: ArrayLike | None = None,
        tol: float = 1e-12,
        max_iter: int = 50,
        strict: bool | None = None,
    ) -> PlatformPose:
        """Pose from leg lengths: damped Gauss–Newton with the 6×6 inverse Jacobian.

        The batched solver of :func:`manipulability.solvers.damped_gauss_newton` on the
        relative leg-length errors, stepping the pose by a twist ``[δω; δp]``
        (``R ← exp(δω) R``, ``p ← p + δp``: a retraction on SO(3) × R³); every pose of
        a batch has its own damping and iterations. A Gough–Stewart platform has up
        to 40 assembly modes; the solver returns the one its iteration reaches from
        the initial guess. A pose counts as converged when it reproduces the lengths
        to ``tol`` (relative to the largest length) — never a silent wrong pose: the
        non-converged ones raise or are flagged (``strict``), as in
        :meth:`manipulability.multibody.Mechanism.assemble`.

        Parameters
        ----------
        lengths : array_like, shape (*batch, 6)
            Positive leg lengths.
        initial_position : array_like, shape (*batch, 3) or (3,)
        initial_rotation : array_like, shape (*batch, 3, 3) or (3, 3), optional
            Default: identity.
        tol : float
            Convergence tolerance on ``max |d(pose) - lengths| / max(lengths)``.
        max_iter : int
        strict : bool, optional
            Raise :class:`~manipulability.errors.AssemblyError` when a pose does not
            converge. Default: raise for one pose, flag each pose of a batch
            (``converged``).

        Returns
        -------
        PlatformPose
            Unpacks as ``(position, rotation)``, shapes ``(*batch, 3)`` and
            ``(*batch, 3, 3)``.

        Raises
        ------
        InputError
            Non-positive or non-finite lengths, bad shapes.
        AssemblyError
            With ``strict``: a pose did not converge (lengths not reachable near the
            guess, or the iteration stalled at a singular pose).
        """
        d = check_vector(lengths, "lengths", size=6)
        if np.any(d <= 0):
            raise InputError(f"lengths must be positive; got minimum {float(d.min()):.3g}")
        tol = check_positive(tol, "tol")
        max_iter = int(check_positive(max_iter, "max_iter", integer=True))
        rot0 = np.eye(3) if initial_rotation is None else initial_rotation
        pos, rot = self._pose(initial_position, rot0)
        batch = np.broadcast_shapes(d.shape[:-1], pos.shape[:-1])
        n_flat = int(np.prod(batch, dtype=int))
        d_flat = np.broadcast_to(d, (*batch, 6)).reshape(n_flat, 6)
        scale = d_flat.max(axis=-1)
        # x = [R (9, row-major), p (3)]
        x0 = np.concatenate([np.broadcast_to(rot, (*batch, 3, 3)).reshape(n_flat, 9),
                             np.broadcast_to(pos, (*batch, 3)).reshape(n_flat, 3)], axis=1)
        base, anchors = self.base_anchors, self.platform_anchors

        def fun(x: FloatArray, idx: Any) -> tuple[FloatArray, FloatArray]:
            r_m, p = x[:, :9].reshape(-1, 3, 3), x[:, 9:]
            arm = np.einsum("mij,kj->mki", r_m, anchors)      # R a_k
            vec = p[:, None, :] + arm - base
            cur = np.linalg.norm(vec, axis=-1)
            e = vec / np.where(cur > 0, cur, 1.0)[..., None]
            # d|l_k| = (R a_k × e_k)·δω + e_k·δp: the rows of the inverse Jacobian
            jinv = np.concatenate([np.cross(arm, e), e], axis=-1)
            sc = scale[idx][:, None]
            return (cur - d_flat[idx]) / sc, jinv / sc[..., None]

        def retract(x: FloatArray, step: FloatArray, idx: Any) -> FloatArray:
            r_m = exp_rotation(step[:, :3], check=False) @ x[:, :9].reshape(-1, 3, 3)
            return np.concatenate([nearest_rotation(r_m).reshape(-1, 9), x[:, 9:] + step[:, 3:]],
                                  axis=1)

        # the solver's threshold is on |r|₂ ≥ max |r|: tol on it guarantees the promise
        res = damped_gauss_newton(fun, retract, x0, tol=tol, max_iter=max_iter)
        r_m, p = res.x[:, :9].reshape(-1, 3, 3), res.x[:, 9:]
        with np.errstate(all="ignore"):
            cur = np.linalg.norm(p[:, None, :] + np.einsum("mij,kj->mki", r_m, anchors) - base,
                                 axis=-1)
            resid = np.abs(cur - d_flat).max(axis=-1) / scale
        ok = res.converged & (resid <= tol)
        if strict is None:
            strict = not batch
        if strict and not bool(np.all(ok)):
            bad = int(np.flatnonzero(~ok)[0])
            where = "" if not batch else (
                f" (pose {tuple(int(i) for i in np.unravel_index(bad, batch))} of the batch, "
                f"{int(np.sum(~ok))} of {ok.size} failed)")
            if not res.finite[bad]:
                raise AssemblyError("forward kinematics diverged: the leg lengths are not "
                                    f"finite at the initial guess{where}")
            raise AssemblyError(
                f"forward kinematics did not converge in {int(res.iterations[bad])} "
                f"iterations: the largest relative leg-length error is {float(resid[bad]):.3g} "
                f"(tolerance {tol:g}){where}; the lengths may be unreachable, or the initial "
                "guess is too far from a solution"
            )
        position, r_out = p.reshape(*batch, 3), r_m.reshape(*batch, 3, 3)
        if not batch:
            return PlatformPose(readonly_float(position), readonly_float(r_out),
                                float(resid[0]), int(res.iterations[0]), bool(ok[0]))
        return PlatformPose(readonly_float(position), readonly_float(r_out),
                            readonly_float(resid.reshape(batch)),
                            readonly(res.iterations.reshape(batch)), readonly(ok.reshape(batch)))

    # ------------------------------------------------------------------ the paper's formulation
    def constrained_jacobians(
        self,
        position: ArrayLike,
        rotation: ArrayLike,
        *,
        task_point: ArrayLike | None = None,
        task: StewartTask = "translation",
        frame: TaskFrame = "world",
        spin_constraints: bool = True,
    ) -> System:
        """The 42-rate formulation of eqs. (8)–(11) at a pose.

        Per leg (eq. 8–9): ``[ω_i + W_i; ḋ_i e_i − d_i e_i × ω_i] = A_i v_T`` with
        ``A_i`` of eq. (4), ``L_it = t − tip_i`` (``t`` the task point). Stacked:
        ``J θ̇ = A v_T``; ``J_C = [J_c1; Ã J]`` (eq. 11) with ``J_c1`` the leg-spin
        rows ``e_iᵀ ω_i = 0`` and ``Ã`` the annihilator of ``A`` whose block row
        ``k`` is ``A_{k+1}⁻¹ x_{k+1} − A_0⁻¹ x_0`` (``k = 0 … 4``; "the twist at the
        task point computed from leg ``k+1`` equals that from leg 0").

        Parameters
        ----------
        position, rotation : pose, see :meth:`inverse_kinematics`
        task_point : array_like, shape (3,) or (*batch, 3), optional
            Task point in platform coordinates (default: the platform frame origin).
        task : {"translation", "twist", "as_printed"}
            ``"twist"``: ``J_T = A⁺ J`` (6 rows, ``[ω; v_t]``); ``"translation"``:
            its last three rows (velocity of the task point); ``"as_printed"``:
            eq. (37) literally, the mean leg-tip velocity (velocity of the centroid
            of the leg tips; see the module docstring).
        frame : {"world", "platform"}
            Axes in which the task rows are expressed.
        spin_constraints : bool
            Include the six rows ``e_iᵀ ω_i = 0``. Without them each leg can spin
            about its own axis with all actuators locked — a passive internal
            motion that does not move the platform, so the ellipsoid is unchanged.

        Returns
        -------
        System
            ``extras``: ``task_point`` (*batch, 3), world coordinates of the point whose
            velocity the task rows give (the centroid of the leg tips for
            ``"as_printed"``), and ``task``, ``frame``, ``spin_constraints``.
        """
        check_choice(task, _TASKS, "task")
        check_choice(frame, _FRAMES, "frame")
        pos, rot = self._pose(position, rotation)
        lg = self._legs(pos, rot)
        # everything below is batch last, (..., n): one vector operation per entry
        if task_point is None:
            t = lg.position
        else:
            tp = check_vector(task_point, "task_point", size=3)
            try:
                batch = np.broadcast_shapes(lg.batch, tp.shape[:-1])
            except ValueError as exc:
                raise InputError(
                    f"task_point (*batch, 3) must broadcast against the pose's batch "
                    f"{lg.batch}; got shape {tp.shape}") from exc
            if batch != lg.batch:              # the task points add batch dimensions
                lg = self._legs(np.broadcast_to(pos, (*batch, 3)),
                                np.broadcast_to(rot, (*batch, 3, 3)))
            tp_l = np.broadcast_to(tp, (*batch, 3)).reshape(-1, 3).T
            t = lg.position + (lg.rotation * tp_l[None, :, :]).sum(axis=1)   # r + R tp
        batch, n = lg.batch, lg.position.shape[-1]
        # chunks of poses keep the temporaries in cache; the results are written in place
        # J_T is written batch last, the layout the analysis reads; the System gets the
        # (…, m, 42) view of it
        jt_l = np.empty((6 if task == "twist" else 3, 42, n))
        j_c: FloatArray | None = None
        chain_blocks = None
        if spin_constraints:
            vals, free = np.zeros((7, 14, 5, n)), np.zeros((1, 12, n))
            # the block form (manipulability.blocks): J_C itself is scattered only if asked
            chain_blocks = _paper_blocks(vals, free, batch)
        else:
            j_c = np.zeros((n, 30, 42))
            vals, free = np.zeros((7, 14, 5, min(n, _CHUNK))), np.zeros((1, 12, min(n, _CHUNK)))
        to_base = self.base_anchors.T[:, :, None]
        for lo in range(0, n, _CHUNK):
            c = slice(lo, min(lo + _CHUNK, n))
            t_c, tips, e = t[:, c], lg.tips[..., c], lg.unit_vectors[..., c]
            if j_c is None:
                _closure_blocks(vals[..., c], free[..., c], t_c[:, None, :] - tips,
                                t_c[:, None, :] - to_base, e)
            else:                       # the scratch blocks' zeros are never written
                m = c.stop - lo
                _closure_blocks(vals[..., :m], free[..., :m], t_c[:, None, :] - tips,
                                t_c[:, None, :] - to_base, e)
                _loops_dense(j_c[c], vals[..., :m])
            jt = _task_jacobian(task, e, lg.vectors[..., c], tips, t_c,
                                lg.rotation[..., c] if frame == "platform" else None)
            jt_l[..., c] = jt
        j_t = jt_l.transpose(2, 0, 1).reshape(*batch, jt_l.shape[0], 42)
        if j_c is not None:
            j_c = j_c.reshape(*batch, 30, 42)
        off = 6 if spin_constraints else 0
        if task == "as_printed":
            t_rep = lg.tips.mean(axis=1)                # the centroid of the leg tips
            labels: tuple[str, ...] = ("vx", "vy", "vz")
        else:
            t_rep = t
            labels = ("vx", "vy", "vz") if task == "translation" else (
                "wx", "wy", "wz", "vx", "vy", "vz")
        rows = {"spin": slice(0, 6)} if spin_constraints else {}
        rows.update({f"leg{k + 2}-leg1": slice(off + 6 * k, off + 6 * k + 6) for k in range(5)})
        blocks = {f"d{i + 1}": slice(i, i + 1) for i in range(6)}
        for i in range(6):
            blocks[f"omega{i + 1}"] = slice(6 + 6 * i, 9 + 6 * i)
            blocks[f"W{i + 1}"] = slice(9 + 6 * i, 12 + 6 * i)
        kinds = {name: "loop" for name in rows if name != "spin"}
        kinds["spin"] = "spin"
        kinds.update({name: "joint" for name in blocks})
        active = np.zeros(42, dtype=bool)
        active[:6] = True
        return System._from_builder(       # the builder's own fresh arrays, not re-checked
            j_c, j_t, active, _JOINT_LABELS, labels,
            row_blocks=rows, column_blocks=blocks, block_kinds=kinds,
            name=self.name, mechanism=self,
            description=f"Gough–Stewart platform, 42-rate formulation (eqs. 8–11); task "
                        f"{task!r} in {frame} axes"
                        + ("" if spin_constraints else ", without the leg-spin constraints"),
            extras={"task_point": np.ascontiguousarray(t_rep.T).reshape(*batch, 3),
                    "task": task, "frame": frame,
                    "spin_constraints": bool(spin_constraints)},
            blocks=chain_blocks,
        )

    def joint_rates_from_twist(self, position: ArrayLike, rotation: ArrayLike,
                               twist: ArrayLike, *,
                               task_point: ArrayLike | None = None) -> FloatArray:
        """The 42 joint rates (eq. 8) that move the platform with twist ``v_T``, no leg spin.

        ``ḋ_i = e_i · v_i``, ``ω_i = e_i × v_i / d_i``, ``W_i = ω − ω_i`` with
        ``v_i = v_t + ω × (tip_i − t)`` the velocity of tip ``i``. Useful to check
        ``J_C θ̇ = 0`` and ``J_T θ̇ = v_T``.

        Parameters
        ----------
        twist : array_like, shape (*batch, 6)
            ``[ω; v_t]`` in world axes, ``v_t`` the velocity of ``task_point``.

        Returns
        -------
        ndarray, shape (*batch, 42)
        """
        pos, rot = self._pose(position, rotation)
        tw = check_vector(twist, "twist", size=6)
        legs = self._leg_state(pos, rot)
        t = self._task_point_world(pos, rot, task_point)
        w, v = tw[..., :3], tw[..., 3:]
        vt = v[..., None, :] + np.cross(w[..., None, :], legs.platform_points - t[..., None, :])
        e = legs.unit_vectors
        ddot = np.einsum("...ij,...ij->...i", e, vt)
        w_leg = np.cross(e, vt) / legs.lengths[..., None]
        w_rel = w[..., None, :] - w_leg
        batch = ddot.shape[:-1]
        per_leg = np.concatenate([w_leg, w_rel], axis=-1).reshape(*batch, 36)
        return np.concatenate([ddot, per_leg], axis=-1)


# ---------------------------------------------------------------------- Section IV-C
def paper_stewart_cases(*, height: float = 1.0,
                        task: StewartTask = "translation") -> tuple[System, ...]:
    """The three configurations of Section IV-C, as systems.

    Choices (the paper omits them; none is fitted to the printed numbers):

    * platform and pairing: :meth:`GoughStewart.paper_iv_c` (medial-triangle
      octahedron);
    * home pose: platform horizontal, its task point over ``(0, -0.5)`` at
      ``height`` (default 1, the base's half-width) above the base plane;
    * cases 2 and 3 rotate the platform about its task point (the task frame is
      attached to the platform): 45° about ``[0.71, 0.71, 0]`` and 22.5° about
      ``[0, 0, 1]``.

    Parameters
    ----------
    height : float
        Height of the task point above the base plane in the home pose.
    task : {"translation", "twist", "as_printed"}
        Task rows (see :meth:`GoughStewart.constrained_jacobians`).

    Returns
    -------
    tuple of 3 System
        Each with ``name`` ("case 1" …), ``description``, ``mechanism`` (the
        :class:`GoughStewart` platform), ``reference["paper_lengths"]`` (the principal
        axis lengths the paper prints, with their source) and ``extras["position"]``,
        ``extras["rotation"]`` (the platform pose) besides the builder's extras.
    """
    try:
        h = float(height)
    except (TypeError, ValueError) as exc:
        raise InputError(f"height must be a number; got {type(height).__name__}") from exc
    if not np.isfinite(h) or h <= 0:
        raise InputError(f"height must be a positive finite number; got {h}")
    plat = GoughStewart.paper_iv_c()
    pos = GoughStewart.paper_iv_c_home_position(h)
    specs = (
        ("case 1", "platform horizontal", np.eye(3)),
        ("case 2", "task frame rotated 45° about [0.71, 0.71, 0]",
         rotation_about([0.71, 0.71, 0.0], np.pi / 4)),
        ("case 3", "task frame rotated 22.5° about [0, 0, 1]",
         rotation_about([0.0, 0.0, 1.0], np.pi / 8)),
    )
    out = []
    for (name, desc, rot), lengths in zip(specs, PAPER_IV_C_LENGTHS, strict=True):
        jac = plat.constrained_jacobians(pos, rot, task=task)
        out.append(replace(
            jac, name=name, description=desc,
            reference={"paper_lengths": {"value": list(lengths),
                                         "source": "Wen & Wilfinger, Section IV-C"}},
            extras={**jac.extras, "position": pos, "rotation": rot}))
    return tuple(out)


#: The chain structure of the 42-rate J_C with the leg-spin rows (eq. 11): loop k
#: (legs k + 2 and 1) and the spin row of leg k + 2 touch leg k + 2's six passive
#: rates (its own) and leg 1's (shared); the spin row of leg 1 touches leg 1's only.
_PAPER_STRUCTURE = ChainStructure(
    rows=tuple(np.array([1 + k, *range(6 + 6 * k, 12 + 6 * k)]) for k in range(5)),
    columns=tuple(np.arange(6 + 6 * k, 12 + 6 * k) for k in range(5)),
    shared=np.arange(6), free_rows=np.array([0]))
_PAPER_ACT = np.array([[0, k + 1] for k in range(5)])


_PAPER_ROWS = np.stack(_PAPER_STRUCTURE.rows)
_PAPER_COLS = np.stack(_PAPER_STRUCTURE.columns)
#: Poses per chunk of the builder's vector operations (their temporaries stay in cache).
_CHUNK = 2048


@dataclass(frozen=True, eq=False)
class _Legs:
    """Inverse kinematics of a batch of checked poses, batch last (``n`` poses, C order
    of ``batch``): ``position`` (3, n), ``rotation`` (3, 3, n), ``tips``, ``vectors``,
    ``unit_vectors`` (3, 6, n) — component, leg, pose — and ``lengths`` (6, n)."""

    batch: tuple[int, ...]
    position: FloatArray
    rotation: FloatArray
    tips: FloatArray
    vectors: FloatArray
    lengths: FloatArray
    unit_vectors: FloatArray


#: The nonzero entries ``(row, column, component of x, sign)`` of ``[x]× =
#: [[0, −x2, x1], [x2, 0, −x0], [−x1, x0, 0]]``.
_SKEW_ENTRIES = ((0, 1, 2, -1), (0, 2, 1, 1), (1, 0, 2, 1), (1, 2, 0, -1), (2, 0, 1, -1),
                 (2, 1, 0, 1))


def _put_skew(dst: FloatArray, x: FloatArray, sign: float) -> None:
    """Write ``sign [x]×`` into ``dst`` (3, 3, ...) — its diagonal left as it is (zero)
    — from ``x`` (3, ...) broadcast against ``dst[0, 0]``."""
    for r, c, comp, sgn in _SKEW_ENTRIES:
        if sgn * sign > 0:
            np.copyto(dst[r, c], x[comp])
        else:
            np.negative(x[comp], out=dst[r, c])


def _add_skew(dst: FloatArray, x: FloatArray, scale: float) -> None:
    """``dst += scale [x]×`` for ``dst`` (3, 3, ...) and ``x`` (3, ...)."""
    for r, c, comp, sgn in _SKEW_ENTRIES:
        dst[r, c] += (sgn * scale) * x[comp]


def _closure_blocks(vals: FloatArray, free: FloatArray, lever: FloatArray, to_base: FloatArray,
                    e: FloatArray) -> None:
    """Write the blocks ``values`` (7, 14, 5, n) and ``free`` (1, 12, n) of the 42-rate
    ``J_C`` with the spin rows into ``vals``, ``free`` (zero where ``J_C`` is) from the
    levers ``L_i = t − tip_i``, ``t − b_i`` and the leg directions ``e_i`` (3, 6, n).

    Loop ``k`` (leg ``i = k + 1`` against leg 0) has the rows ``[spin of leg i; loop k]``
    and the columns ``[ω_i, W_i | ω_0, W_0 | ḋ_0, ḋ_i]``; its loop rows are
    ``A_i⁻¹ J_i − A_0⁻¹ J_0`` with ``A_i⁻¹ J_i = [[0, I, I], [e_i, −[t − b_i]×, −[L_i]×]]``
    on ``[ḋ_i, ω_i, W_i]`` (``−d_i [e_i]× − [L_i]× = −[t − b_i]×`` as
    ``d_i e_i = tip_i − b_i``)."""
    vals[0, 0:3] = e[:, 1:]                              # e_iᵀ ω_i = 0
    for a in range(3):
        vals[1 + a, a] = 1.0                             # ω_i + W_i − ω_0 − W_0
        vals[1 + a, 3 + a] = 1.0
        vals[1 + a, 6 + a] = -1.0
        vals[1 + a, 9 + a] = -1.0
    low = vals[4:7]
    _put_skew(low[:, 0:3], to_base[:, 1:], -1.0)
    _put_skew(low[:, 3:6], lever[:, 1:], -1.0)
    _put_skew(low[:, 6:9], to_base[:, 0], 1.0)
    _put_skew(low[:, 9:12], lever[:, 0], 1.0)
    np.negative(e[:, 0][:, None, :], out=low[:, 12])
    low[:, 13] = e[:, 1:]
    free[0, 0:3] = e[:, 0]                               # e_0ᵀ ω_0 = 0


def _written_pattern() -> NDArray[np.bool_]:
    """The entries :func:`_closure_blocks` writes (the others stay zero): its blocks for
    unit levers and directions, where no written entry vanishes."""
    vals, free = np.zeros((7, 14, 5, 1)), np.zeros((1, 12, 1))
    one = np.ones((3, 6, 1))
    _closure_blocks(vals, free, one, one, one)
    pat = np.any(vals != 0, axis=(2, 3))
    pat.setflags(write=False)
    return pat


def _paper_blocks(vals: FloatArray, free: FloatArray, batch: tuple[int, ...]) -> ChainBlocks:
    """The :class:`~manipulability.blocks.ChainBlocks` of :func:`_closure_blocks`."""
    return ChainBlocks(structure=_PAPER_STRUCTURE, shape=(36, 42), active=np.arange(6),
                       passive=np.arange(6, 42),
                       classes=(BlockClass(rows=_PAPER_ROWS, cols=_PAPER_COLS,
                                           act=_PAPER_ACT, values=vals,
                                           pattern=_PAPER_PATTERN),),
                       free=free, batch_shape=tuple(batch))


_PAPER_PATTERN = _written_pattern()


def _loops_dense(out: FloatArray, vals: FloatArray) -> None:
    """Scatter the loop rows of the blocks of :func:`_closure_blocks` into ``out``
    (n, 30, 42), zero elsewhere: ``J_C`` without the spin rows."""
    for k in range(5):
        loop = out[:, 6 * k:6 * k + 6]
        blk = vals[1:, :, k, :].transpose(2, 0, 1)      # (n, 6, 14)
        loop[:, :, 12 + 6 * k:18 + 6 * k] = blk[:, :, 0:6]    # leg k + 2's ω, W
        loop[:, :, 6:12] = blk[:, :, 6:12]                     # leg 1's ω, W
        loop[:, :, 0] = blk[:, :, 12]                          # ḋ_1
        loop[:, :, k + 1] = blk[:, :, 13]                      # ḋ_{k+2}


def _gram_inverse(lc: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The blocks of ``H = (AᵀA)⁻¹`` that the task rows need, in closed form.

    ``AᵀA = Σ [[I + S_iᵀS_i, −S_i], [S_i, I]]`` (``S_i = [L_i]×``). With the leg-tip
    centroid ``c``, ``u = t − c`` (3, n) and the centred levers ``L_i − u = c − tip_i``
    (``lc``, (3, 6, n)), the Schur complement of its lower right ``6 I`` is
    ``C = 6 I + Σ (|c − tip_i|² I − (c − tip_i)(c − tip_i)ᵀ)`` (symmetric, ``≥ 6 I``:
    always invertible) and, with ``K = C⁻¹`` and ``U = [u]×``,
    ``H = [[K, K U], [−U K, I/6 − U K U]]``. Returns ``K`` and ``Q = −U K`` (3, 3, n)."""
    s = {(a, b): (lc[a] * lc[b]).sum(axis=0) for a in range(3) for b in range(a, 3)}
    tr = s[0, 0] + s[1, 1] + s[2, 2] + 6.0
    c00, c11, c22 = tr - s[0, 0], tr - s[1, 1], tr - s[2, 2]
    c01, c02, c12 = -s[0, 1], -s[0, 2], -s[1, 2]
    adj = np.empty((3, 3, u.shape[-1]))                  # the adjugate of C
    adj[0, 0] = c11 * c22 - c12 * c12
    adj[1, 1] = c00 * c22 - c02 * c02
    adj[2, 2] = c00 * c11 - c01 * c01
    adj[0, 1] = adj[1, 0] = c02 * c12 - c01 * c22
    adj[0, 2] = adj[2, 0] = c01 * c12 - c02 * c11
    adj[1, 2] = adj[2, 1] = c01 * c02 - c00 * c12
    k_inv = adj
    k_inv /= c00 * adj[0, 0] + c01 * adj[0, 1] + c02 * adj[0, 2]
    q = np.cross(k_inv, u[:, None, :], axis=0)           # Q[:, c] = K[:, c] × u
    return k_inv, q


def _matvec(x: FloatArray, v: FloatArray) -> FloatArray:
    """``X v_i`` (3, 6, n) for ``X`` (3, 3, n) and the legs' vectors ``v`` (3, 6, n)."""
    return (x[:, 0, None, :] * v[0] + x[:, 1, None, :] * v[1]) + x[:, 2, None, :] * v[2]


def _task_jacobian(task: str, e: FloatArray, vec: FloatArray, tips: FloatArray, t: FloatArray,
                   rot: FloatArray | None) -> FloatArray:
    """``J_T`` batch last, (3 or 6, 42, n), from the legs' directions ``e``, vectors
    ``vec`` and tips (3, 6, n) and the task point ``t`` (3, n); its rows in the
    platform axes when the rotations ``rot`` (3, 3, n) are given (else world axes)."""
    n = e.shape[-1]
    out = np.empty((6 if task == "twist" else 3, 42, n))
    if task == "as_printed":
        # eq. (37) literally: the mean of the legs' tip velocities (linear rows of J)
        _task_rows(out, None, 1.0 / 6.0, e, vec)
    else:
        # A⁺ J = (AᵀA)⁻¹ Aᵀ J in closed form (see _gram_inverse and _task_rows)
        centroid = tips.mean(axis=1)
        lc = centroid[:, None, :] - tips                                 # c − tip_i
        k_inv, q = _gram_inverse(lc, t - centroid)
        if task == "twist":
            _task_rows(out[:3], (k_inv, lc), 0.0, e, vec)
        _task_rows(out[-3:], (q, lc), 1.0 / 6.0, e, vec)
    if rot is not None:                                                  # rows ← Rᵀ rows
        for b in range(0, out.shape[0], 3):
            blk = out[b:b + 3].copy()
            for a in range(3):
                row = out[b + a]
                np.multiply(rot[0, a], blk[0], out=row)
                row += rot[1, a] * blk[1]
                row += rot[2, a] * blk[2]
    return out


def _task_rows(out: FloatArray, h_rows: tuple[FloatArray, FloatArray] | None, flag: float,
               e: FloatArray, vec: FloatArray) -> None:
    """Three rows of ``J_T`` (3, 42, n) of the platform twist, batch last.

    ``A⁺ J`` column by column, with ``H1 = H[:, :3]``, ``H2 = H[:, 3:]`` of
    :func:`_gram_inverse` and ``M_i = H2 − H1 [L_i]×``: ``J_T[:, W_i] = H1``,
    ``J_T[:, ḋ_i] = M_i e_i``, ``J_T[:, ω_i] = H1 − d_i M_i [e_i]×``. The rows of ``H``
    are ``X = H1`` and ``M_i = flag I − X [c − tip_i]×`` (angular rows: ``X = K``,
    ``flag = 0``; linear rows: ``X = Q``, ``flag = 1/6``), so that, with ``l_i = d_i e_i``
    and ``[a]×[b]× = b aᵀ − (a·b) I``::

        J_T[:, ḋ_i] = flag e_i − X ((c − tip_i) × e_i)
        J_T[:, ω_i] = (1 − (c − tip_i)·l_i) X + (X l_i)(c − tip_i)ᵀ − flag [l_i]×

    ``h_rows`` is ``(X, c − tip_i)`` ((3, 3, n), (3, 6, n)); ``None`` (``X = 0``,
    ``flag = 1/6``) is eq. (37) as printed: the mean leg-tip velocity. ``e``, ``vec``:
    the legs' directions and vectors ``l_i`` (3, 6, n)."""
    n = out.shape[-1]
    # a view (out is a contiguous (3, 42, n)): [row, leg, (ω, W), component, n]
    per_leg = out[:, 6:, :].reshape(3, 6, 2, 3, n)
    om, w = per_leg[:, :, 0], per_leg[:, :, 1]
    if h_rows is None:
        np.multiply(e, flag, out=out[:, :6])
        om[...] = 0.0
        w[...] = 0.0
    else:
        x, lc = h_rows
        w[...] = x[:, None, :, :]
        g = np.cross(lc, e, axis=0)                      # (c − tip_i) × e_i
        np.multiply(e, flag, out=out[:, :6])
        out[:, :6] -= _matvec(x, g)
        alpha = 1.0 - (lc[0] * vec[0] + lc[1] * vec[1] + lc[2] * vec[2])
        xl = _matvec(x, vec)
        np.multiply(alpha[None, :, None, :], x[:, None, :, :], out=om)
        lc_t = lc.transpose(1, 0, 2)                     # (leg, component, n)
        for r in range(3):
            om[r] += xl[r][:, None, :] * lc_t
    if flag:
        _add_skew(om.transpose(0, 2, 1, 3), vec, -flag)  # − flag [l_i]×, (row, comp, leg, n)
