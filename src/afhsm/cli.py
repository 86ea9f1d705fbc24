"""The one command line of the package: ``afhsm <subcommand> ...`` (or ``python -m afhsm``).

Every step the pipeline runs is a subcommand, the ``main`` of one module
(``afhsm run`` is :func:`afhsm.engine.run.main`, ``afhsm figures`` is
:func:`afhsm.render.figures.main`, ...), imported only when called, so that a Snakemake
rule's code hash follows the module it runs.  ``afhsm <subcommand> --help`` says
what each one reads and writes.  Outputs are written atomically (temporary file,
then rename), so a failed or interrupted step never leaves a partial file behind.

Every error is one line on stderr naming the subcommand, the argument and its value,
with exit status 2 for bad input and 1 for a failed computation (:mod:`afhsm.plumbing._cli`,
the wrapper every subcommand and ``paper-check`` share); ``afhsm --debug <subcommand>``
or ``AFHSM_DEBUG=1`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .plumbing._cli import DEBUG_ENV, command

__all__ = ["SUBCOMMANDS", "main"]

#: subcommand -> (module of afhsm whose ``main(argv)`` it runs, what it reads and writes):
#: the simulation core at the top, the studies in afhsm.study, the rendering in afhsm.render
SUBCOMMANDS = {
    "run": ("engine.run", "config -> one scenario x controller: time series (NPZ) and metrics (JSON)"),
    "diagrams": ("render.diagrams", "config -> Figures 1 and 2"),
    "figures": ("render.figures", "NPZ runs of a scenario -> Figures 3-22 and the wheel-torque figure"),
    "tables": ("study.tables", "run JSON files -> summary table"),
    "summary-table": ("render.tables", "summary table -> its HTML rendering"),
    "errata": ("study.errata", "config -> evidence of each erratum (JSON)"),
    "ablation": ("study.ablation", "config -> equal-gain table"),
    "gain-rules": ("study.gain_rules", "config -> SM and AFHSM under every gain-design rule"),
    "resolution": ("study.resolution", "config + gain rules -> numerical resolution of every metric"),
    "control-rate": ("study.control_rate", "config -> errors and effort against the control rate (table)"),
    "control-rate-figure": ("render.control_rate", "control-rate table -> its figure"),
    "matched-effort": (
        "study.matched_effort",
        "config -> every baseline at AFHSM's effort per axis (torque rms, energy): matched-effort table",
    ),
    "fronts": ("study.fronts", "config + scenario -> every run of the error-versus-effort fronts"),
    "fronts-analyse": ("study.fronts_analysis", "fronts runs -> dominance per claim pair, all-claims-hold pairs"),
    "fronts-figure": ("render.fronts", "fronts runs -> one figure per scenario"),
    "specification-curve": ("render.specification_curve", "multiverse verdicts -> specification curves"),
    "readme-tables": (
        "render.readme_tables",
        "results (or reference/) -> the result tables of README.md and docs/*.md",
    ),
    "robustness": ("study.robustness", "config -> Monte Carlo, gain map, theory, baselines, saturation"),
    "robustness-figures": ("render.robustness_figures", "robustness tables + runs -> the robustness figures"),
    "estimator": ("study.estimator", "config -> estimator diagnostics, Eq 55 tables and figure data"),
    "estimator-figure": ("render.estimator_report", "estimator figure data of a scenario -> its figure"),
    "multiverse": ("study.multiverse_cli", "config -> multiverse design, runs and analysis"),
    "multiverse-figures": ("render.multiverse_report", "multiverse sensitivity -> the influence figure"),
    "provenance": ("engine.provenance", "environment -> provenance JSON"),
    "reference": ("study.reference", "results + reference/ -> did this rerun reproduce the reference?"),
    "report": ("render.report", "all results -> the HTML report"),
    "snakemake-report": ("render.snakemake_report", "verdicts + runs -> the texts of Snakemake's report"),
}


@command("afhsm")
def main(argv=None) -> int:
    """Dispatch ``argv[0]`` to its module's ``main(argv[1:])``; ``--help`` lists them."""
    if argv and argv[0] in SUBCOMMANDS:
        module = importlib.import_module(f"afhsm.{SUBCOMMANDS[argv[0]][0]}")
        return module.main(argv[1:])
    ap = argparse.ArgumentParser(
        prog="afhsm",
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="subcommands (each has --help):\n" + "\n".join(f"  {k:<17} {v[1]}" for k, v in SUBCOMMANDS.items()),
    )
    ap.add_argument("--debug", action="store_true", help=f"show the traceback of an error (or {DEBUG_ENV}=1)")
    ap.add_argument("subcommand", help="the step to run (listed below)")
    name = ap.parse_args(argv[:1]).subcommand  # exits on --help or no subcommand
    ap.error(f"unknown subcommand {name!r} (afhsm --help lists them)")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
