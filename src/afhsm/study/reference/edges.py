"""The EDGE class: multiverse runs on the divergence edge and design points on a verdict threshold."""

from __future__ import annotations

import math
from pathlib import Path

from ...plumbing.tables_io import InputFileError
from .cells import RTOL, _num, _rel, cell_rel
from .files import TABLES, _rows

#: largest distance 1 - peak / bound of a non-diverged twin for a run on the divergence edge
EDGE_DISTANCE = 0.99


def _bounds(cfg: dict) -> tuple[float, float]:
    sim = cfg["simulation"]
    return float(sim["position_error_bound"]), math.radians(float(sim["heading_error_bound_deg"]))


#: run statuses of a run stopped by divergence (``afhsm.study.multiverse.runs.run_point``)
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
