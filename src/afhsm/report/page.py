"""The reviewer's report: one self-contained HTML file (figures embedded).

    afhsm report render --config results/config.yaml --figures figures --results results \
        --assumptions config/assumptions.yaml --repo . --out results/report.html

Sections: verdicts of paper_check, summary table, Figures 3-22 (each with the
paper's caption and what the paper says of it), switching gains, assumptions,
errata with their numeric evidence, the executed notebooks, provenance.

This module reads the results and hands each section's data to the templates of
:mod:`afhsm.render.html` (``report.html.j2`` and the section templates it includes),
which write every tag; it builds no markup itself.

The page is assembled here (:func:`report_context`, :func:`render_report`, the command); each
section's data is built by a module of this package: :mod:`.headline` (the first screen),
:mod:`.verdicts`, :mod:`.reference`, :mod:`.figure_section`, :mod:`.studies` (the settling of the paper's runs),
:mod:`.appendix`; each study's section by its study (``afhsm.study.<study>.figures``, the robustness
study's in :mod:`afhsm.study.robustness.cells`), reading the declared results through :mod:`afhsm.render.inputs`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from paper_check.check import recompute

from ..config import resolve_config
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output
from ..render.html import render
from ..render.inputs import declared_runs
from ..study.control_rate.figures import control_rate_section
from ..study.estimator.figures import estimator_section
from ..study.fronts.figures import fronts_section
from ..study.paper.catalog import scenario_order
from ..study.robustness.cells import robustness_section
from .appendix import assumptions_section, errata_section, notebooks_section, provenance_section

# the report's public names before it became a package, importable from here as then
from .figure_section import FIG12_CAPTIONS, figures_section
from .headline import EFFORT_FINDING, RULE_LABELS, claims_changes_text, finding_section, overview
from .reference import REFERENCE_OPEN_ROWS, REFERENCE_ROWS, reference_section
from .studies import settling_section
from .verdicts import METRIC_UNITS, by_rule_section, resolution_section, verdicts_section

__all__ = [
    "build_report",
    "render_report",
    "report_context",
    "overview",
    "claims_changes_text",
    "NAV",
    "METRIC_UNITS",
    "EFFORT_FINDING",
    "RULE_LABELS",
    "FIG12_CAPTIONS",
    "REFERENCE_ROWS",
    "REFERENCE_OPEN_ROWS",
]


#: the sticky contents bar: (anchor, title)
NAV = (
    ("top", "Top"),
    ("verdicts", "Verdicts"),
    ("by-rule", "Gain rules"),
    ("fronts", "Fronts"),
    ("summary", "Summary"),
    ("equal-gain", "Equal gain"),
    ("figures", "Figures 1-22"),
    ("robustness", "Robustness"),
    ("multiverse", "Multiverse"),
    ("estimator", "Estimator"),
    ("assumptions", "Assumptions"),
    ("errata", "Errata"),
    ("notebooks", "Notebooks"),
    ("provenance", "Provenance"),
)


def _multiverse(results: Path) -> dict:
    """Section of the multiverse, from afhsm.study.multiverse.figures."""
    from ..study.multiverse.figures import multiverse_section

    return multiverse_section(results / "multiverse")


def report_context(cfg: dict, figdir, results, assumptions, repo, notebooks=(), out_dir=None) -> dict:
    """The data of every section of the report, from the declared results (``notebooks``: the
    executed notebook pages): what ``report.html.j2`` renders.  ``out_dir``: the page's folder,
    which its links to the full-size figures are relative to (default ``results``)."""
    from ..study.summary.html import equal_gain_table, maxima_table, read_summary

    figdir, results, repo = Path(figdir), Path(results), Path(repo)
    # printed from a recomputation, never from the stored fields (paper_check.check.recompute)
    check = recompute(results / "paper_check.json")
    errata = json.loads((results / "tables" / "errata.json").read_text())
    runs = {}
    for p in declared_runs(cfg, results, "json"):
        d = json.loads(p.read_text())
        runs[(d["scenario"], d["controller"])] = d
    return {
        "cfg": cfg,
        "nav": NAV,
        "out_dir": Path(out_dir) if out_dir is not None else results,
        "finding": finding_section(check, results),
        "overview": overview(check, scenario_order(cfg["scenarios"])),
        "reference": reference_section(results),
        "verdicts": verdicts_section(check, results),
        "by_rule": by_rule_section(check),
        "resolution": resolution_section(results / "tables" / "resolution.csv", check),
        "fronts": fronts_section(results, figdir, cfg["scenarios"]),
        "control_rate": control_rate_section(results, figdir),
        "settling": settling_section(cfg, results),
        # the summary table from the CSV paper_check verified (recompute)
        "summary": read_summary(results / "tables" / "summary.csv"),
        "maxima": maxima_table(results / "tables" / "summary.csv", float(cfg["metrics"]["settle_s"])),
        "equal_gain": equal_gain_table(results / "tables" / "equal_gain.csv"),
        "figures": figures_section(cfg, figdir, runs, results / "sim", check["verdicts"]),
        "robustness": robustness_section(cfg, results),
        "mv": _multiverse(results),
        "est": estimator_section(cfg, results),
        "assumptions": assumptions_section(cfg, Path(assumptions)),
        "errata": errata_section(errata),
        "notebooks": notebooks_section(notebooks),
        "provenance": provenance_section(cfg, repo, results),
    }


def render_report(context: dict, images: bool = True) -> str:
    """The report page of :func:`report_context`; ``images=False``: every embedded figure
    replaced by its name and the notebooks by a pointer, what Snakemake's report attaches
    (it embeds the figures already: each figure once)."""
    return render("report.html.j2", **context, images=images)


def build_report(cfg: dict, figdir, results, assumptions, repo, notebooks=(), images: bool = True) -> str:
    """The HTML report from the declared results (``notebooks``: the executed notebook pages)."""
    return render_report(report_context(cfg, figdir, results, assumptions, repo, notebooks), images=images)


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm report render``."""
    ap = argparse.ArgumentParser(
        prog="afhsm report render",
        description="Reads every result of the pipeline (figures, tables, verdicts, notebooks, provenance); writes the self-contained HTML report.",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    ap.add_argument("--figures", default="figures")
    ap.add_argument("--results", default="results")
    ap.add_argument("--assumptions", required=True)
    ap.add_argument("--repo", default=".")
    ap.add_argument("--notebooks", nargs="*", default=[], help="executed notebook pages (HTML) to embed")
    output(ap, "--out", required=True, help="the HTML report (results/report.html)")
    output(ap, "--out-text", help="also the report without its images (what Snakemake's report attaches)")
    return ap


@command("afhsm report render")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    for out in (args.out, args.out_text):  # before the report is built, not after it
        if out:
            check_output(out)
    context = report_context(
        resolve_config(args.config),
        args.figures,
        args.results,
        args.assumptions,
        args.repo,
        args.notebooks,
        out_dir=Path(args.out).parent,
    )
    out = atomic_write_text(args.out, render_report(context))
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")
    if args.out_text:
        lean = atomic_write_text(args.out_text, render_report(context, images=False))
        print(f"wrote {lean} ({lean.stat().st_size / 1e6:.2f} MB)")
    return 0
