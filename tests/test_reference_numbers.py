"""The reference check judges the numbers inside text and JSON cells as numbers.

A cell such as ``fronts/runs.csv``'s ``overrides`` (``{"eta": 0.5, "gamma": [...]}``) holds
numbers in a text.  Compared as text, a last-bit change of one of them (NumPy's SIMD ``power``
on another CPU) made a whole rerun DIFFERENT.  Here each cell's numbers are compared with the
tolerance of the numeric cells, the text around them as text: a change in the last bits is
NUMERIC, a change beyond the tolerance, of the text or of the count of numbers is DIFFERENT,
and an identical cell EXACT.  The same holds for the JSON files the check reads and for the
texts of the figure data.  Every case pairs its difference with a twin that is NUMERIC (so it
fails where numbers inside texts are compared as text).
"""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from afhsm.study import reference as R

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "reference" / "fronts" / "runs.csv"
NEAR = '{"gamma_scale": 1.1943215116604917}'  # this run (AVX-512)
FAR = '{"gamma_scale": 1.194321511660492}'  # the reference (AVX2)
#: rows of reference/fronts/runs.csv with numbers in their overrides (all but the two default runs)
N_MOVED = 1300
COLS = ["scenario", "controller", "setting", "gamma_scale", "overrides"]


def _write_runs(path: Path, cells: list[str]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(COLS)
        for i, cell in enumerate(cells):
            w.writerow(["triangle", "afhsm", f"s{i}", "1.0", cell])


@pytest.fixture
def run(tmp_path):
    """A small finished run with a fronts table and a figure whose data has a text; its reference."""
    res, figs, ref = tmp_path / "results", tmp_path / "figures", tmp_path / "reference"
    (res / "tables").mkdir(parents=True)
    figs.mkdir()
    shutil.copyfile(ROOT / "config" / "config.yaml", res / "config.yaml")
    (res / "tables" / "summary.csv").write_text("scenario,controller,energy\ntriangle,sm,3.0\n")
    (res / "paper_check.json").write_text(
        json.dumps({"verdicts": [{"claim": "energy", "scenario": "triangle", "status": "reproduced"}]})
    )
    (res / "multiverse").mkdir()
    (res / "multiverse" / "joint.json").write_text(
        json.dumps({"fraction_all_hold": 0.025, "interval": [0.0019230769230769232, 0.06346153846153846]})
    )
    _write_runs(res / "fronts" / "runs.csv", [FAR])
    (figs / "fig03.png").write_bytes(b"\x89PNG fake")
    _figure_texts(figs, ["X position (m)", "ratio_max 1.194321511660492"])
    R.refresh(res, figs, ref)
    return res, figs, ref


def _figure_texts(figs: Path, texts: list[str]) -> None:
    doc = {"sha256": "sha of " + "|".join(texts), "arrays": {"ax0/limits": [4, 0.0, 1.0, 0.5, 0.6]}, "texts": texts}
    (figs / "fig03.data.json").write_text(json.dumps(doc))


def _cell(run, cell: str) -> dict:
    res = run[0]
    _write_runs(res / "fronts" / "runs.csv", [cell])
    return R.compare(*run)


# ---------------------------------------------------------------- one cell


def test_a_last_bit_change_inside_a_json_cell_is_numeric(run):
    doc = _cell(run, NEAR)
    assert doc["class"] == "NUMERIC" and doc["match"] and not doc["exact"], doc["differences"]
    assert doc["differences"] == [] and doc["difference_table"] == []
    d = doc["metrics"]["fronts/runs.csv"]["triangle/afhsm/s0/overrides"]
    assert 0 < d < 1e-15  # the 1-ulp difference, recorded as numeric cells' are


def test_a_number_off_by_1e_3_inside_a_json_cell_is_different(run):
    assert _cell(run, NEAR)["class"] == "NUMERIC"  # its twin within the tolerance
    off = json.dumps({"gamma_scale": 1.194321511660492 * (1 + 1e-3)})
    doc = _cell(run, off)
    assert doc["class"] == "DIFFERENT" and not doc["match"]
    (row,) = doc["difference_table"]
    assert (row["file"], row["row"], row["field"]) == ("fronts/runs.csv", "triangle/afhsm/s0", "overrides")
    assert (row["recorded"], row["now"]) == (FAR, off)
    assert row["rel"] == pytest.approx(1e-3 / (1 + 1e-3)) and not row["derived"]
    assert row["text"] == doc["differences"][0] and "overrides" in row["text"]


def test_the_tolerance_is_that_of_the_numeric_cells(run):
    """Just inside rtol NUMERIC, just outside DIFFERENT, as for a cell that is a number."""
    x = 1.194321511660492
    assert _cell(run, json.dumps({"gamma_scale": x * (1 + 0.9 * R.RTOL)}))["class"] == "NUMERIC"
    assert _cell(run, json.dumps({"gamma_scale": x * (1 + 1.1 * R.RTOL)}))["class"] == "DIFFERENT"


@pytest.mark.parametrize(
    "other",
    [
        '{"gamma_scale2": 1.1943215116604917}',  # another key around an equal number
        '{"gamma_scale": 1.1943215116604917, "eta": 0.5}',  # a key more
        '{"gamma_scale": [1.1943215116604917]}',  # another shape
        '{"gamma_scale": "1.1943215116604917"}',  # a string, not a number
        "gamma_scale 1.1943215116604917",  # not JSON any more
    ],
)
def test_different_text_around_equal_numbers_is_different(run, other):
    assert _cell(run, NEAR)["class"] == "NUMERIC"
    doc = _cell(run, other)
    assert doc["class"] == "DIFFERENT", other
    assert doc["difference_table"][0]["rel"] is None  # no relative difference: the texts differ


@pytest.mark.parametrize(
    ("recorded", "near", "other"),
    [
        ('{"gamma": [0.1, 0.2]}', '{"gamma": [0.1, 0.20000000000000004]}', '{"gamma": [0.1, 0.2, 0.3]}'),
        ("between 0.1 and 0.2 s", "between 0.1 and 0.20000000000000004 s", "between 0.1 and 0.2 and 0.3 s"),
        ("between 0.1 and 0.2 s", "between 0.1 and 0.20000000000000004 s", "between 0.1 and s"),
    ],
)
def test_a_different_count_of_numbers_is_different(run, recorded, near, other):
    _write_runs(run[2] / "fronts" / "runs.csv", [recorded])
    assert _cell(run, near)["class"] == "NUMERIC"
    assert _cell(run, other)["class"] == "DIFFERENT"


def test_an_identical_cell_is_exact_and_its_numbers_are_recorded(run):
    doc = _cell(run, FAR)
    assert doc["class"] == "EXACT" and doc["exact"]
    assert doc["metrics"]["fronts/runs.csv"]["triangle/afhsm/s0/overrides"] == 0.0


def _pair(run, recorded: str, now: str) -> dict:
    _write_runs(run[2] / "fronts" / "runs.csv", [recorded])
    _write_runs(run[0] / "fronts" / "runs.csv", [now])
    return R.compare(*run)


def test_nan_against_nan_and_inf_against_inf_inside_cells_are_numeric(run):
    rec = '{"a": NaN, "b": Infinity, "c": -Infinity, "d": 1.194321511660492} and nan, inf'
    now = '{"a": NaN, "b": Infinity, "c": -Infinity, "d": 1.1943215116604917} and nan, inf'
    doc = _pair(run, rec, now)
    assert doc["class"] == "NUMERIC", doc["differences"]
    assert 0 < doc["metrics"]["fronts/runs.csv"]["triangle/afhsm/s0/overrides"] < 1e-15
    assert _pair(run, "nan and -inf, 1.194321511660492", "nan and -inf, 1.1943215116604917")["class"] == "NUMERIC"


@pytest.mark.parametrize(("recorded", "now"), [("NaN", "1.0"), ("Infinity", "-Infinity"), ("-Infinity", "1e308")])
def test_a_non_finite_number_against_another_inside_a_cell_is_different(run, recorded, now):
    """Anything against a non-finite number is a difference of relative size inf, as in a numeric cell."""

    def cell(a, d):
        return f'{{"a": {a}, "d": {d}}}'

    assert _pair(run, cell(recorded, 1.194321511660492), cell(recorded, 1.1943215116604917))["class"] == "NUMERIC"
    doc = _pair(run, cell(recorded, 1.194321511660492), cell(now, 1.1943215116604917))
    assert doc["class"] == "DIFFERENT"
    assert doc["metrics"]["fronts/runs.csv"]["triangle/afhsm/s0/overrides"] == "inf"
    assert doc["difference_table"][0]["rel"] == "inf"
    json.dumps(doc, allow_nan=False)  # strict JSON: no NaN reaches the check's document


# ---------------------------------------------------------------- the tokenizer


def test_the_tokenizer():
    texts, numbers = R.tokens('{"eta": -0.5, "g": [1e-3, +2E+05, .5, 7., inf, -Infinity, NaN]} fig03 s0.03_eta0.5')
    assert texts == ['{"eta": ', ', "g": [', ", ", ", ", ", ", ", ", ", ", ", ", "]} fig03 s0.03_eta0.5"]
    assert numbers[:5] == [-0.5, 1e-3, 2e5, 0.5, 7.0] and numbers[5:7] == [math.inf, -math.inf]
    assert math.isnan(numbers[7])
    # digits glued to a name are part of the name, inf and nan inside a word are text
    assert R.tokens("fig03 information nano gamma_x2") == (["fig03 information nano gamma_x2"], [])
    assert R.cell_rel("fig03", "fig3") is None and R.cell_rel("s0.03", "s0.030") is None
    assert R.cell_rel("1.0 s", "1 s") == 0.0 and R.cell_rel(NEAR, FAR) < 1e-15


# ---------------------------------------------------------------- the real overrides column


def _perturbed(step) -> str:
    """reference/fronts/runs.csv with every number of its ``overrides`` column moved by ``step``."""

    def move(v):
        if isinstance(v, dict):
            return {k: move(x) for k, x in v.items()}
        if isinstance(v, list):
            return [move(x) for x in v]
        assert isinstance(v, float)
        return float(step(v))

    with RUNS.open(newline="") as fh:
        reader = csv.DictReader(fh)
        cols, rows = reader.fieldnames, list(reader)
    n = 0
    for r in rows:
        before = r["overrides"]
        assert json.dumps(json.loads(before)) == before  # the file's own spelling
        r["overrides"] = json.dumps(move(json.loads(before)))
        n += before != r["overrides"]
    assert n == N_MOVED  # every row's overrides but the two default runs' ({})
    from io import StringIO

    out = StringIO()
    w = csv.DictWriter(out, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return out.getvalue()


@pytest.fixture
def fronts(run):
    res, figs, ref = run
    shutil.copyfile(RUNS, res / "fronts" / "runs.csv")
    R.refresh(res, figs, ref)
    assert R.compare(*run)["class"] == "EXACT"
    return run


def test_the_overrides_moved_by_one_ulp_are_numeric(fronts):
    res = fronts[0]
    (res / "fronts" / "runs.csv").write_text(_perturbed(lambda x: np.nextafter(x, np.inf)))
    doc = R.compare(*fronts)
    assert doc["class"] == "NUMERIC" and doc["match"], doc["differences"][:3]
    assert len(doc["differences"]) == 0 and doc["difference_table"] == []
    cells = {k: v for k, v in doc["metrics"]["fronts/runs.csv"].items() if k.endswith("/overrides")}
    assert len(cells) == N_MOVED and 0 < max(cells.values()) < 1e-15


def _numbers(v):
    if isinstance(v, dict):
        return [x for u in v.values() for x in _numbers(u)]
    if isinstance(v, list):
        return [x for u in v for x in _numbers(u)]
    return [v]


def test_the_overrides_moved_by_1e_6_are_different(fronts):
    """Moved by 1e-6 (absolute): DIFFERENT, one row per cell with a number below 1 (moved by more
    than rtol relative), each with its largest relative difference."""
    res = fronts[0]
    (res / "fronts" / "runs.csv").write_text(_perturbed(lambda x: x + 1e-6))
    doc = R.compare(*fronts)
    assert doc["class"] == "DIFFERENT" and not doc["match"]
    with RUNS.open(newline="") as fh:
        cells = {
            f"{r['scenario']}/{r['controller']}/{r['setting']}": _numbers(json.loads(r["overrides"]))
            for r in csv.DictReader(fh)
        }
    want = {k: max(1e-6 / (abs(x) + 1e-6) for x in v) for k, v in cells.items() if v}
    want = {k: d for k, d in want.items() if d > R.RTOL}
    assert len(want) > 250
    rows = doc["difference_table"]
    assert {r["row"]: r["rel"] for r in rows} == pytest.approx(want, rel=1e-6)
    assert {r["field"] for r in rows} == {"overrides"} and {r["file"] for r in rows} == {"fronts/runs.csv"}
    assert len(doc["differences"]) == len(want)


def test_the_overrides_moved_beyond_rtol_relative_are_different(fronts):
    """Every number moved by 2 rtol relative: every row with numbers differs.  (Moved by 1e-6
    relative, a number is rtol / (1 + rtol) from its reference: within the tolerance, NUMERIC.)"""
    res = fronts[0]
    (res / "fronts" / "runs.csv").write_text(_perturbed(lambda x: x * (1 + 2 * R.RTOL)))
    doc = R.compare(*fronts)
    assert doc["class"] == "DIFFERENT" and len(doc["differences"]) == N_MOVED
    (res / "fronts" / "runs.csv").write_text(_perturbed(lambda x: x * (1 + R.RTOL)))
    assert R.compare(*fronts)["class"] == "NUMERIC"


# ---------------------------------------------------------------- the JSON files and the figure data


def test_a_json_file_judges_its_lists_as_numbers(run):
    res = run[0]
    p = res / "multiverse" / "joint.json"
    doc = json.loads(p.read_text())
    doc["interval"] = [float(np.nextafter(x, np.inf)) for x in doc["interval"]]
    p.write_text(json.dumps(doc))
    assert R.compare(*run)["class"] == "NUMERIC"
    doc["interval"][1] *= 1 + 1e-3
    p.write_text(json.dumps(doc))
    out = R.compare(*run)
    assert out["class"] == "DIFFERENT" and any("interval" in d for d in out["derived_differences"])
    (row,) = out["difference_table"]
    assert row["file"] == "multiverse/joint.json" and row["field"] == "interval" and row["derived"]
    assert row["rel"] == pytest.approx(1e-3 / (1 + 1e-3), rel=1e-6)


def test_a_figure_text_judges_its_numbers_as_numbers(run):
    figs = run[1]
    (figs / "fig03.png").write_bytes(b"\x89PNG redrawn")  # another text: other PNG bytes
    _figure_texts(figs, ["X position (m)", "ratio_max 1.1943215116604917"])
    doc = R.compare(*run)
    assert doc["class"] == "NUMERIC" and doc["figures"]["fig03.png"] == "png_differs", doc["differences"]
    _figure_texts(figs, ["X position (m)", "ratio_max 1.2"])
    doc = R.compare(*run)
    assert doc["class"] == "DIFFERENT" and doc["figures"]["fig03.png"] == "data_differs"
    _figure_texts(figs, ["Y position (m)", "ratio_max 1.1943215116604917"])
    assert R.compare(*run)["class"] == "DIFFERENT"


def test_the_reference_against_itself_is_exact(tmp_path):
    """The committed reference/ compared with a copy of itself as the run: EXACT (its tables,
    JSON files and figure data; the PNGs are stand-ins whose hashes the copy's manifest records)."""
    import hashlib

    res, figs, ref = tmp_path / "results", tmp_path / "figures", tmp_path / "reference"
    shutil.copytree(ROOT / "reference", ref)
    res.mkdir()
    figs.mkdir()
    for rel in (*R.TABLES, *R.JSONS):
        if (ref / rel).is_file():
            (res / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(ref / rel, res / rel)
    shutil.copyfile(ROOT / "config" / "config.yaml", res / "config.yaml")
    manifest = json.loads((ref / "manifest.json").read_text())
    for name in set(manifest["figures"]) | set(manifest["figure_data"]):
        (figs / name).write_bytes(name.encode())
        manifest["figures"][name] = hashlib.sha256(name.encode()).hexdigest()
        if name in manifest["figure_data"]:
            shutil.copyfile(ref / "figures" / manifest["figure_data"][name], figs / name.replace(".png", ".data.json"))
    (ref / "manifest.json").write_text(json.dumps(manifest))
    doc = R.compare(res, figs, ref)
    if not doc["comparable"]:
        pytest.skip("config/config.yaml is no longer the reference's configuration")
    assert doc["class"] == "EXACT", doc["differences"][:3]
    assert doc["difference_table"] == []


def test_the_overrides_this_cpu_computes_match_the_reference(fronts):
    """The settings columns of reference/fronts/runs.csv recomputed here (``np.logspace`` is
    NumPy's SIMD ``power``: on AVX-512 24 cells get other last bits than the AVX2 reference's):
    EXACT or NUMERIC, never DIFFERENT."""
    from afhsm.config import load_config
    from afhsm.study.fronts import runs as F

    res = fronts[0]
    cfg = load_config(res / "config.yaml")
    with RUNS.open(newline="") as fh:
        reader = csv.DictReader(fh)
        cols, rows = reader.fieldnames, list(reader)
    here = {(sc, ctl, sid): (s, kw) for sc in ("triangle", "convex") for ctl, sid, s, kw in F.settings(cfg, sc)}
    for r in rows:
        point, kw = here[(r["scenario"], r["controller"], r["setting"])]
        r["overrides"] = json.dumps(kw, sort_keys=True)
        r["gamma_scale"] = repr(float(point["gamma_scale"]))
    with (res / "fronts" / "runs.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    doc = R.compare(*fronts)
    assert doc["class"] in ("EXACT", "NUMERIC"), doc["differences"][:3]
