"""Results know what made them, end to end: ``snakemake --touch`` after a code or a config change.

The small configuration's finished run (.test/config/config.yaml, the session fixture
``full_run`` that tests/test_pipeline.py checks: its whole DAG, results/paper_check.json and
what made it included) is not run again here; copies of that finished folder are attacked:

* a code edit (src/afhsm/physics/model.py), then ``snakemake --touch``: refused (exit 1, nothing
  touched, the rules named); the gate refuses the results (exit 2), naming the rule and both
  code hashes and the ``--forcerun`` command; ``--touch --no-hooks`` is refused too;
* a config change (``--configfile rate500.yaml``), then ``--touch``: refused naming both config
  hashes; results/config.yaml keeps the config the results were made with, the next dry run
  with the same --configfile lists every job, and nothing certifies rate 500;
* results/config.yaml remade for rate 500 while the runs are not: ``--touch`` is refused
  (the runs' meta names another config hash) and the gate refuses the verdicts.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.test_pipeline import RUN_CONFIG, _env, dry_run_jobs, moved_copy, snakemake

pytestmark = pytest.mark.slow

TARGET = "results/paper_check.json"


@pytest.fixture(scope="module")
def verdicts_run(full_run):
    """The finished .test run, and {rule: count} of the jobs that make TARGET in it from nothing."""
    work, res, _ = full_run
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return work, dry_run_jobs(work, TARGET, "--forceall", "--configfile", RUN_CONFIG)


def _gate(work: Path):
    return subprocess.run(
        [sys.executable, "-m", "paper_check", "--gate", TARGET], cwd=work, capture_output=True, text=True, env=_env()
    )


def _mtimes(work: Path) -> dict:
    return {p: p.stat().st_mtime_ns for p in sorted((work / "results").rglob("*")) if p.is_file()}


def _touch(work: Path, *configfiles, extra=()):
    return snakemake(
        work, "--cores", "1", "--touch", *extra, TARGET, "--configfile", RUN_CONFIG, *configfiles, check=False
    )


def test_the_verdicts_record_the_code_of_every_rule_upstream(verdicts_run):
    work, upstream = verdicts_run
    made = json.loads((work / TARGET).read_text())["made_by"]
    ran = set(upstream) - {"all"}
    assert set(made["code"]["rules"]) == ran - {"effective_config"}  # effective_config runs no project code
    assert made["code"]["roots"] == {"afhsm": "src/afhsm", "paper_check": "paper_check"}
    run = json.loads((work / "results/sim/triangle_sm.json").read_text())
    assert made["config_hash"] == run["meta"]["config_hash"]
    assert _gate(work).returncode == 0


def test_touch_after_a_code_edit_is_refused_and_the_gate_names_both_hashes(verdicts_run, tmp_path, monkeypatch):
    work, _ = verdicts_run
    moved = moved_copy(work, tmp_path / "moved")
    with open(moved / "src/afhsm/physics/model.py", "a") as fh:
        fh.write("\n# edited\n")
    before = _mtimes(moved)
    res = _touch(moved)
    assert res.returncode == 1
    assert "snakemake --touch refused" in res.stderr and "simulate" in res.stderr
    assert _mtimes(moved) == before  # nothing touched
    assert "simulate" in dry_run_jobs(moved, TARGET, "--configfile", RUN_CONFIG)
    res = _touch(moved, extra=("--no-hooks",))
    assert res.returncode == 1 and "--touch --no-hooks refused" in res.stderr
    assert _mtimes(moved) == before
    # the gate: the recorded hash of rule simulate against the checkout's
    from paper_check.made_by import compute

    made = json.loads((moved / TARGET).read_text())["made_by"]
    monkeypatch.chdir(moved)
    now = compute(made["code"], "results/config.yaml")["code"]["rules"]
    gate = _gate(moved)
    assert gate.returncode == 2, gate.stdout + gate.stderr
    first = gate.stderr.splitlines()[0]
    rule = next(n for n in sorted(made["code"]["rules"]) if made["code"]["rules"][n]["hash"] != now[n]["hash"])
    assert f"rule {rule} code hash {made['code']['rules'][rule]['hash']} recorded, {now[rule]['hash']}" in first
    assert "snakemake --cores 2 --forcerun" in first and "simulate" in first


def test_a_code_edit_of_the_check_itself_is_refused_until_it_is_rerun(verdicts_run, tmp_path):
    """A module only paper-check imports: the touch is refused, the gate refuses, and the run that
    the messages name (the rule reruns: Snakemake saw its code change) makes them agree."""
    work, _ = verdicts_run
    moved = moved_copy(work, tmp_path / "moved")
    with open(moved / "paper_check/render.py", "a") as fh:
        fh.write("\n# edited\n")
    assert _touch(moved).returncode == 1
    gate = _gate(moved)
    assert gate.returncode == 2 and "rule paper_check code hash" in gate.stderr, gate.stderr
    assert set(dry_run_jobs(moved, TARGET, "--configfile", RUN_CONFIG)) == {"paper_check"}
    snakemake(moved, "--cores", "1", TARGET, "--configfile", RUN_CONFIG)
    assert _gate(moved).returncode == 0


def test_touch_after_a_config_change_is_refused_naming_both_config_hashes(verdicts_run, tmp_path):
    work, _ = verdicts_run
    moved = moved_copy(work, tmp_path / "moved")
    (moved / "rate500.yaml").write_text("control:\n  rate_hz: 500\n")
    config = (moved / "results/config.yaml").read_bytes()
    made = json.loads((moved / TARGET).read_text())["made_by"]
    before = _mtimes(moved)
    res = _touch(moved, "rate500.yaml")
    assert res.returncode == 1
    assert f"config hash {made['config_hash']} recorded in results/config.yaml" in res.stderr
    assert _mtimes(moved) == before and (moved / "results/config.yaml").read_bytes() == config
    jobs = dry_run_jobs(moved, TARGET, "--configfile", RUN_CONFIG, "rate500.yaml")
    assert {"effective_config", "simulate", "paper_check"} <= set(jobs)
    # the results are what they say: made with rate 1000, and the gate certifies only that
    assert "rate_hz: 1000" in config.decode() and _gate(moved).returncode == 0
    # results/config.yaml remade for 500 Hz while the runs are not: the touch and the gate refuse
    snakemake(moved, "--cores", "1", "results/config.yaml", "--configfile", RUN_CONFIG, "rate500.yaml")
    res = _touch(moved, "rate500.yaml")
    assert res.returncode == 1 and f"made with config hash {made['config_hash']}" in res.stderr, res.stderr
    gate = _gate(moved)
    assert gate.returncode == 2 and "input 'config' results/config.yaml changed after the check" in gate.stderr


def test_touch_after_an_edit_of_the_runs_config_file_is_refused_and_the_gate_names_both_hashes(verdicts_run, tmp_path):
    """A value of the run's own --configfile changed: the touch is refused, and the gate, which merges
    the run's recorded config files again, refuses the results naming both config hashes."""
    work, _ = verdicts_run
    moved = moved_copy(work, tmp_path / "moved")
    made = json.loads((moved / TARGET).read_text())["made_by"]
    assert made["config_sources"] == {"files": ["config/config.yaml", RUN_CONFIG], "overrides": {}}
    tiny = moved / RUN_CONFIG
    assert "draws_per_level: 4" in tiny.read_text()
    tiny.write_text(tiny.read_text().replace("draws_per_level: 4", "draws_per_level: 3"))
    res = _touch(moved)
    assert res.returncode == 1 and f"config hash {made['config_hash']} recorded" in res.stderr, res.stderr
    gate = _gate(moved)
    assert gate.returncode == 2
    first = gate.stderr.splitlines()[0]
    assert f"made with config hash {made['config_hash']}" in first and f"config/config.yaml, {RUN_CONFIG}" in first
    assert f"snakemake --cores 2 --configfile {RUN_CONFIG}" in first
