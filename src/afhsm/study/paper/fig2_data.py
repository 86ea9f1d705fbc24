"""Paper Figure 2 as data: the blocks of the control architecture and the wires between them.

Drawn by :func:`afhsm.study.paper.diagrams.draw_architecture` with the generic drawers of
:mod:`afhsm.study.paper.diagram_kit`.  Four columns on the report column's width at 800 px
(style.FIG_WIDTH_IN): the report shows it at its own size, every text at its own point size
(8.5 pt or more)::

    top:     notes                              | Adaptive law (E)
    row 1:   Desired traj. (A) -> Tracking errors (B) -> Sliding surfaces (C) -> Fuzzy estimator (D)
    row 2:   Control law (G, three columns)                                  -> Range reduction (H)
    row 3:   Nominal model (F) <- AMR plant (K) <- Saturation (J) <- Wheel-torque map (I)

A block is ``(name, column, row, columns spanned, title, body, colour)``; a body is a template whose
``<key>`` the configuration fills (:func:`afhsm.study.paper.diagram_kit.fill`).  A wire's route is a list
of points whose coordinates are block edges (``"D.cx"``), named points (:data:`POINTS`), an edge
plus a distance (``("D.cx", -0.45)``) or a midpoint (:func:`afhsm.study.paper.diagram_kit.coordinate`).
"""

from __future__ import annotations

#: figure height (inches); the width is style.FIG_WIDTH_IN, the axes span the figure in inches
HEIGHT_IN = 10.1

GRID = {
    "block_width": 1.48,
    "gap": 0.56,
    "x_start": 0.22,
    "columns": 4,
    # name: (bottom, height)
    "rows": {
        "plant": (0.72, 1.75),  # actuator / plant row
        "law": (3.27, 1.3),  # control law row
        "errors": (5.42, 1.7),  # error / surface / estimator row
        "adapt": (7.72, 1.4),  # adaptive law
    },
}

COLOURS = {"ref": "#e6f4ea", "ctl": "#eef3fb", "fz": "#fdf0e0", "act": "#fff8d6", "pl": "#f4e4e4"}

#: S_2 as the configuration's ``control.surface`` defines it
S2_TEXT = {
    "eq48": r"$S_2 = \dot S_1 + S_1$" + "\n" + r"$\ \ \ \ = e_2 + e_1$ (Eq 48)",
    "eq26": r"$S_2 = \dot S_1 - S_1$" + "\n" + r"$\ \ \ \ = e_2 - e_1$ (Eq 26)",
}
#: the adaptive law's sign and its note, by ``control.adaptation``
ADAPTATION_TEXT = {"derived": ("", "sign from V of Eq 46"), "eq53": ("-", "sign as printed, Eq 53")}
#: the true plant parameters in the plant block: one factor for all, or one each
TRUE_SAME = r"true $d, m_2, I_2$" + "\n= <d> × nominal"
TRUE_APART = r"true $d$×<d>, $m_2$×<m2>," + "\n" + r"$I_2$×<I2>"

BLOCKS = (
    (
        "A",
        0,
        "errors",
        1,
        "Desired trajectory",
        "cubic splines through\nthe waypoints\n(Tables 3, 5)\n" r"$w_d,\ \dot w_d,\ \ddot w_d$  ($C^2$)",
        "ref",
    ),
    (
        "B",
        1,
        "errors",
        1,
        "Tracking errors",
        r"$e_1 = w - w_d$  (Eq 21)" + "\n" + r"$e_2 = \dot w - \dot w_d$  (Eq 22)",
        "ctl",
    ),
    ("C", 2, "errors", 1, "Sliding surfaces", r"$S_1 = e_1$  (Eq 25)" + "\n" + "<s2>", "ctl"),
    (
        "D",
        3,
        "errors",
        1,
        "Fuzzy estimator",
        r"$\hat\lambda_d = \psi_d(S_1,S_2)\,\Lambda_d$"
        + "\n(Eqs 32–37)\n7 Gaussian rules\n(Eqs 57–64)\n"
        + "<centres>",
        "fz",
    ),
    (
        "E",
        3,
        "adapt",
        1,
        "Adaptive law",
        r"$\dot\Lambda_d = <ad_sign>\eta\,\psi_d^T S_2$" + "\n$\\eta$ = <eta> 1/s²\n(<ad_note>)",
        "fz",
    ),
    (
        "G",
        0,
        "law",
        3,
        "Control law (Eq 44)",
        r"$\tau_w = -e_1 - e_2 - S_2 - \gamma\,\mathrm{sign}(S_2) - \hat\lambda_d - p + \ddot w_d$"
        + "\n"
        + "γ per axis from the a-priori bound of Eq (55) × <margin> margin;\n"
        "computed at <rate> Hz, zero-order hold",
        "ctl",
    ),
    (
        "H",
        3,
        "law",
        1,
        "Range reduction",
        r"$\tau_{local} = \tau_w\,/\,(1+\sigma)$" + "\n(Eq 29),  σ = <sigma>",
        "act",
    ),
    (
        "I",
        3,
        "plant",
        1,
        "Wheel-torque map",
        r"$\tau_{wheel} =$" + "\n" + r"$r\,T(T^TT)^{-1} I\,\tau_{local}$" + "\n" + r"nominal $I(w)$, $T(w)$"
        "\n(Eq 19 inverted)",
        "act",
    ),
    (
        "J",
        2,
        "plant",
        1,
        "Saturation (Eq 27)",
        r"each wheel: $|\tau_i| \leq \tau_{max}$" + "\n$\\tau_{max}$ = <tmax> N m\n" r"($\Delta\tau$ of Eq 28)",
        "act",
    ),
    (
        "K",
        1,
        "plant",
        1,
        "AMR plant (Eq 1)",
        r"$I\ddot w + C\dot w + T^TFf$"
        + "\n"
        + r"$\ \ \ = T^T\tau + \delta$"
        + "\n"
        + r"$\tau = \bar\tau_s / r$ (Eq 9),"
        + "\nCoulomb $f$; "
        + "<true>"
        + "\nintegrated by RK4",
        "pl",
    ),
    (
        "F",
        0,
        "plant",
        1,
        "Nominal model",
        r"$p = I^{-1}(-C\dot w - T^TFf)$" + "\n(Eq 18), Table 2\nvalues, " + r"measured $w,\ \dot w$",
        "ctl",
    ),
)

#: named points of the routes, evaluated in order after the blocks: the feedback wire's bottom,
#: left edge and height over the error row; the rows' mid-heights; the corner round Range reduction;
#: the junction of the measured state
POINTS = (
    ("yb", 0.34),
    ("xl", 0.09),
    ("yfb", 7.5),
    ("ym1", "A.cy"),
    ("xj", ("G.r", -0.3)),
    ("yj", ("G.t", 0.3)),
    ("ym3", "I.cy"),
    ("jx", ("mid", "F.r", "K.l")),
)

#: AFHSM-only group: the estimator and its adaptive law, the caption inside, above the law
GROUP = {
    "l": ("D.l", -0.12),
    "b": ("D.b", -0.12),
    "r": ("D.r", 0.12),
    "t": ("E.t", 0.62),
    "box": {
        "boxstyle": "round,pad=0,rounding_size=0.15",
        "fc": "none",
        "ec": "#c0661b",
        "lw": 1.2,
        "ls": (0, (5, 3)),
        "zorder": 1,
    },
    "caption": "AFHSM only — classical\nSM runs the same loop\n" + r"with $\hat\lambda_d \equiv 0$",
    "caption_dy": -0.07,
    "caption_style": {
        "ha": "center",
        "va": "top",
        "fontsize": 8.5,
        "color": "#c0661b",
        "style": "italic",
        "linespacing": 1.3,
        "zorder": 4,
    },
}

_UP = {"ha": "left", "va": "center"}  # a label to the right of a vertical wire

WIRES = (
    # error row: A -> B -> C -> D, and D <-> E upwards
    {"route": (("A.r", "ym1"), ("B.l", "ym1")), "label": r"$w_d,$" + "\n" + r"$\dot w_d$", "offset": (0, 0.06)},
    {"route": (("B.r", "ym1"), ("C.l", "ym1")), "label": r"$e_1,\ e_2$", "offset": (0, 0.06)},
    {"route": (("C.r", "ym1"), ("D.l", "ym1")), "label": r"$S_1,\ S_2$", "offset": (-0.05, 0.06)},
    {
        "route": ((("D.cx", -0.45), "D.t"), (("D.cx", -0.45), "E.b")),
        "label": r"$\psi_d$",
        "offset": (-0.1, 0),
        "ha": "right",
        "va": "center",
    },
    {
        "route": ((("D.cx", 0.45), "E.b"), (("D.cx", 0.45), "D.t")),
        "label": r"$\Lambda_d$",
        "offset": (0.1, 0),
        **_UP,
    },
    # S2 to the adaptive law, up from the surfaces
    {
        "route": ((("C.cx", 0.5), "C.t"), (("C.cx", 0.5), "E.cy"), ("E.l", "E.cy")),
        "label": r"$S_2$",
        "at": 1,
        "offset": (0, 0.05),
    },
    # into the control law
    {"route": (("A.cx", "A.b"), ("A.cx", "G.t")), "label": r"$\ddot w_d$", "offset": (0.12, 0.0), **_UP},
    {
        "route": (("C.cx", "C.b"), ("C.cx", "G.t")),
        "label": r"$e_1,\ e_2,\ S_2$",
        "offset": (-0.12, 0.0),
        "ha": "right",
        "va": "center",
    },
    {  # round Range reduction, into the law's top
        "route": ((("D.l", 0.35), "D.b"), (("D.l", 0.35), "yj"), ("xj", "yj"), ("xj", "G.t")),
        "label": r"$\hat\lambda_d$",
        "at": 0,
        "offset": (0.1, -0.04),
        **_UP,
    },
    {"route": (("F.cx", "F.t"), ("F.cx", "G.b")), "label": r"$p$", "offset": (0.12, 0.0), **_UP},
    # actuator chain
    {"route": (("G.r", "G.cy"), ("H.l", "H.cy")), "label": r"$\tau_w$", "offset": (0, 0.06)},
    {"route": (("H.cx", "H.b"), ("I.cx", "I.t")), "label": r"$\tau_{local}$", "offset": (0.12, 0.0), **_UP},
    {"route": (("I.l", "ym3"), ("J.r", "ym3")), "label": r"$\tau_{wheel}$" + "\n(×4)", "offset": (0, 0.06)},
    {"route": (("J.l", "ym3"), ("K.r", "ym3")), "label": r"$\bar\tau_s$" + "\n(limit)", "offset": (0, 0.06)},
    # disturbance into the plant
    {
        "route": ((("K.cx", 0.55), ("G.b", -0.22)), (("K.cx", 0.55), "K.t")),
        "label": r"$\delta(t)$ (Eq 10)",
        "offset": (0.12, 0.02),
        **_UP,
        "color": "#8b1a1a",
    },
    # measured state: K -> F, and back to the errors around the left edge
    {"route": (("K.l", "ym3"), ("F.r", "ym3")), "label": r"$w,\ \dot w$", "offset": (0, 0.06)},
    {"dot": ("jx", "ym3")},
    {
        "route": (("jx", "ym3"), ("jx", "yb"), ("xl", "yb"), ("xl", "yfb"), ("B.cx", "yfb"), ("B.cx", "B.t")),
        "label": r"measured $w,\ \dot w$ (feedback)",
        "at": 1,
        "offset": (0, 0.05),
    },
)

#: notes in the free corner, from the left edge of the first column at the top of the adaptive law
NOTES = {
    "at": (("A.l", 0.05), "E.t"),
    "text": "Signals are 3-vectors $[x, y, \\theta]$\n(accelerations in m/s², rad/s²)\n"
    "except the 4 wheel torques (N m).\n"
    "Controller: nominal Table 2\nparameters; plant: perturbed.",
    "style": {"ha": "left", "va": "top", "fontsize": 8.5, "color": "0.25", "linespacing": 1.45},
}
