"""The fronts figures: a panel per error claim with its verdict, the pair x verdict
matrix, readable where the report shows them; the pair shown is the one least favourable to AFHSM."""

import matplotlib.pyplot as plt
import numpy as np

from afhsm.render import fronts
from afhsm.render.style import CONTROLLER_PALETTE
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
