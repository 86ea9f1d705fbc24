"""The replication's finding in plain words, from a run's files: one source for README and the report.

:func:`finding_sentence` is the first bullet of README's "The finding" (the ``finding-sentence``
block that ``afhsm docs update`` writes from ``reference/``) and the first sentence of the
project report's first screen (written from ``results/``); :func:`finding_numbers` is the
sentence beneath it on the report's first screen.  Both read the comparative verdicts per gain
rule, ``tables/verdicts_by_rule.csv`` (or the same rows from ``paper_check.json``'s
``by_rule``), so README and the report of the same run cannot say different things.
"""

from __future__ import annotations

import json
from pathlib import Path

from ...plumbing._io import reading
from ...plumbing.rules import EFFORT_CLAIMS, GAIN_RULES
from ...plumbing.tables_io import read_keyed_rows

__all__ = ["baselines_sentence", "finding_numbers", "finding_sentence", "judged_rows", "one_change", "read_rows"]

#: the headline gain rule, and the one at which both controllers share SM's switching gain
HEADLINE, EQUAL = "fair", "equal_sm"


def read_rows(results) -> list[dict]:
    """The rows of ``tables/verdicts_by_rule.csv`` of a results-like folder (``results/`` or ``reference/``)."""
    path = Path(results) / "tables" / "verdicts_by_rule.csv"
    return read_keyed_rows(path, ("rule", "claim", "scenario"), what="table")


def judged_rows(rows) -> list[dict]:
    """The comparative rows that were judged (claims, not consistency checks; not NOT CHECKABLE)."""
    return [r for r in rows if r["kind"] == "claim" and r["status"] != "not_checkable"]


def _reproduced(rows, rule: str) -> frozenset:
    return frozenset((r["claim"], r["scenario"]) for r in rows if r["rule"] == rule and r["status"] == "reproduced")


def finding_sentence(rows) -> str:
    """What the replication finds, in one plain sentence, from the verdicts per gain rule ``rows``
    (:func:`read_rows`): whether AFHSM beats SM on every count, and whether the gain rule decides it."""
    rows = judged_rows(rows)
    rules = [g for g in GAIN_RULES if any(r["rule"] == g for r in rows)]
    if not rules:
        return "No comparative claim of the paper could be judged in this run."
    cells = {(r["claim"], r["scenario"]) for r in rows}
    held = {g: _reproduced(rows, g) for g in rules}
    if all(held[g] == cells for g in rules):
        return (
            "AFHSM beats sliding-mode control on every count the paper claims, under every gain rule "
            "checked: every comparative claim reproduces."
        )
    if not any(held.values()):
        return (
            "AFHSM does not beat sliding-mode control on any count the paper claims, under any gain rule "
            "checked: no comparative claim reproduces."
        )
    if len(rules) == 1 or len(set(held.values())) == 1:
        k = len(held[rules[0]])
        return (
            f"AFHSM does not beat sliding-mode control on every count: {k} of the {len(cells)} comparative "
            "claim rows reproduce, the same ones under every gain rule checked."
        )
    return (
        "AFHSM does not beat sliding-mode control on every count: which of the paper's claims reproduce is "
        "decided by how the two controllers' switching gains are chosen, which the paper does not say."
    )


def finding_numbers(rows) -> str | None:
    """The effort and error rows that reproduce under the headline rule and at SM's switching gain,
    one sentence (None without the headline rule)."""
    rows = judged_rows(rows)
    if not any(r["rule"] == HEADLINE for r in rows):
        return None

    def counts(rule):
        mine = [r for r in rows if r["rule"] == rule]
        eff = [r for r in mine if r["claim"] in EFFORT_CLAIMS]
        err = [r for r in mine if r["claim"] not in EFFORT_CLAIMS]
        n = lambda vs: sum(v["status"] == "reproduced" for v in vs)  # noqa: E731
        return n(eff), len(eff), n(err), len(err)

    e, ne, r, nr = counts(HEADLINE)
    text = (
        f"Under the fair gain rule (the headline) {e} of {ne} effort rows "
        f"(AFHSM needs less) and {r} of {nr} error rows (AFHSM tracks closer) reproduce"
    )
    if any(x["rule"] == EQUAL for x in rows):
        e2, ne2, r2, nr2 = counts(EQUAL)
        text += f"; with both controllers at SM's switching gain, {e2} of {ne2} and {r2} of {nr2}"
    return text + "."


def one_change(results) -> dict | None:
    """``{"band": sentence, "variant": text, "variant_short": its first sentence}`` of
    ``<results>/multiverse/one_change.json``, or None without it (a run without the multiverse).  The sentences are the file's own
    (:func:`afhsm.study.multiverse.analysis.band_sentence` and ``variant_sentence``, the variant's
    header too): README, the report and the YAML cannot describe different points."""
    path = Path(results) / "multiverse" / "one_change.json"
    if not path.is_file():
        return None
    with reading(path, "one-change JSON"):  # names the file on a bad or partial summary
        doc = json.loads(path.read_text())
        band, variant = doc["band_sentence"], doc["variant_sentence"]
    # the short form (first sentence: what the variant changes, what holds there) for the
    # first screen and README's five lines; the whole text in the Multiverse section and the YAML
    short = variant.split(". From the most central", 1)[0].rstrip(".") + "."
    return {"band": band, "variant": variant, "variant_short": short}


def _span(values, fmt="{:.2f}") -> str:
    lo, hi = min(values), max(values)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else f"{fmt.format(lo)}–{fmt.format(hi)}"


def baselines_sentence(results) -> str | None:
    """Where AFHSM stands among the baselines at its own effort, one paragraph from
    ``<results>/tables/matched_effort.csv`` (:mod:`afhsm.study.matched_effort`), or None without it.

    Every number is the table's: each baseline's switching gain scaled until its torque rms on one axis
    equals AFHSM's fair run's (the ``tau_rms`` rows), the ratio baseline / AFHSM of the rms error on that
    axis, over both scenarios and the three axes.  A baseline whose gain cannot reach AFHSM's effort is
    said so, with its ratio at its own fair gains instead.  The practical band of the run's verdicts
    (``paper_check.json``'s ``practical_band``) says whether a ratio is a practical tie.
    """
    results = Path(results)
    path = results / "tables" / "matched_effort.csv"
    if not path.is_file():
        return None
    rows = read_keyed_rows(path, ("scenario", "controller", "quantity", "axis"), what="table")
    band = None
    verdicts = results / "paper_check.json"
    if verdicts.is_file():
        with reading(verdicts, "verdicts JSON"):
            band = (json.loads(verdicts.read_text()).get("practical_band") or {}).get("value")

    def ratios(ctl, quantity="tau_rms"):
        return [
            float(r["ratio_rmse"])
            for r in rows
            if r["controller"] == ctl and r["quantity"] == quantity and r["status"] == "matched"
        ]

    def scales(ctl):
        return [
            float(r["scale"])
            for r in rows
            if r["controller"] == ctl and r["quantity"] == "tau_rms" and r["status"] == "matched"
        ]

    names = {
        "sm": "SM",
        "sm_int": "SM with integral action (AFHSM's estimator with its fuzzy basis held constant)",
        "sta": "super-twisting",
        "sm_tanh": "boundary-layer SM",
    }
    parts = []
    for ctl in ("sm_int", "sm", "sta", "sm_tanh"):
        if not any(r["controller"] == ctl for r in rows):
            continue
        got = ratios(ctl)
        n_cases = sum(1 for r in rows if r["controller"] == ctl and r["quantity"] == "tau_rms")
        if got and len(got) == n_cases:
            text = (
                f"{names[ctl]}, at AFHSM's torque rms (gain ×{_span(scales(ctl), '{:.3g}')}), has "
                f"{_span(got, '{:.3g}')}× AFHSM's rms error"
            )
            if band is not None and all(1.0 / (1.0 + band) <= x <= 1.0 + band for x in got):
                text += (
                    f" (inside the declared {band * 100:.0f} % practical band: AFHSM adds nothing measurable over it)"
                )
            parts.append(text)
        elif not got:
            fair = ratios(ctl, "fair") or [
                float(r["ratio_rmse"]) for r in rows if r["controller"] == ctl and r["quantity"] == "fair"
            ]
            parts.append(
                f"{names[ctl]} cannot be brought to AFHSM's torque rms by its gain on any axis"
                + (f" (at its own fair gains: {_span(fair, '{:.3g}')}× AFHSM's rms error)" if fair else "")
            )
        else:
            parts.append(
                f"{names[ctl]} reaches AFHSM's torque rms on {len(got)} of {n_cases} axes, with "
                f"{_span(got, '{:.3g}')}× AFHSM's rms error there"
            )
    if not parts:
        return None
    return "Among the baselines (matched effort, both paths, per axis): " + "; ".join(parts) + "."
