"""Where numba caches the compiled kernels: a folder keyed by the package's source.

numba's on-disk cache (``@njit(cache=True)``) is invalidated only when the file of
the cached function itself changes.  The closed-loop kernel (``_kernel.py``) inlines
functions of ``controllers.py``, ``model.py``, ``fuzzy.py`` and ``metrics.py``: an
edit there would leave a stale compiled kernel that silently runs the old code.  So
the cache lives in a folder named after a digest of every source file of the
package; any edit gives a fresh folder and a fresh compile (about 20 s, once).

A user's own ``NUMBA_CACHE_DIR`` is respected.  This module must be imported
before any module that defines a cached numba function (``afhsm/__init__`` does).
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__all__ = ["source_digest", "cache_dir", "configure"]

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


def configure() -> str | None:
    """Point numba at :func:`cache_dir` unless the user chose ``NUMBA_CACHE_DIR``."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    path = str(cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = path
    numba = sys.modules.get("numba")
    if numba is not None:  # imported before afhsm: set its live config too
        numba.config.CACHE_DIR = path
    return path
