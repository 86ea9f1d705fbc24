"""LICENSE and CITATION.cff: present, valid, and honest about the replicated paper."""

import json
from pathlib import Path

import jsonschema
import yaml

ROOT = Path(__file__).resolve().parents[1]


def test_citation_cff_is_valid_cff_1_2_0():
    schema = json.loads((ROOT / "tests" / "data" / "cff-1.2.0.schema.json").read_text())
    doc = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    jsonschema.Draft7Validator(schema).validate(doc)
    assert doc["license"] == "MIT"


def test_citation_references_the_paper_by_its_title_without_inventing_authors():
    doc = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    paper = ROOT.parent / "shared" / "paper" / "afhsm-paper.md"
    (ref,) = doc["references"]
    assert ref["title"].startswith("Nonlinear Adaptive Fuzzy Hybrid Sliding Mode")
    assert "doi" not in ref and "Not stated" in ref["authors"][0]["name"]
    if paper.is_file():
        assert ref["title"] in paper.read_text()


def test_bad_citation_is_rejected():
    schema = json.loads((ROOT / "tests" / "data" / "cff-1.2.0.schema.json").read_text())
    doc = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    doc.pop("authors")
    try:
        jsonschema.Draft7Validator(schema).validate(doc)
    except jsonschema.ValidationError as exc:
        assert "authors" in str(exc)
    else:  # pragma: no cover
        raise AssertionError("a CITATION.cff without authors validated")


def test_license_file_is_mit_and_declared():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "WITHOUT WARRANTY" in text
    assert 'license-files = ["LICENSE"]' in (ROOT / "pyproject.toml").read_text()
