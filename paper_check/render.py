"""Verdict tables as plain text (CLI) and Markdown; the lines of evidence and totals the HTML
report of afhsm (``afhsm.render.html``) prints in its own table."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .verdicts import count_statuses

__all__ = ["render_text", "render_markdown", "evidence_text", "totals_text"]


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
    return f"{ev['metric']}: {vals} ratio({ev['ratio_of']})={_num(ev['ratio'])} -> {tail}"


def totals_text(verdicts: Iterable[Mapping]) -> str:
    """Claims and consistency checks counted apart, e.g. ``claims: 3 reproduced, ...``."""
    verdicts = list(verdicts)
    c = count_statuses(verdicts, "claim")
    k = count_statuses(verdicts, "consistency")
    bad = sum(1 for v in verdicts if not v["ok"])
    return (
        f"claims: {c['reproduced']} reproduced, {c['not_reproduced']} NOT REPRODUCED, "
        f"{c['inconclusive']} INCONCLUSIVE, {c['not_checkable']} not checkable; "
        f"consistency checks (not claims): {k['consistent']} consistent, "
        f"{k['inconsistent']} inconsistent, {k['not_exercised']} not exercised; "
        f"{bad} differ from the claims file"
    )


def render_text(verdicts: list[Mapping]) -> str:
    """Plain-text verdict table, then a section on every row that is not REPRODUCED."""
    w_claim = max([len("CLAIM")] + [len(v["claim"]) for v in verdicts])
    w_scen = max([len("SCENARIO")] + [len(v["scenario"]) for v in verdicts])
    w_lab = max([len("VERDICT")] + [len(v["label"]) for v in verdicts])
    lines = [f"{'CLAIM':<{w_claim}}  {'SCENARIO':<{w_scen}}  {'VERDICT':<{w_lab}}  RELATION"]
    lines.append("-" * (len(lines[0]) + 24))
    for v in verdicts:
        lines.append(f"{v['claim']:<{w_claim}}  {v['scenario']:<{w_scen}}  {v['label']:<{w_lab}}  {v['relation']}")
        lines += [" " * (w_claim + 4) + evidence_text(ev) for ev in v["metrics"]]
    lines += _attention_text(verdicts)
    return "\n".join(lines)


def _attention_text(verdicts: list[Mapping]) -> list[str]:
    """Lines for every row that is not reproduced / consistent, and for the differing ones."""
    out = []
    groups = (
        ("differs", "DIFFERS FROM THE CLAIMS FILE (update the code or the record):"),
        ("not_reproduced", "NOT REPRODUCED:"),
        ("inconclusive", "INCONCLUSIVE (tie):"),
        ("not_checkable", "NOT CHECKABLE:"),
        ("inconsistent", "INCONSISTENT:"),
        ("not_exercised", "NOT EXERCISED:"),
    )
    for key, header in groups:
        rows = [v for v in verdicts if (not v["ok"] if key == "differs" else v["ok"] and v["status"] == key)]
        if not rows:
            continue
        out += ["", header]
        for v in rows:
            failing = [ev["metric"] for ev in v["metrics"] if not ev["holds"]]
            out.append(
                f"  * {v['claim']} / {v['scenario']}: {v['title']} "
                f"[status {v['status']}, recorded {v['expected']}]"
                + (f" [failing: {', '.join(failing)}]" if failing else "")
            )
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
        ev = "<br>".join(_md(evidence_text(e)) for e in v["metrics"])
        lines.append(
            f"| {_md(v['claim'])} | {_md(v['scenario'])} | `{_md(v['relation'])}` | "
            f"{ev} | {_md(v['expected'])} | {_md(label)} |"
        )
    lines += ["", f"Totals: {totals_text(verdicts)}"]
    return "\n".join(lines)
