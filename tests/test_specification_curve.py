"""The specification curves: coloured by verdict, y clipped and said so, strips binned, ln stated."""

from __future__ import annotations

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")

from matplotlib.colors import to_hex  # noqa: E402

from afhsm.study.multiverse import specification_curve as SC  # noqa: E402


def _inputs(n=120, seed=0):
    rng = np.random.default_rng(seed)
    choices = ("a.one", "b.two", "c.three")
    design = [{"point": k, **{f"u:{c}": rng.uniform() for c in choices}} for k in range(n)]
    verdicts = []
    for k in range(n):
        y = float(rng.normal(scale=2.0))  # a tail beyond the clip
        status = "inconclusive" if abs(y) < 0.05 else "ok"
        verdicts.append({"claim": "energy", "scenario": "convex", "point": k, "y": y, "status": status,
                         "holds": str(y < 0 and status == "ok")})  # fmt: skip
    sens = [{"claim": "energy", "scenario": "convex", "rank": i + 1, "choice": c} for i, c in enumerate(choices)]
    return verdicts, design, sens


def test_points_are_coloured_by_verdict_and_clipped():
    import matplotlib.pyplot as plt

    verdicts, design, sens = _inputs()
    fig = SC.render(verdicts, design, sens)
    ax = fig.axes[0]
    colours = {}
    for coll in ax.collections:
        label = coll.get_label()
        colours[label.rsplit(" (", 1)[0]] = {to_hex(c) for c in coll.get_facecolors()}
        # every drawn point lies inside the clip
        assert np.all(np.abs(coll.get_offsets()[:, 1]) <= SC.Y_CLIP_PLOT + 1e-12)
    assert colours["holds (reproduced)"] == {SC.MARKS["holds"][1].lower()}
    assert colours["does not hold"] == {SC.MARKS["fails"][1].lower()}
    assert SC.MARKS["holds"][1] != SC.MARKS["fails"][1]
    n_out = sum(abs(float(v["y"])) > SC.Y_CLIP_PLOT for v in verdicts)
    texts = [t.get_text() for t in ax.texts]
    assert any(f"{n_out} beyond ±{SC.Y_CLIP_PLOT:g}" in t for t in texts)
    assert "ln(" in ax.get_ylabel() and f"±{SC.Y_CLIP_PLOT:g}" in ax.get_ylabel()
    # the strip holds BINS columns of means, not one column per point
    strip = fig.axes[1].images[0].get_array()
    assert strip.shape == (3, SC.BINS)
    plt.close(fig)


def test_colour_check_fails_on_a_one_colour_figure(monkeypatch):
    import matplotlib.pyplot as plt

    monkeypatch.setitem(SC.MARKS, "fails", ("^", SC.MARKS["holds"][1], "does not hold"))
    verdicts, design, sens = _inputs()
    fig = SC.render(verdicts, design, sens)
    cols = {to_hex(c) for coll in fig.axes[0].collections for c in coll.get_facecolors()}
    assert SC.MARKS["fails"][1].lower() in cols and len(cols) < 3  # the check above would now fail
    plt.close(fig)


def test_text_is_at_least_8_pt_at_760_px():
    import matplotlib.pyplot as plt
    from matplotlib.text import Text

    verdicts, design, sens = _inputs()
    fig = SC.render(verdicts, design, sens)
    fig.draw_without_rendering()
    scale = 760.0 / (96.0 * fig.get_figwidth())  # shown 760 CSS px wide, 96 px per inch
    sizes = [t.get_fontsize() * scale for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    assert min(sizes) >= 8.0, min(sizes)
    plt.close(fig)
