"""Paper Figures 3-22 regenerated from the simulation time series (NPZ files): the drawing.

Modules of one idea each: :mod:`~afhsm.study.paper.catalog` (which figures, their numbers,
file names and the controllers' styles), :mod:`~afhsm.study.paper.series` (the NPZ series
contract, :func:`load_series`), :mod:`~afhsm.study.paper.captions` (the agreement sentence of
each figure, from the verdicts), the drawing of each kind of figure
(:mod:`~afhsm.study.paper.trajectory_figures`: path and pose; :mod:`~afhsm.study.paper.error_figures`;
:mod:`~afhsm.study.paper.torque_figures`: generalised force and wheel torques) with the axes
helpers of :mod:`~afhsm.study.paper.axes_helpers`, and this one (one figure drawn and titled, the
figures of a scenario saved, the command line).

One scenario gives ten figures, in the paper's order (Sec 4.3); offsets from the
scenario's first figure, then the paper's numbers for triangle / convex:

* +0: ``xy`` XY path with heading arrows, start and waypoints (Fig 3 / Fig 13);
* +1..+3: ``pose`` x, y, theta against time (Figs 4-6 / 14-16);
* +4..+6: ``error`` tracking errors e = w - w_d (Figs 7-9 / 17-19);
* +7..+9: ``tau`` generalised force tau = T(w)' tau_wheel / r (N, N, N m), which the
  paper calls torques (Figs 10-12 / 20-22);

and one addition without a paper number, ``{scenario}_wheel_torques``: the four wheel
torques with the limit ±tau_max (``control.tau_wheel_max``, Eq 27).

The number of the XY figure is ``scenarios.<name>.first_figure`` of the config
(3 and 13); the files are then ``fig03.png`` ... ``fig12.png``.  A scenario
without a figure number gets descriptive names instead:
``{scenario}_xy``, ``{scenario}_pose_x`` ... ``{scenario}_error_theta``,
``{scenario}_tau_theta`` (see :func:`figure_specs`).

Presentation choices (the paper's figures are line plots; these keep them
readable when the two controllers differ by orders of magnitude, in greyscale
and for colour-blind readers):

* desired trajectory dotted black, SM dark vermillion dashed with open circles, AFHSM
  light sky blue solid with filled triangles (grey values 0.34 / 0.62,
  :func:`grey_value`; :data:`afhsm.render.style.CONTROLLER_STYLE`); where the two lines
  overlap at full scale, sparse staggered markers tell them apart and the thinner line
  lies on top of the wider one;
* every panel is fitted to its data (no head room for an inset);
* the XY figure gets an inset zooming on the largest tracking deviation when it is
  too small to see at full scale, placed where it covers no data; heading arrows are
  spread along the arc length and dropped where they would overlap (corners);
* the pose figures get a zoom panel beside the main one on the largest deviation once
  the initial transient has settled (:mod:`~afhsm.study.paper.trajectory_figures`), boxed on the main panel;
* error figures have two panels: the signed error on a symmetric-log scale (linear
  within about the smaller controller's RMS error, so both controllers stay
  visible; every decade ticked, and the 2 and 5 of a partial top decade) and, below,
  the running maximum of |e| over 0.5 s on a log scale; the intervals where AFHSM's
  Eq (55) condition fails (:func:`afhsm.study.estimator.runs.eq55_fail_intervals`) are shaded grey;
* torque and wheel figures draw the min-max envelope (SM hatched) and the centred
  0.5 s moving mean of the signal, both computed at the full control rate by
  ``afhsm run`` (:mod:`afhsm.physics.fullrate`, NPZ keys ``tau_mean``, ``tau_env_lo`` ...):
  the 10 ms samples of a 1 kHz switching signal alias.  The two means nearly
  coincide: SM's thin dashed one lies on AFHSM's wide solid one.  A side panel shows
  40 ms of the raw 1 kHz signal (NPZ ``zoom_t``, ``zoom_tau``); the window is shaded
  on the main panel.  The wheel panels are fitted to the torques; the limit
  ±tau_max is a line when it lies within :data:`LIMIT_ON_SCALE` of the peak, else
  each panel names it as off scale.

:func:`agreement_sentence` gives, per figure, one sentence saying whether it agrees
with the paper's description (the report appends it to the caption); given the paper_check
verdicts it reads the verdict of the figure's metric, so that caption and verdict agree.

Outputs are reproducible: the style is reset to Matplotlib's defaults for every
figure (a user's matplotlibrc or notebook style has no effect), PNGs carry no
timestamp and PDFs are written with ``CreationDate``/``ModDate`` removed, so two
runs give byte-identical files.  Every file is written to a temporary name in the
output folder and renamed, so an interrupted run never leaves a partial figure.
No pyplot and no GUI backend is used (Figure objects are rendered with Agg).

Command line::

    afhsm paper figure --scenario triangle --sm results/sim/triangle_sm.npz \\
        --afhsm results/sim/triangle_afhsm.npz --out figures --first-figure 3

Without ``--first-figure`` the files get the descriptive names; ``--first-figure
config`` takes the number from the config; ``--npz NAME=PATH`` adds controllers.
``--config`` (default ``config/config.yaml``) supplies the waypoints marked on
the XY figure; they are drawn only if they lie on the recorded desired path.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...plumbing._cli import command, output
from ...plumbing._io import check_output
from ...render.style import DPI, save_atomic, style_context
from .axes_helpers import moving_mean, running_max  # noqa: F401  (public, re-exported)
from .captions import FIGURE_CLAIMS, agreement_sentence, related_verdicts  # noqa: F401  (public, re-exported)
from .catalog import (
    AXIS_INDEX,
    FIGSIZE,
    FIGSIZE_ERROR,
    FIGSIZE_POSE,
    FIGSIZE_TAU,
    FIGSIZE_WHEEL,
    FORMATS,
    MEAN_WINDOW_S,  # noqa: F401  (public, re-exported)
    FigureSpec,
    figure_specs,
    first_figure_from_config,
    waypoints_from_config,
    waypoints_on_path,
)
from .error_figures import draw_error, eq55_shading
from .series import (
    axis_error,  # noqa: F401  (public, re-exported)
    check_same_desired,
    controller_order,
    error_unit,  # noqa: F401  (public, re-exported)
    grey_value,  # noqa: F401  (public, re-exported)
    load_series,
    style_of,
)
from .torque_figures import LIMIT_ON_SCALE, TAU_KEYS, WHEEL_KEYS, draw_tau, draw_wheel  # noqa: F401  (re-exported)
from .trajectory_figures import draw_pose, draw_xy

__all__ = [
    "agreement_sentence",
    "grey_value",
    "FigureSpec",
    "figure_specs",
    "first_figure_from_config",
    "load_series",
    "make_scenario_figures",
    "render_figure",
    "main",
]

# ----------------------------------------------------------------------------- titles

#: the symbols of the figure titles (afhsm.study.paper.catalog, plain text where the report's HTML
#: captions use them) in mathtext on the figure: no raw underscores
_MATH_TITLE = (
    ("τ_1-τ_4", r"$\tau_1$–$\tau_4$"),
    ("±τ_max", r"$\pm\tau_\mathrm{max}$"),
    ("τ_X", r"$\tau_X$"),
    ("τ_Y", r"$\tau_Y$"),
    ("τ_θ", r"$\tau_\theta$"),
)


def _math_title(text: str) -> str:
    """``text`` with the symbols of :data:`_MATH_TITLE` in mathtext."""
    for plain, math_ in _MATH_TITLE:
        text = text.replace(plain, math_)
    return text


def _title(fig, spec: FigureSpec):
    title = spec.title
    if getattr(fig, "_limit_off_scale", False):  # the wheel figure whose limit lies off scale: no promise of it
        title = title.replace(" with the limit ±τ_max", ", limit ±τ_max off scale")
    # wrapped to the figure's width at 11 pt (about 12 characters per inch: 84 on the 7 in figures)
    fig.suptitle("\n".join(textwrap.wrap(_math_title(title), int(12 * fig.get_figwidth()))), fontsize=11, y=0.985)


def _new_figure(size):
    from matplotlib.figure import Figure

    return Figure(figsize=size, dpi=DPI)


_DRAW = {"pose": draw_pose, "error": draw_error, "tau": draw_tau, "wheel": draw_wheel}

# ----------------------------------------------------------------------------- output


def render_figure(spec: FigureSpec, data: dict, waypoints=None):
    """Draw one figure and return the Matplotlib ``Figure`` (no file written).

    ``data`` maps controller name -> series as returned by :func:`load_series`.
    Useful in notebooks (``display(fig)``); files are written by
    :func:`make_scenario_figures`.
    """
    ctrl = controller_order(data)
    data = {c: data[c] for c in ctrl}
    styles = style_of(ctrl)
    size = {"pose": FIGSIZE_POSE, "error": FIGSIZE_ERROR, "tau": FIGSIZE_TAU, "wheel": FIGSIZE_WHEEL}.get(
        spec.kind, FIGSIZE
    )
    with style_context():
        fig = _new_figure(size)
        if spec.kind == "xy":
            draw_xy(fig, spec, data, styles, waypoints)
        elif spec.kind == "error":
            draw_error(fig, spec, data, styles, intervals=_eq55_intervals_of(data, spec.axis))
        else:
            _DRAW[spec.kind](fig, spec, data, styles)
        _title(fig, spec)
    return fig


def _eq55_intervals_of(data: dict, axis: str):
    """AFHSM's Eq (55) failure intervals on ``axis`` from its NPZ, or None if it lacks the keys."""
    d = data.get("afhsm")
    if d is None or "lambda_o" not in d or "lambda_hat" not in d or "gamma" not in d.get("meta", {}):
        return None
    return eq55_shading(d["t"], d["lambda_o"], d["lambda_hat"], d["meta"]["gamma"])[AXIS_INDEX[axis]]


def make_scenario_figures(
    scenario: str,
    npz_by_controller: dict,
    out_dir,
    first_figure: int | None = None,
    formats: Sequence[str] = FORMATS,
    *,
    waypoints=None,
    config=None,
) -> list[Path]:
    """Write the ten figures of one scenario; returns the written paths.

    Parameters
    ----------
    scenario : str
        Scenario name (a key of config ``scenarios``), used in titles and names.
    npz_by_controller : dict
        Controller name -> NPZ path, e.g. ``{"sm": ".../triangle_sm.npz",
        "afhsm": ".../triangle_afhsm.npz"}``.  All files are validated before
        anything is written (``ValueError`` naming file and key).
    out_dir : path
        Created if needed.
    first_figure : int or None
        Paper number of the XY figure (3 or 13): files ``fig03.png`` ...; None
        gives ``{scenario}_xy.png`` ... (see :func:`figure_specs`).
    formats : sequence of "png", "pdf"
    waypoints : (k, 2) array, optional
        Marked on the XY figure; default: ``scenarios.<scenario>.waypoints`` of
        ``config`` if the scenario is there, else none.  Pass ``[]`` for none.
    config : dict, path or None
        Only used to look up the waypoints (None = the default config).

    Returns
    -------
    list of Path, in figure order and, per figure, in the order of ``formats``.
    """
    specs = figure_specs(scenario, first_figure)
    formats = tuple(formats)
    if not formats:
        raise ValueError("formats is empty")
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown figure format {fmt!r} (supported: {', '.join(FORMATS)})")
    if not isinstance(npz_by_controller, dict) or not npz_by_controller:
        raise ValueError("npz_by_controller must be a non-empty dict controller -> NPZ path")
    paths = {str(c): Path(p) for c, p in npz_by_controller.items()}
    data = {c: load_series(p, controller=c, scenario=scenario) for c, p in paths.items()}
    check_same_desired({c: data[c] for c in controller_order(data)}, paths)
    if waypoints is None:
        try:
            waypoints = waypoints_from_config(scenario, config)
        except FileNotFoundError:
            if config is not None:  # a config the caller named must exist
                raise ValueError(f"config file '{config}' does not exist") from None
            waypoints = None  # installed without config/config.yaml: no waypoint markers
    else:
        waypoints = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    if waypoints is not None and len(waypoints):
        waypoints = waypoints_on_path(waypoints, data[controller_order(data)[0]], scenario)

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for spec in specs:
        with style_context():
            fig = render_figure(spec, data, waypoints)
            for fmt in formats:
                path = out_dir / f"{spec.stem}.{fmt}"
                save_atomic(fig, path, fmt)
                written.append(path)
    return written


# ----------------------------------------------------------------------------- CLI


def _parse_first_figure(text: str):
    if text.lower() in ("none", "-"):
        return None
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"--first-figure expects an integer or 'none', got {text!r}") from None


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm paper figure``."""
    ap = argparse.ArgumentParser(
        prog="afhsm paper figure",
        description="Reads the two runs' NPZ files of one scenario and the run's config; writes the paper's ten figures of that scenario and the wheel-torque figure (PNG + PDF).",
    )
    ap.add_argument("--scenario", required=True, help="scenario name (triangle, convex, ...)")
    ap.add_argument("--sm", help="NPZ of the SM run")
    ap.add_argument("--afhsm", help="NPZ of the AFHSM run")
    ap.add_argument(
        "--npz", action="append", default=[], metavar="CONTROLLER=PATH", help="NPZ of another controller (repeatable)"
    )
    output(ap, "--out", required=True, help="output folder")
    ap.add_argument(
        "--first-figure",
        default="none",
        help="paper number of the XY figure (3, 13) -> fig03.png ...; 'config' takes "
        "scenarios.<scenario>.first_figure of --config; default 'none': descriptive "
        "names ({scenario}_xy.png ...)",
    )
    ap.add_argument("--config", default=None, help="YAML config (default: config/config.yaml)")
    ap.add_argument("--formats", default=",".join(FORMATS), help="comma-separated: png,pdf")
    return ap


@command("afhsm paper figure")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out, folder=True)  # before any rendering, not after it
    npz = {}
    if args.sm:
        npz["sm"] = args.sm
    if args.afhsm:
        npz["afhsm"] = args.afhsm
    for item in args.npz:
        name, sep, path = item.partition("=")
        if not sep or not name or not path:
            raise ValueError(f"--npz expects CONTROLLER=PATH, got {item!r}")
        npz[name] = path
    if not npz:
        raise ValueError("give at least one of --sm, --afhsm, --npz")
    if args.first_figure == "config":
        first = first_figure_from_config(args.scenario, args.config)
    else:
        first = _parse_first_figure(args.first_figure)
    formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())
    for p in make_scenario_figures(args.scenario, npz, args.out, first, formats, config=args.config):
        print(p)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
