"""The compiled setup (afhsm.engine._design) reproduces the NumPy implementation it replaced.

``_reference_gains`` is the corner-by-corner NumPy code of
``design_switching_gains`` before it was compiled, kept here verbatim as the oracle.
"""

import numpy as np
import pytest

from afhsm.config import default_config
from afhsm.engine import _design
from afhsm.engine.design import _gain_for_bound, box_corners, design_super_twisting, design_switching_gains
from afhsm.engine.simulate import Setup
from afhsm.physics.controllers import ControllerSpec, _lambda_o_along, input_gain
from afhsm.physics.model import WHEEL_SPEED_MODES, RobotParams
from afhsm.physics.trajectory import DesiredTrajectory


def _reference_gains(
    nominal,
    uncertainty,
    wd,
    times,
    *,
    friction,
    smoothing_speed,
    wheel_speed_mode,
    dist,
    sigma,
    tau_wheel_max,
    margin,
    printed=False,
):
    cp = ControllerSpec("sm", sigma=sigma, tau_wheel_max=tau_wheel_max).as_array()
    p_nom = nominal.as_array()
    f = np.asarray(friction, dtype=np.float64)
    sup, half_range, bmin = np.zeros(3), np.zeros(3), np.full(3, np.inf)
    g_sm, g_af = np.zeros(3), np.zeros(3)
    rate_sup, bmax = np.zeros(3), np.zeros(3)
    corner_rates, corner_bmin = [], []
    lam = np.empty((wd.shape[0], 3))
    thetas = wd[::10, 2]
    dts = np.diff(np.asarray(times, dtype=np.float64))
    for plant in box_corners(nominal, uncertainty):
        _lambda_o_along(
            cp,
            p_nom,
            plant.as_array(),
            f,
            float(smoothing_speed),
            int(wheel_speed_mode),
            dist,
            np.ascontiguousarray(wd),
            np.ascontiguousarray(times),
            printed,
            lam,
        )
        s = np.abs(lam).max(axis=0)
        hr = 0.5 * (lam.max(axis=0) - lam.min(axis=0))
        B = input_gain(nominal, plant, thetas, sigma)
        g_sm = np.maximum(g_sm, _gain_for_bound(s, B))
        g_af = np.maximum(g_af, _gain_for_bound(hr, B))
        sup, half_range = np.maximum(sup, s), np.maximum(half_range, hr)
        diag = B[:, np.arange(3), np.arange(3)]
        bmin = np.minimum(bmin, diag.min(axis=0))
        bmax = np.maximum(bmax, diag.max(axis=0))
        rate = (np.abs(np.diff(lam, axis=0)) / dts[:, None]).max(axis=0)
        rate_sup = np.maximum(rate_sup, rate)
        corner_rates.append(rate)
        corner_bmin.append(diag.min(axis=0))
    sta = design_super_twisting(np.array(corner_rates), np.array(corner_bmin), margin)
    return {
        "sm": margin * g_sm,
        "afhsm": margin * g_af,
        "lambda_o_sup": sup,
        "e_d_sup": half_range,
        "input_gain_min": bmin,
        "input_gain_max": bmax,
        "lambda_o_rate_sup": rate_sup,
        "sta_k1": sta["k1"],
        "sta_k2": sta["k2"],
    }


def _case(scenario="triangle", speed=4.0, psi_deg=10.0, heading="tangent"):
    cfg = default_config()
    cfg["trajectory"]["speed"] = speed
    cfg["trajectory"]["heading"] = heading
    cfg["robot"]["psi_deg"] = psi_deg
    cfg["disturbance"]["phase_deg"] = [10.0, 50.0, 200.0]
    traj = DesiredTrajectory.from_config(cfg, scenario)
    times = np.arange(int(round(traj.t_final * 1000))) * 1e-3
    return cfg, traj, times


@pytest.mark.parametrize("printed", [False, True])
def test_compiled_gains_equal_the_numpy_reference(printed):
    cfg, traj, times = _case()
    wd = traj.sample(times)
    fr, ctl, d = cfg["friction"], cfg["control"], cfg["disturbance"]
    kw = dict(
        friction=np.asarray(fr["f"], float),
        smoothing_speed=fr["smoothing_speed"],
        wheel_speed_mode=WHEEL_SPEED_MODES[fr["wheel_speed"]],
        dist=np.array([d["bias"], d["amplitude"], d["omega"], np.radians(d["phase_deg"])]),
        sigma=0.2,
        tau_wheel_max=ctl["tau_wheel_max"],
        margin=1.3,
    )
    nominal = RobotParams.from_config(cfg["robot"])
    new = design_switching_gains(
        nominal, 0.6, wd, times, lambda_o_formula="eq31_printed" if printed else "corrected", **kw
    )
    ref = _reference_gains(nominal, 0.6, wd, times, printed=printed, **kw)
    for k, v in ref.items():
        np.testing.assert_allclose(new[k], v, rtol=1e-12, atol=1e-14, err_msg=k)


@pytest.mark.parametrize("heading", ["tangent", "constant"])
def test_compiled_trajectory_sampling_equals_scipy(heading):
    _, traj, times = _case(scenario="convex", speed=2.0, heading=heading)
    t = np.concatenate([[-0.5], times, [traj.t_final + 1.0]])  # outside the run too
    np.testing.assert_allclose(_design.sample_trajectory(traj, t), traj.sample(t), rtol=1e-12, atol=1e-12)


def test_setup_uses_the_compiled_sampler():
    cfg, traj, _ = _case(scenario="convex", speed=3.0)
    s = Setup.build("convex", "afhsm", cfg)
    np.testing.assert_allclose(s.wd, traj.sample(np.arange(s.n_steps) * s.dt), rtol=1e-12, atol=1e-12)


def test_setup_pass_does_not_depend_on_the_chunking():
    cfg, traj, times = _case(speed=6.0)
    wd = traj.sample(times)
    nominal = RobotParams.from_config(cfg["robot"])
    corners = np.stack([c.as_array() for c in box_corners(nominal, 0.6)])
    cp = ControllerSpec("sm").as_array()
    dist = np.array([[1.0, 1.0, 0.1], [0.5, 0.5, 0.05], [0.5, 0.7, 0.9], [0.0, 0.0, 0.0]])
    outs = []
    for chunks in (1, 2, 7):
        o = [np.empty((8, 3)) for _ in range(5)] + [np.empty((8, 3, 3))]
        _design._bounds_along(
            cp, nominal.as_array(), corners, np.full(4, 0.2), 0.1, 0, dist, wd, times, False, 10, chunks, *o
        )
        outs.append(o)
    for o in outs[1:]:
        for a, b in zip(o, outs[0], strict=True):
            np.testing.assert_array_equal(a, b)
