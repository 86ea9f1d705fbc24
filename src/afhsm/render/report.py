"""The reviewer's report: one self-contained HTML file (figures embedded).

    afhsm report render --config results/config.yaml --figures figures --results results \
        --assumptions config/assumptions.yaml --repo . --out results/report.html

Sections: verdicts of paper_check, summary table, Figures 3-22 (each with the
paper's caption and what the paper says of it), switching gains, assumptions,
errata with their numeric evidence, the executed notebooks, provenance.

This module reads the results and hands each section's data to the templates of
:mod:`afhsm.render.html` (``report.html.j2`` and the section templates it includes),
which write every tag; it builds no markup itself.
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from paper_check.check import recompute

from ..config import config_hash, resolve_config
from ..numerics import _libm
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output
from ..plumbing.rules import EFFORT_CLAIMS, GAIN_RULES
from ..plumbing.strict_yaml import load_yaml
from .catalog import figure_specs, scenario_order
from .embed import report_image as image
from .estimator_report import estimator_section
from .html import STATUS_CLASS as STATUS_CLASS_OF
from .html import render
from .series import figure_series

__all__ = ["build_report", "render_report", "report_context"]


def _value(cfg: dict, key: str):
    node = cfg
    for part in key.split("."):
        node = node[part]
    return node


def _short(v) -> str:
    s = json.dumps(v)
    return s if len(s) <= 90 else s[:87] + "..."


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
        from .multiverse_report import deciding_choice  # the multiverse study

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


def _verdicts(check: dict, results: Path | None = None) -> dict:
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
        "findings": _first_screen(check, results) if results is not None else None,
        "rows": rows,
        "consistency": consistency,
        "tie_rationale": tie.get("rationale", "") if tie else None,
        "full": full,
        "totals": totals_text(verdicts),
    }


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


def _first_screen(check: dict, results: Path) -> list[dict]:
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
        rows = _read_csv(dom)
        parts = []
        for ec in ("errors-position", "errors-heading", "errors-bound"):
            for sc in dict.fromkeys(r["scenario"] for r in rows):
                mine = [r for r in rows if r["claim"].startswith(ec + "/") and r["scenario"] == sc]
                if mine:
                    parts.append(f"{ec} / {sc} {sum(r['verdict'] == 'reproduced' for r in mine)} of {len(mine)}")
        pairs = (
            _read_csv(results / "fronts" / "all_hold_pairs.csv")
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
        from .finding import one_change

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
    from .catalog import scenario_label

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


FIG12_CAPTIONS = {
    1: (
        "Kinematic diagram of the AMR with four Mecanum wheels, drawn from RobotParams (Table 2). W1 is the "
        "platform centre of mass at body offset (-l, -l) implied by Eq (3) (|WW1| = sqrt(2) l; Table 1 calls l the "
        "W-W1 distance); the wheels sit at distance d where row i of T(w) (Eq 5) is wheel i's force along its 45 deg "
        "roller and its moment -sqrt(2) d sin(pi/4 - psi) tau_i / r, with psi = 0 as configured."
    ),
    2: (
        "Control architecture as implemented: trajectory, errors, sliding surfaces (Eqs 25, 48), fuzzy estimator "
        "and adaptive law (AFHSM only), control law Eq (44), range reduction Eq (29), nominal wheel-torque map, "
        "per-wheel saturation Eq (27), uncertain plant Eq (1)."
    ),
}


def _figures(cfg: dict, figdir: Path, runs: dict, simdir=None, verdicts=()) -> str:
    """Figures 1-2, then each scenario's figures in paper order (scenario 1 first): the HTML of
    :func:`_figure_data` (``figures.html.j2``)."""
    return render("figures.html.j2", figures=_figure_data(cfg, figdir, runs, simdir, verdicts), images=True)


def _figure_data(cfg: dict, figdir: Path, runs: dict, simdir=None, verdicts=()) -> dict:
    """Figures 1-2, then each scenario's figures in paper order (scenario 1 first).

    Each scenario figure's caption quotes what the paper says of it (the sentences of
    paper_check/claims.yaml whose place names the figure), and ends with one sentence saying whether it agrees
    with the paper's description, computed from the runs (``simdir``:
    ``{scenario}_{sm,afhsm}.npz``; :func:`afhsm.render.figures.agreement_sentence`), then
    the verdicts of the claims it bears on (``verdicts``, paper_check's).  The sentence reads
    the verdict of the figure's metric (its values and its status under the claim's tie
    rule), so that caption and verdict cannot disagree.
    """
    from .captions import agreement_sentence, paper_says, related_verdicts
    from .catalog import scenario_label

    fig12 = []
    for k, cap in FIG12_CAPTIONS.items():
        png = figdir / f"fig0{k}.png"
        if png.is_file():
            fig12.append({"id": f"fig0{k}", "image": image(png), "number": k, "caption": cap})
    scenarios = []
    for sc in scenario_order(cfg["scenarios"]):
        scfg = cfg["scenarios"][sc]
        g = {c: runs.get((sc, c), {}).get("meta", {}).get("gamma") for c in ("sm", "afhsm")}
        series = figure_series(simdir, sc)
        mine = [v for v in verdicts if v["scenario"] == sc]
        figs = []
        for number, kind, axis, stem, title in figure_specs(sc, scfg.get("first_figure")):
            png = figdir / f"{stem}.png"
            if not png.is_file():
                raise FileNotFoundError(f"figure {png} is missing")
            title = title.split(" — ", 1)[1] if number and title.startswith(f"Fig. {number} — ") else title
            says_now = None
            if series is not None:
                says_now = agreement_sentence(kind, axis, series["sm"], series["afhsm"], verdicts=mine)
            figs.append(
                {
                    "id": stem,
                    "image": image(png),
                    "number": number,
                    "label": f"Figure {number}" if number else "Addition",
                    "title": title,
                    # the paper's sentences about the figure (claims.yaml, through the verdicts)
                    "paper_says": paper_says(number, verdicts),
                    "stem": stem,
                    "agreement": says_now,
                    "verdicts": related_verdicts(kind, axis, mine),
                }
            )
        scenarios.append(
            {
                "label": scenario_label(sc).capitalize(),
                "gains": "; ".join(f"{c.upper()}: {', '.join(f'{x:.3g}' for x in v)}" for c, v in g.items() if v),
                "figures": figs,
            }
        )
    # the thumbnail index: the paper's figures in number order, then the additions by name
    numbered = [*fig12, *(f for sc in scenarios for f in sc["figures"] if f["number"])]
    index = sorted(
        ({"id": f["id"], "number": f["number"], "image": f["image"]} for f in numbered), key=lambda f: f["number"]
    )
    additions = [{"id": f["id"], "title": f["title"]} for sc in scenarios for f in sc["figures"] if not f["number"]]
    return {"fig12": fig12, "scenarios": scenarios, "index": index, "additions": additions}


def _assumptions(cfg: dict, path: Path) -> list[dict]:
    entries = load_yaml(path)
    rows = []
    for e in entries:
        try:
            val = _value(cfg, e["key"])
        except KeyError:
            continue
        rows.append(
            {
                "key": e["key"],
                "value": _short(val),
                "source": e["source"],
                "ref": e.get("ref", ""),
                "reason": e.get("reason", ""),
            }
        )
    return rows


def _flatten(obj, prefix=""):
    """Nested evidence as (dotted key, value) pairs, for a readable table."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(obj, list) and obj and all(isinstance(x, (int, float)) for x in obj):
        yield prefix, ", ".join(f"{x:.4g}" if isinstance(x, float) else str(x) for x in obj)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _flatten(v, f"{prefix}[{i}]")
    else:
        yield prefix, (f"{obj:.4g}" if isinstance(obj, float) else str(obj))


#: rows of the reference differences shown (the rest: results/reference_check.json)
REFERENCE_ROWS = 400
#: more rows than this and the list is collapsed (<details>)
REFERENCE_OPEN_ROWS = 5


def _reference_differences(doc: dict) -> dict:
    """The difference list of a reference check, as the section "Differences from reference/"
    shows it: one row per difference (file, row and field, recorded, now, relative difference),
    the count per file, and whether the list is long enough to be collapsed.  A check written
    before ``difference_table`` existed: each difference's text split at its file."""
    rows = doc.get("difference_table")
    if rows is None:
        texts = doc.get("differences", []) + doc.get("derived_differences", [])
        rows = [{"file": t.split(": ", 1)[0], "row": "", "field": "", "text": t} for t in texts]
    out = []
    for r in rows:
        where = " / ".join(x for x in (r.get("row"), r.get("field")) if x)
        text = str(r.get("text") or "")
        if not where:  # no cell: what differs, as the check says it
            where = text.split(": ", 1)[1] if text.startswith(f"{r.get('file')}: ") else text
        rel = r.get("rel")
        out.append(
            {
                "file": r.get("file") or "",
                "where": where,
                "recorded": r.get("recorded"),
                "now": r.get("now"),
                "rel": "–" if rel is None and r.get("recorded") is None else _rel_text(rel),
                "derived": bool(r.get("derived")),
            }
        )
    files: dict = {}
    for r in out:
        files[r["file"]] = files.get(r["file"], 0) + 1
    return {
        "rows": out[:REFERENCE_ROWS],
        "n_rows": len(out),
        "by_file": sorted(files.items(), key=lambda kv: (-kv[1], kv[0])),
        "collapsed": len(out) > REFERENCE_OPEN_ROWS,
    }


def _rel_text(rel) -> str:
    """A relative difference as the difference list prints it (None: the texts differ)."""
    if rel is None:
        return "text differs"
    if rel == "inf":
        return "inf (non-finite)"
    return format(float(rel), ".3g")


def _reference(results: Path) -> dict:
    """Did this rerun reproduce reference/ (results/reference_check.json)?  ``kind``: ``missing``,
    ``not_comparable`` or the check's class; the banner of the first screen, and the multiverse
    runs and points a check of class EDGE found on an edge."""
    path = results / "reference_check.json"
    if not path.is_file():
        return {"kind": "missing"}
    doc = json.loads(path.read_text())
    if not doc.get("comparable"):
        return {"kind": "not_comparable"}
    diffs = doc.get("differences", []) + doc.get("derived_differences", [])
    return {
        "kind": doc["class"],
        "n_figures": len(doc.get("figures", {})),
        "target": doc.get("reference_numba_target") or "?",
        "rtol": doc.get("rtol"),
        "n_png": sum(v == "png_differs" for v in doc.get("figures", {}).values()),
        "differences": diffs[:8],
        "n_differences": len(diffs),
        **_reference_differences(doc),
        "edge": [
            {
                "kind": e["kind"],
                "name": e.get("run") or e.get("point"),
                "status": e["status"],
                "distance": format(e["distance"], ".3g") if "distance" in e else None,
            }
            for e in doc.get("edge", [])
        ],
    }


def _resolution(path: Path, check: dict) -> dict | None:
    """The resolution of each judged ratio (and of each controller's metric)."""
    if not path.is_file():
        return None
    judged = {m["metric"] for v in check["verdicts"] if v["kind"] == "claim" for m in v["metrics"]}
    rows = [r for r in _read_csv(path) if r["metric"] in judged]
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


#: how each gain rule is named in the report, and the claims whose verdicts share one
#: mechanism (AFHSM's smaller switching gain under the fair rule): afhsm.plumbing.rules
RULE_LABELS = {name: r.label for name, r in GAIN_RULES.items()}


def _by_rule(check: dict) -> dict | None:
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


def _declared_runs(cfg: dict, results: Path, ext: str) -> list[Path]:
    """The runs the pipeline declares, ``results/sim/<scenario>_<controller>.<ext>`` for the
    configuration's scenarios and controllers: never a glob, so a stray file of an earlier
    configuration cannot enter the report (a missing one is an error naming it)."""
    paths = [results / "sim" / f"{sc}_{ctl}.{ext}" for sc in cfg["scenarios"] for ctl in cfg["controllers"]]
    for p in paths:
        if not p.is_file():
            raise FileNotFoundError(f"the run {p.as_posix()!r} of this configuration is missing")
    return paths


def _fronts(results: Path, figdir: Path, scenarios) -> dict | None:
    """The fronts: dominance per error claim and scenario, the all-claims-hold pairs, the figures."""
    d = results / "fronts"
    if not (d / "dominance.csv").is_file():
        return None
    dom = _read_csv(d / "dominance.csv")
    pairs = _read_csv(d / "all_hold_pairs.csv")
    groups: dict = {}
    for r in dom:
        key = (r["claim"].split("/")[0], r["scenario"])
        g = groups.setdefault(
            key, {"n": 0, "reproduced": 0, "not_reproduced": 0, "inconclusive": 0, "crossing": 0, "hv": []}
        )
        g["n"] += 1
        g[r["verdict"]] = g.get(r["verdict"], 0) + 1
        g["crossing"] += r["crossing"] == "True"
        if r["hypervolume_difference"]:
            g["hv"].append(float(r["hypervolume_difference"]))
    rows = [
        {
            "claim": c,
            "scenario": sc,
            "cells": [
                f"{g['reproduced']} of {g['n']}",
                g["not_reproduced"],
                g["crossing"],
                g["inconclusive"],
                f"{(min(g['hv']) if g['hv'] else float('nan')):.2f} … {(max(g['hv']) if g['hv'] else float('nan')):.2f}",
            ],
        }
        for (c, sc), g in groups.items()
    ]
    plist = "; ".join(
        f"AFHSM γ = {float(p['afhsm_gamma_scale']):.3g} × SM's fair γ with η = {float(p['afhsm_eta']):g} against SM at "
        f"{float(p['sm_gamma_scale']):.3g} ×"
        for p in pairs
    )
    figs = [
        {"image": image(p), "name": p.stem.replace("fronts_", "")}
        for p in [*(figdir / f"fronts_{sc}.png" for sc in scenarios), figdir / "fronts_matrix.png"]
        if p.is_file()
    ]
    return {"rows": rows, "n_pairs": len(pairs), "pairs": plist, "figures": figs}


def _control_rate(results: Path, figdir: Path) -> dict | None:
    """The control-rate study: a physical choice, with each controller's dt slope."""
    path = results / "tables" / "control_rate.csv"
    if not path.is_file():
        return None
    from ..study.control_rate import read_rows, slopes

    fits = slopes(read_rows(path))
    cols = ("rmse_x", "rmse_y", "rmse_theta", "maxss_pos", "tv_x")
    png = figdir / "control_rate.png"
    return {
        "columns": cols,
        "rows": [
            [sc, ctl, *("–" if fits.get((sc, ctl, m)) is None else f"{fits[(sc, ctl, m)]:.2f}" for m in cols)]
            for sc, ctl in dict.fromkeys((k[0], k[1]) for k in fits)
        ],
        "image": image(png) if png.is_file() else None,
    }


def _settling(cfg: dict, results: Path) -> dict:
    """Whether any error still grows at the end of the hold (from the runs' NPZ)."""
    import numpy as np

    from ..physics.metrics import end_trend

    hold = float(cfg["trajectory"].get("hold_s", 0.0))
    rows, growing = [], []
    for p in _declared_runs(cfg, results, "npz"):
        with np.load(p) as z:
            t, e = z["t"], z["w"] - z["w_d"]
        scen, ctl = p.stem.rsplit("_", 1)
        pos = _libm.hypot(e[:, 0], e[:, 1])
        for name, sig, scale, unit in (("position", pos, 1e3, "mm"), ("heading", np.abs(e[:, 2]), 1e3, "mrad")):
            tr = end_trend(t, sig, window_s=2.0)
            if tr["growing"]:
                growing.append(f"{scen}/{ctl} {name}")
            rows.append(
                {
                    "cells": [
                        scen,
                        ctl,
                        name,
                        f"{tr['previous_max'] * scale:.3g} {unit}",
                        f"{tr['last_max'] * scale:.3g} {unit}",
                    ],
                    "growing": bool(tr["growing"]),
                }
            )
    return {"hold": f"{hold:g}", "growing": ", ".join(growing) if growing else None, "rows": rows}


def _errata(errata: list) -> list[dict]:
    return [
        {
            "equation": e["equation"],
            "id": e["id"],
            "printed": e["printed"],
            "used": e["used"],
            "why": e["why"],
            "evidence": [(k.replace("_", " "), v) for k, v in _flatten(e["evidence"])],
        }
        for e in errata
    ]


def _read_csv(path: Path) -> list[dict]:
    import csv

    with open(path) as fh:
        return list(csv.DictReader(fh))


def _table(rows: list[dict], cols: list[str]) -> dict:
    """A table of the CSV ``rows``' columns ``cols``: numbers to four significant digits."""

    def fmt(v):
        try:
            return f"{float(v):.4g}"
        except ValueError:
            return v

    return {"head": cols, "rows": [[fmt(r[c]) for c in cols] for r in rows]}


def _robustness(cfg: dict, results: Path) -> dict:
    from ..study.robustness import BASELINE_COLUMNS

    rdir = results / "robustness"
    agg = _read_csv(rdir / "hold_fractions.csv")
    levels = sorted({float(r["u"]) for r in agg})
    keys = list(dict.fromkeys((r["claim"], r["scenario"]) for r in agg))
    cell = {(r["claim"], r["scenario"], float(r["u"])): r for r in agg}
    rows = []
    for claim, sc in keys:
        tds = []
        for u in levels:
            r = cell.get((claim, sc, u))
            if r is None:
                tds.append(None)
                continue
            f = float(r["fraction"])
            tds.append(
                {
                    "class": "good" if f >= 0.9 else "bad" if f <= 0.1 else "",
                    "fraction": f"{f:.2f}",
                    "interval": f"[{float(r['ci_low']):.2f}, {float(r['ci_high']):.2f}]",
                }
            )
        rows.append({"claim": claim, "scenario": sc, "cells": tds})
    div = {float(r["u"]): (r["draws"], r["valid_draws"], r["diverged_sm"], r["diverged_afhsm"]) for r in agg}
    rows.append(
        {"draws": [f"{d[0]} draws, {d[1]} valid; diverged SM {d[2]}, AFHSM {d[3]}" for u, d in sorted(div.items())]}
    )
    th_cols = [
        "scenario",
        "controller",
        "V0",
        "V_end",
        "frac_V_nonincreasing",
        "max_V_step_increase_over_max_V",
        "frac_condition_x",
        "frac_condition_y",
        "frac_condition_t",
        "frac_condition_all_axes",
        "frac_faced_x",
        "frac_faced_y",
        "frac_faced_t",
    ]
    sat_cols = [
        "scenario",
        "tau_wheel_max",
        "variant",
        "status",
        "t_stop",
        "rmse_pos",
        "rmse_theta",
        "sat_frac",
        "max_abs_Lambda",
    ]
    rb = cfg["robustness"]
    return {
        "u_percent": f"{100 * cfg['uncertainty']:.0f}",
        "draws_per_level": rb["draws_per_level"],
        "seed": rb["seed"],
        "levels": [f"u = {100 * u:.0f} %" for u in levels],
        "rows": rows,
        "theory": _table(_read_csv(rdir / "theory.csv"), th_cols),
        "baselines": _table(_read_csv(rdir / "baselines.csv"), ["scenario", "controller", "status", *BASELINE_COLUMNS]),
        "saturation": _table(_read_csv(rdir / "saturation.csv"), sat_cols),
        "images": {
            name: image(rdir / f"{name}.png")
            for name in ("hold_fractions", "distributions", "gainmap", "gainmap_claims", "saturation", "theory")
        },
    }


def _git(repo: Path, *args) -> str:
    try:
        return subprocess.run(
            ["git", "-C", str(repo), *args], capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _provenance(cfg: dict, repo: Path, results: Path | None = None) -> dict:
    commit = _git(repo, "rev-parse", "HEAD")
    dirty = _git(repo, "status", "--porcelain", "--untracked-files=no")
    prov = {}
    if results is not None and (results / "provenance.json").is_file():
        prov = json.loads((results / "provenance.json").read_text())
    pkgs = prov.get("packages", {})
    rows = [
        ("git commit", commit + (" (uncommitted changes)" if dirty and dirty != "unknown" else "")),
        ("config hash (sha256, canonical JSON)", config_hash(cfg)),
        ("python", platform.python_version()),
        ("platform", platform.platform()),
    ]
    if prov:
        rows += [
            ("CPU", f"{prov['cpu']['model']} ({prov['cpu']['count']} logical CPUs)"),
            ("numba target", ", ".join(f"{k} {v}" for k, v in prov["numba_target"].items() if v)),
        ]
    for name in ("afhsm", "numpy", "scipy", "numba", "matplotlib", "control", "snakemake", "jupytext", "salib"):
        if name in pkgs:
            rows.append((name, pkgs[name]))
        else:
            try:
                rows.append((name, metadata.version(name)))
            except metadata.PackageNotFoundError:
                pass
    return {
        "rows": rows,
        "n_packages": len(pkgs),
        "packages": ", ".join(f"{k} {v}" for k, v in pkgs.items()) if pkgs else None,
    }


#: nbconvert's page loads require.js and MathJax from a CDN; the report is offline and
#: self-contained, so those script tags are dropped (the notebooks' text and figures stay)
_SCRIPT = re.compile(r"<script\b[^>]*>.*?</script>", re.I | re.S)


def _offline(page: str) -> str:
    """A notebook page without the scripts that fetch anything from the network."""
    return _SCRIPT.sub(lambda m: "" if re.search(r"https?://", m.group(0)) else m.group(0), page)


def _notebooks(notebooks) -> list[dict]:
    """The executed notebook pages (each embedded whole as an iframe's ``srcdoc``)."""
    return [{"name": nb.stem, "page": _offline(nb.read_text())} for nb in map(Path, notebooks)]


def _multiverse(results: Path) -> dict:
    """Section of the multiverse, from afhsm.render.multiverse_report."""
    from .multiverse_report import multiverse_section

    return multiverse_section(results / "multiverse")


#: the sticky contents bar: (anchor, title)
NAV = (
    ("top", "Top"),
    ("verdicts", "Verdicts"),
    ("by-rule", "Gain rules"),
    ("fronts", "Fronts"),
    ("summary", "Summary"),
    ("equal-gain", "Equal gain"),
    ("figures", "Figures 1-22"),
    ("robustness", "Robustness"),
    ("multiverse", "Multiverse"),
    ("estimator", "Estimator"),
    ("assumptions", "Assumptions"),
    ("errata", "Errata"),
    ("notebooks", "Notebooks"),
    ("provenance", "Provenance"),
)


def _finding(check: dict, results: Path) -> dict:
    """The first screen's plain sentence and its numbers (afhsm.render.finding, README's source
    too), from ``tables/verdicts_by_rule.csv`` or, without it, the same rows of the verdicts."""
    from .finding import baselines_sentence, finding_numbers, finding_sentence, one_change, read_rows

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


def report_context(cfg: dict, figdir, results, assumptions, repo, notebooks=(), out_dir=None) -> dict:
    """The data of every section of the report, from the declared results (``notebooks``: the
    executed notebook pages): what ``report.html.j2`` renders.  ``out_dir``: the page's folder,
    which its links to the full-size figures are relative to (default ``results``)."""
    from .tables import equal_gain_table, maxima_table, read_summary

    figdir, results, repo = Path(figdir), Path(results), Path(repo)
    # printed from a recomputation, never from the stored fields (paper_check.check.recompute)
    check = recompute(results / "paper_check.json")
    errata = json.loads((results / "tables" / "errata.json").read_text())
    runs = {}
    for p in _declared_runs(cfg, results, "json"):
        d = json.loads(p.read_text())
        runs[(d["scenario"], d["controller"])] = d
    return {
        "cfg": cfg,
        "nav": NAV,
        "out_dir": Path(out_dir) if out_dir is not None else results,
        "finding": _finding(check, results),
        "overview": overview(check, scenario_order(cfg["scenarios"])),
        "reference": _reference(results),
        "verdicts": _verdicts(check, results),
        "by_rule": _by_rule(check),
        "resolution": _resolution(results / "tables" / "resolution.csv", check),
        "fronts": _fronts(results, figdir, cfg["scenarios"]),
        "control_rate": _control_rate(results, figdir),
        "settling": _settling(cfg, results),
        # the summary table from the CSV paper_check verified (recompute)
        "summary": read_summary(results / "tables" / "summary.csv"),
        "maxima": maxima_table(results / "tables" / "summary.csv", float(cfg["metrics"]["settle_s"])),
        "equal_gain": equal_gain_table(results / "tables" / "equal_gain.csv"),
        "figures": _figure_data(cfg, figdir, runs, results / "sim", check["verdicts"]),
        "robustness": _robustness(cfg, results),
        "mv": _multiverse(results),
        "est": estimator_section(cfg, results),
        "assumptions": _assumptions(cfg, Path(assumptions)),
        "errata": _errata(errata),
        "notebooks": _notebooks(notebooks),
        "provenance": _provenance(cfg, repo, results),
    }


def render_report(context: dict, images: bool = True) -> str:
    """The report page of :func:`report_context`; ``images=False``: every embedded figure
    replaced by its name and the notebooks by a pointer, what Snakemake's report attaches
    (it embeds the figures already: each figure once)."""
    return render("report.html.j2", **context, images=images)


def build_report(cfg: dict, figdir, results, assumptions, repo, notebooks=(), images: bool = True) -> str:
    """The HTML report from the declared results (``notebooks``: the executed notebook pages)."""
    return render_report(report_context(cfg, figdir, results, assumptions, repo, notebooks), images=images)


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm report render``."""
    ap = argparse.ArgumentParser(
        prog="afhsm report render",
        description="Reads every result of the pipeline (figures, tables, verdicts, notebooks, provenance); writes the self-contained HTML report.",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    ap.add_argument("--figures", default="figures")
    ap.add_argument("--results", default="results")
    ap.add_argument("--assumptions", required=True)
    ap.add_argument("--repo", default=".")
    ap.add_argument("--notebooks", nargs="*", default=[], help="executed notebook pages (HTML) to embed")
    output(ap, "--out", required=True, help="the HTML report (results/report.html)")
    output(ap, "--out-text", help="also the report without its images (what Snakemake's report attaches)")
    return ap


@command("afhsm report render")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    for out in (args.out, args.out_text):  # before the report is built, not after it
        if out:
            check_output(out)
    context = report_context(
        resolve_config(args.config),
        args.figures,
        args.results,
        args.assumptions,
        args.repo,
        args.notebooks,
        out_dir=Path(args.out).parent,
    )
    out = atomic_write_text(args.out, render_report(context))
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")
    if args.out_text:
        lean = atomic_write_text(args.out_text, render_report(context, images=False))
        print(f"wrote {lean} ({lean.stat().st_size / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
