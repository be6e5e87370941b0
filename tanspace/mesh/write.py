"""Writers for the generated test meshes: OBJ with its MTL, glTF 2.0 (.gltf + .bin, or
.glb). They write what tanspace.mesh.load reads back, nothing more."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tanspace.mesh.load import Mesh


def write_obj(path: Path, mesh: Mesh, mtl_maps: dict[str, str] | None = None) -> None:
    """Write ``mesh`` as OBJ (+ MTL when ``mtl_maps`` names each material's normal map
    file): v, vt, vn, its polygons in order (a usemtl line where the material changes)."""
    path = Path(path)
    lines = []
    if mtl_maps is not None:
        mtl = path.with_suffix(".mtl")
        body = []
        for m in mesh.materials:
            body += [f"newmtl {m.name}", "Kd 0.8 0.8 0.8"]
            if m.name in mtl_maps:
                body.append(f"map_Bump -bm {m.scale:g} {mtl_maps[m.name]}")
            body.append("")
        mtl.write_text("\n".join(body))
        lines.append(f"mtllib {mtl.name}")
    fmt = lambda prefix, arr: [f"{prefix} " + " ".join(f"{x:.17g}" for x in row) for row in arr]  # noqa: E731
    lines += fmt("v", mesh.positions)
    lines += fmt("vt", mesh.uv)
    if mesh.normals is not None:
        lines += fmt("vn", mesh.normals)
    poly_mat = np.zeros(mesh.polygons, dtype=np.int64)
    poly_mat[mesh.face_poly] = mesh.face_material
    corner = (mesh.corners + 1).tolist()
    ref = "{0}/{0}/{0}" if mesh.normals is not None else "{0}/{0}"
    current = -1
    for p, (start, size) in enumerate(zip(mesh.poly_start.tolist(), mesh.poly_size.tolist(), strict=True)):
        if poly_mat[p] != current:
            current = int(poly_mat[p])
            lines.append(f"usemtl {mesh.materials[current].name}")
        lines.append("f " + " ".join(ref.format(i) for i in corner[start : start + size]))
    path.write_text("\n".join(lines) + "\n")


class GltfBuffer:
    """One glTF buffer being filled: its bytes, buffer views, accessors and images (the
    writers' shared part)."""

    def __init__(self) -> None:
        self.blob = bytearray()
        self.accessors: list = []
        self.views: list = []
        self.images: list = []
        self.textures: list = []

    def _view(self, data: bytes, target: int | None) -> int:
        import pygltflib as gl

        while len(self.blob) % 4:
            self.blob.append(0)
        self.views.append(gl.BufferView(buffer=0, byteOffset=len(self.blob), byteLength=len(data), target=target))
        self.blob.extend(data)
        return len(self.views) - 1

    def add(self, arr: np.ndarray, kind: str, ctype: int, target: int | None) -> int:
        """An accessor of ``arr`` (uint32 indices or float32 attributes); its index."""
        import pygltflib as gl

        data = np.ascontiguousarray(arr, dtype="<u4" if ctype == gl.UNSIGNED_INT else "<f4").tobytes()
        acc = gl.Accessor(bufferView=self._view(data, target), componentType=ctype, count=len(arr), type=kind)
        if kind == "VEC3" and ctype == gl.FLOAT:
            acc.min, acc.max = arr.min(0).tolist(), arr.max(0).tolist()
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def texture(self, data: bytes, mime: str, sampler: int | None = None) -> int:
        """A texture of an image embedded in the buffer; its index."""
        import pygltflib as gl

        self.images.append(gl.Image(bufferView=self._view(data, None), mimeType=mime))
        self.textures.append(gl.Texture(source=len(self.images) - 1, sampler=sampler))
        return len(self.textures) - 1


def write_gltf(
    path: Path,
    mesh: Mesh,
    map_files: dict[str, str],
    tangents: bool = False,
    embed: bool = False,
    texcoord: int = 0,
    parent: np.ndarray | None = None,
) -> None:
    """Write ``mesh`` as glTF 2.0 (.gltf with a .bin beside it, or .glb when the suffix
    says so): one primitive per material, its normal map by uri relative to ``path``,
    or with ``embed`` its bytes in the buffer. glTF's V is 1 - v; ``tangents`` writes
    TANGENT too. Test assets for the loader's rarer paths: ``texcoord`` 1 puts the UVs
    (and the normal map's ``texCoord``) on TEXCOORD_1 with a decoy TEXCOORD_0 (the UVs
    turned about (0.5, 0.5)); ``parent`` (a 4x4 matrix) puts the mesh's node under a
    parent node with that matrix."""
    import pygltflib as gl

    path = Path(path)
    buf = GltfBuffer()
    blob, accessors, views, add = buf.blob, buf.accessors, buf.views, buf.add
    prims, materials, textures, images = [], [], [], []
    for mi, m in enumerate(mesh.materials):
        f = mesh.faces[mesh.face_material == mi]
        used = np.unique(f)
        remap = np.full(mesh.vertices, -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        uv = mesh.uv[used].copy()
        uv[:, 1] = 1.0 - uv[:, 1]
        attrs = gl.Attributes(POSITION=add(mesh.positions[used], "VEC3", gl.FLOAT, gl.ARRAY_BUFFER))
        setattr(attrs, f"TEXCOORD_{texcoord}", add(uv, "VEC2", gl.FLOAT, gl.ARRAY_BUFFER))
        if texcoord:
            attrs.TEXCOORD_0 = add(1.0 - uv[:, ::-1], "VEC2", gl.FLOAT, gl.ARRAY_BUFFER)
        if mesh.normals is not None:
            attrs.NORMAL = add(mesh.normals[used], "VEC3", gl.FLOAT, gl.ARRAY_BUFFER)
        if tangents and mesh.tangents is not None:
            attrs.TANGENT = add(mesh.tangents[used], "VEC4", gl.FLOAT, gl.ARRAY_BUFFER)
        idx = add(remap[f].reshape(-1), "SCALAR", gl.UNSIGNED_INT, gl.ELEMENT_ARRAY_BUFFER)
        mat = gl.Material(name=m.name)
        if m.name in map_files:
            if embed:
                data = (path.parent / map_files[m.name]).read_bytes()
                while len(blob) % 4:
                    blob.append(0)
                views.append(gl.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data)))
                blob.extend(data)
                images.append(gl.Image(bufferView=len(views) - 1, mimeType="image/png"))
            else:
                images.append(gl.Image(uri=map_files[m.name]))
            textures.append(gl.Texture(source=len(images) - 1))
            mat.normalTexture = gl.NormalMaterialTexture(index=len(textures) - 1, scale=m.scale, texCoord=texcoord)
        materials.append(mat)
        prims.append(gl.Primitive(attributes=attrs, indices=idx, material=mi))
    doc = gl.GLTF2(
        asset=gl.Asset(version="2.0", generator="tanspace test assets"),
        scene=0,
        scenes=[gl.Scene(nodes=[0])],
        nodes=[gl.Node(mesh=0)]
        if parent is None
        else [
            gl.Node(children=[1], matrix=np.asarray(parent, dtype=np.float64).T.reshape(-1).tolist()),
            gl.Node(mesh=0),
        ],
        meshes=[gl.Mesh(primitives=prims)],
        accessors=accessors,
        bufferViews=views,
        materials=materials,
        textures=textures,
        images=images,
        buffers=[gl.Buffer(byteLength=len(blob))],
    )
    if path.suffix.lower() == ".glb":
        doc.set_binary_blob(bytes(blob))
        doc.save_binary(str(path))
    else:
        bin_path = path.with_suffix(".bin")
        bin_path.write_bytes(bytes(blob))
        doc.buffers[0].uri = bin_path.name
        doc.save_json(str(path))
