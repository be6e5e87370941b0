"""Tests every datapath shares: stall patterns, reset in mid-stream, idle inputs
driven with X, Z or noise. A test module gets them as cocotb tests of its own from
:func:`stream_tests`, with its own stimulus and its own ``finish`` (which checks the
scoreboard and samples coverage); :func:`log_final` is the common last test's body."""

from __future__ import annotations

import time
from collections.abc import Callable

import cocotb
import numpy as np

from tanspace.model.metrics import summarize
from tanspace.model.spec import Spec
from tb.bench import SCALE, SPEC, VARIANT, Bench
from tb.coverage import Coverage

Rows = Callable[[Bench, int], np.ndarray]
Finish = Callable[[Bench], None]
Cases = Callable[[Spec, np.random.Generator], dict]  # (spec, rng) -> {case name: rows}


async def run_bench(bench: Bench, rows_q: np.ndarray, finish: Finish) -> None:
    """Send rows, wait for every output, then ``finish`` (fails on any mismatch or loss)."""
    bench.submit(rows_q)
    t0 = time.perf_counter()
    await bench.loop.run()
    rate = bench.driver.accepted / max(time.perf_counter() - t0, 1e-9)
    bench.dut._log.info("%s; %.0f vectors/s", bench.summary(), rate)
    finish(bench)


async def run_stimulus(
    dut, name: str, stimulus: Callable[[np.random.Generator], np.ndarray], finish: Finish, stalls: float = 0.1
) -> None:
    """A bench named ``name`` (idle gaps and backpressure at rate ``stalls``) fed the
    rows ``stimulus`` makes from the bench's seeded generator."""
    bench = Bench(dut, name, gap=stalls, backpressure=stalls)
    await bench.start()
    await run_bench(bench, stimulus(bench.np_rng), finish)


async def run_directed(dut, name: str, cases: Cases, finish: Finish) -> None:
    """The named directed cases (``cases(spec, rng)``: name -> rows), logged, every one
    sent with idle gaps and backpressure."""

    def stimulus(rng: np.random.Generator) -> np.ndarray:
        groups = cases(SPEC, rng)
        dut._log.info("directed cases: %s", ", ".join(f"{k} ({len(v)})" for k, v in groups.items()))
        return np.concatenate(list(groups.values()))

    await run_stimulus(dut, name, stimulus, finish, stalls=0.2)


async def stall_patterns(dut, rows: Rows, finish: Finish, gap: float, bp: float) -> None:
    """Idle gaps, backpressure, both; at (0, 0) the measured throughput is checked. On
    Icarus a third of the vectors but at full rate (tb.bench.SCALE): the full sets run on
    Verilator."""
    bench = Bench(dut, f"stalls_gap{gap}_bp{bp}", gap=gap, backpressure=bp)
    await bench.start()
    # full rate keeps its 600: the pipeline's fill is counted in its cycles per vector
    m = 600 if (gap, bp) == (0.0, 0.0) else max(round((600 if max(gap, bp) < 0.9 else 150) * SCALE), 100)
    await run_bench(bench, rows(bench, m), finish)
    if (gap, bp) == (0.0, 0.0):
        per = bench.loop.cycles / max(bench.driver.accepted, 1)
        dut._log.info("%s: %.2f cycles per vector at full rate", VARIANT.name, per)
        assert per < VARIANT.cycles_per_vector + 0.2


async def reset_midstream(dut, rows: Rows, finish: Finish, reset_cycles: int = 2) -> None:
    """Reset (``reset_cycles`` clock edges, out_ready low) with vectors in flight, then
    correct operation: what was in flight is flushed (and counted), nothing comes out
    of the reset (an output then is a phantom the scoreboard names), and everything
    sent afterwards comes out right. On Icarus half the vectors (tb.bench.SCALE)."""
    bench = Bench(dut, f"reset_midstream_{reset_cycles}", gap=0.1, backpressure=0.3)
    await bench.start()
    bench.submit(rows(bench, max(round(400 * SCALE), 200)))
    await bench.loop.run(cycles=150 * VARIANT.cycles_per_vector)
    in_flight = len(bench.board.expected)
    await bench.loop.reset(cycles=reset_cycles)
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
    outputs stay resolvable every cycle and every result is right. On Icarus half the
    vectors (tb.bench.SCALE): 150, hundreds of idle cycles."""
    bench = Bench(dut, f"idle_{idle}", gap=0.6, backpressure=0.2, idle=idle)
    await bench.start()
    await run_bench(bench, rows(bench, max(round(300 * SCALE), 150)), finish)


#: what in_data carries while in_valid is low, in the idle-input tests
IDLE_DRIVES = ["x", "z", "noise"]
#: (idle-gap rate, backpressure rate) of the stall-pattern tests
STALL_RATES = [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5), (0.9, 0.9)]


def stream_tests(
    module: str, rows: Rows, finish: Finish, final: Callable[[object], None], directed: tuple[str, Cases]
) -> dict[str, object]:
    """The shared tests as cocotb tests of ``module`` (its ``__name__``), for its
    ``globals().update(...)`` after its own tests: the unit's directed cases
    (``directed``: the bench's name and the cases), the stream tests, then
    ``test_coverage_and_float_error``, which checks a sphere set of its own (so it
    asserts the module's bound in any order) and runs ``final(dut)`` (the coverage and
    error report of everything the module's tests checked)."""

    async def test_directed(dut):
        """Every named hard case of the unit, with idle gaps and backpressure."""
        await run_directed(dut, *directed, finish)

    async def test_stall_patterns(dut, stalls):
        """Idle gaps, backpressure, both, at several rates; also the full-rate case."""
        await stall_patterns(dut, rows, finish, *stalls)

    async def test_reset_midstream(dut, reset_cycles):
        """Reset with vectors in flight (for one cycle, the README's minimum, and for
        two), the output stalled, then correct operation."""
        await reset_midstream(dut, rows, finish, reset_cycles)

    async def test_idle_inputs_ignored(dut, idle):
        """X, Z or noise on in_data while in_valid is low never reaches an output."""
        await idle_inputs(dut, rows, finish, idle)

    async def test_coverage_and_float_error(dut):
        """Its own sphere set, every output held to the module's float-error bound (its
        ``finish`` asserts it, whatever ran before); then this build's coverage and the
        error of every output the module's tests checked."""
        bench = Bench(dut, "final_sphere", gap=0.1, backpressure=0.1)
        await bench.start()
        m = max(round(500 * SCALE), 200)
        await run_bench(bench, rows(bench, m), finish)
        assert bench.board.matched == m, f"{bench.board.matched} of {m} outputs checked"
        final(dut)

    shared = (test_directed, test_stall_patterns, test_reset_midstream, test_idle_inputs_ignored)
    for fn in (*shared, test_coverage_and_float_error):
        # cocotb names a test by its function's module and name
        fn.__module__, fn.__qualname__ = module, fn.__name__
    return {
        "test_directed": cocotb.test()(test_directed),
        "test_stall_patterns": cocotb.test()(cocotb.parametrize(stalls=STALL_RATES)(test_stall_patterns)),
        "test_reset_midstream": cocotb.test()(cocotb.parametrize(reset_cycles=[1, 2])(test_reset_midstream)),
        "test_idle_inputs_ignored": cocotb.test()(cocotb.parametrize(idle=IDLE_DRIVES)(test_idle_inputs_ignored)),
        "test_coverage_and_float_error": cocotb.test()(test_coverage_and_float_error),
    }


def log_final(dut, coverage: Coverage, errors: list[np.ndarray], against: str) -> None:
    """The last test: this build's coverage (the regression fails on a bin no build
    hit) and the angle error (degrees) of every output checked, against ``against``."""
    coverage.save(last=True)
    dut._log.info(coverage.report())
    if not errors:
        dut._log.info("no outputs checked in this run (a single test selected): no error to report")
        return
    s = summarize(np.concatenate(errors))
    dut._log.info(
        "RTL (%s, %s) against %s: %d outputs, angle mean %.3g, p99.9 %.3g, max %.3g deg",
        VARIANT.name,
        SPEC.tag,
        against,
        s["n"],
        s["mean"],
        s["p999"],
        s["max"],
    )
