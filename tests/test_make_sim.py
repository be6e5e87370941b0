"""`make sim` as the README documents it: one testbench, WAVES=1 writes an FST."""

import pytest

from tanspace.sim.build import BUILD, main


@pytest.mark.sim
@pytest.mark.parametrize("sim", ["icarus", "verilator"])
def test_sim_with_waves(sim, capsys):
    code = main(["--sim", sim, "--variant", "fig2", "--waves", "--testcase", "test_directed", "--seed", "7"])
    out = capsys.readouterr().out
    assert code == 0 and "1/1 tests passed" in out
    wave = next(line.split(": ", 1)[1] for line in out.splitlines() if line.startswith("waves: "))
    assert wave.endswith(".fst") and BUILD.as_posix() in wave
    from pathlib import Path

    assert Path(wave).stat().st_size > 1000


def test_unknown_variant_is_a_clear_error(capsys):
    assert main(["--variant", "nope"]) == 2
    assert "variant 'nope': expected one of" in capsys.readouterr().err
