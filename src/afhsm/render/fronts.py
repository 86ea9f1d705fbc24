"""Figures of the error-versus-effort fronts: ``figures/fronts_{scenario}.png``.

    afhsm fronts-figure --runs results/fronts/runs.csv --summary results/tables/summary.csv \\
        --scenario triangle --png figures/fronts_triangle.png

Four (effort, error) pairs named by the claims, log-log: every AFHSM setting
(gamma x eta) as faint dots, each controller's Pareto front (lower-left is better)
as a staircase, the baselines' fronts for context, and the paper-default runs (the
fair gain rule of ``summary.csv``) as large black marks.  SM and AFHSM keep the colours,
line styles and markers of every figure (:data:`afhsm.render.style.CONTROLLER_STYLE`); the
baselines are grey, told apart by line style and marker.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from .._cli import command
from .._io import check_output
from ..study.fronts import finite_points, pareto, read_runs
from .style import CONTROLLER_STYLE as _CS

__all__ = ["PANELS", "render", "main"]

#: (effort metric, error metric, effort label, error label)
PANELS = (
    ("tau_rms_x", "rmse_x", "RMS τ_x (N)", "RMS x error (m)"),
    ("energy", "rmse_y", "control energy ∫‖τ_wheel‖²dt (N² m² s)", "RMS y error (m)"),
    ("tau_rms_theta", "rmse_theta", "RMS τ_θ (N m)", "RMS heading error (rad)"),
    ("tv_x", "maxss_pos", "total variation of τ_x (N)", "max position error after the transient (m)"),
)
STYLE = {
    "sm": {**_CS["sm"], "label": "SM front"},
    "afhsm": {**_CS["afhsm"], "label": "AFHSM front (γ × η)"},
    "sm_tanh": {"color": "0.6", "ls": ":", "marker": "^", "label": "boundary-layer SM"},
    "sta": {"color": "0.6", "ls": "-.", "marker": "D", "label": "super-twisting"},
    "ct_lqr": {"color": "0.3", "ls": "none", "marker": "X", "label": "computed torque + LQR"},
}


def _summary(path) -> dict:
    with open(path, newline="", encoding="utf-8") as fh:
        return {(r["scenario"], r["controller"]): r for r in csv.DictReader(fh)}


def render(rows, scenario: str, summary: dict | None = None, plant_draws: int = 0):
    """The Matplotlib figure of one scenario's fronts (no file written).

    ``plant_draws`` > 0: the fronts are each setting's worst case over that many plants
    drawn in the box (config ``fronts.plant_draws``), while the paper-default marks are
    the headline runs on the one design plant; the title and legend say so.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from .style import style_context

    mine = [r for r in rows if r["scenario"] == scenario]
    fronts_drawn: dict = {}
    with style_context():
        fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
        for ax, (fm, em, fl, el) in zip(axes.flat, PANELS, strict=True):
            pts = finite_points(mine, "afhsm", fm, em)
            ax.plot(
                *zip(*pts, strict=True), ls="none", marker=".", ms=3, color="0.75", label="AFHSM settings", zorder=1
            )
            for ctl, st in STYLE.items():
                front = pareto(finite_points(mine, ctl, fm, em))
                if not front:
                    continue
                x, y = zip(*front, strict=True)
                ax.step(
                    x,
                    y,
                    where="post",
                    color=st["color"],
                    ls=st["ls"],
                    lw=1.8 if ctl in ("sm", "afhsm") else 1.0,
                    zorder=3 if ctl in ("sm", "afhsm") else 2,
                )
                mfc = st.get("mfc", "white")
                ax.plot(
                    x,
                    y,
                    ls="none",
                    marker=st["marker"],
                    ms=5,
                    color=st["color"],
                    mfc=mfc,
                    mec="0.15" if mfc not in ("white",) and ctl in ("sm", "afhsm") else st["color"],
                    zorder=4,
                )
                if ax is axes.flat[0]:  # the legend shows line and marker together (not drawn in the axes)
                    fronts_drawn[st["label"]] = Line2D(
                        [], [], color=st["color"], ls=st["ls"], marker=st["marker"], ms=5, mfc=mfc,
                        lw=1.8 if ctl in ("sm", "afhsm") else 1.0,
                    )  # fmt: skip
            for ctl, mk in (("sm", "*"), ("afhsm", "P")):
                r = (summary or {}).get((scenario, ctl))
                if r:
                    ax.plot(
                        float(r[fm]),
                        float(r[em]),
                        marker=mk,
                        ms=13,
                        color="black",
                        mfc="white" if ctl == "afhsm" else "black",
                        ls="none",
                        label=f"{ctl.upper()} paper default (fair rule"
                        + (", design plant only)" if plant_draws else ")"),
                        zorder=5,
                    )
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(fl)
            ax.set_ylabel(el)
            ax.set_title(f"{em} against {fm}")
        handles, labels = axes.flat[0].get_legend_handles_labels()
        handles[1:1], labels[1:1] = list(fronts_drawn.values()), list(fronts_drawn)  # after "AFHSM settings"
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=9, frameon=False)
        fig.suptitle(
            f"{scenario}: error against effort over each controller's own tuning (lower left is better)\n"
            "γ = scale × SM's fair γ on one grid; AFHSM also over η; no gain rule decides these fronts"
            + (
                f"\nevery setting's worst case over {plant_draws} plants drawn in the uncertainty box"
                if plant_draws
                else ""
            )
        )
        fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


@command("afhsm fronts-figure")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm fronts-figure", description="Reads the fronts runs; draws one scenario's figure."
    )
    ap.add_argument("--runs", required=True, help="results/fronts/runs.csv")
    ap.add_argument("--summary", default=None, help="summary.csv: marks the paper-default runs")
    ap.add_argument("--scenario", required=True)
    ap.add_argument(
        "--plant-draws", type=int, default=0, help="fronts.plant_draws of the run (the fronts are worst cases)"
    )
    ap.add_argument("--png", required=True)
    args = ap.parse_args(argv)
    check_output(args.png)  # before any rendering, not after it
    rows = read_runs([args.runs])
    if not any(r["scenario"] == args.scenario for r in rows):
        raise ValueError(f"{args.runs}: no runs of scenario {args.scenario!r}")
    summary = _summary(args.summary) if args.summary else None
    from .style import save_atomic

    save_atomic(render(rows, args.scenario, summary, args.plant_draws), Path(args.png), "png")
    print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
