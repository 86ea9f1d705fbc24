"""The project report as a reader's browser shows it: first screen, height and navigation, in Chromium.

    python benchmarks/measure_report.py results/report.html [--label after] [--shots DIR] [--json PATH]

For each window (800, 1000 and 1400 px wide, 900 px high) at scroll position 0: which of the
first screen's parts (the finding sentence, the reference line, the verdicts by finding, the
fronts thumbnail, the first verdict heading) lie entirely inside the window, with their top and
bottom (px), and the page's total height.  Then the navigation: the contents bar is
``position: sticky`` and stays at the top after a jump; every heading a contents link jumps to
lands below the bar (nothing covered); the figure index has a thumbnail per figure, each linking to
an existing anchor; the long sections are closed ``<details>``; every figure links its PNG (and PDF)
and those files exist.  ``--shots``: a screenshot of each first screen.  Uses Debian's chromium
through Playwright (Playwright's own browser download is not needed).  A script, not a test: the
checks of the same things are tests/test_html.py (templates) and tests/test_pipeline.py (browser).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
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

#: the parts of the first screen: (name, CSS selector, text it must contain or "")
PARTS = (
    ("title", "h1", ""),
    ("finding sentence", "p.finding", ""),
    ("reference line", "div.banner", "Reference"),
    ("verdicts by finding", "table.overview-table", ""),
    ("fronts thumbnail", "a.ov-fronts img", ""),
    ("contents bar", "nav.toc", ""),
    ("verdict heading", "h2#verdicts", ""),
    # the report before the first screen existed: its verdict summary
    ("verdict banner", "div.banner", "comparative claim checks"),
)

SCREEN_JS = """([parts, height]) => {
    const out = {};
    for (const [name, sel, text] of parts) {
        const e = Array.from(document.querySelectorAll(sel))
            .find(x => x.offsetParent !== null && x.textContent.includes(text));
        if (!e) { out[name] = null; continue; }
        const b = e.getBoundingClientRect();
        out[name] = {top: Math.round(b.top), bottom: Math.round(b.bottom),
                     inside: b.top >= 0 && b.bottom <= height && b.height > 0};
    }
    return {scroll: window.scrollY, height: document.documentElement.scrollHeight, parts: out};
}"""

NAV_JS = """() => {
    const nav = document.querySelector('nav.toc');
    const index = Array.from(document.querySelectorAll('nav.figindex a'));
    const figs = Array.from(document.querySelectorAll('figure'));
    return {
        sticky: nav ? getComputedStyle(nav).position : null,
        contents: nav ? Array.from(nav.querySelectorAll('a')).map(a => a.getAttribute('href')) : [],
        index: index.length,
        index_thumbs: index.filter(a => a.querySelector('img')).length,
        index_broken: index.map(a => a.getAttribute('href')).filter(h => !document.getElementById(h.slice(1))),
        details: Array.from(document.querySelectorAll('details.section'))
            .map(d => [d.querySelector('h2') && d.querySelector('h2').id, d.open]),
        totop: document.querySelectorAll('h2 a.totop[href="#top"]').length,
        h2: document.querySelectorAll('h2').length,
        figures: figs.length,
        figure_links: figs.map(f => Array.from(f.querySelectorAll('p.files a')).map(a => a.getAttribute('href'))),
    };
}"""

JUMP_JS = """(anchor) => {
    const nav = document.querySelector('nav.toc'), t = document.getElementById(anchor);
    const n = nav ? nav.getBoundingClientRect() : {top: 0, bottom: 0};
    return {nav_top: Math.round(n.top), nav_bottom: Math.round(n.bottom),
            target_top: Math.round(t.getBoundingClientRect().top), scroll: Math.round(window.scrollY)};
}"""


def _chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        sys.exit("chromium is not installed (apt-get install chromium)")
    return exe


def measure(report: Path, shots: Path | None = None, label: str = "") -> dict:
    from playwright.sync_api import sync_playwright

    out: dict = {"report": str(report), "bytes": report.stat().st_size, "widths": {}}
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=_chromium(), args=ARGS)
        for width in WIDTHS:
            page = browser.new_page(viewport={"width": width, "height": HEIGHT})
            page.goto(report.as_uri(), wait_until="load")
            screen = page.evaluate(SCREEN_JS, [list(PARTS), HEIGHT])
            if shots is not None:
                shots.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(shots / f"first_screen_{label or 'report'}_{width}.png"))
            nav = page.evaluate(NAV_JS)
            # the page with every collapsed section open (what a reader who opens them all scrolls)
            screen["height_open"] = page.evaluate(
                "() => { const d = Array.from(document.querySelectorAll('details.section:not([open])'));"
                " d.forEach(x => x.open = true); const h = document.documentElement.scrollHeight;"
                " d.forEach(x => x.open = false); return h; }"
            )
            jumps = {}
            for href in nav["contents"]:  # a reader clicks each contents link
                anchor = href[1:]
                if href == "#top" or not page.evaluate("(a) => !!document.getElementById(a)", anchor):
                    continue
                page.click(f'nav.toc a[href="{href}"]')
                page.wait_for_timeout(100)
                j = page.evaluate(JUMP_JS, anchor)
                j["covered"] = j["target_top"] < j["nav_bottom"]
                jumps[anchor] = j
            if shots is not None and "figures" in jumps:
                page.evaluate("document.getElementById('figures').scrollIntoView()")
                page.screenshot(path=str(shots / f"figures_{label or 'report'}_{width}.png"))
            out["widths"][width] = {"screen": screen, "nav": nav, "jumps": jumps}
            page.close()
        browser.close()
    base = report.parent
    links = [h for w in out["widths"].values() for f in w["nav"]["figure_links"] for h in f]
    out["missing_files"] = sorted({h for h in links if not (base / h).is_file()})
    return out


def summary(m: dict) -> str:
    lines = [f"{m['report']}: {m['bytes'] / 1e6:.2f} MB"]
    for width, w in m["widths"].items():
        s, nav = w["screen"], w["nav"]
        shown = [k for k, v in s["parts"].items() if v and v["inside"]]
        lines.append(
            f"  {width} px: page {s['height']} px ({s['height'] / HEIGHT:.1f} screens; {s['height_open']} px with "
            f"every section open); first screen: {', '.join(shown)}"
        )
        for k, v in s["parts"].items():
            where = "-" if v is None else f"{v['top']}..{v['bottom']}"
            lines.append(f"      {k}: {where}")
        covered = [a for a, j in w["jumps"].items() if j["covered"]]
        stuck = {j["nav_top"] for j in w["jumps"].values()}
        lines.append(
            f"      contents bar: {nav['sticky']}, {len(nav['contents'])} links, top after jumps {sorted(stuck)}, "
            f"covered targets {covered}; figure index {nav['index']} links ({nav['index_thumbs']} thumbnails, "
            f"broken {nav['index_broken']}); collapsed sections {[d[0] for d in nav['details'] if not d[1]]}; "
            f"back-to-top {nav['totop']} of {nav['h2']} h2; figures {nav['figures']}, "
            f"with file links {sum(bool(f) for f in nav['figure_links'])}"
        )
    lines.append(f"  linked files missing: {m['missing_files']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report", type=Path)
    ap.add_argument("--label", default="")
    ap.add_argument("--shots", type=Path)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    m = measure(args.report.resolve(), args.shots, args.label)
    print(summary(m))
    if args.json:
        args.json.write_text(json.dumps(m, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
