"""The warm-up before the fan-out (workflow/rules/kernels.smk, :mod:`afhsm.engine.warmup`).

* The DAG: every job whose shell runs the project's code (``afhsm``, ``paper-check``, ``python``,
  a notebook through ``jupytext``; not ``provenance``, which calls no compiled function) has the warm-up's marker ``results/kernels.json`` as an input,
  so numba compiles each kernel once, in the warm-up, before the jobs that load it.  Read from
  ``snakemake -n -p --forceall`` of the ``.test`` configuration; the check fails on a copy of the
  workflow with one rule's marker dropped, and on a dry-run listing with one job's marker taken out.
* The warm-up itself: what it records (the cache key, numba's target, each cached function's
  signatures; no timings or paths) and that a second call compiles nothing (everything loaded).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
KERNELS = "results/kernels.json"
#: the programs that run the project's code (and so load, or compile, its numba kernels)
PROJECT_PROGRAMS = {"afhsm", "paper-check", "jupytext", "python", "python3"}
_ASSIGNMENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=\S*$")


def dry_run_jobs(text: str) -> list[dict]:
    """The jobs of ``snakemake -n -p`` output: ``{"rule", "inputs", "shell"}`` each."""
    jobs = []
    for block in re.split(r"(?m)^\[[^\]\n]+\]\n", text)[1:]:
        m = re.match(r"(?:local)?rule (\w+):\n", block)
        if not m:
            continue
        inp = re.search(r"(?m)^    input: (.*)$", block)
        shell = block.split("Shell command: ", 1)[1] if "Shell command: " in block else ""
        jobs.append({"rule": m.group(1), "inputs": inp.group(1).split(", ") if inp else [], "shell": shell.strip()})
    return jobs


def programs(shell: str) -> list[str]:
    """The programs a shell command starts: the first word of each ``&&`` / ``;`` / ``|`` part,
    after its ``VAR=value`` assignments (the quoted text of effective_config's printf is one word)."""
    out = []
    for part in re.split(r"\s*(?:&&|\|\||;|\|)\s*", shell.split("\n", 1)[0]):
        words = [w for w in part.split() if not _ASSIGNMENT.match(w)]
        if words:
            out.append(words[0])
    return out


#: runs the project's code but calls no compiled function: ``afhsm report provenance`` reads versions
#: (the ufuncs an import of afhsm compiles are compiled by Snakemake's own process, building the DAG)
NO_KERNEL = {"provenance"}


def missing_warmup(jobs: list[dict]) -> list[str]:
    """The rules of the jobs that run the project's code without the warm-up's marker as an input
    (the warm-up itself and :data:`NO_KERNEL` excepted); a DAG without the warm-up job misses it everywhere."""
    runs = [j for j in jobs if PROJECT_PROGRAMS & set(programs(j["shell"])) and j["rule"] not in NO_KERNEL]
    if not any(j["rule"] == "compile_kernels" for j in jobs):
        return sorted({j["rule"] for j in runs})
    return sorted({j["rule"] for j in runs if j["rule"] != "compile_kernels" and KERNELS not in j["inputs"]})


def _dry_run(snakefile: Path, workdir: Path) -> str:
    workdir.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(TEST_CONFIG, workdir / "tiny.yaml")
    env = {k: v for k, v in __import__("os").environ.items() if k != "PYTHONPATH"}
    env["PATH"] = str(Path(sys.executable).parent) + ":" + env.get("PATH", "")
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(snakefile), "--directory", str(workdir)]
        + ["--cores", "2", "-n", "-p", "--forceall", "--configfile", "tiny.yaml"],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        cwd=workdir,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return res.stdout + res.stderr


@pytest.fixture(scope="module")
def dag(tmp_path_factory) -> list[dict]:
    """The jobs of the whole ``.test`` DAG (forced dry run in an empty working folder)."""
    return dry_run_jobs(_dry_run(ROOT / "Snakefile", tmp_path_factory.mktemp("dag")))


@pytest.mark.slow
def test_every_job_that_runs_project_code_waits_for_the_warmup(dag):
    rules = [j["rule"] for j in dag]
    assert rules.count("compile_kernels") == 1
    warm = next(j for j in dag if j["rule"] == "compile_kernels")
    assert warm["inputs"] == ["results/config.yaml"] and programs(warm["shell"]) == ["afhsm"]
    project = [j for j in dag if PROJECT_PROGRAMS & set(programs(j["shell"]))]
    # the parse found the DAG: the kernel jobs, the figures, the report, the notebooks, the gate
    assert {
        "simulate",
        "multiverse_shard",
        "robustness_shard",
        "figures_triangle",
        "report",
        "notebook",
        "provenance",
    } <= {j["rule"] for j in project}
    assert len(project) >= 50, len(project)
    assert missing_warmup(dag) == []
    assert KERNELS not in next(j for j in dag if j["rule"] == "provenance")["inputs"]  # a config change keeps it
    # what runs no project code needs no warm-up: the config's printf, and `all` (no shell)
    assert {j["rule"] for j in dag if not PROJECT_PROGRAMS & set(programs(j["shell"]))} == {"effective_config", "all"}


@pytest.mark.slow
def test_the_check_fails_on_a_listing_with_one_marker_taken_out(dag):
    """Constructed from the real listing: one job's marker dropped, or the warm-up job gone."""
    cut = [dict(j) for j in dag]
    victim = next(j for j in cut if j["rule"] == "theory")
    victim["inputs"] = [f for f in victim["inputs"] if f != KERNELS]
    assert missing_warmup(cut) == ["theory"]
    gone = [j for j in dag if j["rule"] != "compile_kernels"]
    assert "simulate" in missing_warmup(gone) and "report" in missing_warmup(gone)


@pytest.mark.slow
def test_the_check_fails_on_a_workflow_with_a_rule_without_the_marker(tmp_path):
    """A copy of the workflow whose rule ``theory`` lost its ``kernels=kernels_done()`` input: the DAG
    check names it, and only it (the rest of the checkout is linked, not copied)."""
    copy = tmp_path / "checkout"
    copy.mkdir()
    shutil.copy2(ROOT / "Snakefile", copy / "Snakefile")
    shutil.copytree(ROOT / "workflow", copy / "workflow")
    for name in ("src", "config", "paper_check", "notebooks", "reference"):
        (copy / name).symlink_to(ROOT / name)
    smk = copy / "workflow" / "rules" / "robustness.smk"
    text = smk.read_text()
    rule = text.index("rule theory:")
    end = text.index("\nrule ", rule)
    body = text[rule:end]
    assert body.count("        kernels=kernels_done(),\n") == 1
    smk.write_text(text[:rule] + body.replace("        kernels=kernels_done(),\n", "") + text[end:])
    jobs = dry_run_jobs(_dry_run(copy / "Snakefile", tmp_path / "work"))
    assert missing_warmup(jobs) == ["theory"]


def test_the_parse_reads_programs_and_inputs():
    text = (
        "Building DAG of jobs...\n[Thu Dec 24 14:20:03 2026]\nlocalrule effective_config:\n"
        "    output: results/config.yaml\n    jobid: 2\nShell command: printf '%s' 'controllers:\n"
        "  - afhsm && python\n' > results/config.yaml\n\n[Thu Dec 24 14:20:03 2026]\nrule notebook:\n"
        "    input: notebooks/errata.py, results/config.yaml, results/kernels.json\n"
        "Shell command: AFHSM_CONFIG=results/config.yaml MPLBACKEND=x jupytext --to ipynb a.py && "
        "jupyter nbconvert a.ipynb\n\n[Thu Dec 24 14:20:03 2026]\nrule paper_check_gate:\n"
        "    input: results/paper_check.json\nShell command: cat x; paper-check --gate y 2>&1 | tee z\n"
    )
    jobs = dry_run_jobs(text)
    assert [j["rule"] for j in jobs] == ["effective_config", "notebook", "paper_check_gate"]
    assert programs(jobs[0]["shell"]) == ["printf"]
    assert programs(jobs[1]["shell"]) == ["jupytext", "jupyter"]
    assert programs(jobs[2]["shell"]) == ["cat", "paper-check", "tee"]
    assert jobs[1]["inputs"][-1] == KERNELS
    # no warm-up job in the listing: every job running project code misses it
    assert missing_warmup(jobs) == ["notebook", "paper_check_gate"]
    jobs.append({"rule": "compile_kernels", "inputs": ["results/config.yaml"], "shell": "afhsm kernels compile"})
    assert missing_warmup(jobs) == ["paper_check_gate"]


@pytest.mark.slow
def test_the_warmup_records_what_it_compiled_for_and_a_second_call_compiles_nothing(tmp_path):
    """The record: cache key, target, every cached function's signatures (the closed-loop kernel,
    the kernel on lanes, the a priori pass, the model's functions); no path, no timing.  After it,
    everything the warm-up calls is compiled or loaded in this process: a second call compiles
    nothing more and holds the same signatures."""
    from afhsm.engine import warmup
    from afhsm.numerics import _numba_cache

    out = tmp_path / "kernels.json"
    assert warmup.main(["--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["cache_key"] == _numba_cache.source_digest() and doc["numba_target"] == _numba_cache.target()
    assert list(doc["kernels"]) == list(warmup.ENTRY_POINTS) and all(doc["kernels"].values())
    for name in ("engine._kernel.run_one", "engine._lanes._run_chunks", "engine._design.bounds_along_cut"):
        assert doc["kernels"][name], name
    assert str(tmp_path) not in out.read_text() and str(ROOT) not in out.read_text()
    first = {k: v["compiled"] for k, v in warmup.warm().items()}
    again = warmup.warm()
    assert {k: v["compiled"] for k, v in again.items()} == first  # the second call compiled nothing
    assert {k: again[k]["signatures"] for k in warmup.ENTRY_POINTS} == doc["kernels"]
    # the record does not depend on the cache's state: a second main writes the same bytes
    out2 = tmp_path / "again.json"
    assert warmup.main(["--out", str(out2)]) == 0 and out2.read_bytes() == out.read_bytes()


def test_the_second_process_s_stand_in_design_gives_the_kernel_on_lanes_the_run_s_types():
    """The warm-up's second process compiles the kernel on lanes on a stand-in design, beside the a
    priori pass: it must hand the kernel the argument types the run's own design gives, or the first
    process compiles it again (``warm`` raises then, but only on a cold cache).  Checked on the
    types numba dispatches on, each controller; and the stand-in is not the design (its gains differ)."""
    import numba

    from afhsm.engine import _lanes, warmup
    from afhsm.engine.batch import batch_args
    from afhsm.engine.simulate import Setup
    from afhsm.physics.controllers import CONTROLLERS

    cfg = warmup._config(None)
    stand_in = warmup._stand_in_design(cfg)
    factors = [[1.0, 1.0, 1.0], [1.1, 0.9, 1.2]]

    def types(setup):
        inputs, out = batch_args(setup, factors)
        args = inputs.arguments(_lanes._run_chunks, every=1, rngs=None, **out._asdict())
        return [numba.typeof(a) for a in args]

    for controller in CONTROLLERS:
        real = Setup.build(warmup._NAME, controller, cfg)
        stand = Setup.build(warmup._NAME, controller, cfg, design=stand_in)
        assert types(stand) == types(real), controller
    assert not np.array_equal(stand_in["sm"], real.design["sm"])
    # and the comparison can fail: a writable copy of an array the kernel reads read-only
    inputs, out = batch_args(real, factors)
    args = inputs.arguments(_lanes._run_chunks, every=1, rngs=None, **out._asdict())
    changed = [a.copy() if isinstance(a, np.ndarray) and not a.flags.writeable else a for a in args]
    assert [numba.typeof(a) for a in changed] != types(real)


def test_the_warmup_raises_when_the_kernel_on_lanes_was_compiled_twice():
    """``warm``'s check after loading what the second process compiled: a miss (this process compiled
    the kernel on lanes again) raises, naming the stand-in; only hits, or no cache, pass."""
    from types import SimpleNamespace

    from afhsm.engine import warmup

    warmup._check_loaded(SimpleNamespace(_cache_misses={}))
    warmup._check_loaded(SimpleNamespace(_cache_misses={"sig": 0}))
    warmup._check_loaded(None)  # no cache: nothing was loaded or could be
    with pytest.raises(RuntimeError, match=r"compiled 1 signature\(s\) again .*_stand_in_design"):
        warmup._check_loaded(SimpleNamespace(_cache_misses={"sig": 1}))


def test_without_a_writable_cache_the_warmup_compiles_nothing_and_says_so(tmp_path):
    """No cache folder can be written (numba's cache off): nothing compiled here would reach a job, so
    the warm-up writes its record (``cached`` false, no kernels) at once and says why, instead of
    compiling every kernel for nothing and failing on the signatures it cannot list."""
    (tmp_path / "a-file").write_text("")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "a-file" / "cache")  # below a file: cannot be created
    out = tmp_path / "kernels.json"
    code = (
        "from afhsm.engine import _kernel, _lanes, warmup\n"
        f"assert warmup.main(['--out', {str(out)!r}, '--jobs', '2']) == 0\n"
        "print('signatures', len(_kernel.run_one.signatures), len(_lanes._run_chunks.signatures))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = json.loads(out.read_text())
    assert doc["cached"] is False and doc["kernels"] == {}, doc
    assert "cache is off" in proc.stdout and "nothing compiled ahead" in proc.stdout, proc.stdout
    assert proc.stdout.splitlines()[-1] == "signatures 0 0", proc.stdout  # neither kernel was compiled
