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
import os
import shutil
import tempfile
import time
from collections import deque
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tanspace.cli.progress import Progress
from tanspace.model.f9 import f9_float
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.metrics import angle_deg
from tanspace.model.spec import Spec
from tanspace.model.tbn import tbn_fixed, tbn_float
from tanspace.registry import Design, Vectors
from tanspace.render import scenes as sc
from tanspace.render.figures import diff_map, thumb_step, write_compare, write_diff
from tanspace.render.maps import sample_bilinear
from tanspace.render.png import PngStream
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


def quantized(inp: Inputs, spec: Spec, names: tuple[str, ...] = ("A", "T", "B", "N")) -> Vectors:
    """The blocks ``names`` of ``inp``, quantised to sQ1.FI."""
    have = {"A": inp.a, "T": inp.t, "B": inp.b, "N": inp.n}
    return {name: quantize(have[name], spec, name) for name in names}


def rtl_vectors(inp: Inputs, variant: Design, spec: Spec, q: Vectors | None = None) -> Vectors:
    """The blocks ``variant`` takes, quantised (from ``q``, the :func:`quantized`
    blocks, when given); an axis block gets the scene's polar axis."""
    q = q if q is not None else quantized(inp, spec, tuple(b for b in variant.blocks if b != "axis"))
    return {name: inp.extra["axis"] if name == "axis" else q[name] for name in variant.blocks}


def split_lh(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return v[0::2], v[1::2]


#: rendered pixels per band: a render goes through in row bands of about this many
#: pixels (about 1.1 KB each while in flight), so its memory is the map and the heat
#: map (a byte a pixel), whatever the size: the images leave band by band
BAND_PIXELS = 1 << 17
#: bands computed at once, each its RTL run beside its references (2 cores: while one
#: band's simulator runs, the other band's NumPy work does)
BAND_WORKERS = 2
#: renders above this many pixels say when they start drawing their figures (seconds)
LOG_WRITES_ABOVE = 1 << 21
IMAGES = ("rtl", "tbn_float", "tbn_fixed", "f9_float")


@dataclass
class _BandResult:
    """One row band's images and what it adds to the scene's statistics."""

    rows: tuple[int, int]
    images: dict[str, np.ndarray]  # uint8 (rows, W, 3) each of IMAGES
    mask: np.ndarray  # (rows, W) bool: the pixels rendered
    diffs: dict[str, ImageDiff]
    vectors: int
    mismatches: int
    first_bad: tuple[int, list[int], list[int]] | None  # (vector in the band, RTL, model)
    cycles: int
    sim_s: float
    ang_sum: float
    ang_n: int
    ang_max: float


def _work_prefix(out_dir: Path) -> str:
    """How the hidden name starts that a scene folder is written under, beside its
    place, before it is swapped in; the writer's process id follows."""
    return f".{out_dir.name}."


def _remove_orphans(out_dir: Path) -> None:
    """Remove the work folders of ``out_dir`` whose writer is gone (a SIGKILL gives no
    process a chance to clean up): a later render of the same scene tidies them."""
    prefix = _work_prefix(out_dir)
    if not out_dir.parent.is_dir():
        return
    for work in out_dir.parent.glob(f"{prefix}*"):
        pid = work.name[len(prefix) :].split(".", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            os.kill(int(pid), 0)
        except ProcessLookupError:
            shutil.rmtree(work, ignore_errors=True)
        except PermissionError:
            pass  # alive, another user's


@contextmanager
def _made_for(folder: Path) -> Iterator[None]:
    """Make ``folder`` (and its missing parents); if the block fails, remove the ones
    made here that are still empty, so an interrupted first render leaves nothing."""
    made = [d for d in (folder, *folder.parents) if not d.exists()]  # deepest first
    folder.mkdir(parents=True, exist_ok=True)
    try:
        yield
    except BaseException:
        for d in made:
            if d.is_dir() and not any(d.iterdir()):
                d.rmdir()
        raise


@dataclass(frozen=True)
class _Scene:
    """What every band of one render shares."""

    nmap: np.ndarray
    scene: str
    size: tuple[int, int]
    variant: Design
    sim: str
    spec: Spec
    run_cmd: list[str]  # build_batch's, built once for the render
    rtl_pool: ThreadPoolExecutor  # where the bands' RTL runs go
    heat: np.ndarray  # uint8 (H, W): largest channel |rtl - tbn_float|, filled band by band


def _render_band(rows: tuple[int, int], job: _Scene) -> _BandResult:
    """One row band: its RTL run (on ``job.rtl_pool``) beside its references, shaded;
    its rows of ``job.heat`` filled. Runs in a worker thread; bands write disjoint rows."""
    nmap, variant, spec = job.nmap, job.variant, job.spec
    geo = sc.make(job.scene, job.size, nmap.shape[:2], rows)
    n_ts = nmap[rows[0] : rows[1]].reshape(-1, 3) if geo.texel_exact else sample_bilinear(nmap, geo.u, geo.v)
    inp = scene_inputs(geo)
    q = quantized(inp, spec)
    rtl_in = rtl_vectors(inp, variant, spec, q)
    run = job.rtl_pool.submit(
        run_batch, rtl_in, variant, spec, sim=job.sim, check=False, chunk=1 << 18, jobs=1, run_cmd=job.run_cmd
    )
    refs = {"tbn_float": tbn_float(inp.a, inp.t, inp.b, inp.n)}
    refs["tbn_fixed"] = dequantize(tbn_fixed(q["A"], q["T"], q["B"], q["N"], spec), spec.frac_bits)
    with np.errstate(invalid="ignore", over="ignore"):
        refs["f9_float"] = f9_float(inp.a, inp.n)
    expect = variant.outputs(rtl_in, spec)
    res = run.result()
    bad = (res.outputs != expect).any(1)
    first_bad = None
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        first_bad = (i, res.outputs[i].tolist(), expect[i].tolist())
    rtl = dequantize(res.outputs, spec.frac_bits)
    r0, r1 = rows
    images = {}
    for name, vecs in (("rtl", rtl), *refs.items()):
        images[name] = to_image(geo.mask, shade(n_ts, *split_lh(vecs)))
    diffs = {name: ImageDiff() for name in ("rtl", "tbn_fixed", "f9_float")}
    for name, diff in diffs.items():
        diff.add(images[name], images["tbn_float"], geo.mask)
    job.heat[r0:r1] = diff_map(images["rtl"], images["tbn_float"])
    ang = angle_deg(rtl, refs["tbn_float"])
    ang_n = int(np.count_nonzero(~np.isnan(ang)))
    return _BandResult(
        rows,
        images,
        geo.mask,
        diffs,
        len(res.outputs),
        int(bad.sum()),
        first_bad,
        res.cycles,
        res.sim_seconds,
        float(np.nansum(ang)),
        ang_n,
        float(np.nanmax(ang)) if ang_n else -np.inf,
    )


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
    (BAND_WORKERS at a time, each band's RTL run beside its references; the images
    are compressed band by band as they come, in order); write the scene folder
    ``out_dir`` (its images, stats.json with ``extra`` added, stats.md)."""
    t0 = time.perf_counter()
    width, height = sc.frame(scene, size, nmap.shape[:2])
    step = max(1, BAND_PIXELS // width)
    bands = [(r, min(r + step, height)) for r in range(0, height, step)]
    heat = np.empty((height, width), dtype=np.uint8)
    k = thumb_step((height, width))  # compare.png's panels: every k-th row and column
    thumbs: dict[str, list[np.ndarray]] = {name: [] for name in IMAGES}
    pixels = 0
    diffs = {name: ImageDiff() for name in ("rtl", "tbn_fixed", "f9_float")}
    ang_sum, ang_n, ang_max = 0.0, 0, -np.inf
    count = mismatches = cycles = 0
    sim_s, first_bad = 0.0, None
    bar = Progress(
        f"{scene}: {len(bands)} band(s) of {width}x{min(step, height)} through {variant.name} on {sim}", height
    )
    run_cmd, _ = build_batch(variant, spec, sim, log=log)  # a first build takes 15-25 s: it says so

    # the scene folder appears complete or not at all: written beside its place, then
    # swapped in (an interrupted run leaves no half-written folder, only the old one)
    _remove_orphans(out_dir)
    with (
        _made_for(out_dir.parent),
        tempfile.TemporaryDirectory(prefix=f"{_work_prefix(out_dir)}{os.getpid()}.", dir=out_dir.parent) as tmp,
        ExitStack() as files,
        ThreadPoolExecutor(max_workers=BAND_WORKERS) as band_pool,
        ThreadPoolExecutor(max_workers=BAND_WORKERS) as rtl_pool,
    ):
        work = Path(tmp) / out_dir.name
        work.mkdir()
        pngs = {name: files.enter_context(PngStream(work / f"{name}.png", width, height, 3)) for name in IMAGES}
        mask_png = files.enter_context(PngStream(work / "mask.png", width, height, 1))
        pending: deque[Future] = deque()
        job = _Scene(nmap, scene, size, variant, sim, spec, run_cmd, rtl_pool, heat)

        def collect(band: _BandResult) -> None:
            """Merge a finished band, in order, and compress its rows."""
            nonlocal ang_sum, ang_n, ang_max, count, mismatches, cycles, sim_s, first_bad, pixels
            if band.first_bad is not None and first_bad is None:
                i, got, want = band.first_bad
                first_bad = (count + i, got, want)
            mismatches += band.mismatches
            count += band.vectors
            cycles += band.cycles
            sim_s += band.sim_s
            for name, diff in diffs.items():
                diff.merge(band.diffs[name])
            ang_sum += band.ang_sum
            ang_n += band.ang_n
            ang_max = max(ang_max, band.ang_max)
            r0, r1 = band.rows
            keep = np.arange(-r0 % k, r1 - r0, k)  # the band's rows of the panels
            for name, png in pngs.items():
                png.rows(band.images[name])
                thumbs[name].append(band.images[name][keep, ::k])
            mask_png.rows(band.mask.astype(np.uint8) * 255)
            pixels += int(band.mask.sum())
            bar.advance(r1 - r0)

        try:
            for rows in bands:
                pending.append(band_pool.submit(_render_band, rows, job))
                if len(pending) > BAND_WORKERS:  # bounded: at most BAND_WORKERS + 1 bands in memory
                    collect(pending.popleft().result())
            while pending:
                collect(pending.popleft().result())
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
        bar.close()
        files.close()  # the PNG streams, each checked complete

        stats: dict[str, object] = {
            "scene": scene,
            "variant": variant.name,
            "sim": sim,
            "width": width,
            "height": height,
            "pixels": pixels,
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

        if pixels > LOG_WRITES_ABOVE:
            log(f"{scene}: drawing diff.png and compare.png ({pixels:,} pixels)")
        title = f"{scene}, {variant.name} on {sim} ({spec.tag})"
        write_diff(work / "diff.png", heat, title)
        psnr_txt = psnr_text(stats["psnr_db"])
        caption = (
            f"{title}: PSNR {psnr_txt} dB against float TBN, max {stats['max_abs_lsb']} LSB, "
            f"A' angle mean {stats['mean_ang_deg']:.3g} / max {stats['max_ang_deg']:.3g} deg, "
            f"{mismatches} RTL/model mismatches"
        )
        panels = {name: np.concatenate(parts) for name, parts in thumbs.items()}
        write_compare(
            work / "compare.png",
            [
                (f"rtl ({variant.name})", panels["rtl"]),
                ("tbn_float (reference)", panels["tbn_float"]),
                ("tbn_fixed", panels["tbn_fixed"]),
                ("f9_float", panels["f9_float"]),
            ],
            heat,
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
