"""The all-claims-hold points of the design (the nearest to the defaults, the most central) and the variant."""

from __future__ import annotations

import math

import numpy as np
import yaml

from ....plumbing._io import atomic_write_text
from ..runs import Choice, crn_seed, point_config, point_runs
from .verdicts import claim_pairs, judge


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
    last = {"near": {}}  # the point judged before lends what the next one shares with it (point_runs)

    def all_at(u):
        cfg = point_config(base, choices, u, seed)
        rows, last["near"] = point_runs(cfg, noise_seeds=int(mv["noise_seeds"]), near=last["near"])
        v = judge(rows, doc, cfg, resolution)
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
