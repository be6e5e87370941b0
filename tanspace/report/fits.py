"""The report's "cheapest core per scene": ``tanspace fit`` on the built-in map's scenes
and on two generated meshes, at two budgets, the winners synthesised, and the overall
cheapest of each checked by rendering it through its RTL at its format and at the next
cheaper one (tanspace.fit.scene)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tanspace import cluster
from tanspace.fit.budget import parse_budget
from tanspace.fit.scene import (
    SceneFit,
    fit_scene,
    render_check,
    set_figures,
    start_figures,
    winner_figures,
    winners,
)
from tanspace.maps import default_map
from tanspace.registry import CORES, get_design
from tanspace.render import scenes as sc
from tanspace.render.quickstart import DEFAULT_MAP
from tanspace.render.scenes import MAP_SCENES, SCENES, Request
from tanspace.report.meshes import mesh_scene

#: the budgets each scene is fitted to: every pixel within 1 level, and 99.9% of them
BUDGETS = ("lsb=1", "lsb=1,p=99.9")
#: the generated meshes fitted (tanspace.mesh.testmeshes): the showcase re-baked with the mirror flip, and the torus
MESHES = ("mirrored", "torus")
#: the size a mesh is rendered at (the map scenes: the built-in map, a texel a pixel; the sphere at this size)
SIZE = (384, 384)


@dataclass
class Searched:
    """One (scene, budget)'s search, before its winners' synthesis and render check."""

    source: str
    budget: str
    prepared: sc.Prepared
    fit: SceneFit


def measure_fits(
    img_dir: Path, sim: str, log: Callable[[str], None] = print, scheduler: str | None = None, client: Any = None
) -> list[dict[str, object]]:
    """Every (scene, budget): the fit's data (tanspace.fit.scene.SceneFit.as_dict), with the
    render check of its cheapest core under "render" (its folders under ``img_dir``/fit);
    the winners synthesised on ``client`` (a dask Client) if given, else on ``scheduler``."""
    searched = search_fits(img_dir, log)
    if client is not None:
        return check_fits(searched, start_fits(client, searched, log).results(), img_dir, sim, log)
    return check_fits(searched, figures_here(searched, scheduler, log), img_dir, sim, log)


def figures_here(
    searched: list[Searched], scheduler: str | None = cluster.THREADS, log: Callable[[str], None] = print
) -> dict:
    """Every search's winners (each once) synthesised on ``scheduler`` and counted here."""
    return winner_figures(winners([f for s in searched for f in s.fit.fits]), scheduler, log)


def search_fits(img_dir: Path, log: Callable[[str], None] = print) -> list[Searched]:
    """Every (scene, budget)'s search for each core's cheapest format (in this process)."""
    designs = [get_design(c) for c in CORES]
    req = Request(nmap=default_map(256, 256), size=SIZE, log=log)
    cases = [(DEFAULT_MAP, name, lambda name=name: SCENES[name].ready(req)) for name in MAP_SCENES]
    cases += [(mesh, "mesh", lambda mesh=mesh: mesh_scene(mesh, img_dir / "meshes", SIZE)[0]) for mesh in MESHES]
    out = []
    for source, scene, ready in cases:
        prepared = ready()
        for text in BUDGETS:
            log(f"report: fit {source} {scene}, budget {text}")
            fit = fit_scene(prepared, designs, parse_budget(text), synth=False, log=log)
            out.append(Searched(source, text, prepared, fit))
    return out


def start_fits(client: Any, searched: list[Searched], log: Callable[[str], None] = print) -> cluster.Joined:
    """Every search's winners (each once) synthesised and counted on ``client``, not waited for."""
    return start_figures(client, winners([f for s in searched for f in s.fit.fits]), log)


def check_fits(
    searched: list[Searched], figures: dict, img_dir: Path, sim: str, log: Callable[[str], None] = print
) -> list[dict[str, object]]:
    """Each search with its winners' ``figures`` (tanspace.fit.scene.figures_of), its
    cheapest core named and render-checked through the RTL: the report's fits data."""
    out = []
    for s in searched:
        set_figures(s.fit.fits, figures)
        result = s.fit.as_dict(s.source)
        best = s.fit.cheapest
        if best is not None:
            folder = img_dir / "fit" / f"{s.source}-{s.fit.scene}-{s.budget.replace(',', '-').replace('=', '')}"
            result["render"] = render_check(s.prepared, best, s.fit.budget, sim, folder, log=lambda _m: None)
        out.append(result)
    return out


def cheapest_of(fit: dict[str, object]) -> tuple[dict, dict, dict | None, dict | None] | None:
    """A fit's cheapest core as the data holds it: (its "cheapest" entry, its core's record,
    the render check's winner and cheaper figures), or None when no core meets the budget."""
    best = fit["cheapest"]
    if best is None:
        return None
    core = next(c for c in fit["cores"] if c["core"] == best["core"])
    render = fit.get("render") or {}
    return best, core, render.get("winner"), render.get("cheaper")
