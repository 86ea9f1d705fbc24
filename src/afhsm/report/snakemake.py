"""The texts of Snakemake's own report (``snakemake --report report.zip``).

    afhsm report snakemake --config results/config.yaml --results results --figures figures \\
        --captions workflow/report --out results/snakemake_report

Snakemake renders a caption file per result marked with ``report()`` and one
workflow-level page (the ``report:`` directive), but it cannot compute anything:
the captions are read as they are.  This command writes what depends on the run:

``<out>/workflow.rst``
    The landing page: ``workflow.rst`` of ``--captions`` (what the replication is),
    then the verdicts of ``results/paper_check.json`` (comparative claims and the
    consistency checks apart, with counts, evidence, the verdict at equal switching
    gain and its cause), and whether this rerun reproduced ``reference/``
    (``results/reference_check.json``), with the report's stylesheet (``<captions>/snakemake_report.css``:
    the page at the top left of its box, the workflow graph below the text) in a ``<style>`` block.
``<out>/verdicts.csv``
    The same verdicts as a table (one row per claim or check and scenario).
``<out>/captions/<stem>.rst``
    One caption per scenario figure (Figs 3-22 and the wheel-torque additions): the
    paper's caption (``<captions>/figNN.rst``; ``scenario_figure.rst`` for a scenario
    without paper figures), what is plotted, what the paper says of it, and the
    agreement sentence, which reads the paper_check verdict of the figure's metric
    (:func:`afhsm.study.paper.figures.agreement_sentence`).

The categories of the ``report()`` calls in workflow/rules are :data:`CATEGORIES`, in reading order;
the figure subcategories and labels come from :func:`figure_subcategories` and :func:`figure_label`.

The static captions (Figures 1-2, the robustness, estimator and multiverse figures,
the tables) are used by the rules directly from ``workflow/report/``.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_text, check_output, csv_text

__all__ = [
    "CATEGORIES",
    "caption_stems",
    "consistency_sentence",
    "figure_label",
    "figure_subcategories",
    "landing_page",
    "main",
    "scenario_caption",
    "scenario_places",
    "verdict_rows",
]

#: The categories of ``report(..., category=)`` in workflow/rules/*.smk, in reading order (that of
#: the project report: verdicts and the studies that judge them, tables, figures, the studies of
#: robustness, the report itself).  Snakemake's sidebar lists categories and subcategories by name
#: (``localeCompare``), so each name starts with its place; tests/test_snakemake_report.py checks
#: that the names in the rule files are these and sort so.
CATEGORIES = (
    "1 Verdicts",
    "2 Fronts",
    "3 Control rate",
    "4 Tables",
    "5 Figures",
    "6 Robustness",
    "7 Multiverse",
    "8 Estimator",
    "9 Project report",
)
#: the landing page names the two categories a reader goes to next
VERDICTS, FIGURES, REPORT = CATEGORIES[0], CATEGORIES[4], CATEGORIES[8]

#: what each kind of scenario figure plots (the paper's captions say "torques" for tau)
PLOTTED = {
    "xy": (
        "The XY path: desired dotted black, SM dark dashed, AFHSM light solid; arrows give the heading θ; an "
        "inset zooms on the largest deviation when it is too small to see."
    ),
    "pose": (
        "x, y or θ against time: desired dotted black, SM dark dashed with open circles, AFHSM light solid with "
        "filled triangles; the panel at right zooms on the largest deviation once the initial transient has "
        "settled (boxed at left)."
    ),
    "error": (
        "Top: the signed tracking error on a symmetric log scale (linear near zero); below: the running maximum "
        "of |e| over 0.5 s on a log scale; grey: where AFHSM's Eq (55) condition fails."
    ),
    "tau": (
        "The generalised force τ = T(w)ᵀ τ_wheel / r (N for x and y, N·m for θ), which the paper calls "
        "torque: min-max envelope (SM hatched) and 0.5 s moving mean (SM thin dashed on AFHSM wide solid) "
        "computed from every 1 kHz control step, and a 40 ms zoom of the raw 1 kHz signal."
    ),
    "wheel": (
        "The four wheel torques τ_1..τ_4 (N·m) at full rate, fitted to the data, with the limit ±τ_max of "
        "Eq (27): a line when near the data, otherwise named off scale above each panel."
    ),
}

_FIELDS = ["claim", "kind", "scenario", "status", "outcome", "recorded", "evidence", "equal_gain", "cause"]


def _esc(text: str) -> str:
    """Text safe inside reStructuredText prose (no markup, no references)."""
    out = str(text)
    for ch in ("\\", "*", "`", "|", "_"):
        out = out.replace(ch, "\\" + ch)
    return out


def _raw(text: str) -> str:
    """Protect generated text from Snakemake's Jinja pass over every caption."""
    return "{% raw %}\n" + text.rstrip("\n") + "\n{% endraw %}\n"


def _evidence(v: dict) -> str:
    parts = []
    for m in v.get("metrics", []):
        vals = m.get("values") or {}
        if "sm" in vals and "afhsm" in vals and m.get("ratio") is not None:
            tie = " (tie)" if m.get("tie") else ""
            parts.append(f"{m['metric']}: AFHSM/SM = {m['ratio']:.3g}{tie}")
        elif m.get("checks"):
            c = m["checks"][0]
            parts.append(f"{m['metric']}: {c.get('value', float('nan')):.3g} {c['op']} {c.get('rhs_value', '')}")
    return "; ".join(parts) or "no metric (reason recorded in paper_check/claims.yaml)"


def _equal_gain(v: dict) -> str:
    eg = v.get("equal_gain") or {}
    return ", ".join(f"at {c.upper()}'s γ: {e.get('status', '?').replace('_', ' ')}" for c, e in eg.items())


def verdict_rows(check: dict) -> list[dict]:
    """One row per verdict of a ``paper_check.json`` document (fields :data:`_FIELDS`)."""
    rows = []
    for v in check["verdicts"]:
        rows.append(
            {
                "claim": v["claim"],
                "kind": v.get("kind", "claim"),
                "scenario": v["scenario"],
                "status": v["label"],
                "outcome": v["outcome"],
                "recorded": "as recorded" if v.get("ok") else "DIFFERS from claims.yaml",
                "evidence": _evidence(v),
                "equal_gain": _equal_gain(v),
                "cause": v.get("cause") or "",
            }
        )
    return rows


#: The stylesheet of Snakemake's report (``--captions``/snakemake_report.css), embedded in the landing
#: page so that a plain ``snakemake --report`` gets it.  Snakemake's template centres the landing page
#: in a box of the window (``items-center justify-center h-screen overflow-auto``): a page taller or
#: wider than the box overflows above its top and to its left, under the sidebar, where no scrolling
#: reaches (the title sat at -1921 px), and the text is a column beside the workflow graph (240 px
#: wide in a 1000 px window).  The stylesheet aligns the box to its top left and puts the graph
#: below the text.
STYLESHEET = "snakemake_report.css"


def _style(css: str) -> str:
    """``css`` as a raw-HTML ``<style>`` block of the page (comments dropped, one rule a line)."""
    rules = [line.strip() for line in re.sub(r"/\*.*?\*/", "", css, flags=re.S).splitlines() if line.strip()]
    return ".. raw:: html\n\n   <style>\n" + "".join(f"   {r}\n" for r in rules) + "   </style>"


def _by_status(rows: list[dict]) -> dict[str, str]:
    """{status: "torque-rms, energy (triangle, convex); errors-heading (convex)"}: claims grouped
    by the scenarios they share, so the whole list stays a line or two."""
    out: dict = {}
    for status in dict.fromkeys(r["status"] for r in rows):
        scen: dict = {}
        for r in rows:
            if r["status"] == status:
                scen.setdefault(r["claim"], []).append(r["scenario"])
        groups: dict = {}
        for claim, sc in scen.items():
            groups.setdefault(tuple(sc), []).append(claim)
        out[status] = "; ".join(f"{', '.join(c)} ({', '.join(sc)})" for sc, c in groups.items())
    return out


def consistency_sentence(counts: dict, verdicts: list[dict]) -> str:
    """The consistency checks in one sentence: the counts, then the checks that are not consistent
    by name, each with its scenarios ("2 not exercised: torque-saturation (triangle, convex)"); the
    consistent ones are only counted.  ``verdicts``: the consistency verdicts of paper_check.json."""

    def named(status: str) -> str:
        scen: dict = {}
        for v in verdicts:
            if v.get("status") == status:
                scen.setdefault(v["claim"], []).append(v["scenario"])
        return ", ".join(f"{claim} ({', '.join(sc)})" for claim, sc in scen.items())

    parts = []
    for status in ("consistent", "inconsistent", "not_exercised"):
        n = counts.get(status, 0)
        text = f"{n} {status.replace('_', ' ')}"
        if n and status != "consistent" and named(status):
            text += f": {named(status)}"
        parts.append(text)
    return f"Consistency checks (limits, not claims): {'; '.join(parts)}."


def landing_page(intro: str, check: dict, reference: dict | None, css: str | None = None) -> str:
    """The workflow-level page: ``intro`` (rst), the verdicts by name and the reference check;
    ``css``, the report's stylesheet (:data:`STYLESHEET`), in a ``<style>`` block of the page.

    It must stay shorter than one window: Snakemake's template centres the page in a box of
    the window's height, so whatever is taller sits above the top, out of reach.  The table
    of every verdict with its evidence is the Verdicts item, the rest the project report.
    """
    rows = verdict_rows(check)
    claims = [r for r in rows if r["kind"] == "claim"]
    n = check.get("counts", {})
    nc = check.get("consistency_counts", {})
    gate = "passes" if check.get("exit_code") == 0 else "FAILS"
    # judged = every comparative verdict but the not-checkable ones: the project report's count
    judged = sum(v for k, v in n.items() if k != "not_checkable")
    head = (
        f"Of {judged} comparative claim verdicts judged, {n.get('reproduced', 0)} are REPRODUCED, "
        f"{n.get('not_reproduced', 0)} NOT REPRODUCED and {n.get('inconclusive', 0)} INCONCLUSIVE (a tie); "
        f"{n.get('not_checkable', 0)} more are NOT CHECKABLE. The gate {gate}."
    )
    out = [intro.rstrip("\n"), ""]
    if css:
        out += [_style(css), ""]
    out += ["Verdicts of this run", "--------------------", "", _esc(head), ""]
    for status, text in _by_status(claims).items():
        out += [f"**{_esc(status)}**: {_esc(text)}.", ""]
    out += [_esc(consistency_sentence(nc, [v for v in check["verdicts"] if v.get("kind", "claim") != "claim"])), ""]
    by = (check.get("by_rule") or {}).get("counts") or {}
    if by:
        out += [
            _esc(
                "Gain rule fair (headline); reproduced under the others: "
                + ", ".join(f"{rule} {c.get('reproduced', 0)}" for rule, c in by.items() if rule != "fair")
                + f" of {judged}."
            ),
            "",
        ]
    if reference is None:
        ref = "No reference comparison in this run."
    elif not reference.get("comparable"):
        ref = "Reference check: not comparable (another configuration)."
    else:
        cls = reference.get("class", "?")
        what = {
            "EXACT": "byte-identical",
            "NUMERIC": f"every number within rtol {reference.get('rtol')}",
            "EDGE": f"{len(reference.get('edge', []))} run(s) or point(s) on an edge moved",
        }.get(cls)
        n = len(reference.get("differences", [])) + len(reference.get("derived_differences", []))
        if what is None:
            what = f"{n} difference(s)"
        ref = f"Reference check: {cls} against reference/ ({what})."
        if n:  # the list has a section of its own in the project report, after the verdicts
            ref += f" The list: {REPORT}, section Differences from reference/ (#reference-differences)."
    out += [_esc(ref + f" Every verdict with its evidence: {VERDICTS}; the full study: {REPORT}."), ""]
    return "\n".join(out)


def caption_stems(cfg: dict) -> list[tuple[str, object]]:
    """``(scenario, FigureSpec)`` of every scenario figure, in paper order."""
    from ..study.paper.catalog import figure_specs, scenario_order

    out = []
    for sc in scenario_order(cfg["scenarios"]):
        out.extend((sc, spec) for spec in figure_specs(sc, cfg["scenarios"][sc].get("first_figure")))
    return out


def figure_subcategories(scenarios: dict) -> dict[str, str]:
    """The subcategories of :data:`FIGURES`, named so that they sort in paper order.

    ``{"model": "1 Figs 1-2 (model)", "triangle": "2 Figs 3-12 (triangle)", "convex": "3 Figs 13-22
    (convex)", "additions": "4 Additions (wheel torques)"}`` for the paper's configuration: Figures 1-2,
    then each scenario's figures in :func:`~afhsm.study.paper.catalog.scenario_order`, then the figures
    not in the paper.  The places are zero-padded when there are ten or more (names sort as text).
    """
    from ..study.paper.catalog import figure_specs, scenario_order

    names = {"model": "Figs 1-2 (model)"}
    for sc in scenario_order(scenarios):
        numbers = [s.number for s in figure_specs(sc, scenarios[sc].get("first_figure")) if s.number]
        names[sc] = f"Figs {min(numbers)}-{max(numbers)} ({sc})" if numbers else f"Scenario {sc}"
    names["additions"] = "Additions (wheel torques)"
    width = len(str(len(names)))
    return {key: f"{place:0{width}d} {name}" for place, (key, name) in enumerate(names.items(), start=1)}


def scenario_places(scenarios: dict) -> dict[str, str]:
    """``{"triangle": "scenario 1 (triangle)", "convex": "scenario 2 (convex)"}``: the ``scenario`` label
    of the per-scenario results outside the figures (fronts, estimator), which sorts in
    :func:`~afhsm.study.paper.catalog.scenario_order` (zero-padded from ten scenarios on)."""
    from ..study.paper.catalog import scenario_order

    order = scenario_order(scenarios)
    width = len(str(len(order)))
    return {sc: f"scenario {place:0{width}d} ({sc})" for place, sc in enumerate(order, start=1)}


def figure_label(spec, scenario: str, scenarios: dict) -> str:
    """The ``figure`` label of a scenario figure, which orders a subcategory (labels sort as text):
    ``"Fig 03"``; an addition is named after the last paper figure of its scenario (``"after Fig 12"``);
    a scenario without paper numbers gives its figures their place (``"name 01"``)."""
    from ..study.paper.catalog import figure_specs

    specs = figure_specs(scenario, scenarios[scenario].get("first_figure"))
    if spec.number:
        return f"Fig {spec.number:02d}"
    numbers = [s.number for s in specs if s.number]
    if numbers:
        return f"after Fig {max(numbers):02d}"
    return f"{scenario} {specs.index(spec) + 1:02d}"


def scenario_caption(
    spec, paper_caption: str, agreement: str | None, verdicts: list[dict] = (), all_verdicts: list[dict] | None = None
) -> str:
    """The caption of one scenario figure (rst).

    ``verdicts``: the ``paper_check.json`` verdicts of the figure's scenario; those of the
    claims the figure bears on (:data:`afhsm.study.paper.figures.FIGURE_CLAIMS`) are named after the agreement sentence,
    which reads the verdict of the figure's own metric (``agreement_sentence(..., verdicts=...)``).
    What the paper says of the figure is quoted from the claims file through ``all_verdicts``
    (every scenario's; default ``verdicts``): :func:`afhsm.study.paper.captions.paper_says`.
    """
    from ..study.paper.captions import paper_says, related_verdicts

    number, kind, axis, _stem, title = spec
    label = f"Figure {number}" if number else "Addition (not in the paper)"
    parts = [f"**{label}.** " + _esc(paper_caption.strip()), "", "**Plotted here:** " + _esc(f"{title}. ")]
    parts[-1] += _esc(PLOTTED[kind])
    says = paper_says(number, verdicts if all_verdicts is None else all_verdicts)
    if says is not None:
        parts += ["", "**The paper says:** " + _esc(says)]
    parts += ["", "**Agreement (this run):** " + _esc(agreement or "not computed (the runs are missing).")]
    said = related_verdicts(kind, axis, verdicts)
    if said:
        parts += [
            "",
            "**Verdicts of the claims it bears on (paper-check, the claim's metric and tie rule):** " + _esc(said),
        ]
    return _raw("\n".join(parts)) + "\n"


def _paper_caption(captions: Path, number, kind: str) -> str:
    """The paper's caption of Figure ``number`` (``figNN.rst``), or the template of an unnumbered figure."""
    if number:
        name = f"fig{number:02d}.rst"
    else:
        name = "wheel_torques.rst" if kind == "wheel" else "scenario_figure.rst"
    path = captions / name
    if not path.is_file():
        raise FileNotFoundError(f"caption template {path} is missing")
    text = path.read_text().strip()
    if not text:
        raise ValueError(f"caption template {path} is empty")
    return text


def write_all(cfg: dict, results: Path, captions: Path, out: Path) -> list[Path]:
    """Write the landing page, the verdict table and every scenario figure caption; return the paths."""
    # imported here: the rule files import this module's names at parse time, which must not need paper_check
    from paper_check.check import recompute

    from ..study.paper.captions import agreement_sentence
    from ..study.paper.series import figure_series

    check = recompute(results / "paper_check.json")  # never the stored counts or labels
    ref_path = results / "reference_check.json"
    reference = json.loads(ref_path.read_text()) if ref_path.is_file() else None
    intro = (captions / "workflow.rst").read_text()
    css = (captions / STYLESHEET).read_text()
    written = [atomic_write_text(out / "workflow.rst", _raw(landing_page(intro, check, reference, css)))]
    written.append(atomic_write_text(out / "verdicts.csv", csv_text(verdict_rows(check), _FIELDS)))
    series = {}
    for sc, spec in caption_stems(cfg):
        if sc not in series:
            series[sc] = figure_series(results / "sim", sc)
        s = series[sc]
        number, kind, axis, stem, _title = spec
        scenario_verdicts = [v for v in check["verdicts"] if v["scenario"] == sc]
        agreement = (
            agreement_sentence(kind, axis, s["sm"], s["afhsm"], verdicts=scenario_verdicts) if s is not None else None
        )
        text = scenario_caption(
            spec, _paper_caption(captions, number, kind), agreement, scenario_verdicts, check["verdicts"]
        )
        written.append(atomic_write_text(out / "captions" / f"{stem}.rst", text))
    return written


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm report snakemake``."""
    ap = argparse.ArgumentParser(
        prog="afhsm report snakemake",
        description=(
            "Write the run-dependent texts of Snakemake's report. Reads <results>/paper_check.json, "
            "<results>/reference_check.json (if present), <results>/sim/{scenario}_{sm,afhsm}.npz, the caption "
            "templates in --captions (workflow.rst, figNN.rst, scenario_figure.rst). Writes <out>/workflow.rst, "
            "<out>/verdicts.csv and <out>/captions/<figure stem>.rst."
        ),
    )
    ap.add_argument(
        "--config", default=None, help="effective configuration (results/config.yaml; default: the default config)"
    )
    ap.add_argument("--results", default="results", help="results folder")
    ap.add_argument("--captions", default="workflow/report", help="folder of the caption templates")
    output(ap, "--out", default="results/snakemake_report", help="output folder")
    return ap


@command("afhsm report snakemake")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out, folder=True)  # before any rendering, not after it
    from ..config import resolve_config

    cfg = resolve_config(args.config)
    written = write_all(cfg, Path(args.results), Path(args.captions), Path(args.out))
    for p in written:
        print(p)
    return 0
