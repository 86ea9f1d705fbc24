"""Full-rate statistics of the chattering control signals (afhsm.physics.fullrate, afhsm run NPZ keys)."""

import numpy as np
import pytest
import yaml

from afhsm.engine.simulate import simulate
from afhsm.physics import fullrate as FR

EVERY = 10
DT = 1e-3


def _aliasing_square(n=20000):
    """A 1 kHz switching signal of period 10 steps, +1 for 3 steps then -1 for 7.

    Its true mean is -0.4; every sample at a multiple of 10 steps catches +1, so
    a mean computed from the decimated samples says +1.
    """
    k = np.arange(n)
    return np.where(k % EVERY < 3, 1.0, -1.0)


def test_decimated_mean_aliases_full_rate_mean_does_not():
    t = np.arange(20000) * DT
    y = _aliasing_square()
    tau = np.column_stack([y, 2 * y, -y])
    tw = np.column_stack([y, y, y, y]) * 0.1
    st = FR.full_rate_stats(t, tau, tw, EVERY)
    n = FR.window_samples(DT, FR.MEAN_WINDOW_S)
    mid = slice(n // EVERY, -n // EVERY)  # away from the shrinking ends
    np.testing.assert_allclose(st["tau_mean"][mid, 0], -0.4, atol=0.01)
    np.testing.assert_allclose(st["tau_mean"][mid, 1], -0.8, atol=0.02)
    np.testing.assert_allclose(st["tau_wheel_mean"][mid], -0.04, atol=1e-3)
    # the decimated signal is constant +1: its moving mean is wrong by 1.4
    dec = FR.moving_mean(y[::EVERY], FR.window_samples(DT * EVERY, FR.MEAN_WINDOW_S))
    np.testing.assert_allclose(dec, 1.0)
    # the envelope sees both levels; the decimated one would see only +1
    np.testing.assert_allclose(st["tau_env_lo"][:, 0], -1.0)
    np.testing.assert_allclose(st["tau_env_hi"][:, 0], 1.0)
    assert st["tau_mean"].shape == (2000, 3) and st["tau_wheel_env_hi"].shape == (2000, 4)
    # RMS, total variation, peak at full rate
    np.testing.assert_allclose(st["tau_rms"], [1.0, 2.0, 1.0])
    # 2 switchings of size 2 per 10 steps = 0.4 per step = 400 per s
    np.testing.assert_allclose(st["tau_tv"][0], 400.0, rtol=1e-3)
    np.testing.assert_allclose(st["tau_wheel_peak"], 0.1)
    # zoom window: ZOOM_S of consecutive full-rate samples
    assert np.allclose(np.diff(st["zoom_t"]), DT)
    assert abs(st["zoom_t"][-1] - st["zoom_t"][0] - FR.ZOOM_S) <= DT + 1e-12
    np.testing.assert_array_equal(st["zoom_tau"][:, 0], y[np.round(st["zoom_t"] / DT).astype(int)])


def test_moving_mean_and_envelope_math():
    y = np.array([1.0, -1.0] * 50)
    np.testing.assert_allclose(FR.moving_mean(y, 11)[5:-5], (-y / 11)[5:-5])
    assert FR.moving_mean(np.ones(7), 5).tolist() == [1.0] * 7
    lo, hi = FR.envelope(np.array([0.0, 0, 5, 0, 0, 0, -3]), 3)
    assert hi.tolist() == [0, 5, 5, 5, 0, 0, 0] and lo.tolist() == [0, 0, 0, 0, 0, -3, -3]
    assert FR.window_samples(1e-3, 0.5) == 501


def test_bad_input_names_the_value():
    t = np.arange(100) * DT
    with pytest.raises(ValueError, match="every=0"):
        FR.full_rate_stats(t, np.zeros((100, 3)), np.zeros((100, 4)), 0)
    with pytest.raises(ValueError, match=r"\(100, 3\)"):
        FR.full_rate_stats(t, np.zeros((99, 3)), np.zeros((100, 4)), 1)
    with pytest.raises(ValueError, match="seconds=-1"):
        FR.window_samples(DT, -1)


@pytest.fixture(scope="module")
def cli_npz(short_config, tmp_path_factory):
    from afhsm.cli import main

    d = tmp_path_factory.mktemp("cli")
    cfg = d / "config.yaml"
    cfg.write_text(yaml.safe_dump(short_config))
    out = d / "short_sm.npz"
    assert (
        main(
            ["run", "--scenario", "short", "--controller", "sm", "--config", str(cfg), "--out-npz", str(out), "--quiet"]
        )
        == 0
    )
    return out


def test_cli_npz_has_full_rate_stats_and_unchanged_keys(cli_npz, short_config):
    npz = np.load(cli_npz)
    every = int(short_config["simulation"]["record_every"])
    ref = simulate("short", "sm", short_config)  # record every `every`: the old NPZ contents
    for k, v in ref.series.items():
        np.testing.assert_array_equal(npz[k], v, err_msg=k)
    full = simulate("short", "sm", short_config, record="all").series
    n = FR.window_samples(float(npz["stats_dt"]), float(npz["stats_window_s"]))
    np.testing.assert_allclose(npz["tau_mean"], FR.moving_mean(full["tau"], n)[::every])
    assert npz["tau_mean"].shape == npz["tau"].shape
    assert npz["tau_wheel_env_hi"].shape == npz["tau_wheel"].shape
    assert np.all(npz["tau_env_lo"] <= npz["tau"]) and np.all(npz["tau"] <= npz["tau_env_hi"])
    np.testing.assert_allclose(npz["tau_rms"], np.sqrt(np.mean(full["tau"] ** 2, axis=0)))
    # the zoom is at full rate, after the transient
    assert np.allclose(np.diff(npz["zoom_t"]), float(npz["stats_dt"]))
    assert npz["zoom_t"][0] >= float(npz["transient_s"])
