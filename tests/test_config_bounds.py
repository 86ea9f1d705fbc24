"""Config that validates but cannot be right is refused, with a short message naming key and value.

Each bad input gets a ``ValueError`` that names the offending key, quotes the value cut to
200 characters, and is short (never the whole configuration); each bound is also passed by a
value just inside it, so the check is shown to pass as well as to fail.
"""

from pathlib import Path

import pytest
import yaml
from snakemake.utils import update_config

import afhsm
from afhsm import config as C
from tests.conftest import make_config

ROOT = Path(__file__).resolve().parents[1]
BASE = afhsm.default_config()


def _refused(cfg, *needles):
    with pytest.raises(ValueError) as exc:
        afhsm.validate_config(cfg)
    msg = str(exc.value)
    assert len(msg) <= 500, msg[:600]
    for n in needles:
        assert n in msg, msg
    return msg


@pytest.mark.parametrize(
    "key,bad,good",
    [
        ("control.rate_hz", 1e12, 20000),
        ("control.substeps", 10**9, 64),
        ("trajectory.hold_s", 1e12, 600),
        ("trajectory.speed", 1e-6, 0.5),
        ("realism.actuator_lag_s", 100.0, 0.05),
        ("multiverse.morris_trajectories", 10**7, 40),
        ("multiverse.sobol_n", 10**7, 1024),
        ("multiverse.flip_grid", 10**6, 33),
        ("multiverse.flip_bisections", 1000, 4),
        ("multiverse.shards", 10**6, 16),
        ("robustness.draws_per_level", 10**9, 100),
        ("robustness.shard_size", 10**9, 50),
        ("simulation.record_every", 10**9, 100),
        ("metrics.transient_s", 1e9, 6.0),
        ("estimator.eq55_merge_gap_s", 1e6, 1.0),
    ],
)
def test_every_size_and_duration_has_an_upper_bound(key, bad, good):
    _refused(make_config(BASE, **{key: bad}), key, repr(bad)[:12])
    afhsm.validate_config(make_config(BASE, **{key: good}))


def test_a_scenario_duration_is_bounded():
    sc = dict(BASE["scenarios"]["triangle"], duration=1e9)
    _refused(make_config(BASE, **{"scenarios.triangle": sc}), "scenarios.triangle.duration", "1000000000")


def test_a_run_over_the_work_limit_is_refused_before_it_starts():
    # every key inside its own bound, the product over MAX_RUN_STEPS
    sc = dict(BASE["scenarios"]["triangle"], duration=3000.0)
    cfg = make_config(BASE, **{"scenarios.triangle": sc, "control.rate_hz": 20000, "control.substeps": 64})
    _refused(cfg, "triangle", "plant steps", "control.rate_hz", "control.substeps")
    cfg = make_config(BASE, **{"scenarios.triangle": sc, "control.rate_hz": 20000, "simulation.record_every": 1})
    _refused(cfg, "triangle", "samples", "simulation.record_every")


def test_the_record_limit_is_under_a_gibibyte():
    from afhsm.engine import _kernel as K

    assert K.NREC * 8 * C.MAX_RECORD_SAMPLES < 2**30


def test_transient_window_must_end_before_every_run():
    """A window past the end leaves every maxss_* at its accumulator's 0.0 (a check on no data)."""
    runs = {name: C.run_seconds(BASE, name) for name in BASE["scenarios"]}
    shortest = min(runs, key=runs.get)
    _refused(make_config(BASE, **{"metrics.transient_s": runs[shortest]}), "metrics.transient_s", shortest)
    afhsm.validate_config(make_config(BASE, **{"metrics.transient_s": runs[shortest] - 0.5}))
    # the run length counts the hold: without it the same window is too long
    cfg = make_config(BASE, **{"metrics.transient_s": runs[shortest] - 0.5, "trajectory.hold_s": 0.0})
    _refused(cfg, "metrics.transient_s", "with the hold")


@pytest.mark.parametrize("name", ["sq\n", "sq\nrm -rf x", "1st", "a b", "x" * 41, "a/b"])
def test_scenario_names_are_matched_in_full(name):
    cfg = make_config(BASE, scenarios={name: BASE["scenarios"]["triangle"]})
    _refused(cfg, "scenarios", repr(name)[:20])


def test_scenario_names_that_are_words_pass():
    afhsm.validate_config(make_config(BASE, scenarios={"L-path2": BASE["scenarios"]["triangle"]}))


def test_first_figure_numbers_are_unique_with_the_scenarios_named():
    sc = dict(BASE["scenarios"])
    sc["triangle2"] = dict(sc["triangle"])
    msg = _refused(make_config(BASE, scenarios=sc), "first_figure", "triangle", "triangle2")
    assert str(sc["triangle"]["first_figure"]) in msg
    sc["triangle2"]["first_figure"] = 40
    afhsm.validate_config(make_config(BASE, scenarios=sc))


def test_an_unknown_key_is_named_not_the_whole_config():
    msg = _refused(dict(BASE, colour="blue"), "unknown config key 'colour'", "allowed here")
    assert "waypoints" not in msg  # the config itself is not quoted
    _refused(make_config(BASE, **{"control.gian": 1}), "unknown config key 'control.gian'")


def test_a_huge_value_is_quoted_cut():
    msg = _refused(make_config(BASE, **{"control.sigma": "x" * 100_000}), "control.sigma", "...")
    assert len(msg) < 500


def test_a_repeated_yaml_key_is_refused(tmp_path):
    p = tmp_path / "dup.yaml"
    p.write_text((ROOT / "config" / "config.yaml").read_text() + "\nuncertainty: 0.3\n")
    with pytest.raises(ValueError, match=r"'uncertainty' given twice \(first on line \d+\)") as exc:
        afhsm.load_config(p)
    assert str(p) in str(exc.value)
    nested = tmp_path / "nested.yaml"
    nested.write_text("control:\n  sigma: 0.1\n  sigma: 0.2\n")
    with pytest.raises(ValueError, match="'sigma' given twice"):
        C.read_yaml(nested)
    ok = tmp_path / "ok.yaml"
    ok.write_text("control:\n  sigma: 0.1\nrealism:\n  sigma: 0.2\n")  # the same name in two mappings
    assert C.read_yaml(ok) == {"control": {"sigma": 0.1}, "realism": {"sigma": 0.2}}


def _bad_files(folder: Path) -> list[tuple[str, str, str]]:
    """(file name, content, start of the reason) of configs that fail to parse or to validate.
    The one named ``key`` gives a reason that starts with the words "config key", as if named."""
    raw = C.read_yaml(ROOT / "config" / "config.yaml")
    same_figure = dict(raw, scenarios={n: dict(sc, first_figure=3) for n, sc in raw["scenarios"].items()})
    return [
        ("garbage.yaml", "control: [1, 2\n", "not valid YAML: "),
        ("unknown.yaml", yaml.safe_dump(dict(raw, colour="blue")), "unknown config key 'colour'"),
        ("key", yaml.safe_dump(same_figure), "config key 'scenarios.*.first_figure' = 3"),
    ]


@pytest.mark.parametrize("relative", [False, True], ids=["absolute", "relative"])
def test_load_config_names_the_file_once_as_given(tmp_path, monkeypatch, relative):
    """Every refusal of load_config is ``config <path as given>: <reason>``, whether the YAML does
    not parse or a value is refused, and whatever the reason's own first words are."""
    monkeypatch.chdir(tmp_path)
    for name, text, reason in _bad_files(tmp_path):
        (tmp_path / name).write_text(text)
        p = Path(name) if relative else tmp_path / name
        with pytest.raises(ValueError) as exc:
            afhsm.load_config(p)
        assert str(exc.value).startswith(f"config {p}: {reason}"), str(exc.value)[:300]
    with pytest.raises(ValueError, match=r"^config \S*garbage.yaml: not valid YAML: "):
        C.read_yaml(p.with_name("garbage.yaml"))  # read_yaml names the file it was given too


def test_an_alias_bomb_is_refused_without_expanding_it(tmp_path):
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i, name in enumerate("bcdefghi"):
        prev = "abcdefghi"[i]
        lines.append(f"{name}: &{name} [{', '.join(['*' + prev] * 9)}]")
    lines.append("uncertainty: *i")
    p = tmp_path / "bomb.yaml"
    p.write_text("\n".join(lines) + "\n")
    assert len(p.read_bytes()) < 600
    with pytest.raises(ValueError, match=f"more than {C.MAX_NODES} values") as exc:
        afhsm.load_config(p)
    assert len(str(exc.value)) < 300


def test_every_shipped_config_validates():
    shipped = [ROOT / "config" / "config.yaml", ROOT / ".test" / "config" / "config.yaml"]
    for p in shipped + sorted((ROOT / "config" / "variants").glob("*.yaml")):
        merged = C.read_yaml(ROOT / "config" / "config.yaml")
        update_config(merged, C.read_yaml(p))  # as snakemake --configfile merges them
        afhsm.validate_config(merged)


def _choices():
    from afhsm.study.multiverse.runs import load_choices

    return len(load_choices(ROOT / "config" / "assumptions.yaml", BASE))


def test_the_pipelines_work_estimate_refuses_past_its_limit(monkeypatch):
    """Every count inside its own bound, the whole over the stated limit: refused, the largest part named."""
    from afhsm.study import workload as W

    k = _choices()
    total = W.check(BASE, k)  # the default passes: about 1e9 plant steps (a few CPU-minutes)
    assert 1e8 < total < 1e10
    sobol = make_config(BASE, **{"multiverse.method": "sobol", "multiverse.sobol_n": 512})
    assert W.check(sobol, k) > 5 * total  # docs/multiverse.md's Sobol N = 512 passes, over 5x the default
    huge = make_config(
        BASE, **{"multiverse.method": "sobol", "multiverse.sobol_n": 16384, "multiverse.noise_seeds": 64}
    )
    afhsm.validate_config(huge)  # every key within its bound...
    with pytest.raises(ValueError, match=r"over the limit of 1e\+11; the largest part is the multiverse design") as exc:
        W.check(huge, k)  # ...but not the whole
    assert len(str(exc.value)) < 400 and W.LIMIT_ENV in str(exc.value)
    monkeypatch.setenv(W.LIMIT_ENV, "1e14")  # a cluster run raises the limit
    assert W.check(huge, k) > 1e11


def test_the_choice_count_is_load_choices_and_never_refuses():
    """The estimate counts the choices without judging the values: a default outside its declared
    range (the SLURM check's 250 Hz) is the multiverse's business, not the work estimate's."""
    from afhsm.study import workload as W

    path = ROOT / "config" / "assumptions.yaml"
    assert W.choice_count(path, BASE) == _choices()
    slow = make_config(BASE, **{"control.rate_hz": 250})
    assert W.choice_count(path, slow) == _choices()
    W.check(slow, W.choice_count(path, slow))


def test_the_estimate_grows_with_each_study_it_counts():
    from afhsm.study import workload as W

    k = _choices()
    base = W.estimate(BASE, k)
    for key, value, part in [
        ("robustness.draws_per_level", 80, "robustness"),
        ("multiverse.morris_trajectories", 40, "multiverse design"),
        ("multiverse.flip_grid", 33, "multiverse flips"),
        ("fronts.gamma_scales", 96, "fronts"),  # above the default of 48
        ("control.substeps", 2, "paper runs and saturation runs"),
    ]:
        more = W.estimate(make_config(BASE, **{key: value}), k)
        assert more[part] > base[part], key
