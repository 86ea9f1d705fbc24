"""The a priori pass on sample lanes (afhsm.engine._design_lanes.bounds_lanes) gives today's bits.

The reference is today's pass, kept in the tests: ``corner_bounds_scalar`` (``tests/_reference_kernels.py``),
which runs the scalar kernel (``bounds_along_scalar`` there, unchanged) on the whole run and again
on each smooth piece.  Every field of :func:`afhsm.engine.design.corner_bounds` and of the design a
Setup carries must be equal to it bit for bit (``tobytes``: -0.0 differs from 0.0, a NaN from a
number), on the paper's scenarios at the default configuration and at other settings of what the
pass takes.
"""

import sys
from unittest import mock

import numpy as np
import pytest
from numba import njit

import afhsm.engine.setup  # noqa: F401  (Setup.build reads corner_bounds from this module)
from afhsm.engine import _design, _design_lanes, design
from afhsm.engine.simulate import Setup
from afhsm.numerics import detmath
from tests._reference_kernels import corner_bounds_scalar, spline_sample
from tests.conftest import make_config

SIM = sys.modules["afhsm.engine.setup"]
FIELDS = ("lam_max", "lam_min", "rate", "rate_smooth", "jump", "b_diag_min", "b_diag_max", "b_abs_max")


def built_with_pass_inputs(cfg, scenario, kind="sm"):
    """A Setup built for this configuration and scenario, and what Setup.build handed to corner_bounds.

    Returns ``(setup, args, kw)``.  Also the session warm-up's way to compile the reference pass with
    the tests' own signature (``tests/conftest.py::_reference_kernels``).
    """
    seen = {}

    def spy(*args, **kw):
        seen["args"], seen["kw"] = args, kw
        return design.corner_bounds(*args, **kw)

    with mock.patch.object(SIM, "corner_bounds", spy):
        setup = Setup.build(scenario, kind, cfg)
    return setup, seen["args"], seen["kw"]


def _pass_inputs(cfg, scenario):
    """What Setup.build hands to corner_bounds for this configuration and scenario."""
    return built_with_pass_inputs(cfg, scenario)[1:]


def _differences(a: dict, b: dict, keys) -> list:
    return [k for k in keys if np.asarray(a[k]).tobytes() != np.asarray(b[k]).tobytes()]


SETTINGS = {
    "default": {},
    "uncertainty 0.3": {"uncertainty": 0.3},
    "uncertainty 0": {"uncertainty": 0.0},
    "500 Hz": {"control.rate_hz": 500.0},
    "2 kHz": {"control.rate_hz": 2000.0},
    "wheel speed Eq 7 as printed": {"friction.wheel_speed": "eq7_printed"},
    "exact sign friction": {"friction.smoothing_speed": 0.0},
    "saturating": {"control.tau_wheel_max": 0.5},
    "sigma 0": {"control.sigma": 0.0},
    "no disturbance": {"disturbance.amplitude": [0.0, 0.0, 0.0], "disturbance.bias": [0.0, 0.0, 0.0]},
}


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
@pytest.mark.parametrize("setting", list(SETTINGS))
def test_the_lane_pass_gives_todays_bounds(base_config, scenario, setting):
    cfg = make_config(base_config, **SETTINGS[setting])
    args, kw = _pass_inputs(cfg, scenario)
    assert len(kw["breaks"]) == 1  # the start of the hold: the smooth-piece rate is exercised
    new = design.corner_bounds(*args, **kw)
    old = corner_bounds_scalar(*args, **kw)
    assert _differences(new, old, FIELDS) == []


@pytest.mark.parametrize("formula", ["corrected", "eq31_printed"])
@pytest.mark.parametrize("chunks", [1, 2, 7])
def test_the_lane_pass_gives_todays_bounds_for_each_formula_and_chunking(base_config, formula, chunks, monkeypatch):
    args, kw = _pass_inputs(base_config, "convex")
    monkeypatch.setattr(_design, "setup_chunks", lambda: chunks)
    kw = dict(kw, lambda_o_formula=formula)
    assert _differences(design.corner_bounds(*args, **kw), corner_bounds_scalar(*args, **kw), FIELDS) == []


def test_short_runs_and_breaks_at_the_edges(base_config):
    """Fewer samples than a block, a last block of one sample, breaks at 1 and n - 1."""
    (nominal, u, wd, times), kw = _pass_inputs(base_config, "triangle")
    for n, breaks in ((1, ()), (2, (1,)), (3, (1, 2)), (17, (16,)), (33, (1, 17, 32)), (40, (0, 40, 99))):
        w, t = wd[4000 : 4000 + n], times[4000 : 4000 + n]
        k = dict(kw, breaks=breaks)
        assert (
            _differences(
                design.corner_bounds(nominal, u, w, t, **k), corner_bounds_scalar(nominal, u, w, t, **k), FIELDS
            )
            == []
        ), n


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
def test_setup_designs_the_same_gains(base_config, scenario, monkeypatch):
    """Every field of a Setup's design and gains, lane pass against today's pass."""
    new = Setup.build(scenario, "afhsm", base_config)
    with monkeypatch.context() as m:
        m.setattr(SIM, "corner_bounds", corner_bounds_scalar)
        old = Setup.build(scenario, "afhsm", base_config)
    assert set(new.design) == set(old.design) and set(new.gains) == set(old.gains)
    assert _differences(new.design, old.design, sorted(new.design)) == []
    assert _differences(new.gains, old.gains, sorted(new.gains)) == []
    assert new.spec == old.spec


def test_the_comparison_sees_a_last_bit_and_a_zero_sign():
    """The check above can fail: one ulp, and -0.0 against 0.0, are differences."""
    a = {"x": np.array([1.0, 0.0])}
    assert _differences(a, {"x": np.array([np.nextafter(1.0, 2.0), 0.0])}, ["x"]) == ["x"]
    assert _differences(a, {"x": np.array([1.0, -0.0])}, ["x"]) == ["x"]
    assert _differences(a, {"x": np.array([1.0, 0.0])}, ["x"]) == []


def test_the_inlined_sine_and_cosine_are_detmaths():
    x = np.concatenate(
        [
            np.linspace(-40.0, 40.0, 20001),
            np.linspace(-2.0e5, 2.0e5, 2001),
            [0.0, -0.0, 1e-300, -5e-324, 1e-9, 7.5e5, 1.6e6, 1.7e6, np.inf, -np.inf, np.nan, np.pi / 4, np.pi / 2],
        ]
    )

    @njit
    def lanes(x, s, c):
        for i in range(x.shape[0]):
            s[i] = _design_lanes._isin(x[i])
            c[i] = _design_lanes._icos(x[i])

    s, c = np.empty_like(x), np.empty_like(x)
    lanes(x, s, c)
    assert s.tobytes() == detmath.vsin(x).tobytes()
    assert c.tobytes() == detmath.vcos(x).tobytes()


@njit
def _lanes_then_merge(v, is_max):
    """The lane pass's reduction of a sequence v: one running extremum per lane of LANES
    consecutive samples (_first_max / _first_min), then _merge_first."""
    L = _design.LANES
    R = np.empty(2 * L)
    for ln in range(L):
        R[ln] = -np.inf if is_max else np.inf
        R[L + ln] = np.inf
    for blk in range((v.shape[0] + L - 1) // L):
        for ln in range(L):
            s = blk * L + ln
            if s < v.shape[0]:
                if is_max:
                    R[ln], R[L + ln] = _design_lanes._first_max(v[s], R[ln], R[L + ln], float(blk))
                else:
                    R[ln], R[L + ln] = _design_lanes._first_min(v[s], R[ln], R[L + ln], float(blk))
    return _design_lanes._merge_first(R, 0, L, is_max)


def _sequential(v, is_max):
    """The scalar pass's reduction: ``if v > m: m = v`` in sample order."""
    m = -np.inf if is_max else np.inf
    for x in v:
        if (x > m) if is_max else (x < m):
            m = x
    return m


def test_the_lane_merge_keeps_the_first_zero_as_the_scalar_pass_does():
    """Constructed data the dynamics do not give: extrema that tie at +0 / -0 in different lanes
    and blocks, NaNs, all-NaN and empty sequences.  A merge by value alone fails this."""
    rng = np.random.default_rng(7)
    seen_neg_zero = seen_pos_zero = 0
    for trial in range(400):
        n = int(rng.integers(0, 90))
        v = -rng.random(n) if trial % 2 else rng.random(n)
        for i in rng.choice(n, size=min(n, 5), replace=False) if n else []:
            v[i] = -0.0 if rng.random() < 0.5 else 0.0
        if n and trial % 7 == 0:
            v[rng.integers(0, n)] = np.nan
        if n and trial % 11 == 0:
            v[:] = np.nan
        for is_max in (True, False):
            want = _sequential(v, is_max)
            got = _lanes_then_merge(v, is_max)
            assert np.array([got]).tobytes() == np.array([want]).tobytes(), (trial, is_max, v)
            if want == 0.0:
                seen_neg_zero += bool(np.signbit(want))
                seen_pos_zero += not np.signbit(want)
    assert seen_neg_zero > 10 and seen_pos_zero > 10  # the zero ties were exercised, both signs


def test_a_merge_by_value_alone_would_fail():
    """The tie rule matters: lane 0 reaches -0 in block 1, lane 3 reaches +0 in block 0."""
    L = _design.LANES
    v = np.full(2 * L, -1.0)
    v[3] = 0.0
    v[L] = -0.0
    assert np.signbit(_sequential(v, True)) == np.signbit(_lanes_then_merge(v, True)) == False  # noqa: E712
    R = np.full(2 * L, -1.0)
    R[0], R[L + 0] = -0.0, 1.0
    R[3], R[L + 3] = 0.0, 0.0
    assert not np.signbit(_design_lanes._merge_first(R, 0, L, True))  # by block: +0 (block 0) first
    R[L + 3] = 2.0
    assert np.signbit(_design_lanes._merge_first(R, 0, L, True))  # now -0 (block 1) was reached first


def test_the_pass_refuses_a_law_it_does_not_evaluate(base_config):
    from afhsm.physics.controllers import ControllerSpec

    (nominal, u, wd, times), kw = _pass_inputs(base_config, "triangle")
    corners = np.stack([c.as_array() for c in design.box_corners(nominal, u)])
    outs = [np.empty((8, 3)) for _ in range(5)] + [np.empty((8, 3, 3))]
    for cp in (ControllerSpec("afhsm").as_array(), ControllerSpec("sm", boundary_layer=0.1).as_array()):
        with pytest.raises(ValueError, match="'sm' law"):
            _design._bounds_along(
                cp,
                nominal.as_array(),
                corners,
                np.full(4, 0.2),
                0.1,
                0,
                kw["dist"],
                wd[:50],
                times[:50],
                False,
                10,
                1,
                *outs,
            )


def _sample_trajectory_before(traj, times):
    """Today's sample_trajectory before the clipping and zeroing moved into the compiled loop."""
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(times, dtype=np.float64)))
    tc = np.clip(t, 0.0, traj.duration)
    out = np.empty((t.size, 9))
    xy, th = traj._xy, traj._th
    cxy = np.ascontiguousarray(xy.c, dtype=np.float64)
    cth = np.ascontiguousarray(th.c, dtype=np.float64).reshape(th.c.shape[0], th.c.shape[1], 1)
    spline_sample(np.ascontiguousarray(xy.x), cxy, np.ascontiguousarray(th.x), cth, tc, out)
    outside = (t < 0) | (t > traj.duration)
    out[outside, 3:] = 0.0
    return out


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
def test_the_trajectory_sampling_gives_todays_bits(base_config, scenario):
    from afhsm.physics.trajectory import DesiredTrajectory

    traj = DesiredTrajectory.from_config(base_config, scenario)
    T = traj.duration
    grid = np.arange(int(round(traj.t_final / 1e-3))) * 1e-3
    edges = np.array(
        [
            -1.0,
            -1e-300,
            -0.0,
            0.0,
            1e-300,
            T,
            np.nextafter(T, 0.0),
            np.nextafter(T, 2 * T),
            T + 5.0,
            np.nan,
            np.inf,
            -np.inf,
        ]
    )
    for t in (grid, edges, np.concatenate([edges, grid[::7], edges])):
        assert _design.sample_trajectory(traj, t).tobytes() == _sample_trajectory_before(traj, t).tobytes()
