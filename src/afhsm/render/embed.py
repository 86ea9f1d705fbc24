"""A figure's PNG as it is saved and embedded: the palette PNG and the report's reference to a figure.

:func:`report_png` is what :func:`afhsm.render.style.save_atomic` writes and what the HTML
report embeds (:func:`afhsm.render.html.data_uri`); :func:`report_image` is a figure as the
report's data holds it.  Pillow only, no drawing: the HTML renderer embeds figures without
importing matplotlib (a new matplotlib reruns what draws, not what only writes HTML).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["report_image", "report_png"]


def report_png(raw: bytes) -> bytes:
    """A figure as it is saved and embedded: the same pixels in a 256-colour palette PNG.

    A plot holds a few line colours and their anti-aliasing; median-cut quantisation without
    dithering keeps them and the figure's full resolution (labels stay sharp at 150 dpi), at
    a fraction of the bytes (measured: docs/performance.md, "Other measurements"), for every reader of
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


def report_image(path, alt: str | None = None) -> dict:
    """A figure as the report embeds it: ``{"path", "alt"}`` (``alt``: the file name); the HTML
    templates (:mod:`afhsm.render.html`) embed the PNG as a data URI of :func:`report_png`."""
    path = Path(path)
    return {"path": path, "alt": alt or path.name}
