"""Compiled setup: the a priori gain bounds of all 8 box corners in one pass.

:func:`afhsm.engine.design.design_switching_gains` needs, for every corner of the
uncertainty box and along the whole desired trajectory, the feedforward total
disturbance ``lambda_o0(t)`` (Eq 30 with e = 0, gamma = 0, Lambda = 0) and the
input gain ``B(theta)`` of the loop.  Corner by corner in NumPy that is 8 passes
over arrays of length n (every sample of the run), each building its own
temporaries, and a control law evaluated 8 times where once suffices.  Here one
compiled loop over the samples evaluates the nominal control law once per sample (it does not
depend on the plant), the plant acceleration for each of the 8 corners
(the arithmetic of :func:`afhsm.physics.model.plant_accel`), and keeps
only the reductions the gain rule uses: max, min, and the largest rate of change
of lambda_o0 per axis, and over every ``b_every``-th sample the smallest / largest
diagonal and the largest absolute entry of B.  Nothing of length n is stored.

:func:`bounds_along_cut` splits the run into chunks reduced in parallel, each on lanes of
:data:`LANES` consecutive samples (:func:`afhsm.engine._design_lanes.bounds_lanes`, which says how
the lanes keep the scalar pass's bits), and merges them in order.  Today's scalar pass is kept as
the reference, in the tests (``bounds_along_scalar``, ``bounds_chunk_scalar`` of
``tests/_reference_kernels.py``; ``tests/test_design_lanes.py`` compares them bit for bit).

The desired trajectory on the control grid is :func:`afhsm.engine._spline.sample_trajectory`
(re-exported here with :func:`cubic_at`).  Both reproduce the NumPy / SciPy results to float
round-off (tested), and the corner dynamics equal the model's (``tests/test_design_dynamics.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..numerics._numba_cache import CACHE
from ._design_lanes import LANES, MAX_CORNERS, bounds_lanes, lanes_apply
from ._spline import cubic_at, sample_trajectory

__all__ = [
    "LANES",
    "bounds_along_cut",
    "bounds_lanes",
    "cubic_at",
    "lanes_apply",
    "sample_trajectory",
    "setup_chunks",
]


@njit(cache=CACHE)
def _bounds_along(
    cp,
    p_nom,
    p_corners,
    f,
    eps,
    ws_mode,
    dist,
    wd,
    times,
    printed,
    b_every,
    n_chunks,
    lam_max,
    lam_min,
    rate_max,
    b_diag_min,
    b_diag_max,
    b_abs_max,
):
    """Reductions of lambda_o0 and B over the samples, for every corner: :func:`bounds_along_cut`
    with no break (the outputs of the scalar reference ``bounds_along_scalar``, bit for bit)."""
    rate_smooth = np.empty_like(rate_max)
    bounds_along_cut(
        cp,
        p_nom,
        p_corners,
        f,
        eps,
        ws_mode,
        dist,
        wd,
        times,
        printed,
        b_every,
        np.empty(0, dtype=np.int64),
        n_chunks,
        lam_max,
        lam_min,
        rate_max,
        rate_smooth,
        b_diag_min,
        b_diag_max,
        b_abs_max,
    )


@njit(cache=CACHE, parallel=True)
def bounds_along_cut(
    cp,
    p_nom,
    p_corners,
    f,
    eps,
    ws_mode,
    dist,
    wd,
    times,
    printed,
    b_every,
    cuts,
    n_chunks,
    lam_max,
    lam_min,
    rate_max,
    rate_smooth,
    b_diag_min,
    b_diag_max,
    b_abs_max,
):
    """Reductions of lambda_o0 and B over the samples, for every corner, on sample lanes.

    The outputs of ``bounds_along_scalar`` (today's pass, kept as the reference in
    ``tests/_reference_kernels.py``), bit for bit,
    and ``rate_smooth`` (C, 3): the largest rate with the sample pairs (s - 1, s), s in ``cuts``
    (int64), left out, which is the largest of the rates the scalar pass gives on each piece
    between the cuts.  The samples are split into ``n_chunks`` contiguous chunks as there
    (:func:`bounds_lanes`), reduced in parallel and merged in the same order by the same code.
    """
    C = p_corners.shape[0]
    # checked here, not in the parallel loop (an exception raised there does not propagate)
    if not lanes_apply(cp):
        raise ValueError("the a priori pass evaluates the 'sm' law with sign(S2) (no boundary layer)")
    if C > MAX_CORNERS:
        raise ValueError("the a priori pass takes at most 8 plants (the corners of the uncertainty box)")
    n = wd.shape[0]
    nc = max(1, min(n_chunks, n))
    parts = np.empty((nc, 7, C, 3, 3))
    for c in prange(nc):
        s0 = (n * c) // nc
        s1 = (n * (c + 1)) // nc
        bounds_lanes(
            cp,
            p_nom,
            p_corners,
            f,
            eps,
            ws_mode,
            dist,
            wd,
            times,
            printed,
            b_every,
            cuts,
            s0,
            s1,
            parts[c, 0, :, :, 0],
            parts[c, 1, :, :, 0],
            parts[c, 2, :, :, 0],
            parts[c, 6, :, :, 0],
            parts[c, 3, :, :, 0],
            parts[c, 4, :, :, 0],
            parts[c, 5],
        )
    for k in range(C):
        for j in range(3):
            lam_max[k, j] = parts[0, 0, k, j, 0]
            lam_min[k, j] = parts[0, 1, k, j, 0]
            rate_max[k, j] = parts[0, 2, k, j, 0]
            rate_smooth[k, j] = parts[0, 6, k, j, 0]
            b_diag_min[k, j] = parts[0, 3, k, j, 0]
            b_diag_max[k, j] = parts[0, 4, k, j, 0]
            for i in range(3):
                b_abs_max[k, j, i] = parts[0, 5, k, j, i]
            for c in range(1, nc):
                lam_max[k, j] = max(lam_max[k, j], parts[c, 0, k, j, 0])
                lam_min[k, j] = min(lam_min[k, j], parts[c, 1, k, j, 0])
                rate_max[k, j] = max(rate_max[k, j], parts[c, 2, k, j, 0])
                rate_smooth[k, j] = max(rate_smooth[k, j], parts[c, 6, k, j, 0])
                b_diag_min[k, j] = min(b_diag_min[k, j], parts[c, 3, k, j, 0])
                b_diag_max[k, j] = max(b_diag_max[k, j], parts[c, 4, k, j, 0])
                for i in range(3):
                    b_abs_max[k, j, i] = max(b_abs_max[k, j, i], parts[c, 5, k, j, i])


def setup_chunks() -> int:
    """Number of parallel chunks of the setup pass: numba's thread count (set it to 1 in
    workers that already run one process per core, e.g. ``NUMBA_NUM_THREADS=1``)."""
    import numba

    return int(numba.get_num_threads())
