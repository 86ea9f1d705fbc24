"""The run-dependent texts of Snakemake's report (afhsm.report.snakemake): valid rst, the
verdicts as paper_check recorded them, one caption per figure with the paper's caption."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from docutils.core import publish_parts

from afhsm.report import snakemake as SR
from afhsm.study.paper import figures as F
from afhsm.study.paper.figures import figure_specs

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
    # the consistent checks only counted, the others named (test_the_consistency_sentence_...)
    assert "1 consistent; 0 inconsistent; 0 not exercised." in text and "bounded-position" not in text
    assert "evidence: 1 Verdicts; the full study: 9 Project report" in text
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


def test_the_consistency_sentence_names_only_the_checks_not_exercised():
    """The verdicts of the reference run: 8 consistent, 2 not exercised (torque-saturation in both
    scenarios).  The sentence used to list all five checks after "2 not exercised:"."""
    cons = [
        _verdict(claim, sc, "consistent", kind="consistency")
        for claim in ("bounded-position", "bounded-heading", "torque-saturation-active", "bounded-position-saturated")
        for sc in ("triangle", "convex")
    ]
    cons += [
        dict(_verdict("torque-saturation", sc, "consistent", kind="consistency"), status="not_exercised")
        for sc in ("triangle", "convex")
    ]
    counts = {"consistent": 8, "inconsistent": 0, "not_exercised": 2}
    check = dict(CHECK, consistency_counts=counts, verdicts=CHECK["verdicts"][:2] + cons)
    text = re.sub(r"<[^>]+>", "", _html(SR.landing_page("T\n=\n", check, None)))
    sentence = "8 consistent; 0 inconsistent; 2 not exercised: torque-saturation (triangle, convex)."
    assert sentence in text
    for name in ("bounded-position", "bounded-heading", "torque-saturation-active"):
        assert name not in text, name
    # an inconsistent check is named too, with its scenario
    cons[0]["status"] = "inconsistent"
    counts = {"consistent": 7, "inconsistent": 1, "not_exercised": 2}
    assert SR.consistency_sentence(counts, cons) == (
        "Consistency checks (limits, not claims): 7 consistent; 1 inconsistent: bounded-position (triangle); "
        "2 not exercised: torque-saturation (triangle, convex)."
    )


def test_the_stylesheet_is_in_the_landing_page_as_valid_rst():
    """workflow/report/snakemake_report.css, embedded by write_all: the landing page aligned to the top
    left of its box (not under the sidebar) and the graph below the text (not a narrow column)."""
    css = (TEMPLATES / SR.STYLESHEET).read_text()
    assert "justify-content:flex-start" in css and "flex-direction:column" in css
    html = _html(SR.landing_page((TEMPLATES / "workflow.rst").read_text(), CHECK, None, css))
    style = re.search(r"<style>(.*?)</style>", html, re.S).group(1)
    assert "div.grow.flex.items-center.justify-center.h-screen.overflow-auto{" in style
    assert "flex-direction:column" in style and "/*" not in style
    assert "<style>" not in _html(SR.landing_page("T\n=\n", CHECK, None))


def _report_calls() -> list[tuple[str, dict]]:
    """(rule file, {argument: source text}) of every report(...) / report_file(...) call of workflow/rules."""
    calls = []
    for path in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        text = path.read_text()
        for m in re.finditer(r"\breport(?:_file)?\(\s*\n", text):
            depth, i = 1, m.end()
            while depth:
                depth += {"(": 1, ")": -1}.get(text[i], 0)
                i += 1
            body = text[m.end() : i - 1]
            args = dict(re.findall(r"^\s*(category|subcategory)=(.+?),?\s*$", body, re.M))
            calls.append((path.name, args))
    return calls


def test_every_report_category_is_one_of_the_reading_order_and_they_sort_so():
    """Snakemake's sidebar lists the categories by name (localeCompare): "1 Verdicts" first, then in
    the project report's order; before, it was alphabetical, so Verdicts came last."""
    calls = _report_calls()
    assert len(calls) >= 20, calls  # every report() of the rule files is seen
    used = set()
    for name, args in calls:
        assert "category" in args, (name, args)
        cat = args["category"]
        assert cat.startswith('"') and cat.endswith('"'), (name, cat)  # a literal, checkable here
        used.add(cat.strip('"'))
    assert used == set(SR.CATEGORIES), used ^ set(SR.CATEGORIES)
    assert sorted(SR.CATEGORIES) == list(SR.CATEGORIES)
    assert SR.CATEGORIES[0].endswith("Verdicts") and SR.FIGURES.endswith("Figures")
    # every category name starts with its place, one digit: text order is number order
    assert [c.split(" ")[0] for c in SR.CATEGORIES] == [str(k) for k in range(1, len(SR.CATEGORIES) + 1)]


def test_figure_subcategories_and_labels_sort_in_paper_order():
    """Figs 1-2, then Figs 3-12 (scenario 1), Figs 13-22, then the additions; before, the folders ran
    convex, model, triangle, so Fig 13 came before Figs 1-12, and the wheel torques sat in between."""
    from afhsm.config import load_config

    scenarios = load_config(ROOT / "config" / "config.yaml")["scenarios"]
    sub = SR.figure_subcategories(scenarios)
    assert list(sub.values()) == [
        "1 Figs 1-2 (model)",
        "2 Figs 3-12 (triangle)",
        "3 Figs 13-22 (convex)",
        "4 Additions (wheel torques)",
    ]
    assert sorted(sub.values()) == list(sub.values())
    # the rule files name the subcategories through FIGURE_SUBCATEGORIES only
    subs = {args["subcategory"] for _, args in _report_calls() if "subcategory" in args}
    assert subs == {'FIGURE_SUBCATEGORIES["model"]', 'FIGURE_SUBCATEGORIES[scenario if number else "additions"]'}
    # labels: Fig 03 ... Fig 12, the addition after them; sorted as text = paper order
    for sc in ("triangle", "convex"):
        specs = figure_specs(sc, scenarios[sc]["first_figure"])
        labels = [SR.figure_label(s, sc, scenarios) for s in specs]
        assert labels == sorted(labels), labels
        assert labels[0] == f"Fig {scenarios[sc]['first_figure']:02d}" and labels[-1].startswith("after Fig ")
    # eleven scenarios: the places are zero-padded so that "02" sorts before "10"
    many = {f"s{k}": {"first_figure": 3 + 10 * k} for k in range(11)}
    names = list(SR.figure_subcategories(many).values())
    assert names == sorted(names) and names[0].startswith("01 ") and len(names) == 13
    # a scenario without paper numbers: its figures by place
    odd = {"extra": {}}
    assert SR.figure_subcategories(odd)["extra"] == "2 Scenario extra"
    assert SR.figure_label(figure_specs("extra", None)[0], "extra", odd) == "extra 01"


def test_scenario_places_sort_in_paper_order():
    """The fronts and estimator results of each scenario: scenario 1 (triangle) before scenario 2
    (convex); before, their label was the bare name, so convex came first."""
    from afhsm.config import load_config

    scenarios = load_config(ROOT / "config" / "config.yaml")["scenarios"]
    places = SR.scenario_places(scenarios)
    assert places == {"triangle": "scenario 1 (triangle)", "convex": "scenario 2 (convex)"}
    many = {f"s{k}": {"first_figure": 3 + 10 * k} for k in range(11)}
    labels = list(SR.scenario_places(many).values())
    assert labels == sorted(labels) and labels[0] == "scenario 01 (s0)"
    for name in ("tables.smk", "estimator.smk"):
        assert "SCENARIO_PLACES[wildcards.scenario]" in (ROOT / "workflow" / "rules" / name).read_text(), name
