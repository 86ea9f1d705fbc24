"""Provenance of a run: ``results/provenance.json``.

    python -m afhsm.engine.provenance --out results/provenance.json

Records what a rerun in five years needs to tell whether it ran the same thing: the
full list of installed distributions with versions, the Python implementation and
version, the platform, the CPU model and core count, numba's compilation target
(``compiled_for``: the host CPU's LLVM name the project compiles for, or the one
``AFHSM_NUMBA_CPU_NAME`` selects; and the NUMBA_CPU_NAME the project set), and the
BLAS-related environment variables.  No timestamp, so an unchanged environment
gives a byte-identical file.

The environment is an input where it computes.  :data:`COMPUTING` names the packages
whose versions can change a result; every pipeline job carries, as a Snakemake param,
:func:`computing_environment` of those its code imports (``CodeTree.third_party`` of
its import closure), so a new numpy reruns every simulation and a new matplotlib only
what draws, while an unrelated package reruns nothing.  ``computed_by`` in the JSON is
the union of those versions; ``packages`` lists everything installed when the file was
written, for the record.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
from importlib import metadata
from pathlib import Path

from ..plumbing._cli import command, output
from ..plumbing._io import atomic_write_json, check_output

__all__ = ["COMPUTING", "collect", "computing_environment", "computing_versions", "installed_packages", "main"]

#: the packages (top-level import names) whose versions can change a result: the
#: simulations and studies compute with numpy, scipy, numba (compiling through llvmlite)
#: and SALib, the figures draw with matplotlib.  A job's params hold the versions of
#: those its code imports; YAML and JSON-Schema parsers, Jinja2 and the like do not
#: change a number and are left out, so their updates rerun nothing.
COMPUTING = ("numpy", "scipy", "numba", "SALib", "matplotlib")
#: what a computing package computes through (numba compiles with llvmlite's LLVM)
_THROUGH = {"numba": ("llvmlite",)}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _numba_target() -> dict:
    try:
        import llvmlite.binding as ll
        import numba
    except ImportError as exc:  # pragma: no cover - numba is a dependency
        return {"error": str(exc)}
    from ..numerics import _numba_cache

    return {
        "numba": numba.__version__,
        "llvm_host_cpu": ll.get_host_cpu_name(),
        "compiled_for": _numba_cache.target(),  # the host's name or AFHSM_NUMBA_CPU_NAME (afhsm.numerics._numba_cache)
        "NUMBA_CPU_NAME": os.environ.get("NUMBA_CPU_NAME"),
        "NUMBA_NUM_THREADS": os.environ.get("NUMBA_NUM_THREADS"),
    }


def installed_packages() -> dict[str, str]:
    """Every installed distribution, ``{lower-case name: version}``, sorted by name."""
    packages = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            packages[name.lower()] = dist.version
    return dict(sorted(packages.items()))


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "absent"


def computing_versions(imports=COMPUTING) -> dict[str, str]:
    """``{distribution: version}`` of the :data:`COMPUTING` packages among ``imports``
    (top-level import names), with what they compute through, plus numba's target policy.

    ``numba_target`` is ``"host"`` when the project compiles for the host CPU (its name is in
    :func:`collect`'s ``numba_target.compiled_for``): the target changes no bit
    (``tests/test_cpu_invariance.py``), so two machines give the same params and rerun nothing.
    A target selected by ``AFHSM_NUMBA_CPU_NAME`` is named.
    """
    from ..numerics import _numba_cache

    names = [n for n in COMPUTING if n in set(imports)]
    out = {}
    for n in names:
        for dist in (n, *_THROUGH.get(n, ())):
            out[dist] = _version(dist)
    if "numba" in names:
        chosen = os.environ.get(_numba_cache.TARGET_ENV, "").strip()
        out["numba_target"] = _numba_cache.target() if chosen else "host"
    return dict(sorted(out.items(), key=lambda kv: kv[0].lower()))


def computing_environment(imports=COMPUTING) -> str:
    """:func:`computing_versions` as one param string, ``"llvmlite==0.43.0 numba==0.60.0 ..."``
    (``""`` when the code imports none of them)."""
    return " ".join(f"{k}={v}" if k == "numba_target" else f"{k}=={v}" for k, v in computing_versions(imports).items())


def collect() -> dict:
    """The provenance document (see the module docstring)."""
    packages = installed_packages()
    return {
        "python": {"implementation": platform.python_implementation(), "version": platform.python_version()},
        "platform": {
            "system": platform.system(),
            "release": platform.release(),
            "machine": platform.machine(),
            "libc": "-".join(platform.libc_ver()),
        },
        "cpu": {"model": _cpu_model(), "count": os.cpu_count()},
        "numba_target": _numba_target(),
        "environment": {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OMP_NUM_THREADS")},
        "computed_by": computing_versions(),
        "packages": packages,
    }


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm report provenance``."""
    ap = argparse.ArgumentParser(
        prog="afhsm report provenance",
        description=(
            "Reads the running environment; writes the installed packages, Python, platform, CPU and "
            "numba's target as JSON."
        ),
    )
    output(ap, "--out", required=True, help="output JSON (results/provenance.json)")
    return ap


@command("afhsm report provenance")
def main(argv=None) -> int:
    args = cli_parser().parse_args(argv)
    check_output(args.out)  # before the environment is collected, not after it
    doc = collect()
    atomic_write_json(args.out, doc)
    print(
        f"wrote {args.out}: {len(doc['packages'])} packages, Python {doc['python']['version']}, "
        f"{doc['cpu']['model']}, numba target {doc['numba_target'].get('llvm_host_cpu')}"
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
