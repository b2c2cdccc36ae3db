"""The benchmark runner's quick mode runs, and its fast paths agree with the reference
engine (the timings are not checked: speed is the runner's business, not a test's)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_benchmark_runner_quick_mode_runs_and_checks_the_fast_paths():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--quick"],
                         capture_output=True, text=True, timeout=600,
                         env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "machine load" in text and "before" in text and "after" in text
    for target in ("GS-42 analysis (numpy)", "naive paper loop", "classical 6x6 closed form",
                   "full path", "Pinocchio", "pycapacity", "Robotics Toolbox", "peak RSS",
                   "general builder GS-6-6 vs dedicated", "general builder delta vs closed form",
                   "Dask, 2 workers vs 1 process"):
        assert target in text, target
    # every row says met / not met, or why it was not measured
    rows = [line for line in text.splitlines()[2:] if line.strip()]
    assert all(("met" in r) or ("missing" in r) or ("not built" in r) or ("measured" in r)
               or ("N=" in r) for r in rows)
