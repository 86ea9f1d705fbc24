"""Numerical resolution of every judged metric: ``results/tables/resolution.csv``.

    afhsm resolution run --config results/config.yaml --gain-rules results/tables/gain_rules.csv \\
        --out results/tables/resolution.csv

A tie rule may only count numerical error.  Each run of every gain rule
(:mod:`afhsm.study.gain_rules`) is repeated with the plant integrated more finely
at the same control instants and the same gains (config
``verdicts.resolution_refinements``: ``substeps_double``, ``substeps_quadruple``):
the closed loop keeps its definition, only the RK4 error of the plant between two
control instants changes.  For every metric ``m`` of :data:`afhsm.physics.metrics.METRIC_NAMES`

    rel_<refinement> = |m_refined - m| / |m|,

and the same for the ratio ``afhsm/sm`` of each metric (rows with controller
``afhsm/sm``): that ratio is what a comparative claim judges.  Where measurement
noise is on (``realism.noise_*_std``), the ratio is also computed for
``verdicts.noise_seeds`` seeds ``realism.seed + k`` (the same seed for both
controllers of a pair); ``seed_spread`` is its sample standard deviation relative
to the base ratio.  ``resolution = max(rel_<refinement>..., seed_spread)``; paper_check
calls a comparison a tie when ``|ratio - 1| <= tie_rule.safety_factor x resolution``.

The control period is not a refinement: a sampled-data controller's rate is part
of its definition (a sign() law's sliding band scales with dt), a physical choice
that the multiverse ranges and :mod:`afhsm.study.control_rate.runs` reports.

Column ``gamma_from`` names the gains the runs used: ``own`` (rule ``fair``: each
controller its own designed gain, the headline verdicts), ``sm`` / ``afhsm`` (rules
``equal_sm`` / ``equal_afhsm``: both at that controller's gain, the equal-gain
experiment) and ``measured`` / ``sm_min`` / ``afhsm_min``.  Controller rows are written for ``own``
only.
"""

from __future__ import annotations

import argparse
import copy
import csv
import math
import statistics
import sys

from ..config import resolve_config
from ..engine.setup import prepare
from ..engine.simulate import simulate
from ..physics.metrics import METRIC_NAMES
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output, csv_text, reading
from ..plumbing.rules import GAMMA_FROM
from .gain_rules import RULES, RuleUndefined, rule_gains

__all__ = [
    "REFINEMENTS",
    "GAMMA_FROM",
    "refined_config",
    "relative_change",
    "noise_on",
    "resolution_rows",
    "rows_csv",
]

#: refinement name -> how it changes the configuration (never the closed loop's definition)
REFINEMENTS = {
    "substeps_double": lambda ctl: ctl.__setitem__("substeps", 2 * ctl["substeps"]),
    "substeps_quadruple": lambda ctl: ctl.__setitem__("substeps", 4 * ctl["substeps"]),
}
COLUMNS = (
    "scenario",
    "controller",
    "metric",
    "value",
    *(f"value_{r}" for r in REFINEMENTS),
    *(f"rel_{r}" for r in REFINEMENTS),
    "seed_spread",
    "n_seeds",
    "resolution",
    "gamma_from",
)


def refined_config(cfg: dict, refinement: str) -> dict:
    """A copy of ``cfg`` with one refinement applied (see :data:`REFINEMENTS`)."""
    if refinement not in REFINEMENTS:
        raise ValueError(f"unknown refinement {refinement!r}; expected one of {sorted(REFINEMENTS)}")
    out = copy.deepcopy(cfg)
    REFINEMENTS[refinement](out["control"])
    return out


def relative_change(base: float | None, refined: float | None) -> float | None:
    """``|refined - base| / |base|``; 0 when both are 0; None when undefined."""
    if base is None or refined is None:
        return None
    if base == 0.0:
        return 0.0 if refined == 0.0 else None
    r = abs(refined - base) / abs(base)
    return r if math.isfinite(r) else None


def noise_on(cfg: dict) -> bool:
    """Whether the controllers read a noisy state (then seeds spread the verdicts)."""
    real = cfg.get("realism") or {}
    return any(float(v) > 0 for k in ("noise_w_std", "noise_w_dot_std") for v in real.get(k, ()))


def ratio_or_none(a: float, b: float) -> float | None:
    return a / b if b != 0.0 else None


def seed_spread(vals) -> float | None:
    """Seed-to-seed spread of a value: sample standard deviation over |value at the first seed|.

    ``vals``: the value at each seed, the point's own seed first.  None when the value is
    undefined at some seed or 0 at the first (no relative spread exists).
    """
    base = vals[0]
    if base in (None, 0.0) or any(v is None for v in vals):
        return None
    return statistics.stdev(vals) / abs(base)


def _seeded(cfg: dict, k: int) -> dict:
    out = copy.deepcopy(cfg)
    out["realism"]["seed"] = int(cfg["realism"]["seed"]) + k
    return out


def resolution_rows(cfg: dict, gains: dict | None = None, proposed="afhsm", baseline="sm") -> list[dict]:
    """One row per scenario x (controller or ratio) x metric x gain rule; see the module docstring.

    ``gains``: ``{(rule, scenario): {controller: gamma}}`` (e.g. read from
    ``gain_rules.csv``); rules left out are designed here (:func:`rule_gains`).

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration (:func:`afhsm.config.resolve_config`).
    gains : dict, optional
        As above; None designs every rule here.
    proposed, baseline : str
        The controllers whose ratio proposed / baseline is resolved.

    Returns
    -------
    list of dict
        The rows of ``resolution.csv``: ``scenario``, ``controller`` (or the ratio
        ``"afhsm/sm"``), ``metric``, ``value``, ``gamma_from``, ``value_<refinement>`` and
        ``rel_<refinement>`` per refinement, ``seed_spread``, ``n_seeds`` and
        ``resolution``, the largest of the relative changes and the seed spread (None
        when one is undefined).

    See Also
    --------
    paper_check.evaluate : reads these as the tie limits.

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold), the fair rule only (the others given as
    undefined) and one refinement:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> cfg["verdicts"]["resolution_refinements"] = ["substeps_double"]
    >>> skip = {(rule, "short"): None for rule in GAMMA_FROM if rule != "fair"}
    >>> rows = resolution_rows(cfg, skip)
    >>> [(r["controller"], f'{r["resolution"]:.1e}') for r in rows if r["metric"] == "rmse_x"]
    [('sm', '1.2e-10'), ('afhsm', '8.8e-11'), ('afhsm/sm', '3.4e-11')]
    """
    refinements = list(cfg["verdicts"]["resolution_refinements"])
    configs = [("base", cfg)] + [(r, refined_config(cfg, r)) for r in refinements]
    n_seeds = int(cfg["verdicts"]["noise_seeds"]) if noise_on(cfg) else 1
    seeds = [_seeded(cfg, k) for k in range(1, n_seeds)]
    ratio = f"{proposed}/{baseline}"
    controllers = (baseline, proposed)
    rows = []
    for sc in cfg["scenarios"]:
        # each configuration's samples and a priori design, once for every rule and controller (the
        # substeps of a refinement and a noise seed enter neither step: the base's are lent)
        base = prepare(sc, cfg)
        prep = {name: base if cc is cfg else prepare(sc, cc, near=base) for name, cc in configs}
        prep_seeded = [prepare(sc, cs, near=base) for cs in seeds]
        for rule, src in GAMMA_FROM.items():
            if gains is not None and (rule, sc) in gains and gains[(rule, sc)] is None:
                continue  # the rule is undefined here (gain_rules.RuleUndefined)
            try:
                g = (gains or {}).get((rule, sc)) or rule_gains(cfg, sc, rule, prepared=base)
            except RuleUndefined:
                continue  # undefined at this setting, as in gain_rules.csv
            runs = {
                name: {
                    c: simulate(sc, c, cc, record=None, prepared=prep[name], gamma=tuple(g[c])).metrics
                    for c in controllers
                }
                for name, cc in configs
            }
            seeded = [
                {c: simulate(sc, c, cs, record=None, prepared=p, gamma=tuple(g[c])).metrics for c in controllers}
                for cs, p in zip(seeds, prep_seeded, strict=True)
            ]
            series = {
                ratio: {
                    n: {m: ratio_or_none(r[proposed][m], r[baseline][m]) for m in METRIC_NAMES} for n, r in runs.items()
                }
            }
            if rule == "fair":
                series = {c: {n: runs[n][c] for n in runs} for c in controllers} | series
            for who, by_run in series.items():
                for m in METRIC_NAMES:
                    base = by_run["base"][m]
                    row = {"scenario": sc, "controller": who, "metric": m, "value": base, "gamma_from": src}
                    rels = []
                    for r in REFINEMENTS:
                        val = by_run[r][m] if r in by_run else None
                        rel = relative_change(base, val) if r in by_run else None
                        row[f"value_{r}"], row[f"rel_{r}"] = val, rel
                        if r in by_run:
                            rels.append(rel)
                    spread = 0.0
                    if seeded:
                        vals = [base] + [
                            (ratio_or_none(s[proposed][m], s[baseline][m]) if who == ratio else s[who][m])
                            for s in seeded
                        ]
                        spread = seed_spread(vals)
                    row["seed_spread"], row["n_seeds"] = spread, n_seeds
                    rels.append(spread)
                    row["resolution"] = None if any(x is None for x in rels) else max(rels)
                    rows.append(row)
    return rows


def read_gains_csv(path) -> dict:
    """``{(rule, scenario): {controller: (gx, gy, gtheta)}}`` from ``gain_rules.csv``."""
    out: dict = {}
    with open(path, newline="", encoding="utf-8") as fh, reading(path, "gain-rules CSV"):
        for r in csv.DictReader(fh):
            if r["rule"] not in RULES:
                raise ValueError(f"{path}: unknown gain rule {r['rule']!r}")
            if r.get("defined", "True") != "True":
                out[(r["rule"], r["scenario"])] = None  # the rule is undefined there: no runs to refine
                continue
            g = tuple(float(r[k]) for k in ("gamma_x", "gamma_y", "gamma_theta"))
            out.setdefault((r["rule"], r["scenario"]), {})[r["controller"]] = g
    return out


def rows_csv(rows) -> str:
    """CSV text (``repr`` precision; empty cells for undefined values)."""
    return csv_text(rows, COLUMNS, extra="ignore")


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm resolution run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm resolution run",
        description=(
            "Reads a config (and the gains of each gain rule); reruns each scenario x controller with the "
            "plant integrated more finely at the same control instants and gains, and over noise seeds where "
            "noise is on; writes the relative change of every metric and of every AFHSM/SM ratio (CSV)."
        ),
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    ap.add_argument("--gain-rules", default=None, help="gain_rules.csv (default: design each rule here)")
    output(ap, "--out", required=True, help="output CSV (results/tables/resolution.csv)")
    return ap


@command("afhsm resolution run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = resolve_config(args.config)
    gains = read_gains_csv(args.gain_rules) if args.gain_rules else None
    rows = resolution_rows(cfg, gains)
    atomic_write_text(args.out, rows_csv(rows))
    judged = [r for r in rows if "/" in r["controller"] and r["resolution"] is not None]
    for src in GAMMA_FROM.values():
        mine = [r for r in judged if r["gamma_from"] == src]
        if not mine:  # the rule is undefined at this setting (gain_rules.csv: defined False)
            print(f"gamma_from={src:<9} no rows (the gain rule is undefined here)")
            continue
        worst = max(mine, key=lambda r: r["resolution"])
        print(
            f"gamma_from={src:<9} largest ratio resolution {worst['resolution']:.3g} "
            f"({worst['scenario']}, {worst['metric']})"
        )
    print(f"wrote {args.out} ({len(rows)} rows)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
