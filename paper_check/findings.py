"""Findings: the rows of the claims file that share one mechanism, judged together (holds /
mixed / fails under each band), and the counts of the rows under the practical band."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .claims_file import validate_claims

#: statuses of a comparative row under the practical band (``equivalent``: a practical tie)
PRACTICAL_STATUSES = ("reproduced", "not_reproduced", "equivalent", "inconclusive", "not_checkable")
#: statuses of a finding (:func:`finding_status`)
FINDING_STATUSES = ("holds", "mixed", "fails", "not_checkable")


def finding_status(statuses: Iterable[str | None]) -> str | None:
    """A finding's status from its member rows' statuses (one band): not_checkable when every
    member is; else, over the checkable members, holds if every one is reproduced, fails if none
    is, mixed otherwise.  None when a member has no status (no band given)."""
    statuses = list(statuses)
    if any(s is None for s in statuses):
        return None
    judged = [s for s in statuses if s != "not_checkable"]
    if not judged:
        return "not_checkable"
    n = sum(s == "reproduced" for s in judged)
    return "holds" if n == len(judged) else ("fails" if n == 0 else "mixed")


def findings(verdicts: Iterable[Mapping], doc: Mapping) -> list[dict]:
    """One entry per finding of the claims file: ``id``, ``sentence``, ``members`` (its rows: claim,
    scenario, status, practical_status, margin, margin_metric, ratios), ``status`` and
    ``practical_status`` (:func:`finding_status`).  Findings without a judged row are left out."""
    doc = validate_claims(doc)
    rows = [v for v in verdicts if v["kind"] == "claim"]
    out = []
    for f in doc["findings"]:
        members = [
            {
                "claim": v["claim"],
                "scenario": v["scenario"],
                "status": v["status"],
                "practical_status": v.get("practical_status"),
                "margin": v.get("margin"),
                "margin_metric": v.get("margin_metric"),
                "ratios": {e["metric"]: e["ratio"] for e in v["metrics"]},
            }
            for v in rows
            if v.get("finding") == f["id"]
        ]
        if not members:
            continue
        out.append(
            {
                "id": f["id"],
                "sentence": f["sentence"],
                "status": finding_status(m["status"] for m in members),
                "practical_status": finding_status(m["practical_status"] for m in members),
                "members": members,
            }
        )
    return out


def count_findings(items: Iterable[Mapping], key: str = "status") -> dict[str, int]:
    """Number of findings per status (``key``: ``status`` or ``practical_status``)."""
    counts = dict.fromkeys(FINDING_STATUSES, 0)
    for f in items:
        if f[key] is not None:
            counts[f[key]] += 1
    return counts


def count_practical(verdicts: Iterable[Mapping]) -> dict[str, int]:
    """Number of comparative rows per status under the practical band."""
    counts = dict.fromkeys(PRACTICAL_STATUSES, 0)
    for v in verdicts:
        if v["kind"] == "claim" and v.get("practical_status") is not None:
            counts[v["practical_status"]] += 1
    return counts
