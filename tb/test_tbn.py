"""cocotb tests of the TBN baseline datapath ``tbn``: every output against the
bit-exact model (model/tbn.py), the float error against float TBN within the
derived bound, coverage of the rsqrt table and exponents, and the pytest
regression over both simulators and both format sets."""

from __future__ import annotations

import cocotb
import numpy as np

from tanspace.model.bounds import rsqrt_newton_delta, tbn_bound_lsb
from tanspace.model.fixed import dequantize
from tanspace.model.metrics import angle_deg, summarize
from tanspace.model.tbn import tbn_fixed, tbn_float
from tb.bench import N_RANDOM, SCALE, SPEC, Bench
from tb.coverage import Coverage
from tb.runner import rtl_regression, run_regression
from tb.shared_tests import log_final, run_stimulus, stream_tests
from tb.tbn_stimulus import directed, random_set

# declared coverage: every rsqrt table entry, every exponent the unit can produce
# for the tested inputs, and the three stall patterns
COVERAGE = Coverage(
    "tbn",
    {
        "rsqrt entry": [str(i) for i in range(SPEC.rsqrt_depth)],
        "exponent j": ["-1", "0", "1", "2..FM-3", "FM-2..FM (|A| ~ 1 LSB)"],
    },
)
DELTA = rsqrt_newton_delta(SPEC)
ERRORS: list[np.ndarray] = []


def finish(bench: Bench) -> None:
    rows, outs = bench.passed()
    blocks = [rows[:, i : i + 3] for i in range(0, 12, 3)]
    model, det = tbn_fixed(*blocks, SPEC, detail=True)
    np.testing.assert_equal(outs, model)
    accepted = bench.all_rows()[np.array(bench.accepted, dtype=np.int64)]
    _, acc_det = tbn_fixed(*[accepted[:, i : i + 3] for i in range(0, 12, 3)], SPEC, detail=True)
    for i in np.unique(acc_det["idx"]):
        COVERAGE.add("rsqrt entry", str(int(i)))
    j = acc_det["j"][acc_det["s"] > 0]
    fm = SPEC.mid_frac
    for key, sel in (
        ("-1", j == -1),
        ("0", j == 0),
        ("1", j == 1),
        ("2..FM-3", (j > 1) & (j < fm - 2)),
        ("FM-2..FM (|A| ~ 1 LSB)", j >= fm - 2),
    ):
        COVERAGE.add("exponent j", key, sel.sum())
    COVERAGE.sample_stalls(bench.loop.patterns)
    COVERAGE.save()
    # float error against float TBN on the same quantised inputs, within the derived bound
    ref = tbn_float(*[dequantize(b, SPEC.frac_bits) for b in blocks])
    got = dequantize(outs, SPEC.frac_bits)
    unsat = (np.abs(det["v"]) < (1 << (SPEC.mid_width - 1)) - 1).all(1)
    bound = tbn_bound_lsb(det["v"], ref, SPEC, DELTA)
    err = np.abs(got - ref) / SPEC.lsb
    over = unsat[:, None] & (err > bound + 1e-9)
    assert not over.any(), f"{bench.name}: {int(over.any(1).sum())} outputs beyond the derived bound"
    ang = angle_deg(got, ref)
    s = summarize(ang)
    bench.dut._log.info(
        "%s: angle to float TBN mean %.3g max %.3g deg; %d of %d within the bound's scope",
        bench.name,
        s["mean"],
        s["max"],
        int(unsat.sum()),
        len(rows),
    )
    ERRORS.append(ang[unsat])


@cocotb.test()
@cocotb.parametrize(vectors=["frames", "implied", "interpolated", "n8"])
async def test_random(dut, vectors):
    """Random frames, the implied frame, interpolated frames, 8-bit normals. On Icarus a
    third of the vectors (tb.bench.VECTORS_ON): the full sets run on Verilator."""
    m = max(N_RANDOM * 3, round(8000 * SCALE)) if vectors == "frames" else max(N_RANDOM // 3, 300)
    await run_stimulus(dut, f"tbn_random_{vectors}", lambda rng: random_set(vectors, m, SPEC, rng), finish)


def frame_rows(bench: Bench, m: int) -> np.ndarray:
    return random_set("frames", m, SPEC, bench.np_rng)


def report_error(dut) -> None:
    log_final(dut, COVERAGE, ERRORS, "float TBN")


globals().update(stream_tests(__name__, frame_rows, finish, final=report_error, directed=("tbn_directed", directed)))


@rtl_regression(__name__)
def test_tbn_rtl(sim, variant, spec_name):
    run_regression(sim, variant, spec_name)
