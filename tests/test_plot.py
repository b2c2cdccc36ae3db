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


# ------------------------------------------------- overlays, labels, titles, drawings
def test_ellipsoid_3d_overlays_a_users_axes_at_a_position():
    e = paper_stewart_cases()[0].analyze().velocity_ellipsoid
    ax = plot.new_axes(projection="3d")
    ax.plot([5.0, 6.0], [5.0, 6.0], [5.0, 6.0], color="k")      # the user's own drawing
    out = plot.plot_ellipsoid_3d(e, ax=ax, center=(1.0, 2.0, 3.0), scale=0.5)
    assert out is ax
    r = 0.5 * float(e.lengths[-1])                     # the drawn ellipsoid reaches at least this far
    for lim, c in ((ax.get_xlim(), 1.0), (ax.get_ylim(), 2.0), (ax.get_zlim(), 3.0)):
        assert lim[0] <= c - r and lim[1] >= 6.0        # both drawings are in view
    assert ax.get_xlabel() == "x (world)" and ax.get_zlabel() == "z (world)"
    assert "drawn ×0.5" in ax.get_title()


def test_projection_is_named_in_titles():
    system = models.get("two-arm-box")
    ax = plot.plot_ellipsoid_3d(system.analyze().velocity_ellipsoid)
    assert "projection of the 6-D velocity ellipsoid onto vx, vy, vz" in ax.get_title().replace(
        "\n", " ")
    fig = plot.model_figure(system)
    assert "projection" in fig.axes[1].get_legend().get_texts()[-1].get_text()


def test_force_axes_are_labelled_as_wrenches():
    res = models.get("planar-2r").analyze()
    fig = plot.model_figure(models.get("planar-2r"), analysis=res)
    assert fig.axes[0].get_xlabel() == "vx (task twist)"
    assert fig.axes[1].get_xlabel() == "fx (task wrench)"


def test_long_titles_are_wrapped_inside_the_figure():
    fig = plot.model_figure(models.get("octahedral-truss-singular"))
    fig.draw_without_rendering()
    box = fig._suptitle.get_window_extent()
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width
    ax = plot.new_axes(figsize=(3.0, 3.0))
    plot.plot_3rpr(pp.fig7_configuration(), ax=ax, title="a very long title " * 6)
    assert "\n" in ax.get_title()
    ax.figure.draw_without_rendering()
    box = ax.title.get_window_extent()
    assert box.x0 >= 0 and box.x1 <= ax.figure.bbox.width


@pytest.mark.parametrize("name", ["delta", "quadruped", "two-arm-box", "three-finger-grasp"])
def test_spatial_mechanisms_are_drawn_in_3d_with_their_ellipsoid(name):
    fig = plot.model_figure(models.get(name))
    assert len(fig.axes) == 2 and all(a.name == "3d" for a in fig.axes)
    mech_ax = fig.axes[1]
    assert mech_ax.get_xlabel() == "x (world)"
    texts = [t.get_text() for t in mech_ax.get_legend().get_texts()]
    assert any("at the task point" in t for t in texts) and "task point" in texts
    rings = [line for line in mech_ax.get_lines() if len(line.get_data_3d()[0]) > 50]
    assert rings, "the ellipsoid's principal-plane ellipses are drawn on the mechanism"


def test_coupler_point_is_a_corner_of_its_body():
    from manipulability.multibody import Joint, LoopClosure, Mechanism, Task
    from manipulability.spatial import make_transform

    def at(x, y=0.0):
        return make_transform(np.eye(3), [x, y, 0.0])

    z = [0.0, 0.0, 1.0]
    four_bar = Mechanism(
        ["crank", "coupler", "rocker"],
        [Joint("a", "revolute", "ground", "crank", origin=at(0.0), axis=z, active=True),
         Joint("b", "revolute", "crank", "coupler", origin=at(0.4), axis=z),
         Joint("c", "revolute", "ground", "rocker", origin=at(1.0), axis=z)],
        [LoopClosure("d", "revolute", "coupler", "rocker", origin=at(1.0), child_origin=at(0.8),
                     axis=z)],
        Task("coupler", [0.5, 0.4, 0.0], ("vx", "vy")), planar=True)
    q = four_bar.assemble([1.2, -0.6, 1.8]).q
    d = plot.mechanism_drawing(four_bar, q)
    tp = d["task_point"]
    coupler = [b for b in d["bodies"] if np.any(np.all(np.isclose(b, tp), axis=1))]
    assert len(coupler) == 1 and len(coupler[0]) == 3   # joint, loop and coupler point
