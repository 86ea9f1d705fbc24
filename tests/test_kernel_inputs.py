"""A Setup's KernelInputs: complete (every parameter of the compiled loop but the run's own), built once
with the Setup, read-only, and never stale (a frozen Setup; ``dataclasses.replace`` builds new ones)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import afhsm
from afhsm.engine import _kernel as K
from afhsm.engine.kernel_inputs import _parameters
from afhsm.engine.setup import KernelInputs, Setup
from afhsm.physics.metrics import finalize
from afhsm.physics.model import UNCERTAIN_PARAMS
from tests.conftest import make_config

#: run_one's parameters that are the run's own, not the setup's
RUN_OWN = {"every", "rec", "acc", "Lam", "rng"}


@pytest.fixture(scope="module")
def short(base_config):
    """A 6 s path without a hold, measurement noise on (so ``real`` is not all zero)."""
    return make_config(
        base_config,
        **{
            "scenarios.short": {"waypoints": [[0, 0], [1, 0]], "initial_pose": [0.1, -0.1, 5.0], "duration": 6.0},
            "trajectory.hold_s": 0.0,
            "realism.noise_w_dot_std": [1e-3, 1e-3, 1e-3],
            "realism.seed": 3,
        },
    )


def differences(a: KernelInputs, b: KernelInputs) -> list[str]:
    """The fields in which ``a`` and ``b`` differ, bit for bit (type, shape, dtype and bits)."""
    out = []
    for name in KernelInputs._fields:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            x, y = np.asarray(x), np.asarray(y)
            same = x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()
        else:
            same = type(x) is type(y) and (x == y or (x != x and y != y))
        if not same:
            out.append(name)
    return out


def test_the_fields_are_the_kernel_parameters_less_the_runs_own():
    params = _parameters(K.run_one)
    assert set(params) - set(KernelInputs._fields) == RUN_OWN
    assert set(KernelInputs._fields) <= set(params)
    assert list(KernelInputs._fields) == [p for p in params if p not in RUN_OWN]  # in the kernel's order


def test_arguments_follow_the_kernels_signature():
    def kernel(rec, wd, dt, every, p_true):
        pass

    k = KernelInputs(*range(len(KernelInputs._fields)))
    assert k.arguments(kernel, rec="R", every="E") == ("R", k.wd, k.dt, "E", k.p_true)
    with pytest.raises(TypeError, match="every"):
        k.arguments(kernel, rec="R")  # a parameter not given
    with pytest.raises(TypeError, match="evry"):
        k.arguments(kernel, rec="R", every="E", evry="E")  # no parameter of it
    with pytest.raises(TypeError, match="wd"):
        k.arguments(kernel, rec="R", every="E", wd="W")  # the setup's, not the run's


@pytest.mark.parametrize("controller", ["sm", "afhsm", "sta", "ct_lqr"])
def test_a_setups_inputs_are_a_fresh_builds(short, controller):
    overrides = {"gamma": (0.5, 0.6, 0.7)} if controller == "sm" else {}
    s = Setup.build("short", controller, short, **overrides)
    again = Setup.build("short", controller, short, **overrides)
    assert s.inputs() is s.inputs() is s.kernel  # built once, not per call
    assert differences(s.inputs(), again.inputs()) == []
    assert differences(s.inputs(), KernelInputs.of(s)) == []
    k = s.inputs()
    assert k.p_true.tobytes() == s.plant.as_array().tobytes() and k.dist.tobytes() == s.dist.tobytes()
    assert k.real[K.RL_SEED] == 3 and k.eps == float(short["friction"]["smoothing_speed"])
    args = s.kernel_args(np.zeros((0, K.NREC)), s.new_acc(), np.zeros((3, 7)), 2)
    assert len(args) == len(_parameters(K.run_one)) == 19
    by_name = dict(zip(_parameters(K.run_one), args, strict=True))
    assert by_name["every"] == 2 and by_name["p_true"] is k.p_true and by_name["dist"] is k.dist


def test_the_comparison_can_fail(short):
    s = Setup.build("short", "afhsm", short)
    k = s.inputs()
    moved = k.dist.copy()
    moved[3, 0] = np.nextafter(moved[3, 0], np.inf)
    assert differences(k, k._replace(dist=moved)) == ["dist"]
    assert differences(k, k._replace(substeps=2, bound_th=float(k.bound_th))) == ["substeps"]
    # a Setup changed behind the frozen dataclass's back: its KernelInputs is stale, and it shows
    other = s.nominal.perturbed({"d": 1.5})
    object.__setattr__(s, "plant", other)
    assert differences(s.inputs(), KernelInputs.of(s)) == ["p_true"]


def test_the_arrays_are_read_only_views(short):
    s = Setup.build("short", "afhsm", short)
    k = s.inputs()
    arrays = {n: getattr(k, n) for n in KernelInputs._fields if isinstance(getattr(k, n), np.ndarray)}
    assert set(arrays) == {"cp", "p_nom", "p_true", "f", "dist", "x0", "wd", "real"}
    for name, a in arrays.items():
        assert not a.flags.writeable, name
        with pytest.raises(ValueError, match="read-only"):
            a[(0,) * a.ndim] = 1.0
    # views: the Setup's own arrays (and the memoised wd shared with other Setups) keep their flags
    assert s.dist.flags.writeable and s.x0.flags.writeable and s.friction.flags.writeable
    assert np.shares_memory(k.wd, s.wd) and np.shares_memory(k.dist, s.dist)


def test_a_stale_setup_cannot_be_made(short):
    s = Setup.build("short", "afhsm", short)
    other = s.nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, (1.6, 1.2, 0.9), strict=True)))
    for name, value in (("plant", other), ("dist", s.dist * 2.0), ("x0", s.x0 + 0.1), ("kernel", s.kernel)):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(s, name, value)
    assert differences(s.inputs(), KernelInputs.of(s)) == []
    dist = s.dist.copy()
    dist[3, :] = [0.1, 0.2, 0.3]
    t = dataclasses.replace(s, plant=other, dist=dist)
    assert differences(t.inputs(), KernelInputs.of(t)) == []
    assert differences(s.inputs(), t.inputs()) == ["p_true", "dist"]
    assert t.inputs().p_true.tobytes() == other.as_array().tobytes()
    assert t.inputs().dist.tobytes() == dist.tobytes()
    spec = dataclasses.replace(s.spec, eta=2.0 * s.spec.eta)
    assert differences(s.inputs(), dataclasses.replace(s, spec=spec).inputs()) == ["cp"]
    with pytest.raises(ValueError, match="init=False"):
        dataclasses.replace(s, kernel=s.kernel)  # the inputs come from the fields, never given


def test_simulate_with_a_plant_runs_the_replaced_setup(short):
    """simulate(plant=...) replaces the Setup's plant (a new Setup): its run is that of the new KernelInputs."""
    s = Setup.build("short", "sm", short)
    p = s.nominal.perturbed({"d": 1.3})
    r = afhsm.simulate("short", "sm", short, record=None, plant=p)
    assert r.setup.plant == p and r.setup.inputs().p_true.tobytes() == p.as_array().tobytes()
    status, stop, acc, _ = dataclasses.replace(s, plant=p).run()
    m, m0 = finalize(acc, s.dt), finalize(s.run()[2], s.dt)
    assert (r.metrics["status"], r.metrics["t_stop"]) == (status, stop * s.dt)
    assert all(r.metrics[n] == m[n] for n in m) and m["rmse_x"] != m0["rmse_x"]
