"""A sweep of 10⁶ points of a built-in model from the command line: killed and resumed,
identical to an uninterrupted run; on a local Dask cluster of 2 workers, identical.

    python benchmarks/sweep_million.py            # 1000 × 1000 points of the five-bar
    python benchmarks/sweep_million.py --side 100 # a quick 10⁴-point version

Each run is ``manip sweep five-bar --axis vx=-0.5:0.5:SIDE --axis vy=0.9:1.9:SIDE
--store DIR`` in a subprocess. The interrupted run is killed with SIGKILL once a few
chunk files exist, then the same command is run again and finishes the rest.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from manipulability.studies.results import open_study


def command(side: int, store: Path, chunk: int, extra: tuple[str, ...] = ()) -> list[str]:
    return [sys.executable, "-m", "manipulability", "sweep", "five-bar",
            "--axis", f"vx=-0.5:0.5:{side}", "--axis", f"vy=0.9:1.9:{side}",
            "--chunk", str(chunk), "--store", str(store), "--no-progress", *extra]


def run(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=1000, help="grid points per axis (default 1000)")
    ap.add_argument("--chunk", type=int, default=16384)
    ap.add_argument("--kill-after", type=int, default=10, help="chunk files before the kill")
    args = ap.parse_args()
    n = args.side**2
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        t_full = run(command(args.side, root / "full", args.chunk))
        print(f"uninterrupted: {n} points in {t_full:.1f} s ({n / t_full:.0f} points/s)")

        store = root / "killed"
        proc = subprocess.Popen(command(args.side, store, args.chunk),
                                stdout=subprocess.DEVNULL, start_new_session=True)
        t0 = time.perf_counter()
        while proc.poll() is None and len(list(store.glob("chunk-*.npz"))) < args.kill_after:
            time.sleep(0.05)
        with contextlib.suppress(ProcessLookupError):   # finished before --kill-after chunks
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        done = len(list(store.glob("chunk-*.npz")))
        t_resume = run(command(args.side, store, args.chunk))
        print(f"killed after {time.perf_counter() - t0 - t_resume:.1f} s with {done} chunks "
              f"stored; resumed in {t_resume:.1f} s")

        t_dask = run(command(args.side, root / "dask", args.chunk, ("--local-cluster", "2")))
        print(f"--local-cluster 2: {t_dask:.1f} s ({t_full / t_dask:.2f}x the uninterrupted "
              "run; both include the command's start, this one the cluster's start too)")

        full, resumed, dask = (open_study(root / d) for d in ("full", "killed", "dask"))
        for name in full.values:
            for other, what in ((resumed, "resumed"), (dask, "local cluster")):
                if not np.array_equal(full.values[name], other.values[name], equal_nan=True):
                    print(f"MISMATCH: {name} of the {what} run differs")
                    return 1
        assert np.array_equal(full.failed, resumed.failed) and np.array_equal(full.failed,
                                                                              dask.failed)
        print(f"identical: {', '.join(full.values)} and reachability at all {n} points "
              f"({int((~full.failed).sum())} reachable) in the three runs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
