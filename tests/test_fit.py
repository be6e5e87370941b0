"""tanspace fit: the budget's forms, the cost model against synthesis, the search's safety
on a scene that needs less than the sphere's vector sets, the render check, the errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tanspace.fit.budget import Budget, BudgetError, figures, parse_budget
from tanspace.fit.pixels import collect, judge
from tanspace.fit.search import Judge, fit_core
from tanspace.fit.space import cost, formats, table_blocks
from tanspace.maps import default_map
from tanspace.model.metrics import angle_deg
from tanspace.model.spec import parse_spec
from tanspace.registry import get_design
from tanspace.render.scenes import SCENES, Request
from tanspace.report.sweep import UNIFORM, design_output, make_set

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("lsb=1", Budget(lsb=1)),
        ("lsb=1,p=99.9", Budget(lsb=1, p=99.9)),
        ("deg=0.05", Budget(deg=0.05)),
        (" lsb=2 , deg=0.1 , p=99 ", Budget(lsb=2, deg=0.1, p=99.0)),
        ("lsb=1,ref=truth", Budget(lsb=1, ref="truth")),
    ],
)
def test_budget_forms(text, want):
    assert parse_budget(text) == want
    assert parse_budget(want.text) == want


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("lsb=1,q=3", "'q=3': expected lsb=N"),
        ("lsb=x", "lsb=x: expected a whole number"),
        ("deg=-1", "deg=-1: expected degrees above 0"),
        ("lsb=1,p=0", "p=0: expected a percentage"),
        ("p=99", "bounds nothing"),
        ("lsb=1,lsb=2", "lsb given twice"),
        ("lsb=1,ref=mine", "ref=mine: expected one of tbn, truth"),
    ],
)
def test_bad_budgets_say_what_is_wrong(text, says):
    with pytest.raises(BudgetError, match=says.replace("(", r"\(")):
        parse_budget(text)


def test_a_percentile_allows_the_pixels_it_leaves_out():
    b = Budget(lsb=1, p=99.0)
    assert b.allowed(1000) == 10 and Budget(lsb=1).allowed(10**6) == 0
    lsb = np.array([0, 1, 2, 1] * 25, dtype=np.int16)  # 25 of 100 pixels at 2 levels
    f = figures(Budget(lsb=1, p=75.0), lsb, np.zeros(100))
    assert (f["broken"], f["allowed"], f["holds"]) == (25, 25, True)
    assert not figures(Budget(lsb=1, p=76.0), lsb, np.zeros(100))["holds"]


def _synthesised() -> list[tuple[str, dict, dict]]:
    data = json.loads((ROOT / "docs" / "report" / "data.json").read_text())  # the committed report's
    return [(e["design"], e["spec"], e["result"]) for e in data["synth"] if e["result"].get("face", "core") == "core"]


def test_the_block_ram_count_is_what_synthesis_placed():
    """Every format the report synthesised: the cost model's DP16KD count is Yosys's."""
    entries = _synthesised()
    assert len(entries) > 20
    for name, spec_d, res in entries:
        d = get_design(name, include_synth_only=True)
        spec = parse_spec(",".join(f"{k}={v}" for k, v in spec_d.items()))
        assert cost(d, spec).dp16kd == res["dp16kd"], f"{name} {res['spec']}"
    assert table_blocks(1024, 18) == 1 and table_blocks(2048, 29) == 4 and table_blocks(256, 18) == 1


def test_the_multiplier_estimate_orders_formats_as_synthesis_does():
    """Per core, a format the estimate puts above another never has fewer MULT18X18D
    blocks after synthesis (the estimate orders; the winners' figures are synthesised)."""
    by_core: dict[str, list[tuple[int, int]]] = {}
    for name, spec_d, res in _synthesised():
        spec = parse_spec(",".join(f"{k}={v}" for k, v in spec_d.items()))
        by_core.setdefault(name, []).append(
            (cost(get_design(name, include_synth_only=True), spec).mult18, res["mult18"])
        )
    for name, pairs in by_core.items():
        for est_a, real_a in pairs:
            for est_b, real_b in pairs:
                if est_a < est_b:
                    assert real_a <= real_b, f"{name}: estimate {est_a} < {est_b}, synthesis {real_a} > {real_b}"


def _pixels(scene: str, size: int, blocks: tuple[str, ...]):
    prepared = SCENES[scene].ready(Request(nmap=default_map(size, size), size=(size, size), log=lambda _m: None))
    return collect(prepared, blocks, log=lambda _m: None)


def test_the_search_is_safe_where_the_scene_needs_less_than_the_sphere():
    """On the wall, formula (9) reads one ROM entry (N is constant): the cheapest format
    that holds deg=0.1,p=99 there has a far smaller table than the narrowest that holds it on
    the sphere's uniform vector set. Every format cheaper than the search's winner is
    measured on every pixel and fails; the winner, measured so, holds; and the search
    judged fewer formats than there are."""
    design, budget = get_design("pipe"), Budget(deg=0.1, p=99.0)
    px = _pixels("wall", 48, design.blocks)
    found = fit_core(design, Judge({design.blocks: px}, budget), log=lambda _m: None)
    specs = formats(design)
    assert found.winner is not None and found.tried < len(specs)
    k = specs.index(found.winner)
    assert judge(px, design, found.winner, budget, full=True).passes
    for spec in specs[:k]:
        assert not judge(px, design, spec, budget, full=True).passes, f"{spec.tag} holds, yet the search passed it"
    # the sphere's vector set: the first format in the same order with 99% of its angles within 0.1 deg
    vs = make_set(UNIFORM, 4000, seed=7)
    sphere_pick = None
    for spec in specs:
        ref = vs.quantised(spec)[2]
        ang = angle_deg(design_output("f9", vs, spec), ref)
        if np.mean(np.nan_to_num(ang, nan=180.0) > budget.deg) <= 0.01:
            sphere_pick = spec
            break
    assert sphere_pick is not None
    assert specs.index(sphere_pick) > k and sphere_pick.rom_addr_bits > found.winner.rom_addr_bits


def _tanspace(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "tanspace.cli", *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )


def test_fit_render_holds_for_the_winner_and_breaks_for_the_cheaper(tmp_path):
    """The verb end to end on a small wall: the table, fit.json, and --render's check
    from the RTL renders' own stats (the winner holds the budget, the cheaper one breaks it)."""
    out = tmp_path / "fit"
    r = _tanspace(
        "fit", "--scene", "wall", "--map-size", "48x48", "--budget", "lsb=1", "--cores", "pipe", "--no-synth",
        "--render", "--sim", "icarus", "--out", str(out), cwd=ROOT,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "cheapest on wall: pipe at " in r.stdout
    res = json.loads((out / "bricks" / "wall" / "fit.json").read_text())
    assert res["cheapest"]["core"] == "pipe"
    winner, cheaper = res["render"]["winner"], res["render"]["cheaper"]
    assert winner["holds"] and winner["broken"] == 0 and winner["pixels"] == 48 * 48
    assert cheaper is not None and not cheaper["holds"] and cheaper["broken"] > 0
    stats = json.loads((Path(winner["folder"]) / "stats.json").read_text())
    assert stats["mismatches"] == 0 and stats["budget"]["holds"]
    assert res["cores"][0]["winner"]["broken"] == winner["broken"]


@pytest.mark.parametrize(
    ("args", "code", "says"),
    [
        (("--budget", "lsb=1,q=1"), 2, "'q=1': expected lsb=N"),
        (("--budget", "lsb=1", "--cores", "pipe,nope"), 2, "--cores 'pipe,nope': expected names of"),
        (
            ("--scene", "floor", "--budget", "lsb=1", "--cores", "pipe"),
            1,
            "no format of pipe meets lsb=1; the best found",
        ),
        (("--scene", "wall", "--budget", "lsb=0", "--cores", "robust_u"), 1, "no format of robust_u meets lsb=0"),
        (("--budget", "lsb=1", "--min-rate", "100"), 2, "--min-rate 100: expected Mvectors/s above 0, and synthesis"),
    ],
)
def test_bad_fits_are_one_line_with_the_contract_code(tmp_path, args, code, says):
    r = _tanspace("fit", "--map-size", "32x32", "--no-synth", "--out", str(tmp_path), *args, cwd=ROOT)
    assert r.returncode == code, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert says in last and "Traceback" not in r.stderr
