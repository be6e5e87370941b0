"""The unique-UV re-bake: formula (9)'s map laid out in a second UV set where every texel
serves one surface point (tanspace.mesh.atlas), written as a glTF a renderer loads.

Per texel of the atlas (tanspace.mesh.rebake.bake, over the atlas's UVs): its surface
point (triangle and barycentrics), the point's original UV, the material's original
map sampled there (bilinear, wrapping, as a renderer samples it), decoded in the
mesh's MikkTSpace frame and put in formula (9)'s frame: the ``f9`` map, and the
``robust`` map with its axis bits, gutters as the re-bake's. No texel serves two
points, so none conflicts (the count is still made, and reported).

The file (:func:`write_unique_glb`, ``tanspace rebake --unique-uv``): one node, one
primitive per material, each with its own vertices, split where a face corner's UV,
atlas UV, normal or MikkTSpace tangent differ: POSITION, NORMAL, TANGENT (MikkTSpace's,
from the original UVs: a reader need not compute it), TEXCOORD_0 (the original UVs)
and TEXCOORD_1 (the atlas). Each material is the original's (a glTF's own, its
textures carried over; an OBJ's, by name), its ``normalTexture`` the ``robust`` map on
TEXCOORD_1, and its extras say what that means::

    "extras": {"tanspace": {"format": 1, "kind": "formula9-unique-uv", "texCoord": 1,
               "robust": <texture>, "f9": <texture>, "axis": <texture>, "coverage": <texture>,
               "original": {"index": <texture>, "texCoord": 0, "scale": s},
               "meaning": "..."}}

``render --mesh`` of the file shades the formula (9) cores with those maps on
TEXCOORD_1 and TBN and the truth with the original on TEXCOORD_0. In memory
(``render --mesh FILE --unique-uv``), the scene is the mesh as that file holds it
(:func:`as_stored`: float32 attributes, glTF's V flipped and back), so that both give
the same images.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from tanspace.maps import CodedMap, MapError, load_normal_map_checked, png16_bytes, sample_bilinear
from tanspace.mesh.atlas import Atlas
from tanspace.mesh.frames import Frames
from tanspace.mesh.load import UNIQUE_EXTRAS, UNIQUE_KINDS, Material, Mesh, MeshError
from tanspace.mesh.rebake import COVERAGE_COLOURS, Baked, bake
from tanspace.mesh.write import GltfBuffer

FLAT = np.array([0.0, 0.0, 1.0])
MEANING = (
    "normalTexture (TEXCOORD_1) is not a tangent-space map: it holds n' = R(N) n_obj, the map of 'original' "
    "decoded in the mesh's MikkTSpace frame (TEXCOORD_0, TANGENT) and put in the frame of Romaniuk's formula (9) "
    "(polar axis y, or z where the 'axis' image is 255); 'f9' is the same with the y axis everywhere"
)


@dataclass
class UniqueMaps:
    """A mesh's formula (9) maps on its unique UV set (the mesh's ``uv1``)."""

    baked: Baked  # f9, robust, axis, coverage over the atlas (face and bary where baked here)
    source: str  # where the maps come from, for the log
    content: Callable | None = None  # what bake() was given (made here), for the footprint bound
    order: np.ndarray | None = None  # stored triangle -> the source triangle baked.face refers to


def unique_content(mesh: Mesh, maps: list[CodedMap | None]) -> Callable:
    """``content(texel, face, bary)`` for :func:`tanspace.mesh.rebake.bake` over an atlas:
    each point's material map sampled bilinearly at its original UV (flat where the
    material has no map)."""

    def content(_texel: np.ndarray, face: np.ndarray, bary: np.ndarray) -> np.ndarray:
        vi = mesh.faces[face]
        uv = sum(bary[:, k : k + 1] * mesh.uv[vi[:, k]] for k in range(3))
        out = np.tile(FLAT, (len(face), 1))
        mat = mesh.face_material[face]
        for i, cmap in enumerate(maps):
            sel = mat == i
            if cmap is not None and sel.any():
                out[sel] = sample_bilinear(cmap, uv[sel, 0], uv[sel, 1])
        return out

    return content


def unique_rebake(
    mesh: Mesh, frames: Frames, maps: list[CodedMap | None], atlas: Atlas, stem: str, log=lambda _m: None
) -> UniqueMaps:
    """Formula (9)'s maps over ``atlas`` (see the module docstring)."""
    content = unique_content(mesh, maps)
    baked = bake(
        mesh,
        frames,
        np.arange(mesh.triangles),
        (atlas.height, atlas.width),
        content,
        False,
        "(every material)",
        stem,
        "unique UVs",
        log,
        corner_uv=atlas.uv,
    )
    baked.counts["atlas_texels"] = atlas.texels
    baked.counts["charts"] = atlas.charts
    baked.counts["original_texels"] = atlas.original_texels
    return UniqueMaps(baked, "in memory (--unique-uv)", content)


def _f32(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def _v_flip(uv: np.ndarray) -> np.ndarray:
    """UVs as a glTF file holds them (float32, V = 1 - v)."""
    out = np.asarray(uv, dtype=np.float64).copy()
    out[:, 1] = 1.0 - out[:, 1]
    return out.astype(np.float32)


@dataclass
class Stored:
    """The unique-UV file's geometry, as written (float32) and as read back (a Mesh)."""

    positions: np.ndarray  # float32 (V, 3)
    normals: np.ndarray  # float32 (V, 3)
    tangents: np.ndarray  # float32 (V, 4)
    uv0: np.ndarray  # float32 (V, 2), glTF's V
    uv1: np.ndarray  # float32 (V, 2), glTF's V
    faces: np.ndarray  # int64 (F, 3), grouped by material
    face_material: np.ndarray  # int64 (F,)
    order: np.ndarray  # int64 (F,): the source triangle of each

    def mesh(self, path: Path, materials: list[Material]) -> Mesh:
        """The Mesh tanspace.mesh.load reads from the file (its V flipped back in float64)."""
        uv0, uv1 = self.uv0.astype(np.float64), self.uv1.astype(np.float64)
        uv0[:, 1] = 1.0 - uv0[:, 1]
        uv1[:, 1] = 1.0 - uv1[:, 1]
        return Mesh(
            Path(path),
            "gltf",
            self.positions.astype(np.float64),
            self.normals.astype(np.float64),
            uv0,
            self.tangents.astype(np.float64),
            self.faces,
            self.face_material,
            materials,
            uv1=uv1,
        )


def as_stored(mesh: Mesh, frames: Frames, atlas: Atlas) -> Stored:
    """The unique-UV file's geometry (see the module docstring): per material (one
    primitive each, in material order), a vertex per distinct (atlas vertex, tangent,
    sign) over its face corners, in the order they first come."""
    order = np.argsort(mesh.face_material, kind="stable")
    parts = []
    base = 0
    for mi in range(len(mesh.materials)):
        tris = order[mesh.face_material[order] == mi]
        if not tris.size:
            continue
        corner = mesh.face_corner[tris].reshape(-1)  # the source corners, triangle by triangle
        tan = np.concatenate([frames.tangents[corner], frames.signs[corner, None]], axis=1).astype(np.float32)
        key = np.concatenate([atlas.vertex[tris].reshape(-1, 1).astype(np.float64), tan.astype(np.float64)], axis=1)
        _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
        rank = np.empty(len(first), dtype=np.int64)
        rank[np.argsort(first)] = np.arange(len(first))
        keep = np.sort(first)
        src = corner[keep]
        vert = mesh.corners[src]
        parts.append(
            (
                mesh.positions[vert].astype(np.float32),
                frames.normals[src].astype(np.float32),
                tan[keep],
                _v_flip(mesh.uv[vert]),
                _v_flip(atlas.uv[tris].reshape(-1, 2)[keep]),
                base + rank[inverse.reshape(-1)].reshape(-1, 3),
                np.full(len(tris), mi, dtype=np.int64),
            )
        )
        base += len(keep)
    cat = [np.concatenate([part[k] for part in parts]) for k in range(7)]
    return Stored(*cat, order=order)


def _coverage_png(coverage: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(COVERAGE_COLOURS[coverage]).save(buf, format="PNG")
    return buf.getvalue()


def _grey_png(bits: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray((bits * 255).astype(np.uint8)).save(buf, format="PNG")
    return buf.getvalue()


def _map_bytes(mat: Material) -> tuple[bytes, str] | None:
    """The material's original normal map as (bytes, MIME type)."""
    if not mat.has_map:
        return None
    data = mat.map_data if mat.map_data is not None else Path(mat.map_path).read_bytes()
    return data, "image/png" if data[:4] == b"\x89PNG" else "image/jpeg"


def write_unique_glb(path: Path, mesh: Mesh, stored: Stored, maps: UniqueMaps) -> None:
    """Write the unique-UV file of the module docstring to ``path`` (.glb)."""
    import pygltflib as gl

    path = Path(path)
    buf = GltfBuffer()
    add, texture = buf.add, buf.texture

    b = maps.baked
    samplers = [gl.Sampler(magFilter=gl.LINEAR, minFilter=gl.LINEAR, wrapS=gl.REPEAT, wrapT=gl.REPEAT)]
    nearest = len(samplers)
    samplers.append(gl.Sampler(magFilter=gl.NEAREST, minFilter=gl.NEAREST))
    ours = {
        "robust": texture(png16_bytes(b.robust), "image/png", 0),
        "f9": texture(png16_bytes(b.f9), "image/png", 0),
        "axis": texture(_grey_png(b.axis), "image/png", nearest),
        "coverage": texture(_coverage_png(b.coverage), "image/png", nearest),
    }
    source_doc = _source_doc(mesh)
    materials, prims = [], []
    for mi, mat in enumerate(mesh.materials):
        faces = stored.faces[stored.face_material == mi]
        if not len(faces):
            continue
        out = _copy_material(source_doc, mat, texture, samplers, mesh)
        extras = {"format": 1, "kind": "formula9-unique-uv", "texCoord": 1, **ours, "meaning": MEANING}
        original = _map_bytes(mat)
        if original is not None:
            extras["original"] = {"index": texture(*original, 0), "texCoord": 0, "scale": mat.scale}
        out.normalTexture = gl.NormalMaterialTexture(index=ours["robust"], texCoord=1, scale=1.0)
        out.extras = {**(out.extras if isinstance(out.extras, dict) else {}), UNIQUE_EXTRAS: extras}
        materials.append(out)
        lo, hi = int(faces.min()), int(faces.max()) + 1  # this primitive's own vertices (as_stored's order)
        attrs = gl.Attributes(
            POSITION=add(stored.positions[lo:hi], "VEC3", gl.FLOAT, gl.ARRAY_BUFFER),
            NORMAL=add(stored.normals[lo:hi], "VEC3", gl.FLOAT, gl.ARRAY_BUFFER),
            TANGENT=add(stored.tangents[lo:hi], "VEC4", gl.FLOAT, gl.ARRAY_BUFFER),
            TEXCOORD_0=add(stored.uv0[lo:hi], "VEC2", gl.FLOAT, gl.ARRAY_BUFFER),
            TEXCOORD_1=add(stored.uv1[lo:hi], "VEC2", gl.FLOAT, gl.ARRAY_BUFFER),
        )
        idx = add((faces - lo).reshape(-1), "SCALAR", gl.UNSIGNED_INT, gl.ELEMENT_ARRAY_BUFFER)
        prims.append(gl.Primitive(attributes=attrs, indices=idx, material=len(materials) - 1))
    doc = gl.GLTF2(
        asset=gl.Asset(version="2.0", generator="tanspace rebake --unique-uv"),
        scene=0,
        scenes=[gl.Scene(nodes=[0])],
        nodes=[gl.Node(mesh=0, name=mesh.path.stem)],
        meshes=[gl.Mesh(primitives=prims, name=mesh.path.stem)],
        accessors=buf.accessors,
        bufferViews=buf.views,
        materials=materials,
        textures=buf.textures,
        images=buf.images,
        samplers=samplers,
        buffers=[gl.Buffer(byteLength=len(buf.blob))],
    )
    doc.set_binary_blob(bytes(buf.blob))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    doc.save_binary(str(tmp))
    tmp.replace(path)


def _source_doc(mesh: Mesh):
    """The source glTF document (its materials are carried over), or None for an OBJ."""
    if mesh.kind != "gltf":
        return None
    import pygltflib as gl

    try:
        return gl.GLTF2().load(str(mesh.path))
    except Exception:  # it loaded a moment ago; a file changed since keeps its name only
        return None


def _copy_material(doc, mat: Material, texture, samplers: list, mesh: Mesh):
    """The output material: the source glTF's (its factors, modes and textures on
    TEXCOORD_0, their images embedded again), or a new one named after an OBJ's."""
    import pygltflib as gl

    if doc is None or mat.source_index is None or not doc.materials:
        return gl.Material(name=mat.name)
    src = doc.materials[mat.source_index]
    out = gl.Material(
        name=src.name,
        emissiveFactor=src.emissiveFactor,
        alphaMode=src.alphaMode,
        alphaCutoff=src.alphaCutoff,
        doubleSided=src.doubleSided,
        extras=src.extras if isinstance(src.extras, dict) else {},
    )
    g = _GltfImages(doc, mesh.path)

    def carry(ref):
        if ref is None or ref.index is None or (ref.texCoord or 0) != 0:
            return None  # a texture on another UV set than the map's is not carried over
        data, mime, sampler = g.texture(ref.index)
        if data is None:
            return None
        s_index = None
        if sampler is not None:
            samplers.append(sampler)
            s_index = len(samplers) - 1
        new = type(ref)(**{k: v for k, v in vars(ref).items() if k != "index"})
        new.index = texture(data, mime, s_index)
        return new

    if src.pbrMetallicRoughness is not None:
        pbr = src.pbrMetallicRoughness
        out.pbrMetallicRoughness = gl.PbrMetallicRoughness(
            baseColorFactor=pbr.baseColorFactor,
            metallicFactor=pbr.metallicFactor,
            roughnessFactor=pbr.roughnessFactor,
            baseColorTexture=carry(pbr.baseColorTexture),
            metallicRoughnessTexture=carry(pbr.metallicRoughnessTexture),
        )
    out.occlusionTexture = carry(src.occlusionTexture)
    out.emissiveTexture = carry(src.emissiveTexture)
    return out


class _GltfImages:
    """A source glTF's textures as bytes (for carrying them over)."""

    def __init__(self, doc, path: Path) -> None:
        self.doc, self.path = doc, Path(path)

    def texture(self, index: int):
        """(bytes, MIME type, sampler) of texture ``index``; (None, None, None) if unreadable."""
        import base64
        from urllib.parse import unquote

        try:
            tex = self.doc.textures[index]
            img = self.doc.images[tex.source]
            sampler = self.doc.samplers[tex.sampler] if tex.sampler is not None else None
            if img.bufferView is not None:
                bv = self.doc.bufferViews[img.bufferView]
                blob = self.doc.binary_blob()
                data = blob[(bv.byteOffset or 0) : (bv.byteOffset or 0) + bv.byteLength]
            elif img.uri and img.uri.startswith("data:"):
                data = base64.b64decode(img.uri.split(",", 1)[1])
            else:
                data = (self.path.parent / unquote(img.uri)).read_bytes()
        except (IndexError, TypeError, OSError, ValueError, AttributeError):
            return None, None, None
        mime = img.mimeType or ("image/png" if data[:4] == b"\x89PNG" else "image/jpeg")
        return data, mime, sampler


def read_unique(mesh: Mesh) -> UniqueMaps | None:
    """A unique-UV file's maps (its materials' tanspace extras), or None for another file;
    MeshError naming the file where they do not fit."""
    kinds = [m.unique for m in mesh.materials]
    if all(k is None for k in kinds):
        return None
    if any(k is None for k in kinds) or mesh.uv1 is None:
        raise MeshError(f"{mesh.path}: only some of its materials have unique-UV maps; expected all or none")
    first = kinds[0]
    if any({k: v[1] for k, v in u.items()} != {k: v[1] for k, v in first.items()} for u in kinds[1:]):
        raise MeshError(f"{mesh.path}: its materials' unique-UV maps differ; expected one set for the whole mesh")
    coded = {}
    for kind in ("f9", "robust"):
        label, data = first[kind]
        try:
            cm, _ = load_normal_map_checked(label, data=data, count_invalid=False)
        except MapError as exc:
            raise MeshError(f"{mesh.path}: its unique-UV {kind} map: {exc}") from None
        if cm.full_scale != 65535:
            raise MeshError(f"{label}: expected a 16-bit map (the {kind} map `rebake --unique-uv` writes)")
        coded[kind] = cm.codes
    shape = coded["f9"].shape[:2]
    if coded["robust"].shape[:2] != shape:
        raise MeshError(f"{mesh.path}: its unique-UV maps differ in size")

    def image(kind: str, mode: str) -> np.ndarray:
        label, data = first[kind]
        try:
            img = np.asarray(Image.open(io.BytesIO(data) if data is not None else label).convert(mode))
        except (OSError, ValueError):
            raise MeshError(f"{label}: not an image; expected the {kind} image `rebake --unique-uv` writes") from None
        if img.shape[:2] != shape:
            raise MeshError(f"{label}: {img.shape[1]}x{img.shape[0]}, expected {shape[1]}x{shape[0]}")
        return img

    axis = (image("axis", "L") > 127).astype(np.uint8)
    cov_rgb = image("coverage", "RGB")
    by_red = np.zeros(256, dtype=np.uint8)
    by_red[COVERAGE_COLOURS[:, 0]] = np.arange(len(COVERAGE_COLOURS))
    coverage = by_red[cov_rgb[..., 0]]
    if not (COVERAGE_COLOURS[coverage] == cov_rgb).all():
        raise MeshError(f"{first['coverage'][0]}: not the coverage image `tanspace rebake` writes")
    baked = Baked(
        "(every material)", "unique UVs", mesh.path.stem, coded["f9"], coded["robust"], axis, coverage, None, None
    )
    return UniqueMaps(baked, f"{mesh.path.name} (its {UNIQUE_EXTRAS} extras, TEXCOORD_1)")


__all__ = ["UNIQUE_KINDS", "Stored", "UniqueMaps", "as_stored", "read_unique", "unique_rebake", "write_unique_glb"]
