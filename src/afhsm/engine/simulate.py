"""Closed-loop simulation: ``afhsm.simulate(scenario, controller, config=None)``.

A :class:`Setup` turns a validated configuration, a scenario name and a
controller name into the arrays the compiled kernel (:mod:`afhsm.engine._kernel`)
needs: nominal and true parameters, the desired trajectory sampled at the
control instants, the disturbance, and a :class:`~afhsm.physics.controllers.ControllerSpec`
whose switching gain comes from :func:`~afhsm.engine.design.design_switching_gains`.
The baselines "sm_tanh", "sta", "ct_lqr" and "sm_int" get their documented gains the same
way (:mod:`afhsm.engine.design`: boundary layer, super-twisting gains, LQR gain, integral gain);
every designed number is in ``Setup.gains``.

The setup is :mod:`afhsm.engine.setup`, the runs without a record (:func:`run_metrics`,
:func:`simulate_batch`) are :mod:`afhsm.engine.batch`; this module runs one robot with a record
(:func:`simulate`, :class:`SimulationResult`) and re-exports both.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..config import config_hash
from ..physics.controllers import ControllerSpec
from ..physics.metrics import accumulated, finalize
from ..plumbing._io import atomic_savez
from . import _kernel as K
from .batch import BatchArgs, BatchResult, batch_args, noise_generators, run_metrics, simulate_batch
from .setup import LQR_OVERRIDES, SPEC_OVERRIDES, KernelInputs, Setup

__all__ = [
    "Setup",
    "SimulationResult",
    "BatchResult",
    "SimulationDiverged",
    "simulate",
    "simulate_batch",
    "run_metrics",
]
# the names of setup.py and batch.py that importers read from here
__all__ += ["KernelInputs", "SPEC_OVERRIDES", "LQR_OVERRIDES"]
__all__ += ["BatchArgs", "batch_args", "noise_generators"]


class SimulationDiverged(RuntimeError):
    """A run whose state became non-finite or whose tracking error left its bound."""


def record_stride(record, default: int) -> int:
    """Every how many control steps a run records: 0 for ``None``/``False`` (no record),
    ``default`` (the config's ``simulation.record_every``) for ``"config"``/``True``, 1 for
    ``"all"``, else ``record`` itself (a positive int); ``ValueError`` for anything else.

    Examples
    --------
    >>> [record_stride(r, 10) for r in (None, "config", "all", 5)]
    [0, 10, 1, 5]
    >>> record_stride(0, 10)
    Traceback (most recent call last):
    ...
    ValueError: record=0; expected 'all', 'config', a positive int or None
    """
    if record is None or record is False:
        return 0
    if record is True or record == "config":
        return default
    if record == "all":
        return 1
    if isinstance(record, (int, np.integer)) and not isinstance(record, bool) and record >= 1:
        return int(record)
    raise ValueError(f"record={record!r}; expected 'all', 'config', a positive int or None")


@dataclass
class SimulationResult:
    """Time series and metrics of one closed-loop run (what :func:`simulate` returns).

    Arrays (n = recorded samples): ``t (n,)`` s; ``w, w_dot, w_d, w_d_dot (n, 3)``;
    ``tau (n, 3)`` generalised force applied (N, N, N m); ``tau_wheel (n, 4)`` N m;
    ``zeta_dot (n, 4)`` wheel speeds, rad/s;
    ``S1, S2, lambda_hat, lambda_o, tau_w, delta_tau (n, 3)``; ``psi (n, 7)``;
    ``Lambda (n, 3, 7)``; ``saturated (n,)``; ``sta_v (n, 3)`` the super-twisting
    integrator v ("sta"), the integral of S2 ("sm_int"; zeros otherwise); ``V (n,)`` of Eq (46) and ``e_d (n, 3)``
    (Eq 40) with Lambda* of Eq (38) over constant-output parameters (see :func:`add_lyapunov`).

    Attributes
    ----------
    setup : Setup
        The run's setup (configuration, plant, gains).
    metrics : dict
        Every name of :data:`afhsm.physics.metrics.METRIC_NAMES` (units there), ``status`` (0 = ran
        to the end) and ``t_stop`` (s).
    series : dict of str to ndarray
        The arrays above, each also an attribute (``result.tau``), plus ``Lambda_final``
        (3, 7) and, with a record, ``Lambda_star`` (3, 7).
    scenario, controller : str
        ``setup.scenario`` and ``setup.controller``.

    See Also
    --------
    simulate : makes it.
    BatchResult : the metrics of many plants, without series.

    Examples
    --------
    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> r = afhsm.simulate("short", "afhsm", cfg)
    >>> r.scenario, r.controller, r.t[:3].tolist(), r.psi.shape, r.V.shape, r.saturated.dtype
    ('short', 'afhsm', [0.0, 0.01, 0.02], (2200, 7), (2200,), dtype('bool'))
    >>> m = r.meta()
    >>> m["dt"], m["t_final"], [round(g, 4) for g in m["gamma"]]
    (0.001, 22.0, [0.2965, 0.3808, 1.6584])
    """

    setup: Setup
    metrics: dict
    series: dict

    def __getattr__(self, name):
        series = self.__dict__.get("series", {})
        if name in series:
            return series[name]
        raise AttributeError(name)

    @property
    def scenario(self):
        return self.setup.scenario

    @property
    def controller(self):
        return self.setup.controller

    def meta(self) -> dict:
        """The run's settings as JSON-ready values: scenario, controller, ``dt`` (s), the
        trajectory's ``duration``, ``hold_s`` and ``t_final`` (s), the controller's gains and
        options, ``plant`` and ``nominal`` (Table 2 names, SI units), the a priori bounds
        ``lambda_o_sup`` and ``e_d_sup`` (m/s^2, m/s^2, rad/s^2) and ``config_hash``; a
        baseline's own settings too."""
        s = self.setup
        return {
            "scenario": s.scenario,
            "controller": s.controller,
            "dt": s.dt,
            "duration": s.trajectory.duration,
            "hold_s": s.trajectory.hold_s,
            "t_final": s.trajectory.t_final,
            "gamma": list(s.spec.gamma),
            "eta": s.spec.eta,
            "sigma": s.spec.sigma,
            "tau_wheel_max": s.spec.tau_wheel_max,
            "surface": s.spec.surface,
            "adaptation": s.spec.adaptation,
            "plant": s.plant.to_dict(),
            "nominal": s.nominal.to_dict(),
            "lambda_o_sup": s.gains["lambda_o_sup"].tolist(),
            "e_d_sup": s.gains["e_d_sup"].tolist(),
            "config_hash": config_hash(s.config),
            **self._extra_meta(),
        }

    def _extra_meta(self) -> dict:
        """Settings of the baselines and anti-windup options (absent for the defaults)."""
        sp, out = self.setup.spec, {}
        if sp.name == "sm_tanh" or sp.boundary_layer != 0.0:
            out["boundary_layer"] = np.broadcast_to(np.asarray(sp.boundary_layer, float), (3,)).tolist()
        if sp.name == "sta":
            out["sta_k1"], out["sta_k2"] = list(sp.sta_k1), list(sp.sta_k2)
            out["lambda_o_rate_sup"] = self.setup.gains["lambda_o_rate_sup"].tolist()
        if sp.name == "ct_lqr":
            out["lqr_gain"] = list(sp.lqr_gain)
        if sp.name == "sm_int":
            out["int_gain"] = list(sp.int_gain)
        if sp.projection > 0.0:
            out["projection"] = sp.projection
        if sp.freeze_on_saturation:
            out["freeze_on_saturation"] = True
        if any(v != 1.0 for v in sp.input_scale):
            out["membership_input_scale"] = list(sp.input_scale)
        return out

    def save_npz(self, path) -> None:
        """Write the series to ``path`` atomically (temp file, then rename)."""
        atomic_savez(path, **self.series)


def add_lyapunov(series: dict, spec: ControllerSpec) -> None:
    """Add Lambda*, e_d (Eqs 38-40) and V (Eq 46) to a recorded series.

    Eq (38) leaves the set phi_Lambda open, and over a run psi_d varies so little
    that an unrestricted least-squares Lambda* is ill-posed (singular values of
    the recorded psi span ~10 decades).  phi_Lambda is taken as the constant-output
    parameters Lambda_i = c_i 1 (psi_d Lambda_i = c_i since sum psi = 1); the
    sup-norm minimiser is the mid-range c_i = (max lambda_o,i + min lambda_o,i) / 2,
    the same Lambda* the a priori gain rule uses, so Eq (55) reads
    gamma_i > |e_d,i(t)| with e_d = lambda_o - c.  V of Eq (46) weights the trace
    term by 1/eta (= 1/2 for the paper's eta = 2).

    Controllers without the estimator have V = S1'S1 + S2'S2, Lambda* = 0 and
    ``e_d = lambda_o`` (their condition is gamma_i > |lambda_o,i|).
    """
    S1, S2, lam_o = series["S1"], series["S2"], series["lambda_o"]
    V = np.sum(S1 * S1, axis=1) + np.sum(S2 * S2, axis=1)
    if spec.name == "afhsm":
        c = 0.5 * (lam_o.max(axis=0) + lam_o.min(axis=0))
        lam_star = np.repeat(c[:, None], 7, axis=1)
        e_d = lam_o - c
        tilde = series["Lambda"] - lam_star[None]
        V = V + np.sum(tilde * tilde, axis=(1, 2)) / spec.eta
    else:
        lam_star = np.zeros((3, 7))
        e_d = lam_o.copy()
    series["Lambda_star"] = lam_star
    series["e_d"] = e_d
    series["V"] = V


def simulate(
    scenario: str, controller: str, config=None, *, record="config", plant=None, on_divergence="raise", **overrides
) -> SimulationResult:
    """Run one scenario x controller closed loop.

    Parameters
    ----------
    scenario : str
        A key of ``config['scenarios']`` (``"triangle"``, ``"convex"`` by default).
    controller : {"sm", "afhsm", "sm_tanh", "sta", "ct_lqr", "sm_int"}
        Classical SM and AFHSM of the paper, and the baselines (boundary-layer SM,
        super-twisting SM, computed torque with LQR gain), see :mod:`afhsm.physics.controllers`.
    config : dict, path or None
        Configuration; None reads ``config/config.yaml`` (the pipeline's file).
    record : "config", "all", int or None
        Record every ``simulation.record_every``-th step, every step, every k-th
        step, or nothing (metrics only).
    plant : RobotParams, optional
        Replaces the perturbed plant built from ``uncertainty``.
    on_divergence : {"raise", "return"}
        Raise :class:`SimulationDiverged` (naming scenario, controller, time) or
        return the partial result with ``metrics['status']`` set.
    **overrides
        ``gamma``, ``eta``, ``surface``, ``adaptation``, ``boundary_layer``, ``sta_k1``,
        ``sta_k2``, ``lqr_gain`` (``lqr_q``, ``lqr_r`` for "ct_lqr"), and for AFHSM the
        anti-windup options ``projection`` (> 0: box bound on every Lambda_il) and
        ``freeze_on_saturation`` (see :meth:`Setup.build`).

    Returns
    -------
    SimulationResult
        ``metrics``: every name of :data:`afhsm.physics.metrics.METRIC_NAMES` (an empty set of
        them when the run stopped before its first judged sample) plus ``status`` (0 =
        ran to the end) and ``t_stop`` (s); ``series``: the recorded arrays, shape (n, ...)
        for n recorded samples (see :class:`SimulationResult`; empty with ``record=None``),
        also readable as attributes (``result.t``, ``result.tau``).

    Raises
    ------
    SimulationDiverged
        With ``on_divergence="raise"``, when the state became non-finite or the tracking
        error left ``simulation.position_error_bound`` / ``heading_error_bound_deg``.
    ValueError
        An unknown scenario, controller, override or ``record`` (see :meth:`Setup.build`).

    See Also
    --------
    simulate_batch : B plants at once, metrics only.
    Setup.build : the assembly step, for repeated runs of one setup.
    afhsm.physics.metrics.finalize : the metric definitions.

    Examples
    --------
    A 12 s L-shaped path (then the hold), metrics only:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> r = afhsm.simulate("short", "afhsm", cfg, record=None)
    >>> r.metrics["status"], r.metrics["t_stop"]
    (0, 22.0)
    >>> round(r.metrics["rmse_x"], 4)
    0.0553...

    With the configured record (every ``simulation.record_every``-th step):

    >>> r = afhsm.simulate("short", "sm", cfg)
    >>> r.t.shape, r.tau.shape, r.Lambda.shape
    ((2200,), (2200, 3), (2200, 3, 7))
    """
    setup = Setup.build(scenario, controller, config, **overrides)
    if plant is not None:
        setup = replace(setup, plant=plant)  # a new Setup, with its own KernelInputs
    every = record_stride(record, int(setup.config["simulation"]["record_every"]))
    n_rec = -(-setup.n_steps // every) if every else 0
    rec = np.zeros((n_rec, K.NREC))
    status, stop, acc, Lam = setup.run(rec, max(every, 1))
    if status != K.OK and on_divergence == "raise":
        raise SimulationDiverged(setup.describe_stop(status, stop))
    if every:
        rec = rec[: -(-stop // every)] if stop < setup.n_steps else rec
    series = {name: rec[:, c0 : c0 + w].copy() for name, (c0, w) in K.REC_LAYOUT.items()}
    series["t"] = series["t"][:, 0]
    series["saturated"] = series["saturated"][:, 0] > 0.5
    series["Lambda"] = series["Lambda"].reshape(-1, 3, 7)
    if every and len(series["t"]):
        add_lyapunov(series, setup.spec)
    metrics = finalize(acc, setup.dt) if accumulated(acc) else {}
    metrics["status"] = int(status)
    metrics["t_stop"] = stop * setup.dt
    series["Lambda_final"] = Lam
    return SimulationResult(setup, metrics, series)
