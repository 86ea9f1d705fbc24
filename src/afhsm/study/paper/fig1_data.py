"""Paper Figure 1 as data: what is drawn at which point of the robot's geometry, in drawing order.

Drawn by :func:`afhsm.study.paper.diagrams.draw_robot_geometry` with
:func:`afhsm.study.paper.diagram_kit.draw_items`.  Every point, vector and length named here is an anchor
the drawing computes from the robot's parameters (``W`` the body origin, ``c1``..``c4`` the wheel
centres, ``pl*`` / ``ro*`` the wheel planes and contact-roller axes, ``ex`` / ``ey`` the body axes, ...);
a label's ``<key>`` is filled from the parameters (:func:`afhsm.study.paper.diagram_kit.fill`); a style
value ``"@name"`` is read from the anchors.
"""

from __future__ import annotations

BLUE, RED, GREEN = "#1f4e9a", "#b22222", "#2e7d32"
_DASHED = {"color": "0.55", "lw": 0.8, "ls": (0, (4, 3)), "zorder": 1}  # the position of W
_ARM = {"color": "#6b7c99", "lw": 1.0, "ls": (0, (5, 3)), "zorder": 3}
_TAG = {
    "fontsize": 10,
    "ha": "center",
    "va": "center",
    "zorder": 6,
    "bbox": dict(boxstyle="circle,pad=0.18", fc="white", ec="black", lw=0.8),
}
_L = {"color": RED, "fontsize": 11, "ha": "center", "va": "center", "zorder": 8}
_C11 = {"fontsize": 11, "ha": "center", "va": "center"}

ITEMS = (
    # --- global frame and position of W
    ("arrow", "O", "X_axis", "$X$", "pad_X", {"color": "black"}),
    ("arrow", "O", "Y_axis", "$Y$", "pad_Y", {"color": "black"}),
    ("text", "O_label", "$O$", _C11),
    ("line", ("W_on_X", "W"), _DASHED),
    ("line", ("W_on_Y", "W"), _DASHED),
    ("text", "xw_label", "$x_w$", _C11),
    ("text", "yw_label", "$y_w$", _C11),
    # --- chassis, arms, wheels (the number beside each wheel, on the side it rolls towards for tau_i < 0)
    ("circle", "W", "chassis", {"fc": "#e8eef7", "ec": "#6b7c99", "lw": 1.2, "zorder": 2}),
    ("line", ("W", "c1"), _ARM),
    ("line", ("W", "c2"), _ARM),
    ("line", ("W", "c3"), _ARM),
    ("line", ("W", "c4"), _ARM),
    ("wheel", "c1", "pl1", "ro1"),
    ("text", "tag1", "1", _TAG),
    ("wheel", "c2", "pl2", "ro2"),
    ("text", "tag2", "2", _TAG),
    ("wheel", "c3", "pl3", "ro3"),
    ("text", "tag3", "3", _TAG),
    ("wheel", "c4", "pl4", "ro4"),
    ("text", "tag4", "4", _TAG),
    # --- body frame
    ("arrow", "W", "Xr_axis", "$X_r$", "pad_X", {"color": BLUE}),
    ("arrow", "W", "Yr_axis", "$Y_r$", "pad_X", {"color": BLUE}),
    # heading angle theta_w (reference: parallel to X through W), outside the wheels
    ("line", ("W", "theta_ref"), {"color": "0.35", "lw": 0.8, "ls": (0, (2, 2)), "zorder": 3}),
    ("if", "has_theta", (("arc", "W", "r_arc", "zero", "theta", {"color": BLUE}),)),
    (
        "text",
        "theta_label",
        r"$\theta_w = <theta>^\circ$",
        {
            "color": BLUE,
            "fontsize": 11,
            "ha": "left",
            "va": "center",
            "zorder": 7,
            "bbox": dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.9),
        },
    ),
    # --- W and W1 with the l legs: W -> W + l(-ex) -> W1
    (
        "if",
        "has_l",
        (
            ("line", ("W", "knee", "W1"), {"color": RED, "lw": 1.1, "zorder": 6}),
            ("line", ("W", "W1"), {"color": RED, "lw": 0.9, "ls": (0, (3, 2)), "zorder": 6}),
        ),
    ),
    ("dot", "W", {"color": "black", "ms": 5, "zorder": 8}),
    ("dot", "W1", {"color": RED, "ms": 5, "zorder": 8}),
    ("text", "W_label", "$W$", {"fontsize": 12, "ha": "left", "va": "bottom", "zorder": 8}),
    ("text", "W1_label", "$W_1$", {"color": RED, "fontsize": 12, "ha": "center", "va": "top", "zorder": 8}),
    (
        "text",
        "WW1_label",
        r"$|WW_1| = \sqrt{2}\,l$",
        {"color": RED, "fontsize": 9, "ha": "center", "va": "bottom", "zorder": 8},
    ),
    ("if", "has_l", (("text", "l_label_a", "$l$", _L), ("text", "l_label_b", "$l$", _L))),
    # --- d on the arm to wheel 2 (-Y_r side), the mark on the +X_r side of the arm
    ("dim", "W", "c2", "$d$ = <d> m", "d_offset", "d_text_offset", {"fs": 9}),
    # --- r on wheel 4 (+Y_r side): half the wheel length, marked outside the wheel
    ("dim", "c4", "r_end", "$r$ = <r> m", "r_offset", "r_text_offset", {"fs": 9}),
    # --- psi at wheel 3 (-X_r side): angle between the radius (axle) and the roller axis
    ("line", ("c3", "psi_radius"), {"color": "0.2", "lw": 0.8, "ls": (0, (4, 2)), "zorder": 6}),
    ("line", ("psi_roller_a", "psi_roller_b"), {"color": GREEN, "lw": 1.1, "ls": (0, (6, 2, 1, 2)), "zorder": 6}),
    ("arc", "c3", "psi_arc_r", "a_out", "psi_a1", {"color": GREEN}),
    (
        "text",
        "psi_label",
        r"$\pi/4-\psi = <ang>^\circ$" + "\n" + r"($\psi = <psi>^\circ$)",
        {"color": GREEN, "fontsize": 9, "ha": "@psi_ha", "va": "center", "zorder": 7},
    ),
    (
        "text",
        "roller_label",
        "roller axis",
        {"color": GREEN, "fontsize": 8.5, "ha": "center", "va": "@roller_va", "zorder": 7},
    ),
)

#: the texts under the drawing: (x, y) in figure fraction, template, style
PARAMS_TEXT = (
    "RobotParams (config/config.yaml = Table 2):  $r$ = <r> m,  $d$ = <d> m,  "
    "$l$ = <l> m,  $m_1$ = <m1> kg,  $m_2$ = <m2> kg,\n"
    "$I_1$ = <I1> kg m$^2$,  $I_2$ = <I2> kg m$^2$,  "
    "$\\psi$ = <psi>°;  example heading $\\theta_w$ = <theta>°.\n"
    "To scale except: <scale_note>; wheel width (<wheel_width> $r$) illustrative."
)
NOTES_TEXT = (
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
SCALE_NOTE = ("$W_1$ offset to scale", "$W_1$ offset drawn $\\times$<l_scale> ($l$ not to scale)")
CAPTIONS = (
    (0.5, 0.98, "<title>", {"ha": "center", "va": "top", "fontsize": 10.5, "weight": "bold"}),
    (0.035, 0.262, PARAMS_TEXT, {"ha": "left", "va": "top", "fontsize": 8.6, "linespacing": 1.6}),
    (0.035, 0.19, NOTES_TEXT, {"ha": "left", "va": "top", "fontsize": 8.3, "linespacing": 1.55}),
)
