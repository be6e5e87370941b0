"""What a scene hands a render: its per-pixel geometry, its bands, the request that made
it, and the interface every prepared scene keeps (tanspace.render.scenes holds the
registry; tanspace.mesh.scene the mesh scene)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tanspace.model import rows


@dataclass
class Geometry:
    scene: str
    width: int
    height: int
    mask: np.ndarray  # (H, W) bool: the pixels rendered (and sent through the RTL)
    p: np.ndarray  # (M, 3) object-space positions of the rendered pixels, row-major
    n: np.ndarray  # (M, 3) unit normals (what a formula (9) core is given)
    t: np.ndarray  # (M, 3) tangents (dP/du) as the TBN core is given them: unit on the map scenes,
    b: np.ndarray  # (M, 3) bitangents (dP/dv)  a mesh's interpolated MikkTSpace T and B = sign N x T
    u: np.ndarray  # (M,) texture coordinates, 1 = one map width
    v: np.ndarray  # (M,) 1 = one map height, upwards
    view: np.ndarray  # (3,) unit vector to the (orthographic) camera, or (M, 3) per pixel
    light: np.ndarray  # (3,) point light position
    texel_exact: bool  # True: one texel per pixel, sample without filtering
    pole: str  # the polar axis the scene asks for: "y" (the paper's), "z" for the floor (axis select)
    n_frame: np.ndarray | None = None  # (M, 3) the N of the TBN core's frame, if not n (a mesh's, not normalised)

    @property
    def pixels(self) -> int:
        return int(self.mask.sum())

    def light_half(self) -> tuple[np.ndarray, np.ndarray]:
        """L (to the light) and H = normalize(L + V), unit, (M, 3)."""
        lvec = self.light[None, :] - self.p
        lvec /= rows.norm(lvec)[:, None]
        h = lvec + (self.view if self.view.ndim == 2 else self.view[None, :])
        h /= rows.norm(h)[:, None]
        return lvec, h


@dataclass
class Band:
    """One row band of a scene, ready for the engines and the shader."""

    geo: Geometry
    n_map: np.ndarray  # (M, 3) the normal map's value at each pixel, in the UV frame (t, b, n)
    core_map: np.ndarray  # (M, 3) the map the core's A' is shaded with (its own frame's)
    axis: np.ndarray  # (M,) int64: the polar-axis bit a robust core is given (1 = z)
    cause: np.ndarray | None = None  # (M,) uint8 index into CAUSES, where the scene tells causes apart
    core_frame: np.ndarray | None = None  # (M, 3, 3) rows of the frame the core's A' is in (float), if not t, b, n
    f9_map: np.ndarray | None = None  # (M, 3) the map in formula (9)'s frame, polar axis y, if not core_map
    # (M, 3) the truth's shading normal in object space, where the frame (t, b, n) is not
    # orthonormal (a mesh's MikkTSpace decode); None: the truth is float TBN shaded with n_map
    n_obj: np.ndarray | None = None


#: what a pixel's error is put down to, where a scene tells them apart (mesh scenes)
CAUSES = ("other", "shared texel", "island edge", "pole", "axis seam")


@dataclass
class Request:
    """What a render asks of a scene; each scene reads the fields it needs."""

    nmap: object = None  # the normal map (tanspace.maps.CodedMap or float (H, W, 3)) of map scenes
    size: tuple[int, int] = (384, 384)
    mesh: Path | None = None  # mesh scenes: the file
    normal_map: Path | None = None  # mesh scenes: a map in place of the file's own (one material)
    directx: bool = False
    maps: Path | None = None  # mesh scenes: a `tanspace rebake` folder
    mirror_x: bool = False
    view: object = None  # mesh scenes: tanspace.mesh.camera.View
    blocks: tuple[str, ...] = ()  # the blocks of the only core it is for, if one (a scene then loads no more)
    log: Callable[[str], None] = print
    extra: dict = field(default_factory=dict)


class Prepared:
    """A scene made ready for one render: its size, and its bands on demand."""

    kind: object  # its tanspace.render.scenes.SceneKind
    width: int
    height: int
    texel_exact: bool = False

    def band(self, span: tuple[int, int], blocks: tuple[str, ...]) -> Band:
        """The band of rows [first, end) for a core taking ``blocks``."""
        raise NotImplementedError

    def images(self, blocks: tuple[str, ...]) -> tuple[str, ...]:
        """The images a render of this scene writes besides rtl and the references."""
        return ()

    def stats(self) -> dict[str, object]:
        """What stats.json adds for this scene."""
        return {}
