"""The check itself: the input files -> the verdicts document, and the documents read back.

:func:`check_files` reads the summary table(s), the claims file and the config and judges them;
:func:`document` adds what made them (``made_by``), the claims lock and the per-rule verdicts;
:func:`recompute` re-derives a written document's judged fields from its rows (the reports print
that, never the stored fields); :func:`gate` re-judges a written JSON and :func:`record_claims`
records a deliberate change of the claims.  The command line (:mod:`paper_check.cli`) parses
arguments and calls these; the renderers import this module, not the command line.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

from . import made_by as _made_by
from .by_rule import counts_by_rule, verdicts_by_rule
from .fingerprint import lock_path_for, read_lock, record, write_lock
from .fingerprint import verify as verify_claims
from .inputs import (
    InputError,
    load_claims,
    load_yaml,
    read_csv_rows,
    read_practical_band,
    read_resolution_csv,
    read_summary_csv,
    unjudged_rows,
)
from .verdicts import (
    BAD_OUTCOMES,
    count_findings,
    count_outcomes,
    count_practical,
    count_statuses,
    evaluate,
    exit_code,
    findings,
    outcome_of,
)

__all__ = [
    "DEFAULT_CLAIMS",
    "DEFAULT_ASSUMPTIONS",
    "INPUT_NAMES",
    "check_files",
    "build_report",
    "document",
    "recompute",
    "write_json_atomic",
    "gate",
    "record_claims",
]

#: the claims file shipped next to this module
DEFAULT_CLAIMS = Path(__file__).resolve().with_name("claims.yaml")
DEFAULT_SUMMARY = Path("results/tables/summary.csv")
DEFAULT_CONFIG = Path("config/config.yaml")
DEFAULT_JSON = Path("results/paper_check.json")
#: the checkout's declared assumptions: the one source of the practical band (verdicts.practical_band)
DEFAULT_ASSUMPTIONS = Path(__file__).resolve().parents[1] / "config" / "assumptions.yaml"


def check_files(
    summary: str | Path = DEFAULT_SUMMARY,
    claims: str | Path = DEFAULT_CLAIMS,
    config: str | Path = DEFAULT_CONFIG,
    *,
    resolution: str | Path | None = None,
    equal_gain: str | Path | None = None,
    summary_saturation: str | Path | None = None,
    assumptions: str | Path | None = DEFAULT_ASSUMPTIONS,
) -> list[dict]:
    """Load the input files and return the verdicts (see ``evaluate``); ``assumptions``: the file
    declaring the practical band (None: no practical statuses).

    Raises
    ------
    InputError
        A file is missing or malformed.
    """
    band = read_practical_band(assumptions, _display_path(assumptions)) if assumptions is not None else None
    return _check(summary, claims, config, resolution, equal_gain, summary_saturation, band=band)[0]


def _check(
    summary, claims, config, resolution=None, equal_gain=None, summary_saturation=None, claims_lock=None, band=None
):
    """Verdicts, the summary rows no entry judges and the claims lock (None: an unlocked claims file);
    ``band``: the practical band of :func:`paper_check.inputs.read_practical_band` (None: none)."""
    rows = read_summary_csv(summary)  # cheap checks first: claims import afhsm (numba)
    tables = {}
    if summary_saturation is not None:
        tables["saturation"] = read_summary_csv(summary_saturation)
    cfg = load_yaml(config, "config")
    if not isinstance(cfg, dict):
        raise InputError(f"config file {config} is not a mapping")
    doc = load_claims(claims)
    lock = verify_claims(doc, claims, claims_lock)  # the judged content against its committed fingerprint
    res = read_resolution_csv(resolution, doc["proposed"], doc["baseline"]) if resolution is not None else None
    eq = read_csv_rows(equal_gain, "equal-gain") if equal_gain is not None else None
    verdicts = evaluate(
        rows,
        doc,
        cfg,
        resolution=res,
        equal_gain=eq,
        tables=tables,
        # the names the JSON records (inputs.*.path), however the paths were given
        summary_name=_display_path(summary),
        claims_name=_display_path(claims),
        config_name=_display_path(config),
        practical_band=None if band is None else band["value"],
    )
    unjudged = {}
    for data, data_rows in [("paper", rows), *tables.items()]:
        need = {(v["scenario"], c) for v in verdicts if v["data"] == data for c in doc["controllers"]}
        extra = unjudged_rows(data_rows, need)
        if extra:
            unjudged[data] = extra
    return verdicts, unjudged, lock


def _fair_is_headline(rows, verdicts, gain_rules) -> list[dict]:
    headline = {(v["claim"], v["scenario"]): v["status"] for v in verdicts if v["data"] == "paper"}
    for r in rows:
        if r["rule"] == "fair" and headline.get((r["claim"], r["scenario"])) != r["status"]:
            raise InputError(
                f"gain-rules table {gain_rules}: rule 'fair' gives {r['status']!r} for "
                f"{r['claim']} / {r['scenario']} but the summary gives "
                f"{headline.get((r['claim'], r['scenario']))!r} (the tables come from different runs)"
            )
    return rows


def _sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file (provenance of the inputs in the JSON)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _display_path(path: str | Path) -> str:
    """``path`` relative to the working directory when inside it (portable JSON)."""
    p = Path(path).resolve()
    try:
        return p.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return p.as_posix()


def build_report(
    verdicts: list[dict],
    inputs: dict[str, str | Path],
    strict: bool,
    unjudged: dict | None = None,
    tie_rule: dict | None = None,
    runs=(),
    band: dict | None = None,
    claims: dict | None = None,
) -> dict:
    """The JSON document: inputs (path + sha256), counts, exit status and verdicts.

    ``counts`` counts the comparative claims only, by status; the consistency checks
    are counted apart in ``consistency_counts``; ``outcomes`` counts every row by
    outcome.  Beside them, never pooled: ``practical_band`` (value, key, path, reason),
    ``counts_practical`` (the comparative rows by status under the band), ``findings``
    (rows sharing one mechanism, with their members, margins and both statuses) and
    ``counts_findings`` / ``counts_findings_practical``.  Deterministic (no timestamp):
    the same inputs give a byte-identical file.
    """
    code = exit_code(verdicts, strict=strict)
    found = findings(verdicts, claims) if claims is not None else []
    return {
        "tool": "paper_check",
        "schema_version": 2,
        "inputs": {k: {"path": _display_path(p), "sha256": _sha256(p)} for k, p in inputs.items() if p is not None},
        "strict": strict,
        "exit_code": code,
        "passed": code == 0,
        "counts": count_statuses(verdicts, "claim"),
        "consistency_counts": count_statuses(verdicts, "consistency"),
        "outcomes": count_outcomes(verdicts),
        "tie_rule": tie_rule,
        "practical_band": band,
        "counts_practical": count_practical(verdicts) if band is not None else None,
        "findings": found,
        "counts_findings": count_findings(found, "status"),
        "counts_findings_practical": count_findings(found, "practical_status") if band is not None else None,
        "unjudged_rows": unjudged or {},
        "verdicts": verdicts,
        # the runs the summary and the figures come from: not judged here, recorded so that a
        # run edited after the check fails the gate and every report, named
        **({"runs": {_display_path(r): _sha256(r) for r in runs}} if runs else {}),
    }


#: the inputs a verdicts JSON records, in the order of the command line (claims_lock: the
#: fingerprint of the claims' judged content, paper_check/claims.lock.json)
INPUT_NAMES = (
    "summary",
    "claims",
    "config",
    "resolution",
    "equal_gain",
    "summary_saturation",
    "gain_rules",
    "claims_lock",
)


def document(
    inputs: dict, strict: bool, runs=(), made_by=None, config_sources=None, assumptions=DEFAULT_ASSUMPTIONS
) -> tuple[dict, list[dict] | None, list[dict]]:
    """The verdicts JSON of ``inputs`` (name -> path or None): ``(doc, by_rule rows, verdicts)``.

    The one computation behind both the written JSON and every later reader's check
    (:func:`recompute`): counts, labels, outcomes and the exit status all come from the
    input files and the claims, never from a stored field.  ``made_by`` is the spec of the
    code that made the results (:mod:`paper_check.made_by`; default: paper-check's own).
    ``assumptions``: the file declaring the practical band (:data:`DEFAULT_ASSUMPTIONS`).
    """
    band = read_practical_band(assumptions, _display_path(assumptions))
    verdicts, unjudged, lock = _check(
        inputs["summary"],
        inputs["claims"],
        inputs["config"],
        inputs.get("resolution"),
        inputs.get("equal_gain"),
        inputs.get("summary_saturation"),
        inputs.get("claims_lock"),
        band=band,
    )
    if lock is not None and inputs.get("claims_lock") is None:
        inputs = {**inputs, "claims_lock": lock_path_for(inputs["claims"])}
    made = _made_by.compute(made_by if made_by is not None else _made_by.default_spec(), inputs["config"])
    if config_sources is not None:  # the config files the run was made from: they must give the config judged
        made["config_sources"] = config_sources
        given = _made_by.sources_hash(config_sources)
        if given != made["config_hash"]:
            raise InputError(
                f"config {_display_path(inputs['config'])} has config hash {made['config_hash']}, but the config "
                f"files of this run ({', '.join(config_sources['files'])}) give {given}: it was not remade "
                "(snakemake --touch?); make them agree: snakemake --cores 2 --forcerun effective_config"
            )
    _made_by.check_runs(runs, made["config_hash"], inputs["config"])
    claims = load_claims(inputs["claims"])
    by_rule = None
    if inputs.get("gain_rules") is not None:
        cfg = load_yaml(inputs["config"], "config")
        res = (
            read_resolution_csv(inputs["resolution"], claims["proposed"], claims["baseline"])
            if inputs.get("resolution")
            else None
        )
        rows = verdicts_by_rule(
            read_csv_rows(inputs["gain_rules"], "gain-rules"), claims, cfg, res, practical_band=band["value"]
        )
        by_rule = _fair_is_headline(rows, verdicts, inputs["gain_rules"])
    report = build_report(verdicts, inputs, strict, unjudged, claims["tie_rule"], runs, band, claims)
    if by_rule is not None:
        report["by_rule"] = {"counts": counts_by_rule(by_rule), "rows": by_rule}
    if lock is not None:  # the fingerprint checked, and every deliberate change of the claims since the paper's
        report["claims_lock"] = {"path": _display_path(inputs["claims_lock"]), **lock}
    report["made_by"] = made
    return report, by_rule, verdicts


def _first_difference(a, b, where: str = "") -> str | None:
    """The path of the first field where two JSON values differ (None when equal)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                return f"{where}.{k}".lstrip(".")
            d = _first_difference(a[k], b[k], f"{where}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where} (length {len(a)} recorded, {len(b)} recomputed)".lstrip(".")
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            d = _first_difference(x, y, f"{where}[{i}]")
            if d:
                return d
        return None
    return None if (a == b and type(a) is type(b)) or (a is None and b is None) else where.lstrip(".")


def recompute(path: str | Path) -> dict:
    """The verdicts JSON at ``path`` recomputed from its recorded inputs, or InputError.

    Every recorded input must still have its recorded sha256 (a table or NPZ edited
    after the check fails, named); the document is then computed again
    (:func:`document`) and every field of the file must equal the recomputation
    (a hand-edited ``counts``, ``label``, ratio or status fails, with its field named).
    Returns the recomputed document, which readers print instead of the file's.
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise InputError(f"{path}: cannot read the verdicts JSON: {why}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("inputs"), dict):
        raise InputError(f"{path}: no field 'inputs' (not a paper_check verdicts JSON)")
    rec = doc["inputs"]
    unknown = sorted(set(rec) - set(INPUT_NAMES))
    if unknown or not {"summary", "claims", "config"} <= set(rec):
        raise InputError(
            f"{path}: field 'inputs' has {sorted(rec)}; expected summary, claims, config and of {INPUT_NAMES}"
        )
    inputs = dict.fromkeys(INPUT_NAMES)
    for name, entry in rec.items():
        if not isinstance(entry, dict) or not isinstance(entry.get("path"), str):
            raise InputError(f"{path}: field 'inputs.{name}' must be an object with a 'path'")
        p = Path(entry["path"])
        if not p.is_file():
            raise InputError(f"{path}: input '{name}' {p} is missing (recorded sha256 {entry.get('sha256')})")
        now = _sha256(p)
        if now != entry.get("sha256"):
            raise InputError(
                f"{path}: input '{name}' {p} changed after the check (sha256 {entry.get('sha256')} recorded, "
                f"{now} now): rerun paper_check"
            )
        inputs[name] = p
    runs = doc.get("runs", {})
    if not isinstance(runs, dict):
        raise InputError(f"{path}: field 'runs' must be an object path -> sha256")
    for p, sha in runs.items():
        if not Path(p).is_file():
            raise InputError(f"{path}: run {p} is missing (recorded sha256 {sha})")
        now = _sha256(p)
        if now != sha:
            raise InputError(f"{path}: run {p} changed after the check (sha256 {sha} recorded, {now} now)")
    strict = doc.get("strict")
    if not isinstance(strict, bool):
        raise InputError(f"{path}: field 'strict' must be true or false, got {strict!r}")
    # the code and config that made the results, against the checkout's now (named, with both hashes)
    made = _made_by.check(doc.get("made_by"), str(path), inputs["config"])
    spec, sources = made["code"], made.get("config_sources")
    # as written (afhsm.plumbing._io.atomic_write_json): tuples become lists, ints stay ints
    band = doc.get("practical_band")
    if not isinstance(band, dict) or not isinstance(band.get("path"), str):
        raise InputError(
            f"{path}: field 'practical_band' must be an object with a 'path' (made before the band: rerun)"
        )
    if not Path(band["path"]).is_file():
        raise InputError(f"{path}: the practical band's file {band['path']} is missing")
    again = json.loads(
        json.dumps(
            document(inputs, strict, [Path(p) for p in runs], spec, sources, Path(band["path"]))[0], allow_nan=False
        )
    )
    diff = _first_difference(doc, again)
    if diff:
        raise InputError(f"{path}: field '{diff}' differs from its recomputation from the recorded inputs")
    return again


def write_json_atomic(doc: dict, path: str | Path) -> None:
    """Write ``doc`` as strict JSON atomically (the project's one helper, afhsm.plumbing._io)."""
    from afhsm.plumbing._io import atomic_write_json

    atomic_write_json(path, doc)


def _gate_error(path: Path, what: str) -> InputError:
    return InputError(f"{path}: {what}")


def gate(path: Path) -> int:
    """Re-judge a verdicts JSON: 0, 1 with a line per bad row, or 2 when it is malformed.

    The exit status is recomputed from each row's ``status`` and ``expected`` (and the
    recorded ``strict`` flag); a recorded ``outcome``, ``ok`` or ``exit_code`` that
    disagrees with the recomputation means the file was edited or is stale: exit 2.
    Then the whole document is recomputed from its recorded inputs (:func:`recompute`):
    an input whose sha256 changed, or any field (counts, labels, ratios, per-rule rows)
    that differs from the recomputation, exits 2 with the input or field named.
    """
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise _gate_error(path, f"cannot read the verdicts JSON: {why}") from None
    if not isinstance(doc, dict):
        raise _gate_error(path, "top level is not an object")
    verdicts, strict = doc.get("verdicts"), doc.get("strict")
    if not isinstance(verdicts, list) or not verdicts:
        raise _gate_error(path, "field 'verdicts' must be a non-empty list")
    if not isinstance(strict, bool):
        raise _gate_error(path, f"field 'strict' must be true or false, got {strict!r}")
    if not isinstance(doc.get("exit_code"), int) or isinstance(doc.get("exit_code"), bool):
        raise _gate_error(path, f"field 'exit_code' must be an integer, got {doc.get('exit_code')!r}")
    for i, v in enumerate(verdicts):
        if not isinstance(v, dict):
            raise _gate_error(path, f"verdicts[{i}] is not an object")
        for key in ("claim", "scenario", "kind", "status", "expected", "outcome", "ok"):
            if key not in v:
                raise _gate_error(path, f"verdicts[{i}] has no field '{key}'")
        want = outcome_of(str(v["status"]), str(v["expected"]))
        if v["outcome"] != want:
            raise _gate_error(
                path,
                f"verdicts[{i}] ({v['claim']} / {v['scenario']}): recorded "
                f"outcome {v['outcome']!r} but status {v['status']!r} vs "
                f"expected {v['expected']!r} gives {want!r}",
            )
        if v.get("practical_status") is not None:
            want_p = outcome_of(str(v["practical_status"]), str(v.get("expected_practical")))
            if v.get("practical_outcome") != want_p:
                raise _gate_error(
                    path,
                    f"verdicts[{i}] ({v['claim']} / {v['scenario']}): recorded practical_outcome "
                    f"{v.get('practical_outcome')!r} but practical_status {v['practical_status']!r} vs "
                    f"expected_practical {v.get('expected_practical')!r} gives {want_p!r}",
                )
        if v["ok"] is not (v["status"] == v["expected"]):
            raise _gate_error(
                path,
                f"verdicts[{i}] ({v['claim']} / {v['scenario']}): field 'ok' "
                f"is {v['ok']!r}, inconsistent with its status and expected",
            )
    code = exit_code(verdicts, strict=strict)
    if code != doc["exit_code"]:
        raise _gate_error(
            path, f"recorded exit_code {doc['exit_code']} but the verdicts give {code}: the file was edited or is stale"
        )
    try:  # every other field, and the inputs themselves, against a recomputation
        recompute(path)
    except InputError as exc:
        raise _gate_error(path, str(exc).removeprefix(f"{path}: ")) from None
    for v in verdicts:
        if v["outcome"] in BAD_OUTCOMES or (strict and v["status"] not in ("reproduced", "consistent")):
            print(
                f"paper_check: {v['outcome']}: {v['claim']} [{v['scenario']}] status "
                f"{v['status']}, recorded {v['expected']}",
                file=sys.stderr,
            )
        if v.get("practical_outcome") in BAD_OUTCOMES:
            print(
                f"paper_check: practical band {v['practical_outcome']}: {v['claim']} [{v['scenario']}] "
                f"practical_status {v['practical_status']}, recorded {v['expected_practical']}",
                file=sys.stderr,
            )
    print(f"paper_check gate: exit {code} ({'FAIL' if code else 'OK'}), from {path}")
    return code


def record_claims(claims: Path, lock: Path | None, reason: str | None) -> int:
    """``--record-claims``: write the claims' judged content into its lock, logging a change with its reason."""
    doc = load_claims(claims)
    claims = Path(_display_path(claims))
    lock = Path(_display_path(lock)) if lock is not None else lock_path_for(claims)
    if lock.is_file():
        read_lock(lock)  # a malformed lock is refused, not overwritten
    new, diffs = record(doc, lock, reason, claims_name=Path(claims).name)
    if lock.is_file() and not diffs:
        print(f"claims {claims}: judged content as recorded in {lock}; nothing to record")
        return 0
    write_lock(new, lock)
    if diffs:
        listed = ", ".join(f"{c} {f}" for c, f, _a, _b in diffs)
        print(
            f"recorded a deliberate change of claims {claims} in {lock}: {listed}; reason: {new['changes'][-1]['reason']}"
        )
    else:
        print(f"recorded the fingerprint of claims {claims} in {lock} (the original record, no change logged)")
    return 0
