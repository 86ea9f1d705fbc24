"""Tracking and control-effort metrics, defined once.

The closed-loop kernel accumulates the sums below on the fly at every control
instant ``t_n = n dt`` (n = 0..N-1), so a batch needs no histories;
:func:`from_history` runs the very same accumulator over recorded arrays.  With
``e = w - w_d`` (m, m, rad), ``tau`` the generalised force actually applied
(``T(w)^T tau_wheel / r`` with the plant's T: N, N, N m), ``tau_wheel`` the four
wheel torques (N m) and ``zeta_dot`` the wheel speeds (rad/s), per axis
``a in {x, y, theta}``:

=====================  =====================================================
``rmse_a``             sqrt(1/N sum_n e_a^2)
``max_a``              max_n |e_a|
``maxss_a``            max |e_a| over t_n >= transient_s ("after transient")
``iae_a``              sum_n |e_a| dt      (integral of |e|)
``ise_a``              sum_n e_a^2 dt      (integral of e^2)
``rmse_pos``           sqrt(1/N sum_n (e_x^2 + e_y^2))
``max_pos``            max_n ||(e_x, e_y)||, ``maxss_pos`` after the transient
``tau_rms_a``          sqrt(1/N sum_n tau_a^2)
``tau_peak_a``         max_n |tau_a|
``energy_a``           sum_n tau_a^2 dt    (integral of tau_a^2; N^2 s or N^2 m^2 s)
``tv_a``               sum_n |tau_a(t_n) - tau_a(t_n-1)|  total variation
``energy``             sum_n ||tau_wheel||^2 dt  (N^2 m^2 s; integral of ||tau||^2
                       on the wheel torques, the one unit-consistent norm)
``tau_wheel_rms``      sqrt(1/(4N) sum_n ||tau_wheel||^2)
``tau_wheel_peak``     max_n max_i |tau_wheel,i|
``work``               sum_n sum_i |tau_wheel,i zeta_dot_i| dt, J (mechanical
                       work of the motors, regeneration not credited)
``sat_frac``           fraction of control instants with a wheel torque clipped
=====================  =====================================================

The total variation is the chattering index.  For a switching (sign) law it
grows like 1/dt, so it is comparable only between runs at the same control rate.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._numba_cache import CACHE

__all__ = ["AXES", "METRIC_NAMES", "finalize", "from_history", "NACC", "end_trend"]

AXES = ("x", "y", "theta")

A_E2, A_EMAX, A_ESS, A_EABS = 0, 3, 6, 9
A_POS2, A_POSMAX, A_POSSS = 12, 13, 14
A_T2, A_TMAX, A_TV, A_TPREV, A_HASPREV = 15, 18, 21, 24, 27
A_W2, A_WMAX, A_WORK, A_SAT, A_N = 28, 29, 30, 31, 32
NACC = 33

METRIC_NAMES = tuple(
    [f"{m}_{a}" for m in ("rmse", "max", "maxss", "iae", "ise") for a in AXES]
    + ["rmse_pos", "max_pos", "maxss_pos"]
    + [f"{m}_{a}" for m in ("tau_rms", "tau_peak", "energy", "tv") for a in AXES]
    + ["energy", "tau_wheel_rms", "tau_wheel_peak", "work", "sat_frac"]
)


@njit(cache=CACHE, inline="always")
def _accumulate(acc, e, tau, tau_wheel, zeta_dot, sat, after_transient):
    """Add one control instant to the accumulator ``acc`` (NACC,)."""
    for j in range(3):
        ae = abs(e[j])
        acc[A_E2 + j] += e[j] * e[j]
        acc[A_EABS + j] += ae
        if ae > acc[A_EMAX + j]:
            acc[A_EMAX + j] = ae
        if after_transient and ae > acc[A_ESS + j]:
            acc[A_ESS + j] = ae
        at = abs(tau[j])
        acc[A_T2 + j] += tau[j] * tau[j]
        if at > acc[A_TMAX + j]:
            acc[A_TMAX + j] = at
        if acc[A_HASPREV] > 0.0:
            acc[A_TV + j] += abs(tau[j] - acc[A_TPREV + j])
        acc[A_TPREV + j] = tau[j]
    acc[A_HASPREV] = 1.0
    p2 = e[0] * e[0] + e[1] * e[1]
    acc[A_POS2] += p2
    pe = math.sqrt(p2)
    if pe > acc[A_POSMAX]:
        acc[A_POSMAX] = pe
    if after_transient and pe > acc[A_POSSS]:
        acc[A_POSSS] = pe
    for i in range(4):
        acc[A_W2] += tau_wheel[i] * tau_wheel[i]
        aw = abs(tau_wheel[i])
        if aw > acc[A_WMAX]:
            acc[A_WMAX] = aw
        acc[A_WORK] += abs(tau_wheel[i] * zeta_dot[i])
    acc[A_SAT] += sat
    acc[A_N] += 1.0


def finalize(acc: np.ndarray, dt: float) -> dict:
    """Metric dictionary from an accumulator (see the module table)."""
    n = acc[A_N]
    if n <= 0:
        raise ValueError("no control instant was accumulated")
    m = {}
    for j, a in enumerate(AXES):
        m[f"rmse_{a}"] = math.sqrt(acc[A_E2 + j] / n)
        m[f"max_{a}"] = acc[A_EMAX + j]
        m[f"maxss_{a}"] = acc[A_ESS + j]
        m[f"iae_{a}"] = acc[A_EABS + j] * dt
        m[f"ise_{a}"] = acc[A_E2 + j] * dt
    m["rmse_pos"] = math.sqrt(acc[A_POS2] / n)
    m["max_pos"] = acc[A_POSMAX]
    m["maxss_pos"] = acc[A_POSSS]
    for j, a in enumerate(AXES):
        m[f"tau_rms_{a}"] = math.sqrt(acc[A_T2 + j] / n)
        m[f"tau_peak_{a}"] = acc[A_TMAX + j]
        m[f"energy_{a}"] = acc[A_T2 + j] * dt
        m[f"tv_{a}"] = acc[A_TV + j]
    m["energy"] = acc[A_W2] * dt
    m["tau_wheel_rms"] = math.sqrt(acc[A_W2] / (4.0 * n))
    m["tau_wheel_peak"] = acc[A_WMAX]
    m["work"] = acc[A_WORK] * dt
    m["sat_frac"] = acc[A_SAT] / n
    return {k: float(m[k]) for k in METRIC_NAMES}


@njit(cache=CACHE)
def _accumulate_history(acc, t, e, tau, tau_wheel, zeta_dot, sat, transient_s):
    for n in range(t.shape[0]):
        _accumulate(acc, e[n], tau[n], tau_wheel[n], zeta_dot[n], sat[n], t[n] >= transient_s)


def from_history(t, e, tau, tau_wheel, zeta_dot, saturated, dt, transient_s) -> dict:
    """Metrics of recorded histories, with the kernel's own accumulator.

    Parameters
    ----------
    t : (n,) s; e : (n, 3); tau : (n, 3); tau_wheel : (n, 4); zeta_dot : (n, 4);
    saturated : (n,) bool; dt : float, s (the sample spacing); transient_s : float, s.
    """
    acc = np.zeros(NACC)
    f = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    _accumulate_history(acc, f(t), f(e), f(tau), f(tau_wheel), f(zeta_dot), f(saturated), float(transient_s))
    return finalize(acc, dt)


def end_trend(t, err_abs, window_s: float = 2.0, growth: float = 0.05) -> dict:
    """Does an error still grow at the end of a run?

    Compares the maximum of ``err_abs`` over the last ``window_s`` seconds with its
    maximum over the ``window_s`` seconds before.  A slow error (the position or
    heading error, not a control signal) may be judged from recorded samples.

    Parameters
    ----------
    t : (n,) s, increasing; err_abs : (n,) >= 0 (m or rad); window_s : s;
    growth : relative increase above which the error counts as still growing.

    Returns
    -------
    dict
        ``last_max``, ``previous_max`` and ``growing`` (last > (1 + growth) previous).
    """
    t = np.asarray(t, dtype=float)
    err = np.asarray(err_abs, dtype=float)
    if t.ndim != 1 or t.shape != err.shape or t.size < 2:
        raise ValueError(f"t and err_abs must be 1-D of the same length >= 2, got {t.shape}, {err.shape}")
    if not (window_s > 0 and t[-1] - t[0] >= 2 * window_s):
        raise ValueError(f"window_s={window_s!r} needs a run of at least {2 * window_s} s, got {t[-1] - t[0]:.3g} s")
    last = t >= t[-1] - window_s
    prev = (t >= t[-1] - 2 * window_s) & ~last
    lm, pm = float(err[last].max()), float(err[prev].max())
    return {"last_max": lm, "previous_max": pm, "growing": bool(lm > (1.0 + growth) * pm)}
