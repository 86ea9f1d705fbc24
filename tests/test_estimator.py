"""Estimator diagnostics, input-scaled memberships, Eq (55) on what the controller faces."""

import csv
import json

import numpy as np
import pytest

from afhsm.engine.simulate import Setup, simulate
from afhsm.physics.fuzzy import fuzzy_basis
from afhsm.render.html import render
from afhsm.study.estimator import figures as ER
from afhsm.study.estimator import runs as E
from afhsm.study.robustness import runs as R

from .conftest import make_config


# ----------------------------------------------------------------------------- activation spread, Lambda*
def test_activation_spread_of_a_known_signal():
    a = np.array([0.1, 0.1, 0.2, 0.2, 0.2, 0.1, 0.1])
    b = np.array([0.0, 0.1, 0.1, 0.4, 0.2, 0.1, 0.1])
    psi = np.array([a, b, a, b])  # mean (a + b) / 2
    sp = E.activation_spread(psi)
    np.testing.assert_allclose(sp["spread"], np.abs(a - b))
    np.testing.assert_allclose(sp["mean"], (a + b) / 2)
    np.testing.assert_allclose(sp["relative"][3], 0.2 / 0.3)
    assert sp["relative"][0] == pytest.approx(0.1 / 0.05)
    with pytest.raises(ValueError, match=r"\(4, 6\)"):
        E.activation_spread(np.ones((4, 6)))


def test_fraction_of_lambda_star_reached():
    star = np.repeat(np.array([0.2, -0.1, 0.0])[:, None], 7, axis=1)  # constant-output Lambda*
    L = np.zeros((3, 7))
    L[0] = 0.25 * star[0]  # a quarter of the way, along Lambda*
    L[1] = -0.5 * star[1]  # half as far, the wrong way
    L[1, 0] += 1.0  # plus a component the projection ignores ...
    L[1, 1] -= 1.0  # ... (orthogonal to the constant direction)
    fr = E.lambda_star_fraction(L, star)
    assert fr["projection"][0] == pytest.approx(0.25) and fr["norm"][0] == pytest.approx(0.25)
    assert fr["projection"][1] == pytest.approx(-0.5)
    assert fr["norm"][1] == pytest.approx(np.linalg.norm(L[1]) / np.linalg.norm(star[1]))
    assert np.isnan(fr["projection"][2]) and np.isnan(fr["norm"][2])  # Lambda*_theta = 0


def test_integral_action_identity_with_constant_activations():
    """psi constant => lambda_hat = eta |psi|^2 int S2 (Euler, as the kernel integrates)."""
    dt, eta = 1e-3, 2.0
    t = np.arange(2000) * dt
    psi = np.tile(np.array([0.05, 0.1, 0.2, 0.3, 0.2, 0.1, 0.05]), (t.size, 1))
    S2 = np.stack([np.sin(t), np.cos(3 * t), 0.1 + 0 * t], axis=1)
    Lam = np.zeros((3, 7))
    lh = np.empty((t.size, 3))
    for n in range(t.size):  # the kernel's order: estimate, then update
        lh[n] = Lam @ psi[n]
        Lam += dt * eta * S2[n][:, None] * psi[n][None, :]
    ia = E.integral_action_check(t, S2, psi, lh, eta)
    assert ia["gain"] == pytest.approx(eta * float(psi[0] @ psi[0]))
    assert np.all(ia["rel_error"] < 1e-12)


# ----------------------------------------------------------------------------- Eq (55) intervals
def _synthetic_gap():
    t = np.round(np.arange(0, 10, 0.01), 10)
    gamma = np.array([1.0, 2.0, 3.0])
    lo = np.zeros((t.size, 3))
    lh = np.zeros((t.size, 3))
    lo[:, 0] = 0.5
    lo[(t >= 2.0) & (t <= 3.0), 0] = 1.5  # x fails on [2, 3], excess 0.5
    lo[(t >= 3.3) & (t <= 3.5), 0] = 1.2  # ... and on [3.3, 3.5], 0.3 s later
    lo[t == 7.0, 0] = 1.0  # gap == gamma: the strict condition fails
    lh[:, 1] = -0.5 * np.sin(t)  # y: |0 - lh| <= 0.5 < 2, never fails
    lo[:, 2] = -1.0  # theta: lo - lh = -4 on [5, 6): |.| - 3 = 1
    lh[(t >= 5.0) & (t < 6.0), 2] = 3.0
    return t, lo, lh, gamma


def test_eq55_intervals_of_a_synthetic_signal_are_exact():
    t, lo, lh, gamma = _synthetic_gap()
    iv = E.eq55_fail_intervals(t, lo, lh, gamma)
    got = [(v["axis"], v["t0"], v["t1"], round(v["peak_excess"], 12), v["n_fail"]) for v in iv]
    assert got == [
        ("x", 2.0, 3.0, 0.5, 101),
        ("x", 3.3, 3.5, 0.2, 21),
        ("x", 7.0, 7.0, 0.0, 1),
        ("theta", 5.0, 5.99, 1.0, 100),
    ]
    merged = E.eq55_fail_intervals(t, lo, lh, gamma, merge_gap=0.5)
    assert [(v["axis"], v["t0"], v["t1"], v["n_fail"]) for v in merged] == [
        ("x", 2.0, 3.5, 122),
        ("x", 7.0, 7.0, 1),
        ("theta", 5.0, 5.99, 100),
    ]
    assert merged[0]["peak_excess"] == pytest.approx(0.5)
    shares = E.eq55_shares(np.abs(lo - lh), gamma)
    np.testing.assert_allclose(shares, [1 - 123 / 1000, 1.0, 0.9])


def test_the_figures_shade_the_studys_intervals_equality_included():
    """One Eq (55): the figures shade exactly the study's failing samples, each for one record
    period, and a sample with |lambda_o - lambda_hat| == gamma fails in both (Y > |e_d|, strict)."""
    from afhsm.study.paper.error_figures import eq55_shading as _eq55_shading

    t, lo, lh, gamma = _synthetic_gap()
    shaded = _eq55_shading(t, lo, lh, gamma)
    assert shaded[0] == [(2.0, 3.01), (3.3, 3.51), (7.0, 7.01)]  # (7.0, 7.01): the equality sample
    assert shaded[1] == []
    assert shaded[2] == [(5.0, 6.0)]
    # one sample exactly at equality, nothing else: the study and the figure both report it
    eq = np.zeros((t.size, 3))
    eq[500, 1] = gamma[1]
    assert [(v["axis"], v["t0"], v["n_fail"]) for v in E.eq55_fail_intervals(t, eq, 0 * eq, gamma)] == [("y", 5.0, 1)]
    assert _eq55_shading(t, eq, 0 * eq, gamma) == [[], [(5.0, 5.01)], []]
    # just below equality: no interval in either
    eq[500, 1] = np.nextafter(gamma[1], 0.0)
    assert E.eq55_fail_intervals(t, eq, 0 * eq, gamma) == []
    assert _eq55_shading(t, eq, 0 * eq, gamma) == [[], [], []]


def test_eq55_rejects_bad_gamma():
    t, lo, lh, _ = _synthetic_gap()
    with pytest.raises(ValueError, match=r"-1\.0"):
        E.eq55_fail_intervals(t, lo, lh, [1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match="merge_gap=-0.1"):
        E.eq55_fail_intervals(t, lo, lh, [1.0, 1.0, 1.0], merge_gap=-0.1)


def test_theory_check_fails_where_the_faced_gap_exceeds_gamma(base_config, tmp_path):
    """e_d (after the optimal Lambda*) within gamma everywhere, lambda_o - lambda_hat not: the
    printed Eq (55) holds 100 %, the condition on what the controller faces does not."""
    cfg = make_config(base_config, **{"scenarios": {"s": base_config["scenarios"]["convex"]}})
    t = np.arange(0, 20, 0.01)
    gamma = [0.4, 0.4, 2.0]
    for ctl in ("sm", "afhsm"):
        lo = np.zeros((t.size, 3)) + 0.1
        lo[t >= 15.0, 0] = 0.6  # gap 0.6 > 0.4 over the last quarter on x
        lh = np.zeros((t.size, 3))
        e_d = np.full((t.size, 3), 0.05)
        meta = json.dumps({"gamma": gamma, "dt": 0.001})
        np.savez(tmp_path / f"s_{ctl}.npz", t=t, V=np.exp(-t), e_d=e_d, lambda_o=lo, lambda_hat=lh, meta=np.array(meta))
    rows = R.theory_checks(cfg, tmp_path)
    for r in rows:
        assert r["frac_condition_x"] == 1.0  # the printed Eq (55)
        assert r["frac_faced_x"] == pytest.approx(0.75)  # what the controller faces
        assert r["frac_faced_y"] == 1.0 and r["frac_faced_all_axes"] == pytest.approx(0.75)
        assert "every 10 control step" in r["sampling"]


# ----------------------------------------------------------------------------- input scaling
def test_input_scaled_basis_is_the_paper_basis_of_the_scaled_inputs(rng):
    c = [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]
    s = np.array([0.03, 0.09, 0.02, 0.03, 0.06, 0.003])
    for _ in range(5):
        S1, S2 = rng.normal(0, 0.01, 3), rng.normal(0, 0.01, 3)
        np.testing.assert_allclose(fuzzy_basis(S1, S2, c, s), fuzzy_basis(S1 / s[:3], S2 / s[3:], c), rtol=1e-12)
    np.testing.assert_array_equal(fuzzy_basis(S1, S2, c), fuzzy_basis(S1, S2, c, np.ones(6)))
    with pytest.raises(ValueError, match="input_scale"):
        fuzzy_basis(S1, S2, c, [1, 1, 1, 1, 0, 1])


def test_membership_scaling_option_reaches_the_spec(short_config):
    on = make_config(short_config, **{"control.membership_scaling": "error_scale"})
    assert Setup.build("short", "afhsm", short_config).spec.input_scale == (1.0,) * 6
    spec = Setup.build("short", "afhsm", on).spec
    assert spec.input_scale == tuple(on["control"]["membership_input_scale"])
    assert Setup.build("short", "sm", on).spec.input_scale == (1.0,) * 6  # SM has no estimator
    with pytest.raises(ValueError, match="membership_scaling"):
        Setup.build("short", "afhsm", make_config(short_config, **{"control.membership_scaling": "wide"}))


def test_input_scaling_makes_the_rules_discriminate_in_the_kernel(short_config):
    """With the paper's memberships the activations barely move; scaled they do, and the kernel's
    psi is the scaled basis of its own S1, S2 (fails if the option is not wired into control_law)."""
    on = make_config(short_config, **{"control.membership_scaling": "error_scale"})
    spread = {}
    for name, cfg in (("none", short_config), ("error_scale", on)):
        r = simulate("short", "afhsm", cfg, record="all")
        after = r.t >= cfg["metrics"]["transient_s"]
        spread[name] = E.activation_spread(r.psi[after])["relative"].max()
        k = int(np.flatnonzero(after)[len(np.flatnonzero(after)) // 2])
        np.testing.assert_allclose(
            r.psi[k], fuzzy_basis(r.S1[k], r.S2[k], r.setup.spec.centres, r.setup.spec.input_scale), rtol=1e-10
        )
    assert spread["none"] < 0.1  # the paper's rule base: nearly constant
    assert spread["error_scale"] > 10 * spread["none"]


# ----------------------------------------------------------------------------- CLI, figure, report fragment
@pytest.fixture(scope="module")
def tiny(base_config):
    return make_config(
        base_config,
        **{
            "scenarios": {
                "triangle": {"waypoints": [[0, 0], [3, 3], [6, 0]], "initial_pose": [0, 0, 0]},
                "convex": {"waypoints": [[0, 0], [3, 0], [3, 3]], "initial_pose": [0, 0, 0]},
            },
            "control.rate_hz": 250,
        },
    )


def test_cli_tables_figure_and_section(tiny, tmp_path):
    import yaml

    cfgp = tmp_path / "config.yaml"
    cfgp.write_text(yaml.safe_dump(tiny))
    out = {
        k: tmp_path / p
        for k, p in (
            ("table", "tables/estimator.csv"),
            ("runs", "tables/estimator_runs.csv"),
            ("rules", "tables/estimator_rules.csv"),
            ("eq55", "robustness/eq55.csv"),
            ("intervals", "robustness/eq55_intervals.csv"),
        )
    }
    args = ["--config", str(cfgp), "--out", str(tmp_path / "estimator")]
    for k, p in out.items():
        args += [f"--out-{k}", str(p)]
    assert E.main(args) == 0
    rows = list(csv.DictReader(open(out["table"])))
    assert {(r["scenario"], r["variant"], r["axis"]) for r in rows} == {
        (s, v, a) for s in ("triangle", "convex") for v in E.VARIANTS for a in E.AXES
    }
    eq = list(csv.DictReader(open(out["eq55"])))
    assert {r["controller"] for r in eq} == {"sm", "afhsm/none", "afhsm/error_scale"}
    for r in eq:
        assert 0.0 <= float(r["share_faced"]) <= 1.0 and float(r["B_diag_min"]) > 0
    for sc in ("triangle", "convex"):
        assert (
            ER.main(
                [
                    "--data",
                    str(tmp_path / "estimator" / f"{sc}.npz"),
                    "--out",
                    str(tmp_path / "estimator" / f"{sc}.png"),
                ]
            )
            == 0
        )
        assert (tmp_path / "estimator" / f"{sc}.png").stat().st_size > 10_000
    html = render("estimator.html.j2", est=ER.estimator_section(tiny, tmp_path), images=True)
    assert "integral action on S2" in html and "identity" in html
    assert html.count("<img") == 2 and "share γ_i &gt; |λ_o,i − λ̂_i|" in html


def test_cli_reports_a_bad_config(tmp_path, capsys):
    p = tmp_path / "bad.yaml"
    p.write_text("uncertainty: 0.6\nrobot: {}\nscenarios: {}\ncontrol: {membership_scaling: wide}\n")
    args = ["--config", str(p), "--out", str(tmp_path)] + sum(
        ([f"--out-{k}", str(tmp_path / f"{k}.csv")] for k in ("table", "runs", "rules", "eq55", "intervals")), []
    )
    assert E.main(args) == 2
    assert "wide" in capsys.readouterr().err
