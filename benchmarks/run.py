"""Benchmark runner: batched analysis against per-configuration baselines.

Run with ``python benchmarks/run.py [--n N] [--repeat R]``. Every number is a
ratio against a baseline timed in the same process, on the same data, so the
result does not depend on how loaded the (shared) machine is. Each timing is the
best of ``repeat`` runs.

Workloads
---------
* ``gough-stewart-42``: the paper's 6-DOF Gough–Stewart platform (42 joint
  rates, 36 constraints) over ``N`` random poses.
* ``random-12``: random mechanisms with 6 active and 6 passive joints, 6
  constraints, 3 task components.

* ``builder``: the general multibody builder (``Mechanism``, compiled once and
  evaluated over a batch) on the registry's ``gough-stewart-6-6`` and ``delta``:
  ``jacobians`` at ``N`` assembled configurations and batched ``assemble`` from
  ``N`` active values near the model's configuration (``--n-mech``, default 10⁴).
  Baseline: the per-configuration implementation it replaced
  (``tests/reference_multibody.py``), looped over the first ``--ref-n``
  configurations and scaled to per-configuration time (it is too slow to loop
  over all of them). For the Gough–Stewart platform also the dedicated batched
  42-rate builder ``GoughStewart.constrained_jacobians`` at the same poses.

Baselines
---------
* ``loop-analyze``: ``manipulability.analyze`` called once per configuration
  (the per-configuration Python loop the batched path must beat).
* ``loop-numpy``: a minimal hand-written per-configuration loop over numpy /
  scipy that computes only eq. (24) and its SVD (``J_Cp⁺`` by ``pinv``) — what a
  user building these matrices by hand would write; it does not classify
  singularities or handle definition (20), so it is a lower bound for the work.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import analysis_cases  # the target cases and the naive loop (benchmarks/)
import numpy as np

import manipulability as mp
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.spatial import rotation_about


def _best(fn: Callable[[], object], repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def stewart_workload(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    plat = GoughStewart.paper_iv_c()
    home = GoughStewart.paper_iv_c_home_position(1.0)
    pos = home + rng.uniform(-0.1, 0.1, size=(n, 3))
    axes = rng.normal(size=(n, 3))
    rot = rotation_about(axes, rng.uniform(-0.2, 0.2, size=n))
    jac = plat.constrained_jacobians(pos, rot)
    return np.asarray(jac.J_C), np.asarray(jac.J_T), np.asarray(jac.active)


def random_workload(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return rng.normal(size=(n, 6, 12)), rng.normal(size=(n, 3, 12)), np.arange(6)


def _reference() -> type:
    """The per-configuration reference implementation (a test helper, not shipped)."""
    tests = str(Path(__file__).resolve().parents[1] / "tests")
    if tests not in sys.path:
        sys.path.insert(0, tests)
    from reference_multibody import ReferenceMechanism

    return ReferenceMechanism


def builder_workloads(n: int, ref_n: int, repeat: int, rng: np.random.Generator) -> None:
    """Time the compiled general builder against the per-configuration reference."""
    reference = _reference()
    print()
    print(f"general builder, N = {n} configurations; reference loop over {ref_n} of them, "
          "scaled")
    print(f"{'workload':34s} {'us/config':>10s} {'reference':>11s} {'ratio':>8s}")
    for name in ("gough-stewart-6-6", "delta"):
        mech, q0, av, asm = analysis_cases.assembled_batch(name, n, rng)
        q = np.asarray(asm.q)
        ref = reference(mech)
        # same answers before timing anything
        sys_ = mech.jacobians(q[:5])
        for i in range(5):
            r = ref.jacobians(q[i])
            np.testing.assert_allclose(sys_.J_C[i], r.J_C, rtol=0, atol=1e-12)
            np.testing.assert_allclose(sys_.J_T[i], r.J_T, rtol=0, atol=1e-12)
            np.testing.assert_allclose(asm.q[i], ref.assemble(q0, active_values=av[i]).q,
                                       rtol=0, atol=1e-8)
        t_jac = _best(lambda q=q, mech=mech: mech.jacobians(q), repeat) / n
        t_jac_ref = _best(lambda q=q, ref=ref: [ref.jacobians(x) for x in q[:ref_n]],
                          repeat) / ref_n
        print(f"{name + ' jacobians':34s} {t_jac * 1e6:10.1f} {t_jac_ref * 1e6:11.1f} "
              f"{t_jac_ref / t_jac:7.1f}x")
        t_asm = _best(lambda q0=q0, av=av, mech=mech: mech.assemble(q0, active_values=av),
                      repeat) / n
        k = max(ref_n // 10, 5)
        t_asm_ref = _best(lambda q0=q0, av=av, ref=ref, k=k: [ref.assemble(q0, active_values=a)
                                                         for a in av[:k]], repeat) / k
        print(f"{name + ' assemble':34s} {t_asm * 1e6:10.1f} {t_asm_ref * 1e6:11.1f} "
              f"{t_asm_ref / t_asm:7.1f}x   (reference loop over {k}; "
              f"{float(np.mean(asm.iterations)):.1f} iterations on average)")
        if name == "gough-stewart-6-6":
            g = GoughStewart.symmetric_6_6(base_radius=1.0, platform_radius=0.6,
                                           base_half_angle=np.deg2rad(10.0),
                                           platform_half_angle=np.deg2rad(15.0))
            pose = mech.forward(q)["platform"]
            pos, rot = pose[:, :3, 3], pose[:, :3, :3]
            np.testing.assert_allclose(g.leg_lengths(pos[0], rot[0]),
                                       q[0, [mech.joint_columns[f"d{i}"].start
                                             for i in range(1, 7)]], atol=1e-9)
            t_ded = _best(lambda g=g, pos=pos, rot=rot: g.constrained_jacobians(pos, rot),
                          repeat) / n
            print(f"{'gough-stewart dedicated 42-rate':34s} {t_ded * 1e6:10.1f} "
                  f"{t_jac * 1e6:11.1f} {t_jac / t_ded:7.2f}x   (baseline: the general "
                  "builder's jacobians above)")
    print("ratios: reference time / compiled time per configuration")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="configurations per workload")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--n-mech", type=int, default=10_000,
                    help="configurations of the general-builder workloads")
    ap.add_argument("--ref-n", type=int, default=200,
                    help="configurations the per-configuration reference loops over")
    ap.add_argument("--only", choices=("analysis", "builder"), default=None,
                    help="run one group of workloads")
    ap.add_argument("--targets", action="store_true",
                    help="the table of the analysis speed targets (analysis_cases.py)")
    ap.add_argument("--quick", action="store_true",
                    help="every target case on a few configurations: runs, and the fast paths "
                         "agree with the reference engine (timings not meaningful)")
    args = ap.parse_args()
    if args.targets or args.quick:
        analysis_cases.main(quick=args.quick, n=args.n if args.n != 2000 else None,
                            repeat=max(args.repeat, 1))
        return
    rng = np.random.default_rng(0)
    if args.only != "builder":
        analysis_workloads(args, rng)
    if args.only != "analysis":
        builder_workloads(args.n_mech, args.ref_n, args.repeat, rng)


def analysis_workloads(args: argparse.Namespace, rng: np.random.Generator) -> None:
    """Batched ``analyze`` against per-configuration loops."""
    print(f"{'workload':20s} {'batched [s]':>12s} {'loop-analyze':>14s} {'loop-numpy':>12s}")
    for name, make in (("gough-stewart-42", stewart_workload), ("random-12", random_workload)):
        jc, jt, active = make(args.n, rng)

        def batched(jc=jc, jt=jt, active=active) -> object:
            r = mp.analyze(jc, jt, active)
            return r.velocity_ellipsoid.lengths, r.is_unstable, r.jbar

        def per_config(jc=jc, jt=jt, active=active) -> object:
            out = []
            for c, t in zip(jc, jt, strict=True):
                r = mp.analyze(c, t, active)
                out.append((r.velocity_ellipsoid.lengths, r.is_unstable, r.jbar))
            return out

        # same answers before timing anything
        b = mp.analyze(jc[:5], jt[:5], active).velocity_ellipsoid.lengths
        for i in range(5):
            np.testing.assert_allclose(b[i], mp.analyze(jc[i], jt[i], active).velocity_ellipsoid.lengths)
        t_b = _best(batched, args.repeat)
        t_l = _best(per_config, args.repeat)
        t_n = _best(lambda jc=jc, jt=jt, active=active:
                    analysis_cases.naive_loop(jc, jt, active), args.repeat)
        print(f"{name:20s} {t_b:12.4f} {t_l / t_b:13.1f}x {t_n / t_b:11.2f}x")
    print("ratios: baseline time / batched time (higher is better for the batched path)")


if __name__ == "__main__":
    main()
