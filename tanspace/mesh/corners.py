"""A mesh's tangent frames per face corner, as ``tanspace frames`` writes them: what a user
holds against their engine's tangents.

One row per face corner, faces in the file's order (an OBJ's ``f`` lines; a glTF's
triangles, primitive by primitive in the scene's node order) and corners in each
face's order:

* ``face`` (int64): the face's index; ``corner`` (int64): the corner's within it
* ``position`` (C, 3): in the mesh's own axes (glTF node transforms applied)
* ``uv`` (C, 2): as tanspace reads it, v up (an OBJ's ``vt``; glTF's (U, 1 - V))
* ``normal`` (C, 3): unit, the file's (or computed, where it has none)
* ``tangent`` (C, 3): MikkTSpace's unit tangent (or the file's TANGENT as stored)
* ``sign`` (C,): the bitangent sign, +1 or -1: B = sign N x T

and the counts ``corners`` and ``faces``. ``.npz`` (NumPy) for any mesh; ``.json``
(the same keys, lists of numbers) for a small one.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tanspace.mesh.frames import Frames
from tanspace.mesh.load import Mesh

#: the most corners a .json table takes (about 200 bytes each as text)
JSON_MAX_CORNERS = 100_000
SUFFIXES = (".npz", ".json")


def corner_table(mesh: Mesh, frames: Frames) -> dict[str, np.ndarray]:
    """The table of the module docstring."""
    size = mesh.poly_size
    face = np.repeat(np.arange(size.size, dtype=np.int64), size)
    corner = np.arange(len(mesh.corners), dtype=np.int64) - np.repeat(mesh.poly_start, size)
    v = mesh.corners
    return {
        "face": face,
        "corner": corner,
        "position": mesh.positions[v],
        "uv": mesh.uv[v],
        "normal": frames.normals,
        "tangent": frames.tangents,
        "sign": frames.signs,
        "corners": np.int64(len(v)),
        "faces": np.int64(size.size),
    }


def write_corner_table(path: Path, table: dict[str, np.ndarray]) -> None:
    """Write ``table`` as .npz or .json (by ``path``'s suffix); ValueError naming the
    path for another suffix, or a .json of more than JSON_MAX_CORNERS corners."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in SUFFIXES:
        path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".npz":
        tmp = path.with_name(f".{path.name}.part.npz")
        np.savez(tmp, **table)
        tmp.replace(path)
    elif suffix == ".json":
        n = int(table["corners"])
        if n > JSON_MAX_CORNERS:
            raise ValueError(
                f"{path}: {n:,} face corners; a .json table takes at most {JSON_MAX_CORNERS:,}: write .npz instead"
            )
        doc = {k: (v.tolist() if isinstance(v, np.ndarray) and v.ndim else int(v)) for k, v in table.items()}
        tmp = path.with_name(f".{path.name}.part")
        tmp.write_text(json.dumps(doc) + "\n")
        tmp.replace(path)
    else:
        raise ValueError(f"{path}: unknown table format {suffix or '(no suffix)'}; expected one of {SUFFIXES}")


def read_corner_table(path: Path) -> dict[str, np.ndarray]:
    """A table :func:`write_corner_table` wrote, as arrays."""
    path = Path(path)
    if path.suffix.lower() == ".npz":
        with np.load(path) as data:
            return {k: data[k] for k in data.files}
    return {k: np.asarray(v) for k, v in json.loads(path.read_text()).items()}
