"""The cores' elaboration check (hdl/ts_formats.v, limits generated from the
registry): an illegal format stops the simulation at time 0 with one line naming
the core, the values and the legal range; the legal default runs."""

import subprocess

import numpy as np
import pytest

from tanspace.model.spec import WIDE, Spec
from tanspace.registry import CORES, get_design
from tanspace.sim.build import HDL, generated, hdl_params


def elaborate(tmp_path, name: str, spec: Spec, **override) -> subprocess.CompletedProcess:
    """Compile ``name``'s top with Icarus at ``spec`` (parameters overridden by
    ``override``) and run it for no time: what the elaboration checks print."""
    variant = get_design(name)
    _, inc = generated(spec)
    params = {**hdl_params(variant, spec), **override}
    out = tmp_path / f"{name}.vvp"
    cmd = ["iverilog", "-g2012", "-o", str(out), "-s", variant.top, f"-I{inc}", f"-I{HDL}"]
    cmd += [f"-P{variant.top}.{k}={v}" for k, v in params.items()]
    subprocess.run(cmd + [str(HDL / f) for f in variant.sources], check=True, capture_output=True)
    return subprocess.run(["vvp", "-n", str(out)], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize(
    "name, spec, override, message",
    [
        ("robust", Spec(width=22), {}, "f9_robust: W=22 G=2: expected W 8..20, G 1..20"),
        ("robust_u", Spec(guard=0), {}, "f9_robust: W=16 G=0: expected W 8..20, G 1..14"),
        ("pipe", Spec(), {"ROM_INT_BITS": 0}, "f9_pipe: ROM_WORD_BITS=18 ROM_INT_BITS=0: expected 1 <= ROM_INT_BITS"),
        ("fig2_ii2", Spec(rom_word_bits=20), {}, "f9_fig2_ii2: ROM_WORD_BITS=20: expected at most 18"),
        ("tbn", Spec(), {"W": 25}, "tbn_pipe: W=25 G=2: expected W 8..24"),
    ],
)
def test_illegal_formats_stop_with_one_line(tmp_path, name, spec, override, message):
    res = elaborate(tmp_path, name, spec, **override)
    assert message in res.stdout + res.stderr
    assert "FATAL" in (res.stdout + res.stderr).upper()


@pytest.mark.parametrize("name", CORES)
def test_default_formats_elaborate_quietly(tmp_path, name):
    res = elaborate(tmp_path, name, Spec())
    assert "fatal" not in (res.stdout + res.stderr).lower(), res.stdout + res.stderr


#: below 12 bits an input's fraction (W - 2) is shorter than the A_R ROM's address (10
#: bits): the address path's other generate branch, which no other regression builds
W10 = Spec(width=10)


@pytest.mark.sim
@pytest.mark.parametrize("spec", [W10, WIDE], ids=["w10", "wide"])
@pytest.mark.parametrize("name", CORES)
def test_every_core_at_the_edge_formats_is_the_model(name, spec):
    """Every core on the batch path (Verilator), against its model, at W = 10 and at the
    wide format (every product split over blocks, each core's longer schedule)."""
    from tanspace.sim.batch import BatchSim, Traffic
    from tanspace.synth.gate import gate_vectors

    design = get_design(name)
    vectors = gate_vectors(design, spec, 3000, seed=3)
    batch = BatchSim(design, spec, "verilator", optimise=False)  # 3000 vectors: the build dominates
    res = batch.run(vectors, Traffic(gap=5, backpressure=10), check=False)
    np.testing.assert_equal(res.outputs, design.outputs(vectors, spec))


@pytest.mark.parametrize("name", CORES)
def test_every_width_a_core_takes_elaborates(tmp_path, name):
    """Every width in the core's limits, at its fewest guard bits and at tanspace fit's
    most, elaborates without a stop: the fit proposes any of them (at W = 13 tbn's Newton
    step once split a 19-bit operand into a 1-bit block port, which ts_mul refuses)."""
    from tanspace.fit.space import GUARDS, ROM_WORD_EXTRA

    design = get_design(name)
    lo, hi = design.limits.width
    stopped = []
    for width in range(lo, hi + 1):
        word = ROM_WORD_EXTRA + width if "ar" in design.tables else Spec().rom_word_bits
        word = min(word, design.limits.rom_word_bits_max or word)
        for guard in sorted({max(design.limits.guard[0], GUARDS[0]), GUARDS[-1]}):
            res = elaborate(tmp_path, name, Spec(width=width, guard=guard, rom_word_bits=word))
            if "fatal" in (res.stdout + res.stderr).lower():
                stopped.append(f"W={width} G={guard}: {(res.stdout + res.stderr).strip().splitlines()[0]}")
    assert not stopped, "; ".join(stopped)
