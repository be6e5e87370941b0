"""The report's Markdown: its tables and sections, written from its data
(tanspace.report.data) alone. ``make docs`` takes the README's report block from
these same functions."""

from __future__ import annotations

import numpy as np

from tanspace.model.reference import TARGET_DEG
from tanspace.model.spec import DEFAULT, Spec
from tanspace.registry import CORES, DESIGNS, families, family_design, family_summary, get_design, role
from tanspace.render.scenes import REPORT_SCENES
from tanspace.report.conclusions import conclusions, critical_text, equal_error_text, fmt, fmt_psnr
from tanspace.report.cost import pareto
from tanspace.report.data import ReportData
from tanspace.report.meshes import mesh_section
from tanspace.report.sweep import N8, NONUNIT, NY_LIMIT, POLE, UNIFORM
from tanspace.synth.ecp5 import ROM_MAX_ADDR_BITS, SEEDS, SPEED_GRADES

#: the sweep table's table-size columns: the Spec fields that set a robust core's 1/c table
TABLE_SIZE_AXES = ("robust_rsqrt_addr_bits", "rsqrt_addr_bits")


def sweep_order(data: ReportData) -> list[str]:
    """The sweep table's families, in the order the report shows them: formula (9), its
    float limit, the robust cores, the baseline; the others in registry order."""
    first = (
        role("formula9").family,
        NY_LIMIT,
        role("pole_safe_unit").family,
        role("pole_safe").family,
        role("baseline").family,
    )
    return [*(d for d in first if d in data.accuracy), *(d for d in data.accuracy if d not in first)]


FORM_LABEL = {"quick": "quick form (the regression's)", "default": "default form", "long": "long form (LONG=1)"}
SET_LABEL = {
    UNIFORM: "uniform sphere",
    POLE: "crowded at the pole",
    N8: "8-bit normals",
    NONUNIT: "|N| in [0.9, 1.1]",
}


def design_label(family: str) -> str:
    """A sweep family in words: the registry's, or the float limit's."""
    if family == NY_LIMIT:
        return "formula (9) with the exact A_R(Ny), float (the limit of any Ny-indexed ROM)"
    return family_summary(family)


def cost_points(data: ReportData) -> list[dict]:
    """One point per synthesised core and format (width and table sizes): its cost beside
    its family's accuracy at that format."""
    pts = []
    for (variant, spec), r in data.synth.items():
        if variant not in CORES:
            continue
        w = spec.width
        acc = data.find(
            get_design(variant).family,
            width=w,
            rom_addr_bits=spec.rom_addr_bits,
            rom_sample=spec.rom_sample,
            robust_rsqrt_addr_bits=spec.robust_rsqrt_addr_bits,
            rsqrt_addr_bits=spec.rsqrt_addr_bits,
        )
        if acc is None:
            continue
        pts.append(
            {
                "variant": variant,
                "w": w,
                "tables": get_design(variant).table_label(spec),
                "logic": r.lut4 + 2 * r.ccu2c,
                "mult18": r.mult18,
                "ff": r.ff,
                "ram": r.dp16kd,
                "fmax": r.fmax,
                "mvps": r.mvectors_per_s,
                "p999": acc.stats[UNIFORM]["p999"],
                "pole_q": acc.stats_q[POLE]["max"],
                "n8_max": acc.stats[N8]["max"],
                "nonunit_q": acc.stats_q[NONUNIT]["max"],
            }
        )
    return pts


def format_steps(data: ReportData) -> str:
    """What each step in word width costs, per core synthesised at several widths (the
    default table sizes): logic, DSP blocks, memories, flip-flops and the grade-6 Fmax."""
    widths: dict[str, dict[int, object]] = {}
    for (variant, spec), r in data.synth.items():
        if spec == Spec(width=spec.width):
            widths.setdefault(variant, {})[spec.width] = r
    stepped = {v: dict(sorted(ws.items())) for v, ws in widths.items() if len(ws) > 1}
    if not stepped:
        return ""
    g0 = SPEED_GRADES[0]
    L = [
        "The cost of each format step (the default tables; the change from the narrower width in brackets):\n",
        f"| datapath | W | logic (LUT4 + 2 CCU2C) | MULT18X18D | DP16KD | FF | Fmax MHz (grade {g0}, min) |",
        "|---|---|---|---|---|---|---|",
    ]
    for variant, ws in stepped.items():
        prev, prev_fmax = None, 0.0
        for w, r in ws.items():
            now = (r.lut4 + 2 * r.ccu2c, r.mult18, r.dp16kd, r.ff)
            cells = [f"{x}" + ("" if prev is None else f" ({x - p:+d})") for x, p in zip(now, prev or now, strict=True)]
            fmax = f"{r.fmax:.1f}" + ("" if prev is None else f" ({r.fmax - prev_fmax:+.1f})")
            L.append(f"| {variant} | {w} | " + " | ".join(cells) + f" | {fmax} |")
            prev, prev_fmax = now, r.fmax
    return "\n".join(L) + "\n"


def table_sizes(spec: Spec) -> tuple[int, ...]:
    """A spec's table address bits, for ordering formats by table size."""
    return (spec.rom_addr_bits, spec.rsqrt_addr_bits, spec.robust_rsqrt_addr_bits)


def table_steps(data: ReportData) -> str:
    """What each table size costs, per core synthesised at several (the default width):
    logic, DSP blocks, memories, flip-flops and the grade-6 Fmax, beside the default tables'."""
    g0 = SPEED_GRADES[0]
    L = []
    for variant in CORES:
        base = data.synth_at(variant)
        sized = [
            (spec, r)
            for (v, spec), r in data.synth.items()
            if v == variant and spec.width == DEFAULT.width and spec != DEFAULT
        ]
        if base is None or not sized:
            continue
        design = get_design(variant)
        for spec, r in sorted([(DEFAULT, base), *sized], key=lambda sr: table_sizes(sr[0])):
            now = (r.lut4 + 2 * r.ccu2c, r.mult18, r.dp16kd, r.ff)
            was = (base.lut4 + 2 * base.ccu2c, base.mult18, base.dp16kd, base.ff)
            cells = [f"{x}" + ("" if spec == DEFAULT else f" ({x - b:+d})") for x, b in zip(now, was, strict=True)]
            fmax = f"{r.fmax:.1f}" + ("" if spec == DEFAULT else f" ({r.fmax - base.fmax:+.1f})")
            L.append(f"| {variant} | {design.table_label(spec)} | " + " | ".join(cells) + f" | {fmax} |")
    if not L:
        return ""
    head = [
        f"The cost of each table size (W = {DEFAULT.width}; the change from the default tables in brackets; the "
        f"sizes the sweep measures beyond {1 << ROM_MAX_ADDR_BITS} entries are not synthesised: `hdl/ts_rom.v` maps "
        f"up to {1 << ROM_MAX_ADDR_BITS} words onto DP16KD blocks and stops elaboration beyond):\n",
        f"| datapath | tables | logic (LUT4 + 2 CCU2C) | MULT18X18D | DP16KD | FF | Fmax MHz (grade {g0}, min) |",
        "|---|---|---|---|---|---|---|",
    ]
    return "\n".join(head + L) + "\n"


def slowest_format(data: ReportData) -> str:
    """The lowest grade-6 Fmax (the minimum over seeds) of each pipelined core over every
    format synthesised: the clock a user can count on whatever format they choose."""
    g0 = SPEED_GRADES[0]
    rows = []
    for variant in CORES:
        if variant == role("as_drawn").name:
            continue
        runs = [(r.fmax, spec) for (v, spec), r in data.synth.items() if v == variant]
        if len(runs) < 2:
            continue
        fmax, spec = min(runs, key=lambda fs: fs[0])
        label = f"W = {spec.width}, {get_design(variant).table_label(spec)}"
        rows.append(f"| {variant} | {len(runs)} | {fmax:.1f} | {label} |")
    if not rows:
        return ""
    head = [
        f"Each pipelined core's slowest format (grade {g0}, the minimum over seeds, over every format synthesised):\n",
        "| datapath | formats synthesised | lowest Fmax MHz | at |",
        "|---|---|---|---|",
    ]
    return "\n".join(head + rows) + "\n"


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
            f"| {fmt(acc.below[UNIFORM][0.9])} | {fmt(acc.stats[UNIFORM]['p999'])} "
            f"| {fmt(acc.stats_q[POLE]['max'])} | {fmt(acc.stats[N8]['max'])} "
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
        "path; multipliers are counted in the RTL ("
        + "; ".join(f"{d.name}: {d.multiplier_terms}" for d in DESIGNS.values() if d.name in measured)
        + "). Input words per vector are the components a renderer reads per transform (formula (9): A and N; "
        "TBN: A, T, B and N): the memory bandwidth it pays. Synthesis: ECP5 LFE5U-85F, Yosys synth_ecp5 and "
        f"nextpnr-ecp5 out of context, {len(SEEDS)} placement seeds, the Fmax the minimum over them; speed grade "
        f"{g0} is the target (nextpnr's default, the part on the common open boards), grade {g8} the fastest. "
        f"Mvectors/s = Fmax at grade {g0} / cycles per vector.\n"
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


def axis_section(data: ReportData) -> list[str]:
    """Each core behind its AXI4-Stream face (hdl/ts_axis.v) beside the bare core, at the
    default formats: the face is wires and lane padding, the sideband is registers."""
    if not data.axis_synth:
        return []
    from tanspace.synth.ecp5 import AXIS_SIDEBAND

    g0 = SPEED_GRADES[0]
    L = [
        "## Behind the AXI4-Stream face\n",
        f"Each core synthesised behind `hdl/ts_axis.v` with a video stream's sideband ({AXIS_SIDEBAND.text}: "
        f"{AXIS_SIDEBAND.width} bits carried beside each vector, through the shell's skid, a register line as "
        "deep as the datapath and the output FIFO) beside the same core on its own ports, both synthesised from "
        "the same sources in one run, at the default formats; "
        f"Fmax at grade {g0}, the minimum over {len(SEEDS)} seeds. The lanes are wires: what the face adds is "
        "the sideband's flip-flops, and the FIFO's wider word.\n",
        f"| datapath | LUT4 bare / AXI | FF bare / AXI | DP16KD bare / AXI | Fmax MHz (grade {g0}) bare / AXI "
        "| added FF | added LUT4 |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, by in data.axis_synth.items():
        s, a = by["core"], by["axis"]
        L.append(
            f"| {name} | {s.lut4} / {a.lut4} | {s.ff} / {a.ff} | {s.dp16kd} / {a.dp16kd} "
            f"| {s.fmax:.1f} / {a.fmax:.1f} | {a.ff - s.ff:+d} | {a.lut4 - s.lut4:+d} |"
        )
    return [*L, ""]


def fit_section(data: ReportData) -> list[str]:
    """The cheapest core per scene (tanspace fit): per scene and budget, the overall cheapest
    core at its format beside the same core at the default formats, the next cheaper format's
    error, and the render check on the RTL."""
    if not data.fits:
        return []
    from tanspace.fit.budget import FORMS
    from tanspace.report.fits import cheapest_of

    g0 = SPEED_GRADES[0]
    when = f" (measured {data.fits_written}, after the rest)" if data.fits_written else ""
    L = [
        "## The cheapest core per scene\n",
        "`tanspace fit` (docs/fit.md) on the built-in map's scenes and on two generated meshes"
        f"{when}: every core's formats searched cheapest first on the scene's own pixels through the bit-exact "
        f"models, the winners synthesised, the cheapest named by MULT18X18D, then DP16KD, then logic cells. "
        f"Budgets: {FORMS.split(', e.g.')[0]}: the core drawing as the float TBN shader it replaces draws (on "
        "the map scenes float TBN's image is the truth; on a mesh the truth is the baker's decode, and float TBN "
        "on the interpolated frame is a pixel or two off it). The cheapest core is then "
        "rendered through its RTL at its format and at the next cheaper one, and the render's own statistics "
        "say whether the budget holds.\n",
        f"| scene | budget | cheapest core: format | its error (max LSB, deg) | MULT18X18D / DP16KD / LUT4 / Fmax "
        f"(grade {g0}) | the core at the default formats | next cheaper format: its error | RTL render check |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for f in data.fits:
        scene = f"{f['source']} {f['scene']}"
        budget = f["budget"]["text"]
        found = cheapest_of(f)
        if found is None:
            L.append(f"| {scene} | {budget} | no core meets it | | | | | |")
            continue
        best, core, win, cheap = found
        w, s = core["winner"], core["synth"]
        d = data.synth_at(best["core"])
        default = f"{d.mult18} / {d.dp16kd} / {d.lut4} / {d.fmax:.0f} MHz" if d else "not synthesised"
        c = core["cheaper_fails"]
        cheaper = f"`{c['spec']}`: max {c['max_lsb']} LSB, {c['broken']:,} pixels over" if c else "none cheaper"
        check = (
            f"winner {'holds' if win['holds'] else 'BREAKS'} ({win['broken']:,} over, max {win['max_lsb']} LSB)"
            if win
            else "not rendered"
        )
        if cheap:
            check += f"; cheaper {'breaks' if not cheap['holds'] else 'HOLDS'} ({cheap['broken']:,} over)"
        L.append(
            f"| {scene} | {budget} | {best['core']}: `{best['spec']}` | {w['max_lsb']}, {w['max_deg']:.3g} | "
            f"{s['mult18']} / {s['dp16kd']} / {s['lut4']} / {s['fmax_mhz']:.0f} MHz | {default} | {cheaper} | {check} |"
        )
    return [*L, ""]


def method_section(data: ReportData) -> list[str]:
    """The report's title, provenance and method: formats, vector sets, error references."""
    p = data.plan
    L = ["# tanspace: speed against error\n"]
    L.append(
        f"Written by `tanspace sweep` (`make report`), {FORM_LABEL[data.form]}, {data.written}, in "
        f"{data.seconds:.0f} s on {data.cpus} cores. Every number here was computed by that run; nothing is "
        "typed by hand." + reuse_text(data) + "\n"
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
        f"{data.sets[UNIFORM]:,} sphere vectors pushed through every RTL datapath below)."
    )
    L.append(
        f"- Model renders: the sphere scene of `tanspace render` at {p.render_size[0]}x{p.render_size[1]}, "
        "through each model, against the float TBN render (8-bit).\n"
    )
    return L


def sweep_section(data: ReportData, plots: dict[str, str]) -> list[str]:
    """Accuracy of every design over the sweep of widths and table sizes, and against |Ny|."""
    L = ["## Accuracy over the sweep\n"]
    L.append(f"![error against width]({plots['error_vs_width']})\n")
    L.append("Against the float inputs (sphere, 8-bit N) and against the same inputs (pole set, non-unit N).\n")
    L.append(
        "| design | W | table | sample | mean deg | p99.9 deg | max deg (sphere) | max, abs(Ny) < 0.999 "
        "| max deg, pole, same inputs | max (8-bit N) | max, non-unit N, same inputs | PSNR dB | max LSB |"
    )
    L.append("|" + "---|" * 13)
    for design in sweep_order(data):
        for a in data.accuracy[design]:
            st = a.stats
            if design == NY_LIMIT:
                table, sample = "exact", "-"
            else:
                core = family_design(design)
                table = core.table_label(a.spec)
                sample = a.spec.rom_sample if "ar" in core.tables else a.spec.rsqrt_sample
            render = a.render or {"psnr_db": float("nan"), "max_abs_lsb": "-"}  # no model render: "-"
            L.append(
                f"| {design} | {a.spec.width} | {table} | {sample} | {fmt(st[UNIFORM]['mean'])} "
                f"| {fmt(st[UNIFORM]['p999'])} | {fmt(st[UNIFORM]['max'])} | {fmt(a.away[POLE])} "
                f"| {fmt(a.stats_q[POLE]['max'])} | {fmt(st[N8]['max'])} "
                f"| {fmt(a.stats_q[NONUNIT]['max'])} | {fmt_psnr(render['psnr_db'])} | {render['max_abs_lsb']} |"
            )
    L.append("")
    L.append("## Error against |Ny|\n")
    L.append(f"![error against Ny]({plots['error_vs_ny']})\n")
    return L


def cost_section(data: ReportData, plots: dict[str, str]) -> list[str]:
    """Error against hardware cost: the plots, the format steps, the Pareto front and the
    equal-error comparison (empty without synthesis)."""
    if not data.synth:
        return []
    pts = cost_points(data)
    L = ["## Error against hardware cost, throughput against error\n"]
    L.append(f"![error against cost]({plots['error_vs_cost']})\n")
    L.append(f"![throughput against error]({plots['throughput_vs_error']})\n")
    if "error_vs_gates" in plots:
        L.append(f"![error against gates]({plots['error_vs_gates']})\n")
    L.append(format_steps(data))
    L.append(table_steps(data))
    L.append(slowest_format(data))
    L.append("## Pareto front\n")
    arr = np.array([[q["p999"], q["pole_q"], q["logic"], q["mult18"], 1.0 / q["mvps"]] for q in pts])
    front = pareto(arr)
    L.append(
        "Every synthesised design, at each width and table size synthesised (the tables column; the defaults "
        f"are the {DEFAULT.rom_depth}-entry midpoint A_R ROM and the {1 << DEFAULT.robust_rsqrt_addr_bits}-entry "
        "1/c table). A design is on "
        "the front when no other is at least as good in every one of: p99.9 error on the uniform sphere, max "
        "error on the pole set, logic (LUT4 + 2 CCU2C), MULT18X18D, and throughput; and better in one.\n"
    )
    L.append(
        "| design | W | tables | p99.9 deg (sphere) | max deg, pole, same inputs | max deg (8-bit N) | logic "
        "| MULT18X18D | DP16KD | FF | Fmax MHz | Mvectors/s | on the front |"
    )
    L.append("|" + "---|" * 13)
    for i in np.lexsort((arr[:, 2], arr[:, 0])):
        q = pts[i]
        L.append(
            f"| {q['variant']} | {q['w']} | {q['tables']} | {fmt(q['p999'])} | {fmt(q['pole_q'])} | {fmt(q['n8_max'])} "
            f"| {q['logic']} | {q['mult18']} | {q['ram']} | {q['ff']} | {q['fmax']:.1f} | {q['mvps']:.1f} "
            f"| {'yes' if front[i] else ''} |"
        )
    L.append("")
    L.append(equal_error_text(pts))
    return L


def speed_section(data: ReportData) -> list[str]:
    """Simulation speed of each path, vectors per second."""
    L = ["## Simulation speed\n"]
    L.append(
        f"`{role('formula9').name}` at the default formats, the same {data.plan.sim_speed_vectors:,} vectors on "
        "every path, every output checked against the model; builds excluded.\n"
    )
    L.append("| path | vectors/s |")
    L.append("|---|---|")
    for name, rate in data.speeds:
        L.append(f"| {name} | {rate:,.0f} |")
    L.append("")
    return L


def report_text(data: ReportData, plots: dict[str, str]) -> str:
    """The whole report.md, section by section."""
    L = method_section(data)
    L.append("## The datapaths at the default formats\n")
    L.append(default_section(data))
    L.extend(axis_section(data))
    L.extend(robust_section(data))
    L.extend(sweep_section(data, plots))
    L.extend(cost_section(data, plots))
    L.extend(mesh_section(data.meshes, data.plan.render_size, data.meshes_written))
    L.extend(fit_section(data))
    L.extend(speed_section(data))
    L.append("## What the data support\n")
    L.append(conclusions(data))
    return "\n".join(L) + "\n"


def reuse_text(data: ReportData) -> str:
    """What the run took from the synthesis cache (build/synth/, keyed by the sources, the
    ROM images, the tools' versions and the flow's settings), so that its time reads right."""
    reused = [r for r in data.synth.values() if r.cached]
    if not reused:
        return ""
    return (
        f" {len(reused)} of its {len(data.synth)} synthesis results came from the cache, made earlier from "
        "the same sources and tools; their own synthesis and place and route took "
        f"{sum(r.seconds for r in reused):.0f} s when they were made, not counted in that time."
    )


def robust_lead(data: ReportData) -> str:
    """The robust section's first paragraph: the target and whether it holds."""
    rob_d, robu_d = role("pole_safe"), role("pole_safe_unit")
    rob, robu = data.default_of(rob_d.family), data.default_of(robu_d.family)
    worst = max(rob.stats_q[UNIFORM]["max"], rob.stats_q[POLE]["max"])
    worst_u = max(robu.stats_q[UNIFORM]["max"], robu.stats_q[POLE]["max"])
    n_s, n_p = rob.stats_q[UNIFORM]["n"], rob.stats_q[POLE]["n"]
    verdict = "holds" if worst <= TARGET_DEG else "does NOT hold"
    return (
        f"Target at W = 16: max {TARGET_DEG} degrees against the exact transform over the whole sphere, "
        f"abs(Ny) >= 0.999 included. On {n_s:,} uniform and {n_p:,} pole-crowded vectors (1 - abs(Ny) "
        f"log-uniform in [1e-6, 1e-1]) the max is **{fmt(worst, 4)} degrees for {rob_d.name}** and "
        f"{fmt(worst_u, 4)} degrees for {robu_d.name}, against the exact transform of the same inputs: the target "
        f"{verdict}" + (" for both." if worst_u <= TARGET_DEG and worst <= TARGET_DEG else ".") + " Against the "
        f"float inputs the max is {fmt(rob.stats[POLE]['max'])} degrees, of which input quantisation alone "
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
    f9_d, base = role("formula9"), role("baseline")
    entries = [(f9_d.family, f9_d), (NY_LIMIT, None)]
    entries += [(d.family, d) for d in DESIGNS.values() if "axis" in d.blocks and not d.synth_only]
    entries.append((base.family, base))
    for design, core in entries:
        a = data.find(design, width=16) if core is None else data.default_of(design)
        if a is None:
            continue
        s = data.synth_at(core.name) if core else None
        # the float limit computes formula (9) itself: the uniform-ROM pipeline's multiplications
        mults = (core or f9_d).multipliers
        tables = core.table_label(DEFAULT) if core else "exact A_R(Ny)"
        syn = f"{s.lut4} | {s.ccu2c} | {s.mult18} | {s.dp16kd} | {s.fmax:.1f}" if s else "- | - | - | - | -"
        L.append(
            f"| {design_label(design)} | {mults} | {tables} | {fmt(a.stats_q[UNIFORM]['max'])} "
            f"| {fmt(a.stats_q[POLE]['max'])} | {fmt(a.stats_q[NONUNIT]['max'])} "
            f"| {a.stats_q[POLE]['nan']:,} | {fmt(a.stats[POLE]['max'])} | {syn} |"
        )
    L.append("")
    sized = [
        (f, family_design(f).sweep[0]) for f in families() if family_design(f).sweep in [(x,) for x in TABLE_SIZE_AXES]
    ]
    L.append("Table size of the robust designs (W = 16, max degrees against the same inputs, pole set / non-unit N):\n")
    L.append("| table entries | " + " | ".join(f for f, _ in sized) + " |")
    L.append("|---|" + "---|" * len(sized))
    sizes = sorted({getattr(a.spec, axis) for f, axis in sized for a in rows.get(f, [])})
    for bits in sizes:
        cells = []
        for f, axis in sized:
            r = data.find(f, width=16, **{axis: bits})
            cells.append(f"{fmt(r.stats_q[POLE]['max'])} / {fmt(r.stats_q[NONUNIT]['max'])}" if r else "-")
        L.append(f"| {1 << bits} | " + " | ".join(cells) + " |")
    L.append("")
    rob_d, noaxis_d = role("pole_safe"), role("no_axis")
    if data.synth_at(rob_d.name) and data.synth_at(noaxis_d.name):
        a, b = data.synth_at(rob_d.name), data.synth_at(noaxis_d.name)
        L.append(
            f"Polar-axis select, in synthesis ({rob_d.name} with and without it): {a.lut4 - b.lut4:+d} LUT4, "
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
    for scene in REPORT_SCENES:
        for variant, sc in renders:
            if sc == scene:
                L.append(f"![{scene}, {variant}](report/renders/{variant}_{scene}/compare.png)\n")
    return L
