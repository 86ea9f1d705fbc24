"""Where numba caches the compiled kernels: a folder keyed by the source they compile.

numba's on-disk cache (``@njit(cache=CACHE)``) is invalidated only when the file of
the cached function itself changes.  The closed-loop kernel (``_kernel.py``) inlines
functions of ``controllers.py``, ``model.py``, ``fuzzy.py`` and ``metrics.py``: an
edit there would leave a stale compiled kernel that silently runs the old code.  So
the cache lives in a folder named after the code hash of the import closure of every
module that defines a cached function (:data:`CACHED_MODULES`, closure by
:class:`afhsm.plumbing.codehash.CodeTree`); an edit to any of them gives a fresh folder and a
fresh compile (once).  Editing a study or a renderer does not.

The folder is the project's whatever the environment says: a user's
``NUMBA_CACHE_DIR`` is the *base* under which the keyed folder is made
(``$NUMBA_CACHE_DIR/numba-<digest>``), never the cache itself.  A folder that cannot
be created and written means no on-disk cache at all (:data:`CACHE` is False and
every ``@njit`` compiles in memory), never numba's fall-back to another folder
(``__pycache__`` next to the source, which goes stale the same way).

Inside the keyed folder each source file's cache files go in a subfolder named by the
file's place in the package (``afhsm.engine``, ``afhsm.numerics.detmath``: :class:`PackageLocator`),
not, as numba's own locator names it, after the SHA-1 of the directory's absolute path.
The keyed folder already says which source it holds, and numba checks each file's
content (its index is stamped with the SHA-256 of the source file), so a copied or moved
checkout with the same source loads what the first one compiled instead of compiling
everything again under its own path.

The compilation target is set here too, not by the user's shell: the project compiles
for the host CPU by its resolved LLVM name (:func:`host_cpu`, ``llvmlite``'s
``get_host_cpu_name()``: ``znver3``, ``skylake-avx512``, ...; ``NUMBA_CPU_NAME=host``
itself crashed LLVM on this machine) with no extra features and fast-math off
(``NUMBA_CPU_NAME`` and ``NUMBA_CPU_FEATURES`` are overwritten).  Every compiled
function is built from IEEE ``+ - * /`` and ``sqrt`` (:mod:`afhsm.numerics.detmath` for the
elementary functions, no libm call) and LLVM contracts nothing into an FMA without
fast-math, so the target changes speed, not bits: ``tests/test_cpu_invariance.py``
runs the paper's runs under ``generic`` (LLVM's baseline, SSE2 on x86-64) and under
the host's name in fresh interpreters and compares their bits.  Until the elementary
functions were the project's own the target was fixed to ``generic``.
:data:`TARGET_ENV` names another target (tests, ``.ci/run``); the target compiled for
is recorded in provenance (``numba_target.compiled_for``).

A corrupt or partial cache is never fatal (a truncated, emptied or garbled ``.nbi``
index or ``.nbc`` data file, from a full disk, a killed job, a copy gone wrong).
numba itself would raise ``UnpicklingError`` at the first call of the function, on
every run, since nothing replaces a folder keyed by the code.  So :func:`configure`
wraps numba's loading of the files of the keyed folder (:func:`install_recovery`):

* every file numba writes there ends in the SHA-256 of its content, checked when it
  is read, so that a garbled file that still unpickles (a flipped byte of machine
  code) is caught too, not run;
* any error while numba loads from the folder (the digest, unpickling, rebuilding
  the compiled library) sets the folder aside, renamed ``numba-<digest>.corrupt-<n>``
  (kept, to look at; never deleted), says so in one line on stderr, and counts as a
  cache miss: numba compiles again and fills a fresh folder.

The check is done where numba reads, rather than by reading every file when the
package is imported: it sees exactly the bytes that are loaded, when they are loaded
(a file replaced by another job after the import included), and costs one SHA-256 of
bytes read anyway instead of a second read and unpickling of the whole folder at
every import; an unpickling check alone would pass a garbled payload.

The target is refused when numba is told not to compile (``NUMBA_DISABLE_JIT=1``):
the kernel uses a numba intrinsic (:mod:`afhsm.numerics.borrow`) that has no pure-Python
form, and a run in pure Python would take hours.

This module runs :func:`configure` when imported, before any module that defines a
cached numba function (``afhsm/__init__`` imports it first; those modules read
:data:`CACHE`).
"""

from __future__ import annotations

import errno
import hashlib
import io
import os
import pickle
import re
import sys
import tempfile
from pathlib import Path

from ..plumbing import envvars
from ..plumbing.codehash import CodeTree

__all__ = [
    "CACHED_MODULES",
    "TARGET_CPU",
    "TARGET_ENV",
    "CACHE",
    "CACHE_DIR",
    "source_digest",
    "cache_dir",
    "host_cpu",
    "target",
    "PackageLocator",
    "CorruptCacheFile",
    "set_aside",
    "install_recovery",
    "configure",
]

#: LLVM's baseline CPU of the host architecture (SSE2 on x86-64): every x86-64 runs it; the
#: target when the host's name cannot be resolved (see :func:`host_cpu`)
TARGET_CPU = "generic"
#: environment variable naming another numba target (e.g. ``haswell``) to test invariance
TARGET_ENV = "AFHSM_NUMBA_CPU_NAME"
#: the modules of the package that define ``@njit(cache=CACHE)`` / ``@vectorize(cache=CACHE)``
#: functions (a test keeps this list complete); their import closure keys the cache
CACHED_MODULES = (
    "engine._kernel",
    "engine._design",
    "engine._design_lanes",
    "engine._lane_loop",
    "engine._lane_ops",
    "engine._lanes",
    "engine._scalar_model",
    "engine._spline",
    "numerics.borrow",
    "numerics.detmath._core",  # the package's compile switch; its closure (the package's __init__) is every module
    "physics.model",
    "physics.fuzzy",
    "physics.metrics",
    "physics.controllers",
)

PACKAGE = Path(__file__).resolve().parents[1]  # src/afhsm: this module lives in afhsm/numerics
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


def host_cpu() -> str:
    """The host CPU's LLVM name (``llvmlite.binding.get_host_cpu_name()``), :data:`TARGET_CPU` if unresolved.

    numba's own ``NUMBA_CPU_NAME=host`` made LLVM crash here, so the name is resolved before numba
    sees it.  An empty or ``generic`` answer (an unknown CPU) gives :data:`TARGET_CPU`.

    Returns
    -------
    str
    """
    import llvmlite.binding as ll

    name = ll.get_host_cpu_name() or ""
    return name if envvars.CPU_PATTERN.fullmatch(name) else TARGET_CPU


def target() -> str:
    """The CPU name numba compiles for: :data:`TARGET_ENV` if set, else the host's (:func:`host_cpu`).

    A value LLVM does not know raises :class:`afhsm.plumbing.envvars.EnvVarError` (LLVM would
    print a warning and abort the process at the first compile).

    Returns
    -------
    str
    """
    return envvars.cpu_name(TARGET_ENV, host_cpu())


#: a file numba writes in the keyed folder ends in this many bytes: the SHA-256 of the rest
_SEAL = hashlib.sha256().digest_size


class CorruptCacheFile(Exception):
    """A file of the keyed folder whose content is not the one numba wrote."""


def _unseal(raw: bytes, path: str) -> bytes:
    """``raw`` without its SHA-256 trailer; CorruptCacheFile when the trailer does not match."""
    body, seal = raw[:-_SEAL], raw[-_SEAL:]
    if len(raw) <= _SEAL or hashlib.sha256(body).digest() != seal:
        raise CorruptCacheFile(f"{os.path.basename(path)}: content does not match its SHA-256 ({len(raw)} bytes)")
    return body


def set_aside(folder: Path) -> Path | None:
    """Rename ``folder`` to ``<name>.corrupt-<n>`` (the first free n); the new path, or None
    when it is gone already (another process set it aside first) or cannot be renamed."""
    for n in range(1, 1000):
        dest = folder.with_name(f"{folder.name}.corrupt-{n}")
        if dest.exists():
            continue
        try:
            os.rename(folder, dest)
        except FileNotFoundError:
            return None
        except OSError as exc:
            if exc.errno in (errno.ENOTEMPTY, errno.EEXIST):  # taken meanwhile by another process
                continue
            return None
        return dest
    return None


#: the keyed folder whose loads are checked and recovered (set by :func:`install_recovery`)
_RECOVERED: list[Path] = []
#: the inode of that folder as this process found it, None once this process set it aside:
#: a folder of another inode is one that another job set aside and filled again, not ours to rename
_INODE: list[int | None] = [None]


def _inode(folder: Path) -> int | None:
    try:
        return folder.stat().st_ino
    except OSError:
        return None


def _ours(cache_path) -> bool:
    return bool(_RECOVERED) and Path(cache_path).parent == _RECOVERED[0]


def _recover(folder: Path, exc: BaseException) -> None:
    """Set ``folder`` aside after ``exc`` and say so in one line."""
    found = _inode(folder)
    # two jobs may meet the same corrupt folder: the second must not set aside the first's fresh one
    mine = found is not None and _INODE[0] in (None, found)
    dest = set_aside(folder) if mine else None
    if dest is not None:
        _INODE[0] = None
    what = " ".join(f"{type(exc).__name__}: {exc}".split())
    if dest is not None:
        done = f"set aside as {dest}; compiling again"
    elif not mine:
        done = "set aside by another process; compiling again"
    else:
        done = "it could not be renamed; compiling again, and overwriting what is compiled"
    print(f"afhsm: numba cache {folder} is corrupt ({what}); {done}", file=sys.stderr, flush=True)


def install_recovery(folder: Path) -> bool:
    """Check and recover numba's loads from ``folder`` (see the module docstring).

    Replaces, for the caches in ``folder`` only, numba's index-and-data file with one
    whose files carry a SHA-256 trailer, and wraps ``Cache.load_overload`` so that an
    error while loading sets the folder aside and counts as a miss.  Returns False
    when numba's caching does not have the parts wrapped (another numba): then
    nothing may be cached, rather than cached unchecked.
    """
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - numba is a dependency
        return False
    base = getattr(caching, "IndexDataCacheFile", None)
    cache = getattr(caching, "Cache", None)
    if not all(hasattr(base, n) for n in ("_dump", "_load_index", "_load_data", "_data_path")) or not hasattr(
        cache, "load_overload"
    ):
        return False
    _RECOVERED[:] = [Path(folder)]
    _INODE[0] = _inode(Path(folder))
    if getattr(cache, "_afhsm_recovery", False):
        return True

    class SealedFile(base):
        """numba's index and data files, each ending in the SHA-256 of its content."""

        def _dump(self, obj):
            body = super()._dump(obj)
            return body + hashlib.sha256(body).digest()

        def _load_index(self):
            try:
                with open(self._index_path, "rb") as fh:
                    raw = fh.read()
            except FileNotFoundError:
                return {}
            buf = io.BytesIO(raw)
            if pickle.load(buf) != self._version:
                return {}  # written by another numba: a miss, as numba has it
            stamp, overloads = pickle.loads(_unseal(buf.read(), self._index_path))
            return overloads if stamp == self._source_stamp else {}

        def _load_data(self, name):
            path = self._data_path(name)
            with open(path, "rb") as fh:
                raw = fh.read()
            return pickle.loads(_unseal(raw, path))

    init, load = cache.__init__, cache.load_overload

    def __init__(self, py_func):
        init(self, py_func)
        if _ours(self._cache_path) and type(self._cache_file) is base:
            self._cache_file.__class__ = SealedFile

    def load_overload(self, sig, target_context):
        if not _ours(self._cache_path):
            return load(self, sig, target_context)
        try:
            return load(self, sig, target_context)
        except Exception as exc:  # any failure to load is a miss: compiling again is always right
            _recover(Path(self._cache_path).parent, exc)
            return None

    cache.__init__, cache.load_overload, cache._afhsm_recovery = __init__, load_overload, True
    return True


def _refuse_disabled_jit() -> None:
    """EnvVarError when numba is told not to compile (``NUMBA_DISABLE_JIT``)."""
    import numba

    if numba.config.DISABLE_JIT:
        raise envvars.EnvVarError(
            "NUMBA_DISABLE_JIT",
            os.environ.get("NUMBA_DISABLE_JIT", str(numba.config.DISABLE_JIT)),
            "afhsm needs numba's compiler (its kernel uses a numba intrinsic with no pure-Python form, "
            "and a run in pure Python would take hours); unset NUMBA_DISABLE_JIT",
        )


def configure(package: Path = PACKAGE) -> str | None:
    """Fix numba's target (:func:`target`, no extra features) and its cache folder
    (:func:`cache_dir`), checked and recovered when corrupt (:func:`install_recovery`).
    Returns the folder, or None when it cannot be written (then no function may be
    cached: :data:`CACHE` is False).  A bad :data:`TARGET_ENV` or ``NUMBA_DISABLE_JIT``
    raises :class:`afhsm.plumbing.envvars.EnvVarError`."""
    cpu = target()
    os.environ["NUMBA_CPU_NAME"], os.environ["NUMBA_CPU_FEATURES"] = cpu, ""
    numba = sys.modules.get("numba")
    if numba is not None:  # imported before afhsm: set its live config too
        numba.config.CPU_NAME, numba.config.CPU_FEATURES = cpu, ""
    path = cache_dir(package)
    writable = _writable(path)
    if writable:
        os.environ["NUMBA_CACHE_DIR"] = str(path)
        # numba's own locator list, with PackageLocator put first (at the end of this module): a user's
        # list would replace it, so it is dropped, as the target is overwritten
        os.environ.pop("NUMBA_CACHE_LOCATOR_CLASSES", None)
        if numba is not None:
            numba.config.CACHE_DIR = str(path)
            numba.config.CACHE_LOCATOR_CLASSES = ""
    _refuse_disabled_jit()  # imports numba, after its environment is set
    if not writable or not install_recovery(path):
        return None
    return str(path)


def _configure_at_import() -> str | None:
    """:func:`configure`, with an environment error shown as a command line's one line."""
    try:
        return configure()
    except envvars.EnvVarError as exc:
        from ..plumbing._cli import refuse_at_import

        refuse_at_import(exc)
        raise  # pragma: no cover - refuse_at_import raises


#: the keyed cache folder in use, or None (no writable folder: nothing is cached)
CACHE_DIR = _configure_at_import()
#: the ``cache=`` argument of every compiled function of the package
CACHE = CACHE_DIR is not None


from numba.core import caching as _caching  # noqa: E402  (numba is imported by configure, after its environment)


class PackageLocator(_caching.UserProvidedCacheLocator):
    """Where numba caches a function of the package: ``<keyed folder>/afhsm.<subpackage>``.

    numba's ``UserProvidedCacheLocator`` (the folder :data:`CACHE_DIR`), with the subfolder of a
    source file named by its directory inside the package (``afhsm.engine``) instead of the SHA-1 of
    the directory's absolute path, so that a copy of the checkout finds what the original compiled.
    A function outside the package (the tests' reference kernels, a notebook's cell) is left to
    numba's own locators, which follow it in numba's list (this process's; a child process that
    imports afhsm puts it there again, one that does not is numba's alone).  A loaded kernel keeps the
    source paths of the tree that compiled it: an error raised inside compiled code names the
    original's file.
    """

    @classmethod
    def get_suitable_cache_subpath(cls, py_file):
        return ".".join(("afhsm", *Path(py_file).resolve().parent.relative_to(PACKAGE).parts))

    @classmethod
    def from_function(cls, py_func, py_file):
        if not Path(py_file).resolve().is_relative_to(PACKAGE):
            return None
        return super().from_function(py_func, py_file)


if CACHE and PackageLocator not in _caching.CacheImpl._locator_classes:
    _caching.CacheImpl._locator_classes.insert(0, PackageLocator)
