"""Progress on stderr, shown only once a run has taken a few seconds: a bar redrawn
in place on a terminal; plain lines (one every ``LINE_EVERY_S`` and one at the end)
when stderr is a file or a pipe, so logs hold no carriage returns."""

from __future__ import annotations

import sys
import time

LINE_EVERY_S = 10.0


class Progress:
    def __init__(self, label: str, total: float, after_s: float = 2.0, stream=None) -> None:
        stream = sys.stderr if stream is None else stream
        self.label, self.total, self.after_s, self.stream = label, max(total, 1e-9), after_s, stream
        self.start = time.perf_counter()
        self.done = 0.0
        self.shown = False
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.last_line = -LINE_EVERY_S

    def advance(self, amount: float, what: str = "") -> None:
        self.done = min(self.total, self.done + amount)
        elapsed = time.perf_counter() - self.start
        if elapsed < self.after_s and self.done < self.total:
            return
        if not self.shown and self.done >= self.total and elapsed < self.after_s:
            return  # finished quickly: no bar at all
        frac = self.done / self.total
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        if self.tty:
            bar = "#" * int(30 * frac)
            self.stream.write(
                f"\r{self.label} [{bar:<30s}] {100 * frac:5.1f}% {elapsed:6.1f} s (eta {eta:5.1f} s) {what[:30]:<30s}"
            )
        elif elapsed - self.last_line >= LINE_EVERY_S or self.done >= self.total:
            self.last_line = elapsed
            line = f"{self.label}: {100 * frac:.0f}%, {elapsed:.0f} s (eta {eta:.0f} s) {what[:30]}"
            self.stream.write(line.rstrip() + "\n")
        else:
            return
        self.shown = True
        self.stream.flush()

    def close(self) -> None:
        if self.shown and self.tty:
            self.stream.write("\n")
            self.stream.flush()
