"""Loading and validating the three inputs of the paper check.

Every problem with an input raises :class:`InputError` with a message that names
the file, and the claim, column or row at fault; the CLI turns it into exit 2.

The tables (summary, resolution, equal gain, gain rules), the practical band and the config
values are read here; the claims file is loaded and validated by :mod:`paper_check.claims_file`
and the error is :mod:`paper_check.errors`'s, both importable from here as before.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .claims_file import (
    EXPECTED_VALUES,
    OPS,
    PRACTICAL_BAND_KEY,
    PRACTICAL_VALUES,
    ValidatedClaims,
    has_text,
    is_number,
    known_metrics,
    load_claims,
    load_yaml,
    validate_claims,
)
from .errors import InputError

__all__ = [
    "InputError",
    "EXPECTED_VALUES",
    "OPS",
    "known_metrics",
    "load_yaml",
    "load_claims",
    "validate_claims",
    "ValidatedClaims",
    "read_summary_csv",
    "index_summary",
    "config_value",
    "unjudged_rows",
    "read_resolution_csv",
    "read_csv_rows",
    "read_practical_band",
    "PRACTICAL_BAND_KEY",
    "PRACTICAL_VALUES",
]


# --------------------------------------------------------------------------- summary
def read_summary_csv(path: str | Path) -> list[dict]:
    """Rows of ``summary.csv`` as dictionaries (values still strings).

    Raises
    ------
    InputError
        If the file is missing, empty, not UTF-8, lacks the ``scenario``/``controller``
        columns or has a (scenario, controller) twice (both lines named).
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"summary file not found: {p}")
    reader = csv.DictReader(io.StringIO(_file_text(p, "summary CSV", encoding="utf-8-sig"), newline=""))
    if not reader.fieldnames:
        raise InputError(f"summary file {p} is empty (no header row)")
    dup = sorted({c for c in reader.fieldnames if reader.fieldnames.count(c) > 1})
    if dup:
        raise InputError(f"summary file {p}: duplicate column(s) {dup} in the header")
    for col in ("scenario", "controller"):
        if col not in reader.fieldnames:
            raise InputError(f"summary file {p}: missing column '{col}'")
    rows = _unique_rows(reader, ("scenario", "controller"), f"summary file {p}")
    for row in rows:
        for col in reader.fieldnames:
            if col not in row:  # pragma: no cover - DictReader always fills
                row[col] = None
    return rows


def index_summary(
    rows: Iterable[Mapping], needed: Iterable[tuple[str, str]], metrics: Iterable[str], name: str = "summary"
) -> dict:
    """Index summary rows by (scenario, controller) and parse the needed metrics.

    Parameters
    ----------
    rows : iterable of mappings
        One mapping per summary row, with keys ``scenario``, ``controller`` and the
        metric columns (strings or numbers).
    needed : iterable of (scenario, controller)
        Rows that must be present.
    metrics : iterable of str
        Metric columns that must be present and finite in every needed row.
    name : str
        File name used in error messages.

    Returns
    -------
    dict
        ``{(scenario, controller): {metric: float}}`` for the needed rows.
    """
    rows = list(rows)
    if not rows:
        raise InputError(f"{name}: no data rows")
    metrics = list(dict.fromkeys(metrics))
    columns = set().union(*(r.keys() for r in rows))
    for col in ["scenario", "controller"] + metrics:
        if col not in columns:
            raise InputError(f"{name}: missing column '{col}'")
    by_key: dict[tuple[str, str], Mapping] = {}
    for r in rows:
        key = (str(r.get("scenario") or "").strip(), str(r.get("controller") or "").strip())
        if key in by_key:
            raise InputError(f"{name}: duplicate row scenario={key[0]!r}, controller={key[1]!r}")
        by_key[key] = r
    out = {}
    for key in dict.fromkeys(needed):
        if key not in by_key:
            raise InputError(f"{name}: missing row scenario={key[0]!r}, controller={key[1]!r}")
        out[key] = {m: _parse_metric(by_key[key].get(m), m, key, name) for m in metrics}
    return out


def _parse_metric(raw: Any, metric: str, key: tuple[str, str], name: str) -> float:
    """One metric cell as a finite float, or :class:`InputError` naming cell and row."""
    where = f"{name}: column '{metric}', row scenario={key[0]!r}, controller={key[1]!r}"
    if raw is None or (isinstance(raw, str) and not raw.strip()):
        raise InputError(f"{where}: empty value")
    try:
        val = float(raw)
    except (TypeError, ValueError):
        raise InputError(f"{where}: not a number ({raw!r})") from None
    if not math.isfinite(val):
        raise InputError(f"{where}: non-finite value ({raw!r})")
    if val < 0.0:
        raise InputError(f"{where}: negative value {val!r} (errors, torques, energies and total variations are >= 0)")
    if metric.endswith("_frac") and val > 1.0:
        raise InputError(f"{where}: fraction {val!r} outside [0, 1]")
    return val


def unjudged_rows(rows: Iterable[Mapping], needed: Iterable[tuple[str, str]]) -> list[dict]:
    """Rows of a summary table that no entry judges, as ``{scenario, controller}``."""
    need = set(needed)
    return [
        {"scenario": str(r.get("scenario")), "controller": str(r.get("controller"))}
        for r in rows
        if (str(r.get("scenario") or "").strip(), str(r.get("controller") or "").strip()) not in need
    ]


def _extra_gain_rules() -> tuple:
    """gamma_from labels besides the fair rule's and the two controllers' (:mod:`afhsm.plumbing.rules`, lazily)."""
    from afhsm.plumbing.rules import GAMMA_FROM

    return tuple(g for g in GAMMA_FROM.values() if g not in ("own", "sm", "afhsm"))


def read_resolution_csv(path: str | Path, proposed: str = "afhsm", baseline: str = "sm") -> dict[tuple, float]:
    """``{(scenario, metric): resolution}`` of the ratio rows of ``resolution.csv``, and
    ``{(scenario, metric, gamma_from): resolution}`` of its equal-gain ratio rows.

    The ratio rows have ``controller == "<proposed>/<baseline>"``; ``resolution`` is
    the numerical resolution of that ratio (its largest relative change when the plant
    is integrated more finely, and its seed spread where noise is on), a finite number
    >= 0.  Column ``gamma_from`` (optional; absent means ``own``) says which gains the
    runs used: ``own`` (the fair rule), a controller name (both at that controller's
    gain: the equal-gain experiment), or another gain rule (``measured``, ``sm_min``, ``afhsm_min``);
    each is judged against its own rows.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"resolution file not found: {p}")
    reader = csv.DictReader(io.StringIO(_file_text(p, "resolution CSV"), newline=""))
    if not reader.fieldnames:
        raise InputError(f"resolution file {p} is empty (no header row)")
    need = {"scenario", "controller", "metric", "resolution"}
    if not reader.fieldnames or not need <= set(reader.fieldnames):
        raise InputError(f"resolution file {p}: needs columns {sorted(need)}, has {reader.fieldnames}")
    # one row per ratio and gain source (no gamma_from: the fair rule's, "own")
    key = ("scenario", "controller", "metric", "gamma_from")
    rows = _unique_rows(reader, key, f"resolution file {p}", {"gamma_from": "own"})
    out = {}
    for row in rows:
        if row["controller"] != f"{proposed}/{baseline}" or not str(row["resolution"]).strip():
            continue  # a controller's own row, or a ratio undefined (baseline 0)
        try:
            val = float(row["resolution"])
        except ValueError:
            raise InputError(
                f"resolution file {p}: resolution {row['resolution']!r} of "
                f"{row['scenario']}/{row['metric']} is not a number"
            ) from None
        if not (math.isfinite(val) and val >= 0):
            raise InputError(
                f"resolution file {p}: resolution {val!r} of {row['scenario']}/{row['metric']} must be finite and >= 0"
            )
        src = (row.get("gamma_from") or "own").strip()
        if src == "own":
            out[(row["scenario"], row["metric"])] = val
        elif src in (proposed, baseline, *_extra_gain_rules()):
            out[(row["scenario"], row["metric"], src)] = val
        else:
            raise InputError(
                f"resolution file {p}: gamma_from {src!r} of {row['scenario']}/{row['metric']} must be "
                f"'own', {baseline!r}, {proposed!r} or one of {list(_extra_gain_rules())}"
            )
    if not any(len(k) == 2 for k in out):
        raise InputError(f"resolution file {p}: no ratio rows ({proposed}/{baseline})")
    return out


#: the key of a row of the tables :func:`read_csv_rows` reads, by ``what``
CSV_KEYS = {"equal-gain": ("scenario", "controller", "gamma_from"), "gain-rules": ("rule", "scenario", "controller")}


def read_csv_rows(path: str | Path, what: str, key: tuple[str, ...] | None = None) -> list[dict]:
    """Rows of a CSV file as dictionaries, or :class:`InputError` naming ``what``.

    ``key`` (default :data:`CSV_KEYS` of ``what``): a row whose key another row has is
    refused, naming the key and both lines (a table with no key column is left to its reader,
    which names the column).  A file not UTF-8 or empty is refused, naming it.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} file not found: {p}")
    reader = csv.DictReader(io.StringIO(_file_text(p, f"{what} CSV"), newline=""))
    if not reader.fieldnames:
        raise InputError(f"{what} file {p} is empty (no header row)")
    key = CSV_KEYS.get(what, ()) if key is None else key
    if not set(key) <= set(reader.fieldnames):
        return list(reader)
    return _unique_rows(reader, key, f"{what} file {p}")


def _file_text(p: Path, what: str, encoding: str = "utf-8") -> str:
    """The text of ``p`` (:func:`afhsm.plumbing.tables_io.read_text`: a non-UTF-8 file named)."""
    from afhsm.plumbing.tables_io import InputFileError, read_text  # lazily: ``afhsm`` pulls in numba

    try:
        return read_text(p, what=what, encoding=encoding)
    except InputFileError as exc:
        raise InputError(str(exc)) from None


def _unique_rows(reader: csv.DictReader, key: tuple[str, ...], where: str, blank: Mapping | None = None) -> list[dict]:
    """The rows of ``reader``, each ``key`` once (:func:`afhsm.plumbing.tables_io.refuse_duplicates`);
    ``blank``: the value of a key column that is empty or absent."""
    from afhsm.plumbing.tables_io import InputFileError, refuse_duplicates

    blank = blank or {}
    rows, keyed = [], []
    try:
        for r in reader:
            rows.append(r)
            k = tuple((str(r.get(c) or "").strip() or blank.get(c, "")) for c in key)
            keyed.append((k, f"line {reader.line_num}"))
    except csv.Error as exc:
        raise InputError(f"{where}: line {reader.line_num}: {exc}") from None
    try:
        refuse_duplicates(keyed, key)
    except InputFileError as exc:
        raise InputError(f"{where}: {exc}") from None
    return rows


# --------------------------------------------------------------------------- practical band
def read_practical_band(path: str | Path, shown: str | None = None) -> dict:
    """The practical-equivalence band declared in ``path`` (config/assumptions.yaml, entry
    :data:`PRACTICAL_BAND_KEY`): ``{"value", "key", "path", "reason"}``.

    The one source of the band: a finite number > 0 (a relative margin on a ratio), with its
    reason.  A missing file or entry, a value that is not such a number or an entry without a
    reason is an :class:`InputError` naming the file.
    """
    shown = shown or str(path)
    entries = load_yaml(path, "assumptions")
    if not isinstance(entries, list):
        raise InputError(f"assumptions file {shown}: must be a list of entries {{key, source, reason, ...}}")
    mine = [e for e in entries if isinstance(e, Mapping) and e.get("key") == PRACTICAL_BAND_KEY]
    if len(mine) != 1:
        raise InputError(
            f"assumptions file {shown}: {len(mine)} entries {PRACTICAL_BAND_KEY!r} (the practical-equivalence "
            "band of the verdicts); exactly one is needed"
        )
    e = mine[0]
    val = e.get("value")
    if not is_number(val) or not float(val) > 0:
        raise InputError(f"assumptions file {shown}: {PRACTICAL_BAND_KEY} value {val!r} must be a finite number > 0")
    if not has_text(e.get("reason")):
        raise InputError(f"assumptions file {shown}: {PRACTICAL_BAND_KEY} needs its 'reason'")
    return {"value": float(val), "key": PRACTICAL_BAND_KEY, "path": shown, "reason": " ".join(str(e["reason"]).split())}


# --------------------------------------------------------------------------- config
def config_value(config: Any, dotted: str, name: str = "config") -> float:
    """A finite numeric config entry addressed as ``section.key``."""
    node = config
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise InputError(f"{name}: missing key '{dotted}'")
        node = node[part]
    if not is_number(node):
        raise InputError(f"{name}: key '{dotted}' is not a finite number ({node!r})")
    return float(node)
