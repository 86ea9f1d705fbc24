"""The closed loop on lanes, one chunk: :func:`run_lanes` advances the runs of a chunk together
(:func:`afhsm.engine._lanes.run_batch` hands it the chunks; the layout, the bits and the speed are
described there), its steps inlined from :mod:`afhsm.engine._lane_ops` and
:mod:`afhsm.engine._scalar_model`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import detmath
from ..numerics._numba_cache import CACHE
from ..physics.controllers import (
    CP_ADAPT,
    CP_C,
    CP_ETA,
    CP_FREEZE,
    CP_GAMMA,
    CP_K1,
    CP_K2,
    CP_KI,
    CP_KIND,
    CP_LQR,
    CP_MINV,
    CP_PHIS,
    CP_PROJ,
    CP_SIGMA,
    CP_SIZE,
    CP_SURF,
    CP_TAUMAX,
    CP_WS,
)
from ..physics.metrics import (
    A_BLOCK,
    A_E2,
    A_EABS,
    A_EMAX,
    A_HASPREV,
    A_N,
    A_POS2,
    A_POSMAX,
    A_SAT,
    A_T2,
    A_TMAX,
    A_TPREV,
    A_TV,
    A_W2,
    A_WMAX,
    A_WORK,
    NACC,
    NBLK,
)
from ..physics.model import (
    NQ,
    Q_H,
    Q_INVM,
    Q_INVR,
    Q_INVSCHUR,
    Q_J,
    Q_M,
    Q_M2L,
    Q_R,
    derived_constants,
)
from ._kernel import (
    ERROR_BOUND,
    NONFINITE,
    OK,
    R_DTAU,
    R_LAM,
    R_LHAT,
    R_LO,
    R_PSI,
    R_S1,
    R_S2,
    R_SAT,
    R_T,
    R_TAU,
    R_TAUW,
    R_TW,
    R_V,
    R_W,
    R_WD,
    R_WDDOT,
    R_WDOT,
    R_ZETA,
    RL_DELAY,
    RL_LAG,
    RL_NOISE_W,
)
from ._lane_ops import (
    CHUNK,
    accel_lanes,
    copy_row,
    detmath_inline,
    dot7,
    law,
    rotate,
    rows3,
    rows4,
    sincos_select,
    update7,
)
from ._scalar_model import friction_entries

_exp = detmath_inline.exp
_sincos = sincos_select
# the rows of run_lanes' flat buffer F (each CHUNK lanes long): the lanes' controller settings (cp[b]'s
# CP_* entries), Lambda (7 i + k), the super-twisting / integral state, what the controller reads (x or
# its measurement, its heading's sin and cos), the per-lane factors, the control law's outputs, e, tau,
# zeta_dot and the metric accumulator's entries (its first NACC and the current block's NBLK)
F_CPL = 0
F_LAM = F_CPL + CP_SIZE
F_V = F_LAM + 21
F_XM = F_V + 3
F_SNM = F_XM + 6
F_CSM = F_SNM + 1
F_SCALE = F_CSM + 1
F_CC = F_SCALE + 1
F_RATE = F_CC + 1
F_SAT = F_RATE + 1
F_S1_0 = F_SAT + 1
F_S1_1 = F_S1_0 + 1
F_S1_2 = F_S1_1 + 1
F_S2_0 = F_S1_2 + 1
F_S2_1 = F_S2_0 + 1
F_S2_2 = F_S2_1 + 1
F_PP_0 = F_S2_2 + 1
F_PP_1 = F_PP_0 + 1
F_PP_2 = F_PP_1 + 1
F_LH_0 = F_PP_2 + 1
F_LH_1 = F_LH_0 + 1
F_LH_2 = F_LH_1 + 1
F_PSI_0 = F_LH_2 + 1
F_PSI_1 = F_PSI_0 + 1
F_PSI_2 = F_PSI_1 + 1
F_PSI_3 = F_PSI_2 + 1
F_PSI_4 = F_PSI_3 + 1
F_PSI_5 = F_PSI_4 + 1
F_PSI_6 = F_PSI_5 + 1
F_TAUW_0 = F_PSI_6 + 1
F_TAUW_1 = F_TAUW_0 + 1
F_TAUW_2 = F_TAUW_1 + 1
F_TWC_0 = F_TAUW_2 + 1
F_TWC_1 = F_TWC_0 + 1
F_TWC_2 = F_TWC_1 + 1
F_TWC_3 = F_TWC_2 + 1
F_DTAU_0 = F_TWC_3 + 1
F_DTAU_1 = F_DTAU_0 + 1
F_DTAU_2 = F_DTAU_1 + 1
F_E = F_DTAU_2 + 1  # e = w - w_d (3 rows)
F_TAU = F_E + 3  # tau (3)
F_ZETA = F_TAU + 3  # zeta_dot (4)
F_ACC = F_ZETA + 4  # the accumulator's first NACC entries (metrics.accumulate_step's A_*)
F_BLK = F_ACC + NACC  # the current block's NBLK entries (acc[blk .. blk + NBLK - 1])
NF = F_BLK + NBLK


@njit(cache=CACHE, fastmath=False, error_model="numpy")
def run_lanes(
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
    b0,
    nb,
):
    """Runs b0 .. b0 + nb - 1 of the batch on L = lanes_for(nb) lanes (arguments as :func:`run_batch`).

    One function of ~900 lines, over the project's 120-line limit on purpose: a control step is a
    sequence of lane loops (the phases marked ``# ---`` below) over the chunk's rows and some 40 shared
    scalars (the nominal model's constants, the friction, the trajectory's row), all bound to local names
    once per chunk (a lane's controller settings are its column of the flat buffer ``F``, rows ``F_CPL + CP_*``,
    read in the lane loops) so that no loop re-binds or reference-counts an array (see
    :func:`afhsm.engine._lane_ops.accel_lanes`).  A phase moved out must take all of them: numba inlines
    an ``inline="always"`` helper at its IR, a plain call re-binds its array arguments at every call.
    Whether a split into inline helpers keeps the speed is measured, not assumed: docs/performance.md
    (the lane kernel) holds the trial and its numbers.
    """
    L = -(-nb // 8) * 8
    N = wd.shape[0]
    nacc = acc.shape[1]
    record = rec.shape[1] > 0
    h = dt / substeps
    # --- shared settings ------------------------------------------------------------------------
    qn = derived_constants(p_nom)
    rn, Mn, m2ln, Jn, hn, imn, iscn, irn = (
        qn[Q_R],
        qn[Q_M],
        qn[Q_M2L],
        qn[Q_J],
        qn[Q_H],
        qn[Q_INVM],
        qn[Q_INVSCHUR],
        qn[Q_INVR],
    )
    # the controller kind is the chunk's (run_batch checks that a batch has one); every other
    # controller setting is the lane's own (CPL, its row CP_* of cp[b] for lane b, read in the lane loops)
    ikind = int(cp[b0, CP_KIND])
    i4h2 = 0.25 / (hn * hn)
    f0, f1, f2, f3 = f[0], f[1], f[2], f[3]
    # --- per-lane constants and state (lane b0 + l; padding lanes copy lane 0) ----------------------
    QT = np.empty((NQ, CHUNK))
    # the rows the control law, the update law and the metric accumulator read and write, one flat buffer
    # (row r of lane l at F[r * CHUNK + l], r one of the F_* offsets): LLVM proves their loads and stores
    # apart by the constant offsets and vectorises those loops (separate arrays: "too many memory checks");
    # ACC keeps every block's entries, F the current block's (copied at each block's end)
    F = np.zeros(NF * CHUNK)
    BP2 = np.empty(L)  # the error bounds: position squared, heading
    BTH = np.empty(L)
    X = np.empty((6, CHUNK))
    XP = np.empty((6, CHUNK))  # the previous instant's state (delay)
    ACC = np.empty((nacc, CHUNK))
    PHS = np.empty((3, CHUNK))
    PHC = np.empty((3, CHUNK))
    ROS = np.empty((3, CHUNK))
    ROC = np.empty((3, CHUNK))
    DB = np.empty((3, CHUNK))  # disturbance bias, amplitude
    DA = np.empty((3, CHUNK))
    D1 = np.empty((3, CHUNK))  # delta at the end of the last (sub)step
    DM = np.empty((3, CHUNK))  # delta at the half step
    ALPHA = np.empty(L)
    LAG = np.zeros(L, dtype=np.bool_)
    TA = (np.zeros(L), np.zeros(L), np.zeros(L), np.zeros(L))
    NOISE = np.zeros((6, CHUNK))
    DELAY = np.zeros(L, dtype=np.bool_)
    MEAS = np.zeros(L, dtype=np.bool_)
    NOISY = np.zeros(L, dtype=np.bool_)
    ACT = np.zeros(L, dtype=np.bool_)
    any_meas = False
    any_lag = False
    for l in range(L):
        b = b0 + (l if l < nb else 0)
        ACT[l] = l < nb
        qt = derived_constants(p_true[b])
        for k in range(NQ):
            QT[k, l] = qt[k]
        for k in range(CP_SIZE):
            F[(F_CPL + k) * CHUNK + l] = cp[b, k]
        F[F_SCALE * CHUNK + l] = 1.0 / (1.0 + cp[b, CP_SIGMA])
        F[F_RATE * CHUNK + l] = cp[b, CP_ETA] * cp[b, CP_ADAPT]
        cc = 0.0
        for j in range(3):
            cc += cp[b, CP_C + j] * cp[b, CP_C + j] + cp[b, CP_C + 3 + j] * cp[b, CP_C + 3 + j]
        F[F_CC * CHUNK + l] = cc
        BP2[l] = bound_pos[b] * bound_pos[b]
        BTH[l] = bound_th[b]
        for j in range(6):
            X[j, l] = x0[b, j]
            XP[j, l] = x0[b, j]
        for i in range(3):
            for k in range(7):
                F[(F_LAM + 7 * i + k) * CHUNK + l] = Lam[b, i, k]
        for k in range(nacc):
            ACC[k, l] = acc[b, k]
        for k in range(NACC):
            F[(F_ACC + k) * CHUNK + l] = acc[b, k]
        for k in range(NBLK):
            if NACC + k < nacc:
                F[(F_BLK + k) * CHUNK + l] = acc[b, NACC + k]
        for i in range(3):
            PHS[i, l], PHC[i, l] = detmath.sincos(dist[b, 3, i])
            ROS[i, l], ROC[i, l] = detmath.sincos(0.5 * h * dist[b, 2, i])
            DB[i, l] = dist[b, 0, i]
            DA[i, l] = dist[b, 1, i]
            D1[i, l] = dist[b, 0, i] + dist[b, 1, i] * PHS[i, l]
        lag = real[b, RL_LAG]
        ALPHA[l] = 1.0 - detmath.exp(-dt / lag) if lag > 0.0 else 1.0
        LAG[l] = lag > 0.0
        DELAY[l] = real[b, RL_DELAY] > 0.0
        for j in range(6):
            NOISE[j, l] = real[b, RL_NOISE_W + j]
            if NOISE[j, l] > 0.0:
                NOISY[l] = True
        MEAS[l] = NOISY[l] or DELAY[l]
        if ACT[l]:
            any_meas = any_meas or MEAS[l]
            any_lag = any_lag or LAG[l]
    # --- work rows ---------------------------------------------------------------------------------
    SN = np.empty(L)  # sin, cos of the heading of x
    CS = np.empty(L)
    TWC = (
        F[(F_TWC_0) * CHUNK : (F_TWC_0 + 1) * CHUNK],
        F[(F_TWC_1) * CHUNK : (F_TWC_1 + 1) * CHUNK],
        F[(F_TWC_2) * CHUNK : (F_TWC_2 + 1) * CHUNK],
        F[(F_TWC_3) * CHUNK : (F_TWC_3 + 1) * CHUNK],
    )  # commanded wheel torques
    TWA = rows4(L)  # applied (after the lag)
    TAUW = (
        F[(F_TAUW_0) * CHUNK : (F_TAUW_0 + 1) * CHUNK],
        F[(F_TAUW_1) * CHUNK : (F_TAUW_1 + 1) * CHUNK],
        F[(F_TAUW_2) * CHUNK : (F_TAUW_2 + 1) * CHUNK],
    )
    DTAU = (
        F[(F_DTAU_0) * CHUNK : (F_DTAU_0 + 1) * CHUNK],
        F[(F_DTAU_1) * CHUNK : (F_DTAU_1 + 1) * CHUNK],
        F[(F_DTAU_2) * CHUNK : (F_DTAU_2 + 1) * CHUNK],
    )
    S1 = (
        F[(F_S1_0) * CHUNK : (F_S1_0 + 1) * CHUNK],
        F[(F_S1_1) * CHUNK : (F_S1_1 + 1) * CHUNK],
        F[(F_S1_2) * CHUNK : (F_S1_2 + 1) * CHUNK],
    )
    S2 = (
        F[(F_S2_0) * CHUNK : (F_S2_0 + 1) * CHUNK],
        F[(F_S2_1) * CHUNK : (F_S2_1 + 1) * CHUNK],
        F[(F_S2_2) * CHUNK : (F_S2_2 + 1) * CHUNK],
    )
    LH = (
        F[(F_LH_0) * CHUNK : (F_LH_0 + 1) * CHUNK],
        F[(F_LH_1) * CHUNK : (F_LH_1 + 1) * CHUNK],
        F[(F_LH_2) * CHUNK : (F_LH_2 + 1) * CHUNK],
    )
    PP = (
        F[(F_PP_0) * CHUNK : (F_PP_0 + 1) * CHUNK],
        F[(F_PP_1) * CHUNK : (F_PP_1 + 1) * CHUNK],
        F[(F_PP_2) * CHUNK : (F_PP_2 + 1) * CHUNK],
    )
    PSI = (
        F[(F_PSI_0) * CHUNK : (F_PSI_0 + 1) * CHUNK],
        F[(F_PSI_1) * CHUNK : (F_PSI_1 + 1) * CHUNK],
        F[(F_PSI_2) * CHUNK : (F_PSI_2 + 1) * CHUNK],
        F[(F_PSI_3) * CHUNK : (F_PSI_3 + 1) * CHUNK],
        F[(F_PSI_4) * CHUNK : (F_PSI_4 + 1) * CHUNK],
        F[(F_PSI_5) * CHUNK : (F_PSI_5 + 1) * CHUNK],
        F[(F_PSI_6) * CHUNK : (F_PSI_6 + 1) * CHUNK],
    )
    A1 = np.empty((3, CHUNK))  # the plant's accelerations at the four RK4 stages
    A2 = np.empty((3, CHUNK))
    A3 = np.empty((3, CHUNK))
    A4 = np.empty((3, CHUNK))
    XS = np.empty((6, CHUNK))  # a stage's state
    XN = np.empty((6, CHUNK))  # the state after the step
    LO = rows3(L)
    ZETA = (
        F[F_ZETA * CHUNK : (F_ZETA + 1) * CHUNK],
        F[(F_ZETA + 1) * CHUNK : (F_ZETA + 2) * CHUNK],
        F[(F_ZETA + 2) * CHUNK : (F_ZETA + 3) * CHUNK],
        F[(F_ZETA + 3) * CHUNK : (F_ZETA + 4) * CHUNK],
    )
    TAU = (
        F[F_TAU * CHUNK : (F_TAU + 1) * CHUNK],
        F[(F_TAU + 1) * CHUNK : (F_TAU + 2) * CHUNK],
        F[(F_TAU + 2) * CHUNK : (F_TAU + 3) * CHUNK],
    )
    # the rows bound to names once: a row taken from its tuple inside a loop is a reference count
    S1_0, S1_1, S1_2 = S1
    S2_0, S2_1, S2_2 = S2
    PP_0, PP_1, PP_2 = PP
    LH_0, LH_1, LH_2 = LH
    TAUW_0, TAUW_1, TAUW_2 = TAUW
    DTAU_0, DTAU_1, DTAU_2 = DTAU
    PSI_0, PSI_1, PSI_2, PSI_3, PSI_4, PSI_5, PSI_6 = PSI
    TWC_0, TWC_1, TWC_2, TWC_3 = TWC
    TWA_0, TWA_1, TWA_2, TWA_3 = TWA
    TA_0, TA_1, TA_2, TA_3 = TA
    LO_0, LO_1, LO_2 = LO
    n_act = nb
    blk, in_block = NACC, 0
    steps_per_block = ACC[A_BLOCK, 0]
    n = 0
    while n < N and n_act > 0:
        t = n * dt
        wd0, wd1, wd2, wd3, wd4, wd5, wd6, wd7, wd8 = (
            wd[n, 0],
            wd[n, 1],
            wd[n, 2],
            wd[n, 3],
            wd[n, 4],
            wd[n, 5],
            wd[n, 6],
            wd[n, 7],
            wd[n, 8],
        )
        # the stop tests of the single-run kernel; a stopping lane's accumulator and Lambda are read out
        for l in range(nb):
            if ACT[l]:
                e0 = X[0, l] - wd0
                e1 = X[1, l] - wd1
                e2 = X[2, l] - wd2
                st = OK
                if not math.isfinite(X[0, l] + X[1, l] + X[2, l] + X[3, l] + X[4, l] + X[5, l]):
                    st = NONFINITE
                elif e0 * e0 + e1 * e1 > BP2[l] or abs(e2) > BTH[l]:
                    st = ERROR_BOUND
                if st != OK:
                    b = b0 + l
                    status[b] = st
                    stop[b] = n
                    ACT[l] = False
                    n_act -= 1
                    for k in range(nacc):
                        v = ACC[k, l]
                        if k < NACC:
                            v = F[(F_ACC + k) * CHUNK + l]
                        elif blk <= k < blk + NBLK:
                            v = F[(F_BLK + k - blk) * CHUNK + l]
                        acc[b, k] = v
                    for i in range(3):
                        for k in range(7):
                            Lam[b, i, k] = F[(F_LAM + 7 * i + k) * CHUNK + l]
        if n_act == 0:
            break
        for l in range(L):
            SN[l], CS[l] = _sincos(X[2, l])
        if any_meas:  # what the controller reads: the previous state (delay) plus noise
            for l in range(L):
                for j in range(6):
                    if MEAS[l]:
                        F[(F_XM + j) * CHUNK + l] = XP[j, l] if DELAY[l] else X[j, l]
                        if NOISY[l] and ACT[l] and NOISE[j, l] > 0.0:
                            F[(F_XM + j) * CHUNK + l] += NOISE[j, l] * rngs[np.int64(b0 + l)].standard_normal()
                        if DELAY[l]:
                            XP[j, l] = X[j, l]
                    else:
                        F[(F_XM + j) * CHUNK + l] = X[j, l]
            for l in range(L):
                F[F_SNM * CHUNK + l], F[F_CSM * CHUNK + l] = _sincos(F[(F_XM + 2) * CHUNK + l])
        else:  # the controller reads x itself: copied, so that the law's loop reads one set of rows
            for j in range(6):
                copy_row(X[j], F[(F_XM + j) * CHUNK : (F_XM + j + 1) * CHUNK], L)
            copy_row(SN, F[F_SNM * CHUNK : (F_SNM + 1) * CHUNK], L)
            copy_row(CS, F[F_CSM * CHUNK : (F_CSM + 1) * CHUNK], L)
        # --- the control law (controllers.control_sc), lane by lane --------------------------------
        for l in range(L):
            surf = F[(F_CPL + CP_SURF) * CHUNK + l]
            ws_c = F[(F_CPL + CP_WS) * CHUNK + l]
            tmax = F[(F_CPL + CP_TAUMAX) * CHUNK + l]
            scale = F[F_SCALE * CHUNK + l]
            xr0, xr1, xr2, xr3, xr4, xr5 = (
                F[(F_XM + 0) * CHUNK + l],
                F[(F_XM + 1) * CHUNK + l],
                F[(F_XM + 2) * CHUNK + l],
                F[(F_XM + 3) * CHUNK + l],
                F[(F_XM + 4) * CHUNK + l],
                F[(F_XM + 5) * CHUNK + l],
            )
            s = F[F_SNM * CHUNK + l]
            c = F[F_CSM * CHUNK + l]
            a10 = xr0 - wd0
            a11 = xr1 - wd1
            a12 = xr2 - wd2
            a20 = xr3 - wd3
            a21 = xr4 - wd4
            a22 = xr5 - wd5
            if surf == 0.0:
                s20 = a20 + a10
                s21 = a21 + a11
                s22 = a22 + a12
            else:
                s20 = a20 - a10
                s21 = a21 - a11
                s22 = a22 - a12
            F[F_S1_0 * CHUNK + l], F[F_S1_1 * CHUNK + l], F[F_S1_2 * CHUNK + l] = a10, a11, a12
            F[F_S2_0 * CHUNK + l], F[F_S2_1 * CHUNK + l], F[F_S2_2 * CHUNK + l] = s20, s21, s22
            T00 = -c + s
            T01 = -c - s
            T10 = -c - s
            T11 = c - s
            T20 = c - s
            T21 = c + s
            T30 = c + s
            T31 = -c + s
            T2 = -hn
            a = m2ln * (s + c)
            bb = m2ln * (s - c)
            cw0 = m2ln * xr5 * (c - s) * xr5
            cw1 = m2ln * xr5 * (s + c) * xr5
            vf0, vf1, vf2 = (xr3, xr4, xr5) if ws_c == 0.0 else (xr0, xr1, xr2)  # one inline expansion
            fr0, fr1, fr2 = friction_entries(
                T00, T01, T10, T11, T20, T21, T30, T31, T2, vf0, vf1, vf2, irn, f0, f1, f2, f3, eps
            )
            q0 = -cw0 - fr0
            q1 = -cw1 - fr1
            q2 = -fr2
            u2 = (q2 - (a * q0 + bb * q1) * imn) * iscn
            p0 = (q0 - a * u2) * imn
            p1 = (q1 - bb * u2) * imn
            p2 = u2
            F[F_PP_0 * CHUNK + l], F[F_PP_1 * CHUNK + l], F[F_PP_2 * CHUNK + l] = p0, p1, p2
            if ikind == 1:  # fuzzy estimate, fuzzy.basis_values and Eq (32), its loop over the 7 rules unrolled
                bw0, bw1, bw2 = (
                    F[(F_CPL + CP_C) * CHUNK + l],
                    F[(F_CPL + CP_C + 1) * CHUNK + l],
                    F[(F_CPL + CP_C + 2) * CHUNK + l],
                )  # the basis weights c_j
                bw3, bw4, bw5 = (
                    F[(F_CPL + CP_C + 3) * CHUNK + l],
                    F[(F_CPL + CP_C + 4) * CHUNK + l],
                    F[(F_CPL + CP_C + 5) * CHUNK + l],
                )
                mi0, mi1, mi2 = (
                    F[(F_CPL + CP_MINV) * CHUNK + l],
                    F[(F_CPL + CP_MINV + 1) * CHUNK + l],
                    F[(F_CPL + CP_MINV + 2) * CHUNK + l],
                )
                mi3, mi4, mi5 = (
                    F[(F_CPL + CP_MINV + 3) * CHUNK + l],
                    F[(F_CPL + CP_MINV + 4) * CHUNK + l],
                    F[(F_CPL + CP_MINV + 5) * CHUNK + l],
                )
                cc = F[F_CC * CHUNK + l]
                z = 0.0
                z += bw0 * a10 * mi0 + bw3 * s20 * mi3
                z += bw1 * a11 * mi1 + bw4 * s21 * mi4
                z += bw2 * a12 * mi2 + bw5 * s22 * mi5
                amax = -math.inf
                v0 = 2.0 * 3.0 * z - 3.0 * 3.0 * cc
                if v0 > amax:
                    amax = v0
                v1 = 2.0 * 2.0 * z - 2.0 * 2.0 * cc
                if v1 > amax:
                    amax = v1
                v2 = 2.0 * 1.0 * z - 1.0 * 1.0 * cc
                if v2 > amax:
                    amax = v2
                v3 = 2.0 * 0.0 * z - 0.0 * 0.0 * cc
                if v3 > amax:
                    amax = v3
                v4 = 2.0 * -1.0 * z - -1.0 * -1.0 * cc
                if v4 > amax:
                    amax = v4
                v5 = 2.0 * -2.0 * z - -2.0 * -2.0 * cc
                if v5 > amax:
                    amax = v5
                v6 = 2.0 * -3.0 * z - -3.0 * -3.0 * cc
                if v6 > amax:
                    amax = v6
                tot = 0.0
                v0 = _exp(v0 - amax)
                tot += v0
                v1 = _exp(v1 - amax)
                tot += v1
                v2 = _exp(v2 - amax)
                tot += v2
                v3 = _exp(v3 - amax)
                tot += v3
                v4 = _exp(v4 - amax)
                tot += v4
                v5 = _exp(v5 - amax)
                tot += v5
                v6 = _exp(v6 - amax)
                tot += v6
                inv = 1.0 / tot
                v0 *= inv
                v1 *= inv
                v2 *= inv
                v3 *= inv
                v4 *= inv
                v5 *= inv
                v6 *= inv
                (
                    F[F_PSI_0 * CHUNK + l],
                    F[F_PSI_1 * CHUNK + l],
                    F[F_PSI_2 * CHUNK + l],
                    F[F_PSI_3 * CHUNK + l],
                    F[F_PSI_4 * CHUNK + l],
                    F[F_PSI_5 * CHUNK + l],
                    F[F_PSI_6 * CHUNK + l],
                ) = v0, v1, v2, v3, v4, v5, v6
                F[F_LH_0 * CHUNK + l] = dot7(v0, v1, v2, v3, v4, v5, v6, F, F_LAM, l)
                F[F_LH_1 * CHUNK + l] = dot7(v0, v1, v2, v3, v4, v5, v6, F, F_LAM + 7, l)
                F[F_LH_2 * CHUNK + l] = dot7(v0, v1, v2, v3, v4, v5, v6, F, F_LAM + 14, l)
            elif ikind == 5:  # integral action
                (
                    F[F_PSI_0 * CHUNK + l],
                    F[F_PSI_1 * CHUNK + l],
                    F[F_PSI_2 * CHUNK + l],
                    F[F_PSI_3 * CHUNK + l],
                    F[F_PSI_4 * CHUNK + l],
                    F[F_PSI_5 * CHUNK + l],
                    F[F_PSI_6 * CHUNK + l],
                ) = (
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                )
                F[F_LH_0 * CHUNK + l] = F[(F_CPL + CP_KI + 0) * CHUNK + l] * F[(F_V + 0) * CHUNK + l]
                F[F_LH_1 * CHUNK + l] = F[(F_CPL + CP_KI + 1) * CHUNK + l] * F[(F_V + 1) * CHUNK + l]
                F[F_LH_2 * CHUNK + l] = F[(F_CPL + CP_KI + 2) * CHUNK + l] * F[(F_V + 2) * CHUNK + l]
            else:
                (
                    F[F_PSI_0 * CHUNK + l],
                    F[F_PSI_1 * CHUNK + l],
                    F[F_PSI_2 * CHUNK + l],
                    F[F_PSI_3 * CHUNK + l],
                    F[F_PSI_4 * CHUNK + l],
                    F[F_PSI_5 * CHUNK + l],
                    F[F_PSI_6 * CHUNK + l],
                ) = (
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                )
                F[F_LH_0 * CHUNK + l] = 0.0
                F[F_LH_1 * CHUNK + l] = 0.0
                F[F_LH_2 * CHUNK + l] = 0.0
            # control law, Eq (44), per axis
            lq0, lq1 = F[(F_CPL + CP_LQR) * CHUNK + l], F[(F_CPL + CP_LQR + 1) * CHUNK + l]
            g0, g1, g2 = (
                F[(F_CPL + CP_GAMMA) * CHUNK + l],
                F[(F_CPL + CP_GAMMA + 1) * CHUNK + l],
                F[(F_CPL + CP_GAMMA + 2) * CHUNK + l],
            )
            ph0, ph1, ph2 = (
                F[(F_CPL + CP_PHIS) * CHUNK + l],
                F[(F_CPL + CP_PHIS + 1) * CHUNK + l],
                F[(F_CPL + CP_PHIS + 2) * CHUNK + l],
            )
            sk0, sk1, sk2 = (
                F[(F_CPL + CP_K1) * CHUNK + l],
                F[(F_CPL + CP_K1 + 1) * CHUNK + l],
                F[(F_CPL + CP_K1 + 2) * CHUNK + l],
            )
            tw0 = law(
                ikind, a10, a20, s20, F[F_LH_0 * CHUNK + l], p0, wd6, g0, ph0, sk0, F[(F_V + 0) * CHUNK + l], lq0, lq1
            )
            tw1 = law(
                ikind, a11, a21, s21, F[F_LH_1 * CHUNK + l], p1, wd7, g1, ph1, sk1, F[(F_V + 1) * CHUNK + l], lq0, lq1
            )
            tw2 = law(
                ikind, a12, a22, s22, F[F_LH_2 * CHUNK + l], p2, wd8, g2, ph2, sk2, F[(F_V + 2) * CHUNK + l], lq0, lq1
            )
            F[F_TAUW_0 * CHUNK + l], F[F_TAUW_1 * CHUNK + l], F[F_TAUW_2 * CHUNK + l] = tw0, tw1, tw2
            tl0 = tw0 * scale
            tl1 = tw1 * scale
            tl2 = tw2 * scale
            F0 = Mn * tl0 + a * tl2
            F1 = Mn * tl1 + bb * tl2
            F2 = a * tl0 + bb * tl1 + Jn * tl2
            sat = 0.0
            q0 = 0.0
            q1 = 0.0
            q2 = 0.0
            tq = rn * ((T00 * F0 + T01 * F1) * 0.25 + T2 * F2 * i4h2)
            if tq > tmax:
                tq = tmax
                sat = 1.0
            elif tq < -tmax:
                tq = -tmax
                sat = 1.0
            F[F_TWC_0 * CHUNK + l] = tq
            q0 += T00 * tq * irn
            q1 += T01 * tq * irn
            q2 += T2 * tq * irn
            tq = rn * ((T10 * F0 + T11 * F1) * 0.25 + T2 * F2 * i4h2)
            if tq > tmax:
                tq = tmax
                sat = 1.0
            elif tq < -tmax:
                tq = -tmax
                sat = 1.0
            F[F_TWC_1 * CHUNK + l] = tq
            q0 += T10 * tq * irn
            q1 += T11 * tq * irn
            q2 += T2 * tq * irn
            tq = rn * ((T20 * F0 + T21 * F1) * 0.25 + T2 * F2 * i4h2)
            if tq > tmax:
                tq = tmax
                sat = 1.0
            elif tq < -tmax:
                tq = -tmax
                sat = 1.0
            F[F_TWC_2 * CHUNK + l] = tq
            q0 += T20 * tq * irn
            q1 += T21 * tq * irn
            q2 += T2 * tq * irn
            tq = rn * ((T30 * F0 + T31 * F1) * 0.25 + T2 * F2 * i4h2)
            if tq > tmax:
                tq = tmax
                sat = 1.0
            elif tq < -tmax:
                tq = -tmax
                sat = 1.0
            F[F_TWC_3 * CHUNK + l] = tq
            q0 += T30 * tq * irn
            q1 += T31 * tq * irn
            q2 += T2 * tq * irn
            F[F_SAT * CHUNK + l] = sat
            u2 = (q2 - (a * q0 + bb * q1) * imn) * iscn
            F[F_DTAU_0 * CHUNK + l] = (q0 - a * u2) * imn - tl0
            F[F_DTAU_1 * CHUNK + l] = (q1 - bb * u2) * imn - tl1
            F[F_DTAU_2 * CHUNK + l] = u2 - tl2
        # --- the actuator lag ----------------------------------------------------------------------
        if any_lag:
            for l in range(L):
                for i in range(4):
                    if LAG[l]:
                        TA[i][l] += ALPHA[l] * (TWC[i][l] - TA[i][l])
                        TWA[i][l] = TA[i][l]
                    else:
                        TWA[i][l] = TWC[i][l]
        else:
            copy_row(TWC_0, TWA_0, L)
            copy_row(TWC_1, TWA_1, L)
            copy_row(TWC_2, TWA_2, L)
            copy_row(TWC_3, TWA_3, L)
        TW = TWA
        tw_0, tw_1, tw_2, tw_3 = TW
        # --- first RK4 stage at t_n, the realised disturbance, zeta_dot and tau ----------------------
        accel_lanes(QT, X, SN, CS, TW, D1, A1, L, f0, f1, f2, f3, eps, ws_mode)
        for l in range(L):
            F[F_E * CHUNK + l] = X[0, l] - wd0
            F[(F_E + 1) * CHUNK + l] = X[1, l] - wd1
            F[(F_E + 2) * CHUNK + l] = X[2, l] - wd2
        for l in range(L):
            LO_0[l] = A1[0, l] - F[F_PP_0 * CHUNK + l] - F[F_TAUW_0 * CHUNK + l]
            LO_1[l] = A1[1, l] - F[F_PP_1 * CHUNK + l] - F[F_TAUW_1 * CHUNK + l]
            LO_2[l] = A1[2, l] - F[F_PP_2 * CHUNK + l] - F[F_TAUW_2 * CHUNK + l]
        for l in range(L):  # zeta_dot = T(w) w_dot / r with the plant's T at x (Eq 7)
            s = SN[l]
            c = CS[l]
            T2 = -QT[Q_H, l]
            ir = QT[Q_INVR, l]
            x3, x4, x5 = X[3, l], X[4, l], X[5, l]
            F[(F_ZETA + 0) * CHUNK + l] = ((-c + s) * x3 + (-c - s) * x4 + T2 * x5) * ir
            F[(F_ZETA + 1) * CHUNK + l] = ((-c - s) * x3 + (c - s) * x4 + T2 * x5) * ir
            F[(F_ZETA + 2) * CHUNK + l] = ((c - s) * x3 + (c + s) * x4 + T2 * x5) * ir
            F[(F_ZETA + 3) * CHUNK + l] = ((c + s) * x3 + (-c + s) * x4 + T2 * x5) * ir
        for l in range(L):  # tau = T(w)^T tau_wheel / r, the generalised force applied
            s = SN[l]
            c = CS[l]
            T2 = -QT[Q_H, l]
            ir = QT[Q_INVR, l]
            t0 = 0.0
            t1 = 0.0
            t2 = 0.0
            ti = tw_0[l] * ir
            t0 += (-c + s) * ti
            t1 += (-c - s) * ti
            t2 += T2 * ti
            ti = tw_1[l] * ir
            t0 += (-c - s) * ti
            t1 += (c - s) * ti
            t2 += T2 * ti
            ti = tw_2[l] * ir
            t0 += (c - s) * ti
            t1 += (c + s) * ti
            t2 += T2 * ti
            ti = tw_3[l] * ir
            t0 += (c + s) * ti
            t1 += (-c + s) * ti
            t2 += T2 * ti
            F[F_TAU * CHUNK + l], F[(F_TAU + 1) * CHUNK + l], F[(F_TAU + 2) * CHUNK + l] = t0, t1, t2
        # --- the metric accumulator (metrics.accumulate_step), lane by lane -------------------------------
        fn = float(n)
        for l in range(L):  # every entry's operations in accumulate_step's order; its branches as selects
            hasprev = F[(F_ACC + A_HASPREV) * CHUNK + l] > 0.0
            ej = F[(F_E + 0) * CHUNK + l]
            ae = abs(ej)
            F[(F_ACC + A_E2 + 0) * CHUNK + l] += ej * ej
            F[(F_ACC + A_EABS + 0) * CHUNK + l] += ae
            m = F[(F_ACC + A_EMAX + 0) * CHUNK + l]
            F[(F_ACC + A_EMAX + 0) * CHUNK + l] = ae if ae > m else m
            m = F[(F_BLK + 0) * CHUNK + l]
            up = ae > m
            F[(F_BLK + 0) * CHUNK + l] = ae if up else m
            m = F[(F_BLK + 4 + 0) * CHUNK + l]
            F[(F_BLK + 4 + 0) * CHUNK + l] = fn if up else m
            tj = F[(F_TAU + 0) * CHUNK + l]
            at = abs(tj)
            F[(F_ACC + A_T2 + 0) * CHUNK + l] += tj * tj
            m = F[(F_ACC + A_TMAX + 0) * CHUNK + l]
            F[(F_ACC + A_TMAX + 0) * CHUNK + l] = at if at > m else m
            tv = F[(F_ACC + A_TV + 0) * CHUNK + l]
            F[(F_ACC + A_TV + 0) * CHUNK + l] = tv + abs(tj - F[(F_ACC + A_TPREV + 0) * CHUNK + l]) if hasprev else tv
            F[(F_ACC + A_TPREV + 0) * CHUNK + l] = tj
            ej = F[(F_E + 1) * CHUNK + l]
            ae = abs(ej)
            F[(F_ACC + A_E2 + 1) * CHUNK + l] += ej * ej
            F[(F_ACC + A_EABS + 1) * CHUNK + l] += ae
            m = F[(F_ACC + A_EMAX + 1) * CHUNK + l]
            F[(F_ACC + A_EMAX + 1) * CHUNK + l] = ae if ae > m else m
            m = F[(F_BLK + 1) * CHUNK + l]
            up = ae > m
            F[(F_BLK + 1) * CHUNK + l] = ae if up else m
            m = F[(F_BLK + 4 + 1) * CHUNK + l]
            F[(F_BLK + 4 + 1) * CHUNK + l] = fn if up else m
            tj = F[(F_TAU + 1) * CHUNK + l]
            at = abs(tj)
            F[(F_ACC + A_T2 + 1) * CHUNK + l] += tj * tj
            m = F[(F_ACC + A_TMAX + 1) * CHUNK + l]
            F[(F_ACC + A_TMAX + 1) * CHUNK + l] = at if at > m else m
            tv = F[(F_ACC + A_TV + 1) * CHUNK + l]
            F[(F_ACC + A_TV + 1) * CHUNK + l] = tv + abs(tj - F[(F_ACC + A_TPREV + 1) * CHUNK + l]) if hasprev else tv
            F[(F_ACC + A_TPREV + 1) * CHUNK + l] = tj
            ej = F[(F_E + 2) * CHUNK + l]
            ae = abs(ej)
            F[(F_ACC + A_E2 + 2) * CHUNK + l] += ej * ej
            F[(F_ACC + A_EABS + 2) * CHUNK + l] += ae
            m = F[(F_ACC + A_EMAX + 2) * CHUNK + l]
            F[(F_ACC + A_EMAX + 2) * CHUNK + l] = ae if ae > m else m
            m = F[(F_BLK + 2) * CHUNK + l]
            up = ae > m
            F[(F_BLK + 2) * CHUNK + l] = ae if up else m
            m = F[(F_BLK + 4 + 2) * CHUNK + l]
            F[(F_BLK + 4 + 2) * CHUNK + l] = fn if up else m
            tj = F[(F_TAU + 2) * CHUNK + l]
            at = abs(tj)
            F[(F_ACC + A_T2 + 2) * CHUNK + l] += tj * tj
            m = F[(F_ACC + A_TMAX + 2) * CHUNK + l]
            F[(F_ACC + A_TMAX + 2) * CHUNK + l] = at if at > m else m
            tv = F[(F_ACC + A_TV + 2) * CHUNK + l]
            F[(F_ACC + A_TV + 2) * CHUNK + l] = tv + abs(tj - F[(F_ACC + A_TPREV + 2) * CHUNK + l]) if hasprev else tv
            F[(F_ACC + A_TPREV + 2) * CHUNK + l] = tj
            F[(F_ACC + A_HASPREV) * CHUNK + l] = 1.0
            e0 = F[F_E * CHUNK + l]
            e1 = F[(F_E + 1) * CHUNK + l]
            p2 = e0 * e0 + e1 * e1
            F[(F_ACC + A_POS2) * CHUNK + l] += p2
            pe = math.sqrt(p2)
            m = F[(F_ACC + A_POSMAX) * CHUNK + l]
            F[(F_ACC + A_POSMAX) * CHUNK + l] = pe if pe > m else m
            m = F[(F_BLK + 3) * CHUNK + l]
            up = pe > m
            F[(F_BLK + 3) * CHUNK + l] = pe if up else m
            m = F[(F_BLK + 7) * CHUNK + l]
            F[(F_BLK + 7) * CHUNK + l] = fn if up else m
            w2 = F[(F_ACC + A_W2) * CHUNK + l]
            wmax = F[(F_ACC + A_WMAX) * CHUNK + l]
            work = F[(F_ACC + A_WORK) * CHUNK + l]
            twi = tw_0[l]
            w2 += twi * twi
            aw = abs(twi)
            wmax = aw if aw > wmax else wmax
            work += abs(twi * F[F_ZETA * CHUNK + l])
            twi = tw_1[l]
            w2 += twi * twi
            aw = abs(twi)
            wmax = aw if aw > wmax else wmax
            work += abs(twi * F[(F_ZETA + 1) * CHUNK + l])
            twi = tw_2[l]
            w2 += twi * twi
            aw = abs(twi)
            wmax = aw if aw > wmax else wmax
            work += abs(twi * F[(F_ZETA + 2) * CHUNK + l])
            twi = tw_3[l]
            w2 += twi * twi
            aw = abs(twi)
            wmax = aw if aw > wmax else wmax
            work += abs(twi * F[(F_ZETA + 3) * CHUNK + l])
            F[(F_ACC + A_W2) * CHUNK + l] = w2
            F[(F_ACC + A_WMAX) * CHUNK + l] = wmax
            F[(F_ACC + A_WORK) * CHUNK + l] = work
            F[(F_ACC + A_SAT) * CHUNK + l] += F[F_SAT * CHUNK + l]
            F[(F_ACC + A_N) * CHUNK + l] += 1.0
        in_block += 1  # metrics.next_block
        if in_block == steps_per_block:  # the block's entries to ACC, the next block's from it
            for k in range(NBLK):
                for l in range(L):
                    ACC[blk + k, l] = F[(F_BLK + k) * CHUNK + l]
            blk, in_block = blk + NBLK, 0
            if blk < nacc:
                for k in range(NBLK):
                    for l in range(L):
                        F[(F_BLK + k) * CHUNK + l] = ACC[blk + k, l]
        if record and n % every == 0:
            r = n // every
            for l in range(nb):
                if ACT[l]:
                    row = rec[b0 + l, r]
                    row[R_T] = t
                    for j in range(3):
                        row[R_W + j] = X[j, l]
                        row[R_WDOT + j] = X[3 + j, l]
                        row[R_WD + j] = wd[n, j]
                        row[R_WDDOT + j] = wd[n, 3 + j]
                        row[R_TAU + j] = TAU[j][l]
                        row[R_TAUW + j] = TAUW[j][l]
                        row[R_DTAU + j] = DTAU[j][l]
                        row[R_S1 + j] = S1[j][l]
                        row[R_S2 + j] = S2[j][l]
                        row[R_LHAT + j] = LH[j][l]
                        row[R_LO + j] = LO[j][l]
                    for i in range(4):
                        row[R_TW + i] = TW[i][l]
                        row[R_ZETA + i] = ZETA[i][l]
                    for k in range(7):
                        row[R_PSI + k] = PSI[k][l]
                    for k in range(21):
                        row[R_LAM + k] = F[(F_LAM + k) * CHUNK + l]
                    row[R_SAT] = F[F_SAT * CHUNK + l]
                    for j in range(3):
                        row[R_V + j] = F[(F_V + j) * CHUNK + l]
        # --- the update laws at the control rate ------------------------------------------------------
        if ikind == 1:
            for l in range(L):
                rate = F[F_RATE * CHUNK + l]
                proj = F[(F_CPL + CP_PROJ) * CHUNK + l]
                upd = not (F[(F_CPL + CP_FREEZE) * CHUNK + l] > 0.0 and F[F_SAT * CHUNK + l] > 0.0)
                clip = upd and proj > 0.0
                p0, p1, p2 = F[F_PSI_0 * CHUNK + l], F[F_PSI_1 * CHUNK + l], F[F_PSI_2 * CHUNK + l]
                p3, p4, p5 = F[F_PSI_3 * CHUNK + l], F[F_PSI_4 * CHUNK + l], F[F_PSI_5 * CHUNK + l]
                p6 = F[F_PSI_6 * CHUNK + l]
                update7(F, F_LAM, l, dt * rate * F[F_S2_0 * CHUNK + l], p0, p1, p2, p3, p4, p5, p6, upd, clip, proj)
                update7(F, F_LAM + 7, l, dt * rate * F[F_S2_1 * CHUNK + l], p0, p1, p2, p3, p4, p5, p6, upd, clip, proj)
                update7(
                    F, F_LAM + 14, l, dt * rate * F[F_S2_2 * CHUNK + l], p0, p1, p2, p3, p4, p5, p6, upd, clip, proj
                )
        elif ikind == 3:
            for l in range(L):
                s2 = F[F_S2_0 * CHUNK + l]
                F[(F_V + 0) * CHUNK + l] -= dt * F[(F_CPL + CP_K2 + 0) * CHUNK + l] * ((s2 > 0.0) - (s2 < 0.0))
                s2 = F[F_S2_1 * CHUNK + l]
                F[(F_V + 1) * CHUNK + l] -= dt * F[(F_CPL + CP_K2 + 1) * CHUNK + l] * ((s2 > 0.0) - (s2 < 0.0))
                s2 = F[F_S2_2 * CHUNK + l]
                F[(F_V + 2) * CHUNK + l] -= dt * F[(F_CPL + CP_K2 + 2) * CHUNK + l] * ((s2 > 0.0) - (s2 < 0.0))
        elif ikind == 5:
            for l in range(L):
                F[(F_V + 0) * CHUNK + l] += dt * F[F_S2_0 * CHUNK + l]
                F[(F_V + 1) * CHUNK + l] += dt * F[F_S2_1 * CHUNK + l]
                F[(F_V + 2) * CHUNK + l] += dt * F[F_S2_2 * CHUNK + l]
        # --- the plant: `substeps` RK4 steps with the wheel torques held ------------------------------
        for sub in range(substeps):
            # the four stages in one loop, so that numba inlines the stage's sin/cos and accel_lanes
            # once, not four times (its compile time grows faster than the function's length); stage
            # m + 1's state xs = x + c h k_m, with k_m = [velocities of its state, A_m]: kernel.run_one's
            # XS, recomputed from x and the accelerations (the same operations in the same order)
            for m in range(4):
                if m == 1:
                    for i in range(3):  # the disturbance phases by two half steps (_kernel._advance_phase)
                        rotate(PHS[i], PHC[i], ROS[i], ROC[i], DB[i], DA[i], DM[i], D1[i], L)
                if m == 0 and sub == 0:
                    continue  # A1 at t_n: the first stage above
                if m > 0:
                    ch = h if m == 3 else 0.5 * h  # c h: h/2, h/2, h
                    AP = A1 if m == 1 else (A2 if m == 2 else A3)  # A_m of the stage before
                    if m == 1:  # k1 = [X[3:], A1]
                        for l in range(L):
                            XS[0, l] = X[0, l] + ch * X[3, l]
                            XS[1, l] = X[1, l] + ch * X[4, l]
                            XS[2, l] = X[2, l] + ch * X[5, l]
                    else:  # k2 = [X[3:] + h/2 A1, A2], k3 = [X[3:] + h/2 A2, A3]
                        AQ = A1 if m == 2 else A2
                        for l in range(L):
                            XS[0, l] = X[0, l] + ch * (X[3, l] + 0.5 * h * AQ[0, l])
                            XS[1, l] = X[1, l] + ch * (X[4, l] + 0.5 * h * AQ[1, l])
                            XS[2, l] = X[2, l] + ch * (X[5, l] + 0.5 * h * AQ[2, l])
                    for l in range(L):
                        XS[3, l] = X[3, l] + ch * AP[0, l]
                        XS[4, l] = X[4, l] + ch * AP[1, l]
                        XS[5, l] = X[5, l] + ch * AP[2, l]
                XA = X if m == 0 else XS
                for l in range(L):
                    SN[l], CS[l] = _sincos(XA[2, l])
                accel_lanes(
                    QT,
                    XA,
                    SN,
                    CS,
                    TW,
                    DM if m == 1 or m == 2 else D1,
                    A1 if m == 0 else (A2 if m == 1 else (A3 if m == 2 else A4)),
                    L,
                    f0,
                    f1,
                    f2,
                    f3,
                    eps,
                    ws_mode,
                )
            # x += h/6 (k1 + 2 k2 + 2 k3 + k4); k4 = [X[3:] + h A3, A4]
            for l in range(L):
                XN[0, l] = X[0, l] + h / 6.0 * (
                    X[3, l] + 2.0 * (X[3, l] + 0.5 * h * A1[0, l]) + 2.0 * (X[3, l] + 0.5 * h * A2[0, l]) + XS[3, l]
                )
                XN[1, l] = X[1, l] + h / 6.0 * (
                    X[4, l] + 2.0 * (X[4, l] + 0.5 * h * A1[1, l]) + 2.0 * (X[4, l] + 0.5 * h * A2[1, l]) + XS[4, l]
                )
                XN[2, l] = X[2, l] + h / 6.0 * (
                    X[5, l] + 2.0 * (X[5, l] + 0.5 * h * A1[2, l]) + 2.0 * (X[5, l] + 0.5 * h * A2[2, l]) + XS[5, l]
                )
            for l in range(L):
                XN[3, l] = X[3, l] + h / 6.0 * (A1[0, l] + 2.0 * A2[0, l] + 2.0 * A3[0, l] + A4[0, l])
                XN[4, l] = X[4, l] + h / 6.0 * (A1[1, l] + 2.0 * A2[1, l] + 2.0 * A3[1, l] + A4[1, l])
                XN[5, l] = X[5, l] + h / 6.0 * (A1[2, l] + 2.0 * A2[2, l] + 2.0 * A3[2, l] + A4[2, l])
            for j in range(6):
                copy_row(XN[j], X[j], L)
        n += 1
    # the lanes that ran to the end (or to n = N with every other lane stopped)
    for l in range(nb):
        if ACT[l]:
            b = b0 + l
            status[b] = OK
            stop[b] = N
            for k in range(nacc):
                v = ACC[k, l]
                if k < NACC:
                    v = F[(F_ACC + k) * CHUNK + l]
                elif blk <= k < blk + NBLK:
                    v = F[(F_BLK + k - blk) * CHUNK + l]
                acc[b, k] = v
            for i in range(3):
                for k in range(7):
                    Lam[b, i, k] = F[(F_LAM + 7 * i + k) * CHUNK + l]
