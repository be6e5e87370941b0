"""The quick form of ``make gate``: every core synthesised by Yosys for ECP5 and its
netlist simulated with the cell models against the bit-exact model (``make gate``
runs 100,000 vectors each): the test asserts on the comparison itself. At the wide
format (every product split over blocks) the two cores whose products take every
split shape (two limbs by two, three by one): the ECP5 path of hdl/ts_mulw.v."""

from __future__ import annotations

import pytest

from tanspace.model.spec import DEFAULT, WIDE
from tanspace.registry import CORES, get_design, role
from tanspace.synth.gate import check_gate


@pytest.mark.sim
@pytest.mark.parametrize("variant", CORES)
def test_netlist_matches_the_model(variant):
    res = check_gate(get_design(variant), DEFAULT, 3000, seed=5, log=lambda _m: None, jobs=1)
    assert (res.vectors, res.outputs, res.mismatches) == (3000, 3000, 0)


@pytest.mark.sim
@pytest.mark.parametrize("core_role", ["baseline", "pole_safe"])
def test_netlist_at_the_wide_format_matches_the_model(core_role):
    res = check_gate(role(core_role), WIDE, 3000, seed=5, log=lambda _m: None, jobs=1)
    assert (res.vectors, res.outputs, res.mismatches) == (3000, 3000, 0)
