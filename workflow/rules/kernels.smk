# The warm-up before the fan-out: every numba kernel the jobs call is compiled once, into the keyed
# on-disk cache (afhsm.numerics._numba_cache), before any job that runs the project's code starts.
# Without it, on a fresh checkout (or after an edit to a kernel's module) the first jobs, two at a
# time on two cores, each compiled the same kernels (docs/performance.md, "The warm-up before the fan-out").
#
# Every rule whose shell runs the project's code (afhsm, paper-check, the notebooks) takes
# kernels_done() as an input (tests/test_warmup.py checks the DAG), except provenance, which calls no
# compiled function (the ufuncs every import of afhsm compiles are compiled by Snakemake's own process,
# which imports afhsm to build the DAG).  A rerun of the warm-up (its code hash or the config changed)
# reruns every job after it: an edit to the model or the config reruns them anyway.
# KERNELS and kernels_done() are in common.smk (a rule file holds no functions: snakemake --lint).


rule compile_kernels:
    """Compile (or load) every numba kernel the pipeline calls, once, before the jobs that call them."""
    input:
        cfg="results/config.yaml",
    output:
        KERNELS,
    log:
        "results/logs/compile_kernels.log",
    benchmark:
        "results/benchmarks/compile_kernels.tsv"
    # before everything that can run beside it (the multiverse design is 20); two processes: the
    # kernel on lanes compiles beside the a priori pass and the single-run kernel (afhsm.engine.warmup.warm)
    priority: 30
    threads: 2
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        code=code_hash("engine.warmup"),  # `afhsm kernels compile`
        env=computed_by("engine.warmup"),
    shell:
        "afhsm kernels compile --config {input.cfg:q} --jobs {threads} --out {output:q} > {log:q} 2>&1"
