"""Paper Figures 3-22 regenerated from the simulation time series (NPZ files): the drawing.

Four modules, one idea each: :mod:`~afhsm.render.catalog` (which figures, their numbers,
file names and the controllers' styles), :mod:`~afhsm.render.series` (the NPZ series
contract, :func:`load_series`), :mod:`~afhsm.render.captions` (the agreement sentence of
each figure, from the verdicts) and this one (drawing and saving, the command line).

One scenario gives ten figures, in the paper's order (Sec 4.3); offsets from the
scenario's first figure, then the paper's numbers for triangle / convex:

* +0: ``xy`` XY path with heading arrows, start and waypoints (Fig 3 / Fig 13);
* +1..+3: ``pose`` x, y, theta against time (Figs 4-6 / 14-16);
* +4..+6: ``error`` tracking errors e = w - w_d (Figs 7-9 / 17-19);
* +7..+9: ``tau`` generalised force tau = T(w)' tau_wheel / r (N, N, N m), which the
  paper calls torques (Figs 10-12 / 20-22);

and one addition without a paper number, ``{scenario}_wheel_torques``: the four wheel
torques with the limit ±tau_max (``control.tau_wheel_max``, Eq 27).

The number of the XY figure is ``scenarios.<name>.first_figure`` of the config
(3 and 13); the files are then ``fig03.png`` ... ``fig12.png``.  A scenario
without a figure number gets descriptive names instead:
``{scenario}_xy``, ``{scenario}_pose_x`` ... ``{scenario}_error_theta``,
``{scenario}_tau_theta`` (see :func:`figure_specs`).

Presentation choices (the paper's figures are line plots; these keep them
readable when the two controllers differ by orders of magnitude, in greyscale
and for colour-blind readers):

* desired trajectory dotted black, SM dark vermillion dashed with open circles, AFHSM
  light sky blue solid with filled triangles (grey values 0.34 / 0.62,
  :func:`grey_value`; :data:`afhsm.render.style.CONTROLLER_STYLE`); where the two lines
  overlap at full scale, sparse staggered markers tell them apart and the thinner line
  lies on top of the wider one;
* every panel is fitted to its data (no head room for an inset);
* the XY figure gets an inset zooming on the largest tracking deviation when it is
  too small to see at full scale, placed where it covers no data; heading arrows are
  spread along the arc length and dropped where they would overlap (corners);
* the pose figures get a zoom panel beside the main one on the largest deviation once
  the initial transient has settled (:func:`_settled_from`), boxed on the main panel;
* error figures have two panels: the signed error on a symmetric-log scale (linear
  within about the smaller controller's RMS error, so both controllers stay
  visible; every decade ticked, and the 2 and 5 of a partial top decade) and, below,
  the running maximum of |e| over 0.5 s on a log scale; the intervals where AFHSM's
  Eq (55) condition fails (:func:`afhsm.study.estimator.eq55_fail_intervals`) are shaded grey;
* torque and wheel figures draw the min-max envelope (SM hatched) and the centred
  0.5 s moving mean of the signal, both computed at the full control rate by
  ``afhsm run`` (:mod:`afhsm.physics.fullrate`, NPZ keys ``tau_mean``, ``tau_env_lo`` ...):
  the 10 ms samples of a 1 kHz switching signal alias.  The two means nearly
  coincide: SM's thin dashed one lies on AFHSM's wide solid one.  A side panel shows
  40 ms of the raw 1 kHz signal (NPZ ``zoom_t``, ``zoom_tau``); the window is shaded
  on the main panel.  The wheel panels are fitted to the torques; the limit
  ±tau_max is a line when it lies within :data:`LIMIT_ON_SCALE` of the peak, else
  each panel names it as off scale.

:func:`agreement_sentence` gives, per figure, one sentence saying whether it agrees
with the paper's description (the report appends it to the caption); given the paper_check
verdicts it reads the verdict of the figure's metric, so that caption and verdict agree.

Outputs are reproducible: the style is reset to Matplotlib's defaults for every
figure (a user's matplotlibrc or notebook style has no effect), PNGs carry no
timestamp and PDFs are written with ``CreationDate``/``ModDate`` removed, so two
runs give byte-identical files.  Every file is written to a temporary name in the
output folder and renamed, so an interrupted run never leaves a partial figure.
No pyplot and no GUI backend is used (Figure objects are rendered with Agg).

Command line::

    afhsm paper figure --scenario triangle --sm results/sim/triangle_sm.npz \\
        --afhsm results/sim/triangle_afhsm.npz --out figures --first-figure 3

Without ``--first-figure`` the files get the descriptive names; ``--first-figure
config`` takes the number from the config; ``--npz NAME=PATH`` adds controllers.
``--config`` (default ``config/config.yaml``) supplies the waypoints marked on
the XY figure; they are drawn only if they lie on the recorded desired path.
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..numerics import _libm, detmath
from ..physics import fullrate as _fullrate
from ..plumbing._cli import command, output
from ..plumbing._io import check_output
from ..study.estimator import eq55_fail_intervals
from .captions import FIGURE_CLAIMS, agreement_sentence, related_verdicts  # noqa: F401  (public, re-exported)
from .catalog import (
    AXIS_INDEX,
    DESIRED_STYLE,
    EQ55_STYLE,
    FIGSIZE,
    FIGSIZE_ERROR,
    FIGSIZE_POSE,
    FIGSIZE_TAU,
    FIGSIZE_WHEEL,
    FORMATS,
    MEAN_WINDOW_S,
    ZOOM_PLOT_S,
    FigureSpec,
    figure_specs,
    first_figure_from_config,
    waypoints_from_config,
    waypoints_on_path,
)
from .series import (
    axis_error,
    axis_series,
    check_same_desired,
    controller_order,
    error_unit,
    grey_value,  # noqa: F401  (public, re-exported)
    load_series,
    require,
    sparse_marks,
    stats_rate_text,
    style_of,
    tau_limit,
    transient_of,
)
from .style import DPI, MIN_FONT_PT, decade_ticks, pow10, save_atomic, style_context

__all__ = [
    "agreement_sentence",
    "grey_value",
    "FigureSpec",
    "figure_specs",
    "first_figure_from_config",
    "load_series",
    "make_scenario_figures",
    "render_figure",
    "main",
]

# ----------------------------------------------------------------------------- helpers


def _sample_period(t) -> float:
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


def _window_samples(t, seconds: float) -> int:
    n = int(round(seconds / _sample_period(t)))
    return max(n | 1, 1)  # odd


def _pick_free_spot(ax, xs, ys, size, avoid=None):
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
#: title above (0.06), edge (0.015); the same as in _pick_free_spot
_INSET_MARGINS = 0.065 + 0.06 + 0.015


def _inset_covers_data(ax, xs, ys, spot) -> bool:
    """True if any data point falls inside the inset ``spot`` (axes fraction) or its labels."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    fx = (np.concatenate(xs) - x0) / (x1 - x0)
    fy = (np.concatenate(ys) - y0) / (y1 - y0)
    cx, cy, w, h = spot
    return bool(np.any((fx > cx - 0.075) & (fx < cx + w) & (fy > cy - 0.065) & (fy < cy + h + 0.06)))


def _style_inset(ins):
    from matplotlib.ticker import MaxNLocator

    ins.xaxis.set_major_locator(MaxNLocator(4))
    ins.yaxis.set_major_locator(MaxNLocator(4))
    ins.tick_params(labelsize=MIN_FONT_PT, pad=2)
    ins.grid(True, alpha=0.35)


def _log_axis(ax, lo, hi):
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


def _legend_above(ax, ncol, handles=None, labels=None):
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


#: the symbols of the figure titles (afhsm.render.catalog, plain text where the report's HTML
#: captions use them) in mathtext on the figure: no raw underscores
_MATH_TITLE = (
    ("τ_1-τ_4", r"$\tau_1$–$\tau_4$"),
    ("±τ_max", r"$\pm\tau_\mathrm{max}$"),
    ("τ_X", r"$\tau_X$"),
    ("τ_Y", r"$\tau_Y$"),
    ("τ_θ", r"$\tau_\theta$"),
)


def _math_title(text: str) -> str:
    """``text`` with the symbols of :data:`_MATH_TITLE` in mathtext."""
    for plain, math_ in _MATH_TITLE:
        text = text.replace(plain, math_)
    return text


def _title(fig, spec: FigureSpec):
    title = spec.title
    if getattr(fig, "_limit_off_scale", False):  # the wheel figure whose limit lies off scale: no promise of it
        title = title.replace(" with the limit ±τ_max", ", limit ±τ_max off scale")
    # wrapped to the figure's width at 11 pt (about 12 characters per inch: 84 on the 7 in figures)
    fig.suptitle("\n".join(textwrap.wrap(_math_title(title), int(12 * fig.get_figwidth()))), fontsize=11, y=0.985)


def _new_figure(size):
    from matplotlib.figure import Figure

    return Figure(figsize=size, dpi=DPI)


# ----------------------------------------------------------------------------- figures


def _draw_xy(fig, spec, data, styles, waypoints):
    ax = fig.add_axes([0.1, 0.11, 0.87, 0.72])
    first = data[next(iter(data))]
    xd, yd = first["w_d"][:, 0], first["w_d"][:, 1]
    xs, ys = [xd], [yd]
    for d in data.values():
        xs.append(d["w"][:, 0])
        ys.append(d["w"][:, 1])
    if waypoints is not None and len(waypoints):
        xs.append(waypoints[:, 0])
        ys.append(waypoints[:, 1])
    allx, ally = np.concatenate(xs), np.concatenate(ys)
    span = max(float(np.ptp(allx)), float(np.ptp(ally)), 1e-9)
    arrow = 0.03 * span

    # limits with equal aspect, fitted to the axes box
    pad = 0.07 * span
    bx0, bx1 = allx.min() - pad, allx.max() + pad
    by0, by1 = ally.min() - pad, ally.max() + pad
    w_in, h_in = 0.87 * fig.get_figwidth(), 0.72 * fig.get_figheight()
    scale = max((bx1 - bx0) / w_in, (by1 - by0) / h_in)
    cx, cy = (bx0 + bx1) / 2, (by0 + by1) / 2
    ax.set_xlim(cx - scale * w_in / 2, cx + scale * w_in / 2)
    ax.set_ylim(cy - scale * h_in / 2, cy + scale * h_in / 2)
    ax.set_aspect("equal", adjustable="datalim")

    n_arrows = 8  # per group (desired, each controller)
    lines = []
    ctrl = list(data)
    widths = {c: 3.0 - 1.2 * k for k, c in enumerate(ctrl)}
    for k, c in enumerate(ctrl):
        d, st = data[c], styles[c]
        lw = max(widths[c], 1.3)
        lines.append(
            ax.plot(
                d["w"][:, 0],
                d["w"][:, 1],
                color=st["color"],
                ls=st["ls"],
                lw=lw,
                label=f"{st['label']} (actual)",
                zorder=2 + k,
            )[0]
        )
    lines.insert(0, ax.plot(xd, yd, **DESIRED_STYLE, label="desired trajectory", zorder=5)[0])

    # heading arrows at staggered times so the sets do not sit on each other
    qkw = {
        "angles": "xy",
        "scale_units": "xy",
        "scale": 1.0,
        "width": 0.0038,
        "headwidth": 4.0,
        "headlength": 5.0,
        "headaxislength": 4.5,
    }
    # one colour for every set of arrows, the legend's: each set lies on its own path, which tells them apart
    arrow_colour = "0.2"
    groups = [(first["w_d"], first["t"], arrow_colour)] + [(data[c]["w"], data[c]["t"], arrow_colour) for c in ctrl]
    picks = _arrow_indices([(w, tt) for w, tt, _ in groups], arrow, n_arrows)
    for (w, _tt, colour), i in zip(groups, picks, strict=True):
        th = w[i, 2]
        ax.quiver(w[i, 0], w[i, 1], arrow * _libm.cos(th), arrow * _libm.sin(th), color=colour, zorder=6, **qkw)
    from matplotlib.lines import Line2D

    handles, labels = list(lines), [ln.get_label() for ln in lines]
    handles.append(Line2D([], [], color=arrow_colour, marker=r"$\rightarrow$", markersize=14, lw=0))
    labels.append("heading θ on each path (arrows)")
    if waypoints is not None and len(waypoints):
        handles.append(
            ax.plot(
                waypoints[:, 0],
                waypoints[:, 1],
                "o",
                ms=6,
                mfc="white",
                mec="0.25",
                mew=1.2,
                zorder=7,
                label="waypoints",
            )[0]
        )
        labels.append("waypoints")
    handles.append(
        ax.plot([xd[0]], [yd[0]], marker="*", ms=15, color="#2ca02c", mec="black", mew=0.7, lw=0, zorder=8)[0]
    )
    labels.append("start")
    ax.set_xlabel("X position (m)")
    ax.set_ylabel("Y position (m)")
    ax.grid(True, alpha=0.35)
    _legend_above(ax, ncol=3, handles=handles, labels=labels)

    # inset zoom on the largest deviation if it is invisible at full scale
    dev = {c: _libm.hypot(d["w"][:, 0] - d["w_d"][:, 0], d["w"][:, 1] - d["w_d"][:, 1]) for c, d in data.items()}
    worst = max(dev, key=lambda c: float(dev[c].max()))
    emax = float(dev[worst].max())
    if 0 < emax < 0.02 * span:
        k = int(np.argmax(dev[worst]))
        px, py = data[worst]["w"][k, 0], data[worst]["w"][k, 1]
        qx, qy = data[worst]["w_d"][k, 0], data[worst]["w_d"][k, 1]
        mx, my = (px + qx) / 2, (py + qy) / 2
        hw = max(5.0 * emax, 1e-3 * span)
        rect = (mx - hw, mx + hw, my - hw, my + hw)
        spot = _pick_free_spot(ax, xs, ys, (0.3, 0.42), avoid=rect)
        ins = ax.inset_axes(spot)
        ins.ticklabel_format(useOffset=False)
        for k2, c in enumerate(ctrl):
            d = data[c]
            ins.plot(
                d["w"][:, 0],
                d["w"][:, 1],
                color=styles[c]["color"],
                ls=styles[c]["ls"],
                lw=max(widths[c], 1.3),
                zorder=2 + k2,
            )
        ins.plot(xd, yd, **DESIRED_STYLE, zorder=5)
        if waypoints is not None and len(waypoints):
            ins.plot(waypoints[:, 0], waypoints[:, 1], "o", ms=6, mfc="white", mec="0.25", mew=1.2)
        ins.set_xlim(rect[0], rect[1])
        ins.set_ylim(rect[2], rect[3])
        ins.set_aspect("equal", adjustable="box")
        _style_inset(ins)
        unit, f = error_unit(emax, False)
        # the inset's title inside its box, on two lines (above it, it overhung the inset)
        ins.text(
            0.5,
            0.96,
            f"max |e| {emax * f:.3g} {unit}\n({styles[worst]['label']})",
            transform=ins.transAxes,
            ha="center",
            va="top",
            fontsize=MIN_FONT_PT,
            zorder=10,
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
        )
        ax.indicate_inset_zoom(ins, edgecolor="0.3", alpha=0.8)


def _arrow_indices(groups, length: float, n_arrows: int, clearance: float = 0.35) -> list[np.ndarray]:
    """Sample indices of the heading arrows of each group, with no two arrows overlapping.

    ``groups``: list of ``(w (n, 3), t (n,))``.  ``n_arrows`` candidates per group are
    spread evenly along the arc length of the path and dealt to the groups in turn
    (desired, SM, AFHSM, desired, ...), so neighbouring arrows belong to different
    groups.  A candidate is kept only if five points along it (tail to head) all
    lie at least ``clearance * length`` from those of every arrow kept before: at
    the corners of a path, where arrows would meet, the later ones are dropped.
    """
    G = len(groups)
    arcs = []
    for w, _ in groups:
        seg = _libm.hypot(*np.diff(w[:, :2], axis=0).T)
        arcs.append(np.concatenate(([0.0], np.cumsum(seg))))
    total = max(float(arcs[0][-1]), 1e-12)
    n_all = n_arrows * G
    kept_pts = np.zeros((0, 2))
    keep = [[] for _ in range(G)]
    for k in range(n_all):
        g = k % G
        w, arc = groups[g][0], arcs[g]
        i = int(min(np.searchsorted(arc, (k + 0.5) * total / n_all), len(arc) - 1))
        d = np.array([_libm.cos(w[i, 2]), _libm.sin(w[i, 2])]) * length
        pts = w[i, :2][None, :] + np.linspace(0.0, 1.0, 5)[:, None] * d[None, :]
        if kept_pts.size:
            dist = _libm.hypot(*(pts[:, None, :] - kept_pts[None, :, :]).transpose(2, 0, 1))
            if float(dist.min()) < clearance * length:
                continue
        keep[g].append(i)
        kept_pts = np.vstack([kept_pts, pts])
    return [np.array(k, dtype=int) for k in keep]


def _zoom_window(t, curves, err_abs, tmax_frac=0.05):
    """Time window around the largest deviation where the curves' spread is ~6x the error."""
    k = int(np.argmax(err_abs))
    e = float(err_abs[k])
    dur = float(t[-1] - t[0])
    cap = max(tmax_frac * dur, 2 * _sample_period(t))
    hw = cap
    for cand in (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0):
        if cand >= cap:
            break
        m = (t >= t[k] - cand) & (t <= t[k] + cand)
        allv = np.concatenate([c[m] for c in curves])
        if m.sum() >= 5 and np.ptp(allv) >= 6 * e:
            hw = cand
            break
    t0, t1 = max(t[0], t[k] - hw), min(t[-1], t[k] + hw)
    return t0, t1


def _after(t, transient_s: float) -> np.ndarray:
    """Mask of the samples at or after ``transient_s`` (all samples when fewer than two are)."""
    m = t >= transient_s
    return m if np.count_nonzero(m) >= 2 else np.ones_like(t, dtype=bool)


def _settled_from(data: dict, axis: str, transient_s: float) -> float:
    """When every run has settled on ``axis``: the first time at or after ``transient_s`` at which
    its |e| has fallen to twice its median after ``transient_s`` (the latest over the runs), so that
    a zoom on the largest deviation shows a deviation, not the tail of the initial one."""
    out = transient_s
    for d in data.values():
        m = _after(d["t"], transient_s)
        e = np.abs(axis_error(d, axis))[m]
        ok = np.flatnonzero(e <= 2.0 * float(np.median(e)))
        if ok.size:
            out = max(out, float(d["t"][m][ok[0]]))
    return out


def _draw_pose(fig, spec, data, styles):
    """x, y or theta against time; a side panel zooms on the largest deviation once settled.

    The main panel is fitted to the data.  When the largest deviation after the initial
    transient (:func:`_settled_from`) is too small to see at full scale (below 2 % of the
    plotted range), the panel on the right shows the window around it, where the
    controllers can be told apart; the window is boxed on the main panel.
    """
    axis = spec.axis
    ctrl = list(data)
    first = data[ctrl[0]]
    _, desired = axis_series(first, axis)
    settled = _settled_from(data, axis, transient_of(data))
    errs = {c: np.where(_after(d["t"], settled), np.abs(axis_error(d, axis)), 0.0) for c, d in data.items()}
    worst = max(errs, key=lambda c: float(errs[c].max()))
    emax = float(errs[worst].max())
    allv = np.concatenate([axis_series(d, axis)[0] for d in data.values()] + [desired])
    span = max(float(np.ptp(allv)), 1e-12)
    zoom = 0 < emax < 0.02 * span
    ax = fig.add_axes([0.085, 0.11, 0.6 if zoom else 0.885, 0.72])
    widths = {c: 3.0 - 1.2 * k for k, c in enumerate(ctrl)}  # the first (SM) widest, below
    for k, c in enumerate(ctrl):
        actual, _ = axis_series(data[c], axis)
        ax.plot(
            data[c]["t"],
            actual,
            color=styles[c]["color"],
            ls=styles[c]["ls"],
            lw=max(widths[c], 1.3),
            label=styles[c]["label"],
            zorder=2 + k,
            **sparse_marks(styles[c], len(actual), k, len(ctrl)),
        )
    ax.plot(first["t"], desired, **DESIRED_STYLE, label="desired", zorder=5)
    # put "desired" first in the legend
    h, lab = ax.get_legend_handles_labels()
    h, lab = h[-1:] + h[:-1], lab[-1:] + lab[:-1]
    ax.set_xlabel("Time (s)")
    ylab = {"x": "X position (m)", "y": "Y position (m)", "theta": "Heading angle θ (deg)"}[axis]
    ax.set_ylabel(ylab)
    ax.set_xlim(first["t"][0], first["t"][-1])
    ax.grid(True, alpha=0.35)
    if not zoom:
        _legend_above(ax, ncol=len(h), handles=h, labels=lab)
        return
    d = data[worst]
    curves = [axis_series(d, axis)[0], axis_series(d, axis)[1]]
    t0, t1 = _zoom_window(d["t"], curves, errs[worst])
    vals = []
    for c in ctrl:
        m = (data[c]["t"] >= t0) & (data[c]["t"] <= t1)
        vals.append(axis_series(data[c], axis)[0][m])
    m = (first["t"] >= t0) & (first["t"] <= t1)
    vals.append(desired[m])
    vals = np.concatenate(vals)
    lo, hi = float(vals.min()), float(vals.max())
    padv = 0.12 * max(hi - lo, 1e-12)
    # the window, boxed on the main panel (at least 1.5 % of its width and 5 % of its height)
    from matplotlib.patches import Rectangle

    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    bw, bh = max(t1 - t0, 0.015 * (x1 - x0)), max(hi - lo + 2 * padv, 0.05 * (y1 - y0))
    bx, by = 0.5 * (t0 + t1) - 0.5 * bw, 0.5 * (lo + hi) - 0.5 * bh
    h.append(ax.add_patch(Rectangle((bx, by), bw, bh, fill=False, ec="black", lw=1.2, zorder=8)))
    lab.append("zoom window (right)")
    _legend_above(ax, ncol=len(h), handles=h, labels=lab)
    # ticks and label on the right: the zoom panel has its own y scale, named like the main one's
    axz = fig.add_axes([0.735, 0.11, 0.175, 0.72])
    axz.ticklabel_format(useOffset=False)
    for k, c in enumerate(ctrl):
        tc = data[c]["t"]
        m = (tc >= t0 - 2 * _sample_period(tc)) & (tc <= t1 + 2 * _sample_period(tc))
        axz.plot(
            tc[m],
            axis_series(data[c], axis)[0][m],
            color=styles[c]["color"],
            ls=styles[c]["ls"],
            lw=max(widths[c], 1.3),
            zorder=2 + k,
            **sparse_marks(styles[c], int(np.count_nonzero(m)), k, len(ctrl)),
        )
    tf = first["t"]
    m = (tf >= t0 - 2 * _sample_period(tf)) & (tf <= t1 + 2 * _sample_period(tf))
    axz.plot(tf[m], desired[m], **DESIRED_STYLE, zorder=5)
    axz.set_xlim(t0, t1)
    axz.set_ylim(lo - padv, hi + padv)
    _style_inset(axz)
    axz.yaxis.tick_right()
    axz.yaxis.set_label_position("right")
    axz.set_ylabel(ylab.replace("Heading angle θ", "θ"))
    axz.set_xlabel("Time (s)")
    unit, f = error_unit(emax, axis == "theta")
    after = f" for t ≥ {settled:.3g} s" if settled > 0 else ""
    axz.set_title(
        f"zoom: largest |e|{after}\n{emax * f:.3g} {unit} ({styles[worst]['label']})", fontsize=MIN_FONT_PT + 0.5, pad=4
    )


def _eq55_shading(t, lambda_o, lambda_hat, gamma) -> list[list[tuple[float, float]]]:
    """The spans to shade where AFHSM's Eq (55) condition fails, per axis.

    The intervals are the study's (:func:`afhsm.study.estimator.eq55_fail_intervals`, the
    one definition: Eq (55) holds only where ``gamma_i > |lambda_o,i - lambda_hat_i|``, so
    equality fails).  A failing recorded sample k stands for ``[t_k, t_k + dt)`` with dt
    the record period, so an interval of samples ``t0 .. t1`` is shaded as
    ``(t0, t1 + dt)``.

    Parameters
    ----------
    t : (n,) s
    lambda_o : (n, 3) lumped uncertainty (m/s², m/s², rad/s²), NPZ key ``lambda_o``
    lambda_hat : (n, 3) its fuzzy estimate, same units, NPZ key ``lambda_hat``
    gamma : (3,) switching gains, same units (NPZ ``meta["gamma"]``)

    Returns
    -------
    list of 3 lists of (t0, t1) in s, for x, y, theta.
    """
    t = np.asarray(t, dtype=float)
    lo, lh = np.asarray(lambda_o, dtype=float), np.asarray(lambda_hat, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must have shape (n,), n >= 2, got {t.shape}")
    if lo.shape != (t.size, 3) or lh.shape != (t.size, 3):
        raise ValueError(f"lambda_o and lambda_hat must have shape ({t.size}, 3), got {lo.shape}, {lh.shape}")
    dt = _sample_period(t)
    out: list[list[tuple[float, float]]] = [[], [], []]
    for iv in eq55_fail_intervals(t, lo, lh, gamma):
        out[AXIS_INDEX[iv["axis"]]].append((round(iv["t0"], 9), round(iv["t1"] + dt, 9)))
    return out


def _shade(ax, intervals, label=None):
    for k, (t0, t1) in enumerate(intervals or ()):
        ax.axvspan(t0, t1, zorder=0.2, label=label if k == 0 else None, **EQ55_STYLE)


def _symlog_threshold(errs: dict, t_of: dict, transient_s: float) -> float:
    """A 1-2-5 value at or below the smallest controller's RMS |e| after the transient."""
    rms = []
    for c, e in errs.items():
        m = t_of[c] >= transient_s
        e = e[m] if np.count_nonzero(m) >= 2 else e
        v = float(np.sqrt(np.mean(e * e)))
        if v > 0:
            rms.append(v)
    if not rms:
        return 1.0
    v = min(rms)
    e10 = pow10(math.floor(detmath.log10(v)))
    return max(m * e10 for m in (1.0, 2.0, 5.0) if m * e10 <= v)


def _draw_error(fig, spec, data, styles, intervals=None):
    """Signed error on a symlog axis (both controllers visible) and running max |e| (log).

    ``intervals``: optional list of (t0, t1) in s shaded on both panels, the
    intervals where AFHSM's Eq (55) condition fails on this axis
    (:func:`_eq55_shading`).
    """
    axis = spec.axis
    angular = axis == "theta"
    ax = fig.add_axes([0.12, 0.45, 0.85, 0.40])
    axl = fig.add_axes([0.12, 0.085, 0.85, 0.29], sharex=ax)
    ctrl = list(data)
    errs = {c: axis_error(data[c], axis) for c in ctrl}
    peak = max(float(np.max(np.abs(e))) for e in errs.values())
    unit, f = error_unit(peak, angular)
    sym = {"x": "e_x = x - x_d", "y": "e_y = y - y_d", "theta": r"e_\theta = \theta - \theta_d"}[axis]
    unit_txt = "mdeg = 10⁻³ deg" if unit == "mdeg" else unit
    lt = _symlog_threshold({c: errs[c] * f for c in ctrl}, {c: data[c]["t"] for c in ctrl}, transient_of(data))
    # the first controller (SM, dashed) wider and below: the thinner AFHSM line on top leaves it visible
    widths = {c: max(1.9 - 0.8 * k, 1.0) for k, c in enumerate(ctrl)}
    for k, c in enumerate(ctrl):
        t = data[c]["t"]
        ax.plot(
            t,
            errs[c] * f,
            color=styles[c]["color"],
            ls=styles[c]["ls"],
            lw=widths[c],
            label=styles[c]["label"],
            zorder=2 + k,
            **sparse_marks(styles[c], len(t), k, len(ctrl)),
        )
    ax.axhline(0.0, color="0.4", lw=0.7, zorder=1)
    _shade(ax, intervals, label="AFHSM: Eq (55) fails, γ < |λ_o − λ̂|")
    ax.set_yscale("symlog", linthresh=lt, linscale=0.6)
    e_hi = max(float(np.max(errs[c])) for c in ctrl) * f
    e_lo = min(float(np.min(errs[c])) for c in ctrl) * f
    pad = lambda v: v * 1.6 if abs(v) > lt else math.copysign(1.6 * lt, v if v else 1.0)  # noqa: E731
    ylo, yhi = min(pad(e_lo), -1.6 * lt), max(pad(e_hi), 1.6 * lt)
    ax.set_ylim(ylo, yhi)
    decade_ticks(ax.yaxis, ylo, yhi, linthresh=lt)
    ax.set_ylabel(f"${sym}$ ({unit_txt})")
    ax.set_title(
        f"signed error, symmetric log scale (linear within ±{lt:g} {unit})",
        loc="left",
        fontsize=8.5,
        color="0.25",
        pad=4,
    )
    ax.grid(True, alpha=0.35)
    ax.tick_params(labelbottom=False)
    first = data[ctrl[0]]
    ax.set_xlim(first["t"][0], first["t"][-1])
    h, lab = ax.get_legend_handles_labels()
    ax.legend(
        h,
        lab,
        loc="lower center",
        bbox_to_anchor=(0.5, 1.075),
        ncol=len(h),
        frameon=False,
        fontsize=9,
        handlelength=2.6,
        columnspacing=1.6,
        borderaxespad=0.2,
    )

    # lower panel: running max of |e| on a log axis
    envs = {c: running_max(np.abs(errs[c]), _window_samples(data[c]["t"], MEAN_WINDOW_S)) * f for c in ctrl}
    top = max(float(e.max()) for e in envs.values())
    pos = np.concatenate([e[e > 0] for e in envs.values()])
    _shade(axl, intervals)
    marked = ""
    if top > 0 and pos.size:
        floor = max(float(pos.min()) * 0.7, top * 1e-7)
        for k, c in enumerate(ctrl):
            axl.plot(
                data[c]["t"],
                np.maximum(envs[c], floor),
                color=styles[c]["color"],
                ls=styles[c]["ls"],
                lw=widths[c] + 0.2,
                zorder=2 + k,
                **sparse_marks(styles[c], len(envs[c]), k, len(ctrl)),
            )
        marked = _mark_settled_max(axl, data, styles, axis, f, floor)
        _log_axis(axl, floor, top * 1.5)
        axl.grid(True, which="major", alpha=0.35)
        axl.grid(True, which="minor", alpha=0.12)
    else:  # all errors exactly zero: nothing to show on a log axis
        for c in ctrl:
            axl.plot(data[c]["t"], envs[c], color=styles[c]["color"], ls=styles[c]["ls"], lw=1.5)
        axl.grid(True, alpha=0.35)
    name = {"x": "|e_x|", "y": "|e_y|", "theta": r"|e_\theta|"}[axis]
    axl.set_ylabel(f"${name}$ ({unit})")
    axl.set_xlabel("Time (s)")
    axl.set_title(
        f"magnitude: running maximum of |e| over {MEAN_WINDOW_S:g} s (log scale)"
        + (f"\nlarge marks: maximum after the transient ({marked}); foot ticks: window starts" if marked else ""),
        loc="left",
        fontsize=8.5,
        color="0.25",
        pad=4,
    )


def _mark_settled_max(ax, data, styles, axis: str, f: float, floor: float) -> None:
    """Each controller's maximum after the transient (the NPZ's ``settled`` row of ``axis``:
    afhsm.physics.metrics' settled window) as its marker at (t_maxss, maxss), with a tick where the
    window starts, so the figure shows where the maximum that errors-bound judges lies.
    Returns the panel's words for them ("SM 74.5 s, AFHSM 75.0 s"), or ""."""
    row = {"x": 0, "y": 1, "theta": 2}[axis]
    words = []
    for k, c in enumerate(data):
        if "settled" not in data[c]:
            continue
        t_settle, t_max, peak = (float(v) for v in data[c]["settled"][row])
        y = (math.degrees(peak) if axis == "theta" else peak) * f
        st = styles[c]
        ax.plot(
            [t_max],
            [max(y, floor)],
            ls="None",
            marker=st["marker"],
            ms=8,
            mfc=st["mfc"],
            mec=st["color"],
            mew=1.8,
            zorder=30 + k,
        )
        ax.axvline(t_settle, ymax=0.12, color=st["color"], lw=1.6, ls=st["ls"], zorder=29)
        words.append(f"{st['label']} {t_max:.1f} s")
    return ", ".join(words)


#: keys the torque figures need from the NPZ (full-rate statistics of afhsm run)
TAU_KEYS = ("tau_mean", "tau_env_lo", "tau_env_hi", "zoom_t", "zoom_tau")
WHEEL_KEYS = ("tau_wheel_mean", "tau_wheel_env_lo", "tau_wheel_env_hi")


def _bands(ax, data, styles, key, j):
    """Full-rate min-max envelope (band) and moving mean (line) of ``key[:, j]`` per controller."""
    ctrl = list(data)
    for k, c in enumerate(ctrl):
        d, st = data[c], styles[c]
        # SM hatched, AFHSM plain: the two bands differ without colour
        hatch = "////" if k == 0 else None
        ax.fill_between(
            d["t"],
            d[f"{key}_env_lo"][:, j],
            d[f"{key}_env_hi"][:, j],
            facecolor=st["color"],
            alpha=0.22 if k == 0 else 0.40,
            edgecolor=st["color"] if hatch else "none",
            hatch=hatch,
            lw=0,
            zorder=1 + k,
            rasterized=True,
            label=f"{st['label']} min-max over {MEAN_WINDOW_S:g} s",
        )
    for k, c in enumerate(ctrl):
        d, st = data[c], styles[c]
        y = d[f"{key}_mean"][:, j]
        # the means nearly coincide: the first (SM, dark, dashed) thin and on top, the others
        # (AFHSM, light, solid) wide below it, so that both stay visible where they overlap;
        # a white halo keeps a wide mean readable on the bands
        if k == 0:
            z, lw = 20, 1.4
        else:
            z, lw = 16 - 2 * k, max(3.0 - 0.5 * (k - 1), 1.8)
            ax.plot(d["t"], y, color="white", lw=lw + 1.6, alpha=0.9, zorder=z - 1)
        ax.plot(
            d["t"],
            y,
            color=st["color"],
            ls=st["ls"],
            lw=lw,
            zorder=z,
            label=f"{st['label']} {MEAN_WINDOW_S:g} s mean",
            **sparse_marks(st, len(y), k, len(ctrl)),
        )


def _draw_tau(fig, spec, data, styles):
    """Generalised force of one axis: full-rate envelope and 0.5 s mean, and a 1 kHz zoom panel."""
    axis = spec.axis
    j = AXIS_INDEX[axis]
    ctrl = list(data)
    for c in ctrl:
        require(data[c], TAU_KEYS, f"the {spec.kind} figure of {c}")
    ax = fig.add_axes([0.09, 0.11, 0.64, 0.66])
    axz = fig.add_axes([0.815, 0.11, 0.17, 0.66])
    _bands(ax, data, styles, "tau", j)
    ax.axhline(0.0, color="0.4", lw=0.7, zorder=0.5)
    zt = data[ctrl[0]]["zoom_t"]
    zt = zt[zt <= zt[0] + ZOOM_PLOT_S + 1e-9]
    ax.axvspan(zt[0], zt[-1], color="0.2", alpha=0.35, lw=0, zorder=0.3)
    sym = {"x": r"$\tau_X$", "y": r"$\tau_Y$", "theta": r"$\tau_\theta$"}[axis]
    unit = "N·m" if axis == "theta" else "N"
    ax.set_ylabel(f"Generalised force {sym} ({unit})")
    ax.set_xlabel("Time (s)")
    first = data[ctrl[0]]
    ax.set_xlim(first["t"][0], first["t"][-1])
    ax.grid(True, alpha=0.35)
    h, lab = ax.get_legend_handles_labels()
    n = len(ctrl)
    order = [i for k in range(n) for i in (k, n + k)]  # per controller: band, then mean
    ax.legend(
        [h[i] for i in order],
        [lab[i] for i in order],
        loc="lower center",
        bbox_to_anchor=(0.62, 1.005),
        ncol=n,
        frameon=False,
        fontsize=8.5,
        handlelength=2.6,
        columnspacing=1.4,
        borderaxespad=0.2,
    )
    ax.set_title(
        f"computed from every control step ({stats_rate_text(data)})", loc="left", fontsize=8, color="0.25", pad=30
    )
    # zoom panel: the raw 1 kHz signal (zero-order hold) in the window marked on the left
    for k, c in enumerate(ctrl):
        d = data[c]
        m = (d["zoom_t"] >= zt[0] - 1e-9) & (d["zoom_t"] <= zt[-1] + 1e-9)
        axz.plot(
            (d["zoom_t"][m] - zt[0]) * 1e3,
            d["zoom_tau"][m, j],
            color=styles[c]["color"],
            ls=styles[c]["ls"],
            lw=1.0 if k == 0 else 1.4,
            drawstyle="steps-post",
            zorder=2 + k,
        )  # the smaller-amplitude AFHSM on top of SM's dashed square wave
    axz.axhline(0.0, color="0.4", lw=0.7, zorder=0.5)
    axz.set_xlabel(f"ms after t = {zt[0]:.4g} s")
    axz.set_ylabel(f"{sym} ({unit})", labelpad=1)
    axz.set_title(
        f"raw at {stats_rate_text(data)}: {(zt[-1] - zt[0]) * 1e3:.0f} ms\n(shaded band at left)", fontsize=8.5, pad=4
    )
    axz.tick_params(labelsize=8)
    axz.grid(True, alpha=0.35)


#: the limit is drawn inside the wheel panels when it lies within this factor of the data's peak;
#: beyond, the panels are fitted to the data and the limit is annotated as off scale
LIMIT_ON_SCALE = 1.5


def _draw_wheel(fig, spec, data, styles):
    """The four wheel torques: full-rate envelope, 0.5 s mean, and the limit ±tau_max (Eq 27).

    The panels are fitted to the data.  The limit is a line when it lies within
    :data:`LIMIT_ON_SCALE` of the peak; otherwise each panel names it, off scale, with
    the share of it that the peak reaches.
    """
    ctrl = list(data)
    for c in ctrl:
        require(data[c], WHEEL_KEYS, f"the wheel-torque figure of {c}")
    tmax = tau_limit(data)
    peak = max(float(np.max(np.abs(data[c][k]))) for c in ctrl for k in ("tau_wheel_env_lo", "tau_wheel_env_hi"))
    on_scale = tmax <= LIMIT_ON_SCALE * peak
    lim = 1.12 * (max(tmax, peak) if on_scale else max(peak, 1e-12))
    first = data[ctrl[0]]
    limit_label = rf"$\pm\tau_\mathrm{{max}}$ = {tmax:g} N·m (control.tau_wheel_max)"
    fig._limit_off_scale = not on_scale  # read by _title
    axes = []
    for i in range(4):
        r, col = divmod(i, 2)
        ax = fig.add_axes(
            [0.1 + 0.49 * col, 0.5 - 0.41 * r, 0.38, 0.31],
            sharex=axes[0] if axes else None,
            sharey=axes[0] if axes else None,
        )
        axes.append(ax)
        _bands(ax, data, styles, "tau_wheel", i)
        if on_scale:
            for sgn in (1, -1):
                ax.axhline(
                    sgn * tmax, color="black", ls="-.", lw=1.2, zorder=20, label=limit_label if sgn > 0 else None
                )
        else:
            ax.set_title(
                f"limit ±{tmax:g} N·m off scale (peak {100 * peak / tmax:.0f} %)",
                loc="right",
                fontsize=MIN_FONT_PT,
                color="0.1",
                pad=3,
            )
        ax.axhline(0.0, color="0.4", lw=0.7, zorder=0.5)
        ax.set_ylim(-lim, lim)
        ax.set_xlim(first["t"][0], first["t"][-1])
        ax.grid(True, alpha=0.35)
        ax.set_title(f"wheel {i + 1}", loc="left" if not on_scale else "center", fontsize=9, pad=3)
        ax.set_ylabel(f"$\\tau_{{{i + 1}}}$ (N·m)")
        if r == 1:
            ax.set_xlabel("Time (s)")
        else:
            ax.tick_params(labelbottom=False)
    h, lab = axes[0].get_legend_handles_labels()
    n = len(ctrl)
    order = [i for k in range(n) for i in (k, n + k)] + list(range(2 * n, len(h)))
    fig.legend(
        [h[i] for i in order],
        [lab[i] for i in order],
        loc="upper center",
        bbox_to_anchor=(0.5, 0.935),
        ncol=n + 1 if on_scale else n,
        frameon=False,
        fontsize=8.5,
        handlelength=2.6,
    )


_DRAW = {"pose": _draw_pose, "error": _draw_error, "tau": _draw_tau, "wheel": _draw_wheel}

# ----------------------------------------------------------------------------- output


def render_figure(spec: FigureSpec, data: dict, waypoints=None):
    """Draw one figure and return the Matplotlib ``Figure`` (no file written).

    ``data`` maps controller name -> series as returned by :func:`load_series`.
    Useful in notebooks (``display(fig)``); files are written by
    :func:`make_scenario_figures`.
    """
    ctrl = controller_order(data)
    data = {c: data[c] for c in ctrl}
    styles = style_of(ctrl)
    size = {"pose": FIGSIZE_POSE, "error": FIGSIZE_ERROR, "tau": FIGSIZE_TAU, "wheel": FIGSIZE_WHEEL}.get(
        spec.kind, FIGSIZE
    )
    with style_context():
        fig = _new_figure(size)
        if spec.kind == "xy":
            _draw_xy(fig, spec, data, styles, waypoints)
        elif spec.kind == "error":
            _draw_error(fig, spec, data, styles, intervals=_eq55_intervals_of(data, spec.axis))
        else:
            _DRAW[spec.kind](fig, spec, data, styles)
        _title(fig, spec)
    return fig


def _eq55_intervals_of(data: dict, axis: str):
    """AFHSM's Eq (55) failure intervals on ``axis`` from its NPZ, or None if it lacks the keys."""
    d = data.get("afhsm")
    if d is None or "lambda_o" not in d or "lambda_hat" not in d or "gamma" not in d.get("meta", {}):
        return None
    return _eq55_shading(d["t"], d["lambda_o"], d["lambda_hat"], d["meta"]["gamma"])[AXIS_INDEX[axis]]


def make_scenario_figures(
    scenario: str,
    npz_by_controller: dict,
    out_dir,
    first_figure: int | None = None,
    formats: Sequence[str] = FORMATS,
    *,
    waypoints=None,
    config=None,
) -> list[Path]:
    """Write the ten figures of one scenario; returns the written paths.

    Parameters
    ----------
    scenario : str
        Scenario name (a key of config ``scenarios``), used in titles and names.
    npz_by_controller : dict
        Controller name -> NPZ path, e.g. ``{"sm": ".../triangle_sm.npz",
        "afhsm": ".../triangle_afhsm.npz"}``.  All files are validated before
        anything is written (``ValueError`` naming file and key).
    out_dir : path
        Created if needed.
    first_figure : int or None
        Paper number of the XY figure (3 or 13): files ``fig03.png`` ...; None
        gives ``{scenario}_xy.png`` ... (see :func:`figure_specs`).
    formats : sequence of "png", "pdf"
    waypoints : (k, 2) array, optional
        Marked on the XY figure; default: ``scenarios.<scenario>.waypoints`` of
        ``config`` if the scenario is there, else none.  Pass ``[]`` for none.
    config : dict, path or None
        Only used to look up the waypoints (None = the default config).

    Returns
    -------
    list of Path, in figure order and, per figure, in the order of ``formats``.
    """
    specs = figure_specs(scenario, first_figure)
    formats = tuple(formats)
    if not formats:
        raise ValueError("formats is empty")
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown figure format {fmt!r} (supported: {', '.join(FORMATS)})")
    if not isinstance(npz_by_controller, dict) or not npz_by_controller:
        raise ValueError("npz_by_controller must be a non-empty dict controller -> NPZ path")
    paths = {str(c): Path(p) for c, p in npz_by_controller.items()}
    data = {c: load_series(p, controller=c, scenario=scenario) for c, p in paths.items()}
    check_same_desired({c: data[c] for c in controller_order(data)}, paths)
    if waypoints is None:
        try:
            waypoints = waypoints_from_config(scenario, config)
        except FileNotFoundError:
            if config is not None:  # a config the caller named must exist
                raise ValueError(f"config file '{config}' does not exist") from None
            waypoints = None  # installed without config/config.yaml: no waypoint markers
    else:
        waypoints = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    if waypoints is not None and len(waypoints):
        waypoints = waypoints_on_path(waypoints, data[controller_order(data)[0]], scenario)

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for spec in specs:
        with style_context():
            fig = render_figure(spec, data, waypoints)
            for fmt in formats:
                path = out_dir / f"{spec.stem}.{fmt}"
                save_atomic(fig, path, fmt)
                written.append(path)
    return written


# ----------------------------------------------------------------------------- CLI


def _parse_first_figure(text: str):
    if text.lower() in ("none", "-"):
        return None
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"--first-figure expects an integer or 'none', got {text!r}") from None


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm paper figure``."""
    ap = argparse.ArgumentParser(
        prog="afhsm paper figure",
        description="Reads the two runs' NPZ files of one scenario and the run's config; writes the paper's ten figures of that scenario and the wheel-torque figure (PNG + PDF).",
    )
    ap.add_argument("--scenario", required=True, help="scenario name (triangle, convex, ...)")
    ap.add_argument("--sm", help="NPZ of the SM run")
    ap.add_argument("--afhsm", help="NPZ of the AFHSM run")
    ap.add_argument(
        "--npz", action="append", default=[], metavar="CONTROLLER=PATH", help="NPZ of another controller (repeatable)"
    )
    output(ap, "--out", required=True, help="output folder")
    ap.add_argument(
        "--first-figure",
        default="none",
        help="paper number of the XY figure (3, 13) -> fig03.png ...; 'config' takes "
        "scenarios.<scenario>.first_figure of --config; default 'none': descriptive "
        "names ({scenario}_xy.png ...)",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: config/config.yaml)")
    ap.add_argument("--formats", default=",".join(FORMATS), help="comma-separated: png,pdf")
    return ap


@command("afhsm paper figure")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out, folder=True)  # before any rendering, not after it
    npz = {}
    if args.sm:
        npz["sm"] = args.sm
    if args.afhsm:
        npz["afhsm"] = args.afhsm
    for item in args.npz:
        name, sep, path = item.partition("=")
        if not sep or not name or not path:
            raise ValueError(f"--npz expects CONTROLLER=PATH, got {item!r}")
        npz[name] = path
    if not npz:
        raise ValueError("give at least one of --sm, --afhsm, --npz")
    if args.first_figure == "config":
        first = first_figure_from_config(args.scenario, args.config)
    else:
        first = _parse_first_figure(args.first_figure)
    formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())
    for p in make_scenario_figures(args.scenario, npz, args.out, first, formats, config=args.config):
        print(p)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
