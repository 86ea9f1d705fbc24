"""Command line: ``python -m paper_check [--summary] [--claims] [--config] [--json] ...``.

Reads the summary table(s), the claims file, the config (thresholds), optionally the
resolution table (ties) and the equal-gain table (attribution); writes the verdicts
JSON.  ``--gate JSON`` re-judges a written JSON without evaluating again.

Exit status: 0 every status is as recorded in the claims file; 1 a status differs
(outcome failed, xpass or changed), or with ``--strict`` a claim is not reproduced;
2 an input is missing or malformed -- also a claims file whose judged content differs from its
fingerprint (``claims.lock.json``; ``--record-claims --reason`` records a deliberate change),
and verdicts made by other code or another config than the checkout's (``made_by``) -- then
the JSON named by ``--json`` is removed, so
no later gate can read a stale result (and so it is after any other error, which exits 1).
Errors are one line on stderr, without a traceback unless ``--debug`` (or
``AFHSM_DEBUG=1``) is given: the wrapper every ``afhsm`` subcommand uses (:mod:`afhsm.plumbing._cli`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from . import made_by
from .by_rule import by_rule_csv, counts_by_rule
from .check import (
    DEFAULT_ASSUMPTIONS,
    DEFAULT_CLAIMS,
    DEFAULT_CONFIG,
    DEFAULT_JSON,
    DEFAULT_SUMMARY,
    INPUT_NAMES,
    document,
    gate,
    record_claims,
    write_json_atomic,
)
from .inputs import InputError
from .render import headline_text, render_text, totals_text
from .verdicts import BAD_OUTCOMES

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    """Argument parser of the CLI."""
    p = argparse.ArgumentParser(
        prog="paper-check", description=("Check the paper's claims against the replication's summary table.")
    )
    p.add_argument("--summary", type=Path, default=DEFAULT_SUMMARY, help=f"summary CSV (default: {DEFAULT_SUMMARY})")
    p.add_argument("--claims", type=Path, default=DEFAULT_CLAIMS, help="claims YAML (default: paper_check/claims.yaml)")
    p.add_argument(
        "--config",
        type=Path,
        default=DEFAULT_CONFIG,
        help=f"replication config, for thresholds such as control.tau_wheel_max (default: {DEFAULT_CONFIG})",
    )
    p.add_argument(
        "--resolution",
        type=Path,
        default=None,
        help="resolution table (results/tables/resolution.csv): with it a comparison "
        "inside the tie rule is INCONCLUSIVE",
    )
    p.add_argument(
        "--equal-gain",
        type=Path,
        default=None,
        help="equal-gain table (results/tables/equal_gain.csv): attributes every "
        "comparative verdict to the switching gain or the estimator",
    )
    p.add_argument(
        "--summary-saturation",
        type=Path,
        default=None,
        help="summary of the saturation runs (results/tables/summary_saturation.csv) "
        "for the entries with data: saturation; without it they are skipped",
    )
    p.add_argument(
        "--gain-rules",
        type=Path,
        default=None,
        help="runs under every gain-design rule (results/tables/gain_rules.csv): each rule is judged "
        "with its own resolution rows; needs --by-rule-csv",
    )
    p.add_argument(
        "--by-rule-csv",
        type=Path,
        default=None,
        help="verdicts per gain rule to write (results/tables/verdicts_by_rule.csv: rule, claim, scenario, status)",
    )
    p.add_argument(
        "--runs",
        type=Path,
        nargs="*",
        default=[],
        help="run files (NPZ, JSON) the summary and figures come from: recorded with their sha256, not judged",
    )
    p.add_argument(
        "--claims-lock",
        type=Path,
        default=None,
        help="fingerprint of the claims' judged content (default: claims.lock.json beside the claims file; "
        "required for paper_check/claims.yaml): a claims file that differs from it is refused, exit 2",
    )
    p.add_argument(
        "--record-claims",
        action="store_true",
        help="do not evaluate: record the claims file's judged content in its lock, with --reason; "
        "a difference from the lock is logged in its 'changes' (shown by the verdicts JSON and the report)",
    )
    p.add_argument("--reason", default=None, help="with --record-claims: why the claims' judged content changed")
    p.add_argument(
        "--made-by",
        default=None,
        metavar="JSON",
        help="the code of the jobs upstream of the verdicts, recorded in field made_by (the pipeline gives it: "
        '{"roots": {package: folder}, "rules": {rule: [module, ...]}}); default: paper-check\'s own code',
    )
    p.add_argument(
        "--config-sources",
        default=None,
        metavar="JSON",
        help='the config files the run merged and its --config values ({"files": [...], "overrides": {...}}; the '
        "pipeline gives it): recorded in made_by, and the gate checks that they still give the config judged",
    )
    p.add_argument(
        "--assumptions",
        type=Path,
        default=DEFAULT_ASSUMPTIONS,
        help="declared assumptions holding the practical-equivalence band (entry verdicts.practical_band; "
        "default: the checkout's config/assumptions.yaml)",
    )
    p.add_argument("--json", type=Path, default=DEFAULT_JSON, help=f"verdicts JSON to write (default: {DEFAULT_JSON})")
    p.add_argument(
        "--strict",
        action="store_true",
        help="also fail when a claim is not reproduced although marked as a known deviation",
    )
    p.add_argument(
        "--no-fail",
        action="store_true",
        help="exit 0 after writing the JSON even if a verdict differs (its exit_code "
        "field keeps the status); input errors still exit 2.  The pipeline uses "
        "this so the report shows the verdicts, then gates on --gate",
    )
    p.add_argument("--debug", action="store_true", help="show the traceback of an error (or AFHSM_DEBUG=1)")
    p.add_argument(
        "--gate",
        type=Path,
        default=None,
        metavar="JSON",
        help="do not evaluate: re-judge the verdicts recorded in this JSON (their "
        "status against their expected status, and the recorded strict flag); "
        "exit 2 when the JSON is malformed or its recorded fields disagree",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the check; print the table; write the JSON; return the exit status.

    Every error is a message and exit 2 (bad input) or 1, through the command lines'
    one wrapper, imported here so that importing paper_check does not load afhsm.
    """
    from afhsm.plumbing._cli import run

    return run("paper-check", _main, argv)


def _main(argv: list[str]) -> int:
    args = _parser().parse_args(argv)
    if args.gate is not None:
        return gate(args.gate)
    if args.record_claims:
        return record_claims(args.claims, args.claims_lock, args.reason)
    try:
        if (args.gain_rules is None) != (args.by_rule_csv is None):
            raise InputError("--gain-rules and --by-rule-csv go together")
        spec = made_by.parse_spec(args.made_by) if args.made_by is not None else None
        sources = made_by.parse_sources(args.config_sources) if args.config_sources is not None else None
        report, by_rule, verdicts = document(
            {k: getattr(args, k) for k in INPUT_NAMES}, args.strict, args.runs, spec, sources, args.assumptions
        )
        unjudged = report["unjudged_rows"]
    except Exception as exc:
        Path(args.json).unlink(missing_ok=True)  # no stale verdicts for a later --gate
        exc.add_note(f"removed {args.json}")
        raise
    if by_rule is not None:
        from afhsm.plumbing._io import atomic_write_text

        atomic_write_text(args.by_rule_csv, by_rule_csv(by_rule))
    write_json_atomic(report, args.json)
    print(render_text(verdicts, report))
    if by_rule is not None:
        print(
            "\nComparative claims per gain rule (never pooled): "
            + "; ".join(
                f"{rule}: " + ", ".join(f"{n} {st.replace('_', ' ')}" for st, n in sorted(c.items()))
                for rule, c in counts_by_rule(by_rule).items()
            )
        )
    for data, rows in unjudged.items():
        print(f"\nNot judged ({data} table): " + ", ".join(f"{r['scenario']}/{r['controller']}" for r in rows))
    if args.resolution is None:
        print("\nNo resolution table given: ties are not detected (every comparison is decided by its sign).")
    changes = (report.get("claims_lock") or {}).get("changes") or []
    if changes:  # only then: the output of the paper's own claims is unchanged
        print(
            f"\nClaims changed deliberately since the paper's record ({report['claims_lock']['path']}): "
            + "; ".join(f"{c['reason']} ({', '.join(c['fields'])})" for c in changes)
        )
    print()
    print(f"Totals: {totals_text(verdicts)}")
    print(f"Headline (never pooled): {headline_text(report)}")
    code = report["exit_code"]
    if code and args.strict and not any(v["outcome"] in BAD_OUTCOMES for v in verdicts):
        why = "--strict: every claim must be reproduced"
    else:
        why = "a status differs from the claims file" if code else "all statuses as recorded (both bands)"
    print(f"Result: {'FAIL' if code else 'OK'} (exit {code}; {why}); JSON: {args.json}")
    return 0 if args.no_fail else code
