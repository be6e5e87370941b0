"""``tanspace docs`` (``make docs``): refresh the generated blocks of the README and
of docs/, and the committed figures and report copy in docs/, from what `make render`
and `make report` wrote.

No page keeps a hand-typed figure: each block between ``<!-- name:begin -->`` and
``<!-- name:end -->`` (PAGES says which page holds which) is rewritten here from
renders/<name>/<scene>/stats.json, the report's data (renders/report/data.json, through
the functions that wrote report.md), the bounds table ``tanspace bounds`` prints
(tanspace.report.bounds.bounds_text), the cores' headers or the verb table
(tanspace.verbs).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from tanspace.model.spec import DEFAULT
from tanspace.pyplot import pyplot
from tanspace.registry import get_design, role
from tanspace.render.figures import DIFF_RANGE, diff_map
from tanspace.render.quickstart import map_renders, mesh_render
from tanspace.render.run import STAT_KEYS, stat_text
from tanspace.render.scenes import MAP_SCENES, MESH_SCENE, REPORT_SCENES
from tanspace.render.shade import psnr_text
from tanspace.report.build import DATA
from tanspace.report.conclusions import fmt, fmt_psnr
from tanspace.report.data import ReportData
from tanspace.report.sweep import POLE, UNIFORM
from tanspace.report.tables import FORM_LABEL
from tanspace.synth.ecp5 import SPEED_GRADES

ROOT = Path(__file__).resolve().parents[2]


class DocsError(RuntimeError):
    pass


#: the page (from the repository's root) that holds each generated block
PAGES = {
    "headline": "README.md",
    "verbs": "README.md",
    "fit": "README.md",
    "cycles": "docs/datapaths.md",
    "bounds": "docs/fixed_point.md",
    "renders": "docs/renders.md",
    "mesh": "docs/meshes.md",
}


def read_block(text: str, name: str, page: str = "README.md") -> str:
    """The body of ``page``'s block ``name`` (between its begin and end markers)."""
    m = re.search(rf"<!-- {name}:begin -->\n(.*?)<!-- {name}:end -->", text, re.S)
    if not m:
        raise DocsError(f"{page} has no <!-- {name}:begin --> ... <!-- {name}:end --> block")
    return m.group(1)


def replace_block(text: str, name: str, body: str, page: str = "README.md") -> str:
    pattern = re.compile(rf"(<!-- {name}:begin -->\n).*?(<!-- {name}:end -->)", re.S)
    if not pattern.search(text):
        raise DocsError(f"{page} has no <!-- {name}:begin --> ... <!-- {name}:end --> block")
    return pattern.sub(lambda m: m.group(1) + body.rstrip() + "\n" + m.group(2), text)


def _stats(renders: Path, name: str, scene: str) -> dict:
    path = renders / name / scene / "stats.json"
    if not path.exists():
        raise DocsError(f"{path}: missing; run `make render` first")
    return json.loads(path.read_text())


def side_by_side(renders: Path, scene: str, names: list[str], out: Path) -> None:
    """rtl.png of each name beside the truth (truth.png), with |diff| heat maps."""
    plt = pyplot()
    stats = [_stats(renders, n, scene) for n in names]  # first: a missing render says so in one line
    ref = np.asarray(Image.open(renders / names[0] / scene / "truth.png"))
    imgs = [np.asarray(Image.open(renders / n / scene / "rtl.png")) for n in names]
    k = len(names)
    fig, axes = plt.subplots(2, k + 1, figsize=(3.3 * (k + 1), 6.8), dpi=110)
    axes[0, 0].imshow(ref)
    axes[0, 0].set_title("truth (reference)", fontsize=9)
    axes[1, 0].axis("off")
    for i, (img, st) in enumerate(zip(imgs, stats, strict=True), start=1):
        psnr = psnr_text(st["psnr_db"])
        axes[0, i].imshow(img)
        axes[0, i].set_title(f"{st['variant']} RTL ({st['sim']}): PSNR {psnr} dB", fontsize=9)
        im = axes[1, i].imshow(diff_map(img, ref), cmap="inferno", vmin=0, vmax=DIFF_RANGE)
        axes[1, i].set_title(f"|{st['variant']} - truth|: max {st['max_abs_lsb']} LSB", fontsize=9)
        fig.colorbar(im, ax=axes[1, i], fraction=0.046, pad=0.03)
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(
        f"{scene}: the paper's formula (9) beside the robust variant; heat maps saturate at {DIFF_RANGE} LSB",
        fontsize=10,
    )
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)


def renders_block(renders: Path, docs: Path, names: list[str]) -> str:
    lines = []
    for scene in REPORT_SCENES:
        fig = docs / "img" / f"{scene}-{'-vs-'.join(names)}.png"
        side_by_side(renders, scene, names, fig)
        lines.append(f"![{scene}: {' beside '.join(names)}](img/{fig.name})\n")
        for n in names:
            src = renders / n / scene / "compare.png"
            dst = docs / "img" / f"{n}-{scene}-compare.png"
            shutil.copyfile(src, dst)
            lines.append(f"![{scene}, {n}](img/{dst.name})\n")
    lines.append("Figures from each run's `stats.md` (`renders/<name>/<scene>/stats.md`), against `truth.png`:\n")
    header = "| key | " + " | ".join(f"{n} {s}" for s in MAP_SCENES for n in names) + " |"
    lines.append(header)
    lines.append("|" + "---|" * (1 + len(MAP_SCENES) * len(names)))
    table = {(n, s): _stats(renders, n, s) for s in MAP_SCENES for n in names}
    for key in STAT_KEYS[1:]:  # the scene heads the columns
        cells = []
        for s in MAP_SCENES:
            for n in names:
                cells.append(stat_text(key, table[(n, s)][key]))
        lines.append(f"| {key} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


#: the mesh render's figures in the README: its stats.json keys
MESH_KEYS = (
    "mesh",
    "variant",
    "sim",
    "triangles",
    "vertices",
    "pixels",
    "mismatches",
    "mirror_x",
    "shared_texel_frac",
    "conflicting_texel_frac",
    "psnr_db",
    "rtl_original_psnr_db",
    "tbn_fixed_psnr_db",
    "rtl_normal_err",
    "rtl_original_normal_err",
)


def mesh_block(renders: Path, docs: Path, name: str) -> str:
    """The mesh render's compare.png and causes.png, and its figures."""
    st = _stats(renders, name, MESH_SCENE)
    lines = []
    for image in ("compare", "causes"):
        dst = docs / "img" / f"{name}-{MESH_SCENE}-{image}.png"
        shutil.copyfile(renders / name / MESH_SCENE / f"{image}.png", dst)
        lines.append(f"![mesh, {name}: {image}](img/{dst.name})\n")
    lines.append(f"Figures from `renders/{name}/{MESH_SCENE}/stats.json` (errors in degrees: median / p99 / max):\n")
    lines.append("| key | value |")
    lines.append("|---|---|")
    for key in MESH_KEYS:
        val = st[key]
        if isinstance(val, dict):
            text = " / ".join(stat_text(k, v) for k, v in val.items())
        else:
            text = stat_text(key, val)
        lines.append(f"| {key} | {text} |")
    return "\n".join(lines) + "\n"


def publish_report(renders: Path, docs: Path) -> ReportData:
    """The report's data; report.md, its images and its data copied into docs/."""
    data_file = renders / DATA
    if not data_file.exists():
        raise DocsError(f"{data_file}: missing; run `make report` first")
    try:
        data = ReportData.load(data_file)
    except ValueError as exc:
        raise DocsError(str(exc)) from None
    if data.form == "quick":
        raise DocsError(f"{data_file}: a quick-form report; the README takes the default form (`make report`)")
    # the committed copy of the report: its text, its images and its data beside it
    (docs / "report").mkdir(parents=True, exist_ok=True)
    for src in (renders / "report").rglob("*"):
        # the fit section's render checks stay where they were rendered: their figures are in the data
        if src.relative_to(renders / "report").parts[0] == "fit":
            continue
        if src.is_file() and src.suffix in (".png", ".json"):
            dst = docs / "report" / src.relative_to(renders / "report")
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
    shutil.copyfile(renders / "report.md", docs / "report.md")
    return data


def headline_block(data: ReportData) -> str:
    """The README's results: one table of the cores at the default formats, a line on the
    meshes and one on silicon, all from the report's data."""
    g0 = SPEED_GRADES[0]
    lines = [
        "| core | multipliers | cycles/vector | max deg, abs(Ny) < 0.9 | max deg, pole set | render PSNR dB "
        f"| MULT18X18D | LUT4 | Fmax MHz (ECP5, grade {g0}) | Mvectors/s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, m in data.measured.items():
        d, s = get_design(name), data.synth_at(name)
        acc = data.default_of(d.family)
        syn = f"{s.mult18} | {s.lut4} | {s.fmax:.1f} | {s.mvectors_per_s:.1f}" if s else "- | - | - | -"
        lines.append(
            f"| {name} | {d.multipliers} | {m.cycles_per_vector:.0f} | {fmt(acc.below[UNIFORM][0.9])} "
            f"| {fmt(acc.stats_q[POLE]['max'])} | {fmt_psnr(acc.render['psnr_db'])} | {syn} |"
        )
    lines.append(
        "\nErrors in degrees against the exact transform of the same W = 16 inputs; the PSNR of the sphere "
        f"render through the model against float TBN; the {FORM_LABEL[data.form]} report of {data.written}.\n"
    )
    meshes = {core: st for (core, scene), st in data.renders.items() if scene == MESH_SCENE}
    if meshes:
        mesh = next(iter(meshes.values()))
        cores = ", ".join(f"{core} {psnr_text(st['psnr_db'])} dB" for core, st in meshes.items())
        lines.append(
            f"- **Meshes:** {mesh['mesh']}, a mirrored mesh whose map was baked against MikkTSpace frames, re-baked "
            f"into formula (9)'s frame, through the RTL: {cores} against the MikkTSpace truth (float TBN "
            f"{psnr_text(mesh['tbn_float_psnr_db'])} dB; the original map through formula (9) "
            f"{psnr_text(mesh['rtl_original_psnr_db'])} dB)."
        )
    pipe, tbn = data.synth_at(role("formula9").name), data.synth_at(role("baseline").name)
    if pipe and tbn:
        line = (
            f"- **Silicon:** ECP5 LFE5U-85F, speed grade {g0}: {pipe.variant} {pipe.mult18} MULT18X18D at "
            f"{pipe.fmax:.0f} MHz against {tbn.variant}'s {tbn.mult18} at {tbn.fmax:.0f} MHz, one vector a cycle each"
        )
        faces = data.axis_synth.get(pipe.variant)
        if faces:
            bare, axis = faces["core"], faces["axis"]
            line += (
                f"; behind the AXI4-Stream face {pipe.variant} takes {axis.ff - bare.ff:+d} FF and "
                f"{axis.lut4 - bare.lut4:+d} LUT4, {axis.fmax:.0f} MHz against {bare.fmax:.0f} on its own ports"
            )
        lines.append(line + ".")
    return "\n".join(lines) + "\n"


def fit_block(data: ReportData) -> str:
    """The README's line per scene of the report's "cheapest core per scene" at lsb=1."""
    from tanspace.report.fits import cheapest_of

    fits = [f for f in data.fits if f["budget"]["text"] == "lsb=1"]
    if not fits:
        return (
            "Not measured in this report yet: `tanspace sweep --update-fit renders/report/data.json`, then "
            "`tanspace docs`.\n"
        )
    lines = []
    for f in fits:
        where = f"the built-in map's {f['scene']}" if f["scene"] != MESH_SCENE else f"{f['source']} (generated mesh)"
        found = cheapest_of(f)
        if found is None:
            lines.append(f"- **{where}**: no core meets lsb=1 at every pixel.")
            continue
        best, core, win, cheap = found
        s, w = core["synth"], core["winner"]
        text = (
            f"- **{where}**: {best['core']} at `{best['spec']}` ({s['mult18']} MULT18X18D, {s['dp16kd']} DP16KD, "
            f"{s['lut4']} LUT4, {s['fmax_mhz']:.0f} MHz; max {w['max_lsb']} LSB)"
        )
        if win:
            text += f"; its RTL render: {win['broken']:,} of {win['pixels']:,} pixels over"
        if cheap:
            text += f", and the next cheaper `{cheap['spec']}`'s: {cheap['broken']:,} over (max {cheap['max_lsb']} LSB)"
        lines.append(text + ".")
    return "\n".join(lines) + "\n"


def verbs_block() -> str:
    """Every ``tanspace`` verb, from the verb table (tanspace/verbs.py)."""
    from tanspace.verbs import VERBS

    lines = ["| verb | what | make target |", "|---|---|---|"]
    for v in VERBS:
        lines.append(f"| `tanspace {v.name}` | {v.help} | {f'`make {v.make}`' if v.make else ''} |")
    return "\n".join(lines) + "\n"


def cycles_block() -> str:
    """The cycle tables of the Fig. 2 cores, as their headers have them."""
    out = []
    for name in ("f9_fig2", "f9_fig2_ii2"):
        lines = (ROOT / "hdl" / f"{name}.v").read_text().splitlines()
        table = [ln[3:] for ln in lines if ln.startswith("//  ") and "|" in ln]
        out.append(f"`hdl/{name}.v`:\n\n```\n" + "\n".join(table) + "\n```\n")
    return "\n".join(out)


def bounds_block() -> str:
    from tanspace.report.bounds import bounds_text

    return "```\n$ tanspace bounds\n" + bounds_text(DEFAULT) + "\n```\n"


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--renders", type=Path, default=ROOT / "renders", help="where the renders are (default renders/)")
    ap.add_argument("--docs", type=Path, default=ROOT / "docs", help="the docs folder to refresh (default docs/)")
    ap.add_argument("--readme", type=Path, default=ROOT / "README.md", help="the README to refresh")
    ap.add_argument("--names", nargs="+", default=[r.name for r in map_renders()], help="the map renders to show")
    ap.add_argument("--mesh-name", default=mesh_render(Path()).name, help="the mesh render `make render` writes")


def run(args: argparse.Namespace) -> int:
    # README.md's blocks in --readme, docs/'s in --docs
    pages = {
        name: args.docs / Path(page).relative_to("docs") if page.startswith("docs/") else args.readme
        for name, page in PAGES.items()
    }
    try:
        (args.docs / "img").mkdir(parents=True, exist_ok=True)
        bodies = {
            "renders": renders_block(args.renders, args.docs, args.names),
            "mesh": mesh_block(args.renders, args.docs, args.mesh_name),
            "headline": headline_block(data := publish_report(args.renders, args.docs)),
            "fit": fit_block(data),
            "verbs": verbs_block(),
            "bounds": bounds_block(),
            "cycles": cycles_block(),
        }
        texts = {path: path.read_text() for path in set(pages.values())}
        for name, body in bodies.items():
            path = pages[name]
            texts[path] = replace_block(texts[path], name, body, str(path))
    except DocsError as exc:
        print(f"docs: error: {exc}", file=sys.stderr)
        return 1
    except FileNotFoundError as exc:  # a render folder with its stats but not its images
        print(f"docs: error: {exc.filename}: missing; run `make render` first", file=sys.stderr)
        return 1
    for path, text in texts.items():
        path.write_text(text)
    print(f"docs: {args.readme} and {args.docs} refreshed")
    return 0
