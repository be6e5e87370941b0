"""Tangent frames of a mesh, per face corner, and the decode a MikkTSpace renderer does
at any point of a triangle: the frame a tangent-space map was baked against.

Normals: the file's, normalised; a file without them gets area-weighted face normals
summed over every vertex at the same position (smooth across UV seams). A baker given
such a file makes normals of its own (Blender: flat, unless the OBJ's smoothing groups
say otherwise), so a map baked against it means what its baker's normals meant.

Tangents: glTF's TANGENT is used as the file gives it (xyz as stored, w's sign the
handedness). Otherwise MikkTSpace (tanspace.mesh.mikktspace), fed each polygon's
corners: triangles and quads as they are, n-gons as the triangle fan the mesh is drawn
with (MikkTSpace takes 3 or 4 corners; Blender triangulates n-gons too). A corner that
several of an n-gon's triangles share takes the last one's tangent, as Blender writes
it; on a planar n-gon with affine UVs they agree whatever the triangulation, because
the corner weights of a vertex's triangles add up to the polygon's angle there.

The decode at a point of a triangle (barycentrics b), MikkTSpace's pixel rule as the
glTF 2.0 specification, Blender's Cycles and the reference's own shader have it: T and
N interpolated from the three corners and *not* normalised, the sign interpolated too
(as Cycles does; one value on any triangle MikkTSpace made whole), B = sign N x T per
pixel, and the tangent-space normal n_ts decoded as

    n_obj = normalize(n_ts.x T + n_ts.y B + n_ts.z N).

That is the truth of a render: what the map's baker meant. The unit normal a formula
(9) core takes is normalize(N).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tanspace.mesh.load import Mesh
from tanspace.mesh.mikktspace import mikktspace
from tanspace.model import rows

#: a triangle whose UV area is below this fraction of its UV edge lengths squared winds neither way
DEGENERATE_UV = 1e-9


@dataclass
class Frames:
    """Per face corner (the mesh's ``corners``): the normal, tangent and sign a
    MikkTSpace renderer interpolates; per triangle: its UV winding."""

    normals: np.ndarray  # float64 (C, 3), unit
    tangents: np.ndarray  # float64 (C, 3): MikkTSpace's (unit), or the file's as stored
    signs: np.ndarray  # float64 (C,), +1 or -1: B = sign N x T
    uv_winding: np.ndarray  # float64 (F,): sign of each triangle's UV area (+1, -1; 0 degenerate)
    normals_from_file: bool
    tangents_from_file: bool
    degenerate_uv: int  # triangles with zero UV area (MikkTSpace's group-with-any)
    degenerate: int  # triangles with two equal positions
    inherited: int  # corners whose tangent is not their own group's: copied from a neighbour, or the default


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = rows.norm(v)
    ok = n > 1e-300
    out = np.zeros_like(v)
    out[ok] = v[ok] / n[ok, None]
    return out, ok


def _groups(*columns: np.ndarray) -> np.ndarray:
    """A group id per row: rows equal in every column share one."""
    cols = [np.asarray(c, dtype=np.float64).reshape(len(c), -1) for c in columns]
    key = np.ascontiguousarray(np.concatenate(cols, axis=1))
    _, inv = np.unique(key.view(np.dtype((np.void, key.dtype.itemsize * key.shape[1]))), return_inverse=True)
    return inv.reshape(-1)


def _sum_groups(values: np.ndarray, group: np.ndarray) -> np.ndarray:
    out = np.zeros((group.max() + 1, values.shape[1]))
    np.add.at(out, group, values)
    return out[group]


def vertex_normals(mesh: Mesh) -> tuple[np.ndarray, bool]:
    """(unit normals (V, 3), from the file?)."""
    if mesh.normals is not None:
        n, ok = _unit(mesh.normals)
        if ok.all():
            return n, True
    p = mesh.positions
    f = mesh.faces
    fn = rows.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])  # twice the area, outwards for CCW
    acc = np.zeros_like(p)
    for k in range(3):
        np.add.at(acc, f[:, k], fn)
    acc = _sum_groups(acc, _groups(p))
    n, ok = _unit(acc)
    if mesh.normals is not None:  # only the file's zero-length normals replaced
        n_file, ok_file = _unit(mesh.normals)
        n = np.where(ok_file[:, None], n_file, n)
        ok |= ok_file
    n[~ok] = [0.0, 0.0, 1.0]
    return n, mesh.normals is not None


def uv_winding(mesh: Mesh) -> np.ndarray:
    """Sign of each triangle's signed UV area (+1 counter-clockwise in UV with v up,
    -1 mirrored, 0 degenerate): the per-triangle bit a rasteriser has for free."""
    uv = mesh.uv
    f = mesh.faces
    d1, d2 = uv[f[:, 1]] - uv[f[:, 0]], uv[f[:, 2]] - uv[f[:, 0]]
    r = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    scale = np.maximum((d1 * d1).sum(1), (d2 * d2).sum(1))
    return np.where(np.abs(r) > DEGENERATE_UV * scale, np.sign(r), 0.0)


def mikk_faces(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """The faces MikkTSpace is given, in polygon order: (their sizes (M,), 3 or 4; the mesh
    corner of each of their corners, face after face): triangles and quads as they are,
    an n-gon as the triangles of its fan."""
    poly = mesh.face_poly
    size = mesh.poly_size[poly]  # per triangle: its polygon's size
    fc = mesh.face_corner
    quad = size == 4
    first = fc[:, 1] == fc[:, 0] + 1  # a fan's first triangle
    emit = ~quad | first  # a quad is one face, given with its first triangle
    sizes = np.where(quad, 4, 3)[emit]
    rows4 = np.concatenate([fc, (fc[:, 0] + 3)[:, None]], axis=1)  # a quad's corners 0..3
    per = np.where(quad[emit][:, None], rows4[emit], np.concatenate([fc[emit], np.full((int(emit.sum()), 1), -1)], 1))
    src = per.ravel()
    return sizes, src[src >= 0]


def mesh_frames(mesh: Mesh) -> Frames:
    """Per-corner frames: the file's tangents when it has them, else MikkTSpace's."""
    vn, n_file = vertex_normals(mesh)
    normals = vn[mesh.corners]
    winding = uv_winding(mesh)
    if mesh.tangents is not None:
        tan = mesh.tangents[mesh.corners]
        signs = np.where(tan[:, 3] < 0, -1.0, 1.0)
        return Frames(
            normals, tan[:, :3].copy(), signs, winding, n_file, True, int(np.count_nonzero(winding == 0)), 0, 0
        )
    sizes, src = mikk_faces(mesh)
    vert = mesh.corners[src]
    ts = mikktspace(mesh.positions[vert], normals[src], mesh.uv[vert], sizes, vertex=vert)
    # a corner shared by several of an n-gon's triangles: the last one's, as Blender writes it
    last = len(src) - 1 - np.unique(src[::-1], return_index=True)[1]
    tangents = np.zeros((len(mesh.corners), 3))
    signs = np.ones(len(mesh.corners))
    own = np.zeros(len(mesh.corners), dtype=bool)
    tangents[src[last]] = ts.tangent[last]
    signs[src[last]] = ts.sign[last]
    own[src[last]] = ts.grouped[last]
    # the normals as MikkTSpace had them (float32): the decode interpolates the same vectors
    normals = normals.astype(np.float32).astype(np.float64)
    return Frames(normals, tangents, signs, winding, n_file, False, ts.group_with_any, ts.degenerate, int((~own).sum()))


def point_frames(
    mesh: Mesh, frames: Frames, face: np.ndarray, bary: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MikkTSpace's (T, B, N) at points of triangles ``face`` (M,) with barycentrics
    ``bary`` (M, 3): T and N interpolated, not normalised; B = sign N x T."""
    c = mesh.face_corner[face]
    w = [bary[:, k : k + 1] for k in range(3)]
    t = w[0] * frames.tangents[c[:, 0]] + w[1] * frames.tangents[c[:, 1]] + w[2] * frames.tangents[c[:, 2]]
    n = w[0] * frames.normals[c[:, 0]] + w[1] * frames.normals[c[:, 1]] + w[2] * frames.normals[c[:, 2]]
    sign = (w[0] * frames.signs[c[:, 0], None] + w[1] * frames.signs[c[:, 1], None]) + w[2] * frames.signs[
        c[:, 2], None
    ]
    return t, sign * rows.cross(n, t), n


def decode(t: np.ndarray, b: np.ndarray, n: np.ndarray, n_ts: np.ndarray) -> np.ndarray:
    """The object-space unit normal of tangent-space normals ``n_ts`` (M, 3) in the
    frames (T, B, N) of :func:`point_frames`: normalize(x T + y B + z N). Where that sum
    vanishes, normalize(N)."""
    v = n_ts[:, 0:1] * t + n_ts[:, 1:2] * b + n_ts[:, 2:3] * n
    out, ok = _unit(v)
    if not ok.all():
        out[~ok] = unit_normal(n[~ok])
    return out


def unit_normal(n: np.ndarray) -> np.ndarray:
    """normalize(N): the unit normal a formula (9) core is given ((0, 0, 1) where N vanishes)."""
    out, ok = _unit(n)
    out[~ok] = [0.0, 0.0, 1.0]
    return out
