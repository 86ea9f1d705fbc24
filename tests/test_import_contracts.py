"""The package's import contracts hold: import-linter checks ``[tool.importlinter]`` of pyproject.toml.

Layers, lowest first: the core in five subpackages (afhsm.plumbing, afhsm.numerics,
afhsm.physics, afhsm.config, afhsm.engine), paper_check, the plotting kit (afhsm.render), the studies
(afhsm.study), the report (afhsm.report), the command line (afhsm.cli, afhsm.__main__).  The
contracts (import-linter, on grimp's static graph of every ``import``, function-level ones
included): a lower layer imports no higher one, directly or through other modules; afhsm's
``__init__``, which no layer can hold, imports only the core; inside a study's package the command
line imports the figures, the figures the analysis, the analysis the runs, never upward; a study's runs
and analysis never import the plotting kit; no modules (nor subpackages) import each other round a
circle; afhsm.physics.model does not import afhsm.config.  The dispatcher afhsm.cli
reaches the subcommands' modules through :func:`importlib.import_module`, which no static graph
sees.

The same contracts are run on small package trees made here, each with one kind of violation, to
show that each contract can break and names the import that breaks it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import grimp
import pytest

import afhsm

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = ROOT / "pyproject.toml"
CONFIG = tomllib.loads(PYPROJECT.read_text())["tool"]["importlinter"]
CONTRACTS = {c["id"]: c for c in CONFIG["contracts"]}


def layer_modules() -> list[list[str]]:
    """The layers contract's layers, highest first, each as its list of modules."""
    return [[m.strip() for m in layer.replace("|", ":").split(":")] for layer in CONTRACTS["layers"]["layers"]]


def top_modules(package_dir: Path, package: str) -> set[str]:
    """The modules and subpackages directly in ``package_dir`` (package ``package``), dotted."""
    out = {f"{package}.{p.stem}" for p in package_dir.glob("*.py") if p.stem != "__init__"}
    return out | {f"{package}.{p.name}" for p in package_dir.iterdir() if (p / "__init__.py").is_file()}


def unlisted_modules(src: Path) -> list[str]:
    """Modules at the top of afhsm (folder ``src/afhsm``) in no layer: lint-imports would not check
    their imports, so a new core module must be added to the core layer."""
    listed = {m for layer in layer_modules() for m in layer}
    return sorted(top_modules(src / "afhsm", "afhsm") - listed)


def lint_imports(cwd: Path, pythonpath: list[Path]) -> tuple[int, str]:
    """``lint-imports`` with pyproject.toml's contracts on the packages found first from ``cwd``
    (which import-linter puts first on sys.path) and ``pythonpath``: exit code, output."""
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which("lint-imports")
    assert exe, "lint-imports not found: install the test extra (import-linter)"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(COLUMNS="250", NO_COLOR="1")  # one line per contract, no colour codes
    if pythonpath:
        env["PYTHONPATH"] = os.pathsep.join(map(str, pythonpath))
    res = subprocess.run(
        [exe, "--no-cache", "--no-logo", str(PYPROJECT)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    return res.returncode, res.stdout + res.stderr


def verdicts(output: str) -> dict[str, str]:
    """Each contract's id -> ``KEPT`` or ``BROKEN``, from the output of lint-imports."""
    out = {}
    for line in output.splitlines():
        for cid, contract in CONTRACTS.items():
            for word in ("KEPT", "BROKEN"):
                if line.strip() == f"{contract['name']} {word}":
                    out[cid] = word
    return out


def test_the_contracts_are_kept():
    """lint-imports on afhsm (this checkout's src/) and paper_check: every contract kept."""
    code, out = lint_imports(ROOT, [ROOT / "src", ROOT])
    assert f"Contracts: {len(CONTRACTS)} kept, 0 broken." in out, out
    assert code == 0, out
    assert verdicts(out) == dict.fromkeys(CONTRACTS, "KEPT"), out


def test_the_contracts_are_the_ones_the_layout_needs():
    """The layers, lowest first: the core's five, paper_check, render (the kit), study, report, cli; inside
    a study's package cli, figures, analysis, runs; the circle check covers both root packages;
    function-level imports are not left out (no TYPE_CHECKING exclusion)."""
    assert set(CONFIG["root_packages"]) == {"afhsm", "paper_check"}
    assert "exclude_type_checking_imports" not in CONFIG
    layers = layer_modules()
    assert layers[:5] == [["afhsm.cli", "afhsm.__main__"], ["afhsm.report"], ["afhsm.study"], ["afhsm.render"],
                          ["paper_check"]]  # fmt: skip
    assert layers[5:] == [["afhsm.engine"], ["afhsm.config"], ["afhsm.physics"], ["afhsm.numerics"], ["afhsm.plumbing"]]
    packages = CONTRACTS["study-packages"]
    assert packages["layers"] == ["(cli)", "(figures)", "(analysis)", "(runs)"]
    assert set(packages["containers"]) == {f"afhsm.study.{p}" for p in study_packages()}
    assert CONTRACTS["study-computes-without-drawing"]["forbidden_modules"] == ["afhsm.render", "afhsm.render.**"]
    assert CONTRACTS["acyclic"]["type"] == "acyclic_siblings"
    assert set(CONTRACTS["acyclic"]["ancestors"]) == {"afhsm", "paper_check"}
    assert CONTRACTS["model-config"]["source_modules"] == ["afhsm.physics.model"]
    assert CONTRACTS["model-config"]["forbidden_modules"] == ["afhsm.config"]


def test_every_module_at_the_top_of_afhsm_is_in_a_layer(tmp_path):
    """The core layer lists every module directly in src/afhsm (lint-imports checks no module left
    out of the layers); a new one is reported."""
    assert unlisted_modules(ROOT / "src") == []
    (tmp_path / "afhsm").mkdir()
    for m in top_modules(ROOT / "src" / "afhsm", "afhsm") | {"afhsm.newcore"}:
        (tmp_path / "afhsm" / f"{m.split('.')[1]}.py").write_text("")
    assert unlisted_modules(tmp_path) == ["afhsm.newcore"]


def study_packages() -> set[str]:
    """The studies that are packages (besides the paper's figures, the summary and the reference, whose
    modules are not runs, analysis and figures)."""
    src = ROOT / "src" / "afhsm" / "study"
    return {p.name for p in src.iterdir() if (p / "__init__.py").is_file()} - {"paper", "summary", "reference"}


def test_layout_has_the_core_the_studies_the_kit_and_the_report():
    """The core split by idea (the physics, the compiled engine, the numerics, the plumbing), the
    studies (each a package or a module), the plotting kit and the report in subpackages; nothing
    else at the top but config and the CLI."""
    src = ROOT / "src" / "afhsm"
    top, study = top_modules(src, "afhsm"), top_modules(src / "study", "afhsm.study")
    render = top_modules(src / "render", "afhsm.render")
    core = {"physics.model", "physics.trajectory", "physics.fuzzy", "physics.controllers", "physics.metrics"}
    core |= {"engine._kernel", "engine._design", "engine.design", "engine.simulate", "numerics.detmath"}
    core |= {"plumbing._io", "plumbing.codehash"}  # modules or packages (numerics.detmath)
    packages = {"physics", "engine", "numerics", "plumbing", "study", "render", "report"}
    assert top == {f"afhsm.{m}" for m in packages | {"config", "cli", "__main__"}}, top
    assert {f"afhsm.{m}" for m in core} <= {f"afhsm.{p}.{x.stem}" for p in packages for x in (src / p).iterdir()
                                              if x.suffix == ".py" or (x / "__init__.py").is_file()}  # fmt: skip
    studies = {"robustness", "ablation", "errata", "multiverse", "estimator", "fronts", "control_rate", "paper"}
    studies |= {"resolution", "summary", "reference"}
    kit = {"style", "figdata", "embed", "inputs", "html"}
    assert {f"afhsm.study.{m}" for m in studies} <= study
    assert render == {f"afhsm.render.{m}" for m in kit}, "the kit holds no figure of a study"
    for pkg in study_packages():  # each holds its computation and its figures
        assert {f"afhsm.study.{pkg}.runs", f"afhsm.study.{pkg}.figures"} <= top_modules(
            src / "study" / pkg, f"afhsm.study.{pkg}"
        ), pkg
    assert not {f"afhsm.{m}" for m in studies | kit} & top, "a study or the kit left at the top"


def test_config_imports_the_model():
    """The direction the model-config contract keeps: config hands Table 2 to the model (grimp's
    graph, the one import-linter checks, of the afhsm imported here)."""
    assert Path(afhsm.__file__).parent == ROOT / "src" / "afhsm", afhsm.__file__
    graph = grimp.build_graph("afhsm", cache_dir=None)
    assert graph.direct_import_exists(importer="afhsm.config", imported="afhsm.physics.model")
    assert not graph.chain_exists(importer="afhsm.physics.model", imported="afhsm.config")


def test_the_compiled_loop_has_one_entry_point():
    """Setup.run is the one caller of the closed-loop kernel outside it (studies, benchmarks,
    simulate and the tests go through Setup.run / run_metrics), so its 19 arguments are packed once
    (KernelInputs.arguments).  The scalar batch reference of the lane kernel (tests/_reference_kernels.py, once _kernel._run_batch) calls it
    inside compiled code with the batch kernels' own arguments, as it did in _kernel.py."""
    callers = [
        p.relative_to(ROOT).as_posix()
        for d in ("src", "benchmarks", "tests", "paper_check", "notebooks")
        for p in (ROOT / d).rglob("*.py")
        if "run_one(" in p.read_text()
        and p.name not in ("_kernel.py", "_reference_kernels.py", "test_import_contracts.py")
    ]
    assert callers == ["src/afhsm/engine/setup.py"], callers
    text = (ROOT / "src" / "afhsm" / "engine/setup.py").read_text()
    assert text.count("K.run_one(") == 1


# --- the contracts on made-up package trees ------------------------------------------------

#: lawful imports of every kind: down the layers (function-level ones too), within a layer, and a
#: module importing its package while the package's __init__ imports it (no circle)
LAWFUL = {
    "afhsm/__init__.py": "from .engine.simulate import simulate\n",
    "afhsm/engine/simulate.py": "import afhsm\nfrom ..physics import model\nfrom .. import config\n\n\ndef simulate():\n    return afhsm\n",
    "afhsm/config.py": "from .physics.model import RobotParams\n",
    "afhsm/physics/controllers.py": "from ..numerics import detmath\nfrom ..plumbing.schema import D\n",
    "afhsm/numerics/detmath.py": "from ..plumbing import envvars\n",
    "afhsm/plumbing/schema.py": "D = 1\n",
    "afhsm/physics/model.py": "RobotParams = object\n",
    "afhsm/cli.py": "def main():\n    from .report import page\n",
    "afhsm/__main__.py": "from .cli import main\n",
    "afhsm/report/page.py": "from ..study.fronts import figures\nimport paper_check.v\n",
    "afhsm/render/style.py": "from ..numerics import detmath\nX = 1\n",
    "afhsm/study/fronts/cli.py": "from . import figures\n",
    "afhsm/study/fronts/figures.py": "from . import analysis\nfrom ...render.style import X\n",
    "afhsm/study/fronts/analysis.py": "from .runs import R\n",
    "afhsm/study/fronts/runs.py": "from ...engine import simulate\nR = 1\n",
    "afhsm/study/s.py": "from ..engine import simulate\n\n\ndef run():\n    import paper_check.v\n",
    "paper_check/v.py": "def g():\n    import afhsm.physics.model\n    from afhsm import config\n",
}

#: one violation each: files changed, the contracts it breaks, what the report must name (a tuple:
#: one of them).  An upward import mostly closes a circle too, since the higher layer imports the lower.
VIOLATIONS = {
    "core imports the plotting kit (in a function)": (
        {"afhsm/physics/model.py": "def f():\n    from ..render.style import X\n    return X\n"},
        {"layers", "study-computes-without-drawing"},  # a study's runs import the core, the core the kit
        [
            "afhsm.physics is not allowed to import afhsm.render",
            "afhsm.physics.model -> afhsm.render.style (l.2)",
        ],
    ),
    "core imports paper_check": (
        {"afhsm/physics/metrics.py": "from paper_check import v\n"},
        {"layers"},
        ["afhsm.physics is not allowed to import paper_check", "afhsm.physics.metrics -> paper_check.v (l.1)"],
    ),
    "paper_check imports a study (in a function)": (
        {"paper_check/v.py": "def g():\n    from afhsm.study import s\n"},
        {"layers"},  # s imports v: a circle across the two root packages, which only the layers see
        ["paper_check is not allowed to import afhsm.study", "paper_check.v -> afhsm.study.s (l.2)"],
    ),
    "the plotting kit imports a study": (
        {"afhsm/render/style.py": "from ..study import s\nX = 1\n"},
        {"layers", "acyclic"},  # a study's figures import the kit
        ["afhsm.render.style -> afhsm.study.s (l.1)", "No cycles are allowed in afhsm."],
    ),
    "a study imports the report": (
        {"afhsm/study/s.py": "from ..report.page import X\n"},
        {"layers", "acyclic"},  # the report imports the study
        ["afhsm.study.s -> afhsm.report.page (l.1)", "No cycles are allowed in afhsm."],
    ),
    "the report imports the command line": (
        {"afhsm/report/r.py": "from .. import cli\n"},
        {"layers", "acyclic"},  # cli imports the report
        ["afhsm.report.r -> afhsm.cli (l.1)"],
    ),
    "a study's runs import the plotting kit": (
        {"afhsm/study/fronts/runs.py": "from ...render.style import X\nR = 1\n"},
        {"study-computes-without-drawing"},
        ["afhsm.study.fronts.runs -> afhsm.render.style (l.1)"],
    ),
    "a study's analysis imports its figures": (
        {"afhsm/study/fronts/analysis.py": "from .runs import R\n\n\ndef f():\n    from .figures import Y\n"},
        # the figures import the analysis, and the kit: the analysis now reaches the kit through them
        {"study-packages", "acyclic", "study-computes-without-drawing"},
        ["afhsm.study.fronts.analysis -> afhsm.study.fronts.figures (l.5)"],
    ),
    "the package __init__ imports a study": (
        {"afhsm/__init__.py": "from .study import s\n"},
        {"package-init", "layers"},  # simulate imports afhsm, whose __init__ runs first
        ["afhsm -> afhsm.study.s (l.1)", "afhsm.engine.simulate -> afhsm (l.1)"],
    ),
    "core modules import each other round a circle (one in a function)": (
        {
            "afhsm/physics/fuzzy.py": "from . import metrics\n",
            "afhsm/physics/metrics.py": "from . import trajectory\n",
            "afhsm/physics/trajectory.py": "def g():\n    import afhsm.physics.fuzzy\n",
        },
        {"acyclic"},
        ["No cycles are allowed in afhsm.", (".fuzzy -> .metrics", ".metrics -> .trajectory", ".trajectory -> .fuzzy")],
    ),
    "two studies import each other": (
        {"afhsm/study/a.py": "from . import b\n", "afhsm/study/b.py": "from .a import X\n"},
        {"acyclic"},
        ["No cycles are allowed in afhsm.study.", (".a -> .b", ".b -> .a")],
    ),
    "model imports config through another module": (
        {
            "afhsm/physics/model.py": "from . import trajectory\n",
            "afhsm/physics/trajectory.py": "from ..config import Y\n",
            "afhsm/config.py": "Y = 1\n",
        },
        {"model-config", "layers"},  # config is the layer above the physics
        ["afhsm.physics.model -> afhsm.physics.trajectory (l.1)", "afhsm.physics.trajectory -> afhsm.config (l.1)"],
    ),
}


def make_tree(root: Path, changes: dict[str, str]) -> None:
    """Packages afhsm and paper_check in ``root``: an empty module for every one the layers name,
    the :data:`LAWFUL` imports, then ``changes`` (path -> source)."""
    for layer in layer_modules():
        for m in layer:
            parts = m.split(".")
            if m.count(".") <= 1 and m not in ("afhsm.config", "afhsm.cli", "afhsm.__main__"):
                path = root.joinpath(*parts, "__init__.py")
            else:
                path = root.joinpath(*parts[:-1], f"{parts[-1]}.py")
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text("")
    (root / "afhsm" / "__init__.py").write_text("")
    # the study packages the containers contract names, and the modules the forbidden one names
    for m in CONTRACTS["study-packages"]["containers"] + [
        m for m in CONTRACTS["study-computes-without-drawing"]["source_modules"] if "*" not in m
    ]:
        parts = m.split(".")
        path = (
            root.joinpath(*parts, "__init__.py")
            if m in CONTRACTS["study-packages"]["containers"]
            else root.joinpath(*parts[:-1], f"{parts[-1]}.py")
        )
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("")
    for rel, text in {**LAWFUL, **changes}.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)


def test_a_made_up_tree_with_lawful_imports_keeps_every_contract(tmp_path):
    make_tree(tmp_path, {})
    code, out = lint_imports(tmp_path, [])
    assert f"Analyzed {len(list(tmp_path.rglob('*.py')))} files" in out, out  # the made-up tree, not afhsm
    assert verdicts(out) == dict.fromkeys(CONTRACTS, "KEPT"), out
    assert code == 0, out


@pytest.mark.parametrize("case", list(VIOLATIONS))
def test_a_violation_breaks_its_contract_and_names_the_import(tmp_path, case):
    changes, broken, named = VIOLATIONS[case]
    make_tree(tmp_path, changes)
    code, out = lint_imports(tmp_path, [])
    assert code == 1, out
    assert verdicts(out) == {cid: "BROKEN" if cid in broken else "KEPT" for cid in CONTRACTS}, out
    flat = " ".join(out.split())
    for text in named:
        assert any(" ".join(t.split()) in flat for t in (text if isinstance(text, tuple) else (text,))), out
