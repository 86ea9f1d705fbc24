"""``exp``, ``log``, ``log10``, ``pow``, ``exp10``, ``logspace`` and ``tanh`` (fdlibm's ``e_exp.c``, a
double-double logarithm; the algorithms and their measured errors: :mod:`afhsm.numerics.detmath`).
"""

from __future__ import annotations

import math

import numpy as np

from ._core import (
    _TWO54,
    _TWO1023,
    _TWOM1000,
    INF,
    NAN,
    _bits,
    _fast_two_sum,
    _from_bits,
    _hw,
    _pow2,
    _two_prod,
    _two_sum,
    jit,
)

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
