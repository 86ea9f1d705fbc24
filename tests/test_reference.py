"""compare_reference: an exact rerun is exact, round-off matches, a perturbed metric is flagged."""

import json
import shutil
from pathlib import Path

import pytest

from afhsm.study import reference as R

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def run(tmp_path):
    res, figs, ref = tmp_path / "results", tmp_path / "figures", tmp_path / "reference"
    (res / "tables").mkdir(parents=True)
    figs.mkdir()
    shutil.copyfile(ROOT / "config" / "config.yaml", res / "config.yaml")
    (res / "tables" / "summary.csv").write_text(
        "scenario,controller,rmse_x,energy\ntriangle,sm,0.000135,3.0\ntriangle,afhsm,0.00099,0.66\n"
    )
    (res / "paper_check.json").write_text(
        json.dumps({"verdicts": [{"claim": "energy", "scenario": "triangle", "status": "reproduced"}]})
    )
    (figs / "fig03.png").write_bytes(b"\x89PNG fake")
    R.refresh(res, figs, ref)
    return res, figs, ref


def _set(res, old, new):
    p = res / "tables" / "summary.csv"
    p.write_text(p.read_text().replace(old, new))


def test_an_identical_rerun_is_exact(run):
    doc = R.compare(*run)
    assert doc["comparable"] and doc["exact"] and doc["match"] and not doc["differences"]
    assert doc["figures"] == {"fig03.png": "equal"}


def test_a_perturbed_metric_is_flagged(run):
    res, figs, ref = run
    _set(res, "0.66", "0.6607")  # +0.1 %
    doc = R.compare(res, figs, ref)
    assert not doc["match"] and not doc["exact"]
    assert any("triangle/afhsm energy" in d for d in doc["differences"])
    assert doc["metrics"]["tables/summary.csv"]["triangle/afhsm/energy"] == pytest.approx(0.0007 / 0.6607)


def test_round_off_matches_but_is_not_exact(run):
    res, figs, ref = run
    _set(res, "0.66", "0.6600000000001")
    doc = R.compare(res, figs, ref)
    assert doc["match"] and not doc["exact"]


def test_a_changed_verdict_or_figure_is_reported(run):
    res, figs, ref = run
    (res / "paper_check.json").write_text(
        json.dumps({"verdicts": [{"claim": "energy", "scenario": "triangle", "status": "not_reproduced"}]})
    )
    (figs / "fig03.png").write_bytes(b"\x89PNG other")
    doc = R.compare(res, figs, ref)
    assert not doc["match"] and doc["figures"]["fig03.png"] == "differs"
    assert any("status changed for energy/triangle" in d for d in doc["differences"])


def test_another_configuration_is_not_judged(run):
    res, figs, ref = run
    cfg = res / "config.yaml"
    cfg.write_text(cfg.read_text().replace("uncertainty: 0.6", "uncertainty: 0.5"))
    doc = R.compare(res, figs, ref)
    assert not doc["comparable"] and not doc["match"] and not doc["exact"]


def test_refresh_variant_names_what_is_missing_and_copies_with_a_manifest(tmp_path):
    import hashlib

    from afhsm.study import reference as Ref

    with pytest.raises(ValueError, match="unknown variant 'nope'"):
        Ref.refresh_variant("nope", tmp_path, tmp_path / "ref")
    res = tmp_path / "results"
    with pytest.raises(FileNotFoundError, match=r"fronts/dominance.csv"):
        Ref.refresh_variant("fronts_robust", res, tmp_path / "ref")
    assert not (tmp_path / "ref").exists()  # nothing partial left behind
    (res / "fronts").mkdir(parents=True)
    for rel in Ref.VARIANT_FILES["fronts_robust"]:
        (res / rel).write_text(f"{rel}\n")
    import shutil

    shutil.copyfile(Path(__file__).resolve().parents[1] / "config" / "config.yaml", res / "config.yaml")
    m = Ref.refresh_variant("fronts_robust", res, tmp_path / "ref")
    out = tmp_path / "ref" / "variants" / "fronts_robust"
    assert (out / "fronts" / "dominance.csv").read_text() == "fronts/dominance.csv\n"
    assert m["files"]["fronts/runs.csv"] == hashlib.sha256(b"fronts/runs.csv\n").hexdigest()
    assert m["variant"] == "config/variants/fronts_robust.yaml" and len(m["variant_sha256"]) == 64


def test_the_reference_rule_declares_every_table_the_check_reads():
    """compare reads TABLES and JSONS: each must be an input of the rule, or an edit goes unnoticed."""
    import re

    from afhsm.study import reference as Ref

    smk = (Path(__file__).resolve().parents[1] / "workflow" / "rules" / "report.smk").read_text()
    rule = smk.split("rule compare_reference:", 1)[1].split("\nrule ", 1)[0]
    declared = set(re.findall(r'"results/([^"]+)"', rule))
    missing = sorted((set(Ref.TABLES) | set(Ref.JSONS)) - declared)
    assert not missing, f"compare_reference does not declare {missing}"


def test_the_variant_merge_is_snakemakes():
    """``variant_config_hash`` merges a variant over config.yaml as ``snakemake --configfile`` does
    (``snakemake.utils.update_config``): the same result for every committed variant and for the
    edge cases (a mapping over a scalar, a new section, a list replaced whole), and the base is
    left unchanged."""
    import copy

    from snakemake.utils import update_config

    from afhsm.config import read_yaml
    from afhsm.study.reference import _merged

    base = read_yaml(ROOT / "config" / "config.yaml")
    overs = [read_yaml(p) for p in sorted((ROOT / "config" / "variants").glob("*.yaml"))]
    overs += [
        {"uncertainty": {"nested": 1}},  # a mapping over a scalar
        {"new_section": {"a": {"b": 2}}},
        {"control": {"fuzzy_centres": [1.0]}, "multiverse": {"gain_rules": ["fair"], "shards": 3}},
    ]
    assert len(overs) > 3
    for over in overs:
        frozen = copy.deepcopy(base)
        want = copy.deepcopy(base)
        update_config(want, over)
        assert _merged(base, over) == want, over
        assert base == frozen  # not mutated
