"""One source of truth: config.yaml, its schema defaults, RobotParams, the assumptions table."""

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import afhsm
from afhsm.physics.model import RobotParams

ROOT = Path(__file__).resolve().parents[1]
RAW = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
SCHEMA = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())
ASSUMPTIONS = yaml.safe_load((ROOT / "config" / "assumptions.yaml").read_text())


def _leaves(node, prefix=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, f"{prefix}{k}.")
    else:
        yield prefix[:-1]


def _schema_defaults(schema, node=None, prefix=""):
    node = schema if node is None else node
    for k, sub in node.get("properties", {}).items():
        if "default" in sub and not isinstance(sub["default"], dict):
            yield f"{prefix}{k}", sub["default"]
        if sub.get("type") == "object":
            yield from _schema_defaults(schema, sub, f"{prefix}{k}.")


def _get(cfg, key):
    for part in key.split("."):
        cfg = cfg[part]
    return cfg


def test_every_config_value_has_a_source():
    listed = {e["key"] for e in ASSUMPTIONS}

    def covered(k):  # an entry may cover a whole mapping (e.g. uncertainty_direction)
        return any(k == e or k.startswith(e + ".") for e in listed)

    missing = [k for k in _leaves(RAW) if not covered(k)]
    assert not missing, f"config keys without an entry in config/assumptions.yaml: {missing}"
    pending = {e["key"] for e in ASSUMPTIONS if e.get("pending")}  # ranges declared before the key lands
    # conventions of the verdicts declared here with their value, read from this file by their reader
    # (verdicts.practical_band: paper_check), not keys of config.yaml: they change no run
    own = {e["key"] for e in ASSUMPTIONS if e.get("read_by") and "value" in e}
    pending |= own
    assert not [k for k in own if any(k == x or x.startswith(k + ".") for x in _leaves(RAW))], "declared twice"
    stale = [e for e in listed - pending if not any(k == e or k.startswith(e + ".") for k in _leaves(RAW))]
    assert not stale, f"assumptions.yaml lists keys that config.yaml does not have: {stale}"
    for e in ASSUMPTIONS:
        assert e["source"] in ("paper", "assumption", "paper (corrected)"), e
        if e["source"] != "paper":
            assert e.get("reason"), f"{e['key']}: an assumption or correction needs a reason"


def test_schema_defaults_are_written_once_in_config_yaml():
    """The schema holds no second copy of a parameter: every default of a key is the marker
    ``"@config.yaml"``, and the schema the package reads has config.yaml's value there."""
    from afhsm.plumbing.schema import FROM_CONFIG, load_schema

    literal = [(k, d) for k, d in _schema_defaults(SCHEMA) if d != FROM_CONFIG]
    assert not literal, f"schema.yaml writes defaults of its own (write them in config.yaml): {literal}"
    resolved = dict(_schema_defaults(load_schema()))
    assert len(resolved) == len(list(_schema_defaults(SCHEMA))) > 70
    for key, default in resolved.items():
        assert default == _get(RAW, key) and type(default) is type(_get(RAW, key)), key
    assert resolved["control.adaptation_rate"] == 2.0 and resolved["fronts.box_corners"] is False


def test_a_schema_default_with_no_config_value_is_refused_by_its_key():
    from afhsm.plumbing.schema import FROM_CONFIG, resolve_defaults

    leaf = {"type": "number", "default": FROM_CONFIG}
    schema = {"properties": {"control": {"type": "object", "default": {}, "properties": {"sigma": leaf}}}}
    assert (
        resolve_defaults(schema, {"control": {"sigma": 0.25}})["properties"]["control"]["properties"]["sigma"][
            "default"
        ]
        == 0.25
    )
    assert schema["properties"]["control"]["properties"]["sigma"]["default"] == FROM_CONFIG  # input untouched
    with pytest.raises(ValueError, match=r"'control.sigma'.*config.yaml has no key 'control.sigma'"):
        resolve_defaults(schema, {"control": {}})
    with pytest.raises(ValueError, match=r"'control.sigma'"):
        resolve_defaults(schema, {})
    # a marker where no key names a value (a pattern's schema) is refused, not left as the string
    odd = {"properties": {"scenarios": {"type": "object", "additionalProperties": {"properties": {"speed": leaf}}}}}
    with pytest.raises(ValueError, match=r"/properties/scenarios/additionalProperties/properties/speed"):
        resolve_defaults(odd, {"scenarios": {}})


def test_default_robot_is_table2_from_the_config():
    p = afhsm.config.default_robot()
    for k in ("r", "l", "d", "m1", "m2", "I1", "I2"):
        assert getattr(p, k) == RAW["robot"][k]
    assert p.psi == math.radians(RAW["robot"]["psi_deg"])


def test_robotparams_holds_no_copy_of_table2():
    """Table 2 is handed in where the configuration is loaded: every field must be given."""
    assert all(
        f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        for f in dataclasses.fields(RobotParams)
    )
    with pytest.raises(TypeError):
        RobotParams()


#: imports afhsm.physics.model without the package's __init__ (which imports afhsm.config), records
#: the model's data (module-level values, RobotParams' field defaults, what RobotParams()
#: gives), imports afhsm.config, then loads it again from another file (argv[1]; its robot
#: differs), and prints the three records
_MODEL_STATE = """
import dataclasses, importlib, importlib.util, json, os, sys, types

spec = importlib.util.find_spec("afhsm")
pkg = types.ModuleType("afhsm")
pkg.__path__ = list(spec.submodule_search_locations)
sys.modules["afhsm"] = pkg
model = importlib.import_module("afhsm.physics.model")


def state():
    data = {k: repr(v) for k, v in vars(model).items() if not k.startswith("__") and not callable(v)
            and not isinstance(v, types.ModuleType)}
    defaults = [(f.name, repr(f.default), repr(f.default_factory)) for f in dataclasses.fields(model.RobotParams)]
    try:
        made = repr(model.RobotParams())
    except Exception as exc:  # noqa: BLE001 - which error is part of the record
        made = type(exc).__name__
    return {"data": data, "defaults": defaults, "RobotParams()": made}


out = [state()]
assert "afhsm.config" not in sys.modules
config = importlib.import_module("afhsm.config")
out.append(state())
os.environ["AFHSM_CONFIG"] = sys.argv[1]
importlib.reload(config)
config.load_config()
out.append(state())
print(json.dumps(out))
"""


def test_importing_the_config_does_not_change_the_model(tmp_path):
    other = dict(RAW, robot=dict(RAW["robot"], d=2 * RAW["robot"]["d"]))
    path = tmp_path / "other.yaml"
    path.write_text(yaml.safe_dump(other))
    env = dict(os.environ)
    env.pop("AFHSM_CONFIG", None)
    res = subprocess.run(
        [sys.executable, "-c", _MODEL_STATE, str(path)], capture_output=True, text=True, env=env, timeout=300
    )
    assert res.returncode == 0, res.stderr[-3000:]
    before, imported, reloaded = json.loads(res.stdout.splitlines()[-1])
    assert before["data"], "no module-level data recorded: the probe is not looking at afhsm.physics.model"
    assert imported == before
    assert reloaded == before


def test_default_config_is_valid_and_names_the_paper_scenarios():
    cfg = afhsm.default_config()
    assert set(cfg["scenarios"]) >= {"triangle", "convex"}
    assert cfg["uncertainty"] == 0.6
    assert len(cfg["scenarios"]["triangle"]["waypoints"]) == 11 and len(cfg["scenarios"]["convex"]["waypoints"]) == 21


def test_simulate_defaults_read_the_pipeline_config(monkeypatch, tmp_path):
    """afhsm.simulate('convex', 'afhsm') uses config/config.yaml; AFHSM_CONFIG overrides it."""
    raw = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    raw["uncertainty"] = 0.1
    alt = tmp_path / "alt.yaml"
    alt.write_text(yaml.safe_dump(raw))
    monkeypatch.setenv("AFHSM_CONFIG", str(alt))
    assert afhsm.default_config()["uncertainty"] == 0.1


@pytest.mark.parametrize("bad", [{"uncertainty": 0.6, "extra_key": 1}, ["not", "a", "mapping"]])
def test_unknown_or_malformed_config_rejected(bad):
    with pytest.raises(ValueError):
        afhsm.validate_config(bad)


def test_controller_defaults_are_the_schemas():
    """One source for a default: ControllerSpec's defaults of configured settings are read from the schema."""
    from afhsm.physics.controllers import ControllerSpec
    from afhsm.plumbing.schema import load_schema

    spec = ControllerSpec("afhsm")
    props = load_schema()["properties"]
    assert spec.eta == props["control"]["properties"]["adaptation_rate"]["default"]
    assert spec.sigma == props["control"]["properties"]["sigma"]["default"]
    assert spec.tau_wheel_max == props["control"]["properties"]["tau_wheel_max"]["default"]
    assert list(spec.centres) == props["control"]["properties"]["fuzzy_centres"]["default"]
    assert spec.surface == props["control"]["properties"]["surface"]["default"]
    assert spec.adaptation == props["control"]["properties"]["adaptation"]["default"]
    assert spec.wheel_speed == props["friction"]["properties"]["wheel_speed"]["default"]
    src = (ROOT / "src" / "afhsm" / "physics/controllers.py").read_text()
    assert "eta: float = 2.0" not in src and 'surface: str = "eq48"' not in src


_STARTS_NUMBA = """
import sys
import afhsm
from afhsm.config import load_config, validate_config
cfg = load_config()
for psi in (0.0, 20.0, -40.0):  # a plant each: RobotParams checks its heading's singularity
    validate_config({**cfg, "robot": {**cfg["robot"], "psi_deg": psi}})
print("numba.np.arraymath" in sys.modules)  # numba's CPU target loads it at its first compiled call
AFTER
print("numba.np.arraymath" in sys.modules)
"""


@pytest.mark.parametrize("after, started", [("", "False"), ("afhsm.numerics.detmath.sin(0.1)", "True")])
def test_validating_a_config_starts_no_compiled_code(after, started):
    """Every pipeline job and every Snakemake start validates the config: its sine (RobotParams'
    singularity check) and chords (run_seconds) come from detmath's interpreted source
    (detmath.interpreted), so a job that computes nothing else does not pay numba's start-up
    (scipy.linalg and numba's registries).  The marker is seen to change with one compiled call."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    out = subprocess.run(
        [sys.executable, "-c", _STARTS_NUMBA.replace("AFTER", after)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    ).stdout.split()
    assert out == ["False", started]


def test_the_interpreted_checks_give_the_compiled_bits():
    """The values validation now takes from the interpreter are the compiled functions' bits: the
    heading check's sine over a grid of psi, the chords over random waypoints of every scale."""
    import numpy as np

    from afhsm.numerics import detmath
    from afhsm.physics.trajectory import _arc_and_duration

    py = detmath.interpreted()
    for psi in np.linspace(-3.2, 3.2, 641):
        x = math.pi / 4 - float(psi)
        assert py.sin(x) == detmath.sin(x), psi
    rng = np.random.default_rng(7)
    for scale in (1e-6, 1.0, 3.0e2, 1e7):
        wp = np.cumsum(rng.normal(size=(40, 2)) * scale, axis=0)
        s_py, T_py = _arc_and_duration(wp, 0.7, None, interpreted=True)
        s_nb, T_nb = _arc_and_duration(wp, 0.7, None)
        assert s_py.tobytes() == s_nb.tobytes() and T_py == T_nb, scale
