"""Elementwise transcendental functions that give the same bits on every x86-64 CPU.

NumPy dispatches its float64 ``sin``, ``cos``, ``exp``, ``log``, ``tanh``,
``arctan2``, ``power`` ... loops by CPU feature: an AVX-512 machine takes SIMD
(SVML) kernels, an AVX2 machine partly others, and the last bits differ (a spline
heading from ``np.arctan2`` moved every paper metric by ~1e-12).  Only the functions
the project calls are here (each is compiled at import); add one as a loop of its
``math`` function when a computation needs it.  Matrix products
and ``np.linalg`` go to OpenBLAS, whose kernels are chosen by CPU model too.

Every value whose bits reach a table, a verdict or a figure's data therefore goes
through these functions (and :func:`solve3` for small systems): each is a loop of
the C library's scalar function, compiled by numba (whose target the project fixes,
:mod:`afhsm._numba_cache`).  The scalar libm is the one the compiled closed loop
calls too, so the preprocessing and the kernel agree.  Inputs are float64 arrays or
scalars (broadcast as NumPy ufuncs are); the result equals ``[math.f(v) for v in x]``
(``hypot`` excepted: it is a scaled square root in IEEE arithmetic, within 1 ulp of
``math.hypot``, because C libraries implement hypot differently).
"""

from __future__ import annotations

import math

from numba import vectorize

from ._numba_cache import CACHE

__all__ = ["sin", "cos", "log10", "arctan2", "hypot", "solve3"]

_UNARY = ["float64(float64)"]
_BINARY = ["float64(float64, float64)"]


@vectorize(_UNARY, cache=CACHE)
def sin(x):
    return math.sin(x)


@vectorize(_UNARY, cache=CACHE)
def cos(x):
    return math.cos(x)


@vectorize(_UNARY, cache=CACHE)
def log10(x):
    if x > 0.0:
        return math.log10(x)
    return -math.inf if x == 0.0 else math.nan


@vectorize(_BINARY, cache=CACHE)
def arctan2(y, x):
    return math.atan2(y, x)


@vectorize(_BINARY, cache=CACHE)
def hypot(x, y):
    # IEEE operations only: C libraries' hypot implementations differ (CPython's own, glibc's),
    # a scaled sqrt is the same everywhere and within 1 ulp of the exact length
    a, b = abs(x), abs(y)
    if a == math.inf or b == math.inf:
        return math.inf  # as IEEE 754 hypot, even against a NaN
    m, n = (a, b) if a >= b else (b, a)
    if m == 0.0 or n != n or m != m:
        return m + n
    r = n / m
    return m * math.sqrt(1.0 + r * r)


def solve3(A, b) -> list[float]:
    """Solve the 3 x 3 system ``A x = b`` by Gaussian elimination with partial pivoting.

    In Python floats, so the order of every operation is fixed (LAPACK's ``gesv``
    runs through CPU-selected BLAS kernels).  ``A`` (3, 3) and ``b`` (3,) array-likes;
    returns ``x`` as a list of 3 floats.  A singular ``A`` gives inf / nan entries
    (the caller tests them), as a zero pivot does.
    """
    M = [[float(A[i][j]) for j in range(3)] + [float(b[i])] for i in range(3)]
    for k in range(3):
        p = max(range(k, 3), key=lambda i: abs(M[i][k]))
        M[k], M[p] = M[p], M[k]
        piv = M[k][k]
        for i in range(k + 1, 3):
            f = M[i][k] / piv if piv != 0.0 else math.inf
            for j in range(k, 4):
                M[i][j] = M[i][j] - f * M[k][j]
    x = [0.0, 0.0, 0.0]
    for i in (2, 1, 0):
        s = M[i][3]
        for j in range(i + 1, 3):
            s = s - M[i][j] * x[j]
        x[i] = s / M[i][i] if M[i][i] != 0.0 else math.copysign(math.inf, s) if s != 0.0 else math.nan
    return x
