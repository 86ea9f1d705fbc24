"""The numba cache folder follows the package's source (no stale compiled kernel)."""

import os
import subprocess
import sys
from pathlib import Path

from afhsm import _numba_cache


def test_digest_changes_with_any_source_file(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "_kernel.py").write_text("x = 1\n")
    (pkg / "controllers.py").write_text("y = 1\n")
    d0 = _numba_cache.source_digest(pkg)
    (pkg / "controllers.py").write_text("y = 2\n")  # a function the kernel inlines
    d1 = _numba_cache.source_digest(pkg)
    assert d0 != d1 and _numba_cache.source_digest(pkg) == d1
    assert _numba_cache.cache_dir(pkg).name == f"numba-{d1}"


def test_numba_uses_the_keyed_folder_and_respects_the_user(tmp_path):
    code = "import afhsm, numba, os; print(os.environ['NUMBA_CACHE_DIR']); print(numba.config.CACHE_DIR)"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    ).stdout.split()
    assert out[0] == out[1] and Path(out[0]).name == f"numba-{_numba_cache.source_digest()}"
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    ).stdout.split()
    assert out == [str(tmp_path / "mine")] * 2
