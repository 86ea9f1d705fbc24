# What decides each verdict: a multiverse over every choice with a declared
# range in config/assumptions.yaml.  design -> sharded runs (and, in parallel, the
# one-at-a-time flip-point search) -> analysis -> report fragment.  Each design point
# is seeded by its index: results do not depend on the number of shards (tested).
# Method and size: config multiverse.* (Morris by default, config/variants/sobol.yaml).

MV_ASSUMPTIONS = repo_path("config", "assumptions.yaml")
# job counts from the design size (multiverse.shards: auto) or as given
MV_PLAN = _workload.shard_plan(config, _workload.choice_count(MV_ASSUMPTIONS, config))
MV_SHARDS = list(range(MV_PLAN["design"]))
MV_FLIP_PARTS = list(range(MV_PLAN["flips"]))
MV_CLAIMS = repo_path("paper_check", "claims.yaml")


# the design step weighs every point by its plant steps and cuts the design into contiguous blocks of
# equal weight (shards/plan.json), so the shards take about the same time.
# the multiverse shards are the longest jobs (about a minute of one core each): scheduled first, so that
# the many short jobs fill the cores at the end (longest-processing-time first)
rule multiverse_design:
    input:
        cfg="results/config.yaml",
        assumptions=MV_ASSUMPTIONS,
        kernels=kernels_done(),
    output:
        design="results/multiverse/design.csv",
        plan="results/multiverse/shards/plan.json",
    log:
        "results/logs/multiverse/design.log",
    priority: 20
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_hash("study.multiverse.cli"),
        env=computed_by("study.multiverse.cli"),
        shards=len(MV_SHARDS),
    shell:
        "afhsm multiverse design --config {input.cfg:q} --assumptions {input.assumptions:q} "
        "--shards {params.shards} --out-plan {output.plan:q} --out {output.design:q} > {log:q} 2>&1"


rule multiverse_shard:
    input:
        cfg="results/config.yaml",
        assumptions=MV_ASSUMPTIONS,
        design="results/multiverse/design.csv",
        plan="results/multiverse/shards/plan.json",
        kernels=kernels_done(),
    output:
        "results/multiverse/shards/runs_{shard}.csv",
    log:
        "results/logs/multiverse/shard_{shard}.log",
    benchmark:
        "results/benchmarks/multiverse/shard_{shard}.tsv"
    wildcard_constraints:
        shard=r"\d+",
    priority: 10
    threads: 1
    resources:
        mem_mb=1000,
        runtime=60,
    params:
        code=code_hash("study.multiverse.cli"),
        env=computed_by("study.multiverse.cli"),
        shards=len(MV_SHARDS),
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm multiverse run --config {input.cfg:q} "
        "--assumptions {input.assumptions:q} --design {input.design:q} --shard {wildcards.shard} "
        "--shards {params.shards} --plan {input.plan:q} --out {output:q} > {log:q} 2>&1"


rule multiverse_flips:
    input:
        cfg="results/config.yaml",
        assumptions=MV_ASSUMPTIONS,
        claims=MV_CLAIMS,
        resolution="results/tables/resolution.csv",
        kernels=kernels_done(),
    output:
        "results/multiverse/shards/flips_{shard}.csv",
    log:
        "results/logs/multiverse/flips_{shard}.log",
    benchmark:
        "results/benchmarks/multiverse/flips_{shard}.tsv"
    wildcard_constraints:
        shard=r"\d+",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=60,
    params:
        code=code_hash("study.multiverse.cli"),
        env=computed_by("study.multiverse.cli"),
        parts=len(MV_FLIP_PARTS),
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm multiverse flips --config {input.cfg:q} "
        "--assumptions {input.assumptions:q} --claims {input.claims:q} --part {wildcards.shard} "
        "--parts {params.parts} --resolution {input.resolution:q} --out {output:q} > {log:q} 2>&1"


rule multiverse_analyse:
    input:
        cfg="results/config.yaml",
        assumptions=MV_ASSUMPTIONS,
        claims=MV_CLAIMS,
        resolution="results/tables/resolution.csv",
        design="results/multiverse/design.csv",
        runs=expand("results/multiverse/shards/runs_{shard}.csv", shard=MV_SHARDS),
        flips=expand("results/multiverse/shards/flips_{shard}.csv", shard=MV_FLIP_PARTS),
        by_rule="results/tables/verdicts_by_rule.csv",
        fronts_pairs="results/fronts/all_hold_pairs.csv",
        kernels=kernels_done(),
    output:
        runs="results/multiverse/runs.csv",
        verdicts="results/multiverse/verdicts.csv",
        holds=report(
            "results/multiverse/hold_fractions.csv",
            caption="../report/tables/multiverse.rst",
            category="7 Multiverse",
            labels={"table": "hold fractions"},
        ),
        sensitivity=report(
            "results/multiverse/sensitivity.csv",
            caption="../report/tables/multiverse.rst",
            category="7 Multiverse",
            labels={"table": "sensitivity indices"},
        ),
        flips=report(
            "results/multiverse/flip_points.csv",
            caption="../report/tables/multiverse.rst",
            category="7 Multiverse",
            labels={"table": "flip points"},
        ),
        holds_by_rule=report(
            "results/multiverse/hold_fractions_by_rule.csv",
            caption="../report/tables/multiverse.rst",
            category="7 Multiverse",
            labels={"table": "hold fractions per gain rule"},
        ),
        flips_by_rule=report(
            "results/multiverse/flip_points_by_rule.csv",
            caption="../report/tables/multiverse.rst",
            category="7 Multiverse",
            labels={"table": "flip points per gain rule"},
        ),
        joint="results/multiverse/joint.json",
        # the most central all-hold design point; the shipped variant is the minimal one below
        variant="results/multiverse/all_claims_central.yaml",
    log:
        "results/logs/multiverse/analyse.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        code=code_hash("study.multiverse.cli"),
        env=computed_by("study.multiverse.cli"),
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm multiverse analyse --config {input.cfg:q} "
        "--assumptions {input.assumptions:q} --claims {input.claims:q} --design {input.design:q} "
        "--runs {input.runs:q} --flips {input.flips:q} --resolution {input.resolution:q} --out results/multiverse "
        "--out-variant {output.variant:q} --by-rule {input.by_rule:q} --fronts-pairs {input.fronts_pairs:q} > {log:q} 2>&1"


rule multiverse_one_change:
    # The one change: eta's band at the printed setting, and the fewest changes that make every
    # comparative claim hold (from the most central all-hold point); one_change.json is the one
    # source of every sentence about them (the variant's header, README, the report)
    input:
        cfg="results/config.yaml",
        assumptions=MV_ASSUMPTIONS,
        claims=MV_CLAIMS,
        resolution="results/tables/resolution.csv",
        design="results/multiverse/design.csv",
        joint="results/multiverse/joint.json",
        kernels=kernels_done(),
    output:
        band=report(
            "results/multiverse/one_change.csv",
            caption="../report/tables/multiverse.rst",
            category="7 Multiverse",
            labels={"table": "one change: the band"},
        ),
        evaluations="results/multiverse/one_change_evaluations.csv",
        steps="results/multiverse/one_change_steps.csv",
        summary="results/multiverse/one_change.json",
        variant="results/multiverse/all_claims_hold.yaml",
    log:
        "results/logs/multiverse/one_change.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    params:
        code=code_hash("study.multiverse.cli"),
        env=computed_by("study.multiverse.cli"),
    shell:
        "NUMBA_NUM_THREADS={threads} afhsm multiverse one-change --config {input.cfg:q} "
        "--assumptions {input.assumptions:q} --claims {input.claims:q} --design {input.design:q} "
        "--joint {input.joint:q} --resolution {input.resolution:q} --out results/multiverse "
        "--out-variant {output.variant:q} > {log:q} 2>&1"


rule multiverse_figures:
    input:
        sensitivity="results/multiverse/sensitivity.csv",
        flips="results/multiverse/flip_points.csv",
        holds="results/multiverse/hold_fractions.csv",
        kernels=kernels_done(),
    output:
        png=report(
            "results/multiverse/sensitivity.png",
            caption="../report/multiverse.rst",
            category="7 Multiverse",
            labels={"figure": "sensitivity"},
        ),
        data="results/multiverse/sensitivity.data.json",
        # one figure per scenario (readable at the report's 763 px column): the first is sensitivity.png,
        # each later one sensitivity_<scenario>.png (afhsm.study.multiverse.figures.part_path, in part_order)
        parts=report(
            expand("results/multiverse/sensitivity_{s}.png", s=part_order(SCENARIOS)[1:]),
            caption="../report/multiverse_part.rst",
            category="7 Multiverse",
            labels={"figure": "sensitivity, " + ", ".join(part_order(SCENARIOS)[1:])},
        ),
        parts_data=expand("results/multiverse/sensitivity_{s}.data.json", s=part_order(SCENARIOS)[1:]),
    log:
        "results/logs/multiverse/figures.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.multiverse.figures"),
        env=computed_by("study.multiverse.figures"),
    shell:
        "afhsm multiverse figure --results results/multiverse --out {output.png:q} > {log:q} 2>&1"


rule multiverse_specification_curve:
    input:
        verdicts="results/multiverse/verdicts.csv",
        design="results/multiverse/design.csv",
        sensitivity="results/multiverse/sensitivity.csv",
        kernels=kernels_done(),
    output:
        png=report(
            "results/multiverse/specification_curve.png",
            caption="../report/specification_curve.rst",
            category="7 Multiverse",
            labels={"figure": "specification curves"},
        ),
        data="results/multiverse/specification_curve.data.json",
    log:
        "results/logs/multiverse/specification_curve.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_hash("study.multiverse.specification_curve"),
        env=computed_by("study.multiverse.specification_curve"),
    shell:
        'afhsm multiverse specification-curve --results "$(dirname {input.verdicts:q})" --out {output.png:q} > {log:q} 2>&1'


MULTIVERSE_OUTPUTS = [
    "results/multiverse/specification_curve.png",
    "results/multiverse/design.csv",
    "results/multiverse/runs.csv",
    "results/multiverse/hold_fractions.csv",
    "results/multiverse/sensitivity.csv",
    "results/multiverse/flip_points.csv",
    "results/multiverse/joint.json",
    "results/multiverse/all_claims_hold.yaml",
    "results/multiverse/all_claims_central.yaml",
    "results/multiverse/one_change.csv",
    "results/multiverse/one_change.json",
    "results/multiverse/sensitivity.png",
    *expand("results/multiverse/sensitivity_{s}.png", s=part_order(SCENARIOS)[1:]),
]
