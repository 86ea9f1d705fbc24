"""The same bits on every x86-64 CPU.

Three things could make a result depend on the machine, and each is closed here:

* NumPy's float64 transcendental loops are dispatched by CPU feature (AVX-512 takes
  SVML kernels), and the C library's scalar functions differ by libm and CPU (FMA
  variants): every value whose bits reach an output goes through ``afhsm.numerics.detmath``
  (``afhsm.numerics._libm`` keeps its names for the array forms), IEEE arithmetic only;
  a static audit keeps NumPy's transcendental ufuncs, matrix products and
  ``np.linalg`` out of the modules that compute compared outputs.
* OpenBLAS picks its kernels by CPU model: the same audit keeps BLAS out.
* numba compiles for the host CPU by its resolved name (``afhsm.numerics._numba_cache``);
  ``generic`` and another target must give the same bits.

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

from afhsm.numerics import _libm, _numba_cache

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "afhsm"
X86 = platform.machine() in ("x86_64", "AMD64")
pytestmark = pytest.mark.cpu_invariance

# ----------------------------------------------------------------------------- libm loops
X = np.concatenate([np.linspace(-40.0, 40.0, 4001), [0.0, -0.0, 1e-300, 7.5e5, math.pi / 2]])


@pytest.mark.parametrize("name, fn", [("sin", math.sin), ("cos", math.cos)])
def test_unary_loops_are_the_projects_functions(name, fn):
    """``_libm``'s loops are :mod:`afhsm.numerics.detmath`'s (IEEE arithmetic only), within 1 ulp of the C library's."""
    from afhsm.numerics import detmath

    got = getattr(_libm, name)(X)
    assert got.tobytes() == np.array([getattr(detmath, name)(float(v)) for v in X]).tobytes()
    np.testing.assert_array_max_ulp(got, np.array([fn(v) for v in X]), maxulp=1)


def test_log_and_binary_loops_are_the_projects_functions():
    from afhsm.numerics import detmath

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
#: NumPy functions whose float64 results depend on the CPU or its libm: SIMD-dispatched
#: transcendental ufuncs (``power`` also under ``logspace``/``geomspace``), BLAS/LAPACK products
#: and solves, and helpers built on them (``polyfit``: ``lstsq``; ``angle``: ``arctan2``)
DISPATCHED = {
    "sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh",
    "arcsinh", "arccosh", "arctanh", "asin", "acos", "atan", "atan2", "asinh", "acosh", "atanh",
    "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "logaddexp", "logaddexp2",
    "power", "pow", "float_power", "cbrt", "hypot", "sinc", "angle", "logspace", "geomspace",
    "dot", "vdot", "matmul", "inner", "outer", "tensordot", "einsum", "linalg", "polyfit",
}  # fmt: skip
#: ``math`` functions that call the C library (glibc picks FMA variants; other libms differ).
#: ``sqrt``, ``fabs``, ``floor``, ``copysign``, ``fsum``, ``ldexp``, ``frexp`` are exact or
#: correctly rounded and are allowed.
MATH_LIBM = {
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh",
    "atanh", "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "pow", "hypot", "cbrt", "erf",
    "erfc", "gamma", "lgamma", "dist",
}  # fmt: skip
#: SciPy subpackages whose numbers come from LAPACK/BLAS, libm or compiled special functions
SCIPY_DISPATCHED = {"interpolate", "linalg", "special", "stats", "integrate", "optimize", "signal", "fft"}
#: module-level names bound to numpy / math / scipy by ``import ... as``
_ALIASES = {"np": "numpy", "numpy": "numpy", "math": "math", "scipy": "scipy", "sp": "scipy"}

#: Modules that do not compute a number that reaches a result, and why they are not audited.
NOT_AUDITED = {
    "__init__.py": "re-exports only",
    "__main__.py": "CLI entry point",
    "plumbing/_cli.py": "argument parsing and dispatch",
    "cli.py": "argument parsing and dispatch",
    "plumbing/_io.py": "file reading/writing (atomic writes, npz layout)",
    "plumbing/codehash.py": "hashes source text",
    "plumbing/envvars.py": "parses environment variables",
    "engine/provenance.py": "records host, versions and times (excluded from every comparison)",
    "plumbing/strict_yaml.py": "the YAML loader",
    "numerics/_numba_cache.py": "numba's cache folder and target",
    "study/__init__.py": "re-exports only",
    "study/multiverse/cli.py": "argument parsing for the multiverse study",
    "render/__init__.py": "re-exports only",
    "render/embed.py": "embeds files in HTML",
    "render/html/__init__.py": "HTML escaping and templating",
    "report/snakemake.py": "Snakemake's report wiring",
}


def _audited_modules() -> list[Path]:
    return sorted(
        p for p in SRC.rglob("*.py") if p.relative_to(SRC).as_posix() not in NOT_AUDITED and "templates" not in p.parts
    )


def _int_literal(node: ast.AST) -> bool:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        node = node.operand
    return isinstance(node, ast.Constant) and type(node.value) is int


def _cpu_dependent_calls(path: Path):
    """Yield ``(kind, name, line)`` for every CPU- or libm-dependent operation in a module.

    kinds: ``np`` (a NumPy function of :data:`DISPATCHED`, also ``from numpy import``),
    ``math`` (:data:`MATH_LIBM`), ``scipy`` (an import or attribute of :data:`SCIPY_DISPATCHED`),
    ``@`` (matrix product), ``.dot`` (an array's ``dot`` method), ``**`` (a power whose
    exponent is not an integer literal: ``x ** 2`` is one multiplication, ``x ** 0.5`` and
    ``x ** n`` call ``pow``) and ``pow`` (the builtin, likewise).
    """
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            lib = _ALIASES.get(node.value.id) if isinstance(node.value, ast.Name) else None
            if lib == "numpy" and node.attr in DISPATCHED:
                yield "np", node.attr, node.lineno
            elif lib == "math" and node.attr in MATH_LIBM:
                yield "math", node.attr, node.lineno
            elif lib == "scipy" and node.attr in SCIPY_DISPATCHED:
                yield "scipy", node.attr, node.lineno
            elif lib is None and node.attr == "dot":  # an array's .dot method: BLAS
                yield ".dot", "dot", node.lineno
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.MatMult):
            yield "@", "@", node.lineno
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow) and not _int_literal(node.right):
            yield "**", "**", node.lineno
        elif isinstance(node, ast.AugAssign) and isinstance(node.op, ast.Pow) and not _int_literal(node.value):
            yield "**", "**=", node.lineno
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "pow":
            if len(node.args) < 2 or not _int_literal(node.args[1]):
                yield "pow", "pow", node.lineno
        elif isinstance(node, ast.ImportFrom) and node.module:
            mod = node.module.split(".")
            for a in node.names:
                if mod[0] == "numpy" and (a.name in DISPATCHED or "linalg" in mod):
                    yield "np", a.name, node.lineno
                elif mod == ["math"] and a.name in MATH_LIBM:
                    yield "math", a.name, node.lineno
                elif mod[0] == "scipy" and (set(mod[1:2]) & SCIPY_DISPATCHED or a.name in SCIPY_DISPATCHED):
                    yield "scipy", f"{node.module}.{a.name}", node.lineno
        elif isinstance(node, ast.Import):
            for a in node.names:
                mod = a.name.split(".")
                if mod[0] == "scipy" and set(mod[1:2]) & SCIPY_DISPATCHED:
                    yield "scipy", a.name, node.lineno
                elif a.name == "numpy.linalg":
                    yield "np", a.name, node.lineno


def _site(path: Path, kind: str, name: str) -> str:
    return f"{path.relative_to(SRC).as_posix()}: {kind} {name}"


#: Known sites not yet on :mod:`afhsm.numerics.detmath`, one entry per (module, kind, name) with how many
#: times it occurs there.  Empty: every computing module is wired.  A new site fails the audit,
#: and so does an entry whose site is gone (the list is kept exact), should one ever be added.
PENDING: dict[str, int] = {}


def _census() -> dict[str, int]:
    found: dict[str, int] = {}
    for p in _audited_modules():
        for kind, name, _ in _cpu_dependent_calls(p):
            key = _site(p, kind, name)
            found[key] = found.get(key, 0) + 1
    return found


def test_no_new_cpu_dependent_operation_in_the_computing_modules():
    found = _census()
    lines = {
        _site(p, k, n): line for p in _audited_modules() for k, n, line in _cpu_dependent_calls(p)
    }  # the last line of each site, to point at
    new = {k: v for k, v in found.items() if v > PENDING.get(k, 0)}
    gone = {k: v for k, v in PENDING.items() if found.get(k, 0) < v}
    assert not new, "CPU- or libm-dependent operations (use afhsm.numerics.detmath): " + ", ".join(
        f"{k} x{v - PENDING.get(k, 0)} (line {lines[k]})" for k, v in sorted(new.items())
    )
    assert not gone, "fewer sites than PENDING lists (shrink PENDING): " + ", ".join(
        f"{k}: {found.get(k, 0)} of {v}" for k, v in sorted(gone.items())
    )


def test_every_module_is_audited_or_excluded_with_a_reason():
    names = {p.relative_to(SRC).as_posix() for p in SRC.rglob("*.py") if "templates" not in p.parts}
    assert set(NOT_AUDITED) <= names, sorted(set(NOT_AUDITED) - names)
    assert {p.relative_to(SRC).as_posix() for p in _audited_modules()} == names - set(NOT_AUDITED)
    for core in ("engine/_kernel.py", "engine/_design.py", "physics/model.py", "physics/controllers.py", "physics/fuzzy.py", "physics/trajectory.py",
                 "engine/design.py", "physics/metrics.py", "study/fronts/runs.py", "study/multiverse/runs.py", "render/figdata.py"):  # fmt: skip
        assert core not in NOT_AUDITED


PLANTED = """\
import math
import numpy as np
import scipy.linalg
from numpy import logspace
from scipy.interpolate import CubicSpline
from scipy import special

def f(x, A, lo, hi, n, u):
    a = np.arctan2(x, 1.0) + A @ x + np.linalg.norm(x) + np.logspace(0, 1, 4)
    b = np.geomspace(1, 2, 3) + np.power(x, 1.5) + np.dot(A, x) + A.dot(x)
    c = math.sin(x) + math.atan2(x, 1.0) + math.exp(-x) + math.tanh(x)
    d = lo * (hi / lo) ** u + x ** 0.5 + x ** n + pow(x, 0.5)
    x **= 0.5
    ok = x ** 2 + x ** -1 + math.sqrt(x) + np.sqrt(x) + abs(x) + math.copysign(1.0, x) + pow(x, 2)
    return a + b + c + d + ok
"""


def test_the_audit_catches_each_kind(tmp_path):
    p = tmp_path / "bad.py"
    p.write_text(PLANTED)
    got = sorted((k, n) for k, n, _ in _cpu_dependent_calls(p))
    assert got == sorted(
        [
            ("scipy", "scipy.linalg"), ("np", "logspace"), ("scipy", "scipy.interpolate.CubicSpline"),
            ("scipy", "scipy.special"), ("np", "arctan2"), ("@", "@"), ("np", "linalg"), ("np", "logspace"),
            ("np", "geomspace"), ("np", "power"), ("np", "dot"), (".dot", "dot"), ("math", "sin"),
            ("math", "atan2"), ("math", "exp"), ("math", "tanh"), ("**", "**"), ("**", "**"), ("**", "**"),
            ("pow", "pow"), ("**", "**="),
        ]
    )  # fmt: skip


def test_the_audit_fails_on_a_new_site_and_on_a_stale_allowlist(tmp_path, monkeypatch):
    """The census test itself goes red on a planted site, and on a PENDING entry that is gone."""
    src = tmp_path / "afhsm"
    src.mkdir()
    (src / "model.py").write_text("import math\n\ndef f(x):\n    return math.sqrt(x)\n")
    monkeypatch.setattr(sys.modules[__name__], "SRC", src)
    monkeypatch.setattr(sys.modules[__name__], "PENDING", {})
    test_no_new_cpu_dependent_operation_in_the_computing_modules()  # clean: passes
    (src / "model.py").write_text("import math\n\ndef f(x):\n    return math.sin(x) + x ** 0.5\n")
    with pytest.raises(AssertionError, match=r"model.py: math sin x1 \(line 4\)"):
        test_no_new_cpu_dependent_operation_in_the_computing_modules()
    monkeypatch.setattr(sys.modules[__name__], "PENDING", {"model.py: math sin": 1, "model.py: ** **": 1})
    test_no_new_cpu_dependent_operation_in_the_computing_modules()  # listed: passes
    monkeypatch.setattr(
        sys.modules[__name__], "PENDING", {"model.py: math sin": 1, "model.py: ** **": 1, "model.py: math exp": 1}
    )
    with pytest.raises(AssertionError, match="shrink PENDING"):
        test_no_new_cpu_dependent_operation_in_the_computing_modules()


# ----------------------------------------------------------------------------- end to end
PROBE = r"""
import hashlib, json, sys
import numpy as np
import afhsm
from afhsm.config import load_config
from afhsm.study.multiverse.runs import load_choices, make_design, run_points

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
    assert out.split() == [_numba_cache.host_cpu(), "''"]  # the host's resolved name, no extra features


@pytest.mark.slow
def test_generic_and_host_builds_give_the_same_bits(here):
    """The host target: the four paper runs (and four multiverse points) compiled for LLVM's baseline
    ``generic`` and for the host's own name (the default), in fresh interpreters: identical bits of
    every metric.  The two builds are different machine code (``tests/test_detmath.py`` counts the
    VEX instructions of two such targets).  The host's probe is the module's ``here`` when that
    compiled for the host (the default; the same fresh-interpreter probe), else a probe of its own."""
    host = _numba_cache.host_cpu()
    if host == _numba_cache.TARGET_CPU:
        pytest.skip("LLVM resolves this host to 'generic': nothing to compare")
    generic = _probe(**{_numba_cache.TARGET_ENV: "generic"})
    native = dict(here) if here["_target"] == host else _probe(**{_numba_cache.TARGET_ENV: host})
    assert generic.pop("_target") == "generic" and native.pop("_target") == host
    assert generic == native


def test_provenance_records_the_target():
    from afhsm.engine.provenance import collect

    assert collect()["numba_target"]["compiled_for"] == _numba_cache.target()


# ----------------------------------------------------------------------------- the dynamic test's comparer
def _comparer():
    import importlib.util

    spec = importlib.util.spec_from_file_location("compare_outputs", ROOT / ".ci" / "compare_outputs.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclass looks its module up there
    spec.loader.exec_module(mod)
    return mod


def test_the_output_comparer_passes_equal_trees_and_names_each_difference(tmp_path):
    """``.ci/determinism.sh``'s comparison: identical trees pass, and one ulp anywhere is named."""
    cmp = _comparer()
    for run in ("a", "b"):
        r = tmp_path / run / "results"
        (r / "tables").mkdir(parents=True)
        (r / "tables" / "summary.csv").write_text("scenario,rms\ntriangle,0.1\n")
        (r / "sim.json").write_text(json.dumps({"x": [1.0, 2.0], "created": run}))
        np.savez(r / "sim.npz", t=np.linspace(0.0, 1.0, 5))
        (r / "report.html").write_text(run)  # rendered: not compared
        (r / "provenance.json").write_text(json.dumps({"host": run}))  # provenance: not compared
    n, diffs = cmp.compare_trees(tmp_path / "a" / "results", tmp_path / "b" / "results")
    assert (n, diffs) == (3, [])
    b = tmp_path / "b" / "results"
    (b / "tables" / "summary.csv").write_text("scenario,rms\ntriangle,0.10000000000000002\n")
    (b / "sim.json").write_text(json.dumps({"x": [1.0, 2.0000000000000004], "created": "b"}))
    np.savez(b / "sim.npz", t=np.nextafter(np.linspace(0.0, 1.0, 5), 2.0))
    n, diffs = cmp.compare_trees(tmp_path / "a" / "results", b)
    got = {d.path: d.what for d in diffs}
    assert set(got) == {"tables/summary.csv", "sim.json", "sim.npz"}
    assert "column 'rms': '0.1' vs '0.10000000000000002'" in got["tables/summary.csv"]
    assert got["sim.json"] == "$.x[1]: 2.0 vs 2.0000000000000004 (1 ulp)"
    assert "t[0] 0.0 vs" in got["sim.npz"] and "5 of 5 values differ" in got["sim.npz"]
    assert cmp.main([str(tmp_path / "a" / "results"), str(b)]) == 1
    assert cmp.main([str(tmp_path / "a" / "results"), str(tmp_path / "a" / "results")]) == 0
