"""The README and docs/ are true: their generated blocks are what `make docs` would write
now (the bounds, the cycle tables and the verbs from the code, the headline from the
committed report data, docs/report/data.json), every repository path they or a source
name exists, the README is a front page and no page repeats another. A change that moves
them cannot leave the docs stale."""

import re
from pathlib import Path

import pytest

from tanspace.report.data import ReportData
from tanspace.report.docs import PAGES, ROOT, bounds_block, cycles_block, headline_block, read_block, verbs_block

README = (ROOT / "README.md").read_text()


@pytest.mark.parametrize("name, fresh", [("bounds", bounds_block), ("cycles", cycles_block), ("verbs", verbs_block)])
def test_code_blocks_are_fresh(name, fresh):
    page = PAGES[name]
    text = (ROOT / page).read_text()
    assert read_block(text, name, page).rstrip() == fresh().rstrip(), f"{page}: {name} block is stale: run make docs"


def test_headline_block_is_the_committed_datas():
    data = ReportData.load(ROOT / "docs" / "report" / "data.json")
    assert read_block(README, "headline").rstrip() == headline_block(data).rstrip(), "run make docs"


def test_every_block_is_on_the_page_that_owns_it():
    """A block is written into one page: a block name on another page would be left stale."""
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        page = path.relative_to(ROOT).as_posix()
        for name in re.findall(r"^<!-- ([\w-]+):begin -->$", path.read_text(), re.M):
            assert PAGES.get(name) == page, f"{page} holds block {name!r}; make docs writes it into {PAGES.get(name)}"


def test_the_readme_is_a_front_page():
    """Under 200 lines, the results within the first screen, every docs page linked."""
    lines = README.splitlines()
    assert len(lines) < 200, len(lines)
    first_screen = "\n".join(lines[:60])
    assert "<!-- headline:begin -->" in first_screen and "## Quick start" in first_screen
    pages = {p.name for p in (ROOT / "docs").glob("*.md")}
    linked = set(re.findall(r"\(docs/([\w.-]+\.md)\)", README))
    assert pages <= linked, f"docs pages the README does not link: {sorted(pages - linked)}"
    assert all((ROOT / "docs" / name).exists() for name in linked), linked


def _paragraphs(path: Path) -> list[str]:
    text = re.sub(r"<!-- ([\w-]+):begin -->.*?<!-- \1:end -->", "", path.read_text(), flags=re.S)
    return [" ".join(p.split()) for p in re.split(r"\n\s*\n", text) if len(" ".join(p.split())) >= 160]


def test_no_page_repeats_another():
    """No paragraph of prose (160 characters or more, outside the generated blocks)
    stands on two pages, or twice on one; the report (docs/report.md) is generated whole."""
    seen: dict[str, str] = {}
    repeated = []
    pages = [ROOT / "README.md", *(p for p in sorted((ROOT / "docs").glob("*.md")) if p.name != "report.md")]
    for path in pages:
        for para in _paragraphs(path):
            where = path.relative_to(ROOT).as_posix()
            if para in seen:
                repeated.append(f"{where} repeats {seen[para]}: {para[:80]}...")
            seen.setdefault(para, where)
    assert not repeated, "\n".join(repeated)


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
