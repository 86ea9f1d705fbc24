"""The analysis of the multiverse: every output from the shards' runs and the flip-point parts."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ....plumbing._io import atomic_write_text
from ....plumbing.tables_io import files_text, read_keyed_rows, refuse_missing
from ..runs import CONTROLLERS, Choice, crn_seed, point_config, write_csv
from .all_hold import _central_all_hold, _from_printed, _moved, _nearest_all_hold, _write_variant
from .by_rule import _joint_by_rule, _judge_rule, _rule_fractions
from .intervals import fraction_interval, morris_indices, morris_without_diverged, sobol_indices
from .reading import RUN_KEY, _read_by_rule, _read_flips, _read_runs
from .verdicts import Y_CLIP, claim_pairs, comparative_doc, judge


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
        The multiverse's choices (:func:`afhsm.study.multiverse.runs.load_choices`).
    design : ndarray, shape (n_points, n_choices)
        The design points, in [0, 1] per choice (:func:`afhsm.study.multiverse.runs.read_design`).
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
    judge : the verdicts of one point; afhsm.study.multiverse.runs.run_point : its rows.

    Examples: see tests/test_multiverse.py (the tiny multiverse; a full study run).
    """
    outdir = Path(outdir)
    mv = cfg["multiverse"]
    doc = comparative_doc(claims)
    pairs = claim_pairs(doc)
    rules = tuple(mv["gain_rules"])
    runs = _read_runs(run_paths, rules, arg="--runs")
    n = len(design)
    _refuse_uncovered(cfg, runs, rules, n, run_paths)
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
    verdict_rows, Y, H, status = _judge_points(cfg, choices, design, by_point, doc, pairs, resolution)
    write_csv(outdir / "verdicts.csv", verdict_rows)
    Yc = np.clip(Y, -Y_CLIP, Y_CLIP)  # inf (a zero metric) and diverged points bounded
    write_csv(outdir / "hold_fractions.csv", _hold_rows(H, verdict_rows, pairs, mv, len(choices)))
    rule_rows, rule_joint = [], {}
    for rule in rules:
        if rule == "fair":
            H_r, st_r = H, status
        else:
            H_r, st_r = _judge_rule(by_rule_point[rule], n, cfg, choices, design, doc, pairs, resolution, rule)
        rows_r, rule_joint[rule] = _rule_fractions(rule, H_r, st_r, pairs, mv, len(choices))
        rule_rows += rows_r
    write_csv(outdir / "hold_fractions_by_rule.csv", rule_rows)
    write_csv(outdir / "sensitivity.csv", _sensitivity(choices, design, Yc, status, pairs, mv))
    if flips is not None:
        _write_flips(outdir, flips, choices, rules, pairs)
    joint = _joint(cfg, choices, design, H, Y, status, doc, pairs, resolution, variant, by_point)
    joint["by_gain_rule"] = _joint_by_rule(verdicts_by_rule, rule_joint) if by_rule else None
    if fp is not None:
        joint["fronts"] = {
            "n_all_hold_pairs": len(fp),
            "pairs": [f"AFHSM {r['afhsm_setting']} with SM {r['sm_setting']}" for r in fp],
            "source": "results/fronts/all_hold_pairs.csv (no gain rule: each controller over its own tuning)",
        }
    atomic_write_text(outdir / "joint.json", json.dumps(joint, indent=2, default=float) + "\n")
    return joint


def _refuse_uncovered(cfg, runs, rules, n, run_paths) -> None:
    """Refuse runs that miss a point of the design, a gain rule's point, or a run of a controller."""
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


def _judge_points(cfg, choices, design, by_point, doc, pairs, resolution):
    """The fair rule's verdicts at every design point: the rows of verdicts.csv, and y, holds and
    status as arrays (n_points, pairs)."""
    mv = cfg["multiverse"]
    n = len(design)
    verdict_rows, Y, H = [], np.zeros((n, len(pairs))), np.zeros((n, len(pairs)), bool)
    status = np.empty((n, len(pairs)), dtype=object)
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
    return verdict_rows, Y, H, status


def _hold_rows(H, verdict_rows, pairs, mv, n_choices) -> list[dict]:
    """The rows of hold_fractions.csv (the fair rule), one per (claim, scenario)."""
    n = len(H)
    hold_rows = []
    for j, (claim, scen) in enumerate(pairs):
        k = int(H[:, j].sum())
        lo, hi, how = fraction_interval(H[:, j], mv, n_choices)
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
    return hold_rows


def _sensitivity(choices, design, Yc, status, pairs, mv) -> list[dict]:
    """The rows of sensitivity.csv: per (claim, scenario) the choices ranked by Morris mu* or Sobol ST."""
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
    return sens


def _write_flips(outdir, flips, choices, rules, pairs) -> None:
    """flip_points_by_rule.csv (every rule's rows, sorted) and flip_points.csv (the fair rule's)."""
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


def _joint(cfg, choices, design, H, Y, status, doc, pairs, resolution, variant, by_point) -> dict:
    """joint.json without its by-rule and fronts parts: the fraction where every claim holds, the
    all-hold point nearest to the defaults and the most central one (whose variant is written)."""
    mv = cfg["multiverse"]
    n = len(design)
    u0 = np.array([c.u0 for c in choices])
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
        _central(cfg, choices, central, joint, Y, status, pairs, variant, by_point)
    if central is None:
        atomic_write_text(
            variant,
            "# No design point of the multiverse has every comparative claim holding at once;\n"
            "# there is no all-claims-hold setting to ship (results/multiverse/joint.json).\n{}\n",
        )
    return joint


def _central(cfg, choices: list[Choice], central, joint, Y, status, pairs, variant, by_point) -> None:
    """joint.json's ``central`` (filled in ``joint``) and the variant written at that point."""
    mv = cfg["multiverse"]
    u0 = np.array([c.u0 for c in choices])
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
