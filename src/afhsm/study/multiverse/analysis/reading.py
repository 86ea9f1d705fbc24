"""Reading the analysis' inputs: the shards' runs, the flip-point parts, the verdicts by rule."""

from __future__ import annotations

from ....plumbing.tables_io import files_text, read_keyed_rows, refuse_missing
from ..runs import CONTROLLERS, SPREAD_ROW

_TEXT_COLUMNS = ("gain_rule", "scenario", "controller", "status")
_ROW_ORDER = (*CONTROLLERS, SPREAD_ROW)


#: the key of a run's row in the shards' runs_*.csv
RUN_KEY = ("point", "gain_rule", "scenario", "controller")
#: the key of a row of the flip-point parts
FLIP_KEY = ("gain_rule", "claim", "scenario", "choice")


def _read_runs(paths, rules=("fair",), arg: str | None = None) -> list[dict]:
    """The shards' runs, concatenated; a run given twice (in one shard or two) is refused,
    naming both files and lines (:func:`afhsm.plumbing.tables_io.read_keyed_rows`)."""
    rows = []
    # a shard without column gain_rule holds the fair rule's runs
    for r in read_keyed_rows(paths, RUN_KEY, arg=arg, what="multiverse runs CSV", defaults={"gain_rule": "fair"}):
        rows.append({k: (v if k in _TEXT_COLUMNS else (int(v) if k == "point" else float(v))) for k, v in r.items()})
    unknown = sorted({r["gain_rule"] for r in rows} - set(rules))
    if unknown:
        raise ValueError(f"runs of gain rule(s) {unknown} not in multiverse.gain_rules = {list(rules)}")
    rows.sort(
        key=lambda r: (
            r["point"],
            rules.index(r["gain_rule"]),
            r["scenario"],
            _ROW_ORDER.index(r["controller"]),
        )
    )
    return rows


def _read_flips(paths, rules, pairs, names) -> list[dict] | None:
    """The flip-point parts' rows (None without parts): each (rule, claim, scenario, choice) once,
    and every one of ``rules`` x ``pairs`` x choices ``names`` there; a part without column
    gain_rule holds the fair rule's rows."""
    if not paths:
        return None
    flips = read_keyed_rows(paths, FLIP_KEY, arg="--flips", what="flip points CSV", defaults={"gain_rule": "fair"})
    refuse_missing(
        {tuple(r[k] for k in FLIP_KEY) for r in flips},
        [(g, c, s, x) for g in rules for c, s in pairs for x in names],
        FLIP_KEY,
        files_text(paths, "--flips"),
    )
    return flips


def _read_by_rule(path) -> list[dict]:
    """The comparative claims' rows of verdicts_by_rule.csv, each (rule, claim, scenario) once."""
    rows = read_keyed_rows(
        path, ("rule", "claim", "scenario"), arg="--by-rule", what="verdicts by rule CSV", need=("kind", "status")
    )
    return [r for r in rows if r["kind"] == "claim" and r["status"] != "not_checkable"]
