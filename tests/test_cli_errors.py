"""Every command-line error is a message: bad calls of every command and of paper-check.

Each call of :data:`CASES` runs in-process (``afhsm.cli.main`` / ``paper_check.cli.main``)
and must exit with exactly its code -- 2 for bad input, 1 for a failed computation
(constructed by making a function raise) -- with one short message on stderr that
names the command and the argument or value at fault, no traceback, and no file left
in the output folder.  None of them reaches a simulation: a guard makes any numba
compilation raise, which would show as exit 1.  A few real
subprocesses check what a user sees, with and without ``--debug``.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
ASSUMPTIONS = ROOT / "config" / "assumptions.yaml"
CLAIMS = ROOT / "paper_check" / "claims.yaml"

#: at most this many characters on a line of stderr
MAX_LINE = 400


class _Guard(AssertionError):
    """Raised when a bad call would start a simulation."""


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """Bad (and a few good) input files, by name; ``{name}`` in a case's argv is replaced by the path."""
    from afhsm.physics.metrics import METRIC_NAMES, WINDOW_NAMES
    from afhsm.study.control_rate.runs import METRICS as RATE_METRICS
    from afhsm.study.fronts.runs import RUN_COLUMNS

    d = tmp_path_factory.mktemp("bad_inputs")
    cfg = yaml.safe_load(CONFIG.read_text())

    def config(name, **changes):
        c = json.loads(json.dumps(cfg))
        for dotted, value in changes.items():
            node = c
            *head, last = dotted.split(".")
            for k in head:
                node = node[k]
            node[last] = value
        (d / name).write_text(yaml.safe_dump(c))

    texts = {
        "empty.txt": "",
        "empty.csv": "",
        "empty.npz": "",
        "garbage.yaml": "scenarios: [unclosed\n  - : :\n",
        "list.yaml": "- just\n- a list\n",
        "scalars.yaml": "- 1\n- 2\n",
        "garbage.json": "{not json",
        "list.json": "[1, 2, 3]\n",
        "wrong_columns.csv": "foo,bar\n1,2\n",
        "text_rates.csv": ",".join(["rate_hz", "dt", *RATE_METRICS])
        + "\n"
        + ",".join(["fast"] * (2 + len(RATE_METRICS)))
        + "\n",
        "header_only_runs.csv": ",".join(RUN_COLUMNS) + "\n",
        "magic_rule.csv": "rule,scenario,controller,defined,gamma_x,gamma_y,gamma_theta\nmagic,triangle,sm,True,1,1,1\n",
        "no_markers.md": "# a README without the generated blocks\n",
        "afile": "a regular file where a folder is expected\n",
        "run.json": json.dumps(
            {"scenario": "triangle", "controller": "sm", "metrics": dict.fromkeys(METRIC_NAMES + WINDOW_NAMES, 0.1)}
        ),
        "no_metrics.json": json.dumps({"scenario": "triangle", "controller": "sm"}),
        "verdicts.json": json.dumps({"verdicts": [], "strict": False, "exit_code": 0}),
    }
    for name, text in texts.items():
        (d / name).write_text(text)
    (d / "garbage.npz").write_bytes(b"not an npz archive at all")
    (d / "zipjunk.npz").write_bytes(b"PK\x03\x04 not really a zip")
    np.savez(d / "no_keys.npz", x=np.zeros(3))
    config("bad_rate.yaml", **{"control.rate_hz": -5})
    config("text_uncertainty.yaml", uncertainty="lots")
    config("unknown_key.yaml", **{"bogus_section": {"x": 1}})
    config("repeated_waypoint.yaml", **{"scenarios.triangle.waypoints": [[0, 0], [0, 0], [1, 1]]})
    (d / "folder").mkdir()
    (d / "empty_results").mkdir()
    (d / "sim_empty").mkdir()  # the runs' NPZ files, each empty
    for sc in cfg["scenarios"]:
        for ctl in ("sm", "afhsm"):
            (d / "sim_empty" / f"{sc}_{ctl}.npz").write_bytes(b"")
    mv = d / "mv_empty"  # multiverse results whose tables have a header and no rows
    mv.mkdir()
    (mv / "verdicts.csv").write_text("claim,scenario,status,holds,y,point\n")
    (mv / "design.csv").write_text("point\n")
    (mv / "sensitivity.csv").write_text("claim,scenario,rank,choice\n")
    (mv / "hold_fractions.csv").write_text("claim,scenario,fraction,ci_low,ci_high\n")
    from afhsm.config import load_config
    from afhsm.study.multiverse.runs import design_rows, load_choices, make_design, write_csv

    cfg_v = load_config(CONFIG)
    ch = load_choices(ASSUMPTIONS, cfg_v)
    X = make_design(ch, cfg_v["multiverse"])
    write_csv(d / "good_design.csv", design_rows(ch, X, 0))  # a valid design (SALib, no simulation)
    n = len(X)
    plan = {"shards": 3, "points": n, "bounds": [0, n // 3, 2 * n // 3, n], "plant_steps": [1.0, 1.0, 1.0]}
    (d / "plan3.json").write_text(json.dumps(plan))
    (d / "plan_bad_bounds.json").write_text(json.dumps({**plan, "shards": 1, "bounds": [0, n + 7]}))
    (d / "plan_no_bounds.json").write_text(json.dumps({"shards": 1, "points": n}))
    mvw = d / "mv_wrong"  # tables of another shape
    mvw.mkdir()
    for name in ("verdicts.csv", "design.csv", "sensitivity.csv", "hold_fractions.csv"):
        (mvw / name).write_text("foo,bar\n1,2\n")
    out = {p.name: str(p) for p in d.iterdir()}
    for name in ("missing.yaml", "missing.csv", "missing.json", "missing.npz", "missing_dir"):
        out[name] = str(d / name)
    out |= {"config": str(CONFIG), "assumptions": str(ASSUMPTIONS), "claims": str(CLAIMS)}
    out["reference"] = str(ROOT / "reference")
    return out


def _diverge(*args, **kwargs):
    from afhsm.engine.simulate import SimulationDiverged

    raise SimulationDiverged("scenario='triangle' controller='sm': position error 9.9 m above its bound at t=1.234 s")


def _fail(*args, **kwargs):
    raise RuntimeError("constructed failure inside the computation")


def _divide(*args, **kwargs):
    return 1 / 0


# (id, argv, exit code, needles stderr must all contain[, (module attribute, replacement)])
# argv: "{name}" is a path of ``files``, "{out}" the call's empty output folder
RUN = ["run", "--scenario", "triangle", "--controller", "sm"]
OUT_CSV = ["--out", "{out}/t.csv"]
MV_RUN = ["multiverse", "run", "--config", "{config}", "--assumptions", "{assumptions}", "--design", "{good_design.csv}", "--shard", "0", "--out", "{out}/r.csv"]  # fmt: skip
EST = ["--out", "{out}/est"] + [
    x for n in ("table", "runs", "rules", "eq55", "intervals") for x in (f"--out-{n}", f"{{out}}/{n}.csv")
]
MV_FLIPS = ["--config", "{config}", "--assumptions", "{assumptions}", "--claims", "{claims}", "--out", "{out}/f.csv"]
PC = ["paper-check", "--config", "{config}", "--json", "{out}/pc.json"]
CASES = [
    # the dispatcher
    ("no command", [], 2, ["afhsm", "study"]),
    ("unknown command", ["frobnicate"], 2, ["afhsm", "frobnicate"]),
    ("a renamed command", ["fronts-analyse", "--out", "{out}"], 2, ["afhsm", "'fronts-analyse'", "afhsm fronts analyse", "cli-renames.md"]),
    ("a study without its verb", ["fronts", "--config", "{config}"], 2, ["afhsm fronts", "give a verb", "run, analyse, figure"]),
    ("a study's unknown verb", ["fronts", "draw"], 2, ["afhsm fronts", "'draw'", "run, analyse, figure"]),
    ("a renamed verb", ["robustness", "shard", "--level", "0"], 2, ["afhsm robustness", "'shard'", "afhsm robustness run"]),
    # run
    ("run: no --scenario", ["run", "--controller", "sm"], 2, ["afhsm run", "--scenario"]),
    ("run: unknown controller", ["run", "--scenario", "triangle", "--controller", "pid"], 2, ["--controller", "'pid'"]),
    ("run: unknown scenario", ["run", "--scenario", "nowhere", "--controller", "sm", "--out-json", "{out}/r.json"], 2, ["afhsm run", "'nowhere'"]),
    ("run: missing config", [*RUN, "--config", "{missing.yaml}"], 2, ["--config", "missing.yaml", "No such file"]),
    ("run: config is a folder", [*RUN, "--config", "{folder}"], 2, ["--config", "folder"]),
    ("run: garbage YAML config", [*RUN, "--config", "{garbage.yaml}"], 2, ["--config", "garbage.yaml", "not valid YAML"]),
    ("run: config is a list", [*RUN, "--saturation-check", "--config", "{list.yaml}"], 2, ["--config", "list.yaml", "mapping"]),
    ("run: negative rate in config", [*RUN, "--config", "{bad_rate.yaml}"], 2, ["--config", "control.rate_hz", "-5"]),
    ("run: text where a number goes in config", [*RUN, "--config", "{text_uncertainty.yaml}"], 2, ["--config", "uncertainty", "'lots'"]),
    ("run: bad --record", [*RUN, "--record", "often"], 2, ["--record", "'often'"]),
    ("run: non-numeric --zoom-at", [*RUN, "--zoom-at", "noon"], 2, ["--zoom-at", "'noon'"]),
    ("run: diverged", [*RUN, "--quiet", "--out-json", "{out}/r.json"], 1, ["afhsm run", "SimulationDiverged", "t=1.234"], ("afhsm.engine.run.simulate", _diverge)),
    # diagrams
    ("paper diagram: no --out", ["paper", "diagram"], 2, ["afhsm paper diagram", "--out"]),
    ("paper diagram: unknown format", ["paper", "diagram", "--out", "{out}", "--formats", "gif"], 2, ["afhsm paper diagram", "gif"]),
    ("paper diagram: non-numeric --theta-deg", ["paper", "diagram", "--out", "{out}", "--theta-deg", "steep"], 2, ["--theta-deg", "'steep'"]),
    ("paper diagram: unknown key in config", ["paper", "diagram", "--out", "{out}", "--config", "{unknown_key.yaml}"], 2, ["--config", "bogus_section"]),
    # figures
    ("paper figure: no run given", ["paper", "figure", "--scenario", "triangle", "--out", "{out}"], 2, ["afhsm paper figure", "--sm"]),
    ("paper figure: --npz without =", ["paper", "figure", "--scenario", "triangle", "--npz", "sm", "--out", "{out}"], 2, ["--npz", "'sm'"]),
    ("paper figure: missing NPZ", ["paper", "figure", "--scenario", "triangle", "--sm", "{missing.npz}", "--out", "{out}"], 2, ["--sm", "missing.npz"]),
    ("paper figure: empty NPZ", ["paper", "figure", "--scenario", "triangle", "--sm", "{empty.npz}", "--out", "{out}"], 2, ["--sm", "empty.npz"]),
    ("paper figure: garbage NPZ", ["paper", "figure", "--scenario", "triangle", "--afhsm", "{garbage.npz}", "--out", "{out}"], 2, ["--afhsm", "garbage.npz"]),
    ("paper figure: NPZ without keys", ["paper", "figure", "--scenario", "triangle", "--sm", "{no_keys.npz}", "--out", "{out}"], 2, ["--sm", "no_keys.npz", "no key"]),
    ("paper figure: bad --first-figure", ["paper", "figure", "--scenario", "triangle", "--sm", "{no_keys.npz}", "--first-figure", "three", "--out", "{out}"], 2, ["--first-figure", "'three'"]),
    # tables
    ("summary analyse: no runs", ["summary", "analyse", *OUT_CSV], 2, ["afhsm summary analyse", "runs"]),
    ("summary analyse: missing JSON", ["summary", "analyse", "{missing.json}", *OUT_CSV], 2, ["afhsm summary analyse", "missing.json"]),
    ("summary analyse: garbage JSON", ["summary", "analyse", "{garbage.json}", *OUT_CSV], 2, ["afhsm summary analyse", "garbage.json"]),
    ("summary analyse: JSON list", ["summary", "analyse", "{list.json}", *OUT_CSV], 2, ["list.json", "not an object"]),
    ("summary analyse: JSON without metrics", ["summary", "analyse", "{run.json}", "{no_metrics.json}", *OUT_CSV], 2, ["no_metrics.json", "'metrics'"]),
    ("summary analyse: file name too long", ["summary", "analyse", "{out}/" + "x" * 300 + ".json", *OUT_CSV], 2, ["afhsm summary analyse", "File name too long"]),
    ("summary analyse: folder as run", ["summary", "analyse", "{folder}", *OUT_CSV], 2, ["afhsm summary analyse", "folder"]),
    ("summary analyse: --out under a file", ["summary", "analyse", "{run.json}", "--out", "{afile}/t.csv"], 2, ["--out", "afile"]),
    ("summary analyse: --out is a folder", ["summary", "analyse", "{run.json}", "--out", "{out}"], 2, ["--out", "folder"]),
    ("summary analyse: failed computation", ["summary", "analyse", "{run.json}", *OUT_CSV], 1, ["afhsm summary analyse", "ZeroDivisionError"], ("afhsm.study.summary.table.summary_csv", _divide)),
    # summary-table
    ("summary render: no --out", ["summary", "render", "--summary", "{missing.csv}"], 2, ["afhsm summary render", "--out"]),
    ("summary render: missing CSV", ["summary", "render", "--summary", "{missing.csv}", "--out", "{out}/s.html"], 2, ["--summary", "missing.csv"]),
    ("summary render: other table", ["summary", "render", "--summary", "{wrong_columns.csv}", "--out", "{out}/s.html"], 2, ["--summary", "'scenario'"]),
    # errata, ablation, gain-rules, resolution, control-rate: a config first, then runs
    ("kernels compile: no --out", ["kernels", "compile"], 2, ["afhsm kernels compile", "--out"]),
    ("kernels compile: missing config", ["kernels", "compile", "--out", "{out}/k.json", "--config", "{missing.yaml}"], 2, ["--config", "missing.yaml"]),
    ("kernels compile: bad config", ["kernels", "compile", "--out", "{out}/k.json", "--config", "{bad_rate.yaml}"], 2, ["--config", "control.rate_hz", "-5"]),
    ("kernels compile: failed computation", ["kernels", "compile", "--out", "{out}/k.json"], 1, ["afhsm kernels compile", "RuntimeError", "constructed failure"], ("afhsm.engine.warmup.warm", _fail)),
    ("errata run: no --out", ["errata", "run"], 2, ["afhsm errata run", "--out"]),
    ("errata run: missing config", ["errata", "run", "--out", "{out}/e.json", "--config", "{missing.yaml}"], 2, ["--config", "missing.yaml"]),
    ("errata run: unknown scenario", ["errata", "run", "--out", "{out}/e.json", "--scenario", "nowhere"], 2, ["--scenario", "'nowhere'"]),
    ("ablation run: repeated waypoint", ["ablation", "run", *OUT_CSV, "--config", "{repeated_waypoint.yaml}"], 2, ["--config", "scenarios.triangle.waypoints"]),
    ("gain-rules run: empty config", ["gain-rules", "run", *OUT_CSV, "--config", "{empty.txt}"], 2, ["--config", "empty.txt", "mapping"]),
    ("resolution run: missing --gain-rules", ["resolution", "run", *OUT_CSV, "--gain-rules", "{missing.csv}"], 2, ["--gain-rules", "missing.csv"]),
    ("resolution run: --gain-rules of another table", ["resolution", "run", *OUT_CSV, "--gain-rules", "{wrong_columns.csv}"], 2, ["--gain-rules", "'rule'"]),
    ("resolution run: unknown gain rule", ["resolution", "run", *OUT_CSV, "--gain-rules", "{magic_rule.csv}"], 2, ["--gain-rules", "'magic'"]),
    ("control-rate run: no --out", ["control-rate", "run"], 2, ["afhsm control-rate run", "--out"]),
    ("control-rate run: garbage config", ["control-rate", "run", *OUT_CSV, "--config", "{garbage.yaml}"], 2, ["--config", "garbage.yaml"]),
    ("matched-effort run: no --out", ["matched-effort", "run"], 2, ["afhsm matched-effort run", "--out"]),
    ("matched-effort run: garbage config", ["matched-effort", "run", *OUT_CSV, "--config", "{garbage.yaml}"], 2, ["--config", "garbage.yaml"]),
    ("matched-effort run: unknown scenario", ["matched-effort", "run", *OUT_CSV, "--scenario", "nowhere"], 2, ["--scenario", "'nowhere'"]),
    # control-rate-figure
    ("control-rate figure: missing CSV", ["control-rate", "figure", "--table", "{missing.csv}", "--out", "{out}/c.png"], 2, ["--table", "missing.csv"]),
    ("control-rate figure: empty CSV", ["control-rate", "figure", "--table", "{empty.csv}", "--out", "{out}/c.png"], 2, ["--table", "no rows"]),
    ("control-rate figure: other table", ["control-rate", "figure", "--table", "{wrong_columns.csv}", "--out", "{out}/c.png"], 2, ["--table", "'rate_hz'"]),
    ("control-rate figure: text numbers", ["control-rate", "figure", "--table", "{text_rates.csv}", "--out", "{out}/c.png"], 2, ["--table", "'fast'"]),
    ("control-rate figure: bad config", ["control-rate", "figure", "--table", "{text_rates.csv}", "--out", "{out}/c.png", "--config", "{bad_rate.yaml}"], 2, ["--config", "rate_hz"]),
    # fronts, fronts-analyse, fronts-figure
    ("fronts run: no --scenario", ["fronts", "run", "--out", "{out}/f.csv"], 2, ["afhsm fronts run", "--scenario"]),
    ("fronts run: unknown scenario", ["fronts", "run", "--config", "{config}", "--scenario", "nowhere", "--out", "{out}/f.csv"], 2, ["--scenario", "'nowhere'"]),
    ("fronts analyse: garbage claims", ["fronts", "analyse", "--config", "{config}", "--claims", "{garbage.yaml}", "--out", "{out}", "{header_only_runs.csv}"], 2, ["--claims", "garbage.yaml"]),
    ("fronts analyse: missing resolution", ["fronts", "analyse", "--config", "{config}", "--claims", "{claims}", "--resolution", "{missing.csv}", "--out", "{out}", "{header_only_runs.csv}"], 2, ["--resolution", "missing.csv"]),
    ("fronts analyse: runs of another table", ["fronts", "analyse", "--config", "{config}", "--claims", "{claims}", "--out", "{out}", "{wrong_columns.csv}"], 2, ["wrong_columns.csv", "'gamma_scale'"]),
    ("fronts figure: missing runs", ["fronts", "figure", "--runs", "{missing.csv}", "--scenario", "triangle", "--out", "{out}/f.png"], 2, ["--runs", "missing.csv"]),
    ("fronts figure: no runs of the scenario", ["fronts", "figure", "--runs", "{header_only_runs.csv}", "--scenario", "triangle", "--out", "{out}/f.png"], 2, ["--runs", "'triangle'"]),
    ("fronts figure: non-numeric --plant-draws", ["fronts", "figure", "--runs", "{header_only_runs.csv}", "--scenario", "triangle", "--out", "{out}/f.png", "--plant-draws", "many"], 2, ["--plant-draws", "'many'"]),
    # multiverse renderers
    ("multiverse specification-curve: missing results", ["multiverse", "specification-curve", "--results", "{missing_dir}", "--out", "{out}/s.png"], 2, ["--results", "verdicts.csv"]),
    ("multiverse specification-curve: no verdicts", ["multiverse", "specification-curve", "--results", "{mv_empty}", "--out", "{out}/s.png"], 2, ["--results", "no rows"]),
    ("multiverse specification-curve: tables of another shape", ["multiverse", "specification-curve", "--results", "{mv_wrong}", "--out", "{out}/s.png"], 2, ["--results", "'claim'"]),
    ("multiverse figure: results is a file", ["multiverse", "figure", "--results", "{afile}", "--out", "{out}/m.png"], 2, ["--results", "afile"]),
    ("multiverse figure: no hold fractions", ["multiverse", "figure", "--results", "{mv_empty}", "--out", "{out}/m.png"], 2, ["--results", "no rows"]),
    ("multiverse figure: tables of another shape", ["multiverse", "figure", "--results", "{mv_wrong}", "--out", "{out}/m.png"], 2, ["--results", "'claim'"]),
    # readme-tables
    ("docs update: missing README", ["docs", "update", "--results", "{reference}", "--readme", "{missing_dir}/README.md"], 2, ["--readme", "README.md"]),
    ("docs update: missing results", ["docs", "update", "--results", "{missing_dir}", "--readme", "{no_markers.md}"], 2, ["--results", "missing_dir"]),
    ("docs update: README without blocks", ["docs", "update", "--results", "{reference}", "--readme", "{no_markers.md}", "--check"], 2, ["--readme", "no block"]),
    # robustness, robustness-figures
    ("robustness: no verb", ["robustness"], 2, ["afhsm robustness", "verb"]),
    ("robustness run: non-numeric --level", ["robustness", "run", "--config", "{config}", "--level", "high", "--shard", "0", "--out", "{out}/s.csv"], 2, ["--level", "'high'"]),
    ("robustness run: level out of range", ["robustness", "run", "--config", "{config}", "--level", "99", "--shard", "0", "--out", "{out}/s.csv"], 2, ["afhsm robustness", "level 99"]),
    ("robustness run: empty shard", ["robustness", "run", "--config", "{config}", "--level", "0", "--shard", "999", "--out", "{out}/s.csv"], 2, ["afhsm robustness", "shard 999"]),
    ("robustness analyse: missing shard", ["robustness", "analyse", "--config", "{config}", "--claims", "{claims}", "--out", "{out}/h.csv", "{missing.csv}"], 2, ["afhsm robustness", "missing.csv"]),
    ("robustness analyse: scalar claims", ["robustness", "analyse", "--config", "{config}", "--claims", "{scalars.yaml}", "--out", "{out}/h.csv", "{empty.csv}"], 2, ["--claims", "scalars.yaml"]),
    ("robustness gainmap: garbage resolution", ["robustness", "gainmap", "--config", "{config}", "--claims", "{claims}", "--out", "{out}/g.csv", "--resolution", "{wrong_columns.csv}"], 2, ["--resolution", "wrong_columns.csv"]),
    ("robustness baselines: garbage config", ["robustness", "baselines", "--config", "{garbage.yaml}", "--out", "{out}/b.csv"], 2, ["--config", "garbage.yaml"]),
    ("robustness saturation: list config", ["robustness", "saturation", "--config", "{list.yaml}", "--out", "{out}/s.csv"], 2, ["--config", "list.yaml"]),
    ("robustness theory: missing --sim-dir", ["robustness", "theory", "--config", "{config}", "--sim-dir", "{missing_dir}", "--out", "{out}/t.csv"], 2, ["--sim-dir", "missing_dir"]),
    ("robustness theory: empty NPZ", ["robustness", "theory", "--config", "{config}", "--sim-dir", "{sim_empty}", "--out", "{out}/t.csv"], 2, ["--sim-dir", "sim_empty", "No data left"]),
    ("robustness figure: missing config", ["robustness", "figure", "--config", "{missing.yaml}", "--out", "{out}", "--sim-dir", "{out}", "{missing.csv}"], 2, ["--config", "missing.yaml"]),
    ("robustness figure: no tables", ["robustness", "figure", "--config", "{config}", "--out", "{empty_results}", "--sim-dir", "{out}", "{missing.csv}"], 2, ["--out", "hold_fractions.csv"]),
    # estimator, estimator-figure
    ("estimator: no verb", ["estimator"], 2, ["afhsm estimator", "verb"]),
    ("estimator run: missing outputs", ["estimator", "run", "--config", "{config}"], 2, ["afhsm estimator run", "--out", "--out-table"]),
    ("estimator run: list config", ["estimator", "run", "--config", "{list.yaml}", *EST], 2, ["--config", "list.yaml"]),
    ("estimator run: --out is a file", ["estimator", "run", "--config", "{config}", *EST[2:], "--out", "{afile}"], 2, ["--out", "afile"]),
    ("estimator figure: missing data", ["estimator", "figure", "--data", "{missing.npz}", "--out", "{out}/e.png"], 2, ["--data", "missing.npz"]),
    ("estimator figure: empty data", ["estimator", "figure", "--data", "{empty.npz}", "--out", "{out}/e.png"], 2, ["--data", "empty.npz"]),
    ("estimator figure: not a zip", ["estimator", "figure", "--data", "{zipjunk.npz}", "--out", "{out}/e.png"], 2, ["--data", "zipjunk.npz"]),
    ("estimator figure: no meta", ["estimator", "figure", "--data", "{no_keys.npz}", "--out", "{out}/e.png"], 2, ["--data", "meta"]),
    # multiverse
    ("multiverse: no verb", ["multiverse"], 2, ["afhsm multiverse", "verb"]),
    ("multiverse design: missing assumptions", ["multiverse", "design", "--config", "{config}", "--assumptions", "{missing.yaml}", "--out", "{out}/d.csv"], 2, ["--assumptions", "missing.yaml"]),
    ("multiverse design: garbage assumptions", ["multiverse", "design", "--config", "{config}", "--assumptions", "{garbage.yaml}", "--out", "{out}/d.csv"], 2, ["--assumptions", "garbage.yaml"]),
    ("multiverse design: scalar assumptions", ["multiverse", "design", "--config", "{config}", "--assumptions", "{scalars.yaml}", "--out", "{out}/d.csv"], 2, ["--assumptions", "list of entries"]),
    ("multiverse run: missing design", ["multiverse", "run", "--config", "{config}", "--assumptions", "{assumptions}", "--design", "{missing.csv}", "--shard", "0", "--shards", "1", "--out", "{out}/r.csv"], 2, ["--design", "missing.csv"]),
    ("multiverse run: empty design", ["multiverse", "run", "--config", "{config}", "--assumptions", "{assumptions}", "--design", "{empty.csv}", "--shard", "0", "--shards", "1", "--out", "{out}/r.csv"], 2, ["--design", "no design column"]),
    ("multiverse run: plan for other shards", [*MV_RUN, "--shards", "2", "--plan", "{plan3.json}"], 2, ["--plan", "plan3.json", "3 shards", "--shards 2"]),
    ("multiverse run: plan of bad bounds", [*MV_RUN, "--shards", "1", "--plan", "{plan_bad_bounds.json}"], 2, ["plan_bad_bounds.json", "contiguous blocks"]),
    ("multiverse run: plan without bounds", [*MV_RUN, "--shards", "1", "--plan", "{plan_no_bounds.json}"], 2, ["plan_no_bounds.json", "bounds"]),
    ("multiverse run: garbage plan", [*MV_RUN, "--shards", "1", "--plan", "{garbage.json}"], 2, ["--plan", "garbage.json"]),
    ("multiverse design: --out-plan without --shards", ["multiverse", "design", "--config", "{config}", "--assumptions", "{assumptions}", "--out-plan", "{out}/p.json", "--out", "{out}/d.csv"], 2, ["--shards and --out-plan"]),
    ("multiverse design: zero shards", ["multiverse", "design", "--config", "{config}", "--assumptions", "{assumptions}", "--shards", "0", "--out-plan", "{out}/p.json", "--out", "{out}/d.csv"], 2, ["shards=0"]),
    ("multiverse run: non-numeric --shards", ["multiverse", "run", "--config", "{config}", "--assumptions", "{assumptions}", "--design", "{empty.csv}", "--shard", "0", "--shards", "two", "--out", "{out}/r.csv"], 2, ["--shards", "'two'"]),
    ("multiverse flips: --part out of range", ["multiverse", "flips", *MV_FLIPS, "--part", "5", "--parts", "2"], 2, ["afhsm multiverse", "--part 5"]),
    ("multiverse analyse: missing design", ["multiverse", "analyse", "--config", "{config}", "--assumptions", "{assumptions}", "--claims", "{claims}", "--design", "{missing.csv}", "--runs", "{empty.csv}", "--flips", "{empty.csv}", "--out", "{out}", "--out-variant", "{out}/v.yaml"], 2, ["--design", "missing.csv"]),
    ("multiverse one-change: garbage joint", ["multiverse", "one-change", "--config", "{config}", "--assumptions", "{assumptions}", "--claims", "{claims}", "--design", "{good_design.csv}", "--joint", "{garbage.json}", "--out", "{out}", "--out-variant", "{out}/v.yaml"], 2, ["--joint", "garbage.json"]),
    # provenance, reference
    ("report provenance: no --out", ["report", "provenance"], 2, ["afhsm report provenance", "--out"]),
    ("report provenance: --out under a file", ["report", "provenance", "--out", "{afile}/p.json"], 2, ["--out", "afile"]),
    ("reference: no verb", ["reference"], 2, ["afhsm reference", "verb"]),
    ("reference: unknown verb", ["reference", "publish"], 2, ["afhsm reference", "'publish'"]),
    ("reference: unknown variant", ["reference", "refresh-variant", "--variant", "nope", "--results", "{out}", "--reference", "{out}"], 2, ["afhsm reference", "'nope'"]),
    ("reference refresh: missing results", ["reference", "refresh", "--results", "{missing_dir}", "--figures", "{missing_dir}", "--reference", "{out}/ref"], 2, ["afhsm reference refresh", "missing_dir"]),
    ("reference compare: missing reference", ["reference", "compare", "--reference", "{missing_dir}", "--results", "{out}", "--out", "{out}/r.json"], 2, ["--reference", "manifest.json"]),
    # report, snakemake-report
    ("report render: no --assumptions", ["report", "render", "--config", "{config}", "--out", "{out}/r.html"], 2, ["afhsm report render", "--assumptions"]),
    ("report render: garbage config", ["report", "render", "--config", "{garbage.yaml}", "--assumptions", "{assumptions}", "--out", "{out}/r.html"], 2, ["--config", "garbage.yaml"]),
    ("report render: results without verdicts", ["report", "render", "--config", "{config}", "--assumptions", "{assumptions}", "--results", "{empty_results}", "--out", "{out}/r.html"], 2, ["--results", "paper_check.json"]),
    ("report snakemake: missing config", ["report", "snakemake", "--config", "{missing.yaml}", "--out", "{out}"], 2, ["--config", "missing.yaml"]),
    ("report snakemake: results without verdicts", ["report", "snakemake", "--config", "{config}", "--results", "{empty_results}", "--out", "{out}"], 2, ["--results", "paper_check.json"]),
    # paper-check
    ("paper-check: missing summary", [*PC, "--summary", "{missing.csv}"], 2, ["paper-check", "--summary", "missing.csv"]),
    ("paper-check: empty summary", [*PC, "--summary", "{empty.csv}"], 2, ["--summary", "empty"]),
    ("paper-check: summary of another table", [*PC, "--summary", "{wrong_columns.csv}"], 2, ["--summary", "missing column"]),
    ("paper-check: garbage claims", [*PC, "--summary", "{header_only_runs.csv}", "--claims", "{garbage.yaml}"], 2, ["--claims", "garbage.yaml"]),
    ("paper-check: config is a folder", [*PC, "--summary", "{header_only_runs.csv}", "--config", "{folder}"], 2, ["--config", "folder"]),
    ("paper-check: --gain-rules alone", [*PC, "--gain-rules", "{empty.csv}"], 2, ["paper-check", "--by-rule-csv"]),
    ("paper-check: unknown option", [*PC, "--strictly"], 2, ["paper-check", "--strictly"]),
    ("paper-check: garbage gate JSON", ["paper-check", "--gate", "{garbage.json}"], 2, ["--gate", "garbage.json"]),
    ("paper-check: gate JSON list", ["paper-check", "--gate", "{list.json}"], 2, ["--gate", "not an object"]),
    ("paper-check: gate without verdicts", ["paper-check", "--gate", "{verdicts.json}"], 2, ["--gate", "'verdicts'"]),
    ("paper-check: failed computation", [*PC], 1, ["paper-check", "RuntimeError", "constructed failure"], ("paper_check.cli.document", _fail)),
]  # fmt: skip


def _argv(template: list[str], files: dict, out: Path) -> list[str]:
    paths = files | {"out": str(out)}
    return [re.sub(r"\{([^{}]+)\}", lambda m: paths[m.group(1)], a) for a in template]


@pytest.fixture
def no_simulation(monkeypatch):
    """Any numba compilation raises: no bad call may start a simulation (or its gain design).
    The elementary functions (afhsm.numerics.detmath, compiled too) are what every table reader's numbers go
    through, a log scale or a ratio, not a simulation: compiling one of them is allowed."""
    from numba.core.dispatcher import Dispatcher

    original = Dispatcher._compile_for_args

    def guard(self, *args, **kwargs):
        if getattr(self, "py_func", None) is not None and self.py_func.__module__.startswith("afhsm.numerics.detmath."):
            return original(self, *args, **kwargs)
        raise _Guard("a bad call compiled a numba function (started a simulation)")

    monkeypatch.setattr(Dispatcher, "_compile_for_args", guard)


def call(argv: list[str]) -> int:
    """One command line in-process: ``paper-check ...`` or ``afhsm ...``; argparse's exit as its code."""
    if argv[:1] == ["paper-check"]:
        from paper_check.cli import main
    else:
        from afhsm.cli import main
    try:
        return main(argv[1:] if argv[:1] == ["paper-check"] else argv)
    except SystemExit as exc:  # argparse's usage errors
        return exc.code


def _command_of(argv: list[str]) -> tuple[str, ...]:
    """The command an argv calls: ``("paper-check",)``, ``("run",)``, ``("fronts", "run")``; ``()`` for none."""
    from afhsm.cli import STUDIES, VERBS

    if argv[:1] == ["paper-check"] or (argv and argv[0] in VERBS):
        return (argv[0],)
    if len(argv) > 1 and argv[0] in STUDIES and argv[1] in STUDIES[argv[0]]:
        return (argv[0], argv[1])
    return ()


def test_the_table_covers_every_command_and_both_codes():
    from afhsm.cli import leaves

    called = {_command_of(c[1]) for c in CASES}
    assert {*leaves(), ("paper-check",)} <= called, sorted(set(leaves()) - called)
    assert len({c[0] for c in CASES}) == len({tuple(c[1]) for c in CASES}) == len(CASES) >= 62
    codes = [c[2] for c in CASES]
    assert set(codes) == {1, 2} and codes.count(1) >= 1


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_call_is_one_short_message(case, files, tmp_path, monkeypatch, capsys, no_simulation):
    name, template, code, needles, *patch = case
    monkeypatch.delenv("AFHSM_DEBUG", raising=False)
    monkeypatch.delenv("AFHSM_CONFIG", raising=False)
    monkeypatch.chdir(tmp_path)  # the commands' relative defaults (results/, README.md) point here
    out = tmp_path / "out"
    out.mkdir()
    if patch:
        monkeypatch.setattr(*patch[0])
    if name == "paper-check: failed computation":
        (out / "pc.json").write_text("{}")  # a stale verdicts JSON: removed on the failure
    rc = call(_argv(template, files, out))
    err = capsys.readouterr().err
    assert rc == code, err
    assert "Traceback" not in err and "_Guard" not in err, err
    from afhsm.cli import STUDIES

    path = _command_of(template)
    prog = (
        "paper-check"
        if path == ("paper-check",)
        else f"afhsm {' '.join(path)}"
        if path
        else f"afhsm {template[0]}"
        if template[:1] and template[0] in STUDIES
        else "afhsm"
    )
    for needle in [prog, *needles]:
        assert needle in err, (needle, err)
    lines = err.strip().splitlines()
    assert lines and all(len(line) <= MAX_LINE for line in lines), err
    assert [p for p in out.rglob("*") if p.is_file()] == [], "a failed call left output files"


def _run(args: list[str], **env) -> subprocess.CompletedProcess:
    e = {k: v for k, v in os.environ.items() if k not in ("AFHSM_DEBUG", "AFHSM_CONFIG")}
    e["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), str(ROOT), e.get("PYTHONPATH", "")])
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=e | env, timeout=120)


def test_a_real_process_gets_the_message_and_no_traceback(files, tmp_path):
    res = _run(["-m", "afhsm", "summary", "analyse", files["garbage.json"], "--out", str(tmp_path / "t.csv")])
    assert res.returncode == 2, res.stderr
    assert res.stderr.startswith("afhsm summary analyse: error: ") and "garbage.json" in res.stderr
    assert "Traceback" not in res.stderr and len(res.stderr.splitlines()) == 1
    res = _run(["-m", "paper_check", "--summary", files["missing.csv"], "--json", str(tmp_path / "pc.json")])
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert res.stderr.startswith("paper-check: error: argument --summary: ") and "missing.csv" in res.stderr
    assert not (tmp_path / "t.csv").exists()


def test_debug_shows_the_traceback(files, tmp_path):
    args = ["-m", "afhsm", "summary", "analyse", files["garbage.json"], "--out", str(tmp_path / "t.csv")]
    for res in (_run([*args[:2], "--debug", *args[2:]]), _run(args, AFHSM_DEBUG="1")):
        assert res.returncode == 1, res.stderr  # Python's exit status of an uncaught exception
        assert "Traceback (most recent call last)" in res.stderr and "garbage.json" in res.stderr
    assert not (tmp_path / "t.csv").exists()


def test_debug_in_process_reraises(files, tmp_path, monkeypatch):
    monkeypatch.delenv("AFHSM_DEBUG", raising=False)
    from afhsm.cli import main

    with pytest.raises(ValueError, match="garbage.json"):
        main(["--debug", "summary", "analyse", files["garbage.json"], "--out", str(tmp_path / "t.csv")])
    assert (
        main(["summary", "analyse", files["garbage.json"], "--out", str(tmp_path / "t.csv")]) == 2
    )  # the flag does not stick


def test_long_values_and_messages_are_cut(files, tmp_path, monkeypatch, capsys):
    """A 600-character path shows at most 200 characters of it; a message quoting a whole table
    row is cut to one line of at most 400 characters, its head and tail kept."""
    from afhsm.study.summary import table as tables

    monkeypatch.delenv("AFHSM_DEBUG", raising=False)
    long = str(tmp_path.joinpath(*["x" * 50] * 12, "run.json"))
    assert call(["summary", "analyse", long, "--out", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("afhsm summary analyse: error: ") and "No such file" in err
    assert "x" * 201 not in err and len(err.strip()) <= MAX_LINE and err.count("\n") == 1

    def dump(rows):
        raise ValueError(f"row {rows[0]!r} " + "and so on, " * 500 + "END OF THE MESSAGE")

    monkeypatch.setattr(tables, "summary_csv", dump)
    assert call(["summary", "analyse", files["run.json"], "--out", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("afhsm summary analyse: error: row {'scenario': 'triangle'") and err.strip().endswith(
        "END OF THE MESSAGE"
    )
    assert len(err.strip()) <= MAX_LINE and err.count("\n") == 1 and not (tmp_path / "t.csv").exists()


def test_every_command_goes_through_the_one_wrapper():
    """Each command's main and paper-check's are wrapped by afhsm.plumbing._cli; no module keeps a
    copy of its own (an ``except (...) as exc: print(... error: {exc}); return 2``)."""
    import importlib

    import paper_check.cli
    from afhsm.cli import leaves, module_of

    for path in leaves():
        main = importlib.import_module(f"afhsm.{module_of(path)}").main
        assert getattr(main, "__wrapped__", None) is not None, path
    assert "afhsm.plumbing._cli" in Path(paper_check.cli.__file__).read_text()
    own = re.compile(r'print\(f?"[^"]*: error: |except \(ValueError')
    for p in [*(ROOT / "src" / "afhsm").rglob("*.py"), *(ROOT / "paper_check").rglob("*.py")]:
        if p.name != "_cli.py":
            assert not own.search(p.read_text()), p
