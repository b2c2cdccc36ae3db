"""The command line with hostile names and failing disks: files land where they should,
the terminal shows characters (never escape sequences), every failure is one line."""

from __future__ import annotations

import errno
import json
from pathlib import Path

import pytest

from manipulability import _files, paper
from manipulability.cli import main
from manipulability.models import model_file

FIVE_BAR = model_file("five-bar")
FIVE_BAR_Q = "0.14,1.68,2.84,-1.85"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _model(tmp_path: Path, name: str, file: str = "m.toml") -> Path:
    text = FIVE_BAR.read_text().replace('name = "five-bar"', f"name = {json.dumps(name)}")
    p = tmp_path / file
    p.write_text(text)
    return p


@pytest.mark.parametrize("name", ["../../escaped", "/tmp/absolute", "a/b", "..", "\x1b[31mx"])
def test_plot_names_its_file_after_what_the_user_typed_never_the_model_name(
        capsys, tmp_path, monkeypatch, name):
    pytest.importorskip("matplotlib")
    work = tmp_path / "work" / "here"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    model = _model(tmp_path, name)
    code, out, err = run(capsys, "plot", str(model), "--config", FIVE_BAR_Q, "--dpi", "20")
    assert code == 0, err
    assert sorted(p.name for p in work.iterdir()) == ["m.png"]
    assert sorted(p.name for p in (tmp_path / "work").iterdir()) == ["here"]
    assert out.strip() == "m.png"


def test_plot_of_a_builtin_is_named_as_typed(capsys, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    code, out, _ = run(capsys, "plot", "octahedral-truss-singular", "--dpi", "20")
    assert code == 0 and out.strip() == "octahedral-truss-singular.png"
    assert (tmp_path / "octahedral-truss-singular.png").is_file()
    assert not (tmp_path / "octahedral-truss.png").exists()


def test_safe_file_stem_is_one_component():
    for text in ("../../x", "/etc/passwd", "a\\b", "..", ".hidden", "x\x00y", "\x1b[2J", "",
                 "C:evil", "a" * 1000):
        stem = _files.safe_file_stem(text)
        assert stem and "/" not in stem and "\\" not in stem and not stem.startswith(".")
        assert all(ord(c) >= 32 for c in stem) and len(stem) <= 100
        assert Path(stem).name == stem


def _failing_savefig(monkeypatch):
    from matplotlib.figure import Figure

    def savefig(self, fname, **kwargs):
        Path(fname).write_bytes(b"\x89PNG partial")      # some bytes, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", savefig)


def test_plot_on_a_full_disk_is_one_line_and_leaves_nothing(capsys, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "planar-2r.png").write_bytes(b"the previous figure")
    _failing_savefig(monkeypatch)
    code, out, err = run(capsys, "plot", "planar-2r")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "No space left on device" in err and "Traceback" not in err
    assert [p.name for p in tmp_path.iterdir()] == ["planar-2r.png"]
    assert (tmp_path / "planar-2r.png").read_bytes() == b"the previous figure"


def test_plot_onto_a_directory_is_one_line(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    target = tmp_path / "fig.png"
    target.mkdir()
    code, _, err = run(capsys, "plot", "planar-2r", "-o", str(target), "--dpi", "20")
    assert code == 2 and err.count("\n") == 1 and "cannot write" in err
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"] and target.is_dir()


def test_paper_turns_a_directory_where_a_figure_goes_into_its_error(tmp_path):
    pytest.importorskip("matplotlib")
    (tmp_path / "fig7_3rpr_unstable.png").mkdir()
    with pytest.raises(paper.InputError, match=r"cannot write .*fig7_3rpr_unstable\.png"):
        paper.reproduce(tmp_path, figures=("fig7_3rpr_unstable",), dpi=20)
    assert not list(tmp_path.glob(".*partial"))


def test_paper_on_a_full_disk_is_one_line(capsys, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    _failing_savefig(monkeypatch)
    with pytest.raises(paper.InputError, match="No space left on device"):
        paper.reproduce(tmp_path, figures=("fig7_3rpr_unstable",), dpi=20)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv", "table.json", "table.md"]


def test_paper_with_a_directory_where_a_table_goes_exits_2(capsys, tmp_path):
    (tmp_path / "table.md").mkdir()
    code, _, err = run(capsys, "paper", str(tmp_path))
    assert code == 2 and err.count("\n") == 1 and "cannot write" in err and "table.md" in err


@pytest.mark.parametrize("command", [["validate"], ["analyze", "--config", FIVE_BAR_Q],
                                     ["analyze", "--config", FIVE_BAR_Q, "--format", "json"]])
def test_control_characters_in_names_never_reach_the_terminal(capsys, tmp_path, command):
    model = _model(tmp_path, "\x1b[31mred\x1b[0m\u202eevil\x07\x9b2J\x7f")
    code, out, err = run(capsys, command[0], str(model), *command[1:])
    assert code == 0, err
    for raw in ("\x1b", "\u202e", "\x07", "\x9b", "\x7f"):
        assert raw not in out and raw not in err
    if "json" in command:
        doc = json.loads(out)
        assert doc["model"] == str(model)
        assert doc["description"].startswith("\x1b[31mred")   # the data itself is kept exact
    else:
        assert "\\x1b[31mred" in out


def test_control_characters_in_errors_are_escaped(capsys, tmp_path):
    bad = _model(tmp_path, "x").read_text().replace('parent = "prox1"', 'parent = "\\u001b[2J"')
    p = tmp_path / "bad\x1b[1m.toml"
    p.write_text(bad)
    code, _, err = run(capsys, "validate", str(p))
    assert code == 2 and "\x1b" not in err and "\\x1b[1m" in err and err.count("\n") == 1


def test_json_model_field_is_what_the_user_typed(capsys, tmp_path):
    model = _model(tmp_path, "inner-name")
    code, out, _ = run(capsys, "analyze", str(model), "--config", FIVE_BAR_Q, "--format", "json")
    doc = json.loads(out)
    assert code == 0 and doc["model"] == str(model) and doc["description"].startswith("inner-name")
    code, out, _ = run(capsys, "analyze", "octahedral-truss-singular", "--format", "json")
    assert json.loads(out)["model"] == "octahedral-truss-singular"
    code, out, _ = run(capsys, "analyze", "octahedral-truss-singular")
    assert out.startswith("octahedral-truss-singular: ")


def test_error_lines_are_capped(capsys, tmp_path):
    p = tmp_path / ("x" * 200 + ".toml")
    p.write_text("format_version = 1\nbodies = [" + ", ".join(f'"{"b" * 50}{i}"' for i in range(3000))
                 + "]\n[task]\nbody = \"nope\"\n")
    code, _, err = run(capsys, "validate", str(p))
    assert code == 2 and err.count("\n") == 1 and len(err) < 2200
