"""Every reader of a table refuses a row given twice or missing, naming the key; an input that
is not UTF-8 text, or is empty, is refused naming the file and the argument.

What broke: an altered duplicate row placed before the real one in the reference's summary
table was never compared (a dict of the rows kept the last one); ``afhsm summary analyse`` given one run
twice wrote it twice and left a pair out; shards, fronts runs and Monte Carlo draws with a row
twice or missing, and the paper check's tables with a row twice, were read as if whole; a file
of non-UTF-8 bytes given to each of the ten commands that read one got Python's codec message
with no file or argument named; an empty shard was an IndexError.  Each call
runs in-process (``afhsm.cli.main`` / ``paper_check.cli.main``, as tests/test_cli_errors.py)
and must exit 2 with one short line naming what it says, and leave no output file.  The
inputs are small or taken from ``reference/`` (the committed default run); no call reaches
a simulation (a guard makes any numba compilation raise, which would show as exit 1).
"""

from __future__ import annotations

import csv
import json
import re
import shutil
from pathlib import Path

import pytest
import yaml

from tests.test_cli_errors import MAX_LINE, _argv, call, no_simulation  # noqa: F401  (a fixture)

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "reference"
CONFIG = ROOT / "config" / "config.yaml"
ASSUMPTIONS = ROOT / "config" / "assumptions.yaml"
CLAIMS = ROOT / "paper_check" / "claims.yaml"

#: bytes that are not UTF-8 (0xff never occurs in UTF-8), after a valid first line
NOT_UTF8 = b"scenario,controller\n\xff\xfe,sm\n"


def _lines(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines(keepends=True)


def _variants(d: Path, name: str, source: Path, dup: int, drop: int) -> None:
    """``name.csv`` (a copy of ``source``), ``name_dup.csv`` (line ``dup`` again at the end)
    and ``name_miss.csv`` (without line ``drop``)."""
    lines = _lines(source)
    (d / f"{name}.csv").write_text("".join(lines))
    (d / f"{name}_dup.csv").write_text("".join([*lines, lines[dup]]))
    (d / f"{name}_miss.csv").write_text("".join(lines[:drop] + lines[drop + 1 :]))


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """Inputs by name; ``{name}`` in a case's argv is replaced by the path."""
    from afhsm.config import load_config
    from afhsm.physics.metrics import METRIC_NAMES, WINDOW_NAMES
    from afhsm.study.multiverse.runs import design_rows, load_choices, make_design, write_csv

    d = tmp_path_factory.mktemp("table_inputs")
    (d / "bad.csv").write_bytes(NOT_UTF8)
    (d / "bad.yaml").write_bytes(b"scenarios:\n  triangle: \xff\n")
    (d / "bad.md").write_bytes((ROOT / "README.md").read_bytes() + b"\n\xff\n")
    (d / "empty.csv").write_text("")
    # the multiverse: the default design (SALib, no simulation) and the reference's runs and flips
    cfg = load_config(CONFIG)
    choices = load_choices(ASSUMPTIONS, cfg)
    design = design_rows(choices, make_design(choices, cfg["multiverse"]), int(cfg["multiverse"]["seed"]))
    write_csv(d / "design.csv", design)
    _variants(d, "design", d / "design.csv", dup=2, drop=2)
    _variants(d, "mv_runs", REF / "multiverse" / "runs.csv", dup=6, drop=6)
    _variants(d, "flips", REF / "multiverse" / "flip_points_by_rule.csv", dup=3, drop=3)
    _variants(d, "by_rule", REF / "tables" / "verdicts_by_rule.csv", dup=2, drop=2)
    # the fronts: the reference's runs, one file per scenario as the pipeline gives them
    lines = _lines(REF / "fronts" / "runs.csv")
    for sc in ("triangle", "convex"):
        (d / f"fronts_{sc}.csv").write_text("".join([lines[0], *(x for x in lines[1:] if x.startswith(f"{sc},"))]))
    _variants(d, "fronts_convex", d / "fronts_convex.csv", dup=5, drop=5)
    # the Monte Carlo: 2 levels x 2 draws x 2 scenarios x 2 controllers of made-up metrics
    rcfg = yaml.safe_load(CONFIG.read_text())
    rcfg["robustness"].update(levels=[0.0, 0.2], draws_per_level=2, shard_size=1)
    (d / "rcfg.yaml").write_text(yaml.safe_dump(rcfg))
    head = ["level", "u", "draw", "scenario", "controller", "status", "f_d", "f_m2", "f_I2", *METRIC_NAMES]
    rows = [
        [lv, 0.2 * lv, k, sc, ctl, 0, 1.0, 1.0, 1.0, *[1.0 if ctl == "sm" else 0.5] * len(METRIC_NAMES)]
        for lv in (0, 1)
        for k in (0, 1)
        for sc in ("triangle", "convex")
        for ctl in ("sm", "afhsm")
    ]
    with (d / "mc_src.csv").open("w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows([head, *rows])
    _variants(d, "mc", d / "mc_src.csv", dup=3, drop=6)
    # the paper check's tables with a row twice
    for name in ("summary", "resolution", "equal_gain"):
        _variants(d, name, REF / "tables" / f"{name}.csv", dup=1, drop=1)
    # afhsm summary analyse: the metrics JSON of four runs
    for sc in ("triangle", "convex"):
        for ctl in ("sm", "afhsm"):
            doc = {"scenario": sc, "controller": ctl, "metrics": dict.fromkeys(METRIC_NAMES + WINDOW_NAMES, 0.1)}
            (d / f"{sc}_{ctl}.json").write_text(json.dumps(doc))
    # results folders for readme-tables: a table twice, a table empty, a JSON not UTF-8
    for name in ("res_dup", "res_empty", "res_bad"):
        shutil.copytree(REF, d / name)
    hf = d / "res_dup" / "multiverse" / "hold_fractions.csv"
    hf.write_text("".join([*_lines(hf), _lines(hf)[1]]))
    (d / "res_empty" / "multiverse" / "hold_fractions.csv").write_text("")
    joint = d / "res_bad" / "multiverse" / "joint.json"
    joint.write_bytes(joint.read_bytes()[:40] + b"\xff" + joint.read_bytes()[40:])
    out = {p.name: str(p) for p in d.iterdir()}
    out |= {"config": str(CONFIG), "assumptions": str(ASSUMPTIONS), "claims": str(CLAIMS), "reference": str(REF)}
    out |= {"summary": str(REF / "tables" / "summary.csv"), "resolution": str(REF / "tables" / "resolution.csv")}
    return out


PC = ["paper-check", "--config", "{config}", "--json", "{out}/pc.json"]
PCS = [*PC, "--summary", "{summary}", "--resolution", "{resolution}"]
MVA = ["multiverse", "analyse", "--config", "{config}", "--assumptions", "{assumptions}", "--claims", "{claims}", "--design", "{design.csv}", "--out", "{out}/mv", "--out-variant", "{out}/mv/v.yaml"]  # fmt: skip
MVR = ["multiverse", "run", "--config", "{config}", "--assumptions", "{assumptions}", "--shard", "0", "--shards", "1", "--out", "{out}/r.csv"]  # fmt: skip
RA = ["robustness", "analyse", "--config", "{rcfg.yaml}", "--claims", "{claims}", "--out", "{out}/h.csv"]
FA = ["fronts", "analyse", "--config", "{config}", "--claims", "{claims}", "--out", "{out}/fronts"]
RT = ["docs", "update", "--readme", "{out}/README.md", "--docs", "{out}/docs"]

# (id, argv, needles the one line of stderr must all contain)
NOT_UTF8_CASES = [
    ("paper-check --summary", [*PC, "--summary", "{bad.csv}"], ["argument --summary", "bad.csv"]),
    ("paper-check --claims", [*PCS, "--claims", "{bad.yaml}"], ["argument --claims", "bad.yaml"]),
    ("paper-check --resolution", [*PC, "--summary", "{summary}", "--resolution", "{bad.csv}"], ["argument --resolution", "bad.csv"]),
    ("paper-check --equal-gain", [*PCS, "--equal-gain", "{bad.csv}"], ["argument --equal-gain", "bad.csv"]),
    ("robustness analyse", [*RA, "{mc.csv}", "{bad.csv}"], ["argument shards", "bad.csv"]),
    ("multiverse design", ["multiverse", "design", "--config", "{config}", "--assumptions", "{bad.yaml}", "--out", "{out}/d.csv"], ["argument --assumptions", "bad.yaml"]),
    ("multiverse run", [*MVR, "--design", "{bad.csv}"], ["argument --design", "bad.csv"]),
    ("multiverse analyse", [*MVA, "--runs", "{mv_runs.csv}", "{bad.csv}", "--flips", "{flips.csv}"], ["argument --runs", "bad.csv"]),
    ("fronts analyse", [*FA, "{fronts_triangle.csv}", "{bad.csv}"], ["argument runs", "bad.csv"]),
    ("docs update --readme", ["docs", "update", "--results", "{reference}", "--readme", "{bad.md}", "--check"], ["argument --readme", "bad.md"]),
    ("docs update --results", [*RT, "--results", "{res_bad}"], ["argument --results", "joint.json"]),
]  # fmt: skip

EMPTY_CASES = [
    ("robustness analyse", [*RA, "{empty.csv}"], ["argument shards", "empty.csv", "empty"]),
    ("fronts analyse", [*FA, "{fronts_triangle.csv}", "{empty.csv}"], ["argument runs", "empty.csv", "empty"]),
    ("multiverse analyse --runs", [*MVA, "--runs", "{mv_runs.csv}", "{empty.csv}", "--flips", "{flips.csv}"], ["argument --runs", "empty.csv", "empty"]),
    ("paper-check --equal-gain", [*PCS, "--equal-gain", "{empty.csv}"], ["argument --equal-gain", "empty.csv", "empty"]),
    ("docs update --results", [*RT, "--results", "{res_empty}"], ["argument --results", "hold_fractions.csv", "empty"]),
]  # fmt: skip

ROW_CASES = [
    # afhsm summary analyse: SM's run twice (and AFHSM's missing), and a scenario without AFHSM's run
    ("summary analyse: a run twice", ["summary", "analyse", "{triangle_sm.json}", "{triangle_sm.json}", "{convex_sm.json}", "{convex_afhsm.json}", "--out", "{out}/s.csv"], ["argument runs", "duplicate run scenario='triangle', controller='sm'", "triangle_sm.json (run 1 of 4) and", "(run 2 of 4)"]),
    ("summary analyse: a pair missing", ["summary", "analyse", "{triangle_sm.json}", "{convex_sm.json}", "{convex_afhsm.json}", "--out", "{out}/s.csv"], ["argument runs", "no run scenario='triangle', controller='afhsm'"]),
    # the multiverse: the design, the shards' runs, the flip-point parts, the verdicts by rule
    ("multiverse run: a design point twice", [*MVR, "--design", "{design_dup.csv}"], ["argument --design", "design_dup.csv", "duplicate row point='1'", "line 3 and line"]),
    ("multiverse run: a design point missing", [*MVR, "--design", "{design_miss.csv}"], ["argument --design", "design_miss.csv", "is point '2', expected 1"]),
    ("multiverse analyse: a run twice", [*MVA, "--runs", "{mv_runs_dup.csv}", "--flips", "{flips.csv}"], ["argument --runs", "mv_runs_dup.csv", "duplicate row point='1', gain_rule='fair', scenario='convex', controller='afhsm'", "line 7 and line 2082"]),
    ("multiverse analyse: a run in two shards", [*MVA, "--runs", "{mv_runs.csv}", "{mv_runs_dup.csv}", "--flips", "{flips.csv}"], ["argument --runs", "mv_runs.csv line 2 and", "mv_runs_dup.csv line 2", "point='0'"]),
    ("multiverse analyse: a run missing", [*MVA, "--runs", "{mv_runs_miss.csv}", "--flips", "{flips.csv}"], ["argument --runs", "mv_runs_miss.csv", "no run point='1', gain_rule='fair', scenario='convex', controller='afhsm'"]),
    ("multiverse analyse: a flip row twice", [*MVA, "--runs", "{mv_runs.csv}", "--flips", "{flips_dup.csv}"], ["argument --flips", "flips_dup.csv", "duplicate row gain_rule='fair'", "line 4 and line 352"]),
    ("multiverse analyse: a flip row missing", [*MVA, "--runs", "{mv_runs.csv}", "--flips", "{flips_miss.csv}"], ["argument --flips", "flips_miss.csv", "no row gain_rule='fair'"]),
    ("multiverse analyse: a verdict by rule twice", [*MVA, "--runs", "{mv_runs.csv}", "--flips", "{flips.csv}", "--by-rule", "{by_rule_dup.csv}"], ["argument --by-rule", "by_rule_dup.csv", "duplicate row rule='fair'"]),
    # the fronts
    ("fronts analyse: a run twice", [*FA, "{fronts_triangle.csv}", "{fronts_convex_dup.csv}"], ["argument runs", "fronts_convex_dup.csv", "duplicate row scenario='convex'", "fronts_convex_dup.csv line 6 and", "line 653"]),
    ("fronts analyse: a run missing", [*FA, "{fronts_triangle.csv}", "{fronts_convex_miss.csv}"], ["argument runs", "fronts_convex_miss.csv", "no run scenario='convex'"]),
    # the Monte Carlo
    ("robustness analyse: a draw twice", [*RA, "{mc_dup.csv}"], ["argument shards", "mc_dup.csv", "duplicate row level='0', draw='0', scenario='convex', controller='sm'", "line 4 and line 18"]),
    ("robustness analyse: a shard twice", [*RA, "{mc.csv}", "{mc.csv}"], ["argument shards", "mc.csv line 2 and", "one file given twice"]),
    ("robustness analyse: a draw missing", [*RA, "{mc_miss.csv}"], ["argument shards", "mc_miss.csv", "no row level='0', draw='1', scenario='triangle', controller='afhsm'"]),
    # the paper check
    ("paper-check: a summary row twice", [*PC, "--summary", "{summary_dup.csv}"], ["argument --summary", "summary_dup.csv", "duplicate row scenario='triangle', controller='sm'", "line 2 and line 6"]),
    ("paper-check: a resolution row twice", [*PC, "--summary", "{summary}", "--resolution", "{resolution_dup.csv}"], ["argument --resolution", "resolution_dup.csv", "duplicate row scenario='convex', controller='sm', metric='rmse_x', gamma_from='own'", "line 2 and line 562"]),
    ("paper-check: an equal-gain row twice", [*PCS, "--equal-gain", "{equal_gain_dup.csv}"], ["argument --equal-gain", "equal_gain_dup.csv", "duplicate row scenario='convex', controller='sm', gamma_from='sm'", "line 2 and line 10"]),
    # README's tables
    ("docs update: a table row twice", [*RT, "--results", "{res_dup}"], ["argument --results", "hold_fractions.csv", "duplicate row claim=", "line 2 and line 16"]),
]  # fmt: skip


def _check(template, needles, files, tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("AFHSM_DEBUG", raising=False)
    monkeypatch.delenv("AFHSM_CONFIG", raising=False)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    if template[:2] == ["docs", "update"] and "--check" not in template:
        shutil.copyfile(ROOT / "README.md", out / "README.md")  # README and docs/: rewritten only on success
        shutil.copytree(ROOT / "docs", out / "docs")
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    rc = call(_argv(template, files, out))
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err and "_Guard" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and len(lines[0]) <= MAX_LINE, err
    for needle in needles:
        assert needle in err, (needle, err)
    after = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before, "a refused call wrote or changed an output file"
    return err


@pytest.mark.parametrize("case", NOT_UTF8_CASES, ids=[c[0] for c in NOT_UTF8_CASES])
@pytest.mark.usefixtures("no_simulation")
def test_a_file_not_utf8_is_named_with_its_argument(case, files, tmp_path, monkeypatch, capsys):
    _, template, needles = case
    err = _check(template, needles, files, tmp_path, monkeypatch, capsys)
    assert "not UTF-8" in err and "codec can't decode" not in err.split("not UTF-8")[0], err
    if not any("bad.yaml" in n for n in needles):  # the tables' and JSON's reader says where (YAML: its loader)
        assert re.search(r"not UTF-8 text \(byte 0x(ff|fe) at offset \d+\)", err), err


@pytest.mark.parametrize("case", EMPTY_CASES, ids=[c[0] for c in EMPTY_CASES])
@pytest.mark.usefixtures("no_simulation")
def test_an_empty_file_is_named(case, files, tmp_path, monkeypatch, capsys):
    _check(case[1], case[2], files, tmp_path, monkeypatch, capsys)


@pytest.mark.parametrize("case", ROW_CASES, ids=[c[0] for c in ROW_CASES])
@pytest.mark.usefixtures("no_simulation")
def test_a_row_twice_or_missing_is_refused_naming_the_key(case, files, tmp_path, monkeypatch, capsys):
    _check(case[1], case[2], files, tmp_path, monkeypatch, capsys)


# ---------------------------------------------------------------- the reference compare
@pytest.fixture
def finished(tmp_path):
    """A small finished run and its reference (as tests/test_reference.py)."""
    from afhsm.study import reference as R

    res, figs, ref = tmp_path / "results", tmp_path / "figures", tmp_path / "reference"
    (res / "tables").mkdir(parents=True)
    figs.mkdir()
    shutil.copyfile(CONFIG, res / "config.yaml")
    (res / "tables" / "summary.csv").write_text(
        "scenario,controller,rmse_x,energy\ntriangle,sm,0.000135,3.0\ntriangle,afhsm,0.00099,0.66\n"
    )
    (res / "paper_check.json").write_text(
        json.dumps({"verdicts": [{"claim": "energy", "scenario": "triangle", "status": "reproduced"}]})
    )
    (figs / "fig03.png").write_bytes(b"\x89PNG fake")
    R.refresh(res, figs, ref)
    return res, figs, ref


@pytest.mark.parametrize("where", ["reference", "results"])
def test_an_altered_duplicate_row_before_the_real_one_is_different(finished, where):
    """A dict of the rows kept the last one: an altered copy before the real row was never compared."""
    from afhsm.study import reference as R

    res, figs, ref = finished
    assert R.compare(res, figs, ref)["class"] == "EXACT"
    p = (ref if where == "reference" else res) / "tables" / "summary.csv"
    head, *rows = p.read_text().splitlines(keepends=True)
    p.write_text("".join([head, "triangle,sm,0.5,300.0\n", *rows]))  # altered copy first
    doc = R.compare(res, figs, ref)
    assert doc["class"] == "DIFFERENT" and not doc["match"], doc
    hit = [d for d in doc["differences"] if "duplicate row scenario='triangle', controller='sm'" in d]
    assert hit and "tables/summary.csv" in hit[0] and "line 2 and line 3" in hit[0], doc["differences"]


@pytest.mark.usefixtures("no_simulation")
def test_valid_inputs_give_the_same_tables(files, tmp_path, monkeypatch, capsys):
    """The keyed readers change nothing on valid inputs: the fronts' tables of the reference's
    runs are the reference's, byte for byte, and the tables of README and docs/ are those of reference/."""
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "fronts"
    argv = ["fronts", "analyse", "--config", str(CONFIG), "--claims", str(CLAIMS)]
    argv += ["--resolution", files["resolution"], "--out", str(out), files["fronts_triangle.csv"]]
    assert call([*argv, files["fronts_convex.csv"]]) == 0, capsys.readouterr().err
    for name in ("runs.csv", "dominance.csv", "all_hold_pairs.csv"):
        assert (out / name).read_bytes() == (REF / "fronts" / name).read_bytes(), name
    docs = ["--readme", str(ROOT / "README.md"), "--docs", str(ROOT / "docs")]
    assert call(["docs", "update", "--results", str(REF), *docs, "--check"]) == 0
