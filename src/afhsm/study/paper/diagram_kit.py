"""The drawing kit of paper Figures 1 and 2 (:mod:`afhsm.study.paper.diagrams`): primitives and the generic drawers.

Primitives (each one call on a Matplotlib ``Axes``): dimension lines, arcs with an arrow head,
frame arrows, the top view of a Mecanum wheel, blocks, signal wires with their labels, junction dots.

Generic drawers of the figures' tables (:mod:`afhsm.study.paper.fig1_data`, :mod:`afhsm.study.paper.fig2_data`):

* :func:`draw_items` draws a sequence of items ``(kind, *fields)`` whose points and lengths are names
  of an ``anchors`` dict (the geometry computed from the parameters), in the table's order;
* :func:`place_blocks` draws the blocks of a block diagram on a grid of columns and rows and returns
  their edges by name; :func:`draw_wires` draws wires whose routes are written in those edges
  (:func:`coordinate`).

Labels are templates: ``<key>`` is replaced by ``values[key]`` (:func:`fill`).
"""

from __future__ import annotations

import numpy as np

from ...numerics import _libm
from .robot_geometry import norm2, small_matmul

#: resolution of the diagrams (their PNGs), dots per inch
DPI = 150


def new_figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def dim(ax, a, b, text, offset, *, color="0.15", fs=9, text_offset=None, ha="center", va="center"):
    """Dimension line between points a and b, shifted by ``offset`` (a vector), with extension lines."""
    a, b, off = np.asarray(a, float), np.asarray(b, float), np.asarray(offset, float)
    a2, b2 = a + off, b + off
    if norm2(off) > 0:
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


def arc(ax, centre, radius, a0, a1, *, color="0.15", lw=0.9, arrow=True):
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


def frame_arrow(ax, start, vec, label, *, color, lw=1.6, label_pad=0.0, fs=12):
    start = np.asarray(start, float)
    end = start + np.asarray(vec, float)
    ax.annotate(
        "",
        xy=end,
        xytext=start,
        arrowprops=dict(arrowstyle="-|>", color=color, lw=lw, shrinkA=0, shrinkB=0, mutation_scale=14),
    )
    u = np.asarray(vec, float) / norm2(vec)
    pos = end + label_pad * u
    ax.text(pos[0], pos[1], label, color=color, fontsize=fs, ha="center", va="center")


def mecanum_wheel(ax, centre, plane, roller, r, width, *, n_rollers=7):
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
        c = centre + k * span * ortho / max(abs(small_matmul(ortho, normal)), abs(small_matmul(ortho, plane))) * 0.72
        a, b = c - 2 * span * rol, c + 2 * span * rol
        (ln,) = ax.plot([a[0], b[0]], [a[1], b[1]], color="#d9d9d9", lw=1.6, zorder=5, solid_capstyle="butt")
        ln.set_clip_path(body)
    return corners


def block(ax, x0, y0, w, h, title, body="", *, fc="#eef3fb", ec="#34495e", fs=8.5, title_fs=9.5, lw=1.2):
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


def wire(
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


def dot(ax, p, color="#222222"):
    ax.plot([p[0]], [p[1]], "o", color=color, ms=4.5, zorder=3)


# ----------------------------------------------------------------------------- the generic drawers


def fill(template: str, values: dict) -> str:
    """``template`` with every ``<key>`` replaced by ``values[key]``; a placeholder left over is an error."""
    import re

    for key, value in values.items():
        # a label's placeholder, not markup (the figures are Matplotlib text; HTML is the templates')
        template = template.replace("<" + key + ">", value)
    left = re.findall(r"<\w+>", template)
    if left:
        raise KeyError(f"no value for {', '.join(left)} in the label {template!r}")
    return template


def _style(style: dict, anchors: dict) -> dict:
    """``style`` with every value ``"@name"`` read from ``anchors`` (a style the geometry decides)."""
    return {k: anchors[v[1:]] if isinstance(v, str) and v.startswith("@") else v for k, v in style.items()}


def draw_items(ax, items, anchors: dict, values: dict) -> None:
    """Draw the ``items`` of a table in order; their points, vectors and lengths are names in ``anchors``.

    Items (``style``: keyword arguments of the Matplotlib call, ``"@name"`` read from ``anchors``):

    * ``("line", (p, q, ...), style)``: a polyline through the points;
    * ``("dot", p, style)``: a round marker at ``p`` (``plot(x, y, "o")``);
    * ``("text", p, label, style)``: ``label`` (a template, :func:`fill`) at ``p``;
    * ``("arrow", start, vec, label, pad, style)``: a frame axis (:func:`frame_arrow`);
    * ``("circle", centre, radius, style)``; ``("arc", centre, radius, a0, a1, style)`` (:func:`arc`);
    * ``("wheel", centre, plane, roller)``: a Mecanum wheel of radius ``anchors["r"]`` and width
      ``anchors["width"]`` (:func:`mecanum_wheel`);
    * ``("dim", a, b, label, offset, text_offset, style)``: a dimension line (:func:`dim`);
    * ``("if", flag, items)``: the ``items`` when ``anchors[flag]`` is true.
    """
    from matplotlib.patches import Circle

    at = anchors.__getitem__
    for kind, *f in items:
        if kind == "if":
            if at(f[0]):
                draw_items(ax, f[1], anchors, values)
        elif kind == "line":
            pts = [at(n) for n in f[0]]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], **_style(f[1], anchors))
        elif kind == "dot":
            ax.plot(*at(f[0]), "o", **_style(f[1], anchors))
        elif kind == "text":
            p = at(f[0])
            ax.text(p[0], p[1], fill(f[1], values), **_style(f[2], anchors))
        elif kind == "arrow":
            frame_arrow(ax, at(f[0]), at(f[1]), f[2], label_pad=at(f[3]), **_style(f[4], anchors))
        elif kind == "circle":
            ax.add_patch(Circle(at(f[0]), at(f[1]), **_style(f[2], anchors)))
        elif kind == "arc":
            arc(ax, at(f[0]), at(f[1]), at(f[2]), at(f[3]), **_style(f[4], anchors))
        elif kind == "wheel":
            mecanum_wheel(ax, at(f[0]), at(f[1]), at(f[2]), at("r"), at("width"))
        elif kind == "dim":
            dim(ax, at(f[0]), at(f[1]), fill(f[2], values), at(f[3]), text_offset=at(f[4]), **_style(f[5], anchors))
        else:
            raise ValueError(f"unknown item kind {kind!r}")


def coordinate(expr, edges: dict) -> float:
    """One coordinate of a route or a box: a number; ``"B.l"`` (edge ``l, r, b, t, cx, cy`` of block ``B``)
    or ``"name"`` (a value of ``edges``); ``(expr, delta)`` = ``expr + delta``; ``("mid", e1, e2)`` =
    ``0.5 * (e1 + e2)``."""
    if isinstance(expr, (int, float)):
        return expr
    if isinstance(expr, str):
        name, _, edge = expr.partition(".")
        return edges[name][edge] if edge else edges[name]
    if expr[0] == "mid":
        return 0.5 * (coordinate(expr[1], edges) + coordinate(expr[2], edges))
    return coordinate(expr[0], edges) + expr[1]


def place_blocks(ax, grid: dict, blocks, values: dict, colours: dict) -> dict:
    """Draw ``blocks`` ``(name, column, row, columns spanned, title, body template, colour)`` on the grid
    (``block_width``, ``gap``, ``x_start``, ``columns``, ``rows``: name -> (bottom, height)); returns the
    edges of each block by name (:func:`block`)."""
    bw, gap, x_start = grid["block_width"], grid["gap"], grid["x_start"]
    col = [x_start + k * (bw + gap) for k in range(grid["columns"])]
    edges = {}
    for name, c, row, span, title, body, fc in blocks:
        y, h = grid["rows"][row]
        w = bw if span == 1 else col[c + span - 1] + bw - col[c]
        edges[name] = block(ax, col[c], y, w, h, title, fill(body, values), fc=colours[fc])
    return edges


def group_box(ax, group: dict, edges: dict) -> None:
    """A dashed box (edges ``l, b, r, t``: :func:`coordinate`) with its caption inside, below the top edge."""
    from matplotlib.patches import FancyBboxPatch

    gx0, gy0, gx1, gy1 = (coordinate(group[k], edges) for k in ("l", "b", "r", "t"))
    ax.add_patch(FancyBboxPatch((gx0, gy0), gx1 - gx0, gy1 - gy0, **group["box"]))
    ax.text(0.5 * (gx0 + gx1), gy1 + group["caption_dy"], group["caption"], **group["caption_style"])


def draw_wires(ax, wires, edges: dict) -> None:
    """Draw the ``wires`` in order: ``{"route": ((x, y), ...), "label": ..., **wire options}`` (:func:`wire`)
    or ``{"dot": (x, y)}`` (:func:`dot`), every coordinate a :func:`coordinate` of ``edges``."""
    for w in wires:
        if "dot" in w:
            dot(ax, tuple(coordinate(e, edges) for e in w["dot"]))
            continue
        opts = {k: v for k, v in w.items() if k not in ("route", "label")}
        route = [tuple(coordinate(e, edges) for e in p) for p in w["route"]]
        wire(ax, route, w["label"], **opts)
