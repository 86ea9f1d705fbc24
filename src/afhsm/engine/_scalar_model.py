"""The model's primitives (:mod:`afhsm.physics.model`) with the plant constants as scalars instead of
the q array, formula for formula, for the lane kernels: inside a lane loop a read of q could be a read
of the buffer being written, and a lane holds no (4, 3) array T(w).

* :func:`offdiag_s`, :func:`coriolis_s`, :func:`solve_s`, :func:`friction_row`, :func:`friction_lane`:
  the a priori pass on sample lanes (:mod:`afhsm.engine._design_lanes`);
* :func:`friction_entries`, :func:`plant_accel`: the closed loop on lanes (:mod:`afhsm.engine._lane_loop`,
  :mod:`afhsm.engine._lane_ops`).

Each is compiled ``inline="always"`` with the options of the kernel it came from, so that the lane
loops calling it hold no call (``tests/test_design_lanes.py``, ``tests/test_lanes.py`` compare the
kernels' bits with the scalar references).
"""

from __future__ import annotations

from numba import njit

from ..numerics._numba_cache import CACHE
from ..physics.model import sgn_regularised


@njit(cache=CACHE, inline="always")
def offdiag_s(m2l, s, c):
    """:func:`afhsm.physics.model.inertia_offdiag` with ``m2l = q[Q_M2L]``."""
    return m2l * (s + c), m2l * (s - c)


@njit(cache=CACHE, inline="always")
def coriolis_s(m2l, s, c, thdot):
    """:func:`afhsm.physics.model.coriolis_times_wdot` with ``m2l = q[Q_M2L]``."""
    return m2l * thdot * (c - s) * thdot, m2l * thdot * (s + c) * thdot


@njit(cache=CACHE, inline="always")
def solve_s(iM, isch, a, b, q0, q1, q2):
    """:func:`afhsm.physics.model.solve_inertia` with ``iM = q[Q_INVM]``, ``isch = q[Q_INVSCHUR]``."""
    u2 = (q2 - (a * q0 + b * q1) * iM) * isch
    return (q0 - a * u2) * iM, (q1 - b * u2) * iM, u2


@njit(cache=CACHE, inline="always")
def friction_row(t0, t1, t2, v0, v1, v2, ir, fw, eps):
    """One wheel's term of :func:`afhsm.physics.model.friction_generalised`: sgn(T_i . v / r) f_i."""
    return sgn_regularised((t0 * v0 + t1 * v1 + t2 * v2) * ir, eps) * fw


@njit(cache=CACHE, inline="always")
def friction_lane(s, c, h, ir, v0, v1, v2, fa, fb, fc, fd, eps):
    """:func:`afhsm.physics.model.friction_generalised` with T(w) (:func:`afhsm.physics.model.input_rows`) written
    out entry by entry, term for term in the same order (a lane holds no (4, 3) array);
    ``fa..fd`` the wheels' friction coefficients."""
    t00, t01 = -c + s, -c - s
    t10, t11 = -c - s, c - s
    t20, t21 = c - s, c + s
    t30, t31 = c + s, -c + s
    t2 = -h
    f0 = friction_row(t00, t01, t2, v0, v1, v2, ir, fa, eps)
    f1 = friction_row(t10, t11, t2, v0, v1, v2, ir, fb, eps)
    f2 = friction_row(t20, t21, t2, v0, v1, v2, ir, fc, eps)
    f3 = friction_row(t30, t31, t2, v0, v1, v2, ir, fd, eps)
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


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def friction_entries(T00, T01, T10, T11, T20, T21, T30, T31, T2, v0, v1, v2, ir, f0, f1, f2, f3, eps):
    """:func:`afhsm.physics.model.friction_generalised` on scalars (T(w) by its entries, ``T[i, 2] = T2``)."""
    o0 = 0.0
    o1 = 0.0
    o2 = 0.0
    fi = sgn_regularised((T00 * v0 + T01 * v1 + T2 * v2) * ir, eps) * f0
    o0 += T00 * fi
    o1 += T01 * fi
    o2 += T2 * fi
    fi = sgn_regularised((T10 * v0 + T11 * v1 + T2 * v2) * ir, eps) * f1
    o0 += T10 * fi
    o1 += T11 * fi
    o2 += T2 * fi
    fi = sgn_regularised((T20 * v0 + T21 * v1 + T2 * v2) * ir, eps) * f2
    o0 += T20 * fi
    o1 += T21 * fi
    o2 += T2 * fi
    fi = sgn_regularised((T30 * v0 + T31 * v1 + T2 * v2) * ir, eps) * f3
    o0 += T30 * fi
    o1 += T31 * fi
    o2 += T2 * fi
    return o0, o1, o2


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def plant_accel(m2l, h, im, isc, ir, s, c, x0, x1, x2, x3, x4, x5, w0, w1, w2, w3, d0, d1, d2, f0, f1, f2, f3, eps, ws):
    """:func:`afhsm.physics.model.plant_accel_sc` on scalars: w_ddot of the plant (constants m2 l, h, 1/M, 1/Schur,
    1/r) at x with wheel torques w0..w3 and disturbance d0..d2; ``s, c`` = sin, cos of x2."""
    # T(w), Eq (5) (model.input_rows)
    T00 = -c + s
    T01 = -c - s
    T10 = -c - s
    T11 = c - s
    T20 = c - s
    T21 = c + s
    T30 = c + s
    T31 = -c + s
    T2 = -h
    a = m2l * (s + c)  # model.inertia_offdiag
    b = m2l * (s - c)
    cw0 = m2l * x5 * (c - s) * x5  # model.coriolis_times_wdot
    cw1 = m2l * x5 * (s + c) * x5
    # the velocities the friction reads (w_dot, or w itself under ws != 0) selected, so that numba
    # inlines friction_entries once (the same values as a call in each branch)
    v0, v1, v2 = (x3, x4, x5) if ws == 0 else (x0, x1, x2)
    fr0, fr1, fr2 = friction_entries(T00, T01, T10, T11, T20, T21, T30, T31, T2, v0, v1, v2, ir, f0, f1, f2, f3, eps)
    q0 = d0 - cw0 - fr0
    q1 = d1 - cw1 - fr1
    q2 = d2 - fr2
    ti = w0 * ir
    q0 += T00 * ti
    q1 += T01 * ti
    q2 += T2 * ti
    ti = w1 * ir
    q0 += T10 * ti
    q1 += T11 * ti
    q2 += T2 * ti
    ti = w2 * ir
    q0 += T20 * ti
    q1 += T21 * ti
    q2 += T2 * ti
    ti = w3 * ir
    q0 += T30 * ti
    q1 += T31 * ti
    q2 += T2 * ti
    u2 = (q2 - (a * q0 + b * q1) * im) * isc  # model.solve_inertia
    return (q0 - a * u2) * im, (q1 - b * u2) * im, u2
