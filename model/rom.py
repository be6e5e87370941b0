"""ROM images generated from the spec: the A_R table of formula (9) and the
normalised reciprocal-square-root table.

A_R ROM (Fig. 2's PROM): entry ``k`` of ``2**R`` serves every |Ny| with
``floor(|Ny| * 2**R) == k``; |Ny| >= 1 (the pole, and non-unit normals beyond it)
is served by the last entry, so no address overflows. Entry values, before
quantisation to uQ(rom_int_bits).(rom_frac) (round half up, saturating):

* ``left``: A_R(k / 2**R), the paper's table;
* ``mid``: A_R((k + 1/2) / 2**R);
* ``minimax``: the value minimising the worst relative error over the
  representable |Ny| (multiples of 2**-FI) of the interval, below 1:
  ``2 f(lo) f(hi) / (f(lo) + f(hi))`` since A_R is increasing.

The rsqrt table: entry ``p * 2**(S-1) + k`` (p the exponent parity, k the top
S-1 mantissa bits after the leading one) holds 1/sqrt(m) for the mantissa
interval ``m in (1 + p) * [1 + k/2**(S-1), 1 + (k+1)/2**(S-1))``, as uQ1.(W+1),
sampled likewise (minimax over the continuous interval).

``tanspace rom --spec default --out build/rom`` writes the ``$readmemh`` images
(``python -m tanspace.model.rom`` too); the builds get theirs, and the generated
Verilog include, from ``tanspace.sim.generated``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

from .spec import DEFAULT_NAME, SPEC_HELP, Spec, SpecError, parse_spec


def a_r(y: np.ndarray) -> np.ndarray:
    """Exact A_R = 1/sqrt(1 - y^2) for |y| < 1, computed as 1/sqrt((1-y)(1+y))."""
    y = np.abs(np.asarray(y, dtype=np.float64))
    with np.errstate(divide="ignore", invalid="ignore"):
        return 1.0 / np.sqrt((1.0 - y) * (1.0 + y))


def _sample(lo: np.ndarray, hi: np.ndarray, f, how: str, mid: np.ndarray) -> np.ndarray:
    if how == "left":
        return f(lo)
    if how == "mid":
        return f(mid)
    flo, fhi = f(lo), f(hi)
    return 2.0 * flo * fhi / (flo + fhi)


def ar_interval(spec: Spec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per A_R ROM entry: the smallest and largest representable |Ny| < 1 that
    address it, and whether any does (entries a narrow input cannot reach)."""
    fi, r = spec.frac_bits, spec.rom_addr_bits
    k = np.arange(spec.rom_depth, dtype=np.int64)
    if fi >= r:
        lo_q = k << (fi - r)
        hi_q = ((k + 1) << (fi - r)) - 1
        reachable = np.ones(spec.rom_depth, dtype=bool)
    else:
        step = 1 << (r - fi)
        lo_q = hi_q = k // step
        reachable = (k % step) == 0
    hi_q = np.minimum(hi_q, (1 << fi) - 1)  # |Ny| >= 1 has no finite A_R
    return lo_q * spec.lsb, hi_q * spec.lsb, reachable


def ar_values(spec: Spec) -> np.ndarray:
    """The A_R table in float64, before quantisation."""
    r = spec.rom_addr_bits
    k = np.arange(spec.rom_depth, dtype=np.float64)
    lo, hi, reachable = ar_interval(spec)
    mid = (k + 0.5) / (1 << r)
    left = k / (1 << r)
    if spec.rom_sample == "left":
        return a_r(left)
    if spec.rom_sample == "mid":
        return a_r(mid)
    vals = _sample(lo, hi, a_r, "minimax", mid)
    return np.where(reachable, vals, a_r(mid))


def quantize_unsigned(v: np.ndarray, frac: int, width: int) -> np.ndarray:
    """Round half up to ``frac`` fraction bits, saturate to an unsigned ``width``-bit word."""
    q = np.floor(np.asarray(v, dtype=np.float64) * (1 << frac) + 0.5)
    return np.clip(q, 0, (1 << width) - 1).astype(np.int64)


def ar_rom(spec: Spec) -> np.ndarray:
    """The A_R ROM words (int64, uQ(rom_int_bits).(rom_frac)), as the RTL reads them."""
    return quantize_unsigned(ar_values(spec), spec.rom_frac, spec.rom_word_bits)


def ar_rom_rel_error(spec: Spec) -> np.ndarray:
    """Per entry: max |A_R,q / A_R(|Ny|) - 1| over the representable |Ny| < 1 that
    address it (0 for entries no input reaches). A_R is monotonic, so the extremes
    sit at the ends of the interval."""
    lo, hi, reachable = ar_interval(spec)
    q = ar_rom(spec) * 2.0**-spec.rom_frac
    err = np.maximum(np.abs(q / a_r(lo) - 1.0), np.abs(q / a_r(hi) - 1.0))
    return np.where(reachable, err, 0.0)


def ar_address(ny_q: np.ndarray, spec: Spec) -> np.ndarray:
    """ROM address of sQ1.FI integers Ny: floor(|Ny| * 2**R), clamped to the last entry."""
    mag = np.abs(np.asarray(ny_q, dtype=np.int64))
    fi, r = spec.frac_bits, spec.rom_addr_bits
    addr = mag >> (fi - r) if fi >= r else mag << (r - fi)
    return np.minimum(addr, spec.rom_depth - 1)


def ar_address_float(ny: np.ndarray, spec: Spec) -> np.ndarray:
    """The same address for float |Ny| (the float model with the quantised ROM)."""
    a = np.floor(np.abs(np.asarray(ny, dtype=np.float64)) * spec.rom_depth)
    return np.minimum(a, spec.rom_depth - 1).astype(np.int64)


# ---- normalised rsqrt table ---------------------------------------------------


def rsqrt_values(spec: Spec, bits: int | None = None) -> np.ndarray:
    """The rsqrt table in float64 (``bits`` address bits, default the spec's):
    index = parity * 2**(S-1) + mantissa bits."""
    half = (1 << (bits or spec.rsqrt_addr_bits)) // 2
    k = np.arange(half, dtype=np.float64)
    out = []
    for parity in (0, 1):
        base = 1.0 + parity
        lo = base * (1.0 + k / half)
        hi = base * (1.0 + (k + 1.0) / half)
        mid = 0.5 * (lo + hi)
        out.append(_sample(lo, hi, lambda m: 1.0 / np.sqrt(m), spec.rsqrt_sample, mid))
    return np.concatenate(out)


def rsqrt_rom(spec: Spec, bits: int | None = None) -> np.ndarray:
    """The rsqrt table words (int64, uQ1.(W+1)); ``bits`` address bits (default the spec's)."""
    return quantize_unsigned(rsqrt_values(spec, bits), spec.rsqrt_frac, spec.rsqrt_word_bits)


def rsqrt_lin_rom(spec: Spec) -> tuple[np.ndarray, np.ndarray]:
    """The linear rsqrt table (``rsqrt_addr_bits``): per entry f(m_k) = 1/sqrt(m_k) at
    its interval's left end (uQ1.(W+1)), and the slope f(m_k) - f(m_k+1) in FR + 4
    fraction bits, both from values rounded half up (int64 arrays)."""
    half = spec.rsqrt_depth // 2
    k = np.arange(half + 1, dtype=np.float64)
    fr, extra = spec.rsqrt_frac, spec.RSQRT_LIN_SLOPE_EXTRA
    y0, slope = [], []
    for parity in (0, 1):
        f = 1.0 / np.sqrt((1.0 + parity) * (1.0 + k / half))
        ends = np.floor(f * (1 << (fr + extra)) + 0.5).astype(np.int64)
        y0.append(quantize_unsigned(f[:-1], fr, spec.rsqrt_word_bits))
        slope.append(ends[:-1] - ends[1:])
    y0_all, slope_all = np.concatenate(y0), np.concatenate(slope)
    if slope_all.max() >= 1 << spec.rsqrt_lin_slope_bits:
        raise ValueError(f"a slope needs more than {spec.rsqrt_lin_slope_bits} bits")  # the spec's bound is wrong
    return y0_all, slope_all


def rsqrt_lin_words(spec: Spec) -> np.ndarray:
    """The linear table's words as the ROM holds them: {slope, f(m_k)}."""
    y0, slope = rsqrt_lin_rom(spec)
    return (slope << spec.rsqrt_word_bits) | y0


def robust_rsqrt_rom(spec: Spec) -> np.ndarray:
    """The robust formula (9)'s rsqrt table (``robust_rsqrt_addr_bits``)."""
    return rsqrt_rom(spec, spec.robust_rsqrt_addr_bits)


def rsqrt_rom_rel_error(spec: Spec, bits: int | None = None) -> np.ndarray:
    """Per entry: max relative error of the quantised word over its mantissa interval."""
    half = (1 << (bits or spec.rsqrt_addr_bits)) // 2
    k = np.arange(half, dtype=np.float64)
    q = rsqrt_rom(spec, bits) * 2.0**-spec.rsqrt_frac
    lo = np.concatenate([1.0 + k / half, 2.0 * (1.0 + k / half)])
    hi = np.concatenate([1.0 + (k + 1) / half, 2.0 * (1.0 + (k + 1) / half)])
    return np.maximum(np.abs(q * np.sqrt(lo) - 1.0), np.abs(q * np.sqrt(hi) - 1.0))


# ---- files --------------------------------------------------------------------


def hex_image(words: np.ndarray, width: int, title: str) -> str:
    """A ``$readmemh`` image: a comment line, then one word per line."""
    digits = (width + 3) // 4
    body = "\n".join(f"{int(w):0{digits}x}" for w in words)
    return f"// {title}\n{body}\n"


def rom_paths(spec: Spec, out_dir: Path) -> dict[str, Path]:
    """Where the images of ``spec`` live under ``out_dir``: keys ``ar``, ``rsqrt``
    (the TBN's) and ``rsqrt_robust``."""
    ar_name = f"ar_w{spec.width}_r{spec.rom_addr_bits}_{spec.rom_sample}_q{spec.rom_int_bits}.{spec.rom_frac}.hex"

    def rs(bits: int) -> str:
        return f"rsqrt_w{spec.width}_s{bits}_{spec.rsqrt_sample}.hex"

    return {
        "ar": out_dir / ar_name,
        "rsqrt": out_dir / rs(spec.rsqrt_addr_bits),
        "rsqrt_robust": out_dir / rs(spec.robust_rsqrt_addr_bits),
        "rsqrt_lin": out_dir / f"rsqrt_lin_w{spec.width}_s{spec.rsqrt_addr_bits}.hex",
    }


def write_roms(spec: Spec, out_dir: Path) -> dict[str, Path]:
    """Write the images for ``spec`` (only when their content changed); return their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = rom_paths(spec, out_dir)
    ar_path, rs_path, rb_path, rl_path = paths["ar"], paths["rsqrt"], paths["rsqrt_robust"], paths["rsqrt_lin"]
    images = {
        ar_path: hex_image(
            ar_rom(spec),
            spec.rom_word_bits,
            f"A_R = 1/sqrt(1-Ny^2), {spec.rom_depth} x uQ{spec.rom_int_bits}.{spec.rom_frac}, "
            f"{spec.rom_sample}; generated from model/spec.py, do not edit",
        ),
        rs_path: hex_image(
            rsqrt_rom(spec),
            spec.rsqrt_word_bits,
            f"1/sqrt(m), {spec.rsqrt_depth} x uQ1.{spec.rsqrt_frac}, {spec.rsqrt_sample}; "
            "generated from model/spec.py, do not edit",
        ),
        rb_path: hex_image(
            robust_rsqrt_rom(spec),
            spec.rsqrt_word_bits,
            f"1/sqrt(m), {1 << spec.robust_rsqrt_addr_bits} x uQ1.{spec.rsqrt_frac}, {spec.rsqrt_sample}; "
            "generated from model/spec.py, do not edit",
        ),
        rl_path: hex_image(
            rsqrt_lin_words(spec),
            spec.rsqrt_lin_word_bits,
            f"1/sqrt(m) linear, {spec.rsqrt_depth} x {{slope uQ0.{spec.rsqrt_frac + spec.RSQRT_LIN_SLOPE_EXTRA} "
            f"({spec.rsqrt_lin_slope_bits} bits), f(left end) uQ1.{spec.rsqrt_frac}}}; "
            "generated from model/spec.py, do not edit",
        ),
    }
    for path, text in images.items():
        if not path.exists() or path.read_text() != text:
            write_atomic(path, text)
    return paths


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename, so a
    simulator started by another process never reads half an image."""
    # a name unique to this writer (process and thread): two writers of one image never share it
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default=DEFAULT_NAME, help=SPEC_HELP)
    ap.add_argument("--out", type=Path, default=Path("build/rom"), help="folder (default build/rom)")
    args = ap.parse_args(argv)
    try:
        spec = parse_spec(args.spec)
    except (SpecError, ValueError) as exc:
        ap.error(f"--spec: {exc}")
    paths = write_roms(spec, args.out)
    print("\n".join(str(p) for p in paths.values()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
