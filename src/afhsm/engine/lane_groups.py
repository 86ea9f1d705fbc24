"""Many runs without a record on lanes: :func:`run_many` (and :func:`run_metrics_many`) groups a list of
:class:`~afhsm.engine.setup.Setup` by what the runs of one lane batch share (the trajectory, the
control step and step count, the substeps, the nominal model, the friction, the controller kind and
the accumulator's layout) and runs each group on the lanes of :func:`afhsm.engine._lanes.run_batch`,
every run with its own controller settings, plant, disturbance, initial state, error bounds and
realism options (its noise from its own ``realism.seed``, as :meth:`Setup.run`).  Each run's
result is :func:`afhsm.engine.batch.run_metrics` of its setup, bit for bit
(``tests/test_lane_groups.py``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..physics.controllers import CP_KIND
from ..physics.metrics import A_BLOCK, accumulated, finalize
from . import _lanes
from .lane_inputs import LaneInputs, LaneOutputs
from .setup import Setup

__all__ = ["group_key", "run_many", "run_metrics_many"]


def _f64(v) -> bytes:
    return np.float64(v).tobytes()


def group_key(setup: Setup, inputs=None, wd_id: int | None = None) -> tuple:
    """What the runs of one lane batch share, as a hashable key (``wd_id``: the trajectory's group
    number, default ``id(setup.wd)``; :func:`run_metrics_many` numbers equal trajectories alike)."""
    k = setup.inputs() if inputs is None else inputs
    acc = setup.new_acc()
    return (
        id(k.wd) if wd_id is None else wd_id,
        k.wd.shape,
        _f64(k.dt),
        int(k.substeps),
        k.p_nom.tobytes(),
        k.f.tobytes(),
        _f64(k.eps),
        int(k.ws_mode),
        _f64(k.cp[CP_KIND]),
        acc.shape,
        _f64(acc[A_BLOCK]),
    )


def _wd_ids(inputs: list) -> list[int]:
    """A group number per run: runs whose trajectories hold the same bits get the same one (the
    trajectory of one Prepared is one array shared by its setups; a copy of it compares equal)."""
    firsts: list[np.ndarray] = []
    by_id: dict[int, int] = {}
    out = []
    for k in inputs:
        wd = k.wd
        if id(wd) not in by_id:
            for j, w in enumerate(firsts):
                if w.shape == wd.shape and np.array_equal(w.view(np.int64), wd.view(np.int64)):
                    by_id[id(wd)] = j
                    break
            else:
                by_id[id(wd)] = len(firsts)
                firsts.append(wd)
        out.append(by_id[id(wd)])
    return out


def _run_group(setups: list[Setup], inputs: list) -> list[tuple[int, int, np.ndarray, np.ndarray]]:
    """One lane batch of runs that share :func:`group_key`: :meth:`Setup.run` of each, in order (each
    run's noise from its own seed, as Setup.run)."""
    out = LaneOutputs.new(np.stack([s.new_acc() for s in setups]))
    _lanes.run_batch(LaneInputs.stack(inputs), out)
    return [(int(out.status[b]), int(out.stop[b]), out.acc[b], out.Lam[b]) for b in range(len(setups))]


def run_many(setups: Sequence[Setup]) -> list[tuple[int, int, np.ndarray, np.ndarray]]:
    """:meth:`Setup.run` (no record) of every setup, the runs that can share lanes on lanes:
    ``(status, stop, acc, Lam)`` per setup, in order, bit for bit those of ``setup.run()``.

    Runs are grouped by :func:`group_key`; a group runs as one batch of
    :func:`afhsm.engine._lanes.run_batch` (chunks of :data:`afhsm.engine._lanes.CHUNK` lanes).
    """
    setups = list(setups)
    inputs = [s.inputs() for s in setups]
    ids = _wd_ids(inputs)
    groups: dict[tuple, list[int]] = {}
    for i, (s, k) in enumerate(zip(setups, inputs, strict=True)):
        groups.setdefault(group_key(s, k, ids[i]), []).append(i)
    out: list = [None] * len(setups)
    for members in groups.values():
        for i, r in zip(members, _run_group([setups[i] for i in members], [inputs[i] for i in members]), strict=True):
            out[i] = r
    return out


def run_metrics_many(setups: Sequence[Setup]) -> list[tuple[dict, int, int]]:
    """:func:`afhsm.engine.batch.run_metrics` of every setup, the runs that can share lanes on lanes.

    Parameters
    ----------
    setups : sequence of Setup
        Built setups (:meth:`Setup.build`), each with its own plant, disturbance and settings; none
        is changed.

    Returns
    -------
    list of (metrics, status, stop)
        In the order of ``setups``, each as :func:`afhsm.engine.batch.run_metrics` of that setup,
        bit for bit: ``metrics`` as :func:`afhsm.physics.metrics.finalize` (``{}`` when the run
        stopped before its first judged sample), ``status`` the kernel's, ``stop`` the control step
        it stopped at.

    See Also
    --------
    run_many : the same runs, their accumulators and Lambda.

    Examples
    --------
    >>> import copy, afhsm
    >>> from afhsm.engine.simulate import Setup, run_metrics
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> setups = [Setup.build("short", "sm", cfg, gamma=[g, g, 2 * g]) for g in (0.5, 1.0)]
    >>> setups.append(Setup.build("short", "afhsm", cfg))
    >>> many = run_metrics_many(setups)
    >>> [(st, stop) for _, st, stop in many]
    [(0, 22000), (0, 22000), (0, 22000)]
    >>> all(repr(m) == repr(run_metrics(s)[0]) for (m, _, _), s in zip(many, setups))  # every bit
    True
    """
    return [(finalize(acc, s.dt) if accumulated(acc) else {}, status, stop) for s, (status, stop, acc, _) in
            zip(setups, run_many(setups), strict=True)]  # fmt: skip
