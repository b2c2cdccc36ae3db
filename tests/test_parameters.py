"""Model-file parameters and expressions (docs/models.md, "Parameters"), and design
families read from a model file (docs/studies.md, "Design")."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from manipulability import expressions, modelfile
from manipulability.errors import InputError, ModelError
from manipulability.multibody import library
from manipulability.studies import design as D

FIVE_BAR = Path(__file__).parent / "data" / "five_bar_parameters.toml"

PENDULUM = """\
format_version = 1
bodies = ["a", "b"]

[parameters]
l1 = 2.0
l2 = { value = 0.5, lower = 0.1, upper = 1.0 }

[[joints]]
name = "j1"
type = "revolute"
parent = "ground"
child = "a"
origin = { rpy = [0, 0, "radians(30)"] }
axis = [0, 0, 1]
active = true

[[joints]]
name = "j2"
type = "revolute"
parent = "a"
child = "b"
origin = { xyz = ["l1", 0, 0] }
axis = [0, 0, 1]

[task]
body = "b"
point = ["l2 * cos(pi / 3) * 2", 0, 0]
components = ["vx", "vy"]

[configuration]
q = [0, "atan2(1, 1)"]
"""


def test_expressions_evaluate_the_whitelist():
    names = {"a": 2.0, "b": 3.0}
    assert expressions.evaluate("a + b * 2 - -1", names) == 9.0
    assert expressions.evaluate("(a + b) / 2 ** 2", names) == 1.25
    assert expressions.evaluate("sqrt(a) * sqrt(a)", names) == pytest.approx(2.0, abs=1e-15)
    assert expressions.evaluate("degrees(atan2(1, 1))") == pytest.approx(45.0)
    assert expressions.evaluate("sin(pi / 2) + cos(0) + tan(0)") == 2.0
    assert expressions.evaluate("radians(180)") == math.pi


@pytest.mark.parametrize("text, words", [
    ("__import__('os')", "unknown function '__import__'"),
    ("a.real", "attribute access"),
    ("(lambda: 1)()", "only the functions"),
    ("lambda: 1", "lambda"),
    ("[x for x in (1, 2)]", "comprehension"),
    ("9**9**9", "overflows"),
    ("1 / 0", "division by zero"),
    ("nope + 1", "unknown parameter 'nope'"),
    ("sqrt(-1)", "negative"),
    ("(-8) ** (1 / 3)", "not a real number"),
    ("a if a else 1", "'if ... else'"),
    ("'x'", "not a number"),
    ("1 +", "not a valid expression"),
    ("sin(1, 2)", "takes 1 argument"),
    ("-" * 100 + "1", "nested deeper"),
    ("1+" * 300 + "1", "characters long"),
])
def test_expressions_refuse(text, words):
    with pytest.raises(expressions.ExpressionError, match=None) as info:
        expressions.evaluate(text, {"a": 1.0})
    assert words in str(info.value), str(info.value)


def test_parameters_and_expressions_build_the_mechanism():
    mf = modelfile.loads_model_file(PENDULUM)
    assert dict(mf.parameters) == {"l1": 2.0, "l2": 0.5}
    assert dict(mf.bounds) == {"l1": (None, None), "l2": (0.1, 1.0)}
    with pytest.raises(TypeError):
        mf.parameters["l1"] = 3.0                       # type: ignore[index]
    mech = mf.mechanism
    np.testing.assert_allclose(mech.joints[1].origin[:3, 3], [2.0, 0.0, 0.0])
    np.testing.assert_allclose(mech.task.point, [0.5, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(mech.joints[0].origin[:2, 0],
                               [math.cos(math.pi / 6), math.sin(math.pi / 6)], atol=1e-15)
    np.testing.assert_allclose(mf.configuration, [0.0, math.pi / 4])


def test_overrides_are_checked_and_remembered():
    mf = modelfile.loads_model_file(PENDULUM, parameters={"l1": 3.0, "l2": 0.75})
    assert dict(mf.parameters) == {"l1": 3.0, "l2": 0.75}
    np.testing.assert_allclose(mf.mechanism.joints[1].origin[0, 3], 3.0)
    np.testing.assert_allclose(mf.mechanism.task.point[0], 0.75)
    with pytest.raises(ModelError, match=r"unknown parameter 'l3'; the file declares: "
                                         r"l1, l2") as info:
        modelfile.loads_model(PENDULUM, parameters={"l3": 1.0})
    assert info.value.key_path == ("parameters", "l3")
    with pytest.raises(ModelError, match=r":6: parameters\.l2: the value given for 'l2', "
                                         r"1\.5, is outside its bounds \[0\.1, 1\.0\]"):
        modelfile.loads_model(PENDULUM, parameters={"l2": 1.5})
    with pytest.raises(ModelError, match="must be a finite number"):
        modelfile.loads_model(PENDULUM, parameters={"l1": float("nan")})


def test_a_file_without_parameters_refuses_overrides():
    text = PENDULUM.replace('"l1"', "2.0").replace('"l2 * cos(pi / 3) * 2"', "0.5")
    text = text.replace("l1 = 2.0\n", "").replace(
        "l2 = { value = 0.5, lower = 0.1, upper = 1.0 }\n", "")
    with pytest.raises(ModelError, match="declares no"):
        modelfile.loads_model(text, parameters={"l1": 1.0})


@pytest.mark.parametrize("old, new, words", [
    ("l1 = 2.0", 'l1 = "2 * 3"', "parameters.l1: a parameter's value is a number"),
    ("l1 = 2.0", "pi = 2.0", "'pi' is a function or constant"),
    ("l1 = 2.0", "l1 = { value = 2.0, lower = 3.0 }", "outside its bounds [3.0, inf]"),
    ("l1 = 2.0", "l1 = { value = 2.0, lower = 3.0, upper = 1.0 }", "must be less than upper"),
    ("l1 = 2.0", "l1 = { lower = 3.0 }", "missing value"),
    ("l1 = 2.0", "l1 = { value = 2.0, low = 3.0 }", "unknown key 'low'"),
    ('xyz = ["l1", 0, 0]', 'xyz = ["l1", "l9", 0]', "entry 1, the expression 'l9': unknown "
                                                     "parameter 'l9'; the parameters are: l1, l2"),
    ('xyz = ["l1", 0, 0]', 'xyz = ["l1 * 1e300 * 1e300", 0, 0]', "not a finite number"),
    ('xyz = ["l1", 0, 0]', 'xyz = ["l1 * 1e12", 0, 0]', "gives the number 2000000000000.0, too large"),
    ('q = [0, "atan2(1, 1)"]', 'q = [0, "x.y"]', "configuration.q[1]: the expression 'x.y': "
                                                 "attribute access"),
])
def test_malformed_parameters_name_their_key_and_line(old, new, words):
    assert old in PENDULUM
    text = PENDULUM.replace(old, new, 1)
    with pytest.raises(ModelError) as info:
        modelfile.loads_model_file(text)
    msg = str(info.value)
    assert words in msg, msg
    line = next(k for k, s in enumerate(text.splitlines(), 1) if new.split(" =")[0] in s
                and (new.split(" =")[0] != "xyz" or "l1" in s))
    assert msg.startswith(f"<string>:{line}: "), msg


def test_yaml_parameters():
    text = """\
format_version: 1
bodies: [a]
parameters:
  length: {value: 2.0, lower: 1.0, upper: 3.0}
joints:
  - {name: j1, type: revolute, parent: ground, child: a, axis: [0, 0, 1], active: true}
task:
  body: a
  point: [length / 2, 0, 0]
  components: [vx, vy]
"""
    mf = modelfile.loads_model_file(text, format="yaml", parameters={"length": 3.0})
    np.testing.assert_allclose(mf.mechanism.task.point, [1.5, 0.0, 0.0])
    with pytest.raises(ModelError, match=r"<string>:9: task\.point: entry 0, the expression "
                                         r"'lenght / 2': unknown parameter 'lenght'"):
        modelfile.loads_model(text.replace("length / 2", "lenght / 2"), format="yaml")


@pytest.mark.parametrize("values", [
    {}, {"base": 0.6}, {"proximal": 1.4, "distal": 1.7}, {"base": 1.8, "proximal": 0.5,
                                                          "distal": 1.9}])
def test_five_bar_file_equals_the_library_constructor(values):
    fam = D.family("five-bar")
    full = fam.values(values)
    mech = modelfile.load_model(FIVE_BAR, parameters=values)
    ref = library.five_bar(**full)
    assert dict(modelfile.read_model(FIVE_BAR, parameters=values).parameters) == full
    ws = D.disc((0.0, 0.8 * (full["proximal"] + full["distal"])), 0.1, rings=1, per_ring=4)
    q, ok = D._five_bar_configure(ref, ws, full)
    assert ok.any()
    a, b = mech.jacobians(q[ok]), ref.jacobians(q[ok])
    np.testing.assert_allclose(a.J_C, b.J_C, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.J_T, b.J_T, rtol=0, atol=1e-12)


def test_design_from_a_model_file_matches_the_built_in_family():
    fam = D.Family.from_model_file(FIVE_BAR)
    assert fam.names == ("base", "proximal", "distal")
    assert [(p.low, p.high, p.default) for p in fam.parameters] == [
        (p.low, p.high, p.default) for p in D.family("five-bar").parameters]
    ws = D.disc((0.0, 1.3), 0.3, rings=2, per_ring=8)
    grid = {"distal": np.linspace(0.8, 1.8, 6)}
    mine = D.scan(fam, ws, grid=grid)
    ref = D.scan(D.family("five-bar"), ws, grid=grid)
    np.testing.assert_allclose(mine.history, ref.history, rtol=0, atol=1e-9)
    assert mine.x[0] == ref.x[0]
    best = D.optimize(D.Family.from_model_file(FIVE_BAR, free=("distal",)), ws,
                      maxiter=4, popsize=4)
    built = D.optimize(D.family("five-bar"), ws, free=("distal",), maxiter=4, popsize=4)
    assert abs(best.x[0] - built.x[0]) < 1e-6 and abs(best.value - built.value) < 1e-9
    assert best.value >= mine.value - 1e-9


def test_from_model_file_refuses_parameters_it_cannot_design(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(PENDULUM)
    with pytest.raises(InputError, match="'l1' needs both bounds"):
        D.Family.from_model_file(path, free=("l1",))
    with pytest.raises(InputError, match="unknown parameter 'l9'"):
        D.Family.from_model_file(path, free=("l9",))
    assert D.Family.from_model_file(path).names == ("l2",)


def test_manip_design_reads_a_model_file(capsys, tmp_path):
    import json

    from manipulability.cli import main

    argv = ["--free", "distal", "--disc", "0,1.3,0.2", "--maxiter", "3", "--popsize", "4",
            "--format", "json"]
    assert main(["design", str(FIVE_BAR), *argv]) == 0
    mine = json.loads(capsys.readouterr().out)
    assert main(["design", "five-bar", *argv]) == 0
    ref = json.loads(capsys.readouterr().out)
    assert mine["optimum"]["distal"] == pytest.approx(ref["optimum"]["distal"], abs=1e-6)
    assert mine["value"] == pytest.approx(ref["value"], abs=1e-9)
    path = tmp_path / "p.toml"
    path.write_text(PENDULUM.replace("l2 = { value = 0.5, lower = 0.1, upper = 1.0 }",
                                     "l2 = 0.5"))
    assert main(["design", str(path), "--disc", "0,1,0.1"]) == 2
    err = capsys.readouterr().err
    assert "no parameter with both bounds" in err and err.count("\n") == 1
