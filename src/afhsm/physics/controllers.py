"""Classical SM and AFHSM trajectory-tracking controllers, paper Sec 3.

Both controllers share every part except the fuzzy adaptive estimator and their
switching gain:

* sliding surfaces, Eqs (25)-(26): ``S1 = e1``, ``S2 = S1_dot + S1 = e2 + e1``
  (``surface="eq48"``, the form Eqs (48)-(50) use; Eq (26) prints
  ``S2 = S1_dot - S1``, kept as ``surface="eq26"``);
* the nominal model term ``p`` of Eq (18) with the nominal Table 2 parameters;
* the control law, Eq (44)::

      tau_w = -e1 - e2 - S2 - gamma * sign(S2) - lambda_hat - p + x2d_dot

  with ``lambda_hat = 0`` for SM and ``lambda_hat = psi_d Lambda_d`` (Eq 32) for
  AFHSM;
* the range reduction ``tau_local = tau_w / (1 + sigma)`` of Eq (29) and the
  saturation of Eq (27).  The physical limit is a wheel-motor torque: the
  generalised acceleration ``tau_local`` is mapped to the four wheel torques by
  the nominal model, ``tau_wheel = r T (T^T T)^-1 I tau_local`` (minimum-norm,
  Eq 19 inverted), and each wheel torque is clipped to ``+-tau_wheel_max``.
  The clip acts on the wheels because that is what a motor driver limits;
  ``Delta tau`` of Eq (28) is the resulting generalised-acceleration defect;
* the update law (AFHSM only), integrated at the control rate::

      Lambda_i_dot = +eta * psi * S2_i          (adaptation="derived")
      Lambda_i_dot = -eta * psi * S2_i          (adaptation="eq53", as printed)

  Substituting Eq (44) into Eq (43) gives
  ``e2_dot = -e1 - e2 - S2 - gamma sign(S2) + e_d - psi_d Lambda_tilde`` (Eq 45 prints
  ``+ psi_d Lambda_tilde``); with the minus sign ``V`` of Eq (46) (with the
  trace term weighted ``1/eta``; eta = 2 reproduces its 1/2) has
  ``V_dot = -2|S1|^2 - 2|S2|^2 - 2 gamma|S2|_1 + 2 S2' e_d``, negative when
  ``gamma > |e_d|`` (Eq 55), only for the ``+`` update law.

Switching gains (:func:`afhsm.engine.design.design_switching_gains`): each controller's gain
follows its own stability condition, evaluated a priori along the desired
trajectory for the 8 corners of the uncertainty box:

* SM (``V = S1'S1 + S2'S2``): ``V_dot = ... - 2 gamma|S2|_1 + 2 S2' lambda_o``, so
  ``gamma_i = margin * sup_t |lambda_o,i(t)|``;
* AFHSM (Eq 55): ``gamma_i > |e_d,i|`` with ``e_d = lambda_o - psi_d Lambda*``.  On
  the ideal trajectory (S1 = S2 = 0) psi_d is constant, so the best constant
  Lambda* of Eq (38) leaves ``sup |e_d,i| = (max_t lambda_o,i - min_t lambda_o,i) / 2``;
  ``gamma_i = margin * that``.

``lambda_o`` is the corrected Eq (31), ``-sigma/(1+sigma) tau_w + Delta tau +
lambda`` plus the model mismatch; the printed Eq (31) lacks the factor
``tau_w`` (``lambda_o_formula="eq31_printed"`` evaluates it as printed).

Baselines.  Three further controllers share the
surfaces, ``p``, Eq (29), the wheel-torque map and the saturation with SM; only
the term replacing ``gamma sign(S2)`` in Eq (44) differs:

* ``"sm_tanh"`` -- boundary-layer SM, ``gamma_i tanh(S2_i / phi_i)`` with SM's
  designed gamma.  A 1 kHz sign() law keeps ``|S2_i|`` in a band ~ ``gamma_i dt``
  (the ZOH step of ``S2_dot``); a boundary layer only smooths anything if it is
  wider than that band, and inside it the law is the linear feedback
  ``(gamma_i / phi_i) S2_i``, whose discrete closed loop at the control rate
  converges monotonically only if ``b (gamma_i / phi_i) dt < 1`` (b ~ 0.6-1.8 the
  input gain).  :func:`afhsm.engine.design.design_boundary_layer`: ``phi_i = boundary_layer_factor *
  gamma_i * dt`` with factor 10, i.e. 10 sliding bands wide and ``b gamma dt /
  phi <= 0.18``; per axis because S2 is in m/s for x, y and rad/s for theta.
  The price is a steady ``|S2_i| <~ phi_i atanh(1 / margin)`` (~1.2 phi_i).
  Override with ``boundary_layer=`` (scalar or three values).
* ``"sta"`` -- super-twisting on S2 (the "higher-order SM" the paper names; its
  Eq 44 is first order)::

      tau_w = -e1 - e2 - S2 - (k1 |S2|^(1/2) sign(S2) - v) - p + x2d_dot,
      v_dot = -k2 sign(S2)                  (v integrated at the control rate)

  Per axis on the sliding set ``S2_dot = -b (k1 |S2|^1/2 sign S2 - v) + rho``,
  i.e. with ``z = b v + rho`` the standard STA ``s_dot = -b k1 |s|^1/2 sign s + z``,
  ``z_dot = -b k2 sign s + rho_dot``.  Sufficient condition (Moreno & Osorio,
  "Strict Lyapunov functions for the super-twisting algorithm", IEEE TAC 57(4),
  2012, quadratic Lyapunov function in ``(|s|^1/2 sign s, z)``, perturbation
  ``|rho_dot| <= C`` in the integral channel): ``b k2 > 3 C + 2 C^2 / (b k1)^2``.
  :func:`afhsm.engine.design.design_super_twisting`: ``C_i = sup |d lambda_o,i / dt|`` a priori, as for
  the SM gain (feedforward alone along the desired trajectory, 8 corners,
  consecutive samples differenced) on the smooth pieces of lambda_o0: the pair across
  the start of the hold, where w_d_ddot and so lambda_o0 jump, is left out, since a
  jump J differenced over one sample reads J / dt, a bound that grows as dt shrinks
  (config ``robustness.baseline_settings.sta_rate_bound``, :func:`afhsm.engine.design.switching_gains`;
  the jump resets the STA's integral state by a bounded amount, after which it
  reconverges in finite time); b the worst diagonal of the input gain B;
  ``k2 = margin * 4 C / b`` and ``k1 = max(1.5 sqrt(k2), sqrt(2 C) / b)`` (Levant's
  ratio k1 = 1.5 sqrt(k2) unless the condition needs more), so ``(b k1)^2 >= 2 C``
  and ``b k2 >= 4 margin C > 3 C + 2 C^2/(b k1)^2``.  Levant's differentiator
  tuning ``k2 = 1.1 C``, ``k1 = 1.5 sqrt(C)`` does *not* satisfy this condition.
  Neglected: B's cross-axis terms (the scalar theory does not cover them) and
  ``B_dot`` (the diagonal of B varies by < 5 % along a run, with theta only).
* ``"ct_lqr"`` -- computed torque, ``tau_w = -K [e1; e2] - p + x2d_dot`` per axis
  (no switching term, no estimator), K from ``control.lqr`` on the error double
  integrator ``A = [[0, 1], [0, 0]], B = [[0], [1]]`` (:func:`afhsm.engine.design.design_lqr_gain`).
  The default ``Q = diag(4, 0), R = 1`` gives ``K = [2, 2]``, exactly the linear
  part of Eq (44) (``-e1 - e2 - S2 = -2 e1 - 2 e2``): ct_lqr is SM with gamma = 0.
  Override with ``lqr_q=``, ``lqr_r=`` or ``lqr_gain=``.

Anti-windup of the update law, both off by default:

* ``projection = P > 0``: after every update each ``Lambda_il`` is clipped to
  ``[-P, P]``, the Euclidean projection onto the box phi_Lambda of Eq (38).
  Projection onto a convex set containing Lambda* does not increase
  ``|Lambda - Lambda*|``, so the trace term of V (Eq 46) keeps its decrease
  whenever ``|Lambda*_il| <= P``.  With the constant-output Lambda* (sum psi = 1)
  ``|Lambda*_il| = |c_i| <= sup |lambda_o,i|``; suggested ``P = 2 max_i sup|lambda_o,i|``
  (``gains["projection_suggested"]``): twice the a priori bound, room for the part of
  the realised lambda_o the a priori evaluation does not see (the switching term
  through B - I, saturation defects of the closed loop).
* ``freeze_on_saturation``: conditional integration, no Lambda update at control
  instants where a wheel torque was clipped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..numerics import detmath
from ..numerics._numba_cache import CACHE
from ..plumbing.schema import schema_default
from .fuzzy import basis_values
from .model import (
    Q_H,
    Q_INVR,
    Q_J,
    Q_M,
    Q_R,
    WHEEL_SPEED_MODES,
    RobotParams,
    coriolis_times_wdot,
    derived_constants,
    friction_generalised,
    inertia_offdiag,
    input_rows,
    plant_accel,
    solve_inertia,
)

__all__ = [
    "CONTROLLERS",
    "SURFACES",
    "ADAPTATIONS",
    "ControllerSpec",
    "input_gain",
]

#: controller name -> kind code of the kernel
CONTROLLERS = {"sm": 0, "afhsm": 1, "sm_tanh": 2, "sta": 3, "ct_lqr": 4, "sm_int": 5}
KIND_SM, KIND_AFHSM, KIND_SM_TANH, KIND_STA, KIND_CT_LQR, KIND_SM_INT = 0.0, 1.0, 2.0, 3.0, 4.0, 5.0
SURFACES = {"eq48": 0, "eq26": 1}
ADAPTATIONS = {"derived": 1.0, "eq53": -1.0}

# Layout of the controller parameter vector passed to the kernel (entries from
# CP_K1 on were appended for the baselines and the anti-windup options).
CP_KIND, CP_GAMMA, CP_ETA, CP_SIGMA, CP_TAUMAX, CP_C, CP_SURF, CP_ADAPT, CP_PHI = 0, 1, 4, 5, 6, 7, 13, 14, 15
CP_K1, CP_K2, CP_LQR, CP_PROJ, CP_FREEZE, CP_PHIS = 16, 19, 22, 24, 25, 26
CP_WS = 29  # wheel-speed form of the friction term in p (Eq 7): WHEEL_SPEED_MODES
CP_MINV = 30  # 1 / membership input scale s_j (6 entries; ones = paper's memberships)
CP_KI = 36  # integral gain k_I of "sm_int" (3 entries)
CP_SIZE = 39

# Layout of the controller output vector.  CO_V holds the super-twisting
# integrator v ("sta") or the integral of S2 ("sm_int"): state, not output --
# control_law reads it, the kernel integrates it (zero it before the first call).
CO_TAU_WHEEL, CO_TAU_W, CO_TAU_LOCAL, CO_DTAU = 0, 4, 7, 10
CO_S1, CO_S2, CO_LHAT, CO_P, CO_PSI, CO_SAT = 13, 16, 19, 22, 25, 32
CO_V = 33
CO_SIZE = 36


@dataclass(frozen=True)
class ControllerSpec:
    """Settings of one controller (SI units; accelerations in m/s^2, rad/s^2).

    Parameters
    ----------
    name : {"sm", "afhsm", "sm_tanh", "sta", "ct_lqr", "sm_int"}
    gamma : array_like, shape (3,)
        Switching gains of Eq (44) per axis, m/s^2, m/s^2, rad/s^2 (sm, afhsm,
        sm_tanh, sm_int; unused by sta and ct_lqr).
    eta : float
        Adaptation rate of the update law, 1/s^2 (AFHSM only).
    sigma : float
        Range parameter of Eq (29), >= 0.
    tau_wheel_max : float
        Wheel-torque limit, N m (Eq 27 on each wheel).
    centres : array_like, shape (6,)
        Membership centres, Eq (64).
    surface : {"eq48", "eq26"}
    adaptation : {"derived", "eq53"}
    boundary_layer : float or array_like, shape (3,)
        0 (default): the sign(S2) of Eq (44).  phi > 0: tanh(S2 / phi), a
        boundary-layer variant (m/s, m/s, rad/s), used for the variable-step
        baselines and by "sm_tanh" (which requires phi > 0 on every axis).  A
        scalar applies to all three axes.
    sta_k1, sta_k2 : array_like, shape (3,)
        Super-twisting gains ("sta"): k1 in (m/s)^(1/2)/s (rad for theta), k2 in m/s^3
        (rad/s^3).
    lqr_gain : array_like, shape (2,)
        State feedback ``[K_e1, K_e2]`` of "ct_lqr" (1/s^2, 1/s), same on each axis.
    int_gain : array_like, shape (3,)
        Integral gain k_I of "sm_int" per axis, 1/s (``lambda_hat_i = k_I,i int S2_i dt``;
        S2 in m/s, rad/s).  0 makes "sm_int" SM bit for bit.
    projection : float
        AFHSM only: > 0 clips every Lambda_il to [-projection, projection] after each
        update (phi_Lambda of Eq 38); 0 = off.
    freeze_on_saturation : bool
        AFHSM only: skip the Lambda update at instants where a wheel torque is clipped.
    wheel_speed : {"velocity", "eq7_printed"}
        Wheel speeds in the friction term of the nominal model p (Eq 18): from the
        velocities w_dot (derived) or, as Eq (7) is printed, from the positions w.
        ``Setup.build`` sets it to the plant's ``friction.wheel_speed``, so controller
        and plant use the same form.
    input_scale : array_like, shape (6,)
        AFHSM only: the memberships see ``e_j / s_j`` (m, m, rad, m/s, m/s, rad/s);
        all ones (default) = the paper's Eqs (57)-(64).  See :mod:`afhsm.physics.fuzzy`.

    Raises
    ------
    ValueError
        An unknown name, surface, adaptation or wheel-speed form, or a value out of
        range (negative gains, a non-positive torque limit, "sm_tanh" without a layer).
    TypeError
        ``freeze_on_saturation`` is not a bool.

    See Also
    --------
    afhsm.engine.simulate.Setup.build : builds the spec of a run, its gains designed.
    as_array : the vector the compiled loop reads.

    Examples
    --------
    The defaults of what the configuration also sets are the schema's:

    >>> spec = ControllerSpec("afhsm", gamma=(1.0, 1.0, 2.0))
    >>> spec.gamma, spec.eta, spec.sigma, spec.tau_wheel_max
    ((1.0, 1.0, 2.0), 2.0, 0.1, 1.0)
    >>> spec.as_array().shape
    (39,)
    >>> ControllerSpec("sm_tanh")
    Traceback (most recent call last):
    ...
    ValueError: sm_tanh needs boundary_layer > 0 on every axis, got 0.0
    """

    # the defaults of what the configuration also sets are the schema's (config/schema.yaml)
    name: str
    gamma: tuple = (0.0, 0.0, 0.0)
    eta: float = schema_default("control.adaptation_rate")
    sigma: float = schema_default("control.sigma")
    tau_wheel_max: float = schema_default("control.tau_wheel_max")
    centres: tuple = schema_default("control.fuzzy_centres")
    surface: str = schema_default("control.surface")
    adaptation: str = schema_default("control.adaptation")
    boundary_layer: float = 0.0
    rationale: dict = field(default_factory=dict, compare=False)
    sta_k1: tuple = (0.0, 0.0, 0.0)
    sta_k2: tuple = (0.0, 0.0, 0.0)
    lqr_gain: tuple = (2.0, 2.0)
    projection: float = 0.0
    freeze_on_saturation: bool = False
    wheel_speed: str = schema_default("friction.wheel_speed")
    input_scale: tuple = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    int_gain: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if self.name not in CONTROLLERS:
            raise ValueError(f"unknown controller {self.name!r}; expected one of {sorted(CONTROLLERS)}")
        if self.surface not in SURFACES:
            raise ValueError(f"surface={self.surface!r}; expected one of {sorted(SURFACES)}")
        if self.adaptation not in ADAPTATIONS:
            raise ValueError(f"adaptation={self.adaptation!r}; expected one of {sorted(ADAPTATIONS)}")
        if self.wheel_speed not in WHEEL_SPEED_MODES:
            raise ValueError(f"wheel_speed={self.wheel_speed!r}; expected one of {sorted(WHEEL_SPEED_MODES)}")
        g = np.asarray(self.gamma, dtype=float).reshape(-1)
        if g.shape != (3,) or not np.all(np.isfinite(g)) or np.any(g < 0):
            raise ValueError(f"gamma={self.gamma!r} must be three finite numbers >= 0")
        c = np.asarray(self.centres, dtype=float).reshape(-1)
        if c.shape != (6,) or not np.all(np.isfinite(c)):
            raise ValueError(f"centres={self.centres!r} must be six finite numbers")
        for name, lo in (("eta", 0.0), ("sigma", 0.0), ("tau_wheel_max", 0.0), ("projection", 0.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= lo) or (name == "tau_wheel_max" and v <= 0):
                raise ValueError(f"{name}={v!r} out of range")
        bl = np.asarray(self.boundary_layer, dtype=float).reshape(-1)
        if bl.shape not in ((1,), (3,)) or not np.all(np.isfinite(bl)) or np.any(bl < 0):
            raise ValueError(f"boundary_layer={self.boundary_layer!r} out of range (one or three numbers >= 0)")
        if self.name == "sm_tanh" and np.any(bl <= 0):
            raise ValueError(f"sm_tanh needs boundary_layer > 0 on every axis, got {self.boundary_layer!r}")
        vec = {}
        for name, n in (("sta_k1", 3), ("sta_k2", 3), ("lqr_gain", 2), ("int_gain", 3)):
            a = np.asarray(getattr(self, name), dtype=float).reshape(-1)
            if a.shape != (n,) or not np.all(np.isfinite(a)) or np.any(a < 0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be {n} finite numbers >= 0")
            vec[name] = tuple(float(x) for x in a)
        if not isinstance(self.freeze_on_saturation, (bool, np.bool_)):
            raise TypeError(f"freeze_on_saturation={self.freeze_on_saturation!r} must be a bool")
        object.__setattr__(self, "gamma", tuple(float(x) for x in g))
        object.__setattr__(self, "centres", tuple(float(x) for x in c))
        object.__setattr__(self, "boundary_layer", float(bl[0]) if bl.size == 1 else tuple(float(x) for x in bl))
        for name, v in vec.items():
            object.__setattr__(self, name, v)
        object.__setattr__(self, "freeze_on_saturation", bool(self.freeze_on_saturation))
        object.__setattr__(self, "projection", float(self.projection))
        sc = np.asarray(self.input_scale, dtype=float).reshape(-1)
        if sc.shape != (6,) or not np.all(np.isfinite(sc)) or np.any(sc <= 0):
            raise ValueError(f"input_scale={self.input_scale!r} must be six finite numbers > 0")
        object.__setattr__(self, "input_scale", tuple(float(x) for x in sc))

    def as_array(self) -> np.ndarray:
        """Kernel parameter vector, shape (CP_SIZE,)."""
        cp = np.zeros(CP_SIZE)
        cp[CP_KIND] = CONTROLLERS[self.name]
        cp[CP_GAMMA : CP_GAMMA + 3] = self.gamma
        cp[CP_ETA] = self.eta
        cp[CP_SIGMA] = self.sigma
        cp[CP_TAUMAX] = self.tau_wheel_max
        cp[CP_C : CP_C + 6] = self.centres
        cp[CP_SURF] = SURFACES[self.surface]
        cp[CP_ADAPT] = ADAPTATIONS[self.adaptation]
        phis = np.broadcast_to(np.asarray(self.boundary_layer, dtype=float), (3,))
        cp[CP_PHI] = phis.max()
        cp[CP_PHIS : CP_PHIS + 3] = phis
        cp[CP_K1 : CP_K1 + 3] = self.sta_k1
        cp[CP_K2 : CP_K2 + 3] = self.sta_k2
        cp[CP_LQR : CP_LQR + 2] = self.lqr_gain
        cp[CP_PROJ] = self.projection
        cp[CP_FREEZE] = 1.0 if self.freeze_on_saturation else 0.0
        cp[CP_WS] = WHEEL_SPEED_MODES[self.wheel_speed]
        cp[CP_MINV : CP_MINV + 6] = 1.0 / np.asarray(self.input_scale)
        cp[CP_KI : CP_KI + 3] = self.int_gain
        return cp


@njit(cache=CACHE, inline="always")
def control_law(cp, qn, f, eps, x, wd, Lam, T, out):
    """One evaluation of the control law at state x (6,) and reference wd (9,):
    :func:`control_sc` with the sine and cosine of the heading x[2] computed here."""
    s, c = detmath.sincos(x[2])
    control_sc(cp, qn, f, eps, x, wd, Lam, T, out, s, c)


@njit(cache=CACHE, inline="always")
def control_sc(cp, qn, f, eps, x, wd, Lam, T, out, s, c):
    """One evaluation of the control law at state x (6,) and reference wd (9,), with
    ``s, c`` = sin, cos of x[2] given (the closed loop computes them once per step).

    ``qn`` = ``derived_constants(p_nominal)``; ``Lam`` (3, 7) holds Lambda_d; ``T`` (4, 3)
    is a work array (left holding the nominal T(w)); results go to ``out``
    (CO_SIZE,), see the CO_* offsets.  For "sta" ``out[CO_V:CO_V+3]`` must hold
    the integrator state v, for "sm_int" the integral of S2 (read, not written).
    """
    kind = cp[CP_KIND]
    for j in range(3):
        e1 = x[j] - wd[j]  # Eq (21)
        e2 = x[3 + j] - wd[3 + j]  # Eq (22)
        out[CO_S1 + j] = e1  # Eq (25)
        if cp[CP_SURF] == 0.0:
            out[CO_S2 + j] = e2 + e1  # S2 = S1_dot + S1 (Eqs 48-49)
        else:
            out[CO_S2 + j] = e2 - e1  # S2 = S1_dot - S1 (Eq 26 as printed)
    # p of Eq (18) with the nominal model
    h = qn[Q_H]
    input_rows(s, c, h, T)
    a, b = inertia_offdiag(qn, s, c)
    cw0, cw1 = coriolis_times_wdot(qn, s, c, x[5])
    if cp[CP_WS] == 0.0:  # wheel speeds from w_dot (Eq 7 corrected)
        fr0, fr1, fr2 = friction_generalised(qn, T, x[3], x[4], x[5], f, eps)
    else:  # from w, Eq (7) as printed (as the plant)
        fr0, fr1, fr2 = friction_generalised(qn, T, x[0], x[1], x[2], f, eps)
    p0, p1, p2 = solve_inertia(qn, a, b, -cw0 - fr0, -cw1 - fr1, -fr2)
    out[CO_P], out[CO_P + 1], out[CO_P + 2] = p0, p1, p2
    # fuzzy estimate lambda_hat = psi_d Lambda_d, Eq (32)
    if kind == KIND_AFHSM:
        basis_values(out, CO_S1, CO_S2, cp, CP_C, cp, CP_MINV, out, CO_PSI)
        for i in range(3):
            acc = 0.0
            for l in range(7):
                acc += out[CO_PSI + l] * Lam[i, l]
            out[CO_LHAT + i] = acc
    elif kind == KIND_SM_INT:  # integral action: lambda_hat_i = k_I,i int S2_i dt
        for l in range(7):
            out[CO_PSI + l] = 0.0
        for i in range(3):
            out[CO_LHAT + i] = cp[CP_KI + i] * out[CO_V + i]
    else:
        for l in range(7):
            out[CO_PSI + l] = 0.0
        for i in range(3):
            out[CO_LHAT + i] = 0.0
    # control law, Eq (44), and range reduction, Eq (29)
    scale = 1.0 / (1.0 + cp[CP_SIGMA])
    for j in range(3):
        s2 = out[CO_S2 + j]
        if kind == KIND_CT_LQR:  # computed torque, tau_w = -K [e1; e2] - p + x2d_dot
            tw = -cp[CP_LQR] * out[CO_S1 + j] - cp[CP_LQR + 1] * (x[3 + j] - wd[3 + j]) - out[CO_P + j] + wd[6 + j]
        else:
            if kind == KIND_STA:  # super-twisting: k1 |S2|^1/2 sign(S2) - v
                sg = (s2 > 0.0) - (s2 < 0.0)
                sw = cp[CP_K1 + j] * math.sqrt(abs(s2)) * sg - out[CO_V + j]
            else:
                phi = cp[CP_PHIS + j]
                if phi > 0.0:
                    sg = detmath.tanh(s2 / phi)  # boundary-layer variant (sm_tanh)
                else:
                    sg = (s2 > 0.0) - (s2 < 0.0)  # sign(S2), Eq (44)
                sw = cp[CP_GAMMA + j] * sg
            tw = -out[CO_S1 + j] - (x[3 + j] - wd[3 + j]) - s2 - sw - out[CO_LHAT + j] - out[CO_P + j] + wd[6 + j]
        out[CO_TAU_W + j] = tw
        out[CO_TAU_LOCAL + j] = tw * scale
    # wheel torques: tau_wheel = r T (T^T T)^-1 I tau_local, T^T T = diag(4, 4, 4h^2)
    tl0, tl1, tl2 = out[CO_TAU_LOCAL], out[CO_TAU_LOCAL + 1], out[CO_TAU_LOCAL + 2]
    M, J = qn[Q_M], qn[Q_J]
    F0 = M * tl0 + a * tl2
    F1 = M * tl1 + b * tl2
    F2 = a * tl0 + b * tl1 + J * tl2
    r = qn[Q_R]
    ir = qn[Q_INVR]
    i4h2 = 0.25 / (h * h)
    tmax = cp[CP_TAUMAX]
    sat = 0.0
    q0 = 0.0
    q1 = 0.0
    q2 = 0.0
    for i in range(4):
        tq = r * ((T[i, 0] * F0 + T[i, 1] * F1) * 0.25 + T[i, 2] * F2 * i4h2)
        if tq > tmax:  # saturation, Eq (27), per wheel
            tq = tmax
            sat = 1.0
        elif tq < -tmax:
            tq = -tmax
            sat = 1.0
        out[CO_TAU_WHEEL + i] = tq
        q0 += T[i, 0] * tq * ir
        q1 += T[i, 1] * tq * ir
        q2 += T[i, 2] * tq * ir
    out[CO_SAT] = sat
    # Delta tau = tau_bar_s - tau_local (Eq 28), in generalised acceleration
    u0, u1, u2 = solve_inertia(qn, a, b, q0, q1, q2)
    out[CO_DTAU] = u0 - tl0
    out[CO_DTAU + 1] = u1 - tl1
    out[CO_DTAU + 2] = u2 - tl2


@njit(cache=CACHE, inline="always")
def disturbance_at(dist, t, out):
    """delta(t) = bias + amplitude * sin(omega t + phase), Eq (10); dist (4, 3)."""
    for i in range(3):
        out[i] = dist[0, i] + dist[1, i] * detmath.sin(dist[2, i] * t + dist[3, i])


@njit(cache=CACHE)
def _lambda_o_along(cp, p_nom, p_true, f, eps, ws_mode, dist, wd, times, printed, out):
    """Total disturbance lambda_o(t) along the ideal trajectory (e = 0, Lambda = 0).

    lambda_o = w_ddot(plant) - p_nom - tau_w (Eq 30).  With ``printed`` the
    printed Eq (31), ``-sigma/(1+sigma) + Delta tau + I^-1 delta``, is returned.
    """
    qn = derived_constants(p_nom)
    qt = derived_constants(p_true)
    T = np.empty((4, 3))
    co = np.empty(CO_SIZE)
    Lam = np.zeros((3, 7))
    x = np.empty(6)
    delta = np.empty(3)
    acc = np.empty(3)
    sigma = cp[CP_SIGMA]
    for n in range(wd.shape[0]):
        for j in range(6):
            x[j] = wd[n, j]
        control_law(cp, qn, f, eps, x, wd[n], Lam, T, co)
        disturbance_at(dist, times[n], delta)
        if printed:
            sn, cs = detmath.sincos(x[2])
            a, b = inertia_offdiag(qt, sn, cs)
            l0, l1, l2 = solve_inertia(qt, a, b, delta[0], delta[1], delta[2])
            out[n, 0] = -sigma / (1 + sigma) + co[CO_DTAU] + l0
            out[n, 1] = -sigma / (1 + sigma) + co[CO_DTAU + 1] + l1
            out[n, 2] = -sigma / (1 + sigma) + co[CO_DTAU + 2] + l2
        else:
            plant_accel(qt, x, co[CO_TAU_WHEEL : CO_TAU_WHEEL + 4], delta, f, eps, ws_mode, T, acc)
            for j in range(3):
                out[n, j] = acc[j] - co[CO_P + j] - co[CO_TAU_W + j]


def input_gain(nominal: RobotParams, plant: RobotParams, theta, sigma: float) -> np.ndarray:
    """Input-gain matrix B(theta) of the loop: the plant's w_ddot responds to tau_w as B tau_w.

    With the nominal wheel-torque map of :func:`control_law` (no clipping),
    ``B = I_plant^-1 T_plant^T T_nom (T_nom^T T_nom)^-1 I_nom / (1 + sigma)`` and
    ``T_plant^T T_nom (T_nom^T T_nom)^-1 = diag(1, 1, h_plant / h_nom)`` for every theta.
    Shape (n, 3, 3) for theta of shape (n,).

    Parameters
    ----------
    nominal, plant : RobotParams
        The controller's model and the plant it drives.
    theta : float or array_like, shape (n,)
        Headings, rad.
    sigma : float
        Range parameter of Eq (29), >= 0.

    Returns
    -------
    ndarray, shape (n, 3, 3)
        B at each heading (dimensionless); the identity / (1 + sigma) when plant = nominal.

    See Also
    --------
    afhsm.engine.design.design_switching_gains : the a priori gains, whose sliding condition reads ``B gamma``.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.config import default_robot
    >>> p = default_robot()
    >>> bool(np.allclose(input_gain(p, p, 0.0, 0.0)[0], np.eye(3)))
    True
    >>> B = input_gain(p, p.perturbed({"m2": 1.6}), [0.0, 1.0], 0.1)
    >>> B.shape, B[0].diagonal().round(4)
    ((2, 3, 3), array([0.6802, 0.6802, 0.9067]))
    """
    qp, qn = derived_constants(plant.as_array()), derived_constants(nominal.as_array())
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    s, c = detmath.vsincos(th)  # IEEE + - * / only: the same bits on every CPU and libm
    an, bn = inertia_offdiag(qn, s, c)  # Eq (3), nominal
    ap, bp = inertia_offdiag(qp, s, c)  # Eq (3), plant
    g2 = qp[Q_H] / qn[Q_H]
    zero, M = np.zeros(th.size), np.full(th.size, qn[Q_M])
    out = np.empty((th.size, 3, 3))
    # column j of G I_nom (Eq 3), solved through the plant's inertia in closed form
    for j, col in enumerate(((M, zero, g2 * an), (zero, M, g2 * bn), (an, bn, np.full(th.size, g2 * qn[Q_J])))):
        u0, u1, u2 = solve_inertia(qp, ap, bp, *col)
        out[:, 0, j], out[:, 1, j], out[:, 2, j] = u0, u1, u2
    return out / (1.0 + sigma)
