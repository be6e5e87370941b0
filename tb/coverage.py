"""Functional coverage, one API for every bench: named groups of named bins with hit
counts, sampled from the vectors a DUT accepted and the stall patterns its loop
produced. After every test the bench writes its bins to ``funcov.json`` in its build
folder; the regression merges those files across builds and simulators
(tanspace.sim.coverage.merge_functional, run at the end of every pytest session by
conftest.py) and fails on a bin no build hit. ``make cov`` prints them beside
Verilator's line and toggle coverage."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path

from tanspace.sim.coverage import FUNCOV, report

STALLS = ("idle gap", "backpressure", "gap and backpressure")


class Coverage:
    """Groups of bins; every bench has the stall-pattern group."""

    def __init__(self, family: str, groups: dict[str, Iterable[str]]) -> None:
        self.family = family
        self.groups: dict[str, dict[str, int]] = {g: dict.fromkeys(bins, 0) for g, bins in groups.items()}
        self.groups["stall pattern"] = dict.fromkeys(STALLS, 0)

    def add(self, group: str, key: str, count: int = 1) -> None:
        """Count ``count`` samples in ``group``'s bin ``key`` (which must be declared)."""
        bins = self.groups[group]
        if key not in bins:
            raise KeyError(f"coverage group {group!r} has no bin {key!r}")
        bins[key] += int(count)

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
        """Write the bins to ``funcov.json`` in the build folder (``TS_BUILD``)."""
        folder = os.environ.get("TS_BUILD")
        if not folder:
            return None
        path = Path(folder) / FUNCOV
        meta = {k: os.environ.get(f"TS_{k.upper()}", "") for k in ("variant", "sim", "spec")}
        complete = os.environ.get("TS_COMPLETE", "1") == "1"
        text = json.dumps({"family": self.family, **meta, "complete": complete, "groups": self.groups}, indent=1)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text)
        tmp.replace(path)
        return path
