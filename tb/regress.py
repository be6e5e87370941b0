"""The pytest side of every testbench: build one (simulator, variant, format
set) in its own folder and run a cocotb test module on it. No cocotb import
here, so collecting the regression stays cheap."""

from __future__ import annotations

import os


def run_regression(sim: str, variant: str, spec_name: str, module: str) -> None:
    from tanspace.model.spec import parse_spec
    from tanspace.simbuild import build, run_tests
    from tanspace.variants import get_variant

    v, spec = get_variant(variant), parse_spec(spec_name)
    runner, bdir = build(sim, v, spec)
    seed = int(os.environ["SEED"]) if os.environ.get("SEED") else None
    run_tests(
        runner, sim, v, spec, bdir, module, seed=seed, extra_env={"TS_VECTORS": os.environ.get("TS_VECTORS", "3000")}
    )
