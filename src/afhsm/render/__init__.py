"""Rendering: figures, diagrams and the HTML report, drawn from the results of the core and the studies.

:mod:`~afhsm.render.figures` (Figures 3-22), :mod:`~afhsm.render.diagrams` (Figures 1 and 2),
:mod:`~afhsm.render.robustness_figures`, :mod:`~afhsm.render.estimator_report`,
:mod:`~afhsm.render.multiverse_report` and :mod:`~afhsm.render.report` (the HTML report), all
with the style and the atomic save of :mod:`~afhsm.render.style`.

Rendering may import the core, paper_check and the studies; none of them imports rendering, and
rendering does not import the command line (import-linter's contracts in pyproject.toml,
``tests/test_import_contracts.py``).  Nothing is imported here: matplotlib is loaded only by
the module that draws.
"""
