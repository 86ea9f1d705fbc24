"""Provenance of a run: ``results/provenance.json``.

    python -m afhsm.provenance --out results/provenance.json

Records what a rerun in five years needs to tell whether it ran the same thing: the
full list of installed distributions with versions, the Python implementation and
version, the platform, the CPU model and core count, numba's compilation target
(the host CPU name LLVM compiles for, and any NUMBA_CPU_NAME override), and the
BLAS-related environment variables.  No timestamp, so an unchanged environment
gives a byte-identical file.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
from importlib import metadata
from pathlib import Path

from ._cli import command
from ._io import atomic_write_json

__all__ = ["collect", "environment_hash", "installed_packages", "main"]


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
    from . import _numba_cache

    return {
        "numba": numba.__version__,
        "llvm_host_cpu": ll.get_host_cpu_name(),
        "compiled_for": _numba_cache.target(),  # fixed by the project (afhsm._numba_cache)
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


def environment_hash() -> str:
    """A 16-hex-digit digest of :func:`installed_packages`: the provenance job reruns when it changes."""
    import hashlib

    text = "\n".join(f"{name}=={version}" for name, version in installed_packages().items())
    return hashlib.sha256(text.encode()).hexdigest()[:16]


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
        "packages": packages,
    }


@command("afhsm provenance")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="afhsm provenance",
        description=(
            "Reads the running environment; writes the installed packages, Python, platform, CPU and "
            "numba's target as JSON."
        ),
    )
    ap.add_argument("--out", required=True, help="output JSON (results/provenance.json)")
    args = ap.parse_args(argv)
    doc = collect()
    atomic_write_json(args.out, doc)
    print(
        f"wrote {args.out}: {len(doc['packages'])} packages, Python {doc['python']['version']}, "
        f"{doc['cpu']['model']}, numba target {doc['numba_target'].get('llvm_host_cpu')}"
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
