"""Compiled setup: the a priori gain bounds of all 8 box corners in one pass.

:func:`afhsm.engine.design.design_switching_gains` needs, for every corner of the
uncertainty box and along the whole desired trajectory, the feedforward total
disturbance ``lambda_o0(t)`` (Eq 30 with e = 0, gamma = 0, Lambda = 0) and the
input gain ``B(theta)`` of the loop.  Corner by corner in NumPy that is 8 passes
over arrays of length n (every sample of the run), each building its own
temporaries, and a control law evaluated 8 times where once suffices.  Here one
compiled loop over the samples evaluates the nominal control law once per sample (it does not
depend on the plant), the plant acceleration for each of the 8 corners
(:func:`_corners_accel`, the arithmetic of :func:`afhsm.physics.model._accel`), and keeps
only the reductions the gain rule uses: max, min, and the largest rate of change
of lambda_o0 per axis, and over every ``b_every``-th sample the smallest / largest
diagonal and the largest absolute entry of B.  Nothing of length n is stored.

:func:`_spline_sample` evaluates the desired trajectory's cubic pieces (the
coefficients of :class:`afhsm.physics.trajectory.ClampedCubicSpline`) on the control grid.
Both reproduce the NumPy / SciPy results to float round-off (tested), and the corner
dynamics equal the model's (``tests/test_design_dynamics.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..numerics import detmath
from ..numerics._borrow import _alive, _borrow
from ..numerics._numba_cache import CACHE
from ..physics.controllers import CO_DTAU, CO_P, CO_SIZE, CO_TAU_W, CO_TAU_WHEEL, CP_SIGMA, _control, _disturbance
from ..physics.model import (
    Q_H,
    Q_INVR,
    Q_J,
    Q_M,
    _coriolis_times_wdot,
    _derived,
    _friction_generalised,
    _inertia_offdiag,
    _input_rows,
    _solve_inertia,
)


@njit(cache=CACHE, parallel=True)
def _bounds_along(
    cp,
    p_nom,
    p_corners,
    f,
    eps,
    ws_mode,
    dist,
    wd,
    times,
    printed,
    b_every,
    n_chunks,
    lam_max,
    lam_min,
    rate_max,
    b_diag_min,
    b_diag_max,
    b_abs_max,
):
    """Reductions of lambda_o0 and B over the samples, for every corner.

    The samples are split into ``n_chunks`` contiguous chunks reduced in parallel
    (:func:`_bounds_chunk`) and merged; max / min do not depend on the split, so
    the result does not either.  Arguments and outputs as :func:`_bounds_chunk`.
    """
    C = p_corners.shape[0]
    n = wd.shape[0]
    nc = max(1, min(n_chunks, n))
    parts = np.empty((nc, 6, C, 3, 3))
    for c in prange(nc):
        s0 = (n * c) // nc
        s1 = (n * (c + 1)) // nc
        _bounds_chunk(
            cp,
            p_nom,
            p_corners,
            f,
            eps,
            ws_mode,
            dist,
            wd,
            times,
            printed,
            b_every,
            s0,
            s1,
            parts[c, 0, :, :, 0],
            parts[c, 1, :, :, 0],
            parts[c, 2, :, :, 0],
            parts[c, 3, :, :, 0],
            parts[c, 4, :, :, 0],
            parts[c, 5],
        )
    for k in range(C):
        for j in range(3):
            lam_max[k, j] = parts[0, 0, k, j, 0]
            lam_min[k, j] = parts[0, 1, k, j, 0]
            rate_max[k, j] = parts[0, 2, k, j, 0]
            b_diag_min[k, j] = parts[0, 3, k, j, 0]
            b_diag_max[k, j] = parts[0, 4, k, j, 0]
            for i in range(3):
                b_abs_max[k, j, i] = parts[0, 5, k, j, i]
            for c in range(1, nc):
                lam_max[k, j] = max(lam_max[k, j], parts[c, 0, k, j, 0])
                lam_min[k, j] = min(lam_min[k, j], parts[c, 1, k, j, 0])
                rate_max[k, j] = max(rate_max[k, j], parts[c, 2, k, j, 0])
                b_diag_min[k, j] = min(b_diag_min[k, j], parts[c, 3, k, j, 0])
                b_diag_max[k, j] = max(b_diag_max[k, j], parts[c, 4, k, j, 0])
                for i in range(3):
                    b_abs_max[k, j, i] = max(b_abs_max[k, j, i], parts[c, 5, k, j, i])


@njit(cache=CACHE)
def _bounds_chunk(
    cp,
    p_nom,
    p_corners,
    f,
    eps,
    ws_mode,
    dist,
    wd,
    times,
    printed,
    b_every,
    s0,
    s1,
    lam_max,
    lam_min,
    rate_max,
    b_diag_min,
    b_diag_max,
    b_abs_max,
):
    """Reductions of lambda_o0 and B over the samples s0..s1-1, for every corner.

    The chunk also evaluates sample s0 - 1 (if any) so that the rate of change
    across the chunk boundary is seen; max / min over a repeated sample are unchanged.

    Parameters
    ----------
    cp : (CP_SIZE,) controller vector (SM, gamma = 0); p_nom : (8,) nominal parameters;
    p_corners : (C, 8) plants; wd : (n, 9) desired [w, w_dot, w_ddot] at ``times`` (n,) s.
    printed : bool, evaluate the printed Eq (31) instead of Eq (30).
    b_every : int, B is evaluated at samples 0, b_every, 2 b_every, ...

    Outputs (written): ``lam_max, lam_min, rate_max`` (C, 3) in m/s^2, m/s^2, rad/s^2
    (rate in .../s, consecutive samples differenced); ``b_diag_min, b_diag_max`` (C, 3)
    and ``b_abs_max`` (C, 3, 3), dimensionless.
    """
    cp = _borrow(cp)
    p_nom = _borrow(p_nom)
    p_corners = _borrow(p_corners)
    f = _borrow(f)
    dist = _borrow(dist)
    wd = _borrow(wd)
    times = _borrow(times)
    lam_max = _borrow(lam_max)
    lam_min = _borrow(lam_min)
    rate_max = _borrow(rate_max)
    b_diag_min = _borrow(b_diag_min)
    b_diag_max = _borrow(b_diag_max)
    b_abs_max = _borrow(b_abs_max)
    C = p_corners.shape[0]
    qn_own = _derived(p_nom)
    qn = _borrow(qn_own)
    qts_own = np.empty((C, qn.shape[0]))
    qts = _borrow(qts_own)
    for k in range(C):
        qts[k] = _derived(p_corners[k])
    T_own = np.empty((4, 3))
    T = _borrow(T_own)
    co_own = np.empty(CO_SIZE)
    co = _borrow(co_own)
    Lam_own = np.zeros((3, 7))
    Lam = _borrow(Lam_own)
    x_own = np.empty(6)
    x = _borrow(x_own)
    delta_own = np.empty(3)
    delta = _borrow(delta_own)
    prev_own = np.empty((C, 3))
    prev = _borrow(prev_own)
    lam_own = np.empty(3)
    lam = _borrow(lam_own)
    sigma = cp[CP_SIGMA]
    for k in range(C):
        for j in range(3):
            lam_max[k, j] = -np.inf
            lam_min[k, j] = np.inf
            rate_max[k, j] = 0.0
            b_diag_min[k, j] = np.inf
            b_diag_max[k, j] = -np.inf
            for i in range(3):
                b_abs_max[k, j, i] = 0.0
    tw_own = np.empty(4)
    tw = _borrow(tw_own)
    acc_own = np.empty((C, 3))
    acc = _borrow(acc_own)
    first = max(s0 - 1, 0)
    sn = cs = 0.0
    for s in range(first, s1):
        # the nominal law depends on the sample only through wd[s]: during the hold (the
        # reference at rest, every row equal) it is the previous sample's, not recomputed
        if s == first or not _same_row(wd, s, s - 1):
            for j in range(6):
                x[j] = wd[s, j]
            _control(cp, qn, f, eps, x, wd[s], Lam, T, co)  # nominal: same for every corner
            for i in range(4):
                tw[i] = co[CO_TAU_WHEEL + i]
            sn, cs = detmath.sincos(x[2])
        _disturbance(dist, times[s], delta)
        inv_dt = 1.0 / (times[s] - times[s - 1]) if s > first else 0.0
        if not printed:
            _corners_accel(qts, sn, cs, x, tw, delta, f, eps, ws_mode, T, acc)  # Eq (1), every corner
        for k in range(C):
            qt = qts[k]
            if printed:
                a, b = _inertia_offdiag(qt, sn, cs)
                l0, l1, l2 = _solve_inertia(qt, a, b, delta[0], delta[1], delta[2])
                lam[0] = -sigma / (1 + sigma) + co[CO_DTAU] + l0
                lam[1] = -sigma / (1 + sigma) + co[CO_DTAU + 1] + l1
                lam[2] = -sigma / (1 + sigma) + co[CO_DTAU + 2] + l2
            else:
                lam[0] = acc[k, 0] - co[CO_P] - co[CO_TAU_W]
                lam[1] = acc[k, 1] - co[CO_P + 1] - co[CO_TAU_W + 1]
                lam[2] = acc[k, 2] - co[CO_P + 2] - co[CO_TAU_W + 2]
            for j in range(3):
                v = lam[j]
                if v > lam_max[k, j]:
                    lam_max[k, j] = v
                if v < lam_min[k, j]:
                    lam_min[k, j] = v
                if s > first:
                    r = abs(v - prev[k, j]) * inv_dt
                    if r > rate_max[k, j]:
                        rate_max[k, j] = r
                prev[k, j] = v
        if s % b_every == 0:
            _input_gain_reduce(qn, qts, sn, cs, sigma, b_diag_min, b_diag_max, b_abs_max)
    _alive(
        qn_own, qts_own, T_own, co_own, Lam_own, x_own, delta_own, prev_own, lam_own, tw_own, acc_own
    )  # the owners of the borrowed work arrays live to here


@njit(cache=CACHE, inline="always")
def _same_row(a, i, k):
    """Rows i and k of a equal bit for bit (a NaN equals nothing; 0.0 and -0.0 differ)."""
    for j in range(a.shape[1]):
        if a[i, j] != a[k, j] or math.copysign(1.0, a[i, j]) != math.copysign(1.0, a[k, j]):
            return False
    return True


@njit(cache=CACHE, inline="always")
def _corners_accel(qts, sn, cs, x, tau_wheel, delta, f, eps, ws_mode, T, acc):
    """w_ddot of Eq (1) for every plant ``qts[k]`` (derived constants, C rows): writes acc (C, 3).

    The arithmetic of :func:`afhsm.physics.model._accel` term for term, at the state x = [w, w_dot]
    with ``sn, cs`` = sin, cos of x[2], wheel torques ``tau_wheel`` (N m) and disturbance
    ``delta``.  What depends on the plant only through h (T(w), whose third column is -h)
    and 1/r (the wheel speeds of the friction) is shared between consecutive plants with
    the same h and r: the box corners differ in d, m2, I2, so pairs of them share h and all
    share r.  T is left holding T(w) of the last plant.
    """
    h_prev = 0.0
    ir_prev = 0.0
    fr0 = fr1 = fr2 = 0.0
    for k in range(qts.shape[0]):
        qt = qts[k]
        hk = qt[Q_H]
        ir = qt[Q_INVR]
        if k == 0 or hk != h_prev or ir != ir_prev:
            _input_rows(sn, cs, hk, T)
            if ws_mode == 0:
                fr0, fr1, fr2 = _friction_generalised(qt, T, x[3], x[4], x[5], f, eps)
            else:
                fr0, fr1, fr2 = _friction_generalised(qt, T, x[0], x[1], x[2], f, eps)
            h_prev = hk
            ir_prev = ir
        cw0, cw1 = _coriolis_times_wdot(qt, sn, cs, x[5])
        a, b = _inertia_offdiag(qt, sn, cs)
        g0 = delta[0] - cw0 - fr0
        g1 = delta[1] - cw1 - fr1
        g2 = delta[2] - fr2
        for i in range(4):
            ti = tau_wheel[i] * ir
            g0 += T[i, 0] * ti
            g1 += T[i, 1] * ti
            g2 += T[i, 2] * ti
        acc[k, 0], acc[k, 1], acc[k, 2] = _solve_inertia(qt, a, b, g0, g1, g2)


@njit(cache=CACHE, inline="always")
def _input_gain_reduce(qn, qts, sn, cs, sigma, b_diag_min, b_diag_max, b_abs_max):
    """B = I_p^-1 diag(1, 1, h_p/h_n) I_n / (1 + sigma) at one heading, folded into the reductions."""
    an, bn = _inertia_offdiag(qn, sn, cs)
    M, J = qn[Q_M], qn[Q_J]
    # columns of I_n (Eq 3): [M, 0, a], [0, M, b], [a, b, J]
    c0 = (M, 0.0, an)
    c1 = (0.0, M, bn)
    c2 = (an, bn, J)
    scale = 1.0 / (1.0 + sigma)
    for k in range(qts.shape[0]):
        qp = qts[k]
        g2 = qp[Q_H] / qn[Q_H]
        ap, bp = _inertia_offdiag(qp, sn, cs)
        for col in range(3):
            cc = c0 if col == 0 else (c1 if col == 1 else c2)
            u0, u1, u2 = _solve_inertia(qp, ap, bp, cc[0], cc[1], g2 * cc[2])
            for row in range(3):
                v = (u0 if row == 0 else (u1 if row == 1 else u2)) * scale
                if row == col:
                    if v < b_diag_min[k, row]:
                        b_diag_min[k, row] = v
                    if v > b_diag_max[k, row]:
                        b_diag_max[k, row] = v
                av = abs(v)
                if av > b_abs_max[k, row, col]:
                    b_abs_max[k, row, col] = av


@njit(cache=CACHE, inline="always")
def _cubic(coefs, seg, j, dx, nu):
    """The nu-th derivative (0, 1, 2) of cubic piece ``seg``, column j, at offset dx."""
    c3, c2, c1, c0 = coefs[0, seg, j], coefs[1, seg, j], coefs[2, seg, j], coefs[3, seg, j]
    if nu == 0:
        return ((c3 * dx + c2) * dx + c1) * dx + c0
    if nu == 1:
        return (3.0 * c3 * dx + 2.0 * c2) * dx + c1
    return 6.0 * c3 * dx + 2.0 * c2


@njit(cache=CACHE, inline="always")
def _segment(breaks, seg, ts):
    """Index of the piece holding ts, searched from the previous index ``seg`` (t sorted)."""
    K = breaks.shape[0]
    while seg < K - 2 and ts >= breaks[seg + 1]:
        seg += 1
    while seg > 0 and ts < breaks[seg]:
        seg -= 1
    return seg


@njit(cache=CACHE)
def _spline_sample(bxy, cxy, bth, cth, t, out):
    """[x, y, theta] and their first two derivatives at the sorted times t (n,), in one pass.

    ``bxy`` (K,), ``cxy`` (4, K-1, 2) and ``bth``, ``cth`` (4, K'-1, 1): breaks and
    coefficients of the two piecewise cubics (scipy PPoly layout, highest power first),
    t clipped to the breaks by the caller.  Writes out (n, 9) row by row: one pass over
    the (n, 9) array instead of one per column group (it does not fit in cache).
    """
    sxy = 0
    sth = 0
    for s in range(t.shape[0]):
        ts = t[s]
        sxy = _segment(bxy, sxy, ts)
        sth = _segment(bth, sth, ts)
        dxy = ts - bxy[sxy]
        dth = ts - bth[sth]
        row = out[s]
        for nu in range(3):
            row[3 * nu] = _cubic(cxy, sxy, 0, dxy, nu)
            row[3 * nu + 1] = _cubic(cxy, sxy, 1, dxy, nu)
            row[3 * nu + 2] = _cubic(cth, sth, 0, dth, nu)


def sample_trajectory(traj, times) -> np.ndarray:
    """``traj.sample(times)`` (shape (n, 9)) from the spline pieces, compiled.

    Same clipping as :meth:`afhsm.physics.trajectory.DesiredTrajectory.__call__`: times are
    clipped to [0, duration] (the reference rests at the last waypoint during the
    hold) and the derivatives are zero outside that interval.
    """
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(times, dtype=np.float64)))
    tc = np.clip(t, 0.0, traj.duration)
    out = np.empty((t.size, 9))
    xy, th = traj._xy, traj._th
    cxy = np.ascontiguousarray(xy.c, dtype=np.float64)
    cth = np.ascontiguousarray(th.c, dtype=np.float64).reshape(th.c.shape[0], th.c.shape[1], 1)
    _spline_sample(np.ascontiguousarray(xy.x), cxy, np.ascontiguousarray(th.x), cth, tc, out)
    outside = (t < 0) | (t > traj.duration)
    out[outside, 3:] = 0.0
    return out


def setup_chunks() -> int:
    """Number of parallel chunks of the setup pass: numba's thread count (set it to 1 in
    workers that already run one process per core, e.g. ``NUMBA_NUM_THREADS=1``)."""
    import numba

    return int(numba.get_num_threads())
