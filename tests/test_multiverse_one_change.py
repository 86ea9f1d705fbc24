"""The one change: the band search and the greedy minimiser on constructed verdicts.

Both run on verdict functions built here, so what they must find is known exactly; the
multiverse's own runs are not needed (the pipeline's one-change rule runs them).
"""

from __future__ import annotations

import pytest

from afhsm.study.multiverse.analysis import band_sentence, holding_band, minimise_changes, variant_sentence

GRID = [i / 8 for i in range(9)]


def test_band_of_a_monotone_verdict_runs_to_the_range_end():
    b = holding_band(lambda u: u >= 0.8, GRID, bisections=8)
    assert len(b["intervals"]) == 1
    a, hi = b["intervals"][0]
    assert abs(a - 0.8) <= b["resolution"] and hi == 1.0
    assert b["at_high_end"] and not b["at_low_end"]


def test_band_of_a_non_monotone_verdict_has_two_intervals():
    b = holding_band(lambda u: 0.2 <= u <= 0.3 or 0.6 <= u <= 0.7, GRID, bisections=8)
    assert len(b["intervals"]) == 2
    for (a, hi), (ta, th) in zip(b["intervals"], [(0.2, 0.3), (0.6, 0.7)], strict=True):
        assert abs(a - ta) <= b["resolution"] and abs(hi - th) <= b["resolution"]


def test_band_is_empty_when_nothing_holds_and_whole_when_everything_does():
    assert holding_band(lambda u: False, GRID, bisections=3)["intervals"] == []
    assert holding_band(lambda u: True, GRID, bisections=3)["intervals"] == [[0.0, 1.0]]


def test_band_search_can_fail_a_wrong_claim():
    # a band narrower than one grid step between two grid points is missed by the scan:
    # the search reports no band rather than inventing one (the resolution is stated)
    b = holding_band(lambda u: 0.51 <= u <= 0.52, GRID, bisections=8)
    assert b["intervals"] == []


PRINTED = {"eta": 0, "i2": 0, "rate": 0, "psi": 0, "scale": 0}
START = {"eta": 1, "i2": 1, "rate": 1, "psi": 1, "scale": 1}


def _needs(setting):
    # every claim holds with eta, i2 and rate changed; psi moves the runs but is not needed;
    # scale does nothing at all (its runs are the same): inert
    ok = setting["eta"] == 1 and setting["i2"] == 1 and setting["rate"] == 1
    return ok, (setting["eta"], setting["i2"], setting["rate"], setting["psi"])


def test_greedy_minimiser_finds_the_minimal_set_and_the_inert_key():
    r = minimise_changes(_needs, START, PRINTED)
    assert r["kept"] == ["eta", "i2", "rate"]
    assert r["inert"] == ["scale"]
    # every kept change is needed: reverting any one of them alone breaks a claim
    for k in r["kept"]:
        assert not _needs({**r["setting"], k: PRINTED[k]})[0]


def test_greedy_minimiser_keeps_one_of_two_alternatives():
    # either a or b suffices: the greedy pass reverts the first it tries and keeps the other
    ev = lambda s: (s["a"] == 1 or s["b"] == 1, None)  # noqa: E731
    r = minimise_changes(ev, {"a": 1, "b": 1}, {"a": 0, "b": 0})
    assert r["kept"] == ["b"]
    assert not ev({**r["setting"], "b": 0})[0]


def test_a_minimiser_that_reverts_a_needed_change_is_caught():
    # the check of the first test, applied to a wrong answer: it fails
    wrong = {**START, "eta": 0}
    assert not _needs(wrong)[0]


def test_minimiser_refuses_a_start_where_a_claim_fails():
    with pytest.raises(ValueError, match="does not make every claim hold"):
        minimise_changes(_needs, {**START, "eta": 0}, PRINTED)


def _summary(band_low=124.9, n_hold_printed=9):
    return {
        "n_pairs": 14,
        "variant": "config/variants/all_claims_hold.yaml",
        "band": [
            {
                "choice": "control.adaptation_rate",
                "printed": 2.0,
                "range_low": 0.5,
                "range_high": 128.0,
                "band_low": band_low,
                "band_high": 128.0 if band_low != "" else "",
                "at_range_high": band_low != "",
            }
        ],
        "evaluations": [{"choice": "control.adaptation_rate", "level": 2.0, "n_hold": n_hold_printed}],
        "minimal": {
            "changes": {"control.adaptation_rate": {"level": 128.0, "printed": 2.0}},
            "inert": ["control.membership_input_scale"],
            "start": {"design_point": 367},
            "start_changes": ["a"] * 19,
            "n_hold": 14,
        },
    }


def test_sentences_come_from_the_summary():
    s = band_sentence(_summary())
    assert "[124.9, 128]" in s and "9 of 14" in s and "top of the range" in s
    assert "no single value" in band_sentence(_summary(band_low=""))
    v = variant_sentence(_summary())
    assert "1 change from" in v and "14 of 14" in v and "point 367, 19 changes" in v
    assert "control.membership_input_scale" in v


def test_single_change_beats_a_greedy_set_of_two():
    # a alone suffices, and so do b and c together; greedy in order (a, b, c) reverts a first
    # and keeps b, c; the singles pass finds that a alone is enough
    ev = lambda s: (s["a"] == 1 or (s["b"] == 1 and s["c"] == 1), None)  # noqa: E731
    r = minimise_changes(ev, {"a": 1, "b": 1, "c": 1}, {"a": 0, "b": 0, "c": 0})
    assert r["kept"] == ["a"] and r["setting"] == {"a": 1, "b": 0, "c": 0}
    g = minimise_changes(ev, {"a": 1, "b": 1, "c": 1}, {"a": 0, "b": 0, "c": 0}, singles=False)
    assert g["kept"] == ["b", "c"]


def test_the_divergence_clip_is_detmaths_ln_100():
    from afhsm.numerics import detmath
    from afhsm.study.multiverse.analysis import Y_CLIP

    assert Y_CLIP == float(detmath.log(100.0))
