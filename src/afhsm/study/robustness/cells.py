"""What a cell of the robustness maps says (:mod:`afhsm.study.robustness.figures`): the ratio in a
gain-map cell and the short codes of the claims that fail in a claims-map cell, packed on lines; and the
study's section of the report (:func:`robustness_section`: the hold fractions, theory, baselines and
saturation tables, and the figures), which :mod:`afhsm.report` places on the page.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...render.embed import report_image as image
from ...render.inputs import read_csv

#: short codes of the claims in the cells of the claims map
SHORT = {
    "errors-position": "pos",
    "errors-heading": "head",
    "errors-bound": "bnd",
    "torque-rms": "rms",
    "torque-peak": "peak",
    "energy": "E",
    "smoothness": "TV",
    "bounded-position": "Bpos",
    "bounded-heading": "Bhead",
    "torque-saturation": "sat",
}


def pack(codes: list[str], width: int) -> list[str]:
    """The codes on lines of at most ``width`` characters (a longer code on a line of its own)."""
    lines: list[str] = []
    for c in codes:
        if lines and len(lines[-1]) + 1 + len(c) <= width:
            lines[-1] += " " + c
        else:
            lines.append(c)
    return lines


def ratio_text(z: float) -> str:
    """A ratio in a map cell: 2 significant figures, whole numbers from 10 on (no 1.3e+02)."""
    if not np.isfinite(z):
        return "div."
    return f"{z:.0f}" if z >= 10 else f"{z:.2g}"


# ------------------------------------------------------------ the report's section
def _table(rows: list[dict], cols: list[str]) -> dict:
    """A table of the CSV ``rows``' columns ``cols``: numbers to four significant digits."""

    def fmt(v):
        try:
            return f"{float(v):.4g}"
        except ValueError:
            return v

    return {"head": cols, "rows": [[fmt(r[c]) for c in cols] for r in rows]}


def robustness_section(cfg: dict, results: Path) -> dict:
    from .runs import BASELINE_COLUMNS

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
