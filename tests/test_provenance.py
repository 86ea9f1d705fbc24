"""results/provenance.json: the full environment, deterministic."""

import json
import os

from afhsm.engine import provenance


def test_provenance_lists_every_installed_package(tmp_path):
    from importlib import metadata

    doc = provenance.collect()
    names = {d.metadata["Name"].lower() for d in metadata.distributions() if d.metadata["Name"]}
    assert set(doc["packages"]) == names
    for key in ("numpy", "scipy", "numba", "snakemake", "matplotlib", "control", "jupytext"):
        assert doc["packages"][key]
    assert doc["python"]["version"].count(".") == 2 and doc["cpu"]["count"] >= 1
    assert doc["numba_target"]["llvm_host_cpu"]


def test_provenance_file_is_deterministic(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert provenance.main(["--out", str(a)]) == 0 and provenance.main(["--out", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    assert json.loads(a.read_text())["packages"]


def test_computing_versions_name_the_packages_that_compute(tmp_path):
    v = provenance.computing_versions(["numpy", "numba", "yaml", "jsonschema"])
    assert set(v) == {"numpy", "numba", "llvmlite", "numba_target"}  # numba compiles through llvmlite
    assert v["numba_target"] == (
        "host" if not os.environ.get("AFHSM_NUMBA_CPU_NAME") else os.environ["AFHSM_NUMBA_CPU_NAME"]
    )
    assert provenance.computing_environment([]) == ""
    env = provenance.computing_environment(["matplotlib", "numpy"])
    assert env.startswith("matplotlib==") and " numpy==" in env
    doc = provenance.collect()
    assert set(doc["computed_by"]) == {"numpy", "scipy", "numba", "llvmlite", "SALib", "matplotlib", "numba_target"}
    assert doc["computed_by"]["numpy"] == doc["packages"]["numpy"]


def test_a_changed_version_changes_the_param(tmp_path):
    """A distribution found first on the path (as a new install is) changes what the params say."""
    import subprocess
    import sys

    fake = tmp_path / "site"
    (fake / "matplotlib-99.0.dist-info").mkdir(parents=True)
    (fake / "matplotlib-99.0.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: matplotlib\nVersion: 99.0\n"
    )
    (fake / "unrelated_pkg-1.0.dist-info").mkdir()
    (fake / "unrelated_pkg-1.0.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: unrelated-pkg\nVersion: 1.0\n"
    )
    code = "from afhsm.engine import provenance as p; print(p.computing_environment())"
    base = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    import os

    env = dict(os.environ, PYTHONPATH=f"{fake}:{os.environ.get('PYTHONPATH', '')}")
    new = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout
    assert "matplotlib==99.0" in new and "matplotlib==99.0" not in base
    assert new.replace("matplotlib==99.0", "") == base.replace(f"matplotlib=={provenance._version('matplotlib')}", "")
    assert "unrelated" not in new
