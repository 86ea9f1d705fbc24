"""Judging the error-versus-effort fronts: ``dominance.csv`` and ``all_hold_pairs.csv``.

    afhsm fronts analyse --config C --claims K --resolution R --out results/fronts runs_*.csv

Reads the runs of :mod:`afhsm.study.fronts.runs` and judges them with paper_check's tie rule
(:func:`paper_check.verdicts.judge_ratio`, :func:`paper_check.evaluate`); see that module's
docstring for what each file holds.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

from ...config import resolve_config
from ...numerics import detmath
from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_text, check_output
from ...plumbing.tables_io import files_text, read_keyed_rows, refuse_missing
from .runs import (
    DOMINANCE_COLUMNS,
    EFFORT_CLAIMS,
    ERROR_CLAIMS,
    RUN_COLUMNS,
    band_columns,
    csv_text,
    finite_points,
    pareto,
    read_runs,
    staircase,
)

__all__ = ["dominance", "judge_pair", "overlap", "all_hold_pairs", "read_keyed_runs", "PAIR_COLUMNS", "RUN_KEY", "main"]

PAIR_COLUMNS = ("afhsm_setting", "sm_setting", "afhsm_gamma_scale", "afhsm_eta", "sm_gamma_scale", "claims_judged")
#: the key of a row of the fronts' runs
RUN_KEY = ("scenario", "controller", "setting")


def read_keyed_runs(paths, scenarios, arg: str | None = "runs") -> list[dict]:
    """The runs of :func:`afhsm.study.fronts.runs.read_runs`, each (scenario, controller, setting) once,
    and every (controller, setting) of the runs in every one of ``scenarios``.

    A run given twice (in one file or two) or missing raises
    :class:`~afhsm.plumbing.tables_io.InputFileError` naming the key, the files and the lines; so does a
    file that is not UTF-8 or empty, naming ``arg``.
    """
    rows = read_keyed_rows(paths, RUN_KEY, arg=arg, what="fronts runs CSV", need=RUN_COLUMNS)
    tunings = list(dict.fromkeys((r["controller"], r["setting"]) for r in rows))
    refuse_missing(
        {tuple(r[k] for k in RUN_KEY) for r in rows},
        [(s, c, x) for s in scenarios for c, x in tunings],
        RUN_KEY,
        f"{files_text(paths, arg)}: every scenario needs a run of every setting",
        "run",
    )
    return read_runs(paths)  # the numbers as the fronts' reader gives them


def dominance(
    rows: list[dict], doc: dict, resolution: dict | None, scenario: str, min_overlap: float = 0.5
) -> list[dict]:
    """One ``dominance.csv`` row per (error claim, effort claim, error metric, effort metric).

    Parameters
    ----------
    rows : list of dict
        The fronts' runs (:func:`afhsm.study.fronts.runs.run_scenario`, every scenario).
    doc : dict
        The claims document (its error and effort claims are paired).
    resolution : dict or None
        Tie limits as :func:`paper_check.evaluate` reads them; None: no ties.
    scenario : str
        The scenario whose fronts are compared.
    min_overlap : float
        Config ``fronts.min_overlap``: below this share of either controller's effort
        range (decades of effort its sweep reaches) the pair is ``not_comparable``.

    Returns
    -------
    list of dict
        ``claim``, ``scenario``, ``error_metric``, ``effort_metric``, the point counts,
        ``tie_limit``, the common effort range (``effort_lo``, ``effort_hi``), the
        ratio range of AFHSM's front to SM's over it (``ratio_min``, ``ratio_max``),
        ``hypervolume_difference``, ``crossing`` (the fronts cross beyond the tie),
        ``tie_verdict`` (:func:`paper_check.verdicts.judge_ratio` of ``ratio_max``,
        ``not_comparable`` when the fronts share no effort), the overlaps and the
        reach beyond the other front (:func:`overlap`), the same judgement on the
        half-density grid (``verdict_half``, ``ratio_max_half``) and ``verdict``:
        ``not_comparable`` below ``min_overlap``, else ``resolution_limited`` when the
        half density judges otherwise, else ``tie_verdict``.

    See Also
    --------
    all_hold_pairs, overlap, judge_pair, afhsm.study.fronts.runs.pareto

    Examples
    --------
    The fronts of one 12 s L-shaped scenario (then the 10 s hold) over three log-spaced
    scales, judged on the shipped claims without tie limits:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> from afhsm.config import read_yaml
    >>> from afhsm.study.fronts.runs import run_scenario
    >>> from paper_check.check import DEFAULT_CLAIMS
    >>> cfg["fronts"].update(gamma_scales=3, adaptation_rates=[2.0], baselines=[])
    >>> rows = dominance(run_scenario(cfg, "short"), read_yaml(DEFAULT_CLAIMS), None, "short")
    >>> [(r["error_metric"], r["effort_metric"], round(r["ratio_max"], 4), r["verdict"]) for r in rows][:2]
    [('rmse_x', 'tau_rms_x', 1.0941, 'not_reproduced'), ('rmse_x', 'tau_rms_y', 1.0941, 'not_reproduced')]
    """
    claims = {c["id"]: c for c in doc["claims"]}
    safety = float(doc["tie_rule"]["safety_factor"])
    out = []
    mine = [r for r in rows if r["scenario"] == scenario]
    half = [r for r in mine if r.get("half_grid", True)]
    for ec in ERROR_CLAIMS:
        for fc in EFFORT_CLAIMS:
            if ec not in claims or fc not in claims:
                continue
            for em in claims[ec]["metrics"]:
                tie = safety * float((resolution or {}).get((scenario, em), 0.0))
                for fm in claims[fc]["metrics"]:
                    row = {"claim": f"{ec}/{fc}", "scenario": scenario, "error_metric": em, "effort_metric": fm}
                    fronts = []
                    for rs in (mine, half):
                        pa, ps = (finite_points(rs, c, fm, em) for c in ("afhsm", "sm"))
                        reach = (_reach(pa), _reach(ps)) if pa and ps else None
                        fronts.append((pareto(pa), pareto(ps), reach))
                    row |= judge_pair(fronts[0], fronts[1], tie, min_overlap)
                    out.append(row)
    return out


def _compare_fronts(a, s, tie, reach=None) -> dict:
    """Ratios of the staircases on the common effort range and the hypervolume difference.

    ``reach``: the ((lo, hi) AFHSM, (lo, hi) SM) effort ranges of the sweeps; the common range
    ends at the smaller ``hi`` (a staircase stays at its best error up to its sweep's end).
    None: the fronts' own ends.
    """
    base = {"afhsm_points": len(a), "sm_points": len(s), "tie_limit": tie}
    if not a or not s:
        return (
            base
            | dict.fromkeys(("ratio_max", "ratio_min", "effort_lo", "effort_hi", "hypervolume_difference"))
            | {"crossing": False}
        )
    if reach is None:
        lo, hi = max(a[0][0], s[0][0]), min(a[-1][0], s[-1][0])
    else:
        lo, hi = max(a[0][0], s[0][0]), min(reach[0][1], reach[1][1])
    if lo > hi:  # the fronts share no effort: no comparison at equal effort
        return (
            base
            | dict.fromkeys(("ratio_max", "ratio_min", "hypervolume_difference"))
            | {
                "effort_lo": lo,
                "effort_hi": hi,
                "crossing": False,
            }
        )
    knots = sorted({e for e, _ in a + s if lo <= e <= hi} | {lo, hi})
    ratios = [staircase(a, e) / staircase(s, e) for e in knots]
    hv = 0.0
    for e0, e1 in zip(knots[:-1], knots[1:], strict=True):  # both staircases constant on [e0, e1)
        hv += (detmath.log10(e1) - detmath.log10(e0)) * detmath.log10(staircase(s, e0) / staircase(a, e0))
    rmax, rmin = max(ratios), min(ratios)
    return base | {
        "ratio_max": rmax,
        "ratio_min": rmin,
        "effort_lo": lo,
        "effort_hi": hi,
        "hypervolume_difference": hv,
        "crossing": bool(rmin < 1 - tie and rmax > 1 + tie),
    }


def _reach(pts) -> tuple[float, float] | None:
    """(smallest, largest) effort of a sweep's points (None when empty)."""
    return (min(e for e, _ in pts), max(e for e, _ in pts)) if pts else None


def overlap(a, s, reach=None) -> dict:
    """How much of each front's effort range the other reaches, and who reaches beyond.

    Parameters
    ----------
    a, s : list of (effort, error)
        AFHSM's and SM's Pareto fronts (:func:`afhsm.study.fronts.runs.pareto`), non-empty.
    reach : tuple of (lo, hi), optional
        The effort ranges of the two sweeps (every finite run); None: the fronts' own.
        The sweeps' ranges are what the controllers reach: a front's high end sits at
        its lowest error, which on a plateau of nearly equal errors jumps with the
        sampling, while the sweep's ends are the grid's ends, kept at every density.

    Returns
    -------
    dict
        ``afhsm_effort_lo`` / ``_hi``, ``sm_effort_lo`` / ``_hi`` (each controller's effort
        range); ``overlap_afhsm``: the share of AFHSM's range, in decades, that SM's
        range covers (``overlap_sm`` the converse; a one-point range counts 1 when the
        other range holds the point, else 0); ``overlap`` the smaller; ``beyond_low``:
        ``afhsm`` or ``sm``, whose front starts at a lower effort (``""`` when equal),
        ``beyond_low_decades`` how many decades lower; ``beyond_high`` /
        ``beyond_high_decades`` the same at the high end.
    """
    ra, rs = reach if reach is not None else ((a[0][0], a[-1][0]), (s[0][0], s[-1][0]))
    la = (detmath.log10(ra[0]), detmath.log10(ra[1]))
    ls = (detmath.log10(rs[0]), detmath.log10(rs[1]))
    lo, hi = max(la[0], ls[0]), min(la[1], ls[1])
    common = max(0.0, hi - lo)

    def share(r):
        width = r[1] - r[0]
        if width > 0:
            return common / width
        return 1.0 if lo <= r[0] <= hi else 0.0  # a one-point front: held by the other or not

    oa, os_ = share(la), share(ls)
    low = la[0] - ls[0]  # > 0: SM starts lower
    high = la[1] - ls[1]  # > 0: AFHSM reaches higher
    return {
        "afhsm_effort_lo": ra[0],
        "afhsm_effort_hi": ra[1],
        "sm_effort_lo": rs[0],
        "sm_effort_hi": rs[1],
        "overlap_afhsm": oa,
        "overlap_sm": os_,
        "overlap": min(oa, os_),
        "beyond_low": "sm" if low > 0 else "afhsm" if low < 0 else "",
        "beyond_low_decades": abs(low),
        "beyond_high": "afhsm" if high > 0 else "sm" if high < 0 else "",
        "beyond_high_decades": abs(high),
    }


def _tie_verdict(cmp: dict, tie: float) -> str:
    """paper_check's tie rule on the largest ratio (the one judge of every verdict)."""
    from paper_check.verdicts import judge_ratio

    return judge_ratio(cmp["ratio_max"], tie) if cmp["ratio_max"] is not None else "not_comparable"


def judge_pair(full, half, tie: float, min_overlap: float) -> dict:
    """The verdict of one pair of fronts at full and half density, with its overlap.

    Parameters
    ----------
    full, half : tuple of (AFHSM front, SM front[, reach])
        The Pareto fronts on the full grid and on the half-density grid, optionally with
        the sweeps' effort ranges ((lo, hi) AFHSM, (lo, hi) SM; :func:`overlap`).
    tie : float
        The tie limit of the error metric (paper_check's rule).
    min_overlap : float
        Below this ``overlap`` (:func:`overlap`) the pair is ``not_comparable``.

    Returns
    -------
    dict
        The fields of :func:`_compare_fronts` at full density, ``tie_verdict``,
        ``verdict_half``, ``ratio_max_half``, the half-density point counts, the fields
        of :func:`overlap` (empty when a front is empty), ``min_overlap`` and ``verdict``.
    """
    if not 0.0 <= min_overlap <= 1.0:
        raise ValueError(f"fronts.min_overlap={min_overlap!r} must lie in [0, 1]")
    full, rfull = (full[:2], full[2]) if len(full) > 2 else (full, None)
    half, rhalf = (half[:2], half[2]) if len(half) > 2 else (half, None)
    row = _compare_fronts(*full, tie, rfull)
    row["tie_verdict"] = _tie_verdict(row, tie)
    row["min_overlap"] = min_overlap
    ov = overlap(*full, rfull) if full[0] and full[1] else dict.fromkeys(_OVERLAP_FIELDS)
    row |= ov
    h = _compare_fronts(*half, tie, rhalf)
    row["ratio_max_half"] = h["ratio_max"]
    row["afhsm_points_half"], row["sm_points_half"] = h["afhsm_points"], h["sm_points"]
    row["verdict_half"] = _judged(
        _tie_verdict(h, tie), overlap(*half, rhalf) if half[0] and half[1] else None, min_overlap
    )
    judged = _judged(row["tie_verdict"], ov if full[0] and full[1] else None, min_overlap)
    if judged != "not_comparable" and row["verdict_half"] != judged:
        judged = "resolution_limited"  # the verdict moves with the density: never "reproduced"
    row["verdict"] = judged
    return row


_OVERLAP_FIELDS = (
    "afhsm_effort_lo",
    "afhsm_effort_hi",
    "sm_effort_lo",
    "sm_effort_hi",
    "overlap_afhsm",
    "overlap_sm",
    "overlap",
    "beyond_low",
    "beyond_low_decades",
    "beyond_high",
    "beyond_high_decades",
)


def _judged(tie_verdict: str, ov: dict | None, min_overlap: float) -> str:
    """The tie verdict, or ``not_comparable`` when a front is empty or the overlap is short."""
    if ov is None or ov["overlap"] < min_overlap:
        return "not_comparable"
    return tie_verdict


def all_hold_pairs(rows: list[dict], doc: dict, cfg: dict, resolution: dict | None) -> list[dict]:
    """(AFHSM setting, SM setting) pairs at which every comparative claim holds on every scenario."""
    from paper_check import evaluate
    from paper_check.inputs import ValidatedClaims

    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    by = {(r["scenario"], r["controller"], r["setting"]): r for r in rows}
    af = sorted({r["setting"] for r in rows if r["controller"] == "afhsm"})
    sm = sorted({r["setting"] for r in rows if r["controller"] == "sm"})
    sub = ValidatedClaims(copy.deepcopy(dict(doc)))  # judged as validated: no schema check per pair
    sub["claims"] = [
        dict(c, scenarios=[s for s in c["scenarios"] if s in scenarios])
        for c in sub["claims"]
        if c["kind"] == "claim" and c["checkable"] and c["data"] == "paper"
    ]
    out = []
    for a in af:
        for s in sm:
            pair = [by[(sc, c, x)] for sc in scenarios for c, x in (("sm", s), ("afhsm", a))]
            if any(int(r["status"]) != 0 for r in pair):
                continue
            vs = evaluate(pair, sub, cfg, resolution=resolution)
            if all(v["status"] == "reproduced" for v in vs):
                ra, rs = by[(scenarios[0], "afhsm", a)], by[(scenarios[0], "sm", s)]
                out.append(
                    {
                        "afhsm_setting": a,
                        "sm_setting": s,
                        "afhsm_gamma_scale": ra["gamma_scale"],
                        "afhsm_eta": ra["eta"],
                        "sm_gamma_scale": rs["gamma_scale"],
                        "claims_judged": len(vs),
                    }
                )
    return out


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm fronts analyse``."""
    ap = argparse.ArgumentParser(
        prog="afhsm fronts analyse",
        description="Reads the fronts' runs; writes runs.csv, dominance.csv and all_hold_pairs.csv (paper_check's tie rule).",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    ap.add_argument("--claims", required=True)
    ap.add_argument("--resolution", default=None, help="resolution.csv: the tie rule of paper_check")
    output(ap, "--out", required=True, help="output folder (runs.csv, dominance.csv, all_hold_pairs.csv)")
    ap.add_argument("runs", nargs="+")
    return ap


@command("afhsm fronts analyse")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out, folder=True)  # before the analysis, not after it
    cfg = resolve_config(args.config)
    from paper_check.inputs import load_claims, read_resolution_csv

    doc = load_claims(args.claims)
    res = read_resolution_csv(args.resolution) if args.resolution else None
    runs = read_keyed_runs(args.runs, list(cfg["scenarios"]))
    out = Path(args.out)
    mo = float(cfg["fronts"]["min_overlap"])
    dom = [d for sc in dict.fromkeys(r["scenario"] for r in runs) for d in dominance(runs, doc, res, sc, mo)]
    pairs = all_hold_pairs(runs, doc, cfg, res)
    # the drawn plants' envelope of fronts.box_corners (band_columns) passes through for the figure
    cols = RUN_COLUMNS + band_columns() if runs and all("draws_ok" in r for r in runs) else RUN_COLUMNS
    atomic_write_text(out / "runs.csv", csv_text(runs, cols))
    atomic_write_text(out / "dominance.csv", csv_text(dom, DOMINANCE_COLUMNS))
    atomic_write_text(out / "all_hold_pairs.csv", csv_text(pairs, PAIR_COLUMNS))
    counts: dict = {}
    for d in dom:
        counts[d["verdict"]] = counts.get(d["verdict"], 0) + 1
    print(f"{len(runs)} runs; dominance verdicts {counts}; {len(pairs)} all-claims-hold pairs")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
