"""The general builder reproduces the dedicated builders on whole batches.

Batched Jacobians and batched assembly of the general builder (manipulability.multibody)
against the batched dedicated Gough–Stewart and planar 3-RPR builders and the
(single-configuration) dedicated grasp builder, configuration by configuration, to
1e-9: ellipsoid lengths, the manipulability Jacobian and the classification.
"""

from __future__ import annotations

import numpy as np

from manipulability.chains import PlanarChain
from manipulability.mechanisms.grasp import Contact, Finger, Grasp
from manipulability.mechanisms.planar_platform import Planar3RPR
from manipulability.mechanisms.stewart import GoughStewart
from manipulability.multibody import library as lib
from manipulability.spatial import exp_rotation

BATCH = (3, 4)


def _agree(ours, ref, index):
    a, b = ours[index], ref[index]
    np.testing.assert_allclose(a.velocity_ellipsoid.lengths, b.velocity_ellipsoid.lengths,
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.manipulability_jacobian, b.manipulability_jacobian,
                               atol=1e-9)
    assert a.kinds == b.kinds
    for attr in ("n_unstable", "n_degenerate", "n_hyperstatic", "n_infeasible_active"):
        assert int(getattr(a, attr)) == int(getattr(b, attr)), attr


def test_gough_stewart_batch_against_the_dedicated_42_rate_builder():
    rng = np.random.default_rng(11)
    gs = GoughStewart.symmetric_6_6(base_radius=1.0, platform_radius=0.6,
                                    base_half_angle=np.deg2rad(10.0),
                                    platform_half_angle=np.deg2rad(15.0))
    b, p = np.asarray(gs.base_anchors), np.asarray(gs.platform_anchors)
    tp = np.array([0.05, -0.02, 0.1])
    mech = lib.gough_stewart(b, p, task_point=tp,
                             components=("wx", "wy", "wz", "vx", "vy", "vz"))
    home = lib.gough_stewart_configuration(b, p, (0.0, 0.0, 1.0), np.eye(3))
    pos = np.array([0.0, 0.0, 1.0]) + rng.uniform(-0.1, 0.1, (*BATCH, 3))
    rot = exp_rotation(rng.uniform(-0.25, 0.25, (*BATCH, 3)))
    target = pos + np.einsum("...ij,j->...i", rot, tp)
    asm = mech.assemble_task(home, position=target, rotation=rot)       # one batched solve
    assert asm.converged.all() and asm.q.shape == (*BATCH, mech.n)
    ours = mech.jacobians(asm.q).analyze()
    ref = gs.constrained_jacobians(pos, rot, task_point=tp, task="twist").analyze()
    assert ours.batch_shape == ref.batch_shape == BATCH
    for index in np.ndindex(*BATCH):
        _agree(ours, ref, index)


def test_planar_3rpr_batch_against_the_dedicated_builder():
    rng = np.random.default_rng(12)
    pl = Planar3RPR.fig7()
    base, plat = np.asarray(pl.base_points), np.asarray(pl.platform_points)
    mech = lib.planar_3rpr(base, plat)
    centre = base.mean(axis=0)
    pos = centre + rng.uniform(-0.15, 0.15, (*BATCH, 2))
    ang = rng.uniform(-0.4, 0.4, BATCH)
    guess = lib.planar_3rpr_configuration(base, plat, centre, 0.0)
    d_active = np.linalg.norm(pos[..., None, :] + np.einsum(
        "...ij,kj->...ki", np.stack([np.stack([np.cos(ang), -np.sin(ang)], -1),
                                     np.stack([np.sin(ang), np.cos(ang)], -1)], -2), plat)
        - base, axis=-1)                                   # leg lengths of each pose
    asm = mech.assemble(guess, active_values=d_active)     # forward kinematics, batched
    assert asm.converged.all()
    ours = mech.jacobians(asm.q).analyze()
    got_pos, _ = mech.task_pose(asm.q)
    got_ang = np.asarray(asm.q)[..., 0] + np.asarray(asm.q)[..., 2]   # theta1 + phi1
    ref = pl.constrained_jacobians(got_pos[..., :2], got_ang).analyze()
    for index in np.ndindex(*BATCH):
        _agree(ours, ref, index)
    # forward kinematics may land on another assembly branch; it keeps the leg lengths
    np.testing.assert_allclose(np.asarray(asm.q)[..., mech.active_mask], d_active, atol=1e-12)


def test_two_finger_grasp_batch_against_the_dedicated_grasp_builder():
    """Pivoting contacts (the welded grasp has one degree of freedom, not a 2-D batch of
    bar positions; it is compared at single configurations in test_library)."""
    pivoting = True
    rng = np.random.default_rng(13)
    mech = lib.planar_two_finger_grasp(pivoting=pivoting)
    q0 = lib.planar_two_finger_configuration(pivoting=pivoting)
    mid0 = np.asarray(mech.task_pose(q0)[0])
    shift = rng.uniform(-0.05, 0.05, (*BATCH, 3))
    asm = mech.assemble_task(q0, position=mid0 + shift)
    assert asm.converged.all()
    system = mech.jacobians(asm.q)
    ours = system.analyze()
    chains = (PlanarChain([1.0, 1.0], base=(-1.0, 0.0)), PlanarChain([1.0, 1.0], base=(1.0, 0.0)))
    kind = "planar_pivot"
    for index in np.ndindex(*BATCH):
        q = np.asarray(asm.q)[index]
        q1, q2 = q[0:2], q[2:4]
        tips = [chains[0].forward(q1)[:2], chains[1].forward(q2)[:2]]
        mid = np.asarray(mech.task_pose(q)[0])[:2]
        grasp = Grasp([Finger.from_chain(chains[0], q1), Finger.from_chain(chains[1], q2)],
                      [Contact(0, tips[0], (0.0, 1.0), kind), Contact(1, tips[1], (0.0, 1.0), kind)],
                      task_point=mid, task_components="translation")
        ref = grasp.analyze()
        a = ours[index]
        np.testing.assert_allclose(a.velocity_ellipsoid.lengths, ref.velocity_ellipsoid.lengths,
                                   rtol=1e-9, atol=1e-12)
        assert a.kinds == ref.kinds
        assert int(a.n_hyperstatic) == int(ref.n_hyperstatic)
