"""The hostile-input corpus (tests/hostile/): malformed calls of the Python API, model
files and command lines, each with its expected outcome — the library's own exception
with a message that names the fault, or for the CLI exit 2 with one line, no traceback,
no hang and no file outside the current folder."""

from __future__ import annotations

import contextlib
import os
import signal
from pathlib import Path

import pytest

from hostile.api_cases import API_CASES
from hostile.cli_cases import CLI_CASES
from hostile.model_cases import GOOD, MODEL_CASES
from manipulability import ManipulabilityError, modelfile
from manipulability.cli import main
from manipulability.errors import ModelError
from manipulability.modelfile import load_model

#: Seconds any one case may take before it counts as a hang.
HANG = 10


@contextlib.contextmanager
def no_hang(seconds: int = HANG):
    if not hasattr(signal, "setitimer"):   # pragma: no cover - Windows
        yield
        return

    def hung(signum, frame):
        raise TimeoutError(f"hung for more than {seconds} s")

    old = signal.signal(signal.SIGALRM, hung)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_the_corpus_is_large_enough():
    assert len(API_CASES) + len(MODEL_CASES) + len(CLI_CASES) + len(SPECIAL_FILES) >= 150


@pytest.mark.parametrize("name, call, exc, words", API_CASES, ids=[c[0] for c in API_CASES])
def test_api(name, call, exc, words):
    with no_hang(), pytest.raises(exc) as info:
        call()
    assert isinstance(info.value, ManipulabilityError)
    text = str(info.value)
    assert len(text) < 2000 and "\n" not in text
    for w in words:
        assert w in text, text


def _one_line_exit_2(capsys, argv):
    with no_hang():
        code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err and "\x1b" not in err and len(err) < 2200
    return err


@pytest.mark.parametrize("name, fmt, text, words", MODEL_CASES, ids=[c[0] for c in MODEL_CASES])
def test_model_file(tmp_path, capsys, name, fmt, text, words):
    path = tmp_path / f"m.{fmt}"
    path.write_text(text, encoding="utf-8")
    with no_hang(), pytest.raises(ModelError) as info:
        load_model(path)
    message = str(info.value)
    assert len(message) <= modelfile.MAX_MESSAGE + 100
    for w in words:
        assert w in message, message
    err = _one_line_exit_2(capsys, ["validate", str(path)])
    assert str(path) in err or "m." in err


def _special_files(tmp: Path) -> dict[str, Path]:
    tmp.mkdir()
    model = tmp / "model.toml"
    model.write_text(GOOD)
    hostile = tmp / "hostile.toml"
    hostile.write_text(GOOD.replace('name = "pendulum-pair"', 'name = "../../escaped"'))
    folder = tmp / "folder.toml"
    folder.mkdir()
    out = {"model": model, "hostile": hostile, "dir": folder}
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp / "pipe.toml")
        out["fifo"] = tmp / "pipe.toml"
    if os.path.exists("/dev/zero"):
        (tmp / "zero.yaml").symlink_to("/dev/zero")
        out["zero"] = tmp / "zero.yaml"
    return out


@pytest.mark.parametrize("name, argv, words", CLI_CASES, ids=[c[0] for c in CLI_CASES])
def test_cli(tmp_path, capsys, monkeypatch, name, argv, words):
    files = _special_files(tmp_path / "in")
    needed = [k for k in ("fifo", "zero") if any("{" + k + "}" in a for a in argv)]
    for k in needed:
        if k not in files:
            pytest.skip(f"no {k} on this platform")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    before = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if work not in
                    p.parents and p != work)
    args = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    err = _one_line_exit_2(capsys, args)
    for w in words:
        assert w in err, err
    after = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if work not in
                   p.parents and p != work)
    assert after == before, "a file was written outside the current folder"


# special files and sizes given as model files (the library error, and the CLI's one line)
SPECIAL_FILES = ["fifo", "zero", "dir", "missing", "too large", "not utf-8", "bom utf-8",
                 "suffix", "urandom", "null", "symlink loop"]


@pytest.mark.parametrize("kind", SPECIAL_FILES)
def test_special_file(tmp_path, capsys, kind):
    p = tmp_path / "m.toml"
    words: tuple[str, ...]
    if kind == "fifo":
        if not hasattr(os, "mkfifo"):
            pytest.skip("no FIFOs")
        os.mkfifo(p)
        words = ("FIFO",)
    elif kind in ("zero", "urandom", "null"):
        if not os.path.exists(f"/dev/{kind}"):
            pytest.skip(f"no /dev/{kind}")
        p.symlink_to(f"/dev/{kind}")
        words = ("character device",)
    elif kind == "dir":
        p.mkdir()
        words = ("is a directory",)
    elif kind == "missing":
        words = ("cannot read",)
    elif kind == "too large":
        p.write_text(GOOD + "#" * (modelfile.MAX_FILE_BYTES + 1))
        words = ("more than the limit",)
    elif kind == "not utf-8":
        p.write_bytes(GOOD.encode() + b"# \xff\xfe\n")
        words = ("not UTF-8", "0xff")
    elif kind == "bom utf-8":        # accepted: the model is valid
        p.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
        assert load_model(p).name == "pendulum-pair"
        assert main(["validate", str(p)]) == 0
        return
    elif kind == "suffix":
        p = tmp_path / "m.json"
        p.write_text(GOOD)
        words = ("unknown model-file suffix",)
    else:
        p.symlink_to(tmp_path / "m.toml")
        words = ("cannot read",)
    with no_hang(), pytest.raises(ModelError) as info:
        load_model(p)
    for w in words:
        assert w in str(info.value), str(info.value)
    err = _one_line_exit_2(capsys, ["validate", str(p) if kind != "suffix" else f"./{p.name}"]
                           if kind != "suffix" else ["validate", str(p)])
    assert err.startswith("manip: error:")
