"""What a configuration asks of the machine, estimated before any job is scheduled.

Each study's closed-loop runs are counted from the configuration (the same loops the
studies run, to within their inner details) and weighed in plant RK4 steps (run length ×
control rate × substeps).  :func:`check` refuses a pipeline whose estimate exceeds
:data:`MAX_TOTAL_STEPS`: a typo such as ``sobol_n: 1000000`` stops with the number
named instead of occupying two cores for days.  The limit is about 12 CPU-hours at
:data:`NS_PER_STEP` (measured in docs/performance.md); a cluster run sets
``AFHSM_MAX_PLANT_STEPS`` higher.
"""

from __future__ import annotations

import math

from ..config import run_seconds
from ..plumbing.envvars import positive_number
from ..plumbing.rules import GAIN_RULES

__all__ = [
    "MAX_TOTAL_STEPS",
    "LIMIT_ENV",
    "NS_PER_STEP",
    "NS_PER_POINT_STEP",
    "SHARD_SECONDS",
    "SHARD_MIN_SECONDS",
    "choice_count",
    "design_points",
    "estimate",
    "check",
    "shard_plan",
]

#: most plant steps of a whole pipeline (about 12 CPU-hours at NS_PER_STEP)
MAX_TOTAL_STEPS = 1e11
#: environment variable that raises the limit (a cluster run)
LIMIT_ENV = "AFHSM_MAX_PLANT_STEPS"
#: the compiled loop's cost per plant step, ns, rounded up from docs/performance.md's measurement
NS_PER_STEP = 450
#: a multiverse design point's cost per plant step with its setup (validation, spline, the a
#: priori corner pass) included, ns: the upper end of what docs/performance.md records for the
#: Morris points ("Other measurements"), so shards err short
NS_PER_POINT_STEP = 1000
#: estimated CPU seconds a multiverse job aims at: under the "about 2 minutes" limit with a
#: factor 2 for the estimate's error, and long enough that a job's start (Python, imports, the
#: numba cache: about 2 s) is a few per cent of it
SHARD_SECONDS = 60.0
#: no job is planned shorter than this (while the study has that much work)
SHARD_MIN_SECONDS = 10.0
#: the paper's comparative claims a flip search bisects (paper_check/claims.yaml)
_CLAIMS = 7


def design_points(mv: dict, k: int) -> int:
    """Points of the multiverse design with ``k`` choices: Morris r (k + 1), Saltelli N (k + 2)."""
    return mv["morris_trajectories"] * (k + 1) if mv["method"] == "morris" else mv["sobol_n"] * (k + 2)


def estimate(cfg: dict, n_choices: int) -> dict[str, float]:
    """Plant steps per study of a validated ``cfg`` whose multiverse has ``n_choices`` choices."""
    names = list(cfg["scenarios"])
    ctl = cfg["control"]
    run = sum(run_seconds(cfg, n) * ctl["rate_hz"] * ctl["substeps"] for n in names)  # one run per scenario
    pair = 2 * run  # SM and AFHSM on every scenario
    mv, rob, fr, ver = cfg["multiverse"], cfg["robustness"], cfg["fronts"], cfg["verdicts"]
    k = n_choices
    points = design_points(mv, k)
    per_point = pair * len(mv["gain_rules"]) * mv["noise_seeds"]
    flips = len(mv["flip_choices"] or range(k)) * (mv["flip_grid"] + mv["flip_bisections"] * _CLAIMS)
    refine = sum({"substeps_double": 2, "substeps_quadruple": 4}[r] for r in ver["resolution_refinements"])
    return {
        "paper runs and saturation runs": 2 * pair,
        "gain rules and equal gain": pair * (len(GAIN_RULES) + 2),
        "resolution": pair * len(GAIN_RULES) * (1 + refine),
        "control rate": pair * sum(r / ctl["rate_hz"] for r in ver["control_rates_hz"]),
        "fronts": run * (fr["gamma_scales"] * (3 + len(fr["adaptation_rates"])) + 1) * (1 + fr["plant_draws"]),
        "robustness": run * len(rob["levels"]) * rob["draws_per_level"] * (2 + len(rob["baselines"]))
        + pair * len(rob["gain_map"]["gamma_scales"]) * len(rob["gain_map"]["adaptation_rates"])
        + pair * len(rob["saturation"]["tau_limits"]),
        "multiverse design": points * per_point,
        "multiverse flips": flips * per_point,
    }


def choice_count(assumptions, cfg: dict) -> int:
    """The multiverse's number of choices, counted as :func:`afhsm.study.multiverse.runs.load_choices`
    selects them (a ``range:`` of kind != none whose key is in ``cfg``) without checking the
    values: the estimate must not refuse a configuration whose defaults lie outside the ranges."""
    from ..config import get_key
    from ..plumbing.strict_yaml import load_yaml

    entries = load_yaml(assumptions) or []
    n = 0
    for e in entries if isinstance(entries, list) else []:
        rng = e.get("range") if isinstance(e, dict) else None
        if not rng or rng.get("kind") == "none":
            continue
        keys = [f"{e['key']}.{k}" for k in rng["per_key"]] if "per_key" in rng else [e["key"]]
        for key in keys:
            try:
                get_key(cfg, key)
            except KeyError:
                continue
            n += 1
    return n


def check(cfg: dict, n_choices: int) -> float:
    """The estimate's total, or ``ValueError`` naming the largest study when it exceeds the limit.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration.
    n_choices : int
        The multiverse's number of choices (:func:`choice_count`).

    Returns
    -------
    float
        Plant RK4 steps of the whole pipeline (:func:`estimate`, summed).

    Raises
    ------
    ValueError
        Over :data:`MAX_TOTAL_STEPS` (or ``AFHSM_MAX_PLANT_STEPS``), naming the largest study.

    Examples
    --------
    >>> import afhsm
    >>> from afhsm.study.workload import check
    >>> total = check(afhsm.default_config(), 12)  # the default's 12 choices
    >>> 1e8 < total < 1e11
    True
    """
    parts = estimate(cfg, n_choices)
    total = sum(parts.values())
    limit = positive_number(LIMIT_ENV, MAX_TOTAL_STEPS)  # nan, inf, 0, -1, abc refused by name
    if total > limit:
        big = max(parts, key=parts.get)
        raise ValueError(
            f"config: the pipeline would take about {total:.2g} plant steps ({total * NS_PER_STEP * 1e-9 / 3600:.3g} "
            f"CPU-hours), over the limit of {limit:.2g}; the largest part is the {big} ({parts[big]:.2g}). "
            f"A cluster run may raise the limit with {LIMIT_ENV}."
        )
    return total


def _jobs(seconds: float, cap: int) -> int:
    """Jobs for ``seconds`` of estimated work: each about :data:`SHARD_SECONDS` or less, none
    under :data:`SHARD_MIN_SECONDS`, two at least when both would reach that (two cores), at most ``cap``."""
    n = max(1, math.ceil(seconds / SHARD_SECONDS))
    if seconds >= 2 * SHARD_MIN_SECONDS:
        n = max(n, 2)
    n = min(n, max(1, math.floor(seconds / SHARD_MIN_SECONDS)))
    return max(1, min(n, cap))


def shard_plan(cfg: dict, n_choices: int) -> dict[str, int]:
    """Number of Snakemake jobs of the multiverse's design runs and of its flip search.

    ``multiverse.shards`` an integer: that many of each (as before).  ``"auto"``: from the
    estimated work of each (:func:`estimate`, weighed at :data:`NS_PER_POINT_STEP`), about
    :data:`SHARD_SECONDS` of one core per job; the flip search is split by choice, so it has
    at most one job per searched choice.  The results do not depend on either number (a
    point's seed is its index; the flips are merged by choice).  Returns
    ``{"design": shards, "flips": parts, "design_s": ..., "flips_s": ...}`` (the estimates, s).
    """
    parts = estimate(cfg, n_choices)
    mv = cfg["multiverse"]
    design_s = parts["multiverse design"] * NS_PER_POINT_STEP * 1e-9
    flips_s = parts["multiverse flips"] * NS_PER_POINT_STEP * 1e-9
    n_flip_choices = len(mv["flip_choices"] or range(n_choices))
    if mv["shards"] != "auto":
        n = int(mv["shards"])
        return {"design": n, "flips": n, "design_s": design_s, "flips_s": flips_s}
    points = design_points(mv, n_choices)
    return {
        "design": _jobs(design_s, max(1, points)),
        "flips": _jobs(flips_s, max(1, n_flip_choices)),
        "design_s": design_s,
        "flips_s": flips_s,
    }
