"""The package's source evaluated again by the Python interpreter (:func:`pure_python`)."""

from __future__ import annotations

import ast
import os
import types

#: the package's modules in the order they build on each other (each imports only earlier ones)
PARTS = ("_core", "_explog", "_trig", "_atan2_hypot", "_arrays")


def pure_python():
    """This package's same source evaluated by the Python interpreter (nothing compiled).

    ``sin.py_func`` is Python only at the top: the helpers it calls stay compiled.  This executes the
    source again with every function left undecorated, helpers included, as a separate module
    object; the array forms become :class:`numpy.vectorize` loops.  For tests of bit identity.

    The modules of :data:`PARTS` run in that order in the one namespace of the returned module, their
    imports of one another left out (each name is already there), so that every function's globals are
    that module's: rebinding a helper in it (``engine._design`` and ``engine._lanes`` compile the copy
    ``inline="always"``) changes what every function calls, as in the single module this was.

    Returns
    -------
    module

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> py = detmath.pure_python()
    >>> py.exp(1.0) == detmath.exp(1.0), type(py.exp).__name__
    (True, 'function')
    """
    package = __name__.rpartition(".")[0]
    mod = types.ModuleType(package + "_python")
    mod.__dict__["_PURE_PYTHON"] = True
    mod.__package__ = package  # ``from .._numba_cache import CACHE`` as in the package
    here = os.path.dirname(os.path.abspath(__file__))
    for part in PARTS:
        path = os.path.join(here, part + ".py")
        with open(path, encoding="utf-8") as fh:
            tree = ast.parse(fh.read(), filename=path)
        tree.body = [n for n in tree.body if not (isinstance(n, ast.ImportFrom) and n.level == 1)]
        exec(compile(tree, path, "exec"), mod.__dict__)
    mod.__file__ = os.path.join(here, "__init__.py")
    mod.__doc__ = pure_python.__doc__.split("\n")[0]
    return mod


#: the module :func:`interpreted` returns, made at its first call
_SHARED: list = []


def interpreted():
    """One shared :func:`pure_python` module, for the few values computed before any kernel runs.

    Validating a configuration (each pipeline job's, each Snakemake start's) needs a sine (the
    heading's singularity check, :class:`afhsm.physics.model.RobotParams`) and the chords of each
    scenario (:func:`afhsm.physics.trajectory.run_seconds`).  The first call of a compiled function
    starts numba's CPU target in the process (its registries, and SciPy's BLAS that it looks for),
    more than a second for a job that may compute nothing else; the interpreted source gives the
    same bits (tests/test_detmath.py) and starts nothing.  Shared, so never rebind its helpers: a
    test that does takes its own :func:`pure_python`.

    Examples
    --------
    >>> from afhsm.numerics import detmath
    >>> detmath.interpreted().hypot(3.0, 4.0) == detmath.hypot(3.0, 4.0) == 5.0
    True
    """
    if not _SHARED:
        _SHARED.append(pure_python())
    return _SHARED[0]
