"""The package's layout holds: imports run one way (static import graph of afhsm.codehash).

The graph is :class:`afhsm.codehash.CodeTree`'s (every ``import``, at module level or
inside a function).  A package's ``__init__`` is left out of the paths followed here:
importing any submodule runs ``afhsm/__init__``, which is not what the submodule names.
"""

from pathlib import Path

import pytest

from afhsm.codehash import CodeTree

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tree():
    return CodeTree({"afhsm": ROOT / "src" / "afhsm", "paper_check": ROOT / "paper_check"})


def _reached(tree: CodeTree, module: str) -> set[str]:
    """Modules ``module`` imports, transitively, not through a package's ``__init__``."""
    seen, todo = set(), [module]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo.extend(n for n in tree.imports(m) if not tree.module_file(n).endswith("__init__.py"))
    return seen - {module}


def test_model_does_not_import_config(tree):
    """config reads the file and hands Table 2 to the model, never the other way round."""
    assert "afhsm.model" in tree.imports("afhsm.config")
    assert "afhsm.config" not in _reached(tree, "afhsm.model")


LAYERS = ("afhsm.study", "afhsm.render")


def _layer(module: str) -> str | None:
    return next((p for p in LAYERS if module == p or module.startswith(p + ".")), None)


def _afhsm_modules() -> list[str]:
    src = ROOT / "src" / "afhsm"
    out = []
    for p in sorted(src.rglob("*.py")):
        parts = ("afhsm", *p.relative_to(src).with_suffix("").parts)
        out.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


def test_layout_has_the_core_the_studies_and_the_rendering(tree):
    """The simulation core at the top of the package, the studies and the rendering in subpackages."""
    mods = set(_afhsm_modules())
    core = {"model", "trajectory", "fuzzy", "controllers", "_kernel", "_design", "simulate", "metrics", "config"}
    study = {"robustness", "ablation", "errata", "multiverse", "multiverse_analysis", "estimator", "resolution"}
    render = {"figures", "diagrams", "robustness_figures", "report", "estimator_report", "multiverse_report"}
    assert {f"afhsm.{m}" for m in core} <= mods
    assert {f"afhsm.study.{m}" for m in study} <= mods
    assert {f"afhsm.render.{m}" for m in render} <= mods
    assert not {f"afhsm.{m}" for m in study | render} & mods, "a study or renderer left at the top"


def test_the_core_imports_no_study_and_no_rendering(tree):
    """Imports run core -> study -> render -> cli: no module at the top of afhsm names a
    module of afhsm.study or afhsm.render (anywhere, function-level imports included).
    The one exception is the dispatcher afhsm.cli, which imports a subcommand's module
    by name when it is called."""
    bad = {}
    for m in _afhsm_modules():
        if _layer(m) or m == "afhsm.cli":
            continue
        up = sorted(n for n in tree.imports(m) if _layer(n))
        if up:
            bad[m] = up
    assert not bad, f"core modules importing a study or a renderer: {bad}"


def test_no_study_or_renderer_imports_the_command_line(tree):
    """``import afhsm.render.report`` (or any study or renderer) loads nothing of afhsm.cli."""
    for m in _afhsm_modules():
        if _layer(m):
            closure = set(tree.closure(m))
            assert not closure & {"afhsm.cli", "afhsm.__main__"}, m


def test_layout_checks_see_a_violation(tmp_path):
    """The checks above fail on a core module that imports a renderer (inside a function)."""
    pkg = tmp_path / "afhsm"
    (pkg / "render").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "render" / "__init__.py").write_text("")
    (pkg / "render" / "figures.py").write_text("X = 1\n")
    (pkg / "model.py").write_text("def f():\n    from .render.figures import X\n    return X\n")
    t = CodeTree({"afhsm": pkg})
    assert {n for n in t.imports("afhsm.model") if _layer(n)} == {"afhsm.render", "afhsm.render.figures"}
