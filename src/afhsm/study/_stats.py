"""Statistics the studies share (one definition each), in fixed-order IEEE arithmetic.

The Wilson score interval needs the standard normal quantile ``z``.  SciPy's ``binomtest`` takes it
from ``scipy.special.ndtri`` (Cephes, compiled C whose last bit is the compiler's and the libm's);
here it is Wichura's AS 241 (``PPND16``, relative accuracy about 1e-16) written out with Horner's
scheme, :func:`afhsm.numerics.detmath.log` and the correctly rounded ``sqrt``, so the interval has the same
bits on every machine.  ``tests/test_stats.py`` compares both with SciPy.
"""

from __future__ import annotations

import math

from ..numerics import detmath

__all__ = ["normal_quantile", "wilson"]

# Wichura (1988), Algorithm AS 241, PPND16: the numerator and denominator coefficients of the three
# rational approximations, highest degree first (Horner's order).  Central region |p - 1/2| <= 0.425:
_A = (
    2.5090809287301226727e3, 3.3430575583588128105e4, 6.7265770927008700853e4, 4.5921953931549871457e4,
    1.3731693765509461125e4, 1.9715909503065514427e3, 1.3314166789178437745e2, 3.3871328727963666080e0,
)  # fmt: skip
_B = (
    5.2264952788528545610e3, 2.8729085735721942674e4, 3.9307895800092710610e4, 2.1213794301586595867e4,
    5.3941960214247511077e3, 6.8718700749205790830e2, 4.2313330701600911252e1, 1.0,
)  # fmt: skip
# intermediate tail, r = sqrt(-log(min(p, 1 - p))) <= 5:
_C = (
    7.74545014278341407640e-4, 2.27238449892691845833e-2, 2.41780725177450611770e-1, 1.27045825245236838258e0,
    3.64784832476320460504e0, 5.76949722146069140550e0, 4.63033784615654529590e0, 1.42343711074968357734e0,
)  # fmt: skip
_D = (
    1.05075007164441684324e-9, 5.47593808499534494600e-4, 1.51986665636164571966e-2, 1.48103976427480074590e-1,
    6.89767334985100004550e-1, 1.67638483018380384940e0, 2.05319162663775882187e0, 1.0,
)  # fmt: skip
# far tail, r > 5 (p below about 1.4e-11):
_E = (
    2.01033439929228813265e-7, 2.71155556874348757815e-5, 1.24266094738807843860e-3, 2.65321895265761230930e-2,
    2.96560571828504891230e-1, 1.78482653991729133580e0, 5.46378491116411436990e0, 6.65790464350110377720e0,
)  # fmt: skip
_F = (
    2.04426310338993978564e-15, 1.42151175831644588870e-7, 1.84631831751005468180e-5, 7.86869131145613259100e-4,
    1.48753612908506148525e-2, 1.36929880922735805310e-1, 5.99832206555887937690e-1, 1.0,
)  # fmt: skip


def _horner(c: tuple, x: float) -> float:
    v = c[0]
    for a in c[1:]:
        v = v * x + a
    return v


def normal_quantile(p: float) -> float:
    """The standard normal quantile ``Phi^-1(p)`` (Wichura's AS 241, the same bits everywhere).

    Parameters
    ----------
    p : float
        A probability in ``(0, 1)``.

    Returns
    -------
    float
        ``z`` with ``Phi(z) = p``; relative accuracy about 1e-16 (AS 241).  Measured against mpmath
        on 1800 seeded ``p`` (uniform in (0, 1), and log-uniform down to 1e-300): at most 5.0 ulps
        (SciPy's ``ndtri``: 3.0); at ``p = 0.975`` (the default 95 % interval) 1.13 ulps below the
        correctly rounded value, SciPy 0.87 above, so the two differ by 1 ulp there.

    Raises
    ------
    ValueError
        If ``p`` is not in ``(0, 1)``.

    Examples
    --------
    >>> round(normal_quantile(0.975), 12)
    1.95996398454
    """
    p = float(p)
    if not 0.0 < p < 1.0:
        raise ValueError(f"normal_quantile: p = {p!r} is not a probability in (0, 1)")
    q = p - 0.5
    if abs(q) <= 0.425:
        r = 0.180625 - q * q
        return q * _horner(_A, r) / _horner(_B, r)
    r = math.sqrt(-detmath.log(p if q <= 0.0 else 1.0 - p))
    if r <= 5.0:
        r = r - 1.6
        x = _horner(_C, r) / _horner(_D, r)
    else:
        r = r - 5.0
        x = _horner(_E, r) / _horner(_F, r)
    return -x if q < 0.0 else x


def wilson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``k/n``, two-sided, without continuity correction.

    The definition of SciPy's ``binomtest(k, n).proportion_ci(confidence, method="wilson")``
    (Newcombe 1998, method 3), with its arithmetic in the same order: ``p = k/n``,
    ``z = Phi^-1(1/2 + confidence/2)`` (:func:`normal_quantile`), ``center = (2 n p + z^2) / (2 (n + z^2))``,
    ``delta = z / (2 (n + z^2)) sqrt(4 n p (1 - p) + z^2)``; the interval is ``center -+ delta``, with
    ``0`` for ``k = 0`` and ``1`` for ``k = n``.

    Parameters
    ----------
    k, n : int
        Successes and trials, ``0 <= k <= n``.
    confidence : float
        Confidence level in ``(0, 1)``.

    Returns
    -------
    tuple of float
        ``(low, high)``; NaNs when ``n = 0``.

    Raises
    ------
    ValueError
        If ``k`` is outside ``[0, n]`` or ``confidence`` outside ``(0, 1)``.
    """
    k, n = int(k), int(n)
    if n == 0:
        return (math.nan, math.nan)
    if not 0 <= k <= n:
        raise ValueError(f"wilson: k = {k} successes of n = {n} trials is not in [0, n]")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"wilson: confidence = {confidence!r} is not in (0, 1)")
    p = k / n
    z = normal_quantile(0.5 + 0.5 * confidence)
    denom = 2 * (n + z**2)
    center = (2 * n * p + z**2) / denom
    q = 1 - p
    delta = z / denom * math.sqrt(4 * n * p * q + z**2)
    lo = 0.0 if k == 0 else center - delta
    hi = 1.0 if k == n else center + delta
    return (float(lo), float(hi))
