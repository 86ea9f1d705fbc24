"""A read-only checkout gets one line from the Snakefile, not Snakemake's traceback.

Before, ``snakemake -n`` in a read-only checkout ended in Snakemake's own traceback
(``PermissionError .../.snakemake/iocache``).  The Snakefile now tries to make a file
in the working directory first, and stops with one line saying it must be writable.
A non-root user gets a copy of mode a-w; root writes whatever the mode says, so for
root the copy is mounted read-only in a private mount namespace (``unshare -m``),
and the test is skipped where that is not allowed.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def _checkout(tmp_path) -> Path:
    """A copy of what the pipeline reads: the Snakefile, its rules, the config, the code."""
    copy = tmp_path / "checkout"
    ignore = shutil.ignore_patterns("__pycache__", ".snakemake", "results")
    copy.mkdir()
    shutil.copy2(ROOT / "Snakefile", copy / "Snakefile")
    for part in ("workflow", "config", "src", "paper_check"):
        shutil.copytree(ROOT / part, copy / part, ignore=ignore)
    return copy


def _read_only_run(copy: Path, *args) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if os.geteuid() != 0:
        subprocess.run(["chmod", "-R", "a-w", str(copy)], check=True)
        try:
            return subprocess.run([SNAKEMAKE, *args], cwd=copy, capture_output=True, text=True, env=env)
        finally:
            subprocess.run(["chmod", "-R", "u+w", str(copy)], check=True)
    probe = subprocess.run(
        ["unshare", "-m", "sh", "-c", f"mount --bind {copy} {copy} && mount -o remount,bind,ro {copy}"],
        capture_output=True,
    )
    if shutil.which("unshare") is None or probe.returncode != 0:
        pytest.skip("root, and no read-only mount allowed here (unshare -m, mount -o remount,ro)")
    script = 'mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" && cd "$1" && shift && exec "$@"'
    return subprocess.run(
        ["unshare", "-m", "sh", "-c", script, "sh", str(copy), SNAKEMAKE, *args],
        capture_output=True,
        text=True,
        env=env,
    )


def test_a_read_only_checkout_gets_one_line(tmp_path):
    copy = _checkout(tmp_path)
    out = _read_only_run(copy, "-n")
    text = out.stdout + out.stderr
    assert out.returncode == 1, text[-3000:]
    assert f"Error: the working directory {copy} must be writable" in out.stderr, text[-3000:]
    assert "Traceback" not in text and "PermissionError" not in text, text[-3000:]
    assert not (copy / ".snakemake").exists()
