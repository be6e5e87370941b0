"""The bench checks the DUT it drives against the registry entry it was told (tb/bench.py):
a DUT of another width, rate or capacity stops the test naming each difference, and under
cocotb without TS_VARIANT the bench stops in one line instead of standing in a core."""

import os
import subprocess
import sys
from types import SimpleNamespace

from tb.bench import SPEC, VARIANT, shell_problems


def _shell(ii: int, cap: int, side_w: int = 0) -> SimpleNamespace:
    def value(v: int) -> SimpleNamespace:
        return SimpleNamespace(value=v)

    return SimpleNamespace(II=value(ii), CAP=value(cap), SIDE_W=value(side_w))


def test_the_core_it_was_told_passes():
    shell = _shell(VARIANT.cycles_per_vector, VARIANT.capacity)
    assert shell_problems(shell, VARIANT.in_width(SPEC), VARIANT.in_width(SPEC)) == []


def test_another_cores_dut_is_named_in_every_way_it_differs():
    # pipe's shell (one vector a cycle, a deeper FIFO) where fig2 (four cycles a vector) was told
    assert VARIANT.name == "fig2"  # the stand-in outside cocotb
    problems = shell_problems(_shell(1, 33, 3), VARIANT.in_width(SPEC) + 1, VARIANT.in_width(SPEC))
    assert len(problems) == 4, problems
    assert any("cycles a vector" in p for p in problems) and any("holds 33 vectors" in p for p in problems)
    assert any("input is" in p for p in problems) and any("sideband" in p for p in problems)


def test_under_cocotb_without_a_core_named_it_stops_in_one_line():
    env = {k: v for k, v in os.environ.items() if k != "TS_VARIANT"}
    env["COCOTB_TEST_MODULES"] = "tb.test_f9"
    res = subprocess.run([sys.executable, "-c", "import tb.bench"], capture_output=True, text=True, env=env)
    assert res.returncode != 0
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "TS_VARIANT is not set" in lines[0], res.stderr
