# Summary table of all runs, and the numeric evidence for each erratum.


rule summary:
    input:
        runs=expand("results/sim/{scenario}_{controller}.json", scenario=SCENARIOS, controller=CONTROLLERS),
        kernels=kernels_done(),
    output:
        csv=report(
            "results/tables/summary.csv",
            caption="../report/tables/summary.rst",
            category="4 Tables",
            labels={"table": "summary"},
        ),
    log:
        "results/logs/summary.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("study.summary.table"),
        env=computed_by("study.summary.table"),
    shell:
        "afhsm summary analyse --out {output.csv:q} {input.runs:q} > {log:q} 2>&1"


rule summary_table:
    """The summary table's compact HTML rendering (the report's, four significant digits)."""
    input:
        summary="results/tables/summary.csv",
        kernels=kernels_done(),
    output:
        "results/tables/summary.html",
    log:
        "results/logs/summary_table.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("study.summary.html"),
        env=computed_by("study.summary.html"),
    shell:
        "afhsm summary render --summary {input.summary:q} --out {output:q} > {log:q} 2>&1"


rule errata:
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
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
        env=computed_by("study.errata"),
    shell:
        "afhsm errata run --config {input.cfg:q} --out {output:q} > {log:q} 2>&1"


rule equal_gain:
    """Both controllers with both gains: separates the estimator's effect from the gain's."""
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        report(
            "results/tables/equal_gain.csv",
            caption="../report/tables/equal_gain.rst",
            category="4 Tables",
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
        env=computed_by("study.ablation"),
    shell:
        "afhsm ablation run --config {input.cfg:q} --out {output:q} > {log:q} 2>&1"


rule summary_saturation:
    input:
        runs=expand("results/sim/saturation/{scenario}_{controller}.json", scenario=SCENARIOS, controller=CONTROLLERS),
        kernels=kernels_done(),
    output:
        csv="results/tables/summary_saturation.csv",
    log:
        "results/logs/summary_saturation.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("study.summary.table", "physics.metrics"),
        env=computed_by("study.summary.table", "physics.metrics"),
    shell:
        "afhsm summary analyse --out {output.csv:q} {input.runs:q} > {log:q} 2>&1"


rule gain_rules:
    """SM and AFHSM under every gain-design rule (fair, equal, measured, sm_min, afhsm_min)."""
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        report(
            "results/tables/gain_rules.csv",
            caption="../report/tables/gain_rules.rst",
            category="4 Tables",
            labels={"table": "gain rules"},
        ),
    log:
        "results/logs/gain_rules.log",
    threads: 1
    resources:
        mem_mb=1500,
        runtime=10,
    params:
        code=code_hash("study.gain_rules"),
        env=computed_by("study.gain_rules"),
    shell:
        "afhsm gain-rules run --config {input.cfg:q} --out {output:q} > {log:q} 2>&1"


rule resolution:
    """Numerical resolution of every judged metric (plant substeps refined; noise seeds where noise is on)."""
    input:
        cfg="results/config.yaml",
        gains="results/tables/gain_rules.csv",
        kernels=kernels_done(),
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
        env=computed_by("study.resolution"),
    shell:
        "afhsm resolution run --config {input.cfg:q} --gain-rules {input.gains:q} --out {output:q} > {log:q} 2>&1"


rule control_rate:
    """Both controllers' errors against the control rate: a physical choice, reported with its dt slopes."""
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        report(
            "results/tables/control_rate.csv",
            caption="../report/tables/control_rate.rst",
            category="3 Control rate",
            labels={"table": "control rate"},
        ),
    log:
        "results/logs/control_rate.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=code_hash("study.control_rate.runs"),
        env=computed_by("study.control_rate.runs"),
    shell:
        "afhsm control-rate run --config {input.cfg:q} --out {output:q} > {log:q} 2>&1"


rule control_rate_figure:
    input:
        csv="results/tables/control_rate.csv",
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        png=report(
            "figures/control_rate.png",
            caption="../report/control_rate.rst",
            category="3 Control rate",
            labels={"figure": "errors against control rate"},
        ),
        data="figures/control_rate.data.json",
    log:
        "results/logs/control_rate_figure.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.control_rate.figures"),
        env=computed_by("study.control_rate.figures"),
    shell:
        "afhsm control-rate figure --table {input.csv:q} --config {input.cfg:q} --out {output.png:q} > {log:q} 2>&1"


rule fronts_run:
    """Every run of the error-versus-effort fronts of one scenario (each controller over its own tuning)."""
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        "results/fronts/runs_{scenario}.csv",
    log:
        "results/logs/fronts/runs_{scenario}.log",
    benchmark:
        "results/benchmarks/fronts/runs_{scenario}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=code_hash("study.fronts.runs"),
        env=computed_by("study.fronts.runs"),
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm fronts run --config {input.cfg:q} --scenario {wildcards.scenario} "
        "--out {output:q} > {log:q} 2>&1"


rule fronts_analyse:
    """Fronts, dominance per claim pair and the all-claims-hold pairs, judged by paper_check's tie rule."""
    input:
        cfg="results/config.yaml",
        claims=repo_path("paper_check", "claims.yaml"),
        resolution="results/tables/resolution.csv",
        runs=expand("results/fronts/runs_{scenario}.csv", scenario=SCENARIOS),
        kernels=kernels_done(),
    output:
        runs="results/fronts/runs.csv",
        dominance=report(
            "results/fronts/dominance.csv",
            caption="../report/tables/dominance.rst",
            category="2 Fronts",
            labels={"table": "front dominance"},
        ),
        pairs="results/fronts/all_hold_pairs.csv",
    log:
        "results/logs/fronts/analyse.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.fronts.analysis"),
        env=computed_by("study.fronts.analysis"),
    shell:
        "afhsm fronts analyse --config {input.cfg:q} --claims {input.claims:q} --resolution {input.resolution:q} "
        '--out "$(dirname {output.runs:q})" {input.runs:q} > {log:q} 2>&1'


rule fronts_figure:
    """One scenario's fronts: a panel per error claim with its verdict and overlap (study.fronts.figures)."""
    input:
        runs="results/fronts/runs.csv",
        summary="results/tables/summary.csv",
        dominance="results/fronts/dominance.csv",
        kernels=kernels_done(),
    output:
        png=report(
            "figures/fronts_{scenario}.png",
            caption="../report/fronts.rst",
            category="2 Fronts",
            labels=lambda wildcards: {"figure": "fronts", "scenario": SCENARIO_PLACES[wildcards.scenario]},
        ),
        data="figures/fronts_{scenario}.data.json",
    log:
        "results/logs/fronts/figure_{scenario}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.fronts.figures"),
        env=computed_by("study.fronts.figures"),
        draws=config["fronts"]["plant_draws"],
        # fronts.box_corners: the fronts are worst cases over the box's corners, the draws bands
        box=f"--box-corners {config['uncertainty']!r} " if config["fronts"].get("box_corners", False) else "",
    shell:
        "afhsm fronts figure --runs {input.runs:q} --summary {input.summary:q} --dominance {input.dominance:q} "
        "--scenario {wildcards.scenario} --plant-draws {params.draws} {params.box}--out {output.png:q} > {log:q} 2>&1"


rule fronts_matrix:
    """Every judged front pair of every scenario, coloured by its verdict (study.fronts.figures)."""
    input:
        runs="results/fronts/runs.csv",
        dominance="results/fronts/dominance.csv",
        kernels=kernels_done(),
    output:
        png=report(
            "figures/fronts_matrix.png",
            caption="../report/fronts_matrix.rst",
            category="2 Fronts",
            labels={"figure": "fronts verdicts", "scenario": "all"},
        ),
        data="figures/fronts_matrix.data.json",
    log:
        "results/logs/fronts/matrix.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.fronts.figures"),
        env=computed_by("study.fronts.figures"),
    shell:
        "afhsm fronts figure --runs {input.runs:q} --dominance {input.dominance:q} --matrix "
        "--out {output.png:q} > {log:q} 2>&1"


rule matched_effort:
    """Every baseline at AFHSM's effort, per axis, in torque rms and in energy (bisection on one gain scale)."""
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        report(
            "results/tables/matched_effort.csv",
            caption="../report/tables/matched_effort.rst",
            category="4 Tables",
            labels={"table": "matched effort"},
        ),
    log:
        "results/logs/matched_effort.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        code=code_hash("study.matched_effort"),
        env=computed_by("study.matched_effort"),
    shell:
        "afhsm matched-effort run --config {input.cfg:q} --out {output:q} > {log:q} 2>&1"
