"""The README's two set-up commands stay true."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _bash_blocks():
    return re.findall(r"```bash\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_readme_starts_with_main_job_and_test_commands():
    blocks = _bash_blocks()
    main_job, tests = blocks[0].strip(), blocks[1].strip()
    assert main_job == "python -m pip install -e . && manip analyze"
    ci = (ROOT / ".ci" / "run").read_text()
    ci_lines = [ln.strip() for ln in ci.splitlines() if ln.strip() and not ln.startswith("#")]
    assert tests in ci_lines, "the README's test command must be the one .ci/run runs"


def test_readme_main_job_runs():
    exe = shutil.which("manip")
    assert exe is not None, "the console script 'manip' is not installed"
    proc = subprocess.run([exe, "analyze"], capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Velocity manipulability" in proc.stdout
