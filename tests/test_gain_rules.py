"""The gain-design rule as a declared fork, and the per-rule verdicts."""

from pathlib import Path

import numpy as np
import pytest

from afhsm.engine.simulate import Setup, simulate
from afhsm.physics.metrics import METRIC_NAMES
from afhsm.study import gain_rules as G
from tests.conftest import make_config

#: how far the gamma-free bound may move when gamma doubles on the short run at the paper's 1 kHz: what
#: is left of gamma in it comes through the state (the chattering band ~ gamma dt in u0 and the friction,
#: and AFHSM's estimate, whose course changes with gamma): SM's moved by < 1 %, AFHSM's by up to 5.4 %
#: when this test was written, while the whole sup|lambda_o| grows by 33-71 % (> WHOLE_GROWTH_MIN)
INVARIANCE_RTOL = 0.06
WHOLE_GROWTH_MIN = 0.3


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


def test_measured_rule_is_one_shot_on_its_fair_run(short, monkeypatch):
    """One measuring run per controller, at its fair gamma; gamma = margin (D - O)^-1 bound, no iterate."""
    design = Setup.build("short", "sm", short).gains
    calls = []
    real = G._record
    monkeypatch.setattr(
        G, "_record", lambda sc, c, cfg, g, d, *p: calls.append((c, tuple(g))) or real(sc, c, cfg, g, d, *p)
    )
    g = G.rule_gains(short, "short", "measured")
    assert calls == [(c, tuple(design[c])) for c in ("sm", "afhsm")]
    margin = float(short["control"]["gain_margin"])
    for c in ("sm", "afhsm"):
        assert g["iterations"][c] == 1
        setup, rec = real("short", c, G.resolve_config(short), design[c], design)
        zeta, B = G.gamma_free_disturbance(setup, rec)
        assert np.array_equal(g[c], margin * G.gain_for_measured(G._bound_of(zeta, c), B))
        assert np.array_equal(G.measured_bound("short", c, short, design[c]), G._bound_of(zeta, c))


def test_one_shot_gain_has_the_closed_form():
    """B known: (D - O) gamma = bound solved exactly; and a record whose lambda_o is only the
    switching term's (B - I) gamma sign(S2) plus a constant c gives zeta = c, so gamma = |c| / b."""
    from types import SimpleNamespace

    from afhsm.config import default_robot
    from afhsm.engine import _kernel as K
    from afhsm.physics.controllers import ControllerSpec

    B = np.array([[2.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 4.0]])
    Bs = np.stack([B, B * [[1.5], [1.0], [1.0]]])  # the second sample: a larger x-row; D, O are the worst
    # (D - O) gamma = bound: 2 g1 - 0.75 g2 = 1, g2 = 2, 4 g3 = 3 (O_12 = 0.75, the worst coupling)
    assert np.allclose(G.gain_for_measured([1.0, 2.0, 3.0], Bs), [1.25, 2.0, 0.75], rtol=0, atol=1e-15)
    with pytest.raises(G.RuleUndefined, match="no switching gain"):
        G.gain_for_measured([1.0, 1.0, 1.0], np.stack([np.array([[1.0, 3.0, 0.0], [3.0, 1.0, 0.0], [0, 0, 1.0]])]))

    sigma, gamma = 0.25, np.array([0.5, 0.7, 3.0])
    nom = default_robot()
    setup = SimpleNamespace(nominal=nom, plant=nom, spec=ControllerSpec("afhsm", gamma=tuple(gamma), sigma=sigma))
    n = 400
    rec = np.zeros((n, K.NREC))
    t = np.arange(n)
    s2 = np.where(t % 3 == 0, 1.0, -1.0)[:, None] * [1.0, -1.0, 1.0] * 1e-4
    lhat = 0.1 * np.sin(t / 20.0)[:, None] * [1.0, 2.0, 3.0]
    c = np.array([0.3, -0.2, 0.05])
    # the nominal plant: B = I / (1 + sigma), so (B - I) = -sigma/(1+sigma) I (the corrected Eq 31)
    lam_o = c - sigma / (1 + sigma) * -(gamma * np.sign(s2) + lhat)
    for name, val in (("S2", s2), ("lambda_hat", lhat), ("lambda_o", lam_o), ("w", np.zeros((n, 3)))):
        c0, w = K.REC_LAYOUT[name]
        rec[:, c0 : c0 + w] = val
    zeta, Bt = G.gamma_free_disturbance(setup, rec)
    assert np.allclose(Bt, np.eye(3) / (1 + sigma), rtol=0, atol=1e-14)
    assert np.allclose(zeta, c, rtol=0, atol=1e-14)
    assert np.allclose(G.gain_for_measured(G._bound_of(zeta, "sm"), Bt), np.abs(c) * (1 + sigma), rtol=1e-13)
    assert np.allclose(G._bound_of(zeta, "afhsm"), 0.0, atol=1e-14)  # a constant is all Lambda*'s


@pytest.mark.parametrize("lag", [0.0, 0.005])
def test_gamma_free_part_does_not_move_with_gamma(short_config, lag):
    """zeta's bound stays put when gamma doubles; the whole sup|lambda_o| (the old rule's bound) grows with it.
    With an actuator lag (a multiverse choice) the switching term reaches the plant filtered."""
    from afhsm.engine import _kernel as K

    # the paper's 1 kHz: the band gamma dt is small
    cfg = make_config(short_config, **{"trajectory.hold_s": 1.0, "realism.actuator_lag_s": lag})
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    cfg = G.resolve_config(cfg)
    design = Setup.build("short", "sm", cfg).gains
    c0, w = K.REC_LAYOUT["lambda_o"]
    for c in ("sm", "afhsm"):
        zb, raw = [], []
        for k in (1.0, 2.0):
            setup, rec = G._record("short", c, cfg, np.asarray(design[c]) * k, design)
            zeta, _ = G.gamma_free_disturbance(setup, rec)
            zb.append(G._bound_of(zeta, c))
            raw.append(G._bound_of(rec[:, c0 : c0 + w], c))
        rel = np.abs(zb[1] / zb[0] - 1)
        grow = raw[1] / raw[0] - 1
        print(lag, c, "zeta bound moves by", rel, "whole lambda_o bound by", grow)
        assert np.all(rel < INVARIANCE_RTOL), (c, rel)
        assert np.all(grow > WHOLE_GROWTH_MIN), (c, grow)  # the check can fail: the old rule's bound fails it


def test_min_rules_are_symmetric(short, monkeypatch):
    """sm_min and afhsm_min: the same rule with the roles swapped (real runs, then constructed gains)."""
    design = Setup.build("short", "sm", short).gains
    margin = float(short["control"]["gain_margin"])
    meas = G.rule_gains(short, "short", "measured")
    smin = G.rule_gains(short, "short", "sm_min")
    amin = G.rule_gains(short, "short", "afhsm_min")
    assert np.array_equal(smin["afhsm"], design["afhsm"]) and smin["iterations"] == {"sm": 1, "afhsm": 0}
    assert np.array_equal(amin["sm"], design["sm"]) and amin["iterations"] == {"sm": 0, "afhsm": 1}
    assert np.array_equal(margin * smin["sm"], meas["sm"]) and np.array_equal(margin * amin["afhsm"], meas["afhsm"])
    # constructed: a measured gain that depends only on the controller's fair gain; swapping the
    # two controllers' designs turns sm_min into afhsm_min, with the roles swapped
    monkeypatch.setattr(G, "_one_shot", lambda sc, c, cfg, d, f, *p: f * np.sqrt(np.asarray(d[c])) + 0.1)
    fake = {"sm": np.array([1.0, 2.0, 3.0]), "afhsm": np.array([0.4, 0.5, 0.6])}
    swapped = {"sm": fake["afhsm"], "afhsm": fake["sm"]}
    a = G.rule_gains(short, "short", "sm_min", design=fake)
    b = G.rule_gains(short, "short", "afhsm_min", design=swapped)
    assert np.array_equal(a["sm"], b["afhsm"]) and np.array_equal(a["afhsm"], b["sm"])
    assert a["iterations"] == {"sm": b["iterations"]["afhsm"], "afhsm": b["iterations"]["sm"]}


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


def test_a_rule_without_gain_is_undefined_not_replaced(short, monkeypatch):
    import csv
    import io

    import yaml

    from afhsm.engine.simulate import SimulationDiverged
    from afhsm.study.resolution import read_gains_csv, resolution_rows
    from paper_check.by_rule import verdicts_by_rule

    def leaves(*a):
        raise SimulationDiverged("scenario='short' controller='sm': tracking error left its bound (constructed)")

    monkeypatch.setattr(G, "_record", leaves)  # the measuring run fails: the rule gives no gain
    with pytest.raises(G.RuleUndefined, match="'measured'"):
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
    from afhsm.engine.simulate import SimulationDiverged

    real = G.rule_gains

    def diverging(cfg, sc, rule, **kw):
        if rule == "sm_min":
            raise SimulationDiverged("scenario='short' controller='sm': tracking error left its bound")
        return real(cfg, sc, rule, **kw)

    monkeypatch.setattr(G, "rule_gains", diverging)
    rows = G.rule_rows(short, rules=("fair", "sm_min"))
    assert {r["rule"] for r in rows if not r["defined"]} == {"sm_min"}
    assert all(r["defined"] for r in rows if r["rule"] == "fair")
