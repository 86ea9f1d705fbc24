"""The computing modules take their elementary functions from :mod:`afhsm.numerics.detmath`.

* A static scan (AST) of the wired modules: no ``math.sin`` / ``cos`` / ``exp`` / ``log`` / ``atan2`` /
  ``tanh`` / ``hypot`` / ``pow`` ..., no NumPy transcendental ufunc, ``np.logspace`` / ``np.power``,
  no ``np.linalg``, no ``@``, no ``cmath``, no SciPy import, no ``**`` with a non-integer exponent.  The scan
  is shown to catch planted calls in a temporary file, and to pass a clean one.
* The trajectory's own clamped cubic spline (:class:`afhsm.physics.trajectory.ClampedCubicSpline`, Thomas
  algorithm): against SciPy's ``CubicSpline(bc_type="clamped")`` on the paper's waypoints (values, first
  and second derivatives), and a closed form (a cubic with zero end slopes is reproduced exactly, up to
  rounding, since the clamped spline is unique).
* Compiled and plain-Python evaluations of the same source give identical bits (the spline sampler,
  the fuzzy basis, the model's constants), and :func:`afhsm.numerics.detmath.csqrt` against its definition.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from afhsm.numerics import detmath

SRC = Path(__file__).resolve().parents[1] / "src" / "afhsm"

#: the modules wired to detmath (the compiled core, the trajectory and the design)
WIRED = [
    "engine/_kernel.py",
    "engine/_design.py",
    "physics/model.py",
    "physics/controllers.py",
    "physics/fuzzy.py",
    "physics/trajectory.py",
    "engine/design.py",
    "numerics/_libm.py",
    "physics/metrics.py",
    "engine/simulate.py",
    "physics/fullrate.py",
]

#: math.<f> that call libm (sqrt is IEEE correctly rounded; copysign, isfinite ... are exact)
_MATH_BANNED = {
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh",
    "atanh", "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "pow", "hypot", "dist", "erf",
    "erfc", "gamma", "lgamma", "cbrt",
}  # fmt: skip
#: NumPy functions whose float64 loops are CPU-dispatched (SIMD / SVML) or call libm
_NUMPY_BANNED = {
    "sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh", "arcsinh",
    "arccosh", "arctanh", "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "power",
    "float_power", "hypot", "logspace", "geomspace", "cbrt",
    "logaddexp", "logaddexp2", "sinc", "i0", "dot", "matmul", "einsum", "inner",
    "vdot", "tensordot", "linalg",
}  # fmt: skip
# fullrate.py's scipy.ndimage running max / min filters compare floats only (exact operations)
_SCIPY_ALLOWED = {"physics/fullrate.py": {"scipy.ndimage"}}


def _dotted(node) -> str | None:
    """``a.b.c`` of an attribute chain, or None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return ".".join(reversed(parts))
    return None


def scan(path: Path, scipy_allowed=frozenset()) -> list[str]:
    """Every libm / NumPy-ufunc / BLAS / SciPy use in ``path``, as ``"line: what"`` strings."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            name = _dotted(node)
            if name is None:
                continue
            head, _, rest = name.partition(".")
            first = rest.split(".")[0] if rest else ""
            if head == "math" and first in _MATH_BANNED:
                found.append(f"{node.lineno}: {name}")
            elif head in ("np", "numpy") and first in _NUMPY_BANNED:
                found.append(f"{node.lineno}: {name}")
            elif head == "cmath":
                found.append(f"{node.lineno}: {name}")
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.MatMult):
            found.append(f"{node.lineno}: @ (BLAS)")
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            e = node.right
            if not (isinstance(e, ast.Constant) and isinstance(e.value, int) and not isinstance(e.value, bool)):
                found.append(f"{node.lineno}: ** {ast.unparse(e)} (libm pow / NumPy power)")
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            for m in mods:
                if m == "cmath" or (m.split(".")[0] == "scipy" and m not in scipy_allowed):
                    found.append(f"{node.lineno}: import {m}")
            if isinstance(node, ast.ImportFrom) and node.module in ("math", "numpy"):
                banned = _MATH_BANNED if node.module == "math" else _NUMPY_BANNED
                found += [f"{node.lineno}: from {node.module} import {a.name}" for a in node.names if a.name in banned]
    return sorted(found, key=lambda s: int(s.split(":")[0]))


@pytest.mark.parametrize("name", WIRED)
def test_wired_module_calls_no_libm_or_dispatched_ufunc(name):
    found = scan(SRC / name, _SCIPY_ALLOWED.get(name, frozenset()))
    assert found == [], f"{name} calls functions whose bits depend on the CPU / libm: {found}"


def test_scan_catches_planted_calls(tmp_path):
    """The scan can fail: each kind of banned use planted in a file is reported, a clean file passes."""
    bad = tmp_path / "bad.py"
    bad.write_text(
        "import math\nimport numpy as np\nfrom scipy.interpolate import CubicSpline\nfrom math import exp\n"
        "def f(x, A):\n"
        "    a = math.sin(x) + math.atan2(x, 1.0) + math.hypot(x, x) + math.tanh(x) + math.pow(x, 2.0)\n"
        "    b = np.exp(x) + np.arctan2(x, x) + np.logspace(0, 1, 3) + np.linalg.solve(A, x)\n"
        "    c = A @ x + x ** 0.5 + x ** x\n"
        "    return a + b + c + math.sqrt(x) + x ** 2\n"
    )
    found = scan(bad)
    for what in (
        "math.sin",
        "math.atan2",
        "math.hypot",
        "math.tanh",
        "math.pow",
        "np.exp",
        "np.arctan2",
        "np.logspace",
        "np.linalg.solve",
        "@ (BLAS)",
        "** 0.5",
        "** x",
        "import scipy.interpolate",
        "from math import exp",
    ):
        assert any(what in f for f in found), (what, found)
    assert not any("sqrt" in f or "** 2 " in f for f in found), found  # IEEE sqrt and integer powers pass
    good = tmp_path / "good.py"
    good.write_text("import math\nfrom afhsm import detmath\ndef f(x):\n    return detmath.sin(x) + math.sqrt(x)\n")
    assert scan(good) == []


# --------------------------------------------------------------------------------------------
# the spline


def _scipy_clamped(x, y):
    from scipy.interpolate import CubicSpline

    return CubicSpline(x, y, bc_type="clamped", axis=0)


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
def test_spline_agrees_with_scipy_on_the_paper_waypoints(scenario):
    from afhsm.config import default_config
    from afhsm.physics.trajectory import DesiredTrajectory

    tr = DesiredTrajectory.from_config(default_config(), scenario)
    t = np.linspace(0.0, tr.duration, 4001)
    for ours, ref in (
        (tr._xy, _scipy_clamped(tr.knots, tr.waypoints)),
        (tr._th, _scipy_clamped(tr.knots, tr.heading_knots)),
    ):
        assert ours.c.shape == ref.c.shape
        for nu in range(3):
            a, b = ours(t, nu), ref(t, nu)
            scale = np.max(np.abs(b))
            assert np.max(np.abs(a - b)) <= 1e-13 * scale, (scenario, nu, np.max(np.abs(a - b)) / scale)


def test_spline_reproduces_a_cubic_with_zero_end_slopes():
    """p(x) = 3 u^2 - 2 u^3 with u = (x - a) / (b - a) has p'(a) = p'(b) = 0: the clamped spline through
    any breaks is p itself (the clamped interpolant is unique and p is one)."""
    from afhsm.physics.trajectory import ClampedCubicSpline

    rng = np.random.default_rng(31)
    a, b = -1.5, 4.0
    L = b - a
    # uneven breaks, none closer than 0.4 L / 10: the second derivative's rounding error grows as
    # eps |y| / h_min**2, so arbitrarily close breaks would need an arbitrarily loose tolerance
    x = a + L * (np.arange(11) + rng.uniform(-0.3, 0.3, 11) * (np.arange(11) % 10 != 0)) / 10

    def p(t, nu):
        u = (t - a) / L
        return [3 * u * u - 2 * u * u * u, (6 * u - 6 * u * u) / L, (6 - 12 * u) / (L * L)][nu]

    sp = ClampedCubicSpline(x, np.stack([p(x, 0), -2.0 * p(x, 0)], axis=1))
    t = np.linspace(a, b, 1001)
    for nu in range(3):
        want = p(t, nu)
        got = sp(t, nu)
        tol = 1e-13 * np.max(np.abs(want))
        assert np.max(np.abs(got[:, 0] - want)) <= tol, nu
        assert np.max(np.abs(got[:, 1] + 2.0 * want)) <= 2 * tol, nu
    # two breaks: the single piece is p exactly, K = 3: one unknown slope
    for xs in (np.array([a, b]), np.array([a, 0.3, b])):
        s2 = ClampedCubicSpline(xs, p(xs, 0))
        assert np.max(np.abs(s2(t) - p(t, 0))) <= 1e-14


def test_spline_rejects_bad_input_by_value():
    from afhsm.physics.trajectory import ClampedCubicSpline

    with pytest.raises(ValueError, match=r"x\[1\]=1.0 >= x\[2\]=1.0"):
        ClampedCubicSpline([0.0, 1.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match=">= 2 breaks"):
        ClampedCubicSpline([0.0], [0.0])
    with pytest.raises(ValueError, match="does not match"):
        ClampedCubicSpline([0.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="nu=3"):
        ClampedCubicSpline([0.0, 1.0], [0.0, 1.0])(0.5, 3)


@pytest.mark.parametrize("scenario", ["triangle", "convex"])
def test_compiled_sampler_equals_the_numpy_spline_bit_for_bit(scenario):
    """The kernel's reference (``_design.sample_trajectory``, compiled) and ``DesiredTrajectory.sample``
    (NumPy) evaluate the same pieces in the same Horner order."""
    from afhsm.config import default_config
    from afhsm.engine._design import sample_trajectory
    from afhsm.physics.trajectory import DesiredTrajectory

    tr = DesiredTrajectory.from_config(default_config(), scenario)
    t = np.linspace(-1.0, tr.t_final + 1.0, 5001)
    assert np.array_equal(sample_trajectory(tr, t), tr.sample(t))


# --------------------------------------------------------------------------------------------
# compiled against plain Python


@pytest.fixture(scope="module")
def py_detmath():
    return detmath.pure_python()


def test_fuzzy_basis_compiled_equals_plain_python(py_detmath, monkeypatch):
    from afhsm.physics import fuzzy

    rng = np.random.default_rng(7)
    n = 2000
    v = rng.normal(scale=3.0, size=(n, 6))
    c = rng.normal(size=6)
    w = rng.uniform(0.5, 2.0, size=6)
    got = np.empty((n, 7))
    for i in range(n):
        fuzzy.basis_values(v[i], 0, 3, c, 0, w, 0, got[i], 0)
    monkeypatch.setattr(fuzzy, "detmath", py_detmath)  # py_func reads the module global: all Python
    want = np.empty((n, 7))
    for i in range(n):
        fuzzy.basis_values.py_func(v[i], 0, 3, c, 0, w, 0, want[i], 0)
    assert np.array_equal(got, want)


def test_model_constants_compiled_equal_plain_python(py_detmath, monkeypatch):
    from afhsm.config import default_config
    from afhsm.physics import model

    p = model.RobotParams.from_config(default_config()["robot"]).as_array()
    got = model.derived_constants(p)
    monkeypatch.setattr(model, "detmath", py_detmath)
    assert np.array_equal(got, model.derived_constants.py_func(p))


def test_csqrt_is_the_principal_root():
    for z in (complex(-4.0), complex(4.0), 3 + 4j, -3 - 4j, complex(-4.0, -0.0), complex(0.0, 2.0), 1e-300 - 1e300j):
        r = detmath.csqrt(z)
        assert r.real >= 0.0
        assert abs(r * r - z) <= 4e-16 * abs(z), (z, r)
        assert math.copysign(1.0, r.imag) == math.copysign(1.0, z.imag), (z, r)
    assert detmath.csqrt(complex(-4.0)) == 2j  # CPython's ** 0.5 gives a 1.2e-16 real part here
    assert detmath.csqrt(0j) == 0j
    with pytest.raises(ValueError, match="finite"):
        detmath.csqrt(complex(math.inf, 0.0))
