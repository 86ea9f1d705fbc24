"""Judging the multiverse: hold fractions, sensitivity, flip points, the joint question.

Claims are judged by :func:`paper_check.evaluate` itself on per-point summary
rows (one per scenario x controller, the metrics of :mod:`afhsm.physics.metrics`), so the
claim definitions stay in ``paper_check/claims.yaml``.  Only *comparative*
claims enter (their relation's ``rhs`` is a controller name, e.g. ``afhsm < sm``);
a claim holds at a point only when its status is ``"reproduced"``.

Response of the sensitivity analysis: per (claim, scenario) the **worst metric**
``y = max_k log(AFHSM/SM)_k`` over the claim's judged metrics (the ratios of
``verdict["metrics"][k]["ratio"]``); for the claims' ``<`` relation the claim holds
exactly when ``y < 0``.  A point where a run diverged gets ``y = +Y_CLIP`` when AFHSM
diverged (the claim does not hold), ``-Y_CLIP`` when only SM did (it holds) and 0 when
both did (no comparison, it does not hold).  Because one such point can carry
the Morris mu* of the choices stepped next to it, ``sensitivity.csv`` also gives mu*
and sigma over the trajectories without a diverged run (``mu_star_no_diverged``,
``sigma_no_diverged``, ``trajectories_no_diverged``; :func:`morris_without_diverged`).

Gain rules (``multiverse.gain_rules``, :mod:`afhsm.plumbing.rules`) are forks, never
pooled: every rule's runs are judged against that rule's own resolution rows, and the
fair rule (the headline) alone feeds ``verdicts.csv``, ``hold_fractions.csv``, the
sensitivity, ``flip_points.csv`` and the all-claims-hold point.  Every rule gets its
hold fractions (``hold_fractions_by_rule.csv``), its flip points
(``flip_points_by_rule.csv``) and its joint fraction (``joint.json`` ``by_gain_rule``).
A rule undefined at a point (no gain of a measured rule, or its runs leave the bound) gives no verdict
there: its fractions are over the points where it is defined, with the count of the
others.

At a point with measurement noise and ``multiverse.noise_seeds`` > 1, the seed spread
of each ratio (run_point's ``afhsm/sm`` rows) joins the default runs' resolution in
that point's tie limit.

Outputs (``results/multiverse/``): ``runs.csv`` (column ``gain_rule``),
``verdicts.csv`` (point, claim, scenario, status, holds, y), ``hold_fractions.csv``,
``hold_fractions_by_rule.csv``, ``sensitivity.csv``, ``flip_points.csv``,
``flip_points_by_rule.csv``, ``joint.json``, and the central all-hold point's variant
(``all_claims_central.yaml`` in the pipeline).

The one change (:func:`one_change`, ``afhsm multiverse one-change``): the band of
one choice at the printed setting where every comparative claim holds (:func:`holding_band`,
the flip search), and the fewest changes from the printed setting that make every claim hold,
from the central point (:func:`minimise_changes`); ``one_change.csv``,
``one_change_evaluations.csv``, ``one_change_steps.csv``, ``one_change.json`` (its sentences,
:func:`band_sentence` and :func:`variant_sentence`, are the one source of README's, the
report's and the variant's text) and the shipped ``all_claims_hold.yaml``
(:func:`write_minimal_variant`).
"""

from __future__ import annotations

import copy
import json
import math
from itertools import pairwise
from pathlib import Path

import numpy as np
import yaml

from paper_check.by_rule import rule_resolution as _rule_rows
from paper_check.inputs import InputError

from ..numerics import detmath
from ..plumbing._io import atomic_write_text
from ..plumbing.tables_io import files_text, read_keyed_rows, refuse_missing
from ._stats import wilson
from .multiverse import CONTROLLERS, SPREAD_ROW, Choice, crn_seed, point_config, problem, run_point, write_csv

__all__ = [
    "comparative_doc",
    "judge",
    "wilson",
    "morris_indices",
    "morris_without_diverged",
    "sobol_indices",
    "find_flip",
    "flip_points",
    "analyse",
    "holding_band",
    "minimise_changes",
    "one_change",
    "write_minimal_variant",
    "one_change_summary",
    "band_sentence",
    "variant_sentence",
]

#: log-ratio given to a point where a run diverged (AFHSM: +, SM: -): ln 100, written out so that
#: importing this module compiles nothing (a bad call stops before any numba compile);
#: tests/test_multiverse_one_change.py checks it equals detmath.log(100.0) bit for bit
Y_CLIP = 4.605170185988092


def comparative_doc(claims) -> dict:
    """The validated claims document restricted to comparative claims (rhs a controller)."""
    from paper_check import load_claims, validate_claims

    doc = load_claims(claims) if isinstance(claims, (str, Path)) else validate_claims(claims)
    doc = copy.deepcopy(doc)
    doc["claims"] = [
        c
        for c in doc["claims"]
        if c.get("kind", "claim") == "claim"
        and c.get("checkable", True)
        and c.get("data", "paper") == "paper"
        and c.get("relation")
        and isinstance(c["relation"]["rhs"], str)
        and c["relation"]["rhs"] in doc["controllers"]
    ]
    if not doc["claims"]:
        raise ValueError("the claims file has no comparative claim (relation rhs a controller)")
    return doc


def claim_pairs(doc: dict) -> list[tuple[str, str]]:
    return [(c["id"], s) for c in doc["claims"] for s in c["scenarios"]]


def _only_scenario(doc: dict, scenario: str) -> dict:
    d = copy.deepcopy(doc)
    d["claims"] = [
        {**c, "scenarios": [scenario], "expected": {scenario: c["expected"][scenario]}}
        for c in doc["claims"]
        if scenario in c["scenarios"]
    ]
    return d


def judge(rows: list[dict], doc: dict, cfg: dict, resolution: dict | None = None) -> dict:
    """Verdicts of one design point: {(claim, scenario): {status, holds, y, ratios}}.

    ``rows`` are :func:`afhsm.study.multiverse.run_point` rows (both controllers of each
    scenario).  A scenario with a diverged run is judged ``diverged`` without
    paper_check (its metrics cover only part of the run).  ``resolution``: the
    measured resolution of the default runs (``read_resolution_csv``); with it a
    tie is ``inconclusive`` (and does not count as holding).  Rows of one gain rule;
    a seed-spread row of a scenario (controller ``afhsm/sm``) raises that scenario's
    resolution to the spread where the spread is larger.  A rule undefined at the
    point (status ``undefined: ...``) gives status ``undefined``, not holding, y = 0.

    Parameters
    ----------
    rows : list of dict
        One gain rule's :func:`afhsm.study.multiverse.run_point` rows.
    doc : dict
        The comparative claims (:func:`comparative_doc`).
    cfg : dict
        The point's configuration (thresholds written ``{config: key}``).
    resolution : dict, optional
        ``{(scenario, metric): r}``, as :func:`paper_check.evaluate` reads it.

    Returns
    -------
    dict
        ``{(claim, scenario): {"status", "holds", "y", "ratios"}}``: paper_check's status,
        whether it is ``reproduced``, the response ``y`` (the largest log ratio
        AFHSM / SM of the claim's metrics, < 0 when every metric favours AFHSM; +-Y_CLIP
        when one controller diverged) and the ratios by metric.

    See Also
    --------
    analyse : every point of the design; paper_check.evaluate : the judge.

    Examples
    --------
    The paper's point on the triangle (one run per controller):

    >>> import afhsm
    >>> from afhsm.study.multiverse import run_point
    >>> from paper_check.check import DEFAULT_CLAIMS
    >>> cfg = afhsm.default_config()
    >>> v = judge(run_point(cfg, scenarios=["triangle"]), comparative_doc(DEFAULT_CLAIMS), cfg)
    >>> [(claim, r["status"], round(r["y"], 2)) for (claim, _), r in v.items()][:4]
    [('errors-position', 'not_reproduced', 2.52), ('errors-heading', 'not_reproduced', 0.05),
     ('errors-bound', 'not_reproduced', 4.07), ('torque-rms', 'reproduced', -0.74)]
    """
    from paper_check import evaluate

    out = {}
    for scenario in sorted({r["scenario"] for r in rows}):
        sub = {r["controller"]: r for r in rows if r["scenario"] == scenario}
        dsc = _only_scenario(doc, scenario)
        if not dsc["claims"]:
            continue
        res = resolution
        if SPREAD_ROW in sub:
            res = dict(resolution or {})
            for m, v in sub[SPREAD_ROW].items():
                if isinstance(v, float) and m not in ("t_stop",):
                    res[(scenario, m)] = max(float(res.get((scenario, m), 0.0)), v)
        if any(str(sub[c]["status"]).startswith("undefined") for c in CONTROLLERS):
            for c in dsc["claims"]:
                out[(c["id"], scenario)] = {"status": "undefined", "holds": False, "y": 0.0, "ratios": {}}
            continue
        bad = [c for c in CONTROLLERS if sub[c]["status"] != "ok"]
        if bad:
            # counted one way in y and holds (holds == y < 0): only SM diverged -> AFHSM's
            # error is the lower one (holds, y = -clip); AFHSM diverged -> it is not (+clip);
            # both -> no comparison (y = 0, does not hold)
            y = 0.0 if len(bad) == len(CONTROLLERS) else (Y_CLIP if "afhsm" in bad else -Y_CLIP)
            for c in dsc["claims"]:
                out[(c["id"], scenario)] = {
                    "status": "diverged: " + ",".join(bad),
                    "holds": y < 0,
                    "y": y,
                    "ratios": {},
                }
            continue
        summary = [
            {
                "scenario": scenario,
                "controller": c,
                **{k: v for k, v in sub[c].items() if k not in ("scenario", "controller", "status", "point", "t_stop")},
            }
            for c in CONTROLLERS
        ]
        for v in evaluate(summary, dsc, cfg, resolution=res):
            ratios = {e["metric"]: e["ratio"] for e in v["metrics"]}
            logs = [float(detmath.log(r)) if (r is not None and r > 0) else math.inf for r in ratios.values()]
            out[(v["claim"], scenario)] = {
                "status": v["status"],
                "holds": v["status"] == "reproduced",
                "y": max(logs),
                "ratios": ratios,
            }
    return out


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


def find_flips(f, grid, u0: float, bisections: int, cache: dict | None = None) -> tuple[list[float], bool]:
    """Every verdict flip along one coordinate: ``([u_flip, ...] ascending, holds_at_u0)``.

    ``f(u) -> bool`` (the claim holds at u).  ``grid`` (sorted unit coordinates, u0
    added) is scanned for changes of the verdict between neighbours; each change is
    refined by ``bisections`` bisection steps.  More than one flip means the verdict
    changes back and forth: a flip band, not a flip point.
    """
    cache = {} if cache is None else cache

    def F(u):
        if u not in cache:
            cache[u] = bool(f(u))
        return cache[u]

    pts = sorted(set(float(g) for g in grid) | {float(u0)})
    hs = [F(u) for u in pts]
    flips = []
    for i in range(len(pts) - 1):
        if hs[i] == hs[i + 1]:
            continue
        a, b, ha = pts[i], pts[i + 1], hs[i]
        for _ in range(bisections):
            m = 0.5 * (a + b)
            if F(m) == ha:
                a = m
            else:
                b = m
        flips.append(0.5 * (a + b))
    return flips, F(u0)


def find_flip(f, grid, u0: float, bisections: int, cache: dict | None = None):
    """The verdict flip nearest to u0 along one coordinate (see :func:`find_flips`).

    Returns ``(u_flip or None, n_changes_on_grid, holds_at_u0)``.
    """
    flips, h0 = find_flips(f, grid, u0, bisections, cache)
    if not flips:
        return None, 0, h0
    return min(flips, key=lambda u: abs(u - u0)), len(flips), h0


def flip_points(
    base: dict,
    choices: list[Choice],
    doc: dict,
    mv: dict,
    part: int = 0,
    parts: int = 1,
    resolution: dict | None = None,
    rules=None,
) -> list[dict]:
    """One-at-a-time flip search, choices ``part::parts``: one row per (rule, claim, scenario, choice).

    ``rules``: the gain rules searched (default ``multiverse.gain_rules``); each rule's
    runs are judged against its own resolution rows, and a point where the rule is
    undefined counts as not holding, so a flip can mark where the rule stops being
    defined.  A configuration is run once for every rule (the runs are shared; each
    rule's verdicts are its own).  ``multiverse.flip_choices`` (empty: every choice)
    names the choices searched.
    """
    rules = tuple(rules if rules is not None else mv["gain_rules"])
    res = {r: rule_resolution(resolution, r) for r in rules}
    run_rules = rules if rules[:1] == ("fair",) else ("fair", *rules)
    nseeds = int(mv["noise_seeds"])
    names = list(mv.get("flip_choices") or [c.name for c in choices])
    unknown = sorted(set(names) - {c.name for c in choices})
    if unknown:
        raise ValueError(f"multiverse.flip_choices names {unknown}, not choices with a declared range")
    u0 = np.array([c.u0 for c in choices])
    seed = crn_seed(int(mv["seed"]))  # the design's one noise seed (common random numbers)
    grid = np.linspace(0.0, 1.0, int(mv["flip_grid"]))
    scenarios = sorted({s for c in doc["claims"] for s in c["scenarios"]})
    raw, memo = {}, {}

    def verdicts(ci, u, scenario, rule):
        # every choice at its default is one configuration: one key for all ci
        at_default = float(u) == float(u0[ci])
        key = (-1, scenario) if at_default else (ci, round(float(u), 15), scenario)
        if key not in raw:
            uu = u0.copy()
            if not at_default:
                uu[ci] = u
            cfg = point_config(base, choices, uu, seed)
            raw[key] = (cfg, run_point(cfg, [scenario], run_rules, nseeds))
        if (rule, key) not in memo:
            cfg, rows = raw[key]
            memo[(rule, key)] = judge([r for r in rows if r["gain_rule"] == rule], doc, cfg, res[rule])
        return memo[(rule, key)]

    rows = []
    for rule, (ci, c) in ((r, x) for r in rules for x in enumerate(choices)):
        if ci % parts != part or c.name not in names:
            continue
        for scenario in scenarios:
            for cl in doc["claims"]:
                if scenario not in cl["scenarios"]:
                    continue
                pair = (cl["id"], scenario)

                def holds(u, ci=ci, scenario=scenario, pair=pair, rule=rule):
                    return verdicts(ci, u, scenario, rule)[pair]["holds"]

                if c.kind == "choice":
                    h0 = holds(c.u0)
                    others = [v for v in c.values if v != c.level(c.u0)]
                    flip = next((v for v in others if holds(c.unit(v)) != h0), None)
                    uf, nchg = (c.unit(flip) if flip is not None else None), int(flip is not None)
                    band = [flip] if flip is not None else []
                else:
                    flips, h0 = find_flips(holds, grid, c.u0, int(mv["flip_bisections"]))
                    uf = min(flips, key=lambda u: abs(u - c.u0)) if flips else None
                    nchg, flip = len(flips), (c.level(uf) if uf is not None else None)
                    band = [c.level(u) for u in flips]
                v0 = verdicts(ci, c.u0, scenario, rule)[pair]
                rows.append(
                    {
                        "gain_rule": rule,
                        "claim": cl["id"],
                        "scenario": scenario,
                        "choice": c.name,
                        "kind": c.kind,
                        "default": c.level(c.u0),
                        "holds_at_default": h0,
                        "y_default": v0["y"],
                        "flip_value": "" if flip is None else flip,
                        "flip_u": "" if uf is None else uf,
                        "changes_on_grid": nchg,
                        # every crossing in range; more than one is a flip band [low, high]
                        "crossings": " ".join(str(v) for v in band),
                        "flip_band_low": band[0] if len(band) > 1 else "",
                        "flip_band_high": band[-1] if len(band) > 1 else "",
                        "resolution_u": ""
                        if c.kind == "choice"
                        else 1.0 / ((len(grid) - 1) * (1 << int(mv["flip_bisections"]))),
                    }
                )
    return rows


# ------------------------------------------------------------------ the analysis
_TEXT_COLUMNS = ("gain_rule", "scenario", "controller", "status")
_ROW_ORDER = (*CONTROLLERS, SPREAD_ROW)


def rule_resolution(resolution: dict | None, rule: str) -> dict | None:
    """The resolution rows of one gain rule (``paper_check.by_rule.rule_resolution``).

    A rule undefined at the printed setting has no rows of its own (resolution.csv is
    measured there); its points are then judged against the largest resolution of any
    rule per scenario and metric, the most cautious numerical tie limit on record.
    """
    try:
        return _rule_rows(resolution, rule)
    except InputError:
        out: dict = {}
        for k, v in resolution.items():
            out[k[:2]] = max(out.get(k[:2], 0.0), v)
        return out


#: the key of a run's row in the shards' runs_*.csv
RUN_KEY = ("point", "gain_rule", "scenario", "controller")
#: the key of a row of the flip-point parts
FLIP_KEY = ("gain_rule", "claim", "scenario", "choice")


def _read_runs(paths, rules=("fair",), arg: str | None = None) -> list[dict]:
    """The shards' runs, concatenated; a run given twice (in one shard or two) is refused,
    naming both files and lines (:func:`afhsm.plumbing.tables_io.read_keyed_rows`)."""
    rows = []
    # a shard without column gain_rule holds the fair rule's runs
    for r in read_keyed_rows(paths, RUN_KEY, arg=arg, what="multiverse runs CSV", defaults={"gain_rule": "fair"}):
        rows.append({k: (v if k in _TEXT_COLUMNS else (int(v) if k == "point" else float(v))) for k, v in r.items()})
    unknown = sorted({r["gain_rule"] for r in rows} - set(rules))
    if unknown:
        raise ValueError(f"runs of gain rule(s) {unknown} not in multiverse.gain_rules = {list(rules)}")
    rows.sort(
        key=lambda r: (
            r["point"],
            rules.index(r["gain_rule"]),
            r["scenario"],
            _ROW_ORDER.index(r["controller"]),
        )
    )
    return rows


def _nearest_all_hold(base, choices, design, all_hold, doc, mv, bisections, resolution):
    """Design point nearest to the defaults (range-normalised Euclidean distance) where every
    comparative claim holds, then refined towards the defaults along the segment."""
    u0 = np.array([c.u0 for c in choices])
    idx = np.flatnonzero(all_hold)
    if idx.size == 0:
        return None
    dist = np.sqrt(np.sum((design[idx] - u0) ** 2, axis=1))  # a reduction, not a CPU-selected BLAS dot
    best = int(idx[np.argmin(dist)])
    seed = crn_seed(int(mv["seed"]))  # the design's one noise seed: its verdicts reproduce
    pairs = claim_pairs(doc)

    def all_at(u):
        cfg = point_config(base, choices, u, seed)
        v = judge(run_point(cfg, noise_seeds=int(mv["noise_seeds"])), doc, cfg, resolution)
        return all(v[p]["holds"] for p in pairs), v

    # along u(t) = u0 + t (u_best - u0): the smallest t found by bisection where all hold
    lo, hi = 0.0, 1.0
    ok_hi, v_hi = all_at(design[best])
    if not ok_hi:
        raise RuntimeError(f"design point {best} no longer has every claim holding when rerun (not deterministic?)")
    for _ in range(bisections):
        m = 0.5 * (lo + hi)
        ok, v = all_at(u0 + m * (design[best] - u0))
        if ok:
            hi, v_hi = m, v
        else:
            lo = m
    return {"point": best, "t": hi, "u": u0 + hi * (design[best] - u0), "verdicts": v_hi, "refined": True}


def _central_all_hold(design, all_hold, Y, pairs) -> dict | None:
    """The all-claims-hold design point with the widest margin: the largest min over claims of
    -max log(AFHSM/SM), so every claim holds with the most room (the region's most central
    point in the verdicts' own measure, not a point on its edge)."""
    idx = np.flatnonzero(all_hold)
    if idx.size == 0:
        return None
    margin = -np.max(np.asarray(Y)[idx], axis=1)
    best = int(idx[int(np.argmax(margin))])
    worst = int(np.argmax(np.asarray(Y)[best]))
    return {"point": best, "u": np.asarray(design[best]), "margin": float(margin.max()), "tightest": pairs[worst]}


def _nested(flat: dict) -> dict:
    out = {}
    for k, v in flat.items():
        node = out
        *ps, last = k.split(".")
        for p in ps:
            node = node.setdefault(p, {})
        node[last] = v
    return out


def analyse(
    cfg: dict,
    choices: list[Choice],
    design: np.ndarray,
    run_paths,
    claims,
    outdir,
    variant,
    flip_paths=None,
    resolution: dict | None = None,
    by_rule=None,
    fronts_pairs=None,
) -> dict:
    """Every output of the multiverse from the shards' runs (and the flip-point parts).

    ``by_rule`` (verdicts_by_rule.csv) and ``fronts_pairs`` (the fronts'
    all_hold_pairs.csv), when given, add the joint answer per gain rule at the printed
    setting and the one of the fronts (no gain rule) to ``joint.json``.

    Parameters
    ----------
    cfg : dict
        The validated base configuration (its ``multiverse`` section).
    choices : list of Choice
        The multiverse's choices (:func:`afhsm.study.multiverse.load_choices`).
    design : ndarray, shape (n_points, n_choices)
        The design points, in [0, 1] per choice (:func:`afhsm.study.multiverse.read_design`).
    run_paths : iterable of path
        The design shards' ``runs`` CSVs, covering every point under every gain rule.
    claims : mapping or path
        The claims document (its comparative claims are judged).
    outdir : path
        Folder of the outputs (``runs.csv``, ``verdicts.csv``, ``hold_fractions.csv``,
        ``sensitivity.csv``, ``joint.json``, ...).
    variant : path
        The ``all_claims_hold.yaml`` written: the variant config of the central point where
        every comparative claim holds, or a commented empty mapping when no point has one.
    flip_paths : iterable of path, optional
        The flip jobs' parts (``flip_points_by_rule.csv`` is written with them).
    resolution : dict, optional
        Tie limits as :func:`paper_check.evaluate` reads them.
    by_rule, fronts_pairs : path, optional
        As above.

    Returns
    -------
    dict
        The content of ``joint.json``.

    Raises
    ------
    ValueError
        Runs that do not cover every point of the design, or a gain rule without runs.

    See Also
    --------
    judge : the verdicts of one point; afhsm.study.multiverse.run_point : its rows.

    Examples: see tests/test_multiverse.py (the tiny multiverse; a full study run).
    """
    outdir = Path(outdir)
    mv = cfg["multiverse"]
    doc = comparative_doc(claims)
    pairs = claim_pairs(doc)
    rules = tuple(mv["gain_rules"])
    runs = _read_runs(run_paths, rules, arg="--runs")
    n = len(design)
    got = sorted({r["point"] for r in runs})
    if got != list(range(n)):
        raise ValueError(f"runs cover points {got[:3]}...{got[-3:]} ({len(got)}), the design has {n}")
    for rule in rules:
        missing = sorted(set(got) - {r["point"] for r in runs if r["gain_rule"] == rule})
        if missing:
            raise ValueError(f"gain rule {rule!r}: no runs at points {missing[:5]} (of {len(missing)})")
    # every point has a run of each controller in each scenario under each rule
    scenarios = list(cfg["scenarios"])
    refuse_missing(
        {(str(r["point"]), r["gain_rule"], r["scenario"], r["controller"]) for r in runs},
        [(str(i), g, s, c) for i in range(n) for g in rules for s in scenarios for c in CONTROLLERS],
        RUN_KEY,
        files_text(run_paths, "--runs"),
        "run",
    )
    # every input read and checked before the first output is written
    flips = _read_flips(flip_paths, rules, pairs, list(mv.get("flip_choices") or [c.name for c in choices]))
    verdicts_by_rule = _read_by_rule(by_rule) if by_rule else None
    fp = None
    if fronts_pairs:
        fp = read_keyed_rows(
            fronts_pairs, ("afhsm_setting", "sm_setting"), arg="--fronts-pairs", what="fronts pairs CSV"
        )
    write_csv(outdir / "runs.csv", runs)
    by_rule_point: dict = {}
    for r in runs:
        by_rule_point.setdefault(r["gain_rule"], {}).setdefault(r["point"], []).append(r)
    by_point = by_rule_point["fair"]
    verdict_rows, Y, H = [], np.zeros((n, len(pairs))), np.zeros((n, len(pairs)), bool)
    status = np.empty((n, len(pairs)), dtype=object)
    u0 = np.array([c.u0 for c in choices])
    for i in range(n):
        cfg_i = point_config(cfg, choices, design[i], crn_seed(int(mv["seed"])))
        v = judge(by_point[i], doc, cfg_i, resolution)
        for j, p in enumerate(pairs):
            Y[i, j], H[i, j], status[i, j] = v[p]["y"], v[p]["holds"], v[p]["status"]
            verdict_rows.append(
                {
                    "point": i,
                    "claim": p[0],
                    "scenario": p[1],
                    "status": v[p]["status"],
                    "holds": v[p]["holds"],
                    "y": v[p]["y"],
                }
            )
    write_csv(outdir / "verdicts.csv", verdict_rows)
    Yc = np.clip(Y, -Y_CLIP, Y_CLIP)  # inf (a zero metric) and diverged points bounded
    hold_rows = []
    for j, (claim, scen) in enumerate(pairs):
        k = int(H[:, j].sum())
        lo, hi, how = fraction_interval(H[:, j], mv, len(choices))
        hold_rows.append(
            {
                "claim": claim,
                "scenario": scen,
                "n": n,
                "holds": k,
                "fraction": k / n,
                "ci_low": lo,
                "ci_high": hi,
                "interval_method": how,
                "diverged": sum(
                    1
                    for r in verdict_rows
                    if r["claim"] == claim and r["scenario"] == scen and r["status"].startswith("diverged")
                ),
            }
        )
    write_csv(outdir / "hold_fractions.csv", hold_rows)
    rule_rows, rule_joint = [], {}
    for rule in rules:
        if rule == "fair":
            H_r, st_r = H, status
        else:
            H_r, st_r = _judge_rule(by_rule_point[rule], n, cfg, choices, design, doc, pairs, resolution, rule)
        rows_r, rule_joint[rule] = _rule_fractions(rule, H_r, st_r, pairs, mv, len(choices))
        rule_rows += rows_r
    write_csv(outdir / "hold_fractions_by_rule.csv", rule_rows)
    sens = []
    for j, (claim, scen) in enumerate(pairs):
        if mv["method"] == "morris":
            idx = morris_indices(choices, design, Yc[:, j], int(mv["morris_levels"]), int(mv["seed"]))
            div = np.array([v.startswith("diverged") for v in status[:, j]])
            clean = morris_without_diverged(choices, design, Yc[:, j], div, int(mv["morris_levels"]), int(mv["seed"]))
            for r, c in zip(idx, clean, strict=True):
                r.update({key: c[key] for key in c if key != "choice"})
            idx.sort(key=lambda r: -r["mu_star"])
        else:
            idx = sobol_indices(choices, Yc[:, j], int(mv["seed"]))
            idx.sort(key=lambda r: -r["ST"])
        for rank, r in enumerate(idx, 1):
            sens.append(
                {
                    "claim": claim,
                    "scenario": scen,
                    "method": mv["method"],
                    "rank": rank,
                    "response": "max_k log(afhsm/sm) over the claim's metrics",
                    **r,
                }
            )
    write_csv(outdir / "sensitivity.csv", sens)
    if flips is not None:
        order = {c.name: i for i, c in enumerate(choices)}
        flips.sort(
            key=lambda r: (
                rules.index(r["gain_rule"]),
                pairs.index((r["claim"], r["scenario"])),
                order[r["choice"]],
            )
        )
        write_csv(outdir / "flip_points_by_rule.csv", flips)
        # the headline table keeps its columns: the fair rule's rows
        write_csv(
            outdir / "flip_points.csv",
            [{k: v for k, v in r.items() if k != "gain_rule"} for r in flips if r["gain_rule"] == "fair"],
        )
    all_hold = H.all(axis=1)
    k = int(all_hold.sum())
    lo, hi, how = fraction_interval(all_hold, mv, len(choices))
    near = _nearest_all_hold(cfg, choices, design, all_hold, doc, mv, int(mv["flip_bisections"]), resolution)
    central = _central_all_hold(design, all_hold, Y, pairs)
    joint = {
        "fraction_all_hold": k / n,
        "interval": [lo, hi],
        "confidence": 0.95,
        "interval_method": how,
        "n_points": n,
        "n_all_hold": k,
        "method": mv["method"],
        "claims": [f"{c}/{s}" for c, s in pairs],
        "note": (
            "Morris points lie on a grid of trajectories, not a uniform sample: the fraction is over the "
            "screening design."
            if mv["method"] == "morris"
            else "Fraction over the Saltelli (Sobol) design."
        ),
        "nearest": None,
        "central": None,
    }
    if near is not None:
        levels = {c.name: c.level(float(np.clip(near["u"][i], 0, 1))) for i, c in enumerate(choices)}
        changed = {c.name: levels[c.name] for i, c in enumerate(choices) if abs(near["u"][i] - u0[i]) > 1e-12}
        joint["nearest"] = {
            "design_point": near["point"],
            "segment_t": near["t"],
            "refined": near["refined"],
            "distance": math.sqrt(float(np.sum((np.asarray(near["u"]) - u0) ** 2))),
            "choices": levels,
            "changed": changed,
        }
    if central is not None:
        levels = {c.name: c.level(float(central["u"][i])) for i, c in enumerate(choices)}
        joint["central"] = {
            "design_point": central["point"],
            "margin": central["margin"],
            "tightest_claim": "/".join(central["tightest"]),
            "distance": math.sqrt(float(np.sum((central["u"] - u0) ** 2))),
            "choices": levels,
            "changed": {c.name: levels[c.name] for i, c in enumerate(choices) if _moved(c, central["u"][i])},
            "from_printed": {
                c.name: _from_printed(c, float(central["u"][i]))
                for i, c in enumerate(choices)
                if _moved(c, central["u"][i])
            },
        }
        verdicts_c = {
            p: {"status": status[central["point"], j], "y": float(Y[central["point"], j])} for j, p in enumerate(pairs)
        }
        _write_variant(
            variant,
            cfg,
            choices,
            dict(central, t=1.0, verdicts=verdicts_c, runs=by_point[central["point"]]),
            joint,
            pairs,
            crn_seed(int(mv["seed"])),
        )
    if central is None:
        atomic_write_text(
            variant,
            "# No design point of the multiverse has every comparative claim holding at once;\n"
            "# there is no all-claims-hold setting to ship (results/multiverse/joint.json).\n{}\n",
        )
    joint["by_gain_rule"] = _joint_by_rule(verdicts_by_rule, rule_joint) if by_rule else None
    if fp is not None:
        joint["fronts"] = {
            "n_all_hold_pairs": len(fp),
            "pairs": [f"AFHSM {r['afhsm_setting']} with SM {r['sm_setting']}" for r in fp],
            "source": "results/fronts/all_hold_pairs.csv (no gain rule: each controller over its own tuning)",
        }
    atomic_write_text(outdir / "joint.json", json.dumps(joint, indent=2, default=float) + "\n")
    return joint


def _judge_rule(by_point, n, cfg, choices, design, doc, pairs, resolution, rule):
    """holds (n, pairs) and statuses of one gain rule's runs, against its own resolution rows."""
    res = rule_resolution(resolution, rule)
    H = np.zeros((n, len(pairs)), bool)
    status = np.empty((n, len(pairs)), dtype=object)
    for i in range(n):
        cfg_i = point_config(cfg, choices, design[i], crn_seed(int(cfg["multiverse"]["seed"])))
        v = judge(by_point[i], doc, cfg_i, res)
        for j, p in enumerate(pairs):
            H[i, j], status[i, j] = v[p]["holds"], v[p]["status"]
    return H, status


def _rule_fractions(rule, H, status, pairs, mv, n_choices) -> tuple[list[dict], dict]:
    """Rows of hold_fractions_by_rule.csv and the joint answer of one gain rule.

    Fractions are over the points where the rule is defined (``n``); ``undefined``
    counts the others.  The interval is the design's (:func:`fraction_interval`).
    """
    defined = ~np.any(status == "undefined", axis=1)
    nd = int(defined.sum())
    dmask = None if nd == len(defined) else defined  # all defined: the headline's own arithmetic
    rows = []
    for j, (claim, scen) in enumerate(pairs):
        k = int(H[defined, j].sum())
        lo, hi, how = fraction_interval(H[:, j], mv, n_choices, dmask) if nd else (math.nan, math.nan, "none")
        rows.append(
            {
                "gain_rule": rule,
                "claim": claim,
                "scenario": scen,
                "n": nd,
                "holds": k,
                "fraction": k / nd if nd else math.nan,
                "ci_low": lo,
                "ci_high": hi,
                "interval_method": how,
                "diverged": int(sum(str(s).startswith("diverged") for s in status[defined, j])),
                "inconclusive": int(sum(s == "inconclusive" for s in status[defined, j])),
                "undefined": int(len(defined) - nd),
            }
        )
    all_hold = H.all(axis=1) & defined
    lo, hi, how = fraction_interval(all_hold, mv, n_choices, dmask) if nd else (math.nan, math.nan, "none")
    return rows, {
        "fraction_all_hold": int(all_hold.sum()) / nd if nd else None,
        "n_all_hold": int(all_hold.sum()),
        "n_defined": nd,
        "n_undefined": int(len(defined) - nd),
        "interval": [lo, hi],
        "interval_method": how,
    }


def _read_flips(paths, rules, pairs, names) -> list[dict] | None:
    """The flip-point parts' rows (None without parts): each (rule, claim, scenario, choice) once,
    and every one of ``rules`` x ``pairs`` x choices ``names`` there; a part without column
    gain_rule holds the fair rule's rows."""
    if not paths:
        return None
    flips = read_keyed_rows(paths, FLIP_KEY, arg="--flips", what="flip points CSV", defaults={"gain_rule": "fair"})
    refuse_missing(
        {tuple(r[k] for k in FLIP_KEY) for r in flips},
        [(g, c, s, x) for g in rules for c, s in pairs for x in names],
        FLIP_KEY,
        files_text(paths, "--flips"),
    )
    return flips


def _read_by_rule(path) -> list[dict]:
    """The comparative claims' rows of verdicts_by_rule.csv, each (rule, claim, scenario) once."""
    rows = read_keyed_rows(
        path, ("rule", "claim", "scenario"), arg="--by-rule", what="verdicts by rule CSV", need=("kind", "status")
    )
    return [r for r in rows if r["kind"] == "claim" and r["status"] != "not_checkable"]


def _joint_by_rule(rows: list[dict], design_joint: dict) -> dict:
    """Per gain rule: do all comparative claims hold at the printed setting (``rows``:
    :func:`_read_by_rule`), and over the design where ``multiverse.gain_rules`` judged that
    rule (``design_joint``)?"""
    out = {}
    for rule in dict.fromkeys(r["rule"] for r in rows):
        mine = [r for r in rows if r["rule"] == rule]
        k = sum(r["status"] == "reproduced" for r in mine)
        dj = design_joint.get(rule)
        out[rule] = {
            "all_hold_at_printed_setting": k == len(mine),
            "reproduced_at_printed_setting": k,
            "judged": len(mine),
            "fraction_all_hold": None if dj is None else dj["fraction_all_hold"],
            "design": dj,
            "scope": "the multiverse design" if dj is not None else "the printed setting only",
        }
    return out


def _moved(c: Choice, u: float) -> bool:
    """Whether a choice's level at unit coordinate ``u`` differs from its default level."""
    return c.level(float(np.clip(u, 0, 1))) != c.level(c.u0)


def _from_printed(c: Choice, u: float) -> str:
    """How far a choice's level is from its default, in the choice's own terms (e.g. "64 x")."""
    v, d = c.level(u), c.level(c.u0)
    try:
        fv, fd = float(v), float(d)
    except (TypeError, ValueError):
        return f"{v} (default {d})"
    if c.kind in ("log_value", "log_factor", "factor") and fd != 0:
        return f"{fv / fd:.3g} x the default {fd:g}"
    return f"{fv:g} (default {fd:g})"


def _write_variant(path, cfg, choices, point, joint, pairs, seed):
    flat = {
        c.name: c.value(float(np.clip(point["u"][i], 0, 1))) for i, c in enumerate(choices) if _moved(c, point["u"][i])
    }
    flat["realism.seed"] = int(seed)  # the multiverse's common noise sequence: the verdicts reproduce
    # the saturation runs' limit by the rule of config saturation_check.tau_wheel_max, at this setting:
    # 80 % of the smallest peak wheel torque any of its runs needs, rounded down to 0.01 N m
    peaks = [float(r["tau_wheel_peak"]) for r in point["runs"]]
    flat["saturation_check.tau_wheel_max"] = max(0.01, math.floor(80.0 * min(peaks)) / 100.0)
    cen = joint["central"]
    lines = [
        "# A FINDING, NOT THE DEFAULT: the most central setting of the multiverse at which every comparative",
        "# claim of the paper holds at once under the fair gain rule: of the design points where all hold, the one",
        f"# with the widest margin (every claim's max log(AFHSM/SM) <= {-cen['margin']:+.3f}; tightest: "
        f"{cen['tightest_claim']}).",
        f"# Found by afhsm multiverse analyse ({joint['method']} design, point {point['point']} of "
        f"{joint['n_points']}); range-normalised distance from the defaults {cen['distance']:.3g}.",
        "# Changed from the replication's defaults:",
        *(f"#   {k}: {v}" for k, v in cen["from_printed"].items()),
        "# Not the shipped variant: config/variants/all_claims_hold.yaml is the minimal one (afhsm multiverse one-change).",
        "#",
        "# Verdicts at this setting (paper_check on the multiverse's runs):",
        "#   claim / scenario | status | worst log(AFHSM/SM)",
    ]
    for p in pairs:
        v = point["verdicts"][p]
        lines.append(f"#   {p[0]} / {p[1]} | {v['status']} | {v['y']:+.3f}")
    text = "\n".join(lines) + "\n" + yaml.safe_dump(_nested(flat), sort_keys=False, default_flow_style=None)
    atomic_write_text(path, text)


# ------------------------------------------------------------------ the one change
def holding_band(holds, grid, lo_u: float = 0.0, hi_u: float = 1.0, bisections: int = 0, cache=None) -> dict:
    """The intervals of one coordinate where ``holds(u)`` is true, by the flip search.

    The grid is scanned and every change of the verdict between neighbours is refined by
    ``bisections`` bisection steps (:func:`find_flips`, the flip points' own search); the
    intervals between the flips where the verdict holds are the band.  A verdict that
    changes more than twice gives more than one interval (a non-monotone verdict).

    Parameters
    ----------
    holds : callable
        ``holds(u) -> bool``, u a unit coordinate in [lo_u, hi_u].
    grid : sequence of float
        Sorted unit coordinates scanned (``lo_u`` and ``hi_u`` are added).
    lo_u, hi_u : float
        The declared range's ends.
    bisections : int
        Bisection steps per flip.
    cache : dict, optional
        ``{u: bool}`` of the verdicts evaluated (filled).

    Returns
    -------
    dict
        ``intervals``: list of ``[a, b]`` (unit coordinates; an end inside the range is the
        flip's midpoint, so it is known to within ``resolution``), ``flips``, ``resolution``
        (the bisected bracket's width, the coarsest grid step halved ``bisections`` times),
        ``brackets`` (per flip, the evaluated coordinates just below and above it),
        ``at_low_end`` / ``at_high_end`` (whether the first / last interval runs to the
        range's end: the band may go on outside the declared range).

    Examples
    --------
    >>> b = holding_band(lambda u: 0.3 <= u <= 0.6, [0.0, 0.25, 0.5, 0.75, 1.0], bisections=6)
    >>> [[round(x, 2) for x in iv] for iv in b["intervals"]]
    [[0.3, 0.6]]
    """
    cache = {} if cache is None else cache
    pts = sorted({float(g) for g in grid} | {float(lo_u), float(hi_u)})

    def F(u):
        if u not in cache:
            cache[u] = bool(holds(u))
        return cache[u]

    flips, _ = find_flips(F, pts, pts[0], int(bisections), cache)
    state = F(pts[0])
    edges = [pts[0], *flips, pts[-1]]
    intervals = []
    for i in range(len(edges) - 1):
        if state:
            intervals.append([edges[i], edges[i + 1]])
        state = not state
    step = max(b - a for a, b in pairwise(pts)) if len(pts) > 1 else 0.0
    seen = sorted(cache)
    # the evaluated coordinates either side of each flip: the verdict is known there, not estimated
    brackets = [(max(u for u in seen if u < f), min(u for u in seen if u > f)) for f in flips]
    return {
        "intervals": intervals,
        "brackets": brackets,
        "flips": flips,
        "resolution": step / (1 << int(bisections)),
        "at_low_end": bool(intervals) and intervals[0][0] == pts[0],
        "at_high_end": bool(intervals) and intervals[-1][1] == pts[-1],
    }


def minimise_changes(evaluate, start: dict, printed: dict, order=None, singles: bool = True) -> dict:
    """Greedy minimisation of a set of changes from the printed setting that makes every claim hold.

    Each change (a key of ``start`` whose value differs from ``printed``) is reverted in turn
    (``order``, default the keys' order); the revert is kept when every claim still holds.
    Passes repeat until one reverts nothing, so every change kept is needed given the others
    (reverting any one of them alone breaks a claim).  With ``singles``, when more than one
    change is left, each change of ``start`` is then tried alone from the printed setting, and
    the first that makes every claim hold on its own is the answer (fewer changes).  A revert whose runs are bit-identical
    to the runs before it is marked *inert*: the key does nothing at that setting.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(setting) -> (all_hold: bool, signature)``; ``setting`` a dict of every key;
        ``signature`` anything comparable with ``==`` (the runs' metrics), or None.
    start, printed : dict
        The setting where every claim holds, and the printed one (same keys).
    order : sequence of str, optional
        The order in which changes are tried.
    singles : bool
        Also try each change alone (above).

    Returns
    -------
    dict
        ``kept`` (list of keys, in ``order``), ``setting`` (the minimal setting),
        ``inert`` (keys whose revert changed no run), ``steps`` (one dict per trial: pass,
        key, all_hold, reverted, inert), ``start_holds``.

    Raises
    ------
    ValueError
        ``start`` does not make every claim hold, or its keys differ from ``printed``'s.

    Examples
    --------
    >>> ev = lambda s: (s["a"] == 1 and s["c"] == 1, (s["a"], s["c"]))
    >>> r = minimise_changes(ev, {"a": 1, "b": 1, "c": 1}, {"a": 0, "b": 0, "c": 0})
    >>> r["kept"], r["inert"]
    (['a', 'c'], ['b'])
    """
    if set(start) != set(printed):
        raise ValueError(f"start and printed settings name different keys: {sorted(set(start) ^ set(printed))}")
    changed = [k for k in (order or list(start)) if start[k] != printed[k]]
    missing = sorted(set(k for k in start if start[k] != printed[k]) - set(changed))
    if missing:
        raise ValueError(f"order leaves out changed keys {missing}")
    current = dict(start)
    ok, sig = evaluate(current)
    if not ok:
        raise ValueError("the starting setting does not make every claim hold: nothing to minimise")
    steps, inert, n_pass = [], [], 0
    while True:
        n_pass += 1
        reverted_any = False
        for k in changed:
            if current[k] == printed[k]:
                continue
            trial = {**current, k: printed[k]}
            ok_t, sig_t = evaluate(trial)
            same = sig is not None and sig_t == sig
            steps.append({"pass": n_pass, "key": k, "all_hold": bool(ok_t), "reverted": bool(ok_t), "inert": same})
            if ok_t:
                current, sig, reverted_any = trial, sig_t, True
                if same:
                    inert.append(k)
        if not reverted_any:
            break
    kept = [k for k in changed if current[k] != printed[k]]
    greedy_kept = list(kept)
    if singles and len(kept) > 1:
        # greedy reverting finds a set where every change is needed given the others, not
        # always the smallest: a change of the start alone may already make every claim hold
        for k in changed:
            trial = {**printed, k: start[k]}
            ok_t, sig_t = evaluate(trial)
            steps.append({"pass": "single", "key": k, "all_hold": bool(ok_t), "reverted": False, "inert": False})
            if ok_t:
                current, kept = trial, [k]
                break
    return {
        "kept": kept,
        "greedy_kept": greedy_kept,
        "setting": current,
        "inert": inert,
        "steps": steps,
        "start_holds": True,
    }


def _signature(rows) -> tuple:
    """The runs' numbers, comparable with == (a revert that changes none of them is inert)."""
    return tuple(
        tuple((k, v) for k, v in sorted(r.items()) if isinstance(v, (int, float)) and not isinstance(v, bool))
        for r in rows
    )


def one_change(
    cfg: dict,
    choices: list[Choice],
    doc: dict,
    start_u,
    resolution: dict | None = None,
    band_choices=("control.adaptation_rate",),
    grid: int | None = None,
    bisections: int | None = None,
) -> dict:
    """The one change: per choice the band where every claim holds; the minimal all-claims setting.

    Every setting is judged as the multiverse judges a point: :func:`point_config` at the
    design's one noise seed, :func:`run_point` under the fair rule, :func:`judge` against
    ``resolution`` (the fair rule's rows).

    Parameters
    ----------
    cfg : dict
        Validated base configuration (its ``multiverse`` section).
    choices : list of Choice
        The multiverse's choices.
    doc : dict
        :func:`comparative_doc`.
    start_u : array-like or None
        Unit coordinates of the all-claims-hold point minimised from (the most central
        design point, joint.json ``central``); None: no minimisation.
    resolution : dict, optional
        Tie limits (``read_resolution_csv``).
    band_choices : sequence of str
        The choices whose band is searched, one at a time from the printed setting.
    grid, bisections : int, optional
        The band search's grid size over each range and bisections per flip (default
        ``multiverse.flip_grid`` and ``multiverse.flip_bisections``).

    Returns
    -------
    dict
        ``band_rows`` (one per choice and interval), ``evaluations`` (every setting
        judged: choice, level, n_hold, n_pairs), ``minimal`` (:func:`minimise_changes`'
        result with levels, or None), ``minimal_point`` (u, verdicts, runs; or None).
    """
    mv = cfg["multiverse"]
    pairs = claim_pairs(doc)
    res = rule_resolution(resolution, "fair") if resolution else None
    seed = crn_seed(int(mv["seed"]))
    u0 = np.array([c.u0 for c in choices])
    names = [c.name for c in choices]
    unknown = sorted(set(band_choices) - set(names))
    if unknown:
        raise ValueError(f"band choices {unknown} are not choices with a declared range")
    memo: dict = {}

    def judge_u(u):
        key = tuple(round(float(x), 15) for x in u)
        if key not in memo:
            c_u = point_config(cfg, choices, np.asarray(u, dtype=float), seed)
            rows = run_point(c_u, noise_seeds=int(mv["noise_seeds"]))
            v = judge(rows, doc, c_u, res)
            memo[key] = (v, rows)
        return memo[key]

    evaluations, band_rows = [], []
    n_grid = int(grid if grid is not None else mv["flip_grid"])
    n_bis = int(bisections if bisections is not None else mv["flip_bisections"])
    for name in band_choices:
        ci = names.index(name)
        c = choices[ci]

        def holds(u, ci=ci, c=c):
            uu = u0.copy()
            uu[ci] = u
            v, _ = judge_u(uu)
            n_hold = sum(bool(v[p]["holds"]) for p in pairs)
            evaluations.append(
                {"choice": c.name, "u": float(u), "level": c.level(float(u)), "n_hold": n_hold, "n_pairs": len(pairs)}
            )
            return n_hold == len(pairs)

        if c.kind == "choice":
            hold_levels = [v for v in c.values if holds(c.unit(v))]
            band = {"intervals": [[c.unit(v), c.unit(v)] for v in hold_levels], "resolution": 0.0, "brackets": []}
            band.update(at_low_end=False, at_high_end=False)
        else:
            band = holding_band(holds, np.linspace(0.0, 1.0, max(n_grid, 2)), bisections=n_bis)
        if not band["intervals"]:
            band_rows.append(_band_row(c, None, band, len(pairs)))
        for iv in band["intervals"]:
            band_rows.append(_band_row(c, iv, band, len(pairs)))
    minimal, point = None, None
    if start_u is not None:
        start_u = np.asarray(start_u, dtype=float)
        start = {c.name: float(start_u[i]) if _moved(c, start_u[i]) else float(u0[i]) for i, c in enumerate(choices)}
        printed = {c.name: float(u0[i]) for i, c in enumerate(choices)}

        def evaluate(setting):
            v, rows = judge_u([setting[n] for n in names])
            return all(v[p]["holds"] for p in pairs), _signature(rows)

        minimal = minimise_changes(evaluate, start, printed, order=names)
        u_min = np.array([minimal["setting"][n] for n in names])
        v, rows = judge_u(u_min)
        minimal["levels"] = {
            k: {
                "level": choices[names.index(k)].level(minimal["setting"][k]),
                "printed": choices[names.index(k)].level(printed[k]),
            }
            for k in minimal["kept"]
        }
        minimal["start_changes"] = [n for n in names if start[n] != printed[n]]
        point = {"u": u_min, "verdicts": v, "runs": rows}
    return {"band_rows": band_rows, "evaluations": evaluations, "minimal": minimal, "minimal_point": point}


def _band_row(c: Choice, iv, band: dict, n_pairs: int) -> dict:
    def known(edge, inside: bool):
        # the evaluated level just inside (holds) or outside (fails) a band edge within the range
        if iv is None or edge in (0.0, 1.0):
            return ""
        for lo, hi in band.get("brackets", []):
            if lo <= edge <= hi:
                at_low = edge == iv[0]
                return c.level(hi if at_low == inside else lo)
        return ""

    return {
        "choice": c.name,
        "kind": c.kind,
        "printed": c.level(c.u0),
        "range_low": c.level(0.0),
        "range_high": c.level(1.0),
        "band_low": "" if iv is None else c.level(iv[0]),
        "band_high": "" if iv is None else c.level(iv[1]),
        "u_low": "" if iv is None else iv[0],
        "u_high": "" if iv is None else iv[1],
        "resolution_u": band["resolution"],
        # the levels evaluated either side of each edge inside the range (the edge is their midpoint)
        "low_holds_at": "" if iv is None else known(iv[0], True),
        "low_fails_at": "" if iv is None else known(iv[0], False),
        "high_holds_at": "" if iv is None else known(iv[1], True),
        "high_fails_at": "" if iv is None else known(iv[1], False),
        "at_range_low": bool(iv is not None and iv[0] == 0.0),
        "at_range_high": bool(iv is not None and iv[1] == 1.0),
        "contains_printed": bool(iv is not None and iv[0] <= c.u0 <= iv[1]),
        "claims_judged": n_pairs,
    }


def write_minimal_variant(path, cfg: dict, choices: list[Choice], result: dict, pairs, header: list[str]) -> None:
    """The minimal all-claims variant: only the kept changes, the seed and the saturation limit.

    Parameters
    ----------
    path : path
        The YAML written (atomically).
    cfg : dict
        Validated base configuration (its ``multiverse.seed``).
    choices : list of Choice
        The multiverse's choices.
    result : dict
        :func:`one_change`'s result with a ``minimal`` answer.
    pairs : list of (claim, scenario)
        The verdict table's rows, in order.
    header : list of str
        The comment lines, generated by the caller from the same result as one_change.json,
        so the file and every sentence about it describe one point.
    """
    point = result["minimal_point"]
    u = point["u"]
    flat = {c.name: c.value(float(u[i])) for i, c in enumerate(choices) if c.name in result["minimal"]["kept"]}
    flat["realism.seed"] = int(crn_seed(int(cfg["multiverse"]["seed"])))  # the multiverse's common noise
    # the saturation runs' limit by the rule of config saturation_check.tau_wheel_max, at this setting:
    # 80 % of the smallest peak wheel torque any of its runs needs, rounded down to 0.01 N m
    peaks = [float(r["tau_wheel_peak"]) for r in point["runs"]]
    flat["saturation_check.tau_wheel_max"] = max(0.01, math.floor(80.0 * min(peaks)) / 100.0)
    lines = [f"# {h}" if h else "#" for h in header]
    lines += [
        "# Verdicts at this setting (paper_check on the multiverse's runs):",
        "#   claim / scenario | status | worst log(AFHSM/SM)",
    ]
    for p in pairs:
        v = point["verdicts"][p]
        lines.append(f"#   {p[0]} / {p[1]} | {v['status']} | {v['y']:+.3f}")
    text = "\n".join(lines) + "\n" + yaml.safe_dump(_nested(flat), sort_keys=False, default_flow_style=None)
    atomic_write_text(path, text)


#: where the minimal variant ships (the sentences name it)
SHIPPED_VARIANT = "config/variants/all_claims_hold.yaml"


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def one_change_summary(cfg, choices, result: dict, pairs, start: dict | None, grid: int, bisections: int) -> dict:
    """The content of one_change.json: the one source of every sentence about the band and the variant.

    Parameters
    ----------
    cfg : dict
        Validated base configuration.
    choices : list of Choice
        The multiverse's choices.
    result : dict
        :func:`one_change`'s result.
    pairs : list of (claim, scenario)
        The comparative claim rows.
    start : dict or None
        The minimisation's start (``design_point``, ``distance``), None without one.
    grid, bisections : int
        The band search's settings, recorded.

    Returns
    -------
    dict
        ``band``, ``evaluations``, ``grid``, ``bisections``, ``n_pairs``, ``variant`` (the
        shipped path) and ``minimal`` (changes, reverted, greedy_kept, inert, start, steps,
        verdicts, y, n_hold; None without an all-hold point).
    """
    out = {
        "band": result["band_rows"],
        "evaluations": result["evaluations"],
        "grid": int(grid),
        "bisections": int(bisections),
        "n_pairs": len(pairs),
        "variant": SHIPPED_VARIANT,
        "minimal": None,
    }
    m = result["minimal"]
    if m is not None:
        v = result["minimal_point"]["verdicts"]
        out["minimal"] = {
            "changes": {k: m["levels"][k] for k in m["kept"]},
            "reverted": [k for k in m["start_changes"] if k not in m["kept"]],
            "greedy_kept": m["greedy_kept"],
            "inert": m["inert"],
            "start": start,
            "start_changes": m["start_changes"],
            "steps": m["steps"],
            "verdicts": {f"{c}/{s}": v[(c, s)]["status"] for c, s in pairs},
            "y": {f"{c}/{s}": float(v[(c, s)]["y"]) for c, s in pairs},
            "n_hold": sum(bool(v[p]["holds"]) for p in pairs),
        }
    return out


def _known(r: dict) -> str:
    bits = []
    if r.get("low_holds_at", "") != "":
        bits.append(f"holds at {_fmt(r['low_holds_at'])}, not at {_fmt(r['low_fails_at'])}")
    if r.get("high_holds_at", "") != "":
        bits.append(f"holds at {_fmt(r['high_holds_at'])}, not at {_fmt(r['high_fails_at'])}")
    return f" ({'; '.join(bits)})" if bits else ""


def band_sentence(summary: dict) -> str:
    """One sentence per searched choice: where every comparative claim holds, from one_change.json.

    Parameters
    ----------
    summary : dict
        :func:`one_change_summary` (or one_change.json read back).

    Returns
    -------
    str
        The sentence ("" without a searched choice).
    """
    parts = []
    by_choice: dict = {}
    for r in summary["band"]:
        by_choice.setdefault(r["choice"], []).append(r)
    n = summary["n_pairs"]
    printed_hold = {}
    for e in summary["evaluations"]:
        printed_hold.setdefault(e["choice"], {})[_fmt(e["level"])] = e["n_hold"]
    for name, rows in by_choice.items():
        r0 = rows[0]
        at = printed_hold.get(name, {}).get(_fmt(r0["printed"]))
        tail = f" (at the printed {_fmt(r0['printed'])}: {at} of {n})" if at is not None else ""
        rng = f"its declared range [{_fmt(r0['range_low'])}, {_fmt(r0['range_high'])}]"
        if r0["band_low"] == "":
            parts.append(f"no single value of {name} in {rng} makes all {n} comparative claims hold{tail}")
            continue
        ivs = " and ".join(f"[{_fmt(r['band_low'])}, {_fmt(r['band_high'])}]{_known(r)}" for r in rows)
        edge = " (up to the top of the range: the band may go on beyond it)" if rows[-1]["at_range_high"] else ""
        parts.append(
            f"changing only {name} makes all {n} comparative claims hold for {name} in {ivs} of {rng}{edge}{tail}"
        )
    if not parts:
        return ""
    return "At the printed setting, " + "; ".join(parts) + "."


def variant_sentence(summary: dict) -> str:
    """What the shipped all-claims variant changes and what it does, from one_change.json.

    Parameters
    ----------
    summary : dict
        :func:`one_change_summary` (or one_change.json read back).

    Returns
    -------
    str
        The text: its first sentence says what the variant changes and how many claims hold
        there; the rest how it was found (the greedy set, the single change, inert keys).
    """
    m = summary.get("minimal")
    if m is None:
        return f"No design point has every comparative claim holding: {summary['variant']} ships no setting."
    ch = ", ".join(f"{k} = {_fmt(v['level'])} (printed {_fmt(v['printed'])})" for k, v in m["changes"].items())
    st = m["start"] or {}
    y = m.get("y") or {}
    tight = max(y, key=y.get) if y else None
    text = (
        f"{summary['variant']} is the minimal all-claims variant: {len(m['changes'])} "
        f"change{'s' if len(m['changes']) != 1 else ''} from the printed "
        f"setting, {ch}; {m['n_hold']} of {summary['n_pairs']} comparative claims reproduce there"
    )
    if tight is not None:
        text += f" (tightest {tight}, ln(AFHSM/SM) = {y[tight]:+.3f})"
    gk = m.get("greedy_kept", list(m["changes"]))
    text += (
        f". From the most central all-hold design point (point {st.get('design_point', '?')}, "
        f"{len(m['start_changes'])} changes), reverting every change not needed, one at a time, kept {len(gk)} "
        f"({', '.join(gk)})"
    )
    if sorted(gk) != sorted(m["changes"]):
        text += f"; tried alone, {', '.join(m['changes'])} makes every claim hold by itself"
    if m["inert"]:
        text += f"; inert there (its revert changed no run): {', '.join(m['inert'])}"
    return text + "."
