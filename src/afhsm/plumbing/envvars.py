"""Every environment variable the project reads, parsed and checked in one place.

=========================  ==============================================================
``AFHSM_CONFIG``           the default configuration file (:func:`afhsm.config.config_path`)
``AFHSM_DEBUG``            show tracebacks instead of one-line errors (:mod:`afhsm.plumbing._cli`)
``AFHSM_MAX_PLANT_STEPS``  the pipeline's work limit (:func:`afhsm.study.workload.check`)
``AFHSM_NUMBA_CPU_NAME``   another numba target, to test invariance (:mod:`afhsm.numerics._numba_cache`)
=========================  ==============================================================

A value that cannot be used is refused with :class:`EnvVarError`, a ValueError (exit
status 2 on the command line) whose one-line message names the variable and the value,
never taken for "unset" or replaced by a default: a ``nan`` limit would switch the limit
off, a misspelt CPU name would make LLVM abort the process at the first compile.

The readers are called where the value is used, so that a test (or a notebook) that
sets a variable afterwards sees it.  An error raised while the package is imported
(the numba target is fixed then) cannot reach the command line's error wrapper:
:func:`afhsm.plumbing._cli.refuse_at_import` prints it as the wrapper would.
"""

from __future__ import annotations

import math
import os
import re
import sys
from pathlib import Path

__all__ = [
    "EnvVarError",
    "flag",
    "positive_number",
    "existing_file",
    "cpu_name",
]

#: the values of a yes/no variable, in lower case ("" is no: ``VAR=`` switches it off)
TRUE = ("1", "true", "yes")
FALSE = ("", "0", "false", "no")
#: the shape of an LLVM CPU name (``haswell``, ``x86-64-v3``, ``cortex-a72``, ``generic``)
CPU_PATTERN = re.compile(r"[a-z0-9][a-z0-9_.-]{0,63}")


class EnvVarError(ValueError):
    """An environment variable whose value cannot be used (exit status 2 on the command line).

    Parameters
    ----------
    name : str
        The variable.
    value : str
        Its value (quoted in the message).
    why : str
        What is wrong with it, and what to do.
    """

    cli_exit_code = 2

    def __init__(self, name: str, value: str, why: str):
        shown = value if len(value) <= 80 else value[:60] + " ... " + value[-15:]
        super().__init__(f"environment variable {name}={shown!r}: {why}")
        self.name, self.value = name, value


def flag(name: str) -> bool:
    """A yes/no variable: unset, empty, ``0``, ``false``, ``no`` are False; ``1``, ``true``, ``yes`` True.

    Parameters
    ----------
    name : str
        The variable.

    Returns
    -------
    bool

    Raises
    ------
    EnvVarError
        Any other value (``2``, ``on``, ``ture``): a typo must not silently mean "no".
    """
    value = os.environ.get(name)
    if value is None:
        return False
    word = value.strip().lower()
    if word in TRUE:
        return True
    if word in FALSE:
        return False
    raise EnvVarError(name, value, f"expected one of {', '.join(TRUE + FALSE[1:])} (or empty, or unset)")


def positive_number(name: str, default: float) -> float:
    """A positive, finite number, ``default`` when the variable is unset.

    Parameters
    ----------
    name : str
        The variable.
    default : float
        Its value when unset.

    Returns
    -------
    float

    Raises
    ------
    EnvVarError
        An empty value, text that is not a number, ``nan``, ``inf`` or a number too large
        for a double (``1e400``), zero or a negative number.
    """
    value = os.environ.get(name)
    if value is None:
        return float(default)
    unset = f"unset it for the default {default:.3g}"
    if not value.strip():
        raise EnvVarError(name, value, f"empty; expected a positive number ({unset})")
    try:
        number = float(value)
    except ValueError:
        raise EnvVarError(name, value, f"not a number; expected a positive number ({unset})") from None
    if not math.isfinite(number):  # nan would make every comparison false, inf no limit at all
        raise EnvVarError(name, value, f"not a finite number; expected a positive number ({unset})")
    if number <= 0:
        raise EnvVarError(name, value, f"not positive; expected a positive number ({unset})")
    return number


def existing_file(name: str) -> Path | None:
    """The path of an existing file, None when the variable is unset.

    Parameters
    ----------
    name : str
        The variable.

    Returns
    -------
    Path or None

    Raises
    ------
    EnvVarError
        An empty value, or a path that is not an existing file (missing, a folder).
    """
    value = os.environ.get(name)
    if value is None:
        return None
    if not value.strip():
        raise EnvVarError(name, value, "empty; expected the path of a file (unset it for the default)")
    path = Path(value)
    if not path.is_file():
        why = "is a folder" if path.is_dir() else "no such file"
        raise EnvVarError(name, value, f"{why}; expected the path of a file (unset it for the default)")
    return path


def _llvm_knows(cpu: str) -> bool:
    """Whether LLVM knows ``cpu`` for the host's architecture.

    LLVM has no list to ask for; given an unknown name it prints ``'<cpu>' is not a
    recognized processor`` on the C-level stderr (and aborts later, at the first
    compile), so that line is looked for, with file descriptor 2 redirected while the
    target machine is made.
    """
    import tempfile

    import llvmlite.binding as llvm

    llvm.initialize_native_target()
    llvm.initialize_native_asmprinter()
    target = llvm.Target.from_default_triple()
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no file descriptor 2 to listen on: the shape of the name is all that is checked
        return True
    with tempfile.TemporaryFile() as err:
        try:
            os.dup2(err.fileno(), 2)
            target.create_target_machine(cpu=cpu)
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        err.seek(0)
        said = err.read().decode("utf-8", "replace")
    return "not a recognized processor" not in said


def cpu_name(name: str, default: str) -> str:
    """An LLVM CPU name for the host's architecture, ``default`` when unset or empty.

    Parameters
    ----------
    name : str
        The variable.
    default : str
        Its value when unset or empty (empty: the way a script switches it off).

    Returns
    -------
    str

    Raises
    ------
    EnvVarError
        A value that is not of the shape of a CPU name, or one LLVM does not know for
        this architecture (numba would print a warning and LLVM abort the process).
    """
    value = os.environ.get(name)
    if value is None or not value.strip():
        return default
    if not CPU_PATTERN.fullmatch(value):
        raise EnvVarError(name, value, "not a CPU name (lower-case letters, digits, '-', '_', '.'; e.g. haswell)")
    if not _llvm_knows(value):
        raise EnvVarError(name, value, "LLVM knows no such CPU for this machine's architecture (e.g. haswell)")
    return value
