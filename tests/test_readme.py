"""The README's two set-up commands stay true."""

from __future__ import annotations

import re
import subprocess
import sys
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


def _manip_command() -> list[str]:
    """The installed console script next to this interpreter (found without ``PATH``,
    so the test passes with the virtual environment not activated); else the module."""
    scripts = Path(sys.executable).parent
    for name in ("manip", "manip.exe"):
        if (scripts / name).is_file():
            return [str(scripts / name)]
    return [sys.executable, "-m", "manipulability"]


def test_readme_main_job_runs():
    proc = subprocess.run([*_manip_command(), "analyze"], capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Velocity manipulability" in proc.stdout


def test_the_module_runs_without_path():
    proc = subprocess.run([sys.executable, "-m", "manipulability", "models"],
                          capture_output=True, text=True, timeout=120, check=False,
                          env={"PYTHONPATH": str(ROOT / "src")})
    assert proc.returncode == 0, proc.stderr
    assert "3rpr-fig7" in proc.stdout
