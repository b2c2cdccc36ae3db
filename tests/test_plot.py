"""Plot functions: they return Axes, draw what the ellipsoid says (segments for zero
axes, open lines for infinite ones) and never touch pyplot unless it is in use."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from manipulability import models, plot
from manipulability.ellipsoid import Ellipsoid
from manipulability.errors import InputError
from manipulability.mechanisms import planar_platform as pp
from manipulability.mechanisms.stewart import paper_stewart_cases


def _curves(ax):
    return [np.asarray(line.get_xydata()) for line in ax.get_lines()]


def test_ellipse_points_lie_on_the_ellipse():
    # an ellipse with semi-axes 2 and 0.5 along axes rotated by 30°: every drawn point
    # has gauge 1 (closed form x^T A diag(1/L^2) A^T x = 1)
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    e = Ellipsoid(np.array([[c, -s], [s, c]]), np.array([2.0, 0.5]))
    ax = plot.draw_ellipse(e, center=(1.0, -1.0), scale=1.0)
    assert ax.get_xlabel() == "" and ax.figure is not None
    pts = _curves(ax)[0] - [1.0, -1.0]
    np.testing.assert_allclose(e.gauge(pts), 1.0, rtol=1e-12)


def test_zero_axis_is_a_segment_and_infinite_axis_open_lines():
    seg = Ellipsoid(np.eye(2), np.array([1.5, 0.0]))
    ax = plot.draw_ellipse(seg)
    main = _curves(ax)[0]
    np.testing.assert_allclose(main, [[-1.5, 0.0], [1.5, 0.0]])  # along x, length 2 L
    band = Ellipsoid(np.eye(2), np.array([np.inf, 0.5]))
    ax = plot.draw_ellipse(band, inf_length=3.0)
    lines = _curves(ax)
    assert len(lines) == 2  # the band's two edges, y = ±0.5, extending ±3 in x
    np.testing.assert_allclose(sorted(line[0, 1] for line in lines), [-0.5, 0.5])
    np.testing.assert_allclose(np.abs(lines[0][:, 0]), 3.0)
    assert len(ax.texts) >= 3 and any(t.get_text() == "∞" for t in ax.texts)  # arrows + ∞


def test_scale_multiplies_the_drawn_lengths():
    e = Ellipsoid(np.eye(2), np.array([2.0, 1.0]))
    pts = _curves(plot.draw_ellipse(e, scale=0.25))[0]
    np.testing.assert_allclose(np.abs(pts).max(axis=0), [0.5, 0.25], rtol=1e-3)


def test_3rpr_fig7_shows_the_unstable_direction():
    ax = plot.plot_3rpr(pp.fig7_configuration())
    assert "unstable" in ax.get_title()
    assert ax.get_aspect() == 1.0 and ax.get_xlabel() == "x (world)" and ax.get_ylabel() == "y (world)"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("velocity ellipse" in t and "∞ axis" in t for t in labels)
    assert any("force ellipse" in t and "zero axis" in t for t in labels)


def test_3rpr_fig6_ellipse_matches_the_analysis():
    conf = pp.fig6_configurations()[1]
    ax = plot.plot_3rpr(conf, force=False, velocity_scale=1.0)
    e = conf.jacobians().analyze().velocity_ellipsoid
    t = np.asarray(conf.jacobians().extras["task_point"])
    ring = max(_curves(ax), key=len) - t
    np.testing.assert_allclose(e.gauge(ring), 1.0, rtol=1e-10)


def test_ellipsoid_3d_and_stewart_return_3d_axes():
    case = paper_stewart_cases()[0]
    e = case.analyze().velocity_ellipsoid
    ax = plot.plot_ellipsoid_3d(e)
    assert ax.name == "3d" and ax.get_zlabel() == "vz (task twist)"
    # the three principal-plane ellipses, each on the ellipsoid (gauge 1)
    rings = [line for line in ax.get_lines() if len(line.get_data_3d()[0]) > 50]
    assert len(rings) == 3
    for line in rings:
        np.testing.assert_allclose(e.gauge(np.stack(line.get_data_3d(), -1)), 1.0, rtol=1e-10)
    ax = plot.plot_stewart(case.mechanism, case.extras["position"], case.extras["rotation"])
    assert ax.name == "3d"
    with pytest.raises(InputError, match="3-D Axes"):
        plot.plot_ellipsoid_3d(e, ax=plot.new_axes())


def test_principal_ellipses_and_reference():
    e = Ellipsoid(np.eye(3), np.array([3.0, 2.0, 1.0]))
    ax = plot.plot_principal_ellipses(e, reference_lengths=(1.0, 1.0, 0.5))
    assert len(ax.get_legend().get_texts()) == 4
    with pytest.raises(InputError, match="3 entries"):
        plot.plot_principal_ellipses(e, reference_lengths=(1.0, 2.0))


def test_given_axes_is_returned_and_bad_components_rejected():
    ax = plot.new_axes()
    e3 = Ellipsoid(np.eye(3), np.array([3.0, 2.0, 1.0]), labels=("wz", "vx", "vy"))
    assert plot.draw_ellipse(e3, ax=ax) is ax  # projected onto vx, vy
    with pytest.raises(InputError, match="components"):
        plot.draw_ellipse(Ellipsoid(np.eye(3), np.ones(3)))
    with pytest.raises(InputError, match="scale"):
        plot.draw_ellipse(Ellipsoid(np.eye(2), np.ones(2)), scale=-1.0)


@pytest.mark.parametrize("name", sorted(models.names()))
def test_every_builtin_model_has_a_figure(name):
    fig = plot.model_figure(models.get(name))
    assert fig.axes


def test_library_grasp_drawing_shows_contacts_not_the_free_object_joint():
    from manipulability import models
    from manipulability.plot import mechanism_drawing

    problem = models.get("two-finger-grasp")
    d = mechanism_drawing(problem.mechanism, problem.q)
    assert d["contacts"].shape == (2, 3)
    # the contacts are the finger tips under the bar: (∓(1 - √2/2), 1 + √2/2)
    np.testing.assert_allclose(np.sort(d["contacts"][:, 0]), [-(1 - np.sqrt(0.5)), 1 - np.sqrt(0.5)],
                               atol=1e-9)
    np.testing.assert_allclose(d["contacts"][:, 1], 1 + np.sqrt(0.5), atol=1e-9)
    # only the two finger bases touch the ground: the free bar's planar joint is not drawn
    np.testing.assert_allclose(np.sort(d["ground"][:, 0]), [-1.0, 1.0], atol=1e-12)
