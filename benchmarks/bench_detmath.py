"""Speed of afhsm.numerics.detmath's functions against the C library's, side by side in one process.

    python benchmarks/bench_detmath.py [--n 100000] [--repeats 7]

For each function, a compiled loop (numba, the project's target) calls it on ``--n`` inputs of the
range the project uses and sums the results, and the same loop calls numba's ``math.<f>`` (glibc's
libm, FMA variants where the CPU has FMA); NumPy's ufunc over the same array is the third column.
ns per call, best of ``--repeats`` (throughput: the calls are independent).  The loops are compiled
in memory (no cache) before timing.  Prints the CPU and the numba target.  No timing enters the tests.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

# name, detmath call, libm call, NumPy call, inputs (rng -> tuple of arrays)
CASES = [
    ("sin", "dm.sin(x[i])", "math.sin(x[i])", "np.sin(x)", lambda r, n: (r.uniform(-8 * math.pi, 8 * math.pi, n),)),
    ("cos", "dm.cos(x[i])", "math.cos(x[i])", "np.cos(x)", lambda r, n: (r.uniform(-8 * math.pi, 8 * math.pi, n),)),
    (
        "sincos",
        "_sc(x[i])",
        "math.sin(x[i]) + math.cos(x[i])",
        "np.sin(x) + np.cos(x)",
        lambda r, n: (r.uniform(-8 * math.pi, 8 * math.pi, n),),
    ),
    ("exp", "dm.exp(x[i])", "math.exp(x[i])", "np.exp(x)", lambda r, n: (r.uniform(-50.0, 0.0, n),)),
    ("log", "dm.log(x[i])", "math.log(x[i])", "np.log(x)", lambda r, n: (np.exp(r.uniform(-7.0, 7.0, n)),)),
    ("log10", "dm.log10(x[i])", "math.log10(x[i])", "np.log10(x)", lambda r, n: (np.exp(r.uniform(-7.0, 7.0, n)),)),
    (
        "atan2",
        "dm.atan2(x[i], y[i])",
        "math.atan2(x[i], y[i])",
        "np.arctan2(x, y)",
        lambda r, n: (r.standard_normal(n), r.standard_normal(n)),
    ),
    (
        "hypot",
        "dm.hypot(x[i], y[i])",
        "math.hypot(x[i], y[i])",
        "np.hypot(x, y)",
        lambda r, n: (r.standard_normal(n), r.standard_normal(n)),
    ),
    (
        "pow",
        "dm.pow(x[i], y[i])",
        "math.pow(x[i], y[i])",
        "np.power(x, y)",
        lambda r, n: (np.exp2(r.uniform(0.0, 10.0, n)), r.uniform(0.0, 1.0, n)),
    ),
    (
        "exp10",
        "dm.exp10(x[i])",
        "math.pow(10.0, x[i])",
        "np.power(10.0, x)",
        lambda r, n: (r.uniform(-1.53, 0.48, n),),
    ),
    ("tanh", "dm.tanh(x[i])", "math.tanh(x[i])", "np.tanh(x)", lambda r, n: (r.uniform(-3.0, 3.0, n),)),
]

_SINCOS = """
@numba.njit(fastmath=False, error_model="numpy")
def _sc(v):
    s, c = dm.sincos(v)
    return s + c
"""
_LOOP = """
@numba.njit(fastmath=False, error_model="numpy")
def {name}(x, y):
    s = 0.0
    for i in range(x.size):
        s += {call}
    return s
"""


def _best(f, args, repeats):
    f(*args)
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f(*args)
        best = min(best, time.perf_counter() - t0)
    return best


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)

    import llvmlite.binding as ll
    import numba

    from afhsm.numerics import detmath as dm

    rng = np.random.default_rng(31)
    print(f"CPU: {cpu_name()} (LLVM: {ll.get_host_cpu_name()}); numba target: {numba.config.CPU_NAME or 'host'}")
    print(f"{args.n} inputs per function, best of {args.repeats}; ns per call")
    print("| function | detmath (compiled) | numba math.* (libm) | detmath / libm | NumPy ufunc |")
    print("|---|---|---|---|---|")
    for name, dcall, lcall, ncall, gen in CASES:
        xs = gen(rng, args.n)
        x = np.ascontiguousarray(xs[0])
        y = np.ascontiguousarray(xs[1] if len(xs) > 1 else xs[0])
        ns = {"numba": numba, "dm": dm, "math": math}
        exec(_SINCOS, ns)
        exec(_LOOP.format(name="det", call=dcall), ns)
        exec(_LOOP.format(name="lib", call=lcall), ns)
        t_det = _best(ns["det"], (x, y), args.repeats) / args.n * 1e9
        t_lib = _best(ns["lib"], (x, y), args.repeats) / args.n * 1e9
        t_np = _best(eval(f"lambda x, y: {ncall}", {"np": np}), (x, y), args.repeats) / args.n * 1e9
        print(f"| {name} | {t_det:.2f} | {t_lib:.2f} | {t_det / t_lib:.2f} | {t_np:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
