"""The super-twisting bound C: from the smooth pieces of lambda_o0, so it does not scale as 1/dt."""

import numpy as np
import pytest

from afhsm.engine.design import switching_gains
from afhsm.engine.simulate import Setup

from .conftest import make_config


@pytest.fixture(scope="module")
def at_rates(base_config):
    out = {}
    for hz in (500.0, 2000.0):
        cfg = make_config(base_config, **{"control.rate_hz": hz})
        cfg["scenarios"] = {"triangle": cfg["scenarios"]["triangle"]}
        out[hz] = Setup.build("triangle", "sta", cfg).gains
    return out


def test_smooth_bound_does_not_depend_on_dt(at_rates):
    c500, c2k = at_rates[500.0]["lambda_o_rate_sup"], at_rates[2000.0]["lambda_o_rate_sup"]
    assert np.allclose(c500, c2k, rtol=0.05)  # the Lipschitz bound of the smooth pieces
    # the per-sample bound (jump included) grows ~ 4x from 500 Hz to 2 kHz: the check can fail
    p500, p2k = at_rates[500.0]["lambda_o_rate_per_sample_sup"], at_rates[2000.0]["lambda_o_rate_per_sample_sup"]
    assert np.all(p2k / p500 > 3.5)
    # the jump itself is the same at both rates
    assert np.allclose(at_rates[500.0]["lambda_o_jump_sup"], at_rates[2000.0]["lambda_o_jump_sup"], rtol=0.05)
    assert np.all(at_rates[500.0]["lambda_o_jump_sup"] > 10 * c500 * (1 / 500.0))


def test_per_sample_rule_is_kept_and_bad_name_refused(base_config):
    new = Setup.build("triangle", "sta", base_config).gains
    cfg = make_config(base_config, **{"robustness.baseline_settings.sta_rate_bound": "per_sample"})
    old = Setup.build("triangle", "sta", cfg).gains
    assert np.array_equal(old["lambda_o_rate_sup"], new["lambda_o_rate_per_sample_sup"])
    assert np.all(old["sta_k2"] > 10 * new["sta_k2"])  # the old rule's gains, ~ 1/dt larger
    for k in ("sm", "afhsm", "sm_tanh"):  # the STA rule moves no other controller's gain
        assert np.array_equal(old[k], new[k]), k
    bounds = {k: np.ones((8, 3)) for k in ("lam_max", "rate", "b_diag_min", "b_diag_max")}
    bounds.update(lam_min=-np.ones((8, 3)), b_abs_max=np.tile(np.eye(3), (8, 1, 1)))
    with pytest.raises(ValueError, match="sta_rate_bound='jumpy'"):
        switching_gains(bounds, 1.2, "jumpy")
