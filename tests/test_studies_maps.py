"""Maps: loci located between grid points where the closed forms put them."""

from __future__ import annotations

import numpy as np
import pytest

from manipulability import InputError
from manipulability.mechanisms import planar_platform as pp
from manipulability.multibody import library as lib
from manipulability.studies.maps import global_indices, workspace_map


@pytest.fixture(scope="module")
def five_bar_map():
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.0, 1.0), elbows=(-1, 1))
    return mech, workspace_map(mech, {"vx": np.linspace(-0.6, 0.6, 13),
                                      "vy": np.linspace(0.3, 1.3, 11)}, q0=q0, tol=1e-9)


def test_five_bar_type_ii_locus_where_the_distal_links_align(five_bar_map):
    mech, m = five_bar_map
    loc = m.loci["unstable"]
    assert len(loc) >= 10 and len(loc.segments) >= 8
    assert np.all(loc.width <= 1e-9)
    poses = mech.forward(loc.q)
    b1, b2 = poses["dist1"][:, :2, 3], poses["dist2"][:, :2, 3]
    p = loc.points
    # closed form: P, B1, B2 collinear, with |B_i − A_i| = 1 and |P − B_i| = 1.2
    cross = (p[:, 0] - b1[:, 0]) * (p[:, 1] - b2[:, 1]) - (p[:, 1] - b1[:, 1]) * (p[:, 0] - b2[:, 0])
    assert np.max(np.abs(cross)) < 1e-7
    np.testing.assert_allclose(np.linalg.norm(b1 - [-0.5, 0], axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(p - b2, axis=1), 1.2, atol=1e-9)
    # on the symmetry axis the locus is at y* = sqrt(1 − 0.7²), between two grid nodes
    on_axis = loc.points[np.abs(loc.points[:, 0]) < 1e-12]
    assert len(on_axis) == 1 and abs(on_axis[0, 1] - np.sqrt(0.51)) < 1e-9
    assert not np.any(np.isclose(m.axes[1], np.sqrt(0.51), atol=1e-3))


def test_global_indices_of_a_map(five_bar_map):
    _, m = five_bar_map
    g = global_indices(m, near=0.05)
    iso = m.values["isotropy"][m.reachable]
    assert g["gci"] == pytest.approx(np.mean(iso))
    assert g["worst_isotropy"] == pytest.approx(np.min(iso))
    assert g["worst_condition_number"] == pytest.approx(np.max(m.values["condition_number"][m.reachable]))
    assert g["reachable_fraction"] == 1.0
    # nodes within 0.05 of a located point of the unstable locus, by brute force
    pts = m.points
    d = np.min(np.linalg.norm(pts[:, None, :] - m.loci["unstable"].points[None], axis=-1), axis=1)
    assert g["near_unstable_fraction"] == pytest.approx(np.mean(d <= 0.05))
    assert 0 < g["near_unstable_fraction"] < 1


def test_3rpr_unstable_locus_where_the_legs_are_concurrent():
    pl = pp.Planar3RPR.fig7()
    b, p = np.asarray(pl.base_points), np.asarray(pl.platform_points)
    mech = lib.planar_3rpr(b, p, task="twist")
    y7 = 3.5 / 3.0
    q0 = lib.planar_3rpr_configuration(b, p, (0.1, y7), 0.0)
    m = workspace_map(mech, {"wz": 0.0, "vx": np.linspace(-0.3, 0.3, 8),
                             "vy": np.linspace(y7 - 0.2, y7 + 0.2, 7)}, q0=q0, tol=1e-10,
                      locate=("unstable",))
    loc = m.loci["unstable"]
    assert len(loc) == 7 and len(loc.segments) == 6        # one crossing per grid row
    # the three leg lines meet in a point (or are parallel): det of their line coordinates
    for x, y in loc.points[:, 1:]:
        tips = np.array([x, y]) + p
        d = tips - b
        lines = np.stack([-d[:, 1], d[:, 0], d[:, 1] * b[:, 0] - d[:, 0] * b[:, 1]], axis=1)
        lines /= np.linalg.norm(lines, axis=1)[:, None]
        assert abs(np.linalg.det(lines)) < 1e-8
    # with the platform level, legs 1 and 2 are parallel: the locus is x = 0 (Fig. 7)
    np.testing.assert_allclose(loc.points[:, 1], 0.0, atol=1e-10)


def test_map_reachable_boundary_and_errors():
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.0, 1.5))
    m = workspace_map(mech, {"vx": 0.0, "vy": np.linspace(1.6, 2.4, 5)}, q0=q0,
                      locate=("boundary",), boundary_rtol=1e-6, tol=1e-8)
    (y,) = m.loci["boundary"].points[:, 1]
    assert abs(y - np.sqrt(2.2**2 - 0.25)) < 1e-6        # the legs stretched
    assert m.reachable.reshape(-1).tolist() == [True, True, True, False, False]
    with pytest.raises(InputError, match="unknown axis"):
        workspace_map(mech, {"wz": [0, 1]}, q0=q0)
