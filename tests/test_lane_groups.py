"""Many setups on lanes (afhsm.engine.lane_groups) give each run the bits of its own single run, and
the fronts' sweeps routed through it give the rows of one simulate per setting and plant."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import afhsm
from afhsm.config import resolve_config
from afhsm.engine import lane_groups as G
from afhsm.engine.simulate import Setup, run_metrics
from afhsm.physics.metrics import METRIC_NAMES
from afhsm.physics.model import UNCERTAIN_PARAMS, RobotParams
from afhsm.study.fronts import runs as F
from tests.conftest import make_config


@pytest.fixture(scope="module")
def six_s(base_config):
    """A 6 s path without a hold (6000 control steps)."""
    return make_config(
        base_config,
        **{
            "scenarios.short": {
                "waypoints": [[0, 0], [4, 0], [4, 4]],
                "initial_pose": [0.3, -0.2, 10.0],
                "duration": 6.0,
            },
            "scenarios.otherstart": {
                "waypoints": [[0, 0], [4, 0], [4, 4]],
                "initial_pose": [0.1, 0.2, -5.0],
                "duration": 6.0,
            },
            "scenarios.longer": {
                "waypoints": [[0, 0], [4, 0], [4, 4]],
                "initial_pose": [0.3, -0.2, 10.0],
                "duration": 7.0,
            },
            "trajectory.hold_s": 0.0,
        },
    )


def bits(a):
    a = np.asarray(a)
    return a.view(np.int64) if a.dtype == np.float64 else a


def assert_same_run(one, many) -> None:
    """(status, stop, acc, Lam) bit for bit."""
    assert one[0] == many[0] and one[1] == many[1], (one[:2], many[:2])
    for a, b, name in ((one[2], many[2], "acc"), (one[3], many[3], "Lam")):
        bad = np.argwhere(bits(a) != bits(b))
        assert bad.size == 0, f"{name} differs at {bad[:5].tolist()}"


def mixed_setups(cfg) -> list[Setup]:
    """Runs of one trajectory with their own controllers, gains, plants, phases, initial states and
    noise seeds, among runs of another length and of another control rate (other groups)."""
    noisy = make_config(cfg, **{"realism.noise_w_std": [1e-3, 0.0, 1e-3], "realism.seed": 11})
    out = []
    for i, g in enumerate((0.5, 1.0, 1.7)):
        for ctl, kw in (
            ("sm", {"gamma": [g, g, 2 * g]}),
            ("afhsm", {"gamma": [g, g, 2 * g], "eta": 2.0 * (i + 1)}),
            ("sm_tanh", {"gamma": [g, g, 2 * g]}),
            ("sta", {}),
            ("sm_int", {"gamma": [g, g, 2 * g]}),
            ("ct_lqr", {}),
        ):
            s = Setup.build("short", ctl, noisy if i == 1 else cfg, **kw)
            dist = np.array(s.dist)
            dist[3, :] = [0.3 * i, 1.0, 2.0]
            plant = s.nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, (1.0 + 0.2 * i, 1.4, 1.0 - 0.1 * i), strict=True)))
            out.append(dataclasses.replace(s, plant=plant, dist=dist))
    out.append(Setup.build("otherstart", "afhsm", cfg))  # another x0 (its own, equal trajectory)
    out.append(Setup.build("longer", "afhsm", cfg))  # another step count: a group of its own
    out.append(Setup.build("short", "sm", make_config(cfg, **{"control.rate_hz": 500.0})))  # another dt
    return out


def test_many_setups_on_lanes_are_each_their_own_single_run(six_s):
    setups = mixed_setups(six_s)
    many = G.run_many(setups)
    for s, m in zip(setups, many, strict=True):
        assert_same_run(s.run(), m)
    keys = {G.group_key(s, wd_id=0 if s.scenario != "longer" else 1) for s in setups}
    assert len(keys) == 8  # six kinds on the short path (+ the other start), the longer path, the other rate


def test_equal_trajectories_of_other_setups_share_a_group(six_s):
    """'otherstart' has its own memoised trajectory array, bit for bit the short one's: one group."""
    a, b = Setup.build("short", "afhsm", six_s), Setup.build("otherstart", "afhsm", six_s)
    assert a.wd is not b.wd and np.array_equal(a.wd, b.wd)
    ids = G._wd_ids([a.inputs(), b.inputs(), Setup.build("longer", "afhsm", six_s).inputs()])
    assert ids == [0, 0, 1]


def test_run_metrics_many_is_run_metrics_of_each(six_s):
    setups = mixed_setups(six_s)[:8]
    for s, (m, status, stop) in zip(setups, G.run_metrics_many(setups), strict=True):
        m1, status1, stop1 = run_metrics(s)
        assert (status, stop) == (status1, stop1)
        assert repr(m) == repr(m1)  # every float bit for bit (NaN included)


def test_a_run_that_diverges_in_a_group_stops_alone(six_s):
    tight = make_config(six_s, **{"simulation.heading_error_bound_deg": 12.0})
    setups = [Setup.build("short", "sm", tight, gamma=[g, g, 2 * g]) for g in (0.001, 0.5, 1.0, 2.0)]
    x0 = np.array(setups[2].x0)
    x0[4] = math.nan
    setups[2] = dataclasses.replace(setups[2], x0=x0)
    many = G.run_many(setups)
    assert many[0][0] != 0 and 0 < many[0][1] < setups[0].n_steps  # too weak: leaves the bound mid-run
    assert many[2][0] != 0 and many[2][1] == 0  # NaN initial state
    assert many[1][0] == 0 and many[3][0] == 0
    for s, m in zip(setups, many, strict=True):
        assert_same_run(s.run(), m)


def test_the_comparison_can_fail(six_s):
    """One ulp more of one run's gamma moves that run's accumulator and no other run's."""
    setups = [Setup.build("short", "afhsm", six_s, gamma=[g, g, 2 * g]) for g in (0.5, 1.0, 1.5)]
    base = G.run_many(setups)
    g = np.nextafter(1.0, 2.0)
    setups[1] = Setup.build("short", "afhsm", six_s, gamma=[g, 1.0, 2.0])
    moved = G.run_many(setups)
    with pytest.raises(AssertionError, match="acc differs"):
        assert_same_run(base[1], moved[1])
    assert_same_run(base[0], moved[0])
    assert_same_run(base[2], moved[2])


# ----------------------------------------------------------------------------- the fronts


def reference_row_metrics(cfg, scenario, ctl, kw) -> dict:
    """The fronts' metrics of one setting as they were computed before the lanes: one simulate per
    plant (headline or drawn), or one simulate_batch of the corners and draws (one simulate per plant
    with measurement noise), judged by the same rules."""
    if cfg["fronts"].get("box_corners", False):
        corners, draws = F.box_factors(cfg), F.draw_factors(cfg)
        if F._noisy(cfg):
            nominal = RobotParams.from_config(cfg["robot"])
            ms = [
                afhsm.simulate(scenario, ctl, cfg, record=None, on_divergence="return", **kw,
                               plant=nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, f, strict=True)))).metrics
                for f in corners + draws
            ]  # fmt: skip
            metrics = {k: [float(m.get(k, math.nan)) for m in ms] for k in METRIC_NAMES}
            st = [int(m["status"]) for m in ms]
        else:
            b = afhsm.simulate_batch(scenario, ctl, corners + draws, cfg, **kw)
            metrics = {k: [float(v) for v in b.metrics[k]] for k in METRIC_NAMES}
            st = [int(v) for v in b.status]
        runs = [(None, s) for s in st]
        return _box_from(cfg, metrics, runs, len(corners))
    ms = [
        afhsm.simulate(scenario, ctl, cfg, record=None, on_divergence="return", plant=p, **kw).metrics
        for p in F.plants(cfg)
    ]
    return F._worst_of(ms)


def _box_from(cfg, metrics, runs, nc):
    """The worst corner and the draws' envelope of one setting from each plant's metrics."""
    # the judging of the corners and draws, written out as it was before the lanes
    st = [s for _, s in runs]
    bad = [i for i in range(nc) if st[i] != 0]
    if bad:
        out = {"status": st[bad[0]], **{k: metrics[k][bad[0]] for k in METRIC_NAMES}}
    else:
        out = {"status": 0, **{k: F._largest(metrics[k][:nc]) for k in METRIC_NAMES}}
    ok = [i for i in range(nc, len(st)) if st[i] == 0]
    out["draws_ok"] = len(ok)
    for k in F.BAND_METRICS:
        v = metrics[k][:nc]
        w = F._largest(v)
        out[f"{k}_corner"] = "" if bad or math.isnan(w) else F.corner_label(F.CORNER_SIGNS[v.index(w)])
        d = [metrics[k][i] for i in ok if not math.isnan(metrics[k][i])]
        out[f"{k}_draws_lo"] = min(d) if d else math.nan
        out[f"{k}_draws_hi"] = max(d) if d else math.nan
    return out


#: weak gains and a heading bound that the weakest settings leave in the middle of the run
TIGHT = {"fronts.gamma_scale_min": 0.003, "simulation.heading_error_bound_deg": 12.0}
FRONTS_VARIANTS = {
    "headline": {},
    "draws_tight": {"fronts.plant_draws": 3, **TIGHT},
    "box": {"fronts.box_corners": True, "fronts.plant_draws": 3},
    "box_tight": {"fronts.box_corners": True, "fronts.plant_draws": 3, **TIGHT},
    "box_noise": {
        "fronts.box_corners": True,
        "fronts.plant_draws": 2,
        "realism.noise_w_std": [1e-3, 0.0, 1e-3],
        "realism.seed": 4,
        "realism.actuator_lag_s": 0.005,
    },
}


@pytest.mark.parametrize("variant", sorted(FRONTS_VARIANTS))
def test_the_fronts_rows_are_those_of_one_simulate_per_setting(six_s, variant):
    cfg = make_config(
        six_s,
        **{"fronts.gamma_scales": 3, "fronts.adaptation_rates": [2.0, 8.0], **FRONTS_VARIANTS[variant]},
    )
    cfg = resolve_config(cfg)
    rows = F.run_scenario(cfg, "short")
    sets = F.settings(cfg, "short")
    assert len(rows) == len(sets) and len({r["controller"] for r in rows}) == 6
    for row, (ctl, sid, _, kw) in zip(rows, sets, strict=True):
        assert (row["controller"], row["setting"], json.loads(row["overrides"])) == (ctl, sid, kw)
        ref = reference_row_metrics(cfg, "short", ctl, kw)
        assert row["status"] == int(ref["status"]), (ctl, sid)
        for k in METRIC_NAMES:
            assert bits(row[k]) == bits(float(ref.get(k, math.nan))), (ctl, sid, k, row[k], ref.get(k))
        for k in F.band_columns() if cfg["fronts"]["box_corners"] else ():
            assert repr(row[k]) == repr(ref[k]), (ctl, sid, k)
    if "tight" in variant:
        assert any(r["status"] != 0 for r in rows) and any(r["status"] == 0 for r in rows)


def test_the_entry_points_examples():
    """lane_groups' doctests (tests/test_doctests.py lists the older modules)."""
    import doctest

    failed, tried = doctest.testmod(G, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert tried > 0 and failed == 0
