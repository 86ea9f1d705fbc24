"""The one change: the band of one choice where every claim holds, and the fewest changes that make all hold."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import yaml

from ....plumbing._io import atomic_write_text
from ..runs import Choice, crn_seed, point_config, point_runs
from .all_hold import _moved, _nested
from .flips import find_flips
from .verdicts import claim_pairs, judge, rule_resolution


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
    last = {"near": {}}  # the setting judged before lends what its neighbour shares with it (point_runs)

    def judge_u(u):
        key = tuple(round(float(x), 15) for x in u)
        if key not in memo:
            c_u = point_config(cfg, choices, np.asarray(u, dtype=float), seed)
            rows, last["near"] = point_runs(c_u, noise_seeds=int(mv["noise_seeds"]), near=last["near"])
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
