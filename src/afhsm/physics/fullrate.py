"""Statistics of the 1 kHz control signals, computed at the full control rate.

The switching controllers chatter at the control rate (1 kHz by default): a
0.5 s moving mean, a min/max envelope or a total variation computed from the
decimated samples of the NPZ (every ``simulation.record_every``-th step) aliases,
because consecutive 10 ms samples can catch the same phase of the switching.
The ``afhsm run`` CLI therefore records every step, computes these statistics
here at full rate and writes them to the NPZ sampled at the record instants
(see :data:`NPZ_KEYS`), plus a short full-rate zoom window.

All functions are pure numpy; arrays are ``(N, k)`` with N full-rate steps.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "MEAN_WINDOW_S",
    "ZOOM_S",
    "NPZ_KEYS",
    "window_samples",
    "moving_mean",
    "envelope",
    "total_variation_rate",
    "zoom_slice",
    "full_rate_stats",
]

#: [assumption, presentation] length of the centred moving mean / envelope window, s:
#: 500 control periods, long against the 1 ms switching, short against the 5-20 s
#: segments of the trajectories (Tables 3, 5), so the mean follows each segment.
MEAN_WINDOW_S = 0.5
#: [assumption, presentation] length of the full-rate zoom window stored in the NPZ, s
#: (200 control periods: the individual switchings are still distinguishable in a plot).
ZOOM_S = 0.2

#: NPZ keys written by :func:`full_rate_stats` (n = recorded samples, m = zoom samples)
NPZ_KEYS = {
    "tau_mean": "(n, 3) centred moving mean of tau over stats_window_s, full rate, at t (N, N, N m)",
    "tau_env_lo": "(n, 3) moving minimum of tau over the same window (N, N, N m)",
    "tau_env_hi": "(n, 3) moving maximum of tau over the same window (N, N, N m)",
    "tau_wheel_mean": "(n, 4) moving mean of tau_wheel (N m)",
    "tau_wheel_env_lo": "(n, 4) moving minimum of tau_wheel (N m)",
    "tau_wheel_env_hi": "(n, 4) moving maximum of tau_wheel (N m)",
    "tau_rms": "(3,) RMS of tau over every control step of the run (N, N, N m)",
    "tau_tv": "(3,) total variation of tau per second over every control step (N/s, N/s, N m/s)",
    "tau_wheel_peak": "(4,) max |tau_wheel| per wheel over every control step (N m)",
    "zoom_t": "(m,) full-rate times of the zoom window (s)",
    "zoom_tau": "(m, 3) tau at every control step of the zoom window (N, N, N m)",
    "zoom_tau_wheel": "(m, 4) tau_wheel at every control step of the zoom window (N m)",
    "stats_window_s": "() the window length used (s)",
    "stats_dt": "() the full-rate step the statistics were computed at (s)",
}


def window_samples(dt: float, seconds: float) -> int:
    """Odd number of samples of step ``dt`` (s) covering ``seconds`` (s), at least 1."""
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"sample step dt={dt!r} must be a positive finite number of seconds")
    if not (seconds > 0 and np.isfinite(seconds)):
        raise ValueError(f"window seconds={seconds!r} must be a positive finite number of seconds")
    n = int(round(seconds / dt))
    return max(n | 1, 1)


def moving_mean(y, n: int) -> np.ndarray:
    """Centred moving mean over ``n`` samples along axis 0 (the window shrinks at the ends).

    Parameters
    ----------
    y : array_like, shape (N,) or (N, k)
    n : int, odd window length in samples

    Returns
    -------
    ndarray, same shape as ``y``.
    """
    y = np.asarray(y, dtype=float)
    h = max(int(n), 1) // 2
    c = np.concatenate((np.zeros((1,) + y.shape[1:]), np.cumsum(y, axis=0)), axis=0)
    i = np.arange(y.shape[0])
    lo = np.clip(i - h, 0, y.shape[0])
    hi = np.clip(i + h + 1, 0, y.shape[0])
    cnt = (hi - lo).reshape((-1,) + (1,) * (y.ndim - 1))
    return (c[hi] - c[lo]) / cnt


def envelope(y, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Centred moving minimum and maximum over ``n`` samples along axis 0.

    Returns ``(lo, hi)``, each of the shape of ``y``; at the ends the window is
    truncated to the available samples.
    """
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    y = np.asarray(y, dtype=float)
    n = max(int(n), 1)
    # mode "nearest" repeats the edge sample: the min / max of a truncated window
    return (minimum_filter1d(y, size=n, axis=0, mode="nearest"), maximum_filter1d(y, size=n, axis=0, mode="nearest"))


def total_variation_rate(y, dt: float) -> np.ndarray:
    """Total variation per unit time, ``sum |y[k+1] - y[k]| / (N dt)``, along axis 0."""
    y = np.asarray(y, dtype=float)
    return np.sum(np.abs(np.diff(y, axis=0)), axis=0) / (y.shape[0] * dt)


def zoom_slice(t, centre: float, length: float) -> slice:
    """Index slice of the samples of ``t`` within ``length`` s centred on ``centre`` (clipped)."""
    t = np.asarray(t, dtype=float)
    lo = min(max(centre - length / 2, t[0]), max(t[-1] - length, t[0]))
    i0 = int(np.searchsorted(t, lo - 1e-12))
    i1 = int(np.searchsorted(t, lo + length + 1e-12))
    return slice(i0, max(i1, i0 + 1))


def full_rate_stats(
    t,
    tau,
    tau_wheel,
    every: int,
    *,
    window_s: float = MEAN_WINDOW_S,
    zoom_at: float | None = None,
    zoom_s: float = ZOOM_S,
) -> dict:
    """NPZ keys (:data:`NPZ_KEYS`) of one run from its full-rate record.

    Parameters
    ----------
    t : (N,) s, every control step
    tau : (N, 3) generalised force applied, N, N, N m
    tau_wheel : (N, 4) wheel torques, N m
    every : int
        Record decimation: the statistics are sampled at ``t[::every]`` (the
        instants of the NPZ's other series).
    window_s : float, s
        Moving mean / envelope window.
    zoom_at : float, s, optional
        Centre of the zoom window (default: the middle of the run).
    zoom_s : float, s
        Length of the zoom window.
    """
    t = np.asarray(t, dtype=float)
    tau = np.asarray(tau, dtype=float)
    tau_wheel = np.asarray(tau_wheel, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must have shape (N,), N >= 2, got {t.shape}")
    if tau.shape != (t.size, 3) or tau_wheel.shape != (t.size, 4):
        raise ValueError(f"tau must be ({t.size}, 3) and tau_wheel ({t.size}, 4); got {tau.shape}, {tau_wheel.shape}")
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"every={every!r} must be a positive integer")
    dt = float(np.median(np.diff(t)))
    n = window_samples(dt, window_s)
    out = {}
    for name, y in (("tau", tau), ("tau_wheel", tau_wheel)):
        lo, hi = envelope(y, n)
        out[f"{name}_mean"] = moving_mean(y, n)[::every]
        out[f"{name}_env_lo"] = lo[::every]
        out[f"{name}_env_hi"] = hi[::every]
    out["tau_rms"] = np.sqrt(np.mean(tau * tau, axis=0))
    out["tau_tv"] = total_variation_rate(tau, dt)
    out["tau_wheel_peak"] = np.max(np.abs(tau_wheel), axis=0)
    centre = 0.5 * (t[0] + t[-1]) if zoom_at is None else float(zoom_at)
    if not np.isfinite(centre):
        raise ValueError(f"zoom_at={zoom_at!r} must be a finite time in s")
    z = zoom_slice(t, centre, zoom_s)
    out["zoom_t"] = t[z].copy()
    out["zoom_tau"] = tau[z].copy()
    out["zoom_tau_wheel"] = tau_wheel[z].copy()
    out["stats_window_s"] = np.array(float(window_s))
    out["stats_dt"] = np.array(dt)
    return out
