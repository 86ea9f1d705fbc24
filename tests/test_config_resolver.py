"""The typed configuration: ValidatedConfig and the one resolver (dict, path or None -> config)."""

import copy
import doctest
import pickle

import pytest

import afhsm
import afhsm.config as C
from afhsm.engine.simulate import Setup


@pytest.fixture
def counted(monkeypatch):
    """How many full validations run (schema walk and cross checks), counted at _check_cross."""
    calls = {"n": 0}
    orig = C._check_cross

    def count(cfg):
        calls["n"] += 1
        return orig(cfg)

    monkeypatch.setattr(C, "_check_cross", count)
    return calls


def test_the_loaders_return_a_validated_config():
    for cfg in (C.default_config(), C.load_config(C.config_path()), C.resolve_config(None)):
        assert type(cfg) is C.ValidatedConfig and cfg.is_intact()
    assert C.default_config() is not C.default_config()  # each call a fresh copy


def test_a_validated_config_is_not_validated_again(counted):
    cfg = C.default_config()
    assert C.validate_config(cfg) is cfg
    assert C.resolve_config(cfg) is cfg
    Setup.build("triangle", "sm", cfg)
    assert counted["n"] == 0


def test_a_plain_dict_is_validated_and_equals_the_typed_one(counted):
    cfg = C.default_config()
    raw = copy.deepcopy(cfg)
    assert type(raw) is dict
    out = C.resolve_config(raw)
    assert counted["n"] == 1 and type(out) is C.ValidatedConfig and out == cfg and out is not raw
    assert C.validate_config(dict(cfg)) == cfg  # validation is idempotent: the same values again


@pytest.mark.parametrize("copier", [copy.copy, copy.deepcopy, dict])
def test_copies_are_plain_dicts(copier):
    assert type(copier(C.default_config())) is dict


def test_a_changed_validated_config_is_raw_input_again(counted):
    cfg = C.default_config()
    rate = cfg["control"]["rate_hz"]
    cfg["control"]["rate_hz"] = -1.0  # nested: no __setitem__ of the ValidatedConfig sees it
    assert not cfg.is_intact()
    with pytest.raises(ValueError, match="control.rate_hz"):
        C.resolve_config(cfg)
    with pytest.raises(ValueError, match="control.rate_hz"):
        Setup.build("triangle", "sm", cfg)
    assert counted["n"] == 0  # both refused by the schema, before the cross checks
    cfg["control"]["rate_hz"] = rate  # back to what was validated
    assert cfg.is_intact() and C.resolve_config(cfg) is cfg


def test_a_changed_type_is_seen_though_the_value_compares_equal():
    cfg = C.default_config()
    wp = cfg["scenarios"]["triangle"]["waypoints"]
    cfg["scenarios"]["triangle"]["waypoints"] = tuple(wp)  # == as JSON, not as the schema's array
    assert not cfg.is_intact()


def test_pickling_keeps_the_type_and_the_fingerprint(counted):
    cfg = C.default_config()
    back = pickle.loads(pickle.dumps(cfg))
    assert type(back) is C.ValidatedConfig and back.is_intact() and back == cfg
    assert C.resolve_config(back) is back and counted["n"] == 0


def test_with_seed_changes_only_the_seed_without_validating(counted):
    cfg = C.default_config()
    other = C.with_seed(cfg, cfg["realism"]["seed"] + 3)
    assert type(other) is C.ValidatedConfig and other.is_intact() and counted["n"] == 0
    assert other["realism"]["seed"] == cfg["realism"]["seed"] + 3
    assert {**other, "realism": None} == {**cfg, "realism": None}
    assert cfg == C.default_config()  # the original is untouched
    assert other == C.validate_config(copy.deepcopy(other))
    with pytest.raises(ValueError, match="integer >= 0"):
        C.with_seed(cfg, -1)
    with pytest.raises(TypeError, match="ValidatedConfig"):
        C.with_seed(dict(cfg), 1)


def test_the_resolver_names_what_it_refuses(tmp_path):
    with pytest.raises(ValueError, match="must be a mapping"):
        C.resolve_config(3)
    with pytest.raises(FileNotFoundError):
        C.resolve_config(tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match="unknown config key"):
        C.resolve_config({"no_such_key": 1})


def test_no_validated_flag_is_left():
    with pytest.raises(ValueError, match="validated"):  # an unknown override, not a flag
        Setup.build("triangle", "sm", afhsm.default_config(), validated=True)


def test_the_examples_of_the_config_module_run():
    result = doctest.testmod(C, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 8 and result.failed == 0
