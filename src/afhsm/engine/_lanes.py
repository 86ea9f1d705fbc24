"""The closed loop on a lane axis: runs that share the control rate and step count advance together.

:func:`run_batch` takes what the runs of a batch read, whole (:class:`afhsm.engine.lane_inputs.LaneInputs`:
one controller kind, one nominal model, one trajectory ``wd``; per run the controller settings ``cp``,
the plant ``p_true``, the disturbance ``dist``, the initial state ``x0``, the error bounds and the
realism options ``real``), the arrays they fill and a noise generator per run, and gives every
run the very bits of the single-run kernel :func:`afhsm.engine._kernel.run_one` with its own
arguments: the status, the stop step, the record, the metric accumulator and the adaptive parameters
Lambda (``tests/test_lanes.py`` checks each controller and realism option, with shared and with
per-run settings, with a run that diverges in the middle of a batch).  :mod:`afhsm.engine.lane_groups`
groups a list of setups into such batches.

Layout.  The runs of a chunk of at most :data:`CHUNK` are the lanes of struct-of-arrays state: every
quantity is a row of a ``(rows, L)`` array allocated by the chunk's loop
(:func:`afhsm.engine._lane_loop.run_lanes`, its steps in :mod:`afhsm.engine._lane_ops`), the lane axis
innermost and contiguous, and every phase of a control step (the heading's sine and cosine, the
control law, the first RK4 stage and the metrics, the update laws, each further RK4 stage) is one loop
over the lanes.  ``L`` is the chunk's
run count rounded up to a multiple of :data:`LANE_WIDTH` (8 doubles, one AVX-512 register; two AVX2
ones): the padding lanes compute copies of the chunk's first run and are never read out.  Branches on
settings that all lanes share (the controller kind, eps > 0) are uniform; the lane's own controller
settings (gains, surface, wheel-speed form, fuzzy weights, limits) are read from its row of the
chunk's settings, inside the lane loops; the per-lane ones (sign, saturation, the accumulator's maxima, freeze, projection) are
comparisons whose results select.  A run that stops (non-finite state or the error bound, tested at the
top of a step as in the single-run kernel) has its accumulator and Lambda copied out at that moment and
is masked out of the record and of the noise draws; its lane goes on computing numbers nobody reads,
so the hot loops carry no mask.  The chunk ends when every lane has stopped or at the last step.

Bits.  Every lane evaluates the single-run kernel's expressions in its order, without fast-math or FMA
(numba's target and options as :mod:`afhsm.engine._kernel`, :mod:`afhsm.numerics._numba_cache`): IEEE ``+ - * /`` and
``sqrt`` give the same result in a vector register as in a scalar one.  The elementary functions are
:mod:`afhsm.numerics.detmath`'s, in the lane loops as the same source compiled inline
(:data:`afhsm.engine._lane_ops.detmath_inline`:
``sincos`` of the heading, ``exp`` of the fuzzy basis, ``tanh`` of the boundary layer), so that a loop
over lanes holds no call; ``sincos`` of the setup is detmath's compiled one.  The noise of lane b is drawn
from its own generator in the single-run order (step, then axis 0..5).  A NaN's sign and payload are
the one thing IEEE 754 leaves open (LLVM commutes the operands of ``+`` and ``*``): a run that turned
non-finite may record another NaN than the single-run kernel, in the record of its last step.

Speed (``benchmarks/bench_lanes.py``, docs/performance.md): LLVM vectorises the RK4 plant stages, the
stage states, the disturbance rotation and the first stage's outputs; the heading's ``sincos`` (its
quadrant and reduction branches), the control law's loop, the metric accumulator and the update law stay
scalar.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..numerics._numba_cache import CACHE
from ..physics.metrics import A_BLOCK
from ._lane_loop import run_lanes
from ._lane_ops import CHUNK, LANE_WIDTH, lanes_for

__all__ = ["CHUNK", "LANE_WIDTH", "lanes_for", "run_batch"]


@njit(cache=CACHE, parallel=True, fastmath=False, error_model="numpy")
def _run_chunks(
    cp,
    p_nom,
    p_true,
    f,
    eps,
    ws_mode,
    dist,
    x0,
    wd,
    dt,
    substeps,
    every,
    rec,
    acc,
    bound_pos,
    bound_th,
    Lam,
    status,
    stop,
    real,
    rngs,
):
    """:func:`run_batch` with its per-run arguments as arrays: chunks of :data:`CHUNK` runs in parallel."""
    B = p_true.shape[0]
    nchunk = -(-B // CHUNK)
    for ci in prange(nchunk):
        b0 = np.int64(ci) * CHUNK
        nb = min(CHUNK, B - b0)
        run_lanes(
            cp,
            p_nom,
            p_true,
            f,
            eps,
            ws_mode,
            dist,
            x0,
            wd,
            dt,
            substeps,
            every,
            rec,
            acc,
            bound_pos,
            bound_th,
            Lam,
            status,
            stop,
            real,
            rngs,
            b0,
            nb,
        )


def run_batch(inputs, outputs, *, every: int = 1, rngs=None) -> None:
    """The runs b = 0..B-1 of a batch on lanes, chunks of :data:`CHUNK` runs in parallel.

    ``inputs`` is what the runs read, a :class:`afhsm.engine.lane_inputs.LaneInputs` (one controller kind,
    the nominal model, the friction, the trajectory ``wd``, the control step and the substeps shared; the
    controller settings, plant, disturbance, initial state, error bounds and realism options one row per
    run); ``outputs`` the arrays the runs fill, a :class:`afhsm.engine.lane_inputs.LaneOutputs` (the
    record (B, n_rec, NREC) or (B, 0, NREC) every ``every`` steps, the accumulators (B, len) of one
    layout (``acc``'s block length; ValueError otherwise), Lambda (B, 3, 7) in and out, status and stop
    (B,)); ``rngs`` a typed list of B noise generators (default: a fresh one per run of its seed,
    :meth:`LaneInputs.noise_generators`).  Each run's results are those of the single-run kernel with its
    own row, as the reference ``run_batch_scalar`` (``tests/_reference_kernels.py``) gives them.  The
    compiled kernel's arguments are ``inputs.arguments(...)``: ordered by its own signature.
    """
    acc = outputs.acc
    if acc.shape[0] and not np.all(acc[:, A_BLOCK] == acc[0, A_BLOCK]):
        raise ValueError("a lane batch runs one accumulator layout (metrics.A_BLOCK differs between runs)")
    rngs = inputs.noise_generators() if rngs is None else rngs
    _run_chunks(*inputs.arguments(_run_chunks, every=every, rngs=rngs, **outputs._asdict()))
