"""Hold fractions' intervals (a bootstrap over Morris trajectories, Wilson) and the sensitivity indices."""

from __future__ import annotations

import math

import numpy as np

from ..._stats import wilson
from ..runs import Choice, problem

#: bootstrap replicates of a hold-fraction interval over Morris trajectories
BOOTSTRAP_REPLICATES = 2000


def trajectory_bootstrap(holds, block: int, seed: int, confidence: float = 0.95, defined=None) -> tuple[float, float]:
    """Percentile interval of a hold fraction resampling whole Morris trajectories.

    The points of one trajectory (``block`` = k + 1 consecutive rows) differ in one
    choice at a time and are strongly correlated; the r trajectories are the
    independent units.  ``holds`` (n,) bool; ``BOOTSTRAP_REPLICATES`` resamples of the
    r trajectories with replacement, drawn from ``default_rng([seed, 1])``.
    ``defined`` (n,) bool: only these points count (a gain rule undefined elsewhere);
    each replicate's fraction is its holds over its defined points.
    """
    h = np.asarray(holds, dtype=np.float64).reshape(-1, block)
    rng = np.random.default_rng([int(seed), 1])
    idx = rng.integers(0, len(h), size=(BOOTSTRAP_REPLICATES, len(h)))
    if defined is None:
        per = h.mean(axis=1)  # each trajectory's fraction; every trajectory has the same size
        reps = np.sort(per[idx].sum(axis=1) / len(per))  # a sum per row, not a CPU-dispatched mean
    else:
        d = np.asarray(defined, dtype=np.float64).reshape(-1, block)
        k, m = (h * d).sum(axis=1), d.sum(axis=1)
        reps = np.sort(k[idx].sum(axis=1) / np.maximum(m[idx].sum(axis=1), 1.0))
    a = (1.0 - confidence) / 2.0
    lo = reps[int(math.floor(a * (BOOTSTRAP_REPLICATES - 1)))]
    hi = reps[int(math.ceil((1.0 - a) * (BOOTSTRAP_REPLICATES - 1)))]
    return (float(lo), float(hi))


def fraction_interval(holds, mv: dict, n_choices: int, defined=None) -> tuple[float, float, str]:
    """(low, high, method) of a hold fraction: a trajectory bootstrap for Morris, Wilson for Sobol.

    ``defined`` (n,) bool or None (all): the points that count (see :func:`trajectory_bootstrap`).
    """
    holds = np.asarray(holds, bool)
    if mv["method"] == "morris":
        return (
            *trajectory_bootstrap(holds, n_choices + 1, int(mv["seed"]), defined=defined),
            "bootstrap over Morris trajectories",
        )
    if defined is not None:
        d = np.asarray(defined, bool)
        return (*wilson(int(holds[d].sum()), int(d.sum())), "wilson")
    return (*wilson(int(holds.sum()), len(holds)), "wilson")


def morris_indices(choices: list[Choice], X: np.ndarray, Y: np.ndarray, levels: int, seed: int) -> list[dict]:
    """Morris mu, mu*, sigma (and the mu* confidence) per choice, SALib."""
    from SALib.analyze import morris

    r = morris.analyze(problem(choices), X, np.asarray(Y, float), num_levels=levels, seed=seed)
    return [
        {
            "choice": c.name,
            "mu": float(r["mu"][i]),
            "mu_star": float(r["mu_star"][i]),
            "mu_star_conf": float(r["mu_star_conf"][i]),
            "sigma": float(r["sigma"][i]),
        }
        for i, c in enumerate(choices)
    ]


def morris_without_diverged(
    choices: list[Choice], X: np.ndarray, Y: np.ndarray, diverged, levels: int, seed: int
) -> list[dict]:
    """Morris mu* and sigma over the trajectories that hold no diverged run.

    A diverged run enters the elementary effects as +-Y_CLIP, so one such point can
    carry the mu* of the choices stepped next to it.  ``diverged`` (n,) bool marks
    the points; the design's trajectories are its blocks of k + 1 rows.  Returns per
    choice ``mu_star_no_diverged``, ``sigma_no_diverged`` and
    ``trajectories_no_diverged`` (the number kept; NaN indices when fewer than 2).
    """
    k1 = len(choices) + 1
    n_traj = len(X) // k1
    bad = np.asarray(diverged, bool).reshape(n_traj, k1).any(axis=1)
    keep = np.flatnonzero(~bad)
    if len(keep) < 2:
        nan = float("nan")
        return [
            {"choice": c.name, "mu_star_no_diverged": nan, "sigma_no_diverged": nan, "trajectories_no_diverged": 0}
            for c in choices
        ]
    rows = (keep[:, None] * k1 + np.arange(k1)).ravel()
    idx = morris_indices(choices, X[rows], np.asarray(Y, float)[rows], levels, seed)
    return [
        {
            "choice": r["choice"],
            "mu_star_no_diverged": r["mu_star"],
            "sigma_no_diverged": r["sigma"],
            "trajectories_no_diverged": int(len(keep)),
        }
        for r in idx
    ]


def sobol_indices(choices: list[Choice], Y: np.ndarray, seed: int) -> list[dict]:
    """First- and total-order Sobol indices with 95 % confidence, SALib (Saltelli design)."""
    from SALib.analyze import sobol

    r = sobol.analyze(problem(choices), np.asarray(Y, float), calc_second_order=False, seed=seed)
    return [
        {
            "choice": c.name,
            "S1": float(r["S1"][i]),
            "S1_conf": float(r["S1_conf"][i]),
            "ST": float(r["ST"][i]),
            "ST_conf": float(r["ST_conf"][i]),
        }
        for i, c in enumerate(choices)
    ]
