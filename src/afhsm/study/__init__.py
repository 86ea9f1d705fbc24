"""The studies built on the simulation core: each runs the closed loop many times and judges it.

:mod:`~afhsm.study.robustness` (Monte Carlo, gain map, theory, baselines, saturation),
:mod:`~afhsm.study.ablation` (equal gains), :mod:`~afhsm.study.errata` (evidence of each
deviation from the printed equations), :mod:`~afhsm.study.resolution` (numerical
resolution of every metric), :mod:`~afhsm.study.estimator` (estimator diagnostics, Eq 55),
:mod:`~afhsm.study.multiverse`, :mod:`~afhsm.study.multiverse_analysis` and their command
line :mod:`~afhsm.study.multiverse_cli` (every unstated choice), :mod:`~afhsm.study.tables`
(summary table of the runs) and :mod:`~afhsm.study.reference` (did this rerun reproduce the
reference?).

A study imports the core (:mod:`afhsm.simulate`, :mod:`afhsm.physics.metrics`, :mod:`afhsm.config`,
...) and paper_check, never the rendering: a study's figures are drawn by the renderers
(:mod:`afhsm.render`), which read the study's tables; the core never imports a study
(import-linter's contracts in pyproject.toml, ``tests/test_import_contracts.py``).  Nothing
is imported here: each study is its own command (``afhsm <study> <verb>``).
"""
