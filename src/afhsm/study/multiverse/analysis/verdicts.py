"""The verdicts of one design point: the comparative claims, judged by paper_check on the point's runs."""

from __future__ import annotations

import copy
import math
from pathlib import Path

from paper_check.by_rule import rule_resolution as _rule_rows
from paper_check.inputs import InputError

from ....numerics import detmath
from ..runs import CONTROLLERS, SPREAD_ROW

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

    ``rows`` are :func:`afhsm.study.multiverse.runs.run_point` rows (both controllers of each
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
        One gain rule's :func:`afhsm.study.multiverse.runs.run_point` rows.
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
    >>> from afhsm.study.multiverse.runs import run_point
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
