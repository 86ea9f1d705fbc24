"""SM + integral action ("sm_int"): SM plus AFHSM's estimator with a constant basis."""

import numpy as np
import pytest

from afhsm import simulate
from afhsm.engine.design import design_integral_gain
from afhsm.engine.simulate import Setup
from afhsm.physics.fuzzy import fuzzy_basis


def test_integral_gain_is_eta_times_basis_norm():
    c = [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]
    psi0 = fuzzy_basis(np.zeros(3), np.zeros(3), c)
    assert np.allclose(design_integral_gain(2.0, c), 2.0 * psi0 @ psi0, rtol=1e-15)
    with pytest.raises(ValueError, match="eta=-1.0"):
        design_integral_gain(-1.0, c)


def test_sm_int_designed_as_afhsm(short_config):
    s = Setup.build("short", "sm_int", short_config)
    assert s.spec.gamma == tuple(s.gains["afhsm"])  # the Eq (55) rule: an integral estimates a constant
    assert s.spec.int_gain == tuple(s.gains["sm_int_ki"]) and s.spec.int_gain[0] > 0


def test_zero_integral_gain_is_sm_bit_for_bit(short_config):
    g = tuple(Setup.build("short", "sm", short_config).spec.gamma)
    sm = simulate("short", "sm", short_config, record="all")
    si = simulate("short", "sm_int", short_config, record="all", gamma=g, int_gain=(0.0, 0.0, 0.0))
    for k in ("w", "w_dot", "tau_wheel", "S2"):
        assert np.array_equal(sm.series[k], si.series[k]), k
    assert sm.metrics == si.metrics


def test_integral_state_is_the_integral_of_s2(short_config):
    r = simulate("short", "sm_int", short_config, record="all")
    dt = r.setup.dt
    s2, v = r.series["S2"], r.series["sta_v"]
    # recorded before the update of step n: v_n = dt * sum_{k<n} S2_k (forward Euler, exactly)
    euler = np.vstack([np.zeros((1, 3)), np.cumsum(s2, axis=0)[:-1] * dt])
    assert np.allclose(v, euler, rtol=1e-9, atol=1e-12)
    # and the trapezoid integral of S2 to within the Euler-trapezoid gap dt/2 |S2_n - S2_0|
    trap = np.vstack([np.zeros((1, 3)), np.cumsum(0.5 * (s2[1:] + s2[:-1]) * dt, axis=0)])
    gap = 0.5 * dt * np.abs(s2 - s2[0]) + 1e-12
    assert np.all(np.abs(v - trap) <= gap * (1 + 1e-9))
    assert np.allclose(r.series["lambda_hat"], r.setup.spec.int_gain * v, rtol=1e-12, atol=1e-15)
    assert np.max(np.abs(v)) > 0  # the check is not vacuous
