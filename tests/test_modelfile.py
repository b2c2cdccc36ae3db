"""Model files: round trips and the error messages for bad descriptions."""

from __future__ import annotations

import re

import numpy as np
import pytest

from manipulability import modelfile
from manipulability.errors import ModelError, format_key_path
from manipulability.modelfile import dumps_model, load_model, loads_model
from manipulability.multibody import library as lib
from model_texts import GOOD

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
    assert mech.jacobians(q).rows_of("contact") == {"touch": slice(0, 6)}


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


# ---------------------------------------------------------------- review defects
def _line(text, needle):
    """1-based line of the first line of ``text`` that contains ``needle``."""
    return next(i for i, s in enumerate(text.splitlines(), 1) if needle in s)


def test_a_file_that_is_not_utf8_is_a_one_line_model_error(tmp_path, capsys):
    from manipulability.cli import main

    path = tmp_path / "b.toml"
    path.write_bytes(b"\xff\xfe")
    with pytest.raises(ModelError, match=r"b\.toml:1: the model file is not UTF-8 text "
                                         r"\(byte 0xff at offset 0"):
        load_model(path)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("manip: error: ") and "is not UTF-8 text" in err
    assert "Traceback" not in err and err.count("\n") == 1


HUGE = "1" + "0" * 400  # beyond the float range: float(10**400) overflows


@pytest.mark.parametrize("fmt", ["toml", "yaml"])
def test_an_integer_beyond_the_float_range_names_the_key_and_line(fmt):
    old, new = (("point = [1, 0, 0]", f"point = [1, 0, {HUGE}]") if fmt == "toml"
                else ("point: [1, 0, 0]", f"point: [1, 0, {HUGE}]"))
    text = _bad(old, new, fmt)
    line = _line(text, HUGE)
    with pytest.raises(ModelError, match=rf"<string>:{line}: task\.point: expected finite "
                                         r"numbers; entry 2 is an integer of 401 digits "
                                         r"\(10000000…\), too large for a float"):
        loads_model(text, format=fmt)


def test_an_integer_beyond_the_float_range_in_a_scalar():
    with pytest.raises(ModelError, match=r"contacts\[0\]\.mu: expected a finite number; got "
                                         r"an integer of 401 digits"):
        loads_model(CONTACT.replace("mu = 0.4", f"mu = {HUGE}"))


@pytest.mark.parametrize("fmt", ["toml", "yaml"])
def test_an_axis_near_the_float_maximum_is_normalised_not_zeroed(fmt):
    # |(1e308, 1e308, 1e308)| and |(1.5e308, 0, 1.5e308)| overflow to inf; the unit
    # vectors are (1, 1, 1)/√3 and (1, 0, 1)/√2 (closed form)
    old, new = (("axis = [0, 0, 1]\nactive", "axis = [1e308, 1e308, 1e308]\nactive")
                if fmt == "toml" else
                ("axis: [0, 0, 1]\n    active", "axis: [1.0e+308, 1.0e+308, 1.0e+308]\n"
                                                "    active"))
    mech = loads_model(_bad(old, new, fmt), format=fmt)
    np.testing.assert_allclose(mech.joints[0].axis, np.ones(3) / np.sqrt(3), rtol=1e-15)
    text = CONTACT.replace("normal = [0, -1, 0]", "normal = [1.5e308, 0, 1.5e308]")
    np.testing.assert_allclose(loads_model(text).contacts[0].normal,
                               np.array([1.0, 0.0, 1.0]) / np.sqrt(2), rtol=1e-15)


def test_a_float_literal_beyond_the_float_range_is_rejected():
    # tomllib reads 1e309 as inf
    with pytest.raises(ModelError, match=r"<string>:10: joints\[0\]\.axis: expected finite "
                                         r"numbers; entry 0 is the number inf"):
        loads_model(_bad("axis = [0, 0, 1]\nactive", "axis = [1e309, 0, 1]\nactive"))


@pytest.mark.parametrize(("written", "hint"), [
    ("1e0", "1.0e+0"), ("1e-3", "1.0e-3"), ("1.5e3", "1.5e+3"), ("1.0e0", "1.0e+0"),
])
def test_yaml_exponent_numbers_read_as_strings_name_the_entry_and_the_fix(written, hint):
    text = _bad("axis: [0, 0, 1]\n    active", f"axis: [0, 0, {written}]\n    active", "yaml")
    with pytest.raises(ModelError, match=(
            rf"<string>:9: joints\[0\]\.axis: expected a list of 3 numbers; entry 2 is the "
            rf"string '{re.escape(written)}' \(YAML 1\.1 reads .*\); write {re.escape(hint)}$")):
        loads_model(text, format="yaml")
    # the suggested spelling is a number for PyYAML, with the value written
    fixed = loads_model(text.replace(written, hint), format="yaml")
    np.testing.assert_allclose(fixed.joints[0].axis, [0.0, 0.0, 1.0])
    import yaml

    assert yaml.safe_load(hint) == float(written)


def test_yaml_block_list_entries_get_their_own_line():
    text = _bad("axis: [0, 0, 1]\n    active", "axis:\n      - 0\n      - 0\n      - 1e-3\n"
                                                "    active", "yaml")
    with pytest.raises(ModelError, match=rf"<string>:{_line(text, '1e-3')}: joints\[0\]\.axis: "
                                         r".*entry 2 is the string '1e-3'"):
        loads_model(text, format="yaml")


def test_a_quoted_number_in_toml_says_to_drop_the_quotes():
    with pytest.raises(ModelError, match=r"entry 2 is the string '1'; write the number "
                                         r"without quotes"):
        loads_model(_bad("axis = [0, 0, 1]\nactive", 'axis = [0, 0, "1"]\nactive'))


def _with_loop(parent, child, name="c"):
    head, task = GOOD.split("[task]")
    return (head + f'[[loops]]\nname = "{name}"\ntype = "spherical"\nparent = "{parent}"\n'
            f'child = "{child}"\n\n[task]' + task)


@pytest.mark.parametrize(("text", "fmt", "needle", "pattern"), [
    (_bad('name = "j2"', 'name = "j1"'), "toml", 'name = "j1"\ntype = "revolute"\nparent = "a"',
     r"joints\[1\]\.name: duplicate name 'j1' \(also joints\[0\]\.name\)"),
    (_with_loop("a", "b", name="j2"), "toml", 'name = "j2"\ntype = "spherical"',
     r"loops\[0\]\.name: duplicate name 'j2' \(also joints\[1\]\.name\)"),
    (_bad('bodies = ["a", "b"]', 'bodies = ["a", "b", "c"]'), "toml", "bodies =",
     r"bodies\[2\]: body 'c' is not the child of any joint; every body needs a parent joint"),
    (_with_loop("b", "b"), "toml", 'child = "b"\n\n[task]',
     r"loops\[0\]\.child: parent and child are the same body 'b'"),
    (_bad('parent = "a"', 'parent = "b"'), "toml", 'child = "b"\norigin',
     r"joints\[1\]\.child: parent and child are the same body 'b'"),
    (_bad('bodies = ["a", "b"]', 'bodies = ["a", "b", "a"]'), "toml", "bodies =",
     r"bodies\[2\]: duplicate body name 'a' \(also bodies\[0\]\)"),
    (_bad('bodies = ["a", "b"]', 'ground = "a"\nbodies = ["a", "b"]'), "toml", "bodies =",
     r"bodies\[0\]: 'a' is the ground body \(ground = 'a'\) and must not be listed"),
    (_bad('bodies = ["a", "b"]', 'ground = "base"\nbodies = ["a", "b", "ground"]'), "toml",
     "bodies =", r"bodies\[2\]: 'ground' is reserved for the fixed body \(here ground = "
                 r"'base'\); give this body another name"),
    (_bad('bodies = ["a", "b"]', 'active = ["j1", "j1"]\nbodies = ["a", "b"]'), "toml",
     "active =", r"active\[1\]: joint 'j1' is listed twice \(also active\[0\]\)"),
    (_bad('bodies = ["a", "b"]', 'description = {a = 1}\nbodies = ["a", "b"]'), "toml",
     "description =", r"description: expected a string; got a table"),
    (_bad("parent: a", "parent: a\n    parent: b", "yaml"), "yaml", "parent: b",
     r"duplicate key 'parent' \(first given at line 13\); a mapping takes each key once"),
    (_bad("  components: [vx, vy]", "  components: [vx, vy]\n  body: a", "yaml"), "yaml",
     "body: a", r"duplicate key 'body' \(first given at line 18\)"),
    (_bad("components = [\"vx\", \"vy\"]", 'components = ["vx", "vy", "wx"]').replace(
        "bodies", "planar = true\nbodies"), "toml", "components =",
     r"task\.components: a planar mechanism has only wz, vx, vy; got \['wx'\]"),
], ids=["duplicate-joint", "loop-named-like-a-joint", "body-without-parent-joint",
        "loop-same-body", "joint-same-body", "duplicate-body", "ground-listed-as-body",
        "body-named-ground", "active-repeated", "description-not-a-string",
        "yaml-duplicate-key", "yaml-duplicate-task-key", "planar-task-component"])
def test_mechanism_level_errors_name_the_key_path_and_line(text, fmt, needle, pattern):
    line = text[:text.index(needle)].count("\n") + 1  # where the needle starts
    with pytest.raises(ModelError, match=rf"^<string>:{line}: {pattern}"):
        loads_model(text, format=fmt)


@pytest.mark.parametrize(("text", "got"), [("- a\n- b\n", "a list of 2 entries"),
                                           ("", "an empty document"),
                                           ("just text\n", "the string 'just text'")])
def test_a_yaml_top_level_that_is_not_a_mapping(text, got):
    with pytest.raises(ModelError, match=rf"^<string>: the top level must be a table "
                                         rf"\(mapping\) of keys \(format_version, .*\); "
                                         rf"got {got}$"):
        loads_model(text, format="yaml")


def test_yaml_merge_keys_may_still_override():
    text = GOOD_YAML.replace("  body: b\n", "  <<: {body: a}\n  body: b\n")
    assert loads_model(text, format="yaml").task.body == "b"


def test_a_suggestion_names_every_equally_close_body():
    text = GOOD.replace('"a"', '"prox1"').replace('"b"', '"prox2"')
    text = text.replace('parent = "prox1"', 'parent = "prox"')
    with pytest.raises(ModelError, match=r"unknown body 'prox' \(did you mean 'prox1' or "
                                         r"'prox2'\?\); expected one of: ground, prox1, prox2$"):
        loads_model(text)


def test_the_error_example_in_docs_models_md_is_what_the_code_prints():
    from pathlib import Path

    page = (Path(__file__).resolve().parents[1] / "docs" / "models.md").read_text()
    listing = re.search(r"```toml\n(.*?)```", page, re.S).group(1)
    assert listing.count('parent = "prox1"') == 1  # the second joint's parent
    example = re.search(r"saved as `five-bar\.toml`:\n\n```text\n(.*?)\n```", page,
                        re.S).group(1)
    with pytest.raises(ModelError) as info:
        loads_model(listing.replace('parent = "prox1"', 'parent = "prox"'),
                    source="five-bar.toml")
    assert str(info.value) == example


# ------------------------------------------------------------------ key paths as data
@pytest.mark.parametrize(("old", "new", "fmt", "key_path"), [
    ("format_version = 1\n", "", "toml", ("format_version",)),
    ('parent = "a"', 'parent = "aa"', "toml", ("joints", 1, "parent")),
    ("axis = [0, 0, 1]\nactive", "axis = [0, 0, 0]\nactive", "toml", ("joints", 0, "axis")),
    ('components = ["vx", "vy"]', 'components = ["vx", "vw"]', "toml",
     ("task", "components", 1)),
    ("origin = { xyz = [1, 0, 0] }", 'origin = { xyz = [1, 0, "a"] }', "toml",
     ("joints", 1, "origin", "xyz")),
    ('bodies = ["a", "b"]', 'bodies = ["a", "b", "c"]', "toml", ("bodies", 2)),
    ("[task]", "[task\n", "toml", ()),
    ("parent: ground", "parent: grund", "yaml", ("joints", 0, "parent")),
    ("origin: {xyz: [1, 0, 0]}", "origin: {xyz: [1, 0, 0], abc: 1}", "yaml",
     ("joints", 1, "origin", "abc")),
], ids=["top-level", "joint-key", "joint-builder", "list-entry", "nested-table",
        "mechanism-builder", "no-place", "yaml-joint-key", "yaml-nested"])
def test_model_file_errors_carry_the_key_path(old, new, fmt, key_path):
    with pytest.raises(ModelError) as info:
        loads_model(_bad(old, new, fmt), format=fmt)
    assert info.value.key_path == key_path
    if key_path:
        assert f": {format_key_path(key_path)}: " in str(info.value)


def _line_of(text: str, needle: str) -> int:
    return text[:text.index(needle)].count("\n") + 1


def test_a_builder_key_path_is_preferred_to_its_message(monkeypatch):
    """Builders that give ``key_path`` (relative to what they build) are located by it,
    whatever their message says; the message text after its location prefix is kept."""
    real_joint = modelfile.Joint

    def joint(name, *args, **kwargs):
        if name == "j2":
            raise ModelError("joint 'j2': the origin is off", key_path=("origin", "xyz"))
        return real_joint(name, *args, **kwargs)

    monkeypatch.setattr(modelfile, "Joint", joint)
    with pytest.raises(ModelError) as info:
        loads_model(GOOD)
    line = _line_of(GOOD, "origin = {")
    assert info.value.key_path == ("joints", 1, "origin", "xyz")
    assert str(info.value) == f"<string>:{line}: joints[1].origin.xyz: the origin is off"


def test_task_and_mechanism_key_paths_are_placed_in_the_document(monkeypatch):
    def task(*args, **kwargs):
        raise ModelError("task.point: made-up problem", key_path=("point",))

    monkeypatch.setattr(modelfile, "Task", task)
    with pytest.raises(ModelError) as info:
        loads_model(GOOD)
    assert info.value.key_path == ("task", "point")
    assert str(info.value) == f"<string>:{_line_of(GOOD, 'point =')}: task.point: made-up problem"
    monkeypatch.undo()

    def mechanism(*args, **kwargs):
        raise ModelError("joint 'j2'.child: made-up problem", key_path=("joints", 1, "child"))

    monkeypatch.setattr(modelfile, "Mechanism", mechanism)
    with pytest.raises(ModelError) as info:
        loads_model(GOOD)
    line = _line_of(GOOD, 'child = "b"')
    assert info.value.key_path == ("joints", 1, "child")
    assert str(info.value) == f"<string>:{line}: joints[1].child: made-up problem"


# ------------------------------------------- builder errors placed by their key path
def _joint_table(name, kind, parent, child, extra=""):
    return (f'[[joints]]\nname = "{name}"\ntype = "{kind}"\nparent = "{parent}"\n'
            f'child = "{child}"\n{extra}\n')


_PLANAR = GOOD.replace("bodies", "planar = true\nbodies").replace(
    'components = ["vx", "vy"]', 'components = ["wz", "vx", "vy"]')


def _with(text, block):
    head, task = text.split("[task]")
    return head + block + "[task]" + task


# Errors only the builders find (the loader's own checks pass): each must land on the
# line of its key, which the loader reads from ``exc.key_path`` alone.
_BUILDER_CASES = [
    ("universal-parallel-axes",
     GOOD.replace('type = "revolute"\nparent = "a"', 'type = "universal"\nparent = "a"')
     .replace('origin = { xyz = [1, 0, 0] }\naxis = [0, 0, 1]',
              'origin = { xyz = [1, 0, 0] }\naxis = [0, 0, 1]\naxis2 = [0, 0, 2]'),
     ("joints", 1, "axis2"), "axis2 = [0, 0, 2]", "must not be parallel to axis"),
    ("floating-cut-joint",
     _with(GOOD, '[[loops]]\nname = "c"\ntype = "floating"\nparent = "a"\nchild = "b"\n\n'),
     ("loops", 0, "type"), 'type = "floating"', "a floating cut joint constrains nothing"),
    ("cut-joint-without-axis",
     _with(GOOD, '[[loops]]\nname = "c"\ntype = "revolute"\nparent = "a"\nchild = "b"\n\n'),
     ("loops", 0, "axis"), '[[loops]]', "a revolute cut joint needs an axis"),
    ("contact-tangent-parallel-to-normal",
     CONTACT.replace("mu = 0.4", "mu = 0.4\ntangent = [0, 2, 0]"),
     ("contacts", 0, "tangent"), "tangent = [0, 2, 0]", None),
    ("planar-contact-normal-out-of-plane",
     _with(_PLANAR, '[[contacts]]\nname = "touch"\ntype = "planar_pivot"\nparent = "b"\n'
                    'child = "ground"\npoint = [1, 0, 0]\nnormal = [0, 1, 1]\n\n'),
     ("contacts", 0, "normal"), "normal = [0, 1, 1]", "needs a normal in the xy plane"),
    ("spatial-contact-in-planar-mechanism",
     _with(_PLANAR, CONTACT.split("[task]")[0].split(GOOD.split("[task]")[0])[1]),
     ("contacts", 0, "type"), 'type = "point_with_friction"', "needs planar contact models"),
    ("body-already-a-child",
     _with(GOOD, _joint_table("j3", "revolute", "ground", "b", "axis = [0, 0, 1]")),
     ("joints", 2, "child"), 'child = "b"\naxis = [0, 0, 1]\n[task]',
     "is already the child of joint 'j2'"),
    ("ground-as-a-child",
     _with(GOOD, _joint_table("j3", "revolute", "b", "ground", "axis = [0, 0, 1]")),
     ("joints", 2, "child"), 'child = "ground"', "the ground cannot be a child"),
    ("planar-task-component",
     GOOD.replace("bodies", "planar = true\nbodies").replace(
         'components = ["vx", "vy"]', 'components = ["vx", "vz"]'),
     ("task", "components"), "components =", "a planar mechanism has only wz, vx, vy"),
]


@pytest.mark.parametrize(("text", "key_path", "needle", "what"),
                         [c[1:] for c in _BUILDER_CASES], ids=[c[0] for c in _BUILDER_CASES])
def test_builder_errors_are_placed_by_their_key_path(text, key_path, needle, what):
    with pytest.raises(ModelError) as info:
        loads_model(text)
    assert info.value.key_path == key_path
    line = _line_of(text, needle)
    head = f"<string>:{line}: {format_key_path(key_path)}: "
    assert str(info.value).startswith(head), str(info.value)
    if what is not None:
        assert what in str(info.value)


@pytest.mark.parametrize(("text", "key_path", "needle", "what"),
                         [c[1:] for c in _BUILDER_CASES], ids=[c[0] for c in _BUILDER_CASES])
def test_builder_errors_need_no_message_to_be_placed(monkeypatch, text, key_path, needle, what):
    """The loader reads the place from ``key_path`` only: with every builder message
    reduced to a bare sentence, the errors still land on the same key and line."""
    def bare(cls):
        def build(*args, **kwargs):
            try:
                return cls(*args, **kwargs)
            except ModelError as exc:
                raise ModelError("something is wrong here", key_path=exc.key_path) from None
        return build

    for name in ("Joint", "LoopClosure", "Contact", "Task", "Mechanism"):
        monkeypatch.setattr(modelfile, name, bare(getattr(modelfile, name)))
    with pytest.raises(ModelError) as info:
        loads_model(text)
    assert info.value.key_path == key_path
    assert str(info.value) == (f"<string>:{_line_of(text, needle)}: "
                               f"{format_key_path(key_path)}: something is wrong here")


def test_a_builder_error_without_key_path_is_placed_at_its_object(monkeypatch):
    """No message parsing: a builder error that gives no key path is placed at the
    object being built, whatever its message looks like."""
    real_joint = modelfile.Joint

    def joint(name, *args, **kwargs):
        if name == "j2":
            raise ModelError("joint 'j2'.axis: made-up problem")
        return real_joint(name, *args, **kwargs)

    monkeypatch.setattr(modelfile, "Joint", joint)
    with pytest.raises(ModelError) as info:
        loads_model(GOOD)
    assert info.value.key_path == ("joints", 1)
