"""``make lint``'s verdicts kept by their inputs (tanspace.sim.lint.lint_key): an unchanged
clean lint does not run Verilator again; a changed input, or a failing lint, always does."""

import pytest

from tanspace.sim import lint

CLEAN = "`default_nettype none\nmodule t (input wire a, output wire y);\n    assign y = ~a;\nendmodule\n"
# -Wall: an input the module never reads
UNUSED = "`default_nettype none\nmodule t (input wire a, input wire b, output wire y);\n    assign y = ~a;\nendmodule\n"


@pytest.mark.sim
def test_a_clean_lint_is_kept_by_its_inputs_and_a_failing_one_never(tmp_path, monkeypatch, capsys):
    lint.use_verilator()
    src = tmp_path / "hdl" / "t.v"
    src.parent.mkdir()
    inc = tmp_path / "inc"
    inc.mkdir()
    (inc / "defs.vh").write_text("`define X 1\n")
    cmd = ["verilator", "--lint-only", "-Wall", f"-I{inc}", "--top-module", "t", str(src)]
    monkeypatch.setattr(lint, "rtl_lints", lambda: [(cmd, "t", "default")])
    monkeypatch.setattr(lint, "batch_lints", lambda: [])
    started = []
    real_run = lint.procs.run

    def counting_run(args, **kw):
        if "--lint-only" in args:
            started.append(args)
        return real_run(args, **kw)

    monkeypatch.setattr(lint.procs, "run", counting_run)
    kept = tmp_path / "kept"

    def lint_once() -> tuple[int, int, str]:
        before = len(started)
        failures = lint.lint_rtl(kept=kept)
        return failures, len(started) - before, capsys.readouterr().out

    src.write_text(CLEAN)
    assert lint_once()[:2] == (0, 1)
    failures, runs, out = lint_once()
    assert (failures, runs) == (0, 0) and "clean (inputs as at a clean run)" in out
    (inc / "defs.vh").write_text("`define X 2\n")  # a file in an include folder: a new lint
    assert lint_once()[:2] == (0, 1)
    src.write_text(UNUSED)
    for _ in range(2):
        failures, runs, out = lint_once()
        assert (failures, runs) == (1, 1) and "FAILED" in out and "UNUSEDSIGNAL" in out
    src.write_text(CLEAN)  # back to the inputs of a clean run: kept
    assert lint_once()[:2] == (0, 0)
