"""Figures of the robustness study (report section "Robustness of the claims").

    afhsm robustness-figures --config C --dir results/robustness --sim-dir results/sim \\
        [--estimator-dir results/estimator] MC...

draws every figure from the tables of :mod:`afhsm.study.robustness` (no simulation).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import _libm  # noqa: E402
from .._cli import command  # noqa: E402
from .figures import COLOURS, LABELS  # noqa: E402
from .style import save_atomic, style_context  # noqa: E402

__all__ = [
    "hold_figure",
    "distribution_figure",
    "gain_map_figure",
    "claim_map_figure",
    "saturation_figure",
    "theory_figure",
    "main",
]

_SC_MARK = {0: "o", 1: "s", 2: "^", 3: "D"}


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_atomic(fig, path, "png")
    plt.close(fig)
    return path


def hold_figure(agg: list[dict], cfg: dict, path) -> Path:
    """Hold fraction of every claim against the uncertainty level, one panel per claim."""
    claims = list(dict.fromkeys(r["claim"] for r in agg))
    scenarios = list(cfg["scenarios"])
    with style_context():
        ncol = 3
        nrow = -(-len(claims) // ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(11, 2.6 * nrow), sharex=True, sharey=True, squeeze=False)
        for ax, claim in zip(axes.flat, claims, strict=True):
            for i, sc in enumerate(scenarios):
                rs = sorted((r for r in agg if r["claim"] == claim and r["scenario"] == sc), key=lambda r: r["u"])
                if not rs:
                    continue
                u = np.array([100 * float(r["u"]) for r in rs])
                f = np.array([float(r["fraction"]) for r in rs])
                lo = np.array([float(r["ci_low"]) for r in rs])
                hi = np.array([float(r["ci_high"]) for r in rs])
                off = (i - 0.5 * (len(scenarios) - 1)) * 1.2
                ax.errorbar(
                    u + off,
                    f,
                    yerr=[np.clip(f - lo, 0, None), np.clip(hi - f, 0, None)],
                    marker=_SC_MARK.get(i, "o"),
                    ms=4,
                    capsize=2,
                    lw=1,
                    label=sc,
                )
            ax.axvline(100 * float(cfg["uncertainty"]), color="0.6", ls=":", lw=1)
            ax.set_title(claim, fontsize=9)
            ax.set_ylim(-0.05, 1.05)
            ax.grid(alpha=0.3)
        for ax in axes.flat[len(claims) :]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("plant uncertainty level u (%)")
        for ax in axes[:, 0]:
            ax.set_ylabel("fraction of draws\nwhere the claim holds")
        axes.flat[0].legend(fontsize=8, loc="lower left")
        fig.suptitle(
            "Robustness: hold fraction of each paper claim vs uncertainty (95 % Wilson CI; "
            f"controllers designed for u = {100 * float(cfg['uncertainty']):.0f} %, dotted)",
            fontsize=10,
        )
        fig.tight_layout()
        return _save(fig, path)


def distribution_figure(rows: list[dict], cfg: dict, path) -> Path:
    """Distributions of the RMS position error and the control energy per controller and level."""
    levels = sorted({float(r["u"]) for r in rows})
    scenarios = list(cfg["scenarios"])
    with style_context():
        fig, axes = plt.subplots(2, len(scenarios), figsize=(11, 6.5), squeeze=False)
        for j, sc in enumerate(scenarios):
            for i, (metric, label) in enumerate(
                (("rmse_pos", "RMS position error (m)"), ("energy", "control energy ∫‖τ_wheel‖²dt (N² m² s)"))
            ):
                ax = axes[i, j]
                for k, ctl in enumerate(("sm", "afhsm")):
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
                    pos = np.arange(len(levels)) + (k - 0.5) * 0.35
                    bp = ax.boxplot(
                        data,
                        positions=pos,
                        widths=0.3,
                        patch_artist=True,
                        showfliers=True,
                        flierprops={"markersize": 2},
                    )
                    for b in bp["boxes"]:
                        b.set(facecolor=COLOURS[ctl], alpha=0.45)
                    ax.plot([], [], color=COLOURS[ctl], lw=6, alpha=0.45, label=LABELS[ctl])
                ax.set_xticks(range(len(levels)), [f"{100 * u:.0f}" for u in levels])
                ax.set_yscale("log")
                ax.set(xlabel="plant uncertainty level u (%)", ylabel=label, title=f"{sc}")
                ax.grid(alpha=0.3, which="both")
                ax.legend(fontsize=8)
        fig.suptitle("Monte Carlo: error and energy distributions per controller (draws that finished)", fontsize=10)
        fig.tight_layout()
        return _save(fig, path)


def gain_map_figure(rows: list[dict], cfg: dict, path) -> Path:
    """AFHSM/SM ratios over (AFHSM gain scale x adaptation rate): where error and energy claims hold."""
    rows = [r for r in rows if r["grid"] == "afhsm_gamma_x_eta"]
    scales = sorted({float(r["afhsm_gamma_scale"]) for r in rows})
    rates = sorted({float(r["eta"]) for r in rows})
    scenarios = list(cfg["scenarios"])
    with style_context():
        fig, axes = plt.subplots(2, len(scenarios), figsize=(11, 7.5), squeeze=False)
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
                im = ax.imshow(L, origin="lower", cmap="RdBu_r", vmin=-vmax, vmax=vmax, aspect="auto")
                for (a, b), z in np.ndenumerate(Z):
                    ax.text(
                        b,
                        a,
                        "div." if not np.isfinite(z) else f"{z:.2g}",
                        ha="center",
                        va="center",
                        fontsize=8,
                        color="black",
                    )
                ax.set_xticks(range(len(scales)), [f"{s:g}" for s in scales])
                ax.set_yticks(range(len(rates)), [f"{e:g}" for e in rates])
                ax.set(
                    xlabel="AFHSM switching gain / its Eq (55) design value",
                    ylabel="adaptation rate η (1/s²)",
                    title=f"{sc}: {label}",
                )
                fig.colorbar(im, ax=ax, label="log10 ratio (blue: AFHSM lower = claim holds)")
        fig.suptitle(
            "Gain sensitivity: where AFHSM beats SM (SM at its designed gain; "
            f"paper setting: scale 1, η = {cfg['control']['adaptation_rate']:g})",
            fontsize=10,
        )
        fig.tight_layout()
        return _save(fig, path)


def theory_figure(cfg: dict, sim_dir, path, estimator_dir=None) -> Path:
    """V(t) of Eq (46) for both controllers, and |e_d| against gamma (Eq 55) for AFHSM.

    With ``estimator_dir`` (the ``{scenario}.npz`` of :mod:`afhsm.study.estimator`) the right
    panels show 10 ms maxima of the 1 kHz |e_d| and of what the controller faces,
    |lambda_o - lambda_hat|; without it |e_d| at the NPZ samples.
    """
    from ..study.estimator import scenario_order

    scenarios = scenario_order(cfg)  # scenario 1 first
    with style_context():
        fig, axes = plt.subplots(len(scenarios), 2, figsize=(11, 3.4 * len(scenarios)), squeeze=False)
        for i, sc in enumerate(scenarios):
            ax = axes[i, 0]
            for ctl in ("sm", "afhsm"):
                d = np.load(Path(sim_dir) / f"{sc}_{ctl}.npz")
                ax.semilogy(d["t"], d["V"], color=COLOURS[ctl], label=LABELS[ctl])
            ax.set(xlabel="Time (s)", ylabel="V (Eq 46)", title=f"{sc}: Lyapunov function")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
            ax = axes[i, 1]
            d = np.load(Path(sim_dir) / f"{sc}_afhsm.npz")
            gamma = np.array(json.loads(str(d["meta"]))["gamma"])
            est = None
            if estimator_dir is not None:
                from .estimator_report import load_figure_data

                est = load_figure_data(Path(estimator_dir) / f"{sc}.npz")[1][
                    "afhsm/" + str(cfg["control"].get("membership_scaling", "none"))
                ]
            for k, (a, c) in enumerate(zip(("x", "y", "θ"), ("C0", "C2", "C4"), strict=True)):
                if est is None:
                    ax.semilogy(d["t"], np.abs(d["e_d"][:, k]) + 1e-12, color=c, lw=0.7, label=f"|e_d,{a}|")
                else:
                    ax.semilogy(
                        est["t"], est["e_d_max"][:, k] + 1e-12, color=c, lw=0.7, ls=":", label=f"|e_d,{a}| (Eq 55)"
                    )
                    ax.semilogy(
                        est["t"], est["gap_max"][:, k] + 1e-12, color=c, lw=0.9, label=f"|λ_o,{a} − λ̂_{a}| (faced)"
                    )
                ax.axhline(gamma[k], color=c, ls="--", lw=1.2, label=f"γ_{a} = {gamma[k]:.3g}")
            what = "γ > |e_d| along the AFHSM run" if est is None else "γ, |e_d|, |λ_o − λ̂|, AFHSM (10 ms max of 1 kHz)"
            ax.set(xlabel="Time (s)", ylabel="m/s², rad/s²", title=f"{sc}: Eq (55): {what}")
            ax.set_title(ax.get_title(), fontsize=9)
            ax.grid(alpha=0.3, which="both")
            if est is not None:  # room for the legend above the data
                ax.set_ylim(top=20.0 * float(np.max(gamma)))
            ax.legend(fontsize=6.5, ncol=3, loc="upper center")
        fig.suptitle("Theory checked numerically: V(t) and the switching-gain condition of Eq (55)", fontsize=10)
        fig.tight_layout()
        return _save(fig, path)


def saturation_figure(rows: list[dict], cfg: dict, path) -> Path:
    """RMS position error and final |Lambda| against the wheel-torque limit, per variant."""
    scenarios = list(cfg["scenarios"])
    styles = {
        "sm": (COLOURS["sm"], "-", "o"),
        "afhsm": (COLOURS["afhsm"], "-", "s"),
        "afhsm+projection": ("#2ca02c", "--", "^"),
        "afhsm+freeze": ("#9467bd", ":", "D"),
    }
    with style_context():
        fig, axes = plt.subplots(2, len(scenarios), figsize=(11, 6.5), squeeze=False)
        for j, sc in enumerate(scenarios):
            for var, (col, ls, mk) in styles.items():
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
                    axes[i, j].plot(t, y, color=col, ls=ls, marker=mk, ms=4, label=var)
                    for tt, yy, r in zip(t, y, rs, strict=True):
                        if r["status"] == "diverged":
                            axes[i, j].plot(tt, yy, "x", color="k", ms=9, mew=2)
            for i, lab in enumerate(("RMS position error (m)", "final max |Λ| (m/s²)")):
                ax = axes[i, j]
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.invert_xaxis()
                ax.set(xlabel="wheel-torque limit τ_max (N m)", ylabel=lab, title=f"{sc}")
                ax.grid(alpha=0.3, which="both")
            axes[0, j].plot([], [], "x", color="k", ms=9, mew=2, label="diverged (stopped)")
            axes[0, j].legend(fontsize=8)
        fig.suptitle("Saturation stress: tighter wheel-torque limits, with and without anti-windup", fontsize=10)
        fig.tight_layout()
        return _save(fig, path)


_SHORT = {
    "errors-position": "pos",
    "errors-heading": "head",
    "torque-rms": "rms",
    "torque-peak": "peak",
    "energy": "E",
    "smoothness": "TV",
    "bounded-position": "bpos",
    "bounded-heading": "bhead",
    "torque-saturation": "sat",
}


def claim_map_figure(rows: list[dict], cfg: dict, path) -> Path:
    """Per gain-map cell: how many of the paper's claims hold in every scenario, and which fail."""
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
    claims = sorted({k.split(":", 1)[1] for r in rows for k in r if k.startswith("holds:")})
    with style_context():
        fig, axes = plt.subplots(1, 2, figsize=(13, 6.5), squeeze=False)
        for ax, (grid, xk, yk, xl, yl) in zip(axes[0], grids, strict=True):
            rs = [r for r in rows if r["grid"] == grid]
            xs = sorted({float(r[xk]) for r in rs})
            ys = sorted({float(r[yk]) for r in rs})
            Z = np.full((len(ys), len(xs)), np.nan)
            for x in xs:
                for y in ys:
                    cell = [r for r in rs if float(r[xk]) == x and float(r[yk]) == y]
                    if not cell or any(str(r["diverged"]) in ("True", "1", "true") for r in cell):
                        ax.text(xs.index(x), ys.index(y), "div.", ha="center", va="center", fontsize=8)
                        continue
                    held = [c for c in claims if all(int(float(r.get(f"holds:{c}", 0))) for r in cell)]
                    Z[ys.index(y), xs.index(x)] = len(held)
                    codes = ["−" + _SHORT.get(c, c) for c in claims if c not in held]
                    fails = "\n".join(" ".join(codes[i : i + 2]) for i in range(0, len(codes), 2))
                    ax.text(
                        xs.index(x),
                        ys.index(y),
                        f"{len(held)}/{len(claims)}\n{fails}",
                        ha="center",
                        va="center",
                        fontsize=6.5,
                    )
            im = ax.imshow(Z, origin="lower", cmap="RdYlGn", vmin=0, vmax=len(claims), aspect="auto")
            ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
            ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
            ax.set(xlabel=xl, ylabel=yl)
            fig.colorbar(im, ax=ax, label="claims holding in every scenario")
        axes[0, 0].set_title("AFHSM gain × adaptation rate (SM at its design)", fontsize=9)
        axes[0, 1].set_title(f"SM gain × AFHSM gain (η = {cfg['control']['adaptation_rate']:g})", fontsize=9)
        fig.suptitle(
            "Gain sensitivity: which of the paper's claims hold in each cell (−x: claim x fails; "
            "pos/head: errors, rms/peak/E: torque, TV: smoothness, b…: bounded, sat: limit)",
            fontsize=9,
        )
        fig.tight_layout()
        return _save(fig, path)


# ----------------------------------------------------------------------------- CLI
@command("afhsm robustness-figures")
def main(argv=None) -> int:
    from ..config import load_config
    from ..study.robustness import read_csv

    ap = argparse.ArgumentParser(
        prog="afhsm robustness-figures",
        description="Draw every robustness figure: reads the config, the robustness CSVs, the Monte Carlo shards and the NPZ runs; writes the PNGs next to the CSVs (no simulation).",
    )
    ap.add_argument("--config", required=True)
    ap.add_argument("--dir", required=True, help="folder of hold_fractions/gainmap/saturation CSVs")
    ap.add_argument("--sim-dir", required=True)
    ap.add_argument(
        "--estimator-dir", default=None, help="folder of afhsm.study.estimator's {scenario}.npz (1 kHz data)"
    )
    ap.add_argument("shards", nargs="+")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    d = Path(args.dir)
    hold_figure(read_csv([d / "hold_fractions.csv"]), cfg, d / "hold_fractions.png")
    distribution_figure(read_csv(args.shards), cfg, d / "distributions.png")
    gm = read_csv([d / "gainmap.csv"])
    gain_map_figure(gm, cfg, d / "gainmap.png")
    claim_map_figure(gm, cfg, d / "gainmap_claims.png")
    saturation_figure(read_csv([d / "saturation.csv"]), cfg, d / "saturation.png")
    theory_figure(cfg, args.sim_dir, d / "theory.png", estimator_dir=args.estimator_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
