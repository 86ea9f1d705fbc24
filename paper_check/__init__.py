"""Check the paper's claims against the replication's summary table.

The claims are data (``paper_check/claims.yaml``); every claim is evaluated in each
of its scenarios from ``results/tables/summary.csv`` (one row per scenario x
controller).  Known deviations are marked in the claims file and reported as
NOT REPRODUCED, with pytest's strict-xfail semantics (see :mod:`paper_check.verdicts`).

Beside the numerical tie rule every comparative verdict is judged under a practical-equivalence
band (``config/assumptions.yaml``, entry ``verdicts.practical_band``): its ``margin`` and
``practical_status`` stand next to its ``status``, never pooled, and rows sharing one mechanism
are counted as one finding (``findings`` of the verdicts JSON).

The judged content of the claims (relations, thresholds, expected statuses) is pinned by
``paper_check/claims.lock.json`` (:mod:`paper_check.fingerprint`): a claims file that differs
is refused unless the change is recorded with ``paper-check --record-claims --reason "..."``.
The verdicts record the code and the configuration that made them
(:mod:`paper_check.made_by`); the gate and the reports refuse results made by other code or
another config than the checkout's.

Python API
----------
``evaluate(summary_rows, claims, config) -> list[dict]``
    Verdicts, one per (claim, scenario), with per-metric evidence.
``check_files(summary, claims, config) -> list[dict]``
    The same from file paths.
``render_text / render_markdown(verdicts) -> str``
    Verdict tables for the terminal and for Markdown (the HTML report draws its own,
    :mod:`afhsm.render.html`, from ``evidence_text`` and ``totals_text``).
``exit_code(verdicts, strict=False) -> int``
    0 when every verdict agrees with the claims file.
``InputError``
    Raised for a missing or malformed input.
"""

from .check import check_files, write_json_atomic
from .cli import main
from .inputs import InputError, ValidatedClaims, load_claims, read_summary_csv, validate_claims
from .render import render_markdown, render_text
from .verdicts import LABELS, count_outcomes, evaluate, exit_code

__all__ = [
    "InputError",
    "LABELS",
    "check_files",
    "count_outcomes",
    "evaluate",
    "exit_code",
    "load_claims",
    "main",
    "read_summary_csv",
    "render_markdown",
    "render_text",
    "validate_claims",
    "ValidatedClaims",
    "write_json_atomic",
]
