"""Code tracking by construction: the import closure behind each rule's code hash."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from afhsm.plumbing.codehash import CodeTree

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tree():
    return CodeTree({"afhsm": ROOT / "src" / "afhsm", "paper_check": ROOT / "paper_check"})


def _modules(root: Path, pkg: str) -> list[str]:
    """Every module of package ``pkg`` (folder ``root``), its subpackages' included."""
    names = []
    for p in sorted(root.rglob("*.py")):
        parts = (pkg, *p.relative_to(root).with_suffix("").parts)
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def test_closure_has_the_imports_the_hand_lists_missed(tree):
    """diagrams imports model and the figure style; report figures, config and paper_check.render
    (inside functions); paper_check's CLI every paper_check module."""
    assert {"afhsm.physics.model", "afhsm.render.style", "afhsm.render.figdata"} <= set(
        tree.closure("study.paper.diagrams")
    )
    assert {
        "afhsm.study.paper.catalog",
        "afhsm.study.paper.series",
        "afhsm.study.paper.captions",
        "afhsm.config",
        "afhsm.study.robustness.runs",
        "afhsm.study.ablation",
        "paper_check.render",
    } <= set(tree.closure("report.page"))
    assert set(_modules(ROOT / "paper_check", "paper_check")) <= set(tree.closure("paper_check.__main__"))
    # every job imports the package, whose __init__ imports the simulator
    assert {"afhsm", "afhsm.engine.simulate", "afhsm.engine._kernel"} <= set(tree.closure("study.summary.table"))


def test_claims_evaluating_jobs_cover_paper_check_and_pruning_is_explicit(tree):
    claims = set(tree.closure("study.robustness.runs"))
    data = set(tree.closure("study.robustness.runs", prune=("paper_check",)))
    assert "paper_check.verdicts" in claims and not {m for m in claims if m.startswith("afhsm.render")}
    assert not {m for m in data if m.startswith("paper_check")}
    # the figures job: the renderer, the study's CSV reader and what the study imports
    assert {
        "afhsm.study.paper.figures",
        "afhsm.render.style",
        "afhsm.study.robustness.runs",
        "paper_check.verdicts",
    } <= set(tree.closure("study.robustness.figures"))


@pytest.mark.slow
def test_static_closure_contains_every_module_a_fresh_import_loads(tree):
    """Oracle: what Python really loads when importing each module (module-level
    imports, run in a fresh interpreter per module) is inside the static closure."""
    names = _modules(ROOT / "src" / "afhsm", "afhsm") + _modules(ROOT / "paper_check", "paper_check")
    names = [n for n in names if n != "paper_check.__main__"]  # runs the CLI on import
    code = (
        "import importlib, json, sys\n"
        "out = {}\n"
        f"for name in {names!r}:\n"
        "    for m in [m for m in sys.modules if m.split('.')[0] in ('afhsm', 'paper_check')]:\n"
        "        del sys.modules[m]\n"
        "    importlib.import_module(name)\n"
        "    out[name] = sorted(m for m in sys.modules if m.split('.')[0] in ('afhsm', 'paper_check'))\n"
        "print(json.dumps(out))\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={"PYTHONPATH": f"{ROOT / 'src'}:{ROOT}", "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"},
        # a hang guard, not a speed check: every module's fresh import re-runs afhsm/__init__ (the core,
        # about 1 s of CPU), about 150 modules since the split by idea; at a load of 10 on 2 cores that
        # took over 300 s of wall
        timeout=1200,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    loaded = json.loads(res.stdout.splitlines()[-1])
    for name, mods in loaded.items():
        missing = set(mods) - set(tree.closure(name))
        assert not missing, f"{name}: imported at run time but not in its code hash: {sorted(missing)}"


@pytest.fixture
def toy(tmp_path):
    """pkg: a imports b inside a function, b imports c, d is unrelated (imports c only).
    Third-party imports: a numpy, b matplotlib (inside a function), c scipy; the standard
    library's (os in __init__, json and math in b) are not third-party."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("import os\n")
    (pkg / "a.py").write_text("import numpy as np\n\ndef f():\n    from . import b\n    return b.g()\n")
    (pkg / "b.py").write_text(
        "import json, math\nfrom .c import X\n\ndef g():\n    import matplotlib.pyplot as plt\n    return X\n"
    )
    (pkg / "c.py").write_text("from scipy import stats\n\nX = 1\n")
    (pkg / "d.py").write_text("import pkg.c\n")
    return pkg


def test_closure_follows_function_level_and_relative_imports(toy):
    t = CodeTree({"pkg": toy})
    assert t.closure("a") == ["pkg", "pkg.a", "pkg.b", "pkg.c"]
    assert t.closure("d") == ["pkg", "pkg.c", "pkg.d"]
    assert t.closure("a", prune=("b",)) == ["pkg", "pkg.a"]


def test_hash_changes_with_a_module_in_the_closure_only(toy):
    h0 = CodeTree({"pkg": toy}).hash("a")
    (toy / "d.py").write_text("import pkg.c\n# unrelated edit\n")
    assert CodeTree({"pkg": toy}).hash("a") == h0
    (toy / "c.py").write_text("from scipy import stats\n\nX = 2\n")
    assert CodeTree({"pkg": toy}).hash("a") != h0


def test_a_packages_templates_are_hashed_with_it_and_nowhere_else(toy):
    """A template (HTML, stylesheet) of package pkg.web reruns what imports pkg.web only."""
    web = toy / "web"
    (web / "templates").mkdir(parents=True)
    (web / "__init__.py").write_text("")
    (web / "templates" / "page.html.j2").write_text("<p>{{ x }}</p>\n")
    (toy / "e.py").write_text("from . import web\n")
    t = CodeTree({"pkg": toy})
    assert t.templates("pkg.web") == [str(web / "templates" / "page.html.j2")]
    assert t.templates("pkg.e") == [] and t.templates("pkg") == []
    h_e, h_a = t.hash("e"), t.hash("a")
    (web / "templates" / "page.html.j2").write_text("<p>{{ y }}</p>\n")
    (web / "templates" / "style.css").write_text("p{}\n")
    t = CodeTree({"pkg": toy})
    assert t.hash("e") != h_e and t.hash("a") == h_a


def test_notebook_imports_are_found(tree):
    mods = tree.script_imports(ROOT / "notebooks" / "walkthrough.py")
    assert {"afhsm", "afhsm.physics.model", "afhsm.engine.simulate", "afhsm.physics.trajectory"} <= set(mods)
    assert "afhsm.study.errata" in tree.script_imports(ROOT / "notebooks" / "errata.py")


def test_unknown_entry_module_is_a_clear_error(tree, tmp_path):
    with pytest.raises(ValueError, match="'figurs'"):
        tree.hash("figurs")
    with pytest.raises(ValueError, match="no module"):
        tree.hash()
    with pytest.raises(ValueError, match="no __init__.py"):
        CodeTree({"nothing": tmp_path})


def test_third_party_imports_of_the_closure(toy):
    """What a closure imports from outside: not ours, not the standard library, found in functions too."""
    t = CodeTree({"pkg": toy})
    assert t.third_party("a") == ["matplotlib", "numpy", "scipy"]
    assert t.third_party("b") == ["matplotlib", "scipy"]
    assert t.third_party("c") == t.third_party("d") == ["scipy"]
    assert t.third_party("pkg") == []
    assert t.third_party("a", prune=("b",)) == ["numpy"]


def test_third_party_imports_of_a_script(toy, tmp_path):
    """A script's (a notebook's) own third-party imports, at any depth, and its closure's."""
    t = CodeTree({"pkg": toy})
    script = tmp_path / "notebook.py"
    script.write_text("import os\nimport yaml\nfrom pkg import d\n\ndef plot():\n    import pandas as pd\n")
    assert t.script_third_party(script) == ["pandas", "scipy", "yaml"]
    script.write_text("import pkg.a\n")
    assert t.script_third_party(script) == t.third_party("a") == ["matplotlib", "numpy", "scipy"]
    script.write_text("import json\nfrom numba import njit\n")  # none of ours
    assert t.script_third_party(script) == ["numba"]


def test_the_notebooks_compute_with_their_closures_packages(tree):
    for nb in ("walkthrough", "errata"):
        path = ROOT / "notebooks" / f"{nb}.py"
        got = tree.script_third_party(path)
        assert set(tree.third_party(*tree.script_imports(path))) <= set(got)
        assert "matplotlib" in got and not {"afhsm", "paper_check", "os", "__future__"} & set(got)


def test_the_simulation_jobs_compute_without_matplotlib(tree):
    """The versions a simulation job's params carry: a matplotlib update must not rerun it."""
    assert "matplotlib" not in tree.third_party("engine.run")
    assert {"numpy", "numba", "scipy"} <= set(tree.third_party("engine.run"))
    assert "matplotlib" in tree.third_party("study.paper.figures")
    assert "SALib" in tree.third_party("study.multiverse.cli")


def _walked(path: Path) -> list[tuple[int, int]]:
    """(line, column) of every import node that ast.walk over the whole tree finds."""
    import ast

    found = [n for n in ast.walk(ast.parse(path.read_bytes())) if isinstance(n, (ast.Import, ast.ImportFrom))]
    return sorted((n.lineno, n.col_offset) for n in found)


def test_the_statement_walk_finds_every_import_ast_walk_finds(tree, tmp_path):
    """CodeTree follows statement lists only (import_statements): on every module of the project,
    the notebooks and a file with an import in each kind of place a statement can be, it finds
    exactly the import nodes a walk over every node finds."""
    odd = tmp_path / "odd.py"
    odd.write_text(
        "import a0\n"
        "class C:\n    import a1\n    def m(self):\n        from a2 import x\n"
        "async def f():\n    async with g() as h:\n        import a3\n    async for i in h:\n        import a4\n"
        "    else:\n        import a5\n"
        "try:\n    import a6\nexcept ImportError:\n    import a7\nelse:\n    import a8\nfinally:\n    import a9\n"
        "try:\n    pass\nexcept* ValueError:\n    import b0\n"
        "while x:\n    import b1\nelse:\n    import b2\n"
        "if y:\n    import b3\nelif z:\n    import b4\nelse:\n    import b5\n"
        "match v:\n    case 1:\n        import b6\n    case _:\n        import b7\n"
        "with open('f') as fh, open('g') as gh:\n    import b8\n"
        "h = lambda: __import__('not_a_statement')\n"
        "@decorate(lambda: 0)\ndef d():\n    def inner():\n        import b9\n"
    )
    files = sorted((ROOT / "src" / "afhsm").rglob("*.py")) + sorted((ROOT / "paper_check").rglob("*.py"))
    files += sorted((ROOT / "notebooks").glob("*.py")) + [odd]
    for path in files:
        got = sorted((n.lineno, n.col_offset) for n in tree.import_statements(path))
        assert got == _walked(path), path
    assert len(tree.import_statements(odd)) == 20
    assert [n.lineno for n in tree.import_statements(odd)] == sorted(n.lineno for n in tree.import_statements(odd))
