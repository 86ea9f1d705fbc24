"""The package's layout holds: imports run one way (static import graph of afhsm.codehash).

The graph is :class:`afhsm.codehash.CodeTree`'s (every ``import``, at module level or
inside a function).  A package's ``__init__`` is left out of the paths followed here:
importing any submodule runs ``afhsm/__init__``, which is not what the submodule names.

Layers, lowest first (:data:`LAYERS`): the core (the modules at the top of afhsm),
paper_check, the studies (afhsm.study), the rendering (afhsm.render), the command line
(afhsm.cli, afhsm.__main__).  A module imports only modules of its own layer or of a
lower one (:func:`layer_violations`), and no modules import each other round in a
circle (:func:`import_cycles`).  The dispatcher afhsm.cli reaches the subcommands'
modules through :func:`importlib.import_module`, which no static graph sees; nothing
imports it.
"""

from pathlib import Path

import pytest

from afhsm.codehash import CodeTree

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tree():
    return CodeTree({"afhsm": ROOT / "src" / "afhsm", "paper_check": ROOT / "paper_check"})


def _is_init(tree: CodeTree, module: str) -> bool:
    return tree.module_file(module).endswith("__init__.py")


def _reached(tree: CodeTree, module: str) -> set[str]:
    """Modules ``module`` imports, transitively, not through a package's ``__init__``."""
    seen, todo = set(), [module]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo.extend(n for n in tree.imports(m) if not _is_init(tree, n))
    return seen - {module}


def modules(tree: CodeTree) -> list[str]:
    """Every module of the tree's packages (a package as its dotted name), sorted."""
    out = []
    for top, path in tree.roots.items():
        src = Path(path)
        for p in sorted(src.rglob("*.py")):
            parts = (top, *p.relative_to(src).with_suffix("").parts)
            out.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return sorted(out)


#: the layers, lowest first, each with the modules it holds
LAYERS = ("core", "paper_check", "study", "render", "cli")


def layer(module: str) -> str:
    """The layer of ``module`` (dotted, under afhsm or paper_check)."""
    if module in ("afhsm.cli", "afhsm.__main__"):
        return "cli"
    for pkg, name in (("afhsm.render", "render"), ("afhsm.study", "study"), ("paper_check", "paper_check")):
        if module == pkg or module.startswith(pkg + "."):
            return name
    if module == "afhsm" or module.startswith("afhsm."):
        return "core"
    raise ValueError(f"{module}: in no layer")


def layer_violations(tree: CodeTree) -> list[str]:
    """``importer -> imported`` for every import of a higher layer's module (sorted)."""
    rank = {name: k for k, name in enumerate(LAYERS)}
    return [f"{m} -> {n}" for m in modules(tree) for n in sorted(tree.imports(m)) if rank[layer(n)] > rank[layer(m)]]


def import_cycles(tree: CodeTree) -> list[list[str]]:
    """Strongly connected components of more than one module (each sorted; edges into a
    package's ``__init__`` left out, see the module docstring), sorted."""
    graph = {m: sorted(n for n in tree.imports(m) if not _is_init(tree, n)) for m in modules(tree)}
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    for root in graph:  # Tarjan's algorithm, iterative
        if root in index:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = len(index)
                stack.append(v)
                on_stack.add(v)
            for k in range(i, len(graph[v])):
                w = graph[v][k]
                if w not in index:
                    work += [(v, k + 1), (w, 0)]
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
                if work:
                    u = work[-1][0]
                    low[u] = min(low[u], low[v])
    return sorted(out)


def test_model_does_not_import_config(tree):
    """config reads the file and hands Table 2 to the model, never the other way round."""
    assert "afhsm.model" in tree.imports("afhsm.config")
    assert "afhsm.config" not in _reached(tree, "afhsm.model")


def test_layout_has_the_core_the_studies_and_the_rendering(tree):
    """The simulation core at the top of the package, the studies and the rendering in subpackages."""
    mods = set(modules(tree))
    core = {"model", "trajectory", "fuzzy", "controllers", "_kernel", "_design", "design", "simulate", "metrics"}
    core |= {"config"}
    study = {"robustness", "ablation", "errata", "multiverse", "multiverse_analysis", "multiverse_cli", "estimator"}
    study |= {"resolution"}
    render = {"figures", "style", "diagrams", "robustness_figures", "report", "estimator_report", "multiverse_report"}
    assert {f"afhsm.{m}" for m in core} <= mods
    assert {f"afhsm.study.{m}" for m in study} <= mods
    assert {f"afhsm.render.{m}" for m in render} <= mods
    assert not {f"afhsm.{m}" for m in study | render} & mods, "a study or renderer left at the top"
    assert {layer(m) for m in mods} == set(LAYERS)


def test_every_import_goes_to_the_same_or_a_lower_layer(tree):
    """core -> paper_check -> study -> render -> cli: no module imports a module of a higher
    layer (anywhere in it, function-level imports included).  paper_check may import the
    core (lazily), never a study or the rendering; a study never a renderer."""
    bad = layer_violations(tree)
    assert not bad, "imports of a higher layer:\n" + "\n".join(bad)


def test_no_modules_import_each_other_in_a_circle(tree):
    """No strongly connected component of more than one module in the import graph of
    afhsm and paper_check (a circle is a layer split in two that still needs both halves)."""
    cycles = import_cycles(tree)
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def test_no_study_or_renderer_imports_the_command_line(tree):
    """``import afhsm.render.report`` (or any study or renderer) loads nothing of afhsm.cli."""
    for m in modules(tree):
        if layer(m) in ("study", "render"):
            assert not set(tree.closure(m)) & {"afhsm.cli", "afhsm.__main__"}, m


def _fake(tmp_path, files: dict[str, str]) -> CodeTree:
    """A CodeTree over packages afhsm and paper_check in ``tmp_path`` with ``files``
    (path -> source; every folder gets an empty ``__init__.py`` unless given)."""
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    for d in ("afhsm", "paper_check"):
        (tmp_path / d).mkdir(exist_ok=True)
        for folder in [tmp_path / d, *(p for p in (tmp_path / d).rglob("*") if p.is_dir())]:
            init = folder / "__init__.py"
            if not init.exists():
                init.write_text("")
    return CodeTree({"afhsm": tmp_path / "afhsm", "paper_check": tmp_path / "paper_check"})


def test_the_layer_check_reports_every_upward_import(tmp_path):
    """On a fake package: each kind of upward import is named, importer -> imported
    (inside a function too); imports of the same or a lower layer are not."""
    t = _fake(
        tmp_path,
        {
            "afhsm/model.py": "def f():\n    from .render.figures import X\n    return X\n",
            "afhsm/cli.py": "from .render import figures\n",
            "afhsm/study/s.py": "from .. import model\nfrom ..render.figures import X\n",
            "afhsm/render/figures.py": "import paper_check.v\nX = 1\n",
            "afhsm/render/r.py": "from ..study import s\nfrom .. import cli\n",
            "paper_check/v.py": "def g():\n    import afhsm.model\n    from afhsm.study import s\n",
        },
    )
    assert layer_violations(t) == [
        "afhsm.model -> afhsm.render",
        "afhsm.model -> afhsm.render.figures",
        "afhsm.render.r -> afhsm.cli",
        "afhsm.study.s -> afhsm.render",
        "afhsm.study.s -> afhsm.render.figures",
        "paper_check.v -> afhsm.study",
        "paper_check.v -> afhsm.study.s",
    ]


def test_the_cycle_check_reports_a_circle_and_not_a_package_init(tmp_path):
    """On a fake package: a -> b -> c -> a (one import inside a function) is reported as one
    component; afhsm/__init__ importing a module that imports the package is not a circle."""
    t = _fake(
        tmp_path,
        {
            "afhsm/__init__.py": "from .d import Y\n",
            "afhsm/a.py": "from . import b\n",
            "afhsm/b.py": "def f():\n    from .c import Z\n    return Z\n",
            "afhsm/c.py": "import afhsm.a\nZ = 1\n",
            "afhsm/d.py": "import afhsm\nY = 2\n",
            "afhsm/e.py": "from . import a\n",
        },
    )
    assert import_cycles(t) == [["afhsm.a", "afhsm.b", "afhsm.c"]]
    assert layer_violations(t) == []
    (tmp_path / "afhsm" / "c.py").write_text("Z = 1\n")  # the circle broken: nothing reported
    assert import_cycles(_fake(tmp_path, {})) == []


def test_the_compiled_loop_has_one_entry_point():
    """Setup.run is the one caller of the closed-loop kernel outside it (studies, benchmarks,
    simulate and the tests go through Setup.run / run_metrics), so its 20 arguments are packed once."""
    callers = [
        p.relative_to(ROOT).as_posix()
        for d in ("src", "benchmarks", "tests", "paper_check", "notebooks")
        for p in (ROOT / d).rglob("*.py")
        if "_run_one(" in p.read_text() and p.name not in ("_kernel.py", "test_layout.py")
    ]
    assert callers == ["src/afhsm/simulate.py"], callers
    text = (ROOT / "src" / "afhsm" / "simulate.py").read_text()
    assert text.count("K._run_one(") == 1
