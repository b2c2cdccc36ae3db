"""The command line, end to end (in-process through main(argv), and once as a process)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from manipulability import models
from manipulability.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_analyze_default_text_reports_the_numbers(capsys):
    code, out, err = run(capsys, "analyze")
    assert code == 0 and err == ""
    res = models.get(models.DEFAULT).analyze()
    length = float(res.velocity_ellipsoid.lengths[0])
    assert f"{length:.6g}" in out
    assert "Velocity manipulability" in out and "Force manipulability" in out
    for f in res.singularities:
        assert f.message in out


def test_analyze_json_matches_library(capsys):
    code, out, _ = run(capsys, "analyze", "planar-2r", "--format", "json", "--load", "1,0")
    assert code == 0
    doc = json.loads(out)
    assert doc["schema"] == "manipulability.analysis" and doc["schema_version"] == 1
    # reference: l1 l2 |sin q2| with l1 = 1, l2 = 0.7, q2 = 0.9
    assert doc["velocity_ellipsoid"]["measure"] == pytest.approx(0.7 * np.sin(0.9), rel=1e-12)
    assert doc["reference"]["measure"]["value"] == pytest.approx(0.7 * np.sin(0.9))
    jt = np.asarray(models.get("planar-2r").J_T)
    assert doc["statics"]["tau"] == pytest.approx(list(jt.T @ [1.0, 0.0]), abs=1e-12)
    assert doc["singularities"] == []


def test_json_encodes_infinite_and_zero_axes(capsys):
    code, out, _ = run(capsys, "analyze", "two-finger-weld", "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert doc["velocity_ellipsoid"]["lengths"][1] == 0.0
    assert doc["force_ellipsoid"]["lengths"][0] == "inf"
    kinds = {f["kind"] for f in doc["singularities"]}
    assert kinds == {"unmanipulable", "over_actuated", "hyperstatic"}


def test_models_lists_every_builtin(capsys):
    code, out, _ = run(capsys, "models")
    assert code == 0
    for name in models.names():
        assert name in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["analyze", "nope"], "manip: error: unknown model 'nope'; expected one of:"),
        (["analyze", "--load", "1,x"], "expected numbers separated by commas"),
        (["analyze", "--load", "1,2"], "manip: error: f_T must have shape (*batch, 3); got shape (2,)"),
        (["analyze", "--rtol", "-1"], "manip: error: rtol must be a finite number in [0, 1); got -1.0"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        (["analyze", "--colour"], "unrecognized arguments: --colour"),
    ],
)
def test_user_mistakes_give_one_line_and_exit_2(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("argv", [["--help"], ["analyze", "--help"], ["models", "--help"]])
def test_help_has_an_example(capsys, argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 0
    assert "example" in capsys.readouterr().out


def test_python_dash_m_runs_the_main_job():
    proc = subprocess.run([sys.executable, "-m", "manipulability", "analyze"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Velocity manipulability" in proc.stdout
