"""Figures of the robustness study (report section "Robustness of the claims").

    afhsm robustness figure --config C --out results/robustness --sim-dir results/sim \\
        [--estimator-dir results/estimator] MC...

draws every figure from the tables of :mod:`afhsm.study.robustness.runs` (no simulation).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...numerics import _libm, detmath  # noqa: E402
from ...plumbing._cli import command, output  # noqa: E402
from ...plumbing._io import check_output  # noqa: E402
from ...render.style import (  # noqa: E402
    CONTROLLER_STYLE,
    FIG_WIDTH_IN,
    decade_ticks,
    diverging_cmap,
    pow10,
    save_atomic,
    style_context,
    text_colour_on,
)
from ..paper.catalog import LABELS  # noqa: E402
from .cells import SHORT, pack, ratio_text  # noqa: E402

__all__ = [
    "hold_figure",
    "distribution_figure",
    "gain_map_figure",
    "claim_map_figure",
    "saturation_figure",
    "theory_figure",
    "claim_kinds",
    "main",
]


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_atomic(fig, path, "png")
    plt.close(fig)
    return path


#: scenarios in every robustness figure: colour, line style and marker (Okabe-Ito, greyscale-distinct).
#: Not blue and orange: the sensitivity figure gives those to the sign of mu (multiverse_report), and
#: not the controllers' vermillion / sky blue (style.CONTROLLER_STYLE)
_SC_STYLE = (
    {"color": "#009E73", "ls": "-", "marker": "o"},
    {"color": "#CC79A7", "ls": "--", "marker": "s"},
    {"color": "#000000", "ls": "-.", "marker": "^"},
    {"color": "#F0E442", "ls": ":", "marker": "D"},
)

#: paper_check's claims file, whose ``kind`` tells the comparative claims from the consistency checks
CLAIMS_FILE = Path(__file__).resolve().parents[4] / "paper_check" / "claims.yaml"


def claim_kinds(path=None) -> dict:
    """``{claim id: "claim" | "consistency"}`` of a claims file (default :data:`CLAIMS_FILE`)."""
    from ...plumbing.strict_yaml import load_yaml

    doc = load_yaml(Path(path or CLAIMS_FILE))
    return {c["id"]: c.get("kind", "claim") for c in doc["claims"]}


def _scenarios(cfg: dict, present) -> list[str]:
    """The scenarios of ``present`` in the paper's order (scenario 1 first)."""
    from ..estimator.runs import scenario_order

    order = [s for s in scenario_order(cfg) if s in present]
    return order + sorted(s for s in present if s not in order)


def hold_figure(agg: list[dict], cfg: dict, path, kinds: dict | None = None) -> Path:
    """Hold fraction against the uncertainty level: comparative claims and consistency checks apart.

    One panel per claim or check whose fraction is below 1 somewhere; those that hold in every
    valid draw at every level are listed beneath, not drawn flat.  ``kinds``: claim id ->
    ``"claim"`` / ``"consistency"`` (:func:`claim_kinds`; default: the repository's claims file).
    """
    kinds = claim_kinds() if kinds is None else kinds
    claims = list(dict.fromkeys(r["claim"] for r in agg))
    scenarios = _scenarios(cfg, {r["scenario"] for r in agg})
    flat = {c for c in claims if all(float(r["fraction"]) == 1.0 for r in agg if r["claim"] == c)}
    groups = [
        ("Comparative claims (AFHSM against SM)", [c for c in claims if kinds.get(c, "claim") == "claim"]),
        ("Consistency checks (limits, not claims)", [c for c in claims if kinds.get(c, "claim") != "claim"]),
    ]
    drawn = [(title, [c for c in members if c not in flat]) for title, members in groups]
    drawn = [(title, members) for title, members in drawn if members]
    ncol = 2  # two panels across the report's 7.9 in column (REPORT_WIDTH_PX)
    rows = [
        (title if i == 0 else "", members[i : i + ncol])
        for title, members in drawn
        for i in range(0, len(members), ncol)
    ]
    u_design = 100 * float(cfg["uncertainty"])
    with style_context():
        height = 3.0 * len(rows) + 2.6
        fig = plt.figure(figsize=(FIG_WIDTH_IN, height))
        top, bottom = 1 - 1.45 / height, 1.5 / height
        gs = fig.add_gridspec(len(rows), ncol, top=top, bottom=bottom, left=0.12, right=0.98, hspace=0.6, wspace=0.12)
        first = None
        for i, (title, members) in enumerate(rows):
            for j, claim in enumerate(members):
                ax = fig.add_subplot(gs[i, j], sharex=first, sharey=first)
                first = first or ax
                for k, sc in enumerate(scenarios):
                    rs = sorted((r for r in agg if r["claim"] == claim and r["scenario"] == sc), key=lambda r: r["u"])
                    if not rs:
                        continue
                    st = _SC_STYLE[k % len(_SC_STYLE)]
                    u = np.array([100 * float(r["u"]) for r in rs])
                    f = np.array([float(r["fraction"]) for r in rs])
                    lo = np.array([float(r["ci_low"]) for r in rs])
                    hi = np.array([float(r["ci_high"]) for r in rs])
                    off = (k - 0.5 * (len(scenarios) - 1)) * 1.2
                    ax.errorbar(
                        u + off,
                        f,
                        yerr=[np.clip(f - lo, 0, None), np.clip(hi - f, 0, None)],
                        color=st["color"],
                        ls=st["ls"],
                        marker=st["marker"],
                        ms=5,
                        capsize=2,
                        lw=1.2,
                        label=sc,
                    )
                ax.axvline(u_design, color="0.45", ls=":", lw=1)
                ax.set_title(claim, fontsize=10)
                ax.set_ylim(-0.05, 1.05)
                ax.grid(alpha=0.3)
                ax.set_xlabel("plant uncertainty level u (%)")
                if j == 0:
                    ax.set_ylabel("fraction of draws\nwhere it holds")
                else:
                    ax.tick_params(labelleft=False)
                if j == 0 and title:
                    box = ax.get_position()
                    fig.text(
                        box.x0, box.y1 + 0.42 / height, title, fontsize=10.5, weight="bold", ha="left", va="bottom"
                    )
        if first is not None:
            fig.legend(
                *first.get_legend_handles_labels(),
                loc="lower right",
                bbox_to_anchor=(0.98, top + 0.38 / height),
                ncol=len(scenarios),
                frameon=False,
            )
        # what holds everywhere, named rather than drawn as flat lines
        import textwrap

        notes = []
        for title, members in groups:
            always = [c for c in members if c in flat]
            if always:
                rs = [r for r in agg if r["claim"] in always]
                n_min = min(int(r["valid_draws"]) for r in rs)
                lo_min = min(float(r["ci_low"]) for r in rs)
                notes.append(
                    f"{title.split(' (')[0]} holding in every valid draw at every level in every scenario "
                    f"(not drawn): {', '.join(always)} (at least {n_min} draws per level; 95 % Wilson lower "
                    f"bound ≥ {lo_min:.2f})."
                )
        fig.text(
            0.012,
            0.1 / height,
            "\n".join(textwrap.fill(n, 105, break_on_hyphens=False) for n in notes),
            fontsize=9,
            va="bottom",
        )
        fig.suptitle(
            "Robustness: fraction of the Monte Carlo plant draws in which each claim\nholds, against the "
            f"uncertainty level (95 % Wilson intervals; controllers\ndesigned for u = {u_design:.0f} %, dotted)",
            fontsize=10.5,
            y=1 - 0.08 / height,
            va="top",
        )
        return _save(fig, path)


def distribution_figure(rows: list[dict], cfg: dict, path) -> Path:
    """Distributions of the RMS position error and the control energy per controller and level."""
    from matplotlib.patches import Patch

    levels = sorted({float(r["u"]) for r in rows})
    scenarios = _scenarios(cfg, {r["scenario"] for r in rows})
    with style_context():
        fig, axes = plt.subplots(2, len(scenarios), figsize=(FIG_WIDTH_IN, 7.2), squeeze=False)
        for j, sc in enumerate(scenarios):
            for i, (metric, label) in enumerate(
                (
                    ("rmse_pos", "RMS position error (m)"),
                    ("energy", "control energy\n" r"$\int\Vert\tau_\mathrm{wheel}\Vert^2\,dt$ (N² m² s)"),
                )
            ):
                ax = axes[i, j]
                lo, hi = math.inf, 0.0
                for k, ctl in enumerate(("sm", "afhsm")):
                    st = CONTROLLER_STYLE[ctl]
                    data = [
                        [
                            float(r[metric])
                            for r in rows
                            if r["scenario"] == sc
                            and r["controller"] == ctl
                            and float(r["u"]) == u
                            and int(r["status"]) == 0
                        ]
                        for u in levels
                    ]
                    vals = [v for d in data for v in d if v > 0]
                    if vals:
                        lo, hi = min(lo, min(vals)), max(hi, max(vals))
                    pos = np.arange(len(levels)) + (k - 0.5) * 0.35
                    bp = ax.boxplot(
                        data,
                        positions=pos,
                        widths=0.3,
                        patch_artist=True,
                        showfliers=True,
                        flierprops={"markersize": 3, "marker": st["marker"], "markeredgecolor": "0.2"},
                        medianprops={"color": "black", "lw": 1.6},
                    )
                    for b in bp["boxes"]:  # SM hatched, as the torque bands: the boxes differ without colour
                        b.set(facecolor=st["color"], alpha=0.55, hatch="////" if ctl == "sm" else None)
                ax.legend(
                    handles=[
                        Patch(facecolor=CONTROLLER_STYLE[c]["color"], alpha=0.55, hatch=h, label=LABELS[c])
                        for c, h in (("sm", "////"), ("afhsm", None))
                    ]
                    + [plt.Line2D([], [], color="black", lw=1.6, label="median")],
                    fontsize=8.5,
                )
                ax.set_xticks(range(len(levels)), [f"{100 * u:.0f}" for u in levels])
                ax.set_yscale("log")
                if hi > 0:
                    decade_ticks(ax.yaxis, *ax.get_ylim())
                ax.set(xlabel="plant uncertainty level u (%)", ylabel=label, title=f"{sc}")
                ax.grid(alpha=0.3, which="both")
        fig.suptitle("Monte Carlo: error and energy distributions per controller\n(draws that finished)", fontsize=10.5)
        fig.tight_layout()
        return _save(fig, path)


def gain_map_figure(rows: list[dict], cfg: dict, path) -> Path:
    """AFHSM/SM ratios over (AFHSM gain scale x adaptation rate): where error and energy claims hold."""
    from matplotlib.colors import Normalize

    rows = [r for r in rows if r["grid"] == "afhsm_gamma_x_eta"]
    scales = sorted({float(r["afhsm_gamma_scale"]) for r in rows})
    rates = sorted({float(r["eta"]) for r in rows})
    scenarios = _scenarios(cfg, {r["scenario"] for r in rows})
    cmap = diverging_cmap()
    with style_context():
        fig, axes = plt.subplots(2, len(scenarios), figsize=(FIG_WIDTH_IN, 8.4), squeeze=False)
        for j, sc in enumerate(scenarios):
            for i, (key, label) in enumerate(
                (("rmse_pos_ratio", "RMS position error AFHSM / SM"), ("energy_ratio", "control energy AFHSM / SM"))
            ):
                ax = axes[i, j]
                Z = np.full((len(rates), len(scales)), np.nan)
                for r in rows:
                    if r["scenario"] == sc and str(r["diverged"]) in ("False", "0", "false"):
                        Z[rates.index(float(r["eta"])), scales.index(float(r["afhsm_gamma_scale"]))] = float(r[key])
                L = _libm.log10(Z)
                vmax = np.nanmax(np.abs(L)) if np.isfinite(L).any() else 1.0
                norm = Normalize(-vmax, vmax)
                im = ax.imshow(L, origin="lower", cmap=cmap, norm=norm, aspect="auto")
                for (a, b), z in np.ndenumerate(Z):
                    colour = text_colour_on(cmap(norm(detmath.log10(z)))) if np.isfinite(z) and z > 0 else "black"
                    ax.text(b, a, ratio_text(z), ha="center", va="center", fontsize=9, color=colour)
                ax.set_xticks(range(len(scales)), [f"{s:g}" for s in scales])
                ax.set_yticks(range(len(rates)), [f"{e:g}" for e in rates])
                ax.set(
                    xlabel="AFHSM switching gain /\nits Eq (55) design value",
                    ylabel="adaptation rate η (1/s²)",
                    title=f"{sc}:\n{label}",
                )
                fig.colorbar(
                    im, ax=ax, label=r"$\log_{10}$ ratio (blue: AFHSM lower," "\nclaim holds; orange: SM lower)"
                )
        fig.suptitle(
            "Gain sensitivity: where AFHSM beats SM (SM at its designed gain;\n"
            f"paper setting: scale 1, η = {cfg['control']['adaptation_rate']:g})",
            fontsize=10.5,
        )
        fig.tight_layout()
        return _save(fig, path)


def theory_figure(cfg: dict, sim_dir, path, estimator_dir=None) -> Path:
    """V(t) of Eq (46) for both controllers, and |e_d| against gamma (Eq 55) for AFHSM.

    V is drawn as its running maximum over 0.5 s of the 10 ms samples: SM's V chatters
    by decades within each window, and the envelope is what the Lyapunov argument bounds.
    With ``estimator_dir`` (the ``{scenario}.npz`` of :mod:`afhsm.study.estimator.runs`) the right
    panels show 10 ms maxima of the 1 kHz |e_d| and of what the controller faces,
    |lambda_o - lambda_hat|; without it |e_d| at the NPZ samples.
    """
    from ..estimator.runs import scenario_order
    from ..paper.figures import MEAN_WINDOW_S, running_max

    scenarios = scenario_order(cfg)  # scenario 1 first
    axis_style = (("x", "#0072B2"), ("y", "#E69F00"), ("θ", "#CC79A7"))
    with style_context():
        # one column at the report's width: per scenario the V panel, then the Eq (55) panel
        fig, flat = plt.subplots(
            2 * len(scenarios), 1, figsize=(FIG_WIDTH_IN, 3.6 * 2 * len(scenarios) + 0.8), squeeze=False
        )
        axes = flat.reshape(len(scenarios), 2)
        for i, sc in enumerate(scenarios):
            ax = axes[i, 0]
            lo, hi = math.inf, 0.0
            for ctl in ("sm", "afhsm"):
                d = np.load(Path(sim_dir) / f"{sc}_{ctl}.npz")
                t, V = d["t"], d["V"]
                n = max(int(round(MEAN_WINDOW_S / float(np.median(np.diff(t))))) | 1, 1)
                env = running_max(V, n)
                st = CONTROLLER_STYLE[ctl]
                ax.plot(t, env, color=st["color"], ls=st["ls"], lw=1.8, label=f"{LABELS[ctl]}")
                pos = env[env > 0]
                if pos.size:
                    lo, hi = min(lo, float(pos.min())), max(hi, float(pos.max()))
            ax.set_yscale("log")
            if hi > 0:
                lo_e, hi_e = math.floor(detmath.log10(lo)), math.ceil(detmath.log10(hi))
                ax.set_ylim(pow10(lo_e), pow10(hi_e))
                decade_ticks(ax.yaxis, pow10(lo_e), pow10(hi_e))
            ax.set(
                xlabel="Time (s)",
                ylabel="V (Eq 46), max over 0.5 s",
                title=f"{sc}: Lyapunov function (SM: $S_1^T S_1 + S_2^T S_2$; AFHSM: with the trace term)",
            )
            ax.set_title(ax.get_title(), fontsize=9)
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=9)
            ax = axes[i, 1]
            d = np.load(Path(sim_dir) / f"{sc}_afhsm.npz")
            gamma = np.array(json.loads(str(d["meta"]))["gamma"])
            est = None
            if estimator_dir is not None:
                from ..estimator.figures import load_figure_data

                est = load_figure_data(Path(estimator_dir) / f"{sc}.npz")[1][
                    "afhsm/" + str(cfg["control"].get("membership_scaling", "none"))
                ]
            for k, (a, c) in enumerate(axis_style):
                m = {"x": "x", "y": "y", "θ": r"\theta"}[a]  # mathtext subscripts, no raw underscores
                if est is None:
                    ax.semilogy(d["t"], np.abs(d["e_d"][:, k]) + 1e-12, color=c, lw=0.8, label=f"$|e_{{d,{m}}}|$")
                else:
                    ax.semilogy(
                        est["t"],
                        est["e_d_max"][:, k] + 1e-12,
                        color=c,
                        lw=0.8,
                        ls=":",
                        label=f"$|e_{{d,{m}}}|$ (Eq 55)",
                    )
                    ax.semilogy(
                        est["t"],
                        est["gap_max"][:, k] + 1e-12,
                        color=c,
                        lw=1.0,
                        label=f"$|\\lambda_{{o,{m}}} - \\hat\\lambda_{{{m}}}|$ (faced)",
                    )
                ax.axhline(gamma[k], color=c, ls="--", lw=1.4, label=f"$\\gamma_{{{m}}}$ = {gamma[k]:.3g}")
            what = (
                r"$\gamma > |e_d|$ along the AFHSM run"
                if est is None
                else r"$\gamma$, $|e_d|$, $|\lambda_o - \hat\lambda|$, AFHSM (10 ms max of 1 kHz)"
            )
            ax.set(xlabel="Time (s)", ylabel="m/s², rad/s²", title=f"{sc}: Eq (55): {what}")
            ax.set_title(ax.get_title(), fontsize=9)
            ax.grid(alpha=0.3, which="both")
            lo_r, hi_r = ax.get_ylim()
            decade_ticks(ax.yaxis, lo_r, hi_r)
            ax.legend(fontsize=8.5, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.22), frameon=False)
        fig.suptitle(
            "Theory checked numerically: V(t) of SM and AFHSM, and the\nswitching-gain condition of Eq (55) for AFHSM",
            fontsize=10.5,
        )
        fig.tight_layout(rect=(0, 0, 1, 0.98))
        return _save(fig, path)


#: the saturation variants: colour, line style and marker (SM and AFHSM as in every figure)
_VARIANT_STYLE = {
    "sm": (CONTROLLER_STYLE["sm"]["color"], CONTROLLER_STYLE["sm"]["ls"], "o"),
    "afhsm": (CONTROLLER_STYLE["afhsm"]["color"], CONTROLLER_STYLE["afhsm"]["ls"], "s"),
    "afhsm+projection": ("#009E73", "-.", "^"),
    "afhsm+freeze": ("#CC79A7", ":", "D"),
}


def saturation_figure(rows: list[dict], cfg: dict, path) -> Path:
    """RMS position error and final |Lambda| against the wheel-torque limit, per variant."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    scenarios = _scenarios(cfg, {r["scenario"] for r in rows})
    limits = sorted({float(r["tau_wheel_max"]) for r in rows})
    labelled = []  # every limit tested is ticked; labels at least 0.14 decade apart (no overprinting)
    for v in limits:
        if not labelled or detmath.log10(v / labelled[-1]) >= 0.14:
            labelled.append(v)
    with style_context():
        fig, axes = plt.subplots(2, len(scenarios), figsize=(FIG_WIDTH_IN, 7.4), squeeze=False)
        for j, sc in enumerate(scenarios):
            for var, (col, ls, mk) in _VARIANT_STYLE.items():
                rs = sorted(
                    (r for r in rows if r["scenario"] == sc and r["variant"] == var),
                    key=lambda r: -float(r["tau_wheel_max"]),
                )
                if not rs:
                    continue
                t = [float(r["tau_wheel_max"]) for r in rs]
                for i, key in enumerate(("rmse_pos", "max_abs_Lambda")):
                    if key == "max_abs_Lambda" and var == "sm":
                        continue
                    y = [max(float(r[key]), 1e-6) for r in rs]
                    axes[i, j].plot(t, y, color=col, ls=ls, marker=mk, ms=5, lw=1.6, label=var)
                    for tt, yy, r in zip(t, y, rs, strict=True):
                        if r["status"] == "diverged":
                            axes[i, j].plot(tt, yy, "x", color="k", ms=9, mew=2)
            for i, lab in enumerate(("RMS position error (m)", "final max |Λ| (m/s²)")):
                ax = axes[i, j]
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.invert_xaxis()
                ax.xaxis.set_major_locator(FixedLocator(limits))  # the limits tested
                ax.xaxis.set_minor_locator(NullLocator())
                ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _p: f"{v:g}" if v in labelled else ""))
                lo_r, hi_r = ax.get_ylim()
                decade_ticks(ax.yaxis, lo_r, hi_r)
                ax.set(xlabel=r"wheel-torque limit $\tau_\mathrm{max}$ (N m)", ylabel=lab, title=f"{sc}")
                ax.grid(alpha=0.3, which="both")
            axes[0, j].plot([], [], "x", color="k", ms=9, mew=2, label="diverged (stopped)")
            axes[0, j].legend(fontsize=8.5)
        fig.suptitle("Saturation stress: tighter wheel-torque limits,\nwith and without anti-windup", fontsize=10.5)
        fig.tight_layout()
        return _save(fig, path)


def claim_map_figure(rows: list[dict], cfg: dict, path, kinds: dict | None = None) -> Path:
    """Per gain-map cell: how many of the paper's comparative claims hold in every scenario, and which
    claims or consistency checks fail there (``kinds``: :func:`claim_kinds`)."""
    from matplotlib.colors import Normalize

    kinds = claim_kinds() if kinds is None else kinds
    grids = (
        ("afhsm_gamma_x_eta", "afhsm_gamma_scale", "eta", "AFHSM γ / design value", "adaptation rate η (1/s²)"),
        (
            "sm_gamma_x_afhsm_gamma",
            "afhsm_gamma_scale",
            "sm_gamma_scale",
            "AFHSM γ / design value",
            "SM γ / design value",
        ),
    )
    named = sorted({k.split(":", 1)[1] for r in rows for k in r if k.startswith("holds:")})
    claims = [c for c in named if kinds.get(c, "claim") == "claim"]
    checks = [c for c in named if kinds.get(c, "claim") != "claim"]
    cmap = plt.get_cmap("cividis")
    norm = Normalize(0, len(claims))
    with style_context():
        # the two grids stacked, each the report column's width: the cells' 8 pt labels fit
        fig, axes = plt.subplots(2, 1, figsize=(FIG_WIDTH_IN, 11.0), squeeze=False)
        axes = axes.T
        for ax, (grid, xk, yk, xl, yl) in zip(axes[0], grids, strict=True):
            rs = [r for r in rows if r["grid"] == grid]
            xs = sorted({float(r[xk]) for r in rs})
            ys = sorted({float(r[yk]) for r in rs})
            Z = np.full((len(ys), len(xs)), np.nan)
            texts = {}
            for x in xs:
                for y in ys:
                    cell = [r for r in rs if float(r[xk]) == x and float(r[yk]) == y]
                    at = (ys.index(y), xs.index(x))
                    if not cell or any(str(r["diverged"]) in ("True", "1", "true") for r in cell):
                        texts[at] = "div."
                        continue
                    held = [c for c in named if all(int(float(r.get(f"holds:{c}", 0))) for r in cell)]
                    Z[at] = sum(c in held for c in claims)
                    codes = ["−" + SHORT.get(c, c) for c in claims + checks if c not in held]
                    fails = "\n".join(pack(codes, 10))
                    texts[at] = f"{int(Z[at])}/{len(claims)}" + (f"\n{fails}" if fails else "")
            im = ax.imshow(Z, origin="lower", cmap=cmap, norm=norm, aspect="auto")
            for (a, b), text in texts.items():
                colour = text_colour_on(cmap(norm(Z[a, b]))) if np.isfinite(Z[a, b]) else "black"
                ax.text(b, a, text, ha="center", va="center", fontsize=8, color=colour, linespacing=1.15)
            ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
            ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
            ax.set(xlabel=xl, ylabel=yl)
            fig.colorbar(im, ax=ax, label="comparative claims holding in every scenario", fraction=0.05, pad=0.03)
        axes[0, 0].set_title("AFHSM gain × adaptation rate (SM at its design)", fontsize=10)
        axes[0, 1].set_title(f"SM gain × AFHSM gain (η = {cfg['control']['adaptation_rate']:g})", fontsize=10)
        key = "codes: " + ", ".join(f"{SHORT.get(c, c)} = {c}" for c in claims)
        if checks:
            key += "; consistency checks: " + ", ".join(f"{SHORT.get(c, c)} = {c}" for c in checks)
        import textwrap

        fig.text(0.5, 0.01, textwrap.fill(key, 95), ha="center", va="bottom", fontsize=9)
        fig.suptitle(
            f"Gain sensitivity: how many of the {len(claims)} comparative claims hold in every scenario\n"
            "in each cell, and which claims (−code) or consistency checks fail there",
            fontsize=10,
        )
        fig.tight_layout(rect=(0, 0.07, 1, 1))
        return _save(fig, path)


# ----------------------------------------------------------------------------- CLI
def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm robustness figure``."""
    ap = argparse.ArgumentParser(
        prog="afhsm robustness figure",
        description="Draw every robustness figure: reads the config, the robustness CSVs, the claims file, the Monte Carlo shards and the NPZ runs; writes the PNGs (no simulation).",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    output(ap, "--out", required=True, help="output folder of the PNGs (results/robustness)")
    ap.add_argument(
        "--tables", default=None, help="folder of the hold_fractions/gainmap/saturation CSVs (default: --out)"
    )
    ap.add_argument("--sim-dir", required=True)
    ap.add_argument(
        "--estimator-dir", default=None, help="folder of afhsm.study.estimator.runs's {scenario}.npz (1 kHz data)"
    )
    ap.add_argument(
        "--claims",
        default=None,
        help="paper_check's claims file, whose kinds tell claims from consistency checks (default: the repository's)",
    )
    ap.add_argument("shards", nargs="+")
    return ap


@command("afhsm robustness figure")
def main(argv=None) -> int:
    from ...config import resolve_config
    from .runs import read_csv

    args = cli_parser().parse_args(argv)
    check_output(Path(args.out) / "hold_fractions.png")  # its figures go in --out: before any rendering
    cfg = resolve_config(args.config)
    d, t = Path(args.out), Path(args.tables if args.tables is not None else args.out)
    kinds = claim_kinds(args.claims)
    hold_figure(read_csv([t / "hold_fractions.csv"]), cfg, d / "hold_fractions.png", kinds)
    distribution_figure(read_csv(args.shards), cfg, d / "distributions.png")
    gm = read_csv([t / "gainmap.csv"])
    gain_map_figure(gm, cfg, d / "gainmap.png")
    claim_map_figure(gm, cfg, d / "gainmap_claims.png", kinds)
    saturation_figure(read_csv([t / "saturation.csv"]), cfg, d / "saturation.png")
    theory_figure(cfg, args.sim_dir, d / "theory.png", estimator_dir=args.estimator_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
