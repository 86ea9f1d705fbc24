"""The reference check classifies a rerun: EXACT, NUMERIC, EDGE or DIFFERENT.

Each class is produced here by a constructed difference from a small finished run:
round-off (and a font change), an edge flip of a multiverse run and of a point on a
verdict threshold, a changed verdict; non-finite cells, a missing row and an extra
column are differences, never exceptions.  An ARM-like rerun (every number moved by
round-off, every PNG re-rendered) is NUMERIC.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from afhsm.plumbing._io import atomic_write_json  # noqa: E402
from afhsm.render import figdata  # noqa: E402
from afhsm.study import reference as R  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RUN_COLS = ["point", "scenario", "controller", "status", "t_stop", "rmse_x", "maxss_pos", "maxss_theta"]


def _write_csv(path: Path, cols, rows) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def _read_csv(path: Path):
    with path.open(newline="") as fh:
        r = csv.DictReader(fh)
        return r.fieldnames, list(r)


def _edit_csv(path: Path, fn) -> None:
    cols, rows = _read_csv(path)
    cols = fn(cols, rows) or cols
    _write_csv(path, cols, rows)


def _figure(path: Path, scale: float = 1.0, dpi: int = 50) -> None:
    fig, ax = plt.subplots()
    t = np.linspace(0.0, 1.0, 50)
    ax.plot(t, scale * np.sin(7 * t), label="SM")
    ax.fill_between(t, -scale * t, scale * t, alpha=0.3)
    ax.set_xlabel("t (s)")
    ax.legend()
    fig.savefig(path, dpi=dpi)
    figdata.save(fig, path)
    plt.close(fig)


@pytest.fixture
def run(tmp_path):
    res, figs, ref = tmp_path / "results", tmp_path / "figures", tmp_path / "reference"
    figs.mkdir()
    (res / "tables").mkdir(parents=True)
    shutil.copyfile(ROOT / "config" / "config.yaml", res / "config.yaml")
    _write_csv(
        res / "tables" / "summary.csv",
        ["scenario", "controller", "rmse_x", "energy"],
        [
            {"scenario": "triangle", "controller": "sm", "rmse_x": "0.000135", "energy": "3.0"},
            {"scenario": "triangle", "controller": "afhsm", "rmse_x": "0.00099", "energy": "0.66"},
        ],
    )
    runs = []
    for p in range(3):
        for ctl in ("sm", "afhsm"):
            runs.append(
                {
                    "point": p,
                    "scenario": "triangle",
                    "controller": ctl,
                    "status": "ok",
                    "t_stop": "77.0",
                    "rmse_x": f"{1e-4 * (p + 1) * (2 if ctl == 'sm' else 1)!r}",
                    "maxss_pos": "0.001",
                    "maxss_theta": "0.002",
                }
            )
    _write_csv(res / "multiverse" / "runs.csv", RUN_COLS, runs)
    verdicts = [
        {"point": p, "claim": "energy", "scenario": "triangle", "status": "reproduced", "holds": "True", "y": "-0.5"}
        for p in range(3)
    ]
    _write_csv(res / "multiverse" / "verdicts.csv", ["point", "claim", "scenario", "status", "holds", "y"], verdicts)
    _write_csv(
        res / "multiverse" / "hold_fractions.csv",
        ["claim", "scenario", "n", "holds", "fraction", "diverged"],
        [{"claim": "energy", "scenario": "triangle", "n": 3, "holds": 3, "fraction": "1.0", "diverged": 0}],
    )
    (res / "paper_check.json").write_text(
        json.dumps({"verdicts": [{"claim": "energy", "scenario": "triangle", "status": "reproduced"}]})
    )
    (res / "multiverse" / "joint.json").write_text(json.dumps({"fraction_all_hold": 0.0, "n_points": 3}))
    _write_csv(
        res / "multiverse" / "flip_points.csv",
        ["claim", "scenario", "choice", "flip_at", "default"],
        [
            {
                "claim": "energy",
                "scenario": "triangle",
                "choice": "control.adaptation_rate",
                "flip_at": "0.71",
                "default": "1",
            }
        ],
    )
    _figure(figs / "fig03.png")
    R.refresh(res, figs, ref)
    return res, figs, ref


def _check(run) -> dict:
    doc = R.compare(*run)
    atomic_write_json(run[0] / "reference_check.json", doc)  # strict JSON: no NaN ever reaches it
    return doc


def test_identical_is_exact(run):
    doc = _check(run)
    assert doc["class"] == "EXACT" and doc["exact"] and doc["match"]
    assert doc["figures"] == {"fig03.png": "equal"}


def test_round_off_and_a_font_change_are_numeric(run):
    res, figs, _ = run
    _edit_csv(res / "tables" / "summary.csv", lambda c, rows: rows[1].update(energy="0.6600000000001"))
    _figure(figs / "fig03.png", dpi=60)  # other PNG bytes (as a FreeType update gives), same data
    doc = _check(run)
    assert doc["class"] == "NUMERIC" and doc["match"] and not doc["exact"]
    assert doc["figures"]["fig03.png"] == "png_differs"


def test_an_arm_like_rerun_is_numeric(run):
    """Every number moved by round-off (1e-12) and every PNG re-rendered: NUMERIC, not DIFFERENT."""
    res, figs, _ = run

    def nudge(cols, rows):
        for r in rows:
            for k, v in r.items():
                try:
                    x = float(v)
                except ValueError:
                    continue
                if k not in ("point", "n", "holds", "diverged") and x != 0:
                    r[k] = repr(x * (1 + 1e-12))

    for rel in ("tables/summary.csv", "multiverse/runs.csv", "multiverse/verdicts.csv"):
        _edit_csv(res / rel, nudge)
    _figure(figs / "fig03.png", scale=1 + 1e-12, dpi=60)
    doc = _check(run)
    assert doc["class"] == "NUMERIC", doc["differences"]
    assert doc["figures"]["fig03.png"] == "png_differs"


def _diverge_point_1(res: Path) -> None:
    """AFHSM of point 1 diverges in this run (its reference twin keeps the fixture's peak unless edited)."""

    def flip(cols, rows):
        for r in rows:
            if r["point"] == "1" and r["controller"] == "afhsm":
                r.update(status="error_bound", t_stop="55.0", maxss_pos="10.0")

    _edit_csv(res / "multiverse" / "runs.csv", flip)
    _edit_csv(
        res / "multiverse" / "verdicts.csv",
        lambda c, rows: rows[1].update(status="diverged: afhsm", holds="False", y="4.605170185988092"),
    )
    _edit_csv(res / "multiverse" / "hold_fractions.csv", lambda c, rows: rows[0].update(holds=2, diverged=1))


def test_a_run_on_the_divergence_edge_is_edge(run, tmp_path):
    res, figs, ref = run

    # the reference's twin of the diverging run was already far out: 6 m of a 10 m bound
    def far_out(cols, rows):
        for r in rows:
            if r["point"] == "1" and r["controller"] == "afhsm":
                r["maxss_pos"] = "6.0"

    _edit_csv(ref / "multiverse" / "runs.csv", far_out)
    _diverge_point_1(res)
    doc = _check(run)
    assert doc["class"] == "EDGE" and not doc["match"], doc["differences"]
    div = [e for e in doc["edge"] if "run" in e]
    assert div == [{"kind": "divergence", "run": "1/triangle/afhsm", "distance": 0.4, "status": "ok -> error_bound"}]
    assert any(e.get("point") == "1/energy/triangle" for e in doc["edge"])


def test_a_tracking_run_that_diverges_is_different(run):
    """The twin tracked to 1 mm after the transient: far from the bound, so the flip is no edge."""
    res, _, _ = run
    _diverge_point_1(res)
    doc = _check(run)
    assert doc["class"] == "DIFFERENT" and not doc["match"]
    assert any("runs.csv: 1/triangle/afhsm" in d for d in doc["differences"])


@pytest.mark.parametrize("ref_status", ["error_bound", "nonfinite"])
def test_a_run_diverging_in_both_is_edge(run, ref_status):
    """Diverging in both, at another time: the metrics up to the stop carry amplified round-off."""
    res, _, ref = run

    def stop(status, t):
        def fn(cols, rows):
            for r in rows:
                if r["point"] == "1" and r["controller"] == "afhsm":
                    r.update(status=status, t_stop=t, rmse_x="3.0")

        return fn

    _edit_csv(ref / "multiverse" / "runs.csv", stop(ref_status, "50.0"))
    _edit_csv(res / "multiverse" / "runs.csv", stop("error_bound", "55.0"))
    doc = _check(run)
    assert doc["class"] == "EDGE", doc["differences"]
    assert doc["edge"] == [
        {"kind": "divergence", "run": "1/triangle/afhsm", "distance": 0.0, "status": f"{ref_status} -> error_bound"}
    ]


def test_a_changed_text_cell_of_a_run_is_different(run):
    res, _, _ = run

    def relabel(cols, rows):
        rows[0]["rmse_x"] = "n/a"

    _edit_csv(res / "multiverse" / "runs.csv", relabel)
    assert _check(run)["class"] == "DIFFERENT"


def test_a_point_on_a_verdict_threshold_is_edge(run):
    res, _, ref = run
    for root, y, status, holds in ((ref, "1e-13", "inconclusive", "False"), (res, "-1e-13", "reproduced", "True")):
        _edit_csv(
            root / "multiverse" / "verdicts.csv",
            lambda c, rows, s=status, h=holds, y=y: rows[2].update(status=s, holds=h, y=y),
        )
    _edit_csv(ref / "multiverse" / "hold_fractions.csv", lambda c, rows: rows[0].update(holds=2))
    doc = _check(run)
    assert doc["class"] == "EDGE", doc["differences"]
    assert doc["edge"][0]["kind"] == "threshold" and doc["edge"][0]["distance"] == pytest.approx(2e-13)


def test_a_hold_count_no_point_explains_is_different(run):
    res, _, _ = run
    _edit_csv(res / "multiverse" / "hold_fractions.csv", lambda c, rows: rows[0].update(holds=2))
    doc = _check(run)
    assert doc["class"] == "DIFFERENT"


def test_a_changed_verdict_is_different(run):
    res, _, _ = run
    (res / "paper_check.json").write_text(
        json.dumps({"verdicts": [{"claim": "energy", "scenario": "triangle", "status": "not_reproduced"}]})
    )
    doc = _check(run)
    assert doc["class"] == "DIFFERENT"
    assert any("status changed for energy/triangle" in d for d in doc["differences"])


def test_changed_figure_data_is_different(run):
    res, figs, _ = run
    _figure(figs / "fig03.png", scale=1.01)
    doc = _check(run)
    assert doc["class"] == "DIFFERENT" and doc["figures"]["fig03.png"] == "data_differs"


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_cells_are_differences(run, value):
    res, _, _ = run
    _edit_csv(res / "tables" / "summary.csv", lambda c, rows: rows[0].update(energy=value))
    doc = _check(run)
    assert doc["class"] == "DIFFERENT"
    assert doc["metrics"]["tables/summary.csv"]["triangle/sm/energy"] == "inf"
    assert any("triangle/sm energy" in d for d in doc["differences"])


def test_nan_against_nan_is_equal(run):
    res, figs, ref = run
    for root in (res, ref):
        _edit_csv(root / "tables" / "summary.csv", lambda c, rows: rows[0].update(energy="nan"))
    assert _check(run)["class"] == "EXACT"


def test_a_missing_row_and_an_extra_column_are_differences(run):
    res, _, _ = run
    _edit_csv(res / "tables" / "summary.csv", lambda c, rows: rows.pop())
    doc = _check(run)
    assert doc["class"] == "DIFFERENT" and any(
        "row triangle/afhsm only in the reference" in d for d in doc["differences"]
    )

    def extra(cols, rows):
        for r in rows:
            r["new_metric"] = "1.0"
        return [*cols, "new_metric"]

    _edit_csv(res / "multiverse" / "runs.csv", extra)
    doc = _check(run)
    assert any("column 'new_metric' only in this run" in d for d in doc["differences"])


def test_runs_with_a_gain_rule_column_name_the_rule_and_explain_only_its_verdicts(run, tmp_path):
    """runs.csv of a run with multiverse.gain_rules: rows keyed by rule; verdicts.csv judges the fair rule."""
    res, figs, ref = run

    def with_rule(rule):
        def add(cols, rows):
            for r in rows:
                r["gain_rule"] = rule
            return [cols[0], "gain_rule", *cols[1:]]

        return add

    def far_out(cols, rows):
        for r in rows:
            if r["point"] == "1" and r["controller"] == "afhsm":
                r["maxss_pos"] = "6.0"

    _edit_csv(ref / "multiverse" / "runs.csv", far_out)
    for d in (ref, res):
        _edit_csv(d / "multiverse" / "runs.csv", with_rule("fair"))
    _diverge_point_1(res)
    doc = _check(run)
    assert doc["class"] == "EDGE", doc["differences"]
    assert [e["run"] for e in doc["edge"] if "run" in e] == ["1/fair/triangle/afhsm"]
    # the same divergence under another rule explains no change of a fair verdict
    for d in (ref, res):
        _edit_csv(d / "multiverse" / "runs.csv", lambda c, rows: [r.update(gain_rule="equal_sm") for r in rows] and c)
    doc = _check(run)
    assert doc["class"] == "DIFFERENT" and any("verdicts.csv: 1/energy/triangle" in d for d in doc["differences"])


def test_a_changed_joint_fraction_is_no_match(run):
    res, _, _ = run
    (res / "multiverse" / "joint.json").write_text(json.dumps({"fraction_all_hold": 0.9, "n_points": 3}))
    doc = _check(run)
    assert doc["class"] == "DIFFERENT" and not doc["match"] and not doc["exact"]
    assert any("fraction_all_hold 0.0 -> 0.9" in d for d in doc["derived_differences"])


def test_a_moved_flip_point_is_no_match(run):
    res, _, _ = run
    _edit_csv(res / "multiverse" / "flip_points.csv", lambda c, rows: rows[0].update(flip_at="0.74"))
    doc = _check(run)
    assert doc["class"] == "DIFFERENT" and not doc["match"]
    assert any("flip_points.csv" in d and "flip_at" in d for d in doc["differences"])
    # and the unchanged run still matches: the check can pass
    _edit_csv(res / "multiverse" / "flip_points.csv", lambda c, rows: rows[0].update(flip_at="0.71"))
    assert _check(run)["match"]
