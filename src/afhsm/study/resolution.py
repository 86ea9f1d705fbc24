"""Numerical resolution of every judged metric: ``results/tables/resolution.csv``.

    python -m afhsm.study.resolution --config results/config.yaml --csv results/tables/resolution.csv

Each scenario x controller of the paper is rerun with the control period halved
(``dt_half``: ``control.rate_hz`` doubled) and with the plant RK4 substeps doubled
(``substeps_double``), the refinements of config ``verdicts.resolution_refinements``.
For every metric ``m`` of :data:`afhsm.metrics.METRIC_NAMES`

    rel_<refinement> = |m_refined - m| / |m|,        resolution = max over refinements,

and the same for the ratio ``afhsm/sm`` of each metric (rows with controller
``afhsm/sm``): that ratio is what a comparative claim judges, so its resolution
decides whether a comparison is a tie (paper_check's ``tie_rule``).

Column ``gamma_from`` says which switching gains the runs used: ``own`` (each
controller its own designed gain: the fair rule of the headline verdicts) or
``sm`` / ``afhsm`` (both controllers at that controller's designed gain: the
equal-gain experiment of :mod:`afhsm.study.ablation`, whose verdicts attribute each
advantage).  Each refinement redesigns the gains under the refined configuration,
as the experiment itself would.  Only ratio rows are written at equal gain.

``dt_half`` changes the discrete controller as well as the integration: for a
sign() law the sliding band and the total variation scale with dt.  Both
controllers are refined together, so the ratio's change measures how much a
verdict depends on the (assumed) control rate; ``substeps_double`` measures the
plant integration error alone.
"""

from __future__ import annotations

import argparse
import copy
import csv
import io
import math
import sys

from .._io import atomic_write_text
from ..config import default_config, load_config
from ..metrics import METRIC_NAMES
from ..simulate import Setup, SimulationDiverged, simulate

__all__ = ["REFINEMENTS", "refined_config", "relative_change", "resolution_rows", "rows_csv"]

#: refinement name -> how it changes the configuration
REFINEMENTS = {
    "dt_half": lambda ctl: ctl.__setitem__("rate_hz", 2 * ctl["rate_hz"]),
    "substeps_double": lambda ctl: ctl.__setitem__("substeps", 2 * ctl["substeps"]),
}
COLUMNS = (
    "scenario",
    "controller",
    "metric",
    "value",
    "value_dt_half",
    "value_substeps_double",
    "rel_dt_half",
    "rel_substeps_double",
    "resolution",
    "gamma_from",
)
#: which switching gains a row's runs used (see the module docstring)
GAMMA_FROM = ("own", "sm", "afhsm")


def refined_config(cfg: dict, refinement: str) -> dict:
    """A copy of ``cfg`` with one refinement applied (see :data:`REFINEMENTS`)."""
    if refinement not in REFINEMENTS:
        raise ValueError(f"unknown refinement {refinement!r}; expected one of {sorted(REFINEMENTS)}")
    out = copy.deepcopy(cfg)
    REFINEMENTS[refinement](out["control"])
    return out


def relative_change(base: float | None, refined: float | None) -> float | None:
    """``|refined - base| / |base|``; 0 when both are 0; None when undefined."""
    if base is None or refined is None:
        return None
    if base == 0.0:
        return 0.0 if refined == 0.0 else None
    r = abs(refined - base) / abs(base)
    return r if math.isfinite(r) else None


def _ratio(a: float, b: float) -> float | None:
    return a / b if b != 0.0 else None


def resolution_rows(cfg: dict, controllers=("sm", "afhsm"), proposed="afhsm", baseline="sm") -> list[dict]:
    """One row per scenario x (controller or ratio) x metric; see the module docstring."""
    refinements = list(cfg["verdicts"]["resolution_refinements"])
    configs = [("base", cfg)] + [(r, refined_config(cfg, r)) for r in refinements]
    ratio = f"{proposed}/{baseline}"
    rows = []
    for sc in cfg["scenarios"]:
        runs = {}  # gamma_from -> run name -> controller -> metrics
        for name, c in configs:
            gains = Setup.build(sc, baseline, c).gains  # both controllers' designed gains under c
            for src in GAMMA_FROM:
                kw = {} if src == "own" else {"gamma": tuple(gains[src])}
                runs.setdefault(src, {})[name] = {
                    ctl: simulate(sc, ctl, c, record=None, **kw).metrics for ctl in controllers
                }
        series = {("own", ctl): {n: runs["own"][n][ctl] for n in runs["own"]} for ctl in controllers}
        for src in GAMMA_FROM:
            series[(src, ratio)] = {
                n: {m: _ratio(r[proposed][m], r[baseline][m]) for m in METRIC_NAMES} for n, r in runs[src].items()
            }
        for (src, who), by_run in series.items():
            for m in METRIC_NAMES:
                base = by_run["base"][m]
                row = {"scenario": sc, "controller": who, "metric": m, "value": base, "gamma_from": src}
                rels = []
                for r in REFINEMENTS:
                    val = by_run[r][m] if r in by_run else None
                    rel = relative_change(base, val) if r in by_run else None
                    row[f"value_{r}"], row[f"rel_{r}"] = val, rel
                    if r in by_run:
                        rels.append(rel)
                row["resolution"] = None if any(x is None for x in rels) else max(rels)
                rows.append(row)
    return rows


def rows_csv(rows) -> str:
    """CSV text (``repr`` precision; empty cells for undefined values)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(
            {k: ("" if r[k] is None else repr(float(r[k])) if isinstance(r[k], float) else r[k]) for k in COLUMNS}
        )
    return buf.getvalue()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm resolution",
        description=(
            "Reads a config; reruns each scenario x controller with dt halved and the plant substeps "
            "doubled, at each controller's own gain and at both equal gains; writes the relative change "
            "of every metric and of every AFHSM/SM ratio (CSV, column gamma_from)."
        ),
    )
    ap.add_argument("--config", default=None, help="YAML config (default: config/config.yaml)")
    ap.add_argument("--csv", required=True, help="output CSV (results/tables/resolution.csv)")
    args = ap.parse_args(argv)
    try:
        cfg = load_config(args.config) if args.config else default_config()
        rows = resolution_rows(cfg)
    except (ValueError, SimulationDiverged, FileNotFoundError) as exc:
        print(f"afhsm.study.resolution: error: {exc}", file=sys.stderr)
        return 2
    atomic_write_text(args.csv, rows_csv(rows))
    judged = [r for r in rows if "/" in r["controller"] and r["gamma_from"] == "own" and r["resolution"] is not None]
    worst = max(judged, key=lambda r: r["resolution"])
    print(
        f"wrote {args.csv} ({len(rows)} rows); largest ratio resolution {worst['resolution']:.3g} "
        f"({worst['scenario']}, {worst['metric']})"
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
