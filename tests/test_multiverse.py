"""The multiverse: declared ranges, design, determinism, flips, sensitivity, pipeline."""

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from afhsm.config import get_key
from afhsm.study.multiverse import runs as M
from afhsm.study.multiverse.analysis import (
    Y_CLIP,
    comparative_doc,
    find_flip,
    judge,
    morris_indices,
    morris_without_diverged,
    sobol_indices,
    wilson,
)
from tests.conftest import make_config

ROOT = Path(__file__).resolve().parents[1]
ASSUMPTIONS = ROOT / "config" / "assumptions.yaml"
CLAIMS = ROOT / "paper_check" / "claims.yaml"


@pytest.fixture(scope="module")
def choices(base_config):
    return M.load_choices(ASSUMPTIONS, base_config)


def test_every_assumption_declares_a_range():
    entries = yaml.safe_load(ASSUMPTIONS.read_text())
    for e in entries:
        if e["source"] == "assumption" or e["key"] == "control.adaptation_rate":
            assert "range" in e, f"{e['key']}: an assumption without a declared range"
            assert e["range"].get("reason"), f"{e['key']}: a range needs its reason"
    keys = {e["key"] for e in entries if e.get("range", {}).get("kind", "none") != "none"}
    for k in (
        "disturbance.bias",
        "disturbance.amplitude",
        "disturbance.omega",
        "control.adaptation_rate",
        "trajectory.heading",
        "trajectory.speed",
        "uncertainty_direction",
        "robot.psi_deg",
        "friction.f",
        "friction.smoothing_speed",
        "control.sigma",
        "control.rate_hz",
        "control.gain_margin",
        "control.membership_scaling",
        "trajectory.hold_s",
        "realism.actuator_lag_s",
        "realism.noise_w_std",
        "realism.noise_w_dot_std",
        "realism.delay_steps",
    ):
        assert k in keys, k


def test_defaults_map_back_to_the_configuration(base_config, choices):
    cfg = M.point_config(base_config, choices, [c.u0 for c in choices], seed=0)
    for c in choices:
        assert get_key(cfg, c.name) == pytest.approx(get_key(base_config, c.name)), c.name


@pytest.mark.parametrize("method", ["morris", "sobol"])
def test_design_respects_the_declared_ranges(base_config, choices, method):
    mv = dict(base_config["multiverse"], method=method, morris_trajectories=3, sobol_n=8)
    design = M.make_design(choices, mv)
    k = len(choices)
    assert design.shape == ((3 * (k + 1), k) if method == "morris" else (8 * (k + 2), k))
    assert design.min() >= 0.0 and design.max() <= 1.0
    for u in design[:12]:
        cfg = M.point_config(base_config, choices, u, seed=1)
        for c, ui in zip(choices, u, strict=True):
            lvl, val = c.level(ui), get_key(cfg, c.name)
            if c.kind == "choice":
                assert lvl in c.values and val == lvl
                continue
            assert min(c.low, c.high) - 1e-12 <= lvl <= max(c.low, c.high) + 1e-12, (c.name, lvl)
            if c.kind in ("factor", "log_factor"):
                np.testing.assert_allclose(val, np.asarray(c.base) * lvl)
            elif c.kind == "span":
                np.testing.assert_allclose(val, np.asarray(c.ref) * lvl)
            elif c.kind == "offset":
                np.testing.assert_allclose(val, np.asarray(c.base) + lvl)
            else:
                assert val == pytest.approx(lvl)
    # a Morris trajectory changes one choice per step
    if method == "morris":
        steps = np.count_nonzero(np.diff(design[: k + 1], axis=0), axis=1)
        assert np.all(steps == 1)


def test_bad_input_names_the_value(base_config, choices, tmp_path):
    with pytest.raises(ValueError, match="u=1.5"):
        choices[0].level(1.5)
    bad = tmp_path / "a.yaml"
    bad.write_text(
        yaml.safe_dump(
            [
                {
                    "key": "control.nonexistent",
                    "source": "assumption",
                    "reason": "x",
                    "range": {"kind": "value", "low": 0, "high": 1, "reason": "x"},
                }
            ]
        )
    )
    with pytest.raises(ValueError, match="control.nonexistent"):
        M.load_choices(bad, base_config)
    bad.write_text(
        yaml.safe_dump(
            [
                {
                    "key": "control.sigma",
                    "source": "assumption",
                    "reason": "x",
                    "range": {"kind": "value", "low": 0.2, "high": 0.5, "reason": "x"},
                }
            ]
        )
    )
    with pytest.raises(ValueError, match="outside its range"):
        M.load_choices(bad, base_config)


def test_flip_search_finds_the_flip_of_a_monotone_ratio():
    """log ratio y(u) = u - 0.37 (claim holds for u < 0.37): the flip is at 0.37."""
    calls = []

    def holds(u):
        calls.append(u)
        return (u - 0.37) < 0

    uf, n, h0 = find_flip(holds, np.linspace(0, 1, 5), 0.1, bisections=12)
    assert h0 is True and n == 1
    assert abs(uf - 0.37) <= 0.25 / 2**12
    assert find_flip(lambda u: True, np.linspace(0, 1, 5), 0.5, 6)[0] is None  # no flip in range


def test_flip_search_takes_the_change_nearest_the_default():
    uf, n, _ = find_flip(lambda u: 0.2 < u < 0.8, np.linspace(0, 1, 11), 0.7, bisections=10)
    assert n == 2 and abs(uf - 0.8) < 1e-3


def test_every_crossing_in_range_is_listed_as_a_band():
    from afhsm.study.multiverse.analysis import find_flips

    # the verdict changes at 0.3, 0.45 and 0.7: three crossings, a flip band [0.3, 0.7]
    flips, h0 = find_flips(lambda u: u < 0.3 or 0.45 < u < 0.7, np.linspace(0, 1, 21), 0.1, bisections=12)
    assert h0 is True and len(flips) == 3
    assert flips == sorted(flips)
    for got, want in zip(flips, (0.3, 0.45, 0.7), strict=True):
        assert abs(got - want) <= 0.05 / 2**12 + 1e-12
    assert find_flips(lambda u: True, np.linspace(0, 1, 5), 0.5, 4) == ([], True)


def test_trajectory_bootstrap_treats_a_trajectory_as_one_unit():
    from afhsm.study.multiverse.analysis import fraction_interval, trajectory_bootstrap, wilson

    block, r = 26, 20
    # half the trajectories hold everywhere, half nowhere: 260 of 520 points hold, but only 20 units
    h = np.repeat(np.arange(r) % 2 == 0, block)
    lo, hi = trajectory_bootstrap(h, block, seed=1)
    wl, wh = wilson(int(h.sum()), len(h))
    assert lo < 0.5 < hi and (hi - lo) > 2 * (wh - wl)  # wider than Wilson's, which counts 520 independent points
    assert trajectory_bootstrap(h, block, seed=1) == (lo, hi)  # seeded
    full = np.ones(block * r, bool)
    assert trajectory_bootstrap(full, block, seed=1) == (1.0, 1.0)
    assert fraction_interval(h, {"method": "morris", "seed": 1}, block - 1)[2] == "bootstrap over Morris trajectories"
    assert fraction_interval(h, {"method": "sobol", "seed": 1}, block - 1) == (wl, wh, "wilson")


def test_every_design_point_reads_the_same_noise(choices):
    X = np.full((3, len(choices)), 0.5)
    rows = M.design_rows(choices, X, seed=7)
    assert len({r["seed"] for r in rows}) == 1 and rows[0]["seed"] == M.crn_seed(7)


@pytest.mark.parametrize("method", ["morris", "sobol"])
def test_sensitivity_ranks_the_decisive_choice_first(base_config, choices, method):
    mv = dict(base_config["multiverse"], method=method, morris_trajectories=20, sobol_n=256)
    X = M.make_design(choices, mv)
    decisive = 5
    Y = 3.0 * X[:, decisive] + 0.2 * X[:, 1] ** 2 + 0.05 * X[:, 9]
    if method == "morris":
        idx = morris_indices(choices, X, Y, int(mv["morris_levels"]), 1)
        ranked = sorted(idx, key=lambda r: -r["mu_star"])
        assert ranked[0]["choice"] == choices[decisive].name
        assert ranked[0]["mu_star"] == pytest.approx(3.0, rel=1e-6)  # linear: mu* = slope
    else:
        idx = sobol_indices(choices, Y, 1)
        ranked = sorted(idx, key=lambda r: -r["ST"])
        assert ranked[0]["choice"] == choices[decisive].name
        assert ranked[0]["ST"] > 0.9 and ranked[0]["S1_conf"] > 0


def test_a_diverged_point_cannot_carry_the_ranking_without_diverged_trajectories(base_config, choices):
    """One diverged point (y = +Y_CLIP) in one trajectory makes the choice stepped next to it look
    decisive; the index over the trajectories without a diverged run does not see it."""
    mv = dict(base_config["multiverse"], morris_trajectories=20)
    X = M.make_design(choices, mv)
    decisive = 5
    Y = 0.2 * X[:, decisive]
    k1 = len(choices) + 1
    t = 3  # trajectory 3: the point after its first step diverged
    step = np.flatnonzero(X[t * k1 + 1] != X[t * k1])[0]
    Y[t * k1 + 1] = Y_CLIP
    div = np.zeros(len(X), bool)
    div[t * k1 + 1] = True
    full = {r["choice"]: r for r in morris_indices(choices, X, Y, int(mv["morris_levels"]), 1)}
    clean = {r["choice"]: r for r in morris_without_diverged(choices, X, Y, div, int(mv["morris_levels"]), 1)}
    assert step != decisive  # this design steps another choice there
    assert full[choices[step].name]["mu_star"] > full[choices[decisive].name]["mu_star"]  # fooled
    assert clean[choices[decisive].name]["mu_star_no_diverged"] == pytest.approx(0.2, rel=1e-9)
    assert max(r["mu_star_no_diverged"] for n, r in clean.items() if n != choices[decisive].name) < 1e-12
    assert {r["trajectories_no_diverged"] for r in clean.values()} == {19}
    none = morris_without_diverged(choices, X, Y, np.zeros(len(X), bool), int(mv["morris_levels"]), 1)
    assert [r["mu_star_no_diverged"] for r in none] == [full[c.name]["mu_star"] for c in choices]


def test_wilson_interval():
    lo, hi = wilson(5, 10)
    assert lo < 0.5 < hi and lo == pytest.approx(0.2366, abs=1e-3) and hi == pytest.approx(0.7634, abs=1e-3)


def _row(scenario, ctl, status="ok", scale=1.0):
    from afhsm.physics.metrics import METRIC_NAMES

    return {
        "scenario": scenario,
        "controller": ctl,
        "status": status,
        "t_stop": 1.0,
        **{m: (0.5 if ctl == "afhsm" else 1.0) * scale for m in METRIC_NAMES},
    }


def test_judge_uses_paper_check_on_comparative_claims(base_config):
    doc = comparative_doc(CLAIMS)
    assert {c["id"] for c in doc["claims"]} >= {"errors-position", "torque-rms", "smoothness"}
    assert all(isinstance(c["relation"]["rhs"], str) for c in doc["claims"])
    rows = [_row(s, c) for s in ("triangle", "convex") for c in ("sm", "afhsm")]
    v = judge(rows, doc, base_config)
    assert all(x["holds"] and x["status"] == "reproduced" for x in v.values())
    assert all(x["y"] == pytest.approx(math.log(0.5)) for x in v.values())
    rows[1]["status"] = "error_bound"  # AFHSM diverged in the triangle
    v = judge(rows, doc, base_config)
    tri = [x for (c, s), x in v.items() if s == "triangle"]
    assert all(not x["holds"] and x["status"].startswith("diverged") and x["y"] > 0 for x in tri)
    # divergence counted one way: holds == (y < 0) whoever diverged
    rows[1]["status"], rows[0]["status"] = "ok", "nonfinite"  # only SM diverged: AFHSM is the lower
    tri = [x for (c, s), x in judge(rows, doc, base_config).items() if s == "triangle"]
    assert all(x["holds"] and x["y"] < 0 and x["status"] == "diverged: sm" for x in tri)
    rows[1]["status"] = "error_bound"  # both diverged: no comparison
    tri = [x for (c, s), x in judge(rows, doc, base_config).items() if s == "triangle"]
    assert all(not x["holds"] and x["y"] == 0.0 for x in tri)


def _tiny(base_config):
    cfg = make_config(
        base_config,
        **{
            "scenarios.triangle.waypoints": [[0, 0], [2, 2], [4, 0]],
            "scenarios.convex.waypoints": [[0, 0], [2, 0], [2, 2]],
            "trajectory.hold_s": 1.0,
            "control.rate_hz": 500,
            # the runs are 5-6 s with the hold: the post-transient window must start inside them
            "metrics.transient_s": 2.0,
        },
    )
    return cfg


def test_results_do_not_depend_on_the_sharding(base_config, choices):
    cfg = _tiny(base_config)
    X = M.make_design(choices, dict(cfg["multiverse"], morris_trajectories=2))[:4]
    X[:, [c.name == "realism.noise_w_std" for c in choices]] = 0.7  # noise on: seeds matter
    one = M.run_points(cfg, choices, X, range(4), seed=3)
    two = [r for j in range(3) for r in M.run_points(cfg, choices, X, M.shard_indices(4, j, 3), seed=3)]
    assert one == two
    again = M.run_points(cfg, choices, X, [2], seed=3)
    assert again == [r for r in one if r["point"] == 2]
    other = M.run_points(cfg, choices, X, [2], seed=4)
    assert other != again  # the seed reaches the noise


@pytest.mark.slow
def test_pipeline_runs_a_tiny_multiverse_end_to_end(tmp_path):
    cfg = {
        "scenarios": {
            "triangle": {"waypoints": [[0, 0], [2, 2], [4, 0]]},
            "convex": {"waypoints": [[0, 0], [2, 0], [2, 2]]},
        },
        "trajectory": {"hold_s": 1.0},
        "control": {"rate_hz": 500},
        "metrics": {"transient_s": 0.5},  # the runs last ~4 s: an after-transient window must exist
        "multiverse": {
            "morris_trajectories": 2,
            "shards": 2,
            "flip_grid": 2,
            "flip_bisections": 1,
            "gain_rules": ["fair", "equal_sm"],
            "noise_seeds": 2,
        },
    }
    p = tmp_path / "tiny.yaml"
    p.write_text(yaml.safe_dump(cfg))
    env_path = str(Path(sys.executable).parent)
    import os

    env = dict(os.environ, PATH=env_path + os.pathsep + os.environ.get("PATH", ""))
    # targets before --configfile (which takes several files)
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "-s",
            str(ROOT / "Snakefile"),
            "results/multiverse/joint.json",
            "results/multiverse/sensitivity.png",
            "--directory",
            str(tmp_path),
            "--cores",
            "2",
            "--configfile",
            str(p),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    out = tmp_path / "results" / "multiverse"
    design = list(csv.DictReader(open(out / "design.csv")))
    runs = list(csv.DictReader(open(out / "runs.csv")))
    spread = [r for r in runs if r["controller"] == "afhsm/sm"]
    runs = [r for r in runs if r["controller"] != "afhsm/sm"]
    # every point, rule, scenario, controller; none dropped
    assert len(runs) == 2 * 4 * len(design) and {r["gain_rule"] for r in runs} == {"fair", "equal_sm"}
    assert {r["status"] for r in runs} <= {"ok", "nonfinite", "error_bound"}
    assert {r["status"] for r in spread} <= {"seed_spread: 2 seeds"}
    by_rule = list(csv.DictReader(open(out / "hold_fractions_by_rule.csv")))
    headline = list(csv.DictReader(open(out / "hold_fractions.csv")))
    fair = [r for r in by_rule if r["gain_rule"] == "fair"]
    assert [{k: r[k] for k in headline[0]} for r in fair] == headline  # the fair rule is the headline
    assert len(by_rule) == 2 * len(headline)
    fl = list(csv.DictReader(open(out / "flip_points_by_rule.csv")))
    assert {r["gain_rule"] for r in fl} == {"fair", "equal_sm"}
    joint = json.loads((out / "joint.json").read_text())
    assert {"fraction_all_hold", "interval", "nearest"} <= set(joint)
    assert joint["by_gain_rule"]["fair"]["fraction_all_hold"] == joint["fraction_all_hold"]
    assert joint["by_gain_rule"]["equal_sm"]["design"]["n_defined"] == len(design)
    assert joint["by_gain_rule"]["measured"]["design"] is None  # judged at the printed setting only
    assert 0.0 <= joint["interval"][0] <= joint["fraction_all_hold"] <= joint["interval"][1] <= 1.0
    sens = list(csv.DictReader(open(out / "sensitivity.csv")))
    assert {"claim", "scenario", "choice", "mu_star", "sigma"} <= set(sens[0])
    flips = list(csv.DictReader(open(out / "flip_points.csv")))
    assert {"claim", "scenario", "choice", "default", "flip_value"} <= set(flips[0])
    # analyse writes the central all-hold point; the shipped minimal variant is the one-change rule's
    assert (out / "all_claims_central.yaml").exists() and (out / "sensitivity.png").stat().st_size > 10000
    from afhsm.render.html import render
    from afhsm.study.multiverse.figures import deciding_choice, multiverse_section

    assert deciding_choice("energy", "convex", out).split(" ")[0] in {r["choice"] for r in sens}
    assert deciding_choice("energy", "convex", out.parent) == deciding_choice("energy", "convex", out)
    with pytest.raises(ValueError, match="no-such-claim"):
        deciding_choice("no-such-claim", "convex", out)
    html = render("multiverse.html.j2", mv=multiverse_section(out), images=True)
    # one image per scenario's sensitivity part (sensitivity.png, sensitivity_<scenario>.png) and the curves
    parts = len(list(out.glob("sensitivity*.png")))
    assert parts == 2  # the two scenarios of the tiny run
    assert "<table>" in html and html.count("<img") == parts + (out / "specification_curve.png").exists()


def test_deciding_choice_marks_a_first_rank_carried_by_a_diverged_trajectory(tmp_path):
    from afhsm.study.multiverse.figures import deciding_choice

    def write(rows):
        head = "claim,scenario,method,rank,choice,mu,mu_star,mu_star_conf,sigma,"
        head += "mu_star_no_diverged,sigma_no_diverged,trajectories_no_diverged\n"
        body = "".join(
            f"energy,convex,morris,{i + 1},{c},0.1,{m},0.1,0.2,{mc},0.2,{k}\n" for i, (c, m, mc, k) in enumerate(rows)
        )
        (tmp_path / "sensitivity.csv").write_text(head + body)

    write([("a", 0.7, 0.2, 19), ("b", 0.6, 0.5, 19)])  # a set-aside trajectory carried a's rank
    assert deciding_choice("energy", "convex", tmp_path).endswith(
        "without the trajectories with a diverged run: b (mu* 0.5), a fragile first rank"
    )
    write([("a", 0.7, 0.6, 19), ("b", 0.6, 0.5, 19)])  # the same first rank without it
    assert "fragile" not in deciding_choice("energy", "convex", tmp_path)
    write([("a", 0.7, 0.7, 20), ("b", 0.6, 0.6, 20)])  # nothing set aside
    assert "fragile" not in deciding_choice("energy", "convex", tmp_path)


def test_shipped_variants_are_valid_configurations(base_config):
    from afhsm.config import validate_config

    for name in ("sobol.yaml", "all_claims_hold.yaml"):
        p = ROOT / "config" / "variants" / name
        if not p.exists():
            continue
        over = yaml.safe_load(p.read_text()) or {}

        def merge(a, b):
            for k, v in b.items():
                a[k] = merge(a.get(k, {}), v) if isinstance(v, dict) else v
            return a

        validate_config(merge(make_config(base_config), over))


def test_the_shipped_point_is_the_widest_margin_not_the_nearest_edge():
    from afhsm.study.multiverse.analysis import _central_all_hold

    Y = np.array([[-0.01, -0.02], [-0.5, -0.3], [0.2, -1.0], [-0.4, -0.35]])
    design = np.arange(8.0).reshape(4, 2)
    hold = (Y < 0).all(axis=1)
    c = _central_all_hold(design, hold, Y, [("a", "s"), ("b", "s")])
    assert c["point"] == 3 and c["margin"] == pytest.approx(0.35) and c["tightest"] == ("b", "s")
    assert _central_all_hold(design, np.zeros(4, bool), Y, []) is None
