# Estimator diagnostics and Eq (55) on what the controller faces (an addition to the
# paper, afhsm.study.estimator.runs): full-rate (1 kHz) re-runs of the default SM and AFHSM runs
# and of AFHSM with input-scaled memberships; tables, then one figure per scenario.


rule estimator:
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        table="results/tables/estimator.csv",
        runs="results/tables/estimator_runs.csv",
        rules="results/tables/estimator_rules.csv",
        eq55="results/robustness/eq55.csv",
        intervals="results/robustness/eq55_intervals.csv",
        data=expand("results/estimator/{scenario}.npz", scenario=SCENARIOS),
    log:
        "results/logs/estimator/run.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        code=code_hash("study.estimator.runs"),
        env=computed_by("study.estimator.runs"),
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm estimator run --config {input.cfg:q} "
        '--out "$(dirname {output.data[0]:q})" --out-table {output.table:q} --out-runs {output.runs:q} '
        "--out-rules {output.rules:q} --out-eq55 {output.eq55:q} --out-intervals {output.intervals:q} > {log:q} 2>&1"


rule estimator_figure:
    input:
        data="results/estimator/{scenario}.npz",
        kernels=kernels_done(),
    output:
        report(
            "results/estimator/{scenario}.png",
            caption="../report/estimator.rst",
            category="8 Estimator",
            labels=lambda wildcards: {"figure": "estimator", "scenario": SCENARIO_PLACES[wildcards.scenario]},
        ),
    log:
        "results/logs/estimator/{scenario}_figure.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.estimator.figures"),
        env=computed_by("study.estimator.figures"),
    shell:
        "afhsm estimator figure --data {input.data:q} --out {output:q} > {log:q} 2>&1"
