"""Closed loop: Lyapunov decrease, paper-literal variants, errata, integrator convergence."""

import json
import subprocess
import sys

import numpy as np
import pytest

import afhsm
from afhsm import SimulationDiverged, simulate, simulate_batch
from afhsm.engine.simulate import Setup
from afhsm.physics.metrics import Window, from_history
from afhsm.physics.model import inertia_matrix

from .conftest import make_config


# --- Lyapunov function of Eq (46) ------------------------------------------------
def test_lambda_o_vanishes_on_the_nominal_case(nominal_config):
    r = simulate("short", "afhsm", nominal_config, record="all")
    assert np.abs(r.lambda_o).max() < 1e-9
    assert r.setup.gains["afhsm"].max() < 1e-9 and r.setup.gains["sm"].max() < 1e-9


@pytest.mark.parametrize("wheel_speed", ["velocity", "eq7_printed"])
def test_controller_and_plant_use_the_same_wheel_speed_form(nominal_config, wheel_speed):
    """friction.wheel_speed reaches the friction term of p (Eq 18) as well as the plant's
    Eq (7): with the exact model, no disturbance and sigma = 0 the realised lambda_o
    (Eq 30) and its a priori bound vanish under either form; a controller that kept
    the velocity form against the printed plant would leave the friction mismatch."""
    cfg = make_config(nominal_config, **{"friction.wheel_speed": wheel_speed})
    r = simulate("short", "sm", cfg, record="all")
    assert r.setup.spec.wheel_speed == wheel_speed
    assert np.abs(r.lambda_o).max() < 1e-9
    assert r.setup.gains["lambda_o_sup"].max() < 1e-9


def test_controller_spec_rejects_an_unknown_wheel_speed_form():
    from afhsm.physics.controllers import ControllerSpec

    with pytest.raises(ValueError, match="wheel_speed='positions'"):
        ControllerSpec("sm", wheel_speed="positions")


@pytest.mark.parametrize("controller", ["sm", "afhsm"])
def test_V_decreases_with_the_derived_controller(nominal_config, controller):
    # the proof assumes a C2 reference (Sec 3); the hold adds an acceleration step at the
    # end of the motion (a clamped cubic spline stops with finite deceleration), which
    # the ZOH sees for one period: test the motion itself (see test_hold_... below)
    cfg = make_config(nominal_config, **{"trajectory.hold_s": 0.0})
    r = simulate("short", controller, cfg, record="all")
    V = r.V
    assert V[-1] < 1e-3 * V[0]
    # V_dot = -2|S1|^2 - 2|S2|^2 < 0: non-increasing up to the ZOH discretisation
    assert np.diff(V).max() <= 1e-6 * V[0]


def test_hold_adds_one_reference_acceleration_step(nominal_config):
    """With the hold, w_d_ddot steps from the spline's end value to 0 at t = duration:
    V may rise at that single control instant only, by far less than its size."""
    r = simulate("short", "afhsm", nominal_config, record="all")
    wdd = np.diff(r.setup.wd[:, 6:9], axis=0)
    jumps = np.flatnonzero(np.abs(wdd).max(axis=1) > 1e-3)
    dur = r.setup.trajectory.duration
    assert len(jumps) == 1 and abs(r.t[jumps[0] + 1] - dur) <= r.setup.dt
    dV = np.diff(r.V)
    rises = np.flatnonzero(dV > 1e-6 * r.V[0])
    assert set(rises) <= {jumps[0], jumps[0] + 1}
    assert dV.max() < 1e-5 * r.V[0]


def test_V_decreases_with_a_disturbance_only_for_the_derived_update_law(nominal_config):
    """A constant disturbance the estimator must learn: V of Eq (46) decreases at every
    step with Lambda_dot = +eta psi' S2 and grows with Eq (53) as printed."""
    cfg = make_config(nominal_config, **{"disturbance.bias": [1.0, -1.0, 0.05], "scenarios.short.duration": 30.0})
    r = simulate("short", "afhsm", cfg, record="all")
    assert np.diff(r.V).max() <= 1e-9 * r.V[0]
    assert r.V[-1] < 0.2 * r.V[0]
    # V_dot <= 0 bounds Lambda_tilde but does not make it vanish (no persistent
    # excitation); the sliding variables do converge (Barbalat)
    assert np.linalg.norm(r.S1[-1]) < 0.1 * np.linalg.norm(r.S1[0])
    lam = np.linalg.solve(inertia_matrix(r.setup.plant, r.w[-1, 2]), [1.0, -1.0, 0.05])
    assert np.all(np.abs(r.lambda_hat[-1] - lam) < np.abs(lam))  # learned the right sign
    bad = simulate("short", "afhsm", cfg, record="all", adaptation="eq53", on_divergence="return")
    assert bad.V[-1] > 10 * bad.V[0]


@pytest.mark.parametrize("variant", [{"surface": "eq26"}, {"adaptation": "eq53"}])
def test_paper_literal_variants_diverge(variant):
    """Eq (26) as printed and Eq (53) as printed are unstable on the paper's scenario 1."""
    with pytest.raises(SimulationDiverged, match=r"scenario='triangle' controller='afhsm'.*t=\d"):
        simulate("triangle", "afhsm", **variant)


def test_printed_update_law_drifts_on_scenario_2():
    """Eq (53) as printed: within the 100 s of scenario 2 the estimate drifts away and V grows."""
    good = simulate("convex", "afhsm", record=10)
    bad = simulate("convex", "afhsm", record=10, adaptation="eq53", on_divergence="return")
    assert bad.V[-1] > 10 * bad.V[0] and good.V[-1] <= good.V[0]
    assert bad.metrics["max_pos"] > 10 * good.metrics["max_pos"]
    with pytest.raises(SimulationDiverged, match="surface=eq26"):
        simulate("convex", "afhsm", surface="eq26")


def test_eq26_surface_does_not_converge_on_the_nominal_case(nominal_config):
    """On S2 = e2 - e1 = 0 the error obeys e1_dot = +e1: with the linear terms of Eq (44)
    alone (gamma = 0 here) e1 is only marginally stable and keeps its initial offset."""
    good = simulate("short", "sm", nominal_config, record="all")
    bad = simulate("short", "sm", nominal_config, record="all", surface="eq26")
    e0 = np.linalg.norm(good.S1[0, :2])
    assert np.linalg.norm(good.S1[-1, :2]) < 1e-3 * e0
    assert np.linalg.norm(bad.S1[-1, :2]) > 0.3 * e0


def test_divergence_can_be_returned_instead_of_raised():
    r = simulate("convex", "afhsm", surface="eq26", on_divergence="return")
    assert r.metrics["status"] == 2 and 0 < r.metrics["t_stop"] < 100
    assert np.all(np.isfinite(r.w))


# --- Eq (31): the corrected total disturbance matches the plant -----------------
def test_eq31_corrected_matches_realised_lambda_o(short_config):
    """With exact parameters lambda_o = -sigma/(1+sigma) tau_w + Delta tau + I^-1 delta."""
    cfg = make_config(short_config, **{"uncertainty": 0.0, "friction.f": [0.0] * 4})
    r = simulate("short", "sm", cfg, record="all")
    s = r.setup
    sigma = s.spec.sigma
    delta = s.dist[0] + s.dist[1] * np.sin(s.dist[2] * r.t[:, None] + s.dist[3])
    lam = np.array([np.linalg.solve(inertia_matrix(s.plant, th), d) for th, d in zip(r.w[:, 2], delta, strict=True)])
    corrected = -sigma / (1 + sigma) * r.tau_w + r.delta_tau + lam
    printed = -sigma / (1 + sigma) + r.delta_tau + lam
    err_c = np.abs(corrected - r.lambda_o).max()
    err_p = np.abs(printed - r.lambda_o).max()
    assert err_c < 1e-9
    assert err_p > 1e3 * err_c


# --- switching gains -------------------------------------------------------------
def test_gain_rule(base_config, nominal_config):
    s = Setup.build("convex", "afhsm", base_config)
    g = s.gains
    # sup|lambda| >= half its range, and (D - O)^-1 >= 0: the AFHSM gain never exceeds SM's
    assert np.all(g["e_d_sup"] <= g["lambda_o_sup"] + 1e-12)
    assert np.all(g["afhsm"] <= g["sm"] + 1e-12)
    np.testing.assert_allclose(s.spec.gamma, g["afhsm"])
    assert Setup.build("convex", "sm", base_config).spec.gamma == tuple(g["sm"])
    # without parametric uncertainty and sigma = 0 the input gain is I: gamma = margin * bound
    cfg = make_config(nominal_config, **{"disturbance.bias": [1.0, -1.0, 0.05]})
    g0 = Setup.build("short", "sm", cfg).gains
    np.testing.assert_allclose(g0["input_gain_min"], 1.0, rtol=1e-12)
    np.testing.assert_allclose(g0["sm"], cfg["control"]["gain_margin"] * g0["lambda_o_sup"], rtol=1e-9)


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
def test_sm_gain_keeps_the_sliding_mode(scenario):
    """The a priori SM gain is valid in the closed loop: after the reaching phase S2 stays
    in the discrete sliding band |S2| ~ gamma dt of a 1 kHz sign() law."""
    r = simulate(scenario, "sm", record=1)
    band = np.array(r.setup.spec.gamma) * r.setup.dt
    assert np.all(np.abs(r.S2[r.t > 10.0]).max(axis=0) < 2.0 * band)


def test_too_much_uncertainty_is_reported(base_config):
    cfg = make_config(base_config, uncertainty=0.95)
    with pytest.raises(ValueError, match="no switching gain satisfies the sliding condition"):
        Setup.build("convex", "sm", cfg)


# --- recording modes, batch, metrics ---------------------------------------------
def test_metrics_identical_for_all_recording_modes(short_config):
    a = simulate("short", "afhsm", short_config, record=None).metrics
    b = simulate("short", "afhsm", short_config, record="all").metrics
    c = simulate("short", "afhsm", short_config, record=7).metrics
    assert a == b == c


def test_on_the_fly_metrics_equal_metrics_of_the_history(short_config):
    r = simulate("short", "afhsm", short_config, record="all")
    m = from_history(
        r.t,
        r.w - r.w_d,
        r.tau,
        r.tau_wheel,
        r.zeta_dot,
        r.saturated,
        r.setup.dt,
        Window.of(r.setup.config),
    )
    for k, v in m.items():
        assert r.metrics[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k


def test_metric_definitions_on_a_known_signal():
    t = np.arange(1000) * 0.01
    e = np.zeros((1000, 3))
    e[:, 0] = 0.3
    e[:, 1] = np.where(t < 5, 1.0, 0.1)
    tau = np.zeros((1000, 3))
    tau[:, 2] = np.where(np.arange(1000) % 2, 1.0, -1.0)
    tw = np.full((1000, 4), 0.5)
    z = np.full((1000, 4), 2.0)
    m = from_history(t, e, tau, tw, z, np.zeros(1000), 0.01, Window(5.0, 1.0, 0.1))
    assert m["rmse_x"] == pytest.approx(0.3) and m["iae_x"] == pytest.approx(3.0)
    assert m["max_y"] == 1.0 and m["maxss_y"] == pytest.approx(0.1)
    assert m["tv_theta"] == pytest.approx(2.0 * 999) and m["tau_rms_theta"] == pytest.approx(1.0)
    assert m["energy"] == pytest.approx(4 * 0.25 * 10.0) and m["work"] == pytest.approx(4 * 1.0 * 10.0)


def test_batch_equals_single_runs(short_config):
    u = short_config["uncertainty"]
    factors = np.array([[1 + u, 1 + u, 1 + u], [0.7, 1.2, 0.9]])
    b = simulate_batch("short", "afhsm", factors, short_config)
    single = simulate("short", "afhsm", short_config, record=None).metrics
    for k in ("rmse_x", "rmse_theta", "energy", "tv_y"):
        assert b.metrics[k][0] == pytest.approx(single[k], rel=1e-12)
    assert b.metrics["rmse_x"][1] != b.metrics["rmse_x"][0]
    assert np.all(b.status == 0)


# --- convergence ------------------------------------------------------------------
def test_rk4_plant_converges_at_fourth_order(short_config):
    """Same control instants, plant substeps 1, 2, 4: the error ratio is ~16.

    On the motion only (hold_s = 0): parked during the hold, the wheels sit inside the
    friction's regularised band |zeta_dot| < eps, whose steep slope keeps 100 Hz RK4
    out of its asymptotic regime (ratios 7-44, reaching 14-52 one halving later)."""
    ends = []
    for sub in (1, 2, 4, 8):
        cfg = make_config(short_config, **{"control.substeps": sub, "control.rate_hz": 100, "trajectory.hold_s": 0.0})
        r = simulate("short", "afhsm", cfg, record=None, gamma=(0.0, 0.0, 0.0))
        ends.append(np.array([r.metrics[k] for k in ("ise_x", "ise_y", "ise_theta", "energy")]))
    d1, d2 = np.abs(ends[0] - ends[1]), np.abs(ends[1] - ends[2])
    ratio = d1 / d2
    assert np.all(ratio > 10), ratio


@pytest.mark.parametrize("controller", ["sm", "afhsm"])
def test_metrics_converge_as_the_control_step_halves(short_config, controller):
    """Error and effort metrics converge (the total variation of sign() does not: 1/dt)."""
    keys = ("rmse_x", "rmse_y", "iae_theta", "tau_rms_x", "energy", "work")
    vals = []
    for rate in (500, 1000, 2000, 4000):
        cfg = make_config(short_config, **{"control.rate_hz": rate})
        m = simulate("short", controller, cfg, record=None).metrics
        vals.append(np.array([m[k] for k in keys]))
    rel = np.abs(vals[3] - vals[2]) / np.abs(vals[3])
    assert np.all(rel < 0.01), dict(zip(keys, rel, strict=True))


# --- bad input --------------------------------------------------------------------
@pytest.mark.parametrize(
    "key,value,match",
    [
        ("uncertainty", -0.1, "uncertainty"),
        ("uncertainty", "lots", "uncertainty"),
        ("uncertainty", float("nan"), "uncertainty"),
        ("scenarios.bad", {"waypoints": [[0, 0]], "initial_pose": [0, 0, 0]}, "scenarios.bad.waypoints"),
        ("scenarios.bad", {"waypoints": [[0, 0], [1]], "initial_pose": [0, 0, 0]}, "scenarios.bad.waypoints.1"),
        ("scenarios.bad", {"waypoints": [[0, 0], [1, "x"]], "initial_pose": [0, 0, 0]}, "scenarios.bad.waypoints.1.1"),
        ("controllers", ["sm", "pid"], "controllers.1"),
        ("control.rate_hz", 0, "control.rate_hz"),
        ("control.rate_hz", -100, "control.rate_hz"),
        ("robot.m2", -3.1, "robot.m2"),
        ("robot.psi_deg", 45.0, "psi"),
    ],
)
def test_bad_config_is_rejected_naming_the_key(base_config, key, value, match):
    cfg = make_config(base_config, **{key: value})
    with pytest.raises(ValueError, match=match):
        afhsm.validate_config(cfg)


def test_unknown_names_are_rejected():
    with pytest.raises(ValueError, match="unknown controller 'pid'"):
        simulate("convex", "pid")
    with pytest.raises(ValueError, match="unknown scenario 'circle'"):
        simulate("circle", "sm")


# --- CLI ------------------------------------------------------------------------
def test_cli_writes_npz_and_json(tmp_path, short_config):
    import yaml

    cfgp = tmp_path / "c.yaml"
    cfgp.write_text(yaml.safe_dump(short_config))
    npz, js = tmp_path / "s.npz", tmp_path / "s.json"
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "afhsm",
            "run",
            "--scenario",
            "short",
            "--controller",
            "sm",
            "--config",
            str(cfgp),
            "--out-npz",
            str(npz),
            "--out-json",
            str(js),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "short x sm" in out.stdout
    d = np.load(npz)
    n = d["t"].shape[0]
    for key, shape in (("w", (n, 3)), ("w_d", (n, 3)), ("tau", (n, 3)), ("tau_wheel", (n, 4))):
        assert d[key].shape == shape
    meta = json.loads(js.read_text())
    assert meta["metrics"]["rmse_x"] > 0 and meta["meta"]["controller"] == "sm"


def test_cli_failure_leaves_no_output(tmp_path):
    npz, js = tmp_path / "s.npz", tmp_path / "s.json"
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "afhsm",
            "run",
            "--scenario",
            "nowhere",
            "--controller",
            "sm",
            "--out-npz",
            str(npz),
            "--out-json",
            str(js),
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2 and "unknown scenario 'nowhere'" in out.stderr
    assert list(tmp_path.iterdir()) == []
