"""The reports state the reference class in one line on their first screen, with a link; the
list of differences is a section of its own after the verdicts, a table, collapsed when long.

Before, a rerun with 24 differences (each a JSON cell of ``fronts/runs.csv`` with its numbers)
opened the project report with a red box of the raw strings, 568-846 px tall, above the verdict.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from afhsm.render import html as H
from afhsm.report import page as RP
from afhsm.report import snakemake as SR

ROOT = Path(__file__).resolve().parents[1]
TEMPLATES = ROOT / "src" / "afhsm" / "render" / "html" / "templates"
CELL = '{"eta": 0.5, "gamma": [0.01872856739822917, 0.021401752252201405, 0.13889859410648753]}'


def _check(n: int, derived: int = 0) -> dict:
    """A reference check of class DIFFERENT with ``n`` cell differences and ``derived`` ones."""
    rows, texts = [], []
    for i in range(n):
        now = CELL.replace("0.5", f"0.5{i + 1}")
        text = f"fronts/runs.csv: triangle/afhsm/s{i} overrides: {CELL!r} -> {now!r} (largest rel 0.02)"
        texts.append(text)
        rows.append(
            {
                "file": "fronts/runs.csv",
                "row": f"triangle/afhsm/s{i}",
                "field": "overrides",
                "recorded": CELL,
                "now": now,
                "rel": 0.02,
                "text": text,
                "derived": False,
            }
        )
    dtexts = [f"multiverse/joint.json: fraction_all_hold 0.025 -> 0.05{i}" for i in range(derived)]
    rows += [
        {
            "file": "multiverse/joint.json",
            "row": "",
            "field": "fraction_all_hold",
            "recorded": "0.025",
            "now": f"0.05{i}",
            "rel": 0.5,
            "text": t,
            "derived": True,
        }
        for i, t in enumerate(dtexts)
    ]
    return {
        "class": "DIFFERENT",
        "comparable": True,
        "match": False,
        "exact": False,
        "rtol": 1e-6,
        "figures": {},
        "edge": [],
        "differences": texts,
        "derived_differences": dtexts,
        "difference_table": rows,
    }


def _context(tmp_path: Path, doc: dict) -> dict:
    (tmp_path / "reference_check.json").write_text(json.dumps(doc))
    return RP.reference_section(tmp_path)


def _text(html: str) -> str:
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", "", html)).strip()


def test_the_first_screen_states_the_class_in_one_line_with_a_link(tmp_path):
    ref = _context(tmp_path, _check(24))
    top = H.render("reference.html.j2", reference=ref)
    assert top.count('class="banner') == 1 and '<a href="#reference-differences">' in top
    text = _text(top)
    assert text.startswith("Reference: DIFFERENT: 24 difference(s)") and "fronts/runs.csv 24" in text
    # no difference itself: no cell, no number of a cell, no list
    assert "gamma" not in top and "overrides" not in top and "<li>" not in top and len(text) < 160


def test_the_list_is_a_section_of_its_own_a_table_collapsed_when_long(tmp_path):
    ref = _context(tmp_path, _check(24, derived=1))
    sec = H.render("reference_differences.html.j2", reference=ref)
    assert sec.lstrip().startswith('<h2 id="reference-differences">')
    assert "<details><summary>All 25 differences" in sec
    body = sec.split('<table class="refdiff">')[1].split("</table>")[0]
    head = re.findall(r"<th>([^<]*)</th>", body)
    assert head == ["file", "row / field", "recorded", "now", "relative difference"]
    assert body.count("<tr>") == 1 + 25
    assert "<td>triangle/afhsm/s3 / overrides</td>" in body and "<td>0.02</td>" in body
    assert "derived from the multiverse runs" in body and "<td>fraction_all_hold</td>" in body
    # a few rows: shown open
    few = H.render("reference_differences.html.j2", reference=_context(tmp_path, _check(3)))
    assert "<details>" not in few and few.count("<tr>") == 4
    # nothing to list: no section
    exact = {"class": "EXACT", "comparable": True, "rtol": 1e-6, "figures": {}, "edge": []}
    none = H.render("reference_differences.html.j2", reference=_context(tmp_path, exact))
    assert none.strip() == ""
    for kind in ({"kind": "missing"}, {"kind": "not_comparable"}):
        assert H.render("reference_differences.html.j2", reference=kind).strip() == ""


def test_a_check_without_a_difference_table_still_lists_its_differences(tmp_path):
    """A reference_check.json written before difference_table: each text under its file."""
    doc = _check(2)
    del doc["difference_table"]
    doc["differences"].append("figures/fig03.png: missing in this run")
    sec = H.render("reference_differences.html.j2", reference=_context(tmp_path, doc))
    body = sec.split('<table class="refdiff">')[1].split("</table>")[0]
    assert body.count("<tr>") == 1 + 3 and "<td>missing in this run</td>" in body


def test_the_list_comes_after_the_verdict_section():
    page = (TEMPLATES / "report.html.j2").read_text()
    top, verdicts, diffs = (
        page.index('{% include "reference.html.j2" %}'),
        page.index('<h2 id="verdicts">'),
        page.index('{% include "reference_differences.html.j2" %}'),
    )
    assert top < verdicts < diffs
    # the next section after the verdict section's own subsections
    after = page[verdicts:diffs]
    assert after.count("<h2") == 1 and page[diffs:].index('<h2 id="summary">') < 80


def test_snakemakes_landing_page_says_it_in_one_line_and_names_the_list():
    check = {"counts": {}, "consistency_counts": {}, "verdicts": [], "exit_code": 0}
    rst = SR.landing_page("T\n=\n", check, _check(24, derived=2))
    line = next(s for s in rst.splitlines() if s.startswith("Reference check"))
    assert "DIFFERENT against reference/ (26 difference(s))" in line and "#reference-differences" in line
    assert "gamma" not in rst and "overrides" not in rst
    exact = SR.landing_page("T\n=\n", check, {"comparable": True, "class": "EXACT", "rtol": 1e-6})
    assert "reference-differences" not in exact
