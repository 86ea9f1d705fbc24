"""The gain rules' forks: each rule's holds against its own resolution rows, its fractions, its joint answer."""

from __future__ import annotations

import math

import numpy as np

from ..runs import crn_seed, point_config
from .intervals import fraction_interval
from .verdicts import judge, rule_resolution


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
