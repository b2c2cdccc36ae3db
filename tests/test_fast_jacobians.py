"""The batch-last Jacobians of ``multibody.fast_jacobians`` against the batch-first
compiled path and the per-configuration reference.

Sources of the expected values: :meth:`CompiledMechanism.closure` and
:meth:`CompiledMechanism.task_jacobian` (the batch-first path, itself checked against
``tests/reference_multibody.py`` in ``test_compiled.py``) and
``ReferenceMechanism`` (the per-configuration oracle), on random mechanisms with a
tree joint of every type and a cut joint of every type, and on the registry's
spatial mechanisms at random configurations.
"""

from __future__ import annotations

import numpy as np
import pytest

import manipulability as mp
from manipulability import models
from manipulability.multibody import JOINT_DOF, Joint, LoopClosure, Mechanism, Task
from manipulability.multibody import fast_jacobians as fj
from manipulability.spatial import make_transform, rotation_about
from reference_multibody import ReferenceMechanism
from test_multibody import CONTACT_CASES, CONTACT_IDS, _contact_pair

LOOP_TYPES = [k for k in JOINT_DOF if k != "floating"]


def _pose(rng):
    return make_transform(rotation_about(rng.standard_normal(3), rng.uniform(-2, 2)),
                          rng.standard_normal(3))


def _random_mechanism(rng, *, plain=False):
    """Two branches from the ground (one joint of every type, then revolute, universal,
    spherical), random origins and axes; a cut joint of every type between bodies of
    the two branches, of one branch, and the ground. ``plain``: identity origins."""
    bodies, joints = [], []

    def add(name, kind, parent):
        bodies.append(name)
        org = np.eye(4) if plain else _pose(rng)
        child = np.eye(4) if plain else _pose(rng)
        axis = rng.standard_normal(3)
        joints.append(Joint(f"j_{name}", kind, parent, name, org, axis,
                            np.cross(axis, rng.standard_normal(3)),
                            active=len(joints) % 2 == 0, child_origin=child))
        return name

    parent = "ground"
    for i, kind in enumerate(JOINT_DOF):
        parent = add(f"a{i}", kind, parent)
    parent = "ground"
    for i, kind in enumerate(("revolute", "universal", "spherical", "prismatic")):
        parent = add(f"b{i}", kind, parent)
    pairs = [("a7", "b3"), ("a2", "a6"), ("ground", "b2"), ("b1", "a4"), ("a0", "b3"),
             ("a5", "b0"), ("ground", "a7")]
    loops = []
    for (pa, ch), kind in zip(pairs, LOOP_TYPES, strict=False):
        axis = rng.standard_normal(3)
        loops.append(LoopClosure(f"c_{kind}", kind, pa, ch, _pose(rng), _pose(rng), axis,
                                 np.cross(axis, rng.standard_normal(3))))
    return Mechanism(bodies, joints, loops, Task("a5", rng.standard_normal(3)))


def _batch_first(mech, q):
    cm = mech.compile()
    kin = cm.kinematics(q)
    r, _, jc = cm.closure(kin, jc=True)
    return jc, cm.task_jacobian(kin), np.linalg.norm(r, axis=-1)


def _agree(new, old, rtol=1e-14):
    """Each configuration's matrix within ``rtol`` of its largest entry."""
    scale = np.abs(old).max(axis=(-2, -1), keepdims=True)
    assert np.all(np.abs(new - old) <= rtol * np.maximum(scale, 1e-300))


def _nonzero(a):
    # the structural pattern as the structured engines read it (-0.0 counts as zero)
    return (a.reshape(-1, *a.shape[-2:]).view(np.uint64) << np.uint64(1) != 0).any(axis=0)


@pytest.mark.parametrize("plain", [False, True], ids=["posed", "plain"])
@pytest.mark.parametrize("chunk", [1, 7, fj.CHUNK])
def test_every_joint_and_cut_joint_type_equals_the_batch_first_path(chunk, plain):
    rng = np.random.default_rng(11 + chunk + plain)
    mech = _random_mechanism(rng, plain=plain)
    cm = mech.compile()
    assert fj.supports(cm)
    assert {int(t) for t in cm.joint_type} == set(range(8))
    assert len({int(t) for t in cm.loop_type}) == len(LOOP_TYPES)
    q = rng.uniform(-1.5, 1.5, (23, mech.n))
    q[3] = 0.0                                    # the exponentials' small-angle branch
    q[4, :] = 1e-9
    jc, jt, res = fj.jacobians(cm, q, chunk=chunk)
    jc0, jt0, res0 = _batch_first(mech, q)
    assert jc.shape == jc0.shape and jt.shape == jt0.shape and res.shape == res0.shape
    assert jc.dtype == jt.dtype == res.dtype == np.float64
    _agree(jc, jc0)
    _agree(jt, jt0)
    np.testing.assert_allclose(res, res0, rtol=1e-13, atol=0)
    np.testing.assert_array_equal(_nonzero(jc), _nonzero(jc0))
    np.testing.assert_array_equal(_nonzero(jt), _nonzero(jt0))


def test_random_mechanisms_equal_the_per_configuration_reference(monkeypatch):
    monkeypatch.setattr(fj, "MIN_BATCH", 1)   # these small batches on the batch-last path
    rng = np.random.default_rng(5)
    for _ in range(3):
        mech = _random_mechanism(rng)
        ref = ReferenceMechanism(mech)
        q = rng.uniform(-1.5, 1.5, (4, mech.n))
        system = mech.jacobians(q)
        for i, qi in enumerate(q):
            r = ref.jacobians(qi)
            np.testing.assert_allclose(system.J_C[i], r.J_C, rtol=0, atol=1e-12)
            np.testing.assert_allclose(system.J_T[i], r.J_T, rtol=0, atol=1e-12)
            np.testing.assert_allclose(system.residual[i], r.residual, rtol=1e-12)


SPATIAL = [n for n in models.names()
           if hasattr(getattr(models.get(n), "mechanism", None), "compile")
           and fj.supports(models.get(n).mechanism.compile())]


def test_the_registry_spatial_mechanisms_are_on_the_batch_last_path():
    assert {"delta", "gough-stewart-6-6", "gough-stewart-3-3", "quadruped",
            "three-finger-grasp", "two-arm-box"} <= set(SPATIAL)


@pytest.mark.parametrize("shape", [(), (1,), (3, 2), (1500,)], ids=str)
@pytest.mark.parametrize("name", SPATIAL)
def test_registry_systems_and_their_analyses_are_unchanged(name, shape, monkeypatch):
    monkeypatch.setattr(fj, "MIN_BATCH", 1)   # every shape on the batch-last path
    problem = models.get(name)
    mech = problem.mechanism
    rng = np.random.default_rng(len(name) + len(shape))
    q = np.asarray(problem.q) + 0.02 * rng.standard_normal((*shape, mech.n))
    new = mech.jacobians(q)
    monkeypatch.setattr(fj, "supports", lambda cm: False)
    old = mech.jacobians(q)
    assert new.J_C.shape == old.J_C.shape and new.J_T.shape == old.J_T.shape
    assert new.J_C.dtype == old.J_C.dtype and new.residual.shape == old.residual.shape
    assert new.J_C.flags.c_contiguous and not new.J_C.flags.writeable
    assert (new.row_blocks, new.column_blocks, dict(new.block_kinds)) == (
        old.row_blocks, old.column_blocks, dict(old.block_kinds))
    assert new.joint_labels == old.joint_labels and new.task_labels == old.task_labels
    assert old.blocks is None
    # the block form where the structural pattern has chains (the dense J_C compared
    # below is scattered from it)
    layout = fj.block_layout(mech.compile(), mech.active_mask)
    assert (new.blocks is not None) == (layout is not None)
    np.testing.assert_array_equal(new.q, old.q)
    _agree(new.J_C, old.J_C)
    _agree(new.J_T, old.J_T)
    np.testing.assert_allclose(new.residual, old.residual, rtol=0, atol=1e-15)
    if len(q.reshape(-1, mech.n)) >= 100:
        # the structural pattern over a batch is the same; a single configuration
        # may have an entry that cancels to exactly 0 in one path and to 1e-17 in
        # the other (a contact's rows), which _agree already bounds
        np.testing.assert_array_equal(_nonzero(new.J_C), _nonzero(old.J_C))
    a_new, a_old = new.analyze(), old.analyze()
    np.testing.assert_array_equal(a_new.is_singular, a_old.is_singular)
    # the lengths move with the rounding of J amplified by the conditioning: on the
    # near-singular variant a random 1-ulp perturbation of the old J_C alone moves
    # them by up to 5e-11 relative (6e-15 times the length ratio)
    ln, lo = a_new.velocity_ellipsoid.lengths, a_old.velocity_ellipsoid.lengths
    fin = np.isfinite(lo)
    np.testing.assert_array_equal(np.isfinite(ln), fin)
    lo_f = np.where(fin, lo, 0.0)
    cond = lo_f.max(axis=-1, keepdims=True) / np.where(fin, lo, np.inf).min(axis=-1,
                                                                            keepdims=True)
    assert np.all(np.abs(np.where(fin, ln, 0.0) - lo_f) <= 1e-13 * np.maximum(cond, 1) * lo_f)


def test_no_loops_and_a_task_on_a_body_fixed_to_the_ground():
    rng = np.random.default_rng(3)
    joints = (Joint("f", "fixed", "ground", "base", _pose(rng)),
              Joint("r", "revolute", "base", "arm", _pose(rng), rng.standard_normal(3)),
              Joint("s", "spherical", "arm", "tip", _pose(rng), active=True))
    for task_body in ("base", "tip"):
        mech = Mechanism(("base", "arm", "tip"), joints, (), Task(task_body, (0.1, 0.2, 0.3)))
        cm = mech.compile()
        q = rng.uniform(-1, 1, (9, mech.n))
        jc, jt, res = fj.jacobians(cm, q, chunk=4)
        jc0, jt0, res0 = _batch_first(mech, q)
        assert jc.shape == jc0.shape == (9, 0, 4) and res.shape == res0.shape
        _agree(jt, jt0)
        np.testing.assert_array_equal(res, 0.0)
        assert (task_body == "base") == (not np.any(jt))


def test_small_batches_take_the_batch_first_path_and_large_ones_the_batch_last(monkeypatch):
    mech = models.get("delta").mechanism
    calls = []
    real = fj._chunks              # the batch-last evaluation, dense or block form
    monkeypatch.setattr(fj, "_chunks", lambda cm, q, *args:
                        calls.append(len(q)) or real(cm, q, *args))
    q = np.asarray(models.get("delta").q)
    mech.jacobians(np.broadcast_to(q, (fj.MIN_BATCH - 1, q.size)))
    assert calls == []
    mech.jacobians(np.broadcast_to(q, (fj.MIN_BATCH, q.size)))
    assert calls == [fj.MIN_BATCH]


SPATIAL_CONTACTS = [(k, e) for k, e in CONTACT_CASES if not k.startswith("planar")]


@pytest.mark.parametrize(("kind", "extra"), SPATIAL_CONTACTS,
                         ids=[i for i, (k, _) in zip(CONTACT_IDS, CONTACT_CASES, strict=True)
                              if not k.startswith("planar")])
def test_every_spatial_contact_type_equals_the_batch_first_path_and_the_reference(kind, extra):
    rng = np.random.default_rng(21)
    mech, q0, _ = _contact_pair(kind, extra, rng)
    cm = mech.compile()
    assert fj.supports(cm) and cm.contact_names
    q = q0 + 0.3 * rng.standard_normal((40, mech.n))
    q[0] = q0
    q[1, mech.contact_columns["c"]] = 0.0         # W = 0: the exponentials' series branch
    jc, jt, res = fj.jacobians(cm, q, chunk=16)
    jc0, jt0, res0 = _batch_first(mech, q)
    _agree(jc, jc0)
    _agree(jt, jt0)
    np.testing.assert_allclose(res, res0, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(_nonzero(jc), _nonzero(jc0))
    ref = ReferenceMechanism(mech)
    for i in range(3):
        r = ref.jacobians(q[i])
        np.testing.assert_allclose(jc[i], r.J_C, rtol=0, atol=1e-12)
        np.testing.assert_allclose(res[i], r.residual, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", SPATIAL)
def test_block_form_is_the_dense_jacobians_bit_for_bit(name):
    problem = models.get(name)
    mech = problem.mechanism
    cm = mech.compile()
    rng = np.random.default_rng(len(name))
    q = np.asarray(problem.q) + 0.02 * rng.standard_normal((300, mech.n))
    out = fj.block_jacobians(cm, q, mech.active_mask, chunk=128)
    layout = fj.block_layout(cm, mech.active_mask)
    if layout is None:
        assert out is None
        return
    assert out is not None
    blocks, jt_l, res = out
    jc, jt, res0 = fj.jacobians(cm, q, chunk=128)
    np.testing.assert_array_equal(blocks.dense(), jc)
    np.testing.assert_array_equal(jt_l.transpose(2, 0, 1), jt)
    np.testing.assert_array_equal(res, res0)
    # the declared pattern covers every value written, in every chain
    for c in blocks.classes:
        assert c.pattern is not None
        assert not np.any(c.values[~c.pattern])
    # the structure is that of the builder's pattern, and every nonzero of J_Cp is in it
    pat = fj.structural_pattern(cm, mech.n)
    assert not np.any(jc[:, ~pat])
    system = mech.jacobians(q)
    assert system.blocks is not None and system.chains is system.blocks.structure
    np.testing.assert_array_equal(system.J_C, jc)


def test_delta_blocks_feed_the_internal_motion_path_without_the_dense_matrix():
    problem = models.get("delta")
    mech = problem.mechanism
    rng = np.random.default_rng(2)
    q = mech.assemble(problem.q, active_values=np.asarray(problem.q)[mech.active_mask]
                      + 0.02 * rng.standard_normal((200, 3))).q
    system = mech.jacobians(q)
    assert system.blocks is not None and not system._dense_built
    res = system.analyze()
    lengths = res.velocity_ellipsoid.lengths
    assert not system._dense_built               # the fast path never scattered J_C
    assert bool(np.all(res._engine.regular))
    weighted = system.analyze(active_weight=[1.0, 2.0, 0.5], task_weight=[2.0, 1.0, 1.0])
    assert bool(np.all(weighted._engine.regular)) and not system._dense_built
    for i in range(0, 200, 37):
        one = mp.analyze(system.J_C[i], system.J_T[i], system.active)
        np.testing.assert_allclose(lengths[i], one.velocity_ellipsoid.lengths, rtol=1e-9)
        assert bool(res.is_singular[i]) == bool(one.is_singular)


@pytest.mark.parametrize("name", SPATIAL)
def test_block_form_analyses_agree_with_the_dense_engine(name, monkeypatch):
    """The analysis of a general-builder System carrying its block form, configuration
    by configuration against the dense reference engine on the same matrices."""
    from test_fast_paths import agree

    monkeypatch.setattr(fj, "MIN_BATCH", 1)
    problem = models.get(name)
    mech = problem.mechanism
    rng = np.random.default_rng(len(name) + 1)
    q = np.asarray(problem.q) + 0.02 * rng.standard_normal((6, mech.n))
    system = mech.jacobians(q)
    res = system.analyze()
    jc, jt = np.asarray(system.J_C), np.asarray(system.J_T)
    for i in range(q.shape[0]):
        agree(res, i, mp.analyze(jc[i], jt[i], system.active))
