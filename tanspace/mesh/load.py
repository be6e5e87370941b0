"""Meshes from Wavefront OBJ (with its MTL) and glTF 2.0 (.gltf, .glb), flattened to
one triangle list in object space, with each material's normal map and the polygons
the triangles came from.

* OBJ: read here (tanspace's own parser: the polygons whole, in the file's order).
  A vertex is a distinct (v, vt, vn) triple, so vertices stay split where their UVs or
  normals differ, as the file has them. Polygons are kept (MikkTSpace treats a quad
  as one face) and drawn as triangle fans from their first corner. The normal maps
  come from the MTL's ``map_Bump``, ``bump`` or ``norm`` lines (``-bm`` is the normal
  scale), paths relative to the MTL file. OBJ's V grows upwards: taken as is.
* glTF: pygltflib, read here primitive by primitive (trimesh 5.2 drops TANGENT and
  decodes normal textures to 8 bits): the default scene's node transforms applied,
  triangles, strips and fans; points and lines skipped. glTF's V grows downwards from
  the image's top row: v = 1 - V here. The normal map is ``normalTexture`` with its
  ``scale`` and ``texCoord`` set. Every triangle is a polygon of its own.

UVs are in units of one map (1 = its width or height), v upwards, as
tanspace.maps.sample_bilinear takes them; outside [0, 1] they wrap (repeat,
glTF's default sampler and what OBJ viewers do). Every problem with a file is a
:class:`MeshError` naming it, raised before anything is rendered.
"""

from __future__ import annotations

import base64
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote

import numpy as np

MESH_SUFFIXES = (".obj", ".gltf", ".glb")
#: the most triangles a mesh may have (the ray caster's scene and the frames stay in memory)
MAX_TRIANGLES = 4_000_000


class MeshError(ValueError):
    """A mesh file that cannot be used; the message names the file and what was expected."""


@dataclass
class Material:
    """One material: its name and where its normal map is (a file, or bytes embedded
    in the mesh file; neither: no normal map, the surface is shaded flat)."""

    name: str
    map_path: Path | None = None  # the map's file, or for embedded bytes a label naming it
    map_data: bytes | None = None  # an image embedded in a .glb or a data URI
    scale: float = 1.0  # normal scale: X and Y of the decoded map are multiplied by it
    # a unique-UV file's (tanspace rebake --unique-uv) formula (9) maps, named by the
    # material's extras: kind ("f9", "robust", "axis", "coverage") -> (label, bytes)
    unique: dict[str, tuple[Path, bytes | None]] | None = None
    source_index: int | None = None  # its index among the glTF file's materials

    @property
    def has_map(self) -> bool:
        return self.map_path is not None


@dataclass
class Mesh:
    """Triangles in object space. Per vertex: position, unit normal, UV (v up) and,
    when the file has them, a tangent (xyz) with its handedness w = +-1 (B = w N x T)."""

    path: Path
    kind: str  # "obj" or "gltf"
    positions: np.ndarray  # float64 (V, 3)
    normals: np.ndarray | None  # float64 (V, 3), None where the file has none
    uv: np.ndarray  # float64 (V, 2)
    tangents: np.ndarray | None  # float64 (V, 4) from the file, or None
    faces: np.ndarray  # int64 (F, 3)
    face_material: np.ndarray  # int64 (F,), index into materials
    materials: list[Material]
    notes: list[str] = field(default_factory=list)  # what the loader skipped or assumed, for the log
    # The polygons the triangles came from (default: each triangle its own): the vertex of
    # every polygon corner, polygon after polygon in the file's order; each polygon's
    # corner count; and each triangle's corners as indices into ``corners``
    # (faces == corners[face_corner]).
    corners: np.ndarray | None = None  # int64 (C,)
    poly_size: np.ndarray | None = None  # int64 (P,)
    face_corner: np.ndarray | None = None  # int64 (F, 3)
    uv1: np.ndarray | None = None  # float64 (V, 2): a unique-UV file's atlas (its maps' UV set), v up

    def __post_init__(self) -> None:
        if self.corners is None:
            self.corners = np.asarray(self.faces, dtype=np.int64).reshape(-1)
            self.poly_size = np.full(len(self.faces), 3, dtype=np.int64)
            self.face_corner = np.arange(3 * len(self.faces), dtype=np.int64).reshape(-1, 3)

    @property
    def triangles(self) -> int:
        return len(self.faces)

    @property
    def polygons(self) -> int:
        return len(self.poly_size)

    @property
    def poly_start(self) -> np.ndarray:
        """Each polygon's first corner (P,), an index into ``corners``."""
        return np.cumsum(self.poly_size) - self.poly_size

    @property
    def face_poly(self) -> np.ndarray:
        """The polygon each triangle came from (F,)."""
        return np.searchsorted(self.poly_start, self.face_corner[:, 0], side="right") - 1

    @property
    def vertices(self) -> int:
        return len(self.positions)


def load_mesh(path: Path) -> Mesh:
    """The mesh in ``path`` (.obj, .gltf, .glb), checked: faces, UVs and finite
    positions present, indices in range."""
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"{path}: no such file" if not path.exists() else f"{path}: not a file")
    suffix = path.suffix.lower()
    if suffix == ".obj":
        mesh = _load_obj(path)
    elif suffix in (".gltf", ".glb"):
        mesh = _load_gltf(path)
    else:
        raise MeshError(f"{path}: unknown mesh format {suffix or '(no suffix)'}; expected one of {MESH_SUFFIXES}")
    _check(mesh)
    return mesh


def _check(mesh: Mesh) -> None:
    p = mesh.path
    if mesh.triangles == 0:
        raise MeshError(f"{p}: no triangles (expected a mesh with faces; points and lines are not rendered)")
    if mesh.triangles > MAX_TRIANGLES:
        raise MeshError(f"{p}: {mesh.triangles:,} triangles: more than the {MAX_TRIANGLES:,} a render takes")
    if mesh.faces.min() < 0 or mesh.faces.max() >= mesh.vertices:
        raise MeshError(f"{p}: a face refers to vertex {int(mesh.faces.max())}, but there are {mesh.vertices}")
    bad = ~np.isfinite(mesh.positions).all(1)
    if bad.any():
        raise MeshError(f"{p}: vertex {int(np.flatnonzero(bad)[0])} has a non-finite position; expected numbers")
    if not np.isfinite(mesh.uv).all():
        row = int(np.flatnonzero(~np.isfinite(mesh.uv).all(1))[0])
        raise MeshError(f"{p}: vertex {row} has a non-finite UV; expected numbers")
    for name in ("normals", "tangents"):
        arr = getattr(mesh, name)
        if arr is not None and not np.isfinite(arr).all():
            row = int(np.flatnonzero(~np.isfinite(arr).all(1))[0])
            raise MeshError(f"{p}: vertex {row} has a non-finite {name[:-1]}; expected numbers")


# ---- OBJ ------------------------------------------------------------------------------------------

#: MTL map options and how many values each takes (the file name follows them)
_MTL_OPTIONS = {
    "-bm": 1,
    "-blendu": 1,
    "-blendv": 1,
    "-boost": 1,
    "-cc": 1,
    "-clamp": 1,
    "-imfchan": 1,
    "-mm": 2,
    "-o": 3,
    "-s": 3,
    "-t": 3,
    "-texres": 1,
    "-type": 1,
}
_MTL_NORMAL_KEYS = ("norm", "map_bump", "bump")  # in order of preference


def parse_mtl_normal_maps(mtl: Path) -> dict[str, tuple[Path, float]]:
    """Material name -> (normal map path, scale) from an MTL file's map_Bump / bump /
    norm lines (options skipped; ``-bm`` read; the name is what follows them)."""
    found: dict[str, dict[str, tuple[Path, float]]] = {}
    current = None
    for raw in mtl.read_text(errors="replace").splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        key, _, rest = line.partition(" ")
        key = key.lower()
        if key == "newmtl":
            current = rest.strip()
            found.setdefault(current, {})
        elif key in _MTL_NORMAL_KEYS and current is not None:
            tokens = rest.split()
            scale, i = 1.0, 0
            while i < len(tokens) and tokens[i].lower() in _MTL_OPTIONS:
                opt, n = tokens[i].lower(), _MTL_OPTIONS[tokens[i].lower()]
                if opt == "-bm" and i + 1 < len(tokens):
                    try:
                        scale = float(tokens[i + 1])
                    except ValueError:
                        bad = tokens[i + 1]
                        raise MeshError(f"{mtl}: material {current}: -bm {bad!r}: expected a number") from None
                i += 1 + n
            name = " ".join(tokens[i:])
            if name:
                found[current][key] = ((mtl.parent / name.replace("\\", "/")), scale)
    out = {}
    for mat, maps in found.items():
        for key in _MTL_NORMAL_KEYS:
            if key in maps:
                out[mat] = maps[key]
                break
    return out


def _obj_index(token: str, count: int, path: Path, line: int, what: str) -> int:
    """A 1-based (or negative, relative) OBJ index as 0-based, checked against ``count``."""
    try:
        i = int(token)
    except ValueError:
        raise MeshError(f"{path}: line {line}: {what} index {token!r}: expected an integer") from None
    k = i - 1 if i > 0 else count + i
    if i == 0 or not 0 <= k < count:
        raise MeshError(f"{path}: line {line}: {what} {i} is referred to, but {count} are defined before it")
    return k


_NO_UVS = "no texture coordinates ('vt' lines referenced by the faces); a normal map needs UVs"


def _obj_faces_fast(path: Path, face_rows: list[str], lines: np.ndarray, base: np.ndarray, sizes: np.ndarray):
    """The corners of face lines ``face_rows`` (their text after ``f``, ``sizes`` corners each)
    whose every corner has one format (v/vt, v/vt/vn, v//vn or v): (v, vt, vn indices (C,),
    -1 where none), 0-based and checked; None where the formats are mixed (the caller goes
    corner by corner). ``base`` (F, 3): the v, vt, vn lines defined before each face."""
    joined = " ".join(face_rows)
    n_tok = int(sizes.sum())
    first = face_rows[0].split()[0]
    slashes = first.count("/")
    double = "//" in first
    # one format: each line's slashes and the whole text's "//" as the first corner has them
    row_slashes = np.fromiter((r.count("/") for r in face_rows), dtype=np.int64, count=len(face_rows))
    if not np.array_equal(row_slashes, slashes * sizes) or joined.count("//") != (n_tok if double else 0):
        return None
    per = 1 + slashes - double
    try:
        ints = np.fromstring(joined.replace("//", " ").replace("/", " "), dtype=np.int64, sep=" ")
    except ValueError:
        return None  # a token that is not an integer: the slow path names it
    if ints.size != per * n_tok:
        return None
    ints = ints.reshape(n_tok, per)
    cols = {"v": ints[:, 0]}
    if slashes == 0:
        cols["vt"] = None
    elif double:
        cols["vt"], cols["vn"] = None, ints[:, 1]
    else:
        cols["vt"] = ints[:, 1]
        cols["vn"] = ints[:, 2] if slashes == 2 else None
    face_of = np.repeat(np.arange(len(face_rows)), sizes)
    if cols["vt"] is None:
        raise MeshError(f"{path}: line {int(lines[0])}: {_NO_UVS}")
    out = []
    for k, (name, what) in enumerate((("v", "vertex"), ("vt", "texture coordinate"), ("vn", "normal"))):
        col = cols.get(name)
        if col is None:
            out.append(np.full(n_tok, -1, dtype=np.int64))
            continue
        count = base[face_of, k]
        idx = np.where(col > 0, col - 1, count + col)
        bad = (col == 0) | (idx < 0) | (idx >= count)
        if bad.any():
            c = int(np.flatnonzero(bad)[0])
            raise MeshError(
                f"{path}: line {int(lines[face_of[c]])}: {what} {int(col[c])} is referred to, "
                f"but {int(count[c])} are defined before it"
            )
        out.append(idx)
    return out[0], out[1], out[2]


def _obj_line_of(text: str, key: str, k: int) -> int:
    """The line number of the ``k``-th (0-based) ``key`` line of ``text`` (for an error)."""
    seen = 0
    for lineno, raw in enumerate(text.splitlines(), 1):
        if raw.split("#", 1)[0].split()[:1] == [key]:
            if seen == k:
                return lineno
            seen += 1
    return 0


#: the kinds of OBJ line read, as kept in order (their running counts locate relative indices)
_V, _VT, _VN, _F = 0, 1, 2, 3


def _load_obj(path: Path) -> Mesh:
    """Wavefront OBJ, read here: v, vt, vn, f (v, v/vt, v//vn, v/vt/vn; negative indices
    relative), usemtl and mtllib; polygons kept whole in the file's order (o, g, s, l, p
    and the rest skipped). A vertex is a distinct (v, vt, vn) triple."""
    try:
        text = path.read_text(errors="strict")
    except UnicodeDecodeError:
        raise MeshError(f"{path}: not a text file, so not a Wavefront OBJ") from None
    text = text.replace("\\\r\n", " ").replace("\\\n", " ")  # continued lines
    if "\t" in text:
        text = text.replace("\t", " ")
    by_key: dict[str, list[str]] = {"v": [], "vt": [], "vn": [], "f": []}
    v, vt, vn, f = by_key["v"], by_key["vt"], by_key["vn"], by_key["f"]
    kinds: list[int] = []  # per v, vt, vn or f line, in file order
    f_lines: list[int] = []
    poly_mat: list[int] = []
    mtllibs: list[str] = []
    by_name: dict[str, int] = {}
    current = -1
    comments = "#" in text
    for lineno, raw in enumerate(text.splitlines(), 1):
        head = raw[:2]
        if comments and "#" in raw:
            raw = raw.split("#", 1)[0]
            head = raw[:2]
        if head == "v ":
            v.append(raw[2:])
            kinds.append(_V)
        elif head == "f ":
            f.append(raw[2:])
            kinds.append(_F)
            f_lines.append(lineno)
            if current < 0:
                current = by_name.setdefault("(none)", len(by_name))
            poly_mat.append(current)
        elif head == "vt" and raw[2:3] == " ":
            vt.append(raw[3:])
            kinds.append(_VT)
        elif head == "vn" and raw[2:3] == " ":
            vn.append(raw[3:])
            kinds.append(_VN)
        else:
            key, _, rest = raw.strip().partition(" ")
            if key in ("v", "f", "vt", "vn"):  # indented: as above
                by_key[key].append(rest)
                kinds.append({"v": _V, "vt": _VT, "vn": _VN, "f": _F}[key])
                if key == "f":
                    f_lines.append(lineno)
                    if current < 0:
                        current = by_name.setdefault("(none)", len(by_name))
                    poly_mat.append(current)
            elif key == "usemtl":
                current = by_name.setdefault(rest.strip() or "(none)", len(by_name))
            elif key == "mtllib":
                mtllibs.append(rest.strip())
    if not v:
        raise MeshError(f"{path}: no vertex lines ('v x y z'): not a Wavefront OBJ mesh")
    if not f:
        raise MeshError(f"{path}: no faces ('f ...' lines); expected a mesh with faces")
    normal_maps: dict[str, tuple[Path, float]] = {}
    notes = []
    for name in mtllibs:
        mtl = path.parent / name.replace("\\", "/")
        if mtl.is_file():
            normal_maps.update(parse_mtl_normal_maps(mtl))
        else:
            notes.append(f"its material library {mtl} is missing: no normal maps from it")
    sizes = np.fromiter((len(r.split()) for r in f), dtype=np.int64, count=len(f))
    kind = np.asarray(kinds, dtype=np.int8)
    counts = np.stack([np.cumsum(kind == k) for k in (_V, _VT, _VN)], axis=1)
    base = counts[kind == _F]  # the v, vt, vn lines before each face line
    keep = sizes >= 3
    if not keep.all():
        notes.append(f"{int((~keep).sum())} face line(s) with fewer than 3 corners skipped")
        if not keep.any():
            raise MeshError(f"{path}: no faces with 3 or more corners; expected a mesh with faces")
        f = [r for r, k in zip(f, keep.tolist(), strict=True) if k]
        f_lines = [n for n, k in zip(f_lines, keep.tolist(), strict=True) if k]
        poly_mat = [m for m, k in zip(poly_mat, keep.tolist(), strict=True) if k]
        base, sizes = base[keep], sizes[keep]
    materials = []
    for name in by_name:  # in order of first use
        mp, scale = normal_maps.get(name, (None, 1.0))
        materials.append(Material(name, mp, None, scale))

    def numbers(key: str, width: int) -> np.ndarray:
        """The values of the ``key`` lines, ``width`` each (vt: u, v; v missing is 0)."""
        found = by_key[key]
        if not found:
            return np.zeros((0, width))
        try:
            flat = np.array(" ".join(found).split(), dtype=np.float64)
            if flat.size == width * len(found):
                return flat.reshape(len(found), width)
        except ValueError:
            pass
        out = np.zeros((len(found), width))
        for i, row in enumerate(found):  # uneven lines (v with w or colours, vt with w, short vt)
            tokens = row.split()[:width]
            if key != "vt" and len(tokens) < width:
                line = _obj_line_of(text, key, i)
                raise MeshError(f"{path}: line {line}: '{key} {row.strip()}': expected '{key} x y z'")
            try:
                out[i, : len(tokens)] = [float(t) for t in tokens]
            except ValueError:
                line = _obj_line_of(text, key, i)
                raise MeshError(
                    f"{path}: line {line}: a '{key}' line holds {row.strip()!r}: expected numbers"
                ) from None
        return out

    pos_all, uv_all, nrm_all = numbers("v", 3), numbers("vt", 2), numbers("vn", 3)
    lines = np.asarray(f_lines, dtype=np.int64)
    fast = _obj_faces_fast(path, f, lines, base, sizes)
    if fast is not None:
        cv, ct, cn = fast
    else:
        cv_l: list[int] = []
        ct_l: list[int] = []
        cn_l: list[int] = []
        for row, lineno, (nv, nt, nn) in zip(f, f_lines, base.tolist(), strict=True):
            for c in row.split():
                parts = c.split("/")
                cv_l.append(_obj_index(parts[0], nv, path, lineno, "vertex"))
                if len(parts) < 2 or not parts[1]:
                    raise MeshError(f"{path}: line {lineno}: {_NO_UVS}")
                ct_l.append(_obj_index(parts[1], nt, path, lineno, "texture coordinate"))
                cn_l.append(_obj_index(parts[2], nn, path, lineno, "normal") if len(parts) > 2 and parts[2] else -1)
        cv, ct, cn = (np.asarray(x, dtype=np.int64) for x in (cv_l, ct_l, cn_l))
    size = sizes
    with_normals = cn >= 0
    if with_normals.any() and not with_normals.all():
        notes.append("some faces have no normals ('vn'): normals computed for the whole mesh")
    if not with_normals.all():
        cn = np.zeros_like(cn)
    # a vertex per distinct (v, vt, vn): one int64 key each where the counts allow it
    nt_all, nn_all = max(len(uv_all), 1), max(len(nrm_all), 1)
    if max(len(pos_all), 1) * nt_all * nn_all < 2**62:
        key = (cv * nt_all + ct) * nn_all + cn
        uniq, corner_vertex = np.unique(key, return_inverse=True)
        uv_v, uv_i, un_i = uniq // (nn_all * nt_all), (uniq // nn_all) % nt_all, uniq % nn_all
    else:
        triple, corner_vertex = np.unique(np.stack([cv, ct, cn], axis=1), axis=0, return_inverse=True)
        uv_v, uv_i, un_i = triple[:, 0], triple[:, 1], triple[:, 2]
    corner_vertex = corner_vertex.reshape(-1)
    mats = np.asarray(poly_mat, dtype=np.int64)
    faces, face_corner, face_poly = fan_triangles(corner_vertex, size)
    return Mesh(
        path,
        "obj",
        pos_all[uv_v],
        nrm_all[un_i] if with_normals.all() else None,
        uv_all[uv_i],
        None,
        faces,
        mats[face_poly],
        materials,
        notes,
        corners=corner_vertex,
        poly_size=size,
        face_corner=face_corner,
    )


def fan_triangles(corners: np.ndarray, size: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polygons (``size`` (P,) corners each, their vertices ``corners`` (C,) one polygon
    after another) as triangle fans from each polygon's first corner, in order:
    (faces (F, 3) of vertex indices, their corners (F, 3) as indices into ``corners``,
    the polygon of each triangle (F,))."""
    start = np.cumsum(size) - size
    per = size - 2
    poly = np.repeat(np.arange(size.size), per)
    k = np.arange(int(per.sum())) - np.repeat(np.cumsum(per) - per, per)  # 0.. within the polygon
    first = start[poly]
    face_corner = np.stack([first, first + k + 1, first + k + 2], axis=1)
    return corners[face_corner], face_corner, poly


# ---- glTF ------------------------------------------------------------------------------------------

_COMPONENT = {5120: "i1", 5121: "u1", 5122: "i2", 5123: "u2", 5125: "u4", 5126: "f4"}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
_NORM_SCALE = {"i1": 127.0, "u1": 255.0, "i2": 32767.0, "u2": 65535.0}


class _Gltf:
    """A loaded glTF document and its buffers, read lazily."""

    def __init__(self, path: Path) -> None:
        import pygltflib

        self.path = path
        try:
            if path.suffix.lower() == ".glb":
                head = path.read_bytes()[:4]
                if head != b"glTF":
                    raise MeshError(f"{path}: not a binary glTF file (expected the magic 'glTF' at its start)")
            self.doc = pygltflib.GLTF2().load(str(path))
        except MeshError:
            raise
        except Exception as exc:
            raise MeshError(f"{path}: not a glTF 2.0 file ({type(exc).__name__}: {str(exc)[:200]})") from None
        if self.doc is None:
            raise MeshError(f"{path}: not a glTF 2.0 file (no JSON chunk)")
        self._buffers: dict[int, bytes] = {}

    def buffer(self, i: int) -> bytes:
        if i in self._buffers:
            return self._buffers[i]
        try:
            buf = self.doc.buffers[i]
        except IndexError:
            raise MeshError(f"{self.path}: buffer {i} is referred to but not defined") from None
        if buf.uri is None:
            data = self.doc.binary_blob()
            if data is None:
                raise MeshError(f"{self.path}: buffer {i} has no uri and the file has no binary chunk")
        elif buf.uri.startswith("data:"):
            try:
                data = base64.b64decode(buf.uri.split(",", 1)[1])
            except (IndexError, ValueError):
                raise MeshError(f"{self.path}: buffer {i}: a data URI that does not decode") from None
        else:
            file = self.path.parent / unquote(buf.uri)
            if not file.is_file():
                raise MeshError(f"{self.path}: buffer {i}'s file {file} is missing (expected it beside the .gltf)")
            data = file.read_bytes()
        if buf.byteLength is not None and len(data) < buf.byteLength:
            raise MeshError(f"{self.path}: buffer {i} holds {len(data)} bytes, the file says {buf.byteLength}")
        self._buffers[i] = data
        return data

    def view(self, i: int) -> tuple[bytes, int, int | None]:
        """(buffer bytes, start offset, stride) of buffer view ``i``."""
        try:
            bv = self.doc.bufferViews[i]
        except (IndexError, TypeError):
            raise MeshError(f"{self.path}: buffer view {i} is referred to but not defined") from None
        return self.buffer(bv.buffer), bv.byteOffset or 0, bv.byteStride

    def accessor(self, i: int, what: str) -> np.ndarray:
        """Accessor ``i`` as float64 (count, width) (normalised integers scaled to [0, 1]
        or [-1, 1]); indices keep their integers."""
        try:
            acc = self.doc.accessors[i]
        except (IndexError, TypeError):
            raise MeshError(f"{self.path}: {what}: accessor {i} is not defined") from None
        dtype = _COMPONENT.get(acc.componentType)
        width = _WIDTH.get(acc.type)
        if dtype is None or width is None:
            raise MeshError(f"{self.path}: {what}: accessor {i} has component type {acc.componentType} / {acc.type}")
        if acc.sparse is not None:
            raise MeshError(f"{self.path}: {what}: accessor {i} is sparse, which is not supported")
        if acc.bufferView is None:
            return np.zeros((acc.count, width))
        data, start, stride = self.view(acc.bufferView)
        start += acc.byteOffset or 0
        item = np.dtype("<" + dtype)
        elem = item.itemsize * width
        stride = stride or elem
        need = start + stride * (acc.count - 1) + elem if acc.count else start
        if need > len(data):
            raise MeshError(f"{self.path}: {what}: accessor {i} needs bytes up to {need}, its buffer holds {len(data)}")
        raw = np.ndarray((acc.count, width), dtype=item, buffer=data, offset=start, strides=(stride, item.itemsize))
        out = np.array(raw, dtype=np.float64 if dtype == "f4" else np.int64)
        if acc.normalized and dtype in _NORM_SCALE:
            out = np.maximum(out / _NORM_SCALE[dtype], -1.0)
        return out

    def image(self, texture: int, what: str) -> tuple[Path, bytes | None]:
        """(path, bytes) of a texture's image: bytes for embedded images, a path for files."""
        try:
            src = self.doc.textures[texture].source
            img = self.doc.images[src]
        except (IndexError, TypeError):
            raise MeshError(f"{self.path}: {what}: texture {texture} or its image is not defined") from None
        if img.bufferView is not None:
            data, start, _ = self.view(img.bufferView)
            length = self.doc.bufferViews[img.bufferView].byteLength
            return Path(f"{self.path}:image{src}"), data[start : start + length]
        if img.uri is None:
            raise MeshError(f"{self.path}: {what}: image {src} has neither a uri nor a buffer view")
        if img.uri.startswith("data:"):
            try:
                return Path(f"{self.path}:image{src}"), base64.b64decode(img.uri.split(",", 1)[1])
            except (IndexError, ValueError):
                raise MeshError(f"{self.path}: {what}: image {src}: a data URI that does not decode") from None
        return self.path.parent / unquote(img.uri), None


def _node_matrix(node) -> np.ndarray:
    if node.matrix:
        return np.asarray(node.matrix, dtype=np.float64).reshape(4, 4).T  # column-major
    m = np.eye(4)
    if node.scale:
        m = np.diag([*node.scale, 1.0]) @ m
    if node.rotation:
        x, y, z, w = node.rotation
        r = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        rot = np.eye(4)
        rot[:3, :3] = r
        m = rot @ m
    if node.translation:
        t = np.eye(4)
        t[:3, 3] = node.translation
        m = t @ m
    return m


def _triangles(indices: np.ndarray, mode: int) -> np.ndarray:
    if mode == 4:
        return indices[: len(indices) // 3 * 3].reshape(-1, 3)
    k = np.arange(max(len(indices) - 2, 0))
    if mode == 5:  # strip: every other triangle reversed to keep the winding
        tri = np.stack([indices[k], indices[k + 1], indices[k + 2]], axis=1)
        odd = k % 2 == 1
        tri[odd] = tri[odd][:, [1, 0, 2]]
        return tri
    return np.stack([np.full_like(k, indices[0]), indices[k + 1], indices[k + 2]], axis=1)  # fan


def _load_gltf(path: Path) -> Mesh:
    g = _Gltf(path)
    doc = g.doc
    scene_index = doc.scene if doc.scene is not None else 0
    if not doc.scenes:
        roots = list(range(len(doc.nodes or [])))
    else:
        try:
            roots = list(doc.scenes[scene_index].nodes or [])
        except IndexError:
            raise MeshError(f"{path}: scene {scene_index} is not defined") from None
    parts, notes = [], []
    materials: list[Material] = []
    mat_index: dict[tuple[int | None, int], int] = {}
    skipped_modes, skinned = 0, False
    stack = [(r, np.eye(4)) for r in roots]
    seen = 0
    while stack:
        ni, parent = stack.pop()
        seen += 1
        if seen > 100_000:
            raise MeshError(f"{path}: the node hierarchy does not end (a cycle?)")
        try:
            node = doc.nodes[ni]
        except (IndexError, TypeError):
            raise MeshError(f"{path}: node {ni} is referred to but not defined") from None
        world = parent @ _node_matrix(node)
        stack.extend((c, world) for c in (node.children or []))
        if node.mesh is None:
            continue
        skinned |= node.skin is not None
        for pi, prim in enumerate(doc.meshes[node.mesh].primitives):
            what = f"mesh {node.mesh} primitive {pi}"
            mode = 4 if prim.mode is None else prim.mode
            if mode not in (4, 5, 6):
                skipped_modes += 1
                continue
            attrs = prim.attributes
            if attrs.POSITION is None:
                raise MeshError(f"{path}: {what} has no POSITION")
            pos = g.accessor(attrs.POSITION, what + " POSITION")[:, :3]
            nrm = g.accessor(attrs.NORMAL, what + " NORMAL")[:, :3] if attrs.NORMAL is not None else None
            tan = g.accessor(attrs.TANGENT, what + " TANGENT")[:, :4] if attrs.TANGENT is not None else None
            material = _gltf_material(g, prim.material, what)
            coord = getattr(attrs, f"TEXCOORD_{material[1]}", None)
            if coord is None:
                if material[0].has_map:
                    raise MeshError(
                        f"{path}: {what} has no TEXCOORD_{material[1]}: its normal map needs texture coordinates"
                    )
                uv = np.zeros((len(pos), 2))
            else:
                uv = g.accessor(coord, what + f" TEXCOORD_{material[1]}")[:, :2].copy()
                uv[:, 1] = 1.0 - uv[:, 1]  # glTF's V runs down from the image's top row
            uv1 = None
            if material[0].unique is not None:
                set1 = getattr(attrs, f"TEXCOORD_{material[2]}", None)
                if set1 is None:
                    raise MeshError(f"{path}: {what} has no TEXCOORD_{material[2]}: its unique-UV maps need it")
                uv1 = g.accessor(set1, what + f" TEXCOORD_{material[2]}")[:, :2].copy()
                uv1[:, 1] = 1.0 - uv1[:, 1]
            if prim.indices is not None:
                idx = g.accessor(prim.indices, what + " indices")[:, 0].astype(np.int64)
            else:
                idx = np.arange(len(pos), dtype=np.int64)
            if len(idx) and (idx.min() < 0 or idx.max() >= len(pos)):
                raise MeshError(f"{path}: {what}: an index is {int(idx.max())}, but it has {len(pos)} vertices")
            faces = _triangles(idx, mode)
            key = (prim.material, material[1])
            if key not in mat_index:
                mat_index[key] = len(materials)
                materials.append(material[0])
            pos, nrm, tan = _apply(world, pos, nrm, tan)
            if np.linalg.det(world[:3, :3]) < 0:  # a mirroring node flips the front face's winding
                faces = faces[:, [0, 2, 1]]
            parts.append((pos, nrm, uv, tan, faces, mat_index[key], uv1))
    if skipped_modes:
        notes.append(f"{skipped_modes} primitive(s) of points or lines skipped")
    if skinned:
        notes.append("skinned: rendered in its bind pose (skinning is not applied)")
    if not parts:
        raise MeshError(f"{path}: no triangle primitives in its scene; expected a mesh with faces")
    return _join(path, "gltf", parts, materials, notes)


def _gltf_material(g: _Gltf, index: int | None, what: str) -> tuple[Material, int, int]:
    """(the material, the TEXCOORD set its normal map uses, the set of its unique-UV maps)."""
    if index is None:
        return Material("(default)"), 0, 0
    try:
        mat = g.doc.materials[index]
    except (IndexError, TypeError):
        raise MeshError(f"{g.path}: {what}: material {index} is not defined") from None
    name = mat.name or f"material{index}"
    ours = (mat.extras or {}).get(UNIQUE_EXTRAS) if isinstance(mat.extras, dict) else None
    if ours is not None:
        return _unique_material(g, name, index, ours, what)
    nt = mat.normalTexture
    if nt is None or nt.index is None:
        return Material(name, source_index=index), 0, 0
    path, data = g.image(nt.index, what + " normalTexture")
    scale = 1.0 if nt.scale is None else float(nt.scale)
    return Material(name, path, data, scale, source_index=index), int(nt.texCoord or 0), 0


#: the material extras key of a unique-UV file (tanspace rebake --unique-uv writes it)
UNIQUE_EXTRAS = "tanspace"
UNIQUE_KINDS = ("f9", "robust", "axis", "coverage")


def _unique_material(g: _Gltf, name: str, index: int, ours, what: str) -> tuple[Material, int, int]:
    """A unique-UV file's material: its original map (and UV set) as the material's own,
    its formula (9) maps beside it. (The material, the original map's TEXCOORD set.)"""
    where = f"{g.path}: {what}: material {name}'s {UNIQUE_EXTRAS} extras"
    if (
        not isinstance(ours, dict)
        or ours.get("format") != 1
        or not all(isinstance(ours.get(k), int) for k in UNIQUE_KINDS)
    ):
        raise MeshError(f"{where}: not the format `tanspace rebake --unique-uv` writes (format 1)")
    unique = {k: g.image(ours[k], f"{what} {UNIQUE_EXTRAS} {k}") for k in UNIQUE_KINDS}
    own_set = int(ours.get("texCoord", 1))
    original = ours.get("original")
    if original is None:
        return Material(name, unique=unique, source_index=index), 0, own_set
    if not isinstance(original, dict) or not isinstance(original.get("index"), int):
        raise MeshError(f"{where}: 'original' is not a texture reference")
    path, data = g.image(original["index"], f"{what} {UNIQUE_EXTRAS} original")
    scale = float(original.get("scale", 1.0))
    texcoord = int(original.get("texCoord", 0))
    return Material(name, path, data, scale, unique=unique, source_index=index), texcoord, own_set


# ---- shared ------------------------------------------------------------------------------------------


def _apply(m: np.ndarray, pos, nrm, tan):
    """Positions by the 4x4 ``m``, normals by its inverse transpose, tangents' xyz by
    its 3x3 (w times the sign of its determinant)."""
    if np.allclose(m, np.eye(4)):
        return pos, nrm, tan
    a = m[:3, :3]
    pos = pos @ a.T + m[:3, 3]
    if nrm is not None:
        nrm = nrm @ np.linalg.inv(a)  # (A^-T n) as rows
    if tan is not None:
        tan = np.concatenate([tan[:, :3] @ a.T, tan[:, 3:4] * np.sign(np.linalg.det(a))], axis=1)
    return pos, nrm, tan


def _join(path: Path, kind: str, parts, materials: list[Material], notes: list[str]) -> Mesh:
    pos, nrm, uv, tan, faces, fmat, uv1 = [], [], [], [], [], [], []
    base = 0
    have_normals = all(p[1] is not None for p in parts)
    have_tangents = all(p[3] is not None for p in parts)
    if not have_normals and any(p[1] is not None for p in parts):
        notes.append("some parts have no normals: normals computed for the whole mesh")
    if not have_tangents and any(p[3] is not None for p in parts):
        notes.append("some parts have no tangents: tangents computed from the UVs for the whole mesh")
    unique = [len(p) > 6 and p[6] is not None for p in parts]
    if any(unique) and not all(unique):
        raise MeshError(f"{path}: some primitives have unique-UV maps and some do not; expected all or none")
    for part in parts:
        p, n, t, tg, f, m = part[:6]
        pos.append(p)
        nrm.append(n)
        uv.append(t)
        tan.append(tg)
        faces.append(np.asarray(f, dtype=np.int64) + base)
        fmat.append(np.full(len(f), m, dtype=np.int64))
        if all(unique):
            uv1.append(part[6])
        base += len(p)
    return Mesh(
        path,
        kind,
        np.concatenate(pos),
        np.concatenate(nrm) if have_normals else None,
        np.concatenate(uv),
        np.concatenate(tan) if have_tangents else None,
        np.concatenate(faces),
        np.concatenate(fmat),
        materials,
        notes,
        uv1=np.concatenate(uv1) if uv1 else None,
    )
