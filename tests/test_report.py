"""The report's quick form: it runs end to end, and its numbers are the
models' numbers (one recomputed here independently)."""

import json

import numpy as np
import pytest

from tanspace.cli import main
from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.metrics import angle_deg
from tanspace.model.spec import Spec
from tanspace.report.build import DATA, rewrite, run
from tanspace.report.cost import pareto
from tanspace.report.data import ReportData
from tanspace.report.sweep import make_set


@pytest.mark.sim
def test_quick_report(tmp_path):
    path = run(tmp_path, form="quick", log=lambda *_: None)
    text = path.read_text()
    for section in (
        "## The datapaths at the default formats",
        "## Accuracy over the sweep",
        "## Error against |Ny|",
        "## Meshes: formula (9) on content with its own UV frames",
        "## Simulation speed",
        "## What the data support",
    ):
        assert section in text
    for png in ("error_vs_ny.png", "error_vs_width.png"):
        assert (tmp_path / "report" / png).stat().st_size > 1000
    data = json.loads((tmp_path / DATA).read_text())  # strict JSON: json.loads takes no NaN here either
    row = next(r for r in data["accuracy"]["f9"] if r["spec"]["width"] == 16 and r["spec"]["rom_sample"] == "mid")
    # recompute the p99.9 of formula (9) at W=16 on the same seeded set
    vs = make_set("sphere", 10_000, seed=100)
    spec = Spec()
    out = dequantize(f9_fixed(quantize(vs.a, spec), quantize(vs.n, spec), spec), spec.frac_bits)
    p999 = float(np.percentile(angle_deg(out, vs.ref), 99.9))
    assert row["stats"]["sphere"]["p999"] == pytest.approx(p999, rel=1e-12)
    assert f"{p999:.3g}" in text
    assert data["measured"]["pipe"]["cycles_per_vector"] < 1.01
    mirrored = next(m for m in data["meshes"] if m["name"] == "mirrored")
    assert mirrored["counts"]["conflicting_with_flip"] == 0 < mirrored["counts"]["conflicting_without_flip"]
    assert ("pipe", "mesh") in ReportData.load(tmp_path / DATA).renders
    # the report is a function of its data: rewritten from the saved file, it is the same text
    again = rewrite(tmp_path / "again", tmp_path / DATA)
    assert again.read_text() == text
    ReportData.load(tmp_path / DATA).save(tmp_path / "copy.json")
    assert (tmp_path / "copy.json").read_text() == (tmp_path / DATA).read_text()


def test_rewrite_from_missing_or_bad_data_is_a_clear_error(tmp_path, capsys):
    assert main(["sweep", "--from-data", str(tmp_path / "nope.json"), "--out", str(tmp_path)]) == 2
    assert "nope.json: no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": 0}')
    assert main(["sweep", "--from-data", str(bad), "--out", str(tmp_path)]) == 2
    assert "bad.json: not a report data file" in capsys.readouterr().err


def test_pareto_front():
    pts = np.array([[1.0, 5.0], [2.0, 1.0], [2.0, 6.0], [0.5, 9.0], [1.0, 5.0]])
    np.testing.assert_equal(pareto(pts), [True, True, False, True, True])


def test_pareto_dominance_with_ties():
    """A point that ties another in one column and loses in the other is dominated; equal
    points dominate neither each other."""
    pts = np.array([[1.0, 2.0], [1.0, 3.0], [4.0, 1.0], [4.0, 1.0]])
    np.testing.assert_equal(pareto(pts), [True, False, True, True])


def test_every_swept_field_changes_its_core():
    """Each family's accuracy sweep varies fields its core reads: one step of each
    changes the core's bit-exact outputs on the uniform sphere (a field the core does
    not read, swept, would give the same row twice under two names)."""
    from dataclasses import replace

    from tanspace.model.spec import DEFAULT
    from tanspace.model.vectorsets import unit_sphere
    from tanspace.registry import families, family_design

    rng = np.random.default_rng(3)
    a, n = unit_sphere(4000, rng), unit_sphere(4000, rng)
    for family in families():
        design = family_design(family)
        base = design.outputs(design.blocks_of(DEFAULT, A=a, N=n), DEFAULT)
        for name in design.sweep:
            value = getattr(DEFAULT, name)
            other = value + 1 if isinstance(value, int) else next(v for v in ("left", "mid", "minimax") if v != value)
            spec = replace(DEFAULT, **{name: other})
            out = design.outputs(design.blocks_of(spec, A=a, N=n), spec)
            assert not np.array_equal(out, base), f"{family}: sweeping {name} leaves {design.name}'s outputs alike"


def test_two_report_data_files_compare_figure_by_figure_timings_left_out(tmp_path, capsys):
    """tanspace.report.compare: a run's times and cache states are not figures; a NaN
    equals a NaN; a figure that differs is named by its path, exit 1."""
    from tanspace.report.compare import main as compare

    a = {"seconds": 3600.0, "synth": [{"lut4": 388, "fmax_mhz": {"6": 236.3}, "cached": False}], "p": float("nan")}
    b = {"seconds": 1200.0, "synth": [{"lut4": 388, "fmax_mhz": {"6": 236.3}, "cached": True}], "p": float("nan")}
    (tmp_path / "a.json").write_text(json.dumps(a))
    (tmp_path / "b.json").write_text(json.dumps(b))
    assert compare([str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 0
    b["synth"][0]["fmax_mhz"]["6"] = 236.4
    (tmp_path / "b.json").write_text(json.dumps(b))
    assert compare([str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 1
    out = capsys.readouterr().out
    assert "synth[0].fmax_mhz.6: 236.3 | 236.4" in out and "1 figures differ" in out
    assert compare([str(tmp_path / "a.json"), str(tmp_path / "nope.json")]) == 2
