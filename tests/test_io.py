"""The one atomic-write helper: complete file or old file, never a partial one."""

import numpy as np
import pytest

from afhsm.plumbing._io import atomic_savez, atomic_write, atomic_write_json, atomic_write_text


def test_write_replaces_and_leaves_no_temp(tmp_path):
    p = tmp_path / "sub" / "a.txt"
    atomic_write_text(p, "one")
    atomic_write_text(p, "two")
    assert p.read_text() == "two"
    assert sorted(x.name for x in p.parent.iterdir()) == ["a.txt"]


def test_failing_writer_keeps_the_old_file_and_cleans_up(tmp_path):
    p = tmp_path / "a.json"
    atomic_write_json(p, {"ok": 1})

    def broken(fh):
        fh.write(b'{"partial": ')
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        atomic_write(p, broken)
    assert p.read_text() == '{\n  "ok": 1\n}\n'
    assert [x.name for x in tmp_path.iterdir()] == ["a.json"]


def test_json_is_strict_and_npz_roundtrips(tmp_path):
    with pytest.raises(ValueError):
        atomic_write_json(tmp_path / "n.json", {"x": float("nan")})
    assert not list(tmp_path.iterdir())
    atomic_savez(tmp_path / "a.npz", t=np.arange(3.0))
    with np.load(tmp_path / "a.npz") as z:
        np.testing.assert_array_equal(z["t"], [0.0, 1.0, 2.0])


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_outputs_get_the_mode_the_umask_gives(tmp_path, umask, mode):
    """A collaborator in a shared project folder reads what the pipeline wrote (not mkstemp's 0600)."""
    import os
    import stat

    from afhsm.plumbing._io import atomic_write_text

    old = os.umask(umask)
    try:
        p = atomic_write_text(tmp_path / "summary.csv", "a,b\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == mode


def test_csv_text_round_trips_doubles_and_names_an_unknown_column():
    import csv
    import io

    import numpy as np

    from afhsm.plumbing._io import csv_text

    x = [0.1 + 0.2, 1e-300, -2.5, np.float64(1 / 3)]
    t = csv_text([{"a": v, "b": None, "c": "s"} for v in x], ["a", "b", "c"])
    rows = list(csv.DictReader(io.StringIO(t)))
    assert [float(r["a"]) for r in rows] == [float(v) for v in x]  # exact: repr of the double
    assert "np.float64" not in t and all(r["b"] == "" and r["c"] == "s" for r in rows)
    assert t.splitlines()[0] == "a,b,c" and t.endswith("\n") and "\r" not in t
    with pytest.raises(ValueError, match="'z'"):
        csv_text([{"a": 1.0, "z": 2.0}], ["a"])
    assert csv_text([{"a": 1.0, "z": 2.0}], ["a"], extra="ignore") == "a\n1.0\n"
    assert csv_text([{"a": 1.0}, {"b": 2}]) == "a,b\n1.0,\n,2\n"  # columns in first-seen order


def test_one_table_writer():
    """Every CSV the project writes goes through afhsm.plumbing._io.csv_text (repr floats, one format)."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    writers = [
        str(p.relative_to(root))
        for base in (root / "src" / "afhsm", root / "paper_check")
        for p in base.rglob("*.py")
        if p.name != "_io.py" and re.search(r"csv\.(writer|DictWriter)\(", p.read_text(encoding="utf-8"))
    ]
    assert not writers, f"CSV written outside afhsm.plumbing._io.csv_text: {writers}"
