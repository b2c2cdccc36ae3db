"""The batch-last Gough–Stewart 42-rate builder against the formulas it replaced.

The reference below is the builder as it was before it was vectorised batch last
(commit d3d626e): the legs' closure blocks ``A_i⁻¹ J_i`` as (6, 7) matrices, ``J_T``
by ``np.linalg.solve`` of the 6×6 Gram matrix ``AᵀA``, the rows rotated into the
platform frame afterwards. Every option (task, frame, spin rows, task point) and
batch shapes ``()``, ``(7,)``, ``(3, 4)`` must give the same ``J_T``, blocks and
``J_C`` to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest

from manipulability.errors import InputError
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.spatial import exp_rotation, rotate_jacobian, skew

TASKS = ("translation", "twist", "as_printed")
FRAMES = ("world", "platform")


def _reference(g: GoughStewart, pos, rot, task_point, task, frame, spin):
    """``(J_C, J_T, task point)`` by the pre-vectorisation formulas (dense ``J_C``)."""
    pos, rot = np.asarray(pos, float), np.asarray(rot, float)
    tips = pos[..., None, :] + np.einsum("...ij,kj->...ki", rot, g.platform_anchors)
    vec = tips - g.base_anchors
    dl = np.linalg.norm(vec, axis=-1)
    e = vec / dl[..., None]
    t = pos if task_point is None else pos + np.einsum("...ij,...j->...i", rot,
                                                       np.asarray(task_point, float))
    batch = np.broadcast_shapes(t.shape[:-1], dl.shape[:-1])
    t = np.broadcast_to(t, (*batch, 3))
    e = np.broadcast_to(e, (*batch, 6, 3))
    dl = np.broadcast_to(dl, (*batch, 6))
    tips = np.broadcast_to(tips, (*batch, 6, 3))
    rot = np.broadcast_to(rot, (*batch, 3, 3))
    cols = np.array([[i, *range(6 + 6 * i, 12 + 6 * i)] for i in range(6)])
    se = skew(e, check=False)
    de = -dl[..., None, None] * se
    lever = t[..., None, :] - tips
    sl_ = skew(lever, check=False)
    p_legs = np.zeros((*batch, 6, 6, 7))
    p_legs[..., :3, 1:4] = np.eye(3)
    p_legs[..., :3, 4:7] = np.eye(3)
    p_legs[..., 3:, 0] = e
    p_legs[..., 3:, 1:4] = de - sl_
    p_legs[..., 3:, 4:7] = -sl_
    off = 6 if spin else 0
    j_c = np.zeros((*batch, off + 30, 42))
    if spin:
        for i in range(6):
            j_c[..., i, 6 + 6 * i:9 + 6 * i] = e[..., i, :]
    for k in range(5):
        rows_k = slice(off + 6 * k, off + 6 * k + 6)
        j_c[..., rows_k, cols[k + 1]] = p_legs[..., k + 1, :, :]
        j_c[..., rows_k, cols[0]] = -p_legs[..., 0, :, :]
    j_t = np.zeros((*batch, 6, 42))
    if task == "as_printed":
        for i in range(6):
            j_t[..., 3:, i] = e[..., i, :] / 6.0
            j_t[..., 3:, 6 + 6 * i:9 + 6 * i] = de[..., i, :, :] / 6.0
        j_t = j_t[..., 3:, :]
        t_rep = tips.mean(axis=-2)
    else:
        gram = np.zeros((*batch, 6, 6))
        gram[..., :3, :3] = 6.0 * np.eye(3) - (sl_ @ sl_).sum(axis=-3)
        ssum = sl_.sum(axis=-3)
        gram[..., :3, 3:] = -ssum
        gram[..., 3:, :3] = ssum
        gram[..., 3:, 3:] = 6.0 * np.eye(3)
        rhs = np.zeros((*batch, 6, 42))
        rhs[..., :3, :6] = np.swapaxes(-np.cross(lever, e), -1, -2)
        rhs[..., 3:, :6] = np.swapaxes(e, -1, -2)
        for i in range(6):
            rhs[..., :3, 6 + 6 * i:9 + 6 * i] = np.eye(3) - sl_[..., i, :, :] @ de[..., i, :, :]
            rhs[..., :3, 9 + 6 * i:12 + 6 * i] = np.eye(3)
            rhs[..., 3:, 6 + 6 * i:9 + 6 * i] = de[..., i, :, :]
        j_t = np.linalg.solve(gram, rhs)
        if task == "translation":
            j_t = j_t[..., 3:, :]
        t_rep = np.array(t)
    if frame == "platform":
        rt = np.swapaxes(rot, -1, -2)
        j_t = rotate_jacobian(j_t, rt) if j_t.shape[-2] == 6 else rt @ j_t
    return j_c, j_t, t_rep


def _platforms():
    rng = np.random.default_rng(3)
    base = np.stack([2 * np.cos(a := np.sort(rng.uniform(0, 2 * np.pi, 6))),
                     2 * np.sin(a), rng.normal(0, 0.1, 6)], -1)
    plat = np.stack([np.cos(a + 0.7), np.sin(a + 0.7), rng.normal(0, 0.1, 6)], -1)
    return (GoughStewart.paper_iv_c(), GoughStewart(base, plat),
            GoughStewart.symmetric_6_6(base_radius=2.0, platform_radius=1.0,
                                       base_half_angle=0.2, platform_half_angle=0.3))


def _poses(rng, g, batch):
    home = np.array([0.0, -0.5, 1.0]) if "IV-C" in g.name else np.array([0.0, 0.0, 1.5])
    pos = home + rng.uniform(-0.3, 0.3, (*batch, 3))
    rot = exp_rotation(rng.uniform(-0.5, 0.5, (*batch, 3)))
    return pos, rot


def _close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, what
    scale = max(float(np.abs(b).max(initial=0.0)), 1.0)
    err = float(np.abs(a - b).max(initial=0.0)) / scale
    assert err <= 2e-14, f"{what}: relative error {err:.3g}"


@pytest.mark.parametrize("batch", [(), (7,), (3, 4)])
@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("spin", [True, False])
def test_builder_matches_the_reference_formulas(batch, task, frame, spin) -> None:
    rng = np.random.default_rng(len(batch) * 100 + TASKS.index(task) * 10 + spin)
    for g in _platforms():
        pos, rot = _poses(rng, g, batch)
        for tp in (None, rng.normal(0, 0.3, 3), rng.normal(0, 0.3, (*batch, 3))):
            s = g.constrained_jacobians(pos, rot, task_point=tp, task=task, frame=frame,
                                        spin_constraints=spin)
            j_c, j_t, t_rep = _reference(g, pos, rot, tp, task, frame, spin)
            _close(s.J_T, j_t, "J_T")
            _close(s.J_C, j_c, "J_C")
            _close(s.extras["task_point"], t_rep, "task point")
            assert not s.J_T.flags.writeable
            # written batch last, the layout the analysis reads (no transposing copy)
            assert np.moveaxis(s.J_T, (-2, -1), (0, 1)).flags.c_contiguous
            assert s.batch_shape == batch
            assert (s.blocks is not None) == spin
            if spin:
                assert s.blocks.batch_shape == batch
                _close(s.blocks.dense(), j_c, "blocks")


def test_task_points_that_add_batch_dimensions() -> None:
    g = _platforms()[1]
    rng = np.random.default_rng(5)
    pos, rot = _poses(rng, g, (4,))
    tp = rng.normal(0, 0.3, (2, 1, 3))                      # pose batch (4,) -> (2, 4)
    s = g.constrained_jacobians(pos, rot, task_point=tp, task="twist")
    j_c, j_t, t_rep = _reference(g, pos, rot, tp, "twist", "world", True)
    assert s.batch_shape == (2, 4)
    _close(s.J_T, j_t, "J_T")
    _close(s.J_C, j_c, "J_C")
    _close(s.extras["task_point"], t_rep, "task point")
    with pytest.raises(InputError, match="task_point"):
        g.constrained_jacobians(pos, rot, task_point=np.zeros((3, 3)))


def test_empty_batch_builds() -> None:
    s = _platforms()[0].constrained_jacobians(np.zeros((0, 3)), np.zeros((0, 3, 3)))
    assert s.J_T.shape == (0, 3, 42) and s.blocks is not None and s.blocks.count == 0


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("spin", [True, False])
def test_single_poses_match_the_batch_bit_for_bit(task, frame, spin) -> None:
    """A pose's numbers do not depend on the rest of its batch, nor on where the
    builder's chunks of poses begin (a batch of 2 100 spans two chunks)."""
    g = _platforms()[1]
    rng = np.random.default_rng(6)
    pos, rot = _poses(rng, g, (2100,))
    tp = rng.normal(0, 0.3, (2100, 3))
    kw = dict(task=task, frame=frame, spin_constraints=spin)
    whole = g.constrained_jacobians(pos, rot, task_point=tp, **kw)
    for i in (0, 5, 2047, 2048, 2099):
        one = g.constrained_jacobians(pos[i], rot[i], task_point=tp[i], **kw)
        np.testing.assert_array_equal(one.J_T, whole.J_T[i])
        np.testing.assert_array_equal(one.J_C, whole.J_C[i])
        np.testing.assert_array_equal(one.extras["task_point"], whole.extras["task_point"][i])


def test_batched_rotation_check_refuses_what_check_rotation_refuses() -> None:
    g = _platforms()[0]
    rng = np.random.default_rng(7)
    pos, rot = _poses(rng, g, (6,))
    bad = rot.copy()
    bad[4] *= 1.0 + 2e-9                                  # just outside the tolerance
    with pytest.raises(InputError, match=r"proper rotation.*at batch index \(4,\)"):
        g.constrained_jacobians(pos, bad)
    refl = rot.copy()
    refl[2] = -refl[2]
    with pytest.raises(InputError, match=r"det R = \+1.*at batch index \(2,\)"):
        g.constrained_jacobians(pos, refl)
    within = rot.copy()
    within[1] *= 1.0 + 4e-10                              # inside it: accepted
    g.constrained_jacobians(pos, within)
    nan = rot.copy()
    nan[3, 1, 1] = np.nan
    with pytest.raises(InputError, match="finite"):
        g.inverse_kinematics(pos, nan)
    with pytest.raises(InputError, match=r"\(\*batch, 3, 3\)"):
        g.constrained_jacobians(pos, rot[:, :2])


def test_zero_length_leg_in_a_batch_names_the_pose() -> None:
    g = _platforms()[2]
    pos = np.tile([0.0, 0.0, 1.5], (2, 3, 1))
    pos[1, 2] = g.base_anchors[3] - g.platform_anchors[3]
    with pytest.raises(InputError, match=r"leg 3 length .* at batch index \(1, 2\)"):
        g.constrained_jacobians(pos, np.eye(3))


def test_the_declared_block_pattern_covers_every_nonzero():
    """The builder declares where its blocks may be nonzero (the elimination skips the
    rest without scanning the values): no value outside it, on any platform or pose."""
    rng = np.random.default_rng(11)
    for g in _platforms():
        pos, rot = _poses(rng, g, (300,))
        (cls,) = g.constrained_jacobians(pos, rot).blocks.classes
        assert cls.pattern is not None and cls.pattern.shape == cls.values.shape[:2]
        outside = cls.values[~cls.pattern]
        assert outside.size and not np.any(outside)
        # and it is tight: each declared entry is nonzero somewhere
        assert np.all(np.any(cls.values != 0, axis=(2, 3))[cls.pattern])
