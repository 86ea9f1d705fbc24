"""The studies built on the simulation core: each runs the closed loop many times, judges it and draws it.

A study with more than one module is a package holding its computation (``runs``), its judgement
(``analysis``), its figures and report section (``figures``) and, where it has several verbs, its command
line (``cli``): :mod:`~afhsm.study.paper` (the paper's Figures 1-22), :mod:`~afhsm.study.summary` (the
summary table of the paper's runs), :mod:`~afhsm.study.robustness` (Monte Carlo, gain map, theory,
baselines, saturation), :mod:`~afhsm.study.estimator` (estimator diagnostics, Eq 55),
:mod:`~afhsm.study.control_rate`, :mod:`~afhsm.study.fronts` (error against effort),
:mod:`~afhsm.study.multiverse` (every unstated choice) and :mod:`~afhsm.study.reference` (did this rerun
reproduce the reference?).  A study of one module stays one: :mod:`~afhsm.study.ablation` (equal gains),
:mod:`~afhsm.study.errata` (evidence of each deviation from the printed equations),
:mod:`~afhsm.study.gain_rules`, :mod:`~afhsm.study.resolution` (numerical resolution of every metric),
:mod:`~afhsm.study.matched_effort`.

A study imports the core (:mod:`afhsm.simulate`, :mod:`afhsm.physics.metrics`, :mod:`afhsm.config`, ...),
paper_check and the plotting kit (:mod:`afhsm.render`, its figures only); inside a package the command
line imports the figures, the figures the analysis, the analysis the runs, never the other way; the core
never imports a study (import-linter's contracts in pyproject.toml, ``tests/test_import_contracts.py``).
Nothing is imported here: each study is its own command (``afhsm <study> <verb>``).
"""
