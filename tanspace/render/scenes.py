"""The three scenes, no more than they need: an orthographic camera, one point
light, and per rendered pixel the object-space position, normal N, the UV
frame T, B (for the TBN baseline), the texture coordinates and the light and
half vectors L and H.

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

from dataclasses import dataclass

import numpy as np

from tanspace.model import rows

SCENES = ("sphere", "wall", "floor")


@dataclass
class Geometry:
    scene: str
    width: int
    height: int
    mask: np.ndarray  # (H, W) bool: the pixels rendered (and sent through the RTL)
    p: np.ndarray  # (M, 3) object-space positions of the rendered pixels, row-major
    n: np.ndarray  # (M, 3) unit geometric normals
    t: np.ndarray  # (M, 3) unit tangents (dP/du)
    b: np.ndarray  # (M, 3) unit bitangents (dP/dv)
    u: np.ndarray  # (M,) texture coordinates, 1 = one map width
    v: np.ndarray  # (M,) 1 = one map height, upwards
    view: np.ndarray  # (3,) unit vector to the (orthographic) camera
    light: np.ndarray  # (3,) point light position
    texel_exact: bool  # True: one texel per pixel, sample without filtering
    pole: str  # the polar axis the scene asks for: "y" (the paper's), "z" for the floor (axis select)

    @property
    def pixels(self) -> int:
        return int(self.mask.sum())

    def light_half(self) -> tuple[np.ndarray, np.ndarray]:
        """L (to the light) and H = normalize(L + V), unit, (M, 3)."""
        lvec = self.light[None, :] - self.p
        lvec /= rows.norm(lvec)[:, None]
        h = lvec + self.view[None, :]
        h /= rows.norm(h)[:, None]
        return lvec, h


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


def frame(scene: str, size: tuple[int, int], map_shape: tuple[int, int]) -> tuple[int, int]:
    """The image's (W, H): the sphere at ``size``, the planes at the map's size."""
    return size if scene == "sphere" else (map_shape[1], map_shape[0])


def make(
    scene: str, size: tuple[int, int], map_shape: tuple[int, int], rows: tuple[int, int] | None = None
) -> Geometry:
    """The scene's geometry, of the whole image or of its rows ``rows`` = (first, end):
    every pixel's values are the same either way (a render goes through in bands)."""
    w, h = frame(scene, size, map_shape)
    if scene == "sphere":
        return sphere(w, h, rows=rows)
    return wall(w, h, rows) if scene == "wall" else floor(w, h, rows)
