"""The HTML layer (afhsm.render.html): templates as package data, one environment with autoescape,
one table builder, one stylesheet; no Python module builds markup."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

import paper_check
from afhsm.render import html as H
from afhsm.render import report as R
from afhsm.render import tables as T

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
    writers = ["render/report.py", "render/multiverse_report.py", "render/estimator_report.py", "render/tables.py"]
    for p in [
        *TEMPLATES.glob("*.j2"),
        *(ROOT / "src" / "afhsm" / w for w in writers),
        ROOT / "paper_check" / "render.py",
    ]:
        assert not re.search(r"\bstyle=", p.read_text()), p


def _verdicts():
    doc = mark(shipped_claims(), "smoothness", {"convex": "not_reproduced"}, reason="a <b> & c | d")
    return paper_check.evaluate(tv_theta_worse("convex"), doc, yaml.safe_load(CONFIG.read_text()))


def test_the_verdict_tables_escape_every_value_and_show_every_row():
    verdicts = _verdicts()
    page = H.render("verdicts.html.j2", verdicts=R._verdicts({"verdicts": verdicts}))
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
    from afhsm.metrics import METRIC_NAMES

    csv = tmp_path / "summary.csv"
    csv.write_text(
        ",".join(["scenario", "controller", *METRIC_NAMES])
        + "\n"
        + ",".join(["tri<angle", "sm", *("0.123456789" for _ in METRIC_NAMES)])
        + "\n"
    )
    assert T.main(["--csv", str(csv), "--out", str(tmp_path / "s.html")]) == 0
    page = (tmp_path / "s.html").read_text()
    assert page.startswith('<div class="scroll"><table class="summary">')
    assert "<td>tri&lt;angle</td><td>sm</td><td>0.1235</td>" in page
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
