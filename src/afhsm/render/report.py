"""The reviewer's report: one self-contained HTML file (figures embedded).

    python -m afhsm.render.report --config results/config.yaml --figures figures --results results \
        --assumptions config/assumptions.yaml --repo . --out results/report.html

Sections: verdicts of paper_check, summary table, Figures 3-22 (each with the
paper's caption and what the paper says of it), switching gains, assumptions,
errata with their numeric evidence, the executed notebooks, provenance.
"""

from __future__ import annotations

import argparse
import html
import json
import platform
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import yaml

from paper_check.cli import recompute

from .. import _libm
from .._cli import command
from .._io import atomic_write_text
from ..config import config_hash, load_config
from ..rules import EFFORT_CLAIMS, GAIN_RULES
from .catalog import figure_specs, scenario_order
from .estimator_report import estimator_section_html
from .series import figure_series
from .style import embed_png

__all__ = ["build_report", "without_images"]

#: what the paper says of each kind of figure (Sec 4.3.1 / 4.3.2), by scenario index
PAPER_SAYS = {
    "xy": (
        'Figs 3-6 / 13-16: "while both controllers enable the AMR to follow the desired path, the AFHSM '
        "controller significantly outperforms the SM controller in terms of robustness, accuracy, and "
        'energy efficiency"; "the SM-controlled AMR frequently overshoots or oscillates during trajectory '
        'correction, especially in segments with a sharp curvature".'
    ),
    "pose": (
        'Figs 4-6 / 14-16: "the AFHSM controller significantly outperforms the SM controller in terms of '
        'robustness, accuracy, and energy efficiency".'
    ),
    "error": (
        'Figs 7-9 / 17-19: "the SM controller exhibited substantial deviations from the desired path, '
        "particularly around turning points ... the AFHSM controller maintains tracking errors within a "
        'narrow bound and ensures stable heading regulation".'
    ),
    "tau": (
        'Figs 10-12 / 20-22: "the AFHSM controller consistently requires lower control torque magnitudes '
        'compared to the SM method"; "The AFHSM controller produces smoother and more energy-efficient '
        'torque profiles".'
    ),
}

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1180px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.7em}h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:1em 0;font-size:.88em}th,td{border:1px solid #ccc;padding:.3em .5em;
vertical-align:top}th{background:#f3f3f3}.summary td{text-align:right}
figure{margin:1.5em 0;border:1px solid #e3e3e3;padding:.6em;border-radius:4px}
figure img{max-width:100%}figcaption{font-size:.9em;color:#333}
.quote{color:#555;font-style:italic}.bad{background:#fde2e1}.good{background:#e3f5e1}
.tie{background:#fff4ce}.muted{background:#f0f0f0}.mixed{background:#fff4ce}
table{max-width:100%}td,th{overflow-wrap:break-word}
table.summary{font-size:.8em}.headline td:nth-child(2),.headline td:nth-child(3){white-space:nowrap}.headline td:nth-child(4){min-width:22em}.kv th{text-align:left;font-weight:normal}
.banner{padding:.8em 1em;border-radius:4px;margin:1em 0;font-weight:600}
nav a{margin-right:1em}code{background:#f5f5f5;padding:0 .2em}
iframe{width:100%;height:900px;border:1px solid #ccc}
.scroll{overflow-x:auto}img{max-width:100%}.byrule td{white-space:nowrap}
details{margin:.6em 0}pre{white-space:pre-wrap;font-size:.85em;background:#fafafa;padding:.5em}
.says{display:block;margin-top:.3em;font-size:.85em;color:#444}.says q{font-style:italic}
@media (max-width:1100px){body{padding:0 .5em}table{font-size:.8em}table.summary{font-size:.7em}
th,td{padding:.25em .3em}th{overflow-wrap:anywhere}.headline td:nth-child(4){min-width:0}
.headline td:nth-child(2),.headline td:nth-child(3),.byrule td{white-space:normal}}
@media (max-width:900px){table:not(.summary) td{overflow-wrap:anywhere}}
"""


def _esc(x) -> str:
    return html.escape(str(x))


def _img(path: Path) -> str:
    return embed_png(path)


def _value(cfg: dict, key: str):
    node = cfg
    for part in key.split("."):
        node = node[part]
    return node


def _short(v) -> str:
    s = json.dumps(v)
    return s if len(s) <= 90 else s[:87] + "..."


def _fmt_metric(m: dict) -> str:
    vals = m.get("values", {})
    parts = [f"{c.upper()} {vals[c]:.4g}" for c in ("sm", "afhsm") if c in vals]
    thr = [c for c in m.get("checks", []) if not isinstance(c.get("rhs"), str)]
    if thr:
        parts.append(f"limit {thr[0]['rhs_value']:.4g}")
    elif m.get("ratio") is not None:
        parts.append(f"ratio {m['ratio']:.3g}")
    mark = "✓" if m.get("holds") else "✗"
    return f"{mark} <code>{_esc(m['metric'])}</code>: {_esc(', '.join(parts))}"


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
_STATUS_CLASS = {
    "reproduced": "good",
    "not_reproduced": "bad",
    "inconclusive": "tie",
    "not_checkable": "muted",
    "consistent": "muted",
    "inconsistent": "bad",
    "not_exercised": "muted",
    "undefined": "muted",  # a gain rule without a fixed point at this setting
}


def _with_unit(metric: str, value: float) -> str:
    scale, unit = METRIC_UNITS.get(metric, (1, ""))
    return f"{value * scale:.3g} {unit}".strip()


def _evidence_cell(v: dict) -> str:
    """One line per metric: SM value, AFHSM value (with units), ratio and the tie limit."""
    out = []
    for m in v["metrics"]:
        vals = m["values"]
        line = (
            f"<code>{_esc(m['metric'])}</code> SM {_esc(_with_unit(m['metric'], vals['sm']))}, "
            f"AFHSM {_esc(_with_unit(m['metric'], vals['afhsm']))}"
        )
        if "threshold" in m:
            line += f" (limit {_esc(_with_unit(m['metric'], m['threshold']))})"
        elif m.get("ratio") is not None:
            line += f"; ratio <b>{m['ratio']:.3g}</b>"
            if m.get("tie_limit") is not None:
                line += f" (tie if |ratio − 1| ≤ {m['tie_limit']:.2g})"
        out.append(line)
    return "<br>".join(out)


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


def _verdicts(check: dict, results: Path | None = None) -> str:
    """The first screen: the comparative claims (verdict, evidence with units, attribution,
    deciding assumption), then the consistency checks apart, then the full table."""
    from paper_check import render_html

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
    findings = _first_screen(check, results) if results is not None else ""
    cls = "bad" if differ else ("good" if n.get("reproduced") == len(judged) else "mixed")
    rows = []
    for v in claims:
        status = v["status"]
        label = v["label"] + ("" if v["ok"] else " (differs from claims.yaml!)")
        eq = v.get("equal_gain") or {}
        eq_txt = "<br>".join(f"γ of {src.upper()}: {_esc(o['status'].replace('_', ' '))}" for src, o in eq.items())
        attribution = f"{eq_txt}<br><i>{_esc(v.get('cause', ''))}</i>" if eq else "–"
        deciding = _esc(_deciding(v, results)) if status != "not_checkable" else "–"
        evidence = _evidence_cell(v) if v["metrics"] else _esc(v.get("reason") or "")
        # the paper's own words beside its verdict, open (claims.yaml, with where they are printed)
        says = "".join(
            f'<span class="says">the paper: <q>{_esc(q["quote"])}</q> ({_esc(q["where"])})</span>'
            for q in v.get("paper") or ()
        )
        rows.append(
            f"<tr><td><b>{_esc(v['claim'])}</b><br><small>{_esc(v['title'])}</small>{says}</td>"
            f"<td>{_esc(v['scenario'])}</td>"
            f'<td class="{_STATUS_CLASS[status]}"><b>{_esc(label)}</b></td>'
            f"<td>{evidence}</td><td><small>{attribution}</small></td>"
            f"<td><small>{deciding}</small></td></tr>"
        )
    table = (
        '<table class="headline"><thead><tr><th>claim (AFHSM vs SM)</th><th>scenario</th>'
        "<th>verdict (fair gain rule)</th><th>evidence (this run)</th>"
        "<th>verdict at equal γ, and cause</th><th>deciding assumption</th></tr>"
        f"</thead><tbody>{''.join(rows)}</tbody></table>"
    )
    crow = []
    for v in cons:
        crow.append(
            f"<tr><td><b>{_esc(v['claim'])}</b><br><small>{_esc(v['title'])}</small></td>"
            f"<td>{_esc(v['scenario'])}</td><td>{_esc(v['data'])}</td>"
            f'<td class="{_STATUS_CLASS[v["status"]]}">{_esc(v["label"])}'
            f"{'' if v['ok'] else ' (differs from claims.yaml!)'}</td>"
            f"<td>{_evidence_cell(v)}</td></tr>"
        )
    ctable = (
        "<h3>Consistency checks (limits, not claims)</h3><p>Each tests a limit the runs must "
        "respect. It can only show that nothing broke, so it never counts as a reproduced claim; "
        "NOT EXERCISED means the checked path was never active in those runs (e.g. no wheel torque "
        "reached the limit).</p><table><thead><tr><th>check</th><th>scenario</th><th>runs</th>"
        f"<th>status</th><th>evidence</th></tr></thead><tbody>{''.join(crow)}</tbody></table>"
    )
    tie = check.get("tie_rule") or {}
    tie_txt = f"<p><b>Ties.</b> {_esc(tie.get('rationale', ''))} (results/tables/resolution.csv)</p>" if tie else ""
    full = (
        f"<details><summary>Full paper_check table: the paper's sentences, interpretation, recorded reasons "
        f"and evidence</summary>{render_html(verdicts)}</details>"
    )
    return f'<div class="banner {cls}">{_esc(msg)}</div>{findings}{table}{tie_txt}{ctable}{full}'


def _first_screen(check: dict, results: Path) -> str:
    """What holds at the printed setting and somewhere in the declared space, per gain rule and on the fronts."""
    items = []
    claims = [v for v in check["verdicts"] if v["kind"] == "claim" and v["status"] != "not_checkable"]
    eff = [v for v in claims if v["claim"] in EFFORT_CLAIMS]
    err = [v for v in claims if v["claim"] not in EFFORT_CLAIMS]

    def n(vs, st="reproduced"):
        return sum(v["status"] == st for v in vs)

    items.append(
        f"<b>At the printed setting, fair gain rule:</b> {n(claims)} of {len(claims)} comparative rows reproduced. "
        f"{n(eff)} of the {len(eff)} effort rows ({', '.join(EFFORT_CLAIMS)} × scenario) are one finding, not "
        f"{len(eff)}: they share one mechanism, AFHSM's switching gain being about half of SM's. "
        f"Error rows reproduced: {n(err)} of {len(err)} ("
        + ", ".join(f"{v['claim']} / {v['scenario']}" for v in err if v["status"] == "reproduced")
        + ")."
    )
    by = check.get("by_rule") or {}
    if by.get("counts"):
        items.append(
            "<b>Per gain rule</b> (the paper gives none; reported side by side, never pooled): "
            + "; ".join(
                f"{_esc(RULE_LABELS.get(r, r))} {c.get('reproduced', 0)} of {len(claims)}"
                for r, c in by["counts"].items()
            )
            + "."
        )
        eq = [
            r
            for r in by.get("rows", [])
            if r["rule"] == "equal_sm" and r["kind"] == "claim" and r["status"] != "not_checkable"
        ]
        if eq:
            e_err = [r for r in eq if r["claim"] not in EFFORT_CLAIMS]
            e_eff = [r for r in eq if r["claim"] in EFFORT_CLAIMS]
            items[-1] += (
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
            "<b>Error against effort, no gain rule</b> (each controller over its own tuning): AFHSM's front is lower "
            "at every effort in " + "; ".join(parts) + " (error metric × effort metric pairs); "
            f"{len(pairs)} (AFHSM, SM) setting pairs make every comparative claim hold at once "
            '(<a href="#fronts">fronts</a>).'
        )
    jp = results / "multiverse" / "joint.json"
    if jp.is_file():
        joint = json.loads(jp.read_text())
        cen = joint.get("central")
        where = ""
        if cen:
            where = (
                " The most central all-hold point changes "
                + "; ".join(f"{_esc(k)}: {_esc(v)}" for k, v in cen.get("from_printed", {}).items())
                + " (config/variants/all_claims_hold.yaml)."
            )
        items.append(
            f"<b>Somewhere in the declared space</b> (multiverse, fair rule): every comparative claim holds at once at "
            f"{joint['fraction_all_hold'] * 100:.1f} % of the {joint['n_points']} design points "
            f"[{joint['interval'][0] * 100:.1f}, {joint['interval'][1] * 100:.1f}] ({_esc(joint.get('interval_method', ''))})."
            + where
            + _other_rules_in_design(joint)
        )
    return '<ul class="findings">' + "".join(f"<li>{i}</li>" for i in items) + "</ul>"


def _other_rules_in_design(joint: dict) -> str:
    """The all-claims-hold count of each other gain rule over the design, or where it is judged."""
    by = joint.get("by_gain_rule") or {}
    over = [(r, v["design"]) for r, v in by.items() if r != "fair" and v.get("design")]
    if not over:
        return " The other gain rules are judged at the printed setting only here (config/variants/multiverse_rules.yaml judges them over the design)."
    return (
        " Under the other gain rules over the same design: "
        + "; ".join(
            f"{_esc(RULE_LABELS.get(r, r))} {d['n_all_hold']} of {d['n_defined']}"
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
    """Figures 1-2, then each scenario's figures in paper order (scenario 1 first).

    Each scenario figure's caption ends with one sentence saying whether it agrees
    with the paper's description, computed from the runs (``simdir``:
    ``{scenario}_{sm,afhsm}.npz``; :func:`afhsm.render.figures.agreement_sentence`), then
    the verdicts of the claims it bears on (``verdicts``, paper_check's).  The sentence reads
    the verdict of the figure's metric (its values and its status under the claim's tie
    rule), so that caption and verdict cannot disagree.
    """
    from .captions import agreement_sentence, related_verdicts
    from .catalog import scenario_label

    parts = ["<h3>Figures 1 and 2 (model and architecture)</h3>"]
    for k, cap in FIG12_CAPTIONS.items():
        png = figdir / f"fig0{k}.png"
        if png.is_file():
            parts.append(
                f'<figure id="fig0{k}">{_img(png)}<figcaption><b>Figure {k}.</b> {_esc(cap)}</figcaption></figure>'
            )
    for sc in scenario_order(cfg["scenarios"]):
        scfg = cfg["scenarios"][sc]
        parts.append(f"<h3>{_esc(scenario_label(sc)).capitalize()}</h3>")
        g = {c: runs.get((sc, c), {}).get("meta", {}).get("gamma") for c in ("sm", "afhsm")}
        parts.append(
            "<p>Switching gains γ (x, y, θ) from each controller's stability condition: "
            + "; ".join(f"{c.upper()}: {_esc(', '.join(f'{x:.3g}' for x in v))}" for c, v in g.items() if v)
            + " (m/s², m/s², rad/s²).</p>"
        )
        series = figure_series(simdir, sc)
        mine = [v for v in verdicts if v["scenario"] == sc]
        for number, kind, axis, stem, title in figure_specs(sc, scfg.get("first_figure")):
            png = figdir / f"{stem}.png"
            if not png.is_file():
                raise FileNotFoundError(f"figure {png} is missing")
            label = f"Figure {number}" if number else "Addition"
            title = title.split(" — ", 1)[1] if number and title.startswith(f"Fig. {number} — ") else title
            says = PAPER_SAYS.get(kind, "")
            quote = f'<span class="quote">The paper: {_esc(says)}</span> ' if says else ""
            verdict = ""
            if series is not None:
                says_now = agreement_sentence(kind, axis, series["sm"], series["afhsm"], verdicts=mine)
                verdict = f" <b>{_esc(says_now)}</b>"
            said = related_verdicts(kind, axis, mine)
            if said:
                verdict += f" <small>Verdicts of the claims it bears on (paper_check): {_esc(said)}.</small>"
            parts.append(
                f'<figure id="{_esc(stem)}">{_img(png)}<figcaption><b>{label}.</b> {_esc(title)}. '
                f"{quote}(PDF: <code>figures/{_esc(stem)}.pdf</code>){verdict}</figcaption></figure>"
            )
    return "\n".join(parts)


def _assumptions(cfg: dict, path: Path) -> str:
    entries = yaml.safe_load(path.read_text())
    rows = []
    for e in entries:
        try:
            val = _value(cfg, e["key"])
        except KeyError:
            continue
        rows.append(
            f"<tr><td><code>{_esc(e['key'])}</code></td><td>{_esc(_short(val))}</td>"
            f"<td>{_esc(e['source'])}</td><td>{_esc(e.get('ref', ''))}</td>"
            f"<td>{_esc(e.get('reason', ''))}</td></tr>"
        )
    return (
        "<table><thead><tr><th>config key</th><th>value (this run)</th><th>source</th><th>where</th>"
        f"<th>reason</th></tr></thead><tbody>{''.join(rows)}</tbody></table>"
    )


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


def _kv_table(obj) -> str:
    rows = "".join(f"<tr><th>{_esc(k.replace('_', ' '))}</th><td>{_esc(v)}</td></tr>" for k, v in _flatten(obj))
    return f'<table class="kv"><tbody>{rows}</tbody></table>'


def _reference_banner(results: Path) -> str:
    """First screen: did this rerun reproduce reference/ (results/reference_check.json)?"""
    path = results / "reference_check.json"
    if not path.is_file():
        return '<div class="banner mixed">No reference check in this run (results/reference_check.json).</div>'
    doc = json.loads(path.read_text())
    n_fig = len(doc.get("figures", {}))
    if not doc.get("comparable"):
        return (
            '<div class="banner muted">Reference: not compared. This run used another configuration than '
            "<code>reference/</code> (a default run under <code>requirements/lock.txt</code>).</div>"
        )
    cls = doc["class"]
    target = doc.get("reference_numba_target") or "?"
    if cls == "EXACT":
        return (
            f'<div class="banner good">Reference: <b>EXACT</b>. Every table value, verdict and all {n_fig} '
            f"figures are byte-identical to <code>reference/</code> (numba target {_esc(target)}).</div>"
        )
    if cls == "NUMERIC":
        npng = sum(v == "png_differs" for v in doc.get("figures", {}).values())
        return (
            f'<div class="banner good">Reference: <b>NUMERIC</b>. Every number within {doc["rtol"]:g} of '
            "<code>reference/</code>, every verdict, hold count and figure's data the same; not bit-for-bit"
            f"{f' ({npng} PNGs re-rendered with other bytes)' if npng else ''}.</div>"
        )
    if cls == "EDGE":
        return (
            f'<div class="banner mixed">Reference: <b>EDGE</b>. Every paper-level verdict as in <code>reference/</code>; '
            f"{len(doc.get('edge', []))} multiverse run(s) or point(s) on the divergence edge or a verdict threshold "
            "moved (listed in the multiverse section).</div>"
        )
    diffs = doc.get("differences", []) + doc.get("derived_differences", [])
    items = "".join(f"<li>{_esc(d)}</li>" for d in diffs[:8])
    return (
        f'<div class="banner bad">Reference: <b>DIFFERENT</b>. This rerun differs from <code>reference/</code> '
        f"beyond the relative tolerance {doc['rtol']:g} ({len(diffs)} difference(s)):<ul>{items}</ul></div>"
    )


def _reference_edge(results: Path) -> str:
    """The multiverse runs and points a reference check of class EDGE found on an edge."""
    path = results / "reference_check.json"
    if not path.is_file():
        return ""
    doc = json.loads(path.read_text())
    if doc.get("class") != "EDGE":
        return ""
    items = "".join(
        f"<li>{_esc(e['kind'])}: {_esc(e.get('run') or e.get('point'))} ({_esc(e['status'])}"
        f"{', distance ' + format(e['distance'], '.3g') if 'distance' in e else ''})</li>"
        for e in doc.get("edge", [])
    )
    return (
        "<p>Against <code>reference/</code>, these runs and points moved (class EDGE; a divergence edge's "
        f"distance is 1 - peak error / bound of the run that did not diverge):</p><ul>{items}</ul>"
    )


def _resolution(path: Path, check: dict) -> str:
    """The resolution of each judged ratio (and of each controller's metric)."""
    if not path.is_file():
        return "<p>No resolution table (results/tables/resolution.csv) in this run.</p>"
    judged = {m["metric"] for v in check["verdicts"] if v["kind"] == "claim" for m in v["metrics"]}
    rows = [r for r in _read_csv(path) if r["metric"] in judged]
    fmt = lambda x: f"{float(x):.2g}" if x not in ("", None) else "–"  # noqa: E731
    body = "".join(
        f"<tr><td>{_esc(r['scenario'])}</td><td>{_esc(r['controller'])}</td>"
        f"<td>{_esc(r.get('gamma_from') or 'own')}</td><td><code>{_esc(r['metric'])}</code></td>"
        f"<td>{fmt(r.get('rel_substeps_double'))}</td><td>{fmt(r.get('rel_substeps_quadruple'))}</td>"
        f"<td>{fmt(r.get('seed_spread'))} ({_esc(r.get('n_seeds', ''))})</td><td><b>{fmt(r['resolution'])}</b></td></tr>"
        for r in rows
    )
    ratio = [float(r["resolution"]) for r in rows if "/" in r["controller"] and r["resolution"]]
    largest = f" The largest ratio resolution of this run is {max(ratio):.2g}." if ratio else ""
    return (
        "<p>A tie may only be numerical error. The resolution of every judged metric, and of its AFHSM/SM ratio, "
        "is its relative change when the plant RK4 substeps double and quadruple at the same control instants "
        "and gains (the closed loop keeps its definition), and, where measurement noise is on, the ratio's "
        "relative spread over noise seeds (<code>results/tables/resolution.csv</code>). A comparison is a tie "
        f"when |ratio − 1| is within the safety factor times that resolution.{largest} The control period is "
        "not a refinement: it defines the sampled-data controllers (SM's errors fall like dt, see the "
        '<a href="#control-rate">control-rate study</a>), so it is a ranged choice, never a tolerance. '
        "Rows are per gain rule (γ from <i>own</i> = fair, <i>sm</i> / <i>afhsm</i> = equal gain, "
        "<i>measured</i>, <i>sm_min</i>); each rule is judged against its own rows.</p>"
        "<details><summary>Resolution table</summary><table><thead><tr><th>scenario</th><th>controller</th>"
        "<th>γ from</th><th>metric</th><th>2× substeps</th><th>4× substeps</th><th>seed spread (seeds)</th>"
        f"<th>resolution</th></tr></thead><tbody>{body}</tbody></table></details>"
    )


#: how each gain rule is named in the report, and the claims whose verdicts share one
#: mechanism (AFHSM's smaller switching gain under the fair rule): afhsm.rules
RULE_LABELS = {name: r.label for name, r in GAIN_RULES.items()}


def _by_rule(check: dict) -> str:
    """Verdicts per gain rule, side by side (never pooled): the first screen's second table."""
    by = check.get("by_rule")
    if not by:
        return "<p>No per-rule verdicts in this run (paper_check was run without --gain-rules).</p>"
    rules = [r for r in RULE_LABELS if r in by["counts"]]
    cells: dict = {}
    for r in by["rows"]:
        if r["kind"] == "claim" and r["status"] != "not_checkable":
            cells[(r["claim"], r["scenario"])] = cells.get((r["claim"], r["scenario"]), {}) | {r["rule"]: r}
    head = "".join(f"<th>{_esc(RULE_LABELS[r])}</th>" for r in rules)
    body = []
    for (claim, sc), per in cells.items():
        tds = []
        for rule in rules:
            r = per.get(rule)
            if r is None:
                tds.append("<td>–</td>")
                continue
            ratios = _esc(r["ratios"].replace(" ", ", "))
            tds.append(
                f'<td class="{_STATUS_CLASS[r["status"]]}">{_esc(r["status"].replace("_", " "))}'
                f"<br><small>{ratios}</small></td>"
            )
        body.append(f"<tr><td><b>{_esc(claim)}</b></td><td>{_esc(sc)}</td>{''.join(tds)}</tr>")
    counts = "; ".join(
        f"<b>{_esc(RULE_LABELS[r])}</b>: {by['counts'][r].get('reproduced', 0)} reproduced, "
        f"{by['counts'][r].get('not_reproduced', 0)} not reproduced, {by['counts'][r].get('inconclusive', 0)} ties"
        for r in rules
    )
    return (
        '<h3 id="by-rule">The same claims under every gain-design rule</h3>'
        "<p>The paper gives no switching gains, and the rule that sizes them decides the trade-off between the "
        "error claims and the effort claims. Each rule is judged by the same function and tie rule as the "
        "headline, against its own resolution, and reported side by side, never pooled "
        f"(<code>results/tables/verdicts_by_rule.csv</code>). {counts}. The effort claims "
        f"({', '.join(EFFORT_CLAIMS)}: 8 rows) share one mechanism, the ratio of the two switching gains: "
        "they move together from rule to rule and count as one finding. Cells give AFHSM/SM per judged "
        "metric.</p>"
        '<div class="scroll"><table class="byrule"><thead><tr><th>claim</th><th>scenario</th>'
        f"{head}</tr></thead><tbody>{''.join(body)}</tbody></table></div>"
    )


def _declared_runs(cfg: dict, results: Path, ext: str) -> list[Path]:
    """The runs the pipeline declares, ``results/sim/<scenario>_<controller>.<ext>`` for the
    configuration's scenarios and controllers: never a glob, so a stray file of an earlier
    configuration cannot enter the report (a missing one is an error naming it)."""
    paths = [results / "sim" / f"{sc}_{ctl}.{ext}" for sc in cfg["scenarios"] for ctl in cfg["controllers"]]
    for p in paths:
        if not p.is_file():
            raise FileNotFoundError(f"the run {p.as_posix()!r} of this configuration is missing")
    return paths


def _fronts(results: Path, figdir: Path, scenarios) -> str:
    """The fronts: dominance per error claim and scenario, the all-claims-hold pairs, the figures."""
    d = results / "fronts"
    if not (d / "dominance.csv").is_file():
        return "<p>No fronts in this run.</p>"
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
    body = "".join(
        f"<tr><td><b>{_esc(c)}</b></td><td>{_esc(sc)}</td><td>{g['reproduced']} of {g['n']}</td>"
        f"<td>{g['not_reproduced']}</td><td>{g['crossing']}</td><td>{g['inconclusive']}</td>"
        f"<td>{(min(g['hv']) if g['hv'] else float('nan')):.2f} … {(max(g['hv']) if g['hv'] else float('nan')):.2f}</td></tr>"
        for (c, sc), g in groups.items()
    )
    if pairs:
        plist = "; ".join(
            f"AFHSM γ = {float(p['afhsm_gamma_scale']):.3g} × SM's fair γ with η = {float(p['afhsm_eta']):g} against SM at "
            f"{float(p['sm_gamma_scale']):.3g} ×"
            for p in pairs
        )
        ptxt = (
            f"<p><b>{len(pairs)} (AFHSM, SM) setting pairs</b> make every comparative claim hold on both scenarios at "
            f"once (<code>results/fronts/all_hold_pairs.csv</code>): {_esc(plist)}. The paper prints η = 2.</p>"
        )
    else:
        ptxt = "<p><b>No (AFHSM, SM) setting pair</b> of the fronts makes every comparative claim hold at once.</p>"
    figs = "".join(
        f"<figure>{_img(p)}<figcaption>{_esc(p.stem.replace('fronts_', ''))}: error against effort over each "
        "controller's own tuning; staircases are the Pareto fronts, stars the fair-rule runs.</figcaption></figure>"
        for p in (figdir / f"fronts_{sc}.png" for sc in scenarios)
        if p.is_file()
    )
    return (
        "<p>No gain rule decides these verdicts. Each controller is run over its own tuning (γ = scale × SM's fair γ "
        "on one log-spaced grid, AFHSM also over η), and the best AFHSM error at every effort is compared with the "
        "best SM error on the common effort range, judged with the same tie rule "
        "(<code>results/fronts/dominance.csv</code>; one row per judged error metric × effort metric). "
        "The effort claims (torque RMS and peak, energy, total variation) need no front of their own: on a front "
        "effort is the abscissa. AFHSM at η = 0 is SM at the same γ, metric for metric, so AFHSM's family contains "
        "SM's: the question is by how much it wins at equal effort.</p>"
        "<table><thead><tr><th>error claim</th><th>scenario</th><th>AFHSM front lower at every effort</th>"
        "<th>not</th><th>of which fronts cross</th><th>ties</th><th>hypervolume difference (decades²)</th></tr>"
        f"</thead><tbody>{body}</tbody></table>{ptxt}{figs}"
    )


def _control_rate(results: Path, figdir: Path) -> str:
    """The control-rate study: a physical choice, with each controller's dt slope."""
    path = results / "tables" / "control_rate.csv"
    if not path.is_file():
        return "<p>No control-rate table in this run.</p>"
    from ..study.control_rate import read_rows, slopes

    fits = slopes(read_rows(path))
    cols = ("rmse_x", "rmse_y", "rmse_theta", "maxss_pos", "tv_x")
    body = "".join(
        f"<tr><td>{_esc(sc)}</td><td>{_esc(ctl)}</td>"
        + "".join(f"<td>{'–' if fits.get((sc, ctl, m)) is None else f'{fits[(sc, ctl, m)]:.2f}'}</td>" for m in cols)
        + "</tr>"
        for sc, ctl in dict.fromkeys((k[0], k[1]) for k in fits)
    )
    png = figdir / "control_rate.png"
    return (
        "<p>Both controllers at their fair gains, at control rates from 250 Hz to 8 kHz "
        "(<code>results/tables/control_rate.csv</code>). The slope is d log(metric) / d log(dt): 1 means the "
        "metric halves when dt halves. SM's errors scale with dt (its discrete sliding band is ~γ b dt) and every "
        "total variation with 1/dt, so any error or chattering comparison is a statement at the assumed rate.</p>"
        f"<table><thead><tr><th>scenario</th><th>controller</th>{''.join(f'<th>{c}</th>' for c in cols)}</tr></thead>"
        f"<tbody>{body}</tbody></table>" + (_img(png) if png.is_file() else "")
    )


def _settling(cfg: dict, results: Path) -> str:
    """Whether any error still grows at the end of the hold (from the runs' NPZ)."""
    import numpy as np

    from ..metrics import end_trend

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
                f"<tr><td>{_esc(scen)}</td><td>{_esc(ctl)}</td><td>{name}</td>"
                f"<td>{tr['previous_max'] * scale:.3g} {unit}</td><td>{tr['last_max'] * scale:.3g} {unit}</td>"
                f'<td class="{"bad" if tr["growing"] else "good"}">{"still growing" if tr["growing"] else "settled"}</td></tr>'
            )
    verdict = (
        f"<b>Still growing at the end:</b> {_esc(', '.join(growing))}."
        if growing
        else "<b>No error still grows at the end</b>: in every run the maximum error over the last 2 s is at most "
        "5 % above the 2 s before."
    )
    return (
        f"<p>The desired trajectory ends with a {hold:g} s hold at the last waypoint (config "
        f"<code>trajectory.hold_s</code>); post-transient metrics include it. {verdict}</p>"
        "<table><thead><tr><th>scenario</th><th>controller</th><th>error</th><th>max, 2 s before the last 2 s</th>"
        f"<th>max, last 2 s</th><th></th></tr></thead><tbody>{''.join(rows)}</tbody></table>"
    )


def _errata(errata: list) -> str:
    rows = []
    for e in errata:
        rows.append(
            f"<tr><td><b>{_esc(e['equation'])}</b><br><code>{_esc(e['id'])}</code></td>"
            f"<td>{_esc(e['printed'])}</td><td>{_esc(e['used'])}</td><td>{_esc(e['why'])}</td>"
            f"<td>{_kv_table(e['evidence'])}</td></tr>"
        )
    return (
        "<table><thead><tr><th>equation</th><th>as printed</th><th>used here</th><th>why</th>"
        f"<th>numeric evidence</th></tr></thead><tbody>{''.join(rows)}</tbody></table>"
    )


def _equal_gain(path: Path) -> str:
    import csv

    from ..study.ablation import COLUMNS, equal_gain_ratios, rows_html

    with open(path) as fh:
        rows = [{**r, **{k: float(r[k]) for k in COLUMNS}} for r in csv.DictReader(fh)]
    from ..study.ablation import HTML_COLUMNS

    ratios = {k: v for k, v in equal_gain_ratios(rows).items() if k in HTML_COLUMNS}
    items = "; ".join(f"<code>{_esc(k)}</code> {lo:.3g}–{hi:.3g}" for k, (lo, hi) in ratios.items())
    note = (
        f"<p><b>AFHSM/SM at equal γ</b> (range over scenarios and both gains): {items}. Ratios near 1 for the "
        "torque, energy and total-variation metrics mean that those advantages of AFHSM in the paper's setting "
        "come from its smaller switching gain, not from the estimator; ratios below 1 for the errors are the "
        "estimator's contribution.</p>"
    )
    return rows_html(rows) + note


def _read_csv(path: Path) -> list[dict]:
    import csv

    with open(path) as fh:
        return list(csv.DictReader(fh))


def _table(rows: list[dict], cols: list[str]) -> str:
    def fmt(v):
        try:
            return f"{float(v):.4g}"
        except ValueError:
            return _esc(v)

    # column names break at their underscores, so a wide table still fits a 1400 px page
    def head(c):
        return _esc(c).replace("_", "_<wbr>")

    return (
        '<table class="summary"><thead><tr>'
        + "".join(f"<th>{head(c)}</th>" for c in cols)
        + "</tr></thead><tbody>"
        + "".join("<tr>" + "".join(f"<td>{fmt(r[c])}</td>" for c in cols) + "</tr>" for r in rows)
        + "</tbody></table>"
    )


def _robustness(cfg: dict, results: Path) -> str:
    from ..study.robustness import BASELINE_COLUMNS

    rdir = results / "robustness"
    agg = _read_csv(rdir / "hold_fractions.csv")
    levels = sorted({float(r["u"]) for r in agg})
    keys = list(dict.fromkeys((r["claim"], r["scenario"]) for r in agg))
    cell = {(r["claim"], r["scenario"], float(r["u"])): r for r in agg}
    head = "".join(f"<th>u = {100 * u:.0f} %</th>" for u in levels)
    body = []
    for claim, sc in keys:
        tds = []
        for u in levels:
            r = cell.get((claim, sc, u))
            if r is None:
                tds.append("<td>–</td>")
                continue
            f = float(r["fraction"])
            shade = "good" if f >= 0.9 else "bad" if f <= 0.1 else ""
            tds.append(
                f'<td class="{shade}">{f:.2f} <small>[{float(r["ci_low"]):.2f}, {float(r["ci_high"]):.2f}]</small></td>'
            )
        body.append(f"<tr><td><b>{_esc(claim)}</b></td><td>{_esc(sc)}</td>{''.join(tds)}</tr>")
    div = {float(r["u"]): (r["draws"], r["valid_draws"], r["diverged_sm"], r["diverged_afhsm"]) for r in agg}
    div_row = "".join(
        f"<td>{d[0]} draws, {d[1]} valid; diverged SM {d[2]}, AFHSM {d[3]}</td>" for u, d in sorted(div.items())
    )
    table = (
        f"<table><thead><tr><th>claim</th><th>scenario</th>{head}</tr></thead><tbody>{''.join(body)}"
        f"<tr><td colspan=2><i>draws</i></td>{div_row}</tr></tbody></table>"
    )
    theory = _read_csv(rdir / "theory.csv")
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
    th = (
        '<table class="summary"><thead><tr>'
        + "".join(f"<th>{_esc(c).replace('_', '_<wbr>')}</th>" for c in th_cols)
        + "</tr></thead><tbody>"
        + "".join(
            "<tr>"
            + "".join(
                f"<td>{_esc(r[c]) if c in ('scenario', 'controller') else f'{float(r[c]):.4g}'}</td>" for c in th_cols
            )
            + "</tr>"
            for r in theory
        )
        + "</tbody></table>"
    )
    rb = cfg["robustness"]

    def fig(name, caption):
        return f"<figure>{_img(rdir / name)}<figcaption>{_esc(caption)}</figcaption></figure>"

    return f"""
<p>The paper reports one uncertainty level, with gains it never states and one disturbance. Here the
controllers are those of the paper's setting (gains designed for u = {100 * cfg["uncertainty"]:.0f} %), and the
<em>plants</em> are drawn at each level u: d, m2, I2 multiplied by independent U[1 − u, 1 + u] factors, the
disturbance phases U[0, 2π), {rb["draws_per_level"]} draws per level (seed {rb["seed"]}; draw k of level i is
<code>rng([seed, i, k])</code>, independent of sharding and executor). Each claim is judged on every draw
by <code>paper_check</code>'s one judging function with the same claims file and the same tie rule as the
headline (the fair rule's numerical resolution; a tie does not hold); the table gives the fraction of draws
where it holds with its 95 % Wilson interval.</p>
{table}
{
        fig(
            "hold_fractions.png",
            "Hold fraction of each claim against the plant uncertainty level (comparative claims and consistency "
            "checks apart; those holding in every draw are listed beneath, not drawn).",
        )
    }
{
        fig(
            "distributions.png",
            "Distributions of the RMS position error and the control energy per controller (SM hatched).",
        )
    }
<h3>Gain sensitivity</h3>
<p>The paper's conclusion could depend on the unstated gains. The map varies the AFHSM switching gain (as a
multiple of its Eq (55) design value) and the adaptation rate η, with SM at its designed gain, in the paper's
setting. Ratios below 1 (blue; orange above 1) are where AFHSM beats SM; the full grid, including SM gain × AFHSM gain and the
verdict of every claim per cell, is <code>results/robustness/gainmap.csv</code>.</p>
{fig("gainmap.png", "AFHSM/SM ratio of the RMS position error (top) and the control energy (bottom).")}
{
        fig(
            "gainmap_claims.png",
            "How many of the paper's comparative claims hold (in both scenarios) in each cell of both gain grids, "
            "and which claims or checks fail there.",
        )
    }
<h3>Stronger baselines in the same harness</h3>
<p>Same surfaces, nominal model, saturation and integration; gains by documented rules
(<code>afhsm.controllers</code>): <b>sm_tanh</b> boundary-layer SM (γ of SM, layer 10 sliding bands γ·dt);
<b>sta</b> super-twisting SM on S2 (Moreno–Osorio sufficient condition on an a priori bound of dλ_o/dt);
<b>ct_lqr</b> computed torque with K from <code>control.lqr</code> (Q = diag(4, 0), R = 1: the linear part of
Eq 44, no robust term).</p>
{_table(_read_csv(rdir / "baselines.csv"), ["scenario", "controller", "status", *BASELINE_COLUMNS])}
<h3>Saturation stress and anti-windup</h3>
<p>Tighter wheel-torque limits for SM, AFHSM, AFHSM with the update law projected onto a box φ_Λ of Eq (38)
(twice the a priori sup|λ_o|; it contains Λ*, so V keeps its decrease), and AFHSM with conditional integration
(no update while a wheel torque is clipped).</p>
{fig("saturation.png", "RMS position error and final |Λ| against the wheel-torque limit; x: the run diverged.")}
{
        _table(
            _read_csv(rdir / "saturation.csv"),
            [
                "scenario",
                "tau_wheel_max",
                "variant",
                "status",
                "t_stop",
                "rmse_pos",
                "rmse_theta",
                "sat_frac",
                "max_abs_Lambda",
            ],
        )
    }
<h3>The theory, checked numerically</h3>
<p>V of Eq (46) along the pipeline's runs (for SM without the trace term) and the switching condition as the
paper prints it: AFHSM, Eq (55): γ_i &gt; |e_d,i(t)| with e_d the realised total disturbance minus the best
constant estimate (Eqs 38-40); SM: γ_i &gt; |λ_o,i(t)|. (The gain design is stricter: it also divides through
the plant's input gain B, so these fractions are expected to be 1.) The table gives the fraction of recorded instants (every 10 ms) where V did
not increase, the largest one-step increase relative to max V (discrete-time chattering), and the fraction of
instants where the condition holds. V non-increasing with the condition holding is what the Lyapunov argument
promises; it bounds the errors, it does not make them small: V also contains the parameter error Λ̃.
The frac_faced columns test the condition on what the controller really faces, γ_i &gt; |λ_o,i − λ̂_i|
(the estimator never reaches Λ*); at 1 kHz, with the failure intervals, in
<a href="#estimator">Estimator diagnostics</a>.</p>
{th}
{
        fig(
            "theory.png",
            "Left: V(t) of the SM and AFHSM runs, running maxima over 0.5 s (SM's V chatters by decades); right, "
            "AFHSM only: γ against |e_d| (the printed Eq 55) and against |λ_o − λ̂| (what the controller faces), "
            "10 ms maxima of the 1 kHz signals.",
        )
    }
"""


def _git(repo: Path, *args) -> str:
    try:
        return subprocess.run(
            ["git", "-C", str(repo), *args], capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _provenance(cfg: dict, repo: Path, results: Path | None = None) -> str:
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
    table = (
        "<table><tbody>"
        + "".join(f"<tr><th>{_esc(k)}</th><td><code>{_esc(v)}</code></td></tr>" for k, v in rows)
        + "</tbody></table>"
    )
    if pkgs:
        full = ", ".join(f"{k} {v}" for k, v in pkgs.items())
        table += (
            f"<details><summary>All {len(pkgs)} installed packages "
            f"(<code>results/provenance.json</code>)</summary><p><small>{_esc(full)}</small></p></details>"
        )
    return table


#: nbconvert's page loads require.js and MathJax from a CDN; the report is offline and
#: self-contained, so those script tags are dropped (the notebooks' text and figures stay)
_SCRIPT = re.compile(r"<script\b[^>]*>.*?</script>", re.I | re.S)


def _offline(page: str) -> str:
    """A notebook page without the scripts that fetch anything from the network."""
    return _SCRIPT.sub(lambda m: "" if re.search(r"https?://", m.group(0)) else m.group(0), page)


def _notebooks(notebooks) -> str:
    parts = []
    for nb in map(Path, notebooks):
        page = _offline(nb.read_text())
        parts.append(
            f"<details><summary><b>{_esc(nb.stem)}</b> (executed from notebooks/{_esc(nb.stem)}.py)"
            f'</summary><iframe srcdoc="{html.escape(page, quote=True)}"></iframe></details>'
        )
    return "\n".join(parts) or "<p>No executed notebooks found.</p>"


def _multiverse(results: Path) -> str:
    """Section of the multiverse, from afhsm.render.multiverse_report."""
    from .multiverse_report import multiverse_section_html

    return multiverse_section_html(results / "multiverse") + _reference_edge(results)


def build_report(cfg: dict, figdir, results, assumptions, repo, notebooks=()) -> str:
    """The HTML report from the declared results (``notebooks``: the executed notebook pages)."""
    figdir, results, repo = Path(figdir), Path(results), Path(repo)
    # printed from a recomputation, never from the stored fields (paper_check.cli.recompute)
    check = recompute(results / "paper_check.json")
    errata = json.loads((results / "tables" / "errata.json").read_text())
    summary = (results / "tables" / "summary.html").read_text()
    equal_gain = _equal_gain(results / "tables" / "equal_gain.csv")
    runs = {}
    for p in _declared_runs(cfg, results, "json"):
        d = json.loads(p.read_text())
        runs[(d["scenario"], d["controller"])] = d
    nav = " ".join(
        f'<a href="#{a}">{t}</a>'
        for a, t in (
            ("verdicts", "Verdicts"),
            ("by-rule", "Per gain rule"),
            ("fronts", "Fronts"),
            ("summary", "Summary"),
            ("equal-gain", "Equal gain"),
            ("figures", "Figures 1-22"),
            ("robustness", "Robustness"),
            ("multiverse", "What decides each verdict"),
            ("assumptions", "Assumptions"),
            ("errata", "Errata"),
            ("notebooks", "Notebooks"),
            ("provenance", "Provenance"),
        )
    )
    body = f"""
<h1>Replication: AFHSM vs SM trajectory tracking of a four-Mecanum-wheel AMR</h1>
<p>Paper: "Nonlinear Adaptive Fuzzy Hybrid Sliding Mode Control Design for Trajectory Tracking of Autonomous
Mobile Robots". Plant with {cfg["uncertainty"] * 100:.0f} % parametric uncertainty on d, m2, I2 (Sec 4.1);
the controllers know only Table 2. Every value of the configuration and its source is in
<a href="#assumptions">Assumptions</a>; every deviation from the printed equations in <a href="#errata">Errata</a>.</p>
<nav>{nav}</nav>
{_reference_banner(results)}
<h2 id="verdicts">The paper's claims (paper_check)</h2>
{_verdicts(check, results)}
{_by_rule(check)}
<h3 id="resolution">Numerical resolution of the judged metrics</h3>
{_resolution(results / "tables" / "resolution.csv", check)}
<h3 id="fronts">Error against effort: the verdict that needs no gain rule</h3>
{_fronts(results, figdir, cfg["scenarios"])}
<h3 id="control-rate">The control rate: a physical choice, not a tolerance</h3>
{_control_rate(results, figdir)}
<h3 id="settling">Does any error still grow at the end?</h3>
{_settling(cfg, results)}
<h2 id="summary">Summary table</h2>
<p>All metrics over the whole run at every control step (1/{cfg["control"]["rate_hz"]} s); "after transient" excludes
the first {cfg["metrics"]["transient_s"]} s. The full table with every metric is <code>results/tables/summary.csv</code>.
The total variation (chattering index) is comparable only at equal control rate.</p>
{summary}
<h3 id="equal-gain">Where the difference comes from: equal-gain control experiment</h3>
<p>SM and AFHSM differ in the fuzzy adaptive estimator <em>and</em> in the switching gain γ, each set by its
own stability condition (SM: γ bounds |λ_o|; AFHSM, Eq 55: γ bounds only the residual |e_d| after the best
estimate, assumed learned).  Running each controller with both gains separates the two effects: at equal γ
the difference is the estimator's.</p>
{equal_gain}
<h2 id="figures">Figures 1-22</h2>
{_figures(cfg, figdir, runs, results / "sim", check["verdicts"])}
<h2 id="robustness">Robustness of the claims</h2>
{_robustness(cfg, results)}
<h2 id="multiverse">What decides each verdict</h2>
{_multiverse(results)}
<h2 id="estimator">Estimator diagnostics and Eq (55) on what the controller faces</h2>
{estimator_section_html(cfg, results)}
<h2 id="assumptions">Assumptions and sources</h2>
{_assumptions(cfg, Path(assumptions))}
<h2 id="errata">Errata: deviations from the printed equations</h2>
<p>Each printed variant is selectable by name in the configuration and was run here; the evidence is from this run.</p>
{_errata(errata)}
<h2 id="notebooks">Notebooks</h2>
{_notebooks(notebooks)}
<h2 id="provenance">Provenance</h2>
{_provenance(cfg, repo, results)}
"""
    # a table wider than the window scrolls in its own box, never the page; one place for every table
    body = _TABLE_OPEN.sub('<div class="scroll"><table', body).replace("</table>", "</table></div>")
    return (
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1"><title>AFHSM replication report'
        f"</title><style>{CSS}</style></head><body>{body}</body></html>\n"
    )


_TABLE_OPEN = re.compile(r"<table(?=[\s>])")
_IMG = re.compile(r'<img\b[^>]*?\balt="([^"]*)"[^>]*>')
_IFRAME = re.compile(r"<iframe\b[^>]*></iframe>", re.S)


def without_images(page: str) -> str:
    """The report with every embedded figure replaced by its name, and the notebooks by a pointer:
    what Snakemake's report attaches, which embeds the figures already (each figure once)."""
    page = _IMG.sub(
        lambda m: (
            f'<span class="muted">[figure {m.group(1)}: under Figures in this report; drawn in '
            "results/report.html]</span>"
        ),
        page,
    )
    return _IFRAME.sub('<p class="muted">[the executed notebook: in results/report.html]</p>', page)


@command("afhsm report")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm report",
        description="Reads every result of the pipeline (figures, tables, verdicts, notebooks, provenance); writes the self-contained HTML report.",
    )
    ap.add_argument("--config", required=True)
    ap.add_argument("--figures", default="figures")
    ap.add_argument("--results", default="results")
    ap.add_argument("--assumptions", required=True)
    ap.add_argument("--repo", default=".")
    ap.add_argument("--notebooks", nargs="*", default=[], help="executed notebook pages (HTML) to embed")
    ap.add_argument("--out", required=True)
    ap.add_argument("--text-out", help="also the report without its images (what Snakemake's report attaches)")
    args = ap.parse_args(argv)
    text = build_report(
        load_config(args.config), args.figures, args.results, args.assumptions, args.repo, args.notebooks
    )
    out = atomic_write_text(args.out, text)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")
    if args.text_out:
        lean = atomic_write_text(args.text_out, without_images(text))
        print(f"wrote {lean} ({lean.stat().st_size / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
