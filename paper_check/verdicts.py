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

import math
import operator
from collections.abc import Iterable, Mapping
from typing import Any

from .inputs import InputError, config_value, index_summary, validate_claims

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
#: statuses of a comparative row under the practical band (``equivalent``: a practical tie)
PRACTICAL_STATUSES = ("reproduced", "not_reproduced", "equivalent", "inconclusive", "not_checkable")
#: statuses of a finding (:func:`finding_status`)
FINDING_STATUSES = ("holds", "mixed", "fails", "not_checkable")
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
_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}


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
    paper_check.inputs.InputError: summary: missing row scenario='triangle', controller='afhsm'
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
    eq = _index_equal_gain(equal_gain, doc) if equal_gain is not None else None
    tie = doc["tie_rule"]
    verdicts = []
    for claim in judged:
        threshold = _threshold(claim["relation"]["rhs"], config, config_name)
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


def _index_equal_gain(rows: Iterable[Mapping], doc: Mapping) -> dict:
    """``{(scenario, gamma_from): {controller: row}}`` of the equal-gain table."""
    out: dict = {}
    for r in rows:
        try:
            key = (str(r["scenario"]), str(r["gamma_from"]))
            out.setdefault(key, {})[str(r["controller"])] = r
        except KeyError as exc:
            raise InputError(f"equal-gain table: missing column {exc}") from None
    return out


def _threshold(rhs: Any, config: Mapping | None, config_name: str) -> dict | None:
    """Resolve a numeric or ``{config: key}`` right-hand side; None for a controller."""
    if isinstance(rhs, str):
        return None
    if isinstance(rhs, Mapping):
        key = rhs["config"]
        return {"value": config_value(config or {}, key, config_name), "source": f"{config_name}: {key}", "key": key}
    return {"value": float(rhs), "source": "claims file", "key": None}


def _comparative_status(evidence: list[dict]) -> str:
    """reproduced / not_reproduced / inconclusive from per-metric evidence."""
    if any(not e["holds"] and not e.get("tie") for e in evidence):
        return "not_reproduced"
    if any(e.get("tie") for e in evidence):
        return "inconclusive"
    return "reproduced"


def judge_ratio(ratio: float, tie_limit: float, op: str = "<") -> str:
    """Status of one comparison ``proposed op baseline`` given as a ratio proposed / baseline.

    The rule of every comparative verdict (:func:`_metric_evidence`,
    :func:`_comparative_status`) for a ratio computed elsewhere (the fronts' largest
    ratio at equal effort): a tie when ``|ratio - 1| <= tie_limit``.
    """
    holds = bool(_OPS[op](ratio, 1.0))
    tie = bool(abs(ratio - 1.0) <= tie_limit)
    return _comparative_status([{"holds": holds, "tie": tie}])


def _within(ratio: float | None, band: float) -> bool:
    """``ratio`` inside the practical band ``[1/(1+band), 1+band]``."""
    return ratio is not None and 1.0 / (1.0 + band) <= ratio <= 1.0 + band


def practical_status_of(evidence: list[dict], band: float) -> str:
    """Status of a comparative row under the practical band (per-metric ``evidence``).

    The band re-judges the comparisons the numerical rule resolves: a numerical tie stays a
    tie (inconclusive); a resolved metric inside the band is a practical tie (equivalent);
    outside it the relation decides.  The row: not_reproduced if a resolved metric fails
    outside the band, else inconclusive if a metric is a numerical tie, else equivalent if a
    metric lies inside the band, else reproduced.
    """
    inside = [_within(e["ratio"], band) and not e.get("tie") for e in evidence]
    if any(not e["holds"] and not e.get("tie") and not i for e, i in zip(evidence, inside, strict=True)):
        return "not_reproduced"
    if any(e.get("tie") for e in evidence):
        return "inconclusive"
    if any(inside):
        return "equivalent"
    return "reproduced"


def _margin(evidence: list[dict], op: str) -> tuple[float | None, str | None]:
    """The least favourable ratio lhs / rhs over the metrics and lhs controllers, and its metric
    (the largest for ``<``, ``<=``; the smallest for ``>``, ``>=``); None when a ratio is undefined."""
    pairs = [(ch["ratio"], e["metric"]) for e in evidence for ch in e["checks"]]
    if not pairs or any(r is None for r, _m in pairs):
        return None, None
    return (max if op in ("<", "<=") else min)(pairs, key=lambda p: p[0])


def finding_status(statuses: Iterable[str | None]) -> str | None:
    """A finding's status from its member rows' statuses (one band): not_checkable when every
    member is; else, over the checkable members, holds if every one is reproduced, fails if none
    is, mixed otherwise.  None when a member has no status (no band given)."""
    statuses = list(statuses)
    if any(s is None for s in statuses):
        return None
    judged = [s for s in statuses if s != "not_checkable"]
    if not judged:
        return "not_checkable"
    n = sum(s == "reproduced" for s in judged)
    return "holds" if n == len(judged) else ("fails" if n == 0 else "mixed")


def findings(verdicts: Iterable[Mapping], doc: Mapping) -> list[dict]:
    """One entry per finding of the claims file: ``id``, ``sentence``, ``members`` (its rows: claim,
    scenario, status, practical_status, margin, margin_metric, ratios), ``status`` and
    ``practical_status`` (:func:`finding_status`).  Findings without a judged row are left out."""
    doc = validate_claims(doc)
    rows = [v for v in verdicts if v["kind"] == "claim"]
    out = []
    for f in doc["findings"]:
        members = [
            {
                "claim": v["claim"],
                "scenario": v["scenario"],
                "status": v["status"],
                "practical_status": v.get("practical_status"),
                "margin": v.get("margin"),
                "margin_metric": v.get("margin_metric"),
                "ratios": {e["metric"]: e["ratio"] for e in v["metrics"]},
            }
            for v in rows
            if v.get("finding") == f["id"]
        ]
        if not members:
            continue
        out.append(
            {
                "id": f["id"],
                "sentence": f["sentence"],
                "status": finding_status(m["status"] for m in members),
                "practical_status": finding_status(m["practical_status"] for m in members),
                "members": members,
            }
        )
    return out


def count_findings(items: Iterable[Mapping], key: str = "status") -> dict[str, int]:
    """Number of findings per status (``key``: ``status`` or ``practical_status``)."""
    counts = dict.fromkeys(FINDING_STATUSES, 0)
    for f in items:
        if f[key] is not None:
            counts[f[key]] += 1
    return counts


def count_practical(verdicts: Iterable[Mapping]) -> dict[str, int]:
    """Number of comparative rows per status under the practical band."""
    counts = dict.fromkeys(PRACTICAL_STATUSES, 0)
    for v in verdicts:
        if v["kind"] == "claim" and v.get("practical_status") is not None:
            counts[v["practical_status"]] += 1
    return counts


def _consistency_status(claim: Mapping, evidence: list[dict], values: Mapping) -> str:
    """consistent / inconsistent / not_exercised."""
    ex = claim.get("exercised_by")
    if ex:
        exercised = [_OPS[ex["op"]](values[c][ex["metric"]], ex["value"]) for c in claim["relation"]["lhs"]]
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
    as recorded), ``metrics`` (per-metric evidence, see :func:`_metric_evidence`),
    ``context`` (reported, not judged), ``paper`` (quotes), ``interpretation``,
    ``rationale``, ``reason``, ``evidence``; for claims also ``equal_gain`` and
    ``cause`` when the equal-gain table was given.  Every row also has ``finding``, ``margin``,
    ``margin_metric``, ``practical_status``, ``expected_practical``, ``practical_outcome``,
    ``practical_ok`` and ``practical_label`` (None for a consistency check, and the practical
    ones None without a band).
    """
    if claim["checkable"]:
        evidence = [
            _metric_evidence(
                m,
                claim["relation"],
                values,
                threshold,
                doc,
                _res(resolution, scenario, m) if claim["kind"] == "claim" else None,
                safety,
            )
            for m in claim["metrics"]
        ]
    else:
        evidence = []
    if not claim["checkable"]:
        status = "not_checkable"
    elif claim["kind"] == "claim":
        status = _comparative_status(evidence)
    else:
        status = _consistency_status(claim, evidence, values)
    expected = claim["expected"][scenario]
    outcome = outcome_of(status, expected)
    margin = margin_metric = practical = expected_p = outcome_p = None
    if claim["kind"] == "claim":
        expected_p = claim["expected_practical"][scenario]
        if claim["checkable"]:
            margin, margin_metric = _margin(evidence, claim["relation"]["op"])
            if band is not None:
                for e in evidence:
                    e["equivalent"] = _within(e["ratio"], band) and not e.get("tie")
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


def _res(resolution: Mapping | None, scenario: str, metric: str) -> float | None:
    """Measured relative resolution of the ratio of ``metric`` in ``scenario``."""
    if resolution is None:
        return None
    if (scenario, metric) not in resolution:
        raise InputError(f"resolution table: no row for scenario={scenario!r}, metric={metric!r}")
    return float(resolution[(scenario, metric)])


def _res_equal_gain(resolution: Mapping | None, scenario: str, metric: str, gamma_from: str) -> tuple:
    """(resolution of the ratio at equal gain ``gamma_from``, where it comes from).

    From the equal-gain rows ``(scenario, metric, gamma_from)`` when the table has any;
    a table without equal-gain rows (an older run, a hand-made mapping) falls back to
    the fair rule's resolution and says so in the evidence.
    """
    if resolution is None:
        return None, None
    if any(len(k) == 3 for k in resolution):
        key = (scenario, metric, gamma_from)
        if key not in resolution:
            raise InputError(
                f"resolution table: no equal-gain row for scenario={scenario!r}, metric={metric!r}, "
                f"gamma_from={gamma_from!r}"
            )
        return float(resolution[key]), f"equal gain ({gamma_from})"
    return _res(resolution, scenario, metric), "fair rule (the table has no equal-gain rows)"


def _metric_evidence(
    metric: str,
    rel: Mapping,
    values: Mapping,
    threshold: dict | None,
    doc: Mapping,
    resolution: float | None = None,
    safety: float = 1.0,
) -> dict:
    """Evidence of one metric: every controller's value, the checks and the ratio.

    ``ratio`` is proposed / baseline (e.g. afhsm / sm; None when the baseline is 0);
    each check has its own ``ratio`` = lhs value / rhs value.  For a comparison with a
    measured ``resolution``, ``rel_diff = |ratio - 1|``, ``tie_limit = safety x
    resolution`` and ``tie`` (rel_diff <= tie_limit) are recorded.
    """
    vals = {c: values[c][metric] for c in values}
    if threshold is None:
        rhs_value, rhs_name = vals[rel["rhs"]], rel["rhs"]
    else:
        rhs_value, rhs_name = threshold["value"], threshold["source"]
    checks = [
        {
            "controller": c,
            "value": vals[c],
            "op": rel["op"],
            "rhs": rhs_name,
            "rhs_value": rhs_value,
            "ratio": ratio_or_none(vals[c], rhs_value),
            "holds": bool(_OPS[rel["op"]](vals[c], rhs_value)),
        }
        for c in rel["lhs"]
    ]
    out = {
        "metric": metric,
        "values": vals,
        "ratio": ratio_or_none(vals[doc["proposed"]], vals[doc["baseline"]]),
        "ratio_of": f"{doc['proposed']}/{doc['baseline']}",
        "checks": checks,
        "holds": all(ch["holds"] for ch in checks),
    }
    if threshold is not None:
        out["threshold"] = threshold["value"]
        out["threshold_source"] = threshold["source"]
    elif resolution is not None:
        r = out["ratio"]
        out["resolution"] = resolution
        out["tie_limit"] = safety * resolution
        out["rel_diff"] = None if r is None else abs(r - 1.0)
        out["tie"] = bool(r is not None and abs(r - 1.0) <= safety * resolution)
    return out


def attribute(
    claim: Mapping,
    scenario: str,
    verdict: Mapping,
    eq: Mapping,
    doc: Mapping,
    resolution: Mapping | None,
    safety: float,
    band: float | None = None,
) -> tuple[dict, str]:
    """Verdicts at equal switching gain and the one-line cause of the fair verdict.

    Returns ``({gamma_from: {"status", "ratios"}}, cause)``.  The cause reads:

    * *switching gain* -- at neither equal gain does the fair verdict persist (it
      reverses or becomes a tie);
    * *estimator* -- the verdict persists with both controllers at the same gain
      (each gain), so it comes from what differs then: the fuzzy estimator;
    * *neither* -- tie under the fair rule and at both equal gains;
    * *mixed* -- the verdict persists at one equal gain only.
    """
    out = {}
    for src in (doc["baseline"], doc["proposed"]):
        rows = eq.get((scenario, src))
        if rows is None or not all(c in rows for c in doc["controllers"]):
            raise InputError(f"equal-gain table: missing rows scenario={scenario!r}, gamma_from={src!r}")
        vals = {c: {} for c in doc["controllers"]}
        for m in claim["metrics"]:
            for c in doc["controllers"]:
                try:
                    vals[c][m] = float(rows[c][m])
                except (KeyError, TypeError, ValueError):
                    raise InputError(
                        f"equal-gain table: column {m!r} missing or not a number "
                        f"(scenario={scenario!r}, controller={c!r}, "
                        f"gamma_from={src!r})"
                    ) from None
        ev, sources = [], set()
        for m in claim["metrics"]:
            r, source = _res_equal_gain(resolution, scenario, m, src)
            ev.append(_metric_evidence(m, claim["relation"], vals, None, doc, r, safety))
            sources.add(source)
        out[src] = {"status": _comparative_status(ev), "ratios": {e["metric"]: e["ratio"] for e in ev}}
        if band is not None:  # beside the numerical status, never in the cause (which is the numerical rule's)
            out[src]["practical_status"] = practical_status_of(ev, band)
        if resolution is not None:
            out[src]["tie_limits"] = {e["metric"]: e.get("tie_limit") for e in ev}
            out[src]["resolution_from"] = " / ".join(sorted(s for s in sources if s))
    fair = verdict["status"]
    eq_statuses = [o["status"] for o in out.values()]
    same = sum(st == fair for st in eq_statuses)
    listed = ", ".join(f"{st.replace('_', ' ')} at {src.upper()}'s γ" for src, st in zip(out, eq_statuses, strict=True))
    if fair == "inconclusive" and same == len(eq_statuses):
        cause = "neither: a tie under the fair rule and at equal gain"
    elif same == len(eq_statuses):
        cause = f"estimator: persists at equal gain ({listed})"
    elif same == 0:
        cause = f"switching gain: does not persist at equal gain ({listed})"
    else:
        cause = f"mixed: persists at one equal gain only ({listed})"
    return out, cause


def ratio_or_none(num: float, den: float) -> float | None:
    """num / den, or None when undefined (den == 0)."""
    if den == 0.0:
        return None
    r = num / den
    return r if math.isfinite(r) else None


def _scenario_text(val: Any, scenario: str) -> str | None:
    """A free-text field that may be a string or a mapping scenario -> string."""
    if isinstance(val, Mapping):
        val = val.get(scenario)
    return " ".join(str(val).split()) if val else None


def relation_text(rel: Mapping, threshold: dict | None = None) -> str:
    """Human-readable relation, e.g. ``afhsm < sm`` or ``sm, afhsm <= 1 N m (config: ...)``."""
    lhs = ", ".join(rel["lhs"]) if not isinstance(rel["lhs"], str) else rel["lhs"]
    if not lhs:
        return "not checkable"
    if threshold is None and isinstance(rel["rhs"], str):
        return f"{lhs} {rel['op']} {rel['rhs']}"
    unit = f" {rel['unit']}" if rel.get("unit") else ""
    if threshold is None:  # unresolved config threshold
        return f"{lhs} {rel['op']} {rel['rhs']}"
    if threshold["key"]:
        return f"{lhs} {rel['op']} {threshold['value']:g}{unit} ({threshold['key']})"
    return f"{lhs} {rel['op']} {threshold['value']:g}{unit}"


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
