"""Per-step cost of the compiled closed loop, part by part, against a floor; a script, not a test.

    python benchmarks/bench_kernel_parts.py [--repeats 7] [--json PATH]

One control step of :func:`afhsm.engine._kernel.run_one` (substeps = 1, metrics only) is

* the control law :func:`afhsm.physics.controllers.control_law` once (for AFHSM with the fuzzy basis
  :func:`afhsm.physics.fuzzy.basis_values`, Eq 67: 7 exp);
* the plant acceleration :func:`afhsm.physics.model.plant_accel` (Eq 1) four times, one per RK4 stage
  (each: sin and cos of the heading, the wheel map T(w), friction with 4 square roots and
  4 divisions, the closed-form inertia solve);
* the metric accumulator :func:`afhsm.physics.metrics.accumulate_step` once;
* the rest: the RK4 combinations, the disturbance's phase rotation, the finiteness and error
  bound checks, the adaptive update (AFHSM, 21 products), the loop.

The parts timed alone add up to about the whole step (90-115 % of it over sittings): in the
kernel the processor overlaps one part's arithmetic with the next part's (the out-of-order
window spans the inlined helpers), so "the rest" is not measurable as a difference and is not
reported.

Each part is timed alone in a compiled loop over the states of the convex AFHSM paper run
(every control step of it, so the branches of sign() and saturation are the run's), best of
``--repeats``, per call.  The floor counts the calls a step cannot avoid with this arithmetic
(sin/cos, exp, sqrt, division) at their measured cost on this machine, each timed in a loop of
independent calls (throughput, the best case).  Numba compiles for the project's fixed
target (:mod:`afhsm.numerics._numba_cache`), without fast-math, as the kernel is.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

import afhsm.numerics._numba_cache  # noqa: E402,F401  (fixes the target before anything compiles)
from afhsm.config import default_config  # noqa: E402
from afhsm.engine import _kernel as K  # noqa: E402
from afhsm.numerics.borrow import borrow  # noqa: E402
from afhsm.physics.controllers import CO_SIZE, CO_TAU_W, control_law  # noqa: E402
from afhsm.physics.fuzzy import basis_values  # noqa: E402
from afhsm.physics.metrics import NACC, accumulate_step  # noqa: E402

try:  # the block counter of the accumulator; a revision before it (bench_all.py --vs) finds the block itself
    from afhsm.physics.metrics import next_block
except ImportError:  # pragma: no cover - older revisions only
    next_block = None
from afhsm.engine.simulate import Setup  # noqa: E402
from afhsm.physics.model import derived_constants, plant_accel  # noqa: E402

SCENARIO = "convex"


# ------------------------------------------------------------------ compiled loops, one per part
@njit
def _loop_control(cp, qn, f, eps, X, WD, Lam, T, co):
    # borrowed views as in the kernel: no reference counting of the per-call views
    cp, qn, f, X, WD, Lam, T, co = (
        borrow(cp),
        borrow(qn),
        borrow(f),
        borrow(X),
        borrow(WD),
        borrow(Lam),
        borrow(T),
        borrow(co),
    )
    s = 0.0
    for i in range(X.shape[0]):
        control_law(cp, qn, f, eps, X[i], WD[i], Lam, T, co)
        s += co[CO_TAU_W]
    return s


@njit
def _loop_basis(V, c, w, out):
    V, c, w, out = borrow(V), borrow(c), borrow(w), borrow(out)
    s = 0.0
    for i in range(V.shape[0]):
        basis_values(V[i], 0, 3, c, 0, w, 0, out, 0)
        s += out[3]
    return s


@njit
def _loop_accel(qt, X, TW, D, f, eps, ws_mode, T, out):
    qt, X, TW, D, f, T, out = borrow(qt), borrow(X), borrow(TW), borrow(D), borrow(f), borrow(T), borrow(out)
    s = 0.0
    for i in range(X.shape[0]):
        plant_accel(qt, X[i], TW[i], D[i], f, eps, ws_mode, T, out)
        s += out[0]
    return s


@njit
def _loop_accumulate(acc, E, TAU, TW, Z, SAT):
    acc, E, TAU, TW, Z, SAT = borrow(acc), borrow(E), borrow(TAU), borrow(TW), borrow(Z), borrow(SAT)
    blk, in_block = NACC, 0
    for i in range(E.shape[0]):
        accumulate_step(acc, E[i], TAU[i], TW[i], Z[i], SAT[i], i, blk)
        blk, in_block = next_block(acc, blk, in_block)
    return acc[0]


@njit
def _loop_accumulate_divided(acc, E, TAU, TW, Z, SAT):  # accumulate_step(..., n) of older revisions
    acc, E, TAU, TW, Z, SAT = borrow(acc), borrow(E), borrow(TAU), borrow(TW), borrow(Z), borrow(SAT)
    for i in range(E.shape[0]):
        accumulate_step(acc, E[i], TAU[i], TW[i], Z[i], SAT[i], i)
    return acc[0]


@njit
def _loop_sincos(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += math.sin(x[i]) + math.cos(x[i])
    return s


@njit
def _loop_exp(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += math.exp(x[i])
    return s


@njit
def _loop_sqrt_div(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i] / math.sqrt(x[i] * x[i] + 0.01)  # the friction's regularised sign, Eq (6)
    return s


@njit
def _loop_add(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i]
    return s


def _best(f, *args, repeats: int) -> float:
    f(*args)  # compile
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f(*args)
        best = min(best, time.perf_counter() - t0)
    return best


def measure(repeats: int) -> dict:
    cfg = default_config()
    out: dict = {"parts_ns": {}, "floor_ns": {}, "counts": {}}
    # the paper run's states, every control step
    su = Setup.build(SCENARIO, "afhsm", cfg)
    N = su.n_steps
    rec = np.zeros((N, K.NREC))
    su.run(rec=rec, every=1)
    X = np.ascontiguousarray(np.hstack([rec[:, K.R_W : K.R_W + 3], rec[:, K.R_WDOT : K.R_WDOT + 3]]))
    WD = np.ascontiguousarray(su.wd)
    TW = np.ascontiguousarray(rec[:, K.R_TW : K.R_TW + 4])
    E = np.ascontiguousarray(X[:, :3] - WD[:, :3])
    TAU = np.ascontiguousarray(rec[:, K.R_TAU : K.R_TAU + 3])
    Z = np.ascontiguousarray(rec[:, K.R_ZETA : K.R_ZETA + 4])
    SAT = np.ascontiguousarray(rec[:, K.R_SAT])
    V = np.ascontiguousarray(np.hstack([rec[:, K.R_S1 : K.R_S1 + 3], rec[:, K.R_S2 : K.R_S2 + 3]]))
    t = np.arange(N) * su.dt
    D = np.ascontiguousarray(su.dist[0] + su.dist[1] * np.sin(su.dist[2] * t[:, None] + su.dist[3]))  # Eq (10)
    k = su.inputs()
    qn, qt = derived_constants(k.p_nom), derived_constants(k.p_true)
    T, co, Lam = np.empty((4, 3)), np.zeros(CO_SIZE), np.zeros((3, 7))
    # whole steps: the kernel itself, metrics only
    for ctl in ("afhsm", "sm"):
        s = Setup.build(SCENARIO, ctl, cfg)
        out["parts_ns"][f"step_{ctl}"] = 1e9 * _best(lambda s=s: s.run(), repeats=repeats) / N
    for ctl in ("afhsm", "sm"):
        cp = Setup.build(SCENARIO, ctl, cfg).spec.as_array()
        out["parts_ns"][f"control_{ctl}"] = (
            1e9 * _best(_loop_control, cp, qn, k.f, k.eps, X, WD, Lam, T, co, repeats=repeats) / N
        )
    cpa = su.spec.as_array()
    from afhsm.physics.controllers import CP_C, CP_MINV

    c, w = np.ascontiguousarray(cpa[CP_C : CP_C + 6]), np.ascontiguousarray(cpa[CP_MINV : CP_MINV + 6])
    out["parts_ns"]["basis"] = 1e9 * _best(_loop_basis, V, c, w, np.empty(7), repeats=repeats) / N
    out["parts_ns"]["accel"] = (
        1e9 * _best(_loop_accel, qt, X, TW, D, k.f, k.eps, k.ws_mode, T, np.empty(3), repeats=repeats) / N
    )
    loop_acc = _loop_accumulate if next_block is not None else _loop_accumulate_divided
    out["parts_ns"]["accumulate"] = 1e9 * _best(lambda: loop_acc(su.new_acc(), E, TAU, TW, Z, SAT), repeats=repeats) / N
    # primitives, independent calls (throughput) on the run's own magnitudes
    th = np.ascontiguousarray(X[:, 2])
    ex = np.ascontiguousarray(-np.abs(V[:, 0]) * 10.0)
    zz = np.ascontiguousarray(X[:, 3] * 20.0 + 0.01)
    loop_ns = 1e9 * _best(_loop_add, th, repeats=repeats) / N
    out["floor_ns"]["sin+cos"] = 1e9 * _best(_loop_sincos, th, repeats=repeats) / N - loop_ns
    out["floor_ns"]["exp"] = 1e9 * _best(_loop_exp, ex, repeats=repeats) / N - loop_ns
    out["floor_ns"]["sqrt+div"] = 1e9 * _best(_loop_sqrt_div, zz, repeats=repeats) / N - loop_ns
    out["floor_ns"]["loop"] = loop_ns
    # calls per step that this arithmetic cannot avoid (substeps = 1): the control law's and the
    # four RK4 stages' headings are different states except the first stage's, which the kernel
    # evaluates at the control law's state (LLVM may or may not share it: counted once)
    out["counts"] = {
        "sin+cos": {"afhsm": 4 + 1, "sm": 4 + 1},
        "exp": {"afhsm": 7, "sm": 0},
        "sqrt+div": {"afhsm": 4 + 4 * 4 + 1, "sm": 4 + 4 * 4 + 1},  # friction 4 per law/stage, |e_xy|
    }
    for ctl in ("afhsm", "sm"):
        out["floor_ns"][f"total_{ctl}"] = sum(out["floor_ns"][p] * n[ctl] for p, n in out["counts"].items())
        p = out["parts_ns"]
        out["parts_ns"][f"sum_{ctl}"] = p[f"control_{ctl}"] + 4 * p["accel"] + p["accumulate"]
    out["steps"] = N
    out["machine"] = {"python": sys.version.split()[0], "platform": platform.platform(), "cpu": _cpu()}
    return out


def _cpu() -> str:
    try:
        for line in open("/proc/cpuinfo", encoding="utf-8"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def table(r: dict) -> str:
    p, f = r["parts_ns"], r["floor_ns"]
    rows = [
        ("one control step (the kernel, metrics only)", p["step_afhsm"], p["step_sm"]),
        ("control law `control_law` (AFHSM: with the fuzzy basis)", p["control_afhsm"], p["control_sm"]),
        ("… of which the fuzzy basis `basis_values` (7 exp)", p["basis"], 0.0),
        ("plant acceleration `plant_accel` × 4 RK4 stages", 4 * p["accel"], 4 * p["accel"]),
        ("metric accumulator `accumulate_step`", p["accumulate"], p["accumulate"]),
        ("sum of the three parts, each timed alone", p["sum_afhsm"], p["sum_sm"]),
        ("floor: sin/cos, exp, sqrt and division calls at their throughput", f["total_afhsm"], f["total_sm"]),
    ]
    lines = ["| part | AFHSM (ns per step) | SM (ns per step) |", "|---|---|---|"]
    lines += [f"| {name} | {a:.0f} | {b:.0f} |" for name, a, b in rows]
    lines.append("")
    lines.append(
        "Primitives, ns per call (independent calls, the loop's own "
        f"{f['loop']:.1f} ns removed): sin + cos {f['sin+cos']:.1f}, exp {f['exp']:.1f}, "
        f"sqrt + division {f['sqrt+div']:.1f}; per step: sin + cos × {r['counts']['sin+cos']['afhsm']}, "
        f"exp × {r['counts']['exp']['afhsm']} (AFHSM), sqrt + division × {r['counts']['sqrt+div']['afhsm']}."
    )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    r = measure(args.repeats)
    print(table(r))
    print(f"\n{r['steps']} control steps; {r['machine']['cpu']}, Python {r['machine']['python']}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(r, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
