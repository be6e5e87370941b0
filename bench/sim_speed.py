"""Simulation speed on one set of vectors, in vectors/s: the NumPy model, the
cocotb streaming path (Icarus, Verilator) and the batch path (Icarus,
Verilator). Every path checks every output against the model.

Run: ``python bench/sim_speed.py [--variant pipe] [--m 100000]`` (``make bench``).
Build time is excluded (builds are cached; the first run compiles).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from tanspace.model.fixed import quantize
from tanspace.model.spec import parse_spec
from tanspace.rtl import run_batch
from tanspace.simbuild import build, run_tests
from tanspace.variants import get_variant, model_outputs
from tanspace.vectorsets import pairs


def streaming(sim: str, variant, spec, rows: np.ndarray) -> float:
    runner, bdir = build(sim, variant, spec)
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "rows.npy", Path(tmp) / "rate.json"
        np.save(src, rows)
        from cocotb_tools.runner import get_results

        res = run_tests(
            runner,
            sim,
            variant,
            spec,
            bdir,
            "test_speed",
            extra_env={"TS_SPEED_IN": str(src), "TS_SPEED_OUT": str(dst)},
        )
        _, failed = get_results(res)
        if failed or not dst.exists():
            raise SystemExit(f"streaming run on {sim} failed ({res})")
        got = json.loads(dst.read_text())
    return got["vectors"] / got["seconds"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="pipe")
    ap.add_argument("--spec", default="default")
    ap.add_argument("--m", type=int, default=100_000, help="vectors per path")
    ap.add_argument("--batch-m", type=int, default=1_000_000, help="vectors for the Verilator batch path")
    args = ap.parse_args()
    variant, spec = get_variant(args.variant), parse_spec(args.spec)
    a, n = pairs("sphere", max(args.m, args.batch_m), seed=5)
    rows = np.concatenate([quantize(a, spec), quantize(n, spec)], axis=1)
    small = rows[: args.m]
    results = []

    t0 = time.perf_counter()
    model_outputs([small[:, :3], small[:, 3:]], variant, spec)
    results.append(("NumPy bit-exact model", args.m, args.m / (time.perf_counter() - t0)))
    for sim in ("icarus", "verilator"):
        results.append((f"cocotb streaming, {sim}", args.m, streaming(sim, variant, spec, small)))
    for sim, m in (("icarus", args.m), ("verilator", args.m), ("verilator", args.batch_m)):
        part = rows[:m]
        build_only = run_batch([part[:1, :3], part[:1, 3:]], variant, spec, sim=sim)  # compile outside the timing
        del build_only
        res = run_batch([part[:, :3], part[:, 3:]], variant, spec, sim=sim)
        results.append((f"batch path, {sim}", m, m / res.sim_seconds))

    print(
        f"{variant.name} ({variant.cycles_per_vector} cycle/vector), {spec.tag}, {os.cpu_count()} cores; "
        "every output checked against the model"
    )
    print(f"{'path':34s} {'vectors':>9s} {'vectors/s':>12s}")
    for name, m, rate in results:
        print(f"{name:34s} {m:9,d} {rate:12,.0f}")


if __name__ == "__main__":
    main()
