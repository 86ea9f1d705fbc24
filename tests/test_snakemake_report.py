"""The run-dependent texts of Snakemake's report (afhsm.render.snakemake_report): valid rst, the
verdicts as paper_check recorded them, one caption per figure with the paper's caption."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from docutils.core import publish_parts

from afhsm.render import figures as F
from afhsm.render import snakemake_report as SR
from afhsm.render.figures import figure_specs

ROOT = Path(__file__).resolve().parents[1]
#: docutils 0.22 deprecates the writer_name argument that Snakemake itself still uses
pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
TEMPLATES = ROOT / "workflow" / "report"


def _verdict(claim, scenario, status, kind="claim", ratio=0.5, ok=True):
    label = {"reproduced": "REPRODUCED", "not_reproduced": "NOT REPRODUCED", "consistent": "CONSISTENT"}[status]
    return {
        "claim": claim,
        "kind": kind,
        "scenario": scenario,
        "status": status,
        "label": label,
        "outcome": "passed" if status != "not_reproduced" else "xfail",
        "ok": ok,
        "metrics": [{"metric": "rmse_x", "values": {"sm": 1.0, "afhsm": ratio}, "ratio": ratio, "tie": False}],
        "equal_gain": {"sm": {"status": "inconclusive"}, "afhsm": {"status": "not_reproduced"}},
        "cause": "switching gain",
    }


CHECK = {
    "exit_code": 0,
    "counts": {"reproduced": 1, "not_reproduced": 1, "inconclusive": 0, "not_checkable": 0},
    "consistency_counts": {"consistent": 1, "inconsistent": 0, "not_exercised": 0},
    "verdicts": [
        _verdict("torque-rms", "triangle", "reproduced"),
        _verdict("errors-position", "triangle", "not_reproduced", ratio=7.3),
        _verdict("bounded-position", "triangle", "consistent", kind="consistency"),
    ],
}


def _html(rst: str) -> str:
    text = rst.replace("{% raw %}", "").replace("{% endraw %}", "")
    # halt_level 2: a warning (bad markup, unknown reference) is an error
    return publish_parts(text, writer_name="html", settings_overrides={"halt_level": 2, "report_level": 5})["body"]


def test_landing_page_states_counts_and_every_verdict_apart():
    rst = SR.landing_page(
        (TEMPLATES / "workflow.rst").read_text(), CHECK, {"comparable": True, "match": True, "class": "NUMERIC"}
    )
    html = _html(rst)
    assert "1 are REPRODUCED, 1 NOT REPRODUCED" in html
    # every comparative verdict named under its status; the consistency checks only counted
    # (the landing page is one screen, the full table is the Verdicts item)
    text = re.sub(r"<[^>]+>", "", html)
    assert "REPRODUCED: torque-rms (triangle)." in text
    assert "NOT REPRODUCED: errors-position (triangle)." in text
    assert "1 consistent, 0 inconsistent, 0 not exercised: bounded-position." in text
    assert "Verdicts; the full study: Report" in text
    assert "The gate passes" in html and "Reference check: NUMERIC against reference/" in html
    assert "list-table" not in rst and "<table" not in html


def test_landing_page_counts_what_the_project_report_counts():
    """Both reports count the judged comparative verdicts; the not-checkable ones are named apart."""
    check = dict(CHECK, counts={"reproduced": 9, "not_reproduced": 5, "inconclusive": 0, "not_checkable": 2})
    html = _html(SR.landing_page((TEMPLATES / "workflow.rst").read_text(), check, None))
    assert "Of 14 comparative claim verdicts judged, 9 are REPRODUCED" in html
    assert "2 more are NOT CHECKABLE" in html and "Of 16" not in html


def test_landing_page_says_when_the_gate_fails_and_the_reference_differs():
    check = dict(CHECK, exit_code=1)
    ref = {"comparable": True, "match": False, "class": "DIFFERENT", "differences": [1, 2]}
    html = _html(SR.landing_page("Title\n=====\n", check, ref))
    assert "The gate FAILS" in html and "DIFFERENT against reference/" in html and "2 difference(s)" in html


def test_markup_in_verdict_text_is_escaped():
    v = _verdict("torque_rms*`|", "tri_angle", "reproduced")
    rst = SR.landing_page("T\n=\n", dict(CHECK, verdicts=[v]), None)
    assert "torque_rms*`|" in _html(rst) and "tri_angle" in _html(rst)


def test_every_paper_figure_has_a_template_with_the_paper_caption():
    paper = (
        (ROOT.parent / "shared" / "paper" / "afhsm-paper.md").read_text() if (ROOT.parent / "shared").is_dir() else ""
    )
    for k in range(1, 23):
        text = (TEMPLATES / f"fig{k:02d}.rst").read_text()
        assert text.strip(), k
        if paper and k > 2:
            cap = text.split('"')[1]
            assert cap.split(",")[0] in paper, (k, cap)
        _html(text)


def test_scenario_caption_has_paper_caption_agreement_and_related_verdicts():
    spec = figure_specs("triangle", 3)[4]  # Fig 7, error x
    assert spec.number == 7
    rst = SR.scenario_caption(spec, "The paper's caption: X.", "Disagrees with the paper: ...", CHECK["verdicts"])
    html = _html(rst)
    assert "Figure 7." in html and "The paper's caption: X." in html
    assert "Disagrees with the paper" in html
    assert "errors-position: NOT REPRODUCED" in html and "torque-rms" not in html


def test_missing_or_empty_template_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="fig07.rst"):
        SR._paper_caption(tmp_path, 7, "error")
    (tmp_path / "fig07.rst").write_text("  \n")
    with pytest.raises(ValueError, match="empty"):
        SR._paper_caption(tmp_path, 7, "error")


def test_every_figure_kind_has_a_plotted_sentence_and_claims():
    for _sc, spec in SR.caption_stems(
        {"scenarios": {"triangle": {"first_figure": 3}, "convex": {"first_figure": 13}, "extra": {}}}
    ):
        assert spec.kind in SR.PLOTTED, spec
        assert (spec.kind, spec.axis) in F.FIGURE_CLAIMS, spec


def test_every_static_caption_is_valid_rst():
    """A stray |x| is an rst substitution reference: Snakemake would print an error into the caption."""
    for path in sorted(TEMPLATES.rglob("*.rst")):
        text = path.read_text().replace("{{ snakemake.wildcards.scenario }}", "triangle")
        assert text.strip(), path
        _html(text)


def test_every_claim_a_figure_names_exists_in_the_claims_file():
    """A renamed claim would otherwise drop silently out of every figure caption."""
    import paper_check

    ids = {c["id"] for c in paper_check.load_claims(ROOT / "paper_check" / "claims.yaml")["claims"]}
    named = {c for claims in F.FIGURE_CLAIMS.values() for c in claims}
    assert named <= ids, sorted(named - ids)
