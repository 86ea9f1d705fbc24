"""Desired trajectories: waypoints, C2 continuity, rest-to-rest, bad inputs."""

import numpy as np
import pytest

import afhsm
from afhsm.physics.trajectory import DesiredTrajectory
from tests.conftest import make_config


@pytest.fixture(params=["triangle", "convex"])
def traj(request, base_config):
    return DesiredTrajectory.from_config(base_config, request.param)


def test_passes_through_every_waypoint(traj):
    np.testing.assert_allclose(traj(traj.knots)[:, :2], traj.waypoints, atol=1e-9)


def test_c2_at_every_knot(traj):
    """Value, first and second derivative continuous across interior knots."""
    eps = 1e-7
    for nu, tol in ((0, 1e-5), (1, 1e-5), (2, 1e-4)):
        left = traj(traj.knots[1:-1] - eps, nu)
        right = traj(traj.knots[1:-1] + eps, nu)
        np.testing.assert_allclose(left, right, atol=tol)


def test_analytic_derivatives_match_integrals(traj):
    """w_d(b) - w_d(a) = integral of w_d_dot, and likewise for w_d_dot (Simpson)."""
    t = np.linspace(0, traj.duration, 20001)
    for nu in (0, 1):
        f = traj(t, nu + 1)
        h = t[1] - t[0]
        integral = h / 3 * (f[0] + 4 * f[1:-1:2].sum(0) + 2 * f[2:-1:2].sum(0) + f[-1])
        np.testing.assert_allclose(traj(t[-1:], nu)[0] - traj(t[:1], nu)[0], integral, atol=1e-6)


def test_rest_to_rest(traj):
    np.testing.assert_allclose(traj([0.0, traj.duration], 1), 0.0, atol=1e-12)


def test_time_from_chord_length(base_config):
    tr = DesiredTrajectory.from_config(base_config, "convex")
    assert tr.duration == pytest.approx(100.0)  # 20 chords of 5 m at 1 m/s
    np.testing.assert_allclose(np.diff(tr.knots), 5.0)


def test_tangent_heading_follows_the_path(base_config):
    tr = DesiredTrajectory.from_config(base_config, "triangle")
    # apex (50, 50) is symmetric: tangent horizontal; up-slope 45 deg, down-slope -45 deg
    assert np.degrees(tr.heading_knots[5]) == pytest.approx(0.0, abs=1e-6)
    assert np.degrees(tr.heading_knots[0]) == pytest.approx(45.0)
    assert np.degrees(tr.heading_knots[-1]) == pytest.approx(-45.0)


def test_constant_heading():
    tr = DesiredTrajectory([[0, 0], [1, 1], [2, 0]], heading="constant", heading_deg=30.0)
    t = np.linspace(0, tr.duration, 50)
    np.testing.assert_allclose(tr(t)[:, 2], np.radians(30.0))
    np.testing.assert_allclose(tr(t, 1)[:, 2], 0.0, atol=1e-15)


def test_two_waypoints_is_a_valid_segment():
    tr = DesiredTrajectory([[0, 0], [3, 4]], speed=1.0)
    assert tr.duration == pytest.approx(5.0)
    np.testing.assert_allclose(tr([0.0, 5.0])[:, :2], [[0, 0], [3, 4]], atol=1e-12)


@pytest.mark.parametrize(
    "wp,match",
    [
        ([[0, 0]], "at least two"),
        ([], "at least two|shape"),
        ([[0, 0], [1, float("nan")]], "waypoint 1"),
        ([[0, 0], [1, 1], [1, 1]], "waypoint 2"),
        ([[0, 0, 0], [1, 1, 1]], "shape"),
        ([[0, 0], ["a", 1]], "not an array"),
    ],
)
def test_bad_waypoints(wp, match):
    with pytest.raises(ValueError, match=match):
        DesiredTrajectory(wp)


@pytest.mark.parametrize("speed", [0.0, -1.0, float("nan")])
def test_bad_speed(speed):
    with pytest.raises(ValueError, match="speed"):
        DesiredTrajectory([[0, 0], [1, 0]], speed=speed)


def test_hold_rests_at_the_last_waypoint(base_config):
    """trajectory.hold_s: the run lasts duration + hold, the reference rests at the end."""
    tr = DesiredTrajectory.from_config(base_config, "convex")
    assert tr.hold_s == pytest.approx(base_config["trajectory"]["hold_s"]) and tr.hold_s >= 10.0
    assert tr.t_final == pytest.approx(tr.duration + tr.hold_s)
    t = np.linspace(tr.duration, tr.t_final, 101)
    np.testing.assert_allclose(tr(t)[:, :2], np.tile(tr.waypoints[-1], (101, 1)), atol=1e-12)
    np.testing.assert_allclose(tr(t, 1), 0.0, atol=1e-12)
    np.testing.assert_allclose(tr(t, 2)[1:], 0.0, atol=1e-12)


def test_simulation_runs_through_the_hold(short_config):
    cfg = make_config(short_config, **{"trajectory.hold_s": 3.0})
    r = afhsm.simulate("short", "sm", cfg, record="all")
    assert r.t[-1] == pytest.approx(12.0 + 3.0 - r.setup.dt)
    assert r.meta()["t_final"] == pytest.approx(15.0)


@pytest.mark.parametrize("hold", [-1.0, float("nan"), float("inf"), "5"])
def test_bad_hold(hold):
    with pytest.raises(ValueError, match="hold_s"):
        DesiredTrajectory([[0, 0], [1, 0]], hold_s=hold)


def _config_variants(base):
    """config.yaml as written, with its time keys changed, and with an explicit duration."""
    yield base
    yield make_config(base, **{"trajectory.speed": 0.37, "trajectory.hold_s": 0.0})
    sc = {n: dict(s, duration=17.25) for n, s in base["scenarios"].items()}
    yield make_config(base, scenarios=sc, **{"trajectory.hold_s": 2.5})


def test_run_length_of_the_config_is_the_trajectorys(base_config):
    """afhsm.config.run_seconds (the validation's and the work estimate's run length) is the
    trajectory's t_final, bit for bit, for every scenario of config/config.yaml."""
    from afhsm import config

    assert config.run_seconds is afhsm.physics.trajectory.run_seconds
    assert set(base_config["scenarios"]) >= {"triangle", "convex"}
    for cfg in _config_variants(base_config):
        for name in cfg["scenarios"]:
            traj = DesiredTrajectory.from_config(cfg, name)
            assert config.run_seconds(cfg, name) == traj.t_final == traj.duration + cfg["trajectory"]["hold_s"]
