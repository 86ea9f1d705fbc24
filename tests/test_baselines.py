"""Baselines (boundary-layer SM, super-twisting SM, computed torque + LQR) and the
anti-windup options of the AFHSM update law (projection, conditional integration)."""

import math

import numpy as np
import pytest

import afhsm
from afhsm import simulate, simulate_batch
from afhsm.engine.design import design_lqr_gain, sta_condition_holds
from afhsm.engine.simulate import Setup
from afhsm.physics.controllers import (
    CONTROLLERS,
    CP_FREEZE,
    CP_K1,
    CP_PROJ,
    CP_SIZE,
    ControllerSpec,
)

from .conftest import make_config

BASELINES = ("sm_tanh", "sta", "ct_lqr")
KEYS = ("rmse_x", "rmse_y", "rmse_theta", "maxss_pos", "tau_rms_x", "energy")


@pytest.fixture(scope="module")
def convex():
    """Default-setting convex runs of every controller (metrics only), built once."""
    return {c: simulate("convex", c, record=None).metrics for c in CONTROLLERS}


@pytest.fixture(scope="module")
def tight(short_config):
    """The 12 s 'short' scenario with wheel-torque limits that saturate part of the time."""
    return {t: make_config(short_config, **{"control.tau_wheel_max": t}) for t in (0.07, 0.05)}


# --- every baseline runs in the same harness ------------------------------------
@pytest.mark.parametrize("controller", BASELINES)
def test_baselines_track_the_convex_path(convex, controller):
    m = convex[controller]
    # the 100 s convex path (20 chords of 5 m at 1 m/s) plus the hold at the last waypoint
    t_final = 100.0 + afhsm.default_config()["trajectory"]["hold_s"]
    assert m["status"] == 0 and m["t_stop"] == pytest.approx(t_final)
    assert np.isfinite([m[k] for k in KEYS]).all()
    # ct_lqr (linear, omega_n = sqrt 2 rad/s) cannot reject the ~0.5 m/s^2 disturbance: decimetres;
    # the sliding-mode baselines stay at millimetres or better
    assert m["maxss_pos"] < (0.5 if controller == "ct_lqr" else 0.01)
    assert m["sat_frac"] == 0.0


@pytest.fixture(scope="module")
def convex_motion(base_config):
    """The convex path without the final hold (metrics only).

    At standstill the wheel speeds sit inside the friction's regularised band
    |zeta_dot| < eps, where lambda_o changes faster than the rate bound the STA gains
    are designed from along the moving DT; the STA then chatters during the hold.  Its
    design properties are tested on the motion it was designed for."""
    cfg = make_config(base_config, **{"trajectory.hold_s": 0.0})
    return cfg, {c: simulate("convex", c, cfg, record=None).metrics for c in CONTROLLERS}


def test_continuous_baselines_do_not_chatter(convex_motion):
    """Chattering index (total variation): sign() SM >> STA > boundary layer ~ computed torque."""
    tv = {c: convex_motion[1][c]["tv_x"] for c in CONTROLLERS}
    assert tv["sta"] < 0.05 * tv["sm"] and tv["sm_tanh"] < 1e-3 * tv["sm"] and tv["ct_lqr"] < 1e-3 * tv["sm"]


@pytest.mark.parametrize("controller", BASELINES)
def test_batch_runs_the_baselines(convex, controller):
    """simulate_batch accepts the new names; the configured plant (1.6 x d, m2, I2) reproduces simulate()."""
    b = simulate_batch("convex", controller, [[1.0, 1.0, 1.0], [1.6, 1.6, 1.6]])
    assert np.all(b.status == 0)
    assert b.metrics["rmse_pos"][1] == convex[controller]["rmse_pos"]


# --- ct_lqr -----------------------------------------------------------------------
def test_lqr_gain_from_python_control():
    d = design_lqr_gain((4.0, 0.0), 1.0)
    np.testing.assert_allclose(d["K"], [2.0, 2.0], rtol=1e-9)
    np.testing.assert_allclose(sorted(d["poles"], key=lambda z: z.imag), [-1 - 1j, -1 + 1j], atol=1e-9)
    # closed form of the double-integrator Riccati equation for Q = diag(q1, q2)
    q1, q2, r = 9.0, 1.0, 0.5
    np.testing.assert_allclose(
        design_lqr_gain((q1, q2), r)["K"], [np.sqrt(q1 / r), np.sqrt(q2 / r + 2 * np.sqrt(q1 / r))], rtol=1e-9
    )
    s = Setup.build("convex", "ct_lqr")
    assert s.spec.lqr_gain == pytest.approx((2.0, 2.0), rel=1e-12)
    np.testing.assert_allclose(s.gains["ct_lqr_Q"], np.diag([4.0, 0.0]))
    assert s.gains["ct_lqr_R"] == 1.0
    assert Setup.build("convex", "ct_lqr", lqr_q=(100.0, 0.0)).spec.lqr_gain == pytest.approx(
        (10.0, np.sqrt(20.0)), rel=1e-9
    )
    with pytest.raises(ValueError, match="ct_lqr"):
        Setup.build("convex", "sm", lqr_q=(1.0, 0.0))


@pytest.mark.parametrize(
    "q, r", [((4.0, 0.0, 0.0, 0.0), 1.0), ((9.0, 0.5, 0.5, 1.0), 0.5), ((1.0, -0.3, -0.3, 3.0), 2.0)]
)
def test_closed_form_lqr_equals_python_control(q, r):
    """The closed-form Riccati solution (CPU-independent bits) is python-control's LQR."""
    import control

    from afhsm.engine.design import _lqr

    K, poles = _lqr(q, r)
    Kc, _, Ec = control.lqr(
        np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), np.reshape(q, (2, 2)), np.array([[r]])
    )
    np.testing.assert_allclose(K, np.ravel(Kc), rtol=1e-12)
    key = lambda z: (z.real, z.imag)  # noqa: E731
    np.testing.assert_allclose(sorted(poles, key=key), sorted(np.ravel(Ec), key=key), rtol=1e-9, atol=1e-12)


def test_lqr_weight_must_be_positive_semidefinite():
    """The closed-form eigenvalue test: an indefinite Q is refused, a singular PSD one is not."""
    with pytest.raises(ValueError, match="positive semidefinite"):
        design_lqr_gain((1.0, 2.0, 2.0, 1.0), 1.0)  # eigenvalues 3, -1
    np.testing.assert_allclose(design_lqr_gain((1.0, 1.0, 1.0, 1.0), 1.0)["K"], [1.0, math.sqrt(3.0)], rtol=1e-12)


def test_lqr_without_position_weight_is_refused():
    with pytest.raises(ValueError, match=r"Q\[0\]\[0\]=0.0"):
        design_lqr_gain((0.0, 1.0), 1.0)


def test_ct_lqr_with_K_2_2_is_sm_without_switching():
    """-K [e1; e2] with K = [2, 2] is the linear part of Eq (44): SM with gamma = 0, up to rounding."""
    a = simulate("convex", "ct_lqr", record=10)
    b = simulate("convex", "sm", record=10, gamma=(0.0, 0.0, 0.0))
    for k, v in b.metrics.items():
        assert a.metrics[k] == pytest.approx(v, rel=1e-10, abs=1e-14), k
    np.testing.assert_allclose(a.w, b.w, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.tau_wheel, b.tau_wheel, rtol=0, atol=1e-12)


# --- sm_tanh ------------------------------------------------------------------------
def test_boundary_layer_rule(convex):
    s = Setup.build("convex", "sm_tanh")
    factor = s.config["robustness"]["baseline_settings"]["boundary_layer_factor"]
    np.testing.assert_array_equal(s.spec.gamma, s.gains["sm"])
    np.testing.assert_allclose(s.spec.boundary_layer, factor * s.gains["sm"] * s.dt, rtol=1e-12)
    # the price of the layer: steady |S2| ~ phi instead of the sign() band gamma dt
    assert convex["sm"]["maxss_pos"] < convex["sm_tanh"]["maxss_pos"] < 2 * factor * convex["sm"]["maxss_pos"]
    with pytest.raises(ValueError, match="boundary_layer > 0"):
        Setup.build("convex", "sm_tanh", boundary_layer=0.0)


def test_tiny_boundary_layer_approaches_sm(convex):
    m = simulate("convex", "sm_tanh", record=None, boundary_layer=1e-9).metrics
    for k in KEYS + ("tv_x",):
        assert m[k] == pytest.approx(convex["sm"][k], rel=0.05), k


# --- sta ----------------------------------------------------------------------------
def _s_procedure_feasible(kappa1, kappa2, delta):
    """Moreno-Osorio Lyapunov function zeta'P zeta with |rho_dot| <= delta, checked exactly: some
    eps > 0 makes [[Q11 - eps delta^2, Q12, k1/2], [Q12, Q22, -1], [k1/2, -1, eps]] positive definite."""
    Q11, Q12, Q22 = kappa1 / 2 * (2 * kappa2 + kappa1**2), -(kappa1**2) / 2, kappa1 / 2
    for eps in np.geomspace(1e-6, 1e6, 3000):
        M = np.array([[Q11 - eps * delta**2, Q12, kappa1 / 2], [Q12, Q22, -1.0], [kappa1 / 2, -1.0, eps]])
        if np.linalg.eigvalsh(M).min() > 0:
            return True
    return False


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
def test_sta_gains_satisfy_the_sufficient_condition(scenario):
    s = Setup.build(scenario, "sta")
    g = s.gains
    for k in ("sta_k1", "sta_k2", "lambda_o_rate_sup", "lambda_o_rate_corners", "input_gain_min_corners"):
        assert np.all(np.isfinite(g[k])) and np.all(g[k] > 0), k
    np.testing.assert_array_equal(s.spec.sta_k1, g["sta_k1"])
    np.testing.assert_array_equal(s.spec.sta_k2, g["sta_k2"])
    assert s.spec.gamma == (0.0, 0.0, 0.0)
    C, b = g["lambda_o_rate_corners"], g["input_gain_min_corners"]
    assert sta_condition_holds(g["sta_k1"], g["sta_k2"], C, b).all()
    # Levant's differentiator tuning k2 = 1.1 C, k1 = 1.5 sqrt(C) does not meet it
    k2_levant = 1.1 * (C / b).max(axis=0)
    assert not sta_condition_holds(1.5 * np.sqrt(k2_levant), k2_levant, C, b).all()
    # the closed-form condition implies the exact S-procedure test on every corner and axis
    for c in range(C.shape[0]):
        for i in range(3):
            assert _s_procedure_feasible(b[c, i] * g["sta_k1"][i], b[c, i] * g["sta_k2"][i], C[c, i]), (c, i)


def test_sta_integrator_estimates_the_disturbance(convex_motion):
    r = simulate("convex", "sta", convex_motion[0], record=10)
    assert np.all(np.isfinite(r.sta_v)) and np.all(r.sta_v[0] == 0.0)
    # on the sliding set S2_dot = 0 the STA term equals lambda_o, and with |S2| ~ 0 that term is -v
    late = r.t > 10.0
    assert np.abs(r.sta_v[late] + r.lambda_o[late]).max() < 0.05 * np.abs(r.lambda_o[late]).max() + 0.02
    assert np.abs(r.S2[late]).max() < 1e-3
    assert simulate("convex", "sm", record=10).sta_v.max() == 0.0


# --- anti-windup of the update law ------------------------------------------------
def test_projection_bounds_every_Lambda(tight):
    cfg = tight[0.05]
    plain = simulate("short", "afhsm", cfg, record=1)
    bound = 0.5 * np.abs(plain.Lambda).max()  # the plain law goes beyond: the projection acts
    r = simulate("short", "afhsm", cfg, record=1, projection=bound)
    assert np.abs(r.Lambda).max() <= bound and np.abs(r.Lambda_final).max() <= bound
    assert np.isclose(np.abs(r.Lambda).max(), bound)
    assert r.metrics["status"] == 0
    g = Setup.build("convex", "afhsm")
    factor = g.config["robustness"]["saturation"]["projection_factor"]
    assert g.gains["projection_suggested"] == pytest.approx(factor * g.gains["lambda_o_sup"].max())


def test_freeze_on_saturation_skips_updates_at_saturated_instants(tight):
    cfg = tight[0.07]
    r = simulate("short", "afhsm", cfg, record=1, freeze_on_saturation=True)
    L = r.Lambda.reshape(len(r.t), -1)
    step = np.abs(np.diff(L, axis=0)).max(axis=1)  # update made at instant n: L[n+1] - L[n]
    sat = r.saturated[:-1]
    assert 0.1 < sat.mean() < 0.9  # both kinds of instants occur
    assert np.all(step[sat] == 0.0)  # no update while a wheel torque is clipped
    assert np.count_nonzero(step[~sat]) > 0.9 * np.count_nonzero(~sat)
    plain = simulate("short", "afhsm", cfg, record=1)
    plain_step = np.abs(np.diff(plain.Lambda.reshape(len(plain.t), -1), axis=0)).max(axis=1)
    assert np.count_nonzero(plain_step[plain.saturated[:-1]]) > 0


@pytest.mark.parametrize("controller", ["sm", "afhsm"])
def test_defaults_are_unchanged(convex, controller):
    m = simulate("convex", controller, record=None, projection=0.0, freeze_on_saturation=False).metrics
    assert m == convex[controller]
    cp = ControllerSpec(controller).as_array()
    assert cp.shape == (CP_SIZE,) and cp[CP_PROJ] == 0.0 and cp[CP_FREEZE] == 0.0
    assert np.all(cp[CP_K1 : CP_K1 + 6] == 0.0)
    meta = simulate(
        "short",
        controller,
        make_config(
            Setup.build("convex", "sm").config,
            **{"scenarios.short": {"waypoints": [[0, 0], [1, 0]], "initial_pose": [0, 0, 0], "duration": 1.0}},
        ),
        record=None,
    ).meta()
    assert not {"projection", "freeze_on_saturation", "boundary_layer", "sta_k1", "lqr_gain"} & set(meta)


def test_spec_validation():
    with pytest.raises(ValueError, match="projection"):
        ControllerSpec("afhsm", projection=-1.0)
    with pytest.raises(ValueError, match="sta_k1"):
        ControllerSpec("sta", sta_k1=(1.0, 1.0))
    with pytest.raises(TypeError, match="freeze_on_saturation"):
        ControllerSpec("afhsm", freeze_on_saturation=1)
    with pytest.raises(ValueError, match="unknown controller"):
        ControllerSpec("pid")
    assert ControllerSpec("sm", boundary_layer=0.01).boundary_layer == 0.01  # scalar stays a float
