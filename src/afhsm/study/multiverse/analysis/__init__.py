"""Judging the multiverse: hold fractions, sensitivity, flip points, the joint question.

Claims are judged by :func:`paper_check.evaluate` itself on per-point summary
rows (one per scenario x controller, the metrics of :mod:`afhsm.physics.metrics`), so the
claim definitions stay in ``paper_check/claims.yaml``.  Only *comparative*
claims enter (their relation's ``rhs`` is a controller name, e.g. ``afhsm < sm``);
a claim holds at a point only when its status is ``"reproduced"``.

Response of the sensitivity analysis: per (claim, scenario) the **worst metric**
``y = max_k log(AFHSM/SM)_k`` over the claim's judged metrics (the ratios of
``verdict["metrics"][k]["ratio"]``); for the claims' ``<`` relation the claim holds
exactly when ``y < 0``.  A point where a run diverged gets ``y = +Y_CLIP`` when AFHSM
diverged (the claim does not hold), ``-Y_CLIP`` when only SM did (it holds) and 0 when
both did (no comparison, it does not hold).  Because one such point can carry
the Morris mu* of the choices stepped next to it, ``sensitivity.csv`` also gives mu*
and sigma over the trajectories without a diverged run (``mu_star_no_diverged``,
``sigma_no_diverged``, ``trajectories_no_diverged``; :func:`morris_without_diverged`).

Gain rules (``multiverse.gain_rules``, :mod:`afhsm.plumbing.rules`) are forks, never
pooled: every rule's runs are judged against that rule's own resolution rows, and the
fair rule (the headline) alone feeds ``verdicts.csv``, ``hold_fractions.csv``, the
sensitivity, ``flip_points.csv`` and the all-claims-hold point.  Every rule gets its
hold fractions (``hold_fractions_by_rule.csv``), its flip points
(``flip_points_by_rule.csv``) and its joint fraction (``joint.json`` ``by_gain_rule``).
A rule undefined at a point (no gain of a measured rule, or its runs leave the bound) gives no verdict
there: its fractions are over the points where it is defined, with the count of the
others.

At a point with measurement noise and ``multiverse.noise_seeds`` > 1, the seed spread
of each ratio (run_point's ``afhsm/sm`` rows) joins the default runs' resolution in
that point's tie limit.

Outputs (``results/multiverse/``): ``runs.csv`` (column ``gain_rule``),
``verdicts.csv`` (point, claim, scenario, status, holds, y), ``hold_fractions.csv``,
``hold_fractions_by_rule.csv``, ``sensitivity.csv``, ``flip_points.csv``,
``flip_points_by_rule.csv``, ``joint.json``, and the central all-hold point's variant
(``all_claims_central.yaml`` in the pipeline).

The one change (:func:`one_change`, ``afhsm multiverse one-change``): the band of
one choice at the printed setting where every comparative claim holds (:func:`holding_band`,
the flip search), and the fewest changes from the printed setting that make every claim hold,
from the central point (:func:`minimise_changes`); ``one_change.csv``,
``one_change_evaluations.csv``, ``one_change_steps.csv``, ``one_change.json`` (its sentences,
:func:`band_sentence` and :func:`variant_sentence`, are the one source of README's, the
report's and the variant's text) and the shipped ``all_claims_hold.yaml``
(:func:`write_minimal_variant`).

The package, by idea: :mod:`.verdicts` (judging one point), :mod:`.intervals` (hold fractions'
intervals, the sensitivity indices), :mod:`.flips` (flip points), :mod:`.reading` (the runs and
parts read), :mod:`.by_rule` (the gain rules' forks), :mod:`.all_hold` (the all-claims-hold points
and their variant), :mod:`.analysis` (:func:`analyse`, the driver), :mod:`.band` (the one change)
and :mod:`.sentences` (one_change.json and its sentences).  Every name is importable from here.
"""

from __future__ import annotations

from .all_hold import _central_all_hold as _central_all_hold
from .all_hold import _from_printed as _from_printed
from .all_hold import _moved as _moved
from .all_hold import _nearest_all_hold as _nearest_all_hold
from .all_hold import _nested as _nested
from .all_hold import _write_variant as _write_variant
from .analyse import analyse
from .band import _band_row as _band_row
from .band import _signature as _signature
from .band import holding_band, minimise_changes, one_change, write_minimal_variant
from .by_rule import _joint_by_rule as _joint_by_rule
from .by_rule import _judge_rule as _judge_rule
from .by_rule import _rule_fractions as _rule_fractions
from .flips import find_flip, flip_points
from .flips import find_flips as find_flips
from .intervals import BOOTSTRAP_REPLICATES as BOOTSTRAP_REPLICATES
from .intervals import fraction_interval as fraction_interval
from .intervals import morris_indices, morris_without_diverged, sobol_indices, wilson
from .intervals import trajectory_bootstrap as trajectory_bootstrap
from .reading import _ROW_ORDER as _ROW_ORDER
from .reading import _TEXT_COLUMNS as _TEXT_COLUMNS
from .reading import FLIP_KEY as FLIP_KEY
from .reading import RUN_KEY as RUN_KEY
from .reading import _read_by_rule as _read_by_rule
from .reading import _read_flips as _read_flips
from .reading import _read_runs as _read_runs
from .sentences import SHIPPED_VARIANT as SHIPPED_VARIANT
from .sentences import _fmt as _fmt
from .sentences import _known as _known
from .sentences import band_sentence, one_change_summary, variant_sentence
from .verdicts import Y_CLIP as Y_CLIP
from .verdicts import _only_scenario as _only_scenario
from .verdicts import claim_pairs as claim_pairs
from .verdicts import comparative_doc, judge
from .verdicts import rule_resolution as rule_resolution

__all__ = [
    "comparative_doc",
    "judge",
    "wilson",
    "morris_indices",
    "morris_without_diverged",
    "sobol_indices",
    "find_flip",
    "flip_points",
    "analyse",
    "holding_band",
    "minimise_changes",
    "one_change",
    "write_minimal_variant",
    "one_change_summary",
    "band_sentence",
    "variant_sentence",
]
