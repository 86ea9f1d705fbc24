"""Reference results: did this rerun reproduce the replication?

    afhsm reference compare --results results --figures figures --reference reference \
        --out results/reference_check.json
    afhsm reference refresh --results results --figures figures --reference reference

``reference/`` holds the outputs of a default run under the lock
(``requirements/lock.txt``): the summary table, the verdicts, the equal-gain table,
the multiverse summary tables, the SHA-256 of every figure PNG and the config hash
and package versions of that run (``reference/manifest.json``).

``compare`` writes ``results/reference_check.json``:

* ``comparable``: the run used the reference's configuration (same config hash);
  a run of another configuration (a test, a variant) is reported, not judged;
* ``exact``: every table value equal and every figure byte-identical;
* ``match``: every number within the relative tolerance ``RTOL`` (1e-6: far
  above the round-off a change of CPU or BLAS kernel gives, far below any
  difference a verdict could hinge on) and every verdict status identical;
* ``metrics``: per table, row and column, the relative difference; ``figures``:
  per PNG, equal or not; ``differences``: the rows that exceed the tolerance.

Under the lock on this machine kind the rerun is expected to be exact; on other
CPUs (numba compiles for the host) ``match`` is the criterion.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import shutil
import sys
from pathlib import Path

from .._io import atomic_write_json

__all__ = ["RTOL", "TABLES", "compare", "refresh", "main"]

#: relative tolerance of ``match`` (see the module docstring)
RTOL = 1e-6
#: tables compared (path under results/, key columns of a row)
TABLES = {
    "tables/summary.csv": ("scenario", "controller"),
    "tables/equal_gain.csv": ("scenario", "controller", "gamma_from"),
    "multiverse/hold_fractions.csv": ("claim", "scenario"),
    "multiverse/flip_points.csv": ("claim", "scenario", "choice"),
    "multiverse/sensitivity.csv": ("claim", "scenario", "choice"),
}
JSONS = ("paper_check.json", "multiverse/joint.json")


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _config_hash(results: Path) -> str:
    from ..config import config_hash, load_config

    return config_hash(load_config(results / "config.yaml"))


def _figures(figdir: Path) -> dict:
    return {p.name: _sha(p) for p in sorted(figdir.glob("*.png"))}


def _rows(path: Path, keys: tuple) -> dict:
    with path.open(newline="") as fh:
        return {tuple(r.get(k, "") for k in keys): r for r in csv.DictReader(fh)}


def _rel(a: str, b: str) -> float | None:
    """Relative difference of two cells; None when either is not a number."""
    try:
        x, y = float(a), float(b)
    except (TypeError, ValueError):
        return None
    if x == y or (math.isnan(x) and math.isnan(y)):
        return 0.0
    return abs(x - y) / max(abs(x), abs(y))


def _statuses(doc: dict) -> dict:
    return {f"{v['claim']}/{v['scenario']}": v["status"] for v in doc.get("verdicts", [])}


def compare(results: Path, figdir: Path, reference: Path, rtol: float = RTOL) -> dict:
    """The reference check document (see the module docstring)."""
    results, figdir, reference = Path(results), Path(figdir), Path(reference)
    manifest = json.loads((reference / "manifest.json").read_text())
    comparable = _config_hash(results) == manifest["config_hash"]
    out = {
        "reference": reference.as_posix(),
        "rtol": rtol,
        "comparable": comparable,
        "reference_config_hash": manifest["config_hash"],
        "metrics": {},
        "figures": {},
        "differences": [],
    }
    exact = match = True
    for rel, keys in TABLES.items():
        ref_p, run_p = reference / rel, results / rel
        if not ref_p.is_file():
            continue
        if not run_p.is_file():
            out["differences"].append(f"{rel}: missing in this run")
            exact = match = False
            continue
        ref, run = _rows(ref_p, keys), _rows(run_p, keys)
        diffs = {}
        for key in sorted(set(ref) | set(run)):
            name = "/".join(key)
            if key not in ref or key not in run:
                out["differences"].append(f"{rel}: row {name} only in {'this run' if key in run else 'the reference'}")
                exact = match = False
                continue
            for col, val in ref[key].items():
                if col in keys:
                    continue
                new = run[key].get(col)
                if new != val:
                    exact = False
                d = _rel(val, new)
                if d is None:
                    if new != val:
                        match = False
                        out["differences"].append(f"{rel}: {name} {col}: {val!r} -> {new!r}")
                    continue
                diffs[f"{name}/{col}"] = d
                if d > rtol:
                    match = False
                    out["differences"].append(f"{rel}: {name} {col}: {val} -> {new} (rel {d:.3g})")
        out["metrics"][rel] = diffs
    for rel in JSONS:
        ref_p, run_p = reference / rel, results / rel
        if ref_p.is_file() and run_p.is_file():
            a, b = json.loads(ref_p.read_text()), json.loads(run_p.read_text())
            if rel == "paper_check.json":
                sa, sb = _statuses(a), _statuses(b)
                changed = sorted(k for k in set(sa) | set(sb) if sa.get(k) != sb.get(k))
                if changed:
                    match = False
                    out["differences"].append(f"{rel}: status changed for {', '.join(changed)}")
                if a.get("verdicts") != b.get("verdicts"):
                    exact = False
            elif a != b:
                exact = False
    ref_figs = manifest.get("figures", {})
    run_figs = _figures(figdir)
    for name, sha in ref_figs.items():
        same = run_figs.get(name) == sha
        out["figures"][name] = "equal" if same else ("missing" if name not in run_figs else "differs")
        exact = exact and same
    out["exact"] = bool(comparable and exact)
    out["match"] = bool(comparable and match)
    return out


def refresh(results: Path, figdir: Path, reference: Path) -> dict:
    """Copy this run's tables into ``reference/`` and write its manifest."""
    results, figdir, reference = Path(results), Path(figdir), Path(reference)
    for rel in list(TABLES) + list(JSONS):
        src = results / rel
        if src.is_file():
            (reference / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, reference / rel)
    prov = json.loads((results / "provenance.json").read_text()) if (results / "provenance.json").is_file() else {}
    manifest = {
        "config_hash": _config_hash(results),
        "figures": _figures(figdir),
        "python": prov.get("python"),
        "numba_target": prov.get("numba_target"),
        "packages": prov.get("packages"),
    }
    atomic_write_json(reference / "manifest.json", manifest)
    return manifest


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm reference",
        description=(
            "compare: reads this run's results and figures and reference/; writes "
            "results/reference_check.json.  refresh: copies this run's tables and figure hashes "
            "into reference/ (run it after a default `snakemake --cores 2` under the lock)."
        ),
    )
    ap.add_argument("action", choices=("compare", "refresh"))
    ap.add_argument("--results", default="results")
    ap.add_argument("--figures", default="figures")
    ap.add_argument("--reference", default="reference")
    ap.add_argument("--out", default="results/reference_check.json")
    args = ap.parse_args(argv)
    try:
        if args.action == "refresh":
            m = refresh(Path(args.results), Path(args.figures), Path(args.reference))
            print(f"refreshed {args.reference}: config {m['config_hash']}, {len(m['figures'])} figures")
            return 0
        doc = compare(Path(args.results), Path(args.figures), Path(args.reference))
    except (FileNotFoundError, KeyError, ValueError) as exc:
        print(f"afhsm reference: error: {exc}", file=sys.stderr)
        return 2
    atomic_write_json(args.out, doc)
    state = (
        "not comparable (another configuration)"
        if not doc["comparable"]
        else "EXACT"
        if doc["exact"]
        else "MATCH within rtol"
        if doc["match"]
        else "DIFFERS"
    )
    print(f"reference check: {state}; {len(doc['differences'])} difference(s) beyond rtol={doc['rtol']:g}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
