"""The look and the writing of every figure of the project: one style, one atomic save.

The plots (:mod:`~afhsm.study.paper.figures` and the study figures) draw inside
:func:`style_context`: Matplotlib's default style plus ours, whatever the user's
matplotlibrc or notebook style, so they share fonts and sizes.  Every renderer
(:mod:`~afhsm.study.paper.diagrams` too, which has a style of its own) writes with
:func:`save_atomic`, so two runs give byte-identical files: PNGs without a
``Software`` stamp, PDFs without ``CreationDate``/``ModDate``; a temporary file in
the output folder renamed into place, so an interrupted run never leaves a partial
figure; next to every PNG its figure data (:mod:`afhsm.render.figdata`), what the
reference check compares.  Renderers import these from here, not from one another.

The rules every figure keeps (tested on the drawn figures, ``tests/test_readability.py``):

* SM and AFHSM differ in colour, in grey value and in line style (and marker where
  their lines overlap): :data:`CONTROLLER_STYLE`, the same in every figure;
* every text at least :data:`MIN_FONT_PT` at the size the report shows the figure
  (:func:`report_scale`: the report shows a PNG at its pixel size, shrunk to the
  image column of an 800 px window, :data:`REPORT_WIDTH_PX`, as Chromium measures it), PNGs at :data:`DPI`;
* log and symlog axes tick every decade they show (:func:`decade_ticks`);
* colour scales colour-blind safe (viridis / cividis, or the blue-orange
  :data:`DIVERGING` map), never red-green.
"""

from __future__ import annotations

import contextlib
import math
import os
import secrets
from pathlib import Path

from ..numerics import detmath
from . import figdata
from .embed import report_png

#: Every controller's colour and marker, the one palette of the comparison figures:
#: Okabe-Ito colours, each controller with its own marker so that grey prints tell them apart too.
#: SM and AFHSM keep :data:`CONTROLLER_STYLE`'s colours; AFHSM's adaptation rates eta are shades
#: of its blue (its ``eta_cmap``, light = small eta).  ``sm_int``: SM + integral action
#: (:func:`afhsm.engine.design.design_integral_gain`).
CONTROLLER_PALETTE = {
    "sm": {"color": "#B23A00", "marker": "o", "label": "SM"},
    "afhsm": {"color": "#56B4E9", "marker": "^", "label": "AFHSM", "eta_cmap": "Blues"},
    "sm_tanh": {"color": "#009E73", "marker": "s", "label": "boundary-layer SM"},
    "sta": {"color": "#CC79A7", "marker": "D", "label": "super-twisting"},
    "sm_int": {"color": "#E69F00", "marker": "v", "label": "SM + integral action"},
    "ct_lqr": {"color": "#000000", "marker": "X", "label": "computed torque + LQR"},
}

__all__ = [
    "CONTROLLER_PALETTE",
    "CONTROLLER_STYLE",
    "DIVERGING",
    "DPI",
    "FIG_WIDTH_IN",
    "MIN_FONT_PT",
    "PDF_RASTER_DPI",
    "REPORT_WIDTH_PX",
    "STYLE_FILE",
    "decade_ticks",
    "diverging_cmap",
    "pow10",
    "report_png",
    "report_scale",
    "save_atomic",
    "smallest_font",
    "style_context",
    "text_colour_on",
]

DPI = 150
PDF_RASTER_DPI = 200  # torque bands are rasterised inside the PDF
#: smallest text, pt, at the size the report shows a figure
MIN_FONT_PT = 8.0
#: width of the report's image column, CSS px, in the narrowest window the report is read in (800 px):
#: what Chromium shows (body padding .5em and the figure's padding and border taken off), measured by
#: tests/test_readability.py::test_figure_text_in_chromium_at_800_px, which fails if the page's CSS
#: moves it.  A wider PNG is shrunk to it.  (It was 1150 px, the column of a 1400 px window: a figure
#: readable there showed 5.5-6.1 pt text at 800 px.)
REPORT_WIDTH_PX = 763
#: the widest figure, in, whose text the report shows at its own size in that column (763 px at
#: 96 px/in is 7.95 in): the figures of the report are drawn this wide, with text of MIN_FONT_PT or more
FIG_WIDTH_IN = 7.9
#: CSS pixels per inch
_CSS_PX_PER_IN = 96.0

#: SM and AFHSM in every figure.  Colour, grey value (SM 0.34, AFHSM 0.62), line style and
#: marker each tell them apart: SM dark vermillion dashed with open circles, AFHSM light sky
#: blue (Okabe-Ito) solid with filled triangles.
CONTROLLER_STYLE = {
    "sm": {"color": "#B23A00", "ls": (0, (5, 1.8)), "marker": "o", "mfc": "white", "label": "SM"},
    "afhsm": {"color": "#56B4E9", "ls": "-", "marker": "^", "mfc": "#56B4E9", "label": "AFHSM"},
}
#: blue-orange diverging colours (Okabe-Ito blue, white, orange): blue below the centre, orange above
DIVERGING = ("#0072B2", "#F7F7F7", "#E69F00")


def diverging_cmap():
    """The colour-blind-safe blue-white-orange map of :data:`DIVERGING` (no red-green)."""
    from matplotlib.colors import LinearSegmentedColormap

    return LinearSegmentedColormap.from_list("afhsm_blue_orange", list(DIVERGING), N=256)


def text_colour_on(rgba) -> str:
    """``"black"`` or ``"white"``, whichever reads better on a cell of colour ``rgba`` (its luma)."""
    r, g, b = rgba[:3]
    return "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"


def report_scale(fig, shown_px: float | None = None) -> float:
    """How large the report shows ``fig`` relative to its own size (1 = the PDF's size).

    ``shown_px``: the width, CSS px, the browser shows the image at (as measured); by default
    the report's: a PNG of ``DPI`` at its pixel size (96 CSS px per inch), shrunk to
    :data:`REPORT_WIDTH_PX`: a figure up to 5.1 in wide appears enlarged (x 1.56), a wider
    one shrunk (a 7.95 in figure shows its own size).
    """
    w_in = float(fig.get_figwidth())
    if shown_px is None:
        shown_px = min(w_in * DPI, REPORT_WIDTH_PX)
    if not shown_px > 0:
        raise ValueError(f"shown_px must be a positive width in CSS px, not {shown_px!r}")
    return float(shown_px) / (_CSS_PX_PER_IN * w_in)


def smallest_font(fig, shown_px: float | None = None) -> tuple[float, str]:
    """``(size, text)`` of the smallest visible, non-empty text of the drawn ``fig``, pt at the
    size the report shows it (``shown_px`` CSS px wide, by default :func:`report_scale`'s),
    never above its own size (the PDF): ``size * min(1, report_scale)``."""
    from matplotlib.text import Text

    fig.draw_without_rendering()
    scale = min(1.0, report_scale(fig, shown_px))
    best = (math.inf, "")
    for t in fig.findobj(Text):
        if not t.get_visible() or not t.get_text().strip():
            continue
        if t.axes is not None and not t.axes.get_visible():
            continue
        size = float(t.get_fontsize()) * scale
        if size < best[0]:
            best = (size, t.get_text())
    return best


def pow10(e: int) -> float:
    """``10**e`` for an integer ``e``, by :func:`afhsm.numerics.detmath.exp10` (exact for ``|e| <= 22``).

    Python's ``10.0**e`` calls the C library's ``pow``, whose last bit is the libm's; axis limits and
    ticks reach ``figures/*.data.json``, so they take the same bits on every machine.

    Parameters
    ----------
    e : int
        The decade.

    Returns
    -------
    float
        ``10**e``; the exact power, or its correctly rounded reciprocal, for ``|e| <= 22``.

    Examples
    --------
    >>> pow10(3), pow10(-2)
    (1000.0, 0.01)
    """
    return detmath.exp10(float(e))


def decade_ticks(axis, lo: float, hi: float, linthresh: float | None = None) -> None:
    """Major ticks on every decade of ``[lo, hi]`` that the ``axis`` (x or y of a log or symlog
    axes) shows, labelled plainly; on a symlog axis (``linthresh``) also 0; on a side that
    spans fewer than two decades the 2 and 5 in between (and the 3 below one decade), and on a wider one the largest 2 or 5
    below the end when the last decade lies below half of it, so that the data's end is labelled.
    Labels closer than :data:`_MIN_LABEL_GAP` of the axis are thinned (decades kept first)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    def side(a: float, b: float) -> tuple[list, list]:
        """Positive major and minor ticks in [a, b], 0 < a < b."""
        e0, e1 = math.floor(detmath.log10(a)), math.ceil(detmath.log10(b))
        span = detmath.log10(b / a)
        mult = (1.0,) if span >= 2.0 else (1.0, 2.0, 5.0) if span >= 1.0 else (1.0, 2.0, 3.0, 5.0)
        inside = lambda v: a * (1 - 1e-9) <= v <= b * (1 + 1e-9)  # noqa: E731
        major = [m * pow10(e) for e in range(e0, e1 + 1) for m in mult if inside(m * pow10(e))]
        top = [m * pow10(e) for e in range(e0, e1 + 1) for m in (2.0, 5.0) if inside(m * pow10(e))]
        if major and top and max(major) < 0.5 * b and max(top) > max(major):
            major.append(max(top))  # label the partial decade at the top as well
        minor = [m * pow10(e) for e in range(e0, e1 + 1) for m in range(2, 10) if a <= m * pow10(e) <= b]
        return major, [v for v in minor if v not in major]

    if linthresh is None:
        major, minor = side(lo, hi)
        if len(major) < 2:  # less than a decade with no 1-2-3-5 inside: a few round values, labelled
            from matplotlib.ticker import MaxNLocator  # plainly (Matplotlib's own read "2×10⁰")

            nice = [float(v) for v in MaxNLocator(4).tick_values(lo, hi) if lo <= v <= hi and v > 0]
            major, minor = sorted(set(major) | set(nice)), []
    else:
        major, minor = [0.0], []
        if hi > linthresh:
            p, q = side(linthresh, hi)
            major += p
            minor += q
        if lo < -linthresh:
            p, q = side(linthresh, -lo)
            major += [-v for v in p]
            minor += [-v for v in q]
        major = sorted(set(major))
    major = _thinned(axis, major, lo, hi, linthresh)
    axis.set_major_locator(FixedLocator(major))
    axis.set_minor_locator(FixedLocator(sorted(minor)))
    axis.set_major_formatter(FuncFormatter(_plain))
    axis.set_minor_formatter(NullFormatter())


#: the smallest gap between two labelled ticks, as a fraction of the axis length
_MIN_LABEL_GAP = 0.04


def _thinned(axis, ticks: list, lo: float, hi: float, linthresh: float | None) -> list:
    """``ticks`` without those closer than :data:`_MIN_LABEL_GAP` of the axis to one kept before;
    kept first: 0, the decades, +-linthresh, then the others from the ends inwards."""
    import numpy as np

    tr = axis.get_transform()
    at = lambda v: float(tr.transform(np.array([[v]], dtype=float))[0, 0])  # noqa: E731
    length = abs(at(hi) - at(lo))
    if not ticks or not math.isfinite(length) or length == 0:
        return ticks

    def rank(v):
        if v == 0:
            return (0, 0.0)
        if abs(detmath.log10(abs(v)) - round(detmath.log10(abs(v)))) < 1e-9:
            return (1, -abs(v))
        if linthresh is not None and math.isclose(abs(v), linthresh):
            return (2, 0.0)
        return (3, -abs(v))

    kept: list = []
    for v in sorted(ticks, key=rank):
        if all(abs(at(v) - at(k)) >= _MIN_LABEL_GAP * length for k in kept):
            kept.append(v)
    return sorted(kept)


def _plain(v, _pos=None) -> str:
    """0.01, 0.1, 1, 10 ... written out; 10^k beyond 10^±3."""
    if v == 0:
        return "0"
    e = math.floor(detmath.log10(abs(v)) + 1e-9)
    if -3 <= e <= 3:
        return f"{v:g}"
    m = abs(v) / pow10(e)
    head = "-" if v < 0 else ""
    return f"${head}10^{{{e}}}$" if abs(m - 1) < 1e-9 else f"${head}{m:g}\\times10^{{{e}}}$"


def save_atomic(fig, path: Path, fmt: str) -> None:
    """Write ``fig`` to ``path`` via a temporary file in the same folder and a rename."""
    for _ in range(100):
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
        try:  # O_EXCL: never reuse a name; mode 0o666 & ~umask like a normal file
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            break
        except FileExistsError:
            continue
    else:  # pragma: no cover
        raise OSError(f"cannot create a temporary file next to {path}")
    try:
        with os.fdopen(fd, "wb") as fh:
            if fmt == "pdf":
                fig.savefig(fh, format="pdf", dpi=PDF_RASTER_DPI, metadata={"CreationDate": None, "ModDate": None})
            else:  # a 256-colour palette PNG of the same pixels: a third of the bytes (report_png)
                import io

                buf = io.BytesIO()
                fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
                fh.write(report_png(buf.getvalue()))
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    if fmt == "png":  # what the figure shows, compared by afhsm.study.reference (PNG bytes follow the fonts)
        figdata.save(fig, path)


#: the one matplotlib style file of every renderer (package data of afhsm.render)
STYLE_FILE = Path(__file__).resolve().parent / "templates" / "afhsm.mplstyle"


@contextlib.contextmanager
def style_context():
    """Matplotlib's default style plus :data:`STYLE_FILE`, independent of any matplotlibrc /
    notebook style."""
    import matplotlib.style as mstyle

    with mstyle.context(["default", str(STYLE_FILE)]):
        yield
