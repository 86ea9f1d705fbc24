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
