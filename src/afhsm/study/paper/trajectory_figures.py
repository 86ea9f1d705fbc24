"""The path and pose figures of a scenario (:mod:`afhsm.study.paper.figures`): the XY path with heading arrows
and a zoom inset (Figs 3 / 13), and x, y, theta against time with a zoom panel (Figs 4-6 / 14-16).
"""

from __future__ import annotations

import numpy as np

from ...numerics import _libm
from ...render.style import MIN_FONT_PT
from .axes_helpers import legend_above, pick_free_spot, sample_period, style_inset
from .catalog import DESIRED_STYLE
from .series import axis_error, axis_series, error_unit, sparse_marks, transient_of


def draw_xy(fig, spec, data, styles, waypoints):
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
    legend_above(ax, ncol=3, handles=handles, labels=labels)

    _xy_inset(ax, data, styles, ctrl, widths, xs, ys, xd, yd, waypoints, span)


def _xy_inset(ax, data, styles, ctrl, widths, xs, ys, xd, yd, waypoints, span):
    """The XY figure's inset: a zoom on the largest deviation, if it is invisible at full scale."""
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
        spot = pick_free_spot(ax, xs, ys, (0.3, 0.42), avoid=rect)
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
        style_inset(ins)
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
    cap = max(tmax_frac * dur, 2 * sample_period(t))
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


def draw_pose(fig, spec, data, styles):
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
        legend_above(ax, ncol=len(h), handles=h, labels=lab)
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
    legend_above(ax, ncol=len(h), handles=h, labels=lab)
    # ticks and label on the right: the zoom panel has its own y scale, named like the main one's
    axz = fig.add_axes([0.735, 0.11, 0.175, 0.72])
    axz.ticklabel_format(useOffset=False)
    for k, c in enumerate(ctrl):
        tc = data[c]["t"]
        m = (tc >= t0 - 2 * sample_period(tc)) & (tc <= t1 + 2 * sample_period(tc))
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
    m = (tf >= t0 - 2 * sample_period(tf)) & (tf <= t1 + 2 * sample_period(tf))
    axz.plot(tf[m], desired[m], **DESIRED_STYLE, zorder=5)
    axz.set_xlim(t0, t1)
    axz.set_ylim(lo - padv, hi + padv)
    style_inset(axz)
    axz.yaxis.tick_right()
    axz.yaxis.set_label_position("right")
    axz.set_ylabel(ylab.replace("Heading angle θ", "θ"))
    axz.set_xlabel("Time (s)")
    unit, f = error_unit(emax, axis == "theta")
    after = f" for t ≥ {settled:.3g} s" if settled > 0 else ""
    axz.set_title(
        f"zoom: largest |e|{after}\n{emax * f:.3g} {unit} ({styles[worst]['label']})", fontsize=MIN_FONT_PT + 0.5, pad=4
    )
