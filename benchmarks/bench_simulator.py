"""Benchmark of the closed-loop simulator (not a test: run it by hand).

    python benchmarks/bench_simulator.py [--quick] [--json results/benchmark.json]

Measures, on the paper's convex scenario (100 s, 1 kHz control = 10^5 steps):

1. first-call cost: a fresh process with an empty numba cache (compile) and with
   the cache filled (load);
2. one run, after warm-up: microseconds per control step (best of 5), SM and AFHSM;
3. batch throughput: closed-loop 100 s runs per second, metrics on the fly;
4. peak memory (max RSS) of a metrics-only batch of 1000 robots, in a subprocess;
5. the same closed loop (tanh boundary layer, continuous time) under scipy
   ``solve_ivp`` (RK45) and python-control ``input_output_response`` over a 10 s
   horizon, scaled to 100 s, as a ratio against the compiled kernel with the
   same boundary layer.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

import afhsm
from afhsm.engine import _kernel as K
from afhsm.engine.simulate import Setup
from afhsm.physics.controllers import CO_PSI, CO_S2, CO_SIZE, CO_TAU_WHEEL, control_law
from afhsm.physics.model import derived_constants, plant_accel

SCENARIO = "convex"
PHI = 0.01  # boundary layer (m/s) for the variable-step baselines


def _kernel_seconds(setup: Setup, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        st, _, _, _ = setup.run()
        best = min(best, time.perf_counter() - t0)
        assert st == K.OK
    return best


def first_call_cost() -> dict:
    code = textwrap.dedent(f"""
        import time; t0 = time.perf_counter()
        import afhsm
        afhsm.simulate("{SCENARIO}", "afhsm", record=None)
        afhsm.simulate_batch("{SCENARIO}", "sm", [[1.0, 1.0, 1.0]])
        print(time.perf_counter() - t0)
    """)
    out = {}
    with tempfile.TemporaryDirectory() as empty:
        for label, env_extra in (("cold_compile_s", {"NUMBA_CACHE_DIR": empty}), ("warm_cache_s", {})):
            env = dict(os.environ, **env_extra)
            res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
            out[label] = float(res.stdout.strip().splitlines()[-1])
    return out


def single_run(repeats: int = 5) -> dict:
    out = {}
    for ctl in ("sm", "afhsm"):
        s = Setup.build(SCENARIO, ctl)
        sec = _kernel_seconds(s, repeats)
        out[ctl] = {"seconds_per_run": sec, "us_per_step": sec / s.n_steps * 1e6, "steps": s.n_steps}
    return out


def batch_throughput(n_robots: int) -> dict:
    rng = np.random.default_rng(1)
    out = {}
    for ctl in ("sm", "afhsm"):
        factors = 1.0 + 0.6 * rng.uniform(-1, 1, (n_robots, 3))
        afhsm.simulate_batch(SCENARIO, ctl, factors[:2])
        t0 = time.perf_counter()
        b = afhsm.simulate_batch(SCENARIO, ctl, factors)
        el = time.perf_counter() - t0
        out[ctl] = {
            "robots": n_robots,
            "seconds": el,
            "runs_per_second": n_robots / el,
            "diverged": int(np.count_nonzero(b.status)),
        }
    return out


def batch_peak_memory(n_robots: int) -> dict:
    code = textwrap.dedent(f"""
        import resource, numpy as np, afhsm
        rng = np.random.default_rng(2)
        f = 1.0 + 0.6 * rng.uniform(-1, 1, ({n_robots}, 3))
        b = afhsm.simulate_batch("{SCENARIO}", "afhsm", f)
        print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
    """)
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return {
        "robots": n_robots,
        "peak_rss_MiB": float(res.stdout.strip().splitlines()[-1]),
        "wall_s": time.perf_counter() - t0,
    }


def _ode_rhs(setup: Setup):
    """Continuous closed loop (no ZOH): state [w, w_dot, Lambda (21)], tanh boundary layer."""
    cp = setup.spec.as_array()
    qn, qt = derived_constants(setup.nominal.as_array()), derived_constants(setup.plant.as_array())
    f, eps = setup.friction, float(setup.config["friction"]["smoothing_speed"])
    traj, dist, eta = setup.trajectory, setup.dist, setup.spec.eta
    T, co, acc = np.empty((4, 3)), np.empty(CO_SIZE), np.empty(3)

    def rhs(t, z):
        wd = traj.sample([t])[0]
        lam = z[6:].reshape(3, 7)
        control_law(cp, qn, f, eps, z[:6], wd, lam, T, co)
        delta = dist[0] + dist[1] * np.sin(dist[2] * t + dist[3])
        plant_accel(qt, z[:6], co[CO_TAU_WHEEL : CO_TAU_WHEEL + 4], delta, f, eps, 0, T, acc)
        dlam = (
            eta * np.outer(co[CO_S2 : CO_S2 + 3], co[CO_PSI : CO_PSI + 7])
            if setup.controller == "afhsm"
            else np.zeros((3, 7))
        )
        return np.concatenate([z[3:6], acc, dlam.ravel()])

    return rhs


def variable_step_ratio(horizon: float) -> dict:
    import control as ct
    from scipy.integrate import solve_ivp

    s = Setup.build(SCENARIO, "afhsm", boundary_layer=PHI)
    per_100 = _kernel_seconds(s, 3)
    rhs = _ode_rhs(s)
    z0 = np.concatenate([s.x0, np.zeros(21)])
    out = {"horizon_s": horizon, "boundary_layer": PHI, "kernel_tanh_seconds_per_100s": per_100}
    rhs(0.0, z0)  # compile the numba functions called from Python before timing
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, horizon), z0, method="RK45", rtol=1e-6, atol=1e-9)
    el = time.perf_counter() - t0
    out["solve_ivp"] = {
        "seconds": el,
        "nfev": int(sol.nfev),
        "success": bool(sol.success),
        "seconds_per_100s": el * 100.0 / horizon,
        "ratio": el * 100.0 / horizon / per_100,
    }
    sys_ = ct.nlsys(lambda t, x, u, params: rhs(t, x), None, states=27, inputs=0, outputs=27)
    tt = np.linspace(0.0, horizon, int(horizon * 100) + 1)
    t0 = time.perf_counter()
    ct.input_output_response(sys_, tt, 0, X0=z0, solve_ivp_method="RK45", solve_ivp_kwargs={"rtol": 1e-6, "atol": 1e-9})
    el = time.perf_counter() - t0
    out["input_output_response"] = {
        "seconds": el,
        "seconds_per_100s": el * 100.0 / horizon,
        "ratio": el * 100.0 / horizon / per_100,
    }
    # the ZOH kernel with exact sign(), the configuration every figure uses
    out["kernel_sign_seconds_per_100s"] = _kernel_seconds(Setup.build(SCENARIO, "afhsm"), 3)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small batch sizes and a 2 s baseline horizon")
    ap.add_argument("--json", default=None, help="write the results here")
    args = ap.parse_args(argv)
    res = {
        "machine": {
            "python": platform.python_version(),
            "cpu_count": os.cpu_count(),
            "processor": platform.processor() or platform.machine(),
            "numba": __import__("numba").__version__,
        }
    }
    res["first_call"] = first_call_cost()
    print("first call:", res["first_call"], flush=True)
    res["single"] = single_run()
    print("single run:", res["single"], flush=True)
    res["batch"] = batch_throughput(40 if args.quick else 200)
    print("batch:", res["batch"], flush=True)
    res["memory"] = batch_peak_memory(100 if args.quick else 1000)
    print("memory:", res["memory"], flush=True)
    res["baselines"] = variable_step_ratio(2.0 if args.quick else 10.0)
    print("baselines:", res["baselines"], flush=True)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
