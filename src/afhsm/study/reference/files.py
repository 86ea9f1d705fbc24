"""What the reference check compares: the tables and JSON files under results/, the figures and their data."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ...plumbing.tables_io import read_keyed_table

CLASSES = ("EXACT", "NUMERIC", "EDGE", "DIFFERENT")
#: tables compared (path under results/, key columns of a row)
TABLES = {
    "tables/summary.csv": ("scenario", "controller"),
    "tables/equal_gain.csv": ("scenario", "controller", "gamma_from"),
    "tables/gain_rules.csv": ("rule", "scenario", "controller"),
    "tables/verdicts_by_rule.csv": ("rule", "claim", "scenario"),
    "tables/resolution.csv": ("scenario", "controller", "metric", "gamma_from"),
    "tables/control_rate.csv": ("scenario", "controller", "rate_hz"),
    "tables/matched_effort.csv": ("scenario", "controller", "quantity", "axis"),
    "fronts/runs.csv": ("scenario", "controller", "setting"),
    "fronts/dominance.csv": ("claim", "scenario", "error_metric", "effort_metric"),
    "fronts/all_hold_pairs.csv": ("afhsm_setting", "sm_setting"),
    "multiverse/hold_fractions.csv": ("claim", "scenario"),
    "multiverse/hold_fractions_by_rule.csv": ("gain_rule", "claim", "scenario"),
    "multiverse/flip_points.csv": ("claim", "scenario", "choice"),
    "multiverse/flip_points_by_rule.csv": ("gain_rule", "claim", "scenario", "choice"),
    "multiverse/sensitivity.csv": ("claim", "scenario", "choice"),
    "multiverse/runs.csv": ("point", "gain_rule", "scenario", "controller"),
    "multiverse/verdicts.csv": ("point", "claim", "scenario"),
}
#: tables whose differences an EDGE class may explain (derived from the multiverse runs)
_DERIVED = (
    "multiverse/hold_fractions.csv",
    "multiverse/hold_fractions_by_rule.csv",
    "multiverse/sensitivity.csv",
    "multiverse/joint.json",
)
JSONS = ("paper_check.json", "multiverse/joint.json")
#: kept in reference/ for README's and docs' generated sentences (afhsm docs update), not compared:
#: the one-change search is a finding built on the multiverse's verdicts, which are compared
KEPT = ("multiverse/one_change.json", "multiverse/one_change.csv")


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _figures(figdir: Path, names=None) -> dict:
    """sha256 of the figures ``names`` (every PNG of ``figdir`` when None: refresh only)."""
    paths = sorted(figdir.glob("*.png")) if names is None else [figdir / n for n in sorted(names)]
    return {p.name: _sha(p) for p in paths if p.is_file()}


def _figure_data(figdir: Path, names=None) -> dict:
    """The figure-data summaries of ``names`` (every ``*.data.json`` of ``figdir`` when None)."""
    out = {}
    if names is None:
        paths = sorted(figdir.glob("*.data.json"))
    else:
        paths = [figdir / n.replace(".png", ".data.json") for n in sorted(names)]
    for p in paths:
        if not p.is_file():
            continue
        try:
            out[p.name.replace(".data.json", ".png")] = json.loads(p.read_text())
        except ValueError:
            out[p.name.replace(".data.json", ".png")] = {"sha256": "unreadable"}
    return out


def _rows(path: Path, keys: tuple) -> tuple[list, dict]:
    """The header and ``{key: row}`` of a table; :class:`~afhsm.plumbing.tables_io.InputFileError` on a
    key given twice (a dict would keep the last row, and hide an altered one before it).  A key
    column the table does not have reads as "" (a table without ``gain_rule``: the fair rule)."""
    cols, rows = read_keyed_table(path, keys, what="table", defaults=dict.fromkeys(keys, ""))
    return cols, {tuple(r.get(k) or "" for k in keys): r for r in rows}
