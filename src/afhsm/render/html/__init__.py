"""The HTML of the project: Jinja2 templates rendered through one environment.

Every HTML page or fragment the package writes (the report ``results/report.html`` and
its text version, the summary table ``results/tables/summary.html``) is a template of
``templates/`` rendered by :func:`render`; the Python side hands the templates data
(rows, numbers, texts), never markup.  The rules:

* one escape path: the environment autoescapes every value; no hand-written escaping;
* one table builder: the ``table`` macro of ``templates/macros.html.j2``, every table
  in its own scroll box;
* one stylesheet, ``templates/report.css``, inlined into the page (the report is one
  self-contained file); the colour of each verdict status is a class of it, named by
  :data:`STATUS_CLASS`;
* a figure is data (``{"path", "alt"}``, :func:`afhsm.render.embed.report_image`); the ``img``
  macro embeds it as the data URI of :func:`afhsm.render.embed.report_png` (:func:`data_uri`),
  or, in the text version of the report, names it; the ``figure`` macro links its full-size
  PNG and PDF relative to the page (:func:`file_links`, the page's folder ``out_dir``), and the
  thumbnail index and the first screen embed small copies (:func:`thumb_uri`).

The templates are package data (the wheel carries them; ``afhsm.plumbing.codehash`` hashes them
with this package, so a template edit reruns exactly the jobs that render HTML).
"""

from __future__ import annotations

import base64
import functools
import os
from pathlib import Path

import jinja2

__all__ = ["STATUS_CLASS", "data_uri", "environment", "file_links", "render", "stylesheet", "thumb_uri"]

#: the stylesheet's class of each status of a verdict or check (its colour is the stylesheet's)
STATUS_CLASS = {
    "reproduced": "good",
    "not_reproduced": "bad",
    "inconclusive": "tie",
    "not_checkable": "muted",
    "consistent": "muted",
    "inconsistent": "bad",
    "not_exercised": "muted",
    "undefined": "muted",  # a gain rule without gains at this setting (afhsm.study.gain_rules.RuleUndefined)
}


def _fmt(value, spec: str = "") -> str:
    """``format(value, spec)``: the templates write numbers as the f-strings did."""
    return format(value, spec)


@functools.cache
def environment() -> jinja2.Environment:
    """The one environment: templates of this package, autoescape on, undefined names an error."""
    env = jinja2.Environment(
        loader=jinja2.PackageLoader(__name__, "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        extensions=["jinja2.ext.do"],
    )
    env.filters["fmt"] = _fmt
    env.filters["data_uri"] = data_uri
    env.filters["thumb_uri"] = thumb_uri
    env.filters["file_links"] = file_links
    env.globals["STATUS_CLASS"] = STATUS_CLASS
    return env


def render(name: str, **context) -> str:
    """Template ``name`` of ``templates/`` rendered with ``context``."""
    return environment().get_template(name).render(**context)


def stylesheet() -> str:
    """The stylesheet every page inlines (``templates/report.css``)."""
    return environment().loader.get_source(environment(), "report.css")[0]


def data_uri(path) -> str:
    """The PNG at ``path`` as a ``data:`` URI of :func:`~afhsm.render.embed.report_png` (the page is self-contained)."""
    from ..embed import report_png

    data = base64.b64encode(report_png(Path(path).read_bytes())).decode()
    return f"data:image/png;base64,{data}"


#: the width of a thumbnail (px): the figure index and the first screen's fronts
THUMB_WIDTH = 240


def thumb_uri(path, width: int = THUMB_WIDTH) -> str:
    """A small copy of the PNG at ``path`` (``width`` px wide, palette PNG) as a ``data:`` URI:
    the thumbnails cost a few kB each, not a second copy of every figure."""
    path = Path(path)
    return _thumb(str(path), path.stat().st_mtime_ns, int(width))


@functools.lru_cache(maxsize=256)
def _thumb(path: str, _mtime: int, width: int) -> str:
    import io

    from PIL import Image

    with Image.open(path) as im:
        rgb = im.convert("RGB")
    height = max(1, round(rgb.height * width / rgb.width))
    small = rgb.resize((width, height), Image.Resampling.LANCZOS)
    out = io.BytesIO()
    small.quantize(128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(out, "PNG", optimize=True)
    return "data:image/png;base64," + base64.b64encode(out.getvalue()).decode()


def file_links(path, out_dir) -> list[tuple[str, str]]:
    """``[("PNG", href), ("PDF", href)]``: the full-size files of the figure at ``path``, each that
    exists, as links relative to the page's folder ``out_dir`` (the report links, never copies)."""
    png = Path(path)
    out = []
    for label, p in (("PNG", png), ("PDF", png.with_suffix(".pdf"))):
        if p.is_file():
            out.append((label, Path(os.path.relpath(p.resolve(), Path(out_dir).resolve())).as_posix()))
    return out
