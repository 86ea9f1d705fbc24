"""Helpers of the scenario figures' axes (:mod:`afhsm.study.paper.figures`): sample periods and windows, the
running mean and maximum, the placement and style of an inset, log axes and the legend above a panel.
"""

from __future__ import annotations

import math

import numpy as np

from ...numerics import detmath
from ...physics import fullrate as _fullrate
from ...render.style import MIN_FONT_PT, pow10


def sample_period(t) -> float:
    return float(np.median(np.diff(t)))


def _fmt_period(dt: float) -> str:
    if dt >= 1.0:
        return f"{dt:g} s"
    return f"{dt * 1e3:.3g} ms"


def moving_mean(y, n: int) -> np.ndarray:
    """Centred moving mean over ``n`` samples (odd; the window shrinks at the ends).

    Same as :func:`afhsm.physics.fullrate.moving_mean`.  For a chattering signal call it on
    the full-rate record (``afhsm run`` does, key ``tau_mean``), never on the
    decimated samples, which alias.
    """
    return _fullrate.moving_mean(y, n)


def running_max(y, n: int) -> np.ndarray:
    """Centred running maximum over ``n`` samples."""
    from scipy.ndimage import maximum_filter1d

    return maximum_filter1d(np.asarray(y, dtype=float), size=max(int(n), 1), mode="nearest")


def window_samples(t, seconds: float) -> int:
    n = int(round(seconds / sample_period(t)))
    return max(n | 1, 1)  # odd


def pick_free_spot(ax, xs, ys, size, avoid=None):
    """Axes-fraction rectangle (x0, y0, w, h) for an inset of ``size`` covering the fewest data.

    ``xs``/``ys`` are the data arrays drawn; ``avoid`` an optional data rectangle
    (x0, x1, y0, y1) that must stay visible (the zoomed region).  The inset's tick
    labels (left, below) and title (above) count as covered area.  Deterministic:
    ties go to the first candidate (lower right, upper left, lower left, ...).
    """
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    fx = (np.concatenate(xs) - x0) / (x1 - x0)
    fy = (np.concatenate(ys) - y0) / (y1 - y0)
    w, h = size
    left, bottom, top, edge = 0.075, 0.065, 0.06, 0.015
    xl, xr = edge + left, 1 - edge - w
    yb, yt = edge + bottom, 1 - edge - top - h
    # corners first (preferred on ties), then a grid of intermediate positions
    cands = [(xr, yb), (xl, yt), (xl, yb), (xr, yt)]
    for fy_ in np.linspace(yb, yt, 5):
        for fx_ in np.linspace(xl, xr, 7):
            if (fx_, fy_) not in cands:
                cands.append((float(fx_), float(fy_)))

    def overlaps(cx, cy, pad):
        return (fx > cx - left - pad) & (fx < cx + w + pad) & (fy > cy - bottom - pad) & (fy < cy + h + top + pad)

    best, best_score = cands[0], None
    for cx, cy in cands:
        score = 1000 * int(np.count_nonzero(overlaps(cx, cy, 0.0)))
        score += int(np.count_nonzero(overlaps(cx, cy, 0.05)))
        if avoid is not None:
            ax0, ax1 = (avoid[0] - x0) / (x1 - x0), (avoid[1] - x0) / (x1 - x0)
            ay0, ay1 = (avoid[2] - y0) / (y1 - y0), (avoid[3] - y0) / (y1 - y0)
            if ax1 > cx - left and ax0 < cx + w and ay1 > cy - bottom and ay0 < cy + h + top:
                score += 10**9
        if best_score is None or score < best_score:
            best, best_score = (cx, cy), score
    return (best[0], best[1], w, h)


#: axes-fraction room an inset needs besides its own box: tick labels below (0.065),
#: title above (0.06), edge (0.015); the same as in pick_free_spot
_INSET_MARGINS = 0.065 + 0.06 + 0.015


def _inset_covers_data(ax, xs, ys, spot) -> bool:
    """True if any data point falls inside the inset ``spot`` (axes fraction) or its labels."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    fx = (np.concatenate(xs) - x0) / (x1 - x0)
    fy = (np.concatenate(ys) - y0) / (y1 - y0)
    cx, cy, w, h = spot
    return bool(np.any((fx > cx - 0.075) & (fx < cx + w) & (fy > cy - 0.065) & (fy < cy + h + 0.06)))


def style_inset(ins):
    from matplotlib.ticker import MaxNLocator

    ins.xaxis.set_major_locator(MaxNLocator(4))
    ins.yaxis.set_major_locator(MaxNLocator(4))
    ins.tick_params(labelsize=MIN_FONT_PT, pad=2)
    ins.grid(True, alpha=0.35)


def log_axis(ax, lo, hi):
    """Log y axis over whole decades with plain labels (0.01, 0.1, 1, 10 ...)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    lo_e, hi_e = math.floor(detmath.log10(lo)), math.ceil(detmath.log10(hi))
    if hi_e - lo_e < 2:
        lo_e = hi_e - 2
    ax.set_yscale("log")
    ax.set_ylim(pow10(lo_e), pow10(hi_e))
    step = max(1, math.ceil((hi_e - lo_e) / 6))
    ax.yaxis.set_major_locator(LogLocator(base=pow10(step)))
    ax.yaxis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 5.0) if step == 1 else (1.0,)))
    ax.yaxis.set_minor_formatter(NullFormatter())

    def fmt(v, _pos):
        e = round(detmath.log10(v))
        return f"{v:g}" if -3 <= e <= 3 else f"$10^{{{e}}}$"

    ax.yaxis.set_major_formatter(FuncFormatter(fmt))


def legend_above(ax, ncol, handles=None, labels=None):
    kw = {}
    if handles is not None:
        kw = {"handles": handles, "labels": labels}
    ax.legend(
        loc="lower center",
        bbox_to_anchor=(0.5, 1.005),
        ncol=ncol,
        frameon=False,
        fontsize=9,
        handlelength=2.6,
        columnspacing=1.6,
        borderaxespad=0.2,
        **kw,
    )
