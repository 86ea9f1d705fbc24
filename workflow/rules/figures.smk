# Figures 3-22: one job per scenario draws its ten figures from the two NPZ files.
# A figure change never reruns a simulation (the NPZ files are inputs only).

for _sc in SCENARIOS:

    rule:
        name:
            f"figures_{_sc}"
        input:
            sm=f"results/sim/{_sc}_sm.npz",
            afhsm=f"results/sim/{_sc}_afhsm.npz",
            cfg="results/config.yaml",
            kernels=kernels_done(),
        output:
            scenario_figure_outputs(_sc),
        log:
            f"results/logs/figures/{_sc}.log",
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        params:
            code=code_hash("study.paper.figures"),
            env=computed_by("study.paper.figures"),
            scenario=_sc,
            first=(
                f"--first-figure {config['scenarios'][_sc]['first_figure']}"
                if "first_figure" in config["scenarios"][_sc]
                else ""
            ),
        shell:
            "afhsm paper figure --scenario {params.scenario} --sm {input.sm:q} "
            "--afhsm {input.afhsm:q} --config {input.cfg:q} --out figures {params.first} > {log:q} 2>&1"


rule diagrams:
    """Figures 1 and 2 redrawn from the code's own parameters (robot geometry, architecture)."""
    input:
        cfg="results/config.yaml",
        kernels=kernels_done(),
    output:
        report(
            "figures/fig01.png",
            caption="../report/fig01.rst",
            category="5 Figures",
            subcategory=FIGURE_SUBCATEGORIES["model"],
            labels={"figure": "Fig 01", "scenario": "-", "shows": "kinematic diagram"},
        ),
        "figures/fig01.pdf",
        "figures/fig01.data.json",
        report(
            "figures/fig02.png",
            caption="../report/fig02.rst",
            category="5 Figures",
            subcategory=FIGURE_SUBCATEGORIES["model"],
            labels={"figure": "Fig 02", "scenario": "-", "shows": "control architecture"},
        ),
        "figures/fig02.pdf",
        "figures/fig02.data.json",
    log:
        "results/logs/figures/diagrams.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_hash("study.paper.diagrams"),
        env=computed_by("study.paper.diagrams"),
    shell:
        "afhsm paper diagram --config {input.cfg:q} --out figures > {log:q} 2>&1"
