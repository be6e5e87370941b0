"""One scene's fit: every core searched on the scene's pixels, the winners synthesised, the
overall cheapest named, and the render check of the answer on the RTL (tanspace fit and the
report's "cheapest core per scene" both run it)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tanspace import cluster
from tanspace.fit.budget import Budget
from tanspace.fit.pixels import collect
from tanspace.fit.search import CoreFit, Judge, fit_core
from tanspace.fit.space import cost, spec_text
from tanspace.model.spec import Spec
from tanspace.registry import Design, get_design
from tanspace.render import scenes as sc


class RenderCheckFailed(RuntimeError):
    """The RTL render of the winner broke the budget, or the cheaper format's held it."""


@dataclass
class SceneFit:
    scene: str
    budget: Budget
    pixels: int
    fits: list[CoreFit]
    search_s: float
    min_rate: float | None = None  # Mvectors/s a winner must reach (synthesised Fmax / cycles per vector)

    @property
    def ranked(self) -> list[CoreFit]:
        """The cores with a winner, cheapest first: synthesised MULT18X18D, DP16KD, logic
        cells (LUT4 + 2 CCU2C); unsynthesised, by the cost model's estimate."""

        def rank(f: CoreFit) -> tuple:
            if f.synth:
                return (0, f.synth["mult18"], f.synth["dp16kd"], f.synth["logic"])
            return (1, *cost(get_design(f.core), f.winner).key)

        fast = [f for f in self.fits if f.winner is not None and self.fast_enough(f)]
        return sorted(fast, key=rank)

    def fast_enough(self, f: CoreFit) -> bool:
        return self.min_rate is None or (bool(f.synth) and f.synth["mvectors_per_s"] >= self.min_rate)

    @property
    def cheapest(self) -> CoreFit | None:
        ranked = self.ranked
        return ranked[0] if ranked else None

    def unmet(self) -> str:
        """One line: no core meets the budget (or none of those that do is fast enough),
        and the best format found."""
        slow = [f for f in self.fits if f.winner is not None]
        if slow:
            fastest = max(slow, key=lambda f: f.synth.get("mvectors_per_s", 0.0))
            return (
                f"fit {self.scene}: no core that meets {self.budget.text} reaches {self.min_rate:g} Mvectors/s; the "
                f"fastest: {fastest.core} at {spec_text(fastest.winner)}, "
                f"{fastest.synth.get('mvectors_per_s', 0.0):.0f} Mvectors/s"
            )
        best = min(self.fits, key=lambda f: (f.best_verdict.figures["broken"], f.best_verdict.figures["max_lsb"]))
        v = best.best_verdict.figures
        return (
            f"fit {self.scene}: no format of {', '.join(f.core for f in self.fits)} meets {self.budget.text}; the best "
            f"found: {best.core} at {spec_text(best.best)} ({v['broken']:,} of {v['pixels']:,} pixels over, "
            f"max {v['max_lsb']} LSB, {v['max_deg']:.3g} deg)"
        )

    def as_dict(self, source: str) -> dict[str, object]:
        best = self.cheapest
        return {
            "scene": self.scene,
            "source": source,
            "budget": self.budget.as_dict(),
            "pixels": self.pixels,
            "search_s": self.search_s,
            "min_rate_mvps": self.min_rate,
            "cores": [f.as_dict(get_design(f.core)) for f in self.fits],
            "cheapest": None
            if best is None
            else {
                "core": best.core,
                "spec": spec_text(best.winner),
                "ranked_by": "synthesis" if best.synth else "the cost model (unsynthesised)",
            },
        }

    def table(self) -> str:
        head = (
            f"fit {self.scene}, budget {self.budget.text}:\n"
            "| core | cheapest format that holds | its error | the dearest cheaper format, which fails | judged | "
            "MULT18X18D / DP16KD / LUT4 / CCU2C / Fmax / transistors |\n|---|---|---|---|---|---|"
        )
        return "\n".join([head, *(_line(f, self.budget) for f in self.fits)])


def _line(f: CoreFit, budget: Budget) -> str:
    if f.winner is None:
        v = f.best_verdict.figures
        return (
            f"| {f.core} | none of {f.total} | best found {spec_text(f.best)}: max {v['max_lsb']} LSB, "
            f"{v['max_deg']:.3g} deg, {v['broken']:,} pixels over | | | |"
        )
    v = f.verdict.figures
    cheaper = "none cheaper"
    if f.cheaper is not None:
        c = f.cheaper_verdict.figures
        cheaper = (
            f"{spec_text(f.cheaper)}: max {c['max_lsb']} LSB, {c['broken']:,} pixels over ({c['allowed']:,} allowed)"
        )
    s = f.synth
    synth = (
        f"{s['mult18']} / {s['dp16kd']} / {s['lut4']} / {s['ccu2c']} / {s['fmax_mhz']:.0f} MHz "
        f"({s['mvectors_per_s']:.0f} Mvectors/s) / {s['transistors']:,}"
        if s
        else "not synthesised"
    )
    return (
        f"| {f.core} | {spec_text(f.winner)} | max {v['max_lsb']} LSB ({v['p_lsb']:g} at p{budget.p:g}), "
        f"{v['max_deg']:.3g} deg | {cheaper} | {f.tried} of {f.total} | {synth} |"
    )


#: a winner: (core, format)
Winner = tuple[str, Spec]


def winners(fits: list[CoreFit]) -> list[Winner]:
    """The (core, format) of every fit with a winner, each once, in order."""
    return list(dict.fromkeys((f.core, f.winner) for f in fits if f.winner is not None))


def synth_figures(
    fits: list[CoreFit], scheduler: str | None = None, log: Callable[[str], None] = print, client: Any = None
) -> None:
    """The winners' ECP5 figures (cached; Fmax the slowest seed's) and CMOS transistors
    into each fit's ``synth`` (on ``client``, a dask Client, if given, else on ``scheduler``)."""
    set_figures(fits, winner_figures(winners(fits), scheduler, log, client))


def winner_figures(
    won: list[Winner], scheduler: str | None = None, log: Callable[[str], None] = print, client: Any = None
) -> dict[Winner, dict[str, Any]]:
    """:func:`figures_of`'s table for the winners ``won``, synthesised (on ``client`` if
    given, else on ``scheduler``) and counted in CMOS gates here."""
    from tanspace.synth.cmos import gate_count
    from tanspace.synth.ecp5 import synthesize_each

    if not won:
        return {}
    results = synthesize_each(won, log=log, scheduler=scheduler, client=client)
    return figures_of(won, results, [gate_count(get_design(core), spec) for core, spec in won])


def start_figures(client: Any, won: list[Winner], log: Callable[[str], None] = print) -> cluster.Joined:
    """:func:`synth_figures`' work for the winners ``won`` submitted to ``client`` (a dask
    Client) without waiting: ``results()`` gives :func:`figures_of`'s table."""
    from tanspace.synth.cmos import gate_job
    from tanspace.synth.ecp5 import start_synthesis

    synth = start_synthesis(client, [(core, spec, "core") for core, spec in won], log=log)
    names = [f"CMOS gates of {core} ({spec.tag})" for core, spec in won]
    gates = cluster.start_jobs(client, gate_job, won, names)
    return cluster.Joined([synth, gates], lambda results, counts: figures_of(won, results, counts))


def figures_of(won: list[Winner], results: list, gates: list) -> dict[Winner, dict[str, Any]]:
    """Each winner's figures (a fit's ``synth``) from its SynthResult and GateCount."""
    return {
        w: {
            "lut4": res.lut4,
            "ccu2c": res.ccu2c,
            "mult18": res.mult18,
            "dp16kd": res.dp16kd,
            "ff": res.ff,
            "logic": res.logic,
            "fmax_mhz": res.fmax,
            "mvectors_per_s": res.mvectors_per_s,
            "transistors": g.transistors,
        }
        for w, res, g in zip(won, results, gates, strict=True)
    }


def set_figures(fits: list[CoreFit], figures: dict[Winner, dict[str, Any]]) -> None:
    """Each fit with a winner gets its winner's figures as its ``synth``."""
    for f in fits:
        if f.winner is not None:
            f.synth = dict(figures[(f.core, f.winner)])


def fit_scene(
    prepared: sc.Prepared,
    designs: list[Design],
    budget: Budget,
    *,
    synth: bool = True,
    scheduler: str | None = None,
    log: Callable[[str], None] = print,
    min_rate: float | None = None,
    client: Any = None,
) -> SceneFit:
    """Every core of ``designs`` searched on ``prepared``'s pixels against ``budget``;
    with ``synth``, the winners synthesised; ``min_rate``: the cheapest named among the
    winners that reach that many Mvectors/s."""
    t0 = time.perf_counter()
    groups: dict[tuple[str, ...], list[Design]] = {}
    for d in designs:
        groups.setdefault(d.blocks, []).append(d)
    found: dict[str, CoreFit] = {}
    for blocks, members in groups.items():
        # one group's pixels at a time (about 300 bytes a pixel): freed before the next
        pixels = collect(prepared, blocks, log=log, ref=budget.image)
        judge = Judge({blocks: pixels}, budget)
        for d in members:
            found[d.name] = fit_core(d, judge, log=log, scene=prepared.kind.name)
        count = pixels.pixels
        del pixels, judge
    fits = [found[d.name] for d in designs]
    search_s = time.perf_counter() - t0
    log(f"fit {prepared.kind.name}: searched in {search_s:.1f} s")
    if synth:
        synth_figures(fits, scheduler, log, client)
    return SceneFit(prepared.kind.name, budget, count, fits, search_s, min_rate)


def render_check(
    prepared: sc.Prepared, fit: CoreFit, budget: Budget, sim: str, folder: Path, log: Callable[[str], None] = print
) -> dict[str, object]:
    """The winner's format and the dearest cheaper one rendered through the RTL, the budget
    measured by the render (stats.json's "budget"): the first must hold it, the second
    break it (RenderCheckFailed otherwise)."""
    from tanspace.render.run import render_scene

    design = get_design(fit.core)
    out: dict[str, object] = {}
    for role, spec in (("winner", fit.winner), ("cheaper", fit.cheaper)):
        if spec is None:
            out[role] = None
            continue
        where = folder / f"{fit.core}-{role}"
        b = render_scene(prepared, design, sim, spec, where, log=log, budget=budget)["budget"]
        out[role] = {"core": fit.core, "spec": spec_text(spec), "folder": str(where), **b}
        log(
            f"fit --render: {fit.core} at {spec_text(spec)} ({role}): the RTL's render: {b['broken']:,} of "
            f"{b['pixels']:,} pixels over the budget ({b['allowed']:,} allowed), max {b['max_lsb']} LSB: "
            f"{'holds' if b['holds'] else 'breaks'} {budget.text}"
        )
    if not out["winner"]["holds"]:
        raise RenderCheckFailed(f"fit --render: the winner's RTL render breaks {budget.text}, which its model held")
    if out["cheaper"] is not None and out["cheaper"]["holds"]:
        raise RenderCheckFailed(
            f"fit --render: the cheaper format's RTL render holds {budget.text}, which its model broke"
        )
    return out
