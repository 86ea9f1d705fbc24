"""The scalar setup pass's plant dynamics (``corners_accel`` of tests/_reference_kernels.py, the reference
of the lane pass) are the model's (afhsm.physics.model.plant_accel).

The a priori gain bounds evaluate Eq (1) for every corner of the uncertainty box with
its own copy of the arithmetic of ``plant_accel`` (it shares T(w) and the friction between
corners of equal h and r).  Here both are evaluated at random states, torques,
disturbances, friction settings and parameter sets (the box corners of random nominal
robots and of Table 2, and plants that differ in r too), and must agree to 1e-12
relative.  The same comparison run on a copy with one term perturbed must fail: the
check can tell a wrong term from round-off.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from afhsm.config import default_config
from afhsm.engine.design import box_corners
from afhsm.physics import model as M
from tests import _reference_kernels as ref

RTOL = 1e-12
N_SETS = 60
N_STATES = 8


def _random_robot(rng) -> M.RobotParams:
    return M.RobotParams(
        r=rng.uniform(0.02, 0.1),
        l=rng.uniform(0.0, 0.05),
        d=rng.uniform(0.1, 0.4),
        m1=rng.uniform(0.1, 1.0),
        m2=rng.uniform(1.0, 10.0),
        I1=rng.uniform(1e-4, 1e-3),
        I2=rng.uniform(0.01, 0.1),
        psi=rng.uniform(-0.5, 0.5),
    )


def _plant_sets(rng):
    """(C, NQ) derived constants: box corners (pairs share h, all share r) and mixed plants
    (h changes, or r alone: the friction's wheel speeds scale with 1/r)."""
    table2 = M.RobotParams.from_config(default_config()["robot"])
    sets = [box_corners(table2, 0.6)]
    for _ in range(N_SETS):
        nominal = _random_robot(rng)
        corners = box_corners(nominal, rng.uniform(0.05, 0.8))
        sets.append(corners)
        other_r = replace(corners[2], r=corners[2].r * rng.uniform(0.5, 2.0))  # same h, other r
        mixed = corners[:3] + [other_r] + [_random_robot(rng) for _ in range(2)] + corners[3:5]
        sets.append(mixed)
        sets.append([mixed[i] for i in rng.permutation(len(mixed))])
    return [np.stack([M.derived_constants(p.as_array()) for p in plants]) for plants in sets]


def _cases(seed=20261219):
    rng = np.random.default_rng(seed)
    for qts in _plant_sets(rng):
        for _ in range(N_STATES):
            x = np.concatenate([rng.uniform(-5, 5, 2), rng.uniform(-2 * np.pi, 2 * np.pi, 1), rng.normal(0, 1.5, 3)])
            tau = rng.uniform(-2.0, 2.0, 4)
            delta = rng.normal(0.0, 1.0, 3)
            f = rng.uniform(0.0, 0.5, 4)
            eps = float(rng.choice([0.0, 0.05]))
            yield qts, x, tau, delta, f, eps, int(rng.integers(0, 2))


def _worst_mismatch(corners_accel) -> float:
    """Largest |corners_accel - plant_accel| / |plant_accel| over all cases (per plant, max-norm)."""
    worst = 0.0
    T = np.empty((4, 3))
    out = np.empty(3)
    for qts, x, tau, delta, f, eps, ws in _cases():
        acc = np.empty((qts.shape[0], 3))
        corners_accel(qts, math.sin(x[2]), math.cos(x[2]), x, tau, delta, f, eps, ws, np.empty((4, 3)), acc)
        for k in range(qts.shape[0]):
            M.plant_accel(qts[k], x, tau, delta, f, eps, ws, T, out)
            scale = max(np.abs(out).max(), 1e-300)
            worst = max(worst, float(np.abs(acc[k] - out).max() / scale))
    return worst


def test_setup_dynamics_equal_the_model():
    assert _worst_mismatch(ref.corners_accel) <= RTOL


def test_setup_dynamics_equal_the_model_uncompiled():
    """The Python body of the helper (what the perturbations below edit) passes too."""
    assert _worst_mismatch(ref.corners_accel.py_func) <= RTOL


def _coriolis_sign_flipped(q, s, c, thdot):
    a, b = M.coriolis_times_wdot(q, s, c, thdot)
    return -a, -b


def _friction_off_by_1e9(q, T, v0, v1, v2, f, eps):
    return tuple(v * (1.0 + 1e-9) for v in M.friction_generalised(q, T, v0, v1, v2, f, eps))


def _offdiag_swapped(q, s, c):
    a, b = M.inertia_offdiag(q, s, c)
    return b, a


@pytest.mark.parametrize(
    "name, wrong",
    [
        ("coriolis_times_wdot", _coriolis_sign_flipped),
        ("friction_generalised", _friction_off_by_1e9),
        ("inertia_offdiag", _offdiag_swapped),
    ],
)
def test_a_perturbed_term_fails_the_comparison(monkeypatch, name, wrong):
    monkeypatch.setattr(ref, name, wrong)  # the helper's Python body reads the module's globals
    assert _worst_mismatch(ref.corners_accel.py_func) > RTOL
