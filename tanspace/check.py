"""``make check`` (``tanspace check``): what a designer runs before a commit. The cores a
change touches, found from the files it changes (``git diff`` against main, uncommitted and
untracked files included) through the registry's sources; then the Verilator lint of those
cores and ruff, the model tests (MODEL_TESTS: test modules of tests/ that need no simulator
and run in seconds) and those cores' cocotb benches on one simulator at the default formats. ``make test`` is
the whole regression, on both simulators and every format.

Which files touch which cores: a core's own sources (tanspace/registry.py's ``sources``)
and its bench (``testbench``, tb/<name>.py) touch it; a change to an include of hdl/
(``*.vh``), to the bench's shared parts (tb/ but the per-core benches) or to the registry
or the stream-word codec touches every core; a change elsewhere (model/, the render, the
report, the docs) touches none: the model tests and ruff see it.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from tanspace import timing
from tanspace.registry import CORES, DESIGNS
from tanspace.sim.build import ROOT

#: the test modules of tests/ that run no simulator, yosys or Blender and take seconds: the
#: models, the registry, the scoreboard, the layering, the docs, the CI workflow
MODEL_TESTS = (
    "tests/test_spec.py",
    "tests/test_fixed.py",
    "tests/test_rom.py",
    "tests/test_f9_float.py",
    "tests/test_f9_fixed.py",
    "tests/test_tbn_fixed.py",
    "tests/test_robust_model.py",
    "tests/test_metrics.py",
    "tests/test_registry.py",
    "tests/test_scoreboard.py",
    "tests/test_imports.py",
    "tests/test_readme.py",
    "tests/test_adding_a_core.py",
    "tests/test_bench_checks.py",
    "tests/test_timing.py",
    "tests/test_ci_workflow.py",
)
#: files whose change touches every core (the rest of tb/ too: the benches' shared parts)
EVERY_CORE = ("tanspace/registry.py", "tanspace/sim/words.py", "tanspace/sim/build.py", "model/spec.py")
#: the simulator of make check's benches: the faster to build and run warm
CHECK_SIM = "verilator"


def changed_files(base: str = "main") -> list[str] | None:
    """Files that differ from ``base`` (committed since, uncommitted or untracked), relative
    to the repository's root; None when there is no git checkout or no ``base``."""

    def git(*args: str) -> list[str] | None:
        res = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
        return res.stdout.split() if res.returncode == 0 else None

    diff = git("diff", "--name-only", base)
    untracked = git("ls-files", "--others", "--exclude-standard")
    if diff is None or untracked is None:
        return None
    return sorted(set(diff) | set(untracked))


def touched_cores(files: list[str]) -> tuple[list[str], dict[str, str]]:
    """The cores ``files`` touch (in the registry's order) and, for each, the first file
    that touches it."""
    why: dict[str, str] = {}
    benches = {d.testbench.replace(".", "/") + ".py" for d in DESIGNS.values()}
    for f in files:
        every = f in EVERY_CORE or (f.startswith("hdl/") and f.endswith(".vh"))
        every = every or (f.startswith("tb/") and f.endswith(".py") and f not in benches)
        for name in CORES:
            d = DESIGNS[name]
            own = f.startswith("hdl/") and Path(f).name in d.sources
            if every or own or f == d.testbench.replace(".", "/") + ".py":
                why.setdefault(name, f)
    return [n for n in CORES if n in why], why


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--base", default="main", help="the branch or commit the change is against (default main)")
    ap.add_argument("--sim", choices=("icarus", "verilator"), default=CHECK_SIM, help=f"(default {CHECK_SIM})")


def run(args: argparse.Namespace) -> int:
    started = time.time()
    files = changed_files(args.base)
    if files is None:
        print(f"check: no git checkout, or no {args.base!r} to compare with: every core", flush=True)
        cores, why = list(CORES), {n: "(no diff)" for n in CORES}
    else:
        cores, why = touched_cores(files)
        print(f"check: {len(files)} file(s) differ from {args.base}", flush=True)
    for name in cores:
        print(f"check: {name}: touched by {why[name]}", flush=True)
    if not cores:
        print("check: no core touched: ruff and the model tests only", flush=True)
    cli = [sys.executable, "-m", "tanspace.cli"]
    lint = [*cli, "lint", *(f"--variant={n}" for n in cores)] if cores else [*cli, "lint", "--ruff-only"]
    steps: list[tuple[str, list[str]]] = [
        ("lint", lint),
        ("model tests", [sys.executable, "-m", "pytest", "-q", "-n", "2", "-p", "no:cacheprovider", *MODEL_TESTS]),
    ]
    steps += [(f"{n} on {args.sim}", [*cli, "sim", "--sim", args.sim, "--variant", n]) for n in cores]
    failed = []
    for what, cmd in steps:
        t0 = time.perf_counter()
        res = subprocess.run(cmd, cwd=ROOT)
        took = time.perf_counter() - t0
        print(f"check: {what}: {'ok' if res.returncode == 0 else 'FAILED'} ({took:.0f} s)", flush=True)
        if res.returncode:
            failed.append(what)
    print(timing.table(timing.records(started)))
    verdict = f"check: {len(steps) - len(failed)} of {len(steps)} steps passed in {time.time() - started:.0f} s"
    print(verdict + (f"; failed: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0
