"""``tanspace render``: whole normal-map images through the RTL, with the
reference renders beside them.

Per scene, every rendered pixel's L and H (in this order, interleaved) go
through the RTL of the chosen variant on the batch path; each output is
compared bit for bit with the model. Written to ``<out>/<name>/<scene>/``:
rtl.png, truth.png (the reference: the map shaded as its baker meant it),
tbn_float.png and tbn_fixed.png (the TBN baseline on the frame a renderer has),
f9_float.png, diff.png, compare.png, mask.png (the rendered pixels), stats.json and
stats.md; a mesh scene adds rtl_original.png (the RTL's output shaded with the
original map: the frame mismatch) and causes.png (each pixel's error coloured by its
cause). On the map scenes the frame is orthonormal and exact, so truth.png is float
TBN shaded with the map; on a mesh it is the MikkTSpace decode of the map in object
space, and float TBN on the interpolated frame is an approximation of it.
"""

from __future__ import annotations

import functools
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
from typing import Any

import numpy as np

from tanspace.cluster import ClientPool
from tanspace.fit.budget import Budget, figures, pixel_errors
from tanspace.model import rows
from tanspace.model.f9 import f9_float
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.metrics import angle_deg
from tanspace.model.spec import Spec
from tanspace.model.tbn import tbn_fixed, tbn_float
from tanspace.progress import Progress
from tanspace.registry import Design, Vectors, get_design
from tanspace.render import scenes as sc
from tanspace.render.figures import DIFF_RANGE, diff_map, thumb_step, write_compare, write_diff
from tanspace.render.png import PngStream
from tanspace.render.shade import ImageDiff, psnr_text, shade, to_image
from tanspace.sim.batch import BatchResult, BatchSim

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
    """What the engines transform: A = L and H interleaved per pixel, with N (unit: a
    formula (9) core's) and the TBN frame T, B, N_frame (a mesh's: not normalised)."""

    a: np.ndarray
    n: np.ndarray
    t: np.ndarray
    b: np.ndarray
    extra: dict = field(default_factory=dict)
    n_frame: np.ndarray | None = None  # the TBN frame's N, if not n

    @property
    def n_tbn(self) -> np.ndarray:
        return self.n if self.n_frame is None else self.n_frame


def scene_inputs(geo: sc.Geometry, axis: np.ndarray) -> Inputs:
    """L and H per pixel, interleaved, with the pixel's N, T, B and polar-axis bit."""
    lvec, hvec = geo.light_half()
    a = np.stack([lvec, hvec], axis=1).reshape(-1, 3)
    rep = lambda x: np.repeat(x, 2, axis=0)  # noqa: E731
    n_frame = None if geo.n_frame is None else rep(geo.n_frame)
    return Inputs(a, rep(geo.n), rep(geo.t), rep(geo.b), {"axis": rep(axis)}, n_frame)


def quantized(inp: Inputs, spec: Spec, names: tuple[str, ...] = ("A", "T", "B", "N", "NT")) -> Vectors:
    """The blocks ``names`` of ``inp``, quantised to sQ1.FI (NT: the TBN frame's N)."""
    have = {"A": inp.a, "T": inp.t, "B": inp.b, "N": inp.n, "NT": inp.n_tbn}
    label = {"NT": "N"}  # the error messages name the vector, not the block
    return {name: quantize(have[name], spec, label.get(name, name)) for name in names}


def rtl_vectors(inp: Inputs, variant: Design, spec: Spec, q: Vectors | None = None) -> Vectors:
    """The blocks ``variant`` takes (from ``q``, the :func:`quantized` blocks, when
    given, else quantised here): a core that takes T and B gets the TBN frame's N, a
    formula (9) core the unit N; an axis block gets the scene's polar axis."""
    q = q if q is not None else quantized(inp, spec)
    n = q["NT"] if "T" in variant.blocks else q["N"]
    return variant.blocks_of(spec, A=q["A"], N=n, T=q.get("T"), B=q.get("B"), axis=inp.extra["axis"])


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
IMAGES = ("rtl", "truth", "tbn_float", "tbn_fixed", "f9_float")
REFERENCE = "truth"  # what every image is compared with


#: normal-error histogram: 0, then log-spaced bin edges in degrees (quantiles are read
#: as a bin's upper edge: at most 1.2% above the true value)
ERR_EDGES = np.concatenate([[0.0], np.logspace(-5, np.log10(180.0), 1400)])
CAUSE_COLOURS = np.array([[160, 160, 160], [230, 40, 40], [60, 110, 230], [240, 200, 40], [200, 70, 220]], np.uint8)


class ErrorStats:
    """Per-pixel errors (degrees) accumulated band by band: a histogram for the
    quantiles, the exact maximum, the count."""

    def __init__(self) -> None:
        self.hist = np.zeros(len(ERR_EDGES), dtype=np.int64)
        self.max = 0.0
        self.n = 0

    def add(self, err: np.ndarray) -> None:
        if not np.isfinite(err).all():
            raise ValueError("an error statistic got a non-finite value")
        if err.size:
            self.hist += np.bincount(np.searchsorted(ERR_EDGES, err, side="left"), minlength=len(ERR_EDGES))[
                : len(ERR_EDGES)
            ]
            self.max = max(self.max, float(err.max()))
            self.n += err.size

    def merge(self, other: ErrorStats) -> None:
        self.hist += other.hist
        self.max = max(self.max, other.max)
        self.n += other.n

    def quantile(self, q: float) -> float | None:
        if not self.n:
            return None
        k = int(np.searchsorted(np.cumsum(self.hist), q * self.n, side="left"))
        return float(min(ERR_EDGES[min(k, len(ERR_EDGES) - 1)], self.max))

    def stats(self) -> dict[str, float | None]:
        return {
            "median_deg": self.quantile(0.5),
            "p99_deg": self.quantile(0.99),
            "max_deg": self.max if self.n else None,
        }


@dataclass
class _BandResult:
    """One row band's images and what it adds to the scene's statistics."""

    rows: tuple[int, int]
    images: dict[str, np.ndarray]  # uint8 (rows, W, 3) each of the render's images
    mask: np.ndarray  # (rows, W) bool: the pixels rendered
    diffs: dict[str, ImageDiff]
    vectors: int
    mismatches: int
    first_bad: tuple[int, str, list[int], list[int]] | None  # (vector in the band, where, RTL, model)
    cycles: int
    sim_s: float
    ang_sum: float
    ang_n: int
    ang_max: float
    normal_err: dict[str, ErrorStats]  # mesh scenes: per image, the shading normal's error
    causes: dict[str, tuple[ErrorStats, ImageDiff]]  # mesh scenes: per cause, rtl's error
    cause_img: np.ndarray | None  # uint8 (rows, W, 3)
    budget_err: tuple[np.ndarray, np.ndarray] | None = None  # per pixel (level error, angle error), with a budget


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Degrees between rows of u and v (unit or not)."""
    cos = rows.dot(u, v) / np.maximum(rows.norm(u) * rows.norm(v), 1e-300)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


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

    scene: sc.Prepared
    variant: Design
    spec: Spec
    images: tuple[str, ...]
    batch: BatchSim | None  # built once for the render; None: the model stands in
    rtl_pool: ThreadPoolExecutor | ClientPool | None  # where the bands' RTL runs go: threads, or a cluster
    heat: np.ndarray  # uint8 (H, W): largest channel |rtl - truth|, filled band by band
    budget: Budget | None = None  # tanspace fit's: each pixel's error against it is kept (9 bytes a pixel)


def _render_band(span: tuple[int, int], job: _Scene) -> _BandResult:
    """One row band: its RTL run (on ``job.rtl_pool``) beside its references, shaded;
    its rows of ``job.heat`` filled. Runs in a worker thread; bands write disjoint rows."""
    variant, spec = job.variant, job.spec
    band = job.scene.band(span, variant.blocks)
    geo = band.geo
    inp = scene_inputs(geo, band.axis)
    q = quantized(inp, spec)
    rtl_in = rtl_vectors(inp, variant, spec, q)
    run = None
    if isinstance(job.rtl_pool, ClientPool):  # a job on a worker, which runs its own build of the core
        run = job.rtl_pool.submit(band_rtl, variant.name, spec, job.batch.sim, job.batch.face, rtl_in)
    elif job.batch is not None:
        run = job.rtl_pool.submit(job.batch.run, rtl_in, check=False, chunk=1 << 18, jobs=1)
    refs = {"tbn_float": tbn_float(inp.a, inp.t, inp.b, inp.n_tbn)}
    refs["tbn_fixed"] = dequantize(tbn_fixed(q["A"], q["T"], q["B"], q["NT"], spec), spec.frac_bits)
    with np.errstate(invalid="ignore", over="ignore"):
        refs["f9_float"] = f9_float(inp.a, inp.n)
    expect = variant.outputs(rtl_in, spec)
    res = run.result() if run is not None else BatchResult(expect, 0, 0.0, 0)
    if len(res.outputs) != len(expect):
        raise RenderFailed(f"{job.scene.kind.name}: the RTL gave {len(res.outputs)} outputs for {len(expect)} vectors")
    bad = (res.outputs != expect).any(1)  # a vector is wrong when any of A'x, A'y, A'z differs
    first_bad = None
    r0, r1 = span
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        y, x = np.argwhere(geo.mask)[i // 2]
        fields = ", ".join(f for f, d in zip(("A'x", "A'y", "A'z"), res.outputs[i] != expect[i], strict=True) if d)
        where = f"pixel (row {r0 + int(y)}, column {int(x)}), its {'LH'[i % 2]}, {fields}"
        first_bad = (i, where, res.outputs[i].tolist(), expect[i].tolist())
    rtl = dequantize(res.outputs, spec.frac_bits)
    shaded = {
        "rtl": (band.core_map, rtl),
        # the truth: the map in the exact orthonormal frame (map scenes), or its MikkTSpace
        # decode in object space, shaded with the object-space L and H (meshes)
        "truth": (band.n_map, refs["tbn_float"]) if band.n_obj is None else (band.n_obj, inp.a),
        "tbn_float": (band.n_map, refs["tbn_float"]),
        "tbn_fixed": (band.n_map, refs["tbn_fixed"]),
        "f9_float": (band.f9_map if band.f9_map is not None else band.core_map, refs["f9_float"]),
        "rtl_original": (band.n_map, rtl),
    }
    images = {}
    for name in job.images:
        if name == REFERENCE and band.n_obj is None and "tbn_float" in job.images:
            continue  # the same shading as tbn_float's: drawn once, below
        images[name] = to_image(geo.mask, shade(shaded[name][0], *split_lh(shaded[name][1])))
    if REFERENCE not in images:
        images[REFERENCE] = images["tbn_float"]
    diffs = {name: ImageDiff() for name in job.images if name != REFERENCE}
    for name, diff in diffs.items():
        diff.add(images[name], images[REFERENCE], geo.mask)
    job.heat[r0:r1] = diff_map(images["rtl"], images[REFERENCE])
    if band.core_frame is None:
        exact = refs["tbn_float"]
    else:  # A' against the exact transform of the float inputs into the core's own frame
        exact = np.einsum("mij,mj->mi", np.repeat(band.core_frame, 2, axis=0), inp.a)
    ang = angle_deg(rtl, exact)
    ang_n = int(np.count_nonzero(~np.isnan(ang)))
    budget_err = None
    if job.budget is not None:
        ref = images[job.budget.image]
        budget_err = pixel_errors(images["rtl"][geo.mask], ref[geo.mask], rtl, exact)
    normal_err: dict[str, ErrorStats] = {}
    causes: dict[str, tuple[ErrorStats, ImageDiff]] = {}
    cause_img = None
    if band.core_frame is not None:
        # the object-space normal each image is shaded with, against the truth's
        if band.n_obj is not None:
            n_obj = band.n_obj
        else:
            n_obj = geo.t * band.n_map[:, 0:1] + geo.b * band.n_map[:, 1:2] + geo.n * band.n_map[:, 2:3]
        to_obj = np.transpose(band.core_frame, (0, 2, 1))
        # where the core's frame is undefined (formula (9) exactly on its pole) A' is
        # (0, 0, A_N): the map is lost and the pixel is shaded with N itself
        lost = ~np.isfinite(to_obj).all((1, 2))

        def shading_normal(nmap: np.ndarray) -> np.ndarray:
            out = np.einsum("mij,mj->mi", to_obj, nmap)
            out[lost] = geo.n[lost]
            return out

        err = _angle(shading_normal(band.core_map), n_obj)  # the RTL's, also split by cause below
        for name, e in (("rtl", err), ("rtl_original", _angle(shading_normal(band.n_map), n_obj))):
            normal_err[name] = ErrorStats()
            normal_err[name].add(e)
        flat_rtl, flat_ref = images["rtl"][geo.mask], images[REFERENCE][geo.mask]
        for k, name in enumerate(sc.CAUSES):
            sel = band.cause == k
            es, diff = ErrorStats(), ImageDiff()
            es.add(err[sel])
            if sel.any():
                diff.add(flat_rtl[sel][None], flat_ref[sel][None], np.ones((1, int(sel.sum())), dtype=bool))
            causes[name] = (es, diff)
        heat = job.heat[r0:r1][geo.mask].astype(np.float64)
        level = 0.3 + 0.7 * np.minimum(heat / DIFF_RANGE, 1.0)
        cause_img = np.zeros((r1 - r0, geo.width, 3), dtype=np.uint8)
        cause_img[geo.mask] = np.rint(CAUSE_COLOURS[band.cause] * level[:, None]).astype(np.uint8)
    return _BandResult(
        span,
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
        normal_err,
        causes,
        cause_img,
        budget_err,
    )


class _Totals:
    """A render's statistics, merged band by band in order, and compare.png's panel rows."""

    def __init__(self, images: tuple[str, ...], thumb_k: int) -> None:
        self.k = thumb_k
        self.thumbs: dict[str, list[np.ndarray]] = {name: [] for name in images}
        self.diffs = {name: ImageDiff() for name in images if name != REFERENCE}
        self.normal_err: dict[str, ErrorStats] = {}
        self.causes: dict[str, tuple[ErrorStats, ImageDiff]] = {}
        self.pixels = self.count = self.mismatches = self.cycles = self.ang_n = 0
        self.sim_s, self.ang_sum, self.ang_max = 0.0, 0.0, -np.inf
        self.first_bad: tuple[int, str, list[int], list[int]] | None = None
        self.budget_err: list[tuple[np.ndarray, np.ndarray]] = []

    def merge(self, band: _BandResult) -> None:
        if band.first_bad is not None and self.first_bad is None:
            i, where, got, want = band.first_bad
            self.first_bad = (self.count + i, where, got, want)
        self.mismatches += band.mismatches
        self.count += band.vectors
        self.cycles += band.cycles
        self.sim_s += band.sim_s
        for name, diff in self.diffs.items():
            diff.merge(band.diffs[name])
        for name, es in band.normal_err.items():
            self.normal_err.setdefault(name, ErrorStats()).merge(es)
        for name, (es, diff) in band.causes.items():
            mine = self.causes.setdefault(name, (ErrorStats(), ImageDiff()))
            mine[0].merge(es)
            mine[1].merge(diff)
        self.ang_sum += band.ang_sum
        self.ang_n += band.ang_n
        self.ang_max = max(self.ang_max, band.ang_max)
        r0, r1 = band.rows
        keep = np.arange(-r0 % self.k, r1 - r0, self.k)  # the band's rows of the panels
        for name in self.thumbs:
            self.thumbs[name].append(band.images[name][keep, :: self.k])
        self.pixels += int(band.mask.sum())
        if band.budget_err is not None:
            self.budget_err.append(band.budget_err)

    def stats(self) -> dict[str, object]:
        out: dict[str, object] = {
            "pixels": self.pixels,
            "vectors": self.count,
            "mismatches": self.mismatches,
            **self.diffs["rtl"].stats(),
            "mean_ang_deg": self.ang_sum / self.ang_n if self.ang_n else None,
            "max_ang_deg": self.ang_max if self.ang_n else None,
        }
        for name, diff in self.diffs.items():
            if name != "rtl":
                st = diff.stats()
                out[f"{name}_psnr_db"] = st["psnr_db"]
                out[f"{name}_max_abs_lsb"] = st["max_abs_lsb"]
        for name, es in self.normal_err.items():
            out[f"{name}_normal_err"] = es.stats()
        if self.causes:
            total = sum(es.n for es, _ in self.causes.values())
            out["causes"] = {
                name: {"pixels": es.n, "frac": es.n / total if total else 0.0, **es.stats(), **diff.stats()}
                for name, (es, diff) in self.causes.items()
            }
        return out


def row_bands(width: int, height: int) -> list[tuple[int, int]]:
    """The render's row bands, [first row, end row), each about BAND_PIXELS pixels."""
    step = max(1, BAND_PIXELS // width)
    return [(r, min(r + step, height)) for r in range(0, height, step)]


class _ImageFiles:
    """A scene folder's PNGs, written row band by row band in order: one per image,
    the mask, and causes.png from the first band that has causes."""

    def __init__(self, files: ExitStack, work: Path, images: tuple[str, ...], width: int, height: int) -> None:
        self.files, self.work, self.width, self.height = files, work, width, height
        self.pngs = {n: files.enter_context(PngStream(work / f"{n}.png", width, height, 3)) for n in images}
        self.mask = files.enter_context(PngStream(work / "mask.png", width, height, 1))
        self.causes: PngStream | None = None

    def write(self, band: _BandResult) -> None:
        for n, png in self.pngs.items():
            png.rows(band.images[n])
        self.mask.rows(band.mask.astype(np.uint8) * 255)
        if band.cause_img is not None:
            if self.causes is None:
                self.causes = self.files.enter_context(PngStream(self.work / "causes.png", self.width, self.height, 3))
            self.causes.rows(band.cause_img)


def band_rtl(name: str, spec: Spec, sim: str, face: str, vectors: Vectors) -> BatchResult:
    """One band's RTL run, as a cluster's worker runs it: the core built (or found built)
    in the worker's own checkout, the band's vectors through it, unchecked (the render
    checks every output against the model)."""
    return _batch_of(name, spec, sim, face).run(vectors, check=False, chunk=1 << 18, jobs=1)


@functools.lru_cache(maxsize=4)
def _batch_of(name: str, spec: Spec, sim: str, face: str) -> BatchSim:
    return BatchSim(get_design(name), spec, sim, face=face)


def _run_bands(job: _Scene, bands: list[tuple[int, int]], take, at_once: int = BAND_WORKERS) -> None:
    """Render ``bands`` ``at_once`` at a time and hand each result to ``take``, in
    order; at most ``at_once`` + 1 bands are in memory. On any error (an interrupt
    too) the bands not started are cancelled."""
    pending: deque[Future] = deque()
    with ThreadPoolExecutor(max_workers=at_once) as band_pool:
        try:
            for span in bands:
                pending.append(band_pool.submit(_render_band, span, job))
                if len(pending) > at_once:
                    take(pending.popleft().result())
            while pending:
                take(pending.popleft().result())
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise


def _write_scene_folder(work: Path, out_dir: Path, stats: dict[str, object]) -> None:
    """stats.json and stats.md into the finished ``work`` folder, then swap it in for ``out_dir``."""
    (work / "stats.json").write_text(json.dumps(stats, indent=2, allow_nan=False) + "\n")
    (work / "stats.md").write_text(stats_markdown(stats))
    if out_dir.exists():
        shutil.rmtree(out_dir)
    work.rename(out_dir)


def _refuse_mismatches(name: str, totals: _Totals, out_dir: Path) -> None:
    """Raise RenderFailed naming the first RTL output that differs from the model, if any."""
    if totals.mismatches:
        i, where, got, want = totals.first_bad
        raise RenderFailed(
            f"{name}: {totals.mismatches} of {totals.count} RTL outputs differ from the model (first: vector {i}, "
            f"{where}: RTL {got}, model {want}); stats in {out_dir / 'stats.json'}"
        )


def render_scene(
    scene: sc.Prepared,
    variant: Design,
    sim: str,
    spec: Spec,
    out_dir: Path,
    log=print,
    extra: dict[str, object] | None = None,
    face: str = "core",
    budget: Budget | None = None,
    client: Any = None,
) -> dict[str, object]:
    """Render the prepared ``scene`` through ``variant``'s RTL (``face``: its own ports or
    its AXI4-Stream face) beside the references (with ``budget``: stats.json's "budget"
    holds the RTL image's error against it, tanspace.fit.budget.figures),
    in row bands (BAND_WORKERS at a time, each band's RTL run beside its references;
    the images are compressed band by band as they come, in order); write the scene
    folder ``out_dir`` (its images, stats.json with ``extra`` added, stats.md). With
    ``client`` (a dask Client) each band's RTL run is a job on its workers, as many
    bands at once as it has workers (the references and images stay here)."""
    t0 = time.perf_counter()
    name = scene.kind.name
    width, height = scene.width, scene.height
    bands = row_bands(width, height)
    heat = np.empty((height, width), dtype=np.uint8)
    images = (*IMAGES, *scene.images(variant.blocks))
    totals = _Totals(images, thumb_step((height, width)))  # compare.png's panels: every k-th row and column
    band_rows = bands[0][1] - bands[0][0]
    bar = Progress(f"{name}: {len(bands)} band(s) of {width}x{band_rows} through {variant.name} on {sim}", height)
    batch = BatchSim(variant, spec, sim, log=log, face=face)  # a first build takes 15-25 s: it says so

    # the scene folder appears complete or not at all: written beside its place, then
    # swapped in (an interrupted run leaves no half-written folder, only the old one)
    _remove_orphans(out_dir)
    with (
        _made_for(out_dir.parent),
        tempfile.TemporaryDirectory(prefix=f"{_work_prefix(out_dir)}{os.getpid()}.", dir=out_dir.parent) as tmp,
        ExitStack() as files,
        ThreadPoolExecutor(max_workers=BAND_WORKERS) if client is None else ClientPool(client, "band") as rtl_pool,
    ):
        work = Path(tmp) / out_dir.name
        work.mkdir()
        pngs = _ImageFiles(files, work, images, width, height)

        def take(band: _BandResult) -> None:
            totals.merge(band)
            pngs.write(band)
            bar.advance(band.rows[1] - band.rows[0])

        at_once = BAND_WORKERS if client is None else max(BAND_WORKERS, rtl_pool.workers)
        _run_bands(_Scene(scene, variant, spec, images, batch, rtl_pool, heat, budget), bands, take, at_once)
        bar.close()
        files.close()  # the PNG streams, each checked complete

        stats: dict[str, object] = {
            "scene": name,
            "variant": variant.name,
            "sim": sim,
            "face": face,
            "width": width,
            "height": height,
            **totals.stats(),
            "spec": spec.tag,
            "rtl_sim_s": totals.sim_s,
            "rtl_cycles": totals.cycles,
            **scene.stats(),
            **(extra or {}),
        }
        if budget is not None:
            lsb, deg = (np.concatenate(part) for part in zip(*totals.budget_err, strict=True))
            stats["budget"] = figures(budget, lsb, deg)
        if totals.pixels > LOG_WRITES_ABOVE:
            log(f"{name}: drawing diff.png and compare.png ({totals.pixels:,} pixels)")
        _write_figures(work, stats, totals, heat, images, f"{name}, {variant.name} on {sim} ({spec.tag})")
        wall = time.perf_counter() - t0
        stats["wall_s"] = wall
        stats["pixels_per_s"] = totals.pixels / wall
        _write_scene_folder(work, out_dir, stats)
    log(
        f"{name}: {totals.pixels:,} pixels, {totals.mismatches} mismatches, PSNR {psnr_text(stats['psnr_db'])} dB, "
        f"max {stats['max_abs_lsb']} LSB, {wall:.1f} s -> {out_dir}"
    )
    _refuse_mismatches(name, totals, out_dir)
    return stats


#: compare.png's panel titles
PANEL_TITLES = {
    "rtl": "rtl ({variant})",
    "truth": "truth (reference)",
    "tbn_float": "tbn_float",
    "tbn_fixed": "tbn_fixed",
    "f9_float": "f9_float",
    "rtl_original": "rtl, original map",
}


def _write_figures(work: Path, stats: dict, totals: _Totals, heat: np.ndarray, images, title: str) -> None:
    write_diff(work / "diff.png", heat, title)
    caption = (
        f"{title}: PSNR {psnr_text(stats['psnr_db'])} dB against the truth, max {stats['max_abs_lsb']} LSB, "
        f"A' angle mean {stats['mean_ang_deg']:.3g} / max {stats['max_ang_deg']:.3g} deg, "
        f"{stats['mismatches']} RTL/model mismatches"
    )
    panels = {n: np.concatenate(parts) for n, parts in totals.thumbs.items()}
    write_compare(
        work / "compare.png",
        [(PANEL_TITLES[n].format(variant=stats["variant"]), panels[n]) for n in images],
        heat,
        caption,
    )


def model_render(scene: sc.Prepared, variant: Design, spec: Spec) -> dict[str, object]:
    """The statistics of a render whose L', H' come from ``variant``'s bit-exact model
    (its RTL's outputs, by the contract) instead of a simulator; no files written."""
    images = (*IMAGES, *scene.images(variant.blocks))
    heat = np.empty((scene.height, scene.width), dtype=np.uint8)
    totals = _Totals(images, 1 << 30)
    job = _Scene(scene, variant, spec, images, None, None, heat)
    for span in row_bands(scene.width, scene.height):
        totals.merge(_render_band(span, job))
    return totals.stats()


def stat_text(key: str, val: object) -> str:
    """One stats.json value for text: floats to 4 digits, a null PSNR as "inf"."""
    if key.endswith("psnr_db") and val is None:
        return "inf"
    return f"{val:.4g}" if isinstance(val, float) else str(val)


def _flat(key: str, val: object):
    """(key, value) pairs of a stats value, nested dicts and lists spelled out as key.sub."""
    if isinstance(val, dict):
        for k, v in val.items():
            yield from _flat(f"{key}.{k}", v)
    elif isinstance(val, list) and any(isinstance(v, dict) for v in val):
        for i, v in enumerate(val):
            yield from _flat(f"{key}.{i}", v)
    else:
        yield key, val


def stats_markdown(stats: dict[str, object]) -> str:
    rows = ["| key | value |", "|---|---|"]
    for key in (*STAT_KEYS, *[k for k in stats if k not in STAT_KEYS]):
        for sub, val in _flat(key, stats[key]):
            rows.append(f"| {sub} | {stat_text(sub, val)} |")
    return "\n".join(rows) + "\n"
