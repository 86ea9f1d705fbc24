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
``maxss_a``            max |e_a| over the settled window t_n >= t_settle_a
                       ("after the transient", rule below)
``iae_a``              sum_n |e_a| dt      (integral of |e|)
``ise_a``              sum_n e_a^2 dt      (integral of e^2)
``rmse_pos``           sqrt(1/N sum_n (e_x^2 + e_y^2))
``max_pos``            max_n ||(e_x, e_y)||, ``maxss_pos`` over t_n >= t_settle_pos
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

**The settled window** (per run and per axis a in x, y, theta, pos).  A fixed
window start catches the tail of the initial transient: on the triangle the heading
error is still falling at t = 5 s from its 45 degree start (5.7 mrad there, 0.44
mrad once settled).  So the window starts at the first instant

    t_settle_a = first t >= transient_s at which the largest |e_a| of the rest of the
                 run (the samples from t + settle_s on) is at least the largest |e_a|
                 of [t, t + settle_s),

i.e. the error no longer falls from its transient: the rest of the run comes back to
at least the level it has now.  ``maxss_a`` is then the largest |e_a| from
``t_settle_a`` on, reached at ``t_maxss_a`` >= ``t_settle_a + settle_s``, never on the
window's first sample.  The candidate starts lie on a grid of ``grid_s`` (the
metrics.grid_s key); the maxima are exact at the control rate (block maxima of every
sample, :data:`NBLK` numbers per block of grid_s).  A run whose error still falls at
its end is judged on its last ``settle_s`` (and ``t_maxss_a - t_settle_a <
settle_s`` shows it); a run that stops before ``transient_s`` has ``maxss_a = 0``.
``t_settle_a`` and ``t_maxss_a`` (s) are returned beside the metrics
(:data:`WINDOW_NAMES`), so the report can show where each maximum occurs.

The total variation is the chattering index.  For a switching (sign) law it
grows like 1/dt, so it is comparable only between runs at the same control rate.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.lib.stride_tricks import sliding_window_view

from ..numerics._numba_cache import CACHE

__all__ = [
    "AXES",
    "METRIC_NAMES",
    "WINDOW_NAMES",
    "Window",
    "accumulated",
    "end_trend",
    "finalize",
    "from_history",
    "new_acc",
]

AXES = ("x", "y", "theta")

# the accumulator: a header of NACC sums and maxima, then one block of NBLK per grid_s
A_E2, A_EMAX, A_EABS = 0, 3, 6
A_POS2, A_POSMAX = 9, 10
A_T2, A_TMAX, A_TV, A_TPREV, A_HASPREV = 11, 14, 17, 20, 23
A_W2, A_WMAX, A_WORK, A_SAT, A_N = 24, 25, 26, 27, 28
A_BLOCK, A_BMIN, A_SETTLE = 29, 30, 31  # steps per block, first candidate block, blocks of settle_s
NACC = 32
#: per block: max |e_x|, |e_y|, |e_theta|, ||e_xy|| of its samples, then the step of each
NBLK = 8
WINDOW_AXES = ("x", "y", "theta", "pos")

#: the 35 metric names, in the order :func:`finalize` returns them (module table above):
#: error metrics per axis (rmse, max, maxss, iae, ise of x, y, theta), the position's
#: (rmse_pos, max_pos, maxss_pos), the effort per axis (tau_rms, tau_peak, energy, tv)
#: and the wheels' (energy, tau_wheel_rms, tau_wheel_peak, work, sat_frac)
METRIC_NAMES = tuple(
    [f"{m}_{a}" for m in ("rmse", "max", "maxss", "iae", "ise") for a in AXES]
    + ["rmse_pos", "max_pos", "maxss_pos"]
    + [f"{m}_{a}" for m in ("tau_rms", "tau_peak", "energy", "tv") for a in AXES]
    + ["energy", "tau_wheel_rms", "tau_wheel_peak", "work", "sat_frac"]
)
#: where each settled window starts and where its maximum lies, s (module docstring)
WINDOW_NAMES = tuple([f"t_settle_{a}" for a in WINDOW_AXES] + [f"t_maxss_{a}" for a in WINDOW_AXES])


class Window(NamedTuple):
    """The settled-window rule's settings, s (metrics.transient_s, settle_s, grid_s).

    Attributes
    ----------
    transient_s : float
        No settled window starts before this time, s.
    settle_s : float
        Length of the window whose maximum a later maximum must reach, s.
    grid_s : float
        Block length of the window's grid, s.

    See Also
    --------
    new_acc : an accumulator with this rule.

    Examples
    --------
    >>> import afhsm
    >>> from afhsm.physics.metrics import Window
    >>> Window.of(afhsm.default_config())
    Window(transient_s=5.0, settle_s=1.0, grid_s=0.1)
    >>> Window(transient_s=1.0, settle_s=0.5, grid_s=0.1).steps(0.001)  # (block, b_min, k)
    (100, 10, 5)
    """

    transient_s: float
    settle_s: float
    grid_s: float

    @classmethod
    def of(cls, cfg: dict) -> Window:
        """The rule of a configuration's ``metrics`` section."""
        m = cfg["metrics"]
        return cls(float(m["transient_s"]), float(m["settle_s"]), float(m["grid_s"]))

    def steps(self, dt: float) -> tuple[int, int, int]:
        """``(block, b_min, k)``: steps per block of grid_s, the first block starting at
        or after transient_s, the blocks spanning settle_s (rounded up)."""
        block = max(1, round(self.grid_s / dt))
        min_steps = math.ceil(self.transient_s / dt - 1e-9)
        settle_steps = max(1, math.ceil(self.settle_s / dt - 1e-9))
        return block, -(-min_steps // block), max(1, -(-settle_steps // block))


def new_acc(n_steps: int, dt: float, window: Window, batch: int | None = None) -> np.ndarray:
    """A zeroed accumulator for runs of ``n_steps`` control steps.

    Block maxima start at -1 (below any |e|), so a block's first sample always sets its
    maximum and step.

    Parameters
    ----------
    n_steps : int
        Control instants of the run.
    dt : float
        Control step, s.
    window : Window
        The settled-window rule (its ``grid_s`` sets the block count nb).
    batch : int, optional
        Number of runs; None for one.

    Returns
    -------
    ndarray, shape (NACC + NBLK nb,), or (batch, NACC + NBLK nb)
        Filled by the kernel (or :func:`from_history`), read by :func:`finalize`.

    See Also
    --------
    accumulated, finalize

    Examples
    --------
    >>> from afhsm.physics.metrics import Window, accumulated, new_acc
    >>> w = Window(1.0, 0.5, 0.1)
    >>> new_acc(3000, 0.001, w).shape, new_acc(3000, 0.001, w, batch=4).shape
    ((272,), (4, 272))
    >>> accumulated(new_acc(3000, 0.001, w))
    0
    """
    block, b_min, k = window.steps(dt)
    nb = -(-int(n_steps) // block)
    acc = np.zeros(NACC + NBLK * nb)
    acc[A_BLOCK], acc[A_BMIN], acc[A_SETTLE] = block, b_min, k
    acc[NACC:] = -1.0
    return acc if batch is None else np.repeat(acc[None], batch, axis=0)


def accumulated(acc: np.ndarray) -> int:
    """The number of control instants in ``acc`` (0: the run stopped before its first)."""
    return int(acc[A_N])


@njit(cache=CACHE, inline="always")
def accumulate_step(acc, e, tau, tau_wheel, zeta_dot, sat, n, blk):
    """Add control instant ``n`` to the accumulator ``acc`` (:func:`new_acc`).

    ``blk`` = ``NACC + NBLK * (n // block)``, the offset of the instant's block, which the
    caller advances by NBLK every ``block`` instants (:func:`next_block`): no integer
    division on the per-step path.
    """
    for j in range(3):
        ae = abs(e[j])
        acc[A_E2 + j] += e[j] * e[j]
        acc[A_EABS + j] += ae
        if ae > acc[A_EMAX + j]:
            acc[A_EMAX + j] = ae
        if ae > acc[blk + j]:
            acc[blk + j] = ae
            acc[blk + 4 + j] = n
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
    if pe > acc[blk + 3]:
        acc[blk + 3] = pe
        acc[blk + 7] = n
    for i in range(4):
        acc[A_W2] += tau_wheel[i] * tau_wheel[i]
        aw = abs(tau_wheel[i])
        if aw > acc[A_WMAX]:
            acc[A_WMAX] = aw
        acc[A_WORK] += abs(tau_wheel[i] * zeta_dot[i])
    acc[A_SAT] += sat
    acc[A_N] += 1.0


def settled_window(v: np.ndarray, b_min: int, k: int) -> tuple[int, int]:
    """The settled window of block maxima ``v`` (nb,): ``(b_s, b_max)``, the first block
    ``b >= b_min`` with ``max v[b + k:] >= max v[b : b + k]`` and the block of the
    largest ``v`` from there on (its first occurrence); without such a block, the last
    ``k`` blocks (not before ``b_min``).  ``(nb, nb)`` when ``b_min >= nb``."""
    nb = v.shape[0]
    if b_min >= nb:
        return nb, nb
    if nb - k > b_min:
        far = np.maximum.accumulate(v[::-1])[::-1][k:]  # far[b] = max v[b + k:]
        near = sliding_window_view(v, k).max(axis=1)[: nb - k]  # near[b] = max v[b : b + k]
        ok = np.flatnonzero(far[b_min:] >= near[b_min : nb - k])
        if ok.size:
            b_s = b_min + int(ok[0])
            return b_s, b_s + k + int(np.argmax(v[b_s + k :]))
    b_s = max(b_min, nb - k)
    return b_s, b_s + int(np.argmax(v[b_s:]))


def finalize(acc: np.ndarray, dt: float) -> dict:
    """Metric dictionary from an accumulator (see the module table).

    Parameters
    ----------
    acc : ndarray, shape (NACC + NBLK nb,)
        One run's accumulator (:func:`new_acc`), filled by the kernel.
    dt : float
        Control step, s.

    Returns
    -------
    dict
        Every name of :data:`METRIC_NAMES`, then :data:`WINDOW_NAMES`, as floats in the
        units of the module table (m, rad, N, N m, s, J).

    Raises
    ------
    ValueError
        When no control instant was accumulated.

    See Also
    --------
    from_history : the same metrics from recorded arrays.

    Examples
    --------
    >>> from afhsm.physics.metrics import Window, finalize, new_acc
    >>> finalize(new_acc(3000, 0.001, Window(1.0, 0.5, 0.1)), 0.001)
    Traceback (most recent call last):
    ...
    ValueError: no control instant was accumulated
    """
    n = acc[A_N]
    if n <= 0:
        raise ValueError("no control instant was accumulated")
    block, b_min, k = int(acc[A_BLOCK]), int(acc[A_BMIN]), int(acc[A_SETTLE])
    blocks = acc[NACC : NACC + NBLK * (-(-int(n) // block))].reshape(-1, NBLK)
    m = {}
    for j, a in enumerate(WINDOW_AXES):
        b_s, b_max = settled_window(blocks[:, j], b_min, k)
        if b_s >= blocks.shape[0]:  # stopped before transient_s: no window
            m[f"maxss_{a}"], m[f"t_settle_{a}"] = 0.0, b_min * block * dt
            m[f"t_maxss_{a}"] = m[f"t_settle_{a}"]
        else:
            m[f"maxss_{a}"] = blocks[b_max, j]
            m[f"t_settle_{a}"] = b_s * block * dt
            m[f"t_maxss_{a}"] = blocks[b_max, 4 + j] * dt
    for j, a in enumerate(AXES):
        m[f"rmse_{a}"] = math.sqrt(acc[A_E2 + j] / n)
        m[f"max_{a}"] = acc[A_EMAX + j]
        m[f"iae_{a}"] = acc[A_EABS + j] * dt
        m[f"ise_{a}"] = acc[A_E2 + j] * dt
    m["rmse_pos"] = math.sqrt(acc[A_POS2] / n)
    m["max_pos"] = acc[A_POSMAX]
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
    return {k: float(m[k]) for k in METRIC_NAMES + WINDOW_NAMES}


@njit(cache=CACHE, inline="always")
def next_block(acc, blk, in_block):
    """``(blk, in_block)`` after one more instant: the block offset of :func:`accumulate_step` and
    the instants already in that block; a block holds ``acc[A_BLOCK]`` instants."""
    in_block += 1
    if in_block == acc[A_BLOCK]:
        return blk + NBLK, 0
    return blk, in_block


@njit(cache=CACHE)
def _accumulate_history(acc, e, tau, tau_wheel, zeta_dot, sat):
    blk, in_block = NACC, 0
    for n in range(e.shape[0]):
        accumulate_step(acc, e[n], tau[n], tau_wheel[n], zeta_dot[n], sat[n], n, blk)
        blk, in_block = next_block(acc, blk, in_block)


def from_history(t, e, tau, tau_wheel, zeta_dot, saturated, dt, window: Window) -> dict:
    """Metrics of recorded histories, with the kernel's own accumulator.

    Parameters
    ----------
    t : array_like, shape (n,)
        The control instants n dt from 0, s.
    e : array_like, shape (n, 3)
        Tracking error w - w_d (m, m, rad).
    tau : array_like, shape (n, 3)
        Generalised force applied (N, N, N m).
    tau_wheel : array_like, shape (n, 4)
        Wheel torques, N m.
    zeta_dot : array_like, shape (n, 4)
        Wheel speeds, rad/s.
    saturated : array_like of bool, shape (n,)
        Whether a wheel torque was clipped at each instant.
    dt : float
        Sample spacing, s.
    window : Window
        The settled-window rule.

    Returns
    -------
    dict
        As :func:`finalize`.

    Raises
    ------
    ValueError
        When ``t`` is not the instants n dt from 0.

    See Also
    --------
    finalize, afhsm.simulate : whose ``metrics`` come from the same accumulator.

    Examples
    --------
    A constant 1 cm error in x for 3 s, unit forces, wheels at 0.5 N m and 2 rad/s:

    >>> import numpy as np
    >>> from afhsm.physics.metrics import Window, from_history
    >>> n, dt = 3000, 0.001
    >>> t = np.arange(n) * dt
    >>> e = np.zeros((n, 3)); e[:, 0] = 0.01
    >>> m = from_history(t, e, np.ones((n, 3)), np.full((n, 4), 0.5), np.full((n, 4), 2.0),
    ...                  np.zeros(n, bool), dt, Window(1.0, 0.5, 0.1))
    >>> [round(m[k], 6) for k in ("rmse_x", "iae_x", "tau_rms_y", "energy", "work", "sat_frac")]
    [0.01, 0.03, 1.0, 3.0, 12.0, 0.0]
    """
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1 or t.size == 0 or abs(t[0]) > 1e-9 * dt or (t.size > 1 and not np.allclose(np.diff(t), dt)):
        raise ValueError(f"t must be the control instants n dt from 0 with dt = {dt!r}")
    acc = new_acc(t.size, dt, window)
    f = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    _accumulate_history(acc, f(e), f(tau), f(tau_wheel), f(zeta_dot), f(saturated))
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

    Raises
    ------
    ValueError
        When ``t`` and ``err_abs`` are not 1-D of one length >= 2, or the run is shorter
        than ``2 window_s``.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.physics.metrics import end_trend
    >>> t = np.linspace(0.0, 4.0, 401)
    >>> end_trend(t, 0.01 * np.exp(-t), window_s=1.0)["growing"]
    False
    >>> end_trend(t, 0.01 * t, window_s=1.0)["growing"]
    True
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
