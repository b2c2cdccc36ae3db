"""Ellipsoids whose semi-axes may be of length zero or infinity.

An :class:`Ellipsoid` is the set

    ``E = { Σ_i l_i c_i a_i : ‖c‖ ≤ 1 }``  (finite lengths ``l_i``)  ``+ span{a_i : l_i = ∞}``

where the principal axes ``a_i`` are the columns of :attr:`Ellipsoid.axes`.
A zero length is a *degenerate* direction (the velocity ellipsoid at an
unmanipulable singularity); an infinite length is an *unbounded* direction (the
velocity ellipsoid at an unstable singularity, the force ellipsoid at an
unmanipulable one). Both are results, never errors.

With a metric ``W`` (a symmetric positive-definite weight) the axes are
``W``-orthonormal (``a_iᵀ W a_j = δ_ij``) and lengths are measured in the norm
``‖x‖_W = sqrt(xᵀ W x)``. Without one (``metric is None``) everything is
Euclidean.

Lengths are sorted in descending order (infinite ones first). Everything is
batched over leading dimensions: ``axes`` is ``(*batch, m, m)`` and ``lengths``
``(*batch, m)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import check_finite_array, check_matrix_stack, check_rtol, readonly_float
from .errors import InputError
from .linalg import DEFAULT_RTOL, RankDecision, column_mask, decide_rank, spectral_norm, svd

FloatArray = NDArray[np.float64]

__all__ = ["Ellipsoid"]


def _chol_upper(w: FloatArray) -> FloatArray:
    """``R`` upper triangular with ``W = Rᵀ R``."""
    return np.linalg.cholesky(w).T


@dataclass(frozen=True, eq=False)
class Ellipsoid:
    """A centred ellipsoid with possibly zero or infinite semi-axes.

    Attributes
    ----------
    axes : ndarray, shape (*batch, m, m)
        Principal axes as columns, ``metric``-orthonormal.
    lengths : ndarray, shape (*batch, m)
        Semi-axis lengths in ``[0, inf]``, descending.
    metric : ndarray, shape (m, m), or None
        The weight ``W`` of the norm lengths are measured in; ``None`` is Euclidean.
    kind : str
        What the ellipsoid describes (``"velocity"``, ``"force"``, ...).
    labels : tuple of str, or None
        Names of the ``m`` components (e.g. ``("wx", "wy", "wz", "vx", "vy", "vz")``,
        planar ``("wz", "vx", "vy")``).
    decisions : tuple of RankDecision
        The rank decisions that made axes infinite or zero, with their tolerance and
        margin (:meth:`from_generators` records two: ``"infinite directions"`` and
        ``"bounded axes"``; empty for an ellipsoid given by its axes).
    """

    axes: FloatArray
    lengths: FloatArray
    metric: FloatArray | None = None
    kind: str = "velocity"
    labels: tuple[str, ...] | None = None
    decisions: tuple[RankDecision, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "axes", readonly_float(self.axes))
        object.__setattr__(self, "lengths", readonly_float(self.lengths))
        if self.metric is not None:
            object.__setattr__(self, "metric", readonly_float(self.metric))

    # ------------------------------------------------------------------ shape
    @property
    def dim(self) -> int:
        """Dimension ``m`` of the space the ellipsoid lives in."""
        return int(self.lengths.shape[-1])

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return tuple(self.lengths.shape[:-1])

    def __getitem__(self, index: object) -> Ellipsoid:
        if not self.batch_shape:
            raise IndexError("this Ellipsoid is not batched")
        idx = index if isinstance(index, tuple) else (index,)
        return Ellipsoid(
            self.axes[idx],
            self.lengths[idx],
            self.metric,
            self.kind,
            self.labels,
            tuple(d[idx] if d.batch_shape else d for d in self.decisions),
        )

    def report(self) -> str:
        """The lengths with their directions, measure, condition number and isotropy
        (force ellipsoids labelled as wrenches: ``fx``, ``τx``, …)."""
        from .report import format_ellipsoid

        return format_ellipsoid(self)

    def __str__(self) -> str:
        return self.report()

    def _repr_html_(self) -> str:
        from .report import ellipsoid_html

        return ellipsoid_html(self)

    @classmethod
    def _of(cls, axes: NDArray[Any], lengths: NDArray[Any], metric: NDArray[Any] | None,
            kind: str, labels: tuple[str, ...] | None) -> Ellipsoid:
        """An ellipsoid of the library's own arrays (an analysis's read-only records),
        without the copies the public constructor makes (a batch of 10⁴ 6×6 axes is
        3 MB); anything writeable, not float or not contiguous is still copied."""
        obj = cls.__new__(cls)
        for name, value in (("axes", axes), ("lengths", lengths), ("metric", metric)):
            if value is not None and (value.flags.writeable or value.dtype != np.float64
                                      or not value.flags.c_contiguous):
                value = readonly_float(value)
            object.__setattr__(obj, name, value)
        object.__setattr__(obj, "kind", kind)
        object.__setattr__(obj, "labels", labels)
        object.__setattr__(obj, "decisions", ())
        return obj

    def with_kind(self, kind: str) -> Ellipsoid:
        """The same ellipsoid under another name."""
        return Ellipsoid(self.axes, self.lengths, self.metric, kind, self.labels, self.decisions)

    # ---------------------------------------------------------------- indices
    @property
    def n_infinite(self) -> NDArray[np.intp]:
        """Number of infinite semi-axes, shape (*batch,)."""
        return np.sum(np.isinf(self.lengths), axis=-1)

    @property
    def n_degenerate(self) -> NDArray[np.intp]:
        """Number of zero-length semi-axes, shape (*batch,)."""
        return np.sum(self.lengths == 0.0, axis=-1)

    @property
    def max_length(self) -> FloatArray:
        return self.lengths[..., 0] if self.dim else np.full(self.batch_shape, np.nan)

    @property
    def min_length(self) -> FloatArray:
        return self.lengths[..., -1] if self.dim else np.full(self.batch_shape, np.nan)

    @property
    def measure(self) -> FloatArray:
        """Yoshikawa's measure: the product of the semi-axis lengths
        (``sqrt(det(J Jᵀ))`` for a serial arm). ``0`` if an axis is degenerate,
        ``inf`` if one is infinite, ``nan`` if both or if the ellipsoid is empty
        (no components: undefined)."""
        if not self.dim:
            return np.full(self.batch_shape, np.nan)
        zero = np.any(self.lengths == 0.0, axis=-1)
        inf = np.any(np.isinf(self.lengths), axis=-1)
        finite = np.where(np.isfinite(self.lengths), self.lengths, 1.0)
        out = np.prod(finite, axis=-1)
        out = np.where(zero, 0.0, out)
        out = np.where(inf, np.inf, out)
        return np.where(zero & inf, np.nan, out)

    @property
    def volume(self) -> FloatArray:
        """Volume ``π^{m/2} / Γ(m/2 + 1) · Π l_i`` (same conventions as :attr:`measure`)."""
        m = self.dim
        unit = math.pi ** (m / 2) / math.gamma(m / 2 + 1)
        return unit * self.measure

    @property
    def condition_number(self) -> FloatArray:
        """``max length / min length`` in ``[1, inf]``; ``inf`` when an axis is zero or
        infinite; ``nan`` if every axis is zero or every axis is infinite."""
        lmax, lmin = self.max_length, self.min_length
        with np.errstate(divide="ignore", invalid="ignore"):
            c = lmax / lmin
        c = np.where(np.isinf(lmax) & np.isfinite(lmin), np.inf, c)
        c = np.where((lmin == 0.0) & (lmax > 0.0), np.inf, c)
        return np.where(((lmax == 0.0) & (lmin == 0.0)) | (np.isinf(lmax) & np.isinf(lmin)),
                        np.nan, c)

    @property
    def isotropy(self) -> FloatArray:
        """Inverse condition number in ``[0, 1]`` (1: a ball)."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.condition_number

    # --------------------------------------------------------------- geometry
    def coordinates(self, x: ArrayLike) -> FloatArray:
        """Coordinates of ``x`` (*batch, m) along the principal axes: ``Aᵀ W x``."""
        v = check_finite_array(x, "x")
        wv = v if self.metric is None else v @ self.metric.T
        return np.einsum("...ji,...j->...i", self.axes, wv)

    def gauge(self, x: ArrayLike, *, rtol: float = DEFAULT_RTOL) -> FloatArray:
        """Minkowski gauge of the ellipsoid at ``x``: the smallest ``t >= 0`` with
        ``x ∈ t E`` (``inf`` if ``x`` has a component along a degenerate axis).
        ``x`` lies on the surface exactly when the gauge is 1.

        A component along a degenerate axis counts as zero when it is at most
        ``rtol`` times the largest component of ``x`` (the library's tolerance
        policy, default :data:`~manipulability.linalg.DEFAULT_RTOL`)."""
        rtol = check_rtol(rtol, DEFAULT_RTOL)
        c = self.coordinates(x)
        lengths = self.lengths
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(np.isinf(lengths), 0.0, c / lengths)
        scale = np.max(np.abs(c), axis=-1, keepdims=True) if self.dim else 1.0
        zero_len = lengths == 0.0
        tiny = np.abs(c) <= rtol * np.maximum(scale, np.finfo(float).tiny)
        r = np.where(zero_len & tiny, 0.0, r)
        r = np.where(zero_len & ~tiny, np.inf, r)
        return np.sqrt(np.sum(r * r, axis=-1))

    def radius(self, direction: ArrayLike, *, rtol: float = DEFAULT_RTOL) -> FloatArray:
        """Extent of the ellipsoid along ``direction`` (measured in the metric):
        ``t`` such that ``t u`` is on the surface, ``u`` the normalised direction
        (``rtol``: see :meth:`gauge`)."""
        d = check_finite_array(direction, "direction")
        n = np.sqrt(np.einsum("...i,...i->...", d, d if self.metric is None else d @ self.metric.T))
        u = d / n[..., None]
        g = self.gauge(u, rtol=rtol)
        with np.errstate(divide="ignore"):
            return 1.0 / g

    def dual(self) -> Ellipsoid:
        """The polar ellipsoid under the pairing ``f · v``: same axes (up to the
        metric), reciprocal lengths. The force ellipsoid is the dual of the velocity
        ellipsoid (eq. 28)."""
        kind = {"velocity": "force", "force": "velocity"}.get(self.kind, f"dual of {self.kind}")
        axes = self.axes if self.metric is None else self.metric @ self.axes
        metric = None if self.metric is None else np.asarray(np.linalg.inv(self.metric), dtype=np.float64)
        with np.errstate(divide="ignore"):
            lengths = np.where(self.lengths == 0.0, np.inf,
                               np.where(np.isinf(self.lengths), 0.0, 1.0 / self.lengths))
        return Ellipsoid(np.ascontiguousarray(axes[..., ::-1]),
                         np.ascontiguousarray(lengths[..., ::-1]), metric, kind, self.labels,
                         self.decisions)

    def _indices(self, components: Sequence[int] | Sequence[str]) -> list[int]:
        comps = list(components)
        if not comps:
            raise InputError("components must name at least one component; got none")
        out: list[int] = []
        for c in comps:
            if isinstance(c, str):
                if self.labels is None or c not in self.labels:
                    valid = ", ".join(self.labels) if self.labels else "(no labels: use indices)"
                    raise InputError(f"unknown component {c!r}; expected one of: {valid}")
                out.append(self.labels.index(c))
            else:
                i = int(c)  # type: ignore[call-overload]
                if not 0 <= i < self.dim:
                    raise InputError(f"component index {i} out of range 0..{self.dim - 1}")
                out.append(i)
        if len(set(out)) != len(out):
            raise InputError(f"components must not repeat; got {comps}")
        return out

    def _sub_metric(self, idx: list[int]) -> FloatArray | None:
        if self.metric is None:
            return None
        rest = [i for i in range(self.dim) if i not in idx]
        if rest and np.any(self.metric[np.ix_(idx, rest)] != 0.0):
            raise InputError(
                "restricting an ellipsoid to some components needs a metric that does not couple "
                "kept and dropped components (block diagonal); this one couples them"
            )
        return np.array(self.metric[np.ix_(idx, idx)])

    def project(self, components: Sequence[int] | Sequence[str], *,
                rtol: float = DEFAULT_RTOL) -> Ellipsoid:
        """Orthogonal projection onto a subset of components: for a velocity
        ellipsoid, the velocities of those components alone (the paper's "remove the
        orientation components" of J_T)."""
        idx = self._indices(components)
        finite = np.isfinite(self.lengths)
        gen = self.axes * np.where(finite, self.lengths, 0.0)[..., None, :]
        inf_gen = self.axes * (~finite).astype(float)[..., None, :]
        gen = gen[..., idx, :]
        inf_gen = inf_gen[..., idx, :]
        labels = None if self.labels is None else tuple(self.labels[i] for i in idx)
        return Ellipsoid.from_generators(gen, inf_gen, metric=self._sub_metric(idx),
                                         kind=self.kind, labels=labels, rtol=rtol)

    def section(self, components: Sequence[int] | Sequence[str], *,
                rtol: float = DEFAULT_RTOL) -> Ellipsoid:
        """Intersection with the coordinate subspace of the given components (the
        others zero). For a force ellipsoid, the forces with only those components;
        the dual of :meth:`project` (the polar of a section is the projection of the
        polar)."""
        return self.dual().project(components, rtol=rtol).dual()

    def principal_ellipse(self, i: int, j: int, *, num: int = 101) -> FloatArray:
        """Points ``(*batch, num, m)`` of the ellipse spanned by principal axes ``i``
        and ``j`` (as drawn in the paper's Figs. 9–11). Infinite axes have no ellipse;
        draw them as lines along :attr:`axes`."""
        for k in (i, j):
            if not 0 <= k < self.dim:
                raise InputError(f"axis index {k} out of range 0..{self.dim - 1}")
        if np.any(np.isinf(self.lengths[..., [i, j]])):
            raise InputError(
                f"principal axis {i} or {j} is infinite (an unbounded, unstable direction); "
                "there is no ellipse to draw in that plane"
            )
        t = np.linspace(0.0, 2.0 * np.pi, num)
        ai = self.axes[..., :, i] * self.lengths[..., i, None]
        aj = self.axes[..., :, j] * self.lengths[..., j, None]
        return np.cos(t)[:, None] * ai[..., None, :] + np.sin(t)[:, None] * aj[..., None, :]

    # ----------------------------------------------------------- construction
    @classmethod
    def from_generators(
        cls,
        finite: ArrayLike,
        infinite: ArrayLike | None = None,
        *,
        metric: ArrayLike | None = None,
        kind: str = "velocity",
        labels: tuple[str, ...] | None = None,
        rtol: float = DEFAULT_RTOL,
    ) -> Ellipsoid:
        """The set ``{G c : ‖c‖ ≤ 1} + range(H)``.

        Parameters
        ----------
        finite : array_like, shape (*batch, m, p)
            Generator ``G`` of the bounded part.
        infinite : array_like, shape (*batch, m, q), optional
            Columns spanning the unbounded directions (any scale).
        metric : array_like, shape (m, m), optional
            SPD weight of the norm lengths are measured in.
        rtol : float
            Lengths below ``rtol`` times the largest finite length are degenerate
            (set to 0); infinite generators below ``rtol`` times their largest are
            ignored.
        """
        g = check_matrix_stack(finite, "finite")
        m = g.shape[-2]
        h = (np.zeros((*g.shape[:-1], 0)) if infinite is None
             else check_matrix_stack(infinite, "infinite"))
        met = None if metric is None else check_finite_array(metric, "metric")
        if met is not None:
            r = _chol_upper(met)
            g = r @ g
            h = r @ h
        uh, sh, _ = svd(h)
        # infinite directions: the rank of H
        d_inf = decide_rank("infinite directions (rank of the unbounded generator)", sh, rtol)
        n_inf = d_inf.rank
        u_inf = uh * column_mask(n_inf, m, null=False)[..., None, :]
        axes, lengths, d_axes = _decided_axes(g, u_inf, n_inf, rtol)
        if met is not None:
            axes = np.asarray(np.linalg.solve(_chol_upper(met), axes), dtype=float)
        return cls(axes, lengths, met, kind, labels, (d_inf, d_axes))


def _stacked_axes(g: FloatArray, u_inf: FloatArray, n_inf: NDArray[np.intp],
                  rtol: float) -> tuple[FloatArray, FloatArray]:
    """Axes and lengths of ``{g c} + range(u_inf)`` (see :func:`_decided_axes`)."""
    axes, lengths, _ = _decided_axes(g, u_inf, n_inf, rtol)
    return axes, lengths


def _decided_axes(g: FloatArray, u_inf: FloatArray, n_inf: NDArray[np.intp],
                  rtol: float) -> tuple[FloatArray, FloatArray, RankDecision]:
    """Axes and lengths of ``{g c} + range(u_inf)`` in Euclidean coordinates, and the
    decision of which bounded axes are degenerate.

    ``u_inf`` (*batch, m, m) holds an orthonormal basis of the infinite directions
    in its first ``n_inf`` columns and zeros elsewhere. The bounded part is first
    projected onto the orthogonal complement of the infinite directions; then one
    SVD of ``[g' | c u_inf]`` with a marker ``c`` above every singular value of
    ``g'`` separates the two without squaring any condition number. The decision's
    singular values are those of ``g'``, preceded by ``inf`` for each infinite
    direction; its scale is ``σ_max(g')``.
    """
    m = g.shape[-2]
    gp = g - u_inf @ (np.swapaxes(u_inf, -1, -2) @ g)
    gnorm = spectral_norm(gp) if gp.shape[-1] else np.zeros(gp.shape[:-2])
    # relative to g' alone (an absolute term would swamp a g' in small units: the
    # SVD's errors are ε times the marker)
    marker = np.where(gnorm > 0, 2.0 * gnorm, 1.0)
    stacked = np.concatenate([gp, marker[..., None, None] * u_inf], axis=-1)
    if stacked.shape[-1] == 0:
        stacked = np.zeros((*g.shape[:-1], 1))
    u, s, _ = svd(stacked)
    if s.shape[-1] < m:
        s = np.concatenate([s, np.zeros((*s.shape[:-1], m - s.shape[-1]))], axis=-1)
    s = s[..., :m]
    is_inf = np.arange(m) < n_inf[..., None]
    s = np.where(is_inf, np.inf, s)
    dec = decide_rank("bounded axes (rank of the bounded generator off the infinite "
                      "directions)", s, rtol, scale=gnorm)
    degenerate = np.arange(m) >= dec.rank[..., None]
    lengths = np.where(degenerate, 0.0, s)
    return np.ascontiguousarray(u), np.ascontiguousarray(lengths), dec
