"""The code and the workflow are lint-clean: ruff (lint and format), snakefmt, ``snakemake --lint``.

Settings live in ``pyproject.toml`` (``[tool.ruff]``, ``[tool.snakefmt]``).  The one
lint ``snakemake --lint`` may report is the software-deployment one ("Specify a conda
environment or container for each rule"): the hashed lock ``requirements/lock.txt`` is
this workflow's deployment, and docs/testing.md says why no conda file or container ships.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DEPLOYMENT_LINT = "Specify a conda environment or container for each rule."


def _tool(name: str) -> str:
    exe = shutil.which(name) or str(Path(sys.executable).with_name(name))
    if not Path(exe).exists():
        pytest.skip(f"{name} is not installed (the test extra installs it)")
    return exe


def _run(*cmd: str) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300, check=False)


def test_ruff_lint_clean():
    res = _run(_tool("ruff"), "check", "--no-cache", ".")
    assert res.returncode == 0, res.stdout + res.stderr


def test_ruff_format_clean():
    res = _run(_tool("ruff"), "format", "--check", "--no-cache", ".")
    assert res.returncode == 0, res.stdout + res.stderr


def test_snakefmt_clean():
    res = _run(_tool("snakefmt"), "--check", "Snakefile", "workflow", ".ci/slurm")
    assert res.returncode == 0, res.stdout + res.stderr


def lint_titles(text: str) -> list[str]:
    """The lint titles (``    * <title>:``) in the text output of ``snakemake --lint``."""
    return [m.group(1) for m in re.finditer(r"^    \* (.+?):?$", text, flags=re.M)]


def test_lint_titles_parser_sees_other_lints():
    text = (
        "Lints for rule a (line 1, x.smk):\n    * Specify a conda environment or container for each rule.:\n"
        "      body\nLints for snakefile x.smk:\n    * Mixed rules and functions in same snakefile.:\n"
    )
    assert lint_titles(text) == [DEPLOYMENT_LINT, "Mixed rules and functions in same snakefile."]


def test_snakemake_lint_only_the_deployment_warning():
    res = _run(_tool("snakemake"), "--lint")
    text = res.stdout + res.stderr
    titles = lint_titles(text)
    others = sorted({t for t in titles if t != DEPLOYMENT_LINT})
    assert not others, text
    # the deployment lint is expected (one per rule); anything else makes it fail above
    assert res.returncode in (0, 1), text


#: a ticket cited by number ("see issue N") where the code should say why in its own terms: the
#: number means nothing to a reader of a copy of the repository, and the reason belongs here
_TICKET = re.compile(r"\b[Ii]ssue[ #-]?[0-9]")
_SAYS_WHY = ("src", "paper_check", "workflow", "Snakefile", "tests", "config", "benchmarks", ".ci")
_SOURCE_SUFFIXES = {".py", ".smk", ".yaml", ".yml", ".sh", ".toml", ".cfg", ".rst"}


def ticket_citations(root: Path, tops=_SAYS_WHY) -> list[str]:
    """``path:line`` of every line under ``root``'s ``tops`` (source and configuration) that cites an issue number."""
    hits = []
    for top in tops:
        base = root / top
        files = [base] if base.is_file() else sorted(p for p in base.rglob("*") if p.is_file())
        for p in files:
            if "__pycache__" in p.parts or not (p.suffix in _SOURCE_SUFFIXES or p.name in ("Snakefile", "run")):
                continue
            for n, line in enumerate(p.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
                if _TICKET.search(line):
                    hits.append(f"{p.relative_to(root)}:{n}")
    return hits


def test_no_comment_cites_an_issue_number():
    assert ticket_citations(ROOT) == []


def test_the_issue_number_check_finds_one(tmp_path):
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "a.py").write_text("x = 1\n# fixed for iss" + "ue 7\n")
    (tmp_path / "Snakefile").write_text("# Iss" + "ue-3: why\n")
    assert ticket_citations(tmp_path, ("src", "Snakefile")) == ["src/a.py:2", "Snakefile:1"]
