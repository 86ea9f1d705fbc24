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


def test_refinements_never_change_the_control_period(base_config):
    a = refined_config(base_config, "substeps_quadruple")
    b = refined_config(base_config, "substeps_double")
    assert a["control"]["substeps"] == 4 * base_config["control"]["substeps"]
    assert b["control"]["substeps"] == 2 * base_config["control"]["substeps"]
    for c in (a, b):  # the closed loop keeps its definition: same control instants
        assert c["control"]["rate_hz"] == base_config["control"]["rate_hz"]
        assert {k: v for k, v in c.items() if k != "control"} == {
            k: v for k, v in base_config.items() if k != "control"
        }
    with pytest.raises(ValueError, match="'dt_half'"):
        refined_config(base_config, "dt_half")


def test_resolution_rows_on_a_short_run(short_config):
    cfg = make_config(short_config, **{"control.rate_hz": 200, "trajectory.hold_s": 1.0})
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    rows = resolution_rows(cfg)
    assert len({(r["gamma_from"], r["controller"], r["metric"]) for r in rows}) == len(rows)
    assert {r["gamma_from"] for r in rows} == {"own", "sm", "afhsm", "measured", "sm_min", "afhsm_min"}
    by = {(r["controller"], r["metric"]): r for r in rows if r["gamma_from"] == "own"}
    sm, af, ratio = by[("sm", "energy")], by[("afhsm", "energy")], by[("afhsm/sm", "energy")]
    assert ratio["value"] == pytest.approx(af["value"] / sm["value"])
    for r in (sm, af, ratio):
        rels = [r["rel_substeps_double"], r["rel_substeps_quadruple"], r["seed_spread"]]
        assert r["resolution"] == max(rels) and r["seed_spread"] == 0.0 and r["n_seeds"] == 1  # no noise
    # RK4 converges: quadrupling the substeps moves a metric by at most ~16/15 of doubling them
    # (error ~ h^4: e(h) - e(h/4) = (1 - 1/256) e vs e(h) - e(h/2) = (1 - 1/16) e), here with slack
    for m in ("rmse_x", "energy"):
        r = by[("sm", m)]
        assert r["rel_substeps_quadruple"] <= 1.5 * r["rel_substeps_double"] + 1e-12
    # the plant integration error is far below any O(1) tie limit
    assert max(r["resolution"] for r in rows if r["resolution"] is not None) < 0.05
    assert all(r["resolution"] is None or math.isfinite(r["resolution"]) for r in rows)
    # equal gain: ratio rows only, their base values are the equal-gain experiment's ratios
    from afhsm.study.ablation import equal_gain_rows

    eq = {(r["controller"], r["gamma_from"]): r for r in equal_gain_rows(cfg)}
    for src in ("sm", "afhsm"):
        mine = {r["metric"]: r for r in rows if r["gamma_from"] == src}
        assert {r["controller"] for r in mine.values()} == {"afhsm/sm"}
        for m in ("rmse_x", "energy", "tv_x"):
            assert mine[m]["value"] == pytest.approx(eq[("afhsm", src)][m] / eq[("sm", src)][m], rel=1e-12)
            assert mine[m]["resolution"] == max(
                mine[m]["rel_substeps_double"], mine[m]["rel_substeps_quadruple"], mine[m]["seed_spread"]
            )


def test_end_trend_detects_a_growing_error():
    import numpy as np

    from afhsm.physics.metrics import end_trend

    t = np.linspace(0, 10, 1001)
    assert end_trend(t, 0.01 * t)["growing"]  # ramps up to the end
    settled = end_trend(t, 0.01 * np.exp(-t))
    assert not settled["growing"] and settled["last_max"] < settled["previous_max"]
    assert not end_trend(t, 1 + 0.01 * np.sin(40 * t))["growing"]  # bounded ripple
    with pytest.raises(ValueError, match="window_s"):
        end_trend(t, t, window_s=6.0)


def test_seed_spread_joins_the_resolution_when_noise_is_on(short_config):
    cfg = make_config(
        short_config,
        **{
            "control.rate_hz": 200,
            "trajectory.hold_s": 1.0,
            "realism.noise_w_std": [1e-3, 1e-3, 1e-3],
            "verdicts.noise_seeds": 3,
            "verdicts.resolution_refinements": ["substeps_double"],
        },
    )
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    rows = [r for r in resolution_rows(cfg) if r["gamma_from"] == "own" and r["controller"] == "afhsm/sm"]
    by = {r["metric"]: r for r in rows}
    assert all(r["n_seeds"] == 3 for r in rows)
    # noise of 1 mm moves every error ratio from seed to seed, far beyond the RK4 change
    assert by["rmse_x"]["seed_spread"] > 10 * by["rmse_x"]["rel_substeps_double"]
    assert by["rmse_x"]["resolution"] == by["rmse_x"]["seed_spread"]


def test_the_cli_reports_a_rule_without_rows(short_config, tmp_path, capsys, monkeypatch):
    """A gain rule undefined at a setting has no resolution rows; the command still writes the table."""
    import yaml

    from afhsm.study import resolution as R

    cfg = make_config(short_config, **{"control.rate_hz": 200, "trajectory.hold_s": 1.0})
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
    real = R.resolution_rows
    monkeypatch.setattr(R, "resolution_rows", lambda c, g=None: [r for r in real(c, g) if r["gamma_from"] != "sm_min"])
    assert R.main(["--config", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "r.csv")]) == 0
    assert "gamma_from=sm_min    no rows" in capsys.readouterr().out
    assert (tmp_path / "r.csv").is_file()
