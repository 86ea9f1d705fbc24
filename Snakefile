# The replication pipeline: every scenario x controller simulation, Figures 3-22,
# summary tables, the errata evidence, the notebooks, paper_check and one HTML report.
#
#   snakemake --cores 2                      # everything, ends in results/report.html
#   snakemake --cores 2 --configfile my.yaml # another configuration (same schema)
#
# Rules are thin: each calls the `afhsm` package (or `paper_check`) from the shell.  The first job
# after the configuration, compile_kernels (workflow/rules/kernels.smk), compiles numba's kernels once
# into the on-disk cache; every job that runs the project's code waits for it, so that two jobs never
# compile the same kernel at once (docs/performance.md, "The warm-up before the fan-out").

import os
import sys
import tempfile

from snakemake.utils import min_version

min_version("9.0")


# Snakemake keeps its state (.snakemake/) and this pipeline its results/ in the working
# directory; a read-only one would end, even under -n, in Snakemake's own traceback
# (PermissionError on .snakemake/iocache), so say it first, in one line.  Tried, as Snakemake
# will, by making a file
try:
    with tempfile.TemporaryFile(dir=os.getcwd(), prefix=".snakemake-probe-"):
        pass
except OSError:
    sys.exit(
        f"Error: the working directory {os.getcwd()} must be writable (Snakemake keeps .snakemake/ and the "
        "pipeline its results/ there); run in a writable copy of the checkout, or give one with --directory"
    )


configfile: os.path.join(workflow.basedir, "config", "config.yaml")


# Snakemake's own report (`snakemake --report report.zip`): its landing page states this run's
# verdicts, so it is written by the snakemake_report job into the working directory
report: os.path.abspath("results/snakemake_report/workflow.rst")


include: "workflow/rules/common.smk"
include: "workflow/rules/kernels.smk"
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
        matched_effort="results/tables/matched_effort.csv",
        check="results/paper_check.json",
        gate="results/paper_check.passed",
        report="results/report.html",
        snakemake_report=snakemake_report_outputs(),
