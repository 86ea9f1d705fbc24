"""The gain-design rule as a declared fork: ``results/tables/gain_rules.csv``.

    afhsm gain-rules --config results/config.yaml --csv results/tables/gain_rules.csv

The paper gives no switching gains, and the rule that sizes them decides the
trade-off between the error claims and the torque claims (SM's condition bounds
|lambda_o|, AFHSM's, Eq 55, only the residual |e_d|, so gamma_SM / gamma_AFHSM ~ 2 under
the a priori rule).  Every rule below is reported side by side and never pooled:

``fair``
    each controller's gamma from its own stability condition, evaluated a priori
    over the 8 corners of the uncertainty box, times ``control.gain_margin``
    (:func:`afhsm.design.design_switching_gains`; the headline verdicts);
``equal_sm`` / ``equal_afhsm``
    one gamma for both controllers: SM's / AFHSM's fair gamma (the equal-gain
    experiment of :mod:`afhsm.study.ablation`);
``measured``
    as a practitioner tunes: each controller's fair gamma rescaled, per axis, by the
    ratio of the bound measured along its own run (full rate, the whole run: SM
    sup|lambda_o,i|, AFHSM sup|e_d,i| of Eqs 38-40) to the bound the a priori design
    evaluated, rerun with that gamma and iterated to a fixed point;
``sm_min``
    AFHSM fair; SM at the smallest gamma of that measured rule, without the margin
    (``gain_margin`` divided out): the least gain whose sliding condition the
    measured bound still meets.

Each rule gives one row per scenario x controller with the gamma used and every
metric of :data:`afhsm.metrics.METRIC_NAMES`: the table paper_check judges per rule
(``results/tables/verdicts_by_rule.csv``).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from .._cli import command
from .._io import atomic_write_text, check_output, csv_text
from ..config import ValidatedConfig, resolve_config
from ..metrics import METRIC_NAMES
from ..rules import GAIN_RULES
from ..simulate import Setup, SimulationDiverged, simulate

__all__ = ["RULES", "rule_gains", "rule_rows", "rows_csv", "measured_bound"]

#: rule name -> one-line description (the report's legend; the table is afhsm.rules)
RULES = {name: r.description for name, r in GAIN_RULES.items()}
#: fixed-point iteration of the measured rule: it stops when no gamma moves by more than
#: this relative change; the measured sup jitters by ~1e-3 between iterates (it is the peak
#: of a chattering 1 kHz signal), so a tighter tolerance would chase that jitter
FIXED_POINT_RTOL = 3e-3
FIXED_POINT_MAX_ITER = 40
COLUMNS = (
    "rule",
    "scenario",
    "controller",
    "defined",
    "gamma_x",
    "gamma_y",
    "gamma_theta",
    "iterations",
    *METRIC_NAMES,
)


class NoFixedPoint(ValueError):
    """The measured rule's iteration did not settle (the bound grows with the gain, or jitters with noise)."""


def measured_bound(scenario: str, controller: str, cfg: ValidatedConfig | dict, gamma, *, design=None) -> np.ndarray:
    """sup_t of the bound a controller's switching term must cover along its run (3,).

    SM: |lambda_o,i| (Eq 30); AFHSM: |e_d,i| = |lambda_o,i - Lambda*_i| with the
    constant Lambda* of :func:`afhsm.simulate.add_lyapunov` (Eqs 38-40).  Every control
    step is recorded: lambda_o carries the wheel-speed chattering of the 1 kHz loop.
    ``cfg`` / ``design``: as :meth:`afhsm.simulate.Setup.build` (the multiverse passes its
    point's :class:`~afhsm.config.ValidatedConfig` and one a priori design).
    """
    from .. import _kernel as K

    setup = Setup.build(scenario, controller, cfg, design=design, gamma=tuple(gamma))
    rec = np.zeros((setup.n_steps, K.NREC))
    status, stop, _, _ = setup.run(rec)
    if status != K.OK:
        raise SimulationDiverged(setup.describe_stop(status, stop))
    c0, w = K.REC_LAYOUT["lambda_o"]
    lam_o = rec[:, c0 : c0 + w]
    if controller == "afhsm":  # e_d = lambda_o - Lambda* with the mid-range constant (simulate.add_lyapunov)
        lam_o = lam_o - 0.5 * (lam_o.max(axis=0) + lam_o.min(axis=0))
    return np.abs(lam_o).max(axis=0)


def _apriori_bound(design: dict, controller: str) -> np.ndarray:
    return np.asarray(design["lambda_o_sup"] if controller == "sm" else design["e_d_sup"], dtype=np.float64)


def _fixed_point(scenario: str, controller: str, cfg: ValidatedConfig, design: dict, margin_factor: float):
    """gamma = fair gamma * measured bound(gamma) / a priori bound, iterated; (gamma, iterations)."""
    fair = np.asarray(design[controller], dtype=np.float64) * margin_factor
    prior = _apriori_bound(design, controller)
    gamma = fair.copy()
    for it in range(1, FIXED_POINT_MAX_ITER + 1):
        new = fair * measured_bound(scenario, controller, cfg, gamma, design=design) / prior
        done = bool(np.all(np.abs(new - gamma) <= FIXED_POINT_RTOL * np.abs(gamma)))
        gamma = new
        if done:
            return gamma, it
    raise NoFixedPoint(
        f"gain rule 'measured': gamma of {controller!r} on {scenario!r} did not reach a fixed point in "
        f"{FIXED_POINT_MAX_ITER} iterations (last gamma {np.round(gamma, 4).tolist()})"
    )


def rule_gains(cfg: ValidatedConfig | dict, scenario: str, rule: str, *, design=None) -> dict:
    """``{"sm": gamma (3,), "afhsm": gamma (3,), "iterations": {controller: n}}`` of one rule.

    ``design``: the a priori design of ``cfg`` and ``scenario`` (``Setup.design``), when the
    caller has it; ``cfg``: as :func:`afhsm.config.resolve_config` (resolved once here, not
    once per run of the fixed point).
    """
    if rule not in RULES:
        raise ValueError(f"unknown gain rule {rule!r}; expected one of {sorted(RULES)}")
    cfg = resolve_config(cfg)
    if design is None:
        design = Setup.build(scenario, "sm", cfg).design
    fair = {c: np.asarray(design[c], dtype=np.float64) for c in ("sm", "afhsm")}
    its = {"sm": 0, "afhsm": 0}
    if rule == "fair":
        g = fair
    elif rule.startswith("equal_"):
        src = rule.removeprefix("equal_")
        g = {"sm": fair[src], "afhsm": fair[src]}
    elif rule == "measured":
        g, its = {}, {}
        for c in ("sm", "afhsm"):
            g[c], its[c] = _fixed_point(scenario, c, cfg, design, 1.0)
    else:  # sm_min
        sm, n = _fixed_point(scenario, "sm", cfg, design, 1.0 / float(cfg["control"]["gain_margin"]))
        g, its = {"sm": sm, "afhsm": fair["afhsm"]}, {"sm": n, "afhsm": 0}
    return {"sm": g["sm"], "afhsm": g["afhsm"], "iterations": its}


def rule_rows(cfg: ValidatedConfig | dict, rules=tuple(RULES)) -> list[dict]:
    """One row per rule x scenario x controller: gamma and every metric.

    A rule whose measured fixed point does not exist at this setting (:class:`NoFixedPoint`),
    or whose iteration or runs leave the error bound, gets rows with ``defined`` False and
    no gamma or metrics: it gives no verdict here, and paper_check says so (never a silent
    fallback to another rule).  ``cfg``: as :func:`afhsm.config.resolve_config` (resolved once).

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The configuration.
    rules : sequence of str
        Gain rules (keys of ``RULES``), all by default.

    Returns
    -------
    list of dict
        ``rule``, ``scenario``, ``controller``, ``defined``, ``gamma_x``, ``gamma_y``,
        ``gamma_theta`` (N, N, N m), ``iterations`` and the metrics; the rows of
        ``gain_rules.csv``.

    See Also
    --------
    rule_gains : the gains of one rule; measured_bound : the fixed point's bound.

    Examples: see tests/test_gain_rules.py (fixed-point iterations of full runs).
    """
    cfg = resolve_config(cfg)
    rows = []
    for rule in rules:
        for sc in cfg["scenarios"]:
            try:
                g = rule_gains(cfg, sc, rule)
                ms = {c: simulate(sc, c, cfg, record=None, gamma=tuple(g[c])).metrics for c in ("sm", "afhsm")}
            except (NoFixedPoint, SimulationDiverged) as exc:
                print(f"afhsm gain-rules: {exc}: rule {rule!r} is undefined on {sc!r}", file=sys.stderr)
                nan = float("nan")
                rows += [
                    {
                        "rule": rule,
                        "scenario": sc,
                        "controller": c,
                        "defined": False,
                        "gamma_x": nan,
                        "gamma_y": nan,
                        "gamma_theta": nan,
                        "iterations": FIXED_POINT_MAX_ITER,
                        **dict.fromkeys(METRIC_NAMES, nan),
                    }
                    for c in ("sm", "afhsm")
                ]
                continue
            for c in ("sm", "afhsm"):
                m = ms[c]
                gx, gy, gt = (float(v) for v in g[c])
                rows.append(
                    {
                        "rule": rule,
                        "scenario": sc,
                        "controller": c,
                        "defined": True,
                        "gamma_x": gx,
                        "gamma_y": gy,
                        "gamma_theta": gt,
                        "iterations": int(g["iterations"][c]),
                        **{k: float(m[k]) for k in METRIC_NAMES},
                    }
                )
    return rows


def rows_csv(rows) -> str:
    """CSV text (``repr`` precision)."""
    return csv_text(rows, COLUMNS, extra="ignore")


@command("afhsm gain-rules")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm gain-rules",
        description=(
            "Reads a config; runs SM and AFHSM of every scenario under each gain-design rule "
            f"({', '.join(RULES)}); writes one row per rule x scenario x controller (CSV)."
        ),
    )
    ap.add_argument("--config", default=None, help="YAML config (default: config/config.yaml)")
    ap.add_argument("--csv", required=True, help="output CSV (results/tables/gain_rules.csv)")
    args = ap.parse_args(argv)
    check_output(args.csv)  # before the runs, not after them
    cfg = resolve_config(args.config or None)
    rows = rule_rows(cfg)
    atomic_write_text(args.csv, rows_csv(rows))
    for r in rows:
        if not r["defined"]:
            print(f"{r['rule']:<12} {r['scenario']:<9} {r['controller']:<6} undefined (no fixed point)")
            continue
        print(
            f"{r['rule']:<12} {r['scenario']:<9} {r['controller']:<6} gamma "
            f"{r['gamma_x']:.4g} {r['gamma_y']:.4g} {r['gamma_theta']:.4g} ({r['iterations']} it) "
            f"rmse_x {r['rmse_x']:.4g} tau_rms_x {r['tau_rms_x']:.4g}"
        )
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
