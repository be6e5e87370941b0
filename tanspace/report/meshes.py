"""The report's mesh section: every core on the project's generated test meshes
(tanspace.mesh.testmeshes), with each mesh's own map and with the map re-baked into
formula (9)'s frame, against the truth: the map's MikkTSpace decode.

Measured with the bit-exact models (the RTL equals them: the regression, and the RTL
mesh renders of the report); per pixel, the error is the angle between the
object-space normal a core's image is shaded with and the truth's.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from tanspace.mesh.asset import ChartRequest
from tanspace.mesh.camera import View
from tanspace.mesh.testmeshes import TEST_MESHES, write_test_mesh
from tanspace.model.spec import DEFAULT
from tanspace.registry import CORES, get_design, role
from tanspace.render.run import model_render
from tanspace.render.scenes import CAUSES, MESH_SCENE, SCENES, Request

#: float32 attributes a renderer stores per vertex: position, normal, UV, and TBN's tangent (xyz + handedness)
VERTEX_BYTES = {"position": 12, "normal": 12, "uv": 8, "tangent": 16}


def mesh_scene(
    name: str,
    folder: Path,
    size: tuple[int, int],
    log: Callable[[str], None] = lambda _m: None,
    unique: bool = False,
    atlas_size: int | None = None,
):
    """Test mesh ``name`` written into ``folder`` and made ready as a scene: re-baked, or
    with ``unique`` on a unique UV set (tanspace.mesh.unique; ``atlas_size`` texels a side,
    None: the charting's own density)."""
    t = TEST_MESHES[name]
    paths = write_test_mesh(name, folder)
    req = Request(
        size=size,
        mesh=paths["obj"],
        mirror_x=t.mirror_x and not unique,
        view=View("perspective", *t.view),
        log=log,
        extra={"unique_uv": ChartRequest(size=atlas_size)} if unique else {},
    )
    return SCENES[MESH_SCENE].ready(req), paths


def measure_meshes(
    folder: Path, size: tuple[int, int], log: Callable[[str], None] = print, atlas_size: int | None = None
) -> list[dict]:
    """Per test mesh: its counts and, per core, its model render's statistics (the unique
    UV sets' atlases ``atlas_size`` texels a side; None: the charting's density)."""
    out = []
    for name, t in TEST_MESHES.items():
        scene, _ = mesh_scene(name, folder, size)
        unique, _ = mesh_scene(name, folder, size, unique=True, atlas_size=atlas_size)
        stats = scene.stats()
        cores = {}
        for core in CORES:
            s = model_render(scene, get_design(core), DEFAULT)
            keep = ("psnr_db", "max_abs_lsb", "rtl_original_psnr_db", "rtl_normal_err", "rtl_original_normal_err")
            cores[core] = {k: s[k] for k in (*keep, "causes") if k in s}
            u = model_render(unique, get_design(core), DEFAULT)
            cores[core]["unique"] = {k: u[k] for k in ("psnr_db", "max_abs_lsb", "rtl_normal_err") if k in u}
        counts = stats["rebake"][0]["counts"]
        atlas = unique.unique.baked.counts
        out.append(
            {
                "name": name,
                "summary": t.summary,
                "mirror_x": t.mirror_x,
                "view": list(t.view),
                "triangles": stats["triangles"],
                "vertices": stats["vertices"],
                "degenerate_uv_triangles": stats["degenerate_uv_triangles"],
                "counts": counts,
                "atlas": {k: atlas[k] for k in ("atlas_texels", "original_texels", "covered", "conflicting", "charts")},
                "pixels": scene.width * scene.height,
                "cores": cores,
            }
        )
        log(f"meshes: {name} through {len(cores)} cores")
    return out


def _cause_cores() -> tuple[str, str]:
    """The cores whose errors the section splits by cause: formula (9), and robust."""
    return role("formula9").name, role("pole_safe").name


def _deg(x) -> str:
    return "-" if x is None else f"{x:.3g}"


def _psnr(x) -> str:
    return "inf" if x is None else f"{x:.1f}"


def mesh_section(meshes: list[dict], size: tuple[int, int], measured: str = "") -> list[str]:
    if not meshes:
        return []
    L = ["## Meshes: formula (9) on content with its own UV frames\n"]
    L.append(
        f"The project's generated test meshes (`tanspace meshes` writes them; none is a surface of revolution "
        f"about y with u its longitude, so none has formula (9)'s frame), each with a normal map baked from a "
        f"height field against its MikkTSpace frame, rendered at {size[0]}x{size[1]} through every core's "
        "bit-exact model. The truth is the map decoded as a MikkTSpace renderer decodes it (per pixel: T and N "
        "interpolated from the corners' MikkTSpace tangents and normals, not normalised, B = sign N x T, "
        "n = normalize(x T + y B + z N)), shaded in object space. *Original*: a formula (9) core fed the mesh's "
        "map as it is; *re-baked*: fed the map re-baked into its frame (`tanspace rebake`). Error: the angle "
        "between the object-space normal each pixel is shaded with and the truth's (median, p99 and max over the "
        "rendered pixels); PSNR of the 8-bit image against the truth's. tbn is fed the frame a renderer has (the "
        "interpolated T, B, N) and the original map: its error is its rounding and the gap between TBN's "
        "shading and the decode's on a frame that is not orthonormal."
        + (f" (This part measured again on {measured}, after the rest of the report.)" if measured else "")
        + "\n"
    )
    L.append(
        "*Unique UVs*: fed the map re-baked into a second, unique UV set instead (`tanspace rebake --unique-uv`: "
        "an xatlas atlas in which no texel serves two surface points, at the density of the densest triangle of "
        "the original map; the original UVs keep the original map). Today's re-bake cannot serve overlapping "
        "islands, halves that are not exact mirror images, or a tiled map; the unique UV set can.\n"
    )
    L.append(
        "| mesh | triangles | vertices | texels covered | shared | conflicting, no flip | conflicting, mirror flip "
        "| texels on the pole | zero-area UV triangles | unique UVs: atlas texels (x the original's) | conflicting |"
    )
    L.append("|" + "---|" * 11)
    for m in meshes:
        c = m["counts"]
        cov = max(c["covered"], 1)
        a = m.get("atlas")
        atlas = "-" if a is None else f"{a['atlas_texels']:,} ({a['atlas_texels'] / max(a['original_texels'], 1):.1f}x)"
        L.append(
            f"| {m['name']} | {m['triangles']:,} | {m['vertices']:,} | {c['covered']:,} "
            f"| {100 * c['shared'] / cov:.1f}% | {100 * c['conflicting_without_flip'] / cov:.1f}% "
            f"| {100 * c['conflicting_with_flip'] / cov:.1f}% | {c['pole']} | {m['degenerate_uv_triangles']} "
            f"| {atlas} | {'-' if a is None else a['conflicting']} |"
        )
    L.append("")
    L.append(
        "| mesh | core | original: median / p99 / max deg | re-baked: median / p99 / max deg "
        "| unique UVs: median / p99 / max deg | PSNR dB, original | PSNR dB, re-baked | PSNR dB, unique UVs |"
    )
    L.append("|" + "---|" * 8)
    for m in meshes:
        for core, s in m["cores"].items():
            u = s.get("unique", {})
            if "rtl_normal_err" not in s:
                L.append(
                    f"| {m['name']} | {core} | - | - | - | - | {_psnr(s['psnr_db'])} (interpolated frame) "
                    f"| {_psnr(u['psnr_db']) + ' (interpolated frame)' if u else '-'} |"
                )
                continue
            o, r = s["rtl_original_normal_err"], s["rtl_normal_err"]
            q = u.get("rtl_normal_err", {"median_deg": None, "p99_deg": None, "max_deg": None})
            L.append(
                f"| {m['name']} | {core} | {_deg(o['median_deg'])} / {_deg(o['p99_deg'])} / {_deg(o['max_deg'])} "
                f"| {_deg(r['median_deg'])} / {_deg(r['p99_deg'])} / {_deg(r['max_deg'])} "
                f"| {_deg(q['median_deg'])} / {_deg(q['p99_deg'])} / {_deg(q['max_deg'])} "
                f"| {_psnr(s['rtl_original_psnr_db'])} | {_psnr(s['psnr_db'])} | {_psnr(u['psnr_db']) if u else '-'} |"
            )
    L.append("")
    L.append(
        "Where the re-baked error comes from, per pixel (its cause, in this order: a texel the mesh's triangles "
        "need different values in; an island's edge, where bilinear filtering reads the gutter; within 0.1 of "
        "the core's polar axis, sqrt(1 - (N . axis)^2) < 0.1; the four texels' polar axes differ (robust "
        "cores); other), for " + " and ".join(_cause_cores()) + ":\n"
    )
    L.append("| mesh | core | cause | pixels | median deg | p99 deg | max deg | max LSB |")
    L.append("|" + "---|" * 8)
    for m in meshes:
        for core in _cause_cores():
            causes = m["cores"].get(core, {}).get("causes", {})
            for cause in CAUSES:
                c = causes.get(cause)
                if not c or not c["pixels"]:
                    continue
                L.append(
                    f"| {m['name']} | {core} | {cause} | {c['pixels']:,} ({100 * c['frac']:.1f}%) "
                    f"| {_deg(c['median_deg'])} | {_deg(c['p99_deg'])} | {_deg(c['max_deg'])} | {c['max_abs_lsb']} |"
                )
    L.append("")
    without = VERTEX_BYTES["position"] + VERTEX_BYTES["normal"] + VERTEX_BYTES["uv"]
    L.append(
        f"What a renderer stores per vertex (float32): position, normal and UV, {without} bytes, for formula (9) "
        f"with a re-baked map; {without + VERTEX_BYTES['tangent']} bytes with TBN's tangent (xyz and its "
        "handedness). Per transform the datapath reads 6 input words (A, N) against TBN's 12 (A, T, B, N).\n"
    )
    return L
