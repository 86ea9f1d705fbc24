"""Where numba caches the compiled kernels: a folder keyed by the package's source.

numba's on-disk cache (``@njit(cache=True)``) is invalidated only when the file of
the cached function itself changes.  The closed-loop kernel (``_kernel.py``) inlines
functions of ``controllers.py``, ``model.py``, ``fuzzy.py`` and ``metrics.py``: an
edit there would leave a stale compiled kernel that silently runs the old code.  So
the cache lives in a folder named after a digest of every source file of the
package; any edit gives a fresh folder and a fresh compile (about 20 s, once).

A user's own ``NUMBA_CACHE_DIR`` is respected.  This module must be imported
before any module that defines a cached numba function (``afhsm/__init__`` does).

The compilation target is fixed here too, not by the host or the user's shell:
numba compiles for the host CPU by default (``znver3``, ``rocketlake``, ...), so
two reviewers' machines would run two different machine codes.  The project
compiles for :data:`TARGET_CPU` with no extra features (``NUMBA_CPU_NAME`` and
``NUMBA_CPU_FEATURES`` are overwritten).  Without fast-math LLVM keeps every
operation's IEEE rounding, so the target changes speed, not bits; fixing it
removes the host from the question.  :data:`TARGET_ENV` names another target, only
to show that invariance (``tests/test_cpu_invariance.py``, ``.ci/run``).
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__all__ = ["TARGET_CPU", "TARGET_ENV", "source_digest", "cache_dir", "target", "configure"]

#: LLVM's baseline CPU of the host architecture (SSE2 on x86-64): every x86-64 runs it
TARGET_CPU = "generic"
#: environment variable naming another numba target (e.g. ``haswell``) to test invariance
TARGET_ENV = "AFHSM_NUMBA_CPU_NAME"

PACKAGE = Path(__file__).resolve().parent


def source_digest(package: Path = PACKAGE) -> str:
    """SHA-256 (16 hex digits) of every ``*.py`` file of ``package``, names included."""
    h = hashlib.sha256()
    for p in sorted(package.rglob("*.py")):
        h.update(p.relative_to(package).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def cache_dir(package: Path = PACKAGE) -> Path:
    """``<package>/__pycache__/numba-<digest>``, or under ``~/.cache/afhsm`` if read-only."""
    name = f"numba-{source_digest(package)}"
    local = package / "__pycache__"
    if os.access(local if local.exists() else package, os.W_OK):
        return local / name
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "afhsm" / name


def target() -> str:
    """The CPU name numba compiles for: :data:`TARGET_ENV` if set, else :data:`TARGET_CPU`."""
    return os.environ.get(TARGET_ENV) or TARGET_CPU


def configure() -> str | None:
    """Fix numba's target (:func:`target`, no extra features); point numba at
    :func:`cache_dir` unless the user chose ``NUMBA_CACHE_DIR`` (returns that path, else None)."""
    cpu = target()
    os.environ["NUMBA_CPU_NAME"], os.environ["NUMBA_CPU_FEATURES"] = cpu, ""
    numba = sys.modules.get("numba")
    if numba is not None:  # imported before afhsm: set its live config too
        numba.config.CPU_NAME, numba.config.CPU_FEATURES = cpu, ""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    path = str(cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = path
    if numba is not None:
        numba.config.CACHE_DIR = path
    return path
