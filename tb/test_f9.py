"""cocotb tests of the formula (9) datapaths ``fig2``, ``fig2_ii2`` and ``pipe``:
every output against the bit-exact model, plus the float error against float
formula (9) and float TBN, functional coverage, and the pytest regression that
builds each (simulator, variant, format set) in its own folder."""

from __future__ import annotations

import cocotb
import numpy as np

from tanspace.model.bounds import f9_bound_lsb, f9_unsaturated
from tanspace.model.f9 import f9_float
from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import dequantize
from tanspace.model.metrics import BANDS, angle_deg, band_index, band_label, format_bands, summarize_bands
from tanspace.model.reference import exact_transform
from tanspace.model.rom import ar_address
from tb.bench import N_RANDOM, SPEC, VARIANT, Bench, sweep_share
from tb.coverage import Coverage
from tb.f9_stimulus import directed, random_set, rom_sweep
from tb.runner import rtl_regression, run_regression
from tb.shared_tests import run_stimulus, stream_tests

COVERAGE = Coverage(
    "f9",
    {
        # entries a W-bit |Ny| can address at all (every one when FI >= R)
        "rom address": [str(a) for a in range(0, SPEC.rom_depth, 1 << max(0, SPEC.rom_addr_bits - SPEC.frac_bits))],
        "|Ny| band": [band_label(lo, hi) for lo, hi in BANDS],
        "sign (Nx, Ny, Nz)": [f"{x}{y}{z}" for x in "+-" for y in "+-" for z in "+-"],
    },
)


def sample_rows(rows_q: np.ndarray) -> None:
    """Coverage of accepted rows (sQ1.FI ``Ax Ay Az Nx Ny Nz``)."""
    if len(rows_q) == 0:
        return
    n = rows_q[:, 3:6]
    addr = np.bincount(ar_address(n[:, 1], SPEC), minlength=SPEC.rom_depth)
    for key in COVERAGE.groups["rom address"]:
        COVERAGE.add("rom address", key, addr[int(key)])
    bands = np.bincount(band_index(n[:, 1] * SPEC.lsb), minlength=len(BANDS))
    for (lo, hi), count in zip(BANDS, bands, strict=True):
        COVERAGE.add("|Ny| band", band_label(lo, hi), count)
    signs = np.bincount(((n < 0) * np.array([4, 2, 1])).sum(1), minlength=8)
    for code, count in enumerate(signs):
        COVERAGE.add("sign (Nx, Ny, Nz)", "".join("-" if code & bit else "+" for bit in (4, 2, 1)), count)


CHECKED: list[tuple[np.ndarray, np.ndarray]] = []  # (rows, RTL outputs) of every test


def finish(bench: Bench) -> None:
    rows, outs = bench.passed()
    accepted = bench.all_rows()[np.array(bench.accepted, dtype=np.int64)]
    sample_rows(accepted)
    COVERAGE.sample_stalls(bench.loop.patterns)
    COVERAGE.save()
    check_float_error(bench, rows, outs)
    CHECKED.append((rows, outs))


def check_float_error(bench: Bench, rows: np.ndarray, outs: np.ndarray) -> None:
    """The RTL's float error, per |Ny| band, and the derived bound where it applies."""
    if len(rows) == 0:
        return
    a_q, n_q = rows[:, :3], rows[:, 3:6]
    model, det = f9_fixed(a_q, n_q, SPEC, detail=True)
    np.testing.assert_equal(outs, model)  # (the scoreboard already did, word by word)
    ad, nd = dequantize(a_q, SPEC.frac_bits), dequantize(n_q, SPEC.frac_bits)
    got = dequantize(outs, SPEC.frac_bits)
    ref = f9_float(ad, nd)
    applies = f9_unsaturated(det, outs, SPEC) & (np.abs(nd[:, 1]) < 1.0)
    bound = f9_bound_lsb(n_q, SPEC, ref_exact=ref)
    err = np.abs(got - ref) / SPEC.lsb
    over = applies[:, None] & (err > bound + 1e-9)
    assert not over.any(), f"{bench.name}: {int(over.any(1).sum())} outputs beyond the derived bound"
    bench.dut._log.info(
        "%s: %d of %d outputs within the derived bound (the rest: pole or saturated)",
        bench.name,
        int(applies.sum()),
        len(rows),
    )


# ---- tests ---------------------------------------------------------------------


@cocotb.test()
async def test_rom_sweep(dut):
    """One vector per ROM entry and Ny sign: every address read, in order. On Icarus a
    quarter of the entries (tb.bench.SWEEP_EVERY): every entry runs on Verilator."""
    await run_stimulus(dut, "rom_sweep", lambda rng: sweep_share(rom_sweep(SPEC, rng), rng), finish)


@cocotb.test()
@cocotb.parametrize(vectors=["sphere", "pole", "nonunit"])
async def test_random(dut, vectors):
    """Uniform on the sphere, crowded at the pole, and non-unit normals. On Icarus a
    third of the vectors (tb.bench.VECTORS_ON): the full sets run on Verilator."""
    m = N_RANDOM if vectors == "sphere" else max(N_RANDOM // 3, 200)
    await run_stimulus(dut, f"random_{vectors}", lambda rng: random_set(vectors, m, SPEC, rng), finish)


def sphere_rows(bench: Bench, m: int) -> np.ndarray:
    return random_set("sphere", m, SPEC, bench.np_rng)


def report_float_error(dut) -> None:
    """Last: print this build's coverage (the regression fails on a bin no build hit)
    and the float error of all outputs."""
    COVERAGE.save(last=True)
    dut._log.info(COVERAGE.report())
    if not CHECKED:
        dut._log.info("no outputs checked in this run (a single test selected): no float error to report")
        return
    rows = np.concatenate([r for r, _ in CHECKED])
    outs = np.concatenate([o for _, o in CHECKED])
    ad, nd = dequantize(rows[:, :3], SPEC.frac_bits), dequantize(rows[:, 3:6], SPEC.frac_bits)
    got = dequantize(outs, SPEC.frac_bits)
    against = {
        "float formula (9), exact A_R": f9_float(ad, nd),
        "float TBN, implied frame of N/|N|": exact_transform(ad, nd),
    }
    for name, ref in against.items():
        ang = angle_deg(got, ref)
        dut._log.info(
            "RTL (%s, %s) against %s, angle in degrees, %d outputs:\n%s",
            VARIANT.name,
            SPEC.tag,
            name,
            len(rows),
            format_bands(summarize_bands(ang, nd[:, 1]), "deg"),
        )


globals().update(stream_tests(__name__, sphere_rows, finish, final=report_float_error, directed=("directed", directed)))


# ---- the pytest regression -------------------------------------------------------


@rtl_regression(__name__)
def test_f9_rtl(sim, variant, spec_name):
    run_regression(sim, variant, spec_name)
