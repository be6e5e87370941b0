"""The cocotb streaming path at full rate, timed: one falling-edge await per
cycle, every output checked against the model (bench/sim_speed.py runs it).

Vectors come from ``TS_SPEED_IN`` (.npy int64 rows); the rate goes to
``TS_SPEED_OUT`` as JSON."""

from __future__ import annotations

import json
import os
import time

import cocotb
import numpy as np

from tb.bench import Bench


@cocotb.test()
async def test_stream_speed(dut):
    rows = np.load(os.environ["TS_SPEED_IN"])
    bench = Bench(dut, "speed")
    await bench.start()
    bench.submit(rows)
    t0 = time.perf_counter()
    await bench.loop.run()
    seconds = time.perf_counter() - t0
    problems = bench.problems()
    assert not problems, problems[0]
    assert bench.board.matched == len(rows)
    rate = len(rows) / seconds
    dut._log.info("%d vectors in %.2f s: %.0f vectors/s (%d cycles)", len(rows), seconds, rate, bench.loop.cycles)
    with open(os.environ["TS_SPEED_OUT"], "w") as fh:
        json.dump({"vectors": len(rows), "seconds": seconds, "cycles": bench.loop.cycles}, fh)
