"""The figures section of the report: paper order and a computed agreement sentence per caption."""

import json

import numpy as np

from afhsm.physics.fullrate import full_rate_stats
from afhsm.report import page as R
from afhsm.report.figure_section import figures_html
from afhsm.study.paper.figures import figure_specs

N = 400


def _tiny_png() -> bytes:
    """A real (tiny) PNG: the report decodes every figure it embeds."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (4, 3), "white").save(buf, "PNG")
    return buf.getvalue()


def _npz(path, controller, scenario, err):
    t = np.arange(N) * 0.01
    w_d = np.column_stack([t, 0 * t, 0 * t])
    w = w_d + np.column_stack([err * np.sin(t), err * np.cos(t), 0 * t])
    tau = (3.0 if controller == "sm" else 1.0) * np.sign(np.sin(40 * t))[:, None] * np.ones(3)
    stats = full_rate_stats(t, tau, tau[:, [0, 1, 0, 1]] * 0.1, 1)
    meta = {"scenario": scenario, "controller": controller, "tau_wheel_max": 1.0, "gamma": [1.0, 1.0, 1.0]}
    np.savez(
        path,
        t=t,
        w=w,
        w_d=w_d,
        tau=tau,
        lambda_o=np.zeros((N, 3)),
        lambda_hat=np.zeros((N, 3)),
        transient_s=np.array(0.5),
        meta=np.array(json.dumps(meta)),
        **stats,
    )


def test_scenario_order_by_first_figure():
    sc = {"zigzag": {}, "convex": {"first_figure": 13}, "triangle": {"first_figure": 3}, "alpha": {}}
    assert R.scenario_order(sc) == ["triangle", "convex", "zigzag", "alpha"]


def test_figures_section_scenario_1_first_and_captions_end_with_a_verdict(tmp_path):
    figdir, simdir = tmp_path / "fig", tmp_path / "sim"
    figdir.mkdir()
    simdir.mkdir()
    # the config lists scenario 2 first: the report must still show scenario 1 first
    cfg = {"scenarios": {"convex": {"first_figure": 13}, "triangle": {"first_figure": 3}}}
    png = _tiny_png()
    for sc, first in (("convex", 13), ("triangle", 3)):
        for spec in figure_specs(sc, first):
            (figdir / f"{spec.stem}.png").write_bytes(png)
        # AFHSM's error larger on triangle, smaller on convex
        _npz(simdir / f"{sc}_sm.npz", "sm", sc, 1e-4 if sc == "triangle" else 1e-3)
        _npz(simdir / f"{sc}_afhsm.npz", "afhsm", sc, 1e-3 if sc == "triangle" else 1e-4)
    html = figures_html(cfg, figdir, {}, simdir)
    assert html.index("Scenario 1 (triangle)") < html.index("Scenario 2 (convex)")
    assert html.index("<b>Figure 3.</b>") < html.index("<b>Figure 12.</b>") < html.index("<b>Figure 13.</b>")
    captions = [c.split("</figcaption>")[0] for c in html.split("<figcaption>")[1:]]
    scen = [c for c in captions if "Figure 1." not in c and "Figure 2." not in c]
    assert len(scen) == 22
    for c in scen:
        last = c.rsplit("<b>", 1)[1]
        assert last.startswith(("Agrees", "Disagrees", "Inconclusive", "Not in the paper")), c
    fig7 = next(c for c in scen if "<b>Figure 7.</b>" in c)
    fig17 = next(c for c in scen if "<b>Figure 17.</b>" in c)
    assert "Disagrees with the paper" in fig7 and "Agrees with the paper" in fig17
    fig10 = next(c for c in scen if "<b>Figure 10.</b>" in c)
    assert "Agrees with the paper: AFHSM&#39;s RMS generalised force" in fig10


def test_figure_caption_and_verdict_never_disagree(tmp_path):
    """Fig 14's caption reads the verdict: a tie of rmse_x there is "Inconclusive", whatever the series say."""
    figdir, simdir = tmp_path / "fig", tmp_path / "sim"
    figdir.mkdir()
    simdir.mkdir()
    cfg = {"scenarios": {"triangle": {"first_figure": 3}, "convex": {"first_figure": 13}}}
    for sc, first in (("convex", 13), ("triangle", 3)):
        for spec in figure_specs(sc, first):
            (figdir / f"{spec.stem}.png").write_bytes(_tiny_png())
        _npz(simdir / f"{sc}_sm.npz", "sm", sc, 1e-4)
        _npz(simdir / f"{sc}_afhsm.npz", "afhsm", sc, 3e-4)  # the series: AFHSM 3x above SM

    def metric(name, sm, af, tie):
        r = af / sm
        return {"metric": name, "values": {"sm": sm, "afhsm": af}, "ratio": r, "holds": r < 1, "tie": tie,
                "tie_limit": 0.06, "checks": [{"op": "<"}]}  # fmt: skip

    def verdict(tie):
        m = [metric("rmse_x", 1.3634e-4, 1.4398e-4, tie), metric("rmse_y", 1.458e-4, 3.214e-3, False)]
        return {"claim": "errors-position", "scenario": "convex", "label": "NOT REPRODUCED", "metrics": m}

    for tie, opening in ((True, "Inconclusive"), (False, "Disagrees with the paper")):
        html = figures_html(cfg, figdir, {}, simdir, [verdict(tie)])
        fig14 = html.split('<figure id="fig14">')[1].split("</figcaption>")[0]
        said = fig14.rsplit("<b>", 1)[1]
        assert said.startswith(opening), said
        assert ("tie limit" in said) is tie
        assert "Verdicts of the claims it bears on (paper_check): errors-position: NOT REPRODUCED" in fig14


def test_what_the_paper_says_of_a_figure_is_quoted_from_the_claims_file():
    """Both reports quote the claims file's sentences whose place names the figure (no copy of them in code)."""
    from pathlib import Path

    import yaml

    from afhsm.report.snakemake import scenario_caption
    from afhsm.study.paper.captions import paper_quotes, paper_says

    claims = yaml.safe_load(open(Path(__file__).resolve().parents[1] / "paper_check" / "claims.yaml"))["claims"]
    verdicts = [{"claim": c["id"], "paper": c["paper"]} for c in claims]
    quotes = {q["quote"] for c in claims for q in c["paper"]}
    fig7 = paper_quotes(7, verdicts)
    assert [q["where"] for q in fig7] == ["Sec. 4.3.1 (scenario 1), Figs 7-9"] * 2
    assert all(q["quote"] in quotes for n in range(3, 23) for q in paper_quotes(n, verdicts))
    assert {q["where"] for q in paper_quotes(9, verdicts)} == {
        "Sec. 4.3.1 (scenario 1), Figs 7-9",
        "Sec. 4.3.1 (scenario 1), Figs 3, 6, 9",
    }
    assert paper_quotes(14, verdicts) == [] and "names Figure 14" in paper_says(14, verdicts)
    assert paper_says(None, verdicts) is None and paper_says(7, ()) is None
    spec = figure_specs("triangle", 3)[4]
    rst = scenario_caption(spec, "Caption.", "Agrees.", [], verdicts)
    assert "**The paper says:** " in rst and "In stark contrast, the AFHSM controller maintains" in rst
    wheel = [s for s in figure_specs("triangle", 3) if s.number is None][0]
    assert "The paper says" not in scenario_caption(wheel, "Caption.", "Agrees.", [], verdicts)
