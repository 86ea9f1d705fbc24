"""A corrupt or partial numba cache is never fatal: it is set aside, named, and compiled again.

The attack: the cache files truncated (or emptied, or garbled) made every
command exit 1 with ``UnpicklingError`` at the first call of a cached function, and the
folder is keyed by the code, so nothing ever replaced it.  Each case runs in a fresh
process on a private ``NUMBA_CACHE_DIR``; the numbers must be bit-identical to a clean
run, the folder must be kept under a ``.corrupt-<n>`` name, and stderr must name it.
The ``_libm`` ufuncs (each loaded or compiled on its first call) carry the
cheap cases; one case truncates the kernel's own file, as the attack did.  The clean
cache is seeded from the session's (``copy_session_cache``), so the test compiles only what each
case sets aside.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import copy_session_cache

#: numbers of one _libm ufunc (detmath's array forms, each loaded or compiled on its first call):
#: a case calls only the function whose file it corrupted, so that after the folder is set aside
#: it compiles that one function again, not all five
LIBM = {
    name: "import numpy as np\n"
    "from afhsm.numerics import _libm\n"
    "x = np.linspace(-3.0, 3.0, 7)\n"
    f"out = {call}\n"
    "print(' '.join(repr(float(v)) for v in out))\n"
    for name, call in {
        "vsin": "_libm.sin(np.abs(x) + 0.1)",
        "vcos": "_libm.cos(np.abs(x) + 0.1)",
        "vlog10": "_libm.log10(np.abs(x) + 0.1)",
        "vatan2": "_libm.arctan2(x, x[::-1])",
        "vhypot": "_libm.hypot(x, x[::-1])",
    }.items()
}
#: numbers of a short closed-loop run (the kernel and the design pass, about 45 CPU-s to compile)
KERNEL = (
    "import afhsm\n"
    "cfg = afhsm.default_config()\n"
    "cfg['trajectory']['hold_s'] = 0.0\n"
    "cfg['metrics']['transient_s'] = 1.0\n"
    "r = afhsm.simulate('triangle', 'sm', cfg, record=None)\n"
    "print(' '.join(repr(float(r.metrics[k])) for k in ('rmse_x', 'rmse_y', 'rmse_theta', 'energy')))\n"
)


def _run(code: str, base: Path) -> tuple[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
    env["NUMBA_CACHE_DIR"] = str(base)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout.strip(), out.stderr


def _truncate(f: Path) -> None:
    f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])


def _empty(f: Path) -> None:
    f.write_bytes(b"")


def _garble_code(f: Path) -> None:
    """Flip one byte of the compiled machine code: the file still unpickles, the code is wrong."""
    raw = bytearray(f.read_bytes())
    at = raw.index(b"\x7fELF") + 200
    raw[at] ^= 0xFF
    f.write_bytes(bytes(raw))


def _garble(f: Path) -> None:
    """Overwrite the middle third with noise (a copy gone wrong)."""
    raw = bytearray(f.read_bytes())
    n = len(raw)
    raw[n // 3 : 2 * n // 3] = os.urandom(2 * n // 3 - n // 3)
    f.write_bytes(bytes(raw))


@pytest.mark.slow
def test_a_corrupt_cache_is_set_aside_named_and_compiled_again(tmp_path):
    base = tmp_path / "cache"
    keyed = copy_session_cache(base)
    clean = {"_kernel.run_one": _run(KERNEL, base)[0]}  # compiles what the session had not (into keyed)
    clean.update({name: _run(code, base)[0] for name, code in LIBM.items()})
    assert [p for p in base.iterdir()] == [keyed], list(base.iterdir())  # nothing set aside yet
    pristine = tmp_path / "pristine"
    shutil.copytree(keyed, pristine)

    def restore():
        for p in base.iterdir():
            shutil.rmtree(p)
        shutil.copytree(pristine, keyed)

    cases = [
        (_truncate, "_arrays.vsin-*.nbc", LIBM["vsin"], clean["vsin"]),
        (_empty, "_arrays.vcos-*.nbi", LIBM["vcos"], clean["vcos"]),
        (_garble_code, "_arrays.vlog10-*.nbc", LIBM["vlog10"], clean["vlog10"]),
        (_garble, "_arrays.vhypot-*.nbi", LIBM["vhypot"], clean["vhypot"]),
        (_garble, "_arrays.vatan2-*.nbc", LIBM["vatan2"], clean["vatan2"]),
        (_truncate, "_kernel.run_one-*.nbc", KERNEL, clean["_kernel.run_one"]),  # the attack of the issue
    ]
    for corrupt, pattern, code, numbers_clean in cases:
        restore()
        # every overload's file (the session's folder may hold several signatures of one function)
        targets = sorted(keyed.glob(f"*/{pattern}"))
        assert targets, pattern
        for target in targets:
            corrupt(target)
        numbers, err = _run(code, base)
        what = f"{corrupt.__name__} {pattern}"
        assert numbers == numbers_clean, what  # bit-identical to the clean run
        aside = keyed.with_name(f"{keyed.name}.corrupt-1")
        assert aside.is_dir() and all((aside / f.parent.name / f.name).is_file() for f in targets), what  # kept
        lines = [line for line in err.splitlines() if "corrupt" in line]
        assert len(lines) == 1 and str(keyed) in lines[0] and str(aside) in lines[0], (what, err)
        assert "Traceback" not in err, (what, err)
        # the fresh folder serves the next run, with the same numbers and no complaint
        again, err = _run(code, base)
        assert again == numbers_clean and "corrupt" not in err, (what, err)
        assert not keyed.with_name(f"{keyed.name}.corrupt-2").exists(), what


def test_a_folder_another_job_set_aside_and_refilled_is_left_alone(tmp_path, monkeypatch, capsys):
    """Two jobs meet the same corrupt folder: the second must not set aside the first's fresh one."""
    from afhsm.numerics import _numba_cache as c

    folder = tmp_path / "numba-0123456789abcdef"
    folder.mkdir()
    monkeypatch.setattr(c, "_INODE", [c._inode(folder)])  # the folder as this process found it
    os.rename(folder, tmp_path / f"{folder.name}.corrupt-1")  # the other job set it aside ...
    folder.mkdir()
    (folder / "fresh.nbc").write_text("")  # ... and compiled into a fresh one
    c._recover(folder, ValueError("pickle data was truncated"))
    assert (folder / "fresh.nbc").is_file() and not (tmp_path / f"{folder.name}.corrupt-2").exists()
    assert "set aside by another process" in capsys.readouterr().err
    monkeypatch.setattr(c, "_INODE", [c._inode(folder)])  # now this folder is the one found corrupt
    c._recover(folder, ValueError("pickle data was truncated"))
    aside = tmp_path / f"{folder.name}.corrupt-2"  # the next free number
    assert (aside / "fresh.nbc").is_file() and not folder.exists()
    err = capsys.readouterr().err.strip()
    assert err == (
        f"afhsm: numba cache {folder} is corrupt (ValueError: pickle data was truncated); "
        f"set aside as {aside}; compiling again"
    )
