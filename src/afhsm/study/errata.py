"""Numeric evidence for every deviation from the printed equations.

    afhsm errata run --config results/config.yaml --out results/tables/errata.json

Each entry runs the printed variant next to the derived one, in the paper's
setting unless stated, and records what happened.  The errata notebook
(``notebooks/errata.py``) shows the same cases as figures.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from dataclasses import replace

import numpy as np

from ..config import default_robot, resolve_config
from ..engine.setup import prepare
from ..engine.simulate import simulate
from ..numerics import detmath
from ..physics.model import (
    derived_constants,
    forward_dynamics,
    inertia_matrix,
    inertia_offdiag,
    input_matrix,
    solve_inertia,
)
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output

__all__ = ["evidence"]

SCENARIO = "convex"


def _run_summary(res) -> dict:
    m = res.metrics
    out = {
        "status": "finished" if m["status"] == 0 else "diverged",
        "t_stop_s": round(m["t_stop"], 3),
        "max_pos_m": float(m["max_pos"]),
        "V_end_over_V0": float(res.V[-1] / res.V[0]),
    }
    return out


def _variant(cfg, prep: dict, **override) -> dict:
    """The AFHSM run of every scenario with a printed variant (derived if no override); ``prep``: each
    scenario's :func:`~afhsm.engine.setup.prepare` of ``cfg``."""
    return {
        sc: _run_summary(simulate(sc, "afhsm", cfg, record=10, on_divergence="return", prepared=prep[sc], **override))
        for sc in cfg["scenarios"]
    }


def eq31_forms(res) -> tuple[np.ndarray, np.ndarray]:
    """Eq (31) evaluated along a recorded run: (corrected, printed), each (n, 3).

    corrected: -sigma/(1+sigma) tau_w + Delta tau + I^-1 delta;  printed: the same
    without the factor tau_w.  With exact parameters and no friction the realised
    ``res.lambda_o`` equals the corrected form.
    """
    s = res.setup
    sig = s.spec.sigma
    delta = s.dist[0] + s.dist[1] * detmath.vsin(s.dist[2] * res.t[:, None] + s.dist[3])
    q = derived_constants(s.plant.as_array())
    a, b = inertia_offdiag(q, detmath.vsin(res.w[:, 2]), detmath.vcos(res.w[:, 2]))
    lam = np.column_stack(solve_inertia(q, a, b, delta[:, 0], delta[:, 1], delta[:, 2]))  # I^-1 delta, Eq (3)
    return -sig / (1 + sig) * res.tau_w + res.delta_tau + lam, -sig / (1 + sig) + res.delta_tau + lam


def eq31_config(cfg) -> dict:
    """The configuration in which Eq (31) is exact: no parametric uncertainty, no friction."""
    c = copy.deepcopy(cfg)
    c["uncertainty"] = 0.0
    c["friction"]["f"] = [0.0] * 4
    return c


def _eq31(cfg, scenario) -> dict:
    """Realised lambda_o against Eq (31) corrected and as printed (exact model, no friction)."""
    r = simulate(scenario, "sm", eq31_config(cfg), record=10)
    corrected, printed = eq31_forms(r)
    return {
        "max_residual_corrected": float(np.abs(corrected - r.lambda_o).max()),
        "max_residual_printed": float(np.abs(printed - r.lambda_o).max()),
        "max_abs_lambda_o": float(np.abs(r.lambda_o).max()),
    }


def _eq7(cfg, scenario, prepared=None) -> dict:
    """Power of the friction term along the derived run, with wheel speeds from w_dot or w."""
    r = simulate(scenario, "afhsm", cfg, record=10, prepared=prepared)
    s = r.setup
    f = s.friction
    eps = float(cfg["friction"]["smoothing_speed"])
    p = {"velocity": [], "eq7_printed": []}
    for w, wd in zip(r.w[::5], r.w_dot[::5], strict=True):
        a0 = forward_dynamics(s.plant, w, wd, np.zeros(4))
        I = inertia_matrix(s.plant, w[2])
        for mode in p:
            af = forward_dynamics(s.plant, w, wd, np.zeros(4), friction=f, smoothing_speed=eps, wheel_speed=mode)
            p[mode].append(_power(wd, I, af - a0))
    out = {}
    for mode, vals in p.items():
        v = np.array(vals)
        out[mode] = {
            "fraction_of_samples_injecting_power": float(np.mean(v > 1e-9)),
            "max_friction_power_W": float(v.max()),
        }
    return out


def _power(wd, inertia, da) -> float:
    """``wd @ inertia @ da`` summed in a fixed order (no BLAS: its kernels differ by CPU)."""
    n = len(wd)
    row = [sum(float(wd[i]) * float(inertia[i, j]) for i in range(n)) for j in range(n)]
    return sum(row[j] * float(da[j]) for j in range(n))


#: sweeps of the one-sided Jacobi SVD: convergence is quadratic, and 3 columns converge to the last
#: bit in 3-4 sweeps; a fixed count keeps the operation sequence (and so the bits) independent of data
_JACOBI_SWEEPS = 12


def _singular_values(a) -> list[float]:
    """Singular values of a small matrix, descending, by a fixed-sweep one-sided Jacobi (Hestenes).

    ``np.linalg.svd`` calls LAPACK, whose kernels (and so last bits) depend on the CPU.  Here each
    pair of columns ``(p, q)`` is rotated in cyclic order until orthogonal, ``t = sign(z) / (|z| +
    sqrt(1 + z^2))`` with ``z = (|a_q|^2 - |a_p|^2) / (2 a_p . a_q)``, ``c = 1 / sqrt(1 + t^2)``,
    ``s = c t`` (IEEE ``+ - * /`` and ``sqrt`` only, every sum in a fixed order), for
    :data:`_JACOBI_SWEEPS` sweeps; the singular values are then the column norms.  One-sided Jacobi
    is accurate to a few ulps relative to the largest singular value (``tests/test_errata_svd.py``
    compares with NumPy).

    Parameters
    ----------
    a : array_like, shape (m, n)

    Returns
    -------
    list of float
        The ``min(m, n)`` singular values, largest first.
    """
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"_singular_values: need a non-empty 2-D matrix, got shape {a.shape}")
    if a.shape[0] < a.shape[1]:
        a = a.T
    m, n = a.shape
    cols = [[float(a[i, j]) for i in range(m)] for j in range(n)]

    def dot(u, v):
        acc = 0.0
        for i in range(m):
            acc = acc + u[i] * v[i]
        return acc

    for _ in range(_JACOBI_SWEEPS):
        for p in range(n - 1):
            for q in range(p + 1, n):
                g = dot(cols[p], cols[q])
                if g == 0.0:
                    continue
                z = (dot(cols[q], cols[q]) - dot(cols[p], cols[p])) / (2.0 * g)
                # |z| > 1e150: z^2 would overflow, and t = 1/(2z) to the last bit there
                t = 0.5 / z if abs(z) > 1e150 else math.copysign(1.0, z) / (abs(z) + math.sqrt(1.0 + z * z))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                up, uq = cols[p], cols[q]
                cols[p] = [c * up[i] - s * uq[i] for i in range(m)]
                cols[q] = [s * up[i] + c * uq[i] for i in range(m)]
    return sorted((math.sqrt(dot(u, u)) for u in cols), reverse=True)


def _psi45() -> dict:
    p = default_robot()
    T = input_matrix(p, 0.3)
    sv_ok = _singular_values(T)
    try:
        replace(p, psi=math.pi / 4)
        rejected = False
    except ValueError:
        rejected = True
    # what T would be at psi = 45 deg: third column sqrt(2) d sin(0) = 0
    T45 = T.copy()
    T45[:, 2] = 0.0
    return {
        "singular_values_psi0": sv_ok,
        "singular_values_psi45": _singular_values(T45),
        "psi45_rejected": rejected,
    }


def evidence(cfg=None, scenario: str = SCENARIO) -> list[dict]:
    """The errata list with its numeric evidence (see module docstring).

    Parameters
    ----------
    cfg : ValidatedConfig, dict, path or None
        As :func:`afhsm.config.resolve_config`; None is the default configuration.
    scenario : str
        The scenario whose runs give the evidence.

    Returns
    -------
    list of dict
        One entry per erratum: ``id``, ``equation``, ``printed``, ``used``, ``why`` and
        ``evidence`` (the metrics of the printed and the derived variant).

    See Also
    --------
    afhsm.simulate : runs each variant.

    Examples
    --------
    On one 12 s L-shaped scenario (then the 10 s hold) instead of the paper's convex path; the
    printed surface of Eq (26) diverges:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> ev = evidence(cfg, "short")
    >>> [e["id"] for e in ev]
    ['eq26_surface', 'eq45_eq53_sign', 'eq31_factor', 'eq7_positions', 'psi_degenerate']
    >>> surface = ev[0]["evidence"]
    >>> surface["derived"]["short"]["status"], surface["printed"]["short"]["status"], surface["printed"]["short"]["t_stop_s"]
    ('finished', 'diverged', 6.19)
    """
    cfg = resolve_config(cfg)
    prep = {sc: prepare(sc, cfg) for sc in cfg["scenarios"]}  # once for the derived and printed runs of each
    derived = _variant(cfg, prep)
    eq31 = _eq31(cfg, scenario)
    eq7 = _eq7(cfg, scenario, prep.get(scenario))
    return [
        {
            "id": "eq26_surface",
            "equation": "Eq (26) vs Eqs (48)-(50)",
            "printed": "S2 = S1_dot - S1",
            "used": "S2 = S1_dot + S1",
            "why": "Eqs (48)-(50) differentiate S2 = S1_dot + S1; on S2 = S1_dot - S1 = 0 the error obeys "
            "e1_dot = +e1 and grows exponentially.",
            "evidence": {"derived": derived, "printed": _variant(cfg, prep, surface="eq26")},
        },
        {
            "id": "eq45_eq53_sign",
            "equation": "Eq (45) and update law Eq (53)",
            "printed": "e2_dot = ... + psi_d Lambda_tilde;  Lambda_dot = -2 psi_d' S2",
            "used": "e2_dot = ... - psi_d Lambda_tilde;  Lambda_dot = +eta psi_d' S2",
            "why": "Substituting Eq (44) into Eq (43) with Eqs (40)-(41) gives -psi_d Lambda_tilde; with the "
            "printed update law the estimate moves away from the disturbance (positive feedback).",
            "evidence": {"derived": derived, "printed": _variant(cfg, prep, adaptation="eq53")},
        },
        {
            "id": "eq31_factor",
            "equation": "Eq (31)",
            "printed": "lambda_o = -sigma/(1+sigma) + Delta tau + lambda",
            "used": "lambda_o = -sigma/(1+sigma) tau_w + Delta tau + lambda",
            "why": "From Eqs (17), (28), (29): tau_bar_s = tau_w/(1+sigma) + Delta tau, so the missing part of "
            "tau_w is -sigma/(1+sigma) tau_w; the printed term is dimensionally inconsistent.",
            "evidence": eq31,
        },
        {
            "id": "eq7_positions",
            "equation": "Eq (7)",
            "printed": "zeta_dot = -1/r A R(theta) w  (positions)",
            "used": "zeta_dot = -1/r A R(theta) w_dot = T(w) w_dot / r  (velocities)",
            "why": "Wheel speeds are velocities; with positions the friction direction F of Eq (6) is unrelated "
            "to the motion and friction injects energy.",
            "evidence": eq7,
        },
        {
            "id": "psi_degenerate",
            "equation": "Eqs (3), (5), (7); Table 2",
            "printed": "psi not given (rollers 'at a 45 deg angle', Sec 2)",
            "used": "psi = 0 (config robot.psi_deg)",
            "why": "At psi = 45 deg the third column -sqrt(2) d sin(pi/4 - psi) of T(w) vanishes: T has rank 2 "
            "and no wheel torque can turn the robot.",
            "evidence": _psi45(),
        },
    ]


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm errata run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm errata run",
        description="Reads the config; runs each printed variant of the equations; writes the numeric evidence of every erratum (JSON).",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    output(ap, "--out", required=True, help="output JSON (results/tables/errata.json)")
    ap.add_argument("--scenario", default=SCENARIO)
    return ap


@command("afhsm errata run")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the runs, not after them
    cfg = resolve_config(args.config)
    if args.scenario not in cfg["scenarios"]:  # before any run
        raise ValueError(
            f"--scenario {args.scenario!r} is not a scenario of the config ({', '.join(cfg['scenarios'])})"
        )
    ev = evidence(cfg, args.scenario)
    atomic_write_text(args.out, json.dumps(ev, indent=2, sort_keys=True) + "\n")
    for e in ev:
        print(e["id"], json.dumps(e["evidence"])[:160])
    return 0


if __name__ == "__main__":
    sys.exit(main())
