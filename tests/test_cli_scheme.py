"""Every command follows the one scheme of :mod:`afhsm.cli` (docs/architecture.md, "The command line").

The parser of every command is built (``afhsm.cli.parser_of``) and checked:

1. a command is ``afhsm <study> <verb>``, or a top-level verb of ``afhsm.cli.VERBS`` (``afhsm run``);
   its parser's prog says so;
2. every output flag is ``--out`` or ``--out-<what>`` (declared with ``afhsm.plumbing._cli.output``), no
   other flag is spelled like one, and none of the former output spellings (``--csv``, ``--png``,
   ``--outdir``, ...) is left;
3. ``--config``, wherever a command has it, is optional (default None: the default config);
4. ``afhsm --help`` lists every command, ``afhsm <study> --help`` every verb of the study;
5. docs/cli-renames.md names every command of the former scheme and every command of this one.

The checker is shown to fail on a planted violation of each rule.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from afhsm import cli
from afhsm.plumbing import _cli

ROOT = Path(__file__).resolve().parents[1]
#: output flags of the former scheme: no command may spell a flag so, input or output
FORMER_OUTPUT_FLAGS = {"--csv", "--json", "--png", "--npz", "--dir", "--outdir", "--out-dir", "--text-out"}
#: inputs spelled so, by name: ``afhsm paper figure --npz CONTROLLER=PATH`` reads another controller's run
FORMER_SPELLING_INPUTS = {(("paper", "figure"), "--npz")}
#: a study or verb: lower-case words joined by hyphens
WORD = re.compile(r"[a-z][a-z0-9]*(-[a-z0-9]+)*")


def _flags(ap: argparse.ArgumentParser):
    """(action, option string) of every optional argument of ``ap``."""
    return [(a, s) for a in ap._actions for s in a.option_strings if s.startswith("--")]


def violations(tree: dict[tuple[str, ...], argparse.ArgumentParser], top_level=tuple(cli.VERBS)) -> list[str]:
    """What in ``tree`` (command -> its parser) breaks the scheme; empty when nothing does."""
    bad = []
    for path, ap in tree.items():
        name = " ".join(path)
        if not (len(path) == 2 or (len(path) == 1 and path[0] in top_level)):
            bad.append(f"{name}: not <study> <verb> nor a top-level verb")
        if not all(WORD.fullmatch(w) for w in path):
            bad.append(f"{name}: a word of the command is not lower-case words joined by hyphens")
        if ap.prog != f"afhsm {name}":
            bad.append(f"{name}: its parser is called {ap.prog!r}")
        for action, flag in _flags(ap):
            is_output = getattr(action, "is_output", False)
            if is_output and not _cli.OUTPUT_FLAG.fullmatch(flag):
                bad.append(f"{name}: output flag {flag} is not --out or --out-<what>")
            if not is_output and _cli.OUTPUT_FLAG.fullmatch(flag):
                bad.append(f"{name}: {flag} is spelled as an output but not declared one (afhsm.plumbing._cli.output)")
            if flag in FORMER_OUTPUT_FLAGS and (is_output or (path, flag) not in FORMER_SPELLING_INPUTS):
                bad.append(f"{name}: {flag} is a former output spelling")
            if flag == "--config" and (action.required or action.default is not None):
                bad.append(f"{name}: --config is required or has a default other than None")
    return bad


@pytest.fixture(scope="module")
def tree():
    return {path: cli.parser_of(path) for path in cli.leaves()}


def test_every_command_follows_the_scheme(tree):
    assert violations(tree) == []
    assert set(cli.VERBS) == {"run"}  # the one top-level verb (docs/architecture.md says why)
    assert len(tree) == len(set(tree)) >= 30
    # every command that writes has an output flag, and every output is checked by the rules above
    readers_only = {("docs", "update"), ("reference", "refresh"), ("reference", "refresh-variant")}
    for path, ap in tree.items():
        outputs = [f for a, f in _flags(ap) if getattr(a, "is_output", False)]
        assert bool(outputs) != (path in readers_only), (path, outputs)


def test_the_checker_fails_on_planted_violations(tree):
    def parser(prog, *args):
        ap = argparse.ArgumentParser(prog=prog)
        for flags, kw, out in args:
            action = ap.add_argument(*flags, **kw)
            if out:
                action.is_output = True
        return ap

    good = parser("afhsm fronts run", (["--config"], {"default": None}, False), (["--out"], {}, True))
    assert violations({("fronts", "run"): good}) == []
    planted = {
        "a flat name": {("fronts-analyse",): parser("afhsm fronts-analyse", (["--out"], {}, True))},
        "a third level": {("fronts", "run", "all"): parser("afhsm fronts run all", (["--out"], {}, True))},
        "a prog of another name": {("fronts", "run"): parser("afhsm fronts", (["--out"], {}, True))},
        "an output spelled --csv": {("fronts", "run"): parser("afhsm fronts run", (["--csv"], {}, True))},
        "an output spelled --outdir": {("fronts", "run"): parser("afhsm fronts run", (["--outdir"], {}, True))},
        "an output spelled --text-out": {
            ("report", "render"): parser("afhsm report render", (["--text-out"], {}, True))
        },
        "an input spelled --png": {("fronts", "run"): parser("afhsm fronts run", (["--png"], {}, False))},
        "--out-x not declared an output": {("fronts", "run"): parser("afhsm fronts run", (["--out-x"], {}, False))},
        "--config required": {("fronts", "run"): parser("afhsm fronts run", (["--config"], {"required": True}, False))},
        "--config with a default": {
            ("fronts", "run"): parser("afhsm fronts run", (["--config"], {"default": "config/config.yaml"}, False))
        },
        "an upper-case verb": {("fronts", "Run"): parser("afhsm fronts Run", (["--out"], {}, True))},
    }
    for what, bad_tree in planted.items():
        assert violations(bad_tree), what
    # and planted in the real tree: one bad command among the good ones is found
    found = violations({**tree, ("fronts", "analyse"): parser("afhsm fronts analyse", (["--csv"], {}, True))})
    assert found and all(v.startswith("fronts analyse: ") for v in found), found
    # the helper that declares outputs refuses a bad spelling at once
    with pytest.raises(ValueError, match="--out or --out-<what>"):
        _cli.output(argparse.ArgumentParser(), "--csv")


def test_help_lists_every_command_and_each_study_its_verbs(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for path in cli.leaves():
        assert re.search(rf"^  {re.escape(' '.join(path))}\s", text, re.M), path
    for study, verbs in cli.STUDIES.items():
        with pytest.raises(SystemExit) as exc:
            cli.main([study, "--help"])
        assert exc.value.code == 0
        text = capsys.readouterr().out
        for verb in verbs:
            assert re.search(rf"^  {re.escape(verb)}\s", text, re.M), (study, verb)


def test_every_module_serving_several_verbs_has_a_subparser_per_verb():
    for study, verbs in cli.STUDIES.items():
        for verb, (module, _) in verbs.items():
            if cli._shares_module(study, verb):
                ap = __import__(f"afhsm.{module}", fromlist=["cli_parser"]).cli_parser()
                sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
                mine = {v for v, (m, _) in verbs.items() if m == module}
                assert set(sub.choices) == mine, (study, module)


def test_the_renames_note_lists_every_command():
    """docs/cli-renames.md: a row per former command (old -> new), and every command of the scheme."""
    text = (ROOT / "docs" / "cli-renames.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| `afhsm ([^`]+)` \| `afhsm ([^`]+)` \|", text, re.M)
    old = {o.split(" --")[0] for o, _ in rows}
    new = {n.split(" --")[0] for _, n in rows}
    assert set(cli.RENAMED) <= old, sorted(set(cli.RENAMED) - old)
    assert {" ".join(p) for p in cli.leaves()} <= new, sorted({" ".join(p) for p in cli.leaves()} - new)
    for o, n in rows:
        o_cmd = o.split(" --")[0]
        if o_cmd in cli.RENAMED:
            assert n.split(" --")[0] == cli.RENAMED[o_cmd], (o, n)


def test_a_former_command_is_refused_with_its_new_name(capsys):
    for old, new in cli.RENAMED.items():
        with pytest.raises(SystemExit) as exc:
            cli.main(old.split())
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert f"renamed: afhsm {new}" in err, (old, err)


def test_the_renames_note_lists_module_moves_that_hold():
    """Each module now named in docs/cli-renames.md imports; each former one is gone, unless it is now
    the study's package (whose ``__init__`` imports nothing)."""
    import importlib.util

    text = (ROOT / "docs" / "cli-renames.md").read_text(encoding="utf-8")
    moves = re.findall(r"^\| `(afhsm[\w.]*)` \| `(afhsm[\w.]*)` \|$", text, re.M)
    assert len(moves) >= 60, len(moves)

    def found(name):
        try:
            return importlib.util.find_spec(name)
        except ModuleNotFoundError:
            return None

    for former, now in moves:
        assert found(now) is not None, now
        spec = found(former)
        assert spec is None or (spec.submodule_search_locations and now.startswith(former + ".")), former
