"""CI cannot skip what it must check: .ci/run sets CI, and the quote test then fails without the paper."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ci_script_sets_CI_before_running_the_tests():
    lines = (ROOT / ".ci" / "run").read_text().splitlines()
    export = [i for i, ln in enumerate(lines) if ln.strip() == "export CI=1"]
    pytest_line = [i for i, ln in enumerate(lines) if "python -m pytest" in ln and not ln.lstrip().startswith("#")]
    assert export and pytest_line, "'.ci/run' must 'export CI=1' and run pytest"
    assert export[0] < pytest_line[0], "CI=1 must be exported before pytest runs"


def _quote_test(tmp_path, ci):
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env["AFHSM_PAPER"] = str(tmp_path / "no-such-paper.md")
    if ci is not None:
        env["CI"] = ci
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-rs",
            "-p",
            "no:cacheprovider",
            f"{ROOT / 'tests' / 'test_paper_check.py'}::test_quotes_are_verbatim",
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )


def test_quote_test_fails_not_skips_under_CI_without_the_paper(tmp_path):
    res = _quote_test(tmp_path, "1")
    assert res.returncode == 1, res.stdout[-2000:]
    assert "1 failed" in res.stdout and "CI must not skip" in res.stdout, res.stdout[-2000:]


def test_quote_test_skips_on_a_workstation_without_the_paper(tmp_path):
    for ci in (None, "0", "false"):
        res = _quote_test(tmp_path, ci)
        assert res.returncode == 0 and "1 skipped" in res.stdout, (ci, res.stdout[-2000:])
