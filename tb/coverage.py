"""Functional coverage, one API for every bench, on cocotb-coverage: named groups of
named bins (each group a ``CoverPoint``), sampled from the vectors a DUT accepted and
the stall patterns its loop produced. At its last test the bench exports its
coverage database to ``funcov.xml`` in its build folder (after every test, in a run of
selected tests), with ``funcov.json`` beside it (the family, the build, the groups'
labels); the regression merges the XML files
of one family across builds and simulators with cocotb-coverage's ``merge_coverage``
(tanspace.sim.coverage.merge_functional, run at the end of every pytest session by
conftest.py) and fails on a bin no build hit. ``make cov`` prints them beside
Verilator's code coverage."""

from __future__ import annotations

import json
import os
import re
from collections import Counter
from collections.abc import Iterable
from pathlib import Path

from cocotb_coverage.coverage import CoverPoint, coverage_db

from tanspace.sim.build import FUNCOV, FUNCOV_XML
from tanspace.sim.coverage import report

STALLS = ("idle gap", "backpressure", "gap and backpressure")


def ident(label: str) -> str:
    """A label as an XML element name (cocotb-coverage names its hierarchy by them)."""
    return re.sub(r"\W+", "_", label).strip("_") or "group"


class Coverage:
    """Groups of bins, each a cocotb-coverage CoverPoint ``<family>.<group>``; every
    bench has the stall-pattern group."""

    def __init__(self, family: str, groups: dict[str, Iterable[str]]) -> None:
        self.family = family
        self.bins = {g: list(bins) for g, bins in groups.items()}
        self.bins["stall pattern"] = list(STALLS)
        self.names = {g: f"{ident(family)}.{ident(g)}" for g in self.bins}
        self._declared = {g: set(bins) for g, bins in self.bins.items()}
        self._pending: dict[str, Counter[str]] = {g: Counter() for g in self.bins}
        for group, bins in self.bins.items():
            CoverPoint(self.names[group], xf=lambda key: key, bins=bins)

    @property
    def groups(self) -> dict[str, dict[str, int]]:
        """Each group's bins and their hits, as the database holds them."""
        self._flush()
        return {g: dict(coverage_db[self.names[g]].detailed_coverage) for g in self.bins}

    def add(self, group: str, key: str, count: int = 1) -> None:
        """Count ``count`` samples in ``group``'s bin ``key`` (which must be declared)."""
        if key not in self._declared[group]:
            raise KeyError(f"coverage group {group!r} has no bin {key!r}")
        if count < 0:
            raise ValueError(f"coverage group {group!r}, bin {key!r}: a count of {count} samples")
        self._pending[group][key] += int(count)

    def _flush(self) -> None:
        """Put the counted samples into cocotb-coverage's database, as sampling each would.

        cocotb-coverage 2.0 (pinned) matches a sample against a point's bins in turn and
        sums the point's coverage twice per sample: a 2,048-bin table's sweep was most of
        a bench's Python time. Here each bin's count is added to the point's hits at once
        and the coverage it gained is passed up the tree, as its sampling does; the points
        count a bin covered at one hit (at_least=1) and carry no callbacks.
        tests/test_coverage.py holds the database this leaves equal to one sampled."""
        for group, counts in self._pending.items():
            if not counts:
                continue
            point = coverage_db[self.names[group]]
            before = point.coverage
            hits = point.detailed_coverage
            for key, n in counts.items():
                hits[key] += n
            point._parent._update_coverage(point.coverage - before)
            counts.clear()

    def add_counts(self, group: str, counts: dict[str, int]) -> None:
        for key, count in counts.items():
            self.add(group, key, count)

    def sample_stalls(self, patterns: dict[str, int]) -> None:
        self.add_counts("stall pattern", patterns)

    def empty(self) -> list[str]:
        return [f"{g}: {b}" for g, bins in self.groups.items() for b, c in bins.items() if c == 0]

    def report(self) -> str:
        return report(self.groups)

    def save(self, last: bool = False) -> Path | None:
        """Export the database to ``funcov.xml`` in the folder run_testbench names
        (``TS_FUNCOV_DIR``: the build folder, or its PARTIAL sub-folder for a run of one
        selected test), and ``funcov.json`` beside it: the family, the build and the
        groups' labels. A run of every test exports once, at its ``last`` test (which
        holds every test's samples; an export of a 2,048-bin database is 40 ms, and the
        benches asked for one after each of their 17 tests); a run of selected tests
        exports after each."""
        folder = os.environ.get("TS_FUNCOV_DIR")
        if not folder:
            return None
        self._flush()
        if os.environ.get("TS_COMPLETE", "1") == "1" and not last:
            return None
        xml = Path(folder) / FUNCOV_XML
        tmp = xml.with_name(f".{xml.name}.tmp")
        coverage_db.export_to_xml(filename=str(tmp))
        tmp.replace(xml)
        meta = {k: os.environ.get(f"TS_{k.upper()}", "") for k in ("variant", "sim", "spec")}
        complete = os.environ.get("TS_COMPLETE", "1") == "1"
        text = json.dumps(
            {"family": self.family, **meta, "complete": complete, "groups": self.names, "bins": self.bins}, indent=1
        )
        path = Path(folder) / FUNCOV
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text)
        tmp.replace(path)
        return path
