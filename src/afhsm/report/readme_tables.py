"""The generated tables of README.md and docs/*.md, from a finished run (or from ``reference/``).

    afhsm docs update --results reference            # rewrite the tables of README.md and docs/*.md
    afhsm docs update --results reference --check    # exit 1 when any of them differs
    afhsm docs update --results reference --readme docs/findings.md --check   # one file (or several)

Each table lives between ``<!-- afhsm:NAME -->`` and ``<!-- /afhsm:NAME -->`` (each
marker on a line of its own) in one of the Markdown files and is rewritten from the
run's files, so that the docs never quote a number the run they describe does not
have.  The files are those given with ``--readme`` (one or several) and every ``*.md``
of the folders given with ``--docs``; without either, README.md and docs/.  Every table
must have a block in at least one of them, and a block of an unknown name is refused.
``--results`` is a folder laid out like ``results/`` (``tables/``, ``fronts/``,
``multiverse/``): ``results`` after a default run, or ``reference`` (the committed
default run; the test suite checks README and docs/ against it).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from ..plumbing._cli import command
from ..plumbing.rules import GAIN_RULES
from ..plumbing.tables_io import read_keyed_rows, read_text

__all__ = ["TABLES", "tables", "blocks", "rewrite", "rewrite_files", "markdown_files", "main"]

#: rules in the order README and docs/ show them, and their names (afhsm.plumbing.rules)
RULE_ORDER = tuple(GAIN_RULES)
RULE_NAMES = {name: r.label for name, r in GAIN_RULES.items()}


#: the key of a row of each table read (the reference compare's, afhsm.study.reference.TABLES)
KEYS = {
    "verdicts_by_rule.csv": ("rule", "claim", "scenario"),
    "dominance.csv": ("claim", "scenario", "error_metric", "effort_metric"),
    "all_hold_pairs.csv": ("afhsm_setting", "sm_setting"),
    "hold_fractions.csv": ("claim", "scenario"),
    "sensitivity.csv": ("claim", "scenario", "choice"),
    "flip_points.csv": ("claim", "scenario", "choice"),
    "hold_fractions_by_rule.csv": ("gain_rule", "claim", "scenario"),
    "flip_points_by_rule.csv": ("gain_rule", "claim", "scenario", "choice"),
    "one_change.csv": ("choice", "band_low"),  # a non-monotone band has one row per interval
}


def _rows(path: Path) -> list[dict]:
    """The rows of a table, each key once (a row twice is refused, naming the key and lines)."""
    return read_keyed_rows(path, KEYS[path.name], what="table")


def _json(path: Path):
    return json.loads(read_text(path, what="JSON", empty=False))


def _status(st: str) -> str:
    return {"reproduced": "holds", "not_reproduced": "fails", "inconclusive": "tie"}.get(st, st)


def verdicts_by_rule(d: Path) -> str:
    rows = [
        r
        for r in _rows(d / "tables" / "verdicts_by_rule.csv")
        if r["kind"] == "claim" and r["status"] != "not_checkable"
    ]
    rules = [r for r in RULE_ORDER if any(x["rule"] == r for x in rows)]
    cells: dict = {}
    for r in rows:
        cells.setdefault((r["claim"], r["scenario"]), {})[r["rule"]] = r
    out = ["| claim / scenario | " + " | ".join(RULE_NAMES[r] for r in rules) + " |", "|---|" + "---|" * len(rules)]
    for (claim, sc), per in cells.items():
        out.append(
            f"| {claim} / {sc} | "
            + " | ".join(
                f"{_status(per[r]['status'])} ({', '.join(_level(x) for x in per[r]['ratios'].split())})" for r in rules
            )
            + " |"
        )
    counts = {r: sum(x["status"] == "reproduced" for x in rows if x["rule"] == r) for r in rules}
    n = len(cells)
    out.append("| **reproduced** | " + " | ".join(f"**{counts[r]} of {n}**" for r in rules) + " |")
    return "\n".join(out)


def fronts(d: Path) -> str:
    dom = _rows(d / "fronts" / "dominance.csv")
    out = [
        "| error claim / scenario | AFHSM front lower at every effort | fronts cross | hypervolume difference (decades²) |",
        "|---|---|---|---|",
    ]
    groups: dict = {}
    for r in dom:
        groups.setdefault((r["claim"].split("/")[0], r["scenario"]), []).append(r)
    for (claim, sc), rs in groups.items():
        hv = [float(r["hypervolume_difference"]) for r in rs if r["hypervolume_difference"]]
        out.append(
            f"| {claim} / {sc} | {sum(r['verdict'] == 'reproduced' for r in rs)} of {len(rs)} | "
            f"{sum(r['crossing'] == 'True' for r in rs)} | {min(hv):.2f} … {max(hv):.2f} |"
        )
    pairs = _rows(d / "fronts" / "all_hold_pairs.csv")
    out.append("")
    out.append(
        f"{len(pairs)} (AFHSM, SM) setting pairs of the fronts make every comparative claim hold on both scenarios"
        + (
            ": "
            + "; ".join(
                f"AFHSM γ {float(p['afhsm_gamma_scale']):.3g} × SM's fair γ, η {float(p['afhsm_eta']):g}, "
                f"against SM at {float(p['sm_gamma_scale']):.3g} ×"
                for p in pairs
            )
            if pairs
            else "."
        )
        + ("." if pairs else "")
    )
    return "\n".join(out)


def _level(v: str) -> str:
    try:
        return f"{float(v):.4g}"
    except ValueError:
        return v


def multiverse(d: Path) -> str:
    m = d / "multiverse"
    holds = _rows(m / "hold_fractions.csv")
    sens = _rows(m / "sensitivity.csv")
    flips = _rows(m / "flip_points.csv")
    out = [
        "| claim / scenario | holds [95 % interval] | at default (worst log ratio) | top 3 choices: μ*, σ; flips |",
        "|---|---|---|---|",
    ]
    for h in holds:
        c, sc = h["claim"], h["scenario"]
        mine = [f for f in flips if f["claim"] == c and f["scenario"] == sc]
        at = ""
        if mine:
            at = f"{'holds' if mine[0]['holds_at_default'] == 'True' else 'fails'} ({float(mine[0]['y_default']):+.2f})"
        top = sorted((r for r in sens if r["claim"] == c and r["scenario"] == sc), key=lambda r: int(r["rank"]))[:3]
        parts = []
        for r in top:
            f = next((f for f in mine if f["choice"] == r["choice"]), None)
            if f is None or f["flip_value"] == "":
                flip = "no flip"
            elif f.get("flip_band_low", ""):
                flip = f"flip band {_level(f['flip_band_low'])} … {_level(f['flip_band_high'])}"
            else:
                flip = f"flips at {_level(f['flip_value'])}"
            key = "mu_star" if r.get("method", "morris") == "morris" else "ST"
            spread = f", {float(r['sigma']):.2f}" if key == "mu_star" else ""
            parts.append(f"`{r['choice']}` {float(r[key]):.2f}{spread}; {flip}")
        div = f" ({h['diverged']} diverged)" if int(h["diverged"]) else ""
        out.append(
            f"| {c} / {sc} | {float(h['fraction']) * 100:.1f} % [{float(h['ci_low']) * 100:.1f}, "
            f"{float(h['ci_high']) * 100:.1f}]{div} | {at} | {'<br>'.join(parts)} |"
        )
    joint = _json(m / "joint.json")
    out.append("")
    line = (
        f"Every comparative claim holds at once at {joint['n_all_hold']} of {joint['n_points']} points "
        f"({joint['fraction_all_hold'] * 100:.1f} % [{joint['interval'][0] * 100:.1f}, {joint['interval'][1] * 100:.1f}], "
        f"{joint.get('interval_method', 'wilson')})"
    )
    out.append(line + ".")
    from ..study.multiverse.finding import one_change

    oc = one_change(d)  # the band and the shipped variant: the same sentences as the report and the YAML
    if oc:
        out += ["", oc["band"], "", oc["variant"]]
    return "\n".join(out)


#: where a variant's committed run lives inside a results-like folder (reference/variants/<name>/)
VARIANTS = "variants"


def _variant(d: Path, name: str, need: str) -> Path | None:
    v = d / VARIANTS / name
    return v if (v / need).is_file() else None


def _made_under(v: Path, name: str) -> str:
    """A line saying that the committed run ``v`` of variant ``name`` predates today's
    configuration (its manifest's config hash against :func:`variant_config_hash`), or ""."""
    from ..study.reference import variant_config_hash

    man = v / "manifest.json"
    if not man.is_file():
        return ""
    recorded, now = _json(man)["config_hash"], variant_config_hash(name)
    if recorded == now:
        return ""
    return (
        f"**Made under an earlier configuration** (config hash {recorded}; the variant over today's "
        f"config/config.yaml gives {now}): the numbers below are that run's, not today's. Rerun "
        f"config/variants/{name}.yaml and `afhsm reference refresh-variant --variant {name}`.\n\n"
    )


def multiverse_by_rule(d: Path) -> str:
    """Each gain rule over the design (the multiverse_rules variant's committed run)."""
    v = _variant(d, "multiverse_rules", "multiverse/hold_fractions_by_rule.csv")
    if v is None:
        return "(no committed run of config/variants/multiverse_rules.yaml under reference/variants/)"
    rows = _rows(v / "multiverse" / "hold_fractions_by_rule.csv")
    rules = [r for r in RULE_ORDER if any(x["gain_rule"] == r for x in rows)]
    keyed = {(r["gain_rule"], r["claim"], r["scenario"]): r for r in rows}
    pairs = list(dict.fromkeys((r["claim"], r["scenario"]) for r in rows))

    def cell(r):
        if int(r["n"]) == 0:
            return "undefined"
        return f"{float(r['fraction']) * 100:.1f} % [{float(r['ci_low']) * 100:.0f}, {float(r['ci_high']) * 100:.0f}]"

    out = [
        _made_under(v, "multiverse_rules") + "| claim / scenario | " + " | ".join(RULE_NAMES[r] for r in rules) + " |"
    ]
    out.append("|---|" + "---|" * len(rules))
    for c, s in pairs:
        out.append(f"| {c} / {s} | " + " | ".join(cell(keyed[(g, c, s)]) for g in rules) + " |")
    joint = _json(v / "multiverse" / "joint.json")
    by = joint.get("by_gain_rule") or {}

    def all_cell(g):
        dj = (by.get(g) or {}).get("design")
        if not dj:
            return "—"
        und = f", {dj['n_undefined']} undefined" if dj["n_undefined"] else ""
        return f"**{dj['n_all_hold']} of {dj['n_defined']}**{und}"

    out.append("| **all comparative claims at once** | " + " | ".join(all_cell(g) for g in rules) + " |")
    flips = [r for r in _rows(v / "multiverse" / "flip_points_by_rule.csv") if r["choice"] == "control.adaptation_rate"]
    out.append("")
    out.append("Verdict changes along η (the others at their defaults), per rule; a list of several is a flip band:")
    out.append("")
    out.append("| claim / scenario | " + " | ".join(RULE_NAMES[r] for r in rules) + " |")
    out.append("|---|" + "---|" * len(rules))
    fk = {(r["gain_rule"], r["claim"], r["scenario"]): r for r in flips}
    for c, s in pairs:
        cells = []
        for g in rules:
            f = fk.get((g, c, s))
            if f is None:
                cells.append("—")
                continue
            at = "holds" if f["holds_at_default"] == "True" else "fails"
            xs = [f"{float(x):.3g}" for x in f["crossings"].split()]
            cells.append(f"{at} at {_level(f['default'])}; " + (("flips at " + ", ".join(xs)) if xs else "no flip"))
        out.append(f"| {c} / {s} | " + " | ".join(cells) + " |")
    n_points = int(joint.get("n_points") or max(int(r["n"]) + int(r["undefined"]) for r in rows))
    out += ["", *_by_rule_reading(rows, by, n_points)]
    return "\n".join(out)


def _by_rule_reading(rows: list[dict], by: dict, n_points: int) -> list[str]:
    """How to read the table of each rule over the design, in numbers taken from it: the range of the
    error claims' and of the effort claims' hold fractions at equal gamma and under the fair rule, where
    each other rule is defined, and the fair rule's all-hold points with the variant's seed spread."""
    from ..plumbing.rules import EFFORT_CLAIMS

    def span(rules, effort):
        fr = [
            float(r["fraction"]) * 100
            for r in rows
            if r["gain_rule"] in rules and int(r["n"]) > 0 and (r["claim"] in EFFORT_CLAIMS) == effort
        ]
        return f"{min(fr):.0f}–{max(fr):.0f} %" if fr else "—"

    present = {r["gain_rule"] for r in rows}
    out = []
    equal = [g for g in ("equal_sm", "equal_afhsm") if g in present]
    if equal and "fair" in present:
        out.append(
            f"* **The gain rule decides which family of claims holds**, over the whole design and not only at the "
            f"printed setting. At equal γ the error claims hold at {span(equal, False)} of the points and the effort "
            f"claims at {span(equal, True)}; under the fair rule at {span(['fair'], False)} and {span(['fair'], True)}."
        )
    defined = []
    for g in ("measured", "sm_min", "afhsm_min"):
        ns = [int(r["n"]) for r in rows if r["gain_rule"] == g]
        if ns and max(ns) < n_points:
            defined.append(f"{RULE_NAMES[g]} at {max(ns)}")
    if defined:
        out.append(
            f"* **Not defined at every point** (of the {n_points}, the points where each rule is): "
            + ", ".join(defined)
            + ". Elsewhere the rule gives "
            "no gain and the points count as undefined, not as failures; the fractions are over the defined points."
        )
    fair = (by.get("fair") or {}).get("design")
    if fair:
        out.append(
            f"* **With the seed spread in the tie limit**, every comparative claim holds at once under the fair rule "
            f"at {fair['n_all_hold']} of the {fair['n_defined']} points of this run."
        )
    return out


#: the verdicts of dominance.csv in the order the tables count them
FRONT_VERDICTS = ("reproduced", "not_reproduced", "resolution_limited", "not_comparable")


def _verdict_counts(rows: list[dict]) -> str:
    n = {v: sum(r["verdict"] == v for r in rows) for v in FRONT_VERDICTS}
    other = len(rows) - sum(n.values())
    return " / ".join(str(n[v]) for v in FRONT_VERDICTS) + (f" (+{other} other)" if other else "")


def fronts_against(v: Path, d: Path) -> str:
    """A variant's front verdicts (``v/fronts/dominance.csv``) against the default run's (``d``), per
    error claim and scenario: the counts of reproduced / not reproduced / resolution-limited / not
    comparable in each, and the pairs whose verdict differs."""
    mine = _rows(v / "fronts" / "dominance.csv")
    base_path = d / "fronts" / "dominance.csv"
    if not base_path.is_file():
        return ""
    key = ("claim", "scenario", "error_metric", "effort_metric")
    base = {tuple(r[k] for k in key): r for r in _rows(base_path)}
    words = {"reproduced": "reproduced", "not_reproduced": "not reproduced", "resolution_limited":
             "resolution-limited", "not_comparable": "not comparable"}  # fmt: skip
    out = [
        "| error claim / scenario | this variant: reproduced / not / resolution-limited / not comparable "
        "| default run (all-heavier corner) | pairs whose verdict differs (default → this variant) |",
        "|---|---|---|---|",
    ]
    groups: dict = {}
    for r in mine:
        groups.setdefault((r["claim"].split("/")[0], r["scenario"]), []).append(r)
    changed_all = 0
    for (claim, sc), rs in groups.items():
        bs = [base[tuple(r[k] for k in key)] for r in rs if tuple(r[k] for k in key) in base]
        changed = [
            (r, base[tuple(r[k] for k in key)])
            for r in rs
            if tuple(r[k] for k in key) in base and base[tuple(r[k] for k in key)]["verdict"] != r["verdict"]
        ]
        changed_all += len(changed)
        cells = "<br>".join(
            f"{r['claim'].split('/')[1]} {r['error_metric']} / {r['effort_metric']}: "
            f"{words.get(b['verdict'], b['verdict'])} → {words.get(r['verdict'], r['verdict'])} "
            f"({_level(r['ratio_max']) if r['ratio_max'] else '—'})"
            for r, b in changed
        )
        out.append(f"| {claim} / {sc} | {_verdict_counts(rs)} | {_verdict_counts(bs)} | {cells or '—'} |")
    out += [
        "",
        f"All pairs: this variant {_verdict_counts(mine)}, the default run {_verdict_counts(list(base.values()))} "
        f"(reproduced / not reproduced / resolution-limited / not comparable); {changed_all} of {len(mine)} "
        "pairs change verdict (the ratio in brackets: the largest of AFHSM's front to SM's, this variant).",
    ]
    return "\n".join(out)


def fronts_robust(d: Path) -> str:
    """The fronts as the worst case over the 8 corners of the box, 20 drawn plants as bands (the
    fronts_robust variant's committed run), and its verdicts against the default run's."""
    v = _variant(d, "fronts_robust", "fronts/dominance.csv")
    if v is None:
        return "(no committed run of config/variants/fronts_robust.yaml under reference/variants/)"
    against = fronts_against(v, d)
    return _made_under(v, "fronts_robust") + fronts(v) + ("\n\n" + against if against else "")


def finding(d: Path) -> str:
    """README's five-line finding, its numbers: claims reproduced per gain rule, the fronts' judged
    pairs, and the design points at which every comparative claim holds."""
    rows = [
        r
        for r in _rows(d / "tables" / "verdicts_by_rule.csv")
        if r["kind"] == "claim" and r["status"] != "not_checkable"
    ]
    rules = [r for r in RULE_ORDER if any(x["rule"] == r for x in rows)]
    n = len({(r["claim"], r["scenario"]) for r in rows})
    per = "; ".join(
        f"{RULE_NAMES[g]} {sum(x['status'] == 'reproduced' for x in rows if x['rule'] == g)}" for g in rules
    )
    dom = _rows(d / "fronts" / "dominance.csv")
    lower = sum(r["verdict"] == "reproduced" for r in dom)
    cross = sum(r["crossing"] == "True" for r in dom)
    joint = _json(d / "multiverse" / "joint.json")
    return (
        f"* **In numbers** (generated from the run): claim rows reproduced, of {n}, per gain rule: {per}.  "
        f"AFHSM's error-against-effort front is lower at every effort in {lower} of {len(dom)} judged pairs "
        f"(the fronts cross in {cross}).  Every comparative claim holds at once at {joint['n_all_hold']} of "
        f"{joint['n_points']} multiverse design points." + _one_change_line(d)
    )


def _one_change_line(d: Path) -> str:
    """The one change that makes every claim hold (multiverse/one_change.json), or nothing without it."""
    from ..study.multiverse.finding import one_change

    oc = one_change(d)
    return f"\n* **The one change**: {oc['band']} {oc['variant_short']}" if oc else ""


def finding_sentence(d: Path) -> str:
    """README's first line of the finding: the plain sentence the project report's first screen
    opens with too (:func:`afhsm.study.multiverse.finding.finding_sentence`, one source for both)."""
    from ..study.multiverse.finding import finding_sentence as sentence
    from ..study.multiverse.finding import read_rows

    return f"* **{sentence(read_rows(d))}**"


def baselines_block(d: Path) -> str:
    """README's line of where AFHSM stands among the baselines at matched effort
    (:func:`afhsm.study.multiverse.finding.baselines_sentence`, the report's first screen says the same)."""
    from ..study.multiverse.finding import baselines_sentence

    text = baselines_sentence(d)
    return (
        f"* **Among the baselines**: {text.split(': ', 1)[1]}"
        if text
        else ("* **Among the baselines**: not in this run (no `tables/matched_effort.csv`; rule `matched_effort`).")
    )


def one_change_block(d: Path) -> str:
    """docs/findings.md's "somewhere in the declared space": the design points where every comparative
    claim holds, the band of one choice at the printed setting (its table) and the shipped minimal
    variant, all from ``multiverse/joint.json`` and ``multiverse/one_change.json`` (the variant's header
    says the same)."""
    from ..study.multiverse.finding import one_change

    joint = _json(d / "multiverse" / "joint.json")
    out = [
        f"* **Somewhere in the declared space** (the multiverse, fair rule): every comparative claim holds at "
        f"once at {joint['n_all_hold']} of the {joint['n_points']} design points."
    ]
    oc = one_change(d)
    if oc is None:
        out.append(
            "* **The one change**: not in this run (no `multiverse/one_change.json`; "
            "`afhsm multiverse one-change`, rule `multiverse_one_change`)."
        )
        return "\n".join(out)
    out += [f"* **The one change**: {oc['band']}", f"* **The shipped variant**: {oc['variant']}", ""]
    out += ["| choice | printed | declared range | band where all hold | evaluated either side of its lower edge |"]
    out += ["|---|---|---|---|---|"]
    for r in _rows(d / "multiverse" / "one_change.csv"):
        band = f"[{_level(r['band_low'])}, {_level(r['band_high'])}]" if r["band_low"] else "none"
        edge = (
            f"holds at {_level(r['low_holds_at'])}, not at {_level(r['low_fails_at'])}" if r.get("low_holds_at") else ""
        )
        out.append(
            f"| `{r['choice']}` | {_level(r['printed'])} | [{_level(r['range_low'])}, {_level(r['range_high'])}] "
            f"| {band} | {edge} |"
        )
    return "\n".join(out)


TABLES = {
    "finding-sentence": finding_sentence,
    "finding-baselines": baselines_block,
    "verdicts-by-rule": verdicts_by_rule,
    "fronts": fronts,
    "multiverse": multiverse,
    "multiverse-by-rule": multiverse_by_rule,
    "fronts-robust": fronts_robust,
    "finding": finding,
    "one-change": one_change_block,
}


def tables(results: Path) -> dict[str, str]:
    """Every generated table from a results-like folder."""
    return {name: f(Path(results)) for name, f in TABLES.items()}


#: an opening marker, on a line of its own (a marker quoted in prose or code is no block)
_OPEN = re.compile(r"^<!-- afhsm:([A-Za-z0-9_-]+) -->$", re.M)


def _block(name: str) -> re.Pattern:
    return re.compile(rf"(^<!-- afhsm:{re.escape(name)} -->\n).*?(^<!-- /afhsm:{re.escape(name)} -->$)", re.S | re.M)


def blocks(text: str, where: str = "README") -> list[str]:
    """The names of the blocks of ``text``, in order; ValueError naming ``where`` for an opening
    marker without its closing one."""
    names = _OPEN.findall(text)
    for name in names:
        if not _block(name).search(text):
            raise ValueError(f"{where}: block <!-- afhsm:{name} --> has no closing <!-- /afhsm:{name} -->")
    return names


def rewrite(readme: str, generated: dict[str, str], where: str = "README") -> str:
    """Text with every block of ``generated`` replaced; ValueError naming ``where`` when a marker pair is missing."""
    for name, body in generated.items():
        pat = _block(name)
        if not pat.search(readme):
            raise ValueError(f"{where} has no block <!-- afhsm:{name} --> ... <!-- /afhsm:{name} -->")
        readme = pat.sub(lambda m, body=body: m.group(1) + body + "\n" + m.group(2), readme)
    return readme


def rewrite_files(texts: dict[str, str], generated: dict[str, str], arg: str = "--readme") -> dict[str, str]:
    """The texts of several Markdown files (name -> text) with each file's blocks rewritten.

    A block may stand in any of the files; every table of ``generated`` must have a block in
    at least one, and every block must be a table of ``generated``.  ValueError otherwise,
    naming the file(s) and the argument ``arg`` they were given with.
    """
    found: dict[str, list[str]] = {}
    out = {}
    for where, text in texts.items():
        names = blocks(text, where)
        unknown = [n for n in names if n not in generated]
        if unknown:
            raise ValueError(
                f"argument {arg}: {where}: unknown block <!-- afhsm:{unknown[0]} --> "
                f"(the tables are {', '.join(generated)})"
            )
        for n in names:
            found.setdefault(n, []).append(where)
        out[where] = rewrite(text, {n: generated[n] for n in dict.fromkeys(names)}, where)
    missing = [n for n in generated if n not in found]
    if missing:
        raise ValueError(
            f"argument {arg}: no block <!-- afhsm:{missing[0]} --> ... <!-- /afhsm:{missing[0]} --> "
            f"in {', '.join(texts) or 'no file'}"
            + (f" ({len(missing)} tables without a block: {', '.join(missing)})" if len(missing) > 1 else "")
        )
    return out


def markdown_files(readme: list[str] | None, docs: list[str] | None) -> list[str]:
    """The files given with ``--readme``, then every ``*.md`` of each ``--docs`` folder (sorted);
    without either, README.md and the Markdown files of docs/."""
    if readme is None and docs is None:
        readme, docs = ["README.md"], ["docs"]
    files = list(readme or [])
    for folder in docs or []:
        d = Path(folder)
        if not d.is_dir():
            raise NotADirectoryError(20, "not a folder of Markdown files", folder)
        files += [str(p) for p in sorted(d.glob("*.md")) if str(p) not in files]
    return files


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm docs update`` (it rewrites the files of --readme and --docs in place)."""
    ap = argparse.ArgumentParser(prog="afhsm docs update", description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True, help="results/ of a finished run, or reference/")
    ap.add_argument(
        "--readme", nargs="+", action="extend", default=None, help="Markdown file(s) holding blocks (README.md)"
    )
    ap.add_argument("--docs", action="append", default=None, help="a folder whose *.md files may hold blocks (docs)")
    ap.add_argument("--check", action="store_true", help="do not write: exit 1 when any file's tables differ")
    return ap


@command("afhsm docs update")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    files = markdown_files(args.readme, args.docs)
    arg = "--readme" if args.docs is None and args.readme is not None else "--readme/--docs"
    texts = {f: read_text(f, "--docs" if args.readme is None or f not in args.readme else "--readme") for f in files}
    new = rewrite_files(texts, tables(Path(args.results)), arg)
    changed = [f for f in files if new[f] != texts[f]]
    if args.check:
        for f in changed:
            print(f"{f}: tables differ from {args.results} (run afhsm docs update to rewrite)", file=sys.stderr)
        if changed:
            return 1
        print(f"{', '.join(files)}: tables as in {args.results}")
        return 0
    from ..plumbing._io import atomic_write_text

    for f in changed:
        atomic_write_text(f, new[f])
    print(f"rewrote the {len(TABLES)} tables from {args.results}: {', '.join(changed) or 'no file changed'}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
