"""Gain design: every designed number of the controllers, from their stability conditions.

The control laws and their parameter layout are :mod:`afhsm.physics.controllers`; the
compiled a priori pass over the corners of the uncertainty box is
:mod:`afhsm.engine._design`, which inlines the control law.  The rules that turn that pass
into gains live here, above both, so that the imports run one way
(controllers <- _design <- design).

* :func:`design_switching_gains`: SM's and AFHSM's switching gains (and, from the
  same evaluation, the super-twisting gains), worst case over :func:`box_corners`;
* :func:`design_boundary_layer`: the boundary layer of "sm_tanh";
* :func:`design_super_twisting`, :func:`sta_condition_holds`: the super-twisting
  gains and their Moreno-Osorio condition, from a bound C of |d lambda_o0 / dt| that
  does not depend on dt: the Lipschitz bound on the smooth pieces of lambda_o0, the
  jump at the start of the hold left out (:func:`switching_gains`; before the dt-free bound C
  was that jump / dt, ~1/dt);
* :func:`design_lqr_gain`: the LQR gain of "ct_lqr";
* :func:`design_integral_gain`: the integral gain of "sm_int" (its gamma is AFHSM's,
  set by ``Setup.build``).

The reasoning behind each rule is in the docstring of :mod:`afhsm.physics.controllers`.
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from ..numerics import _libm, detmath
from ..physics.controllers import ControllerSpec
from ..physics.fuzzy import fuzzy_basis
from ..physics.model import WHEEL_SPEED_MODES, RobotParams
from . import _design

__all__ = [
    "LAMBDA_O_FORMULAS",
    "box_corners",
    "design_switching_gains",
    "corner_bounds",
    "switching_gains",
    "design_boundary_layer",
    "design_super_twisting",
    "sta_condition_holds",
    "design_lqr_gain",
    "design_integral_gain",
    "STA_RATE_BOUNDS",
]

LAMBDA_O_FORMULAS = ("corrected", "eq31_printed")

#: super-twisting: Levant's ratio k1 = STA_K1_RATIO sqrt(k2), and k2 = margin STA_K2_FACTOR C / b
STA_K1_RATIO = 1.5
STA_K2_FACTOR = 4.0


def box_corners(nominal: RobotParams, uncertainty: float) -> list[RobotParams]:
    """The 8 plants with d, m2, I2 at nominal * (1 +- uncertainty)."""
    out = []
    for signs in itertools.product((-1.0, 1.0), repeat=3):
        factors = {k: 1.0 + s * uncertainty for k, s in zip(("d", "m2", "I2"), signs, strict=True)}
        out.append(nominal.perturbed(factors))
    return out


def _gain_for_bound(bound: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Smallest gamma with  b_ii gamma_i - sum_{j!=i} |b_ij| gamma_j >= bound_i  for all samples.

    On S2 the switching term acts as -B gamma sign(S2); with the worst diagonal
    D_i = min b_ii and the worst couplings O_ij = max |b_ij| this is the linear
    system (D - O) gamma = bound.  Raises ValueError if it has no positive solution
    (the uncertainty can invert the input gain: no sliding mode exists).
    """
    return gain_for_reduced(bound, B[:, np.arange(3), np.arange(3)].min(axis=0), np.abs(B).max(axis=0))


def gain_for_reduced(bound: np.ndarray, diag: np.ndarray, off: np.ndarray) -> np.ndarray:
    """:func:`_gain_for_bound` from the reductions: ``diag`` (3,) = min_t b_ii, ``off`` (3, 3) = max_t |b_ij|."""
    A = -np.array(off, dtype=np.float64)
    A[np.arange(3), np.arange(3)] = diag
    # a fixed elimination order, not LAPACK's CPU-selected kernels: gamma's bits reach every verdict
    gamma = np.array(_libm.solve3(A, bound)) if np.all(diag > 0) else np.full(3, -1.0)
    if np.any(gamma < 0) or not np.all(np.isfinite(gamma)):
        raise ValueError(
            f"no switching gain satisfies the sliding condition: input-gain diagonal {np.round(diag, 3).tolist()}, "
            f"couplings {np.round(off, 3).tolist()} (uncertainty too large for this design)"
        )
    return gamma


def design_switching_gains(
    nominal: RobotParams, uncertainty: float, wd: np.ndarray, times: np.ndarray, *, margin: float, **pass_kw
) -> dict:
    """Switching gains of SM and AFHSM from their stability conditions.

    For each of the 8 corners of the uncertainty box, along the desired trajectory:

    1. ``lambda_o0(t)``, the total disturbance with the feedforward alone
       (e = 0, gamma = 0, Lambda = 0), from the plant (Eq 30);
    2. the bounds: SM ``sup_t |lambda_o0|``; AFHSM (Eq 55) ``sup_t |e_d|`` with the
       best constant Lambda*, i.e. half the range of lambda_o0;
    3. the input gain B(theta) (:func:`afhsm.physics.controllers.input_gain`): the switching term itself
       reaches the plant as B gamma sign(S2), so lambda_o contains (B - I) gamma
       sign(S2) and the sliding condition is ``(B gamma)_i > bound_i`` in the worst
       case (:func:`_gain_for_bound`).

    The gain is the worst case over the corners, times ``margin``.

    Parameters
    ----------
    nominal : RobotParams
        Model known to the controllers.
    uncertainty : float
        Relative bound on d, m2, I2 (0.6 in the paper).
    wd : ndarray, shape (n, 9)
        Desired ``[w_d, w_d_dot, w_d_ddot]`` at ``times`` (n,).
    margin : float
        Safety factor >= 1 on both bounds.
    **pass_kw
        ``friction``, ``smoothing_speed``, ``wheel_speed_mode``, ``dist``, ``sigma``,
        ``tau_wheel_max``, ``lambda_o_formula``: the inputs of the pass, :func:`corner_bounds`.

    The same evaluation gives the baselines' gains (module docstring):
    ``C = sup |d lambda_o0 / dt|`` (consecutive samples differenced on the smooth pieces
    of lambda_o0, the jump at the start of the hold left out: :func:`switching_gains`) and, per corner,
    the worst diagonal of B give the super-twisting gains
    (:func:`design_super_twisting`).  The boundary layer of "sm_tanh" and the
    projection bound of the anti-windup variant are added by ``Setup.build`` from
    the config (``robustness.baseline_settings``, ``robustness.saturation``).

    Returns
    -------
    dict
        ``{"sm": gamma (3,), "afhsm": gamma (3,), "lambda_o_sup": (3,), "e_d_sup": (3,),
        "input_gain_min": (3,)}`` in m/s^2, m/s^2, rad/s^2 (the last dimensionless),
        and for the baselines ``"sm_tanh"`` (= SM's gamma),
        ``"lambda_o_rate_sup"`` C (3,) m/s^3, m/s^3, rad/s^3,
        ``"input_gain_max"`` (3,), ``"sta_k1"``, ``"sta_k2"`` (3,), the per-corner C and
        worst diagonal input gain they come from, ``"lambda_o_rate_corners"``,
        ``"input_gain_min_corners"`` (8, 3).
    """
    return switching_gains(corner_bounds(nominal, uncertainty, wd, times, **pass_kw), margin)


def corner_bounds(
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
    """Steps 1 and 3 of :func:`design_switching_gains`: the compiled pass over the samples, on
    sample lanes (:func:`afhsm.engine._design.bounds_along_cut`), once for the whole run.

    Per corner of the uncertainty box (8 rows): ``"lam_max"``, ``"lam_min"`` (8, 3) of
    lambda_o0 (m/s^2, m/s^2, rad/s^2), ``"rate"`` (8, 3) its largest rate of change (m/s^3,
    m/s^3, rad/s^3; consecutive samples differenced), and of the input gain B(theta)
    ``"b_diag_min"``, ``"b_diag_max"`` (8, 3) and ``"b_abs_max"`` (8, 3, 3).  The safety
    margin does not enter: :func:`switching_gains` applies it, so a configuration that
    changes the margin only reuses this pass.

    ``breaks``: sample indices where the reference acceleration w_d_ddot is discontinuous
    (the start of the hold).  There lambda_o0 jumps, and a jump J differenced over one
    sample reads as a rate J / dt that grows without bound as dt shrinks.
    ``"rate_smooth"`` (8, 3) is the largest rate with the sample pairs across a break left
    out: the Lipschitz bound of lambda_o0 on its smooth pieces, which does not depend
    on dt; ``"jump"`` (8, 3) the largest |lambda_o0| change across a break.  The same pass gives
    both (the pairs across a break are left out of ``"rate_smooth"`` only): every field equals
    that of ``corner_bounds_scalar`` (``tests/_reference_kernels.py``), today's scalar pass run on the
    whole run and again on each piece, bit for bit (``tests/test_design_lanes.py``).
    """
    if lambda_o_formula not in LAMBDA_O_FORMULAS:
        raise ValueError(f"lambda_o_formula={lambda_o_formula!r}; expected one of {LAMBDA_O_FORMULAS}")

    ws_name = {v: k for k, v in WHEEL_SPEED_MODES.items()}[int(wheel_speed_mode)]
    spec = ControllerSpec("sm", sigma=sigma, tau_wheel_max=tau_wheel_max, wheel_speed=ws_name)  # p as the plant
    cp = spec.as_array()
    corners = np.stack([c.as_array() for c in box_corners(nominal, uncertainty)])
    C = corners.shape[0]
    lam_max, lam_min, rate, rate_smooth, bdmin, bdmax = (np.empty((C, 3)) for _ in range(6))
    babs = np.empty((C, 3, 3))
    n = wd.shape[0]
    # the rate on each smooth piece between breaks: the pairs (b - 1, b) across a break left out
    cuts = sorted({int(b) for b in breaks if 0 < int(b) < n})
    # B(theta) is smooth in theta (only a, b of Eq 3 vary): every 10th sample
    _design.bounds_along_cut(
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
        np.array(cuts, dtype=np.int64),
        _design.setup_chunks(),
        lam_max,
        lam_min,
        rate,
        rate_smooth,
        bdmin,
        bdmax,
        babs,
    )
    if n < 2:
        rate[:] = 0.0
        rate_smooth[:] = 0.0
    jump = np.zeros((C, 3))
    if cuts:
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


#: bounds C of the super-twisting design (robustness.baseline_settings.sta_rate_bound)
STA_RATE_BOUNDS = ("smooth", "per_sample")


def switching_gains(bounds: dict, margin: float, sta_rate_bound: str = "smooth") -> dict:
    """Steps 2 and 3 of :func:`design_switching_gains` from :func:`corner_bounds`'s reductions, and
    the baselines' gains; the returned dict is :func:`design_switching_gains`'.

    ``sta_rate_bound``: the C of the super-twisting design.  "smooth" (default): the
    Lipschitz bound of lambda_o0 on its smooth pieces (``bounds["rate_smooth"]``), which
    does not depend on dt; the jump of lambda_o0 at the start of the hold is a bounded
    reset of the STA's integral state, after which it reconverges in finite time (the
    Moreno-Osorio Lyapunov function is finite at every state), not a rate.
    "per_sample": every pair of consecutive samples differenced, jumps included, so
    C = jump / dt ~ 1/dt (the earlier per-sample rule).
    """
    if sta_rate_bound not in STA_RATE_BOUNDS:
        raise ValueError(f"sta_rate_bound={sta_rate_bound!r}; expected one of {STA_RATE_BOUNDS}")
    lam_max, lam_min = bounds["lam_max"], bounds["lam_min"]
    rate_ps = bounds["rate"]
    rate = bounds.get("rate_smooth", rate_ps) if sta_rate_bound == "smooth" else rate_ps
    bdmin, bdmax, babs = bounds["b_diag_min"], bounds["b_diag_max"], bounds["b_abs_max"]
    C = lam_max.shape[0]
    s_k = np.maximum(np.abs(lam_max), np.abs(lam_min))  # sup_t |lambda_o0| per corner
    hr_k = 0.5 * (lam_max - lam_min)  # sup_t |e_d| with the best constant Lambda*
    g_sm = np.max([gain_for_reduced(s_k[k], bdmin[k], babs[k]) for k in range(C)], axis=0)
    g_af = np.max([gain_for_reduced(hr_k[k], bdmin[k], babs[k]) for k in range(C)], axis=0)
    sup, half_range = s_k.max(axis=0), hr_k.max(axis=0)
    bmin, bmax = bdmin.min(axis=0), bdmax.max(axis=0)
    rate_sup = rate.max(axis=0)
    corner_rates, corner_bmin = list(rate), list(bdmin)
    sta = design_super_twisting(np.array(corner_rates), np.array(corner_bmin), margin)
    g_sm = margin * g_sm
    return {
        "sm": g_sm,
        "afhsm": margin * g_af,
        "lambda_o_sup": sup,
        "e_d_sup": half_range,
        "input_gain_min": bmin,
        "sm_tanh": g_sm.copy(),
        "lambda_o_rate_sup": rate_sup,
        "lambda_o_rate_per_sample_sup": rate_ps.max(axis=0),
        "lambda_o_jump_sup": bounds.get("jump", np.zeros_like(rate_ps)).max(axis=0),
        "input_gain_max": bmax,
        "sta_k1": sta["k1"],
        "sta_k2": sta["k2"],
        "lambda_o_rate_corners": np.array(corner_rates),
        "input_gain_min_corners": np.array(corner_bmin),
    }


def design_boundary_layer(gamma, dt: float, factor: float) -> np.ndarray:
    """Boundary layer of "sm_tanh": ``phi_i = factor * gamma_i * dt`` (m/s, m/s, rad/s).

    ``gamma_i dt`` is the band a sign() law at the control rate keeps S2_i in; the
    layer is ``factor`` (config robustness.baseline_settings: 10) such bands wide, so inside it the discrete closed loop
    of the linear law ``(gamma_i / phi_i) S2_i`` has ``b gamma_i dt / phi_i = b / factor``
    (<= 0.18 for this robot's input gain): monotone, chattering-free convergence.
    An axis with gamma_i = 0 (no switching needed) gets the widest layer of the others
    (or ``factor * dt`` if all are 0) so that phi > 0 holds on every axis.
    """
    g = np.asarray(gamma, dtype=np.float64).reshape(3)
    phi = factor * g * float(dt)
    fill = phi.max() if phi.max() > 0 else factor * float(dt)
    return np.where(phi > 0, phi, fill)


def design_super_twisting(
    rate_bound, input_gain_min, margin: float, k1_ratio: float = STA_K1_RATIO, k2_factor: float = STA_K2_FACTOR
) -> dict:
    """Super-twisting gains from the Moreno-Osorio (2012) sufficient condition.

    Per axis, with ``C`` the bound of the derivative of the total disturbance and b
    the input gain of the switching term (worst diagonal of B), the STA
    ``s_dot = -b k1 |s|^1/2 sign s + z, z_dot = -b k2 sign s + rho_dot, |rho_dot| <= C``
    converges in finite time if ``b k2 > 3 C + 2 C^2 / (b k1)^2`` (IEEE TAC 57(4),
    1035-1040, 2012: strict Lyapunov function ``zeta' P zeta``, ``zeta = (|s|^1/2 sign s, z)``,
    ``P = [[4 k2 + k1^2, -k1], [-k1, 2]] / 2`` in unit-gain form).  Rule::

        k2 = margin * k2_factor * max_c C_c / b_c,   k1 = max(k1_ratio sqrt(k2), max_c sqrt(2 C_c) / b_c)

    over the corners c, so ``(b k1)^2 >= 2 C`` and ``b k2 >= 4 margin C``, which
    satisfies the condition for every corner when ``k2_factor = 4`` and margin >= 1.

    Parameters
    ----------
    rate_bound : array_like, shape (n_corners, 3) or (3,)
        C per corner and axis, m/s^3, m/s^3, rad/s^3.
    input_gain_min : array_like, same shape
        Worst diagonal input gain per corner and axis (> 0).

    Returns
    -------
    dict
        ``{"k1": (3,), "k2": (3,)}``.
    """
    C = np.atleast_2d(np.asarray(rate_bound, dtype=np.float64))
    b = np.atleast_2d(np.asarray(input_gain_min, dtype=np.float64))
    if C.shape != b.shape or C.shape[1] != 3:
        raise ValueError(f"rate_bound {C.shape} and input_gain_min {b.shape} must both be (n, 3)")
    if np.any(b <= 0):
        raise ValueError(f"input gain diagonal {b.min(axis=0).round(3).tolist()} not positive: no sliding mode")
    k2 = margin * k2_factor * (C / b).max(axis=0)
    k1 = np.maximum(k1_ratio * np.sqrt(k2), (np.sqrt(2.0 * C) / b).max(axis=0))
    return {"k1": k1, "k2": k2}


def sta_condition_holds(k1, k2, rate_bound, input_gain_min) -> np.ndarray:
    """Moreno-Osorio condition ``b k2 > 3 C + 2 C^2 / (b k1)^2`` per axis (all corners), bool (3,)."""
    C = np.atleast_2d(np.asarray(rate_bound, dtype=np.float64))
    b = np.atleast_2d(np.asarray(input_gain_min, dtype=np.float64))
    k1, k2 = np.asarray(k1, dtype=np.float64), np.asarray(k2, dtype=np.float64)
    with np.errstate(divide="ignore"):
        bk = b * k1
        rhs = 3.0 * C + np.where(C > 0, 2.0 * C * C / (bk * bk), 0.0)  # bk * bk: the bits of ** 2
    return np.all((b * k2 > rhs) | (C == 0), axis=0)


@functools.lru_cache(maxsize=32)
def _lqr(q: tuple, r: float):
    """K and the closed-loop poles of the double-integrator LQR, in closed form.

    With ``P = [[p1, p2], [p2, p3]]`` the Riccati equation
    ``A'P + PA - P B B' P / r + Q = 0`` reads, entry by entry,
    ``p2^2 = r q11``, ``p3^2 = r (q22 + 2 p2)``, ``p1 = p2 p3 / r - q12``, so
    ``K = B'P / r = [sqrt(q11 / r), sqrt(q22 / r + 2 sqrt(q11 / r))]`` (``q12`` moves
    P, not K) and the poles solve ``s^2 + K2 s + K1 = 0``.  A closed form in Python
    floats, not ``control.lqr`` (LAPACK through CPU-selected BLAS kernels): K's bits
    reach the baseline's runs.  ``tests/test_baselines.py`` checks it against
    ``control.lqr``.  Raises ValueError when no stabilising solution exists.
    """
    q11, q12, q21, q22 = (float(v) for v in q)
    q12 = 0.5 * (q12 + q21)  # the cost e'Q e sees the symmetric part only
    if not q11 > 0.0:
        raise ValueError(f"LQR weight Q[0][0]={q11!r} must be > 0 (the position error must be weighted)")
    p2 = math.sqrt(r * q11)
    p3 = math.sqrt(r * (q22 + 2.0 * p2))
    p1 = p2 * p3 / r - q12
    if not (p1 > 0.0 and p1 * p3 > p2 * p2):
        raise ValueError(f"LQR weights Q={[[q11, q12], [q12, q22]]}, R={r!r}: the Riccati solution is not positive")
    k1, k2 = p2 / r, p3 / r
    # complex ``** 0.5`` is CPython's exp(log) power (a 1e-16 real part for a negative real); the
    # square root from IEEE sqrt is exact in form and the same everywhere
    disc = detmath.csqrt(complex(k2 * k2 - 4.0 * k1))
    poles = np.array([0.5 * (-k2 - disc), 0.5 * (-k2 + disc)])
    return np.array([k1, k2]), poles


def design_lqr_gain(q, r: float) -> dict:
    """LQR state feedback of "ct_lqr" on the per-axis error double integrator.

    ``e_dot = A e + B u``, ``A = [[0, 1], [0, 0]]``, ``B = [[0], [1]]``, ``e = [e1, e2]``,
    ``u = -K e`` minimising ``int e'Q e + u'R u``; solved by ``control.lqr``.  ``q``:
    the diagonal of Q (2 values) or the full 2x2 Q.  For ``Q = diag(q1, q2)`` the
    solution is ``K = [sqrt(q1/r), sqrt(q2/r + 2 sqrt(q1/r))]``; the default
    ``Q = diag(4, 0), R = 1`` gives ``K = [2, 2]`` (poles -1 +- 1j), the linear part
    of Eq (44) -- the same error dynamics e1'' + 2 e1' + 2 e1 = 0 as SM off the
    switching term, so the comparison isolates the switching term / estimator.

    Returns
    -------
    dict
        ``{"K": (2,), "Q": (2, 2), "R": float, "poles": (2,) complex}``.
    """
    qa = np.asarray(q, dtype=np.float64)
    Q = np.diag(qa.reshape(-1)) if qa.size == 2 else qa.reshape(2, 2)
    r = float(r)
    if not (np.all(np.isfinite(Q)) and math.isfinite(r) and r > 0):
        raise ValueError(f"LQR weights Q={Q.tolist()}, R={r!r} must be finite with R > 0")
    # smallest eigenvalue of the symmetric part, in closed form (np.linalg runs on CPU-selected kernels)
    a, b, c = Q[0, 0], 0.5 * (Q[0, 1] + Q[1, 0]), Q[1, 1]
    if 0.5 * (a + c) - detmath.hypot(0.5 * (a - c), b) < -1e-12:
        raise ValueError(f"LQR weight Q={Q.tolist()} must be positive semidefinite")
    K, E = _lqr(tuple(Q.ravel().tolist()), r)
    return {"K": K.copy(), "Q": Q, "R": r, "poles": E.copy()}


def design_integral_gain(eta: float, centres) -> np.ndarray:
    """Integral gain k_I of "sm_int" (SM + integral action): ``k_I = eta |psi(0)|^2`` on each axis, 1/s.

    Construction: SM plus AFHSM's estimator with the fuzzy basis replaced by the
    constant ``psi0 = psi(S1 = 0, S2 = 0)`` (:func:`afhsm.physics.fuzzy.fuzzy_basis`).  Then
    ``lambda_hat_i = psi0 . Lambda_i`` and ``Lambda_i_dot = eta psi0 S2_i`` give
    ``lambda_hat_i = eta |psi0|^2 int S2_i dt``: a plain integral of S2.  Why this and
    not a PI sliding surface: the basis is a softmax of the scalar ``z = c . e``
    (:func:`afhsm.physics.fuzzy.basis_values`), and the millimetre errors of these runs keep ``z``
    near 0 (``control.membership_scaling: none``), so AFHSM's estimator is close to
    this integral; "sm_int" asks what AFHSM adds over that, with everything else equal
    (the same eta, centres, update sign and rate, and the same switching-gain rule:
    an integral of S2 estimates a constant Lambda*, so its Lyapunov condition is
    AFHSM's Eq (55), ``gamma = margin x half the range of lambda_o``).

    Parameters
    ----------
    eta : float
        Adaptation rate of the update law, 1/s^2 (``control.adaptation_rate``), >= 0.
    centres : array_like, shape (6,)
        Membership centres of Eq (64).

    Returns
    -------
    ndarray, shape (3,)
    """
    eta = float(eta)
    if not (math.isfinite(eta) and eta >= 0):
        raise ValueError(f"adaptation rate eta={eta!r} must be finite and >= 0")
    psi0 = fuzzy_basis(np.zeros(3), np.zeros(3), centres)  # the constant the construction fixes
    sq = 0.0
    for v in psi0.tolist():  # a fixed summation order (np.dot may reach CPU-selected BLAS kernels)
        sq += v * v
    return np.full(3, eta * sq)
