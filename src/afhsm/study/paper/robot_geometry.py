"""The geometry of paper Figure 1 (:mod:`afhsm.study.paper.diagrams`), derived from the model.

The body-frame wheel layout implied by ``T(w)`` (Eq 5), the wheel centres and the platform's
centre of mass ``W1`` in the global frame, and the small helpers the drawing of Figure 1 uses
(the enlargement of ``l``, compact numbers for the labels); the conventions are those of the
module docstring of :mod:`afhsm.study.paper.diagrams`.
"""

from __future__ import annotations

import math

import numpy as np

from ...numerics import _libm, detmath
from ...physics.model import RobotParams, input_matrix
from ...render.style import pow10

#: drawn ``|W W1|`` is at least this fraction of ``d`` (``l`` is enlarged by an integer factor)
MIN_COM_FRACTION = 0.28
#: wheel width (not a paper parameter) as a fraction of r, drawing only
WHEEL_WIDTH = 0.8


def robot_params(params) -> RobotParams:
    if params is None:
        from ...config import default_robot

        return default_robot()
    if not isinstance(params, RobotParams):
        raise TypeError(f"params must be RobotParams or None, got {type(params).__name__}")
    return params


def norm2(v) -> float:
    """Length of a 2-vector (:func:`afhsm.numerics._libm.hypot`; np.linalg.norm goes through a CPU-selected BLAS dot)."""
    v = np.asarray(v, float)
    return float(_libm.hypot(v[0], v[1]))


def small_matmul(a, b):
    """``a @ b`` for the diagram's small arrays as products and a short sum (no BLAS kernel)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if b.ndim == 1:
        return np.sum(a * b, axis=-1)
    return np.sum(a[..., :, None] * b, axis=-2)


def rotation(theta: float) -> np.ndarray:
    c, s = detmath.cos(theta), detmath.sin(theta)
    return np.array([[c, -s], [s, c]])


def wheel_layout(params: RobotParams | None = None) -> dict:
    """Body-frame wheel geometry implied by ``T(w)`` (Eq 5) of :mod:`afhsm.physics.model`.

    Returns a dict of arrays (body frame, metres / unit vectors, one row per wheel):

    * ``centres`` (4, 2): wheel centres ``p_i``, ``|p_i| = d``;
    * ``rollers`` (4, 2): unit axis ``u_i`` of the roller in ground contact =
      direction of the wheel force, ``T(0)[i, :2] / |T(0)[i, :2]|``;
    * ``planes`` (4, 2): unit rolling direction of the wheel (``u_i`` turned by +45 deg);
    * ``beta`` (4,): polar angle of ``p_i``, rad: ``angle(u_i) + 3 pi/4 + psi``.

    The layout satisfies ``p_i x T(0)[i, :2] = T(0)[i, 2]`` (the moment column of
    Eq 5), see the module docstring.
    """
    p = robot_params(params)
    T0 = input_matrix(p, 0.0)
    force = T0[:, :2]
    rollers = force / _libm.hypot(force[:, 0], force[:, 1])[:, None]
    alpha = _libm.arctan2(rollers[:, 1], rollers[:, 0])
    beta = np.mod(alpha + 0.75 * math.pi + p.psi + math.pi, 2 * math.pi) - math.pi
    centres = p.d * np.column_stack([_libm.cos(beta), _libm.sin(beta)])
    R = rotation(math.pi / 4)  # planes = rollers R^T, written out (a matrix product is a BLAS call)
    planes = np.column_stack(
        [rollers[:, 0] * R[0, 0] + rollers[:, 1] * R[0, 1], rollers[:, 0] * R[1, 0] + rollers[:, 1] * R[1, 1]]
    )
    return {"centres": centres, "rollers": rollers, "planes": planes, "beta": beta}


def wheel_centres(params: RobotParams | None = None, theta: float = 0.0, position=(0.0, 0.0)) -> np.ndarray:
    """Global wheel-centre coordinates, shape (4, 2), for ``W`` at ``position`` and heading ``theta`` (rad)."""
    lay = wheel_layout(params)
    return np.asarray(position, dtype=float) + small_matmul(lay["centres"], rotation(float(theta)).T)


def platform_com(
    params: RobotParams | None = None, theta: float = 0.0, position=(0.0, 0.0), scale: float = 1.0
) -> np.ndarray:
    """Global position of ``W1`` (platform centre of mass, body offset ``(-l, -l)``, Eq 3).

    ``scale`` enlarges the offset for drawing.
    """
    p = robot_params(params)
    return np.asarray(position, dtype=float) + small_matmul(rotation(float(theta)), scale * np.array([-p.l, -p.l]))


def label_number(v: float) -> str:
    """Compact number for labels: 0.05, 3.1, 6.25$\\times10^{-4}$."""
    if v != 0.0 and (abs(v) < 1e-3 or abs(v) >= 1e4):
        e = math.floor(detmath.log10(abs(v)))
        m = v / pow10(e)
        return f"{m:.3g}$\\times10^{{{e}}}$"
    return f"{v:g}"


def l_scale(p: RobotParams) -> int:
    """Integer enlargement of ``l`` so that the drawn ``|W W1|`` stays visible."""
    true = math.sqrt(2.0) * p.l
    if true <= 0.0 or true >= MIN_COM_FRACTION * p.d:
        return 1
    return math.ceil(MIN_COM_FRACTION * p.d / true)
