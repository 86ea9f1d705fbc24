"""README and docs/ stay navigable: every relative link and every ``#anchor`` in README.md,
docs/*.md and config/README.md resolves, README stays a map of at most 150 lines, and every
page of docs/ is listed in its index.

A link resolves when its file (or folder) exists, relative to the page that holds it; an
anchor when the target page has a heading whose GitHub slug it is, or an explicit
``<a id="...">``.  Links inside code (fenced blocks, inline code spans) are text, not links.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: most lines README may have: it is a map, the rest lives in docs/
README_MAX_LINES = 150

_FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.S | re.M)
_CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1", re.S)
#: an inline link or image: [text](target) or [text](target "title")
_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_HEADING = re.compile(r"^#{1,6}[ \t]+(.+?)[ \t]*#*[ \t]*$", re.M)
_EXPLICIT_ID = re.compile(r"<a\s+(?:[^>]*\s)?(?:id|name)\s*=\s*[\"']([^\"']+)[\"']", re.I)
_EXTERNAL = re.compile(r"^[a-z][a-z0-9+.-]*:", re.I)  # http:, https:, mailto:, ...


def _without_code(text: str) -> str:
    """``text`` with fenced blocks and inline code spans blanked (line numbers kept)."""
    text = _FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    return _CODE_SPAN.sub(lambda m: " " * len(m.group(0)), text)


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: its text (links to their text, code without backticks),
    lower case, every character but letters, digits, ``_``, ``-`` and space dropped, spaces as ``-``."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    text = re.sub(r"<[^>]+>", "", text).replace("`", "").strip().lower()
    return "".join(ch for ch in text if ch.isalnum() or ch in "_- ").replace(" ", "-")


def anchors(path: Path) -> set[str]:
    """Every anchor of a Markdown page: its headings' slugs (a repeated one as ``slug-1``, ...)
    and its explicit ``<a id=...>`` / ``<a name=...>``."""
    text = path.read_text(encoding="utf-8")
    found: set[str] = set(_EXPLICIT_ID.findall(text))
    seen: dict[str, int] = {}
    for heading in _HEADING.findall(_FENCE.sub("", text)):
        s = slug(heading)
        n = seen.get(s, 0)
        found.add(s if n == 0 else f"{s}-{n}")
        seen[s] = n + 1
    return found


def broken_links(pages) -> list[str]:
    """``page:line: target (why)`` for every relative link or anchor of ``pages`` that does not resolve."""
    problems = []
    for page in map(Path, pages):
        text = _without_code(page.read_text(encoding="utf-8"))
        for m in _LINK.finditer(text):
            target = m.group(1)
            if _EXTERNAL.match(target):
                continue
            line = text.count("\n", 0, m.start()) + 1
            where = f"{page}:{line}: {target}"
            rel, _, anchor = target.partition("#")
            dest = (page.parent / rel).resolve() if rel else page.resolve()
            if not dest.exists():
                problems.append(f"{where} (no file {dest})")
                continue
            if anchor:
                if dest.is_dir() or dest.suffix.lower() != ".md":
                    problems.append(f"{where} (an anchor into {dest.name}, which is not a Markdown page)")
                elif anchor not in anchors(dest):
                    problems.append(f"{where} (no heading or <a id> '{anchor}' in {dest.name})")
    return problems


def pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "config" / "README.md"]


def test_every_link_and_anchor_of_readme_and_docs_resolves():
    assert (ROOT / "docs").is_dir()
    problems = broken_links(pages())
    assert not problems, "\n".join(problems)


def test_readme_is_a_map_of_at_most_150_lines():
    n = len((ROOT / "README.md").read_text(encoding="utf-8").splitlines())
    assert n <= README_MAX_LINES, f"README.md has {n} lines (at most {README_MAX_LINES}): move the text to docs/"


def test_every_docs_page_is_in_the_index():
    index = (ROOT / "docs" / "README.md").read_text(encoding="utf-8")
    linked = {Path(t.partition("#")[0]).name for t in _LINK.findall(_without_code(index))}
    missing = [p.name for p in sorted((ROOT / "docs").glob("*.md")) if p.name != "README.md" and p.name not in linked]
    assert not missing, f"docs/README.md does not list {missing}"


def test_the_checker_reports_a_broken_link_and_a_broken_anchor(tmp_path):
    """The checker can fail: a page with a link to a missing file and an anchor no heading has is
    reported, line by line, while a good link, a good anchor (heading or <a id>), a link in code
    and an external link are not."""
    (tmp_path / "b.md").write_text(
        "# Title\n\n## Same numbers on every machine\n\n## Refreshing `reference/`\n\n"
        '<a id="explicit-place"></a>\n\n## Title\n',
        encoding="utf-8",
    )
    (tmp_path / "a.md").write_text(
        "# Page\n\n"
        "A [good link](b.md), [good anchor](b.md#same-numbers-on-every-machine), [code in a heading](b.md#refreshing-reference),\n"
        "[explicit](b.md#explicit-place), [repeated heading](b.md#title-1), [here](#page), [web](https://example.org/x.md).\n"
        "A [broken link](missing.md) and a [broken anchor](b.md#no-such-heading).\n"
        "`[in code](nowhere.md)`\n\n```\n[in a fence](nowhere.md)\n```\n",
        encoding="utf-8",
    )
    problems = broken_links([tmp_path / "a.md"])
    assert len(problems) == 2, problems
    assert problems[0].startswith(f"{tmp_path / 'a.md'}:5: missing.md (no file"), problems
    assert problems[1].startswith(f"{tmp_path / 'a.md'}:5: b.md#no-such-heading (no heading"), problems


def test_github_slugs():
    assert slug("Quick start (Python 3.11, fresh machine)") == "quick-start-python-311-fresh-machine"
    assert slug("What decides each verdict (multiverse)") == "what-decides-each-verdict-multiverse"
    assert slug("Refreshing `reference/`") == "refreshing-reference"
    assert slug("Landed on 2026-12-24") == "landed-on-2026-12-24"
    assert slug("The `made_by` record") == "the-made_by-record"
