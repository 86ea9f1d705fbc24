"""End to end: the Snakemake pipeline in a scratch working directory.

The paper's own setting (with a tiny robustness sweep) runs in about a minute on two
cores, so the end-to-end test runs it and checks the recorded verdicts; a short
configuration serves the resume and bad-config tests.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile")]

def _env():
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    return env


def snakemake(workdir, *args, timeout=600, check=True):
    cmd = SNAKEMAKE + ["--directory", str(workdir), *args]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=_env())
    if check and res.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({res.returncode}):\n{res.stdout[-4000:]}\n"
                             f"{res.stderr[-4000:]}")
    return res


def _short_config(tmp_path) -> Path:
    """Both paper scenarios cut to three waypoints (~14 s), 500 Hz: the same DAG in seconds."""
    cfg = {"scenarios": {"triangle": {"waypoints": [[0, 0], [5, 5], [10, 0]]},
                         "convex": {"waypoints": [[0, 0], [5, 0], [5, 5]]}},
           "control": {"rate_hz": 500}}
    p = tmp_path / "short.yaml"
    p.write_text(yaml.safe_dump(cfg))
    return p


#: the paper's configuration with a tiny robustness sweep (2 levels x 4 draws)
TINY_SWEEP = {"robustness": {"levels": [0.0, 0.6], "draws_per_level": 4, "shard_size": 2,
                             "gain_map": {"gamma_scales": [0.5, 1.0], "adaptation_rates": [2.0, 8.0]}},
              # a tiny multiverse (issue 9): 2 Morris trajectories, 2-point flip grid
              "multiverse": {"morris_trajectories": 2, "shards": 2, "flip_grid": 2, "flip_bisections": 0}}


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    work = tmp_path_factory.mktemp("pipeline")
    cfg = work / "tiny_sweep.yaml"
    cfg.write_text(yaml.safe_dump(TINY_SWEEP))
    t0 = time.perf_counter()
    res = snakemake(work, "--cores", "2", "--configfile", str(cfg), check=False)
    return work, res, time.perf_counter() - t0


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
    assert len(hold) == 1 + 2 * 9 * 2          # header + levels x claims x scenarios
    report = (work / "results" / "report.html").read_text()
    for needle in ("Figure 3.", "Figure 22.", "NOT REPRODUCED", "Assumptions and sources", "Errata",
                   "Robustness of the claims", "git commit", "config hash"):
        assert needle in report, needle


def test_verdicts_are_as_recorded(full_run):
    work, res, _ = full_run
    check = json.loads((work / "results" / "paper_check.json").read_text())
    assert check["exit_code"] == 0
    assert {v["outcome"] for v in check["verdicts"]} <= {"passed", "xfail"}
    assert (work / "results" / "paper_check.passed").is_file()


def test_rerun_does_nothing(full_run):
    work, _, _ = full_run
    res = snakemake(work, "--cores", "2", "-n", "--configfile", str(work / "tiny_sweep.yaml"))
    assert "Nothing to be done" in res.stdout + res.stderr


def test_second_clean_run_gives_a_byte_identical_summary(full_run, tmp_path):
    work, _, _ = full_run
    snakemake(tmp_path, "--cores", "2", "results/tables/summary.csv")
    assert (tmp_path / "results/tables/summary.csv").read_bytes() == \
        (work / "results/tables/summary.csv").read_bytes()


def test_figure_change_does_not_rerun_simulations(full_run):
    work, _, _ = full_run
    res = snakemake(work, "--cores", "2", "-n", "--forcerun", "figures_triangle", "--configfile",
                    str(work / "tiny_sweep.yaml"))
    out = res.stdout + res.stderr
    assert "figures_triangle" in out and "rule simulate" not in out


def test_killed_run_resumes_to_the_same_results(tmp_path):
    cfg = _short_config(tmp_path)
    ref = tmp_path / "ref"
    snakemake(ref, "results/tables/summary.csv", "--cores", "1", "--configfile", str(cfg))
    work = tmp_path / "killed"
    work.mkdir()
    proc = subprocess.Popen(SNAKEMAKE + ["results/tables/summary.csv", "--directory", str(work), "--cores", "1",
                                         "--configfile", str(cfg)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=_env(),
                            start_new_session=True)
    logs = work / "results" / "logs" / "simulate"
    deadline = time.time() + 120
    while time.time() < deadline and not (logs.is_dir() and any(logs.iterdir())):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (work / "results/tables/summary.csv").exists()
    res = snakemake(work, "results/tables/summary.csv", "--cores", "2", "--rerun-incomplete",
                    "--configfile", str(cfg), check=False)
    if res.returncode != 0 and "locked" in (res.stdout + res.stderr):
        snakemake(work, "--unlock", "--configfile", str(cfg))
        res = snakemake(work, "results/tables/summary.csv", "--cores", "2", "--rerun-incomplete",
                        "--configfile", str(cfg))
    assert (work / "results/tables/summary.csv").read_bytes() == (ref / "results/tables/summary.csv").read_bytes()


@pytest.mark.parametrize("patch,needle", [
    ({"uncertainty": -0.2}, "uncertainty"),
    ({"uncertainty": "much"}, "uncertainty"),
    ({"scenarios": {"one": {"waypoints": [[0, 0]], "initial_pose": [0, 0, 0]}}}, "scenarios.one.waypoints"),
    ({"scenarios": {"odd": {"waypoints": [[0, 0], [1, 2, 3]], "initial_pose": [0, 0, 0]}}},
     "scenarios.odd.waypoints.1"),
    ({"controllers": ["sm", "mpc"]}, "controllers"),
    ({"controllers": ["afhsm"]}, "controllers"),
    ({"control": {"rate_hz": 0}}, "control.rate_hz"),
])
def test_bad_config_stops_before_any_job(tmp_path, patch, needle):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(patch))
    res = snakemake(tmp_path, "--cores", "1", "--configfile", str(cfg), check=False, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert needle in out, out[-2000:]
    assert not (tmp_path / "results").exists()


def test_swapping_sm_and_afhsm_in_the_real_summary_fails_the_check(full_run, tmp_path):
    """Mutation test on the pipeline's own summary: relabel the rows, paper_check must fail."""
    work, _, _ = full_run
    lines = (work / "results/tables/summary.csv").read_text().splitlines()
    swap = {"sm": "afhsm", "afhsm": "sm"}
    out = [lines[0]] + [",".join([f.split(",")[0], swap[f.split(",")[1]], *f.split(",")[2:]]) for f in lines[1:]]
    mutated = tmp_path / "swapped.csv"
    mutated.write_text("\n".join(out) + "\n")
    res = subprocess.run([sys.executable, "-m", "paper_check", "--summary", str(mutated), "--claims",
                          str(ROOT / "paper_check" / "claims.yaml"), "--config", str(work / "results/config.yaml"),
                          "--json", str(tmp_path / "pc.json")], capture_output=True, text=True, env=_env())
    assert res.returncode == 1, res.stdout[-2000:]
    outcomes = {v["outcome"] for v in json.loads((tmp_path / "pc.json").read_text())["verdicts"]}
    assert {"failed", "xpass"} & outcomes
