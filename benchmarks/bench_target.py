"""Speed of the project's fixed numba target against the host CPU's, side by side.

    python benchmarks/bench_target.py [--repeats 7] [--rounds 3] [--targets generic,host]

Each round runs one fresh process per target (``AFHSM_NUMBA_CPU_NAME``; ``host`` is
the CPU LLVM detects here), alternating so that the machine's drift hits both
alike.  A process compiles (or loads) its kernels, then times, best of
``--repeats``: the compiled closed loop of the convex AFHSM paper run (110 s at
1 kHz, metrics only) and the four runs of one multiverse design point (setup
included).  Prints per target the best and median over rounds, and the ratio.
No timing enters the tests.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

WORKER = r"""
import json, sys, time
import numpy as np
import afhsm
from afhsm.engine import _kernel as K
from afhsm.engine.simulate import Setup
from afhsm.config import load_config
from afhsm.study.multiverse.runs import load_choices, make_design, point_config, point_seed, run_point
repeats = int(sys.argv[1])
s = Setup.build("convex", "afhsm")
s.run()  # compile / load
kernel = []
for _ in range(repeats):
    t0 = time.perf_counter(); s.run(); kernel.append(time.perf_counter() - t0)
cfg = load_config("config/config.yaml")
ch = load_choices("config/assumptions.yaml", cfg)
u = make_design(ch, cfg["multiverse"])[7]
run_point(point_config(cfg, ch, u, point_seed(1, 7)))
point = []
for _ in range(repeats):
    c = point_config(cfg, ch, u, point_seed(1, 7)); t0 = time.perf_counter(); run_point(c); point.append(time.perf_counter() - t0)
import numba
print(json.dumps({"target": numba.config.CPU_NAME, "kernel_s": min(kernel), "point_s": min(point),
                  "steps": int(s.n_steps)}))
"""


def _host() -> str:
    import llvmlite.binding as ll

    return ll.get_host_cpu_name()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--targets", default="generic,host")
    args = ap.parse_args(argv)
    targets = [_host() if t == "host" else t for t in args.targets.split(",")]
    res = {t: [] for t in targets}
    for _ in range(args.rounds):
        for t in targets:
            env = dict(os.environ, AFHSM_NUMBA_CPU_NAME=t, NUMBA_NUM_THREADS="1")
            out = subprocess.run(
                [sys.executable, "-c", WORKER, str(args.repeats)], cwd=ROOT, env=env, capture_output=True, text=True
            )
            if out.returncode:
                print(out.stderr[-2000:], file=sys.stderr)
                return 1
            res[t].append(json.loads(out.stdout))
    base = targets[0]
    print(f"{'target':>12} {'kernel best':>12} {'median':>9} {'per step':>9} {'point best':>11} {'median':>9}")
    for t in targets:
        k = [r["kernel_s"] for r in res[t]]
        p = [r["point_s"] for r in res[t]]
        ns = 1e9 * min(k) / res[t][0]["steps"]
        print(
            f"{t:>12} {min(k):11.4f}s {statistics.median(k):8.4f}s {ns:7.0f}ns {min(p):10.4f}s {statistics.median(p):8.4f}s"
        )
    for t in targets[1:]:
        rk = statistics.median(r["kernel_s"] for r in res[base]) / statistics.median(r["kernel_s"] for r in res[t])
        rp = statistics.median(r["point_s"] for r in res[base]) / statistics.median(r["point_s"] for r in res[t])
        print(f"{base} / {t} (medians): kernel {rk:.3f}x, design point {rp:.3f}x  ({time.strftime('%Y-%m-%d')})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
