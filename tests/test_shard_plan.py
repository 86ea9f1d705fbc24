"""The multiverse's job counts follow the design size (``multiverse.shards: auto``), and the
config hash names the experiment, not how its work is split into jobs."""

from __future__ import annotations

import copy
import re
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest

import afhsm
from afhsm.config import config_hash
from afhsm.study import workload as W

ROOT = Path(__file__).resolve().parents[1]
BASE = afhsm.default_config()
K = W.choice_count(ROOT / "config" / "assumptions.yaml", BASE)


def _with(**mv) -> dict:
    cfg = copy.deepcopy(BASE)
    cfg["multiverse"].update(mv)
    return afhsm.validate_config(cfg)


def _per_job(plan: dict) -> tuple[float, float]:
    return plan["design_s"] / plan["design"], plan["flips_s"] / plan["flips"]


@pytest.mark.parametrize(
    "mv",
    [
        {},  # the default Morris design
        {"morris_trajectories": 40},
        {"method": "sobol", "sobol_n": 64},
        {"method": "sobol", "sobol_n": 512},  # the Sobol variant of docs/multiverse.md
        {"method": "sobol", "sobol_n": 4096},
    ],
)
def test_auto_jobs_last_about_a_minute_and_never_under_ten_seconds(mv):
    plan = W.shard_plan(_with(shards="auto", **mv), K)
    design, flips = _per_job(plan)
    assert W.SHARD_MIN_SECONDS <= design <= W.SHARD_SECONDS, plan
    # the flip search is split by choice: at most one job per choice, so its jobs may be longer
    assert flips >= W.SHARD_MIN_SECONDS and (flips <= W.SHARD_SECONDS or plan["flips"] == K), plan
    assert plan["design"] >= 2 and plan["flips"] >= 2  # two cores get work


def test_the_shard_count_grows_with_the_design():
    sizes = [W.shard_plan(_with(method="sobol", sobol_n=n), K)["design"] for n in (16, 64, 256, 1024)]
    assert sizes == sorted(sizes) and sizes[-1] > 4 * sizes[1] > 0, sizes
    # Sobol N = 512: about 100 jobs of a minute (the variant's former fixed 64 made 1.7-minute jobs)
    n512 = W.shard_plan(_with(method="sobol", sobol_n=512), K)
    assert 80 <= n512["design"] <= 160, n512


def test_a_tiny_study_gets_one_job_not_jobs_of_a_second():
    plan = W.shard_plan(
        _with(method="sobol", sobol_n=2, flip_grid=2, flip_bisections=0, flip_choices=["control.sigma"]), K
    )
    assert plan["flips"] == 1  # one choice searched: one job
    # a few dozen seconds of work: one or two jobs, none planned under SHARD_MIN_SECONDS
    assert plan["design_s"] < 3 * W.SHARD_SECONDS, plan
    assert plan["design"] in (1, 2) and plan["design_s"] / plan["design"] >= W.SHARD_MIN_SECONDS, plan


def test_an_integer_fixes_both_counts():
    plan = W.shard_plan(_with(shards=3), K)
    assert (plan["design"], plan["flips"]) == (3, 3)


@pytest.mark.parametrize("bad", ["many", 0, 2.5, -1])
def test_a_bad_shard_count_is_refused_with_its_value(bad):
    cfg = copy.deepcopy(BASE)
    cfg["multiverse"]["shards"] = bad
    with pytest.raises(ValueError, match="multiverse.shards") as exc:
        afhsm.validate_config(cfg)
    assert repr(bad) in str(exc.value) or str(bad) in str(exc.value)


def test_the_config_hash_ignores_the_job_split_and_nothing_else():
    h = config_hash(BASE)
    for key, value in [("multiverse", {"shards": 7}), ("robustness", {"shard_size": 5})]:
        cfg = copy.deepcopy(BASE)
        cfg[key].update(value)
        assert config_hash(cfg) == h, key
    for key, value in [
        ("multiverse", {"seed": 1}),
        ("robustness", {"draws_per_level": 41}),
        ("control", {"rate_hz": 999}),
    ]:
        cfg = copy.deepcopy(BASE)
        cfg[key].update(value)
        assert config_hash(cfg) != h, key
    assert BASE["multiverse"]["shards"] == "auto"  # the hash did not remove it from the config


# ------------------------------------------------ which points a shard runs (balanced blocks)
from afhsm.physics.trajectory import DesiredTrajectory  # noqa: E402
from afhsm.study.multiverse import runs as M  # noqa: E402


def _partition_ok(bounds, n, shards):
    blocks = [M.shard_indices(n, j, shards, bounds=bounds) for j in range(shards)]
    assert [i for b in blocks for i in b] == list(range(n))  # every point once, in order
    return blocks


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("shards", [1, 2, 5, 13])
def test_balanced_blocks_cover_the_design_and_weigh_alike(seed, shards):
    w = np.random.default_rng(seed).uniform(0.2, 6.0, size=97)  # Morris points differ up to 6x
    b = M.balanced_bounds(w, shards)
    blocks = _partition_ok(b, len(w), shards)
    load = [w[list(r)].sum() for r in blocks]
    assert max(load) < w.sum() / shards + w.max()  # the bound the docstring states
    assert min(load) > w.sum() / shards - w.max()
    equal = [w[list(M.shard_indices(len(w), j, shards))].sum() for j in range(shards)]
    assert max(load) - min(load) <= max(equal) - min(equal) + 1e-9  # never worse than equal counts


def test_balanced_blocks_of_a_skewed_design_beat_equal_counts():
    w = np.r_[np.full(50, 1.0), np.full(50, 5.0)]  # cheap first half, dear second half
    b = M.balanced_bounds(w, 2)
    assert b == [0, 70, 100]  # 50 + 20 * 5 = 150 = half of 300: point 69's middle (147.5) falls below it
    load = [w[a:c].sum() for a, c in pairwise(b)]
    assert load == [150.0, 150.0]  # equal counts: 50 against 250, 5x
    assert M.balanced_bounds(np.ones(10), 3) == [0, 3, 7, 10]  # equal weights: counts within one
    assert M.balanced_bounds(np.zeros(4), 2) == [0, 2, 4]  # no weight: equal counts


@pytest.mark.parametrize(
    "weights, shards, fragment",
    [([1.0, float("nan")], 2, "finite"), ([1.0, -1.0], 2, ">= 0"), ([[1.0]], 1, "1-d"), ([1.0], 0, "shards=0")],
)
def test_bad_weights_or_counts_are_refused_with_their_value(weights, shards, fragment):
    with pytest.raises(ValueError, match=re.escape(fragment)):
        M.balanced_bounds(weights, shards)


@pytest.mark.parametrize("bounds", [[0, 5], [0, 6, 4, 10], [1, 5, 10], [0, 5, 11]])
def test_bounds_that_are_no_partition_are_refused(bounds):
    with pytest.raises(ValueError, match="contiguous blocks covering 10 points"):
        M.shard_indices(10, 0, 2 if len(bounds) != 4 else 3, bounds=bounds)


def test_point_steps_is_each_points_run_length_times_its_rate():
    """By the spline's own t_final (a second path to the run length) at design points that move
    the speed, the hold and the control rate."""
    choices = M.load_choices(ROOT / "config" / "assumptions.yaml", BASE)
    X = M.make_design(choices, BASE["multiverse"])[::40]  # 13 points from across the design
    steps = M.point_steps(BASE, choices, X)
    assert len(set(steps.tolist())) > 3  # the design moves the length
    for u, s in zip(X, steps, strict=True):
        cfg = M.point_config(BASE, choices, u, 0)
        t = sum(DesiredTrajectory.from_config(cfg, n).t_final for n in cfg["scenarios"])
        assert s == pytest.approx(t * cfg["control"]["rate_hz"] * cfg["control"]["substeps"], rel=1e-12)
    slow = M.point_config(BASE, choices, X[0], 0)
    slow["trajectory"]["speed"] = slow["trajectory"]["speed"] / 2  # half the speed: longer runs
    assert M.point_steps(slow, [], np.zeros((1, 0)))[0] > steps[0]


def test_the_design_step_writes_a_plan_the_runs_follow(tmp_path):
    """CLI: design --shards --plan gives balanced blocks; a run reads its block (no simulation:
    the shards' point lists are compared, not their rows)."""
    import json

    from afhsm.cli import main

    cfg = ROOT / "config" / "config.yaml"
    A = ROOT / "config" / "assumptions.yaml"
    plan = tmp_path / "plan.json"
    assert main(["multiverse", "design", "--config", str(cfg), "--assumptions", str(A), "--shards", "5",
                 "--out-plan", str(plan), "--out", str(tmp_path / "design.csv")]) == 0  # fmt: skip
    p = json.loads(plan.read_text())
    choices = M.load_choices(A, BASE)
    X = M.read_design(tmp_path / "design.csv", choices)
    assert p["shards"] == 5 and p["points"] == len(X) == p["bounds"][-1]
    steps = M.point_steps(BASE, choices, X)
    assert p["bounds"] == M.balanced_bounds(steps, 5)
    assert p["plant_steps"] == pytest.approx([steps[a:b].sum() for a, b in pairwise(p["bounds"])])
    assert max(p["plant_steps"]) / min(p["plant_steps"]) < 1.1  # equal counts: 2.5x on this design
    equal = [steps[list(M.shard_indices(len(X), j, 5))].sum() for j in range(5)]
    assert max(equal) / min(equal) > 1.5
