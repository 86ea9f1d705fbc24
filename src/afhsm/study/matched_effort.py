"""Every controller at AFHSM's effort: ``results/tables/matched_effort.csv``.

    afhsm matched-effort run --config results/config.yaml --out results/tables/matched_effort.csv

Under the fair rule each controller's switching gain follows its own stability
condition, and AFHSM's comes out about half of SM's: AFHSM's lower effort may come
from that smaller gain rather than from its estimator.  This study removes the
difference in effort.  For every scenario, every baseline controller (SM,
boundary-layer SM ``sm_tanh``, super-twisting ``sta``, SM + integral action
``sm_int``) has its switching gain multiplied by one scale ``s`` until its effort
equals AFHSM's fair run's (:mod:`afhsm.physics.metrics`), in two ways:

* ``tau_rms``, per axis ``a``: only axis ``a``'s gain is scaled (the other axes keep
  their fair gains) until ``tau_rms_a`` equals AFHSM's.  (The per-axis energy
  ``energy_a = T tau_rms_a^2`` of a run of length T would give the same scale.)
* ``energy``: one scale on every axis' gain until the wheels' energy
  ``energy = sum_n |tau_wheel|^2 dt`` equals AFHSM's; each axis' errors are then
  read from that one run.

How a scale acts:

* SM, sm_tanh, sm_int: ``gamma_a -> s gamma_a`` (sm_tanh's layer follows gamma);
* sta: ``k2_a -> s k2_a``, ``k1_a -> sqrt(s) k1_a``, the super-twisting design for a
  bound ``s C`` (as the fronts sweep it, :mod:`afhsm.study.fronts.runs`).

The scale is found by bisection on ``log s`` (:func:`bisect_scale`): the bracket
starts at the fair gain (s = 1) and widens by a factor :data:`BRACKET_FACTOR` until the
effort crosses the target, then halves until the effort matches to the relative
tolerance :data:`RTOL`.  The tolerance is numerical only (how closely the effort is
matched, far below any difference the table is read for); it is not a modelling
choice.  The effort need not be monotone in the scale: bisection returns *a* crossing
inside the first bracket that holds one.  A case with no crossing in the widest bracket
(status ``no crossing``; ``reached_min`` / ``reached_max`` say which efforts the sweep
reached, so how far from AFHSM's it stays), an effort that jumps across the target
(``jump``), or a run that leaves its error bound (``diverged at scale s``) is reported
with empty numbers, never a guessed scale.

Rows of quantity ``fair`` give each controller at its own fair gains (scale 1, not
matched), for context.  Each row gives the scale, the errors on that axis (rmse, max, max after settling),
its peak torque and total variation, AFHSM's values of the same, and their ratios
(controller / AFHSM: above 1 means the controller does worse than AFHSM at equal effort).
"""

from __future__ import annotations

import argparse
import math
import sys

from ..config import resolve_config
from ..engine.setup import prepare
from ..engine.simulate import Setup, simulate
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output, csv_text

__all__ = [
    "CONTROLLERS",
    "QUANTITIES",
    "COMPARED",
    "COLUMNS",
    "bisect_scale",
    "overrides_at",
    "matched_rows",
    "main",
]

#: the baselines matched to AFHSM's effort
CONTROLLERS = ("sm", "sm_tanh", "sta", "sm_int")
#: matching quantity -> what is matched (:func:`_cases`)
QUANTITIES = {"tau_rms": "per axis: that axis' gain, that axis' torque rms", "energy": "one scale, wheel energy"}
AXES = ("x", "y", "theta")
#: per-axis metrics compared at the matched effort (prefixes)
COMPARED = ("rmse", "max", "maxss", "tau_peak", "tv")
#: numerical tolerances of the bisection: relative effort mismatch, bracket widening, limits
RTOL = 1e-4
BRACKET_FACTOR = 4.0
MAX_WIDEN = 10  # scales 4^-10 ~ 1e-6 to 4^10 ~ 1e6 of the fair gain
MAX_HALVINGS = 80

COLUMNS = (
    "scenario",
    "controller",
    "quantity",
    "matched_on",
    "axis",
    "status",
    "scale",
    "target",
    "achieved",
    "reached_min",
    "reached_max",
    "runs",
    *(f"{m}" for m in COMPARED),
    *(f"afhsm_{m}" for m in COMPARED),
    *(f"ratio_{m}" for m in COMPARED),
)


class _Diverged(Exception):
    """A run of the bisection left its error bound (its effort is not defined)."""


def bisect_scale(
    effort,
    target: float,
    *,
    rtol: float = RTOL,
    factor: float = BRACKET_FACTOR,
    max_widen: int = MAX_WIDEN,
    max_halvings: int = MAX_HALVINGS,
) -> dict:
    """A scale s > 0 with ``effort(s) = target`` to relative ``rtol``, by bisection on log s.

    Parameters
    ----------
    effort : callable
        ``effort(s) -> float``, the effort at scale s; may raise to say the run at s
        has no effort (its error left the bound).
    target : float
        The effort to match, > 0 and finite.
    rtol : float
        Relative tolerance on the effort, in (0, 1): numerical only.
    factor : float
        Bracket widening per step from s = 1, > 1.
    max_widen, max_halvings : int
        Limits of the widening and of the halving, >= 1.

    Returns
    -------
    dict
        ``status``: "matched"; "no crossing" (the effort stays on one side of the target
        at every scale tried, ``factor^-max_widen`` to ``factor^max_widen``; ``scale`` nan) or "jump" (the
        bracket shrank onto a jump of the effort across the target; ``scale`` the jump's
        place, no effort matched).  ``achieved`` the effort at the scale (nan unless
        matched), ``runs`` the calls of ``effort``.

    Raises
    ------
    ValueError
        A target, tolerance, factor or limit out of range (named with its value).
    """
    target = float(target)
    if not (math.isfinite(target) and target > 0):
        raise ValueError(f"target effort {target!r} must be finite and > 0")
    if not (0 < rtol < 1):
        raise ValueError(f"rtol={rtol!r} must lie in (0, 1)")
    if not (math.isfinite(factor) and factor > 1):
        raise ValueError(f"factor={factor!r} must be finite and > 1")
    if int(max_widen) < 1 or int(max_halvings) < 1:
        raise ValueError(f"max_widen={max_widen!r} and max_halvings={max_halvings!r} must be >= 1")
    runs = 0

    def f(s):
        nonlocal runs
        runs += 1
        v = float(effort(s))
        if not math.isfinite(v):
            raise ValueError(f"effort({s!r}) = {v!r} is not finite")
        return v - target

    def done(s, v):
        return {"status": "matched", "scale": s, "achieved": v + target, "runs": runs}

    f1 = f(1.0)
    if abs(f1) <= rtol * target:
        return done(1.0, f1)
    # widen first towards the side where the effort should cross (down if too high, up if
    # too low), then, the effort need not be monotone, towards the other side
    bracket = None
    for step in (1.0 / factor, factor) if f1 > 0 else (factor, 1.0 / factor):
        lo, flo = 1.0, f1
        for _ in range(int(max_widen)):
            hi = lo * step
            fhi = f(hi)
            if abs(fhi) <= rtol * target:
                return done(hi, fhi)
            if (fhi > 0) != (flo > 0):
                bracket = (lo, flo, hi)
                break
            lo, flo = hi, fhi
        if bracket is not None:
            break
    if bracket is None:  # the effort stays on one side of the target over the whole range
        return {"status": "no crossing", "scale": math.nan, "achieved": math.nan, "runs": runs}
    a, fa, b = bracket
    for _ in range(int(max_halvings)):
        m = math.sqrt(a * b)  # bisection of log s
        fm = f(m)
        if abs(fm) <= rtol * target:
            return done(m, fm)
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
        else:
            b = m
    # the bracket shrank onto a point where the effort jumps across the target
    return {"status": "jump", "scale": math.sqrt(a * b), "achieved": math.nan, "runs": runs}


def overrides_at(controller: str, gains: dict, axes, scale: float) -> dict:
    """``simulate`` overrides of ``controller`` with the switching gain of ``axes`` times ``scale``."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller {controller!r}; expected one of {CONTROLLERS}")
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"scale={scale!r} must be finite and > 0")
    if controller == "sta":
        k1, k2 = [float(v) for v in gains["sta_k1"]], [float(v) for v in gains["sta_k2"]]
        for a in axes:
            k1[a] *= math.sqrt(scale)
            k2[a] *= scale
        return {"sta_k1": k1, "sta_k2": k2}
    g = [float(v) for v in gains[controller]]
    for a in axes:
        g[a] *= scale
    return {"gamma": g}


def _cases(quantity: str):
    """``(matched metric, scaled axes, reported axes)`` of one matching quantity."""
    if quantity == "tau_rms":  # per axis: that axis' gain, that axis' torque rms
        return [(f"tau_rms_{ax}", (i,), (ax,)) for i, ax in enumerate(AXES)]
    return [("energy", (0, 1, 2), AXES)]  # the wheels' energy: one scale on every axis


def matched_rows(cfg, scenarios=None, controllers=CONTROLLERS, quantities=tuple(QUANTITIES)) -> list[dict]:
    """Rows of ``matched_effort.csv`` (:data:`COLUMNS`); see the module docstring.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The configuration (:func:`afhsm.config.resolve_config`).
    scenarios : sequence of str, optional
        Default: every scenario of the configuration.
    controllers, quantities : sequence of str
        Subsets of :data:`CONTROLLERS` and :data:`QUANTITIES`.

    Returns
    -------
    list of dict
        Per scenario x controller x axis: a ``fair`` row (the controller at its own fair
        gains, not matched) and one per quantity, with ``status``, the gain ``scale`` found,
        the bisection's ``runs``, each compared metric, AFHSM's and their ratio (columns of
        :data:`COLUMNS`).

    Raises
    ------
    ValueError
        An unknown scenario, controller or quantity (named).

    See Also
    --------
    bisect_scale : the search for the matching scale.

    Examples
    --------
    SM matched to AFHSM's wheel energy on one 12 s L-shaped scenario (then the 10 s hold):

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> rows = matched_rows(cfg, controllers=("sm",), quantities=("energy",))
    >>> [(r["quantity"], r["axis"], r["status"], round(r["scale"], 4), r["runs"]) for r in rows][2:4]
    [('fair', 'theta', 'fair gains, not matched', 1.0, 1), ('energy', 'x', 'matched', 0.5531, 13)]
    >>> round(rows[3]["ratio_rmse"], 4)
    1.0224
    """
    cfg = resolve_config(cfg)
    scenarios = list(cfg["scenarios"]) if scenarios is None else list(scenarios)
    for name, given, allowed in (("controller", controllers, CONTROLLERS), ("quantity", quantities, QUANTITIES)):
        bad = [v for v in given if v not in allowed]
        if bad:
            raise ValueError(f"unknown {name}(s) {bad}; expected among {list(allowed)}")
    bad = [sc for sc in scenarios if sc not in cfg["scenarios"]]
    if bad:
        raise ValueError(f"unknown scenario(s) {bad}; expected among {sorted(cfg['scenarios'])}")
    rows = []
    for sc in scenarios:
        prep = prepare(sc, cfg)  # once for every run of the scenario (each bisection's too)
        ref = simulate(sc, "afhsm", cfg, record=None, prepared=prep).metrics
        for ctl in controllers:
            gains = Setup.build(sc, ctl, cfg, prepared=prep).gains
            # context: the controller at its own fair gains (scale 1), not matched
            fair = simulate(sc, ctl, cfg, record=None, on_divergence="return", prepared=prep).metrics
            for ax in AXES:
                row = {"scenario": sc, "controller": ctl, "quantity": "fair", "matched_on": "", "axis": ax}
                row.update(status="fair gains, not matched", scale=1.0, runs=1)
                for p in COMPARED:
                    a, v = float(ref[f"{p}_{ax}"]), float(fair[f"{p}_{ax}"])
                    row[p], row[f"afhsm_{p}"], row[f"ratio_{p}"] = v, a, (v / a if a != 0 else math.nan)
                rows.append(row)
            for q in quantities:
                for key, scaled, shown in _cases(q):
                    cache = {}

                    def run(s, sc=sc, ctl=ctl, gains=gains, scaled=scaled, cache=cache, prep=prep):
                        ov = overrides_at(ctl, gains, scaled, s)
                        m = simulate(sc, ctl, cfg, record=None, on_divergence="return", prepared=prep, **ov).metrics
                        if m["status"] != 0:
                            raise _Diverged(s)
                        cache[s] = m
                        return m

                    base = {"scenario": sc, "controller": ctl, "quantity": q, "matched_on": key, "target": ref[key]}
                    try:
                        res = bisect_scale(lambda s, key=key, run=run: run(s)[key], ref[key])
                        base.update(
                            status=res["status"], scale=res["scale"], achieved=res["achieved"], runs=res["runs"]
                        )
                    except _Diverged as exc:
                        base.update(status=f"diverged at scale {float(exc.args[0]):.6g}", scale=math.nan)
                        base.update(achieved=math.nan, runs=len(cache) + 1)
                    reached = [float(m[key]) for m in cache.values()]
                    base["reached_min"] = min(reached) if reached else math.nan
                    base["reached_max"] = max(reached) if reached else math.nan
                    m = cache.get(base["scale"]) if base["status"] == "matched" else None
                    for ax in shown:
                        row = dict(base, axis=ax)
                        for p in COMPARED:
                            mk = f"{p}_{ax}"
                            a = float(ref[mk])
                            v = float(m[mk]) if m is not None else math.nan
                            row[p], row[f"afhsm_{p}"] = v, a
                            row[f"ratio_{p}"] = v / a if (m is not None and a != 0) else math.nan
                        rows.append(row)
    return rows


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm matched-effort run --config C --out OUT [--scenario S ...]``."""
    ap = argparse.ArgumentParser(prog="afhsm matched-effort run", description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    output(ap, "--out", required=True, help="output CSV (results/tables/matched_effort.csv)")
    ap.add_argument("--scenario", action="append", default=None, help="scenario (repeatable; default all)")
    return ap


@command("afhsm matched-effort run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)
    rows = matched_rows(args.config, args.scenario)
    atomic_write_text(args.out, csv_text(rows, COLUMNS))
    print(f"{len(rows)} rows -> {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
