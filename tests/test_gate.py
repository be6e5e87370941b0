"""The quick form of ``make gate``: every core synthesised by Yosys for ECP5 and its
netlist simulated with the cell models against the bit-exact model (``make gate``
runs 100,000 vectors each): the test asserts on the comparison itself. At the wide
format (every product split over blocks) the two cores whose products take every
split shape (two limbs by two, three by one): the ECP5 path of hdl/ts_mulw.v. And
every table's image in the netlist's block RAMs, bit for bit."""

from __future__ import annotations

import json

import pytest

from tanspace.model.spec import DEFAULT, WIDE
from tanspace.registry import CORES, get_design, role
from tanspace.sim.generated import generated
from tanspace.synth.ecp5 import cells_of, netlist, read_image
from tanspace.synth.gate import check_gate


@pytest.mark.sim
@pytest.mark.parametrize("variant", CORES)
def test_netlist_matches_the_model(variant):
    """3,000 vectors through the netlist give the model's outputs; every LUT4 and
    TRELLIS_FF Yosys counted in it went to the simulator as statements
    (tanspace.synth.cells): none missed by the rewrite, none left to the model."""
    res = check_gate(get_design(variant), DEFAULT, 3000, seed=5, log=lambda _m: None, jobs=1)
    assert (res.vectors, res.outputs, res.mismatches) == (3000, 3000, 0)
    counted = cells_of(get_design(variant), DEFAULT, "core")
    assert res.as_statements == {k: n for k, n in counted.items() if k in ("LUT4", "TRELLIS_FF")}


@pytest.mark.sim
@pytest.mark.parametrize("core_role", ["baseline", "pole_safe"])
def test_netlist_at_the_wide_format_matches_the_model(core_role):
    res = check_gate(role(core_role), WIDE, 3000, seed=5, log=lambda _m: None, jobs=1)
    assert (res.vectors, res.outputs, res.mismatches) == (3000, 3000, 0)


DP16KD_ROWS, DP16KD_ROW_BITS = 64, 320  # INITVAL_00 .. INITVAL_3F, 16 slots of 20 bits


def words_per_row(mode: int) -> int:
    """Words of ``mode`` bits (18 or 9) in one INITVAL: 18 data bits in each 20-bit slot."""
    return DP16KD_ROW_BITS // 20 * 18 // mode


def dp16kd_words(params: dict[str, str]) -> tuple[int, tuple[int, ...]]:
    """A DP16KD's contents from its INITVALs (Yosys JSON: binary strings): (port width,
    every word in address order); 18-bit words sit in the 20-bit slots, 9-bit ones two a slot."""
    mode = int(params["DATA_WIDTH_A"], 2)
    per_row = words_per_row(mode)
    words = []
    for r in range(DP16KD_ROWS):
        row = int(params[f"INITVAL_{r:02X}"], 2)
        for k in range(per_row):
            words.append((row >> ((k * mode // 18) * 20 + (k * mode) % 18)) & ((1 << mode) - 1))
    return mode, tuple(words)


def table_blocks(words: list[int], word_bits: int) -> set[tuple[int, tuple[int, ...]]]:
    """The DP16KD contents a table of ``words`` takes: 1024 x 18 blocks up to 1024 words,
    2048 x 9 ones above; block b holds bits [b*mode, b*mode + mode) of every word, zeros past the table."""
    mode = 18 if len(words) <= 1024 else 9
    depth = DP16KD_ROWS * words_per_row(mode)
    padded = words + [0] * (depth - len(words))
    return {(mode, tuple((w >> (b * mode)) & ((1 << mode) - 1) for w in padded)) for b in range(-(-word_bits // mode))}


@pytest.mark.sim
@pytest.mark.parametrize("variant", [v for v in CORES if get_design(v).tables])
def test_netlist_block_rams_hold_the_tables_bit_for_bit(variant):
    """Every DP16KD of the core's netlist holds a slice of one of its tables, and every
    slice of every table is in one, word for word against the image in build/rom/
    (unpacked here, not by Yosys, whose constant functions computed ts_rom's INITVALs):
    every table bit reaches the bitstream, whichever addresses the vectors touch."""
    design = get_design(variant)
    roms, _ = generated(DEFAULT)
    expect: set[tuple[int, tuple[int, ...]]] = set()
    for table in design.tables:
        bits = design.table_words(table, DEFAULT)
        value, n = read_image(roms[table], bits)
        expect |= table_blocks([(value >> (k * bits)) & ((1 << bits) - 1) for k in range(n)], bits)
    net = json.loads(netlist(design, DEFAULT).with_suffix(".json").read_text())["modules"]
    got = [dp16kd_words(c["parameters"]) for m in net.values() for c in m["cells"].values() if c["type"] == "DP16KD"]
    assert got, f"{variant}: no DP16KD in the netlist"
    stray = [k for k, block in enumerate(got) if block not in expect]
    assert not stray, f"{variant}: DP16KD {stray} hold no slice of {', '.join(design.tables)}"
    missing = expect - set(got)
    assert not missing, f"{variant}: {len(missing)} slices of {', '.join(design.tables)} are in no DP16KD"
