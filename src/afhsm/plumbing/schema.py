"""Where the configuration files live, and the schema's defaults.

The lowest layer of the package reads ``config/config.yaml``'s schema, so that the
physics (:class:`afhsm.physics.controllers.ControllerSpec`'s defaults) takes its
defaults from the one place they are written without importing :mod:`afhsm.config`,
which imports the physics to hand it Table 2.

A default is written once, in ``config/config.yaml``: the schema marks a key that takes
one with ``default: "@config.yaml"`` (:data:`FROM_CONFIG`), and :func:`load_schema` puts
``config.yaml``'s value there.  Only an object's ``default: {}`` (fill it, then its keys)
is written in the schema itself.
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path

from .strict_yaml import load_yaml

__all__ = ["FROM_CONFIG", "locate", "load_schema", "resolve_defaults", "schema_default"]

#: a schema default written as this string is ``config/config.yaml``'s value of that key
FROM_CONFIG = "@config.yaml"

#: the package folder, src/afhsm (this module lives in afhsm/plumbing)
_PKG = Path(__file__).resolve().parents[1]


def locate(name: str) -> Path:
    """``config/<name>`` at the repository root (an editable install), else the copy a wheel ships
    in ``afhsm/_data``."""
    for cand in (_PKG.parents[1] / "config" / name, _PKG / "_data" / name):
        if cand.is_file():
            return cand
    raise FileNotFoundError(f"cannot find config/{name} next to the afhsm package ({_PKG})")


def resolve_defaults(schema: dict, config: dict) -> dict:
    """``schema`` with every ``default: "@config.yaml"`` replaced by ``config``'s value of that key.

    The key is the chain of ``properties`` names from the root.  Raises ``ValueError`` naming
    the key where ``config`` lacks it, and where the marker sits anywhere else (under
    ``additionalProperties``, ``$defs``, an array's ``items``): no key names a value there.

    Examples
    --------
    >>> s = {"properties": {"a": {"type": "object", "default": {},
    ...                           "properties": {"b": {"type": "number", "default": "@config.yaml"}}}}}
    >>> resolve_defaults(s, {"a": {"b": 0.5}})["properties"]["a"]["properties"]["b"]["default"]
    0.5
    >>> resolve_defaults(s, {"a": {}})
    Traceback (most recent call last):
    ...
    ValueError: schema default of 'a.b' is "@config.yaml", but config.yaml has no key 'a.b'
    """
    out = copy.deepcopy(schema)

    def along(node: dict, cfg, path: list[str]) -> None:
        for name, sub in node.get("properties", {}).items():
            key = path + [name]
            value = cfg.get(name, _MISSING) if isinstance(cfg, dict) else _MISSING
            if sub.get("default") == FROM_CONFIG:
                if value is _MISSING:
                    raise ValueError(
                        f'schema default of {".".join(key)!r} is "{FROM_CONFIG}", but config.yaml has no key '
                        f"{'.'.join(key)!r}"
                    )
                sub["default"] = copy.deepcopy(value)
            along(sub, value, key)

    along(out, config, [])
    left = _markers(out, "")
    if left:
        raise ValueError(f'schema default "{FROM_CONFIG}" at {left[0]!r} is not a key\'s (not under properties)')
    return out


_MISSING = object()


def _markers(node, where: str) -> list[str]:
    """JSON-pointer-like places of every unresolved :data:`FROM_CONFIG` default left in ``node``."""
    if isinstance(node, dict):
        found = [where or "/"] if node.get("default") == FROM_CONFIG else []
        return found + [p for k, v in node.items() for p in _markers(v, f"{where}/{k}")]
    if isinstance(node, list):
        return [p for i, v in enumerate(node) for p in _markers(v, f"{where}/{i}")]
    return []


@functools.lru_cache(maxsize=1)
def load_schema() -> dict:
    """``config/schema.yaml``, parsed once, its defaults taken from ``config/config.yaml``
    (:func:`resolve_defaults`)."""
    return resolve_defaults(load_yaml(locate("schema.yaml")), load_yaml(locate("config.yaml")))


def schema_default(key: str):
    """The schema's default of a dotted key (``"control.sigma"``): the one place a default is
    written (lists come back as tuples, for frozen dataclasses)."""
    node = load_schema()
    for part in key.split("."):
        node = node["properties"][part]
    value = copy.deepcopy(node["default"])
    return tuple(value) if isinstance(value, list) else value
