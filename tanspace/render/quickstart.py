"""What `make render` draws (``tanspace quickstart``), named once for the command and
for ``make docs``, which puts these renders in the README: Fig. 2 as drawn and the
robust core on the built-in map (every map scene), then the generated mirrored mesh
through formula (9) with its map re-baked with the mirror flip."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tanspace.mesh.testmeshes import SHOWCASE
from tanspace.registry import role

#: the built-in map's name stem (tanspace.maps.default_map)
DEFAULT_MAP = "bricks"


@dataclass(frozen=True)
class QuickRender:
    """One render of the quick start: its folder under renders/ and its ``tanspace render`` arguments."""

    name: str
    args: tuple[str, ...]


def map_renders() -> list[QuickRender]:
    """The built-in map through Fig. 2 as drawn and through the robust core."""
    return [
        QuickRender(f"{DEFAULT_MAP}-{d.name}", ("--variant", d.name)) for d in (role("as_drawn"), role("pole_safe"))
    ]


def mesh_render(meshes: Path) -> QuickRender:
    """The showcase mesh (written into ``meshes``) through formula (9), re-baked with the mirror flip."""
    d = role("formula9")
    name = f"{SHOWCASE}-{d.name}"
    return QuickRender(name, ("--mesh", str(meshes / f"{SHOWCASE}.glb"), "--mirror-x", "--variant", d.name))
