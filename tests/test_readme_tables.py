"""The generated tables of README.md and docs/*.md come from the committed reference run, never typed by hand."""

import shutil
from pathlib import Path

import pytest

from afhsm.report import readme_tables as R

ROOT = Path(__file__).resolve().parents[1]


def _pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_readme_and_docs_tables_are_those_of_the_reference_run():
    texts = {str(p): p.read_text(encoding="utf-8") for p in _pages()}
    holding = [p for p, t in texts.items() if R.blocks(t, p)]
    assert str(ROOT / "docs" / "findings.md") in holding and str(ROOT / "README.md") in holding, holding
    assert R.rewrite_files(texts, R.tables(ROOT / "reference")) == texts, (
        "the tables of README.md or docs/ differ from reference/: run `afhsm docs update --results reference`"
    )


def test_the_command_checks_readme_and_docs_by_default(tmp_path, monkeypatch, capsys):
    """Without --readme or --docs the command reads README.md and docs/*.md of the working directory."""
    shutil.copyfile(ROOT / "README.md", tmp_path / "README.md")
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    monkeypatch.chdir(tmp_path)
    assert R.main(["--results", str(ROOT / "reference"), "--check"]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "README.md" in out and "docs/findings.md" in out and "docs/multiverse.md" in out


def test_check_fails_on_an_edited_table_and_rewrite_restores_it(tmp_path, capsys):
    docs = tmp_path / "docs"
    shutil.copytree(ROOT / "docs", docs)
    shutil.copyfile(ROOT / "README.md", tmp_path / "README.md")
    findings = docs / "findings.md"
    text = findings.read_text(encoding="utf-8")
    edited = text.replace("| **reproduced** |", "| **reproduced (edited)** |", 1)
    assert edited != text
    findings.write_text(edited, encoding="utf-8")
    argv = ["--results", str(ROOT / "reference"), "--readme", str(tmp_path / "README.md"), "--docs", str(docs)]
    assert R.main([*argv, "--check"]) == 1
    assert f"{findings}: tables differ" in capsys.readouterr().err
    assert R.main(argv) == 0
    assert findings.read_text(encoding="utf-8") == text
    assert R.main([*argv, "--check"]) == 0


def test_a_table_without_a_block_in_any_file_and_an_unknown_block_are_refused(tmp_path, capsys):
    """Every table needs a block in one of the files; a block of an unknown name is refused; a marker
    quoted in prose (not on a line of its own) is no block."""
    ref = str(ROOT / "reference")
    readme = tmp_path / "README.md"
    readme.write_text((ROOT / "README.md").read_text(encoding="utf-8"), encoding="utf-8")
    assert R.main(["--results", ref, "--readme", str(readme), "--check"]) == 2
    err = capsys.readouterr().err
    assert "argument --readme" in err and "no block <!-- afhsm:verdicts-by-rule -->" in err, err
    other = tmp_path / "other.md"
    other.write_text("# x\n\nprose naming `<!-- afhsm:NAME -->`\n\n<!-- afhsm:nonsense -->\n<!-- /afhsm:nonsense -->\n")
    assert R.main(["--results", ref, "--readme", str(other), "--check"]) == 2
    assert "unknown block <!-- afhsm:nonsense -->" in capsys.readouterr().err
    assert R.blocks("prose naming `<!-- afhsm:NAME -->`\n") == []
    with pytest.raises(ValueError, match="no closing"):
        R.blocks("<!-- afhsm:fronts -->\nno end\n", "x.md")


def test_a_missing_block_is_named(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("# nothing here\n", encoding="utf-8")
    assert R.main(["--results", str(ROOT / "reference"), "--readme", str(readme)]) == 2
    err = capsys.readouterr().err
    # the first missing block in full, then every table without one, by name
    assert "<!-- afhsm:finding-sentence -->" in err and "verdicts-by-rule, fronts" in err, err
    with pytest.raises(ValueError, match="afhsm:fronts"):
        R.rewrite("<!-- afhsm:verdicts-by-rule -->\n<!-- /afhsm:verdicts-by-rule -->\n", {"fronts": "x"})


def test_variant_tables_name_a_missing_run_and_read_a_committed_one(tmp_path):
    assert "no committed run of config/variants/multiverse_rules.yaml" in R.multiverse_by_rule(tmp_path)
    assert "no committed run of config/variants/fronts_robust.yaml" in R.fronts_robust(tmp_path)
    m = tmp_path / "variants" / "multiverse_rules" / "multiverse"
    m.mkdir(parents=True)
    head = "gain_rule,claim,scenario,n,holds,fraction,ci_low,ci_high,interval_method,diverged,inconclusive,undefined\n"
    (m / "hold_fractions_by_rule.csv").write_text(
        head + "fair,energy,convex,520,260,0.5,0.4,0.6,b,0,0,0\nmeasured,energy,convex,0,0,nan,nan,nan,none,0,0,520\n"
    )
    (m / "flip_points_by_rule.csv").write_text(
        "gain_rule,claim,scenario,choice,default,holds_at_default,crossings\n"
        "fair,energy,convex,control.adaptation_rate,2.0,True,0.7 0.9\n"
    )
    (m / "joint.json").write_text(
        '{"by_gain_rule": {"fair": {"design": {"n_all_hold": 6, "n_defined": 520, "n_undefined": 0}},'
        ' "measured": {"design": {"n_all_hold": 0, "n_defined": 0, "n_undefined": 520}}}}'
    )
    t = R.multiverse_by_rule(tmp_path)
    assert "| energy / convex | 50.0 % [40, 60] | undefined |" in t
    assert "**6 of 520**" in t and "520 undefined" in t
    assert "holds at 2; flips at 0.7, 0.9" in t
    # the reading beneath the tables: its numbers are the tables' (a rule defined nowhere is said so)
    assert "**Not defined at every point** (of the 520, the points where each rule is): measured at 0." in t
    assert "under the fair rule at 6 of the 520 points of this run" in t


def test_committed_variant_runs_match_their_manifests():
    import hashlib
    import json

    base = ROOT / "reference" / "variants"
    for man in sorted(base.glob("*/manifest.json")):
        doc = json.loads(man.read_text())
        for rel, sha in doc["files"].items():
            assert hashlib.sha256((man.parent / rel).read_bytes()).hexdigest() == sha, f"{man.parent.name}/{rel}"
        variant = ROOT / doc["variant"]
        assert hashlib.sha256(variant.read_bytes()).hexdigest() == doc["variant_sha256"], (
            f"{doc['variant']} changed since its committed run: rerun it and `afhsm reference refresh-variant`"
        )


def test_the_reference_run_was_made_under_todays_configuration():
    """The committed default run's config hash is recomputed from config/config.yaml, not trusted."""
    import json

    from afhsm.study.reference import variant_config_hash

    manifest = json.loads((ROOT / "reference" / "manifest.json").read_text())
    assert manifest["config_hash"] == variant_config_hash(None), (
        "reference/ was made under another configuration: rerun the default and `afhsm reference refresh`"
    )


def test_a_variant_table_says_when_its_run_predates_todays_configuration(tmp_path):
    """A committed variant run whose manifest's config hash is not the one the variant gives today is
    labelled as such above its table; one made under today's configuration is not."""
    import json
    import shutil

    from afhsm.study.reference import variant_config_hash

    src = ROOT / "reference" / "variants" / "fronts_robust"
    v = tmp_path / "variants" / "fronts_robust"
    shutil.copytree(src, v)
    man = json.loads((v / "manifest.json").read_text())
    man["config_hash"] = "0" * 16
    (v / "manifest.json").write_text(json.dumps(man))
    stale = R.fronts_robust(tmp_path)
    assert stale.startswith("**Made under an earlier configuration** (config hash 0000000000000000;")
    man["config_hash"] = variant_config_hash("fronts_robust")
    (v / "manifest.json").write_text(json.dumps(man))
    fresh = R.fronts_robust(tmp_path)
    assert "earlier configuration" not in fresh and fresh == stale.split("\n\n", 1)[1]


def test_a_variants_front_verdicts_are_counted_against_the_default_runs(tmp_path):
    """fronts_robust's block counts reproduced / not / resolution-limited / not comparable per error claim
    and scenario, the variant's beside the default run's, and names every pair whose verdict differs."""
    import csv

    def write(folder, verdicts):
        (folder / "fronts").mkdir(parents=True)
        with open(folder / "fronts" / "dominance.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, ["claim", "scenario", "error_metric", "effort_metric", "verdict", "crossing",
                                    "ratio_max", "hypervolume_difference"])  # fmt: skip
            w.writeheader()
            for (em, fm), v in verdicts.items():
                w.writerow({"claim": "errors-position/torque-rms", "scenario": "convex", "error_metric": em,
                            "effort_metric": fm, "verdict": v, "crossing": "False", "ratio_max": "0.5",
                            "hypervolume_difference": "0.1"})  # fmt: skip
        with open(folder / "fronts" / "all_hold_pairs.csv", "w") as fh:
            fh.write("afhsm_setting,sm_setting,afhsm_gamma_scale,afhsm_eta,sm_gamma_scale,claims_judged\n")

    base = {("rmse_x", "tau_rms_x"): "reproduced", ("rmse_y", "tau_rms_y"): "reproduced"}
    write(tmp_path, base)
    v = tmp_path / "variants" / "fronts_robust"
    write(v, {**base, ("rmse_y", "tau_rms_y"): "not_comparable"})
    text = R.fronts_robust(tmp_path)
    assert "| errors-position / convex | 1 / 0 / 0 / 1 | 2 / 0 / 0 / 0 |" in text
    assert "torque-rms rmse_y / tau_rms_y: reproduced → not comparable (0.5)" in text
    assert "1 of 2 pairs change verdict" in text
    write(tmp_path / "same", base)
    shutil.copytree(tmp_path / "same" / "fronts", tmp_path / "same" / "variants" / "fronts_robust" / "fronts")
    assert "0 of 2 pairs change verdict" in R.fronts_robust(tmp_path / "same")
