"""Re-baking a UV-tangent normal map into the frame formula (9) implies.

A map baked against the mesh's MikkTSpace frame stores n_ts with n_obj =
normalize(nx T + ny B + nz N) (T, B, N interpolated at the point:
tanspace.mesh.frames.decode). Formula (9) hands the shader A' = R(N) A, R its rotation
(tanspace.model.f9.implied_rotation) for the unit normal N, so the map it needs is
n' = R(N) n_obj: per texel, from the texel's own point on the mesh and its own value.
Per material map:

1. Rasterise the mesh's triangles in UV space (texel centres, UVs wrapping: repeat):
   every (texel, triangle) pair that covers it, with barycentrics.
2. Per pair, the value n' that point needs. One pair per texel is stored: with
   ``mirror_x``, a positive-UV-winding one first (the renderer flips n'x on
   negative-winding triangles, so a negative-winding pair stores D n',
   D = diag(-1, 1, 1)); otherwise the first triangle in file order.
3. A texel is *shared* when several triangles cover it and *conflicting* when one of
   them needs a value more than CONFLICT_DEG from the stored one's: no single value
   serves them all. Counted with and without the mirror flip.
4. Two maps: ``f9`` in formula (9)'s frame (polar axis y: fig2, fig2_ii2, pipe), and
   ``robust`` with a polar axis per texel (z where |Ny| > |Nz|, the one farther from
   the texel's normal), its bit in a companion image; NaN frames (a texel whose normal
   is exactly on the pole) store (0, 0, 1) and are counted.
5. Texels no triangle covers get the mean of their covered neighbours, GUTTER rings
   deep, so bilinear filtering at an island's edge reads values of that island.

Written per map: ``<stem>.f9.png`` and ``<stem>.robust.png`` (16-bit RGB, the
project's usual [0, 65535] -> [-1, 1] coding), ``<stem>.axis.png`` (8-bit grey: 255
where the robust map's polar axis is z), ``<stem>.coverage.png`` (8-bit RGB: black
uncovered, blue gutter, grey covered once, green shared without conflict, red
conflicting) and ``rebake.json`` (the counts, the source and settings; what
``tanspace render --maps`` reads).

``rebake --object-space`` writes instead ``<stem>.object.png``: n_obj of every covered
texel, (n + 1) / 2 in the mesh's axes as 16-bit RGB (what Blender's object-space
normal bake writes; gutters as above, texels beyond them (0, 0, 0)), with the coverage
image: the map a renderer without tangents stores, and the one to hold against another
tool's bake. Its texels shared by several triangles hold the first one's value (file
order), and its conflicts are between the n_obj the triangles need.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

from tanspace.maps import CodedMap, decode_normals, encode_normals16, write_png16
from tanspace.mesh.frames import Frames, decode, point_frames, unit_normal
from tanspace.mesh.load import Mesh
from tanspace.model import rows
from tanspace.model.f9 import implied_rotation
from tanspace.progress import Progress

#: pairs whose needed values differ by more than this angle (degrees) conflict
CONFLICT_DEG = 0.5
#: rings of uncovered texels filled from their neighbours
GUTTER = 4
#: (texel, triangle) candidates tested at a time (about 100 bytes each while in flight)
CHUNK = 1 << 18
#: a map whose triangles' UV boxes hold more than this many texels per map texel is
#: refused: its UVs repeat the map many times over (a tiled map cannot be re-baked)
MAX_COVER = 64
MANIFEST = "rebake.json"
FORMAT_VERSION = 2  # 2: MikkTSpace frames, the manifest's kind
D = np.array([-1.0, 1.0, 1.0])  # the mirror flip of n'x


class RebakeError(ValueError):
    """A mesh or map that cannot be re-baked; the message says why."""


@dataclass
class Baked:
    """One material map re-baked (codes as written), and its counts."""

    material: str
    source: str
    stem: str
    f9: np.ndarray | None  # uint16 (H, W, 3); None for an object-space re-bake
    robust: np.ndarray | None  # uint16 (H, W, 3); None when read for a core without the axis select
    axis: np.ndarray | None  # uint8 (H, W): 1 where the robust map's polar axis is z; None likewise
    coverage: np.ndarray  # uint8 (H, W): 0 uncovered, 1 gutter, 2 once, 3 shared, 4 conflicting
    face: np.ndarray  # int32 (H, W): the stored pair's triangle, -1 where none
    bary: np.ndarray  # float32 (H, W, 3): its barycentrics
    counts: dict[str, int] = field(default_factory=dict)
    mirror_x: bool = False  # baked with the mirror flip (the renderer flips n'x on negative winding)
    obj: np.ndarray | None = None  # uint16 (H, W, 3): the object-space normals (rebake --object-space)

    def coded(self, robust: bool) -> CodedMap:
        """The map a core reads, as a :class:`CodedMap` (decoded where sampled)."""
        if robust and self.robust is None:
            raise ValueError(f"{self.stem}: the robust map was not read (read_baked with robust=True)")
        return CodedMap(self.robust if robust else self.f9, 65535, False)


def texel_values(
    mesh: Mesh, frames: Frames, face: np.ndarray, bary: np.ndarray, n_ts: np.ndarray, axis_z=None
) -> np.ndarray:
    """n' = R(N) n_obj (M, 3): the tangent-space normals ``n_ts`` at points of triangles
    ``face`` with ``bary`` decoded (MikkTSpace) and put in formula (9)'s frame (polar
    axis y, or z where ``axis_z``); NaN where that frame is undefined (the exact pole)."""
    t, b, n = point_frames(mesh, frames, face, bary)
    rot = implied_rotation(unit_normal(n), axis_z)
    return np.einsum("mij,mj->mi", rot, decode(t, b, n, n_ts))


def _object_values(mesh: Mesh, frames: Frames, face: np.ndarray, bary: np.ndarray, n_ts: np.ndarray) -> np.ndarray:
    """n_obj (M, 3): ``n_ts`` decoded (MikkTSpace) at points of triangles ``face``."""
    return decode(*point_frames(mesh, frames, face, bary), n_ts)


def _cos(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """cos of the angle between rows of unit a and b (NaN where either is)."""
    return (a * b).sum(1)


def rasterize(mesh: Mesh, faces_sel: np.ndarray, shape: tuple[int, int], corner_uv: np.ndarray | None = None):
    """Yield, chunk by chunk, (texel index (K,), triangle (K,), barycentrics (K, 3)) of
    every texel centre inside a triangle of ``faces_sel``, UVs wrapping: the mesh's UVs,
    or ``corner_uv`` (F, 3, 2) per triangle corner (an atlas's)."""
    h, w = shape
    uv = mesh.uv[mesh.faces] if corner_uv is None else corner_uv
    xy = np.stack([uv[..., 0] * w, (1.0 - uv[..., 1]) * h], axis=-1)[faces_sel]  # texels, y down from the top
    p0, p1, p2 = xy[:, 0], xy[:, 1], xy[:, 2]
    det = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p2[:, 0] - p0[:, 0]) * (p1[:, 1] - p0[:, 1])
    span = np.maximum(np.abs(p1 - p0).max(1), np.abs(p2 - p0).max(1))
    ok = np.abs(det) > 1e-12 * np.maximum(span * span, 1e-300)  # degenerate UV triangles cover nothing
    lo = np.floor(np.minimum(np.minimum(p0, p1), p2) - 0.5).astype(np.int64) + 1
    hi = np.ceil(np.maximum(np.maximum(p0, p1), p2) - 0.5).astype(np.int64) - 1
    lo, hi = lo - 1, hi + 1  # one texel of margin: the edge test below decides
    bw, bh = np.maximum(hi[:, 0] - lo[:, 0] + 1, 0), np.maximum(hi[:, 1] - lo[:, 1] + 1, 0)
    counts = np.where(ok, bw * bh, 0)
    total = int(counts.sum())
    if total > MAX_COVER * h * w:
        raise RebakeError(
            f"the UVs cover the {w}x{h} map about {total / (h * w):.0f} times over (a tiled map): every texel "
            "would serve many surface points, so no re-baked value can serve them; expected UVs within one map"
        )
    order = np.flatnonzero(counts)
    start = 0
    eps = 1e-9
    while start < len(order):
        csum = np.cumsum(counts[order[start:]])
        stop = start + max(1, int(np.searchsorted(csum, CHUNK, side="right")))
        sel = order[start:stop]
        start = stop
        c = counts[sel]
        rep = np.repeat(np.arange(len(sel)), c)
        local = np.arange(int(c.sum())) - np.repeat(np.cumsum(c) - c, c)
        fi = sel[rep]
        ix = lo[fi, 0] + local % bw[fi]
        iy = lo[fi, 1] + local // bw[fi]
        px, py = ix + 0.5 - p0[fi, 0], iy + 0.5 - p0[fi, 1]
        d1, d2 = p1[fi] - p0[fi], p2[fi] - p0[fi]
        inv = 1.0 / det[fi]
        b1 = (px * d2[:, 1] - d2[:, 0] * py) * inv
        b2 = (d1[:, 0] * py - px * d1[:, 1]) * inv
        b0 = 1.0 - b1 - b2
        inside = (b0 >= -eps) & (b1 >= -eps) & (b2 >= -eps)
        texel = (iy[inside] % h) * w + (ix[inside] % w)
        bary = np.clip(np.stack([b0[inside], b1[inside], b2[inside]], axis=1), 0.0, None)
        bary /= bary.sum(1, keepdims=True)
        yield texel, faces_sel[fi[inside]], bary


#: the robust map takes the z polar axis where the texel's normal is this close to the
#: y pole, sqrt(1 - Ny^2) below it; elsewhere y, as the other cores have it. A switch
#: mixes two frames where bilinear filtering straddles it, so it sits close to the
#: pole: bench/axis_switch.py prints PSNR and seam share for several values
AXIS_SWITCH_C = 0.2


def polar_axis_z(n: np.ndarray) -> np.ndarray:
    """Per unit normal: take the z polar axis (the robust cores' axis bit)?"""
    return n[:, 0] ** 2 + n[:, 2] ** 2 < AXIS_SWITCH_C**2


_NEIGHBOURS = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0)]


def _fill_gutter(maps: list[np.ndarray], axis: np.ndarray, covered: np.ndarray, rings: int) -> np.ndarray:
    """Fill uncovered texels next to covered ones with their covered neighbours' mean
    (decoded, renormalised, coded again; the axis bit by majority), ``rings`` times, in
    place on the flat arrays; returns the gutter mask. Neighbours wrap, as the UVs do."""
    h, w = covered.shape
    have = covered.reshape(-1).copy()
    gutter = np.zeros(h * w, dtype=bool)
    for _ in range(rings):
        grid = have.reshape(h, w)
        near = np.zeros((h, w), dtype=bool)
        for dy, dx in _NEIGHBOURS:
            near |= np.roll(np.roll(grid, dy, 0), dx, 1)
        new = np.flatnonzero(near.reshape(-1) & ~have)
        if not new.size:
            break
        y, x = np.divmod(new, w)
        nbrs = np.stack([((y - dy) % h) * w + (x - dx) % w for dy, dx in _NEIGHBOURS], axis=1)  # (K, 8)
        ok = have[nbrs]
        cnt = ok.sum(1)
        for codes in maps:
            vec = decode_normals(codes[nbrs], 65535) * ok[..., None]
            mean = vec.sum(1)
            mean /= np.maximum(rows.norm(mean), 1e-300)[:, None]
            codes[new] = encode_normals16(mean)
        axis[new] = (axis[nbrs] & ok).sum(1) * 2 > cnt
        have[new] = True
        gutter[new] = True
    return gutter.reshape(h, w)


def rebake_map(
    mesh: Mesh,
    frames: Frames,
    material: int,
    nmap: CodedMap,
    mirror_x: bool,
    stem: str,
    source: str,
    log: Callable[[str], None] = lambda _m: None,
    object_space: bool = False,
) -> Baked:
    """Re-bake material ``material``'s map ``nmap`` (see the module docstring); with
    ``object_space``, into the object-space normals n_obj instead (what a renderer
    without tangents stores; its conflicts are n_obj's), and no formula (9) maps."""
    if object_space and mirror_x:
        raise RebakeError("an object-space map has no mirror flip (its values are the mesh's own normals)")
    h, w = nmap.shape[:2]
    faces_sel = np.flatnonzero(mesh.face_material == material)
    return bake(
        mesh,
        frames,
        faces_sel,
        (h, w),
        lambda texel, _face, _bary: nmap[texel // w, texel % w],
        mirror_x,
        mesh.materials[material].name,
        stem,
        source,
        log,
        object_space,
    )


def bake(
    mesh: Mesh,
    frames: Frames,
    faces_sel: np.ndarray,
    shape: tuple[int, int],
    content: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    mirror_x: bool,
    name: str,
    stem: str,
    source: str,
    log: Callable[[str], None] = lambda _m: None,
    object_space: bool = False,
    corner_uv: np.ndarray | None = None,
) -> Baked:
    """The re-bake of the module docstring over a map of ``shape`` (H, W) texels laid on
    the triangles ``faces_sel`` by the mesh's UVs (or ``corner_uv``, an atlas's);
    ``content(texel, face, bary)`` is the tangent-space normal (K, 3) each (texel,
    triangle, barycentrics) pair decodes: the original map's texel, or for an atlas the
    original map sampled at that point."""
    h, w = shape
    winding = frames.uv_winding
    parts = list(rasterize(mesh, faces_sel, (h, w), corner_uv))
    texel = np.concatenate([p[0] for p in parts]).astype(np.int32) if parts else np.zeros(0, dtype=np.int32)
    face = np.concatenate([p[1] for p in parts]).astype(np.int32) if parts else np.zeros(0, dtype=np.int32)
    bary = np.concatenate([p[2] for p in parts]).astype(np.float32) if parts else np.zeros((0, 3), np.float32)
    del parts
    # the stored pair per texel: with the mirror flip, positive winding first; then file order
    key = face.astype(np.int64) + (np.where(winding[face] < 0, len(mesh.faces), 0) if mirror_x else 0)
    order = np.lexsort((key, texel))
    texel, face, bary = texel[order], face[order], bary[order]
    first = np.ones(texel.size, dtype=bool)
    first[1:] = texel[1:] != texel[:-1]
    tex_idx = texel[first]
    src_face = np.full(h * w, -1, dtype=np.int32)
    src_face[tex_idx] = face[first]
    src_bary = np.zeros((h * w, 3), dtype=np.float32)
    src_bary[tex_idx] = bary[first]
    covered = src_face >= 0
    cover_n = np.bincount(texel, minlength=h * w)
    log(f"{stem}: {tex_idx.size:,} of {h * w:,} texels covered, {int((cover_n > 1).sum()):,} by several triangles")
    # conflicts: every other pair against its texel's stored one, with and without the flip
    bad_raw = np.zeros(h * w, dtype=bool)
    bad_flip = np.zeros(h * w, dtype=bool)
    others = np.flatnonzero(~first)
    cos_max = np.cos(np.radians(CONFLICT_DEG))
    covered_n = int(np.count_nonzero(covered))
    bar = Progress(f"{stem}: re-baking {w}x{h}", others.size + covered_n)
    for s in range(0, others.size, CHUNK):
        k = others[s : s + CHUNK]
        tt, ff = texel[k], face[k]
        b_other, b_stored = bary[k].astype(np.float64), src_bary[tt].astype(np.float64)
        need = _object_values if object_space else texel_values
        va = need(mesh, frames, ff, b_other, content(tt, ff, b_other))
        vs = need(mesh, frames, src_face[tt], b_stored, content(tt, src_face[tt], b_stored))
        bad_raw[tt[~(_cos(va, vs) >= cos_max)]] = True
        va[winding[ff] < 0, 0] *= -1.0
        vs[winding[src_face[tt]] < 0, 0] *= -1.0
        bad_flip[tt[~(_cos(va, vs) >= cos_max)]] = True
        bar.advance(len(k), "conflicts")
    del texel, face, bary
    bad = bad_flip if mirror_x else bad_raw
    # the values: n' = Q n_ts (f9), and with the per-texel axis (robust), coded as they come
    tex_idx = np.flatnonzero(covered)
    flat = encode_normals16(np.array([0.0, 0.0, 1.0]))
    f9 = np.tile(flat, (h * w, 1))
    robust = f9.copy()
    obj = np.tile(encode_normals16(np.zeros(3)), (h * w, 1)) if object_space else None
    axis = np.zeros(h * w, dtype=bool)
    pole = 0
    for s in range(0, tex_idx.size, CHUNK):
        ti = tex_idx[s : s + CHUNK]
        face = src_face[ti]
        b_ti = src_bary[ti].astype(np.float64)
        n_ts = content(ti, face, b_ti)
        t, b, n_frame = point_frames(mesh, frames, face, b_ti)
        n_obj = decode(t, b, n_frame, n_ts)
        if obj is not None:
            obj[ti] = encode_normals16(n_obj)
            bar.advance(len(ti), "values")
            continue
        n = unit_normal(n_frame)
        flip = (winding[face] < 0) if mirror_x else np.zeros(len(ti), dtype=bool)
        az = polar_axis_z(n)
        for out, sel in ((f9, None), (robust, az)):
            val = np.einsum("mij,mj->mi", implied_rotation(n, sel), n_obj)
            val[flip, 0] *= -1.0
            undefined = ~np.isfinite(val).all(1)
            if sel is None:
                pole += int(undefined.sum())
            val[undefined] = [0.0, 0.0, 1.0]
            out[ti] = encode_normals16(val)
        axis[ti] = az
        bar.advance(len(ti), "values")
    bar.close()
    cov2 = covered.reshape(h, w)
    gutter = _fill_gutter([obj] if obj is not None else [f9, robust], axis, cov2, GUTTER)
    f9, robust, axis2 = f9.reshape(h, w, 3), robust.reshape(h, w, 3), axis.reshape(h, w)
    if obj is not None:
        f9 = robust = None
        obj = obj.reshape(h, w, 3)
    coverage = np.zeros((h, w), dtype=np.uint8)
    coverage[gutter] = 1
    coverage[cov2] = 2
    coverage[(cover_n > 1).reshape(h, w)] = 3
    coverage[bad.reshape(h, w)] = 4
    counts = {
        "texels": h * w,
        "covered": int(cov2.sum()),
        "shared": int((cover_n > 1).sum()),
        "conflicting": int(bad.sum()),
        "conflicting_without_flip": int(bad_raw.sum()),
        "conflicting_with_flip": int(bad_flip.sum()),
        "pole": pole,
        "gutter": int(gutter.sum()),
        "axis_z": 0 if object_space else int(axis2[cov2].sum()),
        "triangles": int(faces_sel.size),
        "degenerate_uv_triangles": int(np.count_nonzero(winding[faces_sel] == 0)),
    }
    return Baked(
        name,
        source,
        stem,
        f9,
        robust,
        None if object_space else axis2.astype(np.uint8),
        coverage,
        src_face.reshape(h, w),
        src_bary.reshape(h, w, 3),
        counts,
        mirror_x,
        obj,
    )


#: coverage.png's colours by class (each red value its own: the reader decodes by red)
COVERAGE_COLOURS = np.array([[0, 0, 0], [40, 60, 160], [110, 110, 110], [60, 200, 80], [230, 40, 40]], dtype=np.uint8)


def write_baked(out_dir: Path, baked: list[Baked], manifest: dict) -> None:
    """Write the maps and rebake.json into ``out_dir``, whole or not at all (a hidden
    folder beside it, renamed into place)."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.{os.getpid()}.", dir=out_dir.parent))
    try:
        for b in baked:
            if b.obj is not None:
                write_png16(work / f"{b.stem}.object.png", b.obj)
            else:
                write_png16(work / f"{b.stem}.f9.png", b.f9)
                write_png16(work / f"{b.stem}.robust.png", b.robust)
                Image.fromarray(b.axis * 255).save(work / f"{b.stem}.axis.png")
            Image.fromarray(COVERAGE_COLOURS[b.coverage]).save(work / f"{b.stem}.coverage.png")
        (work / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
        if out_dir.exists():
            keep = out_dir.parent / f".{out_dir.name}.{os.getpid()}.old"
            out_dir.rename(keep)
            work.rename(out_dir)
            shutil.rmtree(keep, ignore_errors=True)
        else:
            work.rename(out_dir)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise


def footprint_bound(
    baked: Baked,
    mesh: Mesh,
    frames: Frames,
    content: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    u: np.ndarray,
    v: np.ndarray,
    pixel_frame: tuple[np.ndarray, np.ndarray, np.ndarray],
    pixel_flip: np.ndarray,
    n_map: np.ndarray,
    axis_z: np.ndarray | None = None,
) -> np.ndarray:
    """Per pixel, a bound on |r - tau| (chord length) for the ``f9`` map (polar axis y),
    or with ``axis_z`` (per pixel: its polar axis is z) for the ``robust`` map, where the
    four texels' axes are the pixel's (an axis seam mixes two frames: not bounded here):
    r the value the renderer shades with (the stored map's bilinear sample at the pixel's
    (``u``, ``v``) in that map, renormalised, n'x flipped where ``pixel_flip``), tau =
    R_p decode_p(n_map) the truth's in the pixel's formula (9) frame: ``n_map`` the
    original map's bilinear sample at the pixel, decode_p the MikkTSpace decode in its
    ``pixel_frame`` (T, B, N of tanspace.mesh.frames.point_frames). ``content(texel,
    face, bary)`` is what :func:`bake` was given: the tangent-space normal each stored
    texel was baked from.

    Derivation: with w_i the four texels' weights, m_i their stored values (decoded) and
    v_i = D_p R_p decode_p(c_i) the value texel i, baked from c_i, would need at the
    pixel, r = normalize(sum w_i m_i) and q = sum w_i v_i:
    |sum w_i m_i - q| <= E = sum w_i |m_i - v_i| (which holds the 16-bit coding, and
    the texels' frames against the pixel's); normalising moves two vectors apart by at
    most 2 |a - b| / (|a| + |b|); and |normalize(q) - D_p tau| (decoding each texel
    before filtering instead of after, and for an atlas the resampling of the original
    map) is computed as it is:
    |r - tau| <= 2 E / (|sum w_i m_i| + |q|) + |normalize(q) - D_p tau|.
    Infinite where a tap has no stored pair (gutter, uncovered) or a frame is undefined
    (the exact pole). Needs the re-bake's own ``face``/``bary`` (an in-memory re-bake)."""
    from tanspace.maps import bilinear_taps

    if baked.face is None:
        raise ValueError("footprint_bound needs a re-bake made in this process (face and bary)")
    t_p, b_p, n_p = pixel_frame
    rot_p = implied_rotation(unit_normal(n_p), axis_z)
    stored = baked.f9 if axis_z is None else baked.robust
    flip_p = np.where(pixel_flip, -1.0, 1.0)
    (ys, xs), (fx, fy) = bilinear_taps(baked.f9.shape, u, v)
    m = len(u)
    w = baked.f9.shape[1]
    q, r, e = np.zeros((m, 3)), np.zeros((m, 3)), np.zeros(m)
    for y, wy in ((ys[0], 1 - fy), (ys[1], fy)):
        for x, wx in ((xs[0], 1 - fx), (xs[1], fx)):
            wt = (wy * wx)[:, None]
            face = baked.face[y, x].astype(np.int64)
            ok = face >= 0
            c_i = np.full((m, 3), np.nan)
            if ok.any():
                c_i[ok] = content((y * w + x)[ok], face[ok], baked.bary[y, x][ok].astype(np.float64))
            v_i = np.einsum("mij,mj->mi", rot_p, decode(t_p, b_p, n_p, c_i))
            v_i[:, 0] *= flip_p
            m_i = decode_normals(stored[y, x], 65535)
            q += wt * v_i
            r += wt * m_i
            e += wt[:, 0] * np.where(ok, rows.norm(m_i - v_i), np.inf)
    tau = np.einsum("mij,mj->mi", rot_p, decode(t_p, b_p, n_p, n_map))
    tau[:, 0] *= flip_p
    q_norm = rows.norm(q)
    with np.errstate(invalid="ignore", divide="ignore"):
        filtering = rows.norm(q / q_norm[:, None] - tau)
        bound = 2.0 * e / (rows.norm(r) + q_norm) + filtering
    return np.where(np.isfinite(bound), bound, np.inf)
