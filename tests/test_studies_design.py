"""Design studies: each optimum equal to a brute-force scan."""

from __future__ import annotations

import numpy as np
import pytest

from manipulability import InputError
from manipulability.multibody import library as lib
from manipulability.studies import design as D


def test_five_bar_link_lengths_for_the_best_worst_case_isotropy_over_a_disc():
    fam = D.family("five-bar")
    ws = D.disc((0.0, 1.3), 0.3, rings=2, per_ring=8)
    axes = np.linspace(0.6, 2.0, 15)
    sc = D.scan(fam, ws, grid={"proximal": axes, "distal": axes}, fixed={"base": 1.0})
    op = D.optimize(fam, ws, free=("proximal", "distal"), fixed={"base": 1.0},
                    bounds={"proximal": (0.6, 2.0), "distal": (0.6, 2.0)}, maxiter=25, popsize=8)
    # the objective has a flat ridge (longer proximal links trade against distal ones):
    # the optimiser's value equals the scan's best up to the variation within one cell,
    # and a fine brute-force scan around the optimum finds nothing better
    assert sc.value <= op.value <= sc.value + 0.01
    step = axes[1] - axes[0]
    fine = D.scan(fam, ws, grid={n: np.linspace(v - step, v + step, 9)
                                 for n, v in zip(op.names, op.x, strict=True)},
                  fixed={"base": 1.0})
    assert fine.value <= op.value + 1e-6
    # the optimum's value is what evaluating that design gives
    assert D.evaluate_design(fam, op.parameters, ws) == pytest.approx(op.value)
    assert op.parameters["base"] == 1.0 and len(op.history) >= op.evaluations - 1
    # the family's closed-form configurations are the library's
    mech = fam.mechanism(op.parameters)
    q, ok = fam.configure(mech, ws, op.parameters)
    assert ok.all()
    np.testing.assert_allclose(q[3], lib.five_bar_configuration(mech, ws[3]), atol=1e-12)


def test_gough_stewart_radius_and_angle_for_the_best_gci_over_a_cube():
    fam = D.family("gough-stewart-6-6")
    cube = D.box([-0.2, -0.2, 0.8], [0.2, 0.2, 1.2], 3)
    grid = {"platform_radius": np.linspace(0.2, 1.2, 11),
            "platform_half_angle": np.linspace(0.0, np.deg2rad(50.0), 11)}
    sc = D.scan(fam, cube, grid=grid, objective="gci")
    op = D.optimize(fam, cube, objective="gci", free=tuple(grid),
                    bounds={"platform_radius": (0.2, 1.2)}, maxiter=20, popsize=8)
    steps = np.array([grid[n][1] - grid[n][0] for n in grid])
    assert np.all(np.abs(op.x - sc.x) <= steps)
    assert sc.value <= op.value <= sc.value + 0.02
    mech = fam.mechanism(op.parameters)
    q, _ = fam.configure(mech, cube, op.parameters)
    assert max(max(mech.residual(qi).values()) for qi in q) < 1e-12


def test_infeasible_designs_and_errors():
    fam = D.family("five-bar")
    far = D.disc((0.0, 3.5), 0.2, rings=1, per_ring=4)     # out of reach of the defaults
    assert D.evaluate_design(fam, None, far) == -np.inf
    near = np.vstack([far, [[0.0, 1.3]]])
    assert D.evaluate_design(fam, None, near, require_reachable=False, objective="gci") == \
        pytest.approx(D.evaluate_design(fam, None, [[0.0, 1.3]], objective="gci"))
    with pytest.raises(InputError, match="no parameter"):
        D.evaluate_design(fam, {"width": 1.0}, far)
    with pytest.raises(InputError, match="unknown design family"):
        D.family("six-bar")


def test_force_capability_objective_is_the_force_ellipsoid_extent():
    """Independent check: with unit-norm actuator torques the largest task wrench along
    a unit direction u is 1 / |J̄ᵀ u| (τ = J̄ᵀ f, eq. 27), here on the five-bar at every
    workspace point, assembled one by one."""
    from manipulability.multibody import library as lib

    fam = D.family("five-bar")
    ws = D.disc((0.0, 1.3), 0.2, rings=2, per_ring=6)
    dirs = np.array([[1.0, 0.0], [0.6, 0.8]])
    got = D.evaluate_design(fam, None, ws, objective="force-capability", directions=dirs)
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.0, 1.3))
    worst = np.inf
    for p in ws:
        q = mech.assemble_task(q0, position=(p[0], p[1], 0.0)).q
        jbar = mech.analyze(q).jbar
        for u in dirs:
            worst = min(worst, 1.0 / np.linalg.norm(jbar.T @ u))
    assert got == pytest.approx(worst, rel=1e-9)
    with pytest.raises(InputError, match="directions"):
        D.evaluate_design(fam, None, ws, objective="force-capability", directions=[[1, 0, 0]])
