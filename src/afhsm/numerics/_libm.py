"""Elementwise functions that give the same bits on every CPU, libm and architecture.

NumPy dispatches its float64 ``sin``, ``cos``, ``exp``, ``log``, ``tanh``,
``arctan2``, ``power`` ... loops by CPU feature: an AVX-512 machine takes SIMD
(SVML) kernels, an AVX2 machine partly others, and the last bits differ (a spline
heading from ``np.arctan2`` moved every paper metric by ~1e-12).  The C library's
scalar functions differ too (glibc picks FMA variants on CPUs with FMA; musl, macOS
and ARM differ again).  Matrix products and ``np.linalg`` go to OpenBLAS, whose
kernels are chosen by CPU model too.

This module keeps its historical names for the callers (figures, captions, the
errata study): ``sin``, ``cos``, ``log10``, ``arctan2`` and ``hypot`` are the array
forms of :mod:`afhsm.numerics.detmath` (built from IEEE ``+ - * /`` and ``sqrt`` only, within
1 ulp of the correctly rounded result; NumPy ufuncs, broadcasting as NumPy's do), and
:func:`solve3` solves small systems in a fixed order of operations.  New code should
call :mod:`afhsm.numerics.detmath` directly.
"""

from __future__ import annotations

import math

from . import detmath

__all__ = ["sin", "cos", "log10", "arctan2", "hypot", "solve3"]

sin = detmath.vsin
cos = detmath.vcos
log10 = detmath.vlog10
arctan2 = detmath.vatan2
hypot = detmath.vhypot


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
