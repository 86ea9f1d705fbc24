"""The reviewer's report: one self-contained HTML file (figures embedded).

    python -m afhsm.report --config results/config.yaml --figures figures --results results \
        --assumptions config/assumptions.yaml --repo . --out results/report.html

Sections: verdicts of paper_check, summary table, Figures 3-22 (each with the
paper's caption and what the paper says of it), switching gains, assumptions,
errata with their numeric evidence, the executed notebooks, provenance.
"""

from __future__ import annotations

import argparse
import base64
import html
import json
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import yaml

from ._io import atomic_write_text
from .config import config_hash, load_config
from .estimator import estimator_section_html
from .figures import figure_specs

__all__ = ["build_report"]

#: what the paper says of each kind of figure (Sec 4.3.1 / 4.3.2), by scenario index
PAPER_SAYS = {
    "xy": ("Figs 3-6 / 13-16: \"while both controllers enable the AMR to follow the desired path, the AFHSM "
           "controller significantly outperforms the SM controller in terms of robustness, accuracy, and "
           "energy efficiency\"; \"the SM-controlled AMR frequently overshoots or oscillates during trajectory "
           "correction, especially in segments with a sharp curvature\"."),
    "pose": ("Figs 4-6 / 14-16: \"the AFHSM controller significantly outperforms the SM controller in terms of "
             "robustness, accuracy, and energy efficiency\"."),
    "error": ("Figs 7-9 / 17-19: \"the SM controller exhibited substantial deviations from the desired path, "
              "particularly around turning points ... the AFHSM controller maintains tracking errors within a "
              "narrow bound and ensures stable heading regulation\"."),
    "tau": ("Figs 10-12 / 20-22: \"the AFHSM controller consistently requires lower control torque magnitudes "
               "compared to the SM method\"; \"The AFHSM controller produces smoother and more energy-efficient "
               "torque profiles\"."),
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
.banner{padding:.8em 1em;border-radius:4px;margin:1em 0;font-weight:600}
nav a{margin-right:1em}code{background:#f5f5f5;padding:0 .2em}
iframe{width:100%;height:900px;border:1px solid #ccc}
details{margin:.6em 0}pre{white-space:pre-wrap;font-size:.85em;background:#fafafa;padding:.5em}
"""


def _esc(x) -> str:
    return html.escape(str(x))


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img alt="{_esc(path.name)}" src="data:image/png;base64,{data}">'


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


def _verdicts(check: dict) -> str:
    """Compact verdict table (one row per claim x scenario), then the full paper_check table."""
    from paper_check import render_html

    verdicts = check["verdicts"]
    n_bad = sum(1 for v in verdicts if v["outcome"] in ("xfail", "failed"))
    n_unexp = sum(1 for v in verdicts if v["outcome"] in ("failed", "xpass"))
    cls = "bad" if n_bad else "good"
    msg = (f"{len(verdicts) - n_bad} of {len(verdicts)} claim checks reproduced; "
           f"{n_bad} NOT REPRODUCED." if n_bad else f"All {len(verdicts)} claim checks reproduced.")
    if n_unexp:
        msg += f" {n_unexp} verdict(s) differ from what paper_check/claims.yaml records: the run FAILS."
    rows = []
    for v in verdicts:
        held = v["status"] == "reproduced"
        vcls = "good" if held else "bad"
        verdict = "REPRODUCED" if held else "NOT REPRODUCED"
        if v["outcome"] in ("failed", "xpass"):
            verdict += " (differs from claims.yaml!)"
        metrics = "<br>".join(_fmt_metric(m) for m in v["metrics"])
        rows.append(f"<tr><td><b>{_esc(v['claim'])}</b><br>{_esc(v['title'])}</td><td>{_esc(v['scenario'])}</td>"
                    f'<td class="{vcls}"><b>{_esc(verdict)}</b></td><td>{metrics}</td></tr>')
    table = ("<table><thead><tr><th>claim</th><th>scenario</th><th>verdict</th><th>evidence (this run)</th></tr>"
             f"</thead><tbody>{''.join(rows)}</tbody></table>")
    full = (f"<details><summary>Full paper_check table: the paper's sentences, interpretation, recorded reasons "
            f"and evidence</summary>{render_html(verdicts)}</details>")
    return f'<div class="banner {cls}">{_esc(msg)}</div>{table}{full}'


FIG12_CAPTIONS = {
    1: ("Kinematic diagram of the AMR with four Mecanum wheels, drawn from RobotParams (Table 2). W1 is the "
        "platform centre of mass at body offset (-l, -l) implied by Eq (3) (|WW1| = sqrt(2) l; Table 1 calls l the "
        "W-W1 distance); the wheels sit at distance d where row i of T(w) (Eq 5) is wheel i's force along its 45 deg "
        "roller and its moment -sqrt(2) d sin(pi/4 - psi) tau_i / r, with psi = 0 as configured."),
    2: ("Control architecture as implemented: trajectory, errors, sliding surfaces (Eqs 25, 48), fuzzy estimator "
        "and adaptive law (AFHSM only), control law Eq (44), range reduction Eq (29), nominal wheel-torque map, "
        "per-wheel saturation Eq (27), uncertain plant Eq (1)."),
}


def _figures(cfg: dict, figdir: Path, runs: dict) -> str:
    parts = ["<h3>Figures 1 and 2 (model and architecture)</h3>"]
    for k, cap in FIG12_CAPTIONS.items():
        png = figdir / f"fig0{k}.png"
        if png.is_file():
            parts.append(f'<figure id="fig0{k}">{_img(png)}<figcaption><b>Figure {k}.</b> {_esc(cap)}</figcaption>'
                         "</figure>")
    for sc, scfg in cfg["scenarios"].items():
        parts.append(f"<h3>Scenario {_esc(sc)}</h3>")
        g = {c: runs.get((sc, c), {}).get("meta", {}).get("gamma") for c in ("sm", "afhsm")}
        parts.append("<p>Switching gains γ (x, y, θ) from each controller's stability condition: "
                     + "; ".join(f"{c.upper()}: {_esc(', '.join(f'{x:.3g}' for x in v))}" for c, v in g.items() if v)
                     + " (m/s², m/s², rad/s²).</p>")
        for number, kind, axis, stem, title in figure_specs(sc, scfg.get("first_figure")):
            png = figdir / f"{stem}.png"
            if not png.is_file():
                raise FileNotFoundError(f"figure {png} is missing")
            label = f"Figure {number}" if number else _esc(stem)
            says = PAPER_SAYS.get(kind, "")
            parts.append(f'<figure id="{_esc(stem)}">{_img(png)}<figcaption><b>{label}.</b> {_esc(title)}. '
                         f'<span class="quote">The paper: {_esc(says)}</span> '
                         f'(PDF: <code>figures/{_esc(stem)}.pdf</code>)</figcaption></figure>')
    return "\n".join(parts)


def _assumptions(cfg: dict, path: Path) -> str:
    entries = yaml.safe_load(path.read_text())
    rows = []
    for e in entries:
        try:
            val = _value(cfg, e["key"])
        except KeyError:
            continue
        rows.append(f"<tr><td><code>{_esc(e['key'])}</code></td><td>{_esc(_short(val))}</td>"
                    f"<td>{_esc(e['source'])}</td><td>{_esc(e.get('ref', ''))}</td>"
                    f"<td>{_esc(e.get('reason', ''))}</td></tr>")
    return ("<table><thead><tr><th>config key</th><th>value (this run)</th><th>source</th><th>where</th>"
            f"<th>reason</th></tr></thead><tbody>{''.join(rows)}</tbody></table>")


def _errata(errata: list) -> str:
    rows = []
    for e in errata:
        ev = json.dumps(e["evidence"], indent=1)
        rows.append(f"<tr><td><b>{_esc(e['equation'])}</b><br><code>{_esc(e['id'])}</code></td>"
                    f"<td>{_esc(e['printed'])}</td><td>{_esc(e['used'])}</td><td>{_esc(e['why'])}</td>"
                    f"<td><pre>{_esc(ev)}</pre></td></tr>")
    return ("<table><thead><tr><th>equation</th><th>as printed</th><th>used here</th><th>why</th>"
            f"<th>numeric evidence</th></tr></thead><tbody>{''.join(rows)}</tbody></table>")


def _equal_gain(path: Path) -> str:
    import csv

    from .ablation import COLUMNS, equal_gain_ratios, rows_html

    with open(path) as fh:
        rows = [{**r, **{k: float(r[k]) for k in COLUMNS}} for r in csv.DictReader(fh)]
    ratios = equal_gain_ratios(rows)
    items = "; ".join(f"<code>{_esc(k)}</code> {lo:.3g}–{hi:.3g}" for k, (lo, hi) in ratios.items())
    note = (f"<p><b>AFHSM/SM at equal γ</b> (range over scenarios and both gains): {items}. Ratios near 1 for the "
            "torque, energy and total-variation metrics mean that those advantages of AFHSM in the paper's setting "
            "come from its smaller switching gain, not from the estimator; ratios below 1 for the errors are the "
            "estimator's contribution.</p>")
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

    return ("<table class=\"summary\"><thead><tr>" + "".join(f"<th>{_esc(c)}</th>" for c in cols) + "</tr></thead><tbody>"
            + "".join("<tr>" + "".join(f"<td>{fmt(r[c])}</td>" for c in cols) + "</tr>" for r in rows)
            + "</tbody></table>")


def _robustness(cfg: dict, results: Path) -> str:
    from .robustness import BASELINE_COLUMNS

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
            tds.append(f'<td class="{shade}">{f:.2f} <small>[{float(r["ci_low"]):.2f}, {float(r["ci_high"]):.2f}]'
                       f'</small></td>')
        body.append(f"<tr><td><b>{_esc(claim)}</b></td><td>{_esc(sc)}</td>{''.join(tds)}</tr>")
    div = {float(r["u"]): (r["draws"], r["valid_draws"], r["diverged_sm"], r["diverged_afhsm"]) for r in agg}
    div_row = "".join(f"<td>{d[0]} draws, {d[1]} valid; diverged SM {d[2]}, AFHSM {d[3]}</td>"
                      for u, d in sorted(div.items()))
    table = (f"<table><thead><tr><th>claim</th><th>scenario</th>{head}</tr></thead><tbody>{''.join(body)}"
             f"<tr><td colspan=2><i>draws</i></td>{div_row}</tr></tbody></table>")
    theory = _read_csv(rdir / "theory.csv")
    th_cols = ["scenario", "controller", "V0", "V_end", "frac_V_nonincreasing", "max_V_step_increase_over_max_V",
               "frac_condition_x", "frac_condition_y", "frac_condition_t", "frac_condition_all_axes",
               "frac_faced_x", "frac_faced_y", "frac_faced_t"]
    th = ("<table><thead><tr>" + "".join(f"<th>{_esc(c)}</th>" for c in th_cols) + "</tr></thead><tbody>"
          + "".join("<tr>" + "".join(f"<td>{_esc(r[c]) if c in ('scenario', 'controller') else f'{float(r[c]):.4g}'}"
                                     f"</td>" for c in th_cols) + "</tr>" for r in theory) + "</tbody></table>")
    rb = cfg["robustness"]

    def fig(name, caption):
        return f'<figure>{_img(rdir / name)}<figcaption>{_esc(caption)}</figcaption></figure>'

    return f"""
<p>The paper reports one uncertainty level, with gains it never states and one disturbance. Here the
controllers are those of the paper's setting (gains designed for u = {100 * cfg['uncertainty']:.0f} %), and the
<em>plants</em> are drawn at each level u: d, m2, I2 multiplied by independent U[1 − u, 1 + u] factors, the
disturbance phases U[0, 2π), {rb['draws_per_level']} draws per level (seed {rb['seed']}; draw k of level i is
<code>rng([seed, i, k])</code>, independent of sharding and executor). Each claim is judged on every draw
by <code>paper_check</code> with the same claims file; the table gives the fraction of draws where it holds with
its 95 % Wilson interval.</p>
{table}
{fig("hold_fractions.png", "Hold fraction of each claim against the plant uncertainty level.")}
{fig("distributions.png", "Distributions of the RMS position error and the control energy per controller.")}
<h3>Gain sensitivity</h3>
<p>The paper's conclusion could depend on the unstated gains. The map varies the AFHSM switching gain (as a
multiple of its Eq (55) design value) and the adaptation rate η, with SM at its designed gain, in the paper's
setting. Ratios below 1 (blue) are where AFHSM beats SM; the full grid, including SM gain × AFHSM gain and the
verdict of every claim per cell, is <code>results/robustness/gainmap.csv</code>.</p>
{fig("gainmap.png", "AFHSM/SM ratio of the RMS position error (top) and the control energy (bottom).")}
{fig("gainmap_claims.png", "How many of the paper's claims hold (in both scenarios) in each cell of both gain grids.")}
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
{_table(_read_csv(rdir / "saturation.csv"), ["scenario", "tau_wheel_max", "variant", "status", "t_stop",
                                             "rmse_pos", "rmse_theta", "sat_frac", "max_abs_Lambda"])}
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
{fig("theory.png", "V(t) (left); right: γ against |e_d| (the printed Eq 55) and against |λ_o − λ̂| (what the "
                  "controller faces), 10 ms maxima of the 1 kHz signals, along the AFHSM runs.")}
"""


def _git(repo: Path, *args) -> str:
    try:
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True,
                              check=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _provenance(cfg: dict, repo: Path) -> str:
    commit = _git(repo, "rev-parse", "HEAD")
    dirty = _git(repo, "status", "--porcelain", "--untracked-files=no")
    pkgs = {}
    for name in ("afhsm", "numpy", "scipy", "numba", "matplotlib", "control", "snakemake", "jupytext"):
        try:
            pkgs[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pkgs[name] = "not installed"
    rows = [("git commit", commit + (" (uncommitted changes)" if dirty and dirty != "unknown" else "")),
            ("config hash (sha256, canonical JSON)", config_hash(cfg)),
            ("python", platform.python_version()), ("platform", platform.platform())]
    rows += [(k, v) for k, v in pkgs.items()]
    return "<table><tbody>" + "".join(f"<tr><th>{_esc(k)}</th><td><code>{_esc(v)}</code></td></tr>"
                                      for k, v in rows) + "</tbody></table>"


def _notebooks(results: Path) -> str:
    parts = []
    for nb in sorted((results / "notebooks").glob("*.html")):
        parts.append(f"<details><summary><b>{_esc(nb.stem)}</b> (executed from notebooks/{_esc(nb.stem)}.py)"
                     f"</summary><iframe srcdoc=\"{html.escape(nb.read_text(), quote=True)}\"></iframe></details>")
    return "\n".join(parts) or "<p>No executed notebooks found.</p>"


def build_report(cfg: dict, figdir, results, assumptions, repo) -> str:
    figdir, results, repo = Path(figdir), Path(results), Path(repo)
    check = json.loads((results / "paper_check.json").read_text())
    errata = json.loads((results / "tables" / "errata.json").read_text())
    summary = (results / "tables" / "summary.html").read_text()
    equal_gain = _equal_gain(results / "tables" / "equal_gain.csv")
    runs = {}
    for p in sorted((results / "sim").glob("*.json")):
        d = json.loads(p.read_text())
        runs[(d["scenario"], d["controller"])] = d
    nav = " ".join(f'<a href="#{a}">{t}</a>' for a, t in (
        ("verdicts", "Verdicts"), ("summary", "Summary"), ("equal-gain", "Equal gain"), ("figures", "Figures 1-22"), ("robustness", "Robustness"),
        ("assumptions", "Assumptions"), ("errata", "Errata"), ("notebooks", "Notebooks"),
        ("provenance", "Provenance")))
    body = f"""
<h1>Replication: AFHSM vs SM trajectory tracking of a four-Mecanum-wheel AMR</h1>
<p>Paper: "Nonlinear Adaptive Fuzzy Hybrid Sliding Mode Control Design for Trajectory Tracking of Autonomous
Mobile Robots". Plant with {cfg['uncertainty'] * 100:.0f} % parametric uncertainty on d, m2, I2 (Sec 4.1);
the controllers know only Table 2. Every value of the configuration and its source is in
<a href="#assumptions">Assumptions</a>; every deviation from the printed equations in <a href="#errata">Errata</a>.</p>
<nav>{nav}</nav>
<h2 id="verdicts">The paper's claims (paper_check)</h2>
{_verdicts(check)}
<h2 id="summary">Summary table</h2>
<p>All metrics over the whole run at every control step (1/{cfg['control']['rate_hz']} s); "after transient" excludes
the first {cfg['metrics']['transient_s']} s. The full table with every metric is <code>results/tables/summary.csv</code>.
The total variation (chattering index) is comparable only at equal control rate.</p>
{summary}
<h3 id="equal-gain">Where the difference comes from: equal-gain control experiment</h3>
<p>SM and AFHSM differ in the fuzzy adaptive estimator <em>and</em> in the switching gain γ, each set by its
own stability condition (SM: γ bounds |λ_o|; AFHSM, Eq 55: γ bounds only the residual |e_d| after the best
estimate, assumed learned).  Running each controller with both gains separates the two effects: at equal γ
the difference is the estimator's.</p>
{equal_gain}
<h2 id="figures">Figures 1-22</h2>
{_figures(cfg, figdir, runs)}
<h2 id="robustness">Robustness of the claims</h2>
{_robustness(cfg, results)}
<h2 id="estimator">Estimator diagnostics and Eq (55) on what the controller faces</h2>
{estimator_section_html(cfg, results)}
<h2 id="assumptions">Assumptions and sources</h2>
{_assumptions(cfg, Path(assumptions))}
<h2 id="errata">Errata: deviations from the printed equations</h2>
<p>Each printed variant is selectable by name in the configuration and was run here; the evidence is from this run.</p>
{_errata(errata)}
<h2 id="notebooks">Notebooks</h2>
{_notebooks(results)}
<h2 id="provenance">Provenance</h2>
{_provenance(cfg, repo)}
"""
    return (f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>AFHSM replication report"
            f"</title><style>{CSS}</style></head><body>{body}</body></html>\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m afhsm.report", description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--figures", default="figures")
    ap.add_argument("--results", default="results")
    ap.add_argument("--assumptions", required=True)
    ap.add_argument("--repo", default=".")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    try:
        text = build_report(load_config(args.config), args.figures, args.results, args.assumptions, args.repo)
    except (OSError, ValueError, KeyError) as exc:
        print(f"afhsm.report: error: {exc}", file=sys.stderr)
        return 2
    out = atomic_write_text(args.out, text)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
