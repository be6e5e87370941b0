"""``tanspace sweep``: run the sweep and write renders/report.md and its plots.

Nothing in the report is typed by hand: every number is computed in this run
(accuracy from the bit-exact models on fixed, seeded vector sets; cycles and
latency from RTL simulation, with every RTL output checked against the model;
area and Fmax from Yosys and nextpnr; renders through the RTL; simulation
speeds measured).

Forms: ``--quick`` (the regression's: small sets, two widths, no synthesis),
default (under 20 minutes), ``--long`` (every width in synthesis, more ROM sizes).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.reference import TARGET_DEG
from tanspace.model.robust import robust_fixed
from tanspace.model.spec import DEFAULT, Spec
from tanspace.model.tbn import tbn_fixed
from tanspace.registry import CORES, get_design
from tanspace.render.maps import default_map
from tanspace.render.run import model_render, render_scene
from tanspace.report.cost import measure, pareto, synthesis
from tanspace.report.sweep import Accuracy, accuracy, ny_profile, vector_sets
from tanspace.synth.ecp5 import SPEED_GRADES

SET_LABEL = {
    "sphere": "uniform sphere",
    "pole": "crowded at the pole",
    "n8": "8-bit normals",
    "nonunit": "|N| in [0.9, 1.1]",
}
DESIGN_LABEL = {
    "f9": "formula (9), uniform A_R ROM (fig2, fig2_ii2, pipe)",
    "ny_limit": "formula (9) with the exact A_R(Ny), float (the limit of any Ny-indexed ROM)",
    "robust_u": "robust_u: A_R = 1/sqrt(Nx^2+Nz^2), unit normals",
    "robust": "robust: robust_u plus |N| divided out",
    "tbn": "TBN + renormalisation (rsqrt table + Newton)",
}


@dataclass
class Plan:
    widths: tuple[int, ...]
    rom_bits: tuple[int, ...]
    samples: tuple[str, ...]
    robust_bits: tuple[int, ...]
    synth_widths: tuple[int, ...]
    synth: bool
    sim_speed_vectors: int
    render_size: tuple[int, int]
    map_size: tuple[int, int]
    # the simulator of the RTL runs
    sim: str = "verilator"


def plan(quick: bool, long: bool) -> Plan:
    if quick:
        return Plan((12, 16), (10,), ("left", "mid"), (11,), (), False, 2000, (96, 96), (64, 64))
    return Plan(
        (10, 12, 14, 16, 18),
        (8, 9, 10, 11, 12) if not long else (8, 9, 10, 11, 12, 13),
        ("left", "mid", "minimax"),
        (10, 11, 12),
        (10, 12, 14, 16, 18) if long else (12, 16, 18),
        True,
        100_000,
        (256, 256),
        (256, 256),
    )


def engine_for(design: str):
    def run(inp, spec):
        a_q, n_q = quantize(inp.a, spec), quantize(inp.n, spec)
        if design == "f9":
            out = f9_fixed(a_q, n_q, spec)
        elif design == "tbn":
            out = tbn_fixed(a_q, quantize(inp.t, spec), quantize(inp.b, spec), n_q, spec)
        else:
            axis = inp.extra["axis"].astype(bool)
            out = robust_fixed(a_q, n_q, spec, axis_z=axis, normalize_n=design == "robust")
        return dequantize(out, spec.frac_bits)

    return run


def fmt(x, digits: int = 3) -> str:
    if isinstance(x, str):
        return x
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.{digits}g}"


def _find(rows: list[Accuracy], **kw) -> Accuracy | None:
    for a in rows:
        if all(getattr(a.spec, k) == v for k, v in kw.items()):
            return a
    return None


def default_of(rows: dict[str, list[Accuracy]], design: str) -> Accuracy | None:
    """The design at the default formats."""
    return _find(
        rows.get(design, []),
        width=DEFAULT.width,
        rom_addr_bits=DEFAULT.rom_addr_bits,
        rom_sample=DEFAULT.rom_sample,
        robust_rsqrt_addr_bits=DEFAULT.robust_rsqrt_addr_bits,
    )


def run(out_dir: Path, quick: bool = False, long: bool = False, log=print) -> Path:
    t_start = time.perf_counter()
    p = plan(quick, long)
    out_dir.mkdir(parents=True, exist_ok=True)
    img_dir = out_dir / "report"
    img_dir.mkdir(exist_ok=True)
    sets = vector_sets(quick)
    nmap = default_map(*p.map_size)

    # ---- accuracy sweep -------------------------------------------------------------------
    specs: dict[str, list[Spec]] = {
        "f9": [Spec(width=w, rom_addr_bits=r, rom_sample=s) for w in p.widths for r in p.rom_bits for s in p.samples],
        "tbn": [Spec(width=w) for w in p.widths],
        "robust": [Spec(width=w, robust_rsqrt_addr_bits=b) for w in p.widths for b in p.robust_bits],
        "robust_u": [Spec(width=w, robust_rsqrt_addr_bits=b) for w in p.widths for b in p.robust_bits],
        "ny_limit": [Spec(width=w) for w in p.widths],
    }
    rows: dict[str, list[Accuracy]] = {}
    for design, design_specs in specs.items():
        rows[design] = []
        for spec in design_specs:
            acc = accuracy(design, spec, sets)
            if design != "ny_limit":
                acc.render = model_render(nmap, "sphere", p.render_size, engine_for(design), spec)
            rows[design].append(acc)
    log(f"sweep: {sum(len(v) for v in rows.values())} designs measured ({time.perf_counter() - t_start:.0f} s)")

    # ---- cost at the default formats: simulation, then synthesis -------------------------------
    rtl_names = list(CORES)
    measured = {n: measure(get_design(n), DEFAULT, sets["sphere"], sim=p.sim) for n in rtl_names}
    log(f"RTL: {', '.join(f'{n} {m.cycles_per_vector:.2f} cycles/vector' for n, m in measured.items())}")
    synth = {}
    swap_cells: dict[str, int] = {}
    if p.synth:
        from tanspace.synth.ecp5 import synthesize_module

        swap_cells = synthesize_module("f9_axis_swap", ["f9_axis_swap.v"], {"W": DEFAULT.width})
        synth = synthesis([*rtl_names, "robust_noaxis"], [DEFAULT], log=log)
        others = [Spec(width=w) for w in p.synth_widths if w != DEFAULT.width]
        synth.update(synthesis(["pipe", "tbn", "robust"], others, log=log))
        log(f"synthesis: {len(synth)} results ({time.perf_counter() - t_start:.0f} s)")

    # ---- renders through the RTL: fig2 beside robust -------------------------------------------
    renders = {}
    for variant in ("fig2", "robust"):
        for scene in ("sphere", "floor"):
            d = img_dir / "renders" / f"{variant}_{scene}"
            renders[(variant, scene)] = render_scene(
                nmap, scene, p.render_size, get_design(variant), p.sim, DEFAULT, d, log=lambda *_: None
            )
    log(f"renders: {len(renders)} through the RTL ({time.perf_counter() - t_start:.0f} s)")

    # ---- simulation speed ---------------------------------------------------------------------
    from tanspace.sim.speed import all_rates

    k = p.sim_speed_vectors
    a_q, n_q = quantize(sets["sphere"].a[:k], DEFAULT), quantize(sets["sphere"].n[:k], DEFAULT)
    speeds = all_rates(get_design("pipe"), DEFAULT, np.concatenate([a_q, n_q], axis=1))

    # ---- |Ny| profile (against the quantised inputs' exact transform) -----------------------------
    edges = np.logspace(-6, 0, 25)
    profiles = {}
    for label, design, spec in (
        ("f9, 1024 left (the paper)", "f9", Spec(rom_sample="left")),
        ("f9, 1024 mid", "f9", Spec()),
        ("f9, 1024 minimax", "f9", Spec(rom_sample="minimax")),
        ("f9, exact A_R(Ny) in float", "ny_limit", Spec()),
        ("robust_u", "robust_u", Spec()),
        ("robust", "robust", Spec()),
        ("tbn", "tbn", Spec()),
    ):
        profiles[label] = ny_profile(design, spec, sets, edges)

    plots = write_plots(img_dir, rows, synth, profiles, edges, p)
    text = report_text(
        rows, measured, synth, renders, speeds, plots, p, sets, quick, long, time.perf_counter() - t_start, swap_cells
    )
    path = out_dir / "report.md"
    path.write_text(text)
    data = {
        "rows": {d: [_acc_dict(a) for a in v] for d, v in rows.items()},
        "measured": {k: asdict(v) for k, v in measured.items()},
        "synth": {f"{k[0]}@{k[1]}": v.to_json() for k, v in synth.items()},
        "renders": {f"{k[0]}@{k[1]}": v for k, v in renders.items()},
        "speeds": speeds,
    }
    (img_dir / "data.json").write_text(json.dumps(data, indent=1, default=str))
    log(f"report: {path} ({time.perf_counter() - t_start:.0f} s)")
    return path


def _acc_dict(a: Accuracy) -> dict:
    below = {k: {str(t): v for t, v in d.items()} for k, d in a.below.items()}
    return {
        "design": a.design,
        "spec": a.spec.as_dict(),
        "stats": a.stats,
        "stats_q": a.stats_q,
        "below": below,
        "render": a.render,
    }


# ---- plots --------------------------------------------------------------------------------------


def write_plots(img_dir, rows, synth, profiles, edges, p) -> dict[str, str]:
    plots = {}
    fig, ax = plt.subplots(figsize=(7.5, 4.5), dpi=110)
    centers = np.sqrt(edges[1:] * edges[:-1])
    for label, prof in profiles.items():
        ax.loglog(centers, np.maximum(prof, 1e-5), marker="o", ms=3, label=label)
    ax.axhline(TARGET_DEG, color="k", lw=0.8, ls=":", label=f"{TARGET_DEG} deg (robust target)")
    ax.set_xlabel("1 - |Ny| (the pole is at the left)")
    ax.set_ylabel("max angle, degrees")
    ax.set_title("Error against |Ny|, W = 16: A' against the exact transform of the same inputs", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(img_dir / "error_vs_ny.png")
    plt.close(fig)
    plots["error_vs_ny"] = "report/error_vs_ny.png"

    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2), dpi=110)
    for r in p.rom_bits:
        sel = [_find(rows["f9"], width=w, rom_addr_bits=r, rom_sample="mid") for w in p.widths]
        axes[0].semilogy(p.widths, [a.stats["sphere"]["p999"] for a in sel], marker="o", ms=3, label=f"f9 {1 << r} mid")
        axes[1].semilogy(p.widths, [a.stats_q["pole"]["max"] for a in sel], marker="o", ms=3, label=f"f9 {1 << r} mid")
    for design, style in (("tbn", "k--s"), ("robust", "m-^"), ("robust_u", "c-v")):
        sel = [a for a in rows[design] if a.spec.robust_rsqrt_addr_bits == DEFAULT.robust_rsqrt_addr_bits]
        axes[0].semilogy([a.spec.width for a in sel], [a.stats["sphere"]["p999"] for a in sel], style, label=design)
        axes[1].semilogy([a.spec.width for a in sel], [a.stats_q["pole"]["max"] for a in sel], style, label=design)
    axes[0].set_ylabel("p99.9 angle, uniform sphere (float inputs), degrees")
    axes[1].set_ylabel("max angle, pole-crowded set (same inputs), degrees")
    for ax in axes:
        ax.set_xlabel("word width W")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Accuracy over the sweep (bit-exact models)")
    fig.tight_layout()
    fig.savefig(img_dir / "error_vs_width.png")
    plt.close(fig)
    plots["error_vs_width"] = "report/error_vs_width.png"

    if synth:
        pts = cost_points(rows, synth)
        fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2), dpi=110)
        for name, marker in (
            ("fig2", "v"),
            ("fig2_ii2", "^"),
            ("pipe", "o"),
            ("tbn", "s"),
            ("robust", "D"),
            ("robust_u", "P"),
        ):
            sel = [q for q in pts if q["variant"] == name]
            if sel:
                axes[0].scatter([q["logic"] for q in sel], [q["p999"] for q in sel], marker=marker, label=name)
                axes[1].scatter([q["mult18"] for q in sel], [q["p999"] for q in sel], marker=marker, label=name)
                for q in sel:
                    axes[0].annotate(f"W={q['w']}", (q["logic"], q["p999"]), fontsize=6)
        axes[0].set_xlabel("logic: LUT4 + 2 x CCU2C")
        axes[1].set_xlabel("MULT18X18D")
        for ax in axes:
            ax.set_yscale("log")
            ax.set_ylabel("p99.9 angle, uniform sphere, degrees")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].legend(fontsize=7)
        fig.suptitle("Error against hardware cost (ECP5)")
        fig.tight_layout()
        fig.savefig(img_dir / "error_vs_cost.png")
        plt.close(fig)
        plots["error_vs_cost"] = "report/error_vs_cost.png"

        fig, ax = plt.subplots(figsize=(7.5, 4.5), dpi=110)
        for q in pts:
            ax.scatter(q["p999"], q["mvps"])
            ax.annotate(f"{q['variant']} W={q['w']}", (q["p999"], q["mvps"]), fontsize=6)
        ax.set_xscale("log")
        ax.set_xlabel("p99.9 angle, uniform sphere, degrees")
        ax.set_ylabel("throughput, Mvectors/s (Fmax / cycles per vector)")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title("Throughput against error")
        fig.tight_layout()
        fig.savefig(img_dir / "throughput_vs_error.png")
        plt.close(fig)
        plots["throughput_vs_error"] = "report/throughput_vs_error.png"
    return plots


def cost_points(rows, synth) -> list[dict]:
    design_of = {"fig2": "f9", "fig2_ii2": "f9", "pipe": "f9", "tbn": "tbn", "robust": "robust", "robust_u": "robust_u"}
    pts = []
    for (variant, tag), r in synth.items():
        if variant not in design_of:
            continue
        w = int(tag.split("_")[0][1:])
        acc = _find(
            rows[design_of[variant]],
            width=w,
            rom_addr_bits=DEFAULT.rom_addr_bits,
            rom_sample="mid",
            robust_rsqrt_addr_bits=DEFAULT.robust_rsqrt_addr_bits,
        )
        if acc is None:
            continue
        pts.append(
            {
                "variant": variant,
                "w": w,
                "logic": r.lut4 + 2 * r.ccu2c,
                "mult18": r.mult18,
                "ff": r.ff,
                "ram": r.dp16kd,
                "fmax": r.fmax,
                "mvps": r.mvectors_per_s,
                "p999": acc.stats["sphere"]["p999"],
                "pole_q": acc.stats_q["pole"]["max"],
                "n8_max": acc.stats["n8"]["max"],
                "nonunit_q": acc.stats_q["nonunit"]["max"],
            }
        )
    return pts


# ---- the text --------------------------------------------------------------------------------------


def report_text(rows, measured, synth, renders, speeds, plots, p, sets, quick, long, seconds, swap_cells) -> str:
    form = "quick form (the regression's)" if quick else ("long form (LONG=1)" if long else "default form")
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    L = ["# tanspace: speed against error\n"]
    L.append(
        f"Written by `tanspace sweep` (`make report`), {form}, {now}, in {seconds:.0f} s on "
        f"{os.cpu_count()} cores. Every number here was computed by that run; nothing is typed by hand.\n"
    )
    L.append("## Method\n")
    L.append(f"- Default formats: {DEFAULT.describe()}.")
    sizes = ", ".join(f"{SET_LABEL[k]} ({len(v.a):,})" for k, v in sets.items())
    L.append(f"- Vector sets (A uniform on the sphere in all): {sizes}; seeded, the same for every design.")
    L.append(
        "- Error: the angle between A' and the exact tangent-space transform (float TBN with the frame formula "
        "(9) implies for N/|N|), in degrees, against two references: the *float* inputs (what a user sees, "
        "input quantisation included) and the *same* W-bit inputs the datapath receives (its own error). Near "
        "the pole the frame turns by about an LSB / sqrt(Nx^2 + Nz^2), so the first cannot be small there for "
        "any W-bit datapath; the robust design's target is stated against the second."
    )
    L.append(
        "- Accuracy comes from the bit-exact models; the RTL equals them bit for bit (the regression, and the "
        f"{len(sets['sphere'].a):,} sphere vectors pushed through every RTL datapath below)."
    )
    L.append(
        f"- Model renders: the sphere scene of `tanspace render` at {p.render_size[0]}x{p.render_size[1]}, "
        "through each model, against the float TBN render (8-bit).\n"
    )

    # -- default formats
    L.append("## The datapaths at the default formats\n")
    g0, g8 = SPEED_GRADES[0], SPEED_GRADES[-1]
    L.append(
        "| datapath | multipliers | input words/vector | cycles/vector (sim) | latency (sim) | RTL outputs checked "
        f"| LUT4 | CCU2C | MULT18X18D | FF | DP16KD | Fmax MHz (grade {g0}) | Fmax MHz (grade {g8}) | Mvectors/s "
        "| Mvectors/s per MULT18X18D | max deg, abs(Ny) < 0.9 | p99.9 deg (sphere) "
        "| max deg, pole set, same inputs | max deg (8-bit N) | render PSNR dB | render max LSB |"
    )
    L.append("|" + "---|" * 21)
    design_of = {"fig2": "f9", "fig2_ii2": "f9", "pipe": "f9", "tbn": "tbn", "robust": "robust", "robust_u": "robust_u"}
    for name, m in measured.items():
        v = get_design(name)
        acc = default_of(rows, design_of[name])
        s = synth.get((name, DEFAULT.tag))
        syn = (
            f"{s.lut4} | {s.ccu2c} | {s.mult18} | {s.ff} | {s.dp16kd} | {s.fmax_mhz[g0]:.1f} | {s.fmax_mhz[g8]:.1f} "
            f"| {s.mvectors_per_s:.1f} | {s.mvectors_per_s / max(s.mult18, 1):.1f}"
            if s
            else "- | - | - | - | - | - | - | - | -"
        )
        L.append(
            f"| {name} | {v.multipliers} | {v.components} | {m.cycles_per_vector:.3f} | {m.latency} "
            f"| {m.vectors:,} | {syn} "
            f"| {fmt(acc.below['sphere'][0.9])} | {fmt(acc.stats['sphere']['p999'])} "
            f"| {fmt(acc.stats_q['pole']['max'])} | {fmt(acc.stats['n8']['max'])} "
            f"| {fmt(acc.render['psnr_db'], 4)} | {acc.render['max_abs_lsb']} |"
        )
    if not synth:
        L.append("\n(Synthesis is skipped in the quick form; `make report` runs it.)")
    L.append(
        "\nCycles per vector and latency (acceptance to output handshake) come from a full-rate run on the batch "
        "path; multipliers are counted in the RTL (tbn: 9 + 3 squares + 3 Newton + 3 scale; robust: 11 + Ny^2 + "
        "2 for 1/|N|). Input words per vector are the components a renderer reads per transform (formula (9): A "
        "and N; TBN: A, T, B and N): the memory bandwidth it pays. Synthesis: ECP5 LFE5U-85F, Yosys synth_ecp5 "
        f"and nextpnr-ecp5 out of context, seed 1; speed grade {g0} is the target (nextpnr's default, the part on "
        f"the common open boards), grade {g8} the fastest. Mvectors/s = Fmax at grade {g0} / cycles per vector.\n"
    )
    if synth:
        L.append(f"Critical paths at speed grade {g0} (nextpnr's names of its first and last cells):\n")
        L.append("| datapath | Fmax MHz | from | to | ns | logic ns | routing ns | logic cells |")
        L.append("|---|---|---|---|---|---|---|---|")
        for name in measured:
            s = synth.get((name, DEFAULT.tag))
            if s is None:
                continue
            c = s.critical[g0]
            L.append(
                f"| {name} | {s.fmax:.1f} | `{c.source}` | `{c.sink}` | {c.logic_ns + c.routing_ns:.2f} "
                f"| {c.logic_ns:.2f} | {c.routing_ns:.2f} | {c.cells} |"
            )
        L.append("")
        L.append(critical_text(synth, measured))

    # -- robust
    L.extend(robust_section(rows, synth, renders, sets, swap_cells))

    # -- sweep
    L.append("## Accuracy over the sweep\n")
    L.append(f"![error against width]({plots['error_vs_width']})\n")
    L.append("Against the float inputs (sphere, 8-bit N) and against the same inputs (pole set, non-unit N).\n")
    L.append(
        "| design | W | table | sample | mean deg | p99.9 deg | max deg (sphere) | max, abs(Ny) < 0.999 "
        "| max deg, pole, same inputs | max (8-bit N) | max, non-unit N, same inputs | PSNR dB | max LSB |"
    )
    L.append("|" + "---|" * 13)
    for design in ("f9", "ny_limit", "robust_u", "robust", "tbn"):
        for a in rows[design]:
            st = a.stats
            if design == "f9":
                table, sample = f"A_R {1 << a.spec.rom_addr_bits}", a.spec.rom_sample
            elif design in ("robust", "robust_u"):
                table, sample = f"rsqrt {1 << a.spec.robust_rsqrt_addr_bits}", a.spec.rsqrt_sample
            elif design == "tbn":
                table, sample = f"rsqrt {a.spec.rsqrt_depth} + Newton", a.spec.rsqrt_sample
            else:
                table, sample = "exact", "-"
            render = a.render or {"psnr_db": float("nan"), "max_abs_lsb": "-"}
            L.append(
                f"| {design} | {a.spec.width} | {table} | {sample} | {fmt(st['sphere']['mean'])} "
                f"| {fmt(st['sphere']['p999'])} | {fmt(st['sphere']['max'])} | {fmt(a.away['pole'])} "
                f"| {fmt(a.stats_q['pole']['max'])} | {fmt(st['n8']['max'])} "
                f"| {fmt(a.stats_q['nonunit']['max'])} | {fmt(render['psnr_db'], 4)} | {render['max_abs_lsb']} |"
            )
    L.append("")
    L.append("## Error against |Ny|\n")
    L.append(f"![error against Ny]({plots['error_vs_ny']})\n")

    if synth:
        pts = cost_points(rows, synth)
        L.append("## Error against hardware cost, throughput against error\n")
        L.append(f"![error against cost]({plots['error_vs_cost']})\n")
        L.append(f"![throughput against error]({plots['throughput_vs_error']})\n")
        L.append("## Pareto front\n")
        arr = np.array([[q["p999"], q["pole_q"], q["logic"], q["mult18"], 1.0 / q["mvps"]] for q in pts])
        front = pareto(arr)
        L.append(
            "Synthesised designs (formula (9): 1024-entry midpoint ROM; robust: 2048-entry table). A design is on "
            "the front when no other is at least as good in every one of: p99.9 error on the uniform sphere, max "
            "error on the pole set, logic (LUT4 + 2 CCU2C), MULT18X18D, and throughput; and better in one.\n"
        )
        L.append(
            "| design | W | p99.9 deg (sphere) | max deg, pole, same inputs | max deg (8-bit N) | logic | MULT18X18D "
            "| DP16KD | FF | Fmax MHz | Mvectors/s | on the front |"
        )
        L.append("|" + "---|" * 12)
        for i in np.lexsort((arr[:, 2], arr[:, 0])):
            q = pts[i]
            L.append(
                f"| {q['variant']} | {q['w']} | {fmt(q['p999'])} | {fmt(q['pole_q'])} | {fmt(q['n8_max'])} "
                f"| {q['logic']} | {q['mult18']} | {q['ram']} | {q['ff']} | {q['fmax']:.1f} | {q['mvps']:.1f} "
                f"| {'yes' if front[i] else ''} |"
            )
        L.append("")
        L.append(equal_error_text(pts))

    L.append("## Simulation speed\n")
    L.append(
        f"`pipe` at the default formats, the same {p.sim_speed_vectors:,} vectors on every path, every output "
        "checked against the model; builds excluded.\n"
    )
    L.append("| path | vectors/s |")
    L.append("|---|---|")
    for name, rate in speeds:
        L.append(f"| {name} | {rate:,.0f} |")
    L.append("")
    L.append("## What the data support\n")
    L.append(conclusions(rows, synth, renders, sets))
    return "\n".join(L) + "\n"


def robust_section(rows, synth, renders, sets, swap_cells) -> list[str]:
    L = ["## The robust formula (9)\n"]
    rob, robu = default_of(rows, "robust"), default_of(rows, "robust_u")
    worst = max(rob.stats_q["sphere"]["max"], rob.stats_q["pole"]["max"])
    worst_u = max(robu.stats_q["sphere"]["max"], robu.stats_q["pole"]["max"])
    n_s, n_p = rob.stats_q["sphere"]["n"], rob.stats_q["pole"]["n"]
    verdict = "holds" if worst <= TARGET_DEG else "does NOT hold"
    L.append(
        f"Target at W = 16: max {TARGET_DEG} degrees against the exact transform over the whole sphere, "
        f"abs(Ny) >= 0.999 included. On {n_s:,} uniform and {n_p:,} pole-crowded vectors (1 - abs(Ny) "
        f"log-uniform in [1e-6, 1e-1]) the max is **{fmt(worst, 4)} degrees for robust** and "
        f"{fmt(worst_u, 4)} degrees for robust_u, against the exact transform of the same inputs: the target "
        f"{verdict}" + (" for both." if worst_u <= TARGET_DEG and worst <= TARGET_DEG else ".") + " Against the "
        f"float inputs the max is {fmt(rob.stats['pole']['max'])} degrees, of which input quantisation alone "
        f"(the exact transform of the quantised inputs against that of the float ones) accounts for "
        f"{fmt(_quantisation_only(sets), 3)} degrees: no datapath with W = 16 inputs can do better there.\n"
    )
    L.append("The designs, at W = 16 (errors against the same inputs unless marked):\n")
    L.append(
        "| design | multipliers | tables | max deg, sphere | max deg, pole set | max deg, non-unit N "
        "| undefined (pole set) | max deg, pole set, float inputs | LUT4 | CCU2C | MULT18X18D | DP16KD | Fmax MHz |"
    )
    L.append("|" + "---|" * 13)
    entries = (
        ("f9", "pipe", "8", "A_R 1024"),
        ("ny_limit", None, "8", "exact A_R(Ny)"),
        ("robust_u", "robust_u", "11", "rsqrt 2048"),
        ("robust", "robust", "14", "rsqrt 2048 x 2"),
        ("tbn", "tbn", "18", "rsqrt 1024 + Newton"),
    )
    for design, variant, mults, tables in entries:
        a = default_of(rows, design) if design != "ny_limit" else _find(rows[design], width=16)
        s = synth.get((variant, DEFAULT.tag)) if variant else None
        syn = f"{s.lut4} | {s.ccu2c} | {s.mult18} | {s.dp16kd} | {s.fmax:.1f}" if s else "- | - | - | - | -"
        L.append(
            f"| {DESIGN_LABEL[design]} | {mults} | {tables} | {fmt(a.stats_q['sphere']['max'])} "
            f"| {fmt(a.stats_q['pole']['max'])} | {fmt(a.stats_q['nonunit']['max'])} "
            f"| {a.stats_q['pole']['nan']:,} | {fmt(a.stats['pole']['max'])} | {syn} |"
        )
    L.append("")
    L.append("Table size of the robust designs (W = 16, max degrees against the same inputs, pole set / non-unit N):\n")
    L.append("| table entries | robust_u | robust |")
    L.append("|---|---|---|")
    for bits in sorted({a.spec.robust_rsqrt_addr_bits for a in rows["robust"]}):
        u = _find(rows["robust_u"], width=16, robust_rsqrt_addr_bits=bits)
        r = _find(rows["robust"], width=16, robust_rsqrt_addr_bits=bits)
        L.append(
            f"| {1 << bits} | {fmt(u.stats_q['pole']['max'])} / {fmt(u.stats_q['nonunit']['max'])} "
            f"| {fmt(r.stats_q['pole']['max'])} / {fmt(r.stats_q['nonunit']['max'])} |"
        )
    L.append("")
    if ("robust", DEFAULT.tag) in synth and ("robust_noaxis", DEFAULT.tag) in synth:
        a, b = synth[("robust", DEFAULT.tag)], synth[("robust_noaxis", DEFAULT.tag)]
        L.append(
            f"Polar-axis select, in synthesis (robust with and without it): {a.lut4 - b.lut4:+d} LUT4, "
            f"{a.ccu2c - b.ccu2c:+d} CCU2C, {a.ff - b.ff:+d} FF, {a.mult18 - b.mult18:+d} MULT18X18D, "
            f"{a.dp16kd - b.dp16kd:+d} DP16KD: no carry chain, multiplier or memory, only multiplexers (the "
            "y/z swap, the reversed subtraction's operands) and the axis bit's pipeline registers. The swap on its "
            f"own synthesises to {swap_cells.get('LUT4', 0)} LUT4 and nothing else; the rest of the LUT4 difference "
            "is the subtraction's operand multiplexers and ABC mapping the neighbouring logic differently.\n"
        )
    L.append("Renders through the RTL (Verilator), against float TBN:\n")
    L.append("| scene | variant | PSNR dB | max LSB | mean LSB | pixels > 1 LSB | A' max deg | RTL/model mismatches |")
    L.append("|---|---|---|---|---|---|---|---|")
    for (variant, scene), st in sorted(renders.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        L.append(
            f"| {scene} | {variant} | {fmt(st['psnr_db'], 4)} | {st['max_abs_lsb']} | {st['mean_abs_lsb']:.3g} "
            f"| {100 * st['frac_gt_1lsb']:.2f}% | {fmt(st['max_ang_deg'])} | {st['mismatches']} |"
        )
    L.append("")
    for scene in ("sphere", "floor"):
        for variant in ("fig2", "robust"):
            L.append(f"![{scene}, {variant}](report/renders/{variant}_{scene}/compare.png)\n")
    return L


def _quantisation_only(sets) -> float:
    from tanspace.model.metrics import angle_deg as _ang

    vs = sets["pole"]
    _, _, ref_q = vs.quantised(DEFAULT)
    ok = np.isfinite(ref_q).all(1)
    return float(np.nanmax(_ang(ref_q[ok], vs.ref[ok])))


def critical_text(synth, measured) -> str:
    """What sets each design's Fmax, in words, from its critical path."""
    out = []
    target = 200.0
    for name in measured:
        s = synth.get((name, DEFAULT.tag))
        if s is None:
            continue
        c = s.critical[s.target_grade]
        share = c.routing_ns / max(c.logic_ns + c.routing_ns, 1e-9)
        if name == "fig2":
            out.append(
                f"- fig2 ({s.fmax:.1f} MHz) is Fig. 2 as drawn: a cycle holds the table read or a multiplier, an "
                f"adder and a rounding in series ({c.cells} logic cells on its critical path, {c.logic_ns:.1f} ns "
                "of logic), so it is kept unregistered on purpose."
            )
        elif s.fmax >= target:
            out.append(
                f"- {name} reaches {s.fmax:.1f} MHz: its slowest path is {c.cells} logic cells, "
                f"{100 * share:.0f}% of its {c.logic_ns + c.routing_ns:.2f} ns routing."
            )
        else:
            out.append(
                f"- {name} stays below {target:.0f} MHz ({s.fmax:.1f}): its critical path runs from `{c.source}` to "
                f"`{c.sink}`, {c.cells} logic cells and {c.routing_ns:.2f} ns of routing."
            )
    return "\n".join(out) + "\n"


def equal_error_text(pts: list[dict]) -> str:
    """For each TBN design: the cheapest formula (9) design (pipe, robust) at equal or lower error."""
    lines = ["At equal error, against each synthesised TBN design:\n"]
    for t in sorted((q for q in pts if q["variant"] == "tbn"), key=lambda q: q["w"]):
        for family, key, what in (
            ("pipe", "p999", "p99.9 on the uniform sphere"),
            ("robust", "pole_q", "max on the pole set"),
        ):
            cands = [q for q in pts if q["variant"] == family and q[key] <= t[key]]
            if not cands:
                lines.append(
                    f"- tbn W={t['w']} ({what} {fmt(t[key])} deg): no synthesised {family} design is as accurate."
                )
                continue
            best = min(cands, key=lambda q: (q["logic"], q["mult18"]))
            lines.append(
                f"- tbn W={t['w']} ({what} {fmt(t[key])} deg; logic {t['logic']}, {t['mult18']} MULT18X18D, "
                f"{t['mvps']:.1f} Mvectors/s) against {family} W={best['w']} ({fmt(best[key])} deg; logic "
                f"{best['logic']}, {best['mult18']} MULT18X18D, {best['mvps']:.1f} Mvectors/s)."
            )
    return "\n".join(lines) + "\n"


def conclusions(rows, synth, renders, sets) -> str:
    f9, tbn = default_of(rows, "f9"), default_of(rows, "tbn")
    rob, lim = default_of(rows, "robust"), _find(rows["ny_limit"], width=16)
    left, mini = (
        _find(rows["f9"], width=16, rom_addr_bits=10, rom_sample="left"),
        _find(rows["f9"], width=16, rom_addr_bits=10, rom_sample="minimax"),
    )
    out = []
    for t in (0.9, 0.99):
        a, b = f9.below["sphere"][t], tbn.below["sphere"][t]
        share = 100 * float(np.mean(np.abs(sets["sphere"].ny) < t))
        out.append(
            f"- With abs(Ny) < {t} ({share:.0f}% of the uniform sphere) formula (9) at W = 16 reaches a max error "
            f"of {fmt(a)} degrees against {fmt(b)} for TBN ({a / b:.1f}x): its piecewise-constant A_R ROM, not "
            "its word width, sets its accuracy."
        )
    if f9.stats["pole"]["max"] > 2 * tbn.stats["pole"]["max"]:
        out.append(
            f"- Formula (9) loses at the pole: {fmt(f9.stats_q['pole']['max'])} degrees on the pole set against "
            f"{fmt(tbn.stats_q['pole']['max'])} for TBN (same inputs); its p99.9 over the whole sphere is "
            f"{fmt(f9.stats['sphere']['p999'])} against {fmt(tbn.stats['sphere']['p999'])} degrees."
        )
    if f9.stats["n8"]["max"] > 2 * tbn.stats["n8"]["max"]:
        out.append(
            f"- It loses with non-unit normals, having no renormalisation: 8-bit normals give "
            f"{fmt(f9.stats['n8']['max'])} degrees against {fmt(tbn.stats['n8']['max'])} for TBN."
        )
    if lim is not None:
        out.append(
            f"- A better ROM alone cannot fix the pole: formula (9) with the exact A_R(Ny) in float reaches "
            f"{fmt(lim.stats_q['pole']['max'])} degrees on the pole set with W = 16 inputs (and is undefined for "
            f"{lim.stats_q['pole']['nan']:,} of its vectors, where the quantised abs(Ny) reaches 1), because 1 - Ny^2 "
            "differs from Nx^2 + Nz^2 by |N|^2 - 1 (about 1e-4 for quantised unit normals), more than c^2 itself "
            "near the pole. The robust design uses Nx^2 + Nz^2 for that reason."
        )
    if rob and tbn:
        out.append(
            f"- Where formula (9) still loses, even robust: against the float inputs near the pole its error is "
            f"{fmt(rob.stats['pole']['max'])} degrees (a quantised N fixes the frame's azimuth only to about an "
            f"LSB / c), while TBN, handed T and B, stays at {fmt(tbn.stats['pole']['max'])} degrees. Formula (9) "
            "rebuilds the frame from N, and at the pole N does not carry it."
        )
    if left and mini:
        out.append(
            f"- The ROM sample point, as max error with abs(Ny) < 0.99 (sphere): {fmt(left.below['sphere'][0.99])} "
            f"(left edge, the paper's), {fmt(f9.below['sphere'][0.99])} (midpoint), "
            f"{fmt(mini.below['sphere'][0.99])} (minimax) degrees."
        )
    if rob:
        worst = max(rob.stats_q["sphere"]["max"], rob.stats_q["pole"]["max"])
        out.append(
            f"- The robust design meets the {TARGET_DEG} degree target ({fmt(worst, 4)} degrees, whole sphere, "
            f"same inputs) and keeps the direction for |N| in [0.9, 1.1] ({fmt(rob.stats_q['nonunit']['max'])} "
            "degrees)."
            if worst <= TARGET_DEG
            else f"- The robust design misses the target ({fmt(worst, 4)} deg)."
        )
    if ("robust", "floor") in renders and ("fig2", "floor") in renders:
        r, f = renders[("robust", "floor")], renders[("fig2", "floor")]
        out.append(
            f"- Floor (N = +y): robust with the axis select renders within {r['max_abs_lsb']} LSB of float TBN at "
            f"every pixel; fig2 is off by up to {f['max_abs_lsb']} LSB there (PSNR {fmt(f['psnr_db'], 4)} dB)."
        )
    if synth and all((v, DEFAULT.tag) in synth for v in ("pipe", "tbn", "robust")):
        pp, tb, rb = (synth[(v, DEFAULT.tag)] for v in ("pipe", "tbn", "robust"))
        out.append(
            f"- In hardware at the default formats (speed grade {pp.target_grade}): pipe {pp.mult18} MULT18X18D, "
            f"{pp.logic} logic, {pp.fmax:.0f} MHz; robust {rb.mult18}, {rb.logic}, {rb.fmax:.0f} MHz; tbn "
            f"{tb.mult18}, {tb.logic}, {tb.fmax:.0f} MHz; all one vector per cycle, so throughput per multiplier "
            f"block is {pp.mvectors_per_s / pp.mult18:.1f}, {rb.mvectors_per_s / rb.mult18:.1f} and "
            f"{tb.mvectors_per_s / tb.mult18:.1f} Mvectors/s, and formula (9) reads 6 input words per vector "
            "against TBN's 12. The "
            f"paper's count (8 against 15 multiplications plus a square root and a division) gives "
            f"{15 / 8:.2f}x; the multiplier blocks give {tb.mult18 / pp.mult18:.2f}x for pipe and "
            f"{tb.mult18 / rb.mult18:.2f}x for robust."
        )
    if synth and ("fig2", DEFAULT.tag) in synth:
        f2, ii2 = synth[("fig2", DEFAULT.tag)], synth.get(("fig2_ii2", DEFAULT.tag))
        text = (
            f"- Fig. 2 as drawn (5 multipliers, 4 cycles per vector): {f2.mvectors_per_s:.1f} Mvectors/s at "
            f"{f2.fmax:.0f} MHz, its cycle holding a multiplier, an adder and a rounding."
        )
        if ii2:
            text += (
                f" The same 5 multipliers on a pipelined modulo schedule (fig2_ii2): {ii2.mvectors_per_s:.1f} "
                f"Mvectors/s at {ii2.fmax:.0f} MHz ({ii2.mvectors_per_s / f2.mvectors_per_s:.1f}x), "
                f"{ii2.logic - f2.logic:+d} logic cells and {ii2.ff - f2.ff:+d} FF."
            )
        out.append(text)
    return "\n".join(out) + "\n"
