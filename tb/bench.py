"""The bench around one DUT: clock, reset, packing of vectors into the stream
words, and the parts of streams.py wired to the bit-exact model.

Configuration comes from the environment the runner sets (tanspace/sim/build.py):
``TS_SPEC``, ``TS_VARIANT``, ``TS_SIM``, ``TS_VECTORS``.
"""

from __future__ import annotations

import os
import random
import zlib

import cocotb
import numpy as np
from cocotb.clock import Clock

from tanspace.model.spec import DEFAULT, DEFAULT_NAME, parse_spec
from tanspace.registry import get_design, role
from tanspace.sim.words import input_words, output_words, unpack_word
from tb.streams import ClockedLoop, Item, Port, Schedule, Scoreboard, StreamDriver, StreamSink


def _variant_name() -> str:
    """The core the runner built (TS_VARIANT). Under cocotb without it (a plain cocotb
    Makefile) the bench would drive a DUT it knows nothing of against another core's
    model and schedule: it stops, in one line. Outside a simulation (pytest collecting
    the regression functions) the as-drawn core stands in."""
    name = os.environ.get("TS_VARIANT")
    if name:
        return name
    if os.environ.get("COCOTB_TEST_MODULES"):
        raise SystemExit(
            "tb/bench.py: TS_VARIANT is not set: name the core this DUT is (a tanspace/registry.py entry, e.g. "
            "TS_VARIANT=pipe), or run it through `make sim` / tanspace.sim.build, which sets it"
        )
    return role("as_drawn").name


SPEC = parse_spec(os.environ.get("TS_SPEC") or DEFAULT_NAME)
VARIANT = get_design(_variant_name())
SIM = os.environ.get("TS_SIM", "icarus")
#: random vectors per random set, per simulator (TS_VECTORS sets both). Verilator runs the
#: full sets. Icarus runs a third of them: its benches are there for what only a 4-state,
#: event-driven simulator checks (X and Z on idle inputs, a reset in mid-stream, its own
#: ordering of the same stream), which its directed and hard sets (every ROM or rsqrt
#: entry, the poles, the named cases: the same on both), stalls, resets and these random
#: sets exercise; the arithmetic at scale is Verilator's (docs/verification.md, "What
#: each simulator checks"). The stream tests' sets scale with it.
FULL_VECTORS = 3000
VECTORS_ON = {"verilator": FULL_VECTORS, "icarus": FULL_VECTORS // 3}
N_RANDOM = int(os.environ.get("TS_VECTORS") or VECTORS_ON.get(SIM, FULL_VECTORS))
#: the share of the full sets this run sends (the stream tests' and AXI bench's sizes)
SCALE = N_RANDOM / FULL_VECTORS
#: every how many entries of a table sweep (one vector per ROM or rsqrt entry) each
#: simulator reads: Verilator every entry; Icarus a seeded quarter of them, the first and
#: the last included (every address bit both ways): an entry's arithmetic is two-state and
#: the same on both, Verilator checks each one; what Icarus adds is its own 4-state
#: evaluation of the same table path, which any entry exercises
SWEEP_EVERY = {"verilator": 1, "icarus": 4}
W = SPEC.width
CLOCK_NS = 10


def sweep_share(rows: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The rows of a table sweep this simulator sends (SWEEP_EVERY), in their order."""
    every = SWEEP_EVERY.get(SIM, 1)
    if every == 1 or len(rows) <= 2:
        return rows
    keep = np.zeros(len(rows), dtype=bool)
    keep[[0, -1]] = True
    keep[1 + rng.choice(len(rows) - 2, len(rows) // every, replace=False)] = True  # the first and last besides
    return rows[keep]


def unpack(word: int) -> tuple[int, ...]:
    """An output word's A'x, A'y, A'z."""
    return unpack_word(word, SPEC)


def rng_for(name: str) -> tuple[random.Random, np.random.Generator]:
    """Per-test generators from cocotb's seed (SEED=n reproduces a run)."""
    seed = (cocotb.RANDOM_SEED + zlib.crc32(name.encode())) & 0xFFFFFFFF
    return random.Random(seed), np.random.default_rng(seed)


def shell_problems(shell, in_width: int, want_in_width: int, side_w: int = 0) -> list[str]:
    """How the DUT's shell (hdl/ts_shell.v, ``shell`` its handle) differs from the core
    the bench was told: its input width (``in_width`` bits against the registry's
    ``want_in_width``), its cycles per vector, its sideband bits and its capacity (the
    registry's at the default formats; at least that elsewhere, where split products
    lengthen the latency)."""
    problems = []
    if in_width != want_in_width:
        problems.append(f"its input is {in_width} bits; the registry's {VARIANT.name} takes {want_in_width}")
    ii, cap = int(shell.II.value), int(shell.CAP.value)
    if ii != VARIANT.cycles_per_vector:
        problems.append(f"it takes {ii} cycles a vector; the registry's {VARIANT.name}: {VARIANT.cycles_per_vector}")
    if int(shell.SIDE_W.value) != side_w:
        problems.append(f"it carries {int(shell.SIDE_W.value)} sideband bits; the build asked for {side_w}")
    if cap < VARIANT.capacity or (SPEC == DEFAULT and cap != VARIANT.capacity):
        problems.append(f"it holds {cap} vectors; the registry's {VARIANT.name}: {VARIANT.capacity}")
    return problems


def check_shell(shell, in_width: int, want_in_width: int, side_w: int = 0) -> None:
    """Stop the test, naming every difference, when the DUT is not the core the bench was told."""
    problems = shell_problems(shell, in_width, want_in_width, side_w)
    assert not problems, f"not the DUT the bench was told ({VARIANT.name}): " + "; ".join(problems)


class Bench:
    """Clock + reset + driver/sink/scoreboard for one test."""

    def __init__(self, dut, name: str, gap: float = 0.0, backpressure: float = 0.0, idle: str = "hold") -> None:
        self.dut = dut
        self.name = name
        self.rng, self.np_rng = rng_for(name)
        width = len(dut.in_data)
        check_shell(dut.u_shell, width, VARIANT.in_width(SPEC))
        idle_data = None
        noise = lambda: format(self.rng.getrandbits(width), f"0{width}b")  # noqa: E731
        if idle in ("x", "z"):
            # Verilator is two-state: X and Z become noise there
            idle_data = (lambda: idle.upper() * width) if SIM == "icarus" else noise
        elif idle == "noise":
            idle_data = noise
        self.driver = StreamDriver(Port(dut.in_valid), Port(dut.in_data), self.rng, gap, idle_data)
        self.sink = StreamSink(Port(dut.out_ready), self.rng, backpressure)
        self.board = Scoreboard(name)
        # the shell's credit: what the core may hold
        schedule = Schedule(VARIANT.cycles_per_vector, int(dut.u_shell.CAP.value))
        self.loop = ClockedLoop(dut, self.driver, self.sink, self.board, watch_x=(idle != "hold"), schedule=schedule)
        self.rows: list[np.ndarray] = []
        self.expect_words: list[int] = []
        self.accepted: list[int] = []
        self.loop.on_accept = lambda item: self.accepted.append(item.index)

    async def start(self) -> None:
        # the clock toggles in the simulator (GPI), not in Python
        cocotb.start_soon(Clock(self.dut.clk, CLOCK_NS, unit="ns", impl="gpi").start())
        self.dut.in_valid.value = 0
        self.dut.out_ready.value = 0
        self.dut.in_data.value = 0
        await self.loop.reset(cycles=3)

    def submit(self, rows_q: np.ndarray) -> None:
        """Queue rows (``Ax Ay Az Nx Ny Nz``, with T, B for tbn, with the axis bit
        as a seventh column for the robust variants) with their model outputs."""
        rows_q = np.asarray(rows_q, dtype=np.int64)
        vectors = VARIANT.vectors_from_rows(rows_q, SPEC)
        expect = output_words(VARIANT.outputs(vectors, SPEC), SPEC)
        start = sum(len(r) for r in self.rows)
        self.rows.append(rows_q)
        for k, (word, exp) in enumerate(zip(input_words(vectors, VARIANT, SPEC), expect, strict=True)):
            self.driver.queue.append(Item(start + k, word, exp))

    def all_rows(self) -> np.ndarray:
        width = VARIANT.components + VARIANT.flag_bits
        return np.concatenate(self.rows) if self.rows else np.zeros((0, width), np.int64)

    def checked(self) -> tuple[np.ndarray, np.ndarray]:
        """(input rows, RTL output rows) of every output that matched the model."""
        rows = self.all_rows()
        idx = np.array([i for i, _ in self.board.outputs], dtype=np.int64)
        outs = np.array([unpack(w) for _, w in self.board.outputs], dtype=np.int64).reshape(-1, 3)
        return rows[idx], outs

    def problems(self) -> list[str]:
        """The scoreboard's problems (each mismatch with its input row, in sQ1.FI codes,
        and the bench's name, which says the stimulus group) and any X seen."""
        board = self.board.report(unpack, rows=self.all_rows().tolist())
        return board + self.loop.x_seen[:10] + [f"{self.name}: {s}" for s in self.loop.needless_stalls]

    def passed(self) -> tuple[np.ndarray, np.ndarray]:
        """Log every scoreboard problem and fail on any (mismatch, loss, extra output,
        X on an output); else return :meth:`checked`."""
        problems = self.problems()
        for p in problems:
            self.dut._log.error(p)
        assert not problems, f"{self.name}: {len(problems)} problems (first: {problems[0]})"
        return self.checked()

    def summary(self) -> str:
        b = self.board
        return (
            f"{self.name}: {self.driver.accepted} in, {b.matched} matched, {len(b.mismatches)} mismatched, "
            f"{len(b.expected)} missing, {len(b.unexpected)} unexpected, {b.flushed_by_reset} flushed by reset, "
            f"{self.loop.cycles} cycles, {self.loop.waited} refused, {len(self.loop.needless_stalls)} needlessly"
        )
