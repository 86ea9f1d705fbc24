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

The figures are data drawn by a small kit: :mod:`~afhsm.study.paper.fig1_data` (what is drawn at which
point of the geometry, :mod:`~afhsm.study.paper.robot_geometry`) and :mod:`~afhsm.study.paper.fig2_data` (the
blocks and the wires' routes), both drawn by the generic drawers of :mod:`~afhsm.study.paper.diagram_kit`.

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

from ...numerics import detmath
from ...physics.model import RobotParams
from ...plumbing._cli import command, output
from ...plumbing._io import check_output
from ...render.style import FIG_WIDTH_IN, save_atomic, style_context
from . import fig1_data, fig2_data
from .diagram_kit import DPI, coordinate, draw_items, draw_wires, fill, group_box, new_figure, place_blocks  # noqa: F401
from .robot_geometry import (
    WHEEL_WIDTH,
    l_scale,
    label_number,
    norm2,
    platform_com,
    robot_params,
    rotation,
    small_matmul,
    wheel_centres,
    wheel_layout,
)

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
STEMS = ("fig01", "fig02")


# ----------------------------------------------------------------------------- Fig. 1


def _fig1_anchors(p: RobotParams, theta_deg: float) -> dict:
    """The points, vectors, lengths and flags :data:`afhsm.study.paper.fig1_data.ITEMS` names, in metres
    on the drawing (global frame), for the robot ``p`` at heading ``theta_deg``."""
    th = math.radians(theta_deg)
    R = rotation(th)
    lay = wheel_layout(p)
    extent = p.d + p.r  # robot radius on the drawing
    W = np.array([1.95 * extent, 1.32 * extent])
    centres = W + small_matmul(lay["centres"], R.T)
    rollers = small_matmul(lay["rollers"], R.T)
    planes = small_matmul(lay["planes"], R.T)
    ls = l_scale(p)
    W1 = platform_com(p, th, W, scale=ls)
    width = WHEEL_WIDTH * p.r
    ex, ey = R[:, 0], R[:, 1]
    sa = max(p.r, 0.2 * p.d)  # size of the small annotations
    a = {"W": W, "W1": W1, "W1_true": platform_com(p, th, W), "centres": centres, "rollers": rollers}
    a.update(planes=planes, theta=th, l_scale=ls, extent=extent, r=p.r, width=width, zero=0.0)
    a.update(has_theta=abs(th) > 1e-9, has_l=p.l > 0)
    # global frame and position of W
    a.update(O=(0, 0), X_axis=(3.5 * extent, 0), Y_axis=(0, 2.62 * extent), pad_X=0.09 * extent)
    a.update(pad_Y=0.08 * extent, O_label=(-0.09 * extent, -0.09 * extent))
    a.update(W_on_X=np.array([W[0], 0]), W_on_Y=np.array([0, W[1]]))
    a.update(xw_label=(W[0], -0.1 * extent), yw_label=(-0.11 * extent, W[1]), chassis=0.84 * p.d)
    # wheels and their numbers
    for i, (c, pl, ro) in enumerate(zip(centres, planes, rollers, strict=True)):
        tag = c - pl * (p.r + 0.55 * sa)
        if i == 1 and small_matmul(tag - c, ex) > 0:  # wheel 2: away from the d mark (+X_r side)
            tag = c + pl * (p.r + 0.55 * sa)
        a.update({f"c{i + 1}": c, f"pl{i + 1}": pl, f"ro{i + 1}": ro, f"tag{i + 1}": tag})
    # body frame and heading
    a.update(Xr_axis=1.35 * extent * ex, Yr_axis=1.35 * extent * ey)
    r_arc = p.d + 0.5 * width + 0.75 * sa
    a.update(r_arc=r_arc, theta_ref=np.array([W[0] + r_arc + 0.9 * sa, W[1]]))
    mid = 0.5 * th
    a["theta_label"] = W + (r_arc + 0.25 * sa) * np.array([detmath.cos(mid), detmath.sin(mid)])
    # W, W1 and the l legs
    knee = W - ls * p.l * ex
    w1lab = W1 + 0.1 * p.d * (-ey)
    a.update(knee=knee, W_label=(W[0] + 0.05 * p.d, W[1] + 0.075 * p.d), W1_label=w1lab)
    a.update(WW1_label=(w1lab[0], w1lab[1] - 0.27 * p.d))
    a.update(l_label_a=W + 0.5 * (knee - W) + 0.085 * p.d * ey, l_label_b=knee + 0.5 * (W1 - knee) - 0.085 * p.d * ex)
    # d on the arm to wheel 2, on the +X_r side of the arm
    c2 = centres[1]
    arm = (c2 - W) / norm2(c2 - W)
    side = np.array([-arm[1], arm[0]])
    side = -side if small_matmul(side, ex) < 0 else side
    a.update(d_offset=0.28 * p.d * side, d_text_offset=0.2 * p.d * side)
    # r on wheel 4
    c4, pl4 = centres[3], planes[3]
    out4 = (c4 - W) / norm2(c4 - W)
    a.update(r_end=c4 + p.r * pl4, r_offset=out4 * (0.5 * width + 0.22 * p.r))
    a["r_text_offset"] = out4 * 0.42 * p.r + pl4 * 0.15 * p.r
    # psi at wheel 3
    c3 = centres[2]
    out3 = (c3 - W) / norm2(c3 - W)
    ro3 = rollers[2] if small_matmul(rollers[2], out3) > 0 else -rollers[2]
    L = 2.3 * sa
    a.update(psi_radius=c3 + L * out3, psi_roller_a=c3 - 0.6 * L * ro3, psi_roller_b=c3 + L * ro3)
    a_out = detmath.atan2(out3[1], out3[0])
    a_rol = detmath.atan2(ro3[1], ro3[0])
    da = (a_rol - a_out + math.pi) % (2 * math.pi) - math.pi
    am = a_out + 0.5 * da
    a.update(psi_arc_r=1.75 * sa, a_out=a_out, psi_a1=a_out + da)
    a.update(psi_label=c3 + 2.15 * sa * np.array([detmath.cos(am), detmath.sin(am)]))
    a.update(psi_ha="right" if detmath.cos(am) < 0 else "left", roller_va="top" if ro3[1] < 0 else "bottom")
    rl = c3 + L * ro3
    a["roller_label"] = rl + 0.25 * sa * ro3
    return a


def _fig1_values(p: RobotParams, theta_deg: float, ls: int) -> dict:
    """The texts the labels of Figure 1 are filled with (:func:`afhsm.study.paper.diagram_kit.fill`)."""
    num = label_number
    scale_note = fill(fig1_data.SCALE_NOTE[1 if ls > 1 else 0], {"l_scale": f"{ls}"})
    v = {"title": FIG1_TITLE, "theta": f"{theta_deg:g}", "d": num(p.d), "r": num(p.r), "l": num(p.l)}
    v.update(m1=num(p.m1), m2=num(p.m2), I1=num(p.I1), I2=num(p.I2), psi=f"{math.degrees(p.psi):g}")
    v.update(ang=f"{math.degrees(math.pi / 4 - p.psi):g}", scale_note=scale_note, wheel_width=f"{WHEEL_WIDTH:g}")
    return v


def draw_robot_geometry(params: RobotParams | None = None, theta_deg: float = 20.0):
    """Fig. 1: top view of the AMR drawn from ``params`` (default: Table 2) at heading ``theta_deg``.

    Returns a Matplotlib ``Figure`` (Agg canvas, no pyplot).  The drawn geometry is
    attached as ``fig.geometry``: a dict with ``W`` (2,), ``W1`` (2,, as drawn, with
    ``l`` enlarged by ``l_scale``), ``W1_true`` (2,), ``wheel_centres`` (4, 2),
    ``rollers`` (4, 2), ``planes`` (4, 2), ``theta`` (rad), ``l_scale`` (int), all
    in metres in the global frame of the drawing; ``fig.wheel_centres`` is the same
    (4, 2) array.
    """
    p = robot_params(params)
    theta_deg = float(theta_deg)
    if not math.isfinite(theta_deg):
        raise ValueError(f"theta_deg={theta_deg!r} is not finite")
    a = _fig1_anchors(p, theta_deg)
    values = _fig1_values(p, theta_deg, a["l_scale"])
    extent = a["extent"]
    with style_context():
        # the report column's width at 800 px (style.FIG_WIDTH_IN): the report shows every text at its
        # own size; the notes beneath wrapped to it
        fig = new_figure((FIG_WIDTH_IN, 9.8))
        ax = fig.add_axes([0.01, 0.265, 0.98, 0.685])
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_xlim(-0.25 * extent, 3.75 * extent)
        ax.set_ylim(-0.22 * extent, 2.8 * extent)
        draw_items(ax, fig1_data.ITEMS, a, values)
        for x, y, text, style in fig1_data.CAPTIONS:
            fig.text(x, y, fill(text, values), **style)

    fig.geometry = {
        "W": a["W"],
        "W1": a["W1"],
        "W1_true": a["W1_true"],
        "wheel_centres": a["centres"],
        "rollers": a["rollers"],
        "planes": a["planes"],
        "theta": a["theta"],
        "l_scale": a["l_scale"],
    }
    fig.wheel_centres = a["centres"]
    return fig


# ----------------------------------------------------------------------------- Fig. 2


def _fig2_values(cfg: dict) -> dict:
    """The texts the blocks of Figure 2 are filled with: the controller settings of the configuration."""
    ctl = cfg["control"]
    unc = float(cfg["uncertainty"])
    dirs = cfg.get("uncertainty_direction", {})
    facs = {k: 1.0 + unc * float(dirs.get(k, 1.0)) for k in ("d", "m2", "I2")}
    true = fig2_data.TRUE_SAME if len(set(facs.values())) == 1 else fig2_data.TRUE_APART
    surf = ctl.get("surface", "eq48")
    adapt = ctl.get("adaptation", "derived")
    ad_sign, ad_note = fig2_data.ADAPTATION_TEXT["derived" if adapt == "derived" else "eq53"]
    cent = ", ".join(f"{c:g}" for c in ctl["fuzzy_centres"])
    v = {"sigma": f"{float(ctl['sigma']):g}", "tmax": f"{float(ctl['tau_wheel_max']):g}"}
    v.update(eta=f"{float(ctl['adaptation_rate']):g}", margin=f"{float(ctl['gain_margin']):g}")
    v.update(rate=f"{float(ctl['rate_hz']):g}", centres="\n".join(textwrap.wrap(f"c = [{cent}]", 20)))
    v.update(true=fill(true, {k: f"{f:g}" for k, f in facs.items()}), ad_sign=ad_sign, ad_note=ad_note)
    v["s2"] = fig2_data.S2_TEXT["eq48" if surf == "eq48" else "eq26"]
    return v


def draw_architecture(config=None):
    """Fig. 2: block diagram of the implemented AFHSM closed loop.

    Controller settings shown in the blocks (sigma, tau_wheel_max, eta, centres,
    rate, uncertainty) are read from ``config`` (a dict, a path, or None = the
    default configuration).  Returns a Matplotlib ``Figure`` (Agg, no pyplot).
    """
    from ...config import resolve_config

    values = _fig2_values(resolve_config(config))
    W_, H_ = FIG_WIDTH_IN, fig2_data.HEIGHT_IN
    with style_context():
        fig = new_figure((W_, H_))
        ax = fig.add_axes([0, 0, 1, 1])
        ax.set_xlim(0, W_)
        ax.set_ylim(0, H_)
        ax.set_axis_off()
        edges = place_blocks(ax, fig2_data.GRID, fig2_data.BLOCKS, values, fig2_data.COLOURS)
        for name, expr in fig2_data.POINTS:
            edges[name] = coordinate(expr, edges)
        group_box(ax, fig2_data.GROUP, edges)
        draw_wires(ax, fig2_data.WIRES, edges)
        notes = fig2_data.NOTES
        x, y = (coordinate(e, edges) for e in notes["at"])
        ax.text(x, y, notes["text"], **notes["style"])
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
    from ...config import resolve_config

    params = RobotParams.from_config(resolve_config(args.config)["robot"])
    formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())
    for p in save_diagrams(args.out, formats, params=params, theta_deg=args.theta_deg, config=args.config):
        print(p)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
