"""Simulation speed of each path on one set of vectors, in vectors/s, every
output checked against the model: the NumPy model, the cocotb streaming path
(tb/test_speed.py: one falling-edge await per cycle) and the batch path, on
Icarus and Verilator. Builds are excluded from the timings (they are cached)."""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import numpy as np

from tanspace.model.spec import Spec
from tanspace.registry import Design
from tanspace.sim.batch import BatchSim
from tanspace.sim.build import run_testbench


def model_rate(rows: np.ndarray, variant: Design, spec: Spec) -> float:
    vectors = variant.vectors_from_rows(rows, spec)
    t0 = time.perf_counter()
    variant.outputs(vectors, spec)
    return len(rows) / (time.perf_counter() - t0)


def streaming_rate(sim: str, variant: Design, spec: Spec, rows: np.ndarray) -> float:
    # the test times itself, inside the simulation: the build is not in the figure
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "rows.npy", Path(tmp) / "rate.json"
        np.save(src, rows)
        run_testbench(
            sim, variant, spec, module="tb.test_speed", extra_env={"TS_SPEED_IN": str(src), "TS_SPEED_OUT": str(dst)}
        )
        if not dst.exists():
            raise RuntimeError(f"the streaming run on {sim} wrote no rate")
        got = json.loads(dst.read_text())
    return got["vectors"] / got["seconds"]


def batch_rate(sim: str, variant: Design, spec: Spec, rows: np.ndarray) -> float:
    vectors = variant.vectors_from_rows(rows, spec)
    res = BatchSim(variant, spec, sim).run(vectors)  # built before, outside the timing
    return len(rows) / res.sim_seconds


def all_rates(variant: Design, spec: Spec, rows: np.ndarray) -> list[tuple[str, float]]:
    return [
        ("NumPy bit-exact model", model_rate(rows, variant, spec)),
        ("cocotb streaming, Icarus", streaming_rate("icarus", variant, spec, rows)),
        ("cocotb streaming, Verilator", streaming_rate("verilator", variant, spec, rows)),
        ("batch path, Icarus", batch_rate("icarus", variant, spec, rows)),
        ("batch path, Verilator", batch_rate("verilator", variant, spec, rows)),
    ]
