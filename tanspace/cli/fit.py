"""``tanspace fit``: for a scene (a map on the map scenes, or a mesh) and an output budget,
each core's cheapest format that draws it within the budget, the cheaper format that does
not, the winners synthesised, the overall cheapest named; ``--render`` draws the scene
through the winner's RTL and the cheaper format's, and checks the budget from their stats."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from tanspace.cli.common import CheckFailed, log, pick_sim
from tanspace.cli.render import prepare, scene_arguments, scene_request
from tanspace.fit.budget import FORMS, Budget, BudgetError, parse_budget
from tanspace.fit.space import spec_text
from tanspace.inputs import InputError, writable_target
from tanspace.registry import CORES, get_design


def budget_arg(text: str) -> Budget:
    try:
        return parse_budget(text)
    except BudgetError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def cores_arg(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in CORES]
    if bad or not names:
        raise argparse.ArgumentTypeError(f"--cores {text!r}: expected names of {', '.join(CORES)}, comma-separated")
    return list(dict.fromkeys(names))


def add_arguments(p: argparse.ArgumentParser) -> None:
    scene_arguments(p)
    p.add_argument("--budget", type=budget_arg, required=True, help=f"the output budget: {FORMS}")
    p.add_argument(
        "--cores", type=cores_arg, default=list(CORES), help=f"the cores searched (default all: {', '.join(CORES)})"
    )
    p.add_argument(
        "--render",
        action="store_true",
        help="render the scene through the cheapest core's RTL at its format and at the next cheaper one, and check "
        "the budget from their stats",
    )
    p.add_argument(
        "--no-synth", action="store_true", help="leave the winners unsynthesised (the cost model orders them)"
    )
    p.add_argument(
        "--min-rate",
        type=float,
        help="name the cheapest among the winners that reach this many Mvectors/s (synthesised Fmax at speed grade "
        "6 over cycles per vector)",
    )
    p.add_argument("--scheduler", help="where the winners' synthesis runs (tanspace synth --scheduler)")
    p.add_argument(
        "--sim",
        choices=("auto", "icarus", "verilator"),
        default="auto",
        help="with --render: the simulator (default auto)",
    )
    p.add_argument("--out", type=Path, default=Path("renders/fit"), help="folder of the results (default renders/fit)")


def run(args: argparse.Namespace) -> int:
    from tanspace.fit.scene import RenderCheckFailed, fit_scene, render_check
    from tanspace.render.scenes import SCENES

    budget: Budget = args.budget
    if args.min_rate is not None and (args.no_synth or not args.min_rate > 0):
        raise InputError(
            f"--min-rate {args.min_rate:g}: expected Mvectors/s above 0, and synthesis (it reads Fmax; not --no-synth)"
        )
    designs = [get_design(c) for c in args.cores]
    req, scenes, stem, _invalid, what = scene_request(args)
    writable_target(args.out, "--out", folder=True)
    log(f"fit {stem}: {what}, scenes {', '.join(scenes)}, budget {budget.text}, cores {', '.join(args.cores)}")
    unmet = []
    for scene in scenes:
        prepared = prepare(SCENES[scene], req)
        how = {"synth": not args.no_synth, "scheduler": args.scheduler, "min_rate": args.min_rate}
        fit = fit_scene(prepared, designs, budget, log=log, **how)
        print(fit.table())
        result = fit.as_dict(stem)
        folder = args.out / stem / scene
        best = fit.cheapest
        if best is None:
            unmet.append(fit.unmet())
        else:
            by = result["cheapest"]["ranked_by"]
            print(f"cheapest on {scene}: {best.core} at {spec_text(best.winner)} (by {by})")
            if args.render:
                try:
                    result["render"] = render_check(prepared, best, budget, pick_sim(args.sim), folder, log=log)
                except RenderCheckFailed as exc:
                    raise CheckFailed(str(exc)) from None
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "fit.json").write_text(json.dumps(result, indent=2) + "\n")
        (folder / "fit.md").write_text(fit.table() + "\n")
        log(f"fit {scene}: -> {folder / 'fit.json'}")
    if unmet:
        raise CheckFailed("; ".join(unmet))
    return 0
