"""``make lint``: Verilator ``--lint-only -Wall`` on every datapath at every
regression format set, and on its ECP5 synthesis path (``TS_ECP5``: the
instantiated MULT18X18D and DP16KD) at the default one (a gate: any warning
fails), then ruff on the Python.

Waivers live in the sources, each next to the reason it is safe; the ECP5 path's
few (the primitives' models and their open cascade ports) in tanspace/synth/models/lint.vlt.
"""

from __future__ import annotations

import subprocess
import sys

from tanspace.model.spec import NAMED
from tanspace.registry import DESIGNS
from tanspace.sim.build import HDL, ROOT, generated, hdl_params
from tanspace.sim.toolchain import ToolchainError, use_verilator, verilator_env
from tanspace.synth.gate import ECP5_MODELS as ECP5


def lint_rtl() -> int:
    failures = 0
    env = verilator_env()
    runs = [(v, name, spec, False) for v in DESIGNS.values() for name, spec in NAMED.items()]
    runs += [(v, "ecp5", NAMED["default"], True) for v in DESIGNS.values()]
    for variant, name, spec, ecp5 in runs:
        _, inc_dir = generated(spec)
        cmd = ["verilator", "--lint-only", "-Wall", f"-I{inc_dir}", f"-I{HDL}", "--top-module", variant.top]
        if ecp5:
            cmd += ["-DTS_ECP5", str(ECP5 / "lint.vlt"), str(ECP5 / "MULT18X18D.v"), str(ECP5 / "DP16KD.v")]
        cmd += [f"-G{k}={v}" for k, v in hdl_params(variant, spec).items()] + [str(HDL / f) for f in variant.sources]
        res = subprocess.run(cmd, capture_output=True, text=True, env=env)
        out = [ln for ln in (res.stdout + res.stderr).splitlines() if ln.startswith("%")]
        ok = res.returncode == 0 and not out
        print(f"lint {variant.top:14s} {name:8s} {'clean' if ok else 'FAILED'}")
        if not ok:
            failures += 1
            print("\n".join(out[:40]))
    return failures


def main() -> int:
    try:
        use_verilator()
    except ToolchainError as exc:
        print(f"lint: error: {exc}", file=sys.stderr)
        return 2
    failures = lint_rtl()
    ruff = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "model", "tanspace", "tb", "tests", "bench"], cwd=ROOT
    )
    fmt = ruff.returncode
    print("ruff", "clean" if fmt == 0 else "FAILED")
    return 1 if failures or fmt else 0


if __name__ == "__main__":
    raise SystemExit(main())
