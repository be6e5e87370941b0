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

from .model.spec import Spec
from .rtl import run_batch
from .simbuild import build, run_tests
from .variants import Variant, model_outputs


def model_rate(rows: np.ndarray, variant: Variant, spec: Spec) -> float:
    blocks = [rows[:, i : i + 3] for i in range(0, rows.shape[1], 3)]
    t0 = time.perf_counter()
    model_outputs(blocks, variant, spec)
    return len(rows) / (time.perf_counter() - t0)


def streaming_rate(sim: str, variant: Variant, spec: Spec, rows: np.ndarray) -> float:
    from cocotb_tools.runner import get_results

    runner, bdir = build(sim, variant, spec)
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "rows.npy", Path(tmp) / "rate.json"
        np.save(src, rows)
        res = run_tests(
            runner,
            sim,
            variant,
            spec,
            bdir,
            "test_speed",
            extra_env={"TS_SPEED_IN": str(src), "TS_SPEED_OUT": str(dst)},
            log_file=bdir / "speed.log",
        )
        _, failed = get_results(res)
        if failed or not dst.exists():
            raise RuntimeError(f"the streaming run on {sim} failed ({res})")
        got = json.loads(dst.read_text())
    return got["vectors"] / got["seconds"]


def batch_rate(sim: str, variant: Variant, spec: Spec, rows: np.ndarray) -> float:
    blocks = [rows[:, i : i + 3] for i in range(0, rows.shape[1], 3)]
    run_batch([b[:1] for b in blocks], variant, spec, sim=sim)  # compile outside the timing
    res = run_batch(blocks, variant, spec, sim=sim)
    return len(rows) / res.sim_seconds


def all_rates(variant: Variant, spec: Spec, rows: np.ndarray) -> list[tuple[str, float]]:
    return [
        ("NumPy bit-exact model", model_rate(rows, variant, spec)),
        ("cocotb streaming, Icarus", streaming_rate("icarus", variant, spec, rows)),
        ("cocotb streaming, Verilator", streaming_rate("verilator", variant, spec, rows)),
        ("batch path, Icarus", batch_rate("icarus", variant, spec, rows)),
        ("batch path, Verilator", batch_rate("verilator", variant, spec, rows)),
    ]
