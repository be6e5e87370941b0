"""Test bodies every datapath shares: stall patterns, reset in mid-stream,
idle inputs driven with X, Z or noise. Each test module wraps them with
``@cocotb.test`` and passes its own stimulus and its own ``finish`` (which
checks the scoreboard and samples coverage)."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from tb.bench import VARIANT, Bench

Rows = Callable[[Bench, int], np.ndarray]
Finish = Callable[[Bench], None]


async def run_bench(bench: Bench, rows_q: np.ndarray, finish: Finish) -> None:
    """Send rows, wait for every output, then ``finish`` (fails on any mismatch or loss)."""
    bench.submit(rows_q)
    t0 = time.perf_counter()
    await bench.loop.run()
    rate = bench.driver.accepted / max(time.perf_counter() - t0, 1e-9)
    bench.dut._log.info("%s; %.0f vectors/s", bench.summary(), rate)
    finish(bench)


async def stall_patterns(dut, rows: Rows, finish: Finish, gap: float, bp: float) -> None:
    """Idle gaps, backpressure, both; at (0, 0) the measured throughput is checked."""
    bench = Bench(dut, f"stalls_gap{gap}_bp{bp}", gap=gap, backpressure=bp)
    await bench.start()
    m = 600 if max(gap, bp) < 0.9 else 150
    await run_bench(bench, rows(bench, m), finish)
    if (gap, bp) == (0.0, 0.0):
        per = bench.loop.cycles / max(bench.driver.accepted, 1)
        dut._log.info("%s: %.2f cycles per vector at full rate", VARIANT.name, per)
        assert per < VARIANT.cycles_per_vector + 0.2


async def reset_midstream(dut, rows: Rows, finish: Finish) -> None:
    """Reset with vectors in flight, then correct operation: what was in flight is
    flushed (and counted), everything sent afterwards comes out right."""
    bench = Bench(dut, "reset_midstream", gap=0.1, backpressure=0.3)
    await bench.start()
    bench.submit(rows(bench, 400))
    await bench.loop.run(cycles=150 * VARIANT.cycles_per_vector)
    in_flight = len(bench.board.expected)
    await bench.loop.reset(cycles=2)
    flushed = bench.board.flushed_by_reset
    assert flushed == in_flight
    capacity = int(dut.u_shell.CAP.value)  # the shell's credit: what the core may hold
    assert flushed <= capacity, f"{flushed} vectors in flight: more than the core's capacity ({capacity})"
    await bench.loop.run()
    dut._log.info("reset flushed %d in-flight vectors", flushed)
    finish(bench)
    assert bench.board.matched > 0


async def idle_inputs(dut, rows: Rows, finish: Finish, idle: str) -> None:
    """X, Z or noise on in_data while in_valid is low never reaches an output:
    outputs stay resolvable every cycle and every result is right."""
    bench = Bench(dut, f"idle_{idle}", gap=0.6, backpressure=0.2, idle=idle)
    await bench.start()
    await run_bench(bench, rows(bench, 300), finish)
