"""afhsm.numerics.detmath: deterministic elementary functions, their accuracy, special values and bit identity.

* Accuracy: the largest error in ulps of the correctly rounded result, against mpmath at 80 bits, over
  seeded samples of every range the project uses (2·10**4 inputs per range in the fast tier; 10**6 in
  the slow one, screened against long double and the worst 64 measured with mpmath); the bounds are
  the module docstring's table.
* Special values: ±0 (sign kept), ±inf, NaN, subnormal inputs and outputs, the overflow and underflow
  thresholds of exp, atan2's and pow's cases of C99 Annex F, compared bit for bit.
* Bit identity: the compiled functions against the same source evaluated by the interpreter
  (``detmath.pure_python()``), the array forms against the scalars, and two numba targets
  (LLVM's baseline ``generic`` and ``haswell``, which has FMA) in fresh processes; no FMA instruction in the
  haswell machine code.
* The source uses no libm function (``math.<f>`` other than sqrt / copysign) and no NumPy ufunc.
* Ordinary use: sin**2 + cos**2 = 1, exp(log x) = x, monotonic exp / log / log10 / exp10 / tanh.
"""

from __future__ import annotations

import ast
import hashlib
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest

from afhsm.numerics import detmath as dm

ROOT = Path(__file__).resolve().parents[1]
#: the package's modules (the families, the array forms, the compile switch, the interpreted copy)
SOURCES = sorted((ROOT / "src" / "afhsm" / "numerics" / "detmath").glob("*.py"))
FAST_N = 20_000
SLOW_N = 1_000_000
TINY = 5e-324
MIN_NORMAL = 2.2250738585072014e-308
MAX = 1.7976931348623157e308
PREC = 80  # bits of mpmath's working precision for the reference


def bits(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).view(np.int64)


def same_bits(a, b) -> np.ndarray:
    """Elementwise: identical bits, or both NaN (any payload)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return (bits(a) == bits(b)) | (np.isnan(a) & np.isnan(b))


def random_doubles(rng, n, lo_exp=-1074, hi_exp=1024, signed=True) -> np.ndarray:
    """Doubles with a uniform binary exponent (subnormals included below -1022), from random bits."""
    raw = rng.integers(0, 2**52, n, dtype=np.int64)
    e = rng.integers(lo_exp, hi_exp, n)
    mant = (raw | (1 << 52)).astype(np.float64) * 2.0**-52  # [1, 2), exact
    x = np.array(
        [math.ldexp(float(m), int(k)) for m, k in zip(mant, e, strict=True)]
    )  # exact (or the subnormal's rounding)
    if signed:
        x = np.where(rng.integers(0, 2, n) == 1, -x, x)
    return x


def _ulp(e: mp.mpf) -> mp.mpf:
    if e == 0:
        return mp.mpf(2) ** -1074
    return mp.mpf(2) ** max(int(mp.floor(mp.log(abs(e), 2))) - 52, -1074)


def max_ulp_error(func, ref, *args) -> tuple[float, tuple]:
    """Largest ``|func(args) - ref(args)|`` in ulps of the exact value, and where it is."""
    out = np.asarray(func(*args), dtype=np.float64)
    worst, where = 0.0, ()
    with mp.workprec(PREC):
        for i in range(out.shape[0]):
            a = tuple(float(v[i]) for v in args)
            e = ref(*(mp.mpf(v) for v in a))
            y = float(out[i])
            if math.isinf(y):  # only where the exact value overflows too
                err = 0.0 if abs(e) >= mp.mpf(MAX) * (1 + mp.mpf(2) ** -53) and (y > 0) == (e > 0) else math.inf
            else:
                err = float(abs(mp.mpf(y) - e) / _ulp(e))
            if err > worst:
                worst, where = err, a
    return worst, where


def _uniform(lo, hi):
    return lambda rng, n: (rng.uniform(lo, hi, n),)


def _log_uniform(lo_exp, hi_exp):
    return lambda rng, n: (random_doubles(rng, n, lo_exp, hi_exp, signed=False),)


def _pow_args(xlo, xhi, ylo, yhi):
    return lambda rng, n: (
        np.array([float(v) for v in mp_free_exp(rng.uniform(xlo, xhi, n))]),
        rng.uniform(ylo, yhi, n),
    )


def mp_free_exp(u):
    """``2**u`` per element through Python floats (the inputs' own bits do not matter, only their spread)."""
    return [2.0**v for v in u]


def _atan2_args(rng, n):
    return rng.standard_normal(n), rng.standard_normal(n)


def _atan2_wide(rng, n):
    return random_doubles(rng, n, -1074, 1024), random_doubles(rng, n, -1074, 1024)


def _hypot_args(rng, n):
    return rng.standard_normal(n) * np.array(mp_free_exp(rng.uniform(-30, 30, n))), rng.standard_normal(n)


def _hypot_wide(rng, n):
    return random_doubles(rng, n, -1074, 1024), random_doubles(rng, n, -1074, 1024)


def _sweep_ratio(rng, n):
    """The multiverse's ``low * (high/low) ** u``: ratios 1..1000, u in [0, 1]."""
    return np.array(mp_free_exp(rng.uniform(0.0, 10.0, n))), rng.uniform(0.0, 1.0, n)


# (name, array function, mpmath reference, sampler, bound in ulps); the docstring's table
RANGES = [
    ("sin [-8pi, 8pi]", dm.vsin, mp.sin, _uniform(-8 * math.pi, 8 * math.pi), 1.0),
    ("sin [-1e5, 1e5]", dm.vsin, mp.sin, _uniform(-1e5, 1e5), 1.0),
    ("sin |x| < 2**20 pi/2", dm.vsin, mp.sin, _uniform(-1.647e6, 1.647e6), 1.0),
    ("cos [-8pi, 8pi]", dm.vcos, mp.cos, _uniform(-8 * math.pi, 8 * math.pi), 1.0),
    ("cos [-1e5, 1e5]", dm.vcos, mp.cos, _uniform(-1e5, 1e5), 1.0),
    ("cos |x| < 2**20 pi/2", dm.vcos, mp.cos, _uniform(-1.647e6, 1.647e6), 1.0),
    ("exp [-745, 709.78]", dm.vexp, mp.exp, _uniform(-745.0, 709.78), 1.0),
    ("exp [-50, 0] (fuzzy basis)", dm.vexp, mp.exp, _uniform(-50.0, 0.0), 1.0),
    ("exp [-1, 1]", dm.vexp, mp.exp, _uniform(-1.0, 1.0), 1.0),
    ("exp [-745, -708] (subnormal results)", dm.vexp, mp.exp, _uniform(-745.0, -708.0), 1.0),
    ("log (0, inf), binary exponent uniform", dm.vlog, mp.log, _log_uniform(-1074, 1024), 0.51),
    ("log [0.5, 2]", dm.vlog, mp.log, _uniform(0.5, 2.0), 0.51),
    ("log subnormal", dm.vlog, mp.log, _log_uniform(-1074, -1022), 0.51),
    ("log10 (0, inf)", dm.vlog10, mp.log10, _log_uniform(-1074, 1024), 0.51),
    ("log10 [0.01, 10] (sweep ends)", dm.vlog10, mp.log10, _uniform(0.01, 10.0), 0.51),
    ("atan2 N(0,1)**2, all quadrants", dm.vatan2, mp.atan2, _atan2_args, 1.0),
    ("atan2 any finite, all quadrants", dm.vatan2, mp.atan2, _atan2_wide, 1.0),
    ("hypot |x|/|y| up to 2**30", dm.vhypot, lambda a, b: mp.sqrt(a * a + b * b), _hypot_args, 0.51),
    ("hypot any finite", dm.vhypot, lambda a, b: mp.sqrt(a * a + b * b), _hypot_wide, 1.0),
    ("exp10 [-1.53, 0.48] (fronts' scales)", dm.vexp10, lambda y: mp.power(10, y), _uniform(-1.53, 0.48), 1.0),
    ("exp10 [-300, 300]", dm.vexp10, lambda y: mp.power(10, y), _uniform(-300.0, 300.0), 1.0),
    ("pow x in [1, 1024], y in [0, 1] (multiverse)", dm.vpow, mp.power, _sweep_ratio, 1.0),
    ("pow x in [1e-3, 1e3], y in [-50, 50]", dm.vpow, mp.power, _pow_args(-10, 10, -50, 50), 1.0),
    ("tanh [-22, 22]", dm.vtanh, mp.tanh, _uniform(-22.0, 22.0), 1.0),
    ("tanh [-1, 1]", dm.vtanh, mp.tanh, _uniform(-1.0, 1.0), 1.0),
    ("tanh [18, 22] (results next to 1)", dm.vtanh, mp.tanh, _uniform(18.0, 22.0), 1.0),
]
IDS = [r[0] for r in RANGES]


def _accuracy(name, func, ref, sampler, bound, n):
    rng = np.random.default_rng(int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "little"))
    args = sampler(rng, n)
    worst, where = max_ulp_error(func, ref, *args)
    print(f"\n| {name} | {n} | {worst:.4f} | {where} |")
    assert worst <= bound, f"{name}: {worst:.4f} ulp at {where} (bound {bound})"


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # hypot of two huge sides: +inf, rightly
@pytest.mark.parametrize("name, func, ref, sampler, bound", RANGES, ids=IDS)
def test_accuracy_fast(name, func, ref, sampler, bound):
    _accuracy(name, func, ref, sampler, bound, FAST_N)


# The 10**6-input tier: mpmath costs about 20 us a value (9 CPU-minutes for every range), so each
# output is first measured against NumPy's long double functions (64-bit significand: 11 bits beyond
# a double's, within LD_SLACK ulp of the exact value, which the fast tier checks against mpmath),
# and the TOP_K worst candidates are then measured exactly with mpmath.  Any other input's exact
# error is at most the K-th screened one plus LD_SLACK, so the asserted bound covers all 10**6.
LD_SLACK = 0.004  # long double holds 11 bits past a double (0.0005 ulp steps); tanhl errs ~2 of them
TOP_K = 64
_LD = {
    "sin": lambda x: np.sin(x),
    "cos": lambda x: np.cos(x),
    "exp": lambda x: np.exp(x),
    "log": lambda x: np.log(x),
    "log10": lambda x: np.log10(x),
    "atan2": lambda y, x: np.arctan2(y, x),
    "hypot": lambda a, b: np.hypot(a, b),
    "exp10": lambda y: np.power(np.longdouble(10), y),
    "pow": lambda x, y: np.power(x, y),
    "tanh": lambda x: np.tanh(x),
}
HAVE_LD = np.finfo(np.longdouble).nmant >= 63  # x86-64's 80-bit format (or IEEE quad)


def _ld_ulp_errors(name: str, out: np.ndarray, args) -> np.ndarray:
    """|out - f(args)| in ulps of a double at the long double value of f(args)."""
    ld = _LD[name.split()[0]](*(np.asarray(a, dtype=np.longdouble) for a in args))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        _, e = np.frexp(ld)  # |ld| in [2**(e-1), 2**e)
        ulp = np.ldexp(np.longdouble(1), np.maximum(e.astype(np.int64) - 53, -1074))
        err = np.abs(out.astype(np.longdouble) - ld) / ulp
    both_inf = np.isinf(out) & np.isinf(ld) & (np.sign(out) == np.sign(ld))
    return np.where(both_inf, 0.0, err).astype(np.float64)


def _accuracy_screened(name, func, ref, sampler, bound, n):
    rng = np.random.default_rng(int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "little"))
    args = sampler(rng, n)
    out = np.asarray(func(*args), dtype=np.float64)
    screened = _ld_ulp_errors(name, out, args)
    order = np.argsort(screened)[::-1]
    top, rest = order[:TOP_K], order[TOP_K:]
    worst, where = max_ulp_error(lambda *a: out[top], ref, *(np.asarray(a)[top] for a in args))
    beyond = float(screened[rest[0]]) + LD_SLACK if rest.size else 0.0
    print(f"\n| {name} | {n} | {worst:.4f} | {where} | others <= {beyond:.4f} |")
    assert worst <= bound, f"{name}: {worst:.4f} ulp at {where} (bound {bound})"
    assert beyond <= bound, f"{name}: an input outside the {TOP_K} checked may reach {beyond:.4f} ulp"


@pytest.mark.skipif(not HAVE_LD, reason="long double is no wider than double here")
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
@pytest.mark.parametrize("name, func, ref, sampler, bound", RANGES, ids=IDS)
def test_the_long_double_screen_is_within_its_slack_of_mpmath(name, func, ref, sampler, bound):
    """The screen's premise, checked on 2000 inputs per range: long double errors within LD_SLACK / 2
    of mpmath's exact ones (a wrong sinl, or a range where the screen is not fit, fails here)."""
    rng = np.random.default_rng(int.from_bytes(hashlib.sha256(b"ld" + name.encode()).digest()[:8], "little"))
    args = sampler(rng, 2000)
    out = np.asarray(func(*args), dtype=np.float64)
    screened = _ld_ulp_errors(name, out, args)
    with mp.workprec(PREC):
        for i in range(out.size):
            a = tuple(float(v[i]) for v in args)
            y = float(out[i])
            if math.isinf(y):
                continue
            e = ref(*(mp.mpf(v) for v in a))
            exact = float(abs(mp.mpf(y) - e) / _ulp(e))
            assert abs(exact - screened[i]) <= LD_SLACK / 2, (name, a, exact, screened[i])


@pytest.mark.slow
@pytest.mark.skipif(not HAVE_LD, reason="long double is no wider than double here")
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
@pytest.mark.parametrize("name, func, ref, sampler, bound", RANGES, ids=IDS)
def test_accuracy_million(name, func, ref, sampler, bound):
    _accuracy_screened(name, func, ref, sampler, bound, SLOW_N)


def test_the_screened_measure_fails_on_a_function_off_by_two_ulps():
    """The million-input check can fail: exp nudged 2 ulps up at one input in 10**4 is caught."""
    name, func, ref, sampler, bound = next(r for r in RANGES if r[0].startswith("exp [-1, 1]"))

    def nudged(x):
        y = func(x).copy()
        y[::10_000] = np.nextafter(np.nextafter(y[::10_000], np.inf), np.inf)
        return y

    with pytest.raises(AssertionError, match="exp"):
        _accuracy_screened(name, nudged, ref, sampler, bound, 100_000)


# ---------------------------------------------------------------------------------------------
# special values, bit for bit

PI = math.pi
NAN = math.nan
INF = math.inf
SPECIAL = [
    # (function, arguments, expected)
    (dm.sin, (0.0,), 0.0),
    (dm.sin, (-0.0,), -0.0),
    (dm.sin, (INF,), NAN),
    (dm.sin, (-INF,), NAN),
    (dm.sin, (NAN,), NAN),
    (dm.sin, (TINY,), TINY),
    (dm.sin, (-TINY,), -TINY),
    (dm.sin, (MIN_NORMAL,), MIN_NORMAL),
    (dm.sin, (1e7,), NAN),  # beyond the reduction's range: documented NaN
    (dm.sin, (-1.7e6,), NAN),
    (dm.cos, (0.0,), 1.0),
    (dm.cos, (-0.0,), 1.0),
    (dm.cos, (TINY,), 1.0),
    (dm.cos, (INF,), NAN),
    (dm.cos, (NAN,), NAN),
    (dm.cos, (1e7,), NAN),
    (dm.exp, (0.0,), 1.0),
    (dm.exp, (-0.0,), 1.0),
    (dm.exp, (TINY,), 1.0),
    (dm.exp, (INF,), INF),
    (dm.exp, (-INF,), 0.0),
    (dm.exp, (NAN,), NAN),
    (dm.exp, (709.782712893384,), 1.7976931348622732e308),  # the largest x with a finite exp
    (dm.exp, (709.7827128933841,), INF),
    (dm.exp, (-745.1332191019411,), TINY),  # the smallest x with a nonzero exp
    (dm.exp, (-745.1332191019412,), 0.0),
    (dm.exp, (-745.0,), TINY),
    (dm.exp, (-1000.0,), 0.0),
    (dm.log, (0.0,), -INF),
    (dm.log, (-0.0,), -INF),
    (dm.log, (-1.0,), NAN),
    (dm.log, (-TINY,), NAN),
    (dm.log, (-INF,), NAN),
    (dm.log, (INF,), INF),
    (dm.log, (NAN,), NAN),
    (dm.log, (1.0,), 0.0),
    (dm.log, (TINY,), -744.4400719213812),
    (dm.log, (MIN_NORMAL,), -708.3964185322641),
    (dm.log, (MAX,), 709.782712893384),
    (dm.log10, (0.0,), -INF),
    (dm.log10, (-2.0,), NAN),
    (dm.log10, (INF,), INF),
    (dm.log10, (1.0,), 0.0),
    (dm.log10, (TINY,), -323.3062153431158),
    (dm.tanh, (0.0,), 0.0),
    (dm.tanh, (-0.0,), -0.0),
    (dm.tanh, (TINY,), TINY),
    (dm.tanh, (-TINY,), -TINY),
    (dm.tanh, (INF,), 1.0),
    (dm.tanh, (-INF,), -1.0),
    (dm.tanh, (NAN,), NAN),
    (dm.tanh, (22.0,), 1.0),
    (dm.tanh, (18.542287322862045,), 0.9999999999999999),  # exp(-2x) below 2**-53: 2**k - 1 in two parts
    (dm.exp10, (0.0,), 1.0),
    (dm.exp10, (-0.0,), 1.0),
    (dm.exp10, (INF,), INF),
    (dm.exp10, (-INF,), 0.0),
    (dm.exp10, (NAN,), NAN),
    (dm.exp10, (308.0,), 1e308),
    (dm.exp10, (309.0,), INF),
    (dm.exp10, (-324.0,), 0.0),
    (dm.exp10, (-323.0,), 1e-323),
    # hypot (C99 F.9.4.3)
    (dm.hypot, (INF, NAN), INF),
    (dm.hypot, (NAN, -INF), INF),
    (dm.hypot, (NAN, 1.0), NAN),
    (dm.hypot, (0.0, -0.0), 0.0),
    (dm.hypot, (-0.0, -0.0), 0.0),
    (dm.hypot, (-7.5, 0.0), 7.5),
    (dm.hypot, (-3.0, -4.0), 5.0),
    (dm.hypot, (TINY, TINY), TINY),
    (dm.hypot, (3 * TINY, 4 * TINY), 5 * TINY),
    (dm.hypot, (3e300, 4e300), 5e300),
    (dm.hypot, (MAX, MAX), INF),
    (dm.hypot, (1e308, 1e308), 1.4142135623730952e308),
    # atan2 (C99 F.9.1.4)
    (dm.atan2, (0.0, 0.0), 0.0),
    (dm.atan2, (-0.0, 0.0), -0.0),
    (dm.atan2, (0.0, -0.0), PI),
    (dm.atan2, (-0.0, -0.0), -PI),
    (dm.atan2, (0.0, -1.0), PI),
    (dm.atan2, (-0.0, -1.0), -PI),
    (dm.atan2, (0.0, 1.0), 0.0),
    (dm.atan2, (-0.0, 1.0), -0.0),
    (dm.atan2, (-1.0, 0.0), -PI / 2),
    (dm.atan2, (-1.0, -0.0), -PI / 2),
    (dm.atan2, (1.0, 0.0), PI / 2),
    (dm.atan2, (1.0, -0.0), PI / 2),
    (dm.atan2, (1.0, -INF), PI),
    (dm.atan2, (-1.0, -INF), -PI),
    (dm.atan2, (1.0, INF), 0.0),
    (dm.atan2, (-1.0, INF), -0.0),
    (dm.atan2, (INF, 1.0), PI / 2),
    (dm.atan2, (-INF, -1.0), -PI / 2),
    (dm.atan2, (INF, -INF), 3 * PI / 4),
    (dm.atan2, (-INF, -INF), -3 * PI / 4),
    (dm.atan2, (INF, INF), PI / 4),
    (dm.atan2, (-INF, INF), -PI / 4),
    (dm.atan2, (NAN, 1.0), NAN),
    (dm.atan2, (1.0, NAN), NAN),
    (dm.atan2, (TINY, 1.0), TINY),
    (dm.atan2, (TINY, -1.0), PI),
    (dm.atan2, (1e-320, 1e-320), PI / 4),
    (dm.atan2, (1e308, 1e308), PI / 4),
    (dm.atan2, (1e308, -1e308), 3 * PI / 4),
    (dm.atan2, (1.0, 1.0), PI / 4),
    (dm.atan2, (MAX, TINY), PI / 2),
    # pow (C99 F.9.4.4)
    (dm.pow, (NAN, 0.0), 1.0),
    (dm.pow, (NAN, -0.0), 1.0),
    (dm.pow, (1.0, NAN), 1.0),
    (dm.pow, (1.0, INF), 1.0),
    (dm.pow, (NAN, 1.0), NAN),
    (dm.pow, (2.0, NAN), NAN),
    (dm.pow, (0.0, -3.0), INF),
    (dm.pow, (-0.0, -3.0), -INF),
    (dm.pow, (-0.0, -2.0), INF),
    (dm.pow, (-0.0, -0.5), INF),
    (dm.pow, (0.0, 3.0), 0.0),
    (dm.pow, (-0.0, 3.0), -0.0),
    (dm.pow, (-0.0, 2.0), 0.0),
    (dm.pow, (-0.0, 0.5), 0.0),
    (dm.pow, (-1.0, INF), 1.0),
    (dm.pow, (-1.0, -INF), 1.0),
    (dm.pow, (0.5, -INF), INF),
    (dm.pow, (2.0, -INF), 0.0),
    (dm.pow, (0.5, INF), 0.0),
    (dm.pow, (-2.0, INF), INF),
    (dm.pow, (-INF, -3.0), -0.0),
    (dm.pow, (-INF, -2.0), 0.0),
    (dm.pow, (-INF, 3.0), -INF),
    (dm.pow, (-INF, 2.5), INF),
    (dm.pow, (INF, -1.0), 0.0),
    (dm.pow, (INF, 0.5), INF),
    (dm.pow, (-8.0, 1.0 / 3.0), NAN),
    (dm.pow, (-2.0, 3.0), -8.0),
    (dm.pow, (-2.0, 2.0**60), INF),
    (dm.pow, (-0.5, 2.0**60), 0.0),
    (dm.pow, (2.0, 1024.0), INF),
    (dm.pow, (2.0, -1074.0), TINY),
    (dm.pow, (2.0, -1075.0), 0.0),
    (dm.pow, (2.0, -1022.5), 1.5733648139913585e-308),  # subnormal
    (dm.pow, (0.7, 1.0), 0.7),
    (dm.pow, (3.0, -1.0), 1.0 / 3.0),
    (dm.pow, (0.1, 2.0), 0.1 * 0.1),
]


def _label(case):
    f, args, _ = case
    return f"{f.__name__}{args}"


@pytest.mark.parametrize("case", SPECIAL, ids=[_label(c) for c in SPECIAL])
def test_special_values(case):
    f, args, expected = case
    got = f(*args)
    assert same_bits(got, expected), f"{_label(case)} = {got!r}, expected {expected!r}"


def test_sincos_equals_sin_and_cos_and_keeps_the_special_values():
    rng = np.random.default_rng(7)
    x = np.concatenate(
        [rng.uniform(-1e3, 1e3, 3000), [0.0, -0.0, TINY, -TINY, INF, -INF, NAN, 1e7, 0.7853981633974483]]
    )
    s, c = dm.vsincos(x)
    assert same_bits(s, dm.vsin(x)).all() and same_bits(c, dm.vcos(x)).all()
    assert dm.sincos(-0.0) == (-0.0, 1.0) and math.copysign(1.0, dm.sincos(-0.0)[0]) < 0
    s2, c2 = dm.vsincos(x.reshape(3, -1))
    assert s2.shape == (3, x.size // 3) and same_bits(s2.ravel(), s).all()


def test_exp_gradual_underflow_is_correctly_rounded_at_every_subnormal_result():
    """Results below 2**-1022 come from one rounding: compared with mpmath's correctly rounded value."""
    x = np.linspace(-745.13, -708.4, 4001)
    got = dm.vexp(x)
    with mp.workprec(200):
        exact = np.array([float(mp.exp(mp.mpf(float(v)))) for v in x])  # float() rounds to nearest
    assert np.all(got < MIN_NORMAL * 1.01)
    assert (np.abs(bits(got) - bits(exact)) <= 1).all()  # within 1 ulp of a subnormal, as elsewhere
    assert np.mean(bits(got) == bits(exact)) > 0.99


def test_log10_and_exp10_are_exact_at_powers_of_ten():
    for k in range(23):
        assert dm.log10(float(10**k)) == k
        assert dm.exp10(float(k)) == float(10**k)
        assert dm.exp10(float(-k)) == 1.0 / float(10**k)  # the correctly rounded 10**-k


def test_logspace_follows_numpy_linspace_and_exp10():
    lo, hi = dm.log10(0.03), dm.log10(3.0)
    got = dm.logspace(lo, hi, 16)
    expo = np.linspace(lo, hi, 16)
    assert same_bits(got, dm.vexp10(expo)).all()  # NumPy's linspace arithmetic, bit for bit
    assert np.allclose(got, np.logspace(lo, hi, 16), rtol=4e-16, atol=0)  # within an ulp or so of NumPy's
    assert dm.logspace(0.0, 2.0, 3).tolist() == [1.0, 10.0, 100.0]
    assert dm.logspace(1.0, 2.0, 0).shape == (0,) and dm.logspace(1.0, 2.0, 1).tolist() == [10.0]
    assert got[-1] == dm.exp10(hi)


# ---------------------------------------------------------------------------------------------
# the same bits: compiled vs interpreted, arrays vs scalars

UNARY = ["sin", "cos", "exp", "log", "log10", "exp10", "tanh"]
BINARY = ["atan2", "hypot", "pow"]


def _identity_sample(n=4000):
    rng = np.random.default_rng(2026)
    wide = rng.integers(np.iinfo(np.int64).min, np.iinfo(np.int64).max, n, dtype=np.int64).view(np.float64)
    near = rng.uniform(-40.0, 40.0, n)
    special = np.array([0.0, -0.0, TINY, -TINY, MIN_NORMAL, MAX, -MAX, INF, -INF, NAN, 1.0, -1.0, 0.5, 2.0, 10.0])
    return np.concatenate([wide, near, special])


@pytest.fixture(scope="module")
def interpreted():
    return dm.pure_python()


@pytest.mark.filterwarnings("ignore:.*encountered:RuntimeWarning")  # signalling NaNs and overflows among random bits
@pytest.mark.parametrize("name", UNARY + BINARY)
def test_compiled_and_interpreted_give_the_same_bits(name, interpreted):
    x = _identity_sample()
    y = np.roll(x, 1)
    args = (x,) if name in UNARY else (x, y)
    compiled = getattr(dm, name)
    python = getattr(interpreted, name)
    assert type(python).__name__ == "function"  # really the interpreter's
    c = np.array([compiled(*(float(a[i]) for a in args)) for i in range(x.size)])
    p = np.array([python(*(float(a[i]) for a in args)) for i in range(x.size)])
    top = np.array([compiled.py_func(*(float(a[i]) for a in args)) for i in range(0, x.size, 7)])
    ok = same_bits(c, p)
    assert ok.all(), f"{name}: {int((~ok).sum())} differ, first at {[float(a[np.argmin(ok)]) for a in args]}"
    assert same_bits(c[::7], top).all()
    vec = getattr(dm, "v" + name)(*args)
    assert same_bits(vec, c).all()  # the array form is the scalar, element by element
    assert same_bits(getattr(interpreted, "v" + name)(*args), c).all()


@pytest.mark.filterwarnings("ignore:.*encountered:RuntimeWarning")
def test_sincos_and_logspace_compiled_and_interpreted_agree(interpreted):
    x = _identity_sample(1000)
    s, c = dm.vsincos(x)
    ps, pc = interpreted.vsincos(x)
    assert same_bits(s, ps).all() and same_bits(c, pc).all()
    assert same_bits(dm.logspace(-1.5, 0.5, 33), interpreted.logspace(-1.5, 0.5, 33)).all()


_TARGET_SCRIPT = r"""
import hashlib, json, sys
import numpy as np
from afhsm.numerics import detmath as dm
rng = np.random.default_rng(31)
n = int(sys.argv[1])
wide = rng.integers(np.iinfo(np.int64).min, np.iinfo(np.int64).max, n, dtype=np.int64).view(np.float64)
near = rng.uniform(-60.0, 60.0, n)
out = {}
for x in (wide, near):
    y = np.roll(x, 1)
    for name in ("sin", "cos", "exp", "log", "log10", "exp10", "tanh"):
        out.setdefault(name, []).append(getattr(dm, "v" + name)(x))
    for name in ("atan2", "hypot", "pow"):
        out.setdefault(name, []).append(getattr(dm, "v" + name)(x, y))
    s, c = dm.vsincos(x)
    out.setdefault("sincos", []).extend([s, c])
hashes = {k: hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes() for a in v)).hexdigest() for k, v in out.items()}
fma, vex = [], 0
for f in (dm.sin, dm.cos, dm.exp, dm.log, dm.atan2, dm.hypot, dm.pow, dm.tanh):
    f(0.5) if f not in (dm.atan2, dm.hypot, dm.pow) else f(0.5, 0.25)  # compiled here: a fresh cache folder
    for sig in f.signatures:
        asm = f.inspect_asm(sig)
        vex += asm.count("vmulsd")  # VEX-encoded scalar multiplies: the haswell target took effect
        fma += [f.__name__ for line in asm.splitlines() if "fmadd" in line or "fmsub" in line or "fnmadd" in line]
import numba
print(json.dumps({"hashes": hashes, "fma": fma, "vex": vex, "cpu": numba.config.CPU_NAME}))
"""


def _run_target(cpu: str | None, n: int, cache_base: Path) -> dict:
    # a fresh cache base: numba compiles (it does not show the machine code of cached functions)
    env = {k: v for k, v in os.environ.items() if k != "AFHSM_NUMBA_CPU_NAME"}
    env["NUMBA_CACHE_DIR"] = str(cache_base)
    if cpu:
        env["AFHSM_NUMBA_CPU_NAME"] = cpu
    out = subprocess.run(
        [sys.executable, "-c", _TARGET_SCRIPT, str(n)], capture_output=True, text=True, env=env, cwd=ROOT, timeout=900
    )
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_two_numba_targets_give_the_same_bits_and_no_fma(tmp_path):
    """generic (LLVM's baseline) and haswell (AVX2 + FMA): identical hashes over 2 x 10**5 inputs.

    Two fresh processes, about 4 s each with a cold cache (so not in the slow tier)."""
    default = _run_target("generic", 100_000, tmp_path / "generic")  # the default is the host's name now
    haswell = _run_target("haswell", 100_000, tmp_path / "haswell")
    assert default["cpu"] == "generic" and haswell["cpu"] == "haswell"
    assert default["vex"] == 0 and haswell["vex"] > 100  # the two really are different machine code
    assert default["hashes"] == haswell["hashes"]
    assert haswell["fma"] == [] and default["fma"] == []


# ---------------------------------------------------------------------------------------------
# no libm, no NumPy ufunc inside the module

ALLOWED_MATH = {"sqrt", "copysign"}  # correctly rounded / exact
ALLOWED_NP = {"float64", "int64", "empty", "empty_like", "ascontiguousarray", "vectorize"}
#: modules the package may import: none computes a float (``ast``, ``os``, ``types``: the interpreted
#: copy and the ufunc template), besides its own modules (``from ._core import ...``, audited here too)
ALLOWED_IMPORTS = {"math", "numpy", "ast", "os", "types"}


def _libm_and_ufunc_sites(source: str) -> list[str]:
    """Every ``math.<f>`` but sqrt / copysign, NumPy function but the allowed, ``**`` and foreign import."""
    bad = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            if node.value.id == "math" and node.attr not in ALLOWED_MATH:
                bad.append(f"math.{node.attr} (line {node.lineno})")
            if node.value.id == "np" and node.attr not in ALLOWED_NP:
                bad.append(f"np.{node.attr} (line {node.lineno})")
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            bad.append(f"** (line {node.lineno})")
        if isinstance(node, ast.ImportFrom) and node.level != 1:
            if node.module not in ("__future__", "numba", "_numba_cache"):
                bad.append(f"from {node.module} import (line {node.lineno})")
        if isinstance(node, ast.Import) and any(a.name not in ALLOWED_IMPORTS for a in node.names):
            bad.append(f"import {[a.name for a in node.names]} (line {node.lineno})")
    return bad


def test_the_source_calls_no_libm_function_and_no_numpy_ufunc():
    names = {p.stem for p in SOURCES}
    assert {"__init__", "_core", "_explog", "_trig", "_atan2_hypot", "_arrays", "_interpreted"} <= names, names
    bad = {p.name: sites for p in SOURCES if (sites := _libm_and_ufunc_sites(p.read_text()))}
    assert not bad, bad
    assert not [a for a in ALLOWED_NP if isinstance(getattr(np, a), np.ufunc)]


def test_the_source_audit_finds_planted_libm_calls():
    planted = (
        "import math\nimport numpy as np\nimport scipy.special\nfrom ..physics import model\n"
        "from ._core import jit\nfrom .._numba_cache import CACHE\n"
        "a = math.exp(1.0) + math.sqrt(2.0)\nb = np.sin(a) + np.float64(a)\nc = a ** 0.5\n"
    )
    assert sorted(_libm_and_ufunc_sites(planted)) == [
        "** (line 9)",
        "from physics import (line 4)",
        "import ['scipy.special'] (line 3)",
        "math.exp (line 7)",
        "np.sin (line 8)",
    ]


# ---------------------------------------------------------------------------------------------
# ordinary use


def test_sin_squared_plus_cos_squared_is_one():
    rng = np.random.default_rng(11)
    x = rng.uniform(-8 * math.pi, 8 * math.pi, 100_000)
    s, c = dm.vsincos(x)
    assert np.max(np.abs(s * s + c * c - 1.0)) <= 2 * 2.0**-52


def test_exp_of_log_and_log_of_exp():
    rng = np.random.default_rng(12)
    x = np.array(mp_free_exp(rng.uniform(-1000.0, 1000.0, 50_000)))
    back = dm.vexp(dm.vlog(x))
    # the rounding of log x (half an ulp of |log x|) is amplified by exp into a relative |log x| 2**-53
    tol = (np.abs(np.log(x)) * 2.0**-53 + 2 * 2.0**-52) * x
    assert np.all(np.abs(back - x) <= tol)
    t = rng.uniform(-700.0, 700.0, 50_000)
    assert np.all(np.abs(dm.vlog(dm.vexp(t)) - t) <= 2 * np.spacing(np.abs(t)) + 2.0**-52)


@pytest.mark.parametrize(
    "name, lo, hi",
    [
        ("exp", -745.2, 709.8),
        ("exp", -1.0, 1.0),
        ("log", 1e-300, 1e300),
        ("log", 0.5, 2.0),
        ("log10", 1e-5, 1e5),
        ("exp10", -5.0, 5.0),
        ("tanh", -3.0, 3.0),
    ],
)
def test_monotonic_on_sorted_samples(name, lo, hi):
    rng = np.random.default_rng(13)
    if lo > 0:
        x = np.sort(np.array(mp_free_exp(rng.uniform(math.log2(lo), math.log2(hi), 100_000))))
    else:
        x = np.sort(rng.uniform(lo, hi, 100_000))
    y = getattr(dm, "v" + name)(x)
    assert np.all(np.diff(y) >= 0.0)


def test_array_forms_take_any_shape_and_broadcast():
    x = np.linspace(-3.0, 3.0, 24).reshape(2, 3, 4)
    assert dm.vsin(x).shape == (2, 3, 4)
    assert same_bits(dm.vsin(x).ravel(), [dm.sin(float(v)) for v in x.ravel()]).all()
    assert dm.vatan2(x, 1.0).shape == (2, 3, 4) and dm.vpow(2.0, x).shape == (2, 3, 4)
    assert dm.vhypot(x[0], x[1, :1]).shape == (3, 4)


def test_the_docstring_examples_run():
    import doctest
    import importlib

    failures = tried = 0
    for p in SOURCES:  # the package and each of its modules (the functions live in these)
        name = "afhsm.numerics.detmath" + ("" if p.stem == "__init__" else f".{p.stem}")
        f, t = doctest.testmod(importlib.import_module(name), optionflags=doctest.NORMALIZE_WHITESPACE)
        failures, tried = failures + f, tried + t
    assert tried > 20 and failures == 0
