"""The kernel's borrowed (reference-count-free) array views change no number.

``_kernel.borrow`` gives a view of an array without its memory-info pointer, so
that numba's atomic reference counting of the arrays the inlined helpers re-bind
every step becomes a null test.  A view must write to its owner's memory, and the
default runs must still reproduce the committed reference results.
"""

from __future__ import annotations

import csv
import platform
from pathlib import Path

import numpy as np
import pytest
from numba import njit

import afhsm
from afhsm.numerics.borrow import borrow, keep_alive

ROOT = Path(__file__).resolve().parents[1]


@njit
def _write_through_view(owner, value):
    view = borrow(owner)
    for i in range(view.shape[0]):
        view[i] = value + i
    row = borrow(owner.reshape((2, 2)))[1]  # a slice of a borrowed view borrows too
    row[0] = -1.0
    keep_alive(owner)
    return view.shape[0]


def test_a_borrowed_view_is_the_owners_memory():
    a = np.zeros(4)
    assert _write_through_view(a, 10.0) == 4
    assert a.tolist() == [10.0, 11.0, -1.0, 13.0]


def test_borrow_rejects_what_is_not_an_array():
    from numba.core.errors import TypingError

    @njit
    def bad(x):
        return borrow(x)

    with pytest.raises(TypingError):
        bad(1.0)


@pytest.mark.cpu_invariance
@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="reference/ was computed on x86-64")
def test_default_runs_reproduce_the_reference_summary():
    """The four paper runs equal reference/tables/summary.csv bit for bit (every x86-64 CPU gives the same bits)."""
    with (ROOT / "reference" / "tables" / "summary.csv").open(newline="") as fh:
        ref = {(r["scenario"], r["controller"]): r for r in csv.DictReader(fh)}
    for (sc, ctl), row in ref.items():
        m = afhsm.simulate(sc, ctl, record=None).metrics
        for key in ("rmse_x", "rmse_y", "rmse_theta", "maxss_pos", "tau_rms_x", "energy", "tv_x", "tv_theta"):
            assert m[key] == float(row[key]), (sc, ctl, key)
