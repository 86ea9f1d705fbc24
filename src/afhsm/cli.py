"""The one command line of the package: ``afhsm <study> <verb> ...`` (or ``python -m afhsm``).

One scheme (``docs/cli-renames.md`` lists every command it renamed):

* **Commands.**  ``afhsm <study> <verb>``: the study names what is studied (``fronts``,
  ``multiverse``, ``robustness``, ...), the verb what the step does.  The verbs:

  - ``run``: computes from the config (simulates), writes runs or tables;
  - ``analyse``: reads earlier outputs (runs, shards), judges or aggregates them, writes tables;
  - ``figure``: reads earlier outputs, draws figures;
  - ``render``: reads earlier outputs, writes HTML or text;
  - a study's own steps, each named by what it computes (``multiverse design|flips|one-change``,
    ``robustness gainmap|baselines|saturation|theory``, ``reference compare|refresh``, ...).

  One top-level verb: ``afhsm run``, the one simulation (one scenario x controller) that the
  paper's figures and tables are made of, and the command a reader types first.
* **Outputs.**  A command's one output, a file or a folder, is ``--out``.  A command writing
  several outputs names each ``--out-<what>`` (its main one may be ``--out``).  No other flag
  names an output.  (``afhsm docs update`` rewrites the files it is given in place.)
* **Config.**  ``--config`` is optional wherever a command reads the config: absent, the
  default config (``$AFHSM_CONFIG``, else ``config/config.yaml``), through
  :func:`afhsm.config.resolve_config`.

Every command is the ``main`` of one module (``afhsm run`` is :func:`afhsm.engine.run.main`,
``afhsm paper figure`` is :func:`afhsm.study.paper.figures.main`, ...), imported only when called, so
that a Snakemake rule's code hash follows the module it runs; a module serving several verbs of
a study (``afhsm.study.multiverse.cli``) gets the verb as its first argument.  Each module's
``cli_parser()`` builds its parser (``afhsm <study> <verb> --help`` says what the command reads
and writes).  Outputs are written atomically (temporary file, then rename), so a failed or
interrupted step never leaves a partial file behind.

Every error is one line on stderr naming the command, the argument and its value, with exit
status 2 for bad input and 1 for a failed computation (:mod:`afhsm.plumbing._cli`, the wrapper every
command and ``paper-check`` share); ``afhsm --debug <study> <verb>`` or ``AFHSM_DEBUG=1`` shows
the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .plumbing._cli import DEBUG_ENV, command

__all__ = ["RENAMED", "STUDIES", "VERBS", "leaves", "main", "module_of", "parser_of"]

#: the top-level verbs, ``afhsm <verb>``: verb -> (module of afhsm whose ``main(argv)`` it runs,
#: what it reads and writes)
VERBS = {
    "run": ("engine.run", "config -> one scenario x controller: time series (NPZ) and metrics (JSON)"),
}

#: study -> verb -> (module of afhsm whose ``main(argv)`` it runs, what it reads and writes):
#: the studies in afhsm.study (each package its runs, analysis, figures), the report and texts in afhsm.report
STUDIES = {
    "paper": {
        "figure": ("study.paper.figures", "NPZ runs of a scenario -> Figures 3-22 and the wheel-torque figure"),
        "diagram": ("study.paper.diagrams", "config -> Figures 1 and 2"),
    },
    "summary": {
        "analyse": ("study.summary.table", "run JSON files -> summary table (CSV)"),
        "render": ("study.summary.html", "summary table -> its HTML rendering"),
    },
    "kernels": {
        "compile": ("engine.warmup", "config -> every numba kernel compiled once into the cache (a record, JSON)")
    },
    "errata": {"run": ("study.errata", "config -> evidence of each erratum (JSON)")},
    "ablation": {"run": ("study.ablation", "config -> equal-gain table")},
    "gain-rules": {"run": ("study.gain_rules", "config -> SM and AFHSM under every gain-design rule")},
    "resolution": {"run": ("study.resolution", "config + gain rules -> numerical resolution of every metric")},
    "control-rate": {
        "run": ("study.control_rate.runs", "config -> errors and effort against the control rate (table)"),
        "figure": ("study.control_rate.figures", "control-rate table -> its figure"),
    },
    "matched-effort": {
        "run": (
            "study.matched_effort",
            "config -> every baseline at AFHSM's effort per axis (torque rms, energy): matched-effort table",
        ),
    },
    "fronts": {
        "run": ("study.fronts.runs", "config + scenario -> every run of the error-versus-effort fronts"),
        "analyse": ("study.fronts.analysis", "fronts runs -> dominance per claim pair, all-claims-hold pairs"),
        "figure": ("study.fronts.figures", "fronts runs -> one figure per scenario, or the verdict matrix"),
    },
    "robustness": {
        "run": ("study.robustness.runs", "config -> one Monte Carlo shard"),
        "analyse": ("study.robustness.runs", "Monte Carlo shards + claims -> hold fractions"),
        "gainmap": ("study.robustness.runs", "config + claims -> the gain map"),
        "baselines": ("study.robustness.runs", "config -> the baselines' metrics"),
        "saturation": ("study.robustness.runs", "config -> the saturation study"),
        "theory": ("study.robustness.runs", "config + runs -> the theory checks"),
        "figure": ("study.robustness.figures", "robustness tables + runs -> the robustness figures"),
    },
    "estimator": {
        "run": ("study.estimator.runs", "config -> estimator diagnostics, Eq 55 tables and figure data"),
        "figure": ("study.estimator.figures", "estimator figure data of a scenario -> its figure"),
    },
    "multiverse": {
        "design": ("study.multiverse.cli", "config + assumptions -> the design (and the shards' plan)"),
        "run": ("study.multiverse.cli", "design -> one shard's runs"),
        "flips": ("study.multiverse.cli", "config + claims -> one part of the flip points"),
        "analyse": ("study.multiverse.cli", "runs + flips -> verdicts, sensitivity, joint answer"),
        "one-change": ("study.multiverse.cli", "joint answer -> the one change's band, the minimal variant"),
        "figure": ("study.multiverse.figures", "multiverse sensitivity -> the influence figure"),
        "specification-curve": ("study.multiverse.specification_curve", "multiverse verdicts -> specification curves"),
    },
    "reference": {
        "compare": ("study.reference", "results + reference/ -> did this rerun reproduce the reference?"),
        "refresh": ("study.reference", "results -> reference/ (after a default run under the lock)"),
        "refresh-variant": ("study.reference", "a variant's results -> reference/variants/<variant>"),
    },
    "report": {
        "render": ("report.page", "all results -> the HTML report"),
        "snakemake": ("report.snakemake", "verdicts + runs -> the texts of Snakemake's report"),
        "provenance": ("engine.provenance", "environment -> provenance JSON"),
    },
    "docs": {
        "update": (
            "report.readme_tables",
            "results (or reference/) -> the result tables of README.md and docs/*.md (in place; --check)",
        ),
    },
}

#: the commands of the former flat scheme -> their name now (docs/cli-renames.md, with the flags)
RENAMED = {
    "diagrams": "paper diagram",
    "figures": "paper figure",
    "tables": "summary analyse",
    "summary-table": "summary render",
    "errata": "errata run",
    "ablation": "ablation run",
    "gain-rules": "gain-rules run",
    "resolution": "resolution run",
    "control-rate": "control-rate run",
    "control-rate-figure": "control-rate figure",
    "matched-effort": "matched-effort run",
    "fronts": "fronts run",
    "fronts-analyse": "fronts analyse",
    "fronts-figure": "fronts figure",
    "specification-curve": "multiverse specification-curve",
    "readme-tables": "docs update",
    "robustness shard": "robustness run",
    "robustness aggregate": "robustness analyse",
    "robustness-figures": "robustness figure",
    "estimator-figure": "estimator figure",
    "multiverse-figures": "multiverse figure",
    "provenance": "report provenance",
    "report": "report render",
    "snakemake-report": "report snakemake",
}


def module_of(path: tuple[str, ...]) -> str:
    """The module (under afhsm) whose ``main`` runs the command ``path`` (``("fronts", "run")``)."""
    return VERBS[path[0]][0] if len(path) == 1 else STUDIES[path[0]][path[1]][0]


def _shares_module(study: str, verb: str) -> bool:
    """Whether the module of ``study verb`` serves other verbs of the study too (it gets the verb)."""
    mod = STUDIES[study][verb][0]
    return sum(m == mod for m, _ in STUDIES[study].values()) > 1


def leaves() -> list[tuple[str, ...]]:
    """Every command: ``("run",)``, ``("fronts", "run")``, ..., in the order of ``--help``."""
    return [(v,) for v in VERBS] + [(s, v) for s, verbs in STUDIES.items() for v in verbs]


def parser_of(path: tuple[str, ...]) -> argparse.ArgumentParser:
    """The argument parser of the command ``path`` (imports its module)."""
    ap = importlib.import_module(f"afhsm.{module_of(path)}").cli_parser()
    if len(path) == 2 and _shares_module(*path):
        sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
        return sub.choices[path[1]]
    return ap


def _listing(rows: dict[str, str]) -> str:
    return "\n".join(f"  {k:<31} {v}" for k, v in rows.items())


def _help_epilog() -> str:
    rows = {v: d for v, (_, d) in VERBS.items()}
    rows |= {f"{s} {v}": d for s, verbs in STUDIES.items() for v, (_, d) in verbs.items()}
    return "commands (each has --help; afhsm <study> --help lists a study's verbs):\n" + _listing(rows)


def _renamed_hint(old: str) -> str:
    """Where the former command ``old`` (``"fronts-analyse"``, ``"robustness shard"``) went, if it did."""
    new = RENAMED.get(old)
    return f"; renamed: afhsm {new} (docs/cli-renames.md)" if new else ""


def _study_main(study: str, argv: list[str]) -> int:
    verbs = STUDIES[study]
    if argv and argv[0] in verbs:
        verb = argv[0]
        module = importlib.import_module(f"afhsm.{verbs[verb][0]}")
        return module.main(argv if _shares_module(study, verb) else argv[1:])
    ap = argparse.ArgumentParser(
        prog=f"afhsm {study}",
        description=f"The {study} study's steps: afhsm {study} <verb> ...",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="verbs (each has --help):\n" + _listing({v: d for v, (_, d) in verbs.items()}),
    )
    ap.add_argument("verb", help=f"one of: {', '.join(verbs)}")
    if argv[:1] in (["-h"], ["--help"]):
        ap.parse_args(argv[:1])  # prints the verbs and exits
    if not argv or argv[0].startswith("-"):
        ap.error(f"give a verb first: {', '.join(verbs)} (afhsm {study} --help){_renamed_hint(study)}")
    ap.error(f"unknown verb {argv[0]!r}: one of {', '.join(verbs)}{_renamed_hint(f'{study} {argv[0]}')}")


@command("afhsm")
def main(argv=None) -> int:
    """Dispatch ``afhsm <verb> ...`` or ``afhsm <study> <verb> ...`` to its module's ``main``;
    ``--help`` lists every command."""
    argv = list(argv or [])
    if argv and argv[0] in VERBS:
        return importlib.import_module(f"afhsm.{VERBS[argv[0]][0]}").main(argv[1:])
    if argv and argv[0] in STUDIES:
        return command(f"afhsm {argv[0]}")(lambda rest: _study_main(argv[0], rest))(argv[1:])
    ap = argparse.ArgumentParser(
        prog="afhsm",
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=_help_epilog(),
    )
    ap.add_argument("--debug", action="store_true", help=f"show the traceback of an error (or {DEBUG_ENV}=1)")
    ap.add_argument("study", help="a study (or the verb run), listed below")
    name = ap.parse_args(argv[:1]).study  # exits on --help or no study
    ap.error(f"unknown command {name!r} (afhsm --help lists them){_renamed_hint(name)}")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
