"""Every figure readable at a glance: the rules of afhsm.render.style, checked on the drawn figures.

* SM and AFHSM differ in colour, grey value and line style wherever both are drawn;
* every text at least MIN_FONT_PT at the size the report shows it; PNGs at 150 dpi or more;
* log and symlog axes tick every decade they show;
* axes fitted to the data, a limit outside the data named rather than stretching the axis.

Built from small synthetic inputs (no simulation).
"""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from matplotlib.colors import to_hex

from afhsm.render import style as S
from afhsm.study.paper import figures as F

from .test_figures import axis_series

SM, AF = S.CONTROLLER_STYLE["sm"]["color"].lower(), S.CONTROLLER_STYLE["afhsm"]["color"].lower()
#: colour-blind-safe maps (no red-green)
SAFE_MAPS = {"viridis", "cividis", "Greys", "afhsm_blue_orange"}


def png_size(path) -> tuple[int, int]:
    """(width, height) in pixels from a PNG's IHDR chunk."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def assert_readable(fig, name: str = "") -> None:
    """Font sizes, decade ticks and SM/AFHSM line styles of one drawn figure."""
    size, text = S.smallest_font(fig)
    assert size >= S.MIN_FONT_PT - 1e-9, f"{name}: text {text!r} at {size:.2f} pt in the report"
    for k, ax in enumerate(fig.axes):
        for which, axis, scale in (("x", ax.xaxis, ax.get_xscale()), ("y", ax.yaxis, ax.get_yscale())):
            if scale not in ("log", "symlog"):
                continue
            lo, hi = sorted(ax.get_xlim() if which == "x" else ax.get_ylim())
            ticks = np.concatenate([axis.get_majorticklocs(), axis.get_minorticklocs()])
            if scale == "symlog":
                lt = axis.get_transform().linthresh
                decades = [s * 10.0**e for s in (1, -1) for e in range(-30, 30) if lt <= 10.0**e]
            else:
                decades = [10.0**e for e in range(-30, 30)]
            for v in decades:
                if lo <= v <= hi:
                    assert np.any(np.isclose(ticks, v, rtol=1e-9)), f"{name} axes {k} {which}: no tick at {v:g}"
            if scale == "symlog":
                labelled = [t for t in axis.get_majorticklocs() if lo <= t <= hi]
                assert max(labelled) >= 0.4 * hi, f"{name} axes {k} {which}: no labelled tick near the top {hi:g}"
        for im in ax.get_images():
            assert im.get_cmap().name in SAFE_MAPS, f"{name} axes {k}: colour map {im.get_cmap().name}"
        lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 1]
        sm = [ln for ln in lines if to_hex(ln.get_color()) == SM]
        af = [ln for ln in lines if to_hex(ln.get_color()) == AF]
        for a in sm:
            for b in af:
                if a.get_linestyle() == b.get_linestyle() == "None":  # markers only: the markers differ
                    assert a.get_marker() != b.get_marker(), f"{name} axes {k}: SM and AFHSM share a marker"
                else:
                    assert a.get_linestyle() != b.get_linestyle(), f"{name} axes {k}: SM and AFHSM share a line style"


def test_controller_styles_differ_in_colour_grey_line_and_marker():
    sm, af = S.CONTROLLER_STYLE["sm"], S.CONTROLLER_STYLE["afhsm"]
    assert sm["color"] != af["color"] and sm["ls"] != af["ls"] and sm["marker"] != af["marker"]
    assert abs(F.grey_value(sm["color"]) - F.grey_value(af["color"])) >= 0.2
    assert S.DPI >= 150


def test_decade_ticks_label_the_partial_top_decade():
    """The symlog axis of Fig 19: linear within 10 mdeg, data up to 20: a labelled tick at 20."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.plot([0, 1], [-3, 22])
    ax.set_yscale("symlog", linthresh=10)
    ax.set_ylim(-16, 24)
    S.decade_ticks(ax.yaxis, -16, 24, linthresh=10)
    assert list(ax.get_yticks()) == [-10, 0, 10, 20]
    ax.set_yscale("log")
    ax.set_ylim(2e-7, 3e-1)
    S.decade_ticks(ax.yaxis, 2e-7, 3e-1)
    majors = list(ax.yaxis.get_majorticklocs())  # every decade, and the 0.2 of the partial top one
    assert [round(math.log10(v)) for v in majors[:-1]] == list(range(-6, 0)) and majors[-1] == pytest.approx(0.2)
    # labels too close for the axis are thinned, the decades kept
    from afhsm.render.style import _thinned

    assert _thinned(ax.yaxis, [0.1, 0.11, 0.2], 2e-7, 3e-1, None) == [0.1, 0.2]
    ax.set_ylim(0.02, 0.5)
    S.decade_ticks(ax.yaxis, 0.02, 0.5)
    assert list(ax.yaxis.get_majorticklocs()) == pytest.approx([0.02, 0.05, 0.1, 0.2, 0.5])
    assert_readable(fig, "decades")


def test_report_scale_and_smallest_font():
    from matplotlib.figure import Figure

    assert S.report_scale(Figure(figsize=(5, 4))) == pytest.approx(150 / 96)
    wide = Figure(figsize=(16, 4))
    assert S.report_scale(wide) == pytest.approx(S.REPORT_WIDTH_PX / (96 * 16))
    wide.text(0.5, 0.5, "ten points", fontsize=10)
    assert S.smallest_font(wide)[0] == pytest.approx(10 * S.REPORT_WIDTH_PX / (96 * 16))
    # at a measured width: 480 CSS px of a 10 in figure show its 10 pt text at 5 pt
    assert S.smallest_font(wide, shown_px=480)[0] == pytest.approx(10 * 480 / (96 * 16))
    # the figures' own width shows its text at its own size in the 800 px column, a wider one does not
    assert S.report_scale(Figure(figsize=(S.FIG_WIDTH_IN, 4))) >= 1.0
    assert S.report_scale(Figure(figsize=(S.FIG_WIDTH_IN + 0.2, 4))) < 1.0
    with pytest.raises(ValueError, match="shown_px"):
        S.report_scale(wide, shown_px=0)


# ----------------------------------------------------------------------------- paper Figs 1 and 2 (diagrams)


def _drawn_texts(fig):
    """The visible, non-empty texts of ``fig`` drawn on its canvas, with their extents (display px)."""
    from matplotlib.text import Text

    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = [
        t
        for t in fig.findobj(Text)
        if t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible())
    ]
    return [(t, t.get_window_extent(renderer)) for t in texts]


def overlapping_texts(fig) -> list[tuple[str, str]]:
    """Pairs of visible, non-empty texts of ``fig`` whose bounding boxes overlap (or touch)."""
    drawn = _drawn_texts(fig)
    return [
        (a.get_text(), b.get_text()) for i, (a, ea) in enumerate(drawn) for b, eb in drawn[i + 1 :] if ea.overlaps(eb)
    ]


def texts_off_their_boxes(fig) -> list[str]:
    """Texts that leave the rounded box (FancyBboxPatch) they are anchored in, or lie on one they are not."""
    from matplotlib.patches import FancyBboxPatch

    renderer = fig.canvas.get_renderer()
    bad = []
    for t, e in _drawn_texts(fig):
        if t.axes is None:
            continue
        anchor = t.axes.transData.transform(t.get_position())
        for p in t.axes.patches:
            if not isinstance(p, FancyBboxPatch):
                continue
            box = p.get_window_extent(renderer)
            if box.contains(*anchor):
                inside = box.x0 < e.x0 and e.x1 < box.x1 and box.y0 < e.y0 and e.y1 < box.y1
                if not inside:
                    bad.append(f"{t.get_text()!r} leaves its box")
            elif box.overlaps(e):
                bad.append(f"{t.get_text()!r} lies on a box")
    return bad


def test_text_checks_catch_overlaps():
    """The two checks below fail on a figure that has the defect: they are not vacuous."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyBboxPatch

    fig = Figure(figsize=(4, 3), dpi=S.DPI)
    FigureCanvasAgg(fig)
    fig.text(0.1, 0.5, "first label", fontsize=10)
    fig.text(0.2, 0.52, "second label", fontsize=10)  # on top of the first
    fig.text(0.1, 0.1, "far away", fontsize=10)
    assert overlapping_texts(fig) == [("first label", "second label")]
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, 4)
    ax.set_ylim(0, 3)
    ax.set_axis_off()
    ax.add_patch(FancyBboxPatch((2.0, 2.0), 1.0, 0.5, boxstyle="round,pad=0"))
    ax.text(2.5, 2.25, "a block title far too long for it", ha="center", va="center", fontsize=10)
    ax.text(1.9, 2.25, "wire", ha="right", va="center", fontsize=10)  # beside the box: fine
    ax.text(2.0, 1.9, "on the edge", ha="center", va="bottom", fontsize=10)
    assert texts_off_their_boxes(fig) == [
        "'a block title far too long for it' leaves its box",
        "'on the edge' lies on a box",
    ]


def test_diagrams_are_readable_in_the_report():
    """Figs 1 and 2 (afhsm.study.paper.diagrams): every text at least MIN_FONT_PT at the report's size; in
    Fig 2's block diagram no two texts overlap and every text stays inside its block, off the others
    (Fig 2 was 16 in wide, shown at 0.75 in the report: 6.4 pt notes)."""
    from afhsm.study.paper import diagrams as D

    with S.style_context():  # drawn as save_diagrams draws them
        fig1, fig2 = D.draw_robot_geometry(), D.draw_architecture()
        assert_readable(fig1, "fig01")
        assert overlapping_texts(fig2) == []
        assert texts_off_their_boxes(fig2) == []
        assert_readable(fig2, "fig02")  # 7.9 in wide, the 800 px window's column (was 11.9: 5.7 pt at 800 px)


@pytest.fixture(scope="module")
def scenario_data():
    import json

    out = {}
    for c, e in (("sm", 2e-4), ("afhsm", 3e-2)):
        s = axis_series(c, err_scale=e)
        out[c] = {k: (json.loads(str(v)) if k == "meta" else np.asarray(v)) for k, v in s.items()}
        out[c]["path"] = "synthetic"
    return out


@pytest.mark.parametrize("offset", range(11))
def test_scenario_figures_are_readable(scenario_data, offset):
    spec = F.figure_specs("convex", 13)[offset]
    fig = F.render_figure(spec, scenario_data, waypoints=None)
    assert fig.dpi >= 150
    assert_readable(fig, spec.stem)


def test_scenario_pngs_are_150_dpi(tmp_path):
    from .test_figures import _write

    npz = {c: _write(tmp_path / f"triangle_{c}.npz", axis_series(c)) for c in ("sm", "afhsm")}
    written = F.make_scenario_figures("triangle", npz, tmp_path / "out", 3, ("png",), waypoints=[])
    for p in written:
        w, _h = png_size(p)
        spec = next(s for s in F.figure_specs("triangle", 3) if s.stem == p.stem)
        size = {"pose": F.FIGSIZE_POSE, "error": F.FIGSIZE_ERROR, "tau": F.FIGSIZE_TAU, "wheel": F.FIGSIZE_WHEEL}
        assert w == round(size.get(spec.kind, F.FIGSIZE)[0] * S.DPI), p.name


def test_pose_figures_zoom_where_the_controllers_differ(scenario_data):
    """Fig 6's defect: the largest |e| was the initial transient, so there was no zoom.  The zoom now
    targets the largest deviation once settled, and the main panel is fitted to the data."""
    for offset in (1, 2, 3):
        spec = F.figure_specs("triangle", 3)[offset]
        fig = F.render_figure(spec, scenario_data)
        ax = fig.axes[0]
        lo, hi = ax.get_ylim()
        j = F.AXIS_INDEX[spec.axis]
        vals = np.concatenate([d["w"][:, j] for d in scenario_data.values()])
        vals = np.degrees(vals) if spec.axis == "theta" else vals
        assert hi - lo <= 1.15 * np.ptp(vals), spec.stem
        assert len(fig.axes) == 2 and fig.axes[1].get_title().startswith("zoom"), spec.stem


def test_torque_means_thin_dark_on_top_of_wide_light(scenario_data):
    """Figs 10-12 / 20-22: AFHSM's mean was hidden under SM's; now SM's thin dashed mean lies on
    AFHSM's wider solid one, so both show where they coincide."""
    fig = F.render_figure(F.figure_specs("triangle", 3)[7], scenario_data)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    sm, af = lines[f"SM {F.MEAN_WINDOW_S:g} s mean"], lines[f"AFHSM {F.MEAN_WINDOW_S:g} s mean"]
    assert sm.get_zorder() > af.get_zorder() and sm.get_linewidth() < af.get_linewidth()
    assert sm.get_linestyle() != af.get_linestyle()
    assert sm.get_marker() != af.get_marker()


# ----------------------------------------------------------------------------- robustness figures


def _cfg():
    return {
        "scenarios": {"convex": {"first_figure": 13}, "triangle": {"first_figure": 3}},
        "uncertainty": 0.6,
        "control": {"adaptation_rate": 2.0, "membership_scaling": "none"},
    }


KINDS = {
    "errors-position": "claim",
    "energy": "claim",
    "bounded-position": "consistency",
    "bounded-heading": "consistency",
}


def test_hold_fractions_split_claims_from_checks_and_list_the_flat_ones(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from afhsm.study.robustness import figures as RF

    agg = []
    for lv, u in enumerate((0.0, 0.3, 0.6)):
        for sc in ("convex", "triangle"):
            for claim, f in (("errors-position", 0.5 - 0.1 * lv), ("energy", 1.0), ("bounded-position", 1.0),
                             ("bounded-heading", 1.0 if sc == "convex" else 0.9)):  # fmt: skip
                agg.append({"level": lv, "u": u, "claim": claim, "scenario": sc, "holds": 40 * f, "valid_draws": 40,
                            "draws": 40, "fraction": f, "ci_low": max(f - 0.1, 0), "ci_high": min(f + 0.1, 1)})  # fmt: skip
    figs = []
    monkeypatch.setattr(RF, "_save", lambda fig, path: figs.append(fig) or path)
    RF.hold_figure(agg, _cfg(), tmp_path / "h.png", KINDS)
    fig = figs[0]
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["errors-position", "bounded-heading"]  # the flat ones are not drawn
    texts = " ".join(t.get_text() for t in fig.texts).replace("\n", " ")  # the notes wrap at the column
    assert "Comparative claims (AFHSM against SM)" in texts and "Consistency checks (limits, not claims)" in texts
    assert "Comparative claims holding in every valid draw" in texts and ": energy (" in texts
    assert "Consistency checks holding in every valid draw" in texts and ": bounded-position (" in texts
    # one line per scenario, scenario 1 (triangle) first, told apart by line style as well as colour
    lines = [ln for ln in fig.axes[0].get_lines() if len(ln.get_xdata()) > 1]
    assert lines[0].get_linestyle() != lines[1].get_linestyle()
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["triangle", "convex"]
    assert_readable(fig, "hold_fractions")
    plt.close(fig)


def _gain_rows():
    rows = []
    for grid, xk, yk in (("afhsm_gamma_x_eta", "afhsm_gamma_scale", "eta"),
                         ("sm_gamma_x_afhsm_gamma", "afhsm_gamma_scale", "sm_gamma_scale")):  # fmt: skip
        for x in (0.25, 0.5, 1, 2, 4):
            for y in (0.5, 2, 8, 32, 128):
                for sc in ("convex", "triangle"):
                    r = {"grid": grid, "scenario": sc, xk: x, yk: y, "diverged": "False",
                         "rmse_pos_ratio": 200.0 / (x * y), "energy_ratio": 0.3 * x}  # fmt: skip
                    if grid == "afhsm_gamma_x_eta":
                        r.setdefault("sm_gamma_scale", 1.0)
                    else:
                        r.setdefault("eta", 2.0)
                    for c in KINDS:  # every claim fails somewhere: the longest cell labels
                        r[f"holds:{c}"] = int(x * y > 4)
                    rows.append(r)
    return rows


def test_gain_maps_are_colour_blind_safe_and_their_labels_fit_the_cells(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from afhsm.study.robustness import figures as RF

    figs = []
    monkeypatch.setattr(RF, "_save", lambda fig, path: figs.append(fig) or path)
    RF.gain_map_figure(_gain_rows(), _cfg(), tmp_path / "g.png")
    RF.claim_map_figure(_gain_rows(), _cfg(), tmp_path / "c.png", KINDS)
    for fig, name in zip(figs, ("gainmap", "gainmap_claims"), strict=True):
        assert_readable(fig, name)
        renderer = fig.canvas.get_renderer()
        for ax in fig.axes:
            if not ax.get_images():
                continue
            im = ax.get_images()[0]
            ny, nx = im.get_array().shape
            box = ax.get_window_extent(renderer)
            for t in ax.texts:  # every cell label inside its cell
                ext = t.get_window_extent(renderer)
                assert ext.width <= box.width / nx and ext.height <= box.height / ny, (name, t.get_text())
                cell = im.get_cmap()(im.norm(im.get_array()[round(t.get_position()[1]), round(t.get_position()[0])]))
                if not np.ma.is_masked(im.get_array()[round(t.get_position()[1]), round(t.get_position()[0])]):
                    luma = 0.299 * cell[0] + 0.587 * cell[1] + 0.114 * cell[2]
                    assert (t.get_color() == "white") == (luma <= 0.5), (name, t.get_text())
        plt.close(fig)
    # the claims map counts the comparative claims only and names the failing checks
    claims_fig = figs[1]
    assert "2/2" in [t.get_text() for t in claims_fig.axes[0].texts]
    assert any("−Bpos" in t.get_text() for t in claims_fig.axes[0].texts)


def test_theory_figure_draws_v_envelopes_fitted_to_the_data(tmp_path, monkeypatch):
    """SM's V chatters over decades and starts at 1e-29: the panel shows 0.5 s maxima, a few decades."""
    import json

    import matplotlib.pyplot as plt

    from afhsm.study.robustness import figures as RF

    t = np.arange(2000) * 0.01
    for sc in ("convex", "triangle"):
        for ctl in ("sm", "afhsm"):
            if ctl == "sm":
                V = np.where(np.arange(t.size) % 2 == 0, 1e-7, 1e-5)
                V[0] = 1e-29
            else:
                V = 0.3 + 0.1 * np.exp(-t)
            np.savez(tmp_path / f"{sc}_{ctl}.npz", t=t, V=V, e_d=0.1 + 0.05 * np.abs(np.sin(t))[:, None] * np.ones(3),
                     meta=np.array(json.dumps({"gamma": [0.3, 0.3, 2.0]})))  # fmt: skip
    figs = []
    monkeypatch.setattr(RF, "_save", lambda fig, path: figs.append(fig) or path)
    RF.theory_figure(_cfg(), tmp_path, tmp_path / "theory.png")
    fig = figs[0]
    for ax in fig.axes[::2]:  # the V panels
        lo, hi = ax.get_ylim()
        assert lo >= 1e-6 and math.log10(hi / lo) <= 6, (lo, hi)
        styles = {to_hex(ln.get_color()): ln.get_linestyle() for ln in ax.get_lines()}
        assert styles[SM] != styles[AF]
    assert_readable(fig, "theory")
    plt.close(fig)


# ----------------------------------------------------------------------------- multiverse sensitivity


def test_sensitivity_figure_shows_the_signed_mean_at_150_dpi(tmp_path):
    """The figure was 90 dpi with 6-7 pt labels and only the unsigned mu*; now the signed mu is drawn,
    its sign as the marker's direction, at 150 dpi and 8 pt or more. Its 14 panels at 11.5 in showed
    at 5.9 pt in the 800 px window's column: now one figure per scenario, FIG_WIDTH_IN wide,
    the first at sensitivity.png, long choice names broken after their group, whole."""
    import csv

    import matplotlib.pyplot as plt

    from afhsm.study.multiverse import figures as MR

    choices = [f"group.choice_{k}" for k in range(9)]
    choices.insert(2, "control.membership_input_scale")  # in the top 8
    sens, holds = [], []
    # three panels in one scenario (the legend in the spare slot), four in the other (legend above)
    for claim, scenarios in (("errors-position", ("triangle", "convex")), ("energy", ("triangle", "convex")),
                             ("smoothness", ("triangle", "convex")), ("torque-rms", ("convex",))):  # fmt: skip
        for sc in scenarios:
            holds.append({"claim": claim, "scenario": sc, "fraction": 0.4, "ci_low": 0.3, "ci_high": 0.5})
            for rank, c in enumerate(choices, 1):
                mu = (-1) ** rank * 1.0 / rank
                sens.append({"claim": claim, "scenario": sc, "method": "morris", "rank": rank, "choice": c, "mu": mu,
                             "mu_star": 1.2 / rank, "mu_star_conf": 0.2, "sigma": 1.5 / rank})  # fmt: skip
    for name, rows in (("sensitivity.csv", sens), ("hold_fractions.csv", holds)):
        with open(tmp_path / name, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    parts = MR.plot_sensitivity(tmp_path, tmp_path / "sensitivity.png")
    assert parts == [tmp_path / "sensitivity.png", tmp_path / "sensitivity_convex.png"]  # first scenario first
    for p in parts:
        assert png_size(p)[0] == round(S.FIG_WIDTH_IN * S.DPI)  # shown at its own size in the 763 px column
        assert p.with_name(p.stem + ".data.json").is_file()  # the figure data, as every figure's
    rows = MR._rows(tmp_path / "sensitivity.csv")
    every = {(h["claim"], h["scenario"]): h for h in MR._rows(tmp_path / "hold_fractions.csv")}
    for scenario, n_panels in (("triangle", 3), ("convex", 4)):
        fig = MR._sensitivity_figure(plt, rows, {k: h for k, h in every.items() if k[1] == scenario})
        assert_readable(fig, f"sensitivity {scenario}")
        panels = [ax for ax in fig.axes if ax.axison]
        assert len(panels) == n_panels
        ticks = [t.get_text() for t in panels[0].get_yticklabels()]
        assert "control.\nmembership_input_scale" in ticks  # broken after the group, the name whole
        assert "group.choice_1" in ticks  # a short name on one line
        legend = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
        assert len(legend) == 1 and len(legend[0].get_texts()) == 4
        renderer = fig.canvas.get_renderer()  # no label or legend entry cut at the figure's edge
        for a in fig.axes:
            box = a.get_tightbbox(renderer).transformed(fig.dpi_scale_trans.inverted())
            assert box.x0 >= -1e-6 and box.x1 <= S.FIG_WIDTH_IN + 1e-6, (a.get_title(), box)
        ax = panels[0]
        marks = {ln.get_marker(): ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_marker() in ("<", ">")}
        assert marks["<"] < 0 < marks[">"]  # the direction of each effect is drawn
        assert any(ln.get_xdata()[0] == 0 for ln in ax.get_lines() if ln.get_linestyle() == "-")  # the zero line
        # the check can fail: the same figure at the former 11.5 in shows its text under 8 pt
        fig.set_size_inches(11.5, fig.get_figheight())
        assert S.smallest_font(fig)[0] < S.MIN_FONT_PT
        plt.close(fig)
    assert (
        MR._tick_name("friction.f") == "friction.f"
        and MR._tick_name("no_group_but_long_name") == "no_group_but_long_name"
    )


# ----------------------------------------------------------------------------- estimator


def test_estimator_figure_legends_and_lines(tmp_path):
    import matplotlib.pyplot as plt

    from afhsm.study.estimator import figures as ER

    t = np.arange(500) * 0.01
    one = {
        "t": t,
        "lambda_o_min": np.column_stack([np.sin(t) - 0.5] * 3),
        "lambda_o_max": np.column_stack([np.sin(t) + 0.5] * 3),
        "lambda_o_mov": np.column_stack([np.sin(t)] * 3),
        "lambda_hat": np.column_stack([0.01 * t] * 3),
        "gap_max": np.column_stack([np.abs(np.sin(t))] * 3),
        "gamma": np.array([0.9, 0.9, 2.0]),
        "integral": np.column_stack([0.01 * t] * 3),
    }
    data = {"afhsm/none": one, "afhsm/error_scale": {**one, "lambda_hat": one["lambda_hat"] * 1.1}}
    meta = {"scenario": "triangle", "moving_mean_s": 0.5, "labels": list(data),
            "intervals": [{"controller": "afhsm/none", "axis": "x", "t0": 1.5, "t1": 1.6}]}  # fmt: skip
    fig = ER._draw_estimator_figure(plt, meta, data)
    assert_readable(fig, "estimator")
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert len(legends) == 2 and all(t.get_fontsize() >= 8.5 for lg in legends for t in lg.get_texts())
    for ax in fig.axes:  # the two memberships differ in colour and line style, the thinner on top
        a, b = (
            [ln for ln in ax.get_lines() if to_hex(ln.get_color()) == ER._VARIANT[k]["color"].lower()]
            for k in ("afhsm/none", "afhsm/error_scale")
        )
        assert a and b and a[0].get_linestyle() != b[0].get_linestyle()
        assert a[0].get_linewidth() > b[0].get_linewidth() and a[0].get_zorder() < b[0].get_zorder()
    plt.close(fig)


# ----------------------------------------------------------------------------- control rate, fronts, specification curves


def test_control_rate_figure_is_readable():
    import re

    import matplotlib.pyplot as plt

    from afhsm.study.control_rate import figures as control_rate
    from afhsm.study.control_rate.runs import METRICS

    rows = []
    for sc in ("convex", "triangle"):
        for ctl, k in (("sm", 1.0), ("afhsm", 0.3)):
            for rate in (250.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0):
                r = {"scenario": sc, "controller": ctl, "rate_hz": rate, "dt": 1 / rate}
                r.update({m: 1e-4 * (1000 / rate) ** k * (1 + i) for i, m in enumerate(METRICS)})
                rows.append(r)
    fig = control_rate.render(rows, 1000.0)
    assert_readable(fig, "control_rate")
    titles = [ax.get_title() for ax in fig.axes]
    plain = [re.sub(r"\$[^$]*\$", "", t) for t in titles]  # outside mathtext: no raw underscores
    assert "convex: RMS x error" in titles and not any("_" in t for t in plain)  # words, not code names
    plt.close(fig)


def test_fronts_and_specification_curves_are_readable():
    import matplotlib.pyplot as plt

    from afhsm.study.fronts import figures as fronts
    from afhsm.study.multiverse import specification_curve

    rng = np.random.default_rng(0)
    runs = []
    for ctl in ("sm", "afhsm", "sm_tanh", "sta", "ct_lqr"):
        for _ in range(12):
            r = {"scenario": "triangle", "controller": ctl, "status": 0}
            r.update({m: float(rng.uniform(0.1, 10.0)) for p in fronts.PANELS for m in p[:2]})
            runs.append(r)
    fig = fronts.render(runs, "triangle")
    assert_readable(fig, "fronts")
    plt.close(fig)

    verdicts, design, sens = [], [], []
    choices = ("a.one", "b.two", "c.three")
    for k in range(60):
        design.append({"point": k, **{f"u:{c}": rng.uniform() for c in choices}})
        for claim in ("errors-position", "energy"):
            y = float(rng.normal())
            verdicts.append({"claim": claim, "scenario": "convex", "point": k, "y": y, "status": "ok",
                             "holds": str(y < 0)})  # fmt: skip
    for claim in ("errors-position", "energy"):
        sens += [{"claim": claim, "scenario": "convex", "rank": i + 1, "choice": c} for i, c in enumerate(choices)]
    fig = specification_curve.render(verdicts, design, sens)
    assert_readable(fig, "specification_curve")
    plt.close(fig)


def test_one_style_file_for_every_renderer_over_any_user_style():
    """Every figure takes its rcParams from the one style file (afhsm.render.style.STYLE_FILE), over
    matplotlib's default: a reader's own matplotlib settings do not reach it, and no renderer sets
    rcParams of its own."""
    import re
    from pathlib import Path

    import matplotlib as mpl

    assert S.STYLE_FILE.is_file() and S.STYLE_FILE.suffix == ".mplstyle"
    written = mpl.rc_params_from_file(str(S.STYLE_FILE), use_default_template=False)
    with mpl.rc_context({"font.size": 31.0, "lines.linewidth": 7.0, "axes.titlesize": 3.0}):
        with S.style_context():
            for key, value in written.items():
                assert mpl.rcParams[key] == value, key
            assert mpl.rcParams["lines.linewidth"] == mpl.rcParamsDefault["lines.linewidth"]
    render = Path(S.__file__).parent
    own = [
        p.name
        for p in render.rglob("*.py")
        if p.name != "style.py" and re.search(r"rc_context\(|rcParams\[|style\.use\(", p.read_text())
    ]
    assert not own, f"renderers setting matplotlib style themselves: {own}"


# ----------------------------------------------------------------------------- the column Chromium shows

#: the report's figures the browser test draws, from the synthetic inputs above: one of each kind
#: and every figure the readability review listed that is drawn in afhsm.render (the fronts and the
#: specification curve are tested with their renderers)
_COLUMN_FIGURES = ("fig01", "fig02", "fig03", "fig04", "fig07", "fig10", "wheel", "gainmap", "gainmap_claims",
                   "hold_fractions", "theory", "estimator", "control_rate")  # fmt: skip


def _column_figures(tmp_path, scenario_data, monkeypatch) -> dict:
    """``{name: Figure}`` of :data:`_COLUMN_FIGURES`, drawn as their renderers draw them."""
    import matplotlib.pyplot as plt

    from afhsm.study.control_rate import figures as control_rate
    from afhsm.study.control_rate.runs import METRICS
    from afhsm.study.estimator import figures as ER
    from afhsm.study.paper import diagrams as D
    from afhsm.study.robustness import figures as RF

    out = {}
    with S.style_context():
        out["fig01"], out["fig02"] = D.draw_robot_geometry(), D.draw_architecture()
    specs = F.figure_specs("triangle", 3)
    for name, spec in zip(("fig03", "fig04", "fig07", "fig10", "wheel"), (specs[0], specs[1], specs[4], specs[7], specs[10]), strict=True):  # fmt: skip
        out[name] = F.render_figure(spec, scenario_data, waypoints=None)
    saved = []
    monkeypatch.setattr(RF, "_save", lambda fig, path: saved.append(fig) or path)
    RF.gain_map_figure(_gain_rows(), _cfg(), tmp_path / "g.png")
    RF.claim_map_figure(_gain_rows(), _cfg(), tmp_path / "c.png", KINDS)
    agg = [{"level": lv, "u": u, "claim": c, "scenario": sc, "holds": 20, "valid_draws": 40, "draws": 40,
            "fraction": 0.5, "ci_low": 0.4, "ci_high": 0.6}
           for lv, u in enumerate((0.0, 0.6)) for sc in ("convex", "triangle") for c in KINDS]  # fmt: skip
    RF.hold_figure(agg, _cfg(), tmp_path / "h.png", KINDS)
    t = np.arange(2000) * 0.01
    for sc in ("convex", "triangle"):
        for ctl in ("sm", "afhsm"):
            np.savez(tmp_path / f"{sc}_{ctl}.npz", t=t, V=1e-3 + 0.1 * np.exp(-t), e_d=0.1 + 0.0 * t[:, None] * np.ones(3),
                     meta=np.array('{"gamma": [0.3, 0.3, 2.0]}'))  # fmt: skip
    RF.theory_figure(_cfg(), tmp_path, tmp_path / "theory.png")
    out.update(zip(("gainmap", "gainmap_claims", "hold_fractions", "theory"), saved, strict=True))
    one = {"t": t[:500], "gamma": np.array([0.9, 0.9, 2.0]),
           **{k: np.column_stack([np.sin(t[:500])] * 3) for k in ("lambda_o_min", "lambda_o_max", "lambda_o_mov", "lambda_hat", "gap_max", "integral")}}  # fmt: skip
    meta = {
        "scenario": "triangle",
        "moving_mean_s": 0.5,
        "labels": ["afhsm/none", "afhsm/error_scale"],
        "intervals": [],
    }
    with S.style_context():
        out["estimator"] = ER._draw_estimator_figure(plt, meta, {"afhsm/none": one, "afhsm/error_scale": one})
    rows = [{"scenario": sc, "controller": c, "rate_hz": r, "dt": 1 / r, **{m: 1e-3 * (1 + i) * 1000 / r for i, m in enumerate(METRICS)}}
            for sc in ("convex", "triangle") for c in ("sm", "afhsm") for r in (500.0, 1000.0, 2000.0)]  # fmt: skip
    out["control_rate"] = control_rate.render(rows, 1000.0)
    return out


def _shown_widths(html_path, width: int) -> dict:
    """``{alt: displayed width in CSS px}`` of every <img> of the page, in Chromium at ``width`` px
    (Debian's chromium through Playwright, as benchmarks/measure_report.py drives it)."""
    import importlib.util
    import shutil
    from pathlib import Path

    pw = pytest.importorskip("playwright.sync_api")
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("chromium is not installed (apt-get install chromium)")
    spec = importlib.util.spec_from_file_location(
        "measure_report", Path(__file__).parents[1] / "benchmarks" / "measure_report.py"
    )
    mr = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mr)
    with pw.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=mr.ARGS)
        page = browser.new_page(viewport={"width": width, "height": mr.HEIGHT})
        page.goto(Path(html_path).as_uri(), wait_until="load")
        shown = page.evaluate("() => Object.fromEntries(Array.from(document.images).map("
                              "i => [i.alt, i.getBoundingClientRect().width]))")  # fmt: skip
        browser.close()
    return shown


#: figures still under MIN_FONT_PT at 800 px, named so that the test fails when one is fixed (or
#: another breaks); none since Fig 2 is drawn 7.9 in wide (it was 11.9 in: 5.7 pt at 763 px)
_NOT_YET_READABLE: set = set()


#: the page of the report that holds figures: its stylesheet, a figure in the flow and one in a
#: collapsed section opened (robustness, estimator ... are <details class="section">)
_PAGE = """{% from "macros.html.j2" import figure with context %}<!DOCTYPE html><html lang="en"><head>
<meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1"><style>
{% include "report.css" %}</style></head><body id="top"><h1>figures</h1>
{% for f in flow %}{% call figure(f, id=f.alt) %}<b>{{ f.alt }}</b>{% endcall %}{% endfor %}
<details class="section" open><summary><h2 id="robustness">Robustness</h2></summary>
{% for f in folded %}{% call figure(f) %}<b>{{ f.alt }}</b>{% endcall %}{% endfor %}</details></body></html>"""


@pytest.mark.slow
def test_figure_text_in_chromium_at_800_px(tmp_path, scenario_data, monkeypatch):
    """Every figure's smallest text at least MIN_FONT_PT at the width Chromium shows its image in an
    800 px window (the report's stylesheet and figure markup), computed from the figure's own text
    sizes and width: size * shown px / (96 px/in * figure width).  Shown able to fail: a figure of
    the old 11.5 in with 8 pt text, in the same page, measures under 8 pt.  The measured column is
    the REPORT_WIDTH_PX the fast tests above assume."""
    import matplotlib.pyplot as plt

    from afhsm.render.embed import report_image
    from afhsm.render.html import environment

    figs = _column_figures(tmp_path, scenario_data, monkeypatch)
    with S.style_context():  # the defect the test must catch: 11.5 in, 8 pt
        wide = plt.figure(figsize=(11.5, 4))
        wide.add_subplot().set_title("eight points", fontsize=8)
    figs["too_wide"] = wide
    images = {}
    for name, fig in figs.items():
        S.save_atomic(fig, tmp_path / f"{name}.png", "png")
        images[name] = report_image(tmp_path / f"{name}.png", alt=name)
    folded = {"gainmap", "gainmap_claims", "hold_fractions", "theory", "estimator", "too_wide"}
    html = (
        environment()
        .from_string(_PAGE)
        .render(
            flow=[v for k, v in images.items() if k not in folded], folded=[v for k, v in images.items() if k in folded]
        )
    )
    (tmp_path / "page.html").write_text(html, encoding="utf-8")
    shown = _shown_widths(tmp_path / "page.html", 800)
    assert set(shown) == set(figs)
    sizes = {name: S.smallest_font(fig, shown_px=shown[name]) for name, fig in figs.items()}
    report = ", ".join(f"{n} {s:.2f} pt at {shown[n]:.0f} px" for n, (s, _t) in sizes.items())
    assert sizes.pop("too_wide")[0] < S.MIN_FONT_PT, report  # the check can fail
    small = {n: (round(s, 2), t) for n, (s, t) in sizes.items() if s < S.MIN_FONT_PT - 1e-9}
    assert set(small) == _NOT_YET_READABLE, f"text under {S.MIN_FONT_PT} pt at 800 px: {small} ({report})"
    # the column: a wide figure fills it, and the constant of the fast tests is not wider
    assert max(shown.values()) == pytest.approx(S.REPORT_WIDTH_PX, abs=1.0), shown
    for fig in figs.values():
        plt.close(fig)


def test_short_log_axes_are_labelled_plainly():
    """Within one decade with no 1-2-3-5 inside, Matplotlib labels a log axis "2×10⁰", "3×10⁰":
    decade_ticks labels a few round values plainly instead."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.plot([0, 1], [1.6, 4.4])
    ax.set_yscale("log")
    ax.set_ylim(1.6, 4.4)
    fig.draw_without_rendering()
    before = [t.get_text() for t in ax.get_yticklabels(minor=True) + ax.get_yticklabels() if t.get_text()]
    assert any("times" in t for t in before), before  # the defect, as Matplotlib draws it
    S.decade_ticks(ax.yaxis, 1.6, 4.4)
    fig.draw_without_rendering()
    after = [t.get_text() for t in ax.get_yticklabels(minor=True) + ax.get_yticklabels() if t.get_text()]
    assert len(after) >= 2 and not any("times" in t or "10^" in t for t in after), after
