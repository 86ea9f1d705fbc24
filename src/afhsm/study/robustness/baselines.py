"""The stronger baselines and the saturation stress: the paper's setting's harness, other controllers
or tighter wheel-torque limits (``afhsm robustness baselines | saturation``, :mod:`afhsm.study.robustness.runs`)."""

from __future__ import annotations

import copy

import numpy as np

from ...engine.setup import prepare
from ...engine.simulate import Setup, simulate

BASELINE_COLUMNS = (
    "rmse_x",
    "rmse_y",
    "rmse_theta",
    "maxss_pos",
    "tau_rms_x",
    "tau_rms_theta",
    "tau_peak_x",
    "energy",
    "tv_x",
    "sat_frac",
)


def baselines(cfg: dict) -> list[dict]:
    """The paper's two controllers and the stronger baselines, same harness, paper setting.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The configuration (its ``robustness.baselines``).

    Returns
    -------
    list of dict
        Per scenario and controller: ``scenario``, ``controller``, ``status`` (0 = ran to
        the end) and the metrics of ``BASELINE_COLUMNS`` (units of :mod:`afhsm.physics.metrics`).

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold): the boundary layer removes nearly all of
    the sign() law's chattering (total variation ``tv_x``, N) at SM's error; computed torque,
    without a robust term, chatters little at more than twice the error:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> [(r["controller"], r["status"], round(r["rmse_x"], 4), round(r["tv_x"])) for r in baselines(cfg)]
    [('sm', 0, 0.0537, 66648), ('afhsm', 0, 0.0553, 28347), ('sm_tanh', 0, 0.0537, 21),
     ('sta', 0, 0.048, 701), ('ct_lqr', 0, 0.1248, 17)]
    """
    out = []
    for sc in cfg["scenarios"]:
        p = prepare(sc, cfg)  # once for every controller of the scenario
        for ctl in ("sm", "afhsm", *cfg["robustness"]["baselines"]):
            r = simulate(sc, ctl, cfg, record=None, on_divergence="return", prepared=p)
            out.append(
                {
                    "scenario": sc,
                    "controller": ctl,
                    "status": r.metrics["status"],
                    **{k: r.metrics[k] for k in BASELINE_COLUMNS},
                }
            )
    return out


def saturation_stress(cfg: dict) -> list[dict]:
    """Tighter wheel-torque limits: SM, AFHSM and AFHSM with each anti-windup option.

    Parameters
    ----------
    cfg : ValidatedConfig or dict
        The configuration (its ``robustness.saturation.tau_limits``, N m).

    Returns
    -------
    list of dict
        Per scenario, limit and variant (``sm``, ``afhsm``, ``afhsm+projection``,
        ``afhsm+freeze``): ``tau_wheel_max`` (N m), ``projection_bound``, ``status``
        ("finished" or "diverged"), ``t_stop`` (s), ``rmse_pos``, ``maxss_pos`` (m),
        ``rmse_theta`` (rad), ``sat_frac``, ``energy`` and ``max_abs_Lambda``.

    Examples
    --------
    One 12 s L-shaped scenario (then the 10 s hold) at a 0.1 N m limit:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> cfg["robustness"]["saturation"]["tau_limits"] = [0.1]
    >>> [(r["variant"], r["status"], round(r["sat_frac"], 3)) for r in saturation_stress(cfg)]
    [('sm', 'finished', 0.644), ('afhsm', 'finished', 0.009), ('afhsm+projection', 'finished', 0.009),
     ('afhsm+freeze', 'finished', 0.009)]
    """
    out = []
    for sc in cfg["scenarios"]:
        p = prepare(sc, cfg)
        proj = float(Setup.build(sc, "afhsm", cfg, prepared=p).gains["projection_suggested"])
        variants = (
            ("sm", "sm", {}),
            ("afhsm", "afhsm", {}),
            ("afhsm+projection", "afhsm", {"projection": proj}),
            ("afhsm+freeze", "afhsm", {"freeze_on_saturation": True}),
        )
        for tmax in cfg["robustness"]["saturation"]["tau_limits"]:
            c = copy.deepcopy(cfg)
            c["control"]["tau_wheel_max"] = float(tmax)
            pc = prepare(sc, c, near=p)  # the samples lent; the pass sees the limit
            for label, ctl, kw in variants:
                r = simulate(sc, ctl, c, record=None, on_divergence="return", prepared=pc, **kw)
                m = r.metrics
                out.append(
                    {
                        "scenario": sc,
                        "tau_wheel_max": float(tmax),
                        "variant": label,
                        "projection_bound": proj if "projection" in kw else 0.0,
                        "status": "diverged" if m["status"] else "finished",
                        "t_stop": m["t_stop"],
                        "rmse_pos": m["rmse_pos"],
                        "maxss_pos": m["maxss_pos"],
                        "rmse_theta": m["rmse_theta"],
                        "sat_frac": m["sat_frac"],
                        "energy": m["energy"],
                        "max_abs_Lambda": float(np.abs(r.series["Lambda_final"]).max()),
                    }
                )
    return out
