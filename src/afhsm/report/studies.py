"""The sections of the report's studies: the fronts, the control rate, the settling at the end
of the hold and the robustness study (hold fractions, theory, baselines, saturation)."""

from __future__ import annotations

from pathlib import Path

from ..numerics import _libm
from ..render.embed import report_image as image
from .inputs import declared_runs, read_csv


def fronts_section(results: Path, figdir: Path, scenarios) -> dict | None:
    """The fronts: dominance per error claim and scenario, the all-claims-hold pairs, the figures."""
    d = results / "fronts"
    if not (d / "dominance.csv").is_file():
        return None
    dom = read_csv(d / "dominance.csv")
    pairs = read_csv(d / "all_hold_pairs.csv")
    groups: dict = {}
    for r in dom:
        key = (r["claim"].split("/")[0], r["scenario"])
        g = groups.setdefault(
            key, {"n": 0, "reproduced": 0, "not_reproduced": 0, "inconclusive": 0, "crossing": 0, "hv": []}
        )
        g["n"] += 1
        g[r["verdict"]] = g.get(r["verdict"], 0) + 1
        g["crossing"] += r["crossing"] == "True"
        if r["hypervolume_difference"]:
            g["hv"].append(float(r["hypervolume_difference"]))
    rows = [
        {
            "claim": c,
            "scenario": sc,
            "cells": [
                f"{g['reproduced']} of {g['n']}",
                g["not_reproduced"],
                g["crossing"],
                g["inconclusive"],
                f"{(min(g['hv']) if g['hv'] else float('nan')):.2f} … {(max(g['hv']) if g['hv'] else float('nan')):.2f}",
            ],
        }
        for (c, sc), g in groups.items()
    ]
    plist = "; ".join(
        f"AFHSM γ = {float(p['afhsm_gamma_scale']):.3g} × SM's fair γ with η = {float(p['afhsm_eta']):g} against SM at "
        f"{float(p['sm_gamma_scale']):.3g} ×"
        for p in pairs
    )
    figs = [
        {"image": image(p), "name": p.stem.replace("fronts_", "")}
        for p in [*(figdir / f"fronts_{sc}.png" for sc in scenarios), figdir / "fronts_matrix.png"]
        if p.is_file()
    ]
    return {"rows": rows, "n_pairs": len(pairs), "pairs": plist, "figures": figs}


def control_rate_section(results: Path, figdir: Path) -> dict | None:
    """The control-rate study: a physical choice, with each controller's dt slope."""
    path = results / "tables" / "control_rate.csv"
    if not path.is_file():
        return None
    from ..study.control_rate.runs import read_rows, slopes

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


def settling_section(cfg: dict, results: Path) -> dict:
    """Whether any error still grows at the end of the hold (from the runs' NPZ)."""
    import numpy as np

    from ..physics.metrics import end_trend

    hold = float(cfg["trajectory"].get("hold_s", 0.0))
    rows, growing = [], []
    for p in declared_runs(cfg, results, "npz"):
        with np.load(p) as z:
            t, e = z["t"], z["w"] - z["w_d"]
        scen, ctl = p.stem.rsplit("_", 1)
        pos = _libm.hypot(e[:, 0], e[:, 1])
        for name, sig, scale, unit in (("position", pos, 1e3, "mm"), ("heading", np.abs(e[:, 2]), 1e3, "mrad")):
            tr = end_trend(t, sig, window_s=2.0)
            if tr["growing"]:
                growing.append(f"{scen}/{ctl} {name}")
            rows.append(
                {
                    "cells": [
                        scen,
                        ctl,
                        name,
                        f"{tr['previous_max'] * scale:.3g} {unit}",
                        f"{tr['last_max'] * scale:.3g} {unit}",
                    ],
                    "growing": bool(tr["growing"]),
                }
            )
    return {"hold": f"{hold:g}", "growing": ", ".join(growing) if growing else None, "rows": rows}


def _table(rows: list[dict], cols: list[str]) -> dict:
    """A table of the CSV ``rows``' columns ``cols``: numbers to four significant digits."""

    def fmt(v):
        try:
            return f"{float(v):.4g}"
        except ValueError:
            return v

    return {"head": cols, "rows": [[fmt(r[c]) for c in cols] for r in rows]}


def robustness_section(cfg: dict, results: Path) -> dict:
    from ..study.robustness.runs import BASELINE_COLUMNS

    rdir = results / "robustness"
    agg = read_csv(rdir / "hold_fractions.csv")
    levels = sorted({float(r["u"]) for r in agg})
    keys = list(dict.fromkeys((r["claim"], r["scenario"]) for r in agg))
    cell = {(r["claim"], r["scenario"], float(r["u"])): r for r in agg}
    rows = []
    for claim, sc in keys:
        tds = []
        for u in levels:
            r = cell.get((claim, sc, u))
            if r is None:
                tds.append(None)
                continue
            f = float(r["fraction"])
            tds.append(
                {
                    "class": "good" if f >= 0.9 else "bad" if f <= 0.1 else "",
                    "fraction": f"{f:.2f}",
                    "interval": f"[{float(r['ci_low']):.2f}, {float(r['ci_high']):.2f}]",
                }
            )
        rows.append({"claim": claim, "scenario": sc, "cells": tds})
    div = {float(r["u"]): (r["draws"], r["valid_draws"], r["diverged_sm"], r["diverged_afhsm"]) for r in agg}
    rows.append(
        {"draws": [f"{d[0]} draws, {d[1]} valid; diverged SM {d[2]}, AFHSM {d[3]}" for u, d in sorted(div.items())]}
    )
    th_cols = [
        "scenario",
        "controller",
        "V0",
        "V_end",
        "frac_V_nonincreasing",
        "max_V_step_increase_over_max_V",
        "frac_condition_x",
        "frac_condition_y",
        "frac_condition_t",
        "frac_condition_all_axes",
        "frac_faced_x",
        "frac_faced_y",
        "frac_faced_t",
    ]
    sat_cols = [
        "scenario",
        "tau_wheel_max",
        "variant",
        "status",
        "t_stop",
        "rmse_pos",
        "rmse_theta",
        "sat_frac",
        "max_abs_Lambda",
    ]
    rb = cfg["robustness"]
    return {
        "u_percent": f"{100 * cfg['uncertainty']:.0f}",
        "draws_per_level": rb["draws_per_level"],
        "seed": rb["seed"],
        "levels": [f"u = {100 * u:.0f} %" for u in levels],
        "rows": rows,
        "theory": _table(read_csv(rdir / "theory.csv"), th_cols),
        "baselines": _table(read_csv(rdir / "baselines.csv"), ["scenario", "controller", "status", *BASELINE_COLUMNS]),
        "saturation": _table(read_csv(rdir / "saturation.csv"), sat_cols),
        "images": {
            name: image(rdir / f"{name}.png")
            for name in ("hold_fractions", "distributions", "gainmap", "gainmap_claims", "saturation", "theory")
        },
    }
