"""Deterministic elementary functions: the same bits on every CPU, libm, target and architecture.

glibc's ``sin``, ``cos``, ``exp``, ``atan2`` ... pick FMA variants on CPUs that have FMA, other libms
(musl, macOS, ARM) differ again, and NumPy dispatches ``power``, ``exp``, ``sin`` ... to SIMD kernels by
CPU feature (``np.logspace`` gives another last bit on AVX-512 than on AVX2).  The functions
here are built from IEEE 754 ``+ - * /`` and ``sqrt`` only, which are correctly rounded and so give the
same bits everywhere, plus exact operations: comparisons, ``abs``, ``copysign``, truncation of a float to
an integer, and reading or writing the bits of a float (``_bits`` / ``_from_bits``, the exact
power-of-two scaling of ``frexp`` / ``ldexp``).  No FMA (numba without fastmath never contracts), no libm
call, no NumPy ufunc: ``tests/test_detmath.py`` checks the package's source for ``math.<f>`` other than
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

Modules
-------
The package is split by idea; every name is imported from it (``from afhsm.numerics import
detmath``), not from these: ``_core`` (the compile switch, the shared constants, the exact helpers:
``_bits``, Dekker's ``_two_sum`` / ``_two_prod``, ``_pow2``), ``_explog`` (``exp``, ``log``, ``log10``,
``pow``, ``exp10``, ``logspace``, ``tanh``), ``_trig`` (``sin``, ``cos``, ``sincos``), ``_atan2_hypot``
(``atan2``, ``hypot``, ``csqrt``), ``_arrays`` (the ufuncs and ``vsincos``) and ``_interpreted``
(:func:`pure_python`, which runs the others in one namespace).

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
sites still to wire is empty.  The studies' grids, draws and fits (``study/fronts/runs.py``' scales by
:func:`logspace`, ``study/multiverse/runs.py``' scaling by :func:`pow`, :func:`log` / :func:`log10` in the
analyses), the figure geometry, axis limits and log ticks (``render/*``: :func:`sin`, :func:`cos`,
:func:`atan2`, :func:`log10`, and ``render.style.pow10`` = :func:`exp10` of an integer), and the few
small linear-algebra and statistics steps, written out in fixed-order IEEE arithmetic where they are
used: the estimator's norms and dot products (``study/estimator/runs.py``), the input matrix's singular
values by a fixed-sweep one-sided Jacobi (``study/errata.py``), and the Wilson interval's normal
quantile by Wichura's AS 241 with :func:`log` (``study/_stats.py``, instead of SciPy's ``ndtri``).

Still to wire: nothing.  Left to NumPy on purpose: the reductions ``np.sum`` / ``np.mean`` (pairwise
summation in a fixed blocking, not CPU-dispatched) and ``np.cumsum`` (sequential) in ``simulate.py`` /
``fullrate.py`` / ``trajectory.py``; ``np.unwrap`` of the tangent headings (``fmod``, exact, and one
IEEE sum); ``np.sqrt`` (correctly rounded).
"""

from __future__ import annotations

from ._arrays import vatan2, vcos, vexp, vexp10, vhypot, vlog, vlog10, vpow, vsin, vsincos, vtanh
from ._atan2_hypot import atan2, csqrt, hypot
from ._explog import exp, exp10, log, log10, logspace, pow, tanh
from ._interpreted import interpreted as interpreted  # the same, one shared module (no numba start)
from ._interpreted import pure_python as pure_python  # not in __all__, as before
from ._trig import cos, sin, sincos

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
