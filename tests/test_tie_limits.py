"""Every comparative claim can pass and can fail at the tie limits actually in force.

The limits are those of the committed reference run (reference/tables/resolution.csv,
regenerated with every default run by ``afhsm reference refresh``).  For each claim x
scenario x judged metric: a ratio just beyond its limit on the favourable side is
REPRODUCED, one just beyond on the other side is NOT REPRODUCED, and one inside is a
tie.  A check whose limit reached 1 could never pass: that is a defect, like a check
that cannot fail.
"""

import copy
from pathlib import Path

import pytest

from afhsm.config import default_config
from afhsm.physics.metrics import METRIC_NAMES
from afhsm.plumbing.rules import GAMMA_FROM as RULE_GAMMA_FROM
from paper_check import evaluate
from paper_check.by_rule import rule_resolution
from paper_check.inputs import load_claims, read_resolution_csv

ROOT = Path(__file__).resolve().parents[1]
RESOLUTION = ROOT / "reference" / "tables" / "resolution.csv"
CONFIG = default_config()


def _doc():
    doc = load_claims(ROOT / "paper_check" / "claims.yaml")
    for c in doc["claims"]:
        if c["checkable"]:
            c["expected"] = dict.fromkeys(c["scenarios"], "reproduced" if c["kind"] == "claim" else "consistent")
    return doc


def _rows(doc, scenario, metric, ratio):
    """SM at 1 on every metric, AFHSM at 1 except ``metric`` = ratio (every scenario present)."""
    rows = []
    for sc in doc["scenarios"]:
        rows.append({"scenario": sc, "controller": "sm", **dict.fromkeys(METRIC_NAMES, 1.0)})
        af = dict.fromkeys(METRIC_NAMES, 0.5)  # every other claim holds decisively
        if sc == scenario:
            af[metric] = ratio
        rows.append({"scenario": sc, "controller": "afhsm", **af})
    return rows


def _cases():
    doc = _doc()
    return [
        (c["id"], sc, m)
        for c in doc["claims"]
        if c["kind"] == "claim" and c["checkable"] and c["data"] == "paper"
        for sc in c["scenarios"]
        for m in c["metrics"]
    ]


@pytest.mark.parametrize("rule", list(RULE_GAMMA_FROM))
@pytest.mark.parametrize(("claim", "scenario", "metric"), _cases())
def test_each_claim_can_pass_and_fail_at_its_limit(claim, scenario, metric, rule):
    doc = _doc()
    res = rule_resolution(read_resolution_csv(RESOLUTION), rule)
    safety = doc["tie_rule"]["safety_factor"]
    limit = safety * res[(scenario, metric)]
    assert limit < 0.5, f"tie limit {limit} of {claim}/{scenario}/{metric} ({rule}): the claim could never pass"
    entry = next(c for c in doc["claims"] if c["id"] == claim)
    op = entry["relation"]["op"]
    good, bad = (
        (1 - 2 * limit - 1e-3, 1 + 2 * limit + 1e-3)
        if op in ("<", "<=")
        else (1 + 2 * limit + 1e-3, 1 - 2 * limit - 1e-3)
    )

    def status(ratio):
        (v,) = [
            v
            for v in evaluate(_rows(doc, scenario, metric, ratio), copy.deepcopy(doc), CONFIG, resolution=res)
            if v["claim"] == claim and v["scenario"] == scenario
        ]
        return v["status"]

    assert status(good) == "reproduced"
    assert status(bad) == "not_reproduced"
    if limit > 0:
        assert status(1 - 0.5 * limit) == "inconclusive"
        assert status(1 + 0.5 * limit) == "inconclusive"


def test_the_control_period_is_not_in_the_limits():
    import csv

    with RESOLUTION.open() as fh:
        header = next(csv.reader(fh))
    assert not any("dt" in h for h in header), header
    assert {"rel_substeps_double", "rel_substeps_quadruple", "seed_spread", "resolution"} <= set(header)
