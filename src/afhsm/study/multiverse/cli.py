"""The multiverse's command line: design, runs, flip points and analysis of every unstated choice.

::

    afhsm multiverse design  --config C --assumptions A --out design.csv [--shards S --out-plan plan.json]
    afhsm multiverse run     --config C --assumptions A --design design.csv --shard j --shards S [--plan plan.json] --out runs_j.csv
    afhsm multiverse flips   --config C --assumptions A --claims K --part j --parts S [--resolution R] --out flips_j.csv
    afhsm multiverse analyse --config C --assumptions A --claims K --design D --runs R... --flips F... --out O --out-variant V
    afhsm multiverse one-change --config C --assumptions A --claims K --design D --joint J [--resolution R]
                                [--choices N... --grid G --bisections B] --out O --out-variant V

(``python -m afhsm.study.multiverse.cli <verb> ...`` works the same; ``--config`` is optional, the
default config when absent.)  ``--out-plan`` / ``--plan``: the design step
weighs every point by its plant steps once (:func:`~afhsm.study.multiverse.runs.point_steps`) and
writes contiguous blocks of equal weight for ``S`` shards; each ``run`` reads its block from
it.  Without a plan the blocks have equal counts.  The blocks decide only which process runs
a point: each run checks that the plan's blocks partition the design, and the analysis that
the shards' runs hold every (point, gain rule, scenario, controller) exactly once (a run
twice, in one shard or two, or missing is refused, naming the key, the files and lines:
:func:`afhsm.plumbing.tables_io.read_keyed_rows`).  The design and the runs
are :mod:`afhsm.study.multiverse.runs`, the flip points and the analysis
:mod:`afhsm.study.multiverse.analysis`, which imports the former; this module sits above
both (the analysis is imported by the verbs that use it, so a `run` shard starts
without paper_check).  The influence figure is the rendering's
(``afhsm multiverse figure``, :mod:`afhsm.study.multiverse.figures`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from itertools import pairwise
from pathlib import Path

from ...config import resolve_config
from ...physics.metrics import METRIC_NAMES
from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_text, check_output, reading
from ...plumbing.tables_io import read_text
from .runs import (
    FLIP_HEADER,
    balanced_bounds,
    design_rows,
    load_choices,
    make_design,
    point_steps,
    read_design,
    run_points,
    shard_indices,
    write_csv,
)

__all__ = ["main"]


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm multiverse <verb>``: a subparser per verb."""
    ap = argparse.ArgumentParser(prog="afhsm multiverse", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="verb")
    verbs = {
        "design": "the design (and the shards' plan)",
        "run": "one shard's runs",
        "flips": "one part of the flip points",
        "analyse": "verdicts, sensitivity, the joint answer",
        "one-change": "the one change's band, the minimal variant",
    }
    for name, what in verbs.items():
        p = sub.add_parser(name, help=what)
        p.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
        p.add_argument("--assumptions", required=True)
        if name == "design":
            output(p, "--out", required=True, help="design.csv")
            p.add_argument("--shards", type=int, default=None, help="with --out-plan: the number of run shards")
            output(
                p,
                "--out-plan",
                dest="plan",
                default=None,
                help="write the shards' blocks of equal plant steps here (JSON)",
            )
        if name == "run":
            p.add_argument("--design", required=True)
            p.add_argument("--shard", type=int, required=True)
            p.add_argument("--shards", type=int, required=True)
            p.add_argument("--plan", default=None, help="plan.json of the design step: the shard's block")
            output(p, "--out", required=True, help="runs_<shard>.csv")
        if name in ("flips", "analyse", "one-change"):
            p.add_argument(
                "--resolution",
                default=None,
                help="resolution.csv of the default runs: ties become inconclusive (paper_check)",
            )
        if name == "flips":
            p.add_argument("--claims", required=True)
            p.add_argument("--part", type=int, required=True)
            p.add_argument("--parts", type=int, required=True)
            output(p, "--out", required=True, help="flips_<part>.csv")
        if name == "analyse":
            p.add_argument("--flips", nargs="+", required=True)
            p.add_argument("--design", required=True)
            p.add_argument("--runs", nargs="+", required=True)
            p.add_argument("--claims", required=True)
            output(p, "--out", required=True, help="output folder (verdicts, sensitivity, joint.json, ...)")
            output(p, "--out-variant", dest="variant", required=True, help="where to write all_claims_hold.yaml")
            p.add_argument(
                "--by-rule", default=None, help="verdicts_by_rule.csv: joint.json gains the answer per gain rule"
            )
            p.add_argument(
                "--fronts-pairs", default=None, help="fronts all_hold_pairs.csv: the answer without a gain rule"
            )
        if name == "one-change":
            p.add_argument("--claims", required=True)
            p.add_argument("--design", required=True)
            p.add_argument("--joint", required=True, help="joint.json of analyse: its central all-hold point")
            p.add_argument(
                "--choices", nargs="+", default=["control.adaptation_rate"], help="choices whose band is searched"
            )
            p.add_argument("--grid", type=int, default=None, help="band grid per range (default multiverse.flip_grid)")
            p.add_argument("--bisections", type=int, default=None, help="default multiverse.band_bisections")
            output(
                p, "--out", required=True, help="output folder: one_change.csv, one_change_steps.csv, one_change.json"
            )
            output(
                p,
                "--out-variant",
                dest="variant",
                required=True,
                help="where to write the minimal all_claims_hold.yaml",
            )
    return ap


def _one_change(args, cfg, choices) -> None:
    """The band of each --choices value and the minimal all-claims variant."""
    from .analysis import (
        band_sentence,
        claim_pairs,
        comparative_doc,
        one_change,
        one_change_summary,
        variant_sentence,
        write_minimal_variant,
    )

    mv = cfg["multiverse"]
    doc = comparative_doc(args.claims)
    pairs = claim_pairs(doc)
    design = read_design(args.design, choices)
    with reading(args.joint, "multiverse joint JSON"):
        joint = json.loads(read_text(args.joint, "--joint", what="multiverse joint JSON", empty=False))
        central = joint.get("central")
        if central is not None and not (0 <= int(central["design_point"]) < len(design)):
            raise ValueError(
                f"central design_point {central['design_point']} outside the design's {len(design)} points"
            )
    start_u = None if central is None else design[int(central["design_point"])]
    grid = int(args.grid if args.grid is not None else mv["flip_grid"])
    bis = int(args.bisections if args.bisections is not None else mv.get("band_bisections", mv["flip_bisections"]))
    result = one_change(cfg, choices, doc, start_u, _resolution(args.resolution), args.choices, grid, bis)
    start = None if central is None else {"design_point": int(central["design_point"]), "distance": central["distance"]}
    summary = one_change_summary(cfg, choices, result, pairs, start, grid, bis)
    summary["band_sentence"] = band_sentence(summary)
    summary["variant_sentence"] = variant_sentence(summary)
    out = Path(args.out)
    write_csv(out / "one_change.csv", result["band_rows"])
    write_csv(out / "one_change_evaluations.csv", result["evaluations"])
    steps = result["minimal"]["steps"] if result["minimal"] is not None else []
    if steps:
        write_csv(out / "one_change_steps.csv", steps)
    else:  # no all-hold point, or nothing to revert: the header alone
        atomic_write_text(out / "one_change_steps.csv", "pass,key,all_hold,reverted,inert\n")
    if result["minimal"] is not None:
        header = [
            "A FINDING, NOT THE DEFAULT. Generated by afhsm multiverse one-change from results/multiverse/one_change.json",
            "(the README and the report state the same sentence from that file):",
            *_wrap(summary["variant_sentence"]),
            "Use: snakemake --cores 2 --configfile config/variants/all_claims_hold.yaml",
            "",
        ]
        write_minimal_variant(args.variant, cfg, choices, result, pairs, header)
    else:
        atomic_write_text(args.variant, f"# {summary['variant_sentence']}\n{{}}\n")
    atomic_write_text(out / "one_change.json", json.dumps(summary, indent=2, default=str) + "\n")


def _wrap(text: str, width: int = 100) -> list[str]:
    import textwrap

    return textwrap.wrap(text, width)


def _plan_bounds(args, n: int):
    """The shard blocks of ``--plan``, checked against ``--shards`` and the design's ``n`` points."""
    if args.plan is None:
        return None
    with reading(args.plan, "shard plan JSON"):
        plan = json.loads(read_text(args.plan, "--plan", what="shard plan JSON", empty=False))
        shards, points, bounds = plan["shards"], plan["points"], plan["bounds"]
    if shards != args.shards or points != n:
        raise ValueError(
            f"--plan {args.plan}: made for {shards!r} shards of {points!r} points, "
            f"this run has --shards {args.shards} and a design of {n} points"
        )
    with reading(args.plan, "shard plan JSON"):
        shard_indices(n, args.shard, shards, bounds=bounds)  # the blocks are a partition of the design
    return bounds


def _resolution(path):
    if not path:
        return None
    from paper_check.inputs import read_resolution_csv

    return read_resolution_csv(path)


@command("afhsm multiverse", verbs=True)
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    if args.cmd in ("analyse", "one-change"):  # every output before the runs, not after them
        check_output(args.out, folder=True)
        check_output(args.variant)
    else:
        for out in (args.out, args.plan if args.cmd == "design" else None):
            if out:
                check_output(out)
    cfg = resolve_config(args.config)
    choices = load_choices(args.assumptions, cfg)
    mv = cfg["multiverse"]
    if args.cmd == "design":
        if (args.shards is None) != (args.plan is None):
            raise ValueError("--shards and --out-plan go together")
        design = make_design(choices, mv)
        if args.plan is not None:  # before design.csv: a failed plan leaves neither file
            steps = point_steps(cfg, choices, design)
            bounds = balanced_bounds(steps, args.shards)
            plan = {
                "shards": args.shards,
                "points": len(design),
                "bounds": bounds,
                "plant_steps": [float(steps[a:b].sum()) for a, b in pairwise(bounds)],
            }
            atomic_write_text(args.plan, json.dumps(plan, indent=1) + "\n")
        write_csv(args.out, design_rows(choices, design, int(mv["seed"])))
    elif args.cmd == "run":
        design = read_design(args.design, choices)
        idx = shard_indices(len(design), args.shard, args.shards, bounds=_plan_bounds(args, len(design)))
        rows = run_points(
            cfg, choices, design, idx, int(mv["seed"]), rules=mv["gain_rules"], noise_seeds=mv["noise_seeds"]
        )
        if not rows:  # an empty shard still writes its header
            Path(args.out).parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(
                args.out, "point,gain_rule,scenario,controller,status,t_stop," + ",".join(METRIC_NAMES) + "\n"
            )
        else:
            write_csv(args.out, rows)
    elif args.cmd == "flips":
        from .analysis import comparative_doc, flip_points

        if not (0 <= args.part < args.parts):
            raise ValueError(f"--part {args.part} must be in [0, --parts {args.parts})")
        doc, res = comparative_doc(args.claims), _resolution(args.resolution)
        rows = flip_points(cfg, choices, doc, mv, args.part, args.parts, resolution=res)
        write_csv(args.out, rows) if rows else atomic_write_text(args.out, FLIP_HEADER)
    elif args.cmd == "one-change":
        _one_change(args, cfg, choices)
    else:
        from .analysis import analyse

        analyse(
            cfg,
            choices,
            read_design(args.design, choices),
            args.runs,
            args.claims,
            args.out,
            args.variant,
            flip_paths=args.flips,
            resolution=_resolution(args.resolution),
            by_rule=args.by_rule,
            fronts_pairs=args.fronts_pairs,
        )
    return 0


if __name__ == "__main__":
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    sys.exit(main())
