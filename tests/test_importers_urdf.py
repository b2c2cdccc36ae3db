"""The URDF importer: the kinematic tree read with the standard library, checked
against yourdfpy (forward kinematics), Pinocchio (frame Jacobians) and the native
builder's two-arm mechanism (``multibody.library.two_arm_box``).

Models: ``panda.urdf`` (the kinematic joints and limits of franka_description,
Apache-2.0, with the mimic finger joint) and ``two_arms.urdf`` (the arms of
``two_arm_box`` on one world link), both in tests/data.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from manipulability.chains import SerialChain
from manipulability.conventions import jacobian_from_linear_first
from manipulability.errors import ModelError
from manipulability.importers import combine, contact_at, load_urdf, parse_urdf
from manipulability.multibody import Joint, Task
from manipulability.multibody.library import TWO_ARM_ANGLES, TWO_ARM_TOOL, two_arm_box
from manipulability.spatial import make_transform, rotation_about

DATA = Path(__file__).parent / "data"
PANDA = DATA / "panda.urdf"
TWO_ARMS = DATA / "two_arms.urdf"
Q_PANDA = np.array([0.1, -0.3, 0.2, -2.0, 0.3, 1.6, 0.5])


def _random_panda_q(model, rng, size):
    lo = np.where(np.isfinite(model.position_lower), model.position_lower, -np.pi)
    hi = np.where(np.isfinite(model.position_upper), model.position_upper, np.pi)
    return rng.uniform(lo, hi, size=(size, model.n))


def test_panda_limits_and_layout() -> None:
    m = load_urdf(PANDA, tips="panda_hand_tcp")
    assert m.joint_labels == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert m.active_labels == m.joint_labels
    np.testing.assert_array_equal(m.position_lower[3:4], [-3.0718])
    np.testing.assert_array_equal(m.position_upper[5:6], [3.7525])
    np.testing.assert_array_equal(m.active_rate_limits, [2.175] * 4 + [2.61] * 3)
    np.testing.assert_array_equal(m.active_torque_limits, [87.0] * 4 + [12.0] * 3)
    assert m.mechanism.task.body == "panda_hand_tcp"
    assert m.format == "urdf" and m.source == str(PANDA)


def test_panda_forward_kinematics_matches_yourdfpy() -> None:
    yourdfpy = pytest.importorskip("yourdfpy")
    ref = yourdfpy.URDF.load(str(PANDA), build_scene_graph=True, load_meshes=False,
                             build_collision_scene_graph=False, load_collision_meshes=False)
    m = load_urdf(PANDA)  # the whole tree: arm and both fingers
    rng = np.random.default_rng(1)
    for q in _random_panda_q(m, rng, 5):
        q = q.copy()
        q[8] = q[7]  # the mimic finger follows
        ref.update_cfg(q[:8])
        poses = m.mechanism.forward(q)
        for link in ref.link_map:
            np.testing.assert_allclose(poses[link], ref.get_transform(link, "panda_link0"),
                                       atol=1e-12)


def test_panda_task_jacobian_matches_pinocchio() -> None:
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(PANDA.read_text())
    data = model.createData()
    fid = model.getFrameId("panda_hand_tcp")
    m = load_urdf(PANDA, tips="panda_hand_tcp")
    chain = SerialChain.from_urdf(PANDA, root_link="panda_link0", tip_link="panda_hand_tcp")
    rng = np.random.default_rng(2)
    for q in _random_panda_q(m, rng, 6):
        qp = np.zeros(model.nq)
        qp[:7] = q
        ref = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)[:, :7]
        jt = np.asarray(m.system(q).J_T)
        np.testing.assert_allclose(jt, jacobian_from_linear_first(ref), atol=1e-12)
        np.testing.assert_allclose(jt, chain.jacobian(q), atol=1e-12)


def test_base_placement_moves_the_ellipsoid_rigidly() -> None:
    rot = rotation_about((0.0, 0.0, 1.0), 0.7) @ rotation_about((1.0, 0.0, 0.0), 0.3)
    placed = load_urdf(PANDA, tips="panda_hand_tcp", base_pose=make_transform(rot, (1, 2, 3)))
    here = load_urdf(PANDA, tips="panda_hand_tcp")
    a = placed.system(Q_PANDA).analyze(characteristic_length=0.2).velocity_ellipsoid
    b = here.system(Q_PANDA).analyze(characteristic_length=0.2).velocity_ellipsoid
    np.testing.assert_allclose(a.lengths, b.lengths, rtol=1e-12)
    big = np.kron(np.eye(2), rot)
    # axes are W_T-orthonormal; the block rotation commutes with W_T = diag(L², 1)
    np.testing.assert_allclose(np.abs(np.asarray(a.axes)), np.abs(big @ np.asarray(b.axes)),
                               atol=1e-8)
    p = placed.mechanism.forward(Q_PANDA)["panda_hand_tcp"]
    q = here.mechanism.forward(Q_PANDA)["panda_hand_tcp"]
    np.testing.assert_allclose(p, make_transform(rot, (1, 2, 3)) @ q, atol=1e-13)


def test_hand_with_two_finger_tips_and_a_mimic_coupling() -> None:
    m = load_urdf(PANDA, tips=["panda_leftfinger", "panda_rightfinger"])
    assert m.joint_labels[-2:] == ("panda_finger_joint1", "panda_finger_joint2")
    assert "panda_finger_joint2" not in m.active_labels  # the mimic joint is driven
    (c,) = m.couplings
    assert (c.joint, c.master, c.coefficients) == ("panda_finger_joint2", "panda_finger_joint1",
                                                   (0.0, 1.0))
    q = np.r_[Q_PANDA, 0.03, 0.0]
    assembled = m.assemble(q).q
    assert assembled[-1] == pytest.approx(0.03)
    system = m.system(assembled)
    np.testing.assert_array_equal(system.J_C, [[0] * 7 + [-1.0, 1.0]])
    assert system.rows_of("coupling") == {"panda_finger_joint2_mimic": slice(0, 1)}
    assert float(system.residual) == 0.0
    # the two finger joints open symmetrically: the task (left finger) sees one rate
    res = system.analyze(rate_limits=m.active_rate_limits)
    assert res.shape["n_a"] == 8 and not res.singularities


def test_import_reads_no_mesh_library() -> None:
    code = ("import sys; from manipulability.importers import load_urdf; "
            f"load_urdf({str(PANDA)!r}, tips='panda_hand_tcp'); "
            "bad = [k for k in sys.modules if k.split('.')[0] in "
            "('yourdfpy', 'trimesh', 'lxml', 'mujoco', 'pinocchio')]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def _two_arm_imported(angles):
    arms = load_urdf(TWO_ARMS, ground="ground")
    tree = arms.extend(bodies=["box"], joints=[Joint("box", "floating", "ground", "box")],
                       task=Task("box"))
    q_arms = np.asarray(angles, dtype=float).ravel()
    poses = tree.mechanism.forward(np.r_[q_arms, np.zeros(6)])
    tools = [poses[f"arm{a}_tool"][:3, 3] for a in (1, 2)]
    q_tree = np.r_[q_arms, np.zeros(3), 0.5 * (tools[0] + tools[1])]
    grips = [contact_at(tree.mechanism, q_tree, f"grip{a}", "rigid", f"arm{a}_tool", "box",
                        tools[a - 1]) for a in (1, 2)]
    return tree.extend(contacts=grips), q_tree


def test_two_arms_holding_a_box_reproduce_the_native_builder() -> None:
    rng = np.random.default_rng(3)
    for trial in range(4):
        angles = np.asarray(TWO_ARM_ANGLES) + (0 if trial == 0 else rng.normal(0, 0.3, (2, 6)))
        native = two_arm_box(angles)
        from manipulability.multibody.library import two_arm_box_configuration

        q = two_arm_box_configuration(angles)
        imported, q_imp = _two_arm_imported(angles)
        np.testing.assert_allclose(q_imp, q, atol=1e-12)
        q_full = q  # rigid grips add no coordinates
        a = imported.system(q_full)

        b = native.jacobians(q_full)
        assert a.joint_labels == b.joint_labels
        np.testing.assert_allclose(a.J_C, b.J_C, atol=1e-9)
        np.testing.assert_allclose(a.J_T, b.J_T, atol=1e-9)
        ra = a.analyze(rate_limits=imported.active_rate_limits)
        rb = b.analyze(rate_limits=imported.active_rate_limits)
        np.testing.assert_allclose(ra.velocity_ellipsoid.lengths, rb.velocity_ellipsoid.lengths,
                                   rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(np.abs(np.asarray(ra.velocity_ellipsoid.axes)),
                                   np.abs(np.asarray(rb.velocity_ellipsoid.axes)), atol=1e-9)
        assert [f.kind for f in ra.singularities] == [f.kind for f in rb.singularities]
        assert float(np.asarray(a.residual)) < 1e-12
    # the tool point of the URDF is the native TWO_ARM_TOOL
    assert TWO_ARM_TOOL == (0.1, 0.0, 0.0)


def test_two_pandas_combined_on_one_ground() -> None:
    left = load_urdf(PANDA, tips="panda_hand_tcp", prefix="left/",
                     base_pose=make_transform(np.eye(3), (0.0, 0.5, 0.0)))
    right = load_urdf(PANDA, tips="panda_hand_tcp", prefix="right/",
                      base_pose=make_transform(np.eye(3), (0.0, -0.5, 0.0)))
    both = combine(left, right)
    assert both.n == 14 and both.active_labels[0] == "left/panda_joint1"
    np.testing.assert_array_equal(both.active_rate_limits, np.tile(left.active_rate_limits, 2))
    poses = both.mechanism.forward(np.r_[Q_PANDA, Q_PANDA])
    np.testing.assert_allclose(poses["left/panda_hand_tcp"][:3, 3]
                               - poses["right/panda_hand_tcp"][:3, 3], [0, 1, 0], atol=1e-12)


def test_urdf_errors_name_the_problem() -> None:
    with pytest.raises(ModelError, match="tip 'hand' is not a link of robot 'panda'"):
        load_urdf(PANDA, tips="hand")
    with pytest.raises(ModelError, match="not below base 'panda_link7'"):
        load_urdf(PANDA, base="panda_link7", tips="panda_link3")
    with pytest.raises(ModelError, match="active: 'nope' is not a joint"):
        load_urdf(PANDA, active=["nope"])
    with pytest.raises(ModelError, match="does not exist or is not a regular file"):
        load_urdf(DATA)
    bad = '<robot name="r"><link name="a"/><joint name="j" type="ball"/></robot>'
    with pytest.raises(ModelError, match="unknown type 'ball'"):
        parse_urdf(bad)
    two = ('<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
           '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>')
    with pytest.raises(ModelError, match="2 root links"):
        load_urdf(two)
    cyc = ('<robot name="r"><link name="a"/><link name="b"/>'
           '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
           '<joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint></robot>')
    with pytest.raises(ModelError, match="cycle"):
        parse_urdf(cyc)
