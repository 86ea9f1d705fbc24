"""Error-versus-effort fronts: Pareto staircases, dominance that can pass and fail, runs that reproduce."""

import json
import math

import pytest

from afhsm.engine.simulate import simulate
from afhsm.physics.metrics import METRIC_NAMES
from afhsm.study.fronts import analysis as A
from afhsm.study.fronts import runs as F
from paper_check.verdicts import judge_ratio
from tests.conftest import make_config


def test_pareto_keeps_only_the_non_dominated_points():
    pts = [(1.0, 5.0), (2.0, 3.0), (2.5, 4.0), (3.0, 1.0), (0.5, 9.0), (4.0, 1.0)]
    assert F.pareto(pts) == [(0.5, 9.0), (1.0, 5.0), (2.0, 3.0), (3.0, 1.0)]
    front = F.pareto(pts)
    assert F.staircase(front, 0.4) == math.inf
    assert F.staircase(front, 2.7) == 3.0 and F.staircase(front, 10.0) == 1.0


def _front(scale):
    return [(e, scale / e) for e in (1.0, 2.0, 5.0, 10.0)]


def test_dominance_passes_fails_ties_and_crosses():
    s = _front(1.0)
    lower = A._compare_fronts(_front(0.1), s, tie=1e-3)
    assert lower["ratio_max"] == pytest.approx(0.1) and judge_ratio(lower["ratio_max"], 1e-3) == "reproduced"
    # one decade of effort at a tenfold lower error: 1 decade x 1 decade
    assert lower["hypervolume_difference"] == pytest.approx(1.0)
    higher = A._compare_fronts(_front(10.0), s, tie=1e-3)
    assert judge_ratio(higher["ratio_max"], 1e-3) == "not_reproduced" and higher["hypervolume_difference"] < 0
    same = A._compare_fronts(_front(1.0), s, tie=1e-3)
    assert judge_ratio(same["ratio_max"], 1e-3) == "inconclusive" and same["hypervolume_difference"] == 0
    crossing = A._compare_fronts([(1.0, 0.1), (10.0, 0.5)], s, tie=1e-3)
    assert crossing["crossing"] and judge_ratio(crossing["ratio_max"], 1e-3) == "not_reproduced"
    apart = A._compare_fronts([(20.0, 0.1)], s, tie=1e-3)  # no common effort
    assert apart["ratio_max"] is None and apart["effort_lo"] > apart["effort_hi"]


@pytest.fixture(scope="module")
def small(short_config):
    cfg = make_config(
        short_config,
        **{
            "control.rate_hz": 200,
            "trajectory.hold_s": 1.0,
            "fronts.gamma_scales": 2,
            "fronts.adaptation_rates": [0.0, 2.0],
        },
    )
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    return cfg


def test_every_row_is_reproduced_by_simulate(small):
    rows = F.run_scenario(small, "short")
    assert {r["controller"] for r in rows} == {"sm", "afhsm", "sm_tanh", "sta", "sm_int", "ct_lqr"}
    # 2 log-spaced scales + the exact scale 1 + AFHSM's fair gamma, each for sm, afhsm x 2 eta
    # (the paper's 2 among them), sm_tanh, sta and sm_int; ct_lqr once
    assert len(rows) == 4 * (1 + 2 + 1 + 1 + 1) + 1
    for r in rows:
        m = simulate("short", r["controller"], small, record=None, **json.loads(r["overrides"])).metrics
        assert all(r[k] == float(m[k]) for k in METRIC_NAMES), (r["controller"], r["setting"])
    scales = sorted({r["gamma_scale"] for r in rows if r["controller"] == "sm" and r["setting"] != "afhsm_fair"})
    assert scales == [0.03, 1.0, 3.0]


def test_afhsm_without_adaptation_is_sm_on_the_front(small):
    rows = F.run_scenario(small, "short")
    for s in {r["gamma_scale"] for r in rows if r["controller"] == "sm"}:
        sm = next(r for r in rows if r["controller"] == "sm" and r["gamma_scale"] == s)
        af = next(r for r in rows if r["controller"] == "afhsm" and r["gamma_scale"] == s and r["eta"] == 0.0)
        assert all(sm[k] == af[k] for k in METRIC_NAMES)


def test_all_hold_pairs_found_and_not_found(small):
    from paper_check.inputs import load_claims

    doc = load_claims("paper_check/claims.yaml")
    base = {"status": 0, "gamma_scale": 1.0, "eta": 2.0}
    good = [
        {**base, "scenario": sc, "controller": c, "setting": "a", **dict.fromkeys(METRIC_NAMES, v)}
        for sc in ("triangle", "convex")
        for c, v in (("sm", 1.0), ("afhsm", 0.5))
    ]
    cfg = __import__("afhsm").default_config()
    pairs = A.all_hold_pairs(good, doc, cfg, None)
    assert len(pairs) == 1 and pairs[0]["claims_judged"] == 14  # 7 checkable comparative claims x 2 scenarios
    bad = [dict(r, **{"rmse_y": 2.0}) if r["controller"] == "afhsm" and r["scenario"] == "convex" else r for r in good]
    assert A.all_hold_pairs(bad, doc, cfg, None) == []


def test_robust_fronts_take_the_worst_plant_of_the_box(small):
    cfg = make_config(small, **{"fronts.plant_draws": 3})
    ps = F.plants(cfg)
    assert len(ps) == 3 and len({(p.d, p.m2, p.I2) for p in ps}) == 3
    from afhsm.physics.model import RobotParams

    nom = RobotParams.from_config(cfg["robot"])
    u = cfg["uncertainty"]
    for p in ps:  # inside the box
        assert all(1 - u <= getattr(p, k) / getattr(nom, k) <= 1 + u for k in ("d", "m2", "I2"))
    assert F.plants(small) == [None]  # default: the headline plant
    kw = {"gamma": [0.5, 0.5, 2.0]}
    worst = F._worst(cfg, "short", "sm", kw, ps)
    each = [simulate("short", "sm", cfg, record=None, plant=p, **kw).metrics for p in ps]
    assert all(worst[k] == max(m[k] for m in each) for k in ("rmse_x", "energy", "tv_x"))


def test_box_corners_are_the_worst_case_of_eight_single_corner_runs(small):
    """fronts.box_corners: each metric is the largest of 8 separate runs of the fronts, one per corner
    of the box as the headline plant (uncertainty_direction = the corner's signs), and every drawn
    plant lies inside the envelope kept for the bands."""
    cfg = make_config(small, **{"fronts.box_corners": True, "fronts.plant_draws": 2, "fronts.baselines": ["sta"]})
    box = F.run_scenario(cfg, "short")
    assert set(F.band_columns()) <= set(box[0]) and F.run_columns(cfg)[-len(F.band_columns()) :] == F.band_columns()
    single = {}
    for signs in F.CORNER_SIGNS:
        one = make_config(small, **{"fronts.baselines": ["sta"]})
        one["uncertainty_direction"] = dict(zip(("d", "m2", "I2"), signs, strict=True))
        single[F.corner_label(signs)] = {(r["controller"], r["setting"]): r for r in F.run_scenario(one, "short")}
    assert len(single) == 8 and len(box) == len(next(iter(single.values())))
    moved = 0
    for r in box:
        key = (r["controller"], r["setting"])
        each = {c: runs[key] for c, runs in single.items()}
        assert r["status"] == 0 and all(e["status"] == 0 for e in each.values())
        for k in METRIC_NAMES:
            vals = [e[k] for e in each.values()]
            want = math.nan if any(math.isnan(v) for v in vals) else max(vals)
            assert r[k] == want or (math.isnan(r[k]) and math.isnan(want)), (key, k)
        for k in F.BAND_METRICS:
            assert each[r[f"{k}_corner"]][k] == r[k], (key, k)  # the corner named is the worst one
            assert r[f"{k}_draws_lo"] <= r[f"{k}_draws_hi"]
        moved += r["rmse_x"] != each["+++"]["rmse_x"]  # the all-heavier corner (the default) is not always the worst
    assert moved > 0
    # the drawn plants' envelope: the min and max of one simulate per drawn plant
    from afhsm.physics.model import RobotParams

    nom = RobotParams.from_config(cfg["robot"])
    r = next(x for x in box if x["controller"] == "sm" and x["setting"] == "s1")
    ps = [nom.perturbed(dict(zip(("d", "m2", "I2"), f, strict=True))) for f in F.draw_factors(cfg)]
    each = [simulate("short", "sm", cfg, record=None, plant=p, **json.loads(r["overrides"])).metrics for p in ps]
    assert r["draws_ok"] == 2 and r["rmse_x_draws_lo"] == min(m["rmse_x"] for m in each)
    assert r["tv_x_draws_hi"] == max(m["tv_x"] for m in each)
    assert [p for p in ps] == F.plants(cfg)  # the same draws as the drawn-plants worst case


def test_box_corners_off_leaves_the_runs_as_they_were(small):
    """The option's default writes the same columns and rows as before it existed."""
    assert F.run_columns(small) == F.RUN_COLUMNS and "box_corners" in small["fronts"]
    assert not small["fronts"]["box_corners"]
    rows = F.run_scenario(small, "short")
    assert all(set(r) == set(F.RUN_COLUMNS) for r in rows)


def test_box_factors_are_the_design_corners(small):
    from afhsm.engine.design import box_corners
    from afhsm.physics.model import RobotParams

    nom = RobotParams.from_config(small["robot"])
    u = float(small["uncertainty"])
    made = [nom.perturbed(dict(zip(("d", "m2", "I2"), f, strict=True))) for f in F.box_factors(small)]
    assert made == box_corners(nom, u)
    assert F.corner_label(F.CORNER_SIGNS[-1]) == "+++" and len(set(map(F.corner_label, F.CORNER_SIGNS))) == 8
