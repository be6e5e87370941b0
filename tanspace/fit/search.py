"""The search: each core's formats, cheapest first by the cost model (tanspace.fit.space),
each judged on the scene's own pixels (tanspace.fit.pixels) until one holds the budget.

Why it is safe, and what it skips. The cheapest passing format is the first passing one in
cost order, because every cheaper format is judged and fails: no format is skipped on the
strength of an assumption (that error falls as width grows, say, which rounding breaks
here and there). What the search saves is the rest: the formats dearer than the winner are
never judged, and a failing format is judged only until more pixels break the bounds than
the budget allows over the whole scene (a count that only grows, so the rest of the
pixels cannot save it). The cores of one accuracy family share a model, so a format is
judged once per family."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from tanspace.fit.budget import Budget
from tanspace.fit.pixels import ScenePixels, Verdict, judge
from tanspace.fit.space import cost, formats, spec_text
from tanspace.model.spec import Spec
from tanspace.registry import Design

#: a search says how far it has come at most this often, seconds
PROGRESS_EVERY_S = 5.0


@dataclass
class CoreFit:
    """One core's answer on one scene."""

    core: str
    total: int  # formats it has
    tried: int = 0  # formats judged (the family's earlier judgements counted too)
    winner: Spec | None = None
    verdict: Verdict | None = None  # the winner's, every pixel measured
    cheaper: Spec | None = None  # the dearest format cheaper than the winner, which fails
    cheaper_verdict: Verdict | None = None  # its, every pixel measured
    best: Spec | None = None  # when none passes: the dearest format (the last in cost order), every pixel measured
    best_verdict: Verdict | None = None
    seconds: float = 0.0
    synth: dict[str, object] = field(default_factory=dict)  # the winner's synthesis figures, once known

    def as_dict(self, design: Design) -> dict[str, object]:
        def fmt(spec: Spec | None, verdict: Verdict | None) -> dict[str, object] | None:
            if spec is None:
                return None
            c = cost(design, spec)
            return {
                "spec": spec_text(spec),
                "tag": spec.tag,
                "cost": {"mult18_est": c.mult18, "dp16kd_est": c.dp16kd, "bits": list(c.bits)},
                **(verdict.as_dict() if verdict else {}),
            }

        return {
            "core": self.core,
            "formats": self.total,
            "tried": self.tried,
            "seconds": self.seconds,
            "winner": fmt(self.winner, self.verdict),
            "cheaper_fails": fmt(self.cheaper, self.cheaper_verdict),
            "best_found": fmt(self.best, self.best_verdict),
            "synth": self.synth,
        }


class Judge:
    """Verdicts on one scene, cached per (accuracy family, format): a family's cores share a model."""

    def __init__(self, pixels: dict[tuple[str, ...], ScenePixels], budget: Budget) -> None:
        self.pixels, self.budget = pixels, budget
        self.seen: dict[tuple[str, Spec, bool], Verdict] = {}

    def __call__(self, design: Design, spec: Spec, full: bool = False) -> Verdict:
        """The verdict on ``spec`` (``full``: measured on every pixel). A verdict already
        measured on every pixel serves either question: a format that passes, or fails only
        at the last slice, is not measured twice."""
        for whole in (True, False):
            seen = self.seen.get((design.family, spec, whole))
            if seen is not None and (whole or not full or seen.figures["measured"] == seen.figures["pixels"]):
                return seen
        verdict = judge(self.pixels[design.blocks], design, spec, self.budget, full=full)
        self.seen[(design.family, spec, full)] = verdict
        return verdict


def fit_core(design: Design, judge_: Judge, log: Callable[[str], None] = print, scene: str = "") -> CoreFit:
    """The cheapest format of ``design`` that holds the budget (or, when none does, the
    best it found), with the dearest cheaper one that fails."""
    t0 = time.perf_counter()
    specs = formats(design)
    out = CoreFit(design.name, len(specs))
    said = t0
    previous: Spec | None = None
    for spec in specs:
        if time.perf_counter() - said > PROGRESS_EVERY_S:
            said = time.perf_counter()
            done = f"{out.tried} of {len(specs)} formats judged"
            log(f"fit {scene}: {design.name}: {done}, none holds yet ({spec.tag} next)")
        verdict = judge_(design, spec)
        out.tried += 1
        if verdict.passes:
            out.winner, out.verdict = spec, judge_(design, spec, full=True)
            if previous is not None:
                out.cheaper, out.cheaper_verdict = previous, judge_(design, previous, full=True)
            break
        previous = spec
    else:
        out.best, out.best_verdict = specs[-1], judge_(design, specs[-1], full=True)
    out.seconds = time.perf_counter() - t0
    return out
