"""The mesh scene: a mesh file ray cast through a camera, each pixel with its triangle,
its frame and its maps.

Per rendered pixel: the triangle and barycentrics Embree finds; MikkTSpace's T, B, N
there (tanspace.mesh.frames.point_frames: interpolated, not normalised); the UV, and
the material's map sampled bilinearly (n_map). The truth is n_map decoded as a
MikkTSpace renderer decodes it (tanspace.mesh.frames.decode): what the map's baker
meant. A core that takes T and B (tbn) is given T, B, N as a renderer has them and is
shaded with n_map. A formula (9) core is given normalize(N) and is shaded with the re-baked map of its material
(tanspace.mesh.rebake): the ``f9`` map, or for a core with the polar-axis select the
``robust`` map and, per pixel, the axis bit of the nearest texel; with the mirror flip,
n'x changes sign on negative-UV-winding triangles. ``rtl_original`` shades the same RTL
output with the original map: the frame mismatch a renderer gets without re-baking.

Each pixel of a formula (9) core's render is put down to one cause, in this order:
a *shared texel* (one of the four texels it reads is conflicting), an *island edge*
(one of them lies outside every triangle: a gutter texel), the *pole* (the pixel's
normal within POLE_C of the core's polar axis: |N . axis| > sqrt(1 - POLE_C^2)), an
*axis seam* (the four texels' polar axes differ), or *other*.
"""

from __future__ import annotations

import numpy as np

from tanspace.bands import CAUSES, Band, Geometry, Prepared, Request
from tanspace.maps import bilinear_taps, sample_bilinear
from tanspace.mesh.asset import Asset, load_asset, manifest, read_baked, rebake_asset, unique_asset
from tanspace.mesh.camera import Rig, View
from tanspace.mesh.frames import decode, point_frames, unit_normal
from tanspace.mesh.rebake import Baked
from tanspace.model.f9 import implied_rotation

#: a pixel is polar when sqrt(1 - (N . axis)^2) is below this (|N . axis| > 0.995)
POLE_C = 0.1
FLAT = np.array([0.0, 0.0, 1.0])


class MeshScene(Prepared):
    def __init__(self, kind, req: Request) -> None:
        self.kind = kind
        log = req.log
        self.asset: Asset = load_asset(req.mesh, req.normal_map, req.directx, log)
        self.stored = None  # the unique-UV file's geometry, where --unique-uv made it here
        unique_opts = req.extra.get("unique_uv")
        if unique_opts is not None:
            self.asset, self.stored = unique_asset(self.asset, unique_opts, log)
        mesh = self.asset.mesh
        self.unique = self.asset.unique
        if self.unique is not None:
            self.baked, self.mirror_x = [], False
            self.baked_from = self.unique.source
        elif req.maps is not None:
            self.baked, self.mirror_x = read_baked(req.maps, self.asset, robust=not req.blocks or "axis" in req.blocks)
            self.baked_from = str(req.maps)
        else:
            n = sum(m is not None for m in self.asset.maps)
            log(
                f"{mesh.path.name}: re-baking {n} map(s) into formula (9)'s frame"
                + (" with the mirror flip" if req.mirror_x else "")
                + " (`tanspace rebake` writes them once; --maps reads them)"
            )
            self.baked, self.mirror_x = rebake_asset(self.asset, req.mirror_x, log), req.mirror_x
            self.baked_from = "in memory"
        self.width, self.height = req.size
        view = req.view if req.view is not None else View()
        self.view = view
        self.rig = Rig(view, mesh.positions, mesh.faces, self.width, self.height)

    # ---- per band -------------------------------------------------------------------------------
    def _sample(self, maps: list, mat: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = np.tile(FLAT, (len(mat), 1))
        for i, m in enumerate(maps):
            sel = mat == i
            if m is not None and sel.any():
                out[sel] = sample_bilinear(m, u[sel], v[sel])
        return out

    def band(self, span: tuple[int, int], blocks: tuple[str, ...]) -> Band:
        mesh, frames = self.asset.mesh, self.asset.frames
        mask, tri, bary, to_eye = self.rig.cast(span)
        vi = mesh.faces[tri]
        p = sum(bary[:, k : k + 1] * mesh.positions[vi[:, k]] for k in range(3))
        uv = sum(bary[:, k : k + 1] * mesh.uv[vi[:, k]] for k in range(3))
        t, b, n_frame = point_frames(mesh, frames, tri, bary)
        n = unit_normal(n_frame)
        u, v = uv[:, 0], uv[:, 1]
        mat = mesh.face_material[tri]
        geo = Geometry(
            "mesh", self.width, self.height, mask, p, n, t, b, u, v, to_eye, self.rig.light, False, "y", n_frame
        )
        n_map = self._sample(self.asset.maps, mat, u, v)
        n_obj = decode(t, b, n_frame, n_map)
        axis = np.zeros(len(p), dtype=np.int64)
        if "T" in blocks:
            return Band(geo, n_map, n_map, axis, n_obj=n_obj)
        robust = "axis" in blocks
        cause = np.zeros(len(p), dtype=np.uint8)
        shared, edge, seam = (np.zeros(len(p), dtype=bool) for _ in range(3))
        core_map = np.tile(FLAT, (len(p), 1))
        f9_map = core_map.copy() if robust else core_map
        if self.unique is not None:  # one map for every material, on the unique UV set
            uv1 = sum(bary[:, k : k + 1] * mesh.uv1[vi[:, k]] for k in range(3))
            layers = [(np.arange(len(p)), self.unique.baked, uv1[:, 0], uv1[:, 1])]
        else:
            layers = [(np.flatnonzero(mat == i), b, u[mat == i], v[mat == i]) for i, b in enumerate(self.baked)]
        for sel, baked, su, sv in layers:
            if baked is None or not sel.size:
                continue
            core_map[sel] = sample_bilinear(baked.coded(robust), su, sv)
            if robust:
                f9_map[sel] = sample_bilinear(baked.coded(False), su, sv)
            (ys, xs), (fx, fy) = bilinear_taps(baked.f9.shape, su, sv)
            taps = [(y, x) for y in ys for x in xs]
            cov = np.stack([baked.coverage[y, x] for y, x in taps], axis=1)
            shared[sel] = (cov == 4).any(1)
            edge[sel] = (cov <= 1).any(1)
            if robust:
                bits = np.stack([baked.axis[y, x] for y, x in taps], axis=1)
                near = np.rint(fy).astype(np.int64) * 2 + np.rint(fx).astype(np.int64)
                axis[sel] = bits[np.arange(sel.size), near]
                seam[sel] = bits.min(1) != bits.max(1)
        if self.mirror_x:
            flip = self.asset.frames.uv_winding[tri] < 0
            core_map[flip, 0] *= -1.0
            if robust:
                f9_map[flip, 0] *= -1.0
        pole_axis = np.where(axis[:, None] == 1, [[0.0, 0.0, 1.0]], [[0.0, 1.0, 0.0]])
        along = np.abs((n * pole_axis).sum(1))
        polar = along > np.sqrt(1.0 - POLE_C**2)
        for name, sel in (("axis seam", seam), ("pole", polar), ("island edge", edge), ("shared texel", shared)):
            cause[sel] = CAUSES.index(name)  # later causes win: the order of the module docstring
        return Band(geo, n_map, core_map, axis, cause, implied_rotation(n, axis.astype(bool)), f9_map, n_obj)

    def images(self, blocks: tuple[str, ...]) -> tuple[str, ...]:
        return () if "T" in blocks else ("rtl_original",)

    def stats(self) -> dict[str, object]:
        mesh, frames = self.asset.mesh, self.asset.frames
        baked_all = self.baked if self.unique is None else [self.unique.baked]
        man = manifest(self.asset, baked_all, self.mirror_x)
        texels = sum(b.counts.get("covered", 0) for b in baked_all if isinstance(b, Baked))
        conflicting = sum(b.counts.get("conflicting", 0) for b in baked_all if isinstance(b, Baked))
        shared = sum(b.counts.get("shared", 0) for b in baked_all if isinstance(b, Baked))
        return {
            "mesh": mesh.path.name,
            "mesh_kind": mesh.kind,
            "triangles": mesh.triangles,
            "vertices": mesh.vertices,
            "materials": len(mesh.materials),
            "normals_from_file": frames.normals_from_file,
            "tangents_from_file": frames.tangents_from_file,
            "degenerate_uv_triangles": frames.degenerate_uv,
            "camera": self.view.camera,
            "view_deg": [self.view.azimuth_deg, self.view.elevation_deg],
            "mirror_x": self.mirror_x,
            "maps_from": self.baked_from,
            "map_invalid_texels": int(sum(self.asset.invalid)),
            "covered_texels": texels,
            "shared_texel_frac": shared / texels if texels else 0.0,
            "conflicting_texel_frac": conflicting / texels if texels else 0.0,
            "rebake": man["maps"],
            "unique_uv": self.unique is not None,
            "atlas": None
            if self.unique is None
            else {"width": int(self.unique.baked.f9.shape[1]), "height": int(self.unique.baked.f9.shape[0])},
        }
