"""The evidence of one metric and the rules that judge it: the relation's threshold, each
controller's value and ratio, the numerical tie rule (a tie within ``safety_factor x`` the measured
resolution), the practical band and the least favourable margin (:mod:`paper_check.verdicts`
combines them into one verdict per claim and scenario)."""

from __future__ import annotations

import math
import operator
from collections.abc import Mapping
from typing import Any

from .inputs import InputError, config_value

OPERATORS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}


def resolve_threshold(rhs: Any, config: Mapping | None, config_name: str) -> dict | None:
    """Resolve a numeric or ``{config: key}`` right-hand side; None for a controller."""
    if isinstance(rhs, str):
        return None
    if isinstance(rhs, Mapping):
        key = rhs["config"]
        return {"value": config_value(config or {}, key, config_name), "source": f"{config_name}: {key}", "key": key}
    return {"value": float(rhs), "source": "claims file", "key": None}


def comparative_status(evidence: list[dict]) -> str:
    """reproduced / not_reproduced / inconclusive from per-metric evidence."""
    if any(not e["holds"] and not e.get("tie") for e in evidence):
        return "not_reproduced"
    if any(e.get("tie") for e in evidence):
        return "inconclusive"
    return "reproduced"


def judge_ratio(ratio: float, tie_limit: float, op: str = "<") -> str:
    """Status of one comparison ``proposed op baseline`` given as a ratio proposed / baseline.

    The rule of every comparative verdict (:func:`metric_evidence`,
    :func:`comparative_status`) for a ratio computed elsewhere (the fronts' largest
    ratio at equal effort): a tie when ``|ratio - 1| <= tie_limit``.
    """
    holds = bool(OPERATORS[op](ratio, 1.0))
    tie = bool(abs(ratio - 1.0) <= tie_limit)
    return comparative_status([{"holds": holds, "tie": tie}])


def within_band(ratio: float | None, band: float) -> bool:
    """``ratio`` inside the practical band ``[1/(1+band), 1+band]``."""
    return ratio is not None and 1.0 / (1.0 + band) <= ratio <= 1.0 + band


def practical_status_of(evidence: list[dict], band: float) -> str:
    """Status of a comparative row under the practical band (per-metric ``evidence``).

    The band re-judges the comparisons the numerical rule resolves: a numerical tie stays a
    tie (inconclusive); a resolved metric inside the band is a practical tie (equivalent);
    outside it the relation decides.  The row: not_reproduced if a resolved metric fails
    outside the band, else inconclusive if a metric is a numerical tie, else equivalent if a
    metric lies inside the band, else reproduced.
    """
    inside = [within_band(e["ratio"], band) and not e.get("tie") for e in evidence]
    if any(not e["holds"] and not e.get("tie") and not i for e, i in zip(evidence, inside, strict=True)):
        return "not_reproduced"
    if any(e.get("tie") for e in evidence):
        return "inconclusive"
    if any(inside):
        return "equivalent"
    return "reproduced"


def margin_of(evidence: list[dict], op: str) -> tuple[float | None, str | None]:
    """The least favourable ratio lhs / rhs over the metrics and lhs controllers, and its metric
    (the largest for ``<``, ``<=``; the smallest for ``>``, ``>=``); None when a ratio is undefined."""
    pairs = [(ch["ratio"], e["metric"]) for e in evidence for ch in e["checks"]]
    if not pairs or any(r is None for r, _m in pairs):
        return None, None
    return (max if op in ("<", "<=") else min)(pairs, key=lambda p: p[0])


def resolution_of(resolution: Mapping | None, scenario: str, metric: str) -> float | None:
    """Measured relative resolution of the ratio of ``metric`` in ``scenario``."""
    if resolution is None:
        return None
    if (scenario, metric) not in resolution:
        raise InputError(f"resolution table: no row for scenario={scenario!r}, metric={metric!r}")
    return float(resolution[(scenario, metric)])


def resolution_at_equal_gain(resolution: Mapping | None, scenario: str, metric: str, gamma_from: str) -> tuple:
    """(resolution of the ratio at equal gain ``gamma_from``, where it comes from).

    From the equal-gain rows ``(scenario, metric, gamma_from)`` when the table has any;
    a table without equal-gain rows (an older run, a hand-made mapping) falls back to
    the fair rule's resolution and says so in the evidence.
    """
    if resolution is None:
        return None, None
    if any(len(k) == 3 for k in resolution):
        key = (scenario, metric, gamma_from)
        if key not in resolution:
            raise InputError(
                f"resolution table: no equal-gain row for scenario={scenario!r}, metric={metric!r}, "
                f"gamma_from={gamma_from!r}"
            )
        return float(resolution[key]), f"equal gain ({gamma_from})"
    return resolution_of(resolution, scenario, metric), "fair rule (the table has no equal-gain rows)"


def metric_evidence(
    metric: str,
    rel: Mapping,
    values: Mapping,
    threshold: dict | None,
    doc: Mapping,
    resolution: float | None = None,
    safety: float = 1.0,
) -> dict:
    """Evidence of one metric: every controller's value, the checks and the ratio.

    ``ratio`` is proposed / baseline (e.g. afhsm / sm; None when the baseline is 0);
    each check has its own ``ratio`` = lhs value / rhs value.  For a comparison with a
    measured ``resolution``, ``rel_diff = |ratio - 1|``, ``tie_limit = safety x
    resolution`` and ``tie`` (rel_diff <= tie_limit) are recorded.
    """
    vals = {c: values[c][metric] for c in values}
    if threshold is None:
        rhs_value, rhs_name = vals[rel["rhs"]], rel["rhs"]
    else:
        rhs_value, rhs_name = threshold["value"], threshold["source"]
    checks = [
        {
            "controller": c,
            "value": vals[c],
            "op": rel["op"],
            "rhs": rhs_name,
            "rhs_value": rhs_value,
            "ratio": ratio_or_none(vals[c], rhs_value),
            "holds": bool(OPERATORS[rel["op"]](vals[c], rhs_value)),
        }
        for c in rel["lhs"]
    ]
    out = {
        "metric": metric,
        "values": vals,
        "ratio": ratio_or_none(vals[doc["proposed"]], vals[doc["baseline"]]),
        "ratio_of": f"{doc['proposed']}/{doc['baseline']}",
        "checks": checks,
        "holds": all(ch["holds"] for ch in checks),
    }
    if threshold is not None:
        out["threshold"] = threshold["value"]
        out["threshold_source"] = threshold["source"]
    elif resolution is not None:
        r = out["ratio"]
        out["resolution"] = resolution
        out["tie_limit"] = safety * resolution
        out["rel_diff"] = None if r is None else abs(r - 1.0)
        out["tie"] = bool(r is not None and abs(r - 1.0) <= safety * resolution)
    return out


def ratio_or_none(num: float, den: float) -> float | None:
    """num / den, or None when undefined (den == 0)."""
    if den == 0.0:
        return None
    r = num / den
    return r if math.isfinite(r) else None


def relation_text(rel: Mapping, threshold: dict | None = None) -> str:
    """Human-readable relation, e.g. ``afhsm < sm`` or ``sm, afhsm <= 1 N m (config: ...)``."""
    lhs = ", ".join(rel["lhs"]) if not isinstance(rel["lhs"], str) else rel["lhs"]
    if not lhs:
        return "not checkable"
    if threshold is None and isinstance(rel["rhs"], str):
        return f"{lhs} {rel['op']} {rel['rhs']}"
    unit = f" {rel['unit']}" if rel.get("unit") else ""
    if threshold is None:  # unresolved config threshold
        return f"{lhs} {rel['op']} {rel['rhs']}"
    if threshold["key"]:
        return f"{lhs} {rel['op']} {threshold['value']:g}{unit} ({threshold['key']})"
    return f"{lhs} {rel['op']} {threshold['value']:g}{unit}"
