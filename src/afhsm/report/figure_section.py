"""The figures of the report: Figures 1-2, then each scenario's figures in paper order, each
with the paper's caption, what the paper says of it and whether the runs agree."""

from __future__ import annotations

from pathlib import Path

from ..render.embed import report_image as image
from ..render.html import render
from ..study.paper.catalog import figure_specs, scenario_order
from ..study.paper.series import figure_series

FIG12_CAPTIONS = {
    1: (
        "Kinematic diagram of the AMR with four Mecanum wheels, drawn from RobotParams (Table 2). W1 is the "
        "platform centre of mass at body offset (-l, -l) implied by Eq (3) (|WW1| = sqrt(2) l; Table 1 calls l the "
        "W-W1 distance); the wheels sit at distance d where row i of T(w) (Eq 5) is wheel i's force along its 45 deg "
        "roller and its moment -sqrt(2) d sin(pi/4 - psi) tau_i / r, with psi = 0 as configured."
    ),
    2: (
        "Control architecture as implemented: trajectory, errors, sliding surfaces (Eqs 25, 48), fuzzy estimator "
        "and adaptive law (AFHSM only), control law Eq (44), range reduction Eq (29), nominal wheel-torque map, "
        "per-wheel saturation Eq (27), uncertain plant Eq (1)."
    ),
}


def figures_html(cfg: dict, figdir: Path, runs: dict, simdir=None, verdicts=()) -> str:
    """Figures 1-2, then each scenario's figures in paper order (scenario 1 first): the HTML of
    :func:`figures_section` (``figures.html.j2``)."""
    return render("figures.html.j2", figures=figures_section(cfg, figdir, runs, simdir, verdicts), images=True)


def figures_section(cfg: dict, figdir: Path, runs: dict, simdir=None, verdicts=()) -> dict:
    """Figures 1-2, then each scenario's figures in paper order (scenario 1 first).

    Each scenario figure's caption quotes what the paper says of it (the sentences of
    paper_check/claims.yaml whose place names the figure), and ends with one sentence saying whether it agrees
    with the paper's description, computed from the runs (``simdir``:
    ``{scenario}_{sm,afhsm}.npz``; :func:`afhsm.study.paper.figures.agreement_sentence`), then
    the verdicts of the claims it bears on (``verdicts``, paper_check's).  The sentence reads
    the verdict of the figure's metric (its values and its status under the claim's tie
    rule), so that caption and verdict cannot disagree.
    """
    from ..study.paper.captions import agreement_sentence, paper_says, related_verdicts
    from ..study.paper.catalog import scenario_label

    fig12 = []
    for k, cap in FIG12_CAPTIONS.items():
        png = figdir / f"fig0{k}.png"
        if png.is_file():
            fig12.append({"id": f"fig0{k}", "image": image(png), "number": k, "caption": cap})
    scenarios = []
    for sc in scenario_order(cfg["scenarios"]):
        scfg = cfg["scenarios"][sc]
        g = {c: runs.get((sc, c), {}).get("meta", {}).get("gamma") for c in ("sm", "afhsm")}
        series = figure_series(simdir, sc)
        mine = [v for v in verdicts if v["scenario"] == sc]
        figs = []
        for number, kind, axis, stem, title in figure_specs(sc, scfg.get("first_figure")):
            png = figdir / f"{stem}.png"
            if not png.is_file():
                raise FileNotFoundError(f"figure {png} is missing")
            title = title.split(" — ", 1)[1] if number and title.startswith(f"Fig. {number} — ") else title
            says_now = None
            if series is not None:
                says_now = agreement_sentence(kind, axis, series["sm"], series["afhsm"], verdicts=mine)
            figs.append(
                {
                    "id": stem,
                    "image": image(png),
                    "number": number,
                    "label": f"Figure {number}" if number else "Addition",
                    "title": title,
                    # the paper's sentences about the figure (claims.yaml, through the verdicts)
                    "paper_says": paper_says(number, verdicts),
                    "stem": stem,
                    "agreement": says_now,
                    "verdicts": related_verdicts(kind, axis, mine),
                }
            )
        scenarios.append(
            {
                "label": scenario_label(sc).capitalize(),
                "gains": "; ".join(f"{c.upper()}: {', '.join(f'{x:.3g}' for x in v)}" for c, v in g.items() if v),
                "figures": figs,
            }
        )
    # the thumbnail index: the paper's figures in number order, then the additions by name
    numbered = [*fig12, *(f for sc in scenarios for f in sc["figures"] if f["number"])]
    index = sorted(
        ({"id": f["id"], "number": f["number"], "image": f["image"]} for f in numbered), key=lambda f: f["number"]
    )
    additions = [{"id": f["id"], "title": f["title"]} for sc in scenarios for f in sc["figures"] if not f["number"]]
    return {"fig12": fig12, "scenarios": scenarios, "index": index, "additions": additions}
