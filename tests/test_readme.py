"""The README is true: its generated blocks are what `make docs` would write now (the
bounds and the cycle tables from the code, the report block from the committed report
data, docs/report/data.json), and every repository path it, docs/ or a source names
exists. A change that moves them cannot leave the README stale."""

import re

import pytest

from tanspace.report.data import ReportData
from tanspace.report.docs import ROOT, bounds_block, cycles_block, read_block, report_summary

README = (ROOT / "README.md").read_text()


@pytest.mark.parametrize("name, fresh", [("bounds", bounds_block), ("cycles", cycles_block)])
def test_code_blocks_are_fresh(name, fresh):
    assert read_block(README, name).rstrip() == fresh().rstrip(), f"README {name} block is stale: run make docs"


def test_report_block_is_the_committed_datas():
    data = ReportData.load(ROOT / "docs" / "report" / "data.json")
    assert read_block(README, "report").rstrip() == report_summary(data).rstrip(), "run make docs"


# the folders a text may name a path under; build/ and renders/ are made by runs
_SOURCE_DIRS = ("hdl", "model", "tanspace", "tb", "tests", "bench", "formal", "scripts", "docs", ".ci")
_DIRS_RE = "|".join(map(re.escape, _SOURCE_DIRS))
_PATH = re.compile(r"(?<![\w./~-])((?:" + _DIRS_RE + r")/[\w./-]*[\w/])(?![\w<*{$])")
_TEXT_SUFFIXES = {".md", ".py", ".v", ".vh", ".sh", ".toml", ".cpp", ".vlt", ".sby"}


def _texts():
    yield ROOT / "README.md"
    yield ROOT / "Makefile"
    for top in _SOURCE_DIRS:
        for path in sorted((ROOT / top).rglob("*")):
            if (
                path.is_file()
                and (path.suffix in _TEXT_SUFFIXES or path.name == "run")
                and "__pycache__" not in path.parts
            ):
                yield path


def test_named_paths_exist():
    """Every repository path the README, docs/ and the sources name exists (a path
    with a placeholder, ``tb/test_<name>.py``, is a pattern and passes)."""
    missing = []
    for path in _texts():
        text = path.read_text(errors="replace")
        for m in _PATH.finditer(text):
            named = m.group(1).rstrip(".")
            if not (ROOT / named).exists():
                missing.append(f"{path.relative_to(ROOT)}:{text.count(chr(10), 0, m.start()) + 1}: {named}")
    assert not missing, "named but not in the repository:\n" + "\n".join(missing)
