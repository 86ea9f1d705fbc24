"""Report section "What decides each verdict" from ``results/multiverse/``.

``multiverse_section(results_dir)`` -> the section's data (figures as files), which the
template ``multiverse.html.j2`` of :mod:`afhsm.render.html` draws;
``deciding_choice(claim_id, scenario, results_dir)`` -> the most influential choice
of a claim in a scenario, for the headline's "deciding assumption" column;
``afhsm multiverse figure --results DIR --out sensitivity.png`` draws the
influence figure (one panel per comparative claim and scenario).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ...plumbing._cli import command, output
from ...plumbing._io import check_output, read_rows
from ...render.embed import report_image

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


#: a y tick label longer than this breaks after the group ("control." above "membership_input_scale"):
#: the full name stays on the figure, in two lines, so a 30-character name fits a half-width panel at 8 pt
_WRAP_CHARS = 16


def _tick_name(choice: str) -> str:
    """``"control.membership_input_scale"`` -> ``"control.\\nmembership_input_scale"`` (names over
    :data:`_WRAP_CHARS` only; a name without a group is left whole)."""
    group, dot, leaf = choice.partition(".")
    return f"{group}.\n{leaf}" if dot and len(choice) > _WRAP_CHARS else choice


def _sensitivity_figure(plt, sens: list[dict], holds: dict):
    """One part of :func:`plot_sensitivity` (no file written): a panel per (claim, scenario) of
    ``holds``, two columns, drawn :data:`~afhsm.render.style.FIG_WIDTH_IN` wide so that its 8 pt text
    shows at 8 pt in the report's image column (the 14 panels of both scenarios at 11.5 in showed at
    5.9 pt in an 800 px window)."""
    from matplotlib.lines import Line2D

    from ...render.style import FIG_WIDTH_IN

    pairs = list(holds)
    if not pairs:
        raise ValueError("no (claim, scenario) pairs to draw")
    scenarios = list(dict.fromkeys(s for _, s in pairs))
    one_scenario = len(scenarios) == 1
    ncol = 2
    nrow = math.ceil(len(pairs) / ncol)
    spare = nrow * ncol > len(pairs)  # an odd count leaves a slot: the legend goes there
    # tight_layout makes room for the suptitle itself; without a spare slot, the legend above the panels
    head_in = 0.0 if spare else 0.95
    fig, axes = plt.subplots(nrow, ncol, figsize=(FIG_WIDTH_IN, 2.9 * nrow + head_in), squeeze=False)
    morris = bool(sens) and _influence_key(sens[0]) == "mu_star"
    for ax, (claim, scen) in zip(axes.ravel()[: len(pairs)], pairs, strict=True):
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
            ax.plot([float(r["sigma"]) for r in ranked], y, "o", mfc="white", mec="black", ms=5, mew=1.1)
            for yy, r in zip(y, ranked, strict=True):
                mu = float(r["mu"])
                mk, col = _MU_STYLE[-1 if mu < 0 else 1]
                ax.plot(mu, yy, mk, color=col, mec="black", mew=0.8, ms=7, zorder=5)
            ax.axvline(0.0, color="0.3", lw=0.9)
            ax.set_xlabel("Morris index of max ln(AFHSM/SM) (–)", fontsize=9)
        else:
            ax.barh(
                y,
                [float(r["ST"]) for r in ranked],
                xerr=[float(r["ST_conf"]) for r in ranked],
                color="#56B4E9",
                alpha=0.85,
                error_kw={"elinewidth": 1.0, "capsize": 2},
            )
            ax.plot([float(r["S1"]) for r in ranked], y, "o", mfc="white", mec="black", ms=5, mew=1.1)
            ax.set_xlabel("Sobol index of max ln(AFHSM/SM) (–)", fontsize=9)
        ax.set_yticks(y)
        ax.set_yticklabels([_tick_name(n) for n in names], fontsize=8, linespacing=0.95)
        ax.set_ylim(-0.6, max(len(ranked), 1) - 0.4)
        ax.tick_params(axis="both", labelsize=8)
        h = holds[(claim, scen)]
        where = claim if one_scenario else f"{claim} / {scen}"
        ax.set_title(
            f"{where}: holds in {float(h['fraction']) * 100:.0f} % "
            f"[{float(h['ci_low']) * 100:.0f}, {float(h['ci_high']) * 100:.0f}]",
            fontsize=9,
        )
        ax.grid(axis="x", alpha=0.3)
    for ax in axes.ravel()[len(pairs) :]:
        ax.axis("off")
    bar = plt.Rectangle((0, 0), 1, 1, color="#56B4E9", alpha=0.85)
    sigma = Line2D([], [], ls="none", marker="o", mfc="white", mec="black", ms=5, mew=1.1)
    if morris:  # in two columns (filled column-wise): the unsigned pair on the left, the signs on the right
        handles = [
            bar,
            sigma,
            Line2D([], [], ls="none", marker="<", color=_MU_STYLE[-1][1], mec="black", ms=7),
            Line2D([], [], ls="none", marker=">", color=_MU_STYLE[1][1], mec="black", ms=7),
        ]
        labels = [
            "μ*: mean |effect|\n(bar; 95 % confidence)",
            "σ: spread of the effects\n(interactions)",
            "μ < 0: the choice's high end\nlowers AFHSM/SM\n(towards the claim)",
            "μ > 0: the high end raises\nAFHSM/SM\n(against the claim)",
        ]
    else:
        handles, labels = [bar, sigma], ["ST: total index (bar; 95 % confidence)", "S1: first-order index"]
    h_in = fig.get_figheight()
    if spare:
        axes.ravel()[-1].legend(handles, labels, loc="center", frameon=False, fontsize=8.5, labelspacing=1.0)
    else:
        fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1 - 0.5 / h_in), ncol=2,
                   frameon=False, fontsize=8.5, columnspacing=1.5, handletextpad=0.5)  # fmt: skip
    what = f"scenario {scenarios[0]}" if one_scenario else "each claim"
    fig.suptitle(
        f"What decides each verdict, {what}:\ninfluence of each unstated choice on the claim's AFHSM/SM ratio",
        fontsize=10,
        y=1 - 0.04 / h_in,
    )
    for _ in range(2):  # a second pass: the first one's panel widths move the centred x labels
        fig.tight_layout(rect=(0, 0, 1, 1 - head_in / h_in), h_pad=0.8, w_pad=1.0)
    return fig


#: the paper's scenario numbers (Sec 4.3.1, 4.3.2): the sensitivity figure's parts go in this order
_PAPER_ORDER = {"triangle": 1, "convex": 2}


def part_order(scenarios) -> list[str]:
    """The scenarios of the sensitivity figure's parts, first part first: the paper's order, then by
    name.  One rule for the renderer, the report and the pipeline's declared outputs, whatever order
    a configuration or the claims list them in."""
    return sorted(dict.fromkeys(scenarios), key=lambda s: (_PAPER_ORDER.get(s, len(_PAPER_ORDER) + 1), s))


def part_path(out, scenario: str, first: bool) -> Path:
    """Where the part of one scenario goes: ``out`` itself for the first scenario (the report's
    embed and outside readers keep ``sensitivity.png``), ``sensitivity_<scenario>.png`` beside it
    for each later one."""
    out = Path(out)
    return out if first else out.with_name(f"{out.stem}_{scenario}{out.suffix}")


def plot_sensitivity(results_dir, out) -> list[Path]:
    """Tornado-style panels: per (claim, scenario) the TOP choices by mu* (Morris: bars with their
    95 % confidence, the signed mean mu as a triangle pointing to its sign, sigma as open circles) or
    by ST (Sobol, S1 as open circles), hold fraction in the title; one figure per scenario (seven
    panels each, readable at the report's column), the first at ``out`` and each later one at
    :func:`part_path`; also writes each figure's data beside it. Returns the paths, first first."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ...render.style import save_atomic, style_context

    d = Path(results_dir)
    sens = _rows(d / "sensitivity.csv", ("claim", "scenario", "rank", "choice"))
    hold_rows = _rows(d / "hold_fractions.csv", ("claim", "scenario", "fraction", "ci_low", "ci_high"))
    if not hold_rows:
        raise ValueError(f"{d / 'hold_fractions.csv'}: no rows")
    holds = {(r["claim"], r["scenario"]): r for r in hold_rows}
    scenarios = part_order(s for _, s in holds)
    paths = []
    for k, scen in enumerate(scenarios):
        path = part_path(out, scen, k == 0)
        path.parent.mkdir(parents=True, exist_ok=True)
        with style_context():
            fig = _sensitivity_figure(plt, sens, {key: h for key, h in holds.items() if key[1] == scen})
        save_atomic(fig, path, "png")
        plt.close(fig)
        paths.append(path)
    return paths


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
    from ...plumbing.rules import GAIN_RULES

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
    scenarios = part_order(h["scenario"] for h in holds)  # the parts of plot_sensitivity
    more = [(s, part_path(png, s, False)) for s in scenarios[1:]]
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
        "first_scenario": scenarios[0] if scenarios else "",
        "more_images": [{"scenario": s, "image": report_image(p)} for s, p in more if p.exists()],
        "specification_curve": report_image(spec) if spec.exists() else None,
        "rows": rows,
        "flips": frows,
        "n_no_flip": len(flips) - len(frows),
    }


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm multiverse figure``."""
    ap = argparse.ArgumentParser(prog="afhsm multiverse figure", description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True, help="results/multiverse")
    output(ap, "--out", required=True, help="output PNG (one per scenario part: its name + _<part>)")
    return ap


@command("afhsm multiverse figure")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before any rendering, not after it
    plot_sensitivity(args.results, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
