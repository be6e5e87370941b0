"""The pytest side of every testbench: build one (simulator, core, format set) in its
own folder and run the core's cocotb test module on it (cocotb-test). No cocotb
import here, so collecting the regression stays cheap."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tanspace.registry import Sideband


def run_regression(sim: str, variant: str, spec_name: str, sideband: Sideband | None = None) -> None:
    """Run ``variant``'s testbench (with ``sideband``: tb.test_axis through its AXI4-Stream
    face); a failure raises with the first failing test's message."""
    from tanspace.model.spec import parse_spec
    from tanspace.registry import get_design
    from tanspace.sim.build import run_testbench

    seed = int(os.environ["SEED"]) if os.environ.get("SEED") else None
    run_testbench(
        sim,
        get_design(variant),
        parse_spec(spec_name),
        seed=seed,
        # unset: each simulator's own count (tb.bench.VECTORS_ON)
        extra_env={"TS_VECTORS": os.environ["TS_VECTORS"]} if os.environ.get("TS_VECTORS") else None,
        sideband=sideband,
    )


def rtl_regression(module: str):
    """Decorate a unit's pytest function ``f(sim, variant, spec_name)``: the ``sim``
    mark, every core the registry tests with ``module`` (its ``__name__``), every named
    format set (spec.NAMED), on Icarus and Verilator, each in its own build folder."""
    import pytest

    from tanspace.model.spec import NAMED
    from tanspace.registry import cores_tested_by

    def decorate(fn):
        for mark in (
            pytest.mark.parametrize("sim", ["icarus", "verilator"]),
            pytest.mark.parametrize("variant", cores_tested_by(module)),
            pytest.mark.parametrize("spec_name", list(NAMED)),
            pytest.mark.sim,
        ):
            fn = mark(fn)
        return fn

    return decorate
