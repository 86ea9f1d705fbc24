"""The multiverse's command line: design, runs, flip points and analysis of every unstated choice.

::

    afhsm multiverse design  --config C --assumptions A --out design.csv
    afhsm multiverse run     --config C --assumptions A --design design.csv --shard j --shards S --out runs_j.csv
    afhsm multiverse flips   --config C --assumptions A --claims K --part j --parts S [--resolution R] --out flips_j.csv
    afhsm multiverse analyse --config C --assumptions A --claims K --design D --runs R... --flips F... --outdir O --variant V

(``python -m afhsm.study.multiverse_cli ...`` works the same.)  The design and the runs
are :mod:`afhsm.study.multiverse`, the flip points and the analysis
:mod:`afhsm.study.multiverse_analysis`, which imports the former; this module sits above
both (the analysis is imported by the subcommands that use it, so a `run` shard starts
without paper_check).  The influence figure is the rendering's
(``afhsm multiverse-figures``, :mod:`afhsm.render.multiverse_report`).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .._cli import command
from .._io import atomic_write_text
from ..config import load_config
from ..metrics import METRIC_NAMES
from .multiverse import (
    FLIP_HEADER,
    design_rows,
    load_choices,
    make_design,
    read_design,
    run_points,
    shard_indices,
    write_csv,
)

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="afhsm multiverse", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("design", "run", "flips", "analyse"):
        p = sub.add_parser(name)
        p.add_argument("--config", required=True)
        p.add_argument("--assumptions", required=True)
        if name == "design":
            p.add_argument("--out", required=True)
        if name == "run":
            p.add_argument("--design", required=True)
            p.add_argument("--shard", type=int, required=True)
            p.add_argument("--shards", type=int, required=True)
            p.add_argument("--out", required=True)
        if name in ("flips", "analyse"):
            p.add_argument(
                "--resolution",
                default=None,
                help="resolution.csv of the default runs: ties become inconclusive (paper_check)",
            )
        if name == "flips":
            p.add_argument("--claims", required=True)
            p.add_argument("--part", type=int, required=True)
            p.add_argument("--parts", type=int, required=True)
            p.add_argument("--out", required=True)
        if name == "analyse":
            p.add_argument("--flips", nargs="+", required=True)
            p.add_argument("--design", required=True)
            p.add_argument("--runs", nargs="+", required=True)
            p.add_argument("--claims", required=True)
            p.add_argument("--outdir", required=True)
            p.add_argument("--variant", required=True, help="where to write all_claims_hold.yaml")
            p.add_argument(
                "--by-rule", default=None, help="verdicts_by_rule.csv: joint.json gains the answer per gain rule"
            )
            p.add_argument(
                "--fronts-pairs", default=None, help="fronts all_hold_pairs.csv: the answer without a gain rule"
            )
    return ap


def _resolution(path):
    if not path:
        return None
    from paper_check.inputs import read_resolution_csv

    return read_resolution_csv(path)


@command("afhsm multiverse")
def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    cfg = load_config(args.config)
    choices = load_choices(args.assumptions, cfg)
    mv = cfg["multiverse"]
    if args.cmd == "design":
        write_csv(args.out, design_rows(choices, make_design(choices, mv), int(mv["seed"])))
    elif args.cmd == "run":
        design = read_design(args.design, choices)
        idx = shard_indices(len(design), args.shard, args.shards)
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
        from .multiverse_analysis import comparative_doc, flip_points

        if not (0 <= args.part < args.parts):
            raise ValueError(f"--part {args.part} must be in [0, --parts {args.parts})")
        doc, res = comparative_doc(args.claims), _resolution(args.resolution)
        rows = flip_points(cfg, choices, doc, mv, args.part, args.parts, resolution=res)
        write_csv(args.out, rows) if rows else atomic_write_text(args.out, FLIP_HEADER)
    else:
        from .multiverse_analysis import analyse

        analyse(
            cfg,
            choices,
            read_design(args.design, choices),
            args.runs,
            args.claims,
            args.outdir,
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
