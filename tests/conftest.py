"""Shared fixtures: small configurations derived from config/config.yaml; the order and
grouping of the tests on several processes (README's ``python -m pytest -q -n 2 --dist loadgroup
--no-loadscope-reorder``)."""

import copy
import os
import shutil
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

import afhsm

#: fixture scopes that hold their value across tests: the tests using one must share a process
_SHARED_SCOPES = ("module", "class", "package")
#: the session fixture every process shares (built once, by the first to need it: tests/test_pipeline.py)
_SHARED_RUN = "full_run"


def pytest_configure(config):
    """Shadow SLURM's ``scontrol`` for the tests' processes (a command that fails at once).

    Snakemake's SLURM executor plugin runs ``scontrol show config`` when it is imported, at every
    Snakemake start, to word a help text; with SLURM's client installed and no controller up (this
    machine between CI's SLURM stages) it waits 9 s for the timeout, every time: 9 of a dry run's 20 s
    of wall.  A failing ``scontrol`` is what the plugin takes for "no SLURM" when none is installed.
    No test runs SLURM: ``.ci/slurm.sh`` runs the pipeline on a real one, outside pytest.  Done in the
    controlling process and in each xdist worker (every process's children inherit ``PATH``).
    """
    if shutil.which("scontrol") is None:
        return
    shim = Path(tempfile.mkdtemp(prefix="afhsm-no-scontrol-"))
    (shim / "scontrol").write_text("#!/bin/sh\nexit 1\n")
    (shim / "scontrol").chmod(0o755)
    os.environ["PATH"] = f"{shim}{os.pathsep}{os.environ.get('PATH', '')}"
    config.add_cleanup(lambda: shutil.rmtree(shim, ignore_errors=True))


def pytest_sessionstart(session):
    """On ``-n N``, compile every kernel once, before the workers start.

    numba's on-disk cache is empty on a fresh clone; every process that starts before it
    is filled (each worker, each job of a pipeline test) compiles the same kernels itself:
    the first slow tests start together, and two Snakemake runs' warm-up jobs compiled the
    kernel on lanes at the same time.  The pipeline's own warm-up here, in the controlling
    process (xdist starts its workers after this hook; :func:`afhsm.engine.warmup.warm`
    with two processes, the kernel on lanes beside the single-run kernel), fills it, and
    every later process loads them (a copied checkout too: ``PackageLocator``).  A warm-up
    that fails is left to the tests to report (they simulate too), not raised from this hook.
    """
    config = session.config
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return  # a worker, or a run on one process: the first test to simulate compiles
    from afhsm.engine.warmup import warm

    try:
        warm(afhsm.default_config(), jobs=2, beside=_reference_kernels)
    except Exception:  # noqa: BLE001 - reported by the tests that simulate
        return


def _reference_kernels(cfg) -> None:
    """The tests' reference kernels (``tests/_reference_kernels.py``) compiled once, in the warm-up's
    window while its second process compiles the kernel on lanes: otherwise each worker compiles them
    itself at its first lane test, the two at the same time.  Called as the tests call them
    (``tests/test_design_lanes.py``: the arguments Setup.build hands to ``corner_bounds`` on a paper
    path; ``tests/test_lanes.py``: ``run`` of a ``batch``), so that the signatures are theirs."""
    from tests._reference_kernels import corner_bounds_scalar, run_batch_scalar
    from tests.test_design_lanes import built_with_pass_inputs
    from tests.test_lanes import batch, run

    convex, args, kw = built_with_pass_inputs(cfg, "convex")
    corner_bounds_scalar(*args, **kw)
    run(run_batch_scalar, batch(convex, 2))


def pytest_collection_modifyitems(config, items):
    """The longest work first, and on several processes the tests of a module-scoped fixture together.

    * The order (``--no-loadscope-reorder`` keeps it; ``--dist loadgroup`` hands each worker the
      next test, or group, as it frees up): the first test of the pipeline's finished run (its
      process builds the run, :data:`_SHARED_RUN`, for minutes), then every other ``slow`` test
      (minutes of fresh processes: recompiles, the resume, the refused configs), the files with
      the most first, so the other process works through them while the run is built; then the
      finished run's other tests, which both processes share; then the rest.  Within each part a
      file's tests stay together (a stable sort), so its fixtures are built once.
    * A test that uses a module-, class- or package-scoped fixture (a report of the finished run,
      a multiverse, a fresh-interpreter probe) is put in the ``xdist_group`` of its file, so that
      fixture is built once, by one worker.  Every other test is scheduled alone and goes to
      whichever worker is free.  ``--dist load``, xdist's default for ``-n``, ignores the groups.
    * The finished run itself is shared, not grouped: the first process to need it builds it,
      the other waits for it and reads it (``tests.test_pipeline.finished_test_run``).
    """

    def names(item):
        info = getattr(item, "_fixtureinfo", None)
        return info.names_closure if info is not None else ()

    def grouped(item):  # uses a fixture that holds its value across tests (grouped below)
        info = getattr(item, "_fixtureinfo", None)
        return info is not None and any(
            d.scope in _SHARED_SCOPES for defs in info.name2fixturedefs.values() for d in defs
        )

    slow = Counter(item.path for item in items if item.get_closest_marker("slow"))
    # the builder: a test of the run alone, not a group, so its process is free again once it is built
    of_run = [item for item in items if _SHARED_RUN in names(item)]
    first_of_run = next((item for item in of_run if not grouped(item)), of_run[0] if of_run else None)

    def part(item):
        if item is first_of_run:
            return 0
        if _SHARED_RUN in names(item):
            return 2
        return 1 if item.get_closest_marker("slow") else 3

    items.sort(key=lambda item: (part(item), -slow[item.path]))
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None or item.get_closest_marker("xdist_group"):
            continue
        if grouped(item):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::", 1)[0]))


@pytest.fixture(scope="session")
def full_run(tmp_path_factory):
    """The ``.test`` pipeline's finished run (tests/test_pipeline.py, tests/test_made_by.py): built
    once per session, on ``-n 2`` by the first process to need it and read by the other."""
    from tests.test_pipeline import finished_test_run

    return finished_test_run(tmp_path_factory)


@pytest.fixture(scope="session")
def base_config():
    """The default (paper) configuration, validated."""
    return afhsm.default_config()


def copy_session_cache(base: Path) -> Path:
    """``<base>/numba-<digest>``, filled from this session's keyed folder when it has one (the kernels
    the controlling process or an earlier test compiled), so that a test's fresh processes load them
    instead of compiling.  The same digest is the same source, and the subfolders are named by place
    in the package (``PackageLocator``), so the copy is the same cache.  Without a session cache the
    folder is left to be filled by compiling, as on a fresh clone."""
    import numba

    from afhsm.numerics import _numba_cache

    keyed = base / f"numba-{_numba_cache.source_digest()}"
    mine = Path(numba.config.CACHE_DIR) if _numba_cache.CACHE and numba.config.CACHE_DIR else None
    if mine is not None and mine.name == keyed.name and mine.is_dir():
        shutil.copytree(mine, keyed, ignore=shutil.ignore_patterns("*.tmp*", ".probe-*"))
    return keyed


def make_config(base, **changes):
    """Deep copy of ``base`` with dotted-key changes, e.g. ``{"control.sigma": 0}``."""
    cfg = copy.deepcopy(base)
    for key, val in changes.items():
        node = cfg
        *parents, last = key.split(".")
        for p in parents:
            node = node[p]
        node[last] = val
    return cfg


@pytest.fixture(scope="session")
def short_config(base_config):
    """A 12 s L-shaped scenario 'short' with the paper's uncertainty and disturbance."""
    return make_config(
        base_config,
        **{
            "scenarios.short": {
                "waypoints": [[0, 0], [4, 0], [4, 4]],
                "initial_pose": [0.3, -0.2, 10.0],
                "duration": 12.0,
            },
        },
    )


@pytest.fixture(scope="session")
def nominal_config(short_config):
    """Nominal plant, no disturbance, sigma = 0: the total disturbance lambda_o is zero."""
    return make_config(
        short_config,
        **{
            "uncertainty": 0.0,
            "disturbance.bias": [0.0, 0.0, 0.0],
            "disturbance.amplitude": [0.0, 0.0, 0.0],
            "control.sigma": 0.0,
        },
    )


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
