"""Functional coverage, one API for every bench, on cocotb-coverage: named groups of
named bins (each group a ``CoverPoint``), sampled from the vectors a DUT accepted and
the stall patterns its loop produced. After every test the bench exports its
coverage database to ``funcov.xml`` in its build folder, with ``funcov.json`` beside
it (the family, the build, the groups' labels); the regression merges the XML files
of one family across builds and simulators with cocotb-coverage's ``merge_coverage``
(tanspace.sim.coverage.merge_functional, run at the end of every pytest session by
conftest.py) and fails on a bin no build hit. ``make cov`` prints them beside
Verilator's code coverage."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable
from pathlib import Path

from cocotb_coverage.coverage import CoverPoint, coverage_db, coverage_section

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
        self._sample = {}
        for group, bins in self.bins.items():
            point = CoverPoint(self.names[group], xf=lambda key: key, bins=bins)
            self._sample[group] = coverage_section(point)(lambda key: None)

    @property
    def groups(self) -> dict[str, dict[str, int]]:
        """Each group's bins and their hits, as the database holds them."""
        return {g: dict(coverage_db[self.names[g]].detailed_coverage) for g in self.bins}

    def add(self, group: str, key: str, count: int = 1) -> None:
        """Count ``count`` samples in ``group``'s bin ``key`` (which must be declared)."""
        if key not in self.bins[group]:
            raise KeyError(f"coverage group {group!r} has no bin {key!r}")
        sample = self._sample[group]
        for _ in range(int(count)):
            sample(key)

    def add_counts(self, group: str, counts: dict[str, int]) -> None:
        for key, count in counts.items():
            self.add(group, key, count)

    def sample_stalls(self, patterns: dict[str, int]) -> None:
        self.add_counts("stall pattern", patterns)

    def empty(self) -> list[str]:
        return [f"{g}: {b}" for g, bins in self.groups.items() for b, c in bins.items() if c == 0]

    def report(self) -> str:
        return report(self.groups)

    def save(self) -> Path | None:
        """Export the database to ``funcov.xml`` in the build folder (``TS_BUILD``), and
        ``funcov.json`` beside it: the family, the build and the groups' labels."""
        folder = os.environ.get("TS_BUILD")
        if not folder:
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
