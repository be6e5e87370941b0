"""Two processes that need the same build folder take turns: the second enters only
after the first has left (tanspace.sim.build.build_lock)."""

import multiprocessing as mp
import time
from pathlib import Path

from tanspace.sim.build import build_lock


def _hold(bdir: str, log: str, name: str, started) -> None:
    with build_lock(Path(bdir)):
        started.set()
        with open(log, "a") as fh:
            fh.write(f"{name} in\n")
        time.sleep(0.3)
        with open(log, "a") as fh:
            fh.write(f"{name} out\n")


def test_second_builder_waits_for_the_first(tmp_path):
    ctx = mp.get_context("spawn")
    log = tmp_path / "log"
    first_in, second_in = ctx.Event(), ctx.Event()
    a = ctx.Process(target=_hold, args=(str(tmp_path / "b"), str(log), "a", first_in))
    a.start()
    assert first_in.wait(30)
    b = ctx.Process(target=_hold, args=(str(tmp_path / "b"), str(log), "b", second_in))
    b.start()
    a.join(30)
    b.join(30)
    assert a.exitcode == 0 and b.exitcode == 0
    assert log.read_text().split("\n")[:4] == ["a in", "a out", "b in", "b out"]
