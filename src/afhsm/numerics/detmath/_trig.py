"""``sin``, ``cos`` and ``sincos``: fdlibm's kernels on ``[-pi/4, pi/4]`` and FreeBSD's medium-size
Cody–Waite reduction (the algorithms and their measured errors: :mod:`afhsm.numerics.detmath`).
"""

from __future__ import annotations

from ._core import NAN, _bits, _hw, jit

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
