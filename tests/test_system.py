"""The system type: validation, read-only arrays, batch indexing, analysis."""

from __future__ import annotations

import numpy as np
import pytest

import manipulability as mp
from manipulability.system import System


def _planar_2r(q: np.ndarray, l1: float = 1.0, l2: float = 0.7) -> np.ndarray:
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    s12, c12 = np.sin(q[..., 0] + q[..., 1]), np.cos(q[..., 0] + q[..., 1])
    return np.stack([np.stack([-l1 * s1 - l2 * s12, -l2 * s12], -1),
                     np.stack([l1 * c1 + l2 * c12, l2 * c12], -1)], -2)


def test_arrays_are_read_only_and_active_is_a_mask() -> None:
    s = System(np.zeros((0, 2)), _planar_2r(np.array([0.3, 0.9])), [1, 0])
    assert s.active.dtype == bool and s.active.tolist() == [True, True]
    for a in (s.J_C, s.J_T, s.active, s.residual):
        with pytest.raises(ValueError):
            a[...] = 0
    assert s.joint_labels == ("q1", "q2") and s.task_labels == ("t1", "t2")
    with pytest.raises(TypeError):
        s.row_blocks["x"] = slice(0, 1)  # type: ignore[index]


def test_batch_indexing_matches_single_construction() -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(-3, 3, size=(3, 4, 2))
    s = System(np.zeros((0, 2)), _planar_2r(q), [0, 1], task_labels=("vx", "vy"), q=q,
               extras={"tip": q[..., :1]})
    assert s.batch_shape == (3, 4) and len(s) == 3
    one = s[1, 2]
    assert one.batch_shape == () and one.q is not None
    np.testing.assert_array_equal(one.J_T, _planar_2r(q[1, 2]))
    np.testing.assert_array_equal(one.extras["tip"], q[1, 2, :1])
    assert s[:, 1].batch_shape == (3,)
    res = s.analyze()
    # Yoshikawa's measure of the 2R arm, l1 l2 |sin q2| (closed form)
    np.testing.assert_allclose(res.velocity_ellipsoid.measure, 0.7 * np.abs(np.sin(q[..., 1])),
                               rtol=1e-12, atol=1e-15)
    assert res.task_labels == ("vx", "vy")
    with pytest.raises(mp.InputError):
        one[0]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"J_C": np.zeros((1, 3))}, "same number of columns"),
    ({"active": [5]}, "active"),
    ({"active": np.array([True])}, "mask must have shape"),
    ({"joint_labels": ("a",)}, "joint_labels"),
    ({"row_blocks": {"loop": slice(0, 4)}}, "row_blocks"),
    ({"residual": np.zeros(3)}, "residual"),
])
def test_bad_input_names_what_was_wrong(kwargs: dict, message: str) -> None:
    base = {"J_C": np.zeros((2, 2)), "J_T": np.eye(2), "active": [0]}
    base.update(kwargs)
    with pytest.raises(mp.InputError, match=message):
        System(**base)


def test_blocks_and_kinds() -> None:
    s = System(np.eye(3)[:2], np.eye(3), [0], row_blocks={"a": slice(0, 1), "b": slice(1, 2)},
               column_blocks={"j1": slice(0, 1), "c1": slice(1, 3)},
               block_kinds={"a": "loop", "b": "contact", "j1": "joint", "c1": "contact"})
    assert s.rows_of("loop") == {"a": slice(0, 1)}
    assert s.columns_of("contact") == {"c1": slice(1, 3)}
    np.testing.assert_array_equal(s.passive_indices, [1, 2])


def test_chains_return_systems_with_yoshikawas_measure() -> None:
    from manipulability.chains import PlanarChain, SerialChain

    rng = np.random.default_rng(4)
    q = rng.uniform(-3, 3, size=(5, 2))
    planar = PlanarChain([1.0, 0.7]).system(q, components=("vx", "vy"))
    assert planar.batch_shape == (5,) and planar.k == 0 and planar.active.all()
    np.testing.assert_allclose(planar.analyze().velocity_ellipsoid.measure,
                               0.7 * np.abs(np.sin(q[:, 1])), rtol=1e-12, atol=1e-15)
    arm = SerialChain.from_dh([[0.3, 0.0, 0.0, np.pi / 2], [0.0, 0.0, 0.5, 0.0],
                               [0.0, 0.0, 0.4, 0.0]])
    qa = rng.uniform(-2, 2, size=(4, 3))
    full = arm.system(qa)
    np.testing.assert_array_equal(full.J_T, arm.jacobian(qa))
    sub = arm.system(qa, components=("vz", "vx"))
    np.testing.assert_array_equal(sub.J_T, arm.jacobian(qa)[..., [5, 3], :])
    assert sub.task_labels == ("vz", "vx") and sub.joint_labels == arm.joint_names
    with pytest.raises(mp.InputError, match="components"):
        arm.system(qa, components=("vx", "vx"))
