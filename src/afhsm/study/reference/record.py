"""Writing reference/: a default run's tables, JSON and figure data (refresh) and a variant's files."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from ...config import config_hash, load_config
from ...plumbing._io import atomic_write_json
from .files import JSONS, KEPT, TABLES, _figures, _sha


def refresh(results: Path, figdir: Path, reference: Path) -> dict:
    """Copy this run's tables and figure data into ``reference/`` and write its manifest."""
    results, figdir, reference = Path(results), Path(figdir), Path(reference)
    for rel in list(TABLES) + list(JSONS) + list(KEPT):
        src = results / rel
        if src.is_file():
            (reference / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, reference / rel)
    (reference / "figures").mkdir(parents=True, exist_ok=True)
    data = {}
    for p in sorted(figdir.glob("*.data.json")):
        shutil.copyfile(p, reference / "figures" / p.name)
        data[p.name.replace(".data.json", ".png")] = p.name
    prov = json.loads((results / "provenance.json").read_text()) if (results / "provenance.json").is_file() else {}
    manifest = {
        "config_hash": config_hash(load_config(results / "config.yaml")),
        "figures": _figures(figdir),
        "figure_data": data,
        "python": prov.get("python"),
        "cpu": prov.get("cpu"),
        "numba_target": prov.get("numba_target"),
        "packages": prov.get("packages"),
    }
    atomic_write_json(reference / "manifest.json", manifest)
    return manifest


#: files of a variant's run kept under reference/variants/<name>/ (README's variant tables)
VARIANT_FILES = {
    "multiverse_rules": (
        "multiverse/hold_fractions_by_rule.csv",
        "multiverse/flip_points_by_rule.csv",
        "multiverse/joint.json",
    ),
    "fronts_robust": ("fronts/runs.csv", "fronts/dominance.csv", "fronts/all_hold_pairs.csv"),
}


def _merged(base: dict, over: dict) -> dict:
    """``over`` merged into ``base`` key by key (nested mappings merged, other values replaced):
    how Snakemake merges a ``--configfile`` over the Snakefile's configuration."""
    out = dict(base)
    for k, v in over.items():
        out[k] = _merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def variant_config_hash(name: str | None, repo: Path | None = None) -> str:
    """The config hash a run of variant ``name`` (None: the default run) would record today:
    ``config/config.yaml`` with the variant merged over it, validated with its defaults, as the
    pipeline's ``results/config.yaml`` holds it.  Compared with a committed run's manifest, it
    says whether that run was made under today's configuration."""
    from ...config import read_yaml, validate_config

    repo = Path(repo) if repo is not None else Path(__file__).resolve().parents[4]
    cfg = read_yaml(repo / "config" / "config.yaml")
    if name is not None:
        cfg = _merged(cfg, read_yaml(repo / "config" / "variants" / f"{name}.yaml"))
    return config_hash(validate_config(cfg))


def refresh_variant(name: str, results: Path, reference: Path) -> dict:
    """Copy a variant run's result files into ``reference/variants/<name>/`` with a manifest.

    The manifest records the variant file's sha256 and the hash of the run's resolved
    config, so that a table README quotes from it names the run that made it.
    """
    if name not in VARIANT_FILES:
        raise ValueError(f"unknown variant {name!r}; expected one of {sorted(VARIANT_FILES)}")
    results = Path(results)
    variant = Path(__file__).resolve().parents[4] / "config" / "variants" / f"{name}.yaml"
    missing = [rel for rel in VARIANT_FILES[name] if not (results / rel).is_file()]
    if missing:
        raise FileNotFoundError(f"variant {name!r}: {results} has no {missing} (run the variant first)")
    out = Path(reference) / "variants" / name
    for rel in VARIANT_FILES[name]:
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(results / rel, out / rel)
    manifest = {
        "variant": f"config/variants/{name}.yaml",
        "variant_sha256": _sha(variant) if variant.is_file() else None,
        "config_hash": config_hash(load_config(results / "config.yaml")),
        "files": {rel: _sha(out / rel) for rel in VARIANT_FILES[name]},
    }
    atomic_write_json(out / "manifest.json", manifest)
    return manifest
