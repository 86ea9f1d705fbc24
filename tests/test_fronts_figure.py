"""The fronts figures: a panel per error claim with its verdict, the pair x verdict
matrix, readable where the report shows them; the pair shown is the one least favourable to AFHSM."""

import matplotlib.pyplot as plt
import numpy as np

from afhsm.render.style import CONTROLLER_PALETTE
from afhsm.study.fronts import figures as fronts
from tests.test_readability import assert_readable


def _runs():
    rng = np.random.default_rng(1)
    runs = []
    for ctl in ("sm", "afhsm", "sm_tanh", "sta", "ct_lqr"):
        for _ in range(12):
            r = {"scenario": "triangle", "controller": ctl, "status": 0, "half_grid": True}
            r.update({m: float(rng.uniform(0.1, 10.0)) for p in fronts.PANELS for m in p[:2]})
            if ctl == "sta":
                r["rmse_x"] = 1e-7  # far below the others: marked at the edge, not given decades
            runs.append(r)
    return runs


def _dom(verdicts):
    out = []
    for (fm, em, c), (v, ratio) in zip(fronts.PANELS, verdicts, strict=True):
        for k, f in enumerate((ratio, ratio / 2)):
            out.append({"claim": f"{c}/torque-rms", "scenario": "triangle", "error_metric": em, "effort_metric": fm if k == 0 else "energy",
                        "verdict": v if k == 0 else "reproduced", "ratio_max": str(f), "overlap": "0.8",
                        "beyond_high": "sm", "beyond_high_decades": "0.7", "tie_limit": "0.001"})  # fmt: skip
    return out


def test_each_panel_shows_the_least_favourable_pair_and_its_verdict():
    dom = _dom([("resolution_limited", 1.2), ("not_comparable", 0.5), ("not_reproduced", 3.0)])
    picked = fronts.pick_pairs(dom, "triangle")
    assert [p["verdict"] for p in picked] == ["resolution_limited", "not_comparable", "not_reproduced"]
    fig = fronts.render(_runs(), "triangle", None, 0, dom)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any(t.startswith("resolution-limited · ratio 1.2 · overlap 0.80") for t in texts)
    assert any("super-twisting (edge mark): 1e-07" in t for t in texts)  # the baseline beyond the axes
    ylo = fig.axes[0].get_ylim()[0]
    assert ylo > 1e-3  # no decades spent on the one far point
    assert "Position error (RMS, x) (m)" in fig.axes[0].get_title()
    assert_readable(fig, "fronts")
    plt.close(fig)


def test_the_matrix_colours_every_pair_by_verdict_and_is_readable():
    dom = _dom([("reproduced", 0.5), ("not_comparable", 0.5), ("resolution_limited", 3.0)])
    dom += [dict(d, scenario="convex") for d in dom]
    fig = fronts.render_matrix(dom)
    cells = [p for p in fig.axes[0].patches]
    assert len(cells) == len(dom)
    colours = {tuple(round(c, 3) for c in p.get_facecolor()) for p in cells}
    assert len(colours) == 3  # reproduced, not comparable, resolution-limited
    assert_readable(fig, "fronts_matrix")
    plt.close(fig)


def test_the_palette_names_every_controller_of_the_fronts():
    assert {"sm", "afhsm", "sm_tanh", "sta", "sm_int", "ct_lqr"} <= set(CONTROLLER_PALETTE)
    marks = [v["marker"] for v in CONTROLLER_PALETTE.values()]
    assert len(set(marks)) == len(marks)  # a marker each: told apart without colour


def _box_runs():
    """Runs with fronts.box_corners' envelope: every drawn plant between 0.5x and 0.9x of the corner worst."""
    runs = _runs()
    for r in runs:
        r["draws_ok"] = 20
        for m in [m for p in fronts.PANELS for m in p[:2]]:
            r[f"{m}_draws_lo"], r[f"{m}_draws_hi"] = 0.5 * r[m], 0.9 * r[m]
    return runs


def test_the_box_figure_draws_the_drawn_plants_band_behind_the_corner_worst_fronts():
    from matplotlib.collections import PolyCollection

    dom = _dom([("reproduced", 0.5), ("not_reproduced", 2.0), ("reproduced", 0.7)])
    fig = fronts.render(_box_runs(), "triangle", None, 20, dom, box_corners=True, uncertainty=0.6)
    polys = [c for ax in fig.axes[:3] for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(polys) == 6  # SM's and AFHSM's band in each of the 3 panels
    lo, hi = polys[0].get_paths()[0].vertices[:, 1].min(), polys[0].get_paths()[0].vertices[:, 1].max()
    assert 0 < lo < hi
    labels = [t.get_text() for t in fig.axes[-1].get_legend().get_texts()]
    assert "SM: fronts of the 20 drawn plants" in labels and "AFHSM: fronts of the 20 drawn plants" in labels
    assert "8 corners of the ±60 % box" in fig._suptitle.get_text()
    assert_readable(fig, "fronts_box")
    plt.close(fig)
    plain = fronts.render(_box_runs(), "triangle", None, 0, dom)  # without the option: no band
    assert not [c for ax in plain.axes for c in ax.collections if isinstance(c, PolyCollection)]
    plt.close(plain)


def test_a_band_holds_every_drawn_plants_front():
    """Each drawn plant's points lie between the lo and hi envelopes, so its front lies inside the band."""
    from afhsm.study.fronts.runs import pareto, staircase

    rng = np.random.default_rng(3)
    plants = rng.uniform(0.5, 2.0, size=(5, 30, 2))  # 5 plants x 30 settings x (effort, error)
    runs = [{"controller": "sm", "draws_ok": 5, "e_draws_lo": float(plants[:, k, 0].min()),
             "e_draws_hi": float(plants[:, k, 0].max()), "r_draws_lo": float(plants[:, k, 1].min()),
             "r_draws_hi": float(plants[:, k, 1].max())} for k in range(30)]  # fmt: skip
    best, worst = fronts._band(runs, "sm", "e", "r")
    for p in plants:
        f = pareto([tuple(x) for x in p])
        for e in np.linspace(worst[0][0], 2.0, 50):
            assert staircase(best, e) <= staircase(f, e) <= staircase(worst, e)
