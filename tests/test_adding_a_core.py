"""docs/adding_a_core.md runs as written: each Python snippet is executed (the registry
entry is a Design the registry would take, its model computes; the bench's skeleton
builds its cocotb tests), and every macro the Verilog skeleton uses is one hdl/ defines."""

import re
import types

import numpy as np

from tanspace.model.spec import DEFAULT
from tanspace.registry import Design
from tanspace.report.docs import ROOT

GUIDE = (ROOT / "docs" / "adding_a_core.md").read_text()


def _snippets(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", GUIDE, re.S)


def _run(code: str, module: str) -> dict:
    mod = types.ModuleType(module)
    exec(compile(code, f"docs/adding_a_core.md ({module})", "exec"), mod.__dict__)
    return mod.__dict__


def test_the_guide_has_its_snippets():
    assert len(_snippets("python")) == 2 and len(_snippets("verilog")) == 1


def test_the_registry_entry_runs_and_its_model_computes():
    ns = _run(_snippets("python")[0], "my_registry")
    entry = ns["MY_CORE"]
    assert isinstance(entry, Design) and entry.name == "my_core"
    entry.check(DEFAULT)  # the formats it says it takes include the default
    rng = np.random.default_rng(1)
    a = rng.normal(size=(16, 3))
    n = rng.normal(size=(16, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    vectors = entry.blocks_of(DEFAULT, A=a, N=n)
    out = np.asarray(entry.outputs(vectors, DEFAULT))
    assert out.shape == (16, 3) and out.dtype == np.int64


def test_the_bench_skeleton_builds_its_tests():
    ns = _run(_snippets("python")[1], "tb.test_my_core")
    assert callable(ns["test_my_core_rtl"])
    shared = [k for k, v in ns.items() if k.startswith("test_") and type(v).__module__.startswith("cocotb")]
    assert "test_directed" in shared and "test_coverage_and_float_error" in shared, shared


def test_the_verilog_skeletons_macros_exist():
    defined = set()
    for vh in (ROOT / "hdl").glob("*.vh"):
        defined |= set(re.findall(r"`define\s+(\w+)", vh.read_text()))
    used = set(re.findall(r"`(TS_\w+)", _snippets("verilog")[0]))
    generated = {m for m in used if m.startswith("TS_LIMITS_") or m in ("TS_W", "TS_G")}  # tanspace_spec.vh
    assert used - generated <= defined, sorted(used - generated - defined)
