"""The lane kernel (:mod:`afhsm.engine._lanes`) against today's scalar loop, side by side in one process.

Run-steps per second per core (one numba thread) of :func:`afhsm.engine._lanes.run_batch` and of
the reference ``run_batch_scalar`` of ``tests/_reference_kernels.py`` (each run the single-run kernel, one after
another: the scalar loop ``simulate_batch`` called before the lane kernel), on the same inputs: one setup of the
default configuration, B plants drawn as the Monte Carlo draws them (factors in [1, 1.6]^3, random
disturbance phases), metrics only.  The two results are compared bit for bit before anything is
timed.  Each timing is the best of ``--repeat`` alternating runs (the machine is shared).  The CPU is
named by LLVM's host name, the target numba compiles for.

    python benchmarks/bench_lanes.py [--scenario convex] [--controller afhsm sm] [--runs 32] [--repeat 3]
        [--asm] [--remarks]

A third timing, ``own``, runs the same batch with every run's own controller settings (``cp`` of shape
(B, CP_SIZE): run b's gains x (0.9 + 0.2 b / B), as the fronts' sweeps and the multiverse give them),
compared bit for bit with each run alone through the reference kernel with its own row.

``--asm`` counts the packed double-precision instructions (``v...pd`` on ``ymm`` / ``zmm``) against
the scalar ones (``v...sd``) in the lane kernel's machine code, to see whether LLVM vectorised it.  A
kernel loaded from numba's cache has no machine code to show: run it with a fresh cache
(``NUMBA_CACHE_DIR=$(mktemp -d)``).

``--remarks`` prints LLVM's loop-vectoriser remarks (which loops it vectorised, and why not the others) on
stderr while the kernels compile: with a fresh cache, and ``NUMBA_DEBUGINFO=1`` for their line numbers
(``... 2>&1 | grep _lane_loop``).
"""

from __future__ import annotations

import argparse
import copy
import os
import re
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests' reference kernels
os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # per core

import llvmlite.binding as llb  # noqa: E402
import numpy as np  # noqa: E402

import afhsm  # noqa: E402
from afhsm.engine import _kernel as K  # noqa: E402
from afhsm.engine import _lane_loop, _lanes  # noqa: E402
from afhsm.engine.kernel_inputs import _parameters  # noqa: E402
from afhsm.engine.lane_inputs import LaneOutputs  # noqa: E402
from afhsm.engine.simulate import BatchArgs, Setup, batch_args, noise_generators  # noqa: E402
from afhsm.numerics._numba_cache import target  # noqa: E402
from tests._reference_kernels import run_batch_scalar  # noqa: E402


def random_batch(setup: Setup, runs: int, seed: int = 0) -> BatchArgs:
    """The lane kernel's arguments for ``runs`` plants of ``setup`` (no record): factors in [1, 1.6]^3
    and phases in [0, 2 pi)^3 drawn as the Monte Carlo draws them."""
    g = np.random.default_rng(seed)
    factors = 1.0 + 0.6 * g.random((runs, 3))
    phases = 2.0 * np.pi * g.random((runs, 3))
    return batch_args(setup, factors, phases)


def fresh(args: BatchArgs) -> BatchArgs:
    """Copies of the output arrays: the same inputs for every timed call (each call makes new generators)."""
    return args._replace(outputs=LaneOutputs(*(a.copy() for a in args.outputs)))


def own_settings(args: BatchArgs) -> BatchArgs:
    """``args`` with every run's own controller settings: run b's gains x (0.9 + 0.2 b / B)."""
    from afhsm.physics.controllers import CP_ETA, CP_GAMMA, CP_K1, CP_K2, CP_KI, CP_LQR, CP_PHIS

    B = args.inputs.runs
    cp = args.inputs.cp.copy()
    gains = [*range(CP_GAMMA, CP_GAMMA + 3), CP_ETA, *range(CP_K1, CP_K1 + 3), *range(CP_K2, CP_K2 + 3)]
    gains += [*range(CP_KI, CP_KI + 3), CP_LQR, CP_LQR + 1, *range(CP_PHIS, CP_PHIS + 3)]
    for b in range(B):
        cp[b, gains] *= 0.9 + 0.2 * b / B
    return args._replace(inputs=args.inputs.replace(cp=cp))


def lanes(a: BatchArgs) -> None:
    _lanes.run_batch(a.inputs, a.outputs)


def scalar(a: BatchArgs, b0: int = 0, nb: int | None = None) -> None:
    """The reference on the runs b0 .. b0 + nb - 1 of ``a``: their plants, disturbances, realism and
    outputs, and run b0's controller settings, initial state and error bounds (the reference's are shared)."""
    i, o = a.inputs, a.outputs
    rows = slice(b0, i.runs if nb is None else b0 + nb)
    args = {n: getattr(i, n) for n in i._fields} | {n: v[rows] for n, v in o._asdict().items()}
    args |= {n: getattr(i, n)[rows] for n in ("p_true", "dist", "real")}
    args |= {"cp": i.cp[b0], "x0": i.x0[b0], "bound_pos": float(i.bound_pos[b0]), "bound_th": float(i.bound_th[b0])}
    args |= {"every": 1, "rngs": noise_generators(i.real[rows])}
    run_batch_scalar(*(args[p] for p in _parameters(run_batch_scalar)))


def each_alone(a: BatchArgs) -> None:
    """The reference of per-run settings: each run alone (a batch of one of ``run_batch_scalar``) with its row."""
    for b in range(a.inputs.runs):
        scalar(a, b, 1)


def timed(fn, args: BatchArgs) -> tuple[float, BatchArgs]:
    a = fresh(args)
    t0 = time.perf_counter()
    fn(a)
    return time.perf_counter() - t0, a


def packed_counts(dispatcher) -> dict:
    asm = "\n".join(dispatcher.inspect_asm().values())
    return {
        "zmm_pd": len(re.findall(r"\bv\w+pd\s+[^\n]*zmm", asm)),
        "ymm_pd": len(re.findall(r"\bv\w+pd\s+[^\n]*ymm", asm)),
        "scalar_sd": len(re.findall(r"\bv\w+sd\b", asm)),
        "fma": len(re.findall(r"\bvfn?m(add|sub)", asm)),
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="convex")
    ap.add_argument("--controller", nargs="+", default=["afhsm", "sm"])
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--asm", action="store_true")
    ap.add_argument("--remarks", action="store_true")
    opts = ap.parse_args(argv)
    if opts.remarks:
        for kind in ("", "-missed", "-analysis"):
            llb.set_option("", f"-pass-remarks{kind}=loop-vectorize")
    print(f"CPU (LLVM host name): {llb.get_host_cpu_name()}; numba target: {target()}; numba threads: 1")
    cfg = copy.deepcopy(afhsm.default_config())
    for ctl in opts.controller:
        setup = Setup.build(opts.scenario, ctl, cfg)
        args = random_batch(setup, opts.runs)
        small = random_batch(setup, 2)
        timed(scalar, small)  # compile / load both before timing
        timed(lanes, small)
        own = own_settings(args)
        timed(lanes, own_settings(small))
        best = {"scalar": np.inf, "lanes": np.inf, "own": np.inf}
        res = {}
        for _ in range(opts.repeat):
            for name, fn, a in (
                ("scalar", scalar, args),
                ("lanes", lanes, args),
                ("own", lanes, own),
            ):
                dt, out = timed(fn, a)
                best[name] = min(best[name], dt)
                res[name] = out
        _, alone = timed(each_alone, own)
        for n in LaneOutputs._fields:
            assert np.array_equal(getattr(res["scalar"].outputs, n), getattr(res["lanes"].outputs, n)), (
                f"lane kernel differs in {n}"
            )
            assert np.array_equal(getattr(alone.outputs, n), getattr(res["own"].outputs, n)), (
                f"lane kernel (own settings) differs in {n}"
            )
        steps = int(res["scalar"].outputs.stop.sum())
        own_steps = int(res["own"].outputs.stop.sum())
        rate = {k: (own_steps if k == "own" else steps) / v for k, v in best.items()}
        print(
            f"{opts.scenario}/{ctl}: {opts.runs} runs, {steps} run-steps, bit-identical; "
            f"scalar {rate['scalar'] / 1e6:.3f} M run-steps/s ({1e9 / rate['scalar']:.0f} ns/step), "
            f"lanes {rate['lanes'] / 1e6:.3f} M run-steps/s ({1e9 / rate['lanes']:.0f} ns/step): "
            f"ratio {rate['lanes'] / rate['scalar']:.2f}x; "
            f"own settings per run {1e9 / rate['own']:.0f} ns/step ({own_steps} run-steps, bit-identical)"
        )
    if opts.asm:
        for name, fn in (("lane kernel", _lane_loop.run_lanes), ("scalar kernel", K.run_one)):
            counts = packed_counts(fn)
            note = " (loaded from the cache: set a fresh NUMBA_CACHE_DIR)" if not any(counts.values()) else ""
            print(f"{name} machine code: {counts}{note}")


if __name__ == "__main__":
    main()
