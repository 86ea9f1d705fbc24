"""Speed of the a priori pass on sample lanes against today's scalar pass, side by side in one process.

    python benchmarks/bench_apriori.py [--scenarios triangle convex] [--repeats 7] [--threads 1]

For each scenario, the inputs Setup.build hands to :func:`afhsm.engine.design.corner_bounds` at the default
configuration, then, alternating old / new, best of ``--repeats``:

* the compiled pass over the whole run: today's ``bounds_along_scalar`` (``tests/_reference_kernels.py``) against
  the lane pass :func:`afhsm.engine._design._bounds_along`, in ns per corner-sample (pass time / (samples x
  8 corners)), one chunk;
* ``corner_bounds`` itself: today's (``corner_bounds_scalar`` of ``tests/_reference_kernels.py``: the pass on the whole
  run and again on each smooth piece) against the lane pass once;
* ``Setup.build(scenario, "afhsm")`` with its caches cleared before each call (a new configuration:
  trajectory sampling, the a priori pass and the gains), with ``corner_bounds`` as today's and as now.

Wall time (``perf_counter``) and the process's CPU time (``process_time``: on a shared machine the
other processes' load stretches the wall time, not the CPU time) are both printed; the ratios are
old / new.  ``--threads`` numba threads (default 1: per core; the pass splits the run in that many
chunks).  Then the lane pass is compiled afresh in memory and its machine code searched for packed
AVX / AVX-512 instructions (``ymm`` / ``zmm`` registers) and for FMA (``vfmadd`` ...: there must be
none).  Prints the CPU (``llvmlite.binding.get_host_cpu_name()``) and numba's target.  No timing
enters the tests.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests' reference kernels


def _cpu_model() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "?"


def _best(fn, repeats):
    wall, cpu = [], []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return min(wall), min(cpu)


def _pair(old, new, repeats):
    """Best of ``repeats`` of each, alternating old / new (one warm-up call each)."""
    old(), new()
    o, n = [], []
    for _ in range(repeats):
        o.append(_best(old, 1))
        n.append(_best(new, 1))
    return (min(x[0] for x in o), min(x[1] for x in o)), (min(x[0] for x in n), min(x[1] for x in n))


def _asm_counts(asm: str) -> dict:
    packed = re.findall(r"\bv\w+p[sd]\s[^\n]*%([yz])mm", asm)
    return {
        "packed zmm ops": sum(1 for r in packed if r == "z"),
        "packed ymm ops": sum(1 for r in packed if r == "y"),
        "scalar sd ops": len(re.findall(r"\bv\w+sd\s", asm)),
        "fma": len(re.findall(r"\bvf(?:n?m(?:add|sub))\w*", asm)),
    }


def _scenario(scenario, cfg, repeats, m):
    """The three rows of one scenario; returns the pass's arguments (for the machine code)."""
    np, design, _design, sim, Setup, ControllerSpec, WHEEL_SPEED_MODES, ref = m
    seen = {}

    def spy(*a, **kw):
        seen["a"], seen["kw"] = a, kw
        return design.corner_bounds(*a, **kw)

    sim.corner_bounds = spy
    try:
        Setup.build(scenario, "afhsm", cfg)
    finally:
        sim.corner_bounds = design.corner_bounds
    (nominal, u, wd, times), kw = seen["a"], seen["kw"]
    n = wd.shape[0]
    ws = {v: k for k, v in WHEEL_SPEED_MODES.items()}[int(kw["wheel_speed_mode"])]
    cp = ControllerSpec("sm", sigma=kw["sigma"], tau_wheel_max=kw["tau_wheel_max"], wheel_speed=ws).as_array()
    corners = np.stack([c.as_array() for c in design.box_corners(nominal, u)])
    C = corners.shape[0]
    pargs = (
        cp,
        nominal.as_array(),
        corners,
        np.asarray(kw["friction"], dtype=np.float64),
        float(kw["smoothing_speed"]),
        int(kw["wheel_speed_mode"]),
        np.ascontiguousarray(kw["dist"]),
        np.ascontiguousarray(wd),
        np.ascontiguousarray(times),
        False,
        10,
        1,
    )

    def outs():
        return [np.empty((C, 3)) for _ in range(5)] + [np.empty((C, 3, 3))]

    o_old, o_new = outs(), outs()
    (w_o, c_o), (w_n, c_n) = _pair(
        lambda: ref.bounds_along_scalar(*pargs, *o_old),
        lambda: _design._bounds_along(*pargs, *o_new),
        repeats,
    )
    same = all(a.tobytes() == b.tobytes() for a, b in zip(o_old, o_new, strict=True))
    per = 1e9 / (n * C)
    print(f"\n{scenario}: {n} samples x {C} corners, breaks {list(kw['breaks'])}")
    print(
        f"  pass, ns per corner-sample   wall {w_o * per:6.2f} -> {w_n * per:6.2f}  ({w_o / w_n:4.2f} x)"
        f"   cpu {c_o * per:6.2f} -> {c_n * per:6.2f}  ({c_o / c_n:4.2f} x)   outputs bit-identical: {same}"
    )
    (w_o, c_o), (w_n, c_n) = _pair(
        lambda: ref.corner_bounds_scalar(nominal, u, wd, times, **kw),
        lambda: design.corner_bounds(nominal, u, wd, times, **kw),
        repeats,
    )
    new, old = (
        design.corner_bounds(nominal, u, wd, times, **kw),
        ref.corner_bounds_scalar(nominal, u, wd, times, **kw),
    )
    same = all(np.asarray(new[k]).tobytes() == np.asarray(old[k]).tobytes() for k in old)
    print(
        f"  corner_bounds, ms            wall {w_o * 1e3:6.1f} -> {w_n * 1e3:6.1f}  ({w_o / w_n:4.2f} x)"
        f"   cpu {c_o * 1e3:6.1f} -> {c_n * 1e3:6.1f}  ({c_o / c_n:4.2f} x)   every field bit-identical: {same}"
    )

    def build_old():
        sim.corner_bounds = ref.corner_bounds_scalar
        try:
            return Setup.build(scenario, "afhsm", cfg)
        finally:
            sim.corner_bounds = design.corner_bounds

    def build_new():
        return Setup.build(scenario, "afhsm", cfg)

    (w_o, c_o), (w_n, c_n) = _pair(build_old, build_new, repeats)
    print(
        f"  Setup.build(afhsm), ms       wall {w_o * 1e3:6.1f} -> {w_n * 1e3:6.1f}  ({w_o / w_n:4.2f} x)"
        f"   cpu {c_o * 1e3:6.1f} -> {c_n * 1e3:6.1f}  ({c_o / c_n:4.2f} x)"
    )

    return pargs, C, n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="+", default=["triangle", "convex"])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    os.environ.setdefault("NUMBA_NUM_THREADS", str(args.threads))

    import llvmlite.binding as llvm
    import numba
    import numpy as np
    from numba import njit

    import afhsm
    import afhsm.engine.setup  # noqa: F401
    from afhsm.engine import _design, design
    from afhsm.engine.simulate import Setup
    from afhsm.physics.controllers import ControllerSpec
    from afhsm.physics.model import WHEEL_SPEED_MODES
    from tests import _reference_kernels as ref

    sim = sys.modules["afhsm.engine.setup"]  # Setup.build reads corner_bounds there
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    print(
        f"CPU: {_cpu_model()}; LLVM host name {llvm.get_host_cpu_name()}; numba target "
        f"{os.environ.get('NUMBA_CPU_NAME', '?')}; numba threads {numba.get_num_threads()}; lanes {_design.LANES}"
    )
    cfg = afhsm.default_config()
    m = (np, design, _design, sim, Setup, ControllerSpec, WHEEL_SPEED_MODES, ref)
    for scenario in args.scenarios:
        pargs, C, n = _scenario(scenario, cfg, args.repeats, m)
    # the machine code of the lane pass, compiled afresh (a cached function keeps no assembly)
    fresh = njit(error_model="numpy")(_design.bounds_lanes.py_func)
    lo = [np.empty((C, 3)) for _ in range(6)] + [np.empty((C, 3, 3))]
    fresh(*pargs[:11], np.empty(0, dtype=np.int64), 0, min(n, 100), *lo)
    lanes = _asm_counts("\n".join(fresh.inspect_asm().values()))
    fresh_old = njit(ref.bounds_chunk_scalar.py_func)
    fresh_old(*pargs[:11], 0, min(n, 100), *lo[:3], *lo[4:])
    scalar = _asm_counts("\n".join(fresh_old.inspect_asm().values()))
    print(f"\nmachine code, lane pass:   {lanes}")
    print(f"machine code, scalar pass: {scalar}")
    return 0 if lanes["fma"] == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
