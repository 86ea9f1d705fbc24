"""Reading the project's input files: text that names its file and argument, and keyed tables.

:func:`read_text` is the one way a command reads an input file as text: a file that is
not UTF-8 raises :class:`InputFileError` ``"argument --summary: x.csv: not UTF-8 text
(byte 0xff at offset 12)"`` (the argument named when the caller knows it), and an empty
file, where one is refused, ``"<path>: empty file"``.  Any reader of YAML, CSV or JSON
can use it (it imports nothing of the project).

:func:`read_keyed_rows` reads one CSV table, or the concatenation of several (shards),
in which each row has a key (one or more columns).  A key that occurs twice is refused,
naming the file(s), the key columns, the key's values and the two line numbers (a
``dict`` built from the rows would keep the last one silently); so are expected keys that
no row has (``expect``).  :func:`refuse_duplicates` and :func:`refuse_missing` are the
same checks for rows that come from elsewhere (JSON files).

Every error is an :class:`InputFileError`, a ``ValueError`` that the command lines
(:mod:`afhsm.plumbing._cli`) turn into exit 2, bad input.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

__all__ = [
    "InputFileError",
    "read_text",
    "read_keyed_rows",
    "read_keyed_table",
    "refuse_duplicates",
    "refuse_missing",
    "key_text",
    "files_text",
]

#: at most this many missing keys are listed in a message
SHOWN = 3


class InputFileError(ValueError):
    """An input file is not UTF-8, empty, or has a duplicated or a missing row (exit 2)."""

    cli_exit_code = 2


def _where(path, arg: str | None) -> str:
    return f"argument {arg}: {os.fspath(path)}" if arg else os.fspath(path)


def read_text(path, arg: str | None = None, *, what: str = "", empty: bool = True, encoding: str = "utf-8") -> str:
    """The text of file ``path`` (UTF-8; ``encoding="utf-8-sig"`` drops a byte order mark).

    Parameters
    ----------
    path : path-like
        The file.  A missing or unreadable one raises the ``OSError`` of ``open`` (it names
        the file).
    arg : str, optional
        The command-line argument the file was given with (``"--summary"``); named in the message.
    what : str, optional
        What the file is ("summary CSV"), named in the message.
    empty : bool
        False: a file of no text but white space is refused.

    Raises
    ------
    InputFileError
        ``"[argument <arg>: ]<path>: [<what>: ]not UTF-8 text (byte 0xff at offset 12)"``, or
        ``"...: empty file"``.
    """
    data = Path(path).read_bytes()
    head = f"{_where(path, arg)}: {what + ': ' if what else ''}"
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{head}not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None
    if not empty and not text.strip():
        raise InputFileError(f"{head}empty file")
    return text


def key_text(columns: Sequence[str], key: Sequence) -> str:
    """``scenario='triangle', controller='sm'``: a key as its columns' values."""
    return ", ".join(f"{c}={v!r}" for c, v in zip(columns, key, strict=True))


def refuse_duplicates(keyed: Iterable[tuple[tuple, str]], columns: Sequence[str], what: str = "row") -> dict:
    """``{key: where}`` of ``(key, where)`` pairs; :class:`InputFileError` at the first key given twice.

    ``where`` says where the key was read (``"runs.csv line 4"``); the message names both places.
    """
    seen: dict = {}
    for key, where in keyed:
        if key in seen:
            again = " (one file given twice)" if seen[key] == where else ""
            raise InputFileError(
                # the key's values name its columns: no "(key ...)" list, so that the places (which
                # the cut of a long message would drop first, at its tail) stay in the one line
                f"duplicate {what} {key_text(columns, key)}: {seen[key]} and {where}{again}"
            )
        seen[key] = where
    return seen


def refuse_missing(
    seen: Mapping | Iterable, expect: Iterable[tuple], columns: Sequence[str], where: str, what: str = "row"
) -> None:
    """:class:`InputFileError` naming ``where`` and the first keys of ``expect`` not in ``seen``."""
    have = seen if isinstance(seen, Mapping) else set(seen)
    expect = list(dict.fromkeys(expect))
    missing = [k for k in expect if k not in have]
    if missing:
        shown = "; ".join(key_text(columns, k) for k in missing[:SHOWN])
        more = f" and {len(missing) - SHOWN} more" if len(missing) > SHOWN else ""
        raise InputFileError(
            f"{where}: no {what} {shown}{more} ({len(missing)} of the {len(expect)} expected {what}s of key "
            f"{', '.join(columns)} missing)"
        )


def read_keyed_rows(paths, key: Sequence[str], **kw) -> list[dict]:
    """The rows of :func:`read_keyed_table` (the same parameters)."""
    return read_keyed_table(paths, key, **kw)[1]


def read_keyed_table(
    paths,
    key: Sequence[str],
    *,
    arg: str | None = None,
    what: str = "CSV",
    need: Sequence[str] = (),
    expect: Iterable[tuple] | None = None,
    defaults: Mapping[str, str] | None = None,
    empty: bool = False,
    encoding: str = "utf-8",
) -> tuple[list[str], list[dict]]:
    """The header of the first file and the rows (dicts of text cells) of one CSV file or of
    several concatenated, each key once.

    Parameters
    ----------
    paths : path-like or sequence of them
        The file, or the files (shards) read one after the other.
    key : sequence of str
        The columns that identify a row.
    arg : str, optional
        The command-line argument the files were given with; named in the messages.
    what : str
        What the table is, named in the messages ("multiverse runs CSV").
    need : sequence of str
        Columns every file must have besides the key columns.
    expect : iterable of tuples, optional
        Keys (tuples of text, in the order of ``key``) that must all be present.
    defaults : mapping, optional
        The value of a key column a file does not have (an older table without it), and of an
        empty cell of it in the key; without one such a file is refused.
    empty : bool
        True: an empty file (no header) has no rows; by default it is refused.

    Raises
    ------
    InputFileError
        A file not UTF-8, empty (no header), missing a column, a key twice (in one file or
        across the files: both places named, with their line numbers), or an expected key absent.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    paths = list(paths)
    one = len(paths) == 1
    defaults = dict(defaults or {})
    key = tuple(key)
    rows: list[dict] = []
    keyed: list[tuple[tuple, str]] = []
    header: list[str] | None = None
    for p in paths:
        text = read_text(p, arg, what=what, empty=empty, encoding=encoding)
        if not text.strip():
            continue
        head = f"{_where(p, arg)}: {what}"
        reader = csv.DictReader(io.StringIO(text, newline=""))
        try:
            fields = list(reader.fieldnames or [])
            header = fields if header is None else header
            missing = [c for c in (*key, *need) if c not in fields and c not in defaults]
            if missing:
                raise InputFileError(f"{head}: no column(s) {missing}")
            absent = {c: v for c, v in defaults.items() if c not in fields}
            for r in reader:
                r.update(absent)
                rows.append(r)
                line = f"line {reader.line_num}"
                k = tuple(r.get(c) or defaults.get(c, "") for c in key)  # an empty cell: the default too
                keyed.append((k, line if one else f"{os.fspath(p)} {line}"))
        except csv.Error as exc:
            raise InputFileError(f"{head}: line {reader.line_num}: {exc}") from None
    where = f"{_where(paths[0], arg)}: {what}" if one else f"{files_text(paths, arg)}: {what}"
    try:
        seen = refuse_duplicates(keyed, key)
    except InputFileError as exc:  # the places name the files of several
        raise InputFileError(f"{where if one else (f'argument {arg}: ' if arg else '') + what}: {exc}") from None
    if expect is not None:
        refuse_missing(seen, expect, key, where)
    return header or [], rows


def files_text(paths, arg: str | None = None) -> str:
    """``argument <arg>: a.csv, b.csv ... (5 files)``: the files of a message."""
    paths = [paths] if isinstance(paths, (str, os.PathLike)) else list(paths)
    names = ", ".join(os.fspath(p) for p in paths[:2]) + (f" ... ({len(paths)} files)" if len(paths) > 2 else "")
    return f"argument {arg}: {names}" if arg else names
