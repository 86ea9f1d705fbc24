"""Tests of the paper-claims check (``paper_check``) on synthetic summary tables.

No simulation is run: every summary.csv is written to ``tmp_path``.  The CLI cases
run as subprocesses in parallel (module fixture ``cli``); the rest call the Python
API or ``paper_check.main(argv)`` in-process.
"""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # paper_check is a top-level package of the repository
    sys.path.insert(0, str(ROOT))

import paper_check  # noqa: E402
from afhsm.physics.metrics import METRIC_NAMES  # noqa: E402

CLAIMS = ROOT / "paper_check" / "claims.yaml"
CONFIG = ROOT / "config" / "config.yaml"
PAPER = Path(os.environ.get("AFHSM_PAPER", ROOT.parent / "shared" / "paper" / "afhsm-paper.md"))
SCENARIOS = ("triangle", "convex")


# --------------------------------------------------------------------------- helpers
def good_rows(sm: float = 0.2, afhsm: float = 0.1) -> list[dict]:
    """A summary where AFHSM beats SM on every metric and every bound holds."""
    return [
        {"scenario": s, "controller": c, **dict.fromkeys(METRIC_NAMES, v)}
        for s in SCENARIOS
        for c, v in (("sm", sm), ("afhsm", afhsm))
    ]


def swapped(rows: list[dict]) -> list[dict]:
    """The mutation: exchange the SM and AFHSM rows."""
    other = {"sm": "afhsm", "afhsm": "sm"}
    return [{**r, "controller": other[r["controller"]]} for r in rows]


def set_metric(rows: list[dict], scenario: str, controller: str, metric: str, value) -> list[dict]:
    """Copy of ``rows`` with one cell changed."""
    return [
        {**r, metric: value} if (r["scenario"], r["controller"]) == (scenario, controller) else dict(r) for r in rows
    ]


def write_summary(path: Path, rows: list[dict], columns: list[str] | None = None) -> Path:
    """Write rows as summary.csv (contract column order unless ``columns`` given)."""
    columns = columns or ["scenario", "controller", *METRIC_NAMES]
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    return path


def shipped_claims() -> dict:
    """The shipped claims with the replication's recorded deviations removed.

    The synthetic summaries here test the checker, not the replication's verdicts
    (those are tested end to end in tests/test_pipeline.py), so every claim starts
    unmarked and each test marks what it needs.
    """
    doc = yaml.safe_load(CLAIMS.read_text(encoding="utf-8"))
    for c in doc["claims"]:
        if c.get("checkable", True):  # an uncheckable claim keeps its recorded reason
            for key in ("expected", "reason", "evidence", "expected_practical", "practical_reason"):
                c.pop(key, None)
    return doc


def checkable_claim_rows(doc: dict) -> int:
    """Number of comparative (claim, scenario) rows that are judged on a metric."""
    return sum(len(c["scenarios"]) for c in doc["claims"] if c["kind"] == "claim" and c.get("checkable", True))


def recorded_claims() -> dict:
    """The shipped claims file as it is, deviations included."""
    return yaml.safe_load(CLAIMS.read_text(encoding="utf-8"))


def mark(
    doc: dict, claim_id: str, expected, reason: str = "synthetic deviation", evidence: str = "synthetic evidence"
) -> dict:
    """Copy of a claims document with one claim marked as a known deviation."""
    doc = json.loads(json.dumps(doc))
    (claim,) = [c for c in doc["claims"] if c["id"] == claim_id]
    claim.update(expected=expected, reason=reason, evidence=evidence)
    return doc


def write_yaml(path: Path, doc: dict) -> Path:
    """Dump a YAML document to ``path``."""
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def n_verdicts(doc: dict) -> int:
    """Number of (claim, scenario) rows a claims document gives on summary.csv alone."""
    return sum(len(c["scenarios"]) for c in doc["claims"] if c.get("data", "paper") == "paper")


def run_main(
    tmp_path: Path, rows=None, claims: Path | None = None, config: Path = CONFIG, extra=(), summary: Path | None = None
):
    """Run ``paper_check.main`` in-process; return (exit code, JSON path)."""
    if summary is None:
        summary = write_summary(tmp_path / "summary.csv", rows)
    out = tmp_path / "out" / "paper_check.json"
    if claims is None:
        claims = write_yaml(tmp_path / "unmarked_claims.yaml", shipped_claims())
    code = paper_check.main(
        ["--summary", str(summary), "--claims", str(claims), "--config", str(config), "--json", str(out), *extra]
    )
    return code, out


def tv_theta_worse(scenario: str = "convex") -> list[dict]:
    """AFHSM wins everywhere except its theta chattering index in one scenario."""
    return set_metric(good_rows(), scenario, "afhsm", "tv_theta", 0.3)


# --------------------------------------------------------------------------- CLI (subprocess)
@pytest.fixture(scope="module")
def cli(tmp_path_factory):
    """Run the CLI cases as parallel subprocesses; map case -> (rc, stdout, stderr, json)."""
    tmp = tmp_path_factory.mktemp("cli")
    unmarked = write_yaml(tmp / "unmarked_claims.yaml", shipped_claims())
    strict_claims = write_yaml(
        tmp / "strict_claims.yaml", mark(shipped_claims(), "smoothness", {"convex": "not_reproduced"})
    )
    cases = {
        "all_hold": (write_summary(tmp / "good.csv", good_rows()), unmarked, []),
        "mutation": (write_summary(tmp / "swapped.csv", swapped(good_rows())), unmarked, []),
        "missing_file": (tmp / "does_not_exist.csv", unmarked, []),
        "strict": (write_summary(tmp / "tv.csv", tv_theta_worse()), strict_claims, ["--strict"]),
    }
    procs = {}
    for name, (summary, claims, extra) in cases.items():
        out = tmp / f"{name}.json"
        cmd = [
            sys.executable,
            "-m",
            "paper_check",
            "--summary",
            str(summary),
            "--claims",
            str(claims),
            "--config",
            str(CONFIG),
            "--json",
            str(out),
            *extra,
        ]
        procs[name] = (subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), out)
    results = {}
    for name, (p, out) in procs.items():
        stdout, stderr = p.communicate(timeout=60)
        results[name] = (p.returncode, stdout, stderr, out)
    return results


def test_cli_all_claims_hold(cli):
    rc, stdout, stderr, out = cli["all_hold"]
    assert rc == 0, stdout + stderr
    doc = json.loads(out.read_text())
    assert len(doc["verdicts"]) == n_verdicts(shipped_claims())
    assert {v["outcome"] for v in doc["verdicts"]} == {"passed", "not_checkable"}
    assert doc["exit_code"] == 0
    assert doc["counts"]["reproduced"] == checkable_claim_rows(shipped_claims())
    assert "REPRODUCED" in stdout and "DIFFERS" not in stdout.split("Totals:")[0]
    assert not list(out.parent.glob(f".{out.name}.*.tmp"))  # atomic write left no temp file


def test_cli_mutation_swapped_rows_fails(cli):
    """Swapping SM and AFHSM in a summary where every claim holds must fail the check."""
    rc, stdout, _, out = cli["mutation"]
    assert rc == 1
    assert "DIFFERS FROM THE CLAIMS FILE" in stdout
    verdicts = json.loads(out.read_text())["verdicts"]
    failed = {v["claim"] for v in verdicts if v["outcome"] == "failed"}
    comparative = {c["id"] for c in shipped_claims()["claims"] if c["kind"] == "claim" and c.get("checkable", True)}
    assert failed == comparative  # every AFHSM-vs-SM claim fails, the bounds still hold


def test_cli_missing_summary_exit_2(cli):
    rc, _, stderr, out = cli["missing_file"]
    assert rc == 2
    assert "does_not_exist.csv" in stderr and "not found" in stderr
    assert not out.exists()


def test_cli_strict_fails_on_known_deviation(cli):
    rc, stdout, _, out = cli["strict"]
    assert rc == 1
    assert "NOT REPRODUCED" in stdout and "--strict" in stdout
    assert json.loads(out.read_text())["outcomes"]["xfail"] == 1


# --------------------------------------------------------------------------- verdict semantics
def test_marked_deviation_that_fails_is_not_reproduced(tmp_path, capsys):
    claims = write_yaml(
        tmp_path / "c.yaml",
        mark(shipped_claims(), "smoothness", "not_reproduced", reason="sign() law chatters", evidence="Fig X"),
    )
    rows = set_metric(tv_theta_worse("convex"), "triangle", "afhsm", "tv_x", 0.5)
    code, out = run_main(tmp_path, rows, claims)
    text = capsys.readouterr().out
    assert code == 0
    assert "NOT REPRODUCED:" in text
    assert "sign() law chatters" in text and "Fig X" in text
    rows_ = [v for v in json.loads(out.read_text())["verdicts"] if v["claim"] == "smoothness"]
    assert [v["outcome"] for v in rows_] == ["xfail", "xfail"]
    assert all(v["reason"] == "sign() law chatters" for v in rows_)


def test_marked_deviation_that_now_holds_is_xpass(tmp_path, capsys):
    claims = write_yaml(tmp_path / "c.yaml", mark(shipped_claims(), "energy", "not_reproduced"))
    code, out = run_main(tmp_path, good_rows(), claims)
    assert code == 1
    assert "DIFFERS FROM THE CLAIMS FILE" in capsys.readouterr().out
    assert json.loads(out.read_text())["outcomes"]["xpass"] == 2


def test_unmarked_failure_names_the_failing_axis(tmp_path, capsys):
    code, out = run_main(tmp_path, tv_theta_worse("convex"))
    text = capsys.readouterr().out
    assert code == 1
    assert "DIFFERS FROM THE CLAIMS FILE" in text and "[failing: tv_theta]" in text
    (v,) = [v for v in json.loads(out.read_text())["verdicts"] if not v["ok"]]
    assert (v["claim"], v["scenario"], v["outcome"]) == ("smoothness", "convex", "failed")
    ev = {e["metric"]: e for e in v["metrics"]}
    assert [m for m, e in ev.items() if not e["holds"]] == ["tv_theta"]
    assert ev["tv_theta"]["values"] == {"sm": 0.2, "afhsm": 0.3}
    assert ev["tv_theta"]["ratio"] == pytest.approx(1.5)
    assert ev["tv_x"]["ratio"] == pytest.approx(0.5)


def test_strict_only_matters_with_known_deviations(tmp_path, capsys):
    claims = write_yaml(tmp_path / "c.yaml", mark(shipped_claims(), "smoothness", {"convex": "not_reproduced"}))
    rows = tv_theta_worse("convex")
    assert run_main(tmp_path, rows, claims)[0] == 0
    assert run_main(tmp_path, rows, claims, extra=["--strict"])[0] == 1
    checkable = shipped_claims()
    checkable["claims"] = [c for c in checkable["claims"] if c.get("checkable", True)]
    assert run_main(tmp_path, good_rows(), write_yaml(tmp_path / "u.yaml", checkable), extra=["--strict"])[0] == 0
    # --strict: a claim the paper's words do not let us check is not a reproduced claim
    assert (
        run_main(tmp_path, good_rows(), write_yaml(tmp_path / "v.yaml", shipped_claims()), extra=["--strict"])[0] == 1
    )
    capsys.readouterr()


def test_expected_per_scenario(tmp_path):
    """Marking one scenario does not excuse the other."""
    doc = mark(shipped_claims(), "smoothness", {"convex": "not_reproduced"})
    verdicts = paper_check.evaluate(tv_theta_worse("triangle"), doc, yaml.safe_load(CONFIG.read_text()))
    got = {v["scenario"]: v["outcome"] for v in verdicts if v["claim"] == "smoothness"}
    assert got == {"triangle": "failed", "convex": "xpass"}
    assert paper_check.exit_code(verdicts) == 1


def test_tie_is_not_reproduced():
    """``<`` is strict: equal values do not reproduce "lower"."""
    verdicts = paper_check.evaluate(good_rows(sm=0.2, afhsm=0.2), shipped_claims(), yaml.safe_load(CONFIG.read_text()))
    comparative = [v for v in verdicts if v["relation"] == "afhsm < sm"]
    assert comparative and all(v["status"] == "not_reproduced" for v in comparative)


def test_saturation_limit_read_from_config():
    doc = shipped_claims()
    (sat,) = [c for c in doc["claims"] if c["id"] == "torque-saturation"]
    assert sat["relation"]["rhs"] == {"config": "control.tau_wheel_max"}
    cfg = yaml.safe_load(CONFIG.read_text())
    rows = good_rows()  # tau_wheel_peak: sm 0.2, afhsm 0.1

    def outcome(c):
        return {v["outcome"] for v in paper_check.evaluate(rows, doc, c) if v["claim"] == "torque-saturation"}

    assert outcome(cfg) == {"passed"}
    cfg["control"]["tau_wheel_max"] = 0.15
    assert outcome(cfg) == {"failed"}
    v = [v for v in paper_check.evaluate(rows, doc, cfg) if v["claim"] == "torque-saturation"][0]
    ev = v["metrics"][0]
    assert ev["threshold"] == 0.15 and "control.tau_wheel_max" in ev["threshold_source"]
    assert [ch["holds"] for ch in ev["checks"]] == [False, True]  # sm fails, afhsm holds


# --------------------------------------------------------------------------- input errors
def _drop_column(rows, col):
    return [{k: v for k, v in r.items() if k != col} for r in rows]


INPUT_ERRORS = {
    "missing column": (lambda: _drop_column(good_rows(), "tau_rms_theta"), "'tau_rms_theta'"),
    "NaN value": (
        lambda: set_metric(good_rows(), "convex", "sm", "rmse_y", "nan"),
        "'rmse_y', row scenario='convex', controller='sm'",
    ),
    "empty value": (
        lambda: set_metric(good_rows(), "triangle", "afhsm", "energy", ""),
        "'energy', row scenario='triangle', controller='afhsm'",
    ),
    "not a number": (lambda: set_metric(good_rows(), "triangle", "sm", "tv_x", "abc"), "'tv_x'"),
    "missing controller row": (
        lambda: [r for r in good_rows() if (r["scenario"], r["controller"]) != ("convex", "afhsm")],
        "missing row scenario='convex', controller='afhsm'",
    ),
    "missing scenario rows": (
        lambda: [r for r in good_rows() if r["scenario"] != "triangle"],
        "missing row scenario='triangle'",
    ),
    "duplicate row": (lambda: good_rows() + good_rows()[:1], "duplicate row scenario='triangle'"),
}


@pytest.mark.parametrize("case", list(INPUT_ERRORS))
def test_malformed_summary_exit_2(tmp_path, capsys, case):
    make_rows, needle = INPUT_ERRORS[case]
    rows = make_rows()
    columns = ["scenario", "controller", *[m for m in METRIC_NAMES if m in rows[0]]]
    summary = write_summary(tmp_path / "summary.csv", rows, columns)
    code, out = run_main(tmp_path, summary=summary)
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err and "summary.csv" in err
    assert not out.exists()


def test_missing_config_key_and_files_exit_2(tmp_path, capsys):
    cfg = yaml.safe_load(CONFIG.read_text())
    del cfg["control"]["tau_wheel_max"]
    bad_cfg = write_yaml(tmp_path / "cfg.yaml", cfg)
    code, out = run_main(tmp_path, good_rows(), config=bad_cfg)
    assert code == 2 and "control.tau_wheel_max" in capsys.readouterr().err
    assert not out.exists()
    code, out = run_main(tmp_path, good_rows(), claims=tmp_path / "nope.yaml")
    assert code == 2 and "nope.yaml" in capsys.readouterr().err
    code, out = run_main(tmp_path, good_rows(), config=tmp_path / "nocfg.yaml")
    assert code == 2 and "nocfg.yaml" in capsys.readouterr().err
    assert not out.exists()


def _claim_edit(edit):
    doc = shipped_claims()
    edit(doc["claims"][0])
    return doc


MALFORMED_CLAIMS = {
    "unknown metric": (lambda c: c.update(metrics=["rmse_z"]), "unknown metric 'rmse_z'"),
    "misspelt field": (lambda c: c.update(expect="not_reproduced"), "'expect' was unexpected"),
    "schema: paper not a list": (lambda c: c.update(paper="a sentence"), "field 'paper'"),
    "schema: bad op": (lambda c: c["relation"].update(op="=="), "field 'relation.op'"),
    "schema: bad status word": (lambda c: c.update(expected="passed"), "field 'expected'"),
    "deviation without reason": (lambda c: c.update(expected="not_reproduced", evidence="x"), "'reason'"),
    "deviation without evidence": (lambda c: c.update(expected="not_reproduced", reason="x"), "'evidence'"),
    "bad expected value": (lambda c: c.update(expected="maybe"), "'maybe'"),
    "expected for unknown scenario": (lambda c: c.update(expected={"square": "reproduced"}), "'square'"),
    "threshold without rationale": (
        lambda c: c.update(kind="consistency", relation={"lhs": ["sm", "afhsm"], "op": "<", "rhs": 1.0}),
        "rationale",
    ),
    "claim with a threshold": (
        lambda c: c.update(relation={"lhs": ["sm", "afhsm"], "op": "<", "rhs": 1.0}, rationale="r"),
        "kind: consistency",
    ),
    "consistency check comparing controllers": (lambda c: c.update(kind="consistency"), "a comparison is kind: claim"),
    "unknown kind": (lambda c: c.update(kind="bound"), "'kind'"),
    "reason for an unknown scenario": (
        lambda c: c.update(expected={"convex": "not_reproduced"}, reason={"convex": "x", "convx": "y"}, evidence="e"),
        "'convx'",
    ),
    "reason mapping misses the recorded scenario": (
        lambda c: c.update(expected={"convex": "not_reproduced"}, reason={"triangle": "x"}, evidence="e"),
        "needs a non-empty 'reason' entry for 'convex'",
    ),
    "inconclusive without reason": (lambda c: c.update(expected="inconclusive"), "'reason'"),
    "unknown controller": (lambda c: c.update(relation={"lhs": "pid", "op": "<", "rhs": "sm"}), "'pid'"),
}


@pytest.mark.parametrize("case", list(MALFORMED_CLAIMS))
def test_malformed_claims_rejected(case):
    edit, needle = MALFORMED_CLAIMS[case]
    with pytest.raises(paper_check.InputError, match="claim #1") as exc:
        paper_check.validate_claims(_claim_edit(edit), name="claims.yaml")
    assert needle in str(exc.value)


# --------------------------------------------------------------------------- shipped claims
def test_shipped_claims_cover_the_issue():
    doc = paper_check.load_claims(CLAIMS)
    metrics = {c["id"]: set(c["metrics"]) for c in doc["claims"]}
    judged = set().union(*metrics.values())
    required = {
        "rmse_x",
        "rmse_y",
        "rmse_theta",
        "tau_rms_x",
        "tau_rms_y",
        "tau_rms_theta",
        "tau_peak_x",
        "tau_peak_y",
        "tau_peak_theta",
        "energy",
        "tv_x",
        "tv_y",
        "tv_theta",
        "maxss_pos",
        "maxss_theta",
        "tau_wheel_peak",
    }
    assert required <= judged
    # RMS, peak and energy are separate claims
    owner = {m: cid for cid, ms in metrics.items() for m in ms}
    assert len({owner["tau_rms_x"], owner["tau_peak_x"], owner["energy"]}) == 3
    for c in doc["claims"]:
        assert c["scenarios"] == list(SCENARIOS)
        if not isinstance(c["relation"]["rhs"], str):
            assert c["relation"]["lhs"] == ["sm", "afhsm"] and c.get("rationale")


def test_quotes_are_verbatim():
    """Every quoted passage of claims.yaml is in the paper.  Skips on a workstation
    without the paper; under CI (CI set, as .ci/run does) a missing paper fails."""
    if not PAPER.is_file():
        msg = f"paper text not found at {PAPER} (set AFHSM_PAPER; CI has it beside the clone)"
        if os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no"):
            pytest.fail(msg + ": CI must not skip the verbatim-quote test")
        pytest.skip(msg)
    text = " ".join(PAPER.read_text(encoding="utf-8").split())
    for c in shipped_claims()["claims"]:
        for q in c["paper"]:
            assert " ".join(q["quote"].split()) in text, (c["id"], q["quote"])


# --------------------------------------------------------------------------- rendering
def test_renderers_show_every_row_and_escape(tmp_path):
    doc = mark(shipped_claims(), "smoothness", {"convex": "not_reproduced"}, reason="a <b> & c | d")
    verdicts = paper_check.evaluate(tv_theta_worse("convex"), doc, yaml.safe_load(CONFIG.read_text()))
    md = paper_check.render_markdown(verdicts)
    assert md.count("\n| ") == len(verdicts)
    assert "**NOT REPRODUCED**" in md and "c \\| d" in md
    text = paper_check.render_text(verdicts)
    assert "NOT REPRODUCED:" in text


def test_json_is_strict_json(tmp_path, capsys):
    rows = set_metric(good_rows(), "triangle", "sm", "tv_x", 0.0)  # ratio undefined
    code, out = run_main(tmp_path, rows)
    capsys.readouterr()
    doc = json.loads(out.read_text(), parse_constant=lambda c: pytest.fail(f"non-JSON {c}"))
    ev = [
        e
        for v in doc["verdicts"]
        if (v["claim"], v["scenario"]) == ("smoothness", "triangle")
        for e in v["metrics"]
        if e["metric"] == "tv_x"
    ][0]
    assert ev["ratio"] is None and ev["holds"] is False and code == 1
    assert all(not math.isnan(e["values"]["sm"]) for v in doc["verdicts"] for e in v["metrics"])


def test_validated_claims_are_recognised_by_type_not_by_a_marker_key():
    doc = paper_check.load_claims(ROOT / "paper_check" / "claims.yaml")
    assert isinstance(doc, paper_check.ValidatedClaims)
    assert paper_check.validate_claims(doc) is doc
    assert not any(k.startswith("_") for k in doc)
    raw = yaml.safe_load((ROOT / "paper_check" / "claims.yaml").read_text())
    raw["_validated"] = True  # the old marker no longer bypasses validation
    with pytest.raises(paper_check.InputError, match="_validated"):
        paper_check.validate_claims(raw)


def test_the_claims_structure_has_one_source():
    """The schema alone says which keys exist (the code once allowed a top-level 'data' the schema rejects)."""
    doc = shipped_claims()
    doc["data"] = "paper"
    with pytest.raises(paper_check.InputError, match="'data' was unexpected"):
        paper_check.validate_claims(doc, name="claims.yaml")
    src = (Path(paper_check.__file__).with_name("inputs.py")).read_text()
    assert "_TOP_KEYS" not in src and "_CLAIM_KEYS" not in src and "_RELATION_KEYS" not in src
