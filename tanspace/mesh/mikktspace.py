"""MikkTSpace tangents in NumPy: the per-corner tangent and bitangent sign that Blender,
Substance, xNormal, Unity, Unreal and glTF 2.0 (for files without TANGENT) bake and
render normal maps against.

Written from the algorithm's description (M. Mikkelsen, "Simulation of wrinkled
surfaces revisited", 2008) and the behaviour of the reference implementation as
Blender 5.0 ships it (``intern/mikktspace``, its 2022 C++ rewrite, which always uses
the default angular threshold of 180 degrees and so never splits a group into
subgroups). Every step computes in float32 in the order the reference does, so the
decisions on exact zeros and ties (the weld, degenerate triangles, the UV
orientation, the quad diagonal) come out as Blender's.

Input: faces of 3 or 4 corners (callers triangulate n-gons, as Blender does), each
corner with its position, unit normal and UV (v up). Per corner out: a unit tangent
and the bitangent sign (B = sign N x T).

1. Quads are split along their shorter UV diagonal (ties: the shorter 3D diagonal,
   then 0-2).
2. Corners equal in position, normal *and* UV (float32, exactly) are welded: one
   vertex.
3. A triangle with two equal positions is *degenerate*: it takes no part below; its
   corners copy the tangent of the first good triangle's corner at the same welded
   vertex (or keep the default below); a quad's good triangle gives its degenerate
   twin's fourth corner the space of its corner at the same position.
4. Per good triangle: the tangent dP/du from the UV derivatives (eq. 18), normalised,
   and its orientation: the sign of its UV area. A triangle with zero UV area (or
   with dP/du or dP/dv zero) is *group-with-any*: it adds nothing and takes the
   orientation of the first group that reaches it. A quad's two triangles are
   forced to one orientation (the larger UV area's, unless the other is
   group-with-any).
5. Triangles are neighbours across an edge whose two welded vertices they share, in
   opposite directions (a non-manifold edge pairs its k-th use in one direction with
   its k-th in the other, in triangle order).
6. The corners at one welded vertex form *groups*: the fans of triangles connected
   across such edges that agree in orientation. A mirror seam, where the UV
   orientation flips across welded vertices, splits its vertices into two groups,
   one a side; corners at one vertex but with no edge between them are separate
   groups.
7. A group's tangent is the sum over its corners of the triangle's tangent projected
   onto the corner's normal plane, weighted by the corner's angle *between its two
   edges projected onto that plane* (an approximate acos, as the reference's),
   normalised; its sign is +1 for an orientation-preserving group, else -1.
8. A corner gets its group's tangent and sign (a quad corner on the split diagonal
   has two groups: the average of their tangents where they differ). A corner with
   no group (a group-with-any triangle no group reached, a degenerate triangle with
   no good neighbour) keeps the default: T = (1, 0, 0), sign -1.

Steps 1-5 and 7-8 are whole-array operations; the groups of step 6 are the connected
components of a graph of corners (union-find by pointer jumping). Group-with-any
triangles make the result depend on the order groups are made in (the reference's
one order dependency), so the fans they touch are built one corner at a time in
that order, in Python: only those fans, a few corners on a real mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

F32 = np.float32
FLT_MIN = np.finfo(np.float32).tiny  # the reference's zero test: |x| > FLT_MIN


@dataclass
class TangentSpace:
    """MikkTSpace's result per face corner (in the order the corners were given)."""

    tangent: np.ndarray  # float32 (C, 3), unit (the default (1, 0, 0) where no group reached a corner)
    sign: np.ndarray  # float32 (C,), +1 or -1: B = sign N x T
    grouped: np.ndarray  # bool (C,): the corner got its tangent from a group of its own
    degenerate: int  # triangles with two equal positions
    group_with_any: int  # triangles with zero UV area (or zero dP/du, dP/dv)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]) + a[..., 2] * b[..., 2]


def _normalize(v: np.ndarray) -> np.ndarray:
    """float3::normalize: v / |v| as v * (1 / |v|), a zero vector left as it is."""
    length = np.sqrt(_dot(v, v))
    with np.errstate(divide="ignore"):
        inv = np.where(length != 0, F32(1.0) / length, F32(1.0)).astype(F32)
    return v * inv[..., None]


def _project(n: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v projected onto the plane with unit normal n, normalised."""
    return _normalize(v - n * _dot(n, v)[..., None])


def fast_acos(x: np.ndarray) -> np.ndarray:
    """The reference's acos (Cycles' fast_acosf: at most 4.5e-5 rad off), in float32."""
    x = np.asarray(x, dtype=F32)
    f = np.abs(x)
    one = F32(1.0)
    m = np.where(f < one, one - (one - f), one).astype(F32)
    poly = F32(1.5707963267) + m * (F32(-0.213300989) + m * (F32(0.077980478) + m * F32(-0.02164095)))
    a = np.sqrt(one - m) * poly
    return np.where(x < 0, F32(3.1415926535897932) - a, a).astype(F32)


def _components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A label per node 0..n-1: the smallest node of its connected component (edges a-b)."""
    parent = np.arange(n, dtype=np.int64)
    while True:
        pa, pb = parent[a], parent[b]
        diff = pa != pb
        if not diff.any():
            return parent
        np.minimum.at(parent, np.maximum(pa, pb)[diff], np.minimum(pa, pb)[diff])
        while True:  # pointer jumping: every node points at its root
            up = parent[parent]
            if np.array_equal(up, parent):
                break
            parent = up


def _split_quads(pos: np.ndarray, uv: np.ndarray, start: np.ndarray, size: np.ndarray):
    """(face (T,), corners (T, 3) as global corner indices, corner-in-face (T, 3)) of the
    triangles, in the reference's order: a face's triangles together, in face order."""
    tri = size == 3
    quad = size == 4
    c0 = start[quad]

    def d2(arr, i, j):
        d = arr[c0 + j] - arr[c0 + i]
        out = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        return out + d[:, 2] * d[:, 2] if d.shape[1] == 3 else out + F32(0.0) * F32(0.0)

    uv02, uv13 = d2(uv, 0, 2), d2(uv, 1, 3)
    p02, p13 = d2(pos, 0, 2), d2(pos, 1, 3)
    diag02 = np.where(uv02 != uv13, uv02 < uv13, ~(p13 < p02))
    local_a = np.where(diag02[:, None], [[0, 1, 2]], [[0, 1, 3]])
    local_b = np.where(diag02[:, None], [[0, 2, 3]], [[1, 2, 3]])
    n_tri = size.size + int(quad.sum())
    per_face = np.where(quad, 2, 1)
    first = np.cumsum(per_face) - per_face  # the face's first triangle
    face = np.repeat(np.arange(size.size), per_face)
    local = np.zeros((n_tri, 3), dtype=np.int64)
    local[first[tri]] = [0, 1, 2]
    local[first[quad]] = local_a
    local[first[quad] + 1] = local_b
    return face, start[face][:, None] + local, local


def mikktspace(
    positions: np.ndarray,
    normals: np.ndarray,
    uvs: np.ndarray,
    face_sizes: np.ndarray,
    vertex: np.ndarray | None = None,
) -> TangentSpace:
    """MikkTSpace (see the module docstring) of faces of ``face_sizes`` (F,) corners (3 or
    4 each), whose corners' positions (C, 3), unit normals (C, 3) and UVs (C, 2, v up)
    are given face after face, C = sum of the sizes. ``vertex`` (C,), optional: an id per
    corner, equal only where the corners' three values are (a mesh's vertex index): the
    weld then compares vertices, not corners."""
    size = np.asarray(face_sizes, dtype=np.int64)
    if size.size and not np.isin(size, (3, 4)).all():
        raise ValueError("mikktspace: faces must have 3 or 4 corners (triangulate n-gons first)")
    pos = np.ascontiguousarray(positions, dtype=F32)
    nrm = np.ascontiguousarray(normals, dtype=F32)
    uv = np.ascontiguousarray(uvs, dtype=F32)
    n_corner = int(size.sum())
    if not (len(pos) == len(nrm) == len(uv) == n_corner):
        raise ValueError(f"mikktspace: {n_corner} corners in the faces, {len(pos)} positions, {len(uv)} UVs")
    tangent = np.tile(np.array([1.0, 0.0, 0.0], dtype=F32), (n_corner, 1))
    orient_out = np.zeros(n_corner, dtype=bool)
    grouped = np.zeros(n_corner, dtype=bool)
    if n_corner == 0:
        return TangentSpace(tangent, np.full(0, -1.0, F32), grouped, 0, 0)
    start = np.cumsum(size) - size
    face, corner, local = _split_quads(pos, uv, start, size)
    n_all = len(face)

    # 2. the weld: equal position, normal and UV (+0.0 makes -0.0 and 0.0 one key)
    rep, back = np.arange(n_corner), None
    if vertex is not None:
        _, rep, back = np.unique(np.asarray(vertex), return_index=True, return_inverse=True)
    key = np.concatenate([pos[rep] + F32(0.0), nrm[rep] + F32(0.0), uv[rep] + F32(0.0)], axis=1)
    key = np.ascontiguousarray(key).view(np.dtype((np.void, key.itemsize * key.shape[1]))).ravel()
    _, weld = np.unique(key, return_inverse=True)
    weld = weld.reshape(-1) if back is None else weld.reshape(-1)[back.reshape(-1)]
    vert = weld[corner]  # (T, 3) welded vertex per triangle corner

    # 3. degenerate triangles (two equal positions), and quads with one of them
    p = pos[corner]  # (T, 3, 3)
    same = lambda i, j: (p[:, i] == p[:, j]).all(1)  # noqa: E731
    degen = same(0, 1) | same(0, 2) | same(1, 2)
    twin = np.zeros(n_all, dtype=bool)
    pair = np.flatnonzero(face[1:] == face[:-1])  # t with t + 1 of the same quad
    one_bad = degen[pair] != degen[pair + 1]
    twin[pair[one_bad]] = twin[pair[one_bad] + 1] = True
    good = np.flatnonzero(~degen)  # the stable partition: good triangles in order
    n_good = good.size

    if n_good:
        g_face, g_corner, g_vert = face[good], corner[good], vert[good]
        # 4. per-triangle tangent and orientation (float32, the reference's order of operations)
        v1, v2, v3 = (pos[g_corner[:, k]] for k in range(3))
        t1, t2, t3 = (uv[g_corner[:, k]] for k in range(3))
        t21x, t21y = t2[:, 0] - t1[:, 0], t2[:, 1] - t1[:, 1]
        t31x, t31y = t3[:, 0] - t1[:, 0], t3[:, 1] - t1[:, 1]
        d1, d2 = v2 - v1, v3 - v1
        area = t21x * t31y - t21y * t31x
        v_os = t31y[:, None] * d1 - t21y[:, None] * d2
        v_ot = (-t31x)[:, None] * d1 + t21x[:, None] * d2
        orient = area > 0
        area_ok = np.abs(area) > FLT_MIN
        len_os2, len_ot2 = _dot(v_os, v_os), _dot(v_ot, v_ot)
        os_ok = np.abs(len_os2) > FLT_MIN
        scale = np.where(orient, F32(1.0), F32(-1.0)) / np.sqrt(np.where(os_ok, len_os2, F32(1.0)))
        tri_t = np.where((area_ok & os_ok)[:, None], v_os * scale.astype(F32)[:, None], F32(0.0)).astype(F32)
        gwa = ~(area_ok & os_ok & (np.abs(len_ot2) > FLT_MIN))
        # a quad's two triangles take one orientation
        q = np.flatnonzero(g_face[1:] == g_face[:-1])
        q = q[orient[q] != orient[q + 1]]
        first_wins = gwa[q + 1] | (np.abs(area[q]) >= np.abs(area[q + 1]))
        orient[np.where(first_wins, q + 1, q)] = orient[np.where(first_wins, q, q + 1)]

        # 5. neighbours: the k-th use of an edge one way meets its k-th use the other way.
        # Half-edge h = 3 t + i runs from corner i to corner i + 1; sorted (stably) by its
        # edge and direction, an edge's reverse uses come first, then its forward ones.
        n_half = 3 * n_good
        a_v, b_v = g_vert.ravel(), np.roll(g_vert, -1, axis=1).ravel()
        n_w = int(weld.max()) + 1
        code = (np.minimum(a_v, b_v) * n_w + np.maximum(a_v, b_v)) * 2 + (a_v < b_v)
        order = np.argsort(code, kind="stable")
        cs = code[order]
        idx = np.arange(n_half)
        new_edge = np.ones(n_half, dtype=bool)
        new_edge[1:] = (cs[1:] >> 1) != (cs[:-1] >> 1)
        new_run = np.ones(n_half, dtype=bool)
        new_run[1:] = cs[1:] != cs[:-1]
        edge_start = np.maximum.accumulate(np.where(new_edge, idx, 0))
        run_start = np.maximum.accumulate(np.where(new_run, idx, 0))
        rank = idx - run_start
        fw = (cs & 1).astype(bool)
        pairs = np.flatnonzero(fw & (rank < run_start - edge_start))  # a forward use with a reverse partner
        other = edge_start[pairs] + rank[pairs]
        partner = np.full(n_half, -1, dtype=np.int64)  # the half-edge across each one
        partner[order[pairs]] = order[other]
        partner[order[other]] = order[pairs]
        neighbor = np.where(partner >= 0, partner // 3, -1).reshape(n_good, 3)

        # 6. groups: corner (t, i) meets, across its edge i, the corner of the partner half-edge
        # (t', j) that is at the same vertex: (t', j + 1) (the other links are the same ones
        # seen from their other end)
        la = np.flatnonzero(partner >= 0)
        p = partner[la]
        lb = p - p % 3 + (p % 3 + 1) % 3
        gwa_c = np.repeat(gwa, 3)
        orient_c = np.repeat(orient, 3)
        fan = _components(3 * n_good, la, lb)  # ignoring orientation: a vertex's whole fans
        group = np.full(3 * n_good, -1, dtype=np.int64)
        touched = np.zeros(3 * n_good, dtype=bool)
        if gwa.any():
            touched = np.isin(fan, np.unique(fan[gwa_c]))
        plain = ~gwa_c[la] & ~gwa_c[lb] & (orient_c[la] == orient_c[lb])
        comp = _components(3 * n_good, la[plain], lb[plain])
        free = ~gwa_c & ~touched
        group[free] = comp[free]
        if touched.any():
            _groups_in_order(np.flatnonzero(touched), group, orient, gwa, g_vert, neighbor)
        group = group.reshape(n_good, 3)

        # 7. group tangents: angle-weighted sums of the projected triangle tangents
        gp = pos[g_corner]  # (T, 3, 3)
        gn = nrm[g_corner]
        contrib_ok = (group >= 0) & ~gwa[:, None]
        acc = np.zeros((3 * n_good, 3), dtype=F32)
        ts, cs = np.nonzero(contrib_ok)
        if ts.size:
            n_i = gn[ts, cs]
            p_i = gp[ts, cs]
            e1 = _project(n_i, gp[ts, (cs + 1) % 3] - p_i)
            e2 = _project(n_i, gp[ts, (cs + 2) % 3] - p_i)
            angle = fast_acos(np.clip(_dot(e1, e2), F32(-1.0), F32(1.0)))
            w = _project(n_i, tri_t[ts]) * angle[:, None]
            np.add.at(acc, group[ts, cs], w)  # in triangle, then corner order: the reference's sums
        group_t = _normalize(acc)

        # 8. each corner its group's tangent; a quad's diagonal corners may have two
        tc, ic = np.nonzero(group >= 0)
        slot = g_corner[tc, ic]
        gid = group[tc, ic]
        first = np.ones(slot.size, dtype=bool)
        o = np.argsort(slot, kind="stable")
        slot_s, gid_s = slot[o], gid[o]
        first[1:] = slot_s[1:] != slot_s[:-1]
        one = slot_s[first]
        tangent[one] = group_t[gid_s[first]]
        orient_out[one] = orient_c[gid_s[first]]
        grouped[one] = True
        second = np.flatnonzero(~first)
        if second.size:
            a_t, b_t = tangent[slot_s[second]], group_t[gid_s[second]]
            differ = ~(a_t == b_t).all(1)
            tangent[slot_s[second[differ]]] = _normalize(a_t[differ] + b_t[differ])
            orient_out[slot_s[second]] = orient_c[gid_s[second]]

        # 3 (after): degenerate triangles copy from the first good corner at their vertex
        bad = np.flatnonzero(degen & ~twin)
        if bad.size:
            gv = g_vert.ravel()
            uniq, first_at = np.unique(gv, return_index=True)  # the first good (t, i) per vertex
            src_slot = g_corner.ravel()[first_at]
            dv = vert[bad].ravel()
            at = np.searchsorted(uniq, dv)
            found = (at < uniq.size) & (uniq[np.minimum(at, uniq.size - 1)] == dv)
            dst = corner[bad].ravel()[found]
            src = src_slot[at[found]]
            tangent[dst], orient_out[dst], grouped[dst] = tangent[src], orient_out[src], grouped[src]
        for t in good[twin[good]]:  # a quad's good triangle fills its degenerate twin's corner
            have = set(local[t].tolist())
            missing = next((k for k in (1, 2, 3) if k not in have), 0)
            base = start[face[t]]
            for k in local[t]:
                if (pos[base + k] == pos[base + missing]).all():
                    dst, src = base + missing, base + k
                    tangent[dst], orient_out[dst], grouped[dst] = tangent[src], orient_out[src], grouped[src]
                    break
        n_gwa = int(gwa.sum())
    else:
        n_gwa = 0
    sign = np.where(orient_out, F32(1.0), F32(-1.0))
    return TangentSpace(tangent, sign, grouped, int(degen.sum()), n_gwa)


def _groups_in_order(
    corners: np.ndarray,
    group: np.ndarray,
    orient: np.ndarray,
    gwa: np.ndarray,
    vert: np.ndarray,
    neighbor: np.ndarray,
) -> None:
    """The reference's group building, one corner at a time in its order, over the fans
    that hold group-with-any triangles (``corners``, flat t * 3 + i, ascending):
    ``group`` and ``orient`` updated in place. A group is labelled by its first corner."""
    for c in corners.tolist():
        t, i = divmod(c, 3)
        if gwa[t] or group[c] >= 0:
            continue
        group[c] = c
        g_orient = bool(orient[t])
        rep = vert[t, i]
        stack = [neighbor[t, i], neighbor[t, (i + 2) % 3]]
        while stack:
            u = int(stack.pop())
            if u < 0:
                continue
            j = int(np.flatnonzero(vert[u] == rep)[0])
            cu = 3 * u + j
            if group[cu] >= 0:
                continue
            if gwa[u] and (group[3 * u : 3 * u + 3] < 0).all():
                orient[u] = g_orient  # the first group to reach it sets its orientation
            if bool(orient[u]) != g_orient:
                continue
            group[cu] = c
            stack.extend((neighbor[u, j], neighbor[u, (j + 2) % 3]))
