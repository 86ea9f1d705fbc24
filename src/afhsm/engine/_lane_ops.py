"""The closed loop on lanes, its pieces: the lane width and chunk (:data:`LANE_WIDTH`, :data:`CHUNK`,
:func:`lanes_for`), :mod:`afhsm.numerics.detmath` compiled inline (:data:`detmath_inline`), and the
steps of a control step that :func:`afhsm.engine._lane_loop.run_lanes` inlines: the update law
(:func:`update7`), the fuzzy estimate's dot product (:func:`dot7`), one axis of the control law
(:func:`law`), one RK4 stage on every lane (:func:`accel_lanes`, the plant of
:func:`afhsm.engine._scalar_model.plant_accel`), the disturbance rotation (:func:`rotate`) and the
lane rows (:func:`rows3`, :func:`rows4`, :func:`rows7`, :func:`copy_row`).  Each is compiled
``inline="always"`` with the loop's options (no fast-math, ``error_model="numpy"``), so that a loop
over lanes holds no call.
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import njit

from ..numerics import detmath
from ..numerics._numba_cache import CACHE
from ..physics.model import (
    Q_H,
    Q_INVM,
    Q_INVR,
    Q_INVSCHUR,
    Q_M2L,
)
from ._scalar_model import plant_accel

#: lanes are padded to a multiple of this (float64 per AVX-512 register)
LANE_WIDTH = 8


#: runs per lane chunk: the chunk's state stays in the first-level cache
CHUNK = 32


def lanes_for(n: int) -> int:
    """The lane count of a chunk of ``n`` runs: ``n`` rounded up to a multiple of :data:`LANE_WIDTH`."""
    return -(-int(n) // LANE_WIDTH) * LANE_WIDTH


def _inline_detmath():
    """:mod:`afhsm.numerics.detmath`'s source executed again (:func:`afhsm.numerics.detmath.pure_python`) with every
    function compiled ``inline="always"``: the same operations in the same order (the same bits, which
    the tests compare), but inlined into the caller's loop instead of called, so that LLVM can
    vectorise a loop over lanes that evaluates one (``exp`` of the fuzzy basis)."""
    mod = detmath.pure_python()
    for name, value in list(vars(mod).items()):
        if isinstance(value, types.FunctionType) and value.__module__ == mod.__name__:
            if name in ("pure_python", "csqrt", "logspace") or name.startswith("v"):
                continue
            setattr(mod, name, njit(inline="always", fastmath=False, error_model="numpy")(value))
    return mod


#: :mod:`afhsm.numerics.detmath` with every function compiled inline, the lane loops' one copy
detmath_inline = _inline_detmath()
_tanh = detmath_inline.tanh


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def update7(LAM, m, l, g, p0, p1, p2, p3, p4, p5, p6):
    """Lambda_i += g psi of lane l, Lambda_i in rows m .. m + 6 (the update law, in the single-run order)."""
    LAM[m, l] += g * p0
    LAM[m + 1, l] += g * p1
    LAM[m + 2, l] += g * p2
    LAM[m + 3, l] += g * p3
    LAM[m + 4, l] += g * p4
    LAM[m + 5, l] += g * p5
    LAM[m + 6, l] += g * p6


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def dot7(v0, v1, v2, v3, v4, v5, v6, LAM, m, l):
    """psi . Lambda_i of Eq (32) for lane l, Lambda_i in rows m .. m + 6 (the single-run order)."""
    lh = 0.0
    lh += v0 * LAM[m, l]
    lh += v1 * LAM[m + 1, l]
    lh += v2 * LAM[m + 2, l]
    lh += v3 * LAM[m + 3, l]
    lh += v4 * LAM[m + 4, l]
    lh += v5 * LAM[m + 5, l]
    lh += v6 * LAM[m + 6, l]
    return lh


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def law(ikind, e1, e2, s2, lh, p, wdd, g, phi, k1, v, lq0, lq1):
    """tau_w of one axis (controllers.control_sc, Eq 44 and the baselines' terms)."""
    if ikind == 4:  # computed torque
        return -lq0 * e1 - lq1 * e2 - p + wdd
    if ikind == 3:  # super-twisting
        sg = (s2 > 0.0) - (s2 < 0.0)
        sw = k1 * math.sqrt(abs(s2)) * sg - v
    else:
        if phi > 0.0:
            sw = g * _tanh(s2 / phi)
        else:
            sw = g * ((s2 > 0.0) - (s2 < 0.0))
    return -e1 - e2 - s2 - sw - lh - p + wdd


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def accel_lanes(QT, XA, SN, CS, TW, D, A, L, f0, f1, f2, f3, eps, ws):
    """One RK4 stage on every lane: A[:, l] = w_ddot at XA[:, l] (kernel._deriv_sc's accelerations).

    Inlined with the loop inside, so that its array arguments are bound (reference-counted) once per
    stage, not once per lane, and the loop over lanes holds nothing but the arithmetic."""
    tw0, tw1, tw2, tw3 = TW
    for l in range(L):
        a0, a1, a2 = plant_accel(
            QT[Q_M2L, l],
            QT[Q_H, l],
            QT[Q_INVM, l],
            QT[Q_INVSCHUR, l],
            QT[Q_INVR, l],
            SN[l],
            CS[l],
            XA[0, l],
            XA[1, l],
            XA[2, l],
            XA[3, l],
            XA[4, l],
            XA[5, l],
            tw0[l],
            tw1[l],
            tw2[l],
            tw3[l],
            D[0, l],
            D[1, l],
            D[2, l],
            f0,
            f1,
            f2,
            f3,
            eps,
            ws,
        )
        A[0, l] = a0
        A[1, l] = a1
        A[2, l] = a2


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def rotate(ph_s, ph_c, rot_s, rot_c, bias, amp, dm, d1, L):
    """kernel._advance_phase twice on every lane (one axis): delta at the half step into dm, at the
    end of the step into d1."""
    for l in range(L):
        sv = ph_s[l] * rot_c[l] + ph_c[l] * rot_s[l]
        ph_c[l] = ph_c[l] * rot_c[l] - ph_s[l] * rot_s[l]
        ph_s[l] = sv
        dm[l] = bias[l] + amp[l] * sv
        sv = ph_s[l] * rot_c[l] + ph_c[l] * rot_s[l]
        ph_c[l] = ph_c[l] * rot_c[l] - ph_s[l] * rot_s[l]
        ph_s[l] = sv
        d1[l] = bias[l] + amp[l] * sv


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def rows3(L):
    """Three rows of L lanes, each an allocation of its own: LLVM then knows that a loop over lanes
    writing them needs no test of overlap between them (rows of one 2-D array have a run-time stride)."""
    return np.empty(L), np.empty(L), np.empty(L)


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def rows4(L):
    return np.empty(L), np.empty(L), np.empty(L), np.empty(L)


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def rows7(L):
    return np.empty(L), np.empty(L), np.empty(L), np.empty(L), np.empty(L), np.empty(L), np.empty(L)


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def copy_row(src, dst, L):
    for l in range(L):
        dst[l] = src[l]
