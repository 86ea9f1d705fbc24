"""Bit-for-bit comparison of the numeric outputs of two pipeline runs (or two bit probes).

``compare_trees(a, b)`` walks two ``results/`` folders and returns every difference in
the files that carry numbers: CSV/TSV and JSON byte for byte, ``.npz``/``.npy`` array by
array (dtype, shape and every byte).  For each differing file it names the first differing
value (CSV: row, column and both cells; JSON: the key path and both values; arrays: the
name, flat index and both values, with their ulp distance).

Excluded, because they do not carry the computation's numbers, or carry by design a value
that changes from run to run: provenance records (``provenance``/``*.prov.json``: host,
time, environment, paths), Snakemake's bookkeeping (``.snakemake/``), logs and benchmarks
(``*.log``, ``benchmarks/``: wall times), rendered documents (``*.html``, ``*.png``,
``*.pdf``, ``*.svg``: they embed creation dates and font subsets; their numbers come from
the figure data and tables, which are compared), and the gate's marker
(``*.passed``, empty).  A JSON key named ``created``/``timestamp``/``wall_s``/``elapsed_s``
/``hostname`` etc. (:data:`VOLATILE_KEYS`) is dropped before the JSON is compared; such a
file that then matches is reported as matching.

``compare_probes(a, b)`` compares two ``.npz`` files of ``.ci/bits_probe.py``.

CLI (for ``.ci/determinism.sh`` and ``.ci/aarch64.sh``)::

    python .ci/compare_outputs.py RESULTS_A RESULTS_B [RESULTS_C ...]
    python .ci/compare_outputs.py --probes A.npz B.npz [C.npz ...]

The first argument is the baseline; exit status 1 on any difference, 0 when every
compared byte matches.
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: file kinds that carry numbers and are compared
NUMERIC_SUFFIXES = (".csv", ".tsv", ".json", ".npz", ".npy", ".yaml", ".txt")
#: path parts / suffixes never compared (see the module docstring for why)
EXCLUDED_PARTS = ("provenance", ".snakemake", "benchmarks", "logs", "log")
EXCLUDED_SUFFIXES = (".html", ".png", ".pdf", ".svg", ".log", ".passed", ".prov.json")
#: JSON keys that hold wall times, dates, hosts or paths, dropped before comparing
VOLATILE_KEYS = frozenset(
    {
        "created", "timestamp", "time", "date", "started", "finished", "wall_s", "elapsed_s",
        "seconds", "hostname", "host", "user", "cwd", "path", "paths", "provenance", "python_executable",
    }
)  # fmt: skip


@dataclass
class Difference:
    """One differing file: its relative path and a one-line account of the first difference."""

    path: str
    what: str

    def __str__(self) -> str:
        return f"{self.path}: {self.what}"


def _ulps(x: float, y: float) -> str:
    if not (math.isfinite(x) and math.isfinite(y)) or x == y:
        return ""
    return f" ({abs(x - y) / math.ulp(max(abs(x), abs(y))):.0f} ulp)"


def _first_array_difference(name: str, a: np.ndarray, b: np.ndarray) -> str | None:
    if a.dtype != b.dtype or a.shape != b.shape:
        return f"{name}: dtype/shape {a.dtype}{a.shape} vs {b.dtype}{b.shape}"
    if a.tobytes() == b.tobytes():
        return None
    fa, fb = a.reshape(-1), b.reshape(-1)
    if a.dtype.kind in "fc":
        diff = ~((fa == fb) | (np.isnan(fa) & np.isnan(fb))) | (np.signbit(fa) != np.signbit(fb))
    else:
        diff = fa != fb
    idx = np.flatnonzero(diff)
    if idx.size == 0:  # only NaN payloads differ
        return f"{name}: NaN payloads differ"
    i = int(idx[0])
    x, y = fa[i].item(), fb[i].item()  # Python scalars print as 0.1, not np.float64(0.1)
    extra = _ulps(float(x), float(y)) if a.dtype.kind == "f" else ""
    return f"{name}[{i}] {x!r} vs {y!r}{extra}; {idx.size} of {fa.size} values differ"


def _npz(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _compare_arrays(da: dict, db: dict, skip=("_info",)) -> list[str]:
    out = []
    for k in sorted(set(da) | set(db)):
        if k in skip:
            continue
        if k not in da or k not in db:
            out.append(f"{k}: only in {'second' if k not in da else 'first'}")
            continue
        d = _first_array_difference(k, np.asarray(da[k]), np.asarray(db[k]))
        if d:
            out.append(d)
    return out


def _strip(obj):
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k not in VOLATILE_KEYS}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    return obj


def _first_json_difference(a, b, where="$"):
    if type(a) is not type(b):
        return f"{where}: {a!r:.80} vs {b!r:.80}"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b), key=str):
            if k not in a or k not in b:
                return f"{where}.{k}: only in {'second' if k not in a else 'first'}"
            d = _first_json_difference(a[k], b[k], f"{where}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{where}: length {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            d = _first_json_difference(x, y, f"{where}[{i}]")
            if d:
                return d
        return None
    if a != b or (isinstance(a, float) and math.copysign(1, a) != math.copysign(1, b)):
        extra = _ulps(a, b) if isinstance(a, float) else ""
        return f"{where}: {a!r:.80} vs {b!r:.80}{extra}"
    return None


def _first_text_difference(ta: str, tb: str, sep: str | None) -> str:
    if sep is not None:
        ra = list(csv.reader(io.StringIO(ta), delimiter=sep))
        rb = list(csv.reader(io.StringIO(tb), delimiter=sep))
        header = ra[0] if ra else []
        n = 0
        first = None
        for i, (x, y) in enumerate(zip(ra, rb, strict=False)):
            for j, (u, v) in enumerate(zip(x, y, strict=False)):
                if u != v:
                    n += 1
                    if first is None:
                        col = header[j] if j < len(header) else j
                        first = f"row {i} column {col!r}: {u!r:.80} vs {v!r:.80}"
        if len(ra) != len(rb):
            return f"{len(ra)} vs {len(rb)} rows" + (f"; first: {first}" if first else "")
        if first:
            return f"{n} cells differ; first: {first}"
    la, lb = ta.splitlines(), tb.splitlines()
    for i, (x, y) in enumerate(zip(la, lb, strict=False)):
        if x != y:
            return f"line {i + 1}: {x!r:.100} vs {y!r:.100}"
    return f"{len(la)} vs {len(lb)} lines"


def _compared(root: Path) -> dict[str, Path]:
    files = {}
    for p in root.rglob("*"):
        rel = p.relative_to(root)
        if not p.is_file() or any(part in EXCLUDED_PARTS for part in rel.parts):
            continue
        name = p.name
        if "provenance" in name or name.endswith(EXCLUDED_SUFFIXES) or not name.endswith(NUMERIC_SUFFIXES):
            continue
        files[rel.as_posix()] = p
    return files


def compare_files(pa: Path, pb: Path) -> str | None:
    """The first difference between two numeric output files, or None when they match."""
    name = pa.name
    if name.endswith(".npz"):
        d = _compare_arrays(_npz(pa), _npz(pb), skip=())
        return f"{len(d)} arrays differ; first: {d[0]}" if d else None
    if name.endswith(".npy"):
        return _first_array_difference("array", np.load(pa), np.load(pb))
    ba, bb = pa.read_bytes(), pb.read_bytes()
    if ba == bb:
        return None
    if name.endswith(".json"):
        try:
            ja, jb = _strip(json.loads(ba)), _strip(json.loads(bb))
        except ValueError:
            return _first_text_difference(ba.decode(errors="replace"), bb.decode(errors="replace"), None)
        return _first_json_difference(ja, jb)  # None: only volatile keys differ
    sep = "," if name.endswith(".csv") else "\t" if name.endswith(".tsv") else None
    return _first_text_difference(ba.decode(errors="replace"), bb.decode(errors="replace"), sep)


def compare_trees(a, b) -> tuple[int, list[Difference]]:
    """Compare every numeric output under two result folders.

    Parameters
    ----------
    a, b : path-like
        The two ``results/`` folders (the first is the baseline).

    Returns
    -------
    n_compared : int
        How many files were compared (present in both or in either).
    differences : list of Difference
        One per differing, missing or extra file, sorted by path.
    """
    fa, fb = _compared(Path(a)), _compared(Path(b))
    if not fa:
        raise FileNotFoundError(f"no numeric output under {a!s}")
    diffs = []
    for rel in sorted(set(fa) | set(fb)):
        if rel not in fb or rel not in fa:
            diffs.append(Difference(rel, f"only in {a if rel in fa else b}"))
            continue
        d = compare_files(fa[rel], fb[rel])
        if d:
            diffs.append(Difference(rel, d))
    return len(set(fa) | set(fb)), diffs


def compare_probes(a, b) -> tuple[int, list[str]]:
    """Compare two ``.ci/bits_probe.py`` files array by array: (n compared, differences)."""
    da, db = _npz(Path(a)), _npz(Path(b))
    return len(set(da) | set(db)) - 1, _compare_arrays(da, db)


def _summary(diffs: list[str]) -> str:
    groups: dict[str, int] = {}
    for d in diffs:
        key = d.split(":")[0].split("[")[0]
        parts = key.split("/")
        kind = parts[2] if parts[0] != "mv" and len(parts) > 2 else parts[0]
        groups[kind] = groups.get(kind, 0) + 1
    return ", ".join(f"{v} {k}" for k, v in sorted(groups.items()))


def main(argv: list[str]) -> int:
    probes = argv[:1] == ["--probes"]
    paths = argv[1:] if probes else argv
    if len(paths) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    base, failed = paths[0], False
    for other in paths[1:]:
        if probes:
            n, diffs = compare_probes(base, other)
            lines = diffs
        else:
            n, found = compare_trees(base, other)
            lines = [str(d) for d in found]
        if lines:
            failed = True
            extra = f" ({_summary(lines)})" if probes else ""
            print(f"[compare] DIFFERENT: {other} vs {base}: {len(lines)} of {n} differ{extra}")
            for line in lines[:60]:
                print(f"  {line}")
            if len(lines) > 60:
                print(f"  ... and {len(lines) - 60} more")
        else:
            print(f"[compare] identical: {other} vs {base}: all {n} compared byte for byte")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
