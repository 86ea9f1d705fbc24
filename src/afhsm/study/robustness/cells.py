"""What a cell of the robustness maps says (:mod:`afhsm.study.robustness.figures`): the ratio in a
gain-map cell and the short codes of the claims that fail in a claims-map cell, packed on lines.
"""

from __future__ import annotations

import numpy as np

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
