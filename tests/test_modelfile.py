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


CONTACT = GOOD.split("[task]")[0] + """[[contacts]]
name = "touch"
type = "point_with_friction"
parent = "b"
child = "ground"
point = [1, 0, 0]
normal = [0, -1, 0]
mu = 0.4

[task]""" + GOOD.split("[task]")[1]


def test_contacts_in_model_files_match_the_python_api():
    from manipulability.multibody import Contact

    mech = loads_model(CONTACT)
    (c,) = mech.contacts
    assert (c.kind, c.parent, c.child, c.model.mu) == ("point_with_friction", "b", "ground", 0.4)
    ref = Contact("touch", "point_with_friction", "b", "ground", (1, 0, 0), (0, -1, 0), mu=0.4)
    np.testing.assert_allclose(c.origin, ref.origin, atol=1e-15)
    # 2 joints + 3 contact rotations; 6 contact rows; contacts are passive
    assert mech.n == 5 and mech.active_mask.tolist() == [True, False, False, False, False]
    back = loads_model(dumps_model(mech))
    q = np.random.default_rng(1).uniform(-1, 1, 5)
    np.testing.assert_allclose(back.jacobians(q).J_C, mech.jacobians(q).J_C, atol=1e-12)
    assert mech.jacobians(q).contact_rows == {"touch": slice(0, 6)}


def test_library_grasp_model_files_round_trip():
    for mech in (lib.three_finger_grasp(), lib.two_arm_box(), lib.planar_two_finger_grasp(),
                 lib.quadruped()):
        back = loads_model(dumps_model(mech))
        q = np.random.default_rng(2).uniform(-1, 1, mech.n)
        np.testing.assert_allclose(back.jacobians(q).J_C, mech.jacobians(q).J_C, atol=1e-12)


@pytest.mark.parametrize(("old", "new", "pattern"), [
    ('type = "point_with_friction"', 'type = "pointy"',
     r"<string>:\d+: contacts\[0\]\.type: unknown contact type 'pointy'; expected one of: "
     r"frictionless_point, point_with_friction, soft_finger, rigid"),
    ("mu = 0.4", "mu = -0.4",
     r"<string>:\d+: contacts\[0\]\.mu: a friction coefficient must be non-negative"),
    ("normal = [0, -1, 0]", "normal = [0, 0, 0]",
     r"<string>:\d+: contacts\[0\]\.normal: an axis must have non-zero length"),
    ('child = "ground"', 'child = "grund"',
     r"<string>:\d+: contacts\[0\]\.child: unknown body 'grund' \(did you mean 'ground'\?\)"),
    ("mu = 0.4", "mu = 0.4\nfriction = 1",
     r"contacts\[0\]\.friction: unknown key 'friction'"),
    ('type = "point_with_friction"', 'type = "rigid"',
     r"contacts\[0\]\.mu: contact type 'rigid' takes no friction coefficient"),
    ("normal = [0, -1, 0]\n", "",
     r"contacts\[0\]\.normal: a point_with_friction contact needs a normal"),
])
def test_contact_errors_name_the_key_and_line(old, new, pattern):
    text = CONTACT.replace(old, new, 1)
    assert text != CONTACT
    with pytest.raises(ModelError, match=pattern):
        loads_model(text)


def test_contact_error_lines_point_at_the_key():
    text = CONTACT.replace("mu = 0.4", "mu = -0.4")
    line = text.splitlines().index("mu = -0.4") + 1
    with pytest.raises(ModelError, match=rf"<string>:{line}: contacts\[0\]\.mu"):
        loads_model(text)


def test_floating_joint_in_a_model_file():
    text = GOOD.replace('type = "revolute"\nparent = "ground"',
                        'type = "floating"\nparent = "ground"').replace(
        "axis = [0, 0, 1]\nactive = true", "active = true")
    mech = loads_model(text)
    assert mech.joints[0].type == "floating" and mech.n == 7
