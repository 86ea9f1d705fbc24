"""The control-rate study: the dt slope, and a sign() law's band that scales with dt."""

import math

import pytest

from afhsm.study.control_rate.runs import dt_slope, rate_rows, slopes
from tests.conftest import make_config


def test_dt_slope_of_power_laws():
    dts = [1 / 250, 1 / 500, 1 / 1000, 1 / 2000]
    for p in (1.0, -1.0, 0.0, 2.5):
        assert dt_slope(dts, [3.0 * d**p for d in dts]) == pytest.approx(p, abs=1e-12)
    assert dt_slope(dts, [1.0, 0.0, 1.0, 1.0]) is None  # log of 0
    assert dt_slope(dts, [1.0, math.nan, 1.0, 1.0]) is None


def test_sm_errors_scale_with_dt_and_tv_with_its_inverse(short_config):
    # started on the path, so that no initial error masks the sliding band
    cfg = make_config(
        short_config,
        **{
            "scenarios.short.initial_pose": [0.0, 0.0, 0.0],
            "trajectory.heading": "constant",
            "trajectory.hold_s": 2.0,
            "verdicts.control_rates_hz": [500, 1000, 2000],
        },
    )
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    rows = rate_rows(cfg, controllers=("sm",))
    assert [r["rate_hz"] for r in rows] == [500.0, 1000.0, 2000.0]
    s = slopes(rows)
    # SM's discrete sliding band ~ gamma b dt: its post-transient error halves with dt
    for m in ("rmse_x", "rmse_y", "maxss_pos"):
        assert s[("short", "sm", m)] == pytest.approx(1.0, abs=0.1)
    assert s[("short", "sm", "tv_x")] == pytest.approx(-1.0, abs=0.1)  # chattering ~ 1/dt
    assert abs(s[("short", "sm", "energy")]) < 0.05  # the effort itself does not depend on dt
