"""Tangent frames of a mesh: per-vertex normals and tangents, and the orthonormal frame
at any point of a triangle.

Normals: the file's, normalised; a file without them gets area-weighted face normals
summed over every vertex at the same position (smooth across UV seams, as a user
expects of a mesh without normals).

Tangents, when the file has none (glTF's TANGENT is used as it is): per triangle, T
and B from the UV derivatives (dP/du, dP/dv, v up); at each corner, T projected onto
the vertex's tangent plane, normalised and weighted by the corner's angle; summed over
the corners of every vertex with the same position, normal and UV (so a file that
repeats such vertices gets one tangent, as MikkTSpace welds them); T normalised; the
handedness w = sign((N x T) . sum of B). This is MikkTSpace's accumulation without its
vertex splitting: MikkTSpace also splits a vertex whose triangles disagree in
handedness and treats planar quads as one face; here a vertex keeps one frame (its
triangles' sum), and quads are the two triangles trimesh makes. Where they differ,
the result differs from a MikkTSpace baker's frame, which is what a map baked with
MikkTSpace assumes. Triangles whose UV area is zero give no tangent (counted); a vertex
left without one inherits it from a vertex at the same position, else from its
neighbours along the edges, else takes any direction perpendicular to N.

At a point (barycentrics b): N = normalize(sum b_i n_i); T = sum b_i t_i made
perpendicular to N and normalised (Gram-Schmidt); B = w N x T, w the triangle's
handedness (the sign of its vertices' summed w). This frame is orthonormal, so the
TBN transform of L equals shading with n_obj = nx T + ny B + nz N: the truth here.
(MikkTSpace decodes with the unnormalised interpolated vectors; the two agree to first
order where the vertex frames vary slowly.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tanspace.mesh.load import Mesh
from tanspace.model import rows

#: a triangle whose UV area is below this fraction of its UV edge lengths squared has no tangent
DEGENERATE_UV = 1e-9


@dataclass
class Frames:
    """Per-vertex unit normals and tangents with handedness, and what it took."""

    normals: np.ndarray  # float64 (V, 3)
    tangents: np.ndarray  # float64 (V, 3), unit, perpendicular to the normals
    handedness: np.ndarray  # float64 (V,), +1 or -1
    uv_winding: np.ndarray  # float64 (F,): sign of each triangle's UV area (+1, -1; 0 degenerate)
    normals_from_file: bool
    tangents_from_file: bool
    degenerate_uv: int  # triangles with zero UV area
    inherited: int  # vertices whose tangent came from a neighbour


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = rows.norm(v)
    ok = n > 1e-300
    out = np.zeros_like(v)
    out[ok] = v[ok] / n[ok, None]
    return out, ok


def any_perpendicular(n: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to each unit row of ``n``."""
    axis = np.where(np.abs(n[:, 0:1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    return _unit(rows.cross(n, axis))[0]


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


def mesh_frames(mesh: Mesh) -> Frames:
    """Per-vertex frames (the file's tangents when it has them, else from the UVs)."""
    normals, n_file = vertex_normals(mesh)
    winding = uv_winding(mesh)
    degenerate = int(np.count_nonzero(winding == 0))
    if mesh.tangents is not None:
        t = mesh.tangents[:, :3] - normals * rows.dot(mesh.tangents[:, :3], normals)[:, None]
        t, ok = _unit(t)
        t[~ok] = any_perpendicular(normals[~ok])
        w = np.where(mesh.tangents[:, 3] < 0, -1.0, 1.0)
        return Frames(normals, t, w, winding, n_file, True, degenerate, int(np.count_nonzero(~ok)))
    t, w, inherited = _uv_tangents(mesh, normals, winding)
    return Frames(normals, t, w, winding, n_file, False, degenerate, inherited)


def _corner_angles(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    out = np.empty(f.shape)
    for k in range(3):
        a, b = p[f[:, (k + 1) % 3]] - p[f[:, k]], p[f[:, (k + 2) % 3]] - p[f[:, k]]
        cos = rows.dot(a, b) / np.maximum(rows.norm(a) * rows.norm(b), 1e-300)
        out[:, k] = np.arccos(np.clip(cos, -1.0, 1.0))
    return out


def _uv_tangents(mesh: Mesh, normals: np.ndarray, winding: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    p, uv, f = mesh.positions, mesh.uv, mesh.faces
    e1, e2 = p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]
    d1, d2 = uv[f[:, 1]] - uv[f[:, 0]], uv[f[:, 2]] - uv[f[:, 0]]
    r = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    good = winding != 0
    inv = np.where(good, 1.0 / np.where(good, r, 1.0), 0.0)[:, None]
    tf = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv  # dP/du
    bf = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv  # dP/dv
    ang = _corner_angles(p, f) * good[:, None]
    t_acc = np.zeros_like(p)
    b_acc = np.zeros_like(p)
    for k in range(3):
        v = f[:, k]
        n = normals[v]
        tk = tf - n * rows.dot(tf, n)[:, None]
        tk = _unit(tk)[0] * ang[:, k : k + 1]
        np.add.at(t_acc, v, tk)
        np.add.at(b_acc, v, _unit(bf)[0] * ang[:, k : k + 1])
    weld = _groups(p, normals, uv)  # MikkTSpace's weld: same position, normal and UV
    t_acc, b_acc = _sum_groups(t_acc, weld), _sum_groups(b_acc, weld)
    t = t_acc - normals * rows.dot(t_acc, normals)[:, None]
    t, ok = _unit(t)
    w = np.where(rows.dot(rows.cross(normals, t), b_acc) < 0, -1.0, 1.0)
    inherited = int(np.count_nonzero(~ok))
    if not ok.all():
        t, w, ok = _inherit(mesh, normals, t, w, ok)
        t[~ok] = any_perpendicular(normals[~ok])
    return t, w, inherited


def _inherit(mesh: Mesh, normals: np.ndarray, t: np.ndarray, w: np.ndarray, ok: np.ndarray):
    """Vertices without a tangent take one from a vertex at the same position, then
    from their neighbours along edges (repeated while any is gained), projected onto
    their own tangent plane."""
    t, w, ok = t.copy(), w.copy(), ok.copy()
    pos_group = _groups(mesh.positions)
    sums = np.zeros((pos_group.max() + 1, 3))
    np.add.at(sums, pos_group[ok], t[ok] * w[ok, None])
    cand = sums[pos_group]
    f = mesh.faces
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    edges = np.concatenate([edges, edges[:, ::-1]])
    for _ in range(64):
        miss = ~ok
        if not miss.any():
            break
        c = cand[miss] - normals[miss] * rows.dot(cand[miss], normals[miss])[:, None]
        c, good = _unit(c)
        idx = np.flatnonzero(miss)[good]
        if idx.size:
            hand = np.where(rows.dot(cand[idx], c[good]) < 0, -1.0, 1.0)
            t[idx], w[idx], ok[idx] = c[good] * hand[:, None], hand, True
        # next: the neighbours' tangents
        src = edges[ok[edges[:, 0]] & ~ok[edges[:, 1]]]
        if not src.size:
            break
        cand = np.zeros_like(t)
        np.add.at(cand, src[:, 1], t[src[:, 0]] * w[src[:, 0], None])
    return t, w, ok


def point_frames(
    frames: Frames, faces: np.ndarray, face: np.ndarray, bary: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The orthonormal (T, B, N) at points of triangles ``face`` (M,) with
    barycentrics ``bary`` (M, 3)."""
    vi = faces[face]
    n = sum(bary[:, k : k + 1] * frames.normals[vi[:, k]] for k in range(3))
    n, ok = _unit(n)
    if not ok.all():  # opposite normals cancelled: fall back to the first vertex's
        n[~ok] = frames.normals[vi[~ok, 0]]
    t = sum(bary[:, k : k + 1] * frames.tangents[vi[:, k]] for k in range(3))
    hand = np.where(frames.handedness[vi].sum(1) < 0, -1.0, 1.0)
    t = t - n * rows.dot(t, n)[:, None]
    t, ok = _unit(t)
    if not ok.all():
        t[~ok] = any_perpendicular(n[~ok])
    b = rows.cross(n, t) * hand[:, None]
    return t, b, n
