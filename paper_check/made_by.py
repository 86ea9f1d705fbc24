"""What made the verdicts: the code of every job upstream of them, and the configuration.

The pipeline's ``paper_check`` job is given (``--made-by``) the code roots of the checkout
and, per rule upstream of the verdicts, the modules of its code hash (the import closure
of :mod:`afhsm.plumbing.codehash`, the same that Snakemake tracks as the rule's ``code`` param), and
(``--config-sources``) the config files Snakemake merged with the ``--config`` values.  It
records in the verdicts JSON, field ``made_by``:

* ``code.roots``: package -> folder (relative to the working directory);
* ``code.rules``: rule -> ``{"hash", "modules"}``, the hash computed as
  :meth:`afhsm.plumbing.codehash.CodeTree.hash` does, from the source the job ran with;
* ``config_hash``: :func:`afhsm.config.config_hash` of the configuration file judged
  (``results/config.yaml``), which every run JSON's ``meta.config_hash`` must equal;
* ``config_sources``: the config files (in the order Snakemake applied them) and the
  ``--config`` values, which must give that same config hash when merged and validated.

Every reader (the gate, the reports: :func:`paper_check.check.recompute`) hashes the same
modules of the checkout again and merges the same config files again.  A difference means
the results were not made by the code or the config there now and is refused (exit 2),
naming the rule or the files, both hashes and the command that makes them agree.  Without
``--made-by`` (paper-check run by hand) the record covers paper-check's own code.

What is caught, and what is not
-------------------------------
* ``snakemake --touch`` after a change of code, config, params or inputs: refused by the
  workflow's onstart hook before anything is touched (exit 1, the rules and both config
  hashes named); ``--touch --no-hooks`` is refused when the Snakefile is parsed.
* A code edit not yet rerun (or touched past the hook, e.g. through the Python API with
  hooks off): the gate and the reports refuse the verdicts, naming each rule's two code
  hashes; Snakemake already recorded the new hashes in such a touch, so the command named
  is ``snakemake --cores 2 --forcerun <rules>``.  Only the rules upstream of the verdicts are
  recorded: an edit of a figure's code is Snakemake's to rerun (its own code param).
* An edit of a config file the run was made from (config/config.yaml, its --configfile):
  the gate refuses, naming both config hashes.  A real ``snakemake`` (same --configfile)
  reruns effective_config (its params change) and everything after it.
* results/config.yaml remade while the runs are not (their ``meta.config_hash`` differs):
  refused by the touch hook, by the gate (the judged config changed after the check) and by
  a new evaluation.
* Not caught: a config file never given to the run (``--configfile rate500.yaml`` given only to
  a touch that got past the hook): the verdicts cannot know it.  The hook refuses that touch,
  and the next ``snakemake --configfile rate500.yaml`` lists every job.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .inputs import InputError

__all__ = ["default_spec", "parse_spec", "parse_sources", "sources_hash", "compute", "check", "check_runs"]

#: a package's folders of non-Python source, hashed with it (afhsm.plumbing.codehash.TEMPLATE_DIRS)
_TEMPLATE_DIRS = ("templates",)


def default_spec() -> dict:
    """paper-check's own code (paper_check.cli and its import closure), of the imported packages."""
    import afhsm
    from afhsm.plumbing.codehash import CodeTree

    roots = {"afhsm": Path(afhsm.__file__).parent, "paper_check": Path(__file__).parent}
    tree = CodeTree({k: str(v) for k, v in roots.items()})
    return {
        "roots": {k: v.resolve().as_posix() for k, v in roots.items()},  # the installed packages, wherever run
        "rules": {"paper-check": tree.closure("paper_check.cli")},
    }


def parse_spec(text: str) -> dict:
    """The ``--made-by`` argument: JSON ``{"roots": {pkg: dir}, "rules": {rule: [module, ...]}}``."""
    return _checked_spec(_json_argument(text, "--made-by"), "--made-by")


def _json_argument(text: str, arg: str) -> Any:
    """The JSON value of a command-line argument; not JSON is an :class:`InputError` naming ``arg``."""
    try:
        return json.loads(text)
    except ValueError as exc:
        raise InputError(f"{arg}: not JSON: {exc}") from None


def _checked_spec(spec: Any, where: str) -> dict:
    if not isinstance(spec, dict) or not isinstance(spec.get("roots"), dict) or not isinstance(spec.get("rules"), dict):
        raise InputError(f"{where}: expected an object with 'roots' (package -> folder) and 'rules'")
    for name, mods in spec["rules"].items():
        mods = mods.get("modules") if isinstance(mods, dict) else mods
        if not isinstance(mods, list) or not mods or not all(isinstance(m, str) for m in mods):
            raise InputError(f"{where}: rule {name!r} needs a non-empty list of modules")
    return spec


def _module_file(roots: Mapping[str, str], name: str) -> Path | None:
    top, *rest = name.split(".")
    if top not in roots:
        return None
    base = Path(roots[top], *rest)
    for cand in (base.with_name(base.name + ".py"), base / "__init__.py"):
        if cand.is_file():
            return cand
    return None


def _templates(path: Path) -> list[Path]:
    if path.name != "__init__.py":
        return []
    out = []
    for sub in _TEMPLATE_DIRS:
        for folder, dirs, files in os.walk(path.parent / sub):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            out += [Path(folder, f) for f in files if not f.endswith((".pyc", ".tmp"))]
    return sorted(out, key=lambda p: os.fspath(p))


def _hash(roots: Mapping[str, str], modules: list[str]) -> str:
    """sha256 (16 hex digits) of the modules' names and sources, as :meth:`CodeTree.hash`;
    a module whose file is gone hashes as missing."""
    h = hashlib.sha256()
    for m in sorted(modules):
        path = _module_file(roots, m)
        if path is None:
            h.update(m.encode() + b"\0<missing>\0")
            continue
        h.update(m.encode() + b"\0" + path.read_bytes() + b"\0")
        for t in _templates(path):
            rel = os.path.relpath(t, path.parent).replace(os.sep, "/")
            h.update(f"{m}:{rel}".encode() + b"\0" + t.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def parse_sources(text: str) -> dict:
    """``--config-sources``: JSON ``{"files": [path, ...], "overrides": {...}}``, the config files
    Snakemake merged (in the order it applied them) and the ``--config`` values applied last."""
    return _checked_sources(_json_argument(text, "--config-sources"), "--config-sources")


def _checked_sources(src: Any, where: str) -> dict:
    if (
        not isinstance(src, dict)
        or not isinstance(src.get("files"), list)
        or not all(isinstance(f, str) for f in src["files"])
        or not isinstance(src.get("overrides", {}), dict)
    ):
        raise InputError(f"{where}: expected an object with 'files' (a list of paths) and 'overrides' (an object)")
    return {"files": list(src["files"]), "overrides": dict(src.get("overrides", {}))}


def _update(d: Any, u: Mapping) -> dict:
    """Snakemake's merge of config files (snakemake.utils.update_config): mappings merged, values replaced."""
    d = dict(d) if isinstance(d, Mapping) else {}
    for k, v in u.items():
        d[k] = _update(d.get(k, {}), v) if isinstance(v, Mapping) else v
    return d


def sources_hash(sources: Mapping) -> str:
    """:func:`afhsm.config.config_hash` of the configuration the recorded config files give now
    (merged as Snakemake merges them, then validated as the Snakefile validates it)."""
    from afhsm.config import config_hash, validate_config
    from afhsm.plumbing.strict_yaml import load_yaml

    cfg: dict = {}
    for f in sources["files"]:
        try:
            doc = load_yaml(f)
        except Exception as exc:  # missing, unreadable, refused by the strict loader
            raise InputError(f"config file {f} (one the verdicts were made from): {exc}") from None
        cfg = _update(cfg, doc or {})
    cfg = _update(cfg, sources.get("overrides") or {})
    try:
        return config_hash(validate_config(cfg))
    except ValueError as exc:
        raise InputError(f"config files {', '.join(sources['files'])}: {exc}") from None


def compute(spec: Mapping, config: str | Path) -> dict:
    """The ``made_by`` record of ``spec`` from the source on disk now, and the config file's hash."""
    roots = dict(spec["roots"])
    rules = {}
    for name, mods in sorted(spec["rules"].items()):
        mods = sorted(mods["modules"] if isinstance(mods, dict) else mods)
        rules[name] = {"hash": _hash(roots, mods), "modules": mods}
    return {"config_hash": config_hash_of(config), "code": {"roots": roots, "rules": rules}}


def config_hash_of(config: str | Path) -> str:
    """:func:`afhsm.config.config_hash` of a configuration file as the runs load it."""
    from afhsm.config import config_hash, load_config

    try:
        return config_hash(load_config(Path(config)))
    except (OSError, ValueError) as exc:
        raise InputError(f"config {config}: {exc}") from None


def check(recorded: Any, where: str, config: str | Path) -> dict:
    """Recompute a recorded ``made_by`` from the checkout now; InputError naming every rule whose
    code hash differs (both hashes, the modules that changed) and the command that makes them agree."""
    if not isinstance(recorded, dict) or not isinstance(recorded.get("code"), dict):
        raise InputError(f"{where}: no field 'made_by' (what code made the verdicts): rerun paper_check")
    spec = _checked_spec(recorded["code"], f"{where}: field 'made_by.code'")
    now = compute(spec, config)
    changed = []
    for name, rec in spec["rules"].items():
        got = now["code"]["rules"].get(name, {}).get("hash")
        if not isinstance(rec, dict) or rec.get("hash") != got:
            changed.append((name, rec.get("hash") if isinstance(rec, dict) else None, got))
    if changed:
        name, was, got = changed[0]
        more = f" (+{len(changed) - 1} rules)" if len(changed) > 1 else ""
        rules = " ".join(sorted(n for n, _, _ in changed if n != "paper-check")) or "paper_check"
        raise InputError(
            f"{where}: made by other code: rule {name} code hash {was} recorded, {got} in this checkout{more}; "
            f"to make them agree: snakemake --cores 2 --forcerun {rules}"
        )
    if recorded.get("config_sources") is not None:
        src = _checked_sources(recorded["config_sources"], f"{where}: field 'made_by.config_sources'")
        now["config_sources"] = src
        given = sources_hash(src)
        if given != now["config_hash"]:
            extra = " ".join(src["files"][1:])
            raise InputError(
                f"{where}: made with config hash {now['config_hash']} ({config}), but its config files "
                f"({', '.join(src['files'])}) give {given} now; make them agree: snakemake --cores 2"
                + (f" --configfile {extra}" if extra else "")
            )
    if recorded.get("config_hash") != now["config_hash"]:
        raise InputError(
            f"{where}: made with config hash {recorded.get('config_hash')}, but {config} has "
            f"{now['config_hash']} now; make them agree: snakemake --cores 2 --forcerun effective_config"
        )
    return now


def check_runs(runs, config_hash: str, config: str | Path) -> None:
    """Every run JSON's ``meta.config_hash`` is the configuration's (the run was made with it)."""
    for r in runs:
        r = Path(r)
        if r.suffix != ".json":
            continue
        try:
            meta = json.loads(r.read_text(encoding="utf-8")).get("meta")
        except (OSError, UnicodeDecodeError, ValueError, AttributeError) as exc:
            raise InputError(f"run {r}: cannot read its meta: {exc}") from None
        got = meta.get("config_hash") if isinstance(meta, dict) else None
        if got is not None and got != config_hash:
            raise InputError(
                f"run {r} was made with config hash {got}, but {config} has {config_hash} (not rerun after a "
                "config change: snakemake --touch?); make them agree: snakemake --cores 2 --forcerun effective_config"
            )
