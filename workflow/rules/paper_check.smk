# paper_check: the paper's qualitative claims against the summary table.
# `paper_check` writes the verdicts (reproduced or not) without failing, so the
# report can show them; `paper_check_gate`, the last step, fails the run when a
# verdict differs from what paper_check/claims.yaml records.  The claims' judged content is
# checked against its committed fingerprint (paper_check/claims.lock.json): a claims file
# edited without `paper-check --record-claims --reason "..."` stops the check (exit 2).
#
# Results know what made them: the verdicts record the code (per rule upstream of them, the
# modules of its code hash) and the config hash; the gate and the reports hash the checkout's
# code again and refuse a difference (paper_check.made_by).  `snakemake --touch` would mark
# as up to date jobs whose code or config changed (it records their new params without running
# them), so it is refused when any job it touches has such a change (made_by.smk, onstart below).

#: the rules upstream of the verdicts whose code makes them (tests/test_made_by.py checks the list
#: against the DAG of results/paper_check.json); effective_config runs no project code.  The warm-up
#: (compile_kernels) makes no data the verdicts read, but it compiles the machine code the runs load
MADE_BY_RULES = (
    "compile_kernels",
    "simulate",
    "simulate_saturation",
    "summary",
    "summary_saturation",
    "equal_gain",
    "gain_rules",
    "resolution",
)


include: "made_by.smk"


CONFIG_SOURCES = config_sources()


rule paper_check:
    input:
        summary="results/tables/summary.csv",
        summary_saturation="results/tables/summary_saturation.csv",
        resolution="results/tables/resolution.csv",
        equal_gain="results/tables/equal_gain.csv",
        gain_rules="results/tables/gain_rules.csv",
        claims=repo_path("paper_check", "claims.yaml"),
        claims_lock=repo_path("paper_check", "claims.lock.json"),
        # the declared practical-equivalence band (verdicts.practical_band): an edit reruns the check
        assumptions=repo_path("config", "assumptions.yaml"),
        cfg="results/config.yaml",
        # recorded (sha256), not judged: a run edited after the check fails the gate and the reports
        runs=expand(
            "results/sim/{scenario}_{controller}.{ext}",
            scenario=SCENARIOS,
            controller=CONTROLLERS,
            ext=("npz", "json"),
        ),
        kernels=kernels_done(),
    output:
        json="results/paper_check.json",
        by_rule=report(
            "results/tables/verdicts_by_rule.csv",
            caption="../report/tables/verdicts_by_rule.rst",
            category="1 Verdicts",
            labels={"table": "verdicts per gain rule"},
        ),
        txt=report(
            "results/paper_check.txt",
            caption="../report/tables/paper_check.rst",
            category="1 Verdicts",
            labels={"table": "paper-check output"},
        ),
    log:
        "results/logs/paper_check.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_hash("paper_check.cli"),  # the paper-check console script
        env=computed_by("paper_check.cli"),
        made_by=made_by_spec(),
        config_sources=f"--config-sources {shlex.quote(CONFIG_SOURCES)}" if CONFIG_SOURCES else "",
    shell:
        "paper-check --summary {input.summary:q} --claims {input.claims:q} --claims-lock {input.claims_lock:q} "
        "--made-by {params.made_by:q} {params.config_sources} --config {input.cfg:q} --assumptions {input.assumptions:q} "
        "--summary-saturation {input.summary_saturation:q} --resolution {input.resolution:q} "
        "--equal-gain {input.equal_gain:q} --gain-rules {input.gain_rules:q} --by-rule-csv {output.by_rule:q} "
        "--runs {input.runs:q} --json {output.json:q} --no-fail > {output.txt:q} 2> {log:q}"


rule paper_check_gate:
    input:
        json="results/paper_check.json",
        txt="results/paper_check.txt",
        report="results/report.html",
        kernels=kernels_done(),
    output:
        touch("results/paper_check.passed"),
    log:
        "results/logs/paper_check_gate.log",
    threads: 1
    resources:
        mem_mb=200,
        runtime=2,
    params:
        code=code_hash("paper_check.cli"),
        env=computed_by("paper_check.cli"),
    shell:
        "cat {input.txt:q}; paper-check --gate {input.json:q} 2>&1 | tee {log:q}; exit ${{PIPESTATUS[0]}}"


onstart:
    # `snakemake --touch` runs no job but records every touched job's new params (code hashes, the
    # config text) in Snakemake's metadata: a job whose code, params, inputs or environment changed
    # would then look up to date forever.  Refused here, before anything is touched.
    if workflow.touch:
        _why = touch_refusal()
        if _why:
            sys.stderr.write(f"\n{_why}\n\n")
            raise SystemExit(1)
