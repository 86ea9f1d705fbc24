"""Specification curves of the multiverse: ``results/multiverse/specification_curve.png``.

    afhsm multiverse specification-curve --results results/multiverse --out results/multiverse/specification_curve.png

One panel per comparative claim and scenario (Simonsohn, Simmons and Nelson 2020):
every design point sorted by the claim's response max_k ln(AFHSM/SM)_k (natural log;
the claim holds below 0), coloured and shaped by its verdict, the y axis clipped to
+-:data:`Y_CLIP_PLOT` (points beyond are drawn at the edge and counted in the panel), and
beneath it the level of the claim's three most influential choices (the sensitivity
ranking), binned into :data:`BINS` bins of the sorted points (the mean level per bin), as
a grey band from the low (white) to the high (black) end of each choice's declared range.  So the
figure shows at a glance how much of the design supports the claim and which
choices sort the points that do from those that do not.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ...plumbing._cli import command, output
from ...plumbing._io import check_output, read_rows

__all__ = ["render", "main"]

#: verdict -> (marker, colour, label): Okabe-Ito colours, and shapes that tell them apart in greyscale
MARKS = {
    "holds": ("v", "#0072B2", "holds (reproduced)"),
    "fails": ("^", "#E69F00", "does not hold"),
    "tie": ("o", "#999999", "tie (inconclusive)"),
    "diverged": ("X", "#CC79A7", "a run diverged"),
}
TOP = 3
#: y clip, natural log: ln(AFHSM/SM) = +-1.5 is a ratio of 4.5 either way, well past every verdict's
#: tie band, so the points near 0 (where verdicts flip) get the axis instead of the +4..+6 tail
Y_CLIP_PLOT = 1.5
#: bins of the sorted points in the choice strips (a strip of 520 one-point columns reads as noise)
BINS = 40
#: the width the figure is drawn for: 8 in shown at 760 CSS px keeps 8.5 pt text above 8 pt
FIG_WIDTH_IN = 8.0


#: the columns each input of :func:`render` needs
NEED = {
    "verdicts.csv": ("claim", "scenario", "status", "holds", "y", "point"),
    "design.csv": ("point",),
    "sensitivity.csv": ("claim", "scenario", "rank", "choice"),
}


def _rows(path) -> list[dict]:
    return read_rows(path, NEED.get(Path(path).name, ()), "multiverse table")


def _kind(v: dict) -> str:
    if v["status"].startswith("diverged"):
        return "diverged"
    if v["status"] == "inconclusive":
        return "tie"
    return "holds" if v["holds"] == "True" else "fails"


def render(verdicts: list[dict], design: list[dict], sens: list[dict]):
    """The Matplotlib figure (no file written)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ...render.style import style_context

    u = {int(r["point"]): r for r in design}
    pairs = list(dict.fromkeys((v["claim"], v["scenario"]) for v in verdicts))
    ncol = 2
    nrow = -(-len(pairs) // ncol)
    with style_context():
        height = 2.9 * nrow + 1.1
        fig = plt.figure(figsize=(FIG_WIDTH_IN, height))
        outer = fig.add_gridspec(
            nrow, ncol, hspace=0.42, wspace=0.72, top=1 - 1.1 / height, bottom=0.3 / height, left=0.205, right=0.985
        )
        for k, (claim, sc) in enumerate(pairs):
            inner = outer[k // ncol, k % ncol].subgridspec(2, 1, height_ratios=(3, 1.2), hspace=0.08)
            ax, axc = fig.add_subplot(inner[0]), fig.add_subplot(inner[1])
            mine = sorted(
                (v for v in verdicts if v["claim"] == claim and v["scenario"] == sc), key=lambda v: float(v["y"])
            )
            x = np.arange(len(mine))
            y_raw = np.array([float(v["y"]) for v in mine])
            y = np.clip(y_raw, -Y_CLIP_PLOT, Y_CLIP_PLOT)
            n_out = int(np.sum(np.abs(y_raw) > Y_CLIP_PLOT))
            kinds = [_kind(v) for v in mine]
            for kind, (mk, col, label) in MARKS.items():
                sel = [i for i, kd in enumerate(kinds) if kd == kind]
                if sel:
                    ax.scatter(x[sel], y[sel], marker=mk, s=10, c=col, linewidths=0, label=f"{label} ({len(sel)})")
            ax.axhline(0.0, color="0.3", lw=0.8, ls="--")
            ax.set_ylim(-Y_CLIP_PLOT * 1.08, Y_CLIP_PLOT * 1.08)
            n_hold = kinds.count("holds")
            ax.set_title(f"{claim} / {sc}: {n_hold} of {len(mine)} hold", fontsize=9)
            ax.set_ylabel(f"max ln(AFHSM/SM)\nclipped to ±{Y_CLIP_PLOT:g}", fontsize=8.5)
            ax.tick_params(labelsize=8.5)
            ax.set_xticks([])
            ax.set_xlim(-0.5, len(mine) - 0.5)
            if n_out:
                ax.text(0.99, 0.03, f"{n_out} beyond ±{Y_CLIP_PLOT:g}, at the edge", transform=ax.transAxes,
                        ha="right", va="bottom", fontsize=8.5)  # fmt: skip
            if k == 0:
                ax.legend(
                    fontsize=8.5,
                    loc="lower left",
                    bbox_to_anchor=(0.0, 1.22),
                    ncol=4,
                    frameon=False,
                    markerscale=1.6,
                    handletextpad=0.2,
                    columnspacing=0.8,
                )
            top = [
                r["choice"]
                for r in sorted(
                    (r for r in sens if r["claim"] == claim and r["scenario"] == sc), key=lambda r: int(r["rank"])
                )
            ][:TOP]
            img = np.array([[float(u[int(v["point"])][f"u:{c}"]) for v in mine] for c in top])
            edges = np.linspace(0, len(mine), min(BINS, max(len(mine), 1)) + 1).astype(int)
            binned = np.array(
                [
                    [row[a:b].mean() if b > a else np.nan for a, b in zip(edges[:-1], edges[1:], strict=True)]
                    for row in img
                ]
            ).reshape(len(top), -1)
            axc.imshow(
                binned,
                aspect="auto",
                cmap="Greys",
                vmin=0,
                vmax=1,
                interpolation="nearest",
                extent=(-0.5, len(mine) - 0.5, len(top) - 0.5, -0.5),
            )
            axc.set_yticks(range(len(top)))
            axc.set_yticklabels([c.split(".")[-1] for c in top], fontsize=8.5)
            axc.set_xlabel(f"design points, sorted ({len(edges) - 1} bins)", fontsize=8.5)
            axc.set_xticks([])
        fig.suptitle(
            "Specification curves: design points sorted by the claim's response, coloured by verdict\n"
            "(below the dashed line the claim holds); strips: mean level of the 3 most influential\n"
            "choices per bin (white: low end of the declared range, black: high end)",
            fontsize=9.5,
            y=1 - 0.05 / height,
            va="top",
        )
    return fig


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm multiverse specification-curve``."""
    ap = argparse.ArgumentParser(
        prog="afhsm multiverse specification-curve",
        description="Reads the multiverse's verdicts, design and sensitivity; draws the specification curves.",
    )
    ap.add_argument("--results", required=True, help="results/multiverse")
    output(ap, "--out", required=True, help="output PNG")
    return ap


@command("afhsm multiverse specification-curve")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before any rendering, not after it
    d = Path(args.results)
    verdicts, design, sens = (_rows(d / n) for n in ("verdicts.csv", "design.csv", "sensitivity.csv"))
    if not verdicts:
        raise ValueError(f"{d / 'verdicts.csv'}: no rows")
    fig = render(verdicts, design, sens)
    from ...render.style import save_atomic

    save_atomic(fig, Path(args.out), "png")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
