"""The fronts sampled alike: one grid for every controller with the design points on it,
verdicts that name their overlap, and verdicts checked against half the density."""

import math

import pytest

from afhsm.engine.simulate import Setup
from afhsm.study.fronts import analysis as A
from afhsm.study.fronts import runs as F
from tests.conftest import make_config

TIE = 1e-3


def _front(scale, efforts=(1.0, 2.0, 5.0, 10.0)):
    return [(e, scale / e) for e in efforts]


# ----------------------------------------------------------------------------- constructed fronts
def test_a_lower_front_over_the_whole_range_is_reproduced_and_a_crossing_is_not():
    s = _front(1.0)
    lower = A.judge_pair((_front(0.5), s), (_front(0.5), s), TIE, 0.5)
    assert lower["verdict"] == lower["tie_verdict"] == lower["verdict_half"] == "reproduced"
    assert lower["overlap"] == lower["overlap_afhsm"] == lower["overlap_sm"] == 1.0
    assert lower["beyond_low"] == lower["beyond_high"] == ""
    crossing = [(1.0, 0.5), (10.0, 0.2)]  # lower at low effort, higher than SM's 0.1 at 10
    cr = A.judge_pair((crossing, s), (crossing, s), TIE, 0.5)
    assert cr["crossing"] and cr["verdict"] == "not_reproduced" and cr["overlap"] == 1.0


def test_a_pair_that_barely_overlaps_is_not_comparable_and_says_who_reaches_beyond():
    a = _front(0.1, efforts=(1.0, 2.0))  # AFHSM lower where it reaches, but only on 1-2
    s = _front(1.0, efforts=(1.0, 10.0, 100.0))
    r = A.judge_pair((a, s), (a, s), TIE, 0.5)
    assert r["tie_verdict"] == "reproduced"  # the tie rule alone would say reproduced ...
    assert r["verdict"] == "not_comparable"  # ... on 0.3 of SM's two decades
    assert r["overlap_afhsm"] == 1.0 and r["overlap_sm"] == pytest.approx(math.log10(2) / 2)
    assert r["beyond_high"] == "sm" and r["beyond_high_decades"] == pytest.approx(2 - math.log10(2))
    assert r["beyond_low"] == ""
    # the same pair passes once the declared minimum is below its overlap: the rule can pass
    assert A.judge_pair((a, s), (a, s), TIE, 0.1)["verdict"] == "reproduced"
    apart = A.judge_pair(([(200.0, 0.01)], s), ([(200.0, 0.01)], s), TIE, 0.5)  # no common effort
    assert apart["verdict"] == "not_comparable" and apart["overlap"] == 0.0 and apart["beyond_high"] == "afhsm"
    one = A.judge_pair(([(5.0, 0.01)], s), ([(5.0, 0.01)], s), TIE, 0.5)  # a one-point front inside SM's
    assert one["overlap_afhsm"] == 1.0 and one["overlap_sm"] == 0.0 and one["verdict"] == "not_comparable"


def test_a_verdict_that_moves_with_the_density_is_resolution_limited():
    a = _front(0.5)
    s_half = _front(1.0)
    s_full = sorted([*s_half, (3.0, 0.15)])  # a point only the full grid has: SM lower at 3-5
    r = A.judge_pair((a, F.pareto(s_full)), (a, s_half), TIE, 0.5)
    assert r["verdict_half"] == "reproduced" and r["tie_verdict"] == "not_reproduced"
    assert r["verdict"] == "resolution_limited"
    with pytest.raises(ValueError, match="min_overlap=1.5"):
        A.judge_pair((a, s_half), (a, s_half), TIE, 1.5)


def test_dominance_judges_the_half_grid_from_the_runs_flags():
    from paper_check.inputs import load_claims

    doc = load_claims("paper_check/claims.yaml")
    rows = []
    for i, e in enumerate((1.0, 2.0, 3.0, 5.0, 10.0)):
        half = i != 2  # the point at 3 is only on the full grid
        for ctl, err in (("afhsm", 0.5 / e), ("sm", (0.45 if e == 3.0 else 1.0) / e)):
            m = {k: e for k in ("tau_rms_x", "tau_rms_y", "tau_rms_theta", "tau_peak_x", "tau_peak_y")}
            m |= {k: e for k in ("tau_peak_theta", "tv_x", "tv_y", "tv_theta", "energy")}
            m |= {k: err for k in ("rmse_x", "rmse_y", "rmse_theta", "maxss_x", "maxss_y", "maxss_theta")}
            m |= {k: err for k in ("maxss_pos", "rmse_pos", "maxss_heading")}
            rows.append({"scenario": "sc", "controller": ctl, "setting": f"p{i}", "status": 0, "half_grid": half, **m})
    dom = A.dominance(rows, doc, None, "sc", 0.5)
    assert dom and {d["verdict"] for d in dom} == {"resolution_limited"}
    assert {d["verdict_half"] for d in dom} == {"reproduced"}
    for r in rows:
        r["half_grid"] = True
    assert {d["verdict"] for d in A.dominance(rows, doc, None, "sc", 0.5)} == {"not_reproduced"}


# ----------------------------------------------------------------------------- the grid
@pytest.fixture(scope="module")
def small(short_config):
    cfg = make_config(
        short_config,
        **{
            "control.rate_hz": 200,
            "trajectory.hold_s": 1.0,
            "fronts.gamma_scales": 3,
            "fronts.adaptation_rates": [0.0, 8.0],
            "fronts.baselines": ["sm_tanh", "sta"],
        },
    )
    cfg["scenarios"] = {"short": cfg["scenarios"]["short"]}
    return cfg


def test_every_controller_runs_on_one_grid_holding_its_design_points(small):
    sets = F.settings(small, "short")
    points = {
        c: {p["point"]: p["scales"] for cc, _, p, _ in sets if cc == c} for c in ("sm", "afhsm", "sm_tanh", "sta")
    }
    assert points["sm"] == points["afhsm"] == points["sm_tanh"] == points["sta"]  # sampled alike
    g = Setup.build("short", "sm", small).gains
    by = {(c, sid): kw for c, sid, _, kw in sets}
    assert by[("sm", "s1")]["gamma"] == [float(v) for v in g["sm"]]  # SM's fair gamma exactly
    assert by[("sta", "s1")] == {"sta_k1": [float(v) for v in g["sta_k1"]], "sta_k2": [float(v) for v in g["sta_k2"]]}
    # AFHSM's fair gamma (its paper-default point with the paper's eta, added to the rates) exactly
    fair = by[("afhsm", "afhsm_fair_eta2")]
    assert fair["eta"] == small["control"]["adaptation_rate"] == 2.0
    assert fair["gamma"] == pytest.approx([float(v) for v in g["afhsm"]], rel=1e-15)
    scales = F.gamma_scales(small)
    assert scales[0] == 0.03 and scales[-1] == 3.0 and len(scales) == 3
    flags = {p["point"]: p["half_grid"] for p in F.grid(small, "short")}
    assert flags == {"s0.03": True, "s0.3": False, "s1": True, "afhsm_fair": True, "s3": True}  # exact points kept
    five = [p["half_grid"] for p in F.grid(make_config(small, **{"fronts.gamma_scales": 5}), "short") if not p["exact"]]
    assert five == [True, False, True, False, True]


def test_doubling_the_density_changes_no_verdict_unflagged(small):
    """Every sweep twice as dense (2n - 1 scales over the same range: the old scales are its
    half grid): a pair whose verdict differs from the sparse grid's is resolution-limited."""
    from paper_check.inputs import load_claims

    doc = load_claims("paper_check/claims.yaml")
    sparse_cfg = make_config(small, **{"fronts.gamma_scales": 5})
    dense_cfg = make_config(small, **{"fronts.gamma_scales": 9})
    sparse = A.dominance(F.run_scenario(sparse_cfg, "short"), doc, None, "short", 0.5)
    dense = A.dominance(F.run_scenario(dense_cfg, "short"), doc, None, "short", 0.5)
    key = ("claim", "error_metric", "effort_metric")
    before = {tuple(d[k] for k in key): d for d in sparse}
    assert len(before) == len(dense) > 0
    for d in dense:  # the dense grid's half is the sparse grid (2k * step/2 == k * step in binary)
        b = before[tuple(d[k] for k in key)]
        assert d["verdict_half"] == A._judged(b["tie_verdict"], b, 0.5), d
    changed = [d for d in dense if d["verdict"] != before[tuple(d[k] for k in key)]["verdict"]]
    for d in changed:  # flagged at one density or the other, never silently moved
        b = before[tuple(d[k] for k in key)]
        assert {d["verdict"], b["verdict"]} & {"resolution_limited", "not_comparable"}, (d, b)
    print(f"{len(dense)} pairs, {len(changed)} verdicts change when the density doubles")
