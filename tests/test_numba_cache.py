"""The numba cache folder follows the source the kernels compile (no stale compiled kernel)."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from afhsm.numerics import _numba_cache
from tests.conftest import copy_session_cache

SRC = Path(_numba_cache.__file__).resolve().parents[1]  # src/afhsm
ROOT = SRC.parents[1]


def _copy_package(tmp_path) -> Path:
    """A copy of the package and its config, importable from ``<tmp>/src``."""
    shutil.copytree(SRC, tmp_path / "src" / "afhsm", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "config", tmp_path / "config")
    return tmp_path / "src" / "afhsm"


def _env(tmp_path, **extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(tmp_path / "src")
    env.update(extra)
    return env


def _py(code: str, env: dict) -> list[str]:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=env.get("HOME"))
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout.split()


def test_every_module_with_a_cached_function_keys_the_cache():
    cached = sorted(
        p.relative_to(SRC).with_suffix("").as_posix().replace("/", ".")
        for p in SRC.rglob("*.py")
        if re.search(r"cache\s*=\s*(True|CACHE)", p.read_text()) and p.stem != "_numba_cache"
    )
    assert cached == sorted(_numba_cache.CACHED_MODULES)
    # nothing may cache unconditionally: a folder that cannot be written means no cache at all
    assert not [p for p in SRC.rglob("*.py") if "cache=True" in p.read_text() and p.name != "_numba_cache.py"]


def test_digest_follows_an_inlined_module_and_ignores_a_renderer(tmp_path):
    pkg = _copy_package(tmp_path)
    d0 = _numba_cache.source_digest(pkg)
    assert d0 == _numba_cache.source_digest(SRC)
    (pkg / "study" / "paper" / "figures.py").write_text(
        (pkg / "study" / "paper" / "figures.py").read_text() + "\n# edit\n"
    )
    assert _numba_cache.source_digest(pkg) == d0  # a figure edit recompiles nothing
    model = pkg / "physics/model.py"
    model.write_text(model.read_text().replace("return z / math.sqrt", "return 0.5 * z / math.sqrt"))
    d1 = _numba_cache.source_digest(pkg)
    assert d1 != d0
    assert _numba_cache.cache_dir(pkg).name == f"numba-{d1}"


def test_the_users_cache_dir_is_a_base_and_a_child_keeps_the_keyed_folder(tmp_path):
    code = "import afhsm, numba, os; print(os.environ['NUMBA_CACHE_DIR']); print(numba.config.CACHE_DIR)"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    keyed = f"numba-{_numba_cache.source_digest()}"
    out = _py(code, env)
    assert out[0] == out[1] and Path(out[0]).name == keyed
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    out = _py(code, env)
    assert out == [str(tmp_path / "mine" / keyed)] * 2
    env["NUMBA_CACHE_DIR"] = out[0]  # what a child process of an afhsm job inherits
    assert _py(code, env) == out


def test_a_cache_dir_that_cannot_be_written_means_no_cache(tmp_path):
    (tmp_path / "a-file").write_text("")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "a-file" / "cache")  # below a file: cannot be created, even by root
    code = (
        "import afhsm; from afhsm.numerics import _numba_cache as c; from afhsm.physics import model;"
        "print(c.CACHE, c.CACHE_DIR, type(model.derived_constants._cache).__name__)"
    )
    assert _py(code, env) == ["False", "None", "NullCache"]


#: a short closed-loop run in a fresh process: its number, the cache folder, what the kernel's
#: dispatcher loaded from the cache (hits) and compiled (misses), its subfolder, and the misses of
#: every cached function of the package
RUN = (
    "import afhsm, numba\n"
    "from afhsm.engine import _kernel\n"
    "from afhsm.engine.warmup import cached_dispatchers\n"
    "cfg = afhsm.default_config()\n"
    "cfg['trajectory']['hold_s'] = 0.0\n"
    "cfg['metrics']['transient_s'] = 1.0\n"
    "r = afhsm.simulate('triangle', 'sm', cfg, record=None)\n"
    "s = _kernel.run_one.stats\n"
    "every = sum(sum(d._cache_misses.values()) for d in cached_dispatchers().values())\n"
    "print(afhsm.__file__, repr(r.metrics['rmse_x']), numba.config.CACHE_DIR,"
    " sum(s.cache_hits.values()), sum(s.cache_misses.values()), s.cache_path, every)\n"
)


def _files(base: Path) -> dict:
    return {f: f.stat().st_mtime_ns for f in base.rglob("*") if f.is_file()}


def _filled_cache(tmp_path) -> Path:
    """A cache base whose keyed folder holds this tree's compiled kernel: this session's keyed folder
    copied when it has one, else filled by a run of this tree (a compile)."""
    base = tmp_path / "cache"
    copy_session_cache(base)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    _py(RUN, dict(env, NUMBA_CACHE_DIR=str(base), PYTHONPATH=str(SRC.parent)))
    return base


def test_a_copied_package_loads_what_the_original_compiled(tmp_path):
    """The same source in another folder (a copied or moved checkout) is the same keyed folder, and its
    files are found there (``PackageLocator``: subfolders by place in the package, not by absolute
    path): the copy's run compiles nothing and gives the original's bits."""
    base = _filled_cache(tmp_path / "a")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    here = _py(RUN, dict(env, NUMBA_CACHE_DIR=str(base), PYTHONPATH=str(SRC.parent)))
    assert here[0].startswith(str(SRC)) and here[3:5] == ["1", "0"], here  # the original: loaded
    pkg = _copy_package(tmp_path / "b")
    before = _files(base)
    # a user's locator list (numba's path-hashed one alone) is dropped, as the target is overwritten
    copy = _py(
        RUN, _env(tmp_path / "b", NUMBA_CACHE_DIR=str(base), NUMBA_CACHE_LOCATOR_CLASSES="UserProvidedCacheLocator")
    )
    assert copy[0].startswith(str(pkg)), copy
    assert copy[1:3] == here[1:3]  # the same bits, the same keyed folder
    assert copy[3:5] == ["1", "0"] and copy[6] == "0", copy  # loaded, not compiled: this kernel and every other
    assert copy[5] == here[5] == str(Path(here[2]) / "afhsm.engine")  # named by place in the package
    assert _files(base) == before  # nothing written for the copy
    # a file outside the package keeps numba's own locator (by absolute path), in the keyed folder
    code = (
        "import afhsm, numba, sys\n"
        f"sys.path.insert(0, {str(tmp_path)!r})\n"
        "from outside import f\n"
        "f(1.0)\n"
        "print(f.stats.cache_path)\n"
    )
    (tmp_path / "outside.py").write_text("import numba\n\n@numba.njit(cache=True)\ndef f(x):\n    return x + 1.0\n")
    (where,) = _py(code, dict(env, NUMBA_CACHE_DIR=str(base), PYTHONPATH=str(SRC.parent)))
    assert Path(where).parent == Path(here[2]) and Path(where).name.startswith(f"{tmp_path.name}_"), where


def test_numbas_own_locators_still_serve_what_is_not_the_package():
    """PackageLocator goes first in numba's list, which keeps the rest (a notebook's cell, a zip)."""
    from numba.core import caching

    order = caching.CacheImpl._locator_classes
    assert order[0] is _numba_cache.PackageLocator
    assert {caching.UserProvidedCacheLocator, caching.IPythonCacheLocator, caching.ZipCacheLocator} <= set(order)
    assert order.count(_numba_cache.PackageLocator) == 1
    assert "NUMBA_CACHE_LOCATOR_CLASSES" not in os.environ


@pytest.mark.slow
def test_editing_an_inlined_function_changes_the_next_runs_numbers(tmp_path):
    """The attack: edit model.py (inlined into the kernel of _kernel.py), keep one cache.  The cache
    starts filled with the unedited kernel (:func:`_filled_cache`), as a user's would be."""
    base = _filled_cache(tmp_path)
    pkg = _copy_package(tmp_path)
    env = _env(tmp_path, NUMBA_CACHE_DIR=str(base), HOME=str(tmp_path))
    first = _py(RUN, env)
    assert first[0].startswith(str(pkg)), first
    assert first[3:5] == ["1", "0"], first  # the unedited kernel, from the cache
    assert _py(RUN, env)[1:] == first[1:]  # the cache serves the same code
    model = pkg / "physics/model.py"
    model.write_text(model.read_text().replace("return z / math.sqrt", "return 0.5 * z / math.sqrt"))
    edited = _py(RUN, env)
    assert edited[2] != first[2]  # a new keyed folder, under the same base
    assert Path(edited[2]).parent == Path(first[2]).parent == base
    assert edited[3:5] == ["0", "1"], edited  # compiled afresh, not loaded
    assert edited[1] != first[1]  # the edited friction law runs
