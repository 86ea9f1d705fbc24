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
import re
import reprlib
from pathlib import Path
from typing import Any

from .physics.model import RobotParams
from .physics.trajectory import run_seconds  # the length of a run, by the trajectory's own time rule
from .plumbing.schema import load_schema, locate, schema_default
from .plumbing.strict_yaml import MAX_NODES, StrictYAMLError, load_yaml

__all__ = [
    "ValidatedConfig",
    "resolve_config",
    "with_seed",
    "get_key",
    "set_key",
    "default_config",
    "default_robot",
    "load_config",
    "validate_config",
    "config_path",
    "config_hash",
    "EXECUTION_KEYS",
    "read_yaml",
    "schema_default",
    "MAX_NODES",
    "MAX_RUN_STEPS",
    "MAX_RECORD_SAMPLES",
    "MESSAGE_CHARS",
]

# MAX_NODES (afhsm.plumbing.strict_yaml): most values (mappings, lists and scalars, aliases expanded) a
# configuration may hold, in its file and as validated: the default has about 400 and the largest
# variant about 600, so this leaves room for any hand-written study while refusing an alias bomb
# before JSON Schema walks it (a 352-byte file expands to 1e9)
#: most plant RK4 steps one closed-loop run may take (run length x control rate x substeps):
#: 5000 times the paper's run (40 s at 1 kHz); its cost per step is in docs/performance.md
MAX_RUN_STEPS = 200_000_000
#: most recorded samples of one run (steps / record_every): each holds the kernel's recorded
#: columns (``afhsm.engine._kernel.NREC``, 74) as float64, so 1.5 million samples are about 0.9 GB
#: (a test keeps ``NREC * 8 * MAX_RECORD_SAMPLES`` under 1 GiB); the paper's runs record 4000
MAX_RECORD_SAMPLES = 1_500_000
#: longest quotation of a value in an error message
MESSAGE_CHARS = 200
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9-]*")  # scenario names: file names and shell words


class _NotYAML(ValueError):
    """A file that does not parse as YAML; the message is the reason (line and key), not the file."""


def _parse_yaml(path: str | os.PathLike):
    """The file parsed by :func:`afhsm.plumbing.strict_yaml.load_yaml` (a repeated key, an alias bomb refused)."""
    try:
        return load_yaml(path)
    except StrictYAMLError as exc:
        raise _NotYAML(_cut(exc.reason, 400)) from None


def read_yaml(path: str | os.PathLike):
    """Parse a YAML file with :func:`afhsm.plumbing.strict_yaml.load_yaml`; ``ValueError`` names the file,
    line and key."""
    try:
        return _parse_yaml(path)
    except _NotYAML as exc:
        raise ValueError(f"config {os.fspath(path)}: {exc}") from None


def _cut(text: str, n: int = MESSAGE_CHARS) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _short(value) -> str:
    """``repr(value)`` cut to :data:`MESSAGE_CHARS` without building the whole repr."""
    r = reprlib.Repr()  # keyword arguments only from Python 3.12
    r.maxstring = r.maxother = MESSAGE_CHARS
    r.maxlevel, r.maxdict, r.maxlist = 3, 8, 8
    return _cut(r.repr(value))


def _count_nodes(node, limit: int) -> int:
    """Values in ``node`` (shared sub-trees counted each time they are used), stopping past ``limit``."""
    n, todo = 0, [node]
    while todo and n <= limit:
        x = todo.pop()
        n += 1
        if isinstance(x, dict):
            todo.extend(x.keys())
            todo.extend(x.values())
        elif isinstance(x, list):
            todo.extend(x)
    return n


def config_path() -> Path:
    """Path of the default configuration (``AFHSM_CONFIG`` overrides; empty or not a file is
    refused, naming the variable: :func:`afhsm.plumbing.envvars.existing_file`)."""
    from .plumbing.envvars import existing_file

    return existing_file("AFHSM_CONFIG") or locate("config.yaml")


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


def _schema_message(err) -> str:
    """One schema violation as a message naming the key and quoting (a cut of) the value."""
    where = list(err.absolute_path)
    if err.validator == "additionalProperties" and isinstance(err.instance, dict):
        allowed = err.schema.get("properties", {})
        unknown = [k for k in err.instance if k not in allowed]
        if unknown:
            key = _where(where + [unknown[0]])
            return _cut(f"unknown config key '{key}' (allowed here: {', '.join(sorted(map(str, allowed)))})", 400)
    if err.validator == "propertyNames":
        bad = next((k for k in err.instance if not isinstance(k, str) or not _NAME.fullmatch(k)), None)
        return f"invalid config key '{_where(where)}': name {_short(bad)} must match {_NAME.pattern}"
    # jsonschema's own message quotes the whole instance: keep only what follows it
    msg = err.message
    text = repr(err.instance)[: MESSAGE_CHARS + 1] if not isinstance(err.instance, dict | list) else None
    if text is not None and msg.startswith(text):
        msg = msg[len(text) :].lstrip()
    elif isinstance(err.instance, dict | list):
        msg = f"{err.validator} {_short(err.validator_value)}"
    return f"invalid config key '{_where(where)}' = {_short(err.instance)}: {_cut(msg)}"


def _check_cross(cfg: dict) -> None:
    """What no single key can say: names, figure numbers, the transient window, the work of a run."""
    names = cfg["scenarios"]
    for name in names:
        if not _NAME.fullmatch(name):  # JSON Schema's pattern lets "sq\n" through ($ before a newline)
            raise ValueError(f"config key 'scenarios': name {_short(name)} must match {_NAME.pattern} in full")
    figs: dict = {}
    for name, sc in names.items():
        if "first_figure" in sc:
            figs.setdefault(sc["first_figure"], []).append(name)
    for number, who in figs.items():
        if len(who) > 1:
            raise ValueError(
                f"config key 'scenarios.*.first_figure' = {number}: given to {len(who)} scenarios "
                f"({', '.join(who)}); each scenario's figures need their own numbers"
            )
    ctl = cfg["control"]
    transient = cfg["metrics"]["transient_s"]
    grid, settle = cfg["metrics"]["grid_s"], cfg["metrics"]["settle_s"]
    if grid > settle:
        raise ValueError(
            f"config key 'metrics.grid_s' = {grid!r}: longer than metrics.settle_s = {settle!r}, so the "
            "settled window could start only on every other span it judges"
        )
    for name in names:
        run_s = run_seconds(cfg, name)
        if transient >= run_s:
            raise ValueError(
                f"config key 'metrics.transient_s' = {transient!r}: not shorter than the {name} run "
                f"({run_s:.6g} s with the hold), so no sample would be judged after the transient"
            )
        steps = run_s * ctl["rate_hz"] * ctl["substeps"]
        if steps > MAX_RUN_STEPS:
            raise ValueError(
                f"config: one {name} run would take {steps:.3g} plant steps ({run_s:.6g} s x "
                f"control.rate_hz {ctl['rate_hz']!r} x control.substeps {ctl['substeps']!r}), over the "
                f"limit of {MAX_RUN_STEPS:.0e} (about 90 s of one core per run)"
            )
        samples = run_s * ctl["rate_hz"] / cfg["simulation"]["record_every"]
        if samples > MAX_RECORD_SAMPLES:
            raise ValueError(
                f"config: one {name} run would record {samples:.3g} samples (control.rate_hz "
                f"{ctl['rate_hz']!r}, simulation.record_every {cfg['simulation']['record_every']!r}), over "
                f"the limit of {MAX_RECORD_SAMPLES:.2g} (about 1 GiB of time series)"
            )


def _digest(cfg: dict) -> bytes:
    """A fingerprint of the whole nested content of ``cfg`` (its ``repr``: keys in order, types
    such as tuple against list and int against float kept apart, floats exactly)."""
    return hashlib.blake2b(repr(cfg).encode(), digest_size=16).digest()


class ValidatedConfig(dict):
    """A configuration as :func:`validate_config` returns it: schema-checked, defaults filled in.

    :func:`validate_config` and :func:`resolve_config` return a ``ValidatedConfig`` given one
    unchanged (the same object), so a configuration validated once (the multiverse validates each
    point once) is not walked by JSON Schema again on every ``Setup.build`` of it.  The type, not
    a marker key or a ``validated=True`` flag, says that it was validated.

    Reading it is reading a ``dict``.  Changing it is allowed but makes it raw input again: the
    instance keeps a fingerprint of its content taken at validation, and one whose content no
    longer matches is validated again as any plain mapping would be (so a value mutated after
    validation is never let through unchecked).  Copies (``copy.copy``, ``copy.deepcopy``,
    ``dict(cfg)``) are plain ``dict`` objects, raw input like any other.  Pickling keeps the
    type and the fingerprint (a worker process does not validate a point again).
    """

    __slots__ = ("_fingerprint",)

    def __init__(self, *args, **kwargs):  # only validate_config (and with_seed) construct one
        super().__init__(*args, **kwargs)
        self._fingerprint = _digest(self)

    def is_intact(self) -> bool:
        """Whether the content is still what was validated (see the class docstring)."""
        try:
            return _digest(self) == self._fingerprint
        except Exception:  # noqa: BLE001 - a value whose repr fails: not what was validated
            return False

    def __copy__(self) -> dict:
        return dict(self)

    def __deepcopy__(self, memo) -> dict:
        return copy.deepcopy(dict(self), memo)

    def __reduce__(self):
        return (_restore_validated, (dict(self), self._fingerprint))


def _restore_validated(content: dict, fingerprint: bytes) -> ValidatedConfig:
    """Unpickle a :class:`ValidatedConfig` (content and fingerprint as pickled, not re-taken)."""
    out = ValidatedConfig.__new__(ValidatedConfig)
    dict.update(out, content)
    out._fingerprint = fingerprint
    return out


def with_seed(cfg: ValidatedConfig, seed: int) -> ValidatedConfig:
    """``cfg`` with ``realism.seed`` set to ``seed``, still validated, without validating it again.

    Parameters
    ----------
    cfg : ValidatedConfig
        A validated configuration (as :func:`validate_config` returns it).
    seed : int
        The new seed of the realism noise: any integer >= 0 (the schema's only condition on
        ``realism.seed``, which no cross-check reads).

    Returns
    -------
    ValidatedConfig
        A shallow copy of ``cfg`` with a new ``realism`` section.

    Raises
    ------
    TypeError
        If ``cfg`` is not an intact :class:`ValidatedConfig`.
    ValueError
        If ``seed`` is not an integer >= 0.

    Examples
    --------
    >>> from afhsm.config import default_config, with_seed
    >>> cfg = default_config()
    >>> with_seed(cfg, cfg["realism"]["seed"] + 1)["realism"]["seed"] == cfg["realism"]["seed"] + 1
    True
    """
    if not (isinstance(cfg, ValidatedConfig) and cfg.is_intact()):
        raise TypeError("with_seed needs a ValidatedConfig (the output of validate_config), unchanged")
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ValueError(f"realism.seed must be an integer >= 0, got {seed!r}")
    return ValidatedConfig(dict(cfg, realism={**cfg["realism"], "seed": int(seed)}))


def get_key(cfg: dict, key: str):
    """The value at the dotted ``key`` of ``cfg`` (``"control.sigma"``); ``KeyError(key)`` if absent.

    Examples
    --------
    >>> get_key({"control": {"sigma": 0.1}}, "control.sigma")
    0.1
    """
    node = cfg
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(key)
        node = node[part]
    return node


def set_key(cfg: dict, key: str, value) -> None:
    """Set the dotted ``key`` of ``cfg`` to ``value`` in place (its parents must exist); a
    :class:`ValidatedConfig` so changed is raw input again.

    Examples
    --------
    >>> cfg = {"control": {"sigma": 0.1}}
    >>> set_key(cfg, "control.sigma", 0.0)
    >>> cfg
    {'control': {'sigma': 0.0}}
    """
    *parents, last = key.split(".")
    node = cfg
    for p in parents:
        node = node[p]
    node[last] = value


def validate_config(cfg: dict) -> ValidatedConfig:
    """Validate a configuration and fill in schema defaults.

    Returns a validated deep copy (a :class:`ValidatedConfig`); an intact
    ``ValidatedConfig`` is returned unchanged.  Raises ``ValueError`` naming the offending key and
    quoting its value (cut to :data:`MESSAGE_CHARS`) for any schema violation,
    non-finite number, repeated consecutive waypoint, psi that makes T(w)
    rank-deficient, scenario name, repeated figure number, transient window not
    shorter than a run, or run over :data:`MAX_RUN_STEPS` / :data:`MAX_RECORD_SAMPLES`.
    """
    import jsonschema

    if isinstance(cfg, ValidatedConfig):
        if cfg.is_intact():
            return cfg  # already the output of this function
        cfg = dict(cfg)  # changed since: raw input again
    if not isinstance(cfg, dict):
        raise ValueError(f"config must be a mapping, got {type(cfg).__name__}")
    if _count_nodes(cfg, MAX_NODES) > MAX_NODES:
        raise ValueError(
            f"config holds more than {MAX_NODES} values (YAML aliases expanded): not a configuration "
            "(the default holds about 400)"
        )
    cfg = copy.deepcopy(cfg)
    schema = load_schema()
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: [str(p) for p in e.absolute_path])
    if errors:
        raise ValueError(_schema_message(errors[0]))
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
    _check_cross(cfg)
    RobotParams.from_config(cfg["robot"])  # raises on degenerate psi
    return ValidatedConfig(cfg)


@functools.lru_cache(maxsize=4)
def _load_cached(path: str, mtime: float) -> dict:
    """The validated configuration in file ``path`` (a plain ``dict``, never handed out: callers
    get a copy); a ``ValueError`` says why, not which file."""
    return dict(validate_config(_parse_yaml(path)))


def load_config(path: str | os.PathLike | None = None) -> ValidatedConfig:
    """Read and validate a YAML configuration (default: :func:`config_path`).

    Returns a fresh :class:`ValidatedConfig` on each call (the file is validated once per
    path and modification time).  Raises ``ValueError`` naming the file (as given) once for
    malformed YAML or a value the schema rejects, ``OSError`` (``FileNotFoundError``, ...) when
    the file cannot be read.
    """
    p = Path(path) if path is not None else config_path()
    try:
        return ValidatedConfig(copy.deepcopy(_load_cached(str(p.resolve()), p.stat().st_mtime)))
    except ValueError as exc:  # neither the parse nor the validation names the file: name it here
        raise ValueError(f"config {p}: {exc}") from exc


def default_config() -> ValidatedConfig:
    """The validated default configuration (``config/config.yaml``, or ``AFHSM_CONFIG``)."""
    return load_config(None)


def resolve_config(config: ValidatedConfig | dict | str | os.PathLike | None = None) -> ValidatedConfig:
    """The validated configuration that ``config`` names: the one door from "a config, a file or
    nothing" to a :class:`ValidatedConfig`.

    Parameters
    ----------
    config : ValidatedConfig, dict, str, os.PathLike or None
        ``None``: the default configuration (:func:`default_config`).  A ``str`` or path: that
        YAML file (:func:`load_config`; an empty string is a file name, not "absent").  A
        :class:`ValidatedConfig` left unchanged since its validation: itself.  Any other
        ``dict`` (a plain one, a copy or a changed ``ValidatedConfig``): validated
        (:func:`validate_config`).

    Returns
    -------
    ValidatedConfig
        Schema-checked, with the schema's defaults filled in.

    Raises
    ------
    ValueError
        If the configuration is invalid (the message names the key; for a file also the file)
        or ``config`` is of none of the types above ("config must be a mapping").
    OSError
        If the file cannot be read (``FileNotFoundError``, ...).

    See Also
    --------
    load_config, validate_config, ValidatedConfig

    Examples
    --------
    >>> from afhsm.config import ValidatedConfig, config_path, resolve_config
    >>> cfg = resolve_config(None)  # the default configuration
    >>> isinstance(cfg, ValidatedConfig)
    True
    >>> resolve_config(cfg) is cfg  # validated once, not again
    True
    >>> resolve_config(config_path()) == cfg  # a file
    True
    >>> raw = dict(cfg, uncertainty=0.25)  # a plain dict: validated again
    >>> resolve_config(raw)["uncertainty"]
    0.25
    >>> resolve_config({"uncertainty": "high"})
    Traceback (most recent call last):
    ...
    ValueError: invalid config key ...
    """
    if config is None:
        return default_config()
    if isinstance(config, (str, os.PathLike)):
        return load_config(config)
    return validate_config(config)


def default_robot() -> RobotParams:
    """:class:`afhsm.physics.model.RobotParams` of the default configuration: paper Table 2 as
    written in ``config/config.yaml`` (``RobotParams.from_config(cfg["robot"])`` for another)."""
    return RobotParams.from_config(default_config()["robot"])


#: keys that say how the work is split into Snakemake jobs, not what is computed: the results
#: do not depend on them (tests/test_multiverse.py, tests/test_robustness.py), so
#: :func:`config_hash` leaves them out and a run split otherwise is the same experiment
EXECUTION_KEYS = (("multiverse", "shards"), ("robustness", "shard_size"))


def config_hash(cfg: dict) -> str:
    """SHA-256 of the canonical JSON form of a configuration without its :data:`EXECUTION_KEYS` (provenance)."""
    cfg = dict(cfg)
    for section, key in EXECUTION_KEYS:
        if isinstance(cfg.get(section), dict) and key in cfg[section]:
            cfg[section] = {k: v for k, v in cfg[section].items() if k != key}
    blob = json.dumps(cfg, sort_keys=True, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
