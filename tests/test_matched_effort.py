"""The matched-effort study: bisection on a constructed effort, bad input, one short run."""

import math

import pytest

from afhsm.study import matched_effort as ME


@pytest.mark.parametrize("target", [0.37, 1.0, 5.0, 812.0])
def test_bisection_finds_the_closed_form_scale(target):
    # effort(s) = 2 s^0.7 + 0.1, monotone: s* = ((target - 0.1) / 2)^(1 / 0.7)
    if target <= 0.1:
        pytest.skip("below the effort's floor")
    res = ME.bisect_scale(lambda s: 2.0 * s**0.7 + 0.1, target, rtol=1e-9)
    exact = ((target - 0.1) / 2.0) ** (1.0 / 0.7)
    assert res["status"] == "matched"
    assert res["scale"] == pytest.approx(exact, rel=1e-7)
    assert res["achieved"] == pytest.approx(target, rel=1e-9)


def test_decreasing_effort_and_the_far_side():
    # decreasing in s: the first widening goes the wrong way, the second finds it
    res = ME.bisect_scale(lambda s: 3.0 / s, 12.0, rtol=1e-10)
    assert res["status"] == "matched" and res["scale"] == pytest.approx(0.25, rel=1e-9)


def test_unreachable_target_and_a_jump_are_reported_not_guessed():
    res = ME.bisect_scale(lambda s: 1.0 + 0.0 * s, 2.0)
    assert res["status"] == "no crossing" and math.isnan(res["scale"])
    res = ME.bisect_scale(lambda s: 1.0 if s < 1.7 else 3.0, 2.0, max_halvings=60)
    assert res["status"] == "jump" and res["scale"] == pytest.approx(1.7, rel=1e-6) and math.isnan(res["achieved"])


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"target": 0.0}, "target effort 0.0"),
        ({"target": math.nan}, "target effort nan"),
        ({"target": 1.0, "rtol": 0.0}, "rtol=0.0"),
        ({"target": 1.0, "factor": 1.0}, "factor=1.0"),
        ({"target": 1.0, "max_widen": 0}, "max_widen=0"),
    ],
)
def test_bad_input_is_named(kw, match):
    with pytest.raises(ValueError, match=match):
        ME.bisect_scale(lambda s: s, **kw)


def test_non_finite_effort_is_named():
    with pytest.raises(ValueError, match=r"effort\(1.0\) = nan"):
        ME.bisect_scale(lambda s: math.nan, 1.0)


def test_bad_controller_scenario_and_scale(short_config):
    with pytest.raises(ValueError, match="'pid'"):
        ME.matched_rows(short_config, ["short"], controllers=("pid",))
    with pytest.raises(ValueError, match="'nowhere'"):
        ME.matched_rows(short_config, ["nowhere"])
    with pytest.raises(ValueError, match="scale=-1"):
        ME.overrides_at("sm", {"sm": [1.0, 1.0, 1.0]}, (0,), -1.0)


def test_overrides_scale_only_the_named_axes():
    g = {"sm": [1.0, 2.0, 3.0], "sta_k1": [1.0, 1.0, 1.0], "sta_k2": [4.0, 4.0, 4.0]}
    assert ME.overrides_at("sm", g, (1,), 2.0) == {"gamma": [1.0, 4.0, 3.0]}
    assert ME.overrides_at("sta", g, (0, 2), 4.0) == {"sta_k1": [2.0, 1.0, 2.0], "sta_k2": [16.0, 4.0, 16.0]}


def test_short_run_matches_afhsm_effort(short_config):
    rows = ME.matched_rows(short_config, ["short"], controllers=("sm",), quantities=("tau_rms",))
    assert {r["quantity"] for r in rows} == {"fair", "tau_rms"}
    for r in rows:
        if r["quantity"] == "tau_rms" and r["status"] == "matched":
            assert r["achieved"] == pytest.approx(r["target"], rel=ME.RTOL)
            assert r["matched_on"] == f"tau_rms_{r['axis']}"
            assert r["ratio_rmse"] == pytest.approx(r["rmse"] / r["afhsm_rmse"])
    assert any(r["status"] == "matched" for r in rows)
