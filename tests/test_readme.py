"""The README's generated blocks are what `make docs` would write now: the bounds and
the cycle tables from the code, the report block from the committed report data
(docs/report/data.json). A change that moves them cannot leave the README stale."""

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
