"""The error of every input of the paper check (summary, claims, config, tables): its message names
the file, and the claim, column or row at fault; the command lines exit 2 on it."""

from __future__ import annotations

__all__ = ["InputError"]


class InputError(Exception):
    """An input (summary, claims or config) is missing or malformed."""

    #: the command lines' wrapper (afhsm.plumbing._cli) exits 2, bad input, on it
    cli_exit_code = 2
