"""Realism options of the kernel: actuator lag, measurement noise, delay."""

import math

import numpy as np
import pytest

import afhsm
from afhsm.engine import _kernel as K
from afhsm.physics.model import UNCERTAIN_PARAMS
from tests.conftest import make_config

# The ideal loop (this configuration): realism off must reproduce it bit for bit.  An intended
# change of the ideal loop (model, controller, elementary functions) changes these numbers;
# regenerate them then (last: the kernel on afhsm.numerics.detmath, where w is unchanged and the wheel
# torques moved in their last bits).  They hold on every CPU and architecture: no libm, no FMA
# (tests/test_cpu_invariance.py, .ci/determinism.sh, .ci/aarch64.sh).
GOLDEN = {
    "sm": (
        [4.00095005346692, 3.999892634838055, 1.5712828188442387],
        [0.2329042625872118, 0.3009441804010573, -0.11859966155172715, -0.18663957936557263],
    ),
    "afhsm": (
        [4.000949501744746, 4.00070539053276, 1.5712877429972993],
        [0.2574492741149053, 0.04275391727146772, -0.30291570593715134, -0.08822034909371373],
    ),
}


@pytest.fixture(scope="module")
def six_s(base_config):
    return make_config(
        base_config,
        **{
            "scenarios.short": {
                "waypoints": [[0, 0], [4, 0], [4, 4]],
                "initial_pose": [0.3, -0.2, 10.0],
                "duration": 6.0,
            },
            "trajectory.hold_s": 0.0,
        },
    )


@pytest.mark.parametrize("controller", ["sm", "afhsm"])
@pytest.mark.cpu_invariance
def test_realism_off_is_bit_identical_to_the_ideal_loop(six_s, controller):
    r = afhsm.simulate("short", controller, six_s, record="all")
    w, tw = GOLDEN[controller]
    assert r.w[-1].tolist() == w
    assert r.tau_wheel[-1].tolist() == tw


def test_lag_filters_a_step_as_exp():
    T, dt = 0.02, 1e-3
    ta = np.zeros(4)
    out = []
    for _ in range(100):
        cmd = np.ones(4)
        K._actuator_lag(ta, cmd, 1.0 - math.exp(-dt / T))
        out.append(cmd[0])
    t = dt * np.arange(1, 101)
    np.testing.assert_allclose(out, 1.0 - np.exp(-t / T), rtol=1e-12)


def test_lag_in_the_closed_loop(six_s):
    """The applied wheel torque lags the ideal loop's; the lag is what reaches the plant."""
    ideal = afhsm.simulate("short", "sm", six_s, record="all")
    lagged = afhsm.simulate("short", "sm", make_config(six_s, **{"realism.actuator_lag_s": 0.01}), record="all")
    assert lagged.tau_wheel[0].tolist() == pytest.approx((ideal.tau_wheel[0] * (1 - math.exp(-0.1))).tolist())
    assert not np.allclose(lagged.w, ideal.w)


def test_noise_is_reproducible_from_its_seed(six_s):
    noisy = {"realism.noise_w_std": [1e-3, 1e-3, 1e-3], "realism.noise_w_dot_std": [1e-2, 1e-2, 1e-2]}
    a = afhsm.simulate("short", "afhsm", make_config(six_s, **noisy, **{"realism.seed": 7}), record="all")
    b = afhsm.simulate("short", "afhsm", make_config(six_s, **noisy, **{"realism.seed": 7}), record="all")
    c = afhsm.simulate("short", "afhsm", make_config(six_s, **noisy, **{"realism.seed": 8}), record="all")
    ideal = afhsm.simulate("short", "afhsm", six_s, record="all")
    np.testing.assert_array_equal(a.w, b.w)
    assert not np.array_equal(a.w, c.w)
    # the controller reads w + noise: S1 = w_meas - w_d differs from the true error by ~1 mm
    dev = a.S1 - (a.w - a.w_d)
    assert 0.5e-3 < dev[:, 0].std() < 2e-3
    assert not np.allclose(a.w, ideal.w)


def test_noise_is_the_seeded_generators_stream_draw_for_draw(six_s):
    """Step n, axis j of w reads std * z[3 n + j], z = noise_generator(seed).standard_normal()
    in NumPy (axes with std 0 draw nothing): the noise is checkable outside the kernel."""
    std = [1e-3, 2e-3, 5e-4]
    a = afhsm.simulate(
        "short", "sm", make_config(six_s, **{"realism.noise_w_std": std, "realism.seed": 11}), record="all"
    )
    n = a.S1.shape[0]
    z = K.noise_generator(11).standard_normal(3 * n).reshape(n, 3)
    np.testing.assert_allclose(a.S1 - (a.w - a.w_d), z * std, rtol=0, atol=1e-12)
    assert not np.allclose(a.S1 - (a.w - a.w_d), K.noise_generator(12).standard_normal(3 * n).reshape(n, 3) * std)


def test_batch_robot_b_reads_the_noise_of_seed_plus_b(six_s):
    cfg = make_config(six_s, **{"realism.noise_w_dot_std": [1e-2, 1e-2, 1e-2], "realism.seed": 5})
    b = afhsm.simulate_batch("short", "afhsm", [[1.6, 1.6, 1.6]] * 2, cfg)
    plant = b.setup.nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, (1.6, 1.6, 1.6), strict=True)))
    for k, seed in enumerate((5, 6)):
        one = afhsm.simulate("short", "afhsm", make_config(cfg, **{"realism.seed": seed}), record=None, plant=plant)
        assert b.metrics["rmse_x"][k] == one.metrics["rmse_x"]
        assert b.metrics["tv_x"][k] == one.metrics["tv_x"]


def test_batch_robots_get_their_own_noise(six_s):
    cfg = make_config(six_s, **{"realism.noise_w_std": [1e-3, 1e-3, 1e-3]})
    b = afhsm.simulate_batch("short", "sm", [[1.6, 1.6, 1.6]] * 2, cfg)
    assert b.metrics["rmse_x"][0] != b.metrics["rmse_x"][1]


def test_delay_reads_the_previous_sample(six_s):
    r = afhsm.simulate("short", "sm", make_config(six_s, **{"realism.delay_steps": 1}), record="all")
    np.testing.assert_allclose(r.S1[1:], r.w[:-1] - r.w_d[1:], atol=1e-15)
    np.testing.assert_allclose(r.S1[0], r.w[0] - r.w_d[0], atol=1e-15)


def test_bad_realism_is_rejected():
    with pytest.raises(ValueError, match="realism"):
        K.realism_array({"actuator_lag_s": -1.0})
    with pytest.raises(ValueError, match="realism"):
        K.realism_array({"delay_steps": 2})
