"""The lane kernel (afhsm.engine._lanes) gives every run the single-run kernel's bits.

Reference: ``run_batch_scalar`` (``tests/_reference_kernels.py``, once ``_kernel._run_batch``), which runs
each robot of a batch through the single-run kernel
(``run_one``) on its own.  Both get the same inputs (per run a plant, disturbance phases, realism
options and a fresh noise generator of its seed) and every output is compared bit for bit: status,
stop step, the record (every column), the metric accumulator and the adaptive parameters Lambda.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numba import typed

import afhsm
from afhsm.engine import _kernel as K
from afhsm.engine import _lanes
from afhsm.engine.batch import _batch_realism
from afhsm.engine.kernel_inputs import _parameters
from afhsm.engine.lane_inputs import LaneInputs, LaneOutputs
from afhsm.engine.simulate import Setup, run_metrics
from afhsm.physics.controllers import (
    CP_C,
    CP_ETA,
    CP_FREEZE,
    CP_GAMMA,
    CP_K1,
    CP_K2,
    CP_KI,
    CP_LQR,
    CP_MINV,
    CP_PHIS,
    CP_PROJ,
    CP_SURF,
    CP_TAUMAX,
    CP_WS,
)
from afhsm.physics.model import UNCERTAIN_PARAMS
from tests._reference_kernels import run_batch_scalar
from tests.conftest import make_config

OUTPUTS = ("rec", "acc", "Lam", "status", "stop")


@pytest.fixture(scope="module")
def six_s(base_config):
    """A 6 s path without a hold (6000 control steps)."""
    return make_config(
        base_config,
        **{
            "scenarios.short": {
                "waypoints": [[0, 0], [4, 0], [4, 4]],
                "initial_pose": [0.3, -0.2, 10.0],
                "duration": 6.0,
            },
            "trajectory.hold_s": 0.0,
        },
    )


def batch(setup: Setup, runs: int, *, every: int = 3, seed: int = 0, amplify=None) -> dict:
    """The batch kernels' arguments for ``runs`` plants of ``setup`` (factors in [1, 1.6]^3, random
    phases; ``amplify`` = {run: factor} multiplies that run's disturbance amplitude)."""
    g = np.random.default_rng(seed)
    factors = 1.0 + 0.6 * g.random((runs, 3))
    plants = np.stack(
        [setup.nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, r, strict=True))).as_array() for r in factors]
    )
    dist = np.repeat(setup.dist[None], runs, axis=0)
    dist[:, 3, :] = 2.0 * np.pi * g.random((runs, 3))
    for b, k in (amplify or {}).items():
        dist[b, 1, :] *= k
    k = setup.inputs()
    n_rec = -(-setup.n_steps // every)
    per_robot = k._replace(p_true=plants, dist=dist, real=_batch_realism(k.real, runs))._asdict()
    return {
        **per_robot,
        "every": every,
        "rec": np.zeros((runs, n_rec, K.NREC)),
        "acc": setup.new_acc(batch=runs),
        "Lam": np.zeros((runs, 3, 7)),
        "status": np.full(runs, -1, np.int64),
        "stop": np.full(runs, -1, np.int64),
    }


def call(kernel, a: dict, rngs) -> None:
    """``kernel`` on the arguments ``a`` (by name) and ``rngs``: the lane kernel on them whole (a
    :class:`LaneInputs` and its :class:`LaneOutputs`), a reference kernel in its own signature's order."""
    if kernel is _lanes.run_batch:
        inputs = LaneInputs(**{n: a[n] for n in LaneInputs._fields})
        kernel(inputs, LaneOutputs(**{n: a[n] for n in LaneOutputs._fields}), every=a["every"], rngs=rngs)
    else:
        kernel(*({**a, "rngs": rngs, **read_only(a)}[p] for p in _parameters(kernel)))


def read_only(a: dict) -> dict:
    """The inputs of ``a`` (every array but the outputs) as read-only copies, as :meth:`Setup.run` passes
    them to the single-run kernel that a reference kernel calls: numba types a read-only array apart from a
    writable one, so writable inputs would compile ``run_one`` again in another signature (about 25 s a
    signature, once per process that meets it first)."""
    out = {}
    for k, v in a.items():
        if k not in OUTPUTS and isinstance(v, np.ndarray) and v.flags.writeable:
            v = v.copy()
            v.flags.writeable = False
            out[k] = v
    return out


def run(kernel, args: dict) -> dict:
    """``kernel`` on copies of ``args`` with fresh generators; the outputs.  The setup's read-only
    arrays (:class:`~afhsm.engine.setup.KernelInputs`) are passed as they are, as the library does."""
    a = {k: (v.copy() if isinstance(v, np.ndarray) and v.flags.writeable else v) for k, v in args.items()}
    call(kernel, a, typed.List([K.noise_generator(s) for s in a["real"][:, K.RL_SEED]]))
    return {k: a[k] for k in OUTPUTS}


def bits(a: np.ndarray) -> np.ndarray:
    return a.view(np.int64) if a.dtype == np.float64 else a


def assert_same_bits(ref: dict, new: dict) -> None:
    """Every output bit for bit, except that a NaN equals any NaN: IEEE 754 leaves the sign and payload
    of a NaN result open and LLVM commutes the operands of + and * (the non-finite run's record)."""
    for k in OUTPUTS:
        assert ref[k].shape == new[k].shape, k
        differ = bits(ref[k]) != bits(new[k])
        if ref[k].dtype == np.float64:
            differ &= ~(np.isnan(ref[k]) & np.isnan(new[k]))
        bad = np.argwhere(differ)
        assert bad.size == 0, f"{k} differs at {bad[:5].tolist()} ({bad.shape[0]} entries)"


def compare(setup: Setup, runs: int = 9, **kw) -> dict:
    args = batch(setup, runs, **kw)
    ref = run(run_batch_scalar, args)
    assert_same_bits(ref, run(_lanes.run_batch, args))
    return ref


CASES = {
    "sm": ("sm", {}, {}),
    "afhsm": ("afhsm", {}, {}),
    "sm_tanh": ("sm_tanh", {}, {}),
    "sta": ("sta", {}, {}),
    "ct_lqr": ("ct_lqr", {}, {}),
    "sm_int": ("sm_int", {}, {}),
    # AFHSM's anti-windup (projection, freeze) with wheel torques that saturate
    "afhsm_antiwindup": ("afhsm", {"control.tau_wheel_max": 0.15}, {"projection": 0.008, "freeze_on_saturation": True}),
    # Eq (26)'s surface and Eq (53)'s update law as printed, Eq (7)'s wheel speeds as printed
    "afhsm_printed": (
        "afhsm",
        {"control.surface": "eq26", "friction.wheel_speed": "eq7_printed"},
        {"adaptation": "eq53"},
    ),
    "afhsm_scaled_two_substeps": (
        "afhsm",
        {"control.membership_scaling": "error_scale", "control.substeps": 2},
        {},
    ),
    "sm_exact_sign_friction": ("sm", {"friction.smoothing_speed": 0.0}, {}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_controller_is_bit_identical_on_lanes(six_s, case):
    ctl, changes, overrides = CASES[case]
    setup = Setup.build("short", ctl, make_config(six_s, **changes), **overrides)
    ref = compare(setup)
    if case == "afhsm_printed":  # the printed surface and law leave the error bound, bit for bit alike
        assert (ref["status"] == K.ERROR_BOUND).all() and (ref["stop"] > 0).all(), ref["status"]
    else:
        assert (ref["status"] == K.OK).all() and (ref["stop"] == setup.n_steps).all(), ref["status"]
    if case == "afhsm_antiwindup":  # the clip and the freeze did act
        assert (ref["acc"][:, 27] > 0).all()  # metrics.A_SAT: saturated instants
        assert np.abs(ref["rec"][:, :, K.R_LAM : K.R_LAM + 21]).max() == 0.008  # the projection clipped


REALISM = {
    "lag": {"realism.actuator_lag_s": 0.02},
    "noise": {
        "realism.noise_w_std": [1e-3, 0.0, 5e-4],
        "realism.noise_w_dot_std": [0.0, 1e-2, 1e-2],
        "realism.seed": 7,
    },
    "delay": {"realism.delay_steps": 1},
    "all": {
        "realism.actuator_lag_s": 0.01,
        "realism.noise_w_std": [1e-3, 1e-3, 1e-3],
        "realism.delay_steps": 1,
        "realism.seed": 3,
    },
}


@pytest.mark.parametrize("ctl", ["sm", "afhsm", "sta", "sm_int"])
@pytest.mark.parametrize("option", sorted(REALISM))
def test_every_realism_option_is_bit_identical_on_lanes(six_s, option, ctl):
    setup = Setup.build("short", ctl, make_config(six_s, **REALISM[option]))
    ref = compare(setup)
    assert (ref["status"] == K.OK).all()


@pytest.mark.parametrize("ctl", ["sm", "afhsm"])
def test_a_run_that_diverges_mid_batch_stops_alone(six_s, ctl):
    """Run 3's disturbance, 100 times larger, drives it out of the error bound in the middle of the
    run; run 5's plant is NaN (non-finite from the first step on); the others run to the end."""
    setup = Setup.build("short", ctl, make_config(six_s, **{"realism.noise_w_std": [1e-3, 1e-3, 1e-3]}))
    args = batch(setup, 11, amplify={3: 100.0})
    args["p_true"][5, 2] = np.nan
    ref = run(run_batch_scalar, args)
    assert ref["status"][3] == K.ERROR_BOUND and 0 < ref["stop"][3] < setup.n_steps - 1000, ref["stop"]
    assert ref["status"][5] == K.NONFINITE and ref["stop"][5] == 1
    others = [b for b in range(11) if b not in (3, 5)]
    assert (ref["status"][others] == K.OK).all() and (ref["stop"][others] == setup.n_steps).all()
    assert_same_bits(ref, run(_lanes.run_batch, args))


def test_all_runs_stopping_ends_the_batch(six_s):
    setup = Setup.build("short", "sm", six_s)
    args = batch(setup, 3, amplify={0: 100.0, 1: 300.0, 2: 1000.0})
    ref = run(run_batch_scalar, args)
    assert (ref["status"] == K.ERROR_BOUND).all()
    assert_same_bits(ref, run(_lanes.run_batch, args))


@pytest.mark.parametrize("runs", [1, 8, 33])
def test_lane_counts_around_the_width_and_the_chunk(six_s, runs):
    """One run (seven padding lanes), exactly the width, and a second chunk of one run."""
    compare(Setup.build("short", "afhsm", six_s), runs=runs, every=1)


def test_a_change_to_one_run_changes_that_run_only(six_s):
    """The comparison can fail: one ulp more of run 2's first phase changes run 2's bits and no other
    run's (the lanes do not mix)."""
    setup = Setup.build("short", "sm", six_s)
    args = batch(setup, 9)
    base = run(_lanes.run_batch, args)
    args["dist"][2, 3, 0] = np.nextafter(args["dist"][2, 3, 0], np.inf)
    moved = run(_lanes.run_batch, args)
    with pytest.raises(AssertionError, match="rec differs"):
        assert_same_bits(base, moved)
    for k in OUTPUTS:
        for b in range(9):
            same = np.array_equal(bits(base[k][b]), bits(moved[k][b]))
            assert same == (b != 2 or k in ("status", "stop", "Lam")), (k, b)


def test_simulate_batch_equals_each_single_run(six_s):
    """The wired path: simulate_batch's metrics equal run_metrics of each robot's own Setup (the single-run door)."""
    cfg = make_config(six_s, **{"realism.noise_w_dot_std": [1e-2, 1e-2, 1e-2], "realism.seed": 5})
    factors = [[1.0, 1.0, 1.0], [1.6, 1.2, 0.9], [1.3, 1.6, 1.6]]
    phases = [[0.0, 0.5, 1.0], [2.0, 1.0, 0.0], [0.1, 0.2, 0.3]]
    b = afhsm.simulate_batch("short", "afhsm", factors, cfg, phases=phases)
    for i, (fac, ph) in enumerate(zip(factors, phases, strict=True)):
        one = Setup.build("short", "afhsm", make_config(cfg, **{"realism.seed": 5 + i}))
        dist = one.dist.copy()
        dist[3, :] = ph
        one = replace(one, plant=one.nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, fac, strict=True))), dist=dist)
        m, status, stop = run_metrics(one)
        assert b.status[i] == status and b.t_stop[i] == stop * one.dt
        for name, v in m.items():
            assert b.metrics[name][i] == v, (i, name)


def test_lanes_for_pads_to_the_width():
    assert [_lanes.lanes_for(n) for n in (1, 7, 8, 9, 32)] == [8, 8, 8, 16, 32]
    assert _lanes.CHUNK % _lanes.LANE_WIDTH == 0


# ---------------------------------------------------------------------------------------------
# per-lane controller settings, initial states and error bounds (runs that share only the trajectory)


def run_each(args: dict) -> dict:
    """The reference for per-run arguments: each run alone through the single-run kernel (a batch of one
    of ``run_batch_scalar``) with its own row of ``cp``, ``x0``, ``bound_pos`` and ``bound_th`` and of
    the per-run arrays, one run after another."""
    a = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in args.items()}
    per_run = ("p_true", "dist", "rec", "acc", "Lam", "status", "stop", "real")
    for b in range(a["p_true"].shape[0]):
        one = {k: (v[b : b + 1] if k in per_run else v) for k, v in a.items()}  # views: the outputs land in a
        one.update(cp=a["cp"][b], x0=a["x0"][b], bound_pos=float(a["bound_pos"][b]), bound_th=float(a["bound_th"][b]))
        call(run_batch_scalar, one, typed.List([K.noise_generator(a["real"][b, K.RL_SEED])]))
    return {k: a[k] for k in OUTPUTS}


#: the controller settings a lane may have of its own, scaled run by run (the kind stays the batch's)
LANE_GAINS = (
    *range(CP_GAMMA, CP_GAMMA + 3),
    CP_ETA,
    *range(CP_K1, CP_K1 + 3),
    *range(CP_K2, CP_K2 + 3),
    *range(CP_KI, CP_KI + 3),
    CP_LQR,
    CP_LQR + 1,
    *range(CP_PHIS, CP_PHIS + 3),
    CP_PROJ,
    CP_TAUMAX,
)


def per_lane(setup: Setup, runs: int = 9, *, x0: bool = True, **kw) -> dict:
    """:func:`batch` with every run's own controller settings (run b's gains x (0.6 + 0.1 b), its
    anti-windup freeze on every other run), initial state and error bounds."""
    args = batch(setup, runs, **kw)
    cp = np.repeat(args["cp"][None], runs, axis=0)
    for b in range(runs):
        cp[b, list(LANE_GAINS)] *= 0.6 + 0.1 * b
        if cp[b, CP_FREEZE] > 0.0 and b % 2:
            cp[b, CP_FREEZE] = 0.0
    args["cp"] = cp
    args["x0"] = np.repeat(args["x0"][None], runs, axis=0)
    if x0:
        args["x0"][:, 0] += 0.01 * np.arange(runs)
        args["x0"][:, 2] -= 0.02 * np.arange(runs)
    args["bound_pos"] = args["bound_pos"] * (1.0 + 0.1 * np.arange(runs))
    args["bound_th"] = np.full(runs, args["bound_th"])
    return args


def compare_each(args: dict) -> dict:
    ref = run_each(args)
    assert_same_bits(ref, run(_lanes.run_batch, args))
    return ref


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_controller_with_settings_per_lane_is_bit_identical(six_s, case):
    ctl, changes, overrides = CASES[case]
    setup = Setup.build("short", ctl, make_config(six_s, **changes), **overrides)
    args = per_lane(setup)
    assert len({r.tobytes() for r in args["cp"]}) == 9  # every lane its own settings
    ref = compare_each(args)
    if case != "afhsm_printed":
        assert (ref["status"] == K.OK).sum() >= 5, ref["status"]


@pytest.mark.parametrize("ctl", ["sm", "afhsm", "sta", "sm_int"])
@pytest.mark.parametrize("option", sorted(REALISM))
def test_every_realism_option_with_settings_per_lane_is_bit_identical(six_s, option, ctl):
    setup = Setup.build("short", ctl, make_config(six_s, **REALISM[option]))
    ref = compare_each(per_lane(setup))
    assert (ref["status"] == K.OK).sum() >= 5, ref["status"]


def test_the_settings_a_batch_shared_may_differ_lane_by_lane(six_s):
    """The surface, the wheel-speed form of p, the membership scales and the fuzzy centres of AFHSM's
    cp, taken lane by lane from differently configured setups, in one batch."""
    variants = [
        {},
        {"control.surface": "eq26"},
        {"control.membership_scaling": "error_scale"},
        {"friction.wheel_speed": "eq7_printed"},
        {"control.fuzzy_centres": [0.15, 0.1, 0.05, 0.3, 0.2, 0.1]},
    ]
    cps = [Setup.build("short", "afhsm", make_config(six_s, **v)).inputs().cp for v in variants]
    setup = Setup.build("short", "afhsm", six_s)
    args = per_lane(setup, runs=10, x0=False)
    args["cp"] = np.stack([cps[b % len(cps)] for b in range(10)])
    for i in (CP_SURF, CP_WS, CP_MINV, CP_C):
        assert len({float(v) for v in args["cp"][:, i]}) > 1, i
    compare_each(args)


@pytest.mark.parametrize("ctl", ["sm", "afhsm"])
def test_a_lane_with_its_own_settings_diverging_mid_batch_stops_alone(six_s, ctl):
    """Run 4 (its own gains, its disturbance 100 times larger) leaves the error bound in the middle of
    the run; run 6's initial state is NaN (non-finite at the first step); the others run to the end."""
    setup = Setup.build("short", ctl, six_s)
    args = per_lane(setup, runs=11, amplify={4: 100.0})
    args["x0"][6, 1] = np.nan
    ref = run_each(args)
    assert ref["status"][4] == K.ERROR_BOUND and 0 < ref["stop"][4] < setup.n_steps - 500, ref["stop"]
    assert ref["status"][6] == K.NONFINITE and ref["stop"][6] == 0
    others = [b for b in range(11) if b not in (4, 6)]
    assert (ref["status"][others] == K.OK).all() and (ref["stop"][others] == setup.n_steps).all(), ref["status"]
    assert_same_bits(ref, run(_lanes.run_batch, args))


def test_one_lane_s_settings_change_that_lane_only(six_s):
    """The per-lane comparison can fail: one ulp more of run 2's gamma_x moves run 2's bits only."""
    setup = Setup.build("short", "afhsm", six_s)
    args = per_lane(setup)
    base = run(_lanes.run_batch, args)
    args["cp"][2, CP_GAMMA] = np.nextafter(args["cp"][2, CP_GAMMA], np.inf)
    moved = run(_lanes.run_batch, args)
    with pytest.raises(AssertionError, match="differs"):
        assert_same_bits(base, moved)
    for b in range(9):
        assert np.array_equal(bits(base["rec"][b]), bits(moved["rec"][b])) == (b != 2), b
    # and the reference sees the same: run 2's own row is used, not run 0's
    assert_same_bits(run_each(args), moved)


def test_a_batch_of_mixed_controller_kinds_is_refused(six_s):
    sm, af = (Setup.build("short", c, six_s) for c in ("sm", "afhsm"))
    args = batch(sm, 3)
    args["cp"] = np.stack([sm.inputs().cp, af.inputs().cp, sm.inputs().cp])
    with pytest.raises(ValueError, match="one controller kind"):
        run(_lanes.run_batch, args)


def _trig_inputs():
    """Headings and phases (|x| up to 30), the reduction's large range, the branch thresholds, tiny and
    subnormal values, multiples of pi/2 and the values next to them, ±0, ±inf and NaN."""
    g = np.random.default_rng(31)
    x = np.concatenate(
        [
            g.uniform(-30.0, 30.0, 40000),
            g.uniform(-1.0, 1.0, 10000),
            g.uniform(-1.6e6, 1.6e6, 10000),
            np.pi / 4 * (1.0 + np.arange(-40, 40) * 2.0**-52),
            np.arange(-64, 65) * (np.pi / 2),
            np.logspace(-320, -4, 400),
            [0.0, 1e-9, 2.0**-26, 2.0**-27, 1.4901161193847656e-08, 1.6470993291652855e6, 1.7e6, 1e300],
            [np.inf, np.nan],
        ]
    )
    x = np.concatenate([x, -x])
    x = np.concatenate([x, np.nextafter(x, np.inf), np.nextafter(x, -np.inf)])
    return x[: len(x) - len(x) % 8]


def _bits_of(a):
    return np.asarray(a, dtype=np.float64).view(np.int64)


def test_the_lanes_sincos_with_selects_has_detmath_s_bits():
    """``_lane_ops.sincos_select`` (detmath's paths all evaluated, then selected), compiled in a lane loop
    as run_lanes uses it, gives ``detmath.sincos``'s bits on every input, the special ones included."""
    from numba import njit

    from afhsm.engine._lane_ops import sincos_select
    from afhsm.numerics import detmath

    @njit(error_model="numpy")
    def lanes(x, s, c):
        for i in range(x.shape[0]):
            s[i], c[i] = sincos_select(x[i])

    x = _trig_inputs()
    s, c = np.empty_like(x), np.empty_like(x)
    lanes(x, s, c)
    ref = np.array([detmath.sincos(v) for v in x])
    assert np.array_equal(_bits_of(s), _bits_of(ref[:, 0]))
    assert np.array_equal(_bits_of(c), _bits_of(ref[:, 1]))


def test_the_inline_detmath_with_llvm_bit_casts_has_detmath_s_bits():
    """``detmath_inline`` (``_bits`` / ``_from_bits`` / ``int`` bound to LLVM bitcast / fptosi) gives
    detmath's bits for the functions the lane loops inline: exp, tanh, sincos, sin, cos."""
    from numba import njit

    from afhsm.engine._lane_ops import detmath_inline as dm
    from afhsm.numerics import detmath

    @njit(error_model="numpy")
    def lanes(x, out):
        for i in range(x.shape[0]):
            out[0, i] = dm.exp(x[i])
            out[1, i] = dm.tanh(x[i])
            out[2, i], out[3, i] = dm.sincos(x[i])
            out[4, i] = dm.sin(x[i])
            out[5, i] = dm.cos(x[i])

    x = np.concatenate([_trig_inputs(), np.linspace(-750.0, 712.0, 20001), -np.logspace(-3, 2, 2000)])
    out = np.empty((6, x.shape[0]))
    lanes(x, out)
    for k, f in enumerate((detmath.exp, detmath.tanh, None, None, detmath.sin, detmath.cos)):
        if f is not None:
            assert np.array_equal(_bits_of(out[k]), _bits_of([f(v) for v in x])), f.__name__
    ref = np.array([detmath.sincos(v) for v in x])
    assert np.array_equal(_bits_of(out[2]), _bits_of(ref[:, 0]))
    assert np.array_equal(_bits_of(out[3]), _bits_of(ref[:, 1]))
