"""The array forms: NumPy ufuncs made by ``numba.vectorize`` over the compiled scalars (any shape,
broadcasting, the same bits), each made on its first call, and :func:`vsincos`.

Each ufunc is one of two template loops, ``_unary`` and ``_binary``, whose only global ``_scalar`` is
bound to its scalar function (:func:`_ufunc`): a new function object on the template's code with its
own globals and name, not a closure, so that numba's cache key (the bytecode, and the contents of a
closure's cells, which for a dispatcher differ from process to process) is the same in every process,
and its cache files are named after the ufunc (``_arrays.vsin-*``), one per ufunc.  The loop each
compiles is the one the ten hand-written ``return sin(x)`` wrappers compiled: one call of the scalar.
"""

from __future__ import annotations

import types

import numpy as np

from ._atan2_hypot import atan2, hypot
from ._core import _vectorize, jit
from ._explog import exp, exp10, log, log10, pow, tanh
from ._trig import cos, sin, sincos

# ---------------------------------------------------------------------------------------------
# array forms: NumPy ufuncs over the compiled scalars (any shape, broadcasting)

_UNARY = ["float64(float64)"]
_BINARY = ["float64(float64, float64)"]


def _unary(x):
    return _scalar(x)  # noqa: F821 (bound by _ufunc)


def _binary(x, y):
    return _scalar(x, y)  # noqa: F821 (bound by _ufunc)


_DOC = """:func:`{scalar}` over {over}.

    Parameters
    ----------
    {args} : array_like
        float64 ({broadcast}, any shape).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape; a NumPy scalar for scalar input.

    Examples
    --------
    >>> import numpy as np
    >>> from afhsm.numerics import detmath
    >>> {example}
    """


def _ufunc(name, scalar, args, example):
    """The array form ``name``: :func:`scalar` elementwise over arrays of ``args`` (``"x"`` or ``"y, x"``...).

    ``example`` is the docstring's example, its call and its output on the next line.  The ufunc is made
    on the first call, not at import: loading ten ufuncs from numba's cache cost every process that
    imports the package (each pipeline job, each Snakemake start) about two CPU-seconds, most of them
    for ufuncs it never calls.  The function returned calls it with the same arguments; the ufunc
    itself is its ``ufunc()``.
    """
    unary = "," not in args
    template = _unary if unary else _binary
    f = types.FunctionType(template.__code__, {"__name__": __name__, "_scalar": scalar}, name)
    f.__qualname__ = name  # numba names the cache files by the qualname: one index per ufunc
    made = []

    def ufunc():
        if not made:
            made.append(_vectorize(_UNARY if unary else _BINARY)(f))
        return made[0]

    def array_form(*xs):
        return (made[0] if made else ufunc())(*xs)

    array_form.__name__ = array_form.__qualname__ = name
    array_form.__module__ = __name__
    array_form.ufunc = ufunc
    array_form.__doc__ = _DOC.format(
        scalar=scalar.__name__,
        over="an array" if unary else "arrays (broadcast)",
        args=args,
        broadcast="broadcast" if unary else "broadcast together",
        example=example.replace("\n", "\n    "),
    )
    return array_form


vsin = _ufunc("vsin", sin, "x", "detmath.vsin(np.array([0.0, 0.5]))\narray([0.        , 0.47942554])")
vcos = _ufunc("vcos", cos, "x", "detmath.vcos(np.array([[0.0], [0.5]])).shape\n(2, 1)")
vexp = _ufunc("vexp", exp, "x", "detmath.vexp(np.array([0.0, 1.0]))\narray([1.        , 2.71828183])")
vlog = _ufunc("vlog", log, "x", "detmath.vlog(np.array([1.0, 0.0]))\narray([  0., -inf])")
vlog10 = _ufunc("vlog10", log10, "x", "detmath.vlog10(np.array([1.0, 100.0]))\narray([0., 2.])")
vexp10 = _ufunc("vexp10", exp10, "x", "detmath.vexp10(np.array([0.0, 2.0]))\narray([  1., 100.])")
vtanh = _ufunc("vtanh", tanh, "x", "detmath.vtanh(np.array([0.0, 30.0]))\narray([0., 1.])")
vatan2 = _ufunc("vatan2", atan2, "y, x", "detmath.vatan2(np.array([0.0, 1.0]), 1.0)\narray([0.        , 0.78539816])")
vhypot = _ufunc(
    "vhypot", hypot, "x, y", "detmath.vhypot(np.array([3.0, 5.0]), np.array([4.0, 12.0]))\narray([ 5., 13.])"
)
vpow = _ufunc("vpow", pow, "x, y", "detmath.vpow(2.0, np.array([0.0, 3.0, -1.0])).tolist()\n[1.0, 8.0, 0.5]")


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
