"""Where the time goes (tanspace/timing.py): records from several processes sum per kind
of work and tool, a session sees only its own, and a line cut short is skipped."""

import json
import time

from tanspace import timing


def test_records_sum_per_work_and_tool(tmp_path, monkeypatch):
    monkeypatch.setattr(timing, "TIMING", tmp_path)
    t0 = time.time()
    timing.record("cocotb", "icarus", "build", 2.0)
    timing.record("cocotb", "icarus", "run", 5.0)
    timing.record("synth", "nextpnr", "run", 7.5, "robust_w16_r10mid")
    (tmp_path / "999999.jsonl").write_text(
        json.dumps({"t": t0 - 3600, "work": "old", "tool": "x", "phase": "run", "s": 1e6})
        + "\n"
        + json.dumps({"t": time.time(), "work": "cocotb", "tool": "icarus", "phase": "run", "s": 1.0})
        + "\n"
        + '{"t": 1, "wo'  # a process killed mid-line
    )
    recs = timing.records(t0)
    assert len(recs) == 4  # the hour-old record is another session's
    text = timing.table(recs, wall=10.0, workers=2)
    assert "| cocotb | icarus | 3 | 2 | 6 | 8 |" in text
    assert "| synth | nextpnr | 1 | 0 | 8 | 8 |" in text  # 7.5 s, to the even second
    assert "| all recorded | | 4 | | | 16 |" in text
    assert "the rest of 2 processes x 10 s wall" in text
    # with the seconds the workers spent in tests: the rest split into theirs and the time between
    split = timing.table(recs, wall=10.0, workers=2, in_tests=18.5)
    assert "| the rest of the 18 s in tests: model tests, Python | | | | | 3 |" in split
    assert "| the rest of 2 processes x 10 s wall: between tests (start, collection, the end) | | | | | 2 |" in split
    # the slowest single runs, named where the tool said what it ran
    assert text.splitlines()[-1] == (
        "the 4 slowest runs: 7.5 s synth nextpnr run of robust_w16_r10mid; 5.0 s cocotb icarus run; "
        "2.0 s cocotb icarus build; 1.0 s cocotb icarus run"
    )


def test_a_timed_block_that_raises_is_recorded(tmp_path, monkeypatch):
    monkeypatch.setattr(timing, "TIMING", tmp_path)
    t0 = time.time()
    try:
        with timing.timed("formal", "sby", "run"):
            raise RuntimeError("the proof's tool failed")
    except RuntimeError:
        pass
    assert [r["work"] for r in timing.records(t0)] == ["formal"]
