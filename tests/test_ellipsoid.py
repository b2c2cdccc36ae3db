"""The Ellipsoid type: indices, zero and infinite axes, projection, section, duality."""

from __future__ import annotations

import math

import numpy as np
import pytest

import manipulability as mp
from manipulability import Ellipsoid, models


def rotated(lengths, seed=0):
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(len(lengths), len(lengths))))
    return Ellipsoid.from_generators(q @ np.diag(lengths)), q


def test_from_generators_recovers_lengths_and_axes():
    e, q = rotated([3.0, 2.0, 1.0])
    np.testing.assert_allclose(e.lengths, [3.0, 2.0, 1.0])
    np.testing.assert_allclose(np.abs(np.sum(e.axes * q, axis=0)), 1.0)


def test_indices_closed_forms():
    e, _ = rotated([3.0, 2.0, 1.0])
    assert e.measure == pytest.approx(6.0)
    assert e.volume == pytest.approx(4.0 / 3.0 * math.pi * 6.0)   # unit ball × Π l
    assert e.condition_number == pytest.approx(3.0)
    assert e.isotropy == pytest.approx(1.0 / 3.0)
    assert e.max_length == pytest.approx(3.0) and e.min_length == pytest.approx(1.0)


def test_projection_is_the_submatrix_of_the_shape_matrix():
    # closed form: projecting {x : xᵀ S⁻¹ x ≤ 1} onto coordinates I gives S[I, I]
    e, q = rotated([3.0, 2.0, 1.0], seed=4)
    s = q @ np.diag([9.0, 4.0, 1.0]) @ q.T
    p = e.project([0, 2])
    shape = (p.axes * p.lengths**2) @ p.axes.T
    np.testing.assert_allclose(shape, s[np.ix_([0, 2], [0, 2])], atol=1e-12)


def test_section_is_the_inverse_of_the_submatrix_of_the_inverse():
    e, q = rotated([3.0, 2.0, 1.0], seed=5)
    s_inv = q @ np.diag([1 / 9.0, 1 / 4.0, 1.0]) @ q.T
    c = e.section([1, 2])
    shape = (c.axes * c.lengths**2) @ c.axes.T
    np.testing.assert_allclose(shape, np.linalg.inv(s_inv[np.ix_([1, 2], [1, 2])]), atol=1e-12)


def test_degenerate_and_infinite_axes():
    # a segment along x in the plane, plus an unbounded z direction
    e = Ellipsoid.from_generators(np.array([[2.0], [0.0], [0.0]]), np.array([[0.0], [0.0], [5.0]]))
    np.testing.assert_allclose(e.lengths, [np.inf, 2.0, 0.0])
    assert int(e.n_infinite) == 1 and int(e.n_degenerate) == 1
    assert np.isnan(e.measure)             # ∞ · 0 is undefined
    assert e.condition_number == np.inf
    d = e.dual()
    np.testing.assert_allclose(d.lengths, [np.inf, 0.5, 0.0])
    assert d.kind == "force"
    np.testing.assert_allclose(np.abs(d.axes[:, 0]), [0, 1, 0], atol=1e-15)   # dual of the zero axis
    # the gauge: inside along the unbounded direction, outside off the segment
    assert e.gauge([1.0, 0.0, 1e6]) == pytest.approx(0.5)
    assert e.gauge([0.0, 1.0, 0.0]) == np.inf
    # projecting the infinite direction away leaves the segment
    p = e.project([0, 1])
    np.testing.assert_allclose(p.lengths, [2.0, 0.0])


def test_dual_twice_is_identity_and_principal_ellipse_on_surface():
    e, _ = rotated([3.0, 2.0, 1.0], seed=2)
    dd = e.dual().dual()
    np.testing.assert_allclose(dd.lengths, e.lengths)
    np.testing.assert_allclose((dd.axes * dd.lengths) @ (dd.axes * dd.lengths).T,
                               (e.axes * e.lengths) @ (e.axes * e.lengths).T, atol=1e-12)
    pts = e.principal_ellipse(0, 2, num=17)
    assert pts.shape == (17, 3)
    np.testing.assert_allclose(e.gauge(pts), 1.0, atol=1e-12)
    np.testing.assert_allclose(e.radius(e.axes[:, 1]), 2.0)


def test_metric_ellipsoid_and_its_dual():
    w = np.diag([4.0, 1.0])
    res = mp.analyze(np.zeros((0, 2)), np.eye(2), [0, 1], task_weight=w)
    e = res.velocity_ellipsoid
    np.testing.assert_allclose(e.axes.T @ w @ e.axes, np.eye(2), atol=1e-14)
    f = res.force_ellipsoid
    np.testing.assert_allclose(f.axes.T @ np.linalg.inv(w) @ f.axes, np.eye(2), atol=1e-14)
    with pytest.raises(mp.InputError, match="block diagonal"):
        Ellipsoid.from_generators(np.eye(2), metric=[[2.0, 1.0], [1.0, 2.0]]).project([0])


def test_bad_arguments():
    e, _ = rotated([3.0, 2.0, 1.0])
    with pytest.raises(mp.InputError, match=r"component index 3 out of range 0\.\.2"):
        e.project([3])
    with pytest.raises(mp.InputError, match="unknown component 'vx'"):
        e.project(["vx"])
    inf = Ellipsoid.from_generators(np.zeros((2, 1)), np.array([[1.0], [0.0]]))
    with pytest.raises(mp.InputError, match="infinite"):
        inf.principal_ellipse(0, 1)


def test_labels_select_components():
    res = mp.analyze(np.zeros((0, 3)), np.diag([3.0, 2.0, 1.0]), [0, 1, 2],
                     task_labels=["vx", "vy", "vz"])
    p = res.velocity_ellipsoid.project(["vz", "vx"])
    assert p.labels == ("vz", "vx")
    np.testing.assert_allclose(p.lengths, [3.0, 1.0])


def test_from_generators_records_its_rank_decisions() -> None:
    g = np.array([[2.0, 0.0], [0.0, 1e-12], [0.0, 0.0]])
    h = np.array([[0.0], [0.0], [3.0]])
    e = Ellipsoid.from_generators(g, h)
    d_inf, d_axes = e.decisions
    assert int(d_inf.rank) == 1 and d_inf.rtol == mp.DEFAULT_RTOL
    assert int(d_axes.rank) == 2                  # the infinite axis and the length-2 axis
    np.testing.assert_array_equal(e.lengths, [np.inf, 2.0, 0.0])
    assert float(d_axes.margin) == pytest.approx(1e-9 / 0.5e-12, rel=1e-6)
    # a looser tolerance gives the same axes, a tighter one keeps the 1e-12 axis
    assert Ellipsoid.from_generators(g, h, rtol=1e-14).n_degenerate == 0
    # batched: the decisions are indexed with the ellipsoid
    eb = Ellipsoid.from_generators(np.stack([g, 2 * g]), np.stack([h, h]))
    assert eb.decisions[1].batch_shape == (2,)
    assert eb[1].decisions[1].batch_shape == ()
    assert "bounded axes" in eb[1].decisions[1].describe()
    # an ellipsoid given by its axes stores copies and records no decision
    axes, lengths = np.eye(2), np.array([2.0, 1.0])
    e2 = Ellipsoid(axes, lengths)
    assert e2.decisions == () and axes.flags.writeable and not e2.axes.flags.writeable


@pytest.mark.parametrize("scale", [1e-20, 1e-100, 1e-250, 1e100, 1e250])
def test_infinite_axes_leave_a_bounded_part_in_any_units_its_own_lengths(scale) -> None:
    """The marker that separates the infinite directions in one SVD is relative to the
    bounded generator: in small units an absolute one swamped it (the smallest length
    of ``G · 1e-20`` came out 31% low, and the 3-RPR at its Fig. 7 singularity with its
    task in units of 1e-100 gave 0.4714 for 0.5774)."""
    rng = np.random.default_rng(0)
    g, h = rng.standard_normal((3, 4)), rng.standard_normal((3, 1))
    ref = Ellipsoid.from_generators(g, h)
    out = Ellipsoid.from_generators(g * scale, h)
    np.testing.assert_array_equal(np.isinf(out.lengths), np.isinf(ref.lengths))
    fin = np.isfinite(ref.lengths)
    np.testing.assert_allclose(out.lengths[fin] / scale, ref.lengths[fin], rtol=1e-12)
    s = models.get("3rpr-fig7")
    ref = mp.analyze(s.J_C, s.J_T, s.active_indices)
    out = mp.analyze(s.J_C, s.J_T * scale, s.active_indices)
    assert out.n_unstable == ref.n_unstable == 1
    fin = np.isfinite(ref.velocity_ellipsoid.lengths)
    np.testing.assert_allclose(out.velocity_ellipsoid.lengths[fin] / scale,
                               ref.velocity_ellipsoid.lengths[fin], rtol=1e-12)
