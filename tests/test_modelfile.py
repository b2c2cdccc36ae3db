"""Model files: round trips and the error messages for bad descriptions."""

from __future__ import annotations

import numpy as np
import pytest

from manipulability.errors import ModelError
from manipulability.modelfile import dumps_model, load_model, loads_model
from manipulability.multibody import library as lib

GOOD = """\
format_version = 1
name = "pendulum-pair"
bodies = ["a", "b"]

[[joints]]
name = "j1"
type = "revolute"
parent = "ground"
child = "a"
axis = [0, 0, 1]
active = true

[[joints]]
name = "j2"
type = "revolute"
parent = "a"
child = "b"
origin = { xyz = [1, 0, 0] }
axis = [0, 0, 1]

[task]
body = "b"
point = [1, 0, 0]
components = ["vx", "vy"]
"""

GOOD_YAML = """\
format_version: 1
name: pendulum-pair
bodies: [a, b]
joints:
  - name: j1
    type: revolute
    parent: ground
    child: a
    axis: [0, 0, 1]
    active: true
  - name: j2
    type: revolute
    parent: a
    child: b
    origin: {xyz: [1, 0, 0]}
    axis: [0, 0, 1]
task:
  body: b
  point: [1, 0, 0]
  components: [vx, vy]
"""


def test_toml_and_yaml_give_the_same_mechanism_and_2r_jacobian():
    a = loads_model(GOOD)
    b = loads_model(GOOD_YAML, format="yaml")
    q = np.array([0.3, 0.9])
    ja, jb = a.jacobians(q).J_T, b.jacobians(q).J_T
    np.testing.assert_array_equal(ja, jb)
    # planar 2R arm with unit links: closed form of the tip Jacobian
    s1, c1, s12, c12 = np.sin(0.3), np.cos(0.3), np.sin(1.2), np.cos(1.2)
    np.testing.assert_allclose(ja, [[-s1 - s12, -s12], [c1 + c12, c12]], atol=1e-12)
    assert a.active_mask.tolist() == [True, False]


def test_dump_and_load_round_trip(tmp_path):
    mech = lib.gough_stewart(*lib.octahedral_legs())
    path = tmp_path / "gs.toml"
    path.write_text(dumps_model(mech))
    back = load_model(path)
    q = np.random.default_rng(0).uniform(-1, 1, mech.n)
    np.testing.assert_allclose(back.jacobians(q).J_C, mech.jacobians(q).J_C, atol=1e-12)


def _bad(old, new, fmt="toml"):
    text = (GOOD if fmt == "toml" else GOOD_YAML).replace(old, new, 1)
    assert text != (GOOD if fmt == "toml" else GOOD_YAML)
    return text


@pytest.mark.parametrize(("old", "new", "pattern"), [
    ('parent = "a"', 'parent = "aa"',
     r"<string>:16: joints\[1\]\.parent: unknown body 'aa' \(did you mean 'a'\?\); "
     r"expected one of: ground, a, b"),
    ('type = "revolute"\nparent = "a"', 'type = "hinge"\nparent = "a"',
     r"joints\[1\]\.type: unknown joint type 'hinge'; expected one of: revolute, prismatic, "
     r"cylindrical, universal, planar, spherical, fixed"),
    ("axis = [0, 0, 1]\nactive", "axis = [0, 0, 0]\nactive",
     r"<string>:10: joints\[0\]\.axis: an axis must have non-zero length"),
    ("axis = [0, 0, 1]\nactive", "axis = [0, 1]\nactive",
     r"joints\[0\]\.axis: expected a list of 3 numbers; got 2 entries"),
    ("format_version = 1\n", "",
     r"format_version: missing; expected format_version = 1"),
    ("format_version = 1", "format_version = 7", r"unsupported version 7"),
    ("axis = [0, 0, 1]\nactive", "axsi = [0, 0, 1]\nactive",
     r"joints\[0\]\.axsi: unknown key 'axsi' \(did you mean 'axis'\?\)"),
    ('body = "b"', 'body = "c"', r"<string>:\d+: task\.body: unknown body 'c'"),
    ('components = ["vx", "vy"]', 'components = ["vx", "vw"]',
     r"task\.components\[1\]: unknown component 'vw'"),
    ('name = "j2"', 'name = "j1"', r"duplicate name"),
    ("[task]", "[task\n", r"invalid TOML"),
])
def test_toml_errors_name_the_key_and_line(old, new, pattern):
    with pytest.raises(ModelError, match=pattern):
        loads_model(_bad(old, new))


def test_loop_referencing_a_missing_body():
    head, task = GOOD.split("[task]")
    text = head + '[[loops]]\nname = "c"\ntype = "spherical"\nparent = "b"\nchild = "ghost"\n\n' \
        + "[task]" + task
    with pytest.raises(ModelError, match=r"<string>:25: loops\[0\]\.child: unknown body 'ghost'"):
        loads_model(text)


def test_active_list_with_a_typo_in_a_joint_name():
    text = GOOD.replace('name = "pendulum-pair"', 'name = "p"\nactive = ["j1", "j3"]')
    with pytest.raises(ModelError,
                       match=r"<string>:3: active\[1\]: unknown joint 'j3'; expected one of: j1"):
        loads_model(text)


def test_yaml_errors_carry_the_line():
    with pytest.raises(ModelError, match=r"<string>:13: joints\[1\]\.parent: unknown body 'x'"):
        loads_model(_bad("parent: a", "parent: x", "yaml"), format="yaml")
    with pytest.raises(ModelError, match=r"<string>:6: joints\[0\]\.type: unknown joint type"):
        loads_model(_bad("type: revolute", "type: hinge", "yaml"), format="yaml")


def test_unknown_format_and_suffix(tmp_path):
    with pytest.raises(ModelError, match="expected one of: toml, yaml"):
        loads_model(GOOD, format="json")
    with pytest.raises(ModelError, match=r"unknown model-file suffix '\.json'"):
        load_model(tmp_path / "m.json")
    with pytest.raises(ModelError, match="cannot read"):
        load_model(tmp_path / "missing.toml")
