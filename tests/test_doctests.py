"""The Examples sections of the public API's docstrings run as doctests (numpydoc style).

Each module listed here is run through :func:`doctest.testmod`; a module in
``WITH_EXAMPLES`` must hold at least one example, and none may fail.  The examples
are kept cheap: a 12 s L-shaped scenario at most (a study's example swaps the paper's two
scenarios for it and shrinks its grid through the configuration), numbers rounded to a few digits.
"""

from __future__ import annotations

import doctest
import importlib

import pytest

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE

#: modules whose docstrings carry Examples sections
WITH_EXAMPLES = (
    "afhsm.simulate",
    "afhsm.metrics",
    "afhsm.model",
    "afhsm.controllers",
    "afhsm.trajectory",
    "afhsm.fuzzy",
    "paper_check.verdicts",
    "afhsm.study.ablation",
    "afhsm.study.control_rate",
    "afhsm.study.errata",
    "afhsm.study.estimator",
    "afhsm.study.fronts",
    "afhsm.study.fronts_analysis",
    "afhsm.study.gain_rules",
    "afhsm.study.matched_effort",
    "afhsm.study.multiverse",
    "afhsm.study.multiverse_analysis",
    "afhsm.study.resolution",
    "afhsm.study.robustness",
    "afhsm.study.tables",
    "afhsm.study.workload",
)
#: study modules whose entry point is documented without a runnable example (it compares a
#: whole run's output folder with reference/: "Examples: see tests/..."); any doctest they
#: gain must pass too
WITHOUT_EXAMPLES = ("afhsm.study.reference",)


@pytest.mark.parametrize("name", WITH_EXAMPLES + WITHOUT_EXAMPLES)
def test_docstring_examples_run(name):
    # importlib: ``afhsm.simulate`` the attribute is the function, not the module
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, report=True)
    if name in WITH_EXAMPLES:
        assert result.attempted > 0, f"{name}: no doctest found"
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"


def test_every_study_module_is_listed():
    """A new study module is doctested or named above as without examples, never left out."""
    import pkgutil

    import afhsm.study

    listed = set(WITH_EXAMPLES + WITHOUT_EXAMPLES)
    studies = {
        f"afhsm.study.{m.name}"
        for m in pkgutil.iter_modules(afhsm.study.__path__)
        if not m.name.startswith("_") and not m.name.endswith("_cli")  # command lines hold no computation
    }
    assert not studies - listed, f"study modules in neither list: {sorted(studies - listed)}"
