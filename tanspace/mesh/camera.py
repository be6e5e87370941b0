"""The camera of a mesh render and the ray casting that finds each pixel's triangle.

The camera looks at the centre of the mesh's bounding box from azimuth AZ and
elevation EL (degrees; AZ = 0, EL = 0 looks along -z from +z, y up; AZ grows towards
+x), the mesh's projection filling the frame: orthographic, or perspective from
outside its bounding sphere (a field of view of at most 35 degrees). One point light
sits above and to the left of the camera.
Visibility is Embree's (embreex, through trimesh's ray interface): the first triangle
each pixel's ray hits; the barycentrics of that hit are then recomputed in float64
(Embree works in float32) from the ray and the triangle.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from tanspace.model import rows

CAMERAS = ("ortho", "perspective")
FOV_DEG = 35.0
#: the bounding sphere fills this fraction of the image's shorter side
FILL = 0.92


@dataclass(frozen=True)
class View:
    """What the user asks for: camera kind and direction (degrees)."""

    camera: str = "perspective"
    azimuth_deg: float = 30.0
    elevation_deg: float = 20.0


def parse_view(text: str) -> tuple[float, float]:
    """``AZ,EL`` in degrees; ValueError naming the text otherwise."""
    parts = text.split(",")
    try:
        az, el = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"view {text!r}: expected AZ,EL in degrees, e.g. 30,20") from None
    if not (np.isfinite(az) and np.isfinite(el) and -90.0 <= el <= 90.0):
        raise ValueError(f"view {text!r}: expected a finite azimuth and an elevation in -90..90 degrees")
    return az, el


class Rig:
    """A :class:`View` fitted to a mesh and an image size: rays per pixel row."""

    def __init__(self, view: View, positions: np.ndarray, faces: np.ndarray, width: int, height: int) -> None:
        lo, hi = positions.min(0), positions.max(0)
        self.center = (lo + hi) / 2
        self.radius = float(np.linalg.norm(positions - self.center, axis=1).max()) or 1.0
        az, el = np.radians(view.azimuth_deg), np.radians(view.elevation_deg)
        self.to_eye = np.array([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
        up = np.array([0.0, 1.0, 0.0]) if abs(np.cos(el)) > 1e-6 else np.array([-np.sin(az), 0.0, -np.cos(az)])
        self.right = np.cross(up, self.to_eye)
        self.right /= np.linalg.norm(self.right)
        self.up = np.cross(self.to_eye, self.right)
        self.width, self.height, self.kind = width, height, view.camera
        rel = positions - self.center
        x, y, z = rel @ self.right, rel @ self.up, rel @ self.to_eye
        if view.camera == "perspective":
            # far enough that the bounding sphere fits the field of view; then the focal
            # length that makes the mesh's own projection fill the frame
            half = np.radians(FOV_DEG) / 2
            self.distance = self.radius / np.sin(half)
            self.eye = self.center + self.to_eye * self.distance
            depth = self.distance - z
            spread = max(np.abs(x / depth).max() / (width / 2), np.abs(y / depth).max() / (height / 2), 1e-12)
            self.focal = FILL / spread  # pixels
        else:
            self.distance = 3 * self.radius
            self.eye = None
            # object units per pixel: the mesh's projection fills the frame
            self.pixel = max(np.abs(x).max() / (width / 2), np.abs(y).max() / (height / 2), 1e-12) / FILL
        self.light = self.center + 4 * self.radius * _unit3(self.to_eye + 0.7 * self.up - 0.5 * self.right)
        self._positions, self._faces = positions, faces
        self._embree = None
        self._lock = threading.Lock()

    def rays(self, span: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Origins and unit directions (M, 3) of the pixels of rows [r0, r1), row-major."""
        r0, r1 = span
        yy, xx = np.mgrid[r0:r1, 0 : self.width].astype(np.float64)
        sx = (xx + 0.5 - self.width / 2).reshape(-1, 1)
        sy = (self.height / 2 - yy - 0.5).reshape(-1, 1)
        if self.kind == "perspective":
            d = -self.focal * self.to_eye + sx * self.right + sy * self.up
            d /= rows.norm(d)[:, None]
            return np.broadcast_to(self.eye, d.shape).copy(), d
        o = self.center + self.distance * self.to_eye + (sx * self.right + sy * self.up) * self.pixel
        return o, np.broadcast_to(-self.to_eye, o.shape).copy()

    def _intersector(self):
        if self._embree is None:
            import trimesh
            from trimesh.ray.ray_pyembree import RayMeshIntersector

            tm = trimesh.Trimesh(self._positions, self._faces, process=False, validate=False)
            self._embree = RayMeshIntersector(tm)
        return self._embree

    def cast(self, span: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(mask (rows, W) of pixels that hit, their triangles (M,), barycentrics
        (M, 3), unit directions to the eye (M, 3))."""
        o, d = self.rays(span)
        with self._lock:  # one Embree scene, shared by the band threads
            tri = np.asarray(self._intersector().intersects_first(o, d), dtype=np.int64)
        hit = tri >= 0
        o, d, tri = o[hit], d[hit], tri[hit]
        bary = barycentrics(self._positions, self._faces[tri], o, d)
        mask = hit.reshape(span[1] - span[0], self.width)
        return mask, tri, bary, -d


def _unit3(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def barycentrics(positions: np.ndarray, tri: np.ndarray, o: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Barycentrics (M, 3) of where rays o + s d cross the planes of triangles ``tri``
    (M, 3) of vertex indices (Moller-Trumbore in float64), clipped into the triangle."""
    p0, p1, p2 = positions[tri[:, 0]], positions[tri[:, 1]], positions[tri[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    pv = rows.cross(d, e2)
    det = rows.dot(e1, pv)
    inv = 1.0 / np.where(np.abs(det) > 1e-300, det, 1e-300)
    tv = o - p0
    b1 = rows.dot(tv, pv) * inv
    qv = rows.cross(tv, e1)
    b2 = rows.dot(d, qv) * inv
    bary = np.stack([1.0 - b1 - b2, b1, b2], axis=1)
    bary = np.clip(bary, 0.0, None)
    return bary / np.maximum(bary.sum(1, keepdims=True), 1e-300)
