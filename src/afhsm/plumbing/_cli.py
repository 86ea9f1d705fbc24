"""The one error wrapper of every command line: ``afhsm <study> <verb>`` and ``paper-check``.

Each command's ``main(argv) -> int`` is decorated with :func:`command`; the
dispatcher (:mod:`afhsm.cli`) and ``paper-check`` (:mod:`paper_check.cli`) go through
the same wrapper.  An exception that leaves ``main`` becomes one line on stderr::

    afhsm run: error: argument --config: cfg.yaml: No such file or directory

naming the command, the argument whose value the message is about (when one is) and
the value, with no traceback, and an exit status:

* 2, bad input: a missing, unreadable or malformed file (YAML, JSON, CSV, NPZ), a
  config that fails validation, an unknown name, a bad number (:data:`INPUT_ERRORS`,
  and any exception whose class sets ``cli_exit_code = 2``, as
  :class:`paper_check.inputs.InputError` does).  argparse's usage errors exit 2 too,
  through its own ``SystemExit``, which passes through untouched.
* 1, a failed computation: :class:`afhsm.engine.simulate.SimulationDiverged` or any other
  exception.  (A ValueError counts as bad input wherever it comes from: the package
  raises it for inputs, and names them.)

``--debug`` anywhere before a ``--`` (``afhsm --debug run ...``), or ``AFHSM_DEBUG=1``
in the environment, re-raises instead, so that the traceback shows.  Any other value
of ``AFHSM_DEBUG`` than 1/true/yes, 0/false/no or empty is refused, exit 2, before
the command runs (:func:`afhsm.plumbing.envvars.flag`).

The text quoted from an exception is cut (head and tail kept), so that a message never
dumps a whole config, row or file: at most :data:`VALUE_CHARS` characters of a value,
:data:`BODY_CHARS` of the whole message.
"""

from __future__ import annotations

import contextvars
import csv
import errno
import functools
import os
import re
import sys
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path

import yaml

from . import envvars

__all__ = [
    "DEBUG_ENV",
    "INPUT_ERRORS",
    "command",
    "debug_enabled",
    "describe",
    "error_message",
    "exit_code_of",
    "output",
    "refuse_at_import",
    "run",
    "shorten",
]

#: environment variable that turns on --debug (1, true, yes)
DEBUG_ENV = "AFHSM_DEBUG"
#: exceptions that mean bad input (exit 2); anything else is a failed computation (exit 1)
INPUT_ERRORS: tuple[type[BaseException], ...] = (
    ValueError,  # includes json.JSONDecodeError, UnicodeDecodeError, the config's validation errors
    KeyError,  # a key of a YAML file or a column of a CSV file that is not there
    FileNotFoundError,
    FileExistsError,  # a file where a folder is to be made
    IsADirectoryError,
    NotADirectoryError,
    PermissionError,
    EOFError,  # numpy.load of an empty file
    zipfile.BadZipFile,
    csv.Error,
    yaml.YAMLError,
)
#: errno of any other OSError that is a bad path given (exit 2), not a failing disk or system
BAD_PATH_ERRNOS = frozenset({errno.ENAMETOOLONG, errno.ELOOP, errno.EROFS})
#: at most this many characters of a value (a path, a name) in a message
VALUE_CHARS = 200
#: at most this many characters of the message after ``<prog>: error: `` (a line stays under 400)
BODY_CHARS = 340

_debug: contextvars.ContextVar[bool] = contextvars.ContextVar("afhsm_cli_debug", default=False)


def debug_enabled() -> bool:
    """True under ``--debug`` (of this call or an enclosing one) or ``AFHSM_DEBUG=1``."""
    try:
        return _debug.get() or envvars.flag(DEBUG_ENV)
    except envvars.EnvVarError:
        return False  # :func:`run` refuses it before the command runs; an error's handler must not raise


def exit_code_of(exc: BaseException) -> int:
    """2 for bad input, 1 for a failed computation (see the module docstring)."""
    code = getattr(exc, "cli_exit_code", None)
    if code in (1, 2):
        return code
    if isinstance(exc, OSError) and exc.errno in BAD_PATH_ERRNOS:
        return 2
    return 2 if isinstance(exc, INPUT_ERRORS) else 1


def shorten(text: str, limit: int) -> str:
    """``text`` of at most ``limit`` characters: its head, ``...``, its tail."""
    if len(text) <= limit:
        return text
    tail = max(limit // 4, 1)
    return text[: limit - tail - 5] + " ... " + text[-tail:]


def describe(exc: BaseException) -> str:
    """The exception as one line of text (an OSError as ``file: reason``, a KeyError as the key
    missing), without its notes."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        name = os.fsdecode(exc.filename)
        why = exc.strerror
        if isinstance(exc, FileExistsError) and os.path.exists(name) and not os.path.isdir(name):
            why = "is a file, not a folder"  # a folder to create (an output's parent) is a file
        text = f"{shorten(name, VALUE_CHARS)}: {why}"
        if exc.filename2 is not None:
            text += f" (and {shorten(os.fsdecode(exc.filename2), VALUE_CHARS)})"
    elif isinstance(exc, KeyError) and len(exc.args) == 1:
        key = exc.args[0]
        text = key if isinstance(key, str) and " " in key else f"no key or column {key!r}"
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def _pairs(argv: Sequence[str]) -> list[tuple[str | None, str]]:
    """(option or None, value) for the values of ``argv``: an option's first value, or a positional."""
    out: list[tuple[str | None, str]] = []
    opt = None
    for i, tok in enumerate(argv):
        if tok == "--":
            out += [(None, t) for t in argv[i + 1 :]]
            break
        if tok.startswith("-") and len(tok) > 1 and not re.fullmatch(r"-[\d.]+(e[-+]?\d+)?", tok):
            name, eq, val = tok.partition("=")
            if eq and name.startswith("--"):
                out.append((name, val))
                opt = None
            else:
                opt = tok
            continue
        out.append((opt, tok))
        opt = None
    return out


def _occurs(value: str, text: str) -> bool:
    """``value`` occurs in ``text`` as a whole word, path or path prefix."""
    return bool(re.search(rf"(?<![\w.-]){re.escape(value)}(?![\w-])", text))


def _blame(argv: Sequence[str], exc: BaseException, text: str) -> tuple[str | None, str] | None:
    """The (option, value) of ``argv`` the message is about: the file of an OSError, or the
    longest value that occurs in the message (None when no value does)."""
    pairs = [(o, v) for o, v in _pairs(argv) if len(v) > 1]
    filename = getattr(exc, "filename", None) if isinstance(exc, OSError) else None
    if filename is not None:
        f = Path(os.fsdecode(filename))
        for o, v in pairs:  # the file itself, a file in the folder given, or the folder of the file given
            if f == Path(v) or Path(v) in f.parents or f in Path(v).parents:
                return o, v
    found = [(o, v) for o, v in pairs if _occurs(v, text)]
    return max(found, key=lambda p: len(p[1])) if found else None


def error_message(prog: str, argv: Sequence[str], exc: BaseException, code: int | None = None) -> str:
    """The one line ``<prog>: error: [argument <option>: ]<what went wrong>`` for ``exc``."""
    code = exit_code_of(exc) if code is None else code
    text = describe(exc)
    # the argument at fault, named unless the message names an option itself; found in the
    # message, not in a note added on the way out; none for a failed computation
    blamed = _blame(argv, exc, text) if code == 2 else None
    named = any(o is not None and _occurs(o, text) for o, _ in _pairs(argv))
    if blamed is not None and blamed[0] is not None and not named:
        opt, value = blamed
        shown = "" if _occurs(value, text) else f" {shorten(value, VALUE_CHARS)!r}"
        text = f"argument {opt}{shown}: {text}"
    if code != 2:
        text = f"{type(exc).__name__}: {text}"
    notes = " ".join(" ".join(str(n).split()) for n in getattr(exc, "__notes__", ()))
    hint = "" if code == 2 else f" (a failed computation; --debug or {DEBUG_ENV}=1 shows the traceback)"
    return f"{prog}: error: {shorten(f'{text} ({notes})' if notes else text, BODY_CHARS - len(hint))}{hint}"


def _strip_debug(argv: Sequence[str]) -> tuple[list[str], bool]:
    """``argv`` without its ``--debug`` flags (those before a ``--``), and whether there was one."""
    end = argv.index("--") if "--" in argv else len(argv)
    head = [a for a in argv[:end] if a != "--debug"]
    return head + list(argv[end:]), len(head) < end


def run(prog: str, func: Callable[[list[str]], int], argv: Sequence[str] | None = None) -> int:
    """``func(argv)`` with every exception turned into a message on stderr and an exit status."""
    argv, flag = _strip_debug(list(sys.argv[1:] if argv is None else argv))
    try:
        envvars.flag(DEBUG_ENV)  # a typo (AFHSM_DEBUG=ture) must not silently mean "no"
    except envvars.EnvVarError as exc:
        print(error_message(prog, argv, exc, 2), file=sys.stderr)
        return 2
    token = _debug.set(_debug.get() or flag)
    try:
        return func(argv)
    except KeyboardInterrupt:
        if debug_enabled():
            raise
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if debug_enabled():
            raise
        code = exit_code_of(exc)
        print(error_message(prog, argv, exc, code), file=sys.stderr)
        return code
    finally:
        _debug.reset(token)


def _command() -> str | None:
    """The project's command line this process runs (``afhsm run``, ``afhsm fronts run``, ``paper-check``),
    or None."""
    argv = list(getattr(sys, "orig_argv", sys.argv))
    args = sys.argv[1:]
    if "-m" in argv[:-1]:  # python -m afhsm ...: argv[0] is still "-m" while the package imports
        prog = {"afhsm": "afhsm", "paper_check": "paper-check"}.get(argv[argv.index("-m") + 1])
        args = argv[argv.index("-m") + 2 :]
    else:
        prog = Path(sys.argv[0]).name if Path(sys.argv[0]).name in ("afhsm", "paper-check") else None
    if prog == "afhsm":  # afhsm <study> <verb>, or the top-level verb afhsm run
        words = [a for a in args if a != "--debug"]
        if words and not words[0].startswith("-"):
            two = len(words) > 1 and words[0] != "run" and not words[1].startswith("-")
            prog = f"afhsm {' '.join(words[:2])}" if two else f"afhsm {words[0]}"
    return prog


def refuse_at_import(exc: Exception) -> None:
    """Raise ``exc``, met while the package imports; a command line of the project prints it instead.

    :func:`run` turns an error into one line and exit status 2, but an error raised while
    the package is imported (the numba target is fixed then) happens before it runs.
    Under ``afhsm ...`` or ``paper-check ...`` (no ``--debug``, no ``AFHSM_DEBUG``) this
    prints the line :func:`run` would and exits with status 2; in any other program
    (Python, a test, a notebook, Snakemake) ``exc`` is raised.
    """
    prog = _command()
    if prog is None or "--debug" in sys.argv[1:] or debug_enabled():
        raise exc
    print(error_message(prog, sys.argv[1:], exc, 2), file=sys.stderr)
    raise SystemExit(2)


#: how an output flag is spelled: ``--out`` (a command's one output, file or folder) or
#: ``--out-<what>`` (each of several); the scheme of :mod:`afhsm.cli`
OUTPUT_FLAG = re.compile(r"--out(-[a-z0-9]+)*")


def output(parser, *flags: str, **kwargs):
    """``parser.add_argument(*flags, **kwargs)`` for an output (a file or folder the command writes),
    marked ``is_output`` so that the scheme's test finds it; ``flags`` spelled as :data:`OUTPUT_FLAG`."""
    bad = [f for f in flags if not OUTPUT_FLAG.fullmatch(f)]
    if bad or not flags:
        raise ValueError(f"output flag {bad or flags!r}: spell it --out or --out-<what> (afhsm.cli)")
    action = parser.add_argument(*flags, **kwargs)
    action.is_output = True
    return action


def command(prog: str, verbs: bool = False) -> Callable[[Callable[[list[str]], int]], Callable[..., int]]:
    """Decorator: ``main(argv=None) -> int`` of the command ``prog`` goes through :func:`run`.

    ``verbs``: ``main`` serves several verbs of a study, its first argument (``afhsm multiverse``
    gets ``design ...``); an error names the command with its verb (``afhsm multiverse design``).
    """

    def wrap(func: Callable[[list[str]], int]) -> Callable[..., int]:
        @functools.wraps(func)
        def main(argv: Sequence[str] | None = None) -> int:
            argv = list(sys.argv[1:] if argv is None else argv)
            words = [a for a in argv if a != "--debug"]
            verb = words[0] if verbs and words and not words[0].startswith("-") else None
            return run(f"{prog} {verb}" if verb else prog, func, argv)

        return main

    return wrap
