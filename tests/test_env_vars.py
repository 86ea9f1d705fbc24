"""Every environment variable the project reads is checked, and a bad value is refused by name.

Before: ``AFHSM_MAX_PLANT_STEPS=nan`` (or ``inf``, ``1e400``) switched the work limit
off, ``abc`` was refused without naming the variable, a misspelt ``AFHSM_DEBUG`` meant
"no", an unknown ``AFHSM_NUMBA_CPU_NAME`` made LLVM abort at the first compile, an empty
``AFHSM_CONFIG`` meant the default, and ``NUMBA_DISABLE_JIT=1`` ended in numba's
``NotImplementedError``.  The parsers (:mod:`afhsm.plumbing.envvars`) are tested in process, each
variable once through the real command.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from afhsm.config import config_path
from afhsm.plumbing import _cli, envvars
from afhsm.study import workload

ROOT = Path(__file__).resolve().parents[1]
AFHSM = str(Path(sys.executable).with_name("afhsm"))


def _env(**changes) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("AFHSM_") and k != "NUMBA_DISABLE_JIT"}
    env.update(changes)
    return env


def _afhsm(*args, **env) -> subprocess.CompletedProcess:
    return subprocess.run([AFHSM, *args], capture_output=True, text=True, env=_env(**env), cwd=ROOT)


def _one_line_naming(out: subprocess.CompletedProcess, name: str, value: str) -> None:
    assert out.returncode == 2, out.stderr[-2000:]
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr[-2000:]
    assert f"{name}={value!r}" in lines[0], lines[0]


BAD_LIMITS = ["nan", "NaN", "inf", "-inf", "1e400", "0", "-5", "-1e11", "abc", "", " ", "1e11x"]


@pytest.mark.parametrize("value", BAD_LIMITS)
def test_a_bad_work_limit_is_refused_by_name(monkeypatch, value):
    monkeypatch.setenv(workload.LIMIT_ENV, value)
    with pytest.raises(envvars.EnvVarError, match=rf"{workload.LIMIT_ENV}={value!r}") as err:
        envvars.positive_number(workload.LIMIT_ENV, workload.MAX_TOTAL_STEPS)
    assert isinstance(err.value, ValueError) and _cli.exit_code_of(err.value) == 2


@pytest.mark.parametrize("value", ["nan", "inf", "1e400"])
def test_a_non_finite_limit_does_not_switch_the_check_off(monkeypatch, base_config, value):
    """Today's attack: nan made ``total > limit`` false, so any study passed."""
    monkeypatch.setenv(workload.LIMIT_ENV, value)
    with pytest.raises(envvars.EnvVarError, match=workload.LIMIT_ENV):
        workload.check(base_config, 10)


def test_a_good_work_limit_is_read(monkeypatch):
    monkeypatch.delenv(workload.LIMIT_ENV, raising=False)
    assert envvars.positive_number(workload.LIMIT_ENV, 1e11) == 1e11
    monkeypatch.setenv(workload.LIMIT_ENV, " 2.5e12 ")
    assert envvars.positive_number(workload.LIMIT_ENV, 1e11) == 2.5e12


@pytest.mark.parametrize("value", ["2", "on", "ture", "debug", "-1", "yes please"])
def test_a_bad_debug_flag_is_refused_by_name(monkeypatch, value):
    monkeypatch.setenv(_cli.DEBUG_ENV, value)
    with pytest.raises(envvars.EnvVarError, match=rf"{_cli.DEBUG_ENV}={value!r}"):
        envvars.flag(_cli.DEBUG_ENV)
    assert _cli.debug_enabled() is False  # an error's handler never raises


@pytest.mark.parametrize(
    ("value", "on"),
    [("1", True), ("TRUE", True), (" yes ", True), ("0", False), ("no", False), ("False", False), ("", False)],
)
def test_the_debug_flags_values(monkeypatch, value, on):
    monkeypatch.setenv(_cli.DEBUG_ENV, value)
    assert envvars.flag(_cli.DEBUG_ENV) is on


@pytest.mark.parametrize("value", ["bogus", "Haswell", "x;y", "$(id)", "haswell avx2", "-O3", "a" * 100])
def test_a_bad_cpu_name_is_refused_by_name(monkeypatch, value):
    monkeypatch.setenv("AFHSM_NUMBA_CPU_NAME", value)
    with pytest.raises(envvars.EnvVarError, match="AFHSM_NUMBA_CPU_NAME="):
        envvars.cpu_name("AFHSM_NUMBA_CPU_NAME", "generic")


def test_a_cpu_name_llvm_knows_is_taken(monkeypatch):
    monkeypatch.setenv("AFHSM_NUMBA_CPU_NAME", "haswell")
    assert envvars.cpu_name("AFHSM_NUMBA_CPU_NAME", "generic") == "haswell"
    monkeypatch.setenv("AFHSM_NUMBA_CPU_NAME", "")
    assert envvars.cpu_name("AFHSM_NUMBA_CPU_NAME", "generic") == "generic"


@pytest.mark.parametrize("value", ["", "  ", "no/such/config.yaml", "."])
def test_a_bad_config_variable_is_refused_by_name(monkeypatch, value):
    monkeypatch.setenv("AFHSM_CONFIG", value)
    with pytest.raises(envvars.EnvVarError, match=rf"AFHSM_CONFIG={value!r}"):
        config_path()


def test_the_config_variable_names_a_file(monkeypatch, tmp_path):
    (tmp_path / "c.yaml").write_text("{}\n")
    monkeypatch.setenv("AFHSM_CONFIG", str(tmp_path / "c.yaml"))
    assert config_path() == tmp_path / "c.yaml"
    monkeypatch.delenv("AFHSM_CONFIG")
    assert config_path().name == "config.yaml"


# --- through the real commands -------------------------------------------------------------


def test_the_command_refuses_a_bad_cpu_name_in_one_line():
    """Raised while the package imports (the target is fixed then), before the wrapper runs."""
    _one_line_naming(_afhsm("--help", AFHSM_NUMBA_CPU_NAME="bogus"), "AFHSM_NUMBA_CPU_NAME", "bogus")
    out = _afhsm("run", "--scenario", "triangle", "--controller", "sm", AFHSM_NUMBA_CPU_NAME="x;y")
    _one_line_naming(out, "AFHSM_NUMBA_CPU_NAME", "x;y")
    assert out.stderr.startswith("afhsm run: error: ")


def test_the_command_refuses_a_bad_debug_flag():
    out = _afhsm("run", "--scenario", "no-such", "--controller", "sm", AFHSM_DEBUG="ture")
    _one_line_naming(out, "AFHSM_DEBUG", "ture")


@pytest.mark.parametrize("value", ["", "no/such/config.yaml"])
def test_the_command_refuses_a_bad_config_variable(value, tmp_path):
    out = _afhsm(
        "run",
        "--scenario",
        "triangle",
        "--controller",
        "sm",
        "--out-json",
        str(tmp_path / "m.json"),
        AFHSM_CONFIG=value,
    )
    _one_line_naming(out, "AFHSM_CONFIG", value)
    assert not list(tmp_path.iterdir())


def test_the_command_refuses_numba_without_its_compiler(tmp_path):
    """NUMBA_DISABLE_JIT=1 ended in NotImplementedError (<intrinsic borrow>); refused by name instead."""
    for args in (
        ["--help"],
        ["run", "--scenario", "triangle", "--controller", "sm", "--out-json", str(tmp_path / "m.json")],
    ):
        out = _afhsm(*args, NUMBA_DISABLE_JIT="1")
        _one_line_naming(out, "NUMBA_DISABLE_JIT", "1")
        assert "pure Python" in out.stderr
    assert not list(tmp_path.iterdir())


def test_the_pipeline_refuses_a_nan_work_limit(tmp_path):
    """The limit is read when Snakemake builds the DAG (workflow/rules/common.smk)."""
    out = subprocess.run(
        [str(Path(sys.executable).with_name("snakemake")), "-n", "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path)],
        capture_output=True,
        text=True,
        env=_env(AFHSM_MAX_PLANT_STEPS="nan"),
    )
    text = out.stdout + out.stderr
    assert out.returncode != 0, text[-2000:]
    assert "AFHSM_MAX_PLANT_STEPS='nan': not a finite number" in text, text[-2000:]


def test_a_library_user_gets_the_exception_not_an_exit():
    """Outside the project's command lines (Python, a notebook, Snakemake) the import raises
    EnvVarError, a ValueError; only ``afhsm`` and ``paper-check`` turn it into one line and exit 2."""
    code = "import afhsm"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(NUMBA_DISABLE_JIT="1"))
    assert out.returncode == 1, out.stderr
    assert "afhsm.plumbing.envvars.EnvVarError: environment variable NUMBA_DISABLE_JIT='1'" in out.stderr
