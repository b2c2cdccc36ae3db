"""Benchmark cases of the analysis engines against baselines timed in the same run.

Imported by ``benchmarks/run.py`` (``--targets`` prints the table of the targets of
the speed issue; ``--quick`` runs every case on a few configurations and checks that
the fast paths agree with the dense reference engine, not the timings). Every number
is a ratio against a baseline timed in the same process on the same data, or an
absolute time per configuration stated with the machine's load before and after.
Each timing is the median of ``repeat`` runs, the cases interleaved. The Dask row
times both of its sides in one fresh child process (BLAS / OpenMP pools of one thread)
and says how many cores the work got and how many other processes took meanwhile.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import manipulability as mp
from manipulability.chains import SerialChain
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.spatial import rotation_about

PANDA_URDF = """<robot name="panda">
  <link name="panda_link0"/><link name="panda_link1"/><link name="panda_link2"/>
  <link name="panda_link3"/><link name="panda_link4"/><link name="panda_link5"/>
  <link name="panda_link6"/><link name="panda_link7"/><link name="panda_link8"/>
  {joints}
  <joint name="panda_joint8" type="fixed"><parent link="panda_link7"/>
    <child link="panda_link8"/><origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
</robot>"""
_PANDA_ORIGINS = [("0 0 0.333", "0 0 0"), ("0 0 0", "-1.5707963267948966 0 0"),
                  ("0 -0.316 0", "1.5707963267948966 0 0"), ("0.0825 0 0", "1.5707963267948966 0 0"),
                  ("-0.0825 0.384 0", "-1.5707963267948966 0 0"), ("0 0 0", "1.5707963267948966 0 0"),
                  ("0.088 0 0", "1.5707963267948966 0 0")]


def panda_urdf() -> str:
    """Franka Panda kinematics (franka_description joint origins), no geometry."""
    joints = "".join(
        f'<joint name="panda_joint{i + 1}" type="revolute"><parent link="panda_link{i}"/>'
        f'<child link="panda_link{i + 1}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
        f'<axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>'
        for i, (xyz, rpy) in enumerate(_PANDA_ORIGINS))
    return PANDA_URDF.format(joints=joints)


def _load() -> tuple[float, float]:
    one, five, _ = os.getloadavg()
    return one, five


def _median(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


@dataclass
class Row:
    target: str
    measured: str
    goal: str
    met: bool | None          # None: not measured (baseline missing, path not built)
    note: str = ""


# ---------------------------------------------------------------- workloads
def stewart_poses(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    home = GoughStewart.paper_iv_c_home_position(1.0)
    pos = home + rng.uniform(-0.1, 0.1, size=(n, 3))
    rot = rotation_about(rng.normal(size=(n, 3)), rng.uniform(-0.2, 0.2, size=n))
    return pos, rot


def naive_loop(jc: np.ndarray, jt: np.ndarray, active: np.ndarray) -> list[np.ndarray]:
    """Written from the paper: J_Cp⁺ by pinv, eq. (24), SVD — per pose."""
    passive = np.setdiff1d(np.arange(jc.shape[-1]), active)
    out = []
    for c, t in zip(jc, jt, strict=True):
        jbar = t[:, active] - t[:, passive] @ np.linalg.pinv(c[:, passive]) @ c[:, active]
        out.append(np.linalg.svd(jbar, compute_uv=False))
    return out


def naive_loop_from_poses(plat: GoughStewart, pos: np.ndarray, rot: np.ndarray
                          ) -> list[np.ndarray]:
    """The naive loop as the speed targets were first measured: per pose, ``J_C`` and ``J_T`` built
    (the builder called on one pose), then :func:`naive_loop`'s steps."""
    out = []
    for p, r in zip(pos, rot, strict=True):
        s = plat.constrained_jacobians(p, r)
        out.extend(naive_loop(np.asarray(s.J_C)[None], np.asarray(s.J_T)[None],
                              s.active_indices))
    return out


def classical_closed_form(plat: GoughStewart, pos: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """The classical vectorised 6×6 path: J_inv, its inverse, 3×3 eigenvalues."""
    jinv = plat.inverse_jacobian(pos, rot)
    jv = np.linalg.inv(jinv)[:, 3:, :]
    return np.sqrt(np.linalg.eigvalsh(jv @ np.swapaxes(jv, -1, -2)))


def _check_against_dense(res: mp.Analysis, jc: np.ndarray, jt: np.ndarray, active: np.ndarray,
                         count: int) -> None:
    """The fast paths agree with the dense reference engine, pose by pose."""
    lengths = res.velocity_ellipsoid.lengths
    for i in range(min(count, lengths.shape[0])):
        one = mp.analyze(jc[i], jt[i], active)
        e1 = one.velocity_ellipsoid.lengths
        assert bool(res.is_singular[i]) == bool(one.is_singular)
        np.testing.assert_array_equal(np.isinf(lengths[i]), np.isinf(e1))
        fin = np.isfinite(e1)
        np.testing.assert_allclose(lengths[i][fin], e1[fin], rtol=1e-9, atol=1e-13 * e1[fin].max())


# ---------------------------------------------------------------- cases
def gough_stewart_cases(n: int, repeat: int, rng: np.random.Generator, quick: bool) -> list[Row]:
    """The paper's 42-rate platform. "Analysis" is ``System.analyze()`` of the builder's
    System, which carries the block form of J_C (the dense J_C is never formed); the
    dense rows time ``mp.analyze`` on the same matrices given densely, as a user without
    blocks would (the chain structure detected and gathered, or no structure at all)."""
    plat = GoughStewart.paper_iv_c()
    pos, rot = stewart_poses(n, rng)
    system = plat.constrained_jacobians(pos, rot)
    jt, active = np.asarray(system.J_T), system.active_indices
    jc = np.asarray(plat.constrained_jacobians(pos, rot).J_C)      # the dense matrices
    n_loop = min(n, 300)

    def analysis() -> object:
        r = system.analyze()
        return r.velocity_ellipsoid.lengths, r.is_singular

    def dense_structured() -> object:
        r = mp.analyze(jc, jt, active)
        return r.velocity_ellipsoid.lengths, r.is_singular

    def dense() -> object:
        r = mp.analyze(jc, jt, active, structure=None)
        return r.velocity_ellipsoid.lengths, r.is_singular

    def full_path() -> object:
        r = plat.constrained_jacobians(pos, rot).analyze()
        return r.velocity_ellipsoid.lengths, r.is_singular

    res = system.analyze()
    _check_against_dense(res, jc, jt, active, 5 if quick else 50)
    _check_against_dense(mp.analyze(jc, jt, active), jc, jt, active, 5)
    _check_against_dense(mp.analyze(jc, jt, active, structure=None), jc, jt, active, 5)
    np.testing.assert_allclose(np.sort(classical_closed_form(plat, pos[:5], rot[:5]), axis=-1),
                               np.sort(res.velocity_ellipsoid.lengths[:5], axis=-1), rtol=1e-9)
    t: dict[str, list[float]] = {"analysis": [], "dense_structured": [], "dense": [],
                                 "full": [], "closed": [], "naive": [], "naive_poses": []}
    for _ in range(repeat):      # interleaved
        t["analysis"].append(_median(analysis, 1) / n)
        t["dense_structured"].append(_median(dense_structured, 1) / n)
        t["dense"].append(_median(dense, 1) / n)
        t["full"].append(_median(full_path, 1) / n)
        t["closed"].append(_median(lambda: classical_closed_form(plat, pos, rot), 1) / n)
        t["naive"].append(_median(lambda: naive_loop(jc[:n_loop], jt[:n_loop], active), 1) / n_loop)
        t["naive_poses"].append(_median(lambda: naive_loop_from_poses(plat, pos[:n_loop],
                                                                      rot[:n_loop]), 1) / n_loop)
    us = {k: 1e6 * float(np.median(v)) for k, v in t.items()}
    fast = float(np.mean(res._engine.regular))
    return [
        Row("GS-42 analysis (numpy), µs/pose", f"{us['analysis']:.1f}", "≤ 3", us["analysis"] <= 3,
            f"N={n}; System.analyze() on the block form, {100 * fast:.0f}% regular fast path; "
            f"dense J_C given: {us['dense_structured']:.1f} µs structured, "
            f"{us['dense']:.1f} µs without structure"),
        Row("GS-42 analysis vs naive paper loop", f"{us['naive'] / us['analysis']:.0f}x",
            "≥ 130x", us["naive"] / us["analysis"] >= 130,
            f"naive {us['naive']:.0f} µs/pose on the same J_C; {us['naive_poses']:.0f} µs "
            f"building J_C per pose as well (the builder on one pose), "
            f"{us['naive_poses'] / us['full']:.0f}x the full path"),
        Row("GS-42 analysis vs classical 6x6 closed form", f"{us['analysis'] / us['closed']:.1f}x slower",
            "≤ 1.3x", us["analysis"] / us["closed"] <= 1.3, f"closed form {us['closed']:.2f} µs/pose"),
        _compiled_row(system, jc, jt, active, n, repeat),
        Row("GS-42 full path (Jacobians + analysis) vs analysis",
            f"{us['full'] / us['analysis']:.1f}x", "≤ 2x", us["full"] / us["analysis"] <= 2,
            f"full path {us['full']:.1f} µs/pose"),
    ]


def _compiled_row(system: mp.System, jc: np.ndarray, jt: np.ndarray, active: np.ndarray, n: int,
                  repeat: int) -> Row:
    if importlib.util.find_spec("numba") is None:
        return Row("GS-42 compiled path (numba), µs/pose", "—", "≤ 1", None,
                   "not measured: numba not installed (pip install 'manipulability[fast]')")
    import numba

    def run(threads: int) -> object:
        before = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            r = system.analyze()
            return r.velocity_ellipsoid.lengths, r.is_singular
        finally:
            numba.set_num_threads(before)

    with _Numba():
        res = system[:8].analyze()                    # compile (cached) and check
        _check_against_dense(res, jc, jt, active, 8)
        res = system[:130].analyze()                  # whole SIMD blocks and a remainder
        _check_against_dense(res, jc, jt, active, 130)
        t1, t2 = [], []
        for _ in range(repeat):                       # interleaved
            t1.append(_median(lambda: run(1), 1) / n)
            t2.append(_median(lambda: run(numba.config.NUMBA_NUM_THREADS), 1) / n)
    us1, us2 = 1e6 * float(np.median(t1)), 1e6 * float(np.median(t2))
    best = min(us1, us2)
    return Row("GS-42 compiled path (numba), µs/pose", f"{best:.1f}", "≤ 1", best <= 1,
               f"{us1:.1f} µs with one thread, {us2:.1f} µs with "
               f"{numba.config.NUMBA_NUM_THREADS}; one fused kernel on the block form, SIMD over "
               f"{_compiled_lanes()} configurations (equilibration, elimination, bounds, J̄_T, Gram "
               "eigen-decomposition); records in numpy")


def _compiled_lanes() -> int:
    from manipulability import _compiled

    return _compiled.LANES


class _Numba:
    """``MANIPULABILITY_NUMBA=1`` for the duration of a ``with`` block."""

    def __enter__(self) -> None:
        self.old = os.environ.get("MANIPULABILITY_NUMBA")
        os.environ["MANIPULABILITY_NUMBA"] = "1"

    def __exit__(self, *exc: object) -> None:
        if self.old is None:
            del os.environ["MANIPULABILITY_NUMBA"]
        else:
            os.environ["MANIPULABILITY_NUMBA"] = self.old


def panda_cases(n: int, repeat: int, rng: np.random.Generator, quick: bool) -> list[Row]:
    """Panda 7-DOF: chain Jacobian + velocity ellipsoid of a batch (the numpy path and,
    where numba is installed, the compiled one) against per-configuration loops of
    Pinocchio (``computeFrameJacobian`` + SVD), pycapacity (``velocity_ellipsoid``, J
    given) and the Robotics Toolbox (``manipulability(q)`` of its URDF Panda, whose
    kinematics are compiled C), timed interleaved in one process."""
    urdf = panda_urdf()
    chain = SerialChain.from_urdf(urdf, root_link="panda_link0", tip_link="panda_link8")
    q = rng.uniform(-2.5, 2.5, size=(n, 7))
    n_loop = min(n, 2000)

    def library() -> object:
        r = chain.system(q).analyze()
        return r.velocity_ellipsoid.lengths, r.is_singular

    def compiled(threads: int = 1) -> object:
        import numba

        before = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            with _Numba():
                return library()
        finally:
            numba.set_num_threads(before)

    def check(res: mp.Analysis, count: int) -> None:
        ref = np.linalg.svd(np.asarray(chain.jacobian(q[:count])), compute_uv=False)
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths, ref, rtol=1e-9)
        js = chain.system(q[:count])
        for i in range(min(count, 5 if quick else 20)):   # and the dense engine
            one = mp.analyze(js.J_C[i], js.J_T[i], np.arange(7), structure=None)
            assert bool(res.is_singular[i]) == bool(one.is_singular)
            np.testing.assert_allclose(res.velocity_ellipsoid.lengths[i],
                                       one.velocity_ellipsoid.lengths, rtol=1e-9)

    check(chain.system(q[:50]).analyze(), 50)
    timed: dict[str, Callable[[], object]] = {"numpy": library}
    per: dict[str, int] = {"numpy": n}
    has_numba = importlib.util.find_spec("numba") is not None
    if has_numba:
        import numba

        with _Numba():
            check(chain.system(q[:50]).analyze(), 50)     # compiles (cached) and checks
        timed["numba"], per["numba"] = compiled, n       # one thread, as the loops
        cores = numba.config.NUMBA_NUM_THREADS
        if cores > 1:
            timed["numba_all"], per["numba_all"] = (lambda: compiled(cores)), n
    if importlib.util.find_spec("pinocchio") is not None:
        import pinocchio as pin

        model = pin.buildModelFromXML(urdf)
        data = model.createData()
        fid = model.getFrameId("panda_link8")
        jac0 = pin.computeFrameJacobian(model, data, q[0], fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(np.linalg.svd(jac0, compute_uv=False),
                                   np.linalg.svd(np.asarray(chain.jacobian(q[0])),
                                                 compute_uv=False), rtol=1e-9)

        def pin_loop() -> object:
            out = []
            for qi in q[:n_loop]:
                j = pin.computeFrameJacobian(model, data, qi, fid, pin.LOCAL_WORLD_ALIGNED)
                out.append(np.linalg.svd(j, compute_uv=False))
            return out

        timed["pinocchio"], per["pinocchio"] = pin_loop, n_loop
    if importlib.util.find_spec("pycapacity") is not None:
        from pycapacity.robot import velocity_ellipsoid

        jq = np.asarray(chain.jacobian(q[:n_loop]))
        dq = np.ones(7)

        def pyc() -> object:
            return [velocity_ellipsoid(j, dq) for j in jq]

        timed["pycapacity"], per["pycapacity"] = pyc, n_loop
    if importlib.util.find_spec("roboticstoolbox") is not None:
        import roboticstoolbox as rtb

        robot = rtb.models.Panda()          # URDF model, tip panda_link8: C kinematics
        np.testing.assert_allclose(
            [robot.manipulability(qi) for qi in q[:5]],
            np.prod(np.linalg.svd(np.asarray(chain.jacobian(q[:5])), compute_uv=False), axis=-1),
            rtol=1e-9)

        def rtb_loop() -> object:
            return [robot.manipulability(qi) for qi in q[:n_loop]]

        timed["rtb"], per["rtb"] = rtb_loop, n_loop
    t: dict[str, list[float]] = {k: [] for k in timed}
    for _ in range(repeat):                          # interleaved
        for k, fn in timed.items():
            t[k].append(_median(fn, 1) / per[k])
    us = {k: 1e6 * float(np.median(v)) for k, v in t.items()}
    rows = [Row("Panda chain Jacobian + ellipsoid (numpy), µs/conf", f"{us['numpy']:.2f}", "—",
                None, f"N={n}")]
    paths = ["numpy"]
    if has_numba:
        paths.append("numba")
        threads = (f"; {us['numba_all']:.2f} µs with {numba.config.NUMBA_NUM_THREADS} threads"
                   if "numba_all" in us else "")
        rows.append(Row("Panda chain Jacobian + ellipsoid (numba), µs/conf",
                        f"{us['numba']:.2f}", "—", None,
                        f"N={n}; compiled Jacobian and Gram Jacobi kernels, one thread{threads}"))
    else:
        rows.append(Row("Panda chain Jacobian + ellipsoid (numba), µs/conf", "—", "—", None,
                        "not measured: numba not installed (pip install 'manipulability[fast]')"))
    for key, label, short, goal, missing in (
            ("pinocchio", "Pinocchio Jacobian + SVD loop", "Pinocchio loop", 5, "pinocchio"),
            ("pycapacity", "pycapacity velocity_ellipsoid (J given)", "pycapacity", 10,
             "pycapacity"),
            ("rtb", "Robotics Toolbox manipulability(q)", "RTB (URDF Panda)", 10,
             "roboticstoolbox-python")):
        for path in paths:
            target = f"Panda ({path}) vs {label}"
            if key not in us:
                rows.append(Row(target, "—", f"≥ {goal}x", None,
                                f"baseline missing: {missing} not installed"))
                continue
            ratio = us[key] / us[path]
            rows.append(Row(target, f"{ratio:.1f}x", f"≥ {goal}x", ratio >= goal,
                            f"{short} {us[key]:.1f} µs/conf"))
    return rows


_SWEEP_CHILD = """
import json, resource, sys, numpy as np
sys.path.insert(0, {bench!r})
from manipulability import sweep
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.spatial import rotation_about
plat = GoughStewart.paper_iv_c()
home = GoughStewart.paper_iv_c_home_position(1.0)
n = {n}
rng = np.random.default_rng(0)
pts = np.concatenate([rng.uniform(-0.1, 0.1, size=(n, 3)), rng.uniform(-0.2, 0.2, size=(n, 3))], 1)
def build(p):
    ang = np.linalg.norm(p[:, 3:], axis=1)
    axis = np.where(ang[:, None] > 0, p[:, 3:], [[1.0, 0, 0]])
    return plat.constrained_jacobians(home + p[:, :3], rotation_about(axis, ang))
r = sweep.evaluate(build, pts, indices=("isotropy", "is_singular"), chunk=1024)
def peak_mib():
    # VmHWM is this process's own high-water mark; ru_maxrss survives exec and can be
    # the forked parent's (a benchmark process holding gigabytes of Jacobians)
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({{"rss_mib": peak_mib(), "points": n, "singular": int(np.sum(r["is_singular"]))}}))
"""


def sweep_memory_cases(n: int) -> list[Row]:
    """Peak resident memory of a Gough–Stewart sweep in a fresh process, at two sizes
    (``n`` and ``5 n``): memory bounded by the chunk means the two peaks differ by the
    points and result arrays only. (From ``n / 10`` to ``n`` the start-up's share of the
    smaller peak made the slope per point about 1.6 times too large.)"""
    here = os.path.dirname(os.path.abspath(__file__))
    peaks = {}
    for size in (n, 5 * n):
        out = subprocess.run([sys.executable, "-c", _SWEEP_CHILD.format(bench=here, n=size)],
                             capture_output=True, text=True, check=True, env=dict(os.environ))
        peaks[size] = json.loads(out.stdout.strip().splitlines()[-1])["rss_mib"]
    (n1, p1), (n2, p2) = sorted(peaks.items())
    per_point = max(p2 - p1, 0.0) / (n2 - n1)
    at_1e7 = p1 + per_point * (1e7 - n1)
    return [Row("GS sweep peak RSS (10⁷ poses, extrapolated)", f"{at_1e7:.0f} MiB", "≤ 2048 MiB",
                at_1e7 <= 2048, f"measured {p1:.0f} MiB at N={n1}, {p2:.0f} MiB at N={n2} "
                f"({1024 * per_point:.2f} KiB/point: points and results)")]


def _fast_share(res: mp.Analysis) -> str:
    """Share of the configurations the structured fast path took (for the notes)."""
    regular = getattr(getattr(res, "_engine", None), "regular", None)
    return "?" if regular is None else f"{100 * float(np.mean(regular)):.0f}%"


def assembled_batch(name: str, n: int, rng: np.random.Generator
                    ) -> tuple[object, np.ndarray, np.ndarray, object]:
    """A registry model's general-builder mechanism, its configuration ``q0``, ``n``
    active values near its own (± 0.02) and their batched assembly ``(mech, q0, av,
    asm)``; every configuration must assemble."""
    from manipulability import models

    problem = models.get(name)
    mech = problem.mechanism
    q0 = np.asarray(problem.q)
    act = mech.active_mask
    av = q0[act] + 0.02 * rng.standard_normal((n, int(act.sum())))
    asm = mech.assemble(q0, active_values=av)
    if not np.all(asm.converged):
        raise RuntimeError(f"{name}: {int(np.sum(~asm.converged))} configurations did not "
                           "assemble")
    return mech, q0, av, asm


def _assembled(name: str, n: int, rng: np.random.Generator) -> tuple[object, np.ndarray]:
    """The mechanism and ``n`` assembled configurations of :func:`assembled_batch`."""
    mech, _, _, asm = assembled_batch(name, n, rng)
    return mech, np.asarray(asm.q)


def delta_closed_form(theta: np.ndarray, position: np.ndarray, *, base_radius: float = 0.2,
                      platform_radius: float = 0.05, upper: float = 0.3,
                      rtol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """The classical Delta Jacobian, vectorised: ellipsoid lengths and a singular flag.

    Arm ``i``'s elbow is ``e_i = b r_i + upper (cos θ_i r_i − sin θ_i z)`` and its wrist
    ``w_i = p + r_p r_i`` (``multibody.library.delta_robot``'s geometry; the parallelogram
    keeps the platform parallel to the base). ``|w_i − e_i|`` constant gives
    ``J_x ṗ = J_θ θ̇`` with ``J_x`` rows ``s_iᵀ = (w_i − e_i)ᵀ`` and ``J_θ = diag(s_iᵀ
    ∂e_i/∂θ_i)``; the ellipsoid is the singular values of ``J_x⁻¹ J_θ``."""
    ang = np.deg2rad([0.0, 120.0, 240.0])
    radial = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=-1)
    z = np.array([0.0, 0.0, 1.0])
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    elbow = base_radius * radial + upper * (c * radial - s * z)
    d_elbow = upper * (-s * radial - c * z)
    rod = position[..., None, :] + platform_radius * radial - elbow
    j_theta = np.einsum("...ij,...ij->...i", rod, d_elbow)
    jac = np.linalg.solve(rod, j_theta[..., None] * np.eye(3))
    lengths = np.linalg.svd(jac, compute_uv=False)
    singular = ~np.all(np.isfinite(lengths), axis=-1) | (lengths[..., -1] <= rtol * lengths[..., 0])
    return lengths, singular


def general_builder_cases(n: int, repeat: int, rng: np.random.Generator,
                          quick: bool) -> list[Row]:
    """Registry general-builder mechanisms (Jacobians + analysis at ``n`` assembled
    configurations) against the dedicated formulation of the same mechanism."""
    rows = []
    # 6-6 Gough–Stewart: the dedicated 42-rate builder with the registry's anchors
    # (models.py builds gough-stewart-6-6 from this GoughStewart's anchors)
    mech, q = _assembled("gough-stewart-6-6", n, rng)
    g = GoughStewart.symmetric_6_6(base_radius=1.0, platform_radius=0.6,
                                   base_half_angle=np.deg2rad(10.0),
                                   platform_half_angle=np.deg2rad(15.0))
    pose = mech.forward(q)["platform"]
    pos, rot = np.ascontiguousarray(pose[:, :3, 3]), np.ascontiguousarray(pose[:, :3, :3])
    legs = q[:, [mech.joint_columns[f"d{i}"].start for i in range(1, 7)]]
    np.testing.assert_allclose(g.leg_lengths(pos, rot), legs, rtol=0, atol=1e-9)

    def gs_general() -> tuple[np.ndarray, np.ndarray]:
        r = mech.jacobians(q).analyze()
        return r.velocity_ellipsoid.lengths, r.is_singular

    def gs_dedicated() -> tuple[np.ndarray, np.ndarray]:
        r = g.constrained_jacobians(pos, rot).analyze()     # task: platform origin's velocity
        return r.velocity_ellipsoid.lengths, r.is_singular

    (lg, sg), (ld, sd) = gs_general(), gs_dedicated()
    np.testing.assert_allclose(lg, ld, rtol=1e-8)
    np.testing.assert_array_equal(sg, sd)
    share = _fast_share(mech.jacobians(q).analyze())
    t_gen, t_ded = [], []
    for _ in range(repeat):      # interleaved
        t_gen.append(_median(gs_general, 1) / n)
        t_ded.append(_median(gs_dedicated, 1) / n)
    us_g, us_d = 1e6 * float(np.median(t_gen)), 1e6 * float(np.median(t_ded))
    rows.append(Row(f"general builder GS-6-6 vs dedicated, N={n}", f"{us_g / us_d:.2f}x",
                    "≤ 3x", us_g / us_d <= 3,
                    f"Jacobians + analyze: general (21 rates, the builder's block form, {share} "
                    f"fast path) {us_g:.1f} "
                    f"µs/conf, dedicated GoughStewart (42 rates) {us_d:.1f} µs/conf; same "
                    "lengths and flags"))

    # Delta: no dedicated builder in the library; the classical closed form instead
    mech, q = _assembled("delta", n, rng)
    act = mech.active_mask
    theta, p = q[:, act], np.ascontiguousarray(mech.forward(q)["platform"][:, :3, 3])

    def delta_general() -> tuple[np.ndarray, np.ndarray]:
        r = mech.jacobians(q).analyze()
        return r.velocity_ellipsoid.lengths, r.is_singular

    system = mech.jacobians(q[:1])
    k, n_p = system.J_C.shape[-2], system.J_C.shape[-1] - len(system.active_indices)
    (lg, sg), (lc, sc) = delta_general(), delta_closed_form(theta, p)
    np.testing.assert_allclose(lg, lc, rtol=1e-8)
    np.testing.assert_array_equal(sg, sc)
    share = _fast_share(mech.jacobians(q).analyze())
    numba_ok = importlib.util.find_spec("numba") is not None
    if numba_ok:             # the analysis's compiled twin (the Jacobians stay numpy)
        with _Numba():
            (ln, sn) = delta_general()
        np.testing.assert_allclose(ln, lc, rtol=1e-8)
        np.testing.assert_array_equal(sn, sc)
    t_gen, t_cf, t_nb = [], [], []
    for _ in range(repeat):
        t_gen.append(_median(delta_general, 1) / n)
        t_cf.append(_median(lambda: delta_closed_form(theta, p), 1) / n)
        if numba_ok:
            with _Numba():
                t_nb.append(_median(delta_general, 1) / n)
    us_g, us_c = 1e6 * float(np.median(t_gen)), 1e6 * float(np.median(t_cf))
    rows.append(Row(f"general builder delta vs closed form, N={n}", f"{us_g / us_c:.1f}x",
                    "≤ 3x", us_g / us_c <= 3,
                    f"no dedicated Delta builder in the library: baseline the classical "
                    f"J_x⁻¹ J_θ + SVD, vectorised ({us_c:.2f} µs/conf, same lengths and flags); "
                    f"general (24 rates, the builder's block form, {share} on the "
                    f"passive-internal-motion fast path: J_Cp {k}x{n_p}, the rods spin) "
                    f"{us_g:.1f} µs/conf"))
    name = f"general builder delta (numba) vs closed form, N={n}"
    if not numba_ok:
        rows.append(Row(name, "—", "≤ 3x", None,
                        "not measured: numba not installed (pip install 'manipulability[fast]')"))
    else:
        us_n = 1e6 * float(np.median(t_nb))
        rows.append(Row(name, f"{us_n / us_c:.1f}x", "≤ 3x", us_n / us_c <= 3,
                        f"the same, the analysis on the compiled path (the fused kernel on "
                        f"the square problem's blocks, default threads) {us_n:.1f} µs/conf"))
    return rows


_DASK_CHILD = """
import json, os, sys, time
import numpy as np
from distributed import Client
from manipulability import sweep
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.spatial import rotation_about

plat = GoughStewart.paper_iv_c()
home = GoughStewart.paper_iv_c_home_position(1.0)


def build(p):
    ang = np.linalg.norm(p[:, 3:], axis=1)
    axis = np.where(ang[:, None] > 0, p[:, 3:], [[1.0, 0, 0]])
    return plat.constrained_jacobians(home + p[:, :3], rotation_about(axis, ang))


def busy():
    # CPU seconds every process of the machine used so far (/proc/stat; None elsewhere)
    try:
        with open("/proc/stat") as f:
            ticks = [int(x) for x in f.readline().split()[1:]]
    except OSError:
        return None
    return (sum(ticks[:3]) + sum(ticks[5:8])) / os.sysconf("SC_CLK_TCK")


def points(n, seed):
    rng = np.random.default_rng(seed)
    return np.concatenate([rng.uniform(-0.1, 0.1, size=(n, 3)),
                           rng.uniform(-0.2, 0.2, size=(n, 3))], 1)


n, chunk, repeat = {n}, {chunk}, {repeat}
pts = points(n, 0)
names = ("isotropy", "is_singular")
t0 = time.perf_counter()
with sweep.local_cluster(2) as cluster, Client(cluster) as client:
    start = time.perf_counter() - t0
    sweep.evaluate(build, points(4 * chunk, 1), indices=names, chunk=chunk,
                   scheduler="dask", client=client)            # workers import, warm up
    out = {{"sync": [], "sync_cpu": [], "dask": [], "workers_cpu": [], "others_cpu": [],
           "start_s": start}}
    for _ in range(repeat):                                        # interleaved
        t, m = time.perf_counter(), time.process_time()
        ref = sweep.evaluate(build, pts, indices=names, chunk=chunk)
        out["sync"].append(time.perf_counter() - t)
        out["sync_cpu"].append((time.process_time() - m) / out["sync"][-1])
        c0, m0, b0 = client.run(time.process_time), time.process_time(), busy()
        t = time.perf_counter()
        res = sweep.evaluate(build, pts, indices=names, chunk=chunk, scheduler="dask",
                             client=client)
        wall = time.perf_counter() - t
        c1, m1, b1 = client.run(time.process_time), time.process_time(), busy()
        for k in ref.values:
            assert np.array_equal(ref[k], res[k], equal_nan=True), k
        ours = sum(c1[w] - c0[w] for w in c1) + (m1 - m0)
        out["dask"].append(wall)
        out["workers_cpu"].append(sum(c1[w] - c0[w] for w in c1) / wall)
        if b0 is not None:
            out["others_cpu"].append(max(b1 - b0 - ours, 0.0) / wall)
print(json.dumps(out))
"""

#: Thread counts of the Dask measurement (the single process and the workers alike).
_ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def dask_cases(n: int, repeat: int, quick: bool) -> list[Row]:
    """A Gough–Stewart sweep (the dedicated 42-rate builder, as ``_SWEEP_CHILD``) on a
    local cluster of 2 worker processes of 1 thread against one process, timed
    interleaved in a fresh process whose BLAS / OpenMP pools are 1 thread, like the
    workers'; the Dask values are checked bit-identical to the sync ones. ``n`` is
    2·10⁵ poses, about 3 s of work in one process: Dask is for sweeps of seconds and
    more (a 6·10⁴-pose sweep now takes under one second, where the first one-chunk
    tasks, which measure the chunk time, weigh as much as the rest)."""
    target = "Dask, 2 workers vs 1 process (GS sweep)"
    if importlib.util.find_spec("dask") is None or importlib.util.find_spec("distributed") is None:
        return [Row(target, "—", "≥ 1.6x", None,
                    "not measured: dask distributed missing (pip install 'manipulability[dask]')")]
    chunk = 256 if quick else 1024
    before = _load()
    out = subprocess.run([sys.executable, "-c", _DASK_CHILD.format(n=n, chunk=chunk,
                                                                  repeat=repeat)],
                         capture_output=True, text=True, check=True,
                         env={**os.environ, **_ONE_THREAD})
    after = _load()
    m = json.loads(out.stdout.strip().splitlines()[-1])
    t_sync, t_dask = float(np.median(m["sync"])), float(np.median(m["dask"]))
    ratio = t_sync / t_dask
    others = (f"; other processes used {np.median(m['others_cpu']):.2f} cores meanwhile"
              if m["others_cpu"] else "")
    note = (f"N={n}, chunk={chunk}, BLAS/OpenMP 1 thread: 1 process {t_sync:.2f} s (using "
            f"{np.median(m['sync_cpu']):.2f} cores), 2 workers {t_dask:.2f} s (using "
            f"{np.median(m['workers_cpu']):.2f}){others}; median of {repeat}, identical "
            f"values; load {before[0]:.2f} → {after[0]:.2f}; cluster start "
            f"{m['start_s']:.1f} s, not counted")
    if quick:
        return [Row(target, f"{ratio:.2f}x", "≥ 1.6x", None,
                    "--quick: values checked, timing not meaningful; " + note)]
    return [Row(target, f"{ratio:.2f}x", "≥ 1.6x", ratio >= 1.6, note)]


def run_cases(*, n: int, n_panda: int, n_sweep: int, repeat: int, quick: bool,
              n_builder: int = 10_000, n_dask: int = 200_000) -> list[Row]:
    rng = np.random.default_rng(0)
    rows = gough_stewart_cases(n, repeat, rng, quick)
    rows += panda_cases(n_panda, repeat, rng, quick)
    rows += general_builder_cases(n_builder, repeat, rng, quick)
    rows += sweep_memory_cases(n_sweep)
    rows += dask_cases(n_dask, repeat, quick)
    return rows


def print_table(rows: list[Row], load_before: tuple[float, float],
                load_after: tuple[float, float]) -> None:
    print(f"machine load (1 min, 5 min): before {load_before[0]:.2f} {load_before[1]:.2f}, "
          f"after {load_after[0]:.2f} {load_after[1]:.2f}; {os.cpu_count()} CPUs")
    w = max(len(r.target) for r in rows)
    print(f"{'target':{w}s}  {'measured':>16s}  {'goal':>12s}  {'':9s}  note")
    for r in rows:
        status = "—" if r.met is None else ("met" if r.met else "not met")
        print(f"{r.target:{w}s}  {r.measured:>16s}  {r.goal:>12s}  {status:9s}  {r.note}")


def main(argv: list[str] | None = None, *, quick: bool = False, n: int | None = None,
         repeat: int = 5) -> list[Row]:
    before = _load()
    if quick:
        rows = run_cases(n=64, n_panda=64, n_sweep=2048 * 2, repeat=1, quick=True,
                         n_builder=64, n_dask=2048)
    else:
        rows = run_cases(n=n or 10_000, n_panda=n or 10_000, n_sweep=200_000, repeat=repeat,
                         quick=False, n_builder=10_000, n_dask=200_000)
    print_table(rows, before, _load())
    return rows
