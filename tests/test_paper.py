"""``manip paper``: every Section IV figure and the comparison table, end to end."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.image import imread

from manipulability import paper
from manipulability.cli import main
from manipulability.errors import InputError

DPI = 60
# figure sizes in inches as made by manipulability.paper, times DPI
EXPECTED_SIZE = {
    "fig5_two_finger_grasp": (11.0, 5.6), "fig6_3rpr_stable": (11.0, 11.0),
    "fig7_3rpr_unstable": (7.0, 7.4), "fig8_3rpr_near_unstable": (12.0, 6.0),
    "fig9_stewart_case1": (13.0, 11.0), "fig10_stewart_case2": (13.0, 11.0),
    "fig11_stewart_case3": (13.0, 11.0),
}


@pytest.fixture(scope="module")
def outdir(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "figures"
    assert main(["paper", str(out), "--dpi", str(DPI)]) == 0
    return out


def test_every_figure_is_written_non_blank_and_of_the_expected_size(outdir):
    assert set(EXPECTED_SIZE) == set(paper.FIGURES)
    for name, (w, h) in EXPECTED_SIZE.items():
        img = imread(outdir / f"{name}.png")
        assert img.shape[:2] == (round(h * DPI), round(w * DPI)), name
        grey = img[..., :3].mean(axis=-1)
        assert grey.std() > 0.05, f"{name} looks blank"  # white page has std 0
        assert (grey < 0.5).mean() > 0.005, f"{name} has almost no ink"
    assert not list(outdir.glob(".*partial*"))


def test_table_has_our_numbers_beside_the_papers(outdir):
    md = (outdir / "table.md").read_text(encoding="utf-8")
    # the paper's printed values (Section IV-C) and the honest note on 0.29
    for printed in ("{1.78, 1.43, 0.81}", "{2.31, 1.62, 0.29}", "{5.62, 1.69, 1.49}", "3.78",
                    "[-0.54 +0.12 -0.83]", "0.29 < 1/√6 = 0.408, unreachable"):
        assert printed in md
    # ours: pinned in tests/test_stewart.py (case 1 closed form 3√5/8, 3/4, 5/8)
    assert "{0.839, 0.750, 0.625}" in md
    with (outdir / "table.csv").open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(paper.comparison_rows())
    doc = json.loads((outdir / "table.json").read_text(encoding="utf-8"))
    assert doc["schema"] == "manipulability.paper" and doc["schema_version"] == 1
    case1 = doc["stewart_iv_c"][0]
    np.testing.assert_allclose(case1["lengths"], [3 * np.sqrt(5) / 8, 0.75, 0.625], rtol=1e-9)
    assert case1["paper_lengths"] == [1.78, 1.43, 0.81]
    assert doc["paper_case3"] == {"condition_number": 3.78, "longest_axis": [-0.54, 0.12, -0.83]}


def test_qualitative_rows_agree_and_ivc_rows_do_not():
    rows = {(r.example, r.quantity): r for r in paper.comparison_rows()}
    fig5 = [r for k, r in rows.items() if k[0] == "IV-A Fig. 5"]
    assert [r.agrees for r in fig5] == ["yes (qualitative)"] * 2
    assert "segment along x" in fig5[1].ours and "2-D ellipse" in fig5[0].ours
    assert rows[("IV-B Fig. 7", "unstable; passive-only motion θ̇1 = θ̇2 = −θ̇3 = 1")].agrees == "yes"
    ivc = [r for k, r in rows.items() if k[0].startswith("IV-C case")]
    assert all(r.agrees.startswith("no") for r in ivc)


def test_interrupted_run_keeps_finished_files(tmp_path, monkeypatch):
    def boom():
        raise KeyboardInterrupt

    monkeypatch.setitem(paper._MAKERS, "fig7_3rpr_unstable", boom)
    with pytest.raises(KeyboardInterrupt):
        paper.reproduce(tmp_path, dpi=30)
    assert (tmp_path / "table.md").exists()
    assert (tmp_path / "fig5_two_finger_grasp.png").exists()
    assert (tmp_path / "fig6_3rpr_stable.png").exists()
    assert not (tmp_path / "fig7_3rpr_unstable.png").exists()
    assert not list(tmp_path.glob(".*partial*"))


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_vector_formats(tmp_path, fmt):
    run = paper.reproduce(tmp_path, fmt=fmt, figures=("fig7_3rpr_unstable",))
    data = run.figures[0].read_bytes()
    assert run.figures[0].suffix == f".{fmt}"
    assert data.startswith(b"%PDF") if fmt == "pdf" else b"<svg" in data[:2000]


def test_bad_arguments(tmp_path):
    with pytest.raises(InputError, match="unknown figure format 'gif'"):
        paper.reproduce(tmp_path, fmt="gif")
    with pytest.raises(InputError, match="unknown figure 'fig99'"):
        paper.reproduce(tmp_path, figures=("fig99",))
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(InputError, match="cannot create output folder"):
        paper.reproduce(blocker / "sub")
