"""The claims file: loading it with the strict YAML loader and validating its structure (the
schema ``paper_check/claims.schema.yaml``, then every entry, finding, relation and recorded
status), with the values an entry may take."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .errors import InputError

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
        if not comparative and not has_text(claim.get("rationale")):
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
            if not has_text(text):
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
            if not has_text(text):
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


def has_text(val: Any) -> bool:
    """True for a non-empty string or a non-empty mapping of non-empty strings."""
    if isinstance(val, Mapping):
        return bool(val) and all(has_text(v) for v in val.values())
    return isinstance(val, str) and bool(val.strip())


def is_number(val: Any) -> bool:
    """A real finite number (booleans excluded)."""
    return isinstance(val, numbers.Real) and not isinstance(val, bool) and math.isfinite(float(val))
