"""Evaluate claims against the summary tables: one verdict per (claim, scenario).

Two kinds of entries live in the claims file, and they are never counted together:

* a **claim** (``kind: claim``) compares the proposed controller with the baseline
  (``afhsm < sm`` on every judged metric).  Its ``status`` is

  - ``reproduced``: the relation holds on every metric, each by more than the
    numerical resolution (below);
  - ``not_reproduced``: the relation fails on at least one metric by more than the
    resolution;
  - ``inconclusive``: no metric fails decisively, but at least one comparison is a
    tie: ``|ratio - 1|`` is inside ``safety_factor x`` the measured resolution of
    that ratio (``results/tables/resolution.csv``);
  - ``not_checkable``: the claims file says why the paper's words map onto no
    metric (no comparison is made).

* a **consistency check** (``kind: consistency``) tests a limit (boundedness,
  saturation respected).  It can only show that nothing broke, so it is never a
  reproduced claim: its status is ``consistent``, ``inconsistent`` or, when its
  ``exercised_by`` condition fails (e.g. no wheel torque ever reached the limit),
  ``not_exercised``.

The ``expected`` status of every row is recorded in the claims file.  ``ok`` is
``status == expected``; the ``outcome`` says how a row compares with the record:

==============  =====================================================================
outcome         meaning
==============  =====================================================================
passed          as recorded, and the claim is reproduced / the check consistent
xfail           as recorded: a known deviation (not_reproduced, inconsistent)
inconclusive    as recorded: a tie within the resolution
not_checkable   as recorded: the paper's words map onto no metric
not_exercised   as recorded: the checked path was not active in the runs
failed          differs: the record says reproduced / consistent, the run does not
xpass           differs: the record says a deviation, the run reproduces
changed         differs in another way (e.g. recorded inconclusive, now decisive)
==============  =====================================================================

Practical band.  With a band ``b`` (``config/assumptions.yaml`` entry
``verdicts.practical_band``, :func:`paper_check.inputs.read_practical_band`) every
comparative verdict also gets a ``practical_status``: a metric whose ratio lies within
``[1/(1+b), 1+b]`` is ``equivalent`` (a practical tie), outside it the relation decides
(:func:`practical_status_of`); its ``margin`` is the least favourable metric's ratio.  The
practical status is gated against ``expected_practical`` (``practical_outcome``), beside,
never pooled with, the numerical one.  Rows that share one mechanism form one *finding*
(:func:`findings`): holds / mixed / fails under each band.

Attribution.  Given the equal-gain table (both controllers at SM's gamma and at
AFHSM's gamma, ``results/tables/equal_gain.csv``), each comparative verdict also
gets the verdict at each equal gain and a one-line ``cause``: the switching gain
(the verdict changes or vanishes at equal gain), the estimator (it persists at
equal gain), neither, or mixed.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from .attribution import attribute, index_equal_gain
from .evidence import (
    OPERATORS,
    comparative_status,
    judge_ratio,
    margin_of,
    metric_evidence,
    practical_status_of,
    relation_text,
    resolution_of,
    resolve_threshold,
    within_band,
)
from .findings import (
    FINDING_STATUSES,
    PRACTICAL_STATUSES,
    count_findings,
    count_practical,
    finding_status,
    findings,
)
from .inputs import index_summary, validate_claims

__all__ = [
    "LABELS",
    "STATUS_LABELS",
    "CLAIM_STATUSES",
    "CONSISTENCY_STATUSES",
    "evaluate",
    "exit_code",
    "count_outcomes",
    "count_statuses",
    "outcome_of",
    "relation_text",
    "attribute",
    "judge_ratio",
    "PRACTICAL_STATUSES",
    "FINDING_STATUSES",
    "practical_status_of",
    "finding_status",
    "findings",
    "count_findings",
    "count_practical",
]

CLAIM_STATUSES = ("reproduced", "not_reproduced", "inconclusive", "not_checkable")
CONSISTENCY_STATUSES = ("consistent", "inconsistent", "not_exercised")
STATUS_LABELS = {
    "reproduced": "REPRODUCED",
    "not_reproduced": "NOT REPRODUCED",
    "inconclusive": "INCONCLUSIVE (tie within resolution)",
    "not_checkable": "NOT CHECKABLE",
    "consistent": "CONSISTENT",
    "inconsistent": "INCONSISTENT",
    "not_exercised": "NOT EXERCISED",
    "equivalent": "EQUIVALENT (within the practical band)",
}
LABELS = {
    "passed": "as recorded",
    "xfail": "known deviation",
    "inconclusive": "as recorded (tie)",
    "not_checkable": "as recorded",
    "not_exercised": "as recorded",
    "failed": "FAILED (unexpected)",
    "xpass": "XPASS (strict)",
    "changed": "CHANGED (unexpected)",
}
#: outcomes that fail the gate
BAD_OUTCOMES = ("failed", "xpass", "changed")
_POSITIVE = ("reproduced", "consistent")
_DEVIATION = ("not_reproduced", "inconsistent")


def outcome_of(status: str, expected: str) -> str:
    """The outcome of a row from its status and its recorded (expected) status."""
    if status == expected:
        if status in _POSITIVE:
            return "passed"
        if status in _DEVIATION:
            return "xfail"
        return status  # inconclusive, not_checkable, not_exercised
    if expected in _POSITIVE:
        return "failed"
    if status in _POSITIVE:
        return "xpass"
    return "changed"


def evaluate(
    summary_rows: Iterable[Mapping],
    claims: Mapping,
    config: Mapping | None = None,
    *,
    resolution: Mapping | None = None,
    equal_gain: Iterable[Mapping] | None = None,
    tables: Mapping[str, Iterable[Mapping]] | None = None,
    summary_name: str = "summary",
    claims_name: str = "claims",
    config_name: str = "config",
    practical_band: float | None = None,
) -> list[dict]:
    """Verdicts of every entry in every one of its scenarios.

    Parameters
    ----------
    summary_rows : iterable of mappings
        Rows of ``summary.csv`` (``scenario``, ``controller`` and metric columns): the
        ``paper`` data every entry is judged on unless it names another ``data``.
    claims : mapping
        The parsed claims document (raw YAML or the output of ``validate_claims``).
    config : mapping, optional
        The parsed configuration; needed by thresholds written ``{config: key}``.
    resolution : mapping, optional
        ``{(scenario, metric): r}``, the measured relative resolution of the
        ratio proposed/baseline (see :func:`paper_check.inputs.read_resolution_csv`).
        Without it no tie can be detected and every comparison is decided by its sign.
    equal_gain : iterable of mappings, optional
        Rows of ``equal_gain.csv`` (``scenario``, ``controller``, ``gamma_from`` and
        metrics); with it every comparative verdict is attributed.
    tables : mapping, optional
        Further summary tables by data name (e.g. ``{"saturation": rows}``); an entry
        whose ``data`` table is not given is skipped.
    practical_band : float, optional
        The practical-equivalence band ``b`` (declared in config/assumptions.yaml); with it
        every comparative row gets ``practical_status`` and ``practical_outcome`` (without
        it they are None).  ``margin`` is recorded either way.

    Returns
    -------
    list of dict
        One verdict per (entry, scenario), in claims-file order; see :func:`_verdict`.

    Raises
    ------
    InputError
        A missing/malformed input (column, row, NaN, config key, claims structure).

    See Also
    --------
    paper_check.check.check_files : reads the input files and calls this.
    exit_code, count_outcomes, findings : what is made of the verdicts.

    Examples
    --------
    A made-up summary in which AFHSM halves SM's every metric, judged on the shipped claims:

    >>> import afhsm, paper_check
    >>> from afhsm.physics.metrics import METRIC_NAMES
    >>> from paper_check.check import DEFAULT_CLAIMS
    >>> from paper_check.inputs import load_claims
    >>> claims = load_claims(DEFAULT_CLAIMS)
    >>> rows = [{"scenario": s, "controller": c, **dict.fromkeys(METRIC_NAMES, v)}
    ...         for s in ("triangle", "convex") for c, v in (("sm", 0.2), ("afhsm", 0.1))]
    >>> v = paper_check.evaluate(rows, claims, afhsm.default_config())
    >>> v[0]["kind"], v[0]["scenario"], v[0]["status"]
    ('claim', 'triangle', 'reproduced')
    >>> paper_check.evaluate(rows[:1], claims, afhsm.default_config())
    Traceback (most recent call last):
    ...
    paper_check.errors.InputError: summary: missing row scenario='triangle', controller='afhsm'
    """
    doc = validate_claims(claims, name=claims_name)  # idempotent on validated input
    data_rows = {"paper": list(summary_rows), **{k: list(v) for k, v in (tables or {}).items()}}
    judged = [c for c in doc["claims"] if c["data"] in data_rows]
    indexed = {}
    for data, rows in data_rows.items():
        mine = [c for c in judged if c["data"] == data]
        if mine:
            name = summary_name if data == "paper" else f"{data} summary"
            indexed[data] = index_summary(rows, _needed_rows(mine, doc), _needed_metrics(mine), name=name)
    eq = index_equal_gain(equal_gain, doc) if equal_gain is not None else None
    tie = doc["tie_rule"]
    verdicts = []
    for claim in judged:
        threshold = resolve_threshold(claim["relation"]["rhs"], config, config_name)
        for scenario in claim["scenarios"]:
            values = {c: indexed[claim["data"]][(scenario, c)] for c in doc["controllers"]}
            v = _verdict(claim, scenario, values, threshold, doc, resolution, tie["safety_factor"], practical_band)
            if eq is not None and claim["kind"] == "claim" and claim["checkable"]:
                v["equal_gain"], v["cause"] = attribute(
                    claim, scenario, v, eq, doc, resolution, tie["safety_factor"], practical_band
                )
            verdicts.append(v)
    return verdicts


def _needed_rows(claims: list, doc: Mapping) -> list[tuple[str, str]]:
    """(scenario, controller) rows the entries refer to: every controller per scenario."""
    return [(s, c) for claim in claims for s in claim["scenarios"] for c in doc["controllers"]]


def _needed_metrics(claims: list) -> list[str]:
    """Summary columns the entries refer to (judged, context and exercise metrics)."""
    out = []
    for c in claims:
        out += c["metrics"] + c["context_metrics"]
        if c.get("exercised_by"):
            out.append(c["exercised_by"]["metric"])
    return out


def _consistency_status(claim: Mapping, evidence: list[dict], values: Mapping) -> str:
    """consistent / inconsistent / not_exercised."""
    ex = claim.get("exercised_by")
    if ex:
        exercised = [OPERATORS[ex["op"]](values[c][ex["metric"]], ex["value"]) for c in claim["relation"]["lhs"]]
        if not all(exercised):
            return "not_exercised"
    return "consistent" if all(e["holds"] for e in evidence) else "inconsistent"


def _verdict(
    claim: Mapping,
    scenario: str,
    values: Mapping,
    threshold: dict | None,
    doc: Mapping,
    resolution: Mapping | None,
    safety: float,
    band: float | None = None,
) -> dict:
    """The verdict dict of one entry in one scenario.

    Keys: ``claim``, ``kind``, ``data``, ``scenario``, ``title``, ``relation`` (text),
    ``status``, ``expected``, ``outcome``, ``label`` (of the status), ``ok`` (status
    as recorded), ``metrics`` (per-metric evidence, see :func:`metric_evidence`),
    ``context`` (reported, not judged), ``paper`` (quotes), ``interpretation``,
    ``rationale``, ``reason``, ``evidence``; for claims also ``equal_gain`` and
    ``cause`` when the equal-gain table was given.  Every row also has ``finding``, ``margin``,
    ``margin_metric``, ``practical_status``, ``expected_practical``, ``practical_outcome``,
    ``practical_ok`` and ``practical_label`` (None for a consistency check, and the practical
    ones None without a band).
    """
    if claim["checkable"]:
        evidence = [
            metric_evidence(
                m,
                claim["relation"],
                values,
                threshold,
                doc,
                resolution_of(resolution, scenario, m) if claim["kind"] == "claim" else None,
                safety,
            )
            for m in claim["metrics"]
        ]
    else:
        evidence = []
    if not claim["checkable"]:
        status = "not_checkable"
    elif claim["kind"] == "claim":
        status = comparative_status(evidence)
    else:
        status = _consistency_status(claim, evidence, values)
    expected = claim["expected"][scenario]
    outcome = outcome_of(status, expected)
    margin = margin_metric = practical = expected_p = outcome_p = None
    if claim["kind"] == "claim":
        expected_p = claim["expected_practical"][scenario]
        if claim["checkable"]:
            margin, margin_metric = margin_of(evidence, claim["relation"]["op"])
            if band is not None:
                for e in evidence:
                    e["equivalent"] = within_band(e["ratio"], band) and not e.get("tie")
        if band is not None:
            practical = practical_status_of(evidence, band) if claim["checkable"] else "not_checkable"
            outcome_p = outcome_of(practical, expected_p)
    ctx = {m: {c: values[c][m] for c in values} for m in claim["context_metrics"]}
    if claim.get("exercised_by"):
        m = claim["exercised_by"]["metric"]
        ctx.setdefault(m, {c: values[c][m] for c in values})
    return {
        "claim": claim["id"],
        "kind": claim["kind"],
        "data": claim["data"],
        "scenario": scenario,
        "title": claim["title"],
        "relation": relation_text(claim["relation"], threshold),
        "status": status,
        "expected": expected,
        "outcome": outcome,
        "label": STATUS_LABELS[status],
        "ok": status == expected,
        "finding": claim.get("finding"),
        "margin": margin,
        "margin_metric": margin_metric,
        "practical_status": practical,
        "practical_band": band if claim["kind"] == "claim" else None,
        "expected_practical": expected_p,
        "practical_outcome": outcome_p,
        "practical_ok": None if practical is None else practical == expected_p,
        "practical_label": None if practical is None else STATUS_LABELS[practical],
        "metrics": evidence,
        "context": ctx,
        "paper": claim["paper"],
        "interpretation": _scenario_text(claim.get("interpretation"), scenario),
        "rationale": _scenario_text(claim.get("rationale"), scenario),
        "reason": _scenario_text(claim.get("reason"), scenario),
        "evidence": _scenario_text(claim.get("evidence"), scenario),
        "practical_reason": _scenario_text(claim.get("practical_reason"), scenario),
    }


def _scenario_text(val: Any, scenario: str) -> str | None:
    """A free-text field that may be a string or a mapping scenario -> string."""
    if isinstance(val, Mapping):
        val = val.get(scenario)
    return " ".join(str(val).split()) if val else None


def count_outcomes(verdicts: Iterable[Mapping]) -> dict[str, int]:
    """Number of verdicts per outcome."""
    counts = dict.fromkeys(LABELS, 0)
    for v in verdicts:
        counts[v["outcome"]] += 1
    return counts


def count_statuses(verdicts: Iterable[Mapping], kind: str) -> dict[str, int]:
    """Number of rows of one kind (``claim`` or ``consistency``) per status."""
    keys = CLAIM_STATUSES if kind == "claim" else CONSISTENCY_STATUSES
    counts = dict.fromkeys(keys, 0)
    for v in verdicts:
        if v["kind"] == kind:
            counts[v["status"]] += 1
    return counts


def exit_code(verdicts: Iterable[Mapping], strict: bool = False) -> int:
    """0 when every status is as recorded in the claims file, else 1.

    Both bands are gated: the numerical status against ``expected`` (``outcome``) and the
    practical one against ``expected_practical`` (``practical_outcome``, when a band was given).

    With ``strict`` every comparative claim must also be reproduced (a recorded
    deviation, tie or uncheckable claim gives 1) and every consistency check
    consistent.
    """
    for v in verdicts:
        if v["outcome"] in BAD_OUTCOMES or v.get("practical_outcome") in BAD_OUTCOMES:
            return 1
        if strict and v["status"] not in _POSITIVE:
            return 1
    return 0
