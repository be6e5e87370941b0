"""Where the time goes: the tools record the wall seconds of each build, simulation,
synthesis and proof they run (one JSON line each, in ``build/timing/<pid>.jsonl``), and
``make test`` (the pytest session's end, conftest.py) and ``make sim`` print them summed
per kind of work and simulator.

A record is ``{"t": time.time() at its end, "work": "cocotb" | "batch" | "gate" |
"synth" | "formal" | "toolchain" | ..., "tool": "icarus" | "verilator" | "yosys" |
"nextpnr" | "sby" | "yowasp" (a tool's first-use compile), "phase": "build" | "run",
"s": seconds, "what": the design, build folder or tool}``. Records of every process of a
session (the xdist workers included) land in one folder, each process in its own file, so no
write races another; a session sums those written since it started.
"""

from __future__ import annotations

import json
import os
import time
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from tanspace.sim.generated import BUILD

TIMING = BUILD / "timing"


def record(work: str, tool: str, phase: str, seconds: float, what: str = "") -> None:
    """One record of ``seconds`` of ``work`` by ``tool`` in ``phase`` on ``what`` (a design
    and format, a build folder's name); never raises: the figures are a report, not a result."""
    try:
        TIMING.mkdir(parents=True, exist_ok=True)
        rec = {"t": time.time(), "work": work, "tool": tool, "phase": phase, "s": round(seconds, 3), "what": what}
        line = json.dumps(rec)
        with open(TIMING / f"{os.getpid()}.jsonl", "a") as f:
            f.write(line + "\n")
    except OSError:
        pass


@contextmanager
def timed(work: str, tool: str, phase: str, what: str = "") -> Iterator[None]:
    """Record the wall seconds of the ``with`` body, whether it ends well or not."""
    t0 = time.perf_counter()
    try:
        yield
    finally:
        record(work, tool, phase, time.perf_counter() - t0, what)


def records(since: float, folder: Path | None = None) -> list[dict]:
    """Every record written at or after ``since`` (a time.time())."""
    out = []
    for path in sorted((folder or TIMING).glob("*.jsonl")):
        if path.stat().st_mtime < since:
            continue
        for line in path.read_text().splitlines():
            try:
                rec = json.loads(line)
            except ValueError:
                continue  # a line cut short by a killed process
            if rec.get("t", 0) >= since:
                out.append(rec)
    return out


def table(
    recs: list[dict], wall: float | None = None, workers: int = 1, slowest: int = 8, in_tests: float | None = None
) -> str:
    """The records summed per (work, tool): how many, build and run seconds, a row of
    totals; with ``wall`` (the session's seconds) and ``workers`` (its processes), the
    seconds no record covers; with ``in_tests`` too (the seconds the workers spent in
    tests, set-up and teardown included), those split into the tests' own (the models'
    tests, Python's work) and the workers' time between tests (starting, collecting,
    waiting for the last test at the end); then the ``slowest`` single runs, each named by
    what it built, simulated or synthesised."""
    sums: dict[tuple[str, str], dict[str, float]] = defaultdict(lambda: {"n": 0, "build": 0.0, "run": 0.0})
    for r in recs:
        cell = sums[(r["work"], r["tool"])]
        cell["n"] += 1
        cell[r["phase"] if r["phase"] in ("build", "run") else "run"] += r["s"]
    lines = ["| work | tool | runs | build s | run s | total s |", "|---|---|---|---|---|---|"]
    total = 0.0
    for (work, tool), c in sorted(sums.items(), key=lambda kv: -(kv[1]["build"] + kv[1]["run"])):
        both = c["build"] + c["run"]
        total += both
        lines.append(f"| {work} | {tool} | {c['n']} | {c['build']:.0f} | {c['run']:.0f} | {both:.0f} |")
    lines.append(f"| all recorded | | {len(recs)} | | | {total:.0f} |")
    if wall is not None:
        procs = f"{workers} process{'es' if workers > 1 else ''} x {wall:.0f} s wall"
        if in_tests is None:
            other = max(wall * workers - total, 0.0)
            lines.append(f"| the rest of {procs}: collection, model tests, Python | | | | | {other:.0f} |")
        else:
            own = max(in_tests - total, 0.0)
            between = max(wall * workers - max(in_tests, total), 0.0)
            lines.append(f"| the rest of the {in_tests:.0f} s in tests: model tests, Python | | | | | {own:.0f} |")
            lines.append(f"| the rest of {procs}: between tests (start, collection, the end) | | | | | {between:.0f} |")
    top = sorted(recs, key=lambda r: -r["s"])[:slowest]
    if top:
        lines.append("")
        lines.append(f"the {len(top)} slowest runs: " + "; ".join(_one(r) for r in top))
    return "\n".join(lines)


def _one(rec: dict) -> str:
    """``12.3 s gate verilator build of robust (w16_r10mid)``: one record, named."""
    what = f" of {rec['what']}" if rec.get("what") else ""
    return f"{rec['s']:.1f} s {rec['work']} {rec['tool']} {rec['phase']}{what}"
