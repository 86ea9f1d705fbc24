"""Setup.build memoises the sampled trajectory and the a priori design; a hit changes no number."""

import numpy as np
import pytest

import afhsm
from afhsm.engine.simulate import Setup, clear_setup_caches
from tests.conftest import make_config


@pytest.fixture(scope="module")
def two_s(base_config):
    return make_config(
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


def test_a_hit_returns_the_same_samples_and_design(two_s):
    clear_setup_caches()
    a = Setup.build("short", "sm", two_s)
    b = Setup.build("short", "afhsm", two_s)
    assert b.wd is a.wd and b.design is a.design
    clear_setup_caches()
    c = Setup.build("short", "afhsm", two_s)
    assert c.wd is not a.wd
    np.testing.assert_array_equal(c.wd, a.wd)
    for k in a.design:
        np.testing.assert_array_equal(c.design[k], a.design[k])
    assert c.spec == b.spec


def test_keys_follow_every_input(two_s):
    a = Setup.build("short", "sm", two_s)
    faster = Setup.build("short", "sm", make_config(two_s, **{"scenarios.short.duration": 1.5}))
    assert faster.wd is not a.wd and faster.n_steps != a.n_steps
    fr = Setup.build("short", "sm", make_config(two_s, **{"friction.f": [0.3, 0.2, 0.2, 0.2]}))
    assert fr.wd is a.wd and fr.design is not a.design
    assert not np.array_equal(fr.design["sm"], a.design["sm"])
    eta = Setup.build("short", "sm", make_config(two_s, **{"control.adaptation_rate": 3.0}))
    assert eta.design is a.design  # the design does not depend on it


def test_results_do_not_depend_on_the_cache(two_s):
    clear_setup_caches()
    cold = afhsm.simulate("short", "afhsm", two_s, record=None).metrics
    warm = afhsm.simulate("short", "afhsm", two_s, record=None).metrics
    assert cold == warm


def test_a_new_margin_reuses_the_pass_over_the_samples(two_s, monkeypatch):
    """control.gain_margin scales the gains after the compiled pass (design.switching_gains): a
    configuration that changes the margin alone runs no new pass, and its gains are the ones a
    fresh design computes (bit for bit) -- while any input of the pass still misses."""
    import importlib

    S = importlib.import_module("afhsm.engine.setup")  # the module whose corner_bounds Setup.build calls

    clear_setup_caches()
    a = Setup.build("short", "sm", two_s)
    calls = []
    real = S.corner_bounds
    monkeypatch.setattr(S, "corner_bounds", lambda *a, **k: calls.append(1) or real(*a, **k))
    wider = make_config(two_s, **{"control.gain_margin": 1.7})
    b = Setup.build("short", "sm", wider)
    assert calls == [] and b.design is not a.design
    margin = two_s["control"]["gain_margin"]
    np.testing.assert_array_equal(b.design["lambda_o_sup"], a.design["lambda_o_sup"])  # the same pass
    np.testing.assert_allclose(b.design["sm"] / 1.7, a.design["sm"] / margin, rtol=1e-15)
    assert not np.array_equal(b.design["sm"], a.design["sm"])
    clear_setup_caches()
    fresh = Setup.build("short", "sm", wider)
    assert calls == [1]
    for k in fresh.design:
        np.testing.assert_array_equal(fresh.design[k], b.design[k])
    Setup.build("short", "sm", make_config(wider, **{"control.sigma": 0.2}))  # an input of the pass
    assert calls == [1, 1]
