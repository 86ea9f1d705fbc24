"""The report's section on the paper's runs themselves: the settling at the end of the hold (the
studies' sections live with their studies: ``afhsm.study.<study>.figures``)."""

from __future__ import annotations

from pathlib import Path

from ..numerics import _libm
from ..render.inputs import declared_runs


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
