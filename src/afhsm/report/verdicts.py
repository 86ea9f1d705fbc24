"""The verdicts of the report: the comparative claims with their evidence in units and the
assumption that decides each, the consistency checks apart, the full table; the verdicts per gain
rule side by side; the numerical resolution of the judged metrics."""

from __future__ import annotations

from pathlib import Path

from ..plumbing.rules import EFFORT_CLAIMS
from ..render.inputs import read_csv
from .headline import RULE_LABELS, claims_changes_text, first_screen

#: units of the judged metrics, for the headline (value scale, unit)
METRIC_UNITS = {
    "rmse_x": (1e3, "mm"),
    "rmse_y": (1e3, "mm"),
    "maxss_pos": (1e3, "mm"),
    "max_pos": (1e3, "mm"),
    "rmse_theta": (1e3, "mrad"),
    "maxss_theta": (1e3, "mrad"),
    "max_theta": (1e3, "mrad"),
    "tau_rms_x": (1, "N"),
    "tau_rms_y": (1, "N"),
    "tau_rms_theta": (1, "N m"),
    "tau_peak_x": (1, "N"),
    "tau_peak_y": (1, "N"),
    "tau_peak_theta": (1, "N m"),
    "energy": (1, "N² m² s"),
    "tv_x": (1, "N"),
    "tv_y": (1, "N"),
    "tv_theta": (1, "N m"),
    "tau_wheel_peak": (1, "N m"),
    "sat_frac": (1, ""),
}


def _with_unit(metric: str, value: float) -> str:
    scale, unit = METRIC_UNITS.get(metric, (1, ""))
    return f"{value * scale:.3g} {unit}".strip()


def _evidence(v: dict) -> list[dict]:
    """One line per metric (the ``evidence`` macro): SM value, AFHSM value (with units), ratio and the tie limit."""
    out = []
    for m in v["metrics"]:
        vals = m["values"]
        line = {
            "metric": m["metric"],
            "sm": _with_unit(m["metric"], vals["sm"]),
            "afhsm": _with_unit(m["metric"], vals["afhsm"]),
            "limit": None,
            "ratio": None,
            "tie_limit": None,
        }
        if "threshold" in m:
            line["limit"] = _with_unit(m["metric"], m["threshold"])
        elif m.get("ratio") is not None:
            line["ratio"] = f"{m['ratio']:.3g}"
            if m.get("tie_limit") is not None:
                line["tie_limit"] = f"{m['tie_limit']:.2g}"
        out.append(line)
    return out


def _deciding(v: dict, results: Path | None) -> str:
    """The assumption that decides a comparative verdict: the multiverse study's answer
    when it ran, else what the equal-gain experiment says."""
    try:
        from ..study.multiverse.figures import deciding_choice  # the multiverse study

        if results is not None:
            text = deciding_choice(v["claim"], v["scenario"], results)
            if text:
                return text
    except (ImportError, FileNotFoundError, KeyError, ValueError):
        pass
    cause = v.get("cause", "")
    if cause.startswith("switching gain"):
        return (
            "the gain rules: SM's γ bounds |λ_o|, AFHSM's only |e_d| (Eq 55; "
            "control.gain_margin, disturbance.bias); see the equal-gain table and the gain map"
        )
    if cause.startswith("estimator"):
        return "the fuzzy estimator and its rate η (control.adaptation_rate, Eq 53); see the gain map"
    return "see the gain map and the equal-gain table"


def verdicts_section(check: dict, results: Path | None = None) -> dict:
    """The first screen (``verdicts.html.j2``): the comparative claims (verdict, evidence with
    units, attribution, deciding assumption), then the consistency checks apart, then the full table."""
    from paper_check.render import evidence_text, totals_text

    verdicts = check["verdicts"]
    claims = [v for v in verdicts if v["kind"] == "claim"]
    cons = [v for v in verdicts if v["kind"] == "consistency"]
    n = check.get("counts") or {}
    differ = [v for v in verdicts if not v["ok"]]
    judged = [v for v in claims if v["status"] != "not_checkable"]
    msg = (
        f"Of {len(judged)} comparative claim checks (claim × scenario) {n.get('reproduced', 0)} are "
        f"reproduced, {n.get('not_reproduced', 0)} NOT REPRODUCED and {n.get('inconclusive', 0)} "
        f"INCONCLUSIVE (a tie within the numerical resolution); {n.get('not_checkable', 0)} rows "
        f"cannot be checked. The {len(cons)} consistency checks below are not claims and are not "
        "counted here."
    )
    wins = [v for v in judged if v["status"] == "reproduced"]
    if wins and all(v.get("cause", "").startswith("switching gain") for v in wins):
        msg += (
            " Every reproduced advantage disappears with both controllers at the same switching "
            "gain: it comes from AFHSM's smaller γ, not from its estimator."
        )
    if differ:
        msg += f" {len(differ)} status(es) differ from what paper_check/claims.yaml records: the run FAILS."
    cls = "bad" if differ else ("good" if n.get("reproduced") == len(judged) else "mixed")
    rows = []
    for v in claims:
        status = v["status"]
        rows.append(
            {
                "claim": v["claim"],
                "title": v["title"],
                # the paper's own words beside its verdict, open (claims.yaml, with where they are printed)
                "paper": v.get("paper") or (),
                "scenario": v["scenario"],
                "status": status,
                "label": v["label"] + ("" if v["ok"] else " (differs from claims.yaml!)"),
                "evidence": _evidence(v) if v["metrics"] else None,
                "reason": v.get("reason") or "",
                "equal_gain": [
                    (src.upper(), o["status"].replace("_", " ")) for src, o in (v.get("equal_gain") or {}).items()
                ],
                "cause": v.get("cause", ""),
                "deciding": _deciding(v, results) if status != "not_checkable" else None,
            }
        )
    consistency = [
        {
            "claim": v["claim"],
            "title": v["title"],
            "scenario": v["scenario"],
            "data": v["data"],
            "status": v["status"],
            "label": v["label"] + ("" if v["ok"] else " (differs from claims.yaml!)"),
            "evidence": _evidence(v),
        }
        for v in cons
    ]
    tie = check.get("tie_rule") or {}
    # the full table: every verdict with the paper's sentences, the claim's relation, the recorded reasons
    full = [dict(v, evidence_lines=[evidence_text(x) for x in v["metrics"]]) for v in verdicts]
    return {
        "banner": msg,
        "class": cls,
        "claims_changes": claims_changes_text(check),
        "findings": first_screen(check, results) if results is not None else None,
        "rows": rows,
        "consistency": consistency,
        "tie_rationale": tie.get("rationale", "") if tie else None,
        "full": full,
        "totals": totals_text(verdicts),
    }


def by_rule_section(check: dict) -> dict | None:
    """Verdicts per gain rule, side by side (never pooled): the first screen's second table."""
    by = check.get("by_rule")
    if not by:
        return None
    rules = [r for r in RULE_LABELS if r in by["counts"]]
    cells: dict = {}
    for r in by["rows"]:
        if r["kind"] == "claim" and r["status"] != "not_checkable":
            cells[(r["claim"], r["scenario"])] = cells.get((r["claim"], r["scenario"]), {}) | {r["rule"]: r}
    rows = []
    for (claim, sc), per in cells.items():
        tds = []
        for rule in rules:
            r = per.get(rule)
            tds.append(
                None
                if r is None
                else {
                    "status": r["status"],
                    "text": r["status"].replace("_", " "),
                    "ratios": r["ratios"].replace(" ", ", "),
                    # the practical band's status and margin (paper_check.by_rule; absent in older checks)
                    "practical": (r.get("practical_status") or "").replace("_", " "),
                    "margin": r.get("margin") or "",
                }
            )
        rows.append({"claim": claim, "scenario": sc, "cells": tds})
    return {
        "rules": [RULE_LABELS[r] for r in rules],
        "rows": rows,
        "counts": [
            (
                RULE_LABELS[r],
                by["counts"][r].get("reproduced", 0),
                by["counts"][r].get("not_reproduced", 0),
                by["counts"][r].get("inconclusive", 0),
            )
            for r in rules
        ],
        "effort_claims": ", ".join(EFFORT_CLAIMS),
    }


def resolution_section(path: Path, check: dict) -> dict | None:
    """The resolution of each judged ratio (and of each controller's metric)."""
    if not path.is_file():
        return None
    judged = {m["metric"] for v in check["verdicts"] if v["kind"] == "claim" for m in v["metrics"]}
    rows = [r for r in read_csv(path) if r["metric"] in judged]
    fmt = lambda x: f"{float(x):.2g}" if x not in ("", None) else "–"  # noqa: E731
    ratio = [float(r["resolution"]) for r in rows if "/" in r["controller"] and r["resolution"]]
    return {
        "rows": [
            {
                "scenario": r["scenario"],
                "controller": r["controller"],
                "gamma_from": r.get("gamma_from") or "own",
                "metric": r["metric"],
                "double": fmt(r.get("rel_substeps_double")),
                "quadruple": fmt(r.get("rel_substeps_quadruple")),
                "seed_spread": fmt(r.get("seed_spread")),
                "n_seeds": r.get("n_seeds", ""),
                "resolution": fmt(r["resolution"]),
            }
            for r in rows
        ],
        "largest": f"{max(ratio):.2g}" if ratio else None,
    }
