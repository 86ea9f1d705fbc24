"""The scalar reference kernels: today's passes before they ran on lanes, kept (in the tests, not in
``src``) only as the bit-identity reference of the production kernels.

* :func:`run_batch_scalar` (was ``afhsm.engine._kernel._run_batch``): each robot of a batch through the
  single-run kernel :func:`afhsm.engine._kernel.run_one` on its own, robots in parallel; the reference of
  the lane kernel :func:`afhsm.engine._lanes.run_batch` (``tests/test_lanes.py``,
  ``benchmarks/bench_lanes.py``).
* :func:`bounds_along_scalar`, :func:`bounds_chunk_scalar` (was ``afhsm.engine._design``'s) with their
  helpers :func:`same_row`, :func:`corners_accel`, :func:`input_gain_reduce`, and
  :func:`corner_bounds_scalar` (was ``afhsm.engine.design._corner_bounds_scalar``): the a priori pass
  on one sample at a time, the reference of the lane pass (:func:`afhsm.engine.design.corner_bounds`,
  ``tests/test_design_lanes.py``, ``tests/test_design_dynamics.py``, ``benchmarks/bench_apriori.py``).
* :func:`spline_sample` (was ``afhsm.engine._design._spline_sample``): the trajectory sampling before the
  clipping and zeroing moved into the compiled loop (``tests/test_design_lanes.py``).

Moved here unchanged (names without the leading underscore, nothing else): compiled by numba with the
decorators they had (``cache=CACHE``, ``parallel=True`` where they had it, ``inline="always"`` for the
helpers), so the comparisons compare what they compared before.  numba's on-disk cache of this file
is keyed by numba's own check of this file's source and by the folder of
:mod:`afhsm.numerics._numba_cache`, which follows every cached module of the package it calls.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from afhsm.engine import _design
from afhsm.engine._kernel import run_one
from afhsm.engine._spline import _segment, cubic_at
from afhsm.engine.design import LAMBDA_O_FORMULAS, box_corners
from afhsm.numerics import detmath
from afhsm.numerics._numba_cache import CACHE
from afhsm.numerics.borrow import borrow, keep_alive
from afhsm.physics.controllers import (
    CO_DTAU,
    CO_P,
    CO_SIZE,
    CO_TAU_W,
    CO_TAU_WHEEL,
    CP_SIGMA,
    ControllerSpec,
    control_law,
    disturbance_at,
)
from afhsm.physics.model import (
    Q_H,
    Q_INVR,
    Q_J,
    Q_M,
    WHEEL_SPEED_MODES,
    RobotParams,
    coriolis_times_wdot,
    derived_constants,
    friction_generalised,
    inertia_offdiag,
    input_rows,
    solve_inertia,
)

# ---------------------------------------------------------------------------------------------
# the closed loop, robot by robot (the reference of the lane kernel)


@njit(cache=CACHE, parallel=True)
def run_batch_scalar(
    cp,
    p_nom,
    p_true,
    f,
    eps,
    ws_mode,
    dist,
    x0,
    wd,
    dt,
    substeps,
    every,
    rec,
    acc,
    bound_pos,
    bound_th,
    Lam,
    status,
    stop,
    real,
    rngs,
):
    """``run_one`` for robots b = 0..B-1 in parallel (p_true (B, 8), dist (B, 4, 3),
    rec (B, n_rec, NREC), acc (B, len), Lam (B, 3, 7), status/stop (B,), real (B, RL_SIZE),
    rngs a typed list of B generators, one per robot)."""
    for b in prange(p_true.shape[0]):
        s, k = run_one(
            cp,
            p_nom,
            p_true[b],
            f,
            eps,
            ws_mode,
            dist[b],
            x0,
            wd,
            dt,
            substeps,
            every,
            rec[b],
            acc[b],
            bound_pos,
            bound_th,
            Lam[b],
            real[b],
            rngs[np.int64(b)],  # prange index is unsigned; the typed list wants a signed one
        )
        status[b] = s
        stop[b] = k


# ---------------------------------------------------------------------------------------------
# the a priori pass, sample by sample (the reference of the lane pass)


@njit(cache=CACHE, parallel=True)
def bounds_along_scalar(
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
        bounds_chunk_scalar(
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
def bounds_chunk_scalar(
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
    cp = borrow(cp)
    p_nom = borrow(p_nom)
    p_corners = borrow(p_corners)
    f = borrow(f)
    dist = borrow(dist)
    wd = borrow(wd)
    times = borrow(times)
    lam_max = borrow(lam_max)
    lam_min = borrow(lam_min)
    rate_max = borrow(rate_max)
    b_diag_min = borrow(b_diag_min)
    b_diag_max = borrow(b_diag_max)
    b_abs_max = borrow(b_abs_max)
    C = p_corners.shape[0]
    qn_own = derived_constants(p_nom)
    qn = borrow(qn_own)
    qts_own = np.empty((C, qn.shape[0]))
    qts = borrow(qts_own)
    for k in range(C):
        qts[k] = derived_constants(p_corners[k])
    T_own = np.empty((4, 3))
    T = borrow(T_own)
    co_own = np.empty(CO_SIZE)
    co = borrow(co_own)
    Lam_own = np.zeros((3, 7))
    Lam = borrow(Lam_own)
    x_own = np.empty(6)
    x = borrow(x_own)
    delta_own = np.empty(3)
    delta = borrow(delta_own)
    prev_own = np.empty((C, 3))
    prev = borrow(prev_own)
    lam_own = np.empty(3)
    lam = borrow(lam_own)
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
    tw = borrow(tw_own)
    acc_own = np.empty((C, 3))
    acc = borrow(acc_own)
    first = max(s0 - 1, 0)
    sn = cs = 0.0
    for s in range(first, s1):
        # the nominal law depends on the sample only through wd[s]: during the hold (the
        # reference at rest, every row equal) it is the previous sample's, not recomputed
        if s == first or not same_row(wd, s, s - 1):
            for j in range(6):
                x[j] = wd[s, j]
            control_law(cp, qn, f, eps, x, wd[s], Lam, T, co)  # nominal: same for every corner
            for i in range(4):
                tw[i] = co[CO_TAU_WHEEL + i]
            sn, cs = detmath.sincos(x[2])
        disturbance_at(dist, times[s], delta)
        inv_dt = 1.0 / (times[s] - times[s - 1]) if s > first else 0.0
        if not printed:
            corners_accel(qts, sn, cs, x, tw, delta, f, eps, ws_mode, T, acc)  # Eq (1), every corner
        for k in range(C):
            qt = qts[k]
            if printed:
                a, b = inertia_offdiag(qt, sn, cs)
                l0, l1, l2 = solve_inertia(qt, a, b, delta[0], delta[1], delta[2])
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
            input_gain_reduce(qn, qts, sn, cs, sigma, b_diag_min, b_diag_max, b_abs_max)
    keep_alive(
        qn_own, qts_own, T_own, co_own, Lam_own, x_own, delta_own, prev_own, lam_own, tw_own, acc_own
    )  # the owners of the borrowed work arrays live to here


@njit(cache=CACHE, inline="always")
def same_row(a, i, k):
    """Rows i and k of a equal bit for bit (a NaN equals nothing; 0.0 and -0.0 differ)."""
    for j in range(a.shape[1]):
        if a[i, j] != a[k, j] or math.copysign(1.0, a[i, j]) != math.copysign(1.0, a[k, j]):
            return False
    return True


@njit(cache=CACHE, inline="always")
def corners_accel(qts, sn, cs, x, tau_wheel, delta, f, eps, ws_mode, T, acc):
    """w_ddot of Eq (1) for every plant ``qts[k]`` (derived constants, C rows): writes acc (C, 3).

    The arithmetic of :func:`afhsm.physics.model.plant_accel` term for term, at the state x = [w, w_dot]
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
            input_rows(sn, cs, hk, T)
            if ws_mode == 0:
                fr0, fr1, fr2 = friction_generalised(qt, T, x[3], x[4], x[5], f, eps)
            else:
                fr0, fr1, fr2 = friction_generalised(qt, T, x[0], x[1], x[2], f, eps)
            h_prev = hk
            ir_prev = ir
        cw0, cw1 = coriolis_times_wdot(qt, sn, cs, x[5])
        a, b = inertia_offdiag(qt, sn, cs)
        g0 = delta[0] - cw0 - fr0
        g1 = delta[1] - cw1 - fr1
        g2 = delta[2] - fr2
        for i in range(4):
            ti = tau_wheel[i] * ir
            g0 += T[i, 0] * ti
            g1 += T[i, 1] * ti
            g2 += T[i, 2] * ti
        acc[k, 0], acc[k, 1], acc[k, 2] = solve_inertia(qt, a, b, g0, g1, g2)


@njit(cache=CACHE, inline="always")
def input_gain_reduce(qn, qts, sn, cs, sigma, b_diag_min, b_diag_max, b_abs_max):
    """B = I_p^-1 diag(1, 1, h_p/h_n) I_n / (1 + sigma) at one heading, folded into the reductions."""
    an, bn = inertia_offdiag(qn, sn, cs)
    M, J = qn[Q_M], qn[Q_J]
    # columns of I_n (Eq 3): [M, 0, a], [0, M, b], [a, b, J]
    c0 = (M, 0.0, an)
    c1 = (0.0, M, bn)
    c2 = (an, bn, J)
    scale = 1.0 / (1.0 + sigma)
    for k in range(qts.shape[0]):
        qp = qts[k]
        g2 = qp[Q_H] / qn[Q_H]
        ap, bp = inertia_offdiag(qp, sn, cs)
        for col in range(3):
            cc = c0 if col == 0 else (c1 if col == 1 else c2)
            u0, u1, u2 = solve_inertia(qp, ap, bp, cc[0], cc[1], g2 * cc[2])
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


def corner_bounds_scalar(
    nominal: RobotParams,
    uncertainty: float,
    wd: np.ndarray,
    times: np.ndarray,
    *,
    friction,
    smoothing_speed: float,
    wheel_speed_mode: int,
    dist: np.ndarray,
    sigma: float,
    tau_wheel_max: float,
    lambda_o_formula: str = "corrected",
    breaks=(),
) -> dict:
    """:func:`corner_bounds` as it was before the pass ran on lanes: today's scalar pass
    (:func:`bounds_along_scalar`) on the whole run, then again on each smooth piece
    for its rate.  Kept as the reference of ``tests/test_design_lanes.py`` and
    ``benchmarks/bench_apriori.py``; nothing else calls it.
    """
    if lambda_o_formula not in LAMBDA_O_FORMULAS:
        raise ValueError(f"lambda_o_formula={lambda_o_formula!r}; expected one of {LAMBDA_O_FORMULAS}")

    ws_name = {v: k for k, v in WHEEL_SPEED_MODES.items()}[int(wheel_speed_mode)]
    spec = ControllerSpec("sm", sigma=sigma, tau_wheel_max=tau_wheel_max, wheel_speed=ws_name)  # p as the plant
    cp = spec.as_array()
    corners = np.stack([c.as_array() for c in box_corners(nominal, uncertainty)])
    C = corners.shape[0]
    lam_max, lam_min, rate, bdmin, bdmax = (np.empty((C, 3)) for _ in range(5))
    babs = np.empty((C, 3, 3))
    # B(theta) is smooth in theta (only a, b of Eq 3 vary): every 10th sample
    bounds_along_scalar(
        cp,
        nominal.as_array(),
        corners,
        np.asarray(friction, dtype=np.float64),
        float(smoothing_speed),
        int(wheel_speed_mode),
        np.ascontiguousarray(dist, dtype=np.float64),
        np.ascontiguousarray(wd, dtype=np.float64),
        np.ascontiguousarray(times, dtype=np.float64),
        lambda_o_formula == "eq31_printed",
        10,
        _design.setup_chunks(),
        lam_max,
        lam_min,
        rate,
        bdmin,
        bdmax,
        babs,
    )
    if wd.shape[0] < 2:
        rate[:] = 0.0
    # the rate on each smooth piece between breaks: the same pass on each piece, only its rate kept
    n = wd.shape[0]
    cuts = sorted({int(b) for b in breaks if 0 < int(b) < n})
    rate_smooth = np.zeros((C, 3)) if cuts else rate.copy()
    jump = np.zeros((C, 3))
    if cuts:
        bounds_p = [0, *cuts, n]
        for a, b in zip(bounds_p[:-1], bounds_p[1:], strict=True):
            if b - a < 2:
                continue
            lx, ln, rt, d1, d2 = (np.empty((C, 3)) for _ in range(5))
            ba = np.empty((C, 3, 3))
            bounds_along_scalar(
                cp,
                nominal.as_array(),
                corners,
                np.asarray(friction, dtype=np.float64),
                float(smoothing_speed),
                int(wheel_speed_mode),
                np.ascontiguousarray(dist, dtype=np.float64),
                np.ascontiguousarray(wd[a:b], dtype=np.float64),
                np.ascontiguousarray(times[a:b], dtype=np.float64),
                lambda_o_formula == "eq31_printed",
                10,
                _design.setup_chunks(),
                lx,
                ln,
                rt,
                d1,
                d2,
                ba,
            )
            rate_smooth = np.maximum(rate_smooth, rt)
        dt = float(times[1] - times[0])
        # the jump: where the per-sample rate exceeds the pieces', the pair across the break, times dt
        jump = np.where(rate > rate_smooth, rate * dt, 0.0)
    return {
        "rate_smooth": rate_smooth,
        "jump": jump,
        "lam_max": lam_max,
        "lam_min": lam_min,
        "rate": rate,
        "b_diag_min": bdmin,
        "b_diag_max": bdmax,
        "b_abs_max": babs,
    }


# ---------------------------------------------------------------------------------------------
# the trajectory sampling before the clipping moved into the compiled loop


@njit(cache=CACHE)
def spline_sample(bxy, cxy, bth, cth, t, out):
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
            row[3 * nu] = cubic_at(cxy, sxy, 0, dxy, nu)
            row[3 * nu + 1] = cubic_at(cxy, sxy, 1, dxy, nu)
            row[3 * nu + 2] = cubic_at(cth, sth, 0, dth, nu)
