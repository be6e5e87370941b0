"""Vectors per second of the NumPy models on 1e6 vectors, one core.

Run: ``python bench/model_speed.py [--m 1000000] [--repeat 5]`` (``make bench``).
Prints the best of ``repeat`` runs for each model; not a test.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the issue measures


from tanspace.exits import guarded
from tanspace.model.f9 import f9_float, implied_frame
from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import quantize
from tanspace.model.rom import ar_rom, rsqrt_rom
from tanspace.model.spec import DEFAULT_NAME, parse_spec
from tanspace.model.tbn import tbn_fixed, tbn_float
from tanspace.model.vectorsets import pairs


def best_rate(fn, m: int, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return m / best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--m", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--spec", default=DEFAULT_NAME)
    args = ap.parse_args()
    try:
        spec = parse_spec(args.spec)
        if args.m < 1 or args.repeat < 1:
            raise ValueError(f"--m {args.m}, --repeat {args.repeat}: expected at least 1 each")
    except ValueError as exc:
        print(f"model_speed: error: {exc}", file=sys.stderr)
        return 2
    a, n = pairs("sphere", args.m, seed=1)
    a_q, n_q = quantize(a, spec), quantize(n, spec)
    t, b = implied_frame(n)
    t_q, b_q = quantize(t, spec), quantize(b, spec)
    rom, table = ar_rom(spec), rsqrt_rom(spec)
    cases = {
        "bit-exact formula (9) (fig2/fig2_ii2/pipe)": lambda: f9_fixed(a_q, n_q, spec, rom),
        "float64 formula (9), exact A_R": lambda: f9_float(a, n),
        "float64 TBN + renormalisation": lambda: tbn_float(a, t, b, n),
        "bit-exact TBN (tbn)": lambda: tbn_fixed(a_q, t_q, b_q, n_q, spec, table),
    }
    print(f"{args.m:,} unit vectors, {spec.tag}, best of {args.repeat}, one thread")
    for name, fn in cases.items():
        print(f"{name:45s} {best_rate(fn, args.m, args.repeat) / 1e6:8.2f} M vectors/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("model_speed", main))
