"""Error-versus-effort fronts over each controller's own tuning: ``results/fronts/``.

    afhsm fronts run     --config C --scenario S --out results/fronts/runs_S.csv
    afhsm fronts analyse --config C --claims K --resolution R --out results/fronts runs_*.csv

No gain rule decides these verdicts.  For every scenario each controller is run
over its own tuning (config ``fronts``) on ONE grid of per-axis gamma scales, the same
for every controller (:func:`grid`): gamma = scale x SM's fair gamma of the scenario,
the scales log-spaced (:func:`afhsm.numerics.detmath.logspace`, the same bits on every CPU) plus
exact points, so that each controller's fair-rule and paper-default gains lie on its
own sweep: the scale 1 (SM's fair gamma; sm_tanh and sta are designed from it) and
AFHSM's fair gamma as a per-axis point (its ratio to SM's differs axis by axis, so no
single scale holds it).  AFHSM also runs over its adaptation rate eta (the paper's
rate among them); the baselines sm_tanh (gamma, its layer following gamma) and sta
(k2 x scale, k1 x sqrt(scale), axis by axis) and sm_int (gamma, its integral gain as
designed; its fair gamma is AFHSM's, on the grid) on the same points, ct_lqr (no robust
gain) as one point.  Every point says whether it belongs to the half-density grid
(every other log-spaced scale, both ends and the exact points kept), on which the
analysis judges every pair again.  The grid is not refined where a front bends:
a refinement driven by one controller's front would sample the controllers unalike
(the bias this grid removes) and make the grid depend on the results; the verdict
is instead checked against half the density.  From the same runs:

``runs.csv``
    one row per scenario x controller x setting, with ``gamma_x``, ``gamma_y``,
    ``gamma_theta``, ``eta``, the simulate keyword arguments that reproduce it
    (``overrides``, JSON), every metric of :data:`afhsm.physics.metrics.METRIC_NAMES`, the
    per-axis scales (``scale_x``, ``scale_y``, ``scale_theta``; ``gamma_scale`` is
    their geometric mean), ``exact`` (an inserted design point, not a log-spaced one)
    and ``half_grid`` (the point belongs to the half-density grid);
``dominance.csv``
    per (error claim, effort claim) pair and judged metric pair: along the common
    effort range, the best AFHSM error at or below each effort against the best SM
    error (the Pareto fronts as staircases); the largest ratio is judged by
    paper_check's tie rule (``tie_verdict``: reproduced when AFHSM's front is lower at
    every effort); ``verdict`` is that verdict unless the pair is ``not_comparable``
    (the common range covers less than ``fronts.min_overlap`` of either controller's
    effort range, in decades: ``overlap_afhsm``, ``overlap_sm``, ``overlap`` the
    smaller) or ``resolution_limited`` (the half-density grid judges otherwise:
    ``verdict_half``); ``beyond_low`` / ``beyond_high`` name the controller whose front
    reaches lower / higher efforts than the other's and ``*_decades`` how far;
    ``crossing`` when the fronts cross decisively, and
    ``hypervolume_difference`` = integral of log10(SM best / AFHSM best) over
    log10(effort) on the common range (decades^2; > 0: AFHSM's front is lower);
``all_hold_pairs.csv``
    every (AFHSM setting, SM setting) pair at which every comparative claim holds on
    every scenario at once, judged by paper_check on the pair's rows.

This module runs the closed loops; the judging (``dominance.csv``, ``all_hold_pairs.csv``)
is :mod:`afhsm.study.fronts.analysis`, so that an edit of the judge reruns no simulation.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import itertools
import json
import math
import sys

import numpy as np

from ...config import resolve_config
from ...engine.lane_groups import run_many
from ...engine.setup import prepare
from ...engine.simulate import Setup
from ...numerics import detmath
from ...physics.metrics import METRIC_NAMES, accumulated, finalize
from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_text, check_output, reading
from ...plumbing._io import csv_text as _csv_text
from ...plumbing.rules import EFFORT_CLAIMS, ERROR_CLAIMS

__all__ = [
    "gamma_scales",
    "grid",
    "settings",
    "run_scenario",
    "pareto",
    "staircase",
    "csv_text",
    "read_runs",
    "finite_points",
    "box_factors",
    "band_columns",
    "BAND_METRICS",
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
    "scale_x",
    "scale_y",
    "scale_theta",
    "exact",
    "half_grid",
)
#: the metrics the fronts judge (paper_check/claims.yaml: the metrics of ERROR_CLAIMS and EFFORT_CLAIMS):
#: with ``fronts.box_corners`` each gets its worst corner and the drawn plants' envelope (:func:`band_columns`)
BAND_METRICS = (
    "rmse_x",
    "rmse_y",
    "rmse_theta",
    "maxss_pos",
    "maxss_theta",
    "tau_rms_x",
    "tau_rms_y",
    "tau_rms_theta",
    "tau_peak_x",
    "tau_peak_y",
    "tau_peak_theta",
    "energy",
    "tv_x",
    "tv_y",
    "tv_theta",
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
    # added with the equal grid: the judged verdict above is never "reproduced"
    # below the minimum overlap or when half the density judges otherwise
    "tie_verdict",
    "verdict_half",
    "ratio_max_half",
    "afhsm_points_half",
    "sm_points_half",
    "afhsm_effort_lo",
    "afhsm_effort_hi",
    "sm_effort_lo",
    "sm_effort_hi",
    "overlap_afhsm",
    "overlap_sm",
    "overlap",
    "min_overlap",
    "beyond_low",
    "beyond_low_decades",
    "beyond_high",
    "beyond_high_decades",
)


def gamma_scales(cfg: dict) -> list[float]:
    """The log-spaced gamma scales of config ``fronts`` (:func:`afhsm.numerics.detmath.logspace`).

    ``np.logspace`` is not used: NumPy's CPU-dispatched ``power`` gives other bits on
    AVX-512 CPUs, and the scales are simulate inputs.
    """
    f = cfg["fronts"]
    lo, hi, n = float(f["gamma_scale_min"]), float(f["gamma_scale_max"]), int(f["gamma_scales"])
    if not lo < hi:
        raise ValueError(f"fronts.gamma_scale_min={lo!r} must be below fronts.gamma_scale_max={hi!r}")
    # detmath's logspace/log10: np.logspace is NumPy's CPU-dispatched power (another last bit on AVX-512)
    out = [float(x) for x in detmath.logspace(detmath.log10(lo), detmath.log10(hi), n)]
    out[0], out[-1] = lo, hi  # the declared ends exactly (10**log10(0.03) is 0.029999999999999995)
    return out


def _sid(s: float) -> str:
    return f"s{s:.4g}"


def grid(cfg: dict, scenario: str, prepared=None) -> list[dict]:
    """The one grid of per-axis gamma scales every controller of a scenario runs on.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration (config ``fronts``).
    scenario : str
        A key of ``cfg['scenarios']`` (the fair gains are the scenario's).

    Returns
    -------
    list of dict
        By increasing ``gamma_scale``: ``point`` (the setting id, the same in every
        scenario), ``scales`` (x, y, theta multiples of SM's fair gamma), ``gamma_scale``
        (their geometric mean), ``exact`` and ``half_grid``.  The log-spaced scales are
        :func:`gamma_scales`; the exact points are the scale 1 (SM's fair gamma, which
        sm_tanh and sta are designed from: replaces a log-spaced scale within 1e-9 of it)
        and ``afhsm_fair``, AFHSM's fair gamma over SM's axis by axis.  ``half_grid``:
        every other log-spaced scale, both ends and every exact point.
    """
    base = gamma_scales(cfg)
    g = Setup.build(scenario, "sm", cfg, prepared=prepared).gains
    sm, af = np.asarray(g["sm"], dtype=np.float64), np.asarray(g["afhsm"], dtype=np.float64)
    pts = []
    for i, s in enumerate(base):
        half = i % 2 == 0 or i == len(base) - 1
        pts.append({"point": _sid(s), "scales": (s, s, s), "gamma_scale": s, "exact": False, "half_grid": half})
    near = [p for p in pts if abs(detmath.log(p["gamma_scale"])) < 1e-9]
    for p in near:  # the design point replaces a log-spaced scale it nearly equals (same density)
        pts.remove(p)
    pts.append({"point": _sid(1.0), "scales": (1.0, 1.0, 1.0), "gamma_scale": 1.0, "exact": True, "half_grid": True})
    r = tuple(float(a / b) for a, b in zip(af, sm, strict=True))
    if len(set(r)) == 1 and any(p["scales"] == r for p in pts):
        pass  # AFHSM's fair gamma is already a point of the grid
    else:
        gm = float(detmath.exp(sum(detmath.log(v) for v in r) / 3.0))
        pts.append({"point": "afhsm_fair", "scales": r, "gamma_scale": gm, "exact": True, "half_grid": True})
    return sorted(pts, key=lambda p: p["gamma_scale"])


def adaptation_rates(cfg: dict) -> list[float]:
    """AFHSM's eta of the fronts: config ``fronts.adaptation_rates`` with the paper's
    ``control.adaptation_rate`` added when absent (AFHSM's paper-default point lies on its sweep)."""
    etas = [float(e) for e in cfg["fronts"]["adaptation_rates"]]
    eta0 = float(cfg["control"]["adaptation_rate"])
    return etas if eta0 in etas else sorted([*etas, eta0])


def settings(cfg: dict, scenario: str, prepared=None) -> list[tuple[str, str, dict, dict]]:
    """``(controller, setting id, grid point, simulate overrides)`` of every run of a scenario.

    Every controller with a gain runs at every point of :func:`grid`; AFHSM at every
    eta of :func:`adaptation_rates` too.  ``prepared``: the scenario's
    :func:`~afhsm.engine.setup.prepare` of ``cfg``, when the caller has it.
    """
    g = Setup.build(scenario, "sm", cfg, prepared=prepared).gains
    base = np.asarray(g["sm"], dtype=np.float64)
    out = []
    for p in grid(cfg, scenario, prepared):
        sc = np.asarray(p["scales"], dtype=np.float64)
        gamma = [float(v) for v in sc * base]
        sid = p["point"]
        out.append(("sm", sid, p, {"gamma": gamma}))
        for eta in adaptation_rates(cfg):
            out.append(("afhsm", f"{sid}_eta{eta:g}", p, {"gamma": gamma, "eta": eta}))
        if "sm_tanh" in cfg["fronts"]["baselines"]:
            out.append(("sm_tanh", sid, p, {"gamma": gamma}))
        if "sta" in cfg["fronts"]["baselines"]:
            k1 = [float(math.sqrt(s) * v) for s, v in zip(sc, np.asarray(g["sta_k1"]), strict=True)]
            k2 = [float(s * v) for s, v in zip(sc, np.asarray(g["sta_k2"]), strict=True)]
            out.append(("sta", sid, p, {"sta_k1": k1, "sta_k2": k2}))
        if "sm_int" in cfg["fronts"]["baselines"]:  # SM + integral action, its k_I as designed
            out.append(("sm_int", sid, p, {"gamma": gamma}))
    if "ct_lqr" in cfg["fronts"]["baselines"]:
        one = {"point": "designed", "scales": (1.0, 1.0, 1.0), "gamma_scale": 1.0, "exact": True, "half_grid": True}
        out.append(("ct_lqr", "designed", one, {}))
    return out


def draw_factors(cfg: dict) -> list[list[float]]:
    """The (d, m2, I2) multipliers of the ``fronts.plant_draws`` plants drawn in the box:
    U[1 - u, 1 + u] each, u = ``uncertainty``; draw k uses rng([plant_seed, k])."""
    f = cfg["fronts"]
    u = float(cfg["uncertainty"])
    return [
        [float(v) for v in np.random.default_rng([int(f["plant_seed"]), k]).uniform(1.0 - u, 1.0 + u, 3)]
        for k in range(int(f["plant_draws"]))
    ]


def plants(cfg: dict) -> list:
    """The plants of config ``fronts.plant_draws`` (None: the headline plant only)."""
    if int(cfg["fronts"]["plant_draws"]) == 0:
        return [None]
    from ...physics.model import UNCERTAIN_PARAMS, RobotParams

    nominal = RobotParams.from_config(cfg["robot"])
    return [nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, fac, strict=True))) for fac in draw_factors(cfg)]


#: the signs of (d, m2, I2) at the 8 corners of the box, in the order of :func:`afhsm.engine.design.box_corners`
CORNER_SIGNS = tuple(itertools.product((-1.0, 1.0), repeat=3))


def corner_label(signs) -> str:
    """``'+-+'``: d, m2, I2 at nominal x (1 + u), (1 - u), (1 + u)."""
    return "".join("+" if s > 0 else "-" for s in signs)


def box_factors(cfg: dict) -> list[list[float]]:
    """The (d, m2, I2) multipliers of the 8 corners of the ``uncertainty`` box, 1 +- u, in
    :data:`CORNER_SIGNS` order: the plants of :func:`afhsm.engine.design.box_corners`, and the
    headline plant of ``uncertainty_direction`` = those signs (the same products)."""
    u = float(cfg["uncertainty"])
    return [[1.0 + s * u for s in signs] for signs in CORNER_SIGNS]


def band_columns() -> tuple[str, ...]:
    """The columns ``runs_<S>.csv`` gains with ``fronts.box_corners``: ``draws_ok`` (drawn plants
    that ran to the end) and per metric of :data:`BAND_METRICS` ``<m>_corner`` (the corner of
    the worst value, :func:`corner_label`; empty when a corner diverged), ``<m>_draws_lo`` and
    ``<m>_draws_hi`` (the smallest and largest value over the drawn plants that ran to the end)."""
    return ("draws_ok", *(f"{m}_{k}" for m in BAND_METRICS for k in ("corner", "draws_lo", "draws_hi")))


def run_columns(cfg: dict) -> tuple[str, ...]:
    """The columns of ``runs_<S>.csv``: :data:`RUN_COLUMNS`, and :func:`band_columns` with ``fronts.box_corners``."""
    return RUN_COLUMNS + band_columns() if cfg["fronts"].get("box_corners", False) else RUN_COLUMNS


def _run_metrics(setup, status: int, stop: int, acc) -> dict:
    """``simulate(..., record=None, on_divergence="return").metrics`` of a run of ``setup`` (its accumulator)."""
    metrics = finalize(acc, setup.dt) if accumulated(acc) else {}
    metrics["status"] = int(status)
    metrics["t_stop"] = stop * setup.dt
    return metrics


def _worst(cfg: dict, scenario: str, ctl: str, kw: dict, plant_list) -> dict:
    """Metrics of one setting: the headline plant's, or the worst case over the drawn plants."""
    return _worst_of([_run_metrics(*r) for r in _setting_runs(cfg, scenario, [(ctl, "", {}, kw)], plant_list)[0]])


def _worst_of(ms: list[dict]) -> dict:
    """:func:`_worst` of each plant's ``simulate(..., record=None, on_divergence="return").metrics``."""
    bad = [m for m in ms if int(m["status"]) != 0]
    if bad:
        return bad[0]
    return {"status": 0, **{k: max(float(m[k]) for m in ms) for k in METRIC_NAMES}}


def _largest(values: list[float]) -> float:
    """The largest value; NaN when any is NaN (a metric undefined at one corner has no worst case)."""
    return math.nan if any(math.isnan(v) for v in values) else max(values)


def _noisy(cfg: dict) -> bool:
    real = cfg.get("realism", {})
    return any(float(v) > 0 for v in [*real.get("noise_w_std", ()), *real.get("noise_w_dot_std", ())])


def _box(cfg: dict, runs: list, nc: int) -> dict:
    """Metrics of one setting as the worst case over the 8 corners, with the drawn plants' envelope.

    ``runs``: ``(setup, status, stop, acc)`` of the corners (the first ``nc``), then of the draws,
    each plant's run with its own noise seeded as a single run (the metrics are those of one
    :func:`simulate` per plant where measurement noise is on, else of one
    :func:`afhsm.engine.simulate.simulate_batch` of the plants, whose robot b seeds its noise with
    seed + b: without noise the two are the same bits, and a batch finalises the accumulator of a
    run that stopped before its first judged sample too).  The judged metrics are the largest over
    the corners (NaN where a corner's is NaN); a diverged corner gives that corner's status and
    metrics, as :func:`_worst_of` does.  The draws only give the envelope of :func:`band_columns` (the
    figure's bands, over their finite values), never a judged value.
    """
    if _noisy(cfg):
        ms = [_run_metrics(s, st, stop, acc) for s, st, stop, acc in runs]
        metrics = {k: [float(m.get(k, math.nan)) for m in ms] for k in METRIC_NAMES}
    else:
        rows = [finalize(acc, s.dt) for s, _, _, acc in runs]
        metrics = {k: [float(r[k]) for r in rows] for k in METRIC_NAMES}
    st = [int(r[1]) for r in runs]
    bad = [i for i in range(nc) if st[i] != 0]
    if bad:
        out = {"status": st[bad[0]], **{k: metrics[k][bad[0]] for k in METRIC_NAMES}}
    else:
        out = {"status": 0, **{k: _largest(metrics[k][:nc]) for k in METRIC_NAMES}}
    ok = [i for i in range(nc, len(st)) if st[i] == 0]
    out["draws_ok"] = len(ok)
    for k in BAND_METRICS:
        v = metrics[k][:nc]
        w = _largest(v)
        out[f"{k}_corner"] = "" if bad or math.isnan(w) else corner_label(CORNER_SIGNS[v.index(w)])
        d = [metrics[k][i] for i in ok if not math.isnan(metrics[k][i])]
        out[f"{k}_draws_lo"] = min(d) if d else math.nan
        out[f"{k}_draws_hi"] = max(d) if d else math.nan
    return out


def _setting_runs(cfg: dict, scenario: str, all_settings: list, plant_list: list, prepared=None) -> list[list]:
    """``(setup, status, stop, acc)`` of every setting on every plant of ``plant_list`` (None: the
    headline plant), the runs of all settings at once on lanes (:func:`afhsm.engine.lane_groups.run_many`:
    each run the bits of ``simulate(..., record=None, plant=p, **overrides)``); every Setup of one
    ``prepared`` (the scenario's :func:`~afhsm.engine.setup.prepare`, made here when not given)."""
    prepared = prepare(scenario, cfg) if prepared is None else prepared
    setups = []
    for ctl, _, _, kw in all_settings:
        base = Setup.build(scenario, ctl, cfg, prepared=prepared, **kw)
        setups.append([base if p is None else dataclasses.replace(base, plant=p) for p in plant_list])
    flat = [s for row in setups for s in row]
    res = iter(run_many(flat))
    return [[(s, *next(res)[:3]) for s in row] for row in setups]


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
        ``gamma_scale``, ``gamma_x``, ``gamma_y``, ``gamma_theta`` (m/s^2, m/s^2, rad/s^2), ``eta`` (1/s^2),
        ``status`` (0 = every plant ran to the end), ``overrides`` (JSON), every
        name of :data:`afhsm.physics.metrics.METRIC_NAMES` (NaN where undefined), the per-axis
        scales ``scale_x``, ``scale_y``, ``scale_theta``, ``exact`` and ``half_grid``
        (:func:`grid`).  With config ``fronts.box_corners`` the metrics are each setting's
        worst case over the 8 corners of the box (``status`` 0: every corner ran to the end)
        and the row has the :func:`band_columns` too (its worst corner per metric, the
        ``fronts.plant_draws`` drawn plants' envelope).

    See Also
    --------
    grid, settings, plants, box_factors, pareto

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold), three log-spaced scales, AFHSM at the
    paper's eta only, ct_lqr as the one baseline:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> cfg["fronts"].update(gamma_scales=3, adaptation_rates=[2.0], baselines=["ct_lqr"])
    >>> rows = run_scenario(cfg, "short")
    >>> [(r["controller"], r["setting"], r["status"]) for r in rows][:4]
    [('sm', 's0.03', 0), ('afhsm', 's0.03_eta2', 0), ('sm', 's0.3', 0), ('afhsm', 's0.3_eta2', 0)]
    >>> [(r["setting"], round(r["rmse_pos"], 4), round(r["energy"], 4)) for r in rows if r["controller"] == "sm"]
    [('s0.03', 0.1654, 0.0749), ('s0.3', 0.0925, 0.0884), ('afhsm_fair', 0.0648, 0.1311),
     ('s1', 0.0631, 0.3567), ('s3', 0.059, 2.9904)]
    """
    rows = []
    box = bool(cfg["fronts"].get("box_corners", False))
    prepared = prepare(scenario, cfg)  # once for every setting of the scenario
    all_settings = settings(cfg, scenario, prepared)
    if box:
        from ...physics.model import UNCERTAIN_PARAMS, RobotParams

        corners, draws = box_factors(cfg), draw_factors(cfg)
        nominal = RobotParams.from_config(cfg["robot"])
        plant_list = [nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, f, strict=True))) for f in corners + draws]
    else:
        plant_list = plants(cfg)
    runs = _setting_runs(cfg, scenario, all_settings, plant_list, prepared)
    for (ctl, sid, point, kw), rs in zip(all_settings, runs, strict=True):
        m = _box(cfg, rs, len(corners)) if box else _worst_of([_run_metrics(*r) for r in rs])
        scale = point["gamma_scale"]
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
                "scale_x": float(point["scales"][0]),
                "scale_y": float(point["scales"][1]),
                "scale_theta": float(point["scales"][2]),
                "exact": bool(point["exact"]),
                "half_grid": bool(point["half_grid"]),
                **({k: m[k] for k in band_columns()} if box else {}),
            }
        )
    return rows


# ----------------------------------------------------------------------------- fronts
def pareto(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The non-dominated (effort, error) points, by increasing effort (both minimised).

    Examples
    --------
    >>> pareto([(1.0, 0.5), (2.0, 0.4), (1.5, 0.6), (3.0, 0.1)])
    [(1.0, 0.5), (2.0, 0.4), (3.0, 0.1)]
    """
    out: list[tuple[float, float]] = []
    for e, err in sorted(points):
        if not out or err < out[-1][1]:
            out.append((e, err))
    return out


def staircase(front: list[tuple[float, float]], effort: float) -> float:
    """The best error at effort <= ``effort`` on a front (inf when none).

    Examples
    --------
    >>> front = [(1.0, 0.5), (2.0, 0.4), (3.0, 0.1)]
    >>> staircase(front, 2.5), staircase(front, 3.0), staircase(front, 0.5)
    (0.4, 0.1, inf)
    """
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
    """CSV text of ``rows`` (``repr`` floats, empty cells for None): :func:`afhsm.plumbing._io.csv_text`."""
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
                for k in ("scale_x", "scale_y", "scale_theta"):  # absent from runs of before the equal grid
                    r[k] = float(r[k]) if r.get(k) not in (None, "") else r["gamma_scale"]
                r["exact"] = r.get("exact") == "True"
                r["half_grid"] = r.get("half_grid", "True") in ("True", "")  # older runs: one grid only
                if "draws_ok" in r:  # fronts.box_corners: the drawn plants' envelope (band_columns)
                    r["draws_ok"] = int(r["draws_ok"])
                    for k in BAND_METRICS:
                        r[f"{k}_draws_lo"], r[f"{k}_draws_hi"] = float(r[f"{k}_draws_lo"]), float(r[f"{k}_draws_hi"])
                out.append(r)
    return out


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm fronts run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm fronts run",
        description="Every run of the error-versus-effort fronts of one scenario (each controller over its own tuning).",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    ap.add_argument("--scenario", required=True)
    output(ap, "--out", required=True, help="results/fronts/runs_<scenario>.csv")
    return ap


@command("afhsm fronts run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = resolve_config(args.config)
    if args.scenario not in cfg["scenarios"]:
        raise ValueError(f"--scenario {args.scenario!r} is not a scenario of {args.config or 'the default config'}")
    atomic_write_text(args.out, csv_text(run_scenario(cfg, args.scenario), run_columns(cfg)))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
