"""End to end: the Snakemake pipeline in a scratch working directory.

The paper's own setting (with a tiny robustness sweep) runs in about a minute on two
cores, so the end-to-end test runs it, in a checkout-like copy of the repository (as a
reviewer has it), and checks the recorded verdicts; copies of that finished folder
serve the moved-run and code-tracking tests (dry runs only).  A short configuration
serves the resume and bad-config tests.
"""

import contextlib
import fcntl
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
#: the pipeline runs in fresh processes (minutes): the full tier only
pytestmark = pytest.mark.slow

SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile")]


def _env(extra=None):
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.update(extra or {})
    return env


def snakemake(workdir, *args, timeout=600, check=True, env=None):
    """Snakemake in ``workdir``: with its own Snakefile when it is a checkout, else ROOT's."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    own = workdir / "Snakefile"
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "-s",
        str(own if own.is_file() else ROOT / "Snakefile"),
        "--directory",
        str(workdir),
        *args,
    ]
    with holding(workdir):
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=_env(env), cwd=workdir)
    if check and res.returncode != 0:
        raise AssertionError(
            f"snakemake {' '.join(args)} failed ({res.returncode}):\n{res.stdout[-4000:]}\n{res.stderr[-4000:]}"
        )
    return res


def _short_config(tmp_path) -> Path:
    """Both paper scenarios cut to three waypoints (~14 s), 500 Hz: the same DAG in seconds."""
    cfg = {
        "scenarios": {
            "triangle": {"waypoints": [[0, 0], [5, 5], [10, 0]]},
            "convex": {"waypoints": [[0, 0], [5, 0], [5, 5]]},
        },
        "control": {"rate_hz": 500},
    }
    p = tmp_path / "short.yaml"
    p.write_text(yaml.safe_dump(cfg))
    return p


#: what a checkout holds for the pipeline (results, figures and .snakemake are made by it)
CHECKOUT = ["Snakefile", "workflow", "config", "src", "paper_check", "notebooks", "reference"]


def checkout_copy(dest: Path) -> Path:
    """A checkout-like folder: the repository's pipeline, code and data, times kept
    (numba's on-disk cache stays valid, so jobs do not recompile)."""
    dest.mkdir(parents=True, exist_ok=True)
    for name in CHECKOUT:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, symlinks=True, ignore=shutil.ignore_patterns("*.egg-info"))
        else:
            shutil.copy2(src, dest / name)
    return dest


def moved_copy(work: Path, dest: Path) -> Path:
    """``cp -a`` of a finished folder, results and Snakemake's records included."""
    with holding(work):
        subprocess.run(["cp", "-a", str(work), str(dest)], check=True)
    return dest


#: this process's depth of :func:`holding` per lock file (re-entrant: the build runs Snakemake in it)
_HELD: dict[str, int] = {}


@contextlib.contextmanager
def holding(folder):
    """Use of ``folder`` by this process alone, while it is the shared finished run (a
    ``<folder>.lock`` file beside it); for any other folder, nothing.

    On ``-n 2`` both processes take the one finished ``.test`` run (:func:`finished_test_run`).
    Reading its files needs nothing; a Snakemake start in it does (a dry run writes
    ``.snakemake/locks`` while it checks the DAG, and refuses a folder another holds), and so does
    a copy of it (which would carry those lock files away).  An exclusive ``flock`` across the
    processes, re-entrant within one.
    """
    lock = Path(folder).with_name(Path(folder).name + ".lock")
    key = str(lock)
    if not lock.is_file() or _HELD.get(key):
        _HELD[key] = _HELD.get(key, 0) + 1
        try:
            yield
        finally:
            _HELD[key] -= 1
        return
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        _HELD[key] = 1
        try:
            yield
        finally:
            _HELD[key] = 0
            fcntl.flock(fh, fcntl.LOCK_UN)


def dry_run_jobs(workdir, *args, env=None) -> dict:
    """{rule: count} of the jobs a dry run would run ({} for "Nothing to be done")."""
    res = snakemake(workdir, "--cores", "2", "-n", *args, env=env)
    out = res.stdout + res.stderr
    if "Nothing to be done" in out:
        return {}
    table = out.split("Job stats:", 1)[1].split("total", 1)[0]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", table, re.M)}


#: the catalog's small test configuration (.test/config/config.yaml): the paper's runs, the
#: studies cut to their smallest size (2 robustness levels x 4 draws, 2 Morris trajectories)
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


#: sitecustomize for the full run: each Python process a job starts records, at exit,
#: its argv and the project modules it imported (the run-time oracle for the code hashes)
IMPORT_LOGGER = """
import atexit, json, os, sys
def _record():
    mods = sorted(m for m in sys.modules if m.split(".")[0] in ("afhsm", "paper_check"))
    with open(os.path.join(os.environ["AFHSM_IMPORT_LOG"], f"{os.getpid()}.json"), "w") as fh:
        json.dump({"argv": sys.argv, "modules": mods}, fh)
if os.environ.get("AFHSM_IMPORT_LOG"):
    atexit.register(_record)
"""


#: the name of the .test configuration in the finished run's checkout (what its records name)
RUN_CONFIG = "tiny_sweep.yaml"


def finished_test_run(tmp_path_factory):
    """The whole ``.test`` DAG run once per test session in a checkout-like copy: (folder,
    Snakemake's result, seconds).

    The session fixture ``full_run`` (tests/conftest.py) calls this in each process that runs a
    test of it (this module, tests/test_made_by.py).  On ``-n 2`` the two processes share one run:
    it lives in the session's common temporary folder (the parent of each worker's own), the
    first process to arrive builds it under the folder's lock (:func:`holding`) and records
    Snakemake's result beside it, the other waits for the lock and reads the record.  So the
    tests of the finished run spread over both processes instead of queueing behind its build
    in one."""
    shared = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        shared = shared.parent  # the session's folder, above popen-gw0, popen-gw1 ...
    base = shared / "finished-test-run"
    work = base / "checkout"
    record = base / "snakemake.json"
    base.mkdir(exist_ok=True)
    (base / "checkout.lock").touch()
    with holding(work):
        if not record.is_file():
            for part in ("checkout", "site", "imports"):  # what a build that raised (a timeout) left
                shutil.rmtree(base / part, ignore_errors=True)
            _build_test_run(base, work, record)
        rec = json.loads(record.read_text())
    res = subprocess.CompletedProcess(rec["args"], rec["returncode"], rec["stdout"], rec["stderr"])
    return work, res, rec["seconds"]


def _build_test_run(base: Path, work: Path, record: Path) -> None:
    """Run the ``.test`` DAG in ``base / "checkout"`` and record Snakemake's result in ``record``."""
    checkout_copy(work)
    cfg = work / RUN_CONFIG
    shutil.copyfile(TEST_CONFIG, cfg)
    (base / "site").mkdir()
    (base / "site" / "sitecustomize.py").write_text(IMPORT_LOGGER)
    (base / "imports").mkdir()
    t0 = time.perf_counter()
    # 30 min, not the helper's 10: the whole .test DAG (212 s alone on 2 idle cores) shares the
    # cores with the other xdist worker, and took over 600 s on a loaded machine (seven sessions)
    res = snakemake(
        work,
        "--cores",
        "2",
        "--configfile",
        cfg.name,
        check=False,
        timeout=1800,
        env={"PYTHONPATH": str(base / "site"), "AFHSM_IMPORT_LOG": str(base / "imports")},
    )
    rec = {"args": res.args, "returncode": res.returncode, "stdout": res.stdout, "stderr": res.stderr}
    rec["seconds"] = time.perf_counter() - t0
    tmp = record.with_suffix(".tmp")
    tmp.write_text(json.dumps(rec))
    tmp.replace(record)


def test_full_run_produces_every_output(full_run):
    work, res, _ = full_run
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    for sc in ("triangle", "convex"):
        for ctl in ("sm", "afhsm"):
            import numpy as np

            d = np.load(work / "results" / "sim" / f"{sc}_{ctl}.npz")
            n = d["t"].shape[0]
            assert d["w"].shape == d["w_d"].shape == d["tau"].shape == (n, 3)
            assert d["tau_wheel"].shape == (n, 4)
    for k in range(3, 23):
        for ext in ("png", "pdf"):
            f = work / "figures" / f"fig{k:02d}.{ext}"
            assert f.is_file() and f.stat().st_size > 5000, f
    header = (work / "results" / "tables" / "summary.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["scenario", "controller"] and {"rmse_x", "rmse_y", "rmse_theta", "max_x"} <= set(header)
    for nb in ("walkthrough", "errata"):
        html = (work / "results" / "notebooks" / f"{nb}.html").read_text()
        assert html.count("data:image/png") >= 2, f"{nb}: the notebook's figures are missing"
    hold = (work / "results" / "robustness" / "hold_fractions.csv").read_text().splitlines()
    claims = yaml.safe_load((ROOT / "paper_check" / "claims.yaml").read_text())["claims"]
    judged = [
        c
        for c in claims
        if c.get("data", "paper") == "paper" and c.get("checkable", True) and c["id"] != "torque-saturation"
    ]  # nothing clips in the sweep: not exercised
    assert len(hold) == 1 + 2 * len(judged) * 2  # header + levels x judged entries x scenarios
    report = (work / "results" / "report.html").read_text()
    for needle in (
        "Figure 3.",
        "Figure 22.",
        "NOT REPRODUCED",
        "Assumptions and sources",
        "Errata",
        "Robustness of the claims",
        "git commit",
        "config hash",
    ):
        assert needle in report, needle


def test_verdicts_are_as_recorded(full_run):
    work, res, _ = full_run
    check = json.loads((work / "results" / "paper_check.json").read_text())
    assert check["exit_code"] == 0
    assert all(v["ok"] for v in check["verdicts"])
    assert {v["outcome"] for v in check["verdicts"]} <= {
        "passed",
        "xfail",
        "inconclusive",
        "not_checkable",
        "not_exercised",
    }
    # claims and consistency checks are counted apart; a consistency check is never reproduced
    assert sum(check["counts"].values()) == sum(v["kind"] == "claim" for v in check["verdicts"])
    assert not any(v["status"] == "reproduced" for v in check["verdicts"] if v["kind"] == "consistency")
    assert all("cause" in v for v in check["verdicts"] if v["kind"] == "claim" and v["metrics"])
    assert (work / "results" / "paper_check.passed").is_file()


def test_a_wrongly_recorded_claim_fails_the_run_and_still_writes_the_report(full_run, tmp_path):
    """End to end, a claim recorded wrongly is a failed run, not a quiet one: a claims file
    that marks a reproduced claim as a known deviation makes the run exit non-zero; the
    report, which shows why, is still written, and no paper_check.passed is left.

    The run reruns the check, the report and the gate only (``--allowed-rules``): the other 15
    jobs that read the claims file (robustness aggregate and gain map, fronts, multiverse flips
    and analysis, their figures, the reference check) keep their outputs; with them the test
    took 302 s on a loaded machine, without them 45 s.  Which jobs a claims edit reruns is
    ``test_change_in_a_moved_copy_reruns_exactly_its_dependents[claims.yaml]``'s check."""
    work, _, _ = full_run
    moved = moved_copy(work, tmp_path / "moved")
    claims = moved / "paper_check" / "claims.yaml"
    doc = yaml.safe_load(claims.read_text())
    (energy,) = [c for c in doc["claims"] if c["id"] == "energy"]
    energy.update(expected="not_reproduced", reason="wrong on purpose", evidence="none")
    claims.write_text(yaml.safe_dump(doc, sort_keys=False))
    # recorded as a deliberate change (else paper-check refuses the claims file, exit 2: tests/test_claims_lock.py)
    reason = ["--record-claims", "--reason", "energy recorded wrongly on purpose (test)"]
    subprocess.run([sys.executable, "-m", "paper_check", *reason], cwd=moved, check=True, env=_env())
    report = moved / "results" / "report.html"
    before = report.stat().st_mtime_ns
    judging = ("paper_check", "report", "paper_check_gate")
    res = snakemake(moved, "--cores", "2", "--configfile", "tiny_sweep.yaml", "--allowed-rules", *judging, check=False)
    assert res.returncode != 0
    assert "energy [triangle]" in res.stdout + res.stderr
    assert report.stat().st_mtime_ns > before  # the report shows the verdicts
    assert "Claims changed." in report.read_text()  # and, on its first screen, the recorded change
    assert not (moved / "results" / "paper_check.passed").exists()
    check = json.loads((moved / "results" / "paper_check.json").read_text())
    assert check["exit_code"] == 1 and {v["outcome"] for v in check["verdicts"] if v["claim"] == "energy"} == {"xpass"}


def test_a_doctored_verdicts_json_reaches_no_report(full_run, tmp_path):
    """Stored counts and labels are never printed: the gate and both reports recompute them
    from the recorded inputs, and a hand-edited table fails with its name."""
    work, _, _ = full_run
    moved = moved_copy(work, tmp_path / "moved")
    pc = moved / "results" / "paper_check.json"
    doc = json.loads(pc.read_text())
    doc["counts"].update(reproduced=14, not_reproduced=0)
    for v in doc["verdicts"]:
        if v["status"] == "not_reproduced":
            v["label"] = "REPRODUCED"
    pc.write_text(json.dumps(doc, indent=2))
    cmds = {
        "gate": [sys.executable, "-m", "paper_check", "--gate", "results/paper_check.json"],
        "report": [
            "afhsm", "report", "render", "--config", "results/config.yaml", "--assumptions", "config/assumptions.yaml",
            "--out", str(tmp_path / "r.html"),
        ],
        "report snakemake": ["afhsm", "report", "snakemake", "--config", "results/config.yaml", "--out", str(tmp_path / "s")],
    }  # fmt: skip
    for name, cmd in cmds.items():
        res = subprocess.run(cmd, cwd=moved, capture_output=True, text=True, env=_env())
        assert res.returncode == 2, (name, res.stdout[-500:], res.stderr[-500:])
        assert "field 'counts" in res.stderr and "Traceback" not in res.stderr, (name, res.stderr[-500:])
    assert not (tmp_path / "r.html").exists()
    # the JSON as written, but a table edited after the check: named
    subprocess.run(["cp", str(work / "results" / "paper_check.json"), str(pc)], check=True)
    summary = moved / "results" / "tables" / "summary.csv"
    summary.write_text(summary.read_text().replace("e-0", "e-1", 1))
    res = subprocess.run(cmds["gate"], cwd=moved, capture_output=True, text=True, env=_env())
    assert res.returncode == 2 and "input 'summary' results/tables/summary.csv changed after the check" in res.stderr


def test_a_run_edited_by_hand_fails_the_gate_and_the_reports(full_run, tmp_path):
    """The attack: a number changed in a run's NPZ, its mtime restored (touch -r): Snakemake sees
    nothing to do, but the gate and both reports recompute the recorded sha256 and name the file."""
    import numpy as np

    work, _, _ = full_run
    moved = moved_copy(work, tmp_path / "moved")
    npz = moved / "results" / "sim" / "convex_afhsm.npz"
    keep = tmp_path / "stamp"
    subprocess.run(["cp", "-p", str(npz), str(keep)], check=True)
    with np.load(npz) as z:
        data = dict(z)
    data["w"] = data["w"] + 1e-3
    np.savez(npz, **data)
    subprocess.run(["touch", "-r", str(keep), str(npz)], check=True)
    assert dry_run_jobs(moved, "--configfile", "tiny_sweep.yaml") == {}  # mtimes say nothing changed
    for cmd in (
        [sys.executable, "-m", "paper_check", "--gate", "results/paper_check.json"],
        ["afhsm", "report", "render", "--config", "results/config.yaml", "--assumptions", "config/assumptions.yaml",
         "--out", str(tmp_path / "r.html")],
    ):  # fmt: skip
        res = subprocess.run(cmd, cwd=moved, capture_output=True, text=True, env=_env())
        assert res.returncode == 2, (cmd[:3], res.stderr[-500:])
        assert "run results/sim/convex_afhsm.npz changed after the check" in res.stderr, res.stderr[-500:]
        assert "Traceback" not in res.stderr
    assert not (tmp_path / "r.html").exists()


def test_the_report_reads_declared_inputs_only(full_run, tmp_path):
    """Stray files of an earlier configuration next to the declared runs change nothing in the
    report; a declared run that is missing is an error naming it."""
    work, _, _ = full_run
    moved = moved_copy(work, tmp_path / "moved")
    cmd = [
        "afhsm", "report", "render", "--config", "results/config.yaml", "--assumptions", "config/assumptions.yaml",
        "--notebooks", "results/notebooks/walkthrough.html", "results/notebooks/errata.html",
    ]  # fmt: skip

    def report(out):
        res = subprocess.run([*cmd, "--out", str(out)], cwd=moved, capture_output=True, text=True, env=_env())
        return res

    assert report(tmp_path / "before.html").returncode == 0
    sim = moved / "results" / "sim"
    stray = json.loads((sim / "convex_afhsm.json").read_text())
    stray["gamma"] = [123.0, 456.0, 789.0]
    (sim / "convex_afhsm_old.json").write_text(json.dumps(stray))
    subprocess.run(["cp", str(sim / "convex_sm.npz"), str(sim / "old_sm.npz")], check=True)
    subprocess.run(["cp", str(moved / "figures" / "fig03.png"), str(moved / "figures" / "fronts_old.png")], check=True)
    assert report(tmp_path / "after.html").returncode == 0
    assert (tmp_path / "after.html").read_bytes() == (tmp_path / "before.html").read_bytes()
    (sim / "convex_sm.json").unlink()
    res = report(tmp_path / "missing.html")
    assert res.returncode == 2 and "results/sim/convex_sm.json" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "missing.html").exists()


@pytest.fixture(scope="module")
def report_zip(full_run, tmp_path_factory) -> Path:
    """``snakemake --report report.zip`` of the finished run, made once for the tests that read it."""
    out = tmp_path_factory.mktemp("snakemake_report") / "report.zip"
    snakemake(full_run[0], "--cores", "1", "--configfile", "tiny_sweep.yaml", "--report", str(out))
    return out


def _snakemake_report(report_zip: Path) -> tuple[dict, str]:
    """Snakemake's report of the finished run: ({path: result record}, landing page HTML)."""
    import zipfile

    with zipfile.ZipFile(report_zip) as z:
        # the report's own page (the project report is attached under data/raw/)
        (name,) = [n for n in z.namelist() if n.endswith("report.html") and "/data/" not in n]
        html = z.read(name).decode()
    results = json.loads(re.search(r"var results = (\{.*?\});\s*$", html, re.M | re.S).group(1))
    desc = json.loads(re.search(r"var workflow_desc = (\".*?\");\s*$", html, re.M | re.S).group(1))
    return results, desc


def test_snakemake_report_every_figure_has_its_own_caption(full_run, report_zip):
    """Snakemake's report is read on its own: every figure in it has a non-empty caption of its own
    (Figs 3-22 with the paper's caption and the agreement sentence), the tables and the
    project report are in it, and the landing page states the verdicts."""
    work, res, _ = full_run
    assert res.returncode == 0
    results, desc = _snakemake_report(report_zip)
    figures = {p: r for p, r in results.items() if p.endswith(".png")}
    expected = {f"figures/fig{k:02d}.png" for k in range(1, 23)} | {
        f"results/robustness/{n}.png"
        for n in ("hold_fractions", "distributions", "gainmap", "gainmap_claims", "saturation", "theory")
    }
    assert expected <= set(figures), sorted(expected - set(figures))
    captions = {p: re.sub(r"<[^>]+>", " ", r["caption"] or "").strip() for p, r in figures.items()}
    empty = sorted(p for p, c in captions.items() if len(c) < 40)
    assert not empty, empty
    by_text: dict = {}
    for p, c in captions.items():
        by_text.setdefault(c, []).append(p)
    shared = [ps for ps in by_text.values() if len(ps) > 1]
    assert not shared, shared
    for k in range(3, 23):
        c = captions[f"figures/fig{k:02d}.png"]
        assert f"Figure {k}." in c and "The paper" in c and "Agreement (this run):" in c, (k, c)
        assert re.search(r"(Agrees|Disagrees|Inconclusive|Not in the paper)", c), (k, c)
    assert "scenario 1" in captions["figures/fig07.png"] and "scenario 2" in captions["figures/fig17.png"]
    # Snakemake sorts results by their labels as text: the figure labels sort by figure number
    figs = sorted((r["labels"]["figure"], p) for p, r in figures.items() if re.match(r"figures/fig\d\d\.png", p))
    assert [p for _, p in figs] == sorted(p for _, p in figs), [lab for lab, _ in figs]
    for table in (
        "results/tables/summary.csv",
        "results/tables/equal_gain.csv",
        "results/snakemake_report/verdicts.csv",
        "results/paper_check.txt",
        "results/multiverse/hold_fractions.csv",
        "results/multiverse/flip_points.csv",
        "results/multiverse/sensitivity.csv",
        "results/report_text.html",
    ):
        assert table in results and (results[table]["caption"] or "").strip(), table
    check = json.loads((work / "results" / "paper_check.json").read_text())
    n = check["counts"]
    text = re.sub(r"<[^>]+>", " ", desc)
    assert "Verdicts of this run" in text
    assert f"{n['reproduced']} are REPRODUCED" in text and f"{n['not_reproduced']} NOT REPRODUCED" in text
    # every comparative claim by name; a consistency check only when it is not consistent (the
    # consistent ones are counted: "8 consistent; 0 inconsistent; 2 not exercised: torque-saturation")
    for v in check["verdicts"]:
        if v["kind"] == "claim" or v["status"] != "consistent":
            assert v["claim"] in text, v["claim"]


def test_rerun_does_nothing(full_run):
    work, _, _ = full_run
    res = snakemake(work, "--cores", "2", "-n", "--configfile", "tiny_sweep.yaml")
    assert "Nothing to be done" in res.stdout + res.stderr


def test_second_clean_run_gives_a_byte_identical_summary(full_run, tmp_path):
    """A second clean run of the paper's four runs, on the default configuration (no
    --configfile), gives the .test run's summary byte for byte.  The one pipeline test on the
    default configuration, and only its summary (four paper runs and the table, not the DAG):
    .test leaves the paper's runs as they are, so the bytes must agree, and they are the runs
    the paper's verdicts are judged on (a shortened run would not be)."""
    work, _, _ = full_run
    snakemake(tmp_path, "--cores", "2", "results/tables/summary.csv")
    assert (tmp_path / "results/tables/summary.csv").read_bytes() == (work / "results/tables/summary.csv").read_bytes()


def test_figure_change_does_not_rerun_simulations(full_run):
    work, _, _ = full_run
    res = snakemake(work, "--cores", "2", "-n", "--forcerun", "figures_triangle", "--configfile", "tiny_sweep.yaml")
    out = res.stdout + res.stderr
    assert "figures_triangle" in out and "rule simulate" not in out


def test_moved_copy_of_a_finished_run_has_nothing_to_do(full_run, tmp_path):
    """Every path is relative to the working directory, so a finished run copied elsewhere
    (cp -a of the checkout) is up to date there: the dry run in the copy is empty."""
    work, _, _ = full_run
    moved = moved_copy(work, tmp_path / "moved")
    res = snakemake(moved, "--cores", "2", "-n", "--configfile", "tiny_sweep.yaml")
    assert "Nothing to be done" in res.stdout + res.stderr, (res.stdout + res.stderr)[-3000:]


def test_every_job_imports_only_modules_in_its_code_hash(full_run):
    """Run-time oracle for the computed closures and for the subcommand pruning of
    afhsm.study.robustness.runs: every module a job's Python process really imported is covered
    by the code hash of its entry module (with the pruning its rule uses)."""
    from afhsm.plumbing.codehash import CodeTree

    work, _, _ = full_run
    tree = CodeTree({"afhsm": work / "src" / "afhsm", "paper_check": work / "paper_check"})
    prune = {
        "run": ("paper_check",),
        "theory": ("paper_check",),
        "baselines": ("paper_check",),
        "saturation": ("paper_check",),
        "analyse": (),
        "gainmap": (),
    }
    seen = set()
    for rec in map(json.loads, (p.read_text() for p in (work.parent / "imports").glob("*.json"))):
        exe = Path(rec["argv"][0])
        argv = rec["argv"]
        if exe.name == "afhsm":  # console script: afhsm <study> <verb> (afhsm.cli)
            from afhsm.cli import VERBS, module_of

            entry = "afhsm." + module_of((argv[1],) if argv[1] in VERBS else (argv[1], argv[2]))
            argv = argv[1:]  # argv[1]: the verb of afhsm robustness <verb>
        elif exe.name == "paper-check":  # console script: paper_check.cli
            entry = "paper_check.cli"
        elif exe.is_relative_to(work / "src") or exe.is_relative_to(work / "paper_check"):
            rel = exe.relative_to(work / "src" if exe.is_relative_to(work / "src") else work)
            entry = ".".join(rel.with_suffix("").parts)
        else:
            continue  # snakemake, jupyter, ...
        sub = argv[1] if entry == "afhsm.study.robustness.runs" else None
        covered = set(tree.closure(entry, prune=prune[sub] if sub else ())) | set(tree.closure("afhsm.cli"))
        missing = set(rec["modules"]) - covered
        assert not missing, f"{entry} {sub or ''}: imported but not hashed: {sorted(missing)}"
        seen.add((entry, sub))
    assert {
        ("afhsm.engine.run", None),
        ("afhsm.study.paper.figures", None),
        ("afhsm.report.page", None),
        ("paper_check.cli", None),
        ("afhsm.study.robustness.runs", "run"),
        ("afhsm.study.robustness.runs", "analyse"),
        ("afhsm.study.robustness.figures", None),
    } <= seen, sorted(seen, key=str)


FIGURES_ONLY = {
    "figures_triangle",
    "figures_convex",
    "diagrams",
    "robustness_figures",
    "estimator_figure",
    # the study figures beyond the paper draw with render.style's style and atomic save
    "control_rate_figure",
    "fronts_figure",
    "fronts_matrix",
    "multiverse_specification_curve",
    "multiverse_figures",
    "compare_reference",
    "report",
    "snakemake_report",
    "paper_check_gate",
}
#: figures.py itself, the drawing of the paper's figures: the jobs that draw with it and what reads
#: their PNGs (the reference check, and Snakemake's report texts through the reference class they
#: print; their own code imports only the catalogue and the captions)
FIGURES_PY = FIGURES_ONLY - {
    "diagrams",
    "estimator_figure",
    "control_rate_figure",
    "fronts_figure",
    "fronts_matrix",
    "multiverse_specification_curve",
    "multiverse_figures",
}
#: the fronts are judged by paper_check (the runs are not); their figures and the
#: specification curves follow the judged tables
FRONTS_JUDGING = {"fronts_analyse", "fronts_figure", "fronts_matrix", "multiverse_specification_curve"}
CLAIMS = {
    "paper_check",
    "robustness_aggregate",
    "gain_map",
    "robustness_figures",
    "report",
    "snakemake_report",
    "paper_check_gate",
}
#: the multiverse judges every design point with paper_check; the reference check reads the verdicts
MULTIVERSE_JUDGING = {
    "multiverse_flips",
    "multiverse_analyse",
    "multiverse_one_change",
    "multiverse_figures",
    "compare_reference",
}


def _append(path: Path, text: str):
    path.write_text(path.read_text() + text)


def _set_uncertainty(path: Path):
    text = path.read_text()
    assert re.search(r"^uncertainty: 0\.6\b", text, re.M), "config.yaml changed: update this test"
    path.write_text(re.sub(r"^uncertainty: 0\.6\b", "uncertainty: 0.5", text, flags=re.M))


#: {finished folder: every_rule's answer}, once per process (a module-scoped fixture would hold
#: its twelve tests in one process, the conftest's grouping; this lets them spread over two)
_EVERY_RULE: dict[Path, dict] = {}


@pytest.fixture
def every_rule(full_run):
    """{rule: count} of the whole DAG (forced dry run in the finished folder), once per process."""
    work = full_run[0]
    if work not in _EVERY_RULE:
        _EVERY_RULE[work] = dry_run_jobs(work, "--forceall", "--configfile", "tiny_sweep.yaml")
    return _EVERY_RULE[work]


@pytest.mark.parametrize(
    "edit,expected",
    [
        # a module only figures import: no simulation reruns
        (lambda c: _append(c / "src/afhsm/render/style.py", "\n# edited\n"), FIGURES_ONLY),
        (lambda c: _append(c / "src/afhsm/study/paper/figures.py", "\n# edited\n"), FIGURES_PY),
        # claims evaluation code, missing from every hand-typed list before
        (
            lambda c: _append(c / "paper_check/verdicts.py", "\n# edited\n"),
            CLAIMS | MULTIVERSE_JUDGING | FRONTS_JUDGING | {"multiverse_shard", "multiverse_design"},
        ),
        # the claims file itself (an input reached through the checkout's relative path)
        (
            lambda c: _append(c / "paper_check/claims.yaml", "\n# edited\n"),
            CLAIMS | MULTIVERSE_JUDGING | FRONTS_JUDGING,
        ),
        (lambda c: _append(c / "notebooks/errata.py", "\n# edited\n"), {"notebook", "report", "paper_check_gate"}),
        # the HTML's stylesheet (a template, source of afhsm.render.html): what renders HTML, nothing else
        (
            lambda c: _append(c / "src/afhsm/render/html/templates/report.css", "\n/* edited */\n"),
            {"report", "summary_table", "paper_check_gate"},
        ),
        # the plant model: every job but the configuration's
        (lambda c: _append(c / "src/afhsm/physics/model.py", "\n# edited\n"), "all_but_effective_config"),
        # a comment in the configuration changes no value: nothing reruns; a value: everything
        (lambda c: _append(c / "config/config.yaml", "\n# edited\n"), set()),
        (lambda c: _set_uncertainty(c / "config/config.yaml"), "everything"),
    ],
    ids=[
        "style.py",
        "figures.py",
        "verdicts.py",
        "claims.yaml",
        "notebook",
        "report.css",
        "physics/model.py",
        "config-comment",
        "config-value",
    ],
)
def test_change_in_a_moved_copy_reruns_exactly_its_dependents(full_run, every_rule, tmp_path, edit, expected):
    """In a moved copy, an edit reruns exactly the jobs
    whose code (import closure), inputs or configuration it touches."""
    work, _, _ = full_run
    moved = moved_copy(work, tmp_path / "moved")
    edit(moved)
    jobs = dry_run_jobs(moved, "--configfile", "tiny_sweep.yaml")
    every = set(every_rule) - {"all"}
    if expected == "everything":
        expected = every - {"provenance"}  # the environment, not the configuration
    elif expected == "all_but_effective_config":
        expected = every - {"effective_config"}
    assert set(jobs) - {"all"} == expected
    if "simulate" not in expected:
        assert "simulate" not in jobs and "robustness_shard" not in jobs
    if expected == {"notebook", "report", "paper_check_gate"}:
        assert jobs["notebook"] == 1  # only the edited notebook


#: the jobs whose code imports matplotlib (the drawing), and what reads their outputs; the
#: provenance job records the union of the computing packages
MATPLOTLIB = FIGURES_ONLY | {"notebook", "provenance"}


def _fake_distribution(site: Path, name: str, version: str) -> None:
    """A distribution found first on the path, as a new install of ``name`` would be."""
    info = site / f"{name}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")


@pytest.mark.parametrize(
    "name,version,expected",
    [("unrelated-pkg", "1.0", set()), ("matplotlib", "99.0", MATPLOTLIB)],
    ids=["unrelated", "matplotlib"],
)
def test_a_package_version_reruns_exactly_what_computes_with_it(full_run, tmp_path, name, version, expected):
    """The environment is an input where it computes: a new matplotlib reruns the drawing and
    what reads it, no simulation; a package no job's code imports reruns nothing."""
    work, _, _ = full_run
    site = tmp_path / "site"
    _fake_distribution(site, name, version)
    env = dict(os.environ, PYTHONPATH=f"{site}:{os.environ.get('PYTHONPATH', '')}")
    jobs = dry_run_jobs(work, "--configfile", "tiny_sweep.yaml", env=env)
    assert set(jobs) - {"all"} == expected
    assert "simulate" not in jobs and "multiverse_shard" not in jobs


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_killed_run_resumes_without_recomputing_finished_work(tmp_path):
    """An interrupted run resumes without redoing finished work: kill the run right after the
    first simulation job has finished
    (Snakemake logs "Finished jobid" after recording its outputs), resume with
    --rerun-incomplete: that simulation is not recomputed (mtime and hash kept), the
    others run, and the summary equals an uninterrupted run's byte for byte."""
    cfg = _short_config(tmp_path)
    target = "results/tables/summary.csv"
    t0 = time.perf_counter()
    ref = tmp_path / "ref"
    snakemake(ref, target, "--cores", "2", "--configfile", str(cfg))
    t_ref = time.perf_counter() - t0
    work = tmp_path / "killed"
    work.mkdir()
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        SNAKEMAKE + [target, "--directory", str(work), "--cores", "2", "--configfile", str(cfg)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=_env(),
        start_new_session=True,
    )
    jobs, rule, outputs, finished = {}, None, [], None
    try:
        for line in proc.stderr:
            if m := re.match(r"^(?:local)?rule (\w+):", line):
                rule, outputs = m.group(1), []
            elif m := re.match(r"^\s+output: (.*)$", line):
                outputs = [o.strip() for o in m.group(1).split(",")]
            elif m := re.match(r"^\s+jobid: (\d+)", line):
                jobs[int(m.group(1))] = (rule, outputs)
            elif m := re.search(r"Finished jobid: (\d+) \(Rule: simulate\)", line):
                finished = jobs[int(m.group(1))][1]
                os.killpg(proc.pid, signal.SIGKILL)
                break
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        proc.stderr.close()
    t_kill = time.perf_counter() - t0
    assert finished, "no simulation job finished before the run ended"
    n_sims = sum(1 for r, _ in jobs.values() if r == "simulate")
    assert not (work / target).exists(), "the run finished before it was killed"
    kept = {f: ((work / f).stat().st_mtime_ns, _sha256(work / f)) for f in finished}
    t0 = time.perf_counter()
    res = snakemake(work, target, "--cores", "2", "--rerun-incomplete", "--configfile", str(cfg), check=False)
    if res.returncode != 0 and "locked" in (res.stdout + res.stderr):
        snakemake(work, "--unlock", "--configfile", str(cfg))
        res = snakemake(work, target, "--cores", "2", "--rerun-incomplete", "--configfile", str(cfg))
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    t_resume = time.perf_counter() - t0
    stats = (res.stdout + res.stderr).split("Job stats:", 1)[1].split("total", 1)[0]
    rerun_sims = int(re.search(r"^simulate\s+(\d+)", stats, re.M).group(1))
    assert n_sims >= 1 and rerun_sims == 3, stats  # 4 simulations, 1 kept
    for f, (mtime, digest) in kept.items():
        assert (work / f).stat().st_mtime_ns == mtime and _sha256(work / f) == digest, f
    assert (work / target).read_bytes() == (ref / target).read_bytes()
    print(
        f"\nresume timings: uninterrupted {t_ref:.1f} s, killed after {t_kill:.1f} s "
        f"(kept {', '.join(finished)}), resumed in {t_resume:.1f} s"
    )


@pytest.mark.parametrize(
    "patch,needle",
    [
        ({"uncertainty": -0.2}, "uncertainty"),
        ({"uncertainty": "much"}, "uncertainty"),
        ({"scenarios": {"one": {"waypoints": [[0, 0]], "initial_pose": [0, 0, 0]}}}, "scenarios.one.waypoints"),
        (
            {"scenarios": {"odd": {"waypoints": [[0, 0], [1, 2, 3]], "initial_pose": [0, 0, 0]}}},
            "scenarios.odd.waypoints.1",
        ),
        ({"controllers": ["sm", "mpc"]}, "controllers"),
        ({"controllers": ["afhsm"]}, "controllers"),
        ({"control": {"rate_hz": 0}}, "control.rate_hz"),
        # valid by type, impossible by size: refused before results/config.yaml is rewritten
        ({"control": {"rate_hz": 1e12}}, "control.rate_hz"),
        ({"metrics": {"transient_s": 1000}}, "metrics.transient_s"),
        (
            {"scenarios": {"sq\n": {"waypoints": [[0, 0], [1, 1]], "initial_pose": [0, 0, 0]}}},
            "must match",
        ),
        # every key within its bound, the whole pipeline over its work limit
        ({"multiverse": {"method": "sobol", "sobol_n": 16384, "noise_seeds": 64}}, "over the limit"),
    ],
)
def test_bad_config_stops_before_any_job(tmp_path, patch, needle):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(patch))
    res = snakemake(tmp_path, "--cores", "1", "--configfile", str(cfg), check=False, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert needle in out, out[-2000:]
    assert not (tmp_path / "results").exists()


def test_a_repeated_key_in_a_config_file_stops_before_any_job(tmp_path):
    cfg = tmp_path / "dup.yaml"
    cfg.write_text("control:\n  rate_hz: 500\n  rate_hz: 2000\n")  # Snakemake's loader keeps the last
    res = snakemake(tmp_path, "--cores", "1", "--configfile", str(cfg), check=False, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert "'rate_hz' given twice (first on line 2)" in out, out[-2000:]
    assert "Traceback" not in out
    assert not (tmp_path / "results").exists()


def test_swapping_sm_and_afhsm_in_the_real_summary_fails_the_check(full_run, tmp_path):
    """Mutation test on the pipeline's own summary: relabel the rows, paper_check must fail."""
    work, _, _ = full_run
    lines = (work / "results/tables/summary.csv").read_text().splitlines()
    swap = {"sm": "afhsm", "afhsm": "sm"}
    out = [lines[0]] + [",".join([f.split(",")[0], swap[f.split(",")[1]], *f.split(",")[2:]]) for f in lines[1:]]
    mutated = tmp_path / "swapped.csv"
    mutated.write_text("\n".join(out) + "\n")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "paper_check",
            "--summary",
            str(mutated),
            "--claims",
            str(ROOT / "paper_check" / "claims.yaml"),
            "--config",
            str(work / "results/config.yaml"),
            "--json",
            str(tmp_path / "pc.json"),
        ],
        capture_output=True,
        text=True,
        env=_env(),
    )
    assert res.returncode == 1, res.stdout[-2000:]
    outcomes = {v["outcome"] for v in json.loads((tmp_path / "pc.json").read_text())["verdicts"]}
    assert {"failed", "xpass"} & outcomes


def _chromium():
    import shutil

    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_in_a_real_browser(full_run):
    """The report as a reader's browser shows it: the pipeline test run's report in headless Chromium (Debian's
    package, driven by Playwright): every image decodes, nothing is wider than a
    1400 px viewport, every in-page link resolves, the console shows no error.
    Skips without Chromium on a workstation; under CI (.ci/run installs it) it fails."""
    exe = _chromium()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; .ci/run installs Debian's chromium package")
        pytest.skip("chromium not installed (apt-get install chromium)")
    sync_api = (
        pytest.importorskip("playwright.sync_api")
        if not os.environ.get("CI")
        else __import__("playwright.sync_api", fromlist=["sync_playwright"])
    )
    work, res, _ = full_run
    report = work / "results" / "report.html"
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        errors = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(report.as_uri(), wait_until="load")
        images = page.evaluate(
            "Array.from(document.images).map(i => [i.complete && i.naturalWidth > 0,"
            " i.closest('figure') ? i.closest('figure').id : ''])"
        )
        too_wide = page.evaluate("""Array.from(document.querySelectorAll('body *'))
            .filter(e => e.getBoundingClientRect().right > window.innerWidth + 1
                         && !e.closest('details:not([open])'))
            .map(e => e.tagName + (e.id ? '#' + e.id : '') + ' ' + Math.round(e.getBoundingClientRect().right))""")
        broken = page.evaluate("""Array.from(document.querySelectorAll('a[href^="#"]'))
            .map(a => a.getAttribute('href')).filter(h => !document.getElementById(h.slice(1)))""")
        browser.close()
    assert len(images) >= 24 and all(ok for ok, _ in images), [fid for ok, fid in images if not ok]
    assert not too_wide, too_wide[:10]
    assert not broken, broken
    assert not errors, errors


#: page weights a reader's browser is asked to load (README states the measured ones)
PROJECT_REPORT_MAX_BYTES = 6_000_000
SNAKEMAKE_REPORT_MAX_BYTES = 12_000_000
WIDTHS = (800, 1000, 1400)


def _first_screen(page, parts: dict) -> dict:
    """Where each part sits in the window at scroll position 0: ``parts`` maps a name to the text
    the part contains (among h1, h2, p and banners), or to ``(selector, text)``; each box is
    ``[top, bottom]`` or None."""
    spec = {k: (v if isinstance(v, (tuple, list)) else ("h1, h2, p, div.banner", v)) for k, v in parts.items()}
    return page.evaluate(
        """(spec) => {
            const out = {scroll: window.scrollY, height: window.innerHeight};
            for (const [name, [sel, text]] of Object.entries(spec)) {
                const e = Array.from(document.querySelectorAll(sel))
                    .find(e => e.textContent.includes(text) && e.offsetParent !== null);
                const b = e ? e.getBoundingClientRect() : null;
                out[name] = b && [b.top, b.bottom];
            }
            return out;
        }""",
        spec,
    )


def _visible(box, height) -> bool:
    return box is not None and 0 <= box[0] < height and box[1] > 0


def test_both_reports_open_at_their_top_fit_every_width_and_weigh_what_readme_says(full_run, report_zip, tmp_path):
    """At scroll position 0 the project report shows, at 800, 1000 and 1400 px, the title, the
    finding sentence (the run's, afhsm.study.multiverse.finding: README's too), the verdicts by finding and
    the fronts thumbnail whole; Snakemake's shows its title and verdict summary (1000 and 1400 px);
    no element is wider than the window at 800, 1000 or 1400 px; every image decodes; the pages
    weigh under their limits."""
    import zipfile

    from afhsm.study.multiverse.finding import finding_sentence, read_rows

    def inside(box, height) -> bool:  # the whole box, not only its top
        return box is not None and 0 <= box[0] < box[1] <= height

    exe = _chromium()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; .ci/run installs Debian's chromium package")
        pytest.skip("chromium not installed (apt-get install chromium)")
    sync_api = __import__("playwright.sync_api", fromlist=["sync_playwright"])
    work, _, _ = full_run
    project = work / "results" / "report.html"
    assert project.stat().st_size < PROJECT_REPORT_MAX_BYTES, project.stat().st_size
    with zipfile.ZipFile(report_zip) as z:
        (name,) = [n for n in z.namelist() if n.endswith("report.html") and "/data/" not in n]
        z.extractall(tmp_path / "unzipped")
    landing = tmp_path / "unzipped" / name
    assert landing.stat().st_size < SNAKEMAKE_REPORT_MAX_BYTES, landing.stat().st_size
    sentence = finding_sentence(read_rows(work / "results"))
    pages = {
        "project": (
            project,
            {
                "title": ("h1", "AFHSM"),
                "finding": ("p.finding", sentence),
                "summary": ("table.overview-table", "errors-position"),
                "fronts": ("a.ov-fronts img", ""),
            },
        ),
        "snakemake": (
            landing,
            {"title": "AFHSM against sliding-mode control", "summary": "comparative claim verdicts judged"},
        ),
    }
    found = {}
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        for width in WIDTHS:
            for key, (path, parts) in pages.items():
                page = browser.new_page(viewport={"width": width, "height": 900})
                page.goto(path.as_uri(), wait_until="load")
                page.wait_for_timeout(300)  # Snakemake's page draws itself after load
                found[key, width, "screen"] = _first_screen(page, parts)
                found[key, width, "wide"] = page.evaluate("""Array.from(document.querySelectorAll('body *'))
                    .filter(e => e.getBoundingClientRect().right > window.innerWidth + 1
                                 && e.offsetParent !== null && !e.closest('details:not([open])'))
                    .map(e => e.tagName + (e.id ? '#' + e.id : '') + ' '
                              + Math.round(e.getBoundingClientRect().right))""")
                found[key, width, "images"] = page.evaluate(
                    "Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
                    ".map(i => i.alt || i.src.slice(0, 60))"
                )
                page.close()
        browser.close()
    for width in WIDTHS:  # the project report's first screen, whole, at every width
        scr = found["project", width, "screen"]
        assert scr["scroll"] == 0, (width, scr)
        for part in ("title", "finding", "summary", "fronts"):
            assert inside(scr[part], scr["height"]), (width, part, scr)
    for width in (1000, 1400):
        scr = found["snakemake", width, "screen"]
        assert scr["scroll"] == 0, (width, scr)
        assert _visible(scr["title"], scr["height"]), (width, "title", scr)
        assert _visible(scr["summary"], scr["height"]), (width, "summary", scr)
    for width in WIDTHS:
        assert not found["project", width, "wide"], (width, found["project", width, "wide"][:10])
        for key in pages:
            assert not found[key, width, "images"], (key, width, found[key, width, "images"][:5])
