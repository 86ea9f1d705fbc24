"""Fuzzy basis of Eqs (35), (57)-(67)."""

import numpy as np
import pytest

from afhsm.physics.fuzzy import RULE_OFFSETS, fuzzy_basis, psi_d

C = np.array([0.1, 0.1, 0.1, 0.2, 0.2, 0.2])  # Eq (64)


def _direct(S1, S2, c):
    """Eq (35) written out: products of Gaussian memberships, normalised."""
    e = np.concatenate([S1, S2])
    prods = np.array([np.prod(np.exp(-((e - k * c) ** 2))) for k in RULE_OFFSETS])
    return prods / prods.sum()


def test_matches_the_printed_definition(rng):
    for _ in range(100):
        S1, S2 = rng.normal(0, 0.5, 3), rng.normal(0, 0.5, 3)
        np.testing.assert_allclose(fuzzy_basis(S1, S2, C), _direct(S1, S2, C), rtol=1e-12)


@pytest.mark.parametrize("scale", [0.0, 1e-3, 1.0, 1e3, 1e8, 1e150])
def test_sums_to_one_and_finite_for_huge_errors(scale, rng):
    for _ in range(20):
        S1, S2 = rng.normal(0, scale, 3), rng.normal(0, scale, 3)
        psi = fuzzy_basis(S1, S2, C)
        assert np.all(np.isfinite(psi)) and np.all(psi >= 0)
        assert psi.sum() == pytest.approx(1.0, abs=1e-12)


def test_large_positive_error_selects_the_outermost_rule():
    psi = fuzzy_basis([1e6] * 3, [1e6] * 3, C)
    assert psi[0] == pytest.approx(1.0)  # rule 1, centred at +3 c_j (Eq 57)


def test_zero_error_is_symmetric():
    psi = fuzzy_basis(np.zeros(3), np.zeros(3), C)
    np.testing.assert_allclose(psi, psi[::-1])
    assert psi.argmax() == 3  # rule 4, centred at 0 (Eq 60)


def test_psi_d_block_structure(rng):
    S1, S2 = rng.normal(size=3), rng.normal(size=3)
    P = psi_d(S1, S2, C)
    assert P.shape == (3, 21)
    psi = fuzzy_basis(S1, S2, C)
    for i in range(3):
        np.testing.assert_allclose(P[i, 7 * i : 7 * i + 7], psi)
        assert np.count_nonzero(P[i]) == 7


def test_nan_input_rejected():
    with pytest.raises(ValueError, match="S2"):
        fuzzy_basis(np.zeros(3), [0, np.nan, 0], C)
