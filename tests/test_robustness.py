"""Robustness study: deterministic draws, sharding invariance, statistics, theory checks."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from afhsm.study.robustness import runs as R

from .conftest import make_config


@pytest.fixture(scope="module")
def tiny(base_config):
    """Short scenarios, 250 Hz, 2 levels x 4 draws: the whole study in seconds."""
    return make_config(
        base_config,
        **{
            "scenarios": {
                "triangle": {"waypoints": [[0, 0], [3, 3], [6, 0]], "initial_pose": [0, 0, 0]},
                "convex": {"waypoints": [[0, 0], [3, 0], [3, 3]], "initial_pose": [0, 0, 0]},
            },
            "control.rate_hz": 250,
            "robustness.levels": [0.0, 0.6],
            "robustness.draws_per_level": 4,
            "robustness.shard_size": 2,
        },
    )


def test_draws_are_deterministic_and_within_the_level(base_config):
    f1, p1 = R.draws(base_config, 3, range(10))
    f2, p2 = R.draws(base_config, 3, [7, 2])
    np.testing.assert_array_equal(f1[[7, 2]], f2)
    np.testing.assert_array_equal(p1[[7, 2]], p2)
    u = base_config["robustness"]["levels"][3]
    assert np.all((f1 >= 1 - u) & (f1 <= 1 + u)) and np.all((p1 >= 0) & (p1 < 2 * math.pi))
    f0, _ = R.draws(base_config, 0, range(5))
    np.testing.assert_array_equal(f0, 1.0)  # level 0: the nominal plant


def test_results_do_not_depend_on_the_sharding(tiny):
    two = R.run_shard(tiny, 1, 0) + R.run_shard(tiny, 1, 1)
    one = R.run_shard(make_config(tiny, **{"robustness.shard_size": 4}), 1, 0)
    key = lambda r: (r["scenario"], r["controller"], r["draw"])  # noqa: E731
    assert sorted(two, key=key) == sorted(one, key=key)


def test_aggregate_counts_and_intervals(tiny):
    rows = [r for s in range(R.n_shards(tiny)) for lv in (0, 1) for r in R.run_shard(tiny, lv, s)]
    claims = yaml.safe_load((Path(__file__).resolve().parents[1] / "paper_check" / "claims.yaml").read_text())
    agg = R.aggregate(rows, claims, tiny)
    assert {(a["level"], a["scenario"]) for a in agg} == {(lv, sc) for lv in (0, 1) for sc in ("triangle", "convex")}
    for a in agg:
        assert a["draws"] == 4 and 0 <= a["holds"] <= a["valid_draws"] <= 4
        assert a["ci_low"] <= a["fraction"] <= a["ci_high"]


def test_wilson_interval_known_values():
    lo, hi = R.wilson(0, 40)
    assert lo == 0.0 and hi == pytest.approx(0.0876, abs=1e-4)
    lo, hi = R.wilson(20, 40)
    assert (lo, hi) == pytest.approx((0.352, 0.648), abs=1e-3)


def test_empty_shard_is_an_error(tiny):
    with pytest.raises(ValueError, match="shard 5 is empty"):
        R.run_shard(tiny, 0, 5)


def test_figures_are_the_render_layers_command(tiny, tmp_path, capsys):
    """`afhsm robustness figure` (afhsm.study.robustness.figures) draws the figures;
    the study's own command line has no figure subcommand any more."""
    from afhsm.cli import main

    cfgp = tmp_path / "config.yaml"
    cfgp.write_text(yaml.safe_dump(tiny))
    args = ["--config", str(cfgp), "--out", str(tmp_path), "--sim-dir", str(tmp_path), str(tmp_path / "L0_S0.csv")]
    assert main(["robustness", "figure", *args]) == 2  # no tables in tmp_path: named, no traceback
    assert "hold_fractions.csv" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        R.main(["figures", *args])
