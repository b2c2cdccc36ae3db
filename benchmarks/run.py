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
import time
from collections.abc import Callable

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


def loop_numpy(jc: np.ndarray, jt: np.ndarray, active: np.ndarray) -> list[np.ndarray]:
    passive = np.setdiff1d(np.arange(jc.shape[-1]), active)
    out = []
    for c, t in zip(jc, jt, strict=True):
        jbar = t[:, active] - t[:, passive] @ np.linalg.pinv(c[:, passive]) @ c[:, active]
        out.append(np.linalg.svd(jbar, compute_uv=False))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="configurations per workload")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--targets", action="store_true",
                    help="the table of the analysis speed targets (analysis_cases.py)")
    ap.add_argument("--quick", action="store_true",
                    help="every target case on a few configurations: runs, and the fast paths "
                         "agree with the reference engine (timings not meaningful)")
    args = ap.parse_args()
    if args.targets or args.quick:
        import analysis_cases

        analysis_cases.main(quick=args.quick, n=args.n if args.n != 2000 else None,
                            repeat=max(args.repeat, 1))
        return
    rng = np.random.default_rng(0)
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
        t_n = _best(lambda jc=jc, jt=jt, active=active: loop_numpy(jc, jt, active), args.repeat)
        print(f"{name:20s} {t_b:12.4f} {t_l / t_b:13.1f}x {t_n / t_b:11.2f}x")
    print("ratios: baseline time / batched time (higher is better for the batched path)")


if __name__ == "__main__":
    main()
