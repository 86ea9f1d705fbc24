"""Reference results: did this rerun reproduce the replication, and how closely?

    afhsm reference compare --results results --figures figures --reference reference \
        --out results/reference_check.json
    afhsm reference refresh --results results --figures figures --reference reference

``reference/`` holds the outputs of a default run under the lock
(``requirements/lock.txt``): the summary and equal-gain tables, the verdicts, the
multiverse tables with its per-run and per-point rows, the data summary of every
figure (:mod:`afhsm.render.figdata`) with its PNG hash, and the config hash, numba
target and package versions of that run (``reference/manifest.json``).

``compare`` writes ``results/reference_check.json`` with a ``class``:

``EXACT``
    every table, JSON and figure byte-identical.
``NUMERIC``
    every number within the relative tolerance :data:`RTOL` and every verdict,
    hold count, flip point and figure's data the same (PNG bytes may differ: they
    follow the fonts).  1e-6 is far above the round-off of another CPU, compiler
    or libm (measured: docs/reproducibility.md) and far below any difference a verdict hinges on.
``EDGE``
    the only differences come from multiverse runs on the divergence edge or from
    design points on a verdict threshold, each listed in ``edge`` with its
    distance, and every paper-level verdict the same.  A run is on the divergence
    edge when it diverged in both (distance 0: its metrics up to the stop amplify
    round-off), or in one of the two and, in the other, its peak error after
    the transient came within :data:`EDGE_DISTANCE` of the divergence bound
    (``maxss_pos`` against ``simulation.position_error_bound``, ``maxss_theta``
    against ``heading_error_bound_deg``): distance ``1 - peak / bound``.  Measured:
    a round-off change (a 3 x 3 solve's last bit) turned a diverging triangle AFHSM
    run into one that stays bounded with a 0.30 m settled peak (distance 0.97),
    while 98 % of the 2078 bounded runs of the default design stay below 0.16 m.  A
    run whose settled error passed 1 % of the bound is far from tracking, and
    whether it crosses the bound before the run ends rides on round-off.  A point is on a verdict threshold when its verdict changed
    while its response ``y`` moved by at most ``RTOL`` (relative, floor 1): the
    threshold then lies within ``|dy|`` of it.  The hold counts and divergence
    counts must move by exactly what these points account for.
``DIFFERENT``
    anything else.

``match`` is true for EXACT and NUMERIC; ``exact`` for EXACT.  ``differences``
lists what is beyond the tolerance, ``edge`` the edge runs and points, ``figures``
per PNG ``equal`` / ``png_differs`` (same data, other bytes) / ``data_differs`` /
``missing``.  ``difference_table`` has one row per entry of ``differences`` and then
of ``derived_differences`` (``file``, ``row``, ``field``, ``recorded``, ``now``, ``rel``:
the largest relative difference, None when the two differ in text; ``text``, the entry;
``derived``), what the reports show.  Non-finite values (NaN, Inf) are compared, never
raised: NaN equals NaN, anything else against a non-finite value is a difference.

Numbers are judged as numbers wherever they are: in numeric cells, inside text cells
(``fronts/runs.csv``'s ``overrides``: ``{"eta": 0.5, "gamma": [...]}``), in the JSON files
(``multiverse/joint.json``'s lists included) and in the texts of the figure data
(:func:`cell_rel`).  A cell that is a JSON object or array on both sides is compared as
parsed JSON: the same keys, list lengths and texts, and every number within the
tolerance.  Any other text is split by one tokenizer (:func:`tokens`: signed decimals with
exponents, ``inf``, ``infinity``, ``nan``; digits glued to a name such as ``fig03`` stay
text) and must have the same text between the same count of numbers, each within the
tolerance.  A cell whose numbers all agree within :data:`RTOL` counts as NUMERIC, never
DIFFERENT; its largest relative difference goes into ``metrics`` as a numeric cell's (a case
measured on another CPU: docs/reproducibility.md, "Numbers are compared as numbers").

The package, by idea: :mod:`.cells` (numbers compared as numbers), :mod:`.files` (what is
compared), :mod:`.edges` (the EDGE class), :mod:`.check` (:func:`compare`), :mod:`.record`
(:func:`refresh`, the variants) and :mod:`.command` (the command line).  Every name is importable
from here.
"""

from __future__ import annotations

from .cells import _NOT_JSON as _NOT_JSON
from .cells import _NUMBER as _NUMBER
from .cells import RTOL, cell_rel, tokens
from .cells import _as_json as _as_json
from .cells import _has_number as _has_number
from .cells import _json_num as _json_num
from .cells import _json_rel as _json_rel
from .cells import _num as _num
from .cells import _rel as _rel
from .cells import _rel_num as _rel_num
from .cells import _text_rel as _text_rel
from .check import _compare_figures as _compare_figures
from .check import _compare_jsons as _compare_jsons
from .check import _compare_tables as _compare_tables
from .check import _figure_differences as _figure_differences
from .check import _row as _row
from .check import _short as _short
from .check import _statuses as _statuses
from .check import compare
from .command import cli_parser as cli_parser
from .command import main
from .edges import _DIVERGED as _DIVERGED
from .edges import EDGE_DISTANCE
from .edges import _bounds as _bounds
from .edges import _cells_equal as _cells_equal
from .edges import _edge_points as _edge_points
from .edges import _edge_runs as _edge_runs
from .edges import _holds_explained as _holds_explained
from .files import _DERIVED as _DERIVED
from .files import CLASSES, TABLES
from .files import JSONS as JSONS
from .files import KEPT as KEPT
from .files import _figure_data as _figure_data
from .files import _figures as _figures
from .files import _rows as _rows
from .files import _sha as _sha
from .record import VARIANT_FILES as VARIANT_FILES
from .record import _merged as _merged
from .record import refresh
from .record import refresh_variant as refresh_variant
from .record import variant_config_hash as variant_config_hash

__all__ = ["RTOL", "EDGE_DISTANCE", "TABLES", "CLASSES", "cell_rel", "compare", "refresh", "main", "tokens"]
