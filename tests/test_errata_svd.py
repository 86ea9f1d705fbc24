"""study/errata.py: the fixed-sweep one-sided Jacobi singular values, against NumPy's LAPACK."""

import numpy as np
import pytest

from afhsm.config import default_robot
from afhsm.physics.model import input_matrix
from afhsm.study.errata import _singular_values


def test_singular_values_match_numpy():
    rng = np.random.default_rng(0)
    worst = 0.0
    for k in range(2000):
        a = rng.normal(size=(4, 3)) * 10.0 ** rng.uniform(-3.0, 3.0, size=3)
        if k % 3 == 0:
            a[:, rng.integers(3)] = 0.0  # rank-deficient, as T at psi = 45 deg
        if k % 5 == 0:
            a[:, 2] = 2.0 * a[:, 0] + 1e-9 * a[:, 1]  # nearly so
        if k % 7 == 0:
            a = a.T  # wide matrices too
        ref = np.linalg.svd(a, compute_uv=False)
        got = np.array(_singular_values(a))
        assert got.shape == ref.shape and np.all(np.diff(got) <= 0.0)
        worst = max(worst, float(np.max(np.abs(got - ref)) / ref[0]))
    assert worst < 1e-12, worst


def test_singular_values_of_the_input_matrix_and_its_psi45_form():
    t = input_matrix(default_robot(), 0.3)
    np.testing.assert_allclose(_singular_values(t), np.linalg.svd(t, compute_uv=False), rtol=1e-13)
    t[:, 2] = 0.0
    assert _singular_values(t)[-1] == 0.0  # an exactly zero column gives an exactly zero value


def test_singular_values_reject_a_non_matrix():
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        _singular_values(np.ones(3))
