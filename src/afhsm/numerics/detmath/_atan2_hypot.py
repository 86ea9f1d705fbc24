"""``atan2`` (fdlibm's ``s_atan.c`` / ``e_atan2.c``), ``hypot`` (double-double) and the complex square
root ``csqrt`` built on it (the algorithms and their measured errors: :mod:`afhsm.numerics.detmath`).
"""

from __future__ import annotations

import math

from ._core import _TWO500, _TWO600, _TWO1023, _TWOM500, _TWOM600, INF, _bits, _fast_two_sum, _two_prod, _two_sum, jit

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
