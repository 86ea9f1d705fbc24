"""Verdict tables as plain text (CLI) and Markdown; the lines of evidence and totals the HTML
report of afhsm (``afhsm.render.html``) prints in its own table."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .verdicts import count_practical, count_statuses

__all__ = ["render_text", "render_markdown", "evidence_text", "totals_text", "headline_text", "findings_text"]


def _num(x: float | None) -> str:
    """Compact number: 4 significant digits, 'n/a' for None."""
    return "n/a" if x is None else f"{x:.4g}"


def evidence_text(ev: Mapping) -> str:
    """One metric's evidence in one line, e.g. ``rmse_x: afhsm=0.01 sm=0.04 ratio=0.25 ok``.

    Threshold checks list each controller and mark the ones that fail the bound.
    """
    vals = " ".join(f"{c}={_num(v)}" for c, v in ev["values"].items())
    if "threshold" in ev:
        bad = [ch["controller"] for ch in ev["checks"] if not ch["holds"]]
        tail = "ok" if not bad else "FAILS for " + ", ".join(bad)
        return f"{ev['metric']}: {vals} vs {ev['checks'][0]['op']} {_num(ev['threshold'])} -> {tail}"
    tail = "ok" if ev["holds"] else "FAILS"
    if ev.get("tie"):
        tail = "TIE"
    if "tie_limit" in ev:
        tail += f" (|ratio-1|={_num(ev['rel_diff'])}, tie limit {_num(ev['tie_limit'])})"
    if ev.get("equivalent"):
        tail += " [inside the practical band]"
    return f"{ev['metric']}: {vals} ratio({ev['ratio_of']})={_num(ev['ratio'])} -> {tail}"


def totals_text(verdicts: Iterable[Mapping]) -> str:
    """Claims and consistency checks counted apart, e.g. ``claims: 3 reproduced, ...``."""
    verdicts = list(verdicts)
    c = count_statuses(verdicts, "claim")
    k = count_statuses(verdicts, "consistency")
    bad = sum(1 for v in verdicts if not v["ok"] or v.get("practical_ok") is False)
    practical = ""
    if any(v.get("practical_status") is not None for v in verdicts):
        p = count_practical(verdicts)
        practical = (
            f" | under the practical band: {p['reproduced']} reproduced, {p['not_reproduced']} NOT REPRODUCED, "
            f"{p['equivalent']} EQUIVALENT, {p['inconclusive']} INCONCLUSIVE, {p['not_checkable']} not checkable"
        )
    return (
        f"claims: {c['reproduced']} reproduced, {c['not_reproduced']} NOT REPRODUCED, "
        f"{c['inconclusive']} INCONCLUSIVE, {c['not_checkable']} not checkable{practical}; "
        f"consistency checks (not claims): {k['consistent']} consistent, "
        f"{k['inconsistent']} inconsistent, {k['not_exercised']} not exercised; "
        f"{bad} differ from the claims file"
    )


def _finding_counts(c: Mapping) -> str:
    return f"{c['holds']} hold, {c['mixed']} mixed, {c['fails']} fail, {c['not_checkable']} not checkable"


def headline_text(report: Mapping) -> str:
    """The headline of a verdicts JSON: findings and rows, under the numerical tie rule and under
    the practical band, side by side (never pooled)."""
    n = report["counts"]
    rows = sum(n.values()) - n.get("not_checkable", 0)
    f = report.get("findings") or []
    judged = sum(1 for x in f if x["status"] != "not_checkable")
    out = (
        f"numerical tie rule: findings {_finding_counts(report['counts_findings'])} (of {judged} judged); "
        f"rows {n['reproduced']} of {rows} reproduced"
    )
    p, band = report.get("counts_practical"), report.get("practical_band")
    if p is not None and band is not None:
        out += (
            f"  ||  practical band ±{band['value']:g} ({band['path']}: {band['key']}): findings "
            f"{_finding_counts(report['counts_findings_practical'])}; rows {p['reproduced']} of {rows} reproduced, "
            f"{p['equivalent']} equivalent"
        )
    return out


def _m(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.4g}"


def findings_text(items: Iterable[Mapping]) -> list[str]:
    """Lines of the findings: status under both bands, sentence, member rows with their margins."""
    out = []
    for f in items:
        out.append(
            f"  * {f['id']}: {f['status'].upper()} (numerical) / {str(f['practical_status']).upper()} (practical band): {f['sentence']}"
        )
        for m in f["members"]:
            out.append(
                f"      {m['claim']} / {m['scenario']}: margin {_m(m['margin'])}"
                + (f" ({m['margin_metric']})" if m.get("margin_metric") else "")
                + f", {m['status']} | {m['practical_status']}"
            )
    return out


def render_text(verdicts: list[Mapping], report: Mapping | None = None) -> str:
    """Plain-text verdict table (the numerical verdict, the margin and the verdict under the
    practical band side by side), then the findings (``report``: the verdicts JSON), then a
    section on every row that is not REPRODUCED."""
    w_claim = max([len("CLAIM")] + [len(v["claim"]) for v in verdicts])
    w_scen = max([len("SCENARIO")] + [len(v["scenario"]) for v in verdicts])
    w_lab = max([len("VERDICT")] + [len(v["label"]) for v in verdicts])
    w_p = max([len("PRACTICAL BAND")] + [len(v.get("practical_label") or "-") for v in verdicts])
    lines = [
        f"{'CLAIM':<{w_claim}}  {'SCENARIO':<{w_scen}}  {'VERDICT':<{w_lab}}  {'MARGIN':<8}  "
        f"{'PRACTICAL BAND':<{w_p}}  RELATION"
    ]
    lines.append("-" * (len(lines[0]) + 24))
    for v in verdicts:
        margin = "-" if v.get("kind") != "claim" else _m(v.get("margin"))
        lines.append(
            f"{v['claim']:<{w_claim}}  {v['scenario']:<{w_scen}}  {v['label']:<{w_lab}}  {margin:<8}  "
            f"{v.get('practical_label') or '-':<{w_p}}  {v['relation']}"
        )
        lines += [" " * (w_claim + 4) + evidence_text(ev) for ev in v["metrics"]]
    items = (report or {}).get("findings")
    if items:
        lines += ["", "FINDINGS (rows sharing one mechanism; status under the numerical rule / the practical band):"]
        lines += findings_text(items)
    lines += _attention_text(verdicts)
    return "\n".join(lines)


def _attention_text(verdicts: list[Mapping]) -> list[str]:
    """Lines for every row that is not reproduced / consistent, and for the differing ones."""
    out = []
    groups = (
        ("differs", "DIFFERS FROM THE CLAIMS FILE (update the code or the record):"),
        ("differs_practical", "DIFFERS FROM THE CLAIMS FILE UNDER THE PRACTICAL BAND (expected_practical):"),
        ("equivalent", "EQUIVALENT UNDER THE PRACTICAL BAND (a practical tie):"),
        ("not_reproduced", "NOT REPRODUCED:"),
        ("inconclusive", "INCONCLUSIVE (tie):"),
        ("not_checkable", "NOT CHECKABLE:"),
        ("inconsistent", "INCONSISTENT:"),
        ("not_exercised", "NOT EXERCISED:"),
    )
    for key, header in groups:
        if key == "differs":
            rows = [v for v in verdicts if not v["ok"]]
        elif key == "differs_practical":
            rows = [v for v in verdicts if v.get("practical_ok") is False]
        elif key == "equivalent":
            rows = [v for v in verdicts if v.get("practical_status") == "equivalent" and v.get("practical_ok")]
        else:
            rows = [v for v in verdicts if v["ok"] and v["status"] == key]
        if not rows:
            continue
        out += ["", header]
        for v in rows:
            failing = [ev["metric"] for ev in v["metrics"] if not ev["holds"]]
            practical = (
                f" [practical band: {v['practical_status']}, recorded {v['expected_practical']}]"
                if v.get("practical_status") is not None
                else ""
            )
            out.append(
                f"  * {v['claim']} / {v['scenario']}: {v['title']} "
                f"[status {v['status']}, recorded {v['expected']}]{practical}"
                + (f" [failing: {', '.join(failing)}]" if failing else "")
            )
            if key == "equivalent" and v.get("practical_reason"):
                out.append(f"      practical: {v['practical_reason']}")
            if v.get("cause"):
                out.append(f"      cause:    {v['cause']}")
            if v.get("reason"):
                out.append(f"      reason:   {v['reason']}")
            if v.get("evidence"):
                out.append(f"      evidence: {v['evidence']}")
    return out


def _md(text: str) -> str:
    """Escape a Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(verdicts: list[Mapping]) -> str:
    """GitHub-flavoured Markdown table, one row per (claim, scenario)."""
    lines = ["| Claim | Scenario | Relation | Evidence | Expected | Verdict |", "|---|---|---|---|---|---|"]
    for v in verdicts:
        label = v["label"] if v["outcome"] == "passed" else f"**{v['label']}**"
        if not v["ok"]:
            label += f" -- differs from the record ({v['expected']})"
        if v.get("reason") and v["outcome"] != "passed":
            label += f" ({v['reason']})"
        if v.get("practical_status") is not None:  # beside the numerical verdict, never pooled with it
            label += f"; margin {_m(v.get('margin'))}, practical band: {v['practical_label']}"
            if v.get("practical_ok") is False:
                label += f" -- differs from the record ({v['expected_practical']})"
        ev = "<br>".join(_md(evidence_text(e)) for e in v["metrics"])
        lines.append(
            f"| {_md(v['claim'])} | {_md(v['scenario'])} | `{_md(v['relation'])}` | "
            f"{ev} | {_md(v['expected'])} | {_md(label)} |"
        )
    lines += ["", f"Totals: {totals_text(verdicts)}"]
    return "\n".join(lines)
