"""Did this rerun reproduce reference/: the first screen's line and the section of the
differences (results/reference_check.json)."""

from __future__ import annotations

import json
from pathlib import Path

#: rows of the reference differences shown (the rest: results/reference_check.json)
REFERENCE_ROWS = 400
#: more rows than this and the list is collapsed (<details>)
REFERENCE_OPEN_ROWS = 5


def _reference_differences(doc: dict) -> dict:
    """The difference list of a reference check, as the section "Differences from reference/"
    shows it: one row per difference (file, row and field, recorded, now, relative difference),
    the count per file, and whether the list is long enough to be collapsed.  A check written
    before ``difference_table`` existed: each difference's text split at its file."""
    rows = doc.get("difference_table")
    if rows is None:
        texts = doc.get("differences", []) + doc.get("derived_differences", [])
        rows = [{"file": t.split(": ", 1)[0], "row": "", "field": "", "text": t} for t in texts]
    out = []
    for r in rows:
        where = " / ".join(x for x in (r.get("row"), r.get("field")) if x)
        text = str(r.get("text") or "")
        if not where:  # no cell: what differs, as the check says it
            where = text.split(": ", 1)[1] if text.startswith(f"{r.get('file')}: ") else text
        rel = r.get("rel")
        out.append(
            {
                "file": r.get("file") or "",
                "where": where,
                "recorded": r.get("recorded"),
                "now": r.get("now"),
                "rel": "–" if rel is None and r.get("recorded") is None else _rel_text(rel),
                "derived": bool(r.get("derived")),
            }
        )
    files: dict = {}
    for r in out:
        files[r["file"]] = files.get(r["file"], 0) + 1
    return {
        "rows": out[:REFERENCE_ROWS],
        "n_rows": len(out),
        "by_file": sorted(files.items(), key=lambda kv: (-kv[1], kv[0])),
        "collapsed": len(out) > REFERENCE_OPEN_ROWS,
    }


def _rel_text(rel) -> str:
    """A relative difference as the difference list prints it (None: the texts differ)."""
    if rel is None:
        return "text differs"
    if rel == "inf":
        return "inf (non-finite)"
    return format(float(rel), ".3g")


def reference_section(results: Path) -> dict:
    """Did this rerun reproduce reference/ (results/reference_check.json)?  ``kind``: ``missing``,
    ``not_comparable`` or the check's class; the banner of the first screen, and the multiverse
    runs and points a check of class EDGE found on an edge."""
    path = results / "reference_check.json"
    if not path.is_file():
        return {"kind": "missing"}
    doc = json.loads(path.read_text())
    if not doc.get("comparable"):
        return {"kind": "not_comparable"}
    diffs = doc.get("differences", []) + doc.get("derived_differences", [])
    return {
        "kind": doc["class"],
        "n_figures": len(doc.get("figures", {})),
        "target": doc.get("reference_numba_target") or "?",
        "rtol": doc.get("rtol"),
        "n_png": sum(v == "png_differs" for v in doc.get("figures", {}).values()),
        "differences": diffs[:8],
        "n_differences": len(diffs),
        **_reference_differences(doc),
        "edge": [
            {
                "kind": e["kind"],
                "name": e.get("run") or e.get("point"),
                "status": e["status"],
                "distance": format(e["distance"], ".3g") if "distance" in e else None,
            }
            for e in doc.get("edge", [])
        ],
    }
