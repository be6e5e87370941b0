"""The project's own test meshes, generated (nothing downloaded, nothing committed):

* ``torus``: about the z axis, one UV chart with seams where u and v wrap; two lines
  of it have N = +-y, formula (9)'s pole.
* ``mirrored``: a closed ellipsoid whose x < 0 half is the exact mirror image of its
  x >= 0 half, sharing its UVs (so every covered texel serves two points; the mirrored
  side's triangles wind the other way in UV); its UV poles on the z axis, formula (9)'s
  poles (N = +-y) on the mirror plane.
* ``seam``: an open cylinder about x, a UV seam where u wraps, and one triangle whose
  UVs are collinear (zero UV area: MikkTSpace gives it no tangent of its own).
* ``overlap``: a sphere cap and a wavy sheet with UVs over the same square: two
  unrelated parts on every texel.
* ``lopsided``: the mirrored ellipsoid with its x < 0 half bulged: the halves share
  their UVs but are not mirror images, so the mirror flip leaves conflicts.
* ``tiled``: a cylinder about x whose UVs span [0, 4]: its map repeats 4 x 4.
* ``two_materials``: two sphere caps, each its own material and map.

None is a surface of revolution about y with u its longitude (the sphere scene's
case, where the UV frame is formula (9)'s): the original maps do not fit formula (9).

Each has a normal map baked from a known height function over its UVs
(tanspace.maps.normals_from_height: a tangent-space map against the UV frame,
as any baker's) and is written as OBJ (+ MTL) and glTF (.gltf + .bin, and .glb with the
map embedded).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tanspace.keyed import by_name
from tanspace.maps import encode_normals16, normals_from_height, write_png16
from tanspace.mesh.load import Material, Mesh
from tanspace.mesh.write import write_gltf, write_obj

MAP_SIZE = 256


@dataclass(frozen=True)
class TestMesh:
    name: str
    summary: str
    build: Callable[..., Mesh]  # keyword arguments: its resolution
    height: Callable[[np.ndarray, np.ndarray], np.ndarray]  # its height field over (u, v)
    view: tuple[float, float]  # the camera's azimuth, elevation (degrees) that shows it best
    mirror_x: bool = False  # re-baked with the mirror flip (its halves mirror across x = 0)
    # the second material's height field, for a mesh with two (the first takes ``height``)
    height2: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None


def _grid_faces(n_rows: int, cols: int, start: int = 0) -> np.ndarray:
    """Two counter-clockwise triangles per cell of a (rows + 1) x (cols + 1) vertex grid."""
    r, c = np.mgrid[0:n_rows, 0:cols]
    a = start + r * (cols + 1) + c
    b, d = a + 1, a + (cols + 1)
    e = d + 1
    return np.concatenate([np.stack([a, d, b], -1).reshape(-1, 3), np.stack([b, d, e], -1).reshape(-1, 3)])


def _bumps(u: np.ndarray, v: np.ndarray, ku: int, kv: int) -> np.ndarray:
    """A smooth, periodic height field with no mirror symmetry of its own."""
    return 0.5 * np.sin(2 * np.pi * ku * u) * np.cos(2 * np.pi * kv * v) + 0.25 * np.sin(2 * np.pi * (u + 2 * v))


def height_grid(f: Callable[[np.ndarray, np.ndarray], np.ndarray], size: int = MAP_SIZE) -> np.ndarray:
    """A height field sampled at the texel centres of a size x size map."""
    y, x = np.mgrid[0:size, 0:size].astype(np.float64)
    u, v = (x + 0.5) / size, 1.0 - (y + 0.5) / size  # row 0 is the top: v near 1
    return f(u, v)


def _mesh(name: str, pos, nrm, uv, faces) -> Mesh:
    return Mesh(
        Path(f"{name}.generated"),
        "generated",
        np.asarray(pos, dtype=np.float64),
        np.asarray(nrm, dtype=np.float64),
        np.asarray(uv, dtype=np.float64),
        None,
        np.asarray(faces, dtype=np.int64),
        np.zeros(len(faces), dtype=np.int64),
        [Material(f"{name}_mat", scale=1.0)],
    )


def torus(n_major: int = 64, n_minor: int = 32, big: float = 1.0, small: float = 0.4) -> Mesh:
    phi = np.linspace(0.0, 2 * np.pi, n_major + 1)  # u, around z
    theta = np.linspace(0.0, 2 * np.pi, n_minor + 1)  # v, around the tube
    th, ph = np.meshgrid(theta, phi, indexing="ij")  # rows: theta
    ring = big + small * np.cos(th)
    pos = np.stack([ring * np.cos(ph), ring * np.sin(ph), small * np.sin(th)], -1).reshape(-1, 3)
    nrm = np.stack([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), np.sin(th)], -1).reshape(-1, 3)
    uv = np.stack([ph / (2 * np.pi), th / (2 * np.pi)], -1).reshape(-1, 2)
    faces = _grid_faces(n_minor, n_major)[:, [0, 2, 1]]  # outward
    return _mesh("torus", pos, nrm, uv, faces)


def mirrored(n_phi: int = 24, n_theta: int = 32, axes=(0.8, 1.0, 0.6)) -> Mesh:
    a, b, c = axes
    theta = np.linspace(0.0, np.pi, n_theta + 1)  # from +z
    phi = np.linspace(0.0, np.pi, n_phi + 1)  # from +y towards +x: the x >= 0 half
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    pos = np.stack([a * np.sin(th) * np.sin(ph), b * np.sin(th) * np.cos(ph), c * np.cos(th)], -1).reshape(-1, 3)
    grad = pos / np.array([a * a, b * b, c * c])
    nrm = grad / np.linalg.norm(grad, axis=1, keepdims=True)
    uv = np.stack([0.05 + 0.9 * ph / np.pi, 0.95 - 0.9 * th / np.pi], -1).reshape(-1, 2)
    faces = _grid_faces(n_theta, n_phi)
    keep = ~(  # the triangles that collapse onto a pole vertex row
        (np.isin(faces // (n_phi + 1), [0]).sum(1) >= 2) | (np.isin(faces // (n_phi + 1), [n_theta]).sum(1) >= 2)
    )
    faces = faces[keep][:, [0, 2, 1]]  # outward
    mirror = np.array([-1.0, 1.0, 1.0])
    n = len(pos)
    all_pos = np.concatenate([pos, pos * mirror])
    all_nrm = np.concatenate([nrm, nrm * mirror])
    all_uv = np.concatenate([uv, uv])
    all_faces = np.concatenate([faces, faces[:, [0, 2, 1]] + n])  # mirrored: the winding reversed to stay outward
    return _mesh("mirrored", all_pos, all_nrm, all_uv, all_faces)


def seam(n_around: int = 48, n_up: int = 8) -> Mesh:
    phi = np.linspace(0.0, 2 * np.pi, n_around + 1)  # around x
    y = np.linspace(-1.0, 1.0, n_up + 1)  # along x
    yy, ph = np.meshgrid(y, phi, indexing="ij")
    pos = np.stack([yy, np.sin(ph), np.cos(ph)], -1).reshape(-1, 3)
    nrm = np.stack([0 * yy, np.sin(ph), np.cos(ph)], -1).reshape(-1, 3)
    uv = np.stack([ph / (2 * np.pi), 0.5 + yy * 0.45], -1).reshape(-1, 2)
    faces = _grid_faces(n_up, n_around)
    # one triangle gets its own vertices, all at the first one's UV: zero UV area
    k = len(faces) // 3
    tri = faces[k]
    base = len(pos)
    pos = np.concatenate([pos, pos[tri]])
    nrm = np.concatenate([nrm, nrm[tri]])
    uv = np.concatenate([uv, np.repeat(uv[tri[:1]], 3, axis=0)])
    faces = faces.copy()
    faces[k] = [base, base + 1, base + 2]
    return _mesh("seam", pos, nrm, uv, faces)


def _sphere_cap(n: int, center, radius: float, uv_box, flip: bool = False):
    """A sphere cap (about 80 degrees across, facing +z from ``center``) as a grid whose
    UVs fill ``uv_box`` = (u0, v0, u1, v1): (positions, normals, uvs, faces)."""
    t = np.linspace(-0.7, 0.7, n + 1)
    yy, xx = np.meshgrid(t, t, indexing="ij")
    d = np.stack([xx, yy, np.ones_like(xx)], -1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    pos = np.asarray(center) + radius * d
    u0, v0, u1, v1 = uv_box
    uv = np.stack([u0 + (u1 - u0) * (xx.ravel() + 0.7) / 1.4, v0 + (v1 - v0) * (yy.ravel() + 0.7) / 1.4], 1)
    faces = _grid_faces(n, n)[:, [0, 2, 1]]  # counter-clockwise seen from +z: outwards
    if flip:
        faces = faces[:, [0, 2, 1]]
    return pos, d, uv, faces


def overlap(n: int = 24) -> Mesh:
    """Two unrelated parts on the same texels: a sphere cap and a wavy sheet beside it,
    both with UVs over the same square."""
    pos_a, nrm_a, uv_a, f_a = _sphere_cap(n, (0.0, 0.0, 0.0), 1.0, (0.1, 0.1, 0.9, 0.9))
    t = np.linspace(-1.0, 1.0, n + 1)
    yy, xx = np.meshgrid(t, t, indexing="ij")
    x, y = xx.ravel() + 2.6, yy.ravel()
    z = 0.15 * np.sin(3 * y) + 0.1 * np.cos(2 * xx.ravel())
    pos_b = np.stack([x, y, z], 1)
    nrm_b = np.stack([0.2 * np.sin(2 * xx.ravel()), -0.45 * np.cos(3 * y), np.ones_like(x)], 1)
    nrm_b /= np.linalg.norm(nrm_b, axis=1, keepdims=True)
    uv_b = np.stack([0.1 + 0.8 * (yy.ravel() + 1) / 2, 0.1 + 0.8 * (1 - xx.ravel()) / 2], 1)  # rotated: other frames
    f_b = _grid_faces(n, n)[:, [0, 2, 1]] + len(pos_a)
    return _mesh(
        "overlap",
        np.concatenate([pos_a, pos_b]),
        np.concatenate([nrm_a, nrm_b]),
        np.concatenate([uv_a, uv_b]),
        np.concatenate([f_a, f_b]),
    )


def lopsided(n_phi: int = 24, n_theta: int = 32) -> Mesh:
    """The mirrored ellipsoid with its x < 0 half bulged (x scaled by 1 + 0.25 sin(theta)^2,
    its normals following): the halves share their UVs but are no longer mirror images,
    so the mirror flip leaves conflicts of a few degrees."""
    m = mirrored(n_phi, n_theta)
    pos, nrm = m.positions.copy(), m.normals.copy()
    left = pos[:, 0] < 0
    a, b, c = 0.8, 1.0, 0.6
    r2 = np.clip((pos[:, 1] / b) ** 2 + (pos[:, 2] / c) ** 2, 0.0, 1.0)  # 0 on the x axis, 1 on the mirror plane
    k = 1.0 + 0.25 * r2
    pos[left, 0] *= k[left]
    # the bulged half's normals: the gradient of x^2 / (k a)^2 + y^2 / b^2 + z^2 / c^2, k held per point
    grad = pos / np.stack([(k * a) ** 2, np.full_like(k, b * b), np.full_like(k, c * c)], 1)
    nrm[left] = grad[left] / np.linalg.norm(grad[left], axis=1, keepdims=True)
    return _mesh("lopsided", pos, nrm, m.uv, m.faces)


def tiled(n_around: int = 64, n_up: int = 16) -> Mesh:
    """A cylinder about x whose UVs span [0, 4] both ways: its map repeats 16 times, each
    tile on a part of the surface with a frame of its own."""
    phi = np.linspace(0.0, 2 * np.pi, n_around + 1)
    x = np.linspace(-1.0, 1.0, n_up + 1)
    xx, ph = np.meshgrid(x, phi, indexing="ij")
    pos = np.stack([xx, np.sin(ph), np.cos(ph)], -1).reshape(-1, 3)
    nrm = np.stack([0 * xx, np.sin(ph), np.cos(ph)], -1).reshape(-1, 3)
    uv = np.stack([4 * ph / (2 * np.pi), 4 * (xx + 1) / 2], -1).reshape(-1, 2)
    return _mesh("tiled", pos, nrm, uv, _grid_faces(n_up, n_around))


def two_materials(n: int = 24) -> Mesh:
    """Two sphere caps, each its own material and map, their UVs over one square each."""
    pos_a, nrm_a, uv_a, f_a = _sphere_cap(n, (0.0, 0.0, 0.0), 1.0, (0.05, 0.05, 0.95, 0.95))
    pos_b, nrm_b, uv_b, f_b = _sphere_cap(n, (2.2, 0.0, -0.3), 0.8, (0.05, 0.05, 0.95, 0.95))
    mesh = _mesh(
        "two_materials",
        np.concatenate([pos_a, pos_b]),
        np.concatenate([nrm_a, nrm_b]),
        np.concatenate([uv_a, uv_b]),
        np.concatenate([f_a, f_b + len(pos_a)]),
    )
    mesh.face_material[len(f_a) :] = 1
    mesh.materials.append(Material("two_materials_second", scale=1.0))
    return mesh


TEST_MESHES: dict[str, TestMesh] = by_name(
    TestMesh(
        "torus",
        "torus about z: UV seams on both axes, two lines of poles",
        torus,
        lambda u, v: _bumps(u, v, 6, 3),
        (20.0, 50.0),
    ),
    TestMesh(
        "mirrored",
        "ellipsoid mirrored across x = 0, halves sharing their UVs",
        mirrored,
        lambda u, v: _bumps(u, v, 5, 4),
        (30.0, 20.0),
        True,
    ),
    TestMesh(
        "seam",
        "open cylinder about x with a UV seam and one zero-UV-area triangle",
        seam,
        lambda u, v: _bumps(u, v, 8, 2),
        (40.0, 30.0),
    ),
    TestMesh(
        "overlap",
        "a sphere cap and a wavy sheet on the same texels: two unrelated parts share every texel",
        overlap,
        lambda u, v: _bumps(u, v, 4, 3),
        (10.0, 25.0),
    ),
    TestMesh(
        "lopsided",
        "the mirrored ellipsoid with one half bulged: shared UVs, halves no longer mirror images",
        lopsided,
        lambda u, v: _bumps(u, v, 5, 4),
        (30.0, 20.0),
        True,
    ),
    TestMesh(
        "tiled",
        "a cylinder about x whose UVs span [0, 4]: its map tiles 4 x 4",
        tiled,
        lambda u, v: _bumps(u, v, 2, 1),
        (25.0, 15.0),
    ),
    TestMesh(
        "two_materials",
        "two sphere caps, two materials, two maps",
        two_materials,
        lambda u, v: _bumps(u, v, 3, 2),
        (0.0, 20.0),
        height2=lambda u, v: _bumps(v, u, 4, 1),
    ),
)
STRENGTH = 6.0  # height units per texel of the maps' slopes
#: the test mesh `make render` and the report draw through the RTL: its mirrored halves
#: are the re-bake's hard case (every texel shared), which the mirror flip resolves
SHOWCASE = "mirrored"


def write_test_mesh(name: str, folder: Path, map_size: int = MAP_SIZE, **resolution: int) -> dict[str, Path]:
    """Write test mesh ``name`` into ``folder``: its map (<name>_normal.png, 16-bit,
    ``map_size`` texels square), <name>.obj (+ .mtl), <name>.gltf (+ .bin) and
    <name>.glb (map embedded); ``resolution`` goes to its builder (e.g. n_major). Returns
    the paths by kind (``map``, ``obj``, ``gltf``, ``glb``)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t = TEST_MESHES[name]
    mesh = t.build(**resolution)
    maps = {}
    for i, height in enumerate((t.height, t.height2)[: len(mesh.materials)]):
        nmap = normals_from_height(height_grid(height, map_size), STRENGTH * map_size / MAP_SIZE)
        map_path = folder / f"{name}_normal{'' if i == 0 else i + 1}.png"
        write_png16(map_path, encode_normals16(nmap))
        maps[mesh.materials[i].name] = map_path.name
    map_path = folder / f"{name}_normal.png"
    out = {
        "map": map_path,
        "obj": folder / f"{name}.obj",
        "gltf": folder / f"{name}.gltf",
        "glb": folder / f"{name}.glb",
    }
    write_obj(out["obj"], mesh, maps)
    write_gltf(out["gltf"], mesh, maps)
    write_gltf(out["glb"], mesh, maps, embed=True)
    return out
