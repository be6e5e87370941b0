"""Build and run the cocotb testbenches through cocotb's Python runner
(``cocotb_tools.runner``): one build folder per simulator, variant and format
set, so parameter sets never share a build.

``make sim`` calls :func:`main`; the pytest regression in tb/ calls
:func:`build` and :func:`run_tests`.
"""

from __future__ import annotations

import argparse
import fcntl
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .model.rom import write_atomic, write_roms
from .model.spec import DEFAULT, Spec, parse_spec, verilog_defines, verilog_params
from .toolchain import ToolchainError, use, with_pch_fix
from .variants import Variant, get_variant

ROOT = Path(__file__).resolve().parent.parent
HDL = ROOT / "hdl"
TB = ROOT / "tb"
BUILD = ROOT / "build"


def generated(spec: Spec) -> tuple[dict[str, Path], Path]:
    """Write (if changed) the ROM images of ``spec`` and the defaults include;
    return the images (keys ``ar``, ``rsqrt``, ``rsqrt_robust``) and the include folder."""
    roms = write_roms(spec, BUILD / "rom")
    inc_dir = BUILD / "gen"
    inc_dir.mkdir(parents=True, exist_ok=True)
    inc = inc_dir / "tanspace_spec.vh"
    # the include holds the *default* parameter values; other specs override them
    d = write_roms(DEFAULT, BUILD / "rom")
    text = verilog_defines(DEFAULT, str(d["ar"]), str(d["rsqrt"]), str(d["rsqrt_robust"]))
    if not inc.exists() or inc.read_text() != text:
        write_atomic(inc, text)
    return roms, inc_dir


def rom_files(variant: Variant, spec: Spec) -> list[Path]:
    """The images ``variant`` reads at ``spec``."""
    roms, _ = generated(spec)
    return ([roms["ar"]] if variant.uses_ar_rom else []) + ([roms[variant.rsqrt_table]] if variant.uses_rsqrt else [])


def hdl_params(variant: Variant, spec: Spec) -> dict[str, object]:
    roms, _ = generated(spec)
    params = verilog_params(
        spec,
        str(roms["ar"]) if variant.uses_ar_rom else None,
        str(roms[variant.rsqrt_table]) if variant.uses_rsqrt else None,
        variant.rsqrt_bits(spec),
    )
    params.update(variant.extra_params)
    # strings reach the simulators' command lines literally: quote them
    return {k: (f'"{v}"' if isinstance(v, str) else v) for k, v in params.items()}


def build_dir(sim: str, variant: Variant, spec: Spec, kind: str = "cocotb") -> Path:
    return BUILD / "sim" / f"{kind}_{sim}_{variant.name}_{spec.tag}"


@contextmanager
def build_lock(bdir: Path) -> Iterator[None]:
    """Hold an exclusive lock on build folder ``bdir``: pytest workers and parallel
    renders that need the same build wait for one compile instead of racing in it."""
    bdir.mkdir(parents=True, exist_ok=True)
    with open(bdir / ".lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        yield


def build(sim: str, variant: Variant, spec: Spec, waves: bool = False, coverage: bool = False):
    """Compile the DUT for ``sim``; return (runner, build folder)."""
    from cocotb_tools.runner import get_runner

    use(sim)
    _, inc_dir = generated(spec)
    runner = get_runner(sim)
    bdir = (
        build_dir(sim, variant, spec)
        if not (waves or coverage)
        else build_dir(sim, variant, spec, "cocotb-waves" if waves else "cocotb-cov")
    )
    args: list[str] = []
    if sim == "verilator":
        # cocotb's runner runs make with this process's environment
        os.environ["MAKEFLAGS"] = with_pch_fix(os.environ.get("MAKEFLAGS", ""))
        if waves:
            args += ["--trace-fst", "--trace-structs"]
        if coverage:
            args += ["--coverage"]
    with build_lock(bdir):
        runner.build(
            sources=[HDL / f for f in variant.sources],
            hdl_toplevel=variant.top,
            includes=[inc_dir, HDL],
            parameters=hdl_params(variant, spec),
            build_dir=bdir,
            build_args=args,
            # Verilator: the runner's waves flag also sets VM_TRACE for make; --trace-fst picks FST
            waves=waves,
            always=False,
        )
    return runner, bdir


def run_tests(
    runner,
    sim: str,
    variant: Variant,
    spec: Spec,
    bdir: Path,
    module: str,
    seed: int | None = None,
    waves: bool = False,
    testcase: str | None = None,
    extra_env: dict[str, str] | None = None,
    log_file: Path | None = None,
) -> Path:
    env = {
        "TS_SPEC": ",".join(f"{k}={v}" for k, v in spec.as_dict().items()),
        "TS_VARIANT": variant.name,
        "TS_SIM": sim,
        # Every testbench write happens at a falling edge, half a cycle away from
        # the rising edge that samples it, so writes may be applied at once
        # (Verilator's default; without it Icarus pays an extra callback per cycle).
        "COCOTB_TRUST_INERTIAL_WRITES": "1",
    }
    # the runner hands this process's sys.path to the simulator as PYTHONPATH
    if str(TB) not in sys.path:
        sys.path.insert(0, str(TB))
    env.update(extra_env or {})
    test_args: list[str] = []
    return runner.test(
        test_module=module,
        hdl_toplevel=variant.top,
        build_dir=bdir,
        test_dir=bdir,
        seed=seed,
        extra_env=env,
        waves=waves,
        testcase=testcase,
        test_args=test_args,
        log_file=log_file,
    )


def main(argv: list[str] | None = None) -> int:
    """``make sim``: build one variant for one simulator and run its cocotb tests."""
    ap = argparse.ArgumentParser(description="Run the cocotb testbench of one datapath")
    ap.add_argument("--sim", default=os.environ.get("SIM", "icarus"), choices=("icarus", "verilator"))
    ap.add_argument("--variant", default=os.environ.get("VARIANT", "fig2"))
    ap.add_argument("--spec", default=os.environ.get("SPEC", "default"))
    ap.add_argument("--seed", type=int, default=int(os.environ["SEED"]) if os.environ.get("SEED") else None)
    ap.add_argument("--waves", action="store_true", default=os.environ.get("WAVES", "0") not in ("", "0"))
    ap.add_argument("--testcase", default=os.environ.get("TESTCASE") or None)
    args = ap.parse_args(argv)
    try:
        variant = get_variant(args.variant)
        spec = parse_spec(args.spec)
        runner, bdir = build(args.sim, variant, spec, waves=args.waves)
    except (ToolchainError, ValueError) as exc:
        print(f"make sim: error: {exc}", file=sys.stderr)
        return 2
    module = {"tbn": "test_tbn", "robust": "test_robust"}.get(variant.family, "test_f9")
    results = run_tests(runner, args.sim, variant, spec, bdir, module, args.seed, args.waves, args.testcase)
    from cocotb_tools.runner import get_results

    total, failed = get_results(results)
    if args.waves:
        wave = bdir / (f"{variant.top}.fst" if args.sim == "icarus" else "dump.fst")
        print(f"waves: {wave}")
    print(f"{total - failed}/{total} tests passed ({args.sim}, {variant.name}, {spec.tag}); results: {results}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
