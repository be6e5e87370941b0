"""``tanspace render``: whole normal-map images through the RTL, with the
reference renders beside them.

Per scene, every rendered pixel's L and H (in this order, interleaved) go
through the RTL of the chosen variant on the batch path; each output is
compared bit for bit with the model. Written to ``<out>/<name>/<scene>/``:
rtl.png, tbn_float.png (the reference), tbn_fixed.png, f9_float.png, diff.png,
compare.png, mask.png (the rendered pixels), stats.json and stats.md.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

from tanspace.cli.progress import Progress
from tanspace.model.f9 import f9_float
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.metrics import angle_deg
from tanspace.model.spec import Spec
from tanspace.model.tbn import tbn_fixed, tbn_float
from tanspace.registry import Design, Vectors
from tanspace.render import scenes as sc
from tanspace.render.figures import diff_map, write_compare, write_diff
from tanspace.render.maps import sample_bilinear
from tanspace.render.shade import ImageDiff, image_stats, psnr_text, shade, to_image
from tanspace.sim.batch import build_batch, run_batch

STAT_KEYS = (
    "scene",
    "variant",
    "sim",
    "width",
    "height",
    "pixels",
    "vectors",
    "mismatches",
    "psnr_db",
    "max_abs_lsb",
    "mean_abs_lsb",
    "frac_gt_1lsb",
    "mean_ang_deg",
    "max_ang_deg",
    "pixels_per_s",
    "wall_s",
)


class RenderFailed(RuntimeError):
    """The RTL disagreed with the model on some pixels (stats are still written)."""


@dataclass
class Inputs:
    """What the engines transform: A = L and H interleaved per pixel, with N, T, B."""

    a: np.ndarray
    n: np.ndarray
    t: np.ndarray
    b: np.ndarray
    extra: dict = field(default_factory=dict)


def scene_inputs(geo: sc.Geometry) -> Inputs:
    lvec, hvec = geo.light_half()
    a = np.stack([lvec, hvec], axis=1).reshape(-1, 3)
    rep = lambda x: np.repeat(x, 2, axis=0)  # noqa: E731
    axis = np.full(len(a), 1 if geo.pole == "z" else 0, dtype=np.int64)
    return Inputs(a, rep(geo.n), rep(geo.t), rep(geo.b), {"axis": axis})


def rtl_vectors(inp: Inputs, variant: Design, spec: Spec) -> Vectors:
    """The blocks ``variant`` takes, quantised; an axis block gets the scene's polar axis."""
    have = {"A": inp.a, "T": inp.t, "B": inp.b, "N": inp.n}
    out: Vectors = {}
    for name in variant.blocks:
        out[name] = inp.extra["axis"] if name == "axis" else quantize(have[name], spec, name)
    return out


def split_lh(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return v[0::2], v[1::2]


#: rendered pixels per band: a render goes through in row bands of about this many
#: pixels (about 1.1 KB each while in flight, two bands at a time), so its memory is
#: the four 8-bit images and the map, whatever the size
BAND_PIXELS = 1 << 17
#: renders above this many pixels say when they start writing their images (seconds of PNG)
LOG_WRITES_ABOVE = 1 << 21


@dataclass
class _Band:
    """One row band in flight: its geometry, inputs, RTL run and references."""

    rows: tuple[int, int]
    geo: sc.Geometry
    n_ts: np.ndarray
    rtl_in: Vectors
    rtl_run: object  # the Future of its batch run
    refs: dict[str, np.ndarray] = field(default_factory=dict)
    expect: np.ndarray | None = None


def render_scene(
    nmap: np.ndarray,
    scene: str,
    size: tuple[int, int],
    variant: Design,
    sim: str,
    spec: Spec,
    out_dir: Path,
    log=print,
    extra: dict[str, object] | None = None,
) -> dict[str, object]:
    """Render ``scene`` through ``variant``'s RTL beside the references, in row bands
    (the RTL run of one band overlaps the references of the next); write the scene
    folder ``out_dir`` (its images, stats.json with ``extra`` added, stats.md)."""
    t0 = time.perf_counter()
    width, height = sc.frame(scene, size, nmap.shape[:2])
    step = max(1, BAND_PIXELS // width)
    bands = [(r, min(r + step, height)) for r in range(0, height, step)]
    names = ("rtl", "tbn_float", "tbn_fixed", "f9_float")
    images = {name: np.empty((height, width, 3), dtype=np.uint8) for name in names}
    mask = np.zeros((height, width), dtype=bool)
    diffs = {name: ImageDiff() for name in ("rtl", "tbn_fixed", "f9_float")}
    ang_sum, ang_n, ang_max = 0.0, 0, -np.inf
    count = mismatches = cycles = 0
    sim_s, first_bad = 0.0, None
    bar = Progress(
        f"{scene}: {len(bands)} band(s) of {width}x{min(step, height)} through {variant.name} on {sim}", height
    )

    def start(rows: tuple[int, int]) -> _Band:
        geo = sc.make(scene, size, nmap.shape[:2], rows)
        n_ts = nmap[rows[0] : rows[1]].reshape(-1, 3) if geo.texel_exact else sample_bilinear(nmap, geo.u, geo.v)
        inp = scene_inputs(geo)
        rtl_in = rtl_vectors(inp, variant, spec)
        run = pool.submit(run_batch, rtl_in, variant, spec, sim=sim, check=False, chunk=1 << 18)
        band = _Band(rows, geo, n_ts, rtl_in, run)
        band.refs["tbn_float"] = tbn_float(inp.a, inp.t, inp.b, inp.n)
        q = [quantize(x, spec) for x in (inp.a, inp.t, inp.b, inp.n)]
        band.refs["tbn_fixed"] = dequantize(tbn_fixed(*q, spec), spec.frac_bits)
        with np.errstate(invalid="ignore", over="ignore"):
            band.refs["f9_float"] = f9_float(inp.a, inp.n)
        band.expect = variant.outputs(rtl_in, spec)
        return band

    def finish(band: _Band) -> None:
        nonlocal ang_sum, ang_n, ang_max, count, mismatches, cycles, sim_s, first_bad
        res = band.rtl_run.result()
        bad = (res.outputs != band.expect).any(1)
        if bad.any() and first_bad is None:
            i = int(np.flatnonzero(bad)[0])
            first_bad = (count + i, res.outputs[i].tolist(), band.expect[i].tolist())
        mismatches += int(bad.sum())
        count += len(res.outputs)
        cycles += res.cycles
        sim_s += res.sim_seconds
        rtl = dequantize(res.outputs, spec.frac_bits)
        r0, r1 = band.rows
        geo = band.geo
        mask[r0:r1] = geo.mask
        for name, vecs in (("rtl", rtl), *band.refs.items()):
            images[name][r0:r1] = to_image(geo.mask, shade(band.n_ts, *split_lh(vecs)))
        for name, diff in diffs.items():
            diff.add(images[name][r0:r1], images["tbn_float"][r0:r1], geo.mask)
        ang = angle_deg(rtl, band.refs["tbn_float"])
        ang_sum += float(np.nansum(ang))
        ang_n += int(np.count_nonzero(~np.isnan(ang)))
        if ang_n:
            ang_max = max(ang_max, float(np.nanmax(ang)))
        bar.advance(r1 - r0)

    build_batch(variant, spec, sim, log=log)  # a first build takes 15-25 s: say so before it starts
    with ThreadPoolExecutor(max_workers=1) as pool:
        previous = None
        for rows in bands:
            band = start(rows)  # its RTL runs while the last band is shaded
            if previous is not None:
                finish(previous)
            previous = band
        if previous is not None:
            finish(previous)
    bar.close()

    stats: dict[str, object] = {
        "scene": scene,
        "variant": variant.name,
        "sim": sim,
        "width": width,
        "height": height,
        "pixels": int(mask.sum()),
        "vectors": count,
        "mismatches": mismatches,
        **diffs["rtl"].stats(),
        "mean_ang_deg": ang_sum / ang_n if ang_n else None,
        "max_ang_deg": ang_max if ang_n else None,
        "spec": spec.tag,
        "rtl_sim_s": sim_s,
        "rtl_cycles": cycles,
        **(extra or {}),
    }
    for name in ("tbn_fixed", "f9_float"):
        s = diffs[name].stats()
        stats[f"{name}_psnr_db"] = s["psnr_db"]
        stats[f"{name}_max_abs_lsb"] = s["max_abs_lsb"]
    pixels = stats["pixels"]

    # the scene folder appears complete or not at all: written beside its place, then
    # swapped in (an interrupted run leaves no half-written folder, only the old one)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{out_dir.name}.", dir=out_dir.parent) as tmp:
        work = Path(tmp) / out_dir.name
        work.mkdir()
        if pixels > LOG_WRITES_ABOVE:
            log(f"{scene}: writing the images ({pixels:,} pixels)")
        for name, img in images.items():
            Image.fromarray(img).save(work / f"{name}.png", compress_level=1)
        Image.fromarray(mask).save(work / "mask.png")
        title = f"{scene}, {variant.name} on {sim} ({spec.tag})"
        write_diff(work / "diff.png", images["rtl"], images["tbn_float"], title)
        psnr_txt = psnr_text(stats["psnr_db"])
        caption = (
            f"{title}: PSNR {psnr_txt} dB against float TBN, max {stats['max_abs_lsb']} LSB, "
            f"A' angle mean {stats['mean_ang_deg']:.3g} / max {stats['max_ang_deg']:.3g} deg, "
            f"{mismatches} RTL/model mismatches"
        )
        write_compare(
            work / "compare.png",
            [
                (f"rtl ({variant.name})", images["rtl"]),
                ("tbn_float (reference)", images["tbn_float"]),
                ("tbn_fixed", images["tbn_fixed"]),
                ("f9_float", images["f9_float"]),
            ],
            diff_map(images["rtl"], images["tbn_float"]),
            caption,
        )
        wall = time.perf_counter() - t0
        stats["wall_s"] = wall
        stats["pixels_per_s"] = pixels / wall
        (work / "stats.json").write_text(json.dumps(stats, indent=2, allow_nan=False) + "\n")
        (work / "stats.md").write_text(stats_markdown(stats))
        if out_dir.exists():
            shutil.rmtree(out_dir)
        work.rename(out_dir)
    log(
        f"{scene}: {pixels:,} pixels, {mismatches} mismatches, PSNR {psnr_txt} dB, "
        f"max {stats['max_abs_lsb']} LSB, {wall:.1f} s -> {out_dir}"
    )
    if mismatches:
        i, got, want = first_bad
        raise RenderFailed(
            f"{scene}: {mismatches} of {count} RTL outputs differ from the model (first: vector {i}, "
            f"RTL {got}, model {want}); stats in {out_dir / 'stats.json'}"
        )
    return stats


def model_render(
    nmap: np.ndarray, scene: str, size: tuple[int, int], variant: Design, spec: Spec
) -> dict[str, float | str]:
    """8-bit statistics of a render whose L', H' come from ``variant``'s bit-exact
    model, against the float TBN render; no files written."""
    geo = sc.make(scene, size, nmap.shape[:2])
    n_ts = nmap.reshape(-1, 3) if geo.texel_exact else sample_bilinear(nmap, geo.u, geo.v)
    inp = scene_inputs(geo)
    ref = to_image(geo.mask, shade(n_ts, *split_lh(tbn_float(inp.a, inp.t, inp.b, inp.n))))
    out = dequantize(variant.outputs(rtl_vectors(inp, variant, spec), spec), spec.frac_bits)
    img = to_image(geo.mask, shade(n_ts, *split_lh(out)))
    return image_stats(img, ref, geo.mask)


def stat_text(key: str, val: object) -> str:
    """One stats.json value for text: floats to 4 digits, a null PSNR as "inf"."""
    if key.endswith("psnr_db") and val is None:
        return "inf"
    return f"{val:.4g}" if isinstance(val, float) else str(val)


def stats_markdown(stats: dict[str, object]) -> str:
    rows = ["| key | value |", "|---|---|"]
    for key in (*STAT_KEYS, *[k for k in stats if k not in STAT_KEYS]):
        rows.append(f"| {key} | {stat_text(key, stats[key])} |")
    return "\n".join(rows) + "\n"
