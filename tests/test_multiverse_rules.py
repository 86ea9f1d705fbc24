"""Gain rules as forks over the multiverse, and the seed spread at noisy design points."""

import copy
import math

import numpy as np
import pytest
import yaml

import afhsm
from afhsm.engine.simulate import Setup
from afhsm.physics.metrics import METRIC_NAMES
from afhsm.plumbing.rules import GAIN_RULES
from afhsm.study import gain_rules as G
from afhsm.study.multiverse import analysis as A
from afhsm.study.multiverse import runs as M
from tests.conftest import make_config
from tests.test_multiverse import CLAIMS, ROOT, _tiny

NOISY = {"realism.noise_w_std": [5e-4, 5e-4, 5e-4]}


def _rows(ratio, spread=None, scenario="convex"):
    rows = [
        {
            "gain_rule": "fair",
            "scenario": scenario,
            "controller": c,
            "status": "ok",
            "t_stop": 1.0,
            **{m: (ratio if c == "afhsm" else 1.0) for m in METRIC_NAMES},
        }
        for c in ("sm", "afhsm")
    ]
    if spread is not None:
        rows.append(
            {
                "gain_rule": "fair",
                "scenario": scenario,
                "controller": M.SPREAD_ROW,
                "status": "seed_spread: 4 seeds",
                "t_stop": 0.0,
                **dict.fromkeys(METRIC_NAMES, spread),
            }
        )
    return rows


def test_schema_knows_exactly_the_rules_of_the_one_table():
    schema = yaml.safe_load(open(afhsm.config.config_path().parent / "schema.yaml"))
    enum = schema["properties"]["multiverse"]["properties"]["gain_rules"]["items"]["enum"]
    assert list(enum) == list(GAIN_RULES) == list(G.RULES)


def test_the_fair_rule_comes_first_and_unknown_rules_are_named(base_config):
    bad = make_config(base_config, **{"multiverse.gain_rules": ["equal_sm", "fair"]})
    with pytest.raises(ValueError, match=r"multiverse.gain_rules.*fair rule comes first"):
        afhsm.config.validate_config(bad)
    bad = make_config(base_config, **{"multiverse.gain_rules": ["fair", "loose"]})
    with pytest.raises(ValueError, match="multiverse.gain_rules.*loose"):
        afhsm.config.validate_config(bad)


def test_each_rule_runs_its_own_gains_and_the_fair_runs_are_unchanged(base_config):
    cfg = _tiny(base_config)
    fair = M.run_point(cfg)
    rows = M.run_point(cfg, rules=("fair", "equal_sm", "equal_afhsm", "sm_min", "afhsm_min"))
    assert [r for r in rows if r["gain_rule"] == "fair"] == fair
    by = {(r["gain_rule"], r["scenario"], r["controller"]): r for r in rows}
    for sc in cfg["scenarios"]:
        design = Setup.build(sc, "sm", cfg).design
        # equal_sm: SM's run is the fair one; AFHSM runs at SM's fair gamma
        assert by[("equal_sm", sc, "sm")] == {**by[("fair", sc, "sm")], "gain_rule": "equal_sm"}
        ref = afhsm.simulate(sc, "afhsm", cfg, record=None, gamma=tuple(design["sm"])).metrics
        assert {m: by[("equal_sm", sc, "afhsm")][m] for m in METRIC_NAMES} == {m: ref[m] for m in METRIC_NAMES}
        ref = afhsm.simulate(sc, "sm", cfg, record=None, gamma=tuple(design["afhsm"])).metrics
        assert by[("equal_afhsm", sc, "sm")]["rmse_x"] == ref["rmse_x"]
        # sm_min / afhsm_min: that controller at the rule's one-shot gain (afhsm.study.gain_rules), the other fair
        for rule, mine, other in (("sm_min", "sm", "afhsm"), ("afhsm_min", "afhsm", "sm")):
            g = G.rule_gains(cfg, sc, rule)
            ref = afhsm.simulate(sc, mine, cfg, record=None, gamma=tuple(g[mine])).metrics
            assert by[(rule, sc, mine)]["tau_rms_x"] == ref["tau_rms_x"]
            assert by[(rule, sc, mine)]["tau_rms_x"] != by[("fair", sc, mine)]["tau_rms_x"]
            assert by[(rule, sc, other)] == {**by[("fair", sc, other)], "gain_rule": rule}


def test_a_rule_without_gains_at_a_point_is_undefined_there(base_config, monkeypatch):
    cfg = _tiny(base_config)

    def no_gain(*a, **k):
        raise G.RuleUndefined("gain rule 'measured': no switching gain (constructed)")

    monkeypatch.setattr(G, "rule_gains", no_gain)
    rows = M.run_point(cfg, rules=("fair", "measured"))
    bad = [r for r in rows if r["gain_rule"] == "measured"]
    assert len(bad) == 4 and all(r["status"].startswith("undefined: gain rule 'measured'") for r in bad)
    assert all(math.isnan(r["rmse_x"]) for r in bad)
    v = A.judge(bad, A.comparative_doc(CLAIMS), cfg)
    assert v and all(x["status"] == "undefined" and not x["holds"] for x in v.values())


def test_the_seed_spread_decides_a_tie_at_a_noisy_point(base_config):
    doc = A.comparative_doc(CLAIMS)
    res = {("convex", m): 1e-6 for m in METRIC_NAMES}
    # a ratio 0.9 with a tiny numerical resolution holds ...
    v = A.judge(_rows(0.9), doc, base_config, res)
    assert all(x["status"] == "reproduced" for x in v.values())
    # ... with a small seed spread it still holds, and with a spread of 20 % it is a tie
    v = A.judge(_rows(0.9, 0.01), doc, base_config, res)
    assert all(x["status"] == "reproduced" for x in v.values())
    v = A.judge(_rows(0.9, 0.2), doc, base_config, res)
    assert all(x["status"] == "inconclusive" and not x["holds"] for x in v.values())
    # a ratio 1.5 fails under a small spread, and a spread never turns a failure into a hold
    assert all(x["status"] == "not_reproduced" for x in A.judge(_rows(1.5, 0.01), doc, base_config, res).values())
    assert not any(x["holds"] for x in A.judge(_rows(1.5, 0.4), doc, base_config, res).values())
    # a seed that diverged: the spread is infinite, every comparison a tie
    v = A.judge(_rows(0.5, math.inf), doc, base_config, res)
    assert all(x["status"] == "inconclusive" for x in v.values())


def test_noisy_points_measure_their_seed_spread_and_quiet_points_do_not(base_config):
    cfg = _tiny(base_config)
    quiet = M.run_point(cfg, noise_seeds=4)
    assert quiet == M.run_point(cfg)  # no noise: no spread row, no extra runs
    noisy_cfg = make_config(cfg, **NOISY)
    rows = M.run_point(noisy_cfg, noise_seeds=3)
    spread = [r for r in rows if r["controller"] == M.SPREAD_ROW]
    assert [r["scenario"] for r in spread] == list(cfg["scenarios"])
    assert [r for r in rows if r["controller"] != M.SPREAD_ROW] == M.run_point(noisy_cfg)
    # the spread is the sample std of the ratio over the seeds, over |ratio at the point's seed|
    sc = spread[0]["scenario"]
    ratios = []
    for k in range(3):
        ck = make_config(noisy_cfg, **{"realism.seed": int(noisy_cfg["realism"]["seed"]) + k})
        m = {c: afhsm.simulate(sc, c, ck, record=None).metrics for c in ("sm", "afhsm")}
        ratios.append(m["afhsm"]["rmse_x"] / m["sm"]["rmse_x"])
    assert spread[0]["rmse_x"] == pytest.approx(np.std(ratios, ddof=1) / abs(ratios[0]), rel=1e-12)
    assert 0 < spread[0]["rmse_x"] < 0.5


def test_fractions_per_rule_count_only_defined_points():
    mv = {"method": "morris", "seed": 1}
    pairs = [("errors-position", "convex")]
    # 2 trajectories of 3 points (2 choices); the rule is undefined at point 1
    H = np.array([[True], [False], [True], [False], [False], [True]])
    st = np.array([["reproduced"], ["undefined"], ["reproduced"], ["not_reproduced"], ["inconclusive"], ["x"]])
    rows, joint = A._rule_fractions("measured", H, st, pairs, mv, 2)
    assert rows[0]["n"] == 5 and rows[0]["holds"] == 3 and rows[0]["undefined"] == 1
    assert rows[0]["fraction"] == pytest.approx(0.6) and rows[0]["inconclusive"] == 1
    assert joint["n_defined"] == 5 and joint["n_all_hold"] == 3
    assert rows[0]["ci_low"] <= 0.6 <= rows[0]["ci_high"]
    # every point defined: the same interval as the headline's arithmetic
    h = H[:, 0]
    assert A.trajectory_bootstrap(h, 3, 1, defined=np.ones(6, bool)) == pytest.approx(A.trajectory_bootstrap(h, 3, 1))


def test_runs_of_a_rule_not_configured_are_refused(tmp_path):
    p = tmp_path / "runs.csv"
    p.write_text("point,gain_rule,scenario,controller,status,t_stop\n0,sm_min,convex,sm,ok,1.0\n")
    with pytest.raises(ValueError, match=r"gain rule\(s\) \['sm_min'\] not in multiverse.gain_rules"):
        A._read_runs([p], ("fair",))


def test_a_rule_undefined_at_the_printed_setting_gets_the_most_cautious_resolution():
    res = {("convex", "rmse_x"): 1e-5, ("convex", "rmse_x", "sm"): 3e-5, ("convex", "rmse_x", "measured"): 2e-5}
    assert A.rule_resolution(res, "fair") == {("convex", "rmse_x"): 1e-5}
    assert A.rule_resolution(res, "equal_sm") == {("convex", "rmse_x"): 3e-5}
    assert A.rule_resolution(res, "sm_min") == {("convex", "rmse_x"): 3e-5}  # no rows of its own
    assert A.rule_resolution(None, "sm_min") is None


def test_the_rules_variant_is_a_valid_configuration(base_config):
    v = yaml.safe_load(open(afhsm.config.config_path().parent / "variants" / "multiverse_rules.yaml"))
    cfg = copy.deepcopy(base_config)
    cfg["multiverse"].update(v["multiverse"])
    cfg = afhsm.config.validate_config(cfg)
    assert cfg["multiverse"]["gain_rules"] == list(GAIN_RULES) and cfg["multiverse"]["noise_seeds"] == 4


def test_the_report_shows_each_rule_side_by_side_or_says_where_they_are(tmp_path):
    from afhsm.render.html import render
    from afhsm.study.multiverse.figures import by_rule_section

    def by_rule_html(d, joint):
        return render("multiverse_by_rule.html.j2", mv_by_rule=by_rule_section(d, joint))

    head = "gain_rule,claim,scenario,n,holds,fraction,ci_low,ci_high,interval_method,diverged,inconclusive,undefined\n"
    (tmp_path / "hold_fractions_by_rule.csv").write_text(
        head
        + "fair,errors-position,convex,520,0,0.0,0.0,0.0,b,0,3,0\n"
        + "sm_min,errors-position,convex,500,130,0.26,0.2,0.3,b,0,0,20\n"
    )
    joint = {
        "by_gain_rule": {
            "fair": {"design": {"n_all_hold": 6, "n_defined": 520}},
            "sm_min": {"design": {"n_all_hold": 0, "n_defined": 500}},
            "measured": {"design": None},
        }
    }
    html = by_rule_html(tmp_path, joint)
    assert "fair (headline)" in html and "SM at its minimum" in html
    assert "26.0 % [20.0, 30.0] of 500, 20 undefined" in html and "6 of 520" in html
    assert "measured" in html and "printed setting only" in html
    # only the fair rule over the design: the sentence names where the others are
    (tmp_path / "hold_fractions_by_rule.csv").write_text(
        head + "fair,errors-position,convex,520,0,0.0,0.0,0.0,b,0,3,0\n"
    )
    html = by_rule_html(tmp_path, joint)
    assert "<table>" not in html and "multiverse_rules.yaml" in html


def test_flip_search_shares_runs_across_rules_and_steps_only_the_named_choices(base_config):
    cfg = _tiny(base_config)
    choices = M.load_choices(ROOT / "config" / "assumptions.yaml", cfg)
    doc = A.comparative_doc(CLAIMS)
    mv = dict(cfg["multiverse"], flip_grid=3, flip_bisections=1, flip_choices=["control.gain_margin"])
    both = A.flip_points(cfg, choices, doc, mv, rules=("fair", "equal_sm"))
    assert {r["choice"] for r in both} == {"control.gain_margin"}
    assert {r["gain_rule"] for r in both} == {"fair", "equal_sm"}
    fair = A.flip_points(cfg, choices, doc, mv, rules=("fair",))
    assert [r for r in both if r["gain_rule"] == "fair"] == fair  # another rule changes nothing of fair's
    with pytest.raises(ValueError, match=r"flip_choices names \['no.such'\]"):
        A.flip_points(cfg, choices, doc, dict(mv, flip_choices=["no.such"]))
