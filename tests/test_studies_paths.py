"""Paths: every crossing found where the closed forms put it, to the tolerance asked."""

from __future__ import annotations

import numpy as np
import pytest

from manipulability import InputError
from manipulability.mechanisms import planar_platform as pp
from manipulability.multibody import library as lib
from manipulability.studies import check_path
from manipulability.studies.paths import Path, read_trajectory


def test_five_bar_type_ii_crossing_on_the_symmetry_axis():
    # distal links aligned at P = (0, y*), |B_i - A_i| = 1 with B_i = (∓1.2, y*)
    mech = lib.five_bar()
    y_star = np.sqrt(1 - 0.7**2)
    q0 = lib.five_bar_configuration(mech, (0.0, 0.5), elbows=(-1, 1))
    tol = 1e-9
    res = check_path(mech, [[0.0, 0.5], [0.0, 1.0]], over="task", q0=q0, tol=tol, samples=26)
    (e,) = res.events
    assert e.kind == "crossing" and e.classes == ("unstable",) and e.indicator == "unstable"
    assert e.bracket[1] - e.bracket[0] <= tol
    assert abs(e.point[1] - y_star) <= tol and abs(e.s - (y_star - 0.5)) <= tol
    # the witness: the end point moves perpendicular to the aligned (horizontal) links
    np.testing.assert_allclose(abs(e.witness["unstable"][1, 0]), 1.0, atol=1e-6)
    # the configuration there is the closed-form one
    q1 = np.arctan2(y_star, -0.7)
    np.testing.assert_allclose(e.q[0], q1, atol=1e-6)
    # the signed indicator changes sign once, at the crossing
    f = res.indicators["unstable"]
    assert np.sum(np.diff(np.sign(f)) != 0) == 1
    assert np.all(res.reachable) and res.values["isotropy"].shape == (26,)


def test_five_bar_type_i_crossing_in_active_space():
    mech = lib.five_bar()
    t = np.deg2rad(75.0)   # left leg stretched along 75°
    qs = lib.five_bar_configuration(mech, np.array([-0.5, 0.0]) + 2.2 * np.array(
        [np.cos(t), np.sin(t)]))
    a, b = qs[2] - 0.1, qs[2] + 0.1
    for samples in (20, 21):          # the crossing between samples, and on a sample
        res = check_path(mech, [[qs[0], a], [qs[0], b]], over="active", q0=qs, tol=1e-8,
                         samples=samples)
        (e,) = res.events
        assert e.kind == "crossing" and e.classes == ("unmanipulable",)
        assert abs(e.point[1] - qs[2]) <= 1e-8
        assert abs(e.q[1]) <= 1e-6              # the elbow straight
        lost = e.witness["unmanipulable"][:, 0]
        np.testing.assert_allclose(abs(lost @ [np.cos(t), np.sin(t)]), 1.0, atol=1e-5)


def test_3rpr_fig7_crossing_between_fig8_poses():
    pl = pp.Planar3RPR.fig7()
    b, p = np.asarray(pl.base_points), np.asarray(pl.platform_points)
    mech = lib.planar_3rpr(b, p, task="twist")
    y = 3.5 / 3.0           # Fig. 7's height; Fig. 8 offsets the platform by δ
    q0 = lib.planar_3rpr_configuration(b, p, (-0.2, y), 0.0)
    res = check_path(mech, [[0.0, -0.2, y], [0.0, 0.2, y]], q0=q0, tol=1e-10, samples=16)
    (e,) = res.events
    assert e.classes == ("unstable",) and abs(e.point[1]) <= 1e-10
    np.testing.assert_allclose(abs(e.witness["unstable"][1, 0]), 1.0, atol=1e-6)  # sideways


def test_octahedral_truss_turned_through_90_degrees():
    mech = lib.octahedral_truss()
    q0 = lib.octahedral_configuration((0.0, 0.0, 0.8), np.eye(3))
    end = np.deg2rad(120.0)
    res = check_path(mech, [[0, 0, 0, 0, 0, 0.8], [0, 0, end, 0, 0, 0.8]], q0=q0, tol=1e-7,
                     samples=13)   # a sample sits exactly on 90°
    (e,) = res.events
    assert e.kind == "crossing" and e.classes == ("unstable",)
    assert abs(e.point[2] - np.pi / 2) <= 1e-7
    # struts spin about their own axes all along: a class that holds on both sides
    assert np.all(res.classes & 4)


def test_leaving_the_reachable_workspace_is_located():
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.0, 1.5))
    # straight up: the legs stretch where |P - A_i| = 2.2, i.e. y = sqrt(2.2² - 0.5²)
    res = check_path(mech, [[0.0, 1.5], [0.0, 2.5]], q0=q0, tol=1e-6, samples=21)
    kinds = [e.kind for e in res.events]
    assert "unreachable" in kinds
    e = res.events[kinds.index("unreachable")]
    assert abs(e.point[1] - np.sqrt(2.2**2 - 0.25)) <= 1e-5
    assert not res.reachable[-1] and np.isnan(res.values["isotropy"][-1])


def test_spline_path_and_trajectory_file(tmp_path):
    path = Path(np.array([[0.0, 0.5], [0.1, 0.7], [0.0, 1.0]]), "spline", 11)
    pts = path.point(path.sample())
    np.testing.assert_allclose(pts[0], [0.0, 0.5])
    np.testing.assert_allclose(pts[-1], [0.0, 1.0], atol=1e-12)
    assert np.all(np.isfinite(pts))
    f = tmp_path / "traj.csv"
    f.write_text("vy,vx\n0.5,0\n0.6,0.01\n1.0,0\n")
    np.testing.assert_allclose(read_trajectory(f, ("vx", "vy")),
                               [[0, 0.5], [0.01, 0.6], [0, 1.0]])
    with pytest.raises(InputError, match="lacks"):
        read_trajectory(f, ("vx", "wz"))
    with pytest.raises(InputError, match="components"):
        check_path("five-bar", [[0, 1, 2], [1, 2, 3]])
