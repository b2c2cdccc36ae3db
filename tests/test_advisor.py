"""The actuation advisor on cases whose answer is known."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from manipulability import models
from manipulability.advisor import advise, neighbourhood
from manipulability.cli import main
from manipulability.errors import InputError
from manipulability.mechanisms.planar_platform import fig8_configurations
from manipulability.multibody.library import five_bar, five_bar_configuration


def test_three_rpr_fig7_a_revolute_of_leg_3_removes_the_unstable_direction():
    s = models.get("3rpr-fig7")
    advice = advise(s, max_changes=1)
    assert "unstable" in advice.kinds and not advice.baseline.fixes
    by_name = {c.actuate: c for c in advice.candidates}
    for joint in ("theta3", "phi3"):  # the revolute joints of leg 3
        c = by_name[(joint,)]
        assert c.fixes and "unstable" not in c.kinds and c.n_active == 4
        after = replace(s, active=c.active).analyze()
        assert int(after.n_unstable) == 0 and not bool(after.is_unmanipulable)
    # the minimal sets are single joints; releasing a motor alone never helps here
    assert all(c.n_changes == 1 for c in advice.minimal)
    assert not any(c.release and not c.actuate for c in advice.candidates)


def test_three_rpr_ranked_over_the_fig8_workspace():
    s = models.get("3rpr-fig7")
    stack = [c.jacobians() for c in fig8_configurations([-0.2, -0.1, 0.1, 0.2])]
    ws = replace(stack[0], J_C=np.stack([np.asarray(x.J_C) for x in stack]),
                 J_T=np.stack([np.asarray(x.J_T) for x in stack]), residual=np.zeros(4),
                 extras={})
    advice = advise(s, workspace=ws, max_changes=1)
    assert advice.n_configurations == 5
    worst = [c.worst for c in advice.candidates]
    assert worst == sorted(worst, reverse=True) and worst[0] > 0.3


def test_octahedral_truss_turned_90_degrees():
    s = models.get("octahedral-truss-singular")
    advice = advise(s, max_changes=1, moves=("actuate",))
    assert "unstable" in advice.kinds
    assert advice.candidates and all(c.fixes for c in advice.candidates)
    for c in advice.candidates:
        assert "unstable" not in c.kinds
    # the regular pose needs nothing
    assert advise(models.get("octahedral-truss"), max_changes=1).baseline.fixes


def five_bar_type_ii():
    """Five-bar with both distal links horizontal (collinear): a type-II (unstable) pose."""
    mech = five_bar()
    q = five_bar_configuration(mech, (0.0, np.sqrt(1 - 0.7**2)), elbows=(-1, 1))
    return replace(mech.jacobians(q), name="five-bar type II")


def test_five_bar_type_ii_actuating_an_elbow_over_a_neighbourhood():
    s = five_bar_type_ii()
    assert "unstable" in {k.value for k in s.analyze().kinds}
    advice = advise(s, neighbourhood_radius=0.05, samples=10, rng=np.random.default_rng(3))
    assert advice.n_configurations > 3
    assert {c.actuate for c in advice.minimal} == {("q2",), ("q4",)}
    swaps = [c for c in advice.candidates if c.actuate and c.release]
    assert swaps and all(c.n_active == 2 for c in swaps)  # same number of motors
    hood = neighbourhood(s, 0.05, samples=4, rng=np.random.default_rng(0))
    assert hood.batch_shape[0] >= 2 and np.max(np.asarray(hood.residual)) < 1e-9


def test_grasp_unstable_under_point_contacts_with_a_passive_finger():
    g = models.get("three-finger-grasp")
    mask = np.array(g.active)
    mask[:3] = False  # finger 1 (f1j1..f1j3) unactuated
    passive_finger = replace(g, active=mask)
    assert bool(passive_finger.analyze().is_unstable)
    advice = advise(passive_finger, max_changes=1)
    assert {c.actuate for c in advice.minimal} == {("f1j1",), ("f1j2",), ("f1j3",)}
    assert "object" not in {u for c in advice.candidates for u in c.actuate}


def test_bad_arguments():
    s = models.get("five-bar")
    with pytest.raises(InputError, match="move"):
        advise(s, moves=("push",))
    with pytest.raises(InputError, match="index"):
        advise(s, index="volume")
    with pytest.raises(InputError, match="mechanism"):
        advise(models.get("3rpr-fig7"), neighbourhood_radius=0.1)


def test_cli_advise(capsys):
    assert main(["advise", "3rpr-fig7", "--max-changes", "1"]) == 0
    out = capsys.readouterr().out
    assert "actuate theta3" in out and "unstable" in out
    assert main(["advise", "octahedral-truss-singular", "--max-changes", "1",
                 "--format", "json", "--limit", "2"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["model"] == "octahedral-truss-singular" and len(doc["candidates"]) == 2
    assert "unstable" in doc["kinds"] and doc["candidates"][0]["fixes"]
    assert main(["advise", "five-bar", "--moves", "push"]) == 2
    assert "unknown move" in capsys.readouterr().err
    assert main(["advise", "no-such-model"]) == 2
