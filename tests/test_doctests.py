"""The Examples sections of the public API's docstrings run as doctests (numpydoc style).

Each module listed here is run through :func:`doctest.testmod`; a module in
``WITH_EXAMPLES`` must hold at least one example, and none may fail.  The examples
are kept cheap: a 12 s L-shaped scenario at most, numbers rounded to a few digits.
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
    "afhsm.study.workload",
)
#: study modules whose entry point is documented without a runnable example (it would need a
#: full study run: "Examples: see tests/..."); any doctest they gain must pass too
WITHOUT_EXAMPLES = (
    "afhsm.study.ablation",
    "afhsm.study.control_rate",
    "afhsm.study.errata",
    "afhsm.study.estimator",
    "afhsm.study.fronts",
    "afhsm.study.fronts_analysis",
    "afhsm.study.gain_rules",
    "afhsm.study.multiverse",
    "afhsm.study.multiverse_analysis",
    "afhsm.study.reference",
    "afhsm.study.resolution",
    "afhsm.study.robustness",
    "afhsm.study.tables",
)


@pytest.mark.parametrize("name", WITH_EXAMPLES + WITHOUT_EXAMPLES)
def test_docstring_examples_run(name):
    # importlib: ``afhsm.simulate`` the attribute is the function, not the module
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, report=True)
    if name in WITH_EXAMPLES:
        assert result.attempted > 0, f"{name}: no doctest found"
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"
