"""Meshes: the loaders, the frames, the re-bake and mesh renders, on the project's own
generated meshes (tanspace.mesh.testmeshes); bad mesh files, one line each."""

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tanspace.cli import main
from tanspace.mesh.camera import View
from tanspace.mesh.frames import mesh_frames, point_frames, uv_winding
from tanspace.mesh.load import MeshError, load_mesh
from tanspace.mesh.rebake import footprint_bound
from tanspace.mesh.rulemeshes import RULE_MESHES
from tanspace.mesh.testmeshes import TEST_MESHES, write_test_mesh
from tanspace.model import rows
from tanspace.model.bounds import f9_bound_lsb, f9_unsaturated, rsqrt_newton_delta, tbn_bound_lsb, tbn_decode_gap
from tanspace.model.f9 import f9_float, implied_rotation
from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import dequantize
from tanspace.model.spec import DEFAULT
from tanspace.model.tbn import tbn_fixed, tbn_float
from tanspace.registry import get_design
from tanspace.render.run import quantized, rtl_vectors, scene_inputs
from tanspace.render.scenes import CAUSES, SCENES, Request

#: the render test meshes most of this file works on (the others: assets_more)
BASIC = ("torus", "mirrored", "seam")


@pytest.fixture(scope="session")
def assets(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes")
    return {name: write_test_mesh(name, folder) for name in BASIC}


@pytest.fixture(scope="session")
def assets_more(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes_more")
    return {name: write_test_mesh(name, folder) for name in TEST_MESHES if name not in BASIC}


@pytest.fixture(scope="session")
def all_assets(assets, assets_more):
    return {**assets, **assets_more}


# ---- loaders and frames ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(TEST_MESHES))
def test_obj_and_gltf_give_the_same_mesh_and_frames(all_assets, name):
    """The three files of one mesh load to the same vertices, UVs (glTF's V flipped
    back) and normals (glTF stores float32), and so the same tangent frames."""
    assets = all_assets
    meshes = {kind: load_mesh(assets[name][kind]) for kind in ("obj", "gltf", "glb")}
    frames = {kind: mesh_frames(m) for kind, m in meshes.items()}
    ref, fref = meshes["obj"], frames["obj"]
    for kind in ("gltf", "glb"):
        m, f = meshes[kind], frames[kind]
        np.testing.assert_equal(m.faces, ref.faces)
        np.testing.assert_allclose(m.positions, ref.positions, atol=1e-6)
        np.testing.assert_allclose(m.uv, ref.uv, atol=1e-6)
        np.testing.assert_allclose(f.normals, fref.normals, atol=1e-6)
        np.testing.assert_allclose(f.tangents, fref.tangents, atol=1e-5)
        np.testing.assert_equal(f.signs, fref.signs)
    assert meshes["glb"].materials[0].map_data is not None  # embedded, not a file
    assert meshes["gltf"].materials[0].map_path == assets[name]["map"]


def test_uv_conventions(tmp_path):
    """OBJ's v and glTF's V run opposite ways: a vertex at the top row of the map has
    v = 1 in the OBJ and V = 0 in the glTF, and both load as v = 1 (v up)."""
    (tmp_path / "q.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\n")
    obj = load_mesh(tmp_path / "q.obj")
    from tanspace.mesh.write import write_gltf

    write_gltf(tmp_path / "q.gltf", obj, {})
    raw = json.loads((tmp_path / "q.gltf").read_text())
    acc = raw["accessors"][raw["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]]
    data = (tmp_path / "q.bin").read_bytes()
    view = raw["bufferViews"][acc["bufferView"]]
    stored = np.frombuffer(data[view["byteOffset"] : view["byteOffset"] + view["byteLength"]], "<f4").reshape(-1, 2)
    np.testing.assert_allclose(stored[:, 1], 1.0 - obj.uv[:, 1])  # the file holds glTF's V
    np.testing.assert_allclose(load_mesh(tmp_path / "q.gltf").uv, obj.uv)
    # sampling: v = 1 reads the top row of the image
    from tanspace.maps import sample_bilinear

    img = np.zeros((4, 4, 3))
    img[..., 2] = 1.0
    img[0] = [0.6, 0.0, 0.8]  # the top row
    top = sample_bilinear(img, np.array([0.375]), np.array([1.0 - 0.125]))
    np.testing.assert_allclose(top[0], [0.6, 0.0, 0.8])


def test_seam_meshs_zero_uv_triangle_has_its_neighbours_handedness(assets):
    """The seam mesh's zero-UV-area triangle shares no welded edge with its neighbours
    (its three UVs sit on one corner's), so no MikkTSpace group reaches it: its corners
    keep the default frame, T = (1, 0, 0) with sign -1, as Blender leaves them
    (tests/test_mikktspace.py). That sign is its neighbours' (the cylinder's UVs wind
    the other way round every triangle): the handedness does not flip on that triangle
    (the old inheritance gave it +1 against their -1, mirroring the map's x there)."""
    mesh = load_mesh(assets["seam"]["obj"])
    f = mesh_frames(mesh)
    assert f.degenerate_uv == 1 and f.inherited == 3
    tri = int(np.flatnonzero(uv_winding(mesh) == 0)[0])
    own = mesh.face_corner[tri]
    np.testing.assert_equal(f.tangents[own], np.tile([1.0, 0.0, 0.0], (3, 1)))
    np.testing.assert_equal(f.signs[own], -1.0)
    others = np.setdiff1d(np.arange(len(mesh.corners)), own)
    np.testing.assert_equal(f.signs[others], -1.0)


def test_bitangent_follows_dp_dv(all_assets):
    """B (sign N x T, as the decode builds it at each triangle's centre) points along the
    triangle's own dP/dv, from its positions and UVs alone, on every triangle with a UV
    area of its own: a handedness reversed everywhere would point it the other way."""
    for name in TEST_MESHES:
        mesh = load_mesh(all_assets[name]["obj"])
        f = mesh_frames(mesh)
        good = np.flatnonzero(f.uv_winding != 0)
        _, b, _ = point_frames(mesh, f, good, np.full((good.size, 3), 1.0 / 3.0))
        p, uv = mesh.positions[mesh.faces[good]], mesh.uv[mesh.faces[good]]
        e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        d1, d2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
        det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        dp_dv = (e2 * d1[:, :1] - e1 * d2[:, :1]) / det[:, None]
        cos = rows.dot(b, dp_dv) / (rows.norm(b) * rows.norm(dp_dv))
        assert (cos > 0.5).all(), f"{name}: B against dP/dv down to cos {cos.min():.3f}"


def test_zero_uv_triangle_reached_takes_its_neighbours_tangent():
    """A zero-UV-area triangle that shares a welded edge with good neighbours (the rule
    mesh ``degenerate``: collinear UVs) has no tangent of its own: its two corners on
    that edge take exactly the tangent and sign of the neighbour's corners at the same
    vertices (their group's), not some direction perpendicular to N."""
    mesh = RULE_MESHES["degenerate"].build()
    f = mesh_frames(mesh)
    zero = np.flatnonzero(uv_winding(mesh) == 0)
    checked = 0
    for tri in zero:
        for i in range(3):
            a, b = mesh.faces[tri, i], mesh.faces[tri, (i + 1) % 3]
            across = [k for k in range(mesh.triangles) if k != tri and {a, b} <= set(mesh.faces[k].tolist())]
            for k in across:
                for vert in (a, b):
                    mine = mesh.face_corner[tri, list(mesh.faces[tri]).index(vert)]
                    theirs = mesh.face_corner[k, list(mesh.faces[k]).index(vert)]
                    np.testing.assert_array_equal(f.tangents[mine], f.tangents[theirs])
                    assert f.signs[mine] == f.signs[theirs]
                    checked += 1
    assert checked == 4, "the rule mesh's two collinear-UV triangles each share one edge"


def test_computed_tangents_follow_the_uvs(assets):
    """Where the UV frame is known in closed form (the torus: T along the major circle,
    B around the tube), the computed tangents are it, up to the mesh's facets."""
    mesh = load_mesh(assets["torus"]["obj"])
    f = mesh_frames(mesh)
    phi = mesh.uv[mesh.corners, 0] * 2 * np.pi
    t_exact = np.stack([-np.sin(phi), np.cos(phi), 0 * phi], axis=1)
    assert np.degrees(np.arccos(np.clip(rows.dot(f.tangents, t_exact), -1, 1))).max() < 3.0
    assert (f.signs == f.signs[0]).all()


def test_shaded_points_lie_on_their_pixels_rays(assets):
    """The point each pixel is shaded at (its triangle's vertices weighted by the
    barycentrics the camera hands the scene) lies on that pixel's ray, in front of the
    camera, for both cameras: barycentrics given to the wrong vertices move it off."""
    from tanspace.mesh.camera import Rig

    mesh = load_mesh(assets["torus"]["obj"])
    for camera in ("perspective", "ortho"):
        rig = Rig(View(camera, 20.0, 50.0), mesh.positions, mesh.faces, 64, 48)
        mask, tri, bary, _ = rig.cast((0, 48))
        o, d = rig.rays((0, 48))
        o, d = o[mask.ravel()], d[mask.ravel()]
        vi = mesh.faces[tri]
        p = sum(bary[:, k : k + 1] * mesh.positions[vi[:, k]] for k in range(3))
        off = rows.norm(rows.cross(p - o, d))
        assert tri.size > 500 and off.max() < 1e-9 * rig.radius, f"{camera}: a shaded point {off.max():.3g} off its ray"
        assert (rows.dot(p - o, d) > 0).all()


# ---- the re-bake ------------------------------------------------------------------------------------------


def _scene(path: Path, mirror_x: bool, view=(30.0, 20.0), size=(160, 160)):
    req = Request(size=size, mesh=path, mirror_x=mirror_x, view=View("perspective", *view), log=lambda _m: None)
    return SCENES["mesh"].ready(req)


def test_mirror_flip_removes_the_mirrored_meshs_conflicts(assets):
    """Every covered texel of the mirrored mesh serves both halves; without the flip
    nearly each conflicts (all but those whose n'x is within a quarter degree of 0), with
    it none does (the halves are exact mirror images across x = 0)."""
    plain = _scene(assets["mirrored"]["obj"], False).baked[0].counts
    flipped = _scene(assets["mirrored"]["obj"], True).baked[0].counts
    assert plain["shared"] == plain["covered"] > 40_000
    assert plain["conflicting"] > 0.95 * plain["shared"]
    assert flipped["conflicting"] == 0 and flipped["conflicting_without_flip"] == plain["conflicting"]


def _dot_errors(scene):
    """Per shaded dot product (L then H per pixel) with pipe's bit-exact model: the
    error against the truth (the map's MikkTSpace decode, shaded in object space), its
    derived bound, and the error with the original map; with each pixel's cause."""
    spec, pipe = DEFAULT, get_design("pipe")
    band = scene.band((0, scene.height), pipe.blocks)
    geo = band.geo
    inp = scene_inputs(geo, band.axis)
    vec = rtl_vectors(inp, pipe, spec, quantized(inp, spec))
    out_q, detail = f9_fixed(vec["A"], vec["N"], spec, detail=True)
    out = dequantize(out_q, spec.frac_bits)
    assert f9_unsaturated(detail, out_q, spec)[np.repeat(band.cause, 2) == 0].all()
    # the transform: the model's derived bound against formula (9) on the quantised
    # inputs, plus what quantising the inputs moves (computed exactly in float64)
    rot = implied_rotation(geo.n)
    ref_q = f9_float(dequantize(vec["A"], spec.frac_bits), dequantize(vec["N"], spec.frac_bits))
    e_transform = np.linalg.norm(f9_bound_lsb(vec["N"], spec, ref_q), axis=1) * spec.lsb
    e_transform += rows.norm(ref_q - np.einsum("mij,mj->mi", np.repeat(rot, 2, 0), inp.a))
    # the map: the re-bake's derived footprint bound
    frames, mesh = scene.asset.frames, scene.asset.mesh
    tri = scene.rig.cast((0, scene.height))[1]
    flip = scene.mirror_x & (frames.uv_winding[tri] < 0)
    cmap = scene.asset.maps[0]
    w = cmap.shape[1]
    e_map = footprint_bound(
        scene.baked[0],
        mesh,
        frames,
        lambda texel, _f, _b: cmap[texel // w, texel % w],
        geo.u,
        geo.v,
        (geo.t, geo.b, geo.n_frame),
        flip,
        band.n_map,
    )
    truth = rows.dot(np.repeat(band.n_obj, 2, 0), inp.a)
    err = np.abs(rows.dot(np.repeat(band.core_map, 2, 0), out) - truth)
    bound = np.repeat(e_map, 2) * rows.norm(out) + e_transform
    err_original = np.abs(rows.dot(np.repeat(band.n_map, 2, 0), out) - truth)
    # the map's own error: the value shaded with (n'x flipped where the renderer flips it)
    # against the truth's, in formula (9)'s frame
    map_err = rows.norm(band.core_map - np.einsum("mij,mj->mi", rot, band.n_obj))
    return err, bound, err_original, np.repeat(band.cause, 2), map_err, e_map


@pytest.mark.parametrize("name, mirror_x, view", [("mirrored", True, (30, 20)), ("torus", False, (20, 50))])
def test_rebaked_map_shades_within_the_derived_bounds(assets, name, mirror_x, view):
    """Formula (9) (pipe's bit-exact model) with the re-baked map shades every pixel
    whose texels are unshared, inside an island and away from the pole within the
    derived bounds of the truth (the map's MikkTSpace decode): |n' . L' - n_obj . L| <=
    (footprint bound) |L'| + (the model's bound) + (input quantisation), for L and H.
    The original map, fed to the same core, is off by far more."""
    scene = _scene(assets[name]["obj"], mirror_x, view)
    err, bound, err_original, cause, map_err, e_map = _dot_errors(scene)
    other = cause == CAUSES.index("other")
    # the footprint bound on the map's value itself holds, and is near tight: the error
    # reaches most of it somewhere (a bound of half its size would fail)
    ordinary = cause[::2] == CAUSES.index("other")
    ratio = map_err[ordinary] / e_map[ordinary]
    assert (ratio <= 1.0).all(), f"the map's error reaches {ratio.max():.3f} of its footprint bound"
    assert ratio.max() > 0.6, f"the footprint bound is loose: the error reaches {ratio.max():.3f} of it at most"
    assert other.mean() > 0.8, "the test mesh's view must be mostly of ordinary pixels"
    worst = np.argmax(err[other] - bound[other])
    assert (err[other] <= bound[other]).all(), (
        f"error {err[other][worst]:.3g} above its bound {bound[other][worst]:.3g}"
    )
    assert np.median(bound[other]) < 0.05  # not a vacuous bound: 0.05 is 3 degrees of a unit dot product
    assert err[other].max() < 0.02
    # the original map: the frame mismatch, measured (median, max |error| of the dot products)
    assert np.median(err_original[other]) > 10 * np.median(err[other])
    assert err_original[other].max() > 0.3


@pytest.mark.parametrize("name, view", [("torus", (20, 50)), ("mirrored", (30, 20))])
def test_tbn_on_the_mikktspace_frame_within_its_derived_bound(assets, name, view):
    """The TBN core (its bit-exact model), given the frame a renderer has (interpolated T,
    B = sign N x T, N: not orthonormal) and shaded with the original map, against the
    truth (the map's MikkTSpace decode): within the fixed model's bound against float
    TBN on the quantised inputs, what quantising the inputs moves (computed exactly), and
    the derived gap of TBN's shading from the decode's (model/bounds.py, tbn_decode_gap)."""
    spec, tbn = DEFAULT, get_design("tbn")
    scene = _scene(assets[name]["obj"], False, view)
    band = scene.band((0, scene.height), tbn.blocks)
    inp = scene_inputs(band.geo, band.axis)
    q = quantized(inp, spec)
    vec = rtl_vectors(inp, tbn, spec, q)
    out_q, det = tbn_fixed(vec["A"], vec["T"], vec["B"], vec["N"], spec, detail=True)
    out = dequantize(out_q, spec.frac_bits)
    d = lambda x: dequantize(x, spec.frac_bits)  # noqa: E731
    ref_q = tbn_float(d(vec["A"]), d(vec["T"]), d(vec["B"]), d(vec["N"]))
    s = np.repeat(band.n_map, 2, 0)
    truth = rows.dot(np.repeat(band.n_obj, 2, 0), inp.a)
    e_fixed = np.linalg.norm(tbn_bound_lsb(det["v"], ref_q, spec, rsqrt_newton_delta(spec)), axis=1) * spec.lsb
    e_input = np.abs(rows.dot(s, ref_q - tbn_float(inp.a, inp.t, inp.b, inp.n_tbn)))
    gap = tbn_decode_gap(inp.t, inp.b, inp.n_tbn, truth)
    err = np.abs(rows.dot(s, out) - truth)
    bound = e_fixed + e_input + gap
    worst = int(np.argmax(err - bound))
    assert (err <= bound).all(), f"error {err[worst]:.3g} above its bound {bound[worst]:.3g}"
    # the gap is real on a mesh (the frame is not orthonormal) and the bound not vacuous
    assert gap.max() > 1e-4 and np.median(bound) < 0.01


def test_rebake_cli_and_render_with_maps(assets, tmp_path, capsys):
    """`tanspace rebake` writes the maps and rebake.json; `render --maps` reads them and
    renders what an in-memory re-bake renders."""
    mesh = assets["mirrored"]["glb"]
    assert main(["rebake", "--mesh", str(mesh), "--mirror-x", "--out", str(tmp_path / "baked")]) == 0
    man = json.loads((tmp_path / "baked" / "rebake.json").read_text())
    stem = man["maps"][0]["stem"]
    for suffix in ("f9", "robust", "axis", "coverage"):
        assert (tmp_path / "baked" / f"{stem}.{suffix}.png").is_file()
    assert man["mirror_x"] and man["maps"][0]["counts"]["conflicting"] == 0
    assert "conflicting" in capsys.readouterr().err
    common = ["render", "--mesh", str(mesh), "--variant", "pipe", "--sim", "verilator", "--size", "48x40"]
    common += ["--out", str(tmp_path)]
    assert main([*common, "--maps", str(tmp_path / "baked"), "--name", "read"]) == 0
    assert main([*common, "--mirror-x", "--name", "here"]) == 0
    a = np.asarray(Image.open(tmp_path / "read" / "mesh" / "rtl.png"))
    b = np.asarray(Image.open(tmp_path / "here" / "mesh" / "rtl.png"))
    np.testing.assert_equal(a, b)


# ---- mesh renders through the RTL -------------------------------------------------------------------------


@pytest.mark.sim
@pytest.mark.parametrize("sim, variant", [("icarus", "pipe"), ("verilator", "robust"), ("verilator", "tbn")])
def test_mesh_render_through_rtl(assets, tmp_path, sim, variant):
    mesh = assets["torus"]["obj"]
    args = ["render", "--mesh", str(mesh), "--variant", variant, "--sim", sim, "--size", "56x40", "--view", "20,50"]
    assert main([*args, "--out", str(tmp_path), "--name", "t"]) == 0
    d = tmp_path / "t" / "mesh"
    stats = json.loads((d / "stats.json").read_text())
    mask = np.asarray(Image.open(d / "mask.png")).astype(bool)
    assert stats["mismatches"] == 0
    assert stats["pixels"] == int(mask.sum()) > 300 and stats["vectors"] == 2 * stats["pixels"]
    assert stats["triangles"] == 4096 and not stats["tangents_from_file"]
    if variant == "tbn":  # the RTL is its model; how far that is from the truth: the test above
        assert stats["tbn_fixed_max_abs_lsb"] == stats["max_abs_lsb"] and not (d / "rtl_original.png").exists()
    else:
        assert (d / "rtl_original.png").is_file() and (d / "causes.png").is_file()
        assert stats["rtl_normal_err"]["median_deg"] < 0.05 < stats["rtl_original_normal_err"]["median_deg"]
        assert sum(c["pixels"] for c in stats["causes"].values()) == stats["pixels"]


# ---- bad input ----------------------------------------------------------------------------------------------


def _render_error(tmp_path, capsys, *args):
    code = main(["render", "--variant", "pipe", "--out", str(tmp_path / "r"), *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert not (tmp_path / "r").exists()
    assert not any("building" in line for line in err), "a simulator started before the input was checked"
    return err[-1]


def test_mesh_without_uvs(tmp_path, capsys):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    msg = _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.obj"))
    assert "m.obj" in msg and "texture coordinates" in msg


def test_mesh_without_faces(tmp_path, capsys):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n")
    assert "no faces" in _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.obj"))


def test_mesh_with_nan_position(tmp_path, capsys, assets):
    text = assets["seam"]["obj"].read_text().replace("\nv ", "\nv nan ", 1)
    (tmp_path / "m.obj").write_text(text)
    (tmp_path / "m.mtl").write_text(assets["seam"]["obj"].with_suffix(".mtl").read_text())
    msg = _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.obj"))
    assert "non-finite" in msg or "expected" in msg


def test_not_a_mesh(tmp_path, capsys):
    (tmp_path / "m.obj").write_bytes(bytes(range(256)) * 4)
    assert "m.obj" in _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.obj"))
    (tmp_path / "m.glb").write_bytes(b"PK\x03\x04" + bytes(100))
    assert "not a binary glTF" in _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.glb"))
    (tmp_path / "m.gltf").write_text("{not json")
    assert "glTF" in _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.gltf"))
    (tmp_path / "m.stl").write_text("solid x\n")
    assert "unknown mesh format" in _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.stl"))
    assert "no such file" in _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "none.obj"))


def test_gltf_with_missing_buffer(tmp_path, capsys, assets):
    src = assets["seam"]["gltf"]
    (tmp_path / "m.gltf").write_text(src.read_text())  # its .bin stays behind
    msg = _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.gltf"))
    assert "m.gltf" in msg and "missing" in msg


def test_mesh_without_a_normal_map_and_bad_arguments(tmp_path, capsys, assets):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    assert "--normal-map" in _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.obj"))
    mesh = str(assets["seam"]["obj"])
    assert "--view" in _render_error(tmp_path, capsys, "--mesh", mesh, "--view", "12")
    for flag in (["--strength", "2"], ["--map-size", "16x16"], ["--strict-map"]):
        assert f"{flag[0]} with --mesh" in _render_error(tmp_path, capsys, "--mesh", mesh, *flag)
    assert "rebake" in _render_error(tmp_path, capsys, "--mesh", mesh, "--maps", str(tmp_path))
    assert "needs --mesh" in _render_error(tmp_path, capsys, "--mirror-x")
    wrong = tmp_path / "baked"
    assert main(["rebake", "--mesh", str(assets["torus"]["obj"]), "--out", str(wrong)]) == 0
    capsys.readouterr()
    assert "re-bake it" in _render_error(tmp_path, capsys, "--mesh", mesh, "--maps", str(wrong))


def test_uvs_outside_the_map_wrap(tmp_path):
    """UVs outside [0, 1] repeat the map (glTF's default sampler, what OBJ viewers do):
    a mesh shifted by whole maps re-bakes to the same texels."""
    mesh = load_mesh(Path(write_test_mesh("seam", tmp_path / "a")["obj"]))
    moved = tmp_path / "b"
    moved.mkdir()
    text = (tmp_path / "a" / "seam.obj").read_text().splitlines()
    out = []
    for line in text:
        if line.startswith("vt "):
            u, v = (float(x) for x in line.split()[1:])
            line = f"vt {u + 2:.17g} {v - 3:.17g}"
        out.append(line)
    (moved / "seam.obj").write_text("\n".join(out) + "\n")
    for f in ("seam.mtl", "seam_normal.png"):
        (moved / f).write_bytes((tmp_path / "a" / f).read_bytes())
    a = _scene(tmp_path / "a" / "seam.obj", False).baked[0]
    b = _scene(moved / "seam.obj", False).baked[0]
    np.testing.assert_equal(b.coverage, a.coverage)
    assert np.abs(b.f9.astype(int) - a.f9).max() <= 1
    assert mesh.uv.min() >= 0


def test_multimaterial_refuses_one_override_map(tmp_path, capsys, assets):
    """Two materials, each with its map: both are used, and one --normal-map for both
    is refused."""
    nmap = assets["seam"]["map"]
    text = (
        assets["seam"]["obj"]
        .read_text()
        .replace("mtllib seam.mtl", "mtllib m.mtl")
        .replace("usemtl seam_mat", "usemtl a")
    )
    lines = text.splitlines()
    half = next(i for i, line in enumerate(lines) if line.startswith("f ")) + 100
    lines.insert(half, "usemtl b")
    (tmp_path / "m.obj").write_text("\n".join(lines) + "\n")
    (tmp_path / "m.mtl").write_text(f"newmtl a\nmap_Bump {nmap}\nnewmtl b\nnorm -bm 0.5 {nmap}\n")
    mesh = load_mesh(tmp_path / "m.obj")
    assert sorted((m.name, m.scale) for m in mesh.materials) == [("a", 1.0), ("b", 0.5)]
    assert [m.map_path for m in mesh.materials] == [nmap, nmap]
    msg = _render_error(tmp_path, capsys, "--mesh", str(tmp_path / "m.obj"), "--normal-map", str(nmap))
    assert "2 materials" in msg


def test_rebake_interrupted_leaves_nothing(tmp_path, assets, monkeypatch):
    import tanspace.mesh.rebake as rb

    def stop(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(rb, "write_png16", stop)
    code = main(["rebake", "--mesh", str(assets["seam"]["obj"]), "--out", str(tmp_path / "baked")])
    assert code == 130
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(MeshError):
        load_mesh(tmp_path / "none.glb")


def test_frames_and_object_space_rebake_bad_input_is_one_line(tmp_path, capsys, assets):
    """`tanspace frames` and `rebake --object-space`: a bad mesh, a wrong output name, a
    .json too large, --mirror-x with --object-space: one line each, exit 2, nothing written."""

    def refused(*argv) -> str:
        code = main([str(a) for a in argv])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and err[-1].startswith("tanspace: error:"), err
        assert not any("Traceback" in line for line in err) and sum("error" in line for line in err) == 1, err
        return err[-1]

    mesh = assets["torus"]["obj"]
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 4/1\n")
    assert "bad.obj: line 5: vertex 4 is referred to" in refused(
        "frames", "--mesh", tmp_path / "bad.obj", "--out", tmp_path / "f.npz"
    )
    assert "expected a .npz or .json" in refused("frames", "--mesh", mesh, "--out", tmp_path / "f.csv")
    import tanspace.mesh.corners as corners

    small = corners.JSON_MAX_CORNERS
    try:
        corners.JSON_MAX_CORNERS = 100
        assert "write .npz instead" in refused("frames", "--mesh", mesh, "--out", tmp_path / "f.json")
    finally:
        corners.JSON_MAX_CORNERS = small
    assert "no such file" in refused(
        "rebake", "--object-space", "--mesh", tmp_path / "none.obj", "--out", tmp_path / "o"
    )
    assert "no mirror flip" in refused(
        "rebake", "--object-space", "--mirror-x", "--mesh", mesh, "--out", tmp_path / "o"
    )
    assert not any(p.name != "bad.obj" for p in tmp_path.iterdir())
    # and an object-space re-bake is not a formula (9) map to render with
    assert main(["rebake", "--object-space", "--mesh", str(mesh), "--out", str(tmp_path / "obj")]) == 0
    capsys.readouterr()
    msg = refused("render", "--mesh", mesh, "--maps", tmp_path / "obj", "--out", tmp_path / "r")
    assert "object-space" in msg and "without --object-space" in msg


# ---- the loaders' and the re-bake's rarer paths (each with an asset that has the feature) ----------------


def test_a_normal_map_on_texcoord_1_reads_that_set(assets, tmp_path):
    """A glTF whose normalTexture reads ``texCoord: 1`` is sampled with TEXCOORD_1, not
    with the decoy TEXCOORD_0 beside it."""
    from tanspace.mesh.write import write_gltf

    ref = load_mesh(assets["torus"]["obj"])
    write_gltf(tmp_path / "set1.gltf", ref, {ref.materials[0].name: str(assets["torus"]["map"])}, texcoord=1)
    mesh = load_mesh(tmp_path / "set1.gltf")
    np.testing.assert_allclose(mesh.uv, ref.uv, atol=1e-6)
    assert np.abs(mesh.uv - ref.uv).max() < 1e-6 < np.abs(ref.uv - (1.0 - (1.0 - ref.uv)[:, ::-1])).max()


def test_a_mirroring_parent_node_flips_the_winding(assets, tmp_path):
    """A mesh whose node sits under a parent with a mirroring matrix (x -> -x): the loader
    follows the world matrix, not the node's own, so the mirrored triangles still wind
    outwards (their normals from the winding agree with the transformed file normals)."""
    from tanspace.mesh.write import write_gltf

    ref = load_mesh(assets["torus"]["obj"])
    write_gltf(tmp_path / "parent.gltf", ref, {}, parent=np.diag([-1.0, 1.0, 1.0, 1.0]))
    mesh = load_mesh(tmp_path / "parent.gltf")
    np.testing.assert_allclose(mesh.positions, ref.positions * [-1.0, 1.0, 1.0], atol=1e-6)
    p = mesh.positions[mesh.faces]
    winding_normal = rows.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    file_normal = mesh.normals[mesh.faces].sum(1)
    assert (rows.dot(winding_normal, file_normal) > 0).all(), "a triangle winds inwards"


def test_the_lopsided_meshs_conflicts_are_a_few_degrees(assets_more):
    """The lopsided mesh's halves share their UVs but are not mirror images: with the
    mirror flip, a large share of its texels still conflict by more than CONFLICT_DEG
    (0.5 degrees) and most of them by less than 0.5 radians, where a threshold taken in
    the wrong unit would count none."""
    scene = _scene(assets_more["lopsided"]["obj"], True)
    c = scene.baked[0].counts
    assert c["shared"] == c["covered"] and c["conflicting_with_flip"] > 0.2 * c["shared"]


def test_the_gutter_is_gutter_rings_deep(assets):
    """Uncovered texels next to an island are filled GUTTER rings deep: every gutter
    texel is within GUTTER texels (chessboard) of a covered one, and some are that far."""
    from tanspace.mesh.rebake import GUTTER

    cov = _scene(assets["seam"]["obj"], False).baked[0].coverage
    covered, gutter = cov >= 2, cov == 1
    dist = np.where(covered, 0, 10**6)
    for ring in range(1, GUTTER + 2):
        near = np.zeros_like(covered)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                near |= np.roll(np.roll(dist == ring - 1, dy, 0), dx, 1)
        dist = np.where((dist > ring) & near, ring, dist)
    assert gutter.any() and dist[gutter].max() == GUTTER and (dist[gutter] >= 1).all()
    assert not (gutter & (dist > GUTTER)).any() and not ((dist <= GUTTER) & (dist > 0) & ~gutter).any()


def test_a_texel_only_mirrored_triangles_cover_stores_the_flipped_value(assets, tmp_path):
    """With the mirror flip, a texel that only negative-UV-winding triangles cover stores
    D n' (n'x flipped), which the renderer flips back on those triangles: the mirrored
    mesh with a band of its positive half removed has such texels."""
    from tanspace.maps import decode_normals
    from tanspace.mesh.rebake import texel_values
    from tanspace.mesh.write import write_obj

    mesh = load_mesh(assets["mirrored"]["obj"])
    centre = mesh.positions[mesh.faces].mean(1)
    keep = ~((uv_winding(mesh) > 0) & (np.abs(centre[:, 2]) < 0.25))  # a band of the positive-winding half
    mesh.faces, mesh.face_material = mesh.faces[keep], mesh.face_material[keep]
    mesh.corners, mesh.poly_size, mesh.face_corner = mesh.faces.reshape(-1), mesh.poly_size[keep], None
    mesh.face_corner = np.arange(len(mesh.corners)).reshape(-1, 3)
    path = tmp_path / "holed.obj"
    write_obj(path, mesh, {mesh.materials[0].name: str(assets["mirrored"]["map"])})
    scene = _scene(path, True)
    baked, frames = scene.baked[0], scene.asset.frames
    lone = np.flatnonzero((baked.face.reshape(-1) >= 0) & (baked.coverage.reshape(-1) == 2))
    neg = lone[frames.uv_winding[baked.face.reshape(-1)[lone]] < 0]
    assert neg.size > 200, "the asset must have texels only the mirrored half covers"
    w = baked.coverage.shape[1]
    cmap = scene.asset.maps[0]
    need = texel_values(
        scene.asset.mesh,
        frames,
        baked.face.reshape(-1)[neg],
        baked.bary.reshape(-1, 3)[neg].astype(float),
        cmap[neg // w, neg % w],
    )
    stored = decode_normals(baked.f9.reshape(-1, 3)[neg], 65535)
    assert np.abs(stored - need * [-1.0, 1.0, 1.0]).max() < 1e-4


def test_the_axis_bit_is_the_nearest_texels(assets_more):
    """A robust core's polar-axis bit at a pixel is that of the texel nearest the pixel's
    UV (the axis image read without filtering), recomputed here from the UV alone."""
    scene = _scene(assets_more["tiled"]["obj"], False, view=(25, 15))
    band = scene.band((0, scene.height), get_design("robust").blocks)
    baked = scene.baked[0]
    h, w = baked.axis.shape
    x = np.floor(np.mod(band.geo.u, 1.0) * w).astype(int) % w
    y = np.floor(np.mod(1.0 - band.geo.v, 1.0) * h).astype(int) % h
    np.testing.assert_array_equal(band.axis, baked.axis[y, x])
    assert 0.01 < band.axis.mean() < 0.99, "the view must show both polar axes"


def test_a_rebake_is_for_the_file_whose_content_it_was_made_from(assets, tmp_path, capsys):
    """`render --maps` refuses a re-bake of a file with the same name whose content has
    changed since (the manifest holds the file's sha1, not its name)."""
    src = assets["torus"]["obj"]
    work = tmp_path / "m"
    work.mkdir()
    for f in (src, src.with_suffix(".mtl"), assets["torus"]["map"]):
        (work / f.name).write_bytes(f.read_bytes())
    mesh = work / src.name
    assert main(["rebake", "--mesh", str(mesh), "--out", str(tmp_path / "baked")]) == 0
    lines = mesh.read_text().splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("v "))
    x, y, z = (float(t) for t in lines[i].split()[1:4])
    lines[i] = f"v {x + 0.001!r} {y!r} {z!r}"  # one vertex moved; the same file name
    mesh.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    msg = _render_error(tmp_path, capsys, "--mesh", str(mesh), "--maps", str(tmp_path / "baked"))
    assert "re-bake it" in msg and "sha1" in msg
