"""Where do the paper's claims hold?  Monte Carlo over the uncertainty, gain maps, theory checks.

    afhsm robustness run --config C --level I --shard J --out results/robustness/mc/LI_SJ.csv
    afhsm robustness analyse --config C --claims paper_check/claims.yaml --out results/robustness/hold_fractions.csv MC...
    afhsm robustness gainmap --config C --claims paper_check/claims.yaml --out results/robustness/gainmap.csv
    afhsm robustness baselines | saturation --config C --out CSV
    afhsm robustness theory --config C --sim-dir results/sim --out results/robustness/theory.csv

(``--config`` is optional: the default config when absent.)  The figures are drawn from these
tables by the rendering (:mod:`afhsm.study.robustness.figures`, ``afhsm robustness figure``).

Design of the Monte Carlo (config ``robustness``):

* the controllers are those of the paper's setting: their gains are designed for
  the configured ``uncertainty`` (0.6) and kept fixed; the *plants* are drawn at
  each level u of ``robustness.levels``: d, m2, I2 multiplied by independent
  uniform factors in [1 - u, 1 + u], the disturbance phases uniform in [0, 2 pi);
* draw k of level i is generated from ``numpy.random.default_rng([seed, i, k])``,
  so the draws (and every result) do not depend on the sharding or the executor;
  draw k uses the same plant in every scenario, so all claims of the paper can be
  judged on it with :func:`paper_check.evaluate` (the claims file is the one source
  of what a claim means);
* a claim's hold fraction at a level is over the draws where no run diverged, with
  a 95 % Wilson interval; divergences are counted separately.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from ...config import resolve_config
from ...engine.setup import prepare
from ...engine.simulate import Setup, simulate, simulate_batch
from ...physics.metrics import METRIC_NAMES
from ...plumbing._cli import command, output
from ...plumbing._io import atomic_write_text, check_output, csv_text, reading
from ...plumbing.tables_io import files_text, read_keyed_rows, refuse_missing
from .._stats import wilson
from .baselines import BASELINE_COLUMNS as BASELINE_COLUMNS  # read by afhsm.report
from .baselines import baselines, saturation_stress

__all__ = [
    "draws",
    "n_shards",
    "run_shard",
    "aggregate",
    "wilson",
    "gain_map",
    "baselines",
    "saturation_stress",
    "theory_checks",
]

CONTROLLERS = ("sm", "afhsm")


# ----------------------------------------------------------------------------- draws
def draws(cfg: dict, level: int, indices) -> tuple[np.ndarray, np.ndarray]:
    """Plant factors (n, 3) for (d, m2, I2) and disturbance phases (n, 3), rad."""
    rb = cfg["robustness"]
    u = float(rb["levels"][level])
    fac, ph = [], []
    for k in indices:
        rng = np.random.default_rng([int(rb["seed"]), int(level), int(k)])
        fac.append(rng.uniform(1.0 - u, 1.0 + u, 3))
        ph.append(rng.uniform(0.0, 2.0 * math.pi, 3))
    return np.array(fac).reshape(-1, 3), np.array(ph).reshape(-1, 3)


def n_shards(cfg: dict) -> int:
    rb = cfg["robustness"]
    return -(-int(rb["draws_per_level"]) // int(rb["shard_size"]))


def run_shard(cfg: dict, level: int, shard: int) -> list[dict]:
    """Metrics of every controller, scenario and draw of one shard (one row each).

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration (its ``robustness`` section).
    level : int
        Index into ``robustness.levels`` (the uncertainty level).
    shard : int
        Which block of ``robustness.shard_size`` draws of that level.

    Returns
    -------
    list of dict
        One row per scenario x controller x draw: ``level``, ``u``, ``draw``,
        ``scenario``, ``controller``, ``status`` (0 = ran to the end), the plant's factors
        ``f_d``, ``f_m2``, ``f_I2`` and every name of :data:`afhsm.physics.metrics.METRIC_NAMES`
        (:func:`rows_to_csv` writes them).

    Raises
    ------
    ValueError
        A level that does not exist or an empty shard.

    See Also
    --------
    draws : the plants and phases of a level; aggregate : the claims over the rows.

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold), SM and AFHSM only, the first two draws
    of the 80 % level:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> cfg["robustness"].update(shard_size=2, baselines=[])
    >>> rows = run_shard(cfg, 4, 0)
    >>> [(r["controller"], r["u"], r["draw"], r["status"], round(float(r["f_d"]), 4)) for r in rows]
    [('sm', 0.8, 0, 0, 0.8141), ('sm', 0.8, 1, 0, 1.3918), ('afhsm', 0.8, 0, 0, 0.8141), ('afhsm', 0.8, 1, 0, 1.3918)]
    """
    rb = cfg["robustness"]
    if not 0 <= level < len(rb["levels"]):
        raise ValueError(f"robustness level {level} does not exist (robustness.levels has {len(rb['levels'])})")
    n, size = int(rb["draws_per_level"]), int(rb["shard_size"])
    idx = list(range(shard * size, min(n, (shard + 1) * size))) if shard >= 0 else []
    if not idx:
        raise ValueError(f"robustness shard {shard} is empty (draws_per_level={n}, shard_size={size})")
    factors, phases = draws(cfg, level, idx)
    rows = []
    for sc in cfg["scenarios"]:
        p = prepare(sc, cfg)  # once for every controller of the scenario
        for ctl in CONTROLLERS:
            b = simulate_batch(sc, ctl, factors, cfg, phases=phases, prepared=p)
            for j, k in enumerate(idx):
                row = {
                    "level": level,
                    "u": float(rb["levels"][level]),
                    "draw": k,
                    "scenario": sc,
                    "controller": ctl,
                    "status": int(b.status[j]),
                    "f_d": factors[j, 0],
                    "f_m2": factors[j, 1],
                    "f_I2": factors[j, 2],
                }
                row.update({m: float(b.metrics[m][j]) for m in METRIC_NAMES})
                rows.append(row)
    return rows


def rows_to_csv(rows: list[dict]) -> str:
    return csv_text(rows, list(rows[0]))


#: the columns of hold_fractions.csv (aggregate)
HOLD_COLUMNS = (
    "level",
    "u",
    "claim",
    "scenario",
    "holds",
    "valid_draws",
    "draws",
    "fraction",
    "ci_low",
    "ci_high",
    "diverged_sm",
    "diverged_afhsm",
)
#: the key of a row of the Monte Carlo shards
SHARD_KEY = ("level", "draw", "scenario", "controller")


def read_csv(paths) -> list[dict]:
    """The rows of CSV files, concatenated (cells as text)."""
    out = []
    for p in paths:
        with open(p) as fh:
            out.extend(csv.DictReader(fh))
    return out


def read_shards(paths, cfg: dict | None = None, arg: str | None = "shards") -> list[dict]:
    """The rows of the Monte Carlo shards, concatenated, each (level, draw, scenario, controller) once.

    With ``cfg``, every level of ``robustness.levels``, draw of ``draws_per_level``, scenario and
    controller must have its row.  A row twice (in one shard or two) or missing, a shard that is
    empty or not UTF-8, raises :class:`~afhsm.plumbing.tables_io.InputFileError` naming the files, the
    key and the lines.
    """
    rows = read_keyed_rows(paths, SHARD_KEY, arg=arg, what="Monte Carlo shard CSV", need=("status",))
    if cfg is not None:
        rb = cfg["robustness"]
        refuse_missing(
            {tuple(r[k] for k in SHARD_KEY) for r in rows},
            [
                (str(lv), str(k), sc, ctl)
                for lv in range(len(rb["levels"]))
                for k in range(int(rb["draws_per_level"]))
                for sc in cfg["scenarios"]
                for ctl in CONTROLLERS
            ],
            SHARD_KEY,
            files_text(paths, arg),
        )
    return rows


# ----------------------------------------------------------------------------- statistics
def _claims_on(rows: list[dict], claims: dict, cfg: dict, resolution: dict | None = None) -> dict:
    """{(claim, scenario): holds} for one draw's rows (all scenarios x controllers).

    Judged by paper_check's ``evaluate``, the one judging function of every section,
    with the tie rule of the headline verdicts (``resolution``: read_resolution_csv of
    the default runs); a tie does not hold.
    """
    from paper_check import evaluate

    # a row the paper's words do not let us check, or whose checked path (saturation) was
    # never active, has no hold fraction
    return {
        (v["claim"], v["scenario"]): v["status"] in ("reproduced", "consistent")
        for v in evaluate(rows, claims, cfg, resolution=resolution)
        if v["status"] not in ("not_checkable", "not_exercised")
    }


def aggregate(rows: list[dict], claims: dict, cfg: dict, resolution: dict | None = None) -> list[dict]:
    """Hold fraction per (level, claim, scenario) with its Wilson interval.

    A draw in which a run diverged is left out of the claims' counts and counted in
    ``diverged_sm`` / ``diverged_afhsm`` instead.

    Parameters
    ----------
    rows : list of dict
        :func:`run_shard` rows of every shard (or :func:`read_shards`).
    claims : dict
        The claims document.
    cfg : dict
        The configuration (its ``robustness.levels``).
    resolution : dict, optional
        Tie limits as :func:`paper_check.evaluate` reads them.

    Returns
    -------
    list of dict
        Per level, claim and scenario: ``level``, ``u``, ``claim``, ``scenario``, ``holds``
        (draws where the claim is reproduced or consistent), ``valid_draws``, ``draws``,
        ``fraction``, the 95 % Wilson interval ``ci_low``, ``ci_high`` and the diverged counts.

    See Also
    --------
    run_shard : the rows; afhsm.study._stats.wilson : the interval.

    Examples
    --------
    One draw of the 60 % level in the paper's two scenarios:

    >>> import copy, afhsm
    >>> from afhsm.config import read_yaml
    >>> from paper_check.check import DEFAULT_CLAIMS
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["robustness"].update(shard_size=1, baselines=[])
    >>> out = aggregate(run_shard(cfg, 3, 0), read_yaml(DEFAULT_CLAIMS), cfg)
    >>> [(r["claim"], r["scenario"], r["holds"], r["valid_draws"], round(r["ci_high"], 3)) for r in out][6:10]
    [('errors-bound', 'convex', 0, 1, 0.793), ('errors-bound', 'triangle', 0, 1, 0.793),
     ('errors-heading', 'convex', 1, 1, 1.0), ('errors-heading', 'triangle', 0, 1, 0.793)]
    """
    by_draw: dict = {}
    for r in rows:
        by_draw.setdefault((int(r["level"]), int(r["draw"])), []).append(r)
    counts: dict = {}
    diverged: dict = {}
    for (level, _), rs in sorted(by_draw.items()):
        bad = [r for r in rs if int(r["status"]) != 0]
        for r in bad:
            diverged[(level, r["controller"])] = diverged.get((level, r["controller"]), 0) + 1
        if bad:
            continue
        for key, holds in _claims_on(rs, claims, cfg, resolution).items():
            k, n = counts.get((level,) + key, (0, 0))
            counts[(level,) + key] = (k + int(holds), n + 1)
    levels = cfg["robustness"]["levels"]
    n_draws = {lv: len({d for (l2, d) in by_draw if l2 == lv}) for lv in range(len(levels))}
    out = []
    for (level, claim, sc), (k, n) in sorted(counts.items()):
        lo, hi = wilson(k, n)
        out.append(
            {
                "level": level,
                "u": float(levels[level]),
                "claim": claim,
                "scenario": sc,
                "holds": k,
                "valid_draws": n,
                "draws": n_draws[level],
                "fraction": k / n,
                "ci_low": lo,
                "ci_high": hi,
                "diverged_sm": diverged.get((level, "sm"), 0),
                "diverged_afhsm": diverged.get((level, "afhsm"), 0),
            }
        )
    return out


# ----------------------------------------------------------------------------- gain map
def gain_map(cfg: dict, claims: dict, resolution: dict | None = None) -> list[dict]:
    """Claims of the paper's setting over a grid of AFHSM gain scale x adaptation rate,
    and over SM gain scale x AFHSM gain scale (at the configured adaptation rate)."""
    rb = cfg["robustness"]["gain_map"]
    scales, rates = [float(s) for s in rb["gamma_scales"]], [float(e) for e in rb["adaptation_rates"]]
    eta0 = float(cfg["control"]["adaptation_rate"])
    prep = {sc: prepare(sc, cfg) for sc in cfg["scenarios"]}  # once per scenario for every run of the map
    gains = {sc: Setup.build(sc, "sm", cfg, prepared=prep[sc]).gains for sc in cfg["scenarios"]}

    def run(sc, ctl, scale, eta=None):
        kw = {"gamma": tuple(scale * np.asarray(gains[sc][ctl]))}
        if eta is not None:
            kw["eta"] = eta
        m = simulate(sc, ctl, cfg, record=None, on_divergence="return", prepared=prep[sc], **kw).metrics
        return {"scenario": sc, "controller": ctl, **{k: m[k] for k in METRIC_NAMES}, "status": m["status"]}

    cache: dict = {}

    def get(sc, ctl, scale, eta):
        key = (sc, ctl, scale, eta if ctl == "afhsm" else None)
        if key not in cache:
            cache[key] = run(sc, ctl, scale, eta if ctl == "afhsm" else None)
        return cache[key]

    out = []
    grids = [
        ("afhsm_gamma_x_eta", [(1.0, s, e) for s in scales for e in rates]),
        ("sm_gamma_x_afhsm_gamma", [(s1, s2, eta0) for s1 in scales for s2 in scales]),
    ]
    for grid, cells in grids:
        for sm_scale, af_scale, eta in cells:
            rows = []
            for sc in cfg["scenarios"]:
                rows += [get(sc, "sm", sm_scale, None), get(sc, "afhsm", af_scale, eta)]
            ok = all(int(r["status"]) == 0 for r in rows)
            verdicts = _claims_on(rows, claims, cfg, resolution) if ok else {}
            for r in rows:
                if r["controller"] != "afhsm":
                    continue
                sm = next(x for x in rows if x["scenario"] == r["scenario"] and x["controller"] == "sm")
                base = {
                    "grid": grid,
                    "sm_gamma_scale": sm_scale,
                    "afhsm_gamma_scale": af_scale,
                    "eta": eta,
                    "scenario": r["scenario"],
                    "diverged": not ok,
                    "rmse_pos_ratio": r["rmse_pos"] / sm["rmse_pos"],
                    "energy_ratio": r["energy"] / sm["energy"],
                    "tv_x_ratio": r["tv_x"] / sm["tv_x"],
                }
                base.update({f"holds:{c}": int(h) for (c, s2), h in verdicts.items() if s2 == r["scenario"]})
                out.append(base)
    return out


# ----------------------------------------------------------------------------- theory
def theory_checks(cfg: dict, sim_dir) -> list[dict]:
    """Along the pipeline's runs: does V of Eq (46) decrease, does the switching condition hold?

    The condition as the paper prints it, Eq (55): gamma_i > |e_d,i(t)| for AFHSM, and
    its SM analogue gamma_i > |lambda_o,i(t)| (``e_d`` of an SM run is lambda_o)
    (``frac_condition_*``).  e_d is the residual after the optimal Lambda*, which the
    estimator never reaches; what the controller faces is lambda_o - lambda_hat
    (``frac_faced_*``: gamma_i > |lambda_o,i - lambda_hat_i|, :mod:`afhsm.study.estimator.runs`).
    Both from the NPZ samples (every ``simulation.record_every``-th step, column
    ``sampling``); the 1 kHz shares and the failure intervals are
    ``results/robustness/eq55.csv`` / ``eq55_intervals.csv``.  The gain design is
    stricter (it divides through the input gain B, see
    :func:`afhsm.engine.design.design_switching_gains`).
    """
    from ..estimator.runs import eq55_shares

    out = []
    for sc in cfg["scenarios"]:
        for ctl in CONTROLLERS:
            path = Path(sim_dir) / f"{sc}_{ctl}.npz"
            with reading(path, "NPZ of afhsm run"):
                d = np.load(path)
                meta = json.loads(str(d["meta"]))
                gamma = np.array(meta["gamma"])
                V, t = d["V"], d["t"]
            every = int(round((t[1] - t[0]) / float(meta["dt"]))) if t.size > 1 else 1
            dV = np.diff(V)
            held = np.abs(d["e_d"]) < gamma
            after = t >= float(cfg["metrics"]["transient_s"])
            gap = np.abs(d["lambda_o"] - d["lambda_hat"])  # lambda_hat = 0 for SM
            faced = eq55_shares(gap, gamma)
            faced_after = eq55_shares(gap, gamma, after)
            out.append(
                {
                    "scenario": sc,
                    "controller": ctl,
                    "V0": float(V[0]),
                    "V_end": float(V[-1]),
                    "frac_V_nonincreasing": float(np.mean(dV <= 0.0)),
                    "max_V_step_increase_over_max_V": float(max(dV.max(), 0.0) / V.max()),
                    **{f"frac_condition_{a}": float(held[:, i].mean()) for i, a in enumerate("xyt")},
                    **{
                        f"frac_condition_{a}_after_transient": float(held[after, i].mean()) for i, a in enumerate("xyt")
                    },
                    "frac_condition_all_axes": float(held.all(axis=1).mean()),
                    **{f"frac_faced_{a}": float(faced[i]) for i, a in enumerate("xyt")},
                    **{f"frac_faced_{a}_after_transient": float(faced_after[i]) for i, a in enumerate("xyt")},
                    "frac_faced_all_axes": float((gap < gamma).all(axis=1).mean()),
                    "sampling": f"NPZ, every {every} control step(s)",
                }
            )
    return out


# ----------------------------------------------------------------------------- CLI
def _load_claims(path):
    """The claims file, validated before any run (paper_check's reader)."""
    from paper_check.inputs import load_claims

    return load_claims(path)


def _resolution(path):
    """The fair rule's resolution of each ratio (paper_check's reader), or None."""
    if path is None:
        return None
    from paper_check.inputs import read_resolution_csv

    return read_resolution_csv(path)


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm robustness <verb>``: a subparser per verb."""
    ap = argparse.ArgumentParser(
        prog="afhsm robustness",
        description="Robustness of the claims. The verbs read the config (and shards, NPZ runs, the claims file) and write the Monte Carlo shards, hold fractions, gain map, theory checks, baselines and saturation study (`afhsm robustness figure` draws them).",
    )
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="verb")
    s = sub.add_parser("run", help="one Monte Carlo shard")
    s.add_argument("--level", type=int, required=True)
    s.add_argument("--shard", type=int, required=True)
    a = sub.add_parser("analyse", help="the shards' hold fractions")
    a.add_argument("--claims", required=True)
    a.add_argument("--resolution", default=None, help="resolution.csv: ties judged as in paper_check")
    a.add_argument("shards", nargs="+")
    g = sub.add_parser("gainmap", help="the gain map")
    g.add_argument("--claims", required=True)
    g.add_argument("--resolution", default=None, help="resolution.csv: ties judged as in paper_check")
    b = sub.add_parser("baselines", help="the baselines' metrics")
    st = sub.add_parser("saturation", help="the saturation study")
    t = sub.add_parser("theory", help="the theory checks")
    t.add_argument("--sim-dir", required=True)
    for p in (s, a, g, b, st, t):
        p.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
        output(p, "--out", required=True, help="output CSV")
    return ap


@command("afhsm robustness", verbs=True)
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = resolve_config(args.config)
    if args.cmd == "run":
        atomic_write_text(args.out, rows_to_csv(run_shard(cfg, args.level, args.shard)))
    elif args.cmd == "analyse":
        claims, res = _load_claims(args.claims), _resolution(args.resolution)  # the inputs first, the shards last
        rows = aggregate(read_shards(args.shards, cfg), claims, cfg, res)
        # no draw without a divergence: the table's header alone
        atomic_write_text(args.out, rows_to_csv(rows) if rows else csv_text([], HOLD_COLUMNS))
    elif args.cmd == "gainmap":
        rows = gain_map(cfg, _load_claims(args.claims), _resolution(args.resolution))
        atomic_write_text(args.out, rows_to_csv(rows))
    elif args.cmd == "baselines":
        atomic_write_text(args.out, rows_to_csv(baselines(cfg)))
    elif args.cmd == "saturation":
        atomic_write_text(args.out, rows_to_csv(saturation_stress(cfg)))
    elif args.cmd == "theory":
        atomic_write_text(args.out, rows_to_csv(theory_checks(cfg, args.sim_dir)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
