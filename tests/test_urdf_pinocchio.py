"""URDF chains (standard-library parser) checked against closed forms and against Pinocchio.

The models in tests/data were written for this suite: ``planar_3r.urdf`` (a planar
3R arm with a fixed tool joint) and ``arm_6dof.urdf`` (revolute, continuous and
prismatic joints, fixed joints in between, non-trivial xyz/rpy origins, non-unit
and non-axis-aligned axes, and a side branch). Pinocchio is the independent
reference: ``computeFrameJacobian`` with ``LOCAL_WORLD_ALIGNED`` is the tip twist at
the tip origin in world axes, ``LOCAL`` the same in tip axes; Pinocchio orders
twists linear first, converted with ``jacobian_from_linear_first``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from manipulability import spatial as sp
from manipulability.chains import SerialChain
from manipulability.conventions import jacobian_from_linear_first
from manipulability.errors import ModelError

DATA = Path(__file__).parent / "data"
PLANAR = DATA / "planar_3r.urdf"
ARM = DATA / "arm_6dof.urdf"


def pinocchio_setup(path: Path):
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(path.read_text())
    return pin, model, model.createData()


def to_pinocchio_q(model, q: np.ndarray) -> np.ndarray:
    """Our joint angles to Pinocchio's configuration (continuous joints: cos, sin)."""
    qp = np.zeros(model.nq)
    for k in range(1, model.njoints):
        jm = model.joints[k]
        if jm.nq == 2:
            qp[jm.idx_q:jm.idx_q + 2] = [np.cos(q[k - 1]), np.sin(q[k - 1])]
        else:
            qp[jm.idx_q] = q[k - 1]
    return qp


# --------------------------------------------------------------------- loader, no Pinocchio


def test_planar_3r_closed_form() -> None:
    chain = SerialChain.from_urdf(PLANAR, root_link="base", tip_link="tool")
    assert chain.n == 3
    assert chain.joint_names == ("j1", "j2", "j3")
    assert chain.link_names == ("base", "link1", "link2", "tool")
    lengths = np.array([1.0, 0.8, 0.5])
    q = np.random.default_rng(0).uniform(-3, 3, size=(10, 3))
    phi = np.cumsum(q, axis=-1)
    x = np.sum(lengths * np.cos(phi), axis=-1)
    y = np.sum(lengths * np.sin(phi), axis=-1)
    t = chain.forward(q)
    np.testing.assert_allclose(t[:, 0, 3], x, atol=1e-14)
    np.testing.assert_allclose(t[:, 1, 3], y, atol=1e-14)
    np.testing.assert_allclose(t[:, 2, 3], 0.0, atol=1e-15)
    # Jacobian rows (ω_z, v_x, v_y) of the tip: revolute joint i at p_i gives
    # [1, -(y - y_i), x - x_i]
    jac = chain.jacobian(q)
    joints = np.stack([np.zeros((10, 2)),
                       np.stack([np.cos(phi[:, 0]), np.sin(phi[:, 0])], axis=-1),
                       np.stack([np.cos(phi[:, 0]) + 0.8 * np.cos(phi[:, 1]),
                                 np.sin(phi[:, 0]) + 0.8 * np.sin(phi[:, 1])], axis=-1)], axis=1)
    np.testing.assert_allclose(jac[:, 2], 1.0, atol=1e-15)
    np.testing.assert_allclose(jac[:, 3], -(y[:, None] - joints[..., 1]), atol=1e-14)
    np.testing.assert_allclose(jac[:, 4], x[:, None] - joints[..., 0], atol=1e-14)


def test_path_string_and_pathlike_give_the_same_chain() -> None:
    a = SerialChain.from_urdf(ARM, root_link="world", tip_link="tool0")
    b = SerialChain.from_urdf(str(ARM), root_link="world", tip_link="tool0")
    c = SerialChain.from_urdf(ARM.read_text(), root_link="world", tip_link="tool0")
    for other in (b, c):
        np.testing.assert_array_equal(a.screws, other.screws)
        np.testing.assert_array_equal(a.link_homes, other.link_homes)
        assert a.joint_names == other.joint_names
    assert a.joint_types == ("revolute", "revolute", "prismatic", "revolute", "revolute",
                             "revolute")
    assert a.link_names == ("world", "shoulder", "upper_arm", "slider", "forearm", "wrist1",
                            "tool0")


def test_loader_errors() -> None:
    with pytest.raises(ModelError, match=r"tip_link 'hand' is not a link of robot 'arm_6dof'.*"
                                         r"its links are: world, base_link"):
        SerialChain.from_urdf(ARM, root_link="world", tip_link="hand")
    with pytest.raises(ModelError, match="root_link 'ground' is not a link"):
        SerialChain.from_urdf(ARM, root_link="ground", tip_link="tool0")
    with pytest.raises(ModelError, match="tip_link 'world' is not below root_link 'tool0'"):
        SerialChain.from_urdf(ARM, root_link="tool0", tip_link="world")
    with pytest.raises(ModelError, match="tip_link 'camera' is not below root_link 'wrist1'"):
        SerialChain.from_urdf(ARM, root_link="wrist1", tip_link="camera")
    with pytest.raises(ModelError, match="no movable joint between 'world' and 'base_link'"):
        SerialChain.from_urdf(ARM, root_link="world", tip_link="base_link")
    with pytest.raises(ModelError, match="does not exist"):
        SerialChain.from_urdf(DATA / "no_such_file.urdf", root_link="a", tip_link="b")
    with pytest.raises(ModelError, match="the URDF string is not well-formed XML"):
        SerialChain.from_urdf('<robot name="x"><link name="a"/><joint', root_link="a",
                              tip_link="b")


def _two_link(joint_xml: str) -> str:
    return f"""<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j0" type="revolute"><parent link="a"/><child link="b"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      {joint_xml}</robot>"""


@pytest.mark.parametrize("jtype", ["floating", "planar"])
def test_unsupported_joint_types(jtype: str) -> None:
    xml = _two_link(f'<joint name="free" type="{jtype}"><parent link="b"/><child link="c"/>'
                    "</joint>")
    with pytest.raises(ModelError, match=f"joint 'free' has type '{jtype}'.*expected one of: "
                                         "revolute, continuous, prismatic, fixed"):
        SerialChain.from_urdf(xml, root_link="a", tip_link="c")


def test_mimic_joint_rejected() -> None:
    xml = _two_link('<joint name="m" type="revolute"><parent link="b"/><child link="c"/>'
                    '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
                    '<mimic joint="j0" multiplier="2"/></joint>')
    with pytest.raises(ModelError, match="joint 'm' mimics joint 'j0'"):
        SerialChain.from_urdf(xml, root_link="a", tip_link="c")


def test_sub_chain_is_the_relative_kinematics() -> None:
    full = SerialChain.from_urdf(ARM, root_link="world", tip_link="tool0")
    sub = SerialChain.from_urdf(ARM, root_link="shoulder", tip_link="tool0")
    assert sub.n == 5
    rng = np.random.default_rng(1)
    q = rng.uniform(-2, 2, size=(4, 6))
    t_sh = full.link_transforms(q)[:, 1]
    np.testing.assert_allclose(sub.forward(q[:, 1:]), sp.invert_transform(t_sh) @ full.forward(q),
                               atol=1e-13)


# --------------------------------------------------------------------- against Pinocchio


@pytest.mark.parametrize("path, root, tip", [(PLANAR, "base", "tool"),
                                             (ARM, "world", "tool0")])
def test_forward_and_jacobians_match_pinocchio(path: Path, root: str, tip: str) -> None:
    pin, model, data = pinocchio_setup(path)
    chain = SerialChain.from_urdf(path, root_link=root, tip_link=tip)
    assert model.nv == chain.n
    assert tuple(model.names[1:]) == chain.joint_names
    fid = model.getFrameId(tip)
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, size=chain.n)
        qp = to_pinocchio_q(model, q)
        pin.framesForwardKinematics(model, data, qp)
        np.testing.assert_allclose(chain.forward(q), data.oMf[fid].homogeneous, atol=1e-10,
                                   rtol=0)
        j_world = jacobian_from_linear_first(
            pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED))
        j_local = jacobian_from_linear_first(
            pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL))
        np.testing.assert_allclose(chain.jacobian(q), j_world, atol=1e-10, rtol=0)
        np.testing.assert_allclose(chain.jacobian(q, frame="tip"), j_local, atol=1e-10, rtol=0)


def test_link_transforms_and_link_jacobians_match_pinocchio() -> None:
    pin, model, data = pinocchio_setup(ARM)
    chain = SerialChain.from_urdf(ARM, root_link="world", tip_link="tool0")
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, size=chain.n)
    qp = to_pinocchio_q(model, q)
    pin.framesForwardKinematics(model, data, qp)
    frames = chain.link_transforms(q)
    for i, name in enumerate(chain.link_names):
        fid = model.getFrameId(name)
        np.testing.assert_allclose(frames[i], data.oMf[fid].homogeneous, atol=1e-10, rtol=0)
        j_ref = jacobian_from_linear_first(
            pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED))
        np.testing.assert_allclose(chain.link_jacobian(q, name), j_ref, atol=1e-10, rtol=0)


def test_jacobian_at_a_point_matches_pinocchio_shifted() -> None:
    """Pinocchio's tip Jacobian moved to a world point with v_p = v_tip + ω × (p - tip)."""
    pin, model, data = pinocchio_setup(ARM)
    chain = SerialChain.from_urdf(ARM, root_link="world", tip_link="tool0")
    fid = model.getFrameId("tool0")
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, size=chain.n)
        point = rng.normal(size=3)
        qp = to_pinocchio_q(model, q)
        pin.framesForwardKinematics(model, data, qp)
        j_tip = jacobian_from_linear_first(
            pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED))
        tip = data.oMf[fid].translation
        expected = j_tip.copy()
        expected[3:] += np.cross(j_tip[:3].T, point - tip).T
        np.testing.assert_allclose(chain.jacobian(q, point=point), expected, atol=1e-10, rtol=0)


def test_sub_chain_jacobian_matches_pinocchio() -> None:
    """Chain from 'shoulder' to 'tool0': Pinocchio's columns of joints 2..6 in shoulder axes."""
    pin, model, data = pinocchio_setup(ARM)
    sub = SerialChain.from_urdf(ARM, root_link="shoulder", tip_link="tool0")
    fid, sid = model.getFrameId("tool0"), model.getFrameId("shoulder")
    rng = np.random.default_rng(5)
    q = rng.uniform(-np.pi, np.pi, size=6)
    qp = to_pinocchio_q(model, q)
    pin.framesForwardKinematics(model, data, qp)
    j_world = jacobian_from_linear_first(
        pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED))[:, 1:]
    r_sh = data.oMf[sid].rotation
    np.testing.assert_allclose(sub.jacobian(q[1:]), sp.rotate_jacobian(j_world, r_sh.T),
                               atol=1e-10, rtol=0)
