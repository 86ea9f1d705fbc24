"""Deterministic elementary functions: the same bits on every CPU, libm, target and architecture.

glibc's ``sin``, ``cos``, ``exp``, ``atan2`` ... pick FMA variants on CPUs that have FMA, other libms
(musl, macOS, ARM) differ again, and NumPy dispatches ``power``, ``exp``, ``sin`` ... to SIMD kernels by
CPU feature (``np.logspace`` gives another last bit on AVX-512 than on AVX2).  The functions
here are built from IEEE 754 ``+ - * /`` and ``sqrt`` only, which are correctly rounded and so give the
same bits everywhere, plus exact operations: comparisons, ``abs``, ``copysign``, truncation of a float to
an integer, and reading or writing the bits of a float (``_bits`` / ``_from_bits``, the exact
power-of-two scaling of ``frexp`` / ``ldexp``).  No FMA (numba without fastmath never contracts), no libm
call, no NumPy ufunc: ``tests/test_detmath.py`` checks the module's source for ``math.<f>`` other than
``sqrt`` / ``copysign`` and for NumPy ufuncs.  Every operation is written in a fixed order (Horner's
scheme; the two-part sums of fdlibm written out), so nothing is left to a compiler or a library.

One source, two evaluations: each function is plain Python, compiled by numba (``njit``, fastmath off,
``error_model='numpy'`` so that loops over it can vectorise; no division in it can be by zero, so the
model changes nothing).  The compiled functions and the same source run by the interpreter
(:func:`pure_python`: every helper undecorated too; a ``.py_func`` alone still calls compiled helpers)
give identical bits, and so do two numba targets (``generic`` and ``haswell``, in fresh processes); both
are tested.

Algorithms
----------
* ``exp``: fdlibm's ``e_exp.c`` (Cody–Waite reduction ``x = k ln2 + r`` with ln2 split in a 32-bit head,
  so ``k * ln2_hi`` is exact, and a tail; the degree-5 minimax rational form of ``exp(r)``, whose last
  two sums are kept exact here so that ``exp(r)`` is rounded once: 0.82 ulp in fdlibm, 0.75 here); results
  below ``2**-1022`` are formed as ``y * 2**(k + 1000) * 2**-1000`` (gradual underflow: the product
  rounds once to the subnormal grid, within 1 ulp of that grid's spacing).  ``exp(x)`` is ``+inf`` above 709.782712893384 and ``+0`` below
  -745.1332191019411 (the IEEE thresholds).
* ``log``: a double-double logarithm ``log(x) = e ln2 + 2 atanh(s)``, ``s = f / (2 + f)``,
  ``1 + f`` in ``(sqrt(1/2), sqrt 2]``; the quotient, ``s**3`` and the sums in Dekker's exact
  arithmetic (Veltkamp's split, no FMA), the series tail in doubles.  Relative error of the
  double-double about ``2**-64``; ``log`` is its rounding (nearly correctly rounded).
* ``log10``: the double-double ``log`` times ``1/ln 10`` (a double-double constant), rounded once; exact
  at powers of ten.
* ``pow(x, y)``: ``exp(y log x)`` with ``y log x`` formed in double-double and its tail fed into the
  reduction of ``exp``; C99 Annex F's special cases (``pow(x, ±0) = 1``, ``pow(1, y) = 1``, negative
  bases with integer exponents, zeros and infinities), and ``pow(x, 1) = x``, ``pow(x, -1) = 1/x``,
  ``pow(x, 2) = x*x`` (correctly rounded).  ``exp10(y)``: the same with ``ln 10`` as a double-double
  constant, exact at integer ``|y| <= 22``.  ``logspace(a, b, n)``: NumPy's ``linspace`` arithmetic
  (``i * step + a``, the last point ``b``), then ``exp10``.
* ``sin``, ``cos``, ``sincos``: fdlibm's kernels ``k_sin.c`` / ``k_cos.c`` (FreeBSD's form of the
  cosine) on ``[-pi/4, pi/4]``, and FreeBSD's medium-size ``e_rem_pio2.c`` reduction: ``n =
  nearest(x 2/pi)``, ``pi/2`` in three 33-bit parts (Cody–Waite, a second and third part only when
  cancellation needs them), valid for ``|x| < 2**20 pi/2`` (about 1.647e6).  **Beyond that** the
  functions return NaN: a Payne–Hanek reduction is not built, and the project's angles (headings,
  disturbance phases ``omega t + phi`` over a run of minutes) stay far inside; a NaN reaches the
  kernel's divergence test instead of a silently wrong value.
* ``atan2``: fdlibm's ``s_atan.c`` (four breakpoints, degree-11 odd minimax) and ``e_atan2.c`` (the
  quadrants, signed zeros and infinities of C99 Annex F, ``pi`` in two parts); here the quotient
  ``|y/x|`` is corrected by its exact remainder, and atan's last sum and ``pi - z`` are kept in two
  parts (1.29 ulp with fdlibm's atan2, 0.71 here).
* ``hypot``: scaled by exact powers of two, ``x*x + y*y`` in double-double, one Newton correction of
  the square root (nearly correctly rounded); ``hypot(±inf, NaN) = +inf``.
* ``tanh``: ``-t / (2 + t)`` with ``t = expm1(-2|x|)`` in double-double (the reduction of ``exp``) and
  the quotient corrected by its remainder.

Measured accuracy
-----------------
Largest error in ulps of the correctly rounded result (mpmath, 80 bits of working precision), over
seeded samples (``tests/test_detmath.py``; 10**6 inputs per range in the slow tier, 2·10**4 in the fast
tier):

========================================================  ========  ==============
function, range (inputs)                                  bound     max seen, 1e6
========================================================  ========  ==============
sin, ``[-8 pi, 8 pi]``                                    1 ulp     0.756
sin, ``[-1e5, 1e5]``                                      1 ulp     0.779
sin, ``|x| < 2**20 pi/2``                                 1 ulp     0.754
cos, ``[-8 pi, 8 pi]``                                    1 ulp     0.765
cos, ``[-1e5, 1e5]``                                      1 ulp     0.769
cos, ``|x| < 2**20 pi/2``                                 1 ulp     0.750
exp, ``[-745, 709.78]``                                   1 ulp     0.746
exp, ``[-50, 0]`` (the fuzzy basis)                       1 ulp     0.678
exp, ``[-1, 1]``                                          1 ulp     0.649
exp, ``[-745, -708]`` (subnormal results)                 1 ulp     0.768
log, ``(0, inf)`` (binary exponent uniform)               0.51 ulp  0.500
log, ``[0.5, 2]``                                         0.51 ulp  0.5002
log, subnormal ``x``                                      0.51 ulp  0.500
log10, ``(0, inf)``                                       0.51 ulp  0.500
log10, ``[0.01, 10]`` (the sweeps' ends)                  0.51 ulp  0.500
atan2, ``N(0, 1)`` pairs, all quadrants                   1 ulp     0.714
atan2, any finite pairs, all quadrants                    1 ulp     0.664
hypot, ``|x| / |y|`` up to ``2**30``                      0.51 ulp  0.500
hypot, any finite pairs (subnormal results)               1 ulp     0.670
exp10, ``[-1.53, 0.48]`` (the fronts' scales)             1 ulp     0.677
exp10, ``[-300, 300]``                                    1 ulp     0.683
pow, ``x`` in [1, 1024], ``y`` in [0, 1] (multiverse)     1 ulp     0.683
pow, ``x`` in [1e-3, 1e3], ``y`` in [-50, 50]             1 ulp     0.684
tanh, ``[-22, 22]``                                       1 ulp     0.817
tanh, ``[-1, 1]``                                         1 ulp     0.878
tanh, ``[18, 22]`` (results next to 1)                    1 ulp     0.500
========================================================  ========  ==============

The fast tier has 2·10**4 inputs per range, the slow tier 10**6 (their times: docs/testing.md).  ``pow``'s
``y log x`` carries the tail of ``log`` (good to about ``2**-64`` relative), so the error stays below
1 ulp where ``|y log x|`` is large too: 0.72 ulp seen for ``x`` in [1.3, 1.414], ``y`` in [1000, 2000],
and 0.62 ulp for ``x`` in [1 + 1e-7, 1 + 1e-5], ``y`` up to 6e7 (3000 inputs each, outside the tests).
Outside ``|x| < 2**20 pi/2`` sin and cos are NaN (see above).

Arrays
------
Each scalar function has an array form, a NumPy ufunc made by ``numba.vectorize`` over the compiled
scalar (any shape, broadcasting, the same bits): :func:`vsin`, :func:`vcos`, :func:`vexp`,
:func:`vlog`, :func:`vlog10`, :func:`vatan2`, :func:`vhypot`, :func:`vpow`, :func:`vexp10`,
:func:`vtanh`; :func:`vsincos` returns both arrays; :func:`logspace` builds the sweep's scales.

Wired, and still to wire
------------------------
Wired (``tests/test_detmath_wiring.py`` scans these modules' source for libm, NumPy ufunc, ``@``,
``np.linalg``, SciPy and non-integer ``**``): the kernel (``_kernel.py``: heading, disturbance phases,
half-step rotation, actuator lag), the a priori pass (``_design.py``), ``model.py``, ``controllers.py``
(heading, disturbance, ``sm_tanh``, ``input_gain``), ``fuzzy.py`` (the basis' ``exp``), ``trajectory.py``
(chords, tangent headings, and the spline itself: the project's own clamped cubic, Thomas algorithm,
instead of SciPy's LAPACK solve), ``design.py`` (``hypot``; the poles' complex square root is
:func:`csqrt`), ``_libm.py`` (its ``sin``, ``cos``, ``log10``, ``arctan2``, ``hypot`` are this module's
array forms), ``metrics.py``, ``simulate.py``, ``fullrate.py`` (no elementary function left in them).

Every other computing module is wired too: ``tests/test_cpu_invariance.py`` audits all of them (each
module of ``src/afhsm`` that is not excluded there with a reason), and its allowlist ``PENDING`` of
sites still to wire is empty.  The studies' grids, draws and fits (``study/fronts.py``' scales by
:func:`logspace`, ``study/multiverse.py``' scaling by :func:`pow`, :func:`log` / :func:`log10` in the
analyses), the figure geometry, axis limits and log ticks (``render/*``: :func:`sin`, :func:`cos`,
:func:`atan2`, :func:`log10`, and ``render.style.pow10`` = :func:`exp10` of an integer), and the few
small linear-algebra and statistics steps, written out in fixed-order IEEE arithmetic where they are
used: the estimator's norms and dot products (``study/estimator.py``), the input matrix's singular
values by a fixed-sweep one-sided Jacobi (``study/errata.py``), and the Wilson interval's normal
quantile by Wichura's AS 241 with :func:`log` (``study/_stats.py``, instead of SciPy's ``ndtri``).

Still to wire: nothing.  Left to NumPy on purpose: the reductions ``np.sum`` / ``np.mean`` (pairwise
summation in a fixed blocking, not CPU-dispatched) and ``np.cumsum`` (sequential) in ``simulate.py`` /
``fullrate.py`` / ``trajectory.py``; ``np.unwrap`` of the tangent headings (``fmod``, exact, and one
IEEE sum); ``np.sqrt`` (correctly rounded).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize

from ._numba_cache import CACHE

__all__ = [
    "atan2",
    "cos",
    "csqrt",
    "exp",
    "exp10",
    "hypot",
    "log",
    "log10",
    "logspace",
    "pow",
    "sin",
    "sincos",
    "tanh",
    "vatan2",
    "vcos",
    "vexp",
    "vexp10",
    "vhypot",
    "vlog",
    "vlog10",
    "vpow",
    "vsin",
    "vsincos",
    "vtanh",
]

_JIT = {"cache": CACHE, "fastmath": False, "error_model": "numpy", "nogil": True}
# :func:`pure_python` executes this same source with ``_PURE_PYTHON`` set: every function then stays the
# plain Python function it is written as (helpers included), the interpreter's evaluation
_PURE_PYTHON = globals().get("_PURE_PYTHON", False)
if _PURE_PYTHON:

    def jit(f):
        return f

    def _vectorize(sigs):
        return lambda f: np.vectorize(f, otypes=[np.float64])

else:
    jit = njit(**_JIT)

    def _vectorize(sigs):
        return vectorize(sigs, cache=CACHE)


def _hw(h):
    """The float whose high 32 bits are ``h`` and low 32 bits zero (fdlibm's high-word thresholds)."""
    return float(np.int64(h << 32).view(np.float64))


INF = float("inf")
NAN = float("nan")

# powers of two, exact
_TWO54 = 18014398509481984.0  # 2**54
_TWOM1000 = 9.332636185032189e-302  # 2**-1000
_TWO1023 = 8.98846567431158e307  # 2**1023
_TWO600 = 4.149515568880993e180  # 2**600
_TWOM600 = 2.409919865102884e-181  # 2**-600
_TWO500 = 3.273390607896142e150
_TWOM500 = 3.054936363499605e-151
_SPLIT = 134217729.0  # 2**27 + 1, Veltkamp's splitter


# ---------------------------------------------------------------------------------------------
# exact helpers: the bits of a float, Dekker's error-free sum and product (no FMA)


@jit
def _bits(x):
    """The IEEE 754 bits of the float ``x`` as a signed 64-bit integer (exact)."""
    return int(np.float64(x).view(np.int64))


@jit
def _from_bits(i):
    """The float whose IEEE 754 bits are the signed 64-bit integer ``i`` (exact)."""
    return float(np.int64(i).view(np.float64))


@jit
def _two_sum(a, b):
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e == a + b`` exactly (Knuth)."""
    s = a + b
    bb = s - a
    e = (a - (s - bb)) + (b - bb)
    return s, e


@jit
def _fast_two_sum(a, b):
    """``(s, e)`` with ``s + e == a + b`` exactly, for ``|a| >= |b|`` (Dekker)."""
    s = a + b
    e = b - (s - a)
    return s, e


@jit
def _split(a):
    """Veltkamp's split of ``a`` into two 26-bit halves, ``hi + lo == a`` (|a| < 2**995)."""
    c = _SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


@jit
def _two_prod(a, b):
    """``(p, e)`` with ``p = fl(a b)`` and ``p + e == a b`` exactly (Dekker; no FMA)."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    e = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    return p, e


@jit
def _pow2(k):
    """``2.0**k`` for an integer ``-1022 <= k <= 1023``, exact."""
    return _from_bits((k + 1023) << 52)


# ---------------------------------------------------------------------------------------------
# exp (fdlibm e_exp.c)

_O_THRESHOLD = 7.09782712893383973096e02
_U_THRESHOLD = -7.45133219101941108420e02
_LN2_HI = 6.93147180369123816490e-01  # 32 significant bits: k * _LN2_HI is exact for |k| < 2**21
_LN2_LO = 1.90821492927058770002e-10
_INVLN2 = 1.44269504088896338700e00
_P1 = 1.66666666666666019037e-01
_P2 = -2.77777777770155933842e-03
_P3 = 6.61375632143793436117e-05
_P4 = -1.65339022054652515390e-06
_P5 = 4.13813679705723846039e-08
_HALF_LN2 = _hw(0x3FD62E43)  # fdlibm: high word > 0x3fd62e42, |x| > 0.5 ln2
_THREE_HALF_LN2 = _hw(0x3FF0A2B2)  # high word < 0x3ff0a2b2, |x| < 1.5 ln2
_TWOM28 = 3.725290298461914e-09


@jit
def _exp_parts(x, xl):
    """``(k, s, se)`` with ``exp(x + xl) = 2**k (1 + s + se)``, ``|s| < 0.42`` (``x`` finite, in range).

    :func:`exp`'s reduction and rational form with ``exp(r) - 1`` kept in two parts (for :func:`tanh`).
    """
    ax = abs(x)
    if ax >= _HALF_LN2:
        if ax < _THREE_HALF_LN2:
            k = 1 if x > 0.0 else -1
        else:
            k = int(_INVLN2 * x + (0.5 if x > 0.0 else -0.5))  # truncation: nearest
        t = float(k)
        hi = x - t * _LN2_HI  # exact
        lo = t * _LN2_LO - xl
    else:
        k = 0
        hi = x
        lo = -xl
    r = hi - lo
    t = r * r
    c = r - t * (_P1 + t * (_P2 + t * (_P3 + t * (_P4 + t * _P5))))
    s, se = _two_sum(hi, (r * c) / (2.0 - c) - lo)  # exp(r) - 1 = hi + (r c / (2 - c) - lo)
    return k, s, se


@jit
def _exp_kernel(x, xl):
    """``exp(x + xl)`` for finite ``x`` inside the thresholds, ``|xl|`` below an ulp of ``x``."""
    ax = abs(x)
    if ax >= _HALF_LN2:
        if ax < _THREE_HALF_LN2:
            k = 1 if x > 0.0 else -1
        else:
            k = int(_INVLN2 * x + (0.5 if x > 0.0 else -0.5))  # truncation: nearest
        t = float(k)
        hi = x - t * _LN2_HI  # exact
        lo = t * _LN2_LO - xl
    else:
        if ax < _TWOM28 and xl == 0.0:
            return 1.0 + x
        k = 0
        hi = x
        lo = -xl
    r = hi - lo
    t = r * r
    c = r - t * (_P1 + t * (_P2 + t * (_P3 + t * (_P4 + t * _P5))))
    # fdlibm: exp(r) = 1 - ((lo - r c / (2 - c)) - hi).  Here 1 + hi is split exactly (Dekker, |hi| <
    # 0.35) and the small rest added to its tail, so that exp(r) is rounded once: 0.82 -> 0.67 ulp, at
    # three more additions
    y, ye = _fast_two_sum(1.0, hi)
    y = y + (ye + ((r * c) / (2.0 - c) - lo))
    if k == 0:
        return y
    if k >= -1021:
        if k == 1024:
            return y * 2.0 * _TWO1023
        return y * _pow2(k)
    return y * _pow2(k + 1000) * _TWOM1000  # one rounding: gradual underflow


@jit
def exp(x):
    """Exponential ``e**x``, the same bits everywhere.

    Parameters
    ----------
    x : float

    Returns
    -------
    float
        ``e**x``; ``+inf`` above 709.782712893384 (and at ``+inf``), ``+0`` below
        -745.1332191019411 (and at ``-inf``), subnormal in between by gradual underflow;
        NaN for NaN; exactly 1 at ``±0``.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.exp(0.0), detmath.exp(-1.0)
    (1.0, 0.36787944117144233)
    >>> detmath.exp(-745.0), detmath.exp(710.0)
    (5e-324, inf)
    """
    if x != x:
        return x + x
    if x > _O_THRESHOLD:
        return INF
    if x < _U_THRESHOLD:
        return 0.0
    return _exp_kernel(x, 0.0)


# ---------------------------------------------------------------------------------------------
# log as a double-double

# coefficients 2/(2j+1) of s**(2j+1) in 2 atanh(s), j = 13 down to 2 (correctly rounded quotients);
# |s| <= 0.1716, so the first term left out is below 2**-70 of the sum
_ATANH = tuple(2.0 / (2 * j + 1) for j in range(13, 1, -1))
_SQRT2 = 1.4142135623730951
_C23_HI = 0.6666666666666666  # 2/3
_C23_LO = 3.700743415417188e-17
_MANT = 0x000FFFFFFFFFFFFF
_ONE_BITS = 0x3FF0000000000000


@jit
def _log_dd(x):
    """``log(x)`` as a double-double ``(hi, lo)`` for finite ``x > 0`` (relative error ~2**-64)."""
    e = 0
    if x < 2.2250738585072014e-308:  # subnormal: scale by 2**54 (exact)
        x = x * _TWO54
        e = -54
    b = _bits(x)
    e += ((b >> 52) & 0x7FF) - 1023
    m = _from_bits((b & _MANT) | _ONE_BITS)  # [1, 2)
    if m > _SQRT2:
        m = 0.5 * m
        e += 1
    f = m - 1.0  # exact (Sterbenz); |f| < 0.415
    if f == 0.0:
        if e == 0:
            return 0.0, 0.0
        t = float(e)
        return _fast_two_sum(t * _LN2_HI, t * _LN2_LO)
    # s = f / (2 + f) as a double-double
    u_hi = 2.0 + f
    u_lo = f - (u_hi - 2.0)  # exact
    s = f / u_hi
    p, pe = _two_prod(s, u_hi)
    s_lo = (((f - p) - pe) - s * u_lo) / u_hi
    # 2 atanh(s) = 2 s + (2/3) s**3 + s**5 (2/5 + 2/7 s**2 + ...)
    z_hi, z_lo = _two_prod(s, s)
    c_hi, c_lo = _two_prod(s, z_hi)
    c_lo = c_lo + s * z_lo  # s**3 = c_hi + c_lo
    d_hi, d_lo = _two_prod(c_hi, _C23_HI)
    d_lo = d_lo + (c_hi * _C23_LO + c_lo * _C23_HI)  # (2/3) s**3
    z = z_hi
    q = _ATANH[0]
    for j in range(1, len(_ATANH)):
        q = _ATANH[j] + z * q  # Horner, 2/27 down to 2/5
    tail = c_hi * z * q
    h, hl = _fast_two_sum(2.0 * s, d_hi)
    lo = hl + (d_lo + (tail + (2.0 * s_lo) / (1.0 - z)))
    h, lo = _fast_two_sum(h, lo)
    if e == 0:
        return h, lo
    t = float(e)
    a = t * _LN2_HI  # exact (32-bit head)
    a2, a2l = _two_sum(a, h)
    lo = a2l + (lo + t * _LN2_LO)
    return _fast_two_sum(a2, lo)


@jit
def log(x):
    """Natural logarithm, the same bits everywhere (nearly correctly rounded).

    Parameters
    ----------
    x : float

    Returns
    -------
    float
        ``log(x)``; ``-inf`` at ``±0``, NaN below 0 and at NaN, ``+inf`` at ``+inf``; exactly ``+0``
        at 1.  Subnormal ``x`` are handled exactly.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.log(1.0), detmath.log(2.718281828459045)
    (0.0, 1.0)
    >>> detmath.log(0.0), detmath.log(5e-324)
    (-inf, -744.4400719213812)
    """
    if x != x:
        return x + x
    if x <= 0.0:
        return -INF if x == 0.0 else NAN
    if x == INF:
        return x
    h, lo = _log_dd(x)
    return h + lo


_IVLN10_HI = 0.4342944819032518  # 1/ln 10
_IVLN10_LO = 1.098319650216765e-17


@jit
def log10(x):
    """Decimal logarithm, the same bits everywhere (nearly correctly rounded, exact at powers of ten).

    Parameters
    ----------
    x : float

    Returns
    -------
    float
        ``log10(x)``; ``-inf`` at ``±0``, NaN below 0 and at NaN, ``+inf`` at ``+inf``.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.log10(1000.0), detmath.log10(0.03)
    (3.0, -1.5228787452803376)
    >>> detmath.log10(-1.0)
    nan
    """
    if x != x:
        return x + x
    if x <= 0.0:
        return -INF if x == 0.0 else NAN
    if x == INF:
        return x
    h, lo = _log_dd(x)
    p, pe = _two_prod(h, _IVLN10_HI)
    pe = pe + (h * _IVLN10_LO + lo * _IVLN10_HI)
    return p + pe


# ---------------------------------------------------------------------------------------------
# pow, exp10, logspace

_TWO53 = 9007199254740992.0
_LN10_HI = 2.302585092994046
_LN10_LO = -2.1707562233822494e-16


@jit
def _exp_dd(t_hi, t_lo, sign):
    """``sign * exp(t_hi + t_lo)`` with IEEE overflow and gradual underflow."""
    if t_hi > _O_THRESHOLD:
        return sign * INF
    if t_hi < _U_THRESHOLD:
        return sign * 0.0
    return sign * _exp_kernel(t_hi, t_lo)


@jit
def pow(x, y):
    """``x**y``, the same bits everywhere (C99 Annex F special cases).

    Parameters
    ----------
    x, y : float

    Returns
    -------
    float
        ``x**y``: ``exp(y log x)`` with ``y log x`` in double-double (within 1 ulp over the tested
        ranges).  ``pow(x, ±0) = 1`` and ``pow(1, y) = 1`` for every ``x``, ``y`` (NaN included);
        ``pow(x, 1) = x``, ``pow(x, -1) = 1/x``, ``pow(x, 2) = x*x``; a negative ``x`` gives NaN for a
        non-integer ``y`` and the sign of ``(-1)**y`` for an integer; zeros and infinities as C99
        F.9.4.4.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.pow(2.0, 10.0), detmath.pow(-2.0, 3.0), detmath.pow(100.0, 0.5)
    (1024.0, -8.0, 10.0)
    >>> detmath.pow(0.0, -1.0), detmath.pow(-0.0, -3.0), detmath.pow(-8.0, 1.0 / 3.0)
    (inf, -inf, nan)
    """
    if y == 0.0 or x == 1.0:
        return 1.0
    if x != x or y != y:
        return x + y
    if y == 1.0:
        return x
    ax = abs(x)
    ay = abs(y)
    if ay == INF:
        if ax == 1.0:
            return 1.0
        if (ax > 1.0) == (y > 0.0):
            return INF
        return 0.0
    yint = False
    yodd = False
    if ay >= _TWO53:
        yint = True
    else:
        n = int(y)
        if float(n) == y:
            yint = True
            yodd = (n & 1) == 1
    if x == 0.0:
        if y < 0.0:
            return math.copysign(INF, x) if yodd else INF
        return x if yodd else 0.0
    if ax == INF:
        if x > 0.0:
            return INF if y > 0.0 else 0.0
        if y > 0.0:
            return -INF if yodd else INF
        return -0.0 if yodd else 0.0
    if y == -1.0:
        return 1.0 / x
    if y == 2.0:
        return x * x
    sign = 1.0
    if x < 0.0:
        if not yint:
            return NAN
        if yodd:
            sign = -1.0
    l_hi, l_lo = _log_dd(ax)
    p = y * l_hi
    if p > 710.0:
        return sign * INF
    if p < -746.0:
        return sign * 0.0
    p, pe = _two_prod(y, l_hi)  # |y| < 2**63 here: no overflow in the split
    pe = pe + y * l_lo
    t_hi, t_lo = _fast_two_sum(p, pe)
    return _exp_dd(t_hi, t_lo, sign)


@jit
def exp10(y):
    """``10**y``, the same bits everywhere (exact for integer ``|y| <= 22``).

    Parameters
    ----------
    y : float

    Returns
    -------
    float
        ``10**y``: ``exp(y ln 10)`` with ``y ln 10`` in double-double; for an integer ``|y| <= 22`` the
        exact power (or its correctly rounded reciprocal).  ``+inf`` above about 308.25, ``+0`` below
        about -323.6, NaN for NaN.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.exp10(3.0), detmath.exp10(-2.0), detmath.exp10(-1.5)
    (1000.0, 0.01, 0.03162277660168379)
    """
    if y != y:
        return y + y
    if abs(y) > 400.0:
        return INF if y > 0.0 else 0.0
    n = int(y)
    if float(n) == y and abs(n) <= 22:
        r = 1.0
        for _ in range(abs(n)):
            r = r * 10.0
        return r if n >= 0 else 1.0 / r
    p, pe = _two_prod(y, _LN10_HI)
    pe = pe + y * _LN10_LO
    t_hi, t_lo = _fast_two_sum(p, pe)
    return _exp_dd(t_hi, t_lo, 1.0)


@jit
def logspace(start, stop, num):
    """``num`` points from ``10**start`` to ``10**stop``, evenly spaced in the exponent.

    The exponents are NumPy's ``linspace(start, stop, num)`` (``i * step + start``, the last one
    ``stop``), the powers :func:`exp10`: ``np.logspace`` without NumPy's CPU-dispatched ``power``.

    Parameters
    ----------
    start, stop : float
        Decimal exponents of the first and last point.
    num : int
        Number of points (>= 0).

    Returns
    -------
    numpy.ndarray
        float64, shape ``(num,)``.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.logspace(0.0, 2.0, 3)
    array([  1.,  10., 100.])
    >>> detmath.logspace(detmath.log10(0.03), detmath.log10(3.0), 3).round(12).tolist()
    [0.03, 0.3, 3.0]
    """
    out = np.empty(num)
    if num <= 0:
        return out
    if num == 1:
        out[0] = exp10(start)
        return out
    div = num - 1
    delta = stop - start
    step = delta / div
    for i in range(num - 1):
        if step == 0.0:
            v = (float(i) / div) * delta
        else:
            v = float(i) * step
        out[i] = exp10(v + start)
    out[num - 1] = exp10(stop)
    return out


# ---------------------------------------------------------------------------------------------
# sin, cos (fdlibm k_sin.c, FreeBSD k_cos.c, FreeBSD e_rem_pio2.c medium size)

_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11
_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_1T = 6.07710050650619224932e-11  # pi/2 - _PIO2_1
_PIO2_2 = 6.07710050630396597660e-11  # second 33 bits
_PIO2_2T = 2.02226624879595063154e-21
_PIO2_3 = 2.02226624871116645580e-21  # third 33 bits
_PIO2_3T = 8.47842766036889956997e-32
_TOINT = 6755399441055744.0  # 1.5 * 2**52: x + _TOINT - _TOINT rounds to the nearest integer
_PIO4_HW = _hw(0x3FE921FC)  # |x| < this: no reduction (fdlibm: high word <= 0x3fe921fb)
_MEDIUM = _hw(0x413921FB)  # |x| < this (about 2**20 pi/2): the Cody-Waite reduction is exact enough
_SIN_TINY = _hw(0x3E500000)  # 2**-26: sin(x) = x
_COS_TINY = _hw(0x3E46A09E)  # about 2**-27: cos(x) = 1


@jit
def _ksin(x, y):
    """sin(x + y) for |x + y| <= pi/4 (y the tail of a reduced argument)."""
    z = x * x
    v = z * x
    r = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    return x - ((z * (0.5 * y - v * r) - y) - v * _S1)


@jit
def _kcos(x, y):
    """cos(x + y) for |x + y| <= pi/4."""
    z = x * x
    w = z * z
    r = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@jit
def _rem_pio2(x):
    """``(n, y0, y1)`` with ``x = n pi/2 + y0 + y1``, ``|y0 + y1| <= pi/4``, for ``|x| < _MEDIUM``."""
    fn = (x * _INVPIO2 + _TOINT) - _TOINT
    n = int(fn)
    r = x - fn * _PIO2_1
    w = fn * _PIO2_1T
    y0 = r - w
    j = (_bits(x) >> 52) & 0x7FF
    i = j - ((_bits(y0) >> 52) & 0x7FF)
    if i > 16:  # cancellation: a second part of pi/2
        t = r
        w = fn * _PIO2_2
        r = t - w
        w = fn * _PIO2_2T - ((t - r) - w)
        y0 = r - w
        i = j - ((_bits(y0) >> 52) & 0x7FF)
        if i > 49:  # and a third
            t = r
            w = fn * _PIO2_3
            r = t - w
            w = fn * _PIO2_3T - ((t - r) - w)
            y0 = r - w
    y1 = (r - y0) - w
    return n, y0, y1


@jit
def sin(x):
    """Sine, the same bits everywhere.

    Parameters
    ----------
    x : float
        Radians; ``|x| < 1.647e6`` (``2**20 pi/2``), the range of the three-part Cody–Waite
        reduction.

    Returns
    -------
    float
        ``sin(x)``; ``±0`` keeps its sign, a subnormal ``x`` gives ``x``; NaN for ``±inf``, NaN, and
        for ``|x| >= 2**20 pi/2`` (no Payne–Hanek reduction: outside the project's angles).

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.sin(0.5), detmath.sin(-0.0)
    (0.479425538604203, -0.0)
    >>> detmath.sin(1e7)
    nan
    """
    ax = abs(x)
    if ax < _PIO4_HW:
        if ax < _SIN_TINY:
            return x
        return _ksin(x, 0.0)
    if not ax < _MEDIUM:  # inf, NaN, out of range
        return NAN
    n, y0, y1 = _rem_pio2(x)
    # both kernels, then selects: the quadrant is no branch to mispredict (nor to keep lanes apart)
    s = _ksin(y0, y1)
    c = _kcos(y0, y1)
    v = c if (n & 1) == 1 else s
    return -v if (n & 2) == 2 else v


@jit
def cos(x):
    """Cosine, the same bits everywhere.

    Parameters
    ----------
    x : float
        Radians; ``|x| < 1.647e6`` (see :func:`sin`).

    Returns
    -------
    float
        ``cos(x)``; exactly 1 for ``|x| < 2**-27``; NaN for ``±inf``, NaN and ``|x| >= 2**20 pi/2``.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.cos(0.0), detmath.cos(0.5), detmath.cos(-3.0)
    (1.0, 0.8775825618903728, -0.9899924966004454)
    """
    ax = abs(x)
    if ax < _PIO4_HW:
        if ax < _COS_TINY:
            return 1.0
        return _kcos(x, 0.0)
    if not ax < _MEDIUM:
        return NAN
    n, y0, y1 = _rem_pio2(x)
    s = _ksin(y0, y1)
    c = _kcos(y0, y1)
    v = s if (n & 1) == 1 else c
    return -v if ((n + 1) & 2) == 2 else v  # quadrants 1, 2 negative


@jit
def sincos(x):
    """``(sin(x), cos(x))`` with one argument reduction; the bits of :func:`sin` and :func:`cos`.

    Parameters
    ----------
    x : float
        Radians; ``|x| < 1.647e6`` (see :func:`sin`).

    Returns
    -------
    tuple of float
        ``(sin(x), cos(x))``, each equal to the separate function's result.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.sincos(0.5)
    (0.479425538604203, 0.8775825618903728)
    """
    ax = abs(x)
    if ax < _PIO4_HW:
        s = x if ax < _SIN_TINY else _ksin(x, 0.0)
        c = 1.0 if ax < _COS_TINY else _kcos(x, 0.0)
        return s, c
    if not ax < _MEDIUM:
        return NAN, NAN
    n, y0, y1 = _rem_pio2(x)
    s = _ksin(y0, y1)
    c = _kcos(y0, y1)
    q = n & 3
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s


# ---------------------------------------------------------------------------------------------
# atan2 (fdlibm s_atan.c, e_atan2.c)

_ATANHI = (
    4.63647609000806093515e-01,
    7.85398163397448278999e-01,
    9.82793723247329054082e-01,
    1.57079632679489655800e00,
)
_ATANLO = (
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
)
_AT0 = 3.33333333333329318027e-01
_AT1 = -1.99999999998764832476e-01
_AT2 = 1.42857142725034663711e-01
_AT3 = -1.11111104054623557880e-01
_AT4 = 9.09088713343650656196e-02
_AT5 = -7.69187620504482999495e-02
_AT6 = 6.66107313738753120669e-02
_AT7 = -5.83357013379057348645e-02
_AT8 = 4.97687799461593236017e-02
_AT9 = -3.65315727442169155270e-02
_AT10 = 1.62858201153657823623e-02
_TWO66 = 7.378697629483821e19
_TWOM27 = 7.450580596923828e-09
_PI = 3.1415926535897931160e00
_PI_LO = 1.2246467991473531772e-16
_PI_O_2 = 1.5707963267948965580e00
_PI_O_4 = 7.8539816339744827900e-01


@jit
def _atan_dd(x, dx):
    """arctan(x + dx) as a double-double (fdlibm s_atan.c, its last sums kept in two parts).

    ``dx`` is below an ulp of ``x`` (the remainder of a quotient) and enters the tail; x not NaN.
    """
    ax = abs(x)
    if ax >= _TWO66:
        return (_ATANHI[3], _ATANLO[3]) if x > 0.0 else (-_ATANHI[3], -_ATANLO[3])
    if ax < 0.4375:
        if ax < _TWOM27:
            return (x, -0.0) if dx == 0.0 else _fast_two_sum(x, dx)  # -0.0: x + lo keeps the sign of a zero
        i = -1
        t = x
    elif ax < 1.1875:
        if ax < 0.6875:
            i = 0
            t = (2.0 * ax - 1.0) / (2.0 + ax)
        else:
            i = 1
            t = (ax - 1.0) / (ax + 1.0)
    elif ax < 2.4375:
        i = 2
        t = (ax - 1.5) / (1.0 + 1.5 * ax)
    else:
        i = 3
        t = -1.0 / ax
    z = t * t
    w = z * z
    s1 = z * (_AT0 + w * (_AT2 + w * (_AT4 + w * (_AT6 + w * (_AT8 + w * _AT10)))))
    s2 = w * (_AT1 + w * (_AT3 + w * (_AT5 + w * (_AT7 + w * _AT9))))
    dz = dx / (1.0 + x * x)  # atan(x + dx) - atan(x), to first order
    if i < 0:
        return _fast_two_sum(t, dz - t * (s1 + s2))
    h, hl = _two_sum(_ATANHI[i], t)
    h, hl = _fast_two_sum(h, hl - (t * (s1 + s2) - (_ATANLO[i] + dz)))
    return (-h, -hl) if x < 0.0 else (h, hl)


@jit
def atan2(y, x):
    """Angle of the point ``(x, y)``, in ``[-pi, pi]``, the same bits everywhere.

    Parameters
    ----------
    y, x : float
        Ordinate and abscissa (C's argument order).

    Returns
    -------
    float
        ``atan2(y, x)`` with C99 Annex F's special values: ``atan2(±0, +0) = ±0``,
        ``atan2(±0, -0) = ±pi``, ``atan2(±0, x<0) = ±pi``, ``atan2(y≠0, ±0) = ±pi/2``,
        ``atan2(±y, +inf) = ±0``, ``atan2(±y, -inf) = ±pi``, ``atan2(±inf, ±inf) = ±pi/4, ±3pi/4``;
        NaN if either is NaN.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.atan2(1.0, 1.0), detmath.atan2(1.0, -1.0)
    (0.7853981633974483, 2.356194490192345)
    >>> detmath.atan2(0.0, -0.0), detmath.atan2(-0.0, 1.0)
    (3.141592653589793, -0.0)
    """
    if x != x or y != y:
        return x + y
    if x == 1.0:
        h, hl = _atan_dd(y, 0.0)
        return h + hl
    m = (1 if math.copysign(1.0, y) < 0.0 else 0) + (2 if math.copysign(1.0, x) < 0.0 else 0)
    if y == 0.0:
        if m <= 1:
            return y
        return _PI if m == 2 else -_PI
    if x == 0.0:
        return -_PI_O_2 if y < 0.0 else _PI_O_2
    ax = abs(x)
    ay = abs(y)
    if ax == INF:
        if ay == INF:
            if m == 0:
                return _PI_O_4
            if m == 1:
                return -_PI_O_4
            if m == 2:
                return 3.0 * _PI_O_4
            return -3.0 * _PI_O_4
        if m == 0:
            return 0.0
        if m == 1:
            return -0.0
        return _PI if m == 2 else -_PI
    if ay == INF:
        return -_PI_O_2 if y < 0.0 else _PI_O_2
    k = (((_bits(y) >> 32) & 0x7FFFFFFF) - ((_bits(x) >> 32) & 0x7FFFFFFF)) >> 20
    if k > 60:  # |y/x| > 2**60
        z = _PI_O_2
        zl = 0.5 * _PI_LO
        m = m & 1
    elif x < 0.0 and k < -60:  # 0 > |y|/x > -2**-60
        z = 0.0
        zl = 0.0
    elif k < -60:  # 0 < |y|/x < 2**-60: atan(t) = t, the quotient's rounding is the only one
        z = ay / ax
        zl = 0.0
    else:
        if ax > _TWO500 or ay > _TWO500:  # exact scaling (|k| <= 60): Dekker's product needs no overflow...
            ax = ax * _TWOM600
            ay = ay * _TWOM600
        elif ax < _TWOM500 and ay < _TWOM500:  # ... nor underflow
            ax = ax * _TWO600
            ay = ay * _TWO600
        t = ay / ax
        p, pe = _two_prod(t, ax)
        z, zl = _atan_dd(t, (((ay - p) - pe) / ax))  # the quotient's remainder corrects the argument
    if m == 0:
        return z + zl
    if m == 1:
        return -(z + zl)
    h, hl = _two_sum(_PI, -z)  # pi - z, in two parts
    r = h + (hl + (_PI_LO - zl))
    return r if m == 2 else -r


# ---------------------------------------------------------------------------------------------
# hypot

_TWO30 = 1073741824.0


@jit
def hypot(x, y):
    """Euclidean length ``sqrt(x*x + y*y)`` without overflow or underflow, the same bits everywhere.

    Parameters
    ----------
    x, y : float

    Returns
    -------
    float
        The length, nearly correctly rounded (``x*x + y*y`` in double-double, one Newton correction of
        the square root); ``+inf`` if either is ``±inf`` (even against NaN), else NaN if either is NaN;
        ``hypot(x, ±0) = |x|``.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.hypot(3.0, 4.0), detmath.hypot(-1e300, 1e300), detmath.hypot(5e-324, 0.0)
    (5.0, 1.4142135623730952e+300, 5e-324)
    """
    a = abs(x)
    b = abs(y)
    if a == INF or b == INF:
        return INF
    if a != a or b != b:
        return a + b
    if a < b:
        a, b = b, a
    if b == 0.0 or a > _TWO30 * b:
        return a  # the length rounds to the longer side
    scale = 1.0
    if a > _TWO500:
        a = a * _TWOM600
        b = b * _TWOM600
        scale = _TWO600
    elif b < _TWOM500:
        a = a * _TWO600
        b = b * _TWO600
        scale = _TWOM600
    p1, e1 = _two_prod(a, a)
    p2, e2 = _two_prod(b, b)
    s, e3 = _fast_two_sum(p1, p2)
    lo = e3 + (e1 + e2)
    h = math.sqrt(s)
    hh, he = _two_prod(h, h)
    d = ((s - hh) - he) + lo
    h = h + d / (2.0 * h)
    return h * scale


# ---------------------------------------------------------------------------------------------
# tanh: -expm1(-2|x|) / (2 + expm1(-2|x|)) in double-double


@jit
def tanh(x):
    """Hyperbolic tangent, the same bits everywhere (nearly correctly rounded).

    ``t = expm1(-2|x|)`` in double-double (the reduction of :func:`exp`, its last sum kept in two
    parts), then ``-t / (2 + t)`` with the quotient corrected by its remainder.

    Parameters
    ----------
    x : float

    Returns
    -------
    float
        ``tanh(x)``; ``±0`` and ``|x| < 2**-28`` (subnormals included) are returned as they are, ``±1``
        at ``±inf`` and for ``|x| >= 22``, NaN for NaN.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.tanh(0.5), detmath.tanh(-30.0), detmath.tanh(-0.0)
    (0.46211715726000974, -1.0, -0.0)
    """
    if x != x:
        return x + x
    ax = abs(x)
    if ax >= 22.0:
        return 1.0 if x > 0.0 else -1.0
    if ax < _TWOM28:
        return x
    k, s, se = _exp_parts(-2.0 * ax, 0.0)  # exp(-2|x|) = 2**k (1 + s + se), -64 <= k <= 0
    if k == 0:
        t, tl = s, se
    else:
        p = _pow2(k)
        u, ul = _fast_two_sum(-1.0, p)  # 2**k - 1 in two parts (one below k = -53)
        t, tl = _two_sum(u, p * s)  # no cancellation: |s| < 0.42
        tl = tl + (ul + p * se)
    d, dl = _fast_two_sum(2.0, t)  # 2 + t, |t| < 1
    dl = dl + tl
    q = -t / d
    pq, pe = _two_prod(q, d)
    q = q + (((-t - pq) - pe) - (tl + q * dl)) / d  # the remainder -t - q (d + dl), over d
    return q if x > 0.0 else -q


def csqrt(z):
    """Principal square root of a complex number from IEEE ``sqrt`` and :func:`hypot`, the same bits everywhere.

    CPython's ``z ** 0.5`` goes through ``exp`` and ``log`` of libm (``complex(-4) ** 0.5`` is
    ``(1.2246467991473532e-16+2j)``).  Here the standard formula (Kahan's): with
    ``t = sqrt((|x| + hypot(x, y)) / 2)``, the root is ``(t, y / (2 t))`` for ``x >= 0`` and
    ``(|y| / (2 t), copysign(t, y))`` for ``x < 0``, so no difference of close numbers is formed and the
    imaginary part keeps the sign of ``y`` (the branch cut on the negative real axis, as C99's ``csqrt``).
    Plain Python (complex numbers do not reach compiled code).

    Parameters
    ----------
    z : complex
        Finite real and imaginary parts (``|z|`` below ``2**1023``, so ``|x| + hypot`` cannot overflow).

    Returns
    -------
    complex
        The root, real part ``>= 0``; ``0j`` for ``z == 0``.

    Raises
    ------
    ValueError
        If a part of ``z`` is not finite or ``|z|`` reaches ``2**1023``.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.csqrt(complex(-4.0)), detmath.csqrt(3 + 4j), detmath.csqrt(complex(-4.0, -0.0))
    (2j, (2+1j), -2j)
    """
    z = complex(z)
    x, y = z.real, z.imag
    if not (x - x == 0.0 and y - y == 0.0):  # finite (inf - inf and NaN - NaN are NaN)
        raise ValueError(f"csqrt: z={z!r} must have finite parts")
    if x == 0.0 and y == 0.0:
        return complex(0.0, y)
    r = hypot(x, y)
    if not r < _TWO1023:
        raise ValueError(f"csqrt: |z| = {r!r} of z={z!r} must be below 2**1023")
    t = math.sqrt((abs(x) + r) * 0.5)
    if x >= 0.0:
        return complex(t, y / (2.0 * t))
    return complex(abs(y) / (2.0 * t), math.copysign(t, y))


# ---------------------------------------------------------------------------------------------
# array forms: NumPy ufuncs over the compiled scalars (any shape, broadcasting)

_UNARY = ["float64(float64)"]
_BINARY = ["float64(float64, float64)"]


@_vectorize(_UNARY)
def vsin(x):
    """:func:`sin` over an array.

    Parameters
    ----------
    x : array_like
        float64 (broadcast, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vsin(np.array([0.0, 0.5]))
    array([0.        , 0.47942554])
    """
    return sin(x)


@_vectorize(_UNARY)
def vcos(x):
    """:func:`cos` over an array.

    Parameters
    ----------
    x : array_like
        float64 (broadcast, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vcos(np.array([[0.0], [0.5]])).shape
    (2, 1)
    """
    return cos(x)


@_vectorize(_UNARY)
def vexp(x):
    """:func:`exp` over an array.

    Parameters
    ----------
    x : array_like
        float64 (broadcast, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vexp(np.array([0.0, 1.0]))
    array([1.        , 2.71828183])
    """
    return exp(x)


@_vectorize(_UNARY)
def vlog(x):
    """:func:`log` over an array.

    Parameters
    ----------
    x : array_like
        float64 (broadcast, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vlog(np.array([1.0, 0.0]))
    array([  0., -inf])
    """
    return log(x)


@_vectorize(_UNARY)
def vlog10(x):
    """:func:`log10` over an array.

    Parameters
    ----------
    x : array_like
        float64 (broadcast, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vlog10(np.array([1.0, 100.0]))
    array([0., 2.])
    """
    return log10(x)


@_vectorize(_UNARY)
def vexp10(x):
    """:func:`exp10` over an array.

    Parameters
    ----------
    x : array_like
        float64 (broadcast, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vexp10(np.array([0.0, 2.0]))
    array([  1., 100.])
    """
    return exp10(x)


@_vectorize(_UNARY)
def vtanh(x):
    """:func:`tanh` over an array.

    Parameters
    ----------
    x : array_like
        float64 (broadcast, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vtanh(np.array([0.0, 30.0]))
    array([0., 1.])
    """
    return tanh(x)


@_vectorize(_BINARY)
def vatan2(y, x):
    """:func:`atan2` over arrays (broadcast).

    Parameters
    ----------
    y, x : array_like
        float64 (broadcast together, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vatan2(np.array([0.0, 1.0]), 1.0)
    array([0.        , 0.78539816])
    """
    return atan2(y, x)


@_vectorize(_BINARY)
def vhypot(x, y):
    """:func:`hypot` over arrays (broadcast).

    Parameters
    ----------
    x, y : array_like
        float64 (broadcast together, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vhypot(np.array([3.0, 5.0]), np.array([4.0, 12.0]))
    array([ 5., 13.])
    """
    return hypot(x, y)


@_vectorize(_BINARY)
def vpow(x, y):
    """:func:`pow` over arrays (broadcast).

    Parameters
    ----------
    x, y : array_like
        float64 (broadcast together, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> detmath.vpow(2.0, np.array([0.0, 3.0, -1.0])).tolist()
    [1.0, 8.0, 0.5]
    """
    return pow(x, y)


@jit
def _sincos_flat(x, s, c):
    for i in range(x.size):
        s[i], c[i] = sincos(x[i])


def vsincos(x):
    """:func:`sincos` over an array of any shape: ``(sin, cos)``, two float64 arrays of its shape.

    Parameters
    ----------
    x : array_like

    Returns
    -------
    tuple of numpy.ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> s, c = detmath.vsincos(np.zeros((2, 3)))
    >>> s.shape, float(c[1, 2])
    ((2, 3), 1.0)
    """
    a = np.ascontiguousarray(x, dtype=np.float64)
    s = np.empty_like(a)
    c = np.empty_like(a)
    _sincos_flat(a.reshape(-1), s.reshape(-1), c.reshape(-1))
    return s, c


def pure_python():
    """This module's same source evaluated by the Python interpreter (nothing compiled).

    ``sin.py_func`` is Python only at the top: the helpers it calls stay compiled.  This executes the
    source again with every function left undecorated, helpers included, as a separate module
    object; the array forms become :class:`numpy.vectorize` loops.  For tests of bit identity.

    Returns
    -------
    module

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> py = detmath.pure_python()
    >>> py.exp(1.0) == detmath.exp(1.0), type(py.exp).__name__
    (True, 'function')
    """
    import importlib.util

    spec = importlib.util.spec_from_file_location(__name__ + "_python", __file__)
    mod = importlib.util.module_from_spec(spec)
    mod.__dict__["_PURE_PYTHON"] = True
    spec.loader.exec_module(mod)
    return mod
