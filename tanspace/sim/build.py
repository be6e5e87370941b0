"""Build and run the cocotb testbenches through cocotb-test
(``cocotb_test.simulator``, Icarus and Verilator): one build folder per
simulator, core and format set, so parameter sets never share a build. The
generated files (ROM images, the defaults include) are written here too.

``make sim`` calls :func:`main`; the pytest regression in tb/ calls
:func:`run_testbench`.
"""

from __future__ import annotations

import argparse
import fcntl
import logging
import os
import re
import signal
import sys
import threading
import time
import zlib
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from tanspace import timing
from tanspace.model.spec import DEFAULT_NAME, SPEC_HELP, Spec, parse_spec
from tanspace.registry import Design, Sideband, get_design, role, variant_help
from tanspace.sim.generated import BUILD, HDL, ROOT, generated
from tanspace.sim.toolchain import VERILATOR_BUILD_ARGS, VERILATOR_COVERAGE_ARGS, ToolchainError, use

#: what the benches read inside a DUT on Verilator: the top module's signals (its ports)
#: and the shells' parameters (tb.bench.shell_problems). cocotb-test asks for
#: --public-flat-rw, every signal of the design public, which keeps Verilator from
#: optimising any away: robust's model was 20,675 lines of C++ and 4.5 s to compile (-O0)
#: that way, 7,935 and 2.2 s with only its parameters public
VERILATOR_PUBLIC = ("--public-depth", "1", "--public-params")


def rom_files(variant: Design, spec: Spec) -> list[Path]:
    """The images ``variant`` reads at ``spec``."""
    roms, _ = generated(spec)
    return [roms[t] for t in variant.tables]


# each bench's functional coverage, written in its build folder (tb.coverage)
FUNCOV = "funcov.json"
FUNCOV_XML = "funcov.xml"  # the bench's cocotb-coverage database, beside FUNCOV
AXIS_TOP = "ts_axis"  # hdl/ts_axis.v: any core behind AXI4-Stream ports
AXIS_BENCH = "tb.test_axis"  # its cocotbext-axi bench


def _quoted(params: dict[str, object]) -> dict[str, object]:
    return {k: (f'"{v}"' if isinstance(v, str) else v) for k, v in params.items()}


def hdl_params(variant: Design, spec: Spec) -> dict[str, object]:
    """The top's parameters at ``spec``, strings quoted for the simulators' command lines."""
    roms, _ = generated(spec)
    return _quoted(variant.hdl_params(spec, roms))


def axis_params(variant: Design, spec: Spec, sideband: Sideband) -> dict[str, object]:
    """hdl/ts_axis.v's parameters for ``variant`` at ``spec`` with ``sideband``, strings quoted."""
    roms, _ = generated(spec)
    return _quoted(variant.axis_params(spec, roms, sideband))


def build_dir(sim: str, variant: Design, spec: Spec, kind: str = "cocotb") -> Path:
    return BUILD / "sim" / f"{kind}_{sim}_{variant.name}_{spec.tag}"


#: a build folder's sub-folder for the coverage of a run that is not its whole bench
PARTIAL = "partial"


def funcov_dir(bdir: Path, whole: bool) -> Path:
    """Where a run in build folder ``bdir`` writes its functional coverage (FUNCOV,
    FUNCOV_XML). The folder's own files are its whole bench's, the ones the regression
    merges; a run of one selected test, or of another module in the same build (the speed
    run), writes in PARTIAL: a later run of that kind in the regression would otherwise
    remove or replace the bench's coverage, and the merge's result would hang on the
    tests' order."""
    return bdir if whole else bdir / PARTIAL


@contextmanager
def build_lock(bdir: Path, name: str = ".lock") -> Iterator[None]:
    """Hold an exclusive lock on build folder ``bdir``: pytest workers and parallel
    renders that need the same build wait for one compile instead of racing in it.
    ``name``: the lock file's, for a folder two kinds of build share without racing."""
    bdir.mkdir(parents=True, exist_ok=True)
    with open(bdir / name, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        yield


class TestbenchFailed(AssertionError):
    """A cocotb test failed; the message names the first failure."""


class _StderrTail(logging.Handler):
    """The standard error cocotb-test relays (at ERROR) from the compiler and the
    simulator, kept so a run that ends without results can say why on its one line
    (the log above it may be cut)."""

    KEEP = 200
    CAUSE = re.compile(r"\berror\b|fatal|killed|signal|no space left|segmentation", re.I)

    def __init__(self) -> None:
        super().__init__(logging.ERROR)
        self.lines: deque[str] = deque(maxlen=self.KEEP)

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(record.getMessage())

    def cause(self) -> str:
        """``; stderr: <the first line naming an error, else the last line>``, or nothing."""
        if not self.lines:
            return ""
        named = [ln for ln in self.lines if self.CAUSE.search(ln)]
        line = (named or self.lines)[0 if named else -1].strip()
        return f"; stderr: {line[:300]}"


def _first_failure(results: Path) -> str:
    """The first failing test of a cocotb results file and its message."""
    import xml.etree.ElementTree as ET

    try:
        tree = ET.parse(results)
    except (OSError, ET.ParseError):
        return "the simulation ended without a results file"
    for case in tree.iter("testcase"):
        for fail in case.iter("failure"):
            text = (fail.get("message") or fail.text or "").strip().splitlines()
            return f"{case.get('name')}: {text[-1] if text else 'failed'}"
    return "no failure recorded"


def count_results(results: Path) -> tuple[int, int]:
    """(tests, failures) of a cocotb results file."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(results)
    cases = list(tree.iter("testcase"))
    return len(cases), sum(1 for c in cases if any(True for _ in c.iter("failure")))


def wave_file(sim: str, variant: Design, bdir: Path) -> Path:
    """Where a WAVES=1 run writes its FST: cocotb-test's Icarus dump module names it after
    the top; cocotb's Verilator main writes dump.fst in the build folder."""
    return bdir / (f"{variant.top}.fst" if sim == "icarus" else "dump.fst")


def run_testbench(
    sim: str,
    variant: Design,
    spec: Spec,
    seed: int | None = None,
    waves: bool = False,
    coverage: bool = False,
    testcase: str | None = None,
    module: str | None = None,
    extra_env: dict[str, str] | None = None,
    sideband: Sideband | None = None,
) -> Path:
    """Build (if its sources changed) and run ``variant``'s cocotb test module (or
    ``module``) on ``sim``, with cocotb's seed ``seed`` (default: fixed per variant and
    format set); return the results file. With ``sideband``, the core behind its
    AXI4-Stream face (hdl/ts_axis.v) carrying that sideband, and tb.test_axis. Raises
    TestbenchFailed naming the first failing test."""
    from cocotb_test.simulator import Icarus, Verilator

    use(sim)
    if seed is None:
        # fixed per build, so a failure repeats; each test mixes its own name in (tb.bench)
        seed = zlib.crc32(f"{variant.name}/{spec.tag}".encode()) & 0x7FFFFFFF
    _, inc_dir = generated(spec)
    kind = "cocotb-waves" if waves else ("cocotb-cov" if coverage else "cocotb")
    if sideband is not None:
        kind += f"-axis-sb{sideband.width}"
    bdir = build_dir(sim, variant, spec, kind)
    whole = testcase is None and module is None
    cov_dir = funcov_dir(bdir, whole)
    cov_dir.mkdir(parents=True, exist_ok=True)
    # the bench rewrites its functional coverage; an old file must not stand for this run
    (cov_dir / FUNCOV).unlink(missing_ok=True)
    (cov_dir / FUNCOV_XML).unlink(missing_ok=True)
    env = {
        "TS_SPEC": ",".join(f"{k}={v}" for k, v in spec.as_dict().items()),
        "TS_VARIANT": variant.name,
        "TS_SIM": sim,
        "TS_FUNCOV_DIR": str(cov_dir),
        # a run of one selected test covers only what that test drives: its bins are
        # reported, not held to closure
        "TS_COMPLETE": "1" if whole else "0",
        # Every testbench write happens at a falling edge, half a cycle away from
        # the rising edge that samples it, so writes may be applied at once
        # (Verilator's default; without it Icarus pays an extra callback per cycle).
        "COCOTB_TRUST_INERTIAL_WRITES": "1",
        # pytest's assertion rewriting for the benches' own files (tb/) only: cocotb's
        # default ("*.py") rewrites every module imported after its hook, numpy's too,
        # from source in every simulator process where no bytecode is written
        # (PYTHONDONTWRITEBYTECODE): 1.3 s of CPU a process (robust's rsqrt sweep alone on
        # Icarus: 4.9 s -> 3.6 s, user + system, the mean of 4 runs)
        "COCOTB_REWRITE_ASSERTION_FILES": "tb/*.py",
        **(extra_env or {}),
    }
    top, sources, params = variant.top, [str(HDL / f) for f in variant.sources], hdl_params(variant, spec)
    if sideband is not None:
        top, sources = AXIS_TOP, [*sources, str(HDL / f"{AXIS_TOP}.v")]
        params = axis_params(variant, spec, sideband)
        module = module or AXIS_BENCH
        env["TS_SIDEBAND"] = sideband.text
        # cocotbext-axi writes right after the clock edge it samples: its writes take
        # effect as scheduled writes, not at once
        env["COCOTB_TRUST_INERTIAL_WRITES"] = "0"
    kwargs = dict(
        toplevel=top,
        module=module or variant.testbench,
        verilog_sources=sources,
        includes=[str(inc_dir), str(HDL)],
        parameters=params,
        sim_build=str(bdir),
        # the test modules are tb.<name>: the repository root goes on the simulator's path
        python_search=[str(ROOT)],
        extra_env=env,
        seed=seed,
        waves=waves,
        testcase=testcase,
    )
    if waves:
        # a wave file left from an earlier run must not pass for this one
        wave_file(sim, variant, bdir).unlink(missing_ok=True)
    if sim == "verilator":
        runner = Verilator(
            compile_args=[*VERILATOR_BUILD_ARGS, *(VERILATOR_COVERAGE_ARGS if coverage else ())],
            # the model's C++ unoptimised: a cocotb bench's time is Python's (a VPI call per
            # signal access), and against Verilator's -Os, -O0 halves a build (robust: 22 s to
            # 11 s, no ccache) for 2 s more of a 5 s run; the batch path, for millions, keeps -O2
            make_args=["-j", "2", "OPT_FAST=-O0", "OPT_GLOBAL=-O0"],
            # cocotb's Verilator main traces only when the binary is given --trace
            plus_args=["--trace"] if waves else [],
            **kwargs,
        )
    else:
        runner = Icarus(**kwargs)
    if threading.current_thread() is threading.main_thread():
        # cocotb-test's runner installs its own Ctrl-C and SIGTERM handler, which dies on
        # its asyncio child ("Event loop is closed"): keep this process's, so that an
        # interrupt stays one (tanspace.exits: one line, 130) and pytest's stays pytest's
        signal.signal(signal.SIGINT, runner.old_sigint_h)
        signal.signal(signal.SIGTERM, runner.old_sigterm_h)
    # each command of the runner timed: the last is the simulation, those before it the build
    work, execute = ("cocotb-axis" if sideband is not None else "cocotb"), runner.execute

    def timed_execute(cmds: list[list[str]]) -> None:
        for k, cmd in enumerate(cmds):
            cmd = [part for arg in cmd for part in (VERILATOR_PUBLIC if arg == "--public-flat-rw" else (arg,))]
            with timing.timed(work, sim, "run" if k == len(cmds) - 1 else "build", bdir.name):
                execute([cmd])

    runner.execute = timed_execute
    results = bdir / "results.xml"
    # cocotb-test takes the results file's name from this process's environment only
    saved = os.environ.get("COCOTB_RESULTS_FILE")
    with build_lock(bdir):
        results.unlink(missing_ok=True)
        os.environ["COCOTB_RESULTS_FILE"] = str(results)
        stderr = _StderrTail()
        logging.getLogger("cocotb").addHandler(stderr)
        try:
            runner.run()
        except SystemExit as exc:
            why = _first_failure(results)
            if not results.exists():
                # a build or a simulator that died: the summary line says which and how
                why = f"{why}: {exc}{stderr.cause()}"
            raise TestbenchFailed(f"{variant.name} on {sim} ({spec.tag}): {why} (log above; build in {bdir})") from None
        finally:
            logging.getLogger("cocotb").removeHandler(stderr)
            if saved is None:
                os.environ.pop("COCOTB_RESULTS_FILE", None)
            else:
                os.environ["COCOTB_RESULTS_FILE"] = saved
    return results


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """``make sim``: build one core for one simulator and run its cocotb tests."""
    ap.add_argument(
        "--sim",
        default=os.environ.get("SIM", "icarus"),
        choices=("icarus", "verilator"),
        help="the simulator (SIM=; default icarus)",
    )
    ap.add_argument(
        "--variant",
        default=os.environ.get("VARIANT") or role("as_drawn").name,
        help=variant_help(role("as_drawn").name),
    )
    ap.add_argument("--spec", default=os.environ.get("SPEC") or DEFAULT_NAME, help=SPEC_HELP)
    ap.add_argument(
        "--seed",
        default=os.environ.get("SEED") or None,
        help="cocotb's seed (SEED=; default fixed per core and format set)",
    )
    ap.add_argument(
        "--waves",
        action="store_true",
        default=os.environ.get("WAVES", "0") not in ("", "0"),
        help="dump waves (WAVES=1): an FST in the build folder, its path printed",
    )
    ap.add_argument(
        "--testcase",
        default=os.environ.get("TESTCASE") or None,
        help="run only the cocotb tests whose names match this pattern (TESTCASE=)",
    )


def run(args: argparse.Namespace) -> int:
    started = time.time()
    try:
        variant = get_design(args.variant)
        spec = parse_spec(args.spec)
        variant.check(spec)
        if args.seed is not None and not str(args.seed).isdigit():
            raise ValueError(f"SEED={args.seed!r}: expected a non-negative integer")
        seed = int(args.seed) if args.seed is not None else None
    except (ToolchainError, ValueError) as exc:
        print(f"make sim: error: {exc}", file=sys.stderr)
        return 2
    try:
        results = run_testbench(args.sim, variant, spec, seed, args.waves, testcase=args.testcase)
        failed_msg = ""
    except TestbenchFailed as exc:
        results = build_dir(args.sim, variant, spec, "cocotb-waves" if args.waves else "cocotb") / "results.xml"
        failed_msg = str(exc)
    except ToolchainError as exc:
        print(f"make sim: error: {exc}", file=sys.stderr)
        return 2
    total, failed = count_results(results) if results.exists() else (0, 0)
    if args.testcase and total == 0 and not failed_msg:
        print(
            f"make sim: error: TESTCASE={args.testcase!r} matched none of {variant.testbench}'s cocotb tests "
            "(a pattern on their names, e.g. TESTCASE=test_random)",
            file=sys.stderr,
        )
        return 2
    if args.waves:
        wave = wave_file(args.sim, variant, results.parent)
        print(f"waves: {wave}" if wave.exists() else f"make sim: error: no wave file at {wave}")
        if not wave.exists():
            failed_msg = failed_msg or f"WAVES=1 but the simulator wrote no {wave.name}"
    print(f"{total - failed}/{total} tests passed ({args.sim}, {variant.name}, {spec.tag}); results: {results}")
    print(timing.table(timing.records(started)))
    if failed_msg:
        print(f"make sim: {failed_msg}", file=sys.stderr)
    return 1 if failed or failed_msg else 0
