"""Limits as users state them: rate and torque limits, task scales, the characteristic
length, checked against pycapacity's ``dq_max`` / ``t_max`` convention on serial arms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from manipulability import limits
from manipulability.chains import SerialChain
from manipulability.errors import InputError
from manipulability.report import analysis_document, format_analysis

ARM = Path(__file__).parent / "data" / "arm_6dof.urdf"


def _arm() -> SerialChain:
    return SerialChain.from_urdf(ARM, root_link="world", tip_link="tool0")


@pytest.mark.parametrize("components", [("vx", "vy", "vz"), ("wx", "wy", "wz", "vx", "vy", "vz")])
def test_rate_and_torque_limits_match_pycapacity(components) -> None:
    pyc = pytest.importorskip("pycapacity.robot")
    chain = _arm()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.uniform(-1.5, 1.5, chain.n)
        dq_max = rng.uniform(0.5, 3.0, chain.n)
        t_max = rng.uniform(5.0, 80.0, chain.n)
        system = chain.system(q, components=components)
        jac = np.asarray(system.J_T)
        vel = system.analyze(rate_limits=dq_max).velocity_ellipsoid
        ref_v = pyc.velocity_ellipsoid(jac, dq_max)
        np.testing.assert_allclose(np.sort(vel.lengths), np.sort(ref_v.radii), rtol=1e-12)
        force = system.analyze(torque_limits=t_max).force_ellipsoid
        ref_f = pyc.force_ellipsoid(jac, t_max)
        np.testing.assert_allclose(np.sort(force.lengths), np.sort(ref_f.radii), rtol=1e-12)
        # same principal directions (up to sign): the first axis of the largest radius
        k = int(np.argmax(vel.lengths))
        u = np.asarray(vel.axes)[:, k]
        assert abs(abs(u @ ref_v.rotation[:, 0]) - 1.0) < 1e-9


def test_rate_limits_by_label_and_scalar() -> None:
    chain = _arm()
    q = np.linspace(-0.5, 0.5, chain.n)
    system = chain.system(q)
    by_label = dict(zip(chain.joint_names, np.arange(1.0, chain.n + 1), strict=True))
    a = system.analyze(rate_limits=by_label).velocity_ellipsoid.lengths
    b = system.analyze(rate_limits=np.arange(1.0, chain.n + 1)).velocity_ellipsoid.lengths
    np.testing.assert_allclose(a, b, rtol=1e-14)
    c = system.analyze(rate_limits=2.0).velocity_ellipsoid.lengths
    np.testing.assert_allclose(c, 2.0 * system.analyze().velocity_ellipsoid.lengths, rtol=1e-13)


def test_characteristic_length_and_task_scale() -> None:
    chain = _arm()
    system = chain.system(np.full(chain.n, 0.3))
    length = 0.25
    res = system.analyze(characteristic_length=length)
    # the same as scaling the angular rows by L by hand
    jt = np.array(system.J_T)
    jt[:3] *= length
    ref = np.linalg.svd(jt, compute_uv=False)
    np.testing.assert_allclose(np.sort(res.velocity_ellipsoid.lengths), np.sort(ref), rtol=1e-12)
    res2 = system.analyze(task_scale=[1 / length] * 3 + [1.0] * 3)
    np.testing.assert_allclose(res2.velocity_ellipsoid.lengths, res.velocity_ellipsoid.lengths,
                               rtol=1e-13)
    # in millimetres the linear rows grow by 1000, the unweighted condition number changes
    # while the one with a characteristic length (also in millimetres) does not
    mm = np.array(system.J_T)
    mm[3:] *= 1000.0
    c_m = system.analyze().velocity_ellipsoid.condition_number
    c_mm = system.with_task(mm, system.task_labels).analyze().velocity_ellipsoid.condition_number
    assert abs(c_m - c_mm) > 0.1 * c_m
    w_m = system.analyze(characteristic_length=length).velocity_ellipsoid.condition_number
    w_mm = system.with_task(mm, system.task_labels).analyze(
        characteristic_length=1000.0 * length).velocity_ellipsoid.condition_number
    assert w_m == pytest.approx(w_mm, rel=1e-9)


def test_conflicting_and_bad_limits_are_refused() -> None:
    system = _arm().system(np.zeros(6))
    with pytest.raises(InputError, match="one metric on the active rates"):
        system.analyze(rate_limits=1.0, torque_limits=1.0)
    with pytest.raises(InputError, match="one of rate_limits, active_weight"):
        system.analyze(rate_limits=1.0, active_weight=np.ones(6))
    with pytest.raises(InputError, match="task metric"):
        system.analyze(task_scale=1.0, characteristic_length=1.0)
    with pytest.raises(InputError, match=r"entry 2 \(telescope\) is 0.0"):
        system.analyze(rate_limits=[1, 1, 0, 1, 1, 1])
    with pytest.raises(InputError, match="expected 6 positive numbers"):
        system.analyze(rate_limits=[1, 1])
    with pytest.raises(InputError, match="no value for"):
        system.analyze(rate_limits={"shoulder_pan": 1.0})
    with pytest.raises(InputError, match="unknown label 'nope'"):
        system.analyze(torque_limits={"nope": 1.0})
    with pytest.raises(InputError, match="neither angular"):
        limits.task_weight(["a", "b"], characteristic_length=1.0)
    with pytest.raises(InputError, match="one of them"):
        limits.task_weight(["vx"])


def test_report_notes_unit_dependent_condition_number() -> None:
    system = _arm().system(np.full(6, 0.2))
    text = format_analysis(system.analyze())
    assert "depend on the unit of length" in text and "--characteristic-length" in text
    assert "unit of length" not in format_analysis(system.analyze(characteristic_length=0.3))
    lin = _arm().system(np.full(6, 0.2), components=("vx", "vy", "vz"))
    assert "unit of length" not in format_analysis(lin.analyze())
    doc = analysis_document(system.analyze())
    assert any("unit of length" in n for n in doc["notes"])
