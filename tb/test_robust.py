"""cocotb tests of the robust formula (9) datapaths ``robust`` (|N| divided out)
and ``robust_u`` (unit normals): every output against the bit-exact model
(model/robust.py), the 0.02 degree target against the exact transform of the
same inputs, the fallback frame at the exact pole, the polar-axis select,
coverage, and the pytest regression."""

from __future__ import annotations

import cocotb
import numpy as np

from tanspace.model.fixed import dequantize
from tanspace.model.metrics import angle_deg, summarize
from tanspace.model.reference import TARGET_DEG, exact_transform
from tanspace.model.robust import robust_fixed
from tb.bench import N_RANDOM, SPEC, VARIANT, Bench, sweep_share
from tb.coverage import Coverage
from tb.robust_stimulus import directed, local, random_set, rsqrt_sweep
from tb.runner import rtl_regression, run_regression
from tb.shared_tests import log_final, run_stimulus, stream_tests

NORMALIZE = bool(dict(VARIANT.params).get("NORMALIZE_N", 1))
FINE = bool(dict(VARIANT.params).get("FINE", 0))  # the precise core: the linear rsqrt table
TABLE_BITS = SPEC.rsqrt_addr_bits if FINE else SPEC.robust_rsqrt_addr_bits
COVERAGE = Coverage(
    "precise" if FINE else "robust",  # a family's builds share one structure of bins: precise's table is other
    {
        "rsqrt entry (c^2)": [str(i) for i in range(1 << TABLE_BITS)],
        "exponent j of 1/c": ["0", "1", "2..FI-1", "FI (c ~ 1 LSB)"],
        "exact pole (fallback frame)": ["axis y", "axis z"],
        "axis select": ["y", "z"],
    },
)
ERRORS: list[np.ndarray] = []


def exact_local(rows: np.ndarray) -> np.ndarray:
    """The exact transform of the quantised, swizzled inputs, frame of N/|N|."""
    a, n = local(rows, SPEC)
    a_len = np.linalg.norm(a, axis=1)
    ref = exact_transform(a, n) / np.where(a_len > 0, a_len, 1.0)[:, None]  # unit length, as TBN's
    return ref, np.linalg.norm(n, axis=1), a_len


def finish(bench: Bench) -> None:
    rows, outs = bench.passed()
    axis = rows[:, 6].astype(bool)
    model, det = robust_fixed(
        rows[:, :3], rows[:, 3:6], SPEC, axis_z=axis, normalize_n=NORMALIZE, fine=FINE, detail=True
    )
    np.testing.assert_equal(outs, model)
    accepted = bench.all_rows()[np.array(bench.accepted, dtype=np.int64)]
    acc_ax = accepted[:, 6].astype(bool)
    _, d = robust_fixed(
        accepted[:, :3], accepted[:, 3:6], SPEC, axis_z=acc_ax, normalize_n=NORMALIZE, fine=FINE, detail=True
    )
    live = ~d["pole"]
    for i in np.unique(d["idx"][live]):
        COVERAGE.add("rsqrt entry (c^2)", str(int(i)))
    j = d["j_c"][live]
    fi = SPEC.frac_bits
    for key, sel in (("0", j == 0), ("1", j == 1), ("2..FI-1", (j > 1) & (j < fi)), ("FI (c ~ 1 LSB)", j >= fi)):
        COVERAGE.add("exponent j of 1/c", key, sel.sum())
    COVERAGE.add("exact pole (fallback frame)", "axis y", (d["pole"] & ~acc_ax).sum())
    COVERAGE.add("exact pole (fallback frame)", "axis z", (d["pole"] & acc_ax).sum())
    COVERAGE.add("axis select", "y", (~acc_ax).sum())
    COVERAGE.add("axis select", "z", acc_ax.sum())
    COVERAGE.sample_stalls(bench.loop.patterns)
    COVERAGE.save()
    # the target: against the exact transform of the same (quantised, swizzled) inputs
    ref, n_norm, a_norm = exact_local(rows)
    got = dequantize(outs, SPEC.frac_bits)
    ang = angle_deg(got, ref)
    fine = (~det["pole"]) & (np.abs(a_norm - 1) < 1e-3) & np.isfinite(ang)
    # robust divides |N| out; robust_u assumes it is 1 up to quantisation (|N_q| - 1 <= sqrt(3)/2 LSB)
    fine &= (np.abs(n_norm - 1) < 0.15) if NORMALIZE else (np.abs(n_norm - 1) < 2 * SPEC.lsb)
    fine &= (np.abs(rows[:, :6]) < (1 << (SPEC.width - 1)) - 1).all(1)  # no saturated codes
    if SPEC.width == 16 and fine.any():
        worst = float(np.nanmax(ang[fine]))
        assert worst <= TARGET_DEG, f"{bench.name}: max {worst:.4f} deg beyond the {TARGET_DEG} deg target"
    s = summarize(ang[fine])
    bench.dut._log.info(
        "%s: against the exact transform, %d outputs in scope: mean %.3g max %.3g deg",
        bench.name,
        s["n"],
        s["mean"],
        s["max"],
    )
    ERRORS.append(ang[fine])


@cocotb.test()
async def test_rsqrt_sweep(dut):
    """One vector per rsqrt entry (c^2 in the middle of its interval). On Icarus a quarter
    of the entries (tb.bench.SWEEP_EVERY): every entry runs on Verilator."""
    await run_stimulus(dut, "robust_rsqrt_sweep", lambda rng: sweep_share(rsqrt_sweep(SPEC, rng), rng), finish)


@cocotb.test()
@cocotb.parametrize(vectors=["sphere", "pole", "nonunit", "n8"])
async def test_random(dut, vectors):
    """Uniform, crowded at the pole, non-unit and 8-bit normals. On Icarus a third of the
    vectors (tb.bench.VECTORS_ON): the full sets run on Verilator."""
    m = N_RANDOM if vectors in ("sphere", "pole") else max(N_RANDOM // 3, 300)
    await run_stimulus(dut, f"robust_random_{vectors}", lambda rng: random_set(vectors, m, SPEC, rng), finish)


def sphere_rows(bench: Bench, m: int) -> np.ndarray:
    return random_set("sphere", m, SPEC, bench.np_rng)


globals().update(
    stream_tests(
        __name__,
        sphere_rows,
        finish,
        final=lambda dut: log_final(dut, COVERAGE, ERRORS, "the exact transform"),
        directed=("robust_directed", directed),
    )
)


@rtl_regression(__name__)
def test_robust_rtl(sim, variant, spec_name):
    run_regression(sim, variant, spec_name)
