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
  or, in the text version of the report, names it.

The templates are package data (the wheel carries them; ``afhsm.codehash`` hashes them
with this package, so a template edit reruns exactly the jobs that render HTML).
"""

from __future__ import annotations

import base64
import functools
from pathlib import Path

import jinja2

__all__ = ["STATUS_CLASS", "data_uri", "environment", "render", "stylesheet"]

#: the stylesheet's class of each status of a verdict or check (its colour is the stylesheet's)
STATUS_CLASS = {
    "reproduced": "good",
    "not_reproduced": "bad",
    "inconclusive": "tie",
    "not_checkable": "muted",
    "consistent": "muted",
    "inconsistent": "bad",
    "not_exercised": "muted",
    "undefined": "muted",  # a gain rule without a fixed point at this setting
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
