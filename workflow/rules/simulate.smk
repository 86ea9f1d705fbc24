# One job per scenario x controller: the closed loop of the paper (afhsm CLI).


rule effective_config:
    """The configuration this run uses (defaults filled in), as one YAML file."""
    output:
        "results/config.yaml",
    log:
        "results/logs/effective_config.log",
    threads: 1
    resources:
        mem_mb=200,
        runtime=2,
    params:
        text=yaml.safe_dump(config, sort_keys=True),
    # a shell job, not `run:` -- Snakemake runs a `run:` job in a fresh Snakemake process that
    # parses the whole workflow again (the config validation, the work estimate, every rule's
    # code hash) before it writes this one file, at the head of every job that waits for it
    shell:
        "printf '%s' {params.text:q} > {output:q} 2> {log:q}"


rule simulate:
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        npz="results/sim/{scenario}_{controller}.npz",
        json="results/sim/{scenario}_{controller}.json",
    log:
        "results/logs/simulate/{scenario}_{controller}.log",
    benchmark:
        "results/benchmarks/simulate/{scenario}_{controller}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=code_hash("engine.run"),  # `afhsm run` = afhsm.engine.run.main (afhsm.cli dispatches)
        env=computed_by("engine.run"),
    shell:
        "afhsm run --scenario {wildcards.scenario} --controller {wildcards.controller} "
        "--config {input.cfg:q} --out-npz {output.npz:q} --out-json {output.json:q} > {log:q} 2>&1"


rule simulate_saturation:
    """The same runs with the wheel-torque limit of config saturation_check (limit active)."""
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        json="results/sim/saturation/{scenario}_{controller}.json",
    log:
        "results/logs/simulate/saturation_{scenario}_{controller}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=code_hash("engine.run"),  # `afhsm run --saturation-check`
        env=computed_by("engine.run"),
    shell:
        "afhsm run --scenario {wildcards.scenario} --controller {wildcards.controller} "
        "--config {input.cfg:q} --saturation-check --out-json {output.json:q} > {log:q} 2>&1"
