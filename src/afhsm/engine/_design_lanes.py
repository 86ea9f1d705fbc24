"""The a priori pass on sample lanes: :func:`bounds_lanes` reduces lambda_o0 and B over a chunk of samples
for every corner of the uncertainty box (:func:`afhsm.engine._design.bounds_along_cut` splits the run
into chunks and merges them).

The pass runs on lanes of :data:`LANES` consecutive samples (B on lanes of the 8 corners): every branch
a select, every lane loop vectorised by LLVM (AVX-512 / AVX2 on the host's target; no FMA without
fast-math), with the scalar pass's arithmetic term for term and its reductions in an order that gives
the same bits (max / min over lanes, the first of tied zeros kept).  Samples, not corners, are the
lanes: the nominal law, the disturbance's sines and the heading's sine and cosine are per sample, so on
corner lanes they would stay scalar code run once per sample; on sample lanes everything but the
loading of the reference rows is vector code, and 16 lanes are two AVX-512 / four AVX2 registers of
float64.  The model's primitives on scalars are :mod:`afhsm.engine._scalar_model`'s.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..numerics import detmath
from ..numerics._numba_cache import CACHE
from ..physics.controllers import (
    CP_GAMMA,
    CP_KIND,
    CP_PHIS,
    CP_SIGMA,
    CP_SURF,
    CP_TAUMAX,
    CP_WS,
    KIND_SM,
)
from ..physics.model import (
    Q_H,
    Q_INVM,
    Q_INVR,
    Q_INVSCHUR,
    Q_J,
    Q_M,
    Q_M2L,
    Q_R,
    derived_constants,
    inertia_offdiag,
)
from ._scalar_model import coriolis_s, friction_lane, offdiag_s, solve_s

#: samples evaluated together (a multiple of the vector width: 2 zmm / 4 ymm registers of float64)
LANES = 16


def _inline_detmath():
    """:mod:`afhsm.numerics.detmath`'s own source of ``sin`` and ``cos``, compiled ``inline="always"``.

    The compiled ``detmath.sin`` is a separate numba library: a loop calling it keeps the call and
    stays scalar.  Inlined at numba's IR level the same source becomes part of the lane loop, and
    LLVM turns its branches (the range tests, the quadrant) into selects over the lanes.  The
    functions are detmath's, evaluated by :func:`afhsm.numerics.detmath.pure_python`'s copy of the module
    (every helper a plain function), with those the two call decorated here: the same arithmetic,
    the same bits (``tests/test_design_lanes.py`` compares them with ``detmath.sin`` / ``cos``).
    """
    mod = detmath.pure_python()
    for name in ("_bits", "_ksin", "_kcos", "_rem_pio2", "sin", "cos"):
        mod.__dict__[name] = njit(inline="always", error_model="numpy")(mod.__dict__[name])
    return mod.sin, mod.cos


_isin, _icos = _inline_detmath()


#: The lane pass's work buffers W and R (:func:`bounds_lanes`): rows of _S = LANES + 1 floats, lane
#: ln of a row at column ln (of the lambda_o0 rows at ln + 1, column 0 holding the previous block's
#: last sample).  A few buffers at constant row offsets, rather than one array per quantity, so
#: that LLVM sees that the loads and stores of a lane loop do not overlap (separate arrays need one
#: runtime overlap check per pair, too many: the loop then stays scalar); a loop whose stores move
#: with the corner writes to R and reads W (one check).  W's rows: the reference rows X (9),
#: sin and cos of the heading, the disturbance (3), the nominal law's wheel torques (4), p (3),
#: tau_w (3), Delta tau (3), the plant's friction term (3), 1 / dt of the rate and of the smooth
#: rate (0 where the pair (s - 1, s) does not count: the rate is then +0 or NaN, never above an
#: accumulator >= +0), the times t[s] and t[s - 1]; R's: lambda_o0 per corner and axis, and six
#: accumulators per corner and axis (max, the block of the first sample reaching it, min, its
#: block, rate, smooth rate).
MAX_CORNERS = 8


_CKMAX = 3 * MAX_CORNERS


_S = LANES + 1


_R_X = 0


_R_SN = 9


_R_CS = 10


_R_DL = 11


_R_TWH = 14


_R_P = 18


_R_TAUW = 21


_R_DTAU = 24


_R_FR = 27


_R_INV = 30


_R_TS = 32


_R_TP = 33


_W_ROWS = 34


# the second buffer R: lambda_o0 (row kj = 3 k + j for corner k, axis j) and the accumulators
# (accumulator f of corner-axis kj: row _R_ACC + f * _CKMAX + kj)
_R_LAM = 0


_R_ACC = _CKMAX


_R_ROWS = _R_ACC + 6 * _CKMAX


# the third buffer BQ, B on corner lanes (corner k at column k): the plants' m2 l, 1 / M, 1 / Schur
# complement and h, then the running min and max of each diagonal entry and max |b_ij| (row-major)
_B_M2L = 0


_B_INVM = 1


_B_INVSCHUR = 2


_B_H = 3


_B_DMIN = 4


_B_DMAX = 7


_B_ABS = 10


_B_ROWS = 19


@njit(cache=CACHE, inline="always")
def lanes_apply(cp):
    """The law the lane pass evaluates (:func:`_nominal_lanes`): "sm" with sign(S2), no boundary
    layer, which is what :func:`afhsm.engine.design.corner_bounds` builds."""
    return cp[CP_KIND] == KIND_SM and cp[CP_PHIS] <= 0.0 and cp[CP_PHIS + 1] <= 0.0 and cp[CP_PHIS + 2] <= 0.0


@njit(cache=CACHE, inline="always")
def _nominal_lanes(cp, qn, f, eps, W):
    """The nominal control law at x = wd[:6] on every lane: :func:`afhsm.physics.controllers.control_sc`
    for the "sm" law without boundary layer (what the pass evaluates;
    :func:`afhsm.engine._design.bounds_along_cut` checks it), term for term, branches as selects.

    Reads the reference rows X of the buffer W (:data:`_R_X`); writes sin and cos of the heading,
    the wheel torques, p of Eq (18), tau_w and Delta tau of Eq (28) (``out[CO_TAU_WHEEL]``,
    ``out[CO_P]``, ``out[CO_TAU_W]``, ``out[CO_DTAU]`` of the scalar law).
    """
    L = LANES
    S = _S
    surf = cp[CP_SURF]
    wsm = cp[CP_WS]
    g0, g1, g2 = cp[CP_GAMMA], cp[CP_GAMMA + 1], cp[CP_GAMMA + 2]
    scale = 1.0 / (1.0 + cp[CP_SIGMA])
    tmax = cp[CP_TAUMAX]
    h = qn[Q_H]
    M, J = qn[Q_M], qn[Q_J]
    r = qn[Q_R]
    ir = qn[Q_INVR]
    m2l, iM, isch = qn[Q_M2L], qn[Q_INVM], qn[Q_INVSCHUR]
    fa, fb, fc, fd = f[0], f[1], f[2], f[3]
    i4h2 = 0.25 / (h * h)
    for ln in range(L):
        x0, x1, x2 = W[_R_X * S + ln], W[(_R_X + 1) * S + ln], W[(_R_X + 2) * S + ln]
        x3, x4, x5 = W[(_R_X + 3) * S + ln], W[(_R_X + 4) * S + ln], W[(_R_X + 5) * S + ln]
        d0, d1, d2, d3, d4, d5 = x0, x1, x2, x3, x4, x5  # x = wd[:6]: the reference is the state
        s = _isin(x2)
        c = _icos(x2)
        W[_R_SN * S + ln] = s
        W[_R_CS * S + ln] = c
        e10 = x0 - d0
        e11 = x1 - d1
        e12 = x2 - d2
        e20 = x3 - d3
        e21 = x4 - d4
        e22 = x5 - d5
        s20 = e20 + e10 if surf == 0.0 else e20 - e10
        s21 = e21 + e11 if surf == 0.0 else e21 - e11
        s22 = e22 + e12 if surf == 0.0 else e22 - e12
        a, b = offdiag_s(m2l, s, c)
        cw0, cw1 = coriolis_s(m2l, s, c, x5)
        if wsm == 0.0:
            fr0, fr1, fr2 = friction_lane(s, c, h, ir, x3, x4, x5, fa, fb, fc, fd, eps)
        else:
            fr0, fr1, fr2 = friction_lane(s, c, h, ir, x0, x1, x2, fa, fb, fc, fd, eps)
        p0, p1, p2 = solve_s(iM, isch, a, b, -cw0 - fr0, -cw1 - fr1, -fr2)
        W[_R_P * S + ln] = p0
        W[(_R_P + 1) * S + ln] = p1
        W[(_R_P + 2) * S + ln] = p2
        # Eq (44) with sign(S2) and lambda_hat = 0 ("sm"), then Eq (29)
        sg0 = 1.0 if s20 > 0.0 else (-1.0 if s20 < 0.0 else 0.0)
        sg1 = 1.0 if s21 > 0.0 else (-1.0 if s21 < 0.0 else 0.0)
        sg2 = 1.0 if s22 > 0.0 else (-1.0 if s22 < 0.0 else 0.0)
        tw0 = -e10 - (x3 - d3) - s20 - g0 * sg0 - 0.0 - p0 + W[(_R_X + 6) * S + ln]
        tw1 = -e11 - (x4 - d4) - s21 - g1 * sg1 - 0.0 - p1 + W[(_R_X + 7) * S + ln]
        tw2 = -e12 - (x5 - d5) - s22 - g2 * sg2 - 0.0 - p2 + W[(_R_X + 8) * S + ln]
        W[_R_TAUW * S + ln] = tw0
        W[(_R_TAUW + 1) * S + ln] = tw1
        W[(_R_TAUW + 2) * S + ln] = tw2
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
        W[_R_TWH * S + ln] = tq0
        W[(_R_TWH + 1) * S + ln] = tq1
        W[(_R_TWH + 2) * S + ln] = tq2
        W[(_R_TWH + 3) * S + ln] = tq3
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
        u0, u1, u2 = solve_s(iM, isch, a, b, q0, q1, q2)
        W[_R_DTAU * S + ln] = u0 - tl0
        W[(_R_DTAU + 1) * S + ln] = u1 - tl1
        W[(_R_DTAU + 2) * S + ln] = u2 - tl2


@njit(cache=CACHE, inline="always")
def _input_gain_corners(qn, sn, cs, sigma, BQ):
    """The scalar reference's ``input_gain_reduce`` (``tests/_reference_kernels.py``) with the corners on
    lanes: the plants' constants and the running reductions are rows of ``BQ`` (:data:`_B_ROWS`),
    corner k at column k; the same arithmetic and comparisons per corner, as selects, in the same
    sample order."""
    S = _S
    an, bn = inertia_offdiag(qn, sn, cs)
    M, J = qn[Q_M], qn[Q_J]
    hn = qn[Q_H]
    scale = 1.0 / (1.0 + sigma)
    for k in range(MAX_CORNERS):  # a constant count (LLVM vectorises it); columns >= C unused
        m2l = BQ[_B_M2L * S + k]
        iM = BQ[_B_INVM * S + k]
        isch = BQ[_B_INVSCHUR * S + k]
        g2 = BQ[_B_H * S + k] / hn
        ap, bp = offdiag_s(m2l, sn, cs)
        # columns of I_n (Eq 3): [M, 0, a], [0, M, b], [a, b, J]
        u00, u10, u20 = solve_s(iM, isch, ap, bp, M, 0.0, g2 * an)
        u01, u11, u21 = solve_s(iM, isch, ap, bp, 0.0, M, g2 * bn)
        u02, u12, u22 = solve_s(iM, isch, ap, bp, an, bn, g2 * J)
        v00, v10, v20 = u00 * scale, u10 * scale, u20 * scale
        v01, v11, v21 = u01 * scale, u11 * scale, u21 * scale
        v02, v12, v22 = u02 * scale, u12 * scale, u22 * scale
        d = BQ[_B_DMIN * S + k]
        BQ[_B_DMIN * S + k] = v00 if v00 < d else d
        d = BQ[(_B_DMIN + 1) * S + k]
        BQ[(_B_DMIN + 1) * S + k] = v11 if v11 < d else d
        d = BQ[(_B_DMIN + 2) * S + k]
        BQ[(_B_DMIN + 2) * S + k] = v22 if v22 < d else d
        d = BQ[_B_DMAX * S + k]
        BQ[_B_DMAX * S + k] = v00 if v00 > d else d
        d = BQ[(_B_DMAX + 1) * S + k]
        BQ[(_B_DMAX + 1) * S + k] = v11 if v11 > d else d
        d = BQ[(_B_DMAX + 2) * S + k]
        BQ[(_B_DMAX + 2) * S + k] = v22 if v22 > d else d
        _abs_max_row(BQ, (_B_ABS + 0) * S + k, abs(v00))
        _abs_max_row(BQ, (_B_ABS + 1) * S + k, abs(v01))
        _abs_max_row(BQ, (_B_ABS + 2) * S + k, abs(v02))
        _abs_max_row(BQ, (_B_ABS + 3) * S + k, abs(v10))
        _abs_max_row(BQ, (_B_ABS + 4) * S + k, abs(v11))
        _abs_max_row(BQ, (_B_ABS + 5) * S + k, abs(v12))
        _abs_max_row(BQ, (_B_ABS + 6) * S + k, abs(v20))
        _abs_max_row(BQ, (_B_ABS + 7) * S + k, abs(v21))
        _abs_max_row(BQ, (_B_ABS + 8) * S + k, abs(v22))


@njit(cache=CACHE, inline="always")
def _abs_max_row(BQ, i, av):
    """``if av > BQ[i]: BQ[i] = av`` as a select and an unconditional store."""
    d = BQ[i]
    BQ[i] = av if av > d else d


@njit(cache=CACHE, inline="always")
def _first_max(v, acc, acc_blk, blk):
    """One lane's running max in sample order, as the scalar pass keeps it (``if v > acc``), and
    the block ``blk`` of the first sample that reached it: ``(acc', acc_blk')``, as selects."""
    up = v > acc
    return (v if up else acc), (blk if up else acc_blk)


@njit(cache=CACHE, inline="always")
def _first_min(v, acc, acc_blk, blk):
    """:func:`_first_max` for the min (``if v < acc``)."""
    dn = v < acc
    return (v if dn else acc), (blk if dn else acc_blk)


@njit(cache=CACHE, inline="always")
def _merge_first(R, o, ob, is_max):
    """The lanes' running extrema ``R[o:o + LANES]`` (blocks ``R[ob:ob + LANES]``) merged into the
    scalar pass's result: the extremum first reached in sample order (block, then lane).  Equal
    extrema have equal bits except the zeros, +0 == -0: the first in sample order is kept, as the
    scalar pass keeps it.  All lanes at their initial +-inf (no non-NaN value) give that value."""
    best = -np.inf if is_max else np.inf
    bb = np.inf
    for ln in range(LANES):
        v = R[o + ln]
        better = v > best if is_max else v < best
        if better or (v == best and R[ob + ln] < bb):
            best = v
            bb = R[ob + ln]
    return best


@njit(cache=CACHE, error_model="numpy")
def bounds_lanes(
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
    """The scalar reference ``bounds_chunk_scalar`` (``tests/_reference_kernels.py``) on lanes of
    :data:`LANES` consecutive samples, bit for bit.

    Per block of samples: the nominal law (:func:`_nominal_lanes`), the disturbance, and for
    each corner the plant acceleration and lambda_o0, every one a loop over the lanes with
    branches as selects, which LLVM vectorises (``error_model="numpy"``: no zero-division
    branch; one work buffer, :data:`_R_X`).  The nominal law is evaluated at every sample (the
    scalar pass reuses it while the reference rests: a pure function of the row, the same bits).
    The last block repeats its last sample in the unused lanes, whose rates are masked.

    The reductions keep one accumulator per lane, with the scalar pass's comparisons: a max /
    min over non-NaN values does not depend on the order, except which zero (+0 or -0) is kept
    on a tie at zero: the scalar pass keeps the first.  So each lane also records the block where
    its extremum was first reached, and the lanes are merged to the one reached first (block,
    then lane: the sample order).  The rates are >= +0 (abs), so their order does not matter.
    B is folded in sample by sample on corner lanes (:func:`_input_gain_corners`) at the
    samples s with s % b_every == 0, in order.  ``rate_smooth``: as ``rate_max`` with the pairs
    (s - 1, s), s in ``cuts``, left out.  Other arguments and outputs as ``bounds_chunk_scalar``.

    One function of ~210 lines, over the project's 120-line limit: what is left is the block loop and the corner
    loop over the buffers W, R and BQ and a dozen per-chunk scalars bound once; the per-lane
    arithmetic is already in ``inline="always"`` helpers (:func:`_nominal_lanes`,
    :func:`_input_gain_corners`, :func:`_first_max` ...).  A further split would pass the buffers and
    the scalars to more helpers, as the trial on the lane loop did
    (:func:`afhsm.engine._lane_loop.run_lanes`, docs/performance.md); not split.
    """
    L = LANES
    S = _S
    C = p_corners.shape[0]
    CK = 3 * C
    qn = derived_constants(p_nom)
    qts = np.empty((C, qn.shape[0]))
    for k in range(C):
        qts[k] = derived_constants(p_corners[k])
    sigma = cp[CP_SIGMA]
    fa, fb, fc, fd = f[0], f[1], f[2], f[3]
    b00, b01, b02 = dist[0, 0], dist[0, 1], dist[0, 2]
    a10, a11, a12 = dist[1, 0], dist[1, 1], dist[1, 2]
    w20, w21, w22 = dist[2, 0], dist[2, 1], dist[2, 2]
    p30, p31, p32 = dist[3, 0], dist[3, 1], dist[3, 2]
    W = np.zeros(_W_ROWS * S)
    R = np.zeros(_R_ROWS * S)
    for kj in range(CK):
        for ln in range(L):
            R[(_R_ACC + kj) * S + ln] = -np.inf
            R[(_R_ACC + _CKMAX + kj) * S + ln] = np.inf
            R[(_R_ACC + 2 * _CKMAX + kj) * S + ln] = np.inf
            R[(_R_ACC + 3 * _CKMAX + kj) * S + ln] = np.inf
    # B on corner lanes: the plants' constants and the running reductions, rows of the buffer BQ
    BQ = np.zeros(_B_ROWS * S)
    for k in range(C):
        BQ[_B_M2L * S + k] = qts[k, Q_M2L]
        BQ[_B_INVM * S + k] = qts[k, Q_INVM]
        BQ[_B_INVSCHUR * S + k] = qts[k, Q_INVSCHUR]
        BQ[_B_H * S + k] = qts[k, Q_H]
        for j in range(3):
            BQ[(_B_DMIN + j) * S + k] = np.inf
            BQ[(_B_DMAX + j) * S + k] = -np.inf
    first = max(s0 - 1, 0)
    nblk = (s1 - first + L - 1) // L
    for blk in range(nblk):
        sb = first + blk * L
        m = min(L, s1 - sb)
        fblk = float(blk)
        for ln in range(L):
            s = sb + ln if ln < m else s1 - 1
            for j in range(9):
                W[(_R_X + j) * S + ln] = wd[s, j]
            ts = times[s]
            tp = times[s - 1] if s > 0 else ts
            W[_R_TS * S + ln] = ts
            W[_R_TP * S + ln] = tp
            ok = ln < m and s > first
            inv = 1.0 / (ts - tp)
            W[_R_INV * S + ln] = inv if ok else 0.0
            for ci in range(cuts.shape[0]):
                if s == cuts[ci]:
                    ok = False
            W[(_R_INV + 1) * S + ln] = inv if ok else 0.0
        if blk > 0:  # the previous block's last sample (lane L - 1): lane 0's previous one
            for kj in range(CK):  # (copied here, a block after its store, not right after it)
                R[kj * S + _R_LAM * S] = R[kj * S + (_R_LAM * S + L)]
        _nominal_lanes(cp, qn, f, eps, W)
        for ln in range(L):  # Eq (10)
            t = W[_R_TS * S + ln]
            W[_R_DL * S + ln] = b00 + a10 * _isin(w20 * t + p30)
            W[(_R_DL + 1) * S + ln] = b01 + a11 * _isin(w21 * t + p31)
            W[(_R_DL + 2) * S + ln] = b02 + a12 * _isin(w22 * t + p32)
        h_prev = 0.0
        ir_prev = 0.0
        for k in range(C):
            hk = qts[k, Q_H]
            ir = qts[k, Q_INVR]
            m2l, iM, isch = qts[k, Q_M2L], qts[k, Q_INVM], qts[k, Q_INVSCHUR]
            if k == 0 or hk != h_prev or ir != ir_prev:  # friction: shared by plants with equal h, r
                for ln in range(L):
                    s = W[_R_SN * S + ln]
                    c = W[_R_CS * S + ln]
                    if ws_mode == 0:
                        v0, v1, v2 = W[(_R_X + 3) * S + ln], W[(_R_X + 4) * S + ln], W[(_R_X + 5) * S + ln]
                    else:
                        v0, v1, v2 = W[_R_X * S + ln], W[(_R_X + 1) * S + ln], W[(_R_X + 2) * S + ln]
                    fr0, fr1, fr2 = friction_lane(s, c, hk, ir, v0, v1, v2, fa, fb, fc, fd, eps)
                    W[_R_FR * S + ln] = fr0
                    W[(_R_FR + 1) * S + ln] = fr1
                    W[(_R_FR + 2) * S + ln] = fr2
                h_prev = hk
                ir_prev = ir
            o0 = 3 * k * S + (_R_LAM * S + 1)
            o1 = o0 + S
            o2 = o1 + S
            if printed:
                for ln in range(L):
                    a, b = offdiag_s(m2l, W[_R_SN * S + ln], W[_R_CS * S + ln])
                    dl0, dl1, dl2 = W[_R_DL * S + ln], W[(_R_DL + 1) * S + ln], W[(_R_DL + 2) * S + ln]
                    l0, l1, l2 = solve_s(iM, isch, a, b, dl0, dl1, dl2)
                    R[o0 + ln] = -sigma / (1 + sigma) + W[_R_DTAU * S + ln] + l0
                    R[o1 + ln] = -sigma / (1 + sigma) + W[(_R_DTAU + 1) * S + ln] + l1
                    R[o2 + ln] = -sigma / (1 + sigma) + W[(_R_DTAU + 2) * S + ln] + l2
            else:
                for ln in range(L):  # Eq (1) for this plant: afhsm.physics.model.plant_accel_sc term for term
                    s = W[_R_SN * S + ln]
                    c = W[_R_CS * S + ln]
                    t00, t01 = -c + s, -c - s
                    t10, t11 = -c - s, c - s
                    t20, t21 = c - s, c + s
                    t30, t31 = c + s, -c + s
                    t2 = -hk
                    cw0, cw1 = coriolis_s(m2l, s, c, W[(_R_X + 5) * S + ln])
                    a, b = offdiag_s(m2l, s, c)
                    q0 = W[_R_DL * S + ln] - cw0 - W[_R_FR * S + ln]
                    q1 = W[(_R_DL + 1) * S + ln] - cw1 - W[(_R_FR + 1) * S + ln]
                    q2 = W[(_R_DL + 2) * S + ln] - W[(_R_FR + 2) * S + ln]
                    ti = W[_R_TWH * S + ln] * ir
                    q0 += t00 * ti
                    q1 += t01 * ti
                    q2 += t2 * ti
                    ti = W[(_R_TWH + 1) * S + ln] * ir
                    q0 += t10 * ti
                    q1 += t11 * ti
                    q2 += t2 * ti
                    ti = W[(_R_TWH + 2) * S + ln] * ir
                    q0 += t20 * ti
                    q1 += t21 * ti
                    q2 += t2 * ti
                    ti = W[(_R_TWH + 3) * S + ln] * ir
                    q0 += t30 * ti
                    q1 += t31 * ti
                    q2 += t2 * ti
                    u0, u1, u2 = solve_s(iM, isch, a, b, q0, q1, q2)
                    R[o0 + ln] = u0 - W[_R_P * S + ln] - W[_R_TAUW * S + ln]
                    R[o1 + ln] = u1 - W[(_R_P + 1) * S + ln] - W[(_R_TAUW + 1) * S + ln]
                    R[o2 + ln] = u2 - W[(_R_P + 2) * S + ln] - W[(_R_TAUW + 2) * S + ln]
        for kj in range(CK):
            o = kj * S + _R_LAM * S  # sums of constants, not (row + kj) * S: LLVM then sees
            oa = o + _R_ACC * S  # the constant distances between the rows (no overlap)
            for ln in range(L):  # loads, selects, unconditional stores: one vector loop
                v = R[o + ln + 1]
                mx = R[oa + ln]
                mxb = R[oa + _CKMAX * S + ln]
                mn = R[oa + 2 * _CKMAX * S + ln]
                mnb = R[oa + 3 * _CKMAX * S + ln]
                rm = R[oa + 4 * _CKMAX * S + ln]
                rs = R[oa + 5 * _CKMAX * S + ln]
                dv = abs(v - R[o + ln])
                r = dv * W[_R_INV * S + ln]
                rsm = dv * W[(_R_INV + 1) * S + ln]
                R[oa + ln], R[oa + _CKMAX * S + ln] = _first_max(v, mx, mxb, fblk)
                R[oa + 2 * _CKMAX * S + ln], R[oa + 3 * _CKMAX * S + ln] = _first_min(v, mn, mnb, fblk)
                R[oa + 4 * _CKMAX * S + ln] = r if r > rm else rm
                R[oa + 5 * _CKMAX * S + ln] = rsm if rsm > rs else rs
        for ln in range(m):
            if (sb + ln) % b_every == 0:
                _input_gain_corners(qn, W[_R_SN * S + ln], W[_R_CS * S + ln], sigma, BQ)
    for k in range(C):
        for j in range(3):
            oa = (3 * k + j) * S + _R_ACC * S
            rm = 0.0
            rs = 0.0
            for ln in range(L):
                if R[oa + 4 * _CKMAX * S + ln] > rm:
                    rm = R[oa + 4 * _CKMAX * S + ln]
                if R[oa + 5 * _CKMAX * S + ln] > rs:
                    rs = R[oa + 5 * _CKMAX * S + ln]
            b_diag_min[k, j] = BQ[(_B_DMIN + j) * S + k]
            b_diag_max[k, j] = BQ[(_B_DMAX + j) * S + k]
            for i in range(3):
                b_abs_max[k, j, i] = BQ[(_B_ABS + 3 * j + i) * S + k]
            lam_max[k, j] = _merge_first(R, oa, oa + _CKMAX * S, True)
            lam_min[k, j] = _merge_first(R, oa + 2 * _CKMAX * S, oa + 3 * _CKMAX * S, False)
            rate_max[k, j] = rm
            rate_smooth[k, j] = rs
