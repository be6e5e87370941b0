"""A plain progress bar on stderr, shown only once a run has taken a few seconds."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, label: str, total: float, after_s: float = 2.0, stream=sys.stderr) -> None:
        self.label, self.total, self.after_s, self.stream = label, max(total, 1e-9), after_s, stream
        self.start = time.perf_counter()
        self.done = 0.0
        self.shown = False

    def advance(self, amount: float, what: str = "") -> None:
        self.done = min(self.total, self.done + amount)
        elapsed = time.perf_counter() - self.start
        if elapsed < self.after_s and self.done < self.total:
            return
        if not self.shown and self.done >= self.total and elapsed < self.after_s:
            return  # finished quickly: no bar at all
        self.shown = True
        frac = self.done / self.total
        bar = "#" * int(30 * frac)
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        self.stream.write(
            f"\r{self.label} [{bar:<30s}] {100 * frac:5.1f}% {elapsed:6.1f} s (eta {eta:5.1f} s) {what[:30]:<30s}"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
