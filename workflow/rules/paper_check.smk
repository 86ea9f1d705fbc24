# paper_check: the paper's qualitative claims against the summary table.
# `paper_check` writes the verdicts (reproduced or not) without failing, so the
# report can show them; `paper_check_gate`, the last step, fails the run when a
# verdict differs from what paper_check/claims.yaml records.


rule paper_check:
    input:
        summary="results/tables/summary.csv",
        summary_saturation="results/tables/summary_saturation.csv",
        resolution="results/tables/resolution.csv",
        equal_gain="results/tables/equal_gain.csv",
        gain_rules="results/tables/gain_rules.csv",
        claims=repo_path("paper_check", "claims.yaml"),
        cfg="results/config.yaml",
        # recorded (sha256), not judged: a run edited after the check fails the gate and the reports
        runs=expand(
            "results/sim/{scenario}_{controller}.{ext}",
            scenario=SCENARIOS,
            controller=CONTROLLERS,
            ext=("npz", "json"),
        ),
    output:
        json="results/paper_check.json",
        by_rule=report(
            "results/tables/verdicts_by_rule.csv",
            caption="../report/tables/verdicts_by_rule.rst",
            category="Verdicts",
            labels={"table": "verdicts per gain rule"},
        ),
        txt=report(
            "results/paper_check.txt",
            caption="../report/tables/paper_check.rst",
            category="Verdicts",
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
    shell:
        "paper-check --summary {input.summary:q} --claims {input.claims:q} --config {input.cfg:q} "
        "--summary-saturation {input.summary_saturation:q} --resolution {input.resolution:q} "
        "--equal-gain {input.equal_gain:q} --gain-rules {input.gain_rules:q} --by-rule-csv {output.by_rule:q} "
        "--runs {input.runs:q} --json {output.json:q} --no-fail > {output.txt:q} 2> {log:q}"


rule paper_check_gate:
    input:
        json="results/paper_check.json",
        txt="results/paper_check.txt",
        report="results/report.html",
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
