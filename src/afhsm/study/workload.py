"""What a configuration asks of the machine, estimated before any job is scheduled.

Each study's closed-loop runs are counted from the configuration (the same loops the
studies run, to within their inner details) and weighed in plant RK4 steps (run length ×
control rate × substeps).  :func:`check` refuses a pipeline whose estimate exceeds
:data:`MAX_TOTAL_STEPS`: a typo such as ``sobol_n: 1000000`` stops with the number
named instead of occupying two cores for days.  The limit is about 12 CPU-hours at the
measured 450 ns per step; a cluster run sets ``AFHSM_MAX_PLANT_STEPS`` higher.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..config import run_seconds
from ..rules import GAIN_RULES

__all__ = ["MAX_TOTAL_STEPS", "LIMIT_ENV", "NS_PER_STEP", "choice_count", "estimate", "check"]

#: most plant steps of a whole pipeline (about 12 CPU-hours at NS_PER_STEP)
MAX_TOTAL_STEPS = 1e11
#: environment variable that raises the limit (a cluster run)
LIMIT_ENV = "AFHSM_MAX_PLANT_STEPS"
#: the compiled loop's measured cost per plant step, ns (README, Speed)
NS_PER_STEP = 450
#: the paper's comparative claims a flip search bisects (paper_check/claims.yaml)
_CLAIMS = 7


def estimate(cfg: dict, n_choices: int) -> dict[str, float]:
    """Plant steps per study of a validated ``cfg`` whose multiverse has ``n_choices`` choices."""
    names = list(cfg["scenarios"])
    ctl = cfg["control"]
    run = sum(run_seconds(cfg, n) * ctl["rate_hz"] * ctl["substeps"] for n in names)  # one run per scenario
    pair = 2 * run  # SM and AFHSM on every scenario
    mv, rob, fr, ver = cfg["multiverse"], cfg["robustness"], cfg["fronts"], cfg["verdicts"]
    k = n_choices
    points = mv["morris_trajectories"] * (k + 1) if mv["method"] == "morris" else mv["sobol_n"] * (k + 2)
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
    """The multiverse's number of choices, counted as :func:`afhsm.study.multiverse.load_choices`
    selects them (a ``range:`` of kind != none whose key is in ``cfg``) without checking the
    values: the estimate must not refuse a configuration whose defaults lie outside the ranges."""
    import yaml

    from .multiverse import _get

    entries = yaml.safe_load(Path(assumptions).read_text()) or []
    n = 0
    for e in entries if isinstance(entries, list) else []:
        rng = e.get("range") if isinstance(e, dict) else None
        if not rng or rng.get("kind") == "none":
            continue
        keys = [f"{e['key']}.{k}" for k in rng["per_key"]] if "per_key" in rng else [e["key"]]
        for key in keys:
            try:
                _get(cfg, key)
            except KeyError:
                continue
            n += 1
    return n


def check(cfg: dict, n_choices: int) -> float:
    """The estimate's total, or ``ValueError`` naming the largest study when it exceeds the limit."""
    parts = estimate(cfg, n_choices)
    total = sum(parts.values())
    limit = float(os.environ.get(LIMIT_ENV) or MAX_TOTAL_STEPS)
    if total > limit:
        big = max(parts, key=parts.get)
        raise ValueError(
            f"config: the pipeline would take about {total:.2g} plant steps ({total * NS_PER_STEP * 1e-9 / 3600:.3g} "
            f"CPU-hours), over the limit of {limit:.2g}; the largest part is the {big} ({parts[big]:.2g}). "
            f"A cluster run may raise the limit with {LIMIT_ENV}."
        )
    return total
