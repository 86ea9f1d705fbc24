"""The claims' judged content against its committed fingerprint (paper_check/claims.lock.json), and
the code and config the verdicts record (paper_check.made_by): fast, in process.

Each attack of the claims file (an operator turned round with its recorded status, a threshold
from 0.5 m to 50 m, a recorded status changed) is refused with exit 2, naming the claim and the
field; a change recorded with ``--record-claims --reason`` is accepted, carried by the verdicts
JSON and shown on the report's first screen.
"""

import csv
import json
import shutil
from pathlib import Path

import pytest

import paper_check
from paper_check import fingerprint
from paper_check.cli import main

ROOT = Path(__file__).resolve().parents[1]
CLAIMS = ROOT / "paper_check" / "claims.yaml"
LOCK = ROOT / "paper_check" / "claims.lock.json"
SUMMARY = ROOT / "reference" / "tables" / "summary.csv"  # the default run's summary (saturation entries skipped)
CONFIG = ROOT / "config" / "config.yaml"


@pytest.fixture
def paper(tmp_path, monkeypatch):
    """A checkout-like paper_check/ (claims, lock, __init__.py: the lock is required) in tmp_path, the cwd."""
    d = tmp_path / "paper_check"
    d.mkdir()
    shutil.copy2(CLAIMS, d / "claims.yaml")
    shutil.copy2(LOCK, d / "claims.lock.json")
    (d / "__init__.py").write_text("")
    monkeypatch.chdir(tmp_path)
    return d / "claims.yaml"


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) >= 1, old
    path.write_text(text.replace(old, new, 1))


#: the attacks of the issue, each with the first line of the refusal it must give
POSITION_OP = (
    '    relation: {lhs: afhsm, op: "<", rhs: sm}\n    expected: not_reproduced\n    reason: >\n      The size',
    '    relation: {lhs: afhsm, op: ">", rhs: sm}\n    expected: reproduced\n    reason: >\n      The size',
)
BOUND_50 = (
    'relation: {lhs: [sm, afhsm], op: "<", rhs: 0.5, unit: m}',
    'relation: {lhs: [sm, afhsm], op: "<", rhs: 50, unit: m}',
)
ENERGY_EXPECTED = (
    "    metrics: [energy]\n    context_metrics: [work, energy_x, energy_y, energy_theta]\n"
    '    scenarios: [triangle, convex]\n    relation: {lhs: afhsm, op: "<", rhs: sm}\n    expected: reproduced',
    "    metrics: [energy]\n    context_metrics: [work, energy_x, energy_y, energy_theta]\n"
    '    scenarios: [triangle, convex]\n    relation: {lhs: afhsm, op: "<", rhs: sm}\n'
    "    expected: {triangle: not_reproduced}\n    reason: {triangle: on purpose}\n    evidence: {triangle: none}",
)
ATTACKS = {
    "op": (POSITION_OP, "errors-position field 'op' is '>' but the recorded fingerprint has '<'"),
    "threshold": (BOUND_50, "bounded-position field 'rhs' is 50.0 but the recorded fingerprint has 0.5"),
    "expected": (
        ENERGY_EXPECTED,
        "energy field 'expected.triangle' is 'not_reproduced' but the recorded fingerprint has 'reproduced'",
    ),
}


def _evaluate(claims, out, *extra, summary=SUMMARY):
    return main(
        ["--summary", str(summary), "--claims", str(claims), "--config", str(CONFIG), "--json", str(out), *extra]
    )


def _position_reversed_summary(tmp_path) -> Path:
    """The default run's summary with AFHSM's rms position errors set to twice SM's on both paths:
    constructed data on which the turned-round errors-position (POSITION_OP) clearly holds, under the
    numerical rule and the practical band alike, whatever the committed run's ratios are."""
    with SUMMARY.open(newline="") as fh:
        reader = csv.DictReader(fh)
        cols, rows = reader.fieldnames, list(reader)
    sm = {r["scenario"]: r for r in rows if r["controller"] == "sm"}
    for r in rows:
        if r["controller"] == "afhsm":
            for m in ("rmse_x", "rmse_y"):
                r[m] = repr(2.0 * float(sm[r["scenario"]][m]))
    path = tmp_path / "summary_position_reversed.csv"
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return path


def test_the_committed_lock_is_the_committed_claims():
    """Passes on the committed pair; the same check fails on a copy that differs (next test)."""
    doc = paper_check.load_claims(CLAIMS)
    got = fingerprint.verify(doc, CLAIMS)
    assert got is not None and got["fingerprint"] == fingerprint.fingerprint(doc)["fingerprint"]
    lock = fingerprint.read_lock(LOCK)
    assert [c["id"] for c in doc["claims"]] == list(lock["claims"])
    assert lock["changes"] == [] or lock["fingerprint"] != lock["original"]


@pytest.mark.parametrize("attack", sorted(ATTACKS))
def test_the_committed_lock_refuses_an_edited_copy(paper, attack):
    (old, new), message = ATTACKS[attack]
    _edit(paper, old, new)
    doc = paper_check.load_claims(paper)  # still a valid claims file: only the fingerprint catches it
    with pytest.raises(paper_check.InputError) as err:
        fingerprint.verify(doc, paper)
    assert message in str(err.value) and "paper_check/claims.lock.json" in str(err.value)
    assert "--record-claims --reason" in str(err.value)


@pytest.mark.parametrize("attack", sorted(ATTACKS))
def test_paper_check_exits_2_on_an_edited_claims_file(paper, attack, capsys, tmp_path):
    (old, new), message = ATTACKS[attack]
    out = tmp_path / "out.json"
    out.write_text("{}")  # a stale JSON is removed, so no gate can read it
    _edit(paper, old, new)
    assert _evaluate(paper, out) == 2
    err = capsys.readouterr().err
    assert err.startswith("paper-check: error: ") and message in err and "Traceback" not in err
    assert not out.exists()


def test_a_recorded_change_is_accepted_carried_and_shown(paper, capsys, tmp_path):
    """The attack made deliberate: errors-position turned round (op '>' with expected reproduced),
    recorded with its reason; it passes, and the JSON, the gate and the first screen say so."""
    _edit(paper, *POSITION_OP)
    assert main(["--record-claims", "--claims", str(paper)]) == 2  # no reason
    assert "--reason" in capsys.readouterr().err
    reason = "test: errors-position judged the other way round on purpose"
    assert main(["--record-claims", "--claims", str(paper), "--reason", reason]) == 0
    assert "errors-position op" in capsys.readouterr().out
    lock = json.loads((paper.parent / "claims.lock.json").read_text())
    committed = json.loads(LOCK.read_text())  # its own change log (the practical band's recorded fields) comes first
    assert lock["original"] == committed["original"] and committed["fingerprint"] != lock["fingerprint"]
    assert lock["changes"] == [
        *committed["changes"],
        {
            "reason": reason,
            # expected_practical follows expected where the claim records no practical status of its own
            "fields": {
                "errors-position": [
                    "op",
                    "expected.triangle",
                    "expected.convex",
                    "expected_practical.triangle",
                    "expected_practical.convex",
                ]
            },
            "fingerprint": lock["fingerprint"],
        },
    ]
    # recording again changes nothing
    assert main(["--record-claims", "--claims", str(paper), "--reason", "nothing new here at all"]) == 0
    assert json.loads((paper.parent / "claims.lock.json").read_text()) == lock
    out = tmp_path / "out.json"
    capsys.readouterr()
    assert _evaluate(paper, out, summary=_position_reversed_summary(tmp_path)) == 0
    shown = capsys.readouterr().out
    assert "Claims changed deliberately since the paper's record (paper_check/claims.lock.json): " in shown
    assert reason in shown
    doc = json.loads(out.read_text())
    assert doc["claims_lock"]["changes"] == lock["changes"] and doc["inputs"]["claims_lock"]["path"] == (
        "paper_check/claims.lock.json"
    )
    assert {v["status"] for v in doc["verdicts"] if v["claim"] == "errors-position"} == {"reproduced"}
    assert main(["--gate", str(out)]) == 0
    from afhsm.render.html import render
    from afhsm.report.page import verdicts_section

    html = render("verdicts.html.j2", verdicts=verdicts_section(doc))
    first = html[: html.index("<table")]  # before the first table: the first screen's banner
    assert "Claims changed." in first and reason in first and "errors-position: op" in first


def test_the_unchanged_claims_show_no_change(paper, tmp_path, capsys):
    from afhsm.render.html import render
    from afhsm.report.page import verdicts_section

    # a lock recorded afresh is its own original record, with an empty change log (the committed
    # lock carries the practical band's recorded change, shown by the previous test)
    (paper.parent / "claims.lock.json").unlink()
    assert main(["--record-claims", "--claims", str(paper), "--reason", "a fresh original record"]) == 0
    capsys.readouterr()
    out = tmp_path / "out.json"
    assert _evaluate(paper, out) == 0
    doc = json.loads(out.read_text())
    assert doc["claims_lock"]["changes"] == [] and "Claims changed" not in capsys.readouterr().out
    assert "Claims changed" not in render("verdicts.html.j2", verdicts=verdicts_section(doc))


def test_a_lock_edited_by_hand_is_refused(paper, capsys, tmp_path):
    lock_p = paper.parent / "claims.lock.json"
    lock = json.loads(lock_p.read_text())
    lock["claims"]["errors-position"]["fields"]["op"] = ">"  # the lock made to agree with an edited claims file
    lock_p.write_text(json.dumps(lock))
    _edit(paper, *POSITION_OP)
    assert _evaluate(paper, tmp_path / "o.json") == 2
    assert "sha256 of errors-position is not the one of its recorded fields" in capsys.readouterr().err
    # with every hash made consistent, the log must still say why the lock left the original
    doc = paper_check.load_claims(paper)
    fp = fingerprint.fingerprint(doc)
    lock.update(fingerprint=fp["fingerprint"], document=fp["document"], claims=fp["claims"], changes=[])
    lock_p.write_text(json.dumps(lock))
    assert _evaluate(paper, tmp_path / "o.json") == 2
    assert "no change is recorded in 'changes'" in capsys.readouterr().err


def test_the_paper_claims_need_their_lock(paper, capsys, tmp_path):
    (paper.parent / "claims.lock.json").unlink()
    assert _evaluate(paper, tmp_path / "o.json") == 2
    assert "its fingerprint paper_check/claims.lock.json is missing" in capsys.readouterr().err


def test_another_claims_file_without_a_lock_is_judged_unlocked(tmp_path, monkeypatch):
    """A study's or a test's own claims file (not paper_check/claims.yaml) needs no lock."""
    monkeypatch.chdir(tmp_path)
    shutil.copy2(CLAIMS, tmp_path / "claims.yaml")
    _edit(tmp_path / "claims.yaml", *POSITION_OP)
    assert _evaluate(tmp_path / "claims.yaml", tmp_path / "o.json", summary=_position_reversed_summary(tmp_path)) == 0
    doc = json.loads((tmp_path / "o.json").read_text())
    assert "claims_lock" not in doc and "claims_lock" not in doc["inputs"]


def test_a_verdicts_json_stripped_of_its_lock_fails_the_gate(paper, capsys, tmp_path):
    out = tmp_path / "out.json"
    assert _evaluate(paper, out) == 0
    doc = json.loads(out.read_text())
    del doc["inputs"]["claims_lock"], doc["claims_lock"]
    out.write_text(json.dumps(doc))
    assert main(["--gate", str(out)]) == 2
    assert "claims_lock" in capsys.readouterr().err


# ----------------------------------------------------------------------- what made the verdicts
def _spec(root: Path) -> str:
    return json.dumps({"roots": {"afhsm": str(root)}, "rules": {"simulate": ["afhsm.plant"]}})


def test_the_gate_refuses_verdicts_made_by_other_code(paper, capsys, tmp_path):
    """A module the recorded rule's code hash covers, edited after the check: exit 2, the rule,
    both hashes and the command that makes them agree named."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "plant.py").write_text("X = 1\n")
    out = tmp_path / "out.json"
    assert _evaluate(paper, out, "--made-by", _spec(pkg)) == 0
    was = json.loads(out.read_text())["made_by"]["code"]["rules"]["simulate"]["hash"]
    assert main(["--gate", str(out)]) == 0
    capsys.readouterr()
    (pkg / "plant.py").write_text("X = 2\n")
    assert main(["--gate", str(out)]) == 2
    err = capsys.readouterr().err
    from paper_check.made_by import compute

    now = compute({"roots": {"afhsm": str(pkg)}, "rules": {"simulate": ["afhsm.plant"]}}, CONFIG)
    got = now["code"]["rules"]["simulate"]["hash"]
    assert was != got
    assert f"rule simulate code hash {was} recorded, {got} in this checkout" in err
    assert "snakemake --cores 2 --forcerun simulate" in err


def test_a_run_made_with_another_config_is_refused(paper, capsys, tmp_path):
    run = tmp_path / "triangle_sm.json"
    run.write_text(json.dumps({"meta": {"config_hash": "0123456789abcdef"}}))
    from paper_check.made_by import config_hash_of

    assert _evaluate(paper, tmp_path / "o.json", "--runs", str(run)) == 2
    err = capsys.readouterr().err
    assert "was made with config hash 0123456789abcdef" in err and config_hash_of(CONFIG) in err


def test_the_gate_refuses_verdicts_whose_config_files_changed(paper, capsys, tmp_path):
    """--config-sources (the pipeline's): the config files of the run must still give the config judged."""
    judged, source = tmp_path / "config.yaml", tmp_path / "source.yaml"
    shutil.copy2(CONFIG, judged)
    shutil.copy2(CONFIG, source)
    sources = json.dumps({"files": [str(source)], "overrides": {}})
    out = tmp_path / "out.json"
    assert main(["--summary", str(SUMMARY), "--claims", str(paper), "--config", str(judged), "--json", str(out),
                 "--config-sources", sources]) == 0  # fmt: skip
    assert json.loads(out.read_text())["made_by"]["config_sources"]["files"] == [str(source)]
    assert main(["--gate", str(out)]) == 0
    capsys.readouterr()
    from paper_check.made_by import config_hash_of, sources_hash

    was = config_hash_of(judged)
    _edit(source, "uncertainty: 0.6", "uncertainty: 0.5")
    now = sources_hash({"files": [str(source)], "overrides": {}})
    assert main(["--gate", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"made with config hash {was}" in err and f"give {now} now" in err and "snakemake --cores 2" in err
    # and a check whose config files do not give the config it judges is refused
    assert main(["--summary", str(SUMMARY), "--claims", str(paper), "--config", str(judged), "--json", str(out),
                 "--config-sources", sources]) == 2  # fmt: skip
    assert f"has config hash {was}, but the config files of this run" in capsys.readouterr().err
