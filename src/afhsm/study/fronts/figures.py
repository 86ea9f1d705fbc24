"""Figures of the error-versus-effort fronts: ``figures/fronts_{scenario}.png`` and ``figures/fronts_matrix.png``.

    afhsm fronts figure --runs results/fronts/runs.csv --summary results/tables/summary.csv \\
        --dominance results/fronts/dominance.csv --scenario triangle --out figures/fronts_triangle.png
    afhsm fronts figure --runs results/fronts/runs.csv --dominance results/fronts/dominance.csv \\
        --matrix --out figures/fronts_matrix.png

``fronts_{scenario}.png``: one panel per error claim, log-log, on the judged pair least
favourable to AFHSM (the largest ratio of AFHSM's front to SM's among the claim's pairs,
so that a crossing, when there is one, is the one shown): every AFHSM setting
(gamma x eta) as faint dots, each controller's Pareto front (lower-left is better) as a
staircase, the paper-default runs (the fair gain rule of ``summary.csv``) as large marks
in the controller's colour, the efforts where AFHSM's front lies above SM's beyond the tie
shaded, and the pair's verdict and overlap printed in the panel.  The axes span SM's and
AFHSM's points; a baseline that reaches beyond them is marked at the edge with an arrow
and its value, so that no decade is spent on one point.

``fronts_matrix.png``: every judged pair (rows) in every scenario (columns), coloured by
its verdict (reproduced, not reproduced, inconclusive, resolution-limited, not
comparable), each cell with its largest ratio and its overlap.

Colours and markers: :data:`afhsm.render.style.CONTROLLER_PALETTE`, the same in every figure.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

from ...numerics import detmath
from ...plumbing._cli import command, output
from ...plumbing._io import check_output
from ...render.embed import report_image as image
from ...render.inputs import read_csv
from ...render.style import CONTROLLER_PALETTE as _PAL
from ...render.style import CONTROLLER_STYLE as _CS
from ...render.style import FIG_WIDTH_IN, decade_ticks
from .runs import ERROR_CLAIMS, finite_points, pareto, read_runs, staircase

__all__ = ["PANELS", "METRIC_WORDS", "VERDICT_COLOURS", "render", "render_matrix", "pick_pairs", "main"]

#: metric -> (words, unit) for the titles and axes
METRIC_WORDS = {
    "rmse_x": ("position error (RMS, x)", "m"),
    "rmse_y": ("position error (RMS, y)", "m"),
    "rmse_theta": ("heading error (RMS)", "rad"),
    "maxss_pos": ("largest position error after the transient", "m"),
    "maxss_theta": ("largest heading error after the transient", "rad"),
    "tau_rms_x": ("input force τx (RMS)", "N"),
    "tau_rms_y": ("input force τy (RMS)", "N"),
    "tau_rms_theta": ("input torque τθ (RMS)", "N m"),
    "tau_peak_x": ("input force τx (peak)", "N"),
    "tau_peak_y": ("input force τy (peak)", "N"),
    "tau_peak_theta": ("input torque τθ (peak)", "N m"),
    "energy": ("control energy ∫‖τ_wheel‖² dt", "N² m² s"),
    "tv_x": ("total variation of τx", "N"),
    "tv_y": ("total variation of τy", "N"),
    "tv_theta": ("total variation of τθ", "N m"),
}
#: verdict -> (cell colour, words); colour-blind safe (Okabe-Ito), never red against green alone
VERDICT_COLOURS = {
    "reproduced": ("#0072B2", "reproduced"),
    "not_reproduced": ("#E69F00", "not reproduced"),
    "inconclusive": ("#F0E442", "inconclusive (tie)"),
    "resolution_limited": ("#CC79A7", "resolution-limited"),
    "not_comparable": ("#BBBBBB", "not comparable (overlap)"),
}
_BASELINES = ("sm_tanh", "sta", "sm_int", "ct_lqr")
#: line styles of the fronts: SM's and AFHSM's of every figure, the baselines dotted / dash-dotted
_LS = {
    "sm": _CS["sm"]["ls"],
    "afhsm": _CS["afhsm"]["ls"],
    "sm_tanh": ":",
    "sta": "-.",
    "sm_int": (0, (3, 1, 1, 1, 1, 1)),
    "ct_lqr": "-",
}
#: (effort metric, error metric, error claim) drawn when no dominance.csv is given
PANELS = (
    ("tau_rms_x", "rmse_x", "errors-position"),
    ("tau_rms_theta", "rmse_theta", "errors-heading"),
    ("tv_x", "maxss_pos", "errors-bound"),
)


def _words(metric: str) -> str:
    w, u = METRIC_WORDS.get(metric, (metric, ""))
    return f"{w[0].upper()}{w[1:]}" + (f" ({u})" if u else "")


def _summary(path) -> dict:
    with open(path, newline="", encoding="utf-8") as fh:
        return {(r["scenario"], r["controller"]): r for r in csv.DictReader(fh)}


def read_dominance(path) -> list[dict]:
    """Rows of ``dominance.csv`` (strings as written)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def pick_pairs(dom: list[dict], scenario: str) -> list[dict]:
    """Per error claim of ``scenario``, the judged pair least favourable to AFHSM (largest
    ``ratio_max``; a pair without a common range only when the claim has no other)."""
    out = []
    for ec in ERROR_CLAIMS:
        mine = [d for d in dom if d["scenario"] == scenario and d["claim"].split("/")[0] == ec]
        if not mine:
            continue
        judged = [d for d in mine if math.isfinite(_num(d["ratio_max"]))]
        out.append(max(judged, key=lambda d: _num(d["ratio_max"])) if judged else mine[0])
    return out


def _limits(values: list[float]) -> tuple[float, float]:
    lo, hi = min(values), max(values)
    pad = detmath.exp10(0.06 * max(detmath.log10(hi / lo), 0.5))
    return lo / pad, hi * pad


def _band(mine, ctl, fm, em):
    """The drawn plants' band of ``ctl``'s front (config ``fronts.box_corners``): the Pareto fronts of
    every setting's smallest and of its largest (effort, error) over the drawn plants.  A drawn
    plant's every point lies between the two, so its front does too."""
    out = []
    for side in ("lo", "hi"):
        pts = [
            (float(r[f"{fm}_draws_{side}"]), float(r[f"{em}_draws_{side}"]))
            for r in mine
            if r["controller"] == ctl and r.get("draws_ok", 0) > 0
        ]
        out.append(pareto([(e, v) for e, v in pts if math.isfinite(e) and math.isfinite(v) and e > 0 and v > 0]))
    return tuple(out)


def _panel(ax, mine, d, summary, scenario, tie, fs, band=False):
    """One pair: settings, fronts, shading where AFHSM's front is above SM's, edge marks; with
    ``band`` the drawn plants' band of SM's and AFHSM's fronts behind them (:func:`_band`)."""
    fm, em = d["effort_metric"], d["error_metric"]
    core = {c: finite_points(mine, c, fm, em) for c in ("sm", "afhsm")}
    xs = [p[0] for c in core.values() for p in c]
    ys = [p[1] for c in core.values() for p in c]
    for c in ("sm", "afhsm"):
        r = (summary or {}).get((scenario, c))
        if r and math.isfinite(_num(r[fm])) and math.isfinite(_num(r[em])):
            xs.append(float(r[fm]))
            ys.append(float(r[em]))
    bands = {c: _band(mine, c, fm, em) for c in ("sm", "afhsm")} if band else {}
    for lo_hi in bands.values():
        for front in lo_hi:
            xs += [p[0] for p in front]
            ys += [p[1] for p in front]
    if not xs:
        ax.text(0.5, 0.5, "no finite runs", transform=ax.transAxes, ha="center", fontsize=fs)
        return
    xlo, xhi = _limits(xs)
    ylo, yhi = _limits(ys)
    for c, (best, worst) in bands.items():  # every drawn plant's front lies between these two staircases
        if best and worst:
            knots = sorted({e for e, _ in best + worst if e >= worst[0][0]} | {xhi})
            ax.fill_between(knots, [staircase(best, e) for e in knots], [staircase(worst, e) for e in knots],
                            step="post", color=_PAL[c]["color"], alpha=0.16, lw=0, zorder=0.5)  # fmt: skip
    pts = core["afhsm"]
    ax.plot(*zip(*pts, strict=True), ls="none", marker=".", ms=2.5, color="#9ECAE1", zorder=1)
    fronts = {}
    beyond: list[str] = []
    for ctl in ("sm", "afhsm", *_BASELINES):
        front = pareto(finite_points(mine, ctl, fm, em))
        if not front:
            continue
        fronts[ctl] = front
        st = _PAL[ctl]
        x, y = zip(*front, strict=True)
        main = ctl in ("sm", "afhsm")
        end = max(e for e, _ in finite_points(mine, ctl, fm, em))  # the staircase holds to the sweep's end
        ax.step(
            (*x, end),
            (*y, y[-1]),
            where="post",
            color=st["color"],
            ls=_LS[ctl],
            lw=1.8 if main else 1.0,
            zorder=3 if main else 2,
            alpha=1 if main else 0.8,
        )
        ax.plot(x, y, ls="none", marker=st["marker"], ms=4 if main else 3.5, color=st["color"],
                mfc=st["color"] if ctl != "sm" else "white", zorder=4)  # fmt: skip
        if not main:  # beyond the axes: a mark at the edge and a note with the value, not wasted decades
            best = min(front, key=lambda p: p[1])
            if best[1] < ylo or best[0] < xlo or best[0] > xhi:
                bx = min(max(best[0], xlo), xhi)
                by = min(max(best[1], ylo), yhi)
                ax.plot(bx, by, marker=st["marker"], ms=7, color=st["color"], mec="black", ls="none", zorder=6,
                        clip_on=False)  # fmt: skip
                down = best[1] < ylo
                ax.annotate("", xy=(bx, by), xytext=(0, 16 if down else 0), textcoords="offset points",
                            arrowprops={"arrowstyle": "<-" if down else "-", "color": st["color"], "lw": 1.4},
                            zorder=6, annotation_clip=False)  # fmt: skip
                beyond.append(f"{st['label']} (edge mark): {best[1]:.2g} at {best[0]:.2g}")
    if "sm" in fronts and "afhsm" in fronts:  # where AFHSM's staircase is above SM's beyond the tie
        a, s = fronts["afhsm"], fronts["sm"]
        lo, hi = max(a[0][0], s[0][0]), min(a[-1][0], s[-1][0])
        knots = sorted({e for e, _ in a + s if lo <= e <= hi} | {lo, hi})
        label = "AFHSM's front above SM's"
        for e0, e1 in zip(knots[:-1], knots[1:], strict=True):
            if staircase(a, e0) > staircase(s, e0) * (1 + tie):
                ax.axvspan(e0, e1, color=VERDICT_COLOURS["not_reproduced"][0], alpha=0.22, lw=0, zorder=0, label=label)
                label = None
        worst = max(knots, key=lambda e: staircase(a, e) / staircase(s, e))
        if staircase(a, worst) > staircase(s, worst) * (1 + tie):  # a narrow stretch stays visible
            ax.axvline(worst, color=VERDICT_COLOURS["not_reproduced"][0], lw=1.3, ls=":", zorder=0)
    for ctl in ("sm", "afhsm"):
        r = (summary or {}).get((scenario, ctl))
        if r:
            st = _PAL[ctl]
            ax.plot(float(r[fm]), float(r[em]), marker="*", ms=14, color=st["color"], mec="black", mew=0.8,
                    ls="none", zorder=5)  # fmt: skip
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo, yhi)
    decade_ticks(ax.xaxis, xlo, xhi)
    decade_ticks(ax.yaxis, ylo, yhi)
    ax.set_xlabel(_words(fm), fontsize=fs)
    ax.set_ylabel(_words(em), fontsize=fs)
    ax.tick_params(labelsize=fs)
    w_f = METRIC_WORDS.get(fm, (fm, ""))
    v = d["verdict"]
    colour, words = VERDICT_COLOURS.get(v, ("0.3", v or "not judged"))
    ov = _num(d.get("overlap"))
    head = f"{d['claim'].split('/')[0]}: {_words(em)}\nagainst {w_f[0]}" + (f" ({w_f[1]})" if w_f[1] else "")
    ax.set_title(head + "\n ", fontsize=fs)  # the blank line holds the verdict, drawn in its colour
    ax.text(0.5, 1.012, f"{words.split(' (')[0]} · ratio {_num(d['ratio_max']):.3g} · overlap {ov:.2f}",
            transform=ax.transAxes, ha="center", va="bottom", fontsize=fs - 0.5, color="black",
            bbox={"boxstyle": "round,pad=0.15", "fc": colour, "ec": "none", "alpha": 0.45})  # fmt: skip
    notes = []
    for side in ("high", "low"):
        who, dec = d.get(f"beyond_{side}"), _num(d.get(f"beyond_{side}_decades"))
        if who and dec > 0.05:
            notes.append(f"{who.upper()} reaches {dec:.1f} decades {'higher' if side == 'high' else 'lower'} effort")
    notes += beyond
    if notes:
        ax.text(0.0, -0.2, "\n".join(notes), transform=ax.transAxes, ha="left", va="top", fontsize=fs - 0.5)


def render(
    rows,
    scenario: str,
    summary: dict | None = None,
    plant_draws: int = 0,
    dominance=None,
    box_corners: bool = False,
    uncertainty: float = 0.6,
):
    """The Matplotlib figure of one scenario's fronts (no file written): a panel per error claim.

    ``dominance``: rows of ``dominance.csv`` (:func:`read_dominance`); each panel shows the
    claim's pair least favourable to AFHSM (:func:`pick_pairs`) with its verdict and overlap.
    Without it, the claims' first metric pairs are drawn with no verdict.  ``plant_draws``
    > 0: the fronts are each setting's worst case over that many plants drawn in the box
    (config ``fronts.plant_draws``), while the paper-default marks are the headline runs on
    the one design plant; the title says so.  ``box_corners`` (config ``fronts.box_corners``):
    the fronts are each setting's worst case over the 8 corners of the box, and SM's and AFHSM's
    fronts over the ``plant_draws`` drawn plants are drawn as bands (:func:`_band`).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from ...render.style import style_context

    mine = [r for r in rows if r["scenario"] == scenario]
    if dominance is None:
        dominance = [
            {"claim": f"{c}/-", "scenario": scenario, "error_metric": em, "effort_metric": fm, "verdict": "",
             "ratio_max": "", "overlap": ""}
            for fm, em, c in PANELS
        ]  # fmt: skip
    pairs = pick_pairs(dominance, scenario)
    fs = 9.5  # >= 8 pt where the report shows the 8 in figure (760 px column at an 800 px window)
    with style_context():
        fig, axes = plt.subplots(2, 2, figsize=(FIG_WIDTH_IN, 10.0))
        for ax, d in zip(axes.flat, pairs, strict=False):
            tie = _num(d.get("tie_limit")) if d.get("tie_limit") else 0.0
            _panel(ax, mine, d, summary, scenario, tie, fs, band=box_corners and plant_draws > 0)
        leg = axes.flat[-1]
        leg.axis("off")
        for ax in list(axes.flat)[len(pairs) : -1]:
            ax.axis("off")
        handles = [Line2D([], [], ls="none", marker=".", ms=6, color="#9ECAE1", label="AFHSM settings (γ × η)")]
        for ctl in ("sm", "afhsm", *_BASELINES):
            if any(r["controller"] == ctl for r in mine):
                st = _PAL[ctl]
                handles.append(Line2D([], [], color=st["color"], marker=st["marker"], ms=5, ls=_LS[ctl],
                                      mfc="white" if ctl == "sm" else st["color"], label=f"{st['label']} front"))  # fmt: skip
        for ctl in ("sm", "afhsm"):
            handles.append(Line2D([], [], ls="none", marker="*", ms=12, color=_PAL[ctl]["color"], mec="black",
                                  label=f"{_PAL[ctl]['label']} paper default (fair rule"
                                  + (", design plant)" if plant_draws or box_corners else ")")))  # fmt: skip
        if box_corners and plant_draws:
            for ctl in ("sm", "afhsm"):
                handles.append(Patch(color=_PAL[ctl]["color"], alpha=0.25,
                                     label=f"{_PAL[ctl]['label']}: fronts of the {plant_draws} drawn plants"))  # fmt: skip
        handles.append(Patch(color=VERDICT_COLOURS["not_reproduced"][0], alpha=0.3, label="AFHSM's front above SM's"))
        leg.legend(handles=handles, loc="center", fontsize=fs, frameon=False)
        fig.suptitle(
            f"{scenario}: error against effort over each controller's own tuning (lower left is better)\n"
            "one γ grid for every controller; each panel the claim's pair least favourable to AFHSM"
            + (
                "\nfronts: every setting's worst case over the 8 corners of the ±"
                f"{uncertainty * 100:g} % box (d, m2, I2)"
                + (f"\nbands: SM's and AFHSM's fronts on {plant_draws} plants drawn in the box" if plant_draws else "")
                if box_corners
                else (f"\nevery setting's worst case over {plant_draws} plants drawn in the box" if plant_draws else "")
            ),
            fontsize=fs + 0.5,
        )
        fig.tight_layout()
    return fig


def render_matrix(dominance: list[dict]):
    """The pair x verdict matrix: every judged pair (rows) per scenario (columns), coloured by verdict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch, Rectangle

    from ...render.style import style_context

    scenarios = list(dict.fromkeys(d["scenario"] for d in dominance))
    keys = list(dict.fromkeys((d["claim"], d["error_metric"], d["effort_metric"]) for d in dominance))
    by = {(d["claim"], d["error_metric"], d["effort_metric"], d["scenario"]): d for d in dominance}
    fs = 8.5
    h = 0.19 * len(keys) + 1.6
    with style_context():
        fig, ax = plt.subplots(figsize=(FIG_WIDTH_IN, h))
        for i, k in enumerate(keys):
            for j, sc in enumerate(scenarios):
                d = by.get((*k, sc))
                if d is None:
                    continue
                col = VERDICT_COLOURS.get(d["verdict"], ("white", d["verdict"]))[0]
                ax.add_patch(Rectangle((j, i), 1, 1, fc=col, ec="white", lw=1))
                r, ov = _num(d["ratio_max"]), _num(d.get("overlap"))
                ax.text(j + 0.5, i + 0.5, f"ratio {r:.3g}, overlap {ov:.2f}" if math.isfinite(r) else "no common effort",
                        ha="center", va="center", fontsize=fs - 0.5,
                        color="white" if d["verdict"] in ("reproduced",) else "black")  # fmt: skip
        ax.set_xlim(0, len(scenarios))
        ax.set_ylim(len(keys), 0)
        ax.set_xticks([j + 0.5 for j in range(len(scenarios))], scenarios, fontsize=fs + 0.5)
        ax.xaxis.tick_top()
        labels = [f"{c.split('/')[0]} · {c.split('/')[1]}: {em} / {fm}" for c, em, fm in keys]
        ax.set_yticks([i + 0.5 for i in range(len(keys))], labels, fontsize=fs - 0.5)
        ax.tick_params(length=0)
        for s in ax.spines.values():
            s.set_visible(False)
        present = dict.fromkeys(d["verdict"] for d in dominance)
        ax.legend(
            handles=[Patch(color=c, label=w) for v, (c, w) in VERDICT_COLOURS.items() if v in present],
            loc="upper center", bbox_to_anchor=(0.35, -0.005), ncol=3, fontsize=fs, frameon=False,
        )  # fmt: skip
        fig.suptitle(
            "Every judged front pair (error metric / effort metric, per claim pair) by verdict:\n"
            "the largest ratio of AFHSM's front to SM's on the common effort range, and the overlap",
            fontsize=fs + 0.5,
        )
        fig.tight_layout()
    return fig


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm fronts figure``."""
    ap = argparse.ArgumentParser(
        prog="afhsm fronts figure",
        description="Reads the fronts runs (and their verdicts); draws one scenario's figure or the verdict matrix.",
    )
    ap.add_argument("--runs", required=True, help="results/fronts/runs.csv")
    ap.add_argument("--summary", default=None, help="summary.csv: marks the paper-default runs")
    ap.add_argument("--dominance", default=None, help="dominance.csv: the verdicts printed in the panels")
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--matrix", action="store_true", help="the pair x verdict matrix of every scenario")
    ap.add_argument(
        "--plant-draws", type=int, default=0, help="fronts.plant_draws of the run (the fronts are worst cases)"
    )
    ap.add_argument(
        "--box-corners",
        type=float,
        default=None,
        metavar="U",
        help="fronts.box_corners of the run: the fronts are worst cases over the corners of the +-U box",
    )
    output(ap, "--out", required=True, help="output PNG")
    return ap


@command("afhsm fronts figure")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before any rendering, not after it
    rows = read_runs([args.runs])
    dom = read_dominance(args.dominance) if args.dominance else None
    from ...render.style import save_atomic

    if args.matrix:
        if not dom:
            raise ValueError("--matrix needs --dominance with at least one judged pair")
        fig = render_matrix(dom)
    else:
        if args.scenario is None:
            raise ValueError("--scenario is needed unless --matrix")
        if not any(r["scenario"] == args.scenario for r in rows):
            raise ValueError(f"{args.runs}: no runs of scenario {args.scenario!r}")
        summary = _summary(args.summary) if args.summary else None
        box = args.box_corners is not None
        fig = render(rows, args.scenario, summary, args.plant_draws, dom, box, args.box_corners if box else 0.6)
    save_atomic(fig, Path(args.out), "png")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


# ------------------------------------------------------------ the report's section
def fronts_section(results: Path, figdir: Path, scenarios) -> dict | None:
    """The fronts: dominance per error claim and scenario, the all-claims-hold pairs, the figures."""
    d = results / "fronts"
    if not (d / "dominance.csv").is_file():
        return None
    dom = read_csv(d / "dominance.csv")
    pairs = read_csv(d / "all_hold_pairs.csv")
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
