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

from afhsm.render import figures as F
from afhsm.render import style as S

from .test_figures import _series

SM, AF = S.CONTROLLER_STYLE["sm"]["color"].lower(), S.CONTROLLER_STYLE["afhsm"]["color"].lower()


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
        lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 1]
        sm = [ln for ln in lines if to_hex(ln.get_color()) == SM]
        af = [ln for ln in lines if to_hex(ln.get_color()) == AF]
        for a in sm:
            for b in af:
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
    majors = list(ax.yaxis.get_majorticklocs())
    assert [round(math.log10(v)) for v in majors[:-1]] == list(range(-6, 0)) and majors[-1] == pytest.approx(0.2)
    assert_readable(fig, "decades")


def test_report_scale_and_smallest_font():
    from matplotlib.figure import Figure

    assert S.report_scale(Figure(figsize=(7, 4))) == pytest.approx(150 / 96)
    wide = Figure(figsize=(16, 4))
    assert S.report_scale(wide) == pytest.approx(S.REPORT_WIDTH_PX / (96 * 16))
    wide.text(0.5, 0.5, "ten points", fontsize=10)
    assert S.smallest_font(wide)[0] == pytest.approx(10 * S.REPORT_WIDTH_PX / (96 * 16))


@pytest.fixture(scope="module")
def scenario_data():
    import json

    out = {}
    for c, e in (("sm", 2e-4), ("afhsm", 3e-2)):
        s = _series(c, err_scale=e)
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

    npz = {c: _write(tmp_path / f"triangle_{c}.npz", _series(c)) for c in ("sm", "afhsm")}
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
        j = F._AXIS_INDEX[spec.axis]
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
