"""One source of truth: config.yaml, its schema defaults, RobotParams, the assumptions table."""

import math
from pathlib import Path

import pytest
import yaml

import afhsm
from afhsm.model import RobotParams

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
    stale = [e for e in listed - pending if not any(k == e or k.startswith(e + ".") for k in _leaves(RAW))]
    assert not stale, f"assumptions.yaml lists keys that config.yaml does not have: {stale}"
    for e in ASSUMPTIONS:
        assert e["source"] in ("paper", "assumption", "paper (corrected)"), e
        if e["source"] != "paper":
            assert e.get("reason"), f"{e['key']}: an assumption or correction needs a reason"


def test_schema_defaults_equal_the_config_values():
    """The schema's defaults may not become a second, diverging copy of a parameter."""
    for key, default in _schema_defaults(SCHEMA):
        try:
            value = _get(RAW, key)
        except KeyError:
            continue
        assert value == default, f"schema default of {key} = {default!r}, config.yaml has {value!r}"


def test_robotparams_defaults_are_table2_from_the_config():
    p = RobotParams()
    for k in ("r", "l", "d", "m1", "m2", "I1", "I2"):
        assert getattr(p, k) == RAW["robot"][k]
    assert p.psi == math.radians(RAW["robot"]["psi_deg"])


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
    from afhsm.controllers import ControllerSpec

    spec = ControllerSpec("afhsm")
    props = SCHEMA["properties"]
    assert spec.eta == props["control"]["properties"]["adaptation_rate"]["default"]
    assert spec.sigma == props["control"]["properties"]["sigma"]["default"]
    assert spec.tau_wheel_max == props["control"]["properties"]["tau_wheel_max"]["default"]
    assert list(spec.centres) == props["control"]["properties"]["fuzzy_centres"]["default"]
    assert spec.surface == props["control"]["properties"]["surface"]["default"]
    assert spec.adaptation == props["control"]["properties"]["adaptation"]["default"]
    assert spec.wheel_speed == props["friction"]["properties"]["wheel_speed"]["default"]
    src = (ROOT / "src" / "afhsm" / "controllers.py").read_text()
    assert "eta: float = 2.0" not in src and 'surface: str = "eq48"' not in src
