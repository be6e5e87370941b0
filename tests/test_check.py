"""make check picks the cores a change touches through the registry's sources: a core's
own file touches it alone, a shared block every core that uses it, an include or the
benches' shared parts every core, the models none (the model tests see them)."""

from tanspace.check import MODEL_TESTS, touched_cores
from tanspace.registry import CORES, DESIGNS
from tanspace.report.docs import ROOT


def test_a_cores_own_file_touches_that_core_alone():
    assert touched_cores(["hdl/f9_pipe.v"])[0] == ["pipe"]
    assert touched_cores(["hdl/f9_fig2.v"])[0] == ["fig2"]


def test_a_shared_block_touches_every_core_that_uses_it():
    users = [n for n in CORES if "ts_rsqrt.v" in DESIGNS[n].sources]
    assert touched_cores(["hdl/ts_rsqrt.v"])[0] == users and "tbn" in users and "pipe" not in users
    assert touched_cores(["hdl/ts_shell.v"])[0] == CORES


def test_includes_and_shared_bench_parts_touch_every_core():
    for f in ("hdl/ts_lat.vh", "tb/streams.py", "tanspace/registry.py"):
        cores, why = touched_cores([f])
        assert cores == CORES and set(why.values()) == {f}, f


def test_a_bench_touches_its_cores_and_a_model_none():
    assert touched_cores(["tb/test_robust.py"])[0] == [n for n in CORES if DESIGNS[n].testbench == "tb.test_robust"]
    assert touched_cores(["model/f9.py", "docs/datapaths.md", "README.md"])[0] == []


def test_the_model_tests_exist_and_run_no_simulator():
    for t in MODEL_TESTS:
        text = (ROOT / t).read_text()
        assert "pytest.mark.sim" not in text and "BatchSim" not in text and "run_testbench" not in text, t
