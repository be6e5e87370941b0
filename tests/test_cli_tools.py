"""Every `tanspace` verb is a row of tanspace.verbs.VERBS: a module with its options
and its run. Each verb reaches its run, every option of every verb has help, the
Makefile runs verbs, not modules, and a bad option is one line and exit 2."""

import importlib
import os
import re
import subprocess
from pathlib import Path

import pytest

from tanspace.cli import build_parser, main
from tanspace.verbs import VERBS

ROOT = Path(__file__).resolve().parents[1]
#: what a make above this session hands its children: a shard's `make test SPLITS=2 GROUP=1`
#: would give the make runs below its command-line variables, which they then refuse; make
#: passes them both in MAKEFLAGS and as variables of the recipe's environment
_MAKE_ENV = ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "MAKEOVERRIDES", "SPLITS", "GROUP")


def _make(*args: str, check: bool = False) -> subprocess.CompletedProcess:
    """``make ARGS`` in the repository, as a user types it (no make's variables above it)."""
    env = {k: v for k, v in os.environ.items() if k not in _MAKE_ENV}
    return subprocess.run(["make", *args], cwd=ROOT, capture_output=True, text=True, check=check, env=env)


@pytest.mark.parametrize("verb", VERBS, ids=lambda v: v.name)
def test_each_verb_is_a_module_with_its_options_and_its_run(verb):
    mod = importlib.import_module(verb.module)
    assert callable(mod.add_arguments) and callable(mod.run), verb.module
    assert verb.help
    # the command line's parser runs that module's run: an option added to the module reaches it
    parsers = build_parser().get_default("verb_parsers")
    assert parsers[verb.name].get_default("func") is mod.run


def test_every_verb_that_names_a_make_target_is_run_by_it():
    recipes = {}
    target = None
    for line in (ROOT / "Makefile").read_text().splitlines():
        if m := re.match(r"([\w-]+):", line):
            target = m.group(1)
        elif line.startswith("\t"):
            recipes.setdefault(target, []).append(line)
    for verb in (v for v in VERBS if v.make):
        lines = recipes.get(verb.make, [])
        assert any(f"tanspace.cli {verb.name}" in ln for ln in lines), f"make {verb.make} does not run {verb.name}"


def test_the_makefile_runs_verbs_not_modules():
    recipes = [ln for ln in (ROOT / "Makefile").read_text().splitlines() if ln.startswith("\t")]
    modules = {m for ln in recipes for m in re.findall(r"-m (tanspace\.[\w.]+)", ln)}
    assert modules <= {"tanspace.cli", "tanspace.sim.generated"}, modules


def test_a_verbs_options_go_to_its_tool(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["lint", "--bogus"])
    assert stop.value.code == 2
    assert "tanspace lint: error: unrecognized arguments: --bogus" in capsys.readouterr().err


def test_coverage_merge_of_nothing_is_one_line(tmp_path, capsys):
    assert main(["coverage-merge", str(tmp_path / "none")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"coverage: error: {tmp_path / 'none'}: no such folder"], err
    (tmp_path / "empty").mkdir()
    assert main(["coverage-merge", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no funcov.json under" in err[0], err


# make's variables and the verb options they stand for
_MAKE_VARS = {"VARIANT": ("--variant", "pipe"), "SPEC": ("--spec", "narrow"), "SEED": ("--seed", "3")}


def _targets_and_verbs():
    """(target, verb) for every Makefile recipe that runs a `tanspace` verb."""
    target, found = None, []
    for line in (ROOT / "Makefile").read_text().splitlines():
        if m := re.match(r"([\w-]+):", line):
            target = m.group(1)
        elif line.startswith("\t") and (m := re.search(r"-m tanspace\.cli (\w[\w-]*)", line)):
            found.append((target, m.group(1)))
    return found


@pytest.mark.parametrize("target, verb", _targets_and_verbs())
def test_make_passes_every_variable_its_verb_takes(target, verb, capsys):
    """`make gate SPEC=narrow` must not run the default format: each make variable whose
    option the verb has reaches its command line (or its environment, for sim and cov)."""
    try:
        main([verb, "--help"])
    except SystemExit:
        pass  # argparse's --help
    options = set(re.findall(r"--[\w-]+", capsys.readouterr().out))
    wanted = {var: opt for var, opt in _MAKE_VARS.items() if opt[0] in options}
    for var, (_opt, value) in _MAKE_VARS.items():
        if var not in wanted:  # refused, not ignored
            refused = _make("-n", target, f"{var}={value}")
            assert refused.returncode == 2 and f"{var}={value} is not used here" in refused.stderr, refused.stderr
    if not wanted:
        return  # a verb that takes none of them: each was refused above
    args = [f"{var}={value}" for var, (_opt, value) in wanted.items()]
    out = _make("-n", target, *args, check=True).stdout
    line = next(ln for ln in out.splitlines() if f"tanspace.cli {verb}" in ln)
    for var, (opt, value) in wanted.items():
        assert f"{opt} {value}" in line or f"{var}={value}" in line, f"make {target} {var}={value}: {line}"


def test_the_help_lists_every_exit_code(capsys):
    from tanspace import exits

    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    codes = {v for k, v in vars(exits).items() if k.isupper() and isinstance(v, int)}
    listed = {int(m) for m in re.findall(r"^  (\d+) ", out.split("exit codes:")[1], re.M)}
    assert listed == codes, (listed, codes)


def test_every_option_of_every_verb_says_what_it_is():
    import argparse

    from tanspace.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert set(sub.choices) == {v.name for v in VERBS}
    silent = [
        f"{verb} {action.option_strings[0] if action.option_strings else action.dest}"
        for verb, parser in sub.choices.items()
        for action in parser._actions
        if not isinstance(action, argparse._HelpAction) and not action.help
    ]
    assert not silent, silent


@pytest.mark.parametrize("var", ["SPEC=narrow", "VARIANT=tbn", "SEED=3"])
def test_make_render_refuses_a_variable_it_would_ignore(var):
    out = _make("-n", "render", var)
    assert out.returncode == 2 and f"make render: {var} is not used here" in out.stderr, out.stderr
    assert "tanspace render --variant V --spec S" in out.stderr


@pytest.mark.parametrize("split", [("SPLITS=2",), ("GROUP=1",), ("SPLITS=2", "GROUP=3"), ("SPLITS=x", "GROUP=1")])
def test_make_test_refuses_a_shard_it_cannot_run(split):
    """GROUP without SPLITS would run the whole regression as if it were a shard, and
    SPLITS without GROUP would reach pytest as a usage error naming neither: one line
    first, before the lint or any test runs."""
    out = _make("-n", "test", *split)
    assert out.returncode == 2 and "expected both, whole numbers with 1 <= GROUP <= SPLITS" in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and not out.stdout


def test_make_test_runs_a_shard_it_is_given():
    out = _make("-n", "test", "SPLITS=2", "GROUP=2", check=True)
    assert "--splits 2 --group 2" in out.stdout
