"""Summary table of the runs: ``results/tables/summary.csv`` (+ an HTML rendering).

    python -m afhsm.study.tables --csv results/tables/summary.csv --html results/tables/summary.html \
        results/sim/triangle_sm.json results/sim/triangle_afhsm.json ...

Columns: ``scenario``, ``controller``, then every metric of
:data:`afhsm.metrics.METRIC_NAMES` (units in :mod:`afhsm.metrics`), then where each
settled window starts and where its maximum lies (:data:`afhsm.metrics.WINDOW_NAMES`, s).  Values are
written with ``repr`` precision so two runs of the same configuration give a
byte-identical file.
"""

from __future__ import annotations

import argparse
import csv
import html
import io
import json
import sys
from pathlib import Path

from .._cli import command
from .._io import atomic_write_text, reading
from ..metrics import METRIC_NAMES, WINDOW_NAMES

COLUMNS = METRIC_NAMES + WINDOW_NAMES

__all__ = ["read_runs", "summary_csv", "summary_html", "write_summary"]

#: the columns shown in the report's compact table, with units
REPORT_COLUMNS = (
    ("rmse_x", "RMSE x", "m"),
    ("rmse_y", "RMSE y", "m"),
    ("rmse_theta", "RMSE θ", "rad"),
    ("maxss_pos", "max |e_xy| after transient", "m"),
    ("tau_rms_x", "τ_X RMS", "N"),
    ("tau_rms_y", "τ_Y RMS", "N"),
    ("tau_rms_theta", "τ_θ RMS", "N m"),
    ("tau_peak_x", "τ_X peak", "N"),
    ("energy", "∫‖τ_wheel‖² dt", "N² m² s"),
    ("tv_x", "TV τ_X", "N"),
    ("work", "motor work", "J"),
    ("sat_frac", "saturated", "–"),
)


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
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["scenario", "controller", *COLUMNS])
    for r in rows:
        w.writerow([r["scenario"], r["controller"], *(repr(float(r[k])) for k in COLUMNS)])
    return buf.getvalue()


def summary_html(rows) -> str:
    """A compact HTML table (the report's), four significant digits."""
    head = "".join(
        f"<th>{html.escape(label)}<br><small>{html.escape(unit)}</small></th>" for _, label, unit in REPORT_COLUMNS
    )
    body = []
    for r in rows:
        cells = "".join(f"<td>{float(r[k]):.4g}</td>" for k, _, _ in REPORT_COLUMNS)
        body.append(f"<tr><td>{html.escape(r['scenario'])}</td><td>{html.escape(r['controller'])}</td>{cells}</tr>")
    return (
        f'<table class="summary"><thead><tr><th>scenario</th><th>controller</th>{head}</tr></thead>'
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def write_summary(json_paths, csv_path, html_path=None) -> list[dict]:
    rows = read_runs(json_paths)
    atomic_write_text(csv_path, summary_csv(rows))
    if html_path:
        atomic_write_text(html_path, summary_html(rows) + "\n")
    return rows


@command("afhsm tables")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm tables",
        description="Reads the metrics JSON files written by `afhsm run`; writes the summary table (CSV, optionally HTML).",
    )
    ap.add_argument("runs", nargs="+", help="metrics JSON files written by `afhsm run`")
    ap.add_argument("--csv", required=True)
    ap.add_argument("--html", default=None)
    args = ap.parse_args(argv)
    rows = write_summary(args.runs, args.csv, args.html)
    print(f"wrote {args.csv} ({len(rows)} rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
