"""Figure of the control-rate study: ``figures/control_rate.png``.

    afhsm control-rate figure --table results/tables/control_rate.csv --out figures/control_rate.png

Both controllers' position and heading RMS errors and the x-torque total
variation against the control rate (log-log), one row per scenario, with the
dt slope of each line (:func:`afhsm.study.control_rate.runs.slopes`) in its legend.  The
rate is a physical setting of the sampled-data controllers: SM's errors fall
like dt (slope 1) because its discrete sliding band scales with dt.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ...plumbing._cli import command, output
from ...plumbing._io import check_output
from ...render.embed import report_image as image
from ...render.style import CONTROLLER_STYLE
from .runs import read_rows, slopes

__all__ = ["PANELS", "render", "main"]

#: (metric, axis label) of the columns
PANELS = (
    ("rmse_x", "RMS x error (m)"),
    ("rmse_y", "RMS y error (m)"),
    ("rmse_theta", "RMS heading error (rad)"),
    ("tv_x", r"total variation of $\tau_x$ (N)"),
)
#: the controllers as in every figure (afhsm.render.style.CONTROLLER_STYLE): colour, grey value, line
#: style and marker tell them apart
STYLE = {c: {k: st[k] for k in ("color", "ls", "marker", "mfc", "label")} for c, st in CONTROLLER_STYLE.items()}


def render(rows, default_rate: float | None = None):
    """The Matplotlib figure of the study's rows (no file written)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    from ...render.style import FIG_WIDTH_IN, decade_ticks, style_context

    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    fits = slopes(rows)
    with style_context():
        # two panels across the report's column (style.FIG_WIDTH_IN): a scenario's four metrics in
        # two rows, the scenarios one under the other
        per_row = 2
        n_rows = -(-len(PANELS) // per_row)
        fig, axes = plt.subplots(
            n_rows * len(scenarios), per_row, figsize=(FIG_WIDTH_IN, 3.5 * n_rows * len(scenarios) + 1.0), squeeze=False
        )
        for i, sc in enumerate(scenarios):
            for j, (m, label) in enumerate(PANELS):
                ax = axes[i * n_rows + j // per_row][j % per_row]
                for ctl, st in STYLE.items():
                    mine = sorted(
                        (r for r in rows if r["scenario"] == sc and r["controller"] == ctl), key=lambda r: r["rate_hz"]
                    )
                    if not mine:
                        continue
                    s = fits.get((sc, ctl, m))
                    slope = f" (dt slope {s:.2f})" if s is not None else ""
                    ax.plot(
                        [r["rate_hz"] for r in mine],
                        [r[m] for r in mine],
                        color=st["color"],
                        ls=st["ls"],
                        lw=2.2 if ctl == "sm" else 1.3,  # the wider SM below, AFHSM on top: both show
                        marker=st["marker"],
                        ms=6,
                        mfc=st["mfc"],
                        mec=st["color"] if st["mfc"] == "white" else "0.15",
                        zorder=2 if ctl == "sm" else 3,
                        label=st["label"] + slope,
                    )
                if default_rate:
                    ax.axvline(default_rate, color="0.7", lw=0.8, ls=":", zorder=0)
                ax.set_xscale("log")
                ax.set_yscale("log")
                rates = sorted({r["rate_hz"] for r in rows})
                ax.xaxis.set_major_locator(FixedLocator(rates))
                ax.xaxis.set_minor_locator(NullLocator())
                ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v / 1000:g}k" if v >= 1000 else f"{v:g}"))
                decade_ticks(ax.yaxis, *ax.get_ylim())
                ax.set_xlabel("control rate (Hz)")
                ax.set_ylabel(label)
                ax.set_title(f"{sc}: {label.split(' (')[0]}", fontsize=9.5)
                # below the panel: inside, it covered data
                ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.25), fontsize=8, frameon=False)
        fig.suptitle(
            "Errors and effort against the control rate\n(fair gains fixed; dotted line: the configured rate)\n"
            "The rate defines the sampled-data controller:\na physical choice, not a numerical tolerance"
        )
        fig.tight_layout(rect=(0, 0, 1, 0.985))
    return fig


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm control-rate figure``."""
    ap = argparse.ArgumentParser(
        prog="afhsm control-rate figure",
        description="Reads results/tables/control_rate.csv; draws the control-rate figure (PNG + data summary).",
    )
    ap.add_argument("--table", required=True, help="control_rate.csv of afhsm control-rate run")
    output(ap, "--out", required=True, help="output PNG (figures/control_rate.png)")
    ap.add_argument(
        "--config",
        default=None,
        help="YAML config whose control.rate_hz is marked (default: $AFHSM_CONFIG, else config/config.yaml)",
    )
    return ap


@command("afhsm control-rate figure")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before any rendering, not after it
    from ...config import resolve_config

    rate = float(resolve_config(args.config)["control"]["rate_hz"])
    rows = read_rows(args.table)
    if not rows:
        raise ValueError(f"{args.table}: no rows")
    from ...render.style import save_atomic

    fig = render(rows, rate)
    save_atomic(fig, Path(args.out), "png")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


# ------------------------------------------------------------ the report's section
def control_rate_section(results: Path, figdir: Path) -> dict | None:
    """The control-rate study: a physical choice, with each controller's dt slope."""
    path = results / "tables" / "control_rate.csv"
    if not path.is_file():
        return None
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
