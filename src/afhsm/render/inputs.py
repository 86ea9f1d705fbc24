"""The declared results the report and the studies' report sections read: the runs of the configuration
(never a glob) and the CSV tables."""

from __future__ import annotations

from pathlib import Path


def declared_runs(cfg: dict, results: Path, ext: str) -> list[Path]:
    """The runs the pipeline declares, ``results/sim/<scenario>_<controller>.<ext>`` for the
    configuration's scenarios and controllers: never a glob, so a stray file of an earlier
    configuration cannot enter the report (a missing one is an error naming it)."""
    paths = [results / "sim" / f"{sc}_{ctl}.{ext}" for sc in cfg["scenarios"] for ctl in cfg["controllers"]]
    for p in paths:
        if not p.is_file():
            raise FileNotFoundError(f"the run {p.as_posix()!r} of this configuration is missing")
    return paths


def read_csv(path: Path) -> list[dict]:
    import csv

    with open(path) as fh:
        return list(csv.DictReader(fh))
