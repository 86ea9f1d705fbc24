"""The resolution study: refinements, relative changes and the ratio rows."""

import math

import pytest

from afhsm.study.resolution import refined_config, relative_change, resolution_rows
from tests.conftest import make_config


def test_relative_change_edge_cases():
    assert relative_change(2.0, 2.2) == pytest.approx(0.1)
    assert relative_change(-2.0, -1.0) == pytest.approx(0.5)
    assert relative_change(0.0, 0.0) == 0.0
    assert relative_change(0.0, 1.0) is None and relative_change(None, 1.0) is None


def test_refinements_change_exactly_one_setting(base_config):
    a = refined_config(base_config, "dt_half")
    b = refined_config(base_config, "substeps_double")
    assert a["control"]["rate_hz"] == 2 * base_config["control"]["rate_hz"]
    assert b["control"]["substeps"] == 2 * base_config["control"]["substeps"]
    assert a["control"]["substeps"] == base_config["control"]["substeps"]
    with pytest.raises(ValueError, match="'dt_quarter'"):
        refined_config(base_config, "dt_quarter")


def test_resolution_rows_on_a_short_run(short_config):
    cfg = make_config(short_config, **{"control.rate_hz": 200, "trajectory.hold_s": 1.0})
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    rows = resolution_rows(cfg)
    assert len({(r["gamma_from"], r["controller"], r["metric"]) for r in rows}) == len(rows)
    by = {(r["controller"], r["metric"]): r for r in rows if r["gamma_from"] == "own"}
    sm, af, ratio = by[("sm", "energy")], by[("afhsm", "energy")], by[("afhsm/sm", "energy")]
    assert ratio["value"] == pytest.approx(af["value"] / sm["value"])
    for r in (sm, af, ratio):
        assert r["resolution"] == pytest.approx(max(r["rel_dt_half"], r["rel_substeps_double"]))
    # the plant integration error is far below the discretisation of the controller
    assert by[("sm", "rmse_x")]["rel_substeps_double"] < 0.05
    # a sign() law's total variation grows like 1/dt: halving dt changes it by O(1)
    assert by[("sm", "tv_x")]["rel_dt_half"] > 0.3
    assert all(r["resolution"] is None or math.isfinite(r["resolution"]) for r in rows)
    # equal gain: ratio rows only, their base values are the equal-gain experiment's ratios
    from afhsm.study.ablation import equal_gain_rows

    eq = {(r["controller"], r["gamma_from"]): r for r in equal_gain_rows(cfg)}
    for src in ("sm", "afhsm"):
        mine = {r["metric"]: r for r in rows if r["gamma_from"] == src}
        assert {r["controller"] for r in mine.values()} == {"afhsm/sm"}
        for m in ("rmse_x", "energy", "tv_x"):
            assert mine[m]["value"] == pytest.approx(eq[("afhsm", src)][m] / eq[("sm", src)][m], rel=1e-12)
            assert mine[m]["resolution"] == pytest.approx(max(mine[m]["rel_dt_half"], mine[m]["rel_substeps_double"]))


def test_end_trend_detects_a_growing_error():
    import numpy as np

    from afhsm.metrics import end_trend

    t = np.linspace(0, 10, 1001)
    assert end_trend(t, 0.01 * t)["growing"]  # ramps up to the end
    settled = end_trend(t, 0.01 * np.exp(-t))
    assert not settled["growing"] and settled["last_max"] < settled["previous_max"]
    assert not end_trend(t, 1 + 0.01 * np.sin(40 * t))["growing"]  # bounded ripple
    with pytest.raises(ValueError, match="window_s"):
        end_trend(t, t, window_s=6.0)
