# Summary table of all runs, and the numeric evidence for each erratum.


rule summary:
    input:
        expand("results/sim/{scenario}_{controller}.json", scenario=SCENARIOS, controller=CONTROLLERS),
    output:
        csv=report(
            "results/tables/summary.csv",
            caption="../report/tables/summary.rst",
            category="Tables",
            labels={"table": "summary"},
        ),
        html="results/tables/summary.html",
    log:
        "results/logs/summary.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("study.tables"),
    shell:
        "afhsm tables --csv {output.csv} --html {output.html} {input} > {log} 2>&1"


rule errata:
    input:
        cfg="results/config.yaml",
    output:
        "results/tables/errata.json",
    log:
        "results/logs/errata.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.errata"),
    shell:
        "afhsm errata --config {input.cfg} --json {output} > {log} 2>&1"


rule equal_gain:
    """Both controllers with both gains: separates the estimator's effect from the gain's."""
    input:
        cfg="results/config.yaml",
    output:
        report(
            "results/tables/equal_gain.csv",
            caption="../report/tables/equal_gain.rst",
            category="Tables",
            labels={"table": "equal gain"},
        ),
    log:
        "results/logs/equal_gain.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.ablation"),
    shell:
        "afhsm ablation --config {input.cfg} --csv {output} > {log} 2>&1"


rule summary_saturation:
    input:
        expand("results/sim/saturation/{scenario}_{controller}.json", scenario=SCENARIOS, controller=CONTROLLERS),
    output:
        csv="results/tables/summary_saturation.csv",
    log:
        "results/logs/summary_saturation.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("study.tables", "metrics"),
    shell:
        "afhsm tables --csv {output.csv} {input} > {log} 2>&1"


rule resolution:
    """Numerical resolution of every judged metric (dt halved, plant substeps doubled)."""
    input:
        cfg="results/config.yaml",
    output:
        "results/tables/resolution.csv",
    log:
        "results/logs/resolution.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=code_hash("study.resolution"),
    shell:
        "afhsm resolution --config {input.cfg} --csv {output} > {log} 2>&1"
