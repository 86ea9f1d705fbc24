"""Physics of the AMR model, Eqs (1)-(10)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from afhsm.config import default_robot
from afhsm.engine.design import box_corners
from afhsm.physics.model import (
    coriolis_matrix,
    forward_dynamics,
    inertia_matrix,
    input_matrix,
    wheel_speeds,
)

THETAS = np.linspace(-2 * np.pi, 2 * np.pi, 73)
NOMINAL = default_robot()


def _plants():
    """Nominal, the 8 corners of the 60 % box and of an 80 % box."""
    return [NOMINAL] + box_corners(NOMINAL, 0.6) + box_corners(NOMINAL, 0.8)


def test_table2_defaults():
    p = default_robot()
    assert (p.r, p.l, p.d, p.m1, p.m2, p.I1, p.I2) == (0.05, 0.02, 0.25, 0.35, 3.1, 6.25e-4, 0.032)
    assert p.psi == 0.0


@pytest.mark.parametrize("plant", _plants())
def test_inertia_symmetric_positive_definite(plant):
    for th in THETAS:
        I = inertia_matrix(plant, th)
        np.testing.assert_allclose(I, I.T, rtol=0, atol=0)
        assert np.linalg.eigvalsh(I).min() > 0.0


def test_inertia_entries_eq3():
    p, th = NOMINAL, 0.7
    I = inertia_matrix(p, th)
    mw = p.m1 + p.I1 / p.r**2
    assert I[0, 0] == pytest.approx(4 * mw + p.m2)
    assert I[0, 2] == pytest.approx(p.m2 * (p.l * math.sin(th) + p.l * math.cos(th)))
    assert I[1, 2] == pytest.approx(p.m2 * (-p.l * math.cos(th) + p.l * math.sin(th)))
    assert I[2, 2] == pytest.approx(2 * p.m2 * p.l**2 + p.I2 + 8 * mw * p.d**2 * math.sin(math.pi / 4 - p.psi) ** 2)


@pytest.mark.parametrize("plant", _plants()[:5])
def test_TtT_is_diagonal_full_rank(plant):
    h = math.sqrt(2) * plant.d * math.sin(math.pi / 4 - plant.psi)
    for th in THETAS[::7]:
        T = input_matrix(plant, th)
        np.testing.assert_allclose(T.T @ T, np.diag([4.0, 4.0, 4 * h * h]), atol=1e-12)


def test_coriolis_is_christoffel_of_inertia():
    """C(w, w_dot) = theta_dot dI/dtheta in column 3 (Eq 4 follows from Eq 3)."""
    th, thd = 0.4, 1.3
    dI = (inertia_matrix(NOMINAL, th + 1e-6) - inertia_matrix(NOMINAL, th - 1e-6)) / 2e-6
    C = coriolis_matrix(NOMINAL, th, thd)
    np.testing.assert_allclose(C[:, 2], thd * dI[:, 2], atol=1e-8)
    np.testing.assert_allclose(C[:, :2], 0.0)


@pytest.mark.parametrize("plant", _plants()[::3])
def test_power_balance_instantaneous(plant, rng):
    """Without friction and disturbance: d/dt (1/2 w_dot' I w_dot) = w_dot' T' tau."""
    for _ in range(20):
        w = rng.uniform(-3, 3, 3)
        wd = rng.uniform(-2, 2, 3)
        tw = rng.uniform(-1, 1, 4)
        acc = forward_dynamics(plant, w, wd, tw)
        I = inertia_matrix(plant, w[2])
        Idot = (inertia_matrix(plant, w[2] + 1e-6) - inertia_matrix(plant, w[2] - 1e-6)) / 2e-6 * wd[2]
        dKE = wd @ I @ acc + 0.5 * wd @ Idot @ wd
        power = wd @ input_matrix(plant, w[2]).T @ (tw / plant.r)
        assert dKE == pytest.approx(power, rel=1e-6, abs=1e-9)


def test_power_balance_integrated():
    """RK4 on Eq (1) with constant wheel torques: Delta KE = integral of input power."""
    p = NOMINAL
    tw = np.array([0.05, -0.02, 0.03, 0.01])
    x = np.array([0.0, 0.0, 0.3, 0.2, -0.1, 0.5])

    def f(x):
        return np.concatenate([x[3:], forward_dynamics(p, x[:3], x[3:], tw)])

    def ke(x):
        return 0.5 * x[3:] @ inertia_matrix(p, x[2]) @ x[3:]

    def power(x):
        return x[3:] @ input_matrix(p, x[2]).T @ (tw / p.r)

    h, work, ke0 = 1e-3, 0.0, ke(x)
    for _ in range(2000):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        # Simpson on the power along the step (matches RK4 order)
        work += h / 6 * (power(x) + 4 * power(x + h / 2 * k2) + power(x + h * k3))
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert ke(x) - ke0 == pytest.approx(work, rel=1e-6)


def test_friction_dissipates_with_velocities(rng):
    """Friction power -w_dot' T' F f <= 0 when zeta_dot uses velocities (derived Eq 7)."""
    f = np.full(4, 0.2)
    for _ in range(200):
        w, wd = rng.uniform(-5, 5, 3), rng.uniform(-2, 2, 3)
        a_f = forward_dynamics(NOMINAL, w, wd, np.zeros(4), friction=f, smoothing_speed=0.1)
        a_0 = forward_dynamics(NOMINAL, w, wd, np.zeros(4))
        I = inertia_matrix(NOMINAL, w[2])
        assert wd @ I @ (a_f - a_0) <= 1e-12


def test_friction_eq7_printed_injects_energy(rng):
    """Eq (7) as printed (positions) makes friction do positive work somewhere: an erratum."""
    f = np.full(4, 0.2)
    injected = 0
    for _ in range(200):
        w, wd = rng.uniform(-5, 5, 3), rng.uniform(-2, 2, 3)
        a_f = forward_dynamics(NOMINAL, w, wd, np.zeros(4), friction=f, smoothing_speed=0.1, wheel_speed="eq7_printed")
        a_0 = forward_dynamics(NOMINAL, w, wd, np.zeros(4))
        injected += wd @ inertia_matrix(NOMINAL, w[2]) @ (a_f - a_0) > 1e-6
    assert injected > 20


def test_wheel_speeds_match_eq7_structure(rng):
    """zeta_dot = -1/r [[1,1,h],[1,-1,h],[-1,-1,h],[-1,1,h]] R(theta) w_dot = T w_dot / r."""
    p = NOMINAL
    h = math.sqrt(2) * p.d * math.sin(math.pi / 4 - p.psi)
    A = np.array([[1, 1, h], [1, -1, h], [-1, -1, h], [-1, 1, h]])
    for _ in range(10):
        w, wd = rng.uniform(-3, 3, 3), rng.uniform(-1, 1, 3)
        c, s = math.cos(w[2]), math.sin(w[2])
        R = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
        np.testing.assert_allclose(wheel_speeds(p, w, wd), -A @ R @ wd / p.r, atol=1e-12)
        np.testing.assert_allclose(wheel_speeds(p, w, wd, mode="eq7_printed"), -A @ R @ w / p.r, atol=1e-12)


def test_forward_dynamics_solves_eq1(rng):
    p = box_corners(NOMINAL, 0.6)[5]
    f = np.array([0.2, 0.1, 0.3, 0.2])
    for _ in range(10):
        w, wd, tw, dl = rng.uniform(-3, 3, 3), rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 3)
        acc = forward_dynamics(p, w, wd, tw, delta=dl, friction=f, smoothing_speed=0.0)
        T = input_matrix(p, w[2])
        Ff = np.sign(wheel_speeds(p, w, wd)) * f
        lhs = inertia_matrix(p, w[2]) @ acc + coriolis_matrix(p, w[2], wd[2]) @ wd + T.T @ Ff
        np.testing.assert_allclose(lhs, T.T @ (tw / p.r) + dl, atol=1e-10)


@pytest.mark.parametrize(
    "name,value", [("m2", -3.1), ("m1", 0.0), ("r", -0.05), ("I2", float("nan")), ("d", float("inf")), ("l", -0.01)]
)
def test_bad_parameters_raise(name, value):
    with pytest.raises(ValueError, match=name):
        replace(NOMINAL, **{name: value})


@pytest.mark.parametrize("psi", [math.pi / 4, math.pi / 4 + math.pi, -3 * math.pi / 4])
def test_degenerate_psi_rejected(psi):
    with pytest.raises(ValueError, match="psi.*rank-deficient"):
        replace(NOMINAL, psi=psi)


def test_nan_state_rejected():
    with pytest.raises(ValueError, match="w_dot"):
        forward_dynamics(NOMINAL, [0, 0, 0], [0, float("nan"), 0], np.zeros(4))
    with pytest.raises(ValueError, match="theta"):
        inertia_matrix(NOMINAL, float("nan"))
