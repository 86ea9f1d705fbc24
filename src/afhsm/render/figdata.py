"""What a figure shows, as data: compare figures by content, not by PNG bytes.

A PNG's bytes change with FreeType, the fonts and matplotlib's rasteriser while the
plotted numbers stay the same, so a PNG hash cannot tell a font update from a
changed result.  :func:`figure_data` walks a drawn figure and collects, per axes,
the arrays its artists draw (line vertices, collection offsets and paths, images,
quiver vectors, patch outlines, in data coordinates), the axis limits and every
text string.  Nothing that depends on the font's metrics enters (no tick positions
of auto locators, no layout).  Each array is summarised by ``[n, min, max, mean,
rms]`` and the whole content is hashed: equal hashes mean the same numbers drawn;
summaries within a relative tolerance mean the same figure up to round-off (the
comparison is data, not drawing: ``afhsm.study.reference``).

``save`` writes ``<figure>.data.json`` beside each PNG (``afhsm.study.paper.figures``
calls it for every figure it saves).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

__all__ = ["figure_data", "data_path", "save"]


def _arrays_of(artist) -> list[tuple[str, np.ndarray]]:
    """The numeric arrays one artist draws (data coordinates)."""
    from matplotlib.collections import Collection
    from matplotlib.image import AxesImage
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.quiver import Quiver
    from matplotlib.spines import Spine

    out = []
    if isinstance(artist, Spine):
        return out
    if isinstance(artist, Line2D):
        out.append(("xy", artist.get_xydata()))
    elif isinstance(artist, Quiver):
        out += [("xy", artist.get_offsets()), ("u", artist.U), ("v", artist.V)]
    elif isinstance(artist, Collection):
        out.append(("offsets", artist.get_offsets()))
        paths = artist.get_paths()
        if paths:
            out.append(("paths", np.concatenate([p.vertices for p in paths])))
        arr = artist.get_array()
        if arr is not None:
            out.append(("array", arr))
    elif isinstance(artist, AxesImage):
        out.append(("image", artist.get_array()))
    elif isinstance(artist, Patch):
        try:
            verts = artist.get_patch_transform().transform(artist.get_path().vertices)
        except Exception:  # pragma: no cover - a patch without a data-space transform
            verts = artist.get_path().vertices
        out.append(("patch", verts))
    return out


def _summary(a) -> list:
    a = np.ma.filled(np.ma.asarray(a, dtype=np.float64), np.nan).ravel()
    f = a[np.isfinite(a)]
    if f.size == 0:
        return [int(a.size), None, None, None, None]
    return [int(a.size), float(f.min()), float(f.max()), float(f.mean()), float(math.sqrt(float(np.mean(f * f))))]


def figure_data(fig) -> dict:
    """``{"sha256", "arrays": {key: [n, min, max, mean, rms]}, "texts": [...]}`` of a drawn figure."""
    h = hashlib.sha256()
    arrays, texts = {}, []
    for i, ax in enumerate(fig.axes):
        lims = np.array([*ax.get_xlim(), *ax.get_ylim()], dtype=np.float64)
        arrays[f"ax{i}/limits"] = _summary(lims)
        h.update(lims.tobytes())
        for j, artist in enumerate(ax.get_children()):
            for name, arr in _arrays_of(artist):
                a = np.ascontiguousarray(np.ma.filled(np.ma.asarray(arr, dtype=np.float64), np.nan))
                key = f"ax{i}/{j}:{type(artist).__name__}/{name}"
                arrays[key] = _summary(a)
                h.update(key.encode() + a.tobytes())
        titles = [ax.get_title(loc) for loc in ("center", "left", "right")]
        labels = [ax.get_xlabel(), ax.get_ylabel(), *(t.get_text() for t in ax.texts)]
        texts += [t for t in titles + labels if t]
        leg = ax.get_legend()
        if leg is not None:
            texts += [t.get_text() for t in leg.get_texts()]
    texts += [t.get_text() for t in fig.texts if t.get_text()]
    if fig.get_suptitle():
        texts.append(fig.get_suptitle())
    h.update("\0".join(texts).encode())
    return {"sha256": h.hexdigest(), "arrays": arrays, "texts": texts}


def data_path(png) -> Path:
    """``figures/fig03.png`` -> ``figures/fig03.data.json``."""
    png = Path(png)
    return png.with_name(png.stem + ".data.json")


def save(fig, png) -> Path:
    """Write :func:`figure_data` of ``fig`` beside ``png`` (atomically)."""
    from ..plumbing._io import atomic_write_text

    return atomic_write_text(data_path(png), json.dumps(figure_data(fig), indent=1, allow_nan=False) + "\n")
