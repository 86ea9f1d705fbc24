"""The multiverse's job counts follow the design size (``multiverse.shards: auto``), and the
config hash names the experiment, not how its work is split into jobs."""

from __future__ import annotations

import copy
from pathlib import Path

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
        {"method": "sobol", "sobol_n": 512},  # README's Sobol variant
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
