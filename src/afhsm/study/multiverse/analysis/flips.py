"""Flip points: where a claim's verdict changes along one choice, the others at their defaults."""

from __future__ import annotations

import numpy as np

from ..runs import Choice, crn_seed, point_config, point_runs
from .verdicts import judge, rule_resolution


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

    Built once per scenario and passed down: the default point's trajectory samples and a
    priori design (:func:`afhsm.study.multiverse.runs.point_runs`); a point that moves one choice
    recomputes only the steps that choice reaches (none for most choices), then its runs.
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
    raw, memo, near = {}, {}, {}

    def run(key, uu, scenario):
        cfg = point_config(base, choices, uu, seed)
        rows, prepared = point_runs(cfg, [scenario], run_rules, nseeds, near=near.get(scenario))
        raw[key] = (cfg, rows)
        return prepared

    def verdicts(ci, u, scenario, rule):
        # every choice at its default is one configuration: one key for all ci
        at_default = float(u) == float(u0[ci])
        key = (-1, scenario) if at_default else (ci, round(float(u), 15), scenario)
        if (-1, scenario) not in raw:  # the default point first: every other point borrows from it
            near[scenario] = run((-1, scenario), u0.copy(), scenario)
        if key not in raw:
            uu = u0.copy()
            uu[ci] = u
            run(key, uu, scenario)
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
