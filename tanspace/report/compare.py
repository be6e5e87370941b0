"""Two report data files compared measurement by measurement, the timings left out:
``python -m tanspace.report.compare A.json B.json`` prints each figure that differs (its
path in the data, both values) and exits 1 if any does, 0 if none. What a run's timing
decides (when and how fast it ran, what the cache already held, where it wrote its
images) is not a measurement of the designs: :data:`NOT_FIGURES` names those keys. A NaN
equals a NaN."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterator
from pathlib import Path

#: keys whose values are times, speeds, cache states or output folders of the run itself, at any depth
NOT_FIGURES = frozenset(
    {
        "written",
        "seconds",
        "cpus",
        "speeds",
        "wall_s",
        "pixels_per_s",
        "rtl_sim_s",
        "search_s",
        "cached",
        "meshes_written",
        "fits_written",
        "folder",
    }
)


def differences(a: object, b: object, path: str = "") -> Iterator[tuple[str, object, object]]:
    """(path, value in a, value in b) for every figure that differs, the NOT_FIGURES keys skipped."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in dict.fromkeys([*a, *b]):
            if key in NOT_FIGURES:
                continue
            where = f"{path}.{key}" if path else str(key)
            if key not in a or key not in b:
                yield where, a.get(key, "<missing>"), b.get(key, "<missing>")
            else:
                yield from differences(a[key], b[key], where)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            yield f"{path} (length)", len(a), len(b)
        for i, (x, y) in enumerate(zip(a, b, strict=False)):  # the lengths compared above
            yield from differences(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return
    elif a != b:
        yield path, a, b


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m tanspace.report.compare A.json B.json", file=sys.stderr)
        return 2
    data = []
    for name in args:
        try:
            data.append(json.loads(Path(name).read_text()))
        except (OSError, ValueError) as exc:
            print(f"compare: {name}: not a readable report data file ({exc})", file=sys.stderr)
            return 2
    found = list(differences(*data))
    for where, x, y in found:
        print(f"{where}: {x!r} | {y!r}")
    print(f"{len(found)} figures differ ({args[0]} | {args[1]}; timings left out)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
