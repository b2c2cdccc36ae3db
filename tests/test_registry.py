"""The registry of built-in models: one entry in one place, everything else follows.

Every shipped model file is generated from its constructor and must equal it; every
entry's configuration must assemble its own mechanism; the documentation's model
table (docs/models.md) has one row per entry; ``manip models`` lists every entry.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from manipulability import models
from manipulability.cli import main
from manipulability.errors import InputError
from manipulability.modelfile import load_model
from manipulability.multibody import library as lib

DOCS = Path(__file__).resolve().parents[1] / "docs" / "models.md"
MECHANISM_ENTRIES = [n for n, e in models.entries().items() if e.mechanism is not None]


def docs_table_problems(text: str) -> tuple[set[str], set[str]]:
    """(registered models without a row, rows naming no registered model) of the
    table under '## The library' in docs/models.md."""
    section = text.split("## The library", 1)[1]
    rows = re.findall(r"^\| ([^|]+?) \|", section, flags=re.MULTILINE)
    documented = {r.strip() for r in rows} - {"model", "---"}
    registered = set(models.names())
    return registered - documented, documented - registered


def file_problems() -> list[str]:
    """Names of the general-builder entries whose shipped file is missing or stale."""
    stale = {p.name for p in models.stale_files()}
    return [n for n, e in models.entries().items()
            if e.mechanism is not None and f"{e.file}.toml" in stale]


def test_every_shipped_file_is_its_constructors_output():
    assert file_problems() == [], "run: python -m manipulability.models regenerate"
    shipped = {p.name for p in models.MODEL_DIR.glob("*.toml")}
    generated = {p.name for p in models.generated_files()}
    assert shipped == generated, "a shipped model file has no registry entry"


@pytest.mark.parametrize("name", MECHANISM_ENTRIES)
def test_file_loads_to_the_constructors_jacobians(name):
    entry = models.entries()[name]
    built, loaded = entry.mechanism(), load_model(models.model_file(name))
    q = np.asarray(entry.configuration()) + np.random.default_rng(3).uniform(-0.1, 0.1, built.n)
    a, b = built.jacobians(q), loaded.jacobians(q)
    np.testing.assert_allclose(a.J_C, b.J_C, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.J_T, b.J_T, rtol=0, atol=1e-12)
    assert a.joint_labels == b.joint_labels and a.task_labels == b.task_labels


@pytest.mark.parametrize("name", MECHANISM_ENTRIES)
def test_configuration_belongs_to_its_mechanism(name):
    """The configuration helper and the constructor cannot disagree: the entry's
    coordinates close every loop of the entry's own mechanism."""
    entry = models.entries()[name]
    residual = entry.mechanism().residual(np.asarray(entry.configuration()))
    assert max(residual.values(), default=0.0) < 1e-9
    system = models.get(name)
    assert system.name == name and float(np.max(system.residual)) < 1e-9


def test_five_bar_configuration_reads_the_mechanism_it_is_given():
    long = lib.five_bar(base=1.4, proximal=1.1, distal=1.3)
    q = lib.five_bar_configuration(long, (0.1, 1.5))
    assert max(long.residual(q).values()) < 1e-12
    point, _ = long.task_pose(q)
    np.testing.assert_allclose(point[:2], [0.1, 1.5], atol=1e-12)
    with pytest.raises(InputError, match="not a five-bar"):
        lib.five_bar_configuration(lib.planar_3rrr(), (0.1, 1.5))


def test_docs_table_has_one_row_per_entry():
    missing, extra = docs_table_problems(DOCS.read_text(encoding="utf-8"))
    assert missing == set() and extra == set()


def test_adding_a_model_is_one_registration(capsys):
    """A throwaway model registered in one place shows up in `manip models`, and the
    docs-table and file checks flag what it still lacks."""
    models.register_mechanism(
        "throwaway-five-bar", "a five-bar with longer links (test entry)",
        lambda: lib.five_bar(distal=1.5, name="throwaway-five-bar"),
        lambda: lib.five_bar_configuration(lib.five_bar(distal=1.5), (0.1, 1.6)))
    try:
        assert main(["models"]) == 0
        assert "throwaway-five-bar" in capsys.readouterr().out
        missing, _ = docs_table_problems(DOCS.read_text(encoding="utf-8"))
        assert missing == {"throwaway-five-bar"}
        assert file_problems() == ["throwaway-five-bar"]  # its file is not generated yet
        assert main(["analyze", "throwaway-five-bar"]) == 0
        assert "throwaway-five-bar" in capsys.readouterr().out
    finally:
        models.unregister("throwaway-five-bar")
    assert "throwaway-five-bar" not in models.names()


def test_registry_refuses_bad_names_and_duplicates():
    with pytest.raises(InputError, match="already registered"):
        models.register("five-bar", "again", lambda: models.get("planar-2r"))
    for bad in ("", "../x", "a b", ".hidden"):
        with pytest.raises(InputError, match="model name"):
            models.register(bad, "bad", lambda: models.get("planar-2r"))


def test_regenerate_check_reports_no_stale_file(capsys):
    assert models._regenerate(["regenerate", "--check"]) == 0
    assert "0 model file(s) stale" in capsys.readouterr().out
    assert models._regenerate(["nonsense"]) == 2
