"""Error-versus-effort fronts over each controller's own tuning: ``results/fronts/``.

    afhsm fronts         --config C --scenario S --out results/fronts/runs_S.csv
    afhsm fronts-analyse --config C --claims K --resolution R --outdir results/fronts runs_*.csv

No gain rule decides these verdicts.  For every scenario each controller is run
over its own tuning (config ``fronts``): gamma = scale x SM's fair gamma of the
scenario on one log-spaced grid for every controller (so AFHSM at eta = 0 meets SM
at equal gamma), AFHSM also over its adaptation rate eta; the baselines sm_tanh
(gamma, its layer following gamma) and sta (k2 x scale, k1 x sqrt(scale)) the same
way, ct_lqr (no robust gain) as one point.  From the same runs:

``runs.csv``
    one row per scenario x controller x setting, with ``gamma_x``, ``gamma_y``,
    ``gamma_theta``, ``eta``, the simulate keyword arguments that reproduce it
    (``overrides``, JSON) and every metric of :data:`afhsm.metrics.METRIC_NAMES`;
``dominance.csv``
    per (error claim, effort claim) pair and judged metric pair: along the common
    effort range, the best AFHSM error at or below each effort against the best SM
    error (the Pareto fronts as staircases); the largest ratio is judged by
    paper_check's tie rule (``verdict`` reproduced when AFHSM's front is lower at every
    effort), ``crossing`` when the fronts cross decisively, and
    ``hypervolume_difference`` = integral of log10(SM best / AFHSM best) over
    log10(effort) on the common range (decades^2; > 0: AFHSM's front is lower);
``all_hold_pairs.csv``
    every (AFHSM setting, SM setting) pair at which every comparative claim holds on
    every scenario at once, judged by paper_check on the pair's rows.

This module runs the closed loops; the judging (``dominance.csv``, ``all_hold_pairs.csv``)
is :mod:`afhsm.study.fronts_analysis`, so that an edit of the judge reruns no simulation.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys

import numpy as np

from .. import detmath
from .._cli import command
from .._io import atomic_write_text, check_output, reading
from .._io import csv_text as _csv_text
from ..config import load_config
from ..metrics import METRIC_NAMES
from ..rules import EFFORT_CLAIMS, ERROR_CLAIMS
from ..simulate import Setup, simulate

__all__ = [
    "gamma_scales",
    "settings",
    "run_scenario",
    "pareto",
    "staircase",
    "csv_text",
    "read_runs",
    "finite_points",
    "ERROR_CLAIMS",
    "EFFORT_CLAIMS",
]

RUN_COLUMNS = (
    "scenario",
    "controller",
    "setting",
    "gamma_scale",
    "gamma_x",
    "gamma_y",
    "gamma_theta",
    "eta",
    "status",
    "overrides",
    *METRIC_NAMES,
)
DOMINANCE_COLUMNS = (
    "claim",
    "scenario",
    "error_metric",
    "effort_metric",
    "verdict",
    "crossing",
    "ratio_max",
    "ratio_min",
    "tie_limit",
    "effort_lo",
    "effort_hi",
    "hypervolume_difference",
    "afhsm_points",
    "sm_points",
)


def gamma_scales(cfg: dict) -> list[float]:
    """The log-spaced gamma scales of config ``fronts``."""
    f = cfg["fronts"]
    lo, hi, n = float(f["gamma_scale_min"]), float(f["gamma_scale_max"]), int(f["gamma_scales"])
    if not lo < hi:
        raise ValueError(f"fronts.gamma_scale_min={lo!r} must be below fronts.gamma_scale_max={hi!r}")
    # detmath's logspace/log10: np.logspace is NumPy's CPU-dispatched power (another last bit on AVX-512)
    return [float(x) for x in detmath.logspace(detmath.log10(lo), detmath.log10(hi), n)]


def settings(cfg: dict, scenario: str) -> list[tuple[str, str, float, dict]]:
    """``(controller, setting id, gamma scale, simulate overrides)`` of every run of a scenario."""
    g = Setup.build(scenario, "sm", cfg).gains
    base = np.asarray(g["sm"], dtype=np.float64)
    out = []
    for s in gamma_scales(cfg):
        gamma = [float(v) for v in s * base]
        out.append(("sm", f"s{s:.4g}", s, {"gamma": gamma}))
        for eta in cfg["fronts"]["adaptation_rates"]:
            out.append(("afhsm", f"s{s:.4g}_eta{float(eta):g}", s, {"gamma": gamma, "eta": float(eta)}))
        if "sm_tanh" in cfg["fronts"]["baselines"]:
            out.append(("sm_tanh", f"s{s:.4g}", s, {"gamma": gamma}))
        if "sta" in cfg["fronts"]["baselines"]:
            k1 = [float(v) for v in math.sqrt(s) * np.asarray(g["sta_k1"])]
            k2 = [float(v) for v in s * np.asarray(g["sta_k2"])]
            out.append(("sta", f"s{s:.4g}", s, {"sta_k1": k1, "sta_k2": k2}))
    if "ct_lqr" in cfg["fronts"]["baselines"]:
        out.append(("ct_lqr", "designed", 1.0, {}))
    return out


def plants(cfg: dict) -> list:
    """The plants of config ``fronts.plant_draws`` (None: the headline plant only)."""
    f = cfg["fronts"]
    n = int(f["plant_draws"])
    if n == 0:
        return [None]
    from ..model import UNCERTAIN_PARAMS, RobotParams

    nominal = RobotParams.from_config(cfg["robot"])
    u = float(cfg["uncertainty"])
    out = []
    for k in range(n):
        fac = np.random.default_rng([int(f["plant_seed"]), k]).uniform(1.0 - u, 1.0 + u, len(UNCERTAIN_PARAMS))
        out.append(nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, fac, strict=True))))
    return out


def _worst(cfg: dict, scenario: str, ctl: str, kw: dict, plant_list) -> dict:
    """Metrics of one setting: the headline plant's, or the worst case over the drawn plants."""
    ms = [simulate(scenario, ctl, cfg, record=None, on_divergence="return", plant=p, **kw).metrics for p in plant_list]
    bad = [m for m in ms if int(m["status"]) != 0]
    if bad:
        return bad[0]
    return {"status": 0, **{k: max(float(m[k]) for m in ms) for k in METRIC_NAMES}}


def run_scenario(cfg: dict, scenario: str) -> list[dict]:
    """Every run of one scenario (rows of ``runs.csv``): each setting's worst plant.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration (:func:`afhsm.config.resolve_config`).
    scenario : str
        A key of ``cfg['scenarios']``.

    Returns
    -------
    list of dict
        One row per controller x setting: ``scenario``, ``controller``, ``setting``,
        ``gamma_scale``, ``gamma_x``, ``gamma_y``, ``gamma_theta`` (N, N, N m), ``eta``,
        ``status`` (0 = every plant ran to the end), ``overrides`` (JSON) and every
        name of :data:`afhsm.metrics.METRIC_NAMES` (NaN where undefined).

    See Also
    --------
    settings, plants, pareto

    Examples: see tests/test_fronts.py (one run per setting and plant).
    """
    rows = []
    plant_list = plants(cfg)
    for ctl, sid, scale, kw in settings(cfg, scenario):
        m = _worst(cfg, scenario, ctl, kw, plant_list)
        gamma = kw.get("gamma", [math.nan] * 3)
        eta = kw.get("eta", float(cfg["control"]["adaptation_rate"]) if ctl == "afhsm" else math.nan)
        rows.append(
            {
                "scenario": scenario,
                "controller": ctl,
                "setting": sid,
                "gamma_scale": scale,
                "gamma_x": float(gamma[0]),
                "gamma_y": float(gamma[1]),
                "gamma_theta": float(gamma[2]),
                "eta": float(eta),
                "status": int(m["status"]),
                "overrides": json.dumps(kw, sort_keys=True),
                **{k: float(m.get(k, math.nan)) for k in METRIC_NAMES},
            }
        )
    return rows


# ----------------------------------------------------------------------------- fronts
def pareto(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The non-dominated (effort, error) points, by increasing effort (both minimised)."""
    out: list[tuple[float, float]] = []
    for e, err in sorted(points):
        if not out or err < out[-1][1]:
            out.append((e, err))
    return out


def staircase(front: list[tuple[float, float]], effort: float) -> float:
    """The best error at effort <= ``effort`` on a front (inf when none)."""
    best = math.inf
    for e, err in front:
        if e <= effort:
            best = err
        else:
            break
    return best


def finite_points(rows, ctl, x, y):
    """(x, y) of controller ``ctl``'s runs with status 0 (ok) and both values finite and > 0 (log axes)."""
    return [
        (float(r[x]), float(r[y]))
        for r in rows
        if r["controller"] == ctl
        and int(r["status"]) == 0
        and math.isfinite(float(r[x]))
        and math.isfinite(float(r[y]))
        and float(r[x]) > 0
        and float(r[y]) > 0
    ]


# ----------------------------------------------------------------------------- files
def csv_text(rows, columns) -> str:
    """CSV text of ``rows`` (``repr`` floats, empty cells for None): :func:`afhsm._io.csv_text`."""
    return _csv_text(rows, columns, extra="ignore")


def read_runs(paths) -> list[dict]:
    """Rows of ``runs_*.csv`` files with numbers as floats (status as int)."""
    out = []
    for p in paths:
        with open(p, newline="", encoding="utf-8") as fh, reading(p, "fronts runs CSV"):
            for r in csv.DictReader(fh):
                for k in ("gamma_scale", "gamma_x", "gamma_y", "gamma_theta", "eta", *METRIC_NAMES):
                    r[k] = float(r[k])
                r["status"] = int(r["status"])
                out.append(r)
    return out


@command("afhsm fronts")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm fronts",
        description="Every run of the error-versus-effort fronts of one scenario (each controller over its own tuning).",
    )
    ap.add_argument("--config", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--out", required=True, help="results/fronts/runs_<scenario>.csv")
    args = ap.parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = load_config(args.config)
    if args.scenario not in cfg["scenarios"]:
        raise ValueError(f"--scenario {args.scenario!r} is not a scenario of {args.config}")
    atomic_write_text(args.out, csv_text(run_scenario(cfg, args.scenario), RUN_COLUMNS))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
