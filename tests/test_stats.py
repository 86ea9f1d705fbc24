"""study/_stats.py: the Wilson interval and normal quantile in fixed-order arithmetic, against SciPy."""

import math

import numpy as np
import pytest
import scipy.special as sp
from scipy.stats import binomtest

from afhsm.study._stats import normal_quantile, wilson


def test_normal_quantile_matches_scipy_ndtri():
    rng = np.random.default_rng(0)
    ps = np.concatenate([rng.uniform(0.0, 1.0, 10_000), 10.0 ** rng.uniform(-300.0, -1.0, 2_000)])
    ps = np.concatenate([ps, 1.0 - ps[ps > 1e-15], [0.5, 0.075, 0.925, 1e-300, 5e-324]])
    ours = np.array([normal_quantile(p) for p in ps])
    ref = sp.ndtri(ps)
    rel = np.abs(ours - ref) / np.maximum(np.abs(ref), 1e-300)
    assert rel.max() < 5e-15, rel.max()
    assert normal_quantile(0.5) == 0.0
    assert normal_quantile(0.3) == -normal_quantile(0.7)


def test_normal_quantile_within_6_ulps_of_mpmath():
    mp = pytest.importorskip("mpmath")
    rng = np.random.default_rng(1)
    ps = np.concatenate([rng.uniform(0.0, 1.0, 80), 10.0 ** rng.uniform(-300.0, -1.0, 20), [0.975, 0.025]])
    worst = 0.0
    for p in ps:
        with mp.workprec(1200):  # 2p - 1 exact for p down to 1e-300
            true = mp.sqrt(2) * mp.erfinv(2 * mp.mpf(float(p)) - 1)
        worst = max(worst, abs(float((mp.mpf(normal_quantile(p)) - true) / math.ulp(float(true)))))
    assert worst < 6.0, worst


@pytest.mark.parametrize("p", [0.0, 1.0, -0.1, 1.5, float("nan")])
def test_normal_quantile_rejects_a_non_probability(p):
    with pytest.raises(ValueError, match="not a probability"):
        normal_quantile(p)


def test_wilson_matches_scipy_binomtest_on_a_grid():
    worst = 0.0
    for n in [*range(1, 41), 100, 257, 1000, 4096]:
        for k in sorted({0, 1, n // 3, n // 2, n - 1, n}):
            for c in (0.5, 0.9, 0.95, 0.99, 0.999):
                ci = binomtest(k, n).proportion_ci(confidence_level=c, method="wilson")
                for a, b in zip(wilson(k, n, c), (ci.low, ci.high), strict=True):
                    assert (a == 0.0) == (b == 0.0) and (a == 1.0) == (b == 1.0)
                    if b != 0.0:
                        worst = max(worst, abs(a / b - 1.0))
    assert worst < 5e-14, worst  # seen 1.2e-14 (z differs by an ulp; lo = center - delta cancels)


def test_wilson_edges_and_bad_input():
    assert all(np.isnan(wilson(0, 0)))
    lo, hi = wilson(0, 40)
    assert lo == 0.0 and 0.0 < hi < 0.1
    lo, hi = wilson(40, 40)
    assert hi == 1.0 and 0.9 < lo < 1.0
    with pytest.raises(ValueError, match="k = 5 successes of n = 4"):
        wilson(5, 4)
    with pytest.raises(ValueError, match="confidence = 1.0"):
        wilson(1, 4, 1.0)
