"""Results that explain themselves: print, report(), the notebook view, the command
line's gates and labels, the JSON Schema, model-file configurations."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from manipulability import __version__, analyze, models
from manipulability.cli import main
from manipulability.configurations import default_configuration
from manipulability.ellipsoid import Ellipsoid
from manipulability.modelfile import dumps_model, loads_model_file, read_model
from manipulability.multibody import library as lib
from manipulability.report import (
    NONFINITE,
    SCHEMA_VERSION,
    analysis_document,
    decode_number,
    format_analysis,
    schema_path,
    split_findings,
)
from manipulability.sweep import SweepResult

jsonschema = pytest.importorskip("jsonschema")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# ------------------------------------------------------------------ Python
def test_print_of_an_analysis_is_the_report():
    system = models.get("planar-2r")
    res = system.analyze()
    text = str(res)
    # titled by the system it came from (and it can show contact blocks); bare matrices
    # give the same report without a title
    assert text == res.report() == format_analysis(
        res, title=f"{system.name}: {system.description}", system=system)
    assert text.startswith("planar-2r: ")
    bare = analyze(system.J_C, system.J_T, [0, 1], task_labels=system.task_labels)
    assert str(bare) == format_analysis(bare) and bare.system is None
    assert "Velocity manipulability" in text and "Force manipulability" in text
    assert f"{float(res.velocity_ellipsoid.lengths[0]):.6g}" in text
    # force components are wrench components
    assert "wrench components fx, fy" in text and "twist components vx, vy" in text
    # an empty matrix says so
    assert "nan" not in text and "rank of J_C: empty" in text
    assert repr(res).startswith("Analysis(k=0")


def test_report_with_a_load_has_statics():
    res = models.get("planar-2r").analyze()
    assert "Statics for task wrench f_T" in res.report(load=[1.0, 0.0])


def test_a_batched_analysis_says_how_to_get_one_report():
    res = analyze(np.zeros((4, 0, 2)), np.tile(np.eye(2), (4, 1, 1)), [0, 1])
    assert "index it" in str(res) and "4 configurations" in str(res)


def test_html_views_have_lengths_findings_and_a_picture():
    res = models.get("3rpr-fig7").analyze()
    page = res._repr_html_()
    assert "<svg" in page and "<table" in page
    assert "unstable" in page and "Singularities" in page and "Structure" in page
    assert "∞" in page                      # the infinite velocity axis
    e = res.velocity_ellipsoid
    assert "<svg" in e._repr_html_() and str(e) == e.report()
    assert "length" in str(e)
    f = res.singularities[0]
    assert f.kind.value in f._repr_html_() and f.message in str(f)
    system = models.get("two-finger-grasp")
    assert "Structure" in system._repr_html_()
    assert str(system) == system.report() and "internal force 1" in str(system)


def test_sweep_result_prints_and_renders():
    pts = np.linspace(0.1, 1.0, 5)[:, None]
    vals = {"isotropy": np.linspace(0.2, 0.9, 5)}
    r = SweepResult(pts, vals, np.array([False, False, True, False, False]), {2: "no assembly"},
                    1, 0)
    text = str(r)
    assert "5 point(s)" in text and "1 failed" in text and "isotropy" in text
    assert "no assembly" in text and text == r.report()
    page = r._repr_html_()
    assert "<table" in page and "<svg" in page


def test_empty_ellipsoid_measure_is_undefined_not_one():
    e = Ellipsoid(np.zeros((0, 0)), np.zeros(0), kind="internal force")
    assert np.isnan(e.measure) and np.isnan(e.volume)
    doc = analysis_document(models.get("planar-2r").analyze())
    assert doc["internal_force_ellipsoid"]["measure"] == "nan"


# ------------------------------------------------------------------ findings
def test_rigid_two_arm_grasp_is_structure_not_singular(capsys):
    res = models.get("two-arm-box").analyze()
    structure, singular = split_findings(res)
    assert {f.kind.value for f in structure} == {"over_actuated", "hyperstatic"}
    assert singular == ()
    code, out, _ = run(capsys, "analyze", "two-arm-box")
    assert code == 0
    assert "Structure (by construction" in out and "Singularities: none" in out
    block = out.split("Structure", 1)[1].split("Singularities", 1)[0]
    assert "grip1 (world axes, at" in block and "grip2 (world axes, at" in block
    assert "fx" in block and "τx" in block


def test_unstable_3rpr_hyperstatic_comes_from_the_singularity():
    res = models.get("3rpr-fig7").analyze()
    _, singular = split_findings(res)
    assert "unstable" in {f.kind.value for f in singular}
    assert "hyperstatic" in {f.kind.value for f in singular}   # J_Cp lost rank here


def test_contact_wrenches_balance_in_world_axes():
    """The squeeze of the two-finger grasp: equal and opposite forces along the bar."""
    system = models.get("two-finger-grasp")
    doc = analysis_document(system.analyze(), system=system)
    hyper = next(f for f in doc["structure"] if f["kind"] == "hyperstatic")
    (w,) = hyper["contact_wrenches"]
    f1, f2 = np.array(w["c1"]["values"][:2]), np.array(w["c2"]["values"][:2])
    assert w["c1"]["frame"] == "world" and w["c1"]["labels"] == ["fx", "fy", "τz"]
    np.testing.assert_allclose(f1 + f2, 0.0, atol=1e-9)
    p1, p2 = np.array(w["c1"]["point"]), np.array(w["c2"]["point"])
    d = (p2 - p1) / np.linalg.norm(p2 - p1)
    assert abs(abs(float(f1 @ d)) - np.linalg.norm(f1)) < 1e-9   # along the line of contacts


# ------------------------------------------------------------------ terminal
def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"manip {__version__}"


def test_models_are_aligned(capsys):
    code, out, _ = run(capsys, "models")
    assert code == 0
    starts = {len(re.match(r"^\S+\s+", line).group(0)) for line in out.splitlines()}
    assert len(starts) == 1, "summaries start in one column"
    assert min(starts) >= max(len(n) for n in models.names()) + 2


def test_completion_script(capsys):
    pytest.importorskip("shtab")
    code, out, _ = run(capsys, "completion", "bash")
    assert code == 0 and "analyze" in out and "--fail-on" in out


@pytest.mark.parametrize(("model", "kinds", "code"), [
    ("3rpr-fig7", "unstable,unmanipulable", 1),
    ("two-arm-box", "unstable,unmanipulable", 0),
    ("two-arm-box", "hyperstatic", 1),
    ("two-finger-weld", "singularity", 1),
    ("planar-2r", "any", 0),
    ("gough-stewart-paper-case1", "unstable", 0),
])
def test_fail_on_exit_status(capsys, model, kinds, code):
    got, out, err = run(capsys, "analyze", model, "--fail-on", kinds)
    assert got == code, err
    assert "Velocity manipulability" in out          # the report is printed either way
    assert ("--fail-on: found" in err) == (code == 1)


def test_fail_on_unknown_kind_is_a_usage_error(capsys):
    code, _, err = run(capsys, "analyze", "--fail-on", "wobbly")
    assert code == 2 and "expected a comma-separated list of" in err and len(err.splitlines()) == 1


def test_fail_on_is_documented():
    text = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    assert "--fail-on" in text and "status **1**" in text


def test_load_of_the_wrong_length_speaks_the_cli(capsys):
    code, _, err = run(capsys, "analyze", "planar-2r", "--load", "1")
    assert code == 2
    assert err.strip() == ("manip analyze: --load needs 2 task wrench component(s) (fx, fy) for "
                           "planar-2r; got 1 (see --help)")


def test_force_labels_in_text_and_json(capsys):
    code, out, _ = run(capsys, "analyze", "two-arm-box", "--format", "json")
    doc = json.loads(out)
    assert doc["velocity_ellipsoid"]["labels"] == ["wx", "wy", "wz", "vx", "vy", "vz"]
    assert doc["force_ellipsoid"]["labels"] == ["τx", "τy", "τz", "fx", "fy", "fz"]
    assert doc["force_ellipsoid"]["space"] == "wrench"
    code, out, _ = run(capsys, "analyze", "two-arm-box")
    assert code == 0
    force = out.split("Force manipulability", 1)[1].splitlines()[0]
    assert "τx, τy, τz, fx, fy, fz" in force and "vx" not in force


# ------------------------------------------------------------------ JSON
@pytest.fixture(scope="module")
def validator():
    schema = json.loads(schema_path().read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["properties"]["schema_version"]["const"] == SCHEMA_VERSION
    return jsonschema.Draft202012Validator(schema)


@pytest.mark.parametrize("name", sorted(models.names()))
def test_every_builtin_models_json_validates(capsys, validator, name):
    system = models.get(name)
    load = ",".join(["1"] * system.m)
    code, out, _ = run(capsys, "analyze", name, "--format", "json", "--load", load)
    assert code == 0
    doc = json.loads(out)
    errors = sorted(validator.iter_errors(doc), key=str)
    assert not errors, f"{name}: {errors[0].message} at {list(errors[0].path)}"
    assert "Infinity" not in out and "NaN" not in out


def test_nonfinite_numbers_have_one_encoding(capsys):
    code, out, _ = run(capsys, "analyze", "two-finger-weld", "--format", "json")
    assert code == 0
    doc = json.loads(out)

    def strings(x, path=()):
        if isinstance(x, dict):
            for k, v in x.items():
                yield from strings(v, (*path, k))
        elif isinstance(x, list):
            for i, v in enumerate(x):
                yield from strings(v, (*path, i))
        elif isinstance(x, str):
            yield path, x

    numeric_strings = {s for p, s in strings(doc) if s in NONFINITE}
    assert "inf" in numeric_strings
    assert doc["force_ellipsoid"]["lengths"][0] == "inf"
    assert decode_number("inf") == np.inf and np.isnan(decode_number("nan"))
    with pytest.raises(ValueError, match="expected a number"):
        decode_number("Infinity")


def test_schema_is_shipped_in_the_package():
    assert schema_path().is_file()
    assert "schema" in schema_path().parent.name


# ------------------------------------------------------------------ model files
MECHANISM_FILES = sorted({models.model_file(n) for n, e in models.entries().items()
                          if e.mechanism is not None})


@pytest.mark.parametrize("path", MECHANISM_FILES, ids=lambda p: p.stem)
def test_every_shipped_file_carries_an_assembled_configuration(path):
    mf = read_model(path)
    assert mf.configuration is not None and mf.assembled
    residual = mf.mechanism.residual(mf.configuration)
    assert max(residual.values(), default=0.0) < 1e-9
    np.testing.assert_array_equal(mf.default_configuration(), mf.configuration)


def test_analyze_a_file_without_config_uses_its_configuration(capsys):
    path = models.model_file("five-bar")
    code, out, err = run(capsys, "analyze", str(path))
    assert code == 0, err
    assert "from the file's configuration" in out and "Singularities: none" in out


def test_config_with_active_joints_only(capsys):
    path = models.model_file("five-bar")
    code, out, err = run(capsys, "analyze", str(path), "--config", "0.2,2.8", "--format", "json")
    assert code == 0, err
    doc = json.loads(out)
    q = json.loads(re.search(r"q = (\[[^\]]*\])", doc["notes"][0]).group(1))
    assert q[0] == pytest.approx(0.2) and q[2] == pytest.approx(2.8)
    mech = read_model(path).mechanism
    assert max(mech.residual(np.array(q)).values()) < 1e-6


def test_config_of_the_wrong_length_names_both_choices(capsys):
    code, _, err = run(capsys, "analyze", str(models.model_file("five-bar")), "--config", "1")
    assert code == 2
    assert "4 joint coordinates (q1, q2, q3, q4) or 2 active ones (q1, q3)" in err


def test_file_without_configuration_gets_a_regular_default():
    """The five-bar's all-zero guess is folded and singular; the default search is not,
    and it is the same on every call."""
    mech = lib.five_bar()
    q = default_configuration(mech)
    assert max(mech.residual(q).values()) < 1e-9
    res = mech.jacobians(q).analyze()
    assert not res.is_unstable and not res.is_unmanipulable
    np.testing.assert_array_equal(q, default_configuration(mech))
    text = dumps_model(mech)
    assert "[configuration]" not in text
    mf = loads_model_file(text)
    assert mf.configuration is None


def test_configuration_table_round_trips_and_is_checked():
    mech = lib.five_bar()
    q = lib.five_bar_configuration(mech, (0.2, 1.3))
    mf = loads_model_file(dumps_model(mech, configuration=q))
    np.testing.assert_allclose(mf.configuration, q, atol=1e-14)
    assert mf.assembled
    bad = dumps_model(mech, configuration=q).replace("q = [", "q = [1.0, ")
    from manipulability.errors import ModelError

    with pytest.raises(ModelError, match=r"configuration\.q: expected 4 numbers"):
        loads_model_file(bad)
