"""Meshes built to exercise every rule of MikkTSpace (tanspace.mesh.mikktspace), for the
comparison with Blender's ``calc_tangents()`` (tests/test_mikktspace.py) and
``tanspace frames``. Generated, nothing downloaded; each has smooth normals of its
own (``vn``), not the faces':

* ``mirror_seam``: a bumpy sheet mirrored across x = 0 whose seam vertices are
  shared (one vertex, one UV, one normal): the UV orientation flips across them, so
  MikkTSpace splits each seam vertex in two, one group a side.
* ``irregular``: a jittered, randomly split sphere cap with tilted normals and curved
  UVs: corner angles projected onto the normal's plane differ from the raw ones.
* ``welds``: a bow tie (two fans that share a vertex, its position, normal and UV, but
  no edge: two groups), and a strip whose shared edges use distinct vertices with
  equal values (welded: one group) beside one with a UV seam (not welded).
* ``degenerate``: triangles with zero UV area (collinear UVs reached from good
  neighbours across a welded edge; all UVs equal on a triangle no group reaches);
  triangles with two equal positions, beside good ones and alone; a quad with one
  such triangle, a quad with two; a triangle with zero 3D area but distinct positions.
* ``quads``: non-planar quads with warped UVs: split along either UV diagonal, ties
  broken by the 3D diagonals, and quads whose two triangles disagree in UV
  orientation.
* ``ngons``: convex planar pentagons, hexagons and octagons with affine UVs beside
  triangles and quads, on a sheet with tilted normals (Blender triangulates n-gons
  its own way: on a planar n-gon with affine UVs the result does not depend on it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tanspace.keyed import by_name
from tanspace.mesh.load import Material, Mesh, fan_triangles
from tanspace.mesh.write import write_obj


def poly_mesh(name: str, pos, nrm, uv, polys: list[list[int]]) -> Mesh:
    """A one-material Mesh of polygons (lists of vertex indices, any size >= 3)."""
    nrm = np.asarray(nrm, dtype=np.float64)
    nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    corners = np.array([i for p in polys for i in p], dtype=np.int64)
    size = np.array([len(p) for p in polys], dtype=np.int64)
    faces, face_corner, _ = fan_triangles(corners, size)
    return Mesh(
        Path(f"{name}.generated"),
        "generated",
        np.asarray(pos, dtype=np.float64),
        nrm,
        np.asarray(uv, dtype=np.float64),
        None,
        faces,
        np.zeros(len(faces), dtype=np.int64),
        [Material(f"{name}_mat")],
        corners=corners,
        poly_size=size,
        face_corner=face_corner,
    )


def _grid(nx: int, ny: int, start: int = 0, flip=lambda r, c: False) -> list[list[int]]:
    """Two counter-clockwise triangles per cell of an (nx + 1) x (ny + 1) vertex grid
    (row-major in y), the cell's diagonal flipped where ``flip(row, col)``."""
    out = []
    for r in range(ny):
        for c in range(nx):
            a = start + r * (nx + 1) + c
            b, d = a + 1, a + nx + 1
            e = d + 1
            out += [[a, b, e], [a, e, d]] if flip(r, c) else [[a, b, d], [b, e, d]]
    return out


def _sheet_normals(hx: np.ndarray, hy: np.ndarray) -> np.ndarray:
    return np.stack([-hx, -hy, np.ones_like(hx)], axis=1)


def mirror_seam() -> Mesh:
    half = np.array([0.0, 0.11, 0.27, 0.46, 0.7, 1.0])
    xs = np.concatenate([-half[::-1], half[1:]])  # x = 0 once: the seam's vertices are shared
    ys = np.linspace(-1.0, 1.0, 7)
    yy, xx = np.meshgrid(ys, xs, indexing="ij")
    x, y = xx.ravel(), yy.ravel()
    h = 0.25 * np.cos(1.3 * x) * (1 + 0.3 * y) + 0.1 * y * y  # even in x: the normals mirror too
    hx = -0.25 * 1.3 * np.sin(1.3 * x) * (1 + 0.3 * y)
    hy = 0.25 * np.cos(1.3 * x) * 0.3 + 0.2 * y
    uv = np.stack([0.1 + 0.8 * np.abs(x), 0.5 + 0.4 * y + 0.05 * x * x], axis=1)  # u(-x) = u(x): shared UVs
    polys = _grid(len(xs) - 1, len(ys) - 1, flip=lambda r, c: (r + c) % 3 == 0)
    return poly_mesh("mirror_seam", np.stack([x, y, h], 1), _sheet_normals(hx, hy), uv, polys)


def irregular(n: int = 9, seed: int = 5) -> Mesh:
    rng = np.random.default_rng(seed)
    g = np.linspace(-0.6, 0.6, n + 1)
    yy, xx = np.meshgrid(g, g, indexing="ij")
    jitter = rng.uniform(-0.3, 0.3, size=(2, *xx.shape)) * (g[1] - g[0])
    x, y = (xx + jitter[0]).ravel(), (yy + jitter[1]).ravel()
    pos = np.stack([x, y, np.sqrt(1.0 - x * x - y * y)], axis=1)
    uv = np.stack([0.5 + 0.4 * x + 0.15 * y * y, 0.5 + 0.4 * y + 0.1 * x * y], axis=1)
    flips = rng.random((n, n)) < 0.5
    polys = _grid(n, n, flip=lambda r, c: bool(flips[r, c]))
    # normals tilted from the sphere's by a smooth field (up to about 30 degrees), as a
    # low-poly mesh's authored or baked-down normals are: far from the faces' own
    tilt = 0.6 * np.stack([np.sin(4 * y), np.cos(3 * x), 0 * x], axis=1)
    return poly_mesh("irregular", pos, pos + tilt, uv, polys)


def welds() -> Mesh:
    pos, nrm, uv, polys = [], [], [], []

    def add(p, n, t) -> int:
        pos.append(p)
        nrm.append(n)
        uv.append(t)
        return len(pos) - 1

    up = (0.1, 0.2, 1.0)
    # a bow tie: two fans around one vertex, no edge between them; UV gradients differ
    c = add((0.0, 0.0, 0.0), up, (0.5, 0.5))
    left = [add((-1.0, y, 0.1 * y), (0.3 * y, 0.1, 1.0), (0.5 - 0.3, 0.5 + 0.2 * y)) for y in (-0.6, 0.0, 0.6)]
    right = [add((1.0, y, -0.1 * y), (-0.2, 0.3 * y, 1.0), (0.5 + 0.1 * y, 0.5 - 0.3)) for y in (0.6, 0.0, -0.6)]
    polys += [[c, left[1], left[0]], [c, left[2], left[1]], [c, right[1], right[0]], [c, right[2], right[1]]]
    # a strip whose shared edges use distinct vertices with equal values (MikkTSpace welds them)
    xs = np.linspace(2.0, 4.0, 5)
    for k in range(4):
        x0, x1 = xs[k], xs[k + 1]
        quad = []
        for x, y in ((x0, -0.5), (x1, -0.5), (x1, 0.5), (x0, 0.5)):
            quad.append(add((x, y, 0.1 * np.sin(2 * x) * y), (0.1 * np.cos(x), 0.2 * y, 1.0), (0.2 * x, 0.5 + y * 0.3)))
        polys += [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]]
    # and one beside it with a UV seam at its middle edge: not welded there
    for k, du in ((0, 0.0), (1, 0.25)):
        x0, x1 = 5.0 + k, 6.0 + k
        quad = []
        for x, y in ((x0, -0.5), (x1, -0.5), (x1, 0.5), (x0, 0.5)):
            quad.append(add((x, y, 0.05 * x * y), (0.05 * y, -0.1, 1.0), (0.1 * x + du, 0.5 + 0.4 * y)))
        polys += [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]]
    return poly_mesh("welds", pos, nrm, uv, polys)


def degenerate() -> Mesh:
    nx, ny = 6, 3
    xs, ys = np.linspace(0.0, 3.0, nx + 1), np.linspace(0.0, 1.5, ny + 1)
    yy, xx = np.meshgrid(ys, xs, indexing="ij")
    x, y = xx.ravel(), yy.ravel()
    pos = list(np.stack([x, y, 0.2 * np.sin(x) * np.cos(y)], 1))
    nrm = list(_sheet_normals(-0.2 * np.cos(x) * np.cos(y), 0.2 * np.sin(x) * np.sin(y)))
    uv = list(np.stack([0.125 + 0.125 * x, 0.125 + 0.25 * y], 1))  # dyadic: midpoints are exact
    polys = _grid(nx, ny)
    # zero UV area, two corners welded to a good neighbour's edge: the third corner's UV
    # on the midpoint of theirs (collinear UVs), its own vertex
    for k in (2 * 10, 2 * 8 + 1):  # cells (1, 4) and (1, 2): the shared edge is inside the grid
        a, b, d = polys[k]
        pos.append(pos[d])
        nrm.append(nrm[d])
        uv.append((uv[a] + uv[b]) / 2)
        polys[k] = [a, b, len(pos) - 1]

    def add(p, n, t) -> int:
        pos.append(np.asarray(p, dtype=np.float64))
        nrm.append(np.asarray(n, dtype=np.float64))
        uv.append(np.asarray(t, dtype=np.float64))
        return len(pos) - 1

    z = (0.0, 0.0, 1.0)
    # a zero-UV-area triangle on its own (no group reaches it: the default frame)
    a, b, c = (
        add((0.0, -1.0, 0.0), z, (0.9, 0.9)),
        add((1.0, -1.0, 0.0), z, (0.9, 0.9)),
        add((0.5, -0.5, 0.0), z, (0.9, 0.9)),
    )
    polys.append([a, b, c])
    # two equal positions (distinct vertices): beside the grid's corner vertex, and alone
    g0 = 0  # the grid's vertex at (0, 0)
    d1 = add(pos[g0], nrm[g0], uv[g0])
    d2 = add(pos[g0], nrm[g0], uv[g0] + np.array([0.0, 0.01]))
    d3 = add((-0.5, 0.2, 0.0), z, (0.05, 0.15))
    polys.append([d1, d2, d3])
    e1, e2, e3 = (
        add((4.0, -1.0, 0.0), z, (0.2, 0.2)),
        add((4.0, -1.0, 0.0), z, (0.3, 0.2)),
        add((4.5, -1.0, 0.0), z, (0.3, 0.3)),
    )
    polys.append([e1, e2, e3])
    # a quad with one degenerate triangle: corner 3 on corner 0 (split 0-2 by its UVs)
    q = [
        add((5.0, 0.0, 0.0), z, (0.5, 0.5)),
        add((6.0, 0.0, 0.1), z, (0.6, 0.5)),
        add((6.0, 1.0, 0.0), z, (0.6, 0.55)),
        add((5.0, 0.0, 0.0), z, (0.5, 0.6)),
    ]
    polys.append(q)
    # a quad with two: corners 0 and 2 on one point (its UVs split it 0-2)
    r = [
        add((7.0, 0.0, 0.0), z, (0.7, 0.7)),
        add((8.0, 0.0, 0.0), z, (0.8, 0.6)),
        add((7.0, 0.0, 0.0), z, (0.71, 0.7)),
        add((7.0, 1.0, 0.0), z, (0.6, 0.8)),
    ]
    polys.append(r)
    # zero 3D area, distinct positions (collinear), its UVs fine
    s = [
        add((9.0, 0.0, 0.0), z, (0.1, 0.9)),
        add((10.0, 0.0, 0.0), z, (0.2, 0.9)),
        add((9.5, 0.0, 0.0), z, (0.15, 0.95)),
    ]
    polys.append(s)
    return poly_mesh("degenerate", np.array(pos), np.array(nrm), np.array(uv), polys)


def quads(n: int = 6, seed: int = 3) -> Mesh:
    rng = np.random.default_rng(seed)
    g = np.linspace(0.0, 1.0, n + 1)
    yy, xx = np.meshgrid(g, g, indexing="ij")
    x, y = xx.ravel(), yy.ravel()
    h = 0.15 * np.sin(3 * x + 1) * np.cos(2 * y) + rng.uniform(-0.03, 0.03, x.size)  # non-planar cells
    hx = 0.45 * np.cos(3 * x + 1) * np.cos(2 * y)
    hy = -0.3 * np.sin(3 * x + 1) * np.sin(2 * y)
    u = x + 0.08 * np.sin(5 * y) + 0.05 * x * y
    v = y + 0.06 * np.sin(4 * x)
    square = (xx.ravel() < 0.34) & (yy.ravel() < 0.34)  # a corner of the sheet with square UV cells: ties
    u, v = np.where(square, x, u), np.where(square, y, v)
    polys = []
    for r in range(n):
        for c in range(n):
            a = r * (n + 1) + c
            polys.append([a, a + 1, a + n + 2, a + n + 1])
    pos = np.stack([x, y, h], 1)
    nrm = _sheet_normals(hx, hy)
    uv = np.stack([u, v], 1) * 0.8 + 0.1
    # two quads whose triangles disagree in UV orientation (a folded UV cell): their own vertices
    extra_pos, extra_uv = [], []
    # (corner 2's UV off the square's, so that the shorter UV diagonal 0-2 splits the quad
    # into triangles of opposite UV winding)
    for k, (ox, fold) in enumerate(((1.3, (-0.3, 0.5)), (1.3, (0.4, -0.3)))):
        for px, py, tu, tv in ((0, 0, 0.0, 0.0), (1, 0, 1.0, 0.0), (1, 1, *fold), (0, 1, 0.0, 1.0)):
            extra_pos.append((ox + 0.4 * px, 0.5 * k + 0.4 * py, 0.05 * px * py))
            extra_uv.append((0.1 + 0.3 * tu, 0.1 + 0.3 * tv))
        polys.append([len(pos) + 4 * k + i for i in range(4)])
    pos = np.concatenate([pos, extra_pos])
    nrm = np.concatenate([nrm, np.tile([[0.05, -0.1, 1.0]], (8, 1))])
    uv = np.concatenate([uv, extra_uv])
    return poly_mesh("quads", pos, nrm, uv, polys)


def ngons() -> Mesh:
    pos, nrm, uv, polys = [], [], [], []

    def add(x, y) -> int:
        pos.append((x, y, 0.0))
        nrm.append((0.15 * np.sin(x), 0.1 * y, 1.0))  # tilted: not the polygons' own normal
        uv.append((0.1 + 0.12 * x + 0.03 * y, 0.2 + 0.1 * y - 0.02 * x))  # affine: the same on every polygon
        return len(pos) - 1

    for k, sides in enumerate((5, 6, 8, 7)):
        cx = 2.2 * k
        ang = np.linspace(0.0, 2 * np.pi, sides, endpoint=False) + 0.3 * k
        ring = [add(cx + np.cos(a), np.sin(a) * (0.8 + 0.1 * k)) for a in ang]
        polys.append(ring)
        # a triangle and a quad on two of its edges
        tip = add(cx + 1.6 * np.cos(ang[0] + np.pi / sides), 1.6 * np.sin(ang[0] + np.pi / sides))
        polys.append([ring[0], tip, ring[1]])
        a, b = ring[2], ring[3]
        pa, pb = np.array(pos[a][:2]), np.array(pos[b][:2])
        out = (pa + pb) / 2 - np.array([cx, 0.0])
        out = out / np.linalg.norm(out) * 0.5
        c, d = add(*(pb + out)), add(*(pa + out))
        polys.append([a, d, c, b])
    return poly_mesh("ngons", np.array(pos), np.array(nrm), np.array(uv), polys)


@dataclass(frozen=True)
class RuleMesh:
    name: str
    rule: str  # the MikkTSpace rule it exercises
    build: Callable[[], Mesh]


RULE_MESHES: dict[str, RuleMesh] = by_name(
    RuleMesh("mirror_seam", "a welded mirror seam: one vertex split into a group a side", mirror_seam),
    RuleMesh("irregular", "corner angles measured in the normal's plane", irregular),
    RuleMesh("welds", "welding by value; groups by edge connectivity (a bow tie)", welds),
    RuleMesh("degenerate", "zero UV area, equal positions, quads with degenerate triangles", degenerate),
    RuleMesh("quads", "quads split along the shorter UV diagonal; folded UV quads", quads),
    RuleMesh("ngons", "n-gons as triangles (planar, affine UVs)", ngons),
)


def write_rule_mesh(name: str, folder: Path) -> Path:
    """Write rule mesh ``name`` as ``folder/<name>.obj`` (no material library); its path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    mesh = RULE_MESHES[name].build()
    path = folder / f"{name}.obj"
    write_obj(path, mesh)
    return path
