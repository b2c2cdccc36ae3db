"""Rank decisions do not depend on the units of individual constraint rows.

``J_C θ̇ = 0`` is unchanged when a row is multiplied by a nonzero factor; the engines
decide on the equilibrated rows ``D⁻¹ J_C`` (unit row norms), so a per-row scaling
``J_C → E J_C`` changes no classification, no rank count and no length, and the
constraint forces transform as the scaling says (``f_C → E⁻¹ f_C``: the same physical
forces in the rows' new units). Task and active weights are the user's statement of
units and do change the answer; column scaling is not an invariance.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import manipulability as mp
from manipulability import analysis as _an
from manipulability import models
from manipulability.mechanisms.planar_platform import fig8_configurations
from test_core import SETTINGS, mechanisms, singular_or_general_mechanisms

COUNTS = ("n_unstable", "n_degenerate", "n_passive_internal", "n_infeasible_active",
          "n_hyperstatic", "n_redundant_constraints", "closed_form_valid", "is_singular")


def row_factors(k: int, rng: np.random.Generator, span: float = 6.0) -> np.ndarray:
    """Per-row factors 10^U(−span, span)."""
    return 10.0 ** rng.uniform(-span, span, size=k)


def same_analysis(a: mp.Analysis, b: mp.Analysis, *, rtol: float = 1e-9) -> None:
    for name in COUNTS:
        np.testing.assert_array_equal(np.asarray(getattr(b, name)), np.asarray(getattr(a, name)),
                                      err_msg=name)
    for key, d in a.decisions.items():
        np.testing.assert_array_equal(b.decisions[key].rank, d.rank, err_msg=key)
    la, lb = a.velocity_ellipsoid.lengths, b.velocity_ellipsoid.lengths
    np.testing.assert_array_equal(np.isinf(lb), np.isinf(la))
    np.testing.assert_array_equal(lb == 0, la == 0)
    fin = np.isfinite(la) & (la > 0)
    np.testing.assert_allclose(lb[fin], la[fin], rtol=rtol)


def check_statics(a: mp.Analysis, b: mp.Analysis, e: np.ndarray, f_t: np.ndarray) -> None:
    """``b`` analyses ``E J_C``: the same torques, and ``f_C(b) = E⁻¹ f_C(a)``."""
    sa, sb = a.statics(f_t), b.statics(f_t)
    scale = 1 + np.abs(sa.tau).max()
    np.testing.assert_allclose(sb.tau, sa.tau, rtol=1e-8, atol=1e-9 * scale)
    fc = np.abs(sa.f_C).max(initial=0) + 1
    np.testing.assert_allclose(sb.f_C * e, sa.f_C, rtol=1e-8, atol=1e-9 * fc)
    np.testing.assert_allclose(sb.residual, sa.residual, atol=1e-9 * scale)
    np.testing.assert_allclose(sb.unresisted, sa.unresisted, atol=1e-9 * (1 + np.abs(f_t).max()))


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("name", models.names())
def test_every_built_in_model_is_invariant_to_row_scaling(name, seed):
    system = models.get(name)
    jc, jt, active = np.asarray(system.J_C), np.asarray(system.J_T), system.active
    base = mp.analyze(jc, jt, active)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + seed)
    for _ in range(3):
        e = row_factors(jc.shape[0], rng)
        scaled = mp.analyze(e[:, None] * jc, jt, active)
        same_analysis(base, scaled)
        assert base.kinds == scaled.kinds
        check_statics(base, scaled, e, rng.normal(size=jt.shape[0]))
        # the witnesses in constraint-force space: the same dimensions, orthonormal in
        # the scaled rows' units, and null vectors of the scaled matrices (checked on the
        # equilibrated rows, D f, where the residual is meaningful whatever the units)
        fa, fb = base.internal_forces, scaled.internal_forces
        jcs = e[:, None] * jc
        jn = jcs / _an.row_norms(jcs)[:, None]
        db = _an.row_norms(jcs)[:, None]
        passive = np.setdiff1d(np.arange(jc.shape[1]), np.flatnonzero(active)
                               if np.asarray(active).dtype == bool else active)
        for key, cols in (("all", passive), ("indeterminate", np.arange(jc.shape[1])),
                          ("actuated", None)):
            x, y = getattr(fa, key), getattr(fb, key)
            assert x.shape == y.shape, key
            if x.shape[1]:
                np.testing.assert_allclose(y.T @ y, np.eye(y.shape[1]), atol=1e-12)
                if cols is not None:
                    z = db * y
                    res = np.linalg.norm(jn[:, cols].T @ z, axis=0) / np.linalg.norm(z, axis=0)
                    assert res.max() < 1e-8, (key, res.max())
        if fb.all.shape[1]:
            np.testing.assert_allclose(fb.actuated.T @ fb.indeterminate, 0.0, atol=1e-12)


@pytest.mark.parametrize("factor", [1e-6, 1e-3, 1e3, 1e6])
def test_3rpr_approaching_fig7_with_scaled_closure_rows(factor):
    """The unstable call near Fig. 7 does not move when closure rows change units
    (today's numbers in the issue: ×1e3 on three rows moved it from 5e-9 to 1e-6)."""
    offsets = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 0.0]
    systems = [c.jacobians() for c in fig8_configurations(offsets)]
    jc = np.stack([np.asarray(s.J_C) for s in systems])
    jt = np.stack([np.asarray(s.J_T) for s in systems])
    active = systems[0].active
    base = mp.analyze(jc, jt, active)
    e = np.ones(jc.shape[-2])
    e[: min(3, len(e))] = factor
    rng = np.random.default_rng(7)
    for d in (e, row_factors(len(e), rng)):
        scaled = mp.analyze(d[:, None] * jc, jt, active)
        same_analysis(base, scaled, rtol=1e-6)
        for i in range(len(offsets)):   # one configuration at a time: the dense engine
            one_a = mp.analyze(jc[i], jt[i], active)
            one_b = mp.analyze(d[:, None] * jc[i], jt[i], active)
            same_analysis(one_a, one_b, rtol=1e-6)
            assert one_a.kinds == one_b.kinds
    # unstable exactly at the pose, and only within round-off of it
    assert bool(base.is_unstable[-1]) and not bool(base.is_unstable[0])


def _scaled_copy(jc, rng):
    e = row_factors(jc.shape[-2], rng)
    return e, e[:, None] * jc


@SETTINGS
@given(singular_or_general_mechanisms(), st.integers(0, 2**32 - 1))
def test_random_mechanisms_of_every_class_are_invariant(mech, seed):
    jc, jt, active = mech
    rng = np.random.default_rng(seed)
    e, jce = _scaled_copy(jc, rng)
    a, b = mp.analyze(jc, jt, active), mp.analyze(jce, jt, active)
    same_analysis(a, b, rtol=1e-7)
    assert a.kinds == b.kinds
    check_statics(a, b, e, rng.normal(size=jt.shape[0]))
    # batched (fast paths where regular) against the same batch unscaled
    jcb = np.stack([jc, jc + 0.1 * rng.normal(size=jc.shape)])
    same_analysis(mp.analyze(jcb, np.stack([jt, jt]), active),
                  mp.analyze(e[:, None] * jcb, np.stack([jt, jt]), active), rtol=1e-7)


@SETTINGS
@given(mechanisms(near_singular=True), st.integers(0, 2**32 - 1))
def test_near_singular_mechanisms_are_invariant(mech, seed):
    jc, jt, active, _ = mech
    rng = np.random.default_rng(seed)
    _, jce = _scaled_copy(jc, rng)
    same_analysis(mp.analyze(jc, jt, active), mp.analyze(jce, jt, active), rtol=1e-6)


def test_zero_rows_stay_zero_and_huge_rows_do_not_overflow():
    jc = np.array([[1.0, 2.0, 0.0], [0.0, 0.0, 0.0], [1e300, 0.0, 3e300], [1e-300, 1e-300, 0]])
    d = _an.row_norms(jc)
    np.testing.assert_allclose(d, [np.sqrt(5), 1.0, np.sqrt(10) * 1e300, np.sqrt(2) * 1e-300])
    # the same bits whatever the batch around a configuration
    rng = np.random.default_rng(1)
    stack = rng.normal(size=(5, 4, 9))
    np.testing.assert_array_equal(_an.row_norms(stack)[2], _an.row_norms(stack[2]))


def test_weights_are_units_and_do_change_the_answer():
    """Task and active weights are the user's units: scaling a task component changes the
    lengths; scaling a constraint row does not."""
    system = models.get("3-rpr")
    jc, jt, active = np.asarray(system.J_C), np.asarray(system.J_T), system.active
    base = mp.analyze(jc, jt, active).velocity_ellipsoid.lengths
    w = np.ones(jt.shape[0])
    w[0] = 100.0
    weighted = mp.analyze(jc, jt, active, task_weight=w).velocity_ellipsoid.lengths
    assert not np.allclose(weighted, base)


@pytest.mark.parametrize("scale", [1e-200, 1e200])
def test_residuals_of_statics_are_computed_in_any_units(scale):
    """The residuals of statics and of ``forces_from_torques`` are norms taken without
    overflow or underflow (a task wrench of 1e200 gave an infinite residual for an
    exact balance)."""
    s = models.get("gough-stewart-paper-case1")
    for res in (mp.analyze(s.J_C, s.J_T, s.active_indices),
                mp.analyze(np.stack([s.J_C] * 2), np.stack([s.J_T] * 2), s.active_indices)):
        f = np.array([1.0, 2.0, 3.0])
        ref, out = res.statics(f), res.statics(f * scale)
        big = np.abs(ref.tau).max()
        np.testing.assert_allclose(out.tau, ref.tau * scale, rtol=1e-12, atol=1e-14 * big * scale)
        assert np.all(np.isfinite(out.residual))
        assert np.all(out.residual <= 1e-12 * scale * big)
        tau = np.arange(1.0, 7.0)
        ref, out = res.forces_from_torques(tau), res.forces_from_torques(tau * scale)
        np.testing.assert_allclose(out.residual, ref.residual * scale, rtol=1e-9)
