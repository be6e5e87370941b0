"""Unique UVs (tanspace.mesh.atlas, tanspace.mesh.unique): formula (9)'s map re-baked into
an xatlas atlas where no texel serves two surface points, on the project's meshes
whose UVs today's re-bake cannot serve (overlapping islands, asymmetric mirroring, a
tiled map), and the glTF it is written as."""

import json

import numpy as np
import pytest
from PIL import Image

from tanspace.cli import main
from tanspace.mesh.asset import ChartRequest
from tanspace.mesh.camera import View
from tanspace.mesh.load import load_mesh
from tanspace.mesh.rebake import footprint_bound
from tanspace.mesh.testmeshes import TEST_MESHES, write_test_mesh
from tanspace.model import rows
from tanspace.model.f9 import implied_rotation
from tanspace.model.spec import DEFAULT
from tanspace.registry import get_design
from tanspace.render.run import model_render
from tanspace.render.scenes import CAUSES, SCENES, Request

HARD = ("overlap", "lopsided", "tiled")


@pytest.fixture(scope="module")
def assets(tmp_path_factory):
    folder = tmp_path_factory.mktemp("unique")
    return {name: write_test_mesh(name, folder) for name in (*HARD, "two_materials", "torus")}


def _scene(path, name, unique: bool, size=(160, 160)):
    t = TEST_MESHES[name]
    req = Request(
        size=size,
        mesh=path,
        mirror_x=t.mirror_x and not unique,
        view=View("perspective", *t.view),
        log=lambda _m: None,
        extra={"unique_uv": ChartRequest()} if unique else {},
    )
    return SCENES["mesh"].ready(req)


@pytest.mark.parametrize("name", HARD)
def test_unique_uv_map_within_its_derived_bound_and_50_db(assets, name):
    """robust_u and precise with the unique-UV map: the map's value at every pixel within
    the footprint bound of the truth's (tanspace.mesh.rebake.footprint_bound: the atlas's
    texels at their own points against the pixel's, the 16-bit coding, and the original
    map's bilinear resampling), except where the four texels straddle a chart's edge or
    the axis switch (counted, a few percent); no texel conflicts; at least 50 dB against
    the truth. Today's re-bake, on the same mesh, is far below it."""
    scene = _scene(assets[name]["obj"], name, True)
    unique = scene.unique
    assert unique.baked.counts["conflicting"] == 0
    today = _scene(assets[name]["obj"], name, False)
    mesh = scene.asset.mesh
    _, tri, bary, _ = scene.rig.cast((0, scene.height))
    uv1 = sum(bary[:, k : k + 1] * mesh.uv1[mesh.faces[tri, k]] for k in range(3))
    for core in ("robust_u", "precise"):
        design = get_design(core)
        band = scene.band((0, scene.height), design.blocks)
        geo = band.geo
        axis_z = band.axis.astype(bool)
        err = rows.norm(band.core_map - np.einsum("mij,mj->mi", implied_rotation(geo.n, axis_z), band.n_obj))
        bound = footprint_bound(
            unique.baked,
            mesh,
            scene.asset.frames,
            unique.content,
            uv1[:, 0],
            uv1[:, 1],
            (geo.t, geo.b, geo.n_frame),
            np.zeros(len(tri), dtype=bool),
            band.n_map,
            axis_z,
        )
        left_out = np.isin(band.cause, [CAUSES.index("island edge"), CAUSES.index("axis seam")])
        assert left_out.mean() < 0.08, f"{core}: {100 * left_out.mean():.1f}% of pixels by a chart edge or seam"
        rest = ~left_out & (band.cause != CAUSES.index("pole"))
        worst = int(np.argmax(err[rest] - bound[rest]))
        assert (err[rest] <= bound[rest]).all(), (
            f"{core}: error {err[rest][worst]:.3g} above its bound {bound[rest][worst]:.3g}"
        )
        assert np.median(bound[rest]) < 0.01  # not vacuous: a hundredth of a unit vector
        psnr = model_render(scene, design, DEFAULT)["psnr_db"]
        before = model_render(today, design, DEFAULT)["psnr_db"]
        assert psnr >= 50.0, f"{core}: {psnr:.1f} dB with unique UVs"
        assert psnr > before + 5.0, f"{core}: {psnr:.1f} dB with unique UVs, {before:.1f} dB re-baked today"


def test_unique_uv_file_loads_everywhere_and_renders_as_in_memory(assets, tmp_path, capsys):
    """`rebake --unique-uv` writes a .glb that trimesh and pygltflib load with both UV sets
    and the map on texCoord 1; tanspace reads back exactly the geometry the in-memory path
    renders; and `render --mesh` of the file (through the RTL) draws the in-memory
    `render --unique-uv` images, saying which map each core used."""
    import pygltflib
    import trimesh

    src = assets["two_materials"]["obj"]
    out = tmp_path / "u"
    assert main(["rebake", "--mesh", str(src), "--unique-uv", "--out", str(out)]) == 0
    glb = out / "two_materials.glb"
    man = json.loads((out / "rebake.json").read_text())
    assert man["kind"] == "unique-uv" and man["counts"]["conflicting"] == 0
    doc = pygltflib.GLTF2().load(str(glb))
    assert len(doc.materials) == 2
    for mat, prim in zip(doc.materials, doc.meshes[0].primitives, strict=True):
        assert mat.normalTexture.texCoord == 1
        ours = mat.extras["tanspace"]
        assert ours["texCoord"] == 1 and ours["original"]["texCoord"] == 0
        assert prim.attributes.TEXCOORD_0 is not None and prim.attributes.TEXCOORD_1 is not None
        assert prim.attributes.TANGENT is not None
    scene = trimesh.load(str(glb), force="scene")
    geom = list(scene.geometry.values())
    assert sum(len(g.faces) for g in geom) == load_mesh(src).triangles
    assert all(getattr(g.visual, "uv", None) is not None for g in geom)
    capsys.readouterr()
    # the file as read, against the mesh the in-memory path renders
    back = _scene(glb, "two_materials", False)
    here = _scene(src, "two_materials", True)
    for field in ("positions", "normals", "uv", "uv1", "tangents", "faces", "face_material"):
        np.testing.assert_array_equal(getattr(back.asset.mesh, field), getattr(here.asset.mesh, field), field)
    np.testing.assert_array_equal(back.unique.baked.robust, here.unique.baked.robust)
    np.testing.assert_array_equal(back.unique.baked.axis, here.unique.baked.axis)
    np.testing.assert_array_equal(back.unique.baked.coverage, here.unique.baked.coverage)
    # both through the RTL
    common = ["render", "--variant", "robust_u", "--sim", "verilator", "--size", "64x48", "--out", str(tmp_path)]
    assert main([*common, "--mesh", str(glb), "--name", "file"]) == 0
    said = capsys.readouterr().err
    assert "TEXCOORD_1" in said and "TEXCOORD_0" in said
    assert main([*common, "--mesh", str(src), "--unique-uv", "--name", "memory"]) == 0
    for image in ("rtl", "truth", "tbn_float"):
        a = np.asarray(Image.open(tmp_path / "file" / "mesh" / f"{image}.png"))
        b = np.asarray(Image.open(tmp_path / "memory" / "mesh" / f"{image}.png"))
        np.testing.assert_array_equal(a, b, image)
    stats = json.loads((tmp_path / "file" / "mesh" / "stats.json").read_text())
    assert stats["mismatches"] == 0 and stats["unique_uv"] and stats["conflicting_texel_frac"] == 0


def test_the_atlas_keeps_the_original_density(assets):
    """By default no triangle gets fewer texels per unit of length in the atlas than its
    material's original map gave it; --atlas-size N makes an N x N atlas."""
    from tanspace.mesh.atlas import chart

    for name in ("overlap", "two_materials"):
        mesh = load_mesh(assets[name]["obj"])
        sizes = [(256, 256)] * len(mesh.materials)
        atlas = chart(mesh, sizes)
        assert atlas.least_density_ratio >= 1.0
        fixed = chart(mesh, sizes, size=512)
        assert (fixed.width, fixed.height) == (512, 512)
        assert 0.0 <= fixed.uv.min() and fixed.uv.max() <= 1.0


def test_unique_uv_bad_input_is_one_line(tmp_path, capsys, assets):
    """A mesh xatlas cannot chart (every triangle of zero area), --unique-uv with
    --mirror-x, the atlas options without --unique-uv: one line each, exit 2."""

    def refused(*argv) -> str:
        code = main([str(a) for a in argv])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and err[-1].startswith("tanspace: error:"), err
        assert not any("Traceback" in line for line in err), err
        return err[-1]

    flat = tmp_path / "flat.obj"
    flat.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\nf 3/3 2/2 1/1\n")
    mtl_map = assets["torus"]["map"]
    msg = refused("rebake", "--mesh", flat, "--normal-map", mtl_map, "--unique-uv", "--out", tmp_path / "o")
    assert "flat.obj" in msg and "zero area" in msg
    src = assets["torus"]["obj"]
    assert "no texel of a unique UV set is shared" in refused(
        "rebake", "--mesh", src, "--unique-uv", "--mirror-x", "--out", tmp_path / "o"
    )
    assert "needs --unique-uv" in refused("rebake", "--mesh", src, "--texels-per-unit", "100", "--out", tmp_path / "o")
    assert "give one" in refused(
        "rebake", "--mesh", src, "--unique-uv", "--size", "512", "--texels-per-unit", "9", "--out", tmp_path / "o"
    )
    assert "needs --mesh" in refused("render", "--unique-uv", "--out", tmp_path / "r")
    assert not (tmp_path / "o").exists() and not (tmp_path / "r").exists()
