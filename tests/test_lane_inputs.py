"""A lane batch's LaneInputs: complete (every parameter of the lane kernel but the batch's own arrays),
in the kernel's order, built once per batch, per-run rows the batch's own, shared arrays read-only."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from afhsm.engine import _lanes
from afhsm.engine.kernel_inputs import _parameters
from afhsm.engine.lane_inputs import PER_RUN, LaneInputs, LaneOutputs
from afhsm.engine.setup import KernelInputs, Setup
from afhsm.physics.controllers import CP_KIND
from afhsm.physics.metrics import A_BLOCK
from tests.conftest import make_config

#: the lane kernel's parameters that are the batch's own, not what its runs read
BATCH_OWN = {"every", "rec", "acc", "Lam", "status", "stop", "rngs"}


@pytest.fixture(scope="module")
def short(base_config):
    """A 2 s path, measurement noise on (so ``real`` is not all zero)."""
    path = {"waypoints": [[0, 0], [1, 0]], "initial_pose": [0.1, -0.1, 5.0], "duration": 2.0}
    noise = {"realism.noise_w_std": [1e-3, 0.0, 1e-3], "realism.seed": 5}
    return make_config(base_config, **{"scenarios.short": path, **noise})


@pytest.fixture(scope="module")
def runs(short) -> list[KernelInputs]:
    """Three runs of one trajectory with their own gains, plants and phases."""
    out = []
    for i, g in enumerate((0.5, 1.0, 1.7)):
        s = Setup.build("short", "sm", short, gamma=[g, g, 2 * g])
        dist = np.array(s.dist)
        dist[3, :] = [0.3 * i, 1.0, 2.0]
        out.append(dataclasses.replace(s, plant=s.nominal.perturbed({"d": 1.0 + 0.2 * i}), dist=dist).inputs())
    return out


def differences(batch: LaneInputs, inputs: list[KernelInputs]) -> list[str]:
    """The fields in which ``batch`` is not what runs ``inputs`` read, bit for bit: row b of a per-run
    field is run b's, a shared field is every run's (type, shape, dtype and bits)."""

    def same(x, y) -> bool:
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            x, y = np.asarray(x), np.asarray(y)
            return x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()
        return type(x) is type(y) and (x == y or (x != x and y != y))

    out = []
    for name in LaneInputs._fields:
        mine = getattr(batch, name)
        if name in PER_RUN:
            ok = len(mine) == len(inputs) and all(
                same(mine[b], np.asarray(getattr(k, name), dtype=np.float64)) for b, k in enumerate(inputs)
            )
        else:
            ok = all(same(mine, getattr(k, name)) for k in inputs)
        if not ok:
            out.append(name)
    return out


def test_the_fields_are_the_kernel_parameters_less_the_batchs_own():
    params = _parameters(_lanes._run_chunks)
    assert set(params) - set(LaneInputs._fields) == BATCH_OWN
    assert list(LaneInputs._fields) == [p for p in params if p not in BATCH_OWN]  # in the kernel's order
    # the same fields as one run's, the outputs those the kernel fills
    assert LaneInputs._fields == KernelInputs._fields
    assert set(LaneOutputs._fields) == BATCH_OWN - {"every", "rngs"}


def test_arguments_follow_the_kernels_signature(runs):
    def kernel(rec, wd, dt, every, p_true):
        pass

    b = LaneInputs.stack(runs)
    assert b.arguments(kernel, rec="R", every="E") == ("R", b.wd, b.dt, "E", b.p_true)
    with pytest.raises(TypeError, match="every"):
        b.arguments(kernel, rec="R")  # a parameter not given
    with pytest.raises(TypeError, match="evry"):
        b.arguments(kernel, rec="R", every="E", evry="E")  # no parameter of it
    with pytest.raises(TypeError, match="wd"):
        b.arguments(kernel, rec="R", every="E", wd="W")  # the runs', not the batch's own
    out = LaneOutputs.new(np.zeros((3, 40)))
    args = b.arguments(_lanes._run_chunks, every=1, rngs="G", **out._asdict())
    by_name = dict(zip(_parameters(_lanes._run_chunks), args, strict=True))
    assert by_name["p_true"] is b.p_true and by_name["acc"] is out.acc and by_name["rngs"] == "G"


def test_a_stack_is_each_runs_inputs(runs):
    b = LaneInputs.stack(runs)
    assert b.runs == 3 and differences(b, runs) == []
    assert b.cp.shape == (3, runs[0].cp.shape[0]) and b.x0.shape == (3, 6) and b.bound_th.shape == (3,)
    assert len({r.tobytes() for r in b.cp}) == 3 and len({r.tobytes() for r in b.p_true}) == 3
    # one setup's inputs with a row per run for what is given, the rest broadcast
    k = runs[0]
    one = LaneInputs.of(k, p_true=b.p_true, dist=b.dist, real=b.real)
    assert differences(one, [k, k, k]) == ["p_true", "dist"]
    assert one.cp.shape == (3, k.cp.shape[0]) and (one.cp == k.cp).all() and (one.x0 == k.x0).all()
    with pytest.raises(TypeError, match="wd"):
        LaneInputs.of(k, wd=k.wd)  # shared, not a row per run


def test_the_comparison_can_fail(runs):
    b = LaneInputs.stack(runs)
    moved = b.dist.copy()
    moved[1, 3, 0] = np.nextafter(moved[1, 3, 0], np.inf)
    assert differences(b.replace(dist=moved), runs) == ["dist"]
    assert differences(b.replace(substeps=2), runs) == ["substeps"]
    assert differences(LaneInputs.stack(runs[::-1]), runs) == ["cp", "p_true", "dist"]  # rows in another order
    assert differences(LaneInputs.stack(runs[:2]), runs) == list(PER_RUN)  # a run short


def test_per_run_rows_are_its_own_and_shared_arrays_read_only(runs):
    b = LaneInputs.stack(runs)
    for name in PER_RUN:  # writable (a read-only array is another numba type), C-ordered, not the runs' arrays
        a = getattr(b, name)
        assert a.flags.writeable and a.flags.c_contiguous and a.dtype == np.float64, name
        assert not any(np.shares_memory(a, getattr(k, name)) for k in runs), name
    for name in ("p_nom", "f", "wd"):
        a = getattr(b, name)
        assert not a.flags.writeable, name
        with pytest.raises(ValueError, match="read-only"):
            a[(0,) * a.ndim] = 1.0
    assert np.shares_memory(b.wd, runs[0].wd)  # a view of the memoised trajectory, not a copy
    with pytest.raises(dataclasses.FrozenInstanceError):
        b.cp = b.cp  # frozen


def test_a_wrong_batch_is_refused(short, runs):
    af = Setup.build("short", "afhsm", short).inputs()
    assert af.cp[CP_KIND] != runs[0].cp[CP_KIND]
    with pytest.raises(ValueError, match="one controller kind"):
        LaneInputs.stack([runs[0], af])
    with pytest.raises(ValueError, match="broadcast"):
        LaneInputs.of(runs[0], p_true=np.stack([k.p_true for k in runs]), x0=np.zeros((2, 6)))  # 2 rows, 3 runs
    acc = np.zeros((3, 40))
    acc[1, A_BLOCK] = 7.0  # another run's block length: not one layout
    with pytest.raises(ValueError, match="one accumulator layout"):
        _lanes.run_batch(LaneInputs.stack(runs), LaneOutputs.new(acc))
