# One self-contained HTML report (figures embedded): results/report.html.
# `snakemake --report report.html` additionally gives Snakemake's own report of
# the figures and tables marked with report() (captions in workflow/report/).


rule provenance:
    """The environment of this run: what computed it (the union of the jobs' computing packages, which
    reruns this job), and for the record every installed package, Python, platform, CPU, numba target."""

    # no warm-up input: it calls no compiled function (kernels.smk), and a config change does not rerun it
    output:
        "results/provenance.json",
    log:
        "results/logs/provenance.log",
    threads: 1
    resources:
        mem_mb=200,
        runtime=2,
    params:
        code=code_hash("engine.provenance"),
        env=computing_environment(),
    shell:
        "afhsm report provenance --out {output:q} > {log:q} 2>&1"


rule report:
    input:
        cfg="results/config.yaml",
        figures=all_figures(),
        sims=expand("results/sim/{scenario}_{controller}.json", scenario=SCENARIOS, controller=CONTROLLERS),
        npz=expand("results/sim/{scenario}_{controller}.npz", scenario=SCENARIOS, controller=CONTROLLERS),
        summary="results/tables/summary.csv",
        errata="results/tables/errata.json",
        equal_gain="results/tables/equal_gain.csv",
        robustness=[
            "results/robustness/hold_fractions.csv",
            "results/robustness/hold_fractions.png",
            "results/robustness/distributions.png",
            "results/robustness/gainmap.csv",
            "results/robustness/gainmap.png",
            "results/robustness/gainmap_claims.png",
            "results/robustness/theory.csv",
            "results/robustness/theory.png",
            "results/robustness/baselines.csv",
            "results/robustness/saturation.csv",
            "results/robustness/saturation.png",
        ],
        estimator=[
            "results/tables/estimator.csv",
            "results/tables/estimator_runs.csv",
            "results/robustness/eq55.csv",
            "results/robustness/eq55_intervals.csv",
            *expand("results/estimator/{scenario}.png", scenario=SCENARIOS),
        ],
        check="results/paper_check.json",
        multiverse=MULTIVERSE_OUTPUTS,
        resolution="results/tables/resolution.csv",
        gain_rules=["results/tables/gain_rules.csv", "results/tables/verdicts_by_rule.csv"],
        control_rate="results/tables/control_rate.csv",
        matched_effort="results/tables/matched_effort.csv",
        fronts=["results/fronts/runs.csv", "results/fronts/dominance.csv", "results/fronts/all_hold_pairs.csv"],
        provenance="results/provenance.json",
        reference_check="results/reference_check.json",
        notebooks=expand("results/notebooks/{notebook}.html", notebook=NOTEBOOKS),
        assumptions=repo_path("config", "assumptions.yaml"),
        claims=repo_path("paper_check", "claims.yaml"),
        kernels=kernels_done(),
    output:
        html="results/report.html",
        # Snakemake's report embeds every figure already: it attaches the project report without them
        text=report(
            "results/report_text.html",
            caption="../report/report.rst",
            category="9 Project report",
            labels={"report": "project report (text; figures under Figures)"},
        ),
    log:
        "results/logs/report.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("report.page"),
        env=computed_by("report.page"),
        repo=REPO,
    shell:
        "afhsm report render --config {input.cfg:q} --figures figures --results results "
        "--assumptions {input.assumptions:q} --repo {params.repo:q} --notebooks {input.notebooks:q} "
        "--out {output.html:q} --out-text {output.text:q} > {log:q} 2>&1"


rule compare_reference:
    """Did this rerun reproduce reference/ (a default run under the lock)?  Reports, never fails."""
    input:
        tables=[
            "results/tables/summary.csv",
            "results/tables/equal_gain.csv",
            "results/tables/gain_rules.csv",
            "results/tables/verdicts_by_rule.csv",
            "results/tables/resolution.csv",
            "results/tables/control_rate.csv",
            "results/tables/matched_effort.csv",
            "results/fronts/runs.csv",
            "results/fronts/dominance.csv",
            "results/fronts/all_hold_pairs.csv",
            "results/paper_check.json",
            "results/multiverse/hold_fractions.csv",
            "results/multiverse/hold_fractions_by_rule.csv",
            "results/multiverse/flip_points.csv",
            "results/multiverse/flip_points_by_rule.csv",
            "results/multiverse/sensitivity.csv",
            "results/multiverse/joint.json",
        ],
        figures=[f for f in all_figures() if f.endswith(".png")],
        figure_data=[f.replace(".png", ".data.json") for f in all_figures() if f.endswith(".png")],
        multiverse=["results/multiverse/runs.csv", "results/multiverse/verdicts.csv"],
        cfg="results/config.yaml",
        provenance="results/provenance.json",
        manifest=repo_path("reference", "manifest.json"),
        reference=reference_files(),
        kernels=kernels_done(),
    output:
        "results/reference_check.json",
    log:
        "results/logs/compare_reference.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("study.reference"),
        env=computed_by("study.reference"),
        reference=lambda wildcards, input: os.path.dirname(input.manifest),
    shell:
        "afhsm reference compare --results results --figures figures --reference {params.reference:q} "
        "--out {output:q} > {log:q} 2>&1"


rule snakemake_report:
    """The run-dependent texts of `snakemake --report`: landing page (verdicts), verdict table, figure captions."""
    input:
        cfg="results/config.yaml",
        check="results/paper_check.json",
        reference_check="results/reference_check.json",
        npz=expand("results/sim/{scenario}_{controller}.npz", scenario=SCENARIOS, controller=CONTROLLERS),
        templates=caption_templates(),
        kernels=kernels_done(),
    output:
        snakemake_report_outputs(),
    log:
        "results/logs/snakemake_report.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("report.snakemake"),
        env=computed_by("report.snakemake"),
        out_dir=lambda wildcards, output: os.path.dirname(output[0]),
        templates=lambda wildcards, input: os.path.dirname(input.templates[0]),
    shell:
        "afhsm report snakemake --config {input.cfg:q} --results results --captions {params.templates:q} "
        "--out {params.out_dir:q} > {log:q} 2>&1"
