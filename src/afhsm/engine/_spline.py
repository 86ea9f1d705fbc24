"""The desired trajectory sampled on the control grid, compiled: :func:`sample_trajectory` evaluates the
cubic pieces (the coefficients of :class:`afhsm.physics.trajectory.ClampedCubicSpline`) at every control
instant in one pass (:func:`_spline_sample_clipped`), the same bits as
:meth:`afhsm.physics.trajectory.DesiredTrajectory.sample` to float round-off (tested) and as the
sampling before the clipping moved into the loop, bit for bit (``tests/test_design_lanes.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..numerics._numba_cache import CACHE


@njit(cache=CACHE, inline="always")
def cubic_at(coefs, seg, j, dx, nu):
    """The nu-th derivative (0, 1, 2) of cubic piece ``seg``, column j, at offset dx."""
    c3, c2, c1, c0 = coefs[0, seg, j], coefs[1, seg, j], coefs[2, seg, j], coefs[3, seg, j]
    if nu == 0:
        return ((c3 * dx + c2) * dx + c1) * dx + c0
    if nu == 1:
        return (3.0 * c3 * dx + 2.0 * c2) * dx + c1
    return 6.0 * c3 * dx + 2.0 * c2


@njit(cache=CACHE, inline="always")
def _segment(breaks, seg, ts):
    """Index of the piece holding ts, searched from the previous index ``seg`` (t sorted)."""
    K = breaks.shape[0]
    while seg < K - 2 and ts >= breaks[seg + 1]:
        seg += 1
    while seg > 0 and ts < breaks[seg]:
        seg -= 1
    return seg


@njit(cache=CACHE)
def _spline_sample_clipped(bxy, cxy, bth, cth, t, duration, out):
    """The pieces (``bxy``, ``cxy``, ``bth``, ``cth``: breaks and coefficients of the two piecewise
    cubics, scipy PPoly layout, highest power first) at ``t`` clipped to [0, duration] as ``np.clip``
    clips (NaN stays NaN, -0.0 becomes +0.0), with the derivative columns 3..8 zero where t < 0 or t > duration: the
    clipping, the sampling and the zeroing in one pass over the (n, 9) array instead of three."""
    sxy = 0
    sth = 0
    for s in range(t.shape[0]):
        ts = t[s]
        tc = ts if (ts != ts or ts > 0.0) else 0.0  # NumPy's clip: max(t, 0) then min(., duration)
        tc = tc if (tc != tc or tc < duration) else duration
        sxy = _segment(bxy, sxy, tc)
        sth = _segment(bth, sth, tc)
        dxy = tc - bxy[sxy]
        dth = tc - bth[sth]
        row = out[s]
        for nu in range(3):
            row[3 * nu] = cubic_at(cxy, sxy, 0, dxy, nu)
            row[3 * nu + 1] = cubic_at(cxy, sxy, 1, dxy, nu)
            row[3 * nu + 2] = cubic_at(cth, sth, 0, dth, nu)
        if ts < 0.0 or ts > duration:
            for j in range(3, 9):
                row[j] = 0.0


def sample_trajectory(traj, times) -> np.ndarray:
    """``traj.sample(times)`` (shape (n, 9)) from the spline pieces, compiled.

    Same clipping as :meth:`afhsm.physics.trajectory.DesiredTrajectory.__call__`: times are
    clipped to [0, duration] (the reference rests at the last waypoint during the
    hold) and the derivatives are zero outside that interval
    (:func:`_spline_sample_clipped`; the same bits as ``np.clip``, the reference ``spline_sample`` of
    ``tests/_reference_kernels.py`` and the zeroing as separate steps, ``tests/test_design_lanes.py``).
    """
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(times, dtype=np.float64)))
    out = np.empty((t.size, 9))
    xy, th = traj._xy, traj._th
    cxy = np.ascontiguousarray(xy.c, dtype=np.float64)
    cth = np.ascontiguousarray(th.c, dtype=np.float64).reshape(th.c.shape[0], th.c.shape[1], 1)
    bxy, bth = np.ascontiguousarray(xy.x), np.ascontiguousarray(th.x)
    _spline_sample_clipped(bxy, cxy, bth, cth, t.reshape(-1), float(traj.duration), out)
    return out
