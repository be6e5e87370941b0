"""The batch path: its stimulus and output codecs against plain Python integers, and
the batch testbench on both simulators (its Verilator harness and its Icarus file
tasks) under gaps and backpressure, with a stimulus file of the wrong length."""

import subprocess

import numpy as np
import pytest

from tanspace.model.spec import DEFAULT, Spec
from tanspace.registry import BLOCK_COMPONENTS, DESIGNS, role
from tanspace.sim.batch import BatchSim, Traffic
from tanspace.sim.toolchain import verilator_env
from tanspace.sim.words import WordError, decode_hex, input_bytes, input_words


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


class _Interrupt(KeyboardInterrupt):
    """What a Ctrl-C or SIGTERM raises in the main thread, sent here by SIGUSR1."""


def test_an_interrupted_batch_stops_its_running_simulators_at_once(monkeypatch):
    """The batch's pool used to wait for every simulator run it had started (minutes on a
    large batch) before the interrupt got through; now it kills them. Each run here is a
    60 s sleep standing in for the simulator."""
    import signal
    import sys
    import threading
    import time

    design, spec = DESIGNS[role("as_drawn").name], DEFAULT
    sim = BatchSim.__new__(BatchSim)  # no build: the "simulator" is sleep
    sim.variant, sim.spec, sim.sim, sim.env = design, spec, "icarus", None
    sim.run_cmd = [sys.executable, "-c", "import time; time.sleep(60)"]  # the plusargs go to its argv
    vectors = _vectors(design, spec, 40, np.random.default_rng(2))

    def interrupt(signum, frame):
        raise _Interrupt

    previous = signal.signal(signal.SIGUSR1, interrupt)
    # to the main thread, as a terminal's Ctrl-C reaches it (raise_signal in the timer's
    # thread would not wake a main thread blocked on a lock)
    timer = threading.Timer(1.0, signal.pthread_kill, (threading.main_thread().ident, signal.SIGUSR1))
    t0 = time.monotonic()
    try:
        timer.start()
        with pytest.raises(_Interrupt):
            sim.run(vectors, chunk=10, jobs=2)  # 4 runs, 2 at a time
    finally:
        timer.cancel()
        signal.signal(signal.SIGUSR1, previous)
    assert time.monotonic() - t0 < 30, "the batch waited for its runs"
