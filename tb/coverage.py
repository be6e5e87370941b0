"""Functional coverage declared by the testbench: named bins, sampled from the
vectors the DUT accepted and from the stall patterns the loop produced. The
last test prints it and fails on any empty bin."""

from __future__ import annotations

import numpy as np

from tanspace.model.metrics import BANDS, band_index, band_label
from tanspace.model.rom import ar_address
from tanspace.model.spec import Spec

STALLS = ("idle gap", "backpressure", "gap and backpressure")


class Coverage:
    def __init__(self, spec: Spec) -> None:
        self.spec = spec
        fi, r = spec.frac_bits, spec.rom_addr_bits
        # entries a W-bit |Ny| can address at all (every one when FI >= R)
        reach = np.arange(spec.rom_depth) % (1 << max(0, r - fi)) == 0
        self.groups: dict[str, dict[str, int]] = {
            "rom address": {str(a): 0 for a in np.flatnonzero(reach)},
            "|Ny| band": {band_label(lo, hi): 0 for lo, hi in BANDS},
            "sign (Nx, Ny, Nz)": {f"{x}{y}{z}": 0 for x in "+-" for y in "+-" for z in "+-"},
            "stall pattern": dict.fromkeys(STALLS, 0),
        }

    def sample_rows(self, rows_q: np.ndarray) -> None:
        """Sample accepted input rows (sQ1.FI ``Ax Ay Az Nx Ny Nz``)."""
        if len(rows_q) == 0:
            return
        n = rows_q[:, 3:6]
        addr = np.bincount(ar_address(n[:, 1], self.spec), minlength=self.spec.rom_depth)
        for key in self.groups["rom address"]:
            self.groups["rom address"][key] += int(addr[int(key)])
        bands = np.bincount(band_index(n[:, 1] * self.spec.lsb), minlength=len(BANDS))
        for (lo, hi), count in zip(BANDS, bands, strict=True):
            self.groups["|Ny| band"][band_label(lo, hi)] += int(count)
        signs = ((n < 0) * np.array([4, 2, 1])).sum(1)
        counts = np.bincount(signs, minlength=8)
        for code, count in enumerate(counts):
            key = "".join("-" if code & bit else "+" for bit in (4, 2, 1))
            self.groups["sign (Nx, Ny, Nz)"][key] += int(count)

    def sample_stalls(self, patterns: dict[str, int]) -> None:
        for key, count in patterns.items():
            self.groups["stall pattern"][key] += count

    def empty(self) -> list[str]:
        return [f"{g}: {b}" for g, bins in self.groups.items() for b, c in bins.items() if c == 0]

    def report(self) -> str:
        lines = ["functional coverage:"]
        for g, bins in self.groups.items():
            hit = sum(1 for c in bins.values() if c)
            if g == "rom address":
                counts = np.array(list(bins.values()))
                lines.append(f"  {g}: {hit}/{len(bins)} bins hit (min {counts.min()}, max {counts.max()} per bin)")
            else:
                body = ", ".join(f"{b}={c}" for b, c in bins.items())
                lines.append(f"  {g}: {hit}/{len(bins)} bins hit ({body})")
        return "\n".join(lines)


def check_groups(log, groups: dict[str, dict[str, int]]) -> None:
    """Log every coverage group and fail on an empty bin (the TBN and robust benches)."""
    lines, empty = ["functional coverage:"], []
    for group, bins in groups.items():
        hit = sum(1 for c in bins.values() if c)
        empty += [f"{group}: {b}" for b, c in bins.items() if c == 0]
        detail = "" if len(bins) > 16 else " (" + ", ".join(f"{b}={c}" for b, c in bins.items()) + ")"
        lines.append(f"  {group}: {hit}/{len(bins)} bins hit{detail}")
    log.info("\n".join(lines))
    assert not empty, f"{len(empty)} empty coverage bins: {empty[:8]}"
