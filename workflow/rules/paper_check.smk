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
# them), so it is refused below when any job it touches has such a change.

import json
import re

# the refusal of `--touch` below is an onstart hook, which --no-hooks skips: not together
if "--no-hooks" in sys.argv[1:] and any(
    a == "--touch" or re.fullmatch(r"-[A-Za-z]*t[A-Za-z]*", a) for a in sys.argv[1:]
):
    sys.stderr.write(
        "\nsnakemake --touch --no-hooks refused: --no-hooks would skip the check that --touch certifies no result whose code or config changed\n\n"
    )
    raise SystemExit(1)

#: the rules upstream of the verdicts whose code makes them (tests/test_made_by.py checks the list
#: against the DAG of results/paper_check.json); effective_config runs no project code
MADE_BY_RULES = (
    "simulate",
    "simulate_saturation",
    "summary",
    "summary_saturation",
    "equal_gain",
    "gain_rules",
    "resolution",
)


def made_by_spec():
    """``--made-by`` of paper-check: the code roots (relative to the working directory) and, per
    upstream rule, the modules its code hash covers."""
    closures = {name: CODE_CLOSURES[getattr(rules, name).params.code] for name in MADE_BY_RULES}
    closures["paper_check"] = CODE.closure("paper_check.cli")
    roots = {"afhsm": repo_path("src", "afhsm"), "paper_check": repo_path("paper_check")}
    return json.dumps({"roots": roots, "rules": closures}, sort_keys=True, separators=(",", ":"))


rule paper_check:
    input:
        summary="results/tables/summary.csv",
        summary_saturation="results/tables/summary_saturation.csv",
        resolution="results/tables/resolution.csv",
        equal_gain="results/tables/equal_gain.csv",
        gain_rules="results/tables/gain_rules.csv",
        claims=repo_path("paper_check", "claims.yaml"),
        claims_lock=repo_path("paper_check", "claims.lock.json"),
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
        made_by=made_by_spec(),
    shell:
        "paper-check --summary {input.summary:q} --claims {input.claims:q} --claims-lock {input.claims_lock:q} "
        "--made-by {params.made_by:q} --config {input.cfg:q} "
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


onstart:
    # `snakemake --touch` runs no job but records every touched job's new params (code hashes, the
    # config text) in Snakemake's metadata: a job whose code, params, inputs or environment changed
    # would then look up to date forever.  Refused here, before anything is touched.
    if workflow.touch:
        _stale = sorted(
            {
                job.rule.name
                for job in workflow.dag.needrun_jobs()
                if workflow.dag.reason(job).is_provenance_triggered()
            }
        )
        if _stale:
            from afhsm.config import config_hash as _config_hash

            _cfg = "results/config.yaml"
            _now = _config_hash(dict(config))
            _was = _config_hash(yaml.safe_load(open(_cfg, encoding="utf-8"))) if os.path.isfile(_cfg) else None
            _what = f"config hash {_was} recorded in {_cfg}, {_now} now; " if _was not in (None, _now) else ""
            sys.stderr.write(
                f"\nsnakemake --touch refused: the code, params, inputs or environment of rule(s) {', '.join(_stale)} "
                f"changed ({_what}see `snakemake -n -r`); touching would certify results that were never computed. "
                "Run them: snakemake --cores 2 (with the same --configfile)\n\n"
            )
            raise SystemExit(1)
