"""The scene registry, and the three built-in surfaces. A scene is what a render
draws; per rendered pixel it gives the object-space position, normal N, the UV frame
T, B (for the TBN baseline), the texture coordinates, the light and half vectors L
and H, and the map's normal there. Every tool that names a scene reads
:data:`SCENES`: the CLI's choices, the render loop, the report and the tests.

The built-in surfaces (an orthographic camera, one point light):

* sphere: lat-long unit sphere, y up, seen from 25 degrees above so that the
  north polar cap is in view; u = longitude (grows with atan2(x, z)),
  v = latitude. Its UV frame is the frame formula (9) implies: the exact case.
* wall: the plane z = 0 facing the camera, the whole map at one texel per
  pixel; T = +x, B = +y (exact).
* floor: the plane y = 0 seen from straight above, the whole map at one texel
  per pixel, u along +x and v along -z; T = +x, B = -z. N = +y is formula (9)'s
  pole: the paper's method loses the map there.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tanspace.bands import CAUSES, Band, Geometry, Prepared, Request
from tanspace.keyed import by_name

__all__ = ["CAUSES", "MAP_SCENES", "SCENES", "Band", "Geometry", "Prepared", "Request", "SceneKind", "get_scene"]


def sphere(
    width: int,
    height: int,
    elevation_deg: float = 25.0,
    tiles: tuple[int, int] = (4, 2),
    rows: tuple[int, int] | None = None,
) -> Geometry:
    e = np.radians(elevation_deg)
    view = np.array([0.0, np.sin(e), np.cos(e)])
    right = np.array([1.0, 0.0, 0.0])
    up = np.cross(view, right)  # (0, cos e, -sin e)
    r = 0.46 * min(width, height)
    r0, r1 = rows or (0, height)
    rows, cols = np.mgrid[r0:r1, 0:width].astype(np.float64)
    px = (cols + 0.5 - width / 2) / r
    py = (height / 2 - rows - 0.5) / r
    rho2 = px * px + py * py
    mask = rho2 < 1.0
    px, py = px[mask], py[mask]
    depth = np.sqrt(1.0 - rho2[mask])
    p = px[:, None] * right + py[:, None] * up + depth[:, None] * view
    n = p / np.linalg.norm(p, axis=1, keepdims=True)
    nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
    c = np.hypot(nx, nz)
    safe = np.where(c > 1e-12, c, 1.0)
    t = np.stack([nz, 0 * nz, -nx], axis=1) / safe[:, None]
    t[c <= 1e-12] = [1.0, 0.0, 0.0]
    b = np.cross(n, t)  # = (-Nx Ny, c^2, -Ny Nz) / c
    u = (np.arctan2(nx, nz) / (2 * np.pi) + 0.5) * tiles[0]
    v = (np.arcsin(np.clip(ny, -1, 1)) / np.pi + 0.5) * tiles[1]
    light = np.array([-2.0, 2.5, 3.0])
    return Geometry("sphere", width, height, mask, p, n, t, b, u, v, view, light, False, "y")


def _plane(
    width: int, height: int, rows: tuple[int, int] | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r0, r1 = rows or (0, height)
    rows, cols = np.mgrid[r0:r1, 0:width].astype(np.float64)
    aspect = width / max(width, height), height / max(width, height)
    x = ((cols + 0.5) / width - 0.5) * 2 * aspect[0]
    y = (0.5 - (rows + 0.5) / height) * 2 * aspect[1]
    u = (cols + 0.5) / width
    v = 1.0 - (rows + 0.5) / height
    return x.ravel(), y.ravel(), u.ravel(), v.ravel()


def wall(width: int, height: int, rows: tuple[int, int] | None = None) -> Geometry:
    x, y, u, v = _plane(width, height, rows)
    m = x.size
    p = np.stack([x, y, np.zeros(m)], axis=1)
    n = np.tile([0.0, 0.0, 1.0], (m, 1))
    t = np.tile([1.0, 0.0, 0.0], (m, 1))
    b = np.tile([0.0, 1.0, 0.0], (m, 1))
    mask = np.ones((x.size // width, width), dtype=bool)
    return Geometry(
        "wall", width, height, mask, p, n, t, b, u, v, np.array([0.0, 0.0, 1.0]), np.array([-0.7, 0.8, 1.4]), True, "y"
    )


def floor(width: int, height: int, rows: tuple[int, int] | None = None) -> Geometry:
    x, y, u, v = _plane(width, height, rows)
    m = x.size
    # seen from above: image right = +x, image up = -z
    p = np.stack([x, np.zeros(m), -y], axis=1)
    n = np.tile([0.0, 1.0, 0.0], (m, 1))
    t = np.tile([1.0, 0.0, 0.0], (m, 1))
    b = np.tile([0.0, 0.0, -1.0], (m, 1))
    mask = np.ones((x.size // width, width), dtype=bool)
    return Geometry(
        "floor",
        width,
        height,
        mask,
        p,
        n,
        t,
        b,
        u,
        v,
        np.array([0.0, 1.0, 0.0]),
        np.array([-0.7, 1.4, -0.8]),
        True,
        "z",  # the floor asks for the z polar axis: robust variants select it
    )


# ---- the registry ------------------------------------------------------------------------------------


class _MapScene(Prepared):
    """A built-in surface holding a normal map: its geometry from the scene's function."""

    def __init__(self, kind: SceneKind, req: Request) -> None:
        self.kind, self.nmap, self.size = kind, req.nmap, req.size
        map_h, map_w = self.nmap.shape[:2]
        self.width, self.height = req.size if kind.framing == "size" else (map_w, map_h)
        self.texel_exact = kind.framing == "map"

    def band(self, span: tuple[int, int], blocks: tuple[str, ...]) -> Band:
        from tanspace.maps import sample_bilinear

        geo = self.kind.surface(self.width, self.height, span)
        if geo.texel_exact:
            n_ts = self.nmap[span[0] : span[1]].reshape(-1, 3)
        else:
            n_ts = sample_bilinear(self.nmap, geo.u, geo.v)
        axis = np.full(len(geo.p), 1 if geo.pole == "z" else 0, dtype=np.int64)
        return Band(geo, n_ts, n_ts, axis)


@dataclass(frozen=True)
class SceneKind:
    """One scene of the registry."""

    name: str
    summary: str
    needs: str  # "map": a built-in surface holding a normal map; "mesh": a mesh file (--mesh)
    # the UV frame is the frame formula (9) implies (exact), or only where the map is re-baked
    frame_exact: bool
    framing: str = "size"  # "size": --size pixels; "map": one texel per pixel
    surface: Callable[..., Geometry] | None = None  # map scenes: (width, height, rows) -> Geometry
    prepare: Callable[[SceneKind, Request], Prepared] | None = None
    # what the report renders it for through the RTL: "exact" (a frame formula (9) gets
    # right), "pole" (formula (9)'s singular frame); "": not in the report
    report_role: str = ""

    def ready(self, req: Request) -> Prepared:
        return (self.prepare or _MapScene)(self, req)


def _mesh_scene(kind: SceneKind, req: Request) -> Prepared:
    from tanspace.mesh.scene import MeshScene  # trimesh and Embree load only for mesh renders

    return MeshScene(kind, req)


SCENES: dict[str, SceneKind] = by_name(
    SceneKind(
        "sphere",
        "lat-long sphere from 25 degrees above, north cap in view: formula (9)'s frame exactly",
        "map",
        True,
        surface=lambda w, h, r: sphere(w, h, rows=r),
        report_role="exact",
    ),
    SceneKind("wall", "the map on a wall, a texel a pixel: formula (9)'s frame exactly", "map", True, "map", wall),
    SceneKind(
        "floor",
        "the map on a floor seen from above, a texel a pixel: formula (9)'s pole, the axis select's frame",
        "map",
        True,
        "map",
        floor,
        report_role="pole",
    ),
    SceneKind(
        "mesh",
        "an OBJ or glTF mesh with its own maps, ray cast: its UV frame is not formula (9)'s until re-baked",
        "mesh",
        False,
        prepare=_mesh_scene,
    ),
)
#: the scenes a normal map alone renders (`--scene all`)
MAP_SCENES = tuple(name for name, k in SCENES.items() if k.needs == "map")
#: the scene a mesh file renders in (`--mesh`)
MESH_SCENE = next(name for name, k in SCENES.items() if k.needs == "mesh")
#: the scenes the report renders through the RTL, in registry order
REPORT_SCENES = tuple(name for name, k in SCENES.items() if k.report_role)


def scene_for(report_role: str) -> str:
    """The scene the report renders for ``report_role`` ("exact" or "pole")."""
    for name, k in SCENES.items():
        if k.report_role == report_role:
            return name
    raise ValueError(f"report role {report_role!r}: no scene has it")


def get_scene(name: str) -> SceneKind:
    """The registry entry ``name``; ValueError naming the choices otherwise."""
    if name not in SCENES:
        raise ValueError(f"scene {name!r}: expected one of {', '.join(SCENES)}")
    return SCENES[name]
