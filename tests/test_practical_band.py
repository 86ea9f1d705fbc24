"""The practical-equivalence band beside the numerical tie rule, and findings, not rows: fast, on
constructed summary rows (no simulation).

A ratio AFHSM/SM of 0.96 lies inside a 5 % band: EQUIVALENT under the band, REPRODUCED under the
numerical rule (it is far outside the tie limit); 0.90 is reproduced under both; 1.02 is NOT
REPRODUCED numerically and EQUIVALENT under the band.  The band is read from its one declared source
(config/assumptions.yaml, entry verdicts.practical_band); both counts stand side by side; rows that
share one mechanism are one finding (holds / mixed / fails); the gate fails when a practical status
differs from the claims file's ``expected_practical``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml

import paper_check
from afhsm.physics.metrics import METRIC_NAMES
from paper_check.check import DEFAULT_ASSUMPTIONS
from paper_check.cli import main
from paper_check.inputs import PRACTICAL_BAND_KEY, read_practical_band
from paper_check.verdicts import evaluate, findings

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
SCENARIOS = ("triangle", "convex")
TIE = 1e-7  # resolution of every ratio: every constructed ratio below is decisive numerically


def _claim(cid: str, finding: str, metric: str, **extra) -> dict:
    return {
        "id": cid,
        "kind": "claim",
        "finding": finding,
        "title": f"AFHSM's {metric} is below SM's",
        "paper": [{"quote": "a sentence", "where": "somewhere"}],
        "metrics": [metric],
        "scenarios": list(SCENARIOS),
        "relation": {"lhs": "afhsm", "op": "<", "rhs": "sm"},
        **extra,
    }


def claims_doc(**per_claim) -> dict:
    """Two findings: effort (energy, tau_rms_x: one mechanism) and heading (rmse_theta)."""
    cl = [_claim("energy", "effort", "energy"), _claim("torque-rms", "effort", "tau_rms_x")]
    cl.append(_claim("errors-heading", "heading", "rmse_theta"))
    for c in cl:
        c.update(per_claim.get(c["id"], {}))
    return {
        "schema_version": 2,
        "controllers": ["sm", "afhsm"],
        "proposed": "afhsm",
        "baseline": "sm",
        "scenarios": {s: s for s in SCENARIOS},
        "tie_rule": {"safety_factor": 2.0, "rationale": "constructed"},
        "findings": [
            {"id": "effort", "sentence": "AFHSM needs less effort (one mechanism)."},
            {"id": "heading", "sentence": "AFHSM's heading error is lower."},
        ],
        "claims": cl,
    }


def rows(ratios: dict) -> list[dict]:
    """SM at 1 on every metric; AFHSM at ``ratios[(scenario, metric)]`` (default 0.5)."""
    out = []
    for s in SCENARIOS:
        out.append({"scenario": s, "controller": "sm", **dict.fromkeys(METRIC_NAMES, 1.0)})
        afhsm = {m: ratios.get((s, m), 0.5) for m in METRIC_NAMES}
        out.append({"scenario": s, "controller": "afhsm", **afhsm})
    return out


def resolution() -> dict:
    return {(s, m): TIE for s in SCENARIOS for m in METRIC_NAMES}


def verdict(vs, claim, scenario):
    (v,) = [v for v in vs if v["claim"] == claim and v["scenario"] == scenario]
    return v


@pytest.mark.parametrize(
    ("ratio", "numerical", "practical"),
    [(0.96, "reproduced", "equivalent"), (0.90, "reproduced", "reproduced"), (1.02, "not_reproduced", "equivalent")],
)
def test_a_ratio_under_both_bands(ratio, numerical, practical):
    vs = evaluate(rows({("convex", "energy"): ratio}), claims_doc(), resolution=resolution(), practical_band=0.05)
    v = verdict(vs, "energy", "convex")
    assert v["margin"] == pytest.approx(ratio) and v["margin_metric"] == "energy"
    assert (v["status"], v["practical_status"]) == (numerical, practical)
    assert v["metrics"][0]["equivalent"] is (practical == "equivalent")
    assert v["practical_band"] == 0.05


def test_the_band_edges_and_a_numerical_tie():
    """[1/(1+b), 1+b] is inside; just outside, the relation decides; a numerical tie stays a tie."""
    band = 0.05
    for ratio, want in (
        (1 / 1.05, "equivalent"),
        (1.05, "equivalent"),
        (0.95, "reproduced"),
        (1.0501, "not_reproduced"),
    ):
        vs = evaluate(
            rows({("triangle", "rmse_theta"): ratio}), claims_doc(), resolution=resolution(), practical_band=band
        )
        assert verdict(vs, "errors-heading", "triangle")["practical_status"] == want, ratio
    res = {**resolution(), ("triangle", "rmse_theta"): 0.01}  # tie limit 0.02 > |0.99 - 1|
    vs = evaluate(rows({("triangle", "rmse_theta"): 0.99}), claims_doc(), resolution=res, practical_band=band)
    v = verdict(vs, "errors-heading", "triangle")
    assert (v["status"], v["practical_status"]) == ("inconclusive", "inconclusive")


def test_the_margin_is_the_least_favourable_metric():
    doc = claims_doc(**{"torque-rms": {"metrics": ["tau_rms_x", "tau_rms_y"]}})
    vs = evaluate(rows({("triangle", "tau_rms_x"): 0.4, ("triangle", "tau_rms_y"): 0.97}), doc, practical_band=0.05)
    v = verdict(vs, "torque-rms", "triangle")
    assert (v["margin"], v["margin_metric"]) == (pytest.approx(0.97), "tau_rms_y")
    assert (v["status"], v["practical_status"]) == ("reproduced", "equivalent")


def test_without_a_band_no_practical_status():
    v = verdict(evaluate(rows({}), claims_doc()), "energy", "triangle")
    assert v["practical_status"] is None and v["practical_outcome"] is None and v["margin"] == pytest.approx(0.5)


def test_findings_hold_mixed_fail():
    """effort: every member reproduces -> holds; one member not -> mixed; heading: none -> fails."""
    doc = claims_doc()
    vs = evaluate(rows({}), doc, resolution=resolution(), practical_band=0.05)
    by = {f["id"]: f for f in findings(vs, doc)}
    assert by["effort"]["status"] == by["effort"]["practical_status"] == "holds"
    assert [(m["claim"], m["scenario"]) for m in by["effort"]["members"]] == [
        ("energy", "triangle"),
        ("energy", "convex"),
        ("torque-rms", "triangle"),
        ("torque-rms", "convex"),
    ]
    assert all(m["margin"] == pytest.approx(0.5) for m in by["effort"]["members"])
    r = {("convex", "energy"): 0.96, ("triangle", "rmse_theta"): 1.3, ("convex", "rmse_theta"): 1.3}
    vs = evaluate(rows(r), doc, resolution=resolution(), practical_band=0.05)
    by = {f["id"]: f for f in findings(vs, doc)}
    assert (by["effort"]["status"], by["effort"]["practical_status"]) == ("holds", "mixed")
    assert (by["heading"]["status"], by["heading"]["practical_status"]) == ("fails", "fails")
    r[("convex", "energy")] = 1.3
    vs = evaluate(rows(r), doc, resolution=resolution(), practical_band=0.05)
    assert {f["id"]: f["status"] for f in findings(vs, doc)}["effort"] == "mixed"


def _write(tmp_path: Path, ratios: dict, doc: dict, band: float | None = 0.05) -> dict:
    summary = tmp_path / "summary.csv"
    with summary.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["scenario", "controller", *METRIC_NAMES])
        w.writeheader()
        w.writerows(rows(ratios))
    res = tmp_path / "resolution.csv"
    with res.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["scenario", "controller", "metric", "resolution"])
        w.writerows([s, "afhsm/sm", m, TIE] for s in SCENARIOS for m in METRIC_NAMES)
    claims = tmp_path / "claims.yaml"
    claims.write_text(yaml.safe_dump(doc, sort_keys=False))
    out = {"summary": summary, "resolution": res, "claims": claims, "json": tmp_path / "pc.json"}
    if band is not None:
        a = tmp_path / "assumptions.yaml"
        entry = {"key": PRACTICAL_BAND_KEY, "source": "assumption", "value": band, "reason": "a test's band"}
        a.write_text(yaml.safe_dump([entry]))
        out["assumptions"] = a
    return out


def _run(f: dict, *extra) -> int:
    argv = ["--summary", str(f["summary"]), "--claims", str(f["claims"]), "--config", str(CONFIG)]
    argv += ["--resolution", str(f["resolution"]), "--json", str(f["json"]), *extra]
    if "assumptions" in f:
        argv += ["--assumptions", str(f["assumptions"])]
    return main(argv)


def test_the_band_is_read_from_its_declared_source(tmp_path, monkeypatch, capsys):
    declared = yaml.safe_load((ROOT / "config" / "assumptions.yaml").read_text())
    (entry,) = [e for e in declared if e["key"] == PRACTICAL_BAND_KEY]
    assert DEFAULT_ASSUMPTIONS == ROOT / "config" / "assumptions.yaml"
    assert read_practical_band(DEFAULT_ASSUMPTIONS)["value"] == entry["value"] and entry["reason"]
    monkeypatch.chdir(tmp_path)
    # a wider band, declared in another file, turns a 0.92 ratio into a practical tie
    doc = claims_doc(energy={"expected_practical": {"convex": "equivalent"}, "practical_reason": "inside 10 %"})
    f = _write(tmp_path, {("convex", "energy"): 0.92}, doc, band=0.10)
    assert _run(f) == 0
    out = json.loads(f["json"].read_text())
    assert out["practical_band"]["value"] == 0.10 and out["practical_band"]["path"] == "assumptions.yaml"
    assert verdict(out["verdicts"], "energy", "convex")["practical_status"] == "equivalent"
    assert main(["--gate", str(f["json"])]) == 0
    # the band's entry edited after the check: the gate names the field
    f["assumptions"].write_text(f["assumptions"].read_text().replace("0.1", "0.2"))
    assert main(["--gate", str(f["json"])]) == 2
    assert "practical_band" in capsys.readouterr().err
    # no entry: refused, exit 2, naming the file and the key
    f["assumptions"].write_text(yaml.safe_dump([{"key": "other", "source": "assumption", "reason": "x"}]))
    assert _run(f) == 2
    err = capsys.readouterr().err
    assert PRACTICAL_BAND_KEY in err and "assumptions.yaml" in err and not f["json"].exists()


def test_the_counts_stand_side_by_side(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    doc = claims_doc(energy={"expected_practical": {"convex": "equivalent"}, "practical_reason": "inside 5 %"})
    f = _write(tmp_path, {("convex", "energy"): 0.96}, doc)
    assert _run(f) == 0
    out = json.loads(f["json"].read_text())
    assert out["counts"] == {"reproduced": 6, "not_reproduced": 0, "inconclusive": 0, "not_checkable": 0}
    assert out["counts_practical"] == {
        "reproduced": 5,
        "not_reproduced": 0,
        "equivalent": 1,
        "inconclusive": 0,
        "not_checkable": 0,
    }
    assert out["counts_findings"] == {"holds": 2, "mixed": 0, "fails": 0, "not_checkable": 0}
    assert out["counts_findings_practical"] == {"holds": 1, "mixed": 1, "fails": 0, "not_checkable": 0}
    assert [f["id"] for f in out["findings"]] == ["effort", "heading"]
    text = capsys.readouterr().out
    (head,) = [line for line in text.splitlines() if line.startswith("Headline")]
    assert "numerical tie rule: findings 2 hold, 0 mixed" in head and "rows 6 of 6 reproduced" in head
    assert "practical band ±0.05" in head and "findings 1 hold, 1 mixed" in head and "1 equivalent" in head
    assert "EQUIVALENT (within the practical band)" in text and "FINDINGS" in text


def test_the_gate_fails_when_a_practical_status_differs(tmp_path, monkeypatch, capsys):
    """Recorded reproduced under the band (the default: expected), now equivalent: the gate fails
    (exit 1) although the numerical status is as recorded; recorded equivalent: it passes."""
    monkeypatch.chdir(tmp_path)
    f = _write(tmp_path, {("convex", "energy"): 0.96}, claims_doc())
    assert _run(f, "--no-fail") == 0
    out = json.loads(f["json"].read_text())
    v = verdict(out["verdicts"], "energy", "convex")
    assert v["ok"] and v["outcome"] == "passed" and v["practical_outcome"] == "failed" and out["exit_code"] == 1
    assert main(["--gate", str(f["json"])]) == 1
    assert "practical band failed: energy [convex]" in capsys.readouterr().err
    doc = claims_doc(energy={"expected_practical": {"convex": "equivalent"}, "practical_reason": "inside 5 %"})
    f = _write(tmp_path, {("convex", "energy"): 0.96}, doc)
    assert _run(f) == 0 and main(["--gate", str(f["json"])]) == 0
    # a recorded difference needs its reason
    del doc["claims"][0]["practical_reason"]
    with pytest.raises(paper_check.InputError, match="practical_reason"):
        paper_check.validate_claims(doc)


def test_the_paper_claims_group_the_effort_rows_into_one_finding():
    doc = paper_check.load_claims(ROOT / "paper_check" / "claims.yaml")
    effort = [c["id"] for c in doc["claims"] if c.get("finding") == "effort"]
    assert effort == ["torque-rms", "torque-peak", "energy", "smoothness"]  # 8 rows over the two scenarios
    errors = [c for c in doc["claims"] if c["kind"] == "claim" and c["id"].startswith("errors-")]
    assert all(c["finding"] == c["id"] for c in errors)


def test_verdicts_by_rule_carry_the_practical_band_of_the_one_function():
    """verdicts_by_rule.csv: its eight columns kept, then margin, margin_metric and practical_status,
    the values paper_check.evaluate gives the same rows (not a second computation); an undefined rule
    has empty cells."""
    from paper_check.by_rule import COLUMNS, by_rule_csv, rule_resolution, verdicts_by_rule

    assert COLUMNS[:8] == ("rule", "claim", "scenario", "kind", "status", "metrics", "ratios", "tie_limits")
    assert COLUMNS[8:] == ("margin", "margin_metric", "practical_status")
    doc = claims_doc()
    fair = rows({(s, "energy"): 0.96 for s in SCENARIOS})  # inside the band: equivalent, numerically reproduced
    other = rows({(s, "energy"): 0.90 for s in SCENARIOS})
    gain = [{**r, "rule": "fair", "defined": "True"} for r in fair]
    gain += [{**r, "rule": "afhsm_min", "defined": "True"} for r in other]
    gain += [{**r, "rule": "sm_min", "defined": "False"} for r in other]
    res = {**resolution(), **{(s, m, g): TIE for s in SCENARIOS for m in METRIC_NAMES for g in ("afhsm_min", "sm_min")}}
    cfg = yaml.safe_load(CONFIG.read_text())
    band = 0.05
    out = verdicts_by_rule(gain, doc, cfg, res, practical_band=band)
    for rule, summary in (("fair", fair), ("afhsm_min", other)):
        want = evaluate(summary, doc, cfg, resolution=rule_resolution(res, rule), practical_band=band)
        for v in want:
            (r,) = [r for r in out if r["rule"] == rule and r["claim"] == v["claim"] and r["scenario"] == v["scenario"]]
            assert r["practical_status"] == v["practical_status"] and r["margin"] == f"{v['margin']:.6g}"
            assert r["margin_metric"] == v["margin_metric"]
    e = [r for r in out if r["claim"] == "energy" and r["scenario"] == "triangle"]
    by = {r["rule"]: r for r in e}
    assert (by["fair"]["status"], by["fair"]["practical_status"], by["fair"]["margin"]) == (
        "reproduced",
        "equivalent",
        "0.96",
    )
    assert by["afhsm_min"]["practical_status"] == "reproduced" and by["afhsm_min"]["margin"] == "0.9"
    assert (by["sm_min"]["status"], by["sm_min"]["practical_status"], by["sm_min"]["margin"]) == ("undefined", "", "")
    text = by_rule_csv(out)
    assert text.splitlines()[0] == ",".join(COLUMNS)
    # without a band: the margin stays, no practical status
    bare = verdicts_by_rule(gain, doc, cfg, res)
    assert {r["practical_status"] for r in bare} == {""} and any(r["margin"] for r in bare)
