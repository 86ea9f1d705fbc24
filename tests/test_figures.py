"""Tests of afhsm.figures on small synthetic time series (fast, no simulation)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from afhsm import figures as F
from afhsm.fullrate import full_rate_stats

N = 300          # samples (3 s at 10 ms)
DT = 0.01


def _series(controller: str, scenario: str = "triangle", err_scale: float = 1e-3) -> dict:
    """Analytic arc trajectory, a decaying heading transient, chattering torques."""
    t = np.arange(N) * DT
    s = 2.0 * t
    w_d = np.column_stack([10 * np.sin(0.1 * s), 10 * (1 - np.cos(0.1 * s)), 0.2 * s])
    w_d_dot = np.gradient(w_d, t, axis=0)
    e = np.column_stack([err_scale * np.sin(3 * t), err_scale * np.cos(2 * t),
                         -0.5 * np.exp(-2 * t) + 1e-4 * np.sin(t)])
    w = w_d + e
    rng = np.random.default_rng(0 if controller == "sm" else 1)
    amp = 3.0 if controller == "sm" else 1.0
    tau = np.column_stack([np.sin(t), np.cos(t), 0.1 * t]) + amp * np.sign(rng.standard_normal((N, 3)))
    z3 = np.zeros((N, 3))
    tau_wheel = 0.2 * np.column_stack([tau[:, 0], tau[:, 1], -tau[:, 0], -tau[:, 1]]) / (amp + 1)
    meta = {"scenario": scenario, "controller": controller, "dt": 0.001, "duration": float(t[-1]),
            "gamma": [1.0, 1.0, 1.0], "tau_wheel_max": 0.7}
    # the synthetic record is its own "full rate" (every = 1)
    stats = full_rate_stats(t, tau, tau_wheel, 1, zoom_s=0.1)
    return {"t": t, "w": w, "w_dot": w_d_dot, "w_d": w_d, "w_d_dot": w_d_dot, "tau": tau,
            "tau_wheel": tau_wheel, "S1": z3, "S2": z3, "lambda_hat": z3, "lambda_o": z3,
            "e_d": z3, "V": np.zeros(N), "saturated": np.zeros(N, bool), **stats,
            "transient_s": np.array(0.5), "meta": np.array(json.dumps(meta, sort_keys=True))}


def _write(path: Path, series: dict) -> Path:
    np.savez_compressed(path, **series)
    return path


def _on_path():
    """Three points of the synthetic desired path (waypoints the XY figure will mark)."""
    return _series("sm")["w_d"][[0, N // 2, N - 1], :2]


@pytest.fixture(scope="module")
def npz(tmp_path_factory):
    d = tmp_path_factory.mktemp("npz")
    return {"sm": _write(d / "triangle_sm.npz", _series("sm", err_scale=2e-4)),
            "afhsm": _write(d / "triangle_afhsm.npz", _series("afhsm", err_scale=3e-2))}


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
        (k, a) for k in ("pose", "error", "tau") for a in ("x", "y", "theta")] + [("wheel", None)]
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
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in expected)
    for p in written:
        head = p.read_bytes()[:8]
        assert head.startswith(b"\x89PNG") if p.suffix == ".png" else head.startswith(b"%PDF")
    assert b"CreationDate" not in (out / "fig03.pdf").read_bytes()


def test_output_is_byte_identical(npz, first_run, tmp_path):
    """A second call gives the same PNG (and PDF) bytes."""
    _, written = first_run
    written_b = F.make_scenario_figures("triangle", npz, tmp_path, first_figure=3, waypoints=_on_path())
    assert [p.name for p in written_b] == [p.name for p in written]
    for a, b in zip(written, written_b):
        assert _sha(a) == _sha(b), a.name


def test_waypoints_of_another_config_are_not_marked(npz):
    series = F.load_series(npz["sm"], "sm", "triangle")
    np.testing.assert_array_equal(F._waypoints_on_path(_on_path(), series, "triangle"), _on_path())
    with pytest.warns(UserWarning, match="off the recorded desired path"):
        assert F._waypoints_on_path(np.array([[0.0, 0.0], [100.0, 0.0]]), series, "triangle") is None


def test_missing_key_raises_and_writes_nothing(npz, tmp_path):
    series = _series("afhsm")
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
    bad_shape = _series("sm")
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
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig03.pdf", "fig03.png"]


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
    files = {c: _write(d / f"zigzag_{c}.npz", _series(c, scenario="zigzag")) for c in ("sm", "afhsm")}
    out = tmp_path / "out"
    # a user scenario without a figure number: descriptive names
    rc = F.main(["--scenario", "zigzag", "--sm", str(files["sm"]), "--afhsm", str(files["afhsm"]),
                 "--out", str(out), "--formats", "png"])
    assert rc == 0
    names = [f"{s.stem}.png" for s in F.figure_specs("zigzag", None)]
    assert names[0] == "zigzag_xy.png" and names[-1] == "zigzag_wheel_torques.png"
    assert capsys.readouterr().out.split() == [str(out / n) for n in names]
    assert sorted(p.name for p in out.iterdir()) == sorted(names)
    assert [s.number for s, _ in rendered] == [None] * 11
    assert all(c == ["afhsm", "sm"] for _, c in rendered)
    # paper numbering, explicit and from the config (triangle: first_figure 3)
    for arg, first in (("13", 13), ("config", 3)):
        o = tmp_path / f"o{arg}"
        rc = F.main(["--scenario", "triangle", "--sm", str(npz["sm"]), "--afhsm", str(npz["afhsm"]),
                     "--out", str(o), "--first-figure", arg, "--formats", "png,pdf"])
        assert rc == 0
        assert sorted(p.name for p in o.iterdir()) == sorted(
            [f"fig{n:02d}.{e}" for n in range(first, first + 10) for e in ("png", "pdf")]
            + [f"triangle_wheel_torques.{e}" for e in ("png", "pdf")])
    capsys.readouterr()
    rc = F.main(["--scenario", "zigzag", "--sm", str(tmp_path / "missing.npz"), "--out", str(out)])
    assert rc == 2
    assert "missing.npz" in capsys.readouterr().err


def test_helpers():
    assert F._error_unit(0.035, False) == ("mm", 1e3)
    assert F._error_unit(2e-5, False)[0] == "µm"
    assert F._error_unit(45.0, True) == ("deg", 1.0)
    assert F._error_unit(0.02, True)[0] == "mdeg"
    y = np.array([1.0, -1.0] * 50)
    np.testing.assert_allclose(F.moving_mean(y, 11)[5:-5], (-y / 11)[5:-5])
    assert F.moving_mean(np.ones(7), 5).tolist() == [1.0] * 7
