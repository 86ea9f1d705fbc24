"""Where does the SM / AFHSM difference come from?  Equal-gain control experiment.

    afhsm ablation run --config results/config.yaml --out results/tables/equal_gain.csv

The two controllers differ in two things: the fuzzy adaptive estimator and the
switching gain (each from its own stability condition).  For every scenario this
runs the four combinations {SM, AFHSM} x {SM's gamma, AFHSM's gamma}, so that a
difference at equal gamma is the estimator's and a difference at equal
controller is the gain's.  The report's rendering of the table is
:func:`afhsm.study.summary.html.equal_gain_table`.
"""

from __future__ import annotations

import argparse
import sys

from ..config import resolve_config
from ..engine.setup import prepare
from ..engine.simulate import Setup, simulate
from ..physics.metrics import METRIC_NAMES
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output, csv_text

__all__ = ["COLUMNS", "equal_gain_ratios", "equal_gain_rows", "rows_csv"]

#: every metric, so that paper_check can judge each claim at equal gain (attribution)
COLUMNS = METRIC_NAMES


def equal_gain_rows(cfg) -> list[dict]:
    """One row per scenario x controller x gain source: SM and AFHSM at each other's gamma.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration (:func:`afhsm.config.resolve_config`).

    Returns
    -------
    list of dict
        ``scenario``, ``controller``, ``gamma_from`` ("sm" or "afhsm": whose a priori
        gamma was used), ``gamma`` (three numbers, m/s^2, m/s^2, rad/s^2, as text) and the metrics of
        ``COLUMNS`` (units of :mod:`afhsm.physics.metrics`); the rows of ``equal_gain.csv``.

    Raises
    ------
    afhsm.engine.simulate.SimulationDiverged
        When a run leaves its error bound.

    See Also
    --------
    equal_gain_ratios, paper_check.evaluate : which attributes verdicts with these rows.

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold) instead of the paper's two:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> rows = equal_gain_rows(cfg)
    >>> [(r["controller"], r["gamma_from"], r["gamma"], round(r["rmse_x"], 4)) for r in rows]
    [('sm', 'sm', '0.4979 0.698 3.53', 0.0537), ('sm', 'afhsm', '0.2965 0.3808 1.658', 0.0558),
     ('afhsm', 'sm', '0.4979 0.698 3.53', 0.0536), ('afhsm', 'afhsm', '0.2965 0.3808 1.658', 0.0553)]
    """
    rows = []
    for sc in cfg["scenarios"]:
        p = prepare(sc, cfg)  # the scenario's samples and a priori design, once for its five Setups
        gains = Setup.build(sc, "sm", cfg, prepared=p).gains
        for ctl in ("sm", "afhsm"):
            for src in ("sm", "afhsm"):
                m = simulate(sc, ctl, cfg, record=None, prepared=p, gamma=tuple(gains[src])).metrics
                rows.append(
                    {
                        "scenario": sc,
                        "controller": ctl,
                        "gamma_from": src,
                        "gamma": " ".join(f"{g:.4g}" for g in gains[src]),
                        **{k: m[k] for k in COLUMNS},
                    }
                )
    return rows


def rows_csv(rows) -> str:
    return csv_text(rows, ["scenario", "controller", "gamma_from", "gamma", *COLUMNS])


def equal_gain_ratios(rows) -> dict:
    """AFHSM/SM ratio of each metric at equal gamma: {metric: (min, max)} over scenarios and gains."""
    out = {}
    for k in COLUMNS:
        vals = []
        for r in rows:
            if r["controller"] != "afhsm":
                continue
            sm = next(
                x
                for x in rows
                if x["scenario"] == r["scenario"] and x["controller"] == "sm" and x["gamma_from"] == r["gamma_from"]
            )
            if float(sm[k]) > 0:
                vals.append(float(r[k]) / float(sm[k]))
        if vals:
            out[k] = (min(vals), max(vals))
    return out


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm ablation run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm ablation run",
        description="Reads the config; runs both controllers at both switching gains; writes the equal-gain table (CSV).",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    output(ap, "--out", required=True, help="output CSV (results/tables/equal_gain.csv)")
    return ap


@command("afhsm ablation run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = resolve_config(args.config)
    rows = equal_gain_rows(cfg)
    atomic_write_text(args.out, rows_csv(rows))
    print(rows_csv(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
