"""What the lanes of one batch read: :class:`LaneInputs`, built once per batch (from each run's
:class:`~afhsm.engine.kernel_inputs.KernelInputs`) and passed whole to :func:`afhsm.engine._lanes.run_batch`,
which orders them by the compiled kernel's own signature (:meth:`LaneInputs.arguments`, as
:meth:`KernelInputs.arguments` does for the single-run kernel); the batch's own arrays, which the kernel
fills, are :class:`LaneOutputs`."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple, get_type_hints

import numpy as np
from numba import typed

from ..physics.controllers import CP_KIND
from . import _kernel as K
from .kernel_inputs import KernelInputs

__all__ = ["LaneInputs", "LaneOutputs", "noise_generators"]

#: the fields with a row per run; the others are every run's
PER_RUN = ("cp", "p_true", "dist", "x0", "bound_pos", "bound_th", "real")


@dataclass(frozen=True, eq=False)
class LaneInputs:
    """Everything the runs b = 0..B-1 of one lane batch read (:func:`afhsm.engine._lanes.run_batch`):
    :class:`~afhsm.engine.kernel_inputs.KernelInputs`' fields, those that differ from run to run as one
    row per run.

    The fields are named as the kernel's parameters and come in its order; the batch's own arrays (the
    record stride, the record, the accumulators, Lambda, status and stop, the noise generators) are not
    in it.  Made once per batch (:meth:`stack`, :meth:`of`, or the constructor, which normalises): every
    per-run field is the batch's own writable C-ordered array with its run axis first (a row given once,
    a ``(CP_SIZE,)`` ``cp`` say, is every run's), every shared array a read-only view.  The per-run rows
    stay writable because numba types a read-only array as another type, whose kernel is another compile;
    the kernel only reads them.

    Attributes
    ----------
    cp : ndarray, shape (B, CP_SIZE)
        Each run's controller settings; one controller kind (``cp[:, CP_KIND]``) for the batch.
    p_nom : ndarray, shape (8,)
        The nominal plant (the controllers' model), every run's.
    p_true : ndarray, shape (B, 8)
        Each run's plant, ``[r, l, d, m1, m2, I1, I2, psi]`` SI units, rad.
    f : ndarray, shape (4,)
        Friction coefficients.
    eps : float
        The friction's smoothing speed, m/s.
    ws_mode : int
        How the wheel speeds enter the friction.
    dist : ndarray, shape (B, 4, 3)
        Each run's disturbance rows: bias, amplitude, omega (rad/s), phase (rad) per axis.
    x0 : ndarray, shape (B, 6)
        Each run's initial state.
    wd : ndarray, shape (N, 9)
        The desired trajectory at the N control instants, every run's.
    dt : float
        The control step, s.
    substeps : int
        Plant RK4 steps per control step.
    bound_pos, bound_th : ndarray, shape (B,)
        Each run's error bounds, m and rad.
    real : ndarray, shape (B, RL_SIZE)
        Each run's realism options; its seed seeds the run's noise (:func:`noise_generators`).

    Raises
    ------
    ValueError
        Runs of more than one controller kind, or per-run rows that do not broadcast to B runs.

    See Also
    --------
    afhsm.engine.kernel_inputs.KernelInputs : one run's.
    afhsm.engine.lane_groups.run_many : groups setups into such batches.

    Examples
    --------
    >>> import copy, afhsm
    >>> from afhsm.engine.simulate import Setup
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> runs = [Setup.build("triangle", "sm", cfg, gamma=[g, g, 2 * g]).inputs() for g in (0.5, 1.0, 2.0)]
    >>> b = LaneInputs.stack(runs)
    >>> b.runs, b.cp.shape[0], b.x0.shape, b.bound_pos.shape
    (3, 3, (3, 6), (3,))
    >>> b.wd.flags.writeable, b.p_true.flags.writeable
    (False, True)
    """

    # the fields of one run's KernelInputs, by name and in the kernel's order (one list: KernelInputs'),
    # a field with a row per run an array
    __annotations__ = {n: (np.ndarray if n in PER_RUN else t) for n, t in get_type_hints(KernelInputs).items()}

    def __post_init__(self):
        B = np.asarray(self.p_true).shape[0]
        rows = {"p_true": (B, 8), "dist": (B, 4, 3), "x0": (B, 6), "bound_pos": (B,), "bound_th": (B,)}
        rows["cp"] = (B, np.shape(self.cp)[-1])
        rows["real"] = (B, np.shape(self.real)[-1])
        for name in PER_RUN:
            # own writable C-ordered copies (a broadcast view is read-only: another numba type, another compile)
            a = np.asarray(getattr(self, name), dtype=np.float64)
            object.__setattr__(self, name, np.array(np.broadcast_to(a, rows[name]), dtype=np.float64, order="C"))
        for name in ("p_nom", "f", "wd"):
            v = np.asarray(getattr(self, name)).view()
            v.flags.writeable = False
            object.__setattr__(self, name, v)
        cp = self.cp
        if B and not np.all(cp[:, CP_KIND] == cp[0, CP_KIND]):
            raise ValueError(f"a lane batch runs one controller kind, got kinds {sorted(set(cp[:, CP_KIND].tolist()))}")

    @property
    def runs(self) -> int:
        """B, the batch's run count."""
        return self.p_true.shape[0]

    @classmethod
    def stack(cls, inputs: Sequence[KernelInputs]) -> LaneInputs:
        """The runs of ``inputs`` (each run's :class:`KernelInputs`, all sharing what a lane batch
        shares: :func:`afhsm.engine.lane_groups.group_key`): the per-run fields stacked, the others the
        first run's."""
        k0 = inputs[0]
        per_run = {name: np.stack([np.asarray(getattr(k, name), dtype=np.float64) for k in inputs]) for name in PER_RUN}
        return cls(**{**k0._asdict(), **per_run})

    @classmethod
    def of(cls, inputs: KernelInputs, **per_run) -> LaneInputs:
        """B runs of one setup's ``inputs``, each field of ``per_run`` (names of :data:`PER_RUN`) given
        one row per run: ``p_true`` (B, 8) say; the other fields are ``inputs``', every run's."""
        unknown = sorted(set(per_run) - set(PER_RUN))
        if unknown:
            raise TypeError(f"not a field with a row per run: {unknown}")
        return cls(**{**inputs._asdict(), **per_run})

    def replace(self, **changes) -> LaneInputs:
        """A new LaneInputs with ``changes`` (normalised as the constructor does)."""
        return dataclasses.replace(self, **changes)

    def arguments(self, kernel, **own) -> tuple:
        """``kernel``'s positional arguments: each parameter named as a field is that field, the others
        come from ``own`` (the batch's own arrays); ``kernel``'s own signature is the one order.  As
        :meth:`KernelInputs.arguments` (its ``TypeError`` for a parameter that is neither, or an ``own``
        entry that is no parameter or is a field)."""
        return KernelInputs.arguments(self, kernel, **own)

    def noise_generators(self) -> typed.List:
        """A fresh noise generator per run, of its seed (as :meth:`afhsm.engine.setup.Setup.run`)."""
        return noise_generators(self.real)


#: the field names, in the kernel's order (as ``KernelInputs._fields``)
LaneInputs._fields = tuple(f.name for f in dataclasses.fields(LaneInputs))


class LaneOutputs(NamedTuple):
    """The arrays a lane batch fills (:func:`afhsm.engine._lanes.run_batch`), one row per run.

    Attributes
    ----------
    rec : ndarray, shape (B, n_rec, NREC)
        The record (``n_rec`` = 0: none).
    acc : ndarray, shape (B, len)
        The metric accumulators (:func:`afhsm.physics.metrics.new_acc`), one layout for the batch.
    Lam : ndarray, shape (B, 3, 7)
        The adaptive parameters, in and out.
    status, stop : ndarray of int64, shape (B,)
        The kernel's status and the control step each run stopped at.
    """

    rec: np.ndarray
    acc: np.ndarray
    Lam: np.ndarray
    status: np.ndarray
    stop: np.ndarray

    @classmethod
    def new(cls, acc: np.ndarray, n_rec: int = 0) -> LaneOutputs:
        """Zeroed outputs of B = ``len(acc)`` runs around the zeroed accumulators ``acc`` (B, len)."""
        B = acc.shape[0]
        return cls(
            rec=np.zeros((B, n_rec, K.NREC)),
            acc=acc,
            Lam=np.zeros((B, 3, 7)),
            status=np.zeros(B, dtype=np.int64),
            stop=np.zeros(B, dtype=np.int64),
        )


def noise_generators(real: np.ndarray) -> typed.List:
    """A fresh noise generator per run, of its seed (``real`` (B, RL_SIZE)): the lane kernel's ``rngs``."""
    return typed.List([K.noise_generator(s) for s in real[:, K.RL_SEED]])
