"""The gain-design rule as a declared fork, and the per-rule verdicts."""

from pathlib import Path

import numpy as np
import pytest

from afhsm.metrics import METRIC_NAMES
from afhsm.simulate import Setup, simulate
from afhsm.study import gain_rules as G
from tests.conftest import make_config


@pytest.fixture(scope="module")
def short(short_config):
    cfg = make_config(short_config, **{"control.rate_hz": 200, "trajectory.hold_s": 1.0})
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    return cfg


def test_fair_and_equal_rules_use_the_designed_gains(short):
    design = Setup.build("short", "sm", short).gains
    fair = G.rule_gains(short, "short", "fair")
    assert np.array_equal(fair["sm"], design["sm"]) and np.array_equal(fair["afhsm"], design["afhsm"])
    for src in ("sm", "afhsm"):
        eq = G.rule_gains(short, "short", f"equal_{src}")
        assert np.array_equal(eq["sm"], design[src]) and np.array_equal(eq["afhsm"], design[src])
    with pytest.raises(ValueError, match="'tuned'"):
        G.rule_gains(short, "short", "tuned")


def test_measured_rule_is_a_fixed_point(short):
    design = Setup.build("short", "sm", short).gains
    g = G.rule_gains(short, "short", "measured")
    for c in ("sm", "afhsm"):
        assert g["iterations"][c] >= 1
        prior = design["lambda_o_sup"] if c == "sm" else design["e_d_sup"]
        again = design[c] * G.measured_bound("short", c, short, g[c]) / prior
        # one more iteration moves gamma by no more than the stopping tolerance (x2 for the jitter)
        assert np.all(np.abs(again - g[c]) <= 2 * G.FIXED_POINT_RTOL * g[c])


def test_measured_bound_is_the_full_rate_peak(short):
    design = Setup.build("short", "sm", short).gains
    r = simulate("short", "sm", short, record="all")
    assert np.array_equal(
        G.measured_bound("short", "sm", short, design["sm"]), np.abs(r.series["lambda_o"]).max(axis=0)
    )
    r = simulate("short", "afhsm", short, record="all")
    e_d = np.abs(r.series["e_d"]).max(axis=0)
    assert np.array_equal(G.measured_bound("short", "afhsm", short, design["afhsm"]), e_d)


def test_sm_min_drops_the_margin_and_keeps_afhsm_fair(short):
    design = Setup.build("short", "sm", short).gains
    g = G.rule_gains(short, "short", "sm_min")
    assert np.array_equal(g["afhsm"], design["afhsm"]) and g["iterations"]["afhsm"] == 0
    margin = short["control"]["gain_margin"]
    again = design["sm"] / margin * G.measured_bound("short", "sm", short, g["sm"]) / design["lambda_o_sup"]
    assert np.all(np.abs(again - g["sm"]) <= 2 * G.FIXED_POINT_RTOL * g["sm"])


def test_rule_rows_and_their_verdicts(short, tmp_path):
    import csv
    import io

    import yaml

    from paper_check.by_rule import counts_by_rule, verdicts_by_rule
    from paper_check.inputs import InputError

    rows = G.rule_rows(short, rules=("fair", "equal_sm"))
    assert {(r["rule"], r["controller"]) for r in rows} == {
        (a, b) for a in ("fair", "equal_sm") for b in ("sm", "afhsm")
    }
    fair_sm = next(r for r in rows if r["rule"] == "fair" and r["controller"] == "sm")
    m = simulate("short", "sm", short, record=None).metrics
    assert all(fair_sm[k] == m[k] for k in METRIC_NAMES)  # the fair rule is the headline run, bit for bit
    parsed = list(csv.DictReader(io.StringIO(G.rows_csv(rows))))
    assert float(parsed[0]["rmse_x"]) == rows[0]["rmse_x"]  # repr precision round-trips
    with open("paper_check/claims.yaml", encoding="utf-8") as fh:
        doc = yaml.safe_load(fh)
    doc["scenarios"] = {"short": "test"}
    doc["claims"] = [c for c in doc["claims"] if c.get("data", "paper") == "paper"]
    for c in doc["claims"]:
        c["scenarios"] = ["short"]
        if c.get("checkable", True):
            c.pop("expected", None), c.pop("reason", None), c.pop("evidence", None)
            c.pop("expected_practical", None), c.pop("practical_reason", None)
        else:
            c["expected"] = "not_checkable"
            c["reason"], c["evidence"] = "the test's scenario", "none"
    v = verdicts_by_rule(parsed, doc, short, None)
    assert {r["rule"] for r in v} == {"fair", "equal_sm"}
    # at equal gamma the torque claims are decided by the estimator alone: the status can differ by rule
    assert set(counts_by_rule(v)) == {"fair", "equal_sm"}
    with pytest.raises(InputError, match="'fair'"):
        verdicts_by_rule([r for r in parsed if r["rule"] != "fair"], doc, short, None)
    with pytest.raises(InputError, match="unknown rule"):
        verdicts_by_rule(parsed + [dict(parsed[0], rule="tuned")], doc, short, None)


def test_afhsm_without_adaptation_is_sm_at_the_same_gain(short):
    """eta = 0: the estimate stays 0, so AFHSM's law is SM's (Eq 44), metric for metric."""
    g = tuple(Setup.build("short", "sm", short).gains["sm"])
    sm = simulate("short", "sm", short, record=None, gamma=g).metrics
    af = simulate("short", "afhsm", short, record=None, gamma=g, eta=0.0).metrics
    assert all(sm[k] == af[k] for k in METRIC_NAMES)


def test_a_rule_without_fixed_point_is_undefined_not_replaced(short, monkeypatch):
    import csv
    import io

    import yaml

    from afhsm.study.resolution import read_gains_csv, resolution_rows
    from paper_check.by_rule import verdicts_by_rule

    monkeypatch.setattr(G, "FIXED_POINT_MAX_ITER", 1)
    monkeypatch.setattr(G, "FIXED_POINT_RTOL", 0.0)  # one iteration can never settle to 0
    with pytest.raises(G.NoFixedPoint, match="'measured'"):
        G.rule_gains(short, "short", "measured")
    rows = G.rule_rows(short, rules=("fair", "measured"))
    und = [r for r in rows if r["rule"] == "measured"]
    assert und and not any(r["defined"] for r in und) and all(np.isnan(r["rmse_x"]) for r in und)
    path = io.StringIO(G.rows_csv(rows))
    parsed = list(csv.DictReader(path))
    with open("paper_check/claims.yaml", encoding="utf-8") as fh:
        doc = yaml.safe_load(fh)
    doc["scenarios"] = {"short": "test"}
    doc["claims"] = [c for c in doc["claims"] if c.get("data", "paper") == "paper" and c.get("checkable", True)]
    for c in doc["claims"]:
        c["scenarios"] = ["short"]
        c.pop("expected", None), c.pop("reason", None), c.pop("evidence", None)
        c.pop("expected_practical", None), c.pop("practical_reason", None)
    v = verdicts_by_rule(parsed, doc, short, None)
    assert {r["status"] for r in v if r["rule"] == "measured"} == {"undefined"}
    assert "undefined" not in {r["status"] for r in v if r["rule"] == "fair"}
    tmp = Path(__import__("tempfile").mkdtemp()) / "g.csv"
    tmp.write_text(G.rows_csv(rows))
    gains = read_gains_csv(tmp)
    assert gains[("measured", "short")] is None
    res = resolution_rows(
        dict(short, verdicts=dict(short["verdicts"], resolution_refinements=["substeps_double"])), gains
    )
    assert "measured" not in {r["gamma_from"] for r in res}


def test_a_rule_whose_runs_diverge_is_undefined(short, monkeypatch):
    from afhsm.simulate import SimulationDiverged

    real = G.rule_gains

    def diverging(cfg, sc, rule):
        if rule == "sm_min":
            raise SimulationDiverged("scenario='short' controller='sm': tracking error left its bound")
        return real(cfg, sc, rule)

    monkeypatch.setattr(G, "rule_gains", diverging)
    rows = G.rule_rows(short, rules=("fair", "sm_min"))
    assert {r["rule"] for r in rows if not r["defined"]} == {"sm_min"}
    assert all(r["defined"] for r in rows if r["rule"] == "fair")
