"""Summary table of the runs: ``results/tables/summary.csv``.

    afhsm summary analyse --out results/tables/summary.csv \
        results/sim/triangle_sm.json results/sim/triangle_afhsm.json ...

Columns: ``scenario``, ``controller``, then every metric of
:data:`afhsm.physics.metrics.METRIC_NAMES` (units in :mod:`afhsm.physics.metrics`), then where each
settled window starts and where its maximum lies (:data:`afhsm.physics.metrics.WINDOW_NAMES`, s).  Values are
written with ``repr`` precision so two runs of the same configuration give a
byte-identical file.  The report's compact rendering (``results/tables/summary.html``,
``afhsm summary render``) is :mod:`afhsm.study.summary.html`.
"""

from __future__ import annotations

import argparse
import json
import sys

from ...physics.metrics import METRIC_NAMES, WINDOW_NAMES
from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_text, csv_text, reading
from ...plumbing.tables_io import InputFileError, read_text, refuse_duplicates, refuse_missing

COLUMNS = METRIC_NAMES + WINDOW_NAMES

__all__ = ["read_runs", "summary_csv", "write_summary"]


KEY = ("scenario", "controller")


def read_runs(paths, arg: str | None = "runs") -> list[dict]:
    """Rows ``{"scenario", "controller", <metrics>}`` from the CLI's JSON files.

    One run per (scenario, controller), and a run of every controller given for every
    scenario given: a run given twice, or a pair no file gives, raises
    :class:`~afhsm.plumbing.tables_io.InputFileError` naming the key and the files.
    """
    rows, keyed = [], []
    for i, p in enumerate(paths):
        with reading(p, "metrics JSON of afhsm run"):
            data = json.loads(read_text(p, arg, what="metrics JSON of afhsm run", empty=False))
            if not isinstance(data, dict):
                raise ValueError(f"top level is a {type(data).__name__}, not an object")
            row = {"scenario": data["scenario"], "controller": data["controller"]}
            row.update({k: data["metrics"][k] for k in COLUMNS})
        rows.append(row)
        keyed.append(((str(row["scenario"]), str(row["controller"])), f"{p} (run {i + 1} of {len(paths)})"))
    where = f"argument {arg}" if arg else "runs"
    try:
        seen = refuse_duplicates(keyed, KEY, what="run")
    except InputFileError as exc:
        raise InputFileError(f"{where}: {exc}") from None
    scenarios, controllers = (list(dict.fromkeys(k[j] for k in seen)) for j in (0, 1))
    refuse_missing(
        seen,
        [(s, c) for s in scenarios for c in controllers],
        KEY,
        f"{where}: every scenario given needs a run of every controller given",
        "run",
    )
    return rows


def summary_csv(rows) -> str:
    """``summary.csv``: one row per run, every value with ``repr`` precision (:func:`afhsm.plumbing._io.csv_text`)."""
    head = ("scenario", "controller")
    return csv_text(({**{k: r[k] for k in head}, **{k: float(r[k]) for k in COLUMNS}} for r in rows), [*head, *COLUMNS])


def write_summary(json_paths, csv_path) -> list[dict]:
    """Write the summary table of the runs' JSON files (what ``afhsm summary analyse`` does).

    Parameters
    ----------
    json_paths : iterable of path
        One JSON per scenario x controller run (``afhsm run --out-json``).
    csv_path : path
        The ``summary.csv`` written (atomically).

    Returns
    -------
    list of dict
        The rows written (:func:`read_runs`).

    Raises
    ------
    afhsm.plumbing.tables_io.InputFileError
        A run given twice, or a scenario x controller pair no file gives (:func:`read_runs`).

    See Also
    --------
    paper_check.evaluate : judges these rows.

    Examples
    --------
    Two runs of one 12 s L-shaped scenario (then the 10 s hold), written as ``afhsm run --json``
    writes them (its ``meta`` left out), then summarised:

    >>> import copy, json, pathlib, tempfile, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> tmp = tempfile.TemporaryDirectory()
    >>> paths = []
    >>> for ctl in ("sm", "afhsm"):
    ...     m = afhsm.simulate("short", ctl, cfg, record=None).metrics
    ...     paths.append(pathlib.Path(tmp.name, f"short_{ctl}.json"))
    ...     _ = paths[-1].write_text(json.dumps({"scenario": "short", "controller": ctl, "metrics": m}))
    >>> rows = write_summary(paths, pathlib.Path(tmp.name, "summary.csv"))
    >>> [(r["controller"], round(r["rmse_x"], 4)) for r in rows]
    [('sm', 0.0537), ('afhsm', 0.0553)]
    >>> pathlib.Path(tmp.name, "summary.csv").read_text().splitlines()[0][:40]
    'scenario,controller,rmse_x,rmse_y,rmse_t'
    >>> write_summary(paths[:1] * 2, pathlib.Path(tmp.name, "twice.csv"))
    Traceback (most recent call last):
    ...
    afhsm.plumbing.tables_io.InputFileError: argument runs: duplicate run scenario='short', controller='sm': ...
    >>> tmp.cleanup()
    """
    rows = read_runs(json_paths)
    atomic_write_text(csv_path, summary_csv(rows))
    return rows


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm summary analyse``."""
    ap = argparse.ArgumentParser(
        prog="afhsm summary analyse",
        description="Reads the metrics JSON files written by `afhsm run`; writes the summary table (CSV; "
        "its HTML rendering is `afhsm summary render`).",
    )
    ap.add_argument("runs", nargs="+", help="metrics JSON files written by `afhsm run`")
    output(ap, "--out", required=True, help="output CSV (results/tables/summary.csv)")
    return ap


@command("afhsm summary analyse")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    rows = write_summary(args.runs, args.out)
    print(f"wrote {args.out} ({len(rows)} rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
