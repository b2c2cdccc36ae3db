"""The command line, end to end (in-process through main(argv), and once as a process)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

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
    assert doc["schema"] == "manipulability.analysis" and doc["schema_version"] == 2
    # reference: l1 l2 |sin q2| with l1 = 1, l2 = 0.7, q2 = 0.9
    assert doc["velocity_ellipsoid"]["measure"] == pytest.approx(0.7 * np.sin(0.9), rel=1e-12)
    assert doc["reference"]["measure"]["value"] == pytest.approx(0.7 * np.sin(0.9))
    jt = np.asarray(models.get("planar-2r").J_T)
    assert doc["statics"]["tau"] == pytest.approx(list(jt.T @ [1.0, 0.0]), abs=1e-12)
    assert doc["singularities"] == [] and doc["structure"] == []


def test_json_encodes_infinite_and_zero_axes(capsys):
    code, out, _ = run(capsys, "analyze", "two-finger-weld", "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert doc["velocity_ellipsoid"]["lengths"][1] == 0.0
    assert doc["force_ellipsoid"]["lengths"][0] == "inf"
    assert {f["kind"] for f in doc["singularities"]} == {"unmanipulable"}
    # a welded two-finger grasp is over-actuated and hyperstatic by construction
    assert {f["kind"] for f in doc["structure"]} == {"over_actuated", "hyperstatic"}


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
        (["analyze", "--load", "1,2"], "manip analyze: --load needs 3 task wrench component(s) "
                                       "(fx, fy, fz) for gough-stewart-paper-case1; got 2"),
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


@pytest.mark.parametrize("argv", [["--help"], ["analyze", "--help"], ["models", "--help"],
                                  ["plot", "--help"], ["paper", "--help"]])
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


def test_default_json_has_the_closed_form_lengths(capsys):
    # paper IV-C case 1 with our geometry: 3√5/8, 3/4, 5/8 (closed form, docs/platforms.md)
    code, out, _ = run(capsys, "analyze", "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert doc["model"] == models.DEFAULT
    assert doc["velocity_ellipsoid"]["lengths"] == pytest.approx(
        [3 * np.sqrt(5) / 8, 0.75, 0.625], rel=1e-9)
    assert doc["reference"]["paper_lengths"]["value"] == [1.78, 1.43, 0.81]


def test_unstable_model_text_reports_infinite_axis(capsys):
    # Fig. 7: velocity ellipse infinite along x, force ellipse zero along x (paper IV-B)
    code, out, _ = run(capsys, "analyze", "3rpr-fig7", "--load", "1,0")
    assert code == 0
    import re

    axis1 = re.search(r"axis 1: length\s+inf\s+direction \[([-+]1\.0000) ([-+]0\.0000)\]", out)
    assert axis1 is not None  # the first velocity axis is infinite and along ±x
    assert "cannot be resisted (unstable directions): [+1.0000 " in out


def _png_ok(path, min_std=0.02):
    from matplotlib.image import imread

    img = imread(path)
    return img.ndim == 3 and float(img[..., :3].std()) > min_std


def test_plot_writes_png_and_infers_format(capsys, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    out = tmp_path / "f7.png"
    code, stdout, err = run(capsys, "plot", "3rpr-fig7", "--output", str(out), "--dpi", "50")
    assert code == 0 and err == "" and stdout.strip() == str(out)
    assert _png_ok(out)
    svg = tmp_path / "case3.svg"
    assert run(capsys, "plot", "gough-stewart-paper-case3", "-o", str(svg))[0] == 0
    assert b"<svg" in svg.read_bytes()[:2000]
    monkeypatch.chdir(tmp_path)
    code, stdout, _ = run(capsys, "plot", "planar-2r", "--format", "pdf")
    assert code == 0 and (tmp_path / "planar-2r.pdf").read_bytes().startswith(b"%PDF")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plot", "nope"], "manip: error: unknown model 'nope'; expected one of:"),
        (["plot"], "the following arguments are required: model"),
        (["plot", "planar-2r", "-o", "/nonexistent-dir/x.png"], "folder '/nonexistent-dir' does not exist"),
        (["plot", "planar-2r", "-o", "x.jpg"], "cannot tell the format of 'x.jpg'"),
        (["plot", "planar-2r", "--format", "gif"], "invalid choice: 'gif'"),
        (["plot", "planar-2r", "--dpi", "0"], "--dpi must be in 10..1200; got 0"),
        (["paper", "--bogus"], "unrecognized arguments: --bogus"),
    ],
)
def test_plot_and_paper_mistakes_exit_2(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_paper_into_a_file_is_a_one_line_error(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = run(capsys, "paper", str(blocker / "out"))
    assert code == 2 and err.startswith("manip: error: cannot create output folder")
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("command", ["analyze", "plot"])
def test_configuration_that_cannot_be_assembled_is_one_line(capsys, monkeypatch, command):
    from manipulability.errors import AssemblyError

    def unassemblable(name):
        raise AssemblyError("forward kinematics did not converge from the guess\n(20 iterations)")

    monkeypatch.setattr(models, "get", unassemblable)
    code, _, err = run(capsys, command, "planar-2r")
    assert code == 2
    assert err == "manip: error: forward kinematics did not converge from the guess (20 iterations)\n"


def test_validate_builtin_and_file_mistakes(capsys, tmp_path):
    code, out, _ = run(capsys, "validate", "3rpr-fig7")
    assert code == 0 and out == "3rpr-fig7: ok (built-in model)\n"
    code, _, err = run(capsys, "validate", str(tmp_path / "missing.toml"))
    assert code == 2 and "cannot read the model file" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(capsys, "validate", str(tmp_path / "robot.txt"))
    assert code == 2 and "unknown model-file suffix '.txt'" in err


FIVE_BAR = Path(__file__).resolve().parents[1] / "src/manipulability/data/models/five-bar.toml"
FIVE_BAR_Q = "0.136174,1.679343,2.842266,-1.849386"   # five_bar_configuration(end point (0.2, 1.3))


def test_analyze_a_model_file_at_a_configuration(capsys):
    code, out, err = run(capsys, "analyze", str(FIVE_BAR), "--config", FIVE_BAR_Q, "--format", "json")
    assert code == 0, err
    doc = json.loads(out)
    # reference: the built-in five-bar (same file, assembled by the library) at that point
    ref = models.get("five-bar").analyze()
    assert doc["velocity_ellipsoid"]["lengths"] == pytest.approx(
        list(ref.velocity_ellipsoid.lengths), rel=1e-6)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["analyze", str(FIVE_BAR), "--config", "0.1,3,1"], "--config needs 4 joint coordinates"),
        (["analyze", str(FIVE_BAR), "--config", "3,0,0,0"], "cannot be assembled"),
        (["analyze", "planar-2r", "--config", "1"], "--config applies to model files"),
        (["analyze", "missing-model.toml"], "cannot read the model file"),
    ],
)
def test_model_file_mistakes(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1


def test_json_schema_table_in_docs_matches_the_document(capsys):
    import re

    text = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    section = text.split("### JSON schema, version 2", 1)[1].split("\n## ", 1)[0]
    documented = re.findall(r"^\| `(\w+)` \|", section, re.M)
    code, out, _ = run(capsys, "analyze", "--format", "json", "--load", "0,0,1")
    doc = json.loads(out)
    doc.setdefault("reference", {})
    assert code == 0
    assert set(documented) == set(doc), "docs/cli.md JSON table and the document disagree"
    ellipsoid_keys = {"kind", "space", "labels", "lengths", "axes", "measure", "volume",
                      "condition_number", "isotropy"}
    assert set(doc["velocity_ellipsoid"]) == ellipsoid_keys


def test_plot_a_model_file_draws_the_mechanism(capsys, tmp_path):
    out = tmp_path / "five-bar.png"
    code, stdout, err = run(capsys, "plot", str(FIVE_BAR), "--config", FIVE_BAR_Q, "--output", str(out))
    assert code == 0, err
    assert stdout.strip() == str(out) and out.stat().st_size > 10_000
    code, _, err = run(capsys, "plot", "planar-2r", "--config", "1,2")
    assert code == 2 and "--config applies to model files" in err


def test_mechanism_drawing_of_the_five_bar():
    from manipulability.modelfile import load_model
    from manipulability.plot import mechanism_drawing

    mech = load_model(FIVE_BAR)
    q = mech.assemble(np.array([float(x) for x in FIVE_BAR_Q.split(",")])).q
    d = mechanism_drawing(mech, q)
    # the model file's base joints sit at (∓0.5, 0); the task point is the assembled end point
    np.testing.assert_allclose(np.sort(d["ground"][:, 0]), [-0.5, 0.5], atol=1e-12)
    # FIVE_BAR_Q is rounded to 6 decimals, so the end point is (0.2, 1.3) to ~1e-6
    np.testing.assert_allclose(d["task_point"][:2], [0.2, 1.3], atol=1e-5)
    assert len(d["links"]) == 4          # two proximal and two distal links
    for link in d["links"]:
        assert link.shape == (2, 3)


def test_absurd_configuration_is_one_line_without_warnings(capsys):
    code, _, err = run(capsys, "analyze", str(FIVE_BAR), "--config", "1e308,0,1e308,0")
    assert code == 2
    assert err.strip().splitlines() == [
        "manip: error: q has an entry too large to compute with: 1e+308 at index [0] (q1); "
        "entries must be at most 1e+300 in magnitude (express the input in other units)"]
