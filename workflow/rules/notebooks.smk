# The jupytext notebooks (percent-format .py, the only committed form) are
# executed from their source with this run's configuration (AFHSM_CONFIG) and
# rendered to HTML for the report.  A failing cell fails the job.


rule notebook:
    input:
        src=repo_path("notebooks", "{notebook}.py"),
        cfg="results/config.yaml",
        sims=expand("results/sim/{scenario}_{controller}.npz", scenario=SCENARIOS, controller=CONTROLLERS),
        errata="results/tables/errata.json",
        kernels=kernels_done(),
    output:
        ipynb="results/notebooks/{notebook}.ipynb",
        html="results/notebooks/{notebook}.html",
    log:
        "results/logs/notebooks/{notebook}.log",
    wildcard_constraints:
        notebook="|".join(NOTEBOOKS),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        code=lambda wc: script_code_hash(repo_path("notebooks", f"{wc.notebook}.py")),
        env=lambda wc: script_computed_by(repo_path("notebooks", f"{wc.notebook}.py")),
    shell:
        "AFHSM_CONFIG={input.cfg:q} AFHSM_RESULTS=results MPLBACKEND=module://matplotlib_inline.backend_inline "
        "jupytext --to ipynb --execute --run-path . {input.src:q} -o {output.ipynb:q} > {log:q} 2>&1 && "
        'jupyter nbconvert --to html --no-prompt {output.ipynb:q} --output-dir "$(dirname {output.html:q})" '
        "--output {wildcards.notebook} >> {log:q} 2>&1"
