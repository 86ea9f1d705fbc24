"""Figure and report fragment of the estimator diagnostics (:mod:`afhsm.study.estimator.runs`).

``estimator_figure`` draws one scenario from the ``{scenario}.npz`` that
:func:`afhsm.study.estimator.runs.run_diagnostics` writes (10 ms bins of the 1 kHz signals);
``estimator_section`` gathers the report section's data from the CSV tables (the template
``estimator.html.j2`` of :mod:`afhsm.render.html` draws it).

    afhsm estimator figure --data results/estimator/triangle.npz --out results/estimator/triangle.png
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from ...plumbing._cli import command, output
from ...plumbing._io import check_output, reading
from .runs import AXES, CLAIM_METRICS, UNITS, VARIANTS, scenario_order

__all__ = ["estimator_figure", "load_figure_data", "estimator_section", "main"]


# ----------------------------------------------------------------------------- figure
def _load_fig(path) -> tuple[dict, dict]:
    with reading(path, "estimator figure data (NPZ of afhsm estimator run)"):
        d = np.load(path)
        meta = json.loads(str(d["meta"]))
        data = {
            lab: {k.split("__")[-1]: d[k] for k in d.files if k.startswith(lab.replace("/", "__") + "__")}
            for lab in meta["labels"]
        }
    return meta, data


def estimator_figure(data_path, path) -> Path:
    """lambda_hat against lambda_o per axis (left) and Eq (55) on the faced gap (right), one scenario."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ...render.style import save_atomic, style_context

    meta, data = _load_fig(data_path)
    with style_context():
        fig = _draw_estimator_figure(plt, meta, data)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_atomic(fig, path, "png")
    plt.close(fig)
    return path


def load_figure_data(data_path) -> tuple[dict, dict]:
    """``(meta, {run label: {signal: array}})`` of a ``{scenario}.npz`` written by :func:`run_diagnostics`."""
    return _load_fig(data_path)


#: the two membership variants of the AFHSM re-runs: colour, line style, width (the thinner on top)
_VARIANT = {
    "afhsm/none": {"color": "#0072B2", "ls": "-", "lw": 2.2, "zorder": 3, "name": "paper's memberships"},
    "afhsm/error_scale": {"color": "#D55E00", "ls": "--", "lw": 1.3, "zorder": 4, "name": "input-scaled memberships"},
}


def _draw_estimator_figure(plt, meta, data):
    sc = meta["scenario"]
    paper, scaled = data["afhsm/none"], data["afhsm/error_scale"]
    t = paper["t"]
    from ...render.style import FIG_WIDTH_IN

    # the report column's width (style.FIG_WIDTH_IN); legends above each column, labels in mathtext
    fig, axes = plt.subplots(3, 2, figsize=(FIG_WIDTH_IN, 10.8), sharex=True)
    names = ("x", "y", "θ")
    sub = ("x", "y", r"\theta")
    for i in range(3):
        ax = axes[i, 0]
        ax.fill_between(
            t,
            paper["lambda_o_min"][:, i],
            paper["lambda_o_max"][:, i],
            color="0.8",
            lw=0,
            label="$\\lambda_o$ envelope (10 ms min–max\nof 1 kHz; clipped)",
        )
        ax.plot(
            t,
            paper["lambda_o_mov"][:, i],
            color="k",
            lw=1.0,
            zorder=2,
            label=f"$\\lambda_o$, {meta['moving_mean_s']:g} s moving mean (1 kHz)",
        )
        for lab, d in (("afhsm/none", paper), ("afhsm/error_scale", scaled)):
            st = _VARIANT[lab]
            ax.plot(
                d["t"],
                d["lambda_hat"][:, i],
                color=st["color"],
                ls=st["ls"],
                lw=st["lw"],
                zorder=st["zorder"],
                label=f"$\\hat\\lambda$, {st['name']}",
            )
        ax.plot(
            t,
            paper["integral"][:, i],
            color="#009E73",
            lw=1.3,
            ls=":",
            zorder=5,
            label=r"$\eta|\bar\psi|^2\int S_2\,dt$ (integral action)",
        )
        lo, hi = np.percentile(paper["lambda_o_mov"][:, i], [0.5, 99.5])
        both = np.concatenate([paper["lambda_hat"][:, i], scaled["lambda_hat"][:, i], [lo, hi]])
        pad = 0.15 * (both.max() - both.min() + 1e-9)
        ax.set_ylim(both.min() - pad, both.max() + pad)
        ax.set_ylabel(f"{names[i]}: {UNITS[i]}")
        ax.grid(alpha=0.3)
        ax = axes[i, 1]
        for lab in ("afhsm/none", "afhsm/error_scale"):
            d, st = data[lab], _VARIANT[lab]
            ax.plot(
                d["t"],
                d["gap_max"][:, i],
                color=st["color"],
                ls=st["ls"],
                lw=st["lw"] - 0.6,
                zorder=st["zorder"],
                label=f"$|\\lambda_o - \\hat\\lambda|$, {st['name']}",
            )
        ax.axhline(paper["gamma"][i], color="k", ls="-.", lw=1.2, label=r"$\gamma$ (the switching gain)")
        ax.text(
            0.01,
            paper["gamma"][i],
            f"$\\gamma_{{{sub[i]}}}$ = {paper['gamma'][i]:.3g}",
            transform=ax.get_yaxis_transform(),
            ha="left",
            va="bottom",
            fontsize=8.5,
        )
        for v in meta["intervals"]:
            if v["controller"] == "afhsm/none" and v["axis"] == AXES[i]:
                ax.axvspan(v["t0"], max(v["t1"], v["t0"] + 0.2), color="#CC79A7", alpha=0.3, lw=0)
        ax.axvspan(np.nan, np.nan, color="#CC79A7", alpha=0.3, label="Eq (55) fails\n(paper's memberships)")
        ax.set_ylim(0.0, 1.25 * max(paper["gamma"][i], paper["gap_max"][:, i].max()))
        ax.set_ylabel(f"{names[i]}: {UNITS[i]}")
        ax.grid(alpha=0.3)
    for col, title in enumerate(
        (
            "Fuzzy estimate $\\hat\\lambda$ against\nthe lumped uncertainty $\\lambda_o$",
            "Eq (55) on what the controller faces:\n"
            r"$\gamma > |\lambda_o - \hat\lambda|$ (10 ms max of 1 kHz)",
        )
    ):
        # the column's title heads its legend, both above the panel (a title above a legend of
        # fixed offset overlapped it once the title took two lines)
        h, lab = axes[0, col].get_legend_handles_labels()
        axes[0, col].legend(
            h,
            lab,
            title=title,
            title_fontsize=10,
            alignment="left",
            fontsize=8.5,
            loc="lower left",
            bbox_to_anchor=(0.0, 1.02),
            ncol=1,
            frameon=False,
            borderaxespad=0,
        )
    for ax in axes[-1]:
        ax.set_xlabel("Time (s)")
    fig.suptitle(f"{sc}, AFHSM: estimator diagnostics\n(an addition to the paper's figures)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.985))
    return fig


# ----------------------------------------------------------------------------- report fragment
def _read_csv(path) -> list[dict]:
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _f(v, fmt=".3g") -> str:
    try:
        return format(float(v), fmt)
    except (TypeError, ValueError):
        return str(v)


#: number formats of the report tables (default 3 significant figures)
_FORMATS = {"t0": ".2f", "t1": ".2f", "n_fail": ".0f", "n_intervals": ".0f", "status": ".0f"}


def _cell(r: dict, c: str) -> str:
    if c in ("scenario", "variant", "axis", "controller"):
        return str(r[c])
    return _f(r[c], _FORMATS.get(c, ".3g"))


def _table(rows, cols, heads=None) -> dict:
    """A table's data for the ``table`` macro: ``heads`` (default ``cols``) over the formatted cells."""
    return {"head": heads or cols, "rows": [[_cell(r, c) for c in cols] for r in rows]}


RUN_HEADS = [
    "scenario",
    "memberships",
    "status",
    "max relative activation spread",
    "the same after the transient",
    "RMS e_x (m)",
    "RMS e_y (m)",
    "RMS e_θ (rad)",
    "energy ∫‖τ_wheel‖² dt (N² m² s)",
    "TV τ_x (N)",
    "TV τ_y (N)",
    "TV τ_θ (N m)",
]
EST_HEADS = [
    "scenario",
    "memberships",
    "axis",
    "Λ*_i (each entry)",
    "λ̂_i(T)",
    "‖Λ_i(T)‖ / ‖Λ*_i‖",
    "Λ_i(T)·Λ*_i / ‖Λ*_i‖²",
    "mean λ_o,i",
    "λ̂_i(T) / mean λ_o,i",
    "max |λ̂_i − η|ψ̄|²∫S2_i| / max |λ̂_i|",
]
EQ_HEADS = [
    "scenario",
    "run",
    "axis",
    "γ_i",
    "share γ_i > |λ_o,i − λ̂_i|",
    "the same after the transient",
    "share γ_i > |e_d,i| (printed Eq 55)",
    "max |λ_o,i − λ̂_i|",
    "max |e_d,i|",
    "failure intervals",
    "min B_ii",
    "max B_ii",
    "max Σ_j≠i |B_ij|",
]


def _scaling_effect(runs: list[dict], est: list[dict]) -> str:
    """One sentence per scenario: what the input scaling changed (from the tables)."""
    out, worst_all = [], 0.0
    for sc in dict.fromkeys(r["scenario"] for r in runs):
        a = {r["variant"]: r for r in runs if r["scenario"] == sc and r["controller"] == "afhsm"}
        if set(a) != set(VARIANTS):
            continue
        rel = {
            m: abs(float(a["error_scale"][m]) / float(a["none"][m]) - 1.0)
            for m in CLAIM_METRICS
            if float(a["none"][m]) != 0.0
        }
        worst = max(rel, key=rel.get)
        worst_all = max(worst_all, rel[worst])
        fr = {
            v: ", ".join(
                f"{float(r['frac_Lambda_star_projection']):.2f}"
                for r in est
                if r["scenario"] == sc and r["variant"] == v
            )
            for v in VARIANTS
        }
        out.append(
            f"{sc}: the largest relative activation spread after the transient rises from "
            f"{float(a['none']['rel_spread_max_after_transient']):.3g} to "
            f"{float(a['error_scale']['rel_spread_max_after_transient']):.3g}; the claim metrics change by "
            f"at most {100 * rel[worst]:.2g} % ({worst}); the projection fraction of Λ* reached (x, y, θ) "
            f"goes from ({fr['none']}) to ({fr['error_scale']})."
        )
    if not out:
        return ""
    if worst_all < 0.05:
        verdict = (
            " The rules now discriminate, but Λ still learns at the rate ηψS2 and the sliding mode itself "
            "keeps S2 small: the estimate stays far from Λ*, and no claim metric moves by 5 % or more."
        )
    else:
        verdict = f" The scaling moves a claim metric by {100 * worst_all:.2g} %: the rule base matters here."
    return " ".join(out) + verdict


def estimator_section(cfg: dict, results) -> dict:
    """The section's data (``estimator.html.j2``): estimator diagnostics, input scaling, Eq (55)
    on the faced gap.

    Reads ``results/tables/estimator*.csv``, ``results/robustness/eq55*.csv`` and the
    figures ``results/estimator/{scenario}.png`` (the report embeds them).
    """
    from ...render.embed import report_image

    results = Path(results)
    est = _read_csv(results / "tables" / "estimator.csv")
    runs = _read_csv(results / "tables" / "estimator_runs.csv")
    eq55 = _read_csv(results / "robustness" / "eq55.csv")
    iv = _read_csv(results / "robustness" / "eq55_intervals.csv")
    ctl = cfg["control"]
    eta = float(ctl["adaptation_rate"])
    figs = []
    for sc in scenario_order(cfg):
        p = results / "estimator" / f"{sc}.png"
        if p.exists():
            figs.append({"image": report_image(p, f"estimator diagnostics {sc}"), "scenario": sc})
    gains = sorted({float(r["integral_gain"]) for r in runs if r.get("integral_gain")})
    ia = [float(r["integral_action_rel_error"]) for r in est if r["variant"] == "none"]
    run_cols = ["scenario", "variant", "status", "rel_spread_max", "rel_spread_max_after_transient", *CLAIM_METRICS]
    afr = [r for r in runs if r["controller"] == "afhsm"] + [r for r in runs if r["controller"] == "sm"]
    for r in afr:
        if r["controller"] == "sm":
            r.update({"variant": "SM (reference)", "rel_spread_max": "–", "rel_spread_max_after_transient": "–"})
    est_cols = [
        "scenario",
        "variant",
        "axis",
        "lambda_star",
        "lambda_hat_end",
        "frac_Lambda_star_norm",
        "frac_Lambda_star_projection",
        "lambda_o_mean",
        "frac_lambda_o_mean",
        "integral_action_rel_error",
    ]
    eq_cols = [
        "scenario",
        "controller",
        "axis",
        "gamma",
        "share_faced",
        "share_faced_after_transient",
        "share_e_d",
        "max_gap",
        "max_abs_e_d",
        "n_intervals",
        "B_diag_min",
        "B_diag_max",
        "B_offdiag_max",
    ]
    return {
        "figures": figs,
        "gains": ", ".join(f"{g:.3g}" for g in gains),
        "eta": f"{eta:g}",
        "integral_error": f"{100 * max(ia):.2g}",
        "scale": ", ".join(f"{v:g}" for v in ctl["membership_input_scale"]),
        "runs": _table(afr, run_cols, RUN_HEADS),
        "estimates": _table(est, est_cols, EST_HEADS),
        "effect": _scaling_effect(runs, est),
        "B_diag": (
            f"{min(float(r['B_diag_min']) for r in eq55):.3g}",
            f"{max(float(r['B_diag_max']) for r in eq55):.3g}",
        ),
        "B_offdiag": f"{max(float(r['B_offdiag_max']) for r in eq55):.3g}",
        "eq55": _table(eq55, eq_cols, EQ_HEADS),
        "merge_gap": f"{float(cfg['estimator']['eq55_merge_gap_s']):g}",
        "intervals": (
            _table(
                iv,
                ["scenario", "controller", "axis", "t0", "t1", "peak_excess", "n_fail"],
                ["scenario", "run", "axis", "t0 (s)", "t1 (s)", "peak excess", "failing steps"],
            )
            if iv
            else None
        ),
    }


# ----------------------------------------------------------------------------- CLI
def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm estimator figure``."""
    ap = argparse.ArgumentParser(
        prog="afhsm estimator figure",
        description="Draw one scenario's estimator figure: reads its NPZ (afhsm estimator run), writes the PNG.",
    )
    ap.add_argument("--data", required=True, help="{scenario}.npz of afhsm estimator run")
    output(ap, "--out", required=True, help="output PNG")
    return ap


@command("afhsm estimator figure")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before any rendering, not after it
    estimator_figure(args.data, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
