"""The MJCF importer, checked against MuJoCo itself (equality-constraint rows of
``efc_J``, ``mj_jacSite``) and against the native builder's five-bar and Delta
(``multibody.library``): same Jacobians, ellipsoid and classification.

Models: ``five_bar.xml`` and ``delta.xml`` in tests/data (connect equalities between
sites, actuators on the base joints), and a test chain below with hinge (with
``ref``), slide, ball and free joints, welds (body and site semantics, a
``torquescale``), a connect and joint couplings.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from manipulability.errors import ModelError
from manipulability.importers import load_mjcf
from manipulability.multibody.library import (
    delta_configuration,
    delta_robot,
    five_bar,
    five_bar_configuration,
)

mujoco = pytest.importorskip("mujoco", reason="the MJCF importer needs the 'mujoco' package")
from manipulability.importers.mjcf import q_from_qpos, qpos_from_q, velocity_map  # noqa: E402

DATA = Path(__file__).parent / "data"
FIVE_BAR = DATA / "five_bar.xml"
DELTA = DATA / "delta.xml"

CHAIN = """<mujoco model="chain"><compiler angle="radian"/>
<default><geom type="sphere" size="0.02" mass="0.1" contype="0" conaffinity="0"/></default>
<worldbody>
  <body name="l1" pos="0 0 0.3" quat="0.9 0.1 0.2 0.3">
    <joint name="h1" type="hinge" axis="0 0.3 1" pos="0.05 0 0" ref="0.4" range="-2 2"/><geom/>
    <body name="l2" pos="0.4 0.1 0">
      <joint name="s2" type="slide" axis="1 0.2 0" ref="0.1"/>
      <joint name="b2" type="ball" pos="0 0.02 0"/><geom/>
      <body name="hand" pos="0.3 0 0.05" euler="0.2 0.1 0.3">
        <joint name="h3" type="hinge" axis="1 0 0"/><geom/>
        <site name="tip" pos="0.1 0.02 0.03"/><site name="grip" pos="0.05 0 0" euler="0.1 0.2 0"/>
      </body>
    </body>
  </body>
  <body name="box" pos="0.7 0.2 0.6" quat="0.8 0.3 0.1 0.2"><joint name="free" type="free"/><geom/>
    <site name="handle" pos="0.02 0.01 0" euler="0.3 0 0.1"/></body>
  <body name="k1" pos="-0.3 0 0"><joint name="hk" type="hinge" axis="0 1 0"/><geom/>
    <body name="k2" pos="0 0 0.5"><joint name="hk2" type="hinge" axis="1 0 0" ref="0.2"/><geom/>
    </body></body>
</worldbody>
<equality>%s</equality>
<actuator><motor joint="h1" gear="3" forcerange="-2 2" forcelimited="true"/><motor joint="s2"/>
  <motor joint="h3"/></actuator>
</mujoco>"""
WELDS = {
    "body": '<weld name="W" body1="hand" body2="box" anchor="0.03 0.01 -0.02" torquescale="2.5"/>',
    "site": '<weld name="W" site1="grip" site2="handle"/>',
    "reversed": '<weld name="W" body1="box" body2="hand"/>',
}
CONNECT = '<connect name="C" body1="k2" body2="box" anchor="0 0.1 0.4"/>'


def _mj(source):
    m = (mujoco.MjModel.from_xml_path(str(source)) if isinstance(source, Path)
         else mujoco.MjModel.from_xml_string(source))
    m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    return m, mujoco.MjData(m)


def _efc(m, d, imported, q):
    """MuJoCo's equality rows at ``q`` in our rate coordinates, and their residual."""
    d.qpos[:] = qpos_from_q(imported, q)
    mujoco.mj_forward(m, d)
    eq = np.asarray(d.efc_type) == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    jac = np.asarray(d.efc_J).reshape(d.nefc, m.nv)[eq]
    return jac @ velocity_map(imported, q), np.asarray(d.efc_pos)[eq]


def _site_jacobian(m, d, site, imported, q):
    """``mj_jacSite`` at ``d`` as ``[ω; v]`` rows over our rates (the documented
    conversion: rows reordered, columns through ``velocity_map``)."""
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, jr, m.site(site).id)
    return np.vstack([jr, jp]) @ velocity_map(imported, q)


def _same_analysis(a, b, tol=1e-9):
    ea, eb = a.velocity_ellipsoid, b.velocity_ellipsoid
    np.testing.assert_allclose(ea.lengths, eb.lengths, rtol=tol, atol=tol)
    np.testing.assert_allclose(np.abs(np.asarray(ea.axes)), np.abs(np.asarray(eb.axes)), atol=tol)
    assert [f.kind for f in a.singularities] == [f.kind for f in b.singularities]
    for fa, fb in zip(a.singularities, b.singularities, strict=True):
        assert fa.basis.shape == fb.basis.shape


# ------------------------------------------------------------------ the five-bar
def test_five_bar_layout_actuators_and_limits() -> None:
    fb = load_mjcf(FIVE_BAR, task_site="P1", components=("vx", "vy"), planar=True)
    assert fb.mechanism.name == "five-bar" and fb.format == "mjcf"
    assert fb.joint_labels == ("q1", "q2", "q3", "q4")
    assert fb.active_labels == ("q1", "q3")
    np.testing.assert_array_equal(fb.active_torque_limits, [10.0, 8.0])  # gear · |range|
    np.testing.assert_array_equal(fb.position_lower, [-3.0, -np.inf, -3.0, -np.inf])
    assert np.all(np.isinf(fb.rate_limits))  # MJCF states no rate limits


def test_five_bar_reproduces_the_native_builder() -> None:
    fb = load_mjcf(FIVE_BAR, task_site="P1", components=("vx", "vy"), planar=True)
    native = five_bar()
    rng = np.random.default_rng(0)
    for point in rng.uniform([-0.5, 1.0], [0.5, 1.9], size=(6, 2)):
        q = five_bar_configuration(native, point, elbows=(1, -1))
        a = fb.system(q)
        b = native.jacobians(q)
        assert float(np.asarray(a.residual)) < 1e-12
        np.testing.assert_allclose(a.J_C, b.J_C, atol=1e-12)
        np.testing.assert_allclose(a.J_T, b.J_T, atol=1e-12)
        _same_analysis(a.analyze(torque_limits=fb.active_torque_limits),
                       b.analyze(torque_limits=fb.active_torque_limits))


def test_five_bar_rows_match_mujoco_efc_and_jac_site() -> None:
    fb = load_mjcf(FIVE_BAR, task_site="P1")  # spatial: the connect gives 3 rows
    m, d = _mj(FIVE_BAR)
    native = five_bar()
    rng = np.random.default_rng(1)
    for point in rng.uniform([-0.5, 1.0], [0.5, 1.9], size=(5, 2)):
        q = five_bar_configuration(native, point)
        efc, pos = _efc(m, d, fb, q)
        assert np.abs(pos).max() < 1e-12
        jc = np.asarray(fb.system(q).J_C)
        r1 = fb.mechanism.forward(q)["dist1"][:3, :3]
        np.testing.assert_allclose(efc, -r1 @ jc, atol=1e-10)
        np.testing.assert_allclose(_site_jacobian(m, d, "P1", fb, q), fb.system(q).J_T, atol=1e-10)
    # the spatial five-bar's vz row is identically zero: hyperstatic, unlike the planar one
    res = fb.system(q).analyze()
    assert "hyperstatic" in {f.kind.value for f in res.singularities}


# ---------------------------------------------------------------------- the Delta
def test_delta_reproduces_the_native_builder_and_mujoco() -> None:
    imported = load_mjcf(DELTA, task_site="centre", components=("vx", "vy", "vz"))
    native = delta_robot()
    assert imported.joint_labels == native.joint_labels
    assert imported.active_labels == ("a1", "a2", "a3")
    m, d = _mj(DELTA)
    rng = np.random.default_rng(2)
    for pos in rng.uniform([-0.15, -0.15, -0.85], [0.15, 0.15, -0.6], size=(5, 3)):
        q = delta_configuration(pos)
        a = imported.system(q)
        b = native.jacobians(q)
        assert float(np.asarray(a.residual)) < 1e-12
        np.testing.assert_allclose(a.J_T, b.J_T, atol=1e-12)
        _same_analysis(a.analyze(rate_limits=[2.0, 2.5, 3.0]),
                       b.analyze(rate_limits=[2.0, 2.5, 3.0]))
        efc, res = _efc(m, d, imported, q)
        assert np.abs(res).max() < 1e-12
        r_platform = imported.mechanism.forward(q)["platform"][:3, :3]
        jc = np.asarray(a.J_C)
        for k in range(len(imported.mechanism.loops)):
            np.testing.assert_allclose(efc[3 * k:3 * k + 3], -r_platform @ jc[3 * k:3 * k + 3],
                                       atol=1e-10)
        np.testing.assert_allclose(_site_jacobian(m, d, "centre", imported, q)[3:], a.J_T, atol=1e-10)
        np.testing.assert_allclose(q_from_qpos(imported, d.qpos), q, atol=1e-12)


# ------------------------------------------------- welds, connects, couplings, joints
@pytest.mark.parametrize("semantics", sorted(WELDS))
def test_weld_and_connect_rows_match_mujoco(semantics) -> None:
    xml = CHAIN % (WELDS[semantics] + CONNECT)
    imported = load_mjcf(xml, task_site="tip")
    m, d = _mj(xml)
    scale = 2.5 if semantics == "body" else 1.0
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = imported.assemble(imported.q0 + rng.normal(0.0, 0.2, imported.n)).q
        efc, pos = _efc(m, d, imported, q)
        assert np.abs(pos).max() < 1e-9
        system = imported.system(q)
        jc = np.asarray(system.J_C)
        poses = imported.mechanism.forward(q)
        weld, conn = imported.mechanism.loops
        r_cut = (poses[weld.parent] @ weld.origin)[:3, :3]
        np.testing.assert_allclose(efc[:3], -r_cut @ jc[3:6], atol=1e-10)
        np.testing.assert_allclose(efc[3:6], -0.5 * scale * jc[0:3], atol=1e-10)
        r_k2 = poses[conn.parent][:3, :3]
        np.testing.assert_allclose(efc[6:9], -r_k2 @ jc[6:9], atol=1e-10)
        np.testing.assert_allclose(_site_jacobian(m, d, "tip", imported, q), system.J_T, atol=1e-10)
        # the free body's task Jacobian (ω world, v world at the site) through velocity_map
        on_box = imported.with_task(load_mjcf(xml, task_site="handle").mechanism.task)
        np.testing.assert_allclose(_site_jacobian(m, d, "handle", on_box, q), on_box.system(q).J_T,
                                   atol=1e-10)


def test_joint_couplings_match_mujoco_rows() -> None:
    eqs = ('<joint name="J1" joint1="hk2" joint2="hk" polycoef="0.1 2 0.5 -0.3 0"/>'
           '<joint name="J0" joint1="h3"/>')
    xml = CHAIN % eqs
    imported = load_mjcf(xml, task_site="tip")
    assert [c.name for c in imported.couplings] == ["J1", "J0"]
    m, d = _mj(xml)
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = imported.q0 + rng.normal(0.0, 0.5, imported.n)
        efc, pos = _efc(m, d, imported, q)
        system = imported.system(q)
        rows = system.rows_of("coupling")
        jc = np.asarray(system.J_C)
        np.testing.assert_allclose(efc, jc[[rows["J1"].start, rows["J0"].start]], atol=1e-12)
        for c, value in zip(imported.couplings, pos, strict=True):
            labels = imported.joint_labels
            qm = q[labels.index(c.master)] if c.master else 0.0
            assert c.residual(q[labels.index(c.joint)], qm) == pytest.approx(value, abs=1e-12)


def test_coordinates_round_trip_and_reference_configuration() -> None:
    xml = CHAIN % ""
    imported = load_mjcf(xml)
    m, d = _mj(xml)
    np.testing.assert_allclose(qpos_from_q(imported, imported.q0), m.qpos0, atol=1e-12)
    rng = np.random.default_rng(5)
    for _ in range(4):
        q = imported.q0 + rng.normal(0.0, 0.6, imported.n)
        d.qpos[:] = qpos_from_q(imported, q)
        mujoco.mj_kinematics(m, d)
        poses = imported.mechanism.forward(q)
        for b in range(1, m.nbody):
            name = m.body(b).name
            np.testing.assert_allclose(poses[name][:3, 3], d.xpos[b], atol=1e-12)
            np.testing.assert_allclose(poses[name][:3, :3], d.xmat[b].reshape(3, 3), atol=1e-12)
        np.testing.assert_allclose(q_from_qpos(imported, d.qpos), q, atol=1e-10)
    assert imported.active_labels == ("h1", "s2", "h3")
    assert imported.active_torque_limits[0] == 6.0


def test_unsupported_mjcf_is_refused_clearly() -> None:
    tendon = CHAIN.replace("<equality>%s</equality>", (
        '<tendon><fixed name="t"><joint joint="hk" coef="1"/></fixed></tendon>'
        '<equality><tendon tendon1="t"/></equality>'))
    with pytest.raises(ModelError, match="mjEQ_TENDON is not supported"):
        load_mjcf(tendon)
    site_act = CHAIN.replace('<motor joint="h3"/>', '<motor site="tip" gear="1 0 0 0 0 0"/>') % ""
    with pytest.raises(ModelError, match="transmission other than a joint"):
        load_mjcf(site_act)
    with pytest.raises(ModelError, match="task_site: unknown site 'nope'"):
        load_mjcf(CHAIN % "", task_site="nope")
    with pytest.raises(ModelError, match="does not exist"):
        load_mjcf(DATA / "missing.xml")
    with pytest.raises(ModelError, match="MuJoCo cannot compile"):
        load_mjcf("<mujoco><worldbody><body><joint type='nope'/></body></worldbody></mujoco>")
