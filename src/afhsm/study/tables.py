"""Summary table of the runs: ``results/tables/summary.csv``.

    python -m afhsm.study.tables --csv results/tables/summary.csv \
        results/sim/triangle_sm.json results/sim/triangle_afhsm.json ...

Columns: ``scenario``, ``controller``, then every metric of
:data:`afhsm.metrics.METRIC_NAMES` (units in :mod:`afhsm.metrics`), then where each
settled window starts and where its maximum lies (:data:`afhsm.metrics.WINDOW_NAMES`, s).  Values are
written with ``repr`` precision so two runs of the same configuration give a
byte-identical file.  The report's compact rendering (``results/tables/summary.html``,
``afhsm summary-table``) is :mod:`afhsm.render.tables`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .._cli import command
from .._io import atomic_write_text, csv_text, reading
from ..metrics import METRIC_NAMES, WINDOW_NAMES

COLUMNS = METRIC_NAMES + WINDOW_NAMES

__all__ = ["read_runs", "summary_csv", "write_summary"]


def read_runs(paths) -> list[dict]:
    """Rows ``{"scenario", "controller", <metrics>}`` from the CLI's JSON files."""
    rows = []
    for p in paths:
        with reading(p, "metrics JSON of afhsm run"):
            data = json.loads(Path(p).read_text())
            if not isinstance(data, dict):
                raise ValueError(f"top level is a {type(data).__name__}, not an object")
            row = {"scenario": data["scenario"], "controller": data["controller"]}
            row.update({k: data["metrics"][k] for k in COLUMNS})
        rows.append(row)
    return rows


def summary_csv(rows) -> str:
    """``summary.csv``: one row per run, every value with ``repr`` precision (:func:`afhsm._io.csv_text`)."""
    head = ("scenario", "controller")
    return csv_text(({**{k: r[k] for k in head}, **{k: float(r[k]) for k in COLUMNS}} for r in rows), [*head, *COLUMNS])


def write_summary(json_paths, csv_path) -> list[dict]:
    rows = read_runs(json_paths)
    atomic_write_text(csv_path, summary_csv(rows))
    return rows


@command("afhsm tables")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm tables",
        description="Reads the metrics JSON files written by `afhsm run`; writes the summary table (CSV; "
        "its HTML rendering is `afhsm summary-table`).",
    )
    ap.add_argument("runs", nargs="+", help="metrics JSON files written by `afhsm run`")
    ap.add_argument("--csv", required=True)
    args = ap.parse_args(argv)
    rows = write_summary(args.runs, args.csv)
    print(f"wrote {args.csv} ({len(rows)} rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
