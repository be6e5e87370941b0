"""`make sim` as the README documents it: one testbench, WAVES=1 writes an FST."""

import pytest

from tanspace.cli import main as tanspace
from tanspace.sim.build import BUILD


def main(args: list[str]) -> int:
    """`tanspace sim ARGS` (what `make sim` runs)."""
    return tanspace(["sim", *args])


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


@pytest.mark.sim
def test_a_testcase_that_matches_nothing_is_an_error_not_a_pass(capsys):
    from tanspace.registry import role

    core = role("as_drawn")
    code = main(["--sim", "icarus", "--variant", core.name, "--testcase", "no_such_test"])
    captured = capsys.readouterr()
    assert code == 2 and "0/0 tests passed" not in captured.out
    assert f"TESTCASE='no_such_test' matched none of {core.testbench}'s cocotb tests" in captured.err


def test_unknown_variant_is_a_clear_error(capsys):
    assert main(["--variant", "nope"]) == 2
    assert "variant 'nope': expected one of" in capsys.readouterr().err


@pytest.mark.sim
def test_a_build_that_fails_says_why_on_its_line(tmp_path, monkeypatch):
    """The regression's summary line is what a cut log keeps: a build that fails names
    the failing step and the compiler's first error there, not only 'no results'."""
    import dataclasses
    import signal

    from tanspace.model.spec import parse_spec
    from tanspace.registry import get_design
    from tanspace.sim import build

    broken = tmp_path / "broken.v"
    broken.write_text("`timescale 1ns/1ps\nmodule fig2_pipe(input wire clk); assign nowhere = ; endmodule\n")
    design = get_design("fig2")
    design = dataclasses.replace(design, sources=(*design.sources[:-1], str(broken)))
    monkeypatch.setattr(build, "BUILD", tmp_path / "build")
    handlers = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    with pytest.raises(build.TestbenchFailed) as exc:
        build.run_testbench("icarus", design, parse_spec("default"))
    # cocotb-test's runner would leave its own handlers behind (Ctrl-C a traceback)
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == handlers
    line = str(exc.value)
    assert "ended without a results file: Process iverilog terminated with error" in line, line
    assert "; stderr: " in line and "broken.v" in line and "(log above; build in" in line, line


@pytest.mark.sim
def test_a_selected_test_leaves_the_whole_benchs_coverage(tmp_path, monkeypatch):
    """A run of one test in a bench's build folder (make sim TESTCASE=, as the regression's
    own tests do) writes its coverage in the folder's partial/ and neither removes nor
    replaces the whole bench's: the merged coverage must not hang on the tests' order."""
    import json

    from tanspace.model.spec import parse_spec
    from tanspace.registry import get_design
    from tanspace.sim import build
    from tanspace.sim.coverage import functional_files

    monkeypatch.setattr(build, "BUILD", tmp_path / "build")
    design, spec = get_design("fig2"), parse_spec("default")
    bdir = build.build_dir("icarus", design, spec)
    bdir.mkdir(parents=True)
    whole = {build.FUNCOV: '{"family": "f9", "complete": true}', build.FUNCOV_XML: "<top/>"}
    for name, text in whole.items():
        (bdir / name).write_text(text)
    build.run_testbench("icarus", design, spec, testcase="test_directed")
    assert {name: (bdir / name).read_text() for name in whole} == whole
    partial = json.loads((bdir / build.PARTIAL / build.FUNCOV).read_text())
    assert partial["complete"] is False and partial["family"] == "f9"
    assert functional_files(0.0, tmp_path / "build" / "sim") == [bdir / build.FUNCOV]
