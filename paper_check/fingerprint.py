"""The claims file's judged content and its committed fingerprint (``claims.lock.json``).

What is judged in a claims file is a small part of it: per entry its kind, the table it
is judged on, whether it is checkable, the metrics, the scenarios, the relation (lhs, op,
rhs -- a controller, a threshold or a config key -- and unit), the exercise condition,
the expected status per scenario under the numerical rule and under the practical band
(``expected_practical``), and the finding the claim is counted in (``finding``: the
grouping of the headline); for the document the controllers, which one is
proposed and which the baseline (the direction of every ratio) and the tie rule's safety
factor.  The prose (titles, quotes, interpretation, reasons, evidence) is not judged.

The lock, committed beside the claims file, holds that content in canonical form with one
sha256 per claim, so that a difference names the claim and the field.  ``paper-check``
refuses a claims file whose judged content differs from its lock (exit 2); a deliberate
change is recorded with ``paper-check --record-claims --reason "..."``, which rewrites the
lock with an entry in its ``changes`` log (the reason and the fields changed, no date:
the commit that carries the lock dates it).  A lock whose fingerprint is not the one of
the paper's original record (``original``) must have such an entry; the verdicts JSON
carries the log and the HTML report says so on its first screen.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .inputs import InputError

__all__ = [
    "LOCK_SCHEMA",
    "judged_content",
    "fingerprint",
    "lock_path_for",
    "lock_required",
    "read_lock",
    "differences",
    "verify",
    "record",
]

LOCK_SCHEMA = 1
_DOC = "(document)"  # the key of the document-level fields in messages


def _canon(value: Any) -> Any:
    """Numbers as floats (0.5 and 1/2, 50 and 50.0 are one threshold); lists and mappings recursively."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, Mapping):
        return {str(k): _canon(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canon(v) for v in value]
    return str(value)


def _sha(value: Any) -> str:
    blob = json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return hashlib.sha256(blob.encode()).hexdigest()


def judged_content(doc: Mapping) -> dict:
    """``{"document": fields, "claims": {id: fields}}`` of a validated claims document (canonical)."""
    claims = {}
    for c in doc["claims"]:
        rel = c["relation"]
        claims[c["id"]] = _canon(
            {
                "kind": c["kind"],
                "data": c["data"],
                "checkable": c["checkable"],
                "metrics": list(c["metrics"]),
                "scenarios": list(c["scenarios"]),
                "lhs": list(rel["lhs"]),
                "op": rel["op"],
                "rhs": rel["rhs"],
                "unit": rel.get("unit"),
                "exercised_by": c.get("exercised_by"),
                "expected": dict(c["expected"]),
                # the practical band's recorded status and the finding the row is counted in
                "expected_practical": None if c.get("expected_practical") is None else dict(c["expected_practical"]),
                "finding": c.get("finding"),
            }
        )
    document = _canon(
        {
            "controllers": list(doc["controllers"]),
            "proposed": doc["proposed"],
            "baseline": doc["baseline"],
            "tie_rule.safety_factor": doc["tie_rule"]["safety_factor"],
        }
    )
    return {"document": document, "claims": claims}


def fingerprint(doc: Mapping) -> dict:
    """The lock body of a validated claims document: fields and sha256 per claim, and the overall sha256."""
    content = judged_content(doc)
    claims = {cid: {"sha256": _sha(f), "fields": f} for cid, f in content["claims"].items()}
    document = {"sha256": _sha(content["document"]), "fields": content["document"]}
    overall = _sha({"document": document["sha256"], "claims": {k: v["sha256"] for k, v in claims.items()}})
    return {"fingerprint": overall, "document": document, "claims": claims}


def lock_path_for(claims: str | Path) -> Path:
    """The lock beside a claims file: ``claims.yaml`` -> ``claims.lock.json``."""
    p = Path(claims)
    return p.with_name(p.stem + ".lock.json")


def lock_required(claims: str | Path) -> bool:
    """True for the paper's claims file: ``paper_check/claims.yaml`` of a checkout (beside the
    package's ``__init__.py``) or of the installed package.  Another claims file (a test's, a
    study's) is checked against a lock only when one lies beside it."""
    p = Path(claims).resolve()
    own = Path(__file__).resolve().with_name("claims.yaml")
    return p == own or (p.name == "claims.yaml" and (p.parent / "__init__.py").is_file())


def _fmt(v: Any) -> str:
    return repr(v)


def shown(path: str | Path) -> str:
    """``path`` relative to the working directory when inside it (as messages and the JSON name files)."""
    p = Path(path).resolve()
    try:
        return p.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return p.as_posix()


def read_lock(path: str | Path) -> dict:
    """Read and check a lock file (structure, every sha256, the change log), or InputError."""
    p = Path(shown(path))
    try:
        lock = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"claims lock {p} not found") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"claims lock {p}: cannot read it: {exc}") from None
    if not isinstance(lock, dict) or lock.get("schema") != LOCK_SCHEMA:
        raise InputError(f"claims lock {p}: not a claims lock of schema {LOCK_SCHEMA}")
    for key, typ in (("fingerprint", str), ("original", str), ("document", dict), ("claims", dict), ("changes", list)):
        if not isinstance(lock.get(key), typ):
            raise InputError(f"claims lock {p}: field '{key}' missing or not a {typ.__name__}")
    entries = {_DOC: lock["document"], **lock["claims"]}
    for cid, e in entries.items():
        if not isinstance(e, dict) or not isinstance(e.get("fields"), dict) or _sha(e["fields"]) != e.get("sha256"):
            raise InputError(
                f"claims lock {p}: the sha256 of {cid} is not the one of its recorded fields (edited by hand?)"
            )
    overall = _sha(
        {"document": lock["document"]["sha256"], "claims": {k: v["sha256"] for k, v in lock["claims"].items()}}
    )
    if overall != lock["fingerprint"]:
        raise InputError(f"claims lock {p}: field 'fingerprint' is not the sha256 of its claims (edited by hand?)")
    for i, ch in enumerate(lock["changes"]):
        if not isinstance(ch, dict) or not isinstance(ch.get("reason"), str) or not ch["reason"].strip():
            raise InputError(f"claims lock {p}: changes[{i}] has no reason")
        if not isinstance(ch.get("fields"), dict):
            raise InputError(f"claims lock {p}: changes[{i}] has no 'fields' (claim -> changed fields)")
    if lock["fingerprint"] != lock["original"] and not lock["changes"]:
        raise InputError(
            f"claims lock {p}: its fingerprint differs from the paper's original record but no change is "
            "recorded in 'changes' (record one with paper-check --record-claims --reason)"
        )
    return lock


def differences(now: Mapping, lock: Mapping) -> list[tuple[str, str, Any, Any]]:
    """``[(claim, field, value now, value recorded)]`` between a fingerprint and a lock; a
    claim added or removed is field ``(claim)`` with None on the missing side."""
    out = []
    entries_now = {_DOC: now["document"], **now["claims"]}
    entries_rec = {_DOC: lock["document"], **lock["claims"]}
    for cid in list(entries_now) + [c for c in entries_rec if c not in entries_now]:
        a, b = entries_now.get(cid), entries_rec.get(cid)
        if a is None or b is None:
            out.append((cid, "(claim)", None if a is None else "present", None if b is None else "present"))
            continue
        if a["sha256"] == b["sha256"]:
            continue
        fa, fb = a["fields"], b["fields"]
        for key in list(fa) + [k for k in fb if k not in fa]:
            va, vb = fa.get(key), fb.get(key)
            if va == vb:
                continue
            if isinstance(va, dict) and isinstance(vb, dict):  # expected: per scenario
                for s in list(va) + [s for s in vb if s not in va]:
                    if va.get(s) != vb.get(s):
                        out.append((cid, f"{key}.{s}", va.get(s), vb.get(s)))
            else:
                out.append((cid, key, va, vb))
    return out


def _message(claims: Path, lock: Path, diffs: list) -> str:
    cid, field, now, rec = diffs[0]
    if field == "(claim)":
        what = (
            f"claim {cid!r} is not in the recorded fingerprint"
            if rec is None
            else f"claim {cid!r} of the recorded fingerprint is missing"
        )
    else:
        what = f"{cid} field {field!r} is {_fmt(now)} but the recorded fingerprint has {_fmt(rec)}"
    more = f" (and {len(diffs) - 1} more difference(s))" if len(diffs) > 1 else ""
    return (
        f"claims {claims}: {what}{more} ({lock}); record a deliberate change with "
        f"'paper-check --record-claims --reason \"...\"'"
    )


def verify(doc: Mapping, claims: str | Path, lock: str | Path | None = None) -> dict | None:
    """The lock of ``claims`` checked against its validated document ``doc``.

    Returns ``{"path", "fingerprint", "original", "changes"}`` of the lock, or None when the
    claims file has no lock and needs none (:func:`lock_required`).  Raises InputError on a
    difference (naming the claim, the field and both values), a missing or malformed lock.
    """
    claims = Path(shown(claims))
    lock_p = Path(shown(lock)) if lock is not None else lock_path_for(claims)
    if lock is None and not lock_p.is_file():
        if lock_required(claims):
            raise InputError(
                f"claims {claims}: its fingerprint {lock_p} is missing; restore it from git or record one with "
                "'paper-check --record-claims --reason \"...\"'"
            )
        return None
    rec = read_lock(lock_p)
    diffs = differences(fingerprint(doc), rec)
    if diffs:
        raise InputError(_message(claims, lock_p, diffs))
    return {"fingerprint": rec["fingerprint"], "original": rec["original"], "changes": rec["changes"]}


def record(doc: Mapping, lock: str | Path, reason: str, claims_name: str = "claims.yaml") -> tuple[dict, list]:
    """Rewrite (or create) the lock for ``doc``; returns ``(lock, differences)``.

    A new lock has an empty change log (its fingerprint is the original record); an
    existing one gets an entry ``{reason, fields: {claim: [field, ...]}, fingerprint}``
    when the judged content differs, and is left as it is otherwise.
    """
    reason = " ".join(str(reason or "").split())
    if len(reason) < 10:
        raise InputError("--record-claims needs --reason with the reason of the change (at least 10 characters)")
    lock_p = Path(lock)
    now = fingerprint(doc)
    header = {
        "schema": LOCK_SCHEMA,
        "about": (
            f"Fingerprint of the judged content of {claims_name} (paper_check/fingerprint.py). "
            "Do not edit: paper-check --record-claims --reason '...' records a deliberate change."
        ),
    }
    if not lock_p.is_file():
        out = {**header, "fingerprint": now["fingerprint"], "original": now["fingerprint"], "changes": []}
        out.update(document=now["document"], claims=now["claims"])
        return out, []
    old = read_lock(lock_p)
    diffs = differences(now, old)
    if not diffs:
        return old, []
    fields: dict[str, list[str]] = {}
    for cid, field, _a, _b in diffs:
        fields.setdefault(cid, []).append(field)
    change = {"reason": reason, "fields": fields, "fingerprint": now["fingerprint"]}
    out = {**header, "fingerprint": now["fingerprint"], "original": old["original"]}
    out["changes"] = [*old["changes"], change]
    out.update(document=now["document"], claims=now["claims"])
    return out, diffs


def write_lock(lock: Mapping, path: str | Path) -> None:
    """Write a lock as indented, key-ordered JSON (one canonical text per content)."""
    from afhsm.plumbing._io import atomic_write_text

    atomic_write_text(path, json.dumps(lock, indent=1, sort_keys=False, ensure_ascii=False) + "\n")
