# One self-contained HTML report (figures embedded): results/report.html.
# `snakemake --report report.html` additionally gives Snakemake's own report of
# the figures and tables marked with report() (captions in workflow/report/).


rule report:
    input:
        cfg="results/config.yaml",
        figures=all_figures(),
        sims=expand("results/sim/{scenario}_{controller}.json", scenario=SCENARIOS, controller=CONTROLLERS),
        summary="results/tables/summary.csv",
        summary_html="results/tables/summary.html",
        errata="results/tables/errata.json",
        equal_gain="results/tables/equal_gain.csv",
        robustness=["results/robustness/hold_fractions.csv", "results/robustness/hold_fractions.png",
                    "results/robustness/distributions.png", "results/robustness/gainmap.csv",
                    "results/robustness/gainmap.png", "results/robustness/gainmap_claims.png",
                    "results/robustness/theory.csv",
                    "results/robustness/theory.png", "results/robustness/baselines.csv",
                    "results/robustness/saturation.csv", "results/robustness/saturation.png"],
        estimator=["results/tables/estimator.csv", "results/tables/estimator_runs.csv",
                   "results/robustness/eq55.csv", "results/robustness/eq55_intervals.csv",
                   *expand("results/estimator/{scenario}.png", scenario=SCENARIOS)],
        check="results/paper_check.json",
        notebooks=expand("results/notebooks/{notebook}.html", notebook=NOTEBOOKS),
        assumptions=os.path.join(REPO, "config", "assumptions.yaml"),
        claims=os.path.join(REPO, "paper_check", "claims.yaml"),
    output:
        "results/report.html",
    params:
        code=code_hash("report", "ablation", "tables", "robustness", "estimator", "estimator_report"),
    log:
        "results/logs/report.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "python -m afhsm.report --config {input.cfg} --figures figures --results results "
        "--assumptions {input.assumptions} --repo {REPO:q} --out {output} > {log} 2>&1"
