"""Every YAML file the project reads goes through one strict loader, :mod:`afhsm.plumbing.strict_yaml`.

A key given twice in one mapping is refused wherever it stands (a flow mapping on one line
included), a file of more than ``MAX_NODES`` values with its aliases expanded is refused
before anything walks it, and every refusal names the file and the line: for the
configuration (``load_config``, ``afhsm run --config``, ``paper-check --config``), the
claims (``load_claims``, ``paper-check --claims``), the assumptions and the variants.  The
alias bombs run in subprocesses under a 1 GiB address-space limit, so a loader that expands
one fails the test instead of eating the machine.  A last test keeps ``yaml.safe_load`` and
``yaml.load`` out of the source tree.
"""

from __future__ import annotations

import json
import re
import resource
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import afhsm
import afhsm.config as C
from afhsm.plumbing.strict_yaml import MAX_NODES, StrictYAMLError, load_yaml

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # paper_check is a top-level package of the repository
    sys.path.insert(0, str(ROOT))

import paper_check  # noqa: E402

CONFIG = ROOT / "config" / "config.yaml"
CLAIMS = ROOT / "paper_check" / "claims.yaml"
ASSUMPTIONS = ROOT / "config" / "assumptions.yaml"
SUMMARY = ROOT / "reference" / "tables" / "summary.csv"
#: the address space a subprocess that reads a bomb may take (importing afhsm and numba takes
#: about 0.3 GB; the claims bomb of the issue grew past 4.2 GB in 30 s)
MEMORY = 1 << 30
ONE_LINE = "control: {rate_hz: 1000, rate_hz: 500}\n"
ONE_LINE_MESSAGE = "line 1, column 26: key 'rate_hz' given twice (first on line 1, column 11)"
LIMIT = f"more than {MAX_NODES} values (the limit MAX_NODES"


def bomb(last_key: str, last_value_prefix: str = "", levels: int = 9) -> str:
    """``levels`` levels of nine aliases each (9**9 = 4e8 values, under 700 bytes), the last under
    ``last_key``; the bomb's own anchors hang under keys ``x0``, ``x1``, ..."""
    lines = ['x0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"x{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]")
    lines.append(f"{last_key}: {last_value_prefix}*a{levels - 1}")
    return "\n".join(lines) + "\n"


def _limited():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def run_limited(args: list[str], timeout: float = 120) -> subprocess.CompletedProcess:
    """``python <args>`` from the checkout, with its address space limited to :data:`MEMORY`."""
    return subprocess.run(
        [sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout, preexec_fn=_limited
    )


def claims_with(tmp_path: Path, old: str, new: str) -> Path:
    text = CLAIMS.read_text(encoding="utf-8")
    assert old in text, old
    p = tmp_path / "claims.yaml"
    p.write_text(text.replace(old, new, 1), encoding="utf-8")  # the first claim that has it
    return p


def line_of(path: Path, needle: str) -> int:
    """1-based line of the first line of ``path`` that contains ``needle``."""
    return next(i for i, t in enumerate(path.read_text(encoding="utf-8").splitlines(), 1) if needle in t)


# --------------------------------------------------------------------------- duplicate keys
def one_line_config(tmp_path: Path) -> tuple[Path, str]:
    """The shipped configuration with a key given twice in its one-line mapping; the reason."""
    line = "uncertainty_direction: {d: 1.0, m2: 1.0, I2: 1.0}"
    n = line_of(CONFIG, line)
    p = tmp_path / "one_line_config.yaml"
    p.write_text(CONFIG.read_text().replace(line, "uncertainty_direction: {d: 1.0, m2: 1.0, d: 0.5}"))
    return p, f"not valid YAML: line {n}, column 42: key 'd' given twice (first on line {n}, column 25)"


def test_a_key_repeated_on_one_line_is_refused_by_load_config(tmp_path):
    p, reason = one_line_config(tmp_path)
    with pytest.raises(ValueError) as exc:
        afhsm.load_config(p)
    assert str(exc.value) == f"config {p}: {reason}"
    q = tmp_path / "one_line.yaml"
    q.write_text(ONE_LINE)
    with pytest.raises(ValueError, match=re.escape(f"config {q}: not valid YAML: {ONE_LINE_MESSAGE}")):
        C.read_yaml(q)  # what the Snakefile reads every --configfile with


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("a: {x: 1, 'x': 2}\n", "line 1, column 11: key 'x' given twice (first on line 1, column 5)"),
        ("a: {1: one, 0x1: also one}\n", "line 1, column 13: key 1 given twice (first on line 1, column 5)"),
        ("- [1, {k: 1, k: 2}]\n", "line 1, column 14: key 'k' given twice (first on line 1, column 8)"),
        ("a:\n  x: 1\n  y: {x: 2}\n  x: 3\n", "line 4, column 3: key 'x' given twice (first on line 2)"),
    ],
    ids=["quoted", "same-value", "in-a-list", "block"],
)
def test_a_key_given_twice_in_one_mapping_is_refused_wherever_it_stands(tmp_path, text, where):
    p = tmp_path / "dup.yaml"
    p.write_text(text)
    with pytest.raises(StrictYAMLError) as exc:
        load_yaml(p)
    assert str(exc.value) == f"{p}: not valid YAML: {where}"
    assert exc.value.line == int(where.split(",")[0].removeprefix("line "))


def test_merge_keys_may_be_overridden_but_not_given_twice(tmp_path):
    """The project's files use no merge key; a merged key overridden by one written in the mapping
    is YAML's merge, not a duplicate, while ``<<`` twice in one mapping is."""
    ok = tmp_path / "merge.yaml"
    ok.write_text("base: &b {x: 1, y: 2}\nover:\n  <<: *b\n  x: 3\nboth:\n  <<: [*b, {z: 0}]\n  y: 5\n")
    assert C.read_yaml(ok) == {"base": {"x": 1, "y": 2}, "over": {"x": 3, "y": 2}, "both": {"x": 1, "y": 5, "z": 0}}
    twice = tmp_path / "twice.yaml"
    twice.write_text("a: &a {x: 1}\nb: &b {y: 1}\nc:\n  <<: *a\n  <<: *b\n")
    with pytest.raises(ValueError, match=re.escape(f"{twice}: not valid YAML: line 5, column 3: key << given twice")):
        C.read_yaml(twice)


def test_expected_given_twice_in_one_claim_is_refused(tmp_path):
    p = claims_with(
        tmp_path, "    expected: not_reproduced\n", "    expected: not_reproduced\n    expected: reproduced\n"
    )
    n = line_of(p, "expected: reproduced")
    with pytest.raises(paper_check.InputError) as exc:
        paper_check.load_claims(p)
    assert str(exc.value) == (
        f"claims file {p}: not valid YAML: line {n}, column 5: key 'expected' given twice (first on line {n - 1})"
    )
    one = claims_with(
        tmp_path, "expected: {triangle: not_reproduced, convex: reproduced}", "expected: {convex: x, convex: y}"
    )
    n = line_of(one, "convex: x, convex: y")
    with pytest.raises(
        paper_check.InputError,
        match=re.escape(f"line {n}, column 27: key 'convex' given twice (first on line {n}, column 16)"),
    ):
        paper_check.load_claims(one)


def test_a_key_given_twice_in_the_assumptions_is_refused(tmp_path):
    from afhsm.study import workload
    from afhsm.study.multiverse.runs import load_choices

    text = ASSUMPTIONS.read_text()
    first = text.index("\n  source:") + 1
    p = tmp_path / "assumptions.yaml"
    p.write_text(text[:first] + "  source: twice\n" + text[first:])
    n = text[:first].count("\n") + 1  # the line written twice, before the file's own
    why = f"key 'source' given twice (first on line {n})"
    for read in (lambda: load_choices(p, afhsm.default_config()), lambda: workload.choice_count(p, {})):
        with pytest.raises(ValueError, match=re.escape(f"{p}: not valid YAML: line {n + 1}, column 3: {why}")):
            read()


def _cli(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_a_key_repeated_on_one_line_is_refused_by_the_command_lines(tmp_path):
    """``afhsm run`` before its simulation, ``paper-check`` before its verdicts: exit 2, one line."""
    p, reason = one_line_config(tmp_path)
    q = tmp_path / "one_line.yaml"
    q.write_text(ONE_LINE)
    claims = claims_with(tmp_path, "    expected: not_reproduced\n", "    expected: not_reproduced\n    expected: x\n")
    n = line_of(claims, "expected: x")
    calls = {
        "afhsm run": (
            ["-m", "afhsm", "run", "--scenario", "triangle", "--controller", "sm", "--config", str(p)],
            f"{p}: {reason}",
        ),
        "paper-check --config": (
            ["-m", "paper_check", "--summary", str(SUMMARY), "--config", str(q), "--json", str(tmp_path / "v.json")],
            f"config file {q}: not valid YAML: {ONE_LINE_MESSAGE}",
        ),
        "paper-check --claims": (
            [
                "-m",
                "paper_check",
                "--summary",
                str(SUMMARY),
                "--claims",
                str(claims),
                "--json",
                str(tmp_path / "w.json"),
            ],
            f"claims file {claims}: not valid YAML: line {n}, column 5: key 'expected' given twice",
        ),
    }
    procs = {k: subprocess.Popen([sys.executable, *a], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for k, (a, _) in calls.items()}  # fmt: skip
    for name, proc in procs.items():
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 2, (name, proc.returncode, err[-1000:])
        assert calls[name][1] in err, (name, err[-1000:])
        assert "Traceback" not in err, name
        assert "given twice" in err.strip().splitlines()[0], (name, err)
    assert not (tmp_path / "v.json").exists() and not (tmp_path / "w.json").exists()


def test_snakemake_refuses_a_key_repeated_on_one_line_in_a_configfile(tmp_path):
    """Snakemake reads ``--configfile`` itself (the last key wins); the Snakefile reads it again with
    the strict loader before planning a job.  A comment naming ``__use_yte__`` (which YTE ignores)
    does not exempt a file from it."""
    plain = tmp_path / "rate500.yaml"
    plain.write_text(ONE_LINE)
    comment = tmp_path / "comment.yaml"
    comment.write_text("# not a template: __use_yte__\n" + ONE_LINE)
    procs = {}
    for p in (plain, comment):
        cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path / p.stem)]
        cmd += ["-n", "--cores", "1", "--configfile", str(p)]
        procs[p] = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for p, proc in procs.items():
        out, err = proc.communicate(timeout=300)
        n = 2 if p == comment else 1
        why = ONE_LINE_MESSAGE.replace("line 1", f"line {n}")
        assert proc.returncode == 1, (p.name, out[-2000:], err[-2000:])
        assert f"config error: config {p}: not valid YAML: {why}" in out + err, (p.name, err[-2000:])
        assert "Traceback" not in out + err
        assert not (tmp_path / p.stem / "results").exists()


# --------------------------------------------------------------------------- alias bombs
def test_a_bomb_is_a_small_file_that_expands_past_any_memory(tmp_path):
    """The bombs below: 9 levels of 9, under 700 bytes, refused before construction."""
    p = tmp_path / "bomb.yaml"
    p.write_text(bomb("uncertainty"))
    assert len(p.read_bytes()) < 700 and 9**9 > 3000 * MAX_NODES
    with pytest.raises(StrictYAMLError) as exc:
        load_yaml(p)
    # 1 + 9 * (1 + 9 * (...)): the count crosses the limit at the sixth level's aliases
    assert str(exc.value).startswith(f"{p}: line 6, column "), str(exc.value)
    assert LIMIT in str(exc.value) and exc.value.line == 6
    endless = tmp_path / "endless.yaml"
    endless.write_text("a: &a [1, *a]\n")
    with pytest.raises(StrictYAMLError, match=r"line 1, column 11: alias \*a stands inside the node it names"):
        load_yaml(endless)


BOMB_SCRIPT = textwrap.dedent(
    """
    import json, shutil, sys
    from pathlib import Path

    d = Path(sys.argv[1])
    out = {}

    def attempt(name, call):
        try:
            call()
            out[name] = "accepted"
        except Exception as exc:  # the message, to compare
            out[name] = f"{type(exc).__name__}: {exc}"

    import afhsm
    from afhsm.config import read_yaml
    from afhsm.study import workload
    from afhsm.study.multiverse.runs import load_choices
    from afhsm.study.reference import variant_config_hash
    from afhsm.study.robustness.figures import claim_kinds
    import paper_check

    attempt("load_config", lambda: afhsm.load_config(d / "config.yaml"))
    attempt("load_claims", lambda: paper_check.load_claims(d / "claims.yaml"))
    attempt("claim_kinds", lambda: claim_kinds(d / "claims.yaml"))
    attempt("load_choices", lambda: load_choices(d / "assumptions.yaml", afhsm.default_config()))
    attempt("choice_count", lambda: workload.choice_count(d / "assumptions.yaml", {}))
    attempt("read_yaml variant", lambda: read_yaml(d / "repo" / "config" / "variants" / "bomb.yaml"))
    attempt("variant_config_hash", lambda: variant_config_hash("bomb", d / "repo"))
    print(json.dumps(out))
    """
)


def test_an_alias_bomb_is_refused_by_every_loader_within_a_memory_limit(tmp_path):
    (tmp_path / "config.yaml").write_text(bomb("uncertainty"))
    (tmp_path / "claims.yaml").write_text(bomb("claims"))
    (tmp_path / "assumptions.yaml").write_text(bomb("entries"))
    variants = tmp_path / "repo" / "config" / "variants"
    variants.mkdir(parents=True)
    shutil.copy(CONFIG, variants.parent / "config.yaml")
    (variants / "bomb.yaml").write_text(bomb("realism"))
    script = tmp_path / "read_bombs.py"
    script.write_text(BOMB_SCRIPT)
    res = run_limited([str(script), str(tmp_path)])
    assert res.returncode == 0, res.stderr[-2000:]
    got = json.loads(res.stdout.strip().splitlines()[-1])
    files = {
        "load_config": tmp_path / "config.yaml",
        "load_claims": tmp_path / "claims.yaml",
        "claim_kinds": tmp_path / "claims.yaml",
        "load_choices": tmp_path / "assumptions.yaml",
        "choice_count": tmp_path / "assumptions.yaml",
        "read_yaml variant": variants / "bomb.yaml",
        "variant_config_hash": variants / "bomb.yaml",
    }
    assert set(got) == set(files)
    for name, msg in got.items():
        assert LIMIT in msg, (name, msg)
        assert f"{files[name]}: line 6, column " in msg, (name, msg)
        assert len(msg) < 400, (name, msg)


def test_paper_check_refuses_a_claims_bomb_within_a_memory_limit(tmp_path):
    """The issue's attack: ``paper-check --claims`` on a 9-level bomb grew past 4.2 GB in 30 s."""
    claims = tmp_path / "bomb.yaml"
    claims.write_text(bomb("claims"))
    res = run_limited(
        ["-m", "paper_check", "--summary", str(SUMMARY), "--claims", str(claims), "--json", str(tmp_path / "v.json")]
    )
    assert res.returncode == 2, res.stderr[-2000:]
    first = res.stderr.strip().splitlines()[0]
    assert f"claims file {claims}: line 6, column " in first and LIMIT in first, res.stderr[-2000:]
    assert "Traceback" not in res.stderr


# --------------------------------------------------------------------------- one loader
#: a YAML read other than through afhsm.plumbing.strict_yaml
_RAW_LOAD = re.compile(
    r"\byaml\s*\.\s*(?:safe_|full_|unsafe_)?(?:load|load_all|compose|compose_all|parse)\s*\("
    r"|\bfrom\s+yaml\s+import\b[^\n]*\b(?:safe_|full_|unsafe_)?(?:load|compose)\b"
    r"|\byaml\s*\.\s*(?:Safe|Full|Unsafe|C|CSafe|Base)?Loader\b"
)


def raw_yaml_reads(root: Path) -> list[str]:
    """``file:line`` of every YAML read in the code of ``root`` (src, paper_check, workflow,
    the Snakefile, benchmarks, notebooks) other than in the loader module."""
    files = [root / "Snakefile"] if (root / "Snakefile").is_file() else []
    for sub in ("src", "paper_check", "workflow", "benchmarks", "notebooks"):
        for ext in ("*.py", "*.smk", "*.ipynb", "Snakefile"):
            files += (root / sub).rglob(ext) if (root / sub).is_dir() else []
    out = []
    for f in sorted(set(files)):
        if f.name == "strict_yaml.py" or ".ipynb_checkpoints" in f.parts:
            continue
        for i, line in enumerate(f.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if _RAW_LOAD.search(line):
                out.append(f"{f.relative_to(root)}:{i}: {line.strip()}")
    return out


def test_every_yaml_read_goes_through_the_strict_loader(tmp_path):
    assert raw_yaml_reads(ROOT) == []
    # the check itself finds each kind of read it is there for
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "m.py").write_text(
        "import yaml\na = yaml.safe_load(t)\nb = yaml.load(t, Loader=yaml.SafeLoader)\nc = yaml.dump(a)\n"
    )
    (tmp_path / "workflow").mkdir()
    (tmp_path / "workflow" / "r.smk").write_text("from yaml import safe_load\n")
    assert [r.split(": ")[0] for r in raw_yaml_reads(tmp_path)] == ["src/m.py:2", "src/m.py:3", "workflow/r.smk:1"]
