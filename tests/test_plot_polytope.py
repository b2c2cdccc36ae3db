"""Polytope drawings: they draw what the polytope is (2-D, flat, unbounded, 3-D)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from manipulability import models
from manipulability.errors import InputError
from manipulability.plot import new_axes
from manipulability.plot_polytope import draw_polygon, draw_polytope_3d
from manipulability.polytope import Polytope, force_polytope, velocity_polytope


def test_polygon_band_segment_and_3d(tmp_path):
    ax = new_axes()
    v = velocity_polytope(models.get("five-bar"))
    draw_polygon(v, center=(1.0, 2.0), scale=0.5, ax=ax, label="v")
    xs, _ = ax.lines[0].get_data()
    assert np.allclose(sorted(set(np.round(xs, 9))),
                       sorted(set(np.round(1.0 + 0.5 * v.vertices[:, 0], 9))))
    fig7 = models.get("3rpr-fig7")
    draw_polygon(velocity_polytope(fig7), ax=ax, inf_length=2.0)  # band with arrowheads
    draw_polygon(force_polytope(fig7), ax=ax)  # a segment
    assert len(ax.texts) >= 4
    ax.figure.savefig(tmp_path / "p2.png")
    ax3 = new_axes(projection="3d")
    s = models.get("gough-stewart-paper-case1")
    p = velocity_polytope(s)
    draw_polytope_3d(p, ax=ax3, label="v")
    ax3.figure.savefig(tmp_path / "p3.png")  # facets are projected when drawn
    assert len(ax3.collections[0].get_paths()) == len(p.faces) == 30
    with pytest.raises(InputError, match="3-component"):
        draw_polytope_3d(v)
    with pytest.raises(InputError, match="unbounded"):
        draw_polytope_3d(Polytope.from_vertices(np.zeros((1, 3)), lineality=np.eye(3)[:, :1]))


def test_one_sided_unbounded_polygon_draws_arrows_on_its_rays():
    strip = Polytope.from_vertices([[-1.0, 0.0], [1.0, 0.0]], rays=[[0.0], [1.0]])
    ax = draw_polygon(strip, inf_length=2.0)
    assert len(ax.texts) == 2  # one arrowhead per vertex along the ray
    ys = np.concatenate([ln.get_ydata() for ln in ax.lines])
    assert np.max(ys) == pytest.approx(2.0) and np.min(ys) == pytest.approx(0.0)
