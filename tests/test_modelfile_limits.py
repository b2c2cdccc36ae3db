"""Model files that are hostile rather than wrong: every one fails fast, on one bounded line."""

from __future__ import annotations

import os
import threading
import time

import pytest

from manipulability import modelfile
from manipulability.errors import ModelError
from manipulability.modelfile import load_model, loads_model
from model_texts import GOOD


def _one_line_error(call, *words):
    with pytest.raises(ModelError) as exc:
        call()
    text = str(exc.value)
    assert len(text) <= modelfile.MAX_MESSAGE + 100
    for w in words:
        assert w in text, text
    return exc.value


def test_a_file_above_the_size_cap_is_refused_and_the_cap_is_configurable(tmp_path, monkeypatch):
    p = tmp_path / "m.toml"
    p.write_text(GOOD)
    _one_line_error(lambda: load_model(p, max_bytes=100), "more than the limit of 100 bytes")
    monkeypatch.setenv("MANIPULABILITY_MAX_MODEL_BYTES", "100")
    _one_line_error(lambda: load_model(p), "MANIPULABILITY_MAX_MODEL_BYTES")
    _one_line_error(lambda: loads_model(GOOD), "more than the limit")
    monkeypatch.setenv("MANIPULABILITY_MAX_MODEL_BYTES", "lots")
    _one_line_error(lambda: load_model(p), "positive whole number")
    monkeypatch.delenv("MANIPULABILITY_MAX_MODEL_BYTES")
    assert load_model(p).n == 2


@pytest.mark.parametrize("fmt, text, line", [
    ("toml", "a = " + "[" * 5000 + "]" * 5000 + "\n", 1),
    ("toml", "x = 1\na = " + "{b = " * 3000 + "1" + "}" * 3000 + "\n", 2),
    ("yaml", "a: " + "[" * 5000 + "]" * 5000 + "\n", 1),
    ("yaml", "".join("  " * i + "a:\n" for i in range(3000)) + "  " * 3000 + "x\n", 32),
], ids=["toml-arrays", "toml-inline-tables", "yaml-flow", "yaml-block"])
def test_deep_nesting_is_refused_without_recursion_error(fmt, text, line):
    exc = _one_line_error(lambda: loads_model(text, format=fmt, source="m"),
                          f"m:{line}:", "nested deeper than 32")
    assert not isinstance(exc.__context__, RecursionError)


def test_brackets_inside_strings_and_comments_do_not_count_as_nesting():
    text = GOOD.replace('name = "pendulum-pair"',
                        'name = "' + "[" * 100 + '" # ' + "{" * 100 + "\n"
                        "description = '''" + "[" * 100 + "'''")
    assert loads_model(text).name == "[" * 100


def test_a_yaml_alias_bomb_is_refused_before_it_is_expanded():
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [" + ", ".join([f"*{chr(97 + i)}"] * 10) + "]\n"
        for i in range(9))
    text = "format_version: 1\n" + bomb + "task: *j\n"
    start = time.perf_counter()
    _one_line_error(lambda: loads_model(text, format="yaml", source="b.yaml"), "alias")
    assert time.perf_counter() - start < 5


def test_a_yaml_alias_bomb_below_the_node_cap_still_prints_a_short_message():
    text = ("format_version: 1\nx: &x [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n"
            "y: &y [*x, *x, *x, *x, *x, *x, *x, *x, *x, *x]\n"
            "z: &z [*y, *y, *y, *y, *y, *y, *y, *y, *y, *y]\n"
            "task: {body: b, components: *z}\nbodies: [b]\n")
    _one_line_error(lambda: loads_model(text, format="yaml"), "unknown key 'x'")
    text = "format_version: 1\nbodies: [b]\nz: &z [[1, 2, 3]]\ntask: {components: *z}\n"
    _one_line_error(lambda: loads_model(text, format="yaml"))


def test_a_recursive_yaml_alias_is_refused():
    _one_line_error(lambda: loads_model("format_version: 1\nbodies: &b [1, *b]\n",
                                        format="yaml"), "recursive")


def test_error_messages_are_capped():
    text = GOOD.replace('parent = "a"', 'parent = "' + "x" * 1_000_000 + '"')
    _one_line_error(lambda: loads_model(text), "joints[1].parent", "unknown body")
    many = GOOD.replace('bodies = ["a", "b"]', "bodies = [" + ", ".join(
        f'"b{i}"' for i in range(5000)) + ', "a", "b"]')
    exc = _one_line_error(lambda: loads_model(many.replace('body = "b"', 'body = "q"')),
                          "more)")
    assert "b4999" not in str(exc)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_fails_fast(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    result: list[BaseException] = []

    def read():
        try:
            load_model(fifo)
        except BaseException as exc:
            result.append(exc)

    t = threading.Thread(target=read, daemon=True)
    t.start()
    t.join(5)
    assert not t.is_alive(), "reading a FIFO blocked"
    assert isinstance(result[0], ModelError) and "FIFO" in str(result[0])


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_devices_fail_fast(tmp_path, device):
    if not os.path.exists(device):
        pytest.skip(f"no {device}")
    link = tmp_path / "dev.yaml"
    link.symlink_to(device)
    _one_line_error(lambda: load_model(link), "character device", "not a regular file")


def test_a_directory_fails_fast(tmp_path):
    d = tmp_path / "model.toml"
    d.mkdir()
    _one_line_error(lambda: load_model(d), "is a directory")


@pytest.mark.parametrize("old, new, words", [
    ("xyz = [1, 0, 0]", "xyz = [1e300, 0, 0]", ["m.toml:18", "joints[1].origin.xyz",
                                                "entry 0", "too large for a length"]),
    ("xyz = [1, 0, 0]", "xyz = [1, 0, 0], rpy = [0, 0, 1e20]",
     ["m.toml:18", "joints[1].origin.rpy", "entry 2", "angle"]),
    ("point = [1, 0, 0]", "point = [0, -2e12, 0]", ["task.point", "entry 1"]),
])
def test_values_that_would_overflow_downstream_are_refused_at_their_key(tmp_path, old, new,
                                                                       words):
    p = tmp_path / "m.toml"
    p.write_text(GOOD.replace(old, new))
    exc = _one_line_error(lambda: load_model(p), *words)
    assert "screw" not in str(exc)


def test_format_version_must_be_an_integer():
    _one_line_error(lambda: loads_model(GOOD.replace("format_version = 1", "format_version = 1.0")),
                    "format_version", "expected the integer 1", "1.0")
    _one_line_error(lambda: loads_model(GOOD.replace("format_version = 1", "format_version = 2")),
                    "unsupported version 2")


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    p = tmp_path / "m.toml"
    p.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert load_model(p).name == "pendulum-pair"
    assert loads_model("\ufeff" + GOOD).name == "pendulum-pair"
    y = tmp_path / "m.yaml"
    y.write_bytes(b"\xef\xbb\xbfformat_version: 1\nbodies: [a]\njoints: [{name: j, type: revolute,"
                  b" parent: ground, child: a, axis: [0, 0, 1], active: true}]\n"
                  b"task: {body: a, components: [wz]}\n")
    assert load_model(y).n == 1


def _chain(n: int) -> str:
    out = ["format_version = 1", 'name = "chain"',
           "bodies = [" + ", ".join(f'"b{i}"' for i in range(n)) + "]"]
    for i in range(n):
        parent = "ground" if i == 0 else f"b{i - 1}"
        out += ["[[joints]]", f'name = "q{i}"', 'type = "revolute"', f'parent = "{parent}"',
                f'child = "b{i}"', "origin = { xyz = [0.1, 0, 0] }", "axis = [0, 0, 1]",
                "active = true"]
    out += ["[task]", f'body = "b{n - 1}"', 'components = ["wz", "vx", "vy"]']
    return "\n".join(out) + "\n"


def test_reading_a_long_chain_grows_linearly(monkeypatch):
    """The model-file layer is linear in the number of joints (name look-ups in dicts,
    identity poses built directly); the general builder's own checks are measured
    elsewhere."""
    monkeypatch.setattr(modelfile, "Mechanism", lambda *a, **k: None)
    small, large = _chain(250), _chain(2000)

    def best(text):
        times = []
        for _ in range(2):
            t = time.perf_counter()
            loads_model(text)
            times.append(time.perf_counter() - t)
        return min(times)

    ratio = best(large) / best(small)
    assert ratio < 8 * 2, f"8x the joints took {ratio:.1f}x the time (quadratic?)"
