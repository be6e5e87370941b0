"""The regression's functional-coverage merge (cocotb-coverage databases, one per
build): bins summed across builds, empty merged bins reported, and runs of one
selected test reported but not gated."""

import json

from tanspace.sim.build import FUNCOV, FUNCOV_XML
from tanspace.sim.coverage import merge_functional


def _write(folder, variant, sim, groups, complete=True):
    """A build's funcov.json and the cocotb-coverage database beside it (as
    ``export_to_xml`` writes it: a ``top`` root, the family, its coverpoints)."""
    folder.mkdir(parents=True)
    names = {g: f"f9.{g}" for g in groups}
    points = []
    for g, bins in groups.items():
        rows = "".join(
            f'<bin{i} bin="{b}" hits="{c}" abs_name="top.f9.{g}.bin{i}" />' for i, (b, c) in enumerate(bins.items())
        )
        hit = sum(1 for c in bins.values() if c)
        points.append(
            f'<{g} size="{len(bins)}" coverage="{hit}" abs_name="top.f9.{g}" weight="1" at_least="1">{rows}</{g}>'
        )
    size, cov = sum(len(b) for b in groups.values()), sum(1 for b in groups.values() for c in b.values() if c)
    xml = f'<top abs_name="top" size="{size}" coverage="{cov}"><f9 size="{size}" coverage="{cov}" abs_name="top.f9">'
    (folder / FUNCOV_XML).write_text(xml + "".join(points) + "</f9></top>")
    meta = {"family": "f9", "variant": variant, "sim": sim, "spec": "width=16", "complete": complete, "groups": names}
    (folder / FUNCOV).write_text(json.dumps(meta))
    return folder / FUNCOV


def test_bins_sum_across_builds_and_empty_ones_are_named(tmp_path):
    a = _write(tmp_path / "a", "pipe", "icarus", {"band": {"low": 3, "high": 0, "mid": 0}})
    b = _write(tmp_path / "b", "fig2", "verilator", {"band": {"low": 1, "high": 5, "mid": 0}})
    text, empty = merge_functional([a, b])
    assert empty == ["f9 / band: mid"]
    assert "2/3 bins hit (low=4, high=5, mid=0)" in text
    assert "fig2, pipe on icarus and verilator" in text


def test_single_test_runs_are_reported_not_gated(tmp_path):
    a = _write(tmp_path / "a", "pipe", "icarus", {"band": {"low": 3, "high": 0}}, complete=False)
    text, empty = merge_functional([a])
    assert empty == [] and "not gated" in text and "high=0" in text
    b = _write(tmp_path / "b", "pipe", "verilator", {"band": {"low": 1, "high": 0}})
    assert merge_functional([a, b])[1] == ["f9 / band: high"]
