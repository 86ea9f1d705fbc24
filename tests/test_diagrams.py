"""Tests of afhsm.study.paper.diagrams: paper Figs 1 and 2 redrawn from the package parameters (fast)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from afhsm.config import default_robot
from afhsm.physics.model import inertia_matrix, input_matrix
from afhsm.study.paper import diagrams as D

TABLE2 = default_robot()
EXPECTED = ["fig01.png", "fig01.pdf", "fig02.png", "fig02.pdf"]


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("diagrams_a")
    return out, D.save_diagrams(out)


def _texts(fig) -> str:
    return "\n".join(t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text")))


# ----------------------------------------------------------------------------- files


def test_writes_both_figures_with_expected_names(first_run):
    out, written = first_run
    assert [p.name for p in written] == EXPECTED
    data = [n.replace(".png", ".data.json") for n in EXPECTED if n.endswith(".png")]  # afhsm.render.figdata
    assert sorted(p.name for p in out.iterdir()) == sorted(EXPECTED + data)  # no temporary files left
    for p in written:
        magic = b"\x89PNG\r\n\x1a\n" if p.suffix == ".png" else b"%PDF-"
        assert p.read_bytes().startswith(magic), p.name
        assert p.stat().st_size > 10_000, p.name


def test_outputs_are_byte_identical_across_runs(first_run, tmp_path):
    out, _ = first_run
    again = D.save_diagrams(tmp_path)
    for p in again:
        assert p.read_bytes() == (out / p.name).read_bytes(), p.name


def test_pdf_has_no_timestamps(first_run):
    out, _ = first_run
    for name in ("fig01.pdf", "fig02.pdf"):
        data = (out / name).read_bytes()
        assert b"/CreationDate" not in data and b"/ModDate" not in data


def test_format_selection_and_unknown_format(tmp_path):
    assert [p.name for p in D.save_diagrams(tmp_path / "png", formats=("png",))] == ["fig01.png", "fig02.png"]
    with pytest.raises(ValueError, match="unknown figure format"):
        D.save_diagrams(tmp_path / "bad", formats=("png", "svg"))
    assert not (tmp_path / "bad").exists() or not any((tmp_path / "bad").iterdir())
    with pytest.raises(ValueError, match="empty"):
        D.save_diagrams(tmp_path / "none", formats=())


def test_failing_save_leaves_no_partial_file(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    old = b"previous complete figure"
    (tmp_path / "fig01.png").write_bytes(old)

    def broken_savefig(self, fh, **kwargs):
        fh.write(b"\x89PNG partial")
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk full"):
        D.save_diagrams(tmp_path, formats=("png",))
    # the earlier file is untouched and no temporary or partial file is left
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig01.png"]
    assert (tmp_path / "fig01.png").read_bytes() == old


def test_cli(tmp_path, capsys):
    assert D.main(["--out", str(tmp_path), "--formats", "png"]) == 0
    printed = capsys.readouterr().out.split()
    assert [Path(p).name for p in printed] == ["fig01.png", "fig02.png"]
    assert D.main(["--out", str(tmp_path), "--formats", "gif"]) == 2


# ----------------------------------------------------------------------------- Fig. 1 geometry


def test_titles():
    f1 = D.draw_robot_geometry()
    f2 = D.draw_architecture()
    assert D.FIG1_TITLE in _texts(f1)
    assert D.FIG2_TITLE in _texts(f2)
    assert D.FIG1_TITLE.startswith("Fig. 1 — Kinematic diagram") and D.FIG2_TITLE.startswith("Fig. 2 — Control")


@pytest.mark.parametrize("d", [0.25, 0.5])
def test_wheel_centres_at_distance_d(d):
    p = replace(TABLE2, d=d)
    fig = D.draw_robot_geometry(p, theta_deg=20.0)
    g = fig.geometry
    assert fig.wheel_centres.shape == (4, 2)
    np.testing.assert_allclose(np.linalg.norm(fig.wheel_centres - g["W"], axis=1), d, rtol=1e-12)
    # the drawing uses the public helper
    np.testing.assert_allclose(fig.wheel_centres, D.wheel_centres(p, math.radians(20.0), g["W"]), atol=1e-15)
    assert f"{d:g} m" in _texts(fig)


def test_default_geometry_is_table2():
    p = TABLE2
    assert (p.r, p.l, p.d, p.psi) == (0.05, 0.02, 0.25, 0.0)
    fig = D.draw_robot_geometry()
    g = fig.geometry
    # psi = 0: wheels on the body axes, wheel 1 on +X_r, 2 on -Y_r, 3 on -X_r, 4 on +Y_r
    body = (g["wheel_centres"] - g["W"]) @ np.array(
        [[math.cos(g["theta"]), -math.sin(g["theta"])], [math.sin(g["theta"]), math.cos(g["theta"])]]
    )
    np.testing.assert_allclose(body, [[0.25, 0], [0, -0.25], [-0.25, 0], [0, 0.25]], atol=1e-12)
    txt = _texts(fig)
    for s in ("0.05 m", "0.25 m", "($l$ not to scale)", r"\theta_w = 20"):
        assert s in txt, s


@pytest.mark.parametrize("psi_deg", [0.0, -45.0, 20.0])
@pytest.mark.parametrize("theta_deg", [0.0, 20.0, -135.0])
def test_layout_reproduces_input_matrix(psi_deg, theta_deg):
    """Row i of T(w): force along the drawn roller axis, moment p_i x force = T[i, 2]."""
    p = replace(TABLE2, psi=math.radians(psi_deg))
    th = math.radians(theta_deg)
    T = input_matrix(p, th)
    rel = D.wheel_centres(p, th)  # W at the origin
    moment = rel[:, 0] * T[:, 1] - rel[:, 1] * T[:, 0]
    np.testing.assert_allclose(moment, T[:, 2], atol=1e-12)
    fig = D.draw_robot_geometry(p, theta_deg)
    rollers = fig.geometry["rollers"]
    cross = rollers[:, 0] * T[:, 1] - rollers[:, 1] * T[:, 0]
    np.testing.assert_allclose(cross, 0.0, atol=1e-12)  # parallel to the force
    np.testing.assert_allclose(
        np.sum(rollers * fig.geometry["planes"], axis=1), math.cos(math.pi / 4), atol=1e-12
    )  # 45 deg to the wheel plane


@pytest.mark.parametrize("theta", [0.0, 0.35, -2.0])
def test_com_offset_matches_inertia_matrix(theta):
    """W1 at body offset b = (-l, -l): I13 = -m2 (b_x sin + b_y cos), I23 = m2 (b_x cos - b_y sin)."""
    p = TABLE2
    b = D.platform_com(p, theta)  # global offset R(theta) (-l, -l)
    I = inertia_matrix(p, theta)
    # kinetic-energy cross terms with the global offset c = R b: I13 = -m2 c_y, I23 = m2 c_x
    np.testing.assert_allclose([I[0, 2], I[1, 2]], [-p.m2 * b[1], p.m2 * b[0]], rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(b), math.sqrt(2) * p.l, rtol=1e-12)


def test_l_exaggeration_is_reported():
    fig = D.draw_robot_geometry()
    g = fig.geometry
    ls = g["l_scale"]
    assert ls == 3
    np.testing.assert_allclose(np.linalg.norm(g["W1"] - g["W"]), ls * math.sqrt(2) * 0.02, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(g["W1_true"] - g["W"]), math.sqrt(2) * 0.02, rtol=1e-12)
    assert f"drawn $\\times${ls}" in _texts(fig)
    big = D.draw_robot_geometry(replace(TABLE2, l=0.1))
    assert big.geometry["l_scale"] == 1 and "to scale" in _texts(big)


def test_rejects_bad_input():
    with pytest.raises(TypeError):
        D.draw_robot_geometry({"d": 0.5})
    with pytest.raises(ValueError):
        D.draw_robot_geometry(theta_deg=float("nan"))


# ----------------------------------------------------------------------------- Fig. 2


def test_architecture_shows_config_values(base_config):
    import copy

    txt = _texts(D.draw_architecture())
    for s in (
        "Desired trajectory",
        "Sliding surfaces",
        "Fuzzy estimator",
        "Adaptive law",
        "Control law (Eq 44)",
        "Range reduction",
        "Wheel-torque map",
        "Saturation (Eq 27)",
        "AMR plant (Eq 1)",
        r"\gamma\,\mathrm{sign}(S_2)",
        "σ = 0.1",
        "= 1 N m",
        "1.6 × nominal",
    ):
        assert s in txt, s
    cfg = copy.deepcopy(base_config)
    cfg["control"]["sigma"] = 0.25
    cfg["control"]["tau_wheel_max"] = 2.5
    txt = _texts(D.draw_architecture(cfg))
    assert "σ = 0.25" in txt and "= 2.5 N m" in txt


def test_diagram_tables_fill_every_label_and_resolve_every_route():
    """Figs 1 and 2 are tables (fig1_data, fig2_data) drawn by diagram_kit: a label's placeholder
    without a value is an error, not a '<key>' printed on the figure; a route's coordinate is an
    edge of a block, a named point, an edge plus a distance or a midpoint."""
    from afhsm.study.paper import fig1_data, fig2_data
    from afhsm.study.paper.diagram_kit import coordinate, draw_items, fill

    assert fill("$d$ = <d> m", {"d": "0.25"}) == "$d$ = 0.25 m"
    with pytest.raises(KeyError, match="<eta>"):
        fill(r"$\eta$ = <eta> 1/s²", {"d": "0.25"})
    edges = {"A": {"l": 1.0, "cx": 2.0}, "yb": 0.5}
    assert coordinate("A.l", edges) == 1.0 and coordinate("yb", edges) == 0.5 and coordinate(3, edges) == 3
    assert coordinate(("A.cx", -0.45), edges) == 2.0 - 0.45
    assert coordinate(("mid", "A.l", "yb"), edges) == 0.75
    with pytest.raises(ValueError, match="unknown item kind 'blob'"):
        draw_items(None, [("blob", "W")], {}, {})

    # every block of Fig 2 is wired: each block name appears in some route
    def blocks_of(e):
        if isinstance(e, tuple):
            return set().union(*(blocks_of(x) for x in (e[1:] if e[0] == "mid" else e[:1])))
        return {e.split(".")[0]} if isinstance(e, str) and "." in e else set()

    names = {b[0] for b in fig2_data.BLOCKS}
    routed = set().union(*(blocks_of(e) for w in fig2_data.WIRES for p in w.get("route", ()) for e in p))
    assert names <= routed, names - routed
    # the four wheels of Fig 1 are drawn, each with its number
    assert [i[1] for i in fig1_data.ITEMS if i[0] == "wheel"] == ["c1", "c2", "c3", "c4"]
    assert [i[2] for i in fig1_data.ITEMS if i[0] == "text" and i[1].startswith("tag")] == ["1", "2", "3", "4"]
