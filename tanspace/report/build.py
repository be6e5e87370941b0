"""``tanspace sweep``: run the sweep and write renders/report.md and its plots.

Nothing in the report is typed by hand: every number is computed in this run
(accuracy from the bit-exact models on fixed, seeded vector sets; cycles and
latency from RTL simulation, with every RTL output checked against the model;
area and Fmax from Yosys and nextpnr; simulation speeds measured).

Forms: ``--quick`` (the regression's: small sets, two widths, no synthesis),
default (under 20 minutes), ``--long`` (every width for synthesis, larger ROMs).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..model.f9_fixed import f9_fixed
from ..model.fixed import dequantize, quantize
from ..model.spec import DEFAULT, Spec
from ..model.tbn import tbn_fixed
from ..render.maps import default_map
from ..render.run import model_render
from ..variants import VARIANTS, get_variant
from .cost import measure, pareto, synthesis
from .sweep import Accuracy, accuracy, ny_profile, vector_sets

SET_LABEL = {
    "sphere": "uniform sphere",
    "pole": "crowded at the pole",
    "n8": "8-bit normals",
    "nonunit": "|N| in [0.9, 1.1]",
}


@dataclass
class Plan:
    widths: tuple[int, ...]
    rom_bits: tuple[int, ...]
    samples: tuple[str, ...]
    synth_widths: tuple[int, ...]
    synth: bool
    sim_speed_vectors: int
    render_size: tuple[int, int]


def plan(quick: bool, long: bool) -> Plan:
    if quick:
        return Plan((12, 16), (10,), ("left", "mid"), (), False, 2000, (96, 96))
    return Plan(
        (10, 12, 14, 16, 18),
        (8, 9, 10, 11, 12) if not long else (8, 9, 10, 11, 12, 13),
        ("left", "mid", "minimax"),
        (10, 12, 14, 16, 18) if long else (12, 16, 18),
        True,
        100_000,
        (256, 256),
    )


def engine_for(design: str):
    def f9(inp, spec):
        out = f9_fixed(quantize(inp.a, spec), quantize(inp.n, spec), spec)
        return dequantize(out, spec.frac_bits)

    def tbn(inp, spec):
        q = [quantize(x, spec) for x in (inp.a, inp.t, inp.b, inp.n)]
        return dequantize(tbn_fixed(*q, spec), spec.frac_bits)

    return {"f9": f9, "tbn": tbn}[design]


def fmt(x: float, digits: int = 3) -> str:
    if isinstance(x, str):
        return x
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.{digits}g}"


def run(out_dir: Path, quick: bool = False, long: bool = False, log=print) -> Path:
    t_start = time.perf_counter()
    p = plan(quick, long)
    out_dir.mkdir(parents=True, exist_ok=True)
    img_dir = out_dir / "report"
    img_dir.mkdir(exist_ok=True)
    sets = vector_sets(quick)
    nmap = default_map(128, 128) if quick else default_map(256, 256)

    # ---- accuracy sweep -----------------------------------------------------------------
    log(f"sweep: {len(p.widths)} widths x {len(p.rom_bits)} ROM sizes x {len(p.samples)} sample points")
    f9_rows: list[Accuracy] = []
    for w in p.widths:
        for r in p.rom_bits:
            for sample in p.samples:
                spec = Spec(width=w, rom_addr_bits=r, rom_sample=sample)
                acc = accuracy("f9", spec, sets)
                acc.render = model_render(nmap, "sphere", p.render_size, engine_for("f9"), spec)
                f9_rows.append(acc)
    tbn_rows: list[Accuracy] = []
    for w in p.widths:
        spec = Spec(width=w)
        acc = accuracy("tbn", spec, sets)
        acc.render = model_render(nmap, "sphere", p.render_size, engine_for("tbn"), spec)
        tbn_rows.append(acc)
    log(f"sweep: {len(f9_rows) + len(tbn_rows)} designs measured ({time.perf_counter() - t_start:.0f} s)")

    # ---- cost at the default formats ---------------------------------------------------------
    rtl_names = [v.name for v in VARIANTS.values() if v.rtl]
    measured = {n: measure(get_variant(n), DEFAULT, sets["sphere"]) for n in rtl_names}
    log(f"RTL: {', '.join(f'{n} {m.cycles_per_vector:.2f} cycles/vector' for n, m in measured.items())}")
    synth = {}
    if p.synth:
        specs = [DEFAULT] + [Spec(width=w) for w in p.synth_widths if w != DEFAULT.width]
        synth = synthesis(rtl_names, [DEFAULT])
        synth.update(synthesis(["pipe", "tbn"], specs))
        log(f"synthesis: {len(synth)} results ({time.perf_counter() - t_start:.0f} s)")

    # ---- simulation speed -----------------------------------------------------------------------
    from ..simspeed import all_rates

    a_q, n_q = (
        quantize(sets["sphere"].a[: p.sim_speed_vectors], DEFAULT),
        quantize(sets["sphere"].n[: p.sim_speed_vectors], DEFAULT),
    )
    speeds = all_rates(get_variant("pipe"), DEFAULT, np.concatenate([a_q, n_q], axis=1))

    # ---- |Ny| profile ------------------------------------------------------------------------
    edges = np.logspace(-6, 0, 25)
    profiles = {}
    for label, design, spec in (
        ("f9, R=10 left (the paper)", "f9", Spec(rom_sample="left")),
        ("f9, R=10 mid", "f9", Spec(rom_sample="mid")),
        ("f9, R=10 minimax", "f9", Spec(rom_sample="minimax")),
        ("f9, R=12 mid", "f9", Spec(rom_addr_bits=12) if 12 in p.rom_bits else Spec()),
        ("tbn", "tbn", Spec()),
    ):
        profiles[label] = ny_profile(design, spec, sets, edges)

    # ---- plots --------------------------------------------------------------------------------
    plots = write_plots(img_dir, f9_rows, tbn_rows, measured, synth, profiles, edges, p)

    # ---- the report ---------------------------------------------------------------------------
    text = report_text(
        f9_rows, tbn_rows, measured, synth, speeds, plots, p, sets, quick, long, time.perf_counter() - t_start
    )
    path = out_dir / "report.md"
    path.write_text(text)
    (img_dir / "data.json").write_text(json.dumps(_data(f9_rows, tbn_rows, measured, synth, speeds), indent=1))
    log(f"report: {path} ({time.perf_counter() - t_start:.0f} s)")
    return path


def _acc_dict(a: Accuracy) -> dict:
    below = {k: {str(t): v for t, v in d.items()} for k, d in a.below.items()}
    return {"design": a.design, "spec": a.spec.as_dict(), "stats": a.stats, "below": below, "render": a.render}


def _data(f9_rows, tbn_rows, measured, synth, speeds) -> dict:
    from dataclasses import asdict

    return {
        "f9": [_acc_dict(a) for a in f9_rows],
        "tbn": [_acc_dict(a) for a in tbn_rows],
        "measured": {k: asdict(v) for k, v in measured.items()},
        "synth": {f"{k[0]}@{k[1]}": asdict(v) for k, v in synth.items()},
        "speeds": speeds,
    }


def _find(rows: list[Accuracy], **kw) -> Accuracy | None:
    for a in rows:
        if all(getattr(a.spec, k) == v for k, v in kw.items()):
            return a
    return None


def write_plots(img_dir, f9_rows, tbn_rows, measured, synth, profiles, edges, p) -> dict[str, str]:
    plots = {}
    # error against |Ny|
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    centers = np.sqrt(edges[1:] * edges[:-1])
    for label, prof in profiles.items():
        ax.loglog(centers, prof, marker="o", ms=3, label=label)
    ax.set_xlabel("1 - |Ny| (the pole is at the left)")
    ax.set_ylabel("max angle of A' against the exact transform, degrees")
    ax.set_title("Error against |Ny| at W = 16 (uniform and pole-crowded sets)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(img_dir / "error_vs_ny.png")
    plt.close(fig)
    plots["error_vs_ny"] = "report/error_vs_ny.png"

    # error against width and ROM size (accuracy sweep)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), dpi=110)
    for r in p.rom_bits:
        rows = [_find(f9_rows, width=w, rom_addr_bits=r, rom_sample="mid") for w in p.widths]
        axes[0].semilogy(p.widths, [a.stats["sphere"]["p999"] for a in rows], marker="o", label=f"f9, {1 << r} mid")
        axes[1].semilogy(p.widths, [a.away["pole"] for a in rows], marker="o", label=f"f9, {1 << r} mid")
    for ax, key in ((axes[0], "p999"), (axes[1], "away")):
        vals = [(a.stats["sphere"]["p999"] if key == "p999" else a.away["pole"]) for a in tbn_rows]
        ax.semilogy(p.widths, vals, "k--s", label="tbn")
        ax.set_xlabel("word width W")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("p99.9 angle, uniform sphere, degrees")
    axes[1].set_ylabel("max angle, |Ny| < 0.999 (pole-crowded set), degrees")
    axes[0].legend(fontsize=7)
    fig.suptitle("Accuracy over the sweep (bit-exact models)")
    fig.tight_layout()
    fig.savefig(img_dir / "error_vs_width.png")
    plt.close(fig)
    plots["error_vs_width"] = "report/error_vs_width.png"

    if synth:
        pts = _cost_points(f9_rows, tbn_rows, synth)
        # error against hardware cost
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), dpi=110)
        for name, marker in (("fig2", "v"), ("fig2_ii2", "^"), ("pipe", "o"), ("tbn", "s")):
            sel = [q for q in pts if q["variant"] == name]
            if not sel:
                continue
            axes[0].scatter([q["logic"] for q in sel], [q["p999"] for q in sel], marker=marker, label=name)
            axes[1].scatter([q["mult18"] for q in sel], [q["p999"] for q in sel], marker=marker, label=name)
            for q in sel:
                axes[0].annotate(f"W={q['w']}", (q["logic"], q["p999"]), fontsize=7)
        axes[0].set_xlabel("logic: LUT4 + 2 x CCU2C")
        axes[1].set_xlabel("MULT18X18D")
        for ax in axes:
            ax.set_yscale("log")
            ax.set_ylabel("p99.9 angle, uniform sphere, degrees")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle("Error against hardware cost (ECP5)")
        fig.tight_layout()
        fig.savefig(img_dir / "error_vs_cost.png")
        plt.close(fig)
        plots["error_vs_cost"] = "report/error_vs_cost.png"

        # throughput against error
        fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
        for q in pts:
            ax.scatter(q["p999"], q["mvps"], marker="o" if q["variant"] != "tbn" else "s")
            ax.annotate(f"{q['variant']} W={q['w']}", (q["p999"], q["mvps"]), fontsize=7)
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


def _cost_points(f9_rows, tbn_rows, synth) -> list[dict]:
    pts = []
    for (variant, tag), r in synth.items():
        w = int(tag.split("_")[0][1:])
        rows = tbn_rows if variant == "tbn" else f9_rows
        acc = _find(rows, width=w, rom_addr_bits=10, rom_sample="mid") if variant != "tbn" else _find(rows, width=w)
        if acc is None:
            continue
        pts.append(
            {
                "variant": variant,
                "w": w,
                "logic": r.lut4 + 2 * r.ccu2c,
                "mult18": r.mult18,
                "ff": r.ff,
                "fmax": r.fmax_mhz,
                "mvps": r.mvectors_per_s,
                "p999": acc.stats["sphere"]["p999"],
                "pole_away": acc.away["pole"],
                "n8_max": acc.stats["n8"]["max"],
            }
        )
    return pts


def report_text(f9_rows, tbn_rows, measured, synth, speeds, plots, p, sets, quick, long, seconds) -> str:
    form = "quick form (the regression's)" if quick else ("long form (LONG=1)" if long else "default form")
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    L = []
    L.append("# tanspace: speed against error\n")
    L.append(
        f"Written by `tanspace sweep` (`make report`), {form}, {now}, in {seconds:.0f} s on "
        f"{os.cpu_count()} cores. Every number here was computed by that run; nothing is typed by hand.\n"
    )
    L.append("## Method\n")
    L.append(f"- Default formats: {DEFAULT.describe()}.")
    sizes = ", ".join(f"{SET_LABEL[k]} ({len(v.a):,})" for k, v in sets.items())
    L.append(f"- Vector sets (A uniform on the sphere in all): {sizes}; seeded, the same for every design.")
    L.append(
        "- Error: angle between A' and the exact tangent-space transform of the unquantised float inputs "
        "(float TBN with the frame formula (9) implies for N/|N|), in degrees; input quantisation included."
    )
    L.append(
        "- Accuracy comes from the bit-exact models (the RTL equals them bit for bit: the regression, and the "
        f"{len(sets['sphere'].a):,} sphere vectors below pushed through every RTL datapath here)."
    )
    L.append(
        "- Sphere render: the lat-long sphere scene of `tanspace render` through the model, against the "
        f"float TBN render (8-bit), {p.render_size[0]}x{p.render_size[1]}.\n"
    )

    # -- default formats, side by side
    L.append("## The datapaths at the default formats\n")
    L.append(
        "| datapath | multipliers | cycles/vector (sim) | latency (sim) | RTL outputs checked | LUT4 | CCU2C "
        "| MULT18X18D | FF | DP16KD | Fmax MHz | Mvectors/s | max deg, abs(Ny) < 0.9 | p99.9 deg (sphere) "
        "| max deg (sphere) "
        "| max deg, pole set, abs(Ny) < 0.999 | max deg (pole set) | max deg (8-bit N) | render PSNR dB "
        "| render max LSB |"
    )
    L.append("|" + "---|" * 20)
    f9d = _find(f9_rows, width=16, rom_addr_bits=10, rom_sample="mid")
    tbd = _find(tbn_rows, width=16)
    for name, m in measured.items():
        v = get_variant(name)
        acc = tbd if v.family == "tbn" else f9d
        s = synth.get((name, DEFAULT.tag))
        syn = (
            f"{s.lut4} | {s.ccu2c} | {s.mult18} | {s.ff} | {s.dp16kd} | {s.fmax_mhz:.1f} | {s.mvectors_per_s:.1f}"
            if s
            else "- | - | - | - | - | - | -"
        )
        if acc is None:
            continue
        L.append(
            f"| {name} | {v.multipliers} | {m.cycles_per_vector:.3f} | {m.latency} | {m.vectors:,} | {syn} "
            f"| {fmt(acc.below['sphere'][0.9])} | {fmt(acc.stats['sphere']['p999'])} "
            f"| {fmt(acc.stats['sphere']['max'])} | {fmt(acc.away['pole'])} "
            f"| {fmt(acc.stats['pole']['max'])} | {fmt(acc.stats['n8']['max'])} "
            f"| {fmt(acc.render['psnr_db'], 4)} | {acc.render['max_abs_lsb']} |"
        )
    if not synth:
        L.append("\n(Synthesis is skipped in the quick form; `make report` runs it.)")
    L.append(
        "\nCycles per vector and latency (acceptance to output handshake) come from a full-rate run on the "
        "batch path; multipliers are counted in the RTL (tbn: 9 + 3 squares + 3 Newton + 3 scale).\n"
    )

    # -- accuracy sweep
    L.append("## Accuracy over the sweep\n")
    L.append(f"![error against width]({plots['error_vs_width']})\n")
    L.append(
        "| design | W | ROM | sample | mean deg | p99.9 deg | max deg (sphere) | max, abs(Ny) < 0.999 "
        "| max deg (pole) | p99.9 (8-bit N) | max (8-bit N) | max (non-unit N) | PSNR dB | max LSB |"
    )
    L.append("|" + "---|" * 14)
    for a in f9_rows + tbn_rows:
        st = a.stats
        rom = f"{1 << a.spec.rom_addr_bits}" if a.design != "tbn" else f"rsqrt {a.spec.rsqrt_depth}"
        sample = a.spec.rom_sample if a.design != "tbn" else a.spec.rsqrt_sample
        L.append(
            f"| {a.design} | {a.spec.width} | {rom} | {sample} | {fmt(st['sphere']['mean'])} "
            f"| {fmt(st['sphere']['p999'])} | {fmt(st['sphere']['max'])} | {fmt(a.away['pole'])} "
            f"| {fmt(st['pole']['max'])} | {fmt(st['n8']['p999'])} | {fmt(st['n8']['max'])} "
            f"| {fmt(st['nonunit']['max'])} | {fmt(a.render['psnr_db'], 4)} | {a.render['max_abs_lsb']} |"
        )
    L.append("")
    L.append("## Error against |Ny|\n")
    L.append(f"![error against Ny]({plots['error_vs_ny']})\n")

    if synth:
        pts = _cost_points(f9_rows, tbn_rows, synth)
        L.append("## Error against hardware cost, throughput against error\n")
        L.append(f"![error against cost]({plots['error_vs_cost']})\n")
        L.append(f"![throughput against error]({plots['throughput_vs_error']})\n")
        L.append("## Pareto front\n")
        arr = np.array([[q["p999"], q["logic"], q["mult18"], 1.0 / q["mvps"]] for q in pts])
        front = pareto(arr)
        L.append(
            "Designs synthesised (ROM 1024 mid for formula (9)); a design is on the front when no other is at "
            "least as good in all of p99.9 error (sphere), logic (LUT4 + 2 CCU2C), MULT18X18D and throughput, "
            "and better in one.\n"
        )
        L.append(
            "| design | W | p99.9 deg | max deg, abs(Ny) < 0.999 | max deg (8-bit N) | logic | MULT18X18D | FF "
            "| Fmax MHz | Mvectors/s | on the front |"
        )
        L.append("|" + "---|" * 11)
        order = np.lexsort((arr[:, 1], arr[:, 0]))
        for i in order:
            q = pts[i]
            L.append(
                f"| {q['variant']} | {q['w']} | {fmt(q['p999'])} | {fmt(q['pole_away'])} | {fmt(q['n8_max'])} "
                f"| {q['logic']} | {q['mult18']} | {q['ff']} | {q['fmax']:.1f} | {q['mvps']:.1f} "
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
    L.append(conclusions(f9_rows, tbn_rows, measured, synth, sets))
    return "\n".join(L) + "\n"


def equal_error_text(pts: list[dict]) -> str:
    """For each TBN design: the cheapest formula (9) design at equal or lower p99.9 error."""
    lines = ["At equal error (p99.9 on the uniform sphere), against each synthesised TBN design:\n"]
    f9 = [q for q in pts if q["variant"] == "pipe"]
    for t in sorted((q for q in pts if q["variant"] == "tbn"), key=lambda q: q["w"]):
        ok = [q for q in f9 if q["p999"] <= t["p999"]]
        if not ok:
            lines.append(f"- tbn W={t['w']} (p99.9 {fmt(t['p999'])} deg): no synthesised pipe design is as accurate.")
            continue
        best = min(ok, key=lambda q: (q["logic"], q["mult18"]))
        lines.append(
            f"- tbn W={t['w']} (p99.9 {fmt(t['p999'])} deg, logic {t['logic']}, {t['mult18']} MULT18X18D, "
            f"{t['mvps']:.1f} Mvectors/s) against pipe W={best['w']} (p99.9 {fmt(best['p999'])} deg, logic "
            f"{best['logic']}, {best['mult18']} MULT18X18D, {best['mvps']:.1f} Mvectors/s): "
            f"{t['logic'] / best['logic']:.1f}x the logic, "
            f"{t['mult18'] / max(best['mult18'], 1):.1f}x the multipliers, "
            f"{best['mvps'] / t['mvps']:.2f}x the throughput for pipe; but pipe's max error with abs(Ny) < 0.999 is "
            f"{fmt(best['pole_away'])} deg against {fmt(t['pole_away'])} deg."
        )
    return "\n".join(lines) + "\n"


def conclusions(f9_rows, tbn_rows, measured, synth, sets) -> str:
    f9 = _find(f9_rows, width=16, rom_addr_bits=10, rom_sample="mid")
    left = _find(f9_rows, width=16, rom_addr_bits=10, rom_sample="left")
    mini = _find(f9_rows, width=16, rom_addr_bits=10, rom_sample="minimax")
    tbn = _find(tbn_rows, width=16)
    out = []
    if f9 and tbn:
        ratio = f9.stats["sphere"]["p999"] / tbn.stats["sphere"]["p999"]
        verdict = (
            "about as accurate as"
            if 0.8 <= ratio <= 1.25
            else (f"{ratio:.1f}x less accurate than" if ratio > 1 else f"{1 / ratio:.1f}x more accurate than")
        )
        out.append(
            f"- On the uniform sphere, formula (9) at W=16 (1024-entry midpoint ROM) is {verdict} the TBN baseline "
            f"at the same width: p99.9 {fmt(f9.stats['sphere']['p999'])} deg against "
            f"{fmt(tbn.stats['sphere']['p999'])} deg; sphere render PSNR {fmt(f9.render['psnr_db'], 4)} dB against "
            f"{fmt(tbn.render['psnr_db'], 4)} dB."
        )
        if f9.stats["pole"]["max"] > 2 * tbn.stats["pole"]["max"]:
            out.append(
                f"- Formula (9) loses at the pole: on the pole-crowded set its max error is "
                f"{fmt(f9.stats['pole']['max'])} deg ({fmt(f9.away['pole'])} deg with abs(Ny) < 0.999) against "
                f"{fmt(tbn.stats['pole']['max'])} deg for TBN."
            )
        if f9.stats["n8"]["max"] > 2 * tbn.stats["n8"]["max"]:
            out.append(
                f"- It loses with non-unit normals, having no renormalisation: 8-bit normals give a max error of "
                f"{fmt(f9.stats['n8']['max'])} deg against {fmt(tbn.stats['n8']['max'])} deg for TBN; |N| in "
                f"[0.9, 1.1] gives {fmt(f9.stats['nonunit']['max'])} deg against "
                f"{fmt(tbn.stats['nonunit']['max'])} deg."
            )
    if f9 and tbn:
        share = float(np.mean(np.abs(sets["sphere"].ny) >= 0.99))
        for t in (0.9, 0.99):
            a, b = f9.below["sphere"][t], tbn.below["sphere"][t]
            out.append(
                f"- Restricted to abs(Ny) < {t} ({100 * float(np.mean(np.abs(sets['sphere'].ny) < t)):.0f}% of the "
                f"uniform sphere), the max error is {fmt(a)} deg for formula (9) against {fmt(b)} deg for TBN "
                f"({a / b:.1f}x)."
            )
        out.append(
            f"- The p99.9 over the whole sphere is set by the {100 * share:.1f}% of normals with abs(Ny) >= 0.99, "
            f"where the uniform ROM cannot follow A_R's (1 - Ny^2)^(-3/2) slope: the error grows from band to band "
            f"towards the pole (the plot above)."
        )
    if left and mini and f9:
        vals = {"left edge (the paper's)": left, "midpoint": f9, "minimax": mini}
        parts = ", ".join(
            f"{k} {fmt(v.below['sphere'][0.99])} / {fmt(v.away['pole'])} / {fmt(v.render['psnr_db'], 4)} dB"
            for k, v in vals.items()
        )
        out.append(
            f"- ROM sample point (1024 entries, W=16), as max error for abs(Ny) < 0.99 (sphere) / max error for "
            f"abs(Ny) < 0.999 (pole set) / sphere render PSNR: {parts}."
        )
    if synth and ("pipe", DEFAULT.tag) in synth and ("tbn", DEFAULT.tag) in synth:
        pp, tb = synth[("pipe", DEFAULT.tag)], synth[("tbn", DEFAULT.tag)]
        out.append(
            f"- In hardware, at the default formats: pipe uses {pp.mult18} MULT18X18D and {pp.lut4 + 2 * pp.ccu2c} "
            f"logic (LUT4 + 2 CCU2C) against {tb.mult18} and {tb.lut4 + 2 * tb.ccu2c} for tbn, and runs at "
            f"{pp.fmax_mhz:.0f} MHz against {tb.fmax_mhz:.0f} MHz, one vector per cycle each: "
            f"{tb.mult18 / pp.mult18:.1f}x the multiplier blocks, where the paper's operation count (8 against 15 "
            f"multiplications, plus a square root and a division) gives {15 / 8:.1f}x."
        )
    if synth and ("fig2", DEFAULT.tag) in synth:
        f2 = synth[("fig2", DEFAULT.tag)]
        ii2 = synth.get(("fig2_ii2", DEFAULT.tag))
        text = (
            f"- Fig. 2 as drawn (5 multipliers, 4 cycles per vector) reaches {f2.mvectors_per_s:.1f} Mvectors/s; "
            f"its unpipelined cycle (multiplier, adder and rounding in one clock) limits it to {f2.fmax_mhz:.0f} MHz."
        )
        if ii2:
            text += (
                f" The same 5 multipliers on a modulo schedule (fig2_ii2) give {ii2.mvectors_per_s:.1f} "
                f"Mvectors/s for {ii2.lut4 - f2.lut4:+d} LUT4."
            )
        out.append(text)
    return "\n".join(out) + "\n"
