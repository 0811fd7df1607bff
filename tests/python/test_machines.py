"""The machines of the registry from Python, each against an independent computation: finite
differences of IK (J), of J (J_dot), of the potential energy (the prototype's gravity terms) and
of the trajectory (its velocity), the kinetic energy's quadratic form (M), the regressor (Y theta
against M_x a + C_x v + G_x), and the round trips of IK / FK and of inverse / forward dynamics."""

import numpy as np
import pytest

import pkmlab
from conftest import CONFIGS

TYPES = [t["name"] for t in pkmlab.machine_types()]


def poses(m, n=6, seed=3):
    """Points of the machine's own trajectory with small offsets, and velocities."""
    rng = np.random.default_rng(seed)
    traj = m.trajectory(np.linspace(0.0, m.trajectory(0.0)["duration"], n))
    for p in traj["p"]:
        yield p + rng.uniform(-0.004, 0.004, 3), rng.uniform(-0.3, 0.3, 3)


def central(f, x, h):
    cols = []
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        cols.append((np.asarray(f(x + e)) - np.asarray(f(x - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def test_registry_has_the_paper_machine_and_the_delta():
    assert {"prc3", "delta"} <= set(TYPES)
    for t in TYPES:
        m = pkmlab.Machine(t)
        assert m.type == t and len(m.joints) == 3 and m.home.shape == (3,)


@pytest.mark.parametrize("t", TYPES)
def test_fk_inverts_ik(t):
    m = pkmlab.Machine(t)
    for p, _ in poses(m):
        assert np.allclose(m.fk(m.ik(p)), p, atol=1e-11, rtol=0)


@pytest.mark.parametrize("t", TYPES)
def test_jacobian_is_the_derivative_of_ik(t):
    m = pkmlab.Machine(t)
    for p, _ in poses(m):
        fd = central(m.ik, p, 1e-6)
        J = m.jacobian(p)
        assert np.allclose(J, fd, rtol=1e-6, atol=1e-7 * np.abs(J).max())
        k = m.kinematics(p)
        assert np.allclose(k["J"] @ k["J_inv"], np.eye(3), atol=1e-10)


@pytest.mark.parametrize("t", TYPES)
def test_jdot_is_the_time_derivative_of_j(t):
    m = pkmlab.Machine(t)
    for p, v in poses(m):
        h = 1e-6
        fd = (m.jacobian(p + h * v) - m.jacobian(p - h * v)) / (2 * h)
        assert np.allclose(m.jdot(p, v), fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max() + 1e-12)
        assert np.allclose(m.jdot_times_xdot(p, v), m.jdot(p, v) @ v, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("t", TYPES)
def test_regressor_reproduces_the_task_space_model(t):
    m = pkmlab.Machine(t)
    rng = np.random.default_rng(1)
    theta = m.theta
    assert len(m.theta_names) == theta.shape[0]
    for p, v in poses(m):
        a, w = rng.uniform(-2, 2, 3), rng.uniform(-0.3, 0.3, 3)
        M, C, G = m.task_space_dynamics(p, v)
        Y = m.regressor(p, v, a, w)
        assert Y.shape == (3, theta.shape[0])
        assert np.allclose(Y @ theta, M @ a + C @ w + G, rtol=1e-10, atol=1e-9)
        # f = J^-T (M_x a + C_x x_dot + G_x), and the forward dynamics inverts it.
        f = m.simplified_inverse_dynamics(p, v, a)
        J = m.jacobian(p)
        assert np.allclose(J.T @ f, M @ a + C @ v + G, rtol=1e-10, atol=1e-9)
        assert np.allclose(m.simplified_forward_dynamics(p, v, f), a, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("t", TYPES)
def test_prototype_mass_matrix_and_gravity_from_its_energies(t):
    m = pkmlab.Machine(t)
    for p, v in poses(m):
        M, _ = m.prototype_dynamics(p, v)
        assert np.allclose(M, M.T, rtol=1e-12, atol=1e-12)
        # T(x, x_dot) = x_dot^T M x_dot / 2, computed body by body by the machine.
        assert m.kinetic_energy(p, v) == pytest.approx(0.5 * v @ M @ v, rel=1e-10)
        # h(x, 0) is the gradient of the potential energy.
        _, h0 = m.prototype_dynamics(p, np.zeros(3))
        grad = central(lambda x: np.array([m.potential_energy(x)]), p, 1e-6)[0]
        assert np.allclose(h0, grad, rtol=1e-6, atol=1e-6 * np.abs(h0).max())
        a = np.array([0.5, -1.0, 2.0])
        f = m.prototype_inverse_dynamics(p, v, a)
        assert np.allclose(m.prototype_forward_dynamics(p, v, f), a, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("t", TYPES)
def test_trajectory_velocity_is_the_derivative_of_its_position(t):
    m = pkmlab.Machine(t)
    T = m.trajectory(0.0)["duration"]
    ts = np.linspace(0.1, T - 0.1, 7)
    h = 1e-5
    fd = (m.trajectory(ts + h)["p"] - m.trajectory(ts - h)["p"]) / (2 * h)
    assert np.allclose(m.trajectory(ts)["v"], fd, rtol=1e-6, atol=1e-8)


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
