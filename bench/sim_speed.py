"""Simulation speed on one set of vectors, in vectors/s: the NumPy model, the
cocotb streaming path (Icarus, Verilator) and the batch path (Icarus,
Verilator). Every path checks every output against the model.

Run: ``python bench/sim_speed.py [--variant pipe] [--m 100000]`` (``make bench``).
Build time is excluded (builds are cached; the first run compiles).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from tanspace.exits import guarded
from tanspace.model.fixed import quantize
from tanspace.model.spec import DEFAULT_NAME, parse_spec
from tanspace.model.vectorsets import pairs
from tanspace.registry import get_design, role
from tanspace.sim.speed import all_rates, batch_rate


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default=role("formula9").name)
    ap.add_argument("--spec", default=DEFAULT_NAME)
    ap.add_argument("--m", type=int, default=100_000, help="vectors per path")
    ap.add_argument("--batch-m", type=int, default=1_000_000, help="vectors for the large Verilator batch run")
    args = ap.parse_args()
    try:
        variant, spec = get_design(args.variant), parse_spec(args.spec)
        variant.check(spec)
        if args.m < 1 or args.batch_m < 1:
            raise ValueError(f"--m {args.m}, --batch-m {args.batch_m}: expected at least 1 each")
    except ValueError as exc:
        print(f"sim_speed: error: {exc}", file=sys.stderr)
        return 2
    a, n = pairs("sphere", max(args.m, args.batch_m), seed=5)
    rows = np.concatenate([quantize(a, spec), quantize(n, spec)], axis=1)
    results = [(name, args.m, rate) for name, rate in all_rates(variant, spec, rows[: args.m])]
    results.append(("batch path, Verilator", args.batch_m, batch_rate("verilator", variant, spec, rows)))
    print(
        f"{variant.name} ({variant.cycles_per_vector} cycle/vector), {spec.tag}, {os.cpu_count()} cores; "
        "every output checked against the model"
    )
    print(f"{'path':34s} {'vectors':>9s} {'vectors/s':>12s}")
    for name, m, rate in results:
        print(f"{name:34s} {m:9,d} {rate:12,.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("sim_speed", main))
