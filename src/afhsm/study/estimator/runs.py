"""Estimator diagnostics and Eq (55) on what the controller faces (an addition to the paper).

    afhsm estimator run --config C --out results/estimator \\
        --out-table results/tables/estimator.csv --out-runs results/tables/estimator_runs.csv \\
        --out-rules results/tables/estimator_rules.csv \\
        --out-eq55 results/robustness/eq55.csv --out-intervals results/robustness/eq55_intervals.csv

Each scenario's figure is drawn from its ``{scenario}.npz`` by the rendering
(:mod:`afhsm.study.estimator.figures`, ``afhsm estimator figure --data results/estimator/triangle.npz
--out results/estimator/triangle.png``).

Every number here comes from full-rate (1 kHz, every control step) runs: the job
re-simulates the default AFHSM and SM runs with ``record="all"`` (the pipeline's
NPZ files keep every 10th step only) and AFHSM once more with the input-scaled
memberships (``control.membership_scaling: error_scale``, :mod:`afhsm.physics.fuzzy`).

What the controller faces.  Substituting Eq (44) into Eq (43) gives per axis

    e2_dot = -e1 - e2 - S2 - gamma sign(S2) + (lambda_o - lambda_hat),

so the switching term dominates the disturbance it really sees when
``gamma_i > |lambda_o,i(t) - lambda_hat_i(t)|`` (SM: ``lambda_hat = 0``).  The
paper's Eq (55) writes ``gamma_i > |e_d,i|`` with ``e_d = lambda_o - psi_d Lambda*``,
the residual after the *optimal* parameters Lambda* (Eq 38); that is what the
controller faces only once Lambda has converged to Lambda*.  Both are reported.
The proof of Eqs (46)-(55) also takes the input gain as the identity; the loop's
realised input gain B (:func:`afhsm.physics.controllers.input_gain`) is reported beside it.

Why the printed rule base barely moves.  The basis is a softmax of the scalar
``z = c . e`` (:func:`afhsm.physics.fuzzy.basis_values`).  For millimetre errors ``z`` stays near 0,
so ``psi(t) ~ psi_bar`` (constant), and with the update law
``Lambda_i_dot = eta psi S2_i``

    lambda_hat_i = psi . Lambda_i,   d lambda_hat_i / dt = eta |psi|^2 S2_i + Lambda_i . psi_dot
                 ~ eta |psi_bar|^2 S2_i,

i.e. ``lambda_hat_i(t) ~ eta |psi_bar|^2 int_0^t S2_i``: integral action on S2 with
gain ``eta |psi_bar|^2`` (:func:`integral_action_check` measures how close).
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path

import numpy as np

from ...config import resolve_config
from ...plumbing._cli import command, output
from ...plumbing._io import atomic_savez, atomic_write_text, check_output, csv_text

__all__ = [
    "AXES",
    "activation_spread",
    "lambda_star_fraction",
    "eq55_fail_intervals",
    "eq55_shares",
    "bin_envelope",
    "moving_mean",
    "integral_action_check",
    "suggest_input_scale",
    "input_gain_range",
    "run_diagnostics",
]

AXES = ("x", "y", "theta")
UNITS = ("m/s²", "m/s²", "rad/s²")
VARIANTS = ("none", "error_scale")  # control.membership_scaling
CLAIM_METRICS = ("rmse_x", "rmse_y", "rmse_theta", "energy", "tv_x", "tv_y", "tv_theta")
MOVING_MEAN_S = 0.5  # window of the plotted moving mean of lambda_o, s


# ----------------------------------------------------------------------------- pure diagnostics
def activation_spread(psi) -> dict:
    """Spread of each rule activation over a run.

    Parameters
    ----------
    psi : array_like, shape (n, 7)
        Normalised firing strengths psi_l(t) (Eq 67), dimensionless.

    Returns
    -------
    dict
        ``spread`` (7,) = max_t psi_l - min_t psi_l; ``mean`` (7,); ``relative`` (7,) =
        spread / mean (inf where the mean is 0).
    """
    psi = np.asarray(psi, dtype=np.float64)
    if psi.ndim != 2 or psi.shape[1] != 7 or psi.shape[0] == 0:
        raise ValueError(f"psi must have shape (n >= 1, 7), got {psi.shape}")
    spread = psi.max(axis=0) - psi.min(axis=0)
    mean = psi.mean(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(mean > 0, spread / np.where(mean > 0, mean, 1.0), np.inf)
    return {"spread": spread, "mean": mean, "relative": rel}


def lambda_star_fraction(Lambda_T, Lambda_star) -> dict:
    """How far the adaptive parameters got towards Lambda* (Eq 38), per axis.

    Parameters
    ----------
    Lambda_T : array_like, shape (3, 7)
        Lambda_d at the end of the run (rows i = x, y, theta), m/s², m/s², rad/s².
    Lambda_star : array_like, shape (3, 7)
        The optimal parameters (``SimulationResult.Lambda_star``).

    Returns
    -------
    dict
        ``norm`` (3,) = ||Lambda_i(T)|| / ||Lambda*_i||; ``projection`` (3,) =
        Lambda_i(T) . Lambda*_i / ||Lambda*_i||^2 (1 = reached Lambda* along its
        direction, negative = went the other way).  NaN where Lambda*_i = 0.
    """
    L = np.asarray(Lambda_T, dtype=np.float64).reshape(3, 7)
    S = np.asarray(Lambda_star, dtype=np.float64).reshape(3, 7)
    ns = np.sqrt(_row_dot(S, S))
    ok = ns > 0
    safe = np.where(ok, ns, 1.0)
    norm = np.where(ok, np.sqrt(_row_dot(L, L)) / safe, np.nan)
    proj = np.where(ok, _row_dot(L, S) / safe**2, np.nan)
    return {"norm": norm, "projection": proj}


def _row_dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products ``sum_j a[i, j] b[i, j]``, summed left to right over ``j``.

    An explicit fixed-order sum of IEEE products instead of ``np.linalg.norm`` / ``@`` (BLAS picks its
    kernel, and so its summation order, by CPU): the same bits on every machine.

    Parameters
    ----------
    a, b : ndarray, shape (m, n)

    Returns
    -------
    ndarray, shape (m,)
    """
    out = np.zeros(a.shape[0])
    for j in range(a.shape[1]):
        out = out + a[:, j] * b[:, j]
    return out


def eq55_fail_intervals(t, lambda_o, lambda_hat, gamma, merge_gap: float = 0.0) -> list[dict]:
    """Intervals where the switching condition gamma_i > |lambda_o,i - lambda_hat_i| fails.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, increasing.
    lambda_o, lambda_hat : array_like, shape (n, 3)
        Lumped uncertainty (Eq 30) and its fuzzy estimate (Eq 32), m/s², m/s², rad/s²
        (``lambda_hat = 0`` for SM).
    gamma : array_like, shape (3,)
        Switching gains of Eq (44), same units.
    merge_gap : float
        Failing stretches separated by less than this many seconds are one interval
        (0: every maximal run of consecutive failing samples is its own interval).

    Returns
    -------
    list of dict
        Sorted by axis then time: ``axis`` ("x", "y", "theta"), ``t0``, ``t1`` (first and
        last failing sample, s), ``peak_excess`` = max (|lambda_o - lambda_hat| - gamma)
        over the interval, and ``n_fail`` (failing samples in it).
    """
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    lo = np.asarray(lambda_o, dtype=np.float64).reshape(t.size, 3)
    lh = np.asarray(lambda_hat, dtype=np.float64).reshape(t.size, 3)
    g = np.asarray(gamma, dtype=np.float64)
    if g.shape != (3,) or not (np.all(np.isfinite(g)) and np.all(g >= 0)):
        raise ValueError(f"gamma={g.tolist()!r} must be three finite numbers >= 0")
    if merge_gap < 0:
        raise ValueError(f"merge_gap={merge_gap!r} must be >= 0")
    excess = np.abs(lo - lh) - g[None, :]
    out = []
    for i, ax in enumerate(AXES):
        idx = np.flatnonzero(excess[:, i] >= 0.0)
        if idx.size == 0:
            continue
        # split between two failing samples that are not consecutive and (with merge_gap)
        # at least merge_gap apart
        split = np.diff(idx) > 1
        if merge_gap > 0:
            split &= (t[idx[1:]] - t[idx[:-1]]) >= merge_gap
        cut = np.flatnonzero(split)
        starts = np.r_[0, cut + 1]
        ends = np.r_[cut, idx.size - 1]
        for a, b in zip(starts, ends, strict=True):
            sel = idx[a : b + 1]
            out.append(
                {
                    "axis": ax,
                    "t0": float(t[sel[0]]),
                    "t1": float(t[sel[-1]]),
                    "peak_excess": float(excess[sel, i].max()),
                    "n_fail": int(sel.size),
                }
            )
    return out


def eq55_shares(gap, gamma, mask=None) -> np.ndarray:
    """Share of samples (n,) where gamma_i > gap_i, per axis (3,); ``mask`` selects samples."""
    gap = np.asarray(gap, dtype=np.float64)
    held = gap < np.asarray(gamma, dtype=np.float64).reshape(1, 3)
    if mask is not None:
        held = held[np.asarray(mask, dtype=bool)]
    return held.mean(axis=0) if held.shape[0] else np.full(3, np.nan)


def bin_envelope(x, every: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Min, max and mean of consecutive blocks of ``every`` samples of x (n, ...) (last block partial)."""
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[0]
    nb = -(-n // every)
    pad = nb * every - n
    if pad:
        x = np.concatenate([x, np.repeat(x[-1:], pad, axis=0)])
    blk = x.reshape(nb, every, *x.shape[1:])
    return blk.min(axis=1), blk.max(axis=1), blk.mean(axis=1)


def moving_mean(x, window: int) -> np.ndarray:
    """Centred moving mean of x (n, ...) over ``window`` samples (shrinking at the ends)."""
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[0]
    c = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(x, axis=0)])
    k = np.arange(n)
    lo = np.clip(k - window // 2, 0, n)
    hi = np.clip(k + (window - window // 2), 0, n)
    return (c[hi] - c[lo]) / (hi - lo).reshape((-1,) + (1,) * (x.ndim - 1))


def integral_action_check(t, S2, psi, lambda_hat, eta: float) -> dict:
    """Compare lambda_hat(t) with the integral action eta |psi_bar|^2 int S2 (module docstring).

    Returns ``gain`` eta |psi_bar|^2 (1/s², psi_bar the mean activation), ``integral`` (n, 3)
    and ``rel_error`` (3,) = max_t |lambda_hat - integral| / max_t |lambda_hat|.
    Lambda(0) = 0 is assumed (the kernel's initial condition).
    """
    t = np.asarray(t, dtype=np.float64)
    psi_bar = np.asarray(psi, dtype=np.float64).mean(axis=0)
    gain = float(eta) * float(_row_dot(psi_bar[None, :], psi_bar[None, :])[0])
    dt = np.diff(t, prepend=t[0])
    # left Riemann sum = the kernel's explicit Euler update (lambda_hat(t_n) uses S2 up to t_{n-1})
    S2 = np.asarray(S2, dtype=np.float64)
    integ = gain * np.concatenate([np.zeros((1, 3)), np.cumsum(S2[:-1] * dt[1:, None], axis=0)])
    lh = np.asarray(lambda_hat, dtype=np.float64)
    scale = np.abs(lh).max(axis=0)
    rel = np.abs(lh - integ).max(axis=0) / np.where(scale > 0, scale, 1.0)
    return {"gain": gain, "integral": integ, "rel_error": rel}


def suggest_input_scale(t, S1, S2, centres, transient_s: float) -> np.ndarray:
    """s_j = E_j / (3 c_j), E_j = max post-transient |e_j| (the rationale of membership_input_scale)."""
    after = np.asarray(t) >= transient_s
    e = np.concatenate([np.asarray(S1), np.asarray(S2)], axis=1)[after]
    return np.abs(e).max(axis=0) / (3.0 * np.abs(np.asarray(centres, dtype=np.float64)))


def input_gain_range(setup, theta) -> dict:
    """Realised input gain B(theta(t)) of a run's plant (:func:`afhsm.physics.controllers.input_gain`).

    Returns ``diag_min``, ``diag_max`` (3,) and ``offdiag_max`` (3,) = max_t sum_{j != i} |B_ij|.
    """
    from ...physics.controllers import input_gain

    B = input_gain(setup.nominal, setup.plant, np.asarray(theta), setup.spec.sigma)
    d = B[:, np.arange(3), np.arange(3)]
    off = np.abs(B).sum(axis=2) - np.abs(d)
    return {"diag_min": d.min(axis=0), "diag_max": d.max(axis=0), "offdiag_max": off.max(axis=0)}


# ----------------------------------------------------------------------------- runs
def scenario_order(cfg: dict) -> list[str]:
    """Scenario names in the paper's order (by ``first_figure``; scenario 1 first)."""
    sc = cfg["scenarios"]
    return sorted(sc, key=lambda k: (sc[k].get("first_figure") is None, sc[k].get("first_figure") or 0, k))


def _variant_config(cfg: dict, variant: str) -> dict:
    c = copy.deepcopy(cfg)
    c["control"]["membership_scaling"] = variant
    return c


def run_diagnostics(cfg: dict, out_dir=None) -> dict:
    """Full-rate runs and every diagnostic table (see the module docstring).

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The validated configuration (:func:`afhsm.config.resolve_config`).
    out_dir : path, optional
        Folder for ``{scenario}.npz`` (10 ms bins of the 1 kHz signals) for
        :func:`afhsm.study.estimator.figures.estimator_figure`; None writes nothing.

    Returns
    -------
    dict
        ``{"estimator": rows, "runs": rows, "rules": rows, "eq55": rows, "intervals": rows}``,
        each a list of dicts (the CSV tables of ``afhsm estimator run``).

    See Also
    --------
    eq55_fail_intervals, activation_spread, lambda_star_fraction : the diagnostics.

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold) instead of the paper's two:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> d = run_diagnostics(cfg)
    >>> {k: len(v) for k, v in d.items()}
    {'estimator': 6, 'runs': 3, 'rules': 14, 'eq55': 9, 'intervals': 5}
    >>> [(r["controller"], r["variant"], r["status"], round(r["rmse_x"], 4)) for r in d["runs"]]
    [('sm', 'none', 0, 0.0537), ('afhsm', 'none', 0, 0.0553), ('afhsm', 'error_scale', 0, 0.0543)]
    """
    from ...engine.setup import prepare
    from ...engine.simulate import simulate

    transient = float(cfg["metrics"]["transient_s"])
    merge = float(cfg["estimator"]["eq55_merge_gap_s"])
    every = int(cfg["simulation"]["record_every"])
    rows, runs, rules, eq55, intervals = [], [], [], [], []
    variants = {v: _variant_config(cfg, v) for v in ("none", "error_scale")}
    for sc in scenario_order(cfg):
        fig = {}
        # each variant's samples and a priori design, once (the membership scaling enters neither: lent)
        base = prepare(sc, variants["none"])
        prep = {v: base if v == "none" else prepare(sc, c, near=base) for v, c in variants.items()}
        for ctl, variant in (("sm", "none"), ("afhsm", "none"), ("afhsm", "error_scale")):
            label = "sm" if ctl == "sm" else f"afhsm/{variant}"
            r = simulate(sc, ctl, variants[variant], record="all", on_divergence="return", prepared=prep[variant])
            s, m = r.series, r.metrics
            t = s["t"]
            after = t >= transient
            gamma = np.array(r.setup.spec.gamma)
            run = {
                "scenario": sc,
                "controller": ctl,
                "variant": variant,
                "status": m["status"],
                "t_stop": m["t_stop"],
                **{k: m[k] for k in CLAIM_METRICS},
            }
            gap = np.abs(s["lambda_o"] - s["lambda_hat"])
            ia = None
            if ctl == "afhsm":
                ia = _afhsm_rows(sc, variant, r, after, transient, run, rules, rows)
            runs.append(run)
            _eq55_rows(sc, label, r, after, gamma, gap, every, merge, eq55, intervals)
            fig[label] = _figure_bins(r, gap, gamma, every, ia)
        if out_dir is not None:
            _write_figure_data(out_dir, sc, fig, intervals, every)
    return {"estimator": rows, "runs": runs, "rules": rules, "eq55": eq55, "intervals": intervals}


def _afhsm_rows(sc, variant, r, after, transient, run, rules, rows) -> dict:
    """An AFHSM run's diagnostics: its activation spread, Lambda* fraction, integral action and
    suggested input scale (added to ``run``), its rows of the rules and estimator tables (appended
    to ``rules`` and ``rows``); the integral action check returned (the figure draws it)."""
    s, m = r.series, r.metrics
    t = s["t"]
    sp = activation_spread(s["psi"])
    spa = activation_spread(s["psi"][after]) if after.any() else sp
    fr = lambda_star_fraction(s["Lambda_final"], s["Lambda_star"])
    ia = integral_action_check(t, s["S2"], s["psi"], s["lambda_hat"], r.setup.spec.eta)
    sug = suggest_input_scale(t, s["S1"], s["S2"], r.setup.spec.centres, transient)
    run.update(
        {
            "spread_max": float(sp["spread"].max()),
            "rel_spread_max": float(sp["relative"].max()),
            "spread_max_after_transient": float(spa["spread"].max()),
            "rel_spread_max_after_transient": float(spa["relative"].max()),
            "integral_gain": ia["gain"],
            **{f"suggested_scale_{j}": float(v) for j, v in enumerate(sug)},
        }
    )
    for l in range(7):
        rules.append(
            {
                "scenario": sc,
                "variant": variant,
                "rule": l + 1,
                "psi_mean": float(sp["mean"][l]),
                "psi_min": float(s["psi"][:, l].min()),
                "psi_max": float(s["psi"][:, l].max()),
                "spread": float(sp["spread"][l]),
                "relative_spread": float(sp["relative"][l]),
                "spread_after_transient": float(spa["spread"][l]),
            }
        )
    for i, ax in enumerate(AXES):
        rows.append(
            {
                "scenario": sc,
                "variant": variant,
                "axis": ax,
                "spread_max": run["spread_max"],
                "rel_spread_max": run["rel_spread_max"],
                "rel_spread_max_after_transient": run["rel_spread_max_after_transient"],
                "lambda_star": float(s["Lambda_star"][i, 0]),
                "lambda_hat_end": float(s["lambda_hat"][-1, i]),
                "Lambda_end_mean": float(s["Lambda_final"][i].mean()),
                "frac_Lambda_star_norm": float(fr["norm"][i]),
                "frac_Lambda_star_projection": float(fr["projection"][i]),
                # least-squares constant instead of the sup-norm Lambda*: the time mean
                "lambda_o_mean": float(s["lambda_o"][:, i].mean()),
                "frac_lambda_o_mean": float(s["lambda_hat"][-1, i] / s["lambda_o"][:, i].mean()),
                "integral_action_rel_error": float(ia["rel_error"][i]),
                **{k: m[k] for k in CLAIM_METRICS},
            }
        )
    return ia


def _eq55_rows(sc, label, r, after, gamma, gap, every, merge, eq55, intervals) -> None:
    """Eq (55) of one run, what the controller faces and e_d as the paper writes it: its rows of
    the eq55 table and its failure intervals (appended to ``eq55`` and ``intervals``)."""
    s = r.series
    t = s["t"]
    # Eq (55): what the controller faces, and e_d as the paper writes it
    B = input_gain_range(r.setup, t[::every] if t.size else t)
    held = eq55_shares(gap, gamma)
    held_after = eq55_shares(gap, gamma, after)
    held_ed = eq55_shares(np.abs(s["e_d"]), gamma)
    iv = eq55_fail_intervals(t, s["lambda_o"], s["lambda_hat"], gamma, merge_gap=merge)
    for i, ax in enumerate(AXES):
        eq55.append(
            {
                "scenario": sc,
                "controller": label,
                "axis": ax,
                "gamma": float(gamma[i]),
                "share_faced": float(held[i]),
                "share_faced_after_transient": float(held_after[i]),
                "share_e_d": float(held_ed[i]),
                "max_gap": float(gap[:, i].max()),
                "max_abs_e_d": float(np.abs(s["e_d"][:, i]).max()),
                "n_intervals": sum(1 for v in iv if v["axis"] == ax),
                "B_diag_min": float(B["diag_min"][i]),
                "B_diag_max": float(B["diag_max"][i]),
                "B_offdiag_max": float(B["offdiag_max"][i]),
                "sampling": "1 kHz (every step)",
            }
        )
    intervals += [{"scenario": sc, "controller": label, **v} for v in iv]


def _figure_bins(r, gap, gamma, every, ia) -> dict:
    """10 ms bins of one run's 1 kHz signals for the figure (``ia``: the integral action check of
    an AFHSM run, None for SM)."""
    s = r.series
    t = s["t"]
    # 10 ms bins of the 1 kHz signals for the figure
    lo_min, lo_max, _ = bin_envelope(s["lambda_o"], every)
    _, gap_max, _ = bin_envelope(gap, every)
    _, ed_max, _ = bin_envelope(np.abs(s["e_d"]), every)
    mov = moving_mean(s["lambda_o"], max(1, int(round(MOVING_MEAN_S / r.setup.dt))))[::every]
    return {
        "t": t[::every],
        "lambda_o_min": lo_min,
        "lambda_o_max": lo_max,
        "lambda_o_mov": mov,
        "lambda_hat": s["lambda_hat"][::every],
        "gap_max": gap_max,
        "e_d_max": ed_max,
        "gamma": gamma,
        "integral": (ia["integral"][::every] if ia is not None else np.zeros((0, 3))),
    }


def _write_figure_data(out_dir, sc, fig, intervals, every) -> None:
    """``{out_dir}/{sc}.npz``: the figure's binned signals per run and their metadata."""
    flat = {f"{lab.replace('/', '__')}__{k}": v for lab, d in fig.items() for k, v in d.items()}
    ivs = [v for v in intervals if v["scenario"] == sc]
    atomic_savez(
        Path(out_dir) / f"{sc}.npz",
        **flat,
        meta=np.array(
            json.dumps(
                {
                    "scenario": sc,
                    "labels": list(fig),
                    "every": every,
                    "moving_mean_s": MOVING_MEAN_S,
                    "intervals": ivs,
                }
            )
        ),
    )


def rows_to_csv(rows: list[dict], columns=None) -> str:
    return csv_text(rows, columns or None)


# ----------------------------------------------------------------------------- CLI
#: the tables of ``afhsm estimator run``: flag --out-<name> (attribute out_<name>) -> what it holds
TABLE_OUTPUTS = {
    "table": "the estimator table (results/estimator/estimator.csv)",
    "runs": "the full-rate runs' metrics",
    "rules": "the gain rules' table",
    "eq55": "the Eq (55) table",
    "intervals": "the Eq (55) failure intervals",
}


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm estimator run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm estimator run",
        description="Estimator diagnostics and Eq (55): full-rate runs; reads the config; writes the estimator tables, the Eq 55 tables and the figure data (one NPZ per scenario; `afhsm estimator figure` draws it).",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    output(ap, "--out", required=True, help="folder for {scenario}.npz (figure data)")
    for name, what in TABLE_OUTPUTS.items():
        output(ap, f"--out-{name}", required=True, help=f"output CSV: {what}")
    return ap


@command("afhsm estimator run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out, folder=True)  # every output before the runs, not after them
    for out in (args.out_table, args.out_runs, args.out_rules, args.out_eq55, args.out_intervals):
        check_output(out)
    cfg = resolve_config(args.config)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    res = run_diagnostics(cfg, args.out)
    atomic_write_text(args.out_table, rows_to_csv(res["estimator"]))
    atomic_write_text(args.out_runs, rows_to_csv(res["runs"]))
    atomic_write_text(args.out_rules, rows_to_csv(res["rules"]))
    atomic_write_text(args.out_eq55, rows_to_csv(res["eq55"]))
    atomic_write_text(
        args.out_intervals,
        rows_to_csv(res["intervals"], ["scenario", "controller", "axis", "t0", "t1", "peak_excess", "n_fail"]),
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
