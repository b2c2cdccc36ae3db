"""The serial path of the batched analysis (no constraints, every joint active) and
what feeds it: the batched chain kinematics and the Gram eigen-solvers.

References: ``numpy.linalg.eigh`` (LAPACK ``syevd``) for the eigen-solvers; products of
``spatial.exp_twist`` (the product-of-exponentials formula written out, exact for any
screw) for the kinematics walk; the dense reference engine (``structure=None`` on one
configuration) for the analysis, configuration by configuration.
"""

from __future__ import annotations

import numpy as np
import pytest

import manipulability as mp
from manipulability import _compiled
from manipulability import analysis as _an
from manipulability import spatial as sp
from manipulability.chains import SerialChain
from test_chains import random_chain, random_pose
from test_fast_paths import agree

EPS = np.finfo(float).eps


def panda() -> SerialChain:
    """Franka Panda, modified DH (Craig) parameters of the manufacturer, flange tip."""
    a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088]
    d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0]
    alpha = [0.0, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2]
    params = np.column_stack([alpha, a, np.zeros(7), d])
    return SerialChain.from_dh(params, convention="modified",
                               tool=sp.make_transform(np.eye(3), [0.0, 0.0, 0.107]))


def _numba(monkeypatch):
    pytest.importorskip("numba")
    monkeypatch.setenv("MANIPULABILITY_NUMBA", "1")


# ---------------------------------------------------------------- Gram eigen-solvers
def gram_cases(rng: np.random.Generator) -> list[np.ndarray]:
    """Stacks ``g`` (count, m, n) whose Gram matrices have repeated, zero and badly
    scaled eigenvalues, besides random ones."""
    cases = [rng.normal(size=(40, m, n)) for m in range(1, 7) for n in (m, m + 1, 9)]
    cases.append(rng.normal(size=(40, 6, 3)))                 # rank 3: three zeros
    cases.append(np.zeros((5, 4, 7)))                         # the zero matrix
    q, _ = np.linalg.qr(rng.normal(size=(30, 6, 6)))
    for s in ([2.0, 2.0, 2.0, 1.0, 1.0, 0.5], [1.0] * 6, [3.0, 1.0, 1.0, 1e-9, 0.0, 0.0]):
        cases.append(q * np.asarray(s))                       # g = Q diag(s): repeated
    graded = rng.normal(size=(40, 6, 7)) * (10.0 ** (-2.0 * np.arange(6)))[:, None]
    cases += [graded, 1e-150 * rng.normal(size=(20, 6, 7)), 1e150 * rng.normal(size=(20, 6, 7))]
    return cases


def check_eigh(g: np.ndarray, w: np.ndarray, v: np.ndarray, ulps: float = 8.0) -> None:
    """``(w, v)`` is an eigen-decomposition of ``g gᵀ`` as accurate as LAPACK's: the same
    eigenvalues to a few ulps of the largest, descending; orthonormal eigenvectors with
    a residual of a few ulps; the same invariant subspaces where eigenvalues are apart."""
    count, m, _ = g.shape
    gram = g @ np.swapaxes(g, -1, -2)
    wr, vr = np.linalg.eigh(gram)
    wr, vr = wr[:, ::-1], vr[:, :, ::-1]
    norm = np.maximum(np.abs(wr).max(axis=1), np.finfo(float).tiny)
    assert w.shape == (count, m) and v.shape == (count, m, m)
    assert np.all(np.diff(w, axis=1) <= 0)
    np.testing.assert_array_less(np.abs(w - wr).max(axis=1), ulps * m * EPS * norm + 1e-300)
    np.testing.assert_array_less(np.abs(np.swapaxes(v, 1, 2) @ v - np.eye(m)).max(axis=(1, 2)),
                                 ulps * m * EPS)
    resid = np.abs(gram @ v - v * w[:, None, :]).max(axis=(1, 2))
    np.testing.assert_array_less(resid, ulps * m * EPS * norm + 1e-300)
    for i in range(count):                       # subspaces of well separated eigenvalues
        gap = np.abs(wr[i][:, None] - wr[i][None, :]) + np.eye(m) * norm[i]
        lone = np.flatnonzero(gap.min(axis=1) > 1e-3 * norm[i])
        for j in lone:
            assert abs(abs(v[i, :, j] @ vr[i, :, j]) - 1.0) < 1e-10


def test_numpy_gram_eigh_matches_lapack() -> None:
    rng = np.random.default_rng(0)
    for g in gram_cases(rng):
        check_eigh(g, *_an._gram_eigh(g))


def test_batch_last_jacobi_matches_lapack(monkeypatch) -> None:
    """The numpy path's Jacobi solver for m ≤ 3, batch last (strided or contiguous):
    repeated, zero and widely scaled eigenvalues; eigenvalues only; and the LAPACK
    fallback for matrices it has not finished."""
    from manipulability import linalg

    rng = np.random.default_rng(2)
    cases = [g for g in gram_cases(rng) if g.shape[1] <= 3]
    q, _ = np.linalg.qr(rng.normal(size=(30, 3, 3)))
    for s in ([2.0, 2.0, 1.0], [1.0] * 3, [1.0, 1e-9, 0.0], [0.0] * 3):
        cases.append(q * np.asarray(s))
    cases.append(np.concatenate([rng.normal(size=(5000, 3, 6)),
                                 rng.normal(size=(5000, 3, 6)) * 1e-200]))
    for g in cases:
        gl = np.ascontiguousarray(g.transpose(1, 2, 0))
        for layout in (gl, g.transpose(1, 2, 0)):
            w, v = linalg.gram_eigh_batch_last(layout)
            check_eigh(g, w.T, v.transpose(2, 0, 1))
            w2, none = linalg.gram_eigh_batch_last(layout, vectors=False)
            assert none is None
            norm = np.maximum(np.abs(w).max(axis=0), np.finfo(float).tiny)
            np.testing.assert_array_less(np.abs(w2 - w).max(axis=0), 8 * 3 * EPS * norm)
    monkeypatch.setattr(linalg, "_EIG_SWEEPS", 1)       # none converges: all by LAPACK
    g = rng.normal(size=(50, 3, 5))
    w, v = linalg.gram_eigh_batch_last(g.transpose(1, 2, 0))
    check_eigh(g, w.T, v.transpose(2, 0, 1))


def test_compiled_gram_eigh_matches_lapack(monkeypatch) -> None:
    """The compiled Jacobi kernel: repeated and zero eigenvalues, the zero matrix,
    graded rows and entries near the overflow and underflow limits."""
    _numba(monkeypatch)
    rng = np.random.default_rng(1)
    for g in gram_cases(rng):
        w, v = _compiled.gram_eigh(g)
        check_eigh(g, w, v)
        np.testing.assert_array_equal(w, _an._gram_eigh(g)[0])   # the same dispatch
    w, v = _compiled.gram_eigh(np.zeros((0, 6, 7)))
    assert w.shape == (0, 6) and v.shape == (0, 6, 6)
    with pytest.raises(ValueError, match="m ≤ 6"):
        _compiled.gram_eigh(np.zeros((3, 7, 8)))


def test_compiled_gram_eigh_scales_exactly_by_powers_of_two(monkeypatch) -> None:
    """Each matrix is scaled by a power of two and its eigenvalues scaled back: ``2^k g``
    has exactly ``4^k`` times the eigenvalues of ``g`` (one rounding, into the subnormal
    range too), and beyond the range of the floats infinity and zero as ``ldexp``."""
    _numba(monkeypatch)
    rng = np.random.default_rng(11)
    g = rng.normal(size=(21, 6, 7))                 # two blocks of 8 and a remainder
    g[:, 5] = 0.0                                   # an exactly zero eigenvalue
    w, v = _compiled.gram_eigh(g)
    for k in (-530, -300, 7, 400):
        wk, vk = _compiled.gram_eigh(np.ldexp(g, k))
        np.testing.assert_array_equal(wk, np.ldexp(w, 2 * k))
        np.testing.assert_array_equal(vk, v)
    for k, top in ((1000, np.inf), (-1000, 0.0)):
        wk, _ = _compiled.gram_eigh(np.ldexp(g, k))
        np.testing.assert_array_equal(wk[:, :5], top)
        np.testing.assert_array_equal(wk[:, 5], 0.0)


def test_compiled_motion_side_equals_numpy(monkeypatch) -> None:
    """The compiled steps of the motion side (singular values from the Gram eigenvalues,
    the test for the SVD fallback, the decision and the lengths) give numpy's arrays bit
    for bit: NaN, negative and signed-zero eigenvalues, ``rtol = 0``, fallbacks."""
    pytest.importorskip("numba")
    rng = np.random.default_rng(12)
    g = rng.normal(size=(100, 6, 7))
    g[:10, 5] = g[:10, 4] * (1 + 1e-9)             # ill-conditioned: the SVD fallback
    g[10:20, 5] = 0.0
    g[20:30] *= 1e-3

    def lapack_left_svd(x):
        u, s, _ = np.linalg.svd(x, full_matrices=False)
        return s, u

    monkeypatch.setattr(_an, "_left_svd", lapack_left_svd)   # one fallback for both
    for rtol in (1e-9, 0.0, 1e-3):
        out = []
        for flag in ("0", "1"):
            monkeypatch.setenv("MANIPULABILITY_NUMBA", flag)
            w, v = np.linalg.eigh(g @ np.swapaxes(g, 1, 2))
            w, v = np.ascontiguousarray(w[:, ::-1]), np.ascontiguousarray(v[:, :, ::-1])
            w[40, 0], w[41, -1], w[42, -1] = np.nan, -0.0, -1e-20
            scale = np.sqrt(np.maximum(w[:, 0], 0.0))
            d_u = mp.linalg.decide_rank("d_u", np.zeros((100, 0)), rtol, scale=scale)
            out.append(_an._regular_motion(g, d_u, rtol, scale, (w, v)))
        a, b = out
        for x, y in ((a.lengths, b.lengths), (a.axes_s, b.axes_s)):
            np.testing.assert_array_equal(x, y)
            np.testing.assert_array_equal(np.signbit(x), np.signbit(y))
        for name in ("singular_values", "scale", "tol", "rank"):
            x, y = getattr(a.d_m, name), getattr(b.d_m, name)
            np.testing.assert_array_equal(x, y)
            assert x.dtype == y.dtype


def test_compiled_left_svd_matches_lapack(monkeypatch) -> None:
    """The SVD fallback of the compiled path (one-sided Jacobi) against LAPACK: singular
    values to a few ulps of the largest, orthonormal left vectors, the same singular
    subspaces where the values are apart — also for nearly dependent rows, where the
    Gram matrix would square the condition number."""
    _numba(monkeypatch)
    rng = np.random.default_rng(8)
    near = rng.normal(size=(40, 6, 7))
    near[:, 5] = near[:, 4] + 1e-7 * rng.normal(size=(40, 7))
    for g in [*(c for c in gram_cases(rng) if c.shape[1] <= c.shape[2]), near]:
        s, u = _compiled.left_svd(g)
        ur, sr, _ = np.linalg.svd(g, full_matrices=False)
        count, m, _ = g.shape
        top = np.maximum(sr[:, :1], np.finfo(float).tiny)
        np.testing.assert_array_less(np.abs(s - sr) / top, 8 * m * EPS + 1e-300)
        assert np.all(np.diff(s, axis=1) <= 0)
        np.testing.assert_array_less(np.abs(np.swapaxes(u, 1, 2) @ u - np.eye(m)), 8 * m * EPS)
        # g = U diag(s) Wᵀ with orthonormal W: the rows of Uᵀ g are orthogonal, norms s
        rows = np.swapaxes(u, 1, 2) @ (g / top[:, :, None])
        gram = rows @ np.swapaxes(rows, 1, 2)
        off = np.abs(gram - np.einsum("nii->ni", gram)[:, :, None] * np.eye(m))
        np.testing.assert_array_less(off.max(axis=(1, 2)), 16 * m * EPS)
        for i in range(count):
            gap = np.abs(sr[i][:, None] - sr[i][None, :]) + np.eye(m) * top[i, 0]
            for j in np.flatnonzero(gap.min(axis=1) > 1e-3 * top[i, 0]):
                assert abs(abs(u[i, :, j] @ ur[i, :, j]) - 1.0) < 1e-10


# ------------------------------------------------------------------- chain kinematics
def reference_poe(screws: np.ndarray, home: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, ...]:
    """Forward kinematics and space Jacobian from ``exp_twist`` products, one pose."""
    pose = np.eye(4)
    cols = []
    for s, qi in zip(screws, q, strict=True):
        cols.append(sp.adjoint(pose) @ s)
        pose = pose @ sp.exp_twist(s, qi)
    return pose @ home, np.stack(cols, axis=1)


def test_walk_equals_the_product_of_exponentials_for_screws_off_unit() -> None:
    """Screws within the model's tolerance of unit length and zero pitch: the walk
    follows the exact exponential of each screw, as the formula does."""
    rng = np.random.default_rng(2)
    screws = []
    for t in ("revolute", "prismatic", "revolute", "revolute", "prismatic", "revolute"):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        if t == "revolute":
            v = np.cross(rng.normal(size=3), u)
            w = u * (1.0 + 5e-10)
            screws.append(np.concatenate([w, v + 5e-10 * u]))
        else:
            screws.append(np.concatenate([np.zeros(3), u * (1.0 - 5e-10)]))
    screws = np.array(screws)
    home = random_pose(rng)
    chain = SerialChain.from_screws(screws, home)
    q = rng.uniform(-3, 3, size=(20, 6))
    fw, sj = chain.forward(q), chain.space_jacobian(q)
    for i in range(20):
        f_ref, j_ref = reference_poe(screws, home, q[i])
        np.testing.assert_allclose(fw[i], f_ref, atol=1e-14)
        np.testing.assert_allclose(sj[i], j_ref, atol=1e-14)


@pytest.mark.parametrize("kind", ["standard", "modified", "screws"])
def test_compiled_jacobians_equal_the_numpy_walk(monkeypatch, kind: str) -> None:
    rng = np.random.default_rng(3)
    chain = random_chain(rng, kind)
    q = rng.uniform(-3, 3, size=(70, chain.n))
    pts = rng.normal(size=(70, 3))

    def every() -> list[np.ndarray]:
        out = [chain.jacobian(q), chain.jacobian(q, point=pts, frame="tip"),
               chain.space_jacobian(q), chain.system(q, components=("vx", "wz")).J_T]
        out += [chain.link_jacobian(q, i, frame=f) for i in range(chain.n + 1)
                for f in ("world", "link")]
        return out

    ref = every()
    _numba(monkeypatch)
    for a, b in zip(ref, every(), strict=True):
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-13)


def test_system_validates_once_and_shares_nothing_with_the_caller() -> None:
    chain = panda()
    q = np.random.default_rng(4).uniform(-2, 2, size=(6, 7))
    system = chain.system(q)
    assert q.flags.writeable                       # the caller's array is untouched
    assert not np.shares_memory(system.q, q)
    assert not system.J_T.flags.writeable and not system.q.flags.writeable
    np.testing.assert_array_equal(system.J_T, chain.jacobian(q))
    assert system.task_labels == ("wx", "wy", "wz", "vx", "vy", "vz")
    assert chain.system(q, components="vz").task_labels == ("vz",)
    res = system.analyze()
    assert np.shares_memory(res.J_T, system.J_T)   # the system's matrices, not a copy
    with pytest.raises(mp.InputError, match="unknown frame"):
        chain.system(q, frame="base")


# ---------------------------------------------------------------------- the analysis
def panda_batch(rng: np.random.Generator, count: int) -> np.ndarray:
    """Random Panda configurations and singular or nearly singular ones among them:
    the stretched arm (q = 0, singular) and configurations at 1e-11, 1e-7 and 1e-4
    from it (below, just above and well above the rank threshold)."""
    q = rng.uniform(-2.8, 2.8, size=(count, 7))
    q[0] = 0.0
    for i, scale in enumerate((1e-11, 1e-7, 1e-4), start=1):
        q[i] = scale * rng.uniform(-1, 1, size=7)
    return q


@pytest.mark.parametrize("compiled", [False, True])
def test_panda_batch_agrees_with_the_dense_engine(monkeypatch, compiled: bool) -> None:
    if compiled:
        _numba(monkeypatch)
    rng = np.random.default_rng(5)
    chain = panda()
    q = panda_batch(rng, 120)
    system = chain.system(q)
    res = system.analyze()
    assert res._engine.regular.all()
    s = np.linalg.svd(np.asarray(system.J_T), compute_uv=False)
    assert np.sum(s[:, 0] > 300 * s[:, -1]) >= 3       # the SVD fallback is exercised
    assert res.is_singular[0] and res.is_singular[1] and not res.is_singular[3]
    for i in range(q.shape[0]):
        agree(res, i, mp.analyze(system.J_C[i], system.J_T[i], np.arange(7), structure=None))


@pytest.mark.parametrize("compiled", [False, True])
def test_aligned_axes_and_random_chains_agree_with_the_dense_engine(monkeypatch,
                                                                   compiled: bool) -> None:
    """Configurations at and near the Panda's singularity of aligned axes (q₂ = q₄ = 0:
    joints 1, 3 and 5 on one line), at distances across the rank threshold, and random
    chains with prismatic joints: the serial path against the dense engine, in batches
    that are not whole blocks of the compiled kernel."""
    if compiled:
        _numba(monkeypatch)
    rng = np.random.default_rng(13)
    q = rng.uniform(-2.8, 2.8, size=(40, 7))
    q[:, 1] = 0.0
    q[:, 3] = 0.0
    for i, d in enumerate((0.0, 1e-13, 1e-11, 1e-9, 1e-7, 1e-5, 1e-3, 1e-1)):
        q[5 * i:5 * i + 5, [1, 3]] += d * rng.uniform(-1, 1, size=(5, 2))
    chain = panda()
    system = chain.system(q)
    res = system.analyze()
    assert res.is_singular[:5].all() and not res.is_singular[-5:].any()
    for i in range(q.shape[0]):
        agree(res, i, mp.analyze(system.J_C[i], system.J_T[i], np.arange(7), structure=None))
    for kind in ("standard", "screws"):
        chain = random_chain(rng, kind)
        system = chain.system(rng.uniform(-2, 2, size=(19, 7)))
        res = system.analyze()
        for i in range(19):
            agree(res, i, mp.analyze(system.J_C[i], system.J_T[i], np.arange(7),
                                     structure=None))


@pytest.mark.parametrize("case", ["weights", "permuted", "components", "short chain"])
def test_serial_variants_agree_with_the_dense_engine(monkeypatch, case: str) -> None:
    """Weights, actives in another order, fewer task components, more components than
    joints (no Gram matrix): the serial path against the dense engine, on both paths."""
    rng = np.random.default_rng(6)
    chain = panda()
    q = panda_batch(rng, 30)
    jt = np.asarray(chain.jacobian(q))
    active: np.ndarray = np.arange(7)
    kw: dict[str, object] = {}
    if case == "weights":
        kw = {"active_weight": rng.uniform(0.2, 3.0, 7), "task_weight": rng.uniform(0.5, 2.0, 6)}
    elif case == "permuted":
        active = rng.permutation(7)
    elif case == "components":
        jt = jt[:, 3:]
    else:
        jt, active = jt[..., :3], np.arange(3)
    jc = np.zeros((*jt.shape[:-2], 0, jt.shape[-1]))
    results = []
    for compiled in (False, True):
        if compiled:
            _numba(monkeypatch)
        res = mp.analyze(jc, jt, active, **kw)
        assert res._engine.regular.all()
        for i in range(q.shape[0]):
            agree(res, i, mp.analyze(jc[i], jt[i], active, **kw))
        results.append(res)
    np.testing.assert_allclose(results[1].velocity_ellipsoid.lengths,
                               results[0].velocity_ellipsoid.lengths, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("batch", [(), (1,), (3, 2)])
def test_serial_batch_shapes_match_per_configuration(batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(7)
    chain = panda()
    q = rng.uniform(-2, 2, size=(*batch, 7))
    res = chain.system(q).analyze()
    assert res.velocity_ellipsoid.lengths.shape == (*batch, 6)
    assert res.is_singular.shape == batch
    for idx in np.ndindex(*batch):
        one = chain.system(q[idx]).analyze()
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths[idx],
                                   one.velocity_ellipsoid.lengths, rtol=1e-12)
        assert res.is_singular[idx] == one.is_singular
