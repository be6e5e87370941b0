"""The regression's functional-coverage merge (cocotb-coverage databases, one per
build): bins summed across builds, empty merged bins reported, and runs of one
selected test reported but not gated."""

import json

import pytest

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


def test_counted_samples_leave_the_database_sampling_each_would(tmp_path, monkeypatch):
    """tb.coverage counts a bench's samples and puts them into cocotb-coverage's database
    at once: the hits, every level's coverage and the exported XML are those of sampling
    each hit through cocotb-coverage's own CoverPoint, over several flushes (a bench flushes
    after each of its tests, and exports at its last) and with bins never hit."""
    import random

    from cocotb_coverage.coverage import CoverPoint, coverage_db, coverage_section

    from tb.coverage import Coverage

    rng = random.Random(7)
    groups = {"entry": [str(i) for i in range(64)], "band": ["low", "mid", "high"]}
    counted = Coverage("counted_check", groups)
    sampled = {}
    for g, bins in {**groups, "stall pattern": counted.bins["stall pattern"]}.items():
        point = CoverPoint(f"sampled_check.{counted.names[g].split('.', 1)[1]}", xf=lambda key: key, bins=bins)
        sampled[g] = coverage_section(point)(lambda key: None)
    monkeypatch.setenv("TS_FUNCOV_DIR", str(tmp_path))
    for round_ in range(3):
        for _ in range(40):
            g = rng.choice(list(sampled))
            key = rng.choice(counted.bins[g][: len(counted.bins[g]) - 1])  # the last bin of each stays empty
            n = rng.choice([0, 1, 1, 5, 300])
            counted.add(g, key, n)
            for _ in range(n):
                sampled[g](key)
        # a run of every test exports at its last only
        counted.save(last=round_ == 2)
        assert (tmp_path / FUNCOV_XML).exists() == (round_ == 2)
        for name in counted.names.values():
            twin = coverage_db[name.replace("counted_check.", "sampled_check.", 1)]
            assert coverage_db[name].detailed_coverage == twin.detailed_coverage
            assert coverage_db[name].coverage == twin.coverage
        assert coverage_db["counted_check"].coverage == coverage_db["sampled_check"].coverage
        assert coverage_db["counted_check"].size == coverage_db["sampled_check"].size
    xml = (tmp_path / FUNCOV_XML).read_text()
    for name in ("top", "counted_check"):
        assert name in xml
    never = [
        f"{g}: {b}"
        for g, name in counted.names.items()
        for b, hits in coverage_db[name.replace("counted_check.", "sampled_check.", 1)].detailed_coverage.items()
        if hits == 0
    ]
    assert counted.empty() == never and all(f"{g}: {bins[-1]}" in never for g, bins in counted.bins.items())
    coverage_db.export_to_xml(filename=str(tmp_path / "both.xml"))
    text = (tmp_path / "both.xml").read_text()
    counted_part = text[text.index("<counted_check") : text.index("</counted_check>")]
    sampled_part = text[text.index("<sampled_check") : text.index("</sampled_check>")]
    assert counted_part.replace("counted_check", "X") == sampled_part.replace("sampled_check", "X")
    with pytest.raises(KeyError, match="no bin"):
        counted.add("band", "nowhere")
    with pytest.raises(ValueError, match="-1"):
        counted.add("band", "low", -1)
