"""A point's trajectory samples and a priori design are built once (engine.setup.prepare) and passed to
every Setup of it; a neighbouring point recomputes only the steps its move reaches.  Nothing is memoised
behind the caller's back, and no number changes."""

import importlib

import numpy as np
import pytest

import afhsm
from afhsm.config import validate_config
from afhsm.engine.setup import Prepared, _same, prepare
from afhsm.engine.simulate import Setup
from tests.conftest import make_config

S = importlib.import_module("afhsm.engine.setup")  # the module whose steps Setup.build and prepare call


@pytest.fixture(scope="module")
def two_s(base_config):
    return validate_config(
        make_config(
            base_config,
            **{
                "scenarios.short": {
                    "waypoints": [[0, 0], [1, 0], [1, 1]],
                    "initial_pose": [0.1, -0.1, 5.0],
                    "duration": 2.0,
                },
                "trajectory.hold_s": 0.0,
                "metrics.transient_s": 0.5,  # inside the 1.5-2 s runs
            },
        )
    )


@pytest.fixture
def calls(monkeypatch):
    """Counts of the three steps (sampling, the pass over the samples, the gains from it)."""
    n = {"sample_trajectory": 0, "corner_bounds": 0, "switching_gains": 0}
    for name in n:
        real = getattr(S, name)

        def spy(*a, _real=real, _name=name, **k):
            n[_name] += 1
            return _real(*a, **k)

        monkeypatch.setattr(S, name, spy)
    return n


def _equal_setups(a, b):
    np.testing.assert_array_equal(a.wd, b.wd)
    assert a.design.keys() == b.design.keys()
    for k in a.design:
        np.testing.assert_array_equal(a.design[k], b.design[k])
    assert a.spec == b.spec


def test_setups_of_one_prepared_share_it_and_equal_fresh_ones(two_s, calls):
    p = prepare("short", two_s)
    assert calls == {"sample_trajectory": 1, "corner_bounds": 1, "switching_gains": 1}
    a = Setup.build("short", "sm", two_s, prepared=p)
    b = Setup.build("short", "afhsm", two_s, prepared=p, gamma=(0.5, 0.5, 1.0))
    assert calls == {"sample_trajectory": 1, "corner_bounds": 1, "switching_gains": 1}  # nothing again
    assert a.wd is p.wd and b.wd is p.wd and a.design is p.design and b.design is p.design
    fresh = Setup.build("short", "sm", two_s)
    _equal_setups(fresh, a)
    assert fresh.run()[2].tobytes() == a.run()[2].tobytes()  # the same run, bit for bit


def test_a_build_without_prepared_prepares_its_own(two_s, calls):
    """No memo: a build given neither prepared nor design samples and designs afresh, every time
    (the same numbers as a shared Prepared); given a design, it samples only."""
    a = Setup.build("short", "sm", two_s)
    b = Setup.build("short", "afhsm", two_s)
    assert calls == {"sample_trajectory": 2, "corner_bounds": 2, "switching_gains": 2}
    assert b.wd is not a.wd and b.design is not a.design
    _equal_setups(Setup.build("short", "sm", two_s, prepared=prepare("short", two_s)), a)
    assert calls == {"sample_trajectory": 3, "corner_bounds": 3, "switching_gains": 3}
    c = Setup.build("short", "afhsm", two_s, design=a.design)  # a design given: the samples only
    assert calls == {"sample_trajectory": 4, "corner_bounds": 3, "switching_gains": 3}
    assert c.design is a.design and c.wd is not a.wd
    assert not hasattr(S, "_RECENT")


@pytest.mark.parametrize(
    ("change", "recomputed"),
    [
        ({"control.adaptation_rate": 3.0}, ()),  # enters neither step
        ({"realism.seed": 7}, ()),
        ({"control.gain_margin": 1.7}, ("switching_gains",)),  # after the pass: the pass is reused
        ({"friction.f": [0.3, 0.2, 0.2, 0.2]}, ("corner_bounds", "switching_gains")),
        ({"control.sigma": 0.2}, ("corner_bounds", "switching_gains")),
        ({"uncertainty": 0.5}, ("corner_bounds", "switching_gains")),
        ({"scenarios.short.duration": 1.5}, ("sample_trajectory", "corner_bounds", "switching_gains")),
        ({"control.rate_hz": 500}, ("sample_trajectory", "corner_bounds", "switching_gains")),
    ],
)
def test_a_neighbour_recomputes_only_what_its_move_reaches(two_s, calls, change, recomputed):
    p = prepare("short", two_s)
    moved = validate_config(make_config(two_s, **change))
    before = dict(calls)
    q = prepare("short", moved, near=p)
    assert {k for k in calls if calls[k] != before[k]} == set(recomputed)
    assert (q.wd is p.wd) == ("sample_trajectory" not in recomputed)
    assert (q.bounds is p.bounds) == ("corner_bounds" not in recomputed)
    assert (q.design is p.design) == ("switching_gains" not in recomputed)
    fresh = prepare("short", moved)  # the same numbers as without the neighbour
    np.testing.assert_array_equal(q.wd, fresh.wd)
    for k in fresh.design:
        np.testing.assert_array_equal(q.design[k], fresh.design[k])
    _equal_setups(Setup.build("short", "afhsm", moved, prepared=q), Setup.build("short", "afhsm", moved))


def test_a_prepared_of_another_configuration_is_refused(two_s):
    p = prepare("short", two_s)
    with pytest.raises(ValueError, match="prepared for scenario 'short' of another configuration"):
        Setup.build("short", "sm", validate_config(make_config(two_s, **{"control.sigma": 0.2})), prepared=p)
    with pytest.raises(ValueError, match="another configuration"):
        Setup.build("triangle", "sm", two_s, prepared=p)
    p.check(make_config(two_s, **{"control.adaptation_rate": 3.0}), "short")  # not an input: accepted
    assert isinstance(p, Prepared)


def test_inputs_compare_bit_for_bit():
    assert _same({"a": [1.0, 2.0]}, {"a": [1.0, 2.0]})
    assert not _same(0.0, -0.0)  # equal as numbers, not as inputs (atan2, copysign see the sign)
    assert not _same(1, 1.0)
    assert not _same({"a": 1.0, "b": 2.0}, {"a": 1.0})
    assert not _same(np.zeros(3), np.zeros(4)) and _same(np.zeros(3), np.zeros(3))


def test_results_do_not_depend_on_the_path(two_s):
    cold = afhsm.simulate("short", "afhsm", two_s, record=None).metrics
    via = afhsm.simulate("short", "afhsm", two_s, record=None, prepared=prepare("short", two_s)).metrics
    assert cold == via


def test_a_configuration_changed_in_place_later_does_not_pass_the_check(two_s):
    cfg = make_config(two_s)
    p = prepare("short", cfg)
    cfg["scenarios"]["short"]["duration"] = 1.5  # the caller's dict, changed after prepare
    with pytest.raises(ValueError, match="another configuration"):
        p.check(cfg, "short")
