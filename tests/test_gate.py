"""The quick form of ``make gate``: one core per family (pipe, tbn, robust) synthesised
by Yosys for ECP5 and its netlist simulated with the cell models against the
bit-exact model (``make gate`` runs every core on 100,000 vectors)."""

from __future__ import annotations

import pytest

from tanspace.model.spec import DEFAULT
from tanspace.registry import get_design
from tanspace.synth.gate import check_gate


@pytest.mark.sim
@pytest.mark.parametrize("variant", ["pipe", "tbn", "robust"])
def test_netlist_matches_the_model(variant):
    lines: list[str] = []
    check_gate(get_design(variant), DEFAULT, 3000, seed=5, log=lines.append, jobs=1)
    assert "bit-exact" in lines[-1]
