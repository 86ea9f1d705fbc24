"""Array views without reference counting, for the compiled loops (:mod:`afhsm.engine._kernel`, :mod:`afhsm.engine._design`).

numba reference-counts every array bound to a new name, with atomic increments
and decrements.  In a closed loop whose inlined helpers re-bind their array
arguments several times per step, those atomic operations stand in the innermost
loop, for arrays whose owners outlive the loop anyway.
:func:`borrow` returns the same array with a NULL memory-info pointer, so the
bookkeeping becomes a null test; :func:`keep_alive` marks where the owners must still
live.  The arithmetic is untouched.
"""

from __future__ import annotations

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from ._numba_cache import CACHE

__all__ = ["keep_alive", "borrow"]


@intrinsic
def borrow(typingctx, arr):
    """A view of ``arr`` that holds no reference to its memory (meminfo NULL).

    numba reference-counts every array bound to a new name, with atomic
    increments; in the closed loop each inlined helper call re-binds its array
    arguments, several calls per step.  Views without a memory-info pointer make
    those increments a null test.  The owner must outlive the view: the kernel
    borrows only its arguments (owned by the caller) and its own work arrays,
    which it keeps alive to the end (:func:`keep_alive`).
    """
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, sig, args):
        v = args[0]
        return builder.insert_value(v, cgutils.get_null_value(v.type.elements[0]), 0)

    return arr(arr), codegen


@njit(cache=CACHE)
def keep_alive(*owners):
    """Uses its arguments: the arrays borrowed from (:func:`borrow`) are not freed before this point."""
    return len(owners)
