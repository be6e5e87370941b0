"""MikkTSpace against Blender, an oracle outside tanspace: ``calc_tangents()`` of Blender 5.0
(bpy, in .venv-blender) corner by corner on meshes built to exercise every rule
(tanspace.mesh.rulemeshes) and on the render test meshes, through ``tanspace frames``;
and Cycles' object-space normal bake against ``tanspace rebake --object-space``.

Blender's OBJ importer stores a file's normals in a 16-bit encoding (up to 0.034
degrees off them on these meshes); the oracle gives its MikkTSpace the file's normals
as float custom normals instead, so that both sides start from the same numbers.
Without bpy the comparisons skip with one line; with TS_REQUIRE_BLENDER=1 (CI) they
fail instead."""

import os

import numpy as np
import pytest

from tanspace.cli import main
from tanspace.maps import read_png16
from tanspace.mesh import blender
from tanspace.mesh.corners import read_corner_table
from tanspace.mesh.frames import mesh_frames
from tanspace.mesh.load import load_mesh
from tanspace.mesh.mikktspace import mikktspace
from tanspace.mesh.rebake import rasterize
from tanspace.mesh.rulemeshes import RULE_MESHES, write_rule_mesh
from tanspace.mesh.testmeshes import TEST_MESHES, write_test_mesh

TANGENT_DEG = 0.01  # every corner's tangent within this of Blender's
IMPORT_NORMAL_DEG = 0.05  # Blender's importer's own 16-bit normals, against the file's
BAKE_P99_DEG = 0.05  # the decode against Cycles' bake, texels a single triangle covers
BAKED = ("torus", "seam")


def _need_blender() -> None:
    if not blender.available():
        why = str(blender.BlenderMissing.__doc__)
        try:
            blender.blender_python()
        except blender.BlenderMissing as exc:
            why = str(exc)
        if os.environ.get("TS_REQUIRE_BLENDER") == "1":
            pytest.fail(f"TS_REQUIRE_BLENDER=1 but {why}")
        pytest.skip(why)


@pytest.fixture(scope="module")
def oracle(tmp_path_factory):
    """Every mesh written, its frames written by `tanspace frames`, and Blender run once
    over them all: {name: (obj path, our table, Blender's arrays)}, and the bakes."""
    _need_blender()
    folder = tmp_path_factory.mktemp("mikk")
    meshes = {name: write_rule_mesh(name, folder / "rules") for name in RULE_MESHES}
    assets = {name: write_test_mesh(name, folder / "assets") for name in TEST_MESHES}
    meshes.update({name: paths["obj"] for name, paths in assets.items()})
    jobs = [{"kind": "tangents", "obj": str(p), "out": str(folder / f"{n}.blender.npz")} for n, p in meshes.items()]
    for name in BAKED:
        jobs.append(
            {
                "kind": "bake",
                "obj": str(assets[name]["obj"]),
                "map": str(assets[name]["map"]),
                "size": 256,
                "out": str(folder / f"{name}.bake.npz"),
            }
        )
    blender.run_oracle(jobs)
    out = {}
    for name, path in meshes.items():
        table = folder / f"{name}.frames.npz"
        assert main(["frames", "--mesh", str(path), "--out", str(table)]) == 0
        out[name] = (path, read_corner_table(table), dict(np.load(folder / f"{name}.blender.npz")))
    bakes = {name: np.load(folder / f"{name}.bake.npz")["rgb"].astype(np.float64) for name in BAKED}
    return out, bakes, assets, folder


def _angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Degrees between rows (0 where both are the same vector, zero included)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    cos = (a * b).sum(1) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300)
    ang = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return np.where((a == b).all(1), 0.0, ang)


ALL = [*RULE_MESHES, *TEST_MESHES]


@pytest.mark.parametrize("name", ALL)
def test_frames_match_blender_corner_by_corner(oracle, name):
    """`tanspace frames`' tangent, sign and normal of every face corner against Blender's
    calc_tangents() on the same file (an n-gon's corners against each of the corners
    Blender's own triangulation made of it)."""
    _, ours, theirs = oracle[0][name]
    c = theirs["corner"]
    assert np.array_equal(np.unique(c), np.arange(int(ours["corners"]))), "Blender lost or added a corner"
    t_err = _angle_deg(ours["tangent"][c], theirs["tangent"])
    worst = int(np.argmax(t_err))
    assert t_err.max() <= TANGENT_DEG, (
        f"{name}: corner {c[worst]} (face {ours['face'][c[worst]]}): tangent {t_err[worst]:.3g} deg from Blender's"
    )
    assert np.array_equal(ours["sign"][c], theirs["sign"]), f"{name}: a bitangent sign differs"
    assert _angle_deg(ours["normal"][c], theirs["normal"]).max() <= TANGENT_DEG
    np.testing.assert_allclose(ours["position"][c], theirs["position"], atol=1e-6)
    np.testing.assert_allclose(ours["uv"][c], theirs["uv"], atol=1e-6)
    # what the importer did to the normals on its own, measured (the comparison above does
    # not use it): within its 16-bit encoding, except on faces with two equal positions,
    # whose normal space it cannot build (its normals there are 11 to 16 degrees off, not unit)
    mesh = load_mesh(oracle[0][name][0])
    p = mesh.positions[mesh.corners]
    face = ours["face"]
    start = mesh.poly_start
    repeated = np.zeros(mesh.polygons, dtype=bool)
    for i in range(int(mesh.poly_size.max())):
        for j in range(i + 1, int(mesh.poly_size.max())):
            ok = mesh.poly_size > j
            pi, pj = p[np.minimum(start + i, len(p) - 1)], p[np.minimum(start + j, len(p) - 1)]
            repeated |= ok & (pi == pj).all(1)
    fine = ~repeated[face]
    assert _angle_deg(ours["normal"][fine], theirs["import_normal"][fine]).max() <= IMPORT_NORMAL_DEG


@pytest.mark.parametrize("name", [n for n in ALL if n != "ngons"])
def test_mikktspace_is_bit_exact_on_blenders_own_inputs(oracle, name):
    """Fed Blender's own faces, positions, normals and UVs (float32), tanspace's MikkTSpace
    gives Blender's tangents and signs bit for bit (its float32 arithmetic follows the
    reference's order of operations). The n-gons are left out: Blender's triangulation
    of them has corners of its own."""
    _, _, theirs = oracle[0][name]
    ts = mikktspace(theirs["position"], theirs["normal"], theirs["uv"], theirs["face_size"])
    np.testing.assert_array_equal(ts.tangent, theirs["tangent"])
    np.testing.assert_array_equal(ts.sign, theirs["sign"])


def test_the_rule_meshes_exercise_their_rules(oracle):
    """Each rule mesh holds the case it is named for (else its comparison proves little)."""
    loaded = {name: load_mesh(oracle[0][name][0]) for name in RULE_MESHES}
    frames = {name: mesh_frames(m) for name, m in loaded.items()}

    def welded(mesh):  # corners equal in position, normal and UV, as MikkTSpace welds them
        f = mesh_frames(mesh)
        key = np.concatenate([mesh.positions[mesh.corners], f.normals, mesh.uv[mesh.corners]], axis=1)
        return np.unique(key.astype(np.float32), axis=0, return_inverse=True)[1].reshape(-1), f

    # mirror seam: welded vertices whose corners take both signs (split, one group a side)
    w, f = welded(loaded["mirror_seam"])
    both = [g for g in np.unique(w) if len(np.unique(f.signs[w == g])) == 2]
    assert len(both) >= 5
    # irregular: corner angles in the normal's plane differ from the raw ones by degrees
    m = loaded["irregular"]
    p, n = m.positions[m.faces], m.normals[m.faces]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    raw = np.degrees(np.arccos((e1 * e2).sum(1) / np.linalg.norm(e1, axis=1) / np.linalg.norm(e2, axis=1)))
    proj = lambda v: v - n[:, 0] * (v * n[:, 0]).sum(1, keepdims=True)  # noqa: E731
    a, b = proj(e1), proj(e2)
    projected = np.degrees(np.arccos((a * b).sum(1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)))
    assert np.abs(projected - raw).max() > 2.0
    # welds: one welded vertex with two different tangents (the bow tie's two fans), and
    # corners of distinct vertices with equal values sharing one tangent
    w, f = welded(loaded["welds"])
    split = [g for g in np.unique(w) if len(np.unique(f.tangents[w == g], axis=0)) > 1]
    assert len(split) >= 1
    vertex = loaded["welds"].corners
    joined = [g for g in np.unique(w) if len(np.unique(vertex[w == g])) > 1]
    assert len(joined) >= 4
    # degenerate: zero UV area, equal positions, a quad with one degenerate triangle, corners left the default
    fd = frames["degenerate"]
    assert fd.degenerate_uv >= 3 and fd.degenerate >= 4 and fd.inherited >= 6
    # quads: both UV diagonals chosen, a tie, and a quad whose two triangles wind opposite ways in UV
    m = loaded["quads"]
    quad = np.flatnonzero(m.poly_size == 4)
    start = m.poly_start[quad]
    uv = m.uv[m.corners].astype(np.float32)
    d02 = ((uv[start + 2] - uv[start]) ** 2).sum(1)
    d13 = ((uv[start + 3] - uv[start + 1]) ** 2).sum(1)
    assert (d02 < d13).any() and (d13 < d02).any() and (d02 == d13).any()

    def area(i, j, k):  # twice the signed UV area of corners i, j, k of every quad
        a, b = uv[start + j] - uv[start + i], uv[start + k] - uv[start + i]
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

    split02 = d02 < d13  # (no folded quad is a tie)
    first = np.where(split02, area(0, 1, 2), area(0, 1, 3))
    second = np.where(split02, area(0, 2, 3), area(1, 2, 3))
    assert ((first > 0) != (second > 0)).sum() >= 2
    # ngons: polygons of 5 and more corners
    assert (loaded["ngons"].poly_size > 4).sum() >= 4


@pytest.mark.parametrize("name", BAKED)
def test_cycles_bake_matches_the_decode(oracle, name, tmp_path):
    """Cycles' object-space normal bake of the mesh's tangent-space map (a Normal Map node
    feeding a Diffuse BSDF) against `tanspace rebake --object-space` (16-bit), texel by
    texel where a single triangle covers the texel."""
    bakes, assets = oracle[1], oracle[2]
    out = tmp_path / "obj"
    assert main(["rebake", "--mesh", str(assets[name]["obj"]), "--object-space", "--out", str(out)]) == 0
    png = out / f"{name}_normal.object.png"
    ours = read_png16(png, png.read_bytes()).astype(np.float64) / 65535.0 * 2.0 - 1.0
    theirs = bakes[name] * 2.0 - 1.0
    mesh = load_mesh(assets[name]["obj"])
    h, w = ours.shape[:2]
    texel = np.concatenate([t for t, _, _ in rasterize(mesh, np.arange(mesh.triangles), (h, w))])
    once = np.flatnonzero(np.bincount(texel, minlength=h * w) == 1)
    assert once.size > 0.5 * h * w * (0.9 if name == "seam" else 1.0)
    err = _angle_deg(ours.reshape(-1, 3)[once], theirs.reshape(-1, 3)[once])
    assert np.percentile(err, 99) <= BAKE_P99_DEG, f"{name}: p99 {np.percentile(err, 99):.3g} deg"
    assert np.median(err) <= BAKE_P99_DEG / 2


def test_gltf_tangents_are_used_as_given(tmp_path):
    """A glTF with TANGENT keeps it: the frames are the file's xyz (float32, as stored,
    not re-orthogonalised) and w's sign, whatever MikkTSpace would give."""
    from tanspace.mesh.write import write_gltf

    mesh = RULE_MESHES["irregular"].build()
    rng = np.random.default_rng(1)
    tan = rng.normal(size=(mesh.vertices, 3)) * 0.3 + [1.0, 0.0, 0.0]
    w = np.where(rng.random(mesh.vertices) < 0.3, -1.0, 1.0)
    mesh.tangents = np.concatenate([tan, w[:, None]], axis=1)
    write_gltf(tmp_path / "t.gltf", mesh, {}, tangents=True)
    back = load_mesh(tmp_path / "t.gltf")
    f = mesh_frames(back)
    assert f.tangents_from_file
    np.testing.assert_array_equal(f.tangents, tan.astype(np.float32).astype(np.float64)[back.corners])
    np.testing.assert_array_equal(f.signs, w[back.corners])
