"""Setup cost and multiverse throughput; a script, not a test.

    python benchmarks/bench_multiverse.py [--points 40] [--json results/benchmark_multiverse.json]

Measured side by side in one run, after warm-up (compiled kernels loaded):

1. ``kernel``: the compiled closed loop alone (``_kernel.run_one``), convex
   scenario with the default configuration (100 s path + hold, 1 kHz);
2. ``setup``: ``Setup.build`` (trajectory sampling + a priori gains over the 8 corners);
3. ``public``: one ``afhsm.simulate("convex", "afhsm", record=None)``; the target is
   ``public / kernel <= 1.5``;
4. throughput of the multiverse on 2 worker processes (one numba thread each), every
   setup step included (config per point, Setup.build, kernel, metrics): (a) the
   default point repeated (convex + triangle, SM + AFHSM), (b) the first points of the
   default Morris design; reported as runs/s and as "100 s-equivalent" runs/s
   (control steps / 1e5 per second); target >= 35 closed-loop 100 s runs/s;
5. peak memory (max RSS) of a worker and of this process.
Best of ``--repeats`` for 1-3.  The machine's load is printed: other jobs slow everything.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _best(f, repeats):
    b = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        b = min(b, time.perf_counter() - t0)
    return b


def single(repeats: int) -> dict:

    import afhsm
    from afhsm.engine.simulate import Setup

    afhsm.simulate("convex", "afhsm", record=None)
    s = Setup.build("convex", "afhsm")

    def kernel():
        s.run()

    out = {"steps": s.n_steps}
    # interleaved so that a change of machine load hits all three alike
    ks, ss, ps = [], [], []
    for _ in range(repeats):
        ks.append(_best(kernel, 1))
        ss.append(_best(lambda: Setup.build("convex", "afhsm"), 1))
        ps.append(_best(lambda: afhsm.simulate("convex", "afhsm", record=None), 1))
    out.update(kernel_s=min(ks), setup_s=min(ss), public_s=min(ps))
    out["public_over_kernel"] = out["public_s"] / out["kernel_s"]
    out["setup_over_kernel"] = out["setup_s"] / out["kernel_s"]
    return out


def control_steps(cfg: dict, choices, design, rows) -> int:
    """Control steps the ``run_points`` rows actually simulated (a run that diverges stops early)."""
    from afhsm.study.multiverse import runs as M

    points = {r["point"] for r in rows}
    rate = {i: float(M.point_config(cfg, choices, design[i], 0)["control"]["rate_hz"]) for i in points}
    return sum(int(round(r["t_stop"] * rate[r["point"]])) for r in rows)


def _worker(args):
    mode, indices = args
    from afhsm.config import default_config
    from afhsm.study.multiverse import runs as M

    cfg = default_config()
    ch = M.load_choices(ROOT / "config" / "assumptions.yaml", cfg)
    import numpy as np

    if mode == "default":
        design = np.tile([c.u0 for c in ch], (max(indices) + 1, 1))
    else:
        design = M.make_design(ch, cfg["multiverse"])
    M.run_points(cfg, ch, design, [indices[0]], 0)  # warm-up (load the compiled code)
    t0 = time.perf_counter()
    rows = M.run_points(cfg, ch, design, indices, int(cfg["multiverse"]["seed"]))
    el = time.perf_counter() - t0
    return {
        "runs": len(rows),
        "seconds": el,
        "steps": control_steps(cfg, ch, design, rows),
        "maxrss_MiB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def throughput(mode: str, points: int, procs: int = 2) -> dict:
    os.environ["NUMBA_NUM_THREADS"] = "1"
    chunks = [list(range(points * j // procs, points * (j + 1) // procs)) for j in range(procs)]
    ctx = mp.get_context("spawn")
    t0 = time.perf_counter()
    with ctx.Pool(procs) as pool:
        res = pool.map(_worker, [(mode, c) for c in chunks])
    wall = max(r["seconds"] for r in res)
    runs = sum(r["runs"] for r in res)
    steps = sum(r["steps"] for r in res)
    return {
        "mode": mode,
        "points": points,
        "processes": procs,
        "runs": runs,
        "wall_s": wall,
        "runs_per_s": runs / wall,
        "equivalent_100s_runs_per_s": steps / 1e5 / wall,
        "worker_maxrss_MiB": max(r["maxrss_MiB"] for r in res),
        "pool_total_s": time.perf_counter() - t0,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    res = {"load_before": os.getloadavg(), "cpu_count": os.cpu_count()}
    res["single"] = single(a.repeats)
    print("single:", res["single"], flush=True)
    res["throughput_default"] = throughput("default", a.points)
    print("throughput (default point):", res["throughput_default"], flush=True)
    res["throughput_design"] = throughput("design", a.points)
    print("throughput (Morris design):", res["throughput_design"], flush=True)
    res["main_maxrss_MiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    res["load_after"] = os.getloadavg()
    print("peak RSS of this process (MiB):", res["main_maxrss_MiB"], "load:", res["load_after"])
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
