"""Atomic file output, one implementation for every writer of the project.

:func:`atomic_write` writes through a temporary file in the destination's folder,
flushes and fsyncs it, then renames it over the destination (``os.replace``, atomic
on POSIX); on any error the temporary file is removed.  An interrupted or failing
job therefore never leaves a partial or corrupt output behind, and a reader sees
either the old file or the complete new one.

:func:`reading` is the other direction: inside it, a file whose content is malformed
(bad JSON, YAML, CSV or NPZ, a missing column) raises ``ValueError`` naming the file,
so that the command line's message says which input is at fault.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

import numpy as np

__all__ = [
    "atomic_write",
    "atomic_write_text",
    "atomic_write_json",
    "atomic_savez",
    "check_output",
    "csv_text",
    "reading",
    "read_rows",
]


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
    if path.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a file to write", str(path))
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


def check_output(path, folder: bool = False) -> Path:
    """Refuse, before any computation, an output that could not be written after it.

    Nothing is created: the nearest existing folder above ``path`` must be a folder this
    process may write in (the rest is made when the output is written), and ``path``
    itself must not be a folder (``folder=False``: a file to write) or a file
    (``folder=True``: a folder to write in).  Each command that computes before it
    writes calls this on every output first, so that a bad path costs no simulation.

    Parameters
    ----------
    path : path-like
        The output given on the command line.
    folder : bool
        Whether the output is a folder (an ``--out`` folder) rather than a file.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    IsADirectoryError, NotADirectoryError, PermissionError
        Naming the path at fault (exit status 2 on the command line).
    """
    path = Path(path)
    if not folder and path.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a file to write", str(path))
    if folder and path.exists() and not path.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "is a file, not a folder to write in", str(path))
    above = path if folder and path.is_dir() else path.parent
    while not above.exists() and above != above.parent:  # the folders to be made
        above = above.parent
    if not above.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "is a file, not a folder (in the output path)", str(above))
    if not os.access(above, os.W_OK | os.X_OK):
        raise PermissionError(errno.EACCES, "cannot write in this folder", str(above))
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


@contextlib.contextmanager
def reading(path, what: str = "") -> Iterator[None]:
    """Read ``path`` (a ``what``: "CSV", "claims YAML", ...) inside this block.

    An error of the content (a ValueError such as bad JSON or a non-number, a missing
    key or column, a YAML, CSV or NPZ format error, or a TypeError / AttributeError /
    IndexError from a document of the wrong shape) is raised again as ``ValueError``
    ``"<path>: <what>: <message>"``; an OSError (missing, unreadable) passes unchanged,
    as it names its file.
    """
    import csv
    import zipfile

    import yaml

    from ._cli import describe

    try:
        yield
    except OSError:
        raise
    except (
        KeyError,
        ValueError,
        TypeError,
        AttributeError,
        IndexError,
        EOFError,
        csv.Error,
        zipfile.BadZipFile,
        yaml.YAMLError,
    ) as exc:
        if isinstance(exc, ValueError) and str(path) in str(exc):
            raise  # names the file already
        raise ValueError(f"{path}: {what + ': ' if what else ''}{describe(exc)}") from exc


def read_rows(path, need=(), what: str = "CSV") -> list[dict]:
    """The rows of a CSV file as dicts (cells as text); ValueError naming the file and the
    column when a column of ``need`` is missing (a file of another table, or no header)."""
    import csv

    with open(path, newline="", encoding="utf-8") as fh, reading(path, what):
        reader = csv.DictReader(fh)
        rows = list(reader)
        missing = [c for c in need if c not in (reader.fieldnames or ())]
        if missing:
            raise ValueError(f"no column(s) {missing}")
    return rows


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
