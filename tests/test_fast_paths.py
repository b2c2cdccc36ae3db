"""Every fast path of the batched analysis against the dense reference engine.

Configuration by configuration: the same classification and rank counts, lengths to
1e-9 relative where finite, the same infinite and zero axes, the same ellipsoid —
on every built-in model, on the paper's Gough–Stewart platform at random poses, on
random mechanisms of every singularity class (including near-singular samples) and
on random chain-structured mechanisms, with and without the chain structure.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import manipulability as mp
from manipulability import _blockelim, models
from manipulability import analysis as _an
from manipulability.structure import ChainStructure, detect_chains, pattern_of
from manipulability.system import System
from test_core import SETTINGS, check_decisions, mechanisms, shape_matrix, singular_or_general_mechanisms

COUNTS = ("n_unstable", "n_degenerate", "n_passive_internal", "n_infeasible_active",
          "n_hyperstatic", "n_redundant_constraints", "closed_form_valid", "is_singular",
          "is_under_constrained")


def agree(res: mp.Analysis, i: int, one: mp.Analysis, *, any_units: bool = False) -> None:
    """Configuration ``i`` of a batched analysis equals the dense engine's analysis.

    ``any_units``: for a task in extreme units, the ellipsoid's shape is that of the
    lengths over the largest (their squares would overflow or underflow), ``J̄_T`` is
    compared relative to its own size, and so are the task-side decisions' values (the
    absolute floors of :func:`check_decisions` say nothing at 1e-250)."""
    flat = int(np.prod(res.batch_shape))
    for name in COUNTS:
        assert np.asarray(getattr(res, name)).reshape(flat)[i] == getattr(one, name), name
    check_decisions(res, one, i)
    eb = res.velocity_ellipsoid.lengths.reshape(flat, -1)[i]
    e1 = one.velocity_ellipsoid.lengths
    np.testing.assert_array_equal(np.isinf(eb), np.isinf(e1))
    np.testing.assert_array_equal(eb == 0.0, e1 == 0.0)
    fin = np.isfinite(e1) & (e1 > 0)
    e_max = e1[fin].max(initial=0)
    # 1e-9 relative, or the round-off level of any SVD of the generator (ε σ_max)
    np.testing.assert_allclose(eb[fin], e1[fin], rtol=1e-9, atol=1e-13 * e_max)
    axes = res.velocity_ellipsoid.axes.reshape(flat, *one.velocity_ellipsoid.axes.shape)[i]
    unit = (e_max or 1.0) if any_units else 1.0
    sub = mp.Ellipsoid(axes, eb / unit)
    ref = mp.Ellipsoid(one.velocity_ellipsoid.axes, e1 / unit)
    big = 1 + np.abs(shape_matrix(ref)).max()
    np.testing.assert_allclose(shape_matrix(sub), shape_matrix(ref), rtol=1e-8,
                               atol=1e-10 * big)
    jb = res.jbar.reshape(flat, *one.jbar.shape)[i]
    floor = np.abs(one.jbar).max() + (0.0 if any_units else 1.0)
    np.testing.assert_allclose(jb, one.jbar, rtol=1e-7, atol=1e-9 * floor)
    if not any_units:
        return
    for key in ("unstable", "manipulability"):
        dec, d1 = res.decisions[key], one.decisions[key]
        np.testing.assert_allclose(dec.scale.reshape(-1)[i], d1.scale, rtol=1e-9, err_msg=key)
    d1 = one.decisions["manipulability"]
    sv = res.decisions["manipulability"].singular_values.reshape(
        -1, d1.singular_values.shape[-1])[i]
    np.testing.assert_allclose(sv, d1.singular_values, rtol=1e-9,
                               atol=1e-13 * d1.singular_values.max(), err_msg="manipulability")


def check_batch(jc, jt, active, **kw):
    """Analyse a batch with the chain structure (detected), without it, and compare
    every configuration with the dense engine; returns the structured analysis."""
    out = None
    for structure in ("auto", None):
        res = mp.analyze(jc, jt, active, structure=structure, **kw)
        count = int(np.prod(jc.shape[:-2]))
        flat = jc.reshape(count, *jc.shape[-2:])
        tflat = jt.reshape(count, *jt.shape[-2:])
        for i in range(flat.shape[0]):
            agree(res, i, mp.analyze(flat[i], tflat[i], active, **kw))
        out = res if out is None else out
    return out


# -------------------------------------------------------------- built-in models
def _perturbed_batch(system, count, rng):
    """Copies of a model's configuration with its nonzeros perturbed (same pattern)."""
    jc, jt = np.asarray(system.J_C), np.asarray(system.J_T)
    noise = lambda a: a + 1e-3 * rng.normal(size=(count, *a.shape)) * (a != 0)  # noqa: E731
    jcb, jtb = noise(jc), noise(jt)
    jcb[0], jtb[0] = jc, jt
    return jcb, jtb


@pytest.mark.parametrize("name", models.names())
def test_every_built_in_model_agrees_with_the_dense_engine(name):
    system = models.get(name)
    rng = np.random.default_rng(0)
    jc, jt = _perturbed_batch(system, 4, rng)
    check_batch(jc, jt, system.active)
    # the model's own configuration, alone in a batch of one, through System.analyze
    sysres = System(jc[:1], jt[:1], system.active).analyze()
    agree(sysres, 0, system.analyze())


def test_gough_stewart_paper_poses_take_the_structured_path():
    from manipulability.mechanisms.stewart import GoughStewart
    from manipulability.spatial import rotation_about

    rng = np.random.default_rng(1)
    plat = GoughStewart.paper_iv_c()
    home = GoughStewart.paper_iv_c_home_position(1.0)
    n = 24
    pos = home + rng.uniform(-0.1, 0.1, size=(n, 3))
    rot = rotation_about(rng.normal(size=(n, 3)), rng.uniform(-0.2, 0.2, size=n))
    jac = plat.constrained_jacobians(pos, rot)
    res = check_batch(np.asarray(jac.J_C), np.asarray(jac.J_T), np.asarray(jac.active))
    assert isinstance(res._structure, ChainStructure) and res._structure.n_chains == 5
    assert res._engine.regular.all()


# ------------------------------------------------------------ random mechanisms
@SETTINGS
@given(singular_or_general_mechanisms(), st.integers(0, 2**32 - 1))
def test_random_mechanisms_of_every_class(mech, seed):
    jc, jt, active = mech
    rng = np.random.default_rng(seed)
    k, n = jc.shape
    n_a = len(active)
    jcb = jc + 0.2 * rng.normal(size=(5, k, n))
    jtb = jt + 0.2 * rng.normal(size=(5, *jt.shape))
    jcb[0], jtb[0] = jc, jt
    if n > n_a and k:
        jcb[1, :, n_a] = 0.0                     # singular J_Cp
        jcb[2, :, n_a:] *= 1e-7                  # near-singular
        jcb[3, :, n_a:] *= 1e-8 * 3              # right at the fast path's margin
    check_batch(jcb, jtb, active)


@SETTINGS
@given(mechanisms(near_singular=True), st.booleans())
def test_near_singular_mechanisms(mech, weighted):
    jc, jt, active, rng = mech
    n_a, m = len(active), jt.shape[0]
    kw = {"active_weight": rng.uniform(0.5, 2.0, n_a), "task_weight": rng.uniform(0.5, 2, m)} \
        if weighted else {}
    jcb = np.stack([jc, jc * (1 + 1e-3 * rng.normal(size=jc.shape))])
    jtb = np.stack([jt, jt])
    check_batch(jcb, jtb, active, **kw)


@st.composite
def chain_mechanisms(draw):
    """Random arrowhead mechanisms: chains of passive joints, shared passive columns,
    rows touching only shared columns, dense active columns; regular, singular (a
    chain block or the Schur complement rank-deficient), near-singular, badly scaled."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_chains = draw(st.integers(2, 4))
    sizes = [(int(rng.integers(1, 4)), int(rng.integers(0, 2))) for _ in range(n_chains)]
    n_s = sum(extra for _, extra in sizes) + draw(st.integers(0, 2))
    n_free = n_s - sum(extra for _, extra in sizes)
    n_a, m = draw(st.integers(1, 4)), draw(st.integers(1, 4))
    k = sum(p + e for p, e in sizes) + n_free
    n_p = sum(p for p, _ in sizes) + n_s
    jcp = np.zeros((k, n_p))
    r0 = c0 = 0
    for p, e in sizes:
        jcp[r0:r0 + p + e, c0:c0 + p] = rng.normal(size=(p + e, p))
        r0, c0 = r0 + p + e, c0 + p
    jcp[:, c0:] = rng.normal(size=(k, n_s)) * (rng.random((k, n_s)) < 0.8)
    jca = rng.normal(size=(k, n_a))
    jt = rng.normal(size=(m, n_a + n_p))
    case = draw(st.sampled_from(["regular", "chain", "schur", "near", "scaled"]))
    if case == "chain":                     # a chain's block loses rank
        jcp[:sizes[0][0] + sizes[0][1], 0] = 0.0
    elif case == "schur" and n_s:           # the shared columns dependent
        jcp[:, -1] = 0.0
    elif case == "near":
        jcp[:, : sizes[0][0]] *= 1e-7
    elif case == "scaled":
        jcp[0] *= 1e6
        jca[0] *= 1e6
    if draw(st.booleans()):                 # a task on the shared joints only
        jt[:, n_a:n_a + c0] = 0.0
    jc = np.concatenate([jca, jcp], axis=1)
    perm = rng.permutation(n_a + n_p)
    return jc[:, perm], jt[:, perm], np.argsort(perm)[:n_a], rng


@SETTINGS
@given(chain_mechanisms())
def test_random_chain_mechanisms(mech):
    jc, jt, active, rng = mech
    jcb = np.stack([jc, jc * (1 + 1e-2 * rng.normal(size=jc.shape)), jc])
    jtb = np.stack([jt, jt, jt + 0.1 * rng.normal(size=jt.shape) * (jt != 0)])
    passive = np.setdiff1d(np.arange(jc.shape[1]), active)
    pat = pattern_of(jcb)[:, passive]
    chains = detect_chains(pat, min_rows=0)
    if chains is not None:          # the structure found is the structure there is
        for rows, cols in zip(chains.rows, chains.columns, strict=True):
            others = np.setdiff1d(np.arange(len(passive)), np.concatenate([cols, chains.shared]))
            assert not pat[np.ix_(rows, others)].any()
            assert not pat[np.ix_(np.setdiff1d(np.arange(len(pat)), rows), cols)].any()
            assert len(cols) <= len(rows)
        assert not pat[np.ix_(chains.free_rows, np.setdiff1d(np.arange(len(passive)),
                                                             chains.shared))].any()
    for kw in ({}, {"active_weight": rng.uniform(0.5, 2, len(active))}):
        res = mp.analyze(jcb, jtb, active, structure=chains, **kw)
        for i in range(3):
            agree(res, i, mp.analyze(jcb[i], jtb[i], active, **kw))


# ------------------------------------------------------------------- rescaling
@pytest.mark.parametrize("factor", [1e-6, 1e-3, 1e3, 1e6])
def test_rescaling_a_constraint_row_changes_no_decision_and_no_length(factor):
    """``J_C → D J_C`` changes nothing the analysis reports (the same constraints), and
    the fast paths keep the dense engine's decisions, configuration by configuration."""
    from manipulability.mechanisms.stewart import GoughStewart

    plat = GoughStewart.paper_iv_c()
    home = GoughStewart.paper_iv_c_home_position(1.0)
    rng = np.random.default_rng(3)
    jac = plat.constrained_jacobians(home + rng.uniform(-0.1, 0.1, size=(6, 3)), np.eye(3))
    jc, jt, active = np.array(jac.J_C), np.asarray(jac.J_T), np.asarray(jac.active)
    base = mp.analyze(jc, jt, active)
    jc[:, 7] *= factor
    scaled = check_batch(jc, jt, active)
    for name in COUNTS:
        np.testing.assert_array_equal(getattr(scaled, name), getattr(base, name))
    np.testing.assert_allclose(scaled.velocity_ellipsoid.lengths, base.velocity_ellipsoid.lengths,
                               rtol=1e-9)


def test_a_row_scaled_by_1e12_is_still_the_same_constraint():
    """The decisions are taken on the equilibrated rows: a row scaled by 1e12 leaves a
    regular configuration regular, on the dense engine and on the fast path alike."""
    rng = np.random.default_rng(0)
    jc = rng.normal(size=(3, 6))
    jt = rng.normal(size=(2, 6))
    for factor in (1e6, 1e12, 1e-12):
        d = np.ones(3)
        d[0] = factor
        one = mp.analyze(d[:, None] * jc, jt, [0, 1, 2])
        assert int(one.decisions["J_Cp"].rank) == 3
        batch = mp.analyze(np.stack([d[:, None] * jc] * 2), np.stack([jt] * 2), [0, 1, 2])
        assert batch._engine.regular.all()
        agree(batch, 1, one)


# -------------------------------------------------------------- the fast records
def test_fast_path_decisions_state_tolerance_and_margin():
    rng = np.random.default_rng(4)
    jc, jt = rng.normal(size=(5, 4, 7)), rng.normal(size=(5, 3, 7))
    res = mp.analyze(jc, jt, [0, 1, 2])
    assert res._engine.regular.all()
    dec = res.decisions["J_Cp"][2]
    text = dec.describe()
    assert "tol" in text and "margin" in text
    assert dec.margin >= _an.FAST_PATH_MARGIN
    assert np.isnan(dec.singular_values[:-1]).all() and dec.singular_values[-1] > 0


def test_serial_batch_takes_the_shortest_path():
    rng = np.random.default_rng(5)
    j = rng.normal(size=(50, 6, 7))
    res = mp.analyze(np.zeros((50, 0, 7)), j, np.arange(7))
    assert res._engine.regular.all()
    ref = np.linalg.svd(j, compute_uv=False)
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths, ref, rtol=1e-10)


def test_structure_argument_is_checked():
    with pytest.raises(mp.InputError, match="structure must be a ChainStructure, 'auto' or None"):
        mp.analyze(np.zeros((1, 2)), np.zeros((1, 2)), [0], structure="chains")


def test_chain_strategy_exercises_the_structured_path():
    """The strategy above really reaches the structured path, regular and not."""
    seen = {True: 0, False: 0}

    @SETTINGS
    @given(chain_mechanisms())
    def run(mech):
        jc, jt, active, _ = mech
        passive = np.setdiff1d(np.arange(jc.shape[1]), active)
        chains = detect_chains(pattern_of(jc)[:, passive], min_rows=0)
        if chains is not None:
            res = mp.analyze(jc[None], jt[None], active, structure=chains)
            seen[bool(res._engine.regular[0])] += 1

    run()
    assert seen[True] > 5 and seen[False] > 2, seen


def _paper_batch(seed, n):
    from manipulability.mechanisms.stewart import GoughStewart
    from manipulability.spatial import rotation_about

    rng = np.random.default_rng(seed)
    pos = GoughStewart.paper_iv_c_home_position(1.0) + rng.uniform(-0.1, 0.1, size=(n, 3))
    rot = rotation_about(rng.normal(size=(n, 3)), rng.uniform(-0.2, 0.2, size=n))
    return GoughStewart.paper_iv_c().constrained_jacobians(pos, rot), rng


@pytest.mark.parametrize("n", [5, 64, 131, 259])
def test_compiled_block_kernel_agrees_with_the_numpy_block_path(n):
    """The compiled block kernel (SIMD lanes with the static pivoting order, and the
    one-at-a-time fallback) against :func:`_blockelim.regular_solve`: J̄_T, the squared
    norms and, where both are finite, the bound (computed with other pivot orders, it
    bounds the same quantity)."""
    pytest.importorskip("numba")
    from manipulability import _compiled
    from manipulability.blocks import ChainBlocks

    system, _ = _paper_batch(6, n)
    jc = np.array(system.J_C)
    jc[3, :, 10] = 0.0                               # one singular pose among them
    rows = system.blocks.structure.rows[2]
    jc[1, rows] = jc[1, rows[::-1]]                  # and one whose rows come reversed
    blocks = ChainBlocks.from_dense(jc, system.active_indices, system.passive_indices,
                                    system.blocks.structure)
    jt = np.asarray(system.J_T)
    ref = _blockelim.regular_solve(blocks, jt)
    out = _compiled.block_regular(blocks, jt, np.eye(6), np.eye(3), weighted_a=False,
                                  weighted_t=False)
    ok = np.isfinite(ref[1]) & np.isfinite(out[1])
    assert ok.sum() == n - 1 and not ok[3]
    np.testing.assert_allclose(out[0][ok], ref[0][ok], rtol=1e-10,
                               atol=1e-12 * np.abs(ref[0][ok]).max())
    np.testing.assert_allclose(out[2], ref[2], rtol=1e-13)
    np.testing.assert_allclose(out[3], ref[3], rtol=1e-13)
    # both bounds bound the true ‖J̃_Cp⁻¹‖₂ (they differ with the pivoting order)
    eq = jc / np.linalg.norm(jc, axis=-1, keepdims=True)
    smin = np.linalg.svd(eq[..., system.passive_indices], compute_uv=False)[:, -1]
    assert np.all(out[1][ok] * smin[ok] >= 1 - 1e-9) and np.all(ref[1][ok] * smin[ok] >= 1 - 1e-9)
    assert np.all(out[1][ok] * smin[ok] < 1e3)
    np.testing.assert_allclose(out[4], np.linalg.norm(jt, ord=2, axis=(-2, -1)), rtol=1e-12)
    gram = out[0] @ np.swapaxes(out[0], -1, -2)
    np.testing.assert_allclose(out[5][ok], np.linalg.eigvalsh(gram[ok])[:, ::-1], rtol=1e-10)


def _platform_batch(monkeypatch, compiled: bool, seed: int):
    """The paper's platform at 136 random poses (a whole block of SIMD lanes and a
    remainder), on the compiled path or the pure one: ``(rng, System)``."""
    from manipulability.mechanisms.stewart import GoughStewart
    from manipulability.spatial import rotation_about

    if compiled:
        _compiled_on(monkeypatch)
    else:
        monkeypatch.setenv("MANIPULABILITY_NUMBA", "0")
    rng = np.random.default_rng(seed)
    n = 136
    pos = GoughStewart.paper_iv_c_home_position(1.0) + rng.uniform(-0.1, 0.1, size=(n, 3))
    rot = rotation_about(rng.normal(size=(n, 3)), rng.uniform(-0.2, 0.2, size=n))
    return rng, GoughStewart.paper_iv_c().constrained_jacobians(pos, rot)


@pytest.mark.parametrize("compiled", [False, True])
def test_a_jbar_that_is_not_finite_is_never_proved(monkeypatch, compiled):
    """``_regular_solve``'s bound is ``inf`` wherever ``J̄_T`` is not finite, on every
    path: the fast path proves nothing there. A NaN planted in one structural nonzero
    of one pose's block (past the validation, which refuses it in user input) reaches
    ``J̄_T`` while the factors' norms stay finite; one in another pose's ``J_T`` reaches
    only ``J̄_T``."""
    import dataclasses

    _, system = _platform_batch(monkeypatch, compiled, 3)
    blocks = system.blocks
    (cls,) = blocks.classes
    assert _blockelim._pattern(cls)[6, 12]
    values = np.array(cls.values)
    values[6, 12, 2, 3] = np.nan             # pose 3, chain 2: a reduced row's active entry
    planted = dataclasses.replace(blocks, classes=(dataclasses.replace(cls, values=values),))
    jt = np.asarray(system.J_T)
    jt_nan = np.array(jt)
    jt_nan[7, 0, 10] = np.nan                # and one in pose 7's J_T: its factors are fine
    for b, t, expected in ((blocks, jt, []), (planted, jt_nan, [3, 7])):
        jbar, bound = _an._regular_solve(None, t, system.active_indices,
                                         system.passive_indices, np.eye(6), np.eye(3),
                                         blocks.structure, b)[:2]
        bad = ~np.all(np.isfinite(jbar), axis=(-2, -1))
        assert np.all(np.isinf(bound[bad]))
        assert np.all(np.isfinite(bound[~bad]))
        assert list(np.flatnonzero(bad)) == expected


@pytest.mark.parametrize("scale", [1e-250, 1e-160, 1e170, 1e250])
@pytest.mark.parametrize("compiled", [False, True])
def test_a_task_in_extreme_units_on_every_fast_path(monkeypatch, compiled, scale):
    """``J_T`` in units where its Gram matrix would overflow (entries beyond 1e154) or
    lose digits to subnormals (below 1e-154): every fast path takes the SVD there
    (``linalg.GRAM_RANGE``) — no exception, and the dense engine's answer to 1e-9.
    Before, the Gough–Stewart batch raised ``LinAlgError`` at 1e170 and its lengths
    were off by 3e-4 at 1e-160. The Gough–Stewart platform (chains, and without the
    structure), a serial arm (``k = 0``) and the Delta (passive internal motions)."""
    rng, system = _platform_batch(monkeypatch, compiled, 11)
    jc, jt = np.asarray(system.J_C), np.asarray(system.J_T) * scale
    active = system.active_indices
    for structure in (system.chains, None):
        res = mp.analyze(jc, jt, active, structure=structure,
                         task_weight=[1.0, 2.0, 0.5] if structure is None else None)
        for i in (0, 1, 127, 128, 135):
            one = mp.analyze(jc[i], jt[i], active,
                             task_weight=[1.0, 2.0, 0.5] if structure is None else None)
            agree(res, i, one, any_units=True)
    arm = rng.normal(size=(20, 6, 7)) * scale          # serial: no constraints
    res = mp.analyze(np.zeros((20, 0, 7)), arm, np.arange(7))
    assert res._engine.regular.all()
    for i in (0, 7, 19):
        agree(res, i, mp.analyze(np.zeros((0, 7)), arm[i], np.arange(7)), any_units=True)
    delta = models.get("delta")            # assembled near its configuration
    mech, q0 = delta.mechanism, np.asarray(delta.q)
    act = mech.active_mask
    asm = mech.assemble(q0, active_values=q0[act] + 0.02 * rng.standard_normal((6, act.sum())))
    assert np.all(asm.converged)
    dsys = mech.jacobians(np.asarray(asm.q))
    djc, djt = np.asarray(dsys.J_C), np.asarray(dsys.J_T) * scale
    res = mp.analyze(djc, djt, dsys.active_indices)
    assert res.n_passive_internal.min() == 6
    for i in range(6):
        agree(res, i, mp.analyze(djc[i], djt[i], dsys.active_indices), any_units=True)


def _compiled_on(monkeypatch):
    pytest.importorskip("numba")
    monkeypatch.setenv("MANIPULABILITY_NUMBA", "1")


@pytest.mark.parametrize("weighted", [False, True])
def test_fused_compiled_regular_path_agrees_with_the_dense_engine(monkeypatch, weighted):
    """The fused kernel (elimination, bounds, J̄_T, Gram eigen-decomposition) against the
    dense engine pose by pose, with singular and near-singular poses among regular ones
    and constraint rows in wildly different units."""
    _compiled_on(monkeypatch)
    from manipulability.mechanisms.stewart import GoughStewart
    from manipulability.spatial import rotation_about

    rng = np.random.default_rng(8)
    plat = GoughStewart.paper_iv_c()
    from manipulability import _compiled

    n = _compiled.LANES + 6   # a whole block of SIMD lanes and a remainder
    pos = GoughStewart.paper_iv_c_home_position(1.0) + rng.uniform(-0.1, 0.1, size=(n, 3))
    rot = rotation_about(rng.normal(size=(n, 3)), rng.uniform(-0.2, 0.2, size=n))
    system = plat.constrained_jacobians(pos, rot)
    jc, jt = np.array(system.J_C), np.array(system.J_T)
    active = np.flatnonzero(system.active)
    jc[3, :, 10] = 0.0                              # singular
    jc[4, :, 10] *= 1e-9                            # near the threshold
    jc[5] *= 10.0 ** rng.uniform(-6, 6, size=(jc.shape[1], 1))   # rows in other units
    kw = {"active_weight": rng.uniform(0.5, 2, 6), "task_weight": rng.uniform(0.5, 2, 3)} \
        if weighted else {}
    res = mp.analyze(jc, jt, active, structure=system.chains, **kw)
    assert res._engine.regular.sum() >= n - 2
    assert not res._engine.regular[3]
    for i in range(n):
        agree(res, i, mp.analyze(jc[i], jt[i], active, **kw))


@SETTINGS
@given(chain_mechanisms())
def test_random_chain_mechanisms_on_the_fused_compiled_path(mech):
    """Every class of the chain strategy (regular, singular chain or Schur complement,
    near-singular, badly scaled rows) through the fused kernel, against the dense engine."""
    pytest.importorskip("numba")
    import os

    jc, jt, active, rng = mech
    count = 66                # a whole block of SIMD lanes and a remainder
    jcb = np.concatenate([jc[None], jc * (1 + 1e-2 * rng.normal(size=(count - 1, *jc.shape)))])
    jtb = np.broadcast_to(jt, (count, *jt.shape))
    passive = np.setdiff1d(np.arange(jc.shape[1]), active)
    chains = detect_chains(pattern_of(jcb)[:, passive], min_rows=0)
    if chains is None:
        return
    old = os.environ.get("MANIPULABILITY_NUMBA")
    os.environ["MANIPULABILITY_NUMBA"] = "1"
    try:
        for kw in ({}, {"active_weight": rng.uniform(0.5, 2, len(active))}):
            res = mp.analyze(jcb, jtb, active, structure=chains, **kw)
            for i in (0, 1, 37, 63, 64, 65):
                agree(res, i, mp.analyze(jcb[i], jtb[i], active, **kw))
    finally:
        if old is None:
            del os.environ["MANIPULABILITY_NUMBA"]
        else:
            os.environ["MANIPULABILITY_NUMBA"] = old


def test_importing_the_library_does_not_import_numba():
    """numba costs about 0.3 s to import: only a compiled kernel's first use pays it."""
    import subprocess
    import sys

    code = "import sys, manipulability; manipulability.analyze; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


# ------------------------------------------------------- the dense path in chunks
def _fields(res):
    """Everything a batched analysis reports, as arrays (for bit-for-bit comparisons)."""
    out = [res._engine.regular, res.jbar, res.velocity_ellipsoid.lengths,
           res.velocity_ellipsoid.axes]
    out += [np.asarray(getattr(res, name)) for name in COUNTS]
    for dec in res.decisions.values():
        out += [dec.singular_values, dec.scale, dec.tol, dec.rank]
    return out


def _mixed_dense_batch(rng, count, k, n, active):
    """Random dense ``J_C`` (no chain structure), with runs of singular and of
    near-singular ``J_Cp`` so that some chunks fall back to the dense engine entirely,
    others in part, and rows rescaled by large and small factors."""
    jc = rng.normal(size=(count, k, n))
    jt = rng.normal(size=(count, 3, n))
    passive = np.setdiff1d(np.arange(n), active)
    jc[5:10, :, passive[0]] = 0.0                            # a whole chunk of 5 singular
    jc[12, :, passive] = jc[12, :, passive] * 1e-8 * 3       # at the fast path's margin
    jc[13, 1] = jc[13, 0]                                    # J_C of deficient row rank
    jc[17, :, passive[-1]] = jc[17, :, passive[0]]           # singular, in a mixed chunk
    jc[20:24, 2] *= 1e9
    jc[24:27, 0] *= 1e-9
    return jc, jt


@pytest.mark.parametrize("active", [[0, 1, 2], [1, 4, 6]])
@pytest.mark.parametrize("weighted", [False, True])
def test_dense_chunks_give_the_unchunked_results_bit_for_bit(monkeypatch, active, weighted):
    """The dense regular path works chunk by chunk (:data:`DENSE_CHUNK`): any chunk size
    gives the same bits, chunk boundaries inside runs of irregular configurations
    included, and every configuration agrees with the dense engine."""
    rng = np.random.default_rng(11)
    k, n = 5, 8
    jc, jt = _mixed_dense_batch(rng, 29, k, n, active)
    kw = {"active_weight": rng.uniform(0.5, 2.0, 3), "task_weight": rng.uniform(0.5, 2, 3)} \
        if weighted else {}
    results = {}
    for chunk in (1, 5, 7, 10**6):
        monkeypatch.setattr(_an, "DENSE_CHUNK", chunk)
        results[chunk] = mp.analyze(jc, jt, active, structure=None, **kw)
    ref = results[10**6]
    regular = ref._engine.regular
    assert regular[:5].all() and not regular[5:10].any() and not regular[12:14].any()
    assert not regular[17] and regular[20:27].all()
    for chunk, res in results.items():
        for a, b in zip(_fields(res), _fields(ref), strict=True):
            np.testing.assert_array_equal(a, b, err_msg=f"chunk {chunk}")
    res = results[5]
    for i in range(jc.shape[0]):
        agree(res, i, mp.analyze(jc[i], jt[i], active, **kw))


def test_dense_chunks_with_rescaled_rows_keep_every_decision(monkeypatch):
    """Rows rescaled by 1e±9 on the chunked dense path: the same decisions and lengths
    as the unscaled rows, and the fast path keeps the configurations regular."""
    monkeypatch.setattr(_an, "DENSE_CHUNK", 4)
    rng = np.random.default_rng(12)
    jc, jt = rng.normal(size=(10, 4, 7)), rng.normal(size=(10, 3, 7))
    d = np.exp(rng.uniform(-9, 9, size=(10, 4, 1)) * np.log(10))
    base = mp.analyze(jc, jt, [0, 2, 5], structure=None)
    scaled = mp.analyze(d * jc, jt, [0, 2, 5], structure=None)
    assert base._engine.regular.all() and scaled._engine.regular.all()
    for name in COUNTS:
        np.testing.assert_array_equal(getattr(scaled, name), getattr(base, name))
    np.testing.assert_allclose(scaled.velocity_ellipsoid.lengths, base.velocity_ellipsoid.lengths,
                               rtol=1e-9)
    for key in ("J_C", "J_Cp"):
        np.testing.assert_allclose(scaled.decisions[key].singular_values[:, -1],
                                   base.decisions[key].singular_values[:, -1], rtol=1e-9)


def test_dense_regular_solve_in_chunks_is_the_unchunked_solve():
    rng = np.random.default_rng(13)
    jc, jt = rng.normal(size=(9, 6, 9)), rng.normal(size=(9, 2, 9))
    jc[3, :, 4] = 0.0                       # an exactly singular J_Cp: not finite
    active, passive = np.array([0, 1, 2]), np.arange(3, 9)
    lit, up = np.diag([1.0, 2.0, 0.5]), np.array([[1.0, 0.0], [0.3, 2.0]])
    whole = _an._dense_regular(jc, jt, active, passive, lit, up, chunk=100)
    assert not np.isfinite(whole[1][3]) or not np.isfinite(whole[0][3]).all()
    for chunk in (1, 2, 4):
        part = _an._dense_regular(jc, jt, active, passive, lit, up, chunk=chunk)
        for a, b in zip(part, whole, strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("size", [0, 1, 3, 6])
def test_zero_decision_is_decide_rank_on_zeros(size: int) -> None:
    """The regular path's decisions on known-zero singular values
    (:func:`manipulability.analysis._zero_decision`) are ``decide_rank``'s, field by
    field, whatever the scale (negative, zero, infinite, NaN)."""
    from manipulability.linalg import decide_rank

    scale = np.array([1.0, 0.0, -2.0, np.inf, -np.inf, np.nan, 1e-300, 3.5])
    for rtol in (1e-10, 0.0, 0.5):
        with np.errstate(invalid="ignore"):           # 0 · inf, as decide_rank's
            ref = decide_rank("d", np.zeros((scale.size, size)), rtol, scale=scale)
            got = _an._zero_decision("d", scale.size, size, rtol, scale)
        assert got.name == ref.name and got.rtol == ref.rtol
        for f in ("singular_values", "scale", "tol", "rank"):
            a, b = getattr(got, f), getattr(ref, f)
            np.testing.assert_array_equal(a, b)
            assert a.dtype == b.dtype and a.shape == b.shape
            assert not a.flags.writeable and a.flags.c_contiguous
        assert not np.shares_memory(got.scale, scale)


# ------------------------------------------------------- merging the engines' parts
def test_parts_merge_into_batch_order():
    """The records of the engines' parts land in batch order: by slices over long runs
    (a fast path that answered all but a few configurations), by indexing otherwise;
    a value broadcast over every part stays one broadcast value."""
    from manipulability.analysis import _scatter

    rng = np.random.default_rng(2)
    count = 1000
    holes = np.sort(rng.choice(count, 7, replace=False))
    for idx0, idx1 in ((np.setdiff1d(np.arange(count), holes), holes),
                       (np.sort(rng.permutation(count)[:600]), None)):
        idx1 = np.setdiff1d(np.arange(count), idx0) if idx1 is None else idx1
        a0, a1 = rng.normal(size=(len(idx0), 3, 2)), rng.normal(size=(len(idx1), 3, 2))
        out = _scatter([(idx0, a0), (idx1, a1)], count, (10, 100))
        ref = np.empty((count, 3, 2))
        ref[idx0], ref[idx1] = a0, a1
        np.testing.assert_array_equal(out, ref.reshape(10, 100, 3, 2))
        assert not out.flags.writeable
    zeros = [(i, np.broadcast_to(np.zeros((4, 4)), (len(i), 4, 4))) for i in (idx0, idx1)]
    out = _scatter(zeros, count, (count,))
    assert out.shape == (count, 4, 4) and out.strides[0] == 0 and not out.any()
    nan = [(i, np.broadcast_to(np.full(2, np.nan), (len(i), 2))) for i in (idx0, idx1)]
    assert np.isnan(_scatter(nan, count, (count,))).all()
    mixed = [(idx0, np.broadcast_to(np.zeros(2), (len(idx0), 2))),
             (idx1, np.broadcast_to(np.ones(2), (len(idx1), 2)))]
    out = _scatter(mixed, count, (count,))
    assert (out[idx0] == 0).all() and (out[idx1] == 1).all()


def test_a_large_batch_with_a_few_singular_poses_agrees_with_the_dense_engine():
    """Hundreds of regular poses and a few singular ones: the fast path's records and
    the dense engine's, merged, are each configuration's own."""
    from manipulability.mechanisms.stewart import GoughStewart
    from manipulability.spatial import rotation_about

    rng = np.random.default_rng(12)
    plat = GoughStewart.paper_iv_c()
    n = 400
    pos = GoughStewart.paper_iv_c_home_position(1.0) + rng.uniform(-0.1, 0.1, size=(n, 3))
    rot = rotation_about(rng.normal(size=(n, 3)), rng.uniform(-0.2, 0.2, size=n))
    system = plat.constrained_jacobians(pos, rot)
    jc, jt = np.array(system.J_C), np.array(system.J_T)
    active = np.flatnonzero(system.active)
    bad = [17, 18, 250]
    jc[bad, :, 10] = 0.0
    res = mp.analyze(jc, jt, active, structure=system.chains)
    assert not res._engine.regular[bad].any() and res._engine.regular.sum() == n - len(bad)
    for i in (0, 16, 17, 18, 19, 249, 250, 251, n - 1):
        agree(res, i, mp.analyze(jc[i], jt[i], active))


@pytest.mark.parametrize("scale", [1.0, 1e-160, 1e-250])
@pytest.mark.parametrize("compiled", [False, True])
def test_internal_motions_the_task_sees_are_seen_in_any_units(monkeypatch, compiled, scale):
    """The Delta with a task its rods' spin moves (``J_T`` perturbed): unstable, and the
    passive-internal-motion path must not prove otherwise in small units. Before,
    ``‖M̂‖_F`` underflowed to zero below about 1e-155 and the batch reported the pose
    stable with finite lengths."""
    if compiled:
        _compiled_on(monkeypatch)
    else:
        monkeypatch.setenv("MANIPULABILITY_NUMBA", "0")
    delta = models.get("delta")
    rng = np.random.default_rng(0)
    jc = np.asarray(delta.J_C)
    jt = np.asarray(delta.J_T) * (1 + 1e-3 * rng.standard_normal(delta.J_T.shape)) * scale
    one = mp.analyze(jc, jt, delta.active_indices)
    res = mp.analyze(np.stack([jc, jc]), np.stack([jt, jt]), delta.active_indices)
    assert int(one.n_unstable) == 1
    for i in range(2):
        agree(res, i, one, any_units=True)


def test_frobenius_norms_neither_overflow_nor_underflow():
    from manipulability.linalg import frobenius

    rng = np.random.default_rng(1)
    a = rng.normal(size=(5, 3, 4))
    ref = np.linalg.norm(a, axis=(-2, -1))
    scales = np.array([1.0, 1e-200, 1e200, 1e-320, 0.0])
    out = frobenius(a * scales[:, None, None])
    np.testing.assert_allclose(out[:3], ref[:3] * scales[:3], rtol=1e-14)
    np.testing.assert_allclose(out[3], ref[3] * 1e-320, rtol=1e-3)   # subnormal entries
    assert out[4] == 0.0
    assert np.isnan(frobenius(np.full((1, 2, 2), np.nan)))[0]
