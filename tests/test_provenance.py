"""results/provenance.json: the full environment, deterministic."""

import json

from afhsm import provenance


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
