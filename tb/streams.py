"""Valid/ready stream testbench parts: a reset-aware driver with random idle
gaps, a sink with random backpressure, a monitor, and an in-order scoreboard.

Every tanspace core drives ``in_ready``, ``out_valid`` and ``out_data`` from
flip-flops (see hdl/ts_shell.v). So in the middle of a clock cycle (the falling
edge) these outputs already hold the values the next rising edge will use:
one falling-edge sample per cycle sees every handshake exactly, and the parts
can all be stepped from a single :class:`ClockedLoop` with one ``await`` per
cycle (the cheap path: each extra await costs as much as a vector).

The parts are plain objects joined by queues (``collections.deque``): the
driver takes input items from its queue and reports each accepted one to the
scoreboard's expected queue (through the model); the monitor hands each
observed output to the scoreboard, which checks order and value.
"""

from __future__ import annotations

import random
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

from cocotb.triggers import FallingEdge

DEPOSIT = 0  # cocotb's GPI action code for a normal (inertial) write


class Port:
    """One DUT signal, read and written through cocotb's GPI object.

    The public ``handle.value`` builds a Logic/LogicArray object on every access,
    which costs as much as awaiting the clock; the GPI calls underneath cost a
    tenth of that. cocotb is pinned (2.1.0), and these are the calls its own
    ``value`` property makes. Writes are immediate: every write here happens at a
    falling edge, half a cycle from the rising edge that samples it.
    """

    def __init__(self, handle) -> None:
        self.handle = handle
        self.gpi = handle._handle
        self.width = len(handle)
        self._fmt = f"0{self.width}b"

    def read(self) -> int:
        """The value as an unsigned int; ValueError when a bit is X or Z."""
        return int(self.gpi.get_signal_val_binstr(), 2)

    def read_str(self) -> str:
        return self.gpi.get_signal_val_binstr()

    def write(self, value: int) -> None:
        if self.width <= 32:
            self.gpi.set_signal_val_int(DEPOSIT, value)
        else:
            self.gpi.set_signal_val_binstr(DEPOSIT, format(value, self._fmt))

    def write_str(self, bits: str) -> None:
        """Write a string of 0/1/X/Z, MSB first."""
        self.gpi.set_signal_val_binstr(DEPOSIT, bits)


@dataclass
class Item:
    """One vector: its index in the stream, packed input word, expected output word."""

    index: int
    data: int
    expect: int


class StreamDriver:
    """Drives in_valid/in_data. Holds a presented item until it is accepted (valid
    never drops before ready), idles with probability ``gap`` between items, and
    drives the data bus with ``idle_data()`` (X, Z or noise) while idle."""

    def __init__(
        self,
        valid: Port,
        data: Port,
        rng: random.Random,
        gap: float = 0.0,
        idle_data: Callable[[], str] | None = None,
    ) -> None:
        self.valid, self.data = valid, data
        self.rng, self.gap = rng, gap
        self.idle_data = idle_data
        self.queue: deque[Item] = deque()
        self.presented: Item | None = None
        self.accepted = 0
        self.gap_cycles = 0
        self._idle_written = False
        self._valid = -1  # last value written to valid

    def step(self, in_ready: bool, in_reset: bool) -> tuple[Item | None, bool]:
        """Set the inputs for the coming rising edge; return (item accepted there,
        whether this cycle was a deliberate idle gap)."""
        if in_reset:
            self.presented = None  # reset flushes: the item is re-sent afterwards
            self._idle()
            return None, False
        gap = False
        if self.presented is None and self.queue:
            if self.gap and self.rng.random() < self.gap:
                gap = True
                self.gap_cycles += 1
            else:
                self.presented = self.queue.popleft()
                if self._valid != 1:
                    self.valid.write(1)
                    self._valid = 1
                self.data.write(self.presented.data)
                self._idle_written = False
        if self.presented is None:
            self._idle()
            return None, gap
        if in_ready:
            item, self.presented = self.presented, None
            self.accepted += 1
            return item, False
        return None, False

    def requeue_front(self, item: Item) -> None:
        self.queue.appendleft(item)

    def _idle(self) -> None:
        if self._valid != 0:
            self.valid.write(0)
            self._valid = 0
        if self.idle_data is not None:
            self.data.write_str(self.idle_data())
        self._idle_written = True


class StreamSink:
    """Drives out_ready: low with probability ``backpressure`` each cycle, and low
    during reset."""

    def __init__(self, ready: Port, rng: random.Random, backpressure: float = 0.0) -> None:
        self.ready, self.rng, self.backpressure = ready, rng, backpressure
        self._last: int | None = None

    def step(self, in_reset: bool) -> bool:
        want = 0 if in_reset or (self.backpressure and self.rng.random() < self.backpressure) else 1
        if want != self._last:
            self.ready.write(want)
            self._last = want
        return bool(want)


@dataclass
class Mismatch:
    index: int
    got: int
    expect: int
    diagnosis: str


@dataclass
class Scoreboard:
    """In-order checker: every accepted input yields exactly one output, equal bit
    for bit to the model's. Reports what was dropped, duplicated or reordered."""

    name: str
    expected: deque = field(default_factory=deque)
    done: dict = field(default_factory=dict)  # output word -> index, for diagnosis
    matched: int = 0
    mismatches: list = field(default_factory=list)
    unexpected: list = field(default_factory=list)
    flushed_by_reset: int = 0
    outputs: list = field(default_factory=list)  # (index, word) in arrival order

    def expect(self, item: Item) -> None:
        self.expected.append(item)

    def observe(self, word: int) -> None:
        if not self.expected:
            where = self.done.get(word)
            what = f"duplicate of the output for input #{where}" if where is not None else "no input pending"
            self.unexpected.append((word, what))
            return
        item = self.expected.popleft()
        self.outputs.append((item.index, word))
        if word == item.expect:
            self.matched += 1
            self.done[word] = item.index
            return
        diagnosis = "wrong value"
        later = next((it.index for it in self.expected if it.expect == word), None)
        if later is not None:
            diagnosis = f"reordered: this is the output for input #{later}"
        elif word in self.done:
            diagnosis = f"duplicate of the output for input #{self.done[word]}"
        self.mismatches.append(Mismatch(item.index, word, item.expect, diagnosis))

    def reset(self) -> None:
        """A reset drops what is in flight: that is not an error, but it is counted."""
        self.flushed_by_reset += len(self.expected)
        self.expected.clear()

    def report(
        self, decode: Callable[[int], tuple], rows=None, fields: tuple[str, ...] = ("A'x", "A'y", "A'z")
    ) -> list[str]:
        """Human-readable problems (empty when clean): each mismatch names the input
        (its row of ``rows`` when given) and the output fields that differ."""
        out = []
        for m in self.mismatches[:10]:
            got, want = decode(m.got), decode(m.expect)
            names = fields if len(fields) == len(got) else tuple(f"[{i}]" for i in range(len(got)))
            diff = ", ".join(f"{n} {g} (model {e})" for n, g, e in zip(names, got, want, strict=True) if g != e)
            given = f" {list(rows[m.index])}" if rows is not None and m.index < len(rows) else ""
            out.append(f"{self.name}: input #{m.index}{given}: {diff or 'same fields'} ({m.diagnosis})")
        if len(self.mismatches) > 10:
            out.append(f"{self.name}: ... {len(self.mismatches) - 10} more mismatches")
        if self.expected:
            idx = [it.index for it in list(self.expected)[:10]]
            more = "..." if len(self.expected) > 10 else ""
            out.append(f"{self.name}: {len(self.expected)} outputs missing, inputs {idx}{more}")
        for word, what in self.unexpected[:10]:
            out.append(f"{self.name}: unexpected output {decode(word)}: {what}")
        return out


@dataclass(frozen=True)
class Schedule:
    """What a core's schedule allows (ts_shell.v): one acceptance per ``ii`` cycles, at
    most ``capacity`` vectors accepted and not yet freed (a read frees its slot a cycle
    after it), and in_ready low for the one cycle after a reset. in_ready low at any
    other time is a needless stall."""

    ii: int
    capacity: int


class ClockedLoop:
    """Steps the driver, the sink and the monitor once per clock cycle, at the
    falling edge, with a single await. Counts the stall patterns it produces and,
    given the core's :class:`Schedule`, every cycle a vector waited that the
    schedule does not explain (``needless_stalls``)."""

    def __init__(
        self,
        dut,
        driver: StreamDriver,
        sink: StreamSink,
        board: Scoreboard,
        watch_x: bool = False,
        schedule: Schedule | None = None,
    ) -> None:
        self.dut, self.driver, self.sink, self.board = dut, driver, sink, board
        self.schedule = schedule
        self.needless_stalls: list[str] = []
        self.waited = 0  # cycles a presented vector was refused
        self._last_accept = -(1 << 30)  # the cycle whose edge accepted the last vector
        self._read_last_cycle = False  # the sink read a word at the last cycle's edge
        self._reset_end = 0  # the last cycle of the last reset
        self.fall = FallingEdge(dut.clk)
        self.cycles = 0
        self.in_reset = False
        self.patterns = {"idle gap": 0, "backpressure": 0, "gap and backpressure": 0}
        self.watch_x = watch_x
        self.x_seen: list[str] = []
        self.ports = {name: Port(getattr(dut, name)) for name in ("in_ready", "out_valid", "out_data", "rst")}
        self.on_accept: Callable[[Item], None] | None = None

    async def run(self, cycles: int | None = None, until_idle: bool = True, timeout: int = 10_000) -> None:
        """Run ``cycles`` cycles, or until everything sent has come out (then fail
        after ``timeout`` cycles without progress)."""
        drv, sink, board = self.driver, self.sink, self.board
        in_ready_p, out_valid_p, out_data_p = (
            self.ports["in_ready"],
            self.ports["out_valid"],
            self.ports["out_data"],
        )
        stale = 0
        n = 0
        while True:
            if cycles is not None and n >= cycles:
                return
            if cycles is None and until_idle and not drv.queue and drv.presented is None and not board.expected:
                return
            await self.fall
            n += 1
            self.cycles += 1
            if self.watch_x:
                self._check_x()
            in_ready = in_ready_p.read_str() == "1"
            out_valid = out_valid_p.read_str() == "1"
            # after the last edge, with the word read at it (its slot freed a cycle late):
            # what in_ready was computed from
            inside = len(board.expected) + self._read_last_cycle
            ready = sink.step(self.in_reset)
            self._read_last_cycle = out_valid and ready
            if out_valid and ready:
                board.observe(out_data_p.read())
                stale = 0
            item, gap = drv.step(in_ready, self.in_reset)
            if drv.presented is not None and not in_ready and not self.in_reset:
                self._audit_stall(inside)
            if item is not None:
                self._last_accept = self.cycles
                board.expect(item)
                if self.on_accept:
                    self.on_accept(item)
            blocked = out_valid and not ready and not self.in_reset
            if gap and blocked:
                self.patterns["gap and backpressure"] += 1
            elif gap:
                self.patterns["idle gap"] += 1
            elif blocked:
                self.patterns["backpressure"] += 1
            stale += 1
            if cycles is None and stale > timeout:
                return

    def _audit_stall(self, inside: int) -> None:
        """A vector waits this cycle: the schedule must say why."""
        self.waited += 1
        sch = self.schedule
        if sch is None:
            return
        since_accept = self.cycles - self._last_accept
        if inside >= sch.capacity or since_accept < sch.ii or self.cycles - self._reset_end <= 1:
            return
        if len(self.needless_stalls) < 10:
            self.needless_stalls.append(
                f"cycle {self.cycles}: in_ready low with a vector waiting, {inside} inside (capacity "
                f"{sch.capacity}), {since_accept} cycles since the last acceptance (II {sch.ii}): a needless stall"
            )
        else:
            self.needless_stalls[-1] = "... more needless stalls"

    def _check_x(self) -> None:
        """in_ready and out_valid are never X or Z; out_data is not while out_valid is high
        (it is a don't-care while out_valid is low, and undefined before the first output)."""
        ready, valid = self.ports["in_ready"].read_str(), self.ports["out_valid"].read_str()
        for name, bits in (("in_ready", ready), ("out_valid", valid)):
            if bits.strip("01"):
                self.x_seen.append(f"cycle {self.cycles}: {name} = {bits}")
        if valid == "1":
            bits = self.ports["out_data"].read_str()
            if bits.strip("01"):
                self.x_seen.append(f"cycle {self.cycles}: out_data = {bits} while out_valid is high")

    async def reset(self, cycles: int = 3) -> None:
        """Synchronous reset for ``cycles`` clock edges, inputs idle and out_ready low."""
        self.in_reset = True
        self.ports["rst"].write(1)
        if self.driver.presented is not None:
            self.driver.requeue_front(self.driver.presented)
            self.driver.presented = None
        await self.run(cycles=cycles, until_idle=False)
        self.ports["rst"].write(0)
        self.in_reset = False
        self._reset_end = self.cycles
        self.board.reset()
