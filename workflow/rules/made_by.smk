# Helpers of paper_check.smk: what made the verdicts (the code roots and each upstream rule's
# code modules, the config files Snakemake merged) and why `snakemake --touch` is refused.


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


def made_by_spec():
    """``--made-by`` of paper-check: the code roots (relative to the working directory) and, per
    upstream rule, the modules its code hash covers."""
    closures = {name: CODE_CLOSURES[getattr(rules, name).params.code] for name in MADE_BY_RULES}
    closures["paper_check"] = CODE.closure("paper_check.cli")
    roots = {"afhsm": repo_path("src", "afhsm"), "paper_check": repo_path("paper_check")}
    return json.dumps({"roots": roots, "rules": closures}, sort_keys=True, separators=(",", ":"))


def config_sources():
    """``--config-sources`` of paper-check: the config files Snakemake merged, in the order it applied
    them (the Snakefile's, then each --configfile), relative to the working directory, and the
    --config values applied last; "" when a file is a YTE template (read by Snakemake alone)."""
    cli = [os.path.abspath(f) for f in workflow.config_settings.configfiles]
    own = [os.path.abspath(f) for f in workflow.configfiles if os.path.abspath(f) not in cli]
    files = cli if workflow.config_settings.replace_workflow_config else own + cli
    for f in files:
        with open(f, encoding="utf-8") as fh:
            if "__use_yte__" in fh.read():
                return ""
    plain = lambda v: {str(k): plain(x) for k, x in v.items()} if hasattr(v, "items") else v
    overrides = plain(workflow.config_settings.config or {})
    return json.dumps({"files": [os.path.relpath(f) for f in files], "overrides": overrides}, sort_keys=True)


def touch_refusal():
    """Why `snakemake --touch` must not run now, or None: a job it would touch has a changed code hash,
    params (the config text), inputs or environment (Snakemake's reasons), or the results on disk
    were made with another config than the one asked for now (results/config.yaml, the runs' meta)."""
    from afhsm.config import config_hash, read_yaml

    stale = sorted(
        {job.rule.name for job in workflow.dag.needrun_jobs() if workflow.dag.reason(job).is_provenance_triggered()}
    )
    now, cfg, why = config_hash(dict(config)), "results/config.yaml", []
    if os.path.isfile(cfg):
        was = config_hash(read_yaml(cfg))  # the project's one strict loader
        if was != now:
            why.append(f"config hash {was} recorded in {cfg}, {now} now")
        runs = [f"results/sim/{sc}_{ctl}.json" for sc in SCENARIOS for ctl in CONTROLLERS]  # declared, not strays
        for run in (r for r in runs if os.path.isfile(r)):
            with open(run, encoding="utf-8") as fh:
                made = (json.load(fh).get("meta") or {}).get("config_hash")
            if made not in (None, was):
                why.append(f"{run} made with config hash {made}, {cfg} has {was}")
                break
    if stale:
        why.append(f"the code, params, inputs or environment of rule(s) {', '.join(stale)} changed")
    if not why:
        return None
    return (
        f"snakemake --touch refused: {'; '.join(why)} (see `snakemake -n -r`); touching would certify "
        "results that were never computed. Run them: snakemake --cores 2 (with the same --configfile)"
    )
