"""Tests of manipulability.chains: serial and planar chains.

References: closed-form forward kinematics of 2R / SCARA arms, products of DH
matrices written out independently, fourth-order finite differences of the forward
kinematics (the twist from dT T^{-1}, moved to the stated point), the standard and
modified DH descriptions of one arm, and Yoshikawa's ``l1 l2 |sin q2|`` for the 2R arm.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from manipulability import spatial as sp
from manipulability.chains import PlanarChain, SerialChain, dh_transform
from manipulability.errors import InputError, ModelError

BATCHES = [(), (1,), (3, 2)]
FD_STEP = 1e-3  # fourth-order central differences: truncation ~ h^4, rounding ~ eps/h


def fd_derivative(f, q: np.ndarray, i: int, h: float = FD_STEP) -> np.ndarray:
    """Five-point stencil derivative of f along joint i."""
    e = np.zeros_like(q)
    e[..., i] = h
    return (-f(q + 2 * e) + 8 * f(q + e) - 8 * f(q - e) + f(q - 2 * e)) / (12 * h)


def fd_jacobian(pose_fn, q: np.ndarray, point: np.ndarray | None = None) -> np.ndarray:
    """Twist Jacobian [ω; v at point] (world axes) of the body whose pose is pose_fn(q),
    from finite differences: Ξ = dT T^{-1} gives ω = vee(Ξ_R) and v at the world origin
    Ξ_p; the velocity at ``point`` is v_0 + ω × point."""
    t = pose_fn(q)
    pt = t[:3, 3] if point is None else point
    cols = []
    for i in range(q.shape[-1]):
        xi = fd_derivative(pose_fn, q, i) @ np.linalg.inv(t)
        w = np.array([xi[2, 1], xi[0, 2], xi[1, 0]])
        cols.append(np.concatenate([w, xi[:3, 3] + np.cross(w, pt)]))
    return np.stack(cols, axis=-1)


def dh_product(params: np.ndarray, q: np.ndarray, types: list[str], convention: str,
               base: np.ndarray | None = None, tool: np.ndarray | None = None) -> np.ndarray:
    """Forward kinematics as the plain product of DH matrices (no PoE)."""
    t = np.eye(4) if base is None else base.copy()
    for i, row in enumerate(params):
        if convention == "standard":
            d, th, a, al = row
        else:
            al, a, th, d = row
        if types[i] == "revolute":
            th = th + q[i]
        else:
            d = d + q[i]
        t = t @ dh_transform(d, th, a, al, convention=convention)
    return t if tool is None else t @ tool


def random_pose(rng: np.random.Generator) -> np.ndarray:
    s = rng.normal(size=6)
    return sp.exp_twist(s)


# --------------------------------------------------------------------- DH transforms


def test_dh_transform_standard_matches_written_out_matrix() -> None:
    """Spong's A_i = [[cθ, -sθ cα, sθ sα, a cθ], [sθ, cθ cα, -cθ sα, a sθ], [0, sα, cα, d]]."""
    d, th, a, al = 0.3, 0.7, -0.4, 1.1
    c, s, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    expected = np.array([[c, -s * ca, s * sa, a * c],
                         [s, c * ca, -c * sa, a * s],
                         [0, sa, ca, d],
                         [0, 0, 0, 1]])
    np.testing.assert_allclose(dh_transform(d, th, a, al), expected, atol=1e-15)


def test_dh_transform_modified_matches_written_out_matrix() -> None:
    """Craig (3.6): [[cθ, -sθ, 0, a], [sθ cα, cθ cα, -sα, -sα d], [sθ sα, cθ sα, cα, cα d]]."""
    d, th, a, al = 0.3, 0.7, -0.4, 1.1
    c, s, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    expected = np.array([[c, -s, 0, a],
                         [s * ca, c * ca, -sa, -sa * d],
                         [s * sa, c * sa, ca, ca * d],
                         [0, 0, 0, 1]])
    np.testing.assert_allclose(dh_transform(d, th, a, al, convention="modified"), expected,
                               atol=1e-15)


# --------------------------------------------------------------------- forward kinematics


def test_2r_planar_arm_closed_form_from_dh_and_screws() -> None:
    l1, l2 = 1.3, 0.7
    dh = SerialChain.from_dh([[0, 0, l1, 0], [0, 0, l2, 0]])
    screws = SerialChain.from_screws(
        [[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, -l1, 0]], sp.make_transform(None, [l1 + l2, 0, 0])
    )
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, size=(5, 2))
    x = l1 * np.cos(q[:, 0]) + l2 * np.cos(q[:, 0] + q[:, 1])
    y = l1 * np.sin(q[:, 0]) + l2 * np.sin(q[:, 0] + q[:, 1])
    for chain in (dh, screws):
        t = chain.forward(q)
        np.testing.assert_allclose(t[:, 0, 3], x, atol=1e-14)
        np.testing.assert_allclose(t[:, 1, 3], y, atol=1e-14)
        np.testing.assert_allclose(t[:, :3, :3], sp.rotation_about([0, 0, 1.0], q.sum(axis=1)),
                                   atol=1e-14)


def test_scara_rrp_closed_form() -> None:
    """SCARA: two vertical revolute axes, a vertical prismatic joint pointing down."""
    l1, l2, h = 0.5, 0.4, 0.8
    chain = SerialChain.from_screws(
        [[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, -l1, 0], [0, 0, 0, 0, 0, -1]],
        sp.make_transform(None, [l1 + l2, 0, h]),
    )
    assert chain.joint_types == ("revolute", "revolute", "prismatic")
    q = np.array([0.4, -1.1, 0.25])
    p = chain.forward(q)[:3, 3]
    np.testing.assert_allclose(
        p, [l1 * np.cos(0.4) + l2 * np.cos(0.4 - 1.1), l1 * np.sin(0.4) + l2 * np.sin(0.4 - 1.1),
            h - 0.25], atol=1e-15)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_from_dh_forward_equals_product_of_dh_matrices(convention: str) -> None:
    rng = np.random.default_rng(1)
    n = 6
    params = rng.normal(size=(n, 4))
    types = ["revolute", "prismatic", "revolute", "revolute", "prismatic", "revolute"]
    base, tool = random_pose(rng), random_pose(rng)
    chain = SerialChain.from_dh(params, convention=convention, joint_types=types, base=base,
                                tool=tool)
    q = rng.normal(size=(4, n))
    got = chain.forward(q)
    frames = chain.link_transforms(q)
    for k in range(q.shape[0]):
        np.testing.assert_allclose(got[k], dh_product(params, q[k], types, convention, base, tool),
                                   atol=1e-13)
        np.testing.assert_allclose(frames[k, 0], base, atol=1e-15)
        for i in range(1, n):
            np.testing.assert_allclose(
                frames[k, i], dh_product(params[:i], q[k, :i], types[:i], convention, base),
                atol=1e-13)
    np.testing.assert_allclose(frames[:, -1], got, atol=1e-15)


def puma_like_standard() -> np.ndarray:
    """A PUMA-560-like arm, standard DH rows (d, theta_offset, a, alpha)."""
    return np.array([
        [0.6718, 0.0, 0.0, np.pi / 2],
        [0.0, 0.1, 0.4318, 0.0],
        [0.15005, -0.2, 0.0203, -np.pi / 2],
        [0.4318, 0.0, 0.0, np.pi / 2],
        [0.0, 0.3, 0.0, -np.pi / 2],
        [0.0563, 0.0, 0.0, 0.0],
    ])


def standard_to_modified(std: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rewrite standard rows as modified rows (alpha_{i-1}, a_{i-1}, theta, d) plus a tool.

    Π Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i) regroups as Π [Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)]
    · Tx(a_n) Rx(α_n) with α_0 = a_0 = 0 (Tx and Rx commute)."""
    n = std.shape[0]
    mod = np.zeros((n, 4))
    for i in range(n):
        mod[i, 0] = std[i - 1, 3] if i else 0.0
        mod[i, 1] = std[i - 1, 2] if i else 0.0
        mod[i, 2] = std[i, 1]
        mod[i, 3] = std[i, 0]
    tool = dh_transform(0.0, 0.0, std[-1, 2], std[-1, 3])
    return mod, tool


@pytest.mark.parametrize("types", [None, ["revolute", "revolute", "prismatic", "revolute",
                                           "prismatic", "revolute"]])
def test_standard_and_modified_dh_of_the_same_arm_agree(types: list[str] | None) -> None:
    std = puma_like_standard()
    mod, tool = standard_to_modified(std)
    a = SerialChain.from_dh(std, convention="standard", joint_types=types)
    b = SerialChain.from_dh(mod, convention="modified", joint_types=types, tool=tool)
    rng = np.random.default_rng(2)
    q = rng.uniform(-np.pi, np.pi, size=(7, 6))
    np.testing.assert_allclose(a.forward(q), b.forward(q), atol=1e-13)
    np.testing.assert_allclose(a.jacobian(q), b.jacobian(q), atol=1e-13)
    np.testing.assert_allclose(a.jacobian(q, frame="tip"), b.jacobian(q, frame="tip"), atol=1e-13)
    np.testing.assert_allclose(a.screws, b.screws, atol=1e-14)


# --------------------------------------------------------------------- Jacobians vs FD


def random_chain(rng: np.random.Generator, kind: str) -> SerialChain:
    types = ["revolute", "prismatic", "revolute", "revolute", "prismatic", "revolute", "revolute"]
    if kind in ("standard", "modified"):
        return SerialChain.from_dh(rng.normal(size=(7, 4)), convention=kind, joint_types=types,
                                   base=random_pose(rng), tool=random_pose(rng))
    screws = np.zeros((7, 6))
    for i, t in enumerate(types):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        if t == "revolute":
            screws[i] = np.concatenate([u, np.cross(rng.normal(size=3), u)])
        else:
            screws[i, 3:] = u
    return SerialChain.from_screws(screws, random_pose(rng),
                                   link_homes=np.stack([random_pose(rng) for _ in range(6)]))


@pytest.mark.parametrize("kind", ["standard", "modified", "screws"])
def test_tip_jacobian_matches_finite_differences(kind: str) -> None:
    rng = np.random.default_rng(3)
    chain = random_chain(rng, kind)
    for _ in range(3):
        q = rng.uniform(-2, 2, size=chain.n)
        expected = fd_jacobian(chain.forward, q)
        np.testing.assert_allclose(chain.jacobian(q), expected, atol=1e-10)
        point = rng.normal(size=3)
        np.testing.assert_allclose(chain.jacobian(q, point=point), fd_jacobian(chain.forward, q,
                                                                                point),
                                   atol=1e-10)
        rt = chain.forward(q)[:3, :3].T
        local = chain.jacobian(q, frame="tip")
        np.testing.assert_allclose(local[:3], rt @ expected[:3], atol=1e-10)
        np.testing.assert_allclose(local[3:], rt @ expected[3:], atol=1e-10)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), kind=st.sampled_from(["standard", "modified", "screws"]),
       n=st.integers(1, 8))
def test_jacobian_matches_finite_differences_on_random_chains(seed: int, kind: str,
                                                              n: int) -> None:
    rng = np.random.default_rng(seed)
    types = [str(t) for t in rng.choice(["revolute", "prismatic"], size=n)]
    if kind == "screws":
        screws = np.zeros((n, 6))
        for i, t in enumerate(types):
            u = rng.normal(size=3)
            u /= np.linalg.norm(u)
            screws[i] = (np.concatenate([u, np.cross(rng.normal(size=3), u)])
                         if t == "revolute" else np.concatenate([np.zeros(3), u]))
        chain = SerialChain.from_screws(screws, random_pose(rng))
    else:
        chain = SerialChain.from_dh(rng.normal(size=(n, 4)), convention=kind,  # type: ignore[arg-type]
                                    joint_types=types, base=random_pose(rng))
    q = rng.uniform(-3, 3, size=n)
    point = rng.normal(size=3)
    np.testing.assert_allclose(chain.jacobian(q, point=point),
                               fd_jacobian(chain.forward, q, point), atol=1e-9)


@pytest.mark.parametrize("kind", ["standard", "screws"])
def test_link_jacobians_match_finite_differences(kind: str) -> None:
    rng = np.random.default_rng(4)
    chain = random_chain(rng, kind)
    q = rng.uniform(-2, 2, size=chain.n)
    for link in range(chain.n + 1):
        expected = fd_jacobian(lambda qq, i=link: chain.link_transforms(qq)[i], q)
        got = chain.link_jacobian(q, link)
        np.testing.assert_allclose(got, expected, atol=1e-10)
        np.testing.assert_array_equal(got[:, link:], 0.0)
    np.testing.assert_array_equal(chain.link_jacobian(q, "tip"), chain.jacobian(q))
    np.testing.assert_array_equal(chain.link_jacobian(q, 0), 0.0)


def test_space_jacobian_is_the_jacobian_at_the_world_origin() -> None:
    rng = np.random.default_rng(5)
    chain = random_chain(rng, "modified")
    q = rng.normal(size=(2, chain.n))
    np.testing.assert_allclose(chain.space_jacobian(q), chain.jacobian(q, point=np.zeros(3)),
                               atol=1e-14)
    # at q = 0 its columns are the screws
    np.testing.assert_allclose(chain.space_jacobian(np.zeros(chain.n)), chain.screws.T,
                               atol=1e-14)


@pytest.mark.parametrize("batch", BATCHES)
def test_batched_calls_equal_loops(batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(6)
    chain = random_chain(rng, "standard")
    q = rng.normal(size=(*batch, chain.n))
    pts = rng.normal(size=(*batch, 3))
    t, j, jp = chain.forward(q), chain.jacobian(q), chain.jacobian(q, point=pts, frame="tip")
    lk = chain.link_transforms(q)
    assert t.shape == (*batch, 4, 4)
    assert j.shape == (*batch, 6, chain.n)
    assert lk.shape == (*batch, chain.n + 1, 4, 4)
    for idx in np.ndindex(*batch):
        np.testing.assert_allclose(t[idx], chain.forward(q[idx]), atol=1e-15)
        np.testing.assert_allclose(j[idx], chain.jacobian(q[idx]), atol=1e-15)
        np.testing.assert_allclose(jp[idx], chain.jacobian(q[idx], point=pts[idx], frame="tip"),
                                   atol=1e-15)
    # one point for a whole batch broadcasts
    one = chain.jacobian(q, point=pts.reshape(-1, 3)[0] if pts.size else np.zeros(3))
    assert one.shape == (*batch, 6, chain.n)


# --------------------------------------------------------------------- validation, immutability


def test_chain_is_immutable() -> None:
    chain = SerialChain.from_dh(puma_like_standard())
    with pytest.raises(ValueError, match="read-only"):
        chain.screws[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        chain.link_homes[0, 0, 0] = 2.0
    with pytest.raises(AttributeError):
        chain.screws = np.zeros((6, 6))  # type: ignore[misc]
    assert chain.n == 6
    assert chain.link_names[0] == "base"
    assert chain.link_names[-1] == "tip"


def test_q_validation_messages() -> None:
    chain = SerialChain.from_dh(puma_like_standard())
    with pytest.raises(InputError, match=r"q must have shape \(\*batch, 6\).*got shape \(5,\)"):
        chain.forward(np.zeros(5))
    with pytest.raises(InputError, match=r"q must have shape \(\*batch, 6\).*got shape \(\)"):
        chain.jacobian(0.0)
    q = np.zeros(6)
    q[2] = np.nan
    with pytest.raises(InputError, match="finite"):
        chain.link_transforms(q)
    with pytest.raises(InputError, match="unknown frame 'base'"):
        chain.jacobian(np.zeros(6), frame="base")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="point must have shape"):
        chain.jacobian(np.zeros(6), point=np.zeros(2))
    with pytest.raises(InputError, match=r"link index must be in 0\.\.6"):
        chain.link_jacobian(np.zeros(6), 7)
    with pytest.raises(InputError, match="unknown link 'hand'; expected one of: base"):
        chain.link_jacobian(np.zeros(6), "hand")


def test_dh_validation_messages() -> None:
    with pytest.raises(InputError, match=r"unknown DH convention 'craig'.*standard, modified"):
        SerialChain.from_dh(np.zeros((2, 4)), convention="craig")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"columns \(d, theta_offset, a, alpha\)"):
        SerialChain.from_dh(np.zeros((2, 3)))
    with pytest.raises(InputError, match=r"columns \(alpha_prev, a_prev, theta_offset, d\)"):
        SerialChain.from_dh(np.zeros((2, 5)), convention="modified")
    with pytest.raises(InputError, match=r"unknown joint type 'spherical' for joint 1.*revolute"):
        SerialChain.from_dh(np.zeros((2, 4)), joint_types=["revolute", "spherical"])
    with pytest.raises(InputError, match="one type per joint"):
        SerialChain.from_dh(np.zeros((2, 4)), joint_types=["revolute"])
    with pytest.raises(InputError, match="single string"):
        SerialChain.from_dh(np.zeros((2, 4)), joint_types="revolute")
    with pytest.raises(InputError, match="orthonormal"):
        SerialChain.from_dh(np.zeros((2, 4)), base=np.diag([2.0, 2.0, 2.0, 1.0]))


def test_screw_validation_messages() -> None:
    home = np.eye(4)
    with pytest.raises(ModelError, match=r"revolute joint 0 needs a unit angular part.*\|ω\| = 2"):
        SerialChain.from_screws([[0, 0, 2, 0, 0, 0]], home)
    with pytest.raises(ModelError, match="prismatic joint 0 needs ω = 0 and a unit direction"):
        SerialChain.from_screws([[0, 0, 0, 0, 0, 3]], home)
    with pytest.raises(ModelError, match="zero pitch"):
        SerialChain.from_screws([[0, 0, 1, 0, 0, 0.5]], home)
    with pytest.raises(ModelError, match=r"shape \(n, 6\)"):
        SerialChain.from_screws(np.zeros((2, 5)), home)
    with pytest.raises(ModelError, match="at least one joint"):
        SerialChain.from_screws(np.zeros((0, 6)), home)
    with pytest.raises(InputError, match="det R = \\+1"):
        SerialChain.from_screws([[0, 0, 1, 0, 0, 0]], np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(ModelError, match=r"link_homes must have shape \(1, 4, 4\)"):
        SerialChain.from_screws([[0, 0, 1, 0, 0, 0]] * 2, home, link_homes=np.eye(4))
    with pytest.raises(InputError, match="names must give 2 names"):
        SerialChain.from_screws([[0, 0, 1, 0, 0, 0]] * 2, home, names=["a"])


# --------------------------------------------------------------------- planar chains


def test_planar_2r_yoshikawa_measure() -> None:
    """Yoshikawa (1985): sqrt(det(J J^T)) of the 2R arm's translational Jacobian is
    l1 l2 |sin q2|, whatever q1."""
    l1, l2 = 0.9, 0.6
    arm = PlanarChain([l1, l2])
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, size=(50, 2))
    jv = arm.jacobian(q)[:, 1:, :]
    measure = np.sqrt(np.linalg.det(jv @ np.swapaxes(jv, -1, -2)))
    np.testing.assert_allclose(measure, l1 * l2 * np.abs(np.sin(q[:, 1])), atol=1e-14)
    np.testing.assert_allclose(np.prod(np.linalg.svd(jv, compute_uv=False), axis=-1),
                               l1 * l2 * np.abs(np.sin(q[:, 1])), atol=1e-14)
    # at the singular configurations (arm stretched or folded) the measure vanishes
    sing = arm.jacobian(np.array([[0.3, 0.0], [-1.2, np.pi]]))[:, 1:, :]
    np.testing.assert_allclose(np.linalg.svd(sing, compute_uv=False)[:, 1], 0.0, atol=1e-15)


def test_planar_forward_and_joint_positions_closed_form() -> None:
    arm = PlanarChain([1.0, 0.5, 0.25], base=(0.2, -0.1), base_angle=0.3,
                      joint_types=["revolute", "prismatic", "revolute"])
    q = np.array([0.4, 0.2, -0.9])
    phi1, phi3 = 0.3 + 0.4, 0.3 + 0.4 - 0.9
    p1 = np.array([0.2, -0.1])
    p2 = p1 + 1.0 * np.array([np.cos(phi1), np.sin(phi1)])
    p3 = p2 + (0.5 + 0.2) * np.array([np.cos(phi1), np.sin(phi1)])
    tip = p3 + 0.25 * np.array([np.cos(phi3), np.sin(phi3)])
    np.testing.assert_allclose(arm.joint_positions(q), np.stack([p1, p2, p3, tip]), atol=1e-15)
    np.testing.assert_allclose(arm.forward(q), [*tip, phi3], atol=1e-15)


@pytest.mark.parametrize("batch", BATCHES)
def test_planar_jacobian_matches_finite_differences(batch: tuple[int, ...]) -> None:
    arm = PlanarChain([1.0, 0.7, 0.4, 0.3], base=(0.5, 0.1), base_angle=-0.2,
                      joint_types=["revolute", "prismatic", "revolute", "revolute"])
    rng = np.random.default_rng(8)
    q = rng.uniform(-2, 2, size=(*batch, 4))
    point = rng.normal(size=(*batch, 2))
    jac = arm.jacobian(q)
    jac_p = arm.jacobian(q, point=point)
    assert jac.shape == (*batch, 3, 4)
    fwd = arm.forward(q)
    for i in range(4):
        d = fd_derivative(arm.forward, q, i)
        omega = d[..., 2]
        v_tip = d[..., :2]
        np.testing.assert_allclose(jac[..., 0, i], omega, atol=1e-10)
        np.testing.assert_allclose(jac[..., 1:, i], v_tip, atol=1e-10)
        # velocity of the body point at `point`: v_tip + ω ẑ × (point - tip)
        r = point - fwd[..., :2]
        v_pt = v_tip + omega[..., None] * np.stack([-r[..., 1], r[..., 0]], axis=-1)
        np.testing.assert_allclose(jac_p[..., 1:, i], v_pt, atol=1e-10)


def test_planar_link_jacobians_match_finite_differences() -> None:
    """Body i's point at the end of link i is joint_positions[i]; its velocity from FD."""
    arm = PlanarChain([1.0, 0.7, 0.4], joint_types=["revolute", "prismatic", "revolute"])
    q = np.array([0.3, 0.2, -0.8])
    for link in range(arm.n + 1):
        jac = arm.link_jacobian(q, link)
        for i in range(arm.n):
            v = fd_derivative(lambda qq, k=link: arm.joint_positions(qq)[k], q, i)
            np.testing.assert_allclose(jac[1:, i], v, atol=1e-10)
        np.testing.assert_array_equal(jac[0], [1.0 if (j < link and j != 1) else 0.0
                                               for j in range(3)])
    np.testing.assert_array_equal(arm.link_jacobian(q, 3), arm.jacobian(q))
    with pytest.raises(InputError, match=r"link index must be in 0\.\.3"):
        arm.link_jacobian(q, 4)


def test_planar_chain_equals_spatial_chain_in_the_plane() -> None:
    """The planar twist [ω, vx, vy] is rows (ω_z, v_x, v_y) of the spatial one."""
    lengths = [0.8, 0.6, 0.3]
    planar = PlanarChain(lengths, base_angle=0.4)
    spatial = SerialChain.from_dh([[0, 0.4, lengths[0], 0], [0, 0, lengths[1], 0],
                                   [0, 0, lengths[2], 0]])
    q = np.random.default_rng(9).normal(size=(6, 3))
    pt = np.random.default_rng(10).normal(size=(6, 2))
    jp = planar.jacobian(q, point=pt)
    js = spatial.jacobian(q, point=np.concatenate([pt, np.zeros((6, 1))], axis=-1))
    np.testing.assert_allclose(jp, js[:, [2, 3, 4], :], atol=1e-14)
    np.testing.assert_allclose(js[:, [0, 1, 5], :], 0.0, atol=1e-15)


def test_planar_validation() -> None:
    with pytest.raises(InputError, match="one length per link"):
        PlanarChain([])
    with pytest.raises(InputError, match="one length per link"):
        PlanarChain([[1.0, 2.0]])
    with pytest.raises(InputError, match="finite"):
        PlanarChain([1.0, np.nan])
    with pytest.raises(InputError, match=r"base must have shape \(\*batch, 2\)"):
        PlanarChain([1.0], base=(0, 0, 0))
    with pytest.raises(InputError, match="unknown joint type 'ball'"):
        PlanarChain([1.0], joint_types=["ball"])
    arm = PlanarChain([1.0, 1.0])
    with pytest.raises(InputError, match=r"q must have shape \(\*batch, 2\)"):
        arm.forward([0.0, 0.0, 0.0])
    with pytest.raises(InputError, match=r"point must have shape \(\*batch, 2\)"):
        arm.jacobian([0.0, 0.0], point=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="read-only"):
        arm.lengths[0] = 3.0
