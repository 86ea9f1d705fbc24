# The replication pipeline: every scenario x controller simulation, Figures 3-22,
# summary tables, the errata evidence, the notebooks, paper_check and one HTML report.
#
#   snakemake --cores 2                      # everything, ends in results/report.html
#   snakemake --cores 2 --configfile my.yaml # another configuration (same schema)
#
# Rules are thin: each calls the `afhsm` package (or `paper_check`) from the shell.

import os

from snakemake.utils import min_version

min_version("9.0")


configfile: os.path.join(workflow.basedir, "config", "config.yaml")


# Snakemake's own report (`snakemake --report report.zip`): its landing page states this run's
# verdicts, so it is written by the snakemake_report job into the working directory
report: os.path.abspath("results/snakemake_report/workflow.rst")


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/notebooks.smk"
include: "workflow/rules/robustness.smk"
include: "workflow/rules/multiverse.smk"
include: "workflow/rules/estimator.smk"
include: "workflow/rules/paper_check.smk"
include: "workflow/rules/report.smk"


# bookkeeping jobs run on the submitting host, not as cluster jobs
localrules:
    all,
    effective_config,
    paper_check_gate,


rule all:
    default_target: True
    input:
        sims=expand("results/sim/{scenario}_{controller}.npz", scenario=SCENARIOS, controller=CONTROLLERS),
        figures=all_figures(),
        summary="results/tables/summary.csv",
        summary_html="results/tables/summary.html",
        check="results/paper_check.json",
        gate="results/paper_check.passed",
        report="results/report.html",
        snakemake_report=snakemake_report_outputs(),
