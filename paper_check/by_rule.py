"""Verdicts under every gain-design rule: ``results/tables/verdicts_by_rule.csv``.

The paper gives no switching gains, and the rule that sizes them decides the
trade-off between error and torque claims (:mod:`afhsm.study.gain_rules`).  Each
rule's runs (``results/tables/gain_rules.csv``) are judged by :func:`evaluate`, the
one judging function of every section, against that rule's own resolution rows
(``results/tables/resolution.csv``, column ``gamma_from``).  Rules are reported side
by side and never pooled.  The ``fair`` rule is the headline: its statuses are those
of ``paper_check.json``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .inputs import InputError, validate_claims
from .verdicts import evaluate

__all__ = ["rule_resolution", "verdicts_by_rule", "by_rule_csv", "COLUMNS"]


def _gamma_from() -> dict:
    """gain rule -> the ``gamma_from`` of its resolution rows (:mod:`afhsm.plumbing.rules`, read lazily:
    importing paper_check loads no simulation code)."""
    from afhsm.plumbing.rules import GAMMA_FROM

    return GAMMA_FROM


#: the first eight are the table's columns since it was written; the practical-band columns follow
#: (the main verdicts' ``margin``, ``margin_metric`` and ``practical_status``, :func:`paper_check.evaluate`)
COLUMNS = (
    "rule",
    "claim",
    "scenario",
    "kind",
    "status",
    "metrics",
    "ratios",
    "tie_limits",
    "margin",
    "margin_metric",
    "practical_status",
)


def rule_resolution(resolution: Mapping | None, rule: str) -> dict | None:
    """``{(scenario, metric): r}`` of one rule from :func:`read_resolution_csv`'s mapping."""
    if resolution is None:
        return None
    src = _gamma_from()[rule]
    if src == "own":
        return {k: v for k, v in resolution.items() if len(k) == 2}
    out = {(k[0], k[1]): v for k, v in resolution.items() if len(k) == 3 and k[2] == src}
    if not out:
        raise InputError(f"resolution table: no rows with gamma_from={src!r} (gain rule {rule!r})")
    return out


def verdicts_by_rule(
    gain_rows: Iterable[Mapping],
    doc: Mapping,
    config: Mapping,
    resolution: Mapping | None,
    practical_band: float | None = None,
) -> list[dict]:
    """One row per gain rule x entry x scenario judged on the paper's runs.

    ``gain_rows``: rows of ``gain_rules.csv`` (``rule``, ``scenario``, ``controller`` and
    every metric).  Entries judged on another table (the saturation runs) are not
    rule-dependent in this sense and are left out.  ``practical_band``: the declared band
    (:func:`paper_check.inputs.read_practical_band`'s value), passed on to :func:`evaluate`,
    the one function that computes ``margin`` and ``practical_status`` (None: no practical
    status, the margin is kept).  An undefined rule has neither (empty cells).
    """
    doc = validate_claims(doc)
    by: dict = {}
    for r in gain_rows:
        try:
            by.setdefault(str(r["rule"]), []).append(r)
        except KeyError:
            raise InputError("gain-rules table: missing column 'rule'") from None
    unknown = set(by) - set(_gamma_from())
    if unknown:
        raise InputError(f"gain-rules table: unknown rule(s) {sorted(unknown)}; expected {list(_gamma_from())}")
    if "fair" not in by:
        raise InputError("gain-rules table: no rows of rule 'fair' (the headline)")
    out = []
    for rule in _gamma_from():
        if rule not in by:
            continue
        if any(str(r.get("defined", "True")) != "True" for r in by[rule]):
            # the rule gives no gain at this setting (afhsm.study.gain_rules.RuleUndefined): no verdict
            for c in doc["claims"]:
                if c["data"] != "paper":
                    continue
                for sc in c["scenarios"]:
                    out.append(
                        {
                            "rule": rule,
                            "claim": c["id"],
                            "scenario": sc,
                            "kind": c["kind"],
                            "status": "undefined",
                            "metrics": " ".join(c["metrics"]),
                            "ratios": "",
                            "tie_limits": "",
                            "margin": "",
                            "margin_metric": "",
                            "practical_status": "",
                        }
                    )
            continue
        for v in evaluate(
            by[rule],
            doc,
            config,
            resolution=rule_resolution(resolution, rule),
            summary_name=f"gain rule {rule}",
            practical_band=practical_band,
        ):
            if v["data"] != "paper":
                continue
            ev = v["metrics"]
            out.append(
                {
                    "rule": rule,
                    "claim": v["claim"],
                    "scenario": v["scenario"],
                    "kind": v["kind"],
                    "status": v["status"],
                    "metrics": " ".join(e["metric"] for e in ev),
                    "ratios": " ".join("" if e["ratio"] is None else f"{e['ratio']:.6g}" for e in ev),
                    "tie_limits": " ".join(f"{e['tie_limit']:.3g}" for e in ev if e.get("tie_limit") is not None),
                    "margin": "" if v.get("margin") is None else f"{v['margin']:.6g}",
                    "margin_metric": v.get("margin_metric") or "",
                    "practical_status": v.get("practical_status") or "",
                }
            )
    return out


def by_rule_csv(rows: Iterable[Mapping]) -> str:
    from afhsm.plumbing._io import csv_text  # the project's one table writer

    return csv_text(({k: r[k] for k in COLUMNS} for r in rows), COLUMNS)


def counts_by_rule(rows: Iterable[Mapping]) -> dict:
    """``{rule: {status: n}}`` of the comparative claims (consistency checks apart)."""
    out: dict = {}
    for r in rows:
        if r["kind"] == "claim":
            c = out.setdefault(r["rule"], {})
            c[r["status"]] = c.get(r["status"], 0) + 1
    return out
