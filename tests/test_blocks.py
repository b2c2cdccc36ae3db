"""The block form of chain-structured Jacobians and the structured engine that runs on it.

The blocks describe the same ``J_C`` as the dense matrix, bit for bit; a System built
from blocks is analysed without ever forming ``J_C`` on its regular configurations,
and every configuration agrees with the dense reference engine.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given

import manipulability as mp
from manipulability import _blockelim
from manipulability.blocks import ChainBlocks
from manipulability.errors import InputError
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.spatial import rotation_about
from manipulability.structure import detect_chains, pattern_of
from manipulability.system import System
from test_core import SETTINGS
from test_fast_paths import agree, chain_mechanisms


def _poses(n, seed=0):
    rng = np.random.default_rng(seed)
    home = GoughStewart.paper_iv_c_home_position(1.0)
    pos = home + rng.uniform(-0.1, 0.1, size=(n, 3))
    rot = rotation_about(rng.normal(size=(n, 3)), rng.uniform(-0.2, 0.2, size=n))
    return pos, rot


@pytest.fixture(scope="module")
def paper_system():
    pos, rot = _poses(40)
    return GoughStewart.paper_iv_c().constrained_jacobians(pos, rot)


def test_gough_stewart_builder_hands_over_its_blocks(paper_system):
    s = paper_system
    assert s.blocks is not None and not s._dense_built
    jc = np.asarray(s.J_C)                                  # scattered on first use
    assert s._dense_built and jc.shape == (40, 36, 42)
    found = detect_chains(pattern_of(jc)[:, ~s.active])
    ref = s.blocks.structure
    for a, b in zip(found.rows, ref.rows, strict=True):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(found.columns, ref.columns, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(found.shared, ref.shared)
    np.testing.assert_array_equal(found.free_rows, ref.free_rows)
    # gathering the dense matrix gives the builder's blocks back, bit for bit
    again = ChainBlocks.from_dense(jc, s.active_indices, s.passive_indices, ref)
    np.testing.assert_array_equal(again.classes[0].values, s.blocks.classes[0].values)
    np.testing.assert_array_equal(again.free, s.blocks.free)
    np.testing.assert_array_equal(again.dense(), jc)


def test_the_analysis_of_regular_configurations_never_forms_j_c():
    pos, rot = _poses(30, seed=1)
    s = GoughStewart.paper_iv_c().constrained_jacobians(pos, rot)
    res = s.analyze()
    assert bool(np.all(res._engine.regular))
    res.velocity_ellipsoid, res.is_singular, res.n_hyperstatic, res.decisions  # noqa: B018
    assert not s._dense_built and res._jc is None
    jc = np.asarray(s.J_C)
    for i in range(30):
        agree(res, i, mp.analyze(jc[i], s.J_T[i], s.active_indices))


@pytest.mark.parametrize("weighted", [False, True])
def test_weights_on_the_block_path(paper_system, weighted):
    s = paper_system
    kw = ({"active_weight": np.linspace(0.5, 2.0, 6), "task_weight": np.array([1.0, 2.0, 0.5])}
          if weighted else {})
    res = s.analyze(**kw)
    jc = np.asarray(s.J_C)
    for i in range(0, 40, 7):
        agree(res, i, mp.analyze(jc[i], s.J_T[i], s.active_indices, **kw))


def test_singular_configurations_go_to_the_dense_engine_through_the_blocks(paper_system):
    """A configuration whose leg block is rank-deficient is not regular: the dense engine
    analyses the J_C scattered for it alone, and the others stay on the fast path."""
    s = paper_system[:6]
    vals = np.array(s.blocks.classes[0].values)
    vals[:, 3, 2, 4] = 0.0          # chain 3, configuration 4: a passive column vanishes
    blocks = dataclasses.replace(s.blocks, classes=(dataclasses.replace(
        s.blocks.classes[0], values=vals),))
    broken = System(None, s.J_T, s.active, blocks=blocks)
    res = broken.analyze()
    np.testing.assert_array_equal(res._engine.regular, [True] * 4 + [False, True])
    assert bool(res.is_singular[4]) and not bool(res.is_singular[0])
    jc = blocks.dense()
    for i in range(6):
        agree(res, i, mp.analyze(jc[i], s.J_T[i], s.active_indices))


def test_a_failed_static_pivot_order_is_refactorised_with_partial_pivoting(monkeypatch):
    """The first configuration's row order is bad for a configuration whose chain rows
    come in another order: that configuration is factorised again, with pivoting."""
    pos, rot = _poses(4, seed=2)
    s = GoughStewart.paper_iv_c().constrained_jacobians(pos, rot)
    jc = np.array(s.J_C)
    rows = s.blocks.structure.rows[1]
    jc[2, rows] = jc[2, rows[::-1]]            # the same constraints, rows reversed
    jc[2, rows[0]] *= 1e-3                     # and one of them rescaled
    calls = []
    real = _blockelim._chunk

    def spy(blocks, jt, sl, pivot, orders, *rest):
        calls.append((pivot, blocks.count))
        return real(blocks, jt, sl, pivot, orders, *rest)

    monkeypatch.setattr(_blockelim, "_chunk", spy)
    res = mp.analyze(jc, s.J_T, s.active_indices)
    assert bool(np.all(res._engine.regular))
    assert calls[0] == (False, 4) and (True, 1) in calls
    for i in range(4):
        agree(res, i, mp.analyze(jc[i], s.J_T[i], s.active_indices))


@SETTINGS
@given(chain_mechanisms())
def test_blocks_scatter_back_to_the_dense_matrix(mech):
    jc, jt, active, rng = mech
    jcb = np.stack([jc, jc * (1 + 1e-2 * rng.normal(size=jc.shape))])
    passive = np.setdiff1d(np.arange(jc.shape[1]), active)
    chains = detect_chains(pattern_of(jcb)[:, passive], min_rows=0)
    if chains is None:
        return
    active = np.sort(active)             # a System's active joints are in ascending order
    blocks = ChainBlocks.from_dense(jcb, active, passive, chains)
    np.testing.assert_array_equal(blocks.dense(), jcb)
    np.testing.assert_array_equal(blocks.take(np.array([1])).dense()[0], jcb[1])
    system = System._from_builder(None, np.stack([jt, jt]), np.isin(np.arange(jc.shape[1]),
                                                                   active),
                                  ("",) * jc.shape[1], ("",) * jt.shape[0], blocks=blocks)
    res = system.analyze()
    assert res._blocks is blocks
    # the proof's bound bounds the true ‖J̃_Cp⁻¹‖₂ of the equilibrated rows
    bound = _blockelim.regular_solve(blocks, np.stack([jt, jt]))[1]
    norms = np.linalg.norm(jcb, axis=-1, keepdims=True)
    eq = jcb / np.where(norms > 0, norms, 1.0)
    smin = np.linalg.svd(eq[..., passive], compute_uv=False)[:, -1]
    fin = np.isfinite(bound)
    assert np.all(bound[fin] * smin[fin] >= 1 - 1e-9)
    for i in range(2):
        agree(res, i, mp.analyze(jcb[i], jt, active))


def test_indexing_a_system_keeps_its_blocks(paper_system):
    s = paper_system
    for index in (3, slice(2, 9), np.array([5, 1, 7])):
        sub = s[index]
        ref = GoughStewart.paper_iv_c().constrained_jacobians(*(a[index] for a in _poses(40)))
        assert sub.batch_shape == ref.batch_shape
        np.testing.assert_array_equal(np.asarray(sub.J_C), np.asarray(ref.J_C))
        np.testing.assert_array_equal(sub.J_T, ref.J_T)
        if sub.batch_shape:
            assert sub.blocks is not None
            np.testing.assert_allclose(sub.analyze().velocity_ellipsoid.lengths,
                                       ref.analyze().velocity_ellipsoid.lengths, rtol=1e-12)


def test_blocks_that_do_not_match_j_c_are_refused(paper_system):
    s = paper_system
    jc = np.array(s.J_C)
    jc[0, 1, 6] += 1.0
    with pytest.raises(InputError, match="do not scatter"):
        System(jc, s.J_T, s.active, blocks=s.blocks)
    with pytest.raises(InputError, match="shape"):
        System(jc[:3], s.J_T[:3], s.active, blocks=s.blocks)


def test_chunks_keep_or_renew_their_row_orders():
    """The static orders are kept from chunk to chunk and chosen again after a chunk
    where they failed: any chunk size gives the same J̄_T, and every bound (which depends
    on the pivoting order) bounds the true ‖J̃_Cp⁻¹‖₂ of the equilibrated rows."""
    pos, rot = _poses(12, seed=3)
    s = GoughStewart.paper_iv_c().constrained_jacobians(pos, rot)
    jc = np.array(s.J_C)
    for c in range(4, 12):                    # the second half: every loop's rows reversed
        for rows in s.blocks.structure.rows:
            jc[c, rows] = jc[c, rows[::-1]]
    blocks = ChainBlocks.from_dense(jc, s.active_indices, s.passive_indices, s.blocks.structure)
    ref = _blockelim.regular_solve(blocks, s.J_T, chunk=1)
    for chunk in (2, 3, 5, 12):
        out = _blockelim.regular_solve(blocks, s.J_T, chunk=chunk)
        np.testing.assert_allclose(out[0], ref[0], rtol=1e-10, atol=1e-12)
        eq = jc / np.linalg.norm(jc, axis=-1, keepdims=True)
        true = 1.0 / np.linalg.svd(eq[..., s.passive_indices], compute_uv=False)[:, -1]
        assert np.all(out[1] >= true * (1 - 1e-12)) and np.all(out[1] < 1e3 * true)


def test_the_symbolic_plan_changes_no_bit_of_the_elimination(paper_system, monkeypatch):
    """The rectangles of the symbolic plan skip only updates by exact zeros: J̄_T is
    the same, bit for bit, as with the dense plan (every row below the pivot, every
    column right of it), and so are the squared norms; the bound (‖L⁻¹‖_F then sums
    other zeros) to rounding. The Gough–Stewart plan covers 74 products a loop."""
    s = paper_system
    jt = np.asarray(s.J_T)
    plan = _blockelim._plan(_blockelim._pattern(s.blocks.classes[0])[
        _blockelim._class_order(s.blocks.classes[0].values[..., 0], 6)], 6)
    assert sum(((st.cols.stop - st.cols.start - 1) // (st.cols.step or 1) + 1)
               * (st.hi - st.lo) for st in plan if st.cols is not None) == 74
    ref = _blockelim.regular_solve(s.blocks, jt)
    monkeypatch.setattr(_blockelim, "_plan", lambda pattern, p: _blockelim._dense_plan(
        pattern.shape[0], pattern.shape[1], p))
    dense = _blockelim.regular_solve(s.blocks, jt)
    np.testing.assert_array_equal(dense[0], ref[0])
    np.testing.assert_array_equal(dense[2], ref[2])
    np.testing.assert_array_equal(dense[3], ref[3])
    np.testing.assert_allclose(dense[1], ref[1], rtol=1e-14)
