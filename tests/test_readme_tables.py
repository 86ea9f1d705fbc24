"""README's result tables are generated from the committed reference run, never typed by hand."""

from pathlib import Path

import pytest

from afhsm.render import readme_tables as R

ROOT = Path(__file__).resolve().parents[1]


def test_readme_tables_are_those_of_the_reference_run():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert R.rewrite(text, R.tables(ROOT / "reference")) == text, (
        "README's tables differ from reference/: run `afhsm readme-tables --results reference`"
    )


def test_check_fails_on_an_edited_table_and_rewrite_restores_it(tmp_path, capsys):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    edited = text.replace("| **reproduced** |", "| **reproduced (edited)** |", 1)
    assert edited != text
    readme = tmp_path / "README.md"
    readme.write_text(edited, encoding="utf-8")
    assert R.main(["--results", str(ROOT / "reference"), "--readme", str(readme), "--check"]) == 1
    assert R.main(["--results", str(ROOT / "reference"), "--readme", str(readme)]) == 0
    assert readme.read_text(encoding="utf-8") == text


def test_a_missing_block_is_named(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("# nothing here\n", encoding="utf-8")
    assert R.main(["--results", str(ROOT / "reference"), "--readme", str(readme)]) == 2
    assert "afhsm:verdicts-by-rule" in capsys.readouterr().err
    with pytest.raises(ValueError, match="afhsm:fronts"):
        R.rewrite("<!-- afhsm:verdicts-by-rule -->\n<!-- /afhsm:verdicts-by-rule -->\n", {"fronts": "x"})
