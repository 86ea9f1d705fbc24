"""Measure the landing page of Snakemake's report (``snakemake --report report.html`` or ``.zip``)
in Chromium at window widths of 800, 1000 and 1400 px (height 900).

    python benchmarks/measure_snakemake_report.py report.html [--shots DIR] [--json OUT]

Per width it prints, with the page at scroll 0 after it has drawn itself:

- ``text``: the landing text box (the ``.prose`` element Snakemake fills with the ``report:`` page):
  left edge, width and height, px;
- ``overlap``: how many px of the text box's width lie under the sidebar (``nav``) or left of the
  window (0 = none);
- ``beside``: whether the workflow graph (``#rulegraph``) sits beside the text (their vertical
  extents overlap) rather than below it;
- ``on screen``: the share of the text box's height inside the first window;
- ``lines``: the number of text lines of the first paragraph;
- ``sidebar``: the category names in the order the sidebar lists them.

A screenshot per width goes to ``--shots`` (default: next to the report).  Chromium: Debian's
``/usr/bin/chromium`` (or ``$CHROMIUM``) through the ``playwright`` package.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import zipfile
from pathlib import Path

WIDTHS = (800, 1000, 1400)
HEIGHT = 900
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

MEASURE = """() => {
  const r = e => e ? e.getBoundingClientRect() : null;
  const nav = document.querySelector('nav'), prose = document.querySelector('.prose'),
        graph = document.querySelector('#rulegraph');
  const t = r(prose), n = r(nav), g = r(graph);
  const hidden = t ? Math.max(0, Math.min(t.right, Math.max(n ? n.right : 0, 0)) - t.left) : null;
  const p = prose ? prose.querySelector('p') : null;
  let lines = null;
  if (p) {
    const lh = parseFloat(getComputedStyle(p).lineHeight);
    lines = Math.round(p.getBoundingClientRect().height / lh);
  }
  const li = Array.from(document.querySelectorAll('nav li')).map(e => e.textContent.trim());
  const items = li.slice(li.indexOf('Results') + 1);
  return {
    sidebar_right: n ? Math.round(n.right) : null,
    text_left: t ? Math.round(t.left) : null,
    text_width: t ? Math.round(t.width) : null,
    text_top: t ? Math.round(t.top) : null,
    text_height: t ? Math.round(t.height) : null,
    overlap: hidden === null ? null : Math.round(hidden),
    beside: (t && g) ? (g.top < t.bottom && t.top < g.bottom && g.left >= t.right - 1) : null,
    graph_top: g ? Math.round(g.top) : null,
    on_screen: t ? Math.round(100 * Math.max(0, Math.min(t.bottom, innerHeight) - Math.max(t.top, 0)) / t.height) : null,
    first_paragraph_lines: lines,
    scroll: [scrollX, scrollY, document.querySelector('.overflow-auto') ? document.querySelector('.overflow-auto').scrollTop : 0],
    sidebar: items,
  };
}"""


def report_page(path: Path, tmp: Path) -> Path:
    """The report's own HTML page (a .zip is unpacked into ``tmp``)."""
    if path.suffix != ".zip":
        return path
    with zipfile.ZipFile(path) as z:
        (name,) = [n for n in z.namelist() if n.endswith("report.html") and "/data/" not in n]
        z.extractall(tmp)
    return tmp / name


def measure(page_path: Path, shots: Path) -> dict:
    from playwright.sync_api import sync_playwright

    exe = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    out = {}
    shots.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=ARGS)
        for width in WIDTHS:
            page = browser.new_page(viewport={"width": width, "height": HEIGHT})
            page.goto(page_path.as_uri(), wait_until="load")
            page.wait_for_selector(".prose", timeout=20000)
            page.wait_for_timeout(1500)  # the workflow graph (vega) draws after the text
            out[width] = page.evaluate(MEASURE)
            page.screenshot(path=str(shots / f"snakemake_report_{width}.png"))
            if width == WIDTHS[1]:  # the Figures category: its subcategories, in the sidebar's order
                page.locator("nav li", has_text="Figures").first.click()
                page.wait_for_timeout(500)
                out["figures"] = [
                    t
                    for t in page.evaluate(
                        "Array.from(document.querySelectorAll('nav li')).map(e => e.textContent.trim())"
                    )
                    if t
                ]
                out["figures_open"] = page.evaluate(MEASURE)  # the wider sidebar of a category
                page.screenshot(path=str(shots / "snakemake_report_figures.png"))
            page.close()
        browser.close()
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("report", type=Path, help="report.html or report.zip of `snakemake --report`")
    ap.add_argument("--shots", type=Path, help="folder for the screenshots (default: next to the report)")
    ap.add_argument("--json", type=Path, help="write the measurements here as JSON")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        found = measure(report_page(args.report, Path(tmp)), args.shots or args.report.parent)
    print("width  text left  text width  overlap  beside graph  on screen  1st para lines")
    for width in WIDTHS:
        m = found[width]
        print(
            f"{width:5d}  {m['text_left']:9}  {m['text_width']:10}  {m['overlap']:7}  {str(m['beside']):12}  "
            f"{m['on_screen']:8}%  {m['first_paragraph_lines']}"
        )
    print("sidebar:", " | ".join(found[WIDTHS[0]]["sidebar"]))
    f = found["figures_open"]
    print(
        f"{WIDTHS[1]} px, Figures opened (sidebar to {f['sidebar_right']} px): text left {f['text_left']}, "
        f"width {f['text_width']}, overlap {f['overlap']}"
    )
    print("Figures:", " | ".join(found.get("figures", [])))
    if args.json:
        args.json.write_text(json.dumps(found, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
