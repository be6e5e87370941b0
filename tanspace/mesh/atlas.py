"""A unique UV set for formula (9)'s re-baked map: every texel one surface point.

The charts and their packing are xatlas's (the chart-and-pack library of Godot's and
Filament's lightmappers): the mesh's triangles, cut into charts and packed into one
atlas with ``padding`` texels between them. What the original UVs (the map's) keep
doing is sampling the original map and every other texture; the atlas holds only the
re-baked map (tanspace.mesh.unique).

**Resolution.** By default the atlas keeps the original map's detail: its texel density
K (texels per unit of length on the surface, xatlas's ``texels_per_unit``) is the
largest any triangle had in its material's original map, in the direction where it
had the most (the largest singular value of the map from the triangle's plane to its
texels; zero-area triangles left out). xatlas flattens each chart with little stretch,
so every surface point gets about K texels per unit of length in every direction;
where it stretches a triangle below that (in its sparsest direction, against the
original's densest), the atlas is packed again at K / (the least ratio), so that none
gets fewer than it had (the log prints the atlas's texels against the original maps',
and that least ratio). Where that density needs an atlas of more than 8192 texels a
side, the atlas is 4096 x 4096 at the density xatlas gives it, and the log says so.
``--texels-per-unit K`` sets K; ``--size N`` packs
at xatlas's own density for an N-texel atlas and scales the layout into N x N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tanspace.mesh.load import Mesh, MeshError
from tanspace.model import rows

#: the largest atlas side (the maps' own limit)
MAX_SIZE = 8192
#: the default atlas's side where the densest triangle's density would need more than MAX_SIZE
DEFAULT_CAP = 4096
PADDING = 4  # texels between charts (bilinear filtering at a chart's edge reads its own gutter)


@dataclass
class Atlas:
    """The unique UV set, per triangle corner (the mesh's own triangles, in its order)."""

    uv: np.ndarray  # float64 (F, 3, 2): each triangle's corners in the atlas, v up, [0, 1]
    width: int
    height: int
    charts: int
    texels_per_unit: float
    vertex: np.ndarray  # int64 (F, 3): xatlas's vertex of each corner (its vertices split along chart seams)
    original_texels: int  # the original maps' texels (each map counted once)
    least_density_ratio: float  # the smallest, over triangles, of atlas density / original density

    @property
    def texels(self) -> int:
        return self.width * self.height


def _areas(mesh: Mesh, sizes: list[tuple[int, int] | None]) -> tuple[np.ndarray, np.ndarray]:
    """(surface area, area in its material's map texels) of every triangle; texel area 0
    for a material without a map."""
    p = mesh.positions[mesh.faces]
    surface = 0.5 * rows.norm(rows.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))
    uv = mesh.uv[mesh.faces]
    d1, d2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    uv_area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1])
    texel = np.zeros(mesh.triangles)
    for m, size in enumerate(sizes):
        if size is not None:
            sel = mesh.face_material == m
            texel[sel] = uv_area[sel] * size[0] * size[1]
    return surface, texel


def texel_sigmas(p: np.ndarray, uv: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Per triangle (corners ``p`` (F, 3, 3), UVs ``uv`` (F, 3, 2), a map of ``scale`` (F, 2)
    texels): the singular values (F, 2), largest first, of the map from the triangle's
    plane to its texels, in texels per unit of length (NaN for a triangle of zero area
    either way)."""
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    len1 = rows.norm(e1)
    x = e1 / np.maximum(len1, 1e-300)[:, None]
    y = rows.cross(rows.cross(e1, e2), x)
    y /= np.maximum(rows.norm(y), 1e-300)[:, None]
    a = np.zeros((len(p), 2, 2))  # the edges (columns) in the plane's (x, y)
    a[:, 0, 0], a[:, 0, 1], a[:, 1, 1] = len1, rows.dot(e2, x), rows.dot(e2, y)
    t = np.stack([uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]], 2) * scale[:, :, None]  # the edges in texels
    det = a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0]
    ok = np.abs(det) > 1e-300
    safe = np.where(ok, det, 1.0)
    inv = np.empty_like(a)
    inv[:, 0, 0], inv[:, 1, 1] = a[:, 1, 1] / safe, a[:, 0, 0] / safe
    inv[:, 0, 1], inv[:, 1, 0] = -a[:, 0, 1] / safe, -a[:, 1, 0] / safe
    jac = np.einsum("fij,fjk->fik", t, inv)
    ok &= np.isfinite(jac).all((1, 2))
    sv = np.full((len(p), 2), np.nan)
    if ok.any():
        sv[ok] = np.linalg.svd(jac[ok], compute_uv=False)
    return np.where((ok & (sv[:, 1] > 0))[:, None], sv, np.nan)


def original_density(mesh: Mesh, sizes: list[tuple[int, int] | None]) -> np.ndarray:
    """Each triangle's texels per unit of length in its material's map along the direction
    where it has the most (NaN for a zero-area triangle, or one without a map)."""
    scale = np.full((mesh.triangles, 2), np.nan)
    for m, size in enumerate(sizes):
        if size is not None:
            scale[mesh.face_material == m] = size
    return texel_sigmas(mesh.positions[mesh.faces], mesh.uv[mesh.faces], scale)[:, 0]


def chart(
    mesh: Mesh,
    map_sizes: list[tuple[int, int] | None],
    *,
    size: int | None = None,
    texels_per_unit: float | None = None,
    padding: int = PADDING,
    max_chart_area: float = 0.0,
    log=lambda _m: None,
    _second: bool = False,
) -> Atlas:
    """Chart and pack ``mesh`` into one atlas (see the module docstring); ``map_sizes``:
    per material, its map's (width, height), None without a map. MeshError naming the
    file where xatlas cannot chart it."""
    import xatlas

    surface, _ = _areas(mesh, map_sizes)
    if not (surface > 0).any():
        raise MeshError(f"{mesh.path}: every triangle has zero area: xatlas cannot chart it into a unique UV set")
    density = original_density(mesh, map_sizes)
    texels_per_unit_given = None if _second else texels_per_unit
    if size is None and texels_per_unit is None:
        if not np.isfinite(density).any():
            raise MeshError(f"{mesh.path}: no triangle has both an area and a normal map to take a density from")
        texels_per_unit = float(np.nanmax(density))
    atlas = xatlas.Atlas()
    atlas.add_mesh(
        np.ascontiguousarray(mesh.positions, dtype=np.float32), np.ascontiguousarray(mesh.faces, dtype=np.uint32)
    )
    co, po = xatlas.ChartOptions(), xatlas.PackOptions()
    co.max_chart_area = float(max_chart_area)
    po.padding = int(padding)
    po.bilinear = True
    if size is not None:
        po.resolution = int(size)
    else:
        # one atlas, as large as the density needs (xatlas's resolution 0)
        total = float((surface * texels_per_unit**2).sum())
        if total > MAX_SIZE * MAX_SIZE:
            if texels_per_unit_given is not None:
                raise MeshError(
                    f"{mesh.path}: {texels_per_unit:.4g} texels per unit over {surface.sum():.4g} units of area is "
                    f"about {total:,.0f} texels, more than an atlas of {MAX_SIZE} x {MAX_SIZE}: give a smaller one"
                )
            log(
                f"{mesh.path.name}: its densest triangle's {texels_per_unit:.4g} texels per unit would need about "
                f"{total:,.0f} texels; the atlas is {DEFAULT_CAP} x {DEFAULT_CAP} instead, so some points get fewer "
                "texels than in the original map (--texels-per-unit or --atlas-size choose otherwise)"
            )
            return chart(mesh, map_sizes, size=DEFAULT_CAP, padding=padding, max_chart_area=max_chart_area, log=log)
        po.texels_per_unit = float(texels_per_unit)
    _generate(mesh, atlas, co, po)
    if atlas.atlas_count != 1:
        raise MeshError(
            f"{mesh.path}: xatlas packed it into {atlas.atlas_count} atlases, expected one: give a larger --size "
            "or a smaller --texels-per-unit"
        )
    vmapping, indices, uvs = atlas[0]
    if len(indices) != mesh.triangles or not np.array_equal(vmapping[indices], mesh.faces):
        raise MeshError(f"{mesh.path}: xatlas returned other triangles than it was given")
    w, h = int(atlas.width), int(atlas.height)
    uv = np.asarray(uvs, dtype=np.float64)[indices]  # (F, 3, 2), xatlas's v down from the top row
    if size is not None:  # scale xatlas's layout into N x N
        scale = size / max(w, h)
        uv = uv * np.array([w, h]) * scale / size
        w = h = int(size)
        tpu = float(atlas.texels_per_unit) * scale
    else:
        tpu = float(texels_per_unit)
    uv[..., 1] = 1.0 - uv[..., 1]  # v up, as every UV here
    if max(w, h) > MAX_SIZE:
        raise MeshError(f"{mesh.path}: the atlas would be {w} x {h}, more than {MAX_SIZE} a side: give --size")
    least = _least_ratio(mesh, uv, w, h, density)
    if size is None and texels_per_unit_given is None and least < 1.0 and not _second:
        # xatlas's charts stretch a little: pack again at the density that makes up for it
        return chart(
            mesh,
            map_sizes,
            texels_per_unit=tpu / least * (1 + 1e-6),
            padding=padding,
            max_chart_area=max_chart_area,
            log=log,
            _second=True,
        )
    seen = {s for s in map_sizes if s is not None}
    original = int(sum(a * b for a, b in seen))
    log(
        f"{mesh.path.name}: unique UVs by xatlas: {atlas.chart_count} charts in {w} x {h} ({w * h:,} texels, "
        f"{w * h / max(original, 1):.2f}x the original maps' {original:,}), {tpu:.4g} texels per unit; "
        f"least density against the original, over the triangles: {least:.2f}x"
    )
    return Atlas(uv, w, h, int(atlas.chart_count), tpu, np.asarray(indices, dtype=np.int64), original, least)


def _generate(mesh: Mesh, atlas, co, po) -> None:
    try:
        atlas.generate(co, po)
    except Exception as exc:  # xatlas raises RuntimeError and others on input it cannot chart
        raise MeshError(f"{mesh.path}: xatlas could not chart it ({type(exc).__name__}: {exc})") from None


def _least_ratio(mesh: Mesh, uv: np.ndarray, w: int, h: int, density: np.ndarray) -> float:
    """The smallest, over triangles, of the atlas's density in its sparsest direction
    over the original's in its densest."""
    scale = np.tile([float(w), float(h)], (mesh.triangles, 1))
    least = texel_sigmas(mesh.positions[mesh.faces], uv, scale)[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = least / density
    return float(np.nanmin(ratio)) if np.isfinite(ratio).any() else float("nan")
