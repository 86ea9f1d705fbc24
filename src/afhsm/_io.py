"""Atomic file output, one implementation for every writer of the project.

:func:`atomic_write` writes through a temporary file in the destination's folder,
flushes and fsyncs it, then renames it over the destination (``os.replace``, atomic
on POSIX); on any error the temporary file is removed.  An interrupted or failing
job therefore never leaves a partial or corrupt output behind, and a reader sees
either the old file or the complete new one.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO

import numpy as np

__all__ = ["atomic_write", "atomic_write_text", "atomic_write_json", "atomic_savez", "csv_text"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path, write: Callable[[IO[bytes]], None]) -> Path:
    """Call ``write(fh)`` on a binary temporary file, then move it to ``path``.

    Parameters
    ----------
    path : path-like
        Destination; its folder is created if needed.
    write : callable
        Writes the whole content to the open binary file object it is given.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp gives 0600 and os.replace keeps it: give the mode open() would (0666 less the umask)
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) atomically."""
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


def atomic_write_json(path, doc) -> Path:
    """Write ``doc`` as strict JSON (indent 2, no NaN) atomically."""
    text = json.dumps(doc, indent=2, allow_nan=False) + "\n"
    return atomic_write_text(path, text)


def atomic_savez(path, **arrays) -> Path:
    """``numpy.savez_compressed`` atomically."""
    return atomic_write(path, lambda fh: np.savez_compressed(fh, **arrays))


def csv_text(rows, columns=None, *, extra: str = "raise") -> str:
    """CSV text of ``rows`` (mappings), the one table format of every writer of the project.

    ``columns``: the header, in order; by default every key of the rows in first-seen
    order.  Floats are written with ``repr`` (the shortest text that reads back to the
    same double, so a table round-trips exactly), None and absent cells as empty
    cells, everything else with ``str``.  Lines end in ``\\n``.  A key of a row not in
    ``columns`` raises ValueError unless ``extra="ignore"`` (a writer that selects columns).
    """
    import csv
    import io

    rows = list(rows)
    cols = list(columns) if columns is not None else list(dict.fromkeys(k for r in rows for k in r))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n", restval="", extrasaction=extra)
    w.writeheader()
    for r in rows:
        w.writerow({k: (repr(float(v)) if isinstance(v, float) else v) for k, v in r.items()})
    return buf.getvalue()
