"""Desired trajectories w_d(t) = [x_d, y_d, theta_d] (paper Sec 4.3, Eq 12).

The paper builds (x_d, y_d) as cubic splines through the waypoints of Tables 3
and 5 but states neither the time parameterisation nor theta_d.  Choices made
here (config ``trajectory``, all marked as assumptions there):

* **time**: waypoint k is reached at ``t_k = s_k / speed`` where ``s_k`` is the
  cumulative chord length, i.e. a mean speed ``speed``; an explicit scenario
  ``duration`` rescales the knots;
* **rest to rest**: ``x_d(t), y_d(t)`` are *clamped* cubic splines in time
  (``w_d_dot = 0`` at both ends), so the robot, which starts at rest (Tables 4, 6),
  is asked to start and end at rest;
* **heading** ``"tangent"``: theta_d is a clamped cubic spline through the path
  tangent angle at every waypoint (the first / last chord direction at the ends,
  where the speed is zero), unwrapped; ``"constant"``: theta_d = heading_deg;
* **hold** ``hold_s``: after the last waypoint the reference stays at rest at it for
  ``hold_s`` seconds (``t_final = duration + hold_s``), so the robot settles before
  it is judged and an error that still grows at the end is visible.  The reference is
  C^2 on [0, duration]; at ``duration`` its acceleration steps to zero (a clamped
  cubic spline arrives at rest with a finite deceleration), a step the controllers'
  feedforward term w_d_ddot (Eq 44) sees once.

Everything is C^2 with analytic first and second derivatives of the cubic pieces (no finite
differences).  The splines are the project's own (:class:`ClampedCubicSpline`): SciPy's
``CubicSpline`` solves its system through LAPACK / BLAS kernels chosen by CPU, which made an
aarch64 run differ from the first sample of ``w_d_dot`` on; here the tridiagonal system is
solved by the Thomas algorithm in a fixed order of IEEE operations, and the tangent headings
and chords come from :mod:`afhsm.numerics.detmath`.  The result agrees with SciPy's to about 1e-15
relative (``tests/test_detmath_wiring.py``).
"""

from __future__ import annotations

import math

import numpy as np

from ..numerics import detmath

__all__ = ["ClampedCubicSpline", "DesiredTrajectory", "run_seconds"]


class ClampedCubicSpline:
    """Cubic spline interpolant with zero first derivative at both ends, in fixed-order arithmetic.

    The same interpolant as ``scipy.interpolate.CubicSpline(x, y, bc_type="clamped", axis=0)``
    (the same pieces in the same layout), computed without LAPACK, BLAS or ``np.linalg``: the
    knot slopes ``m`` solve, for ``i = 1 .. K-2``,

    ``dx[i] m[i-1] + 2 (dx[i-1] + dx[i]) m[i] + dx[i-1] m[i+1] = 3 (dx[i] d[i-1] + dx[i-1] d[i])``

    (``dx[i] = x[i+1] - x[i]``, ``d[i]`` the chord slope of piece ``i``; SciPy's rows) with
    ``m[0] = m[K-1] = 0``.  The matrix is strictly diagonally dominant, so the Thomas algorithm
    (elimination without pivoting, a forward and a backward sweep) is stable; every operation is
    an IEEE ``+ - * /`` in an order fixed here, so the bits are the same on every CPU.  The pieces
    are SciPy's Hermite form: ``c[0] = t / dx``, ``c[1] = (d - m[:-1]) / dx - t``, ``c[2] = m[:-1]``,
    ``c[3] = y[:-1]`` with ``t = (m[:-1] + m[1:] - 2 d) / dx``.

    Parameters
    ----------
    x : array_like, shape (K,)
        Strictly increasing breaks, K >= 2.
    y : array_like, shape (K,) or (K, n)
        Values at the breaks (one column per interpolated coordinate).

    Attributes
    ----------
    x : ndarray, shape (K,)
        The breaks.
    c : ndarray, shape (4, K-1) + y.shape[1:]
        Coefficients of the pieces, highest power first (SciPy's ``PPoly`` layout, which
        :func:`afhsm.engine._design.sample_trajectory` reads).

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.physics.trajectory import ClampedCubicSpline
    >>> sp = ClampedCubicSpline([0.0, 1.0, 2.0], [0.0, 1.0, 0.0])
    >>> sp(np.array([0.0, 1.0, 2.0])).tolist(), sp(np.array([0.0, 2.0]), 1).tolist()
    ([0.0, 1.0, 0.0], [0.0, 0.0])
    """

    def __init__(self, x, y):
        x = np.ascontiguousarray(x, dtype=np.float64)
        y = np.ascontiguousarray(y, dtype=np.float64)
        if x.ndim != 1 or x.shape[0] < 2:
            raise ValueError(f"ClampedCubicSpline: x must be 1-D with >= 2 breaks, got shape {x.shape}")
        if y.shape[:1] != x.shape:
            raise ValueError(f"ClampedCubicSpline: y of shape {y.shape} does not match x of shape {x.shape}")
        dx = np.diff(x)
        if not np.all(dx > 0):
            i = int(np.argmax(~(dx > 0)))
            raise ValueError(
                f"ClampedCubicSpline: breaks must increase strictly, x[{i}]={float(x[i])!r} >= x[{i + 1}]={float(x[i + 1])!r}"
            )
        if not np.all(np.isfinite(y)):
            raise ValueError("ClampedCubicSpline: y must be finite")
        K = x.shape[0]
        dxr = dx.reshape((K - 1,) + (1,) * (y.ndim - 1))
        d = (y[1:] - y[:-1]) / dxr  # chord slopes (elementwise IEEE: the same bits everywhere)
        m = np.zeros_like(y)  # knot slopes; clamped: m[0] = m[K-1] = 0
        if K > 2:
            # Thomas algorithm on rows 1 .. K-2 (m[0] = m[K-1] = 0 drop out of the first and last rows)
            cp = np.empty(K - 1)  # modified super-diagonal
            dp = np.empty_like(y)  # modified right-hand side
            for i in range(1, K - 1):
                lo, di, up = dx[i], 2.0 * (dx[i - 1] + dx[i]), dx[i - 1]
                rhs = 3.0 * (dx[i] * d[i - 1] + dx[i - 1] * d[i])
                if i == 1:
                    w = di
                    dp[i] = rhs / w
                else:
                    w = di - lo * cp[i - 1]
                    dp[i] = (rhs - lo * dp[i - 1]) / w
                cp[i] = up / w
            m[K - 2] = dp[K - 2]
            for i in range(K - 3, 0, -1):
                m[i] = dp[i] - cp[i] * m[i + 1]
        t = (m[:-1] + m[1:] - 2.0 * d) / dxr
        c = np.empty((4, K - 1) + y.shape[1:])
        c[0] = t / dxr
        c[1] = (d - m[:-1]) / dxr - t
        c[2] = m[:-1]
        c[3] = y[:-1]
        self.x = x
        self.c = c

    def __call__(self, t, nu: int = 0) -> np.ndarray:
        """The interpolant (nu=0) or its first or second derivative (nu=1, 2) at times t.

        Piece ``i`` holds ``x[i] <= t < x[i+1]`` (the last piece also ``t >= x[K-1]``, the first
        ``t < x[0]``: extrapolation by the end pieces), evaluated by Horner's scheme in the order of
        :func:`afhsm.engine._design.cubic_at`, so both give the same bits.

        Parameters
        ----------
        t : array_like, shape (n,)
        nu : {0, 1, 2}

        Returns
        -------
        ndarray, shape (n,) + y.shape[1:]
        """
        if nu not in (0, 1, 2):
            raise ValueError(f"ClampedCubicSpline: derivative order nu={nu!r}; expected 0, 1 or 2")
        t = np.asarray(t, dtype=np.float64)
        K = self.x.shape[0]
        seg = np.clip(np.searchsorted(self.x, t, side="right") - 1, 0, K - 2)
        h = t - self.x[seg]
        if self.c.ndim > 2:
            h = h.reshape(h.shape + (1,) * (self.c.ndim - 2))
        c3, c2, c1, c0 = self.c[0][seg], self.c[1][seg], self.c[2][seg], self.c[3][seg]
        if nu == 0:
            return ((c3 * h + c2) * h + c1) * h + c0
        if nu == 1:
            return (3.0 * c3 * h + 2.0 * c2) * h + c1
        return 6.0 * c3 * h + 2.0 * c2


def _arc_and_duration(wp: np.ndarray, speed: float, duration, interpreted: bool = False) -> tuple[np.ndarray, float]:
    """The time rule: cumulative chord length ``s`` (K,) of the waypoints ``wp`` (K, 2) and the
    time ``T`` to the last one, ``s[-1] / speed`` or the explicit ``duration``.

    ``interpreted``: the chords by detmath's own source run by the interpreter
    (:func:`afhsm.numerics.detmath.interpreted`), the same bits without starting numba: for
    :func:`run_seconds`, which every validation of a configuration calls."""
    d = np.diff(wp, axis=0)
    if interpreted:
        hypot = detmath.interpreted().hypot
        chord = np.array([hypot(float(dx), float(dy)) for dx, dy in d], dtype=np.float64)
    else:
        chord = detmath.vhypot(*d.T)  # IEEE arithmetic, not NumPy's CPU-dispatched loop
    if np.any(chord <= 0):
        i = int(np.argmax(chord <= 0)) + 1
        raise ValueError(f"waypoint {i} = {wp[i].tolist()} repeats waypoint {i - 1}")
    s = np.concatenate([[0.0], np.cumsum(chord)])
    T = s[-1] / speed if duration is None else float(duration)
    if not (math.isfinite(T) and T > 0):
        raise ValueError(f"duration={duration!r} must be a finite number > 0")
    return s, T


def _config_arguments(cfg: dict, scenario: str) -> dict:
    """The :class:`DesiredTrajectory` arguments of ``cfg['scenarios'][scenario]``."""
    try:
        sc = cfg["scenarios"][scenario]
    except KeyError:
        raise ValueError(f"unknown scenario {scenario!r}; config has {sorted(cfg['scenarios'])}") from None
    tr = cfg["trajectory"]
    return dict(
        waypoints=sc["waypoints"],
        speed=float(tr["speed"]),
        heading=tr["heading"],
        heading_deg=float(tr["heading_deg"]),
        duration=sc.get("duration"),
        hold_s=float(tr.get("hold_s", 0.0)),
    )


def run_seconds(cfg: dict, scenario: str) -> float:
    """Length of one run of ``scenario``: ``DesiredTrajectory.from_config(cfg, scenario).t_final``
    (the time to the last waypoint plus the hold) by the same rule, without building the splines.

    Parameters
    ----------
    cfg : dict
        A configuration with ``scenarios`` and ``trajectory`` sections.
    scenario : str
        A key of ``cfg['scenarios']``.

    Returns
    -------
    float
        Seconds of simulated time.

    Raises
    ------
    ValueError
        An unknown scenario, repeated waypoints or a non-positive duration.

    Examples
    --------
    The paper's triangle: 141.4 m at 1 m/s, then the 10 s hold:

    >>> import afhsm
    >>> round(run_seconds(afhsm.default_config(), "triangle"), 4)
    151.4214
    """
    kw = _config_arguments(cfg, scenario)
    wp = np.array(kw["waypoints"], dtype=np.float64)
    _, T = _arc_and_duration(wp, kw["speed"], kw["duration"], interpreted=True)
    return float(T) + kw["hold_s"]


class DesiredTrajectory:
    """C^2 desired trajectory through planar waypoints.

    Parameters
    ----------
    waypoints : array_like, shape (K, 2)
        Waypoints (x, y) in m, K >= 2, consecutive points distinct.
    speed : float
        Mean speed along the chord polygon, m/s (> 0).
    heading : {"tangent", "constant"}
        How theta_d is built (see module docstring).
    heading_deg : float
        Constant heading for ``heading="constant"``, degrees.
    duration : float, optional
        Time to the last waypoint in s; default ``chord length / speed``.
    hold_s : float
        Rest at the last waypoint after ``duration``, s (>= 0).

    Attributes
    ----------
    knots : ndarray, shape (K,)
        Times at which the waypoints are reached, s.
    duration : float
        Time at which the last waypoint is reached, s.
    hold_s : float
        Hold at the last waypoint, s.
    t_final : float
        End of the run, ``duration + hold_s``, s.
    length : float
        Chord length of the waypoint polygon, m.

    Raises
    ------
    ValueError
        Waypoints not of shape (K, 2) with K >= 2, a non-finite or repeated waypoint, or
        ``speed``, ``duration``, ``hold_s`` or ``heading`` out of range.

    See Also
    --------
    from_config : from a scenario of the configuration.
    afhsm.engine.simulate.Setup : samples it at the control instants.

    Examples
    --------
    An L-shaped path reached in 12 s, then held for 2 s:

    >>> tr = DesiredTrajectory([[0, 0], [4, 0], [4, 4]], duration=12.0, hold_s=2.0)
    >>> tr.knots.tolist(), tr.duration, tr.t_final, tr.length
    ([0.0, 6.0, 12.0], 12.0, 14.0, 8.0)
    >>> tr([0.0, 6.0, 13.0]).round(4)
    array([[0.    , 0.    , 0.    ],
           [4.    , 0.    , 0.7854],
           [4.    , 4.    , 1.5708]])
    >>> tr.sample([0.0, 6.0]).shape
    (2, 9)
    """

    def __init__(self, waypoints, speed=1.0, heading="tangent", heading_deg=0.0, duration=None, hold_s=0.0):
        try:
            wp = np.array(waypoints, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"waypoints={waypoints!r} is not an array of [x, y] numbers") from None
        if wp.ndim != 2 or wp.shape[1] != 2:
            raise ValueError(f"waypoints must have shape (K, 2), got {wp.shape}: {waypoints!r}")
        if wp.shape[0] < 2:
            raise ValueError(f"need at least two waypoints, got {wp.shape[0]}: {waypoints!r}")
        bad = np.argwhere(~np.isfinite(wp))
        if bad.size:
            i = int(bad[0, 0])
            raise ValueError(f"waypoint {i} = {waypoints[i]!r} is not finite")
        if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
            raise ValueError(f"speed={speed!r} must be a finite number > 0")
        if not (
            isinstance(hold_s, (int, float)) and not isinstance(hold_s, bool) and math.isfinite(hold_s) and hold_s >= 0
        ):
            raise ValueError(f"hold_s={hold_s!r} must be a finite number >= 0")
        if heading not in ("tangent", "constant"):
            raise ValueError(f"heading={heading!r}; expected 'tangent' or 'constant'")
        s, T = _arc_and_duration(wp, speed, duration)
        self.waypoints = wp
        self.knots = s / s[-1] * T
        self.duration = float(T)
        self.hold_s = float(hold_s)
        self.t_final = self.duration + self.hold_s
        self.length = float(s[-1])
        self._xy = ClampedCubicSpline(self.knots, wp)
        if heading == "tangent":
            v = self._xy(self.knots, 1)
            th = detmath.vatan2(v[:, 1], v[:, 0])
            d0, d1 = wp[1] - wp[0], wp[-1] - wp[-2]
            th[0] = detmath.atan2(float(d0[1]), float(d0[0]))
            th[-1] = detmath.atan2(float(d1[1]), float(d1[0]))
            th = np.unwrap(th)
        else:
            th = np.full(len(wp), math.radians(heading_deg))
        self.heading_knots = th
        self._th = ClampedCubicSpline(self.knots, th)

    @classmethod
    def from_config(cls, cfg: dict, scenario: str) -> DesiredTrajectory:
        """Build the trajectory of ``cfg['scenarios'][scenario]`` (with ``cfg['trajectory']``).

        Raises
        ------
        ValueError
            An unknown scenario, or arguments the constructor rejects.

        Examples
        --------
        >>> import afhsm
        >>> tr = DesiredTrajectory.from_config(afhsm.default_config(), "triangle")
        >>> round(tr.duration, 4), round(tr.t_final, 4), tr.knots.shape
        (141.4214, 151.4214, (11,))
        """
        return cls(**_config_arguments(cfg, scenario))

    def __call__(self, t, nu: int = 0) -> np.ndarray:
        """w_d (nu=0), w_d_dot (nu=1) or w_d_ddot (nu=2) at times t.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times in s; clipped to [0, duration] (the reference rests at the last
            waypoint during the hold and after it).
        nu : {0, 1, 2}

        Returns
        -------
        ndarray, shape (n, 3)
        """
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        tc = np.clip(t, 0.0, self.duration)
        out = np.empty((t.size, 3))
        out[:, :2] = self._xy(tc, nu)
        out[:, 2] = self._th(tc, nu)
        if nu > 0:
            out[(t < 0) | (t > self.duration)] = 0.0
        return out

    def sample(self, t) -> np.ndarray:
        """Stacked ``[w_d, w_d_dot, w_d_ddot]`` at times t, shape (n, 9)."""
        return np.hstack([self(t, 0), self(t, 1), self(t, 2)])
