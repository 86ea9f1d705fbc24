"""The study tables as the report shows them: the summary table and the equal-gain table.

    afhsm summary render --summary results/tables/summary.csv --out results/tables/summary.html

The studies write the data (:mod:`afhsm.study.summary.table`: ``summary.csv``;
:mod:`afhsm.study.ablation`: ``equal_gain.csv``); this module chooses the columns the
report shows and formats them (four significant digits), and the templates
``summary.html.j2`` / ``equal_gain.html.j2`` of :mod:`afhsm.render.html` draw them.
``afhsm summary render`` writes the summary table alone (``results/tables/summary.html``).
"""

from __future__ import annotations

import argparse
import sys

from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_text, read_rows, reading
from ...render.html import render
from ..ablation import COLUMNS as EQUAL_GAIN_METRICS
from ..ablation import equal_gain_ratios

__all__ = [
    "EQUAL_GAIN_COLUMNS",
    "SUMMARY_COLUMNS",
    "equal_gain_table",
    "main",
    "maxima_table",
    "read_summary",
    "summary_table",
]

#: the columns of the report's compact summary table, with units
SUMMARY_COLUMNS = (
    ("rmse_x", "RMSE x", "m"),
    ("rmse_y", "RMSE y", "m"),
    ("rmse_theta", "RMSE θ", "rad"),
    ("maxss_pos", "max |e_xy| after transient", "m"),
    ("tau_rms_x", "τ_X RMS", "N"),
    ("tau_rms_y", "τ_Y RMS", "N"),
    ("tau_rms_theta", "τ_θ RMS", "N m"),
    ("tau_peak_x", "τ_X peak", "N"),
    ("energy", "wheel ∫‖τ‖² dt", "N² m² s"),  # short words: the header breaks between them
    ("tv_x", "TV τ_X", "N"),
    ("work", "motor work", "J"),
    ("sat_frac", "saturated", "–"),
)

#: the metrics of the report's compact equal-gain table
EQUAL_GAIN_COLUMNS = ("rmse_x", "rmse_y", "rmse_theta", "maxss_pos", "tau_rms_x", "tau_rms_theta", "energy", "tv_x")


#: the units the report shows, from those of summary.csv: errors in mm and mrad, as the verdict and
#: maxima tables show them (millimetre-scale errors read without leading zeros; one unit per
#: quantity across the report's tables); the CSV keeps SI units
_SHOWN_UNIT = {"m": ("mm", 1e3), "rad": ("mrad", 1e3)}


def summary_table(rows) -> dict:
    """The summary table's data (``summary.html.j2``): ``rows`` of :func:`afhsm.study.summary.table.read_runs`
    or of ``summary.csv``, each metric to four significant digits, in the units of :data:`_SHOWN_UNIT`."""
    shown = [_SHOWN_UNIT.get(unit, (unit, 1.0)) for _, _, unit in SUMMARY_COLUMNS]
    return {
        "columns": [(label, u) for (_, label, _), (u, _f) in zip(SUMMARY_COLUMNS, shown, strict=True)],
        "rows": [
            [
                r["scenario"],
                r["controller"],
                *(f"{float(r[k]) * f:.4g}" for (k, _, _), (_u, f) in zip(SUMMARY_COLUMNS, shown, strict=True)),
            ]
            for r in rows
        ],
    }


def read_summary(path) -> dict:
    """:func:`summary_table` of ``summary.csv`` (ValueError naming the file for a table of another shape)."""
    what = "summary table (CSV of afhsm summary analyse)"
    rows = read_rows(path, ("scenario", "controller", *(k for k, _, _ in SUMMARY_COLUMNS)), what)
    with reading(path, what):
        return summary_table(rows)


#: the settled windows' axes as the maxima table names them, with the factor to its unit
_WINDOW_AXES = (
    ("x", "e_x", 1e3, "mm"),
    ("y", "e_y", 1e3, "mm"),
    ("theta", "e_θ", 1e3, "mrad"),
    ("pos", "‖e_xy‖", 1e3, "mm"),
)


def maxima_table(path, settle_s: float) -> dict:
    """Where each maximum after the transient lies (``maxima.html.j2``), from ``summary.csv``:
    per run and axis the settled window's start ``t_settle``, the maximum ``maxss`` and its
    time ``t_maxss`` (afhsm.physics.metrics).  A maximum less than ``settle_s`` after its window's
    start marks an error still falling at the run's end (the rule's fallback)."""
    what = "summary table (CSV of afhsm summary analyse)"
    keys = [f"{m}_{a}" for a, *_ in _WINDOW_AXES for m in ("maxss", "t_settle", "t_maxss")]
    rows = read_rows(path, ("scenario", "controller", *keys), what)
    out = []
    with reading(path, what):
        for r in rows:
            for a, name, f, unit in _WINDOW_AXES:
                t0, t1, v = (float(r[f"{m}_{a}"]) for m in ("t_settle", "t_maxss", "maxss"))
                out.append(
                    [
                        r["scenario"],
                        r["controller"],
                        name,
                        f"{v * f:.3g} {unit}",
                        f"{t0:.1f}",
                        f"{t1:.3f}",
                        "settled" if t1 - t0 >= settle_s - 1e-9 else "still falling at the end",
                    ]
                )
    return {"rows": out}


def equal_gain_table(path) -> dict:
    """The equal-gain table's data (``equal_gain.html.j2``) from ``equal_gain.csv``, and the
    AFHSM/SM ratio range of each shown metric at equal gamma."""
    what = "equal-gain table (CSV of afhsm ablation run)"
    need = ("scenario", "controller", "gamma_from", "gamma", *EQUAL_GAIN_METRICS)
    with reading(path, what):
        rows = [{**r, **{k: float(r[k]) for k in EQUAL_GAIN_METRICS}} for r in read_rows(path, need, what)]
    ratios = {k: v for k, v in equal_gain_ratios(rows).items() if k in EQUAL_GAIN_COLUMNS}
    return {
        "columns": EQUAL_GAIN_COLUMNS,
        "rows": [
            {
                "cells": [str(r[k]) for k in ("scenario", "controller", "gamma_from")],
                "gamma": str(r["gamma"]).replace(" ", ", "),
                "values": [f"{r[k]:.4g}" for k in EQUAL_GAIN_COLUMNS],
            }
            for r in rows
        ],
        "ratios": [(k, f"{lo:.3g}", f"{hi:.3g}") for k, (lo, hi) in ratios.items()],
    }


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm summary render``."""
    ap = argparse.ArgumentParser(
        prog="afhsm summary render",
        description="Reads the summary table (CSV of `afhsm summary analyse`); writes its compact HTML rendering.",
    )
    ap.add_argument("--summary", required=True, help="results/tables/summary.csv")
    output(ap, "--out", required=True, help="the HTML table, e.g. results/tables/summary.html")
    return ap


@command("afhsm summary render")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    out = atomic_write_text(args.out, render("summary.html.j2", summary=read_summary(args.summary)))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
