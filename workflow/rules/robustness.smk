# Robustness of the claims (beyond the paper): Monte Carlo over the plant
# uncertainty, sharded into jobs; gain-sensitivity map; theory checks on the runs.
# Each shard job runs its draws in one batched, compiled call (metrics on the fly).

LEVELS = list(range(len(config["robustness"]["levels"])))
SHARDS = list(range(-(-config["robustness"]["draws_per_level"] // config["robustness"]["shard_size"])))
#: the data jobs that evaluate no claim, and those that do (the figures are afhsm.render's)
ROBUST_DATA_CODE = code_hash("study.robustness.runs", prune=ROBUST_CLAIMS_ONLY)
ROBUST_CLAIMS_CODE = code_hash("study.robustness.runs")


rule robustness_shard:
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        "results/robustness/mc/L{level}_S{shard}.csv",
    log:
        "results/logs/robustness/L{level}_S{shard}.log",
    benchmark:
        "results/benchmarks/robustness/L{level}_S{shard}.tsv"
    wildcard_constraints:
        level=r"\d+",
        shard=r"\d+",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        code=ROBUST_DATA_CODE,
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm robustness run --config {input.cfg:q} "
        "--level {wildcards.level} --shard {wildcards.shard} --out {output:q} > {log:q} 2>&1"


rule robustness_aggregate:
    input:
        cfg="results/config.yaml",
        claims=repo_path("paper_check", "claims.yaml"),
        resolution="results/tables/resolution.csv",
        shards=expand("results/robustness/mc/L{level}_S{shard}.csv", level=LEVELS, shard=SHARDS),
        kernels=kernels_done(),
    output:
        csv="results/robustness/hold_fractions.csv",
    log:
        "results/logs/robustness/aggregate.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=ROBUST_CLAIMS_CODE,
    shell:
        "afhsm robustness analyse --config {input.cfg:q} --claims {input.claims:q} "
        "--resolution {input.resolution:q} --out {output.csv:q} {input.shards:q} > {log:q} 2>&1"


rule gain_map:
    input:
        cfg="results/config.yaml",
        claims=repo_path("paper_check", "claims.yaml"),
        resolution="results/tables/resolution.csv",
        kernels=kernels_done(),
    output:
        csv="results/robustness/gainmap.csv",
    log:
        "results/logs/robustness/gainmap.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        code=ROBUST_CLAIMS_CODE,
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm robustness gainmap --config {input.cfg:q} "
        "--claims {input.claims:q} --resolution {input.resolution:q} --out {output.csv:q} > {log:q} 2>&1"


rule theory:
    input:
        cfg="results/config.yaml",
        sims=expand("results/sim/{scenario}_{controller}.npz", scenario=SCENARIOS, controller=CONTROLLERS),
        kernels=kernels_done(),
    output:
        csv="results/robustness/theory.csv",
    log:
        "results/logs/robustness/theory.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=ROBUST_DATA_CODE,
    shell:
        'afhsm robustness theory --config {input.cfg:q} --sim-dir "$(dirname {input.sims[0]:q})" --out {output.csv:q} '
        "> {log:q} 2>&1"


rule baselines:
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        "results/robustness/baselines.csv",
    log:
        "results/logs/robustness/baselines.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=ROBUST_DATA_CODE,
    shell:
        "afhsm robustness baselines --config {input.cfg:q} --out {output:q} > {log:q} 2>&1"


rule saturation:
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        csv="results/robustness/saturation.csv",
    log:
        "results/logs/robustness/saturation.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        code=ROBUST_DATA_CODE,
    shell:
        "afhsm robustness saturation --config {input.cfg:q} --out {output.csv:q} > {log:q} 2>&1"


rule robustness_figures:
    """Every robustness figure, from the tables (a figure change reruns no simulation)."""
    input:
        cfg="results/config.yaml",
        claims=repo_path("paper_check", "claims.yaml"),
        tables=expand("results/robustness/{name}.csv", name=["hold_fractions", "gainmap", "saturation", "theory"]),
        shards=expand("results/robustness/mc/L{level}_S{shard}.csv", level=LEVELS, shard=SHARDS),
        sims=expand("results/sim/{scenario}_{controller}.npz", scenario=SCENARIOS, controller=CONTROLLERS),
        estimator=expand("results/estimator/{scenario}.npz", scenario=SCENARIOS),
        kernels=kernels_done(),
    output:
        [
            report(
                f"results/robustness/{name}.png",
                caption=f"../report/robustness/{name}.rst",
                category="6 Robustness",
                labels={"figure": name.replace("_", " ")},
            )
            for name in ("hold_fractions", "distributions", "gainmap", "gainmap_claims", "saturation", "theory")
        ],
    log:
        "results/logs/robustness/figures.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.robustness.figures"),
        env=computed_by("study.robustness.figures"),
        out_dir=lambda wildcards, output: os.path.dirname(output[0]),
        sim_dir=lambda wildcards, input: os.path.dirname(input.sims[0]),
        estimator_dir=lambda wildcards, input: os.path.dirname(input.estimator[0]),
    shell:
        "afhsm robustness figure --config {input.cfg:q} --claims {input.claims:q} --out {params.out_dir:q} "
        "--sim-dir {params.sim_dir:q} --estimator-dir {params.estimator_dir:q} "
        "{input.shards:q} > {log:q} 2>&1"
