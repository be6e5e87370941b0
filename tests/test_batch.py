"""The batch path: its stimulus and output codecs against plain Python integers, and
the batch testbench on both simulators (its Verilator harness and its Icarus file
tasks) under gaps and backpressure, through the cores' own ports and their AXI4-Stream
face, with a stimulus file of the wrong length."""

import subprocess

import numpy as np
import pytest

from tanspace.model.spec import DEFAULT, Spec
from tanspace.registry import BLOCK_COMPONENTS, DESIGNS, role
from tanspace.sim.batch import BatchSim, Traffic
from tanspace.sim.toolchain import verilator_env
from tanspace.sim.words import (
    WordError,
    axis_components,
    axis_input_bytes,
    axis_output_bytes,
    decode_hex,
    input_bytes,
    input_words,
)


def _vectors(design, spec, m, rng):
    out = {}
    for name in design.blocks:
        k = BLOCK_COMPONENTS[name]
        out[name] = rng.integers(0, 2, m) if k == 0 else rng.integers(spec.qmin, spec.qmax + 1, (m, k))
    return out


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_input_bytes_are_the_words_most_significant_first(name):
    design, rng = DESIGNS[name], np.random.default_rng(4)
    vectors = _vectors(design, DEFAULT, 40, rng)
    nbytes = (design.in_width(DEFAULT) + 7) // 8
    want = b"".join(w.to_bytes(nbytes, "big") for w in input_words(vectors, design, DEFAULT))
    assert input_bytes(vectors, design, DEFAULT) == want


@pytest.mark.parametrize("width", [5, 16, 17, 23, 30])
@pytest.mark.parametrize("count", [1, 3])
def test_decode_hex_any_width(width, count):
    rng = np.random.default_rng(width)
    vals = rng.integers(-(1 << (width - 1)), 1 << (width - 1), (64, count))
    digits = (count * width + 3) // 4
    words = [sum((int(v) & ((1 << width) - 1)) << (k * width) for k, v in enumerate(row)) for row in vals]
    text = "".join(f"{w:0{digits}x}\n" for w in words).encode()
    np.testing.assert_equal(decode_hex(text, count, width), vals)
    np.testing.assert_equal(decode_hex(text.upper(), count, width), vals)


@pytest.mark.parametrize("bad", [b"00000000000x\n", b"0000 0000000\n", b"00000000000z\n"])
def test_decode_hex_refuses_x_and_blanks(bad):
    with pytest.raises(WordError, match="X or Z"):
        decode_hex(b"000000000000\n" + bad, 3, 16)


@pytest.mark.sim
@pytest.mark.parametrize("sim", ["icarus", "verilator"])
@pytest.mark.parametrize("name", ["fig2_ii2", "robust"])
def test_gaps_and_backpressure_keep_every_vector(sim, name):
    design, spec = DESIGNS[name], Spec()
    vectors = _vectors(design, spec, 3000, np.random.default_rng(9))
    res = BatchSim(design, spec, sim).run(vectors, Traffic(gap=30, backpressure=40, seed=5), chunk=1000, jobs=2)
    np.testing.assert_equal(res.outputs, design.outputs(vectors, spec))  # in order, none lost


@pytest.mark.sim
@pytest.mark.parametrize("sim", ["icarus", "verilator"])
@pytest.mark.parametrize("name", ["fig2", "robust", "tbn"])
def test_the_axi_face_gives_the_cores_outputs(sim, name):
    """Through hdl/ts_axis.v (its lanes, its flag lane, its reset) the batch path gets
    every output of the core, in order, under gaps and backpressure."""
    design, spec = DESIGNS[name], Spec()
    vectors = _vectors(design, spec, 2000, np.random.default_rng(11))
    res = BatchSim(design, spec, sim, face="axis").run(vectors, Traffic(gap=30, backpressure=40, seed=6), jobs=1)
    np.testing.assert_equal(res.outputs, design.outputs(vectors, spec))


def test_axi_lanes_are_sign_extended_components_lowest_first():
    design, rng = DESIGNS["robust"], np.random.default_rng(5)
    vectors = _vectors(design, DEFAULT, 30, rng)
    beats = axis_input_bytes(vectors, design, DEFAULT)
    lane = design.axis_lane(DEFAULT)
    assert beats.shape == (30, design.axis_in_width(DEFAULT) // 8)
    comps = np.concatenate([vectors["A"], vectors["N"]], axis=1)
    for k in range(6):
        word = [int.from_bytes(bytes(b[k * lane // 8 : (k + 1) * lane // 8]), "little", signed=True) for b in beats]
        np.testing.assert_equal(word, comps[:, k])
    np.testing.assert_equal(beats[:, -1], vectors["axis"])  # the flag lane above them
    beats_out = axis_output_bytes(comps[:, :3], design, DEFAULT)
    np.testing.assert_equal(axis_components(beats_out, DEFAULT, lane), comps[:, :3])


@pytest.mark.sim
@pytest.mark.parametrize("sim", ["icarus", "verilator"])
def test_short_stimulus_is_a_clear_error(tmp_path, sim):
    design = DESIGNS["pipe"]
    run = BatchSim(design, DEFAULT, sim).run_cmd
    stim = tmp_path / "s.bin"
    stim.write_bytes(input_bytes(_vectors(design, DEFAULT, 5, np.random.default_rng(1)), design, DEFAULT))
    env = verilator_env() if sim == "verilator" else None
    res = subprocess.run([*run, f"+stim={stim}", f"+out={tmp_path / 'o.hex'}", "+n=6"], capture_output=True, env=env)
    nbytes = (design.in_width(DEFAULT) + 7) // 8
    assert f"BATCH error: the stimulus holds {5 * nbytes} bytes, expected 6 vectors" in res.stdout.decode()
    assert b"BATCH in=" not in res.stdout


def _sleeping_batch(design, spec):
    """A BatchSim whose "simulator" is a 60 s sleep (no build); the plusargs go to its argv."""
    import sys

    sim = BatchSim.__new__(BatchSim)
    sim.variant, sim.spec, sim.sim, sim.env = design, spec, "icarus", None
    sim.run_cmd = [sys.executable, "-c", "import time; time.sleep(60)"]
    return sim


def _signal_main_thread_in(seconds, signum):
    """A timer that sends ``signum`` to the main thread, as a terminal's Ctrl-C reaches it
    (raise_signal in the timer's thread would not wake a main thread blocked on a lock)."""
    import signal
    import threading

    return threading.Timer(seconds, signal.pthread_kill, (threading.main_thread().ident, signum))


def _terminated_after(seconds, command):
    """``exits.guarded(command)`` with SIGTERM to the main thread after ``seconds``:
    (its code, the seconds it took)."""
    import signal
    import time

    from tanspace import exits

    timer = _signal_main_thread_in(seconds, signal.SIGTERM)
    t0 = time.monotonic()
    try:
        timer.start()
        code = exits.guarded("test", command)
    finally:
        timer.cancel()
    return code, time.monotonic() - t0


@pytest.mark.parametrize("where", ["main thread", "worker thread"])
def test_sigterm_stops_a_batch_and_its_running_simulators_at_once(where):
    """The batch's pool used to wait for every simulator run it had started (minutes on a
    large batch) before SIGTERM got through, and so did the render, whose bands run
    batches in a pool's threads. Under tanspace.exits.guarded it is 130 at once."""
    from concurrent.futures import ThreadPoolExecutor

    from tanspace import exits

    design, spec = DESIGNS[role("as_drawn").name], DEFAULT
    vectors = _vectors(design, spec, 40, np.random.default_rng(2))
    batch = _sleeping_batch(design, spec)

    def command() -> int:
        if where == "main thread":
            batch.run(vectors, chunk=10, jobs=2)  # 4 runs, 2 at a time
        else:
            with ThreadPoolExecutor(max_workers=1) as pool:
                pool.submit(batch.run, vectors, chunk=10, jobs=2).result()
        return 0

    code, seconds = _terminated_after(1.0, command)
    assert code == exits.INTERRUPTED
    assert seconds < 30, "the interrupt waited for the simulator runs"
    assert not exits.interrupted()  # the next command in this process starts children again


def test_no_child_starts_while_an_interrupt_is_under_way(monkeypatch):
    """A pool's next task, run after the interrupt killed the running children, must not
    start a child of its own that the exit would wait for."""
    import sys

    from tanspace import exits, procs

    monkeypatch.setattr(exits, "interrupted", lambda: True)
    with pytest.raises(procs.Stopped):
        procs.run([sys.executable, "-c", "pass"])


def test_an_interrupt_while_a_child_starts_kills_that_child(monkeypatch):
    """A signal handled in the main thread while Popen is starting a child used to raise
    out of Popen before the child was registered: the stop missed it and it ran on, an
    orphan, for as long as its run takes."""
    import signal
    import subprocess
    import sys

    from tanspace import exits, procs

    started = []
    real_popen = subprocess.Popen

    def popen_then_signal(*args, **kwargs):
        proc = real_popen(*args, **kwargs)
        started.append(proc)
        signal.raise_signal(signal.SIGTERM)  # its handler runs here, before Popen returns
        return proc

    monkeypatch.setattr(procs.subprocess, "Popen", popen_then_signal)

    def command() -> int:
        procs.run([sys.executable, "-c", "import time; time.sleep(60)"])
        return 0

    try:
        assert exits.guarded("test", command) == exits.INTERRUPTED
        (child,) = started
        try:
            child.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pytest.fail("the child started during the interrupt still runs")
    finally:
        for proc in started:
            proc.kill()
            proc.wait()


@pytest.mark.parametrize("started_by", ["the batch build", "another library"])
def test_sigterm_stops_a_build_and_what_runs_below_it(tmp_path, started_by):
    """A build is make and its compilers, below the simulator's build command: SIGTERM
    to tanspace alone reached none of them, the exit waited for the batch build to end,
    and cocotb-test's builds (started by cocotb-test, not by tanspace.procs) ran on after
    it, into the folder the next run builds in. Each process below tanspace gets SIGTERM
    (make's cue to delete what it had half written) within seconds."""
    import subprocess
    import sys
    import time

    from tanspace import exits
    from tanspace.sim import batch

    marker = tmp_path / "compiler stopped"
    on_term = f"lambda *a: (pathlib.Path({str(marker)!r}).touch(), sys.exit(1))"
    compiler = f"import pathlib, signal, sys, time; signal.signal(signal.SIGTERM, {on_term}); time.sleep(30)"
    build = [sys.executable, "-c", f"import subprocess, sys; subprocess.run([sys.executable, '-c', {compiler!r}])"]

    def command() -> int:
        if started_by == "the batch build":
            batch._run_saying(build, None, tmp_path, None, "building")
        else:
            subprocess.run(build, capture_output=True)
        return 0

    code, seconds = _terminated_after(1.5, command)
    assert code == exits.INTERRUPTED
    assert seconds < 20, "the interrupt waited for the build"
    deadline = time.monotonic() + 10
    while not marker.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert marker.exists(), "the process below the build command got no SIGTERM"
