"""Errors and effort against the control rate: ``results/tables/control_rate.csv``.

    afhsm control-rate run --config results/config.yaml --out results/tables/control_rate.csv

The control period dt of a sampled-data controller is part of its definition,
not a numerical tolerance: a sign() law's discrete sliding band is ~gamma b dt, so
SM's errors and its total variation scale with dt, while a linear law's do not.
This study reruns both controllers of every scenario, each at its own fair gain
(designed once at ``control.rate_hz``, so that only dt changes), at every rate of config
``verdicts.control_rates_hz``, and fits each metric's dt slope
``d log m / d log dt`` (least squares over the rates): 1 means the metric halves
when dt halves.  The figure is drawn by :mod:`afhsm.study.control_rate.figures`.
"""

from __future__ import annotations

import argparse
import copy
import csv
import math
import sys

from ...config import resolve_config
from ...engine.setup import prepare
from ...engine.simulate import Setup, simulate
from ...numerics import detmath
from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_text, check_output, csv_text, reading

__all__ = ["METRICS", "rate_rows", "dt_slope", "slopes", "rows_csv", "read_rows"]

#: metrics of the study: the judged errors and the effort measures of the claims
METRICS = ("rmse_x", "rmse_y", "rmse_theta", "maxss_pos", "tau_rms_x", "energy", "tv_x")
COLUMNS = ("scenario", "controller", "rate_hz", "dt", *METRICS)


def rate_rows(cfg: dict, controllers=("sm", "afhsm")) -> list[dict]:
    """One row per scenario x controller x control rate of ``verdicts.control_rates_hz``.

    Each controller keeps the gamma designed at the configured rate, so only dt varies.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration (:func:`afhsm.config.resolve_config`).
    controllers : sequence of str
        Controllers to run (default SM and AFHSM).

    Returns
    -------
    list of dict
        ``scenario``, ``controller``, ``rate_hz`` (Hz), ``dt`` (s) and the metrics of
        ``METRICS`` (units of :mod:`afhsm.physics.metrics`); the rows of ``control_rate.csv``.

    See Also
    --------
    slopes : the log-log slope of each metric against dt.

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold) instead of the paper's two, at three rates:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> cfg["verdicts"]["control_rates_hz"] = [500, 1000, 2000]
    >>> rows = rate_rows(cfg)
    >>> [(r["controller"], r["rate_hz"], r["dt"]) for r in rows][:3]
    [('sm', 500.0, 0.002), ('afhsm', 500.0, 0.002), ('sm', 1000.0, 0.001)]

    The total variation of a sign() law grows as 1/dt (slope -1 against dt):

    >>> s = slopes(rows)
    >>> round(s[("short", "sm", "tv_x")], 2), round(s[("short", "afhsm", "tv_x")], 2)
    (-1.0, -1.0)
    """
    rows = []
    base = {sc: prepare(sc, cfg) for sc in cfg["scenarios"]}
    gains = {sc: Setup.build(sc, "sm", cfg, prepared=base[sc]).gains for sc in cfg["scenarios"]}
    for rate in cfg["verdicts"]["control_rates_hz"]:
        c = copy.deepcopy(cfg)
        c["control"]["rate_hz"] = float(rate)
        for sc in cfg["scenarios"]:
            p = prepare(sc, c, near=base[sc])  # this rate's samples and a priori design, once for its controllers
            for ctl in controllers:
                m = simulate(sc, ctl, c, record=None, prepared=p, gamma=tuple(gains[sc][ctl])).metrics
                rows.append(
                    {"scenario": sc, "controller": ctl, "rate_hz": float(rate), "dt": 1.0 / float(rate)}
                    | {k: float(m[k]) for k in METRICS}
                )
    return rows


def dt_slope(dts, values) -> float | None:
    """Least-squares slope of log(value) against log(dt); None when a value is not > 0.

    Examples
    --------
    >>> round(dt_slope([0.001, 0.002, 0.004], [1.0, 2.0, 4.0]), 12), dt_slope([0.001, 0.002], [0.0, 1.0])
    (1.0, None)
    """
    if any(not (v > 0 and math.isfinite(v)) for v in values) or len(dts) < 2:
        return None
    # detmath's log: the slope's bits do not depend on the C library
    x = [detmath.log(float(d)) for d in dts]
    y = [detmath.log(float(v)) for v in values]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    sxx = sum((a - mx) ** 2 for a in x)
    return sum((a - mx) * (b - my) for a, b in zip(x, y, strict=True)) / sxx


def slopes(rows) -> dict:
    """``{(scenario, controller, metric): dt slope}`` over the rates of ``rows``."""
    out = {}
    for sc in dict.fromkeys(r["scenario"] for r in rows):
        for ctl in dict.fromkeys(r["controller"] for r in rows):
            mine = sorted((r for r in rows if r["scenario"] == sc and r["controller"] == ctl), key=lambda r: r["dt"])
            for m in METRICS:
                out[(sc, ctl, m)] = dt_slope([float(r["dt"]) for r in mine], [float(r[m]) for r in mine])
    return out


def rows_csv(rows) -> str:
    return csv_text(rows, COLUMNS, extra="ignore")


def read_rows(path) -> list[dict]:
    """Rows of ``control_rate.csv`` with numeric columns as floats."""
    with open(path, newline="", encoding="utf-8") as fh, reading(path, "control-rate CSV"):
        rows = list(csv.DictReader(fh))
        for r in rows:
            for k in ("rate_hz", "dt", *METRICS):
                r[k] = float(r[k])
    return rows


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm control-rate run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm control-rate run",
        description=(
            "Reads a config; runs SM and AFHSM of every scenario at every rate of verdicts.control_rates_hz; "
            "writes the errors and effort per rate (CSV) and prints each metric's dt slope."
        ),
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    output(ap, "--out", required=True, help="output CSV (results/tables/control_rate.csv)")
    return ap


@command("afhsm control-rate run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = resolve_config(args.config)
    rows = rate_rows(cfg)
    atomic_write_text(args.out, rows_csv(rows))
    for (sc, ctl, m), s in slopes(rows).items():
        print(f"{sc:<9} {ctl:<6} {m:<11} dt slope {s:.3f}" if s is not None else f"{sc} {ctl} {m}: no slope")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
