"""The command line: ``afhsm reference compare|refresh|refresh-variant``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_json, check_output
from .check import compare
from .record import VARIANT_FILES, refresh, refresh_variant


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm reference compare|refresh|refresh-variant``: a subparser per verb."""
    ap = argparse.ArgumentParser(
        prog="afhsm reference",
        description=(
            "compare: reads this run's results and figures and reference/; writes "
            "results/reference_check.json.  refresh: copies this run's tables and figure hashes "
            "into reference/ (run it after a default `snakemake --cores 2` under the lock)."
        ),
    )
    sub = ap.add_subparsers(dest="action", required=True, metavar="verb")
    compare_p = sub.add_parser("compare", help="this run against reference/ -> reference_check.json")
    refresh_p = sub.add_parser("refresh", help="this run's tables and figure hashes -> reference/")
    variant_p = sub.add_parser("refresh-variant", help="a variant's tables -> reference/variants/<variant>")
    variant_p.add_argument("--variant", required=True, help=f"one of {sorted(VARIANT_FILES)}")
    for p in (compare_p, refresh_p, variant_p):
        p.add_argument("--results", default="results")
        p.add_argument("--reference", default="reference")
    for p in (compare_p, refresh_p):
        p.add_argument("--figures", default="figures")
    output(compare_p, "--out", default="results/reference_check.json", help="output JSON")
    return ap


@command("afhsm reference", verbs=True)
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    if args.action == "compare":  # before the comparison, not after it
        check_output(args.out)
    if args.action == "refresh-variant":
        m = refresh_variant(str(args.variant), Path(args.results), Path(args.reference))
        print(f"refreshed {args.reference}/variants/{args.variant}: config {m['config_hash']}")
        return 0
    if args.action == "refresh":
        m = refresh(Path(args.results), Path(args.figures), Path(args.reference))
        print(f"refreshed {args.reference}: config {m['config_hash']}, {len(m['figures'])} figures")
        return 0
    doc = compare(Path(args.results), Path(args.figures), Path(args.reference))
    atomic_write_json(args.out, doc)
    print(
        f"reference check: {doc['class']}; {len(doc['differences'])} difference(s) beyond rtol={doc['rtol']:g}, "
        f"{len(doc['edge'])} edge run(s) / point(s)"
    )
    return 0
