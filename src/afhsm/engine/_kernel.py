"""Compiled closed-loop simulator: fixed control rate, zero-order hold, RK4 plant.

At every control instant ``t_n = n dt`` the controller (:func:`afhsm.physics.controllers.control_law`) reads
the true state and the reference, the wheel torques are held for ``dt``, and the
plant of Eq (1) is advanced by ``substeps`` classical RK4 steps.  The first RK4
stage is the plant acceleration at ``t_n``, from which the realised total
disturbance ``lambda_o = w_ddot - p_nom - tau_w`` (Eq 30) is recorded for free.

After the controller, the controller states are advanced at the control rate
(explicit Euler, the wheel torques already computed): Lambda of AFHSM by its
update law -- optionally skipped at saturated instants (``freeze_on_saturation``)
and projected onto the box ``[-projection, projection]`` -- and the
super-twisting integrator ``v_dot = -k2 sign(S2)`` of "sta" or the integral
``v_dot = S2`` of "sm_int" (kept in the controller output vector at CO_V,
recorded as ``sta_v``).

Everything a run needs is in flat float64 arrays so one robot or a batch of
robots (``prange`` over robots) runs the same code.

The controller (:func:`afhsm.physics.controllers.control_law`, inlined here) reads all of
its settings from the parameter vector ``cp``, including the membership input
scales ``cp[CP_MINV:CP_MINV + 6]`` of ``control.membership_scaling``.  numba's
on-disk cache of this module is invalidated only by changes to this file, not
to the inlined functions of controllers.py / fuzzy.py / model.py.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import detmath
from ..numerics._numba_cache import CACHE
from ..numerics.borrow import borrow, keep_alive
from ..physics.controllers import (
    CO_DTAU,
    CO_LHAT,
    CO_P,
    CO_PSI,
    CO_S1,
    CO_S2,
    CO_SAT,
    CO_SIZE,
    CO_TAU_W,
    CO_TAU_WHEEL,
    CO_V,
    CP_ADAPT,
    CP_ETA,
    CP_FREEZE,
    CP_K2,
    CP_KIND,
    CP_PROJ,
    control_sc,
)
from ..physics.metrics import NACC, accumulate_step, next_block
from ..physics.model import Q_INVR, derived_constants, plant_accel_sc

# Recorded columns: name -> (first column, width).
REC_LAYOUT = {}
_c = 0
for _name, _w in (
    ("t", 1),
    ("w", 3),
    ("w_dot", 3),
    ("w_d", 3),
    ("w_d_dot", 3),
    ("tau", 3),
    ("tau_wheel", 4),
    ("zeta_dot", 4),
    ("tau_w", 3),
    ("delta_tau", 3),
    ("S1", 3),
    ("S2", 3),
    ("lambda_hat", 3),
    ("lambda_o", 3),
    ("psi", 7),
    ("Lambda", 21),
    ("saturated", 1),
    ("sta_v", 3),
):
    REC_LAYOUT[_name] = (_c, _w)
    _c += _w
NREC = _c
(
    R_T,
    R_W,
    R_WDOT,
    R_WD,
    R_WDDOT,
    R_TAU,
    R_TW,
    R_ZETA,
    R_TAUW,
    R_DTAU,
    R_S1,
    R_S2,
    R_LHAT,
    R_LO,
    R_PSI,
    R_LAM,
    R_SAT,
    R_V,
) = (REC_LAYOUT[k][0] for k in REC_LAYOUT)

#: status codes of a run
OK, NONFINITE, ERROR_BOUND = 0, 1, 2

# Realism options (config ``realism``), all off = the paper's ideal loop:
# [lag T (s), noise std of w (3), noise std of w_dot (3), delay steps (0/1), noise seed]
RL_LAG, RL_NOISE_W, RL_NOISE_WDOT, RL_DELAY, RL_SEED = 0, 1, 4, 7, 8
RL_SIZE = 9


def realism_array(realism: dict | None) -> np.ndarray:
    """Kernel vector (RL_SIZE,) of the ``realism`` config section (None: all off)."""
    r = np.zeros(RL_SIZE)
    if realism:
        r[RL_LAG] = float(realism.get("actuator_lag_s", 0.0))
        r[RL_NOISE_W : RL_NOISE_W + 3] = realism.get("noise_w_std", (0.0, 0.0, 0.0))
        r[RL_NOISE_WDOT : RL_NOISE_WDOT + 3] = realism.get("noise_w_dot_std", (0.0, 0.0, 0.0))
        r[RL_DELAY] = float(realism.get("delay_steps", 0))
        r[RL_SEED] = float(realism.get("seed", 0))
    bad = [i for i in range(RL_SIZE) if not (math.isfinite(r[i]) and r[i] >= 0)]
    if bad or r[RL_DELAY] not in (0.0, 1.0) or r[RL_SEED] >= 2**32:
        raise ValueError(
            f"realism={realism!r}: lag, noise std and seed must be finite >= 0 (seed < 2**32), delay_steps 0 or 1"
        )
    return r


def noise_generator(seed) -> np.random.Generator:
    """The measurement-noise generator of a run: PCG64 seeded through ``SeedSequence(seed)``
    (``numpy.random.default_rng(seed)``).  A fresh one per run, so a run is reproducible
    from its seed alone.  numba draws from it in compiled code with NumPy's ziggurat; the
    legacy ``np.random.standard_normal`` of MT19937 and the polar method was used before
    (their costs: docs/performance.md, "Other measurements").  The stream differs from the
    legacy one; both are white N(0, 1)."""
    return np.random.default_rng(int(seed))


@njit(cache=CACHE, inline="always")
def _actuator_lag(ta, cmd, alpha):
    """First-order lag T ta_dot = cmd - ta over one period with cmd held (exact):
    ta <- ta + alpha (cmd - ta), alpha = 1 - exp(-dt / T); a unit step gives 1 - exp(-(n+1) dt / T)."""
    for i in range(ta.shape[0]):
        ta[i] += alpha * (cmd[i] - ta[i])
        cmd[i] = ta[i]


@njit(cache=CACHE, inline="always")
def _deriv(q, x, tau_wheel, delta, f, eps, ws_mode, T, acc, dx):
    """dx/dt of the state x = [w, w_dot] (Eqs 13-14) with delta already evaluated."""
    s, c = detmath.sincos(x[2])
    _deriv_sc(q, x, tau_wheel, delta, f, eps, ws_mode, T, acc, dx, s, c)


@njit(cache=CACHE, inline="always")
def _deriv_sc(q, x, tau_wheel, delta, f, eps, ws_mode, T, acc, dx, s, c):
    """:func:`_deriv` with ``s, c`` = sin, cos of x[2] given."""
    plant_accel_sc(q, x, tau_wheel, delta, f, eps, ws_mode, T, acc, s, c)
    for j in range(3):
        dx[j] = x[3 + j]
        dx[3 + j] = acc[j]


@njit(cache=CACHE, inline="always")
def _advance_phase(ph_s, ph_c, rot_s, rot_c, dist, out):
    """Rotate the disturbance phases by half a step and write delta into out[3]."""
    for i in range(3):
        s = ph_s[i] * rot_c[i] + ph_c[i] * rot_s[i]
        ph_c[i] = ph_c[i] * rot_c[i] - ph_s[i] * rot_s[i]
        ph_s[i] = s
        out[i] = dist[0, i] + dist[1, i] * s


@njit(cache=CACHE)
def run_one(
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
    real,
    rng,
):
    """Simulate one robot for wd.shape[0] control steps.

    Returns ``(status, step)``: status OK, NONFINITE or ERROR_BOUND and the step
    at which the run stopped (N when it finished).  ``rec`` has shape
    (ceil(N/every), NREC) or (0, NREC) for metrics only; ``acc`` is the
    metric accumulator (:func:`afhsm.physics.metrics.new_acc` for N steps); ``Lam`` (3, 7) holds the adaptive parameters in and out;
    ``real`` (RL_SIZE,) the realism options (:func:`realism_array`): the controller
    reads the state of the previous instant (delay) plus Gaussian noise, and the
    wheel torques pass a first-order lag (:func:`_actuator_lag`).  All zero: the
    ideal loop, bit-identical to the kernel without these options.  ``rng`` is a
    :class:`numpy.random.Generator` (:func:`noise_generator`): the noise of step n,
    axis j (only the axes with std > 0, in order j = 0..5) is its next
    ``standard_normal()`` times the std, so the noise a run reads is
    ``noise_generator(seed).standard_normal(...)`` in NumPy, draw for draw.

    Every array is used through a borrowed view (:func:`borrow`): the inlined
    helpers re-bind their array arguments several times per step, and numba's
    atomic reference counting of those bindings was half the kernel's time.  The
    arithmetic is untouched (results bit-identical); the work arrays' owners are
    kept alive to the single exit (:func:`keep_alive`).

    One function of ~270 lines, over the project's 120-line limit: the step loop's state (the borrowed work
    arrays, the disturbance phases, the controller outputs, the RK4 stages) is bound once, and its
    parts are already ``inline="always"`` helpers (:func:`_deriv_sc`, :func:`_advance_phase`, the
    control law); a further split would pass those arrays to more helpers, re-binding them at every
    call, the reference counting the borrowed views removed.  Not split (the lane kernel's trial: docs/performance.md).
    """
    cp = borrow(cp)
    p_nom = borrow(p_nom)
    p_true = borrow(p_true)
    f = borrow(f)
    dist = borrow(dist)
    wd = borrow(wd)
    rec = borrow(rec)
    acc = borrow(acc)
    Lam = borrow(Lam)
    real = borrow(real)
    N = wd.shape[0]
    x_own = x0.copy()
    x = borrow(x_own)
    qn_own = derived_constants(p_nom)
    qn = borrow(qn_own)
    qt_own = derived_constants(p_true)
    qt = borrow(qt_own)
    T_own = np.empty((4, 3))
    T = borrow(T_own)
    d0_own = np.empty(3)  # delta(t_s), delta(t_s + h/2), delta(t_s + h)
    d0 = borrow(d0_own)
    dm_own = np.empty(3)
    dm = borrow(dm_own)
    d1_own = np.empty(3)
    d1 = borrow(d1_own)
    acc3_own = np.empty(3)
    acc3 = borrow(acc3_own)
    co_own = np.empty(CO_SIZE)
    co = borrow(co_own)
    for j in range(3):
        co[CO_V + j] = 0.0  # super-twisting integrator v(0) = 0 (sm_int: int S2 dt from 0)
    k1_own = np.empty(6)
    k1 = borrow(k1_own)
    k2_own = np.empty(6)
    k2 = borrow(k2_own)
    k3_own = np.empty(6)
    k3 = borrow(k3_own)
    k4_own = np.empty(6)
    k4 = borrow(k4_own)
    xs_own = np.empty(6)
    xs = borrow(xs_own)
    e_own = np.empty(3)
    e = borrow(e_own)
    tau_own = np.empty(3)
    tau = borrow(tau_own)
    zeta_own = np.empty(4)
    zeta = borrow(zeta_own)
    lam_o_own = np.empty(3)
    lam_o = borrow(lam_o_own)
    tw_own = np.empty(4)
    tw = borrow(tw_own)
    ir_true = qt[Q_INVR]
    h = dt / substeps
    # delta_i(t) = bias_i + amp_i sin(omega_i t + phase_i), Eq (10), advanced by
    # rotating (sin, cos) of the phase by omega_i h/2 per half step (no sin()
    # calls on the hot path; drift ~1e-16 per rotation)
    ph_s_own = np.empty(3)
    ph_s = borrow(ph_s_own)
    ph_c_own = np.empty(3)
    ph_c = borrow(ph_c_own)
    rot_s_own = np.empty(3)
    rot_s = borrow(rot_s_own)
    rot_c_own = np.empty(3)
    rot_c = borrow(rot_c_own)
    for i in range(3):
        ph_s[i], ph_c[i] = detmath.sincos(dist[3, i])
        rot_s[i], rot_c[i] = detmath.sincos(0.5 * h * dist[2, i])
        d1[i] = dist[0, i] + dist[1, i] * ph_s[i]
    kind = int(cp[CP_KIND])
    rate = cp[CP_ETA] * cp[CP_ADAPT]
    proj = cp[CP_PROJ]
    freeze = cp[CP_FREEZE] > 0.0
    record = rec.shape[0] > 0
    bound_pos2 = bound_pos * bound_pos
    lag = real[RL_LAG]
    alpha = 1.0 - detmath.exp(-dt / lag) if lag > 0.0 else 1.0
    delay = real[RL_DELAY] > 0.0
    noisy = False
    for j in range(6):
        if real[RL_NOISE_W + j] > 0.0:
            noisy = True
    measured = noisy or delay
    xm_own = np.empty(6)
    xm = borrow(xm_own)
    xprev_own = x0.copy()
    xprev = borrow(xprev_own)
    ta_own = np.zeros(4)
    ta = borrow(ta_own)  # actuator output, at rest
    status, stop = OK, N
    blk, in_block = NACC, 0  # the metric block of step n and the steps already in it
    for n in range(N):
        t = n * dt
        wdn = wd[n]
        if not math.isfinite(x[0] + x[1] + x[2] + x[3] + x[4] + x[5]):  # NaN or inf anywhere
            status, stop = NONFINITE, n
            break
        for j in range(3):
            e[j] = x[j] - wdn[j]
        if e[0] * e[0] + e[1] * e[1] > bound_pos2 or abs(e[2]) > bound_th:
            status, stop = ERROR_BOUND, n
            break
        # the heading's sine and cosine at x: the control law's (unless it reads a measured
        # state) and the first RK4 stage's, computed once
        sn, cs = detmath.sincos(x[2])
        xr, sr, cr = x, sn, cs  # what the controller reads, and the sine and cosine of its heading
        if measured:  # (realism) the measured state, control_law's sincos of it
            for j in range(6):
                xm[j] = xprev[j] if delay else x[j]
                if noisy and real[RL_NOISE_W + j] > 0.0:
                    xm[j] += real[RL_NOISE_W + j] * rng.standard_normal()
                if delay:
                    xprev[j] = x[j]
            xr = xm
            sr, cr = detmath.sincos(xm[2])
        # one call of the law, so that numba inlines it once (control_law is control_sc after that sincos)
        control_sc(cp, qn, f, eps, xr, wdn, Lam, T, co, sr, cr)
        for i in range(4):
            tw[i] = co[CO_TAU_WHEEL + i]
        if lag > 0.0:
            _actuator_lag(ta, tw, alpha)
        # first RK4 stage = plant acceleration at t_n; T now holds the plant's T(w)
        for j in range(3):
            d0[j] = d1[j]  # delta(t_n), computed at the end of the last step
        _deriv_sc(qt, x, tw, d0, f, eps, ws_mode, T, acc3, k1, sn, cs)
        for j in range(3):
            lam_o[j] = k1[3 + j] - co[CO_P + j] - co[CO_TAU_W + j]
            tau[j] = 0.0
        for i in range(4):
            zeta[i] = (T[i, 0] * x[3] + T[i, 1] * x[4] + T[i, 2] * x[5]) * ir_true
            ti = tw[i] * ir_true
            for j in range(3):
                tau[j] += T[i, j] * ti
        accumulate_step(acc, e, tau, tw, zeta, co[CO_SAT], n, blk)
        blk, in_block = next_block(acc, blk, in_block)
        if record and n % every == 0:
            row = rec[n // every]
            row[R_T] = t
            for j in range(3):
                row[R_W + j] = x[j]
                row[R_WDOT + j] = x[3 + j]
                row[R_WD + j] = wdn[j]
                row[R_WDDOT + j] = wdn[3 + j]
                row[R_TAU + j] = tau[j]
                row[R_TAUW + j] = co[CO_TAU_W + j]
                row[R_DTAU + j] = co[CO_DTAU + j]
                row[R_S1 + j] = co[CO_S1 + j]
                row[R_S2 + j] = co[CO_S2 + j]
                row[R_LHAT + j] = co[CO_LHAT + j]
                row[R_LO + j] = lam_o[j]
            for i in range(4):
                row[R_TW + i] = tw[i]
                row[R_ZETA + i] = zeta[i]
            for l in range(7):
                row[R_PSI + l] = co[CO_PSI + l]
            for i in range(3):
                for l in range(7):
                    row[R_LAM + 7 * i + l] = Lam[i, l]
            row[R_SAT] = co[CO_SAT]
            for j in range(3):
                row[R_V + j] = co[CO_V + j]
        # adaptive update law, integrated at the control rate (AFHSM only);
        # conditional integration: no update while a wheel torque is clipped
        if kind == 1 and not (freeze and co[CO_SAT] > 0.0):
            for i in range(3):
                g = dt * rate * co[CO_S2 + i]
                for l in range(7):
                    Lam[i, l] += g * co[CO_PSI + l]
            if proj > 0.0:  # projection onto phi_Lambda = [-proj, proj]^21
                for i in range(3):
                    for l in range(7):
                        if Lam[i, l] > proj:
                            Lam[i, l] = proj
                        elif Lam[i, l] < -proj:
                            Lam[i, l] = -proj
        elif kind == 3:
            # super-twisting integrator v_dot = -k2 sign(S2), at the control rate
            for j in range(3):
                s2 = co[CO_S2 + j]
                co[CO_V + j] -= dt * cp[CP_K2 + j] * ((s2 > 0.0) - (s2 < 0.0))
        elif kind == 5:
            # integral of S2 of "sm_int", forward Euler at the control rate as the update law
            for j in range(3):
                co[CO_V + j] += dt * co[CO_S2 + j]
        # plant: `substeps` RK4 steps with the wheel torques held (ZOH)
        for s in range(substeps):
            # the four stages in one loop over the stage m, so that numba inlines _deriv once (not four
            # times): stage m + 1 at xs = x + c h k_m (c = 1/2, 1/2, 1), the same operations in the same order
            for m in range(4):
                if m == 0:
                    if s == 0:
                        continue  # k1 at t_n: above
                    for j in range(3):
                        d0[j] = d1[j]
                if m == 1:
                    _advance_phase(ph_s, ph_c, rot_s, rot_c, dist, dm)
                    _advance_phase(ph_s, ph_c, rot_s, rot_c, dist, d1)
                xa = x
                if m > 0:
                    ch = h if m == 3 else 0.5 * h
                    kp = k1 if m == 1 else (k2 if m == 2 else k3)
                    for j in range(6):
                        xs[j] = x[j] + ch * kp[j]
                    xa = xs
                _deriv(
                    qt,
                    xa,
                    tw,
                    d0 if m == 0 else (d1 if m == 3 else dm),
                    f,
                    eps,
                    ws_mode,
                    T,
                    acc3,
                    k1 if m == 0 else (k2 if m == 1 else (k3 if m == 2 else k4)),
                )
            for j in range(6):
                x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    keep_alive(
        x_own,
        T_own,
        d0_own,
        dm_own,
        d1_own,
        acc3_own,
        co_own,
        k1_own,
        k2_own,
        k3_own,
        k4_own,
        xs_own,
        e_own,
        tau_own,
        zeta_own,
        lam_o_own,
        tw_own,
        ph_s_own,
        ph_c_own,
        rot_s_own,
        rot_c_own,
        xm_own,
        xprev_own,
        ta_own,
        qn_own,
        qt_own,
    )  # the owners of the borrowed work arrays live to here
    return status, stop
