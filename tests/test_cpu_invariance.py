"""The same bits on every x86-64 CPU.

Three things could make a result depend on the machine, and each is closed here:

* NumPy's float64 transcendental loops are dispatched by CPU feature (AVX-512 takes
  SVML kernels), and the C library's scalar functions differ by libm and CPU (FMA
  variants): every value whose bits reach an output goes through ``afhsm.detmath``
  (``afhsm._libm`` keeps its names for the array forms), IEEE arithmetic only;
  a static audit keeps NumPy's transcendental ufuncs, matrix products and
  ``np.linalg`` out of the modules that compute compared outputs.
* OpenBLAS picks its kernels by CPU model: the same audit keeps BLAS out.
* numba compiles for the host CPU: the project fixes the target
  (``afhsm._numba_cache``); another target must give the same bits.

The end-to-end check runs the four paper runs and a multiverse shard in fresh
processes with NumPy's SIMD dispatch above the baseline turned off
(``NPY_DISABLE_CPU_FEATURES``), and under another numba target (``haswell``), and
demands byte-identical metrics.  An AVX-512 dispatch cannot be switched on where the
CPU lacks it; on such a host the audit is what guards that path.
"""

from __future__ import annotations

import ast
import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from afhsm import _libm, _numba_cache

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "afhsm"
X86 = platform.machine() in ("x86_64", "AMD64")
pytestmark = pytest.mark.cpu_invariance

# ----------------------------------------------------------------------------- libm loops
X = np.concatenate([np.linspace(-40.0, 40.0, 4001), [0.0, -0.0, 1e-300, 7.5e5, math.pi / 2]])


@pytest.mark.parametrize("name, fn", [("sin", math.sin), ("cos", math.cos)])
def test_unary_loops_are_the_projects_functions(name, fn):
    """``_libm``'s loops are :mod:`afhsm.detmath`'s (IEEE arithmetic only), within 1 ulp of the C library's."""
    from afhsm import detmath

    got = getattr(_libm, name)(X)
    assert got.tobytes() == np.array([getattr(detmath, name)(float(v)) for v in X]).tobytes()
    np.testing.assert_array_max_ulp(got, np.array([fn(v) for v in X]), maxulp=1)


def test_log_and_binary_loops_are_the_projects_functions():
    from afhsm import detmath

    pos = np.abs(X) + 1e-3
    assert _libm.log10(pos).tobytes() == np.array([detmath.log10(float(v)) for v in pos]).tobytes()
    np.testing.assert_array_max_ulp(_libm.log10(pos), np.array([math.log10(v) for v in pos]), maxulp=1)
    assert np.isneginf(_libm.log10(0.0)) and np.isnan(_libm.log10(-1.0))
    y = X[::-1].copy()
    pairs = list(zip(y.tolist(), X.tolist(), strict=True))
    assert _libm.arctan2(y, X).tobytes() == np.array([detmath.atan2(a, b) for a, b in pairs]).tobytes()
    np.testing.assert_array_max_ulp(_libm.arctan2(y, X), np.array([math.atan2(a, b) for a, b in pairs]), maxulp=1)
    # hypot: within 1 ulp of CPython's correctly rounded hypot
    ref = np.array([math.hypot(a, b) for a, b in pairs])
    np.testing.assert_array_max_ulp(_libm.hypot(y, X), ref, maxulp=1)
    assert _libm.hypot(3.0, -4.0) == 5.0 and _libm.hypot(0.0, 0.0) == 0.0 and _libm.hypot(np.inf, np.nan) == np.inf
    assert np.isnan(_libm.hypot(1.0, np.nan)) and _libm.hypot(1e300, 1e300) == pytest.approx(math.sqrt(2) * 1e300)


def test_solve3_solves_and_reports_a_singular_system():
    rng = np.random.default_rng(3)
    for _ in range(20):
        A = rng.standard_normal((3, 3)) + 3 * np.eye(3)
        b = rng.standard_normal(3)
        np.testing.assert_allclose(_libm.solve3(A, b), np.linalg.solve(A, b), rtol=1e-12, atol=1e-14)
    # a row swap is needed (zero leading pivot)
    np.testing.assert_allclose(_libm.solve3([[0, 1, 0], [1, 0, 0], [0, 0, 2]], [1, 2, 4]), [2, 1, 2])
    assert not np.all(np.isfinite(_libm.solve3(np.ones((3, 3)), [1.0, 2.0, 3.0])))


# ----------------------------------------------------------------------------- static audit
#: NumPy calls whose float64 results depend on the CPU (SIMD dispatch or BLAS kernels)
DISPATCHED = {
    "sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh",
    "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "power", "float_power", "cbrt", "hypot",
    "dot", "vdot", "matmul", "inner", "outer", "tensordot", "einsum", "linalg",
}  # fmt: skip
#: modules whose outputs reach reference/ (tables, verdicts, figure data) or the kernel
AUDITED = sorted(
    [p for p in SRC.glob("*.py")]
    + [SRC / "study" / f for f in ("multiverse.py", "multiverse_analysis.py", "tables.py", "resolution.py")]
    + [SRC / "render" / f for f in ("figures.py", "style.py", "diagrams.py", "figdata.py")]
)


def _dispatched_calls(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "np":
            if node.attr in DISPATCHED:
                yield node.attr, node.lineno
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.MatMult):
            yield "@", node.lineno


def test_no_cpu_dispatched_numpy_in_the_computing_modules():
    found = [f"{p.relative_to(SRC)}:{line} np.{name}" for p in AUDITED for name, line in _dispatched_calls(p)]
    assert not found, "CPU-dependent NumPy calls (use afhsm._libm): " + ", ".join(found)


def test_the_audit_catches_a_dispatched_call(tmp_path):
    p = tmp_path / "bad.py"
    p.write_text("import numpy as np\n\ndef f(x, A):\n    return np.arctan2(x, 1.0) + A @ x + np.linalg.norm(x)\n")
    assert sorted(n for n, _ in _dispatched_calls(p)) == ["@", "arctan2", "linalg"]


# ----------------------------------------------------------------------------- end to end
PROBE = r"""
import hashlib, json, sys
import numpy as np
import afhsm
from afhsm.config import load_config
from afhsm.study.multiverse import load_choices, make_design, run_points

def h(d):
    items = sorted((k, np.float64(v).tobytes().hex()) for k, v in d.items() if isinstance(v, float))
    return hashlib.sha256(repr(items).encode()).hexdigest()

out = {}
for sc in ("triangle", "convex"):
    for ctl in ("sm", "afhsm"):
        out[f"{sc}/{ctl}"] = h(afhsm.simulate(sc, ctl, record=None).metrics)
cfg = load_config("config/config.yaml")
choices = load_choices("config/assumptions.yaml", cfg)
design = make_design(choices, cfg["multiverse"])
for r in run_points(cfg, choices, design, range(0, 20, 5), int(cfg["multiverse"]["seed"])):
    out[f"mv/{r['point']}/{r['scenario']}/{r['controller']}"] = r["status"] + h(r)
import numba
out["_target"] = numba.config.CPU_NAME
json.dump(out, sys.stdout, sort_keys=True)
"""


def _probe(**env) -> dict:
    full = dict(os.environ, **env)  # the outer settings (.ci/run's second pass) are the baseline
    proc = subprocess.run(
        [sys.executable, "-c", PROBE], cwd=ROOT, env=full, capture_output=True, text=True, timeout=900
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout)


def _simd_above_baseline() -> str:
    """The NumPy dispatch targets this CPU has beyond the build's baseline (X86_V3, X86_V4, AVX512_*)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return " ".join(f for f in __cpu_dispatch__ if __cpu_features__.get(f))


@pytest.fixture(scope="module")
def here():
    return _probe()


@pytest.mark.skipif(not X86, reason="the x86-64 dispatch and numba targets")
def test_numpy_simd_dispatch_changes_no_bit(here):
    off = _simd_above_baseline()
    if not off:
        pytest.skip("this CPU has no NumPy dispatch target above the baseline")
    other = _probe(NPY_DISABLE_CPU_FEATURES=off)
    assert other == here


@pytest.mark.slow
@pytest.mark.skipif(not X86, reason="the x86-64 dispatch and numba targets")
def test_another_numba_target_changes_no_bit(here):
    other_target = "x86-64-v2" if here["_target"] == "haswell" else "haswell"
    other = _probe(**{_numba_cache.TARGET_ENV: other_target})
    assert other.pop("_target") == other_target
    assert {k: v for k, v in here.items() if k != "_target"} == other


def test_the_project_fixes_numba_target_whatever_the_shell_says():
    code = "import afhsm, numba; print(numba.config.CPU_NAME, repr(numba.config.CPU_FEATURES))"
    env = dict(os.environ, NUMBA_CPU_NAME="znver3", NUMBA_CPU_FEATURES="+avx2")
    env.pop(_numba_cache.TARGET_ENV, None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.split() == [_numba_cache.TARGET_CPU, "''"]


def test_provenance_records_the_target():
    from afhsm.provenance import collect

    assert collect()["numba_target"]["compiled_for"] == _numba_cache.target()
