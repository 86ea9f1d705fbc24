"""Rendering: figures, diagrams and the HTML report, drawn from the results of the core and the studies.

:mod:`~afhsm.render.figures` (Figures 3-22), :mod:`~afhsm.render.diagrams` (Figures 1 and 2),
:mod:`~afhsm.render.robustness_figures`, :mod:`~afhsm.render.estimator_report`,
:mod:`~afhsm.render.multiverse_report` and :mod:`~afhsm.render.report` (the HTML report).

Rendering may import the core and the studies; the core never imports rendering
(``tests/test_layout.py``).  Nothing is imported here: matplotlib is loaded only by the
module that draws.
"""
