"""``manip analyze`` on URDF and MJCF robot files, with limits on the command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from manipulability.cli import main
from manipulability.importers import load_urdf

DATA = Path(__file__).parent / "data"
PANDA = str(DATA / "panda.urdf")
Q = "0,-0.3,0,-2,0,1.6,0.8"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_urdf_with_file_rate_limits_matches_the_library(capsys) -> None:
    code, out, err = run(capsys, "analyze", PANDA, "--tip", "panda_hand_tcp", "--q", Q,
                         "--rate-limits", "file", "--format", "json")
    assert code == 0, err
    doc = json.loads(out)
    m = load_urdf(PANDA, tips="panda_hand_tcp")
    q = np.array([float(x) for x in Q.split(",")])
    ref = m.system(q).analyze(rate_limits=m.active_rate_limits).velocity_ellipsoid.lengths
    np.testing.assert_allclose(doc["velocity_ellipsoid"]["lengths"], ref, rtol=1e-12)
    assert any("unit of length" in n for n in doc["notes"])


def test_characteristic_length_and_components(capsys) -> None:
    code, out, _ = run(capsys, "analyze", PANDA, "--tip", "panda_hand_tcp", "--q", Q,
                       "--characteristic-length", "0.3")
    assert code == 0 and "unit of length" not in out
    code, out, _ = run(capsys, "analyze", PANDA, "--tip", "panda_hand_tcp", "--q", Q,
                       "--components", "vx,vy,vz", "--torque-limits", "87,87,87,87,12,12,12")
    assert code == 0 and "components vx, vy, vz" in out


def test_mjcf_five_bar_is_assembled(capsys) -> None:
    pytest.importorskip("mujoco")
    code, out, err = run(capsys, "analyze", str(DATA / "five_bar.xml"), "--site", "P1",
                         "--components", "vx,vy", "--planar", "--q", "0.3,1.2,2,-1",
                         "--torque-limits", "file")
    assert code == 0, err
    assert "2 constraints" in out and "Singularities: none" in out


@pytest.mark.parametrize(("argv", "message"), [
    (["--tip", "nope"], "tip 'nope' is not a link"),
    (["--q", "1,2"], "--q needs 7 joint coordinates"),
    (["--site", "x"], "--site and --planar apply to MJCF"),
    (["--rate-limits", "1,x"], "--rate-limits: expected numbers"),
])
def test_robot_file_errors(capsys, argv, message) -> None:
    code, _, err = run(capsys, "analyze", PANDA, "--tip", "panda_hand_tcp", *argv)
    assert code == 2 and message in err and "Traceback" not in err


def test_robot_options_need_a_robot_file(capsys) -> None:
    code, _, err = run(capsys, "analyze", "planar-2r", "--tip", "x")
    assert code == 2 and "--tip applies to URDF and MJCF files" in err
    code, _, err = run(capsys, "analyze", "planar-2r", "--rate-limits", "file")
    assert code == 2 and "needs a URDF or MJCF model" in err
    code, out, _ = run(capsys, "analyze", "planar-2r", "--rate-limits", "2")
    assert code == 0 and "Velocity manipulability" in out
