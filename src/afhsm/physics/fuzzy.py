"""Fuzzy basis psi_d(S1, S2) of the AFHSM estimator, paper Eqs (32)-(37), (57)-(68).

Seven rules on six inputs ``e = [S1_x, S1_y, S1_theta, S2_x, S2_y, S2_theta]``.
Rule ``l`` (l = 1..7) uses for every input j the Gaussian membership

    mu_{A_j^{il}}(e_j) = exp(-(e_j - k_l c_j)^2),   k_l = 3, 2, 1, 0, -1, -2, -3

(Eqs 57-63, unit width, centres ``c`` of Eq 64), and the normalised firing
strength (Eqs 35, 67)

    psi_l = prod_j mu_{A_j^l}(e_j) / sum_k prod_j mu_{A_j^k}(e_j).

The same basis serves the three outputs i = 1, 2, 3 (the rules of Sec 4.2 do not
depend on i), so psi_d of Eq (65) is ``blockdiag(psi^T, psi^T, psi^T)`` and
``lambda_hat_i = psi . Lambda_i`` (Eq 32).  The products are evaluated in the log
domain with the largest exponent subtracted, so the basis stays finite and sums
to one for arbitrarily large errors.

Input scaling (``control.membership_scaling: error_scale``, not in the paper):
every input is divided by a scale ``s_j`` before the memberships,
``mu(e_j / s_j)``, so that millimetre errors span the +-3 c_j range of the rule
centres; ``s_j = 1`` is the paper's rule base.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import detmath
from ..numerics._numba_cache import CACHE

__all__ = ["N_RULES", "RULE_OFFSETS", "fuzzy_basis", "psi_d"]

N_RULES = 7
#: k_l of Eqs (57)-(63): rule l is centred at k_l * c_j
RULE_OFFSETS = np.array([3.0, 2.0, 1.0, 0.0, -1.0, -2.0, -3.0])


@njit(cache=CACHE, inline="always")
def basis_values(v, i_s1, i_s2, c, i_c, w, i_w, out, i_out):
    """Normalised firing strengths psi_l, Eq (67), of the inputs
    S1 = v[i_s1:i_s1+3], S2 = v[i_s2:i_s2+3] with centres c[i_c:i_c+6], each
    input first multiplied by w[i_w:i_w+6] (1 / input scale s_j; all ones = the
    paper's memberships); writes out[i_out:i_out+7].  (Offsets instead of
    slices: no array views on the hot path.)

    Since prod_j exp(-(e_j - k c_j)^2) = exp(-|e|^2) exp(2 k c.e - k^2 |c|^2)
    and exp(-|e|^2) is common to all rules, it cancels in Eq (35):
    psi_l = softmax_l(2 k_l z - k_l^2 |c|^2) with the scalar z = c . e
    (z = sum_j c_j e_j / s_j with input scaling).
    """
    z = 0.0
    cc = 0.0
    for j in range(3):
        z += c[i_c + j] * v[i_s1 + j] * w[i_w + j] + c[i_c + 3 + j] * v[i_s2 + j] * w[i_w + 3 + j]
        cc += c[i_c + j] * c[i_c + j] + c[i_c + 3 + j] * c[i_c + 3 + j]
    amax = -math.inf
    for l in range(7):
        k = 3.0 - l  # rule l is centred at k_l c_j
        a = 2.0 * k * z - k * k * cc
        out[i_out + l] = a
        if a > amax:
            amax = a
    tot = 0.0
    for l in range(7):
        e = detmath.exp(out[i_out + l] - amax)
        out[i_out + l] = e
        tot += e
    inv = 1.0 / tot
    for l in range(7):
        out[i_out + l] *= inv


def fuzzy_basis(S1, S2, centres, input_scale=None) -> np.ndarray:
    """Normalised rule strengths psi(S1, S2), Eq (67), shape (7,).

    Parameters
    ----------
    S1, S2 : array_like, shape (3,)
        Sliding variables (m, m, rad) and (m/s, m/s, rad/s), Eqs (25)-(26).
    centres : array_like, shape (6,)
        Membership centres c_j of Eq (64).
    input_scale : array_like, shape (6,), optional
        Input scales s_j (units of the inputs, > 0): the memberships see e_j / s_j
        (``control.membership_scaling: error_scale``).  None = all ones, the
        paper's memberships.

    Returns
    -------
    ndarray, shape (7,)
        psi_l, l = 1..7 (dimensionless, >= 0, summing to 1), rule l centred at
        ``RULE_OFFSETS[l] * c``.

    Raises
    ------
    ValueError
        A non-finite input or a non-positive ``input_scale``.

    See Also
    --------
    psi_d : the block-diagonal matrix of Eq (65) built from it.
    afhsm.physics.controllers.ControllerSpec : ``centres`` and ``input_scale`` of a run.

    Examples
    --------
    At zero error the middle rule (k = 0) fires most, symmetrically; an error far outside
    the centres' range leaves one rule, and the basis stays finite:

    >>> import afhsm
    >>> c = afhsm.default_config()["control"]["fuzzy_centres"]
    >>> c
    [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]
    >>> fuzzy_basis([0, 0, 0], [0, 0, 0], c).round(4)
    array([0.0598, 0.1265, 0.1984, 0.2305, 0.1984, 0.1265, 0.0598])
    >>> fuzzy_basis([1e3, 0, 0], [0, 0, 0], c).round(4)
    array([1., 0., 0., 0., 0., 0., 0.])
    """
    S1 = np.asarray(S1, dtype=np.float64).reshape(3)
    S2 = np.asarray(S2, dtype=np.float64).reshape(3)
    c = np.asarray(centres, dtype=np.float64).reshape(6)
    s = np.ones(6) if input_scale is None else np.asarray(input_scale, dtype=np.float64).reshape(6)
    for name, arr in (("S1", S1), ("S2", S2), ("centres", c), ("input_scale", s)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}={arr.tolist()!r} is not finite")
    if np.any(s <= 0):
        raise ValueError(f"input_scale={s.tolist()!r} must be positive")
    out = np.empty(7)
    basis_values(np.concatenate([S1, S2]), 0, 3, c, 0, 1.0 / s, 0, out, 0)
    return out


def psi_d(S1, S2, centres, input_scale=None) -> np.ndarray:
    """Parameter matrix psi_d(S1, S2) of Eq (65), shape (3, 21).

    Parameters
    ----------
    S1, S2, centres, input_scale
        As :func:`fuzzy_basis`.

    Returns
    -------
    ndarray, shape (3, 21)
        ``blockdiag(psi^T, psi^T, psi^T)``, so ``lambda_hat = psi_d @ Lambda.ravel()``
        for the (3, 7) adaptive parameters Lambda (Eq 32).

    Raises
    ------
    ValueError
        As :func:`fuzzy_basis`.

    Examples
    --------
    >>> import afhsm
    >>> c = afhsm.default_config()["control"]["fuzzy_centres"]
    >>> P = psi_d([0.1, 0, 0], [0.2, 0, 0], c)
    >>> P.shape, P[1, 7:14].round(4).tolist() == fuzzy_basis([0.1, 0, 0], [0.2, 0, 0], c).round(4).tolist()
    ((3, 21), True)
    """
    psi = fuzzy_basis(S1, S2, centres, input_scale)
    out = np.zeros((3, 3 * N_RULES))
    for i in range(3):
        out[i, i * N_RULES : (i + 1) * N_RULES] = psi
    return out
