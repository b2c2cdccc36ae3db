"""Capacity polytopes of constrained mechanisms: what the task frame can do with
these motors.

The ellipsoids of :mod:`manipulability.analysis` answer "how well, per unit norm of
actuator effort". The polytopes here answer "what, with every actuator within its
limit":

* :func:`velocity_polytope` — the task twists ``v = J_T θ̇`` over the motions the
  constraints allow, ``θ̇ = N(J_C) x``, with every active rate in its box
  ``lower_i ≤ θ̇_a,i ≤ upper_i``. The directions the task can move in with every
  actuator locked (an unstable singularity) are reported as *unbounded directions*
  (:attr:`Polytope.lineality`), not as a huge finite polytope. When the mechanism is
  over-actuated the box is cut by the subspace of feasible active rates first.
* :func:`force_polytope` — the task wrenches ``f_T`` the mechanism can exert (or
  resist) with every actuator torque in its box, from the full statics of eq. (13),
  ``[τ; 0] = J_Tᵀ f_T + J_Cᵀ f_C``: the constraint forces ``f_C`` are free, so the
  internal forces of hyperstatic and over-actuated systems (squeeze forces, foot
  force redistribution) are used to relieve the actuators. ``internal_forces=False``
  gives the polytope of the least-norm statics instead (no redistribution), for
  comparison. Contact unilaterality and linearised friction cones
  (:func:`manipulability.contacts.linearized_cone`) are optional extra constraints
  on the contact row blocks.

Both reduce to one computation: the image ``P {w : lower ≤ M w ≤ upper}`` of a
polyhedron under a linear map. Without cones it is
``P M⁺ (box ∩ R(M)) ⊕ P N(M)``: the box is cut by a subspace (scipy's
``HalfspaceIntersection``, or its corners when the cut is the whole box), mapped,
and the convex hull taken (scipy's ``ConvexHull``) *after reducing to the affine
hull* — so flat polytopes at degenerate configurations are no Qhull error. With
cones the projection is computed by linear programs (scipy's ``linprog``, HiGHS) in
the iterative convex-hull scheme used by pycapacity: support points along the
normals of the current hull's facets until no facet moves.

Conventions: twists ``[ω; v]`` and wrenches ``[τ; f]`` in the task coordinates of
the system (``system.task_labels``); active joints in ascending column order
(``system.active_indices``); ``f_T`` is the wrench the mechanism exerts at the task
frame (the sign of eq. 16). Mixed angular and linear components share one volume
and one inscribed radius only through the units the caller chose.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import product
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import sparse
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ._validation import check_rtol, check_vector, readonly
from .analysis import row_norms
from .contacts import ContactModel, linearized_cone
from .errors import InputError, ManipulabilityError
from .linalg import DEFAULT_RTOL, null_space, orth, svd

if TYPE_CHECKING:
    from .analysis import Analysis
    from .system import System

FloatArray = NDArray[np.float64]

__all__ = [
    "Polytope",
    "contact_models",
    "force_polytope",
    "polyhedron_image",
    "velocity_polytope",
]

#: The largest box whose corners are enumerated directly (2**n corners).
_MAX_CORNERS = 16
#: The largest section of a box (by a proper subspace) whose vertices are enumerated
#: by Qhull; larger ones are projected by linear programs in the task space.
_MAX_SECTION_DIM = 4


class UnboundedPolytopeError(ManipulabilityError):
    """Kept for compatibility: one-sided unbounded polytopes are now represented
    (:attr:`Polytope.rays`) and no longer raise."""


# ----------------------------------------------------------------------- the record
@dataclass(frozen=True, eq=False)
class Polytope:
    """A convex polyhedron ``conv(vertices) + cone(rays) + span(lineality)`` in task
    coordinates (a polytope when both are empty).

    Build it with :meth:`from_vertices` or the capacity functions; the constructor
    does not check.

    Attributes
    ----------
    vertices : ndarray, shape (p, m)
        Vertices of the bounded part, which lies in the orthogonal complement of
        :attr:`lineality`.
    A, b : ndarray, shapes (f, m) and (f,)
        Half-space form: the polytope is exactly ``{x : A x ≤ b}``. Rows of unit norm;
        a flat polytope has a pair of opposite rows per direction normal to its affine
        hull (``x·c ≤ β`` and ``−x·c ≤ −β``). Every row is orthogonal to
        :attr:`lineality`.
    lineality : ndarray, shape (m, l)
        Orthonormal basis of the directions along which the polytope is unbounded
        (both senses): the unstable directions of a velocity polytope, the
        unmanipulable directions of a force polytope.
    dim : int
        Dimension of the affine hull of the polytope (vertices, rays and lineality).
    hull_basis : ndarray, shape (m, d)
        Orthonormal basis of the directions of the affine hull of the vertices and
        rays (``d = dim - l``).
    center : ndarray, shape (m,)
        Centroid of the vertices (a point of the affine hull).
    hull_volume : float
        ``d``-dimensional volume of the bounded part within its affine hull (the
        length of a segment, the area of a flat polygon); ``inf`` with rays.
    faces : tuple of tuple of int
        For ``d`` = 2 or 3: the facets as vertex-index polygons in cyclic order (one
        polygon when ``d = 2``; the segment's two ends when ``d = 1``); empty with
        rays (draw :meth:`truncated`).
    kind : str
        ``"velocity"``, ``"force"``, ``"wrench"``, …
    labels : tuple of str
        Names of the ``m`` coordinates.
    rtol : float
        Relative tolerance of the rank and flatness decisions.
    notes : tuple of str
        What the reader should know (over-actuation, unbounded directions, …).
    rays : ndarray, shape (m, s)
        Unit extreme rays of the recession cone beyond the lineality (one-sided
        unbounded directions, e.g. unilateral contacts at an unmanipulable pose),
        orthogonal to :attr:`lineality`. Every row of ``A`` has ``A rays ≤ 0``.
    """

    vertices: FloatArray
    A: FloatArray
    b: FloatArray
    lineality: FloatArray
    dim: int
    hull_basis: FloatArray
    center: FloatArray
    hull_volume: float
    faces: tuple[tuple[int, ...], ...] = ()
    kind: str = ""
    labels: tuple[str, ...] = ()
    rtol: float = DEFAULT_RTOL
    notes: tuple[str, ...] = field(default=())
    rays: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self) -> None:
        if self.rays.shape[0] != self.vertices.shape[1]:
            object.__setattr__(self, "rays", readonly(np.zeros((self.vertices.shape[1], 0))))

    # ------------------------------------------------------------- properties
    @property
    def m(self) -> int:
        """Dimension of the ambient (task) space."""
        return int(self.vertices.shape[1])

    @property
    def bounded(self) -> bool:
        """Whether the polytope is bounded (no lineality, no rays)."""
        return self.lineality.shape[1] == 0 and self.rays.shape[1] == 0

    @property
    def is_flat(self) -> bool:
        """Whether the polytope has no interior in the task space (``dim < m``)."""
        return self.dim < self.m

    @property
    def volume(self) -> float:
        """``m``-dimensional volume: 0 when flat, ``inf`` when unbounded and not flat."""
        if self.is_flat:
            return 0.0
        if not self.bounded:
            return float("inf")
        return float(self.hull_volume)

    @property
    def _scale(self) -> float:
        return float(max(np.max(np.abs(self.vertices), initial=0.0), 1e-300))

    @property
    def inscribed_radius(self) -> float:
        """Radius of the largest ball centred at the origin inside the polytope: the
        isotropic capability. 0 when flat or when the origin is not inside;
        ``inf`` only when the polytope is the whole space: with rays (a recession cone
        that is not a subspace) there is a facet, so the radius is finite (or 0)."""
        if self.A.shape[0] == 0:
            return float("inf")
        r = float(np.min(self.b))
        return max(r, 0.0) if r > self.rtol * self._scale else 0.0

    def contains(self, x: ArrayLike, *, tol: float | None = None) -> NDArray[np.bool_]:
        """Whether points ``x`` (*batch, m) lie in the polytope (within ``tol``,
        default ``rtol`` times the size of the polytope)."""
        p = check_vector(x, "x", size=self.m)
        t = self.rtol * self._scale * 10 if tol is None else float(tol)
        return np.all(p @ self.A.T <= self.b + t, axis=-1)

    def support(self, direction: ArrayLike) -> float:
        """``max u·x`` over the polytope: ``inf`` if ``u`` has a component along the
        lineality or a positive component along a ray."""
        u = self._direction(direction)
        if self.lineality.shape[1] and np.linalg.norm(self.lineality.T @ u) > \
                self.rtol * np.linalg.norm(u):
            return float("inf")
        if self.rays.shape[1] and np.max(self.rays.T @ u) > self.rtol * np.linalg.norm(u):
            return float("inf")
        return float(np.max(self.vertices @ u))

    def capability(self, direction: ArrayLike) -> float:
        """The capability along a direction: the largest ``t ≥ 0`` with ``t u/‖u‖`` in
        the polytope (``inf`` along an unbounded direction; ``nan`` when the origin is
        not in the polytope)."""
        u = self._direction(direction)
        u = u / np.linalg.norm(u)
        tol = self.rtol * self._scale
        if np.any(self.b < -tol):
            return float("nan")
        au = self.A @ u
        pos = au > self.rtol
        if not np.any(pos):
            return float("inf")
        return float(max(np.min(np.maximum(self.b[pos], 0.0) / au[pos]), 0.0))

    def _direction(self, direction: ArrayLike) -> FloatArray:
        u = check_vector(direction, "direction", size=self.m)
        if u.ndim != 1 or not np.linalg.norm(u) > 0:
            raise InputError(f"direction must be one non-zero vector of {self.m} numbers; "
                             f"got {np.asarray(direction).tolist()}")
        return u

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "kind": self.kind,
            "labels": list(self.labels),
            "dim": self.dim,
            "bounded": self.bounded,
            "volume": _num(self.volume),
            "hull_volume": _num(self.hull_volume),
            "inscribed_radius": _num(self.inscribed_radius),
            "vertices": self.vertices.tolist(),
            "lineality": self.lineality.T.tolist(),
            "rays": self.rays.T.tolist(),
            "A": self.A.tolist(),
            "b": self.b.tolist(),
            "notes": list(self.notes),
        }

    def __repr__(self) -> str:
        extra = "" if not self.lineality.shape[1] else \
            f", unbounded along {self.lineality.shape[1]}"
        extra += f", {self.rays.shape[1]} rays" if self.rays.shape[1] else ""
        return (f"Polytope({self.kind or 'polytope'}, m={self.m}, dim={self.dim}, "
                f"{self.vertices.shape[0]} vertices, {self.A.shape[0]} half-spaces{extra})")

    def truncated(self, length: float) -> Polytope:
        """The bounded part with every ray cut at ``length`` from each vertex:
        ``conv(vertices ∪ (vertices + length · rays))`` plus the lineality (for drawing)."""
        if not self.rays.shape[1]:
            return self
        v = np.asarray(self.vertices)
        pts = np.vstack([v] + [v + float(length) * r for r in self.rays.T])
        return Polytope.from_vertices(pts, lineality=self.lineality, rtol=self.rtol,
                                      kind=self.kind, labels=self.labels, notes=self.notes)

    # ---------------------------------------------------------- construction
    @classmethod
    def from_vertices(cls, points: ArrayLike, *, lineality: ArrayLike | None = None,
                      rays: ArrayLike | None = None,
                      rtol: float | None = None, kind: str = "",
                      labels: Sequence[str] = (), notes: Sequence[str] = ()) -> Polytope:
        """The convex hull of ``points`` plus the span of ``lineality``.

        The points are projected off the lineality, reduced to their affine hull
        (SVD of the centred points, directions with a spread below
        ``rtol`` times the largest one count as flat) and only then handed to Qhull,
        so a flat or degenerate set of points is no error.

        Parameters
        ----------
        points : array_like, shape (p, m)
        lineality : array_like, shape (m, l), optional
            Directions of unboundedness (any basis).
        rays : array_like, shape (m, s), optional
            One-sided directions of unboundedness (generators of the recession cone
            beyond the lineality, pointed once the lineality is removed).
        rtol : float, optional
        kind : str, optional
        labels : sequence of str, optional
        notes : sequence of str, optional

        Raises
        ------
        InputError
            No points, wrong shapes, non-finite entries.
        """
        tol = check_rtol(rtol, DEFAULT_RTOL)
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[0] == 0 or not np.all(np.isfinite(pts)):
            raise InputError(f"points must be a non-empty finite array of shape (p, m); got "
                             f"shape {pts.shape}")
        m = pts.shape[1]
        lin = np.zeros((m, 0)) if lineality is None else np.asarray(lineality, dtype=float)
        if lin.ndim != 2 or lin.shape[0] != m:
            raise InputError(f"lineality must have shape ({m}, l); got {lin.shape}")
        lin = orth(lin, rtol=tol) if lin.shape[1] else lin
        ray = np.zeros((m, 0)) if rays is None else np.asarray(rays, dtype=float)
        if ray.ndim != 2 or ray.shape[0] != m or not np.all(np.isfinite(ray)):
            raise InputError(f"rays must be a finite array of shape ({m}, s); got {ray.shape}")
        if lin.shape[1]:
            pts = pts - (pts @ lin) @ lin.T
            ray = ray - lin @ (lin.T @ ray)
        norms = np.linalg.norm(ray, axis=0)
        ray = ray[:, norms > tol * max(float(np.max(norms, initial=0.0)), 1e-300)]
        ray = ray / np.linalg.norm(ray, axis=0) if ray.shape[1] else ray
        return _build(pts, lin, tol, kind, tuple(labels), tuple(notes), ray)


def _num(x: float) -> float | str:
    return x if np.isfinite(x) else str(x)


def _dedupe(points: FloatArray, tol: float) -> FloatArray:
    if points.shape[0] <= 1:
        return points
    key = np.round(points / max(tol, 1e-300)).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return points[np.sort(idx)]


def _build(pts: FloatArray, lin: FloatArray, rtol: float, kind: str,
           labels: tuple[str, ...], notes: tuple[str, ...],
           rays: FloatArray | None = None) -> Polytope:
    m = pts.shape[1]
    ray = np.zeros((m, 0)) if rays is None else rays
    scale = float(max(np.max(np.abs(pts), initial=0.0), 1e-300))
    if ray.shape[1]:
        # the points moved along the rays span the affine hull; hull facets that a ray
        # leaves through are cuts of the truncation, not facets of the set
        reach = 2.0 * scale if scale > 1e-300 else 2.0
        cloud = np.vstack([pts] + [pts + reach * r for r in ray.T])
    else:
        cloud = pts
    center = cloud.mean(axis=0)
    centred = cloud - center
    # (the right singular vectors only: full_matrices would form a U of points × points)
    _, s, vh = np.linalg.svd(centred, full_matrices=False)
    d = int(np.sum(s > rtol * 10 * max(scale, s[0] if s.size else 0.0))) if s.size else 0
    basis = vh[:d].T  # (m, d)
    y = centred @ basis
    faces: tuple[tuple[int, ...], ...] = ()
    if ray.shape[1]:
        idx, a_d, b_d = _unbounded_facets(y, pts.shape[0], ray.T @ basis, rtol)
        verts = pts[idx]
        vol = float("inf")
    elif d == 0:
        verts = center[None, :]
        a_d, b_d = np.zeros((0, 0)), np.zeros(0)
        vol = 0.0
    elif d == 1:
        lo, hi = int(np.argmin(y[:, 0])), int(np.argmax(y[:, 0]))
        verts = pts[[lo, hi]]
        a_d = np.array([[1.0], [-1.0]])
        b_d = np.array([y[hi, 0], -y[lo, 0]])
        vol = float(y[hi, 0] - y[lo, 0])
        faces = ((0, 1),)
    else:
        try:
            # in units of the points' size: Qhull's own tolerances and its products of
            # coordinates are absolute (points of 1e100 left it a "flat" simplex)
            hull = ConvexHull(y / scale)
        except QhullError as exc:  # pragma: no cover - reduced to the affine hull first
            raise ManipulabilityError(f"convex hull failed after reduction to dimension "
                                      f"{d}: {exc}") from None
        order = hull.vertices if d == 2 else np.unique(hull.simplices)
        verts = pts[order]
        eq = hull.equations
        # merge the coplanar simplices of a triangulated facet
        key = np.round(eq / (rtol * 1e3 * max(1.0, float(np.max(np.abs(eq[:, -1])))))).astype(
            np.int64)
        _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
        inverse = np.asarray(inverse).reshape(-1)
        a_d = eq[first, :-1]
        b_d = -eq[first, -1] * scale
        with np.errstate(over="ignore"):
            vol = float(hull.volume * scale ** d)
        index = {int(v): i for i, v in enumerate(order)}
        if d == 2:
            faces = (tuple(range(len(order))),)
        elif d == 3:
            polys = []
            for f in range(len(first)):
                ids = np.unique(hull.simplices[inverse == f])
                pv = y[ids]
                c = pv.mean(axis=0)
                n = a_d[f]
                e1 = pv[0] - c
                e1 = e1 / max(float(np.linalg.norm(e1)), 1e-300)
                e2 = np.cross(n, e1)
                ang = np.arctan2((pv - c) @ e2, (pv - c) @ e1)
                polys.append(tuple(index[int(i)] for i in ids[np.argsort(ang)]))
            faces = tuple(polys)
    # half-spaces in the ambient space
    rows = [a_d @ basis.T] if d else []
    offs = [b_d + (a_d @ basis.T) @ center] if d else []
    comp = null_space(np.hstack([basis, lin]).T) if d + lin.shape[1] < m else np.zeros((m, 0))
    if comp.shape[1]:
        rows += [comp.T, -comp.T]
        offs += [comp.T @ center, -(comp.T @ center)]
    a = np.vstack(rows) if rows else np.zeros((0, m))
    b = np.concatenate(offs) if offs else np.zeros(0)
    norms = np.linalg.norm(a, axis=1)
    a, b = a / norms[:, None], b / norms
    return Polytope(readonly(np.ascontiguousarray(verts)), readonly(a), readonly(b),
                    readonly(lin), d + lin.shape[1], readonly(basis),
                    readonly(verts.mean(axis=0)), vol, faces, kind, labels, rtol, notes,
                    readonly(ray))


def _unbounded_facets(y: FloatArray, p: int, r: FloatArray, rtol: float
                      ) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
    """Vertices (indices among the first ``p`` points) and facets ``a·y ≤ b`` of
    ``conv(y[:p]) + cone(r)`` from the hull of ``y`` (the points and the points moved
    along the rays ``r``, shape (s, d)): the facets with ``a·r ≤ 0`` for every ray."""
    d = y.shape[1]
    size = float(max(np.max(np.abs(y)), 1e-300))
    if d == 1:
        sg = 1.0 if float(np.sum(r)) > 0 else -1.0  # the ray's sense
        i = int(np.argmin(sg * y[:p, 0]))
        return np.array([i]), np.array([[-sg]]), np.array([-sg * y[i, 0]])
    hull = ConvexHull(y)
    eq = _unique_rows(hull.equations, rtol)
    keep = np.max(eq[:, :-1] @ r.T, axis=1) <= 1e-9
    a_d, b_d = eq[keep, :-1], -eq[keep, -1]
    cand = np.asarray(hull.vertices)
    cand = cand[cand < p]
    act = np.abs(y[cand] @ a_d.T - b_d) <= 1e3 * rtol * size
    verts = [int(i) for i, row in zip(cand, act, strict=True)
             if np.linalg.matrix_rank(a_d[row]) == d]
    return np.array(sorted(verts), dtype=np.intp), a_d, b_d


# ------------------------------------------------------------ polyhedron images
def _box_section(u: FloatArray, lo: FloatArray, hi: FloatArray, rtol: float) -> FloatArray:
    """Vertices ``z`` of ``{z : lo ≤ U z ≤ hi}`` for orthonormal columns ``U``
    (n × ρ): the section of a box by the subspace ``R(U)``, in its coordinates."""
    n, rho = u.shape
    if rho == 0:
        return np.zeros((1, 0))
    if rho == n:
        if n > _MAX_CORNERS:
            raise InputError(f"{n} limited rates: too many box corners to enumerate "
                             f"(at most {_MAX_CORNERS})")
        corners = np.array(list(product(*zip(lo, hi, strict=True))), dtype=float)
        return corners @ u
    a = np.vstack([u, -u])
    bb = np.concatenate([hi, -lo])
    if rho == 1:
        col = a[:, 0]
        up = np.min(bb[col > rtol] / col[col > rtol])
        dn = np.max(bb[col < -rtol] / col[col < -rtol])
        return np.array([[dn], [up]])
    # Chebyshev centre: an interior point of the section
    norms = np.linalg.norm(a, axis=1)
    res = linprog(np.r_[np.zeros(rho), -1.0], A_ub=np.hstack([a, norms[:, None]]), b_ub=bb,
                  bounds=[(None, None)] * rho + [(0.0, None)], method="highs")
    if res.status != 0 or res.x[-1] <= rtol * float(np.max(np.abs(bb))):
        raise InputError("the rate or torque box has no interior point on the feasible "
                         "subspace (limits with lower = upper?)")
    hs = HalfspaceIntersection(np.hstack([a, -bb[:, None]]), res.x[:-1])
    return np.asarray(hs.intersections)


def _limits(limits: Any, lower: Any, upper: Any, n: int, what: str
            ) -> tuple[FloatArray, FloatArray]:
    if lower is not None or upper is not None:
        if limits is not None or lower is None or upper is None:
            raise InputError(f"give either {what} limits (symmetric) or both lower and upper")
        lo = np.broadcast_to(np.asarray(lower, dtype=float), (n,)).copy()
        hi = np.broadcast_to(np.asarray(upper, dtype=float), (n,)).copy()
    else:
        lim = np.asarray(1.0 if limits is None else limits, dtype=float)
        try:
            hi = np.broadcast_to(lim, (n,)).copy()
        except ValueError:
            raise InputError(f"{what} limits must be a number or {n} numbers (one per active "
                             f"joint, ascending column order); got shape {lim.shape}") from None
        if np.any(hi <= 0):
            raise InputError(f"{what} limits must be positive; got {hi.tolist()}")
        lo = -hi
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) or np.any(lo > hi):
        raise InputError(f"{what} bounds must be finite with lower ≤ upper; got lower "
                         f"{lo.tolist()}, upper {hi.tolist()}")
    return lo, hi


def polyhedron_image(P: ArrayLike, M: ArrayLike, *, lower: ArrayLike, upper: ArrayLike,
                     C: ArrayLike | None = None, lineality: ArrayLike | None = None,
                     flat: ArrayLike | None = None, rtol: float | None = None,
                     tol: float | None = None, kind: str = "", labels: Sequence[str] = (),
                     notes: Sequence[str] = ()) -> Polytope:
    """The image ``{P w : lower ≤ M w ≤ upper, C w ≥ 0}`` as a :class:`Polytope`.

    Parameters
    ----------
    P : array_like, shape (m, q)
    M : array_like, shape (p, q)
    lower, upper : array_like, shape (p,), keyword-only
    C : array_like, shape (c, q), optional
        Extra homogeneous inequalities (cones); solved by linear programs.
    lineality : array_like, shape (m, l), optional
        Directions along which the image may be unbounded (default: ``P N(M)``,
        decided with ``rtol``). Without ``C`` they are unbounded in both senses; with
        ``C`` the recession cone ``P (N(M) ∩ {C d ≥ 0})`` is computed and split into
        its lineality and its rays (:attr:`Polytope.rays`).
    flat : array_like, shape (m, r), optional
        Directions the image is known to be orthogonal to (e.g. unresisted task
        wrenches); the points are projected off them.
    rtol : float, optional
    tol : float, optional
        Accuracy of the linear-program scheme (with ``C``), relative to the size of
        the polytope (largest vertex coordinate): support points are added until no
        facet of the hull is more than ``tol · size`` inside the true set, so the true
        set lies in ``{x : A x ≤ b + tol · size}`` (default 1e-7). Every returned
        vertex is an exact boundary point; a larger ``tol`` returns fewer of them.
    """
    tol_lp = tol
    tol = check_rtol(rtol, DEFAULT_RTOL)
    p_ = np.asarray(P, dtype=float)
    m_ = np.asarray(M, dtype=float)
    lo = np.asarray(lower, dtype=float)
    hi = np.asarray(upper, dtype=float)
    m, q = p_.shape
    uu, s, vh = svd(m_)
    scale = float(s[0]) if s.size else 0.0
    r = int(np.sum(s > tol * scale)) if s.size else 0
    null_m = vh[r:].T
    if lineality is None:
        lin = orth(p_ @ null_m, rtol=tol, scale=float(np.linalg.norm(p_, 2)) if p_.size else
                   None) if null_m.shape[1] else np.zeros((m, 0))
    else:
        lin = np.asarray(lineality, dtype=float).reshape(m, -1)
        lin = orth(lin, rtol=tol) if lin.shape[1] else lin
    off = lin if flat is None else np.hstack([lin, np.asarray(flat, dtype=float).reshape(m, -1)])
    off = orth(off, rtol=tol) if off.shape[1] else off

    def project(points: FloatArray) -> FloatArray:
        return points - (points @ off) @ off.T if off.shape[1] else points

    cc = np.zeros((0, q)) if C is None else np.asarray(C, dtype=float).reshape(-1, q)
    pts = None
    if cc.shape[0] == 0 and (r == m_.shape[0] or r <= _MAX_SECTION_DIM):
        try:
            z = _box_section(uu[:, :r], lo, hi, tol)
        except QhullError:  # pragma: no cover - nearly degenerate section: use the LPs
            z = None
        if z is not None:
            # w = M⁺ (U z) = V Σ⁻¹ z
            w = (z / s[:r]) @ vh[:r] if r else np.zeros((1, q))
            pts = project(w @ p_.T)
    rays = np.zeros((m, 0))
    if pts is None:
        acc = DEFAULT_TOL if tol_lp is None else float(tol_lp)
        if not (np.isfinite(acc) and 0 < acc < 1):
            raise InputError(f"tol must be a number in (0, 1); got {tol_lp}")
        if cc.shape[0] and lin.shape[1]:
            lin, rays = _recession(p_, m_, cc, lin, tol)
            off = lin if flat is None else np.hstack(
                [lin, np.asarray(flat, dtype=float).reshape(m, -1)])
            off = orth(off, rtol=tol) if off.shape[1] else off
            if off.shape[1]:
                rays = rays - off @ (off.T @ rays)
        pts, _ = _lp_image(p_, m_, lo, hi, cc, rays, off, tol, acc)
    # (relative to the points: an absolute floor merged every vertex in small units)
    return Polytope.from_vertices(_dedupe(pts, tol * float(np.max(np.abs(pts), initial=0.0))),
                                  lineality=lin, rays=rays, rtol=tol, kind=kind,
                                  labels=labels, notes=notes)


#: Support directions solved together as one block-diagonal linear program.
_LP_BATCH = 48
#: Default accuracy of the support-point scheme, relative to the polytope's size.
DEFAULT_TOL = 1e-7


class _Supports:
    """Support points ``P w*`` of ``{w : lo ≤ M w ≤ hi, C w ≥ 0}`` by linear programs.

    Several directions are solved as one block-diagonal LP (HiGHS dual simplex, one
    block per direction): the blocks are independent, so each block's part of a basic
    optimum is a basic optimum of its own LP, and the per-call overhead of
    ``linprog`` is paid once per batch instead of once per direction.
    """

    def __init__(self, p_: FloatArray, m_: FloatArray, lo: FloatArray, hi: FloatArray,
                 cc: FloatArray) -> None:
        self.p = p_
        self.a = np.vstack([m_, -m_, -cc])
        self.b = np.concatenate([hi, -lo, np.zeros(cc.shape[0])])
        self.calls = 0

    def _solve(self, u: FloatArray) -> tuple[int, FloatArray | None]:
        s, q = u.shape[0], self.p.shape[1]
        a = self.a if s == 1 else sparse.block_diag([sparse.csr_array(self.a)] * s,
                                                     format="csr")
        res = linprog(-(u @ self.p).ravel(), A_ub=a, b_ub=np.tile(self.b, s),
                      bounds=(None, None), method="highs-ds",
                      options={"primal_feasibility_tolerance": 1e-10,
                               "dual_feasibility_tolerance": 1e-10})
        self.calls += 1
        if res.status in (2, 3):
            return int(res.status), None
        if res.status != 0:
            raise ManipulabilityError(f"linear program failed: {res.message}")
        return 0, np.asarray(res.x).reshape(s, q) @ self.p.T

    def __call__(self, u: FloatArray) -> list[FloatArray | None]:
        """Support points along the rows of ``u`` (None where unbounded)."""
        out: list[FloatArray | None] = []
        for i in range(0, u.shape[0], _LP_BATCH):
            chunk = u[i:i + _LP_BATCH]
            st, x = self._solve(chunk)
            if st == 2:
                raise InputError("the limits and cone constraints admit no force at all")
            if st == 0 and x is not None:
                out.extend(x)
            elif chunk.shape[0] == 1:
                out.append(None)
            else:  # some block is unbounded: one by one
                for row in chunk:
                    st, x = self._solve(row[None])
                    out.append(x[0] if st == 0 and x is not None else None)
        return out


def _recession(p_: FloatArray, m_: FloatArray, cc: FloatArray, lin: FloatArray,
               rtol: float) -> tuple[FloatArray, FloatArray]:
    """Lineality and extreme rays of the recession cone ``P (N(M) ∩ {C d ≥ 0})``.

    ``lin`` spans ``P N(M)``. The cone's section by the box ``|linᵀ x| ≤ 1`` is a
    bounded projection, computed by the same support-point scheme; its facets through
    the origin are the cone's facets, their common null space its lineality, and its
    vertices off the origin lie on its rays (extreme when the active facets have the
    rank of a ray).
    """
    f = lin.shape[1]
    if f == 0 or cc.shape[0] == 0:
        return lin, np.zeros((lin.shape[0], 0))
    nm = null_space(m_, rtol=rtol)
    pf = lin.T @ p_ @ nm  # (f, r0)
    gf = cc @ nm
    ones = np.ones(f)
    pts, _ = _lp_image(pf, pf, -ones, ones, gf, np.zeros((f, 0)), np.zeros((f, 0)),
                       rtol, DEFAULT_TOL)
    sec = Polytope.from_vertices(pts, rtol=rtol)
    near = np.abs(sec.b) <= 1e-7
    ak = sec.A[near]
    if ak.shape[0] == 0:
        return lin, np.zeros((lin.shape[0], 0))
    lk = null_space(ak, rtol=1e-7)
    v = np.asarray(sec.vertices)
    v = v - (v @ lk) @ lk.T if lk.shape[1] else v
    norms = np.linalg.norm(v, axis=1)
    v = v[norms > 1e-7] / norms[norms > 1e-7, None]
    full = f - lk.shape[1]  # rank of the cone's facet rows
    rays: list[FloatArray] = []
    for r in v:  # extreme: the active facet rows have rank one less than all of them
        act = ak[np.abs(ak @ r) <= 1e-7]
        rank = int(np.linalg.matrix_rank(act, tol=1e-7)) if act.size else 0
        if rank >= full - 1 and not any(r @ s > 1 - 1e-9 for s in rays):
            rays.append(r)
    ray_arr = np.array(rays).T if rays else np.zeros((f, 0))
    return lin @ lk, lin @ ray_arr


def _lp_image(p_: FloatArray, m_: FloatArray, lo: FloatArray, hi: FloatArray, cc: FloatArray,
              rays: FloatArray, off: FloatArray, rtol: float, tol: float
              ) -> tuple[FloatArray, int]:
    """Points whose hull plus ``cone(rays)`` is the projection (iterative convex hull).

    Support points along the facet normals of the current hull (of the points and of
    the points moved along the rays, keeping only the facets that contain no ray
    direction pointing outwards) until no facet moves by more than ``tol`` times the
    size of the points. Returns the points and the number of LP calls.
    """
    m = p_.shape[0]
    solve = _Supports(p_, m_, lo, hi, cc)
    free = null_space(off.T) if off.shape[1] else np.eye(m)

    def proj(x: FloatArray) -> FloatArray:
        return x - (x @ off) @ off.T if off.shape[1] else x

    def supports(dirs: FloatArray) -> list[FloatArray | None]:
        return [None if x is None else proj(x) for x in solve(dirs)]

    start = np.vstack([free.T, -free.T])
    if rays.shape[1]:
        # a direction inside the polar of the recession cone gives a bounded LP
        start = np.vstack([start, -rays.sum(axis=1)[None]])
    pts = [x for x in supports(start) if x is not None]
    if not pts:  # pragma: no cover - the polar direction above is always bounded
        raise ManipulabilityError("no bounded support direction found")
    if free.shape[1] == 0:
        return np.array(pts[:1]), solve.calls
    checked: set[tuple[int, ...]] = set()
    for _ in range(200):
        arr = np.array(pts)
        size = max(float(np.max(np.abs(arr))), 1e-300)
        eps = tol * size
        reach = 2.0 * size
        cloud = np.vstack([arr] + [arr + reach * r for r in rays.T]) if rays.shape[1] else arr
        centre = cloud.mean(axis=0)
        # every right singular vector (the null directions too), never U of points × points
        pc = (cloud - centre) @ free
        _, s, vh = np.linalg.svd(pc, full_matrices=pc.shape[0] < pc.shape[1])
        d = int(np.sum(s > 1e3 * rtol * size))
        normals = np.array([sg * (free @ vh[i]) for i in range(d, free.shape[1])
                            for sg in (1.0, -1.0)]).reshape(-1, m)
        new = []
        for n, x in zip(normals, supports(normals), strict=True):
            if x is not None and (x - centre) @ n > eps:
                new.append(x)
        if new:
            pts.extend(new)
            continue
        if d <= 1:
            break
        basis = free @ vh[:d].T
        hull = ConvexHull((cloud - centre) @ basis)
        dirs, offsets = [], []
        for row in _unique_rows(hull.equations, rtol):
            n = basis @ row[:-1]
            if rays.shape[1] and np.max(n @ rays) > 1e-9:
                continue  # a cut of the truncated rays, not a facet of the set
            offset = float(centre @ n - row[-1])  # facet: n·x ≤ offset
            key = tuple(np.round(np.r_[n, offset / size] * 1e6).astype(np.int64))
            if key in checked:
                continue
            checked.add(key)
            dirs.append(n)
            offsets.append(offset)
        if not dirs:
            break
        sup = supports(np.array(dirs))
        new = [x for n, o, x in zip(dirs, offsets, sup, strict=True)
               if x is not None and x @ n > o + eps]
        if not new:
            break
        pts.extend(new)
    else:  # pragma: no cover - the scheme converges in few rounds on small problems
        raise ManipulabilityError("the support-point scheme did not converge")
    return np.array(pts), solve.calls


def _unique_rows(eq: FloatArray, rtol: float) -> FloatArray:
    key = np.round(eq / (rtol * 1e3 * max(1.0, float(np.max(np.abs(eq)))))).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return eq[np.sort(idx)]


# ------------------------------------------------------------ capacity polytopes
def _single(system: System, fn: Any, **kwargs: Any) -> Any:
    """Apply ``fn`` per configuration: a Polytope, or an object array over the batch."""
    if not system.batch_shape:
        return fn(system, **kwargs)
    out = np.empty(system.batch_shape, dtype=object)
    for idx in np.ndindex(*system.batch_shape):
        out[idx] = fn(system[idx], **kwargs)
    return out


def velocity_polytope(system: System, *, limits: ArrayLike | None = None,
                      lower: ArrayLike | None = None, upper: ArrayLike | None = None,
                      rtol: float | None = None) -> Any:
    """Task twists reachable with every active rate within its limit.

    ``{J_T θ̇ : J_C θ̇ = 0, lower ≤ θ̇_a ≤ upper}``. Along the unstable directions of
    the analysis (task motion with every actuator locked) the polytope is unbounded
    (:attr:`Polytope.lineality`); when the constraints restrict the active rates
    (over-actuation) the box is cut by the subspace of feasible rates.

    Parameters
    ----------
    system : System
        One configuration, or a batch (then an object array of polytopes over the
        batch shape is returned).
    limits : float or array_like, shape (n_a,), keyword-only
        Symmetric rate limits ``|θ̇_a,i| ≤ limits_i`` (default 1), active joints in
        ascending column order.
    lower, upper : array_like, shape (n_a,), keyword-only
        Asymmetric bounds instead of ``limits``.
    rtol : float, optional
        Relative tolerance of the rank decisions (default 1e-9).

    Returns
    -------
    Polytope (or ndarray of Polytope)
    """
    return _single(system, _velocity_one, limits=limits, lower=lower, upper=upper,
                   rtol=rtol)


def _velocity_one(system: System, *, limits: Any, lower: Any, upper: Any,
                  rtol: float | None) -> Polytope:
    tol = check_rtol(rtol, DEFAULT_RTOL)
    n_a = int(system.active.sum())
    lo, hi = _limits(limits, lower, upper, n_a, "rate")
    res = system.analyze(rtol=tol)
    jc, jt = np.asarray(system.J_C), np.asarray(system.J_T)
    # N(J_C) decided on the equilibrated rows, as every rank decision of the analysis:
    # a constraint row in other units changes nothing
    nb = (null_space(jc / row_norms(jc)[:, None], rtol=tol) if jc.shape[0]
          else np.eye(system.n))
    na = nb[system.active]
    unstable = np.asarray(res.unstable_directions)
    notes = []
    if unstable.shape[1]:
        notes.append(f"unstable: unbounded along {unstable.shape[1]} task direction(s) with "
                     "every actuator locked")
    if int(res.n_infeasible_active):
        notes.append(f"over-actuated: the rate box is cut by the {n_a - int(res.n_infeasible_active)}"
                     f"-dimensional subspace of feasible active rates")
    return polyhedron_image(jt @ nb, na, lower=lo, upper=hi, lineality=unstable, rtol=tol,
                            kind="velocity", labels=system.task_labels, notes=notes)


def contact_models(system: System) -> dict[str, ContactModel]:
    """The contact models of a general-builder system, by contact row-block name.

    Reads ``system.mechanism.contacts`` (each with ``.name`` and ``.model``) and keeps
    those whose name is a row block of kind ``"contact"``.
    """
    mech = system.mechanism
    rows = system.rows_of("contact")
    out: dict[str, ContactModel] = {}
    for c in getattr(mech, "contacts", ()) or ():
        name, model = getattr(c, "name", None), getattr(c, "model", None)
        if name in rows and isinstance(model, ContactModel):
            out[name] = model
    return out


def _contact_rows_matrix(system: System, contacts: Mapping[str, ContactModel],
                         facets: int) -> FloatArray:
    """Rows ``G`` with ``G f_C ≥ 0`` the cone conditions of the contact row blocks.

    A contact row block holds the contact's constraint force in its contact frame
    (``[τ; f]``, planar ``[τ, f_t, f_n]``); the wrench the contact's parent exerts on
    its child is ``−f_C`` (eq. 16 with ``f_T`` the wrench the mechanism exerts), so
    its components are ``λ = −wrench_basisᵀ f_C``.
    """
    from .grasping import contact_wrench_map

    for name in contacts:
        if name not in system.row_blocks:
            raise InputError(f"unknown contact row block {name!r}; expected one of: "
                             f"{', '.join(system.rows_of('contact')) or '(none)'}")
    if not contacts:
        return np.zeros((0, system.k))
    _, models, lmap, cols = contact_wrench_map(system, contacts)
    rows = [linearized_cone(model, facets=facets)[0] @ lmap[sl]
            for model, sl in zip(models, cols, strict=True)]
    return np.vstack(rows) if rows else np.zeros((0, system.k))


def force_polytope(system: System, *, limits: ArrayLike | None = None,
                   lower: ArrayLike | None = None, upper: ArrayLike | None = None,
                   internal_forces: bool = True,
                   contacts: Mapping[str, ContactModel] | None = None, facets: int = 8,
                   rtol: float | None = None, tol: float | None = None) -> Any:
    """Task wrenches the mechanism can exert with every actuator torque within its limit.

    The full statics of eq. (13)/(16), ``[τ; 0] = J_Tᵀ f_T + J_Cᵀ f_C``, with
    ``lower ≤ τ ≤ upper`` and the constraint forces ``f_C`` free: internal forces of
    hyperstatic and over-actuated mechanisms are used to relieve the actuators. The
    polytope is unbounded along the task wrenches that need no torque
    (unmanipulable directions) and flat across the unstable directions (wrenches no
    torque can resist, eq. 26).

    Parameters
    ----------
    system : System
        One configuration or a batch (object array of polytopes).
    limits : float or array_like, shape (n_a,), keyword-only
        Symmetric torque limits (default 1), active joints in ascending column order.
    lower, upper : array_like, shape (n_a,), keyword-only
        Asymmetric torque bounds instead of ``limits``.
    internal_forces : bool, keyword-only
        ``True`` (default): every ``f_C`` balancing the passive joints. ``False``: the
        least-norm constraint forces of :meth:`Analysis.statics` only (no
        redistribution of internal forces), for comparison.
    contacts : mapping of str to ContactModel, keyword-only
        Contact row blocks to make unilateral, with their friction cones
        (linearised, :func:`manipulability.contacts.linearized_cone`, inscribed
        pyramid); e.g. ``contact_models(system)``. Default none: every constraint is
        bilateral.
    facets : int, keyword-only
        Number of faces of the linearised spatial friction cones (default 8).
    rtol : float, optional
    tol : float, keyword-only
        With contacts: accuracy of the support-point scheme relative to the polytope's
        size (default 1e-7; see :func:`polyhedron_image`). 1e-3 is plenty for a
        figure and much faster in 6-D.

    Returns
    -------
    Polytope (or ndarray of Polytope)
        With contacts at an unmanipulable configuration the set is one-sided
        unbounded: its recession cone is in :attr:`Polytope.rays` (and
        :attr:`Polytope.lineality` for the two-sided part).
    """
    return _single(system, _force_one, limits=limits, lower=lower, upper=upper,
                   internal_forces=internal_forces, contacts=dict(contacts or {}),
                   facets=facets, rtol=rtol, tol=tol)


def _force_one(system: System, *, limits: Any, lower: Any, upper: Any, internal_forces: bool,
               contacts: dict[str, ContactModel], facets: int,
               rtol: float | None, tol: float | None) -> Polytope:
    acc = tol
    tol = check_rtol(rtol, DEFAULT_RTOL)
    n_a = int(system.active.sum())
    lo, hi = _limits(limits, lower, upper, n_a, "torque")
    res: Analysis = system.analyze(rtol=tol)
    jc, jt = np.asarray(system.J_C), np.asarray(system.J_T)
    m, k = jt.shape[0], jc.shape[0]
    act, pas = system.active, ~system.active
    unstable = np.asarray(res.unstable_directions)
    fe = res.force_ellipsoid
    free = np.asarray(fe.axes)[:, np.isinf(np.asarray(fe.lengths))]
    g = _contact_rows_matrix(system, contacts, facets)
    notes = []
    if unstable.shape[1]:
        notes.append(f"unstable: no torque resists task wrenches along {unstable.shape[1]} "
                     "direction(s); the polytope is flat across them")
    if free.shape[1]:
        notes.append(f"unmanipulable: {free.shape[1]} task wrench direction(s) need no torque "
                     "(unbounded)")
    if contacts:
        notes.append(f"unilateral contacts with linearised friction cones: "
                     f"{', '.join(contacts)}")
    if internal_forces:
        # (f_T, f_C) = Z w balancing the passive joints
        bal = np.hstack([jt[:, pas].T, jc[:, pas].T])
        z = null_space(bal, rtol=tol) if bal.shape[0] else np.eye(m + k)
        mm = np.hstack([jt[:, act].T, jc[:, act].T]) @ z
        pp = z[:m]
        cc = g @ z[m:] if g.shape[0] else None
        if int(res.n_hyperstatic):
            notes.append("internal forces included: constraint forces redistribute to relieve "
                         "the actuators")
    else:
        eye = np.eye(m)
        st = res.statics(eye)
        t_map = np.asarray(st.tau).T  # (n_a, m): τ = T f_T for the resisted part
        fc_map = np.asarray(st.f_C).T  # (k, m)
        mm, pp = t_map, eye
        cc = g @ fc_map if g.shape[0] else None
        notes.append("least-norm statics: no redistribution of internal forces")
    return polyhedron_image(pp, mm, lower=lo, upper=hi, C=cc, lineality=free,
                            flat=unstable, rtol=tol, tol=acc, kind="force",
                            labels=system.task_labels, notes=notes)
