# Configuration checks and shared helpers.  The configuration is validated by
# afhsm.validate_config (JSON Schema config/schema.yaml plus the semantic checks
# JSON Schema cannot express) before any job is scheduled: a bad value stops the
# run here with a message naming the key and the value.
#
# Paths: every input, output and log is relative to the working directory, so a
# finished run moved or copied with its checkout (cp -a, an archive unpacked
# elsewhere) stays up to date.  Files of the checkout itself (notebooks, claims,
# assumptions) are reached through REPO, the checkout's path *relative to the
# working directory* ("." when Snakemake runs in the checkout).

import os
import re
import shlex
import sys

import yaml
from snakemake.io import report as report_file  # `report(` opening a line is the report directive

#: the checkout, relative to the working directory (never absolute: Snakemake records
#: each job's input paths, and an absolute one changes with the folder's name)
REPO = os.path.relpath(workflow.basedir)


def repo_path(*parts):
    """A file of the checkout, relative to the working directory ("paper_check/claims.yaml")."""
    return os.path.normpath(os.path.join(REPO, *parts))


def reference_files():
    """Every file of reference/: the reference check reruns when any of them changes."""
    root = repo_path("reference")
    return sorted(
        os.path.normpath(os.path.join(d, f)) for d, _, files in os.walk(root) for f in files if not f.startswith(".")
    )


#: the code jobs run is this checkout's code, whatever `pip install -e` pointed at:
#: the DAG imports it from here, and jobs get it first on PYTHONPATH (the environment
#: is not recorded by Snakemake; the code hashes below are)
_CODE_ROOTS = [os.path.join(workflow.basedir, "src"), workflow.basedir]
sys.path[:0] = [p for p in _CODE_ROOTS if p not in sys.path[:2]]
# every job's shell gets it first on PYTHONPATH, relative to the working directory (so a
# moved checkout stays up to date) and in the job script itself (so a cluster
# job sees it without relying on an exported environment); bash's strict mode kept
shell.prefix(
    "set -euo pipefail; "
    f"export PYTHONPATH={shlex.quote(repo_path('src'))}:{shlex.quote(REPO)}${{{{PYTHONPATH:+:$PYTHONPATH}}}}; "
)

import afhsm
from afhsm.plumbing.codehash import CodeTree
from afhsm.study.paper.figures import figure_specs
from afhsm.report.snakemake import figure_label, figure_subcategories, scenario_places
from afhsm.study.multiverse.figures import part_order
from afhsm.engine.provenance import computing_environment

try:
    # Snakemake's loader lets a repeated key win silently: read every config file again with the
    # strict loader (afhsm.plumbing.strict_yaml: a key twice in one mapping, on one line or two, or an alias
    # bomb is refused, naming the file and line).  A YTE template that the strict loader refuses is
    # read only by Snakemake (it is Python run by Snakemake): YTE renders a file that sets
    # `__use_yte__: true` at its top level, so that line, not a comment naming it, marks one.
    for _path in workflow.configfiles:
        try:
            afhsm.config.read_yaml(_path)
        except ValueError:
            with open(_path, encoding="utf-8", errors="replace") as _fh:
                _yte = re.search(r"(?m)^__use_yte__[ \t]*:[ \t]*(?:true|True|TRUE)[ \t]*(?:#.*)?$", _fh.read())
            if not _yte:
                raise
    # one validation: JSON Schema config/schema.yaml with its defaults, then the semantic checks
    _validated = afhsm.validate_config(dict(config))
    # and what the whole pipeline would cost, refused over its stated limit before any job
    from afhsm.study import workload as _workload

    _workload.check(_validated, _workload.choice_count(repo_path("config", "assumptions.yaml"), _validated))
except ValueError as exc:
    sys.stderr.write(f"\nconfig error: {exc}\n\n")
    raise SystemExit(1)
config.update(_validated)

SCENARIOS = list(config["scenarios"])
#: the subcategories of Snakemake's report under "5 Figures", named to sort in paper order
FIGURE_SUBCATEGORIES = figure_subcategories(config["scenarios"])
#: the scenario label of its other per-scenario results ("scenario 1 (triangle)"): scenario 1 first
SCENARIO_PLACES = scenario_places(config["scenarios"])
CONTROLLERS = list(config["controllers"])
NOTEBOOKS = ["walkthrough", "errata"]


wildcard_constraints:
    scenario="|".join(SCENARIOS),
    controller="|".join(CONTROLLERS),


#: the warm-up's output (compile_kernels in kernels.smk), what was compiled for (the cache key,
#: numba's target and version, each cached function's signatures), no timings or paths
KERNELS = "results/kernels.json"


def kernels_done():
    """The warm-up's marker as an input of every job that calls the project's compiled code: the job
    runs after the warm-up (numba's kernels compiled once).  A plain input, not ancient(): Snakemake
    does not check the own reasons (code hash, params) of the jobs downstream of a job that must
    run, and skips those behind an ancient input, so an edit to the model would rerun the warm-up
    alone (seen in tests/test_pipeline.py)."""
    return KERNELS


#: Code tracking by construction: a rule's code hash covers the transitive import
#: closure (module-level and function-level imports, found with ast) of the modules
#: it runs, within afhsm and paper_check.  Snakemake tracks params, so a change to any
#: module a job imports reruns that job, and only the jobs that import it.
CODE = CodeTree(
    {
        "afhsm": os.path.join(workflow.basedir, "src", "afhsm"),
        "paper_check": os.path.join(workflow.basedir, "paper_check"),
    }
)


def code_hash(*entry_modules, prune=()):
    """Hash of the import closure of ``entry_modules`` ("study.paper.figures" = afhsm.study.paper.figures,
    "run" = afhsm.engine.run; names under paper_check such as "paper_check.__main__" as they are).  ``prune`` names modules
    imported only by verbs the rule does not run; they are not followed.  The
    dispatcher afhsm.cli (``afhsm <study> <verb>``) only routes to the module and changes no
    output, so it is not hashed (adding a command must not rerun every job)."""
    h = CODE.hash(*entry_modules, prune=prune)
    CODE_CLOSURES[h] = CODE.closure(*entry_modules, prune=prune)  # what the hash covers (paper_check.smk)
    return h


#: code hash -> the modules it covers (equal hashes cover equal closures): the verdicts record,
#: per rule upstream of them, the modules of its code hash (paper_check.smk, paper_check.made_by)
CODE_CLOSURES = {}


def computed_by(*entry_modules, prune=()):
    """Versions of the computing packages (afhsm.engine.provenance.COMPUTING: numpy, scipy, numba with
    llvmlite and its target, SALib, matplotlib) that the same import closure imports: a param,
    so a changed version reruns exactly the jobs whose code computes with it, and a package
    no job's code imports reruns nothing."""
    return computing_environment(CODE.third_party(*entry_modules, prune=prune))


#: afhsm.study.robustness.runs runs several verbs; paper_check is imported only by
#: `analyse` / `gainmap`
ROBUST_CLAIMS_ONLY = ("paper_check",)


def script_code_hash(path):
    """Hash of the import closure of a script's (a notebook's) afhsm/paper_check imports."""
    return CODE.hash(*CODE.script_imports(path))


def script_computed_by(path):
    """:func:`computed_by` for a script: its own third-party imports and its closure's."""
    return computing_environment(CODE.script_third_party(path))


def figure_files(scenario, exts=("png", "pdf")):
    """Output paths of a scenario's 10 figures (fig03.png ... for the paper's)."""
    first = config["scenarios"][scenario].get("first_figure")
    return [f"figures/{spec[3]}.{ext}" for spec in figure_specs(scenario, first) for ext in exts]


#: where `afhsm report snakemake` writes the run-dependent texts of Snakemake's report
SNAKEMAKE_REPORT_DIR = "results/snakemake_report"
_SHOWS = {
    "xy": "XY path",
    "pose": "pose",
    "error": "tracking error",
    "tau": "generalised force",
    "wheel": "wheel torques",
}


def generated_caption(stem):
    """Caption of a scenario figure, written by the snakemake_report job (absolute: the report
    directive resolves captions against the rule file's folder, the file lives in the working directory)."""
    return os.path.abspath(os.path.join(SNAKEMAKE_REPORT_DIR, "captions", f"{stem}.rst"))


def scenario_figure_outputs(scenario):
    """A scenario's figure files, each PNG marked for Snakemake's report with its own caption and labels."""
    out = []
    for spec in figure_specs(scenario, config["scenarios"][scenario].get("first_figure")):
        number, kind, axis, stem, _title = spec
        labels = {
            # Snakemake sorts the results by their labels as text: two digits put Fig 03 before Fig 10
            "figure": figure_label(spec, scenario, config["scenarios"]),
            "scenario": scenario,
            "shows": _SHOWS[kind] + (f" {axis}" if axis else ""),
        }
        out.append(
            report_file(
                f"figures/{stem}.png",
                caption=generated_caption(stem),
                category="5 Figures",
                # the wheel torques (no paper number) after every paper figure
                subcategory=FIGURE_SUBCATEGORIES[scenario if number else "additions"],
                labels=labels,
            )
        )
        out.append(f"figures/{stem}.pdf")
        out.append(f"figures/{stem}.data.json")  # what the PNG shows (afhsm.render.figdata)
    return out


def snakemake_report_outputs():
    """What the snakemake_report job writes: the landing page, the verdict table, one caption per figure."""
    captions = [
        os.path.join(SNAKEMAKE_REPORT_DIR, "captions", f"{spec[3]}.rst")
        for sc in SCENARIOS
        for spec in figure_specs(sc, config["scenarios"][sc].get("first_figure"))
    ]
    verdicts = report_file(
        os.path.join(SNAKEMAKE_REPORT_DIR, "verdicts.csv"),
        caption=os.path.join(
            workflow.basedir, "workflow", "report", "tables", "verdicts.rst"
        ),  # called from any rule file
        category="1 Verdicts",
        labels={"table": "verdicts"},
    )
    return [os.path.join(SNAKEMAKE_REPORT_DIR, "workflow.rst"), verdicts] + captions


def caption_templates():
    """The caption templates the snakemake_report job reads (workflow/report/)."""
    names = ["workflow.rst", "wheel_torques.rst", "scenario_figure.rst", "snakemake_report.css"]
    for sc in SCENARIOS:
        names += [f"fig{s[0]:02d}.rst" for s in figure_specs(sc, config["scenarios"][sc].get("first_figure")) if s[0]]
    return [repo_path("workflow", "report", n) for n in names]


def all_figures():
    diagrams = [f"figures/fig0{k}.{ext}" for k in (1, 2) for ext in ("png", "pdf")]
    studies = (
        ["figures/control_rate.png"] + [f"figures/fronts_{sc}.png" for sc in SCENARIOS] + ["figures/fronts_matrix.png"]
    )  # beyond the paper
    return diagrams + [f for sc in SCENARIOS for f in figure_files(sc)] + studies
