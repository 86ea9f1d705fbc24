"""The numba cache folder follows the source the kernels compile (no stale compiled kernel)."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from afhsm.numerics import _numba_cache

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


@pytest.mark.slow
def test_editing_an_inlined_function_changes_the_next_runs_numbers(tmp_path):
    """The attack: edit model.py (inlined into the kernel of _kernel.py), keep one cache."""
    pkg = _copy_package(tmp_path)
    env = _env(tmp_path, NUMBA_CACHE_DIR=str(tmp_path / "cache"), HOME=str(tmp_path))
    code = (
        "import afhsm, numba\n"
        f"assert afhsm.__file__.startswith({str(pkg)!r}), afhsm.__file__\n"
        "cfg = afhsm.default_config()\n"
        "cfg['trajectory']['hold_s'] = 0.0\n"
        "cfg['metrics']['transient_s'] = 1.0\n"
        "r = afhsm.simulate('triangle', 'sm', cfg, record=None)\n"
        "print(repr(r.metrics['rmse_x']), numba.config.CACHE_DIR)\n"
    )
    first = _py(code, env)
    assert _py(code, env) == first  # the cache serves the same code
    model = pkg / "physics/model.py"
    model.write_text(model.read_text().replace("return z / math.sqrt", "return 0.5 * z / math.sqrt"))
    edited = _py(code, env)
    assert edited[1] != first[1]  # a new keyed folder, under the same base
    assert Path(edited[1]).parent == Path(first[1]).parent == tmp_path / "cache"
    assert edited[0] != first[0]  # the edited friction law runs
