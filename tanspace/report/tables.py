"""The report's Markdown: its tables and sections, written from its data
(tanspace.report.data) alone. ``make docs`` takes the README's report block from
these same functions."""

from __future__ import annotations

import numpy as np

from tanspace.model.reference import TARGET_DEG
from tanspace.model.spec import DEFAULT
from tanspace.registry import CORES, family_design, get_design
from tanspace.report.conclusions import conclusions, critical_text, equal_error_text, fmt, fmt_psnr
from tanspace.report.cost import pareto
from tanspace.report.data import ReportData
from tanspace.report.meshes import mesh_section
from tanspace.synth.ecp5 import SEEDS, SPEED_GRADES

#: the sweep table's order; families not named here follow in registry order
SWEEP_FIRST = ("f9", "ny_limit", "robust_u", "robust", "tbn")


def sweep_order(data: ReportData) -> list[str]:
    """The sweep table's families, in the order the report shows them."""
    return [*(d for d in SWEEP_FIRST if d in data.accuracy), *(d for d in data.accuracy if d not in SWEEP_FIRST)]


FORM_LABEL = {"quick": "quick form (the regression's)", "default": "default form", "long": "long form (LONG=1)"}
SET_LABEL = {
    "sphere": "uniform sphere",
    "pole": "crowded at the pole",
    "n8": "8-bit normals",
    "nonunit": "|N| in [0.9, 1.1]",
}
#: the families whose label is more than their first core's summary (registry)
DESIGN_LABEL = {
    "f9": "formula (9), uniform A_R ROM (fig2, fig2_ii2, pipe)",
    "ny_limit": "formula (9) with the exact A_R(Ny), float (the limit of any Ny-indexed ROM)",
}


def design_label(family: str) -> str:
    return DESIGN_LABEL.get(family) or f"{family}: {family_design(family).summary}"


def cost_points(data: ReportData) -> list[dict]:
    """One point per synthesised core and width: its cost beside its family's accuracy."""
    pts = []
    for (variant, spec), r in data.synth.items():
        if variant not in CORES:
            continue
        w = spec.width
        acc = data.find(
            get_design(variant).family,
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


def gates_table(data: ReportData) -> str:
    """Every core in generic CMOS gates (tanspace/synth/cmos.py), beside its grade-6 clock."""
    g0 = SPEED_GRADES[0]
    L = [
        "In generic CMOS gates (Yosys: flattened, Booth multipliers, ABC to NAND/NOR/NOT, `stat -tech cmos`: "
        "4 transistors a NAND or NOR, 2 a NOT, 16 a flip-flop; the tables and the output FIFO kept as memories, "
        f"their bits beside the count, not in it), with the throughput at the grade-{g0} clock (min over seeds):\n",
        "| datapath | NAND + NOR + NOT | flip-flops | transistors | ROM bits | FIFO RAM bits | Mvectors/s "
        "| transistors per Mvector/s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, g in data.gates.items():
        s = data.synth_at(name)
        mvps = s.mvectors_per_s if s else float("nan")
        per = f"{g.transistors / mvps:,.0f}" if s else "-"
        L.append(
            f"| {name} | {g.gates:,} | {g.ff:,} | {g.transistors:,} | {g.rom_bits:,} | {g.ram_bits:,} "
            f"| {fmt(mvps, 4)} | {per} |"
        )
    return "\n".join(L) + "\n"


def default_section(data: ReportData) -> str:
    """The body of "The datapaths at the default formats": the table, the critical paths."""
    measured, synth = data.measured, data.synth
    L = []
    g0, g8 = SPEED_GRADES[0], SPEED_GRADES[-1]
    L.append(
        "| datapath | multipliers | input words/vector | cycles/vector (sim) | latency (sim) | RTL outputs checked "
        f"| LUT4 | CCU2C | MULT18X18D | FF | DP16KD | Fmax MHz (grade {g0}, min over seeds) "
        f"| Fmax MHz (grade {g8}, min) | Mvectors/s "
        "| Mvectors/s per MULT18X18D | max deg, abs(Ny) < 0.9 | p99.9 deg (sphere) "
        "| max deg, pole set, same inputs | max deg (8-bit N) | render PSNR dB | render max LSB |"
    )
    L.append("|" + "---|" * 21)
    for name, m in measured.items():
        v = get_design(name)
        acc = data.default_of(v.family)
        s = data.synth_at(name)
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
            f"| {fmt_psnr(acc.render['psnr_db'])} | {acc.render['max_abs_lsb']} |"
        )
    if synth and any(data.synth_at(n) and data.synth_at(n).fmax_seeds for n in measured):
        L.append("")
        L.append("Fmax over the placement seeds, MHz (min / median / max):\n")
        L.append(f"| datapath | grade {g0} | grade {g8} |")
        L.append("|---|---|---|")
        for name in measured:
            s = data.synth_at(name)
            if s is not None:
                cells = [" / ".join(f"{x:.1f}" for x in s.spread(g)) for g in (g0, g8)]
                L.append(f"| {name} | {cells[0]} | {cells[1]} |")
    if data.gates:
        L.append("")
        L.append(gates_table(data))
    if not synth:
        L.append("\n(Synthesis is skipped in the quick form; `make report` runs it.)")
    L.append(
        "\nCycles per vector and latency (acceptance to output handshake) come from a full-rate run on the batch "
        "path; multipliers are counted in the RTL (tbn: 9 + 3 squares + 3 Newton + 3 scale; robust: 11 + Ny^2 + "
        "2 for 1/|N|; precise: robust_u's 11 + Ny^2 + the interpolation + 2 for the first-order 1/|N|). Input "
        "words per vector are the components a renderer reads per transform (formula (9): A and N; TBN: A, T, B "
        "and N): the memory bandwidth it pays. Synthesis: ECP5 LFE5U-85F, Yosys synth_ecp5 and nextpnr-ecp5 out "
        f"of context, {len(SEEDS)} placement seeds, the Fmax the minimum over them; speed grade {g0} is the target "
        f"(nextpnr's default, the part on the common open boards), grade {g8} the fastest. Mvectors/s = Fmax at "
        f"grade {g0} / cycles per vector.\n"
    )
    if synth:
        L.append(f"Critical paths at speed grade {g0} (nextpnr's names of its first and last cells):\n")
        L.append("| datapath | Fmax MHz | from | to | ns | logic ns | routing ns | logic cells |")
        L.append("|---|---|---|---|---|---|---|---|")
        for name in measured:
            s = data.synth_at(name)
            if s is None:
                continue
            c = s.critical[g0]
            L.append(
                f"| {name} | {s.fmax:.1f} | `{c.source}` | `{c.sink}` | {c.logic_ns + c.routing_ns:.2f} "
                f"| {c.logic_ns:.2f} | {c.routing_ns:.2f} | {c.cells} |"
            )
        L.append("")
        L.append(critical_text(data))
    return "\n".join(L)


def report_text(data: ReportData, plots: dict[str, str]) -> str:
    """The whole report.md."""
    rows, synth, p = data.accuracy, data.synth, data.plan
    L = ["# tanspace: speed against error\n"]
    L.append(
        f"Written by `tanspace sweep` (`make report`), {FORM_LABEL[data.form]}, {data.written}, in "
        f"{data.seconds:.0f} s on {data.cpus} cores. Every number here was computed by that run; nothing is "
        "typed by hand.\n"
    )
    L.append("## Method\n")
    L.append(f"- Default formats: {DEFAULT.describe()}.")
    sizes = ", ".join(f"{SET_LABEL[k]} ({n:,})" for k, n in data.sets.items())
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
        f"{data.sets['sphere']:,} sphere vectors pushed through every RTL datapath below)."
    )
    L.append(
        f"- Model renders: the sphere scene of `tanspace render` at {p.render_size[0]}x{p.render_size[1]}, "
        "through each model, against the float TBN render (8-bit).\n"
    )

    L.append("## The datapaths at the default formats\n")
    L.append(default_section(data))

    # -- robust
    L.extend(robust_section(data))

    # -- sweep
    L.append("## Accuracy over the sweep\n")
    L.append(f"![error against width]({plots['error_vs_width']})\n")
    L.append("Against the float inputs (sphere, 8-bit N) and against the same inputs (pole set, non-unit N).\n")
    L.append(
        "| design | W | table | sample | mean deg | p99.9 deg | max deg (sphere) | max, abs(Ny) < 0.999 "
        "| max deg, pole, same inputs | max (8-bit N) | max, non-unit N, same inputs | PSNR dB | max LSB |"
    )
    L.append("|" + "---|" * 13)
    for design in sweep_order(data):
        for a in rows[design]:
            st = a.stats
            if design == "ny_limit":
                table, sample = "exact", "-"
            else:
                core = family_design(design)
                table = core.table_label(a.spec)
                sample = a.spec.rom_sample if "ar" in core.tables else a.spec.rsqrt_sample
            render = a.render or {"psnr_db": float("nan"), "max_abs_lsb": "-"}  # no model render: "-"
            L.append(
                f"| {design} | {a.spec.width} | {table} | {sample} | {fmt(st['sphere']['mean'])} "
                f"| {fmt(st['sphere']['p999'])} | {fmt(st['sphere']['max'])} | {fmt(a.away['pole'])} "
                f"| {fmt(a.stats_q['pole']['max'])} | {fmt(st['n8']['max'])} "
                f"| {fmt(a.stats_q['nonunit']['max'])} | {fmt_psnr(render['psnr_db'])} | {render['max_abs_lsb']} |"
            )
    L.append("")
    L.append("## Error against |Ny|\n")
    L.append(f"![error against Ny]({plots['error_vs_ny']})\n")

    if synth:
        pts = cost_points(data)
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

    L.extend(mesh_section(data.meshes, p.render_size))

    L.append("## Simulation speed\n")
    L.append(
        f"`pipe` at the default formats, the same {p.sim_speed_vectors:,} vectors on every path, every output "
        "checked against the model; builds excluded.\n"
    )
    L.append("| path | vectors/s |")
    L.append("|---|---|")
    for name, rate in data.speeds:
        L.append(f"| {name} | {rate:,.0f} |")
    L.append("")
    L.append("## What the data support\n")
    L.append(conclusions(data))
    return "\n".join(L) + "\n"


def robust_lead(data: ReportData) -> str:
    """The robust section's first paragraph: the target and whether it holds."""
    rob, robu = data.default_of("robust"), data.default_of("robust_u")
    worst = max(rob.stats_q["sphere"]["max"], rob.stats_q["pole"]["max"])
    worst_u = max(robu.stats_q["sphere"]["max"], robu.stats_q["pole"]["max"])
    n_s, n_p = rob.stats_q["sphere"]["n"], rob.stats_q["pole"]["n"]
    verdict = "holds" if worst <= TARGET_DEG else "does NOT hold"
    return (
        f"Target at W = 16: max {TARGET_DEG} degrees against the exact transform over the whole sphere, "
        f"abs(Ny) >= 0.999 included. On {n_s:,} uniform and {n_p:,} pole-crowded vectors (1 - abs(Ny) "
        f"log-uniform in [1e-6, 1e-1]) the max is **{fmt(worst, 4)} degrees for robust** and "
        f"{fmt(worst_u, 4)} degrees for robust_u, against the exact transform of the same inputs: the target "
        f"{verdict}" + (" for both." if worst_u <= TARGET_DEG and worst <= TARGET_DEG else ".") + " Against the "
        f"float inputs the max is {fmt(rob.stats['pole']['max'])} degrees, of which input quantisation alone "
        f"(the exact transform of the quantised inputs against that of the float ones) accounts for "
        f"{fmt(data.quantisation_only_deg, 3)} degrees: no datapath with W = 16 inputs can do better there."
    )


def robust_section(data: ReportData) -> list[str]:
    rows, renders = data.accuracy, data.renders
    L = ["## The robust formula (9)\n", robust_lead(data) + "\n"]
    L.append("The designs, at W = 16 (errors against the same inputs unless marked):\n")
    L.append(
        "| design | multipliers | tables | max deg, sphere | max deg, pole set | max deg, non-unit N "
        "| undefined (pole set) | max deg, pole set, float inputs | LUT4 | CCU2C | MULT18X18D | DP16KD | Fmax MHz |"
    )
    L.append("|" + "---|" * 13)
    entries = (
        ("f9", "pipe", "A_R 1024"),
        ("ny_limit", None, "exact A_R(Ny)"),
        ("robust_u", "robust_u", "rsqrt 2048"),
        ("robust", "robust", "rsqrt 2048 x 2"),
        ("tbn", "tbn", "rsqrt 1024 + Newton"),
    )
    for design, variant, tables in entries:
        a = data.default_of(design) if design != "ny_limit" else data.find(design, width=16)
        s = data.synth_at(variant) if variant else None
        # the float limit computes formula (9) itself: pipe's multiplications
        mults = get_design(variant or "pipe").multipliers
        syn = f"{s.lut4} | {s.ccu2c} | {s.mult18} | {s.dp16kd} | {s.fmax:.1f}" if s else "- | - | - | - | -"
        L.append(
            f"| {design_label(design)} | {mults} | {tables} | {fmt(a.stats_q['sphere']['max'])} "
            f"| {fmt(a.stats_q['pole']['max'])} | {fmt(a.stats_q['nonunit']['max'])} "
            f"| {a.stats_q['pole']['nan']:,} | {fmt(a.stats['pole']['max'])} | {syn} |"
        )
    L.append("")
    L.append("Table size of the robust designs (W = 16, max degrees against the same inputs, pole set / non-unit N):\n")
    L.append("| table entries | robust_u | robust |")
    L.append("|---|---|---|")
    for bits in sorted({a.spec.robust_rsqrt_addr_bits for a in rows["robust"]}):
        u = data.find("robust_u", width=16, robust_rsqrt_addr_bits=bits)
        r = data.find("robust", width=16, robust_rsqrt_addr_bits=bits)
        L.append(
            f"| {1 << bits} | {fmt(u.stats_q['pole']['max'])} / {fmt(u.stats_q['nonunit']['max'])} "
            f"| {fmt(r.stats_q['pole']['max'])} / {fmt(r.stats_q['nonunit']['max'])} |"
        )
    L.append("")
    if data.synth_at("robust") and data.synth_at("robust_noaxis"):
        a, b = data.synth_at("robust"), data.synth_at("robust_noaxis")
        L.append(
            f"Polar-axis select, in synthesis (robust with and without it): {a.lut4 - b.lut4:+d} LUT4, "
            f"{a.ccu2c - b.ccu2c:+d} CCU2C, {a.ff - b.ff:+d} FF, {a.mult18 - b.mult18:+d} MULT18X18D, "
            f"{a.dp16kd - b.dp16kd:+d} DP16KD: no carry chain, multiplier or memory, only multiplexers (the "
            "y/z swap, the reversed subtraction's operands) and the axis bit's pipeline registers. The swap on its "
            f"own synthesises to {data.swap_cells.get('LUT4', 0)} LUT4 and nothing else; the rest of the LUT4 "
            "difference "
            "is the subtraction's operand multiplexers and ABC mapping the neighbouring logic differently.\n"
        )
    L.append("Renders through the RTL (Verilator), against float TBN:\n")
    L.append("| scene | variant | PSNR dB | max LSB | mean LSB | pixels > 1 LSB | A' max deg | RTL/model mismatches |")
    L.append("|---|---|---|---|---|---|---|---|")
    for (variant, scene), st in sorted(renders.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        L.append(
            f"| {scene} | {variant} | {fmt_psnr(st['psnr_db'])} | {st['max_abs_lsb']} | {st['mean_abs_lsb']:.3g} "
            f"| {100 * st['frac_gt_1lsb']:.2f}% | {fmt(st['max_ang_deg'])} | {st['mismatches']} |"
        )
    L.append("")
    for scene in ("sphere", "floor"):
        for variant in ("fig2", "robust"):
            L.append(f"![{scene}, {variant}](report/renders/{variant}_{scene}/compare.png)\n")
    return L
