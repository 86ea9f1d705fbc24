# Configuration checks and shared helpers.  The configuration is validated by
# afhsm.validate_config (JSON Schema config/schema.yaml plus the semantic checks
# JSON Schema cannot express) before any job is scheduled: a bad value stops the
# run here with a message naming the key and the value.

import os
import sys

import yaml
from snakemake.utils import validate

import afhsm
from afhsm.figures import figure_specs

try:
    _validated = afhsm.validate_config(dict(config))
except ValueError as exc:
    sys.stderr.write(f"\nconfig error: {exc}\n\n")
    raise SystemExit(1)
validate(config, os.path.join(workflow.basedir, "config", "schema.yaml"))  # Snakemake's own check, fills defaults
config.update(_validated)

SCENARIOS = list(config["scenarios"])
CONTROLLERS = list(config["controllers"])
NOTEBOOKS = ["walkthrough", "errata"]
REPO = workflow.basedir


wildcard_constraints:
    scenario="|".join(SCENARIOS),
    controller="|".join(CONTROLLERS),


#: the package modules each kind of job depends on: a change to one of them reruns the
#: jobs that use it (Snakemake tracks params), and only those (a figure change never
#: reruns a simulation)
SIM_MODULES = ["config", "model", "trajectory", "fuzzy", "controllers", "_kernel", "simulate", "metrics", "cli", "fullrate"]


def code_hash(*modules):
    import hashlib

    h = hashlib.sha256()
    pkg = os.path.dirname(afhsm.__file__)
    for m in sorted(set(modules)):
        with open(os.path.join(pkg, f"{m}.py"), "rb") as fh:
            h.update(m.encode() + b"\0" + fh.read())
    return h.hexdigest()[:16]


def figure_files(scenario, exts=("png", "pdf")):
    """Output paths of a scenario's 10 figures (fig03.png ... for the paper's)."""
    first = config["scenarios"][scenario].get("first_figure")
    return [f"figures/{spec[3]}.{ext}" for spec in figure_specs(scenario, first) for ext in exts]


def all_figures():
    diagrams = [f"figures/fig0{k}.{ext}" for k in (1, 2) for ext in ("png", "pdf")]
    return diagrams + [f for sc in SCENARIOS for f in figure_files(sc)]
