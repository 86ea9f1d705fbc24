"""This tree against a previous commit, side by side: setup, kernel, design points; a script, not a test.

    python benchmarks/bench_all.py [--vs HEAD~1] [--rounds 3] [--repeats 5] [--points 8] [--json PATH]
    python benchmarks/bench_all.py --profile 10      # cProfile of Setup.build on new configurations

The previous revision (``--vs``, default ``HEAD~1``) is checked out with ``git worktree
add`` into a temporary folder (removed at the end).  Both trees are measured in the same
sitting by the same code (this file, ``--worker``) in fresh processes whose ``PYTHONPATH``
and working folder are that tree's (its ``src/``, ``config/``), alternating A/B/A/B over
``--rounds``; the first process of each tree compiles or loads its numba cache, which is
never timed.  Every process runs one numba thread (``NUMBA_NUM_THREADS=1``, as a multiverse
shard does), so a rate is per core.  Per process:

* **setup per new configuration**: ``Setup.build("convex", "afhsm", cfg)`` with a config
  dict (schema validation, spline fit, trajectory sampling on the control grid, a priori
  gains over the 8 corners of the uncertainty box).  Each repetition multiplies
  ``trajectory.speed`` by ``1 + 1e-9 k``: a configuration not seen before, as a multiverse
  point is, so no earlier sampling or design is reused (``prepare``; the step count does
  not change); best of ``--repeats``.  ``validate_config`` of such a config is timed alone.
* **kernel**: ``Setup.run()`` of the convex AFHSM run (110 s incl. the hold, 1 kHz,
  metrics only) on the compiled kernel, best of ``--repeats``, per control step; the same
  with ``control.substeps = 4``, per plant RK4 substep and the marginal cost of one more.
* **setup / kernel**: the two best times above.
* **design points per second per core**: ``run_points`` (as ``afhsm multiverse run``:
  configured gain rules and noise seeds) over the first ``--points`` points of the Morris
  design (``make_design``, the tree's ``config/assumptions.yaml``) and of the Sobol design
  (``multiverse.method = sobol``), after one warm-up point (the default point).

The table gives the best over rounds and, in brackets, the worst (design points: each point's
best or worst time over the rounds, summed); the JSON has every round.  ratio = this tree /
previous (< 1 is faster for times, > 1 for rates).  Timings come from a shared 2-core
machine: other jobs slow both trees alike only as far as the alternation spreads them.
"""

from __future__ import annotations

import argparse
import copy
import cProfile
import inspect
import io
import json
import os
import platform
import pstats
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_multiverse import _best, control_steps

ROOT = Path(__file__).resolve().parents[1]
SCENARIO, CONTROLLER = "convex", "afhsm"

#: (key, label, unit, format) of the table's rows, in order
METRICS = (
    ("setup_s", "setup per new configuration (validation, spline, sampling, a priori gains)", "s", "{:.4f}"),
    ("validate_s", "… of which `validate_config` alone", "s", "{:.4f}"),
    ("kernel_s", "kernel, one convex AFHSM run (110 s at 1 kHz, metrics only)", "s", "{:.4f}"),
    ("kernel_ns_per_step", "kernel per control step (substeps = 1)", "ns", "{:.0f}"),
    ("substep_ns", "kernel per plant RK4 substep (substeps = 4)", "ns", "{:.0f}"),
    ("substep_marginal_ns", "marginal cost of one more RK4 substep", "ns", "{:.0f}"),
    ("setup_over_kernel", "setup / kernel", "×", "{:.2f}"),
    ("step_afhsm_ns", "one AFHSM control step, breakdown's own timing (bench_kernel_parts.py)", "ns", "{:.0f}"),
    ("control_afhsm_ns", "… control law with the fuzzy basis", "ns", "{:.0f}"),
    ("accel4_ns", "… plant acceleration × 4 RK4 stages", "ns", "{:.0f}"),
    ("accumulate_ns", "… metric accumulator", "ns", "{:.0f}"),
    ("sum_afhsm_ns", "… the three parts' sum, each timed alone (they overlap in the kernel)", "ns", "{:.0f}"),
    ("floor_afhsm_ns", "floor: the step's sin/cos, exp, sqrt, division calls", "ns", "{:.0f}"),
    ("morris_points_per_s", "Morris design points per second per core", "1/s", "{:.2f}"),
    ("sobol_points_per_s", "Sobol design points per second per core", "1/s", "{:.2f}"),
)
HIGHER_IS_BETTER = {"morris_points_per_s", "sobol_points_per_s"}


# ---------------------------------------------------------------- measured in the worker
def _new_configs(base: dict):
    """Configurations never seen before: ``trajectory.speed`` x (1 + 1e-9 k), k = 1, 2, ..."""
    k = 0
    while True:
        k += 1
        cfg = copy.deepcopy(base)
        cfg["trajectory"]["speed"] = float(cfg["trajectory"]["speed"]) * (1.0 + 1e-9 * k)
        yield cfg


def _timed(f, *args, **kw) -> float:
    t0 = time.perf_counter()
    f(*args, **kw)
    return time.perf_counter() - t0


def setup_and_kernel(repeats: int) -> dict:
    from afhsm.config import default_config, validate_config

    Setup = _setup_class()

    if not hasattr(Setup, "run"):
        raise SystemExit("this revision has no Setup.run (19e2536 added it): choose a later --vs")
    base = default_config()
    fresh = _new_configs(base)
    s = Setup.build(SCENARIO, CONTROLLER, next(fresh))  # loads the compiled setup
    s.run()  # loads the compiled kernel
    cfg4 = copy.deepcopy(base)
    cfg4["control"]["substeps"] = 4
    s4 = Setup.build(SCENARIO, CONTROLLER, cfg4)
    setup, validate, kernel, kernel4 = [], [], [], []
    for _ in range(repeats):  # interleaved: a change of load hits all four alike
        cfg = next(fresh)
        setup.append(_timed(Setup.build, SCENARIO, CONTROLLER, cfg))
        validate.append(_timed(validate_config, next(fresh)))
        kernel.append(_best(s.run, 1))
        kernel4.append(_best(s4.run, 1))
    n = s.n_steps
    k1, k4 = min(kernel), min(kernel4)
    return {
        "steps": n,
        "setup_s": min(setup),
        "setup_median_s": statistics.median(setup),
        "validate_s": min(validate),
        "kernel_s": k1,
        "kernel_median_s": statistics.median(kernel),
        "kernel_ns_per_step": 1e9 * k1 / n,
        "kernel4_s": k4,
        "substep_ns": 1e9 * k4 / (4 * n),
        "substep_marginal_ns": 1e9 * (k4 - k1) / (3 * n),
        "setup_over_kernel": min(setup) / k1,
    }


def design_points(tree: Path, method: str, points: int) -> dict:
    """``run_points`` over the first ``points`` points of the ``method`` design, one process."""
    import numpy as np

    from afhsm.config import default_config
    from afhsm.study.multiverse import runs as M

    cfg = default_config()
    ch = M.load_choices(tree / "config" / "assumptions.yaml", cfg)
    mv = dict(cfg["multiverse"], method=method)
    design = M.make_design(ch, mv)[:points]
    seed = int(mv["seed"])
    # as `afhsm multiverse run` calls it, in a revision that has these settings
    kw = {"rules": mv.get("gain_rules"), "noise_seeds": mv.get("noise_seeds")}
    kw = {k: v for k, v in kw.items() if v is not None and k in inspect.signature(M.run_points).parameters}
    M.run_points(cfg, ch, np.array([[c.u0 for c in ch]]), [0], seed, **kw)  # warm-up: the default point
    rows, point_s = [], []
    for i in range(len(design)):  # one call per point (the caches carry over as in one call)
        t0 = time.perf_counter()
        rows += M.run_points(cfg, ch, design, [i], seed, **kw)
        point_s.append(time.perf_counter() - t0)
    el = sum(point_s)
    steps = control_steps(cfg, ch, design, rows)
    return {
        "method": method,
        "choices": len(ch),
        "points": len(design),
        "runs": len(rows),
        "not_ok": sum(r["status"] != "ok" for r in rows),
        "control_steps": steps,
        "seconds": el,
        "point_s": point_s,
        "points_per_s": len(design) / el,
        "ns_per_control_step_all_in": 1e9 * el / max(steps, 1),
    }


#: the rows of the per-step breakdown: key -> (section, entry, factor) of ``bench_kernel_parts.measure()``'s
#: result (the plant acceleration is timed per RK4 stage, four a step)
KERNEL_PARTS = {
    "step_afhsm_ns": ("parts_ns", "step_afhsm", 1),
    "control_afhsm_ns": ("parts_ns", "control_afhsm", 1),
    "accel4_ns": ("parts_ns", "accel", 4),
    "accumulate_ns": ("parts_ns", "accumulate", 1),
    "sum_afhsm_ns": ("parts_ns", "sum_afhsm", 1),
    "floor_afhsm_ns": ("floor_ns", "total_afhsm", 1),
}


def kernel_parts(repeats: int) -> dict:
    """The per-step breakdown of ``bench_kernel_parts.py`` (this file's folder), in this tree's code."""
    try:
        import bench_kernel_parts as P

        r = P.measure(repeats)
    except ModuleNotFoundError:  # a tree with the flat layout (58ac735): the breakdown names today's modules
        return {**dict.fromkeys(KERNEL_PARTS, float("nan")), "kernel_parts": None}
    return {**{key: f * r[part][name] for key, (part, name, f) in KERNEL_PARTS.items()}, "kernel_parts": r}


def worker(tree: Path, repeats: int, points: int) -> dict:
    import afhsm

    where = Path(afhsm.__file__).resolve()
    if not where.is_relative_to(tree.resolve()):
        raise SystemExit(f"afhsm imported from {where}, not from {tree}")
    t0 = time.perf_counter()
    out = {"afhsm": str(where), "numba_threads": int(__import__("numba").get_num_threads())}
    out.update(setup_and_kernel(repeats))
    out.update(kernel_parts(repeats))
    for method in ("morris", "sobol"):
        d = design_points(tree, method, points)
        out[method] = d
        out[f"{method}_points_per_s"] = d["points_per_s"]
    out["worker_s"] = time.perf_counter() - t0
    return out


def _setup_class():
    """``Setup`` of the tree measured: ``afhsm.engine.simulate`` since the package's layout by idea,
    ``afhsm.simulate`` before it (the flat layout, as at 58ac735)."""
    try:
        from afhsm.engine.simulate import Setup
    except ModuleNotFoundError:
        from afhsm.simulate import Setup
    return Setup


def prepare() -> dict:
    """Compile or load the tree's numba cache (one build and run; not timed by the table)."""
    t0 = time.perf_counter()
    import afhsm

    Setup = _setup_class()

    Setup.build(SCENARIO, CONTROLLER).run()
    return {"first_call_s": time.perf_counter() - t0, "afhsm": afhsm.__file__}


def profile_setup(n: int, top: int = 25) -> str:
    """cProfile of ``Setup.build`` over ``n`` new configurations (after warm-up)."""
    from afhsm.config import default_config

    Setup = _setup_class()

    fresh = _new_configs(default_config())
    Setup.build(SCENARIO, CONTROLLER, next(fresh)).run()
    plain = [_timed(Setup.build, SCENARIO, CONTROLLER, next(fresh)) for _ in range(n)]
    cfgs = [next(fresh) for _ in range(n)]
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    for cfg in cfgs:
        Setup.build(SCENARIO, CONTROLLER, cfg)
    prof.disable()
    wall = time.perf_counter() - t0
    buf = io.StringIO()
    st = pstats.Stats(prof, stream=buf)
    buf.write(f"Setup.build({SCENARIO!r}, {CONTROLLER!r}) x {n} new configurations: {1e3 * wall / n:.1f} ms each ")
    buf.write(f"under the profiler, {1e3 * statistics.median(plain):.1f} ms (median) without it; ")
    buf.write("the profiler inflates Python-heavy parts (jsonschema), not one compiled call (NUMBA_NUM_THREADS=1)\n\n")
    buf.write(_callee_tree(st, n))
    st.strip_dirs()
    for key, k in (("cumulative", top), ("tottime", top // 2 + 3)):
        buf.write(f"\n---- sorted by {key} (totals over the {n} builds) ----\n")
        st.sort_stats(key).print_stats(k)
    return buf.getvalue()


def _callee_tree(st: pstats.Stats, n: int, depth: int = 5, floor: float = 0.01) -> str:
    """Where ``Setup.build``'s time goes: its callees (and theirs) above ``floor`` of it, ms per build."""
    st.calc_callees()
    root = next(f for f in st.stats if f[2] == "build" and f[0].endswith("simulate.py"))
    total = st.stats[root][3]
    lines = [f"ms per new configuration (cumulative; callees under {100 * floor:.0f} % of setup left out)\n"]

    def name(f):
        return f"{Path(f[0]).parent.name}/{Path(f[0]).name}:{f[1]}({f[2]})" if f[0] != "~" else f[2]

    def walk(f, ct, level):
        lines.append(f"{'  ' * level}{1e3 * ct / n:8.2f} ms  {100 * ct / total:5.1f} %  {name(f)}\n")
        if level + 1 >= depth:
            return
        kids = sorted(st.all_callees.get(f, {}).items(), key=lambda kv: -kv[1][3])
        for g, (_cc, _nc, _tt, gct) in kids:
            if gct >= floor * total:
                walk(g, gct, level + 1)

    walk(root, total, 0)
    return "".join(lines)


# ---------------------------------------------------------------- driver
def _git(*args, cwd=ROOT) -> str:
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()


def _env(tree: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("AFHSM_CONFIG", "PYTHONPATH")}
    env.update(PYTHONPATH=f"{tree / 'src'}{os.pathsep}{tree}", NUMBA_NUM_THREADS="1")
    return env


def _call(tree: Path, *args: str) -> str:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--tree", str(tree), *args]
    res = subprocess.run(cmd, cwd=tree, env=_env(tree), capture_output=True, text=True)
    if res.returncode:
        sys.stderr.write(res.stderr[-4000:])
        raise SystemExit(f"worker in {tree} failed (exit {res.returncode})")
    return res.stdout


def _json_call(tree: Path, *args: str) -> dict:
    return json.loads(_call(tree, *args).strip().splitlines()[-1])


def _points_rate(rounds: list[dict], key: str, pick) -> float:
    """Points per second from each point's ``pick`` (min, max) time over the rounds."""
    per_round = [r[key.split("_")[0]]["point_s"] for r in rounds]
    return len(per_round[0]) / sum(pick(ts) for ts in zip(*per_round, strict=True))


def summarise(a: list[dict], b: list[dict]) -> dict:
    """Best and worst over rounds per metric (times: min, max), the ratio of the bests this / previous.

    setup / kernel is the ratio of the tree's best setup to its best kernel; a design's points per
    second count each point at its best (worst) time over the rounds."""
    out = {}
    for key, *_ in METRICS:
        best, worst = (max, min) if key in HIGHER_IS_BETTER else (min, max)
        if key in HIGHER_IS_BETTER:  # design points: each point's best (worst) time over rounds, summed
            x, y = (_points_rate(rr, key, min) for rr in (a, b))
            wx, wy = (_points_rate(rr, key, max) for rr in (a, b))
        elif key == "setup_over_kernel":
            x, y = (out["setup_s"][s] / out["kernel_s"][s] for s in ("this", "previous"))
            wx, wy = (max(r["setup_over_kernel"] for r in rr) for rr in (a, b))
        else:
            x, y = best(r[key] for r in a), best(r[key] for r in b)
            wx, wy = worst(r[key] for r in a), worst(r[key] for r in b)
        out[key] = {"this": x, "previous": y, "ratio": x / y if y else float("nan"), "worst": [wx, wy]}
    return out


def table(summary: dict, this_label: str, prev_label: str) -> str:
    rows = [
        f"| metric | this tree ({this_label}) | previous ({prev_label}) | ratio |",
        "|---|---|---|---|",
    ]
    for key, label, unit, fmt in METRICS:
        s = summary[key]
        a, b = (
            f"{fmt.format(v)} ({fmt.format(w)})" for v, w in zip((s["this"], s["previous"]), s["worst"], strict=True)
        )
        rows.append(f"| {label} ({unit}) | {a} | {b} | {s['ratio']:.2f} |")
    return "\n".join(rows)


def compare(vs: str, rounds: int, repeats: int, points: int) -> dict:
    sha = _git("rev-parse", "--verify", f"{vs}^{{commit}}")
    head = _git("rev-parse", "--short", "HEAD")
    dirty = bool(_git("status", "--porcelain", "--untracked-files=no"))
    this_label = f"{head}{' + edits' if dirty else ''}"
    prev_label = f"{vs} = {sha[:7]}"
    tmp = Path(tempfile.mkdtemp(prefix="afhsm-bench-"))
    other = tmp / "tree"
    res = {
        "note": "timings taken on a shared 2-core machine (other engineers' jobs running); best over rounds",
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": {
            "python": platform.python_version(),
            "cpu_count": os.cpu_count(),
            "processor": platform.processor() or platform.machine(),
        },
        "load_before": os.getloadavg(),
        "settings": {"rounds": rounds, "repeats": repeats, "points": points, "scenario": SCENARIO},
        "this": {"tree": str(ROOT), "rev": this_label, "rounds": []},
        "previous": {"tree": "git worktree of " + sha, "rev": sha, "vs": vs, "rounds": []},
    }
    try:
        _git("worktree", "add", "--detach", "--quiet", str(other), sha)
        for side, tree in (("this", ROOT), ("previous", other)):
            res[side]["prepare"] = _json_call(tree, "prepare")
            print(f"{side}: numba cache ready in {res[side]['prepare']['first_call_s']:.1f} s", flush=True)
        for r in range(rounds):
            for side, tree in (("this", ROOT), ("previous", other)):
                out = _json_call(tree, "measure", "--repeats", str(repeats), "--points", str(points))
                res[side]["rounds"].append(out)
                print(
                    f"round {r + 1} {side}: setup {out['setup_s']:.4f} s, kernel {out['kernel_ns_per_step']:.0f} ns/step,"
                    f" Morris {out['morris_points_per_s']:.2f}/s, Sobol {out['sobol_points_per_s']:.2f}/s"
                    f" ({out['worker_s']:.0f} s)",
                    flush=True,
                )
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(other)], cwd=ROOT, capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    res["load_after"] = os.getloadavg()
    res["summary"] = summarise(res["this"]["rounds"], res["previous"]["rounds"])
    res["table"] = table(res["summary"], this_label, prev_label)
    return res


def _footer(res: dict) -> str:
    a = res["this"]["rounds"][0]
    m, s = a["morris"], a["sobol"]
    return (
        f"\nMeasured {res['date']} on a shared {res['machine']['cpu_count']}-core machine (other jobs running;"
        f" load {res['load_before'][0]:.2f} before, {res['load_after'][0]:.2f} after), one numba thread per"
        f" process, best (worst) of {res['settings']['rounds']} alternating rounds x {res['settings']['repeats']} repeats."
        f" ratio = this / previous. Design points: the first {m['points']} of each design"
        f" ({m['choices']} choices; Morris {m['runs']} runs, {m['control_steps']} control steps;"
        f" Sobol {s['runs']} runs, {s['control_steps']} steps), every setup step included."
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vs", default="HEAD~1", help="the previous revision (default HEAD~1)")
    ap.add_argument("--rounds", type=int, default=3, help="alternating A/B rounds (default 3)")
    ap.add_argument("--repeats", type=int, default=5, help="setup and kernel repetitions per process (default 5)")
    ap.add_argument("--points", type=int, default=8, help="design points of each design per process (default 8)")
    ap.add_argument("--json", default=None, help="write the results here")
    ap.add_argument("--profile", type=int, default=0, metavar="N", help="only profile N new-config setups (this tree)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--tree", default=str(ROOT), help=argparse.SUPPRESS)
    ap.add_argument("task", nargs="?", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.worker:
        tree = Path(a.tree)
        if a.task == "prepare":
            print(json.dumps(prepare()))
        elif a.task == "measure":
            print(json.dumps(worker(tree, a.repeats, a.points)))
        else:
            print(profile_setup(int(a.task.split("=")[1])))
        return 0
    if a.profile:
        _call(ROOT, "prepare")
        text = _call(ROOT, f"profile={a.profile}")
        print("(timings on a shared 2-core machine)\n" + text)
        if a.json:
            Path(a.json).parent.mkdir(parents=True, exist_ok=True)
            Path(a.json).write_text(json.dumps({"profile": text}, indent=2) + "\n")
        return 0
    res = compare(a.vs, a.rounds, a.repeats, a.points)
    print()
    print(res["table"])
    print(_footer(res))
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
