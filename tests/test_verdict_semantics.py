"""Claims vs consistency checks, ties against the measured resolution, attribution,
the gate that re-judges what it reads, and what bad inputs get (issues 8 and 10)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml

import paper_check
from paper_check.cli import main as pc_main
from tests.test_paper_check import (
    CONFIG,
    SCENARIOS,
    good_rows,
    mark,
    run_main,
    set_metric,
    shipped_claims,
    write_yaml,
)

CFG = yaml.safe_load(CONFIG.read_text())


def _resolution(value: float) -> dict:
    """Every (scenario, metric) ratio resolved to ``value``."""
    from afhsm.physics.metrics import METRIC_NAMES

    return {(s, m): value for s in SCENARIOS for m in METRIC_NAMES}


def _claims_doc():
    return shipped_claims()


# ------------------------------------------------------------------ claims vs consistency
def test_consistency_checks_are_never_counted_as_reproduced():
    verdicts = paper_check.evaluate(good_rows(), _claims_doc(), CFG)
    cons = [v for v in verdicts if v["kind"] == "consistency"]
    assert cons and all(v["status"] in ("consistent", "inconsistent", "not_exercised") for v in cons)
    from paper_check.verdicts import count_statuses

    counts = count_statuses(verdicts, "claim")
    assert counts["reproduced"] == sum(1 for v in verdicts if v["kind"] == "claim" and v["status"] == "reproduced")
    assert counts["reproduced"] + counts["not_checkable"] == sum(1 for v in verdicts if v["kind"] == "claim")
    # the text totals name them apart
    assert "consistency checks (not claims)" in paper_check.render.totals_text(verdicts)


def test_saturation_check_not_exercised_when_nothing_clips():
    rows = [{**r, "sat_frac": 0.0} for r in good_rows()]
    verdicts = paper_check.evaluate(rows, _claims_doc(), CFG)
    sat = {v["status"] for v in verdicts if v["claim"] == "torque-saturation"}
    assert sat == {"not_exercised"}
    rows = set_metric(rows, "convex", "sm", "sat_frac", 0.3)  # one controller clips: still not all
    assert {
        v["scenario"]: v["status"]
        for v in paper_check.evaluate(rows, _claims_doc(), CFG)
        if v["claim"] == "torque-saturation"
    } == {"triangle": "not_exercised", "convex": "not_exercised"}


def test_saturation_entries_judge_their_own_table():
    sat_rows = [{**r, "sat_frac": 0.5, "tau_wheel_peak": 0.08} for r in good_rows()]
    v = paper_check.evaluate(good_rows(), _claims_doc(), CFG, tables={"saturation": sat_rows})
    got = {(x["claim"], x["scenario"]): x["status"] for x in v if x["data"] == "saturation"}
    assert set(got.values()) == {"consistent"} and len(got) == 4
    over = [{**r, "tau_wheel_peak": 0.09} for r in sat_rows]  # limit 0.08 from config
    v = paper_check.evaluate(good_rows(), _claims_doc(), CFG, tables={"saturation": over})
    assert {x["status"] for x in v if x["claim"] == "torque-saturation-active"} == {"inconsistent"}
    # without the saturation table those entries are not judged at all
    assert not [x for x in paper_check.evaluate(good_rows(), _claims_doc(), CFG) if x["data"] == "saturation"]


# ------------------------------------------------------------------ ties
def test_tie_inside_the_resolution_is_inconclusive():
    rows = set_metric(good_rows(), "convex", "afhsm", "energy", 0.199)  # ratio 0.995
    v = {
        (x["claim"], x["scenario"]): x
        for x in paper_check.evaluate(rows, _claims_doc(), CFG, resolution=_resolution(0.01))
    }
    assert v[("energy", "convex")]["status"] == "inconclusive"  # 0.005 <= 2 x 0.01
    ev = v[("energy", "convex")]["metrics"][0]
    assert ev["tie"] and ev["tie_limit"] == pytest.approx(0.02) and ev["rel_diff"] == pytest.approx(0.005)
    assert v[("energy", "triangle")]["status"] == "reproduced"  # ratio 0.5
    # the same ratio with a finer resolution is decided
    v = {
        (x["claim"], x["scenario"]): x
        for x in paper_check.evaluate(rows, _claims_doc(), CFG, resolution=_resolution(0.001))
    }
    assert v[("energy", "convex")]["status"] == "reproduced"


def test_a_decisive_failure_beats_a_tie():
    rows = set_metric(good_rows(), "convex", "afhsm", "tv_x", 0.199)  # tie
    rows = set_metric(rows, "convex", "afhsm", "tv_y", 0.4)  # decisive loss
    v = [
        x
        for x in paper_check.evaluate(rows, _claims_doc(), CFG, resolution=_resolution(0.01))
        if (x["claim"], x["scenario"]) == ("smoothness", "convex")
    ][0]
    assert v["status"] == "not_reproduced"


def test_gate_records_inconclusive_like_any_verdict(tmp_path):
    rows = set_metric(good_rows(), "convex", "afhsm", "energy", 0.199)
    res = tmp_path / "resolution.csv"
    with res.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["scenario", "controller", "metric", "resolution"])
        for (s, m), r in _resolution(0.01).items():
            w.writerow([s, "afhsm/sm", m, r])
    unmarked = write_yaml(tmp_path / "u.yaml", shipped_claims())
    code, out = run_main(tmp_path, rows, unmarked, extra=["--resolution", str(res)])
    assert code == 1  # recorded reproduced, now inconclusive: differs
    marked = write_yaml(tmp_path / "m.yaml", mark(shipped_claims(), "energy", {"convex": "inconclusive"}))
    code, out = run_main(tmp_path, rows, marked, extra=["--resolution", str(res)])
    assert code == 0
    doc = json.loads(out.read_text())
    assert doc["counts"]["inconclusive"] == 1 and pc_main(["--gate", str(out)]) == 0


# ------------------------------------------------------------------ attribution
def _equal_gain_rows(ratio_at_sm_gain: float, ratio_at_afhsm_gain: float) -> list[dict]:
    from afhsm.physics.metrics import METRIC_NAMES

    out = []
    for s in SCENARIOS:
        for src, ratio in (("sm", ratio_at_sm_gain), ("afhsm", ratio_at_afhsm_gain)):
            out.append({"scenario": s, "controller": "sm", "gamma_from": src, **dict.fromkeys(METRIC_NAMES, 1.0)})
            out.append({"scenario": s, "controller": "afhsm", "gamma_from": src, **dict.fromkeys(METRIC_NAMES, ratio)})
    return out


@pytest.mark.parametrize(
    "eq, cause",
    [((1.0, 1.0), "switching gain"), ((0.5, 0.5), "estimator"), ((0.5, 1.0), "mixed"), ((2.0, 2.0), "switching gain")],
)
def test_every_comparative_verdict_is_attributed(eq, cause):
    verdicts = paper_check.evaluate(
        good_rows(), _claims_doc(), CFG, resolution=_resolution(0.01), equal_gain=_equal_gain_rows(*eq)
    )
    comparative = [v for v in verdicts if v["kind"] == "claim" and v["status"] != "not_checkable"]
    assert comparative and all(v["cause"].startswith(cause) for v in comparative)
    assert all(set(v["equal_gain"]) == {"sm", "afhsm"} for v in comparative)
    assert not any("cause" in v for v in verdicts if v["kind"] == "consistency")


def _with_equal_gain_resolution(fair: float, equal: float) -> dict:
    res = _resolution(fair)
    res.update({(s, m, src): equal for (s, m) in _resolution(fair) for src in ("sm", "afhsm")})
    return res


def test_equal_gain_verdicts_use_the_resolution_measured_at_equal_gain():
    """A 3 % advantage at equal gain is decided against a fine equal-gain resolution and a
    tie against a coarse one, whatever the fair rule's resolution is."""
    eq = _equal_gain_rows(0.97, 0.97)

    def statuses(res):
        vs = paper_check.evaluate(good_rows(), _claims_doc(), CFG, resolution=res, equal_gain=eq)
        v = next(v for v in vs if v["claim"] == "energy" and v["scenario"] == "convex")
        return {src: e["status"] for src, e in v["equal_gain"].items()}, v["equal_gain"]["sm"]["resolution_from"]

    decided, source = statuses(_with_equal_gain_resolution(fair=0.1, equal=0.001))
    assert decided == {"sm": "reproduced", "afhsm": "reproduced"} and source == "equal gain (sm)"
    tie, _ = statuses(_with_equal_gain_resolution(fair=0.001, equal=0.1))
    assert tie == {"sm": "inconclusive", "afhsm": "inconclusive"}
    # a table without equal-gain rows falls back to the fair resolution, and says so
    _, source = statuses(_resolution(0.001))
    assert source.startswith("fair rule")


def test_missing_equal_gain_resolution_row_is_an_input_error():
    res = _with_equal_gain_resolution(0.01, 0.01)
    del res[("convex", "energy", "afhsm")]
    with pytest.raises(paper_check.InputError, match="gamma_from='afhsm'"):
        paper_check.evaluate(good_rows(), _claims_doc(), CFG, resolution=res, equal_gain=_equal_gain_rows(1, 1))


def test_resolution_csv_gamma_from_column(tmp_path):
    from paper_check.inputs import read_resolution_csv

    p = tmp_path / "resolution.csv"
    p.write_text(
        "scenario,controller,metric,resolution,gamma_from\n"
        "convex,afhsm/sm,energy,0.1,own\nconvex,afhsm/sm,energy,0.2,sm\nconvex,sm,energy,0.9,own\n"
    )
    assert read_resolution_csv(p) == {("convex", "energy"): 0.1, ("convex", "energy", "sm"): 0.2}
    p.write_text("scenario,controller,metric,resolution,gamma_from\nconvex,afhsm/sm,energy,0.1,lqr\n")
    with pytest.raises(paper_check.InputError, match="gamma_from 'lqr'"):
        read_resolution_csv(p)


# ------------------------------------------------------------------ the gate
@pytest.fixture
def written(tmp_path):
    """A verdicts JSON of an unmarked failure (exit_code 1), written with --no-fail."""
    rows = set_metric(good_rows(), "convex", "afhsm", "tv_theta", 0.3)
    code, out = run_main(tmp_path, rows, extra=["--no-fail"])
    assert code == 0 and json.loads(out.read_text())["exit_code"] == 1  # --no-fail records 1
    return out


def test_gate_fails_and_lists_the_rows(written, capsys):
    assert pc_main(["--gate", str(written)]) == 1
    assert "smoothness [convex]" in capsys.readouterr().err


@pytest.mark.parametrize(
    "doctor, field",
    [
        (lambda d: d.update(exit_code=0), "exit_code"),
        (lambda d: d["verdicts"][0].update(outcome="passed", status="not_reproduced"), "outcome"),
        (lambda d: [v.update(outcome="passed", ok=True) for v in d["verdicts"]], "outcome"),
        (lambda d: d.update(verdicts={"a": 1}), "verdicts"),
        (lambda d: d.update(verdicts=[]), "verdicts"),
        (lambda d: d.update(strict="no"), "strict"),
        (lambda d: d["verdicts"][2].pop("status"), "status"),
        (lambda d: d["verdicts"].__setitem__(1, "x"), "verdicts[1]"),
    ],
)
def test_gate_rejects_a_doctored_json(written, capsys, doctor, field):
    doc = json.loads(written.read_text())
    doctor(doc)
    written.write_text(json.dumps(doc))
    assert pc_main(["--gate", str(written)]) == 2
    assert field in capsys.readouterr().err


def _relabel_all_reproduced(d):
    for v in d["verdicts"]:
        if v["status"] == "not_reproduced":
            v.update(status="reproduced", label="REPRODUCED")


@pytest.mark.parametrize(
    "doctor, field",
    [
        (lambda d: d["counts"].update(reproduced=14, not_reproduced=0), "counts"),
        (lambda d: d["verdicts"][0].update(label="REPRODUCED (edited)"), "verdicts[0].label"),
        (lambda d: d["verdicts"][0]["metrics"][0].update(ratio=0.01), "verdicts[0].metrics[0].ratio"),
        (lambda d: d["outcomes"].update(failed=0), "outcomes"),
        (lambda d: d["inputs"]["summary"].update(sha256="0" * 64), "input 'summary'"),
        (lambda d: d["inputs"].pop("claims"), "inputs"),
        (_relabel_all_reproduced, "verdicts["),
    ],
)
def test_gate_recomputes_what_the_report_prints(written, capsys, doctor, field):
    doc = json.loads(written.read_text())
    doctor(doc)
    written.write_text(json.dumps(doc))
    assert pc_main(["--gate", str(written)]) == 2
    assert field in capsys.readouterr().err


def test_gate_names_an_input_edited_after_the_check(written, capsys):
    doc = json.loads(written.read_text())
    summary = Path(doc["inputs"]["summary"]["path"])
    summary.write_text(summary.read_text().replace("0.3", "0.03", 1))
    assert pc_main(["--gate", str(written)]) == 2
    err = capsys.readouterr().err
    assert "input 'summary'" in err and str(summary) in err and "changed after the check" in err


def test_recompute_returns_the_document_a_reader_prints(written):
    from paper_check.check import recompute

    assert recompute(written) == json.loads(written.read_text())


def test_gate_on_unreadable_json_exits_2(tmp_path, capsys):
    bad = tmp_path / "x.json"
    bad.write_text("{not json")
    assert pc_main(["--gate", str(bad)]) == 2
    assert pc_main(["--gate", str(tmp_path / "missing.json")]) == 2


# ------------------------------------------------------------------ bad inputs
def test_input_error_removes_the_stale_json(tmp_path, capsys):
    code, out = run_main(tmp_path, good_rows())
    assert code == 0 and out.exists()
    bad = set_metric(good_rows(), "convex", "sm", "energy", "nan")
    code, out2 = run_main(tmp_path, bad)
    assert code == 2 and out2 == out and not out.exists()
    assert pc_main(["--gate", str(out)]) == 2  # no later gate can read the old OK
    capsys.readouterr()


@pytest.mark.parametrize(
    "metric, value, needle",
    [
        ("energy", -1.0, "negative value"),
        ("rmse_x", -1e-9, "negative value"),
        ("sat_frac", 7.0, "outside [0, 1]"),
        ("tau_peak_theta", -3.0, "negative value"),
    ],
)
def test_metric_values_are_range_checked(tmp_path, capsys, metric, value, needle):
    code, out = run_main(tmp_path, set_metric(good_rows(), "triangle", "afhsm", metric, value))
    err = capsys.readouterr().err
    assert code == 2 and needle in err and metric in err and not out.exists()


def test_duplicate_header_is_rejected(tmp_path, capsys):
    from afhsm.physics.metrics import METRIC_NAMES

    p = tmp_path / "summary.csv"
    cols = ["scenario", "controller", *METRIC_NAMES, "energy"]
    with p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in good_rows():
            w.writerow([r.get(c, 0.1) for c in cols[:-1]] + [9.0])
    code, _ = run_main(tmp_path, summary=p)
    assert code == 2 and "duplicate column(s) ['energy']" in capsys.readouterr().err


def test_rows_nobody_judges_are_listed(tmp_path, capsys):
    rows = good_rows() + [{**good_rows()[0], "scenario": "square"}, {**good_rows()[0], "controller": "pid"}]
    code, out = run_main(tmp_path, rows)
    text = capsys.readouterr().out
    assert code == 0 and "Not judged (paper table): square/sm, triangle/pid" in text
    assert json.loads(out.read_text())["unjudged_rows"]["paper"] == [
        {"scenario": "square", "controller": "sm"},
        {"scenario": "triangle", "controller": "pid"},
    ]


def test_resolution_table_errors(tmp_path, capsys):
    res = tmp_path / "r.csv"
    res.write_text("scenario,controller,metric,resolution\nconvex,afhsm/sm,energy,-1\n")
    code, out = run_main(tmp_path, good_rows(), extra=["--resolution", str(res)])
    assert code == 2 and "must be finite and >= 0" in capsys.readouterr().err
    res.write_text("scenario,controller,metric,resolution\nconvex,afhsm/sm,energy,0.1\n")
    code, out = run_main(tmp_path, good_rows(), extra=["--resolution", str(res)])
    assert code == 2 and "no row for scenario='triangle'" in capsys.readouterr().err


def test_gate_names_a_run_edited_after_the_check(tmp_path, capsys):
    """The runs behind the summary and the figures are recorded (not judged): a hand-edited
    NPZ, its mtime restored, fails the gate with the file named; the untouched run passes."""
    import os

    import numpy as np

    run = tmp_path / "sim" / "convex_afhsm.npz"
    run.parent.mkdir()
    np.savez(run, t=np.linspace(0, 1, 5), w=np.zeros((5, 3)))
    rows = set_metric(good_rows(), "convex", "afhsm", "tv_theta", 0.3)
    code, out = run_main(tmp_path, rows, extra=["--no-fail", "--runs", str(run)])
    assert code == 0 and str(run) in json.loads(out.read_text())["runs"]
    assert pc_main(["--gate", str(out)]) == 1  # the recorded verdicts, judged: the unmarked failure
    capsys.readouterr()
    st = run.stat()
    np.savez(run, t=np.linspace(0, 1, 5), w=np.ones((5, 3)))  # an edited run...
    os.utime(run, ns=(st.st_atime_ns, st.st_mtime_ns))  # ...with its old time (touch -r)
    assert pc_main(["--gate", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"run {run} changed after the check" in err and "Traceback" not in err
