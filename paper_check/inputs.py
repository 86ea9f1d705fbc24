"""Loading and validating the three inputs of the paper check.

Every problem with an input raises :class:`InputError` with a message that names
the file, and the claim, column or row at fault; the CLI turns it into exit 2.
"""

from __future__ import annotations

import csv
import io
import math
import numbers
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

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

#: admissible values of an entry's ``expected`` field (or of its per-scenario values), per kind
EXPECTED_BY_KIND = {
    "claim": ("reproduced", "not_reproduced", "inconclusive", "not_checkable"),
    "consistency": ("consistent", "inconsistent", "not_exercised"),
}
EXPECTED_VALUES = EXPECTED_BY_KIND["claim"] + EXPECTED_BY_KIND["consistency"]
#: admissible values of a claim's ``expected_practical``: a claim's statuses and the practical tie
PRACTICAL_VALUES = EXPECTED_BY_KIND["claim"] + ("equivalent",)
#: the entry of config/assumptions.yaml that declares the practical-equivalence band
PRACTICAL_BAND_KEY = "verdicts.practical_band"
#: statuses that are not the positive one and so need a recorded reason and evidence
_NEEDS_REASON = ("not_reproduced", "inconclusive", "not_checkable", "inconsistent", "not_exercised")
#: comparison operators a relation may use
OPS = ("<", "<=", ">", ">=")

#: summary tables an entry may be judged on (``data``); ``paper`` is summary.csv
DATA_TABLES = ("paper", "saturation")


class InputError(Exception):
    """An input (summary, claims or config) is missing or malformed."""

    #: the command lines' wrapper (afhsm.plumbing._cli) exits 2, bad input, on it
    cli_exit_code = 2


def known_metrics() -> tuple[str, ...]:
    """Metric names of the summary contract, ``afhsm.physics.metrics.METRIC_NAMES``.

    Imported lazily: ``afhsm`` pulls in numba, which only the claims validation needs.
    """
    try:
        from afhsm.physics.metrics import METRIC_NAMES
    except Exception as exc:  # pragma: no cover - depends on the environment
        raise InputError(f"cannot import afhsm.physics.metrics.METRIC_NAMES: {exc}") from exc
    return tuple(METRIC_NAMES)


def load_yaml(path: str | Path, what: str) -> Any:
    """Parse a YAML file with the project's strict loader, :func:`afhsm.plumbing.strict_yaml.load_yaml` (a key
    given twice in one mapping, or more than ``MAX_NODES`` values with the aliases expanded, is
    refused), raising :class:`InputError` naming ``what``, ``path`` and the line."""
    from afhsm.plumbing.strict_yaml import StrictYAMLError
    from afhsm.plumbing.strict_yaml import load_yaml as strict_load  # lazily: ``afhsm`` pulls in numba

    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} file not found: {p}")
    try:
        return strict_load(p)
    except StrictYAMLError as exc:
        raise InputError(f"{what} file {p}: {exc.reason}") from None


def load_claims(path: str | Path) -> dict:
    """Read and validate a claims file; see :func:`validate_claims`."""
    return validate_claims(load_yaml(path, "claims"), name=str(path))


# --------------------------------------------------------------------------- claims
class ValidatedClaims(dict):
    """A claims document as :func:`validate_claims` returns it (normalised); validating it again
    returns it unchanged (the type, not a marker key, says it was validated; a plain ``dict``
    copy is treated as raw YAML again)."""


def validate_claims(doc: Any, name: str = "claims") -> ValidatedClaims:
    """Check the structure of a parsed claims document and fill in defaults.

    Parameters
    ----------
    doc : mapping
        The parsed YAML (see the header of ``paper_check/claims.yaml``).
    name : str
        File name used in error messages.

    Returns
    -------
    dict
        A normalised copy: every claim has ``expected`` as a mapping
        scenario -> ``"reproduced" | "not_reproduced"`` and ``lhs`` as a list.

    Raises
    ------
    InputError
        On any structural problem, unknown key, unknown metric or controller, or a
        known deviation without ``reason`` and ``evidence``.
    """
    if isinstance(doc, ValidatedClaims):
        return doc  # already the output of this function
    if not isinstance(doc, Mapping):
        raise InputError(f"{name}: top level must be a mapping with a 'claims' list")
    # the structure (keys, types, enums, required fields) is the schema's alone; what follows
    # are the cross-references and kind-dependent rules JSON Schema cannot express
    _schema_check(doc, name)
    controllers = list(doc["controllers"])
    proposed, baseline = doc["proposed"], doc["baseline"]
    for key, val in (("proposed", proposed), ("baseline", baseline)):
        if val not in controllers:
            raise InputError(f"{name}: '{key}' must be one of controllers {controllers}, got {val!r}")
    scenarios, claims, tie = doc["scenarios"], doc["claims"], doc["tie_rule"]
    ctx = {"name": name, "controllers": controllers, "scenarios": list(scenarios), "metrics": known_metrics()}
    out, seen = [], set()
    for i, claim in enumerate(claims):
        c = _validate_claim(claim, i, ctx)
        if c["id"] in seen:
            raise InputError(f"{name}: duplicate claim id {c['id']!r}")
        seen.add(c["id"])
        out.append(c)
    findings = _validate_findings(doc.get("findings"), out, name)
    return ValidatedClaims(
        {
            "proposed": proposed,
            "baseline": baseline,
            "controllers": controllers,
            "scenarios": dict(scenarios),
            "claims": out,
            "tie_rule": {
                "safety_factor": float(tie["safety_factor"]),
                "rationale": " ".join(str(tie["rationale"]).split()),
            },
            "findings": findings,
        }
    )


def _validate_findings(declared: Any, claims: list[dict], name: str) -> list[dict]:
    """The findings ``[{id, sentence}]``: the declared ones (each comparative claim names one in
    ``finding``), or, when none are declared, one per claim (its id
    and title)."""
    comparative = [c for c in claims if c["kind"] == "claim"]
    if declared is None:
        for c in comparative:
            if c.get("finding") is not None:
                raise InputError(
                    f"{name}: claim {c['id']!r} names finding {c['finding']!r} but no 'findings' are declared"
                )
            c["finding"] = c["id"]
        return [{"id": c["id"], "sentence": " ".join(c["title"].split())} for c in comparative]
    out, ids = [], []
    for f in declared:
        if f["id"] in ids:
            raise InputError(f"{name}: duplicate finding id {f['id']!r}")
        ids.append(f["id"])
        out.append({"id": f["id"], "sentence": " ".join(str(f["sentence"]).split())})
    for c in comparative:
        if c.get("finding") is None:
            raise InputError(f"{name}: claim {c['id']!r} has no 'finding' (one of {ids})")
        if c["finding"] not in ids:
            raise InputError(f"{name}: claim {c['id']!r} names finding {c['finding']!r}, not one of {ids}")
    return out  # a declared finding without a member claim is listed nowhere (paper_check.verdicts.findings)


#: the JSON Schema of the claims file (structure; cross-references are checked in code)
CLAIMS_SCHEMA = Path(__file__).resolve().with_name("claims.schema.yaml")


def _schema_check(doc: Mapping, name: str) -> None:
    """Validate the claims document against :data:`CLAIMS_SCHEMA` (jsonschema, draft 2020-12).

    The first error (deepest path first) becomes an :class:`InputError` naming the
    claim id and the field.
    """
    import jsonschema

    schema = load_yaml(CLAIMS_SCHEMA, "claims schema")
    errors = sorted(
        jsonschema.Draft202012Validator(schema).iter_errors(dict(doc)),
        key=lambda e: (-len(e.absolute_path), list(map(str, e.absolute_path))),
    )
    if not errors:
        return
    err = errors[0]
    path = list(err.absolute_path)
    where = f"{name}"
    if len(path) >= 2 and path[0] == "claims" and isinstance(path[1], int):
        claims = doc.get("claims") or []
        cid = claims[path[1]].get("id", "<no id>") if isinstance(claims[path[1]], Mapping) else "?"
        where += f": claim #{path[1] + 1} ({cid})"
        path = path[2:]
    field = ".".join(map(str, path)) or "<top level>"
    raise InputError(f"{where}: field '{field}': {err.message}")


def _validate_claim(claim: Any, index: int, ctx: dict) -> dict:
    """Validate one claim entry (see :func:`validate_claims`)."""
    name = ctx["name"]
    where = f"{name}: claim #{index + 1} ({claim['id']})"
    c = dict(claim)
    c["data"] = claim.get("data", "paper")
    c["checkable"] = claim.get("checkable", True)
    if not c["checkable"] and c["kind"] != "claim":
        raise InputError(f"{where}: only a claim can be 'checkable: false'")
    c["paper"] = [{"quote": str(q["quote"]).strip(), "where": str(q["where"]).strip()} for q in claim["paper"]]
    c["scenarios"] = list(claim["scenarios"])
    for s in c["scenarios"]:
        if s not in ctx["scenarios"]:
            raise InputError(f"{where}: unknown scenario {s!r} (declared: {ctx['scenarios']})")
    if c["checkable"]:
        for key in ("metrics", "relation"):
            if key not in claim:
                raise InputError(f"{where}: missing required field '{key}'")
        c["metrics"] = _metric_list(claim["metrics"], f"{where}: 'metrics'", ctx["metrics"])
        c["relation"] = _validate_relation(claim["relation"], where, ctx["controllers"])
        comparative = isinstance(c["relation"]["rhs"], str)
        if c["kind"] == "claim" and not comparative:
            raise InputError(
                f"{where}: a claim compares controllers (relation rhs a controller); "
                "a threshold test is kind: consistency"
            )
        if c["kind"] == "consistency" and comparative:
            raise InputError(
                f"{where}: a consistency check tests a threshold, not a controller "
                f"({c['relation']['rhs']!r}); a comparison is kind: claim"
            )
        if not comparative and not _text(claim.get("rationale")):
            raise InputError(f"{where}: a threshold relation needs a 'rationale' for its threshold")
    else:
        for key in ("metrics", "relation", "exercised_by"):
            if key in claim:
                raise InputError(f"{where}: a claim with 'checkable: false' has no '{key}'")
        c["metrics"], c["relation"] = [], {"lhs": [], "op": "<", "rhs": "n/a"}
    c["context_metrics"] = _metric_list(
        claim.get("context_metrics", []), f"{where}: 'context_metrics'", ctx["metrics"], empty=True
    )
    if "exercised_by" in claim:
        c["exercised_by"] = _validate_exercised(claim["exercised_by"], where, ctx["metrics"])
        if c["kind"] != "consistency":
            raise InputError(f"{where}: 'exercised_by' belongs to a consistency check")
    default = "reproduced" if c["kind"] == "claim" else "consistent"
    if not c["checkable"]:
        default = "not_checkable"
    c["expected"] = _validate_expected(
        claim.get("expected", default), c["scenarios"], where, EXPECTED_BY_KIND[c["kind"]], default
    )
    if not c["checkable"] and set(c["expected"].values()) != {"not_checkable"}:
        raise InputError(f"{where}: a claim with 'checkable: false' is expected not_checkable")
    _validate_practical(claim, c, where)
    flagged = [s for s, v in c["expected"].items() if v in _NEEDS_REASON]
    for key in ("reason", "evidence"):
        val = claim.get(key)
        if isinstance(val, Mapping):
            extra = sorted(set(map(str, val)) - set(c["scenarios"]))
            if extra:
                raise InputError(
                    f"{where}: '{key}' names scenario(s) {extra} that the claim does not judge ({c['scenarios']})"
                )
        for s in flagged:
            text = val.get(s) if isinstance(val, Mapping) else val
            if not _text(text):
                raise InputError(
                    f"{where}: scenario {s!r} is recorded {c['expected'][s]} and needs "
                    f"a non-empty '{key}'" + (f" entry for {s!r}" if isinstance(val, Mapping) else "")
                )
    return c


def _validate_practical(claim: Mapping, c: dict, where: str) -> None:
    """``finding``, ``expected_practical`` (default: ``expected``) and ``practical_reason`` of a
    claim; a consistency check has none of them (``finding`` and ``expected_practical`` None)."""
    if c["kind"] != "claim":
        for key in ("finding", "expected_practical", "practical_reason"):
            if key in claim:
                raise InputError(f"{where}: '{key}' belongs to a comparative claim, not a consistency check")
        c["finding"], c["expected_practical"] = None, None
        return
    c["finding"] = claim.get("finding")
    raw = claim.get("expected_practical", {})
    if isinstance(raw, str):
        raw = {s: raw for s in c["scenarios"]}
    for s, v in raw.items():
        if s not in c["scenarios"]:
            raise InputError(
                f"{where}: 'expected_practical' names scenario {s!r}, not in the claim's scenarios {c['scenarios']}"
            )
        if v not in PRACTICAL_VALUES:
            raise InputError(f"{where}: expected_practical value {v!r} for {s!r} is not one of {PRACTICAL_VALUES}")
    c["expected_practical"] = {s: raw.get(s, c["expected"][s]) for s in c["scenarios"]}
    if not c["checkable"] and set(c["expected_practical"].values()) != {"not_checkable"}:
        raise InputError(f"{where}: a claim with 'checkable: false' is expected_practical not_checkable")
    val = claim.get("practical_reason")
    if isinstance(val, Mapping):
        extra = sorted(set(map(str, val)) - set(c["scenarios"]))
        if extra:
            raise InputError(
                f"{where}: 'practical_reason' names scenario(s) {extra} that the claim does not judge ({c['scenarios']})"
            )
    for s in c["scenarios"]:
        if c["expected_practical"][s] != c["expected"][s]:
            text = val.get(s) if isinstance(val, Mapping) else val
            if not _text(text):
                raise InputError(
                    f"{where}: scenario {s!r} is recorded {c['expected'][s]} under the numerical rule and "
                    f"{c['expected_practical'][s]} under the practical band: it needs a 'practical_reason'"
                )


def _validate_exercised(ex: Any, where: str, known: tuple[str, ...]) -> dict:
    """``exercised_by``: ``{metric, op, value}`` (structure: the schema): the checked path was active."""
    if ex["metric"] not in known:
        raise InputError(f"{where}: exercised_by metric {ex['metric']!r} is not a summary metric")
    return {"metric": ex["metric"], "op": ex["op"], "value": float(ex["value"])}


def _validate_relation(rel: Any, where: str, controllers: list[str]) -> dict:
    """``relation``: ``{lhs, op, rhs[, unit]}`` (structure: the schema); lhs controller(s), rhs a
    controller or a threshold."""
    lhs = rel["lhs"]
    lhs = [lhs] if isinstance(lhs, str) else list(lhs)
    for ctl in lhs:
        if ctl not in controllers:
            raise InputError(f"{where}: relation lhs {ctl!r} is not a controller {controllers}")
    rhs = rel["rhs"]
    if isinstance(rhs, str):
        if rhs not in controllers:
            raise InputError(f"{where}: relation rhs {rhs!r} is not a controller {controllers}")
        if rhs in lhs:
            raise InputError(f"{where}: relation compares {rhs!r} with itself")
    out = {"lhs": lhs, "op": rel["op"], "rhs": rhs}
    if "unit" in rel:
        out["unit"] = str(rel["unit"])
    return out


def _validate_expected(
    expected: Any, scenarios: list[str], where: str, allowed: tuple[str, ...], default: str
) -> dict[str, str]:
    """``expected``: one value for all scenarios or a mapping scenario -> value.

    Scenarios missing from a mapping take ``default`` (the positive status).
    """
    if isinstance(expected, str):
        expected = {s: expected for s in scenarios}
    if not isinstance(expected, Mapping):
        raise InputError(f"{where}: 'expected' must be one of {allowed} or a mapping scenario -> value")
    for s, v in expected.items():
        if s not in scenarios:
            raise InputError(f"{where}: 'expected' names scenario {s!r}, not in the claim's scenarios {scenarios}")
        if v not in allowed:
            raise InputError(f"{where}: expected value {v!r} for {s!r} is not one of {allowed}")
    return {s: expected.get(s, default) for s in scenarios}


def _metric_list(val: Any, where: str, known: tuple[str, ...], empty: bool = False) -> list[str]:
    """A list of metric names (structure: the schema), each in the summary contract."""
    names = list(val)
    for m in names:
        if m not in known:
            raise InputError(f"{where}: unknown metric {m!r} (not in afhsm.physics.metrics.METRIC_NAMES)")
    return names


def _text(val: Any) -> bool:
    """True for a non-empty string or a non-empty mapping of non-empty strings."""
    if isinstance(val, Mapping):
        return bool(val) and all(_text(v) for v in val.values())
    return isinstance(val, str) and bool(val.strip())


def _is_number(val: Any) -> bool:
    """A real finite number (booleans excluded)."""
    return isinstance(val, numbers.Real) and not isinstance(val, bool) and math.isfinite(float(val))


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
    if not _is_number(val) or not float(val) > 0:
        raise InputError(f"assumptions file {shown}: {PRACTICAL_BAND_KEY} value {val!r} must be a finite number > 0")
    if not _text(e.get("reason")):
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
    if not _is_number(node):
        raise InputError(f"{name}: key '{dotted}' is not a finite number ({node!r})")
    return float(node)
