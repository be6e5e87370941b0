"""Seconds of a `tanspace fit` search: the built-in map on a wall of N x N texels (a pixel
each), every core's formats, budget lsb=1, synthesis of the winners left out.

Run: ``python bench/fit_speed.py [--size 1024] [--budget lsb=1]`` (``make bench``). Prints
the search's time (collecting the pixels included) and the formats judged; not a test.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from contextlib import redirect_stdout
from io import StringIO

from tanspace.exits import guarded


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024, help="the wall's texels a side (default 1024)")
    ap.add_argument("--budget", default="lsb=1")
    args = ap.parse_args()
    if not 8 <= args.size <= 8192:
        print(f"fit_speed: error: --size {args.size}: expected 8..8192", file=sys.stderr)
        return 2
    from tanspace.cli import main as tanspace

    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        table = StringIO()
        with redirect_stdout(table):
            code = tanspace(
                ["fit", "--scene", "wall", "--map-size", f"{args.size}x{args.size}", "--budget", args.budget,
                 "--no-synth", "--out", out]
            )  # fmt: skip
        wall = time.perf_counter() - t0
    rows = [line for line in table.getvalue().splitlines() if line.startswith("| ") and " of " in line]
    judged = sum(int(r.split("|")[5].split(" of ")[0]) for r in rows if "none of" not in r)
    print(
        f"fit of a {args.size}x{args.size} wall ({args.size**2:,} pixels), budget {args.budget}, {len(rows)} cores, "
        f"{os.cpu_count()} cores here: {wall:.1f} s, {judged} formats judged (synthesis left out); exit {code}"
    )
    return code


if __name__ == "__main__":
    raise SystemExit(guarded("fit_speed", main))
