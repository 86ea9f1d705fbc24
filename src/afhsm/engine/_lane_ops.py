"""The closed loop on lanes, its pieces: the lane width and chunk (:data:`LANE_WIDTH`, :data:`CHUNK`,
:func:`lanes_for`), :mod:`afhsm.numerics.detmath` compiled inline (:data:`detmath_inline`), and the
steps of a control step that :func:`afhsm.engine._lane_loop.run_lanes` inlines: the update law
(:func:`update7`), the fuzzy estimate's dot product (:func:`dot7`), one axis of the control law
(:func:`law`), one RK4 stage on every lane (:func:`accel_lanes`, the plant of
:func:`afhsm.engine._scalar_model.plant_accel`), the disturbance rotation (:func:`rotate`) and the
lane rows (:func:`rows3`, :func:`rows4`, :func:`rows7`, :func:`copy_row`), the heading's sine and cosine with selects
for branches (:func:`sincos_select`).  Each is compiled
``inline="always"`` with the loop's options (no fast-math, ``error_model="numpy"``), so that a loop
over lanes holds no call.
"""

from __future__ import annotations

import math
import types

import numpy as np
from llvmlite import ir
from numba import njit
from numba import types as nbtypes
from numba.extending import intrinsic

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


@intrinsic
def _bits_inline(typingctx, x):
    """detmath's ``_bits`` (the IEEE 754 bits of a float as an int64) as one LLVM ``bitcast``.

    numba lowers ``np.float64(x).view(np.int64)`` to a call of a compiled helper that LLVM inlines only
    after the loop vectoriser has run, and a call in a loop over lanes keeps the loop scalar."""

    def codegen(context, builder, sig, args):
        v = context.cast(builder, args[0], sig.args[0], nbtypes.float64)
        return builder.bitcast(v, ir.IntType(64))

    return nbtypes.int64(x), codegen


@intrinsic
def _from_bits_inline(typingctx, i):
    """detmath's ``_from_bits`` (the float whose bits are an int64) as one LLVM ``bitcast``."""

    def codegen(context, builder, sig, args):
        v = context.cast(builder, args[0], sig.args[0], nbtypes.int64)
        return builder.bitcast(v, ir.DoubleType())

    return nbtypes.float64(i), codegen


@intrinsic
def _int_inline(typingctx, x):
    """``int(x)`` as detmath uses it (a float truncated to an int64: LLVM's ``fptosi``, what numba's
    ``int`` of a float compiles to), without numba's call of its compiled ``int``; an integer is cast."""

    def codegen(context, builder, sig, args):
        if isinstance(sig.args[0], nbtypes.Float):
            v = context.cast(builder, args[0], sig.args[0], nbtypes.float64)
            return builder.fptosi(v, ir.IntType(64))
        return context.cast(builder, args[0], sig.args[0], nbtypes.int64)

    return nbtypes.int64(x), codegen


def _inline_detmath():
    """:mod:`afhsm.numerics.detmath`'s source executed again (:func:`afhsm.numerics.detmath.pure_python`) with every
    function compiled ``inline="always"``: the same operations in the same order (the same bits, which
    the tests compare), but inlined into the caller's loop instead of called, so that LLVM can
    vectorise a loop over lanes that evaluates one (``exp`` of the fuzzy basis, ``tanh`` of the law).

    Three exact operations are bound to LLVM instructions instead of numba's compiled helpers, which
    numba calls (LLVM inlines them only after its loop vectoriser, and a call keeps a loop scalar): the
    bits of a float and back (``_bits`` / ``_from_bits``: a ``bitcast``) and ``int`` of a float (the
    ``fptosi`` numba's ``int`` compiles to).  The arithmetic is detmath's, op for op."""
    mod = detmath.pure_python()
    for name, value in list(vars(mod).items()):
        if isinstance(value, types.FunctionType) and value.__module__ == mod.__name__:
            if name in ("pure_python", "csqrt", "logspace") or name.startswith("v"):
                continue
            setattr(mod, name, njit(inline="always", fastmath=False, error_model="numpy")(value))
    mod._bits = _bits_inline
    mod._from_bits = _from_bits_inline
    mod.int = _int_inline  # a module global: the compiled functions' ``int`` (the builtin stays Python's)
    return mod


#: :mod:`afhsm.numerics.detmath` with every function compiled inline, the lane loops' one copy
detmath_inline = _inline_detmath()
_tanh = detmath_inline.tanh
_rem_pio2 = detmath_inline._rem_pio2
_ksin = detmath_inline._ksin
_kcos = detmath_inline._kcos
_PIO4_HW = detmath_inline._PIO4_HW
_MEDIUM = detmath_inline._MEDIUM
_SIN_TINY = detmath_inline._SIN_TINY
_COS_TINY = detmath_inline._COS_TINY
_NAN = detmath_inline.NAN


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def sincos_select(x):
    """:func:`afhsm.numerics.detmath.sincos` with its branches as selects, for a loop over lanes.

    detmath's operations on every path (its kernels ``_ksin`` / ``_kcos``, its reduction ``_rem_pio2``,
    its thresholds), all evaluated, then the result selected: for ``|x| < pi/4`` the kernels at ``x``
    (``x`` itself and 1 below the tiny thresholds), NaN for ``|x| >= 2**20 pi/2``, inf and NaN, else the
    reduced kernels by quadrant as :func:`afhsm.numerics.detmath.sin` and :func:`~afhsm.numerics.detmath.cos`
    select them (sincos' four-way ``q = n & 3`` written as two selects and an exact negation each; the
    same values).  The same bits as ``detmath.sincos`` (``tests/test_lanes.py``); detmath's own branches
    and its quadrant switch keep a lane loop scalar."""
    ax = abs(x)
    n, y0, y1 = _rem_pio2(x)
    s = _ksin(y0, y1)
    c = _kcos(y0, y1)
    odd = (n & 1) == 1
    sv = c if odd else s
    sv = -sv if (n & 2) == 2 else sv
    cv = s if odd else c
    cv = -cv if ((n + 1) & 2) == 2 else cv
    s0 = x if ax < _SIN_TINY else _ksin(x, 0.0)
    c0 = 1.0 if ax < _COS_TINY else _kcos(x, 0.0)
    small = ax < _PIO4_HW
    sv = s0 if small else sv
    cv = c0 if small else cv
    inrange = small or ax < _MEDIUM
    return (sv if inrange else _NAN), (cv if inrange else _NAN)


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def _clip(v, clip, proj):
    """The projection of the update law: v limited to [-proj, proj] where ``clip``, else v."""
    w = proj if v > proj else (-proj if v < -proj else v)
    return w if clip else v


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def update7(F, m, l, g, p0, p1, p2, p3, p4, p5, p6, upd, clip, proj):
    """Lambda_i += g psi of lane l where ``upd``, then projected to [-proj, proj] where ``clip`` (the update
    law in the single-run order); Lambda_i in rows m .. m + 6 of the flat buffer F (row r of lane l at
    ``r * CHUNK + l``).  Branch-free: every lane computes, a select keeps its old value."""
    i = m * CHUNK + l
    v = F[i]
    F[i] = _clip(v + g * p0 if upd else v, clip, proj)
    i += CHUNK
    v = F[i]
    F[i] = _clip(v + g * p1 if upd else v, clip, proj)
    i += CHUNK
    v = F[i]
    F[i] = _clip(v + g * p2 if upd else v, clip, proj)
    i += CHUNK
    v = F[i]
    F[i] = _clip(v + g * p3 if upd else v, clip, proj)
    i += CHUNK
    v = F[i]
    F[i] = _clip(v + g * p4 if upd else v, clip, proj)
    i += CHUNK
    v = F[i]
    F[i] = _clip(v + g * p5 if upd else v, clip, proj)
    i += CHUNK
    v = F[i]
    F[i] = _clip(v + g * p6 if upd else v, clip, proj)


@njit(cache=CACHE, inline="always", fastmath=False, error_model="numpy")
def dot7(v0, v1, v2, v3, v4, v5, v6, F, m, l):
    """psi . Lambda_i of Eq (32) for lane l, Lambda_i in rows m .. m + 6 of the flat buffer F (the single-run order)."""
    i = m * CHUNK + l
    lh = 0.0
    lh += v0 * F[i]
    lh += v1 * F[i + CHUNK]
    lh += v2 * F[i + 2 * CHUNK]
    lh += v3 * F[i + 3 * CHUNK]
    lh += v4 * F[i + 4 * CHUNK]
    lh += v5 * F[i + 5 * CHUNK]
    lh += v6 * F[i + 6 * CHUNK]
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
