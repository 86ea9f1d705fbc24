"""Where numba caches the compiled kernels: a folder keyed by the source they compile.

numba's on-disk cache (``@njit(cache=CACHE)``) is invalidated only when the file of
the cached function itself changes.  The closed-loop kernel (``_kernel.py``) inlines
functions of ``controllers.py``, ``model.py``, ``fuzzy.py`` and ``metrics.py``: an
edit there would leave a stale compiled kernel that silently runs the old code.  So
the cache lives in a folder named after the code hash of the import closure of every
module that defines a cached function (:data:`CACHED_MODULES`, closure by
:class:`afhsm.codehash.CodeTree`); an edit to any of them gives a fresh folder and a
fresh compile (about 20 s, once).  Editing a study or a renderer does not.

The folder is the project's whatever the environment says: a user's
``NUMBA_CACHE_DIR`` is the *base* under which the keyed folder is made
(``$NUMBA_CACHE_DIR/numba-<digest>``), never the cache itself.  A folder that cannot
be created and written means no on-disk cache at all (:data:`CACHE` is False and
every ``@njit`` compiles in memory), never numba's fall-back to another folder
(``__pycache__`` next to the source, which goes stale the same way).

The compilation target is fixed here too, not by the host or the user's shell:
numba compiles for the host CPU by default (``znver3``, ``rocketlake``, ...), so
two reviewers' machines would run two different machine codes.  The project
compiles for :data:`TARGET_CPU` with no extra features (``NUMBA_CPU_NAME`` and
``NUMBA_CPU_FEATURES`` are overwritten).  Without fast-math LLVM keeps every
operation's IEEE rounding, so the target changes speed, not bits; fixing it
removes the host from the question.  :data:`TARGET_ENV` names another target, only
to show that invariance (``tests/test_cpu_invariance.py``, ``.ci/run``).

This module runs :func:`configure` when imported, before any module that defines a
cached numba function (``afhsm/__init__`` imports it first; those modules read
:data:`CACHE`).
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
from pathlib import Path

from .codehash import CodeTree

__all__ = [
    "CACHED_MODULES",
    "TARGET_CPU",
    "TARGET_ENV",
    "CACHE",
    "CACHE_DIR",
    "source_digest",
    "cache_dir",
    "target",
    "configure",
]

#: LLVM's baseline CPU of the host architecture (SSE2 on x86-64): every x86-64 runs it
TARGET_CPU = "generic"
#: environment variable naming another numba target (e.g. ``haswell``) to test invariance
TARGET_ENV = "AFHSM_NUMBA_CPU_NAME"
#: the modules of the package that define ``@njit(cache=CACHE)`` / ``@vectorize(cache=CACHE)``
#: functions (a test keeps this list complete); their import closure keys the cache
CACHED_MODULES = ("_kernel", "_design", "_borrow", "_libm", "model", "fuzzy", "metrics", "controllers")

PACKAGE = Path(__file__).resolve().parent
_KEYED = re.compile(r"numba-[0-9a-f]{16}")


def source_digest(package: Path = PACKAGE, modules=CACHED_MODULES) -> str:
    """Code hash (16 hex digits) of the import closure of ``modules`` in ``package``."""
    return CodeTree({"afhsm": package}).hash(*modules)


def _base(package: Path) -> Path:
    """The folder the keyed cache folder goes in."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        p = Path(user)
        # a child process inherits the keyed folder its parent set: take its base back
        return p.parent if _KEYED.fullmatch(p.name) else p
    local = package / "__pycache__"
    if os.access(local if local.exists() else package, os.W_OK):
        return local
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "afhsm"


def cache_dir(package: Path = PACKAGE) -> Path:
    """``<base>/numba-<digest>``: base ``NUMBA_CACHE_DIR`` if set, else the package's
    ``__pycache__``, else ``~/.cache/afhsm`` when the package is read-only."""
    return _base(package) / f"numba-{source_digest(package)}"


def _writable(path: Path) -> bool:
    """Create ``path`` and write a file in it; False if either fails."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".probe-"):
            pass
    except OSError:
        return False
    return True


def target() -> str:
    """The CPU name numba compiles for: :data:`TARGET_ENV` if set, else :data:`TARGET_CPU`."""
    return os.environ.get(TARGET_ENV) or TARGET_CPU


def configure(package: Path = PACKAGE) -> str | None:
    """Fix numba's target (:func:`target`, no extra features) and its cache folder
    (:func:`cache_dir`).  Returns the folder, or None when it cannot be written (then
    no function may be cached: :data:`CACHE` is False)."""
    cpu = target()
    os.environ["NUMBA_CPU_NAME"], os.environ["NUMBA_CPU_FEATURES"] = cpu, ""
    numba = sys.modules.get("numba")
    if numba is not None:  # imported before afhsm: set its live config too
        numba.config.CPU_NAME, numba.config.CPU_FEATURES = cpu, ""
    path = cache_dir(package)
    if not _writable(path):
        return None
    os.environ["NUMBA_CACHE_DIR"] = str(path)
    if numba is not None:
        numba.config.CACHE_DIR = str(path)
    return str(path)


#: the keyed cache folder in use, or None (no writable folder: nothing is cached)
CACHE_DIR = configure()
#: the ``cache=`` argument of every compiled function of the package
CACHE = CACHE_DIR is not None
