"""The Examples sections of the public API's docstrings run as doctests (numpydoc style).

Each module listed here is run through :func:`doctest.testmod`; a module in
``WITH_EXAMPLES`` must hold at least one example, and none may fail.  The examples
are kept cheap: a 12 s L-shaped scenario at most (a study's example swaps the paper's two
scenarios for it and shrinks its grid through the configuration), numbers rounded to a few digits.
"""

from __future__ import annotations

import ast
import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE

#: modules whose docstrings carry Examples sections
WITH_EXAMPLES = (
    "afhsm.engine.simulate",
    "afhsm.engine.setup",
    "afhsm.engine.kernel_inputs",
    "afhsm.engine.batch",
    "afhsm.engine.lane_inputs",
    "afhsm.physics.metrics",
    "afhsm.physics.model",
    "afhsm.physics.controllers",
    "afhsm.physics.trajectory",
    "afhsm.physics.fuzzy",
    "paper_check.verdicts",
    "afhsm.study.ablation",
    "afhsm.study.robustness.baselines",
    "afhsm.study.control_rate.runs",
    "afhsm.study.errata",
    "afhsm.study.estimator.runs",
    "afhsm.study.fronts.runs",
    "afhsm.study.fronts.analysis",
    "afhsm.study.gain_rules",
    "afhsm.study.matched_effort",
    "afhsm.study.multiverse.runs",
    "afhsm.study.multiverse.analysis.verdicts",
    "afhsm.study.multiverse.analysis.band",
    "afhsm.study.resolution",
    "afhsm.study.robustness.runs",
    "afhsm.study.summary.table",
    "afhsm.study.workload",
    "afhsm.study.reference.cells",
    "afhsm.study._stats",
    "afhsm.render.style",
    "afhsm.plumbing.schema",
)
#: modules whose doctests another test runs (with its own option flags)
DOCTESTED_ELSEWHERE = {
    "afhsm.numerics.detmath": "tests/test_detmath.py",  # the package and its modules
    "afhsm.numerics.detmath._explog": "tests/test_detmath.py",
    "afhsm.numerics.detmath._trig": "tests/test_detmath.py",
    "afhsm.numerics.detmath._atan2_hypot": "tests/test_detmath.py",
    "afhsm.numerics.detmath._arrays": "tests/test_detmath.py",
    "afhsm.numerics.detmath._interpreted": "tests/test_detmath.py",
    "afhsm.config": "tests/test_config_resolver.py",
    "afhsm.engine.lane_groups": "tests/test_lane_groups.py",
}
#: study modules documented without a runnable example; any doctest they gain must pass too.
#: The packages split by idea, whose examples sit in their modules listed above
#: (reference.compare needs a whole run's outputs and names its tests, but the
#: package's cell comparison, cell_rel and tokens in reference.cells, has examples)
WITHOUT_EXAMPLES: tuple[str, ...] = ("afhsm.study.multiverse.analysis", "afhsm.study.reference")


@pytest.mark.parametrize("name", WITH_EXAMPLES + WITHOUT_EXAMPLES)
def test_docstring_examples_run(name):
    # importlib: ``afhsm.simulate`` the attribute is the function, not the module
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, report=True)
    if name in WITH_EXAMPLES:
        assert result.attempted > 0, f"{name}: no doctest found"
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"


#: a study's modules that draw, write text or parse, not compute: its figures (and their cells), the
#: multiverse's finding sentences, its command line,
#: the paper's figures (afhsm.study.paper) and the summary's HTML
NOT_COMPUTING = ("figures", "cells", "specification_curve", "finding", "cli", "paper", "html", "__main__")


def study_computations() -> set[str]:
    """Every module of afhsm.study that computes: a study of one module, or a study package's runs and
    analysis (and the other modules it computes with), with the packages that hold them (the
    multiverse's analysis, the reference) as one name each when listed so."""
    import pkgutil

    import afhsm.study

    out = set()
    for m in pkgutil.walk_packages(afhsm.study.__path__, "afhsm.study."):
        parts = m.name.split(".")[2:]
        if any(p.startswith("_") and p != "_stats" for p in parts) or any(p in NOT_COMPUTING for p in parts):
            continue
        if m.ispkg and m.name.count(".") == 2 and m.name not in WITHOUT_EXAMPLES:
            continue  # a study package: its modules are listed, not it
        if any(m.name.startswith(f"{w}.") for w in WITHOUT_EXAMPLES):
            continue  # inside a package listed whole
        out.add(m.name)
    return out


def test_every_study_module_is_listed():
    """A new study module (or a study package's runs or analysis) is doctested or named above as without
    examples, never left out."""
    listed = set(WITH_EXAMPLES + WITHOUT_EXAMPLES)
    studies = study_computations()
    assert {"afhsm.study.fronts.runs", "afhsm.study.ablation", "afhsm.study.multiverse.analysis"} <= studies
    assert not studies - listed, f"study modules in neither list: {sorted(studies - listed)}"


def _modules_with_examples() -> set[str]:
    """Modules of src/afhsm and paper_check holding a docstring with a ``>>>`` example."""
    out = set()
    # paper_check sits beside src/ today; under src/ after the layout change
    for base, top in ((ROOT / "src", "afhsm"), (ROOT / "src", "paper_check"), (ROOT, "paper_check")):
        for path in sorted((base / top).rglob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            nodes = [tree, *(n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.ClassDef)))]
            if any(">>> " in (ast.get_docstring(n) or "") for n in nodes):
                parts = path.relative_to(base).with_suffix("").parts
                out.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


def test_every_example_runs():
    """No docstring example is left out of the suite: its module is listed here or run by another test."""
    found = _modules_with_examples()
    assert "afhsm.engine.simulate" in found  # the scan sees the examples
    left_out = found - set(WITH_EXAMPLES) - set(DOCTESTED_ELSEWHERE)
    assert not left_out, f"modules whose examples no test runs: {sorted(left_out)}"
    for name, test in DOCTESTED_ELSEWHERE.items():
        assert "testmod" in (ROOT / test).read_text(encoding="utf-8"), (name, test)


def count_examples() -> tuple[int, int]:
    """``(Examples sections, doctest statements in them)`` of the docstrings the suite runs."""
    import re

    sections = statements = 0
    for name in (*WITH_EXAMPLES, *WITHOUT_EXAMPLES, *DOCTESTED_ELSEWHERE):
        for test in doctest.DocTestFinder().find(importlib.import_module(name)):
            if test.examples and re.search(r"^\s*Examples\n\s*-{3,}", test.docstring or "", re.M):
                sections += 1
                statements += len(test.examples)
    return sections, statements


if __name__ == "__main__":  # python tests/test_doctests.py: the count the closing note quotes
    sections, statements = count_examples()
    print(f"doctested Examples sections: {sections}; doctest statements in them: {statements}")
