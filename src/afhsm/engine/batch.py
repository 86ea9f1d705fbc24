"""Runs without a record, metrics computed on the fly: :func:`run_metrics` (one run of a
:class:`~afhsm.engine.setup.Setup`) and :func:`simulate_batch` (B robots of one setup on the lanes of
:func:`afhsm.engine._lanes.run_batch`, each with the bits of its single run), with the packing of the
lane kernel's arguments (:func:`batch_args`, :func:`noise_generators`).  :mod:`afhsm.engine.simulate`
re-exports every name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..physics.metrics import accumulated, finalize
from ..physics.model import UNCERTAIN_PARAMS
from . import _kernel as K
from . import _lanes
from .lane_inputs import LaneInputs, LaneOutputs, noise_generators
from .setup import Setup

__all__ = ["BatchArgs", "BatchResult", "batch_args", "noise_generators", "run_metrics", "simulate_batch"]


def _batch_realism(real: np.ndarray, B: int) -> np.ndarray:
    """Realism vector per robot; robot b draws its noise from seed + b."""
    out = np.repeat(real[None], B, axis=0)
    out[:, K.RL_SEED] += np.arange(B)
    return out


class BatchArgs(NamedTuple):
    """The lane kernel's arguments (:func:`afhsm.engine._lanes.run_batch`) for B robots of one setup,
    metrics only, less the noise generators (:func:`noise_generators`): what the runs read and the
    arrays they fill.  Built by :func:`batch_args`."""

    inputs: LaneInputs  # the setup's KernelInputs with a plant, a disturbance and a realism vector per robot
    outputs: LaneOutputs  # the kernel writes acc, Lam, status and stop; no record


def batch_args(setup: Setup, factors, phases=None) -> BatchArgs:
    """The lane kernel's arguments (:class:`BatchArgs`) for B robots of ``setup``, no record.

    Robot b's plant is the nominal one with (d, m2, I2) times ``factors[b]`` ((B, 3), as given: checked
    by the caller), its disturbance the configured one with the phases ``phases[b]`` rad ((B, 3); None:
    the configured phases), its noise seeded ``realism.seed + b``; zeroed accumulators, Lambda,
    status and stop receive the results.  The one packing of :func:`simulate_batch` and
    ``benchmarks/bench_lanes.py``.
    """
    factors = np.asarray(factors, dtype=np.float64)
    B = factors.shape[0]
    plants = np.stack(
        [setup.nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, row, strict=True))).as_array() for row in factors]
    )
    dist = np.repeat(setup.dist[None], B, axis=0)
    if phases is not None:
        dist[:, 3, :] = np.asarray(phases, dtype=np.float64).reshape(B, 3)
    k = setup.inputs()
    inputs = LaneInputs.of(k, p_true=plants, dist=dist, real=_batch_realism(k.real, B))
    return BatchArgs(inputs, LaneOutputs.new(setup.new_acc(batch=B)))


@dataclass
class BatchResult:
    """Metrics of a batch of robots: ``metrics[name]`` has shape (B,).

    Attributes
    ----------
    setup : Setup
        The batch's setup (its ``plant`` is unused: each robot has its own).
    metrics : dict of str to ndarray, shape (B,)
        Every name of :data:`afhsm.physics.metrics.METRIC_NAMES` (units there).
    status : ndarray of int, shape (B,)
        0 = ran to the end; else the kernel's ``NONFINITE`` or ``ERROR_BOUND``.
    t_stop : ndarray, shape (B,)
        Simulated time at which each robot stopped, s.
    plants : ndarray, shape (B, 8)
        Each robot's parameter vector ``[r, l, d, m1, m2, I1, I2, psi]`` (SI units, rad).

    See Also
    --------
    simulate_batch : makes it.

    Examples
    --------
    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> b = afhsm.simulate_batch("short", "sm", [[1, 1, 1], [1.6, 1.6, 1.6]], cfg)
    >>> b.setup.controller, b.metrics["rmse_x"].shape, b.plants[:, 2].tolist()
    ('sm', (2,), [0.25, 0.4])
    """

    setup: Setup
    metrics: dict
    status: np.ndarray
    t_stop: np.ndarray
    plants: np.ndarray  # (B, 8)


def run_metrics(setup: Setup) -> tuple[dict, int, int]:
    """The metrics of one run of ``setup`` without a record: ``(metrics, status, stop)``;
    ``metrics`` is ``{}`` when the run stopped before its first judged sample.

    Parameters
    ----------
    setup : Setup
        A built setup (:meth:`Setup.build`); it may be run again.

    Returns
    -------
    metrics : dict
        As :func:`afhsm.physics.metrics.finalize`, without ``status`` and ``t_stop``.
    status : int
        The kernel's status (``_kernel.OK`` = 0, ``NONFINITE``, ``ERROR_BOUND``); never raises.
    stop : int
        The control step it stopped at (``setup.n_steps`` when it ran to the end).

    See Also
    --------
    simulate : the same run with a record and :class:`SimulationDiverged`.

    Examples
    --------
    >>> import copy, afhsm
    >>> from afhsm.engine.simulate import Setup, run_metrics
    >>> cfg = copy.deepcopy(afhsm.default_config())  # a plain dict: validated by build
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> m, status, stop = run_metrics(Setup.build("short", "sm", cfg))
    >>> status, stop, round(m["rmse_x"], 3)
    (0, 22000, 0.054)
    """
    status, stop, acc, _ = setup.run()
    return (finalize(acc, setup.dt) if accumulated(acc) else {}), status, stop


def simulate_batch(scenario: str, controller: str, factors, config=None, *, phases=None, **overrides) -> BatchResult:
    """Simulate B robots in parallel, metrics computed on the fly (no histories).

    The robots advance together on the lanes of :func:`afhsm.engine._lanes.run_batch`; each robot's numbers
    are those of its single run (:meth:`Setup.run` with that plant, phases and noise seed), bit for bit.

    Parameters
    ----------
    scenario : str
        A key of ``config['scenarios']``.
    controller : {"sm", "afhsm", "sm_tanh", "sta", "ct_lqr", "sm_int"}
        As :func:`simulate`.
    factors : array_like, shape (B, 3)
        Multipliers of the nominal (d, m2, I2) for each robot's plant.
    config : ValidatedConfig, dict, path or None
        As :func:`afhsm.config.resolve_config`; None is the default configuration.
    phases : array_like, shape (B, 3), optional
        Disturbance phases in rad per robot (default: the configured phases).
    **overrides
        As :meth:`Setup.build`.

    Returns
    -------
    BatchResult
        ``metrics[name]`` shape (B,) for every name of :data:`afhsm.physics.metrics.METRIC_NAMES`;
        ``status`` (B,) int (0 = ran to the end); ``t_stop`` (B,) s; ``plants`` (B, 8).
        Robot b draws its measurement noise from ``realism.seed + b``.  A diverged robot
        does not raise: its ``status`` says so.

    Raises
    ------
    ValueError
        ``factors`` not a (B, 3) array of positive finite numbers, or as :meth:`Setup.build`.

    See Also
    --------
    simulate : one robot, with a record.

    Examples
    --------
    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> b = afhsm.simulate_batch("short", "afhsm", [[1, 1, 1], [1.1, 0.9, 1.2]], cfg)
    >>> b.status, b.t_stop, b.plants.shape
    (array([0, 0]), array([22., 22.]), (2, 8))
    >>> [round(float(v), 3) for v in b.metrics["rmse_x"]]
    [0.055, 0.055]
    """
    setup = Setup.build(scenario, controller, config, **overrides)
    factors = np.asarray(factors, dtype=np.float64)
    if factors.ndim != 2 or factors.shape[1] != 3 or not np.all(np.isfinite(factors)) or np.any(factors <= 0):
        raise ValueError(f"factors must be a (B, 3) array of positive finite numbers, got shape {factors.shape}")
    inputs, out = batch_args(setup, factors, phases)
    _lanes.run_batch(
        inputs, out
    )  # the runs on lanes (robot b's noise of seed + b), each bit-identical to its single run
    rows = [finalize(acc, setup.dt) for acc in out.acc]
    metrics = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    return BatchResult(setup, metrics, out.status, out.stop * setup.dt, inputs.p_true)
