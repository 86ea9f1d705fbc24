"""Report section "What decides each verdict" from ``results/multiverse/``.

``multiverse_section(results_dir)`` -> the section's data (figures as files), which the
template ``multiverse.html.j2`` of :mod:`afhsm.render.html` draws;
``deciding_choice(claim_id, scenario, results_dir)`` -> the most influential choice
of a claim in a scenario, for the headline's "deciding assumption" column;
``afhsm multiverse-figures --results DIR --out sensitivity.png`` draws the
influence figure (one panel per comparative claim and scenario).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .._cli import command
from .._io import check_output, read_rows
from .embed import report_image

__all__ = ["by_rule_section", "multiverse_section", "deciding_choice", "plot_sensitivity"]

TOP = 8  # choices per panel


def _rows(path, need=()) -> list[dict]:
    return read_rows(path, need, "multiverse table")


def _influence_key(r: dict) -> str:
    return "mu_star" if r.get("method", "morris") == "morris" else "ST"


def _ranked(sens: list[dict], claim: str, scenario: str) -> list[dict]:
    rows = [r for r in sens if r["claim"] == claim and r["scenario"] == scenario]
    return sorted(rows, key=lambda r: int(r["rank"]))


def _clean_order(ranked: list[dict]) -> list[dict]:
    """The rows ranked by mu* over the trajectories without a diverged run, or [] when that
    index is absent (Sobol), undefined (fewer than 2 trajectories kept) or equal to mu*
    (no trajectory held a diverged run)."""
    if not ranked or "mu_star_no_diverged" not in ranked[0]:
        return []
    if any(r["mu_star_no_diverged"] in ("", "nan") for r in ranked):
        return []
    if all(r["mu_star_no_diverged"] == r["mu_star"] for r in ranked):
        return []
    return sorted(ranked, key=lambda r: -float(r["mu_star_no_diverged"]))


def _clean_text(order: list[dict], r: dict) -> str:
    """``"; without the trajectories with a diverged run (k kept): mu* x, rank n"`` (order: :func:`_clean_order`)."""
    if not order:
        return ""
    rank = 1 + [x["choice"] for x in order].index(r["choice"])
    return (
        f"; without the trajectories with a diverged run ({int(r['trajectories_no_diverged'])} kept): "
        f"μ* {float(r['mu_star_no_diverged']):.3g}, rank {rank}"
    )


def _fmt_level(v: str) -> str:
    try:
        return f"{float(v):.3g}"
    except ValueError:
        return v


def _flip_text(flips: list[dict], claim: str, scenario: str, choice: str) -> str:
    for f in flips:
        if f["claim"] == claim and f["scenario"] == scenario and f["choice"] == choice:
            return f"flips at {_fmt_level(f['flip_value'])}" if f["flip_value"] != "" else "no flip in range"
    return "flip not searched"


def deciding_choice(claim_id: str, scenario: str, results_dir) -> str:
    """The top-ranked choice of (claim, scenario) with its index and flip point, e.g.
    ``"control.adaptation_rate (mu* 3.3, sigma 4.7; flips at 45.3)"``.

    ``results_dir`` is ``results/multiverse`` or its parent ``results``.  Raises
    FileNotFoundError when the multiverse has not run, ValueError naming the pair
    when the sensitivity table has no row for it.
    """
    d = Path(results_dir)
    if not (d / "sensitivity.csv").exists() and (d / "multiverse" / "sensitivity.csv").exists():
        d = d / "multiverse"
    ranked = _ranked(_rows(d / "sensitivity.csv"), claim_id, scenario)
    if not ranked:
        raise ValueError(f"no sensitivity rows for claim={claim_id!r} scenario={scenario!r} in {d}")
    top = ranked[0]
    flips = _rows(d / "flip_points.csv") if (d / "flip_points.csv").exists() else []
    if _influence_key(top) == "mu_star":
        idx = f"mu* {float(top['mu_star']):.3g}, sigma {float(top['sigma']):.3g}"
    else:
        idx = f"ST {float(top['ST']):.3g}, S1 {float(top['S1']):.3g}"
    text = f"{top['choice']} ({idx}; {_flip_text(flips, claim_id, scenario, top['choice'])})"
    order = _clean_order(ranked)
    if order and order[0]["choice"] != top["choice"]:
        text += (
            f"; without the trajectories with a diverged run: {order[0]['choice']} "
            f"(mu* {float(order[0]['mu_star_no_diverged']):.3g}), a fragile first rank"
        )
    return text


#: signed Morris mean mu: its sign as the marker's direction and colour (blue-orange, colour-blind safe)
_MU_STYLE = {-1: ("<", "#0072B2"), 1: (">", "#E69F00")}


def _sensitivity_figure(plt, sens: list[dict], holds: dict):
    """The figure of :func:`plot_sensitivity` (no file written)."""
    from matplotlib.lines import Line2D

    pairs = list(holds)
    ncol = 2
    nrow = math.ceil(len(pairs) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(11.5, 2.75 * nrow + 1.0), squeeze=False)
    morris = bool(sens) and _influence_key(sens[0]) == "mu_star"
    for ax, (claim, scen) in zip(axes.ravel(), pairs, strict=True):
        ranked = _ranked(sens, claim, scen)[:TOP][::-1]
        names = [r["choice"] for r in ranked]
        y = list(range(len(ranked)))
        if morris:
            ax.barh(
                y,
                [float(r["mu_star"]) for r in ranked],
                xerr=[float(r["mu_star_conf"]) for r in ranked],
                color="#56B4E9",
                alpha=0.85,
                error_kw={"elinewidth": 1.0, "capsize": 2},
            )
            ax.plot([float(r["sigma"]) for r in ranked], y, "o", mfc="white", mec="black", ms=6, mew=1.2)
            for yy, r in zip(y, ranked, strict=True):
                mu = float(r["mu"])
                mk, col = _MU_STYLE[-1 if mu < 0 else 1]
                ax.plot(mu, yy, mk, color=col, mec="black", mew=0.8, ms=8, zorder=5)
            ax.axvline(0.0, color="0.3", lw=0.9)
            ax.set_xlabel("Morris index of max log(AFHSM/SM)")
        else:
            ax.barh(
                y,
                [float(r["ST"]) for r in ranked],
                xerr=[float(r["ST_conf"]) for r in ranked],
                color="#56B4E9",
                alpha=0.85,
                error_kw={"elinewidth": 1.0, "capsize": 2},
            )
            ax.plot([float(r["S1"]) for r in ranked], y, "o", mfc="white", mec="black", ms=6, mew=1.2)
            ax.set_xlabel("Sobol index of max log(AFHSM/SM)")
        ax.set_yticks(y)
        ax.set_yticklabels(names, fontsize=8.5)
        h = holds[(claim, scen)]
        ax.set_title(
            f"{claim} / {scen}: holds in {float(h['fraction']) * 100:.0f} % "
            f"[{float(h['ci_low']) * 100:.0f}, {float(h['ci_high']) * 100:.0f}]",
            fontsize=9.5,
        )
        ax.grid(axis="x", alpha=0.3)
    for ax in axes.ravel()[len(pairs) :]:
        ax.set_visible(False)
    bar = plt.Rectangle((0, 0), 1, 1, color="#56B4E9", alpha=0.85)
    sigma = Line2D([], [], ls="none", marker="o", mfc="white", mec="black", ms=6, mew=1.2)
    if morris:
        handles = [
            bar,
            Line2D([], [], ls="none", marker="<", color=_MU_STYLE[-1][1], mec="black", ms=8),
            Line2D([], [], ls="none", marker=">", color=_MU_STYLE[1][1], mec="black", ms=8),
            sigma,
        ]
        labels = [
            "μ*: mean |effect| (bar; 95 % confidence)",
            "μ < 0: the high end of the choice lowers AFHSM/SM (towards the claim)",
            "μ > 0: the high end raises AFHSM/SM (against the claim)",
            "σ: spread of the effects (interactions)",
        ]
    else:
        handles, labels = [bar, sigma], ["ST: total index (bar; 95 % confidence)", "S1: first-order index"]
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1 - 0.55 / fig.get_figheight()), ncol=2,
               frameon=False, fontsize=9)  # fmt: skip
    fig.suptitle(
        "What decides each verdict: influence of each unstated choice on the claim's AFHSM/SM ratio",
        fontsize=11,
        y=1 - 0.1 / fig.get_figheight(),
    )
    fig.tight_layout(rect=(0, 0, 1, 1 - 1.05 / fig.get_figheight()))
    return fig


def plot_sensitivity(results_dir, out) -> Path:
    """Tornado-style panels: per (claim, scenario) the TOP choices by mu* (Morris: bars with their
    95 % confidence, the signed mean mu as a triangle pointing to its sign, sigma as open circles) or
    by ST (Sobol, S1 as open circles), hold fraction in the title; also writes the figure data beside."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .style import save_atomic, style_context

    d = Path(results_dir)
    sens = _rows(d / "sensitivity.csv", ("claim", "scenario", "rank", "choice"))
    hold_rows = _rows(d / "hold_fractions.csv", ("claim", "scenario", "fraction", "ci_low", "ci_high"))
    if not hold_rows:
        raise ValueError(f"{d / 'hold_fractions.csv'}: no rows")
    holds = {(r["claim"], r["scenario"]): r for r in hold_rows}
    with style_context():
        fig = _sensitivity_figure(plt, sens, holds)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_atomic(fig, out, "png")
    plt.close(fig)
    return out


def _flip_cell(f: dict) -> str:
    """A flip point, or a flip band when the verdict changes more than once in range."""
    if f.get("flip_band_low", "") != "":
        n = len(str(f.get("crossings", "")).split())
        return f"band {_fmt_level(f['flip_band_low'])} … {_fmt_level(f['flip_band_high'])} ({n} crossings)"
    return _fmt_level(f["flip_value"]) if f["flip_value"] != "" else "no flip in range"


def by_rule_section(d: Path, joint: dict) -> dict:
    """Each gain rule's hold fractions over the design, side by side (never pooled)
    (``multiverse_by_rule.html.j2``): ``others``, the rules judged at the printed setting only;
    ``rules`` / ``rows`` / ``joint``, the table when two rules or more ran over the design."""
    from ..rules import GAIN_RULES

    p = d / "hold_fractions_by_rule.csv"
    if not p.exists():
        return {"others": [], "rules": None}
    rows = _rows(p)
    rules = list(dict.fromkeys(r["gain_rule"] for r in rows))
    by = joint.get("by_gain_rule") or {}
    others = [GAIN_RULES[r].label for r in by if r not in rules]
    if len(rules) < 2:
        return {"others": others, "rules": None}

    def cell(r):
        if r["n"] in ("0", ""):
            return "undefined everywhere"
        und = f", {r['undefined']} undefined" if int(r["undefined"]) else ""
        return (
            f"{float(r['fraction']) * 100:.1f} % [{float(r['ci_low']) * 100:.1f}, {float(r['ci_high']) * 100:.1f}]"
            f" of {r['n']}{und}"
        )

    keyed = {(r["gain_rule"], r["claim"], r["scenario"]): r for r in rows}
    pairs = list(dict.fromkeys((r["claim"], r["scenario"]) for r in rows))
    return {
        "others": others,
        "rules": [GAIN_RULES[g].label for g in rules],
        "rows": [[c, s, *(cell(keyed[(g, c, s)]) for g in rules)] for c, s in pairs],
        "joint": [
            "—"
            if not (by.get(g) or {}).get("design")
            else f"{by[g]['design']['n_all_hold']} of {by[g]['design']['n_defined']}"
            for g in rules
        ],
    }


def multiverse_section(results_dir) -> dict:
    """The "What decides each verdict" section's data (``multiverse.html.j2``)."""
    d = Path(results_dir)
    joint = json.loads((d / "joint.json").read_text())
    holds = _rows(d / "hold_fractions.csv")
    sens = _rows(d / "sensitivity.csv")
    flips = _rows(d / "flip_points.csv")
    method = joint["method"]
    rows = []
    for h in holds:
        ranked_all = _ranked(sens, h["claim"], h["scenario"])
        ranked = ranked_all[:3]
        order = _clean_order(ranked_all)
        tops = [
            f"{r['choice']}: "
            + (
                f"μ* {float(r['mu_star']):.3g}, σ {float(r['sigma']):.3g}{_clean_text(order, r)}"
                if _influence_key(r) == "mu_star"
                else f"ST {float(r['ST']):.3g} ± {float(r['ST_conf']):.2g}, "
                f"S1 {float(r['S1']):.3g} ± {float(r['S1_conf']):.2g}"
            )
            + f" ({_flip_text(flips, h['claim'], h['scenario'], r['choice'])})"
            for r in ranked
        ]
        rows.append(
            {
                "claim": h["claim"],
                "scenario": h["scenario"],
                "holds": f"{float(h['fraction']) * 100:.1f} % [{float(h['ci_low']) * 100:.1f}, "
                f"{float(h['ci_high']) * 100:.1f}] of {h['n']}"
                + (f" ({h['diverged']} diverged)" if int(h["diverged"]) else ""),
                "tops": tops,
            }
        )
    frows = [
        [
            f["claim"],
            f["scenario"],
            f["choice"],
            _fmt_level(f["default"]),
            "holds" if f["holds_at_default"] == "True" else "fails",
            _flip_cell(f),
        ]
        for f in flips
        if f["flip_value"] != ""
    ]
    from .finding import one_change
    from .specification_curve import BINS as SC_BINS
    from .specification_curve import Y_CLIP_PLOT as SC_CLIP

    oc = one_change(d.parent)  # the shipped variant's one source: the README and first screen say the same
    spec = d / "specification_curve.png"
    png = d / "sensitivity.png"
    return {
        "method": method,
        "morris": str(method).lower() == "morris",
        "n_points": joint["n_points"],
        "fraction": f"{joint['fraction_all_hold'] * 100:.1f}",
        "interval": [f"{x * 100:.1f}" for x in joint["interval"][:2]],
        "interval_method": joint.get("interval_method", "wilson"),
        "note": joint["note"],
        "one_change": oc,
        "spec_clip": f"{SC_CLIP:g}",
        "spec_bins": SC_BINS,
        "by_rule": by_rule_section(d, joint),
        "top": TOP,
        "image": report_image(png) if png.exists() else None,
        "specification_curve": report_image(spec) if spec.exists() else None,
        "rows": rows,
        "flips": frows,
        "n_no_flip": len(flips) - len(frows),
    }


@command("afhsm multiverse-figures")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="afhsm multiverse-figures", description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    check_output(args.out)  # before any rendering, not after it
    plot_sensitivity(args.results, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
