"""Tests of afhsm.study.paper.figures on small synthetic time series (fast, no simulation)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from afhsm.physics.fullrate import full_rate_stats
from afhsm.render.style import style_context
from afhsm.study.paper import catalog
from afhsm.study.paper import figures as F
from afhsm.study.paper import trajectory_figures as TF

N = 300  # samples (3 s at 10 ms)
DT = 0.01


def axis_series(controller: str, scenario: str = "triangle", err_scale: float = 1e-3) -> dict:
    """Analytic arc trajectory, a decaying heading transient, chattering torques."""
    t = np.arange(N) * DT
    s = 2.0 * t
    w_d = np.column_stack([10 * np.sin(0.1 * s), 10 * (1 - np.cos(0.1 * s)), 0.2 * s])
    w_d_dot = np.gradient(w_d, t, axis=0)
    e = np.column_stack(
        [err_scale * np.sin(3 * t), err_scale * np.cos(2 * t), -0.5 * np.exp(-2 * t) + 1e-4 * np.sin(t)]
    )
    w = w_d + e
    rng = np.random.default_rng(0 if controller == "sm" else 1)
    amp = 3.0 if controller == "sm" else 1.0
    tau = np.column_stack([np.sin(t), np.cos(t), 0.1 * t]) + amp * np.sign(rng.standard_normal((N, 3)))
    z3 = np.zeros((N, 3))
    tau_wheel = 0.2 * np.column_stack([tau[:, 0], tau[:, 1], -tau[:, 0], -tau[:, 1]]) / (amp + 1)
    meta = {
        "scenario": scenario,
        "controller": controller,
        "dt": 0.001,
        "duration": float(t[-1]),
        "gamma": [1.0, 1.0, 1.0],
        "tau_wheel_max": 0.7,
    }
    # the synthetic record is its own "full rate" (every = 1)
    stats = full_rate_stats(t, tau, tau_wheel, 1, zoom_s=0.1)
    return {
        "t": t,
        "w": w,
        "w_dot": w_d_dot,
        "w_d": w_d,
        "w_d_dot": w_d_dot,
        "tau": tau,
        "tau_wheel": tau_wheel,
        "S1": z3,
        "S2": z3,
        "lambda_hat": z3,
        "lambda_o": z3,
        "e_d": z3,
        "V": np.zeros(N),
        "saturated": np.zeros(N, bool),
        **stats,
        "transient_s": np.array(0.5),
        "meta": np.array(json.dumps(meta, sort_keys=True)),
    }


def _write(path: Path, series: dict) -> Path:
    np.savez_compressed(path, **series)
    return path


def _on_path():
    """Three points of the synthetic desired path (waypoints the XY figure will mark)."""
    return axis_series("sm")["w_d"][[0, N // 2, N - 1], :2]


@pytest.fixture(scope="module")
def npz(tmp_path_factory):
    d = tmp_path_factory.mktemp("npz")
    return {
        "sm": _write(d / "triangle_sm.npz", axis_series("sm", err_scale=2e-4)),
        "afhsm": _write(d / "triangle_afhsm.npz", axis_series("afhsm", err_scale=3e-2)),
    }


@pytest.fixture(scope="module")
def first_run(npz, tmp_path_factory):
    out = tmp_path_factory.mktemp("fig_a")
    written = F.make_scenario_figures("triangle", npz, out, first_figure=3, waypoints=_on_path())
    return out, written


def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_figure_specs_paper_numbering():
    specs = F.figure_specs("triangle", 3)
    assert [s.number for s in specs] == list(range(3, 13)) + [None]
    assert [s.stem for s in specs] == [f"fig{n:02d}" for n in range(3, 13)] + ["triangle_wheel_torques"]
    assert [(s.kind, s.axis) for s in specs] == [("xy", None)] + [
        (k, a) for k in ("pose", "error", "tau") for a in ("x", "y", "theta")
    ] + [("wheel", None)]
    assert "addition" in specs[-1].title and "generalised force τ_X, N" in specs[7].title
    assert "N·m" in specs[9].title
    assert specs[1].title == "Fig. 4 — Trajectory tracking along the X-axis, scenario 1 (triangle)"
    assert all(isinstance(s, tuple) and len(s) == 5 for s in specs)
    conv = F.figure_specs("convex", 13)
    assert conv[0].stem == "fig13" and conv[9].stem == "fig22" and conv[-1].stem == "convex_wheel_torques"
    assert "scenario 2 (convex)" in conv[9].title and conv[9].title.startswith("Fig. 22 — ")


def test_figure_specs_unnumbered_user_scenario():
    specs = F.figure_specs("zigzag", None)
    stems = [s.stem for s in specs]
    assert stems[0] == "zigzag_xy" and "zigzag_error_theta" in stems and stems[9] == "zigzag_tau_theta"
    assert stems[-1] == "zigzag_wheel_torques"
    assert len(set(stems)) == 11
    assert all(s.number is None and not s.title.startswith("Fig.") for s in specs)
    with pytest.raises(ValueError):
        F.figure_specs("../evil", None)
    with pytest.raises(ValueError):
        F.figure_specs("triangle", 0)


def test_writes_ten_png_and_ten_pdf(first_run):
    out, written = first_run
    stems = [f"fig{n:02d}" for n in range(3, 13)] + ["triangle_wheel_torques"]
    expected = [out / f"{s}.{ext}" for s in stems for ext in ("png", "pdf")]
    assert written == expected
    data = [p.name.replace(".png", ".data.json") for p in expected if p.suffix == ".png"]  # afhsm.render.figdata
    assert sorted(p.name for p in out.iterdir()) == sorted([p.name for p in expected] + data)
    for p in written:
        head = p.read_bytes()[:8]
        assert head.startswith(b"\x89PNG") if p.suffix == ".png" else head.startswith(b"%PDF")
    assert b"CreationDate" not in (out / "fig03.pdf").read_bytes()


def test_output_is_byte_identical(npz, first_run, tmp_path):
    """A second call gives the same PNG (and PDF) bytes."""
    _, written = first_run
    written_b = F.make_scenario_figures("triangle", npz, tmp_path, first_figure=3, waypoints=_on_path())
    assert [p.name for p in written_b] == [p.name for p in written]
    for a, b in zip(written, written_b, strict=True):
        assert _sha(a) == _sha(b), a.name


def test_waypoints_of_another_config_are_not_marked(npz):
    series = F.load_series(npz["sm"], "sm", "triangle")
    np.testing.assert_array_equal(F.waypoints_on_path(_on_path(), series, "triangle"), _on_path())
    with pytest.warns(UserWarning, match="off the recorded desired path"):
        assert F.waypoints_on_path(np.array([[0.0, 0.0], [100.0, 0.0]]), series, "triangle") is None


def test_missing_key_raises_and_writes_nothing(npz, tmp_path):
    series = axis_series("afhsm")
    del series["tau"]
    bad = _write(tmp_path / "triangle_afhsm.npz", series)
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=r"'tau'") as exc:
        F.make_scenario_figures("triangle", {"sm": npz["sm"], "afhsm": bad}, out, first_figure=3)
    assert str(bad) in str(exc.value)
    assert not out.exists() or not any(out.iterdir())


def test_missing_file_and_bad_inputs(npz, tmp_path):
    missing = tmp_path / "nope.npz"
    with pytest.raises(ValueError, match="nope.npz"):
        F.make_scenario_figures("triangle", {"sm": npz["sm"], "afhsm": missing}, tmp_path / "o")
    bad_shape = axis_series("sm")
    bad_shape["w"] = bad_shape["w"][:, :2]
    p = _write(tmp_path / "shape.npz", bad_shape)
    with pytest.raises(ValueError, match=r"'w'.*shape"):
        F.load_series(p, "sm")
    # meta names another controller: the --sm / --afhsm files were swapped
    with pytest.raises(ValueError, match="controller"):
        F.make_scenario_figures("triangle", {"sm": npz["afhsm"], "afhsm": npz["sm"]}, tmp_path / "o")
    with pytest.raises(ValueError, match="format"):
        F.make_scenario_figures("triangle", npz, tmp_path / "o", formats=("jpg",))
    assert not any(p.suffix in (".png", ".pdf") for p in tmp_path.rglob("*"))


def test_no_partial_file_when_saving_fails(npz, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    real = Figure.savefig
    calls = {"n": 0}

    def flaky(self, fname, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:  # fig04.png: write half a file, then die
            fname.write(b"\x89PNG partial")
            raise RuntimeError("disk full")
        return real(self, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", flaky)
    with pytest.raises(RuntimeError, match="disk full"):
        F.make_scenario_figures("triangle", npz, tmp_path, first_figure=3, waypoints=[])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig03.data.json", "fig03.pdf", "fig03.png"]


@pytest.mark.filterwarnings("ignore:scenario 'triangle'.*off the recorded desired path")
def test_cli(npz, tmp_path, capsys, monkeypatch):
    from matplotlib.figure import Figure

    rendered = []

    def cheap(spec, data, waypoints=None):  # names and arguments only: skip the drawing
        rendered.append((spec, sorted(data)))
        return Figure(figsize=(1, 1), dpi=10)

    monkeypatch.setattr(F, "render_figure", cheap)
    d = tmp_path / "in"
    d.mkdir()
    files = {c: _write(d / f"zigzag_{c}.npz", axis_series(c, scenario="zigzag")) for c in ("sm", "afhsm")}
    out = tmp_path / "out"
    # a user scenario without a figure number: descriptive names
    rc = F.main(
        [
            "--scenario",
            "zigzag",
            "--sm",
            str(files["sm"]),
            "--afhsm",
            str(files["afhsm"]),
            "--out",
            str(out),
            "--formats",
            "png",
        ]
    )
    assert rc == 0
    names = [f"{s.stem}.png" for s in F.figure_specs("zigzag", None)]
    assert names[0] == "zigzag_xy.png" and names[-1] == "zigzag_wheel_torques.png"
    assert capsys.readouterr().out.split() == [str(out / n) for n in names]
    data = [n.replace(".png", ".data.json") for n in names if n.endswith(".png")]  # afhsm.render.figdata
    assert sorted(p.name for p in out.iterdir()) == sorted(names + data)
    assert [s.number for s, _ in rendered] == [None] * 11
    assert all(c == ["afhsm", "sm"] for _, c in rendered)
    # paper numbering, explicit and from the config (triangle: first_figure 3)
    for arg, first in (("13", 13), ("config", 3)):
        o = tmp_path / f"o{arg}"
        rc = F.main(
            [
                "--scenario",
                "triangle",
                "--sm",
                str(npz["sm"]),
                "--afhsm",
                str(npz["afhsm"]),
                "--out",
                str(o),
                "--first-figure",
                arg,
                "--formats",
                "png,pdf",
            ]
        )
        assert rc == 0
        assert sorted(p.name for p in o.iterdir()) == sorted(
            [f"fig{n:02d}.{e}" for n in range(first, first + 10) for e in ("png", "pdf", "data.json")]
            + [f"triangle_wheel_torques.{e}" for e in ("png", "pdf", "data.json")]
        )
    capsys.readouterr()
    rc = F.main(["--scenario", "zigzag", "--sm", str(tmp_path / "missing.npz"), "--out", str(out)])
    assert rc == 2
    assert "missing.npz" in capsys.readouterr().err


def test_helpers():
    assert F.error_unit(0.035, False) == ("mm", 1e3)
    assert F.error_unit(2e-5, False)[0] == "µm"
    assert F.error_unit(45.0, True) == ("deg", 1.0)
    assert F.error_unit(0.02, True) == ("deg", 1.0)  # heading always in deg: Figs 9 and 19 in one unit
    y = np.array([1.0, -1.0] * 50)
    np.testing.assert_allclose(F.moving_mean(y, 11)[5:-5], (-y / 11)[5:-5])
    assert F.moving_mean(np.ones(7), 5).tolist() == [1.0] * 7


# ----------------------------------------------------------------------------- statistics at the full rate


def _lines_by_label(fig):
    return {ln.get_label(): ln for ax in fig.axes for ln in ax.get_lines()}


def test_torque_figure_draws_the_full_rate_mean_not_the_decimated_one():
    """A 1 kHz signal whose 10 ms samples all catch +1: decimated mean +1, true mean -0.4."""
    every, n_full = 10, N * 10
    k = np.arange(n_full)
    y = np.where(k % every < 3, 1.0, -1.0)
    t_full = k * 1e-3
    tau_full = np.column_stack([y, y, y])
    data = {}
    for c in ("sm", "afhsm"):
        s = axis_series(c)
        s["t"] = t_full[::every]
        s["tau"] = tau_full[::every]  # the decimated samples: constant +1
        s.update(full_rate_stats(t_full, tau_full, np.zeros((n_full, 4)), every))
        npz_like = {kk: (np.asarray(v) if kk != "meta" else json.loads(str(v))) for kk, v in s.items()}
        npz_like["path"] = "synthetic"
        data[c] = npz_like
    assert np.allclose(F.moving_mean(data["sm"]["tau"][:, 0], 51), 1.0)  # what aliasing shows
    spec = F.figure_specs("triangle", 3)[7]  # Fig 10, tau_x
    fig = F.render_figure(spec, data)
    line = _lines_by_label(fig)[f"SM {F.MEAN_WINDOW_S:g} s mean"]
    np.testing.assert_allclose(line.get_ydata(), data["sm"]["tau_mean"][:, 0])
    mid = slice(30, -30)
    np.testing.assert_allclose(np.asarray(line.get_ydata())[mid], -0.4, atol=0.01)
    # the zoom panel shows the raw full-rate signal (both levels)
    zoom_ax = fig.axes[1]
    ys = np.concatenate([ln.get_ydata() for ln in zoom_ax.get_lines() if ln.get_label().startswith("_child") or True])
    assert ys.min() == -1.0 and ys.max() == 1.0
    assert "Generalised force" in fig.axes[0].get_ylabel()


def test_torque_figure_without_full_rate_keys_names_the_key(npz, tmp_path):
    s = axis_series("sm")
    del s["tau_mean"]
    bad = _write(tmp_path / "triangle_sm.npz", s)
    with pytest.raises(ValueError, match=r"'tau_mean'.*afhsm run"):
        F.make_scenario_figures("triangle", {"sm": bad, "afhsm": npz["afhsm"]}, tmp_path / "o", 3, waypoints=[])


def _limit_levels(ax):
    return sorted(
        float(ln.get_ydata()[0])
        for ln in ax.get_lines()
        if len(set(np.asarray(ln.get_ydata(), float))) == 1 and ln.get_linestyle() == "-."
    )


def test_wheel_figure_fits_the_data_and_draws_or_names_the_limit(npz, first_run):
    out, written = first_run
    assert out / "triangle_wheel_torques.png" in written
    data = {c: F.load_series(p, c, "triangle") for c, p in npz.items()}
    spec = F.figure_specs("triangle", 3)[-1]
    peak = max(float(np.max(np.abs(d[k]))) for d in data.values() for k in ("tau_wheel_env_lo", "tau_wheel_env_hi"))
    # the limit far above the data (meta tau_wheel_max 0.7): panels fitted to the data, limit named off scale
    assert 0.7 > F.LIMIT_ON_SCALE * peak
    fig = F.render_figure(spec, data)
    assert len(fig.axes) == 4
    for ax in fig.axes:
        assert _limit_levels(ax) == []
        lo, hi = ax.get_ylim()
        assert hi == pytest.approx(-lo) and peak < hi <= 1.2 * peak
        assert "off scale" in ax.get_title(loc="right") and "0.7" in ax.get_title(loc="right")
    # the limit near the data: drawn, and inside the limits
    for d in data.values():
        d["meta"] = {**d["meta"], "tau_wheel_max": 1.2 * peak}
    fig = F.render_figure(spec, data)
    for ax in fig.axes:
        assert _limit_levels(ax) == pytest.approx([-1.2 * peak, 1.2 * peak])
        lo, hi = ax.get_ylim()
        assert lo < -1.2 * peak and hi > 1.2 * peak and hi <= 1.4 * peak
        assert ax.get_title(loc="right") == ""
    # inconsistent limits between the runs are an error
    data["afhsm"]["meta"] = {**data["afhsm"]["meta"], "tau_wheel_max": 2.0}
    with pytest.raises(ValueError, match="tau_wheel_max"):
        F.render_figure(spec, data)


def _pair(err_sm, err_af, rms_sm=(3.0, 3.0, 1.0), rms_af=(1.5, 1.5, 0.5), tv_sm=(10.0,) * 3, tv_af=(5.0,) * 3):
    t = np.linspace(0, 10, 1001)
    out = {}
    for c, e, r, tv in (("sm", err_sm, rms_sm, tv_sm), ("afhsm", err_af, rms_af, tv_af)):
        w_d = np.column_stack([t, 0 * t, 0 * t])
        w = w_d + np.column_stack([e * np.sin(t), e * np.cos(t), 0 * t + e])
        out[c] = {
            "t": t,
            "w": w,
            "w_d": w_d,
            "tau_rms": np.array(r),
            "tau_tv": np.array(tv),
            "transient_s": np.array(1.0),
            "tau_wheel_peak": np.array([0.1, 0.2, 0.1, 0.3]),
            "meta": {"tau_wheel_max": 1.0},
        }
    return out["sm"], out["afhsm"]


def test_agreement_sentence_agrees_and_disagrees():
    sm, af = _pair(1e-3, 1e-4)
    s = F.agreement_sentence("error", "x", sm, af)
    assert s.startswith("Agrees with the paper") and "below SM's" in s and s.count(".") >= 1
    sm, af = _pair(1.3e-4, 5.3e-4)
    s = F.agreement_sentence("error", "x", sm, af)
    assert s.startswith("Disagrees with the paper") and "above SM's" in s
    # numbers: RMS of e sin(t) over t >= 1 s, in mm
    m = sm["t"] >= 1.0
    want = 1e3 * np.sqrt(np.mean((5.3e-4 * np.sin(sm["t"][m])) ** 2))
    assert f"{want:.3g} mm" in s
    assert F.agreement_sentence("xy", None, sm, af).startswith("Disagrees")
    assert F.agreement_sentence("pose", "y", *_pair(1e-3, 1e-4)).startswith("Agrees")
    # a tie is inconclusive
    assert F.agreement_sentence("error", "x", *_pair(1e-3, 1e-3)).startswith("Inconclusive")
    # torques: AFHSM lower RMS and total variation -> agrees, with the ratio
    s = F.agreement_sentence("tau", "x", *_pair(1e-3, 1e-3))
    assert s.startswith("Agrees") and "50 % of SM's" in s and "generalised force" in s
    s = F.agreement_sentence("tau", "y", *_pair(1e-3, 1e-3, rms_af=(6.0, 6.0, 2.0), tv_af=(20.0,) * 3))
    assert s.startswith("Disagrees")
    s = F.agreement_sentence("tau", "theta", *_pair(1e-3, 1e-3, tv_af=(20.0,) * 3))
    assert s.startswith("Agrees only in part")
    s = F.agreement_sentence("wheel", None, *_pair(1e-3, 1e-3))
    assert s.startswith("Not in the paper") and "30 % of the limit" in s
    with pytest.raises(ValueError, match="'bogus'"):
        F.agreement_sentence("bogus", "x", sm, af)
    with pytest.raises(ValueError, match="'z'"):
        F.agreement_sentence("error", "z", sm, af)


def test_styles_survive_greyscale():
    g = {c: F.grey_value(catalog.COLOURS[c]) for c in ("sm", "afhsm")}
    assert abs(g["sm"] - g["afhsm"]) >= 0.2, g
    assert catalog.LINESTYLES["sm"] != catalog.LINESTYLES["afhsm"]
    assert F.grey_value("white") == pytest.approx(1.0) and F.grey_value("black") == 0.0
    # the drawn lines carry both differences
    data = {c: F.load_series(_write_tmp(c), c, "triangle") for c in ("sm", "afhsm")}
    fig = F.render_figure(F.figure_specs("triangle", 3)[4], data)  # Fig 7, error x
    lines = _lines_by_label(fig)
    sm, af = lines["SM"], lines["AFHSM"]
    assert sm.get_linestyle() != af.get_linestyle()
    assert abs(F.grey_value(sm.get_color()) - F.grey_value(af.get_color())) >= 0.2
    # and a greyscale rendering keeps them apart: both grey levels appear in the PNG
    from io import BytesIO

    from PIL import Image

    buf = BytesIO()
    fig.savefig(buf, format="png", dpi=60)
    grey = np.asarray(Image.open(BytesIO(buf.getvalue())).convert("L"), dtype=float) / 255
    for c in ("sm", "afhsm"):
        assert np.mean(np.abs(grey - F.grey_value(catalog.COLOURS[c])) < 0.03) > 1e-4, c


_WRITTEN: dict = {}


def _write_tmp(c, _cache=_WRITTEN):
    import tempfile

    if c not in _cache:
        d = Path(tempfile.mkdtemp())
        _cache[c] = _write(d / f"triangle_{c}.npz", axis_series(c, err_scale=2e-4 if c == "sm" else 3e-2))
    return _cache[c]


def test_error_scale_shows_both_controllers():
    data = {c: F.load_series(_write_tmp(c), c, "triangle") for c in ("sm", "afhsm")}
    fig = F.render_figure(F.figure_specs("triangle", 3)[4], data)
    ax = fig.axes[0]
    assert ax.get_yscale() == "symlog"
    # the linear part of the symlog axis is at or below SM's (the smaller) RMS error
    lt = ax.yaxis.get_transform().linthresh
    sm_rms_mm = 1e3 * np.sqrt(np.mean(F.axis_error(data["sm"], "x")[data["sm"]["t"] >= 0.5] ** 2))
    assert lt <= sm_rms_mm


def test_eq55_fail_intervals_and_shading():
    t = np.arange(100) * 0.1
    lo = np.zeros((100, 3))
    lo[20:30, 0] = 2.0  # |lambda_o - lambda_hat| = 2 > gamma 1 on [2.0, 3.0)
    lo[50, 1] = -1.5  # one sample on y
    lo[60:70, 2] = 0.9  # below gamma: holds
    lh = np.zeros((100, 3))
    iv = F.eq55_shading(t, lo, lh, [1.0, 1.0, 1.0])
    assert iv == [[(2.0, 3.0)], [(5.0, 5.1)], []]
    assert F.eq55_shading(t, lo, lo, [1.0, 1.0, 1.0]) == [[], [], []]
    with pytest.raises(ValueError, match="gamma"):
        F.eq55_shading(t, lo, lh, [1.0, 1.0])
    # the error figure shades them (grey spans on both panels)
    data = {c: F.load_series(_write_tmp(c), c, "triangle") for c in ("sm", "afhsm")}
    spec = F.figure_specs("triangle", 3)[4]
    from matplotlib.figure import Figure

    with style_context():
        fig = Figure(figsize=F.FIGSIZE_ERROR)
        F.draw_error(fig, spec, data, F.style_of(["sm", "afhsm"]), intervals=[(1.0, 1.5), (2.0, 2.2)])
    spans = [p for ax in fig.axes[:2] for p in ax.patches if p.get_facecolor()[:3] == pytest.approx((0.55,) * 3)]
    assert len(spans) == 4
    # render_figure computes them from the NPZ (lambda_o, lambda_hat, meta gamma)
    d = data["afhsm"]
    d["lambda_o"] = np.zeros_like(d["lambda_o"])
    d["lambda_o"][100:150, 0] = 5.0
    fig = F.render_figure(spec, data)
    spans = [p for p in fig.axes[0].patches if p.get_facecolor()[:3] == pytest.approx((0.55,) * 3)]
    assert len(spans) == 1


def test_heading_arrows_do_not_overlap_at_corners():
    # a hairpin: out along y = 0, back along y = 0.1 (arrows of the two legs would overlap)
    n = 600
    x = np.concatenate([np.linspace(0, 10, n), np.linspace(10, 0, n)])
    y = np.concatenate([np.zeros(n), np.full(n, 0.1)])
    th = np.concatenate([np.zeros(n), np.full(n, np.pi)])
    w = np.column_stack([x, y, th])
    t = np.arange(2 * n) * 0.01
    length = 0.5
    groups = [(w, t), (w + 1e-3, t), (w - 1e-3, t)]

    def min_gap(picks):
        pts = []
        for idx in picks:
            for i in idx:
                d = np.array([np.cos(w[i, 2]), np.sin(w[i, 2])]) * length
                pts.append([w[i, :2] + f * d for f in np.linspace(0, 1, 5)])
        pts = np.array(pts)
        return min(
            float(np.min(np.hypot(*(pts[a][:, None, :] - pts[b][None, :, :]).transpose(2, 0, 1))))
            for a in range(len(pts))
            for b in range(a)
        )

    picks = TF._arrow_indices(groups, length, 8)
    assert all(len(idx) >= 2 for idx in picks)  # every group keeps arrows
    assert min_gap(picks) >= 0.35 * length - 1e-9
    # without the clearance rule the legs' arrows overlap
    assert min_gap(TF._arrow_indices(groups, length, 8, clearance=0.0)) < 0.35 * length


def test_pose_zoom_is_a_side_panel_and_the_main_panel_fits_the_data():
    """A pose figure whose curve fills every corner: the zoom sits beside the main panel, which keeps no head room."""
    t = np.linspace(0, 10, 2001)
    data = {}
    for c, e in (("sm", 1e-4), ("afhsm", 3e-3)):
        s = axis_series(c)
        s["t"] = t
        wd = np.column_stack([np.sin(3 * t) * 5, t, t])  # oscillates over the whole height
        s["w_d"] = wd
        s["w"] = wd + e * np.column_stack([np.sin(t), np.sin(t), 0 * t])
        data[c] = {k: (json.loads(str(v)) if k == "meta" else np.asarray(v)) for k, v in s.items()}
    fig = F.render_figure(F.figure_specs("triangle", 3)[1], data)  # Fig 4, x
    ax, axz = fig.axes
    assert not ax.child_axes
    assert axz.get_position().x0 > ax.get_position().x1  # beside, covering nothing
    lo, hi = ax.get_ylim()
    allv = np.concatenate([d["w"][:, 0] for d in data.values()])
    assert hi - lo <= 1.15 * np.ptp(allv)
    assert axz.get_title().startswith("zoom") and "AFHSM" in axz.get_title()
    # the zoom window holds the largest deviation once settled, and both controllers' lines
    k = int(np.argmax(np.abs(data["afhsm"]["w"][:, 0] - data["afhsm"]["w_d"][:, 0]) * (t >= 0.5)))
    z0, z1 = axz.get_xlim()
    assert z0 <= t[k] <= z1
    assert len([ln for ln in axz.get_lines() if len(ln.get_xdata()) > 1]) == 3


def _verdict(claim, metrics, label, equal_gain=None):
    """A paper_check.json verdict row: ``metrics`` = {name: (sm, afhsm, tie, tie_limit)}."""
    rows = []
    for name, (sm, af, tie, lim) in metrics.items():
        ratio = af / sm
        rows.append(
            {
                "metric": name,
                "values": {"sm": sm, "afhsm": af},
                "ratio": ratio,
                "checks": [{"op": "<", "holds": ratio < 1}],
                "holds": ratio < 1,
                "tie_limit": lim,
                "rel_diff": abs(ratio - 1),
                "tie": tie,
            }
        )
    return {"claim": claim, "scenario": "convex", "label": label, "metrics": rows, "equal_gain": equal_gain or {}}


def test_fig14_sentence_reads_the_verdict_tie_and_not_reproduced():
    """The caption's opening is the verdict's status of the figure's metric, never a tie rule of its own."""
    spec = F.figure_specs("convex", 13)[1]  # Fig 14: x against time
    assert (spec.number, spec.kind, spec.axis) == (14, "pose", "x")
    # the series alone disagree clearly (AFHSM 5x above SM): the verdict still decides
    sm, af = _pair(1e-4, 5e-4)
    assert F.agreement_sentence(spec.kind, spec.axis, sm, af).startswith("Disagrees")
    # rmse_x a tie within the verdict's limit (5.6 % apart, limit 6 %): inconclusive, with the numbers
    tie = _verdict(
        "errors-position",
        {"rmse_x": (1.3634e-4, 1.4398e-4, True, 0.06), "rmse_y": (1.458e-4, 3.214e-3, False, 5e-5)},
        "NOT REPRODUCED",
    )
    s = F.agreement_sentence(spec.kind, spec.axis, sm, af, verdicts=[tie])
    assert s.startswith("Inconclusive") and "Disagrees" not in s
    assert "tie limit 0.06" in s and "0.144 mm" in s and "0.136 mm" in s
    assert "claim errors-position NOT REPRODUCED" in s
    # the same metric decided (not a tie): disagrees, as the verdict
    nr = _verdict(
        "errors-position",
        {"rmse_x": (1.3634e-4, 1.4398e-4, False, 1.3e-4), "rmse_y": (1.458e-4, 3.214e-3, False, 5e-5)},
        "NOT REPRODUCED",
    )
    s = F.agreement_sentence(spec.kind, spec.axis, sm, af, verdicts=[nr])
    assert s.startswith("Disagrees with the paper") and "above SM's" in s and "tie" not in s
    # and reproduced, though the series say otherwise
    ok = _verdict("errors-position", {"rmse_x": (2e-4, 1e-4, False, 1e-4), "rmse_y": (2e-4, 1e-4, False, 1e-4)}, "OK")
    assert F.agreement_sentence(spec.kind, spec.axis, sm, af, verdicts=[ok]).startswith("Agrees with the paper")
    # the XY figure reads both axes of the claim
    s = F.agreement_sentence("xy", None, sm, af, verdicts=[tie])
    assert s.startswith("Disagrees") and "X error" in s and "Y error" in s
    # heading: rad shown in deg, the one unit of the heading figures
    head = _verdict("errors-heading", {"rmse_theta": (2.4550e-4, 2.4086e-4, False, 8e-5)}, "REPRODUCED")
    s = F.agreement_sentence("error", "theta", sm, af, verdicts=[head])
    assert s.startswith("Agrees") and "0.0138 deg" in s and "0.0141 deg" in s
    # no verdict of the figure's metric: the figure's own comparison, and it says so
    s = F.agreement_sentence(spec.kind, spec.axis, sm, af, verdicts=[head])
    assert s.startswith("Disagrees") and "own comparison" in s


def test_torque_sentence_names_the_equal_gain_finding():
    sm, af = _pair(1e-3, 1e-3)
    eg = {
        c: {
            "status": "not_reproduced",
            "ratios": {"tau_rms_x": r1, "tv_x": r2},
            "tie_limits": {"tau_rms_x": 1e-9, "tv_x": 1e-9},
        }
        for c, r1, r2 in (("sm", 1.0017, 1.0069), ("afhsm", 1.0074, 1.0238))
    }
    rms = _verdict("torque-rms", {"tau_rms_x": (3.04, 1.43, False, 6e-6)}, "REPRODUCED", eg)
    tv = _verdict("smoothness", {"tv_x": (6.76e5, 2.17e5, False, 1e-6)}, "REPRODUCED", eg)
    s = F.agreement_sentence("tau", "x", sm, af, verdicts=[rms, tv])
    assert s.startswith("Agrees with the paper") and "47 % of SM's" in s and "32 % of SM's" in s
    assert "claim torque-rms REPRODUCED; claim smoothness REPRODUCED" in s
    assert "At equal switching gain (results/tables/equal_gain.csv) AFHSM is no longer lower" in s
    assert "100.2 % and 100.7 % at SM's γ" in s and "100.7 % and 102.4 % at AFHSM's γ" in s
    # a tie on one metric, the other reproduced: inconclusive
    tv_tie = _verdict("smoothness", {"tv_x": (6.76e5, 6.75e5, True, 0.01)}, "INCONCLUSIVE", eg)
    assert F.agreement_sentence("tau", "x", sm, af, verdicts=[rms, tv_tie]).startswith("Inconclusive")
    # the wheel sentence names the consistency check
    sat = {"claim": "torque-saturation", "scenario": "convex", "label": "NOT EXERCISED", "metrics": []}
    s = F.agreement_sentence("wheel", None, sm, af, verdicts=[sat])
    assert s.startswith("Not in the paper") and s.endswith("check torque-saturation NOT EXERCISED.")
