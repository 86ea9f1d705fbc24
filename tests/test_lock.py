"""requirements/lock.txt agrees with pyproject.toml: every declared dependency (and
every extra the lock installs) is pinned with hashes, at a version its specifier allows."""

import re
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements" / "lock.txt"


def _pins() -> dict:
    text = LOCK.read_text()
    pins = {}
    for m in re.finditer(
        r"^([A-Za-z0-9_.\-]+)==([^\s\\]+)\s*\\\n((?:\s+--hash=sha256:[0-9a-f]{64}\s*\\?\n?)+)", text, re.M
    ):
        pins[canonicalize_name(m.group(1))] = (m.group(2), m.group(3).count("--hash=sha256:"))
    return pins


def _declared() -> list[Requirement]:
    proj = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = list(proj["dependencies"])
    for extra in ("test", "cluster"):
        reqs += proj["optional-dependencies"][extra]
    build = [
        line
        for line in (ROOT / "requirements" / "build.in").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    return [Requirement(r) for r in reqs + build]


def test_every_declared_dependency_is_pinned_within_its_specifier():
    pins = _pins()
    for req in _declared():
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is declared but not in requirements/lock.txt: recompile the lock"
        version, n_hashes = pins[name]
        assert req.specifier.contains(version, prereleases=True), (
            f"{req.name}=={version} in the lock does not satisfy {req.specifier} in pyproject.toml"
        )
        assert n_hashes >= 1


def test_every_pin_has_a_hash_and_the_lock_says_how_to_recompile():
    text = LOCK.read_text()
    entries = re.findall(r"^[A-Za-z0-9_.\-]+==", text, re.M)
    assert len(entries) == len(_pins()) > 50, "an entry without --hash (pip --require-hashes would fail)"
    assert "uv pip compile pyproject.toml requirements/build.in" in text


def test_every_dependency_has_a_major_version_cap():
    for req in _declared():
        assert any(s.operator in ("<", "<=", "==", "~=") for s in req.specifier), f"{req} has no upper bound"
