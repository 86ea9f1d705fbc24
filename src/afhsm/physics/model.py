"""Dynamic model of the four-Mecanum-wheel AMR, paper Eqs (1)-(10).

Generalised coordinates ``w = [x_w, y_w, theta_w]`` (m, m, rad), Eq (2).  The
equation of motion, Eq (1), is

    I(w) w_ddot + C(w, w_dot) w_dot + T(w)^T F f = T(w)^T tau + delta,

with ``tau = tau_wheel / r`` (Eq 9, N), Coulomb friction ``F f`` (Eqs 6-8) and
an external disturbance ``delta`` (Eq 10, N, N, N m).

The low-level functions prefixed ``_`` are numba kernels taking the parameter
vector ``p = [r, l, d, m1, m2, I1, I2, psi]`` (see :data:`PARAM_NAMES`); they are
the single implementation used both by the public NumPy functions below and by
the compiled closed-loop simulator (:mod:`afhsm.engine._kernel`).

Derived facts used in the code (checked in ``tests/test_model.py``):

* ``T(w)^T T(w) = diag(4, 4, 4 h^2)`` with ``h = sqrt(2) d sin(pi/4 - psi)``, so
  ``T`` has full column rank iff ``h != 0``;
* ``I(w) = [[M, 0, a], [0, M, b], [a, b, J]]`` with ``a^2 + b^2 = 2 m2^2 l^2``;
  it is solved in closed form through the Schur complement ``J - (a^2+b^2)/M``;
* ``C`` of Eq (4) equals ``theta_dot * dI/dtheta`` in its third column, which is
  exactly what the power balance ``d/dt(1/2 w_dot' I w_dot) = w_dot' T' tau``
  requires (``w_dot' (I_dot/2 - C) w_dot = 0``);
* Eq (7) maps ``w`` to the wheel speeds as ``zeta_dot = T(w) w / r``; as
  printed it multiplies the *positions*.  The derived model uses ``T(w) w_dot / r``
  (``wheel_speed="velocity"``); the printed form is kept as ``"eq7_printed"``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

import numpy as np
from numba import njit

from ..numerics import detmath
from ..numerics._numba_cache import CACHE

__all__ = [
    "PARAM_NAMES",
    "UNCERTAIN_PARAMS",
    "WHEEL_SPEED_MODES",
    "RobotParams",
    "inertia_matrix",
    "coriolis_matrix",
    "input_matrix",
    "wheel_speeds",
    "forward_dynamics",
]

PARAM_NAMES = ("r", "l", "d", "m1", "m2", "I1", "I2", "psi")
#: parameters perturbed in the plant, paper Sec 4.1
UNCERTAIN_PARAMS = ("d", "m2", "I2")
#: wheel-speed formula of Eq (7): derived (velocities) or as printed (positions)
WHEEL_SPEED_MODES = {"velocity": 0, "eq7_printed": 1}

# Rank test for T(w): its singular values are 2, 2 and 2|h| (h as above).
_MIN_SINGULAR_RATIO = 1e-6


# ----------------------------------------------------------------------------
# numba primitives
#   p: float64[8] = [r, l, d, m1, m2, I1, I2, psi]          (physical parameters)
#   q: float64[NQ] = derived_constants(p), constants of Eqs (3)-(5) computed once per run
# ----------------------------------------------------------------------------
Q_R, Q_M, Q_M2L, Q_J, Q_H, Q_INVM, Q_INVSCHUR, Q_INVR = range(8)
NQ = 8


@njit(cache=CACHE)
def derived_constants(p):
    """Constants of the model: q[NQ] (see the Q_* offsets)."""
    r, l, d, m1, m2, I1, I2, psi = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    mw = m1 + I1 / (r * r)
    k = detmath.sin(0.25 * math.pi - psi)
    q = np.empty(NQ)
    q[Q_R] = r
    q[Q_M] = 4.0 * mw + m2  # I11 = I22, Eq (3)
    q[Q_M2L] = m2 * l
    q[Q_J] = m2 * 2.0 * l * l + I2 + 8.0 * mw * d * d * k * k  # I33, Eq (3)
    q[Q_H] = math.sqrt(2.0) * d * k  # -T[i, 2], Eq (5)
    q[Q_INVM] = 1.0 / q[Q_M]
    # a^2 + b^2 = 2 (m2 l)^2 for all theta, so the Schur complement is constant
    q[Q_INVSCHUR] = 1.0 / (q[Q_J] - 2.0 * q[Q_M2L] * q[Q_M2L] / q[Q_M])
    q[Q_INVR] = 1.0 / r
    return q


@njit(cache=CACHE, inline="always")
def inertia_offdiag(q, s, c):
    """I13 = m2 (l sin + l cos), I23 = m2 (-l cos + l sin), Eq (3)."""
    return q[Q_M2L] * (s + c), q[Q_M2L] * (s - c)


@njit(cache=CACHE, inline="always")
def solve_inertia(q, a, b, q0, q1, q2):
    """Solve I(w) u = [q0, q1, q2] for I = [[M,0,a],[0,M,b],[a,b,J]] (Eq 3)."""
    iM = q[Q_INVM]
    u2 = (q2 - (a * q0 + b * q1) * iM) * q[Q_INVSCHUR]
    return (q0 - a * u2) * iM, (q1 - b * u2) * iM, u2


@njit(cache=CACHE, inline="always")
def coriolis_times_wdot(q, s, c, thdot):
    """C(w, w_dot) w_dot, Eq (4): only the third column of C is non-zero."""
    return q[Q_M2L] * thdot * (c - s) * thdot, q[Q_M2L] * thdot * (s + c) * thdot


@njit(cache=CACHE, inline="always")
def input_rows(s, c, h, out):
    """Fill out[4, 3] with T(w), Eq (5)."""
    out[0, 0] = -c + s
    out[0, 1] = -c - s
    out[1, 0] = -c - s
    out[1, 1] = c - s
    out[2, 0] = c - s
    out[2, 1] = c + s
    out[3, 0] = c + s
    out[3, 1] = -c + s
    for i in range(4):
        out[i, 2] = -h


@njit(cache=CACHE, inline="always")
def sgn_regularised(z, eps):
    """sgn of Eq (6), regularised as z / sqrt(z^2 + eps^2); exact sign if eps <= 0."""
    if eps > 0.0:
        return z / math.sqrt(z * z + eps * eps)
    return (z > 0.0) - (z < 0.0)


@njit(cache=CACHE, inline="always")
def friction_generalised(q, T, v0, v1, v2, f, eps):
    """T^T F f (Eqs 6-8) with zeta_dot = T v / r (Eq 7); returns 3 components.

    ``v`` is w_dot (derived) or w (Eq 7 as printed).
    """
    o0 = 0.0
    o1 = 0.0
    o2 = 0.0
    ir = q[Q_INVR]
    for i in range(4):
        fi = sgn_regularised((T[i, 0] * v0 + T[i, 1] * v1 + T[i, 2] * v2) * ir, eps) * f[i]
        o0 += T[i, 0] * fi
        o1 += T[i, 1] * fi
        o2 += T[i, 2] * fi
    return o0, o1, o2


@njit(cache=CACHE, inline="always")
def plant_accel(q, x, tau_wheel, delta, f, eps, ws_mode, T, out):
    """w_ddot from Eq (1) at state x = [w, w_dot]; writes out[3] and T = T(w).

    tau_wheel in N m (Eq 9 divides by r); delta in N, N, N m.
    """
    s, c = detmath.sincos(x[2])
    plant_accel_sc(q, x, tau_wheel, delta, f, eps, ws_mode, T, out, s, c)


@njit(cache=CACHE, inline="always")
def plant_accel_sc(q, x, tau_wheel, delta, f, eps, ws_mode, T, out, s, c):
    """:func:`plant_accel` with ``s, c`` = sin, cos of the heading x[2] given by the caller (the
    closed loop's first RK4 stage shares them with the control law at the same state)."""
    input_rows(s, c, q[Q_H], T)
    a, b = inertia_offdiag(q, s, c)
    cw0, cw1 = coriolis_times_wdot(q, s, c, x[5])
    if ws_mode == 0:
        fr0, fr1, fr2 = friction_generalised(q, T, x[3], x[4], x[5], f, eps)
    else:
        fr0, fr1, fr2 = friction_generalised(q, T, x[0], x[1], x[2], f, eps)
    ir = q[Q_INVR]
    q0 = delta[0] - cw0 - fr0
    q1 = delta[1] - cw1 - fr1
    q2 = delta[2] - fr2
    for i in range(4):
        ti = tau_wheel[i] * ir
        q0 += T[i, 0] * ti
        q1 += T[i, 1] * ti
        q2 += T[i, 2] * ti
    out[0], out[1], out[2] = solve_inertia(q, a, b, q0, q1, q2)


# ----------------------------------------------------------------------------
# Parameters
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class RobotParams:
    """Physical parameters of the AMR, SI units (paper Table 2).

    Every value is given: Table 2 is written once, in the ``robot`` section of
    ``config/config.yaml``, and is handed in where a configuration is loaded
    (:meth:`from_config`; :func:`afhsm.config.default_robot` for the default file).
    This module holds no copy of it and does not read the configuration.

    Parameters
    ----------
    r : float
        Wheel radius, m.
    l : float
        Distance from W to W1 (offset of the platform's centre of mass), m.
    d : float
        Distance from W to each wheel, m.
    m1, m2 : float
        Wheel and platform mass, kg.
    I1, I2 : float
        Wheel and platform moment of inertia, kg m^2.
    psi : float
        Roller angle of Eqs (3), (5), (7), rad.  Not given by the paper;
        ``psi = pi/4 (mod pi)`` makes T(w) rank-deficient and is rejected.

    Raises
    ------
    ValueError
        If a value is not finite, a length/mass/inertia is not positive
        (``l`` may be zero), or ``psi`` makes T(w) rank-deficient.

    See Also
    --------
    afhsm.config.default_robot : Table 2 from the default configuration.
    forward_dynamics : the equation of motion with these parameters.

    Examples
    --------
    >>> from afhsm.config import default_robot
    >>> p = default_robot()
    >>> p
    RobotParams(r=0.05, l=0.02, d=0.25, m1=0.35, m2=3.1, I1=0.000625, I2=0.032, psi=0.0)
    >>> p.as_array().shape, round(p.perturbed({"m2": 1.6}).m2, 6)
    ((8,), 4.96)
    >>> RobotParams(**{**p.to_dict(), "psi": 0.7853981633974483})
    Traceback (most recent call last):
    ...
    ValueError: RobotParams.psi=0.7853981633974483 rad (45 deg) makes T(w) rank-deficient: ...
    """

    r: float
    l: float
    d: float
    m1: float
    m2: float
    I1: float
    I2: float
    psi: float

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            try:
                fv = float(v)
            except (TypeError, ValueError):
                raise ValueError(f"RobotParams.{f.name}={v!r} is not a number") from None
            if not math.isfinite(fv):
                raise ValueError(f"RobotParams.{f.name}={v!r} is not finite")
            object.__setattr__(self, f.name, fv)
        for name in ("r", "d", "m1", "m2", "I1", "I2"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"RobotParams.{name}={getattr(self, name)!r} must be > 0")
        if self.l < 0.0:
            raise ValueError(f"RobotParams.l={self.l!r} must be >= 0")
        k = detmath.interpreted().sin(math.pi / 4 - self.psi)  # the same bits, no numba start (validation)
        if abs(k) < _MIN_SINGULAR_RATIO:
            raise ValueError(
                f"RobotParams.psi={self.psi!r} rad ({math.degrees(self.psi):.6g} deg) makes "
                f"T(w) rank-deficient: sqrt(2)*d*sin(pi/4 - psi) = {math.sqrt(2) * self.d * k:.3g}, "
                "the third column of Eq (5) vanishes and the heading is uncontrollable"
            )

    def as_array(self) -> np.ndarray:
        """Parameter vector ``[r, l, d, m1, m2, I1, I2, psi]``, shape (8,)."""
        return np.array([getattr(self, n) for n in PARAM_NAMES], dtype=np.float64)

    def perturbed(self, factors: dict[str, float]) -> RobotParams:
        """Copy with ``p -> p * factors[p]`` for the named uncertain parameters.

        Parameters
        ----------
        factors : dict of str to float
            Multipliers (dimensionless) keyed by names of :data:`UNCERTAIN_PARAMS`
            (``"d"``, ``"m2"``, ``"I2"``); a parameter not named keeps its value.

        Returns
        -------
        RobotParams
            The perturbed plant (validated like any other).

        Raises
        ------
        ValueError
            A name outside :data:`UNCERTAIN_PARAMS`, or a product the constructor rejects.

        Examples
        --------
        >>> from afhsm.config import default_robot
        >>> p = default_robot().perturbed({"d": 1.6, "I2": 0.4})
        >>> round(p.d, 6), round(p.I2, 6), p.m2
        (0.4, 0.0128, 3.1)
        >>> default_robot().perturbed({"r": 2.0})
        Traceback (most recent call last):
        ...
        ValueError: perturbed(): unknown uncertain parameter(s) ['r']
        """
        unknown = set(factors) - set(UNCERTAIN_PARAMS)
        if unknown:
            raise ValueError(f"perturbed(): unknown uncertain parameter(s) {sorted(unknown)}")
        return replace(self, **{k: getattr(self, k) * float(v) for k, v in factors.items()})

    @classmethod
    def from_config(cls, robot: dict) -> RobotParams:
        """From the ``robot`` section of the config (``psi_deg`` in degrees).

        Examples
        --------
        >>> import afhsm
        >>> RobotParams.from_config(afhsm.default_config()["robot"]).r
        0.05
        """
        vals = {k: robot[k] for k in ("r", "l", "d", "m1", "m2", "I1", "I2")}
        vals["psi"] = math.radians(float(robot["psi_deg"]))
        return cls(**vals)

    def to_dict(self) -> dict:
        return asdict(self)


def _p(params: RobotParams) -> np.ndarray:
    if not isinstance(params, RobotParams):
        raise TypeError(f"params must be RobotParams, got {type(params).__name__}")
    return params.as_array()


def _finite(name, value):
    arr = np.asarray(value, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}={value!r} is not finite")
    return arr


# ----------------------------------------------------------------------------
# Public NumPy API
# ----------------------------------------------------------------------------
def inertia_matrix(params: RobotParams, theta: float) -> np.ndarray:
    """Inertia matrix I(w), Eq (3), shape (3, 3), SI units (kg, kg m, kg m^2).

    Parameters
    ----------
    params : RobotParams
    theta : float
        Heading theta_w, rad.

    Returns
    -------
    ndarray, shape (3, 3)
        ``[[M, 0, a], [0, M, b], [a, b, J]]``: M in kg, a and b in kg m, J in kg m^2.

    Raises
    ------
    TypeError
        ``params`` is not a :class:`RobotParams`.
    ValueError
        ``theta`` is not finite.

    See Also
    --------
    coriolis_matrix, input_matrix, forward_dynamics

    Examples
    --------
    >>> from afhsm.config import default_robot
    >>> inertia_matrix(default_robot(), 0.0).round(4)
    array([[ 5.5   ,  0.    ,  0.062 ],
           [ 0.    ,  5.5   , -0.062 ],
           [ 0.062 , -0.062 ,  0.1845]])
    """
    q = derived_constants(_p(params))
    th = float(_finite("theta", theta))
    a, b = inertia_offdiag(q, *detmath.sincos(th))
    M, J = q[Q_M], q[Q_J]
    return np.array([[M, 0.0, a], [0.0, M, b], [a, b, J]])


def coriolis_matrix(params: RobotParams, theta: float, theta_dot: float) -> np.ndarray:
    """Coriolis and centripetal matrix C(w, w_dot), Eq (4), shape (3, 3).

    Parameters
    ----------
    params : RobotParams
    theta : float
        Heading, rad.
    theta_dot : float
        Heading rate, rad/s.

    Returns
    -------
    ndarray, shape (3, 3)
        Only the third column is non-zero (kg m/s): ``C w_dot`` is the centripetal force
        of the offset platform mass, N.

    Raises
    ------
    ValueError
        ``theta`` or ``theta_dot`` is not finite.

    See Also
    --------
    inertia_matrix, forward_dynamics

    Examples
    --------
    >>> from afhsm.config import default_robot
    >>> coriolis_matrix(default_robot(), 0.0, 1.0).round(4)
    array([[0.   , 0.   , 0.062],
           [0.   , 0.   , 0.062],
           [0.   , 0.   , 0.   ]])
    """
    theta = float(_finite("theta", theta))
    theta_dot = float(_finite("theta_dot", theta_dot))
    s, c = detmath.sincos(theta)
    C = np.zeros((3, 3))
    C[0, 2] = params.m2 * theta_dot * (params.l * c - params.l * s)
    C[1, 2] = params.m2 * theta_dot * (params.l * s + params.l * c)
    return C


def input_matrix(params: RobotParams, theta: float) -> np.ndarray:
    """Input transformation matrix T(w), Eq (5), shape (4, 3).

    Parameters
    ----------
    params : RobotParams
    theta : float
        Heading, rad.

    Returns
    -------
    ndarray, shape (4, 3)
        Dimensionless in its first two columns, m in the third (``-h``,
        ``h = sqrt(2) d sin(pi/4 - psi)``); ``T^T T = diag(4, 4, 4 h^2)``.

    Raises
    ------
    TypeError
        ``params`` is not a :class:`RobotParams`.
    ValueError
        ``theta`` is not finite.

    See Also
    --------
    wheel_speeds : Eq (7), ``T(w) w_dot / r``.

    Examples
    --------
    >>> from afhsm.config import default_robot
    >>> input_matrix(default_robot(), 0.0)
    array([[-1.  , -1.  , -0.25],
           [-1.  ,  1.  , -0.25],
           [ 1.  ,  1.  , -0.25],
           [ 1.  , -1.  , -0.25]])
    """
    q = derived_constants(_p(params))
    th = float(_finite("theta", theta))
    T = np.empty((4, 3))
    input_rows(*detmath.sincos(th), q[Q_H], T)
    return T


def wheel_speeds(params: RobotParams, w, w_dot, mode: str = "velocity") -> np.ndarray:
    """Wheel rotational speeds zeta_dot, Eq (7), rad/s, shape (4,).

    ``mode="velocity"`` (derived) uses ``T(w) w_dot / r``; ``"eq7_printed"``
    multiplies the positions ``w`` as Eq (7) is printed.

    Parameters
    ----------
    params : RobotParams
    w : array_like, shape (3,)
        Pose (m, m, rad).
    w_dot : array_like, shape (3,)
        Velocity (m/s, m/s, rad/s); not read with ``mode="eq7_printed"``.
    mode : {"velocity", "eq7_printed"}

    Returns
    -------
    ndarray, shape (4,)
        Wheel speeds, rad/s.

    Raises
    ------
    ValueError
        An unknown ``mode``, or a non-finite ``w`` / ``w_dot``.

    See Also
    --------
    input_matrix

    Examples
    --------
    1 m/s along x at heading 0 turns the wheels at 20 rad/s (r = 0.05 m):

    >>> from afhsm.config import default_robot
    >>> wheel_speeds(default_robot(), [0.0, 0.0, 0.0], [1.0, 0.0, 0.0])
    array([-20., -20.,  20.,  20.])
    """
    if mode not in WHEEL_SPEED_MODES:
        raise ValueError(f"wheel_speed mode={mode!r}; expected one of {sorted(WHEEL_SPEED_MODES)}")
    w = _finite("w", w)
    q = w if mode == "eq7_printed" else _finite("w_dot", w_dot)
    return np.sum(input_matrix(params, w[2]) * q, axis=1) / params.r  # T(w) q, Eq (7), without a BLAS kernel


def forward_dynamics(
    params: RobotParams,
    w,
    w_dot,
    tau_wheel,
    delta=(0.0, 0.0, 0.0),
    friction=(0.0, 0.0, 0.0, 0.0),
    smoothing_speed: float = 0.0,
    wheel_speed: str = "velocity",
) -> np.ndarray:
    """Generalised acceleration w_ddot from Eq (1), shape (3,).

    Parameters
    ----------
    params : RobotParams
    w, w_dot : array_like, shape (3,)
        Pose (m, m, rad) and velocity (m/s, m/s, rad/s).
    tau_wheel : array_like, shape (4,)
        Wheel torques, N m (Eq 9: tau = tau_wheel / r).
    delta : array_like, shape (3,)
        External disturbance, N, N, N m (Eq 10).
    friction : array_like, shape (4,)
        Coulomb friction magnitudes f_i, N (Eq 8).
    smoothing_speed : float
        ``sgn`` of Eq (6) is ``zeta_dot / sqrt(zeta_dot^2 + smoothing_speed^2)``;
        0 = exact sign.
    wheel_speed : {"velocity", "eq7_printed"}
        Wheel speeds in the friction term: from ``w_dot`` (derived) or, as Eq (7) is
        printed, from ``w`` (:func:`wheel_speeds`).

    Returns
    -------
    ndarray, shape (3,)
        w_ddot, m/s^2, m/s^2, rad/s^2.

    Raises
    ------
    TypeError
        ``params`` is not a :class:`RobotParams`.
    ValueError
        An unknown ``wheel_speed`` or a non-finite input.

    See Also
    --------
    inertia_matrix, coriolis_matrix, input_matrix : the terms of Eq (1).
    afhsm.simulate : the closed loop, which integrates this by RK4.

    Examples
    --------
    Equal torques on the four wheels turn the robot (the platform's offset ``l`` couples a little
    into x and y); a pattern in the null space of T^T moves nothing:

    >>> from afhsm.config import default_robot
    >>> forward_dynamics(default_robot(), [0, 0, 0], [0, 0, 0], [1.0, 1.0, 1.0, 1.0]).round(4)
    array([   1.2314,   -1.2314, -109.2406])
    >>> forward_dynamics(default_robot(), [0, 0, 0], [0, 0, 0], [0.5, -0.5, 0.5, -0.5])
    array([0., 0., 0.])
    """
    if wheel_speed not in WHEEL_SPEED_MODES:
        raise ValueError(f"wheel_speed={wheel_speed!r}; expected one of {sorted(WHEEL_SPEED_MODES)}")
    x = np.concatenate([_finite("w", w), _finite("w_dot", w_dot)]).astype(np.float64)
    tw = _finite("tau_wheel", tau_wheel).astype(np.float64).reshape(4)
    dl = _finite("delta", delta).astype(np.float64).reshape(3)
    fr = _finite("friction", friction).astype(np.float64).reshape(4)
    out = np.empty(3)
    plant_accel(
        derived_constants(_p(params)),
        x,
        tw,
        dl,
        fr,
        float(smoothing_speed),
        WHEEL_SPEED_MODES[wheel_speed],
        np.empty((4, 3)),
        out,
    )
    return out
