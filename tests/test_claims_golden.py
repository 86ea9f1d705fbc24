"""Golden test of the claims file: every relation, threshold and recorded status is pinned.

Loosening a claim (``<`` to ``<=``, a bound from 0.5 m to 50 m), dropping a metric, or
recording a new failure as known changes the normalised claims below and fails this
test until tests/golden/claims.yaml is edited too, with its reason in ``changes``.
Tests elsewhere select claims by id, never by the text of their relation.
"""

from pathlib import Path

import yaml

import paper_check

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = yaml.safe_load((ROOT / "tests" / "golden" / "claims.yaml").read_text())


def _normalised():
    doc = paper_check.load_claims(ROOT / "paper_check" / "claims.yaml")
    return doc, {
        c["id"]: {
            "kind": c["kind"],
            "data": c["data"],
            "checkable": c["checkable"],
            "metrics": c["metrics"],
            "relation": c["relation"],
            "exercised_by": c.get("exercised_by"),
            "expected": c["expected"],
        }
        for c in doc["claims"]
    }


def test_every_claim_is_pinned():
    doc, got = _normalised()
    assert list(got) == list(GOLDEN["claims"]), "claim ids or their order changed"
    for cid, want in GOLDEN["claims"].items():
        assert got[cid] == want, f"claim {cid!r} differs from tests/golden/claims.yaml"
    assert doc["tie_rule"]["safety_factor"] == GOLDEN["tie_rule"]["safety_factor"]


def test_golden_edits_carry_a_reason():
    assert GOLDEN["changes"] and all(isinstance(c, str) and len(c) > 20 for c in GOLDEN["changes"])


def test_golden_catches_a_loosened_claim(tmp_path):
    """Loosening mutations of the claims file: each one must change the normalised record."""
    raw = yaml.safe_load((ROOT / "paper_check" / "claims.yaml").read_text())

    def normal(doc):
        return {c["id"]: (c["relation"], c["expected"]) for c in paper_check.validate_claims(doc)["claims"]}

    base = normal(raw)
    for edit in (
        lambda c: c["relation"].update(op="<=") if c["id"] == "torque-rms" else None,
        lambda c: c["relation"].update(rhs=50.0) if c["id"] == "bounded-position" else None,
        lambda c: c.update(expected="not_reproduced", reason="x", evidence="y") if c["id"] == "energy" else None,
    ):
        doc = yaml.safe_load(yaml.safe_dump(raw))
        for c in doc["claims"]:
            edit(c)
        assert normal(doc) != base
