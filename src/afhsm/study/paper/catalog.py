"""The catalogue of the paper's figures: numbering, file names, styles of the controllers,
what each figure kind shows (:class:`FigureSpec`, :func:`figure_specs`) and the scenario's
waypoints as the config gives them."""

from __future__ import annotations

import re
import warnings
from typing import NamedTuple

import numpy as np

from ...numerics import _libm
from ...physics import fullrate as _fullrate
from ...render.style import CONTROLLER_STYLE

# ----------------------------------------------------------------------------- constants

#: paper scenario number of the config scenarios the paper shows (Sec 4.3.1, 4.3.2)
PAPER_SCENARIOS = {"triangle": 1, "convex": 2}
#: drawing order, colours and line styles; other controller names get the fallbacks.
#: The pair survives greyscale and colour-blind reading: SM dark vermillion, dashed
#: (grey value 0.34), AFHSM light sky blue, solid (grey value 0.62; Okabe-Ito blue).
CONTROLLER_ORDER = ("sm", "afhsm")
COLOURS = {c: st["color"] for c, st in CONTROLLER_STYLE.items()}
LINESTYLES = {c: st["ls"] for c, st in CONTROLLER_STYLE.items()}
MARKERS = {c: st["marker"] for c, st in CONTROLLER_STYLE.items()}
LABELS = {c: st["label"] for c, st in CONTROLLER_STYLE.items()}
FALLBACK_COLOURS = ("#009E73", "#CC79A7", "#E69F00", "#0072B2", "#000000", "#F0E442")
FALLBACK_LINESTYLES = ("-.", (0, (1, 1)), (0, (3, 1, 1, 1, 1, 1)))
FALLBACK_MARKERS = ("s", "D", "v", "P", "X", "*")
#: markers per line on the full-scale panels (where the two controllers' lines overlap)
N_MARKERS = 12
DESIRED_STYLE = {"color": "black", "linestyle": (0, (1, 1.3)), "linewidth": 1.5}
#: grey shading of the intervals where AFHSM's Eq (55) condition fails
EQ55_STYLE = {"color": "0.55", "alpha": 0.28, "lw": 0}

FORMATS = ("png", "pdf")
FIGSIZE = (7.0, 4.5)  # in
# at most 7.9 in wide: the report's image column in an 800 px window is 763 CSS px (7.95 in at
# 96 px/in, afhsm.render.style.REPORT_WIDTH_PX), so a wider figure is shrunk and its 8 pt text with it
FIGSIZE_POSE = (7.9, 4.5)  # main panel + zoom panel
FIGSIZE_ERROR = (7.0, 5.6)  # two panels
FIGSIZE_TAU = (7.9, 4.5)  # main panel + 1 kHz zoom panel
FIGSIZE_WHEEL = (7.9, 6.0)  # four wheels
#: moving mean / envelope of the torques (computed at 1 kHz by afhsm run) and running max of |e|, s
MEAN_WINDOW_S = _fullrate.MEAN_WINDOW_S
#: length of the 1 kHz zoom panel of the torque figures, s (the first part of the NPZ's
#: zoom window, ``zoom_t``): 40 control periods, so single switchings stay visible
ZOOM_PLOT_S = 0.04
#: [assumption] relative difference under which the figure's own comparison calls two values a tie; used
#: only without a paper_check verdict (the report's sentences read the verdict and its tie rule)
TIE_REL = 0.01

AXES = ("x", "y", "theta")
AXIS_INDEX = {"x": 0, "y": 1, "theta": 2}
AXIS_NAME = {"x": "X", "y": "Y", "theta": "θ"}

# Titles follow the wording of the paper's captions (Figs 3-22).
_CAPTIONS = {
    ("xy", None): "Trajectory-tracking and heading performance",
    ("pose", "x"): "Trajectory tracking along the X-axis",
    ("pose", "y"): "Trajectory tracking along the Y-axis",
    ("pose", "theta"): "Trajectory tracking of the heading angle θ",
    ("error", "x"): "X-axis trajectory-tracking errors",
    ("error", "y"): "Y-axis trajectory-tracking errors",
    ("error", "theta"): "Heading angle θ trajectory-tracking errors",
    # the paper calls them torques; what is plotted is the generalised force tau = T(w)' tau_wheel / r
    ("tau", "x"): "X-axis trajectory-tracking torques (plotted: generalised force τ_X, N)",
    ("tau", "y"): "Y-axis trajectory-tracking torques (plotted: generalised force τ_Y, N)",
    ("tau", "theta"): "Heading angle θ trajectory-tracking torques (plotted: generalised force τ_θ, N·m)",
    ("wheel", None): "Wheel torques τ_1-τ_4 (N·m) with the limit ±τ_max (an addition, not in the paper)",
}
_LAYOUT = [("xy", None)] + [(k, a) for k in ("pose", "error", "tau") for a in AXES]
_STEM_SUFFIX = {("xy", None): "xy"}
_STEM_SUFFIX.update({(k, a): f"{k}_{a}" for k in ("pose", "error", "tau") for a in AXES})
#: figures without a paper number, drawn after the paper's ten
_EXTRA = [("wheel", None)]
_STEM_SUFFIX[("wheel", None)] = "wheel_torques"

#: keys of the NPZ contract the figures need, with the trailing shape (n = len(t))
REQUIRED_KEYS = {"t": (), "w": (3,), "w_d": (3,), "tau": (3,)}
#: keys read when present (time series of length n, trailing shape); the torque and wheel
#: figures require the full-rate statistics written by ``afhsm run`` (afhsm.physics.fullrate)
OPTIONAL_SERIES = {
    "tau_wheel": (4,),
    "lambda_o": (3,),
    "lambda_hat": (3,),
    "tau_mean": (3,),
    "tau_env_lo": (3,),
    "tau_env_hi": (3,),
    "tau_wheel_mean": (4,),
    "tau_wheel_env_lo": (4,),
    "tau_wheel_env_hi": (4,),
}
#: other keys read when present: name -> shape (None = any length m along axis 0)
OPTIONAL_OTHER = {
    "tau_rms": (3,),
    "tau_tv": (3,),
    "tau_wheel_peak": (4,),
    "zoom_t": (None,),
    "zoom_tau": (None, 3),
    "zoom_tau_wheel": (None, 4),
    "stats_window_s": (),
    "stats_dt": (),
    "transient_s": (),
    # the settled windows of afhsm.physics.metrics: rows x, y, theta, pos; columns t_settle (s),
    # t_maxss (s), maxss (m or rad)
    "settled": (4, 3),
}

_SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


# ----------------------------------------------------------------------------- specs


class FigureSpec(NamedTuple):
    """One figure: paper number (or None), kind, axis, file stem, title."""

    number: int | None
    kind: str  # "xy", "pose", "error", "tau"
    axis: str | None  # None for "xy", else "x", "y", "theta"
    stem: str  # file name without extension
    title: str


def _check_scenario_name(scenario) -> str:
    if not isinstance(scenario, str) or not _SAFE_NAME.match(scenario):
        raise ValueError(f"scenario name {scenario!r} must be a non-empty string of letters, digits, '_', '.', '-'")
    return scenario


def _check_first_figure(first_figure):
    if first_figure is None:
        return None
    if isinstance(first_figure, bool) or not isinstance(first_figure, (int, np.integer)):
        raise ValueError(f"first_figure must be a positive integer or None, got {first_figure!r}")
    if first_figure < 1:
        raise ValueError(f"first_figure must be a positive integer or None, got {first_figure!r}")
    return int(first_figure)


def scenario_label(scenario: str) -> str:
    """``"scenario 1 (triangle)"`` for the paper's scenarios, ``"scenario 'name'"`` otherwise."""
    if scenario in PAPER_SCENARIOS:
        return f"scenario {PAPER_SCENARIOS[scenario]} ({scenario})"
    return f"scenario '{scenario}'"


def figure_specs(scenario: str, first_figure: int | None) -> list[FigureSpec]:
    """The ten paper figures of one scenario, in paper order, then the additions.

    Returns a list of :class:`FigureSpec` tuples ``(number, kind, axis, stem, title)``.
    With ``first_figure = 3`` the numbers are 3..12 and the stems ``fig03`` ..
    ``fig12``; with ``None`` the numbers are None and the stems ``{scenario}_xy``,
    ``{scenario}_pose_x``, ..., ``{scenario}_error_x``, ..., ``{scenario}_tau_theta``.
    The last spec is the wheel-torque figure (no paper number, stem
    ``{scenario}_wheel_torques`` in both cases).
    """
    scenario = _check_scenario_name(scenario)
    first_figure = _check_first_figure(first_figure)
    specs = []
    for offset, (kind, axis) in enumerate(_LAYOUT):
        caption = f"{_CAPTIONS[(kind, axis)]}, {scenario_label(scenario)}"
        if first_figure is None:
            number, stem, title = None, f"{scenario}_{_STEM_SUFFIX[(kind, axis)]}", caption
        else:
            number = first_figure + offset
            stem, title = f"fig{number:02d}", f"Fig. {number} — {caption}"
        specs.append(FigureSpec(number, kind, axis, stem, title))
    for kind, axis in _EXTRA:
        caption = f"{_CAPTIONS[(kind, axis)]}, {scenario_label(scenario)}"
        specs.append(FigureSpec(None, kind, axis, f"{scenario}_{_STEM_SUFFIX[(kind, axis)]}", caption))
    return specs


def first_figure_from_config(scenario: str, config=None) -> int | None:
    """``scenarios.<scenario>.first_figure`` of the config (dict, path or None = default), or None."""
    from ...config import resolve_config

    sc = resolve_config(config).get("scenarios", {}).get(scenario, {})
    return _check_first_figure(sc.get("first_figure"))


def waypoints_from_config(scenario: str, config) -> np.ndarray | None:
    """The waypoints (n, 2) of ``scenarios.<scenario>`` of the config (as
    :func:`afhsm.config.resolve_config`: dict, path or None = default), or None."""
    from ...config import resolve_config

    sc = resolve_config(config).get("scenarios", {}).get(scenario)
    if not sc or "waypoints" not in sc:
        return None
    return np.asarray(sc["waypoints"], dtype=float).reshape(-1, 2)


def waypoints_on_path(waypoints: np.ndarray, series: dict, scenario: str):
    """The waypoints if the recorded desired path passes through all of them, else None.

    Guards against marking the waypoints of another configuration than the one
    that produced the NPZ files (the spline w_d interpolates its waypoints).
    """
    pd = series["w_d"][:, :2]
    step = float(np.max(_libm.hypot(*np.diff(pd, axis=0).T))) if len(pd) > 1 else 0.0
    tol = max(0.02, 2.0 * step)
    dist = np.array([float(np.min(_libm.hypot(pd[:, 0] - x, pd[:, 1] - y))) for x, y in waypoints])
    if np.all(dist <= tol):
        return waypoints
    k = int(np.argmax(dist))
    warnings.warn(
        f"scenario '{scenario}': waypoint {k + 1} ({waypoints[k, 0]:g}, {waypoints[k, 1]:g}) is "
        f"{dist[k]:.3g} m off the "
        "recorded desired path (another config?); the XY figure shows no waypoint markers",
        stacklevel=3,
    )
    return None


def scenario_order(scenarios: dict) -> list[str]:
    """Scenario names in the paper's order: by ``first_figure`` (scenario 1 = Figs 3-12 first),
    scenarios without a figure number after them in config order."""
    names = list(scenarios)
    return sorted(
        names,
        key=lambda n: (scenarios[n].get("first_figure") is None, scenarios[n].get("first_figure") or 0, names.index(n)),
    )
