"""Workspace and design sweeps: batched, chunked, resumable, on Dask; synthesis."""

from __future__ import annotations

import itertools
import os

import numpy as np
import pytest

import manipulability as mp
from manipulability import sweep
from manipulability.mechanisms.stewart import GoughStewart

GS = GoughStewart.paper_iv_c()
HOME = GoughStewart.paper_iv_c_home_position(1.0)


def builder(points):
    return GS.constrained_jacobians(points, np.eye(3))


def workspace(n=40, seed=0):
    return HOME + np.random.default_rng(seed).uniform(-0.2, 0.2, size=(n, 3))


def test_sweep_matches_per_point_analysis_across_chunk_boundaries():
    pts = workspace(37)
    res = sweep.evaluate(builder, pts, indices=("measure", "min_length", "is_singular"), chunk=8)
    assert res.computed_chunks == 5 and res.loaded_chunks == 0
    assert not res.failed.any()
    for i in (0, 7, 8, 36):   # first, chunk edges, last
        one = builder(pts[i]).analyze()    # reference: the analysis of that pose alone
        assert res["measure"][i] == pytest.approx(float(one.velocity_ellipsoid.measure), rel=1e-10)
        assert res["min_length"][i] == pytest.approx(float(one.velocity_ellipsoid.min_length),
                                                     rel=1e-10)
    # every axis of a six-leg platform is at least 1/√6 (docs/platforms.md)
    assert np.all(res["min_length"] >= 1 / np.sqrt(6) - 1e-12)


def test_interrupted_sweep_resumes_without_losing_finished_chunks(tmp_path):
    pts = workspace(30)
    full = sweep.evaluate(builder, pts, chunk=7)
    calls = {"n": 0}

    def flaky(points):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt   # the user presses Ctrl-C during chunk 3
        return builder(points)

    with pytest.raises(KeyboardInterrupt):
        sweep.evaluate(flaky, pts, chunk=7, store=tmp_path, tag="paper-iv-c")
    assert sorted(p.name for p in tmp_path.glob("chunk-*.npz")) == ["chunk-000000.npz",
                                                                   "chunk-000001.npz"]
    assert not list(tmp_path.glob("*.tmp*"))          # no half-written file
    again = sweep.evaluate(builder, pts, chunk=7, store=tmp_path, tag="paper-iv-c")
    assert again.loaded_chunks == 2 and again.computed_chunks == 3
    for name in full.values:
        np.testing.assert_array_equal(again[name], full[name])
    third = sweep.evaluate(builder, pts, chunk=7, store=tmp_path, tag="paper-iv-c")
    assert third.loaded_chunks == 5 and third.computed_chunks == 0


def test_a_store_of_another_sweep_is_refused(tmp_path):
    sweep.evaluate(builder, workspace(10), chunk=5, store=tmp_path, tag="a")
    with pytest.raises(mp.InputError, match="holds a different sweep"):
        sweep.evaluate(builder, workspace(10, seed=1), chunk=5, store=tmp_path, tag="a")
    with pytest.raises(mp.InputError, match="holds a different sweep"):
        sweep.evaluate(builder, workspace(10), chunk=5, store=tmp_path, tag="b")


def test_failing_points_are_marked_not_fatal():
    pts = workspace(6)
    # put leg 1's platform anchor exactly on its base anchor: leg length zero there
    pts[4] = np.asarray(GS.base_anchors)[0] - np.asarray(GS.platform_anchors)[0]
    res = sweep.evaluate(builder, pts, chunk=6)
    assert res.failed.tolist() == [False, False, False, False, True, False]
    assert np.isnan(res["measure"][4]) and np.all(np.isfinite(np.delete(res["measure"], 4)))
    assert "length" in res.errors[4]
    i, v = res.best("measure")
    assert i != 4 and v == pytest.approx(np.nanmax(res["measure"]))


def test_dask_scheduler_gives_the_sync_values():
    pytest.importorskip("dask")
    pts = workspace(25)
    a = sweep.evaluate(builder, pts, chunk=6)
    b = sweep.evaluate(builder, pts, chunk=6, scheduler="dask")
    for name in a.values:
        np.testing.assert_array_equal(a[name], b[name])


class _CountingClient:
    """A distributed Client that counts its tasks and the most of them not yet done."""

    def __init__(self, client):
        self._client, self.live, self.submitted, self.peak = client, [], 0, 0

    def __getattr__(self, name):
        return getattr(self._client, name)

    def submit(self, *args, **kwargs):
        self.live = [f for f in self.live if not f.done()]
        fut = self._client.submit(*args, **kwargs)
        self.live.append(fut)
        self.submitted += 1
        self.peak = max(self.peak, len(self.live))
        return fut


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        yield client


def test_dask_tasks_hold_several_chunks_a_few_in_flight_bit_identical(dask_client,
                                                                       monkeypatch):
    pts = workspace(400, seed=3)
    ref = sweep.evaluate(builder, pts, chunk=4)                  # 100 chunks of 4 points
    monkeypatch.setattr(sweep, "TASK_SECONDS", 10.0)             # tasks as long as allowed
    counting = _CountingClient(dask_client)
    done = []
    res = sweep.evaluate(builder, pts, chunk=4, scheduler="dask", client=counting,
                         progress=lambda i, n: done.append((i, n)))
    for name in ref.values:
        np.testing.assert_array_equal(res[name], ref[name])
    assert res.computed_chunks == 100
    # the first task per worker thread measures one chunk; the later ones group chunks,
    # the tail shrinking, so there are far fewer tasks than chunks ...
    assert 4 < counting.submitted < 40
    # ... and never more than two per worker thread in flight
    assert counting.peak <= 2 * 2
    assert done[-1] == (100, 100) and all(a[0] < b[0] for a, b in itertools.pairwise(done))


def test_dask_task_size_follows_the_measured_time_and_the_bounds(monkeypatch):
    pytest.importorskip("dask")
    run = sweep._DaskRun(builder, workspace(10), list(range(0, 10_000 * 8, 8)), 8,
                         ("measure",), {}, lambda s: None, None)
    run.workers = 2
    assert run.size() == 1                                       # nothing measured yet
    run._record(10, 0.01)                                        # 1 ms per chunk
    assert run.size() == int(sweep.TASK_SECONDS / 1e-3)
    monkeypatch.setattr(sweep, "TASK_POINTS", 80)
    assert run.size() == 10                                      # bounded by memory
    for _ in range(len(run.queue) - 9):
        run.queue.pop()
    assert run.size() == 3                                       # 9 left: ceil(9 / 4)


def test_dask_store_resumes_and_loads_what_the_workers_wrote(dask_client, tmp_path):
    pts = workspace(60, seed=4)
    ref = sweep.evaluate(builder, pts, chunk=5)
    first = sweep.evaluate(builder, pts, chunk=5, store=tmp_path, tag="gs", scheduler="dask",
                           client=dask_client)
    assert first.computed_chunks == 12
    for i in (0, 5, 11):
        (tmp_path / f"chunk-{i:06d}.npz").unlink()
    again = sweep.evaluate(builder, pts, chunk=5, store=tmp_path, tag="gs", scheduler="dask",
                           client=dask_client)
    assert again.loaded_chunks == 9 and again.computed_chunks == 3
    synced = sweep.evaluate(builder, pts, chunk=5, store=tmp_path, tag="gs")
    assert synced.loaded_chunks == 12
    for res in (first, again, synced):
        for name in ref.values:
            np.testing.assert_array_equal(res[name], ref[name])


def test_dask_task_error_is_raised_and_the_rest_cancelled(dask_client):
    def bad(points):
        return np.zeros((len(points), 2, 3)), np.zeros((len(points), 1, 3)), [0, 1, 2, 3]

    with pytest.raises(mp.InputError):
        sweep.evaluate(bad, workspace(40), chunk=4, scheduler="dask", client=dask_client)


def test_local_cluster_workers_are_processes_of_one_thread_with_glibc_malloc():
    distributed = pytest.importorskip("distributed")
    with sweep.local_cluster(1) as cluster, distributed.Client(cluster) as client:
        env = client.run(lambda: (os.environ.get("MALLOC_TRIM_THRESHOLD_"),
                                  os.environ.get("OPENBLAS_NUM_THREADS"), os.getpid()))
        assert list(client.nthreads().values()) == [1]
    [(trim, blas, pid)] = env.values()
    assert trim is None and blas == "1" and pid != os.getpid()
    with pytest.raises(mp.InputError, match="n_workers must be a positive integer; got 0"):
        sweep.local_cluster(0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"indices": ("volume!",)}, "unknown index 'volume!'; expected one of: measure"),
        ({"chunk": 0}, "chunk must be a positive integer; got 0"),
        ({"scheduler": "ray"}, "unknown scheduler 'ray'; expected one of: sync, dask"),
    ],
)
def test_bad_sweep_arguments(kwargs, message):
    with pytest.raises(mp.InputError, match=message):
        sweep.evaluate(builder, workspace(3), **kwargs)


def test_bad_points_and_builders():
    with pytest.raises(mp.InputError, match=r"points must have shape \(N, d\); got shape \(3,\)"):
        sweep.evaluate(builder, [1.0, 2.0, 3.0])
    with pytest.raises(mp.InputError, match="the builder must return J_C"):
        sweep.evaluate(lambda p: (np.zeros((1, 2, 3)), np.zeros((1, 1, 3)), [0]), workspace(4))


def test_synthesis_beats_every_design_of_a_brute_force_grid():
    """Kinematic synthesis: the platform radius of a symmetric 6-6 platform that
    maximises the worst isotropy over a small workspace. Reference: a brute-force
    scan of the same objective on a fine grid of radii."""
    ws = np.array([[0.0, 0.0, 1.0], [0.15, 0.0, 1.0], [0.0, 0.15, 1.1], [-0.1, -0.1, 0.9]])

    def design(params):
        plat = GoughStewart.symmetric_6_6(base_radius=1.0, platform_radius=float(params[0]),
                                          base_half_angle=np.deg2rad(20.0),
                                          platform_half_angle=np.deg2rad(10.0))
        return lambda p: plat.constrained_jacobians(p, np.eye(3))

    params, score, _ = sweep.synthesize(design, [(0.2, 1.2)], ws, index="isotropy", maxiter=15,
                                        popsize=8, seed=1)
    grid = np.linspace(0.2, 1.2, 41)
    scan = [float(np.min(sweep.evaluate(design([r]), ws, indices=("isotropy",))["isotropy"]))
            for r in grid]
    # this family has an interior optimum (the scan peaks inside the bounds)
    assert 0 < int(np.argmax(scan)) < len(grid) - 1
    assert 0.25 < params[0] < 1.15
    assert score >= max(scan) - 1e-6
    # the reported score is the objective at the reported design
    direct = sweep.evaluate(design(params), ws, indices=("isotropy",))["isotropy"]
    assert score == pytest.approx(float(np.min(direct)), rel=1e-12)


def test_a_mistake_in_the_analysis_settings_is_raised_not_recorded_as_failures():
    with pytest.raises(mp.InputError, match=r"rtol must be a finite number in \[0, 1\); got -1"):
        sweep.evaluate(builder, workspace(4), analyze_kwargs={"rtol": -1.0})


def test_non_finite_jacobians_are_failed_points():
    def half_nan(points):
        jac = builder(points)
        jc = np.array(jac.J_C)
        jc[points[:, 0] > HOME[0]] = np.nan      # the builder breaks on one side
        return jc, jac.J_T, jac.active

    pts = workspace(12)
    res = sweep.evaluate(half_nan, pts, chunk=5)
    bad = pts[:, 0] > HOME[0]
    assert res.failed.tolist() == bad.tolist()
    assert all(res.errors[i] == "the builder returned non-finite Jacobians" for i in np.flatnonzero(bad))


def test_store_fingerprint_sees_exact_weight_values(tmp_path):
    pts = workspace(6)
    sweep.evaluate(builder, pts, store=tmp_path, analyze_kwargs={"task_weight": np.diag([1.0, 1, 1])})
    with pytest.raises(mp.InputError, match="holds a different sweep"):
        sweep.evaluate(builder, pts, store=tmp_path,
                       analyze_kwargs={"task_weight": np.diag([1.000000001, 1, 1])})


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (([(0.3, 0.7)], HOME), r"workspace must have shape \(N, d\) with N >= 1; got shape \(3,\)"),
        (([(0.0, 1.0, 2.0)], HOME[None]), r"bounds\[0\] must be a pair \(low, high\) of numbers"),
        (([(0.0, "a")], HOME[None]), r"bounds\[0\] must be a pair \(low, high\) of numbers"),
        (([(1.0, 0.0)], HOME[None]), r"bounds\[0\] must be \(low, high\) with low < high"),
    ],
)
def test_bad_synthesis_arguments(args, message):
    def design(params):
        return builder

    with pytest.raises(mp.InputError, match=message):
        sweep.synthesize(design, *args, maxiter=1, popsize=2)


def test_rank_margin_index_is_the_closest_decision_of_each_point() -> None:
    gs = GoughStewart.paper_iv_c()
    home = GoughStewart.paper_iv_c_home_position(1.0)
    pts = home + np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, -1.0]])
    res = sweep.evaluate(lambda p: gs.constrained_jacobians(p, np.eye(3)), pts,
                         indices=("is_singular", "rank_margin"))
    for i, p in enumerate(pts):
        jac = gs.constrained_jacobians(p, np.eye(3))
        a = mp.analyze(jac.J_C, jac.J_T, jac.active)
        expected = min(float(d.margin) for d in a.decisions.values())
        # a batched fast path proves its decisions with bounds: its margin is a lower
        # bound of the dense engine's (and at least 100); the dense engine's is exact
        assert res["rank_margin"][i] <= expected * (1 + 1e-12)
        if a.is_singular:
            assert res["rank_margin"][i] == pytest.approx(expected)
    assert res["is_singular"][2] == 1          # the flat platform in the base plane
    assert np.all(res["rank_margin"] >= 1.0)
    with pytest.raises(mp.InputError, match="smaller-is-better or discrete"):
        sweep.synthesize(lambda d: None, [(0.0, 1.0)], np.zeros((1, 1)),
                         index="rank_margin")


# ------------------------------------------------------------- mechanisms directly
def test_builtin_model_swept_over_active_values_matches_single_assemblies():
    b = sweep.mechanism_builder("five-bar")
    mech = b.mechanism
    rng = np.random.default_rng(5)
    pts = np.asarray(mech.assemble(b.q0).q)[[0, 2]] + rng.uniform(-0.2, 0.2, size=(12, 2))
    res = sweep.evaluate(b, pts, indices=("isotropy", "measure"), chunk=5)
    assert not res.failed.any()
    for i, p in enumerate(pts):
        one = mech.assemble(b.q0, active_values=p).q
        single = mech.analyze(one)
        np.testing.assert_allclose(res["isotropy"][i], single.velocity_ellipsoid.isotropy,
                                   rtol=1e-9)
        np.testing.assert_allclose(res["measure"][i], single.velocity_ellipsoid.measure,
                                   rtol=1e-9)


def test_unreachable_points_are_results_not_errors():
    b = sweep.mechanism_builder("five-bar", over="task")
    pts = np.array([[0.2, 1.3], [0.0, 5.0], [-0.1, 1.2]])     # (0, 5) is out of reach
    res = sweep.evaluate(b, pts, indices=("isotropy",), chunk=3)
    assert res.failed.tolist() == [False, True, False]
    assert "unreachable" in res.errors[1] and "closure residual" in res.errors[1]
    assert np.isnan(res["isotropy"][1]) and np.all(np.isfinite(res["isotropy"][[0, 2]]))


def test_model_file_and_mechanism_sources_agree(tmp_path):
    from manipulability import models

    path = models.model_file("gough-stewart-6-6")
    by_name = sweep.mechanism_builder("gough-stewart-6-6", over="task")
    by_file = sweep.mechanism_builder(path, over="task", q0=by_name.q0)
    by_mech = sweep.mechanism_builder(by_name.mechanism, over="task", q0=by_name.q0)
    centre = np.asarray(by_name.mechanism.task_pose(by_name.q0)[0])
    pts = centre + np.random.default_rng(1).uniform(-0.1, 0.1, size=(6, 3))
    vals = [sweep.evaluate(b, pts, indices=("min_length",))["min_length"]
            for b in (by_name, by_file, by_mech)]
    np.testing.assert_allclose(vals[1], vals[0], rtol=1e-9)
    np.testing.assert_allclose(vals[2], vals[0], rtol=1e-9)


def test_over_q_and_bad_sources():
    import pickle

    b = sweep.mechanism_builder("five-bar", over="q")
    q = np.stack([b.q0, b.q0 + 0.3])          # the second is not assembled
    res = sweep.evaluate(b, q, indices=("measure",))
    assert res.failed.tolist() == [False, True]
    assert pickle.loads(pickle.dumps(b)).dim == 4      # shippable to Dask workers
    with pytest.raises(mp.InputError, match="dedicated formulation"):
        sweep.mechanism_builder("gough-stewart-paper-case1")
    with pytest.raises(mp.InputError, match="over"):
        sweep.mechanism_builder("five-bar", over="joints")
    with pytest.raises(mp.InputError, match="2 active coordinates"):
        sweep.evaluate(sweep.mechanism_builder("five-bar"), np.zeros((3, 3)))


def test_a_sweep_of_a_block_form_builder_never_forms_j_c():
    """A builder that returns a System with its blocks is analysed on them (J_C is
    never scattered), with the same values as the same matrices given densely."""
    from manipulability.mechanisms.stewart import GoughStewart
    from manipulability.spatial import rotation_about

    plat = GoughStewart.paper_iv_c()
    home = GoughStewart.paper_iv_c_home_position(1.0)
    built = []

    def build(p):
        ang = np.linalg.norm(p[:, 3:], axis=1)
        axis = np.where(ang[:, None] > 0, p[:, 3:], [[1.0, 0, 0]])
        s = plat.constrained_jacobians(home + p[:, :3], rotation_about(axis, ang))
        built.append(s)
        return s

    def dense(p):
        s = build(p)
        return np.array(s.J_C), s.J_T, s.active

    rng = np.random.default_rng(4)
    pts = np.concatenate([rng.uniform(-0.1, 0.1, (300, 3)), rng.uniform(-0.2, 0.2, (300, 3))], 1)
    res = sweep.evaluate(build, pts, indices=("isotropy", "is_singular", "measure", "rank_margin"),
                         chunk=128)
    assert built and not any(s._dense_built for s in built)
    ref = sweep.evaluate(dense, pts, indices=("isotropy", "is_singular", "measure", "rank_margin"),
                         chunk=128)
    for name in ("isotropy", "is_singular", "measure", "rank_margin"):
        np.testing.assert_array_equal(res[name], ref[name])
