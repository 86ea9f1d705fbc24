"""The gain-design rule as a declared fork: ``results/tables/gain_rules.csv``.

    afhsm gain-rules run --config results/config.yaml --out results/tables/gain_rules.csv

The paper gives no switching gains, and the rule that sizes them decides the
trade-off between the error claims and the torque claims (SM's condition bounds
|lambda_o|, AFHSM's, Eq 55, only the residual |e_d|, so gamma_SM / gamma_AFHSM ~ 2 under
the a priori rule).  Every rule below is reported side by side and never pooled:

``fair``
    each controller's gamma from its own stability condition, evaluated a priori
    over the 8 corners of the uncertainty box, times ``control.gain_margin``
    (:func:`afhsm.engine.design.design_switching_gains`; the headline verdicts);
``equal_sm`` / ``equal_afhsm``
    one gamma for both controllers: SM's / AFHSM's fair gamma (the equal-gain
    experiment of :mod:`afhsm.study.ablation`);
``measured``
    as a practitioner tunes: each controller's gamma sized in one shot from ONE run at
    its fair gamma (full rate, the whole run).  Along it the part ``zeta`` of lambda_o
    (Eq 30) that the switching term does not put there is measured
    (:func:`gamma_free_disturbance`), its bound taken (SM sup|zeta_i|, AFHSM the
    residual sup|zeta_i - Lambda*_i| of Eqs 38-40, 55), and gamma solved from the sliding
    condition ``(B gamma)_i >= bound_i`` with the run's input gain B, times
    ``control.gain_margin``.  No iteration: gamma is not on the right-hand side.
    (It was once a fixed point on the whole sup|lambda_o|, which holds
    ``(B - I) gamma sign(S2)``: it multiplied gamma at every iterate and was undefined
    at most multiverse points.)
``sm_min`` / ``afhsm_min``
    one controller at that measured gamma without the margin (the least gain whose
    sliding condition the measured bound still meets), the other fair: the two forks
    are symmetric.

Each rule gives one row per scenario x controller with the gamma used and every
metric of :data:`afhsm.physics.metrics.METRIC_NAMES`: the table paper_check judges per rule
(``results/tables/verdicts_by_rule.csv``).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..config import ValidatedConfig, resolve_config
from ..engine.setup import prepare
from ..engine.simulate import Setup, SimulationDiverged, simulate
from ..numerics import detmath
from ..physics.metrics import METRIC_NAMES
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output, csv_text
from ..plumbing.rules import GAIN_RULES

__all__ = [
    "RULES",
    "RuleUndefined",
    "rule_gains",
    "rule_rows",
    "rows_csv",
    "measured_bound",
    "gamma_free_disturbance",
    "gain_for_measured",
]

#: rule name -> one-line description (the report's legend; the table is afhsm.plumbing.rules)
RULES = {name: r.description for name, r in GAIN_RULES.items()}
#: the rules sized from a measured run, and the one controller each measures (None: both)
MEASURED_RULES = {"measured": None, "sm_min": "sm", "afhsm_min": "afhsm"}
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


class RuleUndefined(ValueError):
    """A measured rule gives no gain here: its measuring run leaves the error bound, or no
    positive gain meets the sliding condition with the measured bound and input gain."""


#: the name this exception had while the measured rule was a fixed point (afhsm.study.multiverse.runs reads it)
NoFixedPoint = RuleUndefined


def _record(scenario: str, controller: str, cfg, gamma, design, prepared=None) -> tuple:
    """One full-rate run at ``gamma``: (Setup, record (n_steps, NREC)); raises SimulationDiverged."""
    from ..engine import _kernel as K

    setup = Setup.build(scenario, controller, cfg, design=design, prepared=prepared, gamma=tuple(gamma))
    rec = np.zeros((setup.n_steps, K.NREC))
    status, stop, _, _ = setup.run(rec)
    if status != K.OK:
        raise SimulationDiverged(setup.describe_stop(status, stop))
    return setup, rec


def gamma_free_disturbance(setup: Setup, rec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The part of the recorded lambda_o that the switching gain does not put there, and B(theta).

    Why: Eq (30) defines lambda_o by ``x2_dot = p + tau_w + lambda_o``, and tau_w itself
    holds ``-gamma sign(S2) - lambda_hat`` (Eq 44).  On the plant, x2_dot = p_plant +
    B tau_w + lambda + Delta tau (Eqs 17-20, 27-29; B the input gain of
    :func:`afhsm.physics.controllers.input_gain`, I / (1 + sigma) on the nominal plant, which is
    where the corrected Eq 31's ``-sigma/(1+sigma) tau_w`` comes from), so

        lambda_o = zeta - (B - I) (gamma sign(S2) + lambda_hat),
        zeta     = (p_plant - p) + (B - I) u0 + lambda + Delta tau,

    with ``u0 = -e1 - e2 - S2 - p + x2d_dot``, the law's part without the switching term
    and the estimate.  Substituted in Eq (43): ``e2_dot = -e1 - e2 - S2 - B gamma
    sign(S2) - B lambda_hat + zeta``.  The sliding condition is therefore
    ``(B gamma)_i > |zeta_i|`` (SM) or ``> |zeta_i - Lambda*_i|`` (AFHSM, Eq 55 with the
    constant Lambda* of Eq 38): ``zeta`` is the bound's input, and the term
    ``(B - I) gamma sign(S2)``, which grows with gamma, is covered by B on the left, as
    the a priori design covers it (:func:`afhsm.engine.design.design_switching_gains`, step 3).
    Bounding the whole lambda_o instead puts a gamma-proportional term on the right: the
    old fixed point that multiplied gamma at every iterate.

    With an actuator lag the plant sees the switching term through the lag filter, so
    ``zeta = lambda_o + B L[v] - v`` (``v = gamma sign(S2) + lambda_hat``, L the kernel's
    filter); without one it is the expression above.

    What is left of gamma in ``zeta``: only through the state (the chattering band of
    S2, ~ gamma dt, enters u0 and the friction) and through Delta tau when a wheel torque
    is clipped (Eq 28 of the whole tau_w).  tests/test_gain_rules.py measures how little
    it moves when gamma is scaled.  B is evaluated at the recorded (true) heading; with
    measurement noise the controller's heading differs by the noise, which B's smooth
    theta-dependence turns into a relative error of the noise's order.

    Parameters
    ----------
    setup : Setup
        The run's setup (its nominal and true plant, sigma, gamma).
    rec : ndarray, shape (n_steps, NREC)
        Its full-rate record (:meth:`Setup.run`).

    Returns
    -------
    zeta : ndarray, shape (n_steps, 3)
        m/s^2, m/s^2, rad/s^2.
    B : ndarray, shape (n_steps, 3, 3)
        The input gain along the run (dimensionless).
    """
    from ..engine import _kernel as K
    from ..physics.controllers import input_gain

    def col(name):
        c0, w = K.REC_LAYOUT[name]
        return rec[:, c0 : c0 + w]

    B = input_gain(setup.nominal, setup.plant, col("w")[:, 2], float(setup.spec.sigma))
    gamma = np.asarray(setup.spec.gamma, dtype=np.float64)
    from ..physics.controllers import CP_PHIS

    # what the controller added to u0: gamma sign(S2) + lambda_hat (Eq 44; lambda_hat = 0 for SM),
    # with the control law's own switching function (tanh(S2 / phi) where a boundary layer is set)
    phi = setup.spec.as_array()[CP_PHIS : CP_PHIS + 3]
    s2 = col("S2")
    sw = np.where(phi > 0, detmath.vtanh(s2 / np.where(phi > 0, phi, 1.0)), np.sign(s2))
    v = gamma * sw + col("lambda_hat")
    lag = float(K.realism_array(setup.config.get("realism"))[K.RL_LAG]) if hasattr(setup, "config") else 0.0
    applied = v
    if lag > 0.0:
        # an actuator lag (realism.actuator_lag_s) delivers the wheel torques through the kernel's
        # first-order filter (_kernel._actuator_lag, from rest): the plant saw the filtered switching
        # term, so it is that one B multiplies.  The filter acts on the wheel torques, B's theta-dependence
        # is slow: filtering v itself is exact up to that commutation
        alpha = 1.0 - detmath.exp(-float(setup.dt) / lag)
        # the kernel's own update, in its order: ta <- ta + alpha (cmd - ta), from rest (no
        # scipy.signal.lfilter, whose recursion is another arithmetic)
        applied = np.empty_like(v)
        ta = np.zeros(v.shape[1])
        for n in range(v.shape[0]):
            ta = ta + alpha * (v[n] - ta)
            applied[n] = ta
    # B applied row by row in a fixed order of elementwise products and sums (no einsum / BLAS, whose
    # kernels and summation order depend on the CPU): gamma's bits reach every verdict
    Bv = np.stack(
        [B[:, i, 0] * applied[:, 0] + B[:, i, 1] * applied[:, 1] + B[:, i, 2] * applied[:, 2] for i in range(3)], axis=1
    )
    return col("lambda_o") + Bv - v, B


def measured_bound(
    scenario: str, controller: str, cfg: ValidatedConfig | dict, gamma, *, design=None, prepared=None
) -> np.ndarray:
    """sup_t of the gamma-free bound a controller's switching term must cover along its run (3,).

    SM: ``sup |zeta_i|``; AFHSM: ``sup |zeta_i - Lambda*_i|`` with the mid-range constant
    Lambda* (Eqs 38-40, as the a priori design's half range), ``zeta`` the part of lambda_o
    of Eq (30) the switching term does not put there (:func:`gamma_free_disturbance`).
    Every control step is recorded.  ``cfg`` / ``design`` / ``prepared``: as
    :meth:`afhsm.engine.simulate.Setup.build` (the multiverse passes its point's
    :class:`~afhsm.config.ValidatedConfig` and its one :class:`~afhsm.engine.setup.Prepared`).
    """
    setup, rec = _record(scenario, controller, cfg, gamma, design, prepared)
    zeta, _ = gamma_free_disturbance(setup, rec)
    return _bound_of(zeta, controller)


def _bound_of(zeta: np.ndarray, controller: str) -> np.ndarray:
    if controller == "afhsm":  # e_d = zeta - Lambda* with the mid-range constant (Eqs 38-40)
        return 0.5 * (zeta.max(axis=0) - zeta.min(axis=0))
    return np.abs(zeta).max(axis=0)


def gain_for_measured(bound, B: np.ndarray) -> np.ndarray:
    """Smallest gamma with ``(B gamma)_i >= bound_i`` at every sample, in the worst case.

    The sliding condition of :func:`gamma_free_disturbance`: with the worst diagonal
    ``D_i = min_t B_ii`` and the worst couplings ``O_ij = max_t |B_ij|`` along the run it is
    the linear system ``(D - O) gamma = bound`` of the a priori design
    (:func:`afhsm.engine.design.gain_for_reduced`, its fixed elimination order).  No gamma on the
    right: one solve, no iteration.  Raises :class:`RuleUndefined` if it has no positive
    solution (the input gain's couplings outweigh its diagonal).
    """
    from ..engine.design import gain_for_reduced

    B = np.asarray(B, dtype=np.float64)
    diag = B[:, np.arange(3), np.arange(3)].min(axis=0)
    try:
        return np.asarray(gain_for_reduced(np.asarray(bound, dtype=np.float64), diag, np.abs(B).max(axis=0)))
    except ValueError as exc:
        raise RuleUndefined(f"gain rule 'measured': {exc}") from None


def _one_shot(scenario: str, controller: str, cfg: ValidatedConfig, design: dict, margin_factor: float, prepared):
    """gamma = margin_factor * (D - O)^-1 sup(gamma-free bound), measured along ONE run at the fair gamma."""
    try:
        setup, rec = _record(scenario, controller, cfg, design[controller], design, prepared)
    except SimulationDiverged as exc:
        raise RuleUndefined(f"gain rule 'measured': the measuring run at the fair gamma failed: {exc}") from None
    zeta, B = gamma_free_disturbance(setup, rec)
    return margin_factor * gain_for_measured(_bound_of(zeta, controller), B)


def rule_gains(cfg: ValidatedConfig | dict, scenario: str, rule: str, *, design=None, prepared=None) -> dict:
    """``{"sm": gamma (3,), "afhsm": gamma (3,), "iterations": {controller: n}}`` of one rule.

    ``iterations``: the number of measuring runs behind a controller's gamma (1 under a
    measured rule, 0 otherwise; the column keeps its name from the former fixed point).
    ``design``: the a priori design of ``cfg`` and ``scenario`` (``Setup.design``), when the
    caller has it; ``prepared``: the :class:`~afhsm.engine.setup.Prepared` of ``cfg`` and
    ``scenario`` (:func:`afhsm.engine.setup.prepare`), shared with the measuring runs (its
    design is ``design`` when that is not given); ``cfg``: as :func:`afhsm.config.resolve_config`.
    """
    if rule not in RULES:
        raise ValueError(f"unknown gain rule {rule!r}; expected one of {sorted(RULES)}")
    cfg = resolve_config(cfg)
    if prepared is None and design is None:
        prepared = prepare(scenario, cfg)
    if design is None:
        design = prepared.design
    fair = {c: np.asarray(design[c], dtype=np.float64) for c in ("sm", "afhsm")}
    g, its = dict(fair), {"sm": 0, "afhsm": 0}
    if rule.startswith("equal_"):
        src = rule.removeprefix("equal_")
        g = {"sm": fair[src], "afhsm": fair[src]}
    elif rule in MEASURED_RULES:
        # measured: with the gain margin, as the fair rule; sm_min / afhsm_min: that
        # controller without it (the least gain the measured bound admits), the other fair
        only = MEASURED_RULES[rule]
        factor = float(cfg["control"]["gain_margin"]) if only is None else 1.0
        for c in ("sm", "afhsm") if only is None else (only,):
            g[c], its[c] = _one_shot(scenario, c, cfg, design, factor, prepared), 1
    return {"sm": g["sm"], "afhsm": g["afhsm"], "iterations": its}


def rule_rows(cfg: ValidatedConfig | dict, rules=tuple(RULES)) -> list[dict]:
    """One row per rule x scenario x controller: gamma and every metric.

    A measured rule that gives no gain at this setting (:class:`RuleUndefined`: its
    measuring run leaves the error bound, or no positive gain meets the sliding
    condition), or whose runs at the rule's gains leave the error bound, gets rows with ``defined`` False and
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
        ``gamma_theta`` (m/s^2, m/s^2, rad/s^2), ``iterations`` (measuring runs) and the metrics; the rows of
        ``gain_rules.csv``.

    See Also
    --------
    rule_gains : the gains of one rule; measured_bound : the measured rule's bound.

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold) instead of the paper's two, under two rules:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> rows = rule_rows(cfg, rules=("fair", "measured"))
    >>> [(r["rule"], r["controller"], r["defined"], round(r["gamma_x"], 4), r["iterations"]) for r in rows]
    [('fair', 'sm', True, 0.4979, 0), ('fair', 'afhsm', True, 0.2965, 0),
     ('measured', 'sm', True, 0.4345, 1), ('measured', 'afhsm', True, 0.2549, 1)]
    """
    cfg = resolve_config(cfg)
    rows, preps = [], {}
    for rule in rules:
        for sc in cfg["scenarios"]:
            try:
                if sc not in preps:  # the samples and the a priori design: once per scenario, for every rule
                    preps[sc] = prepare(sc, cfg)
                g = rule_gains(cfg, sc, rule, prepared=preps[sc])
                ms = {
                    c: simulate(sc, c, cfg, record=None, prepared=preps[sc], gamma=tuple(g[c])).metrics
                    for c in ("sm", "afhsm")
                }
            except (RuleUndefined, SimulationDiverged) as exc:
                print(f"afhsm gain-rules run: {exc}: rule {rule!r} is undefined on {sc!r}", file=sys.stderr)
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
                        "iterations": 0,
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


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm gain-rules run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm gain-rules run",
        description=(
            "Reads a config; runs SM and AFHSM of every scenario under each gain-design rule "
            f"({', '.join(RULES)}); writes one row per rule x scenario x controller (CSV)."
        ),
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    output(ap, "--out", required=True, help="output CSV (results/tables/gain_rules.csv)")
    return ap


@command("afhsm gain-rules run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = resolve_config(args.config)
    rows = rule_rows(cfg)
    atomic_write_text(args.out, rows_csv(rows))
    for r in rows:
        if not r["defined"]:
            print(f"{r['rule']:<12} {r['scenario']:<9} {r['controller']:<6} undefined")
            continue
        print(
            f"{r['rule']:<12} {r['scenario']:<9} {r['controller']:<6} gamma "
            f"{r['gamma_x']:.4g} {r['gamma_y']:.4g} {r['gamma_theta']:.4g} ({r['iterations']} it) "
            f"rmse_x {r['rmse_x']:.4g} tau_rms_x {r['tau_rms_x']:.4g}"
        )
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
