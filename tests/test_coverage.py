"""The regression's functional-coverage merge: bins summed across builds, empty
merged bins reported, and runs of one selected test reported but not gated."""

import json

from tanspace.sim.coverage import merge_functional


def _write(path, variant, sim, groups, complete=True):
    path.write_text(
        json.dumps(
            {"family": "f9", "variant": variant, "sim": sim, "spec": "width=16", "complete": complete, "groups": groups}
        )
    )
    return path


def test_bins_sum_across_builds_and_empty_ones_are_named(tmp_path):
    a = _write(tmp_path / "a.json", "pipe", "icarus", {"band": {"low": 3, "high": 0, "mid": 0}})
    b = _write(tmp_path / "b.json", "fig2", "verilator", {"band": {"low": 1, "high": 5, "mid": 0}})
    text, empty = merge_functional([a, b])
    assert empty == ["f9 / band: mid"]
    assert "2/3 bins hit (low=4, high=5, mid=0)" in text
    assert "fig2, pipe on icarus and verilator" in text


def test_single_test_runs_are_reported_not_gated(tmp_path):
    a = _write(tmp_path / "a.json", "pipe", "icarus", {"band": {"low": 3, "high": 0}}, complete=False)
    text, empty = merge_functional([a])
    assert empty == [] and "not gated" in text and "high=0" in text
    b = _write(tmp_path / "b.json", "pipe", "verilator", {"band": {"low": 1, "high": 0}})
    assert merge_functional([a, b])[1] == ["f9 / band: high"]
