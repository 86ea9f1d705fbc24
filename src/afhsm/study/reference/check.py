"""The reference check: this run against reference/, its class (EXACT, NUMERIC, EDGE, DIFFERENT)."""

from __future__ import annotations

import json
from pathlib import Path

from ...config import config_hash, load_config
from ...plumbing.tables_io import InputFileError
from .cells import RTOL, _has_number, _json_num, _rel, cell_rel
from .edges import EDGE_DISTANCE, _bounds, _edge_points, _edge_runs, _holds_explained
from .files import _DERIVED, JSONS, TABLES, _figure_data, _figures, _rows


def _statuses(doc: dict) -> dict:
    return {f"{v['claim']}/{v['scenario']}": v["status"] for v in doc.get("verdicts", [])}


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
    table = {}  # text of a difference -> its row of difference_table (when it is a cell's)
    hard = []  # differences no edge can explain
    derived = []  # differences of tables derived from the multiverse runs
    rows = {}
    exact = _compare_tables(results, reference, rtol, out, table, hard, derived, rows)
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
    exact = _compare_jsons(results, reference, rtol, table, hard, derived) and exact
    exact = _compare_figures(figdir, reference, manifest, rtol, out, hard) and exact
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


def _compare_tables(results: Path, reference: Path, rtol: float, out, table, hard, derived, rows) -> bool:
    """The tables of :data:`TABLES`, cell by cell (the multiverse's runs and verdicts only read into
    ``rows``: compare judges them by their edges); the differences appended to ``hard`` and
    ``derived``, their rows to ``table``, the numbers' largest differences to ``out["metrics"]``.
    Whether every table is byte-identical."""
    exact = True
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
    return exact


def _compare_jsons(results: Path, reference: Path, rtol: float, table, hard, derived) -> bool:
    """The JSON files of :data:`JSONS` (paper_check.json by its statuses, the others as numbers);
    the differences appended to ``hard`` and ``derived``.  Whether every one is the same."""
    exact = True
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
    return exact


def _compare_figures(figdir: Path, reference: Path, manifest: dict, rtol: float, out, hard) -> bool:
    """The figures the reference records, by the data they draw (PNG bytes only as information):
    ``out["figures"]`` per figure, the differences appended to ``hard``.  Whether every PNG is
    byte-identical (False at the first figure missing or whose data differs)."""
    exact = True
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
    return exact
