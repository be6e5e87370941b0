"""A scene's own per-pixel vectors, collected once, and a format's error on them.

The vectors are those a render sends through a core (tanspace.render.run): each rendered
pixel's L and H, interleaved, with its N (and T, B, the axis bit), in float, quantised per
format as the render quantises them. Beside them: the map the core's A' is shaded with,
the reference image's pixel (float TBN's image on the scene's frame, or the render's
truth: the baker's decode on a mesh; on the map scenes both are float TBN's) and the
exact A' the angle is measured against. The error of a format is then the render's own,
pixel for pixel, from the bit-exact model (which the RTL equals, by the contract;
``tanspace fit --render`` shows it on the RTL)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tanspace.fit.budget import Budget, broken, figures, pixel_errors
from tanspace.model.fixed import dequantize
from tanspace.model.spec import Spec
from tanspace.model.tbn import tbn_float
from tanspace.registry import Design
from tanspace.render import scenes as sc
from tanspace.render.run import Inputs, quantized, row_bands, rtl_vectors, scene_inputs, split_lh
from tanspace.render.shade import shade

#: pixels of the first slice a format is tried on; each next slice is SLICE_GROWTH times larger
FIRST_SLICE = 2048
SLICE_GROWTH = 4
#: the fixed order the pixels are tried in (a shuffle: the first slices sample the whole scene)
ORDER_SEED = 1


@dataclass
class ScenePixels:
    """The rendered pixels of one scene for the cores taking ``blocks``: (2M, 3) vectors
    L and H interleaved; (M, ...) per pixel."""

    scene: str
    blocks: tuple[str, ...]
    inputs: Inputs  # A, N, T, B (float), the axis bit, the TBN frame's N: 2M rows
    core_map: np.ndarray  # (M, 3) the map the core's A' is shaded with
    ref: np.ndarray  # (M, 3) uint8: the reference image's pixels
    exact: np.ndarray  # (2M, 3) the exact A' (float TBN, or the exact transform into the core's frame)
    order: np.ndarray  # (M,) the order pixels are tried in

    @property
    def pixels(self) -> int:
        return len(self.ref)

    def subset(self, idx: np.ndarray) -> tuple[Inputs, np.ndarray]:
        """The inputs of pixels ``idx`` (their L and H rows), and those rows."""
        rows = np.stack([2 * idx, 2 * idx + 1], axis=1).ravel()
        inp = self.inputs
        sub = Inputs(
            inp.a[rows],
            inp.n[rows],
            inp.t[rows],
            inp.b[rows],
            {"axis": inp.extra["axis"][rows]},
            None if inp.n_frame is None else inp.n_frame[rows],
        )
        return sub, rows


def collect(
    prepared: sc.Prepared, blocks: tuple[str, ...], log: Callable[[str], None] = print, ref: str = "tbn_float"
) -> ScenePixels:
    """Every rendered pixel of ``prepared`` for a core taking ``blocks``, band by band as a
    render goes; ``ref``: the render's image the pixels are compared with (``tbn_float``:
    the map shaded with float TBN on the scene's frame; ``truth``: the render's truth)."""
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("a", "n", "t", "b", "axis", "nf", "map", "ref", "exact")}
    has_frame = False
    for span in row_bands(prepared.width, prepared.height):
        band = prepared.band(span, blocks)
        inp = scene_inputs(band.geo, band.axis)
        ref_tbn = tbn_float(inp.a, inp.t, inp.b, inp.n_tbn)
        if ref == "tbn_float" or band.n_obj is None:  # the map scenes' truth is float TBN's image
            ref_rgb = shade(band.n_map, *split_lh(ref_tbn))
        else:
            ref_rgb = shade(band.n_obj, *split_lh(inp.a))
        if band.core_frame is None:
            exact = ref_tbn
        else:
            exact = np.einsum("mij,mj->mi", np.repeat(band.core_frame, 2, axis=0), inp.a)
        has_frame |= inp.n_frame is not None
        for key, val in (("a", inp.a), ("n", inp.n), ("t", inp.t), ("b", inp.b), ("axis", inp.extra["axis"])):
            parts[key].append(val)
        parts["nf"].append(inp.n_tbn)
        parts["map"].append(band.core_map)
        parts["ref"].append(ref_rgb)
        parts["exact"].append(exact)
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    inputs = Inputs(cat["a"], cat["n"], cat["t"], cat["b"], {"axis": cat["axis"]}, cat["nf"] if has_frame else None)
    m = len(cat["ref"])
    order = np.random.default_rng(ORDER_SEED).permutation(m)
    log(f"fit: {prepared.kind.name}: {m:,} pixels ({2 * m:,} vectors) for the cores taking {', '.join(blocks)}")
    return ScenePixels(prepared.kind.name, blocks, inputs, cat["map"], cat["ref"], cat["exact"], order)


def errors(px: ScenePixels, design: Design, spec: Spec, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel of ``idx``: the 8-bit level error and the angle error (degrees) of
    ``design``'s bit-exact model at ``spec`` (tanspace.fit.budget.pixel_errors)."""
    sub, rows = px.subset(idx)
    names = ("A", "T", "B", "NT") if "T" in design.blocks else ("A", "N")
    out = dequantize(design.outputs(rtl_vectors(sub, design, spec, quantized(sub, spec, names)), spec), spec.frac_bits)
    rgb = shade(px.core_map[idx], *split_lh(out))
    return pixel_errors(rgb, px.ref[idx], out, px.exact[rows])


@dataclass(frozen=True)
class Verdict:
    """A format tried on a scene: whether it holds the budget, on how many pixels it was
    measured (all of them, or fewer when it failed early), and its error there
    (tanspace.fit.budget.figures)."""

    figures: dict[str, object]

    @property
    def passes(self) -> bool:
        return bool(self.figures["holds"])

    def as_dict(self) -> dict[str, object]:
        return dict(self.figures)


def judge(px: ScenePixels, design: Design, spec: Spec, budget: Budget, full: bool = False) -> Verdict:
    """Whether ``design`` at ``spec`` holds ``budget`` on the scene. Slices of the pixels in
    ``px.order`` are measured in turn until more pixels break the bounds than the budget
    allows over the whole scene: a count only grows, so the format fails whatever the rest
    would show (``full``: measure every pixel all the same, for its error figures)."""
    allowed = budget.allowed(px.pixels)
    lsb_parts, deg_parts = [], []
    n_broken = start = 0
    size = FIRST_SLICE
    while start < px.pixels:
        idx = px.order[start : start + size]
        lsb, deg = errors(px, design, spec, idx)
        lsb_parts.append(lsb)
        deg_parts.append(deg)
        n_broken += int(broken(budget, lsb, deg).sum())
        start += len(idx)
        size *= SLICE_GROWTH
        if n_broken > allowed and not full:
            break
    return Verdict(figures(budget, np.concatenate(lsb_parts), np.concatenate(deg_parts), px.pixels))
