"""The settled window of the after-transient maxima (afhsm.physics.metrics: maxss_*, t_settle_*, t_maxss_*).

The rule: the window of an axis starts at the first t >= transient_s at which the rest of the
run, from t + settle_s on, reaches at least the largest |e| of [t, t + settle_s).  Checked on
constructed signals with closed-form answers, where a fixed window would be wrong and where it is
right, and on the closed loop: no maximum sits on its window's first sample.
"""

import math

import numpy as np
import pytest

from afhsm import simulate
from afhsm.physics import metrics as M
from afhsm.physics.metrics import WINDOW_AXES, Window, from_history, settled_window

DT = 0.001
WINDOW = Window(transient_s=5.0, settle_s=1.0, grid_s=0.1)


def _metrics(e_y: np.ndarray, window: Window = WINDOW, dt: float = DT) -> dict:
    n = e_y.size
    e = np.zeros((n, 3))
    e[:, 1] = e_y
    z = np.zeros((n, 4))
    return from_history(np.arange(n) * dt, e, np.zeros((n, 3)), z, z, np.zeros(n), dt, window)


def _decay_plus_ripple(t: np.ndarray) -> np.ndarray:
    """A transient 2 exp(-t) over a steady ripple between 0 and 2e-3, period 2 s."""
    return 2.0 * np.exp(-t) + 1e-3 * (1.0 + np.sin(math.pi * t))


def test_a_falling_transient_is_not_judged_as_settled():
    """At 5 s the transient (13.5e-3) is still far above the ripple (peak 2e-3): a fixed window
    would read its tail.  The settled window waits until the error comes back up: maxss is a
    ripple peak (plus what is left of the transient), reached a settle_s or more after the
    window starts."""
    t = np.arange(20000) * DT
    e = _decay_plus_ripple(t)
    m = _metrics(e)
    fixed = float(e[t >= 5.0].max())
    assert fixed == pytest.approx(e[5000])  # the fixed window's maximum is its first sample
    assert fixed > 1e-2
    assert 2e-3 <= m["maxss_y"] < 2.5e-3  # the ripple's peak 2e-3 plus the transient's remainder
    assert m["maxss_y"] == pytest.approx(float(e[int(round(m["t_settle_y"] / DT)) :].max()), rel=0, abs=0)
    assert m["t_settle_y"] > 5.0
    assert m["t_maxss_y"] >= m["t_settle_y"] + WINDOW.settle_s - 1e-12


def test_a_settled_error_keeps_the_earliest_window():
    """An error already at its steady level at transient_s: the window starts there (a check that
    passes as well as fails), and maxss is the plain maximum after transient_s."""
    t = np.arange(20000) * DT
    e = np.where(t < 5.0, 0.05, 1e-3 * (1.0 + np.sin(math.pi * t)))
    m = _metrics(e)
    assert m["t_settle_y"] == pytest.approx(5.0)
    assert m["maxss_y"] == pytest.approx(float(e[t >= 5.0].max()))
    assert m["max_y"] == 0.05


def test_block_maxima_are_exact_at_the_control_rate():
    """One sample spike between grid points is the maximum, at its own time."""
    t = np.arange(20000) * DT
    e = np.full(t.size, 1e-4)
    e[12345] = 7e-3
    m = _metrics(e)
    assert m["maxss_y"] == 7e-3 and m["t_maxss_y"] == pytest.approx(12.345)


def test_an_error_still_falling_at_the_end_is_judged_on_the_last_span():
    t = np.arange(12000) * DT
    e = 0.1 * np.exp(-0.2 * t)
    m = _metrics(e)
    assert m["t_settle_y"] == pytest.approx(11.0)
    assert m["maxss_y"] == pytest.approx(e[11000])
    assert m["t_maxss_y"] - m["t_settle_y"] < WINDOW.settle_s  # how a reader sees it did not settle


def test_a_run_shorter_than_the_transient_has_no_window():
    m = _metrics(np.full(3000, 0.01))
    assert m["maxss_y"] == 0.0 and m["t_settle_y"] == m["t_maxss_y"] == pytest.approx(5.0)


def test_maxss_does_not_depend_on_the_grid_of_window_starts():
    """Once settled, the maximum lies settle_s or more ahead: a finer grid of starts moves the
    start, not the maximum.  A grid as coarse as settle_s can step past a ripple peak (here the
    one at 8.5 s), which is why grid_s is a tenth of settle_s."""
    t = np.arange(20000) * DT
    e = _decay_plus_ripple(t)
    got = {g: _metrics(e, Window(5.0, 1.0, g))["maxss_y"] for g in (0.05, 0.1, 0.2, 0.25)}
    assert len(set(got.values())) == 1, got
    assert _metrics(e, Window(5.0, 1.0, 1.0))["maxss_y"] < got[0.1]


def test_settled_window_closed_form():
    v = np.array([9.0, 8.0, 7.0, 1.0, 2.0, 1.0, 3.0, 1.0])
    assert settled_window(v, 0, 2) == (3, 6)  # b = 2: max v[4:] = 3 < 7; b = 3: 3 >= max(1, 2)
    assert settled_window(v, 4, 2) == (4, 6)  # the minimum start, already settled
    assert settled_window(v, 5, 2) == (6, 6)  # b = 5: 1 < 3, and no later start has a span ahead
    assert settled_window(np.ones(4), 0, 2) == (0, 2)  # a tie counts as come back
    assert settled_window(np.array([5.0, 4.0, 3.0, 2.0]), 0, 2) == (2, 2)  # still falling: last span
    assert settled_window(np.array([5.0, 4.0]), 3, 1) == (2, 2)  # no sample after the minimum


def test_the_window_rule_refuses_what_it_cannot_apply():
    with pytest.raises(ValueError, match="control instants"):
        from_history(
            np.arange(10) * 0.002, np.zeros((10, 3)), *(np.zeros((10, k)) for k in (3, 4, 4)), np.zeros(10), DT, WINDOW
        )


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
@pytest.mark.parametrize("controller", ["sm", "afhsm"])
def test_no_closed_loop_maximum_sits_on_its_windows_first_sample(scenario, controller):
    """The paper's runs: every axis's post-transient maximum lies a settle_s or more after its
    window's start, and the window starts at or after transient_s."""
    m = simulate(scenario, controller, record=None).metrics
    for a in WINDOW_AXES:
        assert m[f"t_settle_{a}"] >= WINDOW.transient_s - 1e-12
        assert m[f"t_maxss_{a}"] >= m[f"t_settle_{a}"] + WINDOW.settle_s - 1e-9, a
        assert 0.0 < m[f"maxss_{a}"] <= m[f"max_{a}"]


@pytest.mark.parametrize("block", [1, 3, 100, 1000])
def test_the_block_counter_is_the_division_it_replaces(block):
    """``metrics.next_block`` advances the block offset of ``accumulate_step`` by NBLK every
    ``block`` instants: the offset of instant n is NACC + NBLK (n // block), for every n."""
    from afhsm.physics.metrics import NACC, NBLK, next_block

    acc = np.zeros(NACC)
    acc[M.A_BLOCK] = block
    blk, in_block = NACC, 0
    for n in range(2500):
        assert blk == NACC + NBLK * (n // block), (n, blk)
        blk, in_block = next_block(acc, blk, in_block)
