"""Specification curves of the multiverse: ``results/multiverse/specification_curve.png``.

    afhsm specification-curve --results results/multiverse --out results/multiverse/specification_curve.png

One panel per comparative claim and scenario (Simonsohn, Simmons and Nelson 2020):
every design point sorted by the claim's response max_k log(AFHSM/SM)_k (the claim
holds below 0), marked by its verdict, and beneath it the level of the claim's
three most influential choices at each point (the sensitivity ranking) as a grey
band from low (white) to high (black) end of the choice's declared range.  So the
figure shows at a glance how much of the design supports the claim and which
choices sort the points that do from those that do not.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .._cli import command
from .._io import check_output, read_rows

__all__ = ["render", "main"]

#: verdict -> (marker, face colour, label); shapes tell them apart in greyscale
MARKS = {
    "holds": ("v", "0.0", "holds (reproduced)"),
    "fails": ("^", "white", "does not hold"),
    "tie": ("o", "0.6", "tie (inconclusive)"),
    "diverged": ("X", "0.3", "a run diverged"),
}
TOP = 3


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

    from .style import style_context

    u = {int(r["point"]): r for r in design}
    pairs = list(dict.fromkeys((v["claim"], v["scenario"]) for v in verdicts))
    ncol = 2
    nrow = -(-len(pairs) // ncol)
    with style_context():
        height = 3.0 * nrow + 1.0
        fig = plt.figure(figsize=(11.5, height))
        outer = fig.add_gridspec(
            nrow, ncol, hspace=0.45, wspace=0.62, top=1 - 1.0 / height, bottom=0.25 / height, left=0.165, right=0.99
        )
        for k, (claim, sc) in enumerate(pairs):
            inner = outer[k // ncol, k % ncol].subgridspec(2, 1, height_ratios=(3, 1.2), hspace=0.05)
            ax, axc = fig.add_subplot(inner[0]), fig.add_subplot(inner[1])
            mine = sorted(
                (v for v in verdicts if v["claim"] == claim and v["scenario"] == sc), key=lambda v: float(v["y"])
            )
            x = np.arange(len(mine))
            y = np.array([float(v["y"]) for v in mine])
            kinds = [_kind(v) for v in mine]
            for kind, (mk, fc, label) in MARKS.items():
                sel = [i for i, kd in enumerate(kinds) if kd == kind]
                if sel:
                    ax.scatter(
                        x[sel],
                        y[sel],
                        marker=mk,
                        s=12,
                        facecolors=fc,
                        edgecolors="0.0",
                        linewidths=0.4,
                        label=f"{label} ({len(sel)})",
                    )
            ax.axhline(0.0, color="0.4", lw=0.8, ls="--")
            n_hold = kinds.count("holds")
            ax.set_title(f"{claim} / {sc}: holds at {n_hold} of {len(mine)} points", fontsize=9.5)
            ax.set_ylabel("max log(AFHSM/SM)", fontsize=8.5)
            ax.set_xticks([])
            ax.set_xlim(-1, len(mine))
            ax.legend(
                fontsize=8, loc="upper left", frameon=False, markerscale=1.5, handletextpad=0.2, labelspacing=0.25
            )
            top = [
                r["choice"]
                for r in sorted(
                    (r for r in sens if r["claim"] == claim and r["scenario"] == sc), key=lambda r: int(r["rank"])
                )
            ][:TOP]
            img = np.array([[float(u[int(v["point"])][f"u:{c}"]) for v in mine] for c in top])
            axc.imshow(
                img,
                aspect="auto",
                cmap="Greys",
                vmin=0,
                vmax=1,
                interpolation="nearest",
                extent=(-1, len(mine), len(top) - 0.5, -0.5),
            )
            axc.set_yticks(range(len(top)))
            axc.set_yticklabels(top, fontsize=8)
            axc.set_xlabel("design points, sorted by the response", fontsize=8.5)
            axc.set_xticks([])
        fig.suptitle(
            "Specification curves: every design point sorted by the claim's response (below the dashed line the claim"
            " holds);\nbeneath, the level of the three most influential choices (white: low end of the declared"
            " range, black: high end)",
            fontsize=10.5,
            y=1 - 0.1 / height,
            va="top",
        )
    return fig


@command("afhsm specification-curve")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm specification-curve",
        description="Reads the multiverse's verdicts, design and sensitivity; draws the specification curves.",
    )
    ap.add_argument("--results", required=True, help="results/multiverse")
    ap.add_argument("--out", required=True, help="output PNG")
    args = ap.parse_args(argv)
    check_output(args.out)  # before any rendering, not after it
    d = Path(args.results)
    verdicts, design, sens = (_rows(d / n) for n in ("verdicts.csv", "design.csv", "sensitivity.csv"))
    if not verdicts:
        raise ValueError(f"{d / 'verdicts.csv'}: no rows")
    fig = render(verdicts, design, sens)
    from .style import save_atomic

    save_atomic(fig, Path(args.out), "png")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
