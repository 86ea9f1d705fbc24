"""The pipeline's warm-up: fill numba's on-disk cache with every compiled kernel, once, before the fan-out.

    afhsm kernels compile --config results/config.yaml --out results/kernels.json

numba compiles a kernel the first time a process calls it and keeps it in the keyed cache folder
(:mod:`afhsm.numerics._numba_cache`); on a fresh checkout (or after an edit to a kernel's module) the
folder is empty, and every job that starts before it is filled compiles the same kernels itself, two at
a time on two cores (the closed-loop kernel alone is about a minute of one core).  The pipeline's
``compile_kernels`` rule runs this module first and every job that runs project code waits for it: the
kernels are compiled once, and every later job loads them.

What it calls is what the studies call, through the same doors, so the compiled signatures are theirs:
each controller of :data:`afhsm.physics.controllers.CONTROLLERS` once through :func:`afhsm.simulate`
(the a priori design on lanes and on cuts, the spline, the single-run kernel with a record) and once
through :func:`afhsm.simulate_batch` (the kernel on lanes), on a short scenario of the run's own
configuration (its plant, realism, metrics), the model's functions as the studies and notebooks call
them from Python (:mod:`afhsm.physics.model`, :func:`afhsm.physics.controllers.input_gain`), and every
elementary function of :mod:`afhsm.numerics.detmath` on a float and each of its array forms on an array
(each makes its ufunc at its first call, not when the package is imported).  A run
of the pipeline checks that it was enough: no job after this one writes a file into the cache
folder (docs/performance.md).

Without a writable cache folder (numba's cache off, :mod:`afhsm.numerics._numba_cache`) nothing compiled
here would reach a job: the command then compiles nothing, writes its record (``cached`` false, no
kernels) and says so, and every job compiles the kernels it calls.

The output records what was compiled for, not when: the cache folder's key, numba's target and
version, and the signatures of every cached function it calls from Python (:data:`ENTRY_POINTS`; no
timings, no paths: an unchanged tree gives a byte-identical file, cold cache or warm).  Which were compiled here and which were loaded, with the time it
took, goes to stdout (the job's log).
"""

from __future__ import annotations

import argparse
import copy
import sys
import time

import numpy as np

from ..config import resolve_config, validate_config
from ..numerics import _numba_cache, detmath
from ..physics import model
from ..physics.controllers import CONTROLLERS, input_gain
from ..physics.model import RobotParams
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_json, check_output
from .design import box_corners, switching_gains
from .simulate import Setup, simulate, simulate_batch

__all__ = ["ENTRY_POINTS", "WARMUP_SCENARIO", "cached_dispatchers", "warm", "main"]

#: the scenario the warm-up adds to the run's configuration: a 1 s straight line (the kernels' types
#: do not depend on the path, only their run time does)
WARMUP_SCENARIO = {"waypoints": [[0.0, 0.0], [1.0, 0.0]], "initial_pose": [0.0, 0.0, 0.0], "duration": 1.0}
_NAME = "warmup"
#: the scalar elementary functions called from Python (each on float64 arguments)
_SCALAR = {"sin": 1, "cos": 1, "sincos": 1, "exp": 1, "exp10": 1, "log": 1, "log10": 1, "tanh": 1}
_BINARY = {"pow": 2, "atan2": 2, "hypot": 2}
#: detmath's array forms (afhsm.numerics.detmath._arrays), by their arity
_ARRAY_FORMS = {f"v{name}": arity for name, arity in {**_SCALAR, **_BINARY}.items() if name != "sincos"} | {
    "vsincos": 1
}


#: the cached functions the warm-up calls from Python, whose signatures the record lists: each holds
#: its signatures whether it was compiled or loaded (a function called only from compiled code, such
#: as the lane loop inside ``run_batch``, holds them only when its caller was compiled, so listing it
#: would make the record depend on the cache's state)
ENTRY_POINTS = (
    "engine._design.bounds_along_cut",
    "engine._kernel.run_one",
    "engine._lanes._run_chunks",
    "engine._spline._spline_sample_clipped",
    "numerics.detmath._arrays._sincos_flat",
    "numerics.detmath._atan2_hypot.atan2",
    "numerics.detmath._atan2_hypot.hypot",
    "numerics.detmath._explog.exp",
    "numerics.detmath._explog.exp10",
    "numerics.detmath._explog.log",
    "numerics.detmath._explog.log10",
    "numerics.detmath._explog.logspace",
    "numerics.detmath._explog.pow",
    "numerics.detmath._explog.tanh",
    "numerics.detmath._trig.cos",
    "numerics.detmath._trig.sin",
    "numerics.detmath._trig.sincos",
    "physics.fuzzy.basis_values",
    "physics.model.derived_constants",
    "physics.model.inertia_offdiag",
    "physics.model.input_rows",
    "physics.model.plant_accel",
    "physics.model.solve_inertia",
)


def cached_dispatchers() -> dict:
    """Every numba function of the package that numba caches on disk, by ``module.qualname``: the
    cached dispatchers (and the dispatchers of the cached ufuncs) of every imported module of afhsm."""
    from numba.core.caching import NullCache
    from numba.core.dispatcher import Dispatcher
    from numba.np.ufunc.dufunc import DUFunc

    out = {}
    for name, mod in sorted(sys.modules.items()):
        if not (name == "afhsm" or name.startswith("afhsm.")) or mod is None:
            continue
        for attr, value in vars(mod).items():
            disp = getattr(value, "_dispatcher", value) if isinstance(value, DUFunc) else value
            cached = isinstance(disp, Dispatcher) and not isinstance(
                getattr(disp, "_cache", None), (NullCache, type(None))
            )
            if cached and disp.__module__ == name:
                out[f"{name.removeprefix('afhsm.')}.{attr}"] = disp
    return dict(sorted(out.items()))


def _config(config) -> dict:
    """The run's configuration with the warm-up scenario added, validated."""
    cfg = copy.deepcopy(dict(resolve_config(config)))
    cfg["scenarios"] = {**cfg["scenarios"], _NAME: dict(WARMUP_SCENARIO)}
    return validate_config(cfg)


def _single(cfg) -> None:
    """The single-run kernel with a record, each controller."""
    for controller in CONTROLLERS:
        simulate(_NAME, controller, cfg, record="all", on_divergence="return")


def _batch(cfg, design=None) -> None:
    """The kernel on lanes, each controller (two plants); on ``design`` if given (:func:`_stand_in_design`)."""
    for controller in CONTROLLERS:
        simulate_batch(_NAME, controller, [[1.0, 1.0, 1.0], [1.1, 0.9, 1.2]], cfg, design=design)


def _stand_in_design(cfg) -> dict:
    """A design of the a priori pass's types, not of its values, for the second process.

    What the compiled kernels take from the design are the gains, as numbers of the controller's
    spec (:class:`afhsm.physics.controllers.ControllerSpec`): its values do not reach a kernel's
    types.  So the kernel on lanes compiles the signature the studies call from this one, in the
    second process, while this process computes the a priori pass (the run's own design, which the
    stand-in never replaces: the second process's runs are thrown away).  Every bound is 1 on each
    corner of the box, lambda_o0 in [-1, 1], B the identity: finite, positive gains.
    """
    n = len(box_corners(RobotParams.from_config(cfg["robot"]), float(cfg["uncertainty"])))
    ones = np.ones((n, 3))
    bounds = {
        "lam_max": ones,
        "lam_min": -ones,
        "rate": ones,
        "rate_smooth": ones,
        "jump": np.zeros((n, 3)),
        "b_diag_min": ones,
        "b_diag_max": ones,
        "b_abs_max": np.broadcast_to(np.eye(3), (n, 3, 3)).copy(),
    }
    return switching_gains(
        bounds, float(cfg["control"]["gain_margin"]), str(cfg["robustness"]["baseline_settings"]["sta_rate_bound"])
    )


def _check_loaded(lanes) -> None:
    """Raise RuntimeError if this process compiled the kernel on lanes (dispatcher ``lanes``, None when
    nothing is cached) that the second process compiled on the stand-in design: the stand-in's types
    were not the design's, and the longest compile was done twice."""
    again = 0 if lanes is None else sum(lanes._cache_misses.values())
    if again:
        raise RuntimeError(
            f"the kernel on lanes compiled {again} signature(s) again on the run's design: "
            "the second process's stand-in design (warmup._stand_in_design) gave it other types"
        )


def _python_api(cfg) -> None:
    """The model's functions as the studies, notebooks and diagrams call them from Python, and
    detmath's scalar functions."""
    setup = Setup.build(_NAME, "afhsm", cfg)
    nominal, plant = setup.nominal, setup.plant
    w, w_dot = [0.1, 0.2, 0.3], [0.0, 0.1, 0.0]
    model.inertia_matrix(plant, 0.1)
    model.coriolis_matrix(plant, 0.1, 0.2)
    model.input_matrix(plant, 0.1)
    for mode in model.WHEEL_SPEED_MODES:
        model.wheel_speeds(plant, w, w_dot, mode)
        model.forward_dynamics(plant, w, w_dot, [0.1, 0.2, 0.3, 0.4], wheel_speed=mode)
    input_gain(nominal, plant, [0.0, 0.1], 0.1)
    input_gain(nominal, plant, 0.0, 0.0)
    # the errata's I^-1 delta: columns of a (n, 3) array (strided, numba's layout 'A')
    q = model.derived_constants(plant.as_array())
    # and on a read-only array, as the compiled kernels pass theirs (KernelInputs): a cold cache compiles
    # that signature with the kernel that calls it, a warm one loads the kernel whole, so without this
    # call the record would list it only when the cache was cold
    model.derived_constants(setup.inputs().p_true)
    th = np.array([0.0, 0.1])
    a, b = model.inertia_offdiag(q, detmath.vsin(th), detmath.vcos(th))
    delta = np.ones((2, 3))
    model.solve_inertia(q, a, b, delta[:, 0], delta[:, 1], delta[:, 2])
    detmath.logspace(0.0, 1.0, 3)  # the fronts' gain grids
    for name, arity in {**_SCALAR, **_BINARY}.items():
        getattr(detmath, name)(*([0.5] * arity))
    # the array forms: each makes its ufunc (loads or compiles it) at its first call, not at import
    for name, arity in _ARRAY_FORMS.items():
        getattr(detmath, name)(*([np.array([0.5])] * arity))


def warm(config=None, jobs: int = 1, beside=None) -> dict:
    """Call every compiled kernel once (see the module docstring); what was cached, per function.

    The a priori design (and the spline) for every controller, then the single-run kernel; with
    ``jobs`` > 1, beside them in a second process the kernel on lanes (the longest compile), started
    once the spline is compiled and run on a stand-in design (:func:`_stand_in_design`: the same
    types, so the same signature), which this process then loads, on its own design, to record
    its signatures.  ``beside``, a callable of
    the warm-up's validated configuration, runs in this process after the single-run kernel and
    before the kernel on lanes is waited for (the test session compiles its reference kernels
    there, ``tests/conftest.py``); it must not call the kernel on lanes, which the second process
    may still be compiling.  Without numba's on-disk cache there is no second process (what it
    compiled would not reach this one).

    Returns
    -------
    dict
        ``module.qualname`` -> ``{"signatures": [...], "compiled": n, "loaded": n}``: the signatures
        this process holds, how many of them it compiled (cache misses) and how many it loaded.

    Raises
    ------
    RuntimeError
        The second process failed, or this process compiled the kernel on lanes again after it
        (:func:`_check_loaded`: the stand-in design gave it other argument types).
    """
    cfg = _config(config)
    child = None
    if jobs > 1 and _numba_cache.CACHE:
        import multiprocessing

        stand_in = _stand_in_design(cfg)
        # the samples (the spline) first, which the second process then loads rather than compiles too
        Setup.build(_NAME, "sm", cfg, design=stand_in)
        child = multiprocessing.get_context("spawn").Process(target=_batch, args=(cfg, stand_in), name="warmup-batch")
        child.start()
    try:
        for controller in CONTROLLERS:
            Setup.build(_NAME, controller, cfg)
        _single(cfg)
        _python_api(cfg)
        if beside is not None:
            beside(cfg)
    except BaseException:
        if child is not None:  # not left compiling behind a failed warm-up
            child.terminate()
            child.join()
        raise
    if child is not None:
        child.join()
        if child.exitcode != 0:
            raise RuntimeError(
                f"the warm-up's second process (the kernel on lanes) failed: exit status {child.exitcode}"
            )
    _batch(cfg)  # compiled by the second process: loaded here
    if child is not None:
        _check_loaded(cached_dispatchers().get("engine._lanes._run_chunks"))
    out = {}
    for name, disp in cached_dispatchers().items():
        sigs = [str(tuple(sig)) for sig in disp.signatures]
        if sigs:
            out[name] = {
                "signatures": sigs,
                "compiled": int(sum(disp._cache_misses.values())),
                "loaded": int(sum(disp._cache_hits.values())),
            }
    return out


def _record(kernels: dict) -> dict:
    """The warm-up's output: the cache folder's key, whether numba caches, its target and version, and
    the signatures of :data:`ENTRY_POINTS` (empty when nothing is cached)."""
    return {
        "cache_key": _numba_cache.source_digest(),
        "cached": _numba_cache.CACHE,
        "numba_target": _numba_cache.target(),
        "numba": __import__("numba").__version__,
        "kernels": kernels,
    }


def cli_parser() -> argparse.ArgumentParser:
    """The parser of the warm-up (``afhsm kernels compile``)."""
    ap = argparse.ArgumentParser(
        prog="afhsm kernels compile",
        description=(
            "Reads the config; compiles (or loads) every numba kernel the pipeline's jobs call into the "
            "on-disk cache; writes what was cached (the cache key, numba's target, each function's "
            "signatures) as JSON."
        ),
    )
    ap.add_argument(
        "--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else the repository's config/config.yaml)"
    )
    ap.add_argument(
        "--jobs", type=int, default=1, help="processes (2: the kernel on lanes compiles beside the single-run kernel)"
    )
    output(ap, "--out", required=True, help="output JSON (results/kernels.json)")
    return ap


@command("afhsm kernels compile")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)
    if not _numba_cache.CACHE:  # no writable cache folder: nothing compiled here would reach another process
        atomic_write_json(args.out, _record({}))
        print(f"wrote {args.out}: numba's on-disk cache is off (no writable cache folder): nothing compiled "
              "ahead; every job compiles the kernels it calls")  # fmt: skip
        return 0
    t0, c0 = time.perf_counter(), time.process_time()
    kernels = warm(args.config, jobs=args.jobs)
    missing = [name for name in ENTRY_POINTS if name not in kernels]
    if missing:
        raise RuntimeError(f"the warm-up did not reach {', '.join(missing)} (renamed? update ENTRY_POINTS)")
    import resource

    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0 + children.ru_utime + children.ru_stime
    compiled = {k: v["compiled"] for k, v in kernels.items() if v["compiled"]}
    atomic_write_json(args.out, _record({name: kernels[name]["signatures"] for name in ENTRY_POINTS}))
    print(
        f"wrote {args.out}: {len(kernels)} cached functions, {sum(compiled.values())} signatures compiled here "
        f"in {wall:.1f} s ({cpu:.1f} CPU-s, both processes), the rest loaded; cache folder {_numba_cache.CACHE_DIR}"
    )
    for k, v in compiled.items():
        print(f"  compiled {k}: {v}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
