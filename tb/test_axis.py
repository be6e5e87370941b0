"""cocotb tests of every core through its AXI4-Stream face (hdl/ts_axis.v), driven and
read by cocotbext-axi (``AxiStreamSource``, ``AxiStreamSink``, ``AxiStreamMonitor`` and
their pause generators): every beat's tdata against the bit-exact model, lane by lane
with its sign extension; its tuser, tid and tdest those of the beat that went in; tlast
where the frame ended; no beat lost or added, in order. Then the pytest regression:
every core with the whole sideband, and one with none, on Icarus and Verilator.

Configuration (tanspace/sim/build.py sets it): ``TS_VARIANT``, ``TS_SPEC``, and
``TS_SIDEBAND``, the sideband the build carries (``user=2,last=1,id=3,dest=2``, or
``none``), which must be what the DUT's ports hold.
"""

from __future__ import annotations

import itertools
import os
from dataclasses import dataclass

import cocotb
import numpy as np
import pytest
from cocotb.clock import Clock
from cocotb.triggers import ClockCycles, ReadOnly, RisingEdge, with_timeout
from cocotbext.axi import AxiStreamBus, AxiStreamFrame, AxiStreamMonitor, AxiStreamSink, AxiStreamSource

from tanspace.registry import CORES, Sideband
from tanspace.sim.words import axis_components, axis_input_bytes, axis_output_bytes
from tb.bench import SCALE, SPEC, VARIANT, rng_for, shell_problems
from tb.coverage import Coverage
from tb.f9_stimulus import random_set as f9_set
from tb.robust_stimulus import random_set as robust_set
from tb.runner import run_regression
from tb.tbn_stimulus import random_set as tbn_set

CLOCK_NS = 10
#: the stimulus each testbench draws its random rows from
STIMULUS = {
    "tb.test_f9": (f9_set, "sphere"),
    "tb.test_tbn": (tbn_set, "frames"),
    "tb.test_robust": (robust_set, "pole"),
}
#: the sideband signals, in the order of the sideband word from its low end
SIGNALS = ("tlast", "tuser", "tid", "tdest")


SIDEBAND = Sideband.parse(os.environ.get("TS_SIDEBAND", "none"))
#: the bits of each sideband signal the build carries (0: absent)
WIDTHS = {"tlast": int(SIDEBAND.last), "tuser": SIDEBAND.user, "tid": SIDEBAND.id, "tdest": SIDEBAND.dest}

COVERAGE = Coverage(
    "axis",
    {
        "beat": ["only beat of its frame", "first of several", "inside a frame", "last of several"],
    },
)


@dataclass
class Sent:
    """What went in, per beat: tdata bytes (M, bytes), each sideband signal's value (M,)
    and the frames' lengths, in order."""

    data: np.ndarray
    side: dict[str, np.ndarray]
    frames: list[int]


def check_dut(dut) -> None:
    """The DUT is the registry's core with this build's sideband: tdata widths, the
    sideband ports, the II, the shell's capacity."""
    problems = []
    want = {"s_axis_tdata": VARIANT.axis_in_width(SPEC), "m_axis_tdata": VARIANT.axis_out_width(SPEC)}
    for sig in SIGNALS[1:]:
        want[f"s_axis_{sig}"] = want[f"m_axis_{sig}"] = max(WIDTHS[sig], 1)
    for name, bits in want.items():
        got = len(getattr(dut, name))
        if got != bits:
            problems.append(f"{name} is {got} bits; the registry's {VARIANT.name} with {SIDEBAND} has {bits}")
    shell = dut.g_core.u_core.u_shell
    # the core's input width as its shell takes it (a parameter: only those are public on Verilator)
    problems += shell_problems(shell, int(shell.IN_W.value), VARIANT.in_width(SPEC), SIDEBAND.width)
    assert not problems, f"not the DUT the bench was told ({VARIANT.name}): " + "; ".join(problems)


def bus(dut, prefix: str) -> AxiStreamBus:
    """The stream's signals, without the sideband ports this build leaves absent (their
    one-bit stand-ins are not the stream's)."""
    b = AxiStreamBus.from_prefix(dut, prefix)
    for sig in SIGNALS:
        if not WIDTHS[sig] and hasattr(b, sig):
            delattr(b, sig)
            b._signals.pop(sig, None)
    return b


def pauses(rng: np.random.Generator, rate: float):
    """A pause generator: True (pause this cycle) with probability ``rate``, in bursts."""
    while True:
        burst = int(rng.integers(1, 6))
        yield from itertools.repeat(bool(rng.random() < rate), burst)


def stimulus(m: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, Sent]:
    """``m`` random rows of the core's stimulus, their tdata beats, the model's output
    beats, and the sideband and frames to send with them (frames of 1 to 40 beats)."""
    make, name = STIMULUS[VARIANT.testbench]
    rows = make(name, m, SPEC, rng)
    vectors = VARIANT.vectors_from_rows(rows, SPEC)
    data = axis_input_bytes(vectors, VARIANT, SPEC)
    # the lanes' padding above W is ignored: send noise there
    lane = VARIANT.axis_lane(SPEC)
    if lane > SPEC.width:
        pad = np.zeros(data.shape[1], dtype=np.uint8)
        for k in range(VARIANT.components):
            top = k * lane + lane
            for bit in range(k * lane + SPEC.width, top):
                pad[bit // 8] |= 1 << (bit % 8)
        data = data ^ (rng.integers(0, 256, size=data.shape, dtype=np.uint8) & pad)
    expect = axis_output_bytes(VARIANT.outputs(vectors, SPEC), VARIANT, SPEC)
    frames = []
    while sum(frames) < m:
        frames.append(int(min(rng.integers(1, 41), m - sum(frames))))
    side = {sig: rng.integers(0, 1 << WIDTHS[sig], size=m) if WIDTHS[sig] else np.zeros(m, np.int64)
            for sig in SIGNALS[1:]}  # fmt: skip
    ends = np.cumsum(frames) - 1
    side["tlast"] = np.isin(np.arange(m), ends).astype(np.int64) if SIDEBAND.last else np.zeros(m, np.int64)
    return data, expect, Sent(data, side, frames)


def frames_of(sent: Sent) -> list[AxiStreamFrame]:
    """cocotbext-axi frames: a frame per line when tlast is carried, else a frame per beat
    (the sink, without tlast, ends a frame at every beat); sideband per byte, a beat's
    bytes alike (the source drives a beat's last byte's)."""
    lanes = sent.data.shape[1]
    lengths = sent.frames if SIDEBAND.last else [1] * len(sent.data)
    out, start = [], 0
    for n in lengths:
        beat = slice(start, start + n)
        kw = {sig: np.repeat(sent.side[sig][beat], lanes).tolist() for sig in SIGNALS[1:] if WIDTHS[sig]}
        out.append(AxiStreamFrame(sent.data[beat].tobytes(), **kw))
        start += n
    return out


class Handshakes:
    """Samples the ports after ReadOnly each cycle: the cycle of every acceptance, and
    the stall patterns (the source paused while it has beats to send, the sink not
    ready for a beat, both)."""

    def __init__(self, dut) -> None:
        self.dut = dut
        self.accepts: list[int] = []
        self.patterns = {k: 0 for k in COVERAGE.bins["stall pattern"]}
        self.cycle = 0
        self.sending = False  # the source has beats left to send
        cocotb.start_soon(self._run())

    async def _run(self) -> None:
        d = self.dut
        while True:
            await RisingEdge(d.aclk)
            await ReadOnly()
            self.cycle += 1
            if not d.aresetn.value:
                continue
            if d.s_axis_tvalid.value and d.s_axis_tready.value:
                self.accepts.append(self.cycle)
            gap = self.sending and not d.s_axis_tvalid.value
            held = bool(d.m_axis_tvalid.value) and not d.m_axis_tready.value
            if gap or held:
                self.patterns["gap and backpressure" if gap and held else "idle gap" if gap else "backpressure"] += 1


async def start(dut) -> tuple[AxiStreamSource, AxiStreamSink, AxiStreamMonitor, Handshakes]:
    """Clock, the source, sink and output monitor, then a reset of three cycles."""
    check_dut(dut)
    cocotb.start_soon(Clock(dut.aclk, CLOCK_NS, unit="ns").start())
    src = AxiStreamSource(bus(dut, "s_axis"), dut.aclk, dut.aresetn, reset_active_level=False)
    sink = AxiStreamSink(bus(dut, "m_axis"), dut.aclk, dut.aresetn, reset_active_level=False)
    mon = AxiStreamMonitor(bus(dut, "m_axis"), dut.aclk, dut.aresetn, reset_active_level=False)
    hs = Handshakes(dut)
    # the absent signals' one-bit inputs are driven 0, as a user who ties them off would
    for sig in SIGNALS:
        if not WIDTHS[sig]:
            getattr(dut, f"s_axis_{sig}").value = 0
    dut.aresetn.value = 0
    await ClockCycles(dut.aclk, 3)
    dut.aresetn.value = 1
    return src, sink, mon, hs


async def collect(dut, sink: AxiStreamSink, m: int, cycles: int) -> tuple[np.ndarray, dict[str, list[int]], list[int]]:
    """Every beat the sink gets until ``m`` have come, or no beat for ``cycles`` cycles:
    (tdata bytes (beats, bytes), each sideband signal per beat, frame lengths)."""
    lanes = VARIANT.axis_out_width(SPEC) // 8
    data: list[bytes] = []
    side: dict[str, list[int]] = {sig: [] for sig in SIGNALS}
    frames: list[int] = []
    while len(data) < m:
        try:
            frame = await with_timeout(sink.recv(compact=False), cycles * CLOCK_NS, "ns")
        except TimeoutError:
            break
        raw = bytes(frame.tdata)
        n = len(raw) // lanes
        data += [raw[k * lanes : (k + 1) * lanes] for k in range(n)]
        for sig in SIGNALS[1:]:
            if WIDTHS[sig]:
                side[sig] += list(getattr(frame, sig))[lanes - 1 :: lanes]
        side["tlast"] += [0] * (n - 1) + [1]
        frames.append(n)
    arr = np.frombuffer(b"".join(data), dtype=np.uint8).reshape(len(data), lanes)
    return arr, side, frames


def compare(expect: np.ndarray, sent: Sent, got: np.ndarray, side: dict[str, list[int]], frames: list[int]) -> None:
    """Every beat in order: its tdata the model's (lane by lane), its sideband the one
    sent with it, the frames where they were sent; missing and extra beats counted."""
    m, n = len(expect), len(got)
    k = min(m, n)
    lane = VARIANT.axis_lane(SPEC)
    problems = []
    if n < m:
        problems.append(f"{m - n} of {m} beats never came out (the first missing is beat {n})")
    if n > m:
        problems.append(f"{n - m} beats came out beyond the {m} sent")
    bad = np.flatnonzero((got[:k] != expect[:k]).any(1))
    if bad.size:
        i = int(bad[0])
        problems.append(
            f"{bad.size} beats' tdata differ from the model; beat {i}: got "
            f"{axis_components(got[i : i + 1], SPEC, lane)[0].tolist()} (bytes {got[i].tolist()}), model "
            f"{axis_components(expect[i : i + 1], SPEC, lane)[0].tolist()} (bytes {expect[i].tolist()})"
        )
    for sig in SIGNALS[1:]:
        if WIDTHS[sig]:
            g = np.asarray(side[sig][:k], dtype=np.int64)
            wrong = np.flatnonzero(g != sent.side[sig][: len(g)])
            if wrong.size:
                i = int(wrong[0])
                problems.append(f"{wrong.size} beats' {sig} differ; beat {i}: got {g[i]}, sent {sent.side[sig][i]}")
    if SIDEBAND.last and frames[: len(sent.frames)] != sent.frames[: len(frames)]:
        problems.append(f"frames (tlast) of {frames[:8]}... beats; sent {sent.frames[:8]}...")
    assert not problems, "; ".join(problems)


def sample(sent: Sent, hs: Handshakes) -> None:
    lengths = np.asarray(sent.frames)
    single = int((lengths == 1).sum())
    several = lengths[lengths > 1]
    COVERAGE.add_counts(
        "beat",
        {
            "only beat of its frame": single,
            "first of several": len(several),
            "inside a frame": int((several - 2).sum()),
            "last of several": len(several),
        },
    )
    COVERAGE.sample_stalls(hs.patterns)
    COVERAGE.save()


async def _sent(src: AxiStreamSource, hs: Handshakes) -> None:
    await src.wait()
    hs.sending = False


async def run(dut, name: str, m: int, src_pause: float, sink_pause: float) -> Handshakes:
    """``m`` vectors through the face with these pause rates, every beat checked."""
    rng = rng_for(name)[1]
    src, sink, mon, hs = await start(dut)
    if src_pause:
        src.set_pause_generator(pauses(rng, src_pause))
    if sink_pause:
        sink.set_pause_generator(pauses(rng, sink_pause))
    _, expect, sent = stimulus(m, rng)
    hs.sending = True
    for frame in frames_of(sent):
        await src.send(frame)
    # the longest a beat may take: its latency, stretched by the pauses, plus the queue ahead
    stretch = 1 / max(1e-3, (1 - src_pause) * (1 - sink_pause))
    quiet = int(40 * (VARIANT.latency + 10) * stretch)
    cocotb.start_soon(_sent(src, hs))
    got, side, frames = await collect(dut, sink, m, quiet)
    await ClockCycles(dut.aclk, 3 * VARIANT.latency)
    extra = 0
    while not sink.empty():
        extra += len(sink.recv_nowait(compact=False).tdata) // (VARIANT.axis_out_width(SPEC) // 8)
    if extra:
        got = np.concatenate([got, np.zeros((extra, got.shape[1]), np.uint8)])
    compare(expect, sent, got, side, frames)
    # the monitor saw the same beats at the port as the sink took
    seen = b"".join(bytes(mon.recv_nowait(compact=False).tdata) for _ in range(mon.count()))
    assert seen == got.tobytes(), f"the monitor saw {len(seen)} bytes at m_axis; the sink took {got.size}"
    for sig in SIGNALS:
        if not WIDTHS[sig]:
            assert int(getattr(dut, f"m_axis_{sig}").value) == 0, f"m_axis_{sig} is absent in this build, yet not 0"
    sample(sent, hs)
    dut._log.info(
        "%s: %d beats in %d frames, tdata and sideband (%s) as the model and the source said; %d cycles",
        name, m, len(sent.frames), SIDEBAND, hs.cycle,
    )  # fmt: skip
    return hs


@cocotb.test()
@cocotb.parametrize(pause=[(0.3, 0.3), (0.0, 0.6), (0.6, 0.0)])
async def test_pauses(dut, pause):
    """Random pauses on the source, the sink or both: every beat and its sideband. On
    Icarus a third of the beats (tb.bench.SCALE): the full count runs on Verilator."""
    await run(dut, f"axis_pause_{pause[0]}_{pause[1]}", max(round(800 * SCALE), 200), *pause)


@cocotb.test()
async def test_full_rate(dut):
    """No pauses: one acceptance every II cycles after the first, as the registry says."""
    m = 300
    hs = await run(dut, "axis_full_rate", m, 0.0, 0.0)
    gaps = np.diff(hs.accepts)
    ii = VARIANT.cycles_per_vector
    assert len(hs.accepts) == m, f"{len(hs.accepts)} of {m} beats accepted"
    assert (gaps == ii).all(), f"gaps between acceptances {sorted(set(gaps.tolist()))} cycles; expected {ii}"


@cocotb.test()
async def test_coverage(dut):
    """Last: this build's coverage (the regression fails on a bin no build hit)."""
    COVERAGE.save(last=True)
    dut._log.info(COVERAGE.report())


# ---- the pytest regression -------------------------------------------------------

#: the sideband of the regression's builds: every signal, several bits wide
FULL = Sideband(user=2, last=True, id=3, dest=2)
#: (core, sideband) per build: every core with the full sideband, the full-rate
#: formula (9) core with none
#: every core with every sideband signal at the default formats (W = 16: whole-byte lanes),
#: pipe without any, and at the narrow formats (W = 12: each lane's top 4 bits are the
#: sign extension) pipe and robust (its axis bit's lane above the components)
BUILDS = [
    *(pytest.param(c, FULL.text, "default", id=f"{c}-full") for c in CORES),
    pytest.param("pipe", "none", "default", id="pipe-none"),
    pytest.param("pipe", FULL.text, "narrow", id="pipe-full-narrow"),
    pytest.param("robust", "none", "narrow", id="robust-none-narrow"),
]


@pytest.mark.sim
@pytest.mark.parametrize("sim", ["icarus", "verilator"])
@pytest.mark.parametrize(("variant", "sideband", "spec_name"), BUILDS)
def test_axis_rtl(sim, variant, sideband, spec_name):
    run_regression(sim, variant, spec_name, sideband=Sideband.parse(sideband))
