"""The Pinocchio importer, checked against Pinocchio's own constraint Jacobians
(``getConstraintJacobian`` / ``getConstraintsJacobian``: point and frame anchors,
``RigidConstraintModel`` 3-D and 6-D) and frame Jacobians, and against the native
five-bar and two-arm mechanisms of ``multibody.library``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from manipulability.conventions import jacobian_from_linear_first
from manipulability.errors import ModelError
from manipulability.importers import from_pinocchio, load_urdf
from manipulability.multibody.library import (
    TWO_ARM_ANGLES,
    five_bar,
    five_bar_configuration,
    two_arm_box,
    two_arm_box_configuration,
)

pin = pytest.importorskip("pinocchio", reason="the Pinocchio importer needs Pinocchio")
from manipulability.importers.pinocchio import (  # noqa: E402
    pinocchio_q,
    q_from_pinocchio,
    velocity_map,
)

DATA = Path(__file__).parent / "data"


def _five_bar_model():
    m = pin.Model()
    eye = np.eye(3)
    j1 = m.addJoint(0, pin.JointModelRZ(), pin.SE3(eye, np.array([-0.5, 0, 0])), "q1")
    j2 = m.addJoint(j1, pin.JointModelRZ(), pin.SE3(eye, np.array([1.0, 0, 0])), "q2")
    j3 = m.addJoint(0, pin.JointModelRZ(), pin.SE3(eye, np.array([0.5, 0, 0])), "q3")
    j4 = m.addJoint(j3, pin.JointModelRZ(), pin.SE3(eye, np.array([1.0, 0, 0])), "q4")
    m.addFrame(pin.Frame("P", j2, pin.SE3(eye, np.array([1.2, 0, 0])), pin.FrameType.OP_FRAME))
    return m, j2, j4


def _constraint_jacobian(model, data, q_pin, constraints):
    pin.computeJointJacobians(model, data, q_pin)
    pin.framesForwardKinematics(model, data, q_pin)
    blocks = []
    for c in constraints:
        cd = c.createData()
        c.calc(model, data, cd)
        blocks.append(pin.getConstraintJacobian(model, data, c, cd))
    return np.vstack(blocks)


@pytest.mark.parametrize("kind", ["point_anchor", "rigid_3d"])
def test_five_bar_constraint_jacobian_and_native_builder(kind) -> None:
    model, j2, j4 = _five_bar_model()
    tip = pin.SE3(np.eye(3), np.array([1.2, 0, 0]))
    c = (pin.PointAnchorConstraintModel(model, j2, tip, j4, tip) if kind == "point_anchor" else
         pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, j2, tip, j4, tip, pin.LOCAL))
    sign = 1.0 if kind == "point_anchor" else -1.0
    spatial = from_pinocchio(model, [c], active=["q1", "q3"], task_frame="P")
    planar = from_pinocchio(model, [c], active=["q1", "q3"], task_frame="P",
                            components=("vx", "vy"), planar=True)
    native = five_bar()
    data = model.createData()
    rng = np.random.default_rng(0)
    for point in rng.uniform([-0.5, 1.0], [0.5, 1.9], size=(5, 2)):
        q = five_bar_configuration(native, point)
        q_pin = pinocchio_q(spatial, q)
        ref = _constraint_jacobian(model, data, q_pin, [c]) @ velocity_map(spatial, q)
        system = spatial.system(q)
        np.testing.assert_allclose(ref, sign * np.asarray(system.J_C), atol=1e-10)
        frame = pin.getFrameJacobian(model, data, model.getFrameId("P"), pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(jacobian_from_linear_first(frame) @ velocity_map(spatial, q),
                                   system.J_T, atol=1e-10)
        a = planar.system(q)
        b = native.jacobians(q)
        np.testing.assert_allclose(a.J_C, b.J_C, atol=1e-12)
        ra, rb = a.analyze(), b.analyze()
        np.testing.assert_allclose(ra.velocity_ellipsoid.lengths, rb.velocity_ellipsoid.lengths,
                                   rtol=1e-9)
        assert [f.kind for f in ra.singularities] == [f.kind for f in rb.singularities]


@pytest.mark.parametrize("kind", ["frame_anchor", "rigid_6d"])
def test_two_arms_holding_a_box_with_frame_constraints(kind) -> None:
    model = pin.buildModelFromXML((DATA / "two_arms.urdf").read_text())
    box = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "box")
    data = model.createData()
    rng = np.random.default_rng(1)
    for trial in range(3):
        angles = np.asarray(TWO_ARM_ANGLES) + (0 if trial == 0 else rng.normal(0, 0.2, (2, 6)))
        q = two_arm_box_configuration(angles)
        native = two_arm_box(angles)
        q_pin = np.zeros(model.nq)
        q_pin[:12] = angles.ravel()
        q_pin[12:15] = q[-3:]
        q_pin[18] = 1.0  # identity quaternion (x, y, z, w)
        pin.forwardKinematics(model, data, q_pin)
        constraints = []
        for a in (1, 2):
            jid = model.getJointId(f"arm{a}j6")
            tool = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.0]))
            on_box = data.oMi[box].inverse() * data.oMi[jid] * tool
            constraints.append(
                pin.FrameAnchorConstraintModel(model, jid, tool, box, on_box)
                if kind == "frame_anchor" else
                pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, model, jid, tool, box, on_box,
                                         pin.LOCAL))
        sign = 1.0 if kind == "frame_anchor" else -1.0
        imported = from_pinocchio(model, constraints, task_joint="box")
        assert imported.joint_labels == native.joint_labels[:12] + imported.joint_labels[12:]
        np.testing.assert_allclose(q_from_pinocchio(imported, q_pin), q, atol=1e-12)
        system = imported.system(q)
        assert float(np.asarray(system.residual)) < 1e-12
        ref = _constraint_jacobian(model, data, q_pin, constraints) @ velocity_map(imported, q)
        jc = np.asarray(system.J_C)
        for k in range(2):
            np.testing.assert_allclose(jacobian_from_linear_first(ref[6 * k:6 * k + 6]),
                                       sign * jc[6 * k:6 * k + 6], atol=1e-10)
        b = native.jacobians(q)
        ra, rb = system.analyze(characteristic_length=0.5), b.analyze(characteristic_length=0.5)
        np.testing.assert_allclose(ra.velocity_ellipsoid.lengths, rb.velocity_ellipsoid.lengths,
                                   rtol=1e-9, atol=1e-12)
        assert [f.kind for f in ra.singularities] == [f.kind for f in rb.singularities]


def test_limits_and_continuous_and_spherical_joints() -> None:
    model = pin.buildModelFromXML((DATA / "panda.urdf").read_text())
    imported = from_pinocchio(model, task_frame="panda_hand_tcp")
    urdf = load_urdf(DATA / "panda.urdf")
    np.testing.assert_allclose(imported.rate_limits, urdf.rate_limits)
    np.testing.assert_allclose(imported.torque_limits, urdf.torque_limits)
    np.testing.assert_allclose(imported.position_lower, urdf.position_lower)
    m = pin.Model()
    j1 = m.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "c")
    j2 = m.addJoint(j1, pin.JointModelSpherical(), pin.SE3(np.eye(3), np.array([0.3, 0, 0])), "s")
    m.addJoint(j2, pin.JointModelPrismaticUnaligned(np.array([0.6, 0.8, 0.0])),
               pin.SE3(np.eye(3), np.array([0, 0, 0.2])), "p")
    imp = from_pinocchio(m, active=["c", "p"], task_joint="p", task_point=(0.1, 0.2, 0.3))
    data = m.createData()
    rng = np.random.default_rng(2)
    for _ in range(4):
        q = rng.normal(0, 0.7, imp.n)
        q_pin = pinocchio_q(imp, q)
        np.testing.assert_allclose(q_from_pinocchio(imp, q_pin), q, atol=1e-12)
        pin.computeJointJacobians(m, data, q_pin)
        pin.framesForwardKinematics(m, data, q_pin)
        jac = pin.getJointJacobian(m, data, 3, pin.LOCAL_WORLD_ALIGNED)
        point = data.oMi[3].rotation @ np.array([0.1, 0.2, 0.3])
        jac[:3] += np.cross(jac[3:].T, point).T  # shift the linear part to the task point
        np.testing.assert_allclose(jacobian_from_linear_first(jac) @ velocity_map(imp, q),
                                   imp.system(q).J_T, atol=1e-12)


def test_unsupported_pinocchio_input() -> None:
    m = pin.Model()
    m.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "pl")
    with pytest.raises(ModelError, match="JointModelPlanar is not supported"):
        from_pinocchio(m)
    model, _, _ = _five_bar_model()
    with pytest.raises(ModelError, match="task_frame: unknown frame 'nope'"):
        from_pinocchio(model, task_frame="nope")
    with pytest.raises(ModelError, match="active: unknown joint 'x'"):
        from_pinocchio(model, active=["x"])
