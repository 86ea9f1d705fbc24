"""How :mod:`afhsm.numerics.detmath`'s functions are compiled, and the exact operations they are built from.

The compile switch (``njit`` with fastmath off and ``error_model='numpy'``, numba's cache; plain
functions when :func:`~afhsm.numerics.detmath.pure_python` executes the source with ``_PURE_PYTHON``
set), the constants every family shares (``INF``, ``NAN``, exact powers of two) and the error-free
helpers: the bits of a float, Dekker's sums and product (no FMA), exact powers of two.
"""

from __future__ import annotations

import numpy as np
from numba import njit, vectorize

from .._numba_cache import CACHE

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
