"""The torque figures of a scenario (:mod:`afhsm.study.paper.figures`): the generalised force per axis
(Figs 10-12 / 20-22) and the four wheel torques with the limit, full-rate envelopes and means.
"""

from __future__ import annotations

import numpy as np

from ...render.style import MIN_FONT_PT
from .catalog import AXIS_INDEX, MEAN_WINDOW_S, ZOOM_PLOT_S
from .series import require, sparse_marks, stats_rate_text, tau_limit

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


def draw_tau(fig, spec, data, styles):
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


def draw_wheel(fig, spec, data, styles):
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
