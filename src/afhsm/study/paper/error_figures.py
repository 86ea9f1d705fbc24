"""The tracking-error figures of a scenario (:mod:`afhsm.study.paper.figures`, Figs 7-9 / 17-19): the signed error
on a symmetric-log scale, the running maximum of |e| on a log scale, the Eq (55) failure intervals shaded.
"""

from __future__ import annotations

import math

import numpy as np

from ...numerics import detmath
from ...render.style import decade_ticks, pow10
from ..estimator.runs import eq55_fail_intervals
from .axes_helpers import log_axis, running_max, sample_period, window_samples
from .catalog import AXIS_INDEX, EQ55_STYLE, MEAN_WINDOW_S
from .series import axis_error, error_unit, sparse_marks, transient_of


def eq55_shading(t, lambda_o, lambda_hat, gamma) -> list[list[tuple[float, float]]]:
    """The spans to shade where AFHSM's Eq (55) condition fails, per axis.

    The intervals are the study's (:func:`afhsm.study.estimator.runs.eq55_fail_intervals`, the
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
    dt = sample_period(t)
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


def draw_error(fig, spec, data, styles, intervals=None):
    """Signed error on a symlog axis (both controllers visible) and running max |e| (log).

    ``intervals``: optional list of (t0, t1) in s shaded on both panels, the
    intervals where AFHSM's Eq (55) condition fails on this axis
    (:func:`eq55_shading`).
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
    envs = {c: running_max(np.abs(errs[c]), window_samples(data[c]["t"], MEAN_WINDOW_S)) * f for c in ctrl}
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
        log_axis(axl, floor, top * 1.5)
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
