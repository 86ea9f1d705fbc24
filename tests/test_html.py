"""The HTML layer (afhsm.render.html): templates as package data, one environment with autoescape,
one table builder, one stylesheet; no Python module builds markup."""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

import paper_check
from afhsm.render import html as H
from afhsm.report import page as R
from afhsm.study.summary import html as T

from .test_paper_check import CONFIG, mark, shipped_claims, tv_theta_worse

ROOT = Path(__file__).resolve().parents[1]
TEMPLATES = ROOT / "src" / "afhsm" / "render" / "html" / "templates"
SOURCES = sorted([*(ROOT / "src" / "afhsm").rglob("*.py"), *(ROOT / "paper_check").rglob("*.py")])


def test_no_module_builds_markup_or_escapes_by_hand():
    """Every tag is a template's: no f-string starts with a tag, no table is written in Python,
    the standard library's escaping is imported nowhere (Jinja's autoescape is the one path)."""
    for p in SOURCES:
        text = p.read_text()
        assert not re.search(r"""\bf["']<""", text), p
        assert "<table" not in text and "<tr>" not in text and "<td" not in text, p
        tree = ast.parse(text)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                assert "html" not in [a.name for a in node.names], p
            elif isinstance(node, ast.ImportFrom) and not node.level:
                assert node.module not in ("html", "markupsafe"), p


def test_the_table_macro_is_the_one_table_builder():
    tables = {p.name for p in TEMPLATES.glob("*.j2") if "<table" in p.read_text()}
    assert tables == {"macros.html.j2"}
    # every template that draws a table draws it with the macro
    for p in TEMPLATES.glob("*.html.j2"):
        if "table(" in p.read_text() and p.name != "macros.html.j2":
            assert 'from "macros.html.j2" import table' in p.read_text(), p.name


def test_one_stylesheet_defines_every_status_colour_once():
    css = H.stylesheet()
    assert not re.search(r"\{[{%#]", css), "the stylesheet is included as a template: no Jinja markup in it"
    for cls in {*H.STATUS_CLASS.values(), "mixed"}:
        assert len(re.findall(rf"\.{cls}\{{background:#[0-9a-f]{{6}}\}}", css)) == 1, cls
    assert not list(TEMPLATES.rglob("*.css"))[1:], "one stylesheet"
    # colours live in the stylesheet only: no template writes a style attribute, and neither do the
    # modules that wrote HTML before the templates
    writers = ["study/multiverse/figures.py", "study/estimator/figures.py", "study/summary/html.py"]
    report = sorted((ROOT / "src" / "afhsm" / "report").glob("*.py"))  # the package of the report
    assert len(report) > 1, report
    for p in [
        *TEMPLATES.glob("*.j2"),
        *report,
        *(ROOT / "src" / "afhsm" / w for w in writers),
        ROOT / "paper_check" / "render.py",
    ]:
        assert not re.search(r"\bstyle=", p.read_text()), p


def _verdicts():
    doc = mark(shipped_claims(), "smoothness", {"convex": "not_reproduced"}, reason="a <b> & c | d")
    return paper_check.evaluate(tv_theta_worse("convex"), doc, yaml.safe_load(CONFIG.read_text()))


def test_the_verdict_tables_escape_every_value_and_show_every_row():
    verdicts = _verdicts()
    page = H.render("verdicts.html.j2", verdicts=R.verdicts_section({"verdicts": verdicts}))
    assert "a &lt;b&gt; &amp; c | d" in page and "<b> &" not in page
    full = page.split('<table class="paper-check">')[1].split("</table>")[0]
    assert full.count("<tr>") == len(verdicts) + 1  # the header and one row per verdict
    assert full.startswith("<caption>Paper claims: claims: ")
    claims = page.split('<table class="headline">')[1].split("</table>")[0]
    assert claims.count("<tr>") == 1 + sum(v["kind"] == "claim" for v in verdicts)
    # each status cell carries its status's class
    for v in verdicts:
        if v["kind"] == "claim":
            assert f'<td class="{H.STATUS_CLASS[v["status"]]}"><b>{v["label"]}' in claims


def test_the_text_version_names_each_figure_and_embeds_none(tmp_path):
    from PIL import Image

    Image.new("RGB", (4, 3), "white").save(tmp_path / "f.png")
    tpl = H.environment().from_string(
        '{% from "macros.html.j2" import figure with context %}{% call figure(f, id="x") %}cap{% endcall %}'
    )
    f = {"path": tmp_path / "f.png", "alt": "f.png"}
    assert '<figure id="x"><img alt="f.png" src="data:image/png;base64,' in tpl.render(f=f, images=True)
    lean = tpl.render(f=f, images=False)
    assert "<img" not in lean and "[figure f.png: under Figures in this report" in lean


def test_summary_table_command_writes_the_reports_table(tmp_path):
    from afhsm.physics.metrics import METRIC_NAMES

    csv = tmp_path / "summary.csv"
    csv.write_text(
        ",".join(["scenario", "controller", *METRIC_NAMES])
        + "\n"
        + ",".join(["tri<angle", "sm", *("0.123456789" for _ in METRIC_NAMES)])
        + "\n"
    )
    assert T.main(["--summary", str(csv), "--out", str(tmp_path / "s.html")]) == 0
    page = (tmp_path / "s.html").read_text()
    assert page.startswith('<div class="scroll"><table class="summary">')
    assert "<td>tri&lt;angle</td><td>sm</td><td>123.5</td>" in page  # rmse_x, 0.123 m shown in mm
    assert page.count("<th>") == 2 + len(T.SUMMARY_COLUMNS)


def test_the_wheel_carries_every_template(tmp_path):
    """The templates are package data: an installed (not editable) package renders."""
    pytest.importorskip("hatchling")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    (wheel,) = tmp_path.glob("afhsm-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = {f"afhsm/render/html/templates/{p.name}" for p in TEMPLATES.iterdir() if p.is_file()}
    shipped.add("afhsm/render/templates/afhsm.mplstyle")  # the one matplotlib style (afhsm.render.style)
    assert shipped and shipped <= names, sorted(shipped - names)


# --- the first screen and the navigation: a report a reviewer can read in five minutes

REFERENCE = ROOT / "reference"
#: the long sections, collapsed (<details>): one self-contained file, not a multi-page site
LONG_SECTIONS = ("robustness", "multiverse", "assumptions", "errata", "provenance")


def _png(path: Path, size=(60, 40)) -> Path:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", size, "white").save(path)
    return path


def _page_template() -> str:
    return (TEMPLATES / "report.html.j2").read_text()


def test_the_contents_bar_is_sticky_and_every_link_lands_on_an_anchor():
    """A sticky contents bar (in the flow, so it covers no text at rest; anchors land below it)
    that links every section of the report, and a back-to-top link in every section heading."""
    css = H.stylesheet()
    bar = re.search(r"nav\.toc\{([^}]*)\}", css)
    assert bar and "position:sticky" in bar.group(1) and "top:0" in bar.group(1), "a sticky contents bar"
    assert re.search(r"\[id\]\{scroll-margin-top:[0-9.]+em\}", css), "anchors land below the bar"
    page = _page_template()
    assert '<nav class="toc"' in page and page.index('<nav class="toc"') < page.index("<h1")
    ids = set(re.findall(r'\bid="([a-z0-9-]+)"', "".join(p.read_text() for p in TEMPLATES.glob("*.j2"))))
    anchors = [a for a, _ in R.NAV]
    assert {"verdicts", "fronts", "figures", *LONG_SECTIONS} <= set(anchors)
    assert set(anchors) <= ids, sorted(set(anchors) - ids)
    assert '<body id="top">' in page
    # every section heading of the page has its back-to-top link
    heads = re.findall(r"<h2 id=[^>]*>.*?</h2>", page)
    assert len(heads) >= 8 and all('<a class="totop" href="#top">' in h for h in heads), heads


def test_the_long_sections_are_collapsed_details():
    """Robustness, multiverse, assumptions, errata and provenance are each one closed <details>
    whose summary is the section heading; nothing of a later section is inside it."""
    page = _page_template()
    for anchor in LONG_SECTIONS:
        opening = f'<details class="section"><summary><h2 id="{anchor}">'
        assert opening in page, anchor
        body = page[page.index(opening) + len(opening) :]
        body = body[body.index("</summary>") :]
        # the section closes before the next section heading opens
        end = body.index("</details>\n<")
        nxt = [body.find(m) for m in ("<h2 ", '<details class="section">') if body.find(m) >= 0]
        assert not nxt or end < min(nxt), (anchor, body[: end + 20][-200:])
        # its inner <details> (if any) are balanced inside it
        inner = body[:end]
        assert inner.count("<details") == inner.count("</details>"), anchor


def _figure_run(tmp_path):
    """Tiny PNG (and PDF) files of every figure of both paper scenarios and Figs 1-2."""
    from afhsm.study.paper.figures import figure_specs

    figdir = tmp_path / "figures"
    for sc, first in (("triangle", 3), ("convex", 13)):
        for spec in figure_specs(sc, first):
            _png(figdir / f"{spec.stem}.png")
            (figdir / f"{spec.stem}.pdf").write_bytes(b"%PDF-1.4\n")
    for k in (1, 2):
        _png(figdir / f"fig0{k}.png")
    cfg = {"scenarios": {"triangle": {"first_figure": 3}, "convex": {"first_figure": 13}}}
    return cfg, figdir


def test_the_figure_index_has_22_thumbnails_linking_to_existing_figures(tmp_path):
    cfg, figdir = _figure_run(tmp_path)
    data = R.figures_section(cfg, figdir, {}, None)
    html = H.render("figures.html.j2", figures=data, images=True)
    index = html.split('<nav class="figindex"', 1)[1].split("</nav>", 1)[0]
    links = re.findall(
        r'<a href="#(fig\d\d)"><img class="thumb" alt="" src="data:image/png;base64,[^"]+"><span>Fig (\d+)</span></a>',
        index,
    )
    assert [a for a, _ in links] == [f"fig{n:02d}" for n in range(1, 23)]
    assert [int(n) for _, n in links] == list(range(1, 23))
    ids = set(re.findall(r'<figure id="([^"]+)"', html))
    assert {a for a, _ in links} <= ids
    # the index comes before the first figure; the additions are linked by name
    assert html.index('<nav class="figindex"') < html.index("<figure")
    assert '<a href="#triangle_wheel_torques">' in html and '<a href="#convex_wheel_torques">' in html
    # a thumbnail is a small copy, not the figure again
    big = _png(tmp_path / "big.png", (1500, 1000))
    assert len(H.thumb_uri(big)) < len(H.data_uri(big)) or len(H.thumb_uri(big)) < 4000
    # the text version: the index is text links only
    lean = H.render("figures.html.j2", figures=data, images=False)
    assert "<img" not in lean and lean.count('<a href="#fig') >= 22


def test_every_figure_links_its_full_size_png_and_pdf(tmp_path):
    """Each figure of the report links its PNG and PDF relative to the page (results/report.html ->
    ../figures/...), beside the embedded image; the text version links none."""
    cfg, figdir = _figure_run(tmp_path)
    out_dir = tmp_path / "results"
    out_dir.mkdir()
    data = R.figures_section(cfg, figdir, {}, None)
    html = H.render("figures.html.j2", figures=data, images=True, out_dir=out_dir)
    figures = re.findall(r"<figure id=\"([^\"]+)\">(.*?)</figure>", html, re.S)
    assert len(figures) == 2 + 2 * 11  # Figs 1-22 and the two wheel-torque additions
    for fid, body in figures:
        assert 'src="data:image/png;base64,' in body, fid  # still embedded
        links = dict((label, href) for href, label in re.findall(r'<a href="([^"]+)">(PNG|PDF)</a>', body))
        assert links.get("PNG") == f"../figures/{fid}.png", (fid, links)
        assert (out_dir / links["PNG"]).is_file()
        if fid in ("fig01", "fig02"):  # no PDF written here: no link to one
            assert "PDF" not in links
        else:
            assert links.get("PDF") == f"../figures/{fid}.pdf" and (out_dir / links["PDF"]).is_file()
    lean = H.render("figures.html.j2", figures=data, images=False, out_dir=out_dir)
    assert 'class="files"' not in lean


def _first_screen(tmp_path, check: dict) -> str:
    from afhsm.study.multiverse.finding import finding_numbers, finding_sentence, read_rows

    rows = read_rows(REFERENCE)
    fronts = {"figures": [{"image": {"path": _png(tmp_path / "fronts_triangle.png"), "alt": "f"}, "name": "triangle"}]}
    context = {
        "finding": {"sentence": finding_sentence(rows), "numbers": finding_numbers(rows)},
        "overview": R.overview(check, ["triangle", "convex"]),
        "reference": {"kind": "EXACT", "n_figures": 44, "target": "generic"},
        "fronts": fronts,
        "images": True,
    }
    # the first screen as report.html.j2 includes it
    names = re.findall(r'\{% include "([a-z_]+\.html\.j2)" %\}', _page_template().split("<h2", 1)[0])
    assert names == ["finding.html.j2", "reference.html.j2", "overview.html.j2"], names
    return "".join(H.render(n, **context) for n in names)


def _text(html: str) -> str:
    from html import unescape

    return unescape(
        re.sub(r"\s+", " ", re.sub(r"<br>|<[^>]+>", lambda m: " " if m.group(0) == "<br>" else "", html)).strip()
    )


def _least_margin(check: dict, claim: str) -> str:
    """The first screen's margin cell of a claim whose scenarios all fail: the smallest of their
    margins (the one nearest a reproduction), with its metric, recomputed from the verdicts."""
    v = min((v for v in check["verdicts"] if v["claim"] == claim), key=lambda v: v["margin"])
    return f"margin {v['margin']:.3g} ({v['margin_metric']})"


def test_the_first_screen_says_the_finding_then_the_verdicts_by_finding_and_the_fronts(tmp_path):
    """The page opens with the finding sentence (the one README's finding opens with: one function
    writes both), the reference class in one line, the verdicts grouped by finding with their
    ratios per scenario (fair rule and at SM's γ), and a thumbnail of the fronts linking to them."""
    from afhsm.report import readme_tables

    check = json.loads((REFERENCE / "paper_check.json").read_text())
    html = _first_screen(tmp_path, check)
    page = _page_template()
    assert page.index('{% include "overview.html.j2" %}') < page.index('<h2 id="verdicts">')
    sentence = _text(html.split('<p class="finding">', 1)[1].split("</b>", 1)[0])
    assert sentence.startswith("AFHSM does not beat sliding-mode control on every count")
    # README's finding opens with the same sentence, from the same function
    assert readme_tables.finding_sentence(REFERENCE) == f"* **{sentence}**"
    readme = (ROOT / "README.md").read_text()
    assert f"<!-- afhsm:finding-sentence -->\n* **{sentence}**\n" in readme
    assert html.index('class="finding"') < html.index('class="banner') < html.index('class="overview-table"')
    table = html.split('<table class="overview-table">', 1)[1].split("</table>", 1)[0]
    rows = table.split("<tr>")[2:]
    assert len(rows) == 4  # position, heading, bound errors; the effort claims as one finding
    effort = next(r for r in rows if "torque-rms, torque-peak, energy, smoothness" in r)
    assert effort.count('<td class="good"><b>REPRODUCED, 4 of 4</b><br><small>') == 2
    assert "0.219–0.653" in effort and "NOT REPRODUCED, 0 of 4" in effort  # ratios; at SM's γ
    position = next(r for r in rows if "errors-position" in r)
    # the reference's verdicts carry paper_check's margins: the least favourable ratio and its metric
    assert f"<b>NOT REPRODUCED</b><br><small>{_least_margin(check, 'errors-position')}</small>" in position
    # a verdicts JSON without them (an older paper_check) falls back to each scenario's ratio range
    for key in ("findings", "counts_findings", "counts_findings_practical"):
        check.pop(key, None)
    # the triangle's range of AFHSM/SM over the claim's metrics, recomputed from the verdict's values
    tri = next(v for v in check["verdicts"] if v["claim"] == "errors-position" and v["scenario"] == "triangle")
    ratios = [m["values"]["afhsm"] / m["values"]["sm"] for m in tri["metrics"]]
    ratio_range = f"{min(ratios):.3g}–{max(ratios):.3g}"
    for v in check["verdicts"]:
        for key in ("margin", "margin_metric", "practical_status", "finding"):
            v.pop(key, None)
    older = _first_screen(tmp_path / "older", check).split('<table class="overview-table">', 1)[1]
    position = next(r for r in older.split("</table>", 1)[0].split("<tr>")[2:] if "errors-position" in r)
    assert f"<b>NOT REPRODUCED</b><br><small>{ratio_range}</small>" in position
    assert "Not checkable: heading-overshoot" in _text(html)
    assert re.search(r'<a class="ov-fronts" href="#fronts"><img class="thumb" alt="fronts, triangle" src="data:', html)


def test_the_first_screen_uses_paper_checks_findings_and_margins_when_it_has_them(tmp_path):
    """With ``findings`` (members by finding) and per-verdict ``margin`` / ``practical_status``
    (paper_check's practical band), the summary groups by them and prints the margins."""
    check = json.loads((REFERENCE / "paper_check.json").read_text())
    for v in check["verdicts"]:
        if v["kind"] == "claim" and v["metrics"]:
            v["margin"] = max(m["ratio"] for m in v["metrics"])
            v["margin_metric"] = max(v["metrics"], key=lambda m: m["ratio"])["metric"]
            v["practical_status"] = "equivalent" if v["claim"] == "errors-heading" else v["status"]
    check["findings"] = [
        {"id": "errors", "sentence": "AFHSM tracks closer (position and heading).", "members": [
            {"claim": c, "scenario": s} for c in ("errors-position", "errors-heading") for s in ("triangle", "convex")]},
        {"id": "effort", "sentence": "AFHSM needs less control effort than SM (lower torques); one mechanism.",
         "members": [{"claim": c, "scenario": "triangle"} for c in ("torque-rms", "torque-peak", "energy", "smoothness")]},
    ]  # fmt: skip
    html = _first_screen(tmp_path, check)
    table = html.split('<table class="overview-table">', 1)[1].split("</table>", 1)[0]
    rows = table.split("<tr>")[2:]
    titles = [_text(r.split("</td>", 1)[0]) for r in rows]
    assert titles[:2] == [
        "AFHSM tracks closer errors-position, errors-heading",
        "AFHSM needs less control effort than SM torque-rms, torque-peak, energy, smoothness",
    ]
    assert "errors-bound" in titles[2]  # a claim of no finding keeps a row of its own
    assert "margins " in rows[1] and "NOT REPRODUCED, 0 of 2; practically 1 equivalent" in rows[0]
    assert "its margin, the least favourable AFHSM/SM ratio" in html
    bound = rows[2]
    assert _least_margin(check, "errors-bound") in bound
