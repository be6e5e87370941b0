"""The report's plots, drawn from its data (tanspace.report.data) alone."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from tanspace.model.reference import TARGET_DEG
from tanspace.model.spec import DEFAULT
from tanspace.pyplot import pyplot
from tanspace.registry import CORES, families, family_design, get_design, role
from tanspace.report.data import ReportData
from tanspace.report.sweep import POLE, UNIFORM
from tanspace.report.tables import cost_points


def _save(fig, img_dir: Path, name: str, plots: dict[str, str]) -> None:
    """Write ``fig`` as ``img_dir/<name>.png`` and record its path relative to the report."""
    plt = pyplot()
    fig.tight_layout()
    fig.savefig(img_dir / f"{name}.png")
    plt.close(fig)
    plots[name] = f"report/{name}.png"


def write_plots(data: ReportData, img_dir: Path) -> dict[str, str]:
    """Write the report's PNGs into ``img_dir``; return their paths relative to the
    report (name -> path)."""
    plt = pyplot()
    rows, synth, p = data.accuracy, data.synth, data.plan
    edges = np.asarray(data.ny_edges)
    plots = {}
    fig, ax = plt.subplots(figsize=(7.5, 4.5), dpi=110)
    centers = np.sqrt(edges[1:] * edges[:-1])
    for label, prof in data.ny_profiles.items():
        ax.loglog(centers, np.maximum(np.asarray(prof, dtype=float), 1e-5), marker="o", ms=3, label=label)
    ax.axhline(TARGET_DEG, color="k", lw=0.8, ls=":", label=f"{TARGET_DEG} deg ({role('pole_safe').name} target)")
    ax.set_xlabel("1 - |Ny| (the pole is at the left)")
    ax.set_ylabel("max angle, degrees")
    ax.set_title("Error against |Ny|, W = 16: A' against the exact transform of the same inputs", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    _save(fig, img_dir, "error_vs_ny", plots)

    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2), dpi=110)
    f9 = role("formula9").family
    for r in p.rom_bits:
        sel = [data.find(f9, width=w, rom_addr_bits=r, rom_sample="mid") for w in p.widths]
        axes[0].semilogy(
            p.widths, [a.stats[UNIFORM]["p999"] for a in sel], marker="o", ms=3, label=f"{f9} {1 << r} mid"
        )
        axes[1].semilogy(p.widths, [a.stats_q[POLE]["max"] for a in sel], marker="o", ms=3, label=f"{f9} {1 << r} mid")
    # every other family at its default table sizes
    others = [f for f in families() if f != f9 and f in rows]
    for design, style in zip(others, itertools.cycle(("k--s", "m-^", "c-v", "g-.D", "y-P")), strict=False):
        axes_fields = family_design(design).sweep
        sel = [a for a in rows[design] if all(getattr(a.spec, f) == getattr(DEFAULT, f) for f in axes_fields)]
        axes[0].semilogy([a.spec.width for a in sel], [a.stats[UNIFORM]["p999"] for a in sel], style, label=design)
        axes[1].semilogy([a.spec.width for a in sel], [a.stats_q[POLE]["max"] for a in sel], style, label=design)
    axes[0].set_ylabel("p99.9 angle, uniform sphere (float inputs), degrees")
    axes[1].set_ylabel("max angle, pole-crowded set (same inputs), degrees")
    for ax in axes:
        ax.set_xlabel("word width W")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Accuracy over the sweep (bit-exact models)")
    _save(fig, img_dir, "error_vs_width", plots)

    if synth:
        pts = cost_points(data)
        fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2), dpi=110)
        for name, marker in zip(CORES, itertools.cycle("v^osDPX*"), strict=False):
            sel = [q for q in pts if q["variant"] == name]
            if sel:
                axes[0].scatter([q["logic"] for q in sel], [q["p999"] for q in sel], marker=marker, label=name)
                axes[1].scatter([q["mult18"] for q in sel], [q["p999"] for q in sel], marker=marker, label=name)
                for q in sel:
                    axes[0].annotate(f"W={q['w']}", (q["logic"], q["p999"]), fontsize=6)
        _finish_pair(
            fig,
            axes,
            ("logic: LUT4 + 2 x CCU2C", "MULT18X18D"),
            "p99.9 angle, uniform sphere, degrees",
            "Error against hardware cost (ECP5)",
        )
        _save(fig, img_dir, "error_vs_cost", plots)

        fig, ax = plt.subplots(figsize=(7.5, 4.5), dpi=110)
        for q in pts:
            ax.scatter(q["p999"], q["mvps"])
            ax.annotate(f"{q['variant']} W={q['w']}", (q["p999"], q["mvps"]), fontsize=6)
        ax.set_xscale("log")
        ax.set_xlabel("p99.9 angle, uniform sphere, degrees")
        ax.set_ylabel("throughput, Mvectors/s (Fmax / cycles per vector)")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title("Throughput against error")
        _save(fig, img_dir, "throughput_vs_error", plots)
    if data.gates:
        _gates_plot(data, img_dir, plots)
    return plots


def worst_same_inputs(data: ReportData, family: str) -> float:
    """A family's max error at the default formats against the exact transform of its
    own inputs, over the uniform and the pole sets (degrees)."""
    acc = data.default_of(family)
    return max(acc.stats_q[UNIFORM]["max"], acc.stats_q[POLE]["max"]) if acc else float("nan")


def _gates_plot(data: ReportData, img_dir: Path, plots: dict[str, str]) -> None:
    """Every core's max error against its transistors and against its MULT18X18D, at the default formats."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2), dpi=110)
    for (name, g), marker in zip(data.gates.items(), itertools.cycle("v^osDPX*"), strict=False):
        err = worst_same_inputs(data, get_design(name).family)
        axes[0].scatter([g.transistors], [err], marker=marker, label=name)
        s = data.synth_at(name)
        if s is not None:
            axes[1].scatter([s.mult18], [err], marker=marker, label=name)
    _finish_pair(
        fig,
        axes,
        ("transistors (generic CMOS, tables and FIFO as memories)", "MULT18X18D (ECP5)"),
        "max angle, sphere and pole sets, same inputs, degrees",
        f"Error against gates and against DSP blocks, W = {DEFAULT.width}",
    )
    _save(fig, img_dir, "error_vs_gates", plots)


def _finish_pair(fig, axes, xlabels: tuple[str, str], ylabel: str, title: str) -> None:
    """Two cost panels sharing a log error axis: labels, grid, legend, title."""
    for ax, xlabel in zip(axes, xlabels, strict=True):
        ax.set_xlabel(xlabel)
        ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
