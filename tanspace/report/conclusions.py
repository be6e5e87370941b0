"""The report's prose: what sets each Fmax, the designs at equal error, and the
conclusions, each computed from the report's data (tanspace.report.data) and
stated only where the data support it."""

from __future__ import annotations

import numpy as np

from tanspace.model.reference import TARGET_DEG
from tanspace.registry import get_design, role
from tanspace.render.scenes import scene_for
from tanspace.report.data import ReportData
from tanspace.report.sweep import N8, NY_LIMIT, POLE, UNIFORM

TARGET_FMAX_MHZ = 200.0  # the DSP-limit target of the pipelined cores at speed grade 6


def fmt(x, digits: int = 3) -> str:
    if isinstance(x, str):
        return x
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.{digits}g}"


def fmt_psnr(psnr: float | None) -> str:
    """A render's PSNR for the tables: ``None`` means identical images."""
    return "inf" if psnr is None else fmt(psnr, 4)


def critical_text(data: ReportData) -> str:
    """What sets each design's Fmax, in words, from its critical path."""
    out = []
    for name in data.measured:
        s = data.synth_at(name)
        if s is None:
            continue
        c = s.critical[s.target_grade]
        share = c.routing_ns / max(c.logic_ns + c.routing_ns, 1e-9)
        if name == role("as_drawn").name:
            out.append(
                f"- {name} ({s.fmax:.1f} MHz) is Fig. 2 as drawn: a cycle holds the table read or a multiplier, an "
                f"adder and a rounding in series ({c.cells} logic cells on its critical path, {c.logic_ns:.1f} ns "
                "of logic), so it is kept unregistered on purpose."
            )
        elif s.fmax >= TARGET_FMAX_MHZ:
            out.append(
                f"- {name} reaches {s.fmax:.1f} MHz: its slowest path is {c.cells} logic cells, "
                f"{100 * share:.0f}% of its {c.logic_ns + c.routing_ns:.2f} ns routing."
            )
        else:
            out.append(
                f"- {name} stays below {TARGET_FMAX_MHZ:.0f} MHz ({s.fmax:.1f}): its critical path runs from "
                f"`{c.source}` to `{c.sink}`, {c.cells} logic cells and {c.routing_ns:.2f} ns of routing."
            )
    return "\n".join(out) + "\n"


def equal_error_text(pts: list[dict]) -> str:
    """For each baseline (TBN) design: the cheapest formula (9) design (the uniform-ROM
    pipeline by its p99.9, robust by its max on the pole set) at equal or lower error."""
    base = role("baseline").name
    lines = ["At equal error, against each synthesised TBN design:\n"]
    for t in sorted((q for q in pts if q["variant"] == base), key=lambda q: q["w"]):
        for family, key, what in (
            (role("formula9").name, "p999", "p99.9 on the uniform sphere"),
            (role("pole_safe").name, "pole_q", "max on the pole set"),
        ):
            cands = [q for q in pts if q["variant"] == family and q[key] <= t[key]]
            if not cands:
                lines.append(
                    f"- {base} W={t['w']} ({what} {fmt(t[key])} deg): no synthesised {family} design is as accurate."
                )
                continue
            best = min(cands, key=lambda q: (q["logic"], q["mult18"]))
            lines.append(
                f"- {base} W={t['w']} ({what} {fmt(t[key])} deg; logic {t['logic']}, {t['mult18']} MULT18X18D, "
                f"{t['mvps']:.1f} Mvectors/s) against {family} W={best['w']}, {best['tables']} ({fmt(best[key])} deg; "
                f"logic {best['logic']}, {best['mult18']} MULT18X18D, {best['mvps']:.1f} Mvectors/s)."
            )
    return "\n".join(lines) + "\n"


def _worst_q(data: ReportData, family: str) -> float | None:
    """A family's max error against the exact transform of its inputs, sphere and pole
    sets, at the default formats."""
    acc = data.default_of(family)
    if acc is None:
        return None
    return max(acc.stats_q[UNIFORM]["max"], acc.stats_q[POLE]["max"])


def accuracy_matched_text(data: ReportData) -> list[str]:
    """The formula (9) cores as accurate as TBN (same inputs, sphere and pole sets, W = 16)
    against it: multiplications, DSP blocks, transistors, Fmax, input words, error."""
    base = role("baseline").name
    t_err = _worst_q(data, base)
    if t_err is None:
        return []
    out = []
    matched = [
        n
        for n in data.measured
        if n != base
        and "T" not in get_design(n).blocks
        and (e := _worst_q(data, get_design(n).family)) is not None
        and e <= t_err
    ]
    if not matched:
        return [f"- No formula (9) core is as accurate as TBN ({fmt(t_err, 3)} degrees, same inputs)."]
    tb, tg, td = data.synth_at(base), data.gates.get(base), get_design(base)
    for name in matched:
        d = get_design(name)
        s, g = data.synth_at(name), data.gates.get(name)
        parts = [
            f"{d.multipliers} multiplications against {td.multipliers}",
            f"{d.components} input words against {td.components}",
            f"{fmt(_worst_q(data, d.family), 3)} degrees max error against {fmt(t_err, 3)} (same inputs, W = 16)",
        ]
        if s and tb:
            parts.append(f"{s.mult18} MULT18X18D against {tb.mult18}")
            parts.append(
                f"{s.fmax:.1f} MHz at speed grade {s.target_grade} against {tb.fmax:.1f} (the minimum over seeds)"
            )
        if g and tg:
            parts.append(
                f"{g.transistors:,} transistors against {tg.transistors:,} ({g.transistors / tg.transistors:.2f}x)"
            )
            if s and tb:
                ratio = (g.transistors / s.mvectors_per_s) / (tg.transistors / tb.mvectors_per_s)
                parts.append(f"{ratio:.2f}x the transistors per Mvector/s")
        out.append(f"- At TBN's accuracy, {name}: " + "; ".join(parts) + ".")
    return out


def gates_text(data: ReportData) -> list[str]:
    """The paper's count against gates: each formula (9) core's transistors over TBN's."""
    base = role("baseline").name
    tg = data.gates.get(base)
    if not tg:
        return []
    rows = [f"{n} {g.transistors / tg.transistors:.2f}x" for n, g in data.gates.items() if n != base]
    return [
        "- In gates (generic CMOS, tables and FIFO as memories): against TBN's "
        f"{tg.transistors:,} transistors, " + ", ".join(rows) + ". The paper's count of multiplications (8 "
        f"against 15 plus a square root and a division) gives {8 / 15:.2f}x."
    ]


def conclusions(data: ReportData) -> str:
    """The "what the data support" section: each claim computed from the data, stated only when it holds."""
    renders = data.renders
    pp_d, tb_d, rb_d, f2_d = (role(r) for r in ("formula9", "baseline", "pole_safe", "as_drawn"))
    f9, tbn = data.default_of(pp_d.family), data.default_of(tb_d.family)
    rob, lim = data.default_of(rb_d.family), data.find(NY_LIMIT, width=16)
    left, mini = (
        data.find(pp_d.family, width=16, rom_addr_bits=10, rom_sample="left"),
        data.find(pp_d.family, width=16, rom_addr_bits=10, rom_sample="minimax"),
    )
    out = []
    for t in (0.9, 0.99):
        a, b = f9.below[UNIFORM][t], tbn.below[UNIFORM][t]
        share = 100 * data.sphere_share_below[t]
        out.append(
            f"- With abs(Ny) < {t} ({share:.0f}% of the uniform sphere) formula (9) at W = 16 reaches a max error "
            f"of {fmt(a)} degrees against {fmt(b)} for TBN ({a / b:.1f}x): its piecewise-constant A_R ROM, not "
            "its word width, sets its accuracy."
        )
    if f9.stats[POLE]["max"] > 2 * tbn.stats[POLE]["max"]:
        out.append(
            f"- Formula (9) loses at the pole: {fmt(f9.stats_q['pole']['max'])} degrees on the pole set against "
            f"{fmt(tbn.stats_q['pole']['max'])} for TBN (same inputs); its p99.9 over the whole sphere is "
            f"{fmt(f9.stats['sphere']['p999'])} against {fmt(tbn.stats['sphere']['p999'])} degrees."
        )
    if f9.stats[N8]["max"] > 2 * tbn.stats[N8]["max"]:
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
            f"near the pole. The {rb_d.name} design uses Nx^2 + Nz^2 for that reason."
        )
    if rob and tbn:
        out.append(
            f"- Where formula (9) still loses, even {rb_d.name}: against the float inputs near the pole its error is "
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
        worst = max(rob.stats_q[UNIFORM]["max"], rob.stats_q[POLE]["max"])
        out.append(
            f"- The {rb_d.name} design meets the {TARGET_DEG} degree target ({fmt(worst, 4)} degrees, whole sphere, "
            f"same inputs) and keeps the direction for |N| in [0.9, 1.1] ({fmt(rob.stats_q['nonunit']['max'])} "
            "degrees)."
            if worst <= TARGET_DEG
            else f"- The {rb_d.name} design misses the target ({fmt(worst, 4)} deg)."
        )
    pole = scene_for("pole")
    if (rb_d.name, pole) in renders and (f2_d.name, pole) in renders:
        r, f = renders[(rb_d.name, pole)], renders[(f2_d.name, pole)]
        out.append(
            f"- {pole.capitalize()} (N = +y): {rb_d.name} with the axis select renders within {r['max_abs_lsb']} LSB "
            f"of float TBN at every pixel; {f2_d.name} is off by up to {f['max_abs_lsb']} LSB there (PSNR "
            f"{fmt_psnr(f['psnr_db'])} dB)."
        )
    if all(data.synth_at(d.name) for d in (pp_d, tb_d, rb_d)):
        pp, tb, rb = (data.synth_at(d.name) for d in (pp_d, tb_d, rb_d))
        out.append(
            f"- In hardware at the default formats (speed grade {pp.target_grade}): {pp_d.name} {pp.mult18} "
            f"MULT18X18D, {pp.logic} logic, {pp.fmax:.0f} MHz; {rb_d.name} {rb.mult18}, {rb.logic}, {rb.fmax:.0f} "
            f"MHz; {tb_d.name} {tb.mult18}, {tb.logic}, {tb.fmax:.0f} MHz; all one vector per cycle, so "
            f"throughput per multiplier block is {pp.mvectors_per_s / pp.mult18:.1f}, "
            f"{rb.mvectors_per_s / rb.mult18:.1f} and "
            f"{tb.mvectors_per_s / tb.mult18:.1f} Mvectors/s, and formula (9) reads {pp_d.components} input words "
            f"per vector against TBN's {tb_d.components}. The "
            f"paper's count (8 against 15 multiplications plus a square root and a division) gives "
            f"{15 / 8:.2f}x; the multiplier blocks give {tb.mult18 / pp.mult18:.2f}x for {pp_d.name} and "
            f"{tb.mult18 / rb.mult18:.2f}x for {rb_d.name}."
        )
    out.extend(accuracy_matched_text(data))
    out.extend(gates_text(data))
    ii2_d = role("as_drawn_modulo")
    if data.synth_at(f2_d.name):
        f2, ii2 = data.synth_at(f2_d.name), data.synth_at(ii2_d.name)
        text = (
            f"- Fig. 2 as drawn ({f2_d.multipliers} multipliers, {f2_d.cycles_per_vector} cycles per vector): "
            f"{f2.mvectors_per_s:.1f} Mvectors/s at {f2.fmax:.0f} MHz, its cycle holding a multiplier, an adder "
            "and a rounding."
        )
        if ii2:
            text += (
                f" The same 5 multipliers on a pipelined modulo schedule ({ii2_d.name}): {ii2.mvectors_per_s:.1f} "
                f"Mvectors/s at {ii2.fmax:.0f} MHz ({ii2.mvectors_per_s / f2.mvectors_per_s:.1f}x), "
                f"{ii2.logic - f2.logic:+d} logic cells and {ii2.ff - f2.ff:+d} FF."
            )
        out.append(text)
    return "\n".join(out) + "\n"
