"""How far tanspace's tangent frames before MikkTSpace (up to commit 0cd1e77) were from
MikkTSpace's, on the project's own meshes: the number the README's meshes page states.

The old frames, kept here only to be measured: per vertex, T the sum over the corners
of every vertex with the same position, normal and UV of the triangle's dP/du
projected onto the normal's plane and weighted by the *raw* corner angle; w =
sign((N x T) . sum of dP/dv); a vertex without a tangent inherited its neighbours'
with w = +1; and the decode made the frame orthonormal (N normalised, T by
Gram-Schmidt, B = w N x T) before n_obj = nx T + ny B + nz N.

Printed per mesh (the three render test meshes with their maps, the six rule meshes):
the share of face corners whose old tangent is more than 1 and more than 10 degrees
from MikkTSpace's, the largest, the share of corners whose sign differs; and for the
render meshes, the decoded normal at every texel centre of every triangle that covers
it (the mirrored halves each), old frame and decode against MikkTSpace's (median,
p99, share above 1 degree).
MikkTSpace here is tanspace.mesh.mikktspace, which tests/test_mikktspace.py holds to
Blender's calc_tangents corner by corner.

    python bench/legacy_frames.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from tanspace.exits import guarded
from tanspace.maps import load_normal_map_checked
from tanspace.mesh.frames import _groups, _sum_groups, _unit, decode, mesh_frames, point_frames, vertex_normals
from tanspace.mesh.load import Mesh, load_mesh
from tanspace.mesh.rebake import rasterize
from tanspace.mesh.rulemeshes import RULE_MESHES, write_rule_mesh
from tanspace.mesh.testmeshes import TEST_MESHES, write_test_mesh
from tanspace.model import rows


def _any_perpendicular(n: np.ndarray) -> np.ndarray:
    axis = np.where(np.abs(n[:, 0:1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    return _unit(rows.cross(n, axis))[0]


def old_vertex_frames(mesh: Mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(normals, tangents, w) per vertex, as tanspace computed them before MikkTSpace."""
    normals, _ = vertex_normals(mesh)
    p, uv, f = mesh.positions, mesh.uv, mesh.faces
    e1, e2 = p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]
    d1, d2 = uv[f[:, 1]] - uv[f[:, 0]], uv[f[:, 2]] - uv[f[:, 0]]
    r = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    scale = np.maximum((d1 * d1).sum(1), (d2 * d2).sum(1))
    good = np.abs(r) > 1e-9 * scale
    inv = np.where(good, 1.0 / np.where(good, r, 1.0), 0.0)[:, None]
    tf = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv
    bf = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    ang = np.empty(f.shape)
    for k in range(3):
        a, b = p[f[:, (k + 1) % 3]] - p[f[:, k]], p[f[:, (k + 2) % 3]] - p[f[:, k]]
        cos = rows.dot(a, b) / np.maximum(rows.norm(a) * rows.norm(b), 1e-300)
        ang[:, k] = np.arccos(np.clip(cos, -1.0, 1.0)) * good
    t_acc, b_acc = np.zeros_like(p), np.zeros_like(p)
    for k in range(3):
        v, n = f[:, k], normals[f[:, k]]
        np.add.at(t_acc, v, _unit(tf - n * rows.dot(tf, n)[:, None])[0] * ang[:, k : k + 1])
        np.add.at(b_acc, v, _unit(bf)[0] * ang[:, k : k + 1])
    weld = _groups(p, normals, uv)
    t_acc, b_acc = _sum_groups(t_acc, weld), _sum_groups(b_acc, weld)
    t, ok = _unit(t_acc - normals * rows.dot(t_acc, normals)[:, None])
    w = np.where(rows.dot(rows.cross(normals, t), b_acc) < 0, -1.0, 1.0)
    if not ok.all():  # inherited from the same position, then along edges, always w = +1
        pos_group = _groups(p)
        sums = np.zeros((pos_group.max() + 1, 3))
        np.add.at(sums, pos_group[ok], t[ok] * w[ok, None])
        cand = sums[pos_group]
        edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        edges = np.concatenate([edges, edges[:, ::-1]])
        for _ in range(64):
            miss = ~ok
            if not miss.any():
                break
            c, fine = _unit(cand[miss] - normals[miss] * rows.dot(cand[miss], normals[miss])[:, None])
            idx = np.flatnonzero(miss)[fine]
            t[idx], w[idx], ok[idx] = c[fine], 1.0, True
            src = edges[ok[edges[:, 0]] & ~ok[edges[:, 1]]]
            if not src.size:
                break
            cand = np.zeros_like(t)
            np.add.at(cand, src[:, 1], t[src[:, 0]] * w[src[:, 0], None])
        t[~ok] = _any_perpendicular(normals[~ok])
    return normals, t, w


def old_decode(mesh: Mesh, old, face: np.ndarray, bary: np.ndarray, n_ts: np.ndarray) -> np.ndarray:
    """The old decode: the orthonormalised frame at the point, n_obj = x T + y B + z N."""
    normals, tangents, w = old
    vi = mesh.faces[face]
    n = _unit(sum(bary[:, k : k + 1] * normals[vi[:, k]] for k in range(3)))[0]
    t = sum(bary[:, k : k + 1] * tangents[vi[:, k]] for k in range(3))
    t = _unit(t - n * rows.dot(t, n)[:, None])[0]
    hand = np.where(w[vi].sum(1) < 0, -1.0, 1.0)
    b = rows.cross(n, t) * hand[:, None]
    return t * n_ts[:, :1] + b * n_ts[:, 1:2] + n * n_ts[:, 2:]


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cos = rows.dot(a, b) / np.maximum(rows.norm(a) * rows.norm(b), 1e-300)
    return np.where((a == b).all(1), 0.0, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def main() -> int:
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        work = Path(tmp)
        paths = {name: write_test_mesh(name, work)["obj"] for name in TEST_MESHES}
        paths.update({name: write_rule_mesh(name, work) for name in RULE_MESHES})
        print("| mesh | corners | old T > 1 deg | old T > 10 deg | largest, deg | sign differs |")
        print("|---|---|---|---|---|---|")
        decoded = []
        for name, path in paths.items():
            mesh = load_mesh(path)
            new = mesh_frames(mesh)
            old = old_vertex_frames(mesh)
            t_old, w_old = old[1][mesh.corners], old[2][mesh.corners]
            err = _angle(t_old, new.tangents)
            print(
                f"| {name} | {len(mesh.corners):,} | {100 * (err > 1).mean():.2f}% | {100 * (err > 10).mean():.2f}% "
                f"| {err.max():.3g} | {100 * (w_old != new.signs).mean():.2f}% |"
            )
            if name in TEST_MESHES:
                cmap, _ = load_normal_map_checked(mesh.materials[0].map_path)
                h, w = cmap.shape[:2]
                parts = list(rasterize(mesh, np.arange(mesh.triangles), (h, w)))
                texel = np.concatenate([p[0] for p in parts])
                face = np.concatenate([p[1] for p in parts])
                bary = np.concatenate([p[2] for p in parts])
                n_ts = cmap[texel // w, texel % w]
                e = _angle(old_decode(mesh, old, face, bary, n_ts), decode(*point_frames(mesh, new, face, bary), n_ts))
                decoded.append((name, texel.size, np.median(e), np.percentile(e, 99), (e > 1).mean(), e.max()))
        print("\n| mesh | (texel, triangle) pairs | decoded normal: median deg | p99 deg | > 1 deg | largest |")
        print("|---|---|---|---|---|---|")
        for name, n, med, p99, over, worst in decoded:
            print(f"| {name} | {n:,} | {med:.3g} | {p99:.3g} | {100 * over:.2f}% | {worst:.3g} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("legacy_frames", main))
