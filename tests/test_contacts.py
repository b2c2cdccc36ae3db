"""Contact models (Fig. 2): bases, frames, cones and errors."""

from __future__ import annotations

import numpy as np
import pytest

from manipulability import contacts as ct
from manipulability.errors import InputError

# (type, allowed motion labels, transmitted wrench labels) — the table of Fig. 2 as
# documented in manipulability.contacts
TABLE = [
    ("frictionless_point", ("w_t1", "w_t2", "w_n", "v_t1", "v_t2"), ("f_n",)),
    ("point_with_friction", ("w_t1", "w_t2", "w_n"), ("f_t1", "f_t2", "f_n")),
    ("soft_finger", ("w_t1", "w_t2"), ("tau_n", "f_t1", "f_t2", "f_n")),
    ("rigid", (), ("tau_t1", "tau_t2", "tau_n", "f_t1", "f_t2", "f_n")),
    ("planar_frictionless_point", ("wz", "v_t"), ("f_n",)),
    ("planar_point_with_friction", ("wz",), ("f_t", "f_n")),
    ("planar_pivot", ("wz",), ("f_t", "f_n")),
    ("planar_rigid", (), ("tau", "f_t", "f_n")),
]


@pytest.mark.parametrize(("kind", "motions", "wrenches"), TABLE)
def test_bases_are_complementary_and_labelled(kind, motions, wrenches):
    m = ct.contact_model(kind)
    assert m.motion_labels == motions
    assert m.wrench_labels == wrenches
    d = 3 if kind.startswith("planar") else 6
    assert m.dim == d
    both = np.hstack([m.motion_basis, m.wrench_basis])
    # orthonormal and complete: [Hᵀ B] is an orthogonal matrix
    np.testing.assert_allclose(both.T @ both, np.eye(d), atol=1e-15)
    # virtual work: a transmitted wrench does no work on an allowed relative motion
    rng = np.random.default_rng(3)
    w = m.wrench_basis @ rng.normal(size=m.n_wrenches)
    v = m.motion_basis @ rng.normal(size=m.n_motions)
    assert abs(w @ v) < 1e-14


def test_pivot_and_planar_friction_share_kinematics_but_not_cones():
    piv, fr = ct.planar_pivot(), ct.planar_point_with_friction(0.5)
    np.testing.assert_array_equal(piv.motion_basis, fr.motion_basis)
    assert not piv.unilateral and fr.unilateral
    assert ct.cone_margin(piv, [10.0, -1.0]) == np.inf
    # |f_t| <= mu f_n:  0.5 * 2 - |0.4| = 0.6
    assert ct.cone_margin(fr, [0.4, 2.0]) == pytest.approx(0.6)


def test_custom_contact_orthonormalises_and_complements():
    h = np.zeros((6, 2))
    h[0, 0] = 2.0  # rotation about t1, scaled
    h[0, 1], h[3, 1] = 1.0, 1.0  # a screw-like direction
    m = ct.custom(h)
    assert m.n_motions == 2 and m.n_wrenches == 4
    np.testing.assert_allclose(m.motion_basis.T @ m.motion_basis, np.eye(2), atol=1e-14)
    np.testing.assert_allclose(m.wrench_basis.T @ h, 0.0, atol=1e-14)
    # the span is that of h: projecting h onto the basis reproduces it
    p = m.motion_basis @ m.motion_basis.T
    np.testing.assert_allclose(p @ h, h, atol=1e-14)
    assert ct.contact_model("custom", motion_basis=h).n_motions == 2


def test_contact_frame_spatial_and_planar():
    r = ct.contact_frame([0.0, 0.0, 3.0], tangent=[1.0, 1.0, 5.0])
    np.testing.assert_allclose(r[:, 2], [0, 0, 1])
    np.testing.assert_allclose(r[:, 0], [1 / np.sqrt(2), 1 / np.sqrt(2), 0], atol=1e-15)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)
    # planar: columns [t, n], t = (n_y, -n_x), so t × n = +z
    r2 = ct.contact_frame([0.0, 2.0])
    np.testing.assert_allclose(r2, [[1.0, 0.0], [0.0, 1.0]])
    r3 = ct.contact_frame([-1.0, 0.0])
    np.testing.assert_allclose(r3, [[0.0, -1.0], [1.0, 0.0]])


def test_world_bases_rotate_the_contact_frame():
    # normal along world -x: the transmitted pure forces span world forces, the
    # normal force component is along -x
    m = ct.point_with_friction(0.3)
    frame = ct.contact_frame([-1.0, 0.0, 0.0])
    ht, b = ct.world_bases(m, frame)
    np.testing.assert_allclose(b[3:, 2], [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(b[:3], 0.0)
    np.testing.assert_allclose(ht[3:], 0.0)
    np.testing.assert_allclose(b.T @ ht, 0.0, atol=1e-15)


def test_cone_margin_closed_forms():
    m = ct.point_with_friction(0.5)
    # mu f_n - ||f_t|| = 0.5 * 10 - 5
    assert ct.cone_margin(m, [3.0, 4.0, 10.0]) == pytest.approx(0.0)
    np.testing.assert_allclose(ct.cone_margin(m, [[0, 0, 1.0], [0.3, 0.4, 2.0]]), [0.5, 0.5])
    sf = ct.soft_finger(0.5, torsional_mu=0.01)
    # min(0.5*2 - 0, 0.01*2 - 0.05) = -0.03
    assert ct.cone_margin(sf, [0.05, 0.0, 0.0, 2.0]) == pytest.approx(-0.03)
    assert ct.cone_margin(ct.frictionless_point(), [-2.0]) == pytest.approx(-2.0)
    assert ct.cone_margin(ct.rigid(), np.ones(6)) == np.inf


def test_linearized_cone_brackets_the_exact_cone():
    m = ct.point_with_friction(0.7)
    rng = np.random.default_rng(5)
    g_in, c_in = ct.linearized_cone(m, facets=6)
    g_out, c_out = ct.linearized_cone(m, facets=6, inscribed=False)
    for _ in range(200):
        lam = rng.normal(size=3)
        exact = float(ct.cone_margin(m, lam))
        # inscribed: the largest s with G λ >= c s is a lower bound of the exact margin
        s_in = float(np.min(g_in @ lam / c_in))
        s_out = float(np.min(g_out @ lam / c_out))
        assert s_in <= exact + 1e-12
        assert s_out >= exact - 1e-12
    # planar friction is polyhedral: exact
    pf = ct.planar_point_with_friction(0.4)
    g, c = ct.linearized_cone(pf)
    lam = np.array([0.1, 1.0])
    assert float(np.min(g @ lam / c)) == pytest.approx(float(ct.cone_margin(pf, lam)))
    assert ct.linearized_cone(ct.planar_pivot())[0].shape == (0, 2)


def test_errors_have_clear_messages():
    with pytest.raises(InputError, match=r"unknown contact type 'pointy'; expected one of: "
                                         r"frictionless_point, point_with_friction, soft_finger, "
                                         r"rigid, planar_frictionless_point"):
        ct.contact_model("pointy")
    with pytest.raises(InputError, match=r"mu must be non-negative; got -0.1"):
        ct.point_with_friction(-0.1)
    with pytest.raises(InputError, match=r"mu must be non-negative; got -1.0"):
        ct.contact_model("planar_point_with_friction", mu=-1)
    with pytest.raises(InputError, match=r"torsional_mu must be non-negative"):
        ct.soft_finger(0.5, torsional_mu=-1.0)
    with pytest.raises(InputError, match=r"normal must not have zero length; got \[0.0, 0.0, 0.0\]"):
        ct.contact_frame([0.0, 0.0, 0.0])
    with pytest.raises(InputError, match=r"takes no friction coefficient"):
        ct.contact_model("rigid", mu=0.3)
    with pytest.raises(InputError, match=r"needs a friction coefficient mu"):
        ct.cone_margin(ct.point_with_friction(), [0, 0, 1.0])
    with pytest.raises(InputError, match=r"tangent must not be parallel to the normal"):
        ct.contact_frame([0, 0, 1.0], tangent=[0, 0, 2.0])
    with pytest.raises(InputError, match=r"linearly independent"):
        ct.custom(np.ones((6, 2)))


def test_custom_basis_rank_is_decided_by_the_policy_and_reported() -> None:
    h = np.array([[1.0, 2.0], [2.0, 4.0 + 1e-12], [0.0, 0.0]])
    with pytest.raises(InputError, match=r"rank 1 \(rank of motion_basis = 1 of 2 .*margin"):
        ct.custom(h)
    # the caller's tolerance decides
    model = ct.custom(h, rtol=1e-15)
    assert model.motion_basis.shape == (3, 2) and model.wrench_basis.shape == (3, 1)
