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


def test_generated_files_from_many_threads_on_a_fresh_build_folder(tmp_path, monkeypatch):
    """Synthesis runs designs in threads, and each asks for the generated files: on a
    fresh build folder, eight threads at once all get complete files and leave no
    temporary ones (two writers of one image once shared a temporary name)."""
    import threading
    from concurrent.futures import ThreadPoolExecutor

    import tanspace.sim.generated as gen
    from tanspace.model.spec import NAMED

    monkeypatch.setattr(gen, "BUILD", tmp_path / "alone")
    alone_roms, alone_inc = gen.generated(NAMED["narrow"])
    want = {p.name: p.read_text() for p in [*alone_roms.values(), alone_inc / "tanspace_spec.vh"]}
    for attempt in range(3):
        monkeypatch.setattr(gen, "BUILD", tmp_path / f"fresh{attempt}")
        start = threading.Barrier(8)

        def one(start=start):
            start.wait()
            return gen.generated(NAMED["narrow"])

        with ThreadPoolExecutor(max_workers=8) as pool:
            results = [f.result() for f in [pool.submit(one) for _ in range(8)]]
        roms, inc = results[0]
        got = {p.name: p.read_text() for p in [*roms.values(), inc / "tanspace_spec.vh"]}
        assert got.keys() == want.keys()
        for name, text in got.items():  # the include names its images by path: compare without it
            assert text.replace(str(tmp_path / f"fresh{attempt}"), "") == want[name].replace(
                str(tmp_path / "alone"), ""
            ), name
        left = [p.name for p in (tmp_path / f"fresh{attempt}").rglob("*") if p.name.endswith(".tmp")]
        assert left == []
