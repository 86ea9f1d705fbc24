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
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import re
import shutil
import sys
from pathlib import Path

from ..config import config_hash, load_config
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_json, check_output
from ..plumbing.tables_io import InputFileError, read_keyed_table

__all__ = ["RTOL", "EDGE_DISTANCE", "TABLES", "CLASSES", "cell_rel", "compare", "refresh", "main", "tokens"]

#: relative tolerance of NUMERIC (see the module docstring)
RTOL = 1e-6
#: largest distance 1 - peak / bound of a non-diverged twin for a run on the divergence edge
EDGE_DISTANCE = 0.99
CLASSES = ("EXACT", "NUMERIC", "EDGE", "DIFFERENT")
#: tables compared (path under results/, key columns of a row)
TABLES = {
    "tables/summary.csv": ("scenario", "controller"),
    "tables/equal_gain.csv": ("scenario", "controller", "gamma_from"),
    "tables/gain_rules.csv": ("rule", "scenario", "controller"),
    "tables/verdicts_by_rule.csv": ("rule", "claim", "scenario"),
    "tables/resolution.csv": ("scenario", "controller", "metric", "gamma_from"),
    "tables/control_rate.csv": ("scenario", "controller", "rate_hz"),
    "tables/matched_effort.csv": ("scenario", "controller", "quantity", "axis"),
    "fronts/runs.csv": ("scenario", "controller", "setting"),
    "fronts/dominance.csv": ("claim", "scenario", "error_metric", "effort_metric"),
    "fronts/all_hold_pairs.csv": ("afhsm_setting", "sm_setting"),
    "multiverse/hold_fractions.csv": ("claim", "scenario"),
    "multiverse/hold_fractions_by_rule.csv": ("gain_rule", "claim", "scenario"),
    "multiverse/flip_points.csv": ("claim", "scenario", "choice"),
    "multiverse/flip_points_by_rule.csv": ("gain_rule", "claim", "scenario", "choice"),
    "multiverse/sensitivity.csv": ("claim", "scenario", "choice"),
    "multiverse/runs.csv": ("point", "gain_rule", "scenario", "controller"),
    "multiverse/verdicts.csv": ("point", "claim", "scenario"),
}
#: tables whose differences an EDGE class may explain (derived from the multiverse runs)
_DERIVED = (
    "multiverse/hold_fractions.csv",
    "multiverse/hold_fractions_by_rule.csv",
    "multiverse/sensitivity.csv",
    "multiverse/joint.json",
)
JSONS = ("paper_check.json", "multiverse/joint.json")
#: kept in reference/ for README's and docs' generated sentences (afhsm docs update), not compared:
#: the one-change search is a finding built on the multiverse's verdicts, which are compared
KEPT = ("multiverse/one_change.json", "multiverse/one_change.csv")


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _figures(figdir: Path, names=None) -> dict:
    """sha256 of the figures ``names`` (every PNG of ``figdir`` when None: refresh only)."""
    paths = sorted(figdir.glob("*.png")) if names is None else [figdir / n for n in sorted(names)]
    return {p.name: _sha(p) for p in paths if p.is_file()}


def _figure_data(figdir: Path, names=None) -> dict:
    """The figure-data summaries of ``names`` (every ``*.data.json`` of ``figdir`` when None)."""
    out = {}
    if names is None:
        paths = sorted(figdir.glob("*.data.json"))
    else:
        paths = [figdir / n.replace(".png", ".data.json") for n in sorted(names)]
    for p in paths:
        if not p.is_file():
            continue
        try:
            out[p.name.replace(".data.json", ".png")] = json.loads(p.read_text())
        except ValueError:
            out[p.name.replace(".data.json", ".png")] = {"sha256": "unreadable"}
    return out


def _rows(path: Path, keys: tuple) -> tuple[list, dict]:
    """The header and ``{key: row}`` of a table; :class:`~afhsm.plumbing.tables_io.InputFileError` on a
    key given twice (a dict would keep the last row, and hide an altered one before it).  A key
    column the table does not have reads as "" (a table without ``gain_rule``: the fair rule)."""
    cols, rows = read_keyed_table(path, keys, what="table", defaults=dict.fromkeys(keys, ""))
    return cols, {tuple(r.get(k) or "" for k in keys): r for r in rows}


def _num(a):
    if isinstance(a, bool):  # JSON's true and false are no numbers
        return None
    try:
        return float(a)
    except (TypeError, ValueError, OverflowError):
        return None


def _rel_num(x: float, y: float) -> float:
    """Relative difference of two numbers: 0 for equal ones and for NaN against NaN, inf for a
    non-finite value against another value, else ``|x - y| / max(|x|, |y|)``."""
    if x == y or (math.isnan(x) and math.isnan(y)):
        return 0.0
    if not (math.isfinite(x) and math.isfinite(y)):
        return math.inf
    return abs(x - y) / max(abs(x), abs(y))


def _rel(a, b) -> float | None:
    """Relative difference of two cells (inf against a non-finite mismatch); None when not numbers."""
    x, y = _num(a), _num(b)
    if x is None or y is None:
        return None
    return _rel_num(x, y)


#: a number inside a text: an optional sign, then digits with an optional fraction and
#: exponent (``1``, ``-0.5``, ``.5``, ``1.``, ``1.194321511660492``, ``6e-11``, ``+1E+05``), or
#: ``inf``, ``infinity``, ``nan`` in any case (Python's and JSON's spellings).  Not a number when
#: glued to a name or a number before it (``fig03``, ``s0.03_eta0.5``, ``gamma_x2``, the ``3`` of
#: ``1.2.3`` stay text), nor inf / nan inside a word (``information``, ``nano``).
_NUMBER = re.compile(
    r"(?<![A-Za-z0-9_.])[-+]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?|(?:inf(?:inity)?|nan)(?![A-Za-z0-9_]))",
    re.IGNORECASE,
)


def tokens(text: str) -> tuple[list[str], list[float]]:
    """The texts between the numbers of ``text`` (one more than the numbers) and the numbers
    (:data:`_NUMBER`): ``'{"eta": 0.5}'`` -> ``(['{"eta": ', '}'], [0.5])``.

    Examples
    --------
    >>> tokens('{"eta": 0.5, "gamma": [1e-3, -2]}')
    (['{"eta": ', ', "gamma": [', ', ', ']}'], [0.5, 0.001, -2.0])
    >>> tokens("fig03")  # digits glued to a name stay text
    (['fig03'], [])
    """
    texts, numbers, at = [], [], 0
    for m in _NUMBER.finditer(text):
        texts.append(text[at : m.start()])
        numbers.append(float(m.group()))
        at = m.end()
    texts.append(text[at:])
    return texts, numbers


def _text_rel(a: str, b: str) -> float | None:
    """The largest relative difference of the numbers of two texts, 0 when they hold none; None
    when their numbers differ in count or the text between them differs (no number comparison
    then: the texts differ)."""
    ta, na = tokens(a)
    tb, nb = tokens(b)
    if ta != tb:  # the same text between the numbers, hence the same count of numbers
        return None
    return max(map(_rel_num, na, nb), default=0.0)


def _json_rel(x, y) -> float | None:
    """The largest relative difference of the numbers of two parsed JSON values of the same shape
    (the same keys, list lengths, and texts as :func:`_text_rel` judges them); None otherwise."""
    if isinstance(x, bool) or isinstance(y, bool) or x is None or y is None:
        return 0.0 if (x is y or (type(x) is type(y) and x == y)) else None
    if isinstance(x, (int, float)) and isinstance(y, (int, float)):
        return _rel_num(float(x), float(y))
    if isinstance(x, str) and isinstance(y, str):
        return 0.0 if x == y else _text_rel(x, y)
    if isinstance(x, dict) and isinstance(y, dict):
        if set(x) != set(y):
            return None
        pairs = [(x[k], y[k]) for k in x]
    elif isinstance(x, list) and isinstance(y, list):
        if len(x) != len(y):
            return None
        pairs = list(zip(x, y, strict=True))
    else:
        return None
    worst = 0.0
    for u, v in pairs:
        d = _json_rel(u, v)
        if d is None:
            return None
        worst = max(worst, d)
    return worst


_NOT_JSON = object()


def _as_json(text: str):
    """``text`` parsed when it is a JSON object or array, else :data:`_NOT_JSON`."""
    t = text.strip()
    if not t.startswith(("{", "[")):
        return _NOT_JSON
    try:
        return json.loads(t)
    except ValueError:
        return _NOT_JSON


def cell_rel(a, b) -> float | None:
    """How far apart two cells are, as numbers: their relative difference when both are numbers
    (:func:`_rel`), else the largest relative difference of the numbers inside them, both parsed as
    JSON when both are a JSON object or array (:func:`_json_rel`), else both split by one
    tokenizer (:func:`tokens`, :func:`_text_rel`).  0 for identical cells and for texts without
    numbers that are equal; None when they differ otherwise than in their numbers (a text, a key,
    a count of numbers): such cells differ whatever the tolerance.

    Examples
    --------
    A fronts ``overrides`` cell whose gamma scale took another last bit (NumPy's AVX-512
    ``power`` against AVX2's) is far inside :data:`RTOL`; another rule name is no number:

    >>> a = '{"eta": 0.5, "gamma": [1.1943215116604917, 2.0]}'
    >>> b = '{"eta": 0.5, "gamma": [1.194321511660492, 2.0]}'
    >>> f"{cell_rel(a, b):.2e}", cell_rel(a, b) <= RTOL
    ('1.86e-16', True)
    >>> cell_rel("fair", "measured") is None, cell_rel("fig03", "fig04") is None
    (True, True)
    """
    d = _rel(a, b)
    if d is not None:
        return d
    if a is None or b is None or isinstance(a, bool) or isinstance(b, bool):
        return 0.0 if a == b else None
    if not isinstance(a, str) or not isinstance(b, str):
        return _json_rel(a, b)
    if a == b:
        return 0.0
    ja, jb = _as_json(a), _as_json(b)
    if ja is not _NOT_JSON and jb is not _NOT_JSON:
        return _json_rel(ja, jb)
    return _text_rel(a, b)


def _has_number(text) -> bool:
    return isinstance(text, str) and _NUMBER.search(text) is not None


def _json_num(d: float):
    return d if math.isfinite(d) else "inf"


def _statuses(doc: dict) -> dict:
    return {f"{v['claim']}/{v['scenario']}": v["status"] for v in doc.get("verdicts", [])}


def _bounds(cfg: dict) -> tuple[float, float]:
    sim = cfg["simulation"]
    return float(sim["position_error_bound"]), math.radians(float(sim["heading_error_bound_deg"]))


#: run statuses of a run stopped by divergence (``afhsm.study.multiverse.run_point``)
_DIVERGED = ("error_bound", "nonfinite")


def _cells_equal(a: dict, b: dict, skip) -> bool:
    """Every cell of two rows equal within RTOL (numbers) or as text (anything else)."""
    for c, v in a.items():
        if c in skip:
            continue
        d = cell_rel(v, b.get(c))
        if d is None or d > RTOL:
            return False
    return True


def _edge_runs(ref: dict, run: dict, bounds) -> tuple[list, list]:
    """Split the multiverse runs that differ into divergence-edge runs and others."""
    edge, other = [], []
    for key in sorted(set(ref) & set(run)):
        a, b = ref[key], run[key]
        if a.get("status") == b.get("status") and _cells_equal(a, b, TABLES["multiverse/runs.csv"]):
            continue
        name = "/".join(k for k in key if k != "")  # a table without gain_rule: the fair rule
        diverged = [r for r in (a, b) if r.get("status") in _DIVERGED]
        if len(diverged) == 2:  # diverging in both: its metrics up to the stop amplify round-off
            edge.append(
                {
                    "kind": "divergence",
                    "run": name,
                    "distance": 0.0,
                    "status": f"{a.get('status')} -> {b.get('status')}",
                }
            )
            continue
        if len(diverged) == 1:
            twin = b if diverged[0] is a else a
            # the post-transient peaks: the initial pose offset is no sign of divergence
            pos, th = (_num(twin.get(f"maxss_{k}", twin.get(f"max_{k}"))) or 0.0 for k in ("pos", "theta"))
            peak = max(pos / bounds[0], th / bounds[1])
            dist = 1.0 - peak
            if dist <= EDGE_DISTANCE:
                edge.append(
                    {
                        "kind": "divergence",
                        "run": name,
                        "distance": round(dist, 6),
                        "status": f"{a.get('status')} -> {b.get('status')}",
                    }
                )
                continue
        other.append(f"multiverse/runs.csv: {name} changed ({a.get('status')} -> {b.get('status')})")
    return edge, other


def _edge_points(ref: dict, run: dict, edge_runs: list) -> tuple[list, list]:
    """Split the per-point verdicts that differ into edge points and others."""
    # run names are point/gain_rule/scenario/controller; verdicts.csv judges the fair rule
    runs = [e["run"].split("/") for e in edge_runs]
    edge_pts = {(r[0], r[-2]) for r in runs if len(r) < 4 or r[1] == "fair"}  # point, scenario
    edge, other = [], []
    for key in sorted(set(ref) & set(run)):
        a, b = ref[key], run[key]
        if (
            a.get("status") == b.get("status")
            and a.get("holds") == b.get("holds")
            and (_rel(a["y"], b["y"]) or 0.0) <= RTOL
        ):
            continue
        point, claim, scenario = key
        name = "/".join(key)
        if (point, scenario) in edge_pts:
            edge.append({"kind": "divergence", "point": name, "status": f"{a.get('status')} -> {b.get('status')}"})
            continue
        ya, yb = _num(a.get("y")), _num(b.get("y"))
        if ya is not None and yb is not None and abs(ya - yb) <= RTOL * max(1.0, abs(ya), abs(yb)):
            edge.append(
                {
                    "kind": "threshold",
                    "point": name,
                    "distance": abs(ya - yb),
                    "status": f"{a.get('status')} -> {b.get('status')}",
                }
            )
            continue
        other.append(
            f"multiverse/verdicts.csv: {name}: {a.get('status')} (y={a.get('y')}) -> {b.get('status')} (y={b.get('y')})"
        )
    return edge, other


def _holds_explained(ref_p: Path, run_p: Path, ref_v: dict, run_v: dict) -> list[str]:
    """The hold and divergence counts must move by exactly what the edge points account for."""
    out = []
    try:
        _, ref_h = _rows(ref_p, TABLES["multiverse/hold_fractions.csv"])
        _, run_h = _rows(run_p, TABLES["multiverse/hold_fractions.csv"])
    except InputFileError:
        return out  # a hold_fractions.csv with a row twice is a difference of its own (compare)

    def count(v, claim, sc, test):
        return sum(bool(test(r)) for (_, c, s), r in v.items() if (c, s) == (claim, sc))

    def holds(r):
        return r.get("holds") == "True"

    def diverged(r):
        return str(r.get("status", "")).startswith("diverged")

    for key in sorted(set(ref_h) & set(run_h)):
        claim, sc = key
        moved = {
            "holds": count(run_v, claim, sc, holds) - count(ref_v, claim, sc, holds),
            "diverged": count(run_v, claim, sc, diverged) - count(ref_v, claim, sc, diverged),
        }
        for col, d_rows in moved.items():
            if col not in ref_h[key]:
                continue
            d_table = int(float(run_h[key][col])) - int(float(ref_h[key][col]))
            if d_table != d_rows:
                out.append(
                    f"multiverse/hold_fractions.csv: {claim}/{sc} {col} moved by {d_table}, the edge points by {d_rows}"
                )
    return out


def _short(value, n: int = 160):
    """A recorded or new value as the difference table shows it (None: not a value)."""
    if value is None:
        return None
    text = value if isinstance(value, str) else json.dumps(value)
    return text if len(text) <= n else text[: n - 3] + "..."


def _row(file: str, row: str, field: str, recorded, now, d) -> dict:
    """One row of ``difference_table``: where (file, row, field), the recorded and the new value
    (shortened), the largest relative difference of their numbers (None when they differ in
    their text or in their count of numbers, ``"inf"`` against a non-finite value).  ``compare``
    adds ``text``, the difference as ``differences`` gives it, and ``derived``."""
    return {
        "file": file,
        "row": row,
        "field": field,
        "recorded": _short(recorded),
        "now": _short(now),
        "rel": None if d is None else _json_num(d),
    }


def _figure_differences(a: dict, b: dict, rtol: float) -> list[str]:
    """Differences between two figure data documents (``afhsm.render.figdata``) beyond ``rtol``.

    A statistic differs when ``|x - y| > rtol * max(|x|, |y|, scale)``, ``scale`` being
    the array's largest magnitude (a mean near 0 of a signed signal is judged on the
    signal's scale, not on its own).  Texts must be equal.
    """
    if a.get("sha256") == b.get("sha256"):
        return []
    out = []
    ta, tb = a.get("texts"), b.get("texts")
    if ta != tb:  # labels and annotations: their numbers judged as numbers, the rest as text
        d = cell_rel(ta, tb)
        if d is None or d > rtol:
            out.append("texts differ")
    aa, bb = a.get("arrays", {}), b.get("arrays", {})
    for key in sorted(set(aa) | set(bb)):
        if key not in aa or key not in bb:
            out.append(f"{key}: only in {'this run' if key in bb else 'the reference'}")
            continue
        x, y = aa[key], bb[key]
        if x[0] != y[0]:
            out.append(f"{key}: {x[0]} -> {y[0]} values")
            continue
        mags = [abs(v) for v in (x[1], x[2], y[1], y[2]) if v is not None]
        scale = max(mags) if mags else 0.0
        for name, u, v in zip(("min", "max", "mean", "rms"), x[1:], y[1:], strict=True):
            if (u is None) != (v is None):
                out.append(f"{key} {name}: {u} -> {v}")
            elif u is not None and abs(u - v) > rtol * max(abs(u), abs(v), scale):
                out.append(f"{key} {name}: {u!r} -> {v!r}")
    return out


def compare(results: Path, figdir: Path, reference: Path, rtol: float = RTOL) -> dict:
    """The reference check document (see the module docstring).

    Parameters
    ----------
    results : path
        This run's ``results/`` folder (its ``config.yaml``, tables and JSON).
    figdir : path
        This run's figures (PNG and their figure data).
    reference : path
        The reference folder (``reference/``, with ``manifest.json``).
    rtol : float
        Relative tolerance of the NUMERIC class (:data:`RTOL`).

    Returns
    -------
    dict
        ``class`` (``EXACT``, ``NUMERIC``, ``EDGE``, ...) and ``exact``, ``comparable``
        (same config hash as the reference), ``metrics``, ``figures`` (per figure:
        ``equal``, ``png_differs``, ``data_differs`` or ``differs``), ``differences``,
        ``derived_differences``, ``edge`` and ``difference_table``; written as
        ``results/reference_check.json`` by the CLI.

    See Also
    --------
    refresh : writes the reference from a run.

    Examples: see tests/test_reference_classes.py (needs a whole run's outputs).
    """
    results, figdir, reference = Path(results), Path(figdir), Path(reference)
    manifest = json.loads((reference / "manifest.json").read_text())
    cfg = load_config(results / "config.yaml")
    comparable = config_hash(cfg) == manifest["config_hash"]
    out = {
        "reference": reference.as_posix(),
        "rtol": rtol,
        "edge_distance": EDGE_DISTANCE,
        "comparable": comparable,
        "reference_config_hash": manifest["config_hash"],
        "reference_numba_target": (manifest.get("numba_target") or {}).get("compiled_for"),
        "metrics": {},
        "figures": {},
        "differences": [],
        "derived_differences": [],
        "edge": [],
    }
    exact = True
    table = {}  # text of a difference -> its row of difference_table (when it is a cell's)
    hard = []  # differences no edge can explain
    derived = []  # differences of tables derived from the multiverse runs
    rows = {}
    for rel, keys in TABLES.items():
        ref_p, run_p = reference / rel, results / rel
        if not ref_p.is_file():
            continue
        sink = derived if rel in _DERIVED else hard
        if not run_p.is_file():
            hard.append(f"{rel}: missing in this run")
            exact = False
            continue
        if ref_p.read_bytes() != run_p.read_bytes():
            exact = False
        try:
            (ref_cols, ref), (run_cols, run) = _rows(ref_p, keys), _rows(run_p, keys)
        except InputFileError as exc:  # a row twice: which of the two to compare is unknown
            hard.append(f"{rel}: {exc}")
            exact = False
            continue
        rows[rel] = (ref, run)
        for col in sorted(set(ref_cols) ^ set(run_cols)):
            hard.append(f"{rel}: column {col!r} only in {'this run' if col in run_cols else 'the reference'}")
        diffs = {}
        for key in sorted(set(ref) | set(run)):
            name = "/".join(key)
            if key not in ref or key not in run:
                hard.append(f"{rel}: row {name} only in {'this run' if key in run else 'the reference'}")
                continue
            if rel in ("multiverse/runs.csv", "multiverse/verdicts.csv"):
                continue  # judged row by row below (edge runs and points)
            for col, val in ref[key].items():
                if col in keys or col not in run_cols:
                    continue
                new = run[key].get(col)
                number = _rel(val, new) is not None
                d = cell_rel(val, new)
                if d is None:  # a text, key or count of numbers differs
                    text = f"{rel}: {name} {col}: {val!r} -> {new!r}"
                    sink.append(text)
                    table[text] = _row(rel, name, col, val, new, None)
                    continue
                if number or _has_number(val):  # a number, or a text holding numbers
                    diffs[f"{name}/{col}"] = _json_num(d)
                if d > rtol:
                    text = (
                        f"{rel}: {name} {col}: {val} -> {new} (rel {d:.3g})"
                        if number
                        else f"{rel}: {name} {col}: {val!r} -> {new!r} (largest rel {d:.3g})"
                    )
                    sink.append(text)
                    table[text] = _row(rel, name, col, val, new, d)
        out["metrics"][rel] = diffs
    # multiverse runs and per-point verdicts: what differs must sit on an edge
    if "multiverse/runs.csv" in rows:
        ref_r, run_r = rows["multiverse/runs.csv"]
        e_runs, other = _edge_runs(ref_r, run_r, _bounds(cfg))
        out["edge"] += e_runs
        hard += other
        if "multiverse/verdicts.csv" in rows:
            ref_v, run_v = rows["multiverse/verdicts.csv"]
            e_pts, other = _edge_points(ref_v, run_v, e_runs)
            out["edge"] += e_pts
            hard += other
            hp = "multiverse/hold_fractions.csv"
            if (reference / hp).is_file() and (results / hp).is_file():
                hard += _holds_explained(reference / hp, results / hp, ref_v, run_v)
    for rel in JSONS:
        ref_p, run_p = reference / rel, results / rel
        if not ref_p.is_file():
            continue
        if not run_p.is_file():
            hard.append(f"{rel}: missing in this run")
            exact = False
            continue
        a, b = json.loads(ref_p.read_text()), json.loads(run_p.read_text())
        if rel == "paper_check.json":
            sa, sb = _statuses(a), _statuses(b)
            changed = sorted(k for k in set(sa) | set(sb) if sa.get(k) != sb.get(k))
            if changed:
                hard.append(f"{rel}: status changed for {', '.join(changed)}")
            if a.get("verdicts") != b.get("verdicts"):
                exact = False
        elif a != b:
            exact = False
            # every top-level field judged as numbers (nested lists and mappings included)
            far = {k: cell_rel(a.get(k), b.get(k)) for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)}
            big = [k for k, d in far.items() if d is None or d > rtol]
            if big:
                text = f"{rel}: {', '.join(f'{k} {a.get(k)!r} -> {b.get(k)!r}' for k in big)[:400]}"
                derived.append(text)
                if len(big) == 1:
                    table[text] = _row(rel, "", big[0], a.get(big[0]), b.get(big[0]), far[big[0]])
    # figures: by the data they draw; PNG bytes only as information
    ref_png, ref_data = manifest.get("figures", {}), manifest.get("figure_data", {})
    names = set(ref_png) | set(ref_data)  # what the reference records, and the rule declares
    run_png, run_data = _figures(figdir, names), _figure_data(figdir, names)
    for name in sorted(set(ref_png) | set(ref_data)):
        if name not in run_png:
            out["figures"][name] = "missing"
            hard.append(f"figures/{name}: missing in this run")
            exact = False
            continue
        same_png = run_png.get(name) == ref_png.get(name)
        exact = exact and same_png
        if name in ref_data:
            ref_d = json.loads((reference / "figures" / ref_data[name]).read_text())
            d = _figure_differences(ref_d, run_data.get(name, {}), rtol)
            if d:
                hard.append(f"figures/{name}: {'; '.join(d[:3])}{' ...' if len(d) > 3 else ''}")
                out["figures"][name] = "data_differs"
                continue
        elif not same_png:  # no data summary recorded: the bytes are all there is to compare
            hard.append(f"figures/{name}: PNG differs (the reference records no data summary)")
            out["figures"][name] = "differs"
            continue
        out["figures"][name] = "equal" if same_png else "png_differs"
    if not comparable:
        cls = "NOT COMPARABLE"
    elif exact and not hard and not derived:
        cls = "EXACT"
    elif not hard and not derived and not out["edge"]:
        cls = "NUMERIC"
    elif not hard and out["edge"]:
        cls = "EDGE"
    else:
        cls = "DIFFERENT"
    out["differences"] = hard
    out["derived_differences"] = derived
    out["difference_table"] = [
        dict(
            table.get(text) or _row(text.split(": ", 1)[0], "", "", None, None, None),
            text=text,
            derived=text in derived,
        )
        for text in hard + derived
    ]
    out["class"] = cls
    out["exact"] = cls == "EXACT"
    out["match"] = cls in ("EXACT", "NUMERIC")
    return out


def refresh(results: Path, figdir: Path, reference: Path) -> dict:
    """Copy this run's tables and figure data into ``reference/`` and write its manifest."""
    results, figdir, reference = Path(results), Path(figdir), Path(reference)
    for rel in list(TABLES) + list(JSONS) + list(KEPT):
        src = results / rel
        if src.is_file():
            (reference / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, reference / rel)
    (reference / "figures").mkdir(parents=True, exist_ok=True)
    data = {}
    for p in sorted(figdir.glob("*.data.json")):
        shutil.copyfile(p, reference / "figures" / p.name)
        data[p.name.replace(".data.json", ".png")] = p.name
    prov = json.loads((results / "provenance.json").read_text()) if (results / "provenance.json").is_file() else {}
    manifest = {
        "config_hash": config_hash(load_config(results / "config.yaml")),
        "figures": _figures(figdir),
        "figure_data": data,
        "python": prov.get("python"),
        "cpu": prov.get("cpu"),
        "numba_target": prov.get("numba_target"),
        "packages": prov.get("packages"),
    }
    atomic_write_json(reference / "manifest.json", manifest)
    return manifest


#: files of a variant's run kept under reference/variants/<name>/ (README's variant tables)
VARIANT_FILES = {
    "multiverse_rules": (
        "multiverse/hold_fractions_by_rule.csv",
        "multiverse/flip_points_by_rule.csv",
        "multiverse/joint.json",
    ),
    "fronts_robust": ("fronts/runs.csv", "fronts/dominance.csv", "fronts/all_hold_pairs.csv"),
}


def _merged(base: dict, over: dict) -> dict:
    """``over`` merged into ``base`` key by key (nested mappings merged, other values replaced):
    how Snakemake merges a ``--configfile`` over the Snakefile's configuration."""
    out = dict(base)
    for k, v in over.items():
        out[k] = _merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def variant_config_hash(name: str | None, repo: Path | None = None) -> str:
    """The config hash a run of variant ``name`` (None: the default run) would record today:
    ``config/config.yaml`` with the variant merged over it, validated with its defaults, as the
    pipeline's ``results/config.yaml`` holds it.  Compared with a committed run's manifest, it
    says whether that run was made under today's configuration."""
    from ..config import read_yaml, validate_config

    repo = Path(repo) if repo is not None else Path(__file__).resolve().parents[3]
    cfg = read_yaml(repo / "config" / "config.yaml")
    if name is not None:
        cfg = _merged(cfg, read_yaml(repo / "config" / "variants" / f"{name}.yaml"))
    return config_hash(validate_config(cfg))


def refresh_variant(name: str, results: Path, reference: Path) -> dict:
    """Copy a variant run's result files into ``reference/variants/<name>/`` with a manifest.

    The manifest records the variant file's sha256 and the hash of the run's resolved
    config, so that a table README quotes from it names the run that made it.
    """
    if name not in VARIANT_FILES:
        raise ValueError(f"unknown variant {name!r}; expected one of {sorted(VARIANT_FILES)}")
    results = Path(results)
    variant = Path(__file__).resolve().parents[3] / "config" / "variants" / f"{name}.yaml"
    missing = [rel for rel in VARIANT_FILES[name] if not (results / rel).is_file()]
    if missing:
        raise FileNotFoundError(f"variant {name!r}: {results} has no {missing} (run the variant first)")
    out = Path(reference) / "variants" / name
    for rel in VARIANT_FILES[name]:
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(results / rel, out / rel)
    manifest = {
        "variant": f"config/variants/{name}.yaml",
        "variant_sha256": _sha(variant) if variant.is_file() else None,
        "config_hash": config_hash(load_config(results / "config.yaml")),
        "files": {rel: _sha(out / rel) for rel in VARIANT_FILES[name]},
    }
    atomic_write_json(out / "manifest.json", manifest)
    return manifest


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm reference compare|refresh|refresh-variant``: a subparser per verb."""
    ap = argparse.ArgumentParser(
        prog="afhsm reference",
        description=(
            "compare: reads this run's results and figures and reference/; writes "
            "results/reference_check.json.  refresh: copies this run's tables and figure hashes "
            "into reference/ (run it after a default `snakemake --cores 2` under the lock)."
        ),
    )
    sub = ap.add_subparsers(dest="action", required=True, metavar="verb")
    compare_p = sub.add_parser("compare", help="this run against reference/ -> reference_check.json")
    refresh_p = sub.add_parser("refresh", help="this run's tables and figure hashes -> reference/")
    variant_p = sub.add_parser("refresh-variant", help="a variant's tables -> reference/variants/<variant>")
    variant_p.add_argument("--variant", required=True, help=f"one of {sorted(VARIANT_FILES)}")
    for p in (compare_p, refresh_p, variant_p):
        p.add_argument("--results", default="results")
        p.add_argument("--reference", default="reference")
    for p in (compare_p, refresh_p):
        p.add_argument("--figures", default="figures")
    output(compare_p, "--out", default="results/reference_check.json", help="output JSON")
    return ap


@command("afhsm reference", verbs=True)
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    if args.action == "compare":  # before the comparison, not after it
        check_output(args.out)
    if args.action == "refresh-variant":
        m = refresh_variant(str(args.variant), Path(args.results), Path(args.reference))
        print(f"refreshed {args.reference}/variants/{args.variant}: config {m['config_hash']}")
        return 0
    if args.action == "refresh":
        m = refresh(Path(args.results), Path(args.figures), Path(args.reference))
        print(f"refreshed {args.reference}: config {m['config_hash']}, {len(m['figures'])} figures")
        return 0
    doc = compare(Path(args.results), Path(args.figures), Path(args.reference))
    atomic_write_json(args.out, doc)
    print(
        f"reference check: {doc['class']}; {len(doc['differences'])} difference(s) beyond rtol={doc['rtol']:g}, "
        f"{len(doc['edge'])} edge run(s) / point(s)"
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
