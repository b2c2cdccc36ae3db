"""The passive-internal-motion fast path (``J_Cp`` wide, of full row rank, its null
space invisible to the task) against the dense reference engine.

Configuration by configuration (``test_fast_paths.agree``): the same classification
and rank counts, lengths to 1e-9 relative, the same infinite and zero axes, the same
ellipsoid and ``J̄_T``, and statics — on the Delta robot and the octahedral truss of
the registry at assembled configurations, and on random wide mechanisms whose
internal motions the task does not see, with near-singular and singular samples,
visible internal motions below, near and above the threshold, rescaled rows and
weights.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import manipulability as mp
from manipulability import _internal, models
from manipulability import analysis as _an
from test_core import SETTINGS
from test_fast_paths import check_batch


def _invisible(rng, k, n_p, n_a, m):
    """(J_C, J_T) with ``J_Cp`` (k × n_p, k < n_p) of full row rank and
    ``J_Tp = W J_Cp``: the ``n_p − k`` internal motions do not move the task."""
    jc = rng.normal(size=(k, n_a + n_p))
    jt = rng.normal(size=(m, n_a + n_p))
    jt[:, n_a:] = rng.normal(size=(m, k)) @ jc[:, n_a:]
    return jc, jt


def _samples(rng, k, n_p, n_a, m, count=10):
    """A batch mixing every kind of configuration the path must prove or refuse."""
    jc = np.empty((count, k, n_a + n_p))
    jt = np.empty((count, m, n_a + n_p))
    for i in range(count):
        jc[i], jt[i] = _invisible(rng, k, n_p, n_a, m)
    null = [np.linalg.svd(jc[i, :, n_a:])[2][k:].T for i in range(count)]
    # J_Cp badly conditioned (κ 1e2: proved; κ 1e7: the round-off bound is too large to
    # prove invisibility, so the dense engine), and rank-deficient
    for i, cond in ((1, 1e-2), (count - 1, 1e-7)):
        u, s, vh = np.linalg.svd(jc[i, :, n_a:], full_matrices=False)
        s[-1] = cond * s[0]
        jc[i, :, n_a:] = (u * s) @ vh
        jt[i, :, n_a:] = rng.normal(size=(m, k)) @ jc[i, :, n_a:]
    if k >= 2:
        jc[2, -1] = jc[2, 0] * 3.0                    # a redundant constraint (hyperstatic)
    # internal motions the task sees: far below, near and above the threshold
    for i, size in ((3, 1e-13), (4, 1e-10), (5, 3e-9), (6, 1e-3)):
        jt[i, :, n_a:] += size * rng.normal(size=(m, 1)) @ null[i][:, :1].T
    # rows in wildly different units
    jc[7] *= 10.0 ** rng.uniform(-6, 6, size=(k, 1))
    return jc, jt


@pytest.mark.parametrize("name", ["delta", "octahedral-truss"])
def test_registry_models_with_spinning_rods_take_the_path(name):
    problem = models.get(name)
    mech = problem.mechanism
    q0 = np.asarray(problem.q)
    act = mech.active_mask
    rng = np.random.default_rng(3)
    av = q0[act] + 0.02 * rng.standard_normal((6, int(act.sum())))
    asm = mech.assemble(q0, active_values=av)
    assert np.all(asm.converged)
    system = mech.jacobians(np.asarray(asm.q))
    jc, jt = np.array(system.J_C), np.array(system.J_T)
    k, n = jc.shape[-2:]
    assert k < n - int(act.sum())                     # J_Cp is wide: the rods spin
    res = check_batch(jc, jt, system.active)
    assert res._engine.regular.all()
    assert np.all(res.n_passive_internal == n - int(act.sum()) - k)
    # through the System (its own read-only arrays), rows rescaled, and weighted
    assert system.analyze()._engine.regular.all()
    scaled = jc * 10.0 ** rng.uniform(-6, 6, size=(1, k, 1))
    assert check_batch(scaled, jt, system.active)._engine.regular.all()
    m, n_a = jt.shape[-2], int(act.sum())
    check_batch(jc, jt, system.active, active_weight=rng.uniform(0.5, 2.0, n_a),
                task_weight=rng.uniform(0.5, 2.0, m))


@pytest.mark.parametrize(("k", "n_p", "n_a", "m"),
                         [(3, 5, 2, 2), (8, 11, 3, 3), (9, 12, 3, 6), (1, 3, 2, 1)])
@pytest.mark.parametrize("weighted", [False, True])
def test_mixed_batch_agrees_and_refuses_what_it_cannot_prove(k, n_p, n_a, m, weighted):
    rng = np.random.default_rng(k * 100 + n_p)
    jc, jt = _samples(rng, k, n_p, n_a, m)
    kw = ({"active_weight": rng.uniform(0.5, 2.0, n_a), "task_weight": rng.uniform(0.5, 2, m)}
          if weighted else {})
    res = check_batch(jc, jt, np.arange(n_a), **kw)
    fast = res._engine.regular
    # proved: the plain ones, the moderately conditioned one, the rescaled rows, and a
    # visible motion 1e-13 relative; refused: rank-deficient, near or above the
    # threshold, and κ 1e7
    for i in (0, 1, 3, 7, 8):
        assert fast[i], i
    for i in ((2,) if k >= 2 else ()) + (5, 6, 9):
        assert not fast[i], i
    assert res.n_unstable[6] >= 1 and res.n_unstable[0] == 0
    # statics: the constraint forces and torques are the dense engine's
    f = rng.normal(size=m)
    st_b = res.statics(f)
    for i in range(jc.shape[0]):
        st_1 = mp.analyze(jc[i], jt[i], np.arange(n_a), **kw).statics(f)
        np.testing.assert_allclose(st_b.tau[i], st_1.tau, rtol=1e-7,
                                   atol=1e-9 * (1 + np.abs(st_1.tau).max()))
        np.testing.assert_allclose(st_b.f_C[i], st_1.f_C, rtol=1e-7,
                                   atol=1e-9 * (1 + np.abs(st_1.f_C).max()))


@st.composite
def wide_invisible(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    k = draw(st.integers(1, 9))
    n_p = k + draw(st.integers(1, 4))
    n_a = draw(st.integers(1, 4))
    m = draw(st.integers(1, 6))
    return _samples(rng, k, n_p, n_a, m, count=draw(st.integers(8, 10))), n_a


@SETTINGS
@given(wide_invisible())
def test_random_wide_mechanisms_agree_with_the_dense_engine(sample):
    (jc, jt), n_a = sample
    res = check_batch(jc, jt, np.arange(n_a))
    assert res._engine.regular[0]


def test_the_proved_unstable_decision_reports_its_bound():
    rng = np.random.default_rng(7)
    jc, jt = _invisible(rng, 6, 9, 3, 3)
    res = mp.analyze(np.stack([jc, jc]), np.stack([jt, jt]), [0, 1, 2])
    assert res._engine.regular.all()
    d = res.decisions["unstable"]
    assert np.all(np.isnan(d.singular_values[:, 1:])) and np.all(d.rank == 0)
    assert np.all(d.margin >= _an.FAST_PATH_MARGIN)
    one = mp.analyze(jc, jt, [0, 1, 2]).decisions["unstable"]
    assert np.all(d.singular_values[:, 0] >= one.singular_values[0])
    assert np.all(d.margin <= one.margin)
    np.testing.assert_array_equal(res.n_passive_internal, [3, 3])


def test_internal_columns_leave_a_nonsingular_block():
    rng = np.random.default_rng(2)
    jcp = rng.normal(size=(5, 8))
    jcp[:, 7] = 0.0                                   # never an internal column: not in N
    jcp[:, 6] = 0.0
    cols = _internal.internal_columns(jcp, 5)
    assert cols is not None and len(cols) == 3
    rest = np.setdiff1d(np.arange(8), cols)
    assert np.linalg.cond(jcp[:, rest]) < 1e3
    assert {6, 7} <= set(cols.tolist())
    bad = jcp.copy()
    bad[0, 0] = np.nan
    assert _internal.internal_columns(bad, 5) is None


@pytest.mark.parametrize("batch", [(10,), (5, 2)])
def test_record_fields_match_per_configuration(batch):
    from test_core import check_records_per_configuration

    rng = np.random.default_rng(11)
    jc, jt = _samples(rng, 4, 6, 2, 2)
    res = check_records_per_configuration(jc.reshape(*batch, *jc.shape[1:]),
                                          jt.reshape(*batch, *jt.shape[1:]), np.arange(2))
    assert res._engine.regular.any() and not res._engine.regular.all()


# ------------------------------------------------- the block form of a wide J_Cp
def _chained_wide(rng, sizes, s, f, n_a, m, count):
    """A batch of chain-structured wide ``J_C`` (chains of ``(rows, private)`` sizes,
    ``s`` shared columns, ``f`` free rows) with invisible internal motions, its
    structure, and the configurations varied as in :func:`_samples`: a chain whose
    private block loses rank (a rod's spin inside the chain), rows rescaled, a visible
    internal motion, a redundant row."""
    from manipulability.structure import ChainStructure

    k = sum(r for r, _ in sizes) + f
    n_p = sum(p for _, p in sizes) + s
    rows, cols, r0, c0 = [], [], 0, 0
    for r, p in sizes:
        rows.append(np.arange(r0, r0 + r))
        cols.append(np.arange(c0, c0 + p))
        r0, c0 = r0 + r, c0 + p
    structure = ChainStructure(tuple(rows), tuple(cols), np.arange(c0, c0 + s),
                               np.arange(r0, r0 + f))
    pat = np.zeros((k, n_p), dtype=bool)
    for rr, cc in zip(rows, cols, strict=True):
        pat[np.ix_(rr, cc)] = True
    pat[:, c0:] = True
    jc = np.zeros((count, k, n_a + n_p))
    jc[:, :, :n_a] = rng.normal(size=(count, k, n_a))
    jc[:, :, n_a:] = rng.normal(size=(count, k, n_p)) * pat
    # the first chain's private block of rank one less (an internal motion inside it)
    rr, cc = rows[0], cols[0]
    if len(cc) >= 2:
        jc[:, rr[:, None], n_a + cc[-1]] = jc[:, rr[:, None], n_a + cc[0]] * 0.5
    jt = np.einsum("cmk,ckp->cmp", rng.normal(size=(count, m, k)), jc)
    jt[:, :, :n_a] = rng.normal(size=(count, m, n_a))
    null = np.linalg.svd(jc[1, :, n_a:])[2][-1]
    jt[1, :, n_a:] += 1e-3 * rng.normal(size=(m, 1)) * null      # a visible motion
    jc[2] *= 10.0 ** rng.uniform(-6, 6, size=(k, 1))               # rows in other units
    return jc, jt, structure


@st.composite
def chained_wide(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    g = draw(st.integers(2, 4))
    sizes = []
    for _ in range(g):
        r = draw(st.integers(1, 4))
        sizes.append((r, draw(st.integers(1, r))))
    k = sum(r for r, _ in sizes)
    f = draw(st.integers(0, 2))
    priv = sum(p for _, p in sizes)
    s = draw(st.integers(max(1, k + f - priv + 1), k + f - priv + 4))
    return _chained_wide(rng, sizes, s, f, draw(st.integers(1, 3)), draw(st.integers(1, 4)),
                         count=6), sizes


def _block_system(jc, jt, structure):
    """The System of ``(jc, jt)`` with their block form for ``structure`` (the first
    columns active), and its active indices."""
    from manipulability.blocks import ChainBlocks
    from manipulability.system import System

    n = jc.shape[-1]
    n_a = n - sum(len(c) for c in structure.columns) - len(structure.shared)
    active = np.arange(n_a)
    blocks = ChainBlocks.from_dense(jc, active, np.arange(n_a, n), structure)
    mask = np.zeros(n, dtype=bool)
    mask[:n_a] = True
    return System(J_C=jc, J_T=jt, active=mask, blocks=blocks), active


@SETTINGS
@given(chained_wide())
def test_block_form_of_wide_mechanisms_agrees_with_the_dense_engine(sample):
    from test_fast_paths import agree

    (jc, jt, structure), _ = sample
    system, active = _block_system(jc, jt, structure)
    n_a = len(active)
    res = system.analyze()
    for i in range(jc.shape[0]):
        agree(res, i, mp.analyze(jc[i], jt[i], active))
    # the block form proves what the dense matrices' path proves, no less
    np.testing.assert_array_equal(res._engine.regular,
                                  mp.analyze(jc, jt, active)._engine.regular)
    # and with weights
    rng = np.random.default_rng(jc.shape[-1])
    kw = {"active_weight": rng.uniform(0.5, 2.0, n_a),
          "task_weight": rng.uniform(0.5, 2.0, jt.shape[-2])}
    res = system.analyze(**kw)
    for i in range(jc.shape[0]):
        agree(res, i, mp.analyze(jc[i], jt[i], active, **kw))


def test_square_blocks_move_shared_and_private_internal_columns():
    from manipulability.blocks import ChainBlocks

    rng = np.random.default_rng(11)
    jc, _, structure = _chained_wide(rng, [(3, 3), (3, 2), (2, 2)], 3, 1, 2, 2, 4)
    n_a = 2
    n = jc.shape[-1]
    blocks = ChainBlocks.from_dense(jc, np.arange(n_a), np.arange(n_a, n), structure)
    for cols in (np.array([2]), np.array([7, 8]), np.array([0, 8, 9]), np.array([1, 4, 9]),
                 np.array([5, 6]), np.array([3, 4, 8])):
        sq = _internal.square_blocks(blocks, cols)
        assert sq is not None
        assert np.array_equal(sq.active, np.concatenate([np.arange(n_a), n_a + cols]))
        # the same matrix, its columns now split differently
        np.testing.assert_array_equal(sq.dense(), jc)
        for c in sq.classes:
            assert c.cols.shape[1] <= c.rows.shape[1]
    # a chain that loses every private column becomes free rows
    sq = _internal.square_blocks(blocks, np.array([5, 6]))
    assert sq is not None and sq.structure.n_chains == 2
    np.testing.assert_array_equal(sq.structure.free_rows, [8, 6, 7])
    # every chain losing them: no block form of the square problem
    assert _internal.square_blocks(blocks, np.arange(7)) is None


# ------------------------------------------------------------ the compiled twin
@pytest.mark.parametrize("weighted", [False, True])
def test_the_delta_on_the_compiled_path_agrees_with_the_dense_engine(monkeypatch, weighted):
    """With numba the Delta robot's square problem (one class of chains) runs through the
    fused kernel, which also hands over the eigen-decomposition of ``J̄_X``: every
    configuration against the dense engine, over whole blocks of SIMD lanes and a
    remainder, and the same records as the pure path to round-off."""
    pytest.importorskip("numba")
    from manipulability import _compiled
    from test_fast_paths import agree

    problem = models.get("delta")
    mech = problem.mechanism
    q0 = np.asarray(problem.q)
    act = mech.active_mask
    rng = np.random.default_rng(5)
    count = _compiled.LANES + 7
    av = q0[act] + 0.05 * rng.standard_normal((count, int(act.sum())))
    asm = mech.assemble(q0, active_values=av)
    assert np.all(asm.converged)
    system = mech.jacobians(np.asarray(asm.q))
    assert system.blocks is not None
    jc, jt = np.array(system.J_C), np.array(system.J_T)
    active = np.flatnonzero(system.active)
    kw = ({"active_weight": rng.uniform(0.5, 2.0, len(active)),
           "task_weight": rng.uniform(0.5, 2.0, jt.shape[-2])} if weighted else {})
    calls = []
    real = _compiled.block_regular

    def counted(*a, **k):
        calls.append(k.get("eig_cols"))
        return real(*a, **k)

    monkeypatch.setattr(_compiled, "block_regular", counted)
    pure = system.analyze(**kw)
    lengths = pure.velocity_ellipsoid.lengths
    assert not calls
    monkeypatch.setenv("MANIPULABILITY_NUMBA", "1")
    res = system.analyze(**kw)
    assert res._engine.regular.all()
    assert calls and calls[0] == len(active)        # the eigen-decomposition of J̄_X
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths, lengths, rtol=1e-12)
    np.testing.assert_array_equal(res.is_singular, pure.is_singular)
    for i in (0, 1, 63, 127, 128, count - 1):
        agree(res, i, mp.analyze(jc[i], jt[i], active, **kw))
    # the same matrices given densely, numba on (the structure detected from the
    # square problem's pattern decides whether the kernel runs)
    dense = mp.analyze(jc, jt, active, **kw)
    assert dense._engine.regular.all()
    np.testing.assert_allclose(dense.velocity_ellipsoid.lengths, lengths, rtol=1e-12)
    for i in (0, 127, count - 1):
        agree(dense, i, mp.analyze(jc[i], jt[i], active, **kw))


@SETTINGS
@given(chained_wide())
def test_block_form_of_wide_mechanisms_on_the_compiled_path(sample):
    """Random chain-structured wide mechanisms (rank-deficient chain blocks, visible
    internal motions, rescaled rows, free rows), with and without weights, with numba
    on: where the square problem is one class of chains it goes through the fused
    kernel (checked) over a whole block of lanes; every path against the dense
    engine."""
    pytest.importorskip("numba")
    import os

    from manipulability import _compiled
    from test_fast_paths import agree

    (jc, jt, structure), _ = sample
    reps = -(-(_compiled.LANES + 2) // jc.shape[0])
    rng = np.random.default_rng(jc.shape[-1])
    jc = np.concatenate([jc] * reps)
    jc[jc.shape[0] // 2:] *= 1 + 1e-3 * rng.normal(size=jc[jc.shape[0] // 2:].shape)
    jt = np.concatenate([jt] * reps)
    system, active = _block_system(jc, jt, structure)
    # the kernel must run wherever the square problem is one class of chains
    calls, one_class = [], []
    real_kernel, real_square = _compiled.block_regular, _internal.square_blocks

    def kernel(*a, **k):
        calls.append(k.get("eig_cols"))
        return real_kernel(*a, **k)

    def square(*a, **k):
        out = real_square(*a, **k)
        one_class.append(out is not None and len(out.classes) == 1)
        return out

    old = os.environ.get("MANIPULABILITY_NUMBA")
    os.environ["MANIPULABILITY_NUMBA"] = "1"
    _compiled.block_regular, _internal.square_blocks = kernel, square
    try:
        kw = {"active_weight": rng.uniform(0.5, 2.0, len(active)),
              "task_weight": rng.uniform(0.5, 2.0, jt.shape[-2])}
        for weights in ({}, kw):
            calls.clear()
            one_class.clear()
            res = system.analyze(**weights)
            for i in (0, 1, 2, 3, jc.shape[0] // 2, jc.shape[0] - 1):
                agree(res, i, mp.analyze(jc[i], jt[i], active, **weights))
            if one_class and one_class[0]:
                assert calls and calls[0] == len(active)
    finally:
        _compiled.block_regular, _internal.square_blocks = real_kernel, real_square
        if old is None:
            del os.environ["MANIPULABILITY_NUMBA"]
        else:
            os.environ["MANIPULABILITY_NUMBA"] = old
