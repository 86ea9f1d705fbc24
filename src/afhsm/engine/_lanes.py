"""The closed loop on a lane axis: runs that share the control rate and step count advance together.

:func:`run_batch` takes the arguments of the reference ``run_batch_scalar`` (``tests/_reference_kernels.py``;
one controller kind, one nominal model, one trajectory ``wd``; per run the plant ``p_true``, the
disturbance ``dist``, the realism options ``real``, a noise generator and, where given as one row per
run, the controller settings ``cp``, the initial state ``x0`` and the error bounds) and gives every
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
from ..physics.controllers import CP_KIND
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


def run_batch(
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
    """The runs b = 0..B-1 of a batch on lanes, chunks of :data:`CHUNK` runs in parallel.

    Arguments and results as the reference ``run_batch_scalar`` (``tests/_reference_kernels.py``): p_true
    (B, 8), dist (B, 4, 3),
    rec (B, n_rec, NREC) or (B, 0, NREC), acc (B, len) from :func:`afhsm.physics.metrics.new_acc`, Lam
    (B, 3, 7) in and out, status/stop (B,) out, real (B, RL_SIZE), rngs a typed list of B
    generators; the rest shared by the runs, except that the controller settings ``cp`` may be
    (B, CP_SIZE), the initial state ``x0`` (B, 6) and the error bounds ``bound_pos``, ``bound_th`` (B,):
    one row per run (a (CP_SIZE,), (6,) or scalar one is every run's).  The runs of a batch share the
    controller kind (``cp[:, CP_KIND]``; ValueError otherwise), the nominal model, the friction, the
    trajectory ``wd``, the control step, the substeps, the record stride and the accumulator's layout
    (``acc``'s block length).  Each run's results are those of the single-run kernel with its own row.
    """
    B = p_true.shape[0]
    # own writable C-ordered copies (a broadcast view is read-only: another numba type, another compile)
    cp = np.asarray(cp, dtype=np.float64)
    cp = np.array(np.broadcast_to(cp, (B, cp.shape[-1])), dtype=np.float64, order="C")
    x0 = np.array(np.broadcast_to(np.asarray(x0, dtype=np.float64), (B, 6)), order="C")
    bound_pos = np.array(np.broadcast_to(np.asarray(bound_pos, dtype=np.float64), (B,)), order="C")
    bound_th = np.array(np.broadcast_to(np.asarray(bound_th, dtype=np.float64), (B,)), order="C")
    if B and not np.all(cp[:, CP_KIND] == cp[0, CP_KIND]):
        raise ValueError(f"a lane batch runs one controller kind, got kinds {sorted(set(cp[:, CP_KIND].tolist()))}")
    if B and not np.all(acc[:, A_BLOCK] == acc[0, A_BLOCK]):
        raise ValueError("a lane batch runs one accumulator layout (metrics.A_BLOCK differs between runs)")
    _run_chunks(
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
    )
