"""Loading and validating the replication's configuration.

There is one configuration file, ``config/config.yaml`` at the repository root,
validated by ``config/schema.yaml`` (JSON Schema 2020-12).  The package reads the
same file (``afhsm.simulate("convex", "afhsm")`` uses it), so the pipeline and the
library never hold two copies of a parameter.  A wheel build ships the two files
inside the package (``pyproject.toml``: force-include), an editable install reads
them from the source tree.  ``AFHSM_CONFIG`` may name another file.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any

import yaml

from ._cli import shorten
from .model import RobotParams, set_table2_defaults

__all__ = ["default_config", "load_config", "validate_config", "config_path", "config_hash"]

_PKG = Path(__file__).resolve().parent


def _locate(name: str) -> Path:
    for cand in (_PKG.parents[1] / "config" / name, _PKG / "_data" / name):
        if cand.is_file():
            return cand
    raise FileNotFoundError(f"cannot find config/{name} next to the afhsm package ({_PKG})")


def config_path() -> Path:
    """Path of the default configuration (``AFHSM_CONFIG`` overrides)."""
    env = os.environ.get("AFHSM_CONFIG")
    return Path(env) if env else _locate("config.yaml")


@functools.lru_cache(maxsize=1)
def _schema() -> dict:
    with open(_locate("schema.yaml")) as fh:
        return yaml.safe_load(fh)


def _fill_defaults(schema: dict, node: Any, root: dict) -> None:
    """Insert schema ``default`` values into ``node`` in place (recursively)."""
    if "$ref" in schema:
        ref = schema["$ref"].removeprefix("#/").split("/")
        target = root
        for part in ref:
            target = target[part]
        schema = target
    if not isinstance(node, dict) or schema.get("type") != "object":
        return
    for key, sub in schema.get("properties", {}).items():
        if key not in node and "default" in sub:
            node[key] = copy.deepcopy(sub["default"])
        if key in node:
            _fill_defaults(sub, node[key], root)
    extra = schema.get("additionalProperties")
    if isinstance(extra, dict):
        for key, val in node.items():
            if key not in schema.get("properties", {}):
                _fill_defaults(extra, val, root)


def _where(path) -> str:
    return ".".join(str(p) for p in path) or "<root>"


def _check_finite(node: Any, path: list) -> None:
    if isinstance(node, dict):
        for k, v in node.items():
            _check_finite(v, path + [k])
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _check_finite(v, path + [i])
    elif isinstance(node, float) and not math.isfinite(node):
        raise ValueError(f"config key '{_where(path)}' = {node!r} is not a finite number")


def validate_config(cfg: dict) -> dict:
    """Validate a configuration and fill in schema defaults.

    Returns a validated deep copy.  Raises ``ValueError`` naming the offending
    key and value for any schema violation, non-finite number, repeated
    consecutive waypoint, or a psi that makes T(w) rank-deficient.
    """
    import jsonschema

    if not isinstance(cfg, dict):
        raise ValueError(f"config must be a mapping, got {type(cfg).__name__}")
    cfg = copy.deepcopy(cfg)
    schema = _schema()
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        err = errors[0]
        raise ValueError(
            # cut: the value of a section is the whole section
            f"invalid config key '{_where(err.absolute_path)}' = {shorten(repr(err.instance), 80)}: "
            f"{shorten(err.message, 200)}"
        )
    _check_finite(cfg, [])
    _fill_defaults(schema, cfg, schema)
    for name, sc in cfg["scenarios"].items():
        wp = sc["waypoints"]
        for i in range(1, len(wp)):
            if wp[i] == wp[i - 1]:
                raise ValueError(
                    f"config key 'scenarios.{name}.waypoints.{i}' = {wp[i]!r} repeats the previous "
                    "waypoint (zero chord length, no time can be assigned)"
                )
    rules = cfg["multiverse"]["gain_rules"]
    if rules[0] != "fair":
        raise ValueError(
            f"config key 'multiverse.gain_rules' = {rules!r}: the fair rule comes first (the headline verdicts)"
        )
    RobotParams.from_config(cfg["robot"])  # raises on degenerate psi
    return cfg


def raw_default_config() -> dict:
    """The default YAML as written, unvalidated (used to seed RobotParams defaults)."""
    with open(config_path()) as fh:
        return yaml.safe_load(fh)


# RobotParams() is Table 2 as written in the default configuration: the values are handed
# to the model here, where the configuration is read (afhsm.model does not import this module)
set_table2_defaults(raw_default_config()["robot"])


@functools.lru_cache(maxsize=4)
def _load_cached(path: str, mtime: float) -> dict:
    with open(path) as fh:
        raw = yaml.safe_load(fh)
    return validate_config(raw)


def load_config(path: str | os.PathLike | None = None) -> dict:
    """Read and validate a YAML configuration (default: :func:`config_path`).

    Raises ``ValueError`` naming the file for malformed YAML or a value the schema
    rejects, ``OSError`` (``FileNotFoundError``, ...) when the file cannot be read.
    """
    p = Path(path) if path is not None else config_path()
    try:
        return copy.deepcopy(_load_cached(str(p.resolve()), p.stat().st_mtime))
    except yaml.YAMLError as exc:
        raise ValueError(f"config {p}: not valid YAML: {exc}") from exc
    except ValueError as exc:
        raise ValueError(f"config {p}: {exc}") from exc


def default_config() -> dict:
    """The validated default configuration (``config/config.yaml``)."""
    return load_config(None)


def config_hash(cfg: dict) -> str:
    """SHA-256 of the canonical JSON form of a configuration (provenance)."""
    blob = json.dumps(cfg, sort_keys=True, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
