"""The flip search and the design runs build a point's trajectory samples and a priori design once and
vary only what the moved choice reaches: counted passes per flip evaluation, and the same rows as the
path that prepares every point afresh."""

import importlib
from pathlib import Path

import pytest

from afhsm.study.multiverse import analysis as A
from afhsm.study.multiverse import runs as M
from tests.conftest import make_config

ROOT = Path(__file__).resolve().parents[1]
S = importlib.import_module("afhsm.engine.setup")
F = importlib.import_module("afhsm.study.multiverse.analysis.flips")


@pytest.fixture(scope="module")
def tiny(base_config):
    return make_config(
        base_config,
        **{
            "scenarios.triangle.waypoints": [[0, 0], [2, 2], [4, 0]],
            "scenarios.convex.waypoints": [[0, 0], [2, 0], [2, 2]],
            "trajectory.hold_s": 1.0,
            "control.rate_hz": 500,
            "metrics.transient_s": 2.0,
        },
    )


@pytest.fixture
def count(monkeypatch):
    """Counts of the a priori passes, the samplings and the point evaluations (point_runs)."""
    n = {"corner_bounds": 0, "sample_trajectory": 0, "point_runs": 0, "validate_config": 0}
    for mod, name in ((S, "corner_bounds"), (S, "sample_trajectory"), (M, "validate_config")):
        real = getattr(mod, name)

        def spy(*a, _real=real, _name=name, **k):
            n[_name] += 1
            return _real(*a, **k)

        monkeypatch.setattr(mod, name, spy)
    real_runs = F.point_runs

    def runs(*a, **k):
        n["point_runs"] += 1
        return real_runs(*a, **k)

    monkeypatch.setattr(F, "point_runs", runs)
    return n


def _fresh(monkeypatch, module):
    """The old path: every point prepared afresh (no neighbour lends anything)."""
    real = M.point_runs
    monkeypatch.setattr(module, "point_runs", lambda *a, near=None, **k: real(*a, **k))


def _flips(cfg, choice):
    choices = M.load_choices(ROOT / "config" / "assumptions.yaml", cfg)
    doc = A.comparative_doc(ROOT / "paper_check" / "claims.yaml")
    mv = dict(cfg["multiverse"], flip_grid=3, flip_bisections=1, flip_choices=[choice])
    return A.flip_points(cfg, choices, doc, mv, rules=("fair",))


@pytest.mark.parametrize(
    ("choice", "passes"),
    [
        ("control.adaptation_rate", "one"),  # reaches neither the samples nor the design
        ("control.sigma", "each"),  # reaches the design, not the samples
    ],
)
def test_flip_evaluations_run_the_a_priori_pass_only_where_the_choice_reaches_it(tiny, count, choice, passes):
    rows = _flips(tiny, choice)
    n_eval = count["point_runs"]
    assert rows and n_eval >= 8  # per scenario: the default, the grid's ends and a bisection at least
    assert count["validate_config"] == n_eval  # one validation per evaluated point
    # each scenario's default point samples and designs; every other point borrows what it can
    assert count["sample_trajectory"] == 2
    assert count["corner_bounds"] == (2 if passes == "one" else n_eval)


@pytest.mark.parametrize("choice", ["control.adaptation_rate", "control.sigma", "control.rate_hz"])
def test_flip_rows_equal_the_path_that_prepares_every_point_afresh(tiny, monkeypatch, choice):
    new = _flips(tiny, choice)
    _fresh(monkeypatch, F)
    assert _flips(tiny, choice) == new


def test_design_runs_equal_the_fresh_path_and_lend_along_a_trajectory(tiny, monkeypatch):
    choices = M.load_choices(ROOT / "config" / "assumptions.yaml", tiny)
    X = M.make_design(choices, dict(tiny["multiverse"], morris_trajectories=1))[:4]
    calls = []
    real = S.corner_bounds
    monkeypatch.setattr(S, "corner_bounds", lambda *a, **k: calls.append(1) or real(*a, **k))
    new = M.run_points(tiny, choices, X, range(4), seed=3)
    lent = len(calls)
    _fresh(monkeypatch, M)
    calls.clear()
    assert M.run_points(tiny, choices, X, range(4), seed=3) == new
    assert len(calls) == 2 * 4  # afresh: one pass per scenario and point
    assert lent <= len(calls)


def test_a_point_prepares_each_scenario_once_for_every_rule(tiny, count):
    rows = M.run_point(tiny, rules=("fair", "measured", "equal_sm"))
    assert {r["gain_rule"] for r in rows} == {"fair", "measured", "equal_sm"}
    assert count["sample_trajectory"] == 2 and count["corner_bounds"] == 2  # two scenarios, once each


def test_the_multiverse_path_prepares_each_scenario_once(tiny, count):
    M.run_point(tiny, rules=("fair", "measured"))
    assert count["sample_trajectory"] == 2  # two scenarios, once each (no memo to borrow from)
