"""The machines of the registry from Python, each against an independent computation: finite
differences of IK (J), of J and of IK's second difference (J_dot), of the potential energy (the
prototype's gravity terms) and of the trajectory (its velocity and acceleration), the kinetic
energy's quadratic form (M), the regressor (Y theta against M_x a + C_x v + G_x), and the round
trips of IK / FK and of inverse / forward dynamics.

Every test runs on every registered machine unchanged, in the machine's own sizes (a pose of
m.npose numbers, velocities and forces of m.nv, joints m.nq) and, like the C++ generic tests
(tests/support/numdiff.hpp), with the derivatives by the pose taken on the task space's group:
along an nv-vector e, d/dx f = (f(step(p, h e)) - f(step(p, -h e))) / 2h, and a path's velocity
difference(p(t + h), p(t - h)) / 2h. For R^3 step and difference are p + dx and to - from, the
very operations of the earlier R^3-only tests."""

import numpy as np
import pytest

import pkmlab
from conftest import CONFIGS

TYPES = [t["name"] for t in pkmlab.machine_types()]
ORIENTED = [t for t in TYPES if pkmlab.Machine(t).has_orientation]


def poses(m, n=6, seed=3):
    """Points of the machine's own trajectory moved by small random steps on the group, and
    velocities (nv numbers: for a platform with orientation, m/s and rad/s alike)."""
    rng = np.random.default_rng(seed)
    traj = m.trajectory(np.linspace(0.0, m.trajectory(0.0)["duration"], n))
    for p in traj["p"]:
        yield m.step(p, rng.uniform(-0.004, 0.004, m.nv)), rng.uniform(-0.3, 0.3, m.nv)


def unit(n, k, h):
    e = np.zeros(n)
    e[k] = h
    return e


def group_jacobian(m, f, p, h):
    """Column k = (f(step(p, h e_k)) - f(step(p, -h e_k))) / 2h: the derivative of f by the pose
    in the twist's coordinates (for f = IK, J = dq/dx)."""
    cols = []
    for k in range(m.nv):
        e = unit(m.nv, k, h)
        cols.append((np.asarray(f(m.step(p, e))) - np.asarray(f(m.step(p, -e)))) / (2 * h))
    return np.stack(cols, axis=-1)


def group_gradient(m, f, p, h):
    """The gradient of a scalar f of the pose, in the twist's (wrench's) coordinates."""
    return group_jacobian(m, lambda x: np.array([f(x)]), p, h)[0]


def test_registry_has_the_paper_machine_and_the_delta():
    assert {"prc3", "delta"} <= set(TYPES)
    for t in TYPES:
        m = pkmlab.Machine(t)
        assert m.type == t and len(m.joints) == m.nq and m.home.shape == (m.npose,)
        assert len(m.task_coordinates) == m.nv
        assert m.npose == (7 if m.has_orientation else m.nv)
    for t in ("prc3", "delta"):
        m = pkmlab.Machine(t)
        assert (m.nv, m.npose, m.nq, m.has_orientation) == (3, 3, 3, False)
        assert [c["name"] for c in m.task_coordinates] == ["x", "y", "z"]


@pytest.mark.parametrize("t", TYPES)
def test_fk_inverts_ik(t):
    m = pkmlab.Machine(t)
    for p, _ in poses(m):
        assert np.abs(m.difference(m.fk(m.ik(p)), p)).max() <= 1e-11
        near = m.step(p, np.full(m.nv, 0.002))
        assert np.abs(m.difference(m.fk(m.ik(p), guess=near), p)).max() <= 1e-11


@pytest.mark.parametrize("t", TYPES)
def test_jacobian_is_the_derivative_of_ik(t):
    m = pkmlab.Machine(t)
    for p, _ in poses(m):
        fd = group_jacobian(m, m.ik, p, 1e-6)
        J = m.jacobian(p)
        assert J.shape == (m.nq, m.nv)
        assert np.allclose(J, fd, rtol=1e-6, atol=1e-7 * np.abs(J).max())
        k = m.kinematics(p)
        assert np.allclose(k["J"] @ k["J_inv"], np.eye(m.nq), atol=1e-10)
        assert np.allclose(k["J_inv"] @ k["J"], np.eye(m.nv), atol=1e-10)


@pytest.mark.parametrize("t", TYPES)
def test_jdot_is_the_time_derivative_of_j(t):
    """Along step(p, t v), whose world twist is v throughout (x_ddot = 0): J_dot is the rate of J,
    and J_dot x_dot = q_ddot, the second difference of IK."""
    m = pkmlab.Machine(t)
    for p, v in poses(m):
        h = 1e-6
        fd = (m.jacobian(m.step(p, h * v)) - m.jacobian(m.step(p, -h * v))) / (2 * h)
        assert np.allclose(m.jdot(p, v), fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max() + 1e-12)
        assert np.allclose(m.jdot_times_xdot(p, v), m.jdot(p, v) @ v, rtol=1e-10, atol=1e-12)
        h = 1e-3
        q2 = (m.ik(m.step(p, h * v)) - 2 * m.ik(p) + m.ik(m.step(p, -h * v))) / h**2
        exact = m.jdot_times_xdot(p, v)
        # Relative to the exact value, or to 1e-3 where it vanishes (its round-off ~1e-10).
        assert np.linalg.norm(q2 - exact) <= 1e-5 * max(np.linalg.norm(exact), 1e-3)


@pytest.mark.parametrize("t", TYPES)
def test_regressor_reproduces_the_task_space_model(t):
    m = pkmlab.Machine(t)
    rng = np.random.default_rng(1)
    theta = m.theta
    assert len(m.theta_names) == theta.shape[0]
    for p, v in poses(m):
        a, w = rng.uniform(-2, 2, m.nv), rng.uniform(-0.3, 0.3, m.nv)
        M, C, G = m.task_space_dynamics(p, v)
        assert M.shape == C.shape == (m.nv, m.nv) and G.shape == (m.nv,)
        Y = m.regressor(p, v, a, w)
        assert Y.shape == (m.nv, theta.shape[0])
        assert np.allclose(Y @ theta, M @ a + C @ w + G, rtol=1e-10, atol=1e-9)
        # f = J^-T (M_x a + C_x x_dot + G_x), and the forward dynamics inverts it.
        f = m.simplified_inverse_dynamics(p, v, a)
        assert f.shape == (m.nq,)
        J = m.jacobian(p)
        assert np.allclose(J.T @ f, M @ a + C @ v + G, rtol=1e-10, atol=1e-9)
        assert np.allclose(m.simplified_forward_dynamics(p, v, f), a, rtol=1e-9, atol=1e-9)
        # One mass-distribution factor per leg, all the model's own w: the model itself.
        assert m.per_leg_inverse_dynamics(p, v, a, np.full(m.nq, 0.5)).shape == (m.nq,)


@pytest.mark.parametrize("t", TYPES)
def test_prototype_mass_matrix_and_gravity_from_its_energies(t):
    m = pkmlab.Machine(t)
    for p, v in poses(m):
        M, h = m.prototype_dynamics(p, v)
        assert M.shape == (m.nv, m.nv) and h.shape == (m.nv,)
        assert np.allclose(M, M.T, rtol=1e-12, atol=1e-12)
        # T(x, x_dot) = x_dot^T M x_dot / 2, computed body by body by the machine.
        assert m.kinetic_energy(p, v) == pytest.approx(0.5 * v @ M @ v, rel=1e-10)
        # h(x, 0) is the gradient of the potential energy along the group (the static load in
        # the twist's wrench coordinates).
        _, h0 = m.prototype_dynamics(p, np.zeros(m.nv))
        grad = group_gradient(m, m.potential_energy, p, 1e-6)
        assert np.allclose(h0, grad, rtol=1e-6, atol=1e-6 * np.abs(h0).max())
        # At rest the joint forces hold the weights: J^T f = grad V.
        f0 = m.prototype_inverse_dynamics(p, np.zeros(m.nv), np.zeros(m.nv))
        assert np.allclose(m.jacobian(p).T @ f0, grad, rtol=1e-6, atol=1e-6 * np.abs(h0).max())
        a = np.array([0.5, -1.0, 2.0, 0.3, -0.2, 0.1])[: m.nv]
        f = m.prototype_inverse_dynamics(p, v, a)
        assert np.allclose(m.prototype_forward_dynamics(p, v, f), a, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("t", TYPES)
def test_trajectory_velocity_is_the_derivative_of_its_position(t):
    m = pkmlab.Machine(t)
    T = m.trajectory(0.0)["duration"]
    ts = np.linspace(0.1, T - 0.1, 7)
    h = 1e-5
    now, ahead, behind = m.trajectory(ts), m.trajectory(ts + h), m.trajectory(ts - h)
    assert now["p"].shape == (len(ts), m.npose)
    assert now["v"].shape == now["a"].shape == (len(ts), m.nv)
    fd = np.array([m.difference(a, b) for a, b in zip(ahead["p"], behind["p"])]) / (2 * h)
    assert np.allclose(now["v"], fd, rtol=1e-6, atol=1e-8)
    # The acceleration is the rate of the (world) twist.
    fd = (ahead["v"] - behind["v"]) / (2 * h)
    assert np.allclose(now["a"], fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("t", TYPES)
def test_step_and_difference_are_inverse(t):
    m = pkmlab.Machine(t)
    rng = np.random.default_rng(5)
    for p, _ in poses(m):
        dx = rng.uniform(-0.5, 0.5, m.nv)
        q = m.step(p, dx)
        assert q.shape == (m.npose,)
        assert np.allclose(m.difference(q, p), dx, rtol=0, atol=1e-12)
        assert np.abs(m.difference(m.step(p, m.difference(q, p)), q)).max() <= 1e-12
        assert np.array_equal(m.difference(p, p), np.zeros(m.nv))
        assert np.allclose(m.pose_from_file(m.pose_to_file(p)), p, rtol=0, atol=1e-12)
    if not m.has_orientation:  # R^n: the vector operations themselves
        p, dx = m.home, np.array([0.01, -0.02, 0.03])
        assert np.array_equal(m.step(p, dx), p + dx)
        assert np.array_equal(m.difference(p + dx, p), (p + dx) - p)
        assert np.array_equal(m.pose_from_file(p), p) and np.array_equal(m.pose_to_file(p), p)


def test_hexapod_pose_helpers_against_a_closed_form():
    """pose_from_file((0, 0, 0.39, 0, 0, yaw)) turns the platform by yaw about z: its joint
    P_1 = r_p (cos 40 deg, sin 40 deg, 0) moves to O + r_p (cos(40 deg + yaw), sin(...), 0), leg 1
    from B_1 = r_b (cos 20 deg, sin 20 deg, 0) is as long as the distance, and a step of -yaw about
    z brings the platform home. (At yaw = 90 deg the platform is singular, |det J_x| = 0: IK
    answers there, the kinematic state, and so the drawing, does not.)"""
    m = pkmlab.Machine("hexapod")
    r_b, r_p = m.parameters["machine.r_b"], m.parameters["machine.r_p"]
    B1 = r_b * np.array([np.cos(np.radians(20.0)), np.sin(np.radians(20.0)), 0.0])
    for yaw in (90.0, 30.0):
        p = m.pose_from_file([0.0, 0.0, 0.39, 0.0, 0.0, yaw])
        c, s = np.cos(np.radians(yaw / 2)), np.sin(np.radians(yaw / 2))
        assert np.allclose(p, [0.0, 0.0, 0.39, c, 0.0, 0.0, s], rtol=0, atol=1e-15)
        assert np.allclose(m.pose_to_file(p), [0.0, 0.0, 0.39, 0.0, 0.0, yaw], rtol=0, atol=1e-12)
        a = np.radians(40.0 + yaw)
        P1 = np.array([0.0, 0.0, 0.39]) + r_p * np.array([np.cos(a), np.sin(a), 0.0])
        assert m.ik(p)[0] == pytest.approx(np.linalg.norm(P1 - B1), rel=1e-14)
        if yaw != 90.0:
            assert np.allclose(m.drawing(p)["joints"][1], P1, rtol=0, atol=1e-15)
        rz = np.radians(yaw)
        assert np.allclose(m.difference(p, m.home), [0, 0, 0, 0, 0, rz], rtol=0, atol=1e-15)
        assert np.allclose(m.step(p, [0, 0, 0, 0, 0, -rz]), m.home, rtol=0, atol=1e-15)
    with pytest.raises(pkmlab.KinematicsError, match="singular"):
        m.drawing(m.pose_from_file([0.0, 0.0, 0.39, 0.0, 0.0, 90.0]))
    # Roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll), here about x alone.
    tilted = m.pose_from_file([0.01, -0.02, 0.40, 10.0, 0.0, 0.0])
    c, s = np.cos(np.radians(5.0)), np.sin(np.radians(5.0))
    assert np.allclose(tilted, [0.01, -0.02, 0.40, c, s, 0.0, 0.0], rtol=0, atol=1e-15)


@pytest.mark.parametrize("t", ORIENTED)
def test_a_pose_with_orientation_takes_a_unit_quaternion(t):
    m = pkmlab.Machine(t)
    home = m.home
    # The quaternion normalised on the way in.
    scaled = np.concatenate([home[:3], 3.0 * home[3:]])
    assert np.array_equal(m.ik(scaled), m.ik(home))
    assert np.allclose(m.kinematics(scaled)["p"], home, rtol=0, atol=1e-16)
    with pytest.raises(pkmlab.Error, match=r"p: the quaternion \(w, x, y, z\) is zero"):
        m.ik(np.concatenate([home[:3], np.zeros(4)]))
    with pytest.raises(pkmlab.Error) as e:
        m.ik(home[:3])
    assert str(e.value) == (
        "p: expected 7 numbers (a pose of this machine: x, y, z, then the unit quaternion w, x, y, z)")
    with pytest.raises(pkmlab.Error, match=r"xdot: expected 6 numbers \(a twist of this machine: x, y, z, then rx, ry, rz"):
        m.jdot(home, [0.1, 0.0, 0.0])
    with pytest.raises(pkmlab.Error, match=r"f: expected 6 numbers \(one per joint"):
        m.simplified_forward_dynamics(home, np.zeros(6), np.zeros(3))
    with pytest.raises(pkmlab.Error, match=r"coords: expected 6 numbers .*roll \(deg\)"):
        m.pose_from_file(home)


def test_parameters_as_in_a_configuration_file():
    m = pkmlab.Machine("prc3")
    assert pkmlab.Machine.from_config(CONFIGS / "paper.toml").parameters == m.parameters
    heavy = m.with_parameters({"masses.m_p": 5.0})
    assert heavy.parameters["masses.m_p"] == 5.0 and m.parameters["masses.m_p"] == 3.982
    assert pkmlab.Machine("prc3", {"masses.m_p": 5.0}).parameters == heavy.parameters
    with pytest.raises(pkmlab.Error, match="masses.nope"):
        m.with_parameters({"masses.nope": 1.0})
    with pytest.raises(pkmlab.ParameterError, match="masses.m_p"):
        m.with_parameters({"masses.m_p": -1.0})
    assert m.with_parameters({"model.ml_reading": "printed"}).parameters["model.ml_reading"] == "printed"


def test_a_payload_with_inertia_adds_its_spatial_inertia_to_the_hexapod():
    """A payload centred on O with radius of gyration k: M grows by diag(m I, m k^2 I) in the
    twist's coordinates at any pose; on a machine whose platform only translates, refused."""
    m = pkmlab.Machine("hexapod")
    kg, k = 1.5, 0.07
    loaded = m.with_payload(kg, radius_of_gyration_m=k)
    added = np.diag([kg] * 3 + [kg * k * k] * 3)
    for p, v in poses(m):
        assert np.allclose(loaded.prototype_dynamics(p, v)[0] - m.prototype_dynamics(p, v)[0],
                           added, rtol=0, atol=1e-12)
    with pytest.raises(pkmlab.ParameterError, match="radius_of_gyration"):
        pkmlab.Machine("prc3").with_payload(kg, radius_of_gyration_m=k)


@pytest.mark.parametrize("t", TYPES)
def test_drawing_has_every_part(t):
    m = pkmlab.Machine(t)
    d = m.drawing(m.home)
    assert len(d) == 6
    for name, segs in d.items():
        assert segs.size > 0, name
        assert np.isfinite(segs).all()
    assert d["joints"].shape[1] == 3


def test_unreachable_point_raises_the_kinematics_error():
    m = pkmlab.Machine("prc3")
    with pytest.raises(pkmlab.KinematicsError, match="unreachable"):
        m.jacobian([0.0, 5.0, 0.0])
    with pytest.raises(pkmlab.Error, match="three numbers"):
        m.ik([0.0, 1.0])
