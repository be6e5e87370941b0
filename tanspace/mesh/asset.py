"""A mesh with its frames and its materials' normal maps, ready to render or re-bake;
the re-baked maps, written by ``tanspace rebake`` and read back by ``render --maps``."""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from tanspace.maps import CodedMap, MapError, load_normal_map_checked
from tanspace.mesh.frames import Frames, mesh_frames
from tanspace.mesh.load import Mesh, MeshError, load_mesh
from tanspace.mesh.rebake import COVERAGE_COLOURS, FORMAT_VERSION, MANIFEST, Baked, RebakeError, rebake_map
from tanspace.mesh.unique import UniqueMaps, as_stored, read_unique, unique_rebake

#: maps above this many bytes say so before they are decoded
READ_LOG_BYTES = 1 << 20


@dataclass
class Asset:
    mesh: Mesh
    frames: Frames
    maps: list[CodedMap | None]  # per material; None: no normal map (shaded with its normals)
    sources: list[str | None]  # per material: where its map came from
    invalid: list[int]  # per material: texels that are not unit tangent-space normals
    digest: str  # sha1 of the mesh file: a re-bake is for this file only
    unique: UniqueMaps | None = None  # formula (9)'s maps on a unique UV set (the mesh's uv1)

    def stem(self, material: int) -> str:
        """A file-name stem for a material's re-baked map (after its source), unique
        within the asset."""
        base = self._stem_base(material)
        taken = [self._stem_base(i) for i in range(material)]
        return base if base not in taken else f"{base}-{material}"

    def _stem_base(self, material: int) -> str:
        src = self.sources[material] or f"material{material}"
        name = Path(src).name
        if ":" in name:  # an embedded image, <mesh file>:image<k>
            name = name.replace(".", "_").replace(":", "-")
        elif "." in name:
            name = name.rsplit(".", 1)[0]
        return re.sub(r"[^A-Za-z0-9_-]+", "_", name) or "map"


def _file_digest(path: Path) -> str:
    h = hashlib.sha1()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def load_asset(
    path: Path, normal_map: Path | None = None, directx: bool = False, log: Callable[[str], None] = print
) -> Asset:
    """The mesh in ``path`` and its maps; ``normal_map`` replaces the file's own (a
    one-material mesh only). MeshError naming the file on any problem."""
    mesh = load_mesh(path)
    for note in mesh.notes:
        log(f"{path.name}: {note}")
    if normal_map is not None and len(mesh.materials) > 1:
        names = ", ".join(m.name for m in mesh.materials)
        raise MeshError(
            f"--normal-map {normal_map}: {path} has {len(mesh.materials)} materials ({names}), each with its own "
            "map; expected a one-material mesh (or leave --normal-map out)"
        )
    jobs: list[tuple[Path, bytes | None, float] | None] = []
    for mat in mesh.materials:
        where, data, scale = mat.map_path, mat.map_data, mat.scale
        if normal_map is not None:
            where, data, scale = normal_map, None, 1.0
        jobs.append(None if where is None else (where, data, scale))
    if all(j is None for j in jobs):
        remedy = "give one with --normal-map" if len(mesh.materials) == 1 else "nothing to render normal-mapped"
        raise MeshError(
            f"{path}: none of its {len(mesh.materials)} material(s) names a normal map "
            f"(glTF normalTexture; MTL map_Bump, bump or norm); {remedy}"
        )

    def read(job: tuple[Path, bytes | None, float]) -> tuple[CodedMap, int]:
        where, data, scale = job
        size = len(data) if data is not None else (where.stat().st_size if where.is_file() else 0)
        if size > READ_LOG_BYTES:
            log(f"reading {where} ({size / 2**20:.1f} MB)")
        return load_normal_map_checked(where, directx, data=data, scale=scale)

    # the maps decode (zlib lets go of the GIL) while the frames are computed
    with ThreadPoolExecutor(max_workers=2) as pool:
        pending = [None if j is None else pool.submit(read, j) for j in jobs]
        frames = mesh_frames(mesh)
        digest = _file_digest(path)
        maps: list[CodedMap | None] = []
        invalid: list[int] = []
        for mat, fut in zip(mesh.materials, pending, strict=True):
            if fut is None:
                maps.append(None)
                invalid.append(0)
                continue
            try:
                cmap, bad = fut.result()
            except MapError as exc:
                raise MeshError(f"{path}: material {mat.name}'s normal map: {exc}") from None
            maps.append(cmap)
            invalid.append(bad)
    sources = [None if j is None else str(j[0]) for j in jobs]
    unique = read_unique(mesh)
    if unique is not None:
        log(
            f"{path.name}: formula (9)'s maps from {unique.source}; tbn and the truth read the original map"
            + ("s" if len(mesh.materials) > 1 else "")
            + " on TEXCOORD_0"
        )
    return Asset(mesh, frames, maps, sources, invalid, digest, unique)


@dataclass(frozen=True)
class ChartRequest:
    """How to chart a unique UV set (tanspace.mesh.atlas.chart's options)."""

    size: int | None = None
    texels_per_unit: float | None = None
    padding: int = 4
    max_chart_area: float = 0.0


def unique_asset(asset: Asset, req: ChartRequest, log: Callable[[str], None] = print) -> tuple[Asset, object]:
    """The asset with formula (9)'s maps on a unique UV set made here: charted and packed
    (xatlas), re-baked from the original maps, and the mesh as the unique-UV file holds
    it (tanspace.mesh.unique.as_stored): (that asset, the Stored geometry)."""
    from tanspace.mesh.atlas import chart
    from tanspace.mesh.frames import mesh_frames

    mesh = asset.mesh
    if asset.unique is not None:
        raise MeshError(f"{mesh.path}: already has unique-UV maps (its {len(mesh.materials)} material(s)' extras)")
    sizes = [None if m is None else (m.shape[1], m.shape[0]) for m in asset.maps]
    atlas = chart(
        mesh,
        sizes,
        size=req.size,
        texels_per_unit=req.texels_per_unit,
        padding=req.padding,
        max_chart_area=req.max_chart_area,
        log=log,
    )
    try:
        unique = unique_rebake(mesh, asset.frames, asset.maps, atlas, f"{mesh.path.stem}.unique", log)
    except RebakeError as exc:
        raise MeshError(f"{mesh.path}: {exc}") from None
    stored = as_stored(mesh, asset.frames, atlas)
    unique.order = stored.order
    smesh = stored.mesh(mesh.path, mesh.materials)
    out = Asset(smesh, mesh_frames(smesh), asset.maps, asset.sources, asset.invalid, asset.digest, unique)
    c = unique.baked.counts
    log(
        f"{mesh.path.name}: unique UVs: {c['covered']:,} of {c['texels']:,} atlas texels covered, "
        f"{c['conflicting']:,} conflicting, {c['gutter']:,} gutter; formula (9)'s maps on TEXCOORD_1, "
        "the original on TEXCOORD_0"
    )
    return out, stored


def rebake_asset(
    asset: Asset, mirror_x: bool, log: Callable[[str], None] = print, object_space: bool = False
) -> list[Baked | None]:
    """Every material map re-baked into formula (9)'s frame, or with ``object_space`` into
    object-space normals (None where a material has no map)."""
    out: list[Baked | None] = []
    for i, cmap in enumerate(asset.maps):
        if cmap is None:
            out.append(None)
            continue
        try:
            out.append(
                rebake_map(
                    asset.mesh, asset.frames, i, cmap, mirror_x, asset.stem(i), asset.sources[i], log, object_space
                )
            )
        except RebakeError as exc:
            raise MeshError(f"{asset.mesh.path}: material {asset.mesh.materials[i].name}: {exc}") from None
    return out


def manifest(asset: Asset, baked: list[Baked | None], mirror_x: bool) -> dict:
    mesh = asset.mesh
    object_space = any(b is not None and b.obj is not None for b in baked)
    return {
        "format": FORMAT_VERSION,
        "kind": "object-space" if object_space else "formula9",
        "mesh": mesh.path.name,
        "mesh_sha1": asset.digest,
        "mirror_x": mirror_x,
        "triangles": mesh.triangles,
        "vertices": mesh.vertices,
        "degenerate_uv_triangles": asset.frames.degenerate_uv,
        "tangents_from_file": asset.frames.tangents_from_file,
        "maps": [
            None
            if b is None
            else {
                "material": b.material,
                "source": b.source,
                "stem": b.stem,
                "width": int(b.coverage.shape[1]),
                "height": int(b.coverage.shape[0]),
                "counts": b.counts,
            }
            for b in baked
        ],
    }


def read_baked(folder: Path, asset: Asset, robust: bool = True) -> tuple[list[Baked | None], bool]:
    """The re-baked maps in ``folder`` (a `tanspace rebake` output) for ``asset``, and
    whether they were baked with the mirror flip; MeshError if they are for another
    mesh or map. Without ``robust`` the robust map and its axis bits are not read (a
    core without the axis select reads the f9 map only)."""
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise MeshError(f"--maps {folder}: no {MANIFEST} there; expected a folder written by `tanspace rebake`")
    try:
        man = json.loads(path.read_text())
        entries, mirror_x = man["maps"], bool(man["mirror_x"])
    except (ValueError, KeyError, TypeError):
        raise MeshError(f"{path}: not a {MANIFEST} that `tanspace rebake` writes") from None
    if man.get("format") != FORMAT_VERSION:
        raise MeshError(f"{path}: format {man.get('format')}, expected {FORMAT_VERSION}: re-bake it")
    if man.get("kind") == "unique-uv":
        raise MeshError(
            f"--maps {folder}: a unique-UV re-bake; render its file instead: --mesh {folder / str(man.get('glb'))}"
        )
    if man.get("kind") != "formula9":
        raise MeshError(
            f"--maps {folder}: {man.get('kind')} maps (`tanspace rebake --object-space`), not formula (9)'s: "
            "re-bake it without --object-space"
        )
    if man.get("mesh_sha1") != asset.digest:
        raise MeshError(
            f"--maps {folder}: baked for {man.get('mesh')} (sha1 {str(man.get('mesh_sha1'))[:12]}), "
            f"not for {asset.mesh.path} (sha1 {asset.digest[:12]}): re-bake it"
        )
    if len(entries) != len(asset.maps):
        raise MeshError(f"--maps {folder}: {len(entries)} material(s), the mesh has {len(asset.maps)}: re-bake it")
    out: list[Baked | None] = []
    for i, (entry, cmap) in enumerate(zip(entries, asset.maps, strict=True)):
        if entry is None or cmap is None:
            if (entry is None) != (cmap is None):
                raise MeshError(f"--maps {folder}: material {i} has a map on one side only: re-bake it")
            out.append(None)
            continue
        if entry["source"] != asset.sources[i]:
            raise MeshError(
                f"--maps {folder}: material {entry['material']} was baked from {entry['source']}, "
                f"this render's map is {asset.sources[i]}: re-bake it"
            )
        stem = entry["stem"]
        # the two maps' names ("f9": polar axis y; "robust": an axis per texel) are file names
        # of the re-bake's output; which one a core reads follows from its axis block, not its name
        maps = {"robust": None}
        kinds = ("f9", "robust") if robust else ("f9",)
        with ThreadPoolExecutor(max_workers=2) as pool:
            futures = {
                k: pool.submit(load_normal_map_checked, folder / f"{stem}.{k}.png", count_invalid=False) for k in kinds
            }
        for kind, fut in futures.items():
            try:
                coded, _ = fut.result()
            except MapError as exc:
                raise MeshError(f"--maps {folder}: {exc}") from None
            if coded.full_scale != 65535 or coded.shape[:2] != cmap.shape[:2]:
                raise MeshError(
                    f"{folder / f'{stem}.{kind}.png'}: expected a 16-bit map of {cmap.shape[1]}x{cmap.shape[0]}: "
                    "re-bake it"
                )
            maps[kind] = coded.codes
        axis = _read_grey(folder / f"{stem}.axis.png", cmap.shape[:2]) > 127 if robust else None
        cov_rgb = _read_rgb(folder / f"{stem}.coverage.png", cmap.shape[:2])
        by_red = np.zeros(256, dtype=np.uint8)  # the coverage colours differ in red alone
        by_red[COVERAGE_COLOURS[:, 0]] = np.arange(len(COVERAGE_COLOURS))
        coverage = by_red[cov_rgb[..., 0]]
        if not (COVERAGE_COLOURS[coverage] == cov_rgb).all():
            raise MeshError(f"{folder / f'{stem}.coverage.png'}: not the coverage image `tanspace rebake` writes")
        out.append(
            Baked(
                entry["material"],
                entry["source"],
                stem,
                maps["f9"],
                maps["robust"],
                None if axis is None else axis.astype(np.uint8),
                coverage,
                None,
                None,
                entry.get("counts", {}),
                mirror_x,
            )
        )
    return out, mirror_x


def _read_grey(path: Path, shape: tuple[int, int]) -> np.ndarray:
    try:
        img = np.asarray(Image.open(path).convert("L"))
    except (OSError, ValueError):
        raise MeshError(f"{path}: missing or not an image; expected `tanspace rebake`'s output: re-bake it") from None
    if img.shape != shape:
        raise MeshError(f"{path}: {img.shape[1]}x{img.shape[0]}, expected {shape[1]}x{shape[0]}: re-bake it")
    return img


def _read_rgb(path: Path, shape: tuple[int, int]) -> np.ndarray:
    try:
        img = np.asarray(Image.open(path).convert("RGB"))
    except (OSError, ValueError):
        raise MeshError(f"{path}: missing or not an image; expected `tanspace rebake`'s output: re-bake it") from None
    if img.shape[:2] != shape:
        raise MeshError(f"{path}: {img.shape[1]}x{img.shape[0]}, expected {shape[1]}x{shape[0]}: re-bake it")
    return img
