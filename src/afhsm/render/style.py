"""The look and the writing of every figure of the project: one style, one atomic save.

The plots (:mod:`~afhsm.render.figures` and the study figures) draw inside
:func:`style_context`: Matplotlib's default style plus ours, whatever the user's
matplotlibrc or notebook style, so they share fonts and sizes.  Every renderer
(:mod:`~afhsm.render.diagrams` too, which has a style of its own) writes with
:func:`save_atomic`, so two runs give byte-identical files: PNGs without a
``Software`` stamp, PDFs without ``CreationDate``/``ModDate``; a temporary file in
the output folder renamed into place, so an interrupted run never leaves a partial
figure; next to every PNG its figure data (:mod:`afhsm.render.figdata`), what the
reference check compares.  Renderers import these from here, not from one another.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

from . import figdata

__all__ = ["DPI", "PDF_RASTER_DPI", "embed_png", "report_png", "save_atomic", "style_context"]

DPI = 150
PDF_RASTER_DPI = 200  # torque bands are rasterised inside the PDF


def report_png(raw: bytes) -> bytes:
    """A figure as it is saved and embedded: the same pixels in a 256-colour palette PNG.

    A plot holds a few line colours and their anti-aliasing; median-cut quantisation without
    dithering keeps them and the figure's full resolution (labels stay sharp at 150 dpi), at
    about a third of the bytes (the report's 44 images: 7.2 MB -> 2.6 MB), for every reader of
    the PNG files and of both reports (Snakemake's embeds the files as they are).  Deterministic,
    so an unchanged figure gives unchanged bytes; a palette PNG passes through unchanged in size.
    """
    import io

    from PIL import Image

    with Image.open(io.BytesIO(raw)) as im:
        rgba = im.convert("RGBA")
    rgb = Image.alpha_composite(Image.new("RGBA", rgba.size, "white"), rgba).convert("RGB")
    out = io.BytesIO()
    rgb.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(out, "PNG", optimize=True)
    return out.getvalue() if out.tell() < len(raw) else raw


def embed_png(path: Path, alt: str | None = None) -> str:
    """``<img>`` of the PNG at ``path`` as a data URI of :func:`report_png` (``alt``: the file name)."""
    import base64
    import html

    path = Path(path)
    data = base64.b64encode(report_png(path.read_bytes())).decode()
    return f'<img alt="{html.escape(alt or path.name)}" src="data:image/png;base64,{data}">'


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


def _style():
    return {
        "font.size": 10,
        "axes.titlesize": 10,
        "axes.labelsize": 10,
        "xtick.labelsize": 9,
        "ytick.labelsize": 9,
        "legend.fontsize": 9,
        "pdf.fonttype": 3,
        "svg.hashsalt": "afhsm",
        "path.simplify": True,
    }


@contextlib.contextmanager
def style_context():
    """Matplotlib's default style plus ours, independent of any matplotlibrc / notebook style."""
    import matplotlib as mpl
    import matplotlib.style as mstyle

    with mstyle.context("default"), mpl.rc_context(_style()):
        yield
