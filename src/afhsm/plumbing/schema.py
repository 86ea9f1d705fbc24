"""Where the configuration files live, and the schema's defaults.

The lowest layer of the package reads ``config/config.yaml``'s schema, so that the
physics (:class:`afhsm.physics.controllers.ControllerSpec`'s defaults) takes its
defaults from the one place they are written without importing :mod:`afhsm.config`,
which imports the physics to hand it Table 2.
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path

from .strict_yaml import load_yaml

__all__ = ["locate", "load_schema", "schema_default"]

#: the package folder, src/afhsm (this module lives in afhsm/plumbing)
_PKG = Path(__file__).resolve().parents[1]


def locate(name: str) -> Path:
    """``config/<name>`` at the repository root (an editable install), else the copy a wheel ships
    in ``afhsm/_data``."""
    for cand in (_PKG.parents[1] / "config" / name, _PKG / "_data" / name):
        if cand.is_file():
            return cand
    raise FileNotFoundError(f"cannot find config/{name} next to the afhsm package ({_PKG})")


@functools.lru_cache(maxsize=1)
def load_schema() -> dict:
    """``config/schema.yaml``, parsed once."""
    return load_yaml(locate("schema.yaml"))


def schema_default(key: str):
    """The schema's default of a dotted key (``"control.sigma"``): the one place a default is
    written (lists come back as tuples, for frozen dataclasses)."""
    node = load_schema()
    for part in key.split("."):
        node = node["properties"][part]
    value = copy.deepcopy(node["default"])
    return tuple(value) if isinstance(value, list) else value
