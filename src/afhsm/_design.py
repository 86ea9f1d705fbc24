"""Compiled setup: the a priori gain bounds of all 8 box corners in one pass.

:func:`afhsm.design.design_switching_gains` needs, for every corner of the
uncertainty box and along the whole desired trajectory, the feedforward total
disturbance ``lambda_o0(t)`` (Eq 30 with e = 0, gamma = 0, Lambda = 0) and the
input gain ``B(theta)`` of the loop.  Corner by corner in NumPy that is 8 passes
over arrays of length n (every sample of the run), each building its own
temporaries, and a control law evaluated 8 times where once suffices.  Here one
compiled loop over the samples evaluates the nominal control law once per sample (it does not
depend on the plant), the plant acceleration for each of the 8 corners
(:func:`_corners_accel`, the arithmetic of :func:`afhsm.model._accel`), and keeps
only the reductions the gain rule uses: max, min, and the largest rate of change
of lambda_o0 per axis, and over every ``b_every``-th sample the smallest / largest
diagonal and the largest absolute entry of B.  Nothing of length n is stored.

:func:`_spline_sample` evaluates the desired trajectory's cubic pieces (the
coefficients of :class:`afhsm.trajectory.ClampedCubicSpline`) on the control grid.
Both reproduce the NumPy / SciPy results to float round-off (tested), and the corner
dynamics equal the model's (``tests/test_design_dynamics.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import detmath
from ._borrow import _alive, _borrow
from ._numba_cache import CACHE
from .controllers import (
    CO_DTAU,
    CO_P,
    CO_SIZE,
    CO_TAU_W,
    CO_TAU_WHEEL,
    CP_GAMMA,
    CP_KIND,
    CP_PHIS,
    CP_SIGMA,
    CP_SURF,
    CP_TAUMAX,
    CP_WS,
    KIND_SM,
    _control,
    _disturbance,
)
from .model import (
    Q_H,
    Q_INVR,
    Q_J,
    Q_M,
    Q_R,
    _coriolis_times_wdot,
    _derived,
    _friction_generalised,
    _inertia_offdiag,
    _input_rows,
    _sgn,
    _solve_inertia,
)


# ---------------------------------------------------------------------------------------------
# the pass on sample lanes

#: samples evaluated together (a multiple of the vector width: 2 zmm / 4 ymm registers of float64)
LANES = 16


def _inline_detmath():
    """:mod:`afhsm.detmath`'s own source of ``sin`` and ``cos``, compiled ``inline="always"``.

    The compiled ``detmath.sin`` is a separate numba library: a loop calling it keeps the call and
    stays scalar.  Inlined at numba's IR level the same source becomes part of the lane loop, and
    LLVM turns its branches (the range tests, the quadrant) into selects over the lanes.  The
    functions are detmath's, evaluated by :func:`afhsm.detmath.pure_python`'s copy of the module
    (every helper a plain function), with those the two call decorated here: the same arithmetic,
    the same bits (``tests/test_design_lanes.py`` compares them with ``detmath.sin`` / ``cos``).
    """
    mod = detmath.pure_python()
    for name in ("_bits", "_ksin", "_kcos", "_rem_pio2", "sin", "cos"):
        mod.__dict__[name] = njit(inline="always", error_model="numpy")(mod.__dict__[name])
    return mod.sin, mod.cos


_isin, _icos = _inline_detmath()


@njit(cache=CACHE)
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
    """Reductions of lambda_o0 and B over the samples, for every corner: :func:`_bounds_along_cut`
    with no break (the outputs of :func:`_bounds_along_scalar`, bit for bit)."""
    rate_smooth = np.empty_like(rate_max)
    _bounds_along_cut(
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
        np.empty(0, dtype=np.int64),
        n_chunks,
        lam_max,
        lam_min,
        rate_max,
        rate_smooth,
        b_diag_min,
        b_diag_max,
        b_abs_max,
    )


@njit(cache=CACHE, parallel=True)
def _bounds_along_cut(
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
    cuts,
    n_chunks,
    lam_max,
    lam_min,
    rate_max,
    rate_smooth,
    b_diag_min,
    b_diag_max,
    b_abs_max,
):
    """Reductions of lambda_o0 and B over the samples, for every corner, on sample lanes.

    The outputs of :func:`_bounds_along_scalar` (today's pass, kept as the reference), bit for bit,
    and ``rate_smooth`` (C, 3): the largest rate with the sample pairs (s - 1, s), s in ``cuts``
    (int64), left out, which is the largest of the rates the scalar pass gives on each piece
    between the cuts.  The samples are split into ``n_chunks`` contiguous chunks as there
    (:func:`_bounds_lanes`), reduced in parallel and merged in the same order by the same code.
    """
    C = p_corners.shape[0]
    n = wd.shape[0]
    nc = max(1, min(n_chunks, n))
    parts = np.empty((nc, 7, C, 3, 3))
    for c in prange(nc):
        s0 = (n * c) // nc
        s1 = (n * (c + 1)) // nc
        _bounds_lanes(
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
            cuts,
            s0,
            s1,
            parts[c, 0, :, :, 0],
            parts[c, 1, :, :, 0],
            parts[c, 2, :, :, 0],
            parts[c, 6, :, :, 0],
            parts[c, 3, :, :, 0],
            parts[c, 4, :, :, 0],
            parts[c, 5],
        )
    for k in range(C):
        for j in range(3):
            lam_max[k, j] = parts[0, 0, k, j, 0]
            lam_min[k, j] = parts[0, 1, k, j, 0]
            rate_max[k, j] = parts[0, 2, k, j, 0]
            rate_smooth[k, j] = parts[0, 6, k, j, 0]
            b_diag_min[k, j] = parts[0, 3, k, j, 0]
            b_diag_max[k, j] = parts[0, 4, k, j, 0]
            for i in range(3):
                b_abs_max[k, j, i] = parts[0, 5, k, j, i]
            for c in range(1, nc):
                lam_max[k, j] = max(lam_max[k, j], parts[c, 0, k, j, 0])
                lam_min[k, j] = min(lam_min[k, j], parts[c, 1, k, j, 0])
                rate_max[k, j] = max(rate_max[k, j], parts[c, 2, k, j, 0])
                rate_smooth[k, j] = max(rate_smooth[k, j], parts[c, 6, k, j, 0])
                b_diag_min[k, j] = min(b_diag_min[k, j], parts[c, 3, k, j, 0])
                b_diag_max[k, j] = max(b_diag_max[k, j], parts[c, 4, k, j, 0])
                for i in range(3):
                    b_abs_max[k, j, i] = max(b_abs_max[k, j, i], parts[c, 5, k, j, i])


@njit(cache=CACHE, inline="always")
def _friction_row(t0, t1, t2, v0, v1, v2, ir, fw, eps):
    """One wheel's term of :func:`afhsm.model._friction_generalised`: sgn(T_i . v / r) f_i."""
    return _sgn((t0 * v0 + t1 * v1 + t2 * v2) * ir, eps) * fw


@njit(cache=CACHE, inline="always")
def _friction_lane(s, c, h, ir, v0, v1, v2, f, eps):
    """:func:`afhsm.model._friction_generalised` with T(w) (:func:`afhsm.model._input_rows`) written
    out entry by entry, term for term in the same order (a lane holds no (4, 3) array)."""
    t00, t01 = -c + s, -c - s
    t10, t11 = -c - s, c - s
    t20, t21 = c - s, c + s
    t30, t31 = c + s, -c + s
    t2 = -h
    f0 = _friction_row(t00, t01, t2, v0, v1, v2, ir, f[0], eps)
    f1 = _friction_row(t10, t11, t2, v0, v1, v2, ir, f[1], eps)
    f2 = _friction_row(t20, t21, t2, v0, v1, v2, ir, f[2], eps)
    f3 = _friction_row(t30, t31, t2, v0, v1, v2, ir, f[3], eps)
    o0 = 0.0 + t00 * f0
    o1 = 0.0 + t01 * f0
    o2 = 0.0 + t2 * f0
    o0 += t10 * f1
    o1 += t11 * f1
    o2 += t2 * f1
    o0 += t20 * f2
    o1 += t21 * f2
    o2 += t2 * f2
    o0 += t30 * f3
    o1 += t31 * f3
    o2 += t2 * f3
    return o0, o1, o2


@njit(cache=CACHE, inline="always")
def _nominal_lanes(cp, qn, f, eps, X, SN, CS, TWH, P, TAUW, DTAU):
    """The nominal control law at x = wd[:6] on every lane: :func:`afhsm.controllers._control_sc`
    for the "sm" law without boundary layer (what the pass evaluates; :func:`_bounds_lanes` checks it),
    term for term, branches as selects.

    ``X`` (9, L): the lanes' reference rows.  Writes ``SN, CS`` (L,): sin, cos of the heading;
    ``TWH`` (4, L) the wheel torques, ``P`` (3, L) p of Eq (18), ``TAUW`` (3, L) tau_w and
    ``DTAU`` (3, L) Delta tau of Eq (28), as ``out[CO_TAU_WHEEL]``, ``out[CO_P]``,
    ``out[CO_TAU_W]``, ``out[CO_DTAU]`` of the scalar law.
    """
    L = X.shape[1]
    surf = cp[CP_SURF]
    wsm = cp[CP_WS]
    g0, g1, g2 = cp[CP_GAMMA], cp[CP_GAMMA + 1], cp[CP_GAMMA + 2]
    scale = 1.0 / (1.0 + cp[CP_SIGMA])
    h = qn[Q_H]
    M, J = qn[Q_M], qn[Q_J]
    r = qn[Q_R]
    ir = qn[Q_INVR]
    i4h2 = 0.25 / (h * h)
    tmax = cp[CP_TAUMAX]
    for ln in range(L):
        x0, x1, x2, x3, x4, x5 = X[0, ln], X[1, ln], X[2, ln], X[3, ln], X[4, ln], X[5, ln]
        d0, d1, d2, d3, d4, d5 = x0, x1, x2, x3, x4, x5  # x = wd[:6]: the reference is the state
        s = _isin(x2)
        c = _icos(x2)
        SN[ln] = s
        CS[ln] = c
        e10 = x0 - d0
        e11 = x1 - d1
        e12 = x2 - d2
        e20 = x3 - d3
        e21 = x4 - d4
        e22 = x5 - d5
        s20 = e20 + e10 if surf == 0.0 else e20 - e10
        s21 = e21 + e11 if surf == 0.0 else e21 - e11
        s22 = e22 + e12 if surf == 0.0 else e22 - e12
        a, b = _inertia_offdiag(qn, s, c)
        cw0, cw1 = _coriolis_times_wdot(qn, s, c, x5)
        if wsm == 0.0:
            fr0, fr1, fr2 = _friction_lane(s, c, h, ir, x3, x4, x5, f, eps)
        else:
            fr0, fr1, fr2 = _friction_lane(s, c, h, ir, x0, x1, x2, f, eps)
        p0, p1, p2 = _solve_inertia(qn, a, b, -cw0 - fr0, -cw1 - fr1, -fr2)
        P[0, ln], P[1, ln], P[2, ln] = p0, p1, p2
        # Eq (44) with sign(S2) and lambda_hat = 0 ("sm"), then Eq (29)
        sg0 = 1.0 if s20 > 0.0 else (-1.0 if s20 < 0.0 else 0.0)
        sg1 = 1.0 if s21 > 0.0 else (-1.0 if s21 < 0.0 else 0.0)
        sg2 = 1.0 if s22 > 0.0 else (-1.0 if s22 < 0.0 else 0.0)
        tw0 = -e10 - (x3 - d3) - s20 - g0 * sg0 - 0.0 - p0 + X[6, ln]
        tw1 = -e11 - (x4 - d4) - s21 - g1 * sg1 - 0.0 - p1 + X[7, ln]
        tw2 = -e12 - (x5 - d5) - s22 - g2 * sg2 - 0.0 - p2 + X[8, ln]
        TAUW[0, ln], TAUW[1, ln], TAUW[2, ln] = tw0, tw1, tw2
        tl0 = tw0 * scale
        tl1 = tw1 * scale
        tl2 = tw2 * scale
        F0 = M * tl0 + a * tl2
        F1 = M * tl1 + b * tl2
        F2 = a * tl0 + b * tl1 + J * tl2
        t00, t01 = -c + s, -c - s
        t10, t11 = -c - s, c - s
        t20, t21 = c - s, c + s
        t30, t31 = c + s, -c + s
        t2 = -h
        tq0 = r * ((t00 * F0 + t01 * F1) * 0.25 + t2 * F2 * i4h2)
        tq1 = r * ((t10 * F0 + t11 * F1) * 0.25 + t2 * F2 * i4h2)
        tq2 = r * ((t20 * F0 + t21 * F1) * 0.25 + t2 * F2 * i4h2)
        tq3 = r * ((t30 * F0 + t31 * F1) * 0.25 + t2 * F2 * i4h2)
        tq0 = tmax if tq0 > tmax else (-tmax if tq0 < -tmax else tq0)  # Eq (27), per wheel
        tq1 = tmax if tq1 > tmax else (-tmax if tq1 < -tmax else tq1)
        tq2 = tmax if tq2 > tmax else (-tmax if tq2 < -tmax else tq2)
        tq3 = tmax if tq3 > tmax else (-tmax if tq3 < -tmax else tq3)
        TWH[0, ln], TWH[1, ln], TWH[2, ln], TWH[3, ln] = tq0, tq1, tq2, tq3
        q0 = 0.0 + t00 * tq0 * ir
        q1 = 0.0 + t01 * tq0 * ir
        q2 = 0.0 + t2 * tq0 * ir
        q0 += t10 * tq1 * ir
        q1 += t11 * tq1 * ir
        q2 += t2 * tq1 * ir
        q0 += t20 * tq2 * ir
        q1 += t21 * tq2 * ir
        q2 += t2 * tq2 * ir
        q0 += t30 * tq3 * ir
        q1 += t31 * tq3 * ir
        q2 += t2 * tq3 * ir
        u0, u1, u2 = _solve_inertia(qn, a, b, q0, q1, q2)
        DTAU[0, ln] = u0 - tl0
        DTAU[1, ln] = u1 - tl1
        DTAU[2, ln] = u2 - tl2


@njit(cache=CACHE, error_model="numpy")
def _bounds_lanes(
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
    cuts,
    s0,
    s1,
    lam_max,
    lam_min,
    rate_max,
    rate_smooth,
    b_diag_min,
    b_diag_max,
    b_abs_max,
):
    """:func:`_bounds_chunk_scalar` on lanes of :data:`LANES` consecutive samples, bit for bit.

    Per block of samples: the nominal law (:func:`_nominal_lanes`), the disturbance, and for
    each corner the plant acceleration and lambda_o0, every one a loop over the lanes with
    branches as selects, which LLVM vectorises (``error_model="numpy"``: no zero-division
    branch; the work arrays are the function's own, so they alias nothing).  The nominal law is
    evaluated at every sample (the scalar pass reuses it while the reference rests: a pure
    function of the row, the same bits).  The last block repeats its last sample in the unused
    lanes, whose rates are masked.

    The reductions keep one accumulator per lane, with the scalar pass's comparisons: a max /
    min over non-NaN values does not depend on the order, except which zero (+0 or -0) is kept
    on a tie at zero: the scalar pass keeps the first.  So each lane also records the block where
    its extremum was first reached, and the lanes are merged to the one reached first (block,
    then lane: the sample order).  The rates are >= +0 (abs), so their order does not matter.
    B is folded in sample by sample by the scalar code (:func:`_input_gain_reduce`) at the
    samples s with s % b_every == 0, in order.  ``rate_smooth``: as ``rate_max`` with the pairs
    (s - 1, s), s in ``cuts``, left out.  Other arguments and outputs as :func:`_bounds_chunk_scalar`.
    """
    if cp[CP_KIND] != KIND_SM or not (cp[CP_PHIS] <= 0.0 and cp[CP_PHIS + 1] <= 0.0 and cp[CP_PHIS + 2] <= 0.0):
        raise ValueError("the a priori pass evaluates the 'sm' law with sign(S2) (no boundary layer)")
    L = LANES
    C = p_corners.shape[0]
    CK = 3 * C
    qn = _derived(p_nom)
    qts = np.empty((C, qn.shape[0]))
    for k in range(C):
        qts[k] = _derived(p_corners[k])
    sigma = cp[CP_SIGMA]
    X = np.empty((9, L))
    TS = np.empty(L)
    TP = np.empty(L)
    SN = np.empty(L)
    CS = np.empty(L)
    DL = np.empty((3, L))
    TWH = np.empty((4, L))
    P = np.empty((3, L))
    TAUW = np.empty((3, L))
    DTAU = np.empty((3, L))
    FR = np.empty((3, L))
    INV = np.empty(L)
    ROK = np.empty(L, dtype=np.bool_)
    SOK = np.empty(L, dtype=np.bool_)
    LAM = np.zeros((CK, L + 1))  # column 0: the previous block's last sample
    MX = np.full((CK, L), -np.inf)
    MN = np.full((CK, L), np.inf)
    MXB = np.full((CK, L), np.inf)  # block of the first sample reaching the lane's extremum
    MNB = np.full((CK, L), np.inf)
    RM = np.zeros((CK, L))
    RS = np.zeros((CK, L))
    for k in range(C):
        for j in range(3):
            b_diag_min[k, j] = np.inf
            b_diag_max[k, j] = -np.inf
            for i in range(3):
                b_abs_max[k, j, i] = 0.0
    first = max(s0 - 1, 0)
    nblk = (s1 - first + L - 1) // L
    for blk in range(nblk):
        sb = first + blk * L
        m = min(L, s1 - sb)
        fblk = float(blk)
        for ln in range(L):
            s = sb + ln if ln < m else s1 - 1
            for j in range(9):
                X[j, ln] = wd[s, j]
            TS[ln] = times[s]
            TP[ln] = times[s - 1] if s > 0 else times[s]
            ok = ln < m and s > first
            ROK[ln] = ok
            for ci in range(cuts.shape[0]):
                if s == cuts[ci]:
                    ok = False
            SOK[ln] = ok
        _nominal_lanes(cp, qn, f, eps, X, SN, CS, TWH, P, TAUW, DTAU)
        for ln in range(L):
            t = TS[ln]
            DL[0, ln] = dist[0, 0] + dist[1, 0] * _isin(dist[2, 0] * t + dist[3, 0])  # Eq (10)
            DL[1, ln] = dist[0, 1] + dist[1, 1] * _isin(dist[2, 1] * t + dist[3, 1])
            DL[2, ln] = dist[0, 2] + dist[1, 2] * _isin(dist[2, 2] * t + dist[3, 2])
            INV[ln] = 1.0 / (t - TP[ln])
        h_prev = 0.0
        ir_prev = 0.0
        for k in range(C):
            hk = qts[k, Q_H]
            ir = qts[k, Q_INVR]
            if k == 0 or hk != h_prev or ir != ir_prev:  # friction: shared by plants with equal h, r
                for ln in range(L):
                    if ws_mode == 0:
                        v0, v1, v2 = X[3, ln], X[4, ln], X[5, ln]
                    else:
                        v0, v1, v2 = X[0, ln], X[1, ln], X[2, ln]
                    FR[0, ln], FR[1, ln], FR[2, ln] = _friction_lane(SN[ln], CS[ln], hk, ir, v0, v1, v2, f, eps)
                h_prev = hk
                ir_prev = ir
            qt = qts[k]
            if printed:
                for ln in range(L):
                    a, b = _inertia_offdiag(qt, SN[ln], CS[ln])
                    l0, l1, l2 = _solve_inertia(qt, a, b, DL[0, ln], DL[1, ln], DL[2, ln])
                    LAM[3 * k, ln + 1] = -sigma / (1 + sigma) + DTAU[0, ln] + l0
                    LAM[3 * k + 1, ln + 1] = -sigma / (1 + sigma) + DTAU[1, ln] + l1
                    LAM[3 * k + 2, ln + 1] = -sigma / (1 + sigma) + DTAU[2, ln] + l2
            else:
                for ln in range(L):  # Eq (1) for this plant: afhsm.model._accel_sc term for term
                    s = SN[ln]
                    c = CS[ln]
                    t00, t01 = -c + s, -c - s
                    t10, t11 = -c - s, c - s
                    t20, t21 = c - s, c + s
                    t30, t31 = c + s, -c + s
                    t2 = -hk
                    cw0, cw1 = _coriolis_times_wdot(qt, s, c, X[5, ln])
                    a, b = _inertia_offdiag(qt, s, c)
                    q0 = DL[0, ln] - cw0 - FR[0, ln]
                    q1 = DL[1, ln] - cw1 - FR[1, ln]
                    q2 = DL[2, ln] - FR[2, ln]
                    ti = TWH[0, ln] * ir
                    q0 += t00 * ti
                    q1 += t01 * ti
                    q2 += t2 * ti
                    ti = TWH[1, ln] * ir
                    q0 += t10 * ti
                    q1 += t11 * ti
                    q2 += t2 * ti
                    ti = TWH[2, ln] * ir
                    q0 += t20 * ti
                    q1 += t21 * ti
                    q2 += t2 * ti
                    ti = TWH[3, ln] * ir
                    q0 += t30 * ti
                    q1 += t31 * ti
                    q2 += t2 * ti
                    u0, u1, u2 = _solve_inertia(qt, a, b, q0, q1, q2)
                    LAM[3 * k, ln + 1] = u0 - P[0, ln] - TAUW[0, ln]
                    LAM[3 * k + 1, ln + 1] = u1 - P[1, ln] - TAUW[1, ln]
                    LAM[3 * k + 2, ln + 1] = u2 - P[2, ln] - TAUW[2, ln]
        for kj in range(CK):
            for ln in range(L):  # loads, selects, unconditional stores: one vector loop
                v = LAM[kj, ln + 1]
                mx, mxb, mn, mnb = MX[kj, ln], MXB[kj, ln], MN[kj, ln], MNB[kj, ln]
                rm, rs = RM[kj, ln], RS[kj, ln]
                up = v > mx
                dn = v < mn
                r = abs(v - LAM[kj, ln]) * INV[ln]
                MX[kj, ln] = v if up else mx
                MXB[kj, ln] = fblk if up else mxb
                MN[kj, ln] = v if dn else mn
                MNB[kj, ln] = fblk if dn else mnb
                RM[kj, ln] = r if (ROK[ln] & (r > rm)) else rm
                RS[kj, ln] = r if (SOK[ln] & (r > rs)) else rs
            LAM[kj, 0] = LAM[kj, m]
        for ln in range(m):
            if (sb + ln) % b_every == 0:
                _input_gain_reduce(qn, qts, SN[ln], CS[ln], sigma, b_diag_min, b_diag_max, b_abs_max)
    for k in range(C):
        for j in range(3):
            kj = 3 * k + j
            best = -np.inf
            bb = np.inf
            low = np.inf
            lb = np.inf
            rm = 0.0
            rs = 0.0
            for ln in range(L):
                v = MX[kj, ln]
                if v > best or (v == best and MXB[kj, ln] < bb):
                    best = v
                    bb = MXB[kj, ln]
                v = MN[kj, ln]
                if v < low or (v == low and MNB[kj, ln] < lb):
                    low = v
                    lb = MNB[kj, ln]
                if RM[kj, ln] > rm:
                    rm = RM[kj, ln]
                if RS[kj, ln] > rs:
                    rs = RS[kj, ln]
            lam_max[k, j] = best
            lam_min[k, j] = low
            rate_max[k, j] = rm
            rate_smooth[k, j] = rs


@njit(cache=CACHE, parallel=True)
def _bounds_along_scalar(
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
        _bounds_chunk_scalar(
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
def _bounds_chunk_scalar(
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

    The arithmetic of :func:`afhsm.model._accel` term for term, at the state x = [w, w_dot]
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

    Same clipping as :meth:`afhsm.trajectory.DesiredTrajectory.__call__`: times are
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
