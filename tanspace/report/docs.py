"""``tanspace docs`` (``make docs``): refresh the README's generated blocks and
the committed figures in docs/ from what `make render` and `make report` wrote.

The README keeps no hand-typed figure: each block between
``<!-- name:begin -->`` and ``<!-- name:end -->`` is rewritten here from
renders/<name>/<scene>/stats.json, the report's data (renders/report/data.json,
through the functions that wrote report.md), or the bounds table ``tanspace bounds``
prints (tanspace.report.bounds.bounds_text).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

from tanspace.model.spec import DEFAULT
from tanspace.render.figures import DIFF_RANGE, diff_map
from tanspace.render.quickstart import map_renders, mesh_render
from tanspace.render.run import STAT_KEYS, stat_text
from tanspace.render.scenes import MAP_SCENES, MESH_SCENE, REPORT_SCENES
from tanspace.render.shade import psnr_text
from tanspace.report.build import DATA
from tanspace.report.conclusions import conclusions
from tanspace.report.data import ReportData
from tanspace.report.tables import FORM_LABEL, default_section, robust_lead

ROOT = Path(__file__).resolve().parents[2]


class DocsError(RuntimeError):
    pass


def read_block(text: str, name: str) -> str:
    """The body of README block ``name`` (between its begin and end markers)."""
    m = re.search(rf"<!-- {name}:begin -->\n(.*?)<!-- {name}:end -->", text, re.S)
    if not m:
        raise DocsError(f"README.md has no <!-- {name}:begin --> ... <!-- {name}:end --> block")
    return m.group(1)


def replace_block(text: str, name: str, body: str) -> str:
    pattern = re.compile(rf"(<!-- {name}:begin -->\n).*?(<!-- {name}:end -->)", re.S)
    if not pattern.search(text):
        raise DocsError(f"README.md has no <!-- {name}:begin --> ... <!-- {name}:end --> block")
    return pattern.sub(lambda m: m.group(1) + body.rstrip() + "\n" + m.group(2), text)


def _stats(renders: Path, name: str, scene: str) -> dict:
    path = renders / name / scene / "stats.json"
    if not path.exists():
        raise DocsError(f"{path}: missing; run `make render` first")
    return json.loads(path.read_text())


def side_by_side(renders: Path, scene: str, names: list[str], out: Path) -> None:
    """rtl.png of each name beside the truth (truth.png), with |diff| heat maps."""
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
        lines.append(f"![{scene}: {' beside '.join(names)}](docs/img/{fig.name})\n")
        for n in names:
            src = renders / n / scene / "compare.png"
            dst = docs / "img" / f"{n}-{scene}-compare.png"
            shutil.copyfile(src, dst)
            lines.append(f"![{scene}, {n}](docs/img/{dst.name})\n")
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
        lines.append(f"![mesh, {name}: {image}](docs/img/{dst.name})\n")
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


def report_block(renders: Path, docs: Path) -> str:
    """The README's report block, written from the report's data (the same functions
    that wrote report.md); report.md, its images and its data copied into docs/."""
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
        if src.is_file() and src.suffix in (".png", ".json"):
            dst = docs / "report" / src.relative_to(renders / "report")
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
    shutil.copyfile(renders / "report.md", docs / "report.md")
    return report_summary(data)


def report_summary(data: ReportData) -> str:
    """The README's report block: the default-format table, the robust target and the
    conclusions, from the report's data."""
    return (
        f"From [docs/report.md](docs/report.md) ({FORM_LABEL[data.form]}; refreshed by `make docs`):\n\n"
        f"{default_section(data).strip()}\n\n{robust_lead(data)}\n\n{conclusions(data).strip()}\n"
    )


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
    try:
        text = args.readme.read_text()
        (args.docs / "img").mkdir(parents=True, exist_ok=True)
        text = replace_block(text, "renders", renders_block(args.renders, args.docs, args.names))
        text = replace_block(text, "mesh", mesh_block(args.renders, args.docs, args.mesh_name))
        text = replace_block(text, "report", report_block(args.renders, args.docs))
        text = replace_block(text, "bounds", bounds_block())
        text = replace_block(text, "cycles", cycles_block())
    except DocsError as exc:
        print(f"docs: error: {exc}", file=sys.stderr)
        return 1
    except FileNotFoundError as exc:  # a render folder with its stats but not its images
        print(f"docs: error: {exc.filename}: missing; run `make render` first", file=sys.stderr)
        return 1
    args.readme.write_text(text)
    print(f"docs: {args.readme} and {args.docs} refreshed")
    return 0
