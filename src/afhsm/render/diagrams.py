"""Paper Figures 1 and 2 redrawn from the package's own parameters and equations.

* **Fig. 1** (:func:`draw_robot_geometry`): top view of the four-Mecanum-wheel AMR
  with the global frame ``X, Y``, the body frame ``X_r, Y_r`` centred at ``W`` and
  turned by ``theta_w``, the platform's centre of mass ``W1``, the wheels at
  distance ``d`` with their rollers, and dimension marks for ``l, d, r, psi``.
  Every length comes from :class:`afhsm.physics.model.RobotParams` (by default those of
  ``config/config.yaml`` = paper Table 2); only ``l`` is enlarged (the figure says
  by how much) and the wheel width, which the paper does not give, is illustrative.
* **Fig. 2** (:func:`draw_architecture`): block diagram of the closed loop as
  implemented in :mod:`afhsm.physics.controllers` / :mod:`afhsm.simulate`, with the
  controller settings read from the configuration.

Geometry conventions derived from the model (see :func:`wheel_layout`):

* ``W1`` is where Eq (3) puts the platform's mass: with the centre of mass at body
  offset ``b``, the kinetic energy gives ``I13 = -m2 (b_x sin + b_y cos)`` and
  ``I23 = m2 (b_x cos - b_y sin)``; Eq (3) (``m2 l (sin + cos)``,
  ``m2 l (sin - cos)``) therefore means ``b = (-l, -l)``, ``|W W1| = sqrt(2) l``,
  which also matches the ``m2 2 l^2`` of ``I33`` (Table 1 calls ``l`` itself the
  distance between W and W1).
* Row ``i`` of ``T(w)`` (Eq 5) is the generalised force of wheel ``i`` per unit
  ``tau_i / r``: a force ``sqrt(2)`` along the body diagonal ``u_i`` =
  ``(-1,-1), (-1,1), (1,1), (1,-1) / sqrt(2)`` (the first two columns, independent of
  ``psi``) -- the force of a Mecanum wheel whose contact roller axis is ``u_i`` and
  makes 45 deg with the wheel plane -- and the moment ``-sqrt(2) d sin(pi/4 - psi)``
  (third column).  A wheel centre ``p_i`` at distance ``d`` from ``W`` reproduces that
  moment, ``p_i x sqrt(2) u_i = -sqrt(2) d sin(pi/4 - psi)``, when the angle between
  the radius ``W -> p_i`` and the roller axis is ``pi/4 - psi``; the family used here,
  ``angle(p_i) = angle(u_i) + 3 pi/4 + psi``, gives the usual square layout (wheels
  on the body diagonals) for ``psi = -45 deg`` and, for the code's ``psi = 0``, the
  wheels on the body axes: wheel 1 on +X_r, 2 on -Y_r, 3 on -X_r, 4 on +Y_r.  That is
  also the only layout in which the wheel term of ``I33`` (``4 (m1 + I1/r^2) d^2`` at
  ``psi = 0``) is four point masses at the wheel centres.
* The wheel plane is drawn at +45 deg from the roller axis, i.e. tangential for
  ``psi = 0``; ``T(w)`` does not fix it (any plane at 45 deg to ``u_i`` gives the same
  Eq 5).

Outputs are reproducible: Matplotlib's default style with fixed overrides, no
pyplot, PNG without the ``Software`` stamp, PDF without ``CreationDate``/``ModDate``;
each file is written to a temporary name in its folder and renamed.

Command line::

    afhsm paper diagram --out figures [--formats png,pdf]
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..numerics import _libm, detmath
from ..physics.model import RobotParams, input_matrix
from ..plumbing._cli import command, output
from ..plumbing._io import check_output
from .style import FIG_WIDTH_IN, pow10, save_atomic, style_context

__all__ = [
    "FIG1_TITLE",
    "FIG2_TITLE",
    "wheel_layout",
    "wheel_centres",
    "platform_com",
    "draw_robot_geometry",
    "draw_architecture",
    "save_diagrams",
    "main",
]

FIG1_TITLE = "Fig. 1 — Kinematic diagram of the AMR with four Mecanum wheels (parameters of Table 2)"
FIG2_TITLE = "Fig. 2 — Control architecture of the AFHSM controller (as implemented)"
FORMATS = ("png", "pdf")
DPI = 150
STEMS = ("fig01", "fig02")

#: drawn ``|W W1|`` is at least this fraction of ``d`` (``l`` is enlarged by an integer factor)
_MIN_COM_FRACTION = 0.28
#: wheel width (not a paper parameter) as a fraction of r, drawing only
_WHEEL_WIDTH = 0.8


# ----------------------------------------------------------------------------- geometry


def _params(params) -> RobotParams:
    if params is None:
        from ..config import default_robot

        return default_robot()
    if not isinstance(params, RobotParams):
        raise TypeError(f"params must be RobotParams or None, got {type(params).__name__}")
    return params


def _norm(v) -> float:
    """Length of a 2-vector (:func:`afhsm.numerics._libm.hypot`; np.linalg.norm goes through a CPU-selected BLAS dot)."""
    v = np.asarray(v, float)
    return float(_libm.hypot(v[0], v[1]))


def _mm(a, b):
    """``a @ b`` for the diagram's small arrays as products and a short sum (no BLAS kernel)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if b.ndim == 1:
        return np.sum(a * b, axis=-1)
    return np.sum(a[..., :, None] * b, axis=-2)


def _rot(theta: float) -> np.ndarray:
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
    p = _params(params)
    T0 = input_matrix(p, 0.0)
    force = T0[:, :2]
    rollers = force / _libm.hypot(force[:, 0], force[:, 1])[:, None]
    alpha = _libm.arctan2(rollers[:, 1], rollers[:, 0])
    beta = np.mod(alpha + 0.75 * math.pi + p.psi + math.pi, 2 * math.pi) - math.pi
    centres = p.d * np.column_stack([_libm.cos(beta), _libm.sin(beta)])
    R = _rot(math.pi / 4)  # planes = rollers R^T, written out (a matrix product is a BLAS call)
    planes = np.column_stack(
        [rollers[:, 0] * R[0, 0] + rollers[:, 1] * R[0, 1], rollers[:, 0] * R[1, 0] + rollers[:, 1] * R[1, 1]]
    )
    return {"centres": centres, "rollers": rollers, "planes": planes, "beta": beta}


def wheel_centres(params: RobotParams | None = None, theta: float = 0.0, position=(0.0, 0.0)) -> np.ndarray:
    """Global wheel-centre coordinates, shape (4, 2), for ``W`` at ``position`` and heading ``theta`` (rad)."""
    lay = wheel_layout(params)
    return np.asarray(position, dtype=float) + _mm(lay["centres"], _rot(float(theta)).T)


def platform_com(
    params: RobotParams | None = None, theta: float = 0.0, position=(0.0, 0.0), scale: float = 1.0
) -> np.ndarray:
    """Global position of ``W1`` (platform centre of mass, body offset ``(-l, -l)``, Eq 3).

    ``scale`` enlarges the offset for drawing.
    """
    p = _params(params)
    return np.asarray(position, dtype=float) + _mm(_rot(float(theta)), scale * np.array([-p.l, -p.l]))


def _num(v: float) -> str:
    """Compact number for labels: 0.05, 3.1, 6.25$\\times10^{-4}$."""
    if v != 0.0 and (abs(v) < 1e-3 or abs(v) >= 1e4):
        e = math.floor(detmath.log10(abs(v)))
        m = v / pow10(e)
        return f"{m:.3g}$\\times10^{{{e}}}$"
    return f"{v:g}"


def _l_scale(p: RobotParams) -> int:
    """Integer enlargement of ``l`` so that the drawn ``|W W1|`` stays visible."""
    true = math.sqrt(2.0) * p.l
    if true <= 0.0 or true >= _MIN_COM_FRACTION * p.d:
        return 1
    return math.ceil(_MIN_COM_FRACTION * p.d / true)


# ----------------------------------------------------------------------------- style / output


def _new_figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


# ----------------------------------------------------------------------------- Fig. 1


def _dim(ax, a, b, text, offset, *, color="0.15", fs=9, text_offset=None, ha="center", va="center"):
    """Dimension line between points a and b, shifted by ``offset`` (a vector), with extension lines."""
    a, b, off = np.asarray(a, float), np.asarray(b, float), np.asarray(offset, float)
    a2, b2 = a + off, b + off
    if _norm(off) > 0:
        for p, q in ((a, a2), (b, b2)):
            ext = q + 0.15 * off
            ax.plot([p[0], ext[0]], [p[1], ext[1]], color=color, lw=0.6, zorder=7)
    ax.annotate(
        "",
        xy=b2,
        xytext=a2,
        zorder=7,
        arrowprops=dict(arrowstyle="<|-|>", color=color, lw=0.9, shrinkA=0, shrinkB=0, mutation_scale=8),
    )
    mid = 0.5 * (a2 + b2) + (np.zeros(2) if text_offset is None else np.asarray(text_offset, float))
    ax.text(
        mid[0],
        mid[1],
        text,
        ha=ha,
        va=va,
        fontsize=fs,
        color=color,
        zorder=8,
        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.9),
    )


def _arc(ax, centre, radius, a0, a1, *, color="0.15", lw=0.9, arrow=True):
    """Arc from angle a0 to a1 (rad) with an arrow head at a1."""
    t = np.linspace(a0, a1, 60)
    xs = centre[0] + radius * _libm.cos(t)
    ys = centre[1] + radius * _libm.sin(t)
    ax.plot(xs[:-3], ys[:-3], color=color, lw=lw)
    if arrow:
        ax.annotate(
            "",
            xy=(xs[-1], ys[-1]),
            xytext=(xs[-4], ys[-4]),
            arrowprops=dict(arrowstyle="-|>", color=color, lw=lw, shrinkA=0, shrinkB=0, mutation_scale=8),
        )
    else:
        ax.plot(xs[-4:], ys[-4:], color=color, lw=lw)


def _frame_arrow(ax, start, vec, label, *, color, lw=1.6, label_pad=0.0, fs=12):
    start = np.asarray(start, float)
    end = start + np.asarray(vec, float)
    ax.annotate(
        "",
        xy=end,
        xytext=start,
        arrowprops=dict(arrowstyle="-|>", color=color, lw=lw, shrinkA=0, shrinkB=0, mutation_scale=14),
    )
    u = np.asarray(vec, float) / _norm(vec)
    pos = end + label_pad * u
    ax.text(pos[0], pos[1], label, color=color, fontsize=fs, ha="center", va="center")


def _draw_wheel(ax, centre, plane, roller, r, width, *, n_rollers=7):
    """Top view of a Mecanum wheel: rectangle 2r x width along ``plane``, rollers along ``roller``."""
    from matplotlib.patches import Polygon

    plane = np.asarray(plane, float)
    normal = np.array([-plane[1], plane[0]])
    hw = 0.5 * width
    corners = np.array([centre + sa * r * plane + sb * hw * normal for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    body = Polygon(corners, closed=True, fc="#3a3a3a", ec="black", lw=1.0, zorder=4)
    ax.add_patch(body)
    # slanted roller lines parallel to the contact roller axis, clipped to the wheel
    rol = np.asarray(roller, float)
    ortho = np.array([-rol[1], rol[0]])
    span = r + hw
    for k in np.linspace(-1.0, 1.0, n_rollers):
        c = centre + k * span * ortho / max(abs(_mm(ortho, normal)), abs(_mm(ortho, plane))) * 0.72
        a, b = c - 2 * span * rol, c + 2 * span * rol
        (ln,) = ax.plot([a[0], b[0]], [a[1], b[1]], color="#d9d9d9", lw=1.6, zorder=5, solid_capstyle="butt")
        ln.set_clip_path(body)
    return corners


def draw_robot_geometry(params: RobotParams | None = None, theta_deg: float = 20.0):
    """Fig. 1: top view of the AMR drawn from ``params`` (default: Table 2) at heading ``theta_deg``.

    Returns a Matplotlib ``Figure`` (Agg canvas, no pyplot).  The drawn geometry is
    attached as ``fig.geometry``: a dict with ``W`` (2,), ``W1`` (2,, as drawn, with
    ``l`` enlarged by ``l_scale``), ``W1_true`` (2,), ``wheel_centres`` (4, 2),
    ``rollers`` (4, 2), ``planes`` (4, 2), ``theta`` (rad), ``l_scale`` (int), all
    in metres in the global frame of the drawing; ``fig.wheel_centres`` is the same
    (4, 2) array.
    """
    p = _params(params)
    theta_deg = float(theta_deg)
    if not math.isfinite(theta_deg):
        raise ValueError(f"theta_deg={theta_deg!r} is not finite")
    th = math.radians(theta_deg)
    R = _rot(th)
    lay = wheel_layout(p)
    extent = p.d + p.r  # robot radius on the drawing
    W = np.array([1.95 * extent, 1.32 * extent])
    centres = W + _mm(lay["centres"], R.T)
    rollers = _mm(lay["rollers"], R.T)
    planes = _mm(lay["planes"], R.T)
    ls = _l_scale(p)
    W1 = platform_com(p, th, W, scale=ls)
    W1_true = platform_com(p, th, W)
    width = _WHEEL_WIDTH * p.r
    ex, ey = R[:, 0], R[:, 1]
    sa = max(p.r, 0.2 * p.d)  # size of the small annotations

    with style_context():
        # the report column's width at 800 px (style.FIG_WIDTH_IN): the report shows every text at its
        # own size; the notes beneath wrapped to it
        fig = _new_figure((FIG_WIDTH_IN, 9.8))
        ax = fig.add_axes([0.01, 0.265, 0.98, 0.685])
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_xlim(-0.25 * extent, 3.75 * extent)
        ax.set_ylim(-0.22 * extent, 2.8 * extent)

        from matplotlib.patches import Circle

        # --- global frame and position of W
        blue, red = "#1f4e9a", "#b22222"
        _frame_arrow(ax, (0, 0), (3.5 * extent, 0), "$X$", color="black", label_pad=0.09 * extent)
        _frame_arrow(ax, (0, 0), (0, 2.62 * extent), "$Y$", color="black", label_pad=0.08 * extent)
        ax.text(-0.09 * extent, -0.09 * extent, "$O$", fontsize=11, ha="center", va="center")
        ax.plot([W[0], W[0]], [0, W[1]], color="0.55", lw=0.8, ls=(0, (4, 3)), zorder=1)
        ax.plot([0, W[0]], [W[1], W[1]], color="0.55", lw=0.8, ls=(0, (4, 3)), zorder=1)
        ax.text(W[0], -0.1 * extent, "$x_w$", fontsize=11, ha="center", va="center")
        ax.text(-0.11 * extent, W[1], "$y_w$", fontsize=11, ha="center", va="center")

        # --- chassis, arms, wheels
        ax.add_patch(Circle(W, 0.84 * p.d, fc="#e8eef7", ec="#6b7c99", lw=1.2, zorder=2))
        for c in centres:
            ax.plot([W[0], c[0]], [W[1], c[1]], color="#6b7c99", lw=1.0, ls=(0, (5, 3)), zorder=3)
        for i, (c, pl, ro) in enumerate(zip(centres, planes, rollers, strict=True)):
            _draw_wheel(ax, c, pl, ro, p.r, width)
            # number beside the wheel, on the side the wheel rolls towards for tau_i < 0
            tag = c - pl * (p.r + 0.55 * sa)
            if i == 1 and _mm(tag - c, ex) > 0:  # wheel 2: away from the d mark (+X_r side)
                tag = c + pl * (p.r + 0.55 * sa)
            ax.text(
                tag[0],
                tag[1],
                f"{i + 1}",
                fontsize=10,
                ha="center",
                va="center",
                zorder=6,
                bbox=dict(boxstyle="circle,pad=0.18", fc="white", ec="black", lw=0.8),
            )

        # --- body frame
        _frame_arrow(ax, W, 1.35 * extent * ex, "$X_r$", color=blue, label_pad=0.09 * extent)
        _frame_arrow(ax, W, 1.35 * extent * ey, "$Y_r$", color=blue, label_pad=0.09 * extent)

        # heading angle theta_w (reference: parallel to X through W), outside the wheels
        r_arc = p.d + 0.5 * width + 0.75 * sa
        ax.plot([W[0], W[0] + r_arc + 0.9 * sa], [W[1], W[1]], color="0.35", lw=0.8, ls=(0, (2, 2)), zorder=3)
        if abs(th) > 1e-9:
            _arc(ax, W, r_arc, 0.0, th, color=blue)
        mid = 0.5 * th
        lab = W + (r_arc + 0.25 * sa) * np.array([detmath.cos(mid), detmath.sin(mid)])
        ax.text(
            lab[0],
            lab[1],
            rf"$\theta_w = {theta_deg:g}^\circ$",
            color=blue,
            fontsize=11,
            ha="left",
            va="center",
            zorder=7,
            bbox=dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.9),
        )

        # --- W and W1 with the l legs: W -> W + l(-ex) -> W1
        knee = W - ls * p.l * ex
        if p.l > 0:
            ax.plot([W[0], knee[0], W1[0]], [W[1], knee[1], W1[1]], color=red, lw=1.1, zorder=6)
            ax.plot([W[0], W1[0]], [W[1], W1[1]], color=red, lw=0.9, ls=(0, (3, 2)), zorder=6)
        ax.plot(*W, "o", color="black", ms=5, zorder=8)
        ax.plot(*W1, "o", color=red, ms=5, zorder=8)
        ax.text(W[0] + 0.05 * p.d, W[1] + 0.075 * p.d, "$W$", fontsize=12, ha="left", va="bottom", zorder=8)
        w1lab = W1 + 0.1 * p.d * (-ey)
        ax.text(w1lab[0], w1lab[1], "$W_1$", color=red, fontsize=12, ha="center", va="top", zorder=8)
        ax.text(
            w1lab[0],
            w1lab[1] - 0.27 * p.d,
            r"$|WW_1| = \sqrt{2}\,l$",
            color=red,
            fontsize=9,
            ha="center",
            va="bottom",
            zorder=8,
        )
        if p.l > 0:
            la = W + 0.5 * (knee - W) + 0.085 * p.d * ey
            ax.text(la[0], la[1], "$l$", color=red, fontsize=11, ha="center", va="center", zorder=8)
            lb = knee + 0.5 * (W1 - knee) - 0.085 * p.d * ex
            ax.text(lb[0], lb[1], "$l$", color=red, fontsize=11, ha="center", va="center", zorder=8)

        # --- d on the arm to wheel 2 (-Y_r side)
        c2 = centres[1]
        arm = (c2 - W) / _norm(c2 - W)
        side = np.array([-arm[1], arm[0]])
        side = -side if _mm(side, ex) < 0 else side  # put the mark on the +X_r side of the arm
        _dim(ax, W, c2, f"$d$ = {_num(p.d)} m", 0.28 * p.d * side, text_offset=0.2 * p.d * side, fs=9)

        # --- r on wheel 4 (+Y_r side): half the wheel length, marked outside the wheel
        c4 = centres[3]
        pl4 = planes[3]
        out4 = (c4 - W) / _norm(c4 - W)
        _dim(
            ax,
            c4,
            c4 + p.r * pl4,
            f"$r$ = {_num(p.r)} m",
            out4 * (0.5 * width + 0.22 * p.r),
            text_offset=out4 * 0.42 * p.r + pl4 * 0.15 * p.r,
            fs=9,
        )

        # --- psi at wheel 3 (-X_r side): angle between the radius (axle) and the roller axis
        c3 = centres[2]
        out3 = (c3 - W) / _norm(c3 - W)
        ro3 = rollers[2] if _mm(rollers[2], out3) > 0 else -rollers[2]
        L = 2.3 * sa
        ax.plot(
            [c3[0], c3[0] + L * out3[0]], [c3[1], c3[1] + L * out3[1]], color="0.2", lw=0.8, ls=(0, (4, 2)), zorder=6
        )
        ax.plot(
            [c3[0] - 0.6 * L * ro3[0], c3[0] + L * ro3[0]],
            [c3[1] - 0.6 * L * ro3[1], c3[1] + L * ro3[1]],
            color="#2e7d32",
            lw=1.1,
            ls=(0, (6, 2, 1, 2)),
            zorder=6,
        )
        a_out = detmath.atan2(out3[1], out3[0])
        a_rol = detmath.atan2(ro3[1], ro3[0])
        da = (a_rol - a_out + math.pi) % (2 * math.pi) - math.pi
        _arc(ax, c3, 1.75 * sa, a_out, a_out + da, color="#2e7d32")
        am = a_out + 0.5 * da
        txt = c3 + 2.15 * sa * np.array([detmath.cos(am), detmath.sin(am)])
        ang = math.degrees(math.pi / 4 - p.psi)
        ax.text(
            txt[0],
            txt[1],
            rf"$\pi/4-\psi = {ang:g}^\circ$" + "\n" + rf"($\psi = {math.degrees(p.psi):g}^\circ$)",
            color="#2e7d32",
            fontsize=9,
            ha="right" if detmath.cos(am) < 0 else "left",
            va="center",
            zorder=7,
        )
        rl = c3 + L * ro3
        rl = rl + 0.25 * sa * ro3
        ax.text(
            rl[0],
            rl[1],
            "roller axis",
            color="#2e7d32",
            fontsize=8.5,
            ha="center",
            va="top" if ro3[1] < 0 else "bottom",
            zorder=7,
        )

        # --- captions: title, parameters, conventions
        fig.text(0.5, 0.98, FIG1_TITLE, ha="center", va="top", fontsize=10.5, weight="bold")
        scale_note = f"$W_1$ offset drawn $\\times${ls} ($l$ not to scale)" if ls > 1 else "$W_1$ offset to scale"
        params_txt = (
            f"RobotParams (config/config.yaml = Table 2):  $r$ = {_num(p.r)} m,  $d$ = {_num(p.d)} m,  "
            f"$l$ = {_num(p.l)} m,  $m_1$ = {_num(p.m1)} kg,  $m_2$ = {_num(p.m2)} kg,\n"
            f"$I_1$ = {_num(p.I1)} kg m$^2$,  $I_2$ = {_num(p.I2)} kg m$^2$,  "
            f"$\\psi$ = {math.degrees(p.psi):g}°;  example heading $\\theta_w$ = {theta_deg:g}°.\n"
            f"To scale except: {scale_note}; wheel width ({_WHEEL_WIDTH:g} $r$) illustrative."
        )
        fig.text(0.035, 0.262, params_txt, ha="left", va="top", fontsize=8.6, linespacing=1.6)
        notes = (
            "•  $W_1$ = platform centre of mass at body offset $(-l,-l)$, so $|WW_1| = \\sqrt{2}\\,l$: this is what\n"
            "    $I_{13} = m_2 l(\\sin\\theta_w+\\cos\\theta_w)$, $I_{23} = m_2 l(\\sin\\theta_w-\\cos\\theta_w)$ "
            "and the $m_2\\,2l^2$ of $I_{33}$ (Eq 3)\n"
            "    imply (Table 1 calls $l$ the W–W$_1$ distance).\n"
            "•  Row $i$ of $T(w)$ (Eq 5): force $\\sqrt{2}\\,\\tau_i/r$ along the contact roller axis (a ±45° body\n"
            "    diagonal, drawn as the roller lines, 45° to the wheel plane) and moment\n"
            "    $-\\sqrt{2}\\,d\\sin(\\pi/4-\\psi)\\,\\tau_i/r$ about $W$. "
            "A wheel at distance $d$ gives that moment when the angle\n"
            "    between its radius and its roller axis is $\\pi/4-\\psi$: for the code's $\\psi = 0$ the wheels "
            "sit on the\n"
            "    body axes and the lever arm is $d$ ($\\psi = -45°$ would be the square layout). Wheel planes "
            "drawn\n"
            "    at +45° to the roller axis (tangential for ψ = 0); Eq (5) leaves them free."
        )
        fig.text(0.035, 0.19, notes, ha="left", va="top", fontsize=8.3, linespacing=1.55)

    fig.geometry = {
        "W": W,
        "W1": W1,
        "W1_true": W1_true,
        "wheel_centres": centres,
        "rollers": rollers,
        "planes": planes,
        "theta": th,
        "l_scale": ls,
    }
    fig.wheel_centres = centres
    return fig


# ----------------------------------------------------------------------------- Fig. 2


def _block(ax, x0, y0, w, h, title, body="", *, fc="#eef3fb", ec="#34495e", fs=8.5, title_fs=9.5, lw=1.2):
    from matplotlib.patches import FancyBboxPatch

    ax.add_patch(
        FancyBboxPatch((x0, y0), w, h, boxstyle="round,pad=0,rounding_size=0.12", fc=fc, ec=ec, lw=lw, zorder=2)
    )
    cx = x0 + 0.5 * w
    if body:
        ax.text(cx, y0 + h - 0.13, title, ha="center", va="top", fontsize=title_fs, weight="bold", zorder=3)
        ax.text(cx, y0 + 0.5 * (h - 0.32), body, ha="center", va="center", fontsize=fs, linespacing=1.45, zorder=3)
    else:
        ax.text(cx, y0 + 0.5 * h, title, ha="center", va="center", fontsize=title_fs, weight="bold", zorder=3)
    return {"l": x0, "r": x0 + w, "b": y0, "t": y0 + h, "cx": cx, "cy": y0 + 0.5 * h}


def _wire(
    ax,
    pts,
    label=None,
    *,
    at=None,
    offset=(0.0, 0.0),
    ha="center",
    va="bottom",
    color="#222222",
    fs=8.5,
    arrow=True,
    lw=1.2,
):
    """Polyline signal wire through ``pts`` with an arrow head at the end and a label.

    ``at`` = index of the segment the label belongs to (default: the last), placed at
    its midpoint plus ``offset``.
    """
    pts = [np.asarray(p, float) for p in pts]
    for a, b in zip(pts[:-2], pts[1:-1], strict=True):
        ax.plot([a[0], b[0]], [a[1], b[1]], color=color, lw=lw, zorder=1, solid_capstyle="butt")
    a, b = pts[-2], pts[-1]
    if arrow:
        ax.annotate(
            "",
            xy=b,
            xytext=a,
            zorder=1,
            arrowprops=dict(arrowstyle="-|>", color=color, lw=lw, shrinkA=0, shrinkB=0, mutation_scale=13),
        )
    else:
        ax.plot([a[0], b[0]], [a[1], b[1]], color=color, lw=lw, zorder=1)
    if label:
        k = len(pts) - 2 if at is None else at
        m = 0.5 * (pts[k] + pts[k + 1]) + np.asarray(offset, float)
        ax.text(
            m[0],
            m[1],
            label,
            ha=ha,
            va=va,
            fontsize=fs,
            color=color,
            zorder=4,
            bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.95),
        )


def _dot(ax, p, color="#222222"):
    ax.plot([p[0]], [p[1]], "o", color=color, ms=4.5, zorder=3)


def draw_architecture(config=None):
    """Fig. 2: block diagram of the implemented AFHSM closed loop.

    Controller settings shown in the blocks (sigma, tau_wheel_max, eta, centres,
    rate, uncertainty) are read from ``config`` (a dict, a path, or None = the
    default configuration).  Returns a Matplotlib ``Figure`` (Agg, no pyplot).
    """
    from ..config import resolve_config

    cfg = resolve_config(config)
    ctl = cfg["control"]
    sigma = float(ctl["sigma"])
    tmax = float(ctl["tau_wheel_max"])
    eta = float(ctl["adaptation_rate"])
    margin = float(ctl["gain_margin"])
    rate = float(ctl["rate_hz"])
    cent = ", ".join(f"{c:g}" for c in ctl["fuzzy_centres"])
    unc = float(cfg["uncertainty"])
    dirs = cfg.get("uncertainty_direction", {})
    facs = {k: 1.0 + unc * float(dirs.get(k, 1.0)) for k in ("d", "m2", "I2")}
    if len(set(facs.values())) == 1:
        true_txt = r"true $d, m_2, I_2$" + f"\n= {facs['d']:g} × nominal"
    else:
        true_txt = rf"true $d$×{facs['d']:g}, $m_2$×{facs['m2']:g}," + "\n" + rf"$I_2$×{facs['I2']:g}"
    surf = ctl.get("surface", "eq48")
    adapt = ctl.get("adaptation", "derived")
    s2_txt = (
        r"$S_2 = \dot S_1 + S_1$" + "\n" + r"$\ \ \ \ = e_2 + e_1$ (Eq 48)"
        if surf == "eq48"
        else r"$S_2 = \dot S_1 - S_1$" + "\n" + r"$\ \ \ \ = e_2 - e_1$ (Eq 26)"
    )
    ad_sign = "" if adapt == "derived" else "-"
    ad_note = "sign from V of Eq 46" if adapt == "derived" else "sign as printed, Eq 53"

    # Four columns on the report column's width at 800 px (style.FIG_WIDTH_IN): the report shows it
    # at its own size, every text at its own point size (8.5 pt or more).
    #   top:     notes                              | Adaptive law (E)
    #   row 1:   Desired traj. (A) -> Tracking errors (B) -> Sliding surfaces (C) -> Fuzzy estimator (D)
    #   row 2:   Control law (G, three columns)                                  -> Range reduction (Hb)
    #   row 3:   Nominal model (F) <- AMR plant (K) <- Saturation (J) <- Wheel-torque map (I)
    W_, H_ = FIG_WIDTH_IN, 10.1
    with style_context():
        fig = _new_figure((W_, H_))
        ax = fig.add_axes([0, 0, 1, 1])
        ax.set_xlim(0, W_)
        ax.set_ylim(0, H_)
        ax.set_axis_off()

        bw, gap, x_start = 1.48, 0.56, 0.22
        col = [x_start + k * (bw + gap) for k in range(4)]
        y3, h3 = 0.72, 1.75  # actuator / plant row
        y2, h2 = 3.27, 1.3  # control law row
        y1, h1 = 5.42, 1.7  # error / surface / estimator row
        y0, h0 = 7.72, 1.4  # adaptive law
        yb, xl, yfb = 0.34, 0.09, 7.5  # feedback wire: bottom, left edge, over the error row

        c_ref, c_ctl, c_fz, c_act, c_pl = "#e6f4ea", "#eef3fb", "#fdf0e0", "#fff8d6", "#f4e4e4"

        A = _block(
            ax,
            col[0],
            y1,
            bw,
            h1,
            "Desired trajectory",
            "cubic splines through\nthe waypoints\n(Tables 3, 5)\n"
            r"$w_d,\ \dot w_d,\ \ddot w_d$  ($C^2$)",
            fc=c_ref,
        )
        B = _block(
            ax,
            col[1],
            y1,
            bw,
            h1,
            "Tracking errors",
            r"$e_1 = w - w_d$  (Eq 21)" + "\n" + r"$e_2 = \dot w - \dot w_d$  (Eq 22)",
            fc=c_ctl,
        )
        C = _block(ax, col[2], y1, bw, h1, "Sliding surfaces", r"$S_1 = e_1$  (Eq 25)" + "\n" + s2_txt, fc=c_ctl)
        D = _block(
            ax,
            col[3],
            y1,
            bw,
            h1,
            "Fuzzy estimator",
            r"$\hat\lambda_d = \psi_d(S_1,S_2)\,\Lambda_d$"
            + "\n(Eqs 32–37)\n7 Gaussian rules\n(Eqs 57–64)\n"
            + "\n".join(textwrap.wrap(f"c = [{cent}]", 20)),
            fc=c_fz,
        )
        E = _block(
            ax,
            col[3],
            y0,
            bw,
            h0,
            "Adaptive law",
            rf"$\dot\Lambda_d = {ad_sign}\eta\,\psi_d^T S_2$" + f"\n$\\eta$ = {eta:g} 1/s²\n({ad_note})",
            fc=c_fz,
        )
        G = _block(
            ax,
            col[0],
            y2,
            col[2] + bw - col[0],
            h2,
            "Control law (Eq 44)",
            r"$\tau_w = -e_1 - e_2 - S_2 - \gamma\,\mathrm{sign}(S_2) - \hat\lambda_d - p + \ddot w_d$"
            + "\n"
            + f"γ per axis from the a-priori bound of Eq (55) × {margin:g} margin;\n"
            f"computed at {rate:g} Hz, zero-order hold",
            fc=c_ctl,
        )
        Hb = _block(
            ax,
            col[3],
            y2,
            bw,
            h2,
            "Range reduction",
            r"$\tau_{local} = \tau_w\,/\,(1+\sigma)$" + f"\n(Eq 29),  σ = {sigma:g}",
            fc=c_act,
        )
        I_ = _block(
            ax,
            col[3],
            y3,
            bw,
            h3,
            "Wheel-torque map",
            r"$\tau_{wheel} =$"
            + "\n"
            + r"$r\,T(T^TT)^{-1} I\,\tau_{local}$"
            + "\n"
            + r"nominal $I(w)$, $T(w)$"
            + "\n(Eq 19 inverted)",
            fc=c_act,
        )
        J = _block(
            ax,
            col[2],
            y3,
            bw,
            h3,
            "Saturation (Eq 27)",
            r"each wheel: $|\tau_i| \leq \tau_{max}$" + f"\n$\\tau_{{max}}$ = {tmax:g} N m\n"
            r"($\Delta\tau$ of Eq 28)",
            fc=c_act,
        )
        K = _block(
            ax,
            col[1],
            y3,
            bw,
            h3,
            "AMR plant (Eq 1)",
            r"$I\ddot w + C\dot w + T^TFf$"
            + "\n"
            + r"$\ \ \ = T^T\tau + \delta$"
            + "\n"
            + r"$\tau = \bar\tau_s / r$ (Eq 9),"
            + "\nCoulomb $f$; "
            + true_txt
            + "\nintegrated by RK4",
            fc=c_pl,
        )
        F_ = _block(
            ax,
            col[0],
            y3,
            bw,
            h3,
            "Nominal model",
            r"$p = I^{-1}(-C\dot w - T^TFf)$" + "\n(Eq 18), Table 2\nvalues, " + r"measured $w,\ \dot w$",
            fc=c_ctl,
        )

        # AFHSM-only group: the estimator and its adaptive law, the caption inside, above the law
        from matplotlib.patches import FancyBboxPatch

        gx0, gy0, gx1, gy1 = D["l"] - 0.12, D["b"] - 0.12, D["r"] + 0.12, E["t"] + 0.62
        ax.add_patch(
            FancyBboxPatch(
                (gx0, gy0),
                gx1 - gx0,
                gy1 - gy0,
                boxstyle="round,pad=0,rounding_size=0.15",
                fc="none",
                ec="#c0661b",
                lw=1.2,
                ls=(0, (5, 3)),
                zorder=1,
            )
        )
        ax.text(
            0.5 * (gx0 + gx1),
            gy1 - 0.07,
            "AFHSM only — classical\nSM runs the same loop\n" + r"with $\hat\lambda_d \equiv 0$",
            ha="center",
            va="top",
            fontsize=8.5,
            color="#c0661b",
            style="italic",
            linespacing=1.3,
            zorder=4,
        )

        ym1 = A["cy"]
        # error row: A -> B -> C -> D, and D <-> E upwards
        _wire(ax, [(A["r"], ym1), (B["l"], ym1)], r"$w_d,$" + "\n" + r"$\dot w_d$", offset=(0, 0.06))
        _wire(ax, [(B["r"], ym1), (C["l"], ym1)], r"$e_1,\ e_2$", offset=(0, 0.06))
        _wire(ax, [(C["r"], ym1), (D["l"], ym1)], r"$S_1,\ S_2$", offset=(-0.05, 0.06))
        _wire(
            ax,
            [(D["cx"] - 0.45, D["t"]), (D["cx"] - 0.45, E["b"])],
            r"$\psi_d$",
            offset=(-0.1, 0),
            ha="right",
            va="center",
        )
        _wire(
            ax,
            [(D["cx"] + 0.45, E["b"]), (D["cx"] + 0.45, D["t"])],
            r"$\Lambda_d$",
            offset=(0.1, 0),
            ha="left",
            va="center",
        )
        # S2 to the adaptive law, up from the surfaces
        _wire(
            ax,
            [(C["cx"] + 0.5, C["t"]), (C["cx"] + 0.5, E["cy"]), (E["l"], E["cy"])],
            r"$S_2$",
            at=1,
            offset=(0, 0.05),
        )
        # into the control law
        _wire(ax, [(A["cx"], A["b"]), (A["cx"], G["t"])], r"$\ddot w_d$", offset=(0.12, 0.0), ha="left", va="center")
        _wire(
            ax,
            [(C["cx"], C["b"]), (C["cx"], G["t"])],
            r"$e_1,\ e_2,\ S_2$",
            offset=(-0.12, 0.0),
            ha="right",
            va="center",
        )
        xj, yj = G["r"] - 0.3, G["t"] + 0.3  # round Range reduction, into the law's top
        _wire(
            ax,
            [(D["l"] + 0.35, D["b"]), (D["l"] + 0.35, yj), (xj, yj), (xj, G["t"])],
            r"$\hat\lambda_d$",
            at=0,
            offset=(0.1, -0.04),
            ha="left",
            va="center",
        )
        _wire(ax, [(F_["cx"], F_["t"]), (F_["cx"], G["b"])], r"$p$", offset=(0.12, 0.0), ha="left", va="center")
        # actuator chain
        _wire(ax, [(G["r"], G["cy"]), (Hb["l"], Hb["cy"])], r"$\tau_w$", offset=(0, 0.06))
        _wire(
            ax,
            [(Hb["cx"], Hb["b"]), (I_["cx"], I_["t"])],
            r"$\tau_{local}$",
            offset=(0.12, 0.0),
            ha="left",
            va="center",
        )
        ym3 = I_["cy"]
        _wire(ax, [(I_["l"], ym3), (J["r"], ym3)], r"$\tau_{wheel}$" + "\n(×4)", offset=(0, 0.06))
        _wire(ax, [(J["l"], ym3), (K["r"], ym3)], r"$\bar\tau_s$" + "\n(limit)", offset=(0, 0.06))
        # disturbance into the plant
        _wire(
            ax,
            [(K["cx"] + 0.55, G["b"] - 0.22), (K["cx"] + 0.55, K["t"])],
            r"$\delta(t)$ (Eq 10)",
            offset=(0.12, 0.02),
            ha="left",
            va="center",
            color="#8b1a1a",
        )
        # measured state: K -> F, and back to the errors around the left edge
        jx = 0.5 * (F_["r"] + K["l"])
        _wire(ax, [(K["l"], ym3), (F_["r"], ym3)], r"$w,\ \dot w$", offset=(0, 0.06))
        _dot(ax, (jx, ym3))
        _wire(
            ax,
            [(jx, ym3), (jx, yb), (xl, yb), (xl, yfb), (B["cx"], yfb), (B["cx"], B["t"])],
            r"measured $w,\ \dot w$ (feedback)",
            at=1,
            offset=(0, 0.05),
        )

        # notes in the free corner
        ax.text(
            col[0] + 0.05,
            E["t"],
            "Signals are 3-vectors $[x, y, \\theta]$\n(accelerations in m/s², rad/s²)\n"
            "except the 4 wheel torques (N m).\n"
            "Controller: nominal Table 2\nparameters; plant: perturbed.",
            ha="left",
            va="top",
            fontsize=8.5,
            color="0.25",
            linespacing=1.45,
        )

        fig.text(0.5, 0.99, FIG2_TITLE, ha="center", va="top", fontsize=11, weight="bold")
    return fig


# ----------------------------------------------------------------------------- files / CLI


def save_diagrams(
    out_dir,
    formats: Sequence[str] = FORMATS,
    *,
    params: RobotParams | None = None,
    theta_deg: float = 20.0,
    config=None,
) -> list[Path]:
    """Write ``fig01.<fmt>`` (Fig. 1) and ``fig02.<fmt>`` (Fig. 2) into ``out_dir``.

    Returns the written paths in the order fig01 (each format), fig02 (each
    format).  Files are written atomically; PNGs are byte-identical across runs.
    """
    formats = tuple(formats)
    if not formats:
        raise ValueError("formats is empty")
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown figure format {fmt!r} (supported: {', '.join(FORMATS)})")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    makers = (lambda: draw_robot_geometry(params, theta_deg), lambda: draw_architecture(config))
    for stem, make in zip(STEMS, makers, strict=True):
        with style_context():
            fig = make()
            for fmt in formats:
                path = out / f"{stem}.{fmt}"
                save_atomic(fig, path, fmt)
                written.append(path)
    return written


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm paper diagram``."""
    ap = argparse.ArgumentParser(
        prog="afhsm paper diagram",
        description="Reads the config; writes Figures 1 (robot geometry) and 2 (control architecture), redrawn from the code's parameters (PNG + PDF).",
    )
    output(ap, "--out", required=True, help="output folder")
    ap.add_argument("--formats", default=",".join(FORMATS), help="comma-separated: png,pdf")
    ap.add_argument("--theta-deg", type=float, default=20.0, help="example heading of Fig. 1, degrees")
    ap.add_argument("--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else config/config.yaml)")
    return ap


@command("afhsm paper diagram")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out, folder=True)  # before any rendering, not after it
    from ..config import resolve_config

    params = RobotParams.from_config(resolve_config(args.config)["robot"])
    formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())
    for p in save_diagrams(args.out, formats, params=params, theta_deg=args.theta_deg, config=args.config):
        print(p)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
