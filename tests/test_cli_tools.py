"""Every make target's tool behind a `tanspace` verb: each verb reaches its tool's
entry point, the verb's options go to the tool's own parser, and a bad option is
one line and exit 2."""

import importlib
import re
from pathlib import Path

import pytest

from tanspace.cli import TOOLS, main

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("verb", list(TOOLS))
def test_each_verb_reaches_its_tool(verb):
    module, entry, what = TOOLS[verb]
    assert callable(getattr(importlib.import_module(module), entry)), f"{verb}: {module}.{entry}"
    assert what


def test_the_makefile_runs_verbs_not_modules():
    recipes = [ln for ln in (ROOT / "Makefile").read_text().splitlines() if ln.startswith("\t")]
    modules = {m for ln in recipes for m in re.findall(r"-m (tanspace\.[\w.]+)", ln)}
    assert modules <= {"tanspace.cli", "tanspace.sim.generated"}, modules


def test_a_verbs_options_go_to_its_tool(capsys):
    assert main(["lint", "--bogus"]) == 2
    assert "lint: error: no options expected, got --bogus" in capsys.readouterr().err


def test_coverage_merge_of_nothing_is_one_line(tmp_path, capsys):
    assert main(["coverage-merge", str(tmp_path / "none")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "none" in err[0], err
