"""The first screen of the report: the finding in one sentence, the verdicts summarised per
finding and scenario (:func:`overview`), what holds at the printed setting and somewhere in the
declared space (:func:`first_screen`), and the deliberate changes of the claims."""

from __future__ import annotations

import json
import re
from pathlib import Path

from ..plumbing.rules import EFFORT_CLAIMS, GAIN_RULES
from ..render.html import STATUS_CLASS as STATUS_CLASS_OF
from ..render.inputs import read_csv

#: how each gain rule is named in the report, and the claims whose verdicts share one
#: mechanism (AFHSM's smaller switching gain under the fair rule): afhsm.plumbing.rules
RULE_LABELS = {name: r.label for name, r in GAIN_RULES.items()}


def claims_changes_text(check: dict) -> str | None:
    """One line for the first screen when the claims were changed deliberately since the paper's
    record (the change log of paper_check/claims.lock.json the verdicts carry), else None."""
    lock = check.get("claims_lock") or {}
    changes = lock.get("changes") or []
    if not changes:
        return None
    parts = []
    for c in changes:
        fields = ", ".join(f"{cid}: " + ", ".join(names) for cid, names in c["fields"].items())
        parts.append(f"“{c['reason']}” ({fields})")
    listed = "; ".join(parts)
    return (
        f"The claims judged here differ from the paper's original record: {len(changes)} deliberate "
        f"change(s) recorded in {lock.get('path', 'the claims lock')}: {listed}."
    )


def first_screen(check: dict, results: Path) -> list[dict]:
    """What holds at the printed setting and somewhere in the declared space, per gain rule and on
    the fronts: one ``{"head", "text"}`` item each (``"fronts_link"``: ends with a link to the fronts)."""
    items = []
    claims = [v for v in check["verdicts"] if v["kind"] == "claim" and v["status"] != "not_checkable"]
    eff = [v for v in claims if v["claim"] in EFFORT_CLAIMS]
    err = [v for v in claims if v["claim"] not in EFFORT_CLAIMS]

    def n(vs, st="reproduced"):
        return sum(v["status"] == st for v in vs)

    items.append(
        {
            "head": "At the printed setting, fair gain rule:",
            "text": f"{n(claims)} of {len(claims)} comparative rows reproduced. "
            f"{n(eff)} of the {len(eff)} effort rows ({', '.join(EFFORT_CLAIMS)} × scenario) are one finding, not "
            f"{len(eff)}: they share one mechanism, AFHSM's switching gain being about half of SM's. "
            f"Error rows reproduced: {n(err)} of {len(err)} ("
            + ", ".join(f"{v['claim']} / {v['scenario']}" for v in err if v["status"] == "reproduced")
            + ").",
        }
    )
    by = check.get("by_rule") or {}
    if by.get("counts"):
        items.append(
            {
                "head": "Per gain rule",
                "text": "(the paper gives none; reported side by side, never pooled): "
                + "; ".join(
                    f"{RULE_LABELS.get(r, r)} {c.get('reproduced', 0)} of {len(claims)}"
                    for r, c in by["counts"].items()
                )
                + ".",
            }
        )
        eq = [
            r
            for r in by.get("rows", [])
            if r["rule"] == "equal_sm" and r["kind"] == "claim" and r["status"] != "not_checkable"
        ]
        if eq:
            e_err = [r for r in eq if r["claim"] not in EFFORT_CLAIMS]
            e_eff = [r for r in eq if r["claim"] in EFFORT_CLAIMS]
            items[-1]["text"] += (
                f" At equal γ (SM's) {sum(r['status'] == 'reproduced' for r in e_err)} of {len(e_err)} error rows hold "
                f"and {sum(r['status'] == 'reproduced' for r in e_eff)} of {len(e_eff)} effort rows: the ratio of the "
                "two switching gains is the choice that trades the error claims against the effort claims."
            )
    dom = results / "fronts" / "dominance.csv"
    if dom.is_file():
        rows = read_csv(dom)
        parts = []
        for ec in ("errors-position", "errors-heading", "errors-bound"):
            for sc in dict.fromkeys(r["scenario"] for r in rows):
                mine = [r for r in rows if r["claim"].startswith(ec + "/") and r["scenario"] == sc]
                if mine:
                    parts.append(f"{ec} / {sc} {sum(r['verdict'] == 'reproduced' for r in mine)} of {len(mine)}")
        pairs = (
            read_csv(results / "fronts" / "all_hold_pairs.csv")
            if (results / "fronts" / "all_hold_pairs.csv").is_file()
            else []
        )
        items.append(
            {
                "head": "Error against effort, no gain rule",
                "text": "(each controller over its own tuning): AFHSM's front is lower "
                "at every effort in " + "; ".join(parts) + " (error metric × effort metric pairs); "
                f"{len(pairs)} (AFHSM, SM) setting pairs make every comparative claim hold at once",
                "fronts_link": True,
            }
        )
    jp = results / "multiverse" / "joint.json"
    if jp.is_file():
        joint = json.loads(jp.read_text())
        from ..study.multiverse.finding import one_change

        oc = one_change(results)  # the shipped variant's one source (multiverse/one_change.json)
        where = f" {oc['variant_short']}" if oc else ""
        items.append(
            {
                "head": "Somewhere in the declared space",
                "text": "(multiverse, fair rule): every comparative claim holds at once at "
                f"{joint['fraction_all_hold'] * 100:.1f} % of the {joint['n_points']} design points "
                f"[{joint['interval'][0] * 100:.1f}, {joint['interval'][1] * 100:.1f}] ({joint.get('interval_method', '')})."
                + where
                + _other_rules_in_design(joint),
            }
        )
    return items


#: the claims one finding groups when paper_check's verdicts carry no ``findings``: the effort
#: claims share one mechanism (AFHSM's smaller switching gain under the fair rule)
EFFORT_FINDING = "AFHSM needs less effort"


def _finding_groups(check: dict) -> list[tuple[str, list[str]]]:
    """(title, claim ids) of each finding, in the verdicts' order: paper_check's ``findings`` when
    the verdicts carry them (each with ``title``/``name``/``id`` and its ``claims``), else one
    finding per error claim and one for every effort claim together."""
    claims = list(dict.fromkeys(v["claim"] for v in check["verdicts"] if v["kind"] == "claim"))
    titles = {v["claim"]: v["title"] for v in check["verdicts"]}
    groups: dict[str, list[str]] = {}
    for f in check.get("findings") or ():
        if not isinstance(f, dict):
            continue
        ids = f.get("claims") or f.get("members") or f.get("rows") or ()
        ids = [x if isinstance(x, str) else x.get("claim") for x in ids]
        title = _short_title(str(f.get("title") or f.get("sentence") or f.get("name") or f.get("id") or ""))
        title = title or ", ".join(map(str, ids))
        for c in ids:
            if c in claims and c not in groups.setdefault(title, []):
                groups[title].append(c)
    grouped = {c for ids in groups.values() for c in ids}
    for c in claims:
        if c in grouped:
            continue
        if not groups.get(EFFORT_FINDING) and c in EFFORT_CLAIMS and not check.get("findings"):
            groups[EFFORT_FINDING] = [e for e in claims if e in EFFORT_CLAIMS]
            grouped |= set(groups[EFFORT_FINDING])
        else:
            groups[titles[c]] = [c]
    return [(t, ids) for t, ids in groups.items() if ids]


def _short_title(sentence: str) -> str:
    """A finding's sentence up to its first parenthesis, semicolon or colon, without the full stop."""
    return re.split(r" \(|; |: ", sentence, maxsplit=1)[0].strip().rstrip(".")


def _number(m):
    return m if isinstance(m, (int, float)) and not isinstance(m, bool) else None


def _margin_text(v: dict) -> str:
    """A verdict's margin as the summary shows it: paper_check's ``margin`` (its least favourable
    metric's AFHSM/SM ratio) when the verdict has one, else the range of its AFHSM/SM ratios."""
    m = _number(v.get("margin"))
    if m is not None:
        return f"margin {m:.3g}" + (f" ({v['margin_metric']})" if v.get("margin_metric") else "")
    return _ratio_range([x["ratio"] for x in v["metrics"] if x.get("ratio") is not None])


def _ratio_range(ratios) -> str:
    if not ratios:
        return ""
    lo, hi = f"{min(ratios):.3g}", f"{max(ratios):.3g}"
    return lo if lo == hi else f"{lo}–{hi}"


def _group_cell(vs: list[dict]) -> dict | None:
    """The summary's cell of one finding on one scenario: one status (the members' own when they
    agree, else ``k of n`` reproduced) and the margin or the range of the AFHSM/SM ratios."""
    vs = [v for v in vs if v["status"] != "not_checkable"]
    if not vs:
        return None
    status = [v["status"] for v in vs]
    # paper_check's practical-equivalence reading, where it differs from the status
    practical = [v["practical_status"] for v in vs if v.get("practical_status") not in (None, v["status"])]
    if len(vs) == 1:
        text, margin = vs[0]["label"], _margin_text(vs[0])
    else:
        k = status.count("reproduced")
        text = ("REPRODUCED" if k == len(vs) else "NOT REPRODUCED" if k == 0 else "MIXED") + f", {k} of {len(vs)}"
        margins = [_number(v.get("margin")) for v in vs]
        if all(m is not None for m in margins):
            margin = "margins " + _ratio_range(margins)
        else:
            margin = _ratio_range([x["ratio"] for v in vs for x in v["metrics"] if x.get("ratio") is not None])
    if practical:
        text += "; practically " + ", ".join(
            f"{n} {p.replace('_', ' ')}" if len(vs) > 1 else p.replace("_", " ")
            for p, n in ((p, practical.count(p)) for p in dict.fromkeys(practical))
        )
    return {
        "class": STATUS_CLASS_OF.get(status[0], "muted") if len(set(status)) == 1 else "mixed",
        "text": text,
        "margin": margin,
    }


def _rule_cell(rows: list[dict]) -> dict | None:
    """The summary's cell of one finding on one scenario under another gain rule (verdicts_by_rule rows)."""
    rows = [r for r in rows if r["status"] != "not_checkable"]
    if not rows:
        return None
    k = sum(r["status"] == "reproduced" for r in rows)
    one = {r["status"] for r in rows}
    text = rows[0]["status"].replace("_", " ").upper() if len(one) == 1 else "MIXED"
    if len(rows) > 1:
        text += f", {k} of {len(rows)}"
    ratios = [float(x) for r in rows for x in str(r.get("ratios") or "").split() if x not in ("", "nan")]
    return {
        "class": STATUS_CLASS_OF.get(next(iter(one)), "muted") if len(one) == 1 else "mixed",
        "text": text,
        "margin": _ratio_range(ratios),
    }


def overview(check: dict, scenarios) -> dict:
    """The first screen's verdict summary: per finding (claims grouped; paper_check's ``findings``
    when present) its status and margin per scenario under the fair rule, and at SM's switching gain
    (``equal_sm`` of ``by_rule``); the claims no run can check, named apart."""
    from ..study.paper.catalog import scenario_label

    claims = [v for v in check["verdicts"] if v["kind"] == "claim"]
    scs = [s for s in scenarios if any(v["scenario"] == s for v in claims)]
    scs += [s for s in dict.fromkeys(v["scenario"] for v in claims) if s not in scs]
    eq = [r for r in (check.get("by_rule") or {}).get("rows", ()) if r["rule"] == "equal_sm" and r["kind"] == "claim"]
    rows, unchecked = [], []
    for title, ids in _finding_groups(check):
        mine = [v for v in claims if v["claim"] in ids]
        if all(v["status"] == "not_checkable" for v in mine):
            unchecked.append(", ".join(ids))
            continue
        rows.append(
            {
                "title": title,
                "claims": ", ".join(ids),
                "cells": [_group_cell([v for v in mine if v["scenario"] == s]) for s in scs],
                "equal": [_rule_cell([r for r in eq if r["claim"] in ids and r["scenario"] == s]) for s in scs]
                if eq
                else None,
            }
        )
    head = ["finding (AFHSM against SM)", *(scenario_label(s) for s in scs)]
    return {
        "head": head + ([f"at SM's γ: {s}" for s in scs] if eq else []),
        "rows": rows,
        "equal": bool(eq),
        "margins": any(_number(v.get("margin")) is not None for v in claims),
        "unchecked": unchecked,
    }


def _other_rules_in_design(joint: dict) -> str:
    """The all-claims-hold count of each other gain rule over the design, or where it is judged."""
    by = joint.get("by_gain_rule") or {}
    over = [(r, v["design"]) for r, v in by.items() if r != "fair" and v.get("design")]
    if not over:
        return " The other gain rules are judged at the printed setting only here (config/variants/multiverse_rules.yaml judges them over the design)."
    return (
        " Under the other gain rules over the same design: "
        + "; ".join(
            f"{RULE_LABELS.get(r, r)} {d['n_all_hold']} of {d['n_defined']}"
            + (f" ({d['n_undefined']} points undefined)" if d["n_undefined"] else "")
            for r, d in over
        )
        + "."
    )


def finding_section(check: dict, results: Path) -> dict:
    """The first screen's plain sentence and its numbers (afhsm.study.multiverse.finding, README's source
    too), from ``tables/verdicts_by_rule.csv`` or, without it, the same rows of the verdicts."""
    from ..study.multiverse.finding import baselines_sentence, finding_numbers, finding_sentence, one_change, read_rows

    if (results / "tables" / "verdicts_by_rule.csv").is_file():
        rows = read_rows(results)
    else:
        by = (check.get("by_rule") or {}).get("rows")
        rows = by or [dict(v, rule="fair") for v in check["verdicts"]]
    return {
        "sentence": finding_sentence(rows),
        "numbers": finding_numbers(rows),
        "one_change": one_change(results),
        "baselines": baselines_sentence(results),
    }
