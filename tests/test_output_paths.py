"""Output paths are checked before any computation (before, ``afhsm run --out-json <a folder>``
was refused only after the 25 s simulation).

Every command that computes before it writes checks its outputs first
(:func:`afhsm.plumbing._io.check_output`).  In process, the subcommand's reading of the config
(and ``afhsm run``'s simulation) is replaced by a function that fails the test: the
refusal must come before it, with exit status 2 and the path named.
"""

import subprocess
import sys
from pathlib import Path

import pytest

from afhsm import cli
from afhsm.engine import run
from afhsm.plumbing import _io
from afhsm.study import ablation, errata, gain_rules, resolution
from afhsm.study.control_rate import runs as control_rate
from afhsm.study.estimator import runs as estimator
from afhsm.study.fronts import runs as fronts
from afhsm.study.multiverse import cli as multiverse_cli
from afhsm.study.robustness import runs as robustness

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "config" / "config.yaml")
ASSUMPTIONS = str(ROOT / "config" / "assumptions.yaml")
CLAIMS = str(ROOT / "paper_check" / "claims.yaml")

# (module whose reading of the config must not be reached, argv with "{dir}" where an output
# file is a folder, "{file}" where an output folder or an output's folder is a file)
CASES = [
    (run, ["run", "--scenario", "triangle", "--controller", "sm", "--out-json", "{dir}"]),
    (run, ["run", "--scenario", "triangle", "--controller", "sm", "--out-npz", "{file}/x/run.npz"]),
    (errata, ["errata", "run", "--out", "{dir}"]),
    (ablation, ["ablation", "run", "--out", "{dir}"]),
    (gain_rules, ["gain-rules", "run", "--out", "{dir}"]),
    (resolution, ["resolution", "run", "--out", "{file}/resolution.csv"]),
    (control_rate, ["control-rate", "run", "--out", "{dir}"]),
    (fronts, ["fronts", "run", "--scenario", "triangle", "--out", "{dir}"]),
    (
        estimator,
        ["estimator", "run", "--config", CFG, "--out", "{file}"]
        + [a for n in ("table", "runs", "rules", "eq55", "intervals") for a in (f"--out-{n}", f"{{tmp}}/{n}.csv")],
    ),
    (
        estimator,
        ["estimator", "run", "--out", "{tmp}/npz", "--out-table", "{dir}"]
        + [a for n in ("runs", "rules", "eq55", "intervals") for a in (f"--out-{n}", f"{{tmp}}/{n}.csv")],
    ),
    (robustness, ["robustness", "run", "--config", CFG, "--level", "0", "--shard", "0", "--out", "{dir}"]),
    (robustness, ["robustness", "gainmap", "--config", CFG, "--claims", CLAIMS, "--out", "{dir}"]),
    (robustness, ["robustness", "baselines", "--out", "{dir}"]),
    (robustness, ["robustness", "saturation", "--config", CFG, "--out", "{dir}"]),
    (multiverse_cli, ["multiverse", "design", "--config", CFG, "--assumptions", ASSUMPTIONS, "--out", "{dir}"]),
    (
        multiverse_cli,
        [
            "multiverse",
            "design",
            "--assumptions",
            ASSUMPTIONS,
            "--out",
            "d.csv",
            "--shards",
            "2",
            "--out-plan",
            "{dir}",
        ],
    ),
    (
        multiverse_cli,
        ["multiverse", "run", "--config", CFG, "--assumptions", ASSUMPTIONS, "--design", "d.csv"]
        + ["--shard", "0", "--shards", "1", "--out", "{dir}"],
    ),
    (
        multiverse_cli,
        ["multiverse", "analyse", "--config", CFG, "--assumptions", ASSUMPTIONS, "--flips", "f.csv"]
        + ["--design", "d.csv", "--runs", "r.csv", "--claims", CLAIMS, "--out", "{file}", "--out-variant", "v.yaml"],
    ),
]


# the renderers and readers: their inputs are missing files, so a refusal that names the
# output (not the input) shows that the output was checked first
MISSING = "{tmp}/missing"
RENDER_CASES = [
    ("diagrams", ["paper", "diagram", "--out", "{file}"]),
    ("figures", ["paper", "figure", "--scenario", "triangle", "--sm", f"{MISSING}.npz", "--out", "{file}"]),
    ("control_rate", ["control-rate", "figure", "--table", f"{MISSING}.csv", "--out", "{dir}"]),
    ("fronts", ["fronts", "figure", "--runs", f"{MISSING}.csv", "--scenario", "triangle", "--out", "{dir}"]),
    ("specification_curve", ["multiverse", "specification-curve", "--results", MISSING, "--out", "{dir}"]),
    (
        "robustness_figures",
        ["robustness", "figure", "--out", "{file}", "--sim-dir", MISSING, "--claims", CLAIMS] + [f"{MISSING}.csv"],
    ),
    ("estimator_report", ["estimator", "figure", "--data", f"{MISSING}.npz", "--out", "{dir}"]),
    ("multiverse_report", ["multiverse", "figure", "--results", MISSING, "--out", "{dir}"]),
    ("snakemake_report", ["report", "snakemake", "--results", MISSING, "--out", "{file}"]),
    ("report", ["report", "render", "--assumptions", ASSUMPTIONS, "--results", MISSING, "--out", "{dir}"]),
    (
        "report text",
        ["report", "render", "--assumptions", ASSUMPTIONS, "--results", MISSING, "--out", "r.html"]
        + ["--out-text", "{dir}"],
    ),
    ("reference", ["reference", "compare", "--results", MISSING, "--reference", MISSING, "--out", "{dir}"]),
    (
        "fronts_analysis",
        ["fronts", "analyse", "--config", CFG, "--claims", CLAIMS, "--out", "{file}", f"{MISSING}.csv"],
    ),
    ("provenance", ["report", "provenance", "--out", "{dir}"]),
]
#: what each of them computes or reads first: replaced by a function that fails the test
PROBES = (
    "load_config",
    "default_config",
    "resolve_config",
    "simulate",
    "save_diagrams",
    "read_rows",
    "read_runs",
    "estimator_figure",
)
PROBES += (
    "plot_sensitivity",
    "collect",
    "compare",
    "report_context",
    "write_all",
    "claim_kinds",
    "_rows",
    "load_claims",
)


def _fail(*args, **kwargs):
    raise AssertionError("computed before the output was checked")


def _fill(argv, tmp_path) -> list[str]:
    (tmp_path / "a-folder").mkdir()
    (tmp_path / "a-file").write_text("")
    fill = {"{dir}": str(tmp_path / "a-folder"), "{file}": str(tmp_path / "a-file"), "{tmp}": str(tmp_path)}
    out = []
    for a in argv:
        for k, v in fill.items():
            a = a.replace(k, v)
        out.append(a)
    return out


@pytest.mark.parametrize(("name", "argv"), RENDER_CASES, ids=[n for n, _ in RENDER_CASES])
def test_a_renderer_checks_its_output_before_its_inputs(monkeypatch, capsys, tmp_path, name, argv):
    import importlib

    args = _fill(argv, tmp_path)
    path = (argv[0],) if argv[0] in cli.VERBS else (argv[0], argv[1])
    module = importlib.import_module(f"afhsm.{cli.module_of(path)}")
    for probe in PROBES:
        if hasattr(module, probe):
            monkeypatch.setattr(module, probe, _fail)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code = cli.main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "computed before" not in err and "missing" not in err, err
    assert str(tmp_path / "a-folder") in err or str(tmp_path / "a-file") in err, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


@pytest.mark.parametrize(("module", "argv"), CASES, ids=[" ".join(a[:2]) + f" {i}" for i, (_, a) in enumerate(CASES)])
def test_a_bad_output_is_refused_before_any_computation(monkeypatch, capsys, tmp_path, module, argv):
    args = _fill(argv, tmp_path)
    for name in ("load_config", "default_config", "resolve_config", "simulate"):
        if hasattr(module, name):
            monkeypatch.setattr(module, name, _fail)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code = cli.main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "computed before" not in err
    assert str(tmp_path / "a-folder") in err or str(tmp_path / "a-file") in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing made, not even a folder


def test_run_with_a_folder_as_json_is_refused_at_once(tmp_path):
    """The attack, through the real command: exit 2 naming the path, no output nor partial file."""
    (tmp_path / "out").mkdir()
    out = subprocess.run(
        [str(Path(sys.executable).with_name("afhsm")), "run", "--scenario", "triangle", "--controller", "sm"]
        + ["--out-json", str(tmp_path / "out"), "--out-npz", str(tmp_path / "run.npz")],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2, out.stderr
    assert (
        out.stderr.strip()
        == f"afhsm run: error: argument --out-json: {tmp_path / 'out'}: is a folder, not a file to write"
    )
    assert [p.name for p in tmp_path.rglob("*")] == ["out"]  # no NPZ written before the JSON failed


def test_check_output(tmp_path):
    (tmp_path / "f").write_text("")
    assert _io.check_output(tmp_path / "new" / "deeper" / "x.csv") == tmp_path / "new" / "deeper" / "x.csv"
    assert not (tmp_path / "new").exists()  # nothing is made
    assert _io.check_output(tmp_path / "f") == tmp_path / "f"  # an existing file is replaced
    assert _io.check_output(tmp_path / "d", folder=True) == tmp_path / "d"
    with pytest.raises(IsADirectoryError, match="is a folder"):
        _io.check_output(tmp_path)
    with pytest.raises(NotADirectoryError, match="is a file"):
        _io.check_output(tmp_path / "f", folder=True)
    with pytest.raises(NotADirectoryError) as err:
        _io.check_output(tmp_path / "f" / "x" / "y.csv")
    assert err.value.filename == str(tmp_path / "f")


def test_check_output_refuses_a_folder_it_may_not_write_in(tmp_path, monkeypatch):
    """Root may write anywhere whatever the mode says, so the refusal is shown with os.access replaced."""
    monkeypatch.setattr(_io.os, "access", lambda path, mode: Path(path) != tmp_path)
    with pytest.raises(PermissionError) as err:
        _io.check_output(tmp_path / "sub" / "x.json")
    assert err.value.filename == str(tmp_path)
